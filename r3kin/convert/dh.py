"""Denavit-Hartenberg tables -> NVO tables (``from_dh``), and the DH table file (TOML).

Row ``i`` holds ``a``, ``alpha``, ``d``, ``theta`` (m, rad) and ``type`` (``"R"`` or ``"P"``),
optionally ``offset`` (default 0), ``flip`` (default False) and ``qlim`` (``[lo, hi]``,
bounds of ``q``). The joint value ``v = (-q if flip else q) + offset`` is added to ``theta``
(R rows) or ``d`` (P rows).

* standard:  ``T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``;
* modified (Craig): ``T_i = Rx(alpha_i) Tx(a_i) Rz(theta_i) Tz(d_i)``, row ``i`` holding the
  ``alpha`` and ``a`` of the link before it.

FK = ``base T_1 ... T_n tool``. The CCR is the frame ``base`` is given in; point A is the
origin of ``base``; the table's mechanical zero is ``v = 0`` for every row, so the NVO joint
value is ``+-(sign_flip * q + offset)`` (the table records sign and offset). DH frame ``i``
(after ``T_i``) becomes the table frame ``dh_i`` (``dh_0`` = base).
"""

from __future__ import annotations

import difflib
import math
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..robot import Robot
from ..table import ANGLE_UNITS, LENGTH_UNITS, TableError
from ..tablefile import not_text
from .compact import Array, Axis, FrameSpec, Waypoint, build_table

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 only
    import tomli as tomllib

CONVENTIONS = ("standard", "modified")
DH_FORMAT = "r3kin-dh/1"
_ROW_KEYS = ("a", "alpha", "d", "theta", "type", "offset", "flip", "qlim", "name")
_TOP_KEYS = ("format", "name", "title", "convention", "units", "base", "tool", "rows", "notes")


def _rz(t: float) -> Array:
    c, s = math.cos(t), math.sin(t)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def _rx(t: float) -> Array:
    c, s = math.cos(t), math.sin(t)
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def _tz(d: float) -> Array:
    m = np.eye(4)
    m[2, 3] = d
    return m


def _tx(a: float) -> Array:
    m = np.eye(4)
    m[0, 3] = a
    return m


