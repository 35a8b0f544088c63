"""Continuous path control: the straight line, follow(), the telescope singularity of Fig. 6d,
and the ``r3kin path`` motion protocol."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pin_reference import PinocchioFK
from test_ik_planar import sides

import r3kin
from r3kin.cli import main
from r3kin.ik.path import line
from r3kin.ik.strategies import planar
from r3kin.rotation import rotation_distance


@pytest.fixture(scope="module")
def fig2() -> r3kin.Robot:
    return r3kin.load("brodtmann-fig2")


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_line_interpolates_position_and_orientation() -> None:
    a = np.eye(4)
    a[:3, 3] = [1.0, 2.0, 3.0]
    b = np.eye(4)
    b[:3, :3] = rz(2.5) @ ry(0.7)
    b[:3, 3] = [-1.0, 0.0, 5.0]
    poses = line(a, b, 11)
    np.testing.assert_allclose(poses[0], a, atol=1e-15)
    np.testing.assert_allclose(poses[-1], b, atol=1e-12)
    np.testing.assert_allclose(np.diff(poses[:, :3, 3], axis=0),
                               np.broadcast_to(0.1 * (b - a)[:3, 3], (10, 3)), atol=1e-14)
    steps = rotation_distance(poses[:-1, :3, :3], poses[1:, :3, :3])
    total = float(rotation_distance(a[:3, :3], b[:3, :3]))
    np.testing.assert_allclose(steps, total / 10, atol=1e-12)  # constant angular rate
    with pytest.raises(ValueError, match="steps"):
        line(a, b, 1)


def fig2_line(rob: r3kin.Robot, steps: int, short: bool = False) -> tuple[np.ndarray, ...]:
    """A straight line across the Fig. 2 arm's workspace (1.4 m long, the orientation turns
    by 40 deg on the way; ``short``: 0.7 m in another direction, which the semi-automatic hand
    pose covers without reaching a singular value), from a hand pose q0."""
    q0 = rob.to_si([10, 30, -60, 40, -20, 0, 30, 40])
    a = rob.fk(q0)
    b = a.copy()
    b[:3, :3] = rz(0.4) @ a[:3, :3] @ ry(0.5)
    b[:3, 3] += [-0.3, 0.6, 0.2] if short else [-0.6, 0.9, -0.8]
    return line(a, b, steps), q0


@pytest.mark.parametrize("strategy", ["convex", "semi-automatic"])
def test_straight_line_1000_steps(fig2: r3kin.Robot, strategy: str,
                                  tmp_path_factory: pytest.TempPathFactory) -> None:
    poses, q0 = fig2_line(fig2, 1000)
    motion = fig2.follow(poses, strategy=strategy, q0=q0)
    assert motion.ok, set(motion.reasons)
    pin = PinocchioFK.of_export(fig2, tmp_path_factory.mktemp("urdf"))
    reached = pin(motion.q)
    dev = np.linalg.norm(reached[:, :3, 3] - poses[:, :3, 3], axis=1)
    assert dev.max() <= 1e-8 and motion.max_deviation <= 1e-8
    assert rotation_distance(reached[:, :3, :3], poses[:, :3, :3]).max() <= 1e-8
    # no jump: 1.4 mm / 0.05 deg steps move no joint by more than 0.5 deg ...
    assert motion.joint_steps.max() <= math.radians(0.5)
    # ... the silhouette stays: the sides of D and G, and for semi-automatic every joint on
    # q0's side of its singular values ...
    sd, sg = sides(fig2, motion.q)
    assert np.all(sd == sd[0]) and np.all(sg == sg[0])
    if strategy == "semi-automatic":
        st = planar.structure(fig2)
        assert st is not None
        sig = planar.signature(st, fig2.chain.joint_values(motion.q))
        assert np.all(sig == planar.signature(st, fig2.chain.joint_values(q0[None])))
    # ... and the joint step is first order in the Cartesian step (halving halves it)
    finer = fig2.follow(line(poses[0], poses[-1], 1999), strategy=strategy, q0=q0)
    ratio = finer.joint_steps.max() / motion.joint_steps.max()
    assert 0.4 < ratio < 0.6
    assert finer.lipschitz == pytest.approx(motion.lipschitz, rel=0.1)


def test_strategies_keep_their_silhouette_along_a_path(fig2: r3kin.Robot) -> None:
    poses, q0 = fig2_line(fig2, 200)
    for strategy in ("concave", "zigzag-a", "zigzag-b", "parallel"):
        motion = fig2.follow(poses, strategy=strategy, q0=q0)
        assert motion.ok and motion.max_deviation <= 1e-8, strategy
        assert motion.joint_steps.max() <= math.radians(3.0), strategy
        res = fig2.ik(poses, strategy=strategy, q0=motion.q)
        assert len(set(res.info["silhouette"])) == 1, strategy


def telescope_path(steps: int) -> np.ndarray:
    """Fig. 6 c-f: H moves along G/H (60 deg from vertical, in the plane y = 0.1 m through
    C), so the point G' passes through C: the arm E/F folds onto C/D (the singular point)."""
    g = math.radians(60.0)
    gh = np.array([math.sin(g), 0.0, math.cos(g)])
    c = np.array([0.0, 0.1, 0.15])
    rot = ry(g) @ rz(0.5) @ ry(-0.3)  # wrist chosen so that I/J continues G/H (J/K = 0)

    def pose(s: float) -> np.ndarray:
        t = np.eye(4)
        t[:3, :3] = rot
        t[:3, 3] = c + (s + 0.75 + 0.5) * gh
        return t

    return line(pose(0.3), pose(-0.3), steps)


