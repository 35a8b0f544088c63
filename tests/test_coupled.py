"""Coupled (mimic) joints end to end: table format, FK/Jacobian, IK, URDF import/export,
validation — against the same chain with every joint free, finite differences, the paper's
numpy cascade (:func:`r3kin.kinematics.cascade_reference`, no kernel code) and Pinocchio
(its plain model with the URDF's relation applied, and its own mimic model)."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import coupled_tables, free_twin
from test_kinematics import numeric_jacobian

import r3kin
from r3kin import NvoTable, Robot, Row, TableError, Units
from r3kin.cli import main
from r3kin.coupling import has_coupling
from r3kin.ik.families.structure import structure as family_structure
from r3kin.ik.strategies import planar, redundant, scara, search
from r3kin.kinematics import cascade_reference
from r3kin.table import Mimic
from r3kin.tablefile import format_table, parse_table

pin = pytest.importorskip("pinocchio")

GRIPPER = Path(__file__).parent / "data" / "gripper_arm.urdf"
TIP = "fingertip"


# -- the reference relation, in declared units, independent of r3kin.coupling ----------------
def expanded_q(table: NvoTable, q_free: np.ndarray) -> dict[str, float]:
    """Source values (SI) of *every* joint for free values q_free (SI): each coupled joint
    set from its driver in declared units, then scaled."""
    units = table.units
    specs = {j.name: j for j in table.all_joints}
    decl = {j.name: v / units.joint_scale(j.kind) for j, v in zip(table.joints, q_free)}
    while len(decl) < len(specs):
        for j in table.coupled_joints:
            if j.name not in decl and j.mimic.joint in decl:
                decl[j.name] = j.mimic.multiplier * decl[j.mimic.joint] + j.mimic.offset
    return {n: decl[n] * units.joint_scale(specs[n].kind) for n in specs}


def twin_q(table: NvoTable, twin: Robot, q_free: np.ndarray) -> np.ndarray:
    """``q`` of the free twin (every row joint free) for the coupled table's ``q_free``."""
    values = expanded_q(table, q_free)
    return np.array([values[n] for n in twin.joint_names])


def chain_rule(table: NvoTable, twin: Robot, q_free: np.ndarray) -> np.ndarray:
    """d q_twin / d q_free (twin.dof, dof), from the relation (linear in q)."""
    base = twin_q(table, twin, q_free)
    cols = [twin_q(table, twin, q_free + e) - base for e in np.eye(len(q_free))]
    return np.stack(cols, axis=1) if cols else np.zeros((len(base), 0))


@given(coupled_tables(), st.integers(0, 2**16))
def test_coupled_rows_follow_their_drivers(table, seed):
    coupled, free = Robot(table), Robot(free_twin(table))
    assert coupled.dof == len(table.joints)
    assert free.dof == len(table.all_joints) - len(table.drivers)
    assert coupled.joint_names[coupled.dof - len(table.drivers):] == tuple(
        d.name for d in table.drivers)  # drivers come last
    q = np.random.default_rng(seed).uniform(-1.5, 1.5, size=(3, coupled.dof))
    for qi in q:
        qa = twin_q(table, free, qi)
        np.testing.assert_allclose(coupled.fk(qi), free.fk(qa), atol=1e-12)
        ref_points, ref_pose = cascade_reference(coupled.chain, qi)  # the paper's cascade
        np.testing.assert_allclose(coupled.fk(qi), ref_pose, atol=1e-12)
        np.testing.assert_allclose(coupled.points(qi), ref_points, atol=1e-12)
        np.testing.assert_allclose(coupled.jacobian(qi),
                                   free.jacobian(qa) @ chain_rule(table, free, qi), atol=1e-9)
    np.testing.assert_allclose(coupled.jacobian(q[0]), numeric_jacobian(coupled, q[0]), atol=1e-6)
    got = coupled.coupled_values(q)
    want = np.array([[expanded_q(table, qi)[n] for n in coupled.coupled_joints]
                     for qi in q]).reshape(got.shape)
    np.testing.assert_allclose(got, want, atol=1e-12)