def _number(row: Mapping[str, Any], key: str, i: int, default: float | None = None) -> float:
    if key not in row:
        if default is None:
            raise TableError(f"DH row {i + 1}: missing {key!r}", field=key)
        return default
    v = row[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not _finite(v):
        raise TableError(f"DH row {i + 1}: {key!r} must be a finite number, got {v!r}",
                         field=key)
    return float(v)


def _finite(v: float) -> bool:
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an integer beyond the float range
        return False


def _unknown(key: str, allowed: Sequence[str]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1)
    return (f"unknown key {key!r}; did you mean {close[0]!r}?" if close
            else f"unknown key {key!r}; expected {', '.join(allowed)}")


def _pose(m: ArrayLike | None, what: str) -> Array:
    if m is None:
        return np.eye(4)
    a = np.asarray(m, dtype=float)
    if a.shape != (4, 4) or not np.all(np.isfinite(a)):
        raise ValueError(f"Expected `{what}` to be a finite (4, 4) pose, got shape {a.shape}")
    r = a[:3, :3]
    if np.max(np.abs(r.T @ r - np.eye(3))) > 1e-9 or np.linalg.det(r) < 0:
        raise ValueError(f"Expected the rotation of `{what}` to be orthonormal and right-handed")
    return a


def from_dh(
    rows: Sequence[Mapping[str, Any]],
    convention: str = "standard",
    base: ArrayLike | None = None,
    tool: ArrayLike | None = None,
    *,
    name: str = "",
    title: str = "",
    source: Mapping[str, Any] | None = None,
) -> Robot:
    """The NVO table of a DH chain (SI: m, rad), as a Robot; joint order = row order.

    Parameters
    ----------
    rows : one mapping per joint (see the module docstring); ``name`` optionally names the
        joint (default ``joint<i>``).
    convention : ``"standard"`` or ``"modified"`` (Craig).
    base, tool : (4, 4) poses; default identity.

    Raises
    ------
    TableError : a row with a missing or bad key (the message names the row and key).
    ValueError : an unknown convention or a bad base/tool pose.
    """
    if convention not in CONVENTIONS:
        raise ValueError(f"Expected `convention` to be 'standard' or 'modified', got "
                         f"{convention!r}")
    if not rows:
        raise TableError("a DH table needs at least one row", field="rows")
    t = _pose(base, "base")
    tool_pose = _pose(tool, "tool")
    steps: list[Axis | Waypoint] = []
    names: set[str] = set()
    for i, row in enumerate(rows):
        if not isinstance(row, Mapping):
            raise TableError(f"DH row {i + 1} must be a mapping, got {type(row).__name__}")
        unknown = [k for k in row if k not in _ROW_KEYS]
        if unknown:
            raise TableError(f"DH row {i + 1}: {_unknown(str(unknown[0]), _ROW_KEYS)}",
                             field=str(unknown[0]))
        a, alpha = _number(row, "a", i), _number(row, "alpha", i)
        d, theta = _number(row, "d", i), _number(row, "theta", i)
        offset = _number(row, "offset", i, 0.0)
        kind = row.get("type")
        if kind not in ("R", "P"):
            raise TableError(f"DH row {i + 1}: type must be 'R' or 'P', got {kind!r}",
                             field="type")
        flip = row.get("flip", False)
        if not isinstance(flip, bool):
            raise TableError(f"DH row {i + 1}: flip must be true or false, got {flip!r}",
                             field="flip")
        qlim = row.get("qlim")
        limits = None
        if qlim is not None:
            if (not isinstance(qlim, (list, tuple)) or len(qlim) != 2
                    or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                               for v in qlim) or float(qlim[0]) > float(qlim[1])):
                raise TableError(f"DH row {i + 1}: qlim must be [lower, upper] with lower <= "
                                 f"upper, got {qlim!r}", field="qlim")
            limits = (float(qlim[0]), float(qlim[1]))
        jname = str(row.get("name", f"joint{i + 1}"))
        if jname in names:
            raise TableError(f"DH row {i + 1}: duplicate joint name {jname!r}", field="name")
        names.add(jname)
        if convention == "standard":
            axis, pivot = t[:3, 2].copy(), t[:3, 3].copy()
            t_joint = t @ _rz(theta) @ _tz(d)
            t = t_joint @ _tx(a) @ _rx(alpha)
        else:
            t_pre = t @ _rx(alpha) @ _tx(a)
            axis, pivot = t_pre[:3, 2].copy(), t_pre[:3, 3].copy()
            t_joint = t_pre @ _rz(theta) @ _tz(d)
            t = t_joint
        del pivot  # the axis line runs through the joint's end point as well
        steps.append(Axis(jname, "rotary" if kind == "R" else "telescope", axis,
                          t_joint[:3, 3].copy(), limits, -1 if flip else 1, offset,
                          frame=FrameSpec(f"dh_{i + 1}", t[:3, :3].copy())
                          if convention == "modified" else None))
        if convention == "standard":
            steps.append(Waypoint(t[:3, 3].copy(), FrameSpec(f"dh_{i + 1}", t[:3, :3].copy())))
    tip = t @ tool_pose
    steps.append(Waypoint(tip[:3, 3].copy()))
    src = {"kind": "dh", "convention": convention, **(dict(source) if source else {})}
    table = build_table(
        _pose(base, "base")[:3, 3], steps, tip[:3, :3],
        base_frame=FrameSpec("dh_0", _pose(base, "base")[:3, :3]),
        name=name, title=title, source=src,
    )
    return Robot(table)


# -- the DH table file -----------------------------------------------------------------------
def _file_pose(raw: Any, what: str, length_scale: float) -> Array | None:
    """A (4, 4) pose from ``{position = [...], x = [...], y = [...], z = [...]}``."""
    if raw is None:
        return None
    if not isinstance(raw, Mapping):
        raise TableError(f"[{what}] must be a table with position and x, y, z axes", field=what)
    for key in raw:
        if key not in ("position", "x", "y", "z"):
            raise TableError(f"in [{what}]: {_unknown(key, ('position', 'x', 'y', 'z'))}",
                             field=f"{what}.{key}")
    m = np.eye(4)
    for i, key in enumerate("xyz"):
        if key in raw:
            m[:3, i] = _triple(raw[key], f"{what}.{key}")
    m[:3, 3] = _triple(raw.get("position", [0.0, 0.0, 0.0]), f"{what}.position") * length_scale
    return m


