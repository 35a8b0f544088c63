"""Whole trees (``--all-chains``, several ``--tip``) and MuJoCo as a second reference for
URDF (``--reference pinocchio,mujoco``), checked with MuJoCo's API directly."""

from __future__ import annotations

import json

import numpy as np
import pytest
from mj_reference import mj_worst, mujoco

import r3kin
from r3kin.cli import main
from r3kin.convert.sources import CATALOG, erd_share_dir
from r3kin.convert.tree import urdf_chains

pytest.importorskip("pinocchio")

TOL = 1e-12
BAXTER = "robots/baxter_description/urdf/baxter.urdf"
TALOS = "robots/talos_data/robots/talos_reduced.urdf"


@pytest.mark.parametrize("name", list(CATALOG))
def test_bundled_tables_agree_with_mujoco_compiling_their_urdf(name):
    from r3kin_validation.mujoco_model import model_from_urdf
    from r3kin_validation.urdf_mimic import urdf_mimics

    robot = r3kin.load(name)
    urdf = erd_share_dir() / CATALOG[name].file
    model = model_from_urdf(urdf)
    # MuJoCo keeps a URDF <mimic> as a joint equality, which kinematics ignores: apply the
    # URDF's relation to the followers of this chain (panda-right-finger)
    relations = {y: (x, o, m) for y, (x, m, o) in urdf_mimics(urdf.read_text()).items()
                 if y in robot.coupled_joints}
    q = np.random.default_rng(3).uniform(-2, 2, size=(12, robot.dof))
    lim = robot.limits
    q = np.clip(q, np.where(np.isfinite(lim[:, 0]), lim[:, 0], -2),
                np.where(np.isfinite(lim[:, 1]), lim[:, 1], 2))
    assert mj_worst(robot, model, q, body=CATALOG[name].tip_link, relations=relations) <= TOL


def test_all_chains_of_baxter_validate(tmp_path, capsys):
    path = str(erd_share_dir() / BAXTER)
    report, md = tmp_path / "r.json", tmp_path / "r.md"
    assert main(["validate", path, "--all-chains", "--skip-leaf", "*_r_finger_tip",
                 "--samples", "8", "--no-ik", "--no-progress", "--json", str(report),
                 "--md", str(md)]) == 0
    assert "- baxter.urdf: 21 of 21 chains from 'base' pass" in md.read_text()
    out = capsys.readouterr().out
    tree = urdf_chains(path, skip_leaf=["*_r_finger_tip"])
    doc = json.loads(report.read_text())
    assert len(doc["robots"]) == len(tree.chains) == 21
    assert {r["name"] for r in doc["robots"]} == {f"baxter:{c.tip}" for c in tree.chains}
    assert "baxter.urdf: 21 of 21 chains from 'base' pass" in out
    assert "skipped leaf r_gripper_r_finger_tip: matches --skip-leaf '*_r_finger_tip'" in out
    assert "skipped leaf pedestal: no moving joint" in out


def test_all_chains_fail_loudly_on_a_refused_chain(tmp_path, capsys):
    """A branch the converter refuses (a planar joint) fails with its located error; the
    other branch still passes, and the report names both."""
    lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    path = tmp_path / "two.urdf"
    path.write_text(f"""<robot name="two"><link name="base"/><link name="a"/><link name="b"/>
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>{lim}</joint>
  <joint name="jb" type="planar"><parent link="base"/><child link="b"/>
    <origin xyz="0 0.2 0"/><axis xyz="0 0 1"/></joint></robot>""")
    assert main(["validate", str(path), "--all-chains", "--samples", "2", "--no-ik",
                 "--no-progress"]) == 1
    out = capsys.readouterr().out
    assert "two.urdf: 1 of 2 chains from 'base' pass; failing: b" in out
    assert "joint 'jb'" in out and "planar" in out


def test_talos_every_chain_against_both_engines(capsys):
    path = str(erd_share_dir() / TALOS)
    assert main(["validate", path, "--all-chains", "--reference", "pinocchio,mujoco",
                 "--samples", "6", "--no-ik", "--no-progress"]) == 0
    assert "talos_reduced.urdf: 16 of 16 chains from 'base_link' pass" in capsys.readouterr().out


