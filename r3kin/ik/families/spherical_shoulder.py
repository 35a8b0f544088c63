"""Spherical wrist, axes 1 and 2 intersecting (a spherical-shoulder type): up to 8 solutions.

Geometry (canonical ``P``: ``p01`` to the meet ``C`` of axes 1 and 2, ``p12 = 0``,
``p45 = p56 = 0``): ``p16 = R1 R2 (p23 + R3 p34)``, so ``|p23 + R3 p34| = |p16|``: SP3 for
``q3`` (elbow, 2 roots). Then ``R(h1, -q1) p16 = R(h2, q2) (p23 + R3 p34)`` is SP2
(shoulder, 2 roots); the wrist by Davenport angles (2 roots).
"""

from __future__ import annotations

import numpy as np

from ...geometry._vec import add, norm, rotv, scale, v3
from ...geometry.subproblems import sp2_one, sp3_one
from ...kernels._jit import njit
from ._wrist import admits, skip, spherical_wrist, target


@njit(cache=True)
def solve_one(h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]``."""
    solve_within(h, p, t, i, q, ok, np.empty((0, 5)))  # (ANY, writeable: one signature)


@njit(cache=True)
def solve_within(h, p, t, i, q, ok, box):
    """:func:`solve_one`, skipping the branches whose elbow or shoulder angle has no turn
    (``+ 2 pi k``) within ``box`` (6, 5) (:func:`r3kin.ik.families._wrist.admits`; their
    slots NaN, not exact); ``box`` (0, 5): none skipped."""
    h1, h2, h3 = v3(h, 0), v3(h, 1), v3(h, 2)
    p0, p2, p3, p6 = v3(p, 0), v3(p, 2), v3(p, 3), v3(p, 6)
    m2 = scale(-1.0, p2)
    r06, p16 = target(t, i, p6, p0)
    t3a, t3b, e3 = sp3_one(h3, p3, m2, norm(p16))
    for ei in range(2):
        t3 = t3a if ei == 0 else t3b
        if not admits(box, 2, t3):
            skip(q, ok, i, 2 * ei)
            skip(q, ok, i, 4 + 2 * ei)
            continue
        v = add(p2, rotv(h3, t3, p3))
        m1a, t2a, m1b, t2b, e1 = sp2_one(h1, h2, p16, v)
        if admits(box, 0, -m1a) and admits(box, 1, t2a):
            spherical_wrist(h, r06, -m1a, t2a, t3, q, ok, i, 2 * ei, e1 and e3)
        else:
            skip(q, ok, i, 2 * ei)
        if admits(box, 0, -m1b) and admits(box, 1, t2b):
            spherical_wrist(h, r06, -m1b, t2b, t3, q, ok, i, 4 + 2 * ei, e1 and e3)
        else:
            skip(q, ok, i, 4 + 2 * ei)

