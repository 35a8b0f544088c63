"""Forward kinematics and the world-frame Jacobian of a chain: one pass over the rows.

The chain is three arrays (built by :func:`r3kin.chain.compile_chain`):

* ``rows`` (n, 8): home direction ``u`` (3), home length (m), and the row-driven joint map
  ``rot_mul, rot_off, tel_mul, tel_off``: the row's angle is ``rot_mul * q[drv[k, 0]] +
  rot_off`` (rad), its stroke ``tel_mul * q[drv[k, 1]] + tel_off`` (m). A sign or offset of
  a converted joint and a coupled (mimic) row are the same three numbers.
* ``drv`` (n, 2) int: the joint driving the row's rotation / stroke, -1 for none.
* ``ext`` (4, 3): point A (row 0) and the TCP's home rotation (rows 1-3).

Product form (docs/conventions.md, "Kinematics"): ``d_k = R_{k-1} u_k``,
``P_k = P_{k-1} + L_k(q) d_k``, ``R_k = R_{k-1} R3(u_k, theta_k)``. The Jacobian column of
joint ``j`` sums, over the rows ``j`` drives, ``mul * [d_k x (P_n - P_{k-1}); d_k]`` (rotary)
and ``mul * [d_k; 0]`` (telescope); ``d x (P_n - P) = d x P_n + P x d`` lets one pass
accumulate it before ``P_n`` is known.

Every kernel takes *source* joint values ``q`` (M, dof), a flat batch; one row is N = 1.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._jit import kernel
from .rotation import turn


@kernel
def chain_pass(q: np.ndarray, rows: np.ndarray, drv: np.ndarray, ext: np.ndarray,
               pose: np.ndarray, jac: np.ndarray, pts: np.ndarray, rots: np.ndarray,
               dirs: np.ndarray) -> None:
    """One configuration ``q`` (dof,): the outputs with a nonzero first axis are written.

    pose (4, 4) TCP pose | jac (6, dof) Jacobian in source values | pts (n + 1, 3) kink
    points | rots (n + 1, 3, 3) cumulative rotations (index 0: I) | dirs (n, 3) ``d_k``.
    """
    n = rows.shape[0]
    want_jac = jac.shape[0] > 0
    want_pts = pts.shape[0] > 0
    want_rots = rots.shape[0] > 0
    want_dirs = dirs.shape[0] > 0
    r = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    px, py, pz = ext[0, 0], ext[0, 1], ext[0, 2]
    if want_jac:
        jac[:, :] = 0.0
    if want_pts:
        pts[0, 0], pts[0, 1], pts[0, 2] = px, py, pz
    if want_rots:
        for a in range(9):
            rots[0, a // 3, a % 3] = r[a]
    for k in range(n):
        ux, uy, uz = rows[k, 0], rows[k, 1], rows[k, 2]
        dx = r[0] * ux + r[1] * uy + r[2] * uz
        dy = r[3] * ux + r[4] * uy + r[5] * uz
        dz = r[6] * ux + r[7] * uy + r[8] * uz
        if want_dirs:
            dirs[k, 0], dirs[k, 1], dirs[k, 2] = dx, dy, dz
        length = rows[k, 3]
        tj = drv[k, 1]
        if tj >= 0:
            tm = rows[k, 6]
            length += tm * q[tj] + rows[k, 7]
            if want_jac:
                jac[0, tj] += tm * dx
                jac[1, tj] += tm * dy
                jac[2, tj] += tm * dz
        rj = drv[k, 0]
        if rj >= 0 and want_jac:
            rm = rows[k, 4]
            jac[0, rj] += rm * (py * dz - pz * dy)  # P_{k-1} x d; d x P_n added below
            jac[1, rj] += rm * (pz * dx - px * dz)
            jac[2, rj] += rm * (px * dy - py * dx)
            jac[3, rj] += rm * dx
            jac[4, rj] += rm * dy
            jac[5, rj] += rm * dz
        if length != 0.0:
            px += length * dx
            py += length * dy
            pz += length * dz
        if rj >= 0:
            th = rows[k, 4] * q[rj] + rows[k, 5]
            r = turn(r, ux, uy, uz, math.cos(th), math.sin(th))
        if want_pts:
            pts[k + 1, 0], pts[k + 1, 1], pts[k + 1, 2] = px, py, pz
        if want_rots:
            for a in range(9):
                rots[k + 1, a // 3, a % 3] = r[a]
    if want_jac:
        for j in range(jac.shape[1]):
            wx, wy, wz = jac[3, j], jac[4, j], jac[5, j]
            jac[0, j] += wy * pz - wz * py
            jac[1, j] += wz * px - wx * pz
            jac[2, j] += wx * py - wy * px
    if pose.shape[0] > 0:
        for i in range(3):
            for j in range(3):
                pose[i, j] = (r[3 * i] * ext[1, j] + r[3 * i + 1] * ext[2, j]
                              + r[3 * i + 2] * ext[3, j])
        pose[0, 3], pose[1, 3], pose[2, 3] = px, py, pz
        pose[3, 0] = 0.0
        pose[3, 1] = 0.0
        pose[3, 2] = 0.0
        pose[3, 3] = 1.0


@kernel
def batch(q: np.ndarray, rows: np.ndarray, drv: np.ndarray, ext: np.ndarray,
          pose: np.ndarray, jac: np.ndarray, pts: np.ndarray, rots: np.ndarray,
          dirs: np.ndarray) -> None:
    """:func:`chain_pass` over the rows of ``q`` (M, dof), one thread; outputs (M, ...), or
    (1, 0, ...) for those not wanted (every row sees the empty one)."""
    for i in range(q.shape[0]):
        chain_pass(q[i], rows, drv, ext, pose[min(i, pose.shape[0] - 1)],
                   jac[min(i, jac.shape[0] - 1)], pts[min(i, pts.shape[0] - 1)],
                   rots[min(i, rots.shape[0] - 1)], dirs[min(i, dirs.shape[0] - 1)])


@kernel(parallel=True)
def batch_parallel(q: np.ndarray, rows: np.ndarray, drv: np.ndarray, ext: np.ndarray,
                   pose: np.ndarray, jac: np.ndarray, pts: np.ndarray, rots: np.ndarray,
                   dirs: np.ndarray) -> None:
    """:func:`batch` with the configurations spread over numba's threads."""
    for p in numba.prange(q.shape[0]):
        i = np.int64(p)  # (prange's index is unsigned: keep min() in integers)
        chain_pass(q[i], rows, drv, ext, pose[min(i, pose.shape[0] - 1)],
                   jac[min(i, jac.shape[0] - 1)], pts[min(i, pts.shape[0] - 1)],
                   rots[min(i, rots.shape[0] - 1)], dirs[min(i, dirs.shape[0] - 1)])
