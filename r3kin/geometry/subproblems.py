"""The canonical subproblems 1-4 (Paden–Kahan; IK-Geo's least-squares forms), one target each.

Every function here is a compiled kernel on ``V3`` tuples (see :mod:`r3kin.geometry._vec`);
the batched public forms over ``(N, 3)`` arrays are in :mod:`r3kin.geometry.batch`.
``R(k, a)`` is the right-handed rotation by ``a`` (rad) about the unit axis ``k``; vectors
are in metres (or unitless directions). Each returns its angle(s) and ``exact``: whether
the equation has an exact root (within :data:`EXACT_TOL`); when it has none, the angle(s)
returned are the least-squares ones (the closest the rotation can come), as in IK-Geo.

* **SP1** ``R(k, a) p = q``: the angle turning ``p`` onto ``q`` about ``k``,
  ``a = atan2(k . (p' x q'), p' . q')`` on the projections ``p' = p - (k . p) k``, ``q'``
  likewise; least squares: the ``a`` minimising ``|R(k, a) p - q|`` (exact iff
  ``|p| = |q|`` and ``k . p = k . q``).
* **SP4** ``h . R(k, a) p = d``: with ``h . R p = (h.k)(k.p) + r cos(a - phi)``,
  ``r cos(phi) = h . p - (h.k)(k.p)``, ``r sin(phi) = h . (k x p)``, the roots are
  ``a = phi +- arccos((d - (h.k)(k.p)) / r)`` (2 roots, ``+`` first); no root: the angle
  of the nearest value, twice.
* **SP3** ``|R(k, a) p - q| = d``: since ``|R p - q|^2 = |p|^2 + |q|^2 - 2 q . R p``, it is
  SP4 with ``h = q`` and ``d' = (|p|^2 + |q|^2 - d^2) / 2`` (2 roots; no root: the angle
  whose distance is nearest ``d``).
* **SP2** ``R(k1, a1) p1 = R(k2, a2) p2``: both sides on the circle about ``k2`` through
  ``p2`` means ``k2 . R(k1, a1) p1 = k2 . p2`` (SP4 for ``a1``, 2 roots), then ``a2`` by
  SP1; ``p1``, ``p2`` are normalised first (least squares for unequal lengths, exact iff
  ``|p1| = |p2|`` and the cones meet).
"""

from __future__ import annotations

import math

from ..kernels._jit import njit
from ..kernels.trig import atan2
from ._vec import cross, dot, norm, rotv, scale, sub

#: Residual (m, or unitless for directions) below which a subproblem counts as exact.
EXACT_TOL = 1e-9


@njit(cache=True)
def sp1_one(k, p, q):
    """SP1: ``(a, exact)`` with ``R(k, a) p`` closest to ``q`` (rad)."""
    kp = dot(k, p)
    kq = dot(k, q)
    # on the plane normal to k first: p . q - (k.p)(k.q) cancels when p or q lies near
    # k (1e-12 rad lost at |p x k| ~ 0.01 |p|); the projections' subtraction loses
    # ~1e-16 of |p| only (tests/test_geometry.py)
    pn, qn = sub(p, scale(kp, k)), sub(q, scale(kq, k))
    a = atan2(dot(k, cross(pn, qn)), dot(pn, qn))
    exact = abs(norm(p) - norm(q)) <= EXACT_TOL and abs(kp - kq) <= EXACT_TOL
    return a, exact


@njit(cache=True)
def sp4_one(h, k, p, d):
    """SP4: ``(a_plus, a_minus, exact)``, the roots of ``h . R(k, a) p = d`` (rad).

    When ``h . R(k, a) p`` does not depend on ``a`` (``r = 0``) both angles are 0 and
    ``exact`` says whether the constant equals ``d``."""
    hk = dot(h, k)
    kp = dot(k, p)
    c0 = hk * kp
    x = dot(h, p) - c0
    y = dot(h, cross(k, p))
    r = math.sqrt(x * x + y * y)  # (not hypot: no overflow at lengths in m, and quicker)
    if r <= 1e-14:
        return 0.0, 0.0, abs(d - c0) <= EXACT_TOL
    phi = atan2(y, x)
    c = (d - c0) / r
    exact = abs(d - c0) <= r + EXACT_TOL
    if c >= 1.0:
        return phi, phi, exact
    if c <= -1.0:
        return phi + math.pi, phi + math.pi, exact
    w = math.acos(c)
    return phi + w, phi - w, exact


@njit(cache=True)
def sp3_one(k, p, q, d):
    """SP3: ``(a_plus, a_minus, exact)``, the roots of ``|R(k, a) p - q| = d`` (rad)."""
    e = 0.5 * (dot(p, p) + dot(q, q) - d * d)
    a1, a2, exact = sp4_one(q, k, p, e)
    if not exact:  # SP4's tolerance is on q . R p (m^2); decide on the distance (m)
        exact = abs(norm(sub(rotv(k, a1, p), q)) - d) <= EXACT_TOL
    return a1, a2, exact


@njit(cache=True)
def sp2_one(k1, k2, p1, p2):
    """SP2: ``(a1_plus, a2_plus, a1_minus, a2_minus, exact)`` with
    ``R(k1, a1) p1 = R(k2, a2) p2`` (rad), pairs in SP4's root order of ``a1``."""
    n1 = norm(p1)
    n2 = norm(p2)
    u1 = scale(1.0 / n1, p1) if n1 > 0.0 else p1
    u2 = scale(1.0 / n2, p2) if n2 > 0.0 else p2
    a, b, exact = sp4_one(k2, k1, u1, dot(k2, u2))
    ta, _ = sp1_one(k2, u2, rotv(k1, a, u1))
    tb, _ = sp1_one(k2, u2, rotv(k1, b, u1))
    exact = exact and abs(n1 - n2) <= EXACT_TOL
    return a, ta, b, tb, exact
