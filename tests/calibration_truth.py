"""Synthetic truth for the calibration tests: a bundled arm, perturbed by known amounts.

The truth's poses come from ``Robot.fk`` of a perturbed copy of the table (built here with
``dataclasses.replace``, not with the calibration code), times base and tool transforms.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

import r3kin
from r3kin.rotation import r3


def _rot(rng: np.random.Generator, angle: float) -> np.ndarray:
    axis = rng.normal(size=3)
    return r3(axis / np.linalg.norm(axis), angle)


@dataclass
class Truth:
    nominal: r3kin.Robot
    robot: r3kin.Robot  # perturbed table
    base: np.ndarray
    tool: np.ndarray

    def poses(self, q: np.ndarray) -> np.ndarray:
        return self.base @ self.robot.fk(q) @ self.tool

    def noisy_poses(self, q: np.ndarray, sigma_pos: float, sigma_rot: float,
                    seed: int) -> tuple[np.ndarray, np.ndarray]:
        """Poses with Gaussian noise per axis: position (m) and a world-frame rotation
        vector (rad); returns the poses and the position noise added (M, 3)."""
        from r3kin.calibration.rigid import exp_so3

        poses = self.poses(q)
        rng = np.random.default_rng(seed)
        dp = rng.normal(0, sigma_pos, (len(q), 3))
        dr = rng.normal(0, sigma_rot, (len(q), 3))
        poses[:, :3, 3] += dp
        poses[:, :3, :3] = exp_so3(dr) @ poses[:, :3, :3]
        return poses, dp

    def configurations(self, n: int, seed: int) -> np.ndarray:
        lim = np.array(self.nominal.limits)
        rot = np.asarray(self.nominal.is_rotary)
        lim[rot] = np.clip(lim[rot], -np.pi, np.pi)
        return np.random.default_rng(seed).uniform(lim[:, 0], lim[:, 1], size=(n, lim.shape[0]))


def perturbed(name: str, seed: int = 1, *, length: float = 2e-3, direction: float = 0.2,
              offset: float = 0.3, base: bool = True, tool: bool = True) -> Truth:
    """Lengths +-``length`` m (non-zero rows), directions +-``direction`` deg, offsets
    +-``offset`` deg (telescope joints +-0.3 mm), base and tool transforms of a few mm /
    tenths of a degree; in the table's own units."""
    nominal = r3kin.load(name)
    t = nominal.table
    ls, an = t.units.length_scale, t.units.angle_scale
    rng = np.random.default_rng(seed)
    rows = []
    for row in t.rows:
        u = np.asarray(row.nvo) / np.linalg.norm(row.nvo)
        u = _rot(rng, np.deg2rad(direction) * rng.uniform(0.5, 1.0)) @ u
        dl = rng.uniform(-length, length) / ls if row.length * ls > 1e-9 else 0.0
        joints = tuple(replace(j, offset=j.offset + rng.uniform(-1, 1) * (
            np.deg2rad(offset) / an if j.kind == "rotary" else 3e-4 / ls)) for j in row.joints)
        rows.append(replace(row, nvo=tuple(u), length=row.length + dl, joints=joints))
    robot = r3kin.Robot(replace(t, rows=tuple(rows)))
    b = np.eye(4)
    tl = np.eye(4)
    if base:
        b[:3, :3] = _rot(rng, np.deg2rad(0.5))
        b[:3, 3] = rng.uniform(-5e-3, 5e-3, 3)
    if tool:
        tl[:3, :3] = _rot(rng, np.deg2rad(0.5))
        tl[:3, 3] = rng.uniform(-5e-3, 5e-3, 3)
    return Truth(nominal, robot, b, tl)
