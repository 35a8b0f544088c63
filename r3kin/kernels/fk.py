"""Forward kinematics and the world-frame Jacobian of a chain: one pass over the rows.

The chain is one array ``model`` (n + 4, 10) (built by :func:`r3kin.chain.compile_chain`;
one array because every array argument costs ~0.2 us of dispatch):

* rows ``k < n``: home direction ``u`` (3), home length (m), the row-driven joint map
  ``rot_mul, rot_off, tel_mul, tel_off``, and the driving joints ``rot_drv, tel_drv``
  (-1: none): the row's angle is ``rot_mul * q[rot_drv] + rot_off`` (rad), its stroke
  ``tel_mul * q[tel_drv] + tel_off`` (m). A sign or offset of a converted joint and a
  coupled (mimic) row are the same three numbers.
* row ``n``: point A (columns 0-2) and the number of joints ``dof`` (column 3); rows
  ``n + 1 .. n + 3``: the TCP's home rotation.

Product form (docs/conventions.md, "Kinematics"): ``d_k = R_{k-1} u_k``,
``P_k = P_{k-1} + L_k(q) d_k``, ``R_k = R_{k-1} R3(u_k, theta_k)``. The Jacobian column of
joint ``j`` sums, over the rows ``j`` drives, ``mul * [d_k x (P_n - P_{k-1}); d_k]`` (rotary)
and ``mul * [d_k; 0]`` (telescope); ``d x (P_n - P) = d x P_n + P x d`` lets one pass
accumulate it before ``P_n`` is known.

Every kernel takes *source* joint values ``q`` (M, dof), a flat batch; one row is N = 1.
"""

from __future__ import annotations

import numba
import numpy as np

from ._jit import kernel
from .rotation import turn
from .trig import cos_sin


