"""Fuzzed IK requests: random 4x4 arrays (NaN, inf, non-orthonormal, huge), random shapes,
random option dicts, on several kinds of chain. Each request either gives a correct result
— ``success`` only with a finite ``q`` inside the limits whose pose, measured by the paper's
cascade (``Robot.forward``), is within the tolerances — or raises the typed error
(``ValueError`` / ``TypeError``); never another exception, never a hang (a deadline)."""

from __future__ import annotations

from datetime import timedelta
from functools import cache
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from search_arms import arm

import r3kin
from r3kin import NvoTable, Robot, Row
from r3kin.ik import IKResult, IKSolutionSet
from r3kin.rotation import rotation_distance

_junk = st.floats(allow_nan=True, allow_infinity=True, width=64)
_value = st.one_of(st.floats(-2.0, 2.0), st.sampled_from([np.nan, np.inf, -np.inf, 1e300,
                                                          -1e300, 0.0, 1.0]), _junk)

#: Option names a user might pass (valid for some strategy, misspelt, or common keywords).
_OPTION_VALUES: dict[str, Any] = {
    "q0": st.one_of(st.lists(st.floats(-3.0, 3.0), min_size=0, max_size=7),
                    st.lists(_value, min_size=1, max_size=7), st.just([1j, 0.0]),
                    st.just("zero")),
    "restarts": st.one_of(st.integers(0, 2), st.integers(-3, -1), st.just("2")),
    "restartz": st.integers(0, 2),
    "max_iterations": st.one_of(st.integers(1, 30), st.integers(-2, 0), st.floats(1, 5)),
    "max_iteratons": st.integers(1, 5),
    "timeout": st.one_of(st.floats(0.0, 0.05), st.floats(-1.0, 0.0), st.just(float("nan"))),
    "seed": st.integers(0, 2**31),
    "library": st.sampled_from([0, 16]),
    "fixed": st.sampled_from([{0: 0.3}, {"no-such-joint": 0.0}, {0: float("nan")}, {}]),
    "silhouette": st.sampled_from(["shoulder=+ elbow=+ wrist=+", "nope", "left"]),
    "elbow": st.sampled_from(["up", "down", "left", "right", "sideways"]),
    "base": st.sampled_from(["front", "back", "middle"]),
    "wrist": st.sampled_from(["+", "-", "wrist+", "?"]),
    "ball": st.sampled_from(["+", "-", "x"]),
    "polish_iterations": st.integers(0, 3),
    "position_tol": st.one_of(st.floats(0.0, 1e-3), st.sampled_from([-1e-9, float("nan"),
                                                                      float("inf")])),
    "orientation_tol": st.one_of(st.floats(0.0, 1e-3), st.sampled_from([-1.0, float("nan")])),
    "mode": st.sampled_from(["pose", "position", "position+yaw", "posture"]),
    "strategy": st.sampled_from([None, "auto", "numeric", "analytic", "scara", "left",
                                 "convex", "parallel-plane", "redundant", "search",
                                 "no-such-strategy"]),
}


@cache
def _robot(name: str) -> Robot:
    if name == "telescope":  # an unlimited stroke (limits omitted)
        return Robot(NvoTable(rows=(Row.rotary([0, 0, 1], 0.5, "j1"),
                                    Row.telescope([1, 0, 0], 0.5, "s1"))))
    if name == "no-joints":
        return Robot(NvoTable(rows=(Row.fixed([0, 0, 1], 0.5),)))
    if name == "search-arm":
        return arm("parallel-23")
    return r3kin.load(name)


_ROBOTS = ["ur5", "brodtmann-fig3-scara", "panda", "search-arm", "telescope", "no-joints"]


@pytest.fixture(scope="module", autouse=True)
def _compiled_kernels() -> None:
    """Solve once per robot and strategy before the fuzzers run: a cold numba compile
    (a fresh clone, as in CI) would otherwise count against the per-example deadline."""
    from r3kin.ik import STRATEGIES

    for name in _ROBOTS:
        rob = _robot(name)
        t = rob.fk(np.zeros(rob.dof))
        for strategy in [None, *STRATEGIES]:
            for call in (rob.ik, rob.ik_all):
                for target in (t, t[None]):
                    try:
                        call(target, strategy=strategy)  # reachable: FK of q = 0
                    except (ValueError, TypeError):
                        pass  # not applicable, or no such option for this strategy


