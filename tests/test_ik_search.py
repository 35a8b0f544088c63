"""1-D search IK of 6-axis arms without a closed form (issue 6, r3kin.ik.strategies.search): every
solution, checked by Pinocchio FK of each arm's own URDF export, against the generating
configuration and against multi-start numeric IK."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from pin_reference import PinocchioFK, pose_errors, robot
from search_arms import KINDS
from search_arms import arm as _arm
from strategies import unit_vectors

from r3kin import NvoTable, Robot, Row
from r3kin.ik.families.structure import structure as family_structure
from r3kin.ik.strategies import search

TOL = dict(position_tol=1e-12, orientation_tol=1e-12)
@pytest.fixture(scope="module")
def arms(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Robot, PinocchioFK]]:
    out = {}
    for kind in KINDS:
        rob = _arm(kind)
        out[kind] = (rob, PinocchioFK.of_export(rob, Path(tmp_path_factory.mktemp(kind))))
    return out


def _wrapped(d: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * d)))


def test_applies_only_where_no_closed_form_exists() -> None:
    for kind, (backwards, case) in KINDS.items():
        rob = _arm(kind)
        assert family_structure(rob) is None
        s = search.searchable(rob)
        assert s is not None and (s.backwards, s.case) == (backwards, case)
    for name in ("ur5", "kinova", "panda", "baxter-left-arm"):
        assert search.searchable(robot(name)) is None  # closed forms, or 7 axes
    # Joints 2 and 3 on one axis line (the row between them runs along it): 5 degrees of
    # freedom, infinitely many solutions, no search (hypothesis found this one).
    rows = list(_arm("parallel-23").table.rows)
    rows[2] = Row.fixed((0, 1, 0), 0.4)
    assert search.searchable(Robot(NvoTable(rows=tuple(rows), name="coincident"))) is None


@pytest.mark.parametrize("kind", list(KINDS))
def test_ik_all_contains_the_generator_and_every_solution_is_exact(
        kind: str, arms: dict[str, tuple[Robot, PinocchioFK]]) -> None:
    rob, pin = arms[kind]
    qg = np.random.default_rng(4).uniform(-3.1, 3.1, size=(60, 6))
    targets = pin(qg)
    sols = rob.ik_all(targets, strategy="search", **TOL)
    ti, si = np.nonzero(sols.valid)
    pe, ae = pose_errors(pin(sols.q[ti, si]), targets[ti])
    assert pe.max() <= 1e-12 and ae.max() <= 1e-12
    d = np.max(_wrapped(sols.q - qg[:, None, :]), axis=2)
    hit = np.any(sols.valid & (d < 1e-6), axis=1)
    # A general 6R arm has up to 16 solutions; the search finds the generator for 100 % of
    # 1000 targets on each arm (near-double roots closer than ~1e-4 rad may merge).
    assert hit.mean() >= 0.99
    assert np.all(sols.count <= 16)
    for i in range(3):  # distinct solutions
        qs = sols.q[i, sols.valid[i]]
        dd = np.max(_wrapped(qs[:, None] - qs[None]), axis=2) + np.eye(len(qs))
        assert np.all(dd > 1e-6)


def test_finds_what_multistart_numeric_finds(arms: dict[str, tuple[Robot, PinocchioFK]]
                                             ) -> None:
    rob, pin = arms["parallel-23"]
    qg = np.random.default_rng(8).uniform(-3.1, 3.1, size=(3, 6))
    for i in range(3):
        target = pin(qg[i])[0]
        found = np.array([s.q for s in rob.ik_all(target, strategy="search", **TOL)])
        multi = [s.q for s in rob.ik_all(target, strategy="numeric", starts=64, **TOL)]
        assert multi
        for q in multi:
            assert np.min(np.max(_wrapped(found - q), axis=1)) < 1e-6


def test_ik_nearest_q0_and_silhouette(arms: dict[str, tuple[Robot, PinocchioFK]]) -> None:
    rob, pin = arms["intersect-12"]
    qg = np.random.default_rng(9).uniform(-3.1, 3.1, size=(20, 6))
    targets = pin(qg)
    res = rob.ik(targets, q0=qg, strategy="search", **TOL)
    assert np.all(res.success)
    assert np.max(_wrapped(res.q - qg)) < 1e-9
    one = rob.ik(targets[0], strategy="search", silhouette=res.info["silhouette"][0], **TOL)
    assert one.success and one.info["silhouette"] == res.info["silhouette"][0]


def test_unreachable_target_is_reported() -> None:
    rob = _arm("parallel-23")
    far = np.eye(4)
    far[:3, 3] = (2.0, 0.0, 0.5)
    res = rob.ik(far, strategy="search", timeout=0.5)
    assert not res.success and res.reason and np.all(np.isfinite(res.q))
    assert rob.ik_all(far, strategy="search") == []


@st.composite
def _offset_wrist(draw: st.DrawFn) -> Robot:
    """Random 6R tables whose axes 5 and 6 meet and axes 2, 3 are parallel (random
    directions, lengths and offsets otherwise): no closed form, the search's first case."""
    u = [np.array(draw(unit_vectors(axis_aligned_bias=False))) for _ in range(5)]
    for a, b in ((0, 1), (1, 2), (2, 3), (3, 4)):
        assume(np.linalg.norm(np.cross(u[a], u[b])) > 0.3)
    d = [tuple(draw(unit_vectors(axis_aligned_bias=False))) for _ in range(4)]
    assume(np.linalg.norm(np.cross(d[0], u[1])) > 0.3)  # axes 2 and 3 on two lines
    ln = [draw(st.floats(0.05, 0.5)) for _ in range(5)]
    lim = dict(limits=(-3.1, 3.1))
    rows = (Row.rotary(tuple(u[0]), 0.1, "j1", **lim), Row.rotary(tuple(u[1]), 0.0, "j2", **lim),
            Row.fixed(d[0], ln[0]), Row.rotary(tuple(u[1]), 0.0, "j3", **lim),
            Row.fixed(d[1], ln[1]), Row.rotary(tuple(u[2]), 0.0, "j4", **lim),
            Row.fixed(d[2], ln[2]), Row.rotary(tuple(u[3]), ln[3], "j5", **lim),
            Row.rotary(tuple(u[4]), 0.0, "j6", **lim), Row.fixed(d[3], ln[4]))
    return Robot(NvoTable(rows=rows, name="offset-wrist"))


@settings(max_examples=20, deadline=None)
@given(_offset_wrist(), st.integers(0, 2**31))
def test_search_on_random_offset_wrist_arms(rob: Robot, seed: int) -> None:
    assume(family_structure(rob) is None)
    s = search.searchable(rob)
    assert s is not None and s.case == "parallel-23"
    qg = np.random.default_rng(seed).uniform(-3.1, 3.1, size=(4, 6))
    targets = rob.fk(qg)
    sols = rob.ik_all(targets, strategy="search", **TOL)
    ti, si = np.nonzero(sols.valid)
    reached = rob.fk(sols.q[ti, si])
    pe, ae = pose_errors(reached, targets[ti])
    assert pe.max(initial=0.0) <= 1e-12 and ae.max(initial=0.0) <= 1e-12
    d = np.max(_wrapped(sols.q - qg[:, None, :]), axis=2)
    assert np.any(sols.valid & (d < 1e-6), axis=1).sum() >= 3  # see the module docstring
