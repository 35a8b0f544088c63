"""The snap process compiled: one row (target, branch choice) at a time, batch loops.

In-plane coordinates are ``(x, z)`` (x outward, z up), angles measured from +z towards +x.
Steps per row (the paper's snap, see :mod:`r3kin.ik.strategies.planar`): the yaw point from the held
pre-yaw rows; ``W`` from the target and the tail; the yaw up to front/back from the lateral
offset; the wrist split (:func:`r3kin.geometry.turn_split.turn_split_one`); the target arm
backwards to ``H'``; the catch of the strategy's shape. Failure codes: 0 closed, 1 inside
the base column, 2 orientation out of the wrist's reach, 3 the catch does not close.

Shapes: ``SAME`` / ``ZIG`` (three catching arms, sides of D and G), ``TWO`` (two catching
arms), ``HELD`` (G/H held at an in-plane angle, two arms catch), ``SEMI`` (semi-automatic,
:mod:`.semi_kernel`).
"""

from __future__ import annotations

import math

import numpy as np

from ....geometry._vec import mv
from ....geometry.turn_split import turn_split_one
from ....kernels._jit import njit
from ....kernels.limits import copy_row, sq_distance, to_source_row
from ....kernels.measure import measure_row
from ....kernels.path import keep_step, predict
from ....kernels.trig import cos_sin
from .semi_kernel import semi_catch, silhouette_changed

SAME, ZIG, TWO, HELD, SEMI = 0, 1, 2, 3, 4
#: Rows of ``pts``: C, D, G, H'.
C, D, G, H = 0, 1, 2, 3


@njit(cache=True)
def ang(x, z):
    """In-plane angle of (x, z), rad from +z towards +x."""
    return math.atan2(x, z)


@njit(cache=True)
def rot2(phi, x, z):
    """The swivel rotation of the in-plane vector (x, z) by ``phi``."""
    c, s = cos_sin(phi)
    return x * c + z * s, -x * s + z * c


@njit(cache=True)
def unit2(x, z, fx, fz):
    """(x, z) normalised and its length; ``(fx, fz)`` when shorter than 1e-15."""
    n = math.sqrt(x * x + z * z)
    if n > 1e-15:
        return x / n, z / n, n
    return fx, fz, n


@njit(cache=True)
def two_link(sx, sz, tx, tz, a, b, side, px, pz):
    """Elbow D with |D - s| = a, |t - D| = b on ``side`` (+1 left of s -> t); the fold
    ``s = t`` takes D along ``(px, pz)``. Returns (Dx, Dz, ok)."""
    dx, dz, length = unit2(tx - sx, tz - sz, px, pz)
    x = (length * length + a * a - b * b) / (2.0 * max(length, 1e-300))
    h2 = a * a - x * x
    ok = h2 >= -1e-18 * a * a and length > 1e-12
    if length <= 1e-12:
        return sx + a * px, sz + a * pz, ok or abs(a - b) < 1e-12
    x = max(-a, min(a, x))
    h = math.sqrt(max(a * a - x * x, 0.0))
    return sx + x * dx - side * h * dz, sz + x * dz + side * h * dx, ok


@njit(cache=True)
def catch3(sx, sz, tx, tz, a, b, c, side_d, side_g):
    """Three arms a (about s), b (middle), c (about t): equal angles of the outer arms to
    s -> t on the same sides, parallel outer arms on opposite sides (zigzag).
    Returns (Dx, Dz, Gx, Gz, ok)."""
    dx, dz, length = unit2(tx - sx, tz - sz, 1.0, 0.0)
    nx, nz = -dz, dx
    if side_d == side_g:
        kk = length * length + (c - a) ** 2 - b * b
        disc = length * length * (a + c) ** 2 - 4.0 * a * c * kk
        u = (length * (a + c) - math.sqrt(max(disc, 0.0))) / (4.0 * a * c)
        ok = disc >= 0.0
    else:
        u = (length * length + (a + c) ** 2 - b * b) / (2.0 * max(length, 1e-300) * (a + c))
        ok = True
    ok = ok and -1.0 - 1e-12 <= u <= 1.0 + 1e-12 and length > 1e-12
    u = max(-1.0, min(1.0, u))
    sn = math.sqrt(max(1.0 - u * u, 0.0))
    return (sx + a * (u * dx + side_d * sn * nx), sz + a * (u * dz + side_d * sn * nz),
            tx + c * (-u * dx + side_g * sn * nx), tz + c * (-u * dz + side_g * sn * nz), ok)


