"""``compare``: UR5 URDF against a UR5 DH table with another base, tool and zero offsets;
regression mode against an edited copy; mapping, signs, measurements, reports, CLI."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import r3kin
from r3kin import compare_report as rp
from r3kin.calibration.compare import compare, map_joints, parse_map
from r3kin.cli import main
from r3kin.measurements import save_csv

DATA = Path(__file__).parent / "data"
DH = DATA / "ur5_dh_shifted.toml"


@pytest.fixture(scope="module")
def ur5_urdf() -> Path:
    try:
        from r3kin.convert.sources import erd_share_dir

        path = erd_share_dir() / "robots/ur_description/urdf/ur5_robot.urdf"
    except FileNotFoundError:
        pytest.skip("example-robot-data is not installed")
    return path


def _longer(name: str, row: int, by: float) -> r3kin.Robot:
    t = r3kin.load(name).table
    rows = list(t.rows)
    rows[row] = replace(rows[row], length=rows[row].length + by)
    return r3kin.Robot(replace(t, rows=tuple(rows)))


def test_urdf_against_dh_with_base_tool_offsets_fit(ur5_urdf, capsys):
    code = main(["compare", str(ur5_urdf), str(DH), "--tip-a", "tool0",
                 "--fit", "base,tool,offsets", "--samples", "300"])
    out = capsys.readouterr().out
    assert code == 0, out
    tcp = next(line for line in out.splitlines() if line.startswith("tcp"))
    assert float(tcp.split()[-5]) <= 1e-9  # position max
    # the DH file's theta offsets (3, -2, 4, 1.5 deg on joints 2..5) come back, in A's rad
    a = r3kin.from_urdf(ur5_urdf, tip_link="tool0")
    b = r3kin.convert.from_dh_file(DH)
    res = compare(a, b, fit=("base", "tool", "offsets"), samples=200, fit_samples=100)
    assert res.passed and res.tcp.max_position() <= 1e-9 and res.tcp.max_rotation() <= 1e-9
    fitted = {c.name: c.value for c in res.fitted}
    assert abs(abs(fitted["offset shoulder_lift_joint"]) - np.deg2rad(3.0)) < 1e-9
    assert abs(abs(fitted["offset wrist_1_joint"]) - np.deg2rad(4.0)) < 1e-9
    # without the fit the two descriptions disagree by metres
    assert not compare(a, b, samples=50).passed


def test_one_length_off_fails_at_the_point_after_it(tmp_path, capsys):
    golden = tmp_path / "golden.toml"
    r3kin.load("ur5").save(golden)
    edited = tmp_path / "edited.toml"
    _longer("ur5", 2, 1e-3).save(edited)  # row C/D 1 mm longer
    assert main(["compare", str(golden), str(golden)]) == 0
    capsys.readouterr()
    code = main(["compare", str(golden), str(edited), "--json", str(tmp_path / "c.json"),
                 "--junit", str(tmp_path / "c.xml"), "--md", str(tmp_path / "c.md")])
    out = capsys.readouterr().out
    assert code == 1
    assert "first failing: point D (end of row C/D)" in out
    doc = json.loads((tmp_path / "c.json").read_text())
    assert doc["first_failure"] == "point D" and not doc["passed"]
    items = {i["name"]: i for i in doc["items"]}
    assert items["point C"]["passed"] and not items["point D"]["passed"]
    assert abs(items["point D"]["position_max_m"] - 1e-3) < 1e-12
    suite = ET.parse(tmp_path / "c.xml").getroot()
    assert int(suite.get("failures")) > 0 and int(suite.get("tests")) == len(doc["items"])
    assert "❌ FAIL" in (tmp_path / "c.md").read_text()


def test_regression_mode_golden_table_against_its_urdf(ur5_urdf, tmp_path):
    golden = tmp_path / "golden.toml"
    r3kin.from_urdf(ur5_urdf, "base_link", "tool0").save(golden)
    assert main(["compare", str(golden), str(ur5_urdf), "--tip", "tool0",
                 "--samples", "100"]) == 0


def test_one_length_off_fails_with_the_fit_too(ur5_urdf):
    a = r3kin.from_urdf(ur5_urdf, tip_link="tool0")
    b = _longer("ur5", 4, 1e-3)  # the forearm E/F
    res = compare(a, b, fit=("base", "tool", "offsets"), samples=200)
    assert not res.passed
    assert 1e-5 < res.tcp.max_position() < 2e-3


def test_joint_map_and_sign_fit():
    a = r3kin.load("ur5")
    t = a.table
    rows = []
    for row in t.rows:  # rename the joints; flip the sign of elbow and wrist_2
        js = tuple(replace(j, name="b_" + j.name,
                           sign=-j.sign if j.name in ("elbow_joint", "wrist_2_joint")
                           else j.sign) for j in row.joints)
        rows.append(replace(row, joints=js))
    b = r3kin.Robot(replace(t, rows=tuple(rows), frames=()))
    assert [p.b for p in map_joints(a, b)] == list(b.joint_names)  # by order
    res = compare(a, b, fit=("signs",), samples=100)
    assert res.passed, rp.to_text(res)
    assert {p.a for p in res.joints if p.sign < 0} == {"elbow_joint", "wrist_2_joint"}
    explicit = parse_map("elbow_joint=-b_elbow_joint,wrist_2_joint=-b_wrist_2_joint")
    assert compare(a, b, joint_map=explicit, samples=100).passed
    with pytest.raises(ValueError, match="no joint"):
        map_joints(a, b, parse_map("nope=b_elbow_joint"))
    with pytest.raises(ValueError, match="A_JOINT=B_JOINT"):
        parse_map("elbow_joint")


def test_compare_against_measurements(tmp_path):
    a = r3kin.load("panda")
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, (60, 7))
    base = np.eye(4)
    base[:3, 3] = [0.2, -0.1, 0.05]
    save_csv(tmp_path / "m.csv", a, q, base @ a.fk(q))
    assert main(["compare", "panda", str(tmp_path / "m.csv")]) == 1
    assert main(["compare", "panda", str(tmp_path / "m.csv"), "--fit", "base"]) == 0


def test_usage_errors_exit_2(tmp_path, capsys):
    assert main(["compare", "ur5", "panda"]) == 2  # 6 vs 7 joints
    assert main(["compare", "ur5", "ur3", "--fit", "colour"]) == 2
    assert main(["compare", "ur5", str(tmp_path / "missing.toml")]) == 2
    err = capsys.readouterr().err
    assert "7 joints" in err or "6 joints" in err


@given(st.text(max_size=60))
def test_fuzz_map_option_raises_only_value_errors(text):
    a = r3kin.load("ur5")
    try:
        mapping = parse_map(text)
        map_joints(a, a, mapping)
    except ValueError as exc:
        assert "--map" in str(exc) or "joint" in str(exc)


# -- xacro and MJCF sides (the converters' own tests check them against Pinocchio/MuJoCo) ----
_MJCF = """<mujoco model="two"><worldbody>
<body name="b1" pos="0 0 0.2"><joint name="j1" axis="0 0 1"/><geom size=".05"/>
  <body name="b2" pos="0 0.05 0.3"><joint name="j2" axis="0 1 0"/><geom size=".05"/>
    <site name="tcp" pos="{x} 0 0"/></body></body></worldbody></mujoco>"""

_URDF_TWO = """<robot name="two"><link name="world"/><link name="b1"/><link name="b2"/>
<link name="tcp"/>
<joint name="j1" type="continuous"><parent link="world"/><child link="b1"/>
  <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/></joint>
