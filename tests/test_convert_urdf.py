"""URDF -> NVO (``r3kin.from_urdf``) against Pinocchio's model of the same file.

The reference is ``pinocchio.buildModelFromUrdf`` (its own URDF parser and kinematics);
r3kin's tables are read back from ``robots/NAME.toml`` as committed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from pin_reference import pin_config, sample_q

import r3kin
from r3kin.cli import main
from r3kin.convert import from_urdf
from r3kin.convert.sources import CATALOG, convert, erd_share_dir, source_path
from r3kin.errors import MissingDependency
from r3kin.table import TableError

pin = pytest.importorskip("pinocchio")
pytest.importorskip("yourdfpy")

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
TOL = 1e-12


def assert_matches_pinocchio(robot, model, tip, q, *, frames=True, jacobian=True):
    """TCP pose, every named frame and the TCP Jacobian equal Pinocchio's at each ``q``."""
    data = model.createData()
    tcp = robot.fk(q)
    poses = robot.frames(q) if frames else None
    jac = robot.jacobian(q) if jacobian else None
    tip_id = model.getFrameId(tip, pin.FrameType.BODY)
    ids = [model.getFrameId(f, pin.FrameType.BODY) for f in robot.frame_names]
    cols = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
    worst = 0.0
    for i, qi in enumerate(q):
        x = pin_config(model, robot.joint_names, qi)
        pin.framesForwardKinematics(model, data, x)
        worst = max(worst, np.abs(data.oMf[tip_id].homogeneous - tcp[i]).max())
        if frames:
            for k, fid in enumerate(ids):
                worst = max(worst, np.abs(data.oMf[fid].homogeneous - poses[i, k]).max())
        if jacobian and robot.dof:
            pin.computeJointJacobians(model, data, x)
            ref = np.asarray(pin.getFrameJacobian(model, data, tip_id, pin.LOCAL_WORLD_ALIGNED))
            ref = ref[:, np.array(cols, dtype=int)]
            worst = max(worst, np.abs(ref - jac[i]).max())
    assert worst <= TOL, f"max deviation from Pinocchio {worst:.3g}"
    return worst


# -- the committed example-robot-data tables -----------------------------------------------
REQUIRED = ["ur3", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100", "so101",
            "talos-left-arm", "baxter-left-arm", "tiago-arm", "b1-z1-arm", "double-pendulum"]


def test_catalog_covers_the_required_arms():
    assert set(REQUIRED) <= set(CATALOG)
    for name in CATALOG:
        assert (ROBOTS / f"{name}.toml").is_file(), f"robots/{name}.toml missing"


@pytest.mark.parametrize("name", list(CATALOG))
def test_committed_table_matches_pinocchio(name):
    robot = r3kin.load(ROBOTS / f"{name}.toml")
    src = robot.table.source
    assert src["kind"] == "urdf" and src["package"] == "example-robot-data"
    assert src["file"] == CATALOG[name].file and src["tip_link"] == CATALOG[name].tip_link
    urdf = source_path(src)
    assert urdf.is_file() and urdf.is_relative_to(erd_share_dir())
    # a coupled chain (panda-right-finger): Pinocchio's own mimic model applies the relation
    model = pin.buildModelFromUrdf(str(urdf), mimic=bool(robot.coupled_joints))
    assert robot.frame_names[0] == src["base_link"] and robot.frame_names[-1] == src["tip_link"]
    assert_matches_pinocchio(robot, model, src["tip_link"], sample_q(robot, 200))


#: Rounding noise allowed between a fresh conversion and the committed table (m, or unit
#: vector components). The converter sums products of 4x4 poses, whose last one or two
#: digits depend on the floating-point evaluation order of the installed numpy; 1e-15 is
#: ~5 ulp of 1 and a thousandth of the 1e-12 accuracy target, so a real change still fails.
NOISE = 1e-15


