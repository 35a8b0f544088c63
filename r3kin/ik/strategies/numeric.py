"""General numerical IK: box-constrained Levenberg–Marquardt on the CCR pose error.

Works for any chain (rotary and telescope joints, 1 to n axes). The whole solve — the LM
iteration, the restarts, the seed library lookup, the counter-based random starts and the
reach test — runs compiled in :mod:`r3kin.kernels.lm_solve`, for one target or a batch
(the same code: a batch is a loop over targets, threaded for large batches, so a target's
answer does not depend on the batch it is in). This module builds the per-chain setup once
per option set (a "plan", in the chain's workspace) and turns the kernel's numbers into
reasons. See ``docs/ik-general.md``.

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

import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ... import kernels, kinematics
from ...kernels import lm as _lm
from ...kernels import lm_solve as _ls
from ...kernels import threads
from ...kernels._jit import entry_point
from .. import seed_library
from ..dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    register,
)
from ..model import Array
from ..options import Option
from ..result import IKResult
from ..seed_library import LIBRARY_INSET as LIBRARY_INSET
from ..verdict import quick_result, strategy_name

if TYPE_CHECKING:
    from ..model import RobotModel as Robot


#: Defaults (documented in docs/ik-general.md).
MAX_ITERATIONS = 40
STALL_WINDOW = _ls.STALL_WINDOW  # iterations; a lane whose cost did not drop by
STALL_FACTOR = _ls.STALL_FACTOR  # STALL_FACTOR in a window restarts
STALL_NEAR = _ls.STALL_NEAR  # cost 0.5 |e|^2 below which a lane is never declared stalled
NEAR_PATIENCE = _ls.NEAR_PATIENCE  # ... and may run this many times max_iterations
NEAR_STALL_FACTOR = _ls.NEAR_STALL_FACTOR  # ... unless its cost fell by less in a window
HOP = 0.1  # std of a basin hop from the best point, as a fraction of each joint's box
RESTARTS = 200
#: Starts of the first restart round: one (a second start from a spread library pose
#: mostly succeeds; 4 in lock step cost 6-16 % more iterations on the acceptance arms).
BURST = 1
MAX_BURST = _ls.MAX_BURST  # starts launched together by one restart round
ROUND_LOOPS = _ls.ROUND_LOOPS  # loops after which an unconverged target's next round starts
TIMEOUT_SINGLE = 0.5  # s for one target
TIMEOUT_PER_TARGET = 0.01  # s per target in a batch (plus TIMEOUT_SINGLE)
LIBRARY_SIZE = seed_library.LIBRARY_SIZE
LIBRARY_STARTS = 16  # attempts seeded from the library (nearest first), then random
LAMBDA0 = _lm.LAMBDA0
LAMBDA_MIN = _lm.LAMBDA_MIN
LAMBDA_MAX = _lm.LAMBDA_MAX
NULLSPACE_GAIN = 0.0
SINGULAR_SIGMA = 1e-5  # smallest singular value of J below which a pose counts as singular
#: Targets per kernel round of a batch, split over threads
#: (:func:`r3kin.kernels.threads.split`): the time budget is checked between rounds (each
#: round ends when its slowest thread does: 2048 targets of UR5 ran 7-14 % faster in one
#: round than in four).
CHUNK = 4096
_MODES = {"pose": 0, "position": 1, "position+yaw": 2}

# The seed library lives in :mod:`.seed_library`.
_sampling_box = seed_library.sampling_box
_library = seed_library.library


# ---------------------------------------------------------------------------------------
# Problem setup (once per chain, mode and fixed joints) and plan (once per option set)
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Problem:
    lo: Array  # (dof,) limits, -inf/inf allowed
    hi: Array
    free: Array  # (n_free,) indices of the joints the solver moves (int64)
    q_fixed: Array  # (dof,) values of the fixed joints (others ignored)
    reach: float
    box: Array  # (4, n_free) lo, hi, slo, shi of the free joints (the kernel's view)
    q_base: Array  # (dof,) mechanical zero clipped into the limits, fixed joints held


def _problem(robot: Robot, mode: str, fixed: Mapping[str | int, float] | None) -> _Problem:
    if mode not in _MODES:
        raise ValueError(f"unknown mode {mode!r}; expected one of {list(_MODES)}")
    key = ("numeric.problem",
           () if not fixed else tuple(sorted((str(k), float(v)) for k, v in fixed.items())))
    return robot.chain.workspace.get(key, lambda: _make_problem(robot, fixed))


def _make_problem(robot: Robot, fixed: Mapping[str | int, float] | None) -> _Problem:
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
    q_base = np.where(free, np.clip(robot.zero(), np.where(np.isfinite(lo), lo, -1e300),
                                    np.where(np.isfinite(hi), hi, 1e300)), q_fixed)
    return _Problem(lo, hi, fi, q_fixed, robot.reach, box, q_base)


@dataclass(frozen=True, eq=False)
class _Plan:
    """One option set, resolved and built once: the kernel's ``plan`` vector and library."""

    prob: _Problem
    par: Array
    lib: Array  # the seed library's flat array (r3kin.kernels.seeds), or _NO_LIB
    mode: str
    max_iterations: int
    timeout: float | None
    max_jump: float | None
    continuity: bool
    dof: int


