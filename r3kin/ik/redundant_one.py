"""One target of :mod:`r3kin.ik.redundant`'s ``"hold"`` in one compiled call per round.

For a round of tries — held values ``v_g`` with references ``ref_g`` (7,) and a cost
``penalty_g`` — :func:`hold_round` forms the 8 closed-form candidates of each
(:func:`r3kin.ik.families.held.held_kernel`), maps them into the limits modulo 2 pi
nearest the reference (the held value kept as given), checks them by the product of
exponentials of the home axes (``T = E1(t1) ... E7(t7) M``, ``E_j`` the rotation about
joint ``j``'s home axis line: the NVO chain's FK), makes near-solutions exact by up to
:data:`NEWTON_STEPS` Gauss-Newton steps on the six free joints, and keeps the usable one
(exact to the tolerances, within limits, not moved off its branch) of least
``|q - ref|^2 + penalty``. Candidates are checked nearest first, and a round stops where
no later candidate can come nearer.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry._vec import add, cross, dot, mm, mv, norm, rot, sub, v3
from .families.held import held_kernel

NEWTON_STEPS = 3


@njit(cache=True)
def _pose(ha, oa, m, offset, sign, q):
    """FK ``(R, p)`` of source values ``q`` (7,) and the world axes / points of the joints
    (written to ``w``, ``c`` (7, 3))."""
    r = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    t = (0.0, 0.0, 0.0)
    for j in range(ha.shape[0]):
        hj, oj = v3(ha, j), v3(oa, j)
        rj = rot(hj, q[j] * sign[j] + offset[j])
        t = add(mv(r, sub(oj, mv(rj, oj))), t)
        r = mm(r, rj)
    mr = ((m[0, 0], m[0, 1], m[0, 2]), (m[1, 0], m[1, 1], m[1, 2]), (m[2, 0], m[2, 1], m[2, 2]))
    return mm(r, mr), add(mv(r, (m[0, 3], m[1, 3], m[2, 3])), t)


@njit(cache=True)
def _errors(tr, tp, r, p):
    """Position error vector, rotation vector of ``R* R^T`` (small-angle safe), their
    norms (m, rad)."""
    e = sub(tp, p)
    # M = R* R^T: M_ij = tr_i . r_j
    vx = dot(tr[2], r[1]) - dot(tr[1], r[2])
    vy = dot(tr[0], r[2]) - dot(tr[2], r[0])
    vz = dot(tr[1], r[0]) - dot(tr[0], r[1])
    trace = dot(tr[0], r[0]) + dot(tr[1], r[1]) + dot(tr[2], r[2])
    s2 = math.sqrt(vx * vx + vy * vy + vz * vz)
    ang = math.atan2(0.5 * s2, 0.5 * (trace - 1.0))
    fac = ang / s2 if s2 > 1e-8 else 0.5 + ang * ang / 12.0
    return e, (vx * fac, vy * fac, vz * fac), norm(e), ang


@njit(cache=True)
def _newton(ha, oa, m, offset, sign, j, tr, tp, q):
    """Up to :data:`NEWTON_STEPS` damped Gauss-Newton steps on the joints other than
    ``j`` (``q`` (7,) updated in place) while the error is within 1e-3 and above 1e-16."""
    jac = np.empty((6, 6))
    e6 = np.empty(6)
    for _ in range(NEWTON_STEPS):
        r, p = _pose(ha, oa, m, offset, sign, q)
        e, w, pe, ae = _errors(tr, tp, r, p)
        if not (max(pe, ae) > 1e-16 and pe < 1e-3 and ae < 1e-3):
            return
        # world axes and points at q
        rr = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
        t = (0.0, 0.0, 0.0)
        col = 0
        for k in range(ha.shape[0]):
            hk, ok_ = v3(ha, k), v3(oa, k)
            if k != j:
                wk = mv(rr, hk)
                ck = add(mv(rr, ok_), t)
                v = cross(wk, sub(p, ck))
                s = sign[k]
                jac[0, col], jac[1, col], jac[2, col] = v[0] * s, v[1] * s, v[2] * s
                jac[3, col], jac[4, col], jac[5, col] = wk[0] * s, wk[1] * s, wk[2] * s
                col += 1
            rk = rot(hk, q[k] * sign[k] + offset[k])
            t = add(mv(rr, sub(ok_, mv(rk, ok_))), t)
            rr = mm(rr, rk)
        e6[0], e6[1], e6[2], e6[3], e6[4], e6[5] = e[0], e[1], e[2], w[0], w[1], w[2]
        jt = jac.T
        dq = np.linalg.solve(jt @ jac + 1e-14 * np.eye(6), jt @ e6)
        col = 0
        for k in range(ha.shape[0]):
            if k != j:
                q[k] += dq[col]
                col += 1


@njit(cache=True)
def _wrap(q, ref, lo, hi, rotary, j):
    """``q`` (7,) shifted by 2 pi into ``[lo, hi]`` nearest ``ref`` (outside when no
    representative is inside), joint ``j`` kept."""
    two = 2.0 * math.pi
    for k in range(q.shape[0]):
        if k == j or not rotary[k]:
            continue
        near = q[k] + two * np.round((ref[k] - q[k]) / two)
        x = near
        if x < lo[k]:
            x += two * math.ceil((lo[k] - x) / two)
        if x > hi[k]:
            x -= two * math.ceil((x - hi[k]) / two)
        q[k] = x if lo[k] <= x <= hi[k] else near


@njit(cache=True)
def _inside(q, lo, hi, slack):
    for k in range(q.shape[0]):
        if not (lo[k] - slack <= q[k] <= hi[k] + slack):
            return False
    return True


@njit(cache=True)
def hold_round(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign, ha, oa, lo, hi,
               rotary, target, held, refs, penalty, want, ptol, rtol, out_q, out_e):
    """The best usable candidate of one round (module docstring): returns its branch
    (-1: none) with ``out_q`` (7,) its source values and ``out_e`` (2,) its errors."""
    g = held.shape[0]
    q8 = np.empty((g, 8, 7))
    ok8 = np.empty((g, 8), dtype=np.bool_)
    tt = np.empty((g, 4, 4))
    for a in range(g):
        tt[a] = target[0]
    held_kernel(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign, tt, held, q8,
                ok8)
    tr = ((target[0, 0, 0], target[0, 0, 1], target[0, 0, 2]),
          (target[0, 1, 0], target[0, 1, 1], target[0, 1, 2]),
          (target[0, 2, 0], target[0, 2, 1], target[0, 2, 2]))
    tp = (target[0, 0, 3], target[0, 1, 3], target[0, 2, 3])
    cost = np.full(g * 8, np.inf)
    for a in range(g):
        for s in range(8):
            if not ok8[a, s] or (want >= 0 and s != want):
                continue
            q = q8[a, s]
            _wrap(q, refs[a], lo, hi, rotary, j)
            if _inside(q, lo, hi, 1e-3):
                d = q - refs[a]
                cost[a * 8 + s] = np.sum(d * d) + penalty[a]
    idx = np.argsort(cost)
    best = np.inf
    branch = -1
    bound = 0.1 * math.sqrt(6.0) + 1e-9  # largest move of an accepted Newton
    qn = np.empty(7)
    for c in idx:
        d0 = cost[c]
        if not np.isfinite(d0):
            break
        if branch >= 0 and math.sqrt(d0) > math.sqrt(best) + bound:
            break
        a, s = c // 8, c % 8
        q = q8[a, s]
        r, p = _pose(ha, oa, m, offset, sign, q)
        _, _, pe, ae = _errors(tr, tp, r, p)
        qn[:] = q
        if (pe > 0.25 * ptol or ae > 0.25 * rtol) and pe < 1e-3 and ae < 1e-3:
            _newton(ha, oa, m, offset, sign, j, tr, tp, qn)
            if np.max(np.abs(qn - q)) > 0.1:
                continue  # Newton left the branch
            _wrap(qn, refs[a], lo, hi, rotary, j)
            r, p = _pose(ha, oa, m, offset, sign, qn)
            _, _, pe, ae = _errors(tr, tp, r, p)
        if not (pe <= ptol and ae <= rtol) or not _inside(qn, lo, hi, 0.0):
            continue
        d = qn - refs[a]
        dd = np.sum(d * d) + penalty[a]
        if dd < best:
            best, branch = dd, s
            out_q[:] = qn
            out_e[0], out_e[1] = pe, ae
    return branch


@njit(cache=True)
def hold_targets(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign, ha, oa, lo,
                 hi, rotary, targets, seeds, nseeds, wlo, whi, step, rings_on, want, ptol,
                 rtol, out_q, out_b):
    """``"hold"`` for targets (N, 4, 4), round by round as :func:`hold_round`: the held
    value of each of the first ``nseeds`` seeds (N, S, 7) with that seed as reference, then
    (``rings_on``) values ``step`` apart ever farther from the first seed's, four per round
    (cost ``1e4 |offset|`` added), clipped to ``[wlo, whi]`` (N,). Writes ``out_q`` (N, 7)
    and the branch ``out_b`` (N,) (-1: none)."""
    t1 = np.empty((1, 4, 4))
    q = np.empty(7)
    err = np.empty(2)
    vals = np.empty(4)
    refs = np.empty((4, 7))
    pen = np.empty(4)
    for i in range(targets.shape[0]):
        t1[0] = targets[i]
        out_b[i] = -1
        h0 = seeds[i, 0, j]
        rings = math.ceil(max(whi[i] - h0, h0 - wlo[i]) / step) if rings_on else 0
        for r in range(nseeds + (rings + 1) // 2):
            if r < nseeds:  # a seed's own value, the seed the reference
                cnt = 1
                vals[0], pen[0] = seeds[i, r, j], 0.0
                refs[0] = seeds[i, r]
            else:  # rings k, -k, k + 1, -(k + 1) about the first seed's value
                cnt = 4
                k = 1 + 2 * (r - nseeds)
                for a in range(4):
                    off = step * (k + a // 2) * (1.0 if a % 2 == 0 else -1.0)
                    vals[a] = min(max(h0 + off, wlo[i]), whi[i])
                    pen[a] = 1e4 * abs(off)
                    refs[a] = seeds[i, 0]
            b = hold_round(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign, ha,
                           oa, lo, hi, rotary, t1, vals[:cnt], refs[:cnt], pen[:cnt], want,
                           ptol, rtol, q, err)
            if b >= 0:
                out_b[i] = b
                out_q[i] = q
                break
