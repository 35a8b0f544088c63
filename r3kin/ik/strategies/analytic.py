"""Closed-form IK of 6-axis arms whose NVO geometry allows it, every solution labelled.

The structure is read from the chain at mechanical zero (home axes ``h_j`` and a point
``o_j`` on each axis), never from the robot's name:

* ``"three-parallel"`` (UR-type): axes 2, 3, 4 parallel and axes 5, 6 intersecting
  (1-based). The component of the wrist point along the parallel axes fixes joint 1
  (2 roots), the tool axis along them fixes joint 5 (2 roots), then joint 6, the sum of
  joints 2-4 and a planar two-link problem (2 roots): up to 8 solutions.
* ``"spherical-wrist"`` (Puma/KUKA/ABB/Jaco-type): axes 4, 5, 6 meet in one point W, and
  the wrist centre is placed by joints 1-3, solvable in closed form when axes 2 and 3 are
  parallel, or axes 1 and 2 intersect, or axes 2 and 3 intersect (4 roots); the wrist
  orientation has 2 roots: up to 8 solutions.
* otherwise the families of :mod:`r3kin.ik.families` that come last (kind = the
  family's): ``"spherical-general"``, ``"shoulder-general"`` (subproblem 5),
  ``"three-inner-parallel"`` (subproblem 6) and the mirrored three-parallel ones.

The steps are the subproblem chains of :mod:`r3kin.ik.families` (Paden–Kahan / IK-Geo
subproblems of :mod:`r3kin.geometry`, compiled, looping over the targets; N = 1 for a
single target). The candidate handling is one compiled loop as well
(:mod:`r3kin.ik.families.candidates`, single target and batch the same code): each
candidate is checked by FK; a near one above 99 % of the tolerances takes a Gauss-Newton
step and, if still above, is re-solved for the target compensated by its FK error and
polished by Newton steps (so the FK-measured error reaches the requested tolerance,
1e-12 m / 1e-12 rad if asked); each is labelled by its silhouette, e.g.
``"shoulder=+ elbow=- wrist=+"`` (the sign of the root taken in each two-root step;
``info["branch"]`` holds the three signs). Joint values are mapped into the limits modulo
2 pi (nearest ``q0``, else nearest 0). See ``docs/ik-general.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from ...kernels import threads
from ...kernels._jit import entry_point
from ..dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    hand_over,
    left_to_fallback,
    register,
    solver_of,
    unsolved_of,
)
from ..families import BRANCHES, candidates
from ..families.structure import DUPLICATE_TOL, Structure, family_of, structure
from ..model import Array
from ..options import Option
from ..result import IKResult, IKSolutionSet, converged_reasons
from ..verdict import MAX_COORDINATE, quick_result, strategy_name

if TYPE_CHECKING:
    from ..model import RobotModel as Robot


#: Newton polish steps of a closed-form root (the default of ``polish_iterations``).
POLISH = 2


def _label(signs: Array) -> str:
    names = ("shoulder", "elbow", "wrist")
    return " ".join(f"{n}={'+' if s > 0 else '-'}" for n, s in zip(names, signs))


@dataclass(frozen=True, eq=False)
class _Setup:
    """The compiled candidate pipeline's constant arguments for one robot (built once, in
    the chain's Workspace): family kind code, axes ``h`` (6, 3), offsets ``p`` (7, 3), the
    TCP's home rotation transposed (3, 3), the chain model, per joint offset / sign /
    limits ``joint`` (4, dof) and the rotary mask (dof,) (1.0 / 0.0)."""

    st: Structure
    kind: int
    h: Array
    p: Array
    home_t: Array
    model: Array
    joint: Array
    rotary: Array
    zero: Array  # the reference without q0 (1, dof)
    pack: Array  # everything above in one array (candidates.pack): the kernels' argument
    info: MappingProxyType[str, Any]  # the shared info of quick_all's sets
    rows: tuple[int, int]  # the shape of quick_all's rows: 8 slots, q (dof) + two errors
    one_row: tuple[int, int]  # quick_one's: (1, dof + 2)
    dof: int
    patterns: dict[int, dict[str, Any]] = field(default_factory=dict)  # quick_all's
    #: the compiled single-target entries (:func:`_entry`), filled on first use
    entries: dict[str, Callable[..., Any]] = field(default_factory=dict)


#: The Workspace key of :func:`_setup` (read directly by the quick paths).
_KEY = ("analytic.setup",)


def _setup(robot: Robot) -> _Setup:
    """The chain's :class:`_Setup`, built on first use."""
    ws = robot.chain.workspace
    try:
        s: _Setup = ws.peek(_KEY)
    except KeyError:
        s = ws.get(_KEY, lambda: _build_setup(robot))
    return s


