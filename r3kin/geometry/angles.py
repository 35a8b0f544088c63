"""Davenport angles: a rotation split into turns about two or three given axes.

* **Three axes** ``R = R(k1, a1) R(k2, a2) R(k3, a3)`` (Euler angles when the axes are
  coordinate axes, any unit axes here): ``R k3 = R(k1, a1) R(k2, a2) k3`` is SP2,
  ``R(k1, -a1) (R k3) = R(k2, a2) k3`` (2 pairs), then ``a3`` by SP1 on a vector ``u``
  normal to ``k3``: ``R(k3, a3) u = (R1 R2)^T R u``. Two solutions; one of them is not
  distinct when ``k2`` carries ``k3`` onto ``k1``'s line (gimbal lock: ``a1 + a3`` or
  ``a1 - a3`` fixed, the split is arbitrary and ``exact`` says whether it is consistent).
* **One axis** ``R = R(k, a)``: ``a`` by SP1 on a vector normal to ``k``; ``exact`` when
  ``R`` keeps ``k`` (``|k . R k - 1| <= 1e-9``).
* **Two axes** ``R = R(k1, a1) R(k2, a2)``: ``R k2 = R(k1, a1) k2`` gives ``a1`` by SP1,
  then ``R(k2, a2) u = R1^T R u`` for ``u`` normal to ``k2``. One solution (``k1`` not
  parallel to ``k2``); ``exact`` says whether ``R`` is such a product.
Least squares where no exact split exists: the closest SP2 / SP1 angles, flagged.
"""

from __future__ import annotations

from ..kernels._jit import njit
from ._vec import cross, dot, mtv, mv, norm, rot, scale
from .subproblems import EXACT_TOL, sp1_one, sp2_one


@njit(cache=True)
def normal_to(k):
    """A unit vector normal to the unit vector ``k``."""
    a = (1.0, 0.0, 0.0) if abs(k[0]) < 0.6 else (0.0, 1.0, 0.0)
    v = cross(k, a)
    return scale(1.0 / norm(v), v)


@njit(cache=True)
def angle_about(k, r):
    """``(a, exact)``: the angle (rad) of ``r`` (an M3) as ``R(k, a)``."""
    u = normal_to(k)
    a, e = sp1_one(k, u, mv(r, u))
    return a, e and abs(dot(mv(r, k), k) - 1.0) <= 1e-9


@njit(cache=True)
def _last(k1, k2, k3, r, a1, a2):
    """``a3`` and the residual of ``R(k3, a3) = (R1 R2)^T R`` on ``k3``."""
    u = normal_to(k3)
    # (R1 R2)^T R u = R2^T R1^T R u (each rotation once: its cos and sin serve both vectors)
    r1, r2 = rot(k1, a1), rot(k2, a2)
    a3, _ = sp1_one(k3, u, mtv(r2, mtv(r1, mv(r, u))))
    z = mtv(r2, mtv(r1, mv(r, k3)))
    return a3, norm((z[0] - k3[0], z[1] - k3[1], z[2] - k3[2]))


@njit(cache=True)
def davenport3_one(k1, k2, k3, r):
    """``(a1, a2, a3, b1, b2, b3, exact)`` (rad): the two splits
    ``r = R(k1, a1) R(k2, a2) R(k3, a3)`` (r an M3)."""
    m1, a2, n1, b2, exact = sp2_one(k1, k2, mv(r, k3), k3)
    a1, b1 = -m1, -n1
    a3, ea = _last(k1, k2, k3, r, a1, a2)
    b3, eb = _last(k1, k2, k3, r, b1, b2)
    return a1, a2, a3, b1, b2, b3, exact and ea <= EXACT_TOL and eb <= EXACT_TOL


@njit(cache=True)
def davenport2_one(k1, k2, r):
    """``(a1, a2, exact)`` (rad) with ``r = R(k1, a1) R(k2, a2)`` (r an M3)."""
    a1, e1 = sp1_one(k1, k2, mv(r, k2))
    u = normal_to(k2)
    r1 = rot(k1, a1)
    a2, _ = sp1_one(k2, u, mtv(r1, mv(r, u)))
    z = mtv(r1, mv(r, k2))
    res = norm((z[0] - k2[0], z[1] - k2[1], z[2] - k2[2]))
    return a1, a2, e1 and res <= EXACT_TOL
