"""Forward kinematics and the Jacobian: product form vs the paper's cascade, hand-worked
poses of the paper's robots, finite differences, batches."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies import nvo_tables

import r3kin
from r3kin import NvoTable, Robot, Row, Units
from r3kin.kernels import fk
from r3kin.kinematics import cascade_reference
from r3kin.rotation import r3

DEG = np.pi / 180
MM = 1e-3


def random_q(robot: Robot, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    lo, hi = robot.limits[:, 0], robot.limits[:, 1]
    lo = np.where(np.isfinite(lo), lo, -2 * np.pi)
    hi = np.where(np.isfinite(hi), hi, 2 * np.pi)
    return rng.uniform(lo, hi, size=(robot.dof,) if n is None else (n, robot.dof))


# -- the paper's tables at mechanical zero -------------------------------------------------
# Points A, B, ... as cumulative sums of the paper's tabulated vectors x lengths (Fig. 2/3),
# typed in from the paper, not from robots/*.toml.
FIG2_ROWS = [((0, 0, 1), 150), ((0, 1, 0), 100), ((0, 0, 1), 500), ((0, -1, 0), 100),
             ((0, 0, 1), 500), ((0, 1, 0), 100), ((0, 0, 1), 750), ((0, -1, 0), 100),
             ((0, 0, 1), 500), ((0, 1, 0), 100), ((0, 0, 1), 0), ((0, -1, 0), 0)]
FIG3_ROWS = [((0, 0, 1), 500), ((0, 1, 0), 500), ((0, 0, -1), 100), ((0, 1, 0), 400),
             ((0, 0, -1), 350), ((1, 0, 0), 0), ((0, 1, 0), 0), ((0, 1, 0), 75),
             ((0, 0, -1), 100), ((0, 0, 1), 100), ((0, -1, 0), 150), ((0, 0, -1), 100)]


@pytest.mark.parametrize(("name", "rows"), [("brodtmann-fig2", FIG2_ROWS),
                                            ("brodtmann-fig3-scara", FIG3_ROWS)])
def test_paper_tables_at_mechanical_zero(name, rows):
    robot = r3kin.load(name)
    assert [(r.nvo, r.length) for r in robot.table.rows] == [
        (tuple(float(c) for c in v), float(length)) for v, length in rows
    ]
    expected = np.cumsum([[0, 0, 0]] + [np.array(v) * length for v, length in rows], axis=0)
    np.testing.assert_allclose(robot.points(robot.zero()), expected * MM, atol=1e-15)
    np.testing.assert_allclose(robot.fk(robot.zero())[:3, 3], expected[-1] * MM, atol=1e-15)


def test_fig2_base_turned_90_degrees():
    robot = r3kin.load("brodtmann-fig2")
    q = robot.to_si([90, 0, 0, 0, 0, 0, 0, 0])
    home = robot.points(robot.zero())
    # A quarter turn about the vertical through A: (x, y, z) -> (-y, x, z).
    expected = np.stack([-home[:, 1], home[:, 0], home[:, 2]], axis=1)
    np.testing.assert_allclose(robot.points(q), expected, atol=1e-15)
    np.testing.assert_allclose(robot.fk(q)[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
                               atol=1e-15)


def test_fig2_shoulder_at_90_degrees():
    robot = r3kin.load("brodtmann-fig2")
    q = robot.to_si([0, 90, 0, 0, 0, 0, 0, 0])
    p = robot.points(q) / MM
    # B/C turns about +y through B = (0, 0, 150) and C = (0, 100, 150): the arm above C
    # (z up) swings to +x: C + (dz, dy, -dx).
    np.testing.assert_allclose(p[:3], [[0, 0, 0], [0, 0, 150], [0, 100, 150]], atol=1e-12)
    np.testing.assert_allclose(p[3], [500, 100, 150], atol=1e-12)  # D
    np.testing.assert_allclose(p[4], [500, 0, 150], atol=1e-12)  # E
    np.testing.assert_allclose(p[-1], [2250, 100, 150], atol=1e-12)  # M
    np.testing.assert_allclose(robot.fk(q)[:3, :3], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
                               atol=1e-15)


def test_scara_elbow_90_with_stroke_extended():
    robot = r3kin.load("brodtmann-fig3-scara")
    assert robot.joint_names == ("A/B", "C/D", "E/F", "E/F stroke", "F/G", "G/H")
    q = robot.to_si([0, 90, 0, 100, 0, 0])
    p = robot.points(q) / MM
    # The elbow axis C/D points down (-z): +90 deg about -z turns +y into +x.
    expected = {"D": [0, 500, 400], "E": [400, 500, 400], "F": [400, 500, -50],
                "I": [475, 500, -50], "J": [475, 500, -150], "L": [325, 500, -50],
                "M": [325, 500, -150]}
    for name, point in expected.items():
        np.testing.assert_allclose(p[robot.point_names.index(name)], point, atol=1e-12)
    np.testing.assert_allclose(robot.fk(q)[:3, :3], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]],
                               atol=1e-15)


def test_footpoint_offset_turns_about_the_vertical_through_a():
    robot = r3kin.load("brodtmann-fig1b-footpoint")
    a = robot.points(robot.zero())[0]
    np.testing.assert_allclose(a, [0.25, 0, 0], atol=1e-15)
    q = robot.zero().copy()
    for angle in (0.3, 1.0, -2.0):
        q[0] = angle
        p = robot.points(q)
        # B (the end of the skew 0.7071|0|0.7071 row) stays on its small circle about the
        # vertical through A: same height, same horizontal distance 150 mm.
        np.testing.assert_allclose(p[2, 2], 0.150, atol=1e-15)
        np.testing.assert_allclose(np.hypot(*(p[2, :2] - a[:2])), 0.150, atol=1e-15)
        np.testing.assert_allclose(
            p[2, :2] - a[:2], 0.150 * np.array([np.cos(angle), np.sin(angle)]), atol=1e-15)


def test_gantry_translates_the_whole_arm():
    gantry = r3kin.load("brodtmann-fig2-gantry")
    arm = r3kin.load("brodtmann-fig2")
    rng = np.random.default_rng(3)
    q_arm = random_q(arm, rng)
    travel = np.array([1.2, 0.4, 0.3])
    p_gantry = gantry.points(np.concatenate([travel, q_arm]))
    np.testing.assert_allclose(p_gantry[3:], arm.points(q_arm) + travel, atol=1e-14)
    np.testing.assert_allclose(gantry.fk(np.concatenate([travel, q_arm]))[:3, :3],
                               arm.fk(q_arm)[:3, :3], atol=1e-15)


# -- the product form against the paper's literal cascade ----------------------------------
@given(nvo_tables(), st.integers(0, 2**32 - 1))
def test_product_form_equals_paper_cascade(table, seed):
    robot = Robot(table)
    q = np.random.default_rng(seed).uniform(-4, 4, size=(3, robot.dof))
    poses = robot.fk(q)
    points = robot.points(q)
    for i in range(3):
        ref_points, ref_pose = cascade_reference(robot.chain, q[i])
        np.testing.assert_allclose(points[i], ref_points, atol=1e-12)
        np.testing.assert_allclose(poses[i], ref_pose, atol=1e-12)
        np.testing.assert_allclose(poses[i, :3, 3], points[i, -1], atol=1e-12)


@given(nvo_tables(), st.integers(0, 2**32 - 1))
def test_segment_lengths_are_invariant(table, seed):
    robot = Robot(table)
    q = np.random.default_rng(seed).uniform(-4, 4, size=robot.dof)
    p = robot.points(q)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    theta = robot.chain.joint_values(q)
    expected = robot.chain.length.copy()
    tel = robot.chain.tel_joint >= 0
    expected[tel] += theta[robot.chain.tel_joint[tel]]
    np.testing.assert_allclose(seg, np.abs(expected), atol=1e-12)


def test_ball_joint_rows_keep_their_point():
    robot = r3kin.load("brodtmann-fig3-scara")
    rng = np.random.default_rng(5)
    q = random_q(robot, rng, 20)
    p = robot.points(q)
    f, g, h = (robot.point_names.index(c) for c in "FGH")
    np.testing.assert_array_equal(p[:, f], p[:, g])
    np.testing.assert_array_equal(p[:, g], p[:, h])
    # Turning only the ball joint moves nothing before H, but turns the end effector.
    q2 = q.copy()
    q2[:, 4:] += 0.3
    p2 = robot.points(q2)
    np.testing.assert_allclose(p2[:, : h + 1], p[:, : h + 1], atol=1e-15)
    assert np.min(np.linalg.norm(p2[:, -1] - p[:, -1], axis=1)) > 1e-3


def test_rotary_telescope_row_turns_and_extends():
    table = NvoTable(rows=(
        Row.fixed((0, 0, 1), 1.0),
        Row((1.0, 0.0, 0.0), 0.5, "rotary+telescope", (
            r3kin.JointSpec("roll", "rotary"), r3kin.JointSpec("stroke", "telescope"))),
        Row.fixed((0, 1, 0), 0.2),
    ), units=Units("m", "rad"))
    robot = Robot(table)
    p = robot.points([np.pi / 2, 0.25])
    np.testing.assert_allclose(p[2], [0.75, 0, 1.0], atol=1e-15)
    np.testing.assert_allclose(p[3], [0.75, 0, 1.2], atol=1e-15)  # +y turned about +x -> +z


def test_sign_and_offset_map_source_values():
    table = NvoTable(rows=(Row.rotary((0, 0, 1), 0.0, "j", sign=-1, offset=0.5),
                           Row.fixed((1, 0, 0), 1.0)), units=Units("m", "rad"))
    robot = Robot(table)
    # NVO angle = -q + 0.5
    np.testing.assert_allclose(robot.fk([0.2])[:3, :3], r3([0, 0, 1], 0.3), atol=1e-16)
    np.testing.assert_allclose(robot.zero(), [0.5])


# -- Jacobian ------------------------------------------------------------------------------
def numeric_jacobian(robot: Robot, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences; angular part from R(q+h) R(q-h)^T."""
    jac = np.zeros((6, robot.dof))
    for j in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[j] = h
        tp, tm = robot.fk(q + dq), robot.fk(q - dq)
        jac[:3, j] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        w = tp[:3, :3] @ tm[:3, :3].T
        jac[3:, j] = np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]]) / (4 * h)
    return jac


