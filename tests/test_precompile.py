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
                    f"print(exercise({ROBOT!r})[0]); "
                    "from r3kin.kernels import lm_solve; "
                    "print([f.cache_hits for f in lm_solve._NATIVE])")
    # every kernel loaded from the cache, the numeric solver's C-callable one too (numba
    # reports no compile event for it)
    assert again.stdout.split() == ["0", "[1]"], again.stdout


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


def _head(tmp_path: Path | None = None) -> tuple[str, dict[str, str] | None]:
    tests = str(Path(__file__).resolve().parent)
    env = None if tmp_path is None else {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    return ("import sys\n"
            f"sys.path.insert(0, {tests!r})\n"
            "import numpy as np\n"
            "from numba.core import event\n"
            "import r3kin\n"
            "from families_arms import random_arm, robot_of\n"), env


_ARM = f"rob = robot_of(*random_arm({FAMILY!r}, np.random.default_rng(5)))\n"


def test_a_cold_process_compiles_the_entries_once_and_a_family_on_first_use(tmp_path):
    """With an empty cache, the PUMA 560's closed-form calls compile the candidate entries
    and the spherical-parallel family's solver alone (the entries call a family's solver
    through its address, ``families.dispatch.solve_family``); a new process then solves
    an arm of a family no bundled robot has, drawn at random, compiling that family's
    solver and nothing else of the IK."""
    head, env = _head(tmp_path)
    cold = _python("-c", head + "rob = r3kin.load('puma560')\n" + _CALLS, env=env
                   ).stdout.split()
    assert "r3kin.ik.families.candidates.one" in cold, cold  # compiled, not loaded
    solvers = {n for n in cold if n.startswith("r3kin.ik.families.") and n.endswith("solve_one")}
    assert solvers == {"r3kin.ik.families.spherical_parallel.solve_one"}, solvers
    other = _python("-c", head + _ARM + _CALLS, env=env).stdout.split()
    family = ("r3kin.geometry.", "r3kin.ik.families.spherical_general.",
              "r3kin.ik.families._wrist.", "r3kin.ik.families.dispatch._solve_one_typed.",
              "numba.")
    assert "r3kin.ik.families.spherical_general.solve_one" in other, other
    assert [n for n in other if not n.startswith(family)] == [], other


def test_the_families_job_leaves_nothing_to_compile_for_an_arm_not_bundled():
    """After ``compile_families`` (``r3kin compile --all`` / ``--families``), the random
    arm's closed-form calls compile nothing of the IK (``.ci/run`` compiled the rest)."""
    head, _ = _head()
    _python("-c", "from r3kin.precompile import compile_families; compile_families()")
    again = _python("-c", head + _ARM + _CALLS).stdout.split()
    assert [n for n in again if not n.startswith(("r3kin.geometry.", "numba."))] == [], again


def test_every_kernel_has_one_specialisation_in_a_process_meeting_every_robot():
    """numba compiles a kernel once per argument type; each argument of a kernel has one
    type at every call site (docs/kernels.md, "First call"), so a process making every
    bundled robot's calls holds one specialisation of each r3kin kernel (a second is a
    second compile of it and of every kernel linked into it)."""
    code = ("import gc\n"
            "from numba.core.registry import CPUDispatcher\n"
            "import r3kin\n"
            "from r3kin.precompile import exercise\n"
            "for name in r3kin.robots():\n"
            "    exercise(name)\n"
            "for d in gc.get_objects():\n"
            "    if (isinstance(d, CPUDispatcher) and len(d.overloads) > 1\n"
            "            and d.py_func.__module__.startswith('r3kin')):\n"
            "        print(d.py_func.__module__ + '.' + d.py_func.__qualname__,\n"
            "              *d.overloads, sep='\\n    ')\n")
    assert _python("-c", code).stdout == ""
