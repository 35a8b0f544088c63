"""Spherical wrist, general first three axes (no two of axes 1-3 parallel or meeting):
up to 8 solutions (IK-Geo's ``IK_spherical``).

Geometry (canonical ``P``: ``p45 = p56 = 0``, the wrist centre ``W`` on axes 4-6):
``p16 = R1 (p12 + R2 (p23 + R3 p34))``, i.e.
``-p12 + R(-h1, q1) p16 = R(h2, q2) (p23 + R(h3, q3) p34)``: SP5 for ``(q1, q2, q3)``
(up to 4 roots, in ascending order of ``q1``: root ``2 s + e`` fills slots ``4 s + 2 e``
and ``4 s + 2 e + 1``); the wrist ``R4 R5 R6 = (R1 R2 R3)^T R06`` by Davenport angles
(2 roots). A slot without a root holds zeros for joints 1-3 (``valid = False``).
"""

from __future__ import annotations

import numpy as np

from ...geometry._vec import scale, v3
from ...kernels._jit import njit
from ._wrist import sp5_sorted, spherical_wrist, target


@njit(cache=True)
def solve_one(h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]``."""
    h1, h2, h3 = v3(h, 0), v3(h, 1), v3(h, 2)
    p0, p1, p2, p3, p6 = v3(p, 0), v3(p, 1), v3(p, 2), v3(p, 3), v3(p, 6)
    r06, p16 = target(t, i, p6, p0)
    roots = np.zeros((4, 4))
    sp5_sorted(scale(-1.0, p1), p16, p2, p3, scale(-1.0, h1), h2, h3, roots)
    for j in range(4):  # columns past the roots are zeros with exact = 0
        spherical_wrist(h, r06, roots[0, j], roots[1, j], roots[2, j], q, ok, i, 2 * j,
                        roots[3, j] > 0.5)

