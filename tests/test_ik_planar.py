"""Parallel-plane snapping (paper, "Inverse Parallel Plane Kinematics" to "Iterative
Snapping"): the Fig. 2 arm and its variants, UR-type arms.

Targets come from Pinocchio FK of the exported URDF (``Robot.to_urdf``) and answers are
measured by it; silhouettes are checked on the kink points in the arm plane, not on the pose.
"""

from __future__ import annotations

import numpy as np
import pytest
from pin_reference import PinocchioFK, sample_q
from test_ik_scara import wrapped

import r3kin
from r3kin.ik.strategies import planar
from r3kin.rotation import rotation_distance

N = 100
FIG2_STRATEGIES = ("convex", "concave", "zigzag-a", "zigzag-b", "parallel", "telescope",
                   "semi-automatic")
UR = [name for name in ("ur3", "ur5", "ur10") if name in r3kin.robots()] if hasattr(
    r3kin, "robots") else []


@pytest.fixture(scope="module")
def fig2() -> r3kin.Robot:
    return r3kin.load("brodtmann-fig2")


@pytest.fixture(scope="module")
def fig2_pin(fig2: r3kin.Robot, tmp_path_factory: pytest.TempPathFactory) -> PinocchioFK:
    return PinocchioFK.of_export(fig2, tmp_path_factory.mktemp("urdf"))


def fig2_q(rob: r3kin.Robot, n: int, seed: int) -> np.ndarray:
    """Random q within the limits with the held wrist pitch J/K at 0 (the strategies'
    workspace without q0)."""
    q = sample_q(rob, n, seed)
    q[:, 5] = 0.0
    return q


def check_reached(pin: PinocchioFK, q: np.ndarray, targets: np.ndarray, tol: float = 1e-9) -> None:
    reached = pin(q)
    perr = np.linalg.norm(reached[:, :3, 3] - targets[:, :3, 3], axis=1)
    rerr = rotation_distance(reached[:, :3, :3], targets[:, :3, :3])
    assert perr.max() <= tol, perr.max()
    assert rerr.max() <= tol, rerr.max()


def arm_plane(rob: r3kin.Robot, q: np.ndarray, idx: tuple[int, ...]) -> tuple[np.ndarray, ...]:
    """In-plane (x outward, z up) coordinates of kink points ``idx`` after rotating the arm
    to zero about z (yaw = first joint, about +z through A), plus the front sign."""
    pts = rob.points(q)
    yaw = q[:, 0]
    rel = pts - pts[:, :1]
    x = np.cos(yaw)[:, None] * rel[..., 0] + np.sin(yaw)[:, None] * rel[..., 1]
    plane = np.stack([x, rel[..., 2]], axis=-1)
    return tuple(plane[:, i] for i in idx)


