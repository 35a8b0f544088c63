"""The verdict of an inverse-kinematics solve: :class:`IKResult` (no solver code here)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class IKResult:
    """Outcome of :meth:`Robot.ik`, checked by forward kinematics after the last step.

    For one target the fields are scalars and ``q`` is ``(dof,)``; for a batch of ``N``
    targets they are arrays of shape ``(N,)`` and ``q`` is ``(N, dof)``.

    q : joint values (SI, the source's own convention): the solution, or the closest found.
    success : position and orientation errors within tolerance *and* ``q`` within limits.
    position_error : ``|p(q) - p_target|`` in metres.
    orientation_error : angle of ``R(q)^T R_target`` in radians (0 for position-only targets).
    iterations : solver iterations (0 for closed-form solutions).
    strategy : the strategy that produced ``q``.
    reason : human-readable explanation, e.g. ``"converged"`` or ``"target out of reach"``.
    within_limits : ``q`` inside the joint limits.
    info : solver-specific extras (silhouette label, restarts, ...).
    """

    q: Array
    success: Any
    position_error: Any
    orientation_error: Any
    iterations: Any
    strategy: str
    reason: Any
    within_limits: Any
    info: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return bool(np.all(self.success))
