"""``r3kin compile``: fill numba's disk cache for some robots, on every core, before first use."""

from __future__ import annotations

import argparse
import json
import sys
import time

from ..catalog import robots
from ..errors import CommandError
from ..robot import load
from ._args import int_in

ORDER = 70

_EPILOG = """\
examples:
  r3kin compile --all            (every bundled robot and closed-form family; once after
                                 installing r3kin)
  r3kin compile ur5 panda --jobs 2
  r3kin compile my_robot.toml

Each robot is one job in its own process: FK, points, frames, the Jacobian and ik / ik_all /
follow of every IK strategy that applies, so that their kernels are compiled and cached
(docs/kernels.md, "First call"). Later processes load them from the cache in well under a
second each. --families (implied by --all) adds a job that compiles every closed-form
family's solver, so that an arm of a family no bundled robot has finds it cached too.
Exit status: 0 when every job ran, 1 when a kernel did not compile or a robot did not
load, 2 on usage errors.
"""


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "compile", help="compile and cache the kernels of some robots, in parallel",
        description="Compile r3kin's numba kernels for the given robots in a pool of "
        "processes sharing the disk cache, so that no later process pays the first-call "
        "compile.", epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("robots", nargs="*", metavar="ROBOT", help="table files or bundled names")
    p.add_argument("--all", action="store_true",
                   help="every bundled robot and every closed-form family")
    p.add_argument("--families", action="store_true",
                   help="also every closed-form family's solver (implied by --all)")
    p.add_argument("--jobs", type=int_in(1, 256), default=None, metavar="N",
                   help="processes (default: the CPUs this process may use)")
    p.add_argument("--json", action="store_true", help="the job reports as JSON on stdout")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ..precompile import JobReport, precompile

    names = list(args.robots) + (robots() if args.all else [])
    if not names and not args.families:
        raise CommandError("name at least one ROBOT, or give --all or --families")
    names = list(dict.fromkeys(names))
    for name in names:  # a bad name or table is a usage error before any job starts
        load(name)
    t0 = time.perf_counter()

    def progress(rep: JobReport, done: int, total: int) -> None:
        state = f"FAILED: {rep.error}" if rep.error else f"{rep.compiled} kernels compiled"
        print(f"[{done}/{total}] {rep.job}: {rep.seconds:.1f} s, {state}", file=sys.stderr,
              flush=True)

    reports = precompile(names, args.jobs, progress, families=args.all or args.families)
    failed = [r for r in reports if r.error]
    if args.json:
        print(json.dumps([{"job": r.job, "seconds": round(r.seconds, 3),
                           "compiled": r.compiled, "skipped": list(r.skipped),
                           "error": r.error} for r in reports], indent=2))
    total = sum(r.compiled for r in reports)
    print(f"{len(reports) - len(failed)} of {len(reports)} jobs done ({total} kernels compiled) "
          f"in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return 1 if failed else 0
