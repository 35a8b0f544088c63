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

The steps are the subproblem chains of :mod:`r3kin.ik.families` (Paden–Kahan / IK-Geo
subproblems of :mod:`r3kin.geometry`, one compiled kernel per family looping over the
targets; N = 1 for a single target). Each candidate is checked by FK; one above half the
tolerances is re-solved for the target compensated by its FK error and, if still above,
polished by Newton steps (so the FK-measured error reaches the requested tolerance,
1e-12 m / 1e-12 rad if asked); each is labelled by its silhouette, e.g.
``"shoulder=+ elbow=- wrist=+"`` (the sign of the root taken in each two-root step;
``info["branch"]`` holds the three signs). Joint values are mapped into the limits modulo
2 pi (nearest ``q0``, else nearest 0). See ``docs/ik-general.md``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import kernels, kinematics
from ..chain import per_chain
from ..coupling import has_coupling
from ..kinematics import forward
from . import _kernel, families, numeric
from .dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    handed_to,
    register,
    solver_of,
)
from .options import Option

if TYPE_CHECKING:
    from .model import RobotModel as Robot

#: Arrays of any dtype (float values, bool masks).
Array = NDArray[Any]

#: Geometric tolerance (m, and sine of an angle) for "parallel" and "intersecting" axes.
GEOMETRY_TOL = 1e-9
#: Two candidates closer than this (rad, modulo 2 pi) are the same solution.
DUPLICATE_TOL = 1e-6


# ---------------------------------------------------------------------------------------
# Structure detection
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Structure:
    """What the closed form needs: kind, home axes ``h`` (6, 3), points ``o`` (6, 3) on
    them (m), the wrist point ``w`` (3,), home tool pose ``m`` (4, 4) and, for
    ``"spherical-wrist"``, which position case applies (``"parallel-23"``,
    ``"intersect-12"``, ``"intersect-23"``, 1-based axes)."""

    kind: str
    h: Array
    o: Array
    w: Array
    m: Array
    case: str = ""


def _cross_norm(a: Array, b: Array) -> float:
    return float(np.linalg.norm(np.cross(a, b)))


def _line_meet(o1: Array, h1: Array, o2: Array, h2: Array, tol: float = GEOMETRY_TOL
               ) -> Array | None:
    """Intersection point of two non-parallel lines, or None when they do not meet."""
    n = np.cross(h1, h2)
    nn = float(n @ n)
    if nn < tol**2:
        return None
    d = o2 - o1
    if abs(float(d @ n)) / np.sqrt(nn) > tol:
        return None
    t = float(np.cross(d, h2) @ n) / nn
    return np.asarray(o1 + t * h1, dtype=float)


def _on_line(p: Array, o: Array, h: Array, tol: float = GEOMETRY_TOL) -> bool:
    return float(np.linalg.norm(np.cross(p - o, h))) <= tol


def structure(robot: Robot) -> Structure | None:
    """The closed-form structure of ``robot``'s chain, or None (see the module docstring)."""
    return _structure_cached(robot.chain)


@lru_cache(maxsize=64)
def _structure_cached(chain: Any) -> Structure | None:
    if chain.dof != 6 or not np.all(chain.is_rotary) or has_coupling(chain):
        return None
    h, o = home_axes(chain)
    return detect(h, o, home_pose(chain))


def home_axes(chain: Any) -> tuple[Array, Array]:
    """Home axis directions ``h`` (dof, 3) and a point ``o`` (dof, 3) (m) on each joint's
    axis line, at mechanical zero in the CCR."""
    fwd = forward(chain, kinematics.mechanical_zero(chain))
    rows = chain.joint_row
    return fwd.directions[0, rows], fwd.points[0, rows]  # a joint's row starts on its axis


def home_pose(chain: Any) -> Array:
    """The TCP pose (4, 4) at mechanical zero in the CCR (m)."""
    fwd = forward(chain, kinematics.mechanical_zero(chain))
    m = np.eye(4)
    m[:3, :3] = fwd.rotations[0, -1] @ chain.tool
    m[:3, 3] = fwd.points[0, -1]
    return m


def detect(h: Array, o: Array, m: Array, tol: float = GEOMETRY_TOL) -> Structure | None:
    """The closed-form structure of six rotary axes (home directions ``h`` (6, 3), points
    ``o`` (6, 3) on them, home tool pose ``m`` (4, 4)) as products of exponentials, or
    None; ``tol`` (m, and sine of an angle) for "parallel" and "meet"."""
    par = [_cross_norm(h[i], h[i + 1]) < tol for i in range(5)]
    if par[1] and par[2] and not par[0] and not par[3]:
        w = _line_meet(o[4], h[4], o[5], h[5], tol)
        if w is not None:
            return Structure("three-parallel", h, o, w, m)
    w = _line_meet(o[3], h[3], o[4], h[4], tol)
    if w is not None and _on_line(w, o[5], h[5], tol) and not par[4]:
        if par[1] and not par[0]:
            return Structure("spherical-wrist", h, o, w, m, "parallel-23")
        c = _line_meet(o[0], h[0], o[1], h[1], tol)
        if c is not None:
            o = o.copy()
            o[0] = o[1] = c
            return Structure("spherical-wrist", h, o, w, m, "intersect-12")
        d = _line_meet(o[1], h[1], o[2], h[2], tol)
        if d is not None:
            o = o.copy()
            o[1] = o[2] = d
            return Structure("spherical-wrist", h, o, w, m, "intersect-23")
    return None


# ---------------------------------------------------------------------------------------
# The closed forms: the subproblem chains of r3kin.ik.families (compiled), NVO angles
# (N, 8, 6) and validity (N, 8) in the branch order of BRANCHES.
# ---------------------------------------------------------------------------------------

#: Branch signs (shoulder, elbow, wrist) of the 8 candidates: +1 the first root, -1 the other.
BRANCHES = families.BRANCHES

#: The family of each structure (kind, spherical-wrist case).
_FAMILY_KIND = {("three-parallel", ""): "three-parallel",
                ("spherical-wrist", "parallel-23"): "spherical-parallel",
                ("spherical-wrist", "intersect-12"): "spherical-shoulder",
                ("spherical-wrist", "intersect-23"): "spherical-intersecting"}


_FAMILIES: dict[int, tuple[Structure, families.Family]] = {}


