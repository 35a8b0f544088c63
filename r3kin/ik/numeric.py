"""General numerical IK: box-constrained Levenberg–Marquardt on the CCR pose error.

Works for any chain (rotary and telescope joints, 1 to n axes). The whole solve — the LM
iteration, the restarts, the seed library lookup and the counter-based random starts — runs
compiled in :mod:`r3kin.kernels.lm`, for one target or a batch (the same code: a batch is a
loop over targets, threaded for large batches, so a target's answer does not depend on the
batch it is in). This module builds the per-chain setup once (in the chain's workspace),
checks options, and turns the kernel's numbers into reasons. See ``docs/ik-general.md``.

Per lane (one start of one target) and iteration (``e``: the CCR error
``[p* - p; log(R* R^T)]``, ``J``: the R3 Jacobian in source joint values)::

    (J^T J + lam I) dq = J^T e               # damped step (minimal-norm on redundant arms)
    joints leaving their box: clamped, frozen, step re-solved for the others (active set)
    dq += N (k (q_ref - q))                  # redundant arms: null-space pull towards q_ref
    accept if the error decreased (lam / 10) else reject (lam * 10)

A lane stops when its FK-measured errors are within ``position_tol`` (m) and
``orientation_tol`` (rad), when it stalls (``lam`` too large) or after ``max_iterations``;
failed lanes are restarted from the next seed (nearest configurations of a cached seed
library first, then uniform random within limits) until ``restarts`` run out.
"""

from __future__ import annotations

import math
import time
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import kernels, kinematics
from ..kernels import lm as _lm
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
STALL_WINDOW = _lm.STALL_WINDOW  # iterations; a lane whose cost did not drop by
STALL_FACTOR = _lm.STALL_FACTOR  # STALL_FACTOR in a window restarts
STALL_NEAR = _lm.STALL_NEAR  # cost 0.5 |e|^2 below which a lane is never declared stalled
NEAR_PATIENCE = _lm.NEAR_PATIENCE  # ... and may run this many times max_iterations
NEAR_STALL_FACTOR = _lm.NEAR_STALL_FACTOR  # ... unless its cost fell by less in a window
HOP = 0.1  # std of a basin hop from the best point, as a fraction of each joint's box
RESTARTS = 200
MAX_BURST = _lm.MAX_BURST  # starts launched together by one restart round
ROUND_LOOPS = _lm.ROUND_LOOPS  # loops after which an unconverged target's next round starts
TIMEOUT_SINGLE = 0.5  # s for one target
TIMEOUT_PER_TARGET = 0.01  # s per target in a batch (plus TIMEOUT_SINGLE)
LIBRARY_SIZE = 4096
# Library configurations are drawn this fraction of each joint's range inside the limits: a
# start away from the limits reaches a solution near them more often than the reverse
# (first-attempt success on 1000 targets: Panda 80 -> 91 %, xArm7 82 -> 89 %).
LIBRARY_INSET = 0.125
LIBRARY_STARTS = 16  # attempts seeded from the library (nearest first), then random
LAMBDA0 = _lm.LAMBDA0
LAMBDA_MIN = _lm.LAMBDA_MIN
LAMBDA_MAX = _lm.LAMBDA_MAX
NULLSPACE_GAIN = 0.0
SINGULAR_SIGMA = 1e-5  # smallest singular value of J below which a pose counts as singular
#: Targets per kernel call of a batch: the time budget is checked between chunks.
CHUNK = 512
#: Targets from which a batch is spread over numba's threads.
PARALLEL_FROM = 8
_MODES = {"pose": 0, "position": 1, "position+yaw": 2}


# ---------------------------------------------------------------------------------------
# Problem setup (once per chain, mode and fixed joints: in the chain's workspace)
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Problem:
    lo: Array  # (dof,) limits, -inf/inf allowed
    hi: Array
    slo: Array  # (dof,) sampling box (finite)
    shi: Array
    free: Array  # (n_free,) indices of the joints the solver moves (int64)
    q_fixed: Array  # (dof,) values of the fixed joints (others ignored)
    mode: str
    reach: float
    base: Array
    box: Array  # (4, n_free) lo, hi, slo, shi of the free joints (the kernel's view)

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


