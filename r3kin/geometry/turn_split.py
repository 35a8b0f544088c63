"""A rotation split about a fixed axis and a two-axis wrist, branch and fallback chosen.

``m = R(p, phi) R(w1, t1) R(w2, t2)`` (the paper's yaw + ball joint / wrist, Davenport
angles about the unit axes ``p, w1, w2``): ``p . (m w2) = p . R(w1, t1) w2`` is SP4 in
``t1`` — ``branch`` (+-1) picks the sign of its ``arccos`` — then ``phi`` turns the image
of ``w2`` onto ``m w2`` about ``p`` (SP1) and ``t2`` follows from a vector normal to ``w2``
(SP1). Where ``R(w1, t1) w2`` or ``m w2`` lies on ``p``'s line the split is singular and
``phi = phi_pref``; an infeasible ``m`` gets the clamped nearest ``t1``.
"""

from __future__ import annotations

import math

from ..kernels._jit import njit
from ..kernels.trig import cos_sin
from ._vec import cross, dot, mv, norm, rotv, scale

#: Below this (unit-vector) distance from ``p``'s line the split is singular.
SINGULAR = 1e-10


@njit(cache=True)
def turn_split_one(m, p, w1, w2, branch, phi_pref):
    """``(phi, t1, t2, feasible)`` (rad) of ``m = R(p, phi) R(w1, t1) R(w2, t2)`` (m an M3,
    axes V3 unit vectors)."""
    k = dot(w1, w2)
    w12 = cross(w1, w2)
    c0 = k * dot(p, w1)
    a = dot(p, w2) - c0
    b = dot(p, w12)
    r = math.hypot(a, b)
    mw = mv(m, w2)
    lhs = dot(p, mw)
    x = (lhs - c0) / r if r > 0 else 0.0
    feasible = abs(x) <= 1.0 + 1e-12
    t1 = math.atan2(b, a) + branch * math.acos(max(-1.0, min(1.0, x)))
    c1, s1 = cos_sin(t1)
    v = (w2[0] * c1 + w12[0] * s1 + k * w1[0] * (1 - c1),
         w2[1] * c1 + w12[1] * s1 + k * w1[1] * (1 - c1),
         w2[2] * c1 + w12[2] * s1 + k * w1[2] * (1 - c1))
    vpd = dot(v, p)
    vp = (v[0] - vpd * p[0], v[1] - vpd * p[1], v[2] - vpd * p[2])
    mp = (mw[0] - lhs * p[0], mw[1] - lhs * p[1], mw[2] - lhs * p[2])
    if norm(vp) < SINGULAR or norm(mp) < SINGULAR:
        phi = phi_pref
    else:
        phi = math.atan2(dot(cross(vp, mp), p), dot(vp, mp))
    xa0 = (1.0, 0.0, 0.0) if abs(w2[0]) < 0.9 else (0.0, 1.0, 0.0)
    xa = cross(w2, xa0)
    xa = scale(1.0 / norm(xa), xa)
    nx = rotv(w1, -t1, rotv(p, -phi, mv(m, xa)))
    return phi, t1, math.atan2(dot(cross(xa, nx), w2), dot(xa, nx)), feasible