def _family(st: Structure) -> families.Family:
    """The :class:`r3kin.ik.families.Family` of ``st`` (cached by identity): its axes and
    the offsets between the structure's axis points, moved to the wrist point."""
    hit = _FAMILIES.get(id(st))
    if hit is not None and hit[0] is st:
        return hit[1]
    o = st.o.copy()
    o[4] = o[5] = st.w
    if st.kind == "spherical-wrist":
        o[3] = st.w
    pts = np.vstack([o, st.m[:3, 3][None]])
    p = np.ascontiguousarray(np.diff(pts, axis=0, prepend=np.zeros((1, 3))))
    fam = families.Family(_FAMILY_KIND[(st.kind, st.case)], np.ascontiguousarray(st.h), p)
    if len(_FAMILIES) > 64:
        _FAMILIES.clear()
    _FAMILIES[id(st)] = (st, fam)
    return fam


def closed_form_angles(st: Structure, targets: Array) -> tuple[Array, Array]:
    """NVO angles ``(N, 8, 6)`` (rad, branch order of :data:`BRANCHES`) of the six axes of
    ``st`` for TCP ``targets`` (N, 4, 4), and whether every subproblem had an exact root
    (the compiled family kernel of :mod:`r3kin.ik.families`)."""
    t = np.array(targets, dtype=float)
    t[:, :3, :3] = t[:, :3, :3] @ st.m[:3, :3].T  # the product of the six NVO rotations
    return families.solve(_family(st), t)


def closed_form(robot: Robot, targets: Array) -> tuple[Array, Array]:
    """Raw closed-form candidates: source joint values ``(N, 8, 6)`` (unwrapped, before
    polishing) and a flag ``(N, 8)`` that every subproblem had an exact root."""
    st = structure(robot)
    if st is None:
        raise ValueError(f"robot {robot.name!r} has no closed-form structure")
    theta, ok = closed_form_angles(st, targets)
    ch = robot.chain
    q = (theta - ch.offset) * ch.sign
    return q, ok


# ---------------------------------------------------------------------------------------
# Limits modulo 2 pi, polishing, labels
# ---------------------------------------------------------------------------------------


def wrap_into_limits(q: Array, robot: Robot, ref: Array | None = None) -> Array:
    """Shift rotary joint values by multiples of 2 pi into the limits, nearest ``ref``
    (default 0) among the representatives inside; outside when none is
    (:func:`r3kin.kernels.limits.wrap`)."""
    q = np.asarray(q, dtype=float)
    flat = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
    r = (np.zeros((1, q.shape[-1])) if ref is None else
         np.ascontiguousarray(np.broadcast_to(ref, q.shape).reshape(flat.shape)))
    out = np.empty_like(flat)
    kernels.wrap_batch(flat, r, np.ascontiguousarray(robot.limits[:, 0]),
                       np.ascontiguousarray(robot.limits[:, 1]),
                       np.ascontiguousarray(robot.is_rotary), out)
    return out.reshape(q.shape)


def _label(signs: Array) -> str:
    names = ("shoulder", "elbow", "wrist")
    return " ".join(f"{n}={'+' if s > 0 else '-'}" for n, s in zip(names, signs))


def _angle_between(ra: Array, rb: Array) -> Array:
    """Angle (rad) of ``ra rb^T`` for rotations (M, 3, 3), as
    :func:`r3kin.ik._kernel.rotation_error_angle`, without forming the product."""
    # (ra rb^T)_ij = sum_k ra_ik rb_jk: trace and the skew part from elementwise products.
    tr = np.einsum("mik,mik->m", ra, rb)
    vx = np.einsum("mk,mk->m", ra[:, 2], rb[:, 1]) - np.einsum("mk,mk->m", ra[:, 1], rb[:, 2])
    vy = np.einsum("mk,mk->m", ra[:, 0], rb[:, 2]) - np.einsum("mk,mk->m", ra[:, 2], rb[:, 0])
    vz = np.einsum("mk,mk->m", ra[:, 1], rb[:, 0]) - np.einsum("mk,mk->m", ra[:, 0], rb[:, 1])
    return np.arctan2(0.5 * np.sqrt(vx * vx + vy * vy + vz * vz), 0.5 * (tr - 1.0))


def polish(robot: Robot, q: Array, targets: Array, iterations: int = 2, *,
           position_tol: float = DEFAULT_POSITION_TOL,
           orientation_tol: float = DEFAULT_ORIENTATION_TOL) -> tuple[Array, Array, Array]:
    """Up to ``iterations`` Newton steps on the rows of ``q`` (M, dof) whose FK error is
    above half the tolerances, each row until it is within them (limits ignored: a
    candidate keeps its branch; a step is kept only when it lowers the error). Returns
    ``q``, position (m) and orientation (rad) errors."""
    tp, tr = targets[:, :3, 3], targets[:, :3, :3]
    q = q.copy()

    def errors(qq: Array, idx: Array) -> tuple[Array, Array, Array, Array | None]:
        p, r, j = kinematics.pose_jacobian(robot.chain, np.ascontiguousarray(qq), jac=True)
        rerr = tr[idx] @ np.swapaxes(r, 1, 2)
        e = np.concatenate([tp[idx] - p, _kernel.log_rotation(rerr)], axis=1)
        return e, np.linalg.norm(e[:, :3], axis=1), _kernel.rotation_error_angle(rerr), j

    pose = robot.fk(q)  # the fast TCP kernel (the verdict's FK)
    perr = np.linalg.norm(tp - pose[:, :3, 3], axis=1)
    aerr = _angle_between(tr, pose[:, :3, :3])
    # Only near-solutions (within 1e-6): a root that missed by more (no exact root, target
    # out of reach) is not a solution of this branch and Newton would leave the branch.
    need = np.flatnonzero(((perr > 0.5 * position_tol) | (aerr > 0.5 * orientation_tol))
                          & (perr < 1e-6) & (aerr < 1e-6))
    if need.size and iterations > 0:
        e, pe, ae, j = errors(q[need], need)
        for it in range(iterations):
            assert j is not None
            jt = np.swapaxes(j, 1, 2)
            h = jt @ j + 1e-14 * np.eye(robot.dof)
            qn = q[need] + np.linalg.solve(h, jt @ e[:, :, None])[..., 0]
            # The step's FK errors (pose only: most rows are done after one step).
            pose = robot.fk(qn)
            pn = np.linalg.norm(tp[need] - pose[:, :3, 3], axis=1)
            an = _angle_between(tr[need], pose[:, :3, :3])
            better = pn + an < pe + ae
            q[need[better]] = qn[better]
            pe, ae = np.where(better, pn, pe), np.where(better, an, ae)
            perr[need], aerr[need] = pe, ae
            # Rows now within half the tolerances are done (a closed form polished by one
            # Newton step is at ~1e-16); the others take the next step from where they are.
            # A rejected step is not retried (it would be the same step).
            more = better & ((pe > 0.5 * position_tol) | (ae > 0.5 * orientation_tol))
            if not more.any() or it + 1 == iterations:
                break
            need, pe, ae = need[more], pe[more], ae[more]
            e, _, _, j = errors(q[need], need)
    return q, perr, aerr


