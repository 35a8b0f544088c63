"""Spherical wrist, axes 2 and 3 intersecting (Kinova Jaco type): up to 8 solutions.

Geometry (canonical ``P``: ``p23 = 0`` at the meet ``D`` of axes 2 and 3, ``p45 = p56 = 0``):
``p16 = R1 (p12 + R2 R3 p34)``, so ``|R1^T p16 - p12| = |p34|``: SP3 for ``-q1``
(shoulder, 2 roots). Then ``R(h2, -q2) y = R(h3, q3) p34`` with ``y = R1^T p16 - p12`` is
SP2 (elbow, 2 roots); the wrist by Davenport angles (2 roots).
"""

from __future__ import annotations

from ...geometry._vec import mtv, norm, rot, sub, v3
from ...geometry.subproblems import sp2_one, sp3_one
from ...kernels._jit import njit
from ._wrist import spherical_wrist, target


@njit(cache=True)
def solve_one(h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]``."""
    h1, h2, h3 = v3(h, 0), v3(h, 1), v3(h, 2)
    p0, p1, p3, p6 = v3(p, 0), v3(p, 1), v3(p, 3), v3(p, 6)
    d = norm(p3)
    r06, p16 = target(t, i, p6, p0)
    m1a, m1b, e1 = sp3_one(h1, p16, p1, d)
    for si in range(2):
        t1 = -(m1a if si == 0 else m1b)
        y = sub(mtv(rot(h1, t1), p16), p1)
        m2a, t3a, m2b, t3b, e2 = sp2_one(h2, h3, y, p3)
        spherical_wrist(h, r06, t1, -m2a, t3a, q, ok, i, 4 * si, e1 and e2)
        spherical_wrist(h, r06, t1, -m2b, t3b, q, ok, i, 4 * si + 2, e1 and e2)

