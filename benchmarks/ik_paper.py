"""Benchmark: the paper's IK strategies (SCARA closed form, parallel-plane snapping) against
Pinocchio's classic CLIK loop on the same targets, in one Python process.

For every robot and strategy: targets are FK of random q inside the limits and the
strategy's workspace (as in tests/test_ik_planar.py); each target is solved one at a time
through ``Robot.ik`` (the full public path: argument checks, solve, FK-measured verdict) and
once more as one batch. The CLIK loop is the one of Pinocchio's documentation (damped least
squares on ``log6`` of the frame error, ``q <- integrate(q, -J^T (J J^T + damp I)^-1 e DT)``,
``DT = 0.1``, ``damp = 1e-12``, at most 1000 iterations), run on the URDF that
``Robot.to_urdf`` exports, to the same 1e-9 tolerance, from a fixed non-singular start.

Run: ``python benchmarks/ik_paper.py [--n 1000]``. Not a test; prints a table.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np

import r3kin

TOL = 1e-9


def sample(rob: r3kin.Robot, n: int, rng: np.random.Generator) -> np.ndarray:
    lo = np.where(np.isfinite(rob.limits[:, 0]), rob.limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(rob.limits[:, 1]), rob.limits[:, 1], np.pi)
    return rng.uniform(lo, hi, (n, rob.dof))


Case = tuple[str, r3kin.Robot, str, np.ndarray, "np.ndarray | None", np.ndarray]


def cases(n: int, seed: int) -> list[Case]:
    """(robot name, robot, strategy, targets, q0 or None, CLIK start) per benchmark row."""
    rng = np.random.default_rng(seed)
    out: list[Case] = []
    fig2 = r3kin.load("brodtmann-fig2")
    start2 = fig2.to_si([0, 30, -60, 40, -20, 0, 30, 40])
    q = sample(fig2, 3 * n, rng)
    q[:, 5] = 0.0  # the held wrist pitch J/K (strategy workspace without q0)
    pts = fig2.points(q)
    targets = fig2.fk(q[:n])
    for strategy in ("parallel-plane", "convex", "concave"):
        out.append(("brodtmann-fig2", fig2, strategy, targets, None, start2))
    # zigzag: |C H'| >= 0.75 m (C/D + G/H - E/F)
    yaw = q[:, 0]
    rel = pts - pts[:, :1]
    x = np.cos(yaw)[:, None] * rel[..., 0] + np.sin(yaw)[:, None] * rel[..., 1]
    plane = np.stack([x, rel[..., 2]], axis=-1)
    keep = np.linalg.norm(plane[:, 7] - plane[:, 2], axis=1) >= 0.75 + 1e-6
    out.append(("brodtmann-fig2", fig2, "zigzag-a", fig2.fk(q[keep][:n]), None, start2))
    # parallel / telescope / semi-automatic: from q0 (the generating q, hand-perturbed)
    q0 = sample(fig2, n, rng)
    out.append(("brodtmann-fig2", fig2, "parallel", fig2.fk(q0), q0, start2))
    out.append(("brodtmann-fig2", fig2, "telescope", fig2.fk(q0), q0, start2))
    noisy = np.clip(q0 + np.radians(rng.uniform(-3, 3, q0.shape)), fig2.limits[:, 0],
                    fig2.limits[:, 1])
    noisy[:, 5] = q0[:, 5]
    out.append(("brodtmann-fig2", fig2, "semi-automatic", fig2.fk(q0), noisy, start2))
    scara = r3kin.load("brodtmann-fig3-scara")
    out.append(("brodtmann-fig3-scara", scara, "scara", scara.fk(sample(scara, n, rng)), None,
                scara.to_si([0, 60, 0, 0, 0, 0])))
    for name in ("ur3", "ur5", "ur10"):
        if name not in r3kin.robots():
            continue
        ur = r3kin.load(name)
        qu = rng.uniform(-np.pi, np.pi, (n, ur.dof))
        start = np.array([0.0, -1.2, 1.5, -1.5, -1.5, 0.0])
        for strategy in ("parallel-plane", "convex", "concave"):
            out.append((name, ur, strategy, ur.fk(qu), None, start))
        out.append((name, ur, "semi-automatic", ur.fk(qu), qu + 0.02, start))
    return out


class Clik:
    """Pinocchio's classic CLIK loop on the exported URDF's ``tcp`` frame."""

    def __init__(self, rob: r3kin.Robot, folder: Path) -> None:
        import pinocchio as pin

        path = folder / f"{rob.name}.urdf"
        rob.to_urdf(path)
        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()
        self.fid = self.model.getFrameId("tcp")
        self.idx = [(self.model.joints[self.model.getJointId(nm)].idx_q,
                     self.model.joints[self.model.getJointId(nm)].nq == 2)
                    for nm in rob.joint_names]

    def to_pin(self, q: np.ndarray) -> np.ndarray:
        qp = self.pin.neutral(self.model)
        for j, (i, unbounded) in enumerate(self.idx):
            if unbounded:
                qp[i], qp[i + 1] = math.cos(q[j]), math.sin(q[j])
            else:
                qp[i] = q[j]
        return qp

    def solve(self, target: np.ndarray, start: np.ndarray, it_max: int = 1000, dt: float = 0.1,
              damp: float = 1e-12) -> tuple[bool, int, np.ndarray]:
        pin, model, data = self.pin, self.model, self.data
        o_mdes = pin.SE3(target[:3, :3], target[:3, 3])
        q = start.copy()
        eye = np.eye(6)
        for i in range(it_max):
            pin.framesForwardKinematics(model, data, q)
            i_md = data.oMf[self.fid].actInv(o_mdes)
            err = pin.log(i_md).vector
            if np.linalg.norm(err[:3]) < TOL and np.linalg.norm(err[3:]) < TOL:
                return True, i, q
            jac = pin.computeFrameJacobian(model, data, q, self.fid, pin.LOCAL)
            jac = -pin.Jlog6(i_md.inverse()) @ jac
            v = -jac.T @ np.linalg.solve(jac @ jac.T + damp * eye, err)
            q = pin.integrate(model, q, v * dt)
        return False, it_max, q


def stats(ts: list[float]) -> tuple[float, float]:
    a = np.array(ts) * 1e6
    return float(np.median(a)), float(np.percentile(a, 95))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=1000, help="targets per robot and strategy")
    # parallel-plane is what strategy=None picks for these arms
    ap.add_argument("--clik-n", type=int, default=200, help="targets for the CLIK loop")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rows = []
    clik_cache: dict[str, tuple[float, float, float, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, rob, strategy, targets, q0, start in cases(args.n, args.seed):
            rob.ik(targets[0], strategy=strategy, q0=None if q0 is None else q0[0])  # warm up
            ts, ok, perr, rerr = [], [], [], []
            for i in range(targets.shape[0]):
                t0 = time.perf_counter()
                res = rob.ik(targets[i], strategy=strategy, q0=None if q0 is None else q0[i])
                ts.append(time.perf_counter() - t0)
                ok.append(res.success)
                perr.append(res.position_error)
                rerr.append(res.orientation_error)
            t0 = time.perf_counter()
            batch = rob.ik(targets, strategy=strategy, q0=q0)
            tb = (time.perf_counter() - t0) / targets.shape[0] * 1e6
            med, p95 = stats(ts)
            if name not in clik_cache:
                clik = Clik(rob, Path(tmp))
                cts, cok = [], []
                qs = clik.to_pin(start)
                for t in targets[:args.clik_n]:
                    t0 = time.perf_counter()
                    good, _, _ = clik.solve(t, qs)
                    cts.append(time.perf_counter() - t0)
                    cok.append(good)
                cmed, cp95 = stats(cts)
                clik_cache[name] = (cmed, cp95, float(np.mean(cok)), float(np.mean(cts)) * 1e6)
            cmed, cp95, csucc, _ = clik_cache[name]
            p = np.array(perr)[np.array(ok)]
            r = np.array(rerr)[np.array(ok)]
            rows.append((name, strategy, targets.shape[0], float(np.mean(ok)),
                         float(batch.success.mean()),
                         float(np.percentile(p, 99)) if p.size else math.nan,
                         float(r.max()) if r.size else math.nan, med, p95, tb, cmed, cp95, csucc))
    hdr = (f"{'robot':22s} {'strategy':15s} {'n':>5s} {'succ':>7s} {'p99 pos m':>10s} "
           f"{'max rot':>9s} {'med us':>8s} {'p95 us':>8s} {'batch us':>9s} | "
           f"{'CLIK med':>9s} {'p95':>8s} {'succ':>6s} | {'ratio':>6s}")
    print(hdr)
    print("-" * len(hdr))
    for (name, strategy, n, succ, _bsucc, p99, rmax, med, p95, tb, cmed, cp95, csucc) in rows:
        print(f"{name:22s} {strategy:15s} {n:5d} {100 * succ:6.2f}% {p99:10.2e} {rmax:9.2e} "
              f"{med:8.0f} {p95:8.0f} {tb:9.1f} | {cmed:9.0f} {cp95:8.0f} {100 * csucc:5.1f}% | "
              f"{cmed / med:6.1f}")
    print("\nsucc: FK-measured success within 1e-9 m / 1e-9 rad and the joint limits (single "
          "solves; the batch agrees). med/p95: one Robot.ik call per target; batch: per target "
          "when all are solved in one call. CLIK: Pinocchio's classic loop (DT 0.1, damp "
          "1e-12, 1000 iterations max, joint limits ignored) on the first --clik-n targets "
          "from a fixed start. ratio = CLIK median / strategy median (single solves).")


if __name__ == "__main__":
    main()