def _candidates(robot: Robot, targets: Array, q0: Array | None, opts: dict[str, Any]
                ) -> tuple[Array, Array, Array, Array]:
    """Polished candidates ``(N, 8, dof)``, converged flags ``(N, 8)`` and the FK position /
    orientation errors ``(N, 8)`` of exactly the ``q`` returned."""
    n = targets.shape[0]
    q, _ = closed_form(robot, targets)
    ref = None if q0 is None else np.broadcast_to(q0, (n, robot.dof))[:, None, :]
    q = wrap_into_limits(q, robot, ref)
    flat = q.reshape(n * 8, robot.dof)
    ptol = opts.get("position_tol", DEFAULT_POSITION_TOL)
    rtol = opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL)
    tt = np.broadcast_to(targets[:, None], (n, 8, 4, 4)).reshape(n * 8, 4, 4)
    iterations = opts.get("polish_iterations", 2)
    pose = robot.fk(flat)  # the FK check of every candidate
    perr = np.linalg.norm(tt[:, :3, 3] - pose[:, :3, 3], axis=1)
    aerr = _angle_between(tt[:, :3, :3], pose[:, :3, :3])
    # Near-solutions above half the tolerances (within 1e-6: a root that missed by more is
    # not a solution of this branch): one closed-form pass on the target compensated by
    # the FK error, then Newton (polish) for the rows still above.
    need = np.flatnonzero(((perr > 0.5 * ptol) | (aerr > 0.5 * rtol))
                          & (perr < 1e-6) & (aerr < 1e-6))
    qp = flat
    if need.size and iterations > 0:
        qp = flat.copy()
        r8 = None if ref is None else np.repeat(ref[:, 0], 8, axis=0)
        qc, pc, ac = _corrected(robot, structure(robot), need, flat, tt, pose, r8)  # type: ignore[arg-type]
        better = (pc + ac < perr[need] + aerr[need]) & \
            (np.max(np.abs(qc - flat[need]), axis=1) <= 0.1)
        take = need[better]
        qp[take], perr[take], aerr[take] = qc[better], pc[better], ac[better]
        still = need[(perr[need] > 0.5 * ptol) | (aerr[need] > 0.5 * rtol)]
        if still.size:
            qs, ps, as_ = polish(robot, qp[still], tt[still], iterations,
                                 position_tol=ptol, orientation_tol=rtol)
            qp[still], perr[still], aerr[still] = qs, ps, as_
    ok = np.ones(n * 8, dtype=bool)
    # Only rows corrected or polished can have moved.
    moved = need[np.any(qp[need] != flat[need], axis=1)] if qp is not flat else need[:0]
    if moved.size:
        # A polish that moved more than 0.1 rad left its branch: not this candidate.
        ok[moved] = np.max(np.abs(qp[moved] - flat[moved]), axis=1) <= 0.1
        # Only polished rows can have left the limits' representative; a row shifted by
        # 2 pi is measured again (the errors are those of the q returned).
        wq = wrap_into_limits(qp[moved], robot, None if ref is None else
                              np.repeat(ref[:, 0], 8, axis=0)[moved])
        shifted = np.flatnonzero(np.any(wq != qp[moved], axis=1))
        qp[moved] = wq
        if shifted.size:
            rows = moved[shifted]
            fk = robot.fk(qp[rows])
            perr[rows] = np.linalg.norm(tt[rows, :3, 3] - fk[:, :3, 3], axis=1)
            aerr[rows] = _angle_between(tt[rows, :3, :3], fk[:, :3, :3])
    conv = (ok & (perr <= ptol) & (aerr <= rtol)).reshape(n, 8)
    return qp.reshape(n, 8, robot.dof), conv, perr.reshape(n, 8), aerr.reshape(n, 8)


def _corrected(robot: Robot, st: Structure, rows: Array, q: Array, tt: Array, pose: Array,
               ref: Array | None) -> tuple[Array, Array, Array]:
    """Candidates ``q[rows]`` (source values, poses ``pose[rows]`` by FK) re-solved by the
    closed form of their own branch (``rows % 8``) for the compensated targets
    ``T* F(q)^-1 T*``: where the arm deviates slightly from its structure (Kinova's axis 6
    passes 5e-13 m from the wrist point), the closed form ``G`` has ``G(q) = T*`` but
    ``F(q) = G(q) E(q)`` with ``E`` ~ I + 1e-12, slowly varying; solving ``G(q') = T* E^-1``
    gives ``F(q') = T*`` up to ``|dE/dq| |q' - q|`` (~1e-16). Returns ``q'`` (shifted into
    the limits like every candidate, nearest ``ref[rows]``) and its FK errors."""
    tr, tp = tt[rows, :3, :3], tt[rows, :3, 3]
    rc, pc = pose[rows, :3, :3], pose[rows, :3, 3]
    a = tr @ np.swapaxes(rc, 1, 2)  # R* Rc^T
    t1 = np.zeros((rows.size, 4, 4))
    t1[:, :3, :3] = a @ tr
    t1[:, :3, 3] = (a @ (tp - pc)[:, :, None])[..., 0] + tp
    t1[:, 3, 3] = 1.0
    theta = closed_form_angles(st, t1)[0][np.arange(rows.size), rows % 8]
    ch = robot.chain
    qc = wrap_into_limits((theta - ch.offset) * ch.sign, robot, None if ref is None else
                          ref[rows])
    fk = robot.fk(qc)
    return (qc, np.linalg.norm(tp - fk[:, :3, 3], axis=1),
            _angle_between(tr, fk[:, :3, :3]))


