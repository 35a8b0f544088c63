"""Numeric IK: pose error, the damped box-constrained Levenberg-Marquardt step, and the whole
multi-start solve of one target (restarts, seed library, counter-based random starts) —
compiled; a batch is a loop over targets of the same code (:func:`solve_batch`).

Per lane (a lane is one start of one target) and iteration, with ``e`` the CCR error
``[p* - p; log(R* R^T)]`` and ``J`` the Jacobian in the free source values::

    (J^T J + lam I) dx = J^T e            # Cholesky, written as loops (n <= ~10)
    dx += N (gain (ref - x))              # redundant arms: null-space pull
    joints leaving their box: clamped, frozen, the others re-solved (active set)
    accept if the cost fell (lam / 10) or within tolerance, else reject (lam * 10)

Lanes of a target advance in lock step, in order of their attempt number; restart rounds
add ``burst`` lanes (doubling up to ``MAX_BURST``) when every lane died or a round ran
``ROUND_LOOPS`` loops. A target stops at the first lane within half the tolerances, or at
the death of a lane when the best point is within the tolerances. See docs/ik-general.md.

Parameter vectors (built by :mod:`r3kin.ik.numeric`):
``fpar`` = (position_tol, orientation_tol, nullspace_gain, max_step (inf: none),
library scale, hop fraction); ``ipar`` = (mode 0 pose / 1 position / 2 position+yaw,
max_iterations, restarts, burst, first lanes, library starts).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._jit import kernel
from .fk import chain_pass
from .rotation import log

LAMBDA0 = 1e-3
LAMBDA_MIN = 1e-12
LAMBDA_MAX = 1e6
STALL_WINDOW = 5
STALL_FACTOR = 0.5
STALL_NEAR = 1e-6
NEAR_PATIENCE = 2
NEAR_STALL_FACTOR = 0.9
MAX_BURST = 32
ROUND_LOOPS = 10


# -- counter-based random numbers -------------------------------------------------------


@kernel
def splitmix(z: np.uint64) -> np.uint64:
    """SplitMix64 finaliser (a bijective hash, wraps modulo 2^64)."""
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@kernel
def uniforms(seed: np.uint64, key: np.uint64, attempt: np.uint64, out: np.ndarray) -> None:
    """Uniforms in [0, 1) into ``out`` (n,), a function of ``(seed, key, attempt, column)``
    only: the same values for a target alone or in any batch."""
    z = splitmix(seed) ^ key
    z = splitmix(splitmix(z) ^ attempt)
    for c in range(out.shape[0]):
        bits = splitmix(z + np.uint64(c))
        out[c] = np.float64(bits >> np.uint64(11)) * 2.0 ** -53


@kernel
def uniforms_batch(seed: np.uint64, key: np.ndarray, attempt: np.ndarray,
                   out: np.ndarray) -> None:
    """:func:`uniforms` per row: ``key``, ``attempt`` (R,) uint64, ``out`` (R, n)."""
    for r in range(key.shape[0]):
        uniforms(seed, key[r], attempt[r], out[r])


# -- small dense linear algebra (loops: numpy's LAPACK calls cost more than the work) ---


@kernel
def chol_solve(a: np.ndarray, b: np.ndarray, n: int, x: np.ndarray) -> None:
    """Solve ``a x = b`` for the symmetric positive definite top-left ``n x n`` block of
    ``a`` (overwritten by its Cholesky factor)."""
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= a[j, k] * a[j, k]
        d = math.sqrt(s) if s > 0.0 else 1e-300
        a[j, j] = d
        for i in range(j + 1, n):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[j, k]
            a[i, j] = t / d
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= a[i, k] * x[k]
        x[i] = t / a[i, i]
    for i in range(n - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, n):
            t -= a[k, i] * x[k]
        x[i] = t / a[i, i]


@kernel
def sigma_min(j6: np.ndarray) -> float:
    """Smallest of the ``min(6, dof)`` singular values of ``j6`` (6, dof), by one-sided
    (Hestenes) Jacobi on the shorter side (accurate near a singular pose)."""
    m, n = j6.shape
    if n <= m:
        b = j6.copy()  # columns: n vectors of length 6
    else:
        b = j6.T.copy()  # columns: the 6 rows, vectors of length dof
    rows, cols = b.shape
    for _sweep in range(30):
        off = 0.0
        for p in range(cols):
            for r in range(p + 1, cols):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for i in range(rows):
                    alpha += b[i, p] * b[i, p]
                    beta += b[i, r] * b[i, r]
                    gamma += b[i, p] * b[i, r]
                if gamma == 0.0 or abs(gamma) <= 1e-15 * math.sqrt(alpha * beta):
                    continue
                off = max(off, abs(gamma) / math.sqrt(alpha * beta))
                zeta = (beta - alpha) / (2.0 * gamma)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                for i in range(rows):
                    x = b[i, p]
                    y = b[i, r]
                    b[i, p] = c * x - s * y
                    b[i, r] = s * x + c * y
        if off <= 1e-15:
            break
    best = math.inf
    for p in range(cols):
        nrm = 0.0
        for i in range(rows):
            nrm += b[i, p] * b[i, p]
        best = min(best, math.sqrt(nrm))
    return 0.0 if cols == 0 else best


@kernel
def sigma_batch(q: np.ndarray, model: np.ndarray, out: np.ndarray) -> None:
    """:func:`sigma_min` of the TCP Jacobian at each row of ``q`` (M, dof) into ``out``."""
    dof = q.shape[1]
    j6 = np.empty((1, 6, dof))
    pose = np.empty((1, 0, 4))
    pts = np.empty((1, 0, 3))
    rots = np.empty((1, 0, 3, 3))
    for i in range(q.shape[0]):
        chain_pass(q, i, model, 0, pose, j6, pts, rots, pts)
        out[i] = sigma_min(j6[0])


# -- the residual and the step ------------------------------------------------------------


@kernel
def residual(x: np.ndarray, target: np.ndarray, mode: int, model: np.ndarray,
             free: np.ndarray, qfull: np.ndarray,
             pose3: np.ndarray, j63: np.ndarray, e: np.ndarray, jac: np.ndarray
             ) -> tuple[float, float, float]:
    """Error ``e`` (m,), Jacobian ``jac`` (m, n_free) at the free values ``x``; returns the
    position (m) and orientation (rad) errors and the cost ``0.5 |e|^2``. ``qfull`` (1, dof)
    holds the fixed joints' values; ``pose`` (1, 4, 4), ``j6`` (1, 6, dof) are scratch."""
    nf = free.shape[0]
    for i in range(nf):
        qfull[0, free[i]] = x[i]
    pts = np.empty((1, 0, 3))
    rots = np.empty((1, 0, 3, 3))
    chain_pass(qfull, 0, model, 0, pose3, j63, pts, rots, pts)
    pose = pose3[0]
    j6 = j63[0]
    ex = target[0, 3] - pose[0, 3]
    ey = target[1, 3] - pose[1, 3]
    ez = target[2, 3] - pose[2, 3]
    pp = ex * ex + ey * ey + ez * ez
    e[0], e[1], e[2] = ex, ey, ez
    for r in range(3):
        for i in range(nf):
            jac[r, i] = j6[r, free[i]]
    if mode == 1:
        return math.sqrt(pp), 0.0, 0.5 * pp
    if mode == 2:
        ax, ay, bx, by = pose[0, 0], pose[1, 0], target[0, 0], target[1, 0]
        yaw = math.atan2(ax * by - ay * bx, ax * bx + ay * by)
        xx, xy, xz = pose[0, 0], pose[1, 0], pose[2, 0]
        rho2 = max(xx * xx + xy * xy, 1e-12)
        g0, g1, g2 = -xx * xz / rho2, -xy * xz / rho2, 1.0
        e[3] = yaw
        for i in range(nf):
            c = free[i]
            jac[3, i] = g0 * j6[3, c] + g1 * j6[4, c] + g2 * j6[5, c]
        return math.sqrt(pp), abs(yaw), 0.5 * (pp + yaw * yaw)
    # E = R* R^T, the world-frame rotation error: E_ij = (row i of R*) . (row j of R)
    m = (target[0, 0] * pose[0, 0] + target[0, 1] * pose[0, 1] + target[0, 2] * pose[0, 2],
         target[0, 0] * pose[1, 0] + target[0, 1] * pose[1, 1] + target[0, 2] * pose[1, 2],
         target[0, 0] * pose[2, 0] + target[0, 1] * pose[2, 1] + target[0, 2] * pose[2, 2],
         target[1, 0] * pose[0, 0] + target[1, 1] * pose[0, 1] + target[1, 2] * pose[0, 2],
         target[1, 0] * pose[1, 0] + target[1, 1] * pose[1, 1] + target[1, 2] * pose[1, 2],
         target[1, 0] * pose[2, 0] + target[1, 1] * pose[2, 1] + target[1, 2] * pose[2, 2],
         target[2, 0] * pose[0, 0] + target[2, 1] * pose[0, 1] + target[2, 2] * pose[0, 2],
         target[2, 0] * pose[1, 0] + target[2, 1] * pose[1, 1] + target[2, 2] * pose[1, 2],
         target[2, 0] * pose[2, 0] + target[2, 1] * pose[2, 1] + target[2, 2] * pose[2, 2])
    wx, wy, wz, ang = log(m)
    e[3], e[4], e[5] = wx, wy, wz
    for r in range(3, 6):
        for i in range(nf):
            jac[r, i] = j6[r, free[i]]
    return math.sqrt(pp), ang, 0.5 * (pp + wx * wx + wy * wy + wz * wz)


