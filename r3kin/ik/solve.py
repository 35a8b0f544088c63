"""Strategy registry, target checks and the FK-measured verdict shared by all IK solvers."""

from __future__ import annotations

import importlib
import math
import operator
import sys
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..rotation import rotation_distance
from .result import Array, IKResult, IKSolutions

if TYPE_CHECKING:
    from ..robot import Robot

#: Default tolerances (m, rad) on the FK-measured error of the returned ``q``.
DEFAULT_POSITION_TOL = 1e-9
DEFAULT_ORIENTATION_TOL = 1e-9

#: Target modes: full pose, position only, or position plus rotation about the CCR z axis.
MODES = ("pose", "position", "position+yaw")


@dataclass
class SolverOutput:
    """What a strategy returns: its best ``q`` and how it got there (no verdict).

    ``measured``: optional ``(position m, orientation rad)`` pose errors of exactly this
    ``q`` against the target (floats, or arrays shaped like ``q`` without its last axis),
    measured by the strategy with FK. :func:`solve_all` / :func:`solve_all_batch` then use
    them instead of a second FK of the same ``q`` (the tolerances and limits are still
    applied there).
    """

    q: Array
    iterations: Any = 0
    reason: Any = "converged"
    info: dict[str, Any] = field(default_factory=dict)
    measured: tuple[Any, Any] | None = None


@dataclass(frozen=True)
class Strategy:
    """A registered IK strategy.

    name : what users pass as ``strategy=``.
    solve : one target ``(4, 4)`` -> :class:`SolverOutput`.
    applies : whether the strategy can handle a robot (``auto`` tries them by ``priority``).
    batch : optional vectorized form for ``(N, 4, 4)`` targets.
    priority : lower runs first when ``strategy`` is ``None`` / ``"auto"``; None: never auto.
    description : one line for docs and ``--help``.
    all_solutions : optional ``(robot, target, **options) -> list[SolverOutput]``, every
        solution of one target (each ``info`` should carry a ``"silhouette"`` label); used
        by :func:`solve_all` / :meth:`Robot.ik_all`.
    all_batch : optional ``(robot, targets, q0, **options) -> SolverOutput``, every solution
        of ``N`` targets at once in fixed slots: ``q`` ``(N, S, dof)``, ``info["candidate"]``
        ``(N, S)`` (the slot holds a distinct solution of its branch), ``info["labels"]``
        ``(S,)`` and optionally ``info["branch"]`` and ``measured`` (errors ``(N, S)``);
        used by :func:`solve_all_batch` (:meth:`Robot.ik_all` on ``(N, 4, 4)``).
    all_priority : the order of ``ik_all`` without a strategy when it differs from
        ``priority`` (a complete enumeration that is too slow to be the default ``ik``).
    """

    name: str
    solve: Callable[..., SolverOutput]
    applies: Callable[[Robot], bool]
    batch: Callable[..., SolverOutput] | None = None
    priority: int | None = None
    description: str = ""
    all_solutions: Callable[..., list[SolverOutput]] | None = None
    all_batch: Callable[..., SolverOutput] | None = None
    all_priority: int | None = None


STRATEGIES: dict[str, Strategy] = {}

#: Modules that register strategies on import (missing ones are skipped).
_STRATEGY_MODULES = ("scara", "planar", "numeric", "analytic", "redundant", "search")


def register(strategy: Strategy) -> Strategy:
    """Add ``strategy`` to :data:`STRATEGIES` (replacing one of the same name)."""
    STRATEGIES[strategy.name] = strategy
    return strategy


def _load_strategies() -> None:
    if all(f"r3kin.ik.{mod}" in sys.modules for mod in _STRATEGY_MODULES):
        return  # every module imported (and registered) already
    for mod in _STRATEGY_MODULES:
        try:
            importlib.import_module(f"r3kin.ik.{mod}")
        except ModuleNotFoundError as exc:
            if exc.name != f"r3kin.ik.{mod}":
                raise


