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
  r3kin compare arm.toml vendor_dh.toml --map j1=joint_1,j2=-joint_2 --fit base,tool,signs

A and B are bundled robot names, NVO tables (.toml), DH tables (.toml with a convention) or
URDF files (.urdf, with --base-a/--tip-a, --base-b/--tip-b, or --base/--tip for whichever
side is a URDF); B may be a measurement file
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
    p.add_argument("a", metavar="A", help="bundled robot, NVO table, DH table or URDF")
    p.add_argument("b", metavar="B", help="the same kinds, or a .csv/.json measurement file")
    for side in ("a", "b"):
        p.add_argument(f"--base-{side}", metavar="LINK", help=f"URDF base link of {side.upper()}")
        p.add_argument(f"--tip-{side}", metavar="LINK", help=f"URDF tip link of {side.upper()}")
    p.add_argument("--base", dest="base_both", metavar="LINK",
                   help="URDF base link of whichever side is a URDF")
    p.add_argument("--tip", dest="tip_both", metavar="LINK",
                   help="URDF tip link of whichever side is a URDF")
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
    from ..fileio import write_atomic
    from ..measurements import load_measurements
    from ..robot_source import is_measurement_file, load_robot

    def side(spec: str, base: str | None, tip: str | None) -> Robot:
        if spec.lower().endswith(".urdf"):  # --base/--tip apply to the URDF sides
            base, tip = base or args.base_both, tip or args.tip_both
        return load_robot(spec, base_link=base, tip_link=tip)

    if is_measurement_file(args.a):
        raise CommandError(f"{args.a}: A must be a robot; measurements go in B")
    a = side(args.a, args.base_a, args.tip_a)
    b: Robot | Measurements = (load_measurements(args.b, a) if is_measurement_file(args.b)
                               else side(args.b, args.base_b, args.tip_b))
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
