"""General numerical IK: box-constrained Levenberg–Marquardt on the CCR pose error.

Works for any chain (rotary and telescope joints, 1 to n axes). One call solves a batch of
``N`` targets together: every iteration evaluates the pose and Jacobian of all active
*lanes* (a lane is one start configuration of one target) in one numpy pass and solves all
damped normal equations with one batched ``numpy.linalg.solve``; there is no Python loop
over targets. See ``docs/ik-general.md`` for the method, options and guarantees.

Per lane and iteration (``e``: the CCR error ``[p* - p; log(R* R^T)]``, ``J``: the R3
Jacobian in source joint values)::

    (J^T J + lam I) dq = J^T e               # damped step (minimal-norm on redundant arms)
    joints leaving their box: clamped, frozen, step re-solved for the others (active set)
    dq += N (k (q_ref - q))                  # redundant arms: null-space pull towards q_ref
    accept if the error decreased (lam / 10) else reject (lam * 10)

A lane stops when its FK-measured errors are within ``position_tol`` (m) and
``orientation_tol`` (rad), when it stalls (``lam`` too large) or after ``max_iterations``;
failed lanes are restarted from the next seed (nearest configurations of a cached seed
library first, then uniform random within limits) until ``restarts`` or ``timeout`` run out.
"""

from __future__ import annotations

import math
import time
import weakref
import zlib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.linalg import _umath_linalg
from numpy.typing import NDArray

from ..chain import Chain, per_chain
from ._kernel import PoseKernel, log_rotation, log_rotation_angle, pose_kernel
from ._scalar import ScalarKernel
from .dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    register,
)
from .options import Option

if TYPE_CHECKING:
    from .model import RobotModel as Robot

#: Arrays of any dtype (float values, int indices, bool masks).
Array = NDArray[Any]

#: Defaults (documented in docs/ik-general.md).
MAX_ITERATIONS = 40
STALL_WINDOW = 5  # iterations; a lane whose cost did not drop by STALL_FACTOR restarts
STALL_FACTOR = 0.5
STALL_NEAR = 1e-6  # cost 0.5 |e|^2 below which a lane is never declared stalled
NEAR_PATIENCE = 2  # ... and may run this many times max_iterations
NEAR_STALL_FACTOR = 0.9  # ... unless its cost fell by less than this factor in a window
HOP = 0.1  # std of a basin hop from the best point, as a fraction of each joint's box
RESTARTS = 200
MAX_BURST = 32  # starts launched together by one restart round (bursts double up to it)
ROUND_LOOPS = 10  # loops after which an unconverged target's next round starts regardless
TIMEOUT_SINGLE = 0.5  # s for one target
TIMEOUT_PER_TARGET = 0.01  # s per target in a batch (plus TIMEOUT_SINGLE)
LIBRARY_SIZE = 4096
# Library configurations are drawn this fraction of each joint's range inside the limits: a
# start away from the limits reaches a solution near them more often than the reverse
# (first-attempt success on 1000 targets: Panda 80 -> 91 %, xArm7 82 -> 89 %).
LIBRARY_INSET = 0.125
LIBRARY_STARTS = 16  # attempts seeded from the library (nearest first), then random
LAMBDA0 = 1e-3
LAMBDA_MIN = 1e-12
LAMBDA_MAX = 1e6
NULLSPACE_GAIN = 0.0
SINGULAR_SIGMA = 1e-5  # smallest singular value of J below which a pose counts as singular


# numpy.linalg's wrappers (type checks, error state) cost ~5 us per call, several times the
# LAPACK work on a 7x7 system; the gufuncs behind them are used directly where present.
_GESV = getattr(_umath_linalg, "solve1", None)
_SVD = getattr(_umath_linalg, "svd", None)


def _solve_small(a: Array, b: Array) -> Array:
    """``a^-1 b`` for one system ``a`` (n, n), ``b`` (n,) (LU, as ``numpy.linalg.solve``)."""
    if _GESV is None:
        return np.linalg.solve(a, b)
    return np.asarray(_GESV(a, b))


def _solve_stack(a: Array, b: Array) -> Array:
    """``a^-1 b`` for a stack of systems ``a`` (L, n, n), ``b`` (L, n)."""
    if _GESV is None:
        return np.linalg.solve(a, b[..., None])[..., 0]
    return np.asarray(_GESV(a, b))


def _svd_values(a: Array) -> Array:
    """Singular values of ``a`` (m, n), descending (as ``numpy.linalg.svd``)."""
    if _SVD is None or getattr(_SVD, "signature", "") != "(m,n)->(p)":
        return np.asarray(np.linalg.svd(a, compute_uv=False))
    return np.asarray(_SVD(a))


# ---------------------------------------------------------------------------------------
# Problem setup
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Problem:
    kernel: PoseKernel
    lo: Array  # (dof,) limits, -inf/inf allowed
    hi: Array
    slo: Array  # (dof,) sampling box (finite)
    shi: Array
    free: Array  # (n_free,) indices of the joints the solver moves
    q_fixed: Array  # (dof,) values of the fixed joints (others ignored)
    mode: str
    reach: float
    base: Array

    @property
    def all_free(self) -> bool:
        """Every joint free (no ``fixed``): free values are the joint values."""
        return self.free.shape[0] == self.q_fixed.shape[0]


def _sampling_box(robot: Robot) -> tuple[Array, Array]:
    """Finite box ``(slo, shi)`` that random starts are drawn from: the limits, cut to one
    turn (nearest 0) for rotary joints with more range than 2 pi; +-pi rad / +-1 m where a
    joint is unlimited."""
    lo = robot.limits[:, 0].copy()
    hi = robot.limits[:, 1].copy()
    span = np.where(robot.is_rotary, 2.0 * np.pi, 2.0)
    lo = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi - span, -0.5 * span))
    hi = np.where(np.isfinite(hi), hi, lo + span)
    wide = robot.is_rotary & (hi - lo > span)
    c = np.clip(0.0, lo + 0.5 * span, hi - 0.5 * span)
    return np.where(wide, c - 0.5 * span, lo), np.where(wide, c + 0.5 * span, hi)


_PROBLEMS: weakref.WeakKeyDictionary[Chain, dict[tuple[Any, ...], _Problem]] = (
    weakref.WeakKeyDictionary())


def _problem(robot: Robot, mode: str, fixed: Mapping[str | int, float] | None) -> _Problem:
    key = (mode, tuple(sorted((str(k), float(v)) for k, v in (fixed or {}).items())))
    per = _PROBLEMS.setdefault(robot.chain, {})
    prob = per.get(key)
    if prob is None:
        prob = per[key] = _make_problem(robot, mode, fixed)
    return prob