@njit(cache=True)
def snap_row(target, th, shape, base, wrist, side_d, side_g, g_mode, g_value,
             y_base, pre_len, pre_u, pre_tj, tool, tail, ex, p, lateral, yaw_joint, yaw_sign,
             w1, w2, w1_joint, w2_joint, par_joints, par_sign, links, angs, lens, start,
             n_catch, held, theta, phis, pts):
    """The snap of one target (``target`` (4, 4), ``th`` the held NVO values (dof,)) into
    ``theta`` (dof,), ``phis`` (m,) and ``pts`` (4, 2). ``g_mode`` (HELD): 0 G/H at
    ``g_value``, 1 along C -> H', 2 telescope (along H's motion from ``th``, sign nearest
    ``g_value``). Returns (code, rho)."""
    dof = th.shape[0]
    m = par_joints.shape[0]
    for j in range(dof):
        theta[j] = th[j]
    code = 0
    y = (y_base[0], y_base[1], y_base[2])
    for k in range(pre_len.shape[0]):
        ln = pre_len[k] + (th[pre_tj[k]] if pre_tj[k] >= 0 else 0.0)
        y = (y[0] + ln * pre_u[k, 0], y[1] + ln * pre_u[k, 1], y[2] + ln * pre_u[k, 2])
    # R_n = R_target tool^T
    r0 = [0.0, 0.0, 0.0]
    r1 = [0.0, 0.0, 0.0]
    r2 = [0.0, 0.0, 0.0]
    for j in range(3):
        r0[j] = target[0, 0] * tool[j, 0] + target[0, 1] * tool[j, 1] + target[0, 2] * tool[j, 2]
        r1[j] = target[1, 0] * tool[j, 0] + target[1, 1] * tool[j, 1] + target[1, 2] * tool[j, 2]
        r2[j] = target[2, 0] * tool[j, 0] + target[2, 1] * tool[j, 1] + target[2, 2] * tool[j, 2]
    rn = ((r0[0], r0[1], r0[2]), (r1[0], r1[1], r1[2]), (r2[0], r2[1], r2[2]))
    rt = mv(rn, (tail[0], tail[1], tail[2]))
    w = (target[0, 3] - rt[0] - y[0], target[1, 3] - rt[1] - y[1], target[2, 3] - rt[2] - y[2])
    # rotate to zero about z: the lateral offset fixes the yaw up to front / back
    wx = w[0] * ex[0] + w[1] * ex[1] + w[2] * ex[2]
    wp = w[0] * p[0] + w[1] * p[1] + w[2] * p[2]
    rho = math.hypot(wx, wp)
    beta = math.atan2(wp, wx)
    ratio = lateral / max(rho, 1e-300)
    inside = abs(ratio) > 1.0
    gamma = math.asin(max(-1.0, min(1.0, ratio)))
    if base <= 0:
        gamma = math.pi - gamma
    alpha = beta - gamma
    theta[yaw_joint] = yaw_sign * alpha
    wplx = 0.0 if inside else rho * math.cos(gamma)
    wplz = w[2]
    if inside:
        code = 1
    # wrist split of Rz(alpha)^T R_n
    ca, sa = cos_sin(alpha)
    mz = ((ca * rn[0][0] + sa * rn[1][0], ca * rn[0][1] + sa * rn[1][1],
           ca * rn[0][2] + sa * rn[1][2]),
          (-sa * rn[0][0] + ca * rn[1][0], -sa * rn[0][1] + ca * rn[1][1],
           -sa * rn[0][2] + ca * rn[1][2]),
          rn[2])
    phi_pref = 0.0
    for i in range(m):
        phi_pref += th[par_joints[i]] * par_sign[i]
    phi, t1, t2, feas = turn_split_one(mz, (p[0], p[1], p[2]), (w1[0], w1[1], w1[2]),
                                       (w2[0], w2[1], w2[2]), wrist, phi_pref)
    theta[w1_joint] = t1
    theta[w2_joint] = t2
    if not feas and code == 0:
        code = 2
    # the target arm backwards: the last arm (direction phi), then the held arms
    phis[m - 1] = phi
    lx, lz = rot2(phi, links[m - 1, 0], links[m - 1, 1])
    hx, hz = wplx - lx, wplz - lz
    for ih in range(m - 2, n_catch - 1, -1):
        phis[ih] = phis[ih + 1] - par_sign[ih + 1] * th[par_joints[ih + 1]]
        lx, lz = rot2(phis[ih], links[ih, 0], links[ih, 1])
        hx, hz = hx - lx, hz - lz
    cx, cz = start[0], start[1]
    # q_hold's C -> D (the fold's direction)
    px, pz = rot2(th[par_joints[0]] * par_sign[0], links[0, 0], links[0, 1])
    px, pz, _ = unit2(px, pz, 1.0, 0.0)
    gx, gz = hx, hz
    if shape == SAME or shape == ZIG:
        dx, dz, gx, gz, cok = catch3(cx, cz, hx, hz, lens[0], lens[1], lens[2], side_d, side_g)
        phis[2] = ang(hx - gx, hz - gz) - angs[2]
    elif shape == HELD:
        g = g_value
        if g_mode == 1:
            g = ang(hx - cx, hz - cz)
        elif g_mode == 2:  # H of th: the end of the third arm
            h0x, h0z, acc = cx, cz, 0.0
            for k in range(3):
                acc += th[par_joints[k]] * par_sign[k]
                vx, vz = rot2(acc, links[k, 0], links[k, 1])
                h0x, h0z = h0x + vx, h0z + vz
            mx, mz_ = hx - h0x, hz - h0z
            if math.sqrt(mx * mx + mz_ * mz_) >= 1e-9:
                a_ = ang(mx, mz_)
                g = a_ + math.pi if math.cos(a_ - g_value) < 0 else a_
        phis[2] = g - angs[2]
        lx, lz = rot2(phis[2], links[2, 0], links[2, 1])
        gx, gz = hx - lx, hz - lz
        dx, dz, cok = two_link(cx, cz, gx, gz, lens[0], lens[1], side_d, px, pz)
    elif shape == SEMI:
        dx, dz, gx, gz, cok = semi_catch(th, par_joints, par_sign, links, angs, lens,
                                         cx, cz, hx, hz, phis)
        phis[2] = ang(hx - gx, hz - gz) - angs[2]
    else:  # two catching arms
        dx, dz, cok = two_link(cx, cz, gx, gz, lens[0], lens[1], side_d, px, pz)
    phis[0] = ang(dx - cx, dz - cz) - angs[0]
    phis[1] = ang(gx - dx, gz - dz) - angs[1]
    if not cok and code == 0:
        code = 3
    prev = 0.0
    for i in range(m):
        theta[par_joints[i]] = (phis[i] - prev) * par_sign[i]
        prev = phis[i]
    for k in range(held.shape[0]):
        theta[held[k]] = th[held[k]]
    pts[C, 0], pts[C, 1] = cx, cz
    pts[D, 0], pts[D, 1] = dx, dz
    pts[G, 0], pts[G, 1] = gx, gz
    pts[H, 0], pts[H, 1] = hx, hz
    return code, rho


