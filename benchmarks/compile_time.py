"""Cold and warm first-call times of r3kin's compiled kernels, and where the compile goes.

    python benchmarks/compile_time.py [--robot ur5] [--validate] [--samples 50] [--top 25]

Each measurement runs in a fresh subprocess with ``NUMBA_CACHE_DIR`` pointed at a new empty
folder: the *cold* run compiles everything it meets, the *warm* run (same folder, next
process) loads it from the disk cache. Timed, in one process and in this order:
``import r3kin``, ``r3kin.load(robot)``, the first ``fk(q)``, the first ``ik(T)`` (default
strategy), the first ``ik(T, strategy="numeric")`` and the first ``ik_all(T)``; each line is
the time of that call alone (the compiles of the earlier lines are already done).

``--validate`` also runs ``r3kin validate --all --samples K`` cold (with numba's
``numba:compile`` events recorded) and warm, and prints per kernel the *exclusive* compile
time (the compile of one dispatcher for one signature minus the compiles nested in it: the
callees it met first), the number of signatures each dispatcher compiled, and the kernels
compiled for more than one signature (each one a full compile). ``--baseline TREE`` runs the
same in another checkout (its own empty cache) right after, for a same-run comparison.

The machine is shared: quote the cold figures against a baseline measured in the same run.
Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


# ---------------------------------------------------------------------------- child side

def _first_calls(robot_name: str) -> dict[str, tuple[float, float]]:
    """(wall, CPU) seconds of each first call, in one process (the child)."""
    out: dict[str, tuple[float, float]] = {}

    def timed(label: str, fn: Any) -> Any:
        t0, c0 = time.perf_counter(), time.process_time()
        res = fn()
        out[label] = (time.perf_counter() - t0, time.process_time() - c0)
        return res

    timed("import r3kin", lambda: __import__("r3kin"))
    import numpy as np

    import r3kin
    robot = timed(f"r3kin.load({robot_name!r})", lambda: r3kin.load(robot_name))
    q = np.linspace(-0.5, 0.7, robot.dof)
    pose = timed(".fk(q)", lambda: robot.fk(q))
    timed(".ik(T)", lambda: robot.ik(pose))
    timed('.ik(T, strategy="numeric")', lambda: robot.ik(pose, strategy="numeric"))
    timed(".ik_all(T)", lambda: robot.ik_all(pose))
    return out


def _name(disp: Any) -> str:
    fn = disp.py_func
    return f"{fn.__module__.removeprefix('r3kin.')}.{fn.__qualname__}"


def _exclusive(compiles: list[tuple[float, Any]],
               llvm: list[tuple[float, Any]]) -> list[dict[str, Any]]:
    """Per compile event: kernel, signature, inclusive and exclusive seconds, and the
    exclusive seconds spent holding numba's LLVM lock (code generation and optimisation of
    the kernel's module, into which every callee's module is linked and optimised again)."""
    from numba.core.event import EventStatus

    rows: list[dict[str, Any]] = []
    stack: list[list[Any]] = []
    lock_start = 0.0
    depth = 0  # (the LLVM lock is re-entrant: time its outermost holds only)
    for stamp, ev in sorted(compiles + llvm, key=lambda x: x[0]):
        if ev.kind == "numba:llvm_lock":
            if ev.status == EventStatus.START:
                depth += 1
                lock_start = stamp if depth == 1 else lock_start
            else:
                depth -= 1
                if depth == 0 and stack:
                    stack[-1][3] += stamp - lock_start
        elif ev.status == EventStatus.START:
            stack.append([ev.data, stamp, 0.0, 0.0])
        else:
            data, start, nested, lock = stack.pop()
            total = stamp - start
            if stack:
                stack[-1][2] += total
            rows.append({"kernel": _name(data["dispatcher"]),
                         "sig": ", ".join(str(a) for a in data["args"]),
                         "caller": _name(stack[-1][0]["dispatcher"]) if stack else "(Python)",
                         "total": total, "exclusive": total - nested, "llvm": lock})
    return rows


def _signatures() -> dict[str, list[str]]:
    """Every r3kin dispatcher with the signatures it holds now."""
    from numba.core.registry import CPUDispatcher

    seen: dict[str, list[str]] = {}
    for mod_name, mod in list(sys.modules.items()):
        if not mod_name.startswith("r3kin") or mod is None:
            continue
        for obj in list(vars(mod).values()):
            disp = getattr(obj, "__wrapped__", obj)  # _jit.guard's first-call wrapper
            if isinstance(obj, CPUDispatcher) or isinstance(disp, CPUDispatcher):
                d = obj if isinstance(obj, CPUDispatcher) else disp
                seen[_name(d)] = [", ".join(str(a) for a in s) for s in d.signatures]
    return seen


def _validate(samples: int, record: bool) -> dict[str, Any]:
    import io
    from contextlib import redirect_stdout

    from numba.core import event

    from r3kin.cli import main

    argv = ["validate", "--all", "--samples", str(samples)]
    sink = io.StringIO()
    t0 = time.perf_counter()
    c0 = time.process_time()
    if record:
        with event.install_recorder("numba:compile") as rec, \
                event.install_recorder("numba:llvm_lock") as lock, redirect_stdout(sink):
            status = main(argv)
        rows = _exclusive(rec.buffer, lock.buffer)
    else:
        with redirect_stdout(sink):
            status = main(argv)
        rows = []
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    last = [ln for ln in sink.getvalue().splitlines() if ln.strip()][-1:]
    return {"wall": wall, "cpu": cpu, "status": status, "summary": last, "compiles": rows,
            "signatures": _signatures() if record else {}}


def child(what: str, robot: str, samples: int) -> None:
    if what == "first":
        res: dict[str, Any] = _first_calls(robot)
    else:
        res = _validate(samples, record=what == "validate-cold")
    print("@@" + json.dumps(res))


# --------------------------------------------------------------------------- parent side

def run(tree: Path, cache: str, what: str, robot: str, samples: int) -> dict[str, Any]:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache, OPENBLAS_NUM_THREADS="1",
               PYTHONPATH=os.pathsep.join([str(tree), str(tree / "validation")]))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", what,
                           "--robot", robot, "--samples", str(samples)],
                          cwd=tree, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("@@")]
    if proc.returncode or not lines:
        sys.exit(f"child {what} in {tree} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    res: dict[str, Any] = json.loads(lines[-1][2:])
    res["process"] = wall
    return res


def first_call_table(trees: list[Path], robot: str) -> None:
    for tree in trees:
        with tempfile.TemporaryDirectory(prefix="r3kin-numba-") as cache:
            cold = run(tree, cache, "first", robot, 0)
            warm = run(tree, cache, "first", robot, 0)
        print(f"\nfirst calls, {tree} (seconds; fresh NUMBA_CACHE_DIR; CPU: this process's)")
        print(f"{'call':34s} {'cold':>8s} {'cold CPU':>8s} {'warm':>8s}")
        for key in cold:
            if key != "process":
                (w, c), (ww, _) = cold[key], warm[key]
                print(f"{key:34s} {w:8.2f} {c:8.2f} {ww:8.3f}")
        print(f"{'whole process':34s} {cold['process']:8.2f} {'':8s} {warm['process']:8.2f}")


def validate_table(trees: list[Path], samples: int, top: int) -> None:
    for tree in trees:
        with tempfile.TemporaryDirectory(prefix="r3kin-numba-") as cache:
            cold = run(tree, cache, "validate-cold", "ur5", samples)
            warm = run(tree, cache, "validate-warm", "ur5", samples)
        rows = cold["compiles"]
        excl: dict[str, float] = defaultdict(float)
        llvm: dict[str, float] = defaultdict(float)
        count: dict[str, int] = defaultdict(int)
        for r in rows:
            excl[r["kernel"]] += r["exclusive"]
            llvm[r["kernel"]] += r["llvm"]
            count[r["kernel"]] += 1
        print(f"\nvalidate --all --samples {samples}, {tree}")
        print(f"  cold: {cold['wall']:.1f} s wall, {cold['cpu']:.1f} s CPU "
              f"(compiles {sum(excl.values()):.1f} s, {len(rows)} of them, "
              f"{len(excl)} kernels, LLVM {sum(llvm.values()):.1f} s); {cold['summary']}")
        print(f"  warm: {warm['wall']:.1f} s wall, {warm['cpu']:.1f} s CPU")
        print(f"  {'kernel':58s} {'excl s':>7s} {'LLVM s':>7s} {'sigs':>4s}")
        for k in sorted(excl, key=excl.get, reverse=True)[:top]:  # type: ignore[arg-type]
            print(f"  {k:58s} {excl[k]:7.2f} {llvm[k]:7.2f} {count[k]:4d}")
        multi = {k: v for k, v in cold["signatures"].items() if len(v) > 1}
        print(f"  dispatchers with more than one signature: {len(multi)}")
        callers = {(r["kernel"], r["sig"]): r["caller"] for r in rows}
        for k, sigs in sorted(multi.items()):
            print(f"    {k}: {len(sigs)}")
            for s in sigs:
                print(f"      ({s})  first from {callers.get((k, s), '?')}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--robot", default="ur5")
    ap.add_argument("--validate", action="store_true",
                    help="also time a cold and a warm `r3kin validate --all`")
    ap.add_argument("--samples", type=int, default=50, help="validate --samples")
    ap.add_argument("--top", type=int, default=25, help="kernels listed")
    ap.add_argument("--baseline", type=Path, action="append", default=[],
                    help="another checkout to time the same way (repeatable)")
    ap.add_argument("--no-first", action="store_true", help="skip the first-call table")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(a.child, a.robot, a.samples)
        return
    trees = [ROOT, *a.baseline]
    if not a.no_first:
        first_call_table(trees, a.robot)
    if a.validate:
        validate_table(trees, a.samples, a.top)


if __name__ == "__main__":
    main()
