"""Semi-automatic catch, compiled: the closing pose nearest a hand-posed ``q0`` that keeps
every joint on ``q0``'s side of its singular values.

The closure curve ``|G - D| = |E/F|`` is walked as the paper's snap does — C/D turning
about C, G about H' on the side of ``q0``'s G — sampled at :data:`SEMI_SAMPLES` angles of
C/D; the best admissible sample is refined by Newton steps on the cost (central
differences, shrinking bracket). The closure is exact at every sample (circle
intersection), so the refinement only decides *which* closing pose; "nearest" is the sum of
squared changes of the swivel joints B/C, D/E, F/G (and H/I).
"""

from __future__ import annotations

import math

import numpy as np

from ....geometry._vec import sgn
from ....kernels._jit import njit
from ....kernels.limits import wrap_pi
from ....kernels.trig import cos_sin

SEMI_SAMPLES = 240
SEMI_REFINE = 7


@njit(cache=True)
def _evaluate(psi1, cx, cz, hx, hz, a, b, cc, side0, want1, want2, want4, has4, psi4,
              psi0):
    """Cost (inf where inadmissible), D and G for the C/D angle ``psi1``."""
    dx = cx + a * math.sin(psi1)
    dz = cz + a * math.cos(psi1)
    vx, vz = hx - dx, hz - dz
    ln = math.sqrt(vx * vx + vz * vz)
    x = (ln * ln + b * b - cc * cc) / (2.0 * max(ln, 1e-300))
    hh2 = b * b - x * x
    big = max(ln, 1e-300)
    ux, uz = vx / big, vz / big
    hh = side0 * math.sqrt(max(hh2, 0.0))
    gx = dx + x * ux - hh * uz
    gz = dz + x * uz + hh * ux
    if not (hh2 >= 0.0 and ln > 1e-12):  # the circles do not meet: inadmissible
        return np.inf, dx, dz, gx, gz
    psi2 = math.atan2(gx - dx, gz - dz)
    psi3 = math.atan2(hx - gx, hz - gz)
    t1, t2 = math.sin(psi2 - psi1), math.sin(psi3 - psi2)
    ok = (want1 == 0 or sgn(t1) == want1) and abs(t1) > 1e-9
    ok = ok and (want2 == 0 or sgn(t2) == want2) and abs(t2) > 1e-9
    if not ok:
        return np.inf, dx, dz, gx, gz
    cost = 0.0 + wrap_pi(psi1 - psi0[0]) ** 2
    cost += wrap_pi((psi2 - psi1) - (psi0[1] - psi0[0])) ** 2
    cost += wrap_pi((psi3 - psi2) - (psi0[2] - psi0[1])) ** 2
    if has4:
        t3 = math.sin(psi4 - psi3)
        ok = ok and (want4 == 0 or sgn(t3) == want4) and abs(t3) > 1e-9
        cost += wrap_pi((psi4 - psi3) - (psi0[3] - psi0[2])) ** 2
    return (cost if ok else np.inf), dx, dz, gx, gz