def assert_same_table(got, want):
    """Equal structure (motions, joints, limits, signs, frames, units) exactly; geometry
    to :data:`NOISE`: every segment vector ``nvo * length`` (a sub-picometre rounding row's
    direction is noise), every moving row's axis, the base and every frame's axes."""
    assert (got.units, got.name, got.title, got.source) == (want.units, want.name, want.title,
                                                             want.source)
    assert len(got.rows) == len(want.rows)
    for k, (a, b) in enumerate(zip(got.rows, want.rows)):
        assert (a.motion, a.joints, a.note) == (b.motion, b.joints, b.note), f"row {k + 1}"
        va, vb = np.asarray(a.nvo), np.asarray(b.nvo)
        np.testing.assert_allclose(va * a.length, vb * b.length, rtol=0, atol=NOISE,
                                   err_msg=f"row {k + 1}")
        if a.motion != "fixed":
            np.testing.assert_allclose(va, vb, rtol=0, atol=NOISE, err_msg=f"row {k + 1}")
    np.testing.assert_allclose(got.base, want.base, rtol=0, atol=NOISE)
    np.testing.assert_allclose(got.tool_axes, want.tool_axes, rtol=0, atol=NOISE)
    assert [(f.name, f.point, f.after_row) for f in got.frames] == \
        [(f.name, f.point, f.after_row) for f in want.frames]
    for fa, fb in zip(got.frames, want.frames):
        np.testing.assert_allclose(fa.axes, fb.axes, rtol=0, atol=NOISE, err_msg=fa.name)


@pytest.mark.parametrize("name", list(CATALOG))
def test_committed_table_is_up_to_date(name):
    assert_same_table(convert(name).table, r3kin.load(ROBOTS / f"{name}.toml").table)


def test_committed_table_check_sees_a_real_change():
    want = r3kin.load(ROBOTS / "ur5.toml").table
    rows = list(want.rows)
    rows[2] = type(rows[2])(rows[2].nvo, rows[2].length + 1e-13, rows[2].motion,
                            rows[2].joints, rows[2].note)
    with pytest.raises(AssertionError):
        assert_same_table(type(want)(**{**want.__dict__, "rows": tuple(rows)}), want)


def test_joint_origin_is_the_child_link_frame_and_joints_keep_their_names():
    robot = r3kin.load("ur5")
    model = pin.buildModelFromUrdf(str(source_path(robot.table.source)))
    data = model.createData()
    q = sample_q(robot, 1, seed=3)[0]
    pin.forwardKinematics(model, data, pin_config(model, robot.joint_names, q))
    child = {"shoulder_pan_joint": "shoulder_link", "shoulder_lift_joint": "upper_arm_link",
             "elbow_joint": "forearm_link", "wrist_1_joint": "wrist_1_link",
             "wrist_2_joint": "wrist_2_link", "wrist_3_joint": "wrist_3_link"}
    frames = dict(zip(robot.frame_names, robot.frames(q)))
    points = robot.points(q)
    for joint, link in child.items():
        origin = data.oMi[model.getJointId(joint)].translation
        np.testing.assert_allclose(frames[link][:3, 3], origin, atol=TOL)
        f = next(f for f in robot.table.frames if f.name == link)
        np.testing.assert_allclose(points[f.point], origin, atol=TOL)
        row = next(r for r in robot.table.rows if r.joints and r.joints[0].name == joint)
        assert row.motion == "rotary"


def test_ur5_table_is_the_compact_one_a_person_writes():
    # ur5_robot.urdf: pan 0.089159 up, lift 0.13585 along its own axis, upper arm 0.425,
    # elbow offset -0.1197 along its axis, forearm 0.39225, wrists 0.093 / 0.09465 / 0.0823.
    rows = r3kin.load("ur5").table.rows
    got = [(r.motion, round(r.length, 12), tuple(round(c, 6) for c in r.nvo),
            r.joints[0].sign if r.joints else 0) for r in rows]
    assert got == [
        ("rotary", 0.089159, (0, 0, 1), 1),
        ("rotary", 0.13585, (0, 1, 0), 1),
        ("fixed", 0.425, (1, 0, 0), 0),
        ("rotary", 0.1197, (0, -1, 0), -1),
        ("fixed", 0.39225, (1, 0, 0), 0),
        ("rotary", 0.093, (0, 1, 0), 1),
        ("rotary", 0.09465, (0, 0, -1), 1),
        ("rotary", 0.0823, (0, 1, 0), 1),
    ]


def test_continuous_joints_have_no_limits_and_revolute_keep_theirs():
    robot = r3kin.load("kinova")
    lim = dict(zip(robot.joint_names, robot.limits.tolist()))
    assert lim["j2s6s200_joint_1"] == [-math.inf, math.inf]
    assert lim["j2s6s200_joint_2"] == pytest.approx([0.820304748437, 5.46288055874])


def test_prismatic_torso_is_a_telescope_row():
    robot = r3kin.load("tiago-torso-arm")
    first = robot.table.rows[robot.table.joint_names.index("torso_lift_joint")]
    assert first.motion == "telescope"


# -- random URDF chains ----------------------------------------------------------------------
def _xyz(v):
    return " ".join(repr(float(x)) for x in v)


