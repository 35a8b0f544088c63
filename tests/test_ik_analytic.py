"""Closed-form IK (issue 6): structure detection from the NVO chain, every solution of
6-axis arms labelled by silhouette, checked by Pinocchio FK and the paper cascade."""

from __future__ import annotations

import numpy as np
import pytest
from ik_compare import same_result as _same_result
from pin_reference import PinocchioFK, pose_errors, robot, sample_q

from r3kin import NvoTable, Robot, Row
from r3kin.ik.families import BRANCHES
from r3kin.ik.families.structure import closed_form
from r3kin.ik.families.structure import structure as family_structure
from r3kin.ik.limits import wrap_into_limits
from r3kin.ik.strategies import analytic, numeric
from r3kin.kinematics import cascade_reference

TOL = dict(position_tol=1e-12, orientation_tol=1e-12)

SIX_AXIS = {"ur5": ("three-parallel", ""), "z1": ("three-parallel", ""),
            "kinova": ("spherical-wrist", "parallel-23"),
            "talos-left-arm": ("spherical-wrist", "intersect-12")}


def _wrapped_distance(qs: np.ndarray, q: np.ndarray, rotary: np.ndarray) -> np.ndarray:
    d = qs - q
    d = np.where(rotary, np.angle(np.exp(1j * d)), d)
    return np.max(np.abs(d), axis=-1)


def _intersect23(perturb: float = 0.0) -> Robot:
    """A 6R arm whose axes 2 and 3 meet (1-based) and whose wrist is spherical."""
    rows = [Row.rotary((0, 0, 1), 0.3, "j1", limits=(-3, 3)),
            Row.fixed((1, 0, 0), 0.1),
            Row.rotary((0, 1, 0), 0.0, "j2", limits=(-3, 3)),
            Row.fixed((0, 0, 1), perturb),
            Row.rotary((1, 0, 0), 0.0, "j3", limits=(-3, 3)),
            Row.fixed((0, 0, 1), 0.35),
            Row.rotary((0, 0, 1), 0.3, "j4", limits=(-3, 3)),
            Row.rotary((0, 1, 0), 0.0, "j5", limits=(-3, 3)),
            Row.rotary((0, 0, 1), 0.12, "j6", limits=(-3, 3))]
    return Robot(NvoTable(rows=tuple(rows), name="intersect-23"))


@pytest.mark.parametrize("name", sorted(SIX_AXIS))
def test_structure_detected_from_the_chain(name: str) -> None:
    st = family_structure(robot(name))
    assert st is not None and (st.kind, st.case) == SIX_AXIS[name]


def test_structure_rejects_other_chains() -> None:
    assert family_structure(robot("panda")) is None  # 7 axes
    general = family_structure(_intersect23(1e-3))  # axes 2/3 no longer meet: SP5
    assert general is not None and general.kind == "spherical-general"
    st = family_structure(_intersect23())
    assert st is not None and st.case == "intersect-23"


@pytest.mark.parametrize("name", sorted(SIX_AXIS))
def test_ik_all_contains_generator_labelled_no_duplicates(name: str) -> None:
    rob = robot(name)
    pin_fk = PinocchioFK(rob)
    q = sample_q(rob, 40, seed=13)
    targets = rob.fk(q)
    for qi, t in zip(q, targets):
        sols = rob.ik_all(t, strategy="analytic", **TOL)
        assert 1 <= len(sols) <= 8
        qs = np.array([s.q for s in sols])
        assert _wrapped_distance(qs, qi, rob.is_rotary).min() < 1e-6  # generator found
        assert len(numeric.unique_solutions(qs, rob.is_rotary, 1e-6)) == len(sols)
        labels = [s.info["silhouette"] for s in sols]
        assert len(set(labels)) == len(labels)
        assert all(s.success == s.within_limits for s in sols)  # exact; only limits fail
        perr, aerr = pose_errors(pin_fk(qs), t[None])
        assert perr.max() <= 1e-12 and aerr.max() <= 1e-12