@kernel
def lm_step(jac: np.ndarray, e: np.ndarray, x: np.ndarray, lam: float, lo: np.ndarray,
            hi: np.ndarray, gain: float, ref: np.ndarray, max_step: float,
            h: np.ndarray, g: np.ndarray, a: np.ndarray, w: np.ndarray, dx: np.ndarray
            ) -> None:
    """The damped, box-constrained step ``dx`` (n,) from ``x`` for ``jac`` (m, n), ``e``
    (m,): damped normal equations, the null-space pull (``gain`` > 0 on a redundant arm),
    the ``max_step`` cap, then the active set (violators clamped to their bound and
    frozen, the others re-solved with the residual the clamped moves leave).
    ``h``, ``a`` (n, n), ``g``, ``w`` (n,) are scratch."""
    m, n = jac.shape
    for i in range(n):
        for k in range(i + 1):
            s = 0.0
            for r in range(m):
                s += jac[r, i] * jac[r, k]
            h[i, k] = s
            h[k, i] = s
        h[i, i] += lam
        s = 0.0
        for r in range(m):
            s += jac[r, i] * e[r]
        g[i] = s
    a[:n, :n] = h[:n, :n]
    chol_solve(a, g, n, dx)
    if gain > 0.0 and n > m:
        # dx += v - J^T (J J^T + 1e-12 I)^-1 J v,  v = gain (ref - x)
        for i in range(n):
            w[i] = gain * (ref[i] - x[i])
        jj = np.empty((m, m))
        jv = np.empty(m)
        y = np.empty(m)
        for r in range(m):
            s = 0.0
            for i in range(n):
                s += jac[r, i] * w[i]
            jv[r] = s
            for c in range(r + 1):
                s = 0.0
                for i in range(n):
                    s += jac[r, i] * jac[c, i]
                jj[r, c] = s
                jj[c, r] = s
            jj[r, r] += 1e-12
        chol_solve(jj, jv, m, y)
        for i in range(n):
            s = 0.0
            for r in range(m):
                s += jac[r, i] * y[r]
            dx[i] += w[i] - s
    if max_step < math.inf:
        big = 0.0
        for i in range(n):
            big = max(big, abs(dx[i]))
        if big > max_step:
            for i in range(n):
                dx[i] *= max_step / big
    inside = True
    for i in range(n):
        v = x[i] + dx[i]
        if v < lo[i] or v > hi[i]:
            inside = False
    if inside:
        return
    # Active set. w: the clamped moves (0 on the free joints).
    for i in range(n):
        v = x[i] + dx[i]
        w[i] = (min(max(v, lo[i]), hi[i]) - x[i]) if (v < lo[i] or v > hi[i]) else 0.0
    viol = np.empty(n, dtype=np.bool_)
    for i in range(n):
        v = x[i] + dx[i]
        viol[i] = v < lo[i] or v > hi[i]
    for i in range(n):
        if viol[i]:
            g[i] = 0.0
        else:
            s = g[i]
            for k in range(n):
                s -= h[i, k] * w[k]
            g[i] = s
        for k in range(n):
            a[i, k] = h[i, k] if not (viol[i] or viol[k]) else (1.0 if i == k else 0.0)
    chol_solve(a, g, n, dx)
    for i in range(n):
        v = x[i] + (w[i] if viol[i] else dx[i])
        dx[i] = min(max(v, lo[i]), hi[i]) - x[i]


