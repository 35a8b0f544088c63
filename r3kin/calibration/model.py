"""The calibration model: an NVO table plus a base and a tool transform, and its parameters.

``pose(q) = base @ robot.fk(q) @ tool`` (SI). The parameters are *local*: a parameter
vector ``delta`` moves the model from its current state (a row's length by ``delta`` metres,
its direction by a rotation of ``delta`` radians about one of two fixed axes perpendicular to
it, so that it stays a unit vector; a joint's zero offset; a world-frame twist of the base;
a tool-frame twist of the tool). Gauss-Newton re-linearises at every step, so the
parametrisation never meets a singularity. Pure numpy, no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..robot import Robot
from ..rotation import Array
from ..table import JointSpec, NvoTable, Row, segment_label
from .rigid import exp_so3, pose

#: Parameter groups, in the order the identifiability check prefers to keep them.
GROUPS: tuple[str, ...] = ("base", "tool", "offsets", "lengths", "directions")
_AXES = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class Param:
    """One identification parameter.

    name : what the reports print, e.g. ``"length C/D"``, ``"offset elbow_joint"``,
        ``"direction C/D.a"``, ``"base.rz"``, ``"tool.x"``.
    group : one of :data:`GROUPS`.
    index : the row (lengths, directions), joint (offsets) or component 0..5 (base, tool:
        x, y, z translation, then rotation about x, y, z); directions use ``2 * row + k``.
    unit : ``"m"`` or ``"rad"`` (SI; a step of 1 in these units).
    """

    name: str
    group: str
    index: int
    unit: str


def parameters(table: NvoTable, groups: tuple[str, ...] = GROUPS) -> list[Param]:
    """Every parameter of ``groups`` for ``table``, in :data:`GROUPS` order."""
    for g in groups:
        if g not in GROUPS:
            raise InputError(f"unknown parameter group {g!r}; expected one of {', '.join(GROUPS)}")
    out: list[Param] = []
    for g in GROUPS:
        if g not in groups:
            continue
        if g in ("base", "tool"):
            out += [Param(f"{g}.{a}", g, i, "m" if i < 3 else "rad") for i, a in enumerate(_AXES)]
        elif g == "offsets":
            out += [Param(f"offset {j.name}", g, i, "rad" if j.kind == "rotary" else "m")
                    for i, j in enumerate(table.joints)]
        elif g == "lengths":
            out += [Param(f"length {segment_label(k)}", g, k, "m") for k in range(table.n_rows)]
        else:
            out += [Param(f"direction {segment_label(k)}.{'ab'[s]}", g, 2 * k + s, "rad")
                    for k in range(table.n_rows) for s in (0, 1)]
    return out


def row_joints(table: NvoTable) -> list[tuple[int, int]]:
    """Per row: index of the joint turning it and of the joint extending it (-1: none)."""
    out = []
    j = 0
    for row in table.rows:
        rot = tel = -1
        for spec in _ordered(row.joints):
            if spec.kind == "rotary":
                rot = j
            else:
                tel = j
            j += 1
        out.append((rot, tel))
    return out


def tangent_basis(u: Array, ref: Array | None = None) -> tuple[Array, Array]:
    """Two unit vectors perpendicular to the unit vector ``u`` (3,) and to each other.

    With ``ref`` (the row's reference direction) the basis of ``ref`` is carried to ``u``
    by the smallest rotation, so the two direction angles keep their meaning while the
    direction moves (a basis picked afresh could swap them between iterations).
    """
    base = u if ref is None else ref
    helper = np.eye(3)[int(np.argmin(np.abs(base)))]
    e1 = np.cross(base, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(base, e1)
    if ref is None:
        return e1, e2
    target = u if float(u @ ref) >= 0 else -u  # a reversed row spans the same plane
    v = np.cross(ref, target)
    c = float(ref @ target)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    rot = np.eye(3) + vx + vx @ vx / (1.0 + c)
    return rot @ e1, rot @ e2


@dataclass(frozen=True, eq=False)
class Model:
    """A table (its own units) with a base (4, 4) and a tool (4, 4) transform in SI."""

    table: NvoTable
    base: Array = field(default_factory=lambda: np.eye(4))
    tool: Array = field(default_factory=lambda: np.eye(4))
    #: (n_rows, 3) reference directions of the direction angles (default: the table's own).
    reference: Array | None = None

    @cached_property
    def reference_directions(self) -> Array:
        if self.reference is not None:
            return self.reference
        return np.array([_unit(r.nvo) for r in self.table.rows])

    def basis(self, row: int) -> tuple[Array, Array]:
        """The two axes the direction angles of ``row`` turn about (perpendicular to it)."""
        return tangent_basis(_unit(self.table.rows[row].nvo), self.reference_directions[row])

    @cached_property
    def robot(self) -> Robot:
        return Robot(self.table)

    def poses(self, q: Array) -> Array:
        """Predicted poses ``(M, 4, 4)`` for source joint values ``q`` (M, dof), SI."""
        return self.base @ self.robot.fk(q) @ self.tool

    def step(self, params: list[Param], delta: Array) -> Model:
        """The model moved by ``delta`` (one value per parameter, SI)."""
        t = self.table
        ls = t.units.length_scale
        rows = list(t.rows)
        joints = list(t.joints)
        base, tool = self.base.copy(), self.tool.copy()
        length_d = np.zeros(t.n_rows)
        dir_d = np.zeros((t.n_rows, 2))
        offset_d = np.zeros(t.dof)
        twist_b, twist_t = np.zeros(6), np.zeros(6)
        for p, d in zip(params, np.asarray(delta, dtype=float)):
            if p.group == "lengths":
                length_d[p.index] += d
            elif p.group == "directions":
                dir_d[p.index // 2, p.index % 2] += d
            elif p.group == "offsets":
                offset_d[p.index] += d
            elif p.group == "base":
                twist_b[p.index] += d
            else:
                twist_t[p.index] += d
        new_offsets = [j.offset + offset_d[i] / t.units.joint_scale(j.kind)
                       for i, j in enumerate(joints)]
        j_index = 0
        for k, row in enumerate(rows):
            specs = tuple(replace(js, offset=new_offsets[j_index + n])
                          for n, js in enumerate(_ordered(row.joints)))
            j_index += len(specs)
            u = np.asarray(row.nvo, dtype=float)
            u /= np.linalg.norm(u)
            if np.any(dir_d[k]):
                e1, e2 = self.basis(k)
                u = exp_so3(dir_d[k, 0] * e1 + dir_d[k, 1] * e2) @ u
            length = row.length + length_d[k] / ls
            rows[k] = _signed_row(row, u, length, specs)
        if np.any(twist_b):
            e = exp_so3(twist_b[3:])
            base = pose(e @ base[:3, :3], e @ base[:3, 3] + twist_b[:3])
        if np.any(twist_t):
            tool = tool @ pose(exp_so3(twist_t[3:]), twist_t[:3])
        return Model(replace(t, rows=tuple(rows)), base, tool, self.reference_directions)

    def baked(self) -> NvoTable:
        """One table with ``pose(q)`` as its own FK: the base rotation turns every vector
        of the table, the base translation moves point A, the tool rotation turns the tool
        axes, and a tool translation joins a fixed last row or becomes a new fixed row."""
        t = self.table
        ls = t.units.length_scale
        rb, pb = self.base[:3, :3], self.base[:3, 3]
        rt, pt = self.tool[:3, :3], self.tool[:3, 3]
        tool_home = np.array(t.tool_axes, dtype=float).T
        rows = [replace(r, nvo=_vec(rb @ _unit(r.nvo))) for r in t.rows]
        offset_world = rb @ tool_home @ pt  # the tool translation at mechanical zero (m)
        new_tool = rb @ tool_home @ rt
        if np.linalg.norm(offset_world) > 0.0:
            last = rows[-1]
            if last.motion == "fixed":
                v = last.length * ls * _unit(last.nvo) + offset_world
                n = float(np.linalg.norm(v))
                rows[-1] = replace(last, nvo=_vec(v / n) if n > 0 else last.nvo, length=n / ls)
            else:
                n = float(np.linalg.norm(offset_world))
                rows.append(Row.fixed(_vec(offset_world / n), n / ls,
                                      note="tool offset (calibrated)"))
        frames = tuple(replace(f, axes=tuple(_vec(rb @ _unit(a)) for a in f.axes))
                       for f in t.frames)
        base = rb @ (np.array(t.base) * ls) + pb
        return replace(t, rows=tuple(rows), base=_vec(base / ls),
                       tool_axes=tuple(_vec(c) for c in new_tool.T), frames=frames)


def _ordered(joints: tuple[JointSpec, ...]) -> tuple[JointSpec, ...]:
    return tuple(sorted(joints, key=lambda j: 0 if j.kind == "rotary" else 1))


def _unit(v: tuple[float, float, float]) -> Array:
    a = np.asarray(v, dtype=float)
    return a / np.linalg.norm(a)


def _vec(v: Array) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _signed_row(row: Row, u: Array, length: float, specs: tuple[JointSpec, ...]) -> Row:
    """``row`` with direction ``u`` and ``length``; a negative length is the same segment
    with the direction reversed, and then every joint of the row flips its sign and offset
    (a rotation by -theta about -u is the rotation by theta about u)."""
    if length < 0.0:
        u, length = -u, -length
        specs = tuple(replace(j, sign=-j.sign, offset=-j.offset) for j in specs)
    return replace(row, nvo=_vec(u), length=float(length), joints=specs)
