"""Redundant 7-axis IK (r3kin.ik.strategies.redundant) against one Pinocchio FK call, one run.

    python benchmarks/ik_redundant.py [--n 300]

On Panda, xArm7 (end-joint hold) and an iiwa 14 table (middle-joint hold,
tests/redundant_arms.py): ``n`` random targets (FK of q uniform within the limits, fixed
seed), tolerance 1e-12 m / 1e-12 rad. Reports the single-target ``Robot.ik`` time (median,
p95) as multiples of one Pinocchio single-configuration FK call measured in the same run,
batched targets per second (best of three calls; 256 or more targets run on numba's
threads; run with ``OPENBLAS_NUM_THREADS=1``), success
within limits and the largest FK error (Pinocchio of each arm's URDF), and the batched
``ik_all`` self-motion sampling: targets with a solution within the limits and the largest
Pinocchio FK error of every returned solution. The last columns are issue 15's acceptance:
single median <= 40x Pinocchio FK, p95 <= 5x the median, batched >= 30 k targets/s.
Not a test.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from pin_reference import PinocchioFK, pin_config, pose_errors, robot, sample_q
from redundant_arms import iiwa14

import r3kin


def pin_fk_seconds(pin: PinocchioFK, q: np.ndarray) -> float:
    """Median time of one Pinocchio ``framesForwardKinematics`` call (configurations
    prepared beforehand)."""
    cfg = [pin_config(pin.model, pin.names, x) for x in q]
    times = []
    for c in cfg:
        t0 = time.perf_counter()
        pin.pin.framesForwardKinematics(pin.model, pin.data, c)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def run(name: str, rob: r3kin.Robot, pin: PinocchioFK, n: int, seed: int) -> None:
    tol = dict(position_tol=1e-12, orientation_tol=1e-12)
    q = sample_q(rob, n, seed)
    targets = pin(q)
    rob.ik(targets, strategy="redundant", **tol)  # warm-up (compiled kernels, threads)
    rob.ik(targets[0], strategy="redundant", **tol)
    rob.ik_all(targets[:2], strategy="redundant", **tol)
    fk = pin_fk_seconds(pin, q)
    single = []
    for i in range(n):
        t0 = time.perf_counter()
        rob.ik(targets[i], strategy="redundant", **tol)
        single.append(time.perf_counter() - t0)
    batch = math.inf
    for _ in range(3):  # the best of three batched calls (the machine is shared)
        t0 = time.perf_counter()
        res = rob.ik(targets, strategy="redundant", **tol)
        batch = min(batch, time.perf_counter() - t0)
    pe, ae = pose_errors(pin(res.q[res.success]), targets[res.success])
    m = min(n, 100)
    t0 = time.perf_counter()
    sols = rob.ik_all(targets[:m], strategy="redundant", **tol)
    all_time = (time.perf_counter() - t0) / m
    ti, si = np.nonzero(sols.valid)
    ape, aae = pose_errors(pin(sols.q[ti, si]), targets[ti])
    med, p95 = np.median(single), np.percentile(single, 95)
    rate = n / batch
    ok = (med / fk <= 40, p95 / med <= 5, rate >= 30_000)
    with_one = 100 * np.mean(sols.success.any(axis=1))
    print(f"{name:8s} n={n} success {100 * res.success.mean():6.2f}%  max error "
          f"{max(pe.max(initial=0), ae.max(initial=0)):.1e}  single median {med * 1e3:.3f} ms "
          f"= {med / fk:6.1f}x Pinocchio FK, p95 {p95 * 1e3:.3f} ms = {p95 / fk:6.1f}x "
          f"(p95/median {p95 / med:.1f})  batched {rate:8.0f} targets/s  "
          f"[Pinocchio FK {fk * 1e6:.1f} us]  ik_all: {with_one:.0f}%"
          f" of {m} targets with a solution within limits, {sols.success.sum(axis=1).mean():.0f} "
          f"per target, max error {max(ape.max(initial=0), aae.max(initial=0)):.1e}, "
          f"{all_time * 1e3:.2f} ms/target  acceptance: median<=40x {'yes' if ok[0] else 'NO'}, "
          f"p95<=5x median {'yes' if ok[1] else 'NO'}, >=30k/s {'yes' if ok[2] else 'NO'}",
          flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args(argv)
    for name in ("panda", "xarm7"):
        rob = robot(name)
        run(name, rob, PinocchioFK(rob), args.n, args.seed)
    rob = iiwa14()
    with tempfile.TemporaryDirectory() as tmp:
        run("iiwa14", rob, PinocchioFK.of_export(rob, Path(tmp)), args.n, args.seed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