@given(nvo_tables(), st.integers(0, 2**32 - 1))
def test_jacobian_matches_finite_differences(table, seed):
    robot = Robot(table)
    q = np.random.default_rng(seed).uniform(-3, 3, size=robot.dof)
    np.testing.assert_allclose(robot.jacobian(q), numeric_jacobian(robot, q), atol=1e-7)


@pytest.mark.parametrize("name", ["brodtmann-fig2", "brodtmann-fig3-scara",
                                  "brodtmann-fig1b-footpoint", "brodtmann-fig2-gantry"])
def test_jacobian_of_paper_robots_matches_finite_differences(name):
    robot = r3kin.load(name)
    q = random_q(robot, np.random.default_rng(11))
    np.testing.assert_allclose(robot.jacobian(q), numeric_jacobian(robot, q), atol=1e-7)


# -- batches and shapes --------------------------------------------------------------------
@pytest.mark.parametrize("shape", [(), (1,), (3, 1, 2)])
@pytest.mark.parametrize("name", ["brodtmann-fig2", "brodtmann-fig3-scara"])
def test_batched_equals_looped(name, shape):
    robot = r3kin.load(name)
    q = random_q(robot, np.random.default_rng(7), int(np.prod(shape))).reshape(*shape,
                                                                                 robot.dof)
    fk, pts, jac = robot.fk(q), robot.points(q), robot.jacobian(q)
    assert fk.shape == (*shape, 4, 4)
    assert pts.shape == (*shape, len(robot.point_names), 3)
    assert jac.shape == (*shape, 6, robot.dof)
    for idx in np.ndindex(*shape):
        np.testing.assert_allclose(fk[idx], robot.fk(q[idx]), atol=1e-15)
        np.testing.assert_allclose(pts[idx], robot.points(q[idx]), atol=1e-15)
        np.testing.assert_allclose(jac[idx], robot.jacobian(q[idx]), atol=1e-15)


