"""The IK verdict's measurement and the target check, compiled: one call per request.

:func:`measure` is the FK-measured error of configurations against their targets plus the
joint-limit test (the verdict of :mod:`r3kin.ik.verdict`); :func:`pose_ok` is the validity
check of one target pose (:func:`poses_ok` of a batch). One target and a batch run the same
loop, so their numbers agree bit for bit. FK is :func:`r3kin.kernels.fk.chain_pass` (not
written again here).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel
from .fk import chain_pass, unwanted


@kernel
def measure_row(q: np.ndarray, i: int, t: np.ndarray, model: np.ndarray, limits: np.ndarray,
                mode: int, pose: np.ndarray) -> tuple[float, float, bool]:
    """Position error (m), orientation error (rad: the angle of ``R(q)^T R_target`` for
    ``mode`` 0, pose; 0 for 1, position; the yaw between the projected TCP x axes for 2,
    position+yaw) and the limit test (``limits`` (dof, 2)) of ``q[i]`` against ``t``
    (4, 4); ``pose`` (1, 4, 4) is scratch."""
    none, none4 = unwanted(pose)
    chain_pass(q, i, model, 0, pose, np.empty((1, 0, 0)), none, none4, none, 0)
    p = pose[0]
    dx = p[0, 3] - t[0, 3]
    dy = p[1, 3] - t[1, 3]
    dz = p[2, 3] - t[2, 3]
    pos = math.sqrt(dx * dx + dy * dy + dz * dz)
    if mode == 0:
        # M = R(q)^T R_target; angle = atan2(|vee(M - M^T)| / 2, (tr M - 1) / 2)
        m00 = p[0, 0] * t[0, 0] + p[1, 0] * t[1, 0] + p[2, 0] * t[2, 0]
        m11 = p[0, 1] * t[0, 1] + p[1, 1] * t[1, 1] + p[2, 1] * t[2, 1]
        m22 = p[0, 2] * t[0, 2] + p[1, 2] * t[1, 2] + p[2, 2] * t[2, 2]
        m01 = p[0, 0] * t[0, 1] + p[1, 0] * t[1, 1] + p[2, 0] * t[2, 1]
        m10 = p[0, 1] * t[0, 0] + p[1, 1] * t[1, 0] + p[2, 1] * t[2, 0]
        m02 = p[0, 0] * t[0, 2] + p[1, 0] * t[1, 2] + p[2, 0] * t[2, 2]
        m20 = p[0, 2] * t[0, 0] + p[1, 2] * t[1, 0] + p[2, 2] * t[2, 0]
        m12 = p[0, 1] * t[0, 2] + p[1, 1] * t[1, 2] + p[2, 1] * t[2, 2]
        m21 = p[0, 2] * t[0, 1] + p[1, 2] * t[1, 1] + p[2, 2] * t[2, 1]
        wx, wy, wz = m21 - m12, m02 - m20, m10 - m01
        rot = math.atan2(0.5 * math.sqrt(wx * wx + wy * wy + wz * wz),
                         0.5 * (m00 + m11 + m22 - 1.0))
    elif mode == 2:
        ax, ay, bx, by = p[0, 0], p[1, 0], t[0, 0], t[1, 0]
        rot = abs(math.atan2(ax * by - ay * bx, ax * bx + ay * by))
    else:
        rot = 0.0
    inside = True
    for j in range(q.shape[1]):
        if not (limits[j, 0] <= q[i, j] <= limits[j, 1]):
            inside = False
            break
    return pos, rot, inside


@kernel(inline=True)
def finite_rows(q: np.ndarray) -> int:
    """The number of rows of ``q`` (M, dof) holding a NaN or an infinity."""
    bad = 0
    for a in range(q.shape[0]):
        for b in range(q.shape[1]):
            if not np.isfinite(q[a, b]):
                bad += 1
                break
    return bad


@kernel
def measure(q: np.ndarray, targets: np.ndarray, model: np.ndarray, limits: np.ndarray,
            mode: int, out: np.ndarray) -> int:
    """:func:`measure_row` of every row of ``q`` (M, dof) against ``targets`` (M, 4, 4)
    into ``out`` (M, 3): position error, orientation error, 1.0 within the limits else 0.0.

    Returns the number of rows of ``q`` holding a NaN or an infinity; when it is not 0 the
    outputs are not written (the caller measures those rows its own way).
    """
    bad = finite_rows(q)
    if bad:
        return bad
    pose = np.empty((1, 4, 4))
    for i in range(q.shape[0]):
        p, a, inside = measure_row(q, i, targets[i], model, limits, mode, pose)
        out[i, 0], out[i, 1], out[i, 2] = p, a, 1.0 if inside else 0.0
    return 0


@kernel
def measure_one(q: np.ndarray, t: np.ndarray, model: np.ndarray, limits: np.ndarray,
                mode: int) -> tuple[float, float, bool, bool]:
    """:func:`measure` of one ``q`` (dof,) against ``t`` (4, 4), without output arrays:
    ``(position error, orientation error, within limits, finite)`` (the first three
    meaningless when not finite)."""
    q2 = np.empty((1, q.shape[0]))  # a C row whatever q's strides (one compiled FK pass)
    for j in range(q.shape[0]):
        q2[0, j] = q[j]
    if finite_rows(q2):
        return 0.0, 0.0, False, False
    p, a, inside = measure_row(q2, 0, t, model, limits, mode, np.empty((1, 4, 4)))
    return p, a, inside, True


@kernel
def pose_ok(t: np.ndarray, max_coordinate: float) -> bool:
    """Whether one target ``t`` (4, 4) is a valid pose: finite entries within
    ``+-max_coordinate``, last row ``[0, 0, 0, 1]`` within 1e-12, rotation orthonormal and
    of determinant +1 within 1e-6 (False: the caller's checks name what is wrong)."""
    for a in range(4):
        for b in range(4):
            v = t[a, b]
            if not np.isfinite(v) or abs(v) > max_coordinate:
                return False
    if max(abs(t[3, 0]), abs(t[3, 1]), abs(t[3, 2]), abs(t[3, 3] - 1.0)) > 1e-12:
        return False
    for m in range(3):
        for n in range(m, 3):
            dot = t[0, m] * t[0, n] + t[1, m] * t[1, n] + t[2, m] * t[2, n]
            if abs(dot - (1.0 if m == n else 0.0)) > 1e-6:
                return False
    det = (t[0, 0] * (t[1, 1] * t[2, 2] - t[1, 2] * t[2, 1])
           - t[0, 1] * (t[1, 0] * t[2, 2] - t[1, 2] * t[2, 0])
           + t[0, 2] * (t[1, 0] * t[2, 1] - t[1, 1] * t[2, 0]))
    return abs(det - 1.0) <= 1e-6


@kernel
def poses_ok(t: np.ndarray, max_coordinate: float) -> bool:
    """Whether every target ``t[i]`` of ``t`` (N, 4, 4) is a valid pose (:func:`pose_ok`)."""
    for i in range(t.shape[0]):
        if not pose_ok(t[i], max_coordinate):
            return False
    return True
