"""Batch FK throughput and single-call latency: r3kin against Pinocchio, in one run.

    python benchmarks/fk.py [--robot ur5] [--n 100000] [--repeat 7] [--big 2000000]
                            [--windows 300] [--single]

The machines are shared and noisy, so the figures that matter are the *ratios* against the
peers measured here in the same process: Pinocchio's ``forwardKinematics`` +
``updateFramePlacements`` in a Python loop that collects the TCP poses into an ``(N, 4, 4)``
array (and the same loop without keeping the poses), a naive ``@njit(parallel=True)`` loop
over configurations written here (general Rodrigues per joint, no NVO sparsity), and a plain
vectorized numpy product of exponentials. ``--big`` times ``points`` and ``jacobian`` of that
many configurations and reports the peak memory above the output (0 to skip).
Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
import numpy as np

import r3kin
from r3kin import kinematics
from r3kin.rotation import r3_unchecked


def best_of(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """(best, median) wall time in seconds over ``repeat`` calls after one warm-up."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def sample_q(robot: r3kin.Robot, n: int, seed: int = 0) -> np.ndarray:
    lim = np.where(np.isfinite(robot.limits), robot.limits, np.array([-np.pi, np.pi]))
    return np.random.default_rng(seed).uniform(lim[:, 0], lim[:, 1], size=(n, robot.dof))


def numpy_poe(robot: r3kin.Robot) -> Callable[[np.ndarray], np.ndarray]:
    """A plain batched product of exponentials (rotary-only chains): T = e^{S1 q1}...M."""
    fwd = robot.forward(robot.zero())
    chain = robot.chain
    home = np.eye(4)
    home[:3, :3] = chain.tool
    home[:3, 3] = fwd.points[-1]
    # Screw j: rotation about home axis u_k through its point at mechanical zero.
    joints = [(chain.u[k], fwd.points[k]) for k in chain.joint_row]

    def poe(q: np.ndarray) -> np.ndarray:
        n = q.shape[0]
        theta = chain.joint_values(q)
        t = np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
        for j, (w, p) in enumerate(joints):
            e = np.zeros((n, 4, 4))
            rot = r3_unchecked(w, theta[:, j])
            e[:, :3, :3] = rot
            e[:, :3, 3] = p - rot @ p
            e[:, 3, 3] = 1.0
            t = t @ e
        return t @ home

    return poe


@numba.njit(parallel=True, cache=True)
def _naive(q: np.ndarray, u: np.ndarray, length: np.ndarray, rj: np.ndarray,
           sign: np.ndarray, offset: np.ndarray, base: np.ndarray, tool: np.ndarray,
           out: np.ndarray) -> None:
    """Per configuration: cos/sin, a general Rodrigues matrix and a 3x3 product per joint
    (scalars in registers), as one would first write it."""
    for i in numba.prange(q.shape[0]):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        px, py, pz = base[0], base[1], base[2]
        for k in range(u.shape[0]):
            x, y, z = u[k, 0], u[k, 1], u[k, 2]
            px += length[k] * (r00 * x + r01 * y + r02 * z)
            py += length[k] * (r10 * x + r11 * y + r12 * z)
            pz += length[k] * (r20 * x + r21 * y + r22 * z)
            j = rj[k]
            if j >= 0:
                a = sign[j] * q[i, j] + offset[j]
                c, s = np.cos(a), np.sin(a)
                v = 1.0 - c
                m00, m01, m02 = x * x * v + c, x * y * v - z * s, x * z * v + y * s
                m10, m11, m12 = y * x * v + z * s, y * y * v + c, y * z * v - x * s
                m20, m21, m22 = z * x * v - y * s, z * y * v + x * s, z * z * v + c
                r00, r01, r02 = (r00 * m00 + r01 * m10 + r02 * m20, r00 * m01 + r01 * m11
                                 + r02 * m21, r00 * m02 + r01 * m12 + r02 * m22)
                r10, r11, r12 = (r10 * m00 + r11 * m10 + r12 * m20, r10 * m01 + r11 * m11
                                 + r12 * m21, r10 * m02 + r11 * m12 + r12 * m22)
                r20, r21, r22 = (r20 * m00 + r21 * m10 + r22 * m20, r20 * m01 + r21 * m11
                                 + r22 * m21, r20 * m02 + r21 * m12 + r22 * m22)
        rr = ((r00, r01, r02), (r10, r11, r12), (r20, r21, r22))
        for a_ in range(3):
            for b_ in range(3):
                out[i, a_, b_] = (rr[a_][0] * tool[0, b_] + rr[a_][1] * tool[1, b_]
                                  + rr[a_][2] * tool[2, b_])
        out[i, 0, 3], out[i, 1, 3], out[i, 2, 3] = px, py, pz
        out[i, 3, 0], out[i, 3, 1], out[i, 3, 2], out[i, 3, 3] = 0.0, 0.0, 0.0, 1.0