def test_convert_several_tips_writes_one_table_each(tmp_path, capsys):
    path = str(erd_share_dir() / BAXTER)
    out = tmp_path / "tables"
    assert main(["convert", path, "--tip", "left_gripper", "--tip", "right_gripper",
                 "-o", str(out)]) == 0
    left = r3kin.load(str(out / "baxter-left_gripper.toml"))
    right = r3kin.load(str(out / "baxter-right_gripper.toml"))
    assert left.dof == right.dof == 7
    assert left.joint_names[0] == "left_s0" and right.joint_names[0] == "right_s0"
    # A bad tip among several writes nothing.
    again = tmp_path / "again"
    assert main(["convert", path, "--tip", "left_gripper", "--tip", "nope", "-o",
                 str(again)]) == 2
    assert not again.exists()
    assert "tip link 'nope'" in capsys.readouterr().err


def test_references_that_disagree_are_reported():
    """A MuJoCo model whose URDF differs from the one Pinocchio reads (one origin moved):
    the check between the two references fails and names the pair."""
    from r3kin_validation.cases import Case
    from r3kin_validation.description_cases import disagreement_checks
    from r3kin_validation.mujoco_model import MujocoReference, model_from_urdf_text
    from r3kin_validation.pinocchio_model import PinocchioReference, model_from_urdf
    from r3kin_validation.results import Thresholds

    src = CATALOG["ur5"]
    urdf = erd_share_dir() / src.file
    robot = r3kin.load("ur5")
    text = urdf.read_text().replace('xyz="0.0 0.0 0.089159"', 'xyz="0.0 0.0 0.0892"', 1)
    assert text != urdf.read_text()
    pin_ref = PinocchioReference(model_from_urdf(urdf), robot.joint_names, src.tip_link)
    mj_ref = MujocoReference(model_from_urdf_text(text), robot.joint_names, src.tip_link)
    q = np.random.default_rng(0).uniform(-1, 1, size=(5, 6))
    checks = disagreement_checks(Case("ur5", "urdf", "", robot), q,
                                 {"pinocchio-urdf": pin_ref.evaluate(q),
                                  "mujoco-urdf": mj_ref.evaluate(q)}, Thresholds())
    bad = {c.name for c in checks if not c.passed}
    assert "tcp_position" in bad
    assert all(c.reference == "pinocchio-urdf~mujoco-urdf" for c in checks)
    assert mujoco.__version__


def test_second_reference_exposes_a_reference_quirk(tmp_path):
    """An axis 2e-13 off z: MuJoCo keeps it as written, as r3kin does (Pinocchio 4 rounds
    near-aligned axes to an exact z, ~5e-13 m at this reach). The report's cross-reference
    check carries the difference between the engines, whatever Pinocchio does."""
    from r3kin_validation.cases import build_case
    from r3kin_validation.runner import RunConfig, validate_case

    lim = '<limit lower="-3" upper="3" effort="1" velocity="1"/>'
    path = tmp_path / "tilted.urdf"
    path.write_text(f"""<robot name="t"><link name="base"/><link name="a"/><link name="b"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.3"/><axis xyz="2e-13 0 1"/>{lim}</joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0 0 1.3"/><axis xyz="0 1 0"/>{lim}</joint></robot>""")
    case = build_case(str(path), tmp_path, references=("pinocchio", "mujoco"))
    rep = validate_case(case, RunConfig(samples=50, ik=False))
    got = {c.key: c.max for c in rep.checks}
    assert got["mujoco-urdf:tcp_position"] <= 1e-15
    assert got["mujoco-urdf:jacobian_angular"] <= 1e-15
    cross = got["pinocchio-urdf~mujoco-urdf:tcp_position"]
    assert abs(cross - got["pinocchio-urdf:tcp_position"]) <= 1e-15


def test_frames_mujoco_lacks_are_listed_not_skipped():
    from r3kin_validation.mujoco_model import MujocoReference, missing_bodies, model_from_urdf
    from r3kin_validation.pinocchio_model import MappingError

    src = CATALOG["ur5"]
    robot = r3kin.load("ur5")
    model = model_from_urdf(erd_share_dir() / src.file)
    assert missing_bodies(model, [*robot.frame_names, "ghost"]) == ["ghost"]
    ref = MujocoReference(model, robot.joint_names, src.tip_link,
                          frame_names=[*robot.frame_names, "ghost"])
    assert ref.unmapped_frames == ["ghost"]
    assert "ghost" not in ref.evaluate(np.zeros((1, 6))).frames
    with pytest.raises(MappingError, match=r"tip body 'ghost' is not in the MuJoCo model"):
        MujocoReference(model, robot.joint_names, "ghost")
    with pytest.raises(MappingError, match=r"joint 'nope' of the r3kin table is not in the "
                       "MuJoCo model"):
        MujocoReference(model, ("nope",), src.tip_link)