def _make_problem(robot: Robot, mode: str, fixed: Mapping[str | int, float] | None
                  ) -> _Problem:
    slo, shi = _sampling_box(robot)
    q_fixed = np.zeros(robot.dof)
    free = np.ones(robot.dof, dtype=bool)
    for key, value in (fixed or {}).items():
        if isinstance(key, str):
            if key not in robot.joint_names:
                raise ValueError(f"unknown joint {key!r} in `fixed`; joints: "
                                 f"{list(robot.joint_names)}")
            idx = robot.joint_names.index(key)
        else:
            idx = int(key)
            if not 0 <= idx < robot.dof:
                raise ValueError(f"joint index {idx} in `fixed` outside 0..{robot.dof - 1}")
        free[idx] = False
        q_fixed[idx] = float(value)
    return _Problem(pose_kernel(robot.chain), robot.limits[:, 0], robot.limits[:, 1], slo, shi,
                    np.flatnonzero(free), q_fixed, mode, robot.reach, robot.chain.base)


# ---------------------------------------------------------------------------------------
# Seed library: poses of uniformly sampled configurations, for nearest-pose starts.
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Library:
    q: Array  # (K, dof)
    feat: Array  # (K, 12) pose features
    sq: Array  # (K,) squared feature norms
    scale: float
    aug_t: Array  # (13, K): rows feat^T and -sq/2, so argmax(f_t . aug) is the nearest pose


_LIBRARIES: weakref.WeakKeyDictionary[Chain, dict[tuple[Any, ...], _Library]] = (
    weakref.WeakKeyDictionary())

#: Targets per block of the nearest-seed search: (block, K) distances stay cache-sized.
_NEAREST_BLOCK = 16


def _features(p: Array, r: Array, scale: float) -> Array:
    return np.concatenate([p, scale * r.reshape(-1, 9)], axis=1)


def _library(robot: Robot, size: int) -> _Library:
    key = (size,)
    per_chain = _LIBRARIES.setdefault(robot.chain, {})
    lib = per_chain.get(key)
    if lib is None:
        slo, shi = _sampling_box(robot)
        inset = LIBRARY_INSET * (shi - slo)
        rng = np.random.default_rng(20251214)
        q = rng.uniform(slo + inset, shi - inset, size=(size, robot.dof))
        p, r, _ = pose_kernel(robot.chain).pose_jacobian(q, jac=False)
        scale = max(0.25 * robot.extent, 1e-3) / np.sqrt(2.0)
        feat = _features(p, r, scale)
        sq = np.sum(feat * feat, axis=1)
        aug_t = np.ascontiguousarray(np.concatenate([feat, -0.5 * sq[:, None]], axis=1).T)
        lib = _Library(q, feat, sq, scale, aug_t)
        per_chain[key] = lib
    return lib


def _nearest_seeds(lib: _Library, targets: Array, k: int) -> Array:
    """Indices ``(N, k)`` of the library configurations whose poses are nearest each target
    (``targets`` (N, 4, 4)), nearest first. |f - f_t|^2 = |f_t|^2 - 2 (f_t . f - |f|^2 / 2):
    one matrix product per block of targets, then an argmax (argpartition for k > 1)."""
    ft = _features(targets[:, :3, 3], targets[:, :3, :3], lib.scale)
    fa = np.concatenate([ft, np.ones((ft.shape[0], 1))], axis=1)
    size = lib.q.shape[0]
    k = min(k, size)
    out = np.empty((ft.shape[0], k), dtype=np.intp)
    for lo in range(0, ft.shape[0], _NEAREST_BLOCK):
        s = fa[lo:lo + _NEAREST_BLOCK] @ lib.aug_t  # (block, K): larger is nearer
        if k == 1:
            out[lo:lo + _NEAREST_BLOCK, 0] = np.argmax(s, axis=1)
            continue
        part = np.argpartition(s, size - k, axis=1)[:, size - k:] if k < size else \
            np.tile(np.arange(size), (s.shape[0], 1))
        order = np.argsort(-np.take_along_axis(s, part, axis=1), axis=1, kind="stable")
        out[lo:lo + _NEAREST_BLOCK] = np.take_along_axis(part, order, axis=1)
    return out


# ---------------------------------------------------------------------------------------
# Residuals
# ---------------------------------------------------------------------------------------


def _residual(prob: _Problem, q: Array, tp: Array, tr: Array,
              jac: bool = True) -> tuple[Array, Array | None, Array, Array]:
    """Error ``e`` (L, m), Jacobian (L, m, n_free), position and orientation errors (L,)."""
    p, r, j6 = prob.kernel.pose_jacobian(q, jac)
    ep = tp - p
    perr = np.sqrt(np.einsum("ij,ij->i", ep, ep))
    jf = j6 if j6 is None or prob.all_free else j6[:, :, prob.free]
    if prob.mode == "pose":
        rerr_m = tr @ np.swapaxes(r, 1, 2)  # world-frame rotation error R* R^T
        w, aerr = log_rotation_angle(rerr_m)
        return np.concatenate([ep, w], axis=1), jf, perr, aerr
    if prob.mode == "position":
        return ep, None if jf is None else jf[:, :3], perr, np.zeros_like(perr)
    # position+yaw: angle between the TCP x axes projected on the CCR xy plane.
    a = r[:, :2, 0]
    b = tr[:, :2, 0]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    yaw = np.arctan2(cross, np.sum(a * b, axis=1))
    e = np.concatenate([ep, yaw[:, None]], axis=1)
    if jf is None:
        return e, None, perr, np.abs(yaw)
    x = r[:, :, 0]
    rho2 = np.maximum(x[:, 0] ** 2 + x[:, 1] ** 2, 1e-12)
    g = np.stack([-x[:, 0] * x[:, 2], -x[:, 1] * x[:, 2], rho2], axis=1) / rho2[:, None]
    jy = np.einsum("li,lij->lj", g, jf[:, 3:])
    return e, np.concatenate([jf[:, :3], jy[:, None, :]], axis=1), perr, np.abs(yaw)


# ---------------------------------------------------------------------------------------
# The batched solver
# ---------------------------------------------------------------------------------------


@dataclass
class _Lanes:
    tid: Array  # (L,) target index (intp)
    x: Array  # (L, n_free) free joint values
    ref: Array  # (L, n_free) null-space reference
    e: Array  # (L, m)
    jac: Array  # (L, m, n_free)
    f: Array  # (L,) cost 0.5 |e|^2 (inf: fresh lane, not yet evaluated)
    lam: Array
    it: Array  # iterations in this attempt
    fref: Array  # cost at the start of the current stall window

    def take(self, keep: Array) -> _Lanes:
        return _Lanes(self.tid[keep], self.x[keep], self.ref[keep], self.e[keep],
                      self.jac[keep], self.f[keep], self.lam[keep], self.it[keep],
                      self.fref[keep])

    @staticmethod
    def cat(a: _Lanes, b: _Lanes) -> _Lanes:
        return _Lanes(*(np.concatenate([getattr(a, k), getattr(b, k)])
                        for k in ("tid", "x", "ref", "e", "jac", "f", "lam", "it", "fref")))


