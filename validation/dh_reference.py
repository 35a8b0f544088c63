"""Independent DH references: the textbook DH product, and a Pinocchio model built from it.

Written from the DH definitions, not from r3kin's converter, so that a converter bug cannot
hide in both sides of the comparison.

Conventions (joint value ``q`` added to the row's ``theta`` for a revolute joint, to its
``d`` for a prismatic one; angles in rad, lengths in m):

* ``"standard"`` (distal, Denavit-Hartenberg 1955): ``T_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)``.
* ``"modified"`` (proximal, Craig): ``T_i = Rx(alpha) Tx(a) Rz(theta) Tz(d)``, where the
  row's ``a``/``alpha`` are those of the previous link.

The TCP is ``base @ T_1 ... T_n @ tool``.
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
    theta = row.theta + (0.0 if row.prismatic else value)
    d = row.d + (value if row.prismatic else 0.0)
    if convention_name(convention) == "standard":
        return _rz(theta) @ _tz(d) @ _tx(row.a) @ _rx(row.alpha)
    return _rx(row.alpha) @ _tx(row.a) @ _rz(theta) @ _tz(d)


def dh_product(rows: Sequence[DHRow], q: Array, convention: str, base: Array | None = None,
               tool: Array | None = None) -> Array:
    """TCP poses ``(K, 4, 4)`` for ``q`` (K, n_rows): ``base @ prod T_i(q_i) @ tool``."""
    base = np.eye(4) if base is None else base
    tool = np.eye(4) if tool is None else tool
    out = np.empty((q.shape[0], 4, 4))
    for s in range(q.shape[0]):
        t = base.copy()
        for i, row in enumerate(rows):
            t = t @ row_transform(row, float(q[s, i]), convention)
        out[s] = t @ tool
    return out


class DHProductReference:
    """The DH product as a reference: TCP poses only."""

    label = "dh-product"

    def __init__(self, rows: Sequence[DHRow], convention: str, base: Array | None = None,
                 tool: Array | None = None) -> None:
        self.rows = tuple(rows)
        self.convention = convention_name(convention)
        self.base = base
        self.tool = tool

    def evaluate(self, q: Array, *, jacobian: bool = True) -> ReferenceResult:
        return ReferenceResult(dh_product(self.rows, q, self.convention, self.base, self.tool))


def pinocchio_model_from_dh(rows: Sequence[DHRow], convention: str,
                            base: Array | None = None, tool: Array | None = None,
                            joint_names: Sequence[str] | None = None) -> pin.Model:
    """A Pinocchio model of the DH chain built with ``addJoint`` and ``SE3`` placements.

    Every joint turns or slides along its own local z (``JointModelRZ`` / ``JointModelPZ``);
    the fixed part of each row goes into the placement of the next joint, and the TCP is the
    operational frame ``"tcp"`` on the last joint.
    """
    conv = convention_name(convention)
    names = list(joint_names) if joint_names is not None else [
        r.name or f"joint{i + 1}" for i, r in enumerate(rows)]
    model = pin.Model()
    parent = 0
    tail = np.eye(4) if base is None else np.asarray(base, dtype=float)
    for row, name in zip(rows, names):
        lead = np.eye(4) if conv == "standard" else _rx(row.alpha) @ _tx(row.a)
        if row.prismatic:
            lead = lead @ _rz(row.theta) @ _tz(row.d)
            after = _tx(row.a) @ _rx(row.alpha) if conv == "standard" else np.eye(4)
            joint: Any = pin.JointModelPZ()
        else:
            lead = lead @ _rz(row.theta)
            after = (_tz(row.d) @ _tx(row.a) @ _rx(row.alpha) if conv == "standard"
                     else _tz(row.d))
            joint = pin.JointModelRZ()
        parent = model.addJoint(parent, joint, pin.SE3(tail @ lead), name)
        tail = after
    placement = tail if tool is None else tail @ np.asarray(tool, dtype=float)
    model.addFrame(pin.Frame("tcp", parent, 0, pin.SE3(placement), pin.FrameType.OP_FRAME))
    return model


# -- reading DH rows from a source file ---------------------------------------------------

_KEYS = {
    "theta": ("theta", "offset", "theta_offset"),
    "d": ("d",),
    "a": ("a", "r"),
    "alpha": ("alpha",),
}


def rows_from_dicts(raw: Sequence[Mapping[str, Any]], *, length_scale: float = 1.0,
                    angle_scale: float = 1.0) -> list[DHRow]:
    """DH rows from mappings with keys ``theta d a alpha`` and ``type``/``joint`` (revolute or
    prismatic) and an optional ``name``; values scaled to SI by the given factors."""
    out = []
    for i, r in enumerate(raw):
        vals: dict[str, float] = {}
        for key, names in _KEYS.items():
            found = next((r[n] for n in names if n in r), 0.0)
            vals[key] = float(found) * (angle_scale if key in ("theta", "alpha") else length_scale)
        kind = str(r.get("type", r.get("joint", r.get("kind", "revolute")))).lower()
        if kind not in ("revolute", "rotary", "r", "prismatic", "telescope", "p"):
            kind = "revolute"
        name = str(r.get("name", r.get("joint_name", f"joint{i + 1}")))
        out.append(DHRow(vals["theta"], vals["d"], vals["a"], vals["alpha"],
                         kind in ("prismatic", "telescope", "p"), name))
    return out
