"""Independent DH references: the textbook DH product, and a Pinocchio model built from it.

Written from the DH definitions, not from r3kin's converter, so that a converter bug cannot
hide in both sides of the comparison.

Conventions (joint value ``v = sign * q + offset`` added to the row's ``theta`` for a revolute
joint, to its ``d`` for a prismatic one; angles in rad, lengths in m; the file format's
``flip = true`` is ``sign = -1``):

* ``"standard"`` (distal, Denavit-Hartenberg 1955): ``T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)``.
* ``"modified"`` (proximal, Craig): ``T_i = Rx(alpha) Tx(a) Rz(theta) Tz(d)``, where the
  row's ``a``/``alpha`` are those of the previous link.

The TCP is ``base @ T_1 ... T_n @ tool``; DH frame ``dh_i`` is ``base @ T_1 ... T_i``
(``dh_0`` = base), the names r3kin's DH converter gives its table frames.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .pinocchio_model import ReferenceResult
from .results import Array

CONVENTIONS = ("standard", "modified")
_ALIASES = {"standard": "standard", "classic": "standard", "distal": "standard", "dh": "standard",
            "modified": "modified", "craig": "modified", "proximal": "modified", "mdh": "modified"}


@dataclass(frozen=True)
class DHRow:
    """One DH row in SI: ``theta`` and ``alpha`` in rad, ``d`` and ``a`` in m."""

    theta: float
    d: float
    a: float
    alpha: float
    prismatic: bool = False
    name: str = ""
    sign: float = 1.0
    offset: float = 0.0

    def value(self, q: float) -> float:
        """DH joint value (rad or m) for source joint value ``q``."""
        return self.sign * q + self.offset


def convention_name(convention: str) -> str:
    """Canonical convention name (``"standard"`` or ``"modified"``)."""
    key = convention.strip().lower()
    if key not in _ALIASES:
        raise ValueError(f"unknown DH convention {convention!r}; expected one of "
                         f"{', '.join(sorted(_ALIASES))}")
    return _ALIASES[key]


def _rz(t: float) -> Array:
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _rx(t: float) -> Array:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _tz(d: float) -> Array:
    m = np.eye(4)
    m[2, 3] = d
    return m


def _tx(a: float) -> Array:
    m = np.eye(4)
    m[0, 3] = a
    return m


def row_transform(row: DHRow, value: float, convention: str) -> Array:
    """``(4, 4)`` transform of one row for joint value ``value`` (rad or m)."""
    v = row.value(value)
    theta = row.theta + (0.0 if row.prismatic else v)
    d = row.d + (v if row.prismatic else 0.0)
    if convention_name(convention) == "standard":
        return _rz(theta) @ _tz(d) @ _tx(row.a) @ _rx(row.alpha)
    return _rx(row.alpha) @ _tx(row.a) @ _rz(theta) @ _tz(d)


def dh_product(rows: Sequence[DHRow], q: Array, convention: str, base: Array | None = None,
               tool: Array | None = None) -> tuple[Array, Array]:
    """TCP poses ``(K, 4, 4)`` and DH frames ``(K, n_rows + 1, 4, 4)`` for ``q`` (K, n_rows):
    ``base @ prod T_i(q_i) @ tool`` and ``base @ T_1 ... T_i``."""
    base = np.eye(4) if base is None else base
    tool = np.eye(4) if tool is None else tool
    tcp = np.empty((q.shape[0], 4, 4))
    frames = np.empty((q.shape[0], len(rows) + 1, 4, 4))
    for s in range(q.shape[0]):
        t = base.copy()
        frames[s, 0] = t
        for i, row in enumerate(rows):
            t = t @ row_transform(row, float(q[s, i]), convention)
            frames[s, i + 1] = t
        tcp[s] = t @ tool
    return tcp, frames


class DHProductReference:
    """The DH product as a reference: TCP poses and the DH frames ``dh_0`` ... ``dh_n``."""

    label = "dh-product"

    def __init__(self, rows: Sequence[DHRow], convention: str, base: Array | None = None,
                 tool: Array | None = None, frame_names: Sequence[str] = ()) -> None:
        self.rows = tuple(rows)
        self.convention = convention_name(convention)
        self.base = base
        self.tool = tool
        known = {f"dh_{i}" for i in range(len(self.rows) + 1)}
        self.frame_names = [n for n in frame_names if n in known]

    def evaluate(self, q: Array, *, jacobian: bool = True) -> ReferenceResult:
        tcp, frames = dh_product(self.rows, q, self.convention, self.base, self.tool)
        return ReferenceResult(tcp, {n: frames[:, int(n[3:])] for n in self.frame_names})


def pinocchio_model_from_dh(rows: Sequence[DHRow], convention: str,
                            base: Array | None = None, tool: Array | None = None,
                            joint_names: Sequence[str] | None = None) -> pin.Model:
    """A Pinocchio model of the DH chain built with ``addJoint`` and ``SE3`` placements.

    Every joint turns or slides along its own local z (``JointModelRZ`` / ``JointModelPZ``);
    the fixed part of each row goes into the placement of the next joint, a row's joint
    value map (sign, offset) goes into the placement (offset) and the joint (sign: the axis
    is -z), the TCP is the operational frame ``"tcp"`` on the last joint and DH frame
    ``dh_i`` an operational frame on joint ``i``.
    """
    conv = convention_name(convention)
    names = list(joint_names) if joint_names is not None else [
        r.name or f"joint{i + 1}" for i, r in enumerate(rows)]
    model = pin.Model()
    parent = 0
    tail = np.eye(4) if base is None else np.asarray(base, dtype=float)
    frames = [("dh_0", 0, tail)]
    axis = np.array([0.0, 0.0, 1.0])
    for i, (row, name) in enumerate(zip(rows, names)):
        lead = np.eye(4) if conv == "standard" else _rx(row.alpha) @ _tx(row.a)
        if row.prismatic:
            lead = lead @ _rz(row.theta) @ _tz(row.d + row.offset)
            after = _tx(row.a) @ _rx(row.alpha) if conv == "standard" else np.eye(4)
            joint: Any = pin.JointModelPrismaticUnaligned(row.sign * axis)
        else:
            lead = lead @ _rz(row.theta + row.offset)
            after = (_tz(row.d) @ _tx(row.a) @ _rx(row.alpha) if conv == "standard"
                     else _tz(row.d))
            joint = pin.JointModelRevoluteUnaligned(row.sign * axis)
        parent = model.addJoint(parent, joint, pin.SE3(tail @ lead), name)
        frames.append((f"dh_{i + 1}", parent, after))
        tail = after
    for fname, joint_id, placement in frames:
        model.addFrame(pin.Frame(fname, joint_id, 0, pin.SE3(placement),
                                 pin.FrameType.OP_FRAME))
    placement = tail if tool is None else tail @ np.asarray(tool, dtype=float)
    model.addFrame(pin.Frame("tcp", parent, 0, pin.SE3(placement), pin.FrameType.OP_FRAME))
    return model


# -- reading DH rows from a source file ---------------------------------------------------


def rows_from_dicts(raw: Sequence[Mapping[str, Any]], *, length_scale: float = 1.0,
                    angle_scale: float = 1.0) -> list[DHRow]:
    """DH rows from the mappings of a DH table file (``docs/converters.md``): keys ``a``,
    ``alpha``, ``d``, ``theta``, ``type`` (``"R"``/``"P"``), optional ``offset`` (in the
    joint's unit), ``flip`` and ``name``; values in the file's units, scaled to SI here."""
    out = []
    for i, r in enumerate(raw):
        prismatic = str(r.get("type", "R")).upper() == "P"
        out.append(DHRow(
            theta=float(r.get("theta", 0.0)) * angle_scale,
            d=float(r.get("d", 0.0)) * length_scale,
            a=float(r.get("a", 0.0)) * length_scale,
            alpha=float(r.get("alpha", 0.0)) * angle_scale,
            prismatic=prismatic,
            name=str(r.get("name", f"joint{i + 1}")),
            sign=-1.0 if r.get("flip", False) else 1.0,
            offset=float(r.get("offset", 0.0)) * (length_scale if prismatic else angle_scale),
        ))
    return out
