"""The validation harness itself: a hand-written URDF and its hand-written NVO table agree
with Pinocchio; broken tables fail naming robot, check and error size; report formats;
exit codes; a robot that does not load is a reported failure."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import r3kin
from r3kin import Frame, NvoTable, Robot, Row
from r3kin.cli import main

pytest.importorskip("pinocchio")  # the harness imports it; skip, not error, without it

from r3kin_validation import report as rp
from r3kin_validation.results import Thresholds
from r3kin_validation.runner import RunConfig, run

# A 3-joint arm written twice by hand: as URDF (revolute, continuous, prismatic joints and a
# rotated tool frame) and as the NVO table a converter should make of it.
TINY_URDF = """<?xml version="1.0"?>
<robot name="tiny">
  <link name="base_link"/><link name="link1"/><link name="link2"/><link name="link3"/>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 1 0"/></joint>
  <joint name="j3" type="prismatic"><parent link="link2"/><child link="link3"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.2" effort="1" velocity="1"/></joint>
  <joint name="tj" type="fixed"><parent link="link3"/><child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/></joint>
</robot>
"""
TOOL = ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0))  # Ry(pi/2): x, y, z axes


def tiny_table(urdf: Path, *, flip: bool = False, length: float = 0.2) -> NvoTable:
    """The NVO table of TINY_URDF; ``flip`` turns j2's axis over, ``length`` is row B/C."""
    rows = (
        Row.rotary((0, 0, 1), 0.1, "j1", limits=(-3, 3)),
        Row.fixed((0, 0, 1), length),
        Row.rotary((0, -1 if flip else 1, 0), 0.0, "j2"),
        Row.telescope((1, 0, 0), 0.3, "j3", limits=(0, 0.2)),
        Row.fixed((1, 0, 0), 0.1),
    )
    frames = (Frame("link1", 1, 0), Frame("link2", 3, 2), Frame("link3", 4, 3),
              Frame("tool", 5, 4, TOOL))
    return NvoTable(rows, tool_axes=TOOL, frames=frames, name="tiny",
                    source={"kind": "urdf", "file": str(urdf), "base_link": "base_link",
                            "tip_link": "tool"})


def write_tiny(folder: Path, name: str = "tiny", **broken: object) -> Path:
    urdf = folder / "tiny.urdf"
    urdf.write_text(TINY_URDF)
    table = tiny_table(urdf, **broken)  # type: ignore[arg-type]
    table = NvoTable(table.rows, tool_axes=table.tool_axes, frames=table.frames, name=name,
                     source=table.source)
    path = folder / f"{name}.toml"
    Robot(table).save(path)
    return path


FAST = RunConfig(samples=40, ik_samples=5)


def test_hand_written_urdf_agrees_with_pinocchio(tmp_path: Path) -> None:
    rep = run([str(write_tiny(tmp_path))], FAST)
    (robot,) = rep.robots
    assert robot.passed, robot.failures
    names = {c.name for c in robot.checks}
    assert {"tcp_position", "tcp_rotation", "frame_position", "frame_rotation", "joint_axis",
            "joint_origin", "jacobian_linear", "jacobian_angular", "batch_vs_single"} <= names
    assert robot.largest(("tcp_position",)) < 1e-14
    frames = next(c for c in robot.checks if c.name == "frame_position")
    assert frames.items == 4  # link1, link2, link3, tool


@pytest.mark.parametrize(
    ("broken", "check", "item", "low"),
    [({"flip": True}, "joint_axis", "j2", 3.0),  # antiparallel axis: pi rad
     ({"length": 0.25}, "frame_position", "link2", 0.049)],  # 5 cm too long
)
def test_broken_table_fails_naming_robot_check_and_error(
        tmp_path: Path, broken: dict[str, object], check: str, item: str, low: float,
        capsys: pytest.CaptureFixture[str]) -> None:
    table = write_tiny(tmp_path, name="broken-tiny", **broken)
    junit = tmp_path / "r.xml"
    status = main(["validate", str(table), "--samples", "30", "--no-ik", "--no-progress",
                   "--junit", str(junit)])
    out = capsys.readouterr().out
    assert status == 1
    line = next(ln for ln in out.splitlines()
                if ln.startswith("FAIL broken-tiny") and f":{check}:" in ln)
    assert f"at {item}" in line
    size = float(line.split("max error ")[1].split()[0])
    assert size > low
    cases = ET.parse(junit).getroot().iter("testcase")
    failed = {c.get("name"): c.find("failure") for c in cases if c.find("failure") is not None}
    assert f"pinocchio-urdf:{check}" in failed
    msg = failed[f"pinocchio-urdf:{check}"].get("message")  # type: ignore[union-attr]
    assert "max error" in msg and item in msg  # type: ignore[operator]