<joint name="j2" type="continuous"><parent link="b1"/><child link="b2"/>
  <origin xyz="0 0.05 0.3"/><axis xyz="0 1 0"/></joint>
<joint name="t" type="fixed"><parent link="b2"/><child link="tcp"/>
  <origin xyz="0.1 0 0"/></joint></robot>"""


@pytest.mark.parametrize(("reach", "expect"), [("0.4", 0), ("0.41", 1)])
def test_xacro_side_against_its_hand_written_urdf(tmp_path, reach, expect, capsys):
    pytest.importorskip("xacro")
    from test_convert_xacro import make_packages, plain_urdf

    xacro_file, packages = make_packages(tmp_path)
    urdf = tmp_path / "arm.urdf"
    urdf.write_text(plain_urdf(0.4))
    args = ["compare", str(xacro_file), str(urdf), "--tip", "tool0", "--samples", "50",
            "--xacro-arg", f"reach:={reach}"]
    for name, folder in packages.items():
        args += ["--package", f"{name}={folder}"]
    assert main(args) == expect
    out = capsys.readouterr().out
    assert ("FAIL" in out) == bool(expect)


@pytest.mark.parametrize(("x", "expect"), [("0.1", 0), ("0.1001", 1)])
def test_mjcf_side_with_tip_site_against_a_urdf(tmp_path, x, expect):
    pytest.importorskip("mujoco")
    mjcf = tmp_path / "two.xml"
    mjcf.write_text(_MJCF.format(x=x))
    urdf = tmp_path / "two.urdf"
    urdf.write_text(_URDF_TWO)
    assert main(["compare", str(mjcf), str(urdf), "--tip-site-a", "tcp", "--tip-b", "tcp",
                 "--samples", "50"]) == expect
    # --tip-site (both) reaches the MJCF side only; --tip names the URDF link.
    assert main(["compare", str(urdf), str(mjcf), "--tip-site", "tcp", "--tip-a", "tcp",
                 "--samples", "50"]) == expect


def test_description_options_on_the_wrong_side_exit_2(tmp_path, capsys):
    urdf = tmp_path / "two.urdf"
    urdf.write_text(_URDF_TWO)
    assert main(["compare", str(urdf), "ur5", "--tip-site", "tcp"]) == 2
    assert "--tip-site" in capsys.readouterr().err
    assert main(["compare", str(urdf), "ur5", "--xacro-arg", "a:=1"]) == 2
    assert "xacro" in capsys.readouterr().err
    assert main(["calibrate", "ur5", "--plan", "5", "--tip-site", "tcp"]) == 2
    assert "--tip-site" in capsys.readouterr().err


def test_calibrate_plans_on_a_mjcf_and_a_xacro_model(tmp_path, capsys):
    pytest.importorskip("mujoco")
    pytest.importorskip("xacro")
    from test_convert_xacro import make_packages

    mjcf = tmp_path / "two.xml"
    mjcf.write_text(_MJCF.format(x="0.1"))
    out = tmp_path / "plan.csv"
    assert main(["calibrate", str(mjcf), "--tip-site", "tcp", "--plan", "8", "-o",
                 str(out), "--no-progress"]) == 0
    assert out.read_text().count("\n") >= 8
    xacro_file, packages = make_packages(tmp_path / "x")
    args = ["calibrate", str(xacro_file), "--tip", "tool0", "--plan", "8", "-o",
            str(tmp_path / "plan2.csv"), "--no-progress"]
    for name, folder in packages.items():
        args += ["--package", f"{name}={folder}"]
    assert main(args) == 0