@pytest.mark.parametrize("name", sorted(SIX_AXIS))
def test_batch_solve_within_limits_and_equal_to_single(name: str) -> None:
    rob = robot(name)
    targets = rob.fk(sample_q(rob, 60, seed=17))
    res = rob.ik(targets, strategy="analytic", **TOL)
    assert res.success.all(), [r for r, ok in zip(res.reason, res.success) if not ok][:3]
    assert rob.within_limits(res.q).all()
    for i in range(60):
        # One target is the batch's compiled loop with N = 1: bit for bit.
        one = rob.ik(targets[i], strategy="analytic", **TOL)
        assert one.success
        np.testing.assert_array_equal(one.q, res.q[i])
        assert one.info["silhouette"] == res.info["silhouette"][i]


def test_q0_picks_the_nearest_branch_and_silhouette_picks_a_named_one() -> None:
    rob = robot("ur5")
    q = np.array([0.4, -1.0, 1.2, -1.9, -1.4, 0.3])
    target = rob.fk(q)
    res = rob.ik(target, q0=q + 0.02, strategy="analytic", **TOL)
    assert res.success and _wrapped_distance(res.q, q, rob.is_rotary) < 1e-9
    for sol in rob.ik_all(target, strategy="analytic", **TOL):
        if not sol.success:
            continue
        res = rob.ik(target, strategy="analytic", silhouette=sol.info["silhouette"], **TOL)
        assert res.success
        assert _wrapped_distance(res.q, sol.q, rob.is_rotary) < 1e-9
    with pytest.raises(ValueError, match="silhouette"):
        rob.ik(target, strategy="analytic", silhouette="sideways")


def test_intersect23_against_paper_cascade() -> None:
    rob = _intersect23()
    ch = rob.chain
    q = sample_q(rob, 30, seed=5)
    for qi in q:
        target = cascade_reference(ch, qi)[1]
        sols = rob.ik_all(target, strategy="analytic", **TOL)
        qs = np.array([s.q for s in sols])
        assert _wrapped_distance(qs, qi, rob.is_rotary).min() < 1e-6
        back = np.array([cascade_reference(ch, x)[1] for x in qs])
        perr, aerr = pose_errors(back, target[None])
        assert perr.max() <= 1e-12 and aerr.max() <= 1e-12


def test_unreachable_target() -> None:
    rob = robot("ur5")
    far = np.eye(4)
    far[:3, 3] = (2.0, 0.0, 0.3)
    assert rob.ik_all(far, strategy="analytic") == []
    res = rob.ik(far, strategy="analytic")
    assert not res.success and res.reason and np.all(np.isfinite(res.q))


@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_singular_target_never_crashes(name: str) -> None:
    rob = robot(name)
    q = np.clip(rob.zero(), rob.limits[:, 0], rob.limits[:, 1])
    if name == "kinova":  # wrist axes 4 and 6 aligned (joint 5 at pi), rest generic
        q = np.array([0.3, 2.5, 2.0, 0.4, np.pi, 0.2])
    target = rob.fk(q)
    sols = rob.ik_all(target, strategy="analytic", **TOL)
    for s in sols:
        assert np.all(np.isfinite(s.q))
    res = rob.ik(target, strategy="analytic", **TOL)
    assert np.all(np.isfinite(res.q))
    assert res.success or res.reason


def test_auto_prefers_analytic_over_numeric() -> None:
    from r3kin.ik import STRATEGIES

    robot("kinova").ik(robot("kinova").fk(sample_q(robot("kinova"), 1, 0)[0]))
    assert STRATEGIES["analytic"].priority is not None
    assert STRATEGIES["analytic"].priority < (STRATEGIES["numeric"].priority or 0)
    assert STRATEGIES["analytic"].all_solutions is not None


# ---------------------------------------------------------------------------------------
# Batched ik_all: Robot.ik_all on (N, 4, 4) -> IKSolutions
# ---------------------------------------------------------------------------------------


def _assert_same_as_single(rob: Robot, res: object, targets: np.ndarray, i: int,
                           atol: float | None = 1e-9, **kw: object) -> None:
    """Target ``i`` of a batched ``ik_all`` holds what the single-target call returns
    (``q`` to ``atol``; None: labels and verdicts only, for singular targets, where the
    split between joints turning about one line is free)."""
    sols = rob.ik_all(targets[i], strategy="analytic", **kw, **TOL)
    got = res.solutions(i)  # type: ignore[attr-defined]
    assert [lab for lab, _ in got] == [s.info["silhouette"] for s in sols]
    for (lab, q), s in zip(got, sols):
        k = res.labels.index(lab)  # type: ignore[attr-defined]
        if atol is not None:
            np.testing.assert_allclose(q, s.q, rtol=0, atol=atol)
        assert res.success[i, k] == s.success  # type: ignore[attr-defined]
        assert res.within_limits[i, k] == s.within_limits  # type: ignore[attr-defined]
        assert tuple(res.branch[k]) == s.info["branch"]  # type: ignore[attr-defined]


