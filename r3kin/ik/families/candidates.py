"""Every closed-form candidate of a family checked, refined and deduplicated — one compiled
loop over the targets (N = 1 for a single target is the same code).

Per target and slot (branch order of :data:`r3kin.ik.families.BRANCHES`):

1. the family's angles ``theta`` become source values ``(theta - offset) * sign``, each
   rotary one shifted by 2 pi into the limits nearest ``ref`` (:func:`r3kin.kernels.limits.wrap`);
2. FK (:func:`r3kin.kernels.fk.chain_pass`) measures the position (m) and orientation (rad)
   errors;
3. a near-solution (both errors below 1e-6) above half the tolerances is re-solved by the
   closed form of its own branch for the compensated target ``T* F(q)^-1 T*`` (kept when it
   lowers the error and stays within 0.1 rad), then, if still above half, polished by up
   to ``iterations`` damped Gauss-Newton steps (each kept only when it lowers the error);
   a polish that moved more than 0.1 rad left its branch (not converged); a moved
   candidate is wrapped again and, if shifted, measured again;
4. ``conv``: errors within the tolerances; ``keep``: converged and not within
   ``dup_tol`` (rotary joints modulo 2 pi) of an earlier kept slot.
"""

from __future__ import annotations

import math

import numpy as np

from ...kernels._jit import kernel
from ...kernels.fk import chain_pass
from ...kernels.limits import wrap
from ...kernels.lm import chol_solve
from .dispatch import KINDS
from .dispatch import solve_kernel as _family_solve

#: Family kinds by kernel code (the ``kind`` argument of :func:`candidates`).
KIND_CODES = {k: i for i, k in enumerate(KINDS)}

TWO_PI = 2.0 * math.pi


@kernel(inline=True)
def _errors(pose: np.ndarray, t: np.ndarray, i: int) -> tuple[float, float]:
    """Position (m) and orientation (rad) errors of FK ``pose[0]`` against target ``t[i]``."""
    ex = t[i, 0, 3] - pose[0, 0, 3]
    ey = t[i, 1, 3] - pose[0, 1, 3]
    ez = t[i, 2, 3] - pose[0, 2, 3]
    # M = R* R^T: the trace and the skew part only.
    m = np.empty(9)
    for a in range(3):
        for b in range(3):
            m[3 * a + b] = (t[i, a, 0] * pose[0, b, 0] + t[i, a, 1] * pose[0, b, 1]
                            + t[i, a, 2] * pose[0, b, 2])
    vx, vy, vz = m[7] - m[5], m[2] - m[6], m[3] - m[1]
    return (math.sqrt(ex * ex + ey * ey + ez * ez),
            math.atan2(0.5 * math.sqrt(vx * vx + vy * vy + vz * vz),
                       0.5 * (m[0] + m[4] + m[8] - 1.0)))


@kernel(inline=True)
def _measure(q: np.ndarray, model: np.ndarray, t: np.ndarray, i: int, pose: np.ndarray,
             jac: np.ndarray, pts: np.ndarray, rots: np.ndarray) -> tuple[float, float]:
    chain_pass(q, 0, model, 0, pose, jac, pts, rots, pts)
    return _errors(pose, t, i)


@kernel(inline=True)
def _to_source(theta: np.ndarray, i: int, s: int, ref: np.ndarray, ri: int, off: np.ndarray,
               sign: np.ndarray, lo: np.ndarray, hi: np.ndarray, rotary: np.ndarray,
               out: np.ndarray) -> None:
    for j in range(out.shape[1]):
        v = (theta[i, s, j] - off[j]) * sign[j]
        out[0, j] = wrap(v, ref[ri, j], lo[j], hi[j]) if rotary[j] else v


