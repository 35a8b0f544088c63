"""``r3kin path``: a straight-line motion solved with one IK strategy -> motion protocol.

The protocol (CSV or JSON by the output's extension) is the file a controller or the
renderer reads; its format is fixed:

CSV, one row per step: ``step``, ``time`` (s), ``q:<joint name>`` for every joint in the
table's declared units (deg / mm for the paper's robots), ``tcp_x``, ``tcp_y``, ``tcp_z``
(reached TCP position) and ``deviation`` (distance to the requested TCP position), both in
the table's declared length unit.

JSON: ``{"robot", "strategy", "units": {"length", "angle", "time"}, "joint_names",
"steps": [{"step", "time", "q": [...], "tcp": [x, y, z], "deviation"}, ...]}``.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import sys

import numpy as np

from ..chain import Array
from ..errors import CommandError
from ..fileio import check_output, write_atomic
from ..robot import Robot, load
from ._args import check_strategy, int_in, positive_float

ORDER = 50
#: Most poses one ``r3kin path`` solves (about a minute on one core); split longer motions.
MAX_STEPS = 100_000

POSE_HELP = (
    "a pose: 'x,y,z' (table length unit; orientation kept: that of --q0 for --from, that "
    "of --from for --to), 'x,y,z,rx,ry,rz' (rx, ry, rz in the table's angle unit: fixed-axis "
    "angles, R = Rz(rz) Ry(ry) Rx(rx)), or 'q:v1,v2,...' (joint values, table units; the "
    "pose is their forward kinematics); write --to=-1,2,3 when a value starts with '-'"
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "path",
        help="straight-line motion with one IK strategy -> motion protocol (CSV / JSON)",
        description="Continuous path control: N poses from --from to --to (position linear, "
        "orientation slerp), each solved from the previous one with one strategy, so the "
        "silhouette stays and the joints move continuously. Writes the motion protocol.",
        epilog="examples:\n"
        "  r3kin path brodtmann-fig2 --q0 q:10,30,-60,40,-20,0,30,40 \\\n"
        "      --from q:10,30,-60,40,-20,0,30,40 --to 900,300,700 --steps 200 \\\n"
        "      --strategy convex -o motion.csv\n"
        "  r3kin path brodtmann-fig3-scara --from q:-30,90,60,50,10,-20 --to=-106,787,16 \\\n"
        "      --steps 100 -o motion.json\n\n"
        f"--from / --to: {POSE_HELP}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robot", help="table file or bundled robot name")
    p.add_argument("--from", dest="start", required=True, metavar="POSE", help="start pose")
    p.add_argument("--to", dest="end", required=True, metavar="POSE", help="end pose")
    p.add_argument("--steps", type=int_in(2, MAX_STEPS), default=100,
                   help=f"poses including both ends, 2..{MAX_STEPS:,} (default 100)")
    p.add_argument("--strategy", default=None, help="IK strategy (default: auto)")
    p.add_argument("--q0", default=None, metavar="q:V,...",
                   help="start configuration choosing the branches and held joints "
                        "(default: --from if it is q:..., else mechanical zero)")
    p.add_argument("--mode", default="pose", choices=("pose", "position", "position+yaw"))
    p.add_argument("--dt", type=positive_float("s"), default=0.01,
                   help="seconds per step (default 0.01)")
    p.add_argument("-o", "--output", required=True,
                   help="protocol file, .csv or .json; written only when every step is solved")
    p.set_defaults(run=run)


def _numbers(text: str, what: str) -> list[float]:
    try:
        vals = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise CommandError(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) for v in vals):
        raise CommandError(f"{what}: values must be finite, got {text!r}")
    return vals


def parse_joints(robot: Robot, text: str, what: str) -> Array:
    """``q:v1,v2,...`` in table units -> SI joint values."""
    body = text[2:] if text.startswith("q:") else text
    vals = _numbers(body, what)
    if len(vals) != robot.dof:
        raise CommandError(f"{what}: expected {robot.dof} joint values for "
                         f"{list(robot.joint_names)}, got {len(vals)}")
    return robot.to_si(vals)


def parse_pose(robot: Robot, text: str, what: str, orientation: Array) -> Array:
    """A pose (4, 4) in SI from the --from / --to syntax; ``orientation`` for 'x,y,z'."""
    if text.startswith("q:"):
        return np.asarray(robot.fk(parse_joints(robot, text, what)))
    vals = _numbers(text, what)
    units = robot.table.units
    pose = np.eye(4)
    if len(vals) == 3:
        pose[:3, :3] = orientation
    elif len(vals) == 6:
        rx, ry, rz = (v * units.angle_scale for v in vals[3:])
        cx, sx, cy, sy, cz, sz = (math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry),
                                  math.cos(rz), math.sin(rz))
        rxm = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        rym = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rzm = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        pose[:3, :3] = rzm @ rym @ rxm
    else:
        raise CommandError(f"{what}: expected 3 or 6 numbers or q:..., got {len(vals)} "
                           f"({POSE_HELP})")
    pose[:3, 3] = np.array(vals[:3]) * units.length_scale
    return pose


def protocol_rows(robot: Robot, q: Array, tcp: Array, deviation: Array,
                  dt: float) -> tuple[list[str], list[list[float]]]:
    """Header and rows of the CSV protocol (table units)."""
    lscale = robot.table.units.length_scale
    header = ["step", "time", *[f"q:{n}" for n in robot.joint_names], "tcp_x", "tcp_y", "tcp_z",
              "deviation"]
    n = q.shape[0]
    table = np.empty((n, len(header)))
    table[:, 0] = np.arange(n)
    table[:, 1] = table[:, 0] * dt
    table[:, 2:-4] = robot.from_si(q)
    table[:, -4:-1] = tcp / lscale
    table[:, -1] = deviation / lscale
    return header, table.tolist()


def run(args: argparse.Namespace) -> int:
    from ..ik.path import follow, line

    robot = load(args.robot)
    out = str(args.output)
    ext = os.path.splitext(out)[1].lower()
    if ext not in (".csv", ".json"):
        raise CommandError(f"output {out!r}: expected a .csv or .json file name")
    check_output(out)
    check_strategy(robot, args.strategy)
    if args.q0 is not None:
        q0 = parse_joints(robot, args.q0, "--q0")
    elif args.start.startswith("q:"):
        q0 = parse_joints(robot, args.start, "--from")
    else:
        q0 = robot.zero()
    start = parse_pose(robot, args.start, "--from", robot.fk(q0)[:3, :3])
    end = parse_pose(robot, args.end, "--to", start[:3, :3])
    poses = line(start, end, args.steps)
    motion = follow(robot, poses, strategy=args.strategy, q0=q0, mode=args.mode)
    header, rows = protocol_rows(robot, motion.q, motion.tcp, motion.deviation, args.dt)
    if ext == ".csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(header)
        text = buf.getvalue() + "".join(f"{k},{','.join(map(repr, r[1:]))}\n"
                                        for k, r in enumerate(rows))
    else:
        units = robot.table.units
        doc = {
            "robot": robot.name,
            "strategy": motion.strategy,
            "units": {"length": units.length, "angle": units.angle, "time": "s"},
            "joint_names": list(robot.joint_names),
            **({"start": motion.info["start"]} if "start" in motion.info else {}),
            "steps": [{"step": int(r[0]), "time": r[1], "q": r[2:2 + robot.dof],
                       "tcp": r[2 + robot.dof:5 + robot.dof], "deviation": r[-1]}
                      for r in rows],
        }
        text = json.dumps(doc, indent=1) + "\n"
    lunit = robot.table.units.length
    summary = (f"{len(rows)} steps, strategy {motion.strategy}, max deviation "
               f"{motion.max_deviation / robot.table.units.length_scale:.3g} {lunit}, largest "
               f"joint step {float(np.max(motion.joint_steps, initial=0.0)):.3g} (rad/m)")
    if "start" in motion.info:
        print(f"r3kin path: note: {motion.info['start']}", file=sys.stderr)
    if not motion.ok:
        bad = int(np.sum(~motion.success))
        first = int(np.flatnonzero(~motion.success)[0])
        print(f"r3kin path: error: {bad} of {len(rows)} steps failed (first: step {first}: "
              f"{motion.reasons[first]}); nothing written to {out} ({summary})",
              file=sys.stderr)
        return 1
    write_atomic(out, text)
    print(f"{out}: {summary}")
    return 0
