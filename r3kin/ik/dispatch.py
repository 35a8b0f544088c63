"""The IK entry point: strategy registry, option checks and the strategy order.

:func:`solve` (behind :meth:`Robot.ik`) validates the target, ``q0``, the tolerances and the
options (each strategy declares its own, :mod:`r3kin.ik.options`), runs the named strategy
or the ``auto`` order, and leaves the verdict to :func:`r3kin.ik.verdict.verdict`.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from . import options as _options
from .names import StrategyName
from .options import Option, check_q0, common_options, word
from .output import (
    SolverOutput,
    first_row,
    hand_over,
    left_to_fallback,
    one_target,
    solver_of,
    unsolved_of,
)
from .result import Array, IKResult, IKSolutionSet
from .strategies import REGISTRY
from .verdict import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    MODES,
    check_target,
    evaluate,
    solver_of_one,
    strategy_name,
    verdict,
)

if TYPE_CHECKING:
    from .model import RobotModel as Robot

__all__ = [
    "DEFAULT_ORIENTATION_TOL",
    "DEFAULT_POSITION_TOL",
    "MODES",
    "STRATEGIES",
    "SolverOutput",
    "Strategy",
    "auto_strategies",
    "check_target",
    "evaluate",
    "first_row",
    "hand_over",
    "left_to_fallback",
    "one_target",
    "quick_all_of",
    "quick_ik",
    "quick_of",
    "quick_pose",
    "register",
    "run_fallback",
    "solve",
    "solve_general",
    "solver_of",
    "unsolved_of",
]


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
        ``(S,)`` and optionally ``info["branch"]``, ``info["within_limits"]`` ``(N, S)``
        (the limit test of ``q``) and ``measured`` (errors ``(N, S)``);
        used by :func:`solve_all_batch` (:meth:`Robot.ik_all` on ``(N, 4, 4)``).
    all_priority : the order of ``ik_all`` without a strategy when it differs from
        ``priority`` (a complete enumeration that is too slow to be the default ``ik``).
    options : the keyword options ``solve`` / ``batch`` accept, ``{name: Option}``
        (besides the common ``mode``, ``position_tol``, ``orientation_tol``); anything else
        is refused with ``TypeError`` before the strategy runs (:mod:`r3kin.ik.options`).
    all_options : further options of ``all_solutions`` / ``all_batch`` only.
    quick : optional ``(robot, target, q0, position_tol, orientation_tol) -> IKResult |
        None``, the whole :meth:`Robot.ik` of one C-contiguous float pose ``(4, 4)`` (mode
        ``pose``, no options; ``q0`` None or a C-contiguous float array ``(dof,)``, not
        yet checked for finite values) with its verdict — exactly what ``solve`` + the
        verdict would give, built by :func:`r3kin.ik.verdict.quick_result` — or None to
        take the general path (it then runs in full, so errors and fallbacks are the
        general path's). A failed result is taken only when the strategy is the whole
        request (no later strategy of the auto order to try).
    quick_all : likewise for :meth:`Robot.ik_all` of one pose (an
        :class:`~r3kin.ik.result.IKSolutionSet`, or None).
    fallback : the strategy that solves what this one leaves (its output's ``unsolved``):
        the dispatcher runs it on those targets, marks them as its answers and accepts its
        options besides this strategy's own (:func:`register` merges them).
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
    options: Mapping[str, Option] = field(default_factory=dict)
    all_options: Mapping[str, Option] = field(default_factory=dict)
    quick: Callable[..., IKResult | None] | None = None
    quick_all: Callable[..., IKSolutionSet | None] | None = None
    fallback: str | None = None


STRATEGIES: dict[str, Strategy] = {}
#: Bumped by :func:`register`: the per-chain memos of :func:`quick_strategy` and
#: :func:`quick_of` key on it.
_generation = 0
#: The Workspace keys of the memos of :func:`quick_of` / :func:`quick_all_of` (new ones
#: per registry generation).
QUICK_KEY: tuple[str, int] = ("dispatch.quick", 0)
QUICK_ALL_KEY: tuple[str, int] = ("dispatch.quick_all", 0)

#: Modules that register strategies on import: the registry table's
#: (:data:`r3kin.ik.strategies.REGISTRY`; missing ones are skipped).
_STRATEGY_MODULES = tuple(REGISTRY)


def register(strategy: Strategy) -> Strategy:
    """Add ``strategy`` to :data:`STRATEGIES` (replacing one of the same name)."""
    global _generation
    if strategy.fallback is not None:
        fb = STRATEGIES.get(strategy.fallback)
        if fb is None:  # registered by a module not imported yet: the registry table's
            for mod, (names, _) in REGISTRY.items():
                if strategy.fallback in names:
                    importlib.import_module(f"r3kin.ik.strategies.{mod}")
            fb = STRATEGIES[strategy.fallback]
        strategy = replace(strategy, options={**fb.options, **strategy.options})
    global QUICK_KEY, QUICK_ALL_KEY
    STRATEGIES[strategy.name] = strategy
    _generation += 1
    QUICK_KEY, QUICK_ALL_KEY = ("dispatch.quick", _generation), \
        ("dispatch.quick_all", _generation)
    return strategy


def quick_request(target: Any, mode: Any, position_tol: Any, orientation_tol: Any,
                  q0: Any = None) -> bool:
    """Whether a request may take a strategy's ``quick`` path: a pose :func:`quick_pose`
    admits, mode ``pose`` and ``q0`` None or a float64 array ``(k,)`` of the same layout
    (its length and values are the quick path's to check)."""
    if not (isinstance(mode, str) and mode == "pose"
            and quick_pose(target, position_tol, orientation_tol)):
        return False
    return q0 is None or _quick_q0_layout(q0)


def quick_pose(target: Any, position_tol: Any, orientation_tol: Any) -> bool:
    """One C-contiguous, writeable, aligned float64 pose array ``(4, 4)`` (the layout
    compiled quick paths are called with directly; its values are checked by the compiled
    path) and two float tolerances >= 0 (what the general checks accept at once)."""
    return (type(target) is _ND and type(position_tol) is float and position_tol >= 0.0
            and type(orientation_tol) is float and orientation_tol >= 0.0
            and target.shape == (4, 4) and (target.dtype is _F64 or target.dtype == _F64)
            and target.flags.carray)  # carray: C-contiguous, aligned and writeable


def _quick_q0_layout(q0: Any) -> bool:
    return bool(type(q0) is _ND and q0.ndim == 1 and _is_f64(q0) and q0.flags.carray)


def quick_q0(q0: Array | None, dof: int) -> bool:
    """Whether a ``q0`` :func:`quick_request` admitted fits a quick path: None, or
    ``(dof,)`` with finite values (anything else: the general path names the error)."""
    return q0 is None or (q0.shape[0] == dof and all(map(math.isfinite, q0.tolist())))


_F64 = np.dtype(np.float64)
_ND = np.ndarray


def _is_f64(a: Array) -> bool:
    """``a.dtype`` is native float64: numpy's own dtype object, or an equal one (an array
    from pickle, e.g. through multiprocessing, carries its own)."""
    return a.dtype is _F64 or a.dtype == _F64


def quick_strategy(robot: Robot, strategy: Any, attr: str) -> Strategy | None:
    """The strategy whose ``attr`` (``"quick"`` / ``"quick_all"``) serves a request with
    ``strategy`` (None / ``"auto"``: the first of the order :meth:`Robot.ik` or
    :meth:`Robot.ik_all` uses), or None when the general path must run. Memoised per
    chain (and registry generation)."""
    if strategy is not None and not isinstance(strategy, str):
        return None
    if not _loaded:
        _load_strategies()
    key = ("dispatch.quick", attr, None if strategy is None else str.__str__(strategy),
           _generation)
    ws = robot.chain.workspace
    try:
        return ws.peek(key)
    except KeyError:
        return ws.get(key, lambda: _quick_strategy(robot, key[2], attr))


def quick_all_of(robot: Robot, strategy: Any) -> Callable[..., IKSolutionSet | None] | None:
    """The ``quick_all`` of the strategy serving ``Robot.ik_all(target, strategy=strategy)``
    (:func:`quick_strategy`), or None, memoised in the chain's workspace under
    :data:`QUICK_ALL_KEY` as ``{strategy: quick_all}`` (the hot path reads that dict
    itself: :func:`r3kin.ik.solutions.quick_all`)."""
    if not _loaded:
        _load_strategies()  # registers: a new key
    strat = quick_strategy(robot, strategy, "quick_all")
    return _remember(robot, QUICK_ALL_KEY, strategy, None if strat is None else strat.quick_all)


_MEMO_TYPES = (str, StrategyName)


def _remember(robot: Robot, key: tuple[str, int], strategy: Any, value: Any) -> Any:
    """``value``, kept for ``strategy`` in the chain's dict under ``key`` when ``strategy``
    is None, a ``str`` or a :class:`StrategyName` (hashable as they compare)."""
    if strategy is None or type(strategy) in _MEMO_TYPES:
        robot.chain.workspace.get(key, dict)[strategy] = value
    return value


def quick_ik(robot: Robot, target: Any, q0: Any, strategy: Any, position_tol: Any,
             orientation_tol: Any) -> IKResult | None:
    """:func:`solve` of a request without options (mode ``pose``) by the strategy's
    ``quick``, or None for the general path: the checks of :func:`quick_request` and the
    strategy's ``quick`` with whether it is the whole request (a failure is then the
    answer) from the chain's memo under :data:`QUICK_KEY` (:func:`quick_of`)."""
    if not (quick_pose(target, position_tol, orientation_tol)
            and (q0 is None or _quick_q0_layout(q0))):
        return None
    try:
        run, alone = robot.chain.workspace.peek(QUICK_KEY)[strategy]
    except (KeyError, TypeError):  # not memoised yet; an unhashable strategy
        run, alone = quick_of(robot, strategy)
    if run is None:
        return None
    res: IKResult | None = run(robot, target, q0, position_tol, orientation_tol)
    # a failure is the answer only when no later strategy would be tried
    return res if res is not None and (res.success or alone) else None


def quick_of(robot: Robot, strategy: Any) -> tuple[Callable[..., IKResult | None] | None,
                                                   bool]:
    """The ``quick`` of the strategy serving ``Robot.ik(target, strategy=strategy)``
    (:func:`quick_strategy`; None: none) and whether it is the whole request, memoised
    like :func:`quick_all_of` under :data:`QUICK_KEY`."""
    if not _loaded:
        _load_strategies()
    strat = quick_strategy(robot, strategy, "quick")
    return _remember(robot, QUICK_KEY, strategy, (None, False) if strat is None else
                     (strat.quick, len(chain_of(robot, strategy)) == 1))


def _quick_strategy(robot: Robot, strategy: str | None, attr: str) -> Strategy | None:
    if robot.dof == 0:
        return None
    try:
        if attr == "quick":
            strat = _pick(robot, strategy)
        else:
            from .solutions import _pick_all

            strat = _pick_all(robot, strategy, "all_solutions")
    except ValueError:  # the general path raises it
        return None
    return strat if getattr(strat, attr) is not None else None


def _load_strategies() -> None:
    global _loaded
    if _loaded:
        return
    for mod in _STRATEGY_MODULES:
        try:
            importlib.import_module(f"r3kin.ik.strategies.{mod}")
        except ModuleNotFoundError as exc:
            if exc.name != f"r3kin.ik.strategies.{mod}":
                raise
    _loaded = True  # every module imported (and registered): no look-up per request


_loaded = False


def prepare(robot: Robot, target: ArrayLike, q0: ArrayLike | None, strategy: Any, mode: Any,
            position_tol: Any, orientation_tol: Any, ndim: int | None = None
            ) -> tuple[dict[str, Any], str | None, Array, Array | None]:
    """A checked request: the common keywords, the strategy name (None: auto), the targets
    (``ndim`` 2 or 3 when only one of ``(4, 4)`` / ``(N, 4, 4)`` is accepted) and ``q0``."""
    _load_strategies()
    common = common_options(mode, position_tol, orientation_tol)
    name = None if strategy is None else word(strategy, "strategy")
    t = check_target(target, common["mode"])
    if ndim is not None and t.ndim != ndim:
        want = "one `target` of shape (4, 4)" if ndim == 2 else "targets of shape (N, 4, 4)"
        raise ValueError(f"Expected {want}, got {t.shape}")
    q0a = check_q0(robot, q0, t.shape[0] if t.ndim == 3 else None)
    return common, name, t, q0a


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
    """Solve IK for one target ``(4, 4)`` or a batch ``(N, 4, 4)``; see :meth:`Robot.ik`.

    Raises ``TypeError`` for an option none of the strategies run declares (or a value of
    the wrong kind), ``ValueError`` for an invalid target, ``q0``, tolerance, mode or
    strategy name. An empty batch ``(0, 4, 4)`` gives an empty result; a table without
    joints gives the verdict of its one fixed pose (strategy ``"none"``).
    """
    if not options and isinstance(mode, str) and mode == "pose":
        res = quick_ik(robot, target, q0, strategy, position_tol, orientation_tol)
        if res is not None:
            return res
    return solve_general(robot, target, q0, strategy, mode, position_tol, orientation_tol,
                         options)


def solve_general(robot: Robot, target: ArrayLike, q0: ArrayLike | None, strategy: Any,
                  mode: Any, position_tol: Any, orientation_tol: Any,
                  options: dict[str, Any]) -> IKResult:
    """:func:`solve` without its quick path (:meth:`Robot.ik` after :func:`quick_ik`)."""
    common, name, t, q0a = prepare(robot, target, q0, strategy, mode, position_tol,
                                   orientation_tol)
    chain = chain_of(robot, name)
    per = _options.check(options, [(s.name, s.options) for s in chain])
    trivial = nothing_to_solve(robot, t, common)
    if trivial is not None:
        return trivial
    if t.ndim == 3:
        return _solve_batch(chain, robot, t, q0a, common, per)
    return _solve_single(chain, robot, t, q0a, common, per)


def chain_of(robot: Robot, strategy: str | None) -> list[Strategy]:
    """The strategies a request runs (for a table without joints: the ones whose options
    it may name)."""
    if robot.dof == 0:
        if strategy is not None and strategy != "auto":
            return [_known(strategy)]
        return sorted((s for s in STRATEGIES.values() if s.priority is not None),
                      key=lambda s: s.priority or 0)
    # The strategies per chain (each applies() costs ~1 us, the auto order ~10 us),
    # memoised until the registry changes; a request that raises (unknown strategy, one
    # that does not apply, none applies) raises every time (nothing is kept).
    named = strategy is not None and strategy != "auto"
    key = ("dispatch.chain", strategy if named else None, _generation)
    ws = robot.chain.workspace
    try:
        chain: list[Strategy] = ws.peek(key)
    except KeyError:
        chain = ws.get(key, lambda: [_pick(robot, strategy)] if named else _auto_chain(robot))
    return chain


def nothing_to_solve(robot: Robot, t: Array, common: dict[str, Any]) -> IKResult | None:
    """The result of a request no solver needs to run for: an empty batch, or a table
    without joints (its one pose measured against ``t``); else None."""
    if not (robot.dof == 0 or (t.ndim == 3 and t.shape[0] == 0)):
        return None
    none = StrategyName.NONE
    if t.ndim == 3 and t.shape[0] == 0:
        z = np.zeros(0)
        return IKResult(np.zeros((0, robot.dof)), z.astype(bool), z, z.copy(),
                        np.zeros(0, dtype=np.int64), none, [], z.astype(bool), {"strategy": []})
    q = np.zeros((*t.shape[:-2], 0))
    iters = 0 if q.ndim == 1 else np.zeros(q.shape[0], dtype=np.int64)
    res = verdict(none, robot, SolverOutput(q=q, iterations=iters, reason="converged"), t,
                  common)
    why = "the table has no joints: its one TCP pose misses the target"
    if q.ndim == 1:
        return res if res.success else replace(res, reason=f"{why} ({res.reason})")
    return replace(res, reason=[r if ok else f"{why} ({r})"
                                for r, ok in zip(res.reason, res.success)])


def _solve_single(chain: list[Strategy], robot: Robot, t: Array, q0: Array | None,
                  common: dict[str, Any], per: dict[str, dict[str, Any]]) -> IKResult:
    """Try the strategies in order; the first success wins, else the closest answer."""
    best: IKResult | None = None
    tried: list[str] = []
    for strat in chain:
        out = strat.solve(robot, t, q0, **common, **per[strat.name])
        if out.unsolved is not None:
            out = run_fallback(strat, robot, t, q0, common, per[strat.name], out)
        res = verdict(strat.name, robot, out, t, common)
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


def run_fallback(strat: Strategy, robot: Robot, t: Array, q0: Array | None,
                 common: dict[str, Any], options: dict[str, Any],
                 out: SolverOutput) -> SolverOutput:
    """The targets ``out`` leaves (``out.unsolved``) solved by ``strat.fallback``, merged
    into ``out`` and marked as the fallback's (``solver``); a reason gets
    ``" (numeric fallback)"`` where the strategy answered the other targets itself."""
    if strat.fallback is None:
        raise RuntimeError(f"strategy {strat.name!r} left targets unsolved without a fallback")
    fb = STRATEGIES[strat.fallback]
    opts = {k: v for k, v in options.items() if k in fb.options}
    note = f" ({fb.name} fallback)"
    if t.ndim == 2:  # one target
        sub = fb.solve(robot, t, q0, **common, **opts)
        if out.unsolved is True:
            return replace(sub, solver=fb.name, unsolved=None)
        return replace(sub, reason=str(sub.reason) + note, solver=fb.name, unsolved=None,
                       info={**out.info, **sub.info})
    n = t.shape[0]
    if out.unsolved is True:
        sub = _run_batch(fb, robot, t, q0, common, opts)
        return replace(sub, solver=fb.name, unsolved=None)
    rows = np.asarray(out.unsolved, dtype=np.intp)
    sub_q0 = q0[rows] if q0 is not None and q0.ndim == 2 else q0
    sub = _run_batch(fb, robot, t[rows], sub_q0, common, opts)
    q = np.array(out.q, dtype=float)
    iters = np.array(out.iterations).copy()
    reasons = list(out.reason)
    q[rows] = sub.q
    iters[rows] = sub.iterations
    for j, i in enumerate(rows.tolist()):
        reasons[i] = str(sub.reason[j]) + note
    names: list[str | None] = [solver_of(out, i) for i in range(n)]
    for i in rows.tolist():
        names[i] = fb.name
    return replace(out, q=q, iterations=iters, reason=reasons, solver=names,  # type: ignore[arg-type]
                   measured=None, unsolved=None)


def _run_batch(strat: Strategy, robot: Robot, t: Array, q0: Array | None,
               common: dict[str, Any], options: dict[str, Any]) -> SolverOutput:
    if strat.batch is not None:
        out = strat.batch(robot, t, q0, **common, **options)
        if out.unsolved is not None:
            out = run_fallback(strat, robot, t, q0, common, options, out)
        return out
    q0s = None if q0 is None else np.broadcast_to(q0, (t.shape[0], robot.dof))
    outs = [strat.solve(robot, t[i], None if q0s is None else q0s[i], **common, **options)
            for i in range(t.shape[0])]
    solvers = [solver_of_one(o) for o in outs]
    return SolverOutput(
        q=np.array([o.q for o in outs]).reshape(t.shape[0], robot.dof),
        iterations=np.array([o.iterations for o in outs]),
        reason=[o.reason for o in outs],
        info={"per_target": [o.info for o in outs]},
        solver=None if all(s is None for s in solvers) else [s or strat.name for s in solvers],
    )


def _solve_batch(chain: list[Strategy], robot: Robot, t: Array, q0: Array | None,
                 common: dict[str, Any], per: dict[str, dict[str, Any]]) -> IKResult:
    """Batched :func:`_solve_single`: each later strategy gets only the targets still failing."""
    first = verdict(chain[0].name, robot,
                    _run_batch(chain[0], robot, t, q0, common, per[chain[0].name]), t, common)
    if len(chain) == 1 or np.all(first.success):
        return first
    q = first.q.copy()
    ok, pos, rot, inside = (np.array(first.success), np.array(first.position_error),
                            np.array(first.orientation_error), np.array(first.within_limits))
    iters = np.array(first.iterations)
    reasons = [f"{chain[0].name}: {r}" for r in first.reason]
    names = np.array(first.info["strategy"], dtype=object)
    pending = np.flatnonzero(~ok)
    for strat in chain[1:]:
        sub_q0 = q0[pending] if q0 is not None and q0.ndim == 2 else q0
        res = verdict(strat.name, robot, _run_batch(strat, robot, t[pending], sub_q0, common,
                                                    per[strat.name]), t[pending], common)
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
        inside[take], iters[take] = res.within_limits[better], np.asarray(res.iterations)[better]
        names[take] = np.array(res.info["strategy"], dtype=object)[better]
        pending = np.flatnonzero(~ok)
        if pending.size == 0:
            break
    used = set(names.tolist())
    name = strategy_name(names[0]) if len(used) == 1 else StrategyName.MIXED
    return IKResult(q, ok, pos, rot, iters, name, reasons, inside,
                    {"strategy": names.tolist(), "tried": [s.name for s in chain]})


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


def _known(strategy: str) -> Strategy:
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown IK strategy {strategy!r}; available: "
                         f"{', '.join(sorted(STRATEGIES)) or 'none'}")
    return STRATEGIES[strategy]


def _pick(robot: Robot, strategy: str | None) -> Strategy:
    if strategy is not None and strategy != "auto":
        strat = _known(strategy)
        if not strat.applies(robot):
            usable = [s.name for s in STRATEGIES.values() if s.applies(robot)]
            raise ValueError(f"IK strategy {strategy!r} ({strat.description}) does not apply "
                             f"to robot {robot.name!r}; strategies that do: "
                             f"{', '.join(usable) or 'none'}")
        return strat
    return _auto_chain(robot)[0]