_NO_LIB = np.zeros(seed_library.HEADER)  # K = 0: no library
#: The options that shape a plan, with their defaults (``solve_batch``'s keywords).
_DEFAULTS: dict[str, Any] = dict(
    mode="pose", position_tol=DEFAULT_POSITION_TOL, orientation_tol=DEFAULT_ORIENTATION_TOL,
    max_iterations=MAX_ITERATIONS, restarts=RESTARTS, timeout=None, seed=0, seeds=None,
    library=LIBRARY_SIZE, fixed=None, nullspace_gain=NULLSPACE_GAIN, max_step=None,
    continuity=False, max_jump=None, burst=BURST, scalar=True)


#: Plans kept per chain (a loop over many option sets, e.g. seeds, starts over).
PLANS_KEPT = 64


def _plan(robot: Robot, has_q0: bool, options: dict[str, Any]) -> _Plan:
    """The plan of ``options`` (keywords of :func:`solve_batch`), cached per chain."""
    plans: dict[Any, _Plan] = robot.chain.workspace.get(("numeric.plans",), dict)
    key: tuple[Any, ...] = (has_q0, *options.items())
    try:
        return plans[key]
    except KeyError:
        pass
    except TypeError:  # an unhashable value (the `fixed` mapping): a canonical key
        key = (has_q0, *sorted(
            (k, tuple(sorted((str(j), float(v)) for j, v in val.items()))
             if isinstance(val, Mapping) else val) for k, val in options.items()))
        if key in plans:
            return plans[key]
    if len(plans) >= PLANS_KEPT:
        plans.clear()
    plan = plans[key] = _make_plan(robot, has_q0, options)
    return plan


def _make_plan(robot: Robot, has_q0: bool, options: dict[str, Any]) -> _Plan:
    o = {**_DEFAULTS, **options}
    mode, restarts, max_step, max_jump = o["mode"], o["restarts"], o["max_step"], o["max_jump"]
    if o["continuity"]:
        restarts = 0
        max_step = 0.2 if max_step is None else max_step
        max_jump = 0.5 if max_jump is None else max_jump
    prob = _problem(robot, mode, o["fixed"])
    library = o["library"]
    lib = _library(robot, library).flat if not has_q0 and library > 0 else _NO_LIB
    first = max(1, min(1 if o["seeds"] is None else o["seeds"], restarts + 1))
    s = o["seed"] % 2**64
    ptol = o["position_tol"]
    head = np.zeros(_ls.PLAN)
    head[:] = (ptol, o["orientation_tol"] if mode != "position" else np.inf,
               o["nullspace_gain"], np.inf if max_step is None else max_step, HOP,
               _MODES[mode], o["max_iterations"], restarts, o["burst"], first, LIBRARY_STARTS,
               s >> 32, s & 0xFFFFFFFF, prob.free.size, robot.dof, prob.reach,
               max(ptol, 1e-9), np.inf if max_jump is None else max_jump,
               _ls.solver_address())
    par = np.concatenate([head, prob.box.ravel(), prob.free, prob.q_fixed, prob.q_base])
    return _Plan(prob, np.ascontiguousarray(par, dtype=float), lib, mode,
                 o["max_iterations"], o["timeout"], max_jump, bool(o["continuity"]), robot.dof)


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
_S = _ls.O_STATUS  # the columns of the kernel's answers after the joint values
_I = _ls.O_ITER
_A = _ls.O_ATT


