"""Benchmark: the paper's IK strategies (SCARA closed form, parallel-plane snapping) against
Pinocchio's classic CLIK loop on the same targets, in one Python process.

For every robot and strategy: targets are FK of random q inside the limits and the
strategy's workspace (as in tests/test_ik_planar.py); each target is solved one at a time
through ``Robot.ik`` (the full public path: argument checks, solve, FK-measured verdict) and
once more as one batch. The CLIK loop is the one of Pinocchio's documentation (damped least
squares on ``log6`` of the frame error, ``q <- integrate(q, -J^T (J J^T + damp I)^-1 e DT)``,
``DT = 0.1``, ``damp = 1e-12``, at most 1000 iterations), run on the URDF that
``Robot.to_urdf`` exports, to the same 1e-9 tolerance, from a fixed non-singular start.

``--against TREE`` instead compares with another r3kin tree (commit 8f13a6a, the issues'
"today"): the single-target requests above (first ``--n`` targets), ``Robot.follow`` of
paths (the Fig. 2 line of tests/test_ik_path.py per strategy, the Fig. 6d telescope path,
a SCARA and a UR5 line) and the motion protocol (``r3kin path``), in two worker processes
(one per tree, alternated), with the largest difference of the answers.

Run: ``python benchmarks/ik_paper.py [--n 1000]`` or ``python benchmarks/ik_paper.py
--against /path/to/tree --n 200 [--steps 300 --reps 3]``. Not a test; prints a table.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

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
    ap.add_argument("--against", type=Path, default=None, metavar="TREE",
                    help="compare with the r3kin tree TREE (e.g. commit 8f13a6a checked "
                         "out) instead of the CLIK table: ik, follow, r3kin path")
    ap.add_argument("--steps", type=int, default=300, help="poses per path (--against)")
    ap.add_argument("--reps", type=int, default=3, help="repetitions (--against)")
    ap.add_argument("--only", default="", metavar="TEXT",
                    help="only the requests containing TEXT (--against), e.g. 'follow'")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        worker()
        return
    if args.against is not None:
        against(args.against.resolve(), args.n, args.steps, args.reps, args.seed, args.only)
        return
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



# ---------------------------------------------------------------------------------------
# Against a baseline tree (--against DIR): the same requests, answers and times
# ---------------------------------------------------------------------------------------
#
# Two worker processes run the jobs, one per tree (PYTHONPATH = the tree), alternately and
# ``--reps`` times each, so both see the same load; a job's time is its median over the
# repetitions. A job is one of: "ik" (one ``Robot.ik`` per target), "follow" (one
# ``Robot.follow`` of a path) or "protocol" (``r3kin path ...`` through ``r3kin.cli.main``
# into a temporary file). The answers (q, success) come back with the times.

Job = dict[str, Any]


def rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def worker_robot(spec: str) -> r3kin.Robot:
    """``name`` or ``name+widened`` (D/E's limits +-270 deg, tests/test_ik_path.py)."""
    import dataclasses

    name, _, variant = spec.partition("+")
    rob = r3kin.load(name)
    if variant == "widened":
        rows = list(rob.table.rows)
        joint = dataclasses.replace(rows[3].joints[0], limits=(-270.0, 270.0))
        rows[3] = dataclasses.replace(rows[3], joints=(joint,))
        rob = r3kin.Robot(dataclasses.replace(rob.table, rows=tuple(rows)))
    return rob


def run_job(job: Job, robots: dict[str, r3kin.Robot]) -> dict[str, Any]:
    """One job in this process (the worker's side): seconds and the answers."""
    if job["kind"] == "protocol":
        import contextlib
        import io

        from r3kin.cli import main as cli_main

        with tempfile.TemporaryDirectory() as tmp:
            out = str(Path(tmp) / "motion.csv")
            with contextlib.redirect_stdout(io.StringIO()), \
                    contextlib.redirect_stderr(io.StringIO()):
                t0, c0 = time.perf_counter(), time.process_time()
                code = cli_main([*job["argv"], "-o", out])
                seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
            rows = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2) if code == 0 else None
        return {"seconds": seconds, "cpu": cpu, "q": rows, "success": np.array([code == 0])}
    spec = job["robot"]
    if spec not in robots:
        robots[spec] = worker_robot(spec)
    rob = robots[spec]
    strategy, q0 = job["strategy"], job["q0"]
    if job["kind"] == "follow":
        t0, c0 = time.perf_counter(), time.process_time()
        m = rob.follow(job["targets"], strategy=strategy, q0=q0, **job.get("opts", {}))
        return {"seconds": time.perf_counter() - t0, "cpu": time.process_time() - c0,
                "q": m.q, "success": m.success}
    targets = job["targets"]
    q = np.empty((targets.shape[0], rob.dof))
    ok = np.empty(targets.shape[0], dtype=bool)
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(targets.shape[0]):
        res = rob.ik(targets[i], strategy=strategy, q0=None if q0 is None else q0[i])
        q[i], ok[i] = res.q, res.success
    return {"seconds": time.perf_counter() - t0, "cpu": time.process_time() - c0, "q": q,
            "success": ok}


