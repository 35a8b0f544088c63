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
from .convert import add_description_options, description_kwargs

ORDER = 30

_EPILOG = """\
examples:
  r3kin validate --all
  r3kin validate --all --md report.md --json report.json --junit report.xml --plots plots
  r3kin validate brodtmann-fig2 --samples 2000 --seed 7
  r3kin validate my_robot.urdf --base base_link --tip tool0 --junit my_robot.xml
  r3kin validate arm.urdf.xacro --package arm_support=../support --xacro-arg prefix:=l_
  r3kin validate robot.xml --tip-site attachment_site            (MJCF, against MuJoCo)
  r3kin validate arm.urdf --reference pinocchio,mujoco           (two engines)
  r3kin validate baxter.urdf --all-chains --skip-leaf '*_finger_tip'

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
        help="cross-check FK, frames, Jacobian and IK against Pinocchio/MuJoCo; CI reports",
        description="Compare r3kin with Pinocchio on random configurations: bundled tables "
        "from URDF against Pinocchio's model of the same URDF, DH tables against the DH "
        "product and a Pinocchio model of the same rows, other tables against Pinocchio's "
        "model of their own URDF export; MJCF files against MuJoCo's own kinematics. ROBOT "
        "is a bundled robot's name, a table file, or a URDF, xacro or MJCF file (converted "
        "with r3kin.from_urdf / r3kin.from_mjcf).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robots", nargs="*", metavar="ROBOT",
                   help="bundled robot name, .toml table, or URDF, xacro or MJCF file")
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
    p.add_argument("--reference", metavar="ENGINES",
                   help="engines to compare with, comma-separated: pinocchio, mujoco "
                   "(default pinocchio; mujoco for MJCF files)")
    p.add_argument("--all-chains", action="store_true",
                   help="URDF/xacro trees: validate every chain from the base to a leaf")
    p.add_argument("--skip-leaf", metavar="PATTERN", action="append", default=[],
                   help="with --all-chains: leaves to skip (fnmatch pattern; repeatable)")
    add_description_options(p)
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
    from r3kin_validation.description_cases import parse_references
    from r3kin_validation.trees import chain_jobs, markdown_groups, print_groups

    if args.all_chains and args.tip_link:
        raise CommandError("--all-chains takes every leaf as a tip; drop --tip")
    if args.skip_leaf and not args.all_chains:
        raise CommandError("--skip-leaf applies with --all-chains only")
    description = description_kwargs(args)
    config = RunConfig(
        samples=args.samples, seed=args.seed, ik_samples=args.ik_samples, ik=not args.no_ik,
        base_link=args.base_link, tip_link=args.tip_link,
        references=parse_references(args.reference) if args.reference else None,
        tip_site=args.tip_site, packages=description["packages"],
        xacro_args=description["xacro_args"],
        thresholds=Thresholds(position=args.pos_tol, rotation=args.rot_tol,
                              ik_required=args.ik_required,
                              ik_min_success=args.ik_min_success,
                              ik_position=args.ik_pos_tol, ik_rotation=args.ik_rot_tol))
    found = chain_jobs(specs, config, args.skip_leaf) if args.all_chains else None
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
        jobs = found.jobs if found else [(s, config) for s in specs]
        task = bar.add_task("validating", total=len(jobs) * STEPS_PER_ROBOT)
        report = run_all(specs, config, lambda msg: bar.update(task, advance=1,
                                                                description=msg),
                         jobs=jobs, finished=finished)
    rp.print_terminal(report, details=args.details, console=console)
    if found:
        print_groups(report, found, console)
    plots = None
    if args.plots:
        from r3kin_validation.plots import write_plots

        n = len(report.robots)
        print(f"writing the error plots of {n} robot{'s' * (n != 1)} to {args.plots}/ ...",
              file=sys.stderr, flush=True)
        plots = write_plots(report, args.plots)
    if args.md:
        md_dir = Path(args.md).resolve().parent
        md = rp.to_markdown(report, plots=plots, relative_to=md_dir)
        if found:
            md += "\n### Chains by file\n\n" + markdown_groups(report, found)
        rp.write(args.md, md)
    if args.json:
        rp.write(args.json, rp.to_json(report))
    if args.junit:
        rp.write(args.junit, rp.to_junit(report))
    written = [f for f in (args.md, args.json, args.junit, args.plots) if f]
    if written:
        print(f"wrote {', '.join(written)}", file=sys.stderr)
    return 0 if report.passed else 1
