"""xacro -> URDF -> NVO (``r3kin.from_urdf`` on ``*.xacro``) against Pinocchio's model of a
hand-written URDF of the same robot (so the reference shares no code with the expansion).

The xacro files are written here: a macro library in a support package found through
``$(find ...)``, an include through ``package://``, arguments with defaults.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from r3kin.cli import main
from r3kin.convert import from_urdf
from r3kin.convert.xacro import XacroError, expand_xacro
from r3kin.table import TableError

pin = pytest.importorskip("pinocchio")
pytest.importorskip("xacro")

TOL = 1e-12

MACROS = """<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="pi_2" value="${pi/2}"/>
  <xacro:macro name="segment" params="n parent z pitch axis:='0 0 1'">
    <link name="link${n}"/>
    <joint name="joint${n}" type="revolute">
      <parent link="${parent}"/><child link="link${n}"/>
      <origin xyz="0 0.01 ${z}" rpy="0 ${pitch} 0"/><axis xyz="${axis}"/>
      <limit lower="${-pi_2}" upper="${pi_2}" effort="1" velocity="1"/>
    </joint>
  </xacro:macro>
</robot>"""

TOOL = """<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="tool" params="parent">
    <link name="tool0"/>
    <joint name="tool_joint" type="fixed"><parent link="${parent}"/><child link="tool0"/>
      <origin xyz="0.05 0 0.1" rpy="${pi} 0 0"/></joint>
  </xacro:macro>
</robot>"""

ARM = """<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="reach" default="0.4"/>
  <xacro:arg name="prefix" default=""/>
  <xacro:include filename="$(find arm_support)/urdf/macros.xacro"/>
  <xacro:include filename="package://arm_tools/urdf/tool.xacro"/>
  <link name="base"><visual><geometry><mesh filename="package://arm_support/m.stl"/></geometry></visual></link>
  <xacro:segment n="1" parent="base" z="0.2" pitch="0"/>
  <xacro:segment n="2" parent="link1" z="$(arg reach)" pitch="0.3" axis="0 1 0"/>
  <xacro:segment n="3" parent="link2" z="${0.5 * $(arg reach)}" pitch="-0.2" axis="1 0 0"/>
  <xacro:tool parent="link3"/>
