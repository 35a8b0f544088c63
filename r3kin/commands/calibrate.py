"""``r3kin calibrate``: identify an NVO table from measured poses, or plan the measurements."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import CommandError

if TYPE_CHECKING:
    from ..calibration import CalibrationResult, Measurements
    from ..robot import Robot
    from ..rotation import Array

ORDER = 36

_EPILOG = """\
examples:
  r3kin calibrate ur5 tracker.csv -o ur5-calibrated.toml --holdout 0.2 --plots plots
  r3kin calibrate robots/my_arm.toml points.json --params lengths,offsets,base,tool
  r3kin calibrate ur5 --plan 60 -o plan.csv      (configurations to measure)

MEASUREMENTS is a .csv or .json file (docs/compare-calibrate.md): joint values in the
table's units and a measured TCP pose (x, y, z + quaternion qw, qx, qy, qz) or a position
(a point on the flange) per row. Parameters that the measurements cannot determine are
named and held at their nominal values. Exit status: 0 on success, 1 when the fit did not
converge, 2 on bad input.
"""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "calibrate",
        help="identify lengths, directions, offsets, base and tool from measured poses",
        description="Kinematic calibration on the NVO table: every row's length and "
        "direction, joint zero offsets, and base and tool transforms are fitted to measured "
        "TCP poses or flange points by robust (Huber) Levenberg-Marquardt; the "
        "identifiability analysis names and holds what the data cannot determine.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    from .convert import add_description_options

    p.add_argument("robot", metavar="TABLE",
                   help="bundled robot, NVO table, DH table, URDF, xacro or MJCF file "
                   "(the nominal model)")
    p.add_argument("measurements", nargs="?", metavar="MEASUREMENTS",
                   help=".csv or .json measurement file")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="calibrated table (.toml); with --plan the configurations (.csv)")
    p.add_argument("--base", dest="base_link", metavar="LINK",
                   help="base link (URDF, xacro) or body (MJCF)")
    p.add_argument("--tip", dest="tip_link", metavar="LINK",
                   help="tip link (URDF, xacro) or body (MJCF)")
    add_description_options(p)
    p.add_argument("--params", default="all", metavar="GROUPS",
                   help="comma-separated subset of base,tool,offsets,lengths,directions "
                   "(default all)")
    p.add_argument("--sigma-pos", type=float, default=None, metavar="L",
                   help="position noise, table length units (default 0.1 mm)")
    p.add_argument("--sigma-rot", type=float, default=None, metavar="A",
                   help="rotation noise, table angle units (default 1e-4 rad)")
    p.add_argument("--no-robust", action="store_true", help="plain least squares (no Huber)")
    p.add_argument("--holdout", type=float, default=0.0, metavar="F",
                   help="fraction of the measurements kept out of the fit (prediction error)")
    p.add_argument("--seed", type=int, default=0, help="seed of the hold-out split / plan")
    p.add_argument("--urdf", metavar="FILE", help="also write the calibrated chain as URDF")
    p.add_argument("--plots", metavar="DIR", help="write residual histograms (PNG)")
    p.add_argument("--json", metavar="FILE", help="write every figure as JSON")
    p.add_argument("--plan", type=int, metavar="N",
                   help="propose N well-conditioned configurations instead of calibrating")
    p.add_argument("--points", action="store_true",
                   help="with --plan: position-only measurements")
    p.add_argument("--no-progress", action="store_true", help="no progress lines")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..robot_source import load_robot
    from .convert import description_kwargs

    robot = load_robot(args.robot, base_link=args.base_link, tip_link=args.tip_link,
                       tip_site=args.tip_site, **description_kwargs(args))
    units = robot.table.units
    sigma = (1e-4 if args.sigma_pos is None else args.sigma_pos * units.length_scale,
             1e-4 if args.sigma_rot is None else args.sigma_rot * units.angle_scale)
    if args.plan is not None:
        return _plan(args, robot, sigma)
    if not args.measurements:
        raise CommandError("give a MEASUREMENTS file (or --plan N)")
    if args.output and Path(args.output).suffix != ".toml":
        raise CommandError(f"{args.output}: the calibrated table must be a .toml file")
    for out in (args.output, args.urdf, args.json):
        if out and not Path(out).resolve().parent.is_dir():
            raise CommandError(f"{out}: the folder {Path(out).resolve().parent} does not exist")
    from ..calibration import calibrate
    from ..measurements import load_measurements

    meas = load_measurements(args.measurements, robot)
    show = not args.no_progress and sys.stderr.isatty()

    def progress(it: int, rms: float) -> None:
        if show:
            print(f"\r  iteration {it:3d}: weighted RMS {rms:.3e}", end="", file=sys.stderr)

    poses = meas.positions if meas.rotations is None else _poses(meas)
    res = calibrate(robot, meas.q, poses, params=args.params, sigma=sigma,
                    robust=not args.no_robust, holdout=args.holdout, seed=args.seed,
                    progress=progress)
    if show:
        print(file=sys.stderr)
    print(res.summary())
    written = []
    if args.output:
        _save(res, robot, args)
        written.append(args.output)
    if args.urdf:
        res.robot.to_urdf(args.urdf)
        written.append(args.urdf)
    if args.plots:
        from ..calibration_plots import write_histograms

        folder = Path(args.plots)
        folder.mkdir(parents=True, exist_ok=True)
        png = folder / f"{robot.name or 'robot'}-calibration.png"
        write_histograms(res, png)
        written.append(str(png))
    if args.json:
        from ..fileio import write_atomic

        write_atomic(args.json, json.dumps(res.as_dict(), indent=2, allow_nan=False))
        written.append(args.json)
    if written:
        print(f"wrote {', '.join(written)}", file=sys.stderr)
    return 0 if res.converged else 1


def _poses(meas: Measurements) -> Array:
    from ..calibration.rigid import pose

    assert meas.rotations is not None
    return pose(meas.rotations, meas.positions)


def _save(res: CalibrationResult, robot: Robot, args: argparse.Namespace) -> None:
    """The calibrated table, with the nominal file's leading comments and a provenance
    line; nothing is written if anything fails."""
    from dataclasses import replace

    from ..fileio import write_atomic
    from ..tablefile import format_table

    table = replace(res.table, source={**res.table.source,
                                       "measurements": Path(args.measurements).name})
    comments = _leading_comments(robot.path)
    stats = res.holdout_after or res.after
    line = (f"# calibrated by r3kin calibrate from {Path(args.measurements).name}: "
            f"{res.n_fit} measurements, position RMS "
            f"{stats.stats()['position_rms']:.3g} m"
            + (" (hold-out)" if res.holdout_after is not None else ""))
    write_atomic(args.output, comments + line + "\n" + format_table(table))


def _leading_comments(path: str | None) -> str:
    """The comment lines heading the nominal NVO table file (none for DH or URDF)."""
    from ..robot_source import is_dh_file

    if not path or not Path(path).is_file() or Path(path).suffix != ".toml" \
            or is_dh_file(Path(path)):
        return ""
    out = []
    for ln in Path(path).read_text(encoding="utf-8").splitlines():
        if not ln.startswith("#"):
            break
        out.append(ln + "\n")
    return "".join(out)


def _plan(args: argparse.Namespace, robot: Robot, sigma: tuple[float, float]) -> int:
    from ..calibration import plan_configurations
    from ..measurements import format_csv

    if args.measurements:
        raise CommandError("--plan takes no MEASUREMENTS file")
    plan = plan_configurations(robot, args.plan, params=args.params, points=args.points,
                               sigma=sigma, seed=args.seed)
    note = (f"{len(plan.q)} configurations for {robot.name or 'robot'} (r3kin calibrate "
            f"--plan): observability index O1 {plan.observability:.3g} (random "
            f"configurations: {plan.random_observability:.3g}; at most "
            f"{1 / len(plan.q) ** 0.5:.3g} = 1/sqrt(N)); {plan.identifiable} of "
            f"{plan.parameters} parameters identifiable.\nMeasure the TCP at each row and add "
            "columns x, y, z (and qw, qx, qy, qz for poses) in the table's units.")
    text = format_csv(robot, plan.q, comment=note)
    if args.output:
        from ..fileio import write_atomic

        write_atomic(args.output, text)
        print(note.splitlines()[0])
        print(f"wrote {args.output}", file=sys.stderr)
    else:
        print(text, end="")
    return 0
