"""Every IK solution of 6-axis arms without a closed form, by a 1-D search over joint 1
(docs/ik-search.md has the method step by step and what it guarantees).

For a 6R chain whose axes 5 and 6 meet in a point ``P`` (or, read backwards from the tool,
whose axes 1 and 2 meet) but which has neither three parallel axes nor a spherical wrist,
the target fixes ``p* = T* M^-1 P``. With joint 1 at a trial angle ``t``, joints 2-4 place
``P`` there in closed form (``"parallel-23"``, ``"intersect-12"``, ``"intersect-23"``: two
subproblems with two roots each, 4 *position branches*); joints 5 and 6 then reach the
remaining rotation ``G(t)`` only where ``f(t) = h5 . G(t) h6 - h5 . h6 = 0``. The roots of
``f`` per branch over one turn of joint 1 (grid of ``step``, default 2 deg, plus branch
ends, narrow windows and near-double roots; one compiled kernel,
:mod:`.search_kernel`), then joints 5 and 6 by two rotation subproblems and a Newton step,
FK-checked. Up to 16 solutions, labelled ``"shoulder=± elbow=± root=k"``. Not a proof of
completeness: two roots closer than the refinements resolve can merge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ... import kernels
from ...chain import per_chain
from ...geometry import common_normal, line_meet
from ...kernels.lm import polish_rows
from ..dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    hand_over,
    left_to_fallback,
    one_target,
    register,
)
from ..families.structure import GEOMETRY_TOL, home_axes, home_pose, six_rotary, structure
from ..limits import wrap_into_limits
from ..options import Option
from ..reduction import distinct_slots, inverse_poses
from . import search_kernel

if TYPE_CHECKING:
    from ..model import Array
    from ..model import RobotModel as Robot


STEP = math.radians(2.0)
ROOTS = search_kernel.ROOTS
NEWTON_STEPS = 3


@dataclass(frozen=True, eq=False)
class Searchable:
    """A 6R chain read as ``h`` (6, 3), ``o`` (6, 3) (home axes and points on them, m) and
    home tool ``m`` (4, 4), forwards or ``backwards`` (axes reversed and negated, target
    ``M T*^-1``, home I); ``p`` (3,) the meeting point of axes 5 and 6; ``case`` how joints
    2-4 place it; ``c`` (3,) their meeting point (intersect cases)."""

    backwards: bool
    h: Array
    o: Array
    m: Array
    home: Array  # the robot's own home tool pose (4, 4)
    p: Array
    case: str
    c: Array


def searchable(robot: Robot) -> Searchable | None:
    """The 1-D search form of ``robot``'s chain, or None (see the module docstring)."""
    if robot.dof != 6 or structure(robot) is not None:
        return None  # a closed form: the analytic strategy
    return _searchable(robot.chain)


@per_chain
def _searchable(chain: Any) -> Searchable | None:
    if not six_rotary(chain):
        return None
    h, o = home_axes(chain)
    m = home_pose(chain)
    tol = GEOMETRY_TOL
    i, j = np.triu_indices(6, 1)
    _, _, dist, par = common_normal(o[i], h[i], o[j], h[j], tol)
    if np.any(par & (dist <= tol)):
        return None  # two joints on one axis line: fewer than 6 degrees of freedom
    for backwards in (False, True):
        hh, oo = (-h[::-1], o[::-1]) if backwards else (h, o)
        home = np.eye(4) if backwards else m
        p = line_meet(oo[4], hh[4], oo[5], hh[5], tol)
        if p is None:
            continue
        par23 = np.linalg.norm(np.cross(hh[1:3], hh[2:4]), axis=1) < tol
        if par23[0] and not par23[1]:
            return Searchable(backwards, hh, oo, home, m, p, "parallel-23", np.zeros(3))
        for case, (a, b) in (("intersect-12", (1, 2)), ("intersect-23", (2, 3))):
            c = line_meet(oo[a], hh[a], oo[b], hh[b], tol)
            if c is not None:
                return Searchable(backwards, hh, oo, home, m, p, case, c)
    return None


def _sub_targets(s: Searchable, targets: Array) -> Array:
    if not s.backwards:
        return targets
    return s.home @ inverse_poses(targets)


