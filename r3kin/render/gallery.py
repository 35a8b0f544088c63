"""The README pictures: ``python -m r3kin.render.gallery docs/img``.

Draws the Fig. 2 arm and the Fig. 3 SCARA of the paper in perspective with labelled kink
points, the SCARA's IK silhouettes in plan view (the paper's Fig. 4 style), and — when
``robots/ur5.toml`` is present — a UR5 tracing a Cartesian circle solved by IK (path
coloured by the FK-measured deviation), a short animated GIF of that motion, and all UR5 IK
silhouettes of one pose.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..catalog import robots
from ..ik.result import IKSolutionSet
from ..robot import Robot, load
from .draw import (
    Scene,
    Silhouette,
    ViewKind,
    draw_scene,
    make_view,
    render_gif,
    save_figure,
    scene_points,
)
from .protocol import MotionProtocol

SIZE = (900, 640)


def _picture(robot: Robot, sils: list[Silhouette], out: Path, *, caption: str,
             path: np.ndarray | None = None, deviation: np.ndarray | None = None,
             azimuth: float = -35.0, elevation: float = 18.0, labels: bool = True,
             kind: ViewKind = "perspective") -> Path:
    view = make_view(scene_points(robot, [s.q for s in sils], path), *SIZE, kind=kind,
                     azimuth=azimuth, elevation=elevation)
    scene = Scene(robot, sils, labels=labels, path=path, deviation=deviation, caption=caption)
    save_figure(draw_scene(scene, view), out)
    return out


def _solutions(robot: Robot, q: np.ndarray) -> list[np.ndarray]:
    """The successful ``Robot.ik_all`` solutions for the pose of ``q``, in a fixed order
    (by rounded joint values) so that the pictures do not depend on the solver's order."""
    found = robot.ik_all(robot.fk(q))
    assert isinstance(found, IKSolutionSet)  # one target: its solution set
    sols = list(found.q[found.success])
    return sorted(sols, key=lambda v: [round(float(x), 6) for x in v])


def ur5_circle(robot: Robot, steps: int = 48, radius: float = 0.12) -> MotionProtocol:
    """A horizontal TCP circle (m) at fixed orientation, solved step by step by IK with the
    previous step as the start (one silhouette throughout); deviation measured by FK."""
    q = np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.2])
    pose = robot.fk(q)
    centre = pose[:3, 3] - np.array([radius, 0.0, 0.0])
    t = np.linspace(0.0, 2.0 * np.pi, steps)
    qs, tcp = [], []
    for a in t:
        target = pose.copy()
        target[:3, 3] = centre + radius * np.array([np.cos(a), np.sin(a), 0.0])
        res = robot.ik(target, q0=q)
        q = np.asarray(res.q, dtype=float)
        qs.append(q)
        tcp.append(target[:3, 3])
    qa = np.array(qs)
    dev = np.linalg.norm(robot.fk(qa)[:, :3, 3] - np.array(tcp), axis=1)
    return MotionProtocol(np.arange(steps, dtype=float), np.linspace(0.0, 4.0, steps), qa,
                          np.array(tcp), dev)


def build(outdir: str | Path) -> list[Path]:
    """Write every picture into ``outdir``; returns the files written."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    written = []

    arm = load("brodtmann-fig2")
    q = arm.to_si([25, 35, 70, 0, 40, 0, 30, 0])
    # the first silhouette carries the labels; mechanical zero (the paper's Fig. 2) behind it
    written.append(_picture(arm, [Silhouette(q, "q = 25 35 70 0 40 0 30 0 deg"),
                                  Silhouette(arm.zero(), "mechanical zero", "#b0b6c2")],
                            out / "fig2-arm.png", caption=arm.table.title))

    scara = load("brodtmann-fig3-scara")
    qs = scara.to_si([35, 70, 40, 120, 20, -30])
    written.append(_picture(scara, [Silhouette(qs)], out / "scara.png",
                            caption=scara.table.title, azimuth=-25.0, elevation=22.0))
    # the paper's Fig. 4 style: a plan projection with the alternative silhouette in blue
    sols = _solutions(scara, qs)
    written.append(_picture(
        scara, [Silhouette(q, f"IK solution {i + 1}") for i, q in enumerate(sols)],
        out / "scara-plan.png", kind="plan",
        caption=f"{scara.name}: plan view of its {len(sols)} IK silhouettes for one TCP pose"))

    if "ur5" in robots():
        ur5 = load("ur5")
        motion = ur5_circle(ur5)
        n = len(motion)
        sils = [Silhouette(motion.q[0], "step 0")] + [
            Silhouette(motion.q[i], f"step {i}", c)
            for i, c in ((n // 3, "#8fb4d9"), (2 * n // 3, "#e6a3a3"))]
        written.append(_picture(ur5, sils, out / "ur5-path.png", path=motion.tcp,
                                deviation=motion.deviation, azimuth=-50.0, elevation=25.0,
                                caption="UR5: a 120 mm TCP circle solved by IK, "
                                "path coloured by the FK-measured deviation"))
        gif = out / "ur5-path.gif"
        render_gif(ur5, motion, gif, width=400, height=300, every=2, azimuth=-50.0,
                   elevation=25.0, labels=False, caption="UR5 circle")
        written.append(gif)
        sols = _solutions(ur5, motion.q[0])
        written.append(_picture(
            ur5, [Silhouette(q, f"solution {i + 1}") for i, q in enumerate(sols)],
            out / "ur5-ik-all.png", labels=False, azimuth=-50.0, elevation=25.0,
            caption=f"UR5: all {len(sols)} IK silhouettes (Robot.ik_all) of one TCP pose"))
    return written


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m r3kin.render.gallery",
                                     description="Regenerate the README pictures.")
    parser.add_argument("outdir", nargs="?", default="docs/img")
    args = parser.parse_args(argv)
    for path in build(args.outdir):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
