"""``r3kin ik``: joint values that reach a TCP pose (one target, or a file of targets).

Targets use the syntax of ``r3kin path``: ``x,y,z`` (a position; the orientation is free),
``x,y,z,rx,ry,rz`` (a pose) or ``q:v1,...`` (the pose those joint values reach). Positions
are in the table's length unit, ``rx, ry, rz`` in the table's angle unit as fixed-axis
angles, ``R = Rz(rz) Ry(ry) Rx(rx)``, all in the CCR. Joint values (``--q0``, the answers)
are in the table's units too; ``--json`` reports SI values beside them.

Exit status: 0 every target solved, 1 some target not (the reason is printed), 2 usage error.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..chain import Array
from ..errors import CommandError
from ..ik.result import IKSolutionSet
from ..robot import Robot, load
from ._args import check_strategy
from .path import parse_joints, parse_pose

ORDER = 25

TARGET_HELP = (
    "'x,y,z' (position in the table's length unit; orientation free), 'x,y,z,rx,ry,rz' "
    "(rx, ry, rz in the table's angle unit: fixed-axis angles, R = Rz(rz) Ry(ry) Rx(rx)), or "
    "'q:v1,v2,...' (the pose those joint values reach); write --target=-1,2,3 when a value "
    "starts with '-'"
)
#: Most targets one ``--pose-file`` may hold.
MAX_TARGETS = 100_000


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "ik",
        help="inverse kinematics: joint values for a TCP pose",
        description="Solve inverse kinematics for one target (--target) or one per line of "
        "a file (--pose-file), with the automatic strategy chain or --strategy. Every answer "
        "is checked by forward kinematics and the joint limits. Exit status: 0 when every "
        "target is solved, 1 when one is not (with the reason), 2 on usage errors.",
        epilog="examples:\n"
        "  r3kin ik brodtmann-fig2 --target q:10,30,-60,40,-20,0,30,40 --all\n"
        "  r3kin ik ur5 --target=0.4,0.1,0.3,3.14159,0,0 --json\n"
        "  r3kin ik brodtmann-fig3-scara --pose-file targets.txt --strategy scara\n\n"
        f"--target: {TARGET_HELP}\n"
        "--pose-file: one target per line in the --target syntax; blank lines and lines "
        "starting with '#' are skipped.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robot", help="table file or bundled robot name")
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--target", metavar="POSE", help="the target (syntax below)")
    what.add_argument("--pose-file", metavar="FILE", help="a file of targets, one per line")
    p.add_argument("--strategy", default=None, help="IK strategy (default: auto)")
    p.add_argument("--all", action="store_true",
                   help="every solution (one per silhouette) instead of one")
    p.add_argument("--q0", default=None, metavar="q:V,...",
                   help="start configuration choosing branches and held joints (table units)")
    p.add_argument("--mode", default=None, choices=("pose", "position", "position+yaw"),
                   help="what must match (default: position for x,y,z targets, else pose)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(run=run)


def read_targets(robot: Robot, args: argparse.Namespace) -> list[tuple[str, str]]:
    """``(where, text)`` of every target: ``--target`` or the lines of ``--pose-file``."""
    if args.target is not None:
        return [("--target", args.target)]
    f = Path(args.pose_file)
    try:
        lines = f.read_text(encoding="utf-8").splitlines()
    except FileNotFoundError:
        raise CommandError(f"--pose-file: {f}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CommandError(f"--pose-file: {f}: cannot read it as text ({exc})") from None
    out = [(f"{f}: line {k}", line.strip()) for k, line in enumerate(lines, 1)
           if line.strip() and not line.strip().startswith("#")]
    if not out:
        raise CommandError(f"--pose-file: {f}: holds no target")
    if len(out) > MAX_TARGETS:
        raise CommandError(f"--pose-file: {f}: {len(out)} targets; at most {MAX_TARGETS:,}")
    return out


def _target(robot: Robot, where: str, text: str) -> tuple[Array, str]:
    """The pose (4, 4, SI) and the default mode of one target text."""
    if not text.startswith("q:"):
        n = len([v for v in text.replace(" ", "").split(",") if v != ""])
        if n == 3:
            return parse_pose(robot, text, where, np.eye(3)), "position"
    return parse_pose(robot, text, where, np.eye(3)), "pose"


def _solution(robot: Robot, res: Any) -> dict[str, Any]:
    q = np.asarray(res.q, dtype=float)
    doc = {
        "success": bool(res.success),
        "q": robot.from_si(q).tolist(),
        "q_si": q.tolist(),
        "position_error": float(res.position_error),
        "orientation_error": float(res.orientation_error),
        "within_limits": bool(res.within_limits),
        "strategy": res.strategy,
        "reason": str(res.reason),
    }
    if "silhouette" in res.info:
        doc["silhouette"] = str(res.info["silhouette"])
    return doc


def solve_one(robot: Robot, pose: Array, mode: str, args: argparse.Namespace,
              q0: Array | None) -> list[dict[str, Any]]:
    """The solution (or with ``--all`` every solution) of one target, as documents."""
    options: dict[str, Any] = {"strategy": args.strategy, "mode": mode}
    if q0 is not None:
        options["q0"] = q0
    if args.all:
        try:
            sols = robot.ik_all(pose, **options)
        except ValueError as exc:  # no strategy enumerates this robot's solutions
            raise CommandError(f"--all: {exc}") from None
        assert isinstance(sols, IKSolutionSet)  # one target: its solution set
        docs = [_solution(robot, s) for s in sols]
        if not docs:  # nothing found: report the single best attempt and its reason
            docs = [_solution(robot, robot.ik(pose, **options))]
        return docs
    return [_solution(robot, robot.ik(pose, **options))]


def run(args: argparse.Namespace) -> int:
    robot = load(args.robot)
    check_strategy(robot, args.strategy)
    q0 = parse_joints(robot, args.q0, "--q0") if args.q0 is not None else None
    targets = [(where, text, *_target(robot, where, text))
               for where, text in read_targets(robot, args)]
    results = []
    for k, (where, text, pose, default_mode) in enumerate(targets):
        sols = solve_one(robot, pose, args.mode or default_mode, args, q0)
        results.append({"target": k + 1, "where": where, "text": text,
                        "pose": pose.tolist(), "solved": any(s["success"] for s in sols),
                        "solutions": sols})
    solved = all(r["solved"] for r in results)
    units = robot.table.units
    if args.json:
        print(json.dumps({
            "robot": robot.name,
            "units": {"length": units.length, "angle": units.angle,
                      "q": "table units", "q_si": "rad / m", "pose": "SI (m), CCR",
                      "position_error": "m", "orientation_error": "rad"},
            "joint_names": list(robot.joint_names),
            "solved": solved,
            "results": results,
        }, indent=1))
    else:
        _print_text(robot, results)
    for r in results:
        if not r["solved"]:
            print(f"r3kin ik: {r['where']}: not solved: {r['solutions'][0]['reason']}",
                  file=sys.stderr)
    return 0 if solved else 1


def _print_text(robot: Robot, results: list[dict[str, Any]]) -> None:
    units = robot.table.units
    names = list(robot.joint_names)
    print(f"{robot.name}: joints {', '.join(names)} ({units.angle} / {units.length})")
    for r in results:
        head = f"target {r['target']} ({r['text']})" if len(results) > 1 else r["text"]
        print(head)
        for s in r["solutions"]:
            mark = "ok  " if s["success"] else "FAIL"
            label = f" [{s['silhouette']}]" if "silhouette" in s else ""
            q = ", ".join(f"{v:.6g}" for v in s["q"])
            print(f"  {mark} q = {q}{label}  strategy {s['strategy']}, errors "
                  f"{s['position_error']:.2g} m / {s['orientation_error']:.2g} rad"
                  + ("" if s["success"] else f": {s['reason']}"))