def _build_setup(robot: Robot) -> _Setup:
    st = structure(robot)
    assert st is not None
    fam = family_of(st)
    ch = robot.chain
    lim = robot.limits
    joint = np.ascontiguousarray(np.vstack([ch.offset, ch.sign, lim[:, 0], lim[:, 1]]))
    kind = candidates.KIND_CODES[fam.kind]
    home_t = np.ascontiguousarray(st.m[:3, :3].T)
    rotary = np.ascontiguousarray(robot.is_rotary, dtype=float)
    return _Setup(st, kind, fam.H, fam.P, home_t, ch.model, joint, rotary,
                  np.zeros((1, robot.dof)),
                  candidates.pack(kind, fam.H, fam.P, home_t, joint, rotary, DUPLICATE_TOL,
                                  MAX_COORDINATE),
                  MappingProxyType({"structure": st.kind}), (8, robot.dof + 2),
                  (1, robot.dof + 2), robot.dof)


def _entry(s: _Setup) -> Callable[..., Any]:
    """The compiled single-target entry (:func:`r3kin.ik.families.candidates.one`) for the
    chain of ``s``, called directly by
    the quick paths with ``(op, pack, model, target, ptol, rtol, iterations, out)`` (fixed
    types: :func:`r3kin.ik.dispatch.quick_pose` and the setup), memoised in ``s``."""
    run = s.entries.get("one")
    if run is None:
        run = s.entries["one"] = entry_point(candidates.one, _ALL, s.pack, s.model, np.eye(4),
                                             1.0, 1.0, POLISH, np.empty(s.rows))
    return run


def _candidates(robot: Robot, targets: Array, q0: Array | None, opts: dict[str, Any],
                first: bool = False) -> tuple[Array, Array, Array, Array, Array, Array]:
    """Checked candidates ``(N, 8, dof)`` of targets ``(N, 4, 4)``, converged flags
    ``(N, 8)``, the FK position / orientation errors ``(N, 8)`` of exactly the ``q``
    returned, the first-of-its-duplicates flags and the within-limits flags ``(N, 8)``:
    one compiled loop over the targets
    (:func:`r3kin.ik.families.candidates.candidates`; ``first``: only up to each target's
    first converged slot within the limits)."""
    s = _setup(robot)
    t = np.ascontiguousarray(targets, dtype=float)
    n, dof = t.shape[0], robot.dof
    ref = s.zero if q0 is None else np.ascontiguousarray(
        np.asarray(q0, dtype=float).reshape(-1, dof))
    ptol = float(opts.get("position_tol", DEFAULT_POSITION_TOL))
    rtol = float(opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL))
    q = np.empty((n, 8, dof))
    conv, keep, inside = np.empty((3, n, 8), dtype=np.bool_)
    perr, aerr = np.empty((2, n, 8))
    # Python threads over parts of the batch (the kernel drops the GIL): numba's own
    # (OpenMP) threads made this loop 1-10x slower than the serial one on the shared 2-core
    # machine and compile the closed forms' tree once more (docs/ik-general.md).
    polish = int(opts.get("polish_iterations", POLISH))
    many = ref.shape[0] > 1

    def run(lo: int, hi: int) -> None:
        candidates.batch(s.pack, s.model, t[lo:hi], ref[lo:hi] if many else ref, ptol, rtol,
                       polish, q[lo:hi], conv[lo:hi], perr[lo:hi], aerr[lo:hi], keep[lo:hi],
                       inside[lo:hi], first)

    threads.split(n, run)
    return q, conv, perr, aerr, keep, inside


