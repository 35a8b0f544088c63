"""Measurement files for ``r3kin calibrate`` and ``r3kin compare``: CSV or JSON.

Joint values are in the table's declared units (its angle unit for rotary joints, its
length unit for telescope joints), positions in its length unit; orientations are unit
quaternions ``(qw, qx, qy, qz)``, scalar first, of the measured TCP frame in the CCR.

CSV (``.csv``; ``#`` starts a comment line; the header names the columns, in any order)::

    # UR5 on the laser tracker, 2026-12-17
    shoulder_pan_joint,shoulder_lift_joint,elbow_joint,wrist_1_joint,wrist_2_joint,wrist_3_joint,x,y,z,qw,qx,qy,qz
    0.1,-1.2,1.0,0.3,0.2,0.0,0.41,0.12,0.35,0.5,0.5,-0.5,0.5

Without the four ``q*`` columns every row is a position-only measurement (a point fixed to
the flange). JSON (``.json``)::

    {"format": "r3kin-measurements/1",
     "joints": ["shoulder_pan_joint", ...],          # optional, default the table's order
     "samples": [{"q": [...], "position": [x, y, z], "quaternion": [qw, qx, qy, qz]}, ...]}

Every problem raises :class:`MeasurementError` naming the file, the line (CSV) or sample
(JSON) and the column or key.
"""

from __future__ import annotations

import csv
import difflib
import io
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .calibration.rigid import matrix_from_quat, quat_from_matrix
from .calibration.solver import Measurements
from .errors import InputError
from .fileio import write_atomic
from .robot import Robot

FORMAT = "r3kin-measurements/1"
POSITION = ("x", "y", "z")
QUATERNION = ("qw", "qx", "qy", "qz")
#: How far a quaternion may be from unit length (it is normalised within this).
QUAT_TOLERANCE = 1e-3


class MeasurementError(InputError):
    """A measurement file that cannot be used; names the file, line and column."""

    def __init__(self, message: str, *, file: str = "<string>", line: int | None = None,
                 column: str | None = None, sample: int | None = None) -> None:
        self.detail, self.file, self.line, self.column, self.sample = (
            message, file, line, column, sample)
        where = [file]
        if line is not None:
            where.append(f"line {line}")
        if sample is not None:
            where.append(f"sample {sample}")
        if column is not None:
            where.append(f"column {column!r}")
        super().__init__(": ".join(where) + ": " + message)