def naive_njit(robot: r3kin.Robot) -> Callable[[np.ndarray], np.ndarray] | None:
    """A plain ``@njit(parallel=True)`` loop over configurations (rotary rows only)."""
    ch = robot.chain
    if ch.tel_joint.max() >= 0:
        return None
    rj = ch.rot_joint.astype(np.int64)

    def run(q: np.ndarray) -> np.ndarray:
        out = np.empty((q.shape[0], 4, 4))
        _naive(q, ch.u, ch.length, rj, ch.sign, ch.offset, ch.base, ch.tool, out)
        return out

    return run


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def pinocchio_loop(robot: r3kin.Robot
                   ) -> tuple[Callable[[np.ndarray, bool], object], str, Any] | None:
    """Pinocchio FK of the robot's source URDF (or its r3kin export) in a Python loop."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    src = robot.table.source
    urdf: Path | None = None
    if src.get("kind") == "urdf":
        try:
            from r3kin.convert.sources import source_path

            urdf = source_path(src)
        except Exception:  # fall back to the export below
            urdf = None
    tip = str(src.get("tip_link", "tcp"))
    if urdf is None or not urdf.exists():
        import tempfile

        if not hasattr(robot, "to_urdf"):
            return None
        urdf = Path(tempfile.mkdtemp()) / "robot.urdf"
        robot.to_urdf(urdf)
        tip = "tcp"
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    fid = model.getFrameId(tip)
    names = list(robot.joint_names)
    idx = [model.joints[model.getJointId(n)].idx_q for n in names]

    def run(q: np.ndarray, keep: bool) -> object:
        out = np.empty((q.shape[0], 4, 4)) if keep else None
        x = pin.neutral(model)
        for i in range(q.shape[0]):
            x[idx] = q[i]
            pin.forwardKinematics(model, data, x)
            pin.updateFramePlacements(model, data)
            if out is not None:
                out[i] = data.oMf[fid].homogeneous
        return out

    return run, f"pinocchio {pin.__version__}", (model, data, fid, pin.neutral(model))


def single_call(robot: r3kin.Robot, q1: np.ndarray, pin_args: Any, windows: int) -> None:
    """Single-call latency of ``Robot.fk(q)`` (checks included, a fresh (4, 4)), with and
    without ``check_limits``, and of Pinocchio's ``forwardKinematics`` +
    ``updateFramePlacements``: ``windows`` rounds of 400 calls each, the candidates
    interleaved round by round (the machine's load hits them alike); min and median of the
    per-call times and their ratios."""
    import timeit

    fk = robot.fk
    cands: dict[str, Callable[[], object]] = {
        "Robot.fk(q)": lambda: fk(q1),
        "Robot.fk(q, check_limits=True)": lambda: fk(q1, check_limits=True)}
    if pin_args is not None:
        import pinocchio as pin

        model, data, _fid, x = pin_args
        x = x.copy()  # the same configuration as r3kin's (sin/cos take their time by value)
        x[[model.joints[model.getJointId(n)].idx_q for n in robot.joint_names]] = q1
        fkin, update = pin.forwardKinematics, pin.updateFramePlacements
        cands["Pinocchio forwardKinematics + updateFramePlacements"] = (
            lambda: (fkin(model, data, x), update(model, data)))
    times: dict[str, list[float]] = {k: [] for k in cands}
    for fn in cands.values():
        fn()
    for _ in range(windows):
        for k, fn in cands.items():
            times[k].append(timeit.timeit(fn, number=400) / 400)
    peer = times.get("Pinocchio forwardKinematics + updateFramePlacements")
    print(f"\nsingle call, {windows} interleaved rounds of 400 calls")
    print(f"{'':<54}{'min us':>9}{'median us':>11}{'ratio min':>11}{'ratio med':>11}")
    for k, v in times.items():
        lo, med = min(v), statistics.median(v)
        rat = (f"{lo / min(peer):>10.2f}x{med / statistics.median(peer):>10.2f}x"
               if peer else "")
        print(f"{k:<54}{lo * 1e6:>9.3f}{med * 1e6:>11.3f}{rat}")
    if peer:
        print("ratio = against Pinocchio, same run")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="ur5")
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--big", type=int, default=0, help="configs for points/jacobian memory")
    ap.add_argument("--windows", type=int, default=300, help="rounds of the single-call test")
    ap.add_argument("--single", action="store_true", help="the single-call latency only")
    args = ap.parse_args()
    name = args.robot if args.robot in r3kin.robots() else "brodtmann-fig2"
    robot = r3kin.load(name)
    q = sample_q(robot, args.n)
    print(f"robot {name}: {robot.dof} joints, {robot.table.n_rows} rows; N = {args.n}")
    if args.single:
        pin_run = pinocchio_loop(robot)
        single_call(robot, q[0], pin_run[2] if pin_run is not None else None, args.windows)
        print(f"load: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cpus")
        return
    rows: list[tuple[str, float]] = []

    robot.fk(q[:10])  # load the kernels (compiled once, cached on disk)
    for threads in (1, 2):
        numba.set_num_threads(threads)
        best, _ = best_of(lambda: kinematics.tcp(robot.chain, q), args.repeat)
        rows.append((f"r3kin kernel (Robot.fk), {threads} thread(s)", args.n / best))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    best, _ = best_of(lambda: robot.fk(q), args.repeat)
    rows.append(("r3kin Robot.fk (checks and reshape included)", args.n / best))
    naive = naive_njit(robot)
    if naive is not None:
        err = np.abs(naive(q[:100]) - robot.fk(q[:100])).max()
        for threads in (1, 2):
            numba.set_num_threads(threads)
            best, _ = best_of(lambda: naive(q), args.repeat)
            rows.append((f"naive @njit(parallel) loop, {threads} thread(s) (diff {err:.0e})",
                         args.n / best))
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    n_small = min(args.n, 20_000)
    if robot.chain.tel_joint.max() < 0:
        poe = numpy_poe(robot)
        ref = poe(q[:100])
        err = np.abs(ref - robot.fk(q[:100])).max()
        best, _ = best_of(lambda: poe(q[:n_small]), 3)
        rows.append((f"numpy PoE, batched (max diff to r3kin {err:.1e})", n_small / best))
    pin_run = pinocchio_loop(robot)
    if pin_run is not None:
        run, label, _ = pin_run
        n_pin = min(args.n, 20_000)
        best, _ = best_of(lambda: run(q[:n_pin], True), 3)
        rows.append((f"{label} loop, poses kept (N={n_pin})", n_pin / best))
        best, _ = best_of(lambda: run(q[:n_pin], False), 3)
        rows.append((f"{label} loop, poses not kept (N={n_pin})", n_pin / best))
        peer = rows[-2][1]
    else:
        peer = None

    print(f"\n{'throughput (TCP pose as (N, 4, 4))':<58}{'configs/s':>14}{'ratio':>10}")
    for label, rate in rows:
        ratio = f"{rate / peer:8.2f}x" if peer else ""
        print(f"{label:<58}{rate / 1e6:>12.2f} M{ratio:>10}")
    if peer:
        print("ratio = against the Pinocchio loop that keeps the poses, same run")

    single_call(robot, q[0], pin_run[2] if pin_run is not None else None, args.windows)
    print(f"load: {os.getloadavg()[0]:.2f} (1 min), {os.cpu_count()} cpus")
    if args.big:
        big = sample_q(robot, args.big, seed=1)
        for what, fn, width in (("points", robot.points, (robot.table.n_rows + 1) * 3),
                                ("jacobian", robot.jacobian, 6 * robot.dof)):
            before = peak_rss_mb()
            t0 = time.perf_counter()
            out = fn(big)
            dt = time.perf_counter() - t0
            size = out.nbytes / 2**20
            del out
            print(f"{what} of {args.big} configs: {dt:.2f} s, output {size:.0f} MB, peak RSS "
                  f"grew {max(peak_rss_mb() - before, 0):.0f} MB (input q "
                  f"{big.nbytes / 2**20:.0f} MB; {width} values per config)")


if __name__ == "__main__":
    main()
