"""Axes 2, 3, 4 parallel and axes 5, 6 intersecting (UR type): up to 8 solutions.

Geometry (canonical ``P``: ``p56 = 0`` at the meet ``W`` of axes 5 and 6):
``p16 = R1 (p12 + R2 (p23 + R3 (p34 + R4 p45)))``. Rotations about ``h2 = +-h3 = +-h4``
keep the component along ``h2``: ``h2 . R1^T p16 = h2 . (p12 + p23 + p34 + p45)``, SP4 for
``q1`` (shoulder, 2 roots), and ``h2 . R1^T R06 h6 = h2 . R5 h6``, SP4 for ``q5`` (wrist,
2 roots). With ``g = R1^T R06 = R234 R5 R6``, ``g h6 = R234 R5 h6`` gives the sum
``q234`` (SP1), then ``R6 = R5^T R234^T g`` gives ``q6`` (SP1). Then
``y = R1^T p16 - p12 - R234 p45 = R2 (p23 + R3 p34)``: SP3 for ``q3`` (elbow, 2 roots),
``q2`` by SP1 and
``q4 = s4 (q234 - q2 - s3 q3)`` with ``s = h . h2`` (antiparallel axes turn backwards).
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
    h1, h2, h5, h6 = v3(h, 0), v3(h, 1), v3(h, 4), v3(h, 5)
    p0, p1, p2, p3, p4, p6 = v3(p, 0), v3(p, 1), v3(p, 2), v3(p, 3), v3(p, 4), v3(p, 6)
    d1 = dot(h2, add(add(p1, p2), add(p3, p4)))
    r06, p16 = target(t, i, p6, p0)
    s1a, s1b, e1 = sp4_one(p16, h1, h2, d1)
    for si in range(2):
        t1 = s1a if si == 0 else s1b
        gh2 = mtv(mtm(rot(h1, t1), r06), h2)  # R06^T R1 h2
        w5a, w5b, e5 = sp4_one(h2, h5, h6, dot(gh2, h6))
        for wi in range(2):
            finish(h, p, r06, p16, t1, w5a if wi == 0 else w5b, e1 and e5, q, ok, i,
                   4 * si + wi)


@njit(cache=True)
def finish(h, p, r06, p16, t1, t5, exact, q, ok, i, slot):
    """Joints 2-4 and 6 once ``q1``, ``q5`` are known (``exact``: their subproblems were):
    slots ``slot`` (elbow ``+``) and ``slot + 2`` of row ``i``. Also the tail of
    :mod:`~r3kin.ik.families.three_inner_parallel` (``p56`` need not vanish)."""
    h1, h2, h3, h4, h5, h6 = v3(h, 0), v3(h, 1), v3(h, 2), v3(h, 3), v3(h, 4), v3(h, 5)
    p1, p2, p3, p4, p5 = v3(p, 1), v3(p, 2), v3(p, 3), v3(p, 4), v3(p, 5)
    s3, s4 = dot(h3, h2), dot(h4, h2)
    r1 = rot(h1, t1)
    g = mtm(r1, r06)  # R2 R3 R4 R5 R6
    x = sub(mtv(r1, p16), p1)
    # q2+q3+q4 from g h6 = R234 R5 h6, then q6 from the whole matrix
    # R6 = R5^T R234^T g: an error in the first is absorbed by the second, so
    # the orientation stays exact near the wrist singularity (h6 || h2).
    t234, _ = sp1_one(h2, rotv(h5, t5, h6), mv(g, h6))
    r234 = rot(h2, t234)
    r6 = mtm(mm(r234, rot(h5, t5)), g)
    t6, e6 = angle_about(h6, r6)
    roots = elbow(h2, h3, p2, p3, sub(x, mv(r234, add(p4, rotv(h5, t5, p5)))))
    for ei in range(2):
        t2, t3, e23 = roots[ei]
        t4 = s4 * (t234 - t2 - s3 * t3)
        put(q, ok, i, slot + 2 * ei, t1, t2, t3, t4, t5, t6, exact and e6 and e23)

