"""Every IK solution of a target (:meth:`Robot.ik_all`): one target -> one
:class:`IKSolutionSet`, a batch ``(N, 4, 4)`` -> one :class:`IKSolutions`; each solution
measured by FK."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from . import dispatch as _dispatch
from . import options as _options
from .dispatch import (
    STRATEGIES,
    SolverOutput,
    Strategy,
    _pick,
    chain_of,
    nothing_to_solve,
    prepare,
    quick_all_of,
    quick_pose,
)
from .names import StrategyName
from .result import Array, IKResult, IKSolutions, IKSolutionSet
from .verdict import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    _reasons,
    _verdict_measured,
    evaluate,
    strategy_name,
)

if TYPE_CHECKING:
    from .model import RobotModel as Robot


def solve_all(
    robot: Robot,
    target: ArrayLike,
    *,
    q0: ArrayLike | None = None,
    strategy: str | None = None,
    mode: str = "pose",
    position_tol: float = DEFAULT_POSITION_TOL,
    orientation_tol: float = DEFAULT_ORIENTATION_TOL,
    **options: Any,
) -> IKSolutionSet:
    """Every solution of one target ``(4, 4)``, each measured by FK; see :meth:`Robot.ik_all`.

    Uses the named strategy, or the first applicable one (by priority) that can enumerate
    solutions. Solutions outside the joint limits are kept with ``success=False``. Options:
    the strategy's ``options`` and ``all_options`` (others raise ``TypeError``). Returns
    an :class:`IKSolutionSet` (empty when no solution is found).
    """
    if not options and q0 is None and isinstance(mode, str) and mode == "pose":
        got = quick_all(robot, target, strategy, position_tol, orientation_tol)
        if got is not None:
            return got
    return solve_all_general(robot, target, q0, strategy, mode, position_tol,
                             orientation_tol, options)


def solve_all_general(robot: Robot, target: ArrayLike, q0: ArrayLike | None, strategy: Any,
                      mode: Any, position_tol: Any, orientation_tol: Any,
                      options: dict[str, Any]) -> IKSolutionSet:
    """:func:`solve_all` without its quick path (:meth:`Robot.ik_all` after
    :func:`quick_all`)."""
    common, name, t, q0a = prepare(robot, target, q0, strategy, mode, position_tol,
                                   orientation_tol, ndim=2)
    if robot.dof == 0:  # one configuration: a solution if its pose is the target
        _check_all_options(robot, name, options)
        res = nothing_to_solve(robot, t, common)
        found = [res] if res is not None and res.success else []
        return IKSolutionSet.from_results(found, dof=0, strategy=StrategyName.NONE)
    strat = _pick_all(robot, name, "all_solutions")
    assert strat.all_solutions is not None
    opts = _options.check(options, [(strat.name, {**strat.options, **strat.all_options})])
    extra = opts[strat.name] if q0a is None else {**opts[strat.name], "q0": q0a}
    outs = strat.all_solutions(robot, t, **common, **extra)
    name = strategy_name(strat.name)
    return IKSolutionSet.from_results(_measured(robot, name, outs, t, common),
                                      dof=robot.dof, strategy=name)


def quick_all(robot: Robot, target: Any, strategy: Any, position_tol: Any,
              orientation_tol: Any) -> IKSolutionSet | None:
    """:func:`solve_all` of a request without options (mode ``pose``, no ``q0``) by the
    strategy's ``quick_all``, or None for the general path: the checks of
    :func:`r3kin.ik.dispatch.quick_pose` and the strategy's ``quick_all`` read from the
    chain's memo (:func:`r3kin.ik.dispatch.quick_all_of`)."""
    if not quick_pose(target, position_tol, orientation_tol):
        return None
    try:
        run = robot.chain.workspace.peek(_dispatch.QUICK_ALL_KEY)[strategy]
    except (KeyError, TypeError):  # not memoised yet; an unhashable strategy
        run = quick_all_of(robot, strategy)
    return None if run is None else run(robot, target, position_tol, orientation_tol)


