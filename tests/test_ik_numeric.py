"""The general numerical IK strategy (issue 6): accuracy by Pinocchio FK, limits, batches,
unreachable and singular targets, redundancy options, continuity."""

from __future__ import annotations

import numpy as np
import pytest
from pin_reference import URDF_ARMS, PinocchioFK, pose_errors, robot, sample_q

import r3kin
from r3kin import NvoTable, Robot, Row
from r3kin.ik import seed_library
from r3kin.ik.strategies import numeric
from r3kin.kinematics import cascade_reference

TOL = dict(position_tol=1e-12, orientation_tol=1e-12)


@pytest.mark.parametrize("name", URDF_ARMS)
def test_random_targets_solved_within_limits_checked_by_pinocchio(name: str) -> None:
    rob = robot(name)
    q = sample_q(rob, 60, seed=7)
    targets = rob.fk(q)
    res = rob.ik(targets, strategy="numeric", **TOL)
    assert res.strategy == "numeric"
    assert res.success.all(), [r for r, ok in zip(res.reason, res.success) if not ok][:3]
    assert rob.within_limits(res.q).all()
    perr, aerr = pose_errors(PinocchioFK(rob)(res.q), targets)
    # r3kin's FK says <= 1e-12; Pinocchio's own FK of the same q agrees to rounding.
    assert perr.max() <= 1e-12 and aerr.max() <= 1e-12, (perr.max(), aerr.max())


def test_batch_equals_single() -> None:
    rob = robot("panda")
    targets = rob.fk(sample_q(rob, 8, seed=3))
    batch = rob.ik(targets, strategy="numeric", **TOL)
    for i in range(len(targets)):
        # One target runs the batch's compiled code: the same answer bit for bit
        # (per-target seeds; the threaded batch changes nothing).
        one = rob.ik(targets[i], strategy="numeric", **TOL)
        assert one.success == batch.success[i]
        np.testing.assert_array_equal(one.q, batch.q[i])