def canonical(a: np.ndarray) -> np.ndarray:
    """A copy of ``a`` with numpy's own float64 dtype object (what callers in one process
    pass)."""
    out = np.empty(a.shape)
    out[...] = a
    return out


def worker() -> None:
    """Read pickled jobs from stdin, answer each on stdout (until EOF)."""
    import pickle

    robots: dict[str, r3kin.Robot] = {}
    inp, out = sys.stdin.buffer, sys.stdout.buffer
    while True:
        try:
            job = pickle.load(inp)
        except EOFError:
            return
        for key in ("targets", "q0"):  # unpickled arrays carry an equal but not the
            if job.get(key) is not None:  # canonical float64 dtype: quick paths decline it
                job[key] = canonical(job[key])
        pickle.dump(run_job(job, robots), out)
        out.flush()


class Tree:
    """A worker process on the r3kin tree at ``root``."""

    def __init__(self, root: Path) -> None:
        import os
        import subprocess

        env = dict(os.environ, PYTHONPATH=f"{root}{os.pathsep}{root / 'validation'}",
                   OPENBLAS_NUM_THREADS="1")
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()),
                                      "--worker"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, env=env, cwd=str(root))

    def __call__(self, job: Job) -> dict[str, Any]:
        import pickle

        assert self.proc.stdin is not None and self.proc.stdout is not None
        pickle.dump(job, self.proc.stdin)
        self.proc.stdin.flush()
        return pickle.load(self.proc.stdout)  # type: ignore[no-any-return]

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


