"""The IK vocabulary as ``str``-valued enums: strategy names, silhouette words, result status.

Every member *is* its string (``StrategyName.NUMERIC == "numeric"``, hashing and formatting
as the plain string), so plain strings keep working wherever a member is accepted, and a
member prints as its value. One meaning per word: the parallel-plane arm's elbow is
``up``/``down`` (:class:`ArmElbow`); ``left``/``right`` are SCARA's top-view elbow sides only
(:class:`ScaraElbow`). See docs/ik-general.md, "Options and names".
"""

from __future__ import annotations

from enum import Enum


class StrEnum(str, Enum):
    """A ``str`` enum that hashes, compares, prints and formats as its value (Python 3.10's
    stand-in for :class:`enum.StrEnum`)."""

    __hash__ = str.__hash__
    __str__ = str.__str__
    __format__ = str.__format__  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"{type(self).__name__}.{self.name}"


class StrategyName(StrEnum):
    """The built-in strategies (``strategy=``); ``AUTO`` tries the applicable ones in order,
    ``MIXED`` is the :attr:`IKResult.strategy` of a batch solved by several solvers (the
    per-target names are in ``info["strategy"]``), ``NONE`` that of a result no solver
    produced."""

    AUTO = "auto"
    MIXED = "mixed"
    NONE = "none"  # no solver ran: an empty batch, or a table without joints
    SCARA = "scara"
    SCARA_LEFT = "left"
    SCARA_RIGHT = "right"
    PARALLEL_PLANE = "parallel-plane"
    CONVEX = "convex"
    CONCAVE = "concave"
    ZIGZAG_A = "zigzag-a"
    ZIGZAG_B = "zigzag-b"
    PARALLEL = "parallel"
    TELESCOPE = "telescope"
    SEMI_AUTOMATIC = "semi-automatic"
    ANALYTIC = "analytic"
    REDUNDANT = "redundant"
    SEARCH = "search"
    NUMERIC = "numeric"


class Status(StrEnum):
    """:attr:`IKResult.status`, derived from the FK-measured verdict."""

    SOLVED = "solved"  # errors within tolerance and q within the limits
    OUTSIDE_LIMITS = "outside-limits"  # q leaves the joint limits (errors may be fine)
    ABOVE_TOLERANCE = "above-tolerance"  # inside the limits, error above tolerance


class Mode(StrEnum):
    """Target modes (``mode=``)."""

    POSE = "pose"
    POSITION = "position"
    POSITION_YAW = "position+yaw"


class Shape(StrEnum):
    """The paper's parallel-plane silhouettes (the shape word of ``info["silhouette"]``,
    e.g. ``"front/convex/wrist+"``; also the strategy of that name)."""

    CONVEX = "convex"
    CONCAVE = "concave"
    ZIGZAG_A = "zigzag-a"
    ZIGZAG_B = "zigzag-b"


class Base(StrEnum):
    """Parallel-plane arm: reaching in front of or back over the yaw axis (``base=``)."""

    FRONT = "front"
    BACK = "back"


class Wrist(StrEnum):
    """Parallel-plane arm: the wrist branch (``wrist=``; ``"wrist+"``/``"wrist-"`` too)."""

    PLUS = "+"
    MINUS = "-"


class ArmElbow(StrEnum):
    """Parallel-plane arm, two-arm catch (UR type) and ``parallel``/``telescope``: D above or
    below the line C -> H' (``elbow=``)."""

    UP = "up"
    DOWN = "down"


class ScaraElbow(StrEnum):
    """SCARA: the elbow axis left or right of the line shoulder -> roll axis seen from above
    (``elbow=`` of ``scara``; strategies ``left`` / ``right``)."""

    LEFT = "left"
    RIGHT = "right"


class Ball(StrEnum):
    """SCARA ball joint branch (``ball=``; ``"ball+"``/``"ball-"`` too)."""

    PLUS = "+"
    MINUS = "-"


class Redundancy(StrEnum):
    """7-axis arms (``redundant``): how the redundancy is resolved (``redundancy=``)."""

    HOLD = "hold"
    NEAREST = "nearest"
    RATIO = "ratio"
