"""SCARA closed form (paper, "Special Case SCARA"): Fig. 3 and a general 4-axis SCARA.

References: Pinocchio FK of the exported URDF (``Robot.to_urdf``) generates the targets and
measures the answers; the elbow side is checked on the kink points in top view.
"""

from __future__ import annotations

import numpy as np
import pytest
from pin_reference import PinocchioFK, sample_q

import r3kin
from r3kin import NvoTable, Row, Units
from r3kin.ik.strategies import planar, scara
from r3kin.rotation import rotation_distance

N = 100


@pytest.fixture(scope="module")
def fig3() -> r3kin.Robot:
    return r3kin.load("brodtmann-fig3-scara")


@pytest.fixture(scope="module")
def fig3_pin(fig3: r3kin.Robot, tmp_path_factory: pytest.TempPathFactory) -> PinocchioFK:
    return PinocchioFK.of_export(fig3, tmp_path_factory.mktemp("urdf"))


def wrapped(a: np.ndarray, b: np.ndarray, rob: r3kin.Robot) -> np.ndarray:
    d = np.asarray(a - b, dtype=float)
    rot = rob.is_rotary
    d[..., rot] = (d[..., rot] + np.pi) % (2 * np.pi) - np.pi
    return np.abs(d).max(axis=-1)


def test_structure_is_read_from_the_table(fig3: r3kin.Robot) -> None:
    st = scara.structure(fig3)
    assert st is not None
    assert list(st.z_joints) == [0, 1, 2] and st.stroke == 3
    assert list(st.ball_joints) == [4, 5]
    np.testing.assert_allclose(np.linalg.norm(st.links[:2], axis=1), [0.5, 0.4])
    assert scara.structure(r3kin.load("brodtmann-fig2")) is None
    assert planar.structure(fig3) is None
    assert "scara" in r3kin.ik.STRATEGIES and fig3.ik(fig3.fk(fig3.zero())).strategy == "scara"


def test_random_full_poses_measured_by_pinocchio(fig3: r3kin.Robot, fig3_pin: PinocchioFK) -> None:
    q = sample_q(fig3, N, 1)
    targets = fig3_pin(q)
    res = fig3.ik(targets)  # auto -> scara, full pose (ball joint solves the tilt)
    assert res.strategy == "scara"
    assert np.all(res.success), [r for r, ok in zip(res.reason, res.success) if not ok][:3]
    reached = fig3_pin(res.q)
    perr = np.linalg.norm(reached[:, :3, 3] - targets[:, :3, 3], axis=1)
    rerr = rotation_distance(reached[:, :3, :3], targets[:, :3, :3])
    assert perr.max() <= 1e-9 and rerr.max() <= 1e-9
    assert np.all(fig3.within_limits(res.q))


def _elbow_side(rob: r3kin.Robot, q: np.ndarray) -> np.ndarray:
    """+1 when the elbow axis (point C) is left of shoulder (B) -> roll axis (E), top view."""
    pts = rob.points(q)
    d = pts[..., 4, :2] - pts[..., 1, :2]
    e = pts[..., 2, :2] - pts[..., 1, :2]
    return np.sign(d[..., 0] * e[..., 1] - d[..., 1] * e[..., 0])


def test_left_and_right_elbows_are_geometric(fig3: r3kin.Robot, fig3_pin: PinocchioFK) -> None:
    q = sample_q(fig3, N, 2)
    q[:, 4:] = 0.0  # ball at zero: both elbows usually inside the limits
    targets = fig3_pin(q)
    left = fig3.ik(targets, strategy="left")
    right = fig3.ik(targets, strategy="right")
    both = left.success & right.success
    assert both.mean() > 0.5
    assert np.all(_elbow_side(fig3, left.q[both]) > 0)
    assert np.all(_elbow_side(fig3, right.q[both]) < 0)
    # every target is reached by one of them, and q0 picks the generating elbow
    assert np.all(left.success | right.success)
    near = fig3.ik(targets, q0=q)
    assert np.all(near.success) and np.all(wrapped(near.q, q, fig3) < 1e-9)


