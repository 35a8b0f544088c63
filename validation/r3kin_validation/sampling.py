"""Random joint configurations inside the limits, reproducible from a seed."""

from __future__ import annotations

import numpy as np

from r3kin import Robot

from .results import Array

#: Range (rad) for continuous (unlimited) rotary joints: well beyond +-pi, to catch code
#: that assumes wrapped angles.
CONTINUOUS_SPAN = 3.0 * np.pi


def sampling_box(robot: Robot) -> Array:
    """``(dof, 2)`` lower and upper bounds to sample from (rad, m).

    Finite limits are used as they are; an unlimited rotary joint spans ``+-3 pi``; an
    unlimited telescope joint ``+-max(1 m, reach)``.
    """
    box = np.array(robot.limits, dtype=float)
    for j in range(robot.dof):
        span = CONTINUOUS_SPAN if robot.is_rotary[j] else max(1.0, robot.extent)
        if not np.isfinite(box[j, 0]):
            box[j, 0] = -span
        if not np.isfinite(box[j, 1]):
            box[j, 1] = span
    return box


def sample_q(robot: Robot, k: int, seed: int, *, stream: int = 0) -> Array:
    """``(k, dof)`` configurations: mechanical zero, both limit corners, then uniform draws.

    ``stream`` selects an independent random sequence for the same seed (FK uses 0, IK 1).
    """
    if k < 1:
        raise ValueError(f"Expected at least 1 sample, got {k}")
    box = sampling_box(robot)
    rng = np.random.default_rng([seed, stream])
    q = rng.uniform(box[:, 0], box[:, 1], size=(k, robot.dof))
    if stream == 0:
        edges = [np.clip(robot.zero(), box[:, 0], box[:, 1]), box[:, 0], box[:, 1]]
        for i, e in enumerate(edges[:k]):
            q[i] = e
    return q