#: The 28 slot pairs (i, j), j < i, compared for duplicates.
_PAIR_I, _PAIR_J = (np.array(x) for x in zip(*[(i, j) for i in range(8) for j in range(i)]))


def _first_distinct(q: Array, conv: Array, rotary: Array) -> Array:
    """``(N, 8)``: converged slots not within :data:`DUPLICATE_TOL` (rotary joints modulo
    2 pi) of an earlier kept slot, as the single-target path keeps them."""
    keep = conv.copy()
    two = 2.0 * np.pi
    # Two joints that tell branches apart (the elbow's first joint and the wrist's middle
    # one) on every pair at once, then every joint on the few pairs still equal.
    first = [1, 4] if q.shape[2] > 4 else list(range(q.shape[2]))
    sub = q[:, :, first]
    d = sub[:, _PAIR_I] - sub[:, _PAIR_J]  # (N, 28, 2)
    d = np.where(rotary[first], d - two * np.round(d / two), d)
    near = (np.abs(d) <= DUPLICATE_TOL).all(axis=2) & conv[:, _PAIR_I] & conv[:, _PAIR_J]
    n_i, p_i = np.nonzero(near)
    for j in range(q.shape[2]):
        if n_i.size == 0:
            return keep
        d1 = q[n_i, _PAIR_I[p_i], j] - q[n_i, _PAIR_J[p_i], j]
        if rotary[j]:
            d1 = d1 - two * np.round(d1 / two)
        close = np.abs(d1) <= DUPLICATE_TOL
        n_i, p_i = n_i[close], p_i[close]
    if n_i.size == 0:
        return keep
    # Duplicates (singular targets): slots in order, a duplicate of a dropped slot is kept.
    rows = np.unique(n_i)
    same = np.zeros((rows.size, 28), dtype=bool)
    same[np.searchsorted(rows, n_i), p_i] = True
    sub = keep[rows]
    k = 0
    for i in range(1, 8):
        sub[:, i] &= ~np.any(same[:, k:k + i] & sub[:, :i], axis=1)
        k += i
    keep[rows] = sub
    return keep


def all_solutions_batch(robot: Robot, targets: Array, q0: Array | None = None,
                        **options: Any) -> SolverOutput:
    """Every solution of ``N`` targets ``(N, 4, 4)`` in 8 slots (branch order of
    :data:`BRANCHES`): ``q`` ``(N, 8, dof)``, ``info["candidate"]`` ``(N, 8)`` (exact root,
    converged, first of its duplicates), ``measured`` the FK errors of ``q``; no loop over
    targets. The verdict is :func:`r3kin.ik.solutions.solve_all_batch`'s."""
    st = structure(robot)
    assert st is not None
    qp, conv, perr, aerr = _candidates(robot, np.asarray(targets, float), q0, options)
    keep = _first_distinct(qp, conv, robot.is_rotary)
    return SolverOutput(q=qp, iterations=0, reason="converged",
                        info={"candidate": keep, "labels": tuple(_LABELS),
                              "branch": BRANCHES.copy(), "structure": st.kind},
                        measured=(perr, aerr))


def all_solutions(robot: Robot, target: Array, q0: Array | None = None, *,
                  scalar: bool = True, **options: Any) -> list[SolverOutput]:
    """Every solution of one target, deduplicated, each labelled by its silhouette
    (``scalar``: in Python floats; False: the numpy batch path with N = 1)."""
    if scalar:
        return _all_solutions_one(robot, np.asarray(target, float), q0, options)
    qp, conv, perr, aerr = _candidates(robot, target[None], q0, options)
    good = np.flatnonzero(conv[0])
    if good.size == 0:
        return []
    keep = numeric.unique_solutions(qp[0, good], robot.is_rotary, DUPLICATE_TOL)
    out = []
    for i in good[keep]:
        out.append(SolverOutput(q=qp[0, i], iterations=0, reason="converged",
                                info={"silhouette": _label(BRANCHES[i]),
                                      "branch": tuple(int(s) for s in BRANCHES[i]),
                                      "structure": structure(robot).kind},  # type: ignore[union-attr]
                                measured=(float(perr[0, i]), float(aerr[0, i]))))
    return out


def _select(robot: Robot, targets: Array, q0: Array | None, silhouette: str | None,
            opts: dict[str, Any]) -> SolverOutput:
    n = targets.shape[0]
    qp, conv, _, _ = _candidates(robot, targets, q0, opts)
    inside = np.all((qp >= robot.limits[:, 0]) & (qp <= robot.limits[:, 1]), axis=2)
    usable = conv & inside
    if silhouette is not None:
        labels = [_label(b) for b in BRANCHES]
        if silhouette not in labels:
            raise ValueError(f"unknown silhouette {silhouette!r}; expected one of {labels}")
        want = np.array([lab == silhouette for lab in labels])
        usable &= want[None, :]
    if q0 is None:
        cost = np.zeros((n, 8))
    else:
        d = qp - np.broadcast_to(q0, (n, robot.dof))[:, None, :]
        cost = np.sum(d * d, axis=2)
    cost = np.where(usable, cost, np.inf)
    pick = np.argmin(cost, axis=1)
    q = qp[np.arange(n), pick]
    found = np.isfinite(cost[np.arange(n), pick])
    reasons = ["converged" if f else "" for f in found]
    miss = np.flatnonzero(~found)
    iters = np.zeros(n, dtype=np.int64)
    if miss.size and silhouette is None:
        # No closed-form branch within limits converged (near a singular pose, or the
        # target is unreachable within the limits): fall back to the general solver.
        sub = numeric.solve_batch(robot, targets[miss], None if q0 is None else
                                  np.broadcast_to(q0, (n, robot.dof))[miss], **opts)
        q[miss] = sub.q
        iters[miss] = sub.iterations
        for j, t in enumerate(miss):
            reasons[t] = sub.reason[j] + " (numeric fallback)"
    elif miss.size:
        for t in miss:
            reasons[t] = f"silhouette {silhouette!r} has no solution within limits"
    sil = [_label(BRANCHES[p]) if f else "" for p, f in zip(pick, found)]
    out = SolverOutput(q=q, iterations=iters, reason=reasons, info={"silhouette": sil})
    return handed_to("numeric", out, miss, n) if silhouette is None else out


