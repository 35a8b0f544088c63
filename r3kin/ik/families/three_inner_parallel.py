"""Axes 2, 3, 4 parallel, axes 5 and 6 anywhere (IK-Geo's ``IK_3_parallel``): up to 8
solutions.

Geometry: ``p16 = R1 (p12 + R2 (p23 + R3 (p34 + R4 (p45 + R5 p56))))``. Rotations about
``h2 = +-h3 = +-h4`` keep the component along ``h2``, so, for the position and for the
tool axis,

    h2 . R(-h1, q1) p16 + h2 . R(h5, q5) (-p56) = h2 . (p12 + p23 + p34 + p45)
    h2 . R(-h1, q1) R06 h6 + h2 . R(h5, q5) (-h6) = 0

is SP6 in ``(q1, q5)`` (up to 4 roots, in ascending order of ``q1``: root ``2 s + w`` is
shoulder ``s``, wrist ``w``); joints 2-4 and 6 then as in the UR type
(:func:`r3kin.ik.families.three_parallel.finish`: SP1 for ``q2 + q3 + q4`` and ``q6``,
SP3 for ``q3`` (elbow, 2 roots), SP1 for ``q2``). A root whose two equations miss by more
than :data:`~r3kin.geometry.subproblems.EXACT_TOL` is flagged not exact; slots without a
root hold zeros for ``q1``, ``q5`` (``valid = False``).
"""

from __future__ import annotations

import numpy as np

from ...geometry._vec import add, dot, mv, rotv, scale, v3
from ...geometry.sp56 import sp6_one
from ...geometry.subproblems import EXACT_TOL
from ...kernels._jit import njit
from ._wrist import target
from .three_parallel import finish


@njit(cache=True)
def solve_one(h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]``."""
    h1, h2, h5, h6 = v3(h, 0), v3(h, 1), v3(h, 4), v3(h, 5)
    p0, p1, p2, p3, p4, p5, p6 = (v3(p, 0), v3(p, 1), v3(p, 2), v3(p, 3), v3(p, 4),
                                  v3(p, 5), v3(p, 6))
    d1 = dot(h2, add(add(p1, p2), add(p3, p4)))
    r06, p16 = target(t, i, p6, p0)
    r6h6 = mv(r06, h6)
    m1, m5, m56, m6 = scale(-1.0, h1), h5, scale(-1.0, p5), scale(-1.0, h6)
    a = np.zeros(4)
    b = np.zeros(4)
    n = sp6_one(h2, m1, p16, h2, m5, m56, h2, m1, r6h6, h2, m5, m6, d1, 0.0, a, b)
    for j in range(1, n):  # insertion sort by q1
        k = j
        while k > 0 and a[k] < a[k - 1]:
            a[k], a[k - 1] = a[k - 1], a[k]
            b[k], b[k - 1] = b[k - 1], b[k]
            k -= 1
    for j in range(4):
        exact = False
        if j < n:
            r1 = dot(h2, rotv(m1, a[j], p16)) + dot(h2, rotv(m5, b[j], m56)) - d1
            r2 = dot(h2, rotv(m1, a[j], r6h6)) + dot(h2, rotv(m5, b[j], m6))
            exact = abs(r1) <= EXACT_TOL and abs(r2) <= EXACT_TOL
        finish(h, p, r06, p16, a[j], b[j], exact, q, ok, i, 4 * (j // 2) + j % 2)