@kernel
def candidates(kind: int, h: np.ndarray, p: np.ndarray, home_t: np.ndarray,
               targets: np.ndarray, ref: np.ndarray, model: np.ndarray, joint: np.ndarray,
               rotary: np.ndarray, tol: np.ndarray, iterations: int, q: np.ndarray,
               conv: np.ndarray, perr: np.ndarray, aerr: np.ndarray,
               keep: np.ndarray) -> None:
    """The checked candidates of ``targets`` (N, 4, 4) (TCP poses, m) into ``q``
    (N, 8, dof) source values, ``conv`` / ``keep`` (N, 8) and the FK errors ``perr`` (m) /
    ``aerr`` (rad) (N, 8) of exactly the ``q`` written (see the module docstring).

    ``kind``: :data:`KIND_CODES`; ``h`` (6, 3), ``p`` (7, 3): the family's axes and
    offsets; ``home_t`` (3, 3): the TCP's home rotation transposed; ``ref`` (N or 1, dof);
    ``joint`` (4, dof): offset, sign, lower and upper limit; ``tol`` (3,): position,
    orientation and duplicate tolerances."""
    n = targets.shape[0]
    dof = q.shape[2]
    off, sign, lo, hi = joint[0], joint[1], joint[2], joint[3]
    ptol, rtol, dup = tol[0], tol[1], tol[2]
    ft = np.empty((n, 4, 4))  # the family's targets: R* R_home^T, p*
    for i in range(n):
        for a in range(4):
            for b in range(4):
                ft[i, a, b] = targets[i, a, b]
        for a in range(3):
            for b in range(3):
                ft[i, a, b] = (targets[i, a, 0] * home_t[0, b] + targets[i, a, 1] * home_t[1, b]
                               + targets[i, a, 2] * home_t[2, b])
    theta = np.empty((n, 8, 6))
    exact = np.empty((n, 8), dtype=np.bool_)
    _family_solve(kind, h, p, ft, theta, exact)
    one_t = np.zeros((1, 4, 4))
    one_th = np.empty((1, 8, 6))
    one_ok = np.empty((1, 8), dtype=np.bool_)
    cur = np.empty((1, dof))
    orig = np.empty((1, dof))
    trial = np.empty((1, dof))
    pose = np.empty((1, 4, 4))
    nojac = np.empty((1, 0, 0))
    jac = np.empty((1, 6, dof))
    nopts = np.empty((1, 0, 3))
    norots = np.empty((1, 0, 3, 3))
    hess = np.empty((dof, dof))
    rhs = np.empty(dof)
    step = np.empty(dof)
    e = np.empty(6)
    for i in range(n):
        ri = min(i, ref.shape[0] - 1)
        for s in range(8):
            _to_source(theta, i, s, ref, ri, off, sign, lo, hi, rotary, orig)
            for j in range(dof):
                cur[0, j] = orig[0, j]
            pe, ae = _measure(cur, model, targets, i, pose, nojac, nopts, norots)
            moved = False
            near = pe < 1e-6 and ae < 1e-6
            if (pe > 0.5 * ptol or ae > 0.5 * rtol) and near and iterations > 0:
                # Compensated target T1 = A T*, A = R* R^T, p1 = A (p* - p) + p*.
                am = np.empty((3, 3))
                for a in range(3):
                    for b in range(3):
                        am[a, b] = (targets[i, a, 0] * pose[0, b, 0]
                                    + targets[i, a, 1] * pose[0, b, 1]
                                    + targets[i, a, 2] * pose[0, b, 2])
                for a in range(3):
                    for b in range(3):
                        one_t[0, a, b] = (am[a, 0] * ft[i, 0, b] + am[a, 1] * ft[i, 1, b]
                                          + am[a, 2] * ft[i, 2, b])
                    one_t[0, a, 3] = (am[a, 0] * (targets[i, 0, 3] - pose[0, 0, 3])
                                      + am[a, 1] * (targets[i, 1, 3] - pose[0, 1, 3])
                                      + am[a, 2] * (targets[i, 2, 3] - pose[0, 2, 3])
                                      + targets[i, a, 3])
                one_t[0, 3, 3] = 1.0
                _family_solve(kind, h, p, one_t, one_th, one_ok)
                _to_source(one_th, 0, s, ref, ri, off, sign, lo, hi, rotary, trial)
                pc, ac = _measure(trial, model, targets, i, pose, nojac, nopts, norots)
                far = 0.0
                for j in range(dof):
                    far = max(far, abs(trial[0, j] - orig[0, j]))
                if pc + ac < pe + ae and far <= 0.1:
                    for j in range(dof):
                        cur[0, j] = trial[0, j]
                    pe, ae = pc, ac
                    moved = True
                for _ in range(iterations):
                    if pe <= 0.5 * ptol and ae <= 0.5 * rtol:
                        break
                    # One damped Gauss-Newton step (J^T J + 1e-14 I) dq = J^T e.
                    chain_pass(cur, 0, model, 0, pose, jac, nopts, norots, nopts)
                    for a in range(3):
                        e[a] = targets[i, a, 3] - pose[0, a, 3]
                    m = np.empty(9)
                    for a in range(3):
                        for b in range(3):
                            m[3 * a + b] = (targets[i, a, 0] * pose[0, b, 0]
                                            + targets[i, a, 1] * pose[0, b, 1]
                                            + targets[i, a, 2] * pose[0, b, 2])
                    vx, vy, vz = m[7] - m[5], m[2] - m[6], m[3] - m[1]
                    s2 = math.sqrt(vx * vx + vy * vy + vz * vz)
                    ang = math.atan2(0.5 * s2, 0.5 * (m[0] + m[4] + m[8] - 1.0))
                    fac = ang / s2 if s2 > 1e-8 else 0.5 + ang * ang / 12.0
                    e[3], e[4], e[5] = vx * fac, vy * fac, vz * fac
                    for a in range(dof):
                        acc = 0.0
                        for k in range(6):
                            acc += jac[0, k, a] * e[k]
                        rhs[a] = acc
                        for b in range(dof):
                            acc = 0.0
                            for k in range(6):
                                acc += jac[0, k, a] * jac[0, k, b]
                            hess[a, b] = acc + (1e-14 if a == b else 0.0)
                    chol_solve(hess, rhs, dof, step)
                    for j in range(dof):
                        trial[0, j] = cur[0, j] + step[j]
                    pn, an = _measure(trial, model, targets, i, pose, nojac, nopts, norots)
                    if not pn + an < pe + ae:
                        break  # rejected: the next step would be this one again
                    for j in range(dof):
                        cur[0, j] = trial[0, j]
                    pe, ae = pn, an
                    moved = True
            ok = True
            if moved:
                far = 0.0
                for j in range(dof):
                    far = max(far, abs(cur[0, j] - orig[0, j]))
                ok = far <= 0.1  # a move of more than 0.1 rad left the branch
                shifted = False
                for j in range(dof):
                    if rotary[j]:
                        w = wrap(cur[0, j], ref[ri, j], lo[j], hi[j])
                        if w != cur[0, j]:
                            cur[0, j] = w
                            shifted = True
                if shifted:  # the errors are those of the q written
                    pe, ae = _measure(cur, model, targets, i, pose, nojac, nopts, norots)
            for j in range(dof):
                q[i, s, j] = cur[0, j]
            perr[i, s] = pe
            aerr[i, s] = ae
            conv[i, s] = ok and pe <= ptol and ae <= rtol
        # Duplicates: slots in order, each compared with the earlier kept ones.
        for s in range(8):
            keep[i, s] = conv[i, s]
            if not conv[i, s]:
                continue
            for r in range(s):
                if not keep[i, r]:
                    continue
                same = True
                for j in range(dof):
                    d = q[i, s, j] - q[i, r, j]
                    if rotary[j]:
                        d = d - TWO_PI * np.rint(d / TWO_PI)
                    if abs(d) > dup:
                        same = False
                        break
                if same:
                    keep[i, s] = False
                    break