@njit(cache=True)
def snap_batch(targets, thetas, shape, base, wrist, side_d, side_g, g_mode, g_value,
               y_base, pre_len, pre_u, pre_tj, tool, tail, ex, p, lateral, yaw_joint,
               yaw_sign, w1, w2, w1_joint, w2_joint, par_joints, par_sign, links, angs, lens,
               start, n_catch, held, theta_out, pts_out, code_out, rho_out):
    """:func:`snap_row` for every row (targets (N, 4, 4), per-row branch arrays (N,))."""
    phis = np.empty(par_joints.shape[0])
    for i in range(targets.shape[0]):
        code_out[i], rho_out[i] = snap_row(
            targets[i], thetas[i], shape, base[i], wrist[i], side_d[i], side_g[i], g_mode,
            g_value[i], y_base, pre_len, pre_u, pre_tj, tool, tail, ex, p, lateral,
            yaw_joint, yaw_sign, w1, w2, w1_joint, w2_joint, par_joints, par_sign, links,
            angs, lens, start, n_catch, held, theta_out[i], phis, pts_out[i])


@njit(cache=True)
def solve_batch(targets, refs, thetas, combos, groups, g_mode, g_value, has_q0,
                y_base, pre_len, pre_u, pre_tj, tool, tail, ex, p, lateral, yaw_joint,
                yaw_sign, w1, w2, w1_joint, w2_joint, par_joints, par_sign, links, angs, lens,
                start, n_catch, held, sign, offset, rotary, lo, hi,
                q_out, theta_out, pts_out, code_out, rho_out, pick_out, label_out):
    """Every branch combination (``combos`` (K, 5): shape, base, wrist, side of D, side of
    G) of every target, in groups (one per silhouette; group ``k`` is combos
    ``groups[k]:groups[k + 1]``). Per group: the combo that closes inside the limits and,
    with ``has_q0``, nearest ``refs`` (else the first): score = distance (or index in the
    group) + 1e12 unclosed + 1e6 outside the limits. Across groups the same with 1e12 for
    either failure. ``g_value`` (N,) feeds the HELD shape; ``label_out`` (N,): the
    silhouette as bits (see :func:`label_bits`)."""
    n, dof = refs.shape
    theta = np.empty(dof)
    q = np.empty(dof)
    pts = np.empty((4, 2))
    phis = np.empty(par_joints.shape[0])
    gq = np.empty(dof)
    gtheta = np.empty(dof)
    gpts = np.empty((4, 2))
    for i in range(n):
        best_all = np.inf
        for k in range(groups.shape[0] - 1):
            best = np.inf
            gcode, grho, gpick, ginside = 0, 0.0, 0, True
            for c in range(groups[k], groups[k + 1]):
                code, rho = snap_row(
                    targets[i], thetas[i], int(combos[c, 0]), combos[c, 1], combos[c, 2],
                    combos[c, 3], combos[c, 4], g_mode, g_value[i], y_base, pre_len, pre_u,
                    pre_tj, tool, tail, ex, p, lateral, yaw_joint, yaw_sign, w1, w2, w1_joint,
                    w2_joint, par_joints, par_sign, links, angs, lens, start, n_catch, held,
                    theta, phis, pts)
                inside = to_source_row(theta, refs[i], sign, offset, rotary, lo, hi, q)
                score = sq_distance(q, refs[i], rotary) if has_q0 else float(c - groups[k])
                score += (0.0 if code == 0 else 1e12) + (0.0 if inside else 1e6)
                if score < best:
                    best = score
                    copy_row(q, gq)
                    copy_row(theta, gtheta)
                    for r in range(4):
                        copy_row(pts[r], gpts[r])
                    gcode, grho, gpick, ginside = code, rho, c, inside
                if not has_q0 and code == 0 and inside:
                    break  # without q0 the first good branch wins
            good = gcode == 0 and ginside
            score = sq_distance(gq, refs[i], rotary) if has_q0 else float(k)
            score += 0.0 if good else 1e12
            if score < best_all:
                best_all = score
                copy_row(gq, q_out[i])
                copy_row(gtheta, theta_out[i])
                for r in range(4):
                    copy_row(gpts[r], pts_out[i, r])
                code_out[i] = gcode
                rho_out[i] = grho
                pick_out[i] = gpick
            if not has_q0 and good:
                break
        c = pick_out[i]
        label_out[i] = label_bits(pts_out[i], combos[c, 1], combos[c, 2])