def _full_q(prob: _Problem, x: Array) -> Array:
    """Joint values ``(L, dof)`` of free values ``x`` (L, n_free)."""
    if prob.all_free:
        return x
    q = np.broadcast_to(prob.q_fixed, (x.shape[0], prob.q_fixed.shape[0])).copy()
    q[:, prob.free] = x
    return q


def _step(prob: _Problem, ln: _Lanes, gain: float, max_step: float | None) -> Array:
    """Box-constrained damped step ``dx`` (L, n_free) for non-fresh lanes."""
    lo = prob.lo[prob.free]
    hi = prob.hi[prob.free]
    jac, e, x = ln.jac, ln.e, ln.x
    n = x.shape[1]
    jt = np.swapaxes(jac, 1, 2)
    eye = np.eye(n)
    h = jt @ jac
    diag = np.arange(n)
    h[:, diag, diag] += ln.lam[:, None]
    g = (jt @ e[:, :, None])[..., 0]
    dx = _solve_stack(h, g)
    m = jac.shape[1]
    if gain > 0.0 and n > m:
        # Null-space pull towards ref: (I - J^+ J) k (ref - x), J^+ = J^T (J J^T + mu I)^-1,
        # only while the error is above 1e-6 so the last steps converge quadratically.
        v = gain * (ln.ref - x) * (ln.f > 0.5e-12)[:, None]
        jj = jac @ jt + 1e-12 * np.eye(m)
        jv = (jac @ v[:, :, None])
        dx += v - (jt @ np.linalg.solve(jj, jv))[..., 0]
    if max_step is not None:
        big = np.max(np.abs(dx), axis=1)
        dx *= np.minimum(1.0, max_step / np.maximum(big, 1e-300))[:, None]
    xn = x + dx
    viol = (xn < lo) | (xn > hi)
    rows = np.flatnonzero(np.any(viol, axis=1))
    if rows.size:
        # Active set: clamp the violators to their bound, freeze them, re-solve the rest:
        # the rows and columns of the others of the same normal matrix, with the
        # residual the clamped moves leave (J^T J fix; fix is 0 on the free joints).
        vr = viol[rows]
        xr = x[rows]
        fix = np.where(vr, np.clip(xn[rows], lo, hi) - xr, 0.0)
        hs = h[rows]
        hr = np.where((~vr)[:, :, None] & (~vr)[:, None, :], hs, eye)
        rhs = np.where(vr, 0.0, g[rows] - (hs @ fix[:, :, None])[..., 0])
        dr = _solve_stack(hr, rhs)
        dx[rows] = np.where(vr, fix, dr)
        xn[rows] = xr + dx[rows]
    return np.clip(xn, lo, hi) - x


def _splitmix(z: Array) -> Array:
    """SplitMix64 finaliser of ``uint64`` values (a bijective hash, wraps modulo 2^64)."""
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _uniforms(seed: int, key: Array, attempt: Array, n: int) -> Array:
    """Deterministic uniforms ``(R, n)`` in [0, 1), a function of ``(seed, key, attempt,
    column)`` only (a counter-based generator: the same values for a target alone or in
    any batch, no generator object per start). ``key`` (R,) uint64, ``attempt`` (R,)."""
    z = _splitmix(np.full(key.shape, seed % 2**64, dtype=np.uint64)) ^ key
    z = _splitmix(_splitmix(z) ^ attempt.astype(np.uint64))
    bits = _splitmix(z[:, None] + np.arange(n, dtype=np.uint64)[None, :])
    return (bits >> np.uint64(11)).astype(np.float64) * 2.0 ** -53


class _Seeds:
    """Start configurations (free joints) per ``(target, attempt)``, the same for a target
    alone or inside any batch: attempt 0 is ``q0`` (clipped into the box) when given; else
    attempts ``0 .. n_lib-1`` are the nearest library poses (the nearest found for every
    target at once, the next ones only for targets that need them); later attempts come
    from a generator keyed by ``(seed, target, attempt)``: odd ones hop from the best point
    so far (``around``), even ones are uniform in the sampling box."""

    def __init__(self, prob: _Problem, targets: Array, q0a: Array | None,
                 lib_robot: Robot | None, library: int, restarts: int, seed: int) -> None:
        self.prob = prob
        self.targets = targets
        self.q0a = q0a
        self.seed = seed
        self.lo, self.hi = prob.lo[prob.free], prob.hi[prob.free]
        self.slo, self.shi = prob.slo[prob.free], prob.shi[prob.free]
        self.hop = HOP * (self.shi - self.slo)
        self.keys: dict[int, int] = {}
        self.n_lib = 0 if lib_robot is None else max(1, min(library, restarts + 1,
                                                             LIBRARY_STARTS))
        self.lib: _Library | None = None
        self.lib_idx: Array | None = None
        if lib_robot is not None:
            self.lib = _library(lib_robot, library)
            self.lib_idx = np.full((targets.shape[0], self.n_lib), -1, dtype=np.intp)
            self.lib_idx[:, 0] = _nearest_seeds(self.lib, targets, 1)[:, 0]

    def first(self, t: int) -> Array:
        """Attempt 0 of target ``t`` ``(n_free,)`` (the common case, without the general
        bookkeeping of :meth:`starts`)."""
        if self.q0a is not None:
            return np.minimum(np.maximum(self.q0a[t][self.prob.free], self.lo), self.hi)
        if self.lib is not None and self.lib_idx is not None:
            return self.lib.q[self.lib_idx[t, 0]][self.prob.free]
        return self.starts(np.array([t]), np.array([0]))[0]

    def starts(self, tids: Array, attempt: Array, around: Array | None = None) -> Array:
        """Starts ``(L, n_free)`` of targets ``tids`` (L,) at attempts ``attempt`` (L,);
        ``around`` (L, n_free): each target's best point so far (NaN rows: none yet)."""
        nf = self.prob.free.shape[0]
        x = np.empty((tids.shape[0], nf))
        rand = np.ones(tids.shape[0], dtype=bool)
        if self.q0a is not None:
            first = attempt == 0
            x[first] = np.clip(self.q0a[tids[first]][:, self.prob.free], self.lo, self.hi)
            rand &= ~first
        elif self.lib_idx is not None and self.lib is not None:
            from_lib = attempt < self.n_lib
            if np.any(from_lib):
                tl, al = tids[from_lib], attempt[from_lib]
                k = self.lib_idx[tl, al]
                if np.any(k < 0):
                    miss = np.unique(tl[k < 0])
                    self.lib_idx[miss] = _nearest_seeds(self.lib, self.targets[miss], self.n_lib)
                    k = self.lib_idx[tl, al]
                x[from_lib] = self.lib.q[k][:, self.prob.free]
            rand &= ~from_lib
        ri = np.flatnonzero(rand)
        if ri.size:
            for t in set(tids[ri].tolist()) - self.keys.keys():
                self.keys[t] = zlib.crc32(self.targets[t].tobytes())
            key = np.array([self.keys[t] for t in tids[ri].tolist()], dtype=np.uint64)
            a = attempt[ri]
            u = _uniforms(self.seed, key, a, 2 * nf)  # (R, 2 nf) in [0, 1)
            hop = a % 2 == 1
            if around is not None:
                hop &= np.all(np.isfinite(around[ri]), axis=1)
            else:
                hop[:] = False
            # Box-Muller normals for the hops, uniform in the sampling box otherwise.
            normal = np.sqrt(-2.0 * np.log1p(-u[:, :nf])) * np.cos(2.0 * np.pi * u[:, nf:])
            base = around[ri] if around is not None else np.zeros((ri.size, nf))
            x[ri] = np.where(hop[:, None],
                             np.clip(np.where(hop[:, None], base, 0.0) + normal * self.hop,
                                     self.lo, self.hi),
                             self.slo + u[:, :nf] * (self.shi - self.slo))
        return x


