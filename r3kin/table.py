"""The NVO table: the robot as the paper tabulates it (Fig. 2, Fig. 3), validated once.

An :class:`NvoTable` is the *document*: values are kept exactly as declared, in the table's
own units (``units.length``, ``units.angle``), so that save -> load is exact. The engine never
reads it directly: :func:`r3kin.chain.compile_chain` turns it into SI arrays.

No I/O here; :mod:`r3kin.tablefile` reads and writes the TOML form.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, TypedDict

#: Accepted length units and their size in metres.
LENGTH_UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: Accepted angle units and their size in radians.
ANGLE_UNITS: dict[str, float] = {"rad": 1.0, "deg": math.pi / 180.0}
#: Row motions. A row's direction is both its rotation axis and its displacement direction.
MOTIONS: tuple[str, ...] = ("fixed", "rotary", "telescope", "rotary+telescope")
#: How far a declared unit vector may be from length 1 (the paper writes 0.7071 for 1/sqrt 2).
NVO_TOLERANCE = 1e-4

JointKind = Literal["rotary", "telescope"]


class Where(TypedDict):
    """Row context of a :class:`TableError` (0-based row index and its segment label)."""

    row: int
    label: str


class TableError(ValueError):
    """A table that cannot be used; the message names the file, the row and the field."""

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        row: int | None = None,
        label: str | None = None,
        field: str | None = None,
    ) -> None:
        self.detail = message
        self.file = file
        self.row = row
        self.label = label
        self.field = field
        super().__init__(self._render())

    def _render(self) -> str:
        where = []
        if self.file is not None:
            where.append(str(self.file))
        if self.row is not None:
            where.append(f"row {self.row + 1}" + (f" ({self.label})" if self.label else ""))
        if self.field is not None:
            where.append(f"field '{self.field}'")
        return (": ".join(where) + ": " if where else "") + self.detail

    def in_file(self, file: str) -> TableError:
        """The same error, now naming ``file``."""
        return TableError(self.detail, file=file, row=self.row, label=self.label, field=self.field)


def point_label(index: int) -> str:
    """Name of kink point ``index``: 0 -> ``A``, 25 -> ``Z``, 26 -> ``AA``, 27 -> ``AB`` ..."""
    if index < 0:
        raise ValueError(f"Expected a point index >= 0, got {index}")
    name = ""
    n = index + 1
    while n > 0:
        n, rem = divmod(n - 1, 26)
        name = chr(ord("A") + rem) + name
    return name


def segment_label(row: int) -> str:
    """Label of row ``row`` (0-based): the points it joins, ``A/B`` for the first row."""
    return f"{point_label(row)}/{point_label(row + 1)}"


@dataclass(frozen=True)
class Units:
    """Units the table's numbers are declared in. The Python API is always SI."""

    length: str = "m"
    angle: str = "rad"

    def __post_init__(self) -> None:
        if self.length not in LENGTH_UNITS:
            raise TableError(
                f"unsupported length unit {self.length!r}; expected one of "
                f"{', '.join(LENGTH_UNITS)}",
                field="units.length",
            )
        if self.angle not in ANGLE_UNITS:
            raise TableError(
                f"unsupported angle unit {self.angle!r}; expected one of {', '.join(ANGLE_UNITS)}",
                field="units.angle",
            )

    @property
    def length_scale(self) -> float:
        """Metres per declared length unit."""
        return LENGTH_UNITS[self.length]

    @property
    def angle_scale(self) -> float:
        """Radians per declared angle unit."""
        return ANGLE_UNITS[self.angle]

    def joint_scale(self, kind: JointKind) -> float:
        """SI units per declared unit for a joint value of ``kind``."""
        return self.angle_scale if kind == "rotary" else self.length_scale