def check_target(target: ArrayLike, mode: str = "pose") -> Array:
    """Validate a target: ``(4, 4)`` or ``(N, 4, 4)`` homogeneous poses in the CCR (m).

    For ``mode="position"`` a ``(3,)`` or ``(N, 3)`` point is accepted too.
    """
    if mode not in MODES:
        raise ValueError(f"Expected `mode` to be one of {MODES}, got {mode!r}")
    t = np.asarray(target, dtype=float)
    if t.shape == (4, 4) and mode != "position" and _pose_ok_one(t.tolist()):
        return t  # one valid pose, checked in Python floats (the checks below, ~20 us)
    if mode == "position" and t.shape[-1:] == (3,) and t.ndim in (1, 2):
        pose = np.broadcast_to(np.eye(4), (*t.shape[:-1], 4, 4)).copy()
        pose[..., :3, 3] = t
        t = pose
    if t.shape[-2:] != (4, 4) or t.ndim not in (2, 3):
        raise ValueError(f"Expected `target` to have shape (4, 4) or (N, 4, 4), got {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("Expected a finite `target`, got NaN or inf")
    if np.abs(t[..., 3, :] - _LAST_ROW).max(initial=0.0) > 1e-12:
        raise ValueError("Expected the last row of `target` to be [0, 0, 0, 1]")
    if mode != "position":
        rot = t[..., :3, :3]
        ortho = np.abs(np.swapaxes(rot, -1, -2) @ rot - _EYE3).max(initial=0.0)
        # det by cofactors along the first row (np.linalg.det and np.cross cost ~10 us each)
        r = rot
        det = (r[..., 0, 0] * (r[..., 1, 1] * r[..., 2, 2] - r[..., 1, 2] * r[..., 2, 1])
               - r[..., 0, 1] * (r[..., 1, 0] * r[..., 2, 2] - r[..., 1, 2] * r[..., 2, 0])
               + r[..., 0, 2] * (r[..., 1, 0] * r[..., 2, 1] - r[..., 1, 1] * r[..., 2, 0]))
        if ortho > 1e-6 or np.abs(det - 1.0).max(initial=0.0) > 1e-6:
            raise ValueError("Expected the rotation part of `target` to be a rotation matrix "
                             "(orthonormal, det +1 within 1e-6)")
    return t


def _pose_ok_one(t: list[list[float]]) -> bool:
    """Whether one pose (as nested lists) passes every check of :func:`check_target`
    (False: let the numpy checks raise their error)."""
    for row in t:
        for v in row:
            if not math.isfinite(v):
                return False
    if max(abs(t[3][0]), abs(t[3][1]), abs(t[3][2]), abs(t[3][3] - 1.0)) > 1e-12:
        return False
    (a, b, c), (d, e, f), (g, h, i) = t[0][:3], t[1][:3], t[2][:3]
    cols = ((a, d, g), (b, e, h), (c, f, i))
    for m in range(3):
        for n in range(m, 3):
            x, y = cols[m], cols[n]
            dot = x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
            if abs(dot - (1.0 if m == n else 0.0)) > 1e-6:
                return False
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return abs(det - 1.0) <= 1e-6


_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_EYE3 = np.eye(3)


def evaluate(
    robot: Robot,
    q: Array,
    target: Array,
    *,
    mode: str = "pose",
    position_tol: float = DEFAULT_POSITION_TOL,
    orientation_tol: float = DEFAULT_ORIENTATION_TOL,
) -> tuple[Array, Array, Array, Array]:
    """FK-measured errors of ``q`` (..., dof) against ``target`` (..., 4, 4).

    Returns ``(success, position_error, orientation_error, within_limits)``. For
    ``position+yaw`` the orientation error is the angle between the TCP x axes projected on
    the CCR's xy plane.
    """
    pose = robot.fk(q)
    if pose.ndim == 2:
        return _evaluate_one(robot, q, pose, target, mode, position_tol, orientation_tol)
    pos_err = np.linalg.norm(pose[..., :3, 3] - target[..., :3, 3], axis=-1)
    if mode == "pose":
        rot_err = rotation_distance(pose[..., :3, :3], target[..., :3, :3])
    elif mode == "position+yaw":
        a = pose[..., :2, 0]
        b = target[..., :2, 0]
        cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
        dot = np.sum(a * b, axis=-1)
        rot_err = np.abs(np.arctan2(cross, dot))
    else:
        rot_err = np.zeros_like(pos_err)
    inside = robot.within_limits(q)
    ok = (pos_err <= position_tol) & (rot_err <= orientation_tol) & inside
    return ok, pos_err, rot_err, inside


def _evaluate_one(robot: Robot, q: Array, pose: Array, target: Array, mode: str,
                  position_tol: float, orientation_tol: float) -> tuple[Any, Any, Any, Any]:
    """:func:`evaluate` for one configuration in Python floats (numpy calls on 3x3 arrays
    cost more than the arithmetic). Same formulas as :func:`r3kin.rotation.rotation_angle`."""
    p, t = pose.tolist(), target.tolist()
    pos_err = math.sqrt(sum((p[i][3] - t[i][3]) ** 2 for i in range(3)))
    if mode == "pose":
        # M = R_pose^T R_target; angle = atan2(|vee(M - M^T)| / 2, (tr M - 1) / 2)
        m = [[sum(p[k][i] * t[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        w = (m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1])
        rot_err = math.atan2(0.5 * math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2),
                             0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0))
    elif mode == "position+yaw":
        cross = p[0][0] * t[1][0] - p[1][0] * t[0][0]
        dot = p[0][0] * t[0][0] + p[1][0] * t[1][0]
        rot_err = abs(math.atan2(cross, dot))
    else:
        rot_err = 0.0
    lim = robot.limits
    inside = all(lo <= v <= hi for v, lo, hi in zip(q.tolist(), lim[:, 0].tolist(),
                                                    lim[:, 1].tolist()))
    ok = pos_err <= position_tol and rot_err <= orientation_tol and inside
    return np.bool_(ok), np.float64(pos_err), np.float64(rot_err), np.bool_(inside)


def solve(
    robot: Robot,
    target: ArrayLike,
    *,
    q0: ArrayLike | None = None,
    strategy: str | None = None,
    mode: str = "pose",
    position_tol: float = DEFAULT_POSITION_TOL,
    orientation_tol: float = DEFAULT_ORIENTATION_TOL,
    **options: Any,
) -> IKResult:
    """Solve IK for one target ``(4, 4)`` or a batch ``(N, 4, 4)``; see :meth:`Robot.ik`."""
    _load_strategies()
    t = check_target(target, mode)
    batched = t.ndim == 3
    if q0 is not None:
        q0 = np.asarray(q0, dtype=float)
        want = (t.shape[0], robot.dof) if batched else (robot.dof,)
        if q0.shape not in (want, (robot.dof,)):
            raise ValueError(f"Expected `q0` to have shape {want} or ({robot.dof},), got "
                             f"{q0.shape}")
        if not np.all(np.isfinite(q0)):
            raise ValueError("Expected a finite `q0`")
    common = dict(mode=mode, position_tol=position_tol, orientation_tol=orientation_tol)
    if strategy is not None and strategy != "auto":
        chain = [_pick(robot, strategy)]
    else:
        chain = _auto_chain(robot)
    if batched:
        return _solve_batch(chain, robot, t, q0, common, options)
    return _solve_single(chain, robot, t, q0, common, options)


def _verdict(strat: Strategy, robot: Robot, out: SolverOutput, t: Array,
             common: dict[str, Any]) -> IKResult:
    """Measure a strategy's output by FK and the limits: the one place success is decided.
    A single pose-mode answer whose strategy measured exactly this ``q`` by FK
    (``out.measured``) keeps those errors (the tolerances and limits are applied here)."""
    q = np.asarray(out.q, dtype=float)
    if q.ndim == 1 and out.measured is not None and common.get("mode", "pose") == "pose":
        return _verdict_measured(strat, robot, out, common["position_tol"],
                                 common["orientation_tol"])
    ok, pos_err, rot_err, inside = evaluate(robot, q, t, **common)
    reason = _reasons(out.reason, ok, pos_err, rot_err, inside, common["position_tol"],
                      common["orientation_tol"])
    if q.ndim == 1:
        return IKResult(q, bool(ok), float(pos_err), float(rot_err), int(out.iterations),
                        strat.name, reason, bool(inside), out.info)
    return IKResult(q, ok, pos_err, rot_err, np.asarray(out.iterations), strat.name, reason,
                    inside, out.info)


def _solve_single(chain: list[Strategy], robot: Robot, t: Array, q0: Array | None,
                  common: dict[str, Any], options: dict[str, Any]) -> IKResult:
    """Try the strategies in order; the first success wins, else the closest answer."""
    best: IKResult | None = None
    tried: list[str] = []
    for strat in chain:
        res = _verdict(strat, robot, strat.solve(robot, t, q0, **common, **options), t, common)
        if res.success:
            return res if not tried else replace(res, info={**res.info, "tried": tried})
        tried.append(f"{strat.name}: {res.reason}")
        if best is None or _closer(res, best):
            best = res
    assert best is not None
    if len(chain) == 1:
        return best
    return replace(best, reason="; ".join(tried), info={**best.info, "tried": tried})


def _closer(a: IKResult, b: IKResult) -> bool:
    """``a`` is the better failure: inside the limits first, then smaller error."""
    if a.within_limits != b.within_limits:
        return bool(a.within_limits)
    return bool(a.position_error + a.orientation_error < b.position_error + b.orientation_error)


def _run_batch(strat: Strategy, robot: Robot, t: Array, q0: Array | None,
               common: dict[str, Any], options: dict[str, Any]) -> SolverOutput:
    if strat.batch is not None:
        return strat.batch(robot, t, q0, **common, **options)
    q0s = None if q0 is None else np.broadcast_to(q0, (t.shape[0], robot.dof))
    outs = [strat.solve(robot, t[i], None if q0s is None else q0s[i], **common, **options)
            for i in range(t.shape[0])]
    return SolverOutput(
        q=np.array([o.q for o in outs]).reshape(t.shape[0], robot.dof),
        iterations=np.array([o.iterations for o in outs]),
        reason=[o.reason for o in outs],
        info={"per_target": [o.info for o in outs]},
    )


def _solve_batch(chain: list[Strategy], robot: Robot, t: Array, q0: Array | None,
                 common: dict[str, Any], options: dict[str, Any]) -> IKResult:
    """Batched :func:`_solve_single`: each later strategy gets only the targets still failing."""
    first = _verdict(chain[0], robot, _run_batch(chain[0], robot, t, q0, common, options), t,
                     common)
    if len(chain) == 1 or np.all(first.success):
        return first
    n = t.shape[0]
    q = first.q.copy()
    ok, pos, rot, inside = (np.array(first.success), np.array(first.position_error),
                            np.array(first.orientation_error), np.array(first.within_limits))
    iters = np.array(first.iterations)
    reasons = [f"{chain[0].name}: {r}" for r in first.reason]
    names = np.array([chain[0].name] * n, dtype=object)
    pending = np.flatnonzero(~ok)
    for strat in chain[1:]:
        sub_q0 = q0[pending] if q0 is not None and q0.ndim == 2 else q0
        res = _verdict(strat, robot, _run_batch(strat, robot, t[pending], sub_q0, common,
                                                options), t[pending], common)
        better = res.success | (~inside[pending] & res.within_limits) | (
            (inside[pending] == res.within_limits)
            & (res.position_error + res.orientation_error < pos[pending] + rot[pending]))
        for j, i in enumerate(pending):
            reasons[i] = (str(res.reason[j]) if res.success[j]
                          else f"{reasons[i]}; {strat.name}: {res.reason[j]}")
        take = pending[better]
        q[take] = res.q[better]
        ok[take], pos[take], rot[take] = res.success[better], res.position_error[better], \
            res.orientation_error[better]
        inside[take], iters[take], names[take] = res.within_limits[better], \
            np.asarray(res.iterations)[better], strat.name
        pending = np.flatnonzero(~ok)
        if pending.size == 0:
            break
    used = sorted(set(names.tolist()))
    name = used[0] if len(used) == 1 else "auto"
    return IKResult(q, ok, pos, rot, iters, name, reasons, inside,
                    {"strategy": names.tolist(), "tried": [s.name for s in chain]})


def solve_all(
    robot: Robot,
    target: ArrayLike,
    *,
    strategy: str | None = None,
    mode: str = "pose",
    position_tol: float = DEFAULT_POSITION_TOL,
    orientation_tol: float = DEFAULT_ORIENTATION_TOL,
    **options: Any,
) -> list[IKResult]:
    """Every solution of one target ``(4, 4)``, each measured by FK; see :meth:`Robot.ik_all`.

    Uses the named strategy, or the first applicable one (by priority) that can enumerate
    solutions. Solutions outside the joint limits are kept with ``success=False``.
    """
    _load_strategies()
    t = check_target(target, mode)
    if t.ndim != 2:
        raise ValueError(f"Expected one `target` of shape (4, 4), got {t.shape}")
    strat = _pick_all(robot, strategy, "all_solutions")
    assert strat.all_solutions is not None
    outs = strat.all_solutions(robot, t, mode=mode, position_tol=position_tol,
                               orientation_tol=orientation_tol, **options)
    if not outs:
        return []
    if mode == "pose" and all(o.measured is not None for o in outs):
        return [_verdict_measured(strat, robot, o, position_tol, orientation_tol)
                for o in outs]
    # One batched FK verdict for all solutions (one call per solution cost ~30 us each).
    qs = np.array([np.asarray(o.q, dtype=float) for o in outs])
    ts = np.broadcast_to(t, (len(outs), 4, 4))
    ok, p, a, inside = evaluate(robot, qs, ts, mode=mode, position_tol=position_tol,
                                orientation_tol=orientation_tol)
    return [
        IKResult(qs[i], bool(ok[i]), float(p[i]), float(a[i]), int(out.iterations),
                 strat.name, _reasons(out.reason, ok[i], p[i], a[i], inside[i], position_tol,
                                      orientation_tol), bool(inside[i]), out.info)
        for i, out in enumerate(outs)
    ]


def _pick_all(robot: Robot, strategy: str | None, attr: str) -> Strategy:
    """The named strategy, or the first applicable one by priority, that has ``attr``
    (``"all_solutions"`` or ``"all_batch"``)."""
    what = "enumerate all solutions" if attr == "all_solutions" else \
        "enumerate all solutions of a batch of targets"
    if strategy is not None and strategy != "auto":
        strat = _pick(robot, strategy)
        if getattr(strat, attr) is None:
            raise ValueError(f"IK strategy {strategy!r} cannot {what}")
        return strat

    def order(s: Strategy) -> tuple[bool, int]:
        p = s.priority if s.all_priority is None else s.all_priority
        return p is None, p or 0

    cands = sorted((s for s in STRATEGIES.values() if getattr(s, attr) is not None
                    and s.applies(robot)), key=order)
    if not cands:
        raise ValueError(f"no IK strategy can {what} of robot {robot.name!r}"
                         + ("" if attr == "all_solutions" else
                            "; call ik_all per target"))
    return cands[0]


def solve_all_batch(
    robot: Robot,
    targets: ArrayLike,
    *,
    q0: ArrayLike | None = None,
    strategy: str | None = None,
    mode: str = "pose",
    position_tol: float = DEFAULT_POSITION_TOL,
    orientation_tol: float = DEFAULT_ORIENTATION_TOL,
    **options: Any,
) -> IKSolutions:
    """Every solution of ``N`` targets ``(N, 4, 4)`` at once, measured by FK and the
    limits; see :meth:`Robot.ik_all` and :class:`IKSolutions`. Uses the named strategy, or
    the first applicable one (by priority) with a batched enumeration (``all_batch``)."""
    _load_strategies()
    t = check_target(targets, mode)
    if t.ndim != 3:
        raise ValueError(f"Expected targets of shape (N, 4, 4), got {t.shape}")
    n = t.shape[0]
    if q0 is not None:
        q0 = np.asarray(q0, dtype=float)
        if q0.shape not in ((n, robot.dof), (robot.dof,)):
            raise ValueError(f"Expected `q0` to have shape {(n, robot.dof)} or "
                             f"({robot.dof},), got {q0.shape}")
        if not np.all(np.isfinite(q0)):
            raise ValueError("Expected a finite `q0`")
    strat = _pick_all(robot, strategy, "all_batch")
    assert strat.all_batch is not None
    out = strat.all_batch(robot, t, q0, mode=mode, position_tol=position_tol,
                          orientation_tol=orientation_tol, **options)
    q = np.asarray(out.q, dtype=float)
    if mode == "pose" and out.measured is not None:
        perr, aerr = (np.asarray(x, dtype=float) for x in out.measured)
    else:
        _, perr, aerr, _ = evaluate(robot, q, np.broadcast_to(t[:, None], (*q.shape[:2], 4, 4)),
                                    mode=mode, position_tol=position_tol,
                                    orientation_tol=orientation_tol)
    valid = np.asarray(out.info["candidate"], dtype=bool) & (perr <= position_tol) & \
        (aerr <= orientation_tol)
    inside = np.asarray(robot.within_limits(q), dtype=bool)
    info = {k: v for k, v in out.info.items() if k not in ("candidate", "labels", "branch")}
    return IKSolutions(q, valid, inside, valid & inside, perr, aerr,
                       tuple(out.info["labels"]), out.info.get("branch"), strat.name, info)


def _verdict_measured(strat: Strategy, robot: Robot, out: SolverOutput, ptol: float,
                      rtol: float) -> IKResult:
    """The verdict of a ``q`` the strategy measured by FK already (the same ``q`` against
    the same target, ``out.measured``): those errors, the tolerances and the limits, in
    Python floats."""
    q = np.asarray(out.q, dtype=float)
    assert out.measured is not None
    p, a = out.measured
    lo, hi = _limit_lists(robot)
    ql = q.tolist()
    inside = all(map(operator.le, lo, ql)) and all(map(operator.le, ql, hi))
    ok = p <= ptol and a <= rtol and inside
    if ok:
        reason = out.reason or "converged"
    elif not inside and out.reason == "converged":  # _reasons' text, formed at once
        reason = "converged; solution outside joint limits"
    else:
        reason = _reasons(out.reason, ok, p, a, inside, ptol, rtol)
    # IKResult(...) without the frozen dataclass's per-field object.__setattr__ (~2 us of
    # the ~4 us per solution); the same fields, in declaration order.
    res = object.__new__(IKResult)
    res.__dict__.update(q=q, success=ok, position_error=p, orientation_error=a,
                        iterations=int(out.iterations), strategy=strat.name, reason=reason,
                        within_limits=inside, info=out.info)
    return res


def _limit_lists(robot: Robot) -> tuple[list[float], list[float]]:
    """``robot.limits`` as two lists of floats (cached by the identity of the limits
    array, which ``Robot`` caches)."""
    lim = robot.limits
    hit = _LIMIT_LISTS.get(id(lim))
    if hit is None or hit[0] is not lim:
        if len(_LIMIT_LISTS) > 256:
            _LIMIT_LISTS.clear()
        hit = _LIMIT_LISTS[id(lim)] = (lim, lim[:, 0].tolist(), lim[:, 1].tolist())
    return hit[1], hit[2]


_LIMIT_LISTS: dict[int, tuple[Array, list[float], list[float]]] = {}


def _reasons(raw: Any, ok: Any, pos: Any, rot: Any, inside: Any, ptol: float,
             rtol: float) -> Any:
    """The solver's reason, corrected where the FK check disagrees with it."""
    def one(r: str, ok: bool, p: float, a: float, lim: bool) -> str:
        if ok:
            return r if r else "converged"
        if not lim:
            return f"{r}; solution outside joint limits" if r else "solution outside joint limits"
        if r in ("", "converged"):
            return f"residual {p:.3g} m / {a:.3g} rad above tolerance {ptol:g} m / {rtol:g} rad"
        return r
    if np.ndim(ok) == 0:
        return one(str(raw), bool(ok), float(pos), float(rot), bool(inside))
    raws = raw if isinstance(raw, list) else [raw] * len(ok)
    return [one(str(r), bool(o), float(p), float(a), bool(i))
            for r, o, p, a, i in zip(raws, ok, pos, rot, inside)]


def auto_strategies(robot: Robot) -> list[str]:
    """Names of the strategies ``strategy=None`` / ``"auto"`` tries on ``robot``, in order.

    Per target the first one whose answer passes the FK check wins; a target none solves gets
    the closest answer (inside the limits first) and every strategy's reason.
    """
    _load_strategies()
    return [s.name for s in _auto_chain(robot)]


def _auto_chain(robot: Robot) -> list[Strategy]:
    """Every strategy ``auto`` may use on ``robot``, lowest priority value first."""
    chain = sorted((s for s in STRATEGIES.values() if s.priority is not None and
                    s.applies(robot)), key=lambda s: s.priority or 0)
    if not chain:
        raise ValueError(f"no IK strategy applies to robot {robot.name!r}; available: "
                         f"{', '.join(sorted(STRATEGIES)) or 'none'}")
    return chain


def _pick(robot: Robot, strategy: str | None) -> Strategy:
    if strategy is not None and strategy != "auto":
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown IK strategy {strategy!r}; available: "
                             f"{', '.join(sorted(STRATEGIES)) or 'none'}")
        strat = STRATEGIES[strategy]
        if not strat.applies(robot):
            raise ValueError(f"IK strategy {strategy!r} does not apply to robot "
                             f"{robot.name!r}: {strat.description}")
        return strat
    return _auto_chain(robot)[0]