def solve_batch(
    robot: Robot,
    targets: Array,
    q0: Array | None = None,
    *,
    mode: str = "pose",
    position_tol: float = DEFAULT_POSITION_TOL,
    orientation_tol: float = DEFAULT_ORIENTATION_TOL,
    max_iterations: int = MAX_ITERATIONS,
    restarts: int = RESTARTS,
    timeout: float | None = None,
    seed: int = 0,
    seeds: int | None = None,
    library: int = LIBRARY_SIZE,
    fixed: Mapping[str | int, float] | None = None,
    nullspace_gain: float = NULLSPACE_GAIN,
    max_step: float | None = None,
    continuity: bool = False,
    max_jump: float | None = None,
    burst: int = 4,
    scalar: bool = True,
    **_: Any,
) -> SolverOutput:
    """Solve ``N`` targets ``(N, 4, 4)`` together; ``q0`` ``(N, dof)``, ``(dof,)`` or None.

    Options (see docs/ik-general.md): ``max_iterations`` per attempt; ``restarts`` extra
    attempts per target; ``timeout`` wall-clock budget in s for the whole call; ``seed`` of
    the random restarts (deterministic); ``seeds`` parallel start lanes per target for the
    first attempt; ``library`` size of the nearest-pose seed library (0: off); ``fixed``
    ``{joint name or index: value}`` joints held at a value; ``nullspace_gain`` pull of the
    redundant joints towards ``q0`` (or the start); ``max_step`` largest joint change per
    iteration (rad or m); ``continuity`` warm-start mode for paths: start from ``q0`` only,
    no restarts, ``max_step`` 0.2 and ``max_jump`` 0.5 unless given; ``max_jump`` refuse
    solutions farther than this from ``q0`` (infinity norm); ``burst`` lanes started at
    once per restart; ``scalar`` one target on Python floats (False: the numpy path).
    """
    t0 = time.perf_counter()
    targets = np.asarray(targets, dtype=float)
    n_t = targets.shape[0]
    dof = robot.dof
    prob = _problem(robot, mode, fixed)
    nf = prob.free.shape[0]
    if continuity:
        if q0 is None:
            raise ValueError("`continuity=True` needs `q0` (the previous path point)")
        restarts = 0
        max_step = 0.2 if max_step is None else max_step
        max_jump = 0.5 if max_jump is None else max_jump
    if timeout is None:
        timeout = TIMEOUT_SINGLE + TIMEOUT_PER_TARGET * n_t
    deadline = t0 + timeout
    q0a = None if q0 is None else np.broadcast_to(np.asarray(q0, float), (n_t, dof))
    first = 1 if seeds is None else seeds
    first = max(1, min(first, restarts + 1))
    rtol = orientation_tol if mode != "position" else np.inf
    if n_t == 1 and scalar and first == 1:
        one = _solve_one_scalar(robot, prob, targets[0], None if q0a is None else q0a[0],
                                library, restarts, seed, burst, max_iterations,
                                nullspace_gain, max_step, max_jump, position_tol, rtol,
                                t0, timeout)
        if one is not None:
            return one
    tp = targets[:, :3, 3]
    tr = targets[:, :3, :3]
    m_rows = {"pose": 6, "position": 3, "position+yaw": 4}[mode]
    lo_f, hi_f = prob.lo[prob.free], prob.hi[prob.free]

    # Results per target.
    q_out = np.empty((n_t, dof))
    done = np.zeros(n_t, dtype=bool)
    best_f = np.full(n_t, np.inf)
    best_x = np.empty((n_t, nf))
    best_err = np.full((n_t, 2), np.inf)
    iters = np.zeros(n_t, dtype=np.int64)
    used = np.zeros(n_t, dtype=np.int64)  # attempts started
    reasons: list[str] = ["" for _ in range(n_t)]

    # Unreachable by the reach bound: fail now.
    dist = np.linalg.norm(tp - prob.base, axis=1)
    far = dist > prob.reach + max(position_tol, 1e-9)
    for i in np.flatnonzero(far):
        reasons[i] = (f"target out of reach: {dist[i]:.6g} m from A, the arm reaches at most "
                      f"{prob.reach:.6g} m")
    seeder = _Seeds(prob, targets, q0a, robot if q0a is None and library > 0 else None,
                    library, restarts, seed)
    seed_x = seeder.starts

    def new_lanes(tids: Array, attempt: Array) -> _Lanes:
        around = np.where(np.isfinite(best_f[tids])[:, None], best_x[tids], np.nan)
        x = seed_x(tids, attempt, around)
        ref = x if q0a is None else np.clip(q0a[tids][:, prob.free], lo_f, hi_f)
        ln = len(tids)
        return _Lanes(tids, x, ref.copy(), np.zeros((ln, m_rows)), np.zeros((ln, m_rows, nf)),
                      np.full(ln, np.inf), np.full(ln, LAMBDA0), np.zeros(ln, dtype=np.int64),
                      np.full(ln, np.inf))

    ptol = position_tol
    timed_out = False
    start = np.flatnonzero(~far)
    lanes = None
    if start.size:
        tids = np.repeat(start, first)
        att = np.tile(np.arange(first), start.size)
        used[start] = first
        lanes = new_lanes(tids, att)

    round_start = np.zeros(n_t, dtype=np.int64)  # loop at which each target's round began
    loop = 0
    while lanes is not None and lanes.tid.size:
        if time.perf_counter() > deadline:
            timed_out = True
            break
        fresh = ~np.isfinite(lanes.f)
        dx = np.zeros_like(lanes.x)
        old = np.flatnonzero(~fresh)
        if old.size:
            dx[old] = _step(prob, lanes if old.size == fresh.size else lanes.take(old),
                            nullspace_gain, max_step)
        xn = lanes.x + dx
        e, jac, perr, aerr = _residual(prob, _full_q(prob, xn), tp[lanes.tid], tr[lanes.tid])
        assert jac is not None
        fn = 0.5 * np.sum(e * e, axis=1)
        # Converged: within half the tolerances (a margin for another FK's rounding); a
        # lane that stops within the tolerances themselves counts too (score -0.5).
        loose = (perr <= ptol) & (aerr <= rtol)
        conv = loose & (perr <= 0.5 * ptol) & (aerr <= 0.5 * rtol)
        accept = (fn < lanes.f) | loose | fresh
        acc = np.flatnonzero(accept)
        lanes.x[acc] = xn[acc]
        lanes.e[acc] = e[acc]
        lanes.jac[acc] = jac[acc]
        lanes.f[acc] = fn[acc]
        lanes.lam = np.where(accept, np.maximum(lanes.lam * 0.1, LAMBDA_MIN), lanes.lam * 10.0)
        lanes.lam[fresh] = LAMBDA0
        lanes.it += ~fresh
        np.add.at(iters, lanes.tid, (~fresh).astype(np.int64))
        # Track each target's best lane (the lowest cost; converged lanes win).
        score = np.where(conv, -1.0, np.where(loose, -0.5, fn))
        cand = np.flatnonzero(accept & (score < best_f[lanes.tid]))
        if cand.size:
            order = cand[np.lexsort((score[cand], lanes.tid[cand]))]
            ct = lanes.tid[order]
            firsts = order[np.r_[True, ct[1:] != ct[:-1]]]
            t_ = lanes.tid[firsts]
            best_f[t_] = score[firsts]
            best_x[t_] = xn[firsts]
            best_err[t_, 0] = perr[firsts]
            best_err[t_, 1] = aerr[firsts]
            done[t_[conv[firsts]]] = True
        window = (lanes.it > 0) & (lanes.it % STALL_WINDOW == 0)
        # Patience near a solution (|e| < ~1.4e-3): near-singular targets converge slowly.
        stalled = window & (lanes.f > STALL_FACTOR * lanes.fref) & (
            (lanes.f > STALL_NEAR) | (lanes.f > NEAR_STALL_FACTOR * lanes.fref))
        lanes.fref = np.where(window | fresh, lanes.f, lanes.fref)
        # Near a solution a lane gets NEAR_PATIENCE x the iterations (near-singular targets
        # converge linearly, not quadratically).
        limit = np.where(lanes.f < STALL_NEAR, NEAR_PATIENCE * max_iterations, max_iterations)
        stuck = (lanes.lam > LAMBDA_MAX) | (lanes.it >= limit) | stalled
        keep = ~done[lanes.tid] & ~stuck
        dead_t = np.unique(lanes.tid[~keep & ~done[lanes.tid]])
        lanes = lanes.take(np.flatnonzero(keep))
        if dead_t.size:
            ended = dead_t[best_f[dead_t] <= -0.5]  # within tolerance, not better: done
            done[ended] = True
        # A restart round for each target whose lanes all died, and for each target whose
        # current round has run ROUND_LOOPS loops unconverged (its lanes keep running): a
        # lane creeping along a limit does not hold up the next starts.
        alive = np.zeros(n_t, dtype=bool)
        alive[lanes.tid] = True
        need = np.flatnonzero(~done & ~far & (used < restarts + 1)
                              & (~alive | (loop - round_start >= ROUND_LOOPS)))
        if need.size:
            # A round starts `burst` lanes at once, then as many as were tried before
            # (doubling, up to MAX_BURST; bounded by the attempts left).
            nb = np.minimum(np.clip(used[need], burst, MAX_BURST), restarts + 1 - used[need])
            nt_ = np.repeat(need, nb)
            offs = np.arange(nt_.size) - np.repeat(np.cumsum(nb) - nb, nb)
            att = np.repeat(used[need], nb) + offs
            used[need] += nb
            round_start[need] = loop
            lanes = _Lanes.cat(lanes, new_lanes(nt_, att))
        loop += 1

    # Assemble.
    near = ~far
    q_out[near] = _full_q(prob, best_x[near])
    for ti in np.flatnonzero(far | ~done).tolist():
        t = int(ti)
        if far[t]:
            base_q = q0a[t] if q0a is not None else robot.zero()
            q_out[t] = np.clip(base_q, np.where(np.isfinite(prob.lo), prob.lo, -1e300),
                               np.where(np.isfinite(prob.hi), prob.hi, 1e300))
        elif timed_out and np.isfinite(best_f[t]):
            reasons[t] = (f"time budget of {timeout:g} s exhausted after {used[t]} attempt(s); "
                          f"best residual {best_err[t, 0]:.3g} m / {best_err[t, 1]:.3g} rad")
        elif timed_out:
            reasons[t] = f"time budget of {timeout:g} s exhausted before this target was tried"
            q_out[t] = _full_q(prob, seed_x(np.array([t]), np.array([0])))[0]
        else:
            reasons[t] = (f"no solution (within the joint limits) found in {used[t]} attempt(s) "
                          f"of <= {max_iterations} iterations; best residual "
                          f"{best_err[t, 0]:.3g} m / {best_err[t, 1]:.3g} rad")
    for ti in np.flatnonzero(done).tolist():
        reasons[int(ti)] = "converged"
    info: dict[str, Any] = {"attempts": used.copy(), "time": time.perf_counter() - t0}
    if max_jump is not None and q0a is not None:
        jump = np.max(np.abs(q_out - q0a), axis=1)
        for tj in np.flatnonzero(done & (jump > max_jump)):
            t = int(tj)
            reasons[t] = (f"joint jump {jump[t]:.3g} > max_jump {max_jump:g} from q0: "
                          "refusing to change branch")
            q_out[t] = q0a[t]
        info["jump"] = jump
    sig = singular_values(robot, q_out)
    info["sigma_min"] = sig[:, -1] if sig.shape[1] else np.zeros(n_t)
    info["near_singular"] = info["sigma_min"] < SINGULAR_SIGMA
    for ti in np.flatnonzero(info["near_singular"] & ~done & ~far).tolist():
        reasons[int(ti)] += (f"; near a singular pose (smallest singular value of J "
                             f"{info['sigma_min'][ti]:.2g})")
    return SolverOutput(q=q_out, iterations=iters, reason=reasons, info=info)