def _problem(robot: Robot, mode: str, fixed: Mapping[str | int, float] | None) -> _Problem:
    if mode not in _MODES:
        raise ValueError(f"unknown mode {mode!r}; expected one of {list(_MODES)}")
    key = ("numeric.problem", mode,
           () if not fixed else tuple(sorted((str(k), float(v)) for k, v in fixed.items())))
    return robot.chain.workspace.get(key, lambda: _make_problem(robot, mode, fixed))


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
    fi = np.flatnonzero(free).astype(np.int64)
    lo, hi = robot.limits[:, 0], robot.limits[:, 1]
    box = np.ascontiguousarray(np.stack([lo[fi], hi[fi], slo[fi], shi[fi]]))
    return _Problem(lo, hi, slo, shi, fi, q_fixed, mode, robot.reach, robot.chain.base, box)


# ---------------------------------------------------------------------------------------
# Seed library: poses of uniformly sampled configurations, for nearest-pose starts.
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Library:
    q: Array  # (K, dof)
    feat: Array  # (K, 12) pose features
    sq: Array  # (K,) squared feature norms
    scale: float
    aug_t: Array  # (13, K): rows feat^T and -sq/2, so argmax([f_t, 1] . aug_t) is nearest


#: Targets per block of the nearest-seed search: (block, K) distances stay cache-sized.
_NEAREST_BLOCK = 16


def _features(p: Array, r: Array, scale: float) -> Array:
    return np.concatenate([p, scale * r.reshape(-1, 9)], axis=1)


def _library(robot: Robot, size: int) -> _Library:
    return robot.chain.workspace.get(("numeric.library", size),
                                     lambda: _make_library(robot, size))


def _make_library(robot: Robot, size: int) -> _Library:
    slo, shi = _sampling_box(robot)
    inset = LIBRARY_INSET * (shi - slo)
    rng = np.random.default_rng(20251214)
    q = rng.uniform(slo + inset, shi - inset, size=(size, robot.dof))
    # (one thread: an IK-only process need not compile the threaded FK driver)
    p, r, _ = kinematics.pose_jacobian(robot.chain, q, jac=False, threaded=False)
    scale = max(0.25 * robot.extent, 1e-3) / np.sqrt(2.0)
    feat = _features(p, r, scale)
    sq = np.sum(feat * feat, axis=1)
    aug_t = np.ascontiguousarray(np.concatenate([feat, -0.5 * sq[:, None]], axis=1).T)
    return _Library(q, feat, sq, scale, aug_t)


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


def _uniforms(seed: int, key: Array, attempt: Array, n: int) -> Array:
    """Deterministic uniforms ``(R, n)`` in [0, 1), a function of ``(seed, key, attempt,
    column)`` only (the kernels' counter-based generator: the same values for a target
    alone or in any batch). ``key`` (R,) uint64, ``attempt`` (R,)."""
    out = np.empty((key.shape[0], n))
    kernels.uniforms(np.uint64(seed % 2**64), np.ascontiguousarray(key, dtype=np.uint64),
                     np.ascontiguousarray(attempt, dtype=np.uint64), out)
    return out


# ---------------------------------------------------------------------------------------
# The solver
# ---------------------------------------------------------------------------------------

_NO_Q0 = np.empty((1, 0))
#: Solver kernels called once in this process (compiled or loaded from the disk cache).
_READY: set[Any] = set()
_NO_LIB_Q = np.empty((0, 1))
_NO_LIB_AUG = np.empty((13, 0))


def singular_values(robot: Robot, q: Array) -> Array:
    """Singular values ``(M, min(6, dof))`` of the TCP Jacobian at ``q`` (M, dof), descending.

    The smallest one measures the distance to a singular pose (stretched arm, aligned wrist);
    :func:`solve_batch` reports it in ``info["sigma_min"]``.
    """
    q = np.ascontiguousarray(np.asarray(q, float).reshape(-1, robot.dof))
    return np.asarray(np.linalg.svd(kinematics.jacobian(robot.chain, q), compute_uv=False))