def test_batch_split_over_threads_gives_the_one_thread_answers(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A large batch runs the compiled solve on parts of it in threads
    (``r3kin.kernels.threads.split``): the answers equal the one-thread ones bit for bit
    (uneven pieces over three threads, whatever the machine's
    cores) and reach Pinocchio's FK of
    the targets; with a ``q0`` per target too."""
    import numba

    from r3kin.kernels import threads

    rob = robot("ur5")
    q = sample_q(rob, 67, seed=41)
    targets = rob.fk(q)
    q0 = np.clip(q + 0.05, rob.limits[:, 0], rob.limits[:, 1])
    monkeypatch.setattr(threads, "MIN_ROWS", 10**9)  # one part: the caller's thread
    one = rob.ik(targets, strategy="numeric", **TOL)
    one_q0 = rob.ik(targets, q0=q0, strategy="numeric", **TOL)
    monkeypatch.setattr(threads, "MIN_ROWS", 16)
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 3)
    many = rob.ik(targets, strategy="numeric", **TOL)
    many_q0 = rob.ik(targets, q0=q0, strategy="numeric", **TOL)
    for a, b in ((one, many), (one_q0, many_q0)):
        np.testing.assert_array_equal(a.q, b.q)
        np.testing.assert_array_equal(a.success, b.success)
        np.testing.assert_array_equal(a.iterations, b.iterations)
        assert a.success.all()
    perr, aerr = pose_errors(PinocchioFK(rob)(many.q), targets)
    assert perr.max() <= 1e-12 and aerr.max() <= 1e-12


def test_q0_shapes_and_warm_start_stays_near_q0() -> None:
    rob = robot("xarm7")
    q = sample_q(rob, 10, seed=11)
    targets = rob.fk(q)
    # A warm start close to the generating q returns (nearly) that q: the damped
    # minimal-norm steps of a redundant arm do not wander along the self-motion.
    q0 = np.clip(q + 0.01, rob.limits[:, 0], rob.limits[:, 1])
    res = rob.ik(targets, q0=q0, strategy="numeric", **TOL)
    assert res.success.all()
    assert np.max(np.abs(res.q - q)) < 0.1
    res1 = rob.ik(targets, q0=q0[0], strategy="numeric", **TOL)  # (dof,) for all
    assert res1.success.all()


def test_fixed_joint_holds_its_value() -> None:
    rob = robot("panda")
    q = sample_q(rob, 10, seed=5)
    targets = rob.fk(q)
    res = rob.ik(targets, strategy="numeric", fixed={"panda_joint3": q[0, 2]}, **TOL)
    assert np.all(res.q[:, 2] == q[0, 2])
    assert res.success[0]  # target 0 was generated with exactly this value
    with pytest.raises(ValueError, match="unknown joint"):
        rob.ik(targets[0], strategy="numeric", fixed={"nope": 0.0})


def test_unreachable_target_fails_with_a_reason() -> None:
    # (its time is measured in benchmarks/unreachable_ik.py, not asserted here)
    rob = robot("panda")
    far = np.eye(4)
    far[:3, 3] = (3.0, 0.0, 0.5)
    res = rob.ik(far, strategy="numeric")
    assert not res.success and "out of reach" in res.reason
    assert np.all(np.isfinite(res.q)) and rob.within_limits(res.q)
    # Inside the reach sphere but not reachable (the hole of a two-link arm's annulus):
    # restarts run out, success is False with a reason, no NaN.
    rows = (Row.rotary((0, 0, 1), 0.0, "a"), Row.rotary((0, 1, 0), 0.0, "b"),
            Row.fixed((0, 0, 1), 0.4), Row.rotary((0, 1, 0), 0.0, "c", limits=(-2.0, 2.0)),
            Row.fixed((0, 0, 1), 0.1))
    arm = Robot(NvoTable(rows=rows, name="annulus"))
    res = arm.ik(np.array([0.1, 0.0, 0.0]), strategy="numeric", mode="position", restarts=8)
    assert not res.success and "no solution" in res.reason
    assert np.all(np.isfinite(res.q)) and arm.within_limits(res.q)


def _one_joint() -> Robot:
    rows = [Row.rotary((0, 0, 1), 0.1, "j", limits=(-0.5, 0.5)), Row.fixed((1, 0, 0), 0.4)]
    return Robot(NvoTable(rows=tuple(rows), name="one-joint"))


def test_target_reachable_only_outside_limits_fails_with_reason() -> None:
    rob = _one_joint()
    target = rob.fk(np.array([1.0]))
    res = rob.ik(target, strategy="numeric", mode="position")
    assert not res.success
    assert rob.within_limits(res.q)
    assert "limits" in res.reason
    # The closest point within the limits is the bound itself.
    assert res.q[0] == pytest.approx(0.5)


def test_timeout_is_honest() -> None:
    rob = robot("baxter-left-arm")
    targets = rob.fk(sample_q(rob, 50, seed=2))
    res = rob.ik(targets, strategy="numeric", timeout=1e-9, **TOL)
    assert not res.success.all()
    assert any("time budget" in r for r in res.reason)


def _stretched_planar() -> Robot:
    rows = [Row.rotary((0, 0, 1), 0.2, "a"), Row.rotary((0, 1, 0), 0.0, "b"),
            Row.fixed((0, 0, 1), 0.4), Row.rotary((0, 1, 0), 0.0, "c"),
            Row.fixed((0, 0, 1), 0.3), Row.rotary((0, 1, 0), 0.0, "d"),
            Row.rotary((0, 0, 1), 0.0, "e"), Row.rotary((0, 1, 0), 0.1, "f")]
    return Robot(NvoTable(rows=tuple(rows), name="stretched"))


@pytest.mark.parametrize("name", ["stretched", "ur5"])
def test_singular_target_solved_or_reported(name: str) -> None:
    rob = _stretched_planar() if name == "stretched" else robot("ur5")
    target = rob.fk(rob.zero())  # arm straight, wrist axes aligned
    res = rob.ik(target, strategy="numeric", **TOL)
    assert np.all(np.isfinite(res.q))
    assert res.success or res.reason
    assert res.info["near_singular"] == (res.info["sigma_min"] < numeric.SINGULAR_SIGMA)
    assert numeric.singular_values(rob, rob.zero())[0, -1] < 1e-9  # it is singular
    # Solved from a start near the singular configuration too.
    res = rob.ik(target, q0=rob.zero() + 0.05, strategy="numeric", **TOL)
    assert res.success, res.reason


def _mixed_chain() -> Robot:
    """Telescope, a skewed axis, sign/offset, a zero-length ball joint: a general chain."""
    rows = [Row.telescope((1, 0, 0), 0.0, "x", limits=(-0.5, 0.5)),
            Row.rotary((0, 0, 1), 0.3, "a", limits=(-3, 3)),
            Row.rotary((0.6, 0.0, 0.8), 0.25, "b", limits=(-3, 3), sign=-1, offset=0.2),
            Row.rotary((0, 1, 0), 0.0, "c", limits=(-3, 3)),
            Row.fixed((0, 0, 1), 0.3),
            Row.rotary((0, 0, 1), 0.0, "d", limits=(-3, 3)),
            Row.rotary((0, 1, 0), 0.0, "e", limits=(-3, 3)),
            Row.rotary((1, 0, 0), 0.1, "f", limits=(-3, 3))]
    return Robot(NvoTable(rows=tuple(rows), name="mixed"))


def test_constructed_chain_against_paper_cascade() -> None:
    rob = _mixed_chain()
    q = sample_q(rob, 40, seed=9)
    ch = rob.chain
    targets = np.array([cascade_reference(ch, qi)[1] for qi in q])
    res = rob.ik(targets, strategy="numeric", **TOL)
    assert res.success.all()
    back = np.array([cascade_reference(ch, qi)[1] for qi in res.q])
    perr, aerr = pose_errors(back, targets)
    assert perr.max() <= 1e-12 and aerr.max() <= 1e-12


@pytest.mark.parametrize("mode", ["position", "position+yaw"])
def test_reduced_modes(mode: str) -> None:
    rob = robot("panda")
    targets = rob.fk(sample_q(rob, 20, seed=4))
    res = rob.ik(targets, strategy="numeric", mode=mode, **TOL)
    assert res.success.all()
    assert res.position_error.max() <= 1e-12


def test_continuity_warm_start_follows_a_path_without_jumps() -> None:
    rob = robot("ur5")
    s = np.linspace(0.0, 1.0, 40)[:, None]
    qa = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])
    path_q = qa + s * np.array([0.6, 0.3, -0.5, 0.4, 0.3, -0.8])
    targets = rob.fk(path_q)
    q = path_q[0]
    steps = []
    for t in targets[1:]:
        res = rob.ik(t, q0=q, strategy="numeric", continuity=True, **TOL)
        assert res.success, res.reason
        steps.append(np.max(np.abs(res.q - q)))
        q = res.q
    assert max(steps) < 0.1  # no branch flip: every step small
    np.testing.assert_allclose(q, path_q[-1], atol=1e-6)  # stayed on the same branch
    with pytest.raises(ValueError, match="q0"):
        rob.ik(targets[0], strategy="numeric", continuity=True)


def test_continuity_refuses_a_far_target() -> None:
    rob = robot("ur5")
    qa = np.array([0.3, -1.2, 1.4, -1.6, -1.5, 0.2])
    target = rob.fk(qa + 1.0)
    res = rob.ik(target, q0=qa, strategy="numeric", continuity=True, max_jump=0.3)
    assert not res.success
    assert "jump" in res.reason or "no solution" in res.reason
    if "jump" in res.reason:  # the far solution is refused: q0 comes back unchanged
        np.testing.assert_array_equal(res.q, qa)


def test_self_motion_sampling_of_a_redundant_arm() -> None:
    rob = robot("panda")
    target = rob.fk(sample_q(rob, 1, seed=21)[0])
    sols = rob.ik_all(target, strategy="numeric", samples=8, starts=16, **TOL)
    assert sols
    qs = np.array([s.q for s in sols])
    assert len(numeric.unique_solutions(qs, rob.is_rotary)) == len(sols)
    assert all(s.success for s in sols)
    # Distinct values of the sampled joint: the self-motion, not one point of it.
    assert len(np.unique(np.round(qs[:, 2], 6))) >= 3
    labels = [s.info["silhouette"] for s in sols]
    assert len(set(labels)) == len(labels)


def test_registered_with_priority_after_closed_forms() -> None:
    from r3kin.ik import STRATEGIES, solve

    solve(robot("panda"), robot("panda").fk(robot("panda").zero()))  # loads strategies
    assert STRATEGIES["numeric"].priority == 100
    assert STRATEGIES["numeric"].batch is not None
    assert r3kin.load("panda").ik(robot("panda").fk(sample_q(robot("panda"), 1, 1)[0])).success


def test_follow_with_numeric_continuity_on_a_redundant_arm() -> None:
    from r3kin.ik.path import line

    rob = robot("panda")
    q0 = np.array([0.3, -0.4, 0.2, -1.8, 0.1, 1.6, 0.4])
    a = rob.fk(q0)
    b = a.copy()
    b[:3, 3] += (0.1, 0.15, -0.1)
    motion = rob.follow(line(a, b, 60), strategy="numeric", q0=q0, continuity=True, **TOL)
    assert motion.success.all(), motion.reasons[:3]
    assert motion.joint_steps.max() < 0.05  # smooth: no self-motion jumps between steps
    assert motion.deviation.max() <= 1e-12


def test_follow_into_the_stretched_singularity_reports() -> None:
    from r3kin.ik.path import line

    rob = _stretched_planar()
    q0 = np.array([0.0, 0.4, -0.8, 0.4, 0.0, 0.0])
    a = rob.fk(q0)
    b = a.copy()
    b[:3, 3] *= 1.0 + (rob.reach - np.linalg.norm(a[:3, 3])) / np.linalg.norm(a[:3, 3]) + 0.05
    motion = rob.follow(line(a, b, 40), strategy="numeric", q0=q0, continuity=True, **TOL)
    assert motion.success[0] and not motion.success[-1]  # beyond the stretched arm: fails
    assert all(r for r, ok in zip(motion.reasons, motion.success) if not ok)
    assert np.all(np.isfinite(motion.q))
    ok_steps = motion.joint_steps[motion.success[1:] & motion.success[:-1]]
    assert ok_steps.max() < 0.5  # slows down near the singularity, never flips the elbow


def test_single_target_runs_the_batch_loop_restarts_included() -> None:
    """The scalar path replays the batch's loop for one target: the same attempts (restart
    rounds start at the same iterations, older starts keep running) and the same winner."""
    rob = robot("panda")
    targets = rob.fk(sample_q(rob, 120, seed=13))
    batch = numeric.solve_batch(rob, targets, **TOL)
    hard = np.flatnonzero(batch.info["attempts"] > 1)[:6]
    assert hard.size >= 3  # a few targets need restart rounds
    for i in hard:
        one = numeric.solve_one(rob, targets[i], **TOL)
        assert one.info["attempts"] == batch.info["attempts"][i]
        assert one.reason == batch.reason[i] == "converged"
        np.testing.assert_allclose(one.q, batch.q[i], atol=1e-8)


def test_random_starts_are_counter_based() -> None:
    """The restart generator is a function of (seed, target key, attempt, column) only: the
    same values row by row or together, uniform in [0, 1)."""
    key = np.array([7, 7, 123456789], dtype=np.uint64)
    att = np.array([16, 17, 16])
    u = numeric._uniforms(0, key, att, 14)
    for r in range(3):
        np.testing.assert_array_equal(numeric._uniforms(0, key[r:r + 1], att[r:r + 1], 14), u[r:r + 1])
    assert not np.array_equal(u[0], u[1]) and not np.array_equal(u[0], u[2])
    assert not np.array_equal(u, numeric._uniforms(1, key, att, 14))
    big = numeric._uniforms(0, np.arange(5000, dtype=np.uint64), np.full(5000, 3), 8)
    assert big.min() >= 0.0 and big.max() < 1.0
    assert abs(big.mean() - 0.5) < 0.01 and abs(big.std() - 12 ** -0.5) < 0.01


def test_seed_library_inside_the_limits() -> None:
    rob = robot("panda")
    lib = numeric._library(rob, 256)
    slo, shi = numeric._sampling_box(rob)
    inset = numeric.LIBRARY_INSET * (shi - slo)
    assert np.all(lib.q >= slo + inset) and np.all(lib.q <= shi - inset)
    targets = rob.fk(sample_q(rob, 5, seed=1))
    idx = seed_library.nearest_seeds(lib, targets, 4)
    # nearest first: the pose-feature distances of the picks ascend
    ft = seed_library.features(targets[:, :3, 3], targets[:, :3, :3], lib.scale)
    d = np.sum((lib.feat[idx] - ft[:, None, :]) ** 2, axis=2)
    assert np.all(np.diff(d, axis=1) >= -1e-12)
    assert np.array_equal(idx[:, 0], seed_library.nearest_seeds(lib, targets, 1)[:, 0])


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_library_grid_search_finds_the_nearest_poses(name: str) -> None:
    """The compiled search scores only the library poses near a target's position (a grid
    of cells, rows cut to the search radius): it must still return the k nearest of a full
    scan, here squared feature distances over the whole library in numpy — for targets
    inside the workspace and far outside the grid (the radius doubles until it covers it)."""
    from r3kin.kernels import seeds

    rob = robot(name)
    lib = numeric._library(rob, 1024)
    targets = rob.fk(sample_q(rob, 25, seed=8))
    outside = targets[:3].copy()
    outside[:, :3, 3] += (2.5, -1.0, 3.0)
    for t in np.concatenate([targets, outside]):
        ft = seed_library.features(t[None, :3, 3], t[None, :3, :3], lib.scale)[0]
        d = np.sum((lib.feat - ft) ** 2, axis=1)
        for k in (1, 16):
            idx = np.empty(k, dtype=np.int64)
            seeds.nearest(lib.flat, np.ascontiguousarray(t), k, idx, np.empty(k))
            np.testing.assert_allclose(d[idx], np.sort(d)[:k], rtol=0, atol=1e-12)
            assert len(set(idx.tolist())) == k


def test_restart_seeds_spread_in_joint_space() -> None:
    """The library poses after a failed first start are reordered greedily for joint-space
    spread (``seeds.spread``): a permutation of the k nearest that keeps the first, each
    next one the farthest from all before it (max-min squared distance over the free
    joints; ties: the nearer pose) — checked against the rule written out in numpy."""
    from r3kin.kernels import seeds

    rob = robot("panda")
    lib = numeric._library(rob, 1024)
    free = np.array([0, 1, 2, 4, 5, 6], dtype=np.int64)  # joint 3 held
    for t in rob.fk(sample_q(rob, 12, seed=21)):
        k = 16
        idx = np.empty(k, dtype=np.int64)
        seeds.nearest(lib.flat, np.ascontiguousarray(t), k, idx, np.empty(k))
        near = idx.copy()
        seeds.spread(lib.flat, idx, k, free, np.empty(k))
        qs = lib.q[:, free]
        want = [int(near[0])]
        rest = [int(i) for i in near[1:]]
        while rest:
            dmin = [min(float(np.sum((qs[c] - qs[w]) ** 2)) for w in want) for c in rest]
            pick = rest[int(np.argmax(dmin))]  # argmax: the first (nearest) of equal ones
            want.append(pick)
            rest.remove(pick)
        assert idx.tolist() == want
        assert sorted(idx.tolist()) == sorted(near.tolist())


@pytest.mark.parametrize("name", ["panda", "ur5", "so100", "tiago-torso-arm"])
def test_smallest_singular_value_against_numpy(name: str) -> None:
    """``info["sigma_min"]``'s kernel (the Gram matrix's smallest eigenvalue, Jacobi on J
    near a singular pose) against numpy's SVD: relative 1e-9 away from singular poses,
    absolute 1e-12 at one (mechanical zero of the arms with aligned axes)."""
    from r3kin.kernels import lm

    rob = robot(name)
    q = sample_q(rob, 60, seed=12)
    q[0] = np.clip(rob.zero(), rob.limits[:, 0], rob.limits[:, 1])
    jac = rob.jacobian(q).reshape(len(q), 6, rob.dof)
    want = np.linalg.svd(jac, compute_uv=False)[:, -1]
    got = np.array([lm.sigma_min(np.ascontiguousarray(j)) for j in jac])
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("name,held", [("ur5", -1), ("panda", 3), ("xarm7", 6)])
def test_newton_polish_makes_near_solutions_exact(name: str, held: int) -> None:
    """The one Gauss-Newton polish of the closed forms, the redundant hold and the search
    (:func:`r3kin.kernels.lm.polish_rows`): configurations 1e-5 rad off a generating q
    end, with the held joint untouched, where the paper's cascade (numpy, independent of
    the kernels) puts the TCP on the target to 1e-12 m / rad — and a row outside the
    window (0.3 rad off) is left as it was."""
    from r3kin.kernels import lm
    from r3kin.rotation import rotation_distance

    rob = robot(name)
    q = sample_q(rob, 12, seed=21)
    targets = np.stack([cascade_reference(rob.chain, qi)[1] for qi in q])
    start = q + np.random.default_rng(3).uniform(-1e-5, 1e-5, q.shape)
    if held >= 0:
        start[:, held] = q[:, held]
    start[-1] += 0.3
    out = np.empty_like(start)
    lm.polish_rows(rob.chain.model, held, start, np.ascontiguousarray(targets), 6, 1e-3, out)
    for qi, t in zip(out[:-1], targets[:-1]):
        got = cascade_reference(rob.chain, qi)[1]
        assert np.linalg.norm(got[:3, 3] - t[:3, 3]) <= 1e-12
        assert rotation_distance(got[:3, :3], t[:3, :3]) <= 1e-12
    if held >= 0:
        np.testing.assert_array_equal(out[:, held], start[:, held])
    np.testing.assert_array_equal(out[-1], start[-1])


def test_the_compiled_solve_reads_strided_inputs_by_value_and_refuses_a_strided_out() -> None:
    """The solve of one target is called through its address with data pointers: the batch
    entry makes strided inputs contiguous (same answers) and refuses an ``out`` it could
    only write wrongly."""
    from r3kin import kernels
    from r3kin.kernels import lm_solve

    rob = robot("ur5")
    dof = rob.dof
    targets = rob.fk(sample_q(rob, 3, seed=2))
    q0 = sample_q(rob, 3, seed=3)
    plan = numeric._plan(rob, True, {})
    wide_t = np.zeros((3, 4, 8))
    wide_t[:, :, ::2] = targets
    wide_q = np.zeros((3, 2 * dof))
    wide_q[:, ::2] = q0
    outs = [np.empty((3, dof + lm_solve.OUT)) for _ in range(2)]
    args = (rob.chain.model, plan.par, plan.lib, rob.limits)
    kernels.solve_batch(targets, q0, *args, outs[0])
    kernels.solve_batch(wide_t[:, :, ::2], wide_q[:, ::2], *args, outs[1])
    np.testing.assert_array_equal(outs[0], outs[1])
    assert np.all(outs[0][:, dof + lm_solve.O_STATUS] == 1.0)
    with pytest.raises(ValueError, match="C-contiguous"):
        kernels.solve_batch(targets, q0, *args, np.empty((3, 2 * (dof + lm_solve.OUT)))[:, ::2])
    # and through the API: a strided q0 is the same request as its contiguous copy
    one = rob.ik(targets[0], q0=wide_q[0, ::2], strategy="numeric")
    assert np.array_equal(one.q, rob.ik(targets[0], q0=q0[0], strategy="numeric").q)
