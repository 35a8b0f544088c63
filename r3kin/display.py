"""Plain-text layouts of tables and FK results, as the paper lays them out (no I/O)."""

from __future__ import annotations

import numpy as np

from .robot import Robot
from .table import JointSpec, NvoTable, point_label, segment_label

#: Decimals shown per declared unit: the paper's mm tables show 2; metres need 6.
_DECIMALS = {"mm": 2, "cm": 3, "m": 6, "deg": 2, "rad": 4}


def _fmt(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}f}"


def _component(x: float) -> str:
    """A unit-vector component: 2 decimals for the 0|1 system, more when needed, and
    scientific notation for tiny non-zero values (so a 5e-12 tilt is not shown as 0)."""
    if x in (0.0, 1.0, -1.0):
        return f"{x:.2f}"
    if abs(x) < 1e-4:
        return f"{x:.1e}"
    return f"{x:.4f}"


def table_text(table: NvoTable) -> str:
    """The NVO table in the paper's layout (Fig. 2/3), in the table's declared units."""
    u = table.units
    lines = [
        f"{table.name or 'unnamed'}" + (f" — {table.title}" if table.title else ""),
        f"units: length {u.length}, angle {u.angle}; "
        f"base point A at {' | '.join(_fmt(v, _DECIMALS[u.length]) for v in table.base)}",
    ]
    if table.source:
        src = ", ".join(f"{k}: {v}" for k, v in table.source.items() if k in ("kind", "file",
                        "reference", "base_link", "tip_link"))
        if src:
            lines.append(f"source: {src}")
    header = ["Pos.", "Vector", "x", "y", "z", f"Length [{u.length}]", "Motion", "Joint",
              "Limits", "Sign", "Offset"]
    body = [["A", "", "", "", "", "", "", "", "", "", ""]]
    for k, row in enumerate(table.rows):
        joints = sorted(row.joints, key=lambda j: 0 if j.kind == "rotary" else 1)
        def lim(j: JointSpec) -> str:
            if j.limits is None:
                return "none"
            unit = u.angle if j.kind == "rotary" else u.length
            d = _DECIMALS[unit]
            return f"{_fmt(j.limits[0], d)} .. {_fmt(j.limits[1], d)} {unit}"
        body.append([
            point_label(k + 1),
            segment_label(k),
            *(_component(c) for c in row.nvo),
            _fmt(row.length, _DECIMALS[u.length]),
            row.motion,
            " + ".join(j.name for j in joints),
            " + ".join(lim(j) for j in joints),
            " ".join(f"{j.sign:+d}" for j in joints),
            " ".join(_fmt(j.offset, _DECIMALS[u.angle if j.kind == "rotary" else u.length])
                     for j in joints),
        ])
    widths = [max(len(r[i]) for r in [header, *body]) for i in range(len(header))]
    right = {2, 3, 4, 5}
    def line(cells: list[str]) -> str:
        return "  ".join(c.rjust(w) if i in right else c.ljust(w)
                         for i, (c, w) in enumerate(zip(cells, widths))).rstrip()
    lines.append(line(header))
    lines.append("  ".join("-" * w for w in widths))
    lines += [line(r) for r in body]
    for j in table.coupled_joints:  # declared units: follower unit per driver unit
        assert j.mimic is not None
        m = j.mimic
        lines.append(f"coupled: {j.name} = {m.multiplier:g} · {m.joint} {'+-'[m.offset < 0]} "
                     f"{abs(m.offset):g}")
    for d in table.drivers:
        lines.append(f"driver (turns no row): {d.name}, {d.kind}")
    tool = table.tool_axes
    lines.append("TCP axes at mechanical zero: " + "; ".join(
        f"{a} = {' | '.join(_component(c) for c in v)}" for a, v in zip("xyz", tool)))
    return "\n".join(lines)


def fk_text(robot: Robot, q_si: np.ndarray) -> str:
    """Kink points and TCP pose at ``q_si`` (SI) in the table's declared units."""
    u = robot.table.units
    s = u.length_scale
    pts = robot.points(q_si) / s
    pose = robot.fk(q_si)
    shown = robot.from_si(q_si)
    lines = ["joints (" + f"{u.angle} / {u.length}" + "): " + ", ".join(
        f"{n} = {_fmt(v, 4)}" for n, v in zip(robot.joint_names, shown))]
    lines.append(f"{'Point':<6}{'x':>14}{'y':>14}{'z':>14}   [{u.length}]")
    for name, p in zip(robot.point_names, pts):
        lines.append(f"{name:<6}" + "".join(f"{_fmt(c, 4):>14}" for c in p))
    lines.append(f"TCP ({robot.point_names[-1]}) pose, rotation columns = TCP x, y, z axes:")
    for i in range(3):
        row = pose[i]
        lines.append("  [" + " ".join(f"{c:>10.6f}" for c in row[:3]) +
                     f" | {_fmt(row[3] / s, 4):>12} ]")
    return "\n".join(lines)
