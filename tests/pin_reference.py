"""Pinocchio as the independent reference of the tests, and the samples they share.

Pinocchio builds its own model from a URDF — the one a table names in ``source.file``
(inside example-robot-data), or a table's own ``Robot.to_urdf`` export — so the tests check
r3kin against kinematics it did not compute.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

import r3kin
from r3kin.rotation import rotation_distance

Array = NDArray[np.float64]

#: The example-robot-data arms of the IK acceptance sweep (bundled tables).
URDF_ARMS = ("ur5", "panda", "kinova", "xarm7", "z1", "talos-left-arm", "baxter-left-arm")


@cache
def robot(name: str) -> r3kin.Robot:
    return r3kin.load(name)


def sample_q(rob: r3kin.Robot, n: int, seed: int = 0) -> Array:
    """``n`` configurations uniform within the limits (unlimited joints: [-pi, pi])."""
    lo = np.where(np.isfinite(rob.limits[:, 0]), rob.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(rob.limits[:, 1]), rob.limits[:, 1], np.pi)
    return np.random.default_rng(seed).uniform(lo, hi, size=(n, rob.dof))


def pin_config(model: Any, names: Sequence[str], q: Sequence[float]) -> Array:
    """Pinocchio configuration for joint values ``q`` of the joints ``names``; every other
    joint neutral. Continuous joints have nq = 2: (cos q, sin q)."""
    pin = pytest.importorskip("pinocchio")
    x = pin.neutral(model)
    for n, v in zip(names, q):
        jm = model.joints[model.getJointId(n)]
        if jm.nq == 2:
            x[jm.idx_q : jm.idx_q + 2] = (math.cos(v), math.sin(v))
        else:
            x[jm.idx_q] = v
    return np.asarray(x)


class PinocchioFK:
    """Pinocchio FK ``(N, 4, 4)`` of one frame of a URDF, for r3kin joint values.

    Without ``urdf``: the table's source URDF and its tip link (URDF-sourced tables).
    """

    def __init__(self, rob: r3kin.Robot, urdf: str | Path | None = None,
                 tip: str | None = None) -> None:
        self.pin = pytest.importorskip("pinocchio")
        if urdf is None:
            from r3kin.convert.sources import source_path

            urdf, tip = source_path(rob.table.source), rob.table.source["tip_link"]
        self.model = self.pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        self.tip = self.model.getFrameId(str(tip), self.pin.FrameType.BODY)
        self.names = rob.joint_names

    @classmethod
    def of_export(cls, rob: r3kin.Robot, folder: Path) -> PinocchioFK:
        """Pinocchio FK of the ``tcp`` link of ``rob``'s own URDF export."""
        path = folder / f"{rob.name or 'robot'}.urdf"
        rob.to_urdf(path)
        return cls(rob, path, "tcp")

    def __call__(self, q: Array) -> Array:
        q = np.atleast_2d(q)
        out = np.empty((q.shape[0], 4, 4))
        for s in range(q.shape[0]):
            self.pin.framesForwardKinematics(self.model, self.data,
                                             pin_config(self.model, self.names, q[s]))
            out[s] = self.data.oMf[self.tip].homogeneous
        return out


def pose_errors(a: Array, b: Array) -> tuple[Array, Array]:
    """Position (m) and orientation (rad) distances of poses ``(..., 4, 4)``."""
    return (np.linalg.norm(a[..., :3, 3] - b[..., :3, 3], axis=-1),
            rotation_distance(a[..., :3, :3], b[..., :3, :3]))
