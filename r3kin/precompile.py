"""Compile r3kin's kernels before their first use, on every core (``r3kin compile``).

numba compiles a kernel on its first call and keeps it in a disk cache (docs/kernels.md,
"First call"): a cold process spends seconds to tens of seconds per IK strategy there,
on one core. :func:`precompile` runs one job per robot — the public calls of every
strategy that applies to it, on a few configurations — in a pool of processes that share
the disk cache, so the cache fills on all cores at once and later processes load from it.
A job's answers are not checked (the tests and ``r3kin validate`` do that); a call that
does not apply to the robot (an ``ik_all`` a strategy cannot give, say) is skipped.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .kernels import native
from .kernels._jit import KernelCompileError

if TYPE_CHECKING:
    from .robot import Robot


@dataclass(frozen=True)
class JobReport:
    """One job: its name (the robot, or :data:`FAMILIES`), wall seconds, the kernels
    compiled (not loaded from the cache; the C-callable ones included) and the calls
    skipped because they do not apply (``"ik_all batch/scara: ..."``)."""

    job: str
    seconds: float
    compiled: int
    skipped: tuple[str, ...] = field(default=())
    error: str | None = None  # a kernel that failed to compile, or the robot not loading


def _configurations(robot: Robot, count: int) -> np.ndarray:
    """``count`` configurations (count, dof) inside the limits (unlimited joints in +-1)."""
    lim = robot.limits
    lo, hi = np.maximum(lim[:, 0], -1.0), np.minimum(lim[:, 1], 1.0)
    mid = 0.5 * (lo + hi)
    lo, hi = np.where(lo <= hi, lo, mid), np.where(lo <= hi, hi, mid)
    return lo + (hi - lo) * np.linspace(0.3, 0.7, count)[:, None]


#: The errors of a call that does not apply to the robot (skipped, not a failure).
_NOT_APPLICABLE = (ValueError, TypeError, NotImplementedError)


def exercise(name: str) -> tuple[int, tuple[str, ...]]:
    """Make the public calls of robot ``name`` (bundled name or table file) that compile
    kernels: FK, points, frames and the Jacobian for one configuration and a batch, and
    ``ik`` / ``ik_all`` of every applicable strategy (and ``numeric``) for one target, a
    batch and with ``q0``, and ``follow``. Returns the number of kernels compiled in this
    process and the calls skipped.
    Raises :class:`KernelCompileError` when a kernel fails."""
    from numba.core import event

    from .ik.dispatch import auto_strategies
    from .robot import load

    skipped: list[str] = []

    def attempt(what: str, call: Callable[..., object], *args: object, **kw: object) -> None:
        try:
            call(*args, **kw)
        except KernelCompileError:
            raise
        except _NOT_APPLICABLE as exc:
            skipped.append(f"{what}: {_first_line(exc)}")

    c_before = native.compiled  # (C-callable kernels: no compile events)
    with event.install_recorder("numba:compile") as rec:
        robot = load(name)
        qs = _configurations(robot, 3)
        q = qs[1]
        target, targets = robot.fk(q), robot.fk(qs)
        for fk_call in (robot.fk, robot.points, robot.frames, robot.jacobian):
            fk_call(q)
            fk_call(qs)
        attempt("follow/default", robot.follow, targets)
        for strategy in dict.fromkeys((None, *auto_strategies(robot), "numeric")):
            label = strategy or "default"
            attempt(f"ik/{label}", robot.ik, target, strategy=strategy)
            attempt(f"ik batch/{label}", robot.ik, targets, strategy=strategy)
            attempt(f"ik q0/{label}", robot.ik, target, q0=qs[0], strategy=strategy)
            attempt(f"ik_all/{label}", robot.ik_all, target, strategy=strategy)
            attempt(f"ik_all batch/{label}", robot.ik_all, targets, strategy=strategy)
    compiled = sum(1 for _, ev in rec.buffer if ev.is_start) + native.compiled - c_before
    return compiled, tuple(skipped)


def _first_line(exc: BaseException) -> str:
    return (str(exc).splitlines() or [type(exc).__name__])[0][:100]


#: The job of :func:`compile_families` (after the robots'), by its name in the reports.
FAMILIES = "closed-form families"


def compile_families() -> tuple[int, tuple[str, ...]]:
    """Compile (or load) every closed-form family's solver
    (:func:`r3kin.ik.families.dispatch.address`), so that an arm of a family no bundled
    robot has finds it cached. Returns the number of kernels compiled and ``()``."""
    from numba.core import event

    from .ik.families.dispatch import KINDS, address

    c_before = native.compiled
    with event.install_recorder("numba:compile") as rec:
        for kind in range(len(KINDS)):
            address(kind)  # (a failure: KernelCompileError, one line)
    return sum(1 for _, ev in rec.buffer if ev.is_start) + native.compiled - c_before, ()


def _job(name: str) -> JobReport:
    t0 = time.perf_counter()
    try:
        compiled, skipped = compile_families() if name == FAMILIES else exercise(name)
    except KernelCompileError as exc:
        return JobReport(name, time.perf_counter() - t0, 0, (), str(exc))
    except (OSError, ValueError) as exc:  # the table does not load
        return JobReport(name, time.perf_counter() - t0, 0, (), f"{type(exc).__name__}: {exc}")
    return JobReport(name, time.perf_counter() - t0, compiled, skipped)


def precompile(robots: Sequence[str], jobs: int | None = None,
               on_done: Callable[[JobReport, int, int], None] | None = None,
               families: bool = True) -> list[JobReport]:
    """Run :func:`exercise` for each of ``robots`` in ``jobs`` processes (default: the
    number of CPUs this process may use), in the given order, and (``families``)
    :func:`compile_families` (job :data:`FAMILIES`, started first). ``on_done(report,
    finished, total)`` after each job. Returns the reports in order, the families' last."""
    robots = list(robots) + ([FAMILIES] if families else [])
    if jobs is None:
        jobs = (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                else os.cpu_count() or 1)
    reports: dict[str, JobReport] = {}
    # ``spawn``: a fresh interpreter per worker (numba's threads do not survive a fork)
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=max(1, min(jobs, len(robots))),
                                                mp_context=ctx) as pool:
        # (the families' job first: no robot job needs it, and it is one of the longest)
        futures = {pool.submit(_job, name): name for name in sorted(robots,
                                                                      key=lambda n: n != FAMILIES)}
        for fut in concurrent.futures.as_completed(futures):
            rep = fut.result()
            reports[futures[fut]] = rep
            if on_done is not None:
                on_done(rep, len(reports), len(robots))
    return [reports[name] for name in robots]
