"""``r3kin show``: print an NVO table as the paper lays it out."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..catalog import robots
from ..display import table_text
from ..robot import Robot, load
from ..tablefile import format_table

ORDER = 10


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "show",
        help="print a robot's NVO table",
        description="Print an NVO table in the paper's layout, in the units it declares.",
        epilog="examples:\n  r3kin show brodtmann-fig2\n  r3kin show --list\n"
        "  r3kin show robots/ur5.toml --toml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robot", nargs="?", help="table file or bundled robot name")
    p.add_argument("--list", action="store_true", help="list the bundled robots")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--toml", action="store_true", help="print the table file text")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if args.list or args.robot is None:
        names = robots()
        print(json.dumps(names) if args.json else "\n".join(names))
        return 0
    robot = load(args.robot)
    if args.toml:
        print(format_table(robot.table), end="")
    elif args.json:
        print(json.dumps(table_json(robot), indent=2))
    else:
        print(table_text(robot.table))
    return 0


def table_json(robot: Robot) -> dict[str, Any]:
    t = robot.table
    return {
        "name": t.name,
        "title": t.title,
        "units": {"length": t.units.length, "angle": t.units.angle},
        "base": list(t.base),
        "tool_axes": [list(a) for a in t.tool_axes],
        "joints": list(t.joint_names),
        "rows": [
            {
                "segment": f"{robot.point_names[k]}/{robot.point_names[k + 1]}",
                "nvo": list(r.nvo),
                "length": r.length,
                "motion": r.motion,
                "joints": [
                    {"name": j.name, "kind": j.kind,
                     "limits": None if j.limits is None else list(j.limits),
                     "sign": j.sign, "offset": j.offset}
                    for j in r.joints
                ],
            }
            for k, r in enumerate(t.rows)
        ],
        "source": t.source,
    }
