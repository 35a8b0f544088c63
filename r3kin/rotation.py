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
