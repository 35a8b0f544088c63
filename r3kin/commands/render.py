"""``r3kin render``: pictures of the robot silhouette, TCP paths and an interactive view."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import CommandError
from ..fileio import check_output, write_with
from ..ik.result import IKSolutionSet
from ..robot import load
from ._args import finite_float, float_in, int_in, positive_float

if TYPE_CHECKING:
    from ..render.draw import Silhouette, ViewKind
    from ..robot import Robot

ORDER = 60


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="draw the robot silhouette / a motion protocol (PNG, SVG, GIF, HTML)",
        description="Draw the robot in a true perspective (or the plan / side view): links by\n"
        "motion type, kink points A, B, ..., the TCP frame, the CCR axes and the ground.\n"
        "Joint values are in the table's declared units (deg/mm for the paper's robots)\n"
        "unless --si is given; omitted values mean mechanical zero. Repeat --q to overlay\n"
        "several silhouettes. The output format follows the extension of -o: .png, .svg, or\n"
        ".gif (an animation of --path, one frame per step). --html writes a self-contained\n"
        "page with a slider per joint. Conventions: docs/rendering.md.",
        epilog="examples:\n"
        "  r3kin render brodtmann-fig2 --q 0 30 60 0 45 0 30 0 --labels -o arm.png\n"
        "  r3kin render brodtmann-fig2 --q 0 30 60 0 0 0 0 0 --q 0 -30 -60 0 0 0 0 0 "
        "--plan -o plan.svg\n"
        "  r3kin render ur5 --path motion.csv --deviation -o path.png\n"
        "  r3kin render ur5 --path motion.csv --every 2 -o motion.gif\n"
        "  r3kin render brodtmann-fig3-scara --html scara.html",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("robot", help="table file or bundled robot name")
    p.add_argument("--q", nargs="+", type=finite_float, action="append", default=None, metavar="V",
                   help="joint values in table order; repeat for several silhouettes")
    p.add_argument("--si", action="store_true",
                   help="--q, the --view distance and --target are in rad / m")
    p.add_argument("--ik-all", action="store_true",
                   help="overlay every IK solution (Robot.ik_all) of the TCP pose of --q")
    views = p.add_mutually_exclusive_group()
    views.add_argument("--view", metavar="AZ,EL[,DIST]",
                       help="perspective camera: azimuth from the CCR x axis and elevation "
                       "(deg), distance from the target in the table's length unit "
                       "(default: -35,18 and a distance that frames the robot); write "
                       "--view=-35,18 when the azimuth is negative")
    views.add_argument("--plan", action="store_true", help="orthographic plan (top) view")
    views.add_argument("--side", action="store_true",
                       help="orthographic side view (x right, z up, seen from -y)")
    p.add_argument("--target", metavar="X,Y,Z",
                   help="point the perspective camera looks at, in the table's length unit "
                   "(default: the centre of the drawn points)")
    p.add_argument("--fov", type=float_in(0.0, 180.0, "the field of view (deg)",
                                         open_interval=True),
                   default=30.0, metavar="DEG",
                   help="vertical field of view of the perspective camera, in degrees, "
                   "0 < DEG < 180 (default 30)")
    p.add_argument("--path", metavar="FILE", help="motion protocol (.csv or .json) to draw")
    p.add_argument("--deviation", action="store_true",
                   help="colour the path by the protocol's deviation")
    p.add_argument("--every", type=int_in(1), default=1, metavar="N",
                   help="GIF: one frame every N protocol steps (default 1: every step)")
    p.add_argument("--fps", type=positive_float("frames per second"), default=None,
                   help="GIF: frames per second (default: the protocol's time column)")
    p.add_argument("--labels", action="store_true", help="label the kink points A, B, ...")
    p.add_argument("--size", default="800x600", metavar="WxH",
                   help="image size in pixels (default 800x600)")
    p.add_argument("--title", default=None, help="caption (default: the table's title)")
    p.add_argument("-o", "--output", metavar="FILE", help="image file: .png, .svg or .gif")
    p.add_argument("--html", metavar="FILE", help="write the interactive HTML view")
    p.set_defaults(run=run)


def parse_size(text: str) -> tuple[int, int]:
    """``"800x600"`` -> ``(800, 600)``."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise CommandError(
            f"--size: expected WxH in pixels such as 800x600, got {text!r}") from None
    if not (16 <= w <= 8000 and 16 <= h <= 8000):
        raise CommandError(f"--size: expected 16..8000 pixels per side, got {text!r}")
    return w, h


def parse_view(text: str) -> tuple[float, float, float | None]:
    """``"AZ,EL[,DIST]"`` -> azimuth (deg), elevation (deg), distance (declared unit)."""
    try:
        parts = [float(v) for v in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) not in (2, 3) or not np.all(np.isfinite(parts)):
        raise CommandError(f"--view: expected AZIMUTH,ELEVATION[,DISTANCE], got {text!r}")
    if len(parts) == 3 and parts[2] <= 0:
        raise CommandError(f"--view: the distance must be > 0, got {parts[2]!r}")
    return parts[0], parts[1], parts[2] if len(parts) == 3 else None


def _parse_target(text: str) -> np.ndarray:
    try:
        t = np.array([float(v) for v in text.split(",")])
    except ValueError:
        t = np.array([])
    if t.shape != (3,) or not np.all(np.isfinite(t)):
        raise CommandError(f"--target: expected X,Y,Z, got {text!r}")
    return t


def _joint_sets(robot: Robot, args: argparse.Namespace) -> list[np.ndarray]:
    sets = []
    for values in args.q or []:
        if len(values) != robot.dof:
            raise CommandError(f"--q: expected {robot.dof} joint values for "
                             f"{list(robot.joint_names)}, got {len(values)}")
        sets.append(np.asarray(values, dtype=float) if args.si else robot.to_si(values))
    return sets