def test_fast_kernel_chunks_and_threads_agree_with_forward():
    robot = r3kin.load("brodtmann-fig1b-footpoint")  # skewed axis -> general-axis branch too
    q = random_q(robot, np.random.default_rng(9), 20000)  # > 4 chunks: the threaded path
    poses = robot.fk(q)
    fwd = robot.forward(q)
    np.testing.assert_allclose(poses[:, :3, 3], fwd.points[:, -1], atol=1e-14)
    np.testing.assert_allclose(poses[:, :3, :3], fwd.rotations[:, -1] @ robot.chain.tool,
                               atol=1e-14)
    np.testing.assert_array_equal(poses[:, 3], np.tile([0, 0, 0, 1.0], (20000, 1)))


@pytest.mark.parametrize(
    ("q", "message"),
    [
        (np.zeros(7), r"shape \(\.\.\., 8\)"),
        (np.zeros((2, 3)), r"got \(2, 3\)"),
        (np.float64(0.0), r"shape \(\.\.\., 8\)"),
        (np.r_[np.zeros(7), np.nan], "finite"),
        (np.r_[np.inf, np.zeros(7)], "finite"),
    ],
)
def test_bad_q_is_refused(q, message):
    robot = r3kin.load("brodtmann-fig2")
    for method in (robot.fk, robot.points, robot.jacobian):
        with pytest.raises(ValueError, match=message):
            method(q)