def widened(rob: r3kin.Robot) -> r3kin.Robot:
    """The Fig. 2 arm with D/E allowed beyond +-180 deg (a continuous elbow)."""
    rows = list(rob.table.rows)
    spec = dataclasses.replace(rows[3].joints[0], limits=(-270.0, 270.0))
    rows[3] = dataclasses.replace(rows[3], joints=(spec,))
    return r3kin.Robot(dataclasses.replace(rob.table, rows=tuple(rows)))


def test_telescope_passes_through_the_fig6d_singularity(fig2: r3kin.Robot) -> None:
    rob = widened(fig2)
    poses = telescope_path(601)  # step 300 is exactly the singular point
    start = rob.ik(poses[0], strategy="parallel", axis=math.radians(60.0))
    assert start.success
    motion = rob.follow(poses, strategy="telescope", q0=start.q)
    assert motion.ok, set(motion.reasons)
    assert motion.max_deviation <= 1e-8
    assert motion.joint_steps.max() <= math.radians(0.2)  # smooth through the fold
    de = np.degrees(motion.q[:, 2])
    assert de.min() < -180.0 < de.max()  # D/E passes through the folded pose ...
    pts = rob.points(motion.q)
    np.testing.assert_allclose(pts[300, 5, [0, 2]], pts[300, 2, [0, 2]], atol=1e-9)  # G' = C
    gh = pts[:, 7] - pts[:, 6]
    np.testing.assert_allclose(gh, np.broadcast_to(gh[0], gh.shape), atol=1e-9)  # G/H fixed


def test_telescope_singularity_with_limits_is_refused_not_jumped(fig2: r3kin.Robot) -> None:
    poses = telescope_path(601)
    start = fig2.ik(poses[0], strategy="parallel", axis=math.radians(60.0))
    motion = fig2.follow(poses, strategy="telescope", q0=start.q)
    assert not motion.ok and np.all(np.isfinite(motion.q))
    assert motion.success[:300].all() and not motion.success[301:].any()
    assert motion.joint_steps.max() <= math.radians(0.2)  # never a 360 deg jump
    assert "limits" in motion.reasons[-1]


def test_scara_path(tmp_path: Path) -> None:
    rob = r3kin.load("brodtmann-fig3-scara")
    a = rob.fk(rob.to_si([-30, 90, 60, 50, 10, -20]))
    b = rob.fk(rob.to_si([20, 40, 20, -50, -10, 10]))
    motion = rob.follow(line(a, b, 300), q0=rob.to_si([-30, 90, 60, 50, 10, -20]))
    assert motion.ok and motion.strategy == "scara"
    assert motion.max_deviation <= 1e-9 and motion.joint_steps.max() <= math.radians(2.0)


def test_cli_writes_the_motion_protocol(tmp_path: Path, fig2: r3kin.Robot) -> None:
    out = tmp_path / "motion.csv"
    args = ["path", "brodtmann-fig2", "--from", "q:10,30,-60,40,-20,0,30,40", "--to",
            "1233.25,971.9,-132.1", "--steps", "25", "--strategy", "semi-automatic", "--dt", "0.02",
            "-o", str(out)]
    assert main(args) == 0
    with out.open() as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header == ["step", "time", *[f"q:{n}" for n in fig2.joint_names], "tcp_x", "tcp_y",
                      "tcp_z", "deviation"]
    data = np.array(rows[1:], dtype=float)
    assert data.shape == (25, len(header))
    np.testing.assert_allclose(data[:, 1], 0.02 * np.arange(25))
    np.testing.assert_allclose(data[0, 2:10], [10, 30, -60, 40, -20, 0, 30, 40], atol=1e-9)
    np.testing.assert_allclose(data[-1, 10:13], [1233.25, 971.9, -132.1], atol=1e-6)  # mm
    q = fig2.to_si(data[:, 2:10].tolist())
    np.testing.assert_allclose(fig2.fk(q)[:, :3, 3] * 1000, data[:, 10:13], atol=1e-9)
    assert data[:, -1].max() < 1e-6
    js = tmp_path / "motion.json"
    assert main([*args[:-1], str(js)]) == 0
    doc = json.loads(js.read_text())
    assert doc["units"] == {"length": "mm", "angle": "deg", "time": "s"}
    assert doc["joint_names"] == list(fig2.joint_names) and len(doc["steps"]) == 25
    assert set(doc["steps"][0]) == {"step", "time", "q", "tcp", "deviation"}
    np.testing.assert_allclose(doc["steps"][-1]["q"], data[-1, 2:10])
    assert main(["path", "brodtmann-fig2", "--from", "1,2", "--to", "1,2,3", "-o",
                 str(tmp_path / "x.csv")]) == 2
    assert not (tmp_path / "x.csv").exists()


