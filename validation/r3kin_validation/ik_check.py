"""IK cross-check: targets from Pinocchio FK, r3kin's batched IK, Pinocchio FK of the answer.

Every strategy in :data:`r3kin.ik.STRATEGIES` that applies to the robot is run on the same
targets. When none applies the summary says "not available" — it never invents a figure.
"""

from __future__ import annotations

import importlib
import time
from typing import Any, Protocol

import numpy as np

from r3kin import Robot
from r3kin.ik import IKSolutions, auto_strategies
from r3kin.rotation import rotation_distance

from .results import Array, IKSummary, Thresholds
from .sampling import sample_q


class TcpReference(Protocol):
    def tcp(self, q: Array) -> Array: ...


def load_strategies() -> dict[str, Any]:
    """The IK strategy registry after the optional strategy modules registered themselves."""
    solve_mod = importlib.import_module("r3kin.ik.dispatch")
    loader = getattr(solve_mod, "_load_strategies", None)
    if callable(loader):
        loader()
    return dict(importlib.import_module("r3kin.ik").STRATEGIES)


def applicable(robot: Robot) -> list[str]:
    """Names of the registered strategies that apply to ``robot``, sorted by priority (the
    automatic ones first, so the first name is the one ``Robot.ik`` picks by itself)."""
    out = []
    for name, strat in load_strategies().items():
        try:
            ok = bool(strat.applies(robot))
        except Exception:  # a strategy's own check failing means it does not apply
            ok = False
        if ok:
            out.append((strat.priority is None, strat.priority or 0, name))
    return [n for *_, n in sorted(out)]


def ik_cross_check(robot: Robot, reference: TcpReference, n: int, seed: int,
                   thresholds: Thresholds, strategies: list[str] | None = None) -> list[IKSummary]:
    """One :class:`IKSummary` per applicable strategy on ``n`` reachable targets, plus
    ``auto`` (no strategy given: what ``Robot.ik`` does by itself) when more than one of the
    automatic strategies applies."""
    names = applicable(robot) if strategies is None else strategies
    registry = load_strategies()
    n_auto = sum(registry[s].priority is not None for s in names if s in registry)
    if strategies is None and n_auto > 1:
        names = ["auto", *names]
    if not names:
        registered = sorted(load_strategies())
        why = ("no IK strategy is registered" if not registered else
               f"none of the registered strategies ({', '.join(registered)}) applies")
        return [IKSummary("none", False, why, min_success=thresholds.ik_min_success,
                          primary=True)]
    q_true = sample_q(robot, n, seed, stream=1)
    targets = reference.tcp(q_true)
    out = []
    for name in names:
        opts = {"strategy": None if name == "auto" else name,
                "position_tol": thresholds.ik_position,
                "orientation_tol": thresholds.ik_rotation}
        # one target first with every strategy the request may run (auto's order: a later
        # one solves the targets an earlier one misses), so the time below excludes each
        # one's one-time kernel compilation / loading and setup
        for warm in (auto_strategies(robot) if name == "auto" else [name]):
            try:
                robot.ik(targets[:1], **{**opts, "strategy": warm})
            except Exception:  # reported by the timed call below
                pass
        t0 = time.perf_counter()
        try:
            res = robot.ik(targets, **opts)
        except Exception as exc:  # a crashing solver is a reported result, not a crash
            out.append(IKSummary(name, False, f"Robot.ik raised {type(exc).__name__}: {exc}",
                                 min_success=thresholds.ik_min_success))
            continue
        seconds = time.perf_counter() - t0
        q = np.asarray(res.q, dtype=float).reshape(n, robot.dof)
        reached = reference.tcp(q)
        pos = np.linalg.norm(reached[:, :3, 3] - targets[:, :3, 3], axis=-1)
        rot = rotation_distance(reached[:, :3, :3], targets[:, :3, :3])
        inside = np.asarray(robot.within_limits(q, tol=1e-12), dtype=bool)
        solved = (pos <= thresholds.ik_position) & (rot <= thresholds.ik_rotation) & inside
        summary = IKSummary(
            strategy=name, available=True, reason="",
            position_errors=pos, rotation_errors=rot, solved=solved,
            r3kin_success=np.asarray(res.success, dtype=bool).reshape(n),
            limit_violations=int(np.sum(~inside)), seconds=seconds,
            min_success=thresholds.ik_min_success)
        strat = registry.get(name)
        if strat is not None and getattr(strat, "all_batch", None) is not None:
            _solutions(robot, reference, name, targets, q_true, thresholds, summary)
        out.append(summary)
    _mark_primary(robot, out)
    return out


def _solutions(robot: Robot, reference: TcpReference, name: str, targets: Array,
               q_true: Array, thresholds: Thresholds, summary: IKSummary) -> None:
    """Fill ``summary``'s solution counts from the strategy's batched ``ik_all``, every
    solution re-measured by the reference FK."""
    try:
        sols = robot.ik_all(targets, strategy=name, position_tol=thresholds.ik_position,
                            orientation_tol=thresholds.ik_rotation)
    except Exception:  # enumeration is reported when it works, never invented
        return
    assert isinstance(sols, IKSolutions)  # a batch of targets gives one IKSolutions
    ti, si = np.nonzero(sols.valid)
    q = sols.q[ti, si]
    reached = reference.tcp(q) if q.size else np.zeros((0, 4, 4))
    good = (np.linalg.norm(reached[:, :3, 3] - targets[ti, :3, 3], axis=-1)
            <= thresholds.ik_position) & (rotation_distance(
                reached[:, :3, :3], targets[ti, :3, :3]) <= thresholds.ik_rotation)
    inside = np.asarray(sols.within_limits[ti, si]).astype(bool)
    n = targets.shape[0]
    summary.solutions = np.bincount(ti[good], minlength=n).astype(float)
    summary.solutions_in_limits = np.bincount(ti[good & inside], minlength=n).astype(float)
    if robot.dof <= 6:
        d = q - q_true[ti]
        d = np.where(robot.is_rotary, np.angle(np.exp(1j * d)), d)
        hit = good & (np.max(np.abs(d), axis=1) < 1e-6)
        summary.contains_generator = float(np.mean(np.bincount(ti[hit], minlength=n) > 0))


def _mark_primary(robot: Robot, summaries: list[IKSummary]) -> None:
    """Mark the strategy ``Robot.ik`` uses by itself, else the best one, as primary."""
    strategies = load_strategies()
    auto = [s for s in summaries if s.strategy == "auto"] + [
        s for s in summaries if getattr(strategies.get(s.strategy), "priority", None) is not None]
    ran = [s for s in summaries if s.available]
    pick = auto[0] if auto else max(ran, key=lambda s: s.success_rate) if ran else summaries[0]
    pick.primary = True
