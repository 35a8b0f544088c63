"""``r3kin compile``: after it, a new process making the same calls compiles nothing."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from test_cli_contract import usage_error

ROBOT = "brodtmann-fig3-scara"


def _python(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    """``python ARGS`` in a new process (its own numba dispatchers), which must succeed."""
    run = subprocess.run([sys.executable, *args], capture_output=True, text=True,
                         timeout=900, env=env)
    assert run.returncode == 0, run.stderr
    return run


def test_compile_refuses_no_robot_a_bad_robot_and_zero_jobs(capsys):
    assert "ROBOT" in usage_error(capsys, "compile")
    assert "no-such-robot" in usage_error(capsys, "compile", "no-such-robot")
    assert "--jobs" in usage_error(capsys, "compile", ROBOT, "--jobs", "0")
    old = usage_error(capsys, "compile", "--families")  # the old option alone: no robot
    assert "--families is no longer needed" in old and "ROBOT" in old


def test_after_compile_a_new_process_compiles_nothing():
    run = _python("-m", "r3kin", "compile", ROBOT, "--jobs", "1", "--json")
    (report,) = json.loads(run.stdout)
    assert report["job"] == ROBOT and report["error"] is None
    assert f"[1/1] {ROBOT}:" in run.stderr
    # a call that does not apply to the robot is skipped and named ("call/strategy: why")
    assert all("/" in s and ": " in s for s in report["skipped"]), report["skipped"]
    again = _python("-c", "from r3kin.precompile import exercise; "
                    f"print(exercise({ROBOT!r})[0])")
    assert again.stdout.strip() == "0", again.stdout  # every kernel loaded from the cache


FAMILY = "spherical-general"  # no bundled robot is of this family

_CALLS = (  # the closed-form calls of `rob` on three targets, compiles recorded
    "q = np.random.default_rng(6).uniform(-1, 1, (3, 6))\n"
    "targets = rob.fk(q)\n"
    "with event.install_recorder('numba:compile') as rec:\n"
    "    sols = rob.ik_all(targets[0], strategy='analytic')\n"
    "    rob.ik_all(targets, strategy='analytic'); rob.ik(targets[0], strategy='analytic')\n"
    "    rob.ik(targets, strategy='analytic')\n"
    "assert sols and sols[0].strategy == 'analytic', sols\n"
    "f = [e.data['dispatcher'].py_func for _, e in rec.buffer if e.is_start]\n"
    "print('\\n'.join(sorted({x.__module__ + '.' + x.__qualname__ for x in f})))\n")


def test_one_family_compiled_cold_leaves_nothing_to_compile_for_another(tmp_path):
    """With an empty cache, the PUMA 560's closed-form calls compile the candidate entries
    with every family's solver in them (the family code is a run-time value,
    ``families.dispatch.solve_family``); a new process then solves an arm of a family
    no bundled robot has, drawn at random, compiling nothing of the IK (only the
    detection's common normals, ``r3kin.geometry``, which the PUMA's structure skips)."""
    tests = str(Path(__file__).resolve().parent)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    head = ("import sys\n"
            f"sys.path.insert(0, {tests!r})\n"
            "import numpy as np\n"
            "from numba.core import event\n"
            "import r3kin\n")
    cold = _python("-c", head + "rob = r3kin.load('puma560')\n" + _CALLS, env=env
                   ).stdout.split()
    assert "r3kin.ik.families.candidates.one" in cold, cold  # compiled, not loaded
    solvers = {n for n in cold if n.startswith("r3kin.ik.families.") and n.endswith("solve_one")}
    assert "r3kin.ik.families.spherical_general.solve_one" in solvers, solvers
    other = _python("-c", head + "from families_arms import random_arm, robot_of\n"
                    f"rob = robot_of(*random_arm({FAMILY!r}, np.random.default_rng(5)))\n"
                    + _CALLS, env=env).stdout.split()
    ik = [n for n in other if not n.startswith("r3kin.geometry.")]
    assert ik == [], other  # nothing compiled: all from the cache