def ur5_line(rob: r3kin.Robot, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """A UR5 line (0.27 m, the tool turning 0.3 rad about z) from a non-singular q0."""
    q0 = np.array([0.3, -1.2, 1.5, -1.5, -1.5, 0.2])
    a = rob.fk(q0)
    b = a.copy()
    b[:3, 3] += [-0.15, 0.2, 0.1]
    b[:3, :3] = rz(0.3) @ a[:3, :3]
    return line(a, b, steps), q0


def scara_line(rob: r3kin.Robot, steps: int) -> tuple[np.ndarray, np.ndarray]:
    q0 = rob.to_si([-30, 90, 60, 50, 10, -20])
    return line(rob.fk(q0), rob.fk(rob.to_si([20, 40, 20, -50, -10, 10])), steps), q0


def telescope_start(rob: r3kin.Robot, steps: int) -> tuple[np.ndarray, np.ndarray]:
    poses = telescope_path(steps)
    return poses, rob.ik(poses[0], strategy="parallel", axis=math.radians(60.0)).q


PATHS = [("brodtmann-fig2", s, fig2_line) for s in
         (None, "convex", "concave", "zigzag-b", "parallel", "semi-automatic")]
PATHS += [("widened", "telescope", telescope_start), ("brodtmann-fig3-scara", None, scara_line),
          ("ur5", "convex", ur5_line), ("ur5", "semi-automatic", ur5_line)]


@pytest.mark.parametrize(("name", "strategy", "path"), PATHS)
def test_follow_steps_are_exact_and_continuous(name: str, strategy: str | None, path: Any,
                                               fig2: r3kin.Robot,
                                               tmp_path: Path) -> None:
    """Every step of ``follow`` reaches its pose by Pinocchio's FK of the URDF export to
    1e-12 (m, rad) inside the limits, and the joints move continuously: no step of 0.6 mm /
    0.1 deg moves a joint by more than 2 deg, and with twice the steps (two thirds for
    semi-automatic's iterated catch) every joint step halves."""
    rob = widened(fig2) if name == "widened" else r3kin.load(name)
    poses, q0 = path(rob, 301 if name == "widened" else 200)
    motion = rob.follow(poses, strategy=strategy, q0=q0)
    assert motion.ok, set(motion.reasons)
    pin = PinocchioFK.of_export(rob, tmp_path)
    reached = pin(motion.q)
    assert np.linalg.norm(reached[:, :3, 3] - poses[:, :3, 3], axis=1).max() <= 1e-12
    assert rotation_distance(reached[:, :3, :3], poses[:, :3, :3]).max() <= 1e-12
    assert np.all(rob.within_limits(motion.q))
    jumps = np.abs(np.diff(motion.q, axis=0)).max(axis=1)
    np.testing.assert_array_equal(jumps, motion.joint_steps)
    assert jumps.max() <= math.radians(2.0)
    finer = rob.follow(line(poses[0], poses[-1], 2 * poses.shape[0] - 1), strategy=strategy,
                       q0=q0)
    assert finer.ok
    assert finer.joint_steps.max() <= (0.67 if strategy == "semi-automatic" else 0.6) * \
        jumps.max()


def test_telescope_quick_step_equals_the_general_path(fig2: r3kin.Robot,
                                                      tmp_path: Path) -> None:
    """``follow``'s telescope step (:func:`planar.quick_axis`, the fixed axis on the quick
    path) is ``Robot.ik(..., strategy="telescope", axis=...)`` field by field, its errors
    Pinocchio's, on poses near and at the Fig. 6d fold and on unreachable ones."""
    from ik_compare import same_result

    rob = widened(fig2)
    poses, q0 = telescope_start(rob, 61)
    far = poses[:4].copy()
    far[:, :3, 3] *= 4.0
    axis = planar.telescope_axis(rob, poses[0], poses[-1], q0)
    pin = PinocchioFK.of_export(rob, tmp_path)
    rng = np.random.default_rng(1)
    taken = 0
    for t in np.concatenate([poses, far]):
        guess = q0 + rng.normal(0.0, 0.05, q0.shape)
        quick = planar.quick_axis(rob, t, guess, 1e-9, 1e-9, "telescope", axis)
        general = rob.ik(t, strategy="telescope", q0=guess, axis=axis)
        assert quick is not None and same_result(quick, general)
        reached = pin(quick.q[None])[0]
        assert abs(float(np.linalg.norm(reached[:3, 3] - t[:3, 3]))
                   - quick.position_error) < 1e-12
        taken += quick.success
    assert 30 <= taken <= poses.shape[0]
