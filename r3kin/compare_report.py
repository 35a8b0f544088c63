"""Writers for a :class:`~r3kin.calibration.compare.Comparison`: terminal text, Markdown,
JSON and JUnit XML (the formats of ``r3kin validate``). They compute nothing."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from .calibration.compare import Comparison, Item


def fmt(x: float | None) -> str:
    """An error figure: ``0`` when exact, else 2 significant digits."""
    if x is None or not np.isfinite(x):
        return "–"
    return "0" if x == 0.0 else f"{x:.1e}"


def _header(c: Comparison) -> list[str]:
    fit = ",".join(c.fit) if c.fit else "none (regression mode)"
    out = [f"r3kin compare: {c.a}  vs  {c.b}",
           f"{len(c.q)} configurations of A; fit: {fit}; limits {c.pos_tol:g} m, "
           f"{c.rot_tol:g} rad per item"]
    moved = [p for p in c.joints if p.a != p.b or p.sign != 1]
    if moved:
        out.append("joint map (A = B): " + ", ".join(
            f"{p.a} = {'-' if p.sign < 0 else ''}{p.b}" for p in c.joints))
    if c.fitted:
        out.append(f"fitted (A's units: {c.a_units[0]}, {c.a_units[1]}): " + ", ".join(
            f"{ch.name} {ch.value:+.9g}" for ch in c.fitted))
    out += [f"held: {h.describe()}" for h in c.held]
    out += [f"note: {n}" for n in c.notes]
    return out


def _row(c: Comparison, it: Item) -> dict[str, str]:
    return {"item": it.name, "where": it.note, "pos max (m)": fmt(it.max_position()),
            "pos RMS (m)": fmt(it.rms_position()),
            "rot max (rad)": fmt(it.max_rotation()) if it.rotation is not None else "–",
            "rot RMS (rad)": fmt(it.rms_rotation()) if it.rotation is not None else "–",
            "result": "PASS" if it.passed(c.pos_tol, c.rot_tol) else "FAIL"}


def _worst_q(c: Comparison, it: Item) -> list[float]:
    return [round(float(v), 12) for v in c.q[it.worst()]]


def verdict(c: Comparison) -> str:
    bad = [i for i in c.items if not i.passed(c.pos_tol, c.rot_tol)]
    if not bad:
        return f"PASS: {len(c.items)} of {len(c.items)} items within the limits ({c.seconds:.2f} s)"
    first = bad[0]
    return (f"FAIL: {len(bad)} of {len(c.items)} items over the limits; first failing: "
            f"{first.name} ({first.note}), max {fmt(first.max_position())} m"
            + (f" / {fmt(first.max_rotation())} rad" if first.rotation is not None else ""))


def to_text(c: Comparison) -> str:
    """The terminal report: header, one line per item, worst configuration, verdict."""
    rows = [_row(c, it) for it in c.items]
    cols = list(rows[0]) if rows else []
    widths = {k: max(len(k), *(len(r[k]) for r in rows)) for k in cols}
    out = _header(c)
    out.append("  ".join(k.ljust(widths[k]) if k in ("item", "where") else k.rjust(widths[k])
                         for k in cols))
    for r in rows:
        out.append("  ".join(r[k].ljust(widths[k]) if k in ("item", "where")
                             else r[k].rjust(widths[k]) for k in cols))
    tcp = c.tcp
    out.append(f"worst configuration at the TCP (A's joints, SI): {_worst_q(c, tcp)}")
    out.append(verdict(c))
    return "\n".join(out)


def to_markdown(c: Comparison) -> str:
    """GitHub-flavoured Markdown, fit for ``$GITHUB_STEP_SUMMARY``."""
    mark = "✅ PASS" if c.passed else "❌ FAIL"
    out = [f"## r3kin compare — {mark}", ""]
    out += [f"- {line}" for line in _header(c)[1:]]
    out += ["", "| item | where | pos max (m) | pos RMS (m) | rot max (rad) | rot RMS (rad) "
            "| result |", "|---|---|---:|---:|---:|---:|---|"]
    for it in c.items:
        r = _row(c, it)
        r["result"] = "✅" if r["result"] == "PASS" else "❌"
        out.append("| " + " | ".join(v.replace("|", "\\|") for v in r.values()) + " |")
    out += ["", f"Worst configuration at the TCP (A's joints, SI): `{_worst_q(c, c.tcp)}`",
            "", f"**{verdict(c)}**", ""]
    return "\n".join(out)


def as_dict(c: Comparison) -> dict[str, Any]:
    """Every figure as plain values."""
    return {
        "a": c.a, "b": c.b, "passed": c.passed, "configurations": len(c.q),
        "fit": list(c.fit), "position_tol_m": c.pos_tol, "rotation_tol_rad": c.rot_tol,
        "seconds": c.seconds,
        "joints": [{"a": p.a, "b": p.b, "sign": p.sign} for p in c.joints],
        "fitted": [{"name": ch.name, "value": ch.value, "unit": ch.unit} for ch in c.fitted],
        "held": [{"name": h.param.name, "reason": h.reason, "with": list(h.partners)}
                 for h in c.held],
        "notes": c.notes,
        "first_failure": c.first_failure.name if c.first_failure else None,
        "items": [{"name": it.name, "kind": it.kind, "where": it.note,
                   "position_max_m": it.max_position(), "position_rms_m": it.rms_position(),
                   "rotation_max_rad": it.max_rotation() if it.rotation is not None else None,
                   "rotation_rms_rad": it.rms_rotation() if it.rotation is not None else None,
                   "worst_configuration": _worst_q(c, it),
                   "passed": it.passed(c.pos_tol, c.rot_tol)} for it in c.items],
    }


def to_json(c: Comparison) -> str:
    return json.dumps(as_dict(c), indent=2, allow_nan=False)


def to_junit(c: Comparison) -> str:
    """JUnit XML: one ``<testcase>`` per compared item."""
    suites = ET.Element("testsuites", name="r3kin compare")
    suite = ET.SubElement(suites, "testsuite", name=f"r3kin.compare.{c.a}.vs.{c.b}")
    fails = 0
    for it in c.items:
        case = ET.SubElement(suite, "testcase", classname=f"r3kin.compare.{c.b}",
                             name=it.name, time=f"{c.seconds / len(c.items):.4f}")
        text = (f"{it.name} ({it.note}): position max {fmt(it.max_position())} m "
                f"(limit {c.pos_tol:g})" + (f", rotation max {fmt(it.max_rotation())} rad "
                                            f"(limit {c.rot_tol:g})"
                                            if it.rotation is not None else "")
                + f"; worst q {_worst_q(c, it)}")
        if it.passed(c.pos_tol, c.rot_tol):
            ET.SubElement(case, "system-out").text = text
        else:
            ET.SubElement(case, "failure", message=text[:500],
                          type="ThresholdExceeded").text = text
            fails += 1
    for el in (suite, suites):
        el.set("tests", str(len(c.items)))
        el.set("failures", str(fails))
        el.set("errors", "0")
        el.set("time", f"{c.seconds:.3f}")
    ET.indent(suites)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, encoding="unicode")
