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


def test_a_family_job_caches_that_family_for_an_arm_not_bundled():
    tests = str(Path(__file__).resolve().parent)
    job = (
        "from r3kin.precompile import compile_family\n"
        "from r3kin.ik.families import KINDS, candidates\n"
        "from r3kin.ik.strategies import redundant_hold\n"
        f"k = KINDS.index({FAMILY!r})\n"
        "compile_family(k)\n"
        "for table in (candidates.ENTRIES, redundant_hold.ENTRIES):\n"
        "    for field in table[k]._fields:\n"
        "        mine = set(getattr(table[k], field).signatures)\n"
        "        for other in table:\n"
        "            assert set(getattr(other, field).signatures) <= mine, field\n")
    _python("-c", job)
    use = (
        f"import sys; sys.path.insert(0, {tests!r})\n"
        "import numpy as np\n"
        "from numba.core import event\n"
        "from families_arms import random_arm, robot_of\n"
        f"rob = robot_of(*random_arm({FAMILY!r}, np.random.default_rng(5)))\n"
        "q = np.random.default_rng(6).uniform(-1, 1, (3, 6))\n"
        "targets = rob.fk(q)\n"
        "with event.install_recorder('numba:compile') as rec:\n"
        "    sols = rob.ik_all(targets[0])\n"
        "    rob.ik_all(targets, strategy='analytic'); rob.ik(targets[0]); rob.ik(targets)\n"
        "assert sols and sols[0].strategy == 'analytic', sols\n"
        "print(sorted({str(e.data['dispatcher']) for _, e in rec.buffer if e.is_start}))\n")
    again = _python("-c", use)
    assert again.stdout.strip() == "[]", again.stdout  # nothing compiled: all from the cache


def test_a_cold_process_compiles_only_the_family_of_its_arm(tmp_path):
    """With an empty cache, the PUMA 560's first ``ik_all`` compiles the
    spherical-parallel family's solver and no other family's (the entries are made per
    family, ``candidates.ENTRIES``; ``families.dispatch.solve_family`` holds one)."""
    code = (
        "import numpy as np\n"
        "from numba.core import event\n"
        "import r3kin\n"
        "r = r3kin.load('puma560')\n"
        "T = r.fk(np.linspace(-0.5, 0.7, 6))\n"
        "with event.install_recorder('numba:compile') as rec:\n"
        "    assert r.ik_all(T, strategy='analytic')\n"
        "f = [e.data['dispatcher'].py_func for _, e in rec.buffer if e.is_start]\n"
        "print('\\n'.join(sorted({x.__module__ + '.' + x.__qualname__ for x in f})))\n")
    compiled = _python("-c", code, env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
                       ).stdout.split()
    solvers = {n for n in compiled if n.startswith("r3kin.ik.families.")
               and n.endswith(".solve_one")}
    assert solvers == {"r3kin.ik.families.spherical_parallel.solve_one"}, solvers
    assert "r3kin.ik.families.candidates._entries.<locals>.one" in compiled  # compiled cold
