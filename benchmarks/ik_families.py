"""Closed-form 6R families on random arms (tests/families_arms.py) against EAIK, one run.

    OPENBLAS_NUM_THREADS=1 python benchmarks/ik_families.py [--n 300] [--seed 0]
                                                             [--kinds spherical-general,...]

Per family: one random arm (axes and offsets drawn at random under the family's condition
only, never axis-aligned, parallel axes in the same sense: EAIK 1.2.2 is wrong on
antiparallel ones), ``n`` targets (FK of q uniform in (-pi, pi]). Printed: the detected
family, the median time of ``Robot.ik_all(target)`` (no strategy named, one target per
call) and of EAIK's ``IK`` on the same pose, their ratio, the mean solution count of
each, the share of targets whose solutions contain the generating q (modulo 2 pi), the
largest error of an r3kin solution by the numpy cascade oracle
(:func:`r3kin.kinematics.cascade_reference`), and the time per target of one batched call
(``Robot.ik_all`` on all ``n`` targets, EAIK's ``IK_batched`` on 2 threads). EAIK's
solutions count when its own FK puts
them within 1e-6 of the target (for the SP5 families EAIK 1.2.2 flags every solution as
least squares and solves to ~1e-8). The machine is shared: read the ratios. Not a test.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from families_arms import KINDS, random_arm, robot_of

from r3kin.ik import families
from r3kin.kinematics import cascade_reference


def _distinct(qs: list[np.ndarray], tol: float = 1e-4) -> list[np.ndarray]:
    out: list[np.ndarray] = []
    for q in qs:
        if all(np.abs(np.angle(np.exp(1j * (q - p)))).max() > tol for p in out):
            out.append(q)
    return out


def _median_ms(fn, items) -> float:  # type: ignore[no-untyped-def]
    times = []
    for x in items:
        t0 = time.perf_counter()
        fn(x)
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def run(kind: str, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    h, p = random_arm(kind, rng, antiparallel=False)
    rob = robot_of(h, p, name=f"random-{kind}")
    fam = families.detect_family(*families.arrays_of_chain(rob.chain)[:2])
    qs = rng.uniform(-np.pi, np.pi, (n, 6))
    targets = rob.fk(qs)
    rob.ik_all(targets[0])  # compile / build once
    sols = [rob.ik_all(t) for t in targets]
    t_r3 = _median_ms(rob.ik_all, targets)
    strategies = sorted({str(s.strategy) for ss in sols for s in ss})
    err = max((np.abs(cascade_reference(rob.chain, s.q)[1] - t).max()
               for ss, t in zip(sols, targets) for s in ss), default=0.0)
    found = np.mean([any(np.abs(np.angle(np.exp(1j * (s.q - q)))).max() < 1e-6 for s in ss)
                     for ss, q in zip(sols, qs)])
    count = np.mean([len(ss) for ss in sols])
    t0 = time.perf_counter()
    rob.ik_all(targets)  # one batch: every solution of every target
    b_r3 = 1e3 * (time.perf_counter() - t0) / n
    line = (f"{kind:30s} detected {fam.kind if fam else None!s:30s} {'/'.join(strategies):9s}"
            f" ik_all {t_r3:7.4f} ms  {count:4.2f} sol  generator {100 * found:5.1f} %"
            f"  max err {err:.1e}  batch {b_r3:7.4f} ms/target")
    try:
        import eaik.IK_HP as eaik
    except ImportError:
        print(line + "  (EAIK not installed)")
        return
    bot = eaik.HPRobot(h, p)
    poses = [bot.fwdKin(q) for q in qs]
    bot.IK(poses[0])
    t_e = _median_ms(bot.IK, poses)
    t0 = time.perf_counter()
    bot.IK_batched(poses, num_worker_threads=2)  # as benchmarks/ik.py: 2 cores
    b_e = 1e3 * (time.perf_counter() - t0) / n
    ecount = np.mean([len(_distinct([np.asarray(q) for q in bot.IK(x).Q
                                     if np.abs(bot.fwdKin(q) - x).max() < 1e-6]))
                      for x in poses])
    print(line + f"  | EAIK {t_e:7.4f} ms  {ecount:4.2f} sol  batch {b_e:7.4f} ms/target"
                 f"  | ratio single {t_r3 / t_e:5.2f} batch {b_r3 / b_e:5.2f}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--kinds", default=",".join(KINDS))
    a = ap.parse_args(argv)
    for kind in a.kinds.split(","):
        run(kind, a.n, a.seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
