"""``r3kin convert``: a URDF, xacro or MJCF chain -> an NVO table file (printed as
``r3kin show`` does); several ``--tip`` write one table per tip into a folder."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import CommandError
from ..robot import Robot

ORDER = 40


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "convert",
        help="convert a URDF, xacro or MJCF chain to an NVO table",
        description="Convert the chain BASE -> TIP of a URDF, xacro (*.xacro) or MJCF file to "
        "the most compact NVO table (CCR = the URDF's root frame or MuJoCo's world, joint "
        "values = the file's own; see docs/converters.md and docs/formats/). Meshes are never "
        "loaded. Nothing is written when the conversion fails.",
        epilog="examples:\n"
        "  r3kin convert arm.urdf --tip tool0 -o robots/arm.toml\n"
        "  r3kin convert arm.urdf.xacro --package arm_support=../support --xacro-arg "
        "prefix:=left_ -o arm.toml\n"
        "  r3kin convert robot.xml --tip-site attachment_site -o arm.toml     (MJCF)\n"
        "  r3kin convert tree.urdf --tip left_tool --tip right_tool -o tables/\n"
        "  r3kin convert --erd ur5 -o robots/ur5.toml     (example-robot-data catalog)\n"
        "  r3kin convert --erd-list",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("urdf", nargs="?", metavar="FILE", help="URDF, xacro or MJCF file")
    p.add_argument("--base", metavar="LINK",
                   help="base link or MJCF body (point A); default the root link / world")
    p.add_argument("--tip", metavar="LINK", action="append",
                   help="tip link or MJCF body (the TCP); default the only leaf below the "
                   "base; repeat for one table per tip (-o then names a folder)")
    add_description_options(p)
    p.add_argument("--erd", metavar="NAME",
                   help="convert a catalogued example-robot-data arm instead of a file")
    p.add_argument("--erd-list", action="store_true", help="list the example-robot-data catalog")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="table file to write (.toml); a folder with several --tip")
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
            raise CommandError("give a URDF, xacro or MJCF file (or --erd NAME)")
        from ..convert.formats import load_description

        tips = args.tip or []
        if len(tips) > 1:
            return _convert_tips(args, tips)
        robot = load_description(args.urdf, args.base, tips[0] if tips else None,
                                 tip_site=args.tip_site, name=name, title=args.title,
                                 **description_kwargs(args))
    if args.output:
        out = Path(args.output)
        if out.suffix != ".toml":
            raise CommandError(f"{out}: the output must be a .toml table file")
        robot.save(out)
    print(format_table(robot.table) if args.toml else table_text(robot.table),
          end="" if args.toml else "\n")
    return 0


def add_description_options(p: argparse.ArgumentParser) -> None:
    """``--package``, ``--xacro-arg`` (xacro) and ``--tip-site`` (MJCF), shared with
    ``r3kin validate``."""
    p.add_argument("--package", metavar="NAME=DIR", action="append", default=[],
                   help="xacro: folder of package NAME for $(find NAME) and package://NAME/ "
                   "(repeatable)")
    p.add_argument("--xacro-arg", metavar="NAME:=VALUE", action="append", default=[],
                   help="xacro: value of $(arg NAME) (repeatable)")
    p.add_argument("--tip-site", metavar="SITE",
                   help="MJCF: the site whose frame is the TCP")


def description_kwargs(args: argparse.Namespace) -> dict[str, dict[str, str]]:
    """``packages`` and ``xacro_args`` from the parsed ``--package`` / ``--xacro-arg``."""
    from ..convert.xacro import parse_package_map, parse_xacro_args

    return {"packages": parse_package_map(args.package),
            "xacro_args": parse_xacro_args(args.xacro_arg)}


def _convert_tips(args: argparse.Namespace, tips: list[str]) -> int:
    from ..convert.formats import description_format
    from ..convert.tree import convert_tips

    if not args.output:
        raise CommandError("several --tip need -o FOLDER (one table per tip is written there)")
    if args.name or args.title or args.toml or args.tip_site:
        raise CommandError("--name, --title, --toml and --tip-site take one tip only")
    if description_format(args.urdf) == "mjcf":
        raise CommandError(f"{args.urdf}: several --tip are read from URDF/xacro trees only")
    for path, robot in convert_tips(args.urdf, tips, args.output, args.base,
                                    **description_kwargs(args)):
        print(f"wrote {path}  ({robot.dof} joints, {robot.table.source.get('base_link')} -> "
              f"{robot.table.source.get('tip_link')})")
    return 0


def _renamed(robot: Robot, name: str, title: str | None) -> Robot:
    from dataclasses import replace

    table = replace(robot.table, name=name, title=title or robot.table.title)
    return Robot(table)