@st.composite
def urdf_chains(draw):
    """A random URDF: a chain of revolute/continuous/prismatic/fixed joints with random
    origins, rpy and axes (axis-aligned or general), plus a side branch."""
    n = draw(st.integers(1, 6))
    coord = st.floats(-0.5, 0.5, allow_nan=False).map(lambda x: round(x, 4))
    angle = st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi, 0.3, -1.2])
    axis = st.one_of(
        st.sampled_from([(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, -1), (0, -1, 0)]),
        st.tuples(coord, coord, coord).filter(lambda v: np.linalg.norm(v) > 0.1),
    )
    kinds = st.sampled_from(["revolute", "continuous", "prismatic", "fixed"])
    parts = ['<robot name="random">', '<link name="root"/>', '<link name="l0"/>',
             '<joint name="mount" type="fixed"><parent link="root"/><child link="l0"/>'
             f'<origin xyz="{_xyz(draw(st.tuples(coord, coord, coord)))}" '
             f'rpy="{_xyz(draw(st.tuples(angle, angle, angle)))}"/></joint>']
    for i in range(1, n + 1):
        kind = draw(kinds)
        xyz = draw(st.tuples(coord, coord, coord))
        rpy = draw(st.tuples(angle, angle, angle))
        ax = draw(axis)
        limit = ('<limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>'
                 if kind in ("revolute", "prismatic") else "")
        parts += [f'<link name="l{i}"/>',
                  f'<joint name="j{i}" type="{kind}"><parent link="l{i - 1}"/>'
                  f'<child link="l{i}"/><origin xyz="{_xyz(xyz)}" rpy="{_xyz(rpy)}"/>'
                  f'<axis xyz="{_xyz(ax)}"/>{limit}</joint>']
    parts += ['<link name="side"/>', '<joint name="side_joint" type="revolute">'
              '<parent link="l0"/><child link="side"/><origin xyz="0 0.1 0"/>'
              '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
              "</joint>", "</robot>"]
    return "\n".join(parts), n


# Found by hypothesis: three joints on one axis line, the last one 0.5 m back along it. The
# compaction once let the middle joint's row carry that offset, and the export (joints at row
# ends) then converted to an equivalent but different table.
_COLLINEAR = "\n".join([
    '<robot name="random">', '<link name="root"/>', '<link name="l0"/>',
    '<joint name="mount" type="fixed"><parent link="root"/><child link="l0"/>'
    '<origin xyz="0 0 0" rpy="0 0 0"/></joint>',
    *(f'<link name="l{i}"/><joint name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
      f'<child link="l{i}"/><origin xyz="{x} 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>'
      '<limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>'
      for i, x in ((1, 0.0), (2, 0.0), (3, -0.5))),
    "</robot>"])


@settings(max_examples=25)
@given(urdf_chains(), st.integers(0, 2**31 - 1))
@example(chain=(_COLLINEAR, 3), seed=0)
def test_random_urdf_chains_match_pinocchio(tmp_path_factory, chain, seed):
    text, n = chain
    path = tmp_path_factory.mktemp("urdf") / "random.urdf"
    path.write_text(text)
    robot = from_urdf(path, base_link="l0", tip_link=f"l{n}")
    model = pin.buildModelFromXML(text)
    q = np.random.default_rng(seed).uniform(-2.5, 2.5, (20, robot.dof))
    assert_matches_pinocchio(robot, model, f"l{n}", q)
    # The root as base puts point A at the mount's origin.
    whole = from_urdf(path, tip_link=f"l{n}")
    assert_matches_pinocchio(whole, model, f"l{n}", q, jacobian=False)
    # Converting the table's own URDF export gives the table back (idempotent compaction).
    export = path.with_name("export.urdf")
    robot.to_urdf(export)
    again = from_urdf(export, base_link="point_A", tip_link="tcp").table
    assert [(r.motion, r.joints) for r in again.rows] == [
        (r.motion, r.joints) for r in robot.table.rows]
    for a, b in zip(robot.table.rows, again.rows):
        np.testing.assert_allclose(np.multiply(a.length, a.nvo), np.multiply(b.length, b.nvo),
                                   atol=TOL)
        if a.joints:
            np.testing.assert_allclose(a.nvo, b.nvo, atol=TOL)


# -- bad input ---------------------------------------------------------------------------------
def _urdf(tmp_path, body, name="bad.urdf"):
    p = tmp_path / name
    p.write_text(f'<robot name="t"><link name="a"/><link name="b"/><link name="c"/>{body}</robot>')
    return p