@njit(cache=True)
def label_bits(pts, base, wrist):
    """The silhouette of a solution's points ``pts`` (4, 2) as bits: 8 front, 4 wrist+,
    2 D on the left of C -> H' (seen with the base's mirror), 1 G there."""
    dx, dz, _ = unit2(pts[H, 0] - pts[C, 0], pts[H, 1] - pts[C, 1], 1.0, 0.0)
    nx, nz = -dz * base, dx * base  # reaching back (over the yaw axis) mirrors the plane
    sd = (pts[D, 0] - pts[C, 0]) * nx + (pts[D, 1] - pts[C, 1]) * nz >= 0
    sg = (pts[G, 0] - pts[C, 0]) * nx + (pts[G, 1] - pts[C, 1]) * nz >= 0
    return 8 * (base > 0) + 4 * (wrist > 0) + 2 * sd + 1 * sg


@njit(cache=True)
def to_source_batch(thetas, refs, sign, offset, rotary, lo, hi, q_out):
    """:func:`to_source_row` for every row; returns nothing (``q_out`` (N, dof))."""
    for i in range(thetas.shape[0]):
        to_source_row(thetas[i], refs[i], sign, offset, rotary, lo, hi, q_out[i])


@njit(cache=True)
def quick_one(target, ref, combos, groups, g_mode, g_value, g_ref, has_q0, args, model,
              limits, keep, wr0, q, pts):
    """:func:`solve_batch` of one pose ``target`` (4, 4) (``ref`` (1, dof), its NVO values
    formed here; ``args``: :func:`.structure.kernel_args`) into ``q`` (1, dof) and ``pts``
    (1, 4, 2); ``g_ref``: the HELD angle is ``ref``'s G/H (the absolute in-plane angle of
    the third arm, :func:`.branches.g_angle`) instead of ``g_value`` (1,); with ``keep``
    (semi-automatic from ``q0`` = ``ref``) a closed solution whose silhouette differs from
    ``ref``'s (:func:`.semi_kernel.silhouette_changed`, wrist reference angle ``wr0``) is
    refused: ``q`` is ``ref``. Returns the verdict's
    measurement of ``q`` (:func:`r3kin.kernels.measure.measure_row`) — position error,
    orientation error, within ``limits`` — the failure code, rho, the label bits and
    whether ``keep`` refused the solution."""
    dof = ref.shape[1]
    code = np.empty(1, dtype=np.int64)
    rho = np.empty(1)
    bits = np.empty(1, dtype=np.int64)
    sign, offset = args[23], args[24]
    theta_ref = np.empty((1, dof))
    for j in range(dof):
        theta_ref[0, j] = ref[0, j] * sign[j] + offset[j]
    if g_ref:
        par_joints, par_sign, angs = args[15], args[16], args[18]
        acc = 0.0
        for k in range(3):
            acc += theta_ref[0, par_joints[k]] * par_sign[k]
        g_value = np.full(1, acc + angs[2])
    solve_batch(target.reshape((1, 4, 4)), ref, theta_ref, combos, groups, g_mode, g_value,
                has_q0, *args, q, np.empty((1, dof)), pts, code, rho,
                np.empty(1, dtype=np.int64), bits)  # type: ignore[call-arg]
    refused = False
    if keep and code[0] == 0:
        theta_q = np.empty((1, dof))
        for j in range(dof):
            theta_q[0, j] = q[0, j] * sign[j] + offset[j]
        bad = np.empty(1, dtype=np.bool_)
        silhouette_changed(theta_q, theta_ref, args[15], args[16], args[17], args[18],
                           args[19], args[20], args[13], wr0, bad)
        if bad[0]:
            refused = True
            for j in range(dof):
                q[0, j] = ref[0, j]
    pe, ae, within = measure_row(q, 0, target, model, limits, 0, np.empty((1, 4, 4)))
    return pe, ae, within, code[0], rho[0], bits[0], refused


