"""Closed-form families on random arms: detected from the NVO table, every returned
solution checked by r3kin's FK of that table (an independent cascade of R3 rotations), the
generating q among them; and against EAIK (optional) on the same arms and on robots.

The families detected last (SP5: ``spherical-general``, ``shoulder-general``; SP6:
``three-inner-parallel``; ``first-three-parallel`` and the mirrored three-parallel ones) also through ``Robot.ik_all``
(the analytic strategy, not numeric), checked by the numpy oracle
:func:`r3kin.kinematics.cascade_reference`. EAIK 1.2.2 flags every solution of the SP5
families as least squares and returns their roots only to ~1e-8 (up to ~1e-5 near a
double root), and its least-squares flags of the others miss now and then: for these
families its candidates within 1e-3 of the target are refined by Gauss-Newton on EAIK's
own FK before the sets are compared."""

from __future__ import annotations

import numpy as np
import pytest
from families_arms import KINDS, random_arm, robot_of
from hypothesis import given, settings
from hypothesis import strategies as st
from pin_reference import robot, sample_q

from r3kin.ik import families as F
from r3kin.kinematics import cascade_reference

seeds = st.integers(0, 2**32 - 1)
N = 20  # targets per arm


def _family_targets(rob, q):
    h, p, rh = F.arrays_of_chain(rob.chain)
    t = rob.fk(q)
    tt = t.copy()
    tt[:, :3, :3] = t[:, :3, :3] @ rh.T
    return h, p, t, tt


def _check(rob, kind, q) -> tuple[np.ndarray, np.ndarray]:
    h, p, t, tt = _family_targets(rob, q)
    fam = F.detect_family(h, p)
    assert fam is not None and fam.kind == kind
    theta, ok = F.solve(fam, tt)
    ch = rob.chain
    qs = (theta - ch.offset) * ch.sign
    n = q.shape[0]
    fk = rob.fk(qs.reshape(-1, 6)).reshape(n, 8, 4, 4)
    err = np.abs(fk - t[:, None]).max(axis=(2, 3))
    assert np.where(ok, err, 0.0).max() < 1e-10
    d = np.abs(np.angle(np.exp(1j * (qs - q[:, None])))).max(axis=2)
    assert np.where(ok, d, np.inf).min(axis=1).max() < 1e-7  # the generator is found
    return qs, ok


@pytest.mark.parametrize("kind", KINDS)
@given(seed=seeds)
def test_random_family_arms_solved_in_closed_form(kind: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    h, p = random_arm(kind, rng)
    rob = robot_of(h, p)
    _check(rob, kind, rng.uniform(-np.pi, np.pi, (N, 6)))


def test_robots_detected() -> None:
    assert F.detect_family(*F.arrays_of_chain(robot("ur5").chain)[:2]).kind == "three-parallel"
    fam = F.detect_family(*F.arrays_of_chain(robot("puma560").chain)[:2])
    assert fam is not None and fam.kind == "spherical-parallel"
    assert F.detect_family(*F.arrays_of_chain(robot("panda").chain)[:2]) is None \
        if robot("panda").dof == 6 else True


def test_bad_input_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="H must be"):
        F.detect_family(np.zeros((5, 3)), np.zeros((7, 3)))
    h, p = random_arm("three-parallel", np.random.default_rng(0))
    fam = F.detect_family(h, p)
    assert fam is not None
    with pytest.raises(ValueError, match="targets"):
        F.solve(fam, np.zeros((3, 3)))
    # Unreachable: no valid slot, finite least-squares angles.
    far = np.eye(4)
    far[:3, 3] = 100.0
    q, ok = F.solve(fam, far)
    assert not ok.any() and np.isfinite(q).all()


# ---------------------------------------------------------------------------------------
# Against EAIK (optional)
# ---------------------------------------------------------------------------------------


#: The families detected last (SP5, SP6 and the mirrored ones).
LATE_KINDS = KINDS[KINDS.index("spherical-general"):]


def _refined(bot, q: np.ndarray, pose: np.ndarray) -> np.ndarray | None:
    """EAIK's candidate ``q`` refined by Gauss-Newton on EAIK's FK (central differences),
    or None when it does not converge to 1e-11."""
    def res(x: np.ndarray) -> np.ndarray:
        return np.asarray((bot.fwdKin(x) - pose)[:3].ravel())
    r = res(q)
    for _ in range(8):
        if np.abs(r).max() < 1e-13:
            break
        jac = np.stack([(res(q + d) - res(q - d)) / 2e-7 for d in 1e-7 * np.eye(6)], axis=1)
        q = q - np.linalg.lstsq(jac, r, rcond=None)[0]
        r = res(q)
    return q if np.abs(r).max() < 1e-11 else None