def solve_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                silhouette: str | None = None, mode: str = "pose",
                **options: Any) -> SolverOutput:
    """``N`` targets ``(N, 4, 4)``: the polished branch nearest ``q0`` (or the named
    ``silhouette``) within limits; numeric fallback when no branch qualifies."""
    if mode != "pose":
        return handed_to("numeric", numeric.solve_batch(robot, targets, q0, mode=mode,
                                                        **options))
    return _select(robot, np.asarray(targets, float), q0, silhouette, options)


def solve_one(robot: Robot, target: Array, q0: Array | None = None, *,
              silhouette: str | None = None, mode: str = "pose", scalar: bool = True,
              **options: Any) -> SolverOutput:
    """One target ``(4, 4)``: as :func:`solve_batch`; ``scalar`` (default) in Python floats,
    False: the numpy batch path with N = 1 (equal to the batch bit for bit)."""
    if mode == "pose" and scalar:
        return _solve_one_scalar(robot, np.asarray(target, float), q0, silhouette,
                                 dict(options, scalar=scalar))
    out = solve_batch(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                      silhouette=silhouette, mode=mode, scalar=scalar, **options)
    return SolverOutput(q=out.q[0], iterations=int(np.asarray(out.iterations)[0]),
                        reason=out.reason[0],
                        info={k: v[0] if isinstance(v, list | np.ndarray) else v
                              for k, v in out.info.items()}, solver=solver_of(out, 0))


# ---------------------------------------------------------------------------------------
# One target in Python floats: the same closed forms, subproblems and candidate checks on
# 3-tuples (numpy calls on 3-vectors cost 5-17 us each, more than the arithmetic).
# ---------------------------------------------------------------------------------------

V3 = tuple[float, float, float]


def _scalar_code(st: Structure) -> Callable[..., Any]:
    """``f(target rows, tol)`` -> the 8 ``(NVO angles, exact)`` of one target (lists), by
    the compiled family kernel with N = 1."""
    fam = _family(st)
    mr = st.m[:3, :3]

    def one(tl: list[list[float]], tol: float = GEOMETRY_TOL) -> list[tuple[list[float], bool]]:
        t = np.eye(4)
        t[:3] = tl[:3]
        t[:3, :3] = t[:3, :3] @ mr.T
        theta, ok = families.solve(fam, t)
        return list(zip(theta[0].tolist(), ok[0].tolist()))
    return one


def _scalar_branch_code(st: Structure, b: int) -> Callable[..., Any]:
    """``f(target rows, tol)`` -> the NVO angles (list) of branch ``b`` alone."""
    fn = _scalar_code(st)

    def one(tl: list[list[float]], tol: float = GEOMETRY_TOL) -> list[float]:
        out: list[float] = fn(tl, tol)[b][0]
        return out
    return one


def _generated(st: Structure, backend: str, branch: int | None = None) -> Callable[..., Any]:
    """The closed form of ``st`` as a function of targets: ``"array"`` ``f(targets (N, 4, 4),
    tol)`` -> ``(angles (N, 8, 6), exact (N, 8))`` (``branch``: angles ``(N, 6)`` of that
    branch), ``"scalar"`` as :func:`_scalar_code` (``branch``: :func:`_scalar_branch_code`)."""
    if backend == "scalar":
        return _scalar_code(st) if branch is None else _scalar_branch_code(st, branch)

    def arr(targets: Array, tol: float = GEOMETRY_TOL) -> Any:
        theta, ok = closed_form_angles(st, targets)
        return (theta, ok) if branch is None else theta[:, branch]
    return arr


def _compensated(tl: list[list[float]], p: list[float], r: list[list[float]]
                 ) -> list[list[float]]:
    """``T* F^-1 T*`` (rows 0-2 of a pose) for the target ``tl`` and the FK pose ``(p, r)``
    of a candidate: see :func:`_corrected`."""
    (a0, a1, a2, t0), (b0, b1, b2, t1), (c0, c1, c2, t2) = tl[0], tl[1], tl[2]
    (x0, x1, x2), (y0, y1, y2), (z0, z1, z2) = r
    # A = R* R^T (rows of R* dotted with rows of R)
    m00, m01, m02 = a0 * x0 + a1 * x1 + a2 * x2, a0 * y0 + a1 * y1 + a2 * y2, \
        a0 * z0 + a1 * z1 + a2 * z2
    m10, m11, m12 = b0 * x0 + b1 * x1 + b2 * x2, b0 * y0 + b1 * y1 + b2 * y2, \
        b0 * z0 + b1 * z1 + b2 * z2
    m20, m21, m22 = c0 * x0 + c1 * x1 + c2 * x2, c0 * y0 + c1 * y1 + c2 * y2, \
        c0 * z0 + c1 * z1 + c2 * z2
    d0, d1, d2 = t0 - p[0], t1 - p[1], t2 - p[2]
    return [[m00 * a0 + m01 * b0 + m02 * c0, m00 * a1 + m01 * b1 + m02 * c1,
             m00 * a2 + m01 * b2 + m02 * c2, m00 * d0 + m01 * d1 + m02 * d2 + t0],
            [m10 * a0 + m11 * b0 + m12 * c0, m10 * a1 + m11 * b1 + m12 * c1,
             m10 * a2 + m11 * b2 + m12 * c2, m10 * d0 + m11 * d1 + m12 * d2 + t1],
            [m20 * a0 + m21 * b0 + m22 * c0, m20 * a1 + m21 * b1 + m22 * c1,
             m20 * a2 + m21 * b2 + m22 * c2, m20 * d0 + m21 * d1 + m22 * d2 + t2]]


def _wrap_one(q: list[float], lo: list[float], hi: list[float], rotary: list[bool],
              ref: list[float] | None) -> list[float]:
    """:func:`wrap_into_limits` of one configuration, in Python floats."""
    two = 2.0 * math.pi
    out = []
    for j, v in enumerate(q):
        if not rotary[j]:
            out.append(v)
            continue
        near = v + two * round(((0.0 if ref is None else ref[j]) - v) / two)
        x = near
        if x < lo[j]:
            x = x + two * math.ceil((lo[j] - x) / two)
        if x > hi[j]:
            x = x - two * math.ceil((x - hi[j]) / two)
        out.append(near if (x < lo[j] or x > hi[j]) else x)
    return out