def fill_rows(robot: Robot, targets: Array, q0: Array | None, rows: Array, q: Array,
              iterations: Array, reasons: list[str], options: dict[str, Any]) -> None:
    """The closed-form strategies' fallback: solve ``targets[rows]`` (of ``N`` targets)
    with :func:`solve_batch` and write ``q``, ``iterations`` and ``reasons`` (suffixed
    ``" (numeric fallback)"``) of those rows in place. ``q0``: ``(dof,)``, ``(N, dof)`` or
    None."""
    n = targets.shape[0]
    sub = solve_batch(robot, targets[rows], None if q0 is None else
                      np.broadcast_to(q0, (n, robot.dof))[rows], **options)
    q[rows] = sub.q
    iterations[rows] = sub.iterations
    for j, t in enumerate(rows.tolist()):
        reasons[t] = sub.reason[j] + " (numeric fallback)"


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
    """Solve ``N`` targets ``(N, 4, 4)``; ``q0`` ``(N, dof)``, ``(dof,)`` or None.

    Options (see docs/ik-general.md): ``max_iterations`` per attempt; ``restarts`` extra
    attempts per target; ``timeout`` wall-clock budget in s for the whole call (checked
    between chunks of targets: a target once started runs to its end); ``seed`` of
    the random restarts (deterministic); ``seeds`` parallel start lanes per target for the
    first attempt; ``library`` size of the nearest-pose seed library (0: off); ``fixed``
    ``{joint name or index: value}`` joints held at a value; ``nullspace_gain`` pull of the
    redundant joints towards ``q0`` (or the start); ``max_step`` largest joint change per
    iteration (rad or m); ``continuity`` warm-start mode for paths: start from ``q0`` only,
    no restarts, ``max_step`` 0.2 and ``max_jump`` 0.5 unless given; ``max_jump`` refuse
    solutions farther than this from ``q0`` (infinity norm); ``burst`` lanes started at
    once per restart; ``scalar`` kept for compatibility (one target and a batch now run
    the same compiled code).
    """
    del scalar
    t0 = time.perf_counter()
    targets = np.ascontiguousarray(targets, dtype=float)
    setup_start = t0
    n_t = targets.shape[0]
    dof = robot.dof
    prob = _problem(robot, mode, fixed)
    if continuity:
        if q0 is None:
            raise ValueError("`continuity=True` needs `q0` (the previous path point)")
        restarts = 0
        max_step = 0.2 if max_step is None else max_step
        max_jump = 0.5 if max_jump is None else max_jump
    q0a = None if q0 is None else np.ascontiguousarray(
        np.broadcast_to(np.asarray(q0, float), (n_t, dof)))
    first = 1 if seeds is None else seeds
    first = max(1, min(first, restarts + 1))
    rtol = orientation_tol if mode != "position" else np.inf
    lib = _library(robot, library) if q0a is None and library > 0 else None
    fpar = np.array([position_tol, rtol, nullspace_gain,
                     np.inf if max_step is None else max_step,
                     0.0 if lib is None else lib.scale, HOP])
    ipar = np.array([_MODES[mode], max_iterations, restarts, burst, first, LIBRARY_STARTS],
                    dtype=np.int64)
    fn = kernels.solve_batch_parallel if n_t >= PARALLEL_FROM else kernels.solve_batch
    if fn not in _READY:  # compile / load the kernel outside the time budget
        fn(np.empty((0, 4, 4)), np.empty(0, dtype=np.uint64),
           _NO_Q0 if q0a is None else np.empty((0, dof)), robot.chain.model, prob.box,
           prob.free, prob.q_fixed, _NO_LIB_Q if lib is None else lib.q,
           _NO_LIB_AUG if lib is None else lib.aug_t, fpar, ipar, np.uint64(0),
           np.empty((0, dof)), np.empty((0, 4)), np.empty((0, 3), dtype=np.int64))
        _READY.add(fn)
    # The budget covers the solve, not the one-time setup (seed library, compilation).
    t0 = time.perf_counter()
    if timeout is None:
        timeout = TIMEOUT_SINGLE + TIMEOUT_PER_TARGET * n_t
    deadline = t0 + timeout

    q_out = np.empty((n_t, dof))
    f_out = np.full((n_t, 4), np.inf)
    i_out = np.zeros((n_t, 3), dtype=np.int64)
    tried = np.zeros(n_t, dtype=bool)
    # Unreachable by the reach bound: fail now.
    if n_t == 1:  # (a few numpy calls less for one target)
        dist = np.array([math.dist(targets[0, :3, 3].tolist(), prob.base.tolist())])
    else:
        d = targets[:, :3, 3] - prob.base
        dist = np.sqrt(np.einsum("ij,ij->i", d, d))
    far = dist > prob.reach + max(position_tol, 1e-9)
    near = np.flatnonzero(~far)
    if near.size:
        # The restart generator's key: a hash of the target (its answer does not depend on
        # the batch it is in).
        keys = np.fromiter((zlib.crc32(targets[t].tobytes()) for t in near.tolist()),
                           dtype=np.uint64, count=near.size)
        lib_q = _NO_LIB_Q if lib is None else lib.q
        lib_aug = _NO_LIB_AUG if lib is None else lib.aug_t
        model, seed_u = robot.chain.model, np.uint64(seed % 2**64)
        for lo in range(0, near.size, CHUNK):
            if time.perf_counter() > deadline:
                break
            idx = near[lo:lo + CHUNK]
            whole = idx.size == n_t  # every target in this one call: no copies
            sub_q0 = _NO_Q0 if q0a is None else (q0a if whole else q0a[idx])
            if whole:
                qo, fo, io = q_out, f_out, i_out
            else:
                qo = np.empty((idx.size, dof))
                fo = np.empty((idx.size, 4))
                io = np.empty((idx.size, 3), dtype=np.int64)
            fn(targets if whole else targets[idx], keys[lo:lo + CHUNK], sub_q0, model,
               prob.box, prob.free, prob.q_fixed, lib_q, lib_aug, fpar, ipar, seed_u, qo,
               fo, io)
            if not whole:
                q_out[idx], f_out[idx], i_out[idx] = qo, fo, io
            tried[idx] = True
    done = i_out[:, 0] == 1
    all_done = bool(done.all())
    reasons: list[str] = ["converged" if d else "" for d in done.tolist()]
    if not all_done:
        lo_c = np.where(np.isfinite(prob.lo), prob.lo, -1e300)
        hi_c = np.where(np.isfinite(prob.hi), prob.hi, 1e300)
        for t in np.flatnonzero(~done).tolist():
            if far[t]:
                reasons[t] = (f"target out of reach: {dist[t]:.6g} m from A, the arm reaches "
                              f"at most {prob.reach:.6g} m")
            elif not tried[t]:
                reasons[t] = (f"time budget of {timeout:g} s exhausted before this target "
                              "was tried")
            else:
                reasons[t] = (f"no solution (within the joint limits) found in "
                              f"{i_out[t, 2]} attempt(s) of <= {max_iterations} iterations; "
                              f"best residual {f_out[t, 1]:.3g} m / {f_out[t, 2]:.3g} rad")
                continue
            base_q = q0a[t] if q0a is not None else robot.zero()
            q_out[t] = np.clip(base_q, lo_c, hi_c)
            if not prob.all_free:
                q_out[t, np.setdiff1d(np.arange(dof), prob.free)] = \
                    prob.q_fixed[np.setdiff1d(np.arange(dof), prob.free)]
    info: dict[str, Any] = {"attempts": i_out[:, 2].copy(),
                            "time": time.perf_counter() - setup_start}
    if max_jump is not None and q0a is not None:
        jump = np.max(np.abs(q_out - q0a), axis=1)
        for tj in np.flatnonzero(done & (jump > max_jump)).tolist():
            reasons[tj] = (f"joint jump {jump[tj]:.3g} > max_jump {max_jump:g} from q0: "
                           "refusing to change branch")
            q_out[tj] = q0a[tj]
        info["jump"] = jump
    sig = f_out[:, 3].copy()
    redo = np.arange(n_t) if max_jump is not None and q0a is not None else \
        np.flatnonzero(~tried) if len(near) < n_t or not tried.all() else near[:0]
    if redo.size:  # q changed after the kernel (or never ran): measure it again
        s2 = np.empty(redo.size)
        kernels.sigma_batch(np.ascontiguousarray(q_out[redo]), robot.chain.model, s2)
        sig[redo] = s2
    info["sigma_min"] = sig
    info["near_singular"] = sig < SINGULAR_SIGMA
    for ti in ([] if all_done else
               np.flatnonzero(info["near_singular"] & ~done & ~far).tolist()):
        reasons[ti] += (f"; near a singular pose (smallest singular value of J "
                        f"{sig[ti]:.2g})")
    return SolverOutput(q=q_out, iterations=i_out[:, 1].copy(), reason=reasons, info=info)


def solve_one(robot: Robot, target: Array, q0: Array | None = None, **options: Any
              ) -> SolverOutput:
    """One target ``(4, 4)``: :func:`solve_batch` with ``N = 1``."""
    out = solve_batch(robot, np.asarray(target, float)[None],
                      None if q0 is None else np.asarray(q0)[None], **options)
    info = {k: (v[0] if type(v) is np.ndarray and v.ndim else v) for k, v in out.info.items()}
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