def test_reports_formats_and_exit_codes(tmp_path: Path) -> None:
    good = write_tiny(tmp_path)
    md, js, xml, plots = (tmp_path / "r.md", tmp_path / "r.json", tmp_path / "r.xml",
                          tmp_path / "plots")
    status = main(["validate", str(good), "--samples", "20", "--ik-samples", "4",
                   "--no-progress", "--md", str(md), "--json", str(js), "--junit", str(xml),
                   "--plots", str(plots), "--seed", "3"])
    assert status == 0
    data = json.loads(js.read_text())
    # MuJoCo's version is recorded when it is installed (the second reference).
    assert set(data["versions"]) - {"mujoco"} == {"r3kin", "pinocchio", "numpy", "python"}
    assert data["versions"]["r3kin"] == r3kin.__version__
    assert data["seed"] == 3 and data["samples"] == 20
    assert data["thresholds"]["position_m"] == 1e-12
    assert data["thresholds"]["rotation_rad"] == 1e-12
    assert "reach" in data["thresholds"]["position_scaling"]
    (robot,) = data["robots"]
    assert robot["passed"] and robot["checks"]
    assert all(c["max"] is not None and c["threshold"] > 0 for c in robot["checks"])
    root = ET.parse(xml).getroot()
    assert root.tag == "testsuites" and root.get("failures") == "0"
    names = [c.get("name") for c in root.iter("testcase")]
    assert "pinocchio-urdf:tcp_position" in names
    assert all(c.get("classname") == "r3kin.validate.tiny" for c in root.iter("testcase"))
    text = md.read_text()
    assert "r3kin validate — ✅ PASS" in text and "| tiny |" in text
    assert "max(1, reach / 1 m)" in text
    pngs = sorted(p.name for p in plots.glob("*.png"))
    assert "tiny-fk.png" in pngs
    assert "](plots/tiny-fk.png)" in text


