"""r3kin's compiled kernels (numba): every algorithm once, over arrays only.

* :mod:`.rotation` — R3 (Rodrigues) and the rotation log;
* :mod:`.fk` — TCP pose, kink points, cumulative rotations and the world-frame Jacobian in
  one pass over the rows (row-driven joint map: coupled rows come free);
* :mod:`.limits` — wrap into the limits (modulo 2 pi), joint-space distance;
* :mod:`.lm` — pose error, the damped box-constrained Levenberg-Marquardt step;
* :mod:`.lm_solve` — the whole multi-start numeric IK solve of one target or a batch;
* :mod:`.seeds` — its starts: the seed library's nearest poses, counter-based restarts;
* :mod:`.measure` — the IK verdict's FK-measured errors and limit test, the target check;
* :mod:`.native` — a C-callable kernel and the call through its address (compiled once,
  linked into no caller).

Kernels never see a ``Robot``; the chain's array (:class:`r3kin.chain.Chain` ``model``)
is their input. Compiled on first use and cached on disk
(docs/kernels.md). The names below are the entry points Python calls.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import numpy as np

from . import fk, limits, lm, lm_solve, measure, rotation, seeds
from ._jit import KernelCompileError, entry_point, guard

fk_batch = fk.batch
fk_tcp = fk.tcp
fk_tcp_one = fk.tcp_one
fk_tcp_one_limited = fk.tcp_one_limited
fk_batch_parallel = fk.batch_parallel
r3_batch = rotation._r3_batch
log_batch = rotation._log_batch
wrap_batch = limits.wrap_batch
uniforms = seeds.uniforms_batch
nearest_seeds = seeds.nearest_batch
solve_batch = lm_solve.solve_batch
sigma_batch = lm.sigma_batch
measure_batch = measure.measure
measure_one = measure.measure_one
pose_ok = measure.pose_ok
poses_ok = measure.poses_ok

guard(sys.modules[__name__], ("fk_batch", "fk_tcp", "fk_tcp_one", "fk_tcp_one_limited",
                              "fk_batch_parallel",
                              "r3_batch", "log_batch",
                              "wrap_batch", "uniforms", "nearest_seeds", "solve_batch",
                              "sigma_batch",
                              "measure_batch", "measure_one", "pose_ok", "poses_ok"))


def fk_one_entry(limited: bool = False) -> Callable[..., int]:
    """The compiled entry of :func:`.fk.tcp_one` ``(q, model, pose)`` (``limited``:
    :func:`.fk.tcp_one_limited` ``(q, model, limits, pose)``) for ``q`` a float64 (dof,)
    array of any strides, ``model`` and ``limits`` float64 2-d C arrays, ``pose`` a float64
    (4, 4) C array: called without numba's type resolution (~0.2 us). The caller checks
    that ``q`` is a 1-d float64 ndarray (the entry reads it as one, unchecked); the kernel
    checks its size, finiteness and limits (a status code)."""
    q = np.zeros(4)[::2]  # a strided (dof,) (size 1 would count as C-contiguous): layout "A"
    model, pose = np.zeros((4, 10)), np.empty((4, 4))
    # the guarded first call compiles or loads the kernel (a failure: one line)
    if limited:
        lim = np.zeros((1, 2))
        fk_tcp_one_limited(q, model, lim, pose)
        return entry_point(fk.tcp_one_limited, q, model, lim, pose)
    fk_tcp_one(q, model, pose)
    return entry_point(fk.tcp_one, q, model, pose)


__all__ = ["KernelCompileError"]