def _solve_one_scalar(robot: Robot, prob: _Problem, target: Array, q0: Array | None,
                      library: int, restarts: int, seed: int, burst: int,
                      max_iterations: int, gain: float, max_step: float | None,
                      max_jump: float | None, ptol: float, rtol: float, t0: float,
                      timeout: float) -> SolverOutput | None:
    """:func:`solve_batch` of one target ``(4, 4)`` on Python floats (:func:`_solve_scalar`)
    with the batch's bookkeeping cut to one target (its numpy calls on arrays of one cost
    more than the solve). Same results and reasons; None for a target beyond the reach
    bound (the batch path reports it)."""
    px, py, pz = target[:3, 3].tolist()
    bx, by, bz = prob.base.tolist()
    if math.sqrt((px - bx) ** 2 + (py - by) ** 2 + (pz - bz) ** 2) > \
            prob.reach + max(ptol, 1e-9):
        return None
    q0a = None if q0 is None else q0[None]
    seeder = _Seeds(prob, target[None], q0a, robot if q0 is None and library > 0 else None,
                    library, restarts, seed)
    sk = _scalar_kernel(robot.chain)
    ok, x, score, (pe, ae), iters, used, timed_out, sig = _solve_scalar(
        prob, sk, target, seeder, None if q0 is None else seeder.first(0), restarts, burst,
        max_iterations, gain, max_step, ptol, rtol, t0 + timeout)
    if not math.isfinite(score):  # timed out before the first start was evaluated
        x = seeder.first(0)
    q = prob.q_fixed.copy()
    q[prob.free] = x
    if ok:
        reason = "converged"
    elif timed_out and math.isfinite(score):
        reason = (f"time budget of {timeout:g} s exhausted after {used} attempt(s); "
                  f"best residual {pe:.3g} m / {ae:.3g} rad")
    elif timed_out:
        reason = f"time budget of {timeout:g} s exhausted before this target was tried"
    else:
        reason = (f"no solution (within the joint limits) found in {used} attempt(s) "
                  f"of <= {max_iterations} iterations; best residual "
                  f"{pe:.3g} m / {ae:.3g} rad")
    info: dict[str, Any] = {"attempts": np.array([used]), "time": time.perf_counter() - t0}
    if max_jump is not None and q0 is not None:
        jump = float(np.max(np.abs(q - q0)))
        if ok and jump > max_jump:
            reason = (f"joint jump {jump:.3g} > max_jump {max_jump:g} from q0: "
                      "refusing to change branch")
            q = np.array(q0, dtype=float)
        info["jump"] = np.array([jump])
    smin = float(sig[-1]) if sig.shape[0] else 0.0
    info["sigma_min"] = np.array([smin])
    info["near_singular"] = info["sigma_min"] < SINGULAR_SIGMA
    if smin < SINGULAR_SIGMA and not ok:
        reason += f"; near a singular pose (smallest singular value of J {smin:.2g})"
    return SolverOutput(q=q[None], iterations=np.array([iters], dtype=np.int64),
                        reason=[reason], info=info)