@pytest.mark.parametrize("name", sorted(SIX_AXIS))
def test_ik_all_batch_checked_by_pinocchio_and_equal_to_single(name: str) -> None:
    rob = robot(name)
    pin_fk = PinocchioFK(rob)
    n = 30
    q = sample_q(rob, n, seed=41)
    targets = rob.fk(q)
    res = rob.ik_all(targets, strategy="analytic", **TOL)
    assert res.q.shape == (n, 8, rob.dof) and res.valid.shape == (n, 8)
    assert res.labels == tuple(analytic._label(b) for b in BRANCHES)
    assert res.strategy == "analytic" and res.info["structure"] == SIX_AXIS[name][0]
    np.testing.assert_array_equal(res.branch, BRANCHES)
    assert res.valid.any(axis=1).all()
    # Every valid slot is a solution by Pinocchio's FK, and the errors reported are FK's
    # of exactly that q.
    qv = res.q[res.valid]
    perr, aerr = pose_errors(pin_fk(qv), np.repeat(targets, res.count, axis=0))
    assert perr.max() <= 1e-12 and aerr.max() <= 1e-12
    np.testing.assert_allclose(res.position_error[res.valid], perr, rtol=0, atol=1e-14)
    np.testing.assert_allclose(res.orientation_error[res.valid], aerr, rtol=0, atol=1e-14)
    np.testing.assert_array_equal(res.within_limits, rob.within_limits(res.q))
    np.testing.assert_array_equal(res.success, res.valid & res.within_limits)
    for i in range(n):
        # The generator is among the valid slots, and no two valid slots are one solution.
        d = _wrapped_distance(res.q[i], q[i], rob.is_rotary)
        assert d[res.valid[i]].min() < 1e-6
        qs = res.q[i, res.valid[i]]
        assert len(numeric.unique_solutions(qs, rob.is_rotary, 1e-6)) == len(qs)
        _assert_same_as_single(rob, res, targets, i)


@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_ik_all_batch_singular_unreachable_and_q0(name: str) -> None:
    """Branches that merge at a singular target are masked as duplicates, as the single
    call drops them; an unreachable target has no valid slot; q0 picks the 2 pi
    representatives as in the single call."""
    rob = robot(name)
    q = sample_q(rob, 6, seed=43)
    if name == "ur5":
        q[1] = np.clip(rob.zero(), rob.limits[:, 0], rob.limits[:, 1])
        q[2] = (0.4, -1.0, 1.2, -1.9, 0.0, 0.3)  # wrist singular: joint 5 at 0
    else:
        q[1] = (0.3, 2.5, 2.0, 0.4, np.pi, 0.2)  # wrist axes 4 and 6 aligned
    targets = rob.fk(q)
    targets[3, :3, 3] = (2.0, 0.0, 0.3)  # out of reach
    res = rob.ik_all(targets, strategy="analytic", **TOL)
    assert not res.valid[3].any()
    assert res.count[1] < 8 or name == "kinova"
    singular = (1, 2) if name == "ur5" else (1,)
    for i in range(6):
        _assert_same_as_single(rob, res, targets, i, None if i in singular else 1e-9)
    q0 = np.clip(q + 2.0 * np.pi, rob.limits[:, 0], rob.limits[:, 1])
    res0 = rob.ik_all(targets, q0=q0, strategy="analytic", **TOL)
    for i in range(6):
        _assert_same_as_single(rob, res0, targets, i, None if i in singular else 1e-9,
                               q0=q0[i])


