"""Independent references for the IK tests: Pinocchio FK of the source URDF, random targets.

Pinocchio builds its own model from the URDF a table names in ``source.file`` (inside
example-robot-data), so the IK tests check r3kin's answers against FK it did not compute.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from numpy.typing import NDArray

import r3kin
from r3kin.rotation import rotation_distance

Array = NDArray[np.float64]

#: The example-robot-data arms of the acceptance sweep (bundled tables).
URDF_ARMS = ("ur5", "panda", "kinova", "xarm7", "z1", "talos-left-arm", "baxter-left-arm")


@cache
def robot(name: str) -> r3kin.Robot:
    return r3kin.load(name)


def sample_q(rob: r3kin.Robot, n: int, seed: int) -> Array:
    """``n`` configurations uniform within the limits (unlimited joints: [-pi, pi])."""
    lo = np.where(np.isfinite(rob.limits[:, 0]), rob.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(rob.limits[:, 1]), rob.limits[:, 1], np.pi)
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, rob.dof))


class PinocchioFK:
    """Pinocchio FK of the tip link of a URDF-sourced table (world frame = CCR)."""

    def __init__(self, rob: r3kin.Robot) -> None:
        pin = pytest.importorskip("pinocchio")
        from r3kin.convert.sources import source_path

        src = rob.table.source
        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(source_path(src)))
        self.data = self.model.createData()
        self.tip = self.model.getFrameId(src["tip_link"], pin.FrameType.BODY)
        self.idx: list[tuple[int, bool]] = []
        for name in rob.joint_names:
            jm = self.model.joints[self.model.getJointId(name)]
            self.idx.append((jm.idx_q, jm.nq == 2))

    def __call__(self, q: Array) -> Array:
        q = np.atleast_2d(q)
        out = np.empty((q.shape[0], 4, 4))
        for s in range(q.shape[0]):
            qp = self.pin.neutral(self.model)
            for j, (i, unbounded) in enumerate(self.idx):
                if unbounded:
                    qp[i], qp[i + 1] = np.cos(q[s, j]), np.sin(q[s, j])
                else:
                    qp[i] = q[s, j]
            self.pin.framesForwardKinematics(self.model, self.data, qp)
            out[s] = self.data.oMf[self.tip].homogeneous
        return out


def pose_errors(a: Array, b: Array) -> tuple[Array, Array]:
    """Position (m) and orientation (rad) distances of poses ``(..., 4, 4)``."""
    return (np.linalg.norm(a[..., :3, 3] - b[..., :3, 3], axis=-1),
            rotation_distance(a[..., :3, :3], b[..., :3, :3]))
