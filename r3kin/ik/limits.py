"""Joint values into the limits modulo 2 pi, for the strategies' Python side (the
arithmetic is :func:`r3kin.kernels.limits.wrap`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import kernels
from .model import Array

if TYPE_CHECKING:
    from .model import RobotModel as Robot


def wrap_into_limits(q: Array, robot: Robot, ref: Array | None = None) -> Array:
    """Shift rotary joint values by multiples of 2 pi into the limits, nearest ``ref``
    (default 0) among the representatives inside; outside when none is
    (:func:`r3kin.kernels.limits.wrap`)."""
    q = np.asarray(q, dtype=float)
    flat = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
    r = (np.zeros((1, q.shape[-1])) if ref is None else
         np.ascontiguousarray(np.broadcast_to(ref, q.shape).reshape(flat.shape)))
    out = np.empty_like(flat)
    kernels.wrap_batch(flat, r, np.ascontiguousarray(robot.limits[:, 0]),
                       np.ascontiguousarray(robot.limits[:, 1]),
                       np.ascontiguousarray(robot.is_rotary, dtype=float), out)
    return out.reshape(q.shape)