def test_ik_all_recovers_the_generating_q(fig3: r3kin.Robot, fig3_pin: PinocchioFK) -> None:
    q = sample_q(fig3, 30, 3)
    targets = fig3_pin(q)
    for qi, t in zip(q, targets):
        sols = fig3.ik_all(t)
        good = [s for s in sols if s.success]
        assert good and min(wrapped(s.q, qi, fig3) for s in good) < 1e-9
        labels = {s.info["silhouette"].split("/")[0] for s in sols}
        assert labels <= {"left", "right"}


def test_position_yaw_mode_holds_the_ball(fig3: r3kin.Robot) -> None:
    q = sample_q(fig3, N, 4)
    q[:, 4:] = 0.0
    targets = fig3.fk(q)
    tilted = targets.copy()  # the tilt is ignored in position+yaw: only the heading counts
    c, s = np.cos(0.3), np.sin(0.3)
    tilted[:, :3, :3] = targets[:, :3, :3] @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    res = fig3.ik(targets, mode="position+yaw", q0=q)
    assert np.all(res.success) and np.all(np.abs(res.q[:, 4:]) == 0.0)
    res = fig3.ik(targets, mode="position")
    assert np.all(res.position_error[res.success] <= 1e-9)


def test_unreachable_targets_fail_cleanly(fig3: r3kin.Robot) -> None:
    pose = fig3.fk(fig3.zero())
    far = pose.copy()
    far[:3, 3] = [2.0, 0.5, 0.0]
    near = pose.copy()
    near[:3, 3] = [0.02, 0.0, 0.0]  # inside the arms' inner circle (|0.5 - 0.4| m)
    for target, word in ((far, "out of reach"), (near, "out of reach")):
        res = fig3.ik(target)
        assert not res.success and word in res.reason
        assert np.all(np.isfinite(res.q)) and res.position_error > 0.01


def general_scara() -> r3kin.Robot:
    """A 4-axis SCARA with the stroke in the base column (not Fig. 3's layout)."""
    rows = (
        Row.telescope((0, 0, 1), 300.0, "Z", limits=(0.0, 200.0)),
        Row.rotary((0, 0, 1), 50.0, "J1", limits=(-160.0, 160.0)),
        Row.fixed((1, 0, 0), 350.0),
        Row.rotary((0, 0, 1), 40.0, "J2", limits=(-145.0, 145.0)),
        Row.fixed((0.6, 0.8, 0), 300.0),
        Row.rotary((0, 0, -1), 120.0, "J4", limits=(-360.0, 360.0)),
        Row.fixed((1, 0, 0), 30.0),
    )
    return r3kin.Robot(NvoTable(rows=rows, units=Units("mm", "deg"), base=(100.0, -50.0, 0.0),
                                name="scara-4"))


def test_a_general_scara_table() -> None:
    rob = general_scara()
    assert scara.structure(rob) is not None
    q = sample_q(rob, N, 5)
    targets = rob.fk(q)
    res = rob.ik(targets, mode="position+yaw", q0=q)
    assert np.all(res.success) and np.all(wrapped(res.q, q, rob) < 1e-9)
    res = rob.ik(targets)  # full pose: only yaw rotations exist, so it is reachable
    assert np.all(res.success)


@pytest.mark.parametrize("mode", ["pose", "position+yaw", "position"])
def test_one_target_equals_its_row_of_a_1000_row_batch(fig3: r3kin.Robot, mode: str) -> None:
    """The compiled kernel loops over the batch: N = 1 gives exactly row i of N = 1000."""
    for rob in (fig3, general_scara()):
        q = sample_q(rob, 1000, 6)
        targets = rob.fk(q)
        for q0 in (None, q):
            for elbow in (None, "left", "right"):
                batch = scara.run(rob, targets, q0, mode=mode, elbow=elbow)
                for i in range(0, 1000, 97):
                    one = scara.run(rob, targets[i:i + 1], None if q0 is None else q0[i:i + 1],
                                    mode=mode, elbow=elbow)
                    np.testing.assert_array_equal(one.q[0], batch.q[i])
                    assert one.reason[0] == batch.reason[i]
                    assert one.info["silhouette"][0] == batch.info["silhouette"][i]