def singular_values(robot: Robot, q: Array) -> Array:
    """Singular values ``(M, min(6, dof))`` of the TCP Jacobian at ``q`` (M, dof), descending.

    The smallest one measures the distance to a singular pose (stretched arm, aligned wrist);
    :func:`solve_batch` reports it in ``info["sigma_min"]``.
    """
    q = np.ascontiguousarray(np.asarray(q, float).reshape(-1, robot.dof))
    return np.asarray(np.linalg.svd(kinematics.jacobian(robot.chain, q), compute_uv=False))


def _run(robot: Robot, targets: Array, q0: Array | None, plan: _Plan
         ) -> tuple[Array, int, float]:
    """The compiled solve of ``targets`` (N, 4, 4) (``q0`` (N, dof) or None): the kernel's
    answers (N, dof + OUT) (:mod:`r3kin.kernels.lm_solve`), the number of targets tried
    within the time budget (a prefix) and the budget (s)."""
    n_t = targets.shape[0]
    fn = kernels.solve_batch
    q0k = _NO_Q0 if q0 is None else q0
    model, limits = robot.chain.model, robot.limits
    if fn not in _READY:  # compile / load the kernel outside the time budget
        fn(np.empty((0, 4, 4)), q0k[:0] if q0 is not None else q0k, model, plan.par,
           plan.lib, limits, np.empty((0, plan.dof + _ls.OUT)))
        _READY.add(fn)
    # The budget covers the solve, not the one-time setup (seed library, compilation).
    t0 = time.perf_counter()
    timeout = plan.timeout
    if timeout is None:
        timeout = TIMEOUT_SINGLE + TIMEOUT_PER_TARGET * n_t
    out = np.empty((n_t, plan.dof + _ls.OUT))
    for lo in range(0, n_t, CHUNK):
        if time.perf_counter() - t0 > timeout:
            return out, lo, timeout
        hi = min(n_t, lo + CHUNK)

        def part(a: int, b: int, lo: int = lo) -> None:
            fn(targets[lo + a:lo + b], q0k if q0 is None else q0k[lo + a:lo + b], model,
               plan.par, plan.lib, limits, out[lo + a:lo + b])

        threads.split(hi - lo, part)  # (the kernel drops the GIL: parts in threads)
    return out, n_t, timeout


def _untried(robot: Robot, out: Array, q0: Array | None, plan: _Plan) -> None:
    """Rows of ``out`` (the kernel's answers) of targets the time budget left out: the
    start (``q0`` or mechanical zero) clipped into the limits, its sigma measured."""
    dof, prob = robot.dof, plan.prob
    out[:, :dof] = prob.q_base
    if q0 is not None:
        out[:, prob.free] = np.clip(q0[:, prob.free], prob.box[0], prob.box[1])
    out[:, dof:] = 0.0
    out[:, dof + _ls.O_SCORE:dof + _ls.O_SIGMA] = np.inf
    if q0 is not None:
        out[:, dof + _ls.O_JUMP] = np.max(np.abs(out[:, :dof] - q0), axis=1)
    sig = np.empty(out.shape[0])
    kernels.sigma_batch(np.ascontiguousarray(out[:, :dof]), robot.chain.model, sig)
    out[:, dof + _ls.O_SIGMA] = sig


