"""``r3kin convert``: a URDF chain -> an NVO table file (printed as ``r3kin show`` does)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import CommandError
from ..robot import Robot

ORDER = 40


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "convert",
        help="convert a URDF chain to an NVO table",
        description="Convert the chain BASE -> TIP of a URDF to the most compact NVO table "
        "(CCR = the URDF's root frame, joint values = the URDF's own; see docs/converters.md). "
        "Meshes are never loaded. Nothing is written when the conversion fails.",
        epilog="examples:\n"
        "  r3kin convert arm.urdf --tip tool0 -o robots/arm.toml\n"
        "  r3kin convert --erd ur5 -o robots/ur5.toml     (example-robot-data catalog)\n"
        "  r3kin convert --erd-list",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("urdf", nargs="?", help="URDF file")
    p.add_argument("--base", metavar="LINK", help="base link (point A); default the root link")
    p.add_argument("--tip", metavar="LINK",
                   help="tip link (the TCP); default the only leaf below the base")
    p.add_argument("--erd", metavar="NAME",
                   help="convert a catalogued example-robot-data arm instead of a file")
    p.add_argument("--erd-list", action="store_true", help="list the example-robot-data catalog")
    p.add_argument("-o", "--output", metavar="FILE", help="table file to write (.toml)")
    p.add_argument("--name", help="table name (default: the output file's stem)")
    p.add_argument("--title", help="one-line title")
    p.add_argument("--toml", action="store_true", help="print the table file text")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..convert import sources
    from ..display import table_text
    from ..tablefile import format_table

    if args.erd_list:
        for n, s in sources.CATALOG.items():
            print(f"{n:18} {s.file}  {s.base_link} -> {s.tip_link}")
        return 0
    name = args.name or (Path(args.output).stem if args.output else None)
    if args.erd:
        if args.urdf or args.base or args.tip:
            raise CommandError("--erd takes no URDF file, --base or --tip (the catalog fixes them)")
        if args.erd not in sources.CATALOG:
            import difflib

            close = difflib.get_close_matches(args.erd, list(sources.CATALOG), n=3)
            hint = f"did you mean {', '.join(close)}? " if close else ""
            raise CommandError(f"--erd: {args.erd!r} is not in the catalog; {hint}"
                               "(r3kin convert --erd-list)")
        robot = sources.convert(args.erd)
        if name:
            robot = _renamed(robot, name, args.title)
    else:
        if not args.urdf:
            raise CommandError("give a URDF file (or --erd NAME)")
        from ..convert import from_urdf

        robot = from_urdf(args.urdf, args.base, args.tip, name=name, title=args.title)
    if args.output:
        out = Path(args.output)
        if out.suffix != ".toml":
            raise CommandError(f"{out}: the output must be a .toml table file")
        robot.save(out)
    print(format_table(robot.table) if args.toml else table_text(robot.table),
          end="" if args.toml else "\n")
    return 0


def _renamed(robot: Robot, name: str, title: str | None) -> Robot:
    from dataclasses import replace

    table = replace(robot.table, name=name, title=title or robot.table.title)
    return Robot(table)