def test_ik_all_batch_refuses_what_it_cannot_do() -> None:
    rob = robot("ur5")
    targets = rob.fk(sample_q(rob, 2, seed=1))
    with pytest.raises(ValueError, match="q0"):
        rob.ik_all(targets, q0=np.zeros(5), strategy="analytic")
    with pytest.raises(ValueError, match="cannot enumerate"):
        rob.ik_all(targets, strategy="numeric")
    with pytest.raises(ValueError, match="shape"):
        rob.ik_all(targets[:, :3], strategy="analytic")
    empty = rob.ik_all(np.broadcast_to(np.eye(4), (0, 4, 4)), strategy="analytic")
    assert empty.q.shape == (0, 8, 6) and empty.valid.shape == (0, 8)
    fig2 = robot("brodtmann-fig2")  # 8 axes: single-target enumeration only
    with pytest.raises(ValueError, match="per target"):
        fig2.ik_all(fig2.fk(sample_q(fig2, 2, seed=1)))


@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_ik_all_verdict_is_the_fk_verdict(name: str) -> None:
    """ik_all's verdict of each solution (from the errors the strategy measured of exactly
    that q) is what evaluate() measures by FK, limits included."""
    import dataclasses

    from r3kin.ik import evaluate

    rob = robot(name)
    q = sample_q(rob, 20, seed=53)
    j = int(np.flatnonzero(np.isfinite(rob.limits[:, 0]))[0])
    q[::4, j] = rob.limits[j, 0] + 1e-3  # solutions near and beyond a limit
    for t in rob.fk(q):
        for s in rob.ik_all(t, strategy="analytic", **TOL):
            ok, p, a, inside = evaluate(rob, s.q, t, **TOL)
            assert (s.success, s.within_limits) == (bool(ok), bool(inside))
            assert abs(s.position_error - p) <= 1e-15 and abs(s.orientation_error - a) <= 1e-15
            assert dataclasses.replace(s, reason="x").q is s.q
            assert set(vars(s)) == {f.name for f in dataclasses.fields(s)}


@pytest.mark.parametrize("name", ["kinova", "talos-left-arm", "ur5"])
def test_refined_candidates_reach_the_target(name: str) -> None:
    """The compiled pipeline's compensated pass (T* F^-1 T*) and polish bring Kinova's
    near-solutions (~1e-12 m off: its axis 6 misses the wrist point by 5e-13 m) to
    ~1e-15, judged by FK of the q returned, each within 1e-6 of its raw closed-form
    candidate (the same branch)."""
    rob = robot(name)
    targets = rob.fk(sample_q(rob, 60, seed=61))
    raw, ok = closed_form(rob, targets)
    raw = wrap_into_limits(raw, rob).reshape(-1, 6)
    tt = np.repeat(targets, 8, axis=0)
    perr = np.linalg.norm(rob.fk(raw)[:, :3, 3] - tt[:, :3, 3], axis=1)
    rows = np.flatnonzero(ok.reshape(-1) & (perr < 1e-6))
    out = analytic.all_solutions_batch(rob, targets, position_tol=1e-14,
                                       orientation_tol=1e-14)
    q = out.q.reshape(-1, 6)[rows]
    fk = rob.fk(q)
    pe = np.linalg.norm(fk[:, :3, 3] - tt[rows, :3, 3], axis=1)
    assert np.array_equal(pe, out.measured[0].reshape(-1)[rows])
    # Near a singular pose the closed form itself loses digits (Pinocchio's FK of the
    # corrected q agrees: ~2e-14 m at sigma_min 2e-4 on Talos): judged away from them.
    regular = numeric.singular_values(rob, q)[:, -1] > 1e-3
    assert pe[regular].max() < 1e-14
    assert out.measured[1].reshape(-1)[rows][regular].max() < 1e-14
    assert np.abs(q - raw[rows]).max() < 1e-6
    if name == "kinova":
        assert np.mean(perr[rows] > 0.5e-12) > 0.3  # the correction is needed there


def test_ik_all_without_strategy_takes_the_closed_form_on_ur5() -> None:
    """``ik_all`` with no strategy on a UR-type arm reports (truthfully) the closed form,
    whose solutions are the paper's parallel-plane snap's set (an independent algorithm),
    each checked by Pinocchio FK."""
    ur5 = robot("ur5")
    pin = PinocchioFK(ur5)
    q = sample_q(ur5, 12, seed=21)
    for t in ur5.fk(q):
        auto = ur5.ik_all(t)
        snap = ur5.ik_all(t, strategy="parallel-plane")
        assert auto and all(s.strategy == "analytic" for s in auto)
        mine = np.array([s.q for s in auto])
        theirs = np.array([s.q for s in snap])
        assert len(mine) == len(theirs)
        assert _wrapped_distance(mine[:, None], theirs[None], ur5.is_rotary).min(axis=1).max() \
            < 1e-6
        p, a = pose_errors(pin(mine), np.broadcast_to(t, (len(mine), 4, 4)))
        assert p.max() < 1e-9 and a.max() < 1e-9


