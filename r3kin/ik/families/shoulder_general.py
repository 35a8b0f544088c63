"""Spherical shoulder (axes 1-3 meet in a point), general last three axes: up to 8
solutions (the spherical-wrist case read from the tool, as EAIK does by inverting the
chain).

Geometry (canonical ``P``: ``p12 = p23 = 0``, ``p01`` to the shoulder centre ``S`` on
axes 1-3): ``p0T = p01 + R03 (p34 + R4 (p45 + R5 (p56 + R6 p6T)))`` with
``R03 = R06 (R4 R5 R6)^T``; with ``x = R06^T (p0T - p01)`` this is
``-p56 + R(h6, q6) (x - p6T) = R(-h5, q5) (p45 + R(-h4, q4) p34)``: SP5 for
``(q6, q5, q4)`` (up to 4 roots, in ascending order of ``q6``: root ``2 s + e`` fills slots
``4 s + 2 e`` and ``4 s + 2 e + 1``); the shoulder ``R1 R2 R3 = R06 R6^T R5^T R4^T`` by
Davenport angles (2 roots). A slot without a root holds zeros for joints 4-6
(``valid = False``).
"""

from __future__ import annotations

import numpy as np

from ...geometry._vec import m3, mm, mtv, rot, scale, sub, v3
from ...geometry.angles import davenport3_one
from ...kernels._jit import njit
from ._wrist import put, sp5_sorted


@njit(cache=True)
def solve_one(h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]``."""
    h1, h2, h3, h4, h5, h6 = v3(h, 0), v3(h, 1), v3(h, 2), v3(h, 3), v3(h, 4), v3(h, 5)
    p0, p3, p4, p5, p6 = v3(p, 0), v3(p, 3), v3(p, 4), v3(p, 5), v3(p, 6)
    r06 = m3(t, i)
    x = mtv(r06, sub((t[i, 0, 3], t[i, 1, 3], t[i, 2, 3]), p0))
    roots = np.zeros((4, 4))
    sp5_sorted(scale(-1.0, p5), sub(x, p6), p4, p3, h6, scale(-1.0, h5), scale(-1.0, h4),
               roots)
    for j in range(4):  # columns past the roots are zeros with exact = 0
        t6, t5, t4 = roots[0, j], roots[1, j], roots[2, j]
        r03 = mm(mm(mm(r06, rot(h6, -t6)), rot(h5, -t5)), rot(h4, -t4))
        a1, a2, a3, b1, b2, b3, ew = davenport3_one(h1, h2, h3, r03)
        exact = roots[3, j] > 0.5 and ew
        put(q, ok, i, 2 * j, a1, a2, a3, t4, t5, t6, exact)
        put(q, ok, i, 2 * j + 1, b1, b2, b3, t4, t5, t6, exact)

