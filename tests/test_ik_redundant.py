"""Closed-form IK of 7-axis arms with one end joint held (issue 6, r3kin.ik.strategies.redundant):
detection from the NVO geometry, every redundancy mode, ik_all's self-motion samples and
paths, each answer checked by Pinocchio FK of the source URDF."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from pin_reference import PinocchioFK, pose_errors, robot, sample_q
from redundant_arms import iiwa14
from strategies import unit_vectors

from r3kin import NvoTable, Robot, Row
from r3kin.ik import seed_library
from r3kin.ik.path import line
from r3kin.ik.strategies import redundant
from r3kin.kernels import seeds, threads

TOL = dict(position_tol=1e-12, orientation_tol=1e-12)
ARMS = ("panda", "xarm7")


def _wrapped(d: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * d)))


def _targets(name: str, n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, PinocchioFK]:
    rob = robot(name)
    pin = PinocchioFK(rob)
    qg = sample_q(rob, n, seed)
    return qg, pin(qg), pin


def _check_by_pinocchio(pin: PinocchioFK, q: np.ndarray, targets: np.ndarray,
                        ok: np.ndarray) -> None:
    pe, ae = pose_errors(pin(q[ok]), targets[ok])
    assert pe.max(initial=0.0) <= 1e-12 and ae.max(initial=0.0) <= 1e-12


def test_reduction_detected_from_the_geometry() -> None:
    panda = redundant.reduction(robot("panda"))
    assert panda is not None
    # Panda: joint 7 held, the six read backwards; their wrist is Panda's shoulder.
    assert (panda.joint, panda.backwards, panda.kind) == \
        (6, True, "spherical-shoulder")
    assert not panda.approximate
    xarm = redundant.reduction(robot("xarm7"))
    assert xarm is not None and xarm.approximate  # pi/2 written as 1.5708 in its URDF
    # Baxter's shoulder and wrist offsets leave no closed form; 6-axis arms are analytic's.
    assert redundant.reduction(robot("baxter-left-arm")) is None
    assert redundant.reduction(robot("ur5")) is None


@pytest.mark.parametrize("name", ARMS)
def test_closed_form_at_the_generating_value_contains_the_generator(name: str) -> None:
    rob = robot(name)
    red = redundant.reduction(rob)
    assert red is not None
    qg, targets, pin = _targets(name, 60, seed=3)
    q, conv, _ = redundant.candidates(rob, targets, qg[:, red.joint, None], qg, **TOL)
    d = np.max(_wrapped(q - qg[:, None, None, :]), axis=-1)[:, 0]  # (N, 8)
    hit = np.argmin(np.where(conv[:, 0], d, np.inf), axis=1)
    assert np.all(d[np.arange(60), hit] < 1e-6)
    sols = q[np.arange(60), 0, hit]
    assert np.all(sols[:, red.joint] == qg[:, red.joint])  # held exactly
    _check_by_pinocchio(pin, sols, targets, np.ones(60, dtype=bool))


@pytest.mark.parametrize("name", ARMS)
def test_hold_solves_every_target_within_limits(name: str) -> None:
    rob = robot(name)
    _, targets, pin = _targets(name, 150, seed=11)
    res = rob.ik(targets, strategy="redundant", **TOL)
    assert np.all(res.success) and np.all(res.within_limits)
    assert np.all(rob.within_limits(res.q))
    _check_by_pinocchio(pin, res.q, targets, res.success)
    assert all(s for s in res.info["silhouette"])


@pytest.mark.parametrize("name", [*ARMS, "iiwa14"])
def test_single_compiled_path_equals_the_batch(name: str) -> None:
    rob = iiwa14() if name == "iiwa14" else robot(name)
    n = 2 * threads.MIN_ROWS  # the batch runs in pieces on threads (threads.split)
    targets = rob.fk(sample_q(rob, n, seed=5))
    q0 = sample_q(rob, n, seed=6)
    for start in (None, q0):
        batch = redundant.solve_batch(rob, targets, start, **TOL)
        for i in range(0, n, 8):
            one = redundant.solve_one(rob, targets[i], None if start is None else start[i],
                                      **TOL)
            assert one.info["silhouette"] == batch.info["silhouette"][i]
            np.testing.assert_array_equal(one.q, batch.q[i])  # the same loop, bit for bit


@pytest.mark.parametrize("name", [*ARMS, "iiwa14"])
def test_nearest_seeds_equal_the_exhaustive_search(name: str) -> None:
    """The hold's seeds (numeric's compiled library search) are the library poses nearest
    each target by a full numpy scan, for reachable targets and targets beyond reach."""
    rob = iiwa14() if name == "iiwa14" else robot(name)
    lib = seed_library.library(rob, seed_library.LIBRARY_SIZE)
    rng = np.random.default_rng(4)
    targets = np.concatenate([rob.fk(sample_q(rob, 150, seed=8)),  # reachable poses
                              rob.fk(sample_q(rob, 50, seed=9)) + np.pad(  # and beyond
                                  rng.normal(0.0, 0.5, (50, 3, 1)), ((0, 0), (0, 1), (3, 0)))])
    best, out = np.empty(4), np.empty(4, dtype=np.int64)
    for t in targets:
        seeds.nearest(lib.flat, np.ascontiguousarray(t), 4, out, best)
        f = np.concatenate([t[:3, 3], lib.scale * t[:3, :3].ravel()])
        d2 = np.sum((lib.feat - f) ** 2, axis=1)  # every library pose's distance
        np.testing.assert_allclose(d2[out], np.sort(d2)[:4], rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", [*ARMS, "iiwa14"])
def test_closed_form_skips_only_branches_outside_the_limits(name: str) -> None:
    rob = iiwa14() if name == "iiwa14" else robot(name)
    red = redundant.reduction(rob)
    assert red is not None
    qg = sample_q(rob, 200, seed=12)
    targets = rob.fk(qg)
    held = qg[:, red.joint] + np.random.default_rng(1).normal(0.0, 0.5, 200)
    full, ok = redundant.closed_form(rob, targets, held)  # every branch
    q, kept = redundant.closed_form(rob, targets, held, within=True)
    free = [k for k in range(7) if k != red.joint]
    lo, hi = rob.limits[free, 0] - 1e-3, rob.limits[free, 1] + 1e-3
    same = np.all((q == full) | (np.isnan(q) & np.isnan(full)), axis=2) & (kept == ok)
    skipped = np.all(np.isnan(q[..., free]), axis=2) & ~kept
    assert np.all(same | skipped) and skipped.any() and same.any()
    # a skipped branch has a joint no turn of which is within the limits (+ the slack)
    d = full[skipped][:, free]
    turn = d + 2 * np.pi * np.ceil((lo - d) / (2 * np.pi))  # each joint's first turn >= lo
    assert np.all(np.any(turn > hi, axis=1) | ~ok[skipped])


def test_q0_at_the_generator_is_returned_by_hold_and_nearest() -> None:
    rob = robot("panda")
    qg, targets, pin = _targets("panda", 30, seed=7)
    hold = rob.ik(targets, q0=qg, strategy="redundant", **TOL)
    assert np.all(hold.success)
    assert np.max(np.abs(hold.q - qg)) < 1e-9
    near = rob.ik(targets, q0=qg + 0.05, strategy="redundant", redundancy="nearest", **TOL)
    assert np.all(near.success)
    _check_by_pinocchio(pin, near.q, targets, near.success)
    # Nearer q0 than holding q0's joint 7 (the minimum over the self-motion, on a grid).
    hold2 = rob.ik(targets, q0=qg + 0.05, strategy="redundant", **TOL)
    dn = np.linalg.norm(near.q - (qg + 0.05), axis=1)
    dh = np.linalg.norm(hold2.q - (qg + 0.05), axis=1)
    assert np.all(dn <= dh + 1e-3)


@pytest.mark.parametrize("name", ARMS)
def test_ratio_of_angular_velocities_holds(name: str) -> None:
    rob = robot(name)
    red = redundant.reduction(rob)
    assert red is not None
    qg, targets, pin = _targets(name, 30, seed=9)
    q0 = qg + 0.1
    res = rob.ik(targets, q0=q0, strategy="redundant", redundancy="ratio", ratio=0.5, **TOL)
    ok = res.success
    assert ok.mean() >= 0.5
    moved_held = res.q[ok, red.joint] - q0[ok, red.joint]
    moved_other = res.q[ok, red.other] - q0[ok, red.other]
    assert np.max(np.abs(moved_held - 0.5 * moved_other)) < 1e-9
    _check_by_pinocchio(pin, res.q, targets, ok)
    assert all("ratio" in r for r in np.asarray(res.reason)[~ok])


def test_fixed_value_of_the_held_joint_is_exact_or_reported() -> None:
    rob = robot("xarm7")
    _, targets, pin = _targets("xarm7", 40, seed=13)
    res = rob.ik(targets, strategy="redundant", fixed={"joint7": 0.3}, **TOL)
    assert np.all(res.q[res.success, 6] == 0.3)
    assert 0 < res.success.sum() < 40  # some targets cannot be reached with joint 7 at 0.3
    assert all("joint7 held at 0.3" in r for r in np.asarray(res.reason)[~res.success])
    _check_by_pinocchio(pin, res.q, targets, res.success)


@pytest.mark.parametrize("name", ARMS)
def test_ik_all_samples_the_self_motion(name: str) -> None:
    rob = robot(name)
    red = redundant.reduction(rob)
    assert red is not None
    qg, targets, pin = _targets(name, 3, seed=17)
    for i in range(3):
        sols = rob.ik_all(targets[i], q0=qg[i], strategy="redundant", **TOL)
        qs = np.array([s.q for s in sols])
        assert np.min(np.max(_wrapped(qs - qg[i]), axis=1)) < 1e-9  # q0's value included
        held = {s.info["held"][1] for s in sols}
        assert len(held) >= 10  # many samples of the self-motion, 5 degrees apart
        pe, ae = pose_errors(pin(qs), np.broadcast_to(targets[i], (len(qs), 4, 4)))
        assert pe.max() <= 1e-12 and ae.max() <= 1e-12
        assert all(s.info["silhouette"] in red.labels for s in sols)


def test_path_keeps_the_held_joint_and_moves_continuously() -> None:
    rob = robot("panda")
    q0 = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])
    start = rob.fk(q0)
    end = start.copy()
    end[:3, 3] += (0.1, -0.15, 0.05)
    motion = rob.follow(line(start, end, 200), q0=q0, strategy="redundant", **TOL)
    assert np.all(motion.success)
    assert np.max(np.abs(motion.q[:, 6] - q0[6])) < 1e-12  # held (the prediction's value)
    assert np.max(np.abs(np.diff(motion.q, axis=0))) < 0.02
    assert motion.deviation.max() < 1e-12


def test_unreachable_target_fails_with_a_reason_in_bounded_time() -> None:
    rob = robot("panda")
    far = np.eye(4)
    far[:3, 3] = (3.0, 0.0, 0.5)
    res = rob.ik(far, strategy="redundant", timeout=0.5)
    assert not res.success and res.reason
    assert np.all(np.isfinite(res.q))
    stretched = rob.fk(np.array([0.0, 0.0, 0.0, -0.07, 0.0, math.pi / 2, 0.0]))
    res = rob.ik(stretched, strategy="redundant", **TOL)  # near the elbow limit
    assert np.all(np.isfinite(res.q))


def test_path_with_a_ratio_keeps_the_ratio_along_the_whole_path() -> None:
    # The paper: keeping the start positions and the ratio of angular velocities while the
    # target moves gives a continuously moving silhouette.
    rob = robot("panda")
    q0 = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])
    start = rob.fk(q0)
    end = start.copy()
    end[:3, 3] += (-0.12, 0.1, 0.08)
    motion = rob.follow(line(start, end, 150), q0=q0, strategy="redundant",
                        redundancy="ratio", ratio=-0.7, **TOL)
    assert np.all(motion.success)
    moved = motion.q - q0
    assert np.max(np.abs(moved[:, 6] - (-0.7) * moved[:, 0])) < 1e-9
    assert np.max(np.abs(moved[:, 0])) > 0.05  # joint 1 did move, so the ratio mattered
    assert np.max(np.abs(np.diff(motion.q, axis=0))) < 0.02


@pytest.mark.parametrize("q", [
    [0.0, 0.0, 0.0, -0.07, 0.0, 0.0, 0.0],  # wrist axes 5 and 7 aligned, elbow at its limit
    [0.3, 0.5, -0.2, -1.5, 0.4, 0.0, -0.3],  # aligned wrist
])
def test_singular_targets_are_solved_or_reported(q: list[float]) -> None:
    rob = robot("panda")
    pin = PinocchioFK(rob)
    target = pin(np.array(q))[0]
    res = rob.ik(target, strategy="redundant", **TOL)
    assert np.all(np.isfinite(res.q))
    if res.success:
        pe, ae = pose_errors(pin(res.q)[0], target)
        assert pe <= 1e-12 and ae <= 1e-12
    else:
        assert res.reason


def test_batched_ik_all_equals_single_and_is_exact() -> None:
    rob = robot("panda")
    _, targets, pin = _targets("panda", 6, seed=21)
    sols = rob.ik_all(targets, strategy="redundant", **TOL)
    assert sols.q.shape[1] == len(sols.labels) == 8 * redundant.grid(rob).size
    for i in range(6):
        single = rob.ik_all(targets[i], strategy="redundant", **TOL)
        assert sols.count[i] == len(single)
        qs = sols.q[i, sols.valid[i]]
        assert {s.info["silhouette"] for s in single} == \
            {lab.split(" panda_joint7")[0] for lab, v in zip(sols.labels, sols.valid[i]) if v}
        np.testing.assert_allclose(np.sort(qs, axis=0), np.sort([s.q for s in single], axis=0),
                                   atol=1e-9)
        pe, ae = pose_errors(pin(qs), np.broadcast_to(targets[i], (len(qs), 4, 4)))
        assert pe.max() <= 1e-12 and ae.max() <= 1e-12
    assert np.array_equal(sols.success, sols.valid & sols.within_limits)


@st.composite
def _panda_like(draw: st.DrawFn) -> Robot:
    """Random 7-axis tables with Panda's layout and nothing else of it: axes 1-3 through one
    point, axes 5 and 6 meeting, random directions, lengths and offsets."""
    u = [np.array(draw(unit_vectors(axis_aligned_bias=False))) for _ in range(7)]
    for a, b in ((0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 6)):
        assume(np.linalg.norm(np.cross(u[a], u[b])) > 0.3)  # no (near-)parallel neighbours
    d = [tuple(draw(unit_vectors(axis_aligned_bias=False))) for _ in range(3)]
    lengths = [draw(st.floats(0.1, 0.5)) for _ in range(5)]
    lim = dict(limits=(-2.9, 2.9))
    rows = (Row.rotary(tuple(u[0]), 0.0, "j1", **lim), Row.rotary(tuple(u[1]), 0.0, "j2", **lim),
            Row.rotary(tuple(u[2]), lengths[0], "j3", **lim), Row.fixed(d[0], lengths[1]),
            Row.rotary(tuple(u[3]), 0.0, "j4", **lim), Row.fixed(d[1], lengths[2]),
            Row.rotary(tuple(u[4]), lengths[3], "j5", **lim),
            Row.rotary(tuple(u[5]), 0.0, "j6", **lim), Row.fixed(d[2], lengths[4]),
            Row.rotary(tuple(u[6]), 0.05, "j7", **lim))
    return Robot(NvoTable(rows=rows, name="panda-like"))


@settings(max_examples=25, deadline=None)
@given(_panda_like(), st.integers(0, 2**31))
def test_reduction_and_ik_on_random_panda_like_tables(rob: Robot, seed: int) -> None:
    # Detected from the geometry alone, and the generator is the solution nearest itself.
    red = redundant.reduction(rob)
    assert red is not None and not red.approximate
    qg = np.random.default_rng(seed).uniform(-2.9, 2.9, size=(4, 7))
    targets = rob.fk(qg)
    res = rob.ik(targets, q0=qg, strategy="redundant", **TOL)
    assert np.all(res.success)
    assert np.max(np.abs(res.q - qg)) < 1e-8
    free = rob.ik(targets, strategy="redundant", **TOL)  # no q0: seeds, rings, fallback
    assert np.all(free.success), free.reason


# ---------------------------------------------------------------------------------------
# Middle-joint hold (iiwa-type: axes 1, 2 meet, axes 5, 6, 7 meet; joint 3 held)
# ---------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def iiwa(tmp_path_factory: pytest.TempPathFactory) -> tuple[Robot, PinocchioFK]:
    rob = iiwa14()
    return rob, PinocchioFK.of_export(rob, Path(tmp_path_factory.mktemp("iiwa")))


def test_middle_hold_detected_and_contains_the_generator(iiwa: tuple[Robot, PinocchioFK]
                                                         ) -> None:
    rob, pin = iiwa
    red = redundant.reduction(rob)
    assert red is not None and red.middle and not red.approximate
    assert (red.joint, red.kind, red.order) == (2, "spherical-shoulder", (0, 1, 3, 4, 5, 6))
    qg = sample_q(rob, 80, seed=23)
    targets = pin(qg)
    q, conv, _ = redundant.candidates(rob, targets, qg[:, 2, None], qg, **TOL)
    d = np.max(_wrapped(q - qg[:, None, None, :]), axis=-1)[:, 0]  # (N, 8)
    hit = np.argmin(np.where(conv[:, 0], d, np.inf), axis=1)
    assert np.all(d[np.arange(80), hit] < 1e-9)
    sols = q[np.arange(80), 0, hit]
    assert np.all(sols[:, 2] == qg[:, 2])  # held exactly
    _check_by_pinocchio(pin, sols, targets, np.ones(80, dtype=bool))
    _check_by_pinocchio(pin, q[:, 0].reshape(-1, 7), np.repeat(targets, 8, axis=0),
                        conv[:, 0].reshape(-1))  # every converged branch, not only the hit


def test_middle_hold_solves_every_target_and_numeric_agrees(iiwa: tuple[Robot, PinocchioFK]
                                                           ) -> None:
    rob, pin = iiwa
    qg = sample_q(rob, 60, seed=29)
    targets = pin(qg)
    res = rob.ik(targets, strategy="redundant", **TOL)
    assert np.all(res.success) and np.all(rob.within_limits(res.q))
    assert not any("fallback" in r for r in res.reason)  # the closed form, not numeric
    _check_by_pinocchio(pin, res.q, targets, res.success)
    num = rob.ik(targets, strategy="numeric", **TOL)  # the independent solver
    assert num.success.mean() >= 0.9
    _check_by_pinocchio(pin, num.q, targets, num.success)
    # numeric's answers are on the self-motion: holding joint 3 at numeric's value, the
    # closed form contains numeric's solution.
    ok = num.success
    q, conv, _ = redundant.candidates(rob, targets[ok], num.q[ok, 2, None], num.q[ok], **TOL)
    d = np.max(_wrapped(q[:, 0] - num.q[ok][:, None, :]), axis=-1)
    assert np.all(np.min(np.where(conv[:, 0], d, np.inf), axis=1) < 1e-6)
    near = rob.ik(targets, q0=qg, strategy="redundant", **TOL)
    assert np.max(_wrapped(near.q - qg)) < 1e-9


def test_middle_hold_ik_all_samples_the_self_motion(iiwa: tuple[Robot, PinocchioFK]) -> None:
    rob, pin = iiwa
    qg = sample_q(rob, 4, seed=31)
    targets = pin(qg)
    batch = rob.ik_all(targets, strategy="redundant", **TOL)
    for i in range(4):
        sols = rob.ik_all(targets[i], q0=qg[i], strategy="redundant", **TOL)
        qs = np.array([s.q for s in sols])
        assert np.min(np.max(_wrapped(qs - qg[i]), axis=1)) < 1e-9  # q0's value included
        assert len({s.info["held"][1] for s in sols}) >= 20
        inside = rob.within_limits(qs)
        assert inside.sum() >= 20  # many within the limits
        pe, ae = pose_errors(pin(qs), np.broadcast_to(targets[i], (len(qs), 4, 4)))
        assert pe.max() <= 1e-12 and ae.max() <= 1e-12
        qb = batch.q[i, batch.success[i]]
        assert np.all(rob.within_limits(qb)) and len(qb) >= 20
        pe, ae = pose_errors(pin(qb), np.broadcast_to(targets[i], (len(qb), 4, 4)))
        assert pe.max() <= 1e-12 and ae.max() <= 1e-12


def test_middle_hold_singular_targets_are_solved_once(iiwa: tuple[Robot, PinocchioFK]) -> None:
    rob, pin = iiwa
    for q in ([0.0] * 7,  # fully stretched, wrist aligned: one solution per held value
              [0.3, 0.5, -0.2, -1.5, 0.0, 0.4, -0.3]):  # wrist singular
        target = pin(np.array(q))[0]
        res = rob.ik(target, strategy="redundant", **TOL)
        assert res.success
        pe, ae = pose_errors(pin(res.q)[0], target)
        assert pe <= 1e-12 and ae <= 1e-12
        single = rob.ik_all(target, strategy="redundant", **TOL)
        batch = rob.ik_all(target[None], strategy="redundant", **TOL)
        assert len(single) == batch.count[0]
        qs = np.array([s.q for s in single])
        for held in {s.info["held"][1] for s in single}:
            at = qs[[s.info["held"][1] == held for s in single]]
            dd = np.max(_wrapped(at[:, None] - at[None]), axis=2) + np.eye(len(at))
            assert np.all(dd > 1e-6)  # distinct at each held value


@st.composite
def _iiwa_like(draw: st.DrawFn) -> Robot:
    """Random 7-axis tables with axes 1, 2 meeting and axes 5, 6, 7 meeting (random
    directions and lengths otherwise; axis 3 and 4 anywhere)."""
    u = [np.array(draw(unit_vectors(axis_aligned_bias=False))) for _ in range(7)]
    for a, b in ((0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (5, 6)):
        assume(np.linalg.norm(np.cross(u[a], u[b])) > 0.3)
    d = [tuple(draw(unit_vectors(axis_aligned_bias=False))) for _ in range(2)]
    ln = [draw(st.floats(0.1, 0.5)) for _ in range(5)]
    lim = dict(limits=(-2.9, 2.9))
    rows = (Row.rotary(tuple(u[0]), ln[0], "j1", **lim), Row.rotary(tuple(u[1]), 0.0, "j2", **lim),
            Row.fixed(d[0], ln[1]), Row.rotary(tuple(u[2]), ln[2], "j3", **lim),
            Row.fixed(d[1], ln[3]), Row.rotary(tuple(u[3]), 0.0, "j4", **lim),
            Row.fixed(tuple(u[4]), 0.2), Row.rotary(tuple(u[4]), ln[4], "j5", **lim),
            Row.rotary(tuple(u[5]), 0.0, "j6", **lim), Row.rotary(tuple(u[6]), 0.1, "j7", **lim))
    return Robot(NvoTable(rows=rows, name="iiwa-like"))


@settings(max_examples=15, deadline=None)
@given(_iiwa_like(), st.integers(0, 2**31))
def test_middle_hold_on_random_iiwa_like_tables(rob: Robot, seed: int) -> None:
    red = redundant.reduction(rob)
    assert red is not None and red.middle and not red.approximate
    qg = np.random.default_rng(seed).uniform(-2.9, 2.9, size=(4, 7))
    targets = rob.fk(qg)
    res = rob.ik(targets, q0=qg, strategy="redundant", **TOL)
    assert np.all(res.success)
    assert np.max(np.abs(res.q - qg)) < 1e-8
    free = rob.ik(targets, strategy="redundant", **TOL)
    assert np.all(free.success), free.reason
    pe, ae = pose_errors(rob.fk(free.q), targets)
    assert pe.max() <= 1e-12 and ae.max() <= 1e-12