@dataclass(frozen=True)
class Mimic:
    """The coupling of a joint to its driver (a URDF ``<mimic>``, a gear or belt coupling).

    The coupled joint's source value is ``multiplier * q_driver + offset`` in the table's
    declared units: ``offset`` in the coupled joint's unit (deg/rad, mm/m, ...),
    ``multiplier`` in the coupled joint's unit per the driver's unit (so a rotary joint
    coupled to a telescope one, in a deg/mm table, has ``multiplier`` in deg/mm).
    """

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class JointSpec:
    """A joint driving a row: its name, limits, and the map from source value to NVO value.

    The NVO joint value (angle about the row's direction, or stroke along it) is
    ``sign * q + offset`` for the source joint value ``q``. ``limits`` bound ``q`` itself
    (declared units); ``None`` means unlimited (a continuous joint). With ``mimic`` the
    joint is *coupled*: not a free variable, its ``q`` follows its driver (see
    :class:`Mimic`); its limits are kept for export but not checked.
    """

    name: str
    kind: JointKind
    limits: tuple[float, float] | None = None
    sign: int = 1
    offset: float = 0.0
    mimic: Mimic | None = None

    @property
    def coupled(self) -> bool:
        """True when the joint follows another one (``mimic`` is set)."""
        return self.mimic is not None


@dataclass(frozen=True)
class Row:
    """One segment ``P/Q`` of the chain: unit direction at mechanical zero, length, motion."""

    nvo: tuple[float, float, float]
    length: float
    motion: str = "fixed"
    joints: tuple[JointSpec, ...] = ()
    note: str = ""

    @staticmethod
    def fixed(nvo: Sequence[float], length: float, *, note: str = "") -> Row:
        """A rigid segment."""
        return Row(_vec3(nvo), float(length), "fixed", (), note)

    @staticmethod
    def rotary(nvo: Sequence[float], length: float, joint: str, **spec: Any) -> Row:
        """A segment that turns about its own direction, driven by ``joint``.

        Keyword arguments: ``limits`` (declared units, ``None``: unlimited), ``sign``,
        ``offset``, ``mimic`` (see :class:`JointSpec`) and ``note``.
        """
        return Row._moving("rotary", nvo, length, joint, **spec)

    @staticmethod
    def telescope(nvo: Sequence[float], length: float, joint: str, **spec: Any) -> Row:
        """A segment whose length grows by the joint value; keywords as for :meth:`rotary`."""
        return Row._moving("telescope", nvo, length, joint, **spec)

    @staticmethod
    def _moving(
        kind: JointKind,
        nvo: Sequence[float],
        length: float,
        joint: str,
        *,
        limits: tuple[float, float] | None = None,
        sign: int = 1,
        offset: float = 0.0,
        mimic: Mimic | None = None,
        note: str = "",
    ) -> Row:
        spec = JointSpec(joint, kind, _limits(limits), sign, float(offset), mimic)
        return Row(_vec3(nvo), float(length), kind, (spec,), note)

    @property
    def rotary_joint(self) -> JointSpec | None:
        """The joint turning this row, if any."""
        return next((j for j in self.joints if j.kind == "rotary"), None)

    @property
    def telescope_joint(self) -> JointSpec | None:
        """The joint extending this row, if any."""
        return next((j for j in self.joints if j.kind == "telescope"), None)


@dataclass(frozen=True)
class Frame:
    """A named frame riding on the chain (a URDF link frame, say), for point-by-point checks.

    Its origin is kink point ``point``; it turns with every rotary row up to and including
    row ``after_row`` (``-1``: the base); ``axes`` are its x, y, z axes in the CCR at
    mechanical zero (the columns of its home rotation).
    """

    name: str
    point: int
    after_row: int
    axes: tuple[tuple[float, float, float], ...] = ((1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0))


_IDENTITY_AXES: tuple[tuple[float, float, float], ...] = (
    (1.0, 0.0, 0.0),
    (0.0, 1.0, 0.0),
    (0.0, 0.0, 1.0),
)


