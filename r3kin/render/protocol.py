"""Reading a motion protocol (the CSV / JSON that ``r3kin path`` writes), numpy only.

CSV columns: ``step``, ``time`` (s), one ``q:<joint name>`` per joint in the table's
declared units, ``tcp_x``, ``tcp_y``, ``tcp_z`` and ``deviation`` in the table's declared
length unit. JSON: ``{"robot", "units", "joint_names", "steps": [{"step", "time", "q",
"tcp", "deviation"}]}`` where ``units`` (``{"length": ..., "angle": ...}``) overrides the
table's units when given. Everything is returned in SI.
"""

from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..table import ANGLE_UNITS, LENGTH_UNITS
from .projection import Array

if TYPE_CHECKING:
    from ..robot import Robot


class ProtocolError(ValueError):
    """A motion protocol that cannot be read; the message names the file."""


@dataclass(frozen=True)
class MotionProtocol:
    """A motion protocol in SI.

    step : (N,) step numbers; time : (N,) seconds; q : (N, dof) joint values (rad, m) in the
    robot's joint order; tcp : (N, 3) protocol TCP positions (m) or None; deviation : (N,)
    target/actual deviation (m) or None.
    """

    step: Array
    time: Array
    q: Array
    tcp: Array | None
    deviation: Array | None

    def __len__(self) -> int:
        return int(self.q.shape[0])


def _scales(robot: Robot, units: dict[str, Any] | None) -> tuple[Array, float]:
    """Per-joint SI scale and the length scale for the protocol's numbers."""
    tu = robot.table.units
    length = tu.length if not units else str(units.get("length", tu.length))
    angle = tu.angle if not units else str(units.get("angle", tu.angle))
    if length not in LENGTH_UNITS or angle not in ANGLE_UNITS:
        raise ProtocolError(f"unsupported units {units!r}")
    ls, ang = LENGTH_UNITS[length], ANGLE_UNITS[angle]
    scale = np.array([ang if j.kind == "rotary" else ls for j in robot.table.joints])
    return scale, ls


def read_protocol(path: str | os.PathLike[str], robot: Robot) -> MotionProtocol:
    """Read a ``.csv`` or ``.json`` motion protocol for ``robot`` (joint columns by name)."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such motion protocol")
    try:
        if p.suffix.lower() == ".json":
            return _read_json(p, robot)
        return _read_csv(p, robot)
    except ProtocolError as exc:
        raise ProtocolError(f"{p}: {exc}") from None
    except (KeyError, TypeError, ValueError) as exc:
        raise ProtocolError(f"{p}: not a motion protocol ({exc})") from None


def _read_csv(p: Path, robot: Robot) -> MotionProtocol:
    with p.open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
        header = list(rows[0].keys()) if rows else []
    if not rows:
        raise ProtocolError("no steps")
    missing = [f"q:{n}" for n in robot.joint_names if f"q:{n}" not in header]
    if missing:
        raise ProtocolError(f"missing joint column(s) {', '.join(missing)} for robot "
                            f"{robot.name!r}")
    scale, ls = _scales(robot, None)
    q = np.array([[float(r[f"q:{n}"]) for n in robot.joint_names] for r in rows]) * scale
    step = np.array([float(r.get("step") or i) for i, r in enumerate(rows)])
    time = np.array([float(r.get("time") or "nan") for r in rows])
    tcp = None
    if all(c in header for c in ("tcp_x", "tcp_y", "tcp_z")):
        tcp = np.array([[float(r[c]) for c in ("tcp_x", "tcp_y", "tcp_z")] for r in rows]) * ls
    dev = None
    if "deviation" in header and all((r["deviation"] or "").strip() for r in rows):
        dev = np.array([float(r["deviation"]) for r in rows]) * ls
    return _checked(MotionProtocol(step, time, q, tcp, dev))


def _read_json(p: Path, robot: Robot) -> MotionProtocol:
    doc = json.loads(p.read_text(encoding="utf-8"))
    steps = doc["steps"]
    if not steps:
        raise ProtocolError("no steps")
    names = list(doc.get("joint_names") or robot.joint_names)
    if sorted(names) != sorted(robot.joint_names):
        raise ProtocolError(f"joint names {names} do not match robot {robot.name!r} "
                            f"{list(robot.joint_names)}")
    order = [names.index(n) for n in robot.joint_names]
    scale, ls = _scales(robot, doc.get("units"))
    q = np.array([[float(s["q"][i]) for i in order] for s in steps]) * scale
    step = np.array([float(s.get("step", i)) for i, s in enumerate(steps)])
    time = np.array([float(s.get("time", math.nan)) for s in steps])
    tcp = (np.array([[float(v) for v in s["tcp"]] for s in steps]) * ls
           if all(s.get("tcp") is not None for s in steps) else None)
    dev = (np.array([float(s["deviation"]) for s in steps]) * ls
           if all(s.get("deviation") is not None for s in steps) else None)
    return _checked(MotionProtocol(step, time, q, tcp, dev))


def _checked(m: MotionProtocol) -> MotionProtocol:
    if not np.all(np.isfinite(m.q)):
        raise ProtocolError("non-finite joint value")
    if m.tcp is not None and m.tcp.shape != (len(m), 3):
        raise ProtocolError("tcp must have 3 components per step")
    return m
