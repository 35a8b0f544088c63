"""The compiled root search of :mod:`r3kin.ik.strategies.search`: joints 2-4 per joint-1
angle, ``f``, brackets and roots, one loop over targets x position branches (subproblems
of :mod:`r3kin.geometry`).

For one target (rotation ``g`` of the six NVO rotations, point ``p*`` where the meet ``P``
of axes 5 and 6 must go) and a joint-1 angle ``t``, :func:`branch_at` places ``P`` by two
subproblems (case 0 ``"parallel-23"``: SP4 then SP3 then SP1; case 1 ``"intersect-12"``:
SP3 then SP2; case 2 ``"intersect-23"``: SP3 then SP2; branch ``b = 2 shoulder + elbow``,
0 for a subproblem's ``+`` root) and returns joints 2-4, ``f(t) = h5 . G h6 - h5 . h6``,
whether both subproblems are exact, and their *slack* ``1 - |cos|`` (negative where the
branch does not exist; a continuous measure of how nearly it does). :func:`solve_kernel`
runs the module docstring of :mod:`r3kin.ik.strategies.search` on every target and branch.
"""

from __future__ import annotations

import math

import numpy as np

from ...geometry._vec import add, cross, dot, m3, mm, mmt, mtm, mv, norm, rot, rotv, sgn, sub, v3
from ...geometry.angles import normal_to
from ...geometry.subproblems import sp1_one, sp2_one, sp3_one, sp4_one
from ...kernels._jit import njit

#: Roots kept per position branch (solution slots: 4 branches x this).
ROOTS = 6
#: Golden-section steps locating the peak of a branch's slack between two samples.
GOLDEN = 40
#: Samples between the end of a branch and the last exact grid sample before it.
END_SAMPLES = 16
#: Samples of the fine grid laid over two coarse intervals around a suspicious sample.
FINE = 65
#: A branch whose slack comes within this of 0 between two samples is looked at closely.
NEAR_SLACK = 0.25
#: |f| below this with no sign change (two close roots?) is looked at closely.
NEAR_F = 0.1
#: False-position steps of the root refinement (the bracket shrinks superlinearly).
REFINE = 60
#: Largest number of steps locating the end of a position branch (to ~1e-12 rad).
BISECT = 60
#: Brackets kept per branch of one target.
CAPACITY = 128
#: Two roots of one branch closer than this (rad) are one.
SAME_ROOT = 1e-9
CASES = ("parallel-23", "intersect-12", "intersect-23")


@njit(cache=True)
def _slack(h, k, p, d):
    """``1 - |cos|`` of SP4 ``h . R(k, a) p = d`` (-1 where ``h . R p`` is constant)."""
    kp = dot(k, p)
    hk = dot(h, k)
    x = dot(h, p) - kp * hk
    y = dot(h, cross(k, p))
    r = math.hypot(x, y)
    if r <= 1e-9:
        return -1.0
    return 1.0 - abs(d - kp * hk) / r


@njit(cache=True)
def _slack3(k, p, q, d):
    """:func:`_slack` of SP3 ``|R(k, a) p - q| = d``."""
    return _slack(q, k, p, 0.5 * (dot(p, p) + dot(q, q) - d * d))


