"""The numeric IK's seed library: TCP poses of configurations drawn once per robot (fixed
seed), and the sampling box the random restarts draw from.

Built once per chain and size (in the chain's workspace). The library is kept sorted by the
grid cell of its TCP positions, so that the compiled nearest-pose search
(:func:`r3kin.kernels.seeds.nearest`) scores only the points near a target; the same
configurations in the same order serve :func:`nearest_seeds` (the same search for a batch
of targets, for the strategies that seed from the library themselves).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .. import kernels, kinematics
from ..kernels.seeds import FEAT, HEADER

if TYPE_CHECKING:
    from .model import Array
    from .model import RobotModel as Robot


# Library configurations are drawn this fraction of each joint's range inside the limits: a
# start away from the limits reaches a solution near them more often than the reverse
# (first-attempt success on 1000 targets: Panda 80 -> 91 %, xArm7 82 -> 89 %).
#: Configurations in the library numeric and redundant seed from.
LIBRARY_SIZE = 4096
LIBRARY_INSET = 0.125
#: Most grid cells along one axis of the library's position grid.
MAX_CELLS = 48
#: Grid cell edge as a fraction of the median distance between neighbouring library poses.
CELL_FRACTION = 0.5
#: First search radius as a multiple of that median (and of the median 16th-neighbour
#: distance): most searches end in their first pass.
GUESS = 2.0


def sampling_box(robot: Robot) -> tuple[Array, Array]:
    """Finite box ``(slo, shi)`` that random starts are drawn from: the limits, cut to one
    turn (nearest 0) for rotary joints with more range than 2 pi; +-pi rad / +-1 m where a
    joint is unlimited."""
    lo = robot.limits[:, 0].copy()
    hi = robot.limits[:, 1].copy()
    span = np.where(robot.is_rotary, 2.0 * np.pi, 2.0)
    lo = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi - span, -0.5 * span))
    hi = np.where(np.isfinite(hi), hi, lo + span)
    wide = robot.is_rotary & (hi - lo > span)
    c = np.clip(0.0, lo + 0.5 * span, hi - 0.5 * span)
    return np.where(wide, c - 0.5 * span, lo), np.where(wide, c + 0.5 * span, hi)


@dataclass(frozen=True, eq=False)
class Library:
    q: Array  # (K, dof), sorted by position cell
    feat: Array  # (K, 12) pose features [p, scale * R]
    sq: Array  # (K,) squared feature norms
    scale: float
    flat: Array  # the kernels' view (r3kin.kernels.seeds)


def features(p: Array, r: Array, scale: float) -> Array:
    """Pose features ``[p, scale * R]`` (N, 12) of positions ``p`` (N, 3) and rotations
    ``r`` (N, 3, 3)."""
    return np.concatenate([p, scale * r.reshape(-1, 9)], axis=1)


def library(robot: Robot, size: int) -> Library:
    """The seed library of ``size`` configurations (built on first use)."""
    return robot.chain.workspace.get(("numeric.library", size),
                                     lambda: _make_library(robot, size))


def _make_library(robot: Robot, size: int) -> Library:
    slo, shi = sampling_box(robot)
    inset = LIBRARY_INSET * (shi - slo)
    rng = np.random.default_rng(20251214)
    q = rng.uniform(slo + inset, shi - inset, size=(size, robot.dof))
    # (one thread: an IK-only process need not compile the threaded FK driver)
    p, r, _ = kinematics.pose_jacobian(robot.chain, q, jac=False, threaded=False)
    scale = max(0.25 * robot.extent, 1e-3) / np.sqrt(2.0)
    feat = features(p, r, scale)
    h1, h16 = _typical_distances(feat)
    origin = p.min(axis=0)
    span = p.max(axis=0) - origin
    cell = max(CELL_FRACTION * h1, float(span.max()) / MAX_CELLS, 1e-9)
    dims = np.maximum(1, np.ceil(span / cell).astype(np.int64))
    ijk = np.minimum(np.floor((p - origin) / cell).astype(np.int64), dims - 1)
    lin = (ijk[:, 2] * dims[1] + ijk[:, 1]) * dims[0] + ijk[:, 0]
    order = np.argsort(lin, kind="stable")
    q, feat, lin = q[order], feat[order], lin[order]
    n_cells = int(np.prod(dims))
    starts = np.searchsorted(lin, np.arange(n_cells + 1))
    sq = np.sum(feat * feat, axis=1)
    aug = np.concatenate([feat, -0.5 * sq[:, None]], axis=1)
    header = np.zeros(HEADER)
    header[:13] = (size, robot.dof, scale, cell, *dims, *origin, max(GUESS * h1, cell),
                   max(GUESS * h16, cell), n_cells)
    padded = np.zeros((size, FEAT))
    padded[:, :13] = aug
    flat = np.concatenate([header, starts, padded.ravel(), q.ravel()]).astype(float)
    return Library(q, feat, sq, scale, flat)


def _typical_distances(feat: Array) -> tuple[float, float]:
    """Median feature distance from a library pose to its nearest and to its 16th nearest
    other library pose (the first search box of one and of more neighbours)."""
    k = feat.shape[0]
    if k < 2:
        return 1.0, 1.0
    probe = feat[:: max(1, k // 256)][:256]
    d2 = (np.sum(probe * probe, axis=1)[:, None] - 2.0 * probe @ feat.T
          + np.sum(feat * feat, axis=1)[None, :])
    d2 = np.sort(np.maximum(d2, 0.0), axis=1)  # column 0: the probe itself
    near = float(np.median(np.sqrt(d2[:, 1])))
    far = float(np.median(np.sqrt(d2[:, min(16, k - 1)])))
    return (near, far) if near > 0.0 else (1.0, max(far, 1.0))


def nearest_seeds(lib: Library, targets: Array, k: int) -> Array:
    """Indices ``(N, k)`` of the library configurations whose poses are nearest each target
    (``targets`` (N, 4, 4)), nearest first: the solver's own search
    (:func:`r3kin.kernels.seeds.nearest`) for each target."""
    k = min(k, lib.q.shape[0])
    out = np.empty((targets.shape[0], k), dtype=np.int64)
    kernels.nearest_seeds(lib.flat, np.ascontiguousarray(targets, dtype=float), k, out)
    return out