# -- starts -------------------------------------------------------------------------------


@kernel
def library_scores(target: np.ndarray, lib_aug: np.ndarray, scale: float,
                   out: np.ndarray) -> None:
    """``f_t . f - |f|^2 / 2`` per library pose (larger is nearer: ``|f - f_t|^2 =
    |f_t|^2 - 2 score``), features ``f = [p, scale * R]`` (12,). ``lib_aug`` (13, K): the
    features and ``-|f|^2 / 2`` as rows, so the inner loop runs along K (vectorized)."""
    ft = np.empty(12)
    for i in range(3):
        ft[i] = target[i, 3]
        for j in range(3):
            ft[3 + 3 * i + j] = scale * target[i, j]
    k_n = lib_aug.shape[1]
    for k in range(k_n):
        out[k] = lib_aug[12, k]
    for c in range(12):
        f = ft[c]
        row = lib_aug[c]
        for k in range(k_n):
            out[k] += f * row[k]


@kernel
def nearest(scores: np.ndarray, k: int, out: np.ndarray) -> None:
    """Indices of the ``k`` largest ``scores`` into ``out`` (k,), largest first (ties: the
    lower index first)."""
    best = np.full(k, -np.inf)
    for i in range(k):
        out[i] = -1
    for i in range(scores.shape[0]):
        s = scores[i]
        if s <= best[k - 1]:
            continue
        p = k - 1
        while p > 0 and s > best[p - 1]:
            best[p] = best[p - 1]
            out[p] = out[p - 1]
            p -= 1
        best[p] = s
        out[p] = i