def _triple(v: Any, field: str) -> Array:
    if (not isinstance(v, list) or len(v) != 3
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and _finite(x)
                       for x in v)):
        raise TableError(f"expected [x, y, z] (three finite numbers), got {v!r}", field=field)
    return np.array([float(x) for x in v])


def load_dh_file(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a DH table file (TOML, ``docs/converters.md``): rows (SI), convention, base,
    tool, name, title. Raises :class:`TableError` naming the file."""
    p = Path(path)
    try:
        doc = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise TableError(f"cannot read file: {exc.strerror or exc}", file=str(p)) from exc
    except UnicodeDecodeError as exc:
        raise TableError(not_text(exc), file=str(p)) from None
    except tomllib.TOMLDecodeError as exc:
        raise TableError(f"not valid TOML: {exc}", file=str(p)) from exc
    try:
        for key in doc:
            if key not in _TOP_KEYS:
                raise TableError(_unknown(key, _TOP_KEYS), field=key)
        if doc.get("format", DH_FORMAT) != DH_FORMAT:
            raise TableError(f"unsupported format {doc.get('format')!r}; expected "
                             f"{DH_FORMAT!r}", field="format")
        units = doc.get("units", {})
        if not isinstance(units, Mapping):
            raise TableError("[units] must be a table with length and angle", field="units")
        length, angle = units.get("length", "m"), units.get("angle", "rad")
        if not isinstance(length, str) or not isinstance(angle, str) \
                or length not in LENGTH_UNITS or angle not in ANGLE_UNITS:
            raise TableError(f"unsupported units {length!r}/{angle!r}", field="units")
        ls, an = LENGTH_UNITS[length], ANGLE_UNITS[angle]
        convention = doc.get("convention")
        if convention not in CONVENTIONS:
            raise TableError(f"convention must be 'standard' or 'modified', got "
                             f"{convention!r}", field="convention")
        raw_rows = doc.get("rows")
        if not isinstance(raw_rows, list) or not raw_rows:
            raise TableError("needs a non-empty list 'rows'", field="rows")
        rows = []
        for i, r in enumerate(raw_rows):
            if not isinstance(r, Mapping):
                raise TableError(f"DH row {i + 1} must be an inline table", field="rows")
            prismatic = r.get("type") == "P"
            q_scale = ls if prismatic else an
            si = dict(r)
            for key, scale in (("a", ls), ("d", ls), ("alpha", an), ("theta", an),
                               ("offset", q_scale)):
                if key in si and isinstance(si[key], (int, float)) \
                        and not isinstance(si[key], bool):
                    si[key] = float(si[key]) * scale
            if isinstance(si.get("qlim"), list):
                si["qlim"] = [float(v) * q_scale if isinstance(v, (int, float))
                              and not isinstance(v, bool) else v for v in si["qlim"]]
            rows.append(si)
        return {
            "rows": rows,
            "convention": convention,
            "base": _file_pose(doc.get("base"), "base", ls),
            "tool": _file_pose(doc.get("tool"), "tool", ls),
            "name": str(doc.get("name", p.stem)),
            "title": str(doc.get("title", "")),
            "notes": str(doc.get("notes", "")),
        }
    except TableError as exc:
        raise exc.in_file(str(p)) from None


def source_file_name(path: Path) -> str:
    """``path`` relative to the checkout (``robots/dh/...``) when it lies there."""
    from ..catalog import robots_dir

    try:
        return path.resolve().relative_to(robots_dir().resolve().parent).as_posix()
    except (ValueError, FileNotFoundError):
        return str(path)


def from_dh_file(path: str | os.PathLike[str], *, name: str | None = None) -> Robot:
    """Convert a DH table file to a Robot whose ``source`` names the file and convention."""
    p = Path(path)
    doc = load_dh_file(p)
    source: dict[str, Any] = {"file": source_file_name(p)}
    if doc["notes"]:
        source["notes"] = doc["notes"]
    try:
        return from_dh(doc["rows"], doc["convention"], doc["base"], doc["tool"],
                       name=name if name is not None else doc["name"], title=doc["title"],
                       source=source)
    except TableError as exc:
        raise exc.in_file(str(p)) from None
    except ValueError as exc:
        raise TableError(str(exc), file=str(p)) from None
