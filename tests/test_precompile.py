"""``r3kin compile``: after it, a new process making the same calls compiles nothing."""

from __future__ import annotations

import json
import subprocess
import sys

from test_cli_contract import usage_error

ROBOT = "brodtmann-fig3-scara"


def test_compile_refuses_no_robot_a_bad_robot_and_zero_jobs(capsys):
    assert "ROBOT" in usage_error(capsys, "compile")
    assert "no-such-robot" in usage_error(capsys, "compile", "no-such-robot")
    assert "--jobs" in usage_error(capsys, "compile", ROBOT, "--jobs", "0")


def test_after_compile_a_new_process_compiles_nothing():
    run = subprocess.run([sys.executable, "-m", "r3kin", "compile", ROBOT, "--jobs", "1",
                          "--json"], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stderr
    (report,) = json.loads(run.stdout)
    assert report["robot"] == ROBOT and report["error"] is None
    assert f"[1/1] {ROBOT}:" in run.stderr
    # a call that does not apply to the robot is skipped and named ("call/strategy: why")
    assert all("/" in s and ": " in s for s in report["skipped"]), report["skipped"]
    again = subprocess.run([sys.executable, "-c", "from r3kin.precompile import exercise; "
                            f"print(exercise({ROBOT!r})[0])"], capture_output=True,
                           text=True, timeout=900)
    assert again.returncode == 0, again.stderr
    assert again.stdout.strip() == "0", again.stdout  # every kernel loaded from the cache