@given(coupled_tables())
def test_coupled_tables_round_trip_exactly(table):
    assert parse_table(format_table(table)) == table


def test_units_of_a_coupling_are_the_tables():
    """deg/mm table: a rotary joint coupled to a telescope one at 2 deg/mm; a telescope
    joint coupled to a rotary one at 0.5 mm/deg, offset 3 mm."""
    rows = (Row.telescope((0, 0, 1), 100.0, "lift"),
            Row.rotary((1, 0, 0), 50.0, "turn", mimic=Mimic("lift", 2.0, 10.0)),
            Row.rotary((0, 0, 1), 0.0, "wrist"),
            Row.telescope((1, 0, 0), 20.0, "slide", mimic=Mimic("wrist", 0.5, 3.0)))
    robot = Robot(NvoTable(rows=rows, units=Units("mm", "deg")))
    lift, wrist = 0.004, math.radians(30.0)  # SI: 4 mm, 30 deg
    q_turn = math.radians(2.0 * 4.0 + 10.0)
    q_slide = (0.5 * 30.0 + 3.0) * 1e-3
    np.testing.assert_allclose(robot.coupled_values([lift, wrist]), [q_turn, q_slide], atol=1e-15)
    free = Robot(free_twin(robot.table))
    np.testing.assert_allclose(robot.fk([lift, wrist]), free.fk([lift, q_turn, wrist, q_slide]),
                               atol=1e-15)


# -- table validation and the file format -------------------------------------------------------
def _rows(mimic: Mimic, second: str = "b") -> tuple[Row, ...]:
    return (Row.rotary((0, 0, 1), 0.3, "a"), Row.fixed((1, 0, 0), 0.2),
            Row.rotary((0, 1, 0), 0.1, second, mimic=mimic))


@pytest.mark.parametrize(("mimic", "message"), [
    (Mimic("nope"), "row 3 (C/D): field 'mimic.joint': joint 'b' mimics 'nope', which is not "
                    "a joint of this table"),
    (Mimic("b"), "row 3 (C/D): field 'mimic.joint': joint 'b' mimics itself"),
    (Mimic("a", math.nan), "field 'mimic.multiplier': mimic multiplier of joint 'b' must be "
                           "a finite number"),
    (Mimic("a", 1.0, math.inf), "field 'mimic.offset'"),
])
def test_bad_couplings_are_located(mimic, message):
    with pytest.raises(TableError, match=re.escape(message)):
        NvoTable(rows=_rows(mimic))


def test_a_cycle_of_couplings_is_refused_naming_it():
    rows = (Row.rotary((0, 0, 1), 0.3, "a"), Row.rotary((0, 1, 0), 0.1, "b", mimic=Mimic("c")),
            Row.rotary((0, 1, 0), 0.1, "c", mimic=Mimic("b")))
    with pytest.raises(TableError, match="cycle with no free driver: 'b' -> 'c' -> 'b'"):
        NvoTable(rows=rows)


def test_a_chain_of_couplings_is_resolved():
    rows = (Row.rotary((0, 0, 1), 0.3, "a"), Row.rotary((0, 1, 0), 0.1, "b", mimic=Mimic("a", 2, 1)),
            Row.rotary((0, 1, 0), 0.1, "c", mimic=Mimic("b", -3, 0.5)))
    robot = Robot(NvoTable(rows=rows))
    np.testing.assert_allclose(robot.coupled_values([0.25]), [1.5, -4.0], atol=1e-15)


HEAD = 'format = "r3kin-nvo/1"\n[units]\nlength = "m"\nangle = "rad"\n[table]\nrows = [\n'
ROW_A = '{ segment = "A/B", nvo = [0.0, 0.0, 1.0], length = 1.0, motion = "rotary", joint = "a" },\n'