@kernel
def start(a: int, target: np.ndarray, key: np.uint64, seed: np.uint64, q0: np.ndarray,
          has_q0: bool, lib_q: np.ndarray, lib_idx: np.ndarray, n_lib: int,
          lib_aug: np.ndarray, scale: float, scores: np.ndarray, free: np.ndarray,
          box: np.ndarray, hop: float, around: np.ndarray, has_around: bool,
          u: np.ndarray, x: np.ndarray) -> None:
    """Start ``x`` (n_free,) of attempt ``a``: attempt 0 is ``q0`` (clipped) when given;
    else attempts ``< n_lib`` are the nearest library poses (nearest first); later ones are
    counter-based random: odd ones hop from the best point so far (``around``, a normal
    step of ``hop`` times the box), even ones uniform in the sampling box. ``box`` rows:
    limits lo, hi and sampling box slo, shi of the free joints; ``u`` (2 n_free,) scratch."""
    nf = free.shape[0]
    if has_q0 and a == 0:
        for i in range(nf):
            x[i] = min(max(q0[free[i]], box[0, i]), box[1, i])
        return
    if not has_q0 and a < n_lib:
        if lib_idx[a] < 0:  # the nearest beyond the first: found when first needed
            library_scores(target, lib_aug, scale, scores)
            nearest(scores, n_lib, lib_idx)
        for i in range(nf):
            x[i] = lib_q[lib_idx[a], free[i]]
        return
    uniforms(seed, key, np.uint64(a), u)
    if a % 2 == 1 and has_around:
        for i in range(nf):
            z = math.sqrt(-2.0 * math.log1p(-u[i])) * math.cos(2.0 * math.pi * u[nf + i])
            v = around[i] + z * hop * (box[3, i] - box[2, i])
            x[i] = min(max(v, box[0, i]), box[1, i])
    else:
        for i in range(nf):
            x[i] = box[2, i] + u[i] * (box[3, i] - box[2, i])


# -- one target -----------------------------------------------------------------------------


