"""``Robot.ik_all`` of one target returns an :class:`IKSolutionSet` (issue 15): the arrays of
the distinct solutions, and an immutable sequence of :class:`IKResult` equal, item by item,
to the results the general path builds; every solution checked by Pinocchio FK."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
from pin_reference import PinocchioFK, pose_errors, robot, sample_q
from search_arms import arm as search_arm

from r3kin import NvoTable, Robot, Row
from r3kin.ik import IKResult, IKSolutionSet
from r3kin.ik.families import BRANCHES
from r3kin.ik.solutions import _measured
from r3kin.ik.strategies import analytic

TOL = dict(position_tol=1e-12, orientation_tol=1e-12)
CLOSED_FORM = ("ur5", "kinova", "puma560")


@pytest.fixture(scope="module")
def pins(tmp_path_factory: pytest.TempPathFactory) -> dict[str, PinocchioFK]:
    """Pinocchio FK of the source URDF (UR5, Kinova) or of the table's export (PUMA 560,
    a DH table)."""
    out = {}
    for name in CLOSED_FORM:
        rob = robot(name)
        urdf = rob.table.source.get("kind") == "urdf"
        out[name] = PinocchioFK(rob) if urdf else \
            PinocchioFK.of_export(rob, Path(tmp_path_factory.mktemp(name)))
    return out


def _fields(r: IKResult) -> dict[str, object]:
    return {**r.__dict__, "q": None}


def _assert_same(a: IKResult, b: IKResult) -> None:
    """Equal in every field: q exactly, the rest by ==, and the same Python types."""
    assert isinstance(a, IKResult) and isinstance(b, IKResult)
    np.testing.assert_array_equal(a.q, b.q)
    assert _fields(a) == _fields(b)
    for f in ("success", "position_error", "orientation_error", "iterations", "reason",
              "within_limits"):
        assert type(getattr(a, f)) is type(getattr(b, f)), f


@pytest.mark.parametrize("name", CLOSED_FORM)
def test_items_equal_the_general_path_and_pinocchio(name: str,
                                                    pins: dict[str, PinocchioFK]) -> None:
    rob, pin = robot(name), pins[name]
    q = sample_q(rob, 12, seed=5)
    q[:3, 4] = 0.0  # wrist-singular targets: merged branches, fewer solutions
    targets = pin(q)  # the targets are Pinocchio's
    lo, hi = rob.limits[:, 0], rob.limits[:, 1]
    for t in targets:
        t = np.ascontiguousarray(t)
        for strategy in ("analytic", None):
            sols = rob.ik_all(t, strategy=strategy, **TOL)  # the compiled quick path
            assert type(sols) is IKSolutionSet and sols.strategy == "analytic"
            # what the general path builds: the strategy's solutions, each FK's verdict
            outs = analytic.all_solutions(rob, t, **TOL)
            expected = _measured(rob, "analytic", outs, t, {"mode": "pose", **TOL})
            assert 1 <= len(sols) == len(expected) <= 8
            for a, b in zip(sols, expected):
                _assert_same(a, b)
            assert sols == expected and expected == sols  # a list compares through the set
            # the arrays are the items'
            k = len(sols)
            assert sols.q.shape == (k, rob.dof)
            for arr in (sols.success, sols.within_limits, sols.position_error,
                        sols.orientation_error, sols.iterations):
                assert arr.shape == (k,)
            assert list(sols.labels) == [b.info["silhouette"] for b in expected]
            assert [tuple(r) for r in sols.branch.tolist()] == \
                [b.info["branch"] for b in expected]
            assert dict(sols.info) == {"structure": expected[0].info["structure"]}
            # Pinocchio: every q reaches the target within 1e-12, the errors are FK's of
            # exactly that q, the limit verdict is the limits'
            pe, ae = pose_errors(pin(sols.q), np.broadcast_to(t, (k, 4, 4)))
            assert pe.max() <= 1e-12 and ae.max() <= 1e-12
            np.testing.assert_allclose(sols.position_error, pe, rtol=0, atol=1e-14)
            np.testing.assert_allclose(sols.orientation_error, ae, rtol=0, atol=1e-14)
            inside = np.all((sols.q >= lo) & (sols.q <= hi), axis=1)
            np.testing.assert_array_equal(sols.within_limits, inside)
            np.testing.assert_array_equal(sols.success, inside)
            assert sols.reasons == tuple("converged" if x else
                                         "converged; solution outside joint limits"
                                         for x in inside)


def test_the_general_path_returns_the_same_set() -> None:
    """Naming an option takes the general path (the strategy's list, then
    :meth:`IKSolutionSet.from_results`): the same set as the quick path."""
    rob = robot("kinova")
    for t in rob.fk(sample_q(rob, 4, seed=9)):
        quick = rob.ik_all(t, strategy="analytic", **TOL)
        general = rob.ik_all(t, strategy="analytic", polish_iterations=2, **TOL)
        assert type(general) is IKSolutionSet and general == quick
        for name in ("q", "success", "within_limits", "position_error",
                     "orientation_error", "iterations", "branch"):
            np.testing.assert_array_equal(getattr(general, name), getattr(quick, name))
        assert (general.labels, general.reasons, general.strategy, dict(general.info)) == \
            (quick.labels, quick.reasons, quick.strategy, dict(quick.info))


def _ur5_set() -> IKSolutionSet:
    rob = robot("ur5")
    sols = rob.ik_all(rob.fk(np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.2])), **TOL)
    assert len(sols) == 8
    return sols


def test_sequence_protocol() -> None:
    sols = _ur5_set()
    items = list(sols)
    assert len(sols) == len(items) == 8 and bool(sols)
    assert all(type(s) is IKResult for s in items)
    for i in range(8):
        _assert_same(sols[i], items[i])
        _assert_same(sols[i - 8], items[i])  # negative indices count from the end
        np.testing.assert_array_equal(sols[i].q, sols.q[i])
        assert sols[np.int64(i)].info["silhouette"] == sols.labels[i]
    for bad in (8, -9, 100):
        with pytest.raises(IndexError, match="out of range for 8 solutions"):
            sols[bad]
    with pytest.raises(TypeError):
        sols[1.0]  # type: ignore[call-overload]
    for sl in (slice(1, 3), slice(None, None, -1), slice(5, 100), slice(3, 3),
               slice(-3, None), slice(None, None, 3)):
        part = sols[sl]
        assert type(part) is IKSolutionSet and part == items[sl]
        np.testing.assert_array_equal(part.q, sols.q[sl])
        assert part.labels == sols.labels[sl] and part.strategy == sols.strategy
    assert [s.q.tolist() for s in sols] == sols.q.tolist()
    assert [s.info["silhouette"] for s in reversed(sols)] == list(sols.labels[::-1])
    assert sols == items and items == sols and sols == tuple(items) and sols == sols[:]
    assert sols != items[:-1] and sols != [] and sols != "not a set"
    assert sols[2] in sols and sols.index(sols[2]) == 2 and sols.count(sols[5]) == 1
    moved = IKResult(sols.q[0] + 1.0, *list(_fields(sols[0]).values())[1:])
    assert moved not in sols
    with pytest.raises(ValueError, match="not in the set"):
        sols.index(moved)
    text = repr(sols)
    assert text.startswith("IKSolutionSet(8 solutions by 'analytic', ")
    assert all(lab in text for lab in sols.labels) and len(text.splitlines()) == 9


def test_an_unreachable_target_gives_an_empty_set() -> None:
    rob = robot("ur5")
    far = rob.fk(rob.zero())
    far[:3, 3] = (3.0, 0.0, 0.3)
    for opts in ({}, {"polish_iterations": 2}):  # the quick and the general path
        sols = rob.ik_all(far, strategy="analytic", **opts)
        assert type(sols) is IKSolutionSet and sols.strategy == "analytic"
        assert len(sols) == 0 and not sols and sols == [] and list(sols) == []
        assert sols.q.shape == (0, 6) and sols.success.shape == (0,)
        assert repr(sols) == "IKSolutionSet(0 solutions by 'analytic', 0 successful)"
        with pytest.raises(IndexError):
            sols[0]


def test_the_set_is_immutable() -> None:
    sols = _ur5_set()
    with pytest.raises(AttributeError, match="immutable"):
        sols.q = np.zeros((8, 6))  # type: ignore[misc]
    with pytest.raises(AttributeError, match="immutable"):
        sols.strategy = "numeric"  # type: ignore[misc]
    with pytest.raises(AttributeError, match="immutable"):
        del sols.labels
    rob = robot("ur5")
    general = rob.ik_all(rob.fk(np.array([0.3, -1.2, 1.5, -1.9, -1.57, 0.2])),
                         polish_iterations=2, **TOL)  # built by from_results
    assert general == sols
    for arr in (a for x in (sols, general, sols[1:3])
                for a in (x.q, x.success, x.within_limits, x.position_error,
                          x.orientation_error, x.iterations, x.branch)):
        assert arr is not None
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = arr[0]
        with pytest.raises(ValueError):
            arr.flags.writeable = True  # not even by turning the flag back on
    with pytest.raises(TypeError):
        sols.info["structure"] = "x"  # type: ignore[index]
    with pytest.raises(TypeError, match="unhashable"):
        hash(sols)
    # an item's q is its own copy: changing it leaves the set alone
    q0 = sols.q[0].copy()
    first = sols[0]
    first.q[:] = 0.0
    first.info["silhouette"] = "changed"
    np.testing.assert_array_equal(sols.q[0], q0)
    assert sols[0].info["silhouette"] == sols.labels[0] != "changed"
    # a pickled set comes back equal and still read-only
    back = pickle.loads(pickle.dumps(sols))
    assert type(back) is IKSolutionSet and back == sols and back.info == sols.info
    with pytest.raises(ValueError, match="read-only"):
        back.q[0, 0] = 1.0


def test_constructor_checks_and_from_results() -> None:
    q = np.array([[0.1, 0.2], [0.3, 0.4]])
    s = IKSolutionSet(q, [True, False], [True, False], [1e-13, 2e-13], [0.0, 0.0],
                      labels=["a", "b"], strategy="numeric", info={"x": 1})
    q[0, 0] = 9.0  # copied
    assert s.q[0, 0] == 0.1 and s.iterations.tolist() == [0, 0]
    assert s.reasons == ("converged", "converged; solution outside joint limits")
    assert s[1].info == {"silhouette": "b", "x": 1} and s.branch is None
    with pytest.raises(ValueError, match="2 entries in `labels`"):
        IKSolutionSet(q, [True, True], [True, True], [0, 0], [0, 0], labels=["a"],
                      strategy="numeric")
    with pytest.raises(ValueError, match=r"shape \(k, dof\)"):
        IKSolutionSet(q[0], [True], [True], [0], [0], labels=["a"], strategy="numeric")
    again = IKSolutionSet.from_results(list(s), dof=2, strategy="numeric")
    assert again == s and dict(again.info) == {"x": 1}
    other = IKResult(np.zeros(2), True, 0.0, 0.0, 0, "analytic", "converged", True, {})
    with pytest.raises(ValueError, match="come from 'numeric'"):
        IKSolutionSet.from_results([s[0], other], dof=2, strategy="numeric")


def _one_target(rob: Robot, seed: int) -> np.ndarray:
    q = sample_q(rob, 1, seed=seed)[0]
    return rob.fk(q)


@pytest.mark.parametrize(("name", "strategy", "options"), [
    ("brodtmann-fig2", None, {}),  # the paper's snap (parallel-plane)
    ("brodtmann-fig2", "convex", {}),
    ("brodtmann-fig3-scara", None, {}),
    ("ur5", "parallel-plane", {}),
    ("panda", "redundant", {}),
    ("panda", "numeric", {"samples": 4, "starts": 8}),
    ("search-parallel-23", "search", {}),
])
def test_every_strategy_returns_one_type(name: str, strategy: str | None,
                                         options: dict[str, object]) -> None:
    rob = search_arm("parallel-23") if name.startswith("search-") else robot(name)
    if name == "brodtmann-fig2":
        q = sample_q(rob, 1, seed=3)[0]
        q[5] = 0.0  # the snap's workspace without q0 (held wrist pitch)
        t = rob.fk(q)
    else:
        t = _one_target(rob, 3)
    sols = rob.ik_all(t, strategy=strategy, **options, **TOL)
    assert type(sols) is IKSolutionSet and len(sols) >= 1
    assert all(s.strategy == sols.strategy for s in sols)
    assert strategy is None or sols.strategy == strategy
    np.testing.assert_array_equal(np.array([s.q for s in sols]), sols.q)
    assert [s.info.get("silhouette", "") for s in sols] == list(sols.labels)
    assert sols.success.any()


def test_a_table_without_joints_gives_a_set_of_its_one_pose() -> None:
    rob = Robot(NvoTable(rows=(Row.fixed([0, 0, 1], 0.5),)))
    home = rob.fk(np.zeros(0))
    found = rob.ik_all(home)
    assert type(found) is IKSolutionSet and len(found) == 1 and found.q.shape == (1, 0)
    assert found.strategy == "none" and found[0].success
    missed = rob.ik_all(np.eye(4))
    assert type(missed) is IKSolutionSet and missed == [] and missed.strategy == "none"


@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_batch_solution_set_equals_the_single_target_set(name: str) -> None:
    rob = robot(name)
    q = sample_q(rob, 5, seed=13)
    q[0, 4] = 0.0  # a singular target: duplicates masked in both
    targets = rob.fk(q)
    batch = rob.ik_all(targets, strategy="analytic", **TOL)
    for i in range(len(targets)):
        got = batch.solution_set(i)
        want = rob.ik_all(targets[i], strategy="analytic", **TOL)
        assert type(got) is IKSolutionSet and len(got) == len(want) == batch.count[i]
        np.testing.assert_allclose(got.q, want.q, rtol=0, atol=1e-9)
        assert got.labels == want.labels and got.reasons == want.reasons
        np.testing.assert_array_equal(got.success, want.success)
        np.testing.assert_array_equal(got.within_limits, want.within_limits)
        np.testing.assert_array_equal(got.branch, BRANCHES[np.flatnonzero(batch.valid[i])])
        for a, b in zip(got, want):
            assert _fields(a).keys() == _fields(b).keys()
            assert (a.info, a.strategy, a.reason, a.iterations) == \
                (b.info, b.strategy, b.reason, b.iterations)