REV = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def test_not_a_urdf(tmp_path):
    p = tmp_path / "notes.urdf"
    p.write_text("this is not xml at all")
    with pytest.raises(TableError, match=r"notes\.urdf: not a URDF file or it does not parse"):
        from_urdf(p)
    q = tmp_path / "other.urdf"
    q.write_text("<html><body/></html>")
    with pytest.raises(TableError, match=r"other\.urdf: not a URDF"):
        from_urdf(q)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such URDF file"):
        from_urdf(tmp_path / "nothing.urdf")


@pytest.mark.parametrize("kind", ["floating", "planar"])
def test_floating_or_planar_joint_on_the_chain(tmp_path, kind):
    p = _urdf(tmp_path, f'<joint name="free" type="{kind}"><parent link="a"/><child link="b"/>'
              '<axis xyz="0 0 1"/></joint>'
              f'<joint name="j" type="revolute"><parent link="b"/><child link="c"/>{REV}</joint>')
    with pytest.raises(TableError, match=rf"bad\.urdf: joint 'free' .* is {kind}"):
        from_urdf(p)
    # Below the floating joint the chain is fine.
    assert from_urdf(p, base_link="b").dof == 1


def test_tip_not_below_base(tmp_path):
    p = _urdf(tmp_path, f'<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>'
              f'{REV}</joint><joint name="j2" type="revolute"><parent link="a"/>'
              f'<child link="c"/>{REV}</joint>')
    with pytest.raises(TableError, match=r"bad\.urdf: tip link 'c' is not below base link 'b'"):
        from_urdf(p, base_link="b", tip_link="c")


def test_missing_link_names_the_link_and_suggests(tmp_path):
    p = _urdf(tmp_path, f'<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>'
              f'{REV}</joint><joint name="j2" type="revolute"><parent link="b"/>'
              f'<child link="c"/>{REV}</joint>')
    with pytest.raises(TableError, match=r"bad\.urdf: tip link 'tool0' is not a link"):
        from_urdf(p, tip_link="tool0")
    with pytest.raises(TableError, match=r"base link 'bb' is not a link .*did you mean b"):
        from_urdf(p, base_link="bb")


def test_branching_tree_without_tip_lists_candidates():
    urdf = source_path({"package": "example-robot-data", "file": CATALOG["ur5"].file})
    with pytest.raises(TableError, match=r"ur5_robot\.urdf: the tree below base link 'world' "
                       r"branches; .* 3 leaves: ee_link, tool0, base"):
        from_urdf(urdf)


def test_mimic_joint_on_the_chain_is_a_coupled_row():
    """panda_finger_joint2 mimics panda_finger_joint1, which is off the chain to the right
    finger: the driver becomes a free joint of the robot (a table driver), the mimic joint a
    coupled row (tests/test_coupled.py checks the kinematics against Pinocchio)."""
    urdf = erd_share_dir() / CATALOG["panda"].file
    robot = from_urdf(urdf, tip_link="panda_rightfinger")
    assert robot.joint_names[-1] == "panda_finger_joint1"
    assert robot.coupled_joints == ("panda_finger_joint2",)


def test_missing_yourdfpy_is_reported_with_the_install_command(tmp_path, monkeypatch):
    p = _urdf(tmp_path, f'<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>'
              f"{REV}</joint>")
    monkeypatch.setitem(__import__("sys").modules, "yourdfpy", None)
    with pytest.raises(MissingDependency, match=r"pip install 'r3kin\[urdf\]'"):
        from_urdf(p)


# -- the command line --------------------------------------------------------------------------
def test_cli_convert_writes_and_prints(tmp_path, capsys):
    out = tmp_path / "ur5.toml"
    urdf = erd_share_dir() / CATALOG["ur5"].file
    assert main(["convert", str(urdf), "--base", "base_link", "--tip", "tool0",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "shoulder_pan_joint" in text and "Length [m]" in text
    robot = r3kin.load(out)
    assert robot.name == "ur5" and robot.table.rows == r3kin.load("ur5").table.rows


def test_cli_convert_failure_writes_nothing(tmp_path, capsys):
    out = tmp_path / "ur5.toml"
    urdf = erd_share_dir() / CATALOG["ur5"].file
    assert main(["convert", str(urdf), "--tip", "no_such_link", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("r3kin convert: error: ") and "no_such_link" in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_cli_convert_erd(tmp_path, capsys):
    out = tmp_path / "my-z1.toml"
    assert main(["convert", "--erd", "z1", "-o", str(out)]) == 0
    assert r3kin.load(out).table.rows == r3kin.load("z1").table.rows
    assert r3kin.load(out).name == "my-z1"