@dataclass(frozen=True, eq=False)
class _OneContext:
    """What checking one target's candidates needs, in Python floats."""

    sk: _kernel.ListPose
    prob: Any  # numeric._Problem (pose mode, every joint free)
    lo: list[float]
    hi: list[float]
    rotary: list[bool]
    offset: list[float]
    sign: list[float]
    joints: list[tuple[float, float, bool, float, float]]  # (offset, sign, rotary, lo, hi)
    #: (NVO angles, ref or None) -> source values shifted into the limits, as
    #: :func:`_wrap_one` of ``(theta - offset) * sign`` (generated straight-line code).
    to_q: Callable[[list[float], list[float] | None], list[float]] = field(
        default=lambda th, ref: th)


def _to_q_code(joints: list[tuple[float, float, bool, float, float]]
               ) -> Callable[[list[float], list[float] | None], list[float]]:
    """Generate ``(theta, ref) -> q``: ``(theta - offset) * sign``, rotary values shifted
    by 2 pi into the limits nearest ``ref`` (None: 0), as :func:`_wrap_one`, unrolled with
    the constants in (the limit steps only for a value outside)."""
    lines = ["def _f(th, ref):", "    if ref is None:", "        ref = _ZERO"]
    out = []
    for j, (off, sg, rot, lo, hi) in enumerate(joints):
        v = f"th[{j}]" if off == 0.0 else f"(th[{j}] - {off!r})"
        v = v if sg == 1.0 else f"-{v}" if sg == -1.0 else f"{v} * {sg!r}"
        lines.append(f"    v = {v}")
        if rot:
            # round((ref - v) / 2 pi) is 0 for |ref - v| <= 3.14: skip the call there
            lines += [f"    d = ref[{j}] - v",
                      "    if d > 3.14 or d < -3.14:",
                      "        v = v + _TWO * _round(d / _TWO)"]
            if math.isfinite(lo) or math.isfinite(hi):  # the limit steps, when outside
                lo_s, hi_s = _const(lo), _const(hi)
                lines += [f"    if not ({lo_s} <= v <= {hi_s}):",  # _wrap_one's steps
                          "        x = v"]
                if math.isfinite(lo):
                    lines += [f"        if x < {lo_s}:",
                              f"            x = x + _TWO * _ceil(({lo_s} - x) / _TWO)"]
                if math.isfinite(hi):
                    lines += [f"        if x > {hi_s}:",
                              f"            x = x - _TWO * _ceil((x - {hi_s}) / _TWO)"]
                lines += [f"        if {lo_s} <= x <= {hi_s}:",
                          "            v = x"]
        lines.append(f"    q{j} = v")
        out.append(f"q{j}")
    lines.append(f"    return [{', '.join(out)}]")
    scope: dict[str, Any] = {"_TWO": 2.0 * math.pi, "_round": round, "_ceil": math.ceil,
                             "_INF": math.inf, "_ZERO": [0.0] * len(joints)}
    exec(compile("\n".join(lines) + "\n", "<r3kin to_q>", "exec"), scope)
    fn: Callable[[list[float], list[float] | None], list[float]] = scope["_f"]
    return fn


def _const(x: float) -> str:
    return repr(x) if math.isfinite(x) else ("_INF" if x > 0 else "-_INF")


@per_chain
def _context(robot: Robot) -> _OneContext:
    ch = robot.chain
    joints = list(zip(ch.offset.tolist(), ch.sign.tolist(), [bool(x) for x in robot.is_rotary],
                      robot.limits[:, 0].tolist(), robot.limits[:, 1].tolist()))
    return _OneContext(_kernel.ListPose(ch), numeric._problem(robot, "pose", None),
                       robot.limits[:, 0].tolist(), robot.limits[:, 1].tolist(),
                       [bool(x) for x in robot.is_rotary], ch.offset.tolist(),
                       ch.sign.tolist(), joints, _to_q_code(joints))


def _pose_errors_one(ctx: _OneContext, q: list[float], tp: list[float],
                     tr: list[list[float]]) -> tuple[float, float]:
    """FK position (m) and orientation (rad) errors of one configuration."""
    p, r, _ = ctx.sk.pose_jacobian(q, jac=False)
    ex, ey, ez = tp[0] - p[0], tp[1] - p[1], tp[2] - p[2]
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = tr
    (x0, x1, x2), (y0, y1, y2), (z0, z1, z2) = r
    # M = R* R^T: M_ij = tr_i . r_j; the trace and the skew part only.
    vx = (c0 * y0 + c1 * y1 + c2 * y2) - (b0 * z0 + b1 * z1 + b2 * z2)
    vy = (a0 * z0 + a1 * z1 + a2 * z2) - (c0 * x0 + c1 * x1 + c2 * x2)
    vz = (b0 * x0 + b1 * x1 + b2 * x2) - (a0 * y0 + a1 * y1 + a2 * y2)
    trace = (a0 * x0 + a1 * x1 + a2 * x2) + (b0 * y0 + b1 * y1 + b2 * y2) \
        + (c0 * z0 + c1 * z1 + c2 * z2)
    return (math.sqrt(ex * ex + ey * ey + ez * ez),
            math.atan2(0.5 * math.sqrt(vx * vx + vy * vy + vz * vz), 0.5 * (trace - 1.0)))


def _check_one(ctx: _OneContext, q: list[float], tp: list[float], tr: list[list[float]],
               iterations: int, ptol: float, rtol: float,
               errors: tuple[float, float] | None = None,
               pose: tuple[list[float], list[list[float]], list[list[float]]] | None = None
               ) -> tuple[list[float], float, float]:
    """:func:`polish` of one candidate: FK errors (``errors`` if measured already), then up
    to ``iterations`` Newton steps (each kept only when it lowers the error) while above
    half the tolerances but within 1e-6 (``pose``: position, rotation rows and Jacobian
    columns at ``q`` if formed already). Returns ``q``, position and orientation errors."""
    pe, ae = _pose_errors_one(ctx, q, tp, tr) if errors is None else errors
    if not ((pe > 0.5 * ptol or ae > 0.5 * rtol) and pe < 1e-6 and ae < 1e-6
            and iterations > 0):
        return q, pe, ae
    p, r, cols = ctx.sk.pose_jacobian(q) if pose is None or not pose[2] else pose
    for k in range(iterations):
        qn = _newton_one(q, p, r, cols, tp, tr)
        pn, an = _pose_errors_one(ctx, qn, tp, tr)  # the step's errors, no Jacobian
        if not pn + an < pe + ae:
            break  # rejected: the next step would be this one again
        q, pe, ae = qn, pn, an
        if (pe <= 0.5 * ptol and ae <= 0.5 * rtol) or k + 1 == iterations:
            break
        p, r, cols = ctx.sk.pose_jacobian(q)
    return q, pe, ae