@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_single_target_quick_path_equals_the_general_path(name: str) -> None:
    """One pose with default options takes the compiled quick path; naming a default
    option takes the general one: the same q, errors, verdict, reason and info."""
    rob = robot(name)
    q = sample_q(rob, 30, seed=8)
    q[:10, 4] = 0.0  # wrist-singular (or, outside the limits, unsolvable) targets too
    for tol in (1e-9, 1e-12):
        opts = dict(position_tol=tol, orientation_tol=tol)
        for k, t in enumerate(rob.fk(q)):
            for strat in (None, "analytic"):
                a = rob.ik_all(t, strategy=strat, **opts)
                b = rob.ik_all(t, strategy=strat, polish_iterations=2, **opts)
                assert len(a) == len(b) and all(map(_same_result, a, b))
            a1 = rob.ik(t, strategy="analytic", **opts)
            b1 = rob.ik(t, strategy="analytic", polish_iterations=2, **opts)
            assert _same_result(a1, b1) and (a1.success or k < 10)
            assert type(a1.success) is type(b1.success) is bool


@pytest.mark.parametrize("call", ["ik", "ik_all"])
def test_single_target_bad_input_still_named(call: str) -> None:
    kinova = robot("kinova")
    bad = kinova.fk(np.zeros(6))
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="finite `target`"):
        getattr(kinova, call)(bad)
    skew = kinova.fk(np.zeros(6))
    skew[:3, :3] *= 1.1
    with pytest.raises(ValueError, match="rotation matrix"):
        getattr(kinova, call)(skew)
    far = kinova.fk(np.zeros(6))
    far[:3, 3] = 50.0
    got = getattr(kinova, call)(far)
    if call == "ik":
        assert not got.success and np.isfinite(got.q).all()
    else:
        assert got == []


@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_batch_split_over_threads_gives_the_one_thread_answers(
        name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """A large batch runs the closed-form kernel on parts of it in threads
    (``r3kin.kernels.threads.split``): every field of ``ik_all`` and ``ik`` equals the
    one-thread answer exactly (uneven pieces over three threads,
    whatever the machine's cores),
    and the solutions reach Pinocchio's FK of the targets."""
    import numba

    from r3kin.kernels import threads

    rob = robot(name)
    targets = rob.fk(sample_q(rob, 301, seed=31))
    monkeypatch.setattr(threads, "MIN_ROWS", 10**9)  # one part: the caller's thread
    one_all = rob.ik_all(targets, strategy="analytic", **TOL)
    one = rob.ik(targets, strategy="analytic", **TOL)
    monkeypatch.setattr(threads, "MIN_ROWS", 16)
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 3)
    many_all = rob.ik_all(targets, strategy="analytic", **TOL)
    many = rob.ik(targets, strategy="analytic", **TOL)
    for f in ("q", "valid", "within_limits", "success", "position_error",
              "orientation_error"):
        assert np.array_equal(getattr(one_all, f), getattr(many_all, f), equal_nan=True), f
    assert _same_result(one, many)
    assert one.success.all()
    pin = PinocchioFK(rob)
    perr, aerr = pose_errors(pin(one.q), targets)
    assert perr.max() <= 1e-12 and aerr.max() <= 1e-12


def test_batch_threads_work_in_a_forked_child() -> None:
    """The thread pool of a split batch does not survive ``fork``: a child process starts
    its own (a copied pool would accept the parts and never run them: a hang)."""
    import multiprocessing as mp

    rob = robot("ur5")
    targets = rob.fk(sample_q(rob, 400, seed=4))
    want = rob.ik(targets, strategy="analytic", **TOL).q  # the parent's pool exists now
    ctx = mp.get_context("fork")
    with ctx.Pool(1) as pool:
        got = pool.apply_async(_child_ik, (targets,)).get(timeout=120)
    assert np.array_equal(got, want)


def _child_ik(targets: np.ndarray) -> np.ndarray:
    return np.asarray(robot("ur5").ik(targets, strategy="analytic", **TOL).q)