@kernel
def solve_target(target: np.ndarray, key: np.uint64, q0: np.ndarray, has_q0: bool,
                 model: np.ndarray, box: np.ndarray,
                 free: np.ndarray, q_fixed: np.ndarray, lib_q: np.ndarray,
                 lib_aug: np.ndarray, fpar: np.ndarray, ipar: np.ndarray, seed: np.uint64,
                 q_out: np.ndarray, f_out: np.ndarray, i_out: np.ndarray) -> None:
    """Multi-start LM for one ``target`` (4, 4) (see the module docstring).

    Writes ``q_out`` (dof,) the best configuration, ``f_out`` = (score, position error m,
    orientation error rad, smallest singular value of J) and ``i_out`` = (converged,
    iterations, attempts). Score -1: within half the tolerances, -0.5: within them, else
    the cost ``0.5 |e|^2``.
    """
    ptol, rtol, gain, max_step, scale, hop = fpar[0], fpar[1], fpar[2], fpar[3], fpar[4], \
        fpar[5]
    mode, max_it, restarts, burst, first, lib_starts = ipar[0], ipar[1], ipar[2], ipar[3], \
        ipar[4], ipar[5]
    nf = free.shape[0]
    dof = q_fixed.shape[0]
    m = 6 if mode == 0 else (3 if mode == 1 else 4)
    cap = restarts + 1
    use_lib = (not has_q0) and lib_q.shape[0] > 0
    n_lib = max(1, min(lib_q.shape[0], cap, lib_starts)) if use_lib else 0
    # lane state, one slot per attempt
    X = np.empty((cap, nf))
    REF = np.empty((cap, nf))
    E = np.empty((cap, m))
    J = np.empty((cap, m, nf))
    F = np.empty(cap)
    PE = np.empty(cap)
    AE = np.empty(cap)
    LAM = np.empty(cap)
    IT = np.zeros(cap, dtype=np.int64)
    FREF = np.empty(cap)
    alive = np.zeros(cap, dtype=np.bool_)
    pending = np.zeros(cap, dtype=np.bool_)
    # scratch
    lo = box[0]
    hi = box[1]
    qfull = np.empty((1, dof))
    qfull[0] = q_fixed
    pose = np.empty((1, 4, 4))
    j6 = np.empty((1, 6, dof))
    en = np.empty(m)
    jn = np.empty((m, nf))
    xn = np.empty(nf)
    dx = np.empty(nf)
    h = np.empty((nf, nf))
    a_ = np.empty((nf, nf))
    g = np.empty(nf)
    w = np.empty(nf)
    u = np.empty(2 * nf)
    scores = np.empty(lib_aug.shape[1])
    lib_idx = np.full(max(n_lib, 1), -1, dtype=np.int64)
    ref0 = np.empty(nf)
    if has_q0:
        for i in range(nf):
            ref0[i] = min(max(q0[free[i]], lo[i]), hi[i])
    if use_lib:
        library_scores(target, lib_aug, scale, scores)
        nearest(scores, 1, lib_idx[:1])
    best_x = np.empty(nf)
    best_score = math.inf
    best_pe = math.inf
    best_ae = math.inf
    has_best = False
    used = min(max(first, 1), cap)
    for s in range(used):
        start(s, target, key, seed, q0, has_q0, lib_q, lib_idx, n_lib, lib_aug, scale,
              scores, free, box, hop, best_x, False, u, X[s])
        REF[s] = ref0 if has_q0 else X[s]
        alive[s] = True
        pending[s] = True
    if not has_best:
        best_x[:] = X[0]
    round_start = 0
    loop = 0
    total_it = 0
    lowest = 0  # first slot that may be alive
    converged = False
    while True:
        died = False
        any_alive = False
        for s in range(lowest, used):
            if not alive[s]:
                if s == lowest:
                    lowest += 1
                continue
            if pending[s]:
                pending[s] = False
                pe, ae, f = residual(X[s], target, mode, model, free, qfull, pose,
                                     j6, E[s], J[s])
                F[s], PE[s], AE[s] = f, pe, ae
                LAM[s] = LAMBDA0
                IT[s] = 0
                FREF[s] = f
                fn, pn, an = f, pe, ae
                accept = True
                loose = pe <= ptol and ae <= rtol
                stalled = False
            else:
                geff = gain if F[s] > 0.5e-12 else 0.0
                lm_step(J[s], E[s], X[s], LAM[s], lo, hi, geff, REF[s], max_step, h, g,
                        a_, w, dx)
                for i in range(nf):
                    xn[i] = X[s, i] + dx[i]
                pn, an, fn = residual(xn, target, mode, model, free, qfull, pose,
                                      j6, en, jn)
                loose = pn <= ptol and an <= rtol
                accept = fn < F[s] or loose
                if accept:
                    X[s] = xn
                    E[s] = en
                    J[s] = jn
                    F[s], PE[s], AE[s] = fn, pn, an
                    LAM[s] = max(LAM[s] * 0.1, LAMBDA_MIN)
                else:
                    LAM[s] *= 10.0
                IT[s] += 1
                total_it += 1
                f = F[s]
                window = IT[s] % STALL_WINDOW == 0
                stalled = window and f > STALL_FACTOR * FREF[s] and (
                    f > STALL_NEAR or f > NEAR_STALL_FACTOR * FREF[s])
                if window:
                    FREF[s] = f
            f = F[s]
            limit = NEAR_PATIENCE * max_it if f < STALL_NEAR else max_it
            if loose:
                score = -1.0 if (pn <= 0.5 * ptol and an <= 0.5 * rtol) else -0.5
            else:
                score = fn
            ended = LAM[s] > LAMBDA_MAX or IT[s] >= limit or stalled
            if accept and score < best_score:
                best_score = score
                best_x[:] = X[s]
                best_pe, best_ae = PE[s], AE[s]
                has_best = True
            if ended:
                died = True
                alive[s] = False
            else:
                any_alive = True
        if best_score == -1.0 or (died and best_score <= -0.5):
            converged = True
            break
        if used < cap and (not any_alive or loop - round_start >= ROUND_LOOPS):
            nb = min(max(used, burst), MAX_BURST, cap - used)
            for s in range(used, used + nb):
                start(s, target, key, seed, q0, has_q0, lib_q, lib_idx, n_lib, lib_aug,
                      scale, scores, free, box, hop, best_x, has_best, u, X[s])
                REF[s] = ref0 if has_q0 else X[s]
                alive[s] = True
                pending[s] = True
            used += nb
            round_start = loop
            any_alive = True
        if not any_alive:
            break
        loop += 1
    for i in range(nf):
        qfull[0, free[i]] = best_x[i]
    q_out[:] = qfull[0]
    pts = np.empty((1, 0, 3))
    rots = np.empty((1, 0, 3, 3))
    chain_pass(qfull, 0, model, 0, pose, j6, pts, rots, pts)
    f_out[0], f_out[1], f_out[2], f_out[3] = best_score, best_pe, best_ae, sigma_min(j6[0])
    i_out[0], i_out[1], i_out[2] = 1 if converged else 0, total_it, used