def sides(rob: r3kin.Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Side of D and of G w.r.t. the line C -> H (world-up side positive) for the Fig. 2
    arm: C, D, F (= G in plane), H, W = K."""
    c, d, g, h, w = arm_plane(rob, q, (2, 3, 5, 7, 10))
    line = h - c
    nrm = np.stack([-line[:, 1], line[:, 0]], axis=1) * np.sign(w[:, :1])
    return np.sign(np.sum((d - c) * nrm, axis=1)), np.sign(np.sum((g - c) * nrm, axis=1))


def test_structure_is_read_from_the_table(fig2: r3kin.Robot) -> None:
    st = planar.structure(fig2)
    assert st is not None and st.n_catch == 3
    assert list(st.par_joints) == [1, 2, 3, 4, 5] and list(st.held) == [5]
    np.testing.assert_allclose(np.linalg.norm(st.links, axis=1), [0.5, 0.5, 0.75, 0.5, 0.0])
    assert st.lateral == pytest.approx(0.1)
    for name in ("brodtmann-fig1b-footpoint", "brodtmann-fig2-gantry"):
        assert planar.structure(r3kin.load(name)) is not None
    assert fig2.ik(fig2.fk(fig2_q(fig2, 1, 0)[0])).strategy == "parallel-plane"


@pytest.mark.parametrize("strategy,expect", [("convex", (1, 1)), ("concave", (-1, -1)),
                                             ("zigzag-a", (1, -1)), ("zigzag-b", (-1, 1))])
def test_three_arm_silhouettes(fig2: r3kin.Robot, fig2_pin: PinocchioFK, strategy: str,
                               expect: tuple[int, int]) -> None:
    q = fig2_q(fig2, 3 * N, 10)
    targets = fig2_pin(q)
    if strategy.startswith("zigzag"):  # zigzag workspace: |C H'| >= C/D + G/H - E/F
        c, h = arm_plane(fig2, q, (2, 7))
        keep = np.linalg.norm(h - c, axis=1) >= 0.75 + 1e-6
        targets, q = targets[keep][:N], q[keep][:N]
    else:
        targets, q = targets[:N], q[:N]
    res = fig2.ik(targets, strategy=strategy)
    assert np.all(res.success), [r for r, ok in zip(res.reason, res.success) if not ok][:3]
    check_reached(fig2_pin, res.q, targets)
    sd, sg = sides(fig2, res.q)
    assert np.all(sd == expect[0]) and np.all(sg == expect[1])
    assert np.all(res.q[:, 5] == 0.0)  # the redundancy: J/K held at q0 (mechanical zero)
    assert {s.split("/")[1] for s in res.info["silhouette"]} == {strategy}


def test_convex_middle_arm_is_above_the_target_point(fig2: r3kin.Robot) -> None:
    # H' level with C, reaching outward: "above the line C -> H'" is above the target point
    q0 = fig2.to_si([0, 60, -90, 100, -70, 0, 0, 30])
    c, h = arm_plane(fig2, q0[None], (2, 7))
    target = fig2.fk(q0)
    target[2, 3] += float(c[0, 1] - h[0, 1])  # lift the TCP until H' is level with C
    for strategy, above in (("convex", True), ("concave", False)):
        res = fig2.ik(target, strategy=strategy, q0=q0)
        assert res.success
        c, d, g, h = arm_plane(fig2, res.q[None], (2, 3, 5, 7))
        assert abs(h[0, 1] - c[0, 1]) < 1e-9
        assert ((0.5 * (d + g))[0, 1] > h[0, 1]) == above


def in_plane(rob: r3kin.Robot, q: np.ndarray, a: int, b: int) -> np.ndarray:
    pa, pb = arm_plane(rob, q, (a, b))
    return pb - pa


def same_branches(rob: r3kin.Robot, res: r3kin.ik.IKResult, q0: np.ndarray,
                  strategy: str) -> np.ndarray:
    """Rows solved on q0's own front/back and wrist branch (a target may force another)."""
    own = rob.ik(rob.fk(q0), strategy=strategy, q0=q0).info["silhouette"]
    return res.success & np.array([a.split("/")[0::2] == b.split("/")[0::2]
                                   for a, b in zip(res.info["silhouette"], own)])


def test_parallel_keeps_the_end_effector_parallel(fig2: r3kin.Robot, fig2_pin: PinocchioFK) -> None:
    q0 = fig2_q(fig2, N, 11)
    q0[:, 5] = np.radians(20.0)
    targets = fig2.fk(q0)
    yaw = q0[:, 0]
    # a translation in the arm plane (outward and up): the yaw stays, so does the orientation
    # in the plane, and G/H and I/J must keep their directions in the CCR
    targets[:, :3, 3] += 0.05 * np.stack([np.cos(yaw), np.sin(yaw), 0 * yaw], axis=1)
    targets[:, 2, 3] += 0.04
    res = fig2.ik(targets, strategy="parallel", q0=q0)
    ok = same_branches(fig2, res, q0, "parallel")
    assert ok.mean() > 0.7
    check_reached(fig2_pin, res.q[res.success], targets[res.success])
    p_new, p_old = fig2.points(res.q[ok]), fig2.points(q0[ok])
    for a, b in ((6, 7), (8, 9)):
        np.testing.assert_allclose(p_new[:, b] - p_new[:, a], p_old[:, b] - p_old[:, a],
                                   atol=1e-9)
    assert np.all(res.q[res.success, 5] == q0[res.success, 5])
    # any translation (the yaw turns): G/H keeps its direction in the arm plane
    targets = fig2.fk(q0)
    targets[:, :3, 3] += np.array([0.05, -0.03, 0.04])
    res = fig2.ik(targets, strategy="parallel", q0=q0)
    ok = same_branches(fig2, res, q0, "parallel")
    assert ok.mean() > 0.7
    np.testing.assert_allclose(in_plane(fig2, res.q[ok], 6, 7), in_plane(fig2, q0[ok], 6, 7),
                               atol=1e-9)


def test_telescope_moves_h_along_g_h(fig2: r3kin.Robot, fig2_pin: PinocchioFK) -> None:
    q0 = fig2_q(fig2, N, 12)
    pts = fig2.points(q0)
    gh = (pts[:, 7] - pts[:, 6]) / 0.75
    targets = fig2.fk(q0)
    targets[:, :3, 3] += 0.04 * gh  # the TCP (and H) moves along G/H
    res = fig2.ik(targets, strategy="telescope", q0=q0)
    ok = same_branches(fig2, res, q0, "telescope")
    assert ok.mean() > 0.7
    check_reached(fig2_pin, res.q[res.success], targets[res.success])
    new = fig2.points(res.q[ok])
    np.testing.assert_allclose(new[:, 7] - new[:, 6], pts[ok, 7] - pts[ok, 6], atol=1e-9)
    np.testing.assert_allclose(new[:, 7] - pts[ok, 7], 0.04 * gh[ok], atol=1e-9)


def test_telescope_follows_a_free_motion_direction(fig2: r3kin.Robot) -> None:
    q0 = fig2.to_si([0, 40, -80, 60, -20, 0, 0, 30])
    target = fig2.fk(q0)
    target[:3, 3] += [0.06, 0.0, -0.08]  # in the arm plane, not along q0's G/H
    res = fig2.ik(target, strategy="telescope", q0=q0)
    assert res.success
    old, new = fig2.points(q0), fig2.points(res.q)
    move = new[7] - old[7]
    gh = new[7] - new[6]
    assert np.linalg.norm(np.cross(move, gh)) <= 1e-9 * np.linalg.norm(move) * 0.75 + 1e-12


def hand_posed(rob: r3kin.Robot, n: int, seed: int, deg: float) -> tuple[np.ndarray, ...]:
    """Random q and a hand pose q0 within ``deg`` of it, on the same side of every singular
    value (pairs where the noise crosses one are dropped: there the right answer is a
    refusal, tested separately)."""
    st = planar.structure(rob)
    assert st is not None
    q = sample_q(rob, n, seed)
    q0 = np.clip(q + np.radians(np.random.default_rng(seed).uniform(-deg, deg, q.shape)),
                 rob.limits[:, 0], rob.limits[:, 1])
    s_q = planar.signature(st, rob.chain.joint_values(q))
    s_0 = planar.signature(st, rob.chain.joint_values(q0))
    keep = np.all(s_q == s_0, axis=1) & np.all(s_0 != 0, axis=1)
    return q[keep][:N], q0[keep][:N]


def test_semi_automatic_refuses_a_branch_change(fig2: r3kin.Robot) -> None:
    q = fig2.to_si([10, 30, -40, 50, -30, 0, 40, 30])
    q0 = q.copy()
    q0[2] = -q[2]  # the hand pose bends D/E the other way
    res = fig2.ik(fig2.fk(q), strategy="semi-automatic", q0=q0)
    if res.success:  # reached on q0's side: then every sign must be q0's
        st = planar.structure(fig2)
        assert st is not None
        s_new = planar.signature(st, fig2.chain.joint_values(res.q[None]))
        s_old = planar.signature(st, fig2.chain.joint_values(q0[None]))
        assert np.all((s_old == 0) | (s_new == s_old))
    else:
        assert "silhouette" in res.reason or "reach" in res.reason


def test_semi_automatic_keeps_the_hand_posed_silhouette(fig2: r3kin.Robot,
                                                        fig2_pin: PinocchioFK) -> None:
    q, q0 = hand_posed(fig2, 3 * N, 13, 4.0)
    q0[:, 5] = q[:, 5]  # the held wrist pitch as the target was made (else H' differs)
    targets = fig2_pin(q)
    res = fig2.ik(targets, strategy="semi-automatic", q0=q0)
    assert res.success.mean() >= 0.97, [r for r, o in zip(res.reason, res.success) if not o]
    ok = res.success
    check_reached(fig2_pin, res.q[ok], targets[ok])
    st = planar.structure(fig2)
    assert st is not None
    s_new = planar.signature(st, fig2.chain.joint_values(res.q[ok]))
    s_old = planar.signature(st, fig2.chain.joint_values(q0[ok]))
    assert np.all((s_old == 0) | (s_new == s_old))
    assert np.all(res.q[ok, 5] == q0[ok, 5])  # J/K stays where the hand put it


def test_variants_footpoint_and_gantry() -> None:
    foot = r3kin.load("brodtmann-fig1b-footpoint")
    q = sample_q(foot, N, 14)
    q[:, 5] = 0.0  # K/L: the held wrist pitch of this table
    res = foot.ik(foot.fk(q), strategy="convex")
    assert np.all(res.success)
    gantry = r3kin.load("brodtmann-fig2-gantry")
    q = sample_q(gantry, N, 15)
    res = gantry.ik(gantry.fk(q), strategy="concave", q0=q)
    assert np.all(res.success)
    assert np.array_equal(res.q[:, :3], q[:, :3]) and np.array_equal(res.q[:, 8], q[:, 8])


def test_ik_all_fig2_lists_every_silhouette(fig2: r3kin.Robot) -> None:
    q0 = fig2.to_si([20, 40, -70, 60, -30, 0, 40, 30])
    sols = fig2.ik_all(fig2.fk(q0))
    labels = {s.info["silhouette"] for s in sols if s.success}
    shapes = {lab.split("/")[1] for lab in labels}
    assert shapes == {"convex", "concave", "zigzag-a", "zigzag-b"}
    assert all(s.position_error <= 1e-9 for s in sols if s.success)


def test_unreachable_targets_fail_cleanly(fig2: r3kin.Robot) -> None:
    far = np.eye(4)
    far[:3, 3] = [3.0, 1.0, 1.0]
    column = np.eye(4)
    column[:3, 3] = [0.02, 0.01, 1.0]  # wrist point 2 cm from the yaw axis; offset is 10 cm
    for target, word in ((far, "out of reach"), (column, "base column")):
        for strategy in FIG2_STRATEGIES:
            res = fig2.ik(target, strategy=strategy, q0=fig2.to_si([0, 30, -60, 40, 0, 0, 0, 0]))
            assert not res.success and word in res.reason, (strategy, res.reason)
            assert np.all(np.isfinite(res.q))


@pytest.mark.parametrize("name", UR)
def test_ur_all_branches(name: str, tmp_path_factory: pytest.TempPathFactory) -> None:
    rob = r3kin.load(name)
    st = planar.structure(rob)
    assert st is not None and st.n_catch == 2
    pin = PinocchioFK.of_export(rob, tmp_path_factory.mktemp(name))
    q = np.random.default_rng(16).uniform(-np.pi, np.pi, (N, rob.dof))
    targets = pin(q)
    up = rob.ik(targets, strategy="convex")
    down = rob.ik(targets, strategy="concave")
    assert np.mean(up.success | down.success) >= 0.999
    check_reached(pin, up.q[up.success], targets[up.success])
    assert all("elbow-up" in s for s in up.info["silhouette"])
    assert all("elbow-down" in s for s in down.info["silhouette"])
    recovered = 0
    for qi, t in zip(q, targets):
        sols = [s for s in rob.ik_all(t, strategy="convex") if s.success]
        recovered += int(bool(sols) and min(wrapped(s.q, qi, rob) for s in sols) < 1e-8)
    assert recovered >= 0.999 * N
    q, q0 = hand_posed(rob, 3 * N, 17, 2.0)
    semi = rob.ik(pin(q), strategy="semi-automatic", q0=q0)
    assert np.all(semi.success) and np.all(wrapped(semi.q, q, rob) < 1e-8)


@pytest.mark.parametrize("name", ["brodtmann-fig2", "brodtmann-fig2-gantry",
                                  "brodtmann-fig1b-footpoint", *UR])
def test_one_target_equals_its_row_of_a_1000_row_batch(name: str) -> None:
    """The compiled snap loops over the batch: N = 1 gives exactly row i of N = 1000
    (every strategy, with and without q0; semi-automatic from a hand-perturbed q0)."""
    rob = r3kin.load(name)
    st = planar.structure(rob)
    assert st is not None
    q = sample_q(rob, 1000, 18)
    targets = rob.fk(q)
    hand = q + np.radians(np.random.default_rng(3).uniform(-3, 3, q.shape))
    names = ["convex", "concave", "semi-automatic"] + (
        ["zigzag-a", "zigzag-b", "parallel", "telescope"] if st.n_catch == 3 else [])
    for strategy in names:
        for q0 in ((hand,) if strategy == "semi-automatic" else (None, q)):
            batch = planar.run(rob, targets, q0, strategy)
            for i in range(0, 1000, 111):
                one = planar.run(rob, targets[i:i + 1], None if q0 is None else q0[i:i + 1],
                                 strategy)
                np.testing.assert_array_equal(one.q[0], batch.q[i])
                assert one.reason[0] == batch.reason[i]
                assert one.info["silhouette"][0] == batch.info["silhouette"][i]
    auto = r3kin.ik.STRATEGIES["parallel-plane"]
    for q0 in (None, q):
        batch = auto.batch(rob, targets, q0)
        for i in range(0, 1000, 111):
            one = auto.solve(rob, targets[i], None if q0 is None else q0[i])
            np.testing.assert_array_equal(one.q, batch.q[i])
            assert one.info["silhouette"] == batch.info["silhouette"][i]


@pytest.mark.parametrize("name", [n for n in ("z1", "ur5") if n in r3kin.robots()])
def test_auto_falls_back_to_the_next_silhouette_inside_the_limits(name: str) -> None:
    rob = r3kin.load(name)
    q = sample_q(rob, N, 19)
    targets = rob.fk(q)
    res = rob.ik(targets)  # auto: parallel-plane (convex, then concave, ...)
    assert res.strategy == "parallel-plane"
    assert np.all(res.success), [r for r, o in zip(res.reason, res.success) if not o][:3]
    for i in range(0, N, 10):
        one = rob.ik(targets[i])
        assert one.success and one.info["silhouette"] == res.info["silhouette"][i]
    near = rob.ik(targets, q0=q)
    assert np.all(near.success) and np.all(wrapped(near.q, q, rob) < 1e-8)
