"""Calibration against synthetic truth: perturbed bundled arms, measured by their own FK.

The truth is built in ``calibration_truth`` with ``dataclasses.replace`` and ``Robot.fk``;
the calibrated table is judged on fresh configurations it never saw.
"""

from __future__ import annotations

import numpy as np
import pytest
from calibration_truth import perturbed

import r3kin
from r3kin.calibration import Model, calibrate, parameters, plan_configurations
from r3kin.calibration.jacobian import identification_jacobian
from r3kin.calibration.rigid import exp_so3, log_so3, matrix_from_quat, quat_from_matrix


def _fresh_error(res, truth, n=1000):
    q = truth.configurations(n, 99)
    a, b = res.robot.fk(q), truth.poses(q)
    pos = np.linalg.norm(a[:, :3, 3] - b[:, :3, 3], axis=1).max()
    rot = np.abs(log_so3(a[:, :3, :3] @ np.swapaxes(b[:, :3, :3], -1, -2))).max()
    return pos, rot


@pytest.mark.parametrize("name", ["ur5", "panda", "puma560", "brodtmann-fig2-gantry"])
def test_noise_free_calibration_recovers_the_truth(name):
    truth = perturbed(name)
    q = truth.configurations(200, 2)
    res = calibrate(truth.nominal, q, truth.poses(q))
    assert res.converged
    before = _fresh_error(type("R", (), {"robot": truth.nominal})(), truth)
    assert before[0] > 1e-3  # the perturbation is visible
    pos, rot = _fresh_error(res, truth)
    assert pos <= 1e-8 and rot <= 1e-8
    # the written table reads back to the same kinematics
    text = r3kin.tablefile.format_table(res.table)
    again = r3kin.Robot(r3kin.tablefile.parse_table(text))
    qf = truth.configurations(50, 7)
    assert np.abs(again.fk(qf) - res.robot.fk(qf)).max() < 1e-12
    assert again.joint_names == truth.nominal.joint_names


def test_noise_holdout_error_is_the_noise_level():
    truth = perturbed("ur5", seed=4)
    n = 250
    q = truth.configurations(n, 3)
    sp, sr = 0.05e-3, np.deg2rad(0.01)
    meas, dp = truth.noisy_poses(q, sp, sr, seed=8)
    res = calibrate(truth.nominal, q, meas, holdout=0.2, sigma=(sp, sr), seed=1)
    assert res.n_holdout == 50
    hold = np.setdiff1d(np.arange(n), np.sort(np.random.default_rng(1).permutation(n)[50:]))
    noise = np.sqrt(np.mean(np.sum(dp[hold] ** 2, axis=1)))
    assert res.holdout_after.stats()["position_rms"] <= 1.2 * noise
    assert res.holdout_before.stats()["position_rms"] > 20 * noise


def test_outliers_are_down_weighted():
    truth = perturbed("ur5", seed=2)
    q = truth.configurations(120, 5)
    meas = truth.poses(q)
    meas[:6, :3, 3] += 0.02  # six gross outliers (2 cm)
    robust = calibrate(truth.nominal, q, meas)
    plain = calibrate(truth.nominal, q, meas, robust=False)
    assert robust.outliers >= 6
    assert _fresh_error(plain, truth)[0] > 1e-3  # least squares is pulled off by them
    assert _fresh_error(robust, truth)[0] < 1e-8


def test_position_only_names_the_unidentifiable_parameters():
    truth = perturbed("ur5", seed=3, tool=False)
    q = truth.configurations(150, 4)
    points = truth.poses(q)[:, :3, 3]
    res = calibrate(truth.nominal, q, points, params="lengths,offsets,directions,base")
    held = {h.param.name: h.reason for h in res.held}
    # the TCP lies on the last axis: its offset cannot move a point on it
    assert held["offset wrist_3_joint"] == "unidentifiable"
    assert "offset wrist_3_joint: unidentifiable" in res.summary()
    qf = truth.configurations(500, 11)
    err = np.linalg.norm(res.robot.fk(qf)[:, :3, 3] - truth.poses(qf)[:, :3, 3], axis=1)
    assert err.max() < 1e-8
    res_tool = calibrate(truth.nominal, q, points, params="tool")
    assert {"tool.rx", "tool.ry", "tool.rz"} <= {h.param.name for h in res_tool.held
                                                 if h.reason == "unidentifiable"}


def test_coupled_parameters_are_named_and_held():
    truth = perturbed("ur5")
    q = truth.configurations(100, 2)
    res = calibrate(truth.nominal, q, truth.poses(q), params="base,offsets")
    held = {h.param.name: h for h in res.held}
    assert held["offset shoulder_pan_joint"].reason == "coupled"
    assert "base.rz" in held["offset shoulder_pan_joint"].partners


@pytest.mark.parametrize("name", ["ur5", "kinova", "brodtmann-fig2-gantry"])
def test_analytic_jacobian_columns_match_central_differences(name):
    robot = r3kin.load(name)
    rng = np.random.default_rng(0)
    base = np.eye(4)
    base[:3, :3], base[:3, 3] = exp_so3(rng.normal(size=3) * 0.3), rng.normal(size=3) * 0.1
    tool = np.eye(4)
    tool[:3, :3], tool[:3, 3] = exp_so3(rng.normal(size=3) * 0.3), rng.normal(size=3) * 0.1
    model = Model(robot.table, base, tool)
    from r3kin.calibration.plan import random_configurations

    q = random_configurations(robot, 20, 1)
    params = parameters(robot.table)
    jac = identification_jacobian(model, q, params)
    h = 1e-6
    for c, p in enumerate(params):
        plus = model.step([p], np.array([h])).poses(q)
        minus = model.step([p], np.array([-h])).poses(q)
        dx = (plus[:, :3, 3] - minus[:, :3, 3]) / (2 * h)
        dr = log_so3(plus[:, :3, :3] @ np.swapaxes(minus[:, :3, :3], -1, -2)) / (2 * h)
        ref = np.concatenate([dx, dr], axis=1)
        assert np.abs(jac[:, :, c] - ref).max() < 1e-6, p.name


def test_plan_beats_random_configurations():
    robot = r3kin.load("ur5")
    plan = plan_configurations(robot, 30, candidates=400)
    assert plan.q.shape == (30, 6)
    assert robot.within_limits(plan.q).all()
    assert plan.observability > plan.random_observability


def test_rotation_helpers_round_trip():
    rng = np.random.default_rng(3)
    w = rng.normal(size=(200, 3))
    w *= (rng.uniform(0, np.pi, 200) / np.linalg.norm(w, axis=1))[:, None]
    w[0] = [np.pi, 0, 0]
    w[1] = [1e-12, 0, 0]
    r = exp_so3(w)
    assert np.abs(exp_so3(log_so3(r)) - r).max() < 1e-12
    assert np.abs(matrix_from_quat(quat_from_matrix(r)) - r).max() < 1e-12
    assert np.abs(log_so3(r)[2:] - w[2:]).max() < 1e-9


def test_bad_arguments_are_refused():
    robot = r3kin.load("ur5")
    q = np.zeros((5, 6))
    with pytest.raises(ValueError, match="points"):
        calibrate(robot, q, np.zeros((5, 2)))
    with pytest.raises(ValueError, match="unknown parameter group"):
        calibrate(robot, q, robot.fk(q), params="lengths,colours")
    with pytest.raises(ValueError, match="holdout"):
        calibrate(robot, q, robot.fk(q), holdout=1.5)
