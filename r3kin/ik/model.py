"""What IK strategies need of a robot: :class:`RobotModel`, a structural protocol.

The strategies type against this protocol (and the :class:`~r3kin.chain.Chain` it carries),
never against :class:`r3kin.Robot`: ``r3kin.ik`` imports nothing of ``r3kin.robot``, so
``robot.py`` can import ``r3kin.ik`` at module level without a cycle. ``Robot`` satisfies
the protocol (mypy checks it where ``Robot.ik`` passes itself to the dispatcher).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Protocol

from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    import numpy as np

    from ..chain import Chain

#: Arrays of any dtype (float values, int indices, bool masks), for the IK layer's hints.
Array = NDArray[Any]


class RobotModel(Protocol):
    """A serial chain as the IK strategies use it (source joint values ``q`` in SI)."""

    @property
    def name(self) -> str: ...

    @property
    def dof(self) -> int: ...

    @property
    def chain(self) -> Chain: ...

    @property
    def joint_names(self) -> tuple[str, ...]: ...

    @property
    def limits(self) -> NDArray[np.float64]: ...  # (dof, 2), -inf/inf when unlimited

    @property
    def is_rotary(self) -> NDArray[np.bool_]: ...

    @property
    def reach(self) -> float: ...  # upper bound (m) of |TCP - A|; inf with unlimited strokes

    @property
    def extent(self) -> float: ...  # a finite length scale (m): home lengths + finite strokes

    def zero(self) -> NDArray[np.float64]: ...

    def fk(self, q: ArrayLike, *, check_limits: bool = False) -> NDArray[np.float64]: ...

    def jacobian(self, q: ArrayLike, *, check_limits: bool = False) -> NDArray[np.float64]: ...

    def within_limits(self, q: ArrayLike, *, tol: float = 0.0) -> Any: ...
