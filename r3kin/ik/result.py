"""The verdict of an inverse-kinematics solve: :class:`IKResult` (no solver code here)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .names import Status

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
    strategy : the solver that actually produced ``q`` (a
        :class:`~r3kin.ik.names.StrategyName`, equal to its string). When the requested
        strategy handed the target to another solver (e.g. analytic's numeric fallback),
        ``strategy`` names that solver and ``info["requested"]`` the one asked for. A batch
        solved by several solvers: ``"mixed"``, per target in ``info["strategy"]`` (every
        batch carries that list). ``"none"``: no solver ran (empty batch, no joints).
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

    @property
    def status(self) -> Any:
        """:class:`~r3kin.ik.names.Status` of the verdict (a list of them for a batch):
        ``solved``, ``outside-limits`` or ``above-tolerance``."""
        def one(ok: Any, inside: Any) -> Status:
            if ok:
                return Status.SOLVED
            return Status.ABOVE_TOLERANCE if inside else Status.OUTSIDE_LIMITS
        if np.ndim(self.success) == 0:
            return one(self.success, self.within_limits)
        return [one(o, i) for o, i in zip(np.asarray(self.success).tolist(),
                                          np.asarray(self.within_limits).tolist())]


@dataclass(frozen=True)
class IKSolutions:
    """Every solution of ``N`` targets at once (:meth:`Robot.ik_all` on ``(N, 4, 4)``),
    checked by forward kinematics like :class:`IKResult`.

    The solutions sit in ``S`` fixed slots, one per silhouette (``S = 8`` for the closed
    forms, slot ``k`` labelled ``labels[k]``); slots without a solution are masked.

    q : ``(N, S, dof)`` joint values of each slot (meaningful where ``valid``).
    valid : ``(N, S)`` the slot holds a solution: its branch had an exact root, the FK
        errors of ``q`` are within tolerance, and no earlier slot holds the same solution
        (duplicates, where branches merge at singular targets, are masked).
    within_limits : ``(N, S)`` ``q`` inside the joint limits.
    success : ``(N, S)`` ``valid & within_limits`` (what :class:`IKResult` calls success).
    position_error, orientation_error : ``(N, S)`` FK-measured errors (m, rad) of ``q``.
    labels : ``(S,)`` silhouette of each slot, e.g. ``"shoulder=+ elbow=- wrist=+"``.
    branch : ``(S, 3)`` the signs of each slot's roots (shoulder, elbow, wrist).
    strategy : the strategy that produced the solutions.
    info : solver-specific extras (``"structure"``).
    """

    q: Array
    valid: Any
    within_limits: Any
    success: Any
    position_error: Array
    orientation_error: Array
    labels: tuple[str, ...]
    branch: Any
    strategy: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def count(self) -> Any:
        """``(N,)`` number of distinct solutions per target (``valid`` slots)."""
        return np.sum(self.valid, axis=1)

    def solutions(self, i: int) -> list[tuple[str, Array]]:
        """The ``(label, q)`` of target ``i``'s valid slots, in slot order."""
        return [(self.labels[k], self.q[i, k]) for k in np.flatnonzero(self.valid[i])]