@per_chain
def _scalar_kernel(chain: Chain) -> ScalarKernel:
    return ScalarKernel.from_kernel(pose_kernel(chain))


def _scalar_residual(prob: _Problem, sk: ScalarKernel, x: Array, tp: list[float],
                     tr: list[list[float]]) -> tuple[Array, Array, float, float]:
    """Error (m,), Jacobian (m, n_free), position (m) and orientation (rad) errors."""
    return _scalar_eval(prob, sk, x, tp, tr)[:4]


def _scalar_eval(prob: _Problem, sk: ScalarKernel, x: Array, tp: list[float],
                 tr: list[list[float]]) -> tuple[Array, Array, float, float, float]:
    """:func:`_scalar_residual` and the cost ``0.5 |e|^2``, in Python floats up to the
    arrays returned."""
    if prob.all_free:  # q is x
        p, r, cols = sk.pose_jacobian(x.tolist())
        jac = np.array(cols).T
    else:
        q = prob.q_fixed.copy()
        q[prob.free] = x
        p, r, cols = sk.pose_jacobian(q.tolist())
        jac = np.array(cols).T[:, prob.free]
    ex, ey, ez = tp[0] - p[0], tp[1] - p[1], tp[2] - p[2]
    pp = ex * ex + ey * ey + ez * ez
    perr = math.sqrt(pp)
    if prob.mode == "position":
        return np.array([ex, ey, ez]), jac[:3], perr, 0.0, 0.5 * pp
    if prob.mode == "position+yaw":
        ax, ay, bx, by = r[0][0], r[1][0], tr[0][0], tr[1][0]
        yaw = math.atan2(ax * by - ay * bx, ax * bx + ay * by)
        xx, xy, xz = r[0][0], r[1][0], r[2][0]
        rho2 = max(xx * xx + xy * xy, 1e-12)
        g = np.array([-xx * xz, -xy * xz, rho2]) / rho2
        return (np.array([ex, ey, ez, yaw]), np.vstack([jac[:3], g @ jac[3:]]), perr,
                abs(yaw), 0.5 * (pp + yaw * yaw))
    # E = R* R^T (world-frame error rotation): E_ij = (row i of R*) . (row j of R)
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = tr
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r
    vx = (c0 * r10 + c1 * r11 + c2 * r12) - (b0 * r20 + b1 * r21 + b2 * r22)  # E21 - E12
    vy = (a0 * r20 + a1 * r21 + a2 * r22) - (c0 * r00 + c1 * r01 + c2 * r02)  # E02 - E20
    vz = (b0 * r00 + b1 * r01 + b2 * r02) - (a0 * r10 + a1 * r11 + a2 * r12)  # E10 - E01
    s2 = math.sqrt(vx * vx + vy * vy + vz * vz)
    c = 0.5 * ((a0 * r00 + a1 * r01 + a2 * r02) + (b0 * r10 + b1 * r11 + b2 * r12)
               + (c0 * r20 + c1 * r21 + c2 * r22) - 1.0)
    ang = math.atan2(0.5 * s2, c)
    if c < 0.0 and s2 < 1e-5:  # near pi: the axis from the symmetric part
        m = [[ti[0] * rj[0] + ti[1] * rj[1] + ti[2] * rj[2] for rj in r] for ti in tr]
        w = log_rotation(np.array([m]))[0]
        e = np.array([ex, ey, ez, w[0], w[1], w[2]])
        return e, jac, perr, ang, 0.5 * float(e @ e)
    fac = ang / s2 if s2 > 1e-8 else 0.5 + ang * ang / 12.0
    wx, wy, wz = vx * fac, vy * fac, vz * fac
    return (np.array([ex, ey, ez, wx, wy, wz]), jac, perr, ang,
            0.5 * (pp + wx * wx + wy * wy + wz * wz))


#: What a scalar lane reports per loop: (accepted, score, x, (position m, orientation rad)
#: errors, Jacobian at x, ended). Scores as in solve_batch: -1 converged (within half the
#: tolerances), -0.5 within the tolerances, else the cost 0.5 |e|^2.
_LaneState = tuple[bool, float, Array, tuple[float, float], Array, bool]


