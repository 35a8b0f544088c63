"""1-D search IK (r3kin.ik.strategies.search) against EAIK and multi-start numeric, one run.

    python benchmarks/ik_search.py [--n 300] [--single-n 50] [--numeric-n 20]

On the synthetic 6-axis arms of tests/search_arms.py (no closed form; axes 5 and 6 meet,
or 1 and 2): ``n`` random targets (FK of q uniform within the limits, fixed seed). For each
solver: solutions per target, the share of targets whose solutions contain the generating
q (modulo 2 pi), the largest FK error of a returned solution, and the time per target
(r3kin batched, and one ``ik_all`` call per target on the first ``--single-n``; one call
per target for EAIK, which is C++). EAIK gets the same
geometry as an H/P robot (home axes and the offsets between points on them). Not a test.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from search_arms import KINDS, arm

import r3kin
from r3kin.ik.families.structure import home_axes
from r3kin.kinematics import forward, mechanical_zero
from r3kin.rotation import rotation_distance


def contains(qs: list[np.ndarray], q: np.ndarray) -> bool:
    if not qs:
        return False
    d = np.angle(np.exp(1j * (np.array(qs) - q)))
    return bool(np.min(np.max(np.abs(d), axis=1)) < 1e-6)


def max_error(rob: r3kin.Robot, qs: list[np.ndarray], target: np.ndarray) -> float:
    if not qs:
        return 0.0
    t = rob.fk(np.array(qs))
    return float(max(np.max(np.linalg.norm(t[:, :3, 3] - target[:3, 3], axis=1)),
                     np.max(rotation_distance(t[:, :3, :3], target[:3, :3]))))


def report(name: str, sols: list[list[np.ndarray]], q: np.ndarray, rob: r3kin.Robot,
           targets: np.ndarray, seconds: float, note: str = "") -> None:
    n = len(sols)
    hit = np.mean([contains(s, q[i]) for i, s in enumerate(sols)])
    err = max(max_error(rob, s, targets[i]) for i, s in enumerate(sols))
    print(f"  {name:24s} n={n:<5d} solutions {np.mean([len(s) for s in sols]):5.2f}  "
          f"contains generator {100 * hit:6.2f}%  max error {err:.1e}  "
          f"{1e3 * seconds / n:8.3f} ms/target  {note}", flush=True)


def eaik_rows(rob: r3kin.Robot, targets: np.ndarray) -> tuple[list[list[np.ndarray]], float,
                                                              str] | None:
    try:
        from eaik.IK_HP import HPRobot
    except Exception:
        return None
    ch = rob.chain
    h, o = home_axes(ch)
    fwd = forward(ch, mechanical_zero(ch))
    m_rot = fwd.rotations[0, -1] @ ch.tool
    pts = np.vstack([ch.base, o, fwd.points[0, -1]])
    bot: Any = HPRobot(np.where(np.abs(h) < 1e-12, 0.0, h), np.diff(pts, axis=0))
    if not bot.hasKnownDecomposition():
        return [], 0.0, f"[{bot.getKinematicFamily()}: no subproblem decomposition known]"
    poses = targets.copy()
    poses[:, :3, :3] = targets[:, :3, :3] @ m_rot.T
    out = []
    t0 = time.perf_counter()
    for p in poses:
        sol = bot.IK(p)
        out.append([(np.asarray(qq) - ch.offset) * ch.sign
                    for qq, ls in zip(sol.Q, sol.is_LS) if not ls])
    seconds = time.perf_counter() - t0
    return out, seconds, f"[{bot.getKinematicFamily()}]"


def per_target(rob: Any, targets: np.ndarray, strategy: str, tol: dict[str, float]
               ) -> tuple[list[list[np.ndarray]], float]:
    """One ``ik_all`` call per target with ``strategy``: each target's solutions and the
    total time (s)."""
    t0 = time.perf_counter()
    sols = [[s.q for s in rob.ik_all(t, strategy=strategy, **tol)] for t in targets]
    return sols, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--numeric-n", type=int, default=20,
                    help="targets for numeric multi-start ik_all (slow)")
    ap.add_argument("--single-n", type=int, default=50,
                    help="targets solved one ik_all call each")
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args(argv)
    tol = dict(position_tol=1e-12, orientation_tol=1e-12)
    for kind in KINDS:
        rob = arm(kind)
        lo, hi = rob.limits[:, 0], rob.limits[:, 1]
        q = np.random.default_rng(args.seed).uniform(lo, hi, size=(args.n, 6))
        targets = rob.fk(q)
        print(f"{rob.name}: {args.n} targets", flush=True)
        rob.ik_all(targets[:2], strategy="search", **tol)  # warm-up
        t0 = time.perf_counter()
        res = rob.ik_all(targets, strategy="search", **tol)
        seconds = time.perf_counter() - t0
        sols = [list(res.q[i, res.valid[i]]) for i in range(args.n)]
        report("r3kin search (batched)", sols, q, rob, targets, seconds)
        m = min(args.single_n, args.n)
        single, seconds = per_target(rob, targets[:m], "search", tol)
        report("r3kin search (single)", single, q[:m], rob, targets[:m], seconds,
               "[one ik_all per target]")
        e = eaik_rows(rob, targets)
        if e is not None and e[0]:
            report("EAIK (C++)", e[0], q, rob, targets, e[1], e[2])
        elif e is not None:
            print(f"  {'EAIK (C++)':24s} not applicable {e[2]}", flush=True)
        m = min(args.numeric_n, args.n)
        multi, seconds = per_target(rob, targets[:m], "numeric", tol)
        report("r3kin numeric multi-start", multi, q[:m], rob, targets[:m], seconds,
               "[64 starts]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
