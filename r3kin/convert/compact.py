"""Joint geometry in the CCR at mechanical zero -> the most compact NVO rows (pure numpy).

The converters (URDF, DH) describe a chain as a list of *steps*, all in the CCR at
mechanical zero and in SI units:

* :class:`Axis` — a moving joint: its unit axis and a point ``target`` on the axis line
  where its row ends (for URDF: the joint origin = the child link's frame origin);
* :class:`Waypoint` — a point the chain passes rigidly (a fixed joint's child link origin,
  a DH frame origin, the TCP).

:func:`build_table` turns them into rows the way a person writes an NVO table:

* the offset from the current point to a joint is split into its part along the joint's
  axis and the rest. The rest (if not zero) becomes one fixed row, which ends on the axis
  line; the part along the axis becomes the axis row's own length (the paper's ``B/C 100``),
  and the row ends on the joint;
* a rotary joint reached square to its axis (no part along it) gets a row that *starts* on
  the joint and carries the next offset instead, when that offset runs along the axis, or
  lies in the plane of this axis and the next joint's (then each axis row carries its part);
  the joint's frame sits at the row's start point and turns with it (``after_row`` = that
  row);
* an axis row points along its segment; when the segment runs against the joint's axis the
  row's direction is flipped and the joint records ``sign = -1`` (a zero-length row keeps
  the joint's axis and ``sign = +1``);
* a waypoint is one fixed row (none when it coincides with the current point).

Rounding noise is removed, never geometry: a direction component within ``SNAP`` of 0 or
+-1 is set exactly to it, and an offset shorter than ``LENGTH_EPS`` (m) is dropped. Both
are far below the 1e-12 accuracy target and far above double rounding (~1e-16). Points are
tracked as the table computes them, so these tiny changes never accumulate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..table import Frame, JointSpec, Mimic, NvoTable, Row, Units

Array = NDArray[np.float64]

#: Direction components this close to 0 or +-1 are rounding noise (e.g. cos(pi/2) = 6e-17).
SNAP = 1e-14
#: Offsets shorter than this (m) are rounding noise and produce no row.
LENGTH_EPS = 1e-14


@dataclass(frozen=True)
class FrameSpec:
    """A named frame to record at a step's end point; ``rot`` (3, 3): its home rotation
    in the CCR (columns: the frame's x, y, z axes)."""

    name: str
    rot: Array


@dataclass(frozen=True)
class Axis:
    """A moving joint.

    ``axis`` (3,): unit axis in the CCR. The joint turns (``rotary``) or moves
    (``telescope``) by ``sign * q + offset`` (rad or m) about/along ``axis`` for the source
    value ``q``. ``target`` (3,): point on the axis line (m) where the joint's row ends.
    ``limits`` bound ``q`` (SI); ``None`` means unlimited.
    """

    name: str
    kind: Literal["rotary", "telescope"]
    axis: Array
    target: Array
    limits: tuple[float, float] | None = None
    sign: int = 1
    offset: float = 0.0
    frame: FrameSpec | None = None
    note: str = ""
    mimic: Mimic | None = None  # a coupled joint: q = multiplier * q_driver + offset (SI)


@dataclass(frozen=True)
class Waypoint:
    """A point (m, CCR) the chain passes rigidly, with an optional frame there."""

    target: Array
    frame: FrameSpec | None = None
    note: str = ""


def snap_vector(v: ArrayLike) -> tuple[float, float, float]:
    """``v`` (3,) with components within :data:`SNAP` of 0 or +-1 set exactly to them."""
    a = np.array(v, dtype=float).reshape(3)
    a[np.abs(a) < SNAP] = 0.0
    near_one = np.abs(np.abs(a) - 1.0) < SNAP
    a[near_one] = np.sign(a[near_one])
    if np.count_nonzero(a) == 1:  # an exact axis direction
        a = np.sign(a)
    return (float(a[0]), float(a[1]), float(a[2]))


def tidy_length(x: float) -> float:
    """``x`` rounded to 15 significant digits when that moves it by at most 2 ulp.

    ``0.11970000000000001`` (a sum's rounding) becomes ``0.1197`` as the source wrote it;
    genuine digits are never touched.
    """
    if x == 0.0 or not math.isfinite(x):
        return x
    short = float(f"{x:.15g}")
    return short if abs(short - x) <= 2 * math.ulp(x) else x


def rotation_axes(rot: ArrayLike) -> tuple[tuple[float, float, float], ...]:
    """The x, y, z axes (columns of ``rot`` (3, 3)) as snapped NVO vectors."""
    r = np.asarray(rot, dtype=float)
    return tuple(snap_vector(r[:, i]) for i in range(3))


def _unit(v: Array) -> Array:
    return np.asarray(v / np.linalg.norm(v), dtype=float)


def _carried(a: Array, nxt: Axis | Waypoint, d: Array) -> float:
    """How much of the next offset ``d`` (3,) a square-reached rotary row along ``a`` carries.

    Nothing when the next step is a joint on the same axis line (its own row takes the
    offset); all of it when ``d`` runs along ``a``; when the next step is a joint and ``d`` lies in
    the plane of both axes, the part along ``a`` of ``d = c a + b a_next`` (the next joint's
    own row then carries ``b``); otherwise nothing, and ``d`` is left to fixed rows. This
    keeps conversion idempotent: converting an exported table gives the table back.
    """
    c = float(d @ a)
    if isinstance(nxt, Axis):
        b = _unit(np.asarray(nxt.axis, dtype=float).reshape(3))
        if np.linalg.norm(np.cross(a, b)) <= 1e-9 and np.linalg.norm(d - c * a) <= LENGTH_EPS:
            # The next joint turns about the same line: its own row carries the offset and
            # ends on it, which is where an exported URDF puts it (round trips stay exact).
            return 0.0
        if np.linalg.norm(np.cross(a, b)) > 1e-9:
            basis = np.stack([a, b], axis=1)
            sol = np.linalg.lstsq(basis, d, rcond=None)[0]
            if np.linalg.norm(d - basis @ sol) <= LENGTH_EPS:
                return float(sol[0])
    return c if np.linalg.norm(d - c * a) <= LENGTH_EPS else 0.0


def build_rows(
    base: ArrayLike,
    steps: Sequence[Axis | Waypoint],
    *,
    base_frame: FrameSpec | None = None,
) -> tuple[list[Row], list[Frame]]:
    """Rows and frames for ``steps`` starting at point A = ``base`` (3,) (m, CCR).

    Every step ends at a kink point; a step's frame is recorded there and follows the last
    moving row before it (``-1``, the base, when there is none).
    """
    pos = np.asarray(base, dtype=float).reshape(3).copy()
    rows: list[Row] = []
    frames: list[Frame] = []
    last_moving = -1
    if base_frame is not None:
        frames.append(Frame(base_frame.name, 0, -1, rotation_axes(base_frame.rot)))

    def fixed(d: Array, note: str = "") -> None:
        nonlocal pos
        length = float(np.linalg.norm(d))
        if length <= LENGTH_EPS:
            return
        u = snap_vector(d / length)
        length = tidy_length(length)
        rows.append(Row.fixed(u, length, note=note))
        pos = pos + length * np.asarray(u) / float(np.linalg.norm(u))

    def record(frame: FrameSpec | None, point: int, after_row: int) -> None:
        if frame is not None:
            frames.append(Frame(frame.name, point, after_row, rotation_axes(frame.rot)))

    def axis_row(step: Axis, a: Array, along: float) -> None:
        nonlocal pos, last_moving
        flip = -1 if along < -LENGTH_EPS else 1
        length = tidy_length(abs(along)) if abs(along) > LENGTH_EPS else 0.0
        u = snap_vector(flip * a)
        limits = None if step.limits is None else (float(step.limits[0]), float(step.limits[1]))
        # + 0.0 turns -0.0 into 0.0
        spec = JointSpec(step.name, step.kind, limits, flip * step.sign, flip * step.offset + 0.0,
                         step.mimic)
        rows.append(Row(u, length, step.kind, (spec,), step.note))
        pos = pos + length * np.asarray(u) / float(np.linalg.norm(u))
        last_moving = len(rows) - 1

    for i, step in enumerate(steps):
        target = np.asarray(step.target, dtype=float).reshape(3)
        if isinstance(step, Waypoint):
            fixed(target - pos, step.note)
            record(step.frame, len(rows), last_moving)
            continue
        a = _unit(np.asarray(step.axis, dtype=float).reshape(3))
        along = float((target - pos) @ a)
        nxt = steps[i + 1] if i + 1 < len(steps) else None
        if abs(along) > LENGTH_EPS or nxt is None or step.kind == "telescope":
            # The offset to the joint has a part along the axis: the axis row carries it and
            # ends on the joint (a telescope row always ends there: its frame moves with it).
            fixed(target - pos - along * a)
            axis_row(step, a, float((target - pos) @ a))
            record(step.frame, len(rows), last_moving)
        else:
            # The joint is reached square to its axis: the axis row starts on the joint and
            # carries the next offset's part along the axis (UR wrists: y 0.093, -z 0.0946).
            fixed(target - pos)
            record(step.frame, len(rows), len(rows))
            axis_row(step, a, _carried(a, nxt, np.asarray(nxt.target, dtype=float) - pos))
    return rows, frames


def build_table(
    base: ArrayLike,
    steps: Sequence[Axis | Waypoint],
    tool_rot: ArrayLike,
    *,
    base_frame: FrameSpec | None = None,
    name: str = "",
    title: str = "",
    source: dict[str, Any] | None = None,
    drivers: Sequence[JointSpec] = (),
) -> NvoTable:
    """An :class:`NvoTable` in metres and radians for ``steps`` (see :func:`build_rows`).

    ``tool_rot`` (3, 3): the TCP's home rotation in the CCR; the TCP is the last point.
    ``drivers``: free joints that drive coupled rows only (:attr:`NvoTable.drivers`).
    """
    rows, frames = build_rows(base, steps, base_frame=base_frame)
    if not rows:
        # A chain with no offset and no joint: one zero-length fixed row keeps it a table.
        rows = [Row.fixed((0.0, 0.0, 1.0), 0.0)]
    b = np.asarray(base, dtype=float).reshape(3)
    return NvoTable(
        rows=tuple(rows),
        units=Units("m", "rad"),
        base=snap_base(b),
        tool_axes=rotation_axes(tool_rot),
        frames=tuple(frames),
        name=name,
        title=title,
        source=dict(source or {}),
        drivers=tuple(drivers),
    )


def snap_base(b: Array) -> tuple[float, float, float]:
    """Base point with rounding noise (``|x| < LENGTH_EPS``) removed and digits tidied."""
    return tuple(0.0 if abs(x) < LENGTH_EPS else tidy_length(float(x)) for x in b)  # type: ignore[return-value]
