"""Rigid-body helpers for calibration: SO(3) exp/log, quaternions, Kabsch, hand-eye start.

Pure numpy, no I/O. Every function broadcasts over leading batch axes where it says so.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..rotation import Array, quaternion, quaternion_matrix, r3_unchecked


def exp_so3(w: ArrayLike) -> Array:
    """Rotation matrices ``(..., 3, 3)`` of rotation vectors ``w`` ``(..., 3)`` (rad)."""
    v = np.asarray(w, dtype=float)
    angle = np.linalg.norm(v, axis=-1)
    safe = np.where(angle > 0.0, angle, 1.0)
    axis = np.where((angle > 0.0)[..., None], v / safe[..., None], [0.0, 0.0, 1.0])
    return r3_unchecked(axis, angle)


#: Unit quaternions ``(..., 4)`` (w, x, y, z), ``w >= 0``, of rotations ``(..., 3, 3)``.
quat_from_matrix = quaternion


def matrix_from_quat(quat: ArrayLike) -> Array:
    """Rotation matrices ``(..., 3, 3)`` of quaternions (w, x, y, z) ``(..., 4)`` (normalised
    here; the caller checks that they were close to unit)."""
    q = np.asarray(quat, dtype=float)
    return quaternion_matrix(q / np.linalg.norm(q, axis=-1, keepdims=True))


def log_so3(rot: ArrayLike) -> Array:
    """Rotation vectors ``(..., 3)`` (rad, angle in [0, pi]) of rotations ``(..., 3, 3)``."""
    q = quat_from_matrix(rot)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    # angle / s -> 2 for small angles (s ~ angle / 2): exact limit, no 0/0.
    factor = np.where(s > 1e-300, angle / np.where(s > 1e-300, s, 1.0), 2.0)
    return v * factor[..., None]


def pose(rot: ArrayLike, pos: ArrayLike) -> Array:
    """Homogeneous ``(..., 4, 4)`` from rotations ``(..., 3, 3)`` and positions ``(..., 3)``."""
    r = np.asarray(rot, dtype=float)
    p = np.asarray(pos, dtype=float)
    out = np.zeros((*r.shape[:-2], 4, 4))
    out[..., :3, :3] = r
    out[..., :3, 3] = p
    out[..., 3, 3] = 1.0
    return out


def kabsch(a: ArrayLike, b: ArrayLike) -> Array:
    """Rotation ``R`` (3, 3) minimising ``sum |R a_i - b_i|^2`` for vectors ``(K, 3)``."""
    h = np.asarray(a, dtype=float).T @ np.asarray(b, dtype=float)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    return np.asarray(vt.T @ np.diag([1.0, 1.0, d]) @ u.T, dtype=float)


def nearest_rotation(m: ArrayLike) -> Array:
    """The rotation closest (Frobenius) to ``m`` (3, 3)."""
    u, _, vt = np.linalg.svd(np.asarray(m, dtype=float))
    r = u @ vt
    if np.linalg.det(r) < 0:
        u[:, -1] *= -1
        r = u @ vt
    return np.asarray(r, dtype=float)


def base_tool_start(model: ArrayLike, measured: ArrayLike) -> tuple[Array, Array]:
    """Closed-form start for ``measured_i ~ B @ model_i @ T`` (poses ``(K, 4, 4)``).

    The base rotation aligns the rotation vectors of relative motions (Kabsch on
    ``log(M_i M_j^T)`` against ``log(A_i A_j^T)``), the tool rotation is the mean of
    ``A_i^T B^T M_i``, and the two translations solve a linear least-squares problem.
    Returns ``(B, T)``, each (4, 4).
    """
    a = np.asarray(model, dtype=float)
    m = np.asarray(measured, dtype=float)
    ra, rm = a[:, :3, :3], m[:, :3, :3]
    k = len(a)
    i = np.arange(k)
    j = np.roll(i, max(1, k // 2))
    va = log_so3(ra[i] @ np.swapaxes(ra[j], -1, -2))
    vm = log_so3(rm[i] @ np.swapaxes(rm[j], -1, -2))
    keep = (np.linalg.norm(va, axis=-1) < 3.0) & (np.linalg.norm(vm, axis=-1) < 3.0)
    rb = kabsch(va[keep], vm[keep]) if np.count_nonzero(keep) >= 3 else np.eye(3)
    rt = nearest_rotation(np.sum(np.swapaxes(ra, -1, -2) @ rb.T @ rm, axis=0))
    # p_m = Rb p_a + Rb Ra t + pb  ->  [Rb Ra, I] [t; pb] = p_m - Rb p_a
    lhs = np.concatenate([rb @ ra, np.broadcast_to(np.eye(3), (k, 3, 3))], axis=-1)
    rhs = m[:, :3, 3] - a[:, :3, 3] @ rb.T
    sol = np.linalg.lstsq(lhs.reshape(3 * k, 6), rhs.reshape(3 * k), rcond=None)[0]
    return pose(rb, sol[3:]), pose(rt, sol[:3])
