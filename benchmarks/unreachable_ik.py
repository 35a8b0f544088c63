"""How long IK takes to give up on an unreachable target, against a reachable solve.

    python benchmarks/unreachable_ik.py [--repeat 7]

The unit tests only check that such targets fail with a reason; the time to fail is
measured here, as a ratio to solving a reachable target of the same robot with the same
strategy in the same run (the machines are shared and noisy). Not a test: nothing here
asserts a time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import r3kin


def best_of(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def cases() -> list[tuple[str, str | None, np.ndarray, np.ndarray]]:
    """(robot, strategy, unreachable target, reachable target)."""
    out = []
    for name, strategy, far_xyz in (("brodtmann-fig2", None, (3.0, 1.0, 1.0)),
                                    ("brodtmann-fig3-scara", None, (2.0, 0.5, 0.0)),
                                    ("panda", "numeric", (3.0, 0.0, 0.5))):
        rob = r3kin.load(name)
        good = rob.fk(rob.to_si(np.zeros(rob.dof)) + 0.3)
        far = good.copy()
        far[:3, 3] = far_xyz
        out.append((name, strategy, far, good))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    print(f"{'robot':22} {'strategy':9} {'unreachable':>12} {'reachable':>10} {'ratio':>6}")
    for name, strategy, far, good in cases():
        rob = r3kin.load(name)
        t_far = best_of(lambda r=rob, t=far, s=strategy: r.ik(t, strategy=s), args.repeat)
        t_good = best_of(lambda r=rob, t=good, s=strategy: r.ik(t, strategy=s), args.repeat)
        print(f"{name:22} {strategy or 'auto':9} {t_far * 1e3:9.2f} ms {t_good * 1e3:7.2f} ms "
              f"{t_far / t_good:6.1f}")
    print(f"(best of {args.repeat} calls each)")


if __name__ == "__main__":
    main()