@dataclass(frozen=True)
class NvoTable:
    """A validated NVO table (values in ``units``; read-only).

    Attributes
    ----------
    rows : the segments A/B, B/C, ... in chain order.
    units : the units of every length, limit and offset in this table.
    base : position of point A in the CCR (declared length unit).
    tool_axes : TCP x, y, z axes in the CCR at mechanical zero; the TCP is the last point.
    frames : named frames on the chain (optional, written by converters).
    name, title : short name (file stem) and a one-line description.
    source : free-text provenance, e.g. ``{"kind": "urdf", "file": ..., "tip_link": ...}``.
    drivers : free joints that turn or extend no row of their own and only drive coupled
        joints (a URDF mimic driver off the chain: the sibling finger of a gripper); they
        come after the rows' joints in the joint order.
    """

    rows: tuple[Row, ...]
    units: Units = field(default_factory=Units)
    base: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tool_axes: tuple[tuple[float, float, float], ...] = _IDENTITY_AXES
    frames: tuple[Frame, ...] = ()
    name: str = ""
    title: str = ""
    source: dict[str, Any] = field(default_factory=dict)
    drivers: tuple[JointSpec, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "rows", tuple(self.rows))
        object.__setattr__(self, "frames", tuple(self.frames))
        object.__setattr__(self, "drivers", tuple(self.drivers))
        object.__setattr__(self, "tool_axes", tuple(_vec3(a) for a in self.tool_axes))
        object.__setattr__(self, "base", _vec3(self.base))
        validate_table(self)

    # -- derived views -------------------------------------------------------------------
    @property
    def n_rows(self) -> int:
        return len(self.rows)

    @property
    def all_joints(self) -> tuple[JointSpec, ...]:
        """Every joint, free and coupled, in order of appearance (rotary before telescope
        within a row), then the :attr:`drivers`."""
        return tuple(j for row in self.rows for j in _ordered(row.joints)) + self.drivers

    @property
    def joints(self) -> tuple[JointSpec, ...]:
        """The free joints (the robot's variables) in input order: order of appearance,
        rotary before telescope; coupled joints are in :attr:`coupled_joints`."""
        return tuple(j for j in self.all_joints if j.mimic is None)

    @property
    def coupled_joints(self) -> tuple[JointSpec, ...]:
        """The coupled (mimic) joints in order of appearance."""
        return tuple(j for j in self.all_joints if j.mimic is not None)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def point_names(self) -> tuple[str, ...]:
        """Kink point labels ``A`` ... (``n_rows + 1`` of them)."""
        return tuple(point_label(i) for i in range(self.n_rows + 1))


def _ordered(joints: tuple[JointSpec, ...]) -> tuple[JointSpec, ...]:
    return tuple(sorted(joints, key=lambda j: 0 if j.kind == "rotary" else 1))


def _vec3(v: Sequence[float]) -> tuple[float, float, float]:
    t = tuple(float(x) for x in v)
    if len(t) != 3:
        raise TableError(f"expected 3 components, got {len(t)}")
    return (t[0], t[1], t[2])


def _limits(limits: Sequence[float] | None) -> tuple[float, float] | None:
    if limits is None:
        return None
    lo, hi = (float(x) for x in limits)
    return (lo, hi)


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


def _norm(v: Sequence[float]) -> float:
    return math.sqrt(sum(x * x for x in v))