@pytest.mark.parametrize(("row", "message"), [
    ('motion = "rotary", joint = "b", mimic = { joint = "a", gain = 2.0 }',
     "row 2 (B/C): field 'mimic.gain': unknown key 'gain'"),
    ('motion = "rotary", joint = "b", mimic = "a"', "row 2 (B/C): field 'mimic': mimic must be"),
    ('motion = "rotary", joint = "b", mimic = { multiplier = 2.0 }',
     "row 2 (B/C): field 'mimic.joint': mimic needs the driver's joint name"),
    ('motion = "rotary", joint = "b", mimic = { joint = "a", multiplier = "x" }',
     "row 2 (B/C): field 'mimic.multiplier': expected a number"),
    ('motion = "fixed", mimic = { joint = "a" }', "row 2 (B/C): field 'mimic': a fixed row"),
    ('motion = "rotary+telescope", joint = ["b", "c"], mimic = { joint = "a" }',
     "row 2 (B/C): field 'mimic': a rotary+telescope row takes a pair"),
])
def test_bad_mimic_fields_name_file_row_and_field(tmp_path, row, message):
    path = tmp_path / "t.toml"
    path.write_text(HEAD + ROW_A + '{ segment = "B/C", nvo = [1.0, 0.0, 0.0], length = 0.5, '
                    + row + " },\n]\n")
    with pytest.raises(TableError, match=re.escape(str(path)) + ": " + re.escape(message)):
        r3kin.load(path)


def test_a_pair_couples_one_half():
    text = (HEAD + ROW_A + '{ segment = "B/C", nvo = [1.0, 0.0, 0.0], length = 0.5, motion = '
            '"rotary+telescope", joint = ["b", "c"], mimic = [{}, { joint = "a", multiplier '
            '= 0.1 }] },\n]\n')
    table = parse_table(text)
    assert table.joint_names == ("a", "b") and [j.name for j in table.coupled_joints] == ["c"]
    assert parse_table(format_table(table)) == table


_toml_values = st.one_of(
    st.integers(-3, 3), st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(['"a"', '"b"', '"zz"', '""', "true", "[]", "{}", "[{}, {}]",
                     '{ joint = "a" }', '{ joint = "b" }', '{ joint = 1 }', '{ joint = "a", x = 1 }']))


@given(st.dictionaries(st.sampled_from(["joint", "multiplier", "offset", "scale"]), _toml_values,
                       max_size=4),
       st.sampled_from(["rotary", "telescope", "rotary+telescope", "fixed"]))
def test_fuzz_mimic_field_loads_or_names_the_row(fields, motion):
    body = ", ".join(f"{k} = {v}" for k, v in fields.items())
    joint = '["b", "c"]' if motion == "rotary+telescope" else '"b"'
    text = (HEAD + ROW_A + f'{{ segment = "B/C", nvo = [1.0, 0.0, 0.0], length = 0.5, motion = '
            f'"{motion}", joint = {joint}, mimic = {{ {body} }} }},\n]\n')
    try:
        table = parse_table(text, file="fuzz.toml")
    except TableError as exc:
        assert str(exc).startswith("fuzz.toml: ")
        assert "row 2 (B/C)" in str(exc) or "TOML" in str(exc) or "row" in str(exc)
        return
    assert parse_table(format_table(table)) == table
    Robot(table).fk(np.zeros(len(table.joints)))


# -- URDF: import, Pinocchio, IK, export ------------------------------------------------------------
def pin_mimic_version(tmp_path: Path) -> Path:
    """The gripper with pad_joint mimicking finger_joint directly (Pinocchio's mimic model
    takes one level): multiplier 0.01 * -1.2, offset 0.01 * 0.05 + 0.002."""
    text = GRIPPER.read_text().replace(
        'mimic joint="inner_finger_joint" multiplier="0.01" offset="0.002"',
        'mimic joint="finger_joint" multiplier="-0.012" offset="0.0025"')
    path = tmp_path / "gripper_pin.urdf"
    path.write_text(text)
    return path