@kernel
def solve_batch(targets: np.ndarray, keys: np.ndarray, q0: np.ndarray, model: np.ndarray,
                box: np.ndarray, free: np.ndarray,
                q_fixed: np.ndarray, lib_q: np.ndarray, lib_aug: np.ndarray,
                fpar: np.ndarray, ipar: np.ndarray, seed: np.uint64, q_out: np.ndarray,
                f_out: np.ndarray, i_out: np.ndarray) -> None:
    """:func:`solve_target` for each of ``targets`` (N, 4, 4); ``q0`` (N, dof) or (1, 0)
    for none; outputs (N, ...)."""
    has_q0 = q0.shape[1] > 0
    for t in range(targets.shape[0]):
        solve_target(targets[t], keys[t], q0[min(t, q0.shape[0] - 1)], has_q0, model,
                     box, free, q_fixed, lib_q, lib_aug, fpar, ipar, seed, q_out[t],
                     f_out[t], i_out[t])


@kernel(parallel=True)
def solve_batch_parallel(targets: np.ndarray, keys: np.ndarray, q0: np.ndarray,
                         model: np.ndarray, box: np.ndarray,
                         free: np.ndarray, q_fixed: np.ndarray, lib_q: np.ndarray,
                         lib_aug: np.ndarray, fpar: np.ndarray, ipar: np.ndarray,
                         seed: np.uint64, q_out: np.ndarray, f_out: np.ndarray,
                         i_out: np.ndarray) -> None:
    """:func:`solve_batch` with the targets spread over numba's threads."""
    has_q0 = q0.shape[1] > 0
    for p in numba.prange(targets.shape[0]):
        t = np.int64(p)  # (prange's index is unsigned: keep min() in integers)
        solve_target(targets[t], keys[t], q0[min(t, q0.shape[0] - 1)], has_q0, model,
                     box, free, q_fixed, lib_q, lib_aug, fpar, ipar, seed, q_out[t],
                     f_out[t], i_out[t])