def _ik_silhouettes(robot: Robot, q: np.ndarray) -> list[Silhouette]:
    from ..render.draw import Silhouette

    if not hasattr(robot, "ik_all"):
        raise CommandError("--ik-all: this r3kin has no Robot.ik_all")
    try:
        sols = robot.ik_all(robot.fk(q))
    except ValueError as exc:  # no strategy enumerates this robot's solutions
        raise CommandError(f"--ik-all: {exc}") from None
    assert isinstance(sols, IKSolutionSet)  # one target: its solution set
    good = [s for s in sols if bool(s.success)]
    if not good:
        raise CommandError(f"--ik-all: no IK solution found for robot {robot.name!r}")
    return [Silhouette(np.asarray(s.q, dtype=float), _label(s.info, i)) for i, s in enumerate(good)]


def _label(info: dict[str, object], i: int) -> str:
    """A solution's legend: its silhouette, and on a redundant arm the held joint's value."""
    text = str(info.get("silhouette", f"solution {i + 1}"))
    held = info.get("held")
    if isinstance(held, tuple) and len(held) == 2:
        text += f", {held[0]} = {float(held[1]):.2f}"
    return text


def frame_progress(out: Path) -> Callable[[int, int], None]:
    """Progress of a GIF on stderr: one updating line on a terminal, else a line per 10 %."""
    tty = sys.stderr.isatty()

    def report(done: int, total: int) -> None:
        if tty:
            print(f"\r{out}: frame {done}/{total}", end="\n" if done == total else "",
                  file=sys.stderr, flush=True)
        elif done == total or done * 10 // total != (done - 1) * 10 // total:
            print(f"{out}: frame {done}/{total}", file=sys.stderr, flush=True)
    return report


def run(args: argparse.Namespace) -> int:
    if not args.output and not args.html:
        raise CommandError("nothing to write: give -o FILE (.png/.svg/.gif) and/or --html FILE")
    robot = load(args.robot)
    width, height = parse_size(args.size)
    qs = _joint_sets(robot, args)
    out = Path(args.output) if args.output else None
    if out is not None and out.suffix.lower() not in (".png", ".svg", ".gif"):
        raise CommandError(f"-o: expected a file ending in .png, .svg or .gif, got {out}")
    if out is not None and out.suffix.lower() == ".gif" and not args.path:
        raise CommandError("-o .gif animates a motion protocol: give --path FILE")
    if args.deviation and not args.path:
        raise CommandError("--deviation colours a motion protocol's path: give --path FILE")
    for f in (out, args.html):  # refuse an unwritable output before drawing anything
        if f is not None:
            check_output(f)

    def page() -> None:  # written last, once everything else has worked
        if args.html:
            from ..render.html import write_html

            write_html(robot, args.html, q=qs[0] if qs else robot.zero(), title=args.title)
            print(f"wrote {args.html}")

    if out is None:
        page()
        return 0

    from ..render.draw import (
        Scene,
        Silhouette,
        draw_scene,
        make_view,
        render_gif,
        save_figure,
        scene_points,
    )

    kind: ViewKind = "plan" if args.plan else "side" if args.side else "perspective"
    az, el, dist = parse_view(args.view) if args.view else (-35.0, 18.0, None)
    if dist is not None and not args.si:
        dist *= robot.table.units.length_scale
    target = None
    if args.target:
        target = _parse_target(args.target)
        if args.plan or args.side:
            raise CommandError("--target applies to the perspective view, not --plan/--side")
        if not args.si:
            target = target * robot.table.units.length_scale
    caption = robot.table.title or robot.name if args.title is None else args.title

    protocol = None
    if args.path:
        from ..render.protocol import read_protocol

        protocol = read_protocol(args.path, robot)
    if out.suffix.lower() == ".gif":
        assert protocol is not None
        frames: list[int] = []
        write_with(out, lambda tmp: frames.append(render_gif(
            robot, protocol, tmp, width=width, height=height, every=args.every,
            fps=args.fps, labels=args.labels, deviation=args.deviation, caption=caption,
            kind=kind, azimuth=az, elevation=el, distance=dist, fov=args.fov, target=target,
            progress=frame_progress(out))))
        print(f"wrote {out} ({frames[0]} frames)")
        page()
        return 0

    sils: list[Silhouette] = [Silhouette(q) for q in qs]
    if args.ik_all:
        sils = _ik_silhouettes(robot, qs[0] if qs else robot.zero())
    path = dev = None
    if protocol is not None:
        path = protocol.tcp if protocol.tcp is not None else robot.fk(protocol.q)[:, :3, 3]
        dev = protocol.deviation
        if args.deviation and dev is None:
            raise CommandError(f"--deviation: {args.path} has no deviation values")
        if not sils:
            last = len(protocol) - 1
            sils = [Silhouette(protocol.q[0], f"step {int(protocol.step[0])}"),
                    Silhouette(protocol.q[last], f"step {int(protocol.step[last])}")]
    if not sils:
        sils = [Silhouette(robot.zero())]
    view = make_view(scene_points(robot, [s.q for s in sils], path), width, height,
                     kind=kind, azimuth=az, elevation=el, distance=dist, fov=args.fov,
                     target=target)
    scene = Scene(robot, sils, labels=args.labels, path=path,
                  deviation=dev if args.deviation else None, caption=caption)
    fig = draw_scene(scene, view)
    write_with(out, lambda tmp: save_figure(fig, tmp))
    print(f"wrote {out}")
    page()
    return 0