def test_unloadable_robot_is_a_reported_failure(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    good = write_tiny(tmp_path)
    missing = tmp_path / "nope.toml"
    xml = tmp_path / "r.xml"
    status = main(["validate", str(good), str(missing), "--samples", "10", "--no-ik",
                   "--no-progress", "--junit", str(xml)])
    out = capsys.readouterr().out
    assert status == 1
    assert "FAIL nope: cannot load" in out
    root = ET.parse(xml).getroot()
    suites = {s.get("name"): s for s in root.iter("testsuite")}
    assert suites["r3kin.validate.tiny"].get("failures") == "0"
    assert suites["r3kin.validate.nope"].get("errors") == "1"


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", "--no-progress"]) == 2
    assert "at least one ROBOT" in capsys.readouterr().err


def test_ik_not_available_when_no_strategy(tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    import r3kin_validation.ik_check as ik

    monkeypatch.setattr(ik, "load_strategies", lambda: {})
    rep = run([str(write_tiny(tmp_path))], FAST)
    (robot,) = rep.robots
    (summary,) = robot.ik
    assert not summary.available
    assert summary.describe().startswith("IK: not available")
    assert "not available" in rp.to_markdown(rep)
    assert robot.passed  # IK is reported, not required, by default
    strict = run([str(write_tiny(tmp_path))],
                 RunConfig(samples=10, ik_samples=5, thresholds=Thresholds(ik_required=True)))
    assert not strict.passed
    assert any("IK: not available" in f for f in strict.failures)


def test_ik_figures_measured_by_pinocchio(tmp_path: Path) -> None:
    from r3kin_validation.ik_check import applicable

    robot = r3kin.load(str(write_tiny(tmp_path)))
    if not applicable(robot):
        pytest.fail("expected a general IK strategy (numeric) to apply to a 3-dof arm; "
                    f"registered: {sorted(r3kin.ik.STRATEGIES)}")
    rep = run([str(write_tiny(tmp_path))], RunConfig(samples=5, ik_samples=8))
    assert sum(s.primary for s in rep.robots[0].ik) == 1
    for s in rep.robots[0].ik:
        assert s.available and s.n == 8
        assert s.disagreements == 0  # r3kin's own FK verdict agrees with Pinocchio's
        assert s.position_errors.shape == (8,) and np.all(np.isfinite(s.position_errors))
        assert s.seconds > 0 and 0.0 <= s.success_rate <= 1.0


def test_ik_solutions_per_target_reported_and_remeasured() -> None:
    rep = run(["ur5", "panda"], RunConfig(samples=5, ik_samples=6))
    by = {r.name: {s.strategy: s for s in r.ik} for r in rep.robots}
    ana = by["ur5"]["analytic"]
    assert ana.solutions.shape == (6,) and np.all(ana.solutions >= 1)
    assert np.all(ana.solutions <= 8) and np.all(ana.solutions_in_limits <= ana.solutions)
    assert ana.contains_generator == 1.0
    red = by["panda"]["redundant"]
    assert np.all(red.solutions > 8)  # the self-motion, sampled
    assert red.contains_generator is None
    assert by["panda"]["numeric"].solutions.size == 0  # no batched enumeration: not invented
    md = rp.to_markdown(rep)
    assert "ik_all solutions per target" in md
    assert f"{np.mean(ana.solutions):.3g} ({np.mean(ana.solutions_in_limits):.3g})" in md


def test_position_threshold_scales_with_reach() -> None:
    th = Thresholds(position=1e-12)
    assert th.position_for(0.5) == 1e-12
    assert math.isclose(th.position_for(3.0), 3e-12)


def test_broken_dh_table_fails_against_the_dh_references(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    from r3kin.convert.dh import from_dh_file

    dh_file = tmp_path / "arm-dh.toml"
    rows = ('rows = [\n'
            '  { a = 0.0, alpha = 1.5707963267948966, d = 0.3, theta = 0.0, type = "R" },\n'
            '  { a = 0.4, alpha = 0.0, d = 0.0, theta = 0.0, type = "R", offset = 0.2 },\n'
            '  { a = 0.3, alpha = 0.0, d = 0.0, theta = 0.0, type = "R", flip = true },\n'
            ']\n')
    dh_file.write_text(f'format = "r3kin-dh/1"\nname = "arm-dh"\nconvention = "standard"\n'
                       f'{rows}')
    table = tmp_path / "arm-dh-nvo.toml"
    from_dh_file(dh_file).save(table)
    assert main(["validate", str(table), "--samples", "20", "--no-ik", "--no-progress"]) == 0
    capsys.readouterr()
    # The NVO table stays; the DH source now says the second link is 1 cm longer.
    dh_file.write_text(dh_file.read_text().replace("a = 0.4", "a = 0.41"))
    assert main(["validate", str(table), "--samples", "20", "--no-ik", "--no-progress"]) == 1
    out = capsys.readouterr().out
    assert "FAIL arm-dh: dh-product:tcp_position: max error" in out
    assert "FAIL arm-dh: pinocchio-dh:tcp_position: max error" in out
    assert "at dh_2" in out  # the first DH frame after the wrong link


def test_plots_without_matplotlib_give_the_install_hint(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    import builtins

    real_import = builtins.__import__

    def no_matplotlib(name: str, *args: object, **kwargs: object) -> object:
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError("No module named 'matplotlib'")
        return real_import(name, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    status = main(["validate", str(write_tiny(tmp_path)), "--samples", "5", "--no-ik",
                   "--no-progress", "--plots", str(tmp_path / "plots")])
    assert status == 2
    assert "pip install 'r3kin[plot]'" in capsys.readouterr().err


def test_the_cli_does_not_import_pinocchio() -> None:
    import subprocess
    import sys

    code = ("import sys, r3kin, r3kin.cli; r3kin.cli.build_parser(); "
            "r3kin.load('brodtmann-fig2').fk([0.0] * 8); "
            "assert 'pinocchio' not in sys.modules, 'r3kin imported pinocchio'")
    subprocess.run([sys.executable, "-c", code], check=True)