@njit(cache=True)
def follow_steps(targets, qs, pe_out, ae_out, start, semi, hand, combos, groups, g_mode,
                 g_value, g_ref, args, model, limits, keep, wr0, ptol, rtol, rotary):
    """Steps ``start >= 1`` on of :func:`r3kin.ik.path.follow` (targets (N, 4, 4), joint
    values ``qs`` (N, dof), rows before ``start`` filled), each :func:`quick_one` from the
    path's guess (:func:`r3kin.kernels.path.predict`; ``hand`` (dof,) with ``semi``), its
    rotary joints continued from step ``k - 1`` (:func:`r3kin.kernels.path.keep_step`). A
    step is kept (``qs[k]``, its errors in ``pe_out`` / ``ae_out``) only when it closed,
    was not refused and its ``q`` meets the tolerances and the limits, continued too;
    returns the first step that is not (N when
    all are): that one is the per-step path's (failures, reasons, refusals)."""
    n, dof = qs.shape
    ref = np.empty((1, dof))
    q = np.empty((1, dof))
    pts = np.empty((1, 4, 2))
    cand = np.empty(dof)
    for k in range(start, n):
        predict(qs, k, semi, hand, ref[0])
        pe, ae, within, code, _rho, _bits, refused = quick_one(
            targets[k], ref, combos, groups, g_mode, g_value, g_ref, True, args, model,
            limits, keep, wr0, q, pts)
        clean = code == 0 and not refused and pe <= ptol and ae <= rtol and within
        if not keep_step(clean, q[0], qs, k, pe, ae, rotary, limits, cand, pe_out, ae_out):
            return k
    return n
