"""The quick single-target paths (``Strategy.quick``: one compiled call that solves and
measures) give exactly the general path's result — q bit for bit, verdict, errors,
reason, strategy, info — and their errors are Pinocchio's FK errors of the q returned.

The general path is forced by naming an option at its default value; the quick functions
are also called directly, so a quick path that silently declines (None) for a target the
strategy solves itself fails the test.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from ik_compare import same_result
from pin_reference import PinocchioFK, pose_errors, robot, sample_q

from r3kin.ik import dispatch
from r3kin.ik.strategies.redundant_candidates import STEP

#: (robot, strategy (None: auto), an option of it at its default value, with q0)
CASES: list[tuple[str, str | None, dict[str, Any], bool]] = [
    ("ur5", "numeric", {"restarts": 200}, False),
    ("ur5", "convex", {"polish_steps": 0}, False),
    ("ur5", "semi-automatic", {"polish_steps": 0}, False),
    ("ur5", "semi-automatic", {"polish_steps": 0}, True),
    ("panda", None, {"step": STEP}, False),
    ("panda", "numeric", {"restarts": 200}, False),
    ("xarm7", "redundant", {"step": STEP}, False),
    ("kinova", "numeric", {"library": 4096}, False),
    ("brodtmann-fig2", None, {"base": None}, False),
    ("brodtmann-fig2", None, {"base": None}, True),
    ("brodtmann-fig2", "concave", {"polish_steps": 0}, False),
    ("brodtmann-fig2", "zigzag-a", {"polish_steps": 0}, True),
    ("brodtmann-fig2", "parallel", {"elbow": None}, False),
    ("brodtmann-fig2", "parallel", {"elbow": None}, True),
    ("brodtmann-fig2", "telescope", {"elbow": None}, True),
    ("brodtmann-fig2", "semi-automatic", {"elbow": None}, True),
    ("brodtmann-fig3-scara", None, {"ball": None}, False),
    ("brodtmann-fig3-scara", "scara", {"ball": None}, True),
    ("brodtmann-fig3-scara", "left", {"ball": None}, False),
]


@pytest.mark.parametrize(("name", "strategy", "default", "with_q0"), CASES)
def test_quick_path_equals_the_general_path(name: str, strategy: str | None,
                                            default: dict[str, Any], with_q0: bool,
                                            tmp_path: Path) -> None:
    rob = robot(name)
    if name == "kinova":
        from r3kin.ik.strategies import numeric
        assert default["library"] == numeric.LIBRARY_SIZE
    q = sample_q(rob, 8, seed=5)
    if name == "brodtmann-fig2":
        q[:, 5] = 0.0  # the held wrist pitch: the snap's workspace without q0
    targets = rob.fk(q)
    targets[6:, :3, 3] *= 4.0  # out of reach
    q0s = np.clip(q + 0.02, rob.limits[:, 0], rob.limits[:, 1]) if with_q0 else [None] * 8
    first = dispatch.quick_strategy(rob, strategy, "quick")
    assert first is not None and first.quick is not None
    alone = len(dispatch.chain_of(rob, strategy)) == 1
    pin = PinocchioFK.of_export(rob, tmp_path) if name.startswith("brodtmann") \
        else PinocchioFK(rob)
    quick_count = 0
    for k, (t, q0) in enumerate(zip(targets, q0s)):
        tol = 1e-9 if k % 2 else 1e-12
        opts = dict(position_tol=tol, orientation_tol=tol)
        general = rob.ik(t, strategy=strategy, q0=q0, **opts, **default)
        direct = first.quick(rob, t, q0, tol, tol)
        assert same_result(rob.ik(t, strategy=strategy, q0=q0, **opts), general)
        own = general.strategy == first.name
        if direct is not None and (direct.success or alone):  # what the dispatcher takes
            quick_count += 1
            assert same_result(direct, general)
            pe, ae = pose_errors(pin(direct.q[None]), t[None])
            assert abs(pe[0] - direct.position_error) < 1e-12
            assert abs(ae[0] - direct.orientation_error) < 1e-12
        elif own and (general.success or alone):
            pytest.fail(f"the quick path declined target {k} that {first.name} solved")
        assert type(general.success) is bool
    assert quick_count >= 4 + 2 * alone


@pytest.mark.parametrize("name", ["ur5", "brodtmann-fig2"])
def test_quick_semi_automatic_refusals_equal_the_general_path(name: str) -> None:
    """Semi-automatic from a q0 of another silhouette refuses (returns q0): the quick path
    refuses the same targets with the same result."""
    rob = robot(name)
    rng = np.random.default_rng(3)
    q = sample_q(rob, 24, seed=9)
    q0s = np.clip(q + rng.normal(0.0, 0.6, q.shape), *rob.limits.T)
    semi = dispatch.STRATEGIES["semi-automatic"]
    assert semi.quick is not None
    refused = 0
    for t, q0 in zip(rob.fk(q), q0s):
        quick = semi.quick(rob, t, q0, 1e-9, 1e-9)
        general = rob.ik(t, strategy="semi-automatic", q0=q0, wrist=None)
        assert quick is not None and same_result(quick, general)
        assert same_result(rob.ik(t, strategy="semi-automatic", q0=q0), general)
        refused += "change q0's silhouette" in quick.reason
    assert refused >= 3


def test_quick_path_declines_bad_requests() -> None:
    """A non-finite q0 or a q0 of the wrong length leaves the request to the general path,
    which names the error."""
    fig2 = robot("brodtmann-fig2")
    t = fig2.fk(np.zeros(8))
    with pytest.raises(ValueError, match="finite `q0`"):
        fig2.ik(t, strategy="parallel", q0=np.full(8, np.nan))
    with pytest.raises(ValueError, match="shape"):
        fig2.ik(t, strategy="parallel", q0=np.zeros(7))


def test_arrays_from_pickle_take_the_quick_path() -> None:
    """An array that went through pickle (multiprocessing) carries a float64 dtype object of
    its own, equal to numpy's: it is admitted like any other, and Robot.fk's single-call
    path gives the same pose as for the original array."""
    import pickle

    r = robot("ur5")
    q = sample_q(r, 1, seed=3)[0]
    target = r.fk(q)
    t2, q2 = pickle.loads(pickle.dumps(target)), pickle.loads(pickle.dumps(q))
    assert dispatch.quick_request(t2, "pose", 1e-12, 1e-12, q2)
    assert not dispatch.quick_request(t2.astype(">f8"), "pose", 1e-12, 1e-12)
    np.testing.assert_array_equal(r.fk(q2), target)


def test_a_robot_pickled_after_ik_solves_the_same_in_another_process(tmp_path: Path) -> None:
    """A chain's Workspace holds this process's compiled state (the closed-form families'
    native solver addresses among it): pickled, it comes back empty, so a robot sent to
    another process after its IK ran rebuilds it there and gives the same answers."""
    import pickle
    import subprocess
    import sys

    arms = {}
    for name in ("ur5", "panda"):
        r = robot(name)
        t = r.fk(sample_q(r, 1, seed=4)[0])
        q = r.ik_all(t).q if name == "ur5" else r.ik(t).q[None]  # (the workspace is built)
        assert r.chain.workspace.keys()
        arms[name] = (r, t, q)
    path = tmp_path / "arms.pkl"
    path.write_bytes(pickle.dumps(arms))
    code = ("import pickle, sys, numpy as np\n"
            f"arms = pickle.loads(open({str(path)!r}, 'rb').read())\n"
            "for name, (r, t, q) in arms.items():\n"
            "    assert not r.chain.workspace.keys(), name\n"
            "    got = r.ik_all(t).q if name == 'ur5' else r.ik(t).q[None]\n"
            "    assert np.array_equal(got, q), (name, got, q)\n"
            "print('same')\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0 and run.stdout.strip() == "same", run.stderr


def test_ik_all_quick_path_declines_what_the_general_path_refuses_or_converts() -> None:
    """``Robot.ik_all`` of one pose: a request the quick path does not take (a read-only,
    non-contiguous or integer target, a tolerance given as an int, a strategy of another
    type) gets the general path's answer or error; a strategy registered later is used
    (the memo of the quick path follows the registry)."""
    from dataclasses import replace

    from r3kin.ik.solutions import quick_all

    rob = robot("kinova")
    t = rob.fk(sample_q(rob, 1, seed=11)[0])
    quick = rob.ik_all(t, strategy="analytic")
    assert quick_all(rob, t, "analytic", 1e-10, 1e-10) is not None
    frozen = t.copy()
    frozen.flags.writeable = False
    wide = np.zeros((4, 8))
    wide[:, ::2] = t
    for other in (frozen, wide[:, ::2], t.tolist()):
        assert quick_all(rob, other, "analytic", 1e-10, 1e-10) is None
        assert rob.ik_all(other, strategy="analytic") == quick
    assert quick_all(rob, t, "analytic", 1, 1e-10) is None
    assert rob.ik_all(t, strategy="analytic", position_tol=1, orientation_tol=1.0) == \
        rob.ik_all(t, strategy="analytic", position_tol=1.0, orientation_tol=1.0)
    for bad, err in ((["analytic"], TypeError), ("nope", ValueError), ("scara", ValueError)):
        with pytest.raises(err):
            rob.ik_all(t, strategy=bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="tol"):
        rob.ik_all(t, strategy="analytic", position_tol=-1.0)
    analytic = dispatch.STRATEGIES["analytic"]
    seen: list[int] = []

    def counting(*args: Any) -> Any:
        seen.append(1)
        assert analytic.quick_all is not None
        return analytic.quick_all(*args)

    try:
        dispatch.register(replace(analytic, quick_all=counting))
        assert rob.ik_all(t, strategy="analytic") == quick and seen == [1]
    finally:
        dispatch.register(analytic)
    assert rob.ik_all(t, strategy="analytic") == quick and seen == [1]


@pytest.mark.parametrize(("name", "strategy", "default"),
                         [("kinova", "analytic", {"polish_iterations": 2}),
                          ("kinova", None, {"polish_iterations": 2}),
                          ("ur5", "numeric", {"restarts": 200}),
                          ("brodtmann-fig2", "parallel", {"elbow": None})])
def test_robot_ik_without_options_equals_the_general_path(name: str, strategy: str | None,
                                                          default: dict[str, Any]) -> None:
    """``Robot.ik(target)`` with no keyword besides the strategy and the tolerances (its own
    quick path, ``dispatch.quick_ik``): the general path's result, also out of reach and
    where a later strategy of the auto order answers."""
    rob = robot(name)
    q = sample_q(rob, 6, seed=21)
    if name == "brodtmann-fig2":
        q[:, 5] = 0.0
    targets = rob.fk(q)
    targets[4:, :3, 3] *= 4.0  # out of reach
    for t in targets:
        for tol in (1e-12, 1e-9):
            general = rob.ik(t, strategy=strategy, position_tol=tol, orientation_tol=tol,
                             **default)
            assert same_result(rob.ik(t, strategy=strategy, position_tol=tol,
                                      orientation_tol=tol), general)
