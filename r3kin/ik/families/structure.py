"""Which closed-form family a 6-axis chain's axes form, read from the NVO table at
mechanical zero (home axes ``h_j`` and a point ``o_j`` on each axis), never from a robot's
name; shared by the closed-form strategies (``analytic``, ``redundant``'s six free joints,
``search``'s detection of what has no closed form).

* ``"three-parallel"`` (UR-type): axes 2, 3, 4 parallel and axes 5, 6 intersecting;
* ``"spherical-wrist"``: axes 4, 5, 6 meet in one point, with axes 2 and 3 parallel, or
  axes 1 and 2 intersecting, or axes 2 and 3 intersecting;
* every further family of :func:`r3kin.ik.families.detect_family` (general spherical
  wrist and shoulder by SP5, three parallel axes elsewhere, their mirrors).

See ``docs/ik-general.md``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ... import kinematics
from ...chain import per_chain
from ...coupling import has_coupling
from ...kinematics import forward
from ..model import Array
from . import Family, detect_family, solve

if TYPE_CHECKING:
    from ..model import RobotModel as Robot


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


def six_rotary(chain: Any) -> bool:
    """Whether ``chain`` has six rotary joints and no coupling (the closed forms' and the
    search's domain)."""
    return chain.dof == 6 and bool(np.all(chain.is_rotary)) and not has_coupling(chain)


@per_chain
def _structure_cached(chain: Any) -> Structure | None:
    if not six_rotary(chain):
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
    # The families of r3kin.ik.families that come last (SP5, SP6, mirrored): kind = theirs.
    fam = detect_family(h, np.diff(np.vstack([o, m[:3, 3]]), axis=0,
                                            prepend=np.zeros((1, 3))), tol)
    if fam is None:
        return None
    st = Structure(fam.kind, h, o, np.zeros(3), m)
    object.__setattr__(st, "_family", fam)
    return st


# ---------------------------------------------------------------------------------------
# The closed forms: the subproblem chains of r3kin.ik.families (compiled), NVO angles
# (N, 8, 6) and validity (N, 8) in the branch order of BRANCHES.
# ---------------------------------------------------------------------------------------


#: The family of each structure (kind, spherical-wrist case).
_FAMILY_KIND = {("three-parallel", ""): "three-parallel",
                ("spherical-wrist", "parallel-23"): "spherical-parallel",
                ("spherical-wrist", "intersect-12"): "spherical-shoulder",
                ("spherical-wrist", "intersect-23"): "spherical-intersecting"}


def family_of(st: Structure) -> Family:
    """The :class:`r3kin.ik.Family` of ``st`` (built once, kept on ``st``): its
    axes and the offsets between the structure's axis points, moved to the wrist point."""
    fam: Family | None = st.__dict__.get("_family")
    if fam is not None:
        return fam
    o = st.o.copy()
    o[4] = o[5] = st.w
    if st.kind == "spherical-wrist":
        o[3] = o[4] = o[5] = nearest_point(st.h[3:], st.o[3:])
    pts = np.vstack([o, st.m[:3, 3][None]])
    p = np.ascontiguousarray(np.diff(pts, axis=0, prepend=np.zeros((1, 3))))
    fam = Family(_FAMILY_KIND[(st.kind, st.case)], np.ascontiguousarray(st.h), p)
    object.__setattr__(st, "_family", fam)
    return fam


def nearest_point(h: Array, o: Array) -> Array:
    """The point (3,) nearest the lines through ``o`` (k, 3) along ``h`` (k, 3), not all
    parallel: least squares, ``sum_j (I - h_j h_j^T) (x - o_j) = 0``. The wrist centre of a
    spherical wrist: the meet of its three axes, and where they meet only within
    :data:`GEOMETRY_TOL` (Kinova's URDF: axis 6 passes 5e-13 m from the meet of axes 4 and
    5) the point that splits the gap, which halves the model's miss there (about 12 % of
    Kinova's roots then need the refinement at 1e-12, not 31 %)."""
    a = np.zeros((3, 3))
    b = np.zeros(3)
    for hj, oj in zip(h, o):
        m = np.eye(3) - np.outer(hj, hj) / float(hj @ hj)
        a += m
        b += m @ oj
    return np.asarray(np.linalg.solve(a, b), dtype=float)


def closed_form_angles(st: Structure, targets: Array) -> tuple[Array, Array]:
    """NVO angles ``(N, 8, 6)`` (rad, branch order of :data:`BRANCHES`) of the six axes of
    ``st`` for TCP ``targets`` (N, 4, 4), and whether every subproblem had an exact root
    (the compiled family kernel of :mod:`r3kin.ik.families`)."""
    t = np.array(targets, dtype=float)
    t[:, :3, :3] = t[:, :3, :3] @ st.m[:3, :3].T  # the product of the six NVO rotations
    return solve(family_of(st), t)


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
