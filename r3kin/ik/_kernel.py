"""What the IK strategies share on top of the compiled kernels: the rotation log of a batch,
pose + Jacobian of one configuration as Python lists, and a Gauss-Newton polish.

The arithmetic is :mod:`r3kin.kernels` (FK, Jacobian, rotation log — each once); these are
thin adapters for the strategies' call sites.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import kernels, kinematics
from ..chain import Array, Chain

Vec = list[float]


class ListPose:
    """Pose and Jacobian of one configuration as Python lists, for call sites written on
    lists (the analytic strategy's candidate checks)."""

    def __init__(self, chain: Chain) -> None:
        self.chain = chain
        self._pose = np.empty((1, 4, 4))
        self._jac = np.empty((1, 6, chain.dof))

    def pose_jacobian(self, q: Vec, jac: bool = True) -> tuple[Vec, list[Vec], list[Vec]]:
        """Position (3,), rotation rows (3, 3) and Jacobian columns (dof, 6) at ``q``
        (``jac=False``: no columns, an empty list)."""
        qa = np.array(q, dtype=float).reshape(1, -1)
        pose = self._pose
        if jac:
            kinematics.run(self.chain, qa, pose=pose, jac=self._jac)
            cols: list[Vec] = self._jac[0].T.tolist()
        else:
            kinematics.run(self.chain, qa, pose=pose)
            cols = []
        m: Any = pose[0].tolist()
        return [m[0][3], m[1][3], m[2][3]], [row[:3] for row in m[:3]], cols


def log_rotation(r: Array) -> Array:
    """Rotation vectors ``(M, 3)`` (axis * angle, rad) of rotations ``(M, 3, 3)``.

    Accurate near 0 (series) and near pi (axis from the symmetric part).
    """
    return log_rotation_angle(r)[0]


def log_rotation_angle(r: Array) -> tuple[Array, Array]:
    """Rotation vectors ``(M, 3)`` and angles ``(M,)`` (rad) of rotations ``(M, 3, 3)``
    (:func:`r3kin.kernels.rotation.log`)."""
    r = np.ascontiguousarray(r, dtype=float).reshape(-1, 3, 3)
    w = np.empty((r.shape[0], 3))
    ang = np.empty(r.shape[0])
    kernels.log_batch(r, w, ang)
    return w, ang


def rotation_error_angle(r: Array) -> Array:
    """Angle (rad) of rotations ``(M, 3, 3)``, as :func:`r3kin.rotation.rotation_angle`."""
    return log_rotation_angle(r)[1]


def gauss_newton(chain: Chain, q: Array, targets: Array, steps: int, *, window: float,
                 above: float, free: Array | None = None) -> Array:
    """Up to ``steps`` undamped Gauss-Newton steps on the pose error of the rows of ``q``
    (M, dof) against ``targets`` (M, 4, 4), each step on the rows whose error (largest
    component, m or rad) is below ``window`` and above ``above``; only the joints ``free``
    (indices; default all) move. For making near-exact closed-form candidates exact."""
    cols = np.arange(q.shape[1]) if free is None else free
    q = q.copy()
    rows = np.arange(q.shape[0])
    for _ in range(steps):
        if rows.size == 0:
            break
        p, r, j = kinematics.pose_jacobian(chain, np.ascontiguousarray(q[rows]), jac=True)
        assert j is not None
        e = np.concatenate([targets[rows, :3, 3] - p,
                            log_rotation(targets[rows, :3, :3] @ np.swapaxes(r, 1, 2))], axis=1)
        size = np.max(np.abs(e), axis=1)
        near = (size < window) & (size > above)
        rows, e, j = rows[near], e[near], j[near][:, :, cols]
        if rows.size == 0:
            break
        jt = np.swapaxes(j, 1, 2)
        step = np.linalg.solve(jt @ j + 1e-14 * np.eye(cols.size), jt @ e[:, :, None])
        q[rows[:, None], cols] += step[..., 0]
    return q
