"""MJCF -> NVO (``r3kin.from_mjcf``) against MuJoCo's own kinematics of the same file.

Hand-written snippets exercise one MJCF feature each (compiler angle/eulerseq, default
classes and childclass, pos/quat/euler/axisangle/xyaxes/zaxis, joint ref, slide joints,
site tips); the MJCF MuJoCo writes from the bundled URDFs (``mj_saveLastXML``) covers whole
arms. Every refusal names the file and the element.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from mj_reference import mj_worst, mujoco

from r3kin.cli import main
from r3kin.convert.mjcf import from_mjcf
from r3kin.convert.sources import CATALOG, erd_share_dir
from r3kin.table import TableError

TOL = 1e-12


def write(tmp_path, body: str, head: str = "", name: str = "robot.xml"):
    path = tmp_path / name
    path.write_text(f"<mujoco model='t'>{head}<worldbody>{body}</worldbody></mujoco>")
    return path


def qs(robot, n=25, seed=0):
    return np.random.default_rng(seed).uniform(-2.5, 2.5, size=(n, robot.dof))


ARM = """
<body name="b1" pos="0.1 0 0.2" {o1} {cls}>
  <joint name="j1" {j1}/><geom size=".05"/>
  <body name="b2" pos="0 0.05 0.3" {o2}>
    <joint name="j2" axis="0 1 0" pos="0 0 0.05" {j2}/><geom size=".05"/>
    <body name="b3" pos="0.25 0 0" {o3}>
      <joint name="j3" type="slide" axis="1 0 0.5"/><joint name="j4" axis="1 0 0" pos="0.02 0 0"/>
      <geom size=".05"/><site name="tool" pos="0.1 0.02 0" {os}/>
    </body>
  </body>
