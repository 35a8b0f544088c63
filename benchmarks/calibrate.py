"""Calibration speed and the docs figure, in one run.

    python benchmarks/calibrate.py [--robot panda] [--n 500] [--repeat 3] [--figure PNG]

Times ``r3kin.calibrate`` of a perturbed arm (lengths +-2 mm, directions +-0.2 deg, offsets
+-0.3 deg, base and tool) from ``--n`` noise-free poses, and, as the peer measured in the
same process, ``scipy.optimize.least_squares`` (method "lm", finite-difference Jacobian) on
the same identifiable parameters and residuals. The machines are shared and noisy: the
ratio is the figure that matters. ``--figure`` also writes the residual histograms of a
noisy UR5 calibration (0.05 mm / 0.01 deg, 20 % hold-out) used in docs/compare-calibrate.md.
Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from calibration_truth import perturbed

from r3kin.calibration import Model, calibrate, parameters
from r3kin.calibration.solver import Measurements, residuals


def scipy_peer(robot, q, poses, kept_names):  # type: ignore[no-untyped-def]
    from scipy.optimize import least_squares

    meas = Measurements(q, poses[:, :3, 3], poses[:, :3, :3])
    nominal = Model(robot.table)
    params = [p for p in parameters(robot.table) if p.name in kept_names]

    def fun(x: np.ndarray) -> np.ndarray:
        return (residuals(nominal.step(params, x), meas) / 1e-4).ravel()

    sol = least_squares(fun, np.zeros(len(params)), method="lm", xtol=1e-15, ftol=1e-15)
    return nominal.step(params, sol.x)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="panda")
    ap.add_argument("--n", type=int, default=500)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--figure", metavar="PNG")
    args = ap.parse_args()
    truth = perturbed(args.robot)
    q = truth.configurations(args.n, 2)
    poses = truth.poses(q)
    qf = truth.configurations(1000, 3)
    times = []
    res = None
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = calibrate(truth.nominal, q, poses)
        times.append(time.perf_counter() - t0)
    assert res is not None
    err = np.linalg.norm(res.robot.fk(qf)[:, :3, 3] - truth.poses(qf)[:, :3, 3], axis=1).max()
    print(f"{args.robot}: {truth.nominal.dof} axes, {args.n} poses, {len(res.fitted)} of "
          f"{len(res.params)} parameters identifiable, {res.iterations} iterations")
    print(f"  r3kin.calibrate  best {min(times):.3f} s (median {np.median(times):.3f} s); "
          f"FK vs truth on 1000 fresh configurations: max {err:.2e} m")
    t0 = time.perf_counter()
    peer = scipy_peer(truth.nominal, q, poses, {p.name for p in res.fitted})
    t_peer = time.perf_counter() - t0
    cal = peer.poses(qf)
    err_p = np.linalg.norm(cal[:, :3, 3] - truth.poses(qf)[:, :3, 3], axis=1).max()
    print(f"  scipy least_squares (lm, FD Jacobian, same parameters) {t_peer:.3f} s; max "
          f"{err_p:.2e} m; ratio scipy / r3kin {t_peer / min(times):.1f}")
    if args.figure:
        from r3kin.calibration_plots import write_histograms

        tr = perturbed("ur5", seed=4)
        n = 250
        qn = tr.configurations(n, 3)
        sp, sr = 0.05e-3, np.deg2rad(0.01)
        noisy, _ = tr.noisy_poses(qn, sp, sr, seed=8)
        r = calibrate(tr.nominal, qn, noisy, holdout=0.2, sigma=(sp, sr), seed=1)
        write_histograms(r, args.figure, title="UR5, 200 poses fitted + 50 held out, noise "
                         "0.05 mm / 0.01° per axis: residuals before and after calibration")
        print(r.summary().split("\nheld")[0])
        print(f"wrote {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