def _measured(robot: Robot, name: str, outs: list[SolverOutput], t: Array,
              common: dict[str, Any]) -> list[IKResult]:
    """The FK verdict of each solution ``outs`` of the target ``t`` by strategy ``name``."""
    mode, position_tol, orientation_tol = (common[k] for k in
                                           ("mode", "position_tol", "orientation_tol"))
    if not outs:
        return []
    if mode == "pose" and all(o.measured is not None for o in outs):
        return [_verdict_measured(name, robot, o, position_tol, orientation_tol) for o in outs]
    # One batched FK verdict for all solutions (one call per solution cost ~30 us each).
    qs = np.array([np.asarray(o.q, dtype=float) for o in outs])
    ts = np.broadcast_to(t, (len(outs), 4, 4))
    ok, p, a, inside = evaluate(robot, qs, ts, mode=mode, position_tol=position_tol,
                                orientation_tol=orientation_tol)
    return [
        IKResult(qs[i], bool(ok[i]), float(p[i]), float(a[i]), int(out.iterations),
                 name, _reasons(out.reason, ok[i], p[i], a[i], inside[i], position_tol,
                                orientation_tol), bool(inside[i]), out.info)
        for i, out in enumerate(outs)
    ]


def _check_all_options(robot: Robot, name: str | None, options: dict[str, Any]) -> None:
    """``ik_all``'s options on a table without joints: those of the strategies it names."""
    chain = chain_of(robot, name)
    _options.check(options, [(s.name, {**s.options, **s.all_options}) for s in chain])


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
    common, name, t, q0a = prepare(robot, targets, q0, strategy, mode, position_tol,
                                   orientation_tol, ndim=3)
    mode, position_tol, orientation_tol = (common[k] for k in
                                           ("mode", "position_tol", "orientation_tol"))
    if robot.dof == 0:
        _check_all_options(robot, name, options)
        return _trivial_solutions(robot, t, common)
    strat = _pick_all(robot, name, "all_batch")
    assert strat.all_batch is not None
    opts = _options.check(options, [(strat.name, {**strat.options, **strat.all_options})])
    out = strat.all_batch(robot, t, q0a, **common, **opts[strat.name])
    q = np.asarray(out.q, dtype=float)
    if mode == "pose" and out.measured is not None:
        perr, aerr = (np.asarray(x, dtype=float) for x in out.measured)
    else:
        _, perr, aerr, _ = evaluate(robot, q, np.broadcast_to(t[:, None], (*q.shape[:2], 4, 4)),
                                    mode=mode, position_tol=position_tol,
                                    orientation_tol=orientation_tol)
    valid = np.asarray(out.info["candidate"], dtype=bool) & (perr <= position_tol) & \
        (aerr <= orientation_tol)
    inside = out.info.get("within_limits")  # the strategy's limit test of exactly q
    inside = np.asarray(robot.within_limits(q) if inside is None else inside, dtype=bool)
    info = {k: v for k, v in out.info.items()
            if k not in ("candidate", "within_limits", "labels", "branch")}
    return IKSolutions(q, valid, inside, valid & inside, perr, aerr,
                       tuple(out.info["labels"]), out.info.get("branch"),
                       strategy_name(strat.name), info)


def _trivial_solutions(robot: Robot, t: Any, common: dict[str, Any]) -> IKSolutions:
    """:class:`IKSolutions` of an empty batch (no slots) or of a table without joints (one
    slot, ``"fixed"``: its one pose, valid where it is the target)."""
    n = t.shape[0]
    if n == 0:
        z = np.zeros((0, 0), dtype=bool)
        return IKSolutions(np.zeros((0, 0, robot.dof)), z, z, z, np.zeros((0, 0)),
                           np.zeros((0, 0)), (), None, StrategyName.NONE, {})
    res = nothing_to_solve(robot, t, common)
    assert res is not None
    ok = np.asarray(res.success, dtype=bool)[:, None]
    inside = np.ones((n, 1), dtype=bool)
    return IKSolutions(np.zeros((n, 1, 0)), ok, inside, ok,
                       np.asarray(res.position_error, dtype=float)[:, None],
                       np.asarray(res.orientation_error, dtype=float)[:, None], ("fixed",),
                       None, StrategyName.NONE, {})