def test_limit_check_on_request():
    robot = r3kin.load("brodtmann-fig3-scara")
    q = robot.zero().copy()
    q[3] = 0.2  # stroke 200 mm > 150 mm limit
    robot.fk(q)  # no check by default
    with pytest.raises(ValueError, match=r"joint 'E/F stroke' = 0.2 is outside its limits"):
        robot.fk(q, check_limits=True)
    assert not robot.within_limits(q)
    assert robot.within_limits(robot.zero())


@pytest.mark.parametrize("name", ["ur5", "panda", "brodtmann-fig3-scara"])
def test_one_q_of_any_layout_equals_the_batch(name):
    # Robot.fk's one-q kernel reads q with its strides: a column of a matrix, a reversed
    # view, a read-only array and a list give the batch kernel's pose to the last bit.
    robot = r3kin.load(name)
    q = random_q(robot, np.random.default_rng(3), 4)
    batch = robot.fk(q)
    wide = np.zeros((robot.dof, 3))
    wide[:, 1] = q[0]
    ro = q[1].copy()
    ro.setflags(write=False)
    rev = q[2][::-1].copy()[::-1]
    for one, ref in ((wide[:, 1], batch[0]), (ro, batch[1]), (rev, batch[2]),
                     (q[3].tolist(), batch[3]), (wide[:, 1], batch[0])):
        np.testing.assert_array_equal(robot.fk(one), ref)
        np.testing.assert_array_equal(robot.fk(one, check_limits=True), ref)


def test_one_q_checks_name_what_was_expected():
    robot = r3kin.load("brodtmann-fig3-scara")
    q = robot.zero().copy()
    q[3] = 0.2  # stroke 200 mm > 150 mm limit
    wide = np.zeros((robot.dof, 2))
    wide[:, 0] = q
    for one in (q, wide[:, 0]):
        with pytest.raises(ValueError, match=r"joint 'E/F stroke' = 0.2 is outside its limits"):
            robot.fk(one, check_limits=True)
        for bad in (np.nan, np.inf):
            nan = one.copy()
            nan[1] = bad
            for check in (False, True):
                with pytest.raises(ValueError, match=r"Expected finite `q`, got .* index \(1,\)"):
                    robot.fk(nan, check_limits=check)
        with pytest.raises(ValueError, match=r"shape \(\.\.\., 6\)"):
            robot.fk(wide[:3, 0], check_limits=True)