def validate_table(table: NvoTable) -> None:
    """Raise :class:`TableError` naming the row and field of the first problem found."""
    if not table.rows:
        raise TableError("the table has no rows")
    seen: dict[str, int] = {}
    for k, row in enumerate(table.rows):
        where: Where = {"row": k, "label": segment_label(k)}
        _check_unit_vector(row.nvo, field="nvo", **where)
        if not (math.isfinite(row.length) and row.length >= 0.0):
            raise TableError(
                f"length must be a finite number >= 0, got {row.length!r}", field="length", **where
            )
        if row.motion not in MOTIONS:
            raise TableError(
                f"unknown motion {row.motion!r}; expected one of {', '.join(MOTIONS)}",
                field="motion",
                **where,
            )
        wanted = {
            "fixed": [],
            "rotary": ["rotary"],
            "telescope": ["telescope"],
            "rotary+telescope": ["rotary", "telescope"],
        }[row.motion]
        kinds = sorted(j.kind for j in row.joints)
        if kinds != sorted(wanted):
            if row.motion == "fixed":
                raise TableError(
                    "a fixed row takes no joint; remove 'joint' or set a moving motion",
                    field="joint",
                    **where,
                )
            raise TableError(
                f"motion {row.motion!r} needs {len(wanted)} joint(s) "
                f"({' and '.join(wanted)}), got {len(row.joints)}",
                field="joint",
                **where,
            )
        for j in row.joints:
            if not isinstance(j.name, str) or not j.name.strip():
                raise TableError("joint name must be a non-empty string", field="joint", **where)
            if j.name in seen:
                raise TableError(
                    f"duplicate joint name {j.name!r} (also on row {seen[j.name] + 1}, "
                    f"{segment_label(seen[j.name])})",
                    field="joint",
                    **where,
                )
            seen[j.name] = k
            if j.sign not in (1, -1) or isinstance(j.sign, bool):
                raise TableError(f"sign must be 1 or -1, got {j.sign!r}", field="sign", **where)
            if not math.isfinite(j.offset):
                raise TableError(
                    f"offset must be finite, got {j.offset!r}", field="offset", **where
                )
            if j.limits is not None:
                lo, hi = j.limits
                if math.isnan(lo) or math.isnan(hi):
                    raise TableError("limits must not be NaN", field="limits", **where)
                if lo > hi:
                    raise TableError(
                        f"limits of joint {j.name!r} are inverted: lower {lo!r} > upper {hi!r}",
                        field="limits",
                        **where,
                    )
    _check_drivers(table, seen)
    _check_mimics(table, seen)
    if not _finite(table.base):
        raise TableError(f"base position must be finite, got {table.base!r}", field="base")
    _check_axes(table.tool_axes, "tool")
    n_points = table.n_rows + 1
    names: set[str] = set()
    for f in table.frames:
        fld = f"frame {f.name!r}"
        if f.name in names:
            raise TableError("duplicate frame name", field=fld)
        names.add(f.name)
        if not 0 <= f.point < n_points:
            raise TableError(f"point index {f.point} outside 0..{n_points - 1}", field=fld)
        if not -1 <= f.after_row < table.n_rows:
            raise TableError(f"row index {f.after_row} outside -1..{table.n_rows - 1}", field=fld)
        # Rigidity: every row between the last rotation the frame follows and its point must
        # be fixed, or the frame would not move as one body.
        for k in range(f.after_row + 1, f.point):
            if table.rows[k].motion != "fixed":
                raise TableError(
                    f"frame at point {point_label(f.point)} turns with row "
                    f"{segment_label(f.after_row) if f.after_row >= 0 else 'base'} but moving row "
                    f"{segment_label(k)} lies in between",
                    field=fld,
                )
        _check_axes(f.axes, fld)


def _check_drivers(table: NvoTable, rows: dict[str, int]) -> None:
    """Drivers: named uniquely, rotary or telescope, free, valid limits, and driving at
    least one coupled joint."""
    names: set[str] = set()
    used = {j.mimic.joint for j in table.all_joints if j.mimic is not None}
    for d in table.drivers:
        fld = f"driver {d.name!r}"
        if not isinstance(d.name, str) or not d.name.strip():
            raise TableError("driver name must be a non-empty string", field="driver")
        if d.name in rows or d.name in names:
            where = (f"row {rows[d.name] + 1}, {segment_label(rows[d.name])}" if d.name in rows
                     else "another driver")
            raise TableError(f"duplicate joint name (also on {where})", field=fld)
        names.add(d.name)
        if d.kind not in ("rotary", "telescope"):
            raise TableError(f"motion must be rotary or telescope, got {d.kind!r}", field=fld)
        if d.mimic is not None or d.sign != 1 or d.offset != 0.0:
            raise TableError("a driver is a free joint: no mimic, sign or offset", field=fld)
        if d.limits is not None:
            lo, hi = d.limits
            if math.isnan(lo) or math.isnan(hi) or lo > hi:
                raise TableError(f"limits must be [lower <= upper], got {d.limits!r}", field=fld)
        if d.name not in used:
            raise TableError("the driver drives no coupled joint (no row's mimic names it)",
                             field=fld)