@njit(cache=True)
def branch_at(case, h, o, c, p, ps, t, b):
    """Joints 2-4 ``(a1, a2, a3)`` (rad), ``f``, exact, slack of branch ``b`` at joint-1
    angle ``t`` (module docstring); ``h``, ``o`` (6, 3) axes and points, ``c`` the meet of
    the intersecting pair, ``p`` the meet of axes 5 and 6, ``ps`` its target place."""
    h0, h1, h2, h3 = v3(h, 0), v3(h, 1), v3(h, 2), v3(h, 3)
    o0, o1, o2, o3 = v3(o, 0), v3(o, 1), v3(o, 2), v3(o, 3)
    y = add(rotv(h0, -t, sub(ps, o0)), o0)
    sh = b >> 1
    el = b & 1
    if case == 0:
        pb = sub(p, o3)
        d3 = dot(sub(y, o3), h1)
        sl = _slack(h1, h3, pb, d3)
        ra, rb, e3 = sp4_one(h1, h3, pb, d3)
        a3 = ra if el == 0 else rb
        u = add(rotv(h3, a3, pb), o3)
        d1 = norm(sub(u, o2))
        q1 = sub(o2, o1)
        yo = sub(y, o1)
        sl = min(sl, _slack3(h1, q1, yo, d1))
        ra, rb, e1 = sp3_one(h1, q1, yo, d1)
        a1 = ra if sh == 0 else rb
        x = add(rotv(h1, -a1, yo), o1)
        a2, _ = sp1_one(h2, sub(u, o2), sub(x, o2))
        ok = e3 and e1
    elif case == 1:
        pb = sub(p, o3)
        cb = sub(c, o3)
        sl = _slack3(h3, pb, cb, norm(sub(y, c)))
        ra, rb, e3 = sp3_one(h3, pb, cb, norm(sub(y, c)))
        a3 = ra if el == 0 else rb
        u = add(rotv(h3, a3, pb), o3)
        yc = sub(y, c)
        uc = sub(u, c)
        sl = min(sl, _slack(h2, h1, yc, dot(uc, h2)))
        ma, aa, mb, ab, e12 = sp2_one(h1, h2, yc, uc)
        a1 = -ma if sh == 0 else -mb
        a2 = aa if sh == 0 else ab
        ok = e3 and e12
    else:
        yo = sub(y, o1)
        cb = sub(c, o1)
        dp = norm(sub(p, c))
        sl = _slack3(h1, yo, cb, dp)
        ra, rb, e1 = sp3_one(h1, yo, cb, dp)
        m1 = ra if sh == 0 else rb
        xc = sub(add(rotv(h1, m1, yo), o1), c)
        pc = sub(p, c)
        sl = min(sl, _slack(h3, h2, xc, dot(pc, h3)))
        ma, aa, mb, ab, e23 = sp2_one(h2, h3, xc, pc)
        a1 = -m1
        a2 = -ma if el == 0 else -mb
        a3 = aa if el == 0 else ab
        ok = e1 and e23
    return a1, a2, a3, ok, sl


@njit(cache=True)
def _f(h, g, t, a1, a2, a3):
    """``h5 . (R1 R2 R3 R4)^T g h6 - h5 . h6`` (rows of ``h``: 0-based axes 4 and 5)."""
    h4, h5 = v3(h, 4), v3(h, 5)
    w = rotv(v3(h, 0), t, rotv(v3(h, 1), a1, rotv(v3(h, 2), a2, rotv(v3(h, 3), a3, h4))))
    return dot(w, mv(g, h5)) - dot(h4, h5)


@njit(cache=True)
def _eval(case, h, o, c, p, g, ps, t, b):
    """``(f, exact, slack)`` of branch ``b`` at ``t``."""
    a1, a2, a3, ok, sl = branch_at(case, h, o, c, p, ps, t, b)
    return _f(h, g, t, a1, a2, a3), ok, sl


@njit(cache=True)
def _push(br, n, a, b, fa, fb):
    if n < br.shape[0]:
        br[n, 0], br[n, 1], br[n, 2], br[n, 3] = a, b, fa, fb
        return n + 1
    return n


