"""The NVO table file: TOML that reads like the paper's tables (Fig. 2, Fig. 3).

A file looks like this (see ``robots/brodtmann-fig2.toml`` and ``docs/table-format.md``)::

    format = "r3kin-nvo/1"
    name = "brodtmann-fig2"
    title = "Articulated arm of Fig. 2"

    [units]
    length = "mm"
    angle = "deg"

    [source]
    kind = "paper"

    [base]
    position = [0.0, 0.0, 0.0]

    [tool]
    x = [1.0, 0.0, 0.0]
    y = [0.0, 1.0, 0.0]
    z = [0.0, 0.0, 1.0]

    [table]
    rows = [
      { segment = "A/B", nvo = [0.0, 0.0, 1.0], length = 150.0, motion = "rotary", joint = "A1" },
      { segment = "B/C", nvo = [0.0, 1.0, 0.0], length = 100.0, motion = "fixed" },
    ]

Loading validates everything before anything is returned; a :class:`TableError` names the
file, the row and the field. Saving writes floats with ``repr`` so that save -> load is exact.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .fileio import write_atomic
from .table import (
    Frame,
    JointSpec,
    Mimic,
    NvoTable,
    Row,
    TableError,
    Units,
    Where,
    point_label,
    segment_label,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python 3.10 only
    import tomli as tomllib

FORMAT = "r3kin-nvo/1"

_TOP_KEYS = ("format", "name", "title", "units", "source", "base", "tool", "table", "frame",
             "driver")
_DRIVER_KEYS = ("name", "motion", "limits")
_ROW_KEYS = ("segment", "nvo", "length", "motion", "joint", "limits", "sign", "offset", "mimic",
             "note")
_MIMIC_KEYS = ("joint", "multiplier", "offset")
_FRAME_KEYS = ("name", "point", "row", "x", "y", "z")


# -- reading ----------------------------------------------------------------------------
def load_table(path: str | os.PathLike[str]) -> NvoTable:
    """Read and validate an NVO table file (TOML). Raises :class:`TableError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise TableError(f"cannot read file: {exc.strerror or exc}", file=str(p)) from exc
    except UnicodeDecodeError as exc:
        raise TableError(not_text(exc), file=str(p)) from None
    return parse_table(text, file=str(p), default_name=p.stem)


def parse_table(text: str, *, file: str = "<string>", default_name: str = "") -> NvoTable:
    """Parse the TOML text of a table file; ``file`` is only used in error messages."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TableError(f"not valid TOML: {exc}", file=file) from exc
    try:
        return _from_document(doc, default_name)
    except TableError as exc:
        raise exc.in_file(file) from None


def _from_document(doc: Mapping[str, Any], default_name: str) -> NvoTable:
    _check_keys(doc, _TOP_KEYS, "the file")
    fmt = doc.get("format", FORMAT)
    if fmt != FORMAT:
        raise TableError(f"unsupported format {fmt!r}; this r3kin reads {FORMAT!r}", field="format")
    units_doc = _table(doc.get("units", {}), "units")
    _check_keys(units_doc, ("length", "angle"), "[units]")
    units = Units(length=_string(units_doc.get("length", "m"), "units.length"),
                  angle=_string(units_doc.get("angle", "rad"), "units.angle"))
    source = _table(doc.get("source", {}), "source")
    for key, value in source.items():
        if isinstance(value, Mapping) or (
            isinstance(value, list) and any(isinstance(v, (Mapping, list)) for v in value)
        ):
            raise TableError("provenance entries are plain values or lists of them",
                             field=f"source.{key}")
    base_doc = _table(doc.get("base", {}), "base")
    _check_keys(base_doc, ("position",), "[base]")
    base = _vector(base_doc.get("position", [0.0, 0.0, 0.0]), "base.position")
    tool_doc = _table(doc.get("tool", {}), "tool")
    _check_keys(tool_doc, ("x", "y", "z"), "[tool]")
    tool = tuple(
        _vector(tool_doc.get(a, [1.0 * (a == b) for b in "xyz"]), f"tool.{a}") for a in "xyz"
    )
    table_doc = _table(doc.get("table"), "table")
    _check_keys(table_doc, ("rows",), "[table]")
    raw_rows = table_doc.get("rows")
    if not isinstance(raw_rows, list) or not raw_rows:
        raise TableError("[table] needs a non-empty list 'rows'", field="table.rows")
    rows = tuple(_row(k, r, units) for k, r in enumerate(raw_rows))
    frames = tuple(_frame(f, len(rows)) for f in _list_of_tables(doc.get("frame", []), "frame"))
    drivers = tuple(_driver(d) for d in _list_of_tables(doc.get("driver", []), "driver"))
    return NvoTable(
        drivers=drivers,
        rows=rows,
        units=units,
        base=base,
        tool_axes=tool,
        frames=frames,
        name=_string(doc.get("name", default_name), "name"),
        title=_string(doc.get("title", ""), "title"),
        source=dict(source),
    )


def _row(k: int, raw: Any, units: Units) -> Row:
    label = segment_label(k)
    where: Where = {"row": k, "label": label}
    if not isinstance(raw, Mapping):
        raise TableError("a row must be an inline table { ... }", **where)
    unknown = [key for key in raw if key not in _ROW_KEYS]
    if unknown:
        raise TableError(_unknown_message(unknown[0], _ROW_KEYS), field=unknown[0], **where)
    if "segment" in raw and raw["segment"] != label:
        raise TableError(
            f"segment {raw['segment']!r} is out of sequence: row {k + 1} is {label}",
            field="segment",
            **where,
        )
    for required in ("nvo", "length"):
        if required not in raw:
            raise TableError("missing", field=required, **where)
    try:
        nvo = _vector(raw["nvo"], "nvo")
        length = _number(raw["length"], "length")
    except TableError as exc:
        raise TableError(exc.detail, field=exc.field, **where) from None
    motion = raw.get("motion", "fixed")
    if not isinstance(motion, str):
        raise TableError(f"motion must be a string, got {motion!r}", field="motion", **where)
    kinds: list[str] = {
        "fixed": [],
        "rotary": ["rotary"],
        "telescope": ["telescope"],
        "rotary+telescope": ["rotary", "telescope"],
    }.get(motion, [])
    if motion not in ("fixed", "rotary", "telescope", "rotary+telescope"):
        raise TableError(
            f"unknown motion {motion!r}; expected fixed, rotary, telescope or rotary+telescope",
            field="motion",
            **where,
        )
    if not kinds:
        extra = [key for key in ("joint", "limits", "sign", "offset", "mimic") if key in raw]
        if extra:
            raise TableError(
                f"a fixed row takes no '{extra[0]}'; give a moving motion or remove it",
                field=extra[0],
                **where,
            )
        return Row(nvo, length, motion, (), _string(raw.get("note", ""), "note"))
    if "joint" not in raw:
        raise TableError(f"a {motion} row needs a joint name", field="joint", **where)
    joints = []
    combined = len(kinds) == 2
    for i, kind in enumerate(kinds):
        def pick(key: str, default: Any, i: int = i) -> Any:
            value = raw.get(key, [default] * len(kinds) if combined else default)
            if combined:
                if not isinstance(value, list) or len(value) != 2:
                    raise TableError(
                        f"a rotary+telescope row takes a pair [rotary, telescope], got {value!r}",
                        field=key,
                        **where,
                    )
                return value[i]
            return value

        name = pick("joint", None)
        if not isinstance(name, str):
            raise TableError(f"joint name must be a string, got {name!r}", field="joint", **where)
        lim = pick("limits", None)
        try:
            limits = _limits_value(lim)
            sign = pick("sign", 1)
            if isinstance(sign, bool) or sign not in (1, -1):
                raise TableError(f"sign must be 1 or -1, got {sign!r}", field="sign")
            offset = _number(pick("offset", 0.0), "offset")
            mimic = _mimic_value(pick("mimic", {}))
        except TableError as exc:
            raise TableError(exc.detail, field=exc.field, **where) from None
        joints.append(JointSpec(name, kind, limits, int(sign), offset,  # type: ignore[arg-type]
                                mimic))
    return Row(nvo, length, motion, tuple(joints), _string(raw.get("note", ""), "note"))


def _limits_value(lim: Any) -> tuple[float, float] | None:
    if lim is None or lim == []:
        return None
    if not isinstance(lim, list) or len(lim) != 2:
        raise TableError(f"limits must be [lower, upper], got {lim!r}", field="limits")
    lo, hi = (_number(v, "limits") for v in lim)
    if lo > hi:
        raise TableError(f"limits are inverted: lower {lo!r} > upper {hi!r}", field="limits")
    return (lo, hi)


def _mimic_value(raw: Any) -> Mimic | None:
    """``{ joint = "driver", multiplier = 1.0, offset = 0.0 }``; ``{}``: a free joint (the
    free half of a rotary+telescope pair)."""
    if not isinstance(raw, Mapping):
        raise TableError(f"mimic must be an inline table {{ joint = ..., multiplier = ..., "
                         f"offset = ... }}, got {raw!r}", field="mimic")
    if not raw:
        return None
    for key in raw:
        if key not in _MIMIC_KEYS:
            raise TableError(_unknown_message(key, _MIMIC_KEYS), field=f"mimic.{key}")
    if "joint" not in raw:
        raise TableError("mimic needs the driver's joint name", field="mimic.joint")
    driver = raw["joint"]
    if not isinstance(driver, str):
        raise TableError(f"expected a joint name, got {driver!r}", field="mimic.joint")
    return Mimic(driver, _number(raw.get("multiplier", 1.0), "mimic.multiplier"),
                 _number(raw.get("offset", 0.0), "mimic.offset"))


def _driver(raw: Mapping[str, Any]) -> JointSpec:
    """``[[driver]]``: a free joint that drives coupled rows only."""
    _check_keys(raw, _DRIVER_KEYS, "[[driver]]")
    name = _string(raw.get("name"), "driver.name")
    fld = f"driver {name!r}"
    motion = raw.get("motion")
    if motion not in ("rotary", "telescope"):
        raise TableError(f"motion must be \"rotary\" or \"telescope\", got {motion!r}",
                         field=fld)
    try:
        limits = _limits_value(raw.get("limits"))
    except TableError as exc:
        raise TableError(exc.detail, field=fld) from None
    return JointSpec(name, motion, limits)


def _frame(raw: Mapping[str, Any], n_rows: int) -> Frame:
    _check_keys(raw, _FRAME_KEYS, "[[frame]]")
    name = _string(raw.get("name"), "frame.name")
    fld = f"frame {name!r}"
    labels = {point_label(i): i for i in range(n_rows + 1)}
    rows = {segment_label(i): i for i in range(n_rows)} | {"base": -1}
    point = raw.get("point")
    if not isinstance(point, str) or point not in labels:
        raise TableError(f"point {point!r} is not a point of this table", field=fld)
    row = raw.get("row", "base")
    if not isinstance(row, str) or row not in rows:
        raise TableError(f"row {row!r} is not a segment of this table", field=fld)
    axes = tuple(_vector(raw.get(a, [1.0 * (a == b) for b in "xyz"]), f"{fld}.{a}") for a in "xyz")
    return Frame(name, labels[point], rows[row], axes)


# -- small typed readers ------------------------------------------------------------------
def _check_keys(doc: Mapping[str, Any], allowed: Sequence[str], where: str) -> None:
    for key in doc:
        if key not in allowed:
            raise TableError(f"in {where}: " + _unknown_message(key, allowed), field=key)


def not_text(exc: UnicodeDecodeError) -> str:
    """The message for a file that is not UTF-8 text (a binary file, another encoding)."""
    return (f"not a UTF-8 text file (byte 0x{exc.object[exc.start]:02x} at offset "
            f"{exc.start}); a table file is TOML text")


def _unknown_message(key: str, allowed: Sequence[str]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else f"; expected one of {', '.join(allowed)}"
    return f"unknown key {key!r}{hint}"


def _table(value: Any, name: str) -> Mapping[str, Any]:
    if value is None:
        raise TableError(f"missing section [{name}]", field=name)
    if not isinstance(value, Mapping):
        raise TableError(f"[{name}] must be a table", field=name)
    return value


def _list_of_tables(value: Any, name: str) -> list[Mapping[str, Any]]:
    if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
        raise TableError(f"[[{name}]] must be an array of tables", field=name)
    return value


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TableError(f"expected a number, got {value!r}", field=name)
    try:
        x = float(value)
    except OverflowError:  # an integer beyond the float range
        x = math.inf
    if not math.isfinite(x):
        raise TableError(f"expected a finite number, got {value!r}", field=name)
    return x


def _vector(value: Any, name: str) -> tuple[float, float, float]:
    if not isinstance(value, list) or len(value) != 3:
        raise TableError(f"expected [x, y, z], got {value!r}", field=name)
    x, y, z = (_number(v, name) for v in value)
    return (x, y, z)


def _string(value: Any, name: str) -> str:
    if not isinstance(value, str):
        raise TableError(f"expected a string, got {value!r}", field=name)
    return value


# -- writing ----------------------------------------------------------------------------
def _num(x: float) -> str:
    r = repr(float(x))
    return r if ("." in r or "e" in r or "n" in r) else r + ".0"


def _vec(v: Sequence[float]) -> str:
    return "[" + ", ".join(_num(x) for x in v) + "]"


def _str(s: str) -> str:
    return json.dumps(s, ensure_ascii=False)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return _num(v) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return _str(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to a table file")


def _row_fields(k: int, row: Row) -> list[tuple[str, str]]:
    fields = [
        ("segment", _str(segment_label(k))),
        ("nvo", _vec(row.nvo)),
        ("length", _num(row.length)),
        ("motion", _str(row.motion)),
    ]
    js = sorted(row.joints, key=lambda j: 0 if j.kind == "rotary" else 1)
    if len(js) == 1:
        j = js[0]
        fields.append(("joint", _str(j.name)))
        if j.limits is not None:
            fields.append(("limits", _vec(j.limits)))
        if j.sign != 1:
            fields.append(("sign", str(j.sign)))
        if j.offset != 0.0:
            fields.append(("offset", _num(j.offset)))
        if j.mimic is not None:
            fields.append(("mimic", _mimic_text(j.mimic)))
    elif len(js) == 2:
        fields.append(("joint", "[" + ", ".join(_str(j.name) for j in js) + "]"))
        if any(j.limits is not None for j in js):
            lims = ", ".join(_vec(j.limits) if j.limits is not None else "[]" for j in js)
            fields.append(("limits", f"[{lims}]"))
        if any(j.sign != 1 for j in js):
            fields.append(("sign", "[" + ", ".join(str(j.sign) for j in js) + "]"))
        if any(j.offset != 0.0 for j in js):
            fields.append(("offset", "[" + ", ".join(_num(j.offset) for j in js) + "]"))
        if any(j.mimic is not None for j in js):
            fields.append(("mimic", "[" + ", ".join(_mimic_text(j.mimic) for j in js) + "]"))
    if row.note:
        fields.append(("note", _str(row.note)))
    return fields


def _mimic_text(m: Mimic | None) -> str:
    if m is None:
        return "{}"
    return (f"{{ joint = {_str(m.joint)}, multiplier = {_num(m.multiplier)}, "
            f"offset = {_num(m.offset)} }}")


def format_table(table: NvoTable) -> str:
    """The TOML text of ``table``; :func:`parse_table` of it gives back an equal table."""
    out = [f'format = "{FORMAT}"']
    if table.name:
        out.append(f"name = {_str(table.name)}")
    if table.title:
        out.append(f"title = {_str(table.title)}")
    out += ["", "[units]", f"length = {_str(table.units.length)}",
            f"angle = {_str(table.units.angle)}"]
    if table.source:
        out += ["", "[source]"]
        out += [f"{_bare_key(k)} = {_value(v)}" for k, v in table.source.items()]
    out += ["", "[base]", f"position = {_vec(table.base)}", "", "[tool]"]
    out += [f"{a} = {_vec(v)}" for a, v in zip("xyz", table.tool_axes)]
    out += ["", "[table]", "rows = ["]
    all_fields = [_row_fields(k, r) for k, r in enumerate(table.rows)]
    # Align the leading columns so the rows read like the paper's table.
    widths: dict[str, int] = {}
    for fields in all_fields:
        for key, text in fields[:4]:
            widths[key] = max(widths.get(key, 0), len(text))
    for fields in all_fields:
        parts = []
        for i, (key, text) in enumerate(fields):
            cell = f"{key} = {text}"
            if i < 3:
                cell = f"{key} = {text},".ljust(len(key) + widths[key] + 4)
                parts.append(cell)
            else:
                parts.append(cell + ("," if i < len(fields) - 1 else ""))
        out.append("  { " + " ".join(parts) + " },")
    out.append("]")
    for d in table.drivers:
        out += ["", "[[driver]]", f"name = {_str(d.name)}", f"motion = {_str(d.kind)}"]
        if d.limits is not None:
            out.append(f"limits = {_vec(d.limits)}")
    for f in table.frames:
        out += ["", "[[frame]]", f"name = {_str(f.name)}", f"point = {_str(point_label(f.point))}",
                f"row = {_str(segment_label(f.after_row) if f.after_row >= 0 else 'base')}"]
        out += [f"{a} = {_vec(v)}" for a, v in zip("xyz", f.axes)]
    return "\n".join(out) + "\n"


def _bare_key(key: str) -> str:
    ok = key and all(c.isalnum() or c in "_-" for c in key)
    return key if ok else _str(key)


def save_table(table: NvoTable, path: str | os.PathLike[str]) -> None:
    """Write ``table`` to ``path`` atomically (a failed write leaves no partial file)."""
    write_atomic(path, format_table(table))
