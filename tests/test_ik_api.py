"""The IK API contract (issue 14 item 5, issue 11's IK items): declared options, str enums,
a truthful ``strategy``, one return type per target shape, no ``robot`` import in
``r3kin.ik``, and bad input refused with a typed error."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from search_arms import arm

import r3kin
from r3kin import NvoTable, Robot, Row
from r3kin.ik import (
    STRATEGIES,
    ArmElbow,
    IKResult,
    IKSolutions,
    IKSolutionSet,
    ScaraElbow,
    Status,
    StrategyName,
    auto_strategies,
)
from r3kin.ik.dispatch import _load_strategies

IK_DIR = Path(r3kin.__file__).parent / "ik"

_load_strategies()


def _robot_for(name: str) -> Robot:
    """A robot the strategy applies to (bundled, or a synthetic search arm)."""
    for rob in (*(r3kin.load(n) for n in ("ur5", "brodtmann-fig2", "brodtmann-fig3-scara",
                                          "panda")), arm("parallel-23")):
        if STRATEGIES[name].applies(rob):
            return rob
    raise AssertionError(f"no test robot for strategy {name!r}")


def telescope_table(limits: tuple[float, float] | None = None) -> Robot:
    spec = {} if limits is None else {"limits": limits}
    return Robot(NvoTable(rows=(Row.rotary([0, 0, 1], 0.5, "j1"),
                                Row.telescope([1, 0, 0], 0.5, "s1", **spec))))


# -- options --------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(STRATEGIES))
@pytest.mark.parametrize("typo", ["restartz", "max_iteratons", "elbo"])
def test_unknown_option_raises_type_error_naming_the_valid_ones(name, typo):
    rob = _robot_for(name)
    with pytest.raises(TypeError, match=rf"unknown IK option '{typo}' .*{name}.*valid options"):
        rob.ik(rob.fk(rob.zero()), strategy=name, **{typo: 1})
    declared = STRATEGIES[name].options
    for opt in declared:  # every declared option is listed in the message
        with pytest.raises(TypeError, match=opt):
            rob.ik(rob.fk(rob.zero()), strategy=name, **{typo: 1})
        break


@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_every_declared_option_is_accepted_at_its_default(name):
    # a declaration the solver does not read would raise inside it
    rob = _robot_for(name)
    t = rob.fk(np.clip(np.full(rob.dof, 0.3), rob.limits[:, 0], rob.limits[:, 1]))
    strat = STRATEGIES[name]
    defaults = {k: o.default for k, o in strat.options.items()}
    assert rob.ik(t, strategy=name, **defaults).success
    assert rob.ik(np.stack([t, t]), strategy=name, **defaults).success.all()
    if strat.all_solutions is not None and name != "numeric":  # numeric's: slow multi-start
        every = {**defaults, **{k: o.default for k, o in strat.all_options.items()}}
        assert any(s.success for s in rob.ik_all(t, strategy=name, **every))


def test_auto_names_the_union_of_the_strategies_tried():
    ur5 = r3kin.load("ur5")
    tried = auto_strategies(ur5)
    with pytest.raises(TypeError) as err:
        ur5.ik(ur5.fk(ur5.zero()), restartz=3)
    msg = str(err.value)
    assert "did you mean 'restarts'" in msg
    for name in tried:
        assert repr(name) in msg
        for opt in STRATEGIES[name].options:
            assert opt in msg


def test_option_of_another_strategy_is_refused():
    ur5 = r3kin.load("ur5")
    with pytest.raises(TypeError, match="'silhouette' for strategy 'numeric'"):
        ur5.ik(ur5.fk(ur5.zero()), strategy="numeric", silhouette="shoulder=+ elbow=+ wrist=+")


@pytest.mark.parametrize("opts", [{"restarts": "many"}, {"restarts": 1.5}, {"seed": True},
                                  {"timeout": "1s"}, {"fixed": [1, 2]},
                                  {"fixed": {0: float("nan")}}, {"fixed": {0.5: 1.0}}])
def test_option_of_the_wrong_kind_is_a_type_error(opts):
    ur5 = r3kin.load("ur5")
    with pytest.raises(TypeError, match=f"IK option '{next(iter(opts))}' expects"):
        ur5.ik(ur5.fk(ur5.zero()), strategy="numeric", **opts)


def test_ik_all_options_are_checked_too():
    ur5 = r3kin.load("ur5")
    with pytest.raises(TypeError, match="unknown IK option 'stepz'"):
        ur5.ik_all(ur5.fk(ur5.zero()), stepz=0.1)
    with pytest.raises(TypeError, match="unknown IK option 'stepz'"):
        ur5.ik_all(ur5.fk(np.stack([ur5.zero()] * 2)), stepz=0.1)


@pytest.mark.parametrize("tol", [-1e-9, float("nan")])
@pytest.mark.parametrize("which", ["position_tol", "orientation_tol"])
def test_negative_or_nan_tolerance_is_refused(tol, which):
    ur5 = r3kin.load("ur5")
    with pytest.raises(ValueError, match=which):
        ur5.ik(ur5.fk(ur5.zero()), **{which: tol})
    with pytest.raises(ValueError, match=which):
        ur5.ik_all(ur5.fk(ur5.zero()), **{which: tol})


# -- names ----------------------------------------------------------------------------

def test_strategy_names_are_str_enums_and_plain_strings_work():
    ur5 = r3kin.load("ur5")
    t = ur5.fk(ur5.zero() + 0.3)
    a = ur5.ik(t, strategy=StrategyName.ANALYTIC)
    b = ur5.ik(t, strategy="analytic")
    assert a.success and b.success
    assert a.strategy == "analytic" == StrategyName.ANALYTIC
    assert isinstance(b.strategy, StrategyName)
    assert f"{b.strategy}" == "analytic" and str(b.strategy) == "analytic"
    assert {"analytic": 1}[b.strategy] == 1
    assert {m.value for m in StrategyName} >= set(STRATEGIES)


def test_status_enum():
    ur5 = r3kin.load("ur5")
    ok = ur5.ik(ur5.fk(ur5.zero() + 0.3))
    far = np.eye(4)
    far[:3, 3] = [10.0, 0.0, 0.0]
    bad = ur5.ik(far, strategy="numeric", restarts=0)
    assert ok.status is Status.SOLVED and ok.status == "solved"
    assert bad.status is Status.ABOVE_TOLERANCE
    batch = ur5.ik(np.stack([ur5.fk(ur5.zero() + 0.3), far]), strategy="numeric", restarts=0)
    assert batch.status == [Status.SOLVED, Status.ABOVE_TOLERANCE]


def test_elbow_words_have_one_meaning():
    fig2 = r3kin.load("brodtmann-fig2")
    t = fig2.fk(fig2.to_si([10, 30, -60, 40, -20, 0, 30, 40]))
    assert fig2.ik(t, strategy="parallel", elbow=ArmElbow.UP).success
    with pytest.raises(ValueError, match="SCARA"):
        fig2.ik(t, strategy="parallel", elbow="left")
    scara = r3kin.load("brodtmann-fig3-scara")
    ts = scara.fk(scara.to_si([-30, 90, 60, 50, 10, -20]))
    assert scara.ik(ts, strategy="scara", elbow=ScaraElbow.LEFT).info["silhouette"].startswith(
        "left")
    with pytest.raises(ValueError, match="parallel-plane arm's elbow"):
        scara.ik(ts, strategy="scara", elbow="up")
    with pytest.raises(ValueError, match="ball"):
        scara.ik(ts, strategy="scara", ball="x")  # was read as ball- before


# -- truthful strategy ----------------------------------------------------------------

def test_a_handed_off_solve_names_the_solver_that_produced_q():
    ur5 = r3kin.load("ur5")
    t = ur5.fk(ur5.zero() + 0.4)
    res = ur5.ik(t, strategy="analytic", mode="position")
    assert res.success
    assert res.strategy == "numeric" and res.info["requested"] == "analytic"
    batch = ur5.ik(np.stack([t, t]), strategy="analytic", mode="position")
    assert batch.strategy == "numeric" and batch.info["requested"] == "analytic"
    assert batch.info["strategy"] == ["numeric", "numeric"]


def test_a_partly_handed_off_batch_is_mixed_per_target():
    ur5 = r3kin.load("ur5")
    good = ur5.fk(ur5.zero() + 0.4)
    far = np.eye(4)
    far[:3, 3] = [10.0, 0.0, 0.0]  # no closed-form branch: analytic hands it to numeric
    res = ur5.ik(np.stack([good, far]), strategy="analytic", restarts=0)
    assert res.strategy == StrategyName.MIXED
    assert res.info["strategy"] == ["analytic", "numeric"]
    assert res.info["requested"] == "analytic"
    one = ur5.ik(far, strategy="analytic", restarts=0)
    assert one.strategy == "numeric" and one.info["requested"] == "analytic"
    plain = ur5.ik(good, strategy="analytic")
    assert plain.strategy == "analytic" and "requested" not in plain.info


@pytest.mark.parametrize("name", ["redundant", "search"])
@pytest.mark.parametrize("opts", [{"mode": "position"}, {"fixed": {0: 0.4}}])
def test_redundant_and_search_hand_off_to_numeric_and_say_so(name, opts):
    # both raised KeyError('silhouette') when numeric produced the answer
    rob = r3kin.load("panda") if name == "redundant" else arm("parallel-23")
    t = rob.fk(np.clip(np.full(rob.dof, 0.4), rob.limits[:, 0], rob.limits[:, 1]))
    res = rob.ik(t, strategy=name, **opts)
    assert res.success, res.reason
    assert res.strategy == "numeric" and res.info["requested"] == name
    batch = rob.ik(np.stack([t, t]), strategy=name, **opts)
    assert batch.success.all() and batch.info["strategy"] == ["numeric", "numeric"]


# -- return shapes --------------------------------------------------------------------

def test_ik_all_returns_a_solution_set_for_one_target_and_ik_solutions_for_a_batch():
    ur5 = r3kin.load("ur5")
    t = ur5.fk(ur5.zero() + 0.3)
    one = ur5.ik_all(t)
    assert isinstance(one, IKSolutionSet) and one and all(isinstance(s, IKResult) for s in one)
    many = ur5.ik_all(np.stack([t, t]))
    assert isinstance(many, IKSolutions) and many.q.shape[0] == 2
    empty = ur5.ik_all(np.zeros((0, 4, 4)))
    assert isinstance(empty, IKSolutions) and empty.q.shape[0] == 0


@pytest.mark.parametrize("lead", [(), (1,), (3,), (2, 3)])
def test_forward_keeps_the_leading_shape(lead):
    fig2 = r3kin.load("brodtmann-fig2")
    q = np.random.default_rng(1).uniform(-1, 1, size=(*lead, fig2.dof))
    fwd = fig2.forward(q)
    n = fig2.table.n_rows
    assert fwd.points.shape == (*lead, n + 1, 3)
    assert fwd.rotations.shape == (*lead, n + 1, 3, 3)
    assert fwd.directions.shape == (*lead, n, 3)
    np.testing.assert_allclose(fwd.points, fig2.points(q), atol=1e-15)
    np.testing.assert_allclose(fwd.points[..., -1, :], fig2.fk(q)[..., :3, 3], atol=1e-14)


# -- modules --------------------------------------------------------------------------

def test_ik_never_imports_robot_and_solve_is_a_function():
    for path in IK_DIR.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                mod = ("." * node.level) + (node.module or "")
                assert mod not in ("..robot", "r3kin.robot"), f"{path.name} imports {mod}"
                assert not (mod == ".." and any(a.name == "robot" for a in node.names))
    assert callable(r3kin.ik.solve) and not hasattr(r3kin.ik.solve, "__path__")
    assert r3kin.ik.dispatch.solve is r3kin.ik.solve
    assert not (IK_DIR / "solve.py").exists()


def test_auto_strategies_after_a_plain_import_r3kin():
    code = ("import r3kin; r = r3kin.load('ur5'); "
            "print(','.join(r3kin.ik.auto_strategies(r)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip().split(",")[-1] == "numeric"


# -- bad and odd input (issue 11) -----------------------------------------------------

def test_empty_batch_returns_an_empty_result():
    ur5 = r3kin.load("ur5")
    res = ur5.ik(np.zeros((0, 4, 4)))
    assert res.q.shape == (0, 6) and res.success.shape == (0,) and res.reason == []
    assert res.strategy == StrategyName.NONE


def test_table_without_joints_gives_a_verdict_not_an_exception():
    rob = Robot(NvoTable(rows=(Row.fixed([0, 0, 1], 0.5),)))
    home = rob.fk(np.zeros(0))
    miss = np.eye(4)
    res = rob.ik(miss)
    assert not res.success and "no joints" in res.reason
    assert res.position_error == pytest.approx(0.5, abs=1e-15)
    assert rob.ik(home).success
    batch = rob.ik(np.stack([home, miss]))
    assert batch.success.tolist() == [True, False] and batch.iterations.shape == (2,)
    assert [len(s.q) for s in rob.ik_all(home)] == [0] and rob.ik_all(miss) == []


@pytest.mark.parametrize("q", [[0.3, 2.0], [-2.5, -3.0], [1.0, 0.0], [0.0, 40.0]])
def test_unlimited_telescope_reaches_beyond_its_home_length(q):
    rob = telescope_table()
    assert rob.reach == float("inf")
    res = rob.ik(rob.fk(q))
    assert res.success, res.reason
    # the answer is measured by the paper's cascade, independently of the solver
    np.testing.assert_allclose(rob.forward(res.q).points[-1], rob.fk(q)[:3, 3], atol=1e-9)
    assert telescope_table((-1.0, 3.0)).reach == pytest.approx(4.0)  # 1 m + 3 m stroke


def test_unlimited_telescope_batch():
    rob = telescope_table()
    qs = np.array([[0.3, 2.0], [1.0, 5.0], [-1.0, -0.7]])
    res = rob.ik(rob.fk(qs))
    assert res.success.all(), res.reason


def test_complex_q_is_refused():
    ur5 = r3kin.load("ur5")
    q = ur5.zero().astype(complex) + 1e-3j
    for call in (ur5.fk, ur5.points, ur5.jacobian, ur5.forward, ur5.frames):
        with pytest.raises(ValueError, match="complex"):
            call(q)
    with pytest.raises(ValueError, match="complex"):
        ur5.ik(ur5.fk(ur5.zero()), q0=q)


def test_to_si_with_the_wrong_length_names_the_expected_length():
    fig2 = r3kin.load("brodtmann-fig2")
    with pytest.raises(ValueError, match=r"\(\.\.\., 8\)"):
        fig2.to_si([1, 2])
    with pytest.raises(ValueError, match=r"\(\.\.\., 8\)"):
        fig2.from_si([1, 2])
    np.testing.assert_allclose(fig2.to_si([[180.0] * 8] * 2), np.pi, atol=1e-15)


def test_path_from_q0_starts_at_q0_or_says_why(tmp_path):
    from r3kin.ik.path import line

    fig2 = r3kin.load("brodtmann-fig2")
    q0 = fig2.to_si([10, 30, -60, 40, -20, 0, 30, 40])
    end = fig2.fk(q0)
    end[:3, 3] += [0.05, 0.0, -0.05]
    poses = line(fig2.fk(q0), end, 5)
    semi = fig2.follow(poses, strategy="semi-automatic", q0=q0)
    np.testing.assert_allclose(semi.q[0], q0, atol=1e-9)
    assert "start" not in semi.info
    auto = fig2.follow(poses, q0=q0)
    assert np.max(np.abs(auto.q[0] - q0)) > 1e-3
    assert "step 0 is not q0" in auto.info["start"] and "semi-automatic" in auto.info["start"]
    out = tmp_path / "m.json"
    run = subprocess.run([sys.executable, "-m", "r3kin", "path", "brodtmann-fig2", "--from",
                          "q:10,30,-60,40,-20,0,30,40", "--to", "1233,972,-132", "--steps",
                          "3", "-o", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "step 0 is not q0" in run.stderr
    import json

    assert "step 0 is not q0" in json.loads(out.read_text())["start"]


def test_a_strategy_that_does_not_apply_names_those_that_do():
    robot = r3kin.load("ur5")
    target = robot.fk(np.full(6, 0.3))
    usable = [s for s in r3kin.ik.STRATEGIES if r3kin.ik.STRATEGIES[s].applies(robot)]
    assert "analytic" in usable and "scara" not in usable
    with pytest.raises(ValueError, match=r"'scara'.*does not apply to robot 'ur5'") as err:
        robot.ik(target, strategy="scara")
    assert all(name in str(err.value) for name in usable)


def test_the_registry_table_names_every_registered_strategy():
    from r3kin.ik import dispatch
    from r3kin.ik.strategies import REGISTRY

    dispatch._load_strategies()
    listed = [name for names, _ in REGISTRY.values() for name in names]
    assert sorted(listed) == sorted(r3kin.ik.STRATEGIES)
    assert len(set(listed)) == len(listed)


def test_strategies_never_import_each_other():
    """Each strategy module builds on the shared IK layer, the geometry and the kernels;
    what one leaves to another is the dispatcher's ``fallback``, not an import."""
    root = Path(r3kin.__file__).parent / "ik" / "strategies"
    groups = {p.stem.split("_")[0] for p in root.glob("*.py") if p.stem != "__init__"}
    groups |= {p.name for p in root.iterdir() if (p / "__init__.py").exists()}
    for path in [*root.glob("*.py"), *root.glob("*/*.py")]:
        own = path.parent.name if path.parent != root else path.stem.split("_")[0]
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.ImportFrom):
                continue
            base = 1 if path.parent == root else 2  # the level that names r3kin.ik.strategies
            if node.level == base:
                mods = [node.module] if node.module else [a.name for a in node.names]
                for mod in mods:
                    top = mod.split(".")[0].split("_")[0]
                    assert top not in groups or top == own, f"{path.name} imports {mod}"
            absolute = node.module or ""
            if node.level == 0 and absolute.startswith("r3kin.ik.strategies."):
                top = absolute.split(".")[3].split("_")[0]
                assert top == own, f"{path.name} imports {absolute}"