def _scalar_lane(prob: _Problem, sk: ScalarKernel, x: Array, ref: Array, tp: list[float],
                 tr: list[list[float]], eye: Array, gain: float, max_step: float | None,
                 max_iterations: int, ptol: float, rtol: float
                 ) -> Iterator[_LaneState]:
    """One start of :func:`solve_batch`'s iteration on Python floats: the first state is the
    evaluation of the start ``x``, each later one an LM step (accepted or rejected) and its
    evaluation; the lane ends (last state ``ended``) on the batch's stall rules."""
    lo, hi = prob.lo[prob.free], prob.hi[prob.free]
    lo_l, hi_l = lo.tolist(), hi.tolist()
    e, jac, pe, ae, f = _scalar_eval(prob, sk, x, tp, tr)  # fresh: the start itself
    fn = f
    pn, an = pe, ae
    lam, it, fref = LAMBDA0, 0, f
    fresh = accept = True
    loose = pe <= ptol and ae <= rtol
    while True:
        if not fresh:
            xn = x + _scalar_step(jac, e, x, lam, lo, hi, eye, gain * (f > 0.5e-12), ref,
                                  max_step, lo_l, hi_l)
            en, jn, pn, an, fn = _scalar_eval(prob, sk, xn, tp, tr)
            loose = pn <= ptol and an <= rtol
            accept = fn < f or loose
            if accept:
                x, e, jac, f, pe, ae = xn, en, jn, fn, pn, an
                lam = max(lam * 0.1, LAMBDA_MIN)
            else:
                lam *= 10.0
            it += 1
        window = it > 0 and it % STALL_WINDOW == 0
        stalled = window and f > STALL_FACTOR * fref and (
            f > STALL_NEAR or f > NEAR_STALL_FACTOR * fref)
        if window or fresh:
            fref = f
        limit = NEAR_PATIENCE * max_iterations if f < STALL_NEAR else max_iterations
        score = (-1.0 if pn <= 0.5 * ptol and an <= 0.5 * rtol else -0.5) if loose else fn
        ended = lam > LAMBDA_MAX or it >= limit or stalled
        yield accept, score, x, (pe, ae), jac, ended
        if ended:
            return
        fresh = False


def _solve_scalar(prob: _Problem, sk: ScalarKernel, target: Array, seeder: _Seeds,
                  ref0: Array | None, restarts: int,
                  burst: int, max_iterations: int, gain: float, max_step: float | None,
                  ptol: float, rtol: float, deadline: float
                  ) -> tuple[bool, Array, float, tuple[float, float], int, int, bool, Array]:
    """One target: :func:`solve_batch`'s loop for one target (its lanes advance in the same
    order, restart rounds start at the same loops), on Python floats. Returns
    ``(converged, x, score, (position m, orientation rad) errors, iterations, attempts,
    timed out, singular values of J at x)``."""
    tp = target[:3, 3].tolist()
    tr = target[:3, :3].tolist()
    eye = np.eye(prob.free.shape[0])

    def lane(x: Array) -> Iterator[_LaneState]:
        return _scalar_lane(prob, sk, x, x.copy() if ref0 is None else ref0, tp, tr, eye,
                            gain, max_step, max_iterations, ptol, rtol)

    # (score, x, errors, Jacobian at x): the best point so far
    best: tuple[float, Array, tuple[float, float], Array | None] = (
        math.inf, seeder.first(0), (math.inf, math.inf), None)
    lanes = [lane(seeder.first(0))]
    used, round_start, loop, total_it, fresh = 1, 0, 0, 0, 1
    while lanes:
        if time.perf_counter() > deadline:
            return (False, best[1], best[0], best[2], total_it, used, True,
                    _sigma(prob, sk, best[1], best[3]))
        alive = []
        died = False
        for ln in lanes:
            accept, score, x, errs, jac, ended = next(ln)
            if accept and score < best[0]:
                best = (score, x, errs, jac)
            if ended:
                died = True
            else:
                alive.append(ln)
        total_it += len(lanes) - fresh  # a fresh lane's first state is no iteration
        fresh = 0
        if best[0] == -1.0 or (died and best[0] <= -0.5):
            return (True, best[1], best[0], best[2], total_it, used, False,
                    _sigma(prob, sk, best[1], best[3]))
        lanes = alive
        if used < restarts + 1 and (not lanes or loop - round_start >= ROUND_LOOPS):
            nb = min(max(used, burst), MAX_BURST, restarts + 1 - used)
            around = None if not math.isfinite(best[0]) else np.tile(best[1], (nb, 1))
            starts = seeder.starts(np.zeros(nb, np.intp), np.arange(used, used + nb), around)
            lanes += [lane(x) for x in starts]
            used += nb
            fresh = nb
            round_start = loop
        loop += 1
    return (False, best[1], best[0], best[2], total_it, used, False,
            _sigma(prob, sk, best[1], best[3]))


def _scalar_step(jac: Array, e: Array, x: Array, lam: float, lo: Array, hi: Array,
                 eye: Array, gain: float, ref: Array, max_step: float | None,
                 lo_l: list[float], hi_l: list[float]) -> Array:
    """:func:`_step` of one lane (``jac`` (m, n), ``e`` (m,), ``x`` (n,)): the damped step,
    the null-space pull (``gain`` > 0 on a redundant arm), ``max_step`` and the active set,
    with as few numpy calls as the arithmetic allows (their overhead dominates at n <= 7)."""
    jt = jac.T
    h = jt @ jac + lam * eye
    g = jt @ e
    dx = _solve_small(h, g)
    m = jac.shape[0]
    if gain > 0.0 and x.shape[0] > m:
        v = gain * (ref - x)
        dx += v - jt @ _solve_small(jac @ jt + 1e-12 * np.eye(m), jac @ v)
    if max_step is not None:
        big = float(np.max(np.abs(dx)))
        if big > max_step:
            dx *= max_step / big
    xn = x + dx
    for v, a, b in zip(xn.tolist(), lo_l, hi_l):
        if v < a or v > b:
            break
    else:
        return dx  # inside the box: the projection would be the identity
    viol = (xn < lo) | (xn > hi)
    # Active set: clamp the violators to their bound, freeze them, re-solve the rest.
    fix = np.where(viol, np.minimum(np.maximum(xn, lo), hi) - x, 0.0)
    free = ~viol
    dr = _solve_small(np.where(np.outer(free, free), h, eye), np.where(viol, 0.0, g - h @ fix))
    return np.minimum(np.maximum(x + np.where(viol, fix, dr), lo), hi) - x


def _sigma(prob: _Problem, sk: ScalarKernel, x: Array, jac: Array | None = None) -> Array:
    """Singular values of the full TCP Jacobian at the free values ``x``; ``jac`` (m, n_free)
    is reused when it is already that Jacobian (every joint free, pose mode)."""
    if jac is None or prob.free.shape[0] != sk.dof or prob.mode != "pose":
        q = prob.q_fixed.copy()
        q[prob.free] = x
        _, _, cols = sk.pose_jacobian(q.tolist())
        jac = np.array(cols).T
    return _svd_values(jac)


