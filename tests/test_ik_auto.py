"""``strategy=None`` / ``"auto"``: applicable strategies in priority order, per target, the
first success wins; explicit strategies never fall back. Checked by the paper's cascade."""

from __future__ import annotations

import numpy as np
import pytest

import r3kin
from r3kin.ik import auto_strategies
from r3kin.kinematics import cascade_reference
from r3kin.rotation import rotation_distance


def cascade_pose(robot: r3kin.Robot, q: np.ndarray) -> np.ndarray:
    return cascade_reference(robot.chain, q)[1]


def targets_within_limits(robot: r3kin.Robot, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lim = np.where(np.isfinite(robot.limits), robot.limits, [-np.pi, np.pi])
    q = rng.uniform(lim[:, 0], lim[:, 1], size=(n, robot.dof))
    return q, np.array([cascade_pose(robot, qi) for qi in q])


@pytest.fixture(scope="module")
def gantry() -> r3kin.Robot:
    return r3kin.load("brodtmann-fig2-gantry")


def test_auto_falls_back_where_the_first_strategy_fails(gantry):
    # The snapping strategies hold the gantry strokes, so most targets that need gantry travel
    # are out of their reach; auto must go on to the next applicable strategy for those.
    _, targets = targets_within_limits(gantry, 12, seed=4)
    first = auto_strategies(gantry)[0]
    alone = gantry.ik(targets, strategy=first)
    assert not np.all(alone.success), "test needs targets the first strategy cannot solve"
    auto = gantry.ik(targets)
    assert np.all(auto.success), auto.reason
    used = np.array(auto.info["strategy"])
    assert np.all(used[alone.success] == first)  # where the first strategy works, it is used
    assert np.all(used[~alone.success] != first)  # elsewhere a later one took over
    for qi, ti in zip(auto.q, targets):
        pose = cascade_pose(gantry, qi)
        assert np.linalg.norm(pose[:3, 3] - ti[:3, 3]) <= 1e-9
        assert rotation_distance(pose[:3, :3], ti[:3, :3]) <= 1e-9
        assert gantry.within_limits(qi)


def test_auto_single_equals_batched_verdicts(gantry):
    _, targets = targets_within_limits(gantry, 4, seed=9)
    batch = gantry.ik(targets)
    for i, t in enumerate(targets):
        one = gantry.ik(t)
        assert one.success == batch.success[i]
        assert one.strategy == batch.info["strategy"][i]


def test_explicit_strategy_does_not_fall_back(gantry):
    _, targets = targets_within_limits(gantry, 12, seed=4)
    first = auto_strategies(gantry)[0]
    res = gantry.ik(targets, strategy=first)
    assert res.strategy == first
    assert all(not r.startswith(f"{first}:") for r in res.reason)  # no chain prefixes


def test_unreachable_target_reports_every_strategy_tried():
    robot = r3kin.load("brodtmann-fig2")
    far = np.eye(4)
    far[:3, 3] = [10.0, 0.0, 1.0]  # 10 m away; the arm reaches ~2.4 m
    res = robot.ik(far, timeout=0.2)
    assert not res.success
    assert np.all(np.isfinite(res.q))
    tried = res.info["tried"]
    assert len(tried) >= 2
    assert all(": " in t for t in tried)
    assert res.reason == "; ".join(tried)
