"""The redundant strategy's check of a closed-form candidate, compiled.

A candidate (source values of all seven joints, the held one exact) is mapped into the
limits modulo 2 pi nearest a reference (:func:`r3kin.kernels.limits.wrap`, the held value
kept as given), measured by the chain's FK and pose error and, where its error is above a
quarter of the tolerances but within 1e-3, made exact by up to :data:`NEWTON_STEPS`
Gauss-Newton steps on the six free joints (:func:`r3kin.kernels.lm.polish`, the package's
one Newton polish); it is usable when exact to the tolerances, within the limits and not
moved off its branch (by more than 0.1). :mod:`r3kin.ik.strategies.redundant_hold` calls
:func:`verified` per candidate; :func:`verify_batch` checks the candidates of ``ik_all``
and of the ``"nearest"`` / ``"ratio"`` modes.
"""

from __future__ import annotations

import numpy as np

from ...kernels._jit import njit
from ...kernels.limits import copy_row, wrap_row
from ...kernels.lm import free_joints, polish, polish_scratch

NEWTON_STEPS = 3


@njit(cache=True)
def verified(model, free, target, q, ref, lo, hi, rotary, j, ptol, rtol, sc, qn):
    """A wrapped candidate ``q`` (7,) made exact into ``qn`` (7,) — up to
    :data:`NEWTON_STEPS` Gauss-Newton steps on the joints ``free``
    (:func:`r3kin.kernels.lm.polish`) where its error is above a quarter of the tolerances
    and within 1e-3, then wrapped nearest ``ref`` again — and FK-checked against
    ``target`` (4, 4): returns (within the tolerances and not moved off the branch by more
    than 0.1, position error (m), orientation error (rad))."""
    copy_row(q, qn)
    p0, a0, _ = polish(model, free, target, qn, 0, 0.0, 0.0, 0.0, False, sc)  # measure
    pe, ae = p0, a0
    if (pe > 0.25 * ptol or ae > 0.25 * rtol) and pe < 1e-3 and ae < 1e-3:
        pe, ae, _ = polish(model, free, target, qn, NEWTON_STEPS, 1e-16, 1e-16, 1e-3,
                           False, sc)
        if np.max(np.abs(qn - q)) > 0.1:
            wrap_row(qn, ref, lo, hi, rotary, j)
            return False, p0, a0  # Newton left the branch: the candidate's own errors
        if wrap_row(qn, ref, lo, hi, rotary, j):
            pe, ae, _ = polish(model, free, target, qn, 0, 0.0, 0.0, 0.0, False, sc)
    return pe <= ptol and ae <= rtol, pe, ae


@njit(cache=True)
def verify_batch(model, j, lo, hi, rotary, q, targets, refs, ptol, rtol, out_q, out_ok):
    """:func:`verified` of each wrapped candidate ``q`` (M, 7) against ``targets``
    (M, 4, 4), references ``refs`` (M, 7): ``out_q`` (M, 7), ``out_ok`` (M,)."""
    dof = q.shape[1]
    free = free_joints(dof, j)
    sc = polish_scratch(dof, dof - 1)
    qn = np.empty(dof)
    for i in range(q.shape[0]):
        out_ok[i] = verified(model, free, targets[i], q[i], refs[i], lo, hi, rotary, j,
                              ptol, rtol, sc, qn)[0]
        copy_row(qn, out_q[i])  # (not out_q[i] = qn: numba's shape error)


@njit(cache=True)
def inside(q, lo, hi, slack):
    """Whether ``q`` (dof,) is within ``[lo - slack, hi + slack]`` joint by joint."""
    for k in range(q.shape[0]):
        if not (lo[k] - slack <= q[k] <= hi[k] + slack):
            return False
    return True
