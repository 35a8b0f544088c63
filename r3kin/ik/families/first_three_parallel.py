"""Axes 1, 2, 3 parallel and axes 5, 6 intersecting: up to 8 solutions (EAIK's
three-parallel-two-intersecting class with the parallel axes first).

Geometry (canonical ``P``: ``p56 = 0`` at the meet ``W`` of axes 5 and 6):
``p16 = R1 (p12 + R2 (p23 + R3 (p34 + R4 p45)))``. Rotations about ``h1 = +-h2 = +-h3``
keep the component along ``h1``: ``h1 . p16 = h1 . (p12 + p23 + p34) + h1 . R4 p45``, SP4
for ``q4`` (shoulder, 2 roots), and ``h1 . R06 h6 = (R4^T h1) . R5 h6``, SP4 for ``q5``
(wrist, 2 roots). With ``R06 = R(h1, q123) R4 R5 R6``: ``R06 h6 = R(h1, q123) R4 R5 h6``
gives the sum ``q123`` (SP1), then ``R6 = (R(h1, q123) R4 R5)^T R06`` gives ``q6`` (SP1).
Then ``y = p16 - R(h1, q123) (p34 + R4 p45) = R1 (p12 + R2 p23)``: SP3 for ``q2`` (elbow,
2 roots), ``q1`` by SP1 and ``q3 = s3 (q123 - q1 - s2 q2)`` with ``s = h . h1``.
"""

from __future__ import annotations

from ...geometry._vec import add, dot, mm, mtm, mtv, mv, rot, rotv, sub, v3
from ...geometry.angles import angle_about
from ...geometry.subproblems import sp1_one, sp4_one
from ...kernels._jit import njit
from ._wrist import elbow, put, target


@njit(cache=True)
def solve_one(h, p, t, i, q, ok):
    """Row ``i`` of ``q`` (N, 8, 6) rad and ``ok`` (N, 8) for the target ``t[i]``."""
    h1, h2, h3, h4, h5, h6 = v3(h, 0), v3(h, 1), v3(h, 2), v3(h, 3), v3(h, 4), v3(h, 5)
    p0, p1, p2, p3, p4, p6 = v3(p, 0), v3(p, 1), v3(p, 2), v3(p, 3), v3(p, 4), v3(p, 6)
    s2, s3 = dot(h2, h1), dot(h3, h1)
    r06, p16 = target(t, i, p6, p0)
    r6h6 = mv(r06, h6)
    s4a, s4b, e4 = sp4_one(h1, h4, p4, dot(h1, p16) - dot(h1, add(add(p1, p2), p3)))
    for si in range(2):
        t4 = s4a if si == 0 else s4b
        r4 = rot(h4, t4)
        w5a, w5b, e5 = sp4_one(mtv(r4, h1), h5, h6, dot(h1, r6h6))
        for wi in range(2):
            t5 = w5a if wi == 0 else w5b
            a45 = mm(r4, rot(h5, t5))
            t123, _ = sp1_one(h1, mv(a45, h6), r6h6)
            r6 = mtm(mm(rot(h1, t123), a45), r06)
            t6, e6 = angle_about(h6, r6)
            roots = elbow(h1, h2, p1, p2, sub(p16, rotv(h1, t123, add(p3, mv(r4, p4)))))
            for ei in range(2):
                t1, t2, e12 = roots[ei]
                t3 = s3 * (t123 - t1 - s2 * t2)
                put(q, ok, i, 4 * si + 2 * ei + wi, t1, t2, t3, t4, t5, t6,
                    e4 and e5 and e6 and e12)