@njit(cache=True)
def semi_catch(th, par_joints, par_sign, links, angs, lens, cx, cz, hx, hz, phis):
    """D and G of the semi-automatic catch for held NVO values ``th`` (the hand pose),
    C = (cx, cz), H' = (hx, hz); ``phis`` the target arm's swivel angles (for the arm
    after H'). Returns (Dx, Dz, Gx, Gz, ok)."""
    a, b, cc = lens[0], lens[1], lens[2]
    m = par_joints.shape[0]
    k0 = min(4, m)
    psi0 = np.zeros(4)
    acc = 0.0
    for k in range(k0):
        acc += th[par_joints[k]] * par_sign[k]
        psi0[k] = acc + angs[k]
    tq1 = math.sin(psi0[1] - psi0[0])
    tq2 = math.sin(psi0[2] - psi0[1])
    want1 = 0.0 if abs(tq1) < 1e-9 else sgn(tq1)
    want2 = 0.0 if abs(tq2) < 1e-9 else sgn(tq2)
    d0x = cx + a * math.sin(psi0[0])
    d0z = cz + a * math.cos(psi0[0])
    g0x = d0x + b * math.sin(psi0[1])
    g0z = d0z + b * math.cos(psi0[1])
    h0x = g0x + cc * math.sin(psi0[2])
    h0z = g0z + cc * math.cos(psi0[2])
    side0 = sgn((h0x - d0x) * (g0z - d0z) - (h0z - d0z) * (g0x - d0x))
    if side0 == 0:
        side0 = 1.0
    has4 = m > 3 and lens[3] > 1e-12
    psi4 = phis[3] + angs[3] if has4 else 0.0
    want4 = 0.0
    if has4:
        w4 = math.sin(psi0[3] - psi0[2])
        want4 = 0.0 if abs(w4) < 1e-9 else sgn(w4)
    step = (math.pi - (-math.pi)) / SEMI_SAMPLES
    best_c = np.inf
    best_x = psi0[0] + (-math.pi)
    for k in range(SEMI_SAMPLES):
        x = psi0[0] + (k * step + (-math.pi))
        cost = _evaluate(x, cx, cz, hx, hz, a, b, cc, side0, want1, want2, want4, has4,
                         psi4, psi0)[0]
        if cost < best_c:
            best_c, best_x = cost, x
    found = best_c < np.inf
    x = best_x
    hw = 0.5 * 2.0 * math.pi / SEMI_SAMPLES
    f = np.empty(3)
    for _ in range(SEMI_REFINE):  # Newton on the cost from central differences
        pts = (x + hw * -1.0, x + hw * 0.0, x + hw * 1.0)
        for k in range(3):
            f[k] = _evaluate(pts[k], cx, cz, hx, hz, a, b, cc, side0, want1, want2, want4,
                             has4, psi4, psi0)[0]
        good = False
        newton = x
        if f[0] < np.inf and f[1] < np.inf and f[2] < np.inf:
            curv = f[2] - 2.0 * f[1] + f[0]
            if curv > 0:
                newton = x - hw * (f[2] - f[0]) / (2.0 * curv)
                good = abs(newton - x) <= hw
        if good:
            x = newton
            hw = hw * 0.25
        else:
            x = pts[np.argmin(f)]
            hw = hw * 0.5
    c1, d1x, d1z, g1x, g1z = _evaluate(x, cx, cz, hx, hz, a, b, cc, side0, want1, want2,
                                       want4, has4, psi4, psi0)
    c2, d2x, d2z, g2x, g2z = _evaluate(best_x, cx, cz, hx, hz, a, b, cc, side0, want1, want2,
                                       want4, has4, psi4, psi0)
    if c2 < c1:
        return d2x, d2z, g2x, g2z, found and c2 < np.inf
    return d1x, d1z, g1x, g1z, found and c1 < np.inf


@njit(cache=True)
def _signature_row(theta, par_joints, par_sign, links, angs, lens, start, w1_joint, wr0,
                   out):
    """Branch signs of NVO values ``theta`` into ``out``: the in-plane x of the last arm's
    end, the turn of every (non-zero) swivel arm relative to the previous one, the wrist;
    0 within 1e-9 of a singular value. Returns the number written."""
    k = 0
    x = start[0]
    acc = 0.0
    prev = 0.0
    first = True
    for i in range(par_joints.shape[0]):
        acc += theta[par_joints[i]] * par_sign[i]
        c, s = cos_sin(acc)
        x += links[i, 0] * c + links[i, 1] * s
        if lens[i] > 1e-12:
            psi = acc + angs[i]
            if not first:
                k += 1
                out[k] = math.sin(psi - prev)
            prev = psi
            first = False
    out[0] = x
    k += 1
    out[k] = math.sin(theta[w1_joint] - wr0)
    for j in range(k + 1):
        out[j] = 0.0 if abs(out[j]) < 1e-9 else sgn(out[j])
    return k + 1


@njit(cache=True)
def silhouette_changed(theta_new, theta_keep, par_joints, par_sign, links, angs, lens, start,
                       w1_joint, wr0, out):
    """``out`` (N,): a branch sign of ``theta_new`` differs from a non-zero one of
    ``theta_keep`` (semi-automatic refuses such a solution)."""
    m = par_joints.shape[0]
    a = np.empty(m + 2)
    b = np.empty(m + 2)
    for i in range(theta_new.shape[0]):
        na = _signature_row(theta_new[i], par_joints, par_sign, links, angs, lens, start,
                            w1_joint, wr0, a)
        _signature_row(theta_keep[i], par_joints, par_sign, links, angs, lens, start,
                       w1_joint, wr0, b)
        bad = False
        for j in range(na):
            if b[j] != 0 and a[j] != b[j]:
                bad = True
        out[i] = bad
