"""``r3kin convert-dh``: a DH table file -> an NVO table file (printed as ``r3kin show``)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import CommandError

ORDER = 41


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "convert-dh",
        help="convert a DH table file to an NVO table",
        description="Convert a Denavit-Hartenberg table file (TOML, standard or modified "
        "convention; format in docs/converters.md) to an NVO table. Nothing is written when "
        "the conversion fails.",
        epilog="example:\n  r3kin convert-dh robots/dh/puma560.toml -o robots/puma560.toml",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("file", help="DH table file (.toml)")
    p.add_argument("-o", "--output", metavar="FILE", help="table file to write (.toml)")
    p.add_argument("--name", help="table name (default: the DH file's name)")
    p.add_argument("--toml", action="store_true", help="print the table file text")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..convert.dh import from_dh_file
    from ..display import table_text
    from ..tablefile import format_table

    src = Path(args.file)
    if not src.is_file():
        raise FileNotFoundError(f"{src}: no such DH table file")
    robot = from_dh_file(src, name=args.name or (Path(args.output).stem if args.output else None))
    if args.output:
        out = Path(args.output)
        if out.suffix != ".toml":
            raise CommandError(f"{out}: the output must be a .toml table file")
        robot.save(out)
    print(format_table(robot.table) if args.toml else table_text(robot.table),
          end="" if args.toml else "\n")
    return 0