def raw_solutions(robot: Robot, targets: Array, step: float = STEP) -> tuple[Array, Array]:
    """Unpolished solutions of ``targets`` (N, 4, 4): source joint values
    ``(N, 4 * ROOTS, 6)`` in slots (branch, root in order of joint 1) and which slots hold
    one ``(N, 4 * ROOTS)`` (the compiled search of :mod:`r3kin.ik.strategies.search_kernel`)."""
    s = searchable(robot)
    if s is None:
        raise ValueError(f"robot {robot.name!r} has no 1-D search form")
    if not step > 0:
        raise ValueError(f"Expected a positive search `step` (rad), got {step}")
    targets = np.asarray(targets, float)
    n = targets.shape[0]
    grid = np.linspace(-math.pi, math.pi, max(8, math.ceil(2 * math.pi / step)) + 1)
    out, have = search_kernel.run(s.case, s.h, s.o, s.c, s.p, s.m, _sub_targets(s, targets),
                                  grid)
    theta = out[..., ::-1] if s.backwards else out  # the six in the arm's own order
    ch = robot.chain
    q = (theta - ch.offset) * ch.sign
    return q.reshape(n, 4 * ROOTS, 6), have.reshape(n, 4 * ROOTS)


def _labels(s: Searchable) -> tuple[str, ...]:
    names = ("shoulder", "elbow")
    out = []
    for sh in (1, -1):
        for el in (1, -1):
            signs = " ".join(f"{n}={'+' if v > 0 else '-'}" for n, v in zip(names, (sh, el)))
            out += [f"{signs} root={k}" for k in range(ROOTS)]
    return tuple(out)


def solutions(robot: Robot, targets: Array, q0: Array | None = None, *, step: float = STEP,
              **opts: Any) -> tuple[Array, Array, Array, Array, Array]:
    """Polished, FK-checked solutions of ``targets`` (N, 4, 4) in fixed slots:
    ``q`` (N, S, 6), converged (N, S) (duplicates masked), within limits (N, S), and the
    FK errors (N, S) (m, rad); ``q0`` picks the representatives modulo 2 pi."""
    targets = np.asarray(targets, float)
    n = targets.shape[0]
    q, have = raw_solutions(robot, targets, step)
    ref = None if q0 is None else np.broadcast_to(q0, (n, robot.dof))[:, None, :]
    q = wrap_into_limits(q, robot, ref)
    ptol = opts.get("position_tol", DEFAULT_POSITION_TOL)
    rtol = opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL)
    s = q.shape[1]
    rows = np.flatnonzero(have.reshape(-1))
    flat = q.reshape(n * s, 6)
    tk = targets[rows // s]
    qn = _newton(robot, flat[rows], tk)
    perr, aerr = _errors(robot, qn, tk)
    moved = np.max(np.abs(qn - flat[rows]), axis=1) if rows.size else np.zeros(0)
    good = (perr <= ptol) & (aerr <= rtol) & (moved <= 0.1)
    if rows.size:
        qn = wrap_into_limits(qn, robot, None if ref is None else
                                       np.repeat(ref[:, 0], s, axis=0)[rows])
    flat = flat.copy()
    flat[rows] = qn
    conv = np.zeros(n * s, dtype=bool)
    conv[rows] = good
    pe = np.full(n * s, np.inf)
    ae = np.full(n * s, np.inf)
    pe[rows], ae[rows] = perr, aerr
    q = flat.reshape(n, s, 6)
    conv = conv.reshape(n, s)
    conv &= distinct_slots(q, conv, robot.is_rotary)
    inside = np.all((q >= robot.limits[:, 0]) & (q <= robot.limits[:, 1]), axis=2)
    return q, conv, inside, pe.reshape(n, s), ae.reshape(n, s)


def _errors(robot: Robot, q: Array, targets: Array) -> tuple[Array, Array]:
    """FK position (m) and orientation (rad) errors of the rows of ``q`` (M, 6) against
    ``targets`` (M, 4, 4) (the verdict's compiled measurement; inf for a non-finite row)."""
    out = np.full((q.shape[0], 3), np.inf)
    fin = np.all(np.isfinite(q), axis=1)
    rows = np.flatnonzero(fin)
    part = np.empty((rows.size, 3))
    kernels.measure_batch(np.ascontiguousarray(q[rows]), np.ascontiguousarray(targets[rows]),
                          robot.chain.model, robot.limits, 0, part)
    out[rows] = part
    return out[:, 0], out[:, 1]


def _newton(robot: Robot, q: Array, targets: Array) -> Array:
    """Up to :data:`NEWTON_STEPS` Gauss-Newton steps (:func:`r3kin.kernels.lm.polish_rows`,
    every joint free) on the rows of ``q`` (M, 6) within 1e-4 of their targets
    (M, 4, 4)."""
    out = np.empty(q.shape)
    polish_rows(robot.chain.model, -1, np.ascontiguousarray(q, dtype=float),
                np.ascontiguousarray(targets, dtype=float), NEWTON_STEPS, 1e-4, out)
    return out


# ---------------------------------------------------------------------------------------
# The strategy
# ---------------------------------------------------------------------------------------


def solve_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                mode: str = "pose", step: float = STEP, silhouette: str | None = None,
                **options: Any) -> SolverOutput:
    """``N`` targets ``(N, 4, 4)``: the solution nearest ``q0`` (or the named
    ``silhouette``) within limits; the others go to :mod:`numeric`."""
    if mode != "pose" or options.get("fixed"):
        return left_to_fallback(robot, targets)  # the fallback's (numeric)
    s = searchable(robot)
    assert s is not None
    targets = np.asarray(targets, float)
    n = targets.shape[0]
    labels = _labels(s)
    q, conv, inside, _, _ = solutions(robot, targets, q0, step=step, **options)
    usable = conv & inside
    if silhouette is not None:
        if silhouette not in labels:
            raise ValueError(f"unknown silhouette {silhouette!r}; expected one of {labels}")
        usable &= np.array([lab == silhouette for lab in labels])
    cost = np.zeros(usable.shape) if q0 is None else \
        np.sum((q - np.broadcast_to(q0, (n, 6))[:, None, :]) ** 2, axis=2)
    cost = np.where(usable, cost, np.inf)
    pick = np.argmin(cost, axis=1)
    found = np.isfinite(cost[np.arange(n), pick])
    out_q = q[np.arange(n), pick]
    reasons = ["converged" if f else "" for f in found]
    iters = np.zeros(n, dtype=np.int64)
    miss = np.flatnonzero(~found)
    if silhouette is not None:
        for t in miss:
            reasons[t] = f"silhouette {silhouette!r} has no solution within limits"
    sil = [labels[p] if f else "" for p, f in zip(pick, found)]
    out = SolverOutput(q=out_q, iterations=iters, reason=reasons, info={"silhouette": sil})
    return hand_over(out, miss) if silhouette is None else out


