"""Batch FK throughput and single-call latency: r3kin against Pinocchio, in one run.

    python benchmarks/fk.py [--robot ur5] [--n 100000] [--repeat 7]

The machines are shared and noisy, so the figures that matter are the *ratios* against the
peers measured here in the same process: Pinocchio's ``forwardKinematics`` +
``updateFramePlacements`` in a Python loop that collects the TCP poses into an ``(N, 4, 4)``
array (and the same loop without keeping the poses), and a plain vectorized numpy product of
exponentials (the textbook space-frame PoE over a batch, no NVO sparsity).
Not a test: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import r3kin
from r3kin.kinematics import TcpKernel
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
    joints = [(chain.u[k], fwd.points[0, k]) for k in chain.joint_row]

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


def pinocchio_loop(robot: r3kin.Robot) -> tuple[Callable[[np.ndarray, bool], object], str] | None:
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

    return run, f"pinocchio {pin.__version__}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robot", default="ur5")
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    name = args.robot if args.robot in r3kin.robots() else "brodtmann-fig2"
    robot = r3kin.load(name)
    q = sample_q(robot, args.n)
    print(f"robot {name}: {robot.dof} joints, {robot.table.n_rows} rows; N = {args.n}")
    rows: list[tuple[str, float]] = []

    for threads in (1, 2):
        kern = TcpKernel(robot.chain, threads=threads)
        best, _ = best_of(lambda k=kern: k(q), args.repeat)  # type: ignore[misc]
        rows.append((f"r3kin TcpKernel, {threads} thread(s)", args.n / best))
    best, _ = best_of(lambda: robot.fk(q), args.repeat)
    rows.append(("r3kin Robot.fk (default)", args.n / best))
    n_small = min(args.n, 20_000)
    if robot.chain.tel_joint.max() < 0:
        poe = numpy_poe(robot)
        ref = poe(q[:100])
        err = np.abs(ref - robot.fk(q[:100])).max()
        best, _ = best_of(lambda: poe(q[:n_small]), 3)
        rows.append((f"numpy PoE, batched (max diff to r3kin {err:.1e})", n_small / best))
    pin_run = pinocchio_loop(robot)
    if pin_run is not None:
        run, label = pin_run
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

    # Single-call latency
    q1 = q[0]
    calls = 2000
    t0 = time.perf_counter()
    for _ in range(calls):
        robot.fk(q1)
    lat = (time.perf_counter() - t0) / calls
    print(f"\nsingle-call latency: r3kin Robot.fk {lat * 1e6:.1f} us", end="")
    if pin_run is not None:
        run, _ = pin_run
        one = q[:1]
        t0 = time.perf_counter()
        for _ in range(calls):
            run(one, True)
        pl = (time.perf_counter() - t0) / calls
        print(f"; Pinocchio FK + frame update from Python {pl * 1e6:.1f} us "
              f"(ratio {pl / lat:.2f}x)")
    else:
        print()


if __name__ == "__main__":
    main()