@njit(cache=True)
def _changes(case, h, o, c, p, g, ps, b, ts, fs, oks, m, near, br, n):
    """Append to ``br`` (rows ``a, b, f(a), f(b)``, ``n`` used) the brackets among the ``m``
    samples ``ts, fs, oks`` that need no new branch end: sign changes between exact
    samples, and near-double roots — an exact sample with ``|f| < near`` at a local minimum
    of ``|f|`` between two exact samples of its sign, where the extremum of ``f`` between
    them (golden section) crosses zero: two brackets, one each side of it."""
    for j in range(m - 1):
        if oks[j] and oks[j + 1] and sgn(fs[j]) != sgn(fs[j + 1]):
            n = _push(br, n, ts[j], ts[j + 1], fs[j], fs[j + 1])
    for j in range(1, m - 1):
        if not (oks[j - 1] and oks[j] and oks[j + 1]):
            continue
        af = abs(fs[j])
        sj = sgn(fs[j])
        if (af < near and af <= abs(fs[j - 1]) and af <= abs(fs[j + 1])
                and sgn(fs[j - 1]) == sj and sgn(fs[j + 1]) == sj and sj != 0.0):
            te = _golden(case, h, o, c, p, g, ps, b, ts[j - 1], ts[j + 1], -sj)
            fe, oke, _ = _eval(case, h, o, c, p, g, ps, te, b)
            if oke and sgn(fe) != sj:
                n = _push(br, n, ts[j - 1], te, fs[j - 1], fe)
                n = _push(br, n, te, ts[j + 1], fe, fs[j + 1])
    return n


@njit(cache=True)
def _false_position(case, h, o, c, p, g, ps, b, a, bb, fa, fb, slack, tol, steps):
    """Illinois false position on ``[a, bb]`` (``fa``, ``fb`` of opposite signs) for the
    zero of ``f`` or, with ``slack``, of branch ``b``'s slack, until the bracket is within
    ``tol`` (rad) or a value is exactly 0: the last bracket ``(a, bb)`` and ``f(bb)``."""
    for _ in range(steps):
        if not abs(bb - a) > tol or fb == 0.0:
            break
        mid = bb - fb * (bb - a) / (fb - fa) if fb != fa else 0.5 * (a + bb)
        fv, _, sl = _eval(case, h, o, c, p, g, ps, mid, b)
        fm = sl if slack else fv
        if sgn(fm) == sgn(fb):
            fa *= 0.5
        else:
            a, fa = bb, fb
        bb, fb = mid, fm
    return a, bb, fb


@njit(cache=True)
def _branch_end(case, h, o, c, p, g, ps, b, inner, outer):
    """Where the branch ends between ``inner`` (exact) and ``outer`` (not), to ~1e-12 rad:
    the zero of its slack (linear in the angle there; ~6 false-position steps) on the side
    where the slack is not negative (the subproblem's root is then tangent, its two roots
    one)."""
    fa = _eval(case, h, o, c, p, g, ps, inner, b)[2]
    fb = _eval(case, h, o, c, p, g, ps, outer, b)[2]
    a, bb, fb = _false_position(case, h, o, c, p, g, ps, b, inner, outer, fa, fb, True,
                                1e-12, BISECT)
    return bb if fb >= 0.0 else a


@njit(cache=True)
def _brackets(case, h, o, c, p, g, ps, b, ts, fs, oks, m, near, br, n, te, fe, oke):
    """:func:`_changes` of the ``m`` samples ``ts, fs, oks``, and where the branch ends
    between two samples, of :data:`END_SAMPLES` samples from its end (:func:`_branch_end`)
    to the exact one (even in ``sqrt(end - t)``: near its end a branch moves like a square root);
    ``te, fe, oke`` (>= END_SAMPLES + 1) scratch."""
    n = _changes(case, h, o, c, p, g, ps, b, ts, fs, oks, m, near, br, n)
    for j in range(m - 1):
        if oks[j] == oks[j + 1]:
            continue
        inner, outer = (ts[j], ts[j + 1]) if oks[j] else (ts[j + 1], ts[j])
        side = inner
        inner = _branch_end(case, h, o, c, p, g, ps, b, inner, outer)
        for k in range(END_SAMPLES + 1):
            u = k / END_SAMPLES
            te[k] = inner + (side - inner) * u * u
            fe[k], oke[k], _ = _eval(case, h, o, c, p, g, ps, te[k], b)
            oke[k] = True  # on the branch (from its end to an exact sample)
        n = _changes(case, h, o, c, p, g, ps, b, te, fe, oke, END_SAMPLES + 1, np.inf, br, n)
    return n