def pin_fk_jac(model, frame: str, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio's own mimic model (configuration = the free joints in order; j5 is
    continuous: cos, sin)."""
    data = model.createData()
    fid = model.getFrameId(frame, pin.FrameType.BODY)
    x = np.concatenate([q[:4], [math.cos(q[4]), math.sin(q[4])], q[5:]])
    pin.framesForwardKinematics(model, data, x)
    jac = pin.computeFrameJacobian(model, data, x, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return data.oMf[fid].homogeneous, np.asarray(jac)


def test_urdf_mimic_joints_on_the_chain_become_coupled_rows():
    robot = r3kin.from_urdf(GRIPPER, tip_link=TIP)
    assert robot.joint_names == ("j1", "j2", "j3", "j4", "j5", "finger_joint")
    assert robot.coupled_joints == ("inner_finger_joint", "pad_joint")
    spec = {j.name: j for j in robot.table.coupled_joints}
    assert spec["pad_joint"].mimic == Mimic("inner_finger_joint", 0.01, 0.002)
    assert robot.limits.shape == (6, 2)
    assert has_coupling(robot.chain)


def test_finger_behind_mimic_joints_agrees_with_pinocchio(tmp_path):
    from r3kin_validation.pinocchio_model import PinocchioReference
    from r3kin_validation.urdf_mimic import urdf_mimics

    robot = r3kin.from_urdf(GRIPPER, tip_link=TIP)
    lo = np.where(np.isfinite(robot.limits[:, 0]), robot.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(robot.limits[:, 1]), robot.limits[:, 1], np.pi)
    q = np.random.default_rng(5).uniform(lo, hi, size=(60, robot.dof))
    # 1) Pinocchio's own mimic model (JointModelMimic) of the one-level version
    own = pin.buildModelFromUrdf(str(pin_mimic_version(tmp_path)), mimic=True)
    assert own.nq == 7 and own.nv == 6  # the mimic joints are not variables
    for qi in q:
        pose, jac = pin_fk_jac(own, TIP, qi)
        np.testing.assert_allclose(robot.fk(qi), pose, atol=1e-12)
        np.testing.assert_allclose(robot.jacobian(qi), jac, atol=1e-12)
        # the oracle honours the relation too (checked against Pinocchio, not the kernels)
        np.testing.assert_allclose(cascade_reference(robot.chain, qi)[1], pose, atol=1e-12)
    # 2) the plain model (every joint free) with the URDF's chain of mimics applied
    ref = PinocchioReference(pin.buildModelFromUrdf(str(GRIPPER)), robot.joint_names, TIP,
                             frame_names=robot.frame_names, mimics=urdf_mimics(GRIPPER.read_text()))
    res = ref.evaluate(q)
    assert np.abs(res.tcp - robot.fk(q)).max() <= 1e-12
    assert np.abs(res.jacobian - robot.jacobian(q)).max() <= 1e-12
    frames = robot.frames(q)
    for i, name in enumerate(robot.frame_names):
        assert np.abs(res.frames[name] - frames[:, i]).max() <= 1e-12, name


def test_numeric_ik_solves_targets_of_the_finger_frame(tmp_path):
    robot = r3kin.from_urdf(GRIPPER, tip_link=TIP)
    own = pin.buildModelFromUrdf(str(pin_mimic_version(tmp_path)), mimic=True)
    lo = np.where(np.isfinite(robot.limits[:, 0]), robot.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(robot.limits[:, 1]), robot.limits[:, 1], np.pi)
    q_true = np.random.default_rng(11).uniform(lo, hi, size=(8, robot.dof))
    targets = np.array([pin_fk_jac(own, TIP, qi)[0] for qi in q_true])
    res = robot.ik(targets)  # auto: only numeric applies
    assert np.all(res.success), res.reason
    for qi, target in zip(np.atleast_2d(res.q), targets):
        pose = pin_fk_jac(own, TIP, qi)[0]
        assert np.linalg.norm(pose[:3, 3] - target[:3, 3]) < 1e-9
        assert np.abs(pose[:3, :3] - target[:3, :3]).max() < 1e-8
        assert robot.within_limits(qi)


def test_closed_form_strategies_refuse_coupled_rows_and_numeric_solves():
    """A UR5 with one more row coupled to its last joint: still 6 free rotary joints, so a
    structure test reading one row per joint would take it; every closed form must refuse."""
    ur5 = r3kin.load("ur5")
    rows = (*ur5.table.rows,
            Row.rotary((0.0, 0.0, 1.0), 0.05, "follower", mimic=Mimic("wrist_3_joint", 2.0)))
    robot = Robot(NvoTable(rows=rows, tool_axes=ur5.table.tool_axes, name="ur5-coupled"))
    assert robot.dof == 6 and all(robot.is_rotary)
    assert family_structure(ur5) is not None  # the plain arm is closed-form
    assert family_structure(robot) is None
    assert search.searchable(robot) is None
    assert planar.structure(robot) is None and scara.structure(robot) is None
    assert redundant.reduction(robot) is None
    with pytest.raises(ValueError, match="does not apply"):
        robot.ik(np.eye(4), strategy="analytic")
    q = np.array([0.3, -1.0, 1.2, -0.4, 0.8, 0.5])
    target = robot.fk(q)
    res = robot.ik(target, q0=q + 0.05)
    assert res.success and np.allclose(robot.fk(res.q), target, atol=1e-9)


def _erd(rel: str) -> Path:
    from r3kin.convert.sources import erd_share_dir

    path = erd_share_dir() / rel
    if not path.is_file():
        pytest.skip(f"example-robot-data has no {rel}")
    return path


def _pin_pose_jac(model, robot: Robot, frame: str, qi: np.ndarray):
    """Pinocchio's pose and Jacobian columns of ``robot``'s free joints (by name)."""
    data = model.createData()
    fid = model.getFrameId(frame, pin.FrameType.BODY)
    x = pin.neutral(model)
    for name, v in zip(robot.joint_names, qi):
        jm = model.joints[model.getJointId(name)]
        if jm.nq == 2:
            x[jm.idx_q:jm.idx_q + 2] = math.cos(v), math.sin(v)
        else:
            x[jm.idx_q] = v
    pin.framesForwardKinematics(model, data, x)
    jac = pin.computeFrameJacobian(model, data, x, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    cols = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
    return data.oMf[fid].homogeneous, np.asarray(jac)[:, cols]


@pytest.mark.parametrize(("rel", "tip", "driver", "follower"), [
    ("robots/panda_description/urdf/panda.urdf", "panda_rightfinger", "panda_finger_joint1",
     "panda_finger_joint2"),
    ("robots/baxter_description/urdf/baxter.urdf", "l_gripper_r_finger",
     "l_gripper_l_finger_joint", "l_gripper_r_finger_joint"),
])
def test_a_finger_whose_mimic_driver_is_off_the_chain_is_a_valid_tip(rel, tip, driver, follower):
    """The sibling finger of a parallel gripper: the driver (the other finger's joint) is a
    table driver, a free joint that turns no row; against Pinocchio's mimic model."""
    path = _erd(rel)
    robot = r3kin.from_urdf(path, tip_link=tip)
    assert robot.joint_names[-1] == driver and robot.coupled_joints == (follower,)
    assert [d.name for d in robot.table.drivers] == [driver]
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    lo = np.where(np.isfinite(robot.limits[:, 0]), robot.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(robot.limits[:, 1]), robot.limits[:, 1], np.pi)
    q = np.random.default_rng(8).uniform(lo, hi, size=(30, robot.dof))
    for qi in q:
        pose, jac = _pin_pose_jac(model, robot, tip, qi)
        np.testing.assert_allclose(robot.fk(qi), pose, atol=1e-12)
        np.testing.assert_allclose(robot.jacobian(qi), jac, atol=1e-12)
        np.testing.assert_allclose(cascade_reference(robot.chain, qi)[1], pose, atol=1e-12)
    targets = np.array([_pin_pose_jac(model, robot, tip, qi)[0] for qi in q[:3]])
    res = robot.ik(targets)
    assert np.all(res.success), res.reason
    for qi, target in zip(res.q, targets):
        pose = _pin_pose_jac(model, robot, tip, qi)[0]
        assert np.linalg.norm(pose[:3, 3] - target[:3, 3]) < 1e-9
    # the table file keeps the driver; the export loads in Pinocchio's mimic model
    assert parse_table(format_table(robot.table)) == robot.table


def test_export_of_a_table_driver_loads_in_pinocchios_mimic_model(tmp_path):
    robot = r3kin.from_urdf(_erd("robots/panda_description/urdf/panda.urdf"),
                            tip_link="panda_rightfinger")
    path = tmp_path / "panda_right.urdf"
    robot.to_urdf(path)
    model = pin.buildModelFromUrdf(str(path), mimic=True)
    q = np.random.default_rng(3).uniform(0.0, 0.04, size=(10, robot.dof))
    for qi in q:
        pose, jac = _pin_pose_jac(model, robot, "tcp", qi)
        np.testing.assert_allclose(robot.fk(qi), pose, atol=1e-12)
        np.testing.assert_allclose(robot.jacobian(qi), jac, atol=1e-12)
    again = r3kin.from_urdf(path, tip_link="tcp")
    assert again.joint_names == robot.joint_names
    assert [d.name for d in again.table.drivers] == ["panda_finger_joint1"]


def test_table_drivers_are_checked():
    rows = (Row.rotary((0, 0, 1), 0.3, "a"), Row.rotary((0, 1, 0), 0.1, "b", mimic=Mimic("d")))
    from r3kin.table import JointSpec

    NvoTable(rows=rows, drivers=(JointSpec("d", "telescope", (0.0, 0.1)),))  # fine
    with pytest.raises(TableError, match="field 'driver 'e'': the driver drives no coupled"):
        NvoTable(rows=rows, drivers=(JointSpec("d", "rotary"), JointSpec("e", "rotary")))
    with pytest.raises(TableError, match="field 'driver 'a'': duplicate joint name"):
        NvoTable(rows=rows, drivers=(JointSpec("d", "rotary"), JointSpec("a", "rotary")))
    with pytest.raises(TableError, match="a driver is a free joint"):
        NvoTable(rows=rows, drivers=(JointSpec("d", "rotary", sign=-1),))
    text = (HEAD + ROW_A + '{ segment = "B/C", nvo = [1.0, 0.0, 0.0], length = 0.5, motion = '
            '"rotary", joint = "b", mimic = { joint = "d" } },\n]\n[[driver]]\nname = "d"\n'
            'motion = "fixed"\n')
    with pytest.raises(TableError, match=r"t\.toml: field 'driver 'd'': motion must be"):
        parse_table(text, file="t.toml")


@pytest.mark.parametrize(("edit", "message"), [
    (('joint="inner_finger_joint"', 'joint="no_such_joint"'),
     "joint 'pad_joint' mimics 'no_such_joint', which is not a joint of this URDF"),
    (('mimic joint="finger_joint" multiplier="-1.2"', 'mimic joint="outer_joint" multiplier="-1.2"'),
     "joint 'inner_finger_joint' mimics 'outer_joint', a fixed joint"),
    (('multiplier="0.01"', 'multiplier="nan"'),
     "joint 'pad_joint': <mimic> multiplier and offset must be finite"),
])
def test_bad_urdf_mimics_name_file_and_joint(tmp_path, edit, message):
    path = tmp_path / "bad.urdf"
    path.write_text(GRIPPER.read_text().replace(*edit))
    with pytest.raises(TableError, match=re.escape(f"{path}: {message}")):
        r3kin.from_urdf(path, tip_link=TIP)


def test_export_writes_mimic_and_pinocchio_reads_it(tmp_path):
    robot = r3kin.from_urdf(GRIPPER, tip_link=TIP)
    path = tmp_path / "export.urdf"
    robot.to_urdf(path)
    mimics = {j.get("name"): j.find("mimic") for j in ET.parse(path).getroot().iter("joint")
              if j.find("mimic") is not None}
    assert set(mimics) == {"inner_finger_joint", "pad_joint"}
    assert mimics["pad_joint"].get("joint") == "finger_joint"  # the chain resolved to the driver
    own = pin.buildModelFromUrdf(str(path), mimic=True)
    q = np.random.default_rng(2).uniform(-0.8, 0.8, size=(20, robot.dof))
    for qi in q:
        pose, jac = pin_fk_jac(own, "tcp", qi)
        np.testing.assert_allclose(robot.fk(qi), pose, atol=1e-12)
        np.testing.assert_allclose(robot.jacobian(qi), jac, atol=1e-12)
    again = r3kin.from_urdf(path, tip_link="tcp")
    assert again.joint_names == robot.joint_names
    assert again.coupled_joints == robot.coupled_joints
    np.testing.assert_allclose(again.fk(q), robot.fk(q), atol=1e-12)


def test_validate_cli_passes_on_the_mimic_urdf(capsys):
    status = main(["validate", str(GRIPPER), "--tip", TIP, "--samples", "30",
                   "--ik-samples", "4", "--no-progress"])
    out = capsys.readouterr().out
    assert status == 0, out
    assert "PASS" in out


def test_pr2_finger_tip_behind_a_mimic_joint_agrees_with_pinocchio_and_ik_solves_it():
    """example-robot-data's PR2: l_gripper_l_finger_tip_joint mimics l_gripper_l_finger_joint
    on the chain to the finger tip (torso lift, 7 arm joints, the finger: 9 free joints)."""
    from r3kin.convert.sources import erd_share_dir

    pr2 = erd_share_dir() / "robots" / "pr2_description" / "urdf" / "pr2.urdf"
    if not pr2.is_file():
        pytest.skip("example-robot-data has no pr2.urdf")
    tip = "l_gripper_l_finger_tip_link"
    robot = r3kin.from_urdf(pr2, tip_link=tip)
    assert robot.coupled_joints == ("l_gripper_l_finger_tip_joint",)
    model = pin.buildModelFromUrdf(str(pr2), mimic=True)
    data = model.createData()
    fid = model.getFrameId(tip, pin.FrameType.BODY)
    lo = np.where(np.isfinite(robot.limits[:, 0]), robot.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(robot.limits[:, 1]), robot.limits[:, 1], np.pi)
    q = np.random.default_rng(4).uniform(lo, hi, size=(30, robot.dof))

    def pin_pose_jac(qi):
        x = pin.neutral(model)
        for name, v in zip(robot.joint_names, qi):
            jm = model.joints[model.getJointId(name)]
            if jm.nq == 2:
                x[jm.idx_q:jm.idx_q + 2] = math.cos(v), math.sin(v)
            else:
                x[jm.idx_q] = v
        pin.framesForwardKinematics(model, data, x)
        jac = pin.computeFrameJacobian(model, data, x, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        cols = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
        return data.oMf[fid].homogeneous, np.asarray(jac)[:, cols]

    for qi in q:
        pose, jac = pin_pose_jac(qi)
        np.testing.assert_allclose(robot.fk(qi), pose, atol=1e-12)
        np.testing.assert_allclose(robot.jacobian(qi), jac, atol=1e-12)
    targets = np.array([pin_pose_jac(qi)[0] for qi in q[:4]])
    res = robot.ik(targets, strategy="numeric")
    assert np.all(res.success), res.reason
    for qi, target in zip(res.q, targets):
        pose = pin_pose_jac(qi)[0]
        assert np.linalg.norm(pose[:3, 3] - target[:3, 3]) < 1e-9
        assert np.abs(pose[:3, :3] - target[:3, :3]).max() < 1e-8


def test_a_cycle_of_urdf_mimics_off_the_chain_is_refused(tmp_path):
    path = tmp_path / "cycle.urdf"
    text = GRIPPER.read_text().replace('joint="inner_finger_joint" multiplier="0.01"',
                                       'joint="other_knuckle_joint" multiplier="0.01"')
    path.write_text(text.replace('<mimic joint="finger_joint" multiplier="-1" offset="0"/>',
                                 '<mimic joint="other_knuckle_joint" multiplier="-1"/>'))
    with pytest.raises(TableError, match=re.escape(f"{path}: mimic joints form a cycle: "
                                                   "'pad_joint' -> 'other_knuckle_joint'")):
        r3kin.from_urdf(path, tip_link=TIP)


def test_a_cycle_of_urdf_mimics_back_to_a_chain_joint_is_refused(tmp_path):
    """pad_joint (on the chain) mimics other_knuckle_joint (off it), which mimics pad_joint."""
    path = tmp_path / "cycle.urdf"
    text = GRIPPER.read_text().replace('joint="inner_finger_joint" multiplier="0.01"',
                                       'joint="other_knuckle_joint" multiplier="0.01"')
    path.write_text(text.replace('<mimic joint="finger_joint" multiplier="-1" offset="0"/>',
                                 '<mimic joint="pad_joint" multiplier="-1"/>'))
    with pytest.raises(TableError, match=re.escape(
            f"{path}: mimic joints form a cycle: 'pad_joint' -> 'other_knuckle_joint' -> "
            "'pad_joint'")):
        r3kin.from_urdf(path, tip_link=TIP)


@given(st.sampled_from(['"rotary"', '"telescope"', '"fixed"', "1", '""']),
       st.sampled_from(["", "limits = [0.0, 1.0]", "limits = [1.0, 0.0]", "limits = []",
                        'limits = "x"', "sign = -1"]),
       st.sampled_from(['"d"', '"a"', '"b"', "3"]), st.booleans())
def test_fuzz_driver_section_loads_or_is_located(motion, extra, name, used):
    mimic = 'mimic = { joint = "d" }' if used else 'mimic = { joint = "a" }'
    text = (HEAD + ROW_A + '{ segment = "B/C", nvo = [1.0, 0.0, 0.0], length = 0.5, motion = '
            f'"rotary", joint = "b", {mimic} }},\n]\n[[driver]]\nname = {name}\n'
            f"motion = {motion}\n{extra}\n")
    try:
        table = parse_table(text, file="fuzz.toml")
    except TableError as exc:
        assert str(exc).startswith("fuzz.toml: ")
        return
    assert parse_table(format_table(table)) == table
    assert Robot(table).joint_names[-1] == table.drivers[0].name


def test_validate_cli_passes_on_pandas_right_finger(capsys):
    """The driver (panda_finger_joint1) turns no row: its axis is not a chain check."""
    path = _erd("robots/panda_description/urdf/panda.urdf")
    status = main(["validate", str(path), "--tip", "panda_rightfinger", "--samples", "30",
                   "--ik-samples", "4", "--no-progress"])
    assert status == 0, capsys.readouterr().out


def test_show_lists_couplings_and_drivers():
    from r3kin.display import table_text

    text = table_text(r3kin.from_urdf(GRIPPER, tip_link=TIP).table)
    assert "coupled: inner_finger_joint = -1.2 · finger_joint + 0.05" in text
    assert "coupled: pad_joint = 0.01 · inner_finger_joint + 0.002" in text
    panda = r3kin.from_urdf(_erd("robots/panda_description/urdf/panda.urdf"),
                            tip_link="panda_rightfinger")
    assert "driver (turns no row): panda_finger_joint1, telescope" in table_text(panda.table)


def test_mujoco_reference_applies_the_urdf_relations():
    pytest.importorskip("mujoco")
    from r3kin_validation.description_cases import description_case

    case = description_case(str(GRIPPER), tip_link=TIP, references=("pinocchio", "mujoco"))
    robot = case.robot
    q = np.random.default_rng(6).uniform(-0.8, 0.8, size=(20, robot.dof))
    res = case.references["mujoco-urdf"].evaluate(q)
    assert np.abs(res.tcp - robot.fk(q)).max() <= 1e-12
    assert np.abs(res.jacobian - robot.jacobian(q)).max() <= 1e-12


@pytest.mark.skipif(not Path("/usr/bin/chromium").exists(),
                    reason="headless chromium (/usr/bin/chromium) is not installed")
def test_html_view_moves_coupled_rows_with_their_driver(tmp_path):
    from test_render import _tcp_in_page

    robot = r3kin.from_urdf(GRIPPER, tip_link=TIP)
    table = tmp_path / "gripper.toml"
    robot.save(table)
    page = tmp_path / "view.html"
    assert main(["render", str(table), "--html", str(page)]) == 0
    q = [0.3, -0.5, 0.7, 0.2, -0.4, 0.6]  # the finger at 0.6 rad drives two coupled rows
    moved = _tcp_in_page(page, "?q=" + ",".join(map(str, q)), tmp_path / "p1")
    np.testing.assert_allclose(moved, robot.fk(q), atol=1e-9, rtol=0)