</robot>"""


def plain_urdf(reach: float) -> str:
    """The URDF the xacro above describes, written out by hand."""
    lim = '<limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1" velocity="1"/>'
    return f"""<robot name="arm"><link name="base"/><link name="link1"/><link name="link2"/>
  <link name="link3"/><link name="tool0"/>
  <joint name="joint1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0.01 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>{lim}</joint>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0 0.01 {reach!r}" rpy="0 0.3 0"/><axis xyz="0 1 0"/>{lim}</joint>
  <joint name="joint3" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="0 0.01 {0.5 * reach!r}" rpy="0 -0.2 0"/><axis xyz="1 0 0"/>{lim}</joint>
  <joint name="tool_joint" type="fixed"><parent link="link3"/><child link="tool0"/>
    <origin xyz="0.05 0 0.1" rpy="{math.pi!r} 0 0"/></joint></robot>"""


@pytest.fixture
def packages(tmp_path):
    """A description folder and two support packages whose folders are named differently
    from the packages (so only the package map can find them)."""
    return make_packages(tmp_path)


@pytest.fixture(scope="module")
def shared_packages(tmp_path_factory):
    return make_packages(tmp_path_factory.mktemp("xacro"))


def make_packages(tmp_path):
    support = tmp_path / "support-src" / "urdf"
    support.mkdir(parents=True)
    (support / "macros.xacro").write_text(MACROS)
    tools = tmp_path / "tools_checkout" / "urdf"
    tools.mkdir(parents=True)
    (tools / "tool.xacro").write_text(TOOL)
    desc = tmp_path / "desc"
    desc.mkdir()
    (desc / "arm.urdf.xacro").write_text(ARM)
    return desc / "arm.urdf.xacro", {"arm_support": tmp_path / "support-src",
                                     "arm_tools": tmp_path / "tools_checkout"}


def worst_vs_pinocchio(robot, urdf_text, n=20):
    model = pin.buildModelFromXML(urdf_text)
    data = model.createData()
    tip = model.getFrameId("tool0", pin.FrameType.BODY)
    q = np.random.default_rng(0).uniform(-1.5, 1.5, size=(n, robot.dof))
    tcp, jac = robot.fk(q), robot.jacobian(q)
    cols = [model.joints[model.getJointId(j)].idx_v for j in robot.joint_names]
    worst = 0.0
    for k, qk in enumerate(q):
        x = pin.neutral(model)
        for name, v in zip(robot.joint_names, qk):
            x[model.joints[model.getJointId(name)].idx_q] = v
        pin.computeJointJacobians(model, data, x)
        pin.updateFramePlacements(model, data)
        ref_j = pin.getFrameJacobian(model, data, tip, pin.LOCAL_WORLD_ALIGNED)[:, cols]
        worst = max(worst, np.abs(data.oMf[tip].homogeneous - tcp[k]).max(),
                    np.abs(ref_j - jac[k]).max())
    return worst


@pytest.mark.parametrize("reach", [None, 0.55])
def test_xacro_arm_matches_pinocchio(packages, reach):
    path, pkgs = packages
    args = {} if reach is None else {"reach": reach}
    robot = from_urdf(path, tip_link="tool0", packages=pkgs, xacro_args=args)
    assert robot.joint_names == ("joint1", "joint2", "joint3")
    assert robot.name == "arm"
    assert worst_vs_pinocchio(robot, plain_urdf(0.4 if reach is None else reach)) <= TOL


def test_package_uris_in_meshes_resolve(packages):
    path, pkgs = packages
    text = expand_xacro(path, pkgs)
    assert f'filename="{pkgs["arm_support"].resolve()}/m.stl"' in text


def test_unresolved_package_names_itself_and_the_asking_file(packages):
    path, pkgs = packages
    with pytest.raises(XacroError, match=r"arm\.urdf\.xacro.*package 'arm_support' is not "
                       r"resolved.*--package arm_support=DIR"):
        from_urdf(path, packages={})
    # package:// in an include asks from the including file; $(find) inside an included file
    # names that file.
    (pkgs["arm_tools"] / "urdf" / "tool.xacro").write_text(
        TOOL.replace('<link name="tool0"/>', '<xacro:include filename="$(find ghost)/x.xacro"/>'
                     '<link name="tool0"/>'))
    with pytest.raises(XacroError, match=r"tool\.xacro.*package 'ghost' is not resolved"):
        from_urdf(path, packages=pkgs)


def test_xacro_errors_name_the_file(packages, tmp_path):
    path, pkgs = packages
    with pytest.raises(XacroError, match=r"arm\.urdf\.xacro: package 'arm_support' maps to "
                       r"'.*nowhere', which is not a folder"):
        from_urdf(path, packages={**pkgs, "arm_support": tmp_path / "nowhere"})
    (pkgs["arm_support"] / "urdf" / "macros.xacro").write_text(
        MACROS.replace("<xacro:property", '<xacro:include filename="missing.xacro"/>'
                       "<xacro:property", 1))
    with pytest.raises(XacroError, match=r"macros\.xacro: xacro cannot expand it.*missing\.xacro"
                       r".*\(while expanding .*arm\.urdf\.xacro\)"):
        from_urdf(path, packages=pkgs)
    bad = tmp_path / "bad.xacro"
    bad.write_text('<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">'
                   '<link name="${undefined_thing}"/></robot>')
    with pytest.raises(XacroError, match=r"bad\.xacro: xacro cannot expand it.*undefined_thing"):
        from_urdf(bad)
    noarg = tmp_path / "noarg.urdf.xacro"
    noarg.write_text('<robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">'
                     '<link name="$(arg side)"/></robot>')
    with pytest.raises(XacroError, match=r"noarg\.urdf\.xacro.*undefined xacro argument "
                       r"'side'"):
        from_urdf(noarg)
    broken = tmp_path / "broken.xacro"
    broken.write_text("<robot><link name='a'></robot>")
    with pytest.raises(XacroError, match=r"broken\.xacro: xacro cannot expand it"):
        from_urdf(broken)


def test_cli_convert_and_validate_xacro(packages, tmp_path, capsys):
    path, pkgs = packages
    opts = [f"--package=arm_support={pkgs['arm_support']}",
            f"--package=arm_tools={pkgs['arm_tools']}", "--xacro-arg", "reach:=0.6"]
    out = tmp_path / "arm.toml"
    assert main(["convert", str(path), "--tip", "tool0", *opts, "-o", str(out)]) == 0
    assert out.is_file()
    assert main(["validate", str(path), "--tip", "tool0", *opts, "--samples", "20",
                 "--ik-samples", "2", "--no-progress", "--details"]) == 0
    assert "pinocchio-xacro:tcp_position" in capsys.readouterr().out
    # The saved table records the package map and the arguments: it validates on its own.
    assert main(["validate", str(out), "--samples", "20", "--ik-samples", "2",
                 "--no-progress"]) == 0
    assert main(["convert", str(path), "--package", "arm_support"]) == 2
    assert "--package 'arm_support': expected NAME=DIR" in capsys.readouterr().err
    assert main(["convert", str(path), "--xacro-arg", "reach=1"]) == 2
    assert "--xacro-arg 'reach=1': expected NAME:=VALUE" in capsys.readouterr().err
    assert main(["convert", str(path)]) == 2
    assert "package 'arm_support' is not resolved" in capsys.readouterr().err


# -- fuzz: any argument value gives the right answer or a located error --------------------
@settings(max_examples=30)
@given(st.one_of(st.floats(-5, 5, allow_nan=False), st.text(max_size=8),
                 st.sampled_from(["1e-3", "0x10", "nan", "${1}", "$(arg reach)", "", "-0"])))
def test_fuzz_xacro_arg(shared_packages, value):
    path, pkgs = shared_packages
    try:
        robot = from_urdf(path, tip_link="tool0", packages=pkgs, xacro_args={"reach": value})
    except TableError as exc:
        assert "arm.urdf.xacro" in str(exc) or "macros.xacro" in str(exc)
        event("refused")
        return
    event("converted")
    # It expanded: the reach it used is a number and the robot is the one of that number.
    reach = float(expand_xacro(path, pkgs, {"reach": value}).split('xyz="0 0.01 ')[2]
                  .split('"')[0])
    assert math.isfinite(reach)
    assert worst_vs_pinocchio(robot, plain_urdf(reach), n=4) <= TOL


def test_validate_xacro_tree_against_both_engines(packages, tmp_path, capsys):
    path, pkgs = packages
    report = tmp_path / "r.json"
    assert main(["validate", str(path), "--all-chains", "--reference", "pinocchio,mujoco",
                 f"--package=arm_support={pkgs['arm_support']}",
                 f"--package=arm_tools={pkgs['arm_tools']}", "--samples", "10", "--no-ik",
                 "--no-progress", "--json", str(report)]) == 0
    assert "arm.urdf.xacro: 1 of 1 chains from 'base' pass" in capsys.readouterr().out
    import json

    (robot,) = json.loads(report.read_text())["robots"]
    refs = {c["reference"] for c in robot["checks"]}
    assert {"pinocchio-xacro", "mujoco-urdf", "pinocchio-xacro~mujoco-urdf"} <= refs


def test_missing_xacro_is_reported_with_the_install_command(packages, monkeypatch):
    from r3kin.errors import MissingDependency

    path, pkgs = packages
    monkeypatch.setitem(__import__("sys").modules, "xacro", None)
    with pytest.raises(MissingDependency, match=r"pip install 'r3kin\[xacro\]'"):
        from_urdf(path, packages=pkgs)
