"""Where the converted robots come from: example-robot-data, found through its installed
distribution (never a hard-coded path), and the catalog of its serial arms.

Regenerate every ``robots/NAME.toml`` listed in :data:`CATALOG` with::

    python -m r3kin.convert.sources --regenerate          # all of them
    python -m r3kin.convert.sources --regenerate ur5 z1   # some
    python -m r3kin.convert.sources --list

Each table's ``source.file`` is relative to the example-robot-data share folder
(``.../cmeel.prefix/share/example-robot-data``); :func:`source_path` finds the URDF again.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..errors import InputError

ERD = "example-robot-data"


@lru_cache(maxsize=1)
def erd_share_dir() -> Path:
    """The installed example-robot-data share folder (holding ``robots/``).

    Looked up through the distribution's file list (cmeel wheels install it under
    ``cmeel.prefix/share/example-robot-data``); raises ``FileNotFoundError`` with the install
    command when the package is missing.
    """
    try:
        dist = importlib.metadata.distribution(ERD)
    except importlib.metadata.PackageNotFoundError:
        raise FileNotFoundError(
            "example-robot-data is not installed; pip install 'r3kin[validate]' "
            "(or pip install example-robot-data)"
        ) from None
    for f in dist.files or ():
        parts = Path(str(f)).parts
        if "share" in parts and ERD in parts and "robots" in parts:
            i = parts.index("robots")
            if parts[i - 1] == ERD:
                return Path(str(dist.locate_file(Path(*parts[:i])))).resolve()
    raise FileNotFoundError(f"{ERD} {dist.version} is installed but ships no robots/ folder")


#: The name the validation harness looks for.
example_robot_data_dir = erd_share_dir


@dataclass(frozen=True)
class Source:
    """One serial arm of example-robot-data: its URDF and the chain to convert."""

    file: str  # relative to erd_share_dir()
    base_link: str
    tip_link: str
    title: str
    notes: str


CATALOG: dict[str, Source] = {
    "ur3": Source(
        "robots/ur_description/urdf/ur3_robot.urdf", "base_link", "tool0",
        "Universal Robots UR3 (example-robot-data ur3_robot.urdf), base_link to tool0",
        "Base base_link (the robot's mounting frame; 'world' above it is an identity joint). "
        "Tip tool0, the ROS-Industrial tool flange; ee_link is the same point with another "
        "orientation.",
    ),
    "ur5": Source(
        "robots/ur_description/urdf/ur5_robot.urdf", "base_link", "tool0",
        "Universal Robots UR5 (example-robot-data ur5_robot.urdf), base_link to tool0",
        "Base base_link (the robot's mounting frame). Tip tool0, the ROS-Industrial tool "
        "flange; ee_link is the same point with another orientation.",
    ),
    "ur10": Source(
        "robots/ur_description/urdf/ur10_robot.urdf", "base_link", "tool0",
        "Universal Robots UR10 (example-robot-data ur10_robot.urdf), base_link to tool0",
        "Base base_link (the robot's mounting frame). Tip tool0, the ROS-Industrial tool "
        "flange.",
    ),
    "panda": Source(
        "robots/panda_description/urdf/panda.urdf", "panda_link0", "panda_hand",
        "Franka Emika Panda (example-robot-data panda.urdf), panda_link0 to panda_hand",
        "Base panda_link0 (the root). Tip panda_hand, the hand's mounting frame (flange "
        "panda_link8 turned -45 deg about z); the fingers (one mimics the other) are not "
        "on the chain.",
    ),
    "panda-right-finger": Source(
        "robots/panda_description/urdf/panda.urdf", "panda_link0", "panda_rightfinger",
        "Franka Emika Panda (example-robot-data panda.urdf), panda_link0 to the right finger",
        "A coupled chain: the seven arm joints, then the right finger's slide "
        "panda_finger_joint2, which mimics panda_finger_joint1 (multiplier 1, offset 0: both "
        "fingers open by the same distance). Its driver panda_finger_joint1 moves the left "
        "finger, off this chain, so it is a table driver: the robot's 8th variable, which "
        "turns no row itself and slides the last row through the coupling. Tip "
        "panda_rightfinger.",
    ),
    "kinova": Source(
        "robots/kinova_description/robots/kinova.urdf", "j2s6s200_link_base",
        "j2s6s200_end_effector",
        "Kinova Jaco2 j2s6s200 (example-robot-data kinova.urdf), link_base to end_effector",
        "Base j2s6s200_link_base (identical to the mounting block 'base'). Tip "
        "j2s6s200_end_effector, Kinova's tool frame between the fingers. Joints 1, 4, 6 are "
        "continuous (no limits).",
    ),
    "xarm7": Source(
        "robots/xarm_description/urdf/xarm7.urdf", "link_base", "link_eef",
        "UFactory xArm7 (example-robot-data xarm7.urdf), link_base to link_eef",
        "Base link_base (below it only the identity joint to 'world'). Tip link_eef, the "
        "end-effector flange (the only leaf).",
    ),
    "z1": Source(
        "robots/z1_description/urdf/z1.urdf", "link00", "gripperStator",
        "Unitree Z1 (example-robot-data z1.urdf), link00 to gripperStator",
        "Base link00 (the arm's base; 'world' above it is an identity joint). Tip "
        "gripperStator, the gripper's fixed jaw frame: the six arm joints; the gripper's "
        "own jaw joint (jointGripper) is not part of the arm.",
    ),
    "so100": Source(
        "robots/so_arm_description/urdf/so100.urdf", "base", "gripper",
        "SO-100 arm (example-robot-data so100.urdf), base to gripper",
        "Base 'base' (the root). Tip 'gripper', the link turned by wrist_roll: the five "
        "arm joints; the jaw joint is the gripper's own.",
    ),
    "so101": Source(
        "robots/so_arm_description/urdf/so101.urdf", "base_link", "gripper_frame_link",
        "SO-101 arm (example-robot-data so101.urdf), base_link to gripper_frame_link",
        "Base base_link (the root). Tip gripper_frame_link, the fixed TCP frame of the "
        "gripper: the five arm joints; the jaw joint is the gripper's own.",
    ),
    "talos-left-arm": Source(
        "robots/talos_data/robots/talos_left_arm.urdf", "arm_left_1_link",
        "wrist_left_ft_tool_link",
        "PAL TALOS left arm (example-robot-data talos_left_arm.urdf), arm_left_1_link to "
        "wrist_left_ft_tool_link",
        "Base arm_left_1_link, the root of this arm-only URDF (arm_left_1_joint is not in "
        "it). Tip wrist_left_ft_tool_link, the tool side of the wrist force-torque sensor; "
        "the gripper below it has mimic joints and is not part of the arm.",
    ),
    "baxter-left-arm": Source(
        "robots/baxter_description/urdf/baxter.urdf", "left_arm_mount", "left_gripper",
        "Rethink Baxter left arm (example-robot-data baxter.urdf), left_arm_mount to "
        "left_gripper",
        "Base left_arm_mount, where the arm is bolted to the torso (the CCR stays the "
        "robot's 'base' frame). Tip left_gripper, the endpoint frame of the standard "
        "gripper.",
    ),
    "tiago-arm": Source(
        "robots/tiago_description/robots/tiago.urdf", "torso_lift_link", "arm_tool_link",
        "PAL TIAGo arm (example-robot-data tiago.urdf), torso_lift_link to arm_tool_link",
        "Base torso_lift_link, the top of the torso lift, so the table is the 7-joint arm "
        "(torso at its zero; see tiago-torso-arm for the lift included). Tip "
        "arm_tool_link, the arm's tool flange.",
    ),
    "tiago-torso-arm": Source(
        "robots/tiago_description/robots/tiago.urdf", "torso_fixed_link", "arm_tool_link",
        "PAL TIAGo torso lift and arm (example-robot-data tiago.urdf), torso_fixed_link to "
        "arm_tool_link",
        "Base torso_fixed_link, the fixed part of the torso, so the prismatic "
        "torso_lift_joint is the first (telescope) row. Tip arm_tool_link, the tool flange.",
    ),
    "b1-z1-arm": Source(
        "robots/b1_description/urdf/b1-z1.urdf", "link00", "gripperStator",
        "Unitree Z1 arm on the B1 quadruped (example-robot-data b1-z1.urdf), link00 to "
        "gripperStator",
        "Base link00, the arm's mounting link on the trunk (point A is off the CCR origin: "
        "the CCR is the quadruped's 'base' frame, legs at zero). Tip gripperStator, as for "
        "the Z1.",
    ),
    "tiago-pro-left-arm": Source(
        "robots/tiago_pro_description/robots/tiago_pro.urdf", "torso_lift_link",
        "arm_left_tool_link",
        "PAL TIAGo Pro left arm (example-robot-data tiago_pro.urdf), torso_lift_link to "
        "arm_left_tool_link",
        "Base torso_lift_link, the top of the torso lift (torso at its zero), so the table is "
        "the 7-joint left arm. Tip arm_left_tool_link, the arm's tool flange.",
    ),
    "finger-edu": Source(
        "robots/finger_edu_description/robots/finger_edu.urdf", "base_link",
        "finger_tip_link",
        "TriFinger-Edu finger (example-robot-data finger_edu.urdf), base_link to "
        "finger_tip_link",
        "Base base_link (the root; the finger hangs 0.283 m above it). Tip finger_tip_link, "
        "the fingertip (the only leaf): a 3-joint serial chain.",
    ),
    "asr-twodof": Source(
        "robots/asr_twodof_description/urdf/TwoDofs.urdf", "ground", "Tip",
        "ASR two-DOF planar arm (example-robot-data TwoDofs.urdf), ground to Tip",
        "Base ground ('world' above it is an identity joint). Tip Tip, the end point (the "
        "only leaf): two parallel vertical axes.",
    ),
    "double-pendulum": Source(
        "robots/double_pendulum_description/urdf/double_pendulum.urdf", "base_link", "link2",
        "Double pendulum (example-robot-data double_pendulum.urdf), base_link to link2",
        "Base base_link (the root), tip link2 (the only leaf): two parallel x axes.",
    ),
}


def source_path(source: Mapping[str, Any]) -> Path:
    """The URDF file a table's ``source`` names: inside example-robot-data when
    ``package = "example-robot-data"``, else the path as written."""
    file = source.get("file")
    if not isinstance(file, str):
        raise InputError(f"the table's source names no file: {dict(source)!r}")
    if source.get("package") == ERD:
        return erd_share_dir() / file
    return Path(file)


def convert(name: str) -> Any:
    """Convert catalog entry ``name`` to a :class:`~r3kin.robot.Robot`."""
    from .urdf import from_urdf

    if name not in CATALOG:
        raise InputError(f"{name!r} is not in the catalog; known: {', '.join(CATALOG)}")
    s = CATALOG[name]
    return from_urdf(erd_share_dir() / s.file, s.base_link, s.tip_link, name=name,
                     title=s.title, notes=s.notes)


def regenerate(names: Sequence[str], out_dir: Path) -> list[Path]:
    """Write ``out_dir/NAME.toml`` for each catalog name; returns the paths written."""
    written = []
    for name in names:
        robot = convert(name)
        path = out_dir / f"{name}.toml"
        robot.save(path)
        written.append(path)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m r3kin.convert.sources",
        description="Convert the serial arms of example-robot-data to robots/NAME.toml.",
    )
    parser.add_argument("names", nargs="*", help="catalog names (default: all)")
    parser.add_argument("--regenerate", action="store_true", help="write the tables")
    parser.add_argument("--list", action="store_true", help="list the catalog")
    parser.add_argument("-o", "--out-dir", type=Path,
                        default=Path(__file__).resolve().parents[2] / "robots")
    args = parser.parse_args(argv)
    names = args.names or list(CATALOG)
    if args.list or not args.regenerate:
        for n in names:
            s = CATALOG[n]
            print(f"{n:18} {s.file}  {s.base_link} -> {s.tip_link}")
        return 0
    for p in regenerate(names, args.out_dir):
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
