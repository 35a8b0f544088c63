"""Closed-form 6R families, detected from the joint axes and offsets and solved by subproblems.

The arm is given as IK-Geo's ``H`` (6, 3), the unit joint axes at mechanical zero, and
``P`` (7, 3), the offsets (m): ``P[0]`` from the base origin to a point on axis 1,
``P[j]`` from that point of axis ``j`` to the one of axis ``j + 1``, ``P[6]`` from axis 6 to
the TCP — NVO's one-frame vectors (:func:`arrays_of_chain` reads them from a chain).
Forward kinematics of the joint angles ``theta`` (rad, right-handed about ``H[j]``)::

    R06 = R(h1, t1) ... R(h6, t6),   p0T = P0 + R1 (P1 + R2 (P2 + ... R6 P6)).

:func:`detect_family` finds which closed form applies and moves the points along their
axes to the meets the family uses; :func:`solve` returns every solution ``(N, 8, 6)``
with a validity mask ``(N, 8)`` (every subproblem exact). Slot ``4 s + 2 e + w`` holds
branch (shoulder ``s``, elbow ``e``, wrist ``w``), 0 for a subproblem's ``+`` root; a
target outside a branch's reach still gets that branch's least-squares angles
(``valid = False``). Families (one module each, composing :mod:`r3kin.geometry` only):

* ``"three-parallel"`` — axes 2, 3, 4 parallel, 5 and 6 meet (UR type);
* ``"spherical-parallel"`` — axes 4-6 meet in a point, 2 and 3 parallel (PUMA, KUKA, ABB);
* ``"spherical-intersecting"`` — spherical wrist, axes 2 and 3 meet (Kinova Jaco type);
* ``"spherical-shoulder"`` — spherical wrist, axes 1 and 2 meet;
* ``"spherical-general"`` — spherical wrist, no pair of axes 1-3 as above (SP5);
* ``"shoulder-general"`` — axes 1-3 meet in a point (a spherical shoulder), no spherical
  wrist (SP5 read from the tool);
* ``"three-inner-parallel"`` — axes 2, 3, 4 parallel, 5 and 6 not meeting (SP6);
* ``"first-three-parallel"`` — axes 1, 2, 3 parallel, 5 and 6 meet;
* ``"mirrored-three-parallel"``, ``"mirrored-three-inner-parallel"``,
  ``"mirrored-first-three-parallel"`` — axes 3, 4, 5 parallel with or without axes 1 and 2
  meeting, axes 4, 5, 6 parallel with 1 and 2 meeting: the three-parallel families read
  from the tool (:mod:`~r3kin.ik.families.mirrored`; ``H``, ``P`` are the reversed arm's).

These come last (``general``): an arm that also fits one of the others gets that one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...geometry.batch import common_normal
from ..model import Array
from . import mirrored
from .dispatch import KINDS, address, solve_family

#: Geometric tolerance (m, and sine of an angle) for "parallel" and "meet".
GEOMETRY_TOL = 1e-9

#: Branch signs (shoulder, elbow, wrist) of the 8 slots: +1 the ``+`` root, -1 the other.
BRANCHES = np.array([[s, e, w] for s in (1, -1) for e in (1, -1) for w in (1, -1)])


@dataclass(frozen=True, eq=False)
class Family:
    """A detected family: ``kind`` (one of :data:`KINDS`), axes ``H`` (6, 3) and the
    canonical offsets ``P`` (7, 3) (m) its kernel expects (points moved to the meets)."""

    kind: str
    H: Array
    P: Array


def _points(p: Array) -> Array:
    """Points on axes 1..6 and the TCP (7, 3) from offsets ``P``."""
    return np.cumsum(p, axis=0)


def _offsets(o: Array) -> Array:
    return np.ascontiguousarray(np.diff(o, axis=0, prepend=np.zeros((1, 3))))


def detect_family(H: Any, P: Any, tol: float = GEOMETRY_TOL, general: bool = True,
                  mirror: bool = True) -> Family | None:
    """The closed-form family of the arm ``(H, P)`` (see the module docstring), or None.

    ``tol`` (m, and sine of an angle) decides "parallel" and "meet"; ``general=False``
    leaves out the five families that come last; ``mirror=False`` the mirrored ones."""
    h = np.ascontiguousarray(H, dtype=float)
    p = np.ascontiguousarray(P, dtype=float)
    if h.shape != (6, 3) or p.shape != (7, 3):
        raise ValueError(f"H must be (6, 3) and P (7, 3); got {h.shape} and {p.shape}")
    if not (np.all(np.isfinite(h)) and np.all(np.isfinite(p))):
        raise ValueError("H and P must be finite")
    h = h / np.linalg.norm(h, axis=1, keepdims=True)
    o = _points(p)
    c1, _, dist, par = common_normal(o[:5], h[:5], o[1:6], h[1:6], tol)
    meets = (dist <= tol) & ~par  # meets[j]: axes j and j + 1 (0-based) meet
    if par[1] and par[2] and not par[0] and not par[3] and meets[4]:
        o = o.copy()
        o[4] = o[5] = c1[4]
        return Family("three-parallel", h, _offsets(o))
    w = c1[3]
    if not (meets[3] and not par[4]) or np.linalg.norm(np.cross(w - o[5], h[5])) > tol:
        return _others(h, p, o, c1, meets, par, tol, mirror) if general else None
    o = o.copy()
    o[3] = o[4] = o[5] = w
    if par[1]:  # (axes 1-3 parallel: the wrist centre cannot leave a cylinder)
        return None if par[0] else Family("spherical-parallel", h, _offsets(o))
    if meets[0]:
        o[0] = o[1] = c1[0]
        return Family("spherical-shoulder", h, _offsets(o))
    if meets[1]:
        o[1] = o[2] = c1[1]
        return Family("spherical-intersecting", h, _offsets(o))
    return Family("spherical-general", h, _offsets(o)) if general else None


def _others(h: Array, p: Array, o: Array, c1: Array, meets: Array, par: Array, tol: float,
            mirror: bool) -> Family | None:
    """The families without a spherical wrist that come last (see detect_family)."""
    c = c1[0]  # a spherical shoulder? (not with axes 1 and 3 on one line: 5 DOF)
    if (meets[0] and not par[1] and np.linalg.norm(np.cross(h[0], h[2])) > tol
            and np.linalg.norm(np.cross(c - o[2], h[2])) <= tol):
        o = o.copy()
        o[0] = o[1] = o[2] = c
        return Family("shoulder-general", h, _offsets(o))
    if par[1] and par[2] and not par[0] and not par[3]:
        return Family("three-inner-parallel", h, _offsets(o))
    if par[0] and par[1] and not par[2] and meets[4]:
        o = o.copy()
        o[4] = o[5] = c1[4]
        return Family("first-three-parallel", h, _offsets(o))
    if mirror and ((par[2] and par[3] and not par[1] and not par[4])
                   or (par[3] and par[4] and not par[2])):
        rev = detect_family(-h[::-1], -p[::-1], tol, mirror=False)
        if rev is not None and rev.kind in mirrored.FORWARD:
            return Family("mirrored-" + rev.kind, rev.H, rev.P)
    return None


def solve(family: Family, targets: Any) -> tuple[Array, Array]:
    """Every solution of ``targets`` (N, 4, 4) or (4, 4) — rotation ``R06`` (the product
    of the six joint rotations, i.e. the TCP rotation times the home one transposed) and
    position ``p0T`` (m) — as joint angles ``(N, 8, 6)`` (rad) and validity ``(N, 8)``."""
    t = np.asarray(targets, dtype=float)
    if t.ndim == 2:
        t = t[None]
    if t.ndim != 3 or t.shape[1:] != (4, 4):
        raise ValueError(f"targets must be (4, 4) or (N, 4, 4); got {t.shape}")
    t = np.ascontiguousarray(t)
    q = np.empty((t.shape[0], 8, 6))
    ok = np.empty((t.shape[0], 8), dtype=np.bool_)
    solve_family(address(KINDS.index(family.kind)), np.ascontiguousarray(family.H, float),
                 np.ascontiguousarray(family.P, float), t, q, ok, np.empty((0, 5)))
    ok &= np.isfinite(q).all(axis=2)
    return q, ok


def arrays_of_chain(chain: Any) -> tuple[Array, Array, Array]:
    """``(H, P, R_home)`` of a 6-axis rotary chain: axes, offsets (m) and the TCP rotation
    at mechanical zero (so that a TCP target ``(R, p)`` is the family target
    ``(R R_home^T, p)``)."""
    from ...kinematics import forward

    fwd = forward(chain, np.zeros((1, chain.dof)))
    rows = chain.joint_row  # a joint's row starts on its axis
    h = fwd.directions[0, rows]
    o = np.vstack([fwd.points[0, rows], fwd.points[0, -1][None]])
    return (np.ascontiguousarray(h), _offsets(o),
            np.asarray(fwd.rotations[0, -1] @ chain.tool, dtype=float))


__all__ = ["BRANCHES", "GEOMETRY_TOL", "KINDS", "Family", "arrays_of_chain",
           "detect_family", "solve"]