def load_measurements(path: str | os.PathLike[str], robot: Robot) -> Measurements:
    """Read a ``.csv`` or ``.json`` measurement file for ``robot`` (values -> SI)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MeasurementError(f"cannot read file: {exc}", file=str(p)) from None
    kind = "json" if p.suffix.lower() == ".json" else "csv"
    return parse_measurements(text, robot, file=str(p), kind=kind)


def parse_measurements(text: str, robot: Robot, *, file: str = "<string>",
                       kind: str = "csv") -> Measurements:
    """Parse measurement text (``kind`` ``"csv"`` or ``"json"``) for ``robot``."""
    if kind == "json":
        raw = _parse_json(text, robot, file)
    elif kind == "csv":
        raw = _parse_csv(text, robot, file)
    else:
        raise InputError(f"Expected kind 'csv' or 'json', got {kind!r}")
    q, pos, quat = raw
    if len(q) == 0:
        raise MeasurementError("no measurements in the file", file=file)
    scale = np.array([robot.table.units.joint_scale(j.kind) for j in robot.table.joints])
    ls = robot.table.units.length_scale
    rot = None if quat is None else matrix_from_quat(quat)
    return Measurements(q * scale, pos * ls, rot)


def _number(cell: Any, file: str, **where: Any) -> float:
    if isinstance(cell, bool) or not isinstance(cell, (int, float, str)):
        raise MeasurementError(f"expected a number, got {cell!r}", file=file, **where)
    try:
        x = float(cell)
    except ValueError:
        raise MeasurementError(f"expected a number, got {cell!r}", file=file, **where) from None
    if not math.isfinite(x):
        raise MeasurementError(f"expected a finite number, got {cell!r}", file=file, **where)
    return x


def _check_quat(qv: list[float], file: str, **where: Any) -> None:
    n = math.sqrt(sum(v * v for v in qv))
    if abs(n - 1.0) > QUAT_TOLERANCE:
        raise MeasurementError(f"quaternion {qv} has norm {n:.6g}, not 1 (tolerance "
                               f"{QUAT_TOLERANCE:g}); orientations are unit quaternions "
                               "(qw, qx, qy, qz)", file=file, **where)


def _parse_csv(text: str, robot: Robot, file: str
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines())
             if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise MeasurementError("no header line (joint names, x, y, z[, qw, qx, qy, qz])",
                               file=file)
    try:
        rows = list(csv.reader(io.StringIO("\n".join(ln for _, ln in lines))))
    except csv.Error as exc:
        raise MeasurementError(f"not valid CSV: {exc}", file=file) from None
    if len(rows) != len(lines):  # a quoted field spanning lines
        raise MeasurementError("a quoted field spans several lines", file=file)
    header_line, header = lines[0][0], [h.strip() for h in rows[0]]
    joints = list(robot.joint_names)
    allowed = [*joints, *POSITION, *QUATERNION]
    for h in header:
        if h not in allowed:
            close = difflib.get_close_matches(h, allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise MeasurementError(f"unknown column{hint} (expected the joints "
                                   f"{', '.join(joints)}, then x, y, z and optionally qw, "
                                   "qx, qy, qz)", file=file, line=header_line, column=h)
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise MeasurementError("duplicate column", file=file, line=header_line, column=dup)
    for need in (*joints, *POSITION):
        if need not in header:
            raise MeasurementError("missing column", file=file, line=header_line, column=need)
    has_q = [h in header for h in QUATERNION]
    if any(has_q) and not all(has_q):
        missing = QUATERNION[has_q.index(False)]
        raise MeasurementError("an orientation needs all of qw, qx, qy, qz", file=file,
                               line=header_line, column=missing)
    col = {h: i for i, h in enumerate(header)}
    qs, ps, quats = [], [], []
    for (lineno, _), cells in zip(lines[1:], rows[1:]):
        if len(cells) != len(header):
            raise MeasurementError(f"expected {len(header)} cells, got {len(cells)}",
                                   file=file, line=lineno)
        def get(name: str, cells: list[str] = cells, lineno: int = lineno) -> float:
            return _number(cells[col[name]].strip(), file, line=lineno, column=name)
        qs.append([get(j) for j in joints])
        ps.append([get(a) for a in POSITION])
        if all(has_q):
            qv = [get(a) for a in QUATERNION]
            _check_quat(qv, file, line=lineno, column="qw")
            quats.append(qv)
    return (np.array(qs, dtype=float).reshape(-1, len(joints)),
            np.array(ps, dtype=float).reshape(-1, 3),
            np.array(quats, dtype=float).reshape(-1, 4) if all(has_q) else None)


def _parse_json(text: str, robot: Robot, file: str
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise MeasurementError(f"not valid JSON: {exc.msg} (column {exc.colno})", file=file,
                               line=exc.lineno) from None
    except RecursionError:
        raise MeasurementError("not valid JSON: nested too deeply", file=file) from None
    if not isinstance(doc, dict):
        raise MeasurementError("expected a JSON object with 'samples'", file=file)
    for key in doc:
        if key not in ("format", "joints", "samples", "units", "notes"):
            raise MeasurementError("unknown key; expected format, joints, samples, notes",
                                   file=file, column=str(key))
    if doc.get("format", FORMAT) != FORMAT:
        raise MeasurementError(f"unsupported format {doc.get('format')!r}; expected "
                               f"{FORMAT!r}", file=file, column="format")
    if "units" in doc and doc["units"] != {"length": robot.table.units.length,
                                           "angle": robot.table.units.angle}:
        raise MeasurementError(f"units {doc['units']!r} differ from the table's "
                               f"{robot.table.units.length}/{robot.table.units.angle}",
                               file=file, column="units")
    table_joints = list(robot.joint_names)
    names = doc.get("joints", table_joints)
    if (not isinstance(names, list) or sorted(map(str, names)) != sorted(table_joints)
            or len(set(map(str, names))) != len(names)):
        raise MeasurementError(f"'joints' must list each of the table's joints once: "
                               f"{', '.join(table_joints)}", file=file, column="joints")
    order = [names.index(j) for j in table_joints]
    samples = doc.get("samples")
    if not isinstance(samples, list):
        raise MeasurementError("expected a list 'samples'", file=file, column="samples")
    qs, ps, quats = [], [], []
    with_rot: bool | None = None
    for i, s in enumerate(samples):
        where: dict[str, Any] = {"sample": i + 1}
        if not isinstance(s, dict):
            raise MeasurementError("a sample must be an object", file=file, **where)
        for key in s:
            if key not in ("q", "position", "quaternion"):
                raise MeasurementError("unknown key; expected q, position, quaternion",
                                       file=file, column=str(key), **where)
        vals = {}
        for key, n in (("q", len(table_joints)), ("position", 3), ("quaternion", 4)):
            if key not in s:
                if key != "quaternion":
                    raise MeasurementError("missing", file=file, column=key, **where)
                continue
            v = s[key]
            if not isinstance(v, list) or len(v) != n:
                raise MeasurementError(f"expected a list of {n} numbers, got {v!r}",
                                       file=file, column=key, **where)
            vals[key] = [_number(x, file, column=key, **where) for x in v]
        rot = "quaternion" in vals
        if with_rot is None:
            with_rot = rot
        elif rot != with_rot:
            raise MeasurementError("every sample has a quaternion, or none does",
                                   file=file, column="quaternion", **where)
        qs.append([vals["q"][k] for k in order])
        ps.append(vals["position"])
        if rot:
            _check_quat(vals["quaternion"], file, column="quaternion", **where)
            quats.append(vals["quaternion"])
    return (np.array(qs, dtype=float).reshape(-1, len(table_joints)),
            np.array(ps, dtype=float).reshape(-1, 3),
            np.array(quats, dtype=float).reshape(-1, 4) if with_rot else None)


def format_csv(robot: Robot, q: ArrayLike, poses_or_points: ArrayLike | None = None, *,
               comment: str = "") -> str:
    """CSV text for ``q`` (M, dof, SI) and poses (M, 4, 4) or points (M, 3) (SI), in the
    table's units; with ``poses_or_points=None`` only the joint columns (a plan)."""
    qa = np.atleast_2d(np.asarray(q, dtype=float))
    values = robot.from_si(qa)
    ls = robot.table.units.length_scale
    head = list(robot.joint_names)
    cols = [values]
    if poses_or_points is not None:
        m = np.asarray(poses_or_points, dtype=float)
        if m.ndim == 3:
            head += [*POSITION, *QUATERNION]
            cols += [m[:, :3, 3] / ls, quat_from_matrix(m[:, :3, :3])]
        else:
            head += list(POSITION)
            cols.append(m / ls)
    data = np.concatenate(cols, axis=1)
    out = io.StringIO()
    for line in comment.splitlines():
        out.write(f"# {line}\n")
    w = csv.writer(out, lineterminator="\n")
    w.writerow(head)
    for row in data:
        w.writerow([repr(float(v)) for v in row])
    return out.getvalue()


def save_csv(path: str | os.PathLike[str], robot: Robot, q: ArrayLike,
             poses_or_points: ArrayLike | None = None, *, comment: str = "") -> None:
    """Write :func:`format_csv` to ``path`` atomically."""
    write_atomic(path, format_csv(robot, q, poses_or_points, comment=comment))


__all__: Sequence[str] = ("FORMAT", "MeasurementError", "format_csv", "load_measurements",
                          "parse_measurements", "save_csv")