</body>"""

FEATURES = {
    "quat": ("", dict(o1='quat="0.9 0.1 0.3 0.2"', o2='quat="1 0 0.5 0"', o3="", os="")),
    "euler-degree-default-seq": ('<compiler angle="degree"/>',
                                 dict(o1='euler="10 20 30"', o2='euler="-40 0 15"', o3="",
                                      os='euler="5 6 7"')),
    "euler-radian-zyx": ('<compiler angle="radian" eulerseq="zyx"/>',
                         dict(o1='euler="0.1 0.2 0.3"', o2='euler="1 -0.5 0.2"', o3="",
                              os="")),
    "euler-intrinsic-XYZ": ('<compiler angle="degree" eulerseq="XYZ"/>',
                            dict(o1='euler="30 40 50"', o2="", o3='euler="10 0 80"', os="")),
    "axisangle": ('<compiler angle="degree"/>',
                  dict(o1='axisangle="1 1 0 35"', o2='axisangle="0 0 1 -90"', o3="", os="")),
    "xyaxes-zaxis": ("", dict(o1='xyaxes="0 1 0 -1 0 0.2"', o2='zaxis="0.3 1 0.2"', o3="",
                              os='zaxis="0 1 1"')),
}


@pytest.mark.parametrize("feature", list(FEATURES))
def test_orientation_specifiers_match_mujoco(tmp_path, feature):
    head, o = FEATURES[feature]
    path = write(tmp_path, ARM.format(cls="", j1="", j2="", **o), head)
    robot = from_mjcf(path, tip_site="tool")
    assert robot.joint_names == ("j1", "j2", "j3", "j4")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert mj_worst(robot, model, qs(robot), site="tool") <= TOL


def test_childclass_defaults_and_ref(tmp_path):
    """Joint axes and ranges from default classes (childclass, nested class), joint ref:
    table zero is qpos 0 (MuJoCo draws the model at qpos = ref)."""
    head = ('<compiler angle="degree"/><default><default class="arm">'
            '<joint axis="0 0 1" range="-170 170" limited="true"/>'
            '<default class="wrist"><joint axis="0 1 0" ref="30"/></default></default>'
            '</default>')
    body = ARM.format(cls='childclass="arm"', j1='ref="45"', j2='class="wrist"',
                      o1='quat="1 0.2 0 0"', o2='euler="0 30 0"', o3="", os="")
    path = write(tmp_path, body, head)
    robot = from_mjcf(path, tip_site="tool")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert robot.limits[0].tolist() == pytest.approx([-np.radians(170), np.radians(170)])
    assert mj_worst(robot, model, qs(robot), site="tool") <= TOL


def test_body_tip_base_body_and_frames(tmp_path):
    body = ARM.format(cls="", j1="", j2="", o1='quat="0.9 0.1 0.3 0.2"', o2="", o3="", os="")
    path = write(tmp_path, body)
    robot = from_mjcf(path, base_body="b1", tip_body="b3")
    assert robot.joint_names == ("j2", "j3", "j4")
    assert robot.frame_names == ("b1", "b2", "b3")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert mj_worst(robot, model, qs(robot), body="b3") <= TOL
    # The default tip is the only leaf below the base.
    assert from_mjcf(path).table.source["tip_body"] == "b3"


def test_free_joint_above_the_base_is_allowed(tmp_path):
    body = ('<body name="float" pos="0 0 1"><freejoint/><geom size=".1"/>'
            + ARM.format(cls="", j1="", j2="", o1="", o2="", o3="", os="") + "</body>")
    path = write(tmp_path, body)
    robot = from_mjcf(path, base_body="float", tip_site="tool")
    model = mujoco.MjModel.from_xml_path(str(path))
    assert mj_worst(robot, model, qs(robot), site="tool") <= TOL


# -- MJCF that MuJoCo writes from the bundled URDFs ----------------------------------------
@pytest.mark.parametrize("name", list(CATALOG))
def test_mjcf_saved_by_mujoco_from_bundled_urdfs(tmp_path, name):
    from r3kin_validation.mujoco_model import model_from_urdf
    from r3kin_validation.urdf_mimic import urdf_mimics

    src = CATALOG[name]
    urdf = erd_share_dir() / src.file
    model = model_from_urdf(urdf)
    saved = tmp_path / f"{name}.xml"
    mujoco.mj_saveLastXML(str(saved), model)
    robot = from_mjcf(saved, base_body=src.base_link, tip_body=src.tip_link)
    ref = mujoco.MjModel.from_xml_path(str(saved))
    # MuJoCo keeps a URDF <mimic> as a joint equality (polycoef = offset, multiplier), which
    # from_mjcf reads as the same coupling (panda-right-finger)
    relations = {y: (x, o, m) for y, (x, m, o) in urdf_mimics(urdf.read_text()).items()
                 if y in robot.coupled_joints}
    assert set(relations) == set(robot.coupled_joints)
    assert mj_worst(robot, ref, qs(robot, 15), body=src.tip_link, relations=relations) <= TOL


# -- refusals name the file and the element -------------------------------------------------
def test_ball_and_free_joints_on_the_chain_are_refused(tmp_path):
    path = write(tmp_path, '<body name="arm"><joint name="shoulder" type="ball"/>'
                 '<geom size=".1"/><body name="hand" pos="0 0 1"><geom size=".1"/></body>'
                 '</body>')
    with pytest.raises(TableError, match=r"robot\.xml.*body 'arm'.*ball joint 'shoulder'"):
        from_mjcf(path)
    path = write(tmp_path, '<body name="puck"><freejoint name="f"/><geom size=".1"/></body>',
                 name="free.xml")
    with pytest.raises(TableError, match=r"free\.xml.*body 'puck'.*free joint 'f'"):
        from_mjcf(path)


def test_refusals_name_file_and_element(tmp_path):
    body = ARM.format(cls="", j1="", j2="", o1="", o2="", o3="", os="")
    path = write(tmp_path, body + '<body name="other"><geom size=".1"/></body>')
    with pytest.raises(TableError, match=r"robot\.xml.*base body 'b9' is not a body"):
        from_mjcf(path, base_body="b9")
    with pytest.raises(TableError, match=r"robot\.xml.*tip site 'tol'.*did you mean tool"):
        from_mjcf(path, tip_site="tol")
    with pytest.raises(TableError, match=r"robot\.xml.*below base body 'world' branches.*b3"):
        from_mjcf(path)
    with pytest.raises(TableError, match=r"robot\.xml.*tip body 'b1' is not below base body "
                       "'b3'"):
        from_mjcf(path, base_body="b3", tip_body="b1")
    with pytest.raises(TableError, match=r"robot\.xml.*tip site 'tool' is on body 'b3', not on "
                       "tip body 'b2'"):
        from_mjcf(path, tip_body="b2", tip_site="tool")
    bad = write(tmp_path, '<body name="x"><joint name="j" type="spiral"/></body>',
                name="bad.xml")
    with pytest.raises(TableError, match=r"bad\.xml.*MuJoCo cannot compile.*joint"):
        from_mjcf(bad)


def test_cli_convert_and_validate_mjcf(tmp_path, capsys):
    body = ARM.format(cls="", j1="", j2="", o1='euler="0.1 0.2 0.3"', o2="", o3="", os="")
    path = write(tmp_path, body)
    out = tmp_path / "arm.toml"
    assert main(["convert", str(path), "--tip-site", "tool", "-o", str(out)]) == 0
    assert out.is_file()
    capsys.readouterr()
    assert main(["validate", str(path), "--tip-site", "tool", "--samples", "20",
                 "--ik-samples", "2", "--no-progress"]) == 0
    # The saved table validates against MuJoCo's model of its source file.
    assert main(["validate", str(out), "--samples", "20", "--ik-samples", "2",
                 "--no-progress", "--details"]) == 0
    assert "mujoco-mjcf:tcp_position" in capsys.readouterr().out


# -- fuzz: a random chain of bodies is converted right or refused with a located error -------
_orient = st.one_of(
    st.just(""),
    st.tuples(*[st.floats(-1, 1)] * 4).map(lambda v: 'quat="{} {} {} {}"'.format(*v)),
    st.tuples(*[st.floats(-4, 4)] * 3).map(lambda v: 'euler="{} {} {}"'.format(*v)),
    st.tuples(*[st.floats(-1, 1)] * 3, st.floats(-4, 4)).map(
        lambda v: 'axisangle="{} {} {} {}"'.format(*v)),
    st.tuples(*[st.floats(-1, 1)] * 3).map(lambda v: 'zaxis="{} {} {}"'.format(*v)),
)
_joint = st.tuples(st.sampled_from(["hinge", "slide", "ball", "hinge"]),
                   st.tuples(*[st.floats(-1, 1)] * 3), st.floats(-1, 1))
_body = st.tuples(st.tuples(*[st.floats(-0.5, 0.5)] * 3), _orient,
                  st.lists(_joint, max_size=2))


@settings(max_examples=40)
@given(st.lists(_body, min_size=1, max_size=4),
       st.sampled_from(["", '<compiler angle="degree"/>', '<compiler eulerseq="zyx"/>']))
def test_fuzz_mjcf_chain(tmp_path_factory, bodies, head):
    text, close, n = "", "", 0
    for i, (pos, orient, joints) in enumerate(bodies):
        js = "".join(f'<joint name="j{i}_{k}" type="{t}" axis="{a[0]} {a[1]} {a[2]}" '
                     f'ref="{ref}"/>' for k, (t, a, ref) in enumerate(joints))
        text += (f'<body name="b{i}" pos="{pos[0]} {pos[1]} {pos[2]}" {orient}>{js}'
                 '<geom size=".05"/>')
        close += "</body>"
        n = i
    path = write(tmp_path_factory.mktemp("mjcf"), text + '<site name="s" pos="0 0 0.1"/>'
                 + close, head)
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError:
        event("MuJoCo refuses the file")
        with pytest.raises(TableError, match=r"robot\.xml.*MuJoCo cannot compile"):
            from_mjcf(path, tip_site="s")
        return
    try:
        robot = from_mjcf(path, tip_site="s")
    except TableError as exc:
        assert "robot.xml" in str(exc) and "ball joint" in str(exc) and "body 'b" in str(exc)
        event("ball joint refused")
        return
    assert robot.table.source["tip_body"] == f"b{n}"
    event(f"converted, {robot.dof} joints")
    assert mj_worst(robot, model, qs(robot, 5), site="s") <= TOL


def test_missing_mujoco_is_reported_with_the_install_command(tmp_path, monkeypatch, capsys):
    from r3kin.errors import MissingDependency

    path = write(tmp_path, '<body name="b"><joint name="j"/><geom size=".1"/></body>')
    monkeypatch.setitem(__import__("sys").modules, "mujoco", None)
    with pytest.raises(MissingDependency, match=r"pip install 'r3kin\[mujoco\]'"):
        from_mjcf(path)
    assert main(["convert", str(path)]) == 2
    assert "pip install 'r3kin[mujoco]'" in capsys.readouterr().err