def _reason(robot: Robot, row: Array, tried: bool, plan: _Plan, timeout: float,
            target: Array) -> str:
    """The reason of a target's answer ``row`` (a row of the kernel's answers)."""
    dof = robot.dof
    status = row[dof + _S]
    if status == 1.0:
        return "converged"
    if status == 2.0:
        return (f"joint jump {row[dof + _ls.O_JUMP]:.3g} > max_jump {plan.max_jump:g} "
                "from q0: refusing to change branch")
    if status < 0.0:
        dist = float(np.linalg.norm(target[:3, 3] - robot.chain.base))
        why = (f"target out of reach: {dist:.6g} m from A, the arm reaches at most "
               f"{plan.prob.reach:.6g} m")
    elif not tried:
        why = f"time budget of {timeout:g} s exhausted before this target was tried"
    else:
        why = (f"no solution (within the joint limits) found in {int(row[dof + _A])} "
               f"attempt(s) of <= {plan.max_iterations} iterations; best residual "
               f"{row[dof + _ls.O_PE]:.3g} m / {row[dof + _ls.O_AE]:.3g} rad")
    sig = row[dof + _ls.O_SIGMA]
    if status == 0.0 and sig < SINGULAR_SIGMA:
        why += f"; near a singular pose (smallest singular value of J {sig:.2g})"
    return why


def _check_q0(plan: _Plan, q0: Any) -> None:
    if q0 is None and plan.continuity:
        raise ValueError("`continuity=True` needs `q0` (the previous path point)")


def solve_batch(robot: Robot, targets: Array, q0: Array | None = None, **options: Any
                ) -> SolverOutput:
    """Solve ``N`` targets ``(N, 4, 4)``; ``q0`` ``(N, dof)``, ``(dof,)`` or None.

    Options (see docs/ik-general.md and :data:`OPTIONS`; besides ``mode``,
    ``position_tol``, ``orientation_tol``): ``max_iterations`` per attempt; ``restarts``
    extra attempts per target; ``timeout`` wall-clock budget in s for the whole call
    (checked between chunks of targets: a target once started runs to its end); ``seed`` of
    the random restarts (deterministic); ``seeds`` parallel start lanes per target for the
    first attempt; ``library`` size of the nearest-pose seed library (0: off); ``fixed``
    ``{joint name or index: value}`` joints held at a value; ``nullspace_gain`` pull of the
    redundant joints towards ``q0`` (or the start); ``max_step`` largest joint change per
    iteration (rad or m); ``continuity`` warm-start mode for paths: start from ``q0`` only,
    no restarts, ``max_step`` 0.2 and ``max_jump`` 0.5 unless given; ``max_jump`` refuse
    solutions farther than this from ``q0`` (infinity norm); ``burst`` lanes started at
    once per restart; ``scalar`` kept for compatibility (one target and a batch run the
    same compiled code).
    """
    t_start = time.perf_counter()
    plan = _plan(robot, q0 is not None, options)
    _check_q0(plan, q0)
    targets = np.ascontiguousarray(targets, dtype=float)
    n_t = targets.shape[0]
    dof = robot.dof
    # (writeable: a read-only q0 is another numba type, a second compile of the solve)
    q0a = None if q0 is None else np.require(
        np.broadcast_to(np.asarray(q0, float), (n_t, dof)), requirements=("C", "W"))
    out, n_tried, timeout = _run(robot, targets, q0a, plan)
    if n_tried < n_t:
        _untried(robot, out[n_tried:], None if q0a is None else q0a[n_tried:], plan)
    status = out[:, dof + _S]
    reasons = ["converged"] * n_t
    for t in np.flatnonzero(status != 1.0).tolist():
        reasons[t] = _reason(robot, out[t], t < n_tried, plan, timeout, targets[t])
    sig = out[:, dof + _ls.O_SIGMA].copy()
    info: dict[str, Any] = {"attempts": out[:, dof + _A].astype(np.int64),
                            "time": time.perf_counter() - t_start}
    if plan.max_jump is not None and q0a is not None:
        info["jump"] = out[:, dof + _ls.O_JUMP].copy()
    info["sigma_min"] = sig
    info["near_singular"] = sig < SINGULAR_SIGMA
    # The kernel's FK-measured errors of each q returned (all tried, none refused or out of
    # reach) go to the verdict as they go for one target: no second FK.
    measured = None
    if plan.mode == "pose" and n_tried == n_t and bool(np.all((status == 0.0) | (status == 1.0))):
        measured = (out[:, dof + _ls.O_PE].copy(), out[:, dof + _ls.O_AE].copy())
    return SolverOutput(q=np.ascontiguousarray(out[:, :dof]),
                        iterations=out[:, dof + _I].astype(np.int64), reason=reasons,
                        info=info, measured=measured)