@kernel
def choose(q: np.ndarray, conv: np.ndarray, joint: np.ndarray, want: int, ref: np.ndarray,
           has_ref: bool, pick: np.ndarray, out: np.ndarray) -> int:
    """Per target, the slot of ``q`` (N, 8, dof) to return into ``pick`` (N,): converged,
    within the limits ``joint[2:4]`` (dof,), slot ``want`` only when ``want >= 0``, and
    nearest ``ref`` (N or 1, dof) in squared joint distance when ``has_ref`` (else the
    first such slot); -1 when none qualifies. ``out`` (N, dof): that slot's ``q`` (slot 0
    when none). Returns the number of targets without a slot."""
    missed = 0
    for i in range(q.shape[0]):
        ri = min(i, ref.shape[0] - 1)
        best = np.inf
        pick[i] = -1
        for s in range(8):
            if not conv[i, s] or (want >= 0 and s != want):
                continue
            inside = True
            cost = 0.0
            for j in range(q.shape[2]):
                v = q[i, s, j]
                if not (joint[2, j] <= v <= joint[3, j]):
                    inside = False
                    break
                if has_ref:
                    d = v - ref[ri, j]
                    cost += d * d
            if inside and cost < best:
                best = cost
                pick[i] = s
                if not has_ref:
                    break
        missed += pick[i] < 0
        for j in range(q.shape[2]):
            out[i, j] = q[i, max(pick[i], 0), j]
    return missed