@st.composite
def _targets(draw: st.DrawFn, rob: Robot) -> Any:
    """A target: an FK pose (perturbed or not), a random 4x4, or an odd shape."""
    kind = draw(st.sampled_from(["fk", "fk", "fk-batch", "junk", "shape", "perturbed"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    lim = np.where(np.isfinite(rob.limits), rob.limits, [-2.0, 2.0])
    if kind in ("fk", "perturbed"):
        t = rob.fk(rng.uniform(lim[:, 0], lim[:, 1]))
        if kind == "perturbed":
            i, j = draw(st.integers(0, 3)), draw(st.integers(0, 3))
            t[i, j] = draw(_value)
        return t
    if kind == "fk-batch":
        n = draw(st.integers(0, 3))
        return rob.fk(rng.uniform(lim[:, 0], lim[:, 1], size=(n, rob.dof)))
    if kind == "junk":
        return np.array([[draw(_value) for _ in range(4)] for _ in range(4)])
    shape = tuple(draw(st.lists(st.integers(0, 4), min_size=0, max_size=4)))
    return rng.normal(size=shape) * draw(st.sampled_from([1.0, 1e200]))


def _check(rob: Robot, target: Any, res: IKResult, opts: dict[str, Any]) -> None:
    t = np.asarray(target, dtype=float)
    mode = opts.get("mode", "pose")
    ptol = opts.get("position_tol", 1e-9)
    rtol = opts.get("orientation_tol", 1e-9)
    if mode == "position" and t.shape[-1:] == (3,):
        return  # a point target: checked through its pose below only for pose shapes
    ok = np.atleast_1d(np.asarray(res.success, dtype=bool))
    q = np.asarray(res.q, dtype=float).reshape(ok.size, rob.dof)
    tt = t.reshape(ok.size, 4, 4)
    for i in np.flatnonzero(ok):
        assert np.isfinite(q[i]).all()
        assert np.all(q[i] >= rob.limits[:, 0]) and np.all(q[i] <= rob.limits[:, 1])
        fwd = rob.forward(q[i])
        pose_p = fwd.points[-1]
        pose_r = fwd.rotations[-1] @ rob.chain.tool
        assert np.linalg.norm(pose_p - tt[i, :3, 3]) <= ptol * (1 + 1e-6) + 1e-15
        if mode == "pose":
            assert rotation_distance(pose_r, tt[i, :3, :3]) <= rtol * (1 + 1e-6) + 1e-15


@settings(deadline=timedelta(seconds=30))
@given(st.sampled_from(_ROBOTS), st.data())
def test_fuzzed_ik_requests_answer_correctly_or_raise_the_typed_error(name, data):
    rob = _robot(name)
    target = data.draw(_targets(rob))
    keys = data.draw(st.lists(st.sampled_from(sorted(_OPTION_VALUES)), max_size=3,
                              unique=True))
    opts = {k: data.draw(_OPTION_VALUES[k]) for k in keys}
    opts.setdefault("timeout", 0.05)  # keeps an unreachable numeric solve short
    if opts.get("strategy") is None:
        opts.pop("strategy", None)
    try:
        res = rob.ik(target, **opts)
    except (ValueError, TypeError):
        return
    _check(rob, target, res, opts)


@settings(deadline=timedelta(seconds=30))
@given(st.sampled_from(_ROBOTS), st.data())
def test_fuzzed_ik_all_requests_answer_correctly_or_raise_the_typed_error(name, data):
    rob = _robot(name)
    target = data.draw(_targets(rob))
    keys = data.draw(st.lists(st.sampled_from(["mode", "position_tol", "strategy", "elbow",
                                               "restartz", "q0"]), max_size=2, unique=True))
    opts = {k: data.draw(_OPTION_VALUES[k]) for k in keys}
    if opts.get("strategy") in (None, "numeric") and name != "telescope":
        opts.pop("strategy", None)  # numeric's multi-start enumeration is slow on 6 axes
    try:
        out = rob.ik_all(target, **opts)
    except (ValueError, TypeError):
        return
    ptol = opts.get("position_tol", 1e-9)
    if isinstance(out, IKSolutionSet):  # one target
        for res in out:
            _check(rob, target, res, opts)
        assert [r.success for r in out] == out.success.tolist()
    else:
        for i, k in zip(*np.nonzero(out.success)):
            q = out.q[i, k]
            assert np.isfinite(q).all() and out.position_error[i, k] <= ptol
            p = rob.forward(q).points[-1]
            assert np.linalg.norm(p - np.asarray(target)[i, :3, 3]) <= ptol * (1 + 1e-6) + 1e-15
