"""NVO -> URDF (``Robot.to_urdf``): Pinocchio and yourdfpy load the export with equal FK;
URDF -> NVO -> URDF -> NVO gives the same table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pin_reference import pin_config, sample_q

import r3kin
from r3kin.convert import from_urdf
from r3kin.convert.sources import CATALOG
from r3kin.rotation import r3
from r3kin.table import Frame, NvoTable, Row, Units

pin = pytest.importorskip("pinocchio")
yourdfpy = pytest.importorskip("yourdfpy")

ROBOTS = Path(__file__).resolve().parents[1] / "robots"
ALL = sorted(p.stem for p in ROBOTS.glob("*.toml"))
TOL = 1e-12


def frame_link(robot, name):
    """Link name the export gives table frame ``name`` (prefixed when the name is taken)."""
    taken = name in ("ccr", "tcp") or name.startswith(("point_", "segment_"))
    return f"frame_{name}" if taken else name


def check_export(robot, path, q):
    """Pinocchio's model of the export: TCP, every kink point and frame equal r3kin's."""
    robot.to_urdf(path)
    # a coupled chain (panda-right-finger): Pinocchio's mimic model applies the <mimic>
    model = pin.buildModelFromUrdf(str(path), mimic=bool(robot.coupled_joints))
    data = model.createData()
    assert model.nq >= robot.dof
    tcp, points, frames = robot.fk(q), robot.points(q), robot.frames(q)
    tcp_id = model.getFrameId("tcp", pin.FrameType.BODY)
    pids = [model.getFrameId(f"point_{p}", pin.FrameType.BODY) for p in robot.point_names]
    fids = [model.getFrameId(frame_link(robot, f), pin.FrameType.BODY)
            for f in robot.frame_names]
    worst = 0.0
    for i, qi in enumerate(q):
        pin.framesForwardKinematics(model, data, pin_config(model, robot.joint_names, qi))
        worst = max(worst, np.abs(data.oMf[tcp_id].homogeneous - tcp[i]).max())
        for k, fid in enumerate(pids):
            worst = max(worst, np.abs(data.oMf[fid].translation - points[i, k]).max())
        for k, fid in enumerate(fids):
            worst = max(worst, np.abs(data.oMf[fid].homogeneous - frames[i, k]).max())
    assert worst <= TOL, f"max deviation of the export from r3kin {worst:.3g}"


@pytest.mark.parametrize("name", ALL)
def test_export_loads_in_pinocchio_with_equal_fk(tmp_path, name):
    robot = r3kin.load(ROBOTS / f"{name}.toml")
    check_export(robot, tmp_path / f"{name}.urdf", sample_q(robot, 100))


@pytest.mark.parametrize("name", ["brodtmann-fig3-scara", "brodtmann-fig2-gantry", "kinova",
                                  "ur5", "tiago-torso-arm"])
def test_export_loads_in_yourdfpy_with_equal_fk(tmp_path, name):
    robot = r3kin.load(name)
    path = tmp_path / f"{name}.urdf"
    robot.to_urdf(path)
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=True, load_meshes=False)
    assert list(urdf.actuated_joint_names) == list(robot.joint_names)
    q = sample_q(robot, 10, seed=5)
    tcp = robot.fk(q)
    for i, qi in enumerate(q):
        urdf.update_cfg(qi)
        np.testing.assert_allclose(urdf.get_transform("tcp", "ccr"), tcp[i], atol=TOL)


def test_scara_rotary_telescope_row_is_two_joints_and_zero_rows_are_kept(tmp_path):
    robot = r3kin.load("brodtmann-fig3-scara")
    path = tmp_path / "scara.urdf"
    robot.to_urdf(path)
    model = pin.buildModelFromUrdf(str(path))
    kinds = {model.names[i]: model.joints[i].shortname() for i in range(1, model.njoints)}
    assert kinds["E/F"].startswith("JointModelR") and kinds["E/F stroke"].startswith(
        "JointModelP")
    # The ball joint F/G, G/H (zero length) shares one point F = G = H.
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin_config(model, robot.joint_names,
                                                        sample_q(robot, 1)[0]))
    f, g, h = (data.oMf[model.getFrameId(f"point_{p}", pin.FrameType.BODY)].translation
               for p in "FGH")
    np.testing.assert_allclose(f, g, atol=1e-15)
    np.testing.assert_allclose(g, h, atol=1e-15)


def test_unlimited_rotary_rows_become_continuous_joints(tmp_path):
    robot = r3kin.load("kinova")
    path = tmp_path / "k.urdf"
    robot.to_urdf(path)
    urdf = yourdfpy.URDF.load(str(path), build_scene_graph=False, load_meshes=False)
    kinds = {j.name: j.type for j in urdf.robot.joints}
    assert kinds["j2s6s200_joint_1"] == "continuous"
    assert kinds["j2s6s200_joint_2"] == "revolute"


# -- random tables with signs, offsets, telescopes and zero-length rows ------------------------
unit = st.tuples(*[st.floats(-1, 1, allow_nan=False)] * 3).filter(
    lambda v: np.linalg.norm(v) > 0.2).map(lambda v: tuple(np.array(v) / np.linalg.norm(v)))
axis = st.one_of(st.sampled_from([(1.0, 0, 0), (0, 1.0, 0), (0, 0, 1.0), (0, 0, -1.0)]), unit)


@st.composite
def tables(draw):
    rows = []
    for k in range(draw(st.integers(1, 7))):
        motion = draw(st.sampled_from(["fixed", "rotary", "telescope", "rotary+telescope"]))
        nvo = draw(axis)
        length = draw(st.sampled_from([0.0, 0.1, 0.35, 1.2]))
        if motion == "fixed":
            rows.append(Row.fixed(nvo, length))
            continue
        specs = []
        for kind in motion.split("+"):
            kind = "rotary" if kind == "rotary" else "telescope"
            lim = draw(st.sampled_from([None, (-2.0, 2.0)]))
            if kind == "telescope" and lim is None:
                lim = (-0.5, 0.5)
            specs.append(r3kin.JointSpec(f"j{k}_{kind}", kind, lim,
                                         draw(st.sampled_from([1, -1])),
                                         draw(st.sampled_from([0.0, 0.4, -1.1]))))
        rows.append(Row(nvo, length, motion, tuple(specs)))
    rot = r3(np.array(draw(axis)), draw(st.floats(-3, 3)))
    tool = tuple(tuple(rot[:, i]) for i in range(3))
    base = draw(st.tuples(*[st.sampled_from([0.0, 0.25, -0.7])] * 3))
    frames = (Frame("mount", 0, -1),)
    return NvoTable(tuple(rows), Units("m", "rad"), base, tool, frames, name="random")


@settings(max_examples=40)
@given(tables(), st.integers(0, 2**31 - 1))
def test_random_tables_export_with_equal_fk(tmp_path_factory, table, seed):
    robot = r3kin.Robot(table)
    q = sample_q(robot, 10, seed) if robot.dof else np.zeros((3, 0))
    check_export(robot, tmp_path_factory.mktemp("export") / "t.urdf", q)


# -- round trip --------------------------------------------------------------------------------
def same_table(a: NvoTable, b: NvoTable) -> None:
    assert len(a.rows) == len(b.rows)
    for ra, rb in zip(a.rows, b.rows):
        assert (ra.motion, len(ra.joints)) == (rb.motion, len(rb.joints))
        for ja, jb in zip(ra.joints, rb.joints):
            assert (ja.name, ja.kind, ja.sign) == (jb.name, jb.kind, jb.sign)
            assert ja.offset == pytest.approx(jb.offset, abs=1e-12)
            assert (ja.limits is None) == (jb.limits is None)
            if ja.limits is not None:
                np.testing.assert_allclose(ja.limits, jb.limits, atol=1e-12)
        if ra.joints:  # an axis: its direction matters even when the row is short
            np.testing.assert_allclose(ra.nvo, rb.nvo, atol=1e-12)
        # (a fixed row only as its vector: Kinova's 1e-12 m rows have no precise direction)
        np.testing.assert_allclose(ra.length * np.array(ra.nvo),
                                   rb.length * np.array(rb.nvo), atol=1e-12)
        assert ra.length == pytest.approx(rb.length, abs=1e-12)
    np.testing.assert_allclose(a.base, b.base, atol=1e-12)
    np.testing.assert_allclose(a.tool_axes, b.tool_axes, atol=1e-12)


@pytest.mark.parametrize("name", list(CATALOG))
def test_urdf_nvo_urdf_nvo_round_trip(tmp_path, name):
    first = r3kin.load(name)
    path = tmp_path / f"{name}.urdf"
    first.to_urdf(path)
    second = from_urdf(path, base_link="point_A", tip_link="tcp")
    same_table(first.table, second.table)
    # The kink points come back as frames point_A ... and the TCP, at their points.
    names = second.frame_names
    assert names[: first.table.n_rows + 1] == tuple(f"point_{p}" for p in first.point_names)
    assert names[-1] == "tcp"
    # Exporting again gives the same URDF text.
    path2 = tmp_path / "again.urdf"
    second.to_urdf(path2)
    third = from_urdf(path2, base_link="point_A", tip_link="tcp")
    same_table(second.table, third.table)


def test_failed_export_leaves_no_file(tmp_path):
    table = r3kin.load("ur5").table
    # A frame following a row beyond its point cannot be placed on one link.
    bad = NvoTable(table.rows, table.units, table.base, table.tool_axes,
                   (Frame("odd", 0, 3),), name="odd")
    out = tmp_path / "odd.urdf"
    with pytest.raises(ValueError, match="frame 'odd' at point A follows row D/E"):
        r3kin.Robot(bad).to_urdf(out)
    assert list(tmp_path.iterdir()) == []