def _eaik_set(bot, pose, refine: bool = False):
    sol = bot.IK(pose)
    if not refine:
        return np.array([q for q, ls in zip(sol.Q, sol.is_LS) if not ls]).reshape(-1, 6)
    near = [np.asarray(q) for q in sol.Q if np.abs(bot.fwdKin(q) - pose).max() < 1e-3]
    good = [x for x in (_refined(bot, q, pose) for q in near) if x is not None]
    return np.array(good).reshape(-1, 6)


def _same_sets(mine: np.ndarray, theirs: np.ndarray) -> bool:
    """Equal sets modulo 2 pi (duplicates of a singular target merged)."""
    def uniq(a: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for x in a:
            if all(np.abs(np.angle(np.exp(1j * (x - y)))).max() > 1e-6 for y in out):
                out.append(x)
        return out
    a, b = uniq(mine), uniq(theirs)
    return len(a) == len(b) and all(
        min(np.abs(np.angle(np.exp(1j * (x - y)))).max() for y in b) < 1e-6 for x in a)


def _compare(h: np.ndarray, p: np.ndarray, theta: np.ndarray, ok: np.ndarray,
             poses: np.ndarray, refine: bool = False) -> int:
    eaik = pytest.importorskip("eaik.IK_HP")
    # EAIK's own detection takes 1e-11 of float noise in an axis for a general axis.
    hh = np.where(np.abs(h) < 1e-9, 0.0, h)
    hh /= np.linalg.norm(hh, axis=1, keepdims=True)
    # EAIK 1.2.2 returns wrong solutions (FK off by ~1 m) when a parallel axis points the
    # other way (UR5's table has h3 = -h2): give it same-sense axes, R(-h, -t) = R(h, t).
    s = np.ones(6)
    for j in range(1, 6):
        for i in range(j):
            if np.linalg.norm(np.cross(hh[i], hh[j])) < 1e-9:
                s[j] = s[i] * np.sign(hh[i] @ hh[j])
    bot = eaik.HPRobot(hh * s[:, None], p)
    bad = 0
    for i in range(poses.shape[0]):
        bad += not _same_sets(theta[i][ok[i]], _eaik_set(bot, poses[i], refine) * s)
    return bad


def _equal_eaik(kind: str, seed: int, n: int) -> None:
    pytest.importorskip("eaik")
    rng = np.random.default_rng(seed)
    h, p = random_arm(kind, rng)
    theta = rng.uniform(-np.pi, np.pi, (n, 6))
    fam = F.detect_family(h, p)
    assert fam is not None and fam.kind == kind
    eaik = pytest.importorskip("eaik.IK_HP")
    bot = eaik.HPRobot(h, p)  # its FK is right for any axes
    poses = np.array([bot.fwdKin(t) for t in theta])
    got, ok = F.solve(fam, poses)
    assert _compare(h, p, got, ok, poses, refine=kind in LATE_KINDS) == 0


@pytest.mark.parametrize("kind", [k for k in KINDS if k not in LATE_KINDS])
@given(seed=seeds)
def test_random_family_arms_equal_eaik(kind: str, seed: int) -> None:
    _equal_eaik(kind, seed, N)


@pytest.mark.parametrize("kind", LATE_KINDS)
@settings(max_examples=15)
@given(seed=seeds)
def test_random_late_family_arms_equal_eaik(kind: str, seed: int) -> None:
    _equal_eaik(kind, seed, 8)


@pytest.mark.parametrize("kind", LATE_KINDS)
@settings(max_examples=15)
@given(seed=seeds)
def test_random_late_family_arms_ik_all_in_closed_form(kind: str, seed: int) -> None:
    """``Robot.ik_all`` on a random arm of the family (no strategy named): detected,
    answered by ``analytic``, every solution at 1e-10 by the numpy cascade oracle, the
    generator among them."""
    rng = np.random.default_rng(seed)
    h, p = random_arm(kind, rng)
    rob = robot_of(h, p)
    assert F.detect_family(*F.arrays_of_chain(rob.chain)[:2]).kind == kind
    for q in rng.uniform(-np.pi, np.pi, (4, 6)):
        target = cascade_reference(rob.chain, q)[1]
        sols = rob.ik_all(target, position_tol=1e-12, orientation_tol=1e-12)
        assert sols and all(s.strategy == "analytic" and s.success for s in sols)
        for s in sols:
            assert np.abs(cascade_reference(rob.chain, s.q)[1] - target).max() < 1e-10
        d = [np.abs(np.angle(np.exp(1j * (s.q - q)))).max() for s in sols]
        assert min(d) < 1e-7


@pytest.mark.parametrize("name", ["ur5", "puma560", "kinova"])
def test_robots_equal_eaik(name: str) -> None:
    pytest.importorskip("eaik")
    rob = robot(name)
    q = sample_q(rob, 100, seed=3)
    h, p, _, tt = _family_targets(rob, q)
    fam = F.detect_family(h, p)
    assert fam is not None
    theta, ok = F.solve(fam, tt)
    # EAIK on the canonical (H, P) — its own detection on the raw one may differ by the
    # 5e-13 m by which Kinova's axis 6 misses the wrist point.
    assert _compare(fam.H, fam.P, theta, ok, tt) == 0


@settings(max_examples=5)
@given(seed=seeds)
def test_redundant_holds_a_joint_for_an_sp5_family(seed: int) -> None:
    """A random 7R arm with a spherical wrist (axes 5-7 meet) and general axes 1-4: no
    other family fits any hold, so ``redundant`` holds joint 1 and solves the six others as
    ``spherical-general``; every solution reproduces the target (numpy cascade oracle)."""
    from r3kin.ik import reduction

    rng = np.random.default_rng(seed)
    h7, p7 = random_arm("spherical-general", rng)
    h = np.vstack([random_arm("spherical-general", rng)[0][:1], h7])  # a general axis 0
    p = np.vstack([rng.normal(scale=0.3, size=(1, 3)), p7])
    rob = robot_of(h, p)
    red = reduction.reduction(rob)
    assert red is not None and red.kind == "spherical-general" and red.joint == 0
    q = rng.uniform(-np.pi, np.pi, 7)
    target = cascade_reference(rob.chain, q)[1]
    sols = rob.ik_all(target, strategy="redundant", position_tol=1e-12, orientation_tol=1e-12)
    assert sols and all(s.strategy == "redundant" for s in sols)
    for s in sols:
        assert np.abs(cascade_reference(rob.chain, s.q)[1] - target).max() < 1e-10


@pytest.mark.parametrize("kind", LATE_KINDS)
def test_late_families_unreachable_target(kind: str) -> None:
    """Out of reach: no valid slot and finite angles from the kernel; ``ik`` says so
    (``success=False`` with a reason), never an exception or NaN."""
    h, p = random_arm(kind, np.random.default_rng(5))
    fam = F.detect_family(h, p)
    assert fam is not None and fam.kind == kind
    far = np.eye(4)
    far[:3, 3] = 100.0
    q, ok = F.solve(fam, far)
    assert not ok.any() and np.isfinite(q).all()
    res = robot_of(h, p).ik(far, strategy="analytic")
    assert not res.success and res.reason and np.isfinite(res.q).all()


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_wrist_centre_nearest_the_three_axes(seed: int) -> None:
    """``nearest_point``: three random lines through one point give that point; lines moved
    off it by up to 1e-3 give the least-squares point (no nearby point has a smaller sum of
    squared distances; the distances by the cross product, independently)."""
    from r3kin.ik.families.structure import nearest_point

    rng = np.random.default_rng(seed)
    c = rng.normal(size=3)
    h = rng.normal(size=(3, 3))
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    o = c + rng.normal(size=(3, 1)) * h  # a point on each line through c
    assert np.allclose(nearest_point(h, o), c, atol=1e-12)
    o2 = o + rng.uniform(-1e-3, 1e-3, size=(3, 3))

    def cost(x: np.ndarray) -> float:
        return float(sum(np.sum(np.cross(x - oj, hj) ** 2) for hj, oj in zip(h, o2)))

    x = nearest_point(h, o2)
    for d in rng.normal(size=(20, 3)) * 1e-4:
        assert cost(x) <= cost(x + d)


def test_a_family_code_out_of_range_is_refused_by_name() -> None:
    """The native solver of a code that names no family is refused, naming the codes (never
    a neighbouring family's solver)."""
    from r3kin.ik.families.dispatch import KINDS, address

    for bad in (-1, len(KINDS)):
        with pytest.raises(ValueError, match="three-parallel"):
            address(bad)


def test_the_native_solver_call_reads_strided_inputs_by_value_and_refuses_strided_outputs():
    """A family's solver is called through its address with data pointers
    (``dispatch.solve_family``): strided inputs give the contiguous inputs' roots, a
    strided output is refused (it could only be written wrongly)."""
    from r3kin.ik.families import dispatch
    from r3kin.ik.strategies import analytic

    rob = robot("puma560")
    s = analytic._setup(rob)
    addr = dispatch.address(s.kind)
    t = rob.fk(sample_q(rob, 4, seed=8))
    wide = np.zeros((4, 4, 8))
    wide[:, :, ::2] = t
    box = np.empty((0, 5))
    q = [np.empty((4, 8, 6)) for _ in range(2)]
    ok = [np.empty((4, 8), dtype=bool) for _ in range(2)]
    dispatch.solve_family(addr, s.h, s.p, t, q[0], ok[0], box)
    dispatch.solve_family(addr, np.asfortranarray(s.h), s.p, wide[:, :, ::2], q[1], ok[1], box)
    np.testing.assert_array_equal(q[0], q[1])
    assert ok[0].all() and np.array_equal(ok[0], ok[1])
    with pytest.raises(ValueError, match="C-contiguous"):
        dispatch.solve_family(addr, s.h, s.p, t, np.empty((4, 8, 12))[:, :, ::2], ok[0], box)
