"""The paper's R3 rotation matrix (Rodrigues' formula) and small rotation helpers.

No I/O. Every function broadcasts over leading batch axes; the arithmetic of R3 and of
its inverse is the compiled :mod:`r3kin.kernels.rotation` (written once).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: How far an axis given to :func:`r3` may be from unit length before it is refused.
UNIT_TOLERANCE = 1e-9


def skew(v: ArrayLike) -> Array:
    """Cross-product matrix ``[v]x`` of ``v`` with shape ``(..., 3)`` -> ``(..., 3, 3)``."""
    v = np.asarray(v, dtype=float)
    out = np.zeros((*v.shape[:-1], 3, 3))
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    out[..., 0, 1], out[..., 0, 2] = -z, y
    out[..., 1, 0], out[..., 1, 2] = z, -x
    out[..., 2, 0], out[..., 2, 1] = -y, x
    return out


def r3(axis: ArrayLike, angle: ArrayLike) -> Array:
    """The R3 rotation matrix about a unit ``axis`` by ``angle`` (rad), right-handed.

    ``R3(u, a) = cos a * I + sin a * [u]x + (1 - cos a) * u u^T`` — the matrix of the paper's
    section "R3 Rotation Matrix", written element by element there.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Unit rotation axis in the CCR.
    angle : array_like, shape (...)
        Rotation angle in radians; broadcasts against ``axis[..., 0]``.

    Returns
    -------
    ndarray, shape (..., 3, 3)
    """
    u = np.asarray(axis, dtype=float)
    a = np.asarray(angle, dtype=float)
    if u.shape[-1:] != (3,):
        raise ValueError(f"Expected `axis` to have shape (..., 3), got {u.shape}")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(a))):
        raise ValueError("Expected finite `axis` and `angle`, got NaN or inf")
    norm = np.linalg.norm(u, axis=-1)
    if np.any(np.abs(norm - 1.0) > UNIT_TOLERANCE):
        worst = float(norm.flat[np.argmax(np.abs(norm - 1))])
        raise ValueError(f"Expected `axis` to be a unit vector, got norm {worst!r}")
    return r3_unchecked(u, a)


def r3_unchecked(u: Array, a: Array) -> Array:
    """:func:`r3` without argument checks, for callers that validated once up front (the
    arithmetic is :func:`r3kin.kernels.rotation.r3`, the package's one Rodrigues)."""
    from . import kernels

    u = np.asarray(u, dtype=float)
    a = np.asarray(a, dtype=float)
    shape = np.broadcast_shapes(u.shape[:-1], a.shape)
    ub = np.ascontiguousarray(np.broadcast_to(u, (*shape, 3)).reshape(-1, 3))
    ab = np.ascontiguousarray(np.broadcast_to(a, shape).reshape(-1))
    out = np.empty((ab.shape[0], 3, 3))
    kernels.r3_batch(ub, ab, out)
    return out.reshape(*shape, 3, 3)


def rotation_log(rot: ArrayLike) -> tuple[Array, Array]:
    """Rotation vectors ``(..., 3)`` (axis * angle, rad) and angles ``(...)`` in [0, pi] of
    rotation matrices ``(..., 3, 3)``: :func:`r3kin.kernels.rotation.log`, accurate near 0
    (``atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2)``, where ``arccos`` of the trace would lose
    half the digits) and near pi (the axis from the symmetric part)."""
    from . import kernels

    r = np.asarray(rot, dtype=float)
    shape = r.shape[:-2]
    flat = np.ascontiguousarray(r.reshape(-1, 3, 3))
    w = np.empty((flat.shape[0], 3))
    ang = np.empty(flat.shape[0])
    kernels.log_batch(flat, w, ang)
    return w.reshape(*shape, 3), ang.reshape(shape)


def rotation_angle(rot: ArrayLike) -> Array:
    """Angle (rad, in [0, pi]) of rotation matrices ``(..., 3, 3)`` (:func:`rotation_log`)."""
    return rotation_log(rot)[1]


def rotation_distance(r1: ArrayLike, r2: ArrayLike) -> Array:
    """Geodesic distance (rad) between rotation matrices: the angle of ``R1^T R2``."""
    a = np.asarray(r1, dtype=float)
    b = np.asarray(r2, dtype=float)
    return rotation_angle(np.swapaxes(a, -1, -2) @ b)


def is_rotation(rot: ArrayLike, tol: float = 1e-9) -> bool:
    """True when ``rot`` (3, 3) is orthonormal with determinant +1 within ``tol``."""
    r = np.asarray(rot, dtype=float)
    if r.shape != (3, 3) or not np.all(np.isfinite(r)):
        return False
    return bool(
        np.max(np.abs(r.T @ r - np.eye(3))) <= tol and abs(np.linalg.det(r) - 1.0) <= tol
    )


def quaternion(rot: ArrayLike) -> Array:
    """Unit quaternions ``(..., 4)`` ``(w, x, y, z)``, ``w >= 0``, of rotations ``(..., 3, 3)``
    (Shepperd's method: from the largest of ``1 + tr``, ``1 + r_ii - r_jj - r_kk``, accurate
    for every angle)."""
    r = np.asarray(rot, dtype=float)
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    tr = m00 + m11 + m22
    k = np.argmax(np.stack([tr, m00, m11, m22], axis=-1), axis=-1)[..., None]
    a21, a02, a10 = (r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0],
                     r[..., 1, 0] - r[..., 0, 1])
    b01, b02, b12 = (r[..., 0, 1] + r[..., 1, 0], r[..., 0, 2] + r[..., 2, 0],
                     r[..., 1, 2] + r[..., 2, 1])
    with np.errstate(invalid="ignore", divide="ignore"):  # the branches not taken
        s0 = np.sqrt(np.maximum(1.0 + tr, 0.0)) * 2.0
        s1 = np.sqrt(np.maximum(1.0 + m00 - m11 - m22, 0.0)) * 2.0
        s2 = np.sqrt(np.maximum(1.0 + m11 - m00 - m22, 0.0)) * 2.0
        s3 = np.sqrt(np.maximum(1.0 + m22 - m00 - m11, 0.0)) * 2.0
        q = np.where(k == 0, np.stack([0.25 * s0, a21 / s0, a02 / s0, a10 / s0], -1),
                     np.where(k == 1, np.stack([a21 / s1, 0.25 * s1, b01 / s1, b02 / s1], -1),
                              np.where(k == 2,
                                       np.stack([a02 / s2, b01 / s2, 0.25 * s2, b12 / s2], -1),
                                       np.stack([a10 / s3, b02 / s3, b12 / s3, 0.25 * s3], -1))))
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)


def quaternion_matrix(q: Array) -> Array:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions ``(..., 4)`` ``(w, x, y, z)``."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty((*q.shape[:-1], 3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - w * z)
    out[..., 0, 2] = 2 * (x * z + w * y)
    out[..., 1, 0] = 2 * (x * y + w * z)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - w * x)
    out[..., 2, 0] = 2 * (x * z - w * y)
    out[..., 2, 1] = 2 * (y * z + w * x)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out
