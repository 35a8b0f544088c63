"""One target of :mod:`r3kin.ik.redundant`'s ``"hold"`` in one compiled call per round.

For a round of tries — held values ``v_g`` with references ``ref_g`` (7,) and a cost
``penalty_g`` — :func:`hold_round` forms the 8 closed-form candidates of each
(:func:`r3kin.ik.families.held.held_kernel`), maps them into the limits modulo 2 pi
nearest the reference (:func:`r3kin.kernels.limits.wrap`, the held value kept as given),
checks them by the chain's FK and pose error (:func:`r3kin.kernels.lm.residual`: the
compiled FK / Jacobian of :mod:`r3kin.kernels.fk`), makes near-solutions exact by up to
:data:`NEWTON_STEPS` Gauss-Newton steps on the six free joints (:func:`r3kin.kernels.lm.lm_step`
undamped but for 1e-14, no box), and keeps the usable one (exact to the tolerances,
within limits, not moved off its branch) of least ``|q - ref|^2 + penalty``. Candidates
are checked nearest first, and a round stops where no later candidate can come nearer.
A batch of targets (:func:`hold_targets`) is a loop over targets of the same code; one
target is N = 1.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kernels.limits import wrap
from ..kernels.lm import lm_step, residual
from .families.held import held_kernel

NEWTON_STEPS = 3


@njit(cache=True)
def _check(model, free, target, q, sc):
    """Position (m) and orientation (rad) error of ``q`` (7,) against ``target`` (4, 4);
    ``sc`` the scratch of :func:`_scratch` (its error and Jacobian at ``q`` left there)."""
    qfull, pose, j6, e, jac, x = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]
    qfull[0, :] = q
    for c in range(free.shape[0]):
        x[c] = q[free[c]]
    pe, ae, _ = residual(x, target, 0, model, free, qfull, pose, j6, e, jac)
    return pe, ae


@njit(cache=True)
def _newton(model, free, target, q, sc):
    """Up to :data:`NEWTON_STEPS` Gauss-Newton steps on the joints ``free`` (``q`` (7,)
    updated in place) while the error is within 1e-3 and above 1e-16."""
    e, jac, x = sc[3], sc[4], sc[5]
    lo, hi, h, g, a, w, dx = sc[6], sc[7], sc[8], sc[9], sc[10], sc[11], sc[12]
    for _ in range(NEWTON_STEPS):
        pe, ae = _check(model, free, target, q, sc)
        if not (max(pe, ae) > 1e-16 and pe < 1e-3 and ae < 1e-3):
            return
        lm_step(jac, e, x, 1e-14, lo, hi, 0.0, x, math.inf, h, g, a, w, dx)
        for c in range(free.shape[0]):
            q[free[c]] += dx[c]


@njit(cache=True)
def _scratch(dof, nf):
    """Work arrays of :func:`_check` / :func:`_newton` (allocated once per call)."""
    return (np.empty((1, dof)), np.empty((1, 4, 4)), np.empty((1, 6, dof)), np.empty(6),
            np.empty((6, nf)), np.empty(nf), np.full(nf, -np.inf), np.full(nf, np.inf),
            np.empty((nf, nf)), np.empty(nf), np.empty((nf, nf)), np.empty(nf),
            np.empty(nf))


@njit(cache=True)
def _wrap(q, ref, lo, hi, rotary, j):
    """``q`` (7,) shifted by 2 pi into ``[lo, hi]`` nearest ``ref``
    (:func:`r3kin.kernels.limits.wrap`), joint ``j`` kept."""
    for k in range(q.shape[0]):
        if k != j and rotary[k]:
            q[k] = wrap(q[k], ref[k], lo[k], hi[k])


@njit(cache=True)
def _verified(model, free, target, q, ref, lo, hi, rotary, j, ptol, rtol, sc, qn):
    """A wrapped candidate ``q`` (7,) made exact into ``qn`` (7,) — :func:`_newton` where
    its error is above a quarter of the tolerances and within 1e-3, then wrapped nearest
    ``ref`` again — and FK-checked against ``target`` (4, 4): returns (within the
    tolerances and not moved off the branch by more than 0.1, position error (m),
    orientation error (rad))."""
    pe, ae = _check(model, free, target, q, sc)
    qn[:] = q
    if (pe > 0.25 * ptol or ae > 0.25 * rtol) and pe < 1e-3 and ae < 1e-3:
        _newton(model, free, target, qn, sc)
        moved = np.max(np.abs(qn - q)) > 0.1
        _wrap(qn, ref, lo, hi, rotary, j)
        if moved:
            return False, pe, ae  # Newton left the branch
        pe, ae = _check(model, free, target, qn, sc)
    return pe <= ptol and ae <= rtol, pe, ae


@njit(cache=True)
def _free(dof, j):
    """The joints other than ``j`` (dof - 1,)."""
    free = np.empty(dof - 1, dtype=np.int64)
    c = 0
    for k in range(dof):
        if k != j:
            free[c] = k
            c += 1
    return free


@njit(cache=True)
def verify_batch(model, j, lo, hi, rotary, q, targets, refs, ptol, rtol, out_q, out_ok):
    """:func:`_verified` of each wrapped candidate ``q`` (M, 7) against ``targets``
    (M, 4, 4), references ``refs`` (M, 7): ``out_q`` (M, 7), ``out_ok`` (M,)."""
    dof = q.shape[1]
    free = _free(dof, j)
    sc = _scratch(dof, dof - 1)
    qn = np.empty(dof)
    for i in range(q.shape[0]):
        out_ok[i] = _verified(model, free, targets[i], q[i], refs[i], lo, hi, rotary, j,
                              ptol, rtol, sc, qn)[0]
        out_q[i] = qn


@njit(cache=True)
def newton_batch(model, j, q, targets, out_q):
    """:func:`_newton` (joint ``j`` held) of each row of ``q`` (M, 7) against ``targets``
    (M, 4, 4) into ``out_q`` (M, 7): an approximate geometry's first guesses made exact."""
    dof = q.shape[1]
    free = _free(dof, j)
    sc = _scratch(dof, dof - 1)
    for i in range(q.shape[0]):
        out_q[i] = q[i]
        _newton(model, free, targets[i], out_q[i], sc)


