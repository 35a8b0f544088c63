"""Spherical wrist, axes 2 and 3 parallel (PUMA, KUKA KR, ABB IRB type): up to 8 solutions.

Geometry (canonical ``P``: ``p45 = p56 = 0``, the wrist centre ``W`` on axes 4-6):
``p16 = R1 (p12 + R2 (p23 + R3 p34))``. Rotations about ``h2 = +-h3`` keep the component
along ``h2``, so ``h2 . R1^T p16 = h2 . (p12 + p23 + p34)``: SP4 for ``q1`` (shoulder,
2 roots). Then ``y = R1^T p16 - p12 = R2 (p23 + R3 p34)`` and ``|p23 + R3 p34| = |y|``:
SP3 for ``q3`` (elbow, 2 roots); ``q2`` by SP1; the wrist ``R4 R5 R6 = (R1 R2 R3)^T R06``
by Davenport angles (wrist, 2 roots).
"""

from __future__ import annotations

from ...geometry._vec import add, dot, mtv, rot, sub, v3
from ...geometry.subproblems import sp4_one
from ...kernels._jit import njit
from ._wrist import elbow, spherical_wrist, target


@njit(cache=True)
def solve_one(h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]``."""
    h1, h2, h3 = v3(h, 0), v3(h, 1), v3(h, 2)
    p0, p1, p2, p3, p6 = v3(p, 0), v3(p, 1), v3(p, 2), v3(p, 3), v3(p, 6)
    d1 = dot(h2, add(add(p1, p2), p3))
    r06, p16 = target(t, i, p6, p0)
    s1a, s1b, e1 = sp4_one(p16, h1, h2, d1)
    for si in range(2):
        t1 = s1a if si == 0 else s1b
        y = sub(mtv(rot(h1, t1), p16), p1)
        roots = elbow(h2, h3, p2, p3, y)
        for ei in range(2):
            t2, t3, e23 = roots[ei]
            spherical_wrist(h, r06, t1, t2, t3, q, ok, i, 4 * si + 2 * ei, e1 and e23)