_EYE_14 = 1e-14 * np.eye(6)


def _newton_one(q: list[float], p: list[float], r: list[list[float]],
                cols: list[list[float]], tp: list[float], tr: list[list[float]]
                ) -> list[float]:
    """One damped Gauss-Newton step ``(J^T J + 1e-14 I) dq = J^T e`` from ``q`` with the
    pose error ``e = [p* - p; log(R* R^T)]`` (near-solutions: the rotation vector from the
    skew part), as :func:`r3kin.ik.numeric._scalar_residual` forms it."""
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = tr
    (x0, x1, x2), (y0, y1, y2), (z0, z1, z2) = r
    vx = (c0 * y0 + c1 * y1 + c2 * y2) - (b0 * z0 + b1 * z1 + b2 * z2)
    vy = (a0 * z0 + a1 * z1 + a2 * z2) - (c0 * x0 + c1 * x1 + c2 * x2)
    vz = (b0 * x0 + b1 * x1 + b2 * x2) - (a0 * y0 + a1 * y1 + a2 * y2)
    trace = (a0 * x0 + a1 * x1 + a2 * x2) + (b0 * y0 + b1 * y1 + b2 * y2) \
        + (c0 * z0 + c1 * z1 + c2 * z2)
    s2 = math.sqrt(vx * vx + vy * vy + vz * vz)
    ang = math.atan2(0.5 * s2, 0.5 * (trace - 1.0))
    fac = ang / s2 if s2 > 1e-8 else 0.5 + ang * ang / 12.0
    e = np.array([tp[0] - p[0], tp[1] - p[1], tp[2] - p[2], vx * fac, vy * fac, vz * fac])
    jt = np.array(cols)  # J^T: a row per joint
    eye = _EYE_14 if jt.shape[0] == 6 else 1e-14 * np.eye(jt.shape[0])
    out: list[float] = (np.array(q) + np.linalg.solve(jt @ jt.T + eye, jt @ e)).tolist()
    return out


def _candidates_one(robot: Robot, target: Array, q0: Array | None, opts: dict[str, Any],
                    usable: Callable[[int, list[float], bool], bool] | None = None
                    ) -> list[tuple[int, list[float], bool, bool, float, float]]:
    """:func:`_candidates` of one target in Python floats: ``(branch, q, converged,
    inside, position error, orientation error)`` (errors: FK of that ``q``) per candidate
    with an exact root. With ``usable`` (branch, q, inside) -> bool, candidates are checked
    in order of their distance to ``q0`` (branch order without ``q0``) and the list ends
    at the first usable one whose distance no later candidate can beat."""
    st = structure(robot)
    assert st is not None
    ctx = _context(robot)
    tl = target.tolist()
    tp = [tl[0][3], tl[1][3], tl[2][3]]
    tr = [row[:3] for row in tl[:3]]
    ref = None if q0 is None else [float(v) for v in q0]
    ptol = opts.get("position_tol", DEFAULT_POSITION_TOL)
    rtol = opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL)
    iterations = opts.get("polish_iterations", 2)
    # Without q0 the candidates are taken in branch order as they are computed (a usable
    # first one ends the search); with q0 all are needed, nearest first.
    # ik_all (no `usable`) takes all eight: the generated straight-line code forms them at
    # once (~2x faster than the lazy tuple code).
    thetas: Iterable[tuple[int, list[float], Any]] = (
        (b, th, ok) for b, (th, ok) in enumerate(_scalar_code(st)(tl, GEOMETRY_TOL)))
    raw: Iterable[tuple[int, list[float]]] = (
        (b, _wrap_one([(t - o) * s for t, o, s in zip(theta, ctx.offset, ctx.sign)],
                      ctx.lo, ctx.hi, ctx.rotary, ref))
        for b, theta, _ in thetas)
    if ref is not None and usable is not None:
        raw = sorted(raw, key=lambda c: _dist2(c[1], ref))
    out = []
    best = math.inf
    bound = 0.1 * math.sqrt(len(ctx.lo)) + 1e-9  # largest move of a converged polish
    for b, q in raw:
        if best < math.inf and math.sqrt(_dist2(q, ref)) > math.sqrt(best) + bound:
            break  # sorted by distance: no later candidate can come nearer than `best`
        qp, pe, ae = _check_one(ctx, q, tp, tr, iterations, ptol, rtol)
        moved_ok = True
        if qp is not q:  # polished: a move of more than 0.1 rad left the branch
            moved_ok = max(abs(a - c) for a, c in zip(qp, q)) <= 0.1
            qw = _wrap_one(qp, ctx.lo, ctx.hi, ctx.rotary, ref)
            if qw != qp:  # the errors are those of the q returned: measure the shifted one
                qp = qw
                pe, ae = _pose_errors_one(ctx, qp, tp, tr)
        conv = pe <= ptol and ae <= rtol and moved_ok
        inside = all(lo <= v <= hi for v, lo, hi in zip(qp, ctx.lo, ctx.hi))
        out.append((b, qp, conv, inside, pe, ae))
        if usable is not None and conv and usable(b, qp, inside):
            if ref is None:
                break
            best = min(best, _dist2(qp, ref))
    return out


def _dist2(q: list[float], ref: list[float] | None) -> float:
    return 0.0 if ref is None else sum((a - b) * (a - b) for a, b in zip(q, ref))


