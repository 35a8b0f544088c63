"""``r3kin fk``: kink points and TCP pose of a robot at given joint values."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..display import fk_text
from ..errors import CommandError
from ..robot import load
from ._args import finite_float

ORDER = 20


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "fk",
        help="forward kinematics: kink points and TCP pose",
        description="Direct kinematics: every kink point A, B, ... and the TCP pose in the one "
        "frame (CCR). Joint values are in the table's declared units (deg/mm for the paper's "
        "robots) unless --si is given; omitted values mean mechanical zero.",
        epilog="examples:\n  r3kin fk brodtmann-fig2 --q 90 0 0 0 0 0 0 0\n"
        "  r3kin fk ur5 --si --q 0 -1.57 1.57 0 0 0 --json",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robot", help="table file or bundled robot name")
    p.add_argument("--q", nargs="*", type=finite_float, default=None, metavar="V",
                   help="joint values in table order")
    p.add_argument("--si", action="store_true", help="--q is in rad / m")
    p.add_argument("--check-limits", action="store_true", help="refuse values outside limits")
    p.add_argument("--json", action="store_true", help="machine-readable output (SI)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    robot = load(args.robot)
    values = [] if args.q is None else list(args.q)
    if len(values) not in (0, robot.dof):
        raise CommandError(
            f"expected {robot.dof} joint values for {list(robot.joint_names)}, got {len(values)}"
        )
    q = robot.zero() if not values else (
        np.asarray(values) if args.si else robot.to_si(values))
    if args.check_limits:
        try:
            robot.check_limits(q)
        except ValueError as exc:  # the message names the joint and its limits
            raise CommandError(f"--check-limits: {exc}") from None
    pts = robot.points(q)
    pose = robot.fk(q)
    if args.json:
        print(json.dumps({
            "robot": robot.name,
            "units": {"length": "m", "angle": "rad"},
            "q": dict(zip(robot.joint_names, q.tolist())),
            "points": dict(zip(robot.point_names, pts.tolist())),
            "tcp_pose": pose.tolist(),
        }, indent=2))
    else:
        print(fk_text(robot, q))
    return 0
