"""The IK verdict (FK-measured errors and the limit test): one target and a batch agree bit
for bit, and both agree with Pinocchio's FK of the source URDF."""

from __future__ import annotations

import numpy as np
import pytest
from pin_reference import PinocchioFK, pose_errors, robot, sample_q

from r3kin.ik.dispatch import SolverOutput, common_options
from r3kin.ik.verdict import verdict


def _requests(name: str, n: int = 24) -> tuple[object, np.ndarray, np.ndarray]:
    """``n`` configurations (some nudged outside the limits) and targets near their poses
    (exact, slightly off, far off), so every branch of the verdict is met."""
    rob = robot(name)
    q = sample_q(rob, n, seed=7)
    goal = rob.fk(q)
    far = rob.fk(sample_q(rob, n, seed=8))
    rng = np.random.default_rng(9)
    off = goal.copy()
    off[:, :3, 3] += rng.normal(scale=1e-10, size=(n, 3))
    t = np.where((np.arange(n) % 3 == 0)[:, None, None], goal,
                 np.where((np.arange(n) % 3 == 1)[:, None, None], off, far))
    lim = rob.limits
    q[::5, 0] = np.where(np.isfinite(lim[0, 1]), lim[0, 1] + 1e-9, q[::5, 0])
    return rob, q, t


@pytest.mark.parametrize("name", ["ur5", "panda"])
@pytest.mark.parametrize("mode", ["pose", "position", "position+yaw"])
def test_single_target_verdict_equals_the_batched_verdict_bit_for_bit(name: str,
                                                                      mode: str) -> None:
    rob, q, t = _requests(name)
    common = common_options(mode, 1e-9, 1e-9)
    batch = verdict("numeric", rob, SolverOutput(q=q, iterations=np.zeros(len(q), int)), t,
                    common)
    for i in range(len(q)):
        one = verdict("numeric", rob, SolverOutput(q=q[i].copy()), t[i], common)
        assert one.position_error == batch.position_error[i]  # exact: the same bits
        assert one.orientation_error == batch.orientation_error[i]
        assert one.success == batch.success[i]
        assert one.within_limits == batch.within_limits[i]
        assert one.reason == batch.reason[i]
        assert isinstance(one.success, bool) and isinstance(one.position_error, float)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_verdict_errors_and_limits_match_pinocchio(name: str) -> None:
    rob, q, t = _requests(name)
    res = verdict("numeric", rob, SolverOutput(q=q, iterations=np.zeros(len(q), int)), t,
                  common_options("pose", 1e-9, 1e-9))
    p_ref, a_ref = pose_errors(PinocchioFK(rob)(q), t)
    np.testing.assert_allclose(res.position_error, p_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.orientation_error, a_ref, rtol=0, atol=1e-12)
    inside = np.all((q >= rob.limits[:, 0]) & (q <= rob.limits[:, 1]), axis=1)
    np.testing.assert_array_equal(res.within_limits, inside)
    assert not inside.all() and inside.any()
    want = inside & (p_ref <= 1e-9 - 1e-12) & (a_ref <= 1e-9 - 1e-12)
    assert np.all(res.success[want]) and not np.any(res.success[~inside])


def test_non_finite_q_is_never_a_success_single_and_batched() -> None:
    rob, q, t = _requests("ur5", 6)
    q[2, 3] = np.nan
    q[4, 0] = np.inf
    common = common_options("pose", 1e-9, 1e-9)
    batch = verdict("numeric", rob, SolverOutput(q=q, iterations=np.zeros(6, int)), t, common)
    for i in (2, 4):
        one = verdict("numeric", rob, SolverOutput(q=q[i].copy()), t[i], common)
        for res, ok, pos in ((one, one.success, one.position_error),
                             (batch, batch.success[i], batch.position_error[i])):
            assert not ok and pos == np.inf
            assert "non-finite" in (res.reason if res is one else res.reason[i])
    assert batch.success[3]  # the finite rows are still measured (row 3: exact, inside)