@njit(cache=True)
def _inside(q, lo, hi, slack):
    for k in range(q.shape[0]):
        if not (lo[k] - slack <= q[k] <= hi[k] + slack):
            return False
    return True


@njit(cache=True)
def hold_round(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign, model, lo, hi,
               rotary, target, held, refs, penalty, want, ptol, rtol, free, sc, out_q,
               out_e):
    """The best usable candidate of one round (module docstring): returns its branch
    (-1: none) with ``out_q`` (7,) its source values and ``out_e`` (2,) its errors;
    ``free`` (6,) the joints other than ``j``, ``sc`` :func:`_scratch`."""
    g = held.shape[0]
    q8 = np.empty((g, 8, 7))
    ok8 = np.empty((g, 8), dtype=np.bool_)
    tt = np.empty((g, 4, 4))
    for a in range(g):
        tt[a] = target[0]
    held_kernel(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign, tt, held, q8,
                ok8)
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
        good, pe, ae = _verified(model, free, target[0], q8[a, s], refs[a], lo, hi, rotary,
                                 j, ptol, rtol, sc, qn)
        if not good or not _inside(qn, lo, hi, 0.0):
            continue
        d = qn - refs[a]
        dd = np.sum(d * d) + penalty[a]
        if dd < best:
            best, branch = dd, s
            out_q[:] = qn
            out_e[0], out_e[1] = pe, ae
    return branch


@njit(cache=True)
def hold_targets(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign, model, lo,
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
    dof = lo.shape[0]
    free = _free(dof, j)
    sc = _scratch(dof, dof - 1)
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
            b = hold_round(mode, kind, H, P, hj, oj, m, home_r, order, j, offset, sign,
                           model, lo, hi, rotary, t1, vals[:cnt], refs[:cnt], pen[:cnt],
                           want, ptol, rtol, free, sc, q, err)
            if b >= 0:
                out_b[i] = b
                out_q[i] = q
                break