@njit(cache=True)
def _refine(case, h, o, c, p, g, ps, b, a, bb, fa, fb):
    """The root of ``[a, bb]`` (``f(a)``, ``f(bb)`` of opposite signs): Illinois false
    position."""
    a, bb, fb = _false_position(case, h, o, c, p, g, ps, b, a, bb, fa, fb, False, 1e-15,
                                REFINE)
    return bb if fb == 0.0 else 0.5 * (a + bb)


@njit(cache=True)
def _objective(case, h, o, c, p, g, ps, t, b, sign):
    """Branch ``b``'s slack at ``t`` (``sign == 0``), else ``sign * f`` (-inf off the
    branch)."""
    f, ok, sl = _eval(case, h, o, c, p, g, ps, t, b)
    if sign == 0.0:
        return sl
    return sign * f if ok else -np.inf


@njit(cache=True)
def _golden(case, h, o, c, p, g, ps, b, lo, hi, sign):
    """The angle in ``[lo, hi]`` where :func:`_objective` peaks (golden section)."""
    inv = (math.sqrt(5.0) - 1.0) / 2.0
    a, bb = lo, hi
    c1, c2 = bb - inv * (bb - a), a + inv * (bb - a)
    s1 = _objective(case, h, o, c, p, g, ps, c1, b, sign)
    s2 = _objective(case, h, o, c, p, g, ps, c2, b, sign)
    for _ in range(GOLDEN):
        if s1 >= s2:  # the maximum is in [a, c2]
            bb = c2
            c2, s2 = c1, s1
            c1 = bb - inv * (bb - a)
            s1 = _objective(case, h, o, c, p, g, ps, c1, b, sign)
        else:
            a = c1
            c1, s1 = c2, s2
            c2 = a + inv * (bb - a)
            s2 = _objective(case, h, o, c, p, g, ps, c2, b, sign)
    return 0.5 * (a + bb)


@njit(cache=True)
def _suspicious(case, h, o, c, p, g, ps, b, grid, f, ok, sl, br, n, ts, fs, oks, te, fe, oke):
    """Brackets near interior samples where the coarse grid may hide roots: a branch
    coming close to existing between two samples (a local maximum of the slack above
    ``-NEAR_SLACK``: its peak by golden section, then :func:`_brackets` on
    ``lo, peak, hi``), and ``|f|`` at a local minimum below :data:`NEAR_F` on an exact
    sample, sign change beside it or not (:func:`_brackets` on a fine grid of :data:`FINE`
    over the two intervals around it)."""
    for k in range(1, grid.shape[0] - 1):
        lo, hi = grid[k - 1], grid[k + 1]
        if (not ok[k]) and sl[k] >= sl[k - 1] and sl[k] >= sl[k + 1] and sl[k] > -NEAR_SLACK:
            ts[0], ts[1], ts[2] = lo, _golden(case, h, o, c, p, g, ps, b, lo, hi, 0.0), hi
            for j in range(3):
                fs[j], oks[j], _ = _eval(case, h, o, c, p, g, ps, ts[j], b)
            n = _brackets(case, h, o, c, p, g, ps, b, ts, fs, oks, 3, np.inf, br, n, te, fe,
                          oke)
        if not ok[k]:
            continue
        af = abs(f[k])
        left = abs(f[k - 1]) if ok[k - 1] else np.inf
        right = abs(f[k + 1]) if ok[k + 1] else np.inf
        if af <= left and af <= right and af < NEAR_F:
            for j in range(FINE):
                ts[j] = lo + (hi - lo) * (j / (FINE - 1))
                fs[j], oks[j], _ = _eval(case, h, o, c, p, g, ps, ts[j], b)
            n = _brackets(case, h, o, c, p, g, ps, b, ts, fs, oks, FINE, np.inf, br, n, te,
                          fe, oke)
    return n


