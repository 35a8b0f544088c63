"""7-axis arms with one joint held: the six others as a closed-form family, compiled.

:func:`held_row` solves one pair ``(target, held value)``: it forms the six-axis target
(end-joint hold, ``mode`` 0-3: last/first joint held, six read forwards/backwards, see
:mod:`r3kin.ik.strategies.redundant`) or turns axes 4-7 of a spherical-shoulder arm about the held
axis (middle hold, ``mode`` 4), solves the family (its solver's address ``solver``,
:func:`r3kin.ik.families.dispatch.address`) and writes source joint values
``q = (theta - offset) * sign`` of all seven joints, the held one exactly as given.
"""

from __future__ import annotations

import numpy as np

from ...geometry._vec import add, mm, mmt, mtv, mv, rot, sub, transpose, v3
from ...kernels._jit import njit
from .dispatch import solve_family


@njit(cache=True)
def _m4(a):
    """The rotation rows and translation of a (4, 4) array."""
    return (((a[0, 0], a[0, 1], a[0, 2]), (a[1, 0], a[1, 1], a[1, 2]),
             (a[2, 0], a[2, 1], a[2, 2])), (a[0, 3], a[1, 3], a[2, 3]))


@njit(cache=True)
def _compose(ra, pa, rb, pb):
    """``(ra, pa) (rb, pb)``."""
    return mm(ra, rb), add(mv(ra, pb), pa)


@njit(cache=True)
def _inverse(r, p):
    return transpose(r), mtv(r, (-p[0], -p[1], -p[2]))


@njit(cache=True)
def scratch(P):
    """Work arrays of :func:`held_row` for the family offsets ``P`` (7, 3): ``x`` (1, 4, 4),
    ``six`` (1, 8, 6), ``good`` (1, 8), ``hh`` (6, 3), ``pp`` (7, 3) and ``pts`` (7, 3),
    the points on the six axes and the TCP at held value 0."""
    x = np.zeros((1, 4, 4))
    x[0, 3, 3] = 1.0
    pts = np.empty((7, 3))
    acc = (0.0, 0.0, 0.0)
    for r in range(7):
        acc = add(acc, v3(P, r))
        pts[r, 0], pts[r, 1], pts[r, 2] = acc
    return (x, np.empty((1, 8, 6)), np.empty((1, 8), dtype=np.bool_), np.empty((6, 3)),
            P.copy(), pts)


@njit(cache=True, inline=True)
def held_row(mode, solver, H, P, hj, oj, m, home_r, order, j, offset, sign, target, value,
             q, ok, r, sc, box):
    """The 8 candidates of ``target`` (4, 4) with joint ``j`` held at source value
    ``value`` into row ``r`` of ``q`` (R, 8, 7) and ``ok`` (R, 8): ``H``, ``P`` the six's
    canonical family arrays (held value 0 for ``mode`` 4), ``hj``, ``oj`` (1, 3) the held
    axis and a point on it, ``m`` the home tool pose, ``home_r`` the six's home tool
    rotation, ``order`` (6,) the arm's joint of each family axis; ``sc``: :func:`scratch`;
    ``box`` (6, 5): a spherical-shoulder family skips the branches it rules out
    (:func:`r3kin.ik.families._wrist.admits`; (0, 5): none; the other families ignore
    it)."""
    x, six, good, hh, pp, pts = sc
    mr, mp = _m4(m)
    o = v3(oj, 0)
    h = v3(hj, 0)
    t = value * sign[j] + offset[j]
    tr, tp = _m4(target)
    hs = H
    if mode == 4:
        e = rot(h, t)
        for a in range(6):
            if 2 <= a < 6:
                hh[a, 0], hh[a, 1], hh[a, 2] = mv(e, v3(H, a))
            else:
                hh[a, 0], hh[a, 1], hh[a, 2] = H[a, 0], H[a, 1], H[a, 2]
        prev = (0.0, 0.0, 0.0)
        for a in range(7):
            pt = v3(pts, a)
            if a >= 2:
                pt = add(mv(e, sub(pt, o)), o)
            pp[a, 0], pp[a, 1], pp[a, 2] = sub(pt, prev)
            prev = pt
        hs = hh
        xr, xp = mmt(tr, mm(e, mr)), tp  # T*_R (E M_R)^T
    else:
        sgn = -1.0 if mode == 0 or mode == 2 else 1.0
        er = rot(h, sgn * t)
        ep = sub(o, mv(er, o))
        if mode == 0:  # X = T* M^-1 E(-t)
            ir, ip = _inverse(mr, mp)
            ar, ap = _compose(tr, tp, ir, ip)
            xr, xp = _compose(ar, ap, er, ep)
        elif mode == 1:  # X = E(t) M T*^-1
            ir, ip = _inverse(tr, tp)
            ar, ap = _compose(er, ep, mr, mp)
            xr, xp = _compose(ar, ap, ir, ip)
        elif mode == 2:  # X = E(-t) T*
            xr, xp = _compose(er, ep, tr, tp)
        else:  # X = M T*^-1 E(t)
            ir, ip = _inverse(tr, tp)
            ar, ap = _compose(mr, mp, ir, ip)
            xr, xp = _compose(ar, ap, er, ep)
        xr = mmt(xr, _m4(home_r)[0])  # the product of the six rotations
    for a in range(3):
        for b in range(3):
            x[0, a, b] = xr[a][b]
        x[0, a, 3] = xp[a]
    solve_family(solver, hs, pp if mode == 4 else P, x, six, good, box)
    for s in range(8):
        fin = True
        for c in range(6):
            jj = order[c]
            v = six[0, s, c]
            fin = fin and np.isfinite(v)
            q[r, s, jj] = (v - offset[jj]) * sign[jj]
        q[r, s, j] = value
        ok[r, s] = good[0, s] and fin