def singular_values(robot: Robot, q: Array) -> Array:
    """Singular values ``(M, min(6, dof))`` of the TCP Jacobian at ``q`` (M, dof), descending.

    The smallest one measures the distance to a singular pose (stretched arm, aligned wrist);
    :func:`solve_batch` reports it in ``info["sigma_min"]``.
    """
    _, _, j = pose_kernel(robot.chain).pose_jacobian(np.asarray(q, float).reshape(-1, robot.dof))
    assert j is not None
    return np.asarray(np.linalg.svd(j, compute_uv=False))


def solve_one(robot: Robot, target: Array, q0: Array | None = None, **options: Any
              ) -> SolverOutput:
    """One target ``(4, 4)``: :func:`solve_batch` with ``N = 1``."""
    out = solve_batch(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                      **options)
    info = {k: (v[0] if isinstance(v, np.ndarray) and v.ndim else v)
            for k, v in out.info.items()}
    return SolverOutput(q=out.q[0], iterations=int(out.iterations[0]), reason=out.reason[0],
                        info=info)


# ---------------------------------------------------------------------------------------
# All solutions by multi-start (general chains) and by sampling the self-motion (7 axes)
# ---------------------------------------------------------------------------------------


def unique_solutions(q: Array, is_rotary: Array, tol: float = 1e-6) -> Array:
    """Indices of the distinct rows of ``q`` (M, dof): rows closer than ``tol`` (rad/m,
    rotary joints compared modulo 2 pi) are the same solution; the first one is kept."""
    keep: list[int] = []
    for i in range(q.shape[0]):
        d = q[keep] - q[i] if keep else np.empty((0, q.shape[1]))
        d = np.where(is_rotary, np.angle(np.exp(1j * d)), d)
        if not keep or np.min(np.max(np.abs(d), axis=1)) > tol:
            keep.append(i)
    return np.array(keep, dtype=np.intp)


def all_solutions(robot: Robot, target: Array, *, starts: int = 64, samples: int = 36,
                  free_joint: str | int | None = None, seed: int = 0,
                  **options: Any) -> list[SolverOutput]:
    """Every solution found from ``starts`` spread starts (general chains, not a proof of
    completeness). On a redundant arm (dof > 6 in pose mode) the self-motion is sampled:
    ``free_joint`` (default: the third joint) is held at ``samples`` values evenly spaced
    over its range (resolution ``range / samples``), each solved from ``starts // 8`` starts.
    Solutions are deduplicated (1e-6, modulo 2 pi) and labelled ``"numeric-k"``.
    """
    options.pop("q0", None)
    mode = options.get("mode", "pose")
    rng = np.random.default_rng(seed)
    slo, shi = _sampling_box(robot)
    m_rows = {"pose": 6, "position": 3, "position+yaw": 4}[mode]
    opts = dict(options, restarts=0, library=0)
    found: list[Array] = []
    if robot.dof > m_rows:
        j = 2 if free_joint is None else (robot.joint_names.index(free_joint)
                                          if isinstance(free_joint, str) else int(free_joint))
        vals = slo[j] + (np.arange(samples) + 0.5) * (shi[j] - slo[j]) / samples
        per = max(1, starts // 8)
        q0 = rng.uniform(slo, shi, size=(samples * per, robot.dof))
        q0[:, j] = np.repeat(vals, per)
        tg = np.broadcast_to(target, (q0.shape[0], 4, 4))
        # One batched solve per sample value would need per-lane fixed values; the joint is
        # instead held by a box of zero width around each value.
        for v in vals:
            sel = q0[:, j] == v
            out = solve_batch(robot, tg[sel], q0[sel], fixed={j: float(v)}, **opts)
            found.extend(out.q[[r == "converged" for r in out.reason]])
        label = f"self-motion {robot.joint_names[j]}"
    else:
        q0 = rng.uniform(slo, shi, size=(starts, robot.dof))
        out = solve_batch(robot, np.broadcast_to(target, (starts, 4, 4)), q0, **opts)
        found.extend(out.q[[r == "converged" for r in out.reason]])
        label = "numeric"
    if not found:
        return []
    qs = np.array(found)
    idx = unique_solutions(qs, robot.is_rotary)
    return [SolverOutput(q=qs[i], iterations=0, reason="converged",
                         info={"silhouette": f"{label}-{n}"}) for n, i in enumerate(idx)]


def _applies(robot: Robot) -> bool:
    return robot.dof >= 1


#: The options of ``numeric`` (docs/ik-general.md, "Options"); strategies that hand targets
#: to numeric (analytic, redundant, search) accept these too and pass them on.
OPTIONS: dict[str, Option] = {
    "max_iterations": Option("int", MAX_ITERATIONS, "LM iterations per attempt"),
    "restarts": Option("int", RESTARTS, "extra attempts per target"),
    "timeout": Option("float", None, f"wall-clock budget of the call (s); default "
                      f"{TIMEOUT_SINGLE} + {TIMEOUT_PER_TARGET} per target of a batch"),
    "seed": Option("int", 0, "seed of the random restarts (deterministic)"),
    "seeds": Option("int", None, "parallel start lanes per target for the first attempt"),
    "library": Option("int", LIBRARY_SIZE, "size of the nearest-pose seed library (0: off)"),
    "fixed": Option("joint_values", None, "{joint name or index: value} joints held (rad, "
                    "m)"),
    "nullspace_gain": Option("float", NULLSPACE_GAIN,
                             "pull of the redundant joints towards q0 (or the start)"),
    "max_step": Option("float", None, "largest joint change per iteration (rad or m)"),
    "continuity": Option("bool", False, "path warm start: from q0 only, no restarts, "
                         "max_step 0.2 and max_jump 0.5 unless given"),
    "max_jump": Option("float", None, "refuse solutions farther than this from q0 "
                       "(infinity norm, rad or m)"),
    "burst": Option("int", 4, "lanes started at once per restart"),
    "scalar": Option("bool", True, "one target on Python floats (False: the numpy path)"),
}
#: Further options of ``ik_all`` with ``numeric``.
ALL_OPTIONS: dict[str, Option] = {
    "starts": Option("int", 64, "spread starts (redundant arms: starts // 8 per sample)"),
    "samples": Option("int", 36, "redundant arms: held values of the free joint"),
    "free_joint": Option("joint", None, "redundant arms: the joint sampled (default the "
                         "third)"),
}


register(Strategy(
    name="numeric",
    solve=solve_one,
    applies=_applies,
    batch=solve_batch,
    priority=100,
    description="box-constrained Levenberg-Marquardt on the CCR pose error with the R3 "
                "Jacobian, seeded restarts; any serial chain",
    all_solutions=all_solutions,
    options=OPTIONS,
    all_options=ALL_OPTIONS,
))