def quick_all(robot: Robot, target: Array, position_tol: float, orientation_tol: float
              ) -> IKSolutionSet | None:
    """``Robot.ik_all`` of one C-contiguous float pose ``target`` (4, 4), default options,
    without ``q0``: every solution and its verdict from one compiled call
    (:func:`r3kin.ik.families.candidates.one` with ``ALL``: the kept rows and their
    pattern), held as the arrays of an :class:`IKSolutionSet` (no per-solution object is
    built here); the same results as :func:`all_solutions` +
    :func:`r3kin.ik.solutions.solve_all`. None
    when the target is not a valid pose (the general path names the error)."""
    try:  # _setup inlined: this is the single-target hot path
        s: _Setup = robot.chain.workspace.peek(_KEY)
    except KeyError:
        s = _setup(robot)
    out = _empty(s.rows)
    run = s.entries.get("one") or _entry(s)
    code = run(_ALL, s.pack, s.model, target, position_tol, orientation_tol, POLISH, out)[0]
    if code < 0:
        return None
    # The kept slots and which are inside the limits (= success for a kept slot): one of
    # few patterns per arm, each set up once.
    # The set keeps the rows and makes q and the errors on first access (views of them).
    return _of_rows(out, s.patterns.get(code) or _pattern(s, code))


_empty = np.empty
_of_rows = IKSolutionSet.of_rows
_ALL, _ONE = candidates.ALL, candidates.ONE


def _pattern(s: _Setup, code: int) -> dict[str, Any]:
    """What a set of :func:`quick_all` takes from its slots' pattern ``code`` of the
    :func:`r3kin.ik.families.candidates.one` with ``ALL`` alone (bit ``b``:
    slot ``b`` kept; bit ``8 + b``: inside the limits) on the chain of ``s``: the fields of
    :meth:`IKSolutionSet.of_rows` (success, labels, reasons, each solution's ``info``,
    read-only arrays), memoised there (at most 3**8 patterns; in practice a few per
    arm)."""
    rows = tuple(b for b in range(8) if code >> b & 1)
    inside = [bool(code >> (8 + b) & 1) for b in rows]
    ok, iters = np.array(inside, dtype=np.bool_), np.zeros(len(rows), dtype=np.int64)
    branch = np.array(BRANCHES[list(rows)].reshape(len(rows), 3), dtype=np.int64)
    for a in (ok, iters, branch):
        a.flags.writeable = False
    if len(s.patterns) > 4096:
        s.patterns.clear()
    ok = ok.view()
    p = s.patterns[code] = IKSolutionSet.fields(
        ok, ok, iters.view(), tuple(_LABELS[b] for b in rows), converged_reasons(inside),
        branch.view(), _NAME, s.info,
        tuple({"silhouette": _LABELS[b], "branch": _BRANCH_TUPLES[b], **s.info}
              for b in rows), dof=s.dof)
    return p


