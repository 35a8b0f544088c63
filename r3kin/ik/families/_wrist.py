"""The pieces every family shares: reading a target, writing a branch, the two-link elbow
(SP3 + SP1), SP5's roots in a fixed order (compiled)."""

from __future__ import annotations

import math

import numpy as np

from ...geometry._vec import add, m3, mm, mtm, mv, norm, rot, rotv, scale, sub, v3
from ...geometry.angles import davenport3_one
from ...geometry.sp56 import sp5_one
from ...geometry.subproblems import EXACT_TOL, sp1_one, sp3_one
from ...kernels._jit import njit


@njit(cache=True)
def target(t, i, p6, p0):
    """Target ``i`` of ``t`` (N, 4, 4) as ``(R06, p16)``: the product of the six joint
    rotations and ``p0T - R06 p6 - p0`` (m), the point the first joints must place."""
    r = m3(t, i)
    p = (t[i, 0, 3], t[i, 1, 3], t[i, 2, 3])
    return r, sub(sub(p, mv(r, p6)), p0)


@njit(cache=True)
def spherical_wrist(h, r06, t1, t2, t3, q, ok, i, slot, exact):
    """Joints 4-6 of a spherical wrist for the first three ``t1..t3``: slots ``slot`` and
    ``slot + 1`` of row ``i`` (wrist root ``+`` then ``-``)."""
    r03 = mm(mm(rot(v3(h, 0), t1), rot(v3(h, 1), t2)), rot(v3(h, 2), t3))
    a4, a5, a6, b4, b5, b6, ew = davenport3_one(v3(h, 3), v3(h, 4), v3(h, 5), mtm(r03, r06))
    put(q, ok, i, slot, t1, t2, t3, a4, a5, a6, exact and ew)
    put(q, ok, i, slot + 1, t1, t2, t3, b4, b5, b6, exact and ew)


@njit(cache=True)
def elbow(ka, kb, pa, pb, y):
    """The two ``(ta, tb, exact)`` (rad) of ``R(ka, ta) (pa + R(kb, tb) pb) = y`` (m): SP3
    for ``tb`` (``|R(kb, tb) pb + pa| = |y|``, elbow ``+`` first), then SP1 for ``ta``."""
    ba, bb, eb = sp3_one(kb, pb, scale(-1.0, pa), norm(y))
    ta, ea = sp1_one(ka, add(pa, rotv(kb, ba, pb)), y)
    tb, eb2 = sp1_one(ka, add(pa, rotv(kb, bb, pb)), y)
    return (ta, ba, eb and ea), (tb, bb, eb and eb2)


@njit(cache=True)
def put(q, ok, i, s, a, b, c, d, e, f, exact):
    q[i, s, 0] = a
    q[i, s, 1] = b
    q[i, s, 2] = c
    q[i, s, 3] = d
    q[i, s, 4] = e
    q[i, s, 5] = f
    ok[i, s] = exact


@njit(cache=True)
def sp5_sorted(p0, p1, p2, p3, k1, k2, k3, a):
    """SP5 ``p0 + R(k1, a1) p1 = R(k2, a2) (p2 + R(k3, a3) p3)``
    (:func:`r3kin.geometry.sp56.sp5_one`): its ``n`` (returned, 0-4) solutions into the
    columns of ``a`` (4, 4): rows ``a1, a2, a3`` (rad) and ``exact`` (1.0 when the
    equation's residual is within :data:`~r3kin.geometry.subproblems.EXACT_TOL` m, else
    0.0), in ascending order of ``a1`` (so a slot's root does not depend on the root
    finder's order). (Rows, not columns, of ``a`` go to SP5: C-contiguous like every other
    caller's, one compiled specialisation of SP5 / SP6.)"""
    n = sp5_one(p0, p1, p2, p3, k1, k2, k3, a[0], a[1], a[2])
    for j in range(n):
        v1 = add(p0, rotv(k1, a[0, j], p1))
        v3 = rotv(k2, a[1, j], add(p2, rotv(k3, a[2, j], p3)))
        a[3, j] = 1.0 if norm(sub(v1, v3)) <= EXACT_TOL else 0.0
    for j in range(1, n):  # insertion sort of at most 4 columns by a1
        k = j
        while k > 0 and a[0, k] < a[0, k - 1]:
            for c in range(4):
                a[c, k], a[c, k - 1] = a[c, k - 1], a[c, k]
            k -= 1
    return n


#: No box: every angle admitted (:func:`admits`).
ANY = np.empty((0, 5))
#: Margin (rad) beyond a box's slack: a skipped angle is never a rounding case.
_MARGIN = 1e-9


@njit(cache=True)
def admits(box, c, theta):
    """Whether axis ``c``'s angle ``theta`` (rad) has a turn ``theta + 2 pi k`` whose source
    value ``(theta - offset) * sign`` lies within ``[lo - slack, hi + slack]`` of ``box``
    (rows ``offset, sign, lo, hi, slack``); always for an empty ``box``."""
    if box.shape[0] == 0 or not np.isfinite(theta):
        return True
    lo = box[c, 2] - box[c, 4] - _MARGIN
    hi = box[c, 3] + box[c, 4] + _MARGIN
    if not (hi - lo < 2.0 * math.pi):
        return True
    v = (theta - box[c, 0]) * box[c, 1]
    v += 2.0 * math.pi * math.ceil((lo - v) / (2.0 * math.pi))  # the first turn >= lo
    return v <= hi


@njit(cache=True)
def skip(q, ok, i, slot):
    """Slots ``slot`` and ``slot + 1`` of row ``i`` not solved (NaN, not exact)."""
    for s in range(slot, slot + 2):
        put(q, ok, i, s, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan, False)