def test_fast_kernel_is_exact_at_special_angles():
    # Robot.fk (TCP only) and forward() (every point) at angles where cos/sin are special.
    robot = r3kin.load("brodtmann-fig2")
    special = np.array([0.0, np.pi, -np.pi, np.pi - 1e-9, np.pi + 1e-9, 1e-12, -1e-7,
                        2 * np.pi, np.pi / 2, 1e4, -3 * np.pi])
    q = np.stack([np.roll(np.resize(special, robot.dof), i) for i in range(len(special))])
    poses = robot.fk(q)
    fwd = robot.forward(q)
    np.testing.assert_allclose(poses[:, :3, 3], fwd.points[:, -1], atol=2e-15)
    np.testing.assert_allclose(poses[:, :3, :3], fwd.rotations[:, -1], atol=2e-15)


@given(nvo_tables(), st.integers(0, 2**32 - 1))
def test_single_configuration_path_equals_batched(table, seed):
    # One q and a batch run the same compiled code: equal to the last bit.
    robot = Robot(table)
    q = np.random.default_rng(seed).uniform(-4, 4, size=(2, robot.dof))
    both = robot.fk(q)
    np.testing.assert_array_equal(robot.fk(q[0]), both[0])
    np.testing.assert_array_equal(robot.fk(q[1:]), both[1:])


# -- the compiled kernels: N = 1 against N = 10^4, Pinocchio, coupled rows, failures ---------
@pytest.mark.parametrize("name", ["ur5", "brodtmann-fig3-scara", "brodtmann-fig1b-footpoint",
                                  "brodtmann-fig2-gantry"])
def test_one_configuration_equals_a_batch_of_ten_thousand(name):
    """The threaded batch and a single call are the same code: equal to the last bit."""
    robot = r3kin.load(name)
    q = random_q(robot, np.random.default_rng(5), 10_000)
    fk, pts, jac = robot.fk(q), robot.points(q), robot.jacobian(q)
    fwd = robot.forward(q)
    for i in range(0, 10_000, 97):
        np.testing.assert_array_equal(robot.fk(q[i]), fk[i])
        np.testing.assert_array_equal(robot.points(q[i]), pts[i])
        np.testing.assert_array_equal(robot.jacobian(q[i]), jac[i])
        np.testing.assert_array_equal(robot.forward(q[i]).rotations, fwd.rotations[i])
    np.testing.assert_array_equal(fwd.points, pts)


