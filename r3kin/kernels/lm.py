"""Numeric IK's arithmetic: the pose error and Jacobian of the free joints, the damped
box-constrained Levenberg-Marquardt step, small dense linear algebra and the smallest
singular value — compiled. The multi-start solve around them is :mod:`.lm_solve`.

Per step, with ``e`` the CCR error ``[p* - p; log(R* R^T)]`` and ``J`` the Jacobian in the
free source values::

    (J^T J + lam I) dx = J^T e            # Cholesky, written as loops (n <= ~10)
    dx += N (gain (ref - x))              # redundant arms: null-space pull
    joints leaving their box: clamped, frozen, the others re-solved (active set)
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel
from .fk import chain_pass, unwanted
from .rotation import log

LAMBDA0 = 1e-3
LAMBDA_MIN = 1e-12
LAMBDA_MAX = 1e6


# -- small dense linear algebra (loops: numpy's LAPACK calls cost more than the work) ---


@kernel
def chol_solve(a: np.ndarray, b: np.ndarray, n: int, x: np.ndarray) -> None:
    """Solve ``a x = b`` for the symmetric positive definite top-left ``n x n`` block of
    ``a`` (overwritten: below the diagonal its Cholesky factor, on the diagonal the
    factor's reciprocals — n divisions, the rest multiplications)."""
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= a[j, k] * a[j, k]
        inv = 1.0 / math.sqrt(s) if s > 0.0 else 1e300
        a[j, j] = inv
        for i in range(j + 1, n):
            t = a[i, j]
            for k in range(j):
                t -= a[i, k] * a[j, k]
            a[i, j] = t * inv
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= a[i, k] * x[k]
        x[i] = t * a[i, i]
    for i in range(n - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, n):
            t -= a[k, i] * x[k]
        x[i] = t * a[i, i]


#: Below this fraction of ``|J|_F`` the smallest singular value is taken from Jacobi on J.
SIGMA_GRAM = 1e-3


@kernel
def sigma_min(j6: np.ndarray) -> float:
    """Smallest of the ``min(6, dof)`` singular values of ``j6`` (6, dof).

    The square root of the smallest eigenvalue of the Gram matrix (:func:`_gram_min`), and
    where that is below :data:`SIGMA_GRAM` of ``|J|_F`` — near a singular pose, where the
    Gram matrix has lost half the digits — one-sided Jacobi on ``J`` itself."""
    lam, tr = _gram_min(j6)
    if lam > SIGMA_GRAM * SIGMA_GRAM * tr:
        return math.sqrt(lam)
    return _sigma_jacobi(j6)


@kernel
def _gram_min(j6: np.ndarray) -> tuple[float, float]:
    """Smallest eigenvalue and trace of the Gram matrix of ``j6`` (``J J^T`` or ``J^T J``,
    the smaller): Householder tridiagonalisation, then Newton on the characteristic
    polynomial from 0 (below every eigenvalue of a positive semi-definite matrix, where
    Newton's iterates of a real-rooted polynomial rise monotonically to its smallest
    root)."""
    m, n = j6.shape
    p = min(m, n)
    g = np.empty((p, p))
    v = np.empty(p)
    w = np.empty(p)
    tr = 0.0
    for i in range(p):
        for k in range(i + 1):
            s = 0.0
            if n <= m:
                for r in range(m):
                    s += j6[r, i] * j6[r, k]
            else:
                for c in range(n):
                    s += j6[i, c] * j6[k, c]
            g[i, k] = s
            g[k, i] = s
        tr += g[i, i]
    if p == 0:
        return 0.0, 0.0
    for k in range(p - 2):  # H = I - v v^T / h turns column k below the diagonal to alpha e1
        s = 0.0
        for i in range(k + 1, p):
            s += g[i, k] * g[i, k]
        if s == 0.0:
            continue
        alpha = -math.copysign(math.sqrt(s), g[k + 1, k])
        for i in range(k + 1, p):
            v[i] = g[i, k]
        v[k + 1] -= alpha
        h = s - alpha * g[k + 1, k]
        kk = 0.0
        for i in range(k + 1, p):
            t = 0.0
            for j in range(k + 1, p):
                t += g[i, j] * v[j]
            w[i] = t / h
            kk += v[i] * w[i]
        kk /= 2.0 * h
        for i in range(k + 1, p):
            w[i] -= kk * v[i]
        for i in range(k + 1, p):
            for j in range(k + 1, p):
                g[i, j] -= v[i] * w[j] + w[i] * v[j]
        g[k + 1, k] = alpha
    mu = 0.0
    for _ in range(100):
        # det(T - mu I) and its derivative by the three-term recurrence
        f0, f1 = 1.0, g[0, 0] - mu
        d0, d1 = 0.0, -1.0
        for i in range(1, p):
            b2 = g[i, i - 1] * g[i, i - 1]
            f2 = (g[i, i] - mu) * f1 - b2 * f0
            d2 = -f1 + (g[i, i] - mu) * d1 - b2 * d0
            f0, f1, d0, d1 = f1, f2, d1, d2
        if not d1 < 0.0:
            break
        step = -f1 / d1
        if not step > 1e-16 * mu:  # no progress left (rounding) or past the root
            break
        mu += step
    return mu, tr


@kernel
def _sigma_jacobi(j6: np.ndarray) -> float:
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
    pts, rots = unwanted(j6)
    for i in range(q.shape[0]):
        chain_pass(q, i, model, 0, pose, j6, pts, rots, pts, 0)
        out[i] = sigma_min(j6[0])


# -- the residual and the step ------------------------------------------------------------


@kernel
def residual(x: np.ndarray, target: np.ndarray, mode: int, model: np.ndarray,
             free: np.ndarray, qfull: np.ndarray,
             pose3: np.ndarray, j63: np.ndarray, e: np.ndarray, jac: np.ndarray
             ) -> tuple[float, float, float]:
    """Error ``e`` (m,), Jacobian ``jac`` (m, n_free) at the free values ``x``; returns the
    position (m) and orientation (rad) errors and the cost ``0.5 |e|^2``. ``qfull`` (1, dof)
    holds the fixed joints' values; ``pose`` (1, 4, 4), ``j6`` (1, 6, dof) are scratch;
    ``j6`` of shape (1, 0, 0): no Jacobian (``jac`` not written; FK alone)."""
    nf = free.shape[0]
    for i in range(nf):
        qfull[0, free[i]] = x[i]
    none3, none4 = unwanted(pose3)
    chain_pass(qfull, 0, model, 0, pose3, j63, none3, none4, none3, 0)
    pose = pose3[0]
    j6 = j63[0]
    nf = nf if j63.shape[1] > 0 else 0  # no Jacobian wanted: its rows are not copied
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
    for i in range(n):
        for k in range(n):
            a[i, k] = h[i, k]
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


# -- Gauss-Newton polish of a near-exact candidate ------------------------------------------


@kernel
def polish_scratch(dof: int, nf: int) -> tuple[np.ndarray, ...]:
    """Work arrays of :func:`polish` for ``dof`` joints of which ``nf`` move: ``qfull``
    (1, dof), ``pose`` (1, 4, 4), ``j6`` (1, 6, dof), ``e`` (6,), ``jac`` (6, nf), ``x``,
    ``lo`` (-inf), ``hi`` (+inf) (nf,), ``h`` (nf, nf), ``g`` (nf,), ``a`` (nf, nf),
    ``w``, ``dx`` (nf,), ``trial`` (dof,) — the vectors rows of one array and ``h``,
    ``a`` the halves of another (views cost nothing, an allocation ~80 ns)."""
    v = np.empty((8, max(6, dof)))
    hh = np.empty((2, nf, nf))
    lo, hi = v[2], v[3]
    for c in range(v.shape[1]):
        lo[c] = -np.inf
        hi[c] = np.inf
    return (np.empty((1, dof)), np.empty((1, 4, 4)), np.empty((1, 6, dof)), v[0],
            np.empty((6, nf)), v[1], lo, hi, hh[0], v[4], hh[1], v[5], v[6], v[7])


@kernel
def polish(model: np.ndarray, free: np.ndarray, target: np.ndarray, q: np.ndarray,
           steps: int, stop_p: float, stop_r: float, window: float, monotone: bool,
           sc: tuple[np.ndarray, ...]) -> tuple[float, float, bool]:
    """Up to ``steps`` Gauss-Newton steps ``(J^T J + 1e-14 I) dx = J^T e`` on the joints
    ``free`` of ``q`` (dof,) (updated in place; the others kept) towards ``target``
    (4, 4), while the position / orientation errors are above ``stop_p`` (m) or ``stop_r``
    (rad) and both below ``window``; with ``monotone`` a step is kept only when it lowers
    ``pe + ae`` (else the polish ends). Returns the errors of the ``q`` left and whether it
    moved. ``sc``: :func:`polish_scratch`. The one Newton step of the closed forms, the
    redundant hold and the search."""
    qfull, pose, j6, e, jac, x = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]
    lo, hi, h, g, a, w, dx, trial = sc[6], sc[7], sc[8], sc[9], sc[10], sc[11], sc[12], sc[13]
    nf = free.shape[0]
    for k in range(q.shape[0]):
        qfull[0, k] = q[k]
    for c in range(nf):
        x[c] = q[free[c]]
    pe, ae, _ = residual(x, target, 0, model, free, qfull, pose, j6, e, jac)
    moved = False
    nojac = np.empty((1, 0, 0))
    for k in range(steps):
        if (pe <= stop_p and ae <= stop_r) or not (pe < window and ae < window):
            break
        lm_step(jac, e, x, 1e-14, lo, hi, 0.0, x, math.inf, h, g, a, w, dx)
        for c in range(nf):
            trial[c] = x[c] + dx[c]
        # the Jacobian at the trial only when another step may follow (the last one's
        # FK alone: the errors of the q left)
        pn, an, _ = residual(trial, target, 0, model, free, qfull, pose,
                             j6 if k + 1 < steps else nojac, e, jac)
        if monotone and not pn + an < pe + ae:
            break  # rejected: the next step would be this one again
        for c in range(nf):
            x[c] = trial[c]
            q[free[c]] = trial[c]
        pe, ae = pn, an
        moved = True
    return pe, ae, moved


@kernel
def free_joints(dof: int, held: int) -> np.ndarray:
    """The joints ``0 .. dof - 1`` other than ``held`` (-1: none), in order (int64)."""
    free = np.empty(dof - (1 if 0 <= held < dof else 0), dtype=np.int64)
    c = 0
    for k in range(dof):
        if k != held:
            free[c] = k
            c += 1
    return free


@kernel
def polish_rows(model: np.ndarray, held: int, q: np.ndarray, targets: np.ndarray,
                steps: int, window: float, out: np.ndarray) -> None:
    """:func:`polish` of each row of ``q`` (M, dof) against ``targets`` (M, 4, 4) into
    ``out`` (M, dof): every joint but ``held`` (-1: none) moves, up to ``steps`` steps
    while both errors are within ``window`` and either is above 1e-16."""
    dof = q.shape[1]
    free = free_joints(dof, held)
    sc = polish_scratch(dof, free.shape[0])
    for i in range(q.shape[0]):
        for k in range(dof):
            out[i, k] = q[i, k]
        polish(model, free, targets[i], out[i], steps, 1e-16, 1e-16, window, False, sc)