def quick_one(robot: Robot, target: Array, q0: Array | None, position_tol: float,
              orientation_tol: float) -> IKResult | None:
    """``Robot.ik`` of one C-contiguous float pose ``target`` (4, 4), default options,
    without ``q0``: the first converged branch within the limits and its FK errors in one
    compiled call (:func:`r3kin.ik.families.candidates.one` with ``ONE``), the result
    :func:`solve_one` + the
    verdict give. None when the general path must run (no branch
    qualifies: the numeric fallback; an invalid target, a ``q0``: the general path)."""
    if q0 is not None:
        return None
    try:  # as in quick_all
        s: _Setup = robot.chain.workspace.peek(_KEY)
    except KeyError:
        s = _setup(robot)
    out = _empty(s.one_row)
    run = s.entries.get("one") or _entry(s)
    slot, pe, ae, inside = run(_ONE, s.pack, s.model, target, position_tol, orientation_tol,
                               POLISH, out)
    if slot < 0:
        return None
    res = quick_result(out[0, :s.dof], pe, ae, inside, 0, _NAME, "converged",
                       {"silhouette": _LABELS[slot]}, position_tol, orientation_tol)
    return res if res.success else None


def all_solutions_batch(robot: Robot, targets: Array, q0: Array | None = None,
                        **options: Any) -> SolverOutput:
    """Every solution of ``N`` targets ``(N, 4, 4)`` in 8 slots (branch order of
    :data:`BRANCHES`): ``q`` ``(N, 8, dof)``, ``info["candidate"]`` ``(N, 8)`` (exact root,
    converged, first of its duplicates), ``info["within_limits"]`` ``(N, 8)``, ``measured``
    the FK errors of ``q``; one compiled loop over the targets. The verdict is
    :func:`r3kin.ik.solutions.solve_all_batch`'s."""
    qp, _, perr, aerr, keep, inside = _candidates(robot, np.asarray(targets, float), q0,
                                                  options)
    return SolverOutput(q=qp, iterations=0, reason="converged",
                        info={"candidate": keep, "within_limits": inside,
                              "labels": tuple(_LABELS), "branch": BRANCHES.copy(),
                              "structure": _setup(robot).st.kind},
                        measured=(perr, aerr))


def all_solutions(robot: Robot, target: Array, q0: Array | None = None, *,
                  scalar: bool = True, **options: Any) -> list[SolverOutput]:
    """Every solution of one target, deduplicated, each labelled by its silhouette: the
    batch's compiled loop with N = 1 (``scalar`` is accepted for compatibility; both
    values take that one path)."""
    t = np.asarray(target, dtype=float)
    qp, _, perr, aerr, keep, _ = _candidates(robot, t[None], q0, options)
    kind = _setup(robot).st.kind
    pe, ae = perr[0].tolist(), aerr[0].tolist()
    # The errors are FK's of exactly the q returned: solve_all's verdict uses them.
    return [SolverOutput(q=qp[0, b], iterations=0, reason="converged",
                         info={"silhouette": _LABELS[b], "branch": _BRANCH_TUPLES[b],
                               "structure": kind}, measured=(pe[b], ae[b]))
            for b, k in enumerate(keep[0].tolist()) if k]


def _select(robot: Robot, targets: Array, q0: Array | None, silhouette: str | None,
            opts: dict[str, Any]) -> SolverOutput:
    n = targets.shape[0]
    want = _silhouette_index(silhouette)
    # Without q0 and silhouette the first converged slot within the limits is taken: the
    # slots after it need not be worked out.
    qp, conv, perr, aerr, _, _ = _candidates(robot, targets, q0, opts,
                                             first=q0 is None and want is None)
    s = _setup(robot)
    ref = s.zero if q0 is None else np.ascontiguousarray(
        np.asarray(q0, dtype=float).reshape(-1, robot.dof))
    pick = np.empty(n, dtype=np.int64)
    q = np.empty((n, robot.dof))
    missed = candidates.choose(qp, conv, s.joint, -1 if want is None else want, ref,
                               q0 is not None, pick, q)
    reasons = ["converged"] * n
    iters = np.zeros(n, dtype=np.int64)
    miss = np.flatnonzero(pick < 0) if missed else np.empty(0, dtype=np.intp)
    if missed:
        for t in miss:
            reasons[t] = ""
        if silhouette is None:
            pass  # no closed-form branch within limits converged (near a singular pose,
            # or unreachable within the limits): the dispatcher's fallback (numeric) solves it
        else:
            for t in miss:
                reasons[t] = f"silhouette {silhouette!r} has no solution within limits"
    sil = [_LABELS[p] if p >= 0 else "" for p in pick.tolist()]
    rows, slot = np.arange(n), np.maximum(pick, 0)  # the errors of the q returned
    out = SolverOutput(q=q, iterations=iters, reason=reasons, info={"silhouette": sil},
                       measured=(perr[rows, slot], aerr[rows, slot]))
    return hand_over(out, miss) if silhouette is None else out


