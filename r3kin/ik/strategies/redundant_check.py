"""The redundant strategy's check of a closed-form candidate, compiled.

A candidate (source values of all seven joints, the held one exact) is mapped into the
limits modulo 2 pi nearest a reference (:func:`r3kin.kernels.limits.wrap`, the held value
kept as given), measured by the chain's FK and pose error (:func:`r3kin.kernels.lm.residual`:
the compiled FK / Jacobian of :mod:`r3kin.kernels.fk`) and, where its error is above a
quarter of the tolerances but within 1e-3, made exact by up to :data:`NEWTON_STEPS`
Gauss-Newton steps on the six free joints (:func:`r3kin.kernels.lm.lm_step`, undamped but
for 1e-14, no box); it is usable when exact to the tolerances, within the limits and not
moved off its branch (by more than 0.1). :mod:`r3kin.ik.strategies.redundant_hold` calls
:func:`verified` per candidate; :func:`verify_batch` and :func:`newton_batch` check the
candidates of ``ik_all`` and of the ``"nearest"`` / ``"ratio"`` modes.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ...kernels.limits import wrap
from ...kernels.lm import lm_step, residual

NEWTON_STEPS = 3


@njit(cache=True)
def _check(model, free, target, q, sc):
    """Position (m) and orientation (rad) error of ``q`` (7,) against ``target`` (4, 4);
    ``sc`` the scratch of :func:`scratch` (its error and Jacobian at ``q`` left there)."""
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
def scratch(dof, nf):
    """Work arrays of :func:`_check` / :func:`_newton` (allocated once per call)."""
    return (np.empty((1, dof)), np.empty((1, 4, 4)), np.empty((1, 6, dof)), np.empty(6),
            np.empty((6, nf)), np.empty(nf), np.full(nf, -np.inf), np.full(nf, np.inf),
            np.empty((nf, nf)), np.empty(nf), np.empty((nf, nf)), np.empty(nf),
            np.empty(nf))


@njit(cache=True)
def wrap_free(q, ref, lo, hi, rotary, j):
    """``q`` (7,) shifted by 2 pi into ``[lo, hi]`` nearest ``ref``
    (:func:`r3kin.kernels.limits.wrap`), joint ``j`` kept."""
    for k in range(q.shape[0]):
        if k != j and rotary[k]:
            q[k] = wrap(q[k], ref[k], lo[k], hi[k])


@njit(cache=True)
def verified(model, free, target, q, ref, lo, hi, rotary, j, ptol, rtol, sc, qn):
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
        wrap_free(qn, ref, lo, hi, rotary, j)
        if moved:
            return False, pe, ae  # Newton left the branch
        pe, ae = _check(model, free, target, qn, sc)
    return pe <= ptol and ae <= rtol, pe, ae


@njit(cache=True)
def free_joints(dof, j):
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
    """:func:`verified` of each wrapped candidate ``q`` (M, 7) against ``targets``
    (M, 4, 4), references ``refs`` (M, 7): ``out_q`` (M, 7), ``out_ok`` (M,)."""
    dof = q.shape[1]
    free = free_joints(dof, j)
    sc = scratch(dof, dof - 1)
    qn = np.empty(dof)
    for i in range(q.shape[0]):
        out_ok[i] = verified(model, free, targets[i], q[i], refs[i], lo, hi, rotary, j,
                              ptol, rtol, sc, qn)[0]
        out_q[i] = qn


@njit(cache=True)
def newton_batch(model, j, q, targets, out_q):
    """:func:`_newton` (joint ``j`` held) of each row of ``q`` (M, 7) against ``targets``
    (M, 4, 4) into ``out_q`` (M, 7): an approximate geometry's first guesses made exact."""
    dof = q.shape[1]
    free = free_joints(dof, j)
    sc = scratch(dof, dof - 1)
    for i in range(q.shape[0]):
        out_q[i] = q[i]
        _newton(model, free, targets[i], out_q[i], sc)


@njit(cache=True)
def inside(q, lo, hi, slack):
    """Whether ``q`` (dof,) is within ``[lo - slack, hi + slack]`` joint by joint."""
    for k in range(q.shape[0]):
        if not (lo[k] - slack <= q[k] <= hi[k] + slack):
            return False
    return True