def _all_solutions_one(robot: Robot, target: Array, q0: Array | None,
                       options: dict[str, Any]) -> list[SolverOutput]:
    """Every solution of one target in Python floats: the eight generated closed-form
    candidates, each mapped into the limits, FK-checked (polished when above half the
    tolerances), and kept unless it repeats an earlier one (:func:`_candidates_one` and
    the deduplication of :func:`all_solutions` fused into one loop)."""
    st = structure(robot)
    assert st is not None
    ctx = _context(robot)
    tl = target.tolist()
    tp = [tl[0][3], tl[1][3], tl[2][3]]
    tr = [row[:3] for row in tl[:3]]
    ref = None if q0 is None else [float(v) for v in q0]
    ptol = options.get("position_tol", DEFAULT_POSITION_TOL)
    rtol = options.get("orientation_tol", DEFAULT_ORIENTATION_TOL)
    half_p, half_r = 0.5 * ptol, 0.5 * rtol
    iterations = options.get("polish_iterations", 2)
    pose = ctx.sk.pose_jacobian
    to_q = ctx.to_q
    lo, hi, rotary = ctx.lo, ctx.hi, ctx.rotary
    two = 2.0 * math.pi
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = tr
    tx, ty, tz = tp
    keep: list[tuple[int, list[float], float, float]] = []
    screen = 2.0 * DUPLICATE_TOL
    for b, (theta, _) in enumerate(_scalar_code(st)(tl, GEOMETRY_TOL)):
        # Source values, shifted by 2 pi into the limits (nearest ref, else nearest 0).
        q = to_q(theta, ref)
        # FK check (_pose_errors_one inlined).
        p, r, cols = pose(q, False)
        ex, ey, ez = tx - p[0], ty - p[1], tz - p[2]
        (x0, x1, x2), (y0, y1, y2), (z0, z1, z2) = r
        vx = (c0 * y0 + c1 * y1 + c2 * y2) - (b0 * z0 + b1 * z1 + b2 * z2)
        vy = (a0 * z0 + a1 * z1 + a2 * z2) - (c0 * x0 + c1 * x1 + c2 * x2)
        vz = (b0 * x0 + b1 * x1 + b2 * x2) - (a0 * y0 + a1 * y1 + a2 * y2)
        trace = (a0 * x0 + a1 * x1 + a2 * x2) + (b0 * y0 + b1 * y1 + b2 * y2) \
            + (c0 * z0 + c1 * z1 + c2 * z2)
        pe = math.sqrt(ex * ex + ey * ey + ez * ez)
        ae = math.atan2(0.5 * math.sqrt(vx * vx + vy * vy + vz * vz), 0.5 * (trace - 1.0))
        if pe > half_p or ae > half_r:
            # Near-solutions only (within 1e-6; farther: no exact root of this branch):
            # first the closed form of this branch for the target compensated by the FK
            # error (_corrected), then Newton (_check_one) if still above half the
            # tolerances.
            q0c = q
            if pe < 1e-6 and ae < 1e-6 and iterations > 0:
                qc = to_q(_scalar_branch_code(st, b)(_compensated(tl, p, r), GEOMETRY_TOL),
                          ref)
                pc, ac = _pose_errors_one(ctx, qc, tp, tr)
                if pc + ac < pe + ae and max(abs(u - w) for u, w in zip(qc, q)) <= 0.1:
                    q, pe, ae, cols = qc, pc, ac, []
            if pe > half_p or ae > half_r:
                qp, pe, ae = _check_one(ctx, q, tp, tr, iterations, ptol, rtol, (pe, ae),
                                        (p, r, cols) if q is q0c else None)
                if qp is not q:  # polished: a move of more than 0.1 rad left the branch
                    if max(abs(u - w) for u, w in zip(qp, q0c)) > 0.1:
                        continue
                    qw = _wrap_one(qp, lo, hi, rotary, ref)
                    if qw != qp:  # measure the q returned
                        pe, ae = _pose_errors_one(ctx, qw, tp, tr)
                    q = qw
            if not (pe <= ptol and ae <= rtol):
                continue
        for _, k, _, _ in keep:  # a duplicate of a kept solution (_same inlined)?
            # Joint 2 tells most branches apart: a conservative screen (modulo 2 pi for a
            # rotary joint) before the exact comparison.
            d = abs(q[1] - k[1])
            if rotary[1]:
                d = d % two
                if screen < d < two - screen:
                    continue
            elif d > screen:
                continue
            for u, w, rot in zip(q, k, rotary):
                d = math.remainder(u - w, two) if rot else u - w
                if d > DUPLICATE_TOL or d < -DUPLICATE_TOL:
                    break
            else:
                break
        else:
            keep.append((b, q, pe, ae))
    kind = st.kind
    # The errors are FK's of exactly the q returned: solve_all's verdict uses them.
    return [SolverOutput(q=np.array(q), iterations=0, reason="converged",
                         info={"silhouette": _LABELS[b], "branch": _BRANCH_TUPLES[b],
                               "structure": kind}, measured=(pe, ae))
            for b, q, pe, ae in keep]


def _same(a: list[float], b: list[float], rotary: list[bool]) -> bool:
    """Whether two configurations are within :data:`DUPLICATE_TOL` (rotary joints modulo
    2 pi), as :func:`r3kin.ik.numeric.unique_solutions`."""
    for x, y, r in zip(a, b, rotary):
        d = math.remainder(x - y, 2.0 * math.pi) if r else x - y
        if abs(d) > DUPLICATE_TOL:
            return False
    return True


def _solve_one_scalar(robot: Robot, target: Array, q0: Array | None, silhouette: str | None,
                      opts: dict[str, Any]) -> SolverOutput:
    want = _silhouette_index(silhouette)

    def usable(b: int, q: list[float], inside: bool) -> bool:
        return inside and (want is None or b == want)

    cands = _candidates_one(robot, target, q0, opts, usable)
    ok = [c for c in cands if c[2] and usable(c[0], c[1], c[3])]
    if ok:
        ref = None if q0 is None else [float(v) for v in q0]
        b, q = min(ok, key=lambda c: _dist2(c[1], ref))[:2]
        return SolverOutput(q=np.array(q), iterations=0, reason="converged",
                            info={"silhouette": _LABELS[b]})
    if silhouette is not None:
        return SolverOutput(q=np.array(next(c[1] for c in cands if c[0] == 0)), iterations=0,
                            reason=f"silhouette {silhouette!r} has no solution within limits",
                            info={"silhouette": ""})
    sub = numeric.solve_batch(robot, target[None], None if q0 is None else
                              np.asarray(q0, float)[None], **opts)
    return SolverOutput(q=sub.q[0], iterations=int(sub.iterations[0]),
                        reason=sub.reason[0] + " (numeric fallback)", info={"silhouette": ""},
                        solver="numeric")


_LABELS = [_label(b) for b in BRANCHES]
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
    "polish_iterations": Option("int", 2, "Newton polish steps of each closed-form root"),
    "scalar": Option("bool", True, "one target on Python floats (False: the numpy path)"),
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
    options={**numeric.OPTIONS, **OPTIONS},
))
