"""``r3kin validate``: cross-check robots against Pinocchio and write CI reports.

The harness lives in the top-level ``validation`` package (it imports Pinocchio); this
module only parses arguments and is imported by the CLI without importing Pinocchio.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ..errors import CommandError, MissingDependency
from ..fileio import check_folder, check_output
from ._args import float_in, int_in, positive_float

ORDER = 30

_EPILOG = """\
examples:
  r3kin validate --all
  r3kin validate --all --md report.md --json report.json --junit report.xml --plots plots
  r3kin validate brodtmann-fig2 --samples 2000 --seed 7
  r3kin validate my_robot.urdf --base base_link --tip tool0 --junit my_robot.xml

Position thresholds scale with the robot's reach: the limit is
--pos-tol * max(1, reach / 1 m). IK figures are reported but count toward PASS/FAIL only
with --ik-required. Exit status: 0 when every check passes, 1 when any fails (a robot that
cannot be loaded fails), 2 on usage errors.
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from r3kin_validation.results import (
        DEFAULT_IK_SAMPLES,
        DEFAULT_POSITION_TOL,
        DEFAULT_ROTATION_TOL,
        DEFAULT_SAMPLES,
        DEFAULT_SEED,
    )

    p = sub.add_parser(
        "validate",
        help="cross-check FK, frames, Jacobian and IK against Pinocchio; CI reports",
        description="Compare r3kin with Pinocchio on random configurations: bundled tables "
        "from URDF against Pinocchio's model of the same URDF, DH tables against the DH "
        "product and a Pinocchio model of the same rows, other tables against Pinocchio's "
        "model of their own URDF export. ROBOT is a bundled robot's name, a table file or a "
        "URDF file (converted with r3kin.from_urdf).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robots", nargs="*", metavar="ROBOT",
                   help="bundled robot name, .toml table or .urdf file")
    p.add_argument("--all", action="store_true", help="every bundled robot (r3kin show --list)")
    p.add_argument("--samples", type=int_in(1), default=DEFAULT_SAMPLES, metavar="K",
                   help=f"random configurations per robot (default {DEFAULT_SAMPLES})")
    p.add_argument("--seed", type=int_in(0, 2**63 - 1), default=DEFAULT_SEED, metavar="S",
                   help=f"random seed, an integer >= 0 (default {DEFAULT_SEED})")
    p.add_argument("--pos-tol", type=positive_float("m"), default=DEFAULT_POSITION_TOL, metavar="M",
                   help=f"position threshold in m per m of reach above 1 m "
                   f"(default {DEFAULT_POSITION_TOL:g})")
    p.add_argument("--rot-tol", type=positive_float("rad"), default=DEFAULT_ROTATION_TOL,
                   metavar="RAD",
                   help=f"rotation threshold in rad (default {DEFAULT_ROTATION_TOL:g})")
    p.add_argument("--base", dest="base_link", metavar="LINK",
                   help="URDF base link for .urdf arguments (default: the root link)")
    p.add_argument("--tip", dest="tip_link", metavar="LINK",
                   help="URDF tip link for .urdf arguments (default: the converter's choice)")
    p.add_argument("--ik-samples", type=int_in(1), default=DEFAULT_IK_SAMPLES, metavar="N",
                   help=f"IK targets per robot (default {DEFAULT_IK_SAMPLES})")
    p.add_argument("--no-ik", action="store_true", help="skip the IK cross-check")
    p.add_argument("--ik-required", action="store_true",
                   help="IK counts toward PASS/FAIL (success rate >= --ik-min-success)")
    p.add_argument("--ik-min-success", type=float_in(0.0, 1.0, "--ik-min-success"),
                   default=0.99, metavar="F",
                   help="fraction of IK targets to solve with --ik-required (default 0.99)")
    p.add_argument("--ik-pos-tol", type=positive_float("m"), default=1e-9, metavar="M",
                   help="IK position tolerance, measured by Pinocchio FK (default 1e-9)")
    p.add_argument("--ik-rot-tol", type=positive_float("rad"), default=1e-9, metavar="RAD",
                   help="IK orientation tolerance, measured by Pinocchio FK (default 1e-9)")
    p.add_argument("--md", metavar="FILE", help="write a Markdown report (CI job summary)")
    p.add_argument("--json", metavar="FILE", help="write every figure as JSON")
    p.add_argument("--junit", metavar="FILE", help="write JUnit XML (one testcase per check)")
    p.add_argument("--plots", metavar="DIR", help="write PNG error histograms (matplotlib)")
    p.add_argument("--details", action="store_true",
                   help="print every robot's check table, not only failing ones")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    try:
        import pinocchio  # noqa: F401
    except ImportError as exc:
        raise MissingDependency("pin", "validate", "r3kin validate") from exc
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from r3kin_validation import report as rp
    from r3kin_validation.results import RobotReport, Thresholds
    from r3kin_validation.runner import STEPS_PER_ROBOT, RunConfig, bundled_robots
    from r3kin_validation.runner import run as run_all

    specs = list(args.robots)
    if args.all:
        specs = bundled_robots() + [s for s in specs if s not in bundled_robots()]
    if not specs:
        raise CommandError("name at least one ROBOT, or use --all")
    # Refuse unwritable outputs before the run, not after it.
    for f in (args.md, args.json, args.junit):
        if f:
            check_output(f)
    if args.plots:
        check_folder(args.plots)
    config = RunConfig(
        samples=args.samples, seed=args.seed, ik_samples=args.ik_samples, ik=not args.no_ik,
        base_link=args.base_link, tip_link=args.tip_link,
        thresholds=Thresholds(position=args.pos_tol, rotation=args.rot_tol,
                              ik_required=args.ik_required,
                              ik_min_success=args.ik_min_success,
                              ik_position=args.ik_pos_tol, ik_rotation=args.ik_rot_tol))
    console = Console()
    if not console.is_terminal and "COLUMNS" not in os.environ:
        console = Console(width=120)  # CI logs: no terminal width to follow
    err_console = Console(stderr=True)
    lines = not args.no_progress and not err_console.is_terminal

    def finished(rep: RobotReport) -> None:
        if lines:  # CI logs: one line per robot as it finishes
            verdict = "PASS" if rep.passed else "FAIL"
            print(f"{rep.name}: {verdict} ({rep.seconds:.1f} s)", file=sys.stderr, flush=True)

    with Progress(TextColumn("[progress.description]{task.description:<40}"), BarColumn(),
                  TextColumn("{task.completed}/{task.total}"), TimeElapsedColumn(),
                  console=err_console, transient=True,
                  disable=args.no_progress or not err_console.is_terminal) as bar:
        task = bar.add_task("validating", total=len(specs) * STEPS_PER_ROBOT)
        report = run_all(specs, config, lambda msg: bar.update(task, advance=1,
                                                                description=msg), finished)
    rp.print_terminal(report, details=args.details, console=console)
    plots = None
    if args.plots:
        from r3kin_validation.plots import write_plots

        n = len(report.robots)
        print(f"writing the error plots of {n} robot{'s' * (n != 1)} to {args.plots}/ ...",
              file=sys.stderr, flush=True)
        plots = write_plots(report, args.plots)
    if args.md:
        md_dir = Path(args.md).resolve().parent
        rp.write(args.md, rp.to_markdown(report, plots=plots, relative_to=md_dir))
    if args.json:
        rp.write(args.json, rp.to_json(report))
    if args.junit:
        rp.write(args.junit, rp.to_junit(report))
    written = [f for f in (args.md, args.json, args.junit, args.plots) if f]
    if written:
        print(f"wrote {', '.join(written)}", file=sys.stderr)
    return 0 if report.passed else 1