@given(nvo_tables(), st.integers(0, 2**32 - 1))
def test_a_pass_resumed_at_a_row_equals_the_whole_pass(table, seed):
    """chain_pass's ``start``: after a pass of ``qa``, the pass of ``qb`` (``qa`` with the
    joints from ``j`` on changed) resumed at the first row those joints drive gives the
    points, rotations and pose of a whole pass of ``qb``, to the last bit."""
    robot = Robot(table)
    model = robot.chain.model
    n, dof = model.shape[0] - 4, robot.dof
    rng = np.random.default_rng(seed)
    qa = rng.uniform(-4, 4, size=(1, dof))
    j = int(rng.integers(dof + 1))  # (dof: nothing changed, the pass resumes at the end)
    qb = qa.copy()
    qb[0, j:] = rng.uniform(-4, 4, size=dof - j)
    drivers = model[:n, 8:10]
    start = min([k for k in range(n) if drivers[k].max() >= j], default=n)
    assert list(fk.first_rows(model, dof)) == [
        min([k for k in range(n) if c in drivers[k]], default=n) for c in range(dof)]
    none = np.empty((1, 0, 3))

    def run(q, first):
        fk.chain_pass(q, 0, model, 0, pose, none, pts, rots, none, first)
        return pose.copy(), pts.copy(), rots.copy()
    pose, pts, rots = np.empty((1, 4, 4)), np.empty((1, n + 1, 3)), np.empty((1, n + 1, 3, 3))
    whole = run(qb, 0)
    run(qa, 0)
    for a, b in zip(run(qb, start), whole):
        np.testing.assert_array_equal(a, b)
    ref_points, ref_pose = cascade_reference(robot.chain, qb[0])  # the paper's cascade
    np.testing.assert_allclose(whole[0][0], ref_pose, atol=1e-12)
    np.testing.assert_allclose(whole[1][0], ref_points, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(nvo_tables(), st.integers(0, 2**32 - 1))
def test_jacobian_matches_pinocchio_over_random_tables(tmp_path_factory, table, seed):
    """The world-frame TCP Jacobian against Pinocchio's (LOCAL_WORLD_ALIGNED, the TCP
    frame) of the table's own URDF export: telescopes, ball joints, signs and offsets."""
    pin = pytest.importorskip("pinocchio")
    from pin_reference import pin_config

    robot = Robot(table)
    assume(robot.dof > 0)  # (Pinocchio's frame Jacobian crashes on a model without joints)
    path = tmp_path_factory.mktemp("jac") / "t.urdf"
    robot.to_urdf(path)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    tcp = model.getFrameId("tcp", pin.FrameType.BODY)
    cols = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
    q = np.random.default_rng(seed).uniform(-3, 3, size=(3, robot.dof))
    jac = robot.jacobian(q)
    for i in range(3):
        x = pin_config(model, robot.joint_names, q[i])
        pin.computeJointJacobians(model, data, x)
        pin.updateFramePlacements(model, data)
        ref = np.asarray(pin.getFrameJacobian(model, data, tcp,
                                              pin.ReferenceFrame.LOCAL_WORLD_ALIGNED))
        ref = ref.reshape(6, model.nv)
        np.testing.assert_allclose(jac[i], ref[:, cols], atol=1e-12)
        np.testing.assert_allclose(robot.fk(q[i]), data.oMf[tcp].homogeneous, atol=1e-12)


def _coupled(multiplier: float, offset: float) -> tuple[Robot, Robot]:
    """Two rotary rows and a telescope; in the second robot row C/D's rotation is driven
    by joint 0 (``multiplier * q0 + offset``), the row-driven map of a mimic joint."""
    rows = (Row.rotary((0, 0, 1), 0.3, "a"), Row.fixed((1, 0, 0), 0.4),
            Row.rotary((0.6, 0.0, 0.8), 0.2, "b"), Row.telescope((0, 1, 0), 0.1, "c"),
            Row.fixed((0, 0, 1), 0.25))
    free = Robot(NvoTable(rows=rows, name="free"))
    coupled = Robot(NvoTable(rows=rows, name="coupled"))
    model = coupled.chain.model.copy()
    model[2, 4], model[2, 5], model[2, 8] = multiplier, offset, 0  # row C/D follows q0
    object.__setattr__(coupled, "chain", dataclasses.replace(coupled.chain, model=model))
    return free, coupled


@pytest.mark.parametrize(("mult", "off"), [(1.0, 0.0), (-2.0, 0.3)])
def test_coupled_row_follows_its_driver(mult, off):
    free, coupled = _coupled(mult, off)
    rng = np.random.default_rng(13)
    for q in rng.uniform(-2, 2, size=(5, 3)):
        # FK: the free chain with joint b set to the coupled value
        qb = q.copy()
        qb[1] = mult * q[0] + off
        np.testing.assert_allclose(coupled.fk(q), free.fk(qb), atol=1e-15)
        # Jacobian: the driver's column sums both rows (chain rule), joint b's is zero
        jf = free.jacobian(qb)
        jc = coupled.jacobian(q)
        np.testing.assert_allclose(jc[:, 0], jf[:, 0] + mult * jf[:, 1], atol=1e-14)
        np.testing.assert_allclose(jc[:, 1], 0.0, atol=0)
        np.testing.assert_allclose(jc, numeric_jacobian(coupled, q), atol=1e-7)


def test_kernel_compile_failure_is_one_line_naming_numba():
    import types

    from numba.core.errors import TypingError

    from r3kin.kernels._jit import KernelCompileError, guard

    class Broken:
        _cache = None

        def __call__(self, *args):
            raise TypingError("Failed in nopython mode pipeline (step: typing)\nmore\nlines")

    mod = types.SimpleNamespace(k=Broken())
    guard(mod, ("k",))
    with pytest.raises(KernelCompileError) as err:
        mod.k(1)
    msg = str(err.value)
    assert "numba" in msg and "'k'" in msg and "\n" not in msg