def solve_one(robot: Robot, target: Array, q0: Array | None = None, **options: Any
              ) -> SolverOutput:
    """One target ``(4, 4)``: the batch kernel with ``N = 1`` (:func:`solve_batch`'s
    answer for that target, with scalar fields and the kernel's own FK-measured errors
    of ``q`` for the verdict)."""
    t_start = time.perf_counter()
    plan = _plan(robot, q0 is not None, options)
    _check_q0(plan, q0)
    dof = plan.dof
    q0a = None if q0 is None else np.require(np.asarray(q0, float).reshape(1, dof),
                                             requirements=("C", "W"))
    targets = np.ascontiguousarray(target, dtype=float)[None]
    out, n_tried, timeout = _run(robot, targets, q0a, plan)
    if n_tried == 0:
        _untried(robot, out, q0a, plan)
    row = out[0]
    _, pe, ae, sig, status, iters, attempts, jump, _ = row[dof:].tolist()
    info: dict[str, Any] = {"attempts": int(attempts), "time": time.perf_counter() - t_start}
    if plan.max_jump is not None and q0a is not None:
        info["jump"] = jump
    info["sigma_min"] = sig
    info["near_singular"] = sig < SINGULAR_SIGMA
    if status == 1.0:
        reason = "converged"
    else:
        reason = _reason(robot, row, n_tried > 0, plan, timeout, targets[0])
    return SolverOutput(q=row[:dof], iterations=int(iters), reason=reason, info=info,
                        measured=(pe, ae) if plan.mode == "pose" and status in (0.0, 1.0)
                        and n_tried else None)


def quick_one(robot: Robot, target: Array, q0: Array | None, position_tol: float,
              orientation_tol: float) -> IKResult | None:
    """``Robot.ik`` of one C-contiguous float pose ``target`` (4, 4) with ``strategy=
    "numeric"`` (or auto, numeric first), default options, no ``q0``: one compiled call
    (:func:`r3kin.kernels.lm_solve.solve_batch` with N = 1: the solve and the verdict's
    measurements of the ``q`` returned) and the verdict — what :func:`solve_one` + the
    verdict give. None for a ``q0`` or a non-finite answer (the general path)."""
    if q0 is not None:
        return None
    t_start = time.perf_counter()
    last: list[Any] = robot.chain.workspace.get(("numeric.quick",), list)
    if last and last[0] == position_tol and last[1] == orientation_tol:
        plan: _Plan = last[2]  # the plan of the previous quick request's tolerances
    else:
        plan = _plan(robot, False, {"mode": "pose", "position_tol": position_tol,
                                    "orientation_tol": orientation_tol})
        last[:] = (position_tol, orientation_tol, plan)
    dof = plan.dof
    model, limits = robot.chain.model, robot.limits
    out = np.empty((1, dof + _ls.OUT))
    targets = target[None]
    run = _ENTRY.get("solve")
    if run is None:
        run = _ENTRY["solve"] = entry_point(_ls.solve_batch, targets, _NO_Q0, model,
                                            plan.par, plan.lib, limits, out)
    run(targets, _NO_Q0, model, plan.par, plan.lib, limits, out)
    row = out[0]
    pe, ae, sig, status, iters, attempts, _, limit = row[dof + 1:].tolist()
    if limit < 0.0:
        return None  # not finite: the verdict's own case
    reason = "converged" if status == 1.0 else _reason(
        robot, row, True, plan, TIMEOUT_SINGLE + TIMEOUT_PER_TARGET, target)
    info: dict[str, Any] = {"attempts": int(attempts), "time": time.perf_counter() - t_start,
                            "sigma_min": sig, "near_singular": sig < SINGULAR_SIGMA}
    return quick_result(row[:dof], pe, ae, limit > 0.0, int(iters), _NAME, reason, info,
                        position_tol, orientation_tol)


_ENTRY: dict[str, Any] = {}
_NAME = strategy_name("numeric")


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
    "burst": Option("int", BURST, "lanes started at once per restart"),
    "scalar": Option("bool", True, "kept for compatibility (ignored: one target and a "
                     "batch run the same compiled code)"),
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
    quick=quick_one,
))
