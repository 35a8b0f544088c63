"""``r3kin compare``: one robot description against another, or against measurements."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from ..errors import CommandError

if TYPE_CHECKING:
    from ..calibration import Measurements
    from ..robot import Robot

ORDER = 35

_EPILOG = """\
examples:
  r3kin compare ur5.urdf --tip-a tool0 ur5_dh.toml --fit base,tool,offsets
  r3kin compare robots/golden.toml my_robot.urdf --tip tool0 --junit compare.xml
  r3kin compare ur5 tracker.csv --fit base,tool           (B: measured poses)
  r3kin compare arm.urdf.xacro --package arm_support=../support arm.xml --tip-site-b tcp
  r3kin compare arm.toml vendor_dh.toml --map j1=joint_1,j2=-joint_2 --fit base,tool,signs

A and B are bundled robot names, NVO tables (.toml), DH tables (.toml with a convention) or
URDF, xacro or MJCF files (.urdf, .xacro, .xml; with --base-a/--tip-a, --base-b/--tip-b, or
--base/--tip for whichever side is such a file; --package/--xacro-arg for the xacro sides,
--tip-site[-a|-b] for the MJCF sides); B may be a measurement file
(.csv/.json, joint values in A's units). Joints map by name, then by order; --map A=B pairs
override (B=-name flips a sign). Without --fit this is the regression check: every kink
point (when both tables have the same rows), every named frame both carry and the TCP
must agree within --pos-tol/--rot-tol. Exit status: 0 all within the limits, 1 any over,
2 on bad input.
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "compare",
        help="compare two robot descriptions (or one with measurements); fit base/tool/offsets",
        description="Compare the kinematics of A and B on random configurations of A, "
        "optionally after fitting constant base and tool transforms, joint zero offsets and "
        "joint signs of A to B by least squares (closed-form start, then Gauss-Newton).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from .convert import add_description_options

    p.add_argument("a", metavar="A",
                   help="bundled robot, NVO table, DH table, URDF, xacro or MJCF file")
    p.add_argument("b", metavar="B", help="the same kinds, or a .csv/.json measurement file")
    for side in ("a", "b"):
        s = side.upper()
        p.add_argument(f"--base-{side}", metavar="LINK", help=f"base link / MJCF body of {s}")
        p.add_argument(f"--tip-{side}", metavar="LINK", help=f"tip link / MJCF body of {s}")
        p.add_argument(f"--tip-site-{side}", metavar="SITE", help=f"MJCF: TCP site of {s}")
    p.add_argument("--base", dest="base_both", metavar="LINK",
                   help="base link / MJCF body of whichever side is a URDF, xacro or MJCF")
    p.add_argument("--tip", dest="tip_both", metavar="LINK",
                   help="tip link / MJCF body of whichever side is a URDF, xacro or MJCF")
    add_description_options(p)
    p.add_argument("--fit", default="", metavar="WHAT",
                   help="comma-separated subset of base,tool,offsets,signs (default none)")
    p.add_argument("--map", default=None, metavar="A=B,...", help="joint mapping overrides")
    p.add_argument("--samples", type=int, default=1000, metavar="K",
                   help="configurations (default 1000)")
    p.add_argument("--fit-samples", type=int, default=200, metavar="K",
                   help="configurations the fit uses (default 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--pos-tol", type=float, default=1e-9, metavar="M",
                   help="position limit per item in m (default 1e-9)")
    p.add_argument("--rot-tol", type=float, default=1e-9, metavar="RAD",
                   help="rotation limit per item in rad (default 1e-9)")
    p.add_argument("--md", metavar="FILE", help="write a Markdown report")
    p.add_argument("--json", metavar="FILE", help="write every figure as JSON")
    p.add_argument("--junit", metavar="FILE", help="write JUnit XML (one testcase per item)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from .. import compare_report as rp
    from ..calibration.compare import compare, parse_map
    from ..convert.formats import description_format
    from ..fileio import write_atomic
    from ..measurements import load_measurements
    from ..robot_source import is_description_file, is_measurement_file, load_robot
    from .convert import description_kwargs

    described = description_kwargs(args)

    def side(spec: str, base: str | None, tip: str | None, site: str | None) -> Robot:
        kw: dict = {}
        if is_description_file(spec):  # the shared options apply to the file sides
            base, tip = base or args.base_both, tip or args.tip_both
            fmt = description_format(spec)
            if fmt == "mjcf":
                kw["tip_site"] = site or args.tip_site
            elif fmt == "xacro":
                kw.update(described)
            elif site:
                raise CommandError(f"{spec}: --tip-site applies to MJCF files only")
        elif site:
            raise CommandError(f"{spec}: --tip-site applies to MJCF files only")
        return load_robot(spec, base_link=base, tip_link=tip, **kw)

    if is_measurement_file(args.a):
        raise CommandError(f"{args.a}: A must be a robot; measurements go in B")
    sides = [args.a] + ([] if is_measurement_file(args.b) else [args.b])
    formats = [description_format(s) for s in sides if is_description_file(s)]
    if (described["packages"] or described["xacro_args"]) and "xacro" not in formats:
        raise CommandError("--package / --xacro-arg apply to xacro sides only "
                           "(name it *.xacro)")
    if args.tip_site and "mjcf" not in formats:
        raise CommandError("--tip-site applies to MJCF sides only")
    a = side(args.a, args.base_a, args.tip_a, args.tip_site_a)
    b: Robot | Measurements = (load_measurements(args.b, a) if is_measurement_file(args.b)
                               else side(args.b, args.base_b, args.tip_b, args.tip_site_b))
    fit = tuple(s.strip() for s in args.fit.split(",") if s.strip())
    result = compare(a, b, fit=fit, joint_map=parse_map(args.map),
                     samples=args.samples, seed=args.seed, pos_tol=args.pos_tol,
                     rot_tol=args.rot_tol, fit_samples=args.fit_samples, a_name=args.a,
                     b_name=args.b)
    print(rp.to_text(result))
    written = []
    for path, text in ((args.md, rp.to_markdown), (args.json, rp.to_json),
                       (args.junit, rp.to_junit)):
        if path:
            write_atomic(path, text(result))
            written.append(path)
    if written:
        print(f"wrote {', '.join(written)}", file=sys.stderr)
    return 0 if result.passed else 1