@kernel(inline=("batch", "batch_parallel", "tcp_one"), nrt=False)  # (allocates nothing)
def chain_pass(q: np.ndarray, i: int, model: np.ndarray, o: int, pose: np.ndarray,
               jac: np.ndarray, pts: np.ndarray, rots: np.ndarray, dirs: np.ndarray,
               start: int) -> None:
    """Configuration ``q[i]`` of ``q`` (M, dof) into entry ``o`` of each wanted output.

    pose (M, 4, 4) TCP pose | jac (M, 6, dof) Jacobian in source values | pts (M, n + 1, 3)
    kink points | rots (M, n + 1, 3, 3) cumulative rotations (index 0: I) | dirs (M, n, 3)
    the row directions ``d_k``. An output not wanted is passed with shape (1, 0, ...).
    Entries are addressed by index, never by views (a view costs a reference count).

    ``start``: the first row worked out (0: all). With ``start = k > 0`` the pass resumes
    from ``pts[o, k]`` and ``rots[o, k]`` as a previous pass left them (both wanted, the
    Jacobian not): that pass's joints driving rows ``< k`` must equal ``q[i]``'s, and the
    outputs are then bit for bit those of a whole pass.
    """
    n = model.shape[0] - 4
    want_pose = pose.shape[1] > 0
    want_jac = jac.shape[1] > 0
    want_pts = pts.shape[1] > 0
    want_rots = rots.shape[1] > 0
    want_dirs = dirs.shape[1] > 0
    if start > 0:
        r = (rots[o, start, 0, 0], rots[o, start, 0, 1], rots[o, start, 0, 2],
             rots[o, start, 1, 0], rots[o, start, 1, 1], rots[o, start, 1, 2],
             rots[o, start, 2, 0], rots[o, start, 2, 1], rots[o, start, 2, 2])
        px, py, pz = pts[o, start, 0], pts[o, start, 1], pts[o, start, 2]
    else:
        r = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
        px, py, pz = model[n, 0], model[n, 1], model[n, 2]
        if want_pts:
            pts[o, 0, 0], pts[o, 0, 1], pts[o, 0, 2] = px, py, pz
        if want_rots:
            for a in range(9):
                rots[o, 0, a // 3, a % 3] = r[a]
    if want_jac:
        for a in range(6):
            for j in range(jac.shape[2]):
                jac[o, a, j] = 0.0
    for k in range(start, n):
        ux, uy, uz = model[k, 0], model[k, 1], model[k, 2]
        dx = r[0] * ux + r[1] * uy + r[2] * uz
        dy = r[3] * ux + r[4] * uy + r[5] * uz
        dz = r[6] * ux + r[7] * uy + r[8] * uz
        if want_dirs:
            dirs[o, k, 0], dirs[o, k, 1], dirs[o, k, 2] = dx, dy, dz
        length = model[k, 3]
        tj = int(model[k, 9])
        if tj >= 0:
            tm = model[k, 6]
            length += tm * q[i, tj] + model[k, 7]
            if want_jac:
                jac[o, 0, tj] += tm * dx
                jac[o, 1, tj] += tm * dy
                jac[o, 2, tj] += tm * dz
        rj = int(model[k, 8])
        if rj >= 0 and want_jac:
            rm = model[k, 4]
            jac[o, 0, rj] += rm * (py * dz - pz * dy)  # P_{k-1} x d; d x P_n added below
            jac[o, 1, rj] += rm * (pz * dx - px * dz)
            jac[o, 2, rj] += rm * (px * dy - py * dx)
            jac[o, 3, rj] += rm * dx
            jac[o, 4, rj] += rm * dy
            jac[o, 5, rj] += rm * dz
        px += length * dx
        py += length * dy
        pz += length * dz
        if rj >= 0:
            th = model[k, 4] * q[i, rj] + model[k, 5]
            c, s = cos_sin(th)
            r = turn(r, ux, uy, uz, c, s)
        if want_pts:
            pts[o, k + 1, 0], pts[o, k + 1, 1], pts[o, k + 1, 2] = px, py, pz
        if want_rots:
            for a in range(9):
                rots[o, k + 1, a // 3, a % 3] = r[a]
    if want_jac:
        for j in range(jac.shape[2]):
            wx, wy, wz = jac[o, 3, j], jac[o, 4, j], jac[o, 5, j]
            jac[o, 0, j] += wy * pz - wz * py
            jac[o, 1, j] += wz * px - wx * pz
            jac[o, 2, j] += wx * py - wy * px
    if want_pose:
        for a in range(3):
            for b in range(3):
                pose[o, a, b] = (r[3 * a] * model[n + 1, b] + r[3 * a + 1] * model[n + 2, b]
                                 + r[3 * a + 2] * model[n + 3, b])
        pose[o, 0, 3], pose[o, 1, 3], pose[o, 2, 3] = px, py, pz
        pose[o, 3, 0] = 0.0
        pose[o, 3, 1] = 0.0
        pose[o, 3, 2] = 0.0
        pose[o, 3, 3] = 1.0


@kernel
def first_rows(model: np.ndarray, dof: int) -> np.ndarray:
    """Per joint (dof,), the first row of ``model`` it drives (the row count when none): a
    pass resumed there (:func:`chain_pass`'s ``start``) redoes every row the joint moves."""
    n = model.shape[0] - 4
    out = np.full(dof, n, dtype=np.int64)
    for k in range(n - 1, -1, -1):
        for c in (8, 9):
            j = int(model[k, c])
            if j >= 0:
                out[j] = k
    return out


@kernel(inline=True)
def unwanted(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Empty views of the 3-d array ``a``, to pass as the 3-d and 4-d outputs of
    :func:`chain_pass` not wanted: nothing is allocated, and every caller passes the same
    types (one compiled specialisation of the pass)."""
    return a[:, :0, :0], a[:, :0, None, :0]


@kernel(inline=True)
def not_finite(q: np.ndarray, i: int) -> int:
    """1 if ``q[i]`` holds a NaN or an infinity, else 0 (``x * 0`` is 0 for every finite
    ``x``, NaN otherwise: one multiply-add per value, no branch)."""
    s = 0.0
    for j in range(q.shape[1]):
        s += q[i, j] * 0.0
    return 0 if s == 0.0 else 1


@kernel
def batch(q: np.ndarray, model: np.ndarray, pose: np.ndarray, jac: np.ndarray,
          pts: np.ndarray, rots: np.ndarray, dirs: np.ndarray) -> int:
    """:func:`chain_pass` over the rows of ``q`` (M, dof), one thread; outputs (M, ...), or
    (1, 0, ...) for those not wanted. Returns the number of
    configurations with a NaN or infinite value (their outputs are meaningless)."""
    bad = 0
    for i in range(q.shape[0]):
        bad += not_finite(q, i)
        chain_pass(q, i, model, i, pose, jac, pts, rots, dirs, 0)
    return bad


@kernel(parallel=True)
def batch_parallel(q: np.ndarray, model: np.ndarray, pose: np.ndarray, jac: np.ndarray,
                   pts: np.ndarray, rots: np.ndarray, dirs: np.ndarray) -> int:
    """:func:`batch` with the configurations spread over numba's threads."""
    bad = 0
    for p in numba.prange(q.shape[0]):
        i = np.int64(p)  # (prange's index is unsigned; chain_pass takes one signature)
        bad += not_finite(q, i)
        chain_pass(q, i, model, i, pose, jac, pts, rots, dirs, 0)
    return bad


@kernel
def tcp(q: np.ndarray, model: np.ndarray, pose: np.ndarray) -> int:
    """:func:`batch` for the TCP pose only, with three arguments (the N = 1 path of
    ``Robot.fk``: dispatch costs per argument)."""
    pts = np.empty((1, 0, 3))
    return batch(q, model, pose, np.empty((1, 0, 0)), pts, np.empty((1, 0, 3, 3)), pts)


@kernel(nrt=False)
def tcp_one(q: np.ndarray, model: np.ndarray, pose: np.ndarray) -> int:
    """The TCP pose of one configuration ``q`` (dof,) (any strides) into ``pose`` (4, 4),
    its checks first (``Robot.fk``'s single-call path): returns 1 when ``q`` has not
    ``dof`` entries, 2 when one is NaN or infinite — ``pose`` is then not written — else
    0. The pass is :func:`chain_pass` on ``q`` viewed as a batch of one. Nothing is
    allocated (the outputs not wanted are empty views of ``pose``), hence no
    reference-counted runtime: its array arguments cost least to pass."""
    n = model.shape[0] - 4
    if q.shape[0] != int(model[n, 3]):
        return 1
    q2 = q[None, :]
    if not_finite(q2, 0):
        return 2
    none3 = pose[None, :0, :]  # the outputs not wanted: empty views of ``pose``
    chain_pass(q2, 0, model, 0, pose[None, :, :], none3, none3, pose[None, :0, None, :], none3,
               0)
    return 0


@kernel(nrt=False)
def tcp_one_limited(q: np.ndarray, model: np.ndarray, lim: np.ndarray, pose: np.ndarray
                    ) -> int:
    """:func:`tcp_one` with ``q`` checked against ``lim`` (dof, 2) first: 3 when a value is
    outside (or NaN), 1 for the wrong size. Calls the compiled :func:`tcp_one` (not a
    second copy of the pass: this kernel compiles in a fraction of a second)."""
    if q.shape[0] != lim.shape[0]:
        return 1
    for j in range(lim.shape[0]):
        if not (lim[j, 0] <= q[j] <= lim[j, 1]):
            return 3
    return tcp_one(q, model, pose)