def solve_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                silhouette: str | None = None, mode: str = "pose",
                **options: Any) -> SolverOutput:
    """``N`` targets ``(N, 4, 4)``: the polished branch nearest ``q0`` (or the named
    ``silhouette``) within limits; numeric fallback when no branch qualifies."""
    if mode != "pose":
        return left_to_fallback(robot, targets)  # the fallback's (numeric)
    return _select(robot, np.asarray(targets, float), q0, silhouette, options)


def solve_one(robot: Robot, target: Array, q0: Array | None = None, *,
              silhouette: str | None = None, mode: str = "pose", scalar: bool = True,
              **options: Any) -> SolverOutput:
    """One target ``(4, 4)``: :func:`solve_batch` with N = 1 (the same compiled loop;
    ``scalar`` is accepted for compatibility)."""
    out = solve_batch(robot, np.asarray(target, float)[None],
                      None if q0 is None else np.asarray(q0, float)[None],
                      silhouette=silhouette, mode=mode, scalar=scalar, **options)
    m = out.measured
    return SolverOutput(q=out.q[0], iterations=int(np.asarray(out.iterations)[0]),
                        reason=out.reason[0],
                        info={k: v[0] if isinstance(v, list | np.ndarray) else v
                              for k, v in out.info.items()}, solver=solver_of(out, 0),
                        unsolved=unsolved_of(out, 0),
                        measured=None if m is None else (float(m[0][0]), float(m[1][0])))


_LABELS = [_label(b) for b in BRANCHES]
_NAME = strategy_name("analytic")
_BRANCH_TUPLES = [tuple(int(s) for s in b) for b in BRANCHES]


def _silhouette_index(silhouette: str | None) -> int | None:
    if silhouette is None:
        return None
    if silhouette not in _LABELS:
        raise ValueError(f"unknown silhouette {silhouette!r}; expected one of {_LABELS}")
    return _LABELS.index(silhouette)


def _applies(robot: Robot) -> bool:
    return structure(robot) is not None


#: The options of ``analytic``; besides these it takes numeric's, for the targets it hands
#: to ``numeric`` (no branch within limits, or a mode other than ``pose``).
OPTIONS: dict[str, Option] = {
    "silhouette": Option("str", None, "one branch label, e.g. 'shoulder=+ elbow=- wrist=+' "
                         "(no numeric fallback)"),
    "polish_iterations": Option("int", POLISH, "Newton polish steps of each closed-form root"),
    "scalar": Option("bool", True, "ignored (kept for compatibility: one target and a batch "
                     "run the same compiled loop)"),
}


register(Strategy(
    name="analytic",
    solve=solve_one,
    applies=_applies,
    batch=solve_batch,
    priority=50,
    description="closed form (subproblems) for 6-axis arms with three parallel axes and "
                "intersecting axes 5/6, or a spherical wrist; every solution, labelled",
    all_solutions=all_solutions,
    all_batch=all_solutions_batch,
    # ik_all without a strategy: the closed form first, before the parallel-plane snap
    # (priority 20; the same solutions on UR-type arms, an order of magnitude faster).
    all_priority=15,
    options=OPTIONS,
    fallback="numeric",
    quick=quick_one,
    quick_all=quick_all,
))