def _check_mimics(table: NvoTable, rows: dict[str, int]) -> None:
    """Coupled joints: a finite multiplier and offset, a driver that is a joint of this
    table and not the joint itself, and no cycle (a chain of couplings is resolved)."""
    specs = {j.name: j for j in table.all_joints}
    for j in table.coupled_joints:
        assert j.mimic is not None
        k = rows[j.name]
        where: Where = {"row": k, "label": segment_label(k)}
        m = j.mimic
        if not isinstance(m.joint, str) or not m.joint.strip():
            raise TableError("mimic needs the driver's joint name", field="mimic.joint", **where)
        for key, val in (("multiplier", m.multiplier), ("offset", m.offset)):
            if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
                raise TableError(f"mimic {key} of joint {j.name!r} must be a finite number, "
                                 f"got {val!r}", field=f"mimic.{key}", **where)
        if m.joint == j.name:
            raise TableError(f"joint {j.name!r} mimics itself", field="mimic.joint", **where)
        if m.joint not in specs:
            close = [n for n in specs if n != j.name]
            raise TableError(f"joint {j.name!r} mimics {m.joint!r}, which is not a joint of "
                             f"this table (joints: {', '.join(close) or 'none'})",
                             field="mimic.joint", **where)
        path = [j.name]
        cur = specs[m.joint]
        while cur.mimic is not None:
            if cur.name in path:
                cycle = [*path[path.index(cur.name):], cur.name]
                raise TableError("coupled joints form a cycle with no free driver: "
                                 + " -> ".join(repr(x) for x in cycle),
                                 field="mimic.joint", **where)
            path.append(cur.name)
            cur = specs[cur.mimic.joint]


def _check_unit_vector(
    v: Sequence[float], *, field: str, row: int | None = None, label: str | None = None
) -> None:
    if len(v) != 3 or not _finite(v):
        raise TableError(
            f"expected 3 finite components, got {tuple(v)!r}", field=field, row=row, label=label
        )
    n = _norm(v)
    if n == 0.0:
        raise TableError("vector is zero; an NVO entry must be a unit direction", field=field,
                         row=row, label=label)
    if abs(n - 1.0) > NVO_TOLERANCE:
        raise TableError(
            f"vector {tuple(v)!r} has length {n:.6g}, not 1 (tolerance {NVO_TOLERANCE:g}); "
            "NVO entries are unit directions, lengths go in 'length'",
            field=field,
            row=row,
            label=label,
        )


def _check_axes(axes: Sequence[Sequence[float]], field: str) -> None:
    if len(axes) != 3:
        raise TableError(f"expected x, y and z axes, got {len(axes)}", field=field)
    for name, ax in zip("xyz", axes):
        _check_unit_vector(ax, field=f"{field}.{name}")
    x, y, z = axes
    dots = [sum(a * b for a, b in zip(p, q)) for p, q in ((x, y), (y, z), (z, x))]
    if max(abs(d) for d in dots) > NVO_TOLERANCE:
        raise TableError("axes are not orthogonal", field=field)
    cross = (x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0])
    if sum(a * b for a, b in zip(cross, z)) < 0:
        raise TableError("axes are left-handed (x cross y = -z)", field=field)