#: One target ``(4, 4)``: :func:`solve_batch` with ``N = 1``.
solve_one = one_target(solve_batch)


def all_solutions(robot: Robot, target: Array, q0: Array | None = None, *,
                  step: float = STEP, **options: Any) -> list[SolverOutput]:
    """Every solution of one target found by the search, labelled; within limits or not."""
    s = searchable(robot)
    assert s is not None
    labels = _labels(s)
    q, conv, _, pe, ae = solutions(robot, np.asarray(target, float)[None],
                                   None if q0 is None else np.asarray(q0, float)[None],
                                   step=step, **options)
    return [SolverOutput(q=q[0, k], iterations=0, reason="converged",
                         info={"silhouette": labels[k], "structure": f"1-D search ({s.case})"},
                         measured=(float(pe[0, k]), float(ae[0, k])))
            for k in np.flatnonzero(conv[0])]


def all_solutions_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                        step: float = STEP, **options: Any) -> SolverOutput:
    """Every solution of ``N`` targets in ``4 * ROOTS`` slots (see :func:`solutions`)."""
    s = searchable(robot)
    assert s is not None
    q, conv, _, pe, ae = solutions(robot, targets, q0, step=step, **options)
    return SolverOutput(q=q, iterations=0, reason="converged",
                        info={"candidate": conv, "labels": _labels(s),
                              "structure": f"1-D search ({s.case})"},
                        measured=(pe, ae))


def _applies(robot: Robot) -> bool:
    return searchable(robot) is not None


#: The options of ``search``; besides these it takes numeric's, for the targets it hands
#: to ``numeric`` (no solution within limits, a mode other than ``pose``, ``fixed``).
OPTIONS: dict[str, Option] = {
    "step": Option("float", STEP, "grid step of the joint-1 root search (rad)"),
    "silhouette": Option("str", None, "one slot label, e.g. 'shoulder=+ elbow=- root=0' "
                         "(no numeric fallback)"),
}


register(Strategy(
    name="search",
    solve=solve_one,
    applies=_applies,
    batch=solve_batch,
    priority=110,  # after numeric for ik (~30 ms per single target); first for ik_all
    all_priority=60,
    description="6-axis arms with axes 5 and 6 meeting (or 1 and 2) but no closed form: "
                "joints 2-6 in closed form per joint-1 angle, 1-D root search; every "
                "solution",
    all_solutions=all_solutions,
    all_batch=all_solutions_batch,
    options=OPTIONS,
    fallback="numeric",
))