@njit(cache=True)
def solve_kernel(case, h, o, c, p, m, x, grid, out, have):
    """Every root of every branch of targets ``x`` (N, 4, 4) (six-axis targets of the
    chain read as the search reads it; home tool ``m`` (4, 4)) over the joint-1 ``grid``
    (G,): NVO angles ``out`` (N, 4, ROOTS, 6) and which slots hold one ``have``
    (N, 4, ROOTS), roots in order of joint 1."""
    ng = grid.shape[0]
    f = np.empty(ng)
    ok = np.empty(ng, dtype=np.bool_)
    sl = np.empty(ng)
    ts = np.empty(FINE)
    fs = np.empty(FINE)
    oks = np.empty(FINE, dtype=np.bool_)
    te = np.empty(END_SAMPLES + 1)
    fe = np.empty(END_SAMPLES + 1)
    oke = np.empty(END_SAMPLES + 1, dtype=np.bool_)
    br = np.empty((CAPACITY, 4))
    roots = np.empty(CAPACITY)
    mr = m3(m, 0)
    mp = (m[0, 0, 3], m[0, 1, 3], m[0, 2, 3])
    h4, h5 = v3(h, 4), v3(h, 5)
    ref5 = normal_to(h5)
    for i in range(x.shape[0]):
        for s in range(4):
            for r in range(ROOTS):
                have[i, s, r] = False
        xr = m3(x, i)
        g = mmt(xr, mr)  # x_R m_R^T
        ps = add(mv(g, sub(p, mp)), (x[i, 0, 3], x[i, 1, 3], x[i, 2, 3]))
        for b in range(4):
            for k in range(ng):
                f[k], ok[k], sl[k] = _eval(case, h, o, c, p, g, ps, grid[k], b)
            n = _brackets(case, h, o, c, p, g, ps, b, grid, f, ok, ng, 0.0, br, 0, te, fe,
                          oke)
            n = _suspicious(case, h, o, c, p, g, ps, b, grid, f, ok, sl, br, n, ts, fs, oks,
                            te, fe, oke)
            for j in range(n):
                roots[j] = _refine(case, h, o, c, p, g, ps, b, br[j, 0], br[j, 1], br[j, 2],
                                   br[j, 3])
            rs = np.sort(roots[:n])
            kth = 0
            for j in range(n):
                if j > 0 and abs(rs[j] - rs[j - 1]) <= SAME_ROOT:
                    continue  # the same root, bracketed twice
                if kth >= ROOTS:
                    break
                t = rs[j]
                a1, a2, a3, exact, _ = branch_at(case, h, o, c, p, ps, t, b)
                if exact:
                    r04 = mm(mm(mm(rot(v3(h, 0), t), rot(v3(h, 1), a1)), rot(v3(h, 2), a2)),
                             rot(v3(h, 3), a3))
                    gg = mtm(r04, g)  # R5 R6
                    a4, _ = sp1_one(h4, h5, mv(gg, h5))
                    r6 = mtm(rot(h4, a4), gg)
                    a5, _ = sp1_one(h5, ref5, mv(r6, ref5))
                    q = out[i, b, kth]
                    q[0], q[1], q[2], q[3], q[4], q[5] = t, a1, a2, a3, a4, a5
                    have[i, b, kth] = True
                kth += 1


def run(case: str, h: np.ndarray, o: np.ndarray, c: np.ndarray, p: np.ndarray,
        m: np.ndarray, x: np.ndarray, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`solve_kernel` on arrays: NVO angles ``(N, 4, ROOTS, 6)`` and slots held."""
    n = x.shape[0]
    out = np.zeros((n, 4, ROOTS, 6))
    have = np.zeros((n, 4, ROOTS), dtype=np.bool_)
    f64 = np.ascontiguousarray
    solve_kernel(CASES.index(case), f64(h, dtype=float), f64(o, dtype=float),
                 f64(c, dtype=float), f64(p, dtype=float), f64(m, dtype=float)[None],
                 f64(x, dtype=float), f64(grid, dtype=float), out, have)
    return out, have