def fig2_line(rob: r3kin.Robot, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """tests/test_ik_path.py's line across the Fig. 2 workspace (1.4 m, 40 deg) and q0."""
    from r3kin.ik.path import line

    q0 = rob.to_si([10, 30, -60, 40, -20, 0, 30, 40])
    a = rob.fk(q0)
    b = a.copy()
    b[:3, :3] = rz(0.4) @ a[:3, :3] @ ry(0.5)
    b[:3, 3] += [-0.6, 0.9, -0.8]
    return line(a, b, steps), q0


def telescope_path(steps: int) -> np.ndarray:
    """tests/test_ik_path.py's Fig. 6 c-f path: H along G/H through the fold at C."""
    from r3kin.ik.path import line

    g = math.radians(60.0)
    gh = np.array([math.sin(g), 0.0, math.cos(g)])
    c = np.array([0.0, 0.1, 0.15])
    rot = ry(g) @ rz(0.5) @ ry(-0.3)

    def pose(s: float) -> np.ndarray:
        t = np.eye(4)
        t[:3, :3] = rot
        t[:3, 3] = c + (s + 1.25) * gh
        return t

    return line(pose(0.3), pose(-0.3), steps)


def baseline_jobs(n: int, steps: int, seed: int) -> list[tuple[str, str, Job]]:
    """(label, request, job) of the comparison: the single-target cases of :func:`cases`
    (first ``n`` targets), paths of ``steps`` poses, and the motion protocol."""
    from r3kin.ik.path import line

    jobs: list[tuple[str, str, Job]] = []
    for name, _rob, strategy, targets, q0, _start in cases(n, seed):
        jobs.append((name, f"ik {strategy}", {
            "kind": "ik", "robot": name, "strategy": strategy, "targets": targets[:n],
            "q0": None if q0 is None else q0[:n]}))
    fig2 = r3kin.load("brodtmann-fig2")
    poses, q0 = fig2_line(fig2, steps)
    for strategy in (None, "convex", "concave", "zigzag-a", "zigzag-b", "parallel",
                     "semi-automatic"):
        jobs.append(("brodtmann-fig2", f"follow {strategy or 'auto'}", {
            "kind": "follow", "robot": "brodtmann-fig2", "strategy": strategy,
            "targets": poses, "q0": q0}))
    wide = worker_robot("brodtmann-fig2+widened")
    tele = telescope_path(2 * (steps // 2) + 1)
    start = wide.ik(tele[0], strategy="parallel", axis=math.radians(60.0)).q
    jobs.append(("brodtmann-fig2+widened", "follow telescope (Fig. 6d)", {
        "kind": "follow", "robot": "brodtmann-fig2+widened", "strategy": "telescope",
        "targets": tele, "q0": start}))
    scara = r3kin.load("brodtmann-fig3-scara")
    qa = scara.to_si([-30, 90, 60, 50, 10, -20])
    pa = line(scara.fk(qa), scara.fk(scara.to_si([20, 40, 20, -50, -10, 10])), steps)
    jobs.append(("brodtmann-fig3-scara", "follow auto", {
        "kind": "follow", "robot": "brodtmann-fig3-scara", "strategy": None, "targets": pa,
        "q0": qa}))
    if "ur5" in r3kin.robots():
        ur = r3kin.load("ur5")
        qu = np.array([0.3, -1.2, 1.5, -1.5, -1.5, 0.2])
        pu = ur.fk(qu)
        pb = pu.copy()
        pb[:3, 3] += [-0.15, 0.2, 0.1]
        pb[:3, :3] = rz(0.3) @ pu[:3, :3]
        for strategy in ("convex", "semi-automatic"):
            jobs.append(("ur5", f"follow {strategy}", {
                "kind": "follow", "robot": "ur5", "strategy": strategy,
                "targets": line(pu, pb, steps), "q0": qu}))
    fig2_args = ["path", "brodtmann-fig2", "--from", "q:10,30,-60,40,-20,0,30,40", "--to",
                 "1233.25,971.9,-132.1", "--steps", str(steps)]
    for strategy in ("convex", "semi-automatic"):
        jobs.append(("brodtmann-fig2", f"r3kin path --strategy {strategy}", {
            "kind": "protocol", "argv": [*fig2_args, "--strategy", strategy]}))
    jobs.append(("brodtmann-fig3-scara", "r3kin path", {
        "kind": "protocol", "argv": ["path", "brodtmann-fig3-scara", "--from",
                                     "q:-30,90,60,50,10,-20", "--to", "q:20,40,20,-50,-10,10",
                                     "--steps", str(steps)]}))
    return jobs


def against(base: Path, n: int, steps: int, reps: int, seed: int, only: str = "") -> None:
    """The comparison table: per job the time per target / step of both trees (median of
    ``reps`` alternate runs), their ratio (range over the repetitions) and the largest
    difference of the answers."""
    here = Path(__file__).resolve().parents[1]
    jobs = [j for j in baseline_jobs(n, steps, seed) if only in j[1]]
    trees = {"base": Tree(base), "now": Tree(here)}
    try:
        for tree in trees.values():  # warm up: compile / load every kernel once
            for _, _, job in jobs:
                small = dict(job)
                if job["kind"] == "ik":
                    small["targets"] = job["targets"][:2]
                    small["q0"] = None if job["q0"] is None else job["q0"][:2]
                tree(small)
        hdr = (f"{'robot':24s} {'request':34s} {'count':>5s} {'base us':>9s} {'now us':>8s} "
               f"{'ratio':>6s} {'range':>12s} {'wall':>5s} {'max |dq|':>9s} {'succ':>9s}")
        print(hdr)
        print("-" * len(hdr))
        for label, request, job in jobs:
            cpu: dict[str, list[float]] = {"base": [], "now": []}
            wall: dict[str, list[float]] = {"base": [], "now": []}
            answers: dict[str, dict[str, Any]] = {}
            for _ in range(reps):
                for key, tree in trees.items():
                    out = tree(job)
                    cpu[key].append(out["cpu"])
                    wall[key].append(out["seconds"])
                    answers[key] = out
            count = (1 if job["kind"] == "protocol" else job["targets"].shape[0])
            tb, tn = np.array(cpu["base"]), np.array(cpu["now"])
            ratios = tb / tn
            wall_ratio = float(np.median(wall["base"]) / np.median(wall["now"]))
            qb, qn = answers["base"]["q"], answers["now"]["q"]
            dq = (math.inf if qb is None or qn is None or qb.shape != qn.shape
                  else float(np.max(np.abs(qb - qn))))
            sb, sn = answers["base"]["success"], answers["now"]["success"]
            succ = f"{int(sn.sum())}/{sn.size}" + ("" if np.array_equal(sb, sn) else "!")
            print(f"{label:24s} {request:34s} {count:5d} {np.median(tb) / count * 1e6:9.1f} "
                  f"{np.median(tn) / count * 1e6:8.1f} {np.median(tb) / np.median(tn):6.1f} "
                  f"{ratios.min():5.1f}-{ratios.max():<6.1f} {wall_ratio:5.1f} {dq:9.1e} "
                  f"{succ:>9s}",
                  flush=True)
    finally:
        for tree in trees.values():
            tree.close()
    print(f"\nbase: {base} (its r3kin), now: {here}; one worker process each, jobs "
          f"alternated, {reps} repetitions; CPU us (process time: the shared cores' load "
          f"does not count) per target (ik: one Robot.ik each), per step "
          f"(follow: one Robot.follow of the path) or per command (r3kin path: the CLI in "
          f"process, --steps {steps}, the CSV read back for max |dq|, in table units). ratio "
          f"= base / now (median CPU times; range over the repetitions; wall: the same of "
          f"wall-clock medians). max |dq|: largest "
          f"difference of the answers (rad / m); succ: successes now, '!' when they differ "
          f"from base's.")

if __name__ == "__main__":
    main()
