"""Numeric IK: the whole multi-start solve of one target (restarts, seed library,
counter-based random starts) — compiled; a batch is a loop over targets of the same code
(:func:`solve_batch`; threads run it on parts of a batch); one target is N = 1.

Lanes (one start of one target) advance in lock step, in order of their attempt number;
restart rounds add ``burst`` lanes (doubling up to ``MAX_BURST``) when every lane died or a
round ran ``ROUND_LOOPS`` loops. A target stops at the first lane within half the
tolerances, or at the death of a lane when the best point is within the tolerances. The
step and the residual are :mod:`.lm`'s; see docs/ik-general.md.

Arguments are few (numba's call costs ~0.2 us per array): ``plan`` packs the setup (built
by :mod:`r3kin.ik.strategies.numeric`), ``lib`` the seed library (:mod:`.seeds`), ``out`` the
answers.

``plan`` (float64): ``[0:PLAN]`` position_tol, orientation_tol, nullspace_gain, max_step
(inf: none), hop fraction, mode (0 pose / 1 position / 2 position+yaw), max_iterations,
restarts, burst, first lanes, library starts, seed (high, low 32 bits), n_free, dof,
reach (m, inf: none), reach slack (m), max_jump (inf: none), the address of
:func:`solve_target` in this process (:func:`solver_address`); then the free joints' box
(4, n_free) rows limits lo, hi and sampling box slo, shi; the free joints' indices
(n_free,); the fixed joints' values (dof,); the configuration returned for a target out
of reach (dof,).

``out`` (N, dof + OUT): ``q``, then score (-1: within half the tolerances, -0.5: within
them, else the cost ``0.5 |e|^2``), position error (m) and orientation error (rad) of ``q``,
smallest singular value of J at ``q``, status (1 converged, 0 not, -1 out of reach: not
tried, 2 converged farther than max_jump from ``q0``: ``q`` is ``q0``), iterations,
attempts, the largest joint distance of the solution from ``q0`` (0 without ``q0``), the
limit test of ``q`` (1 within, 0 not, -1 not finite; :func:`_verdict`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray, types

from ._jit import kernel
from .fk import chain_pass, unwanted
from .lm import LAMBDA0, LAMBDA_MAX, LAMBDA_MIN, lm_step, residual, sigma_min
from .measure import finite_rows, measure_row
from .native import address_of, c_kernel, call
from .seeds import lib_value, nearest, spread, target_key, uniforms

STALL_WINDOW = 5
STALL_FACTOR = 0.5
STALL_NEAR = 1e-6
NEAR_PATIENCE = 2
NEAR_STALL_FACTOR = 0.9
MAX_BURST = 32
ROUND_LOOPS = 10
PLAN = 19  # header length of ``plan``
#: Columns of ``out`` after the ``dof`` joint values.
O_SCORE, O_PE, O_AE, O_SIGMA, O_STATUS, O_ITER, O_ATT, O_JUMP, O_LIMITS = range(9)
OUT = 9


@kernel
def start(a: int, target: np.ndarray, key: np.uint64, seed: np.uint64, q0: np.ndarray,
          has_q0: bool, lib: np.ndarray, lib_idx: np.ndarray, n_lib: int,
          lib_best: np.ndarray, free: np.ndarray, box: np.ndarray, hop: float,
          around: np.ndarray, has_around: bool, u: np.ndarray, x: np.ndarray) -> None:
    """Start ``x`` (n_free,) of attempt ``a``: attempt 0 is ``q0`` (clipped) when given;
    else attempts ``< n_lib`` are the nearest library poses: the nearest first, the
    others (``lib_idx`` (n_lib,), filled when first needed) spread in joint space
    (:func:`.seeds.spread`); later ones are counter-based random: odd ones hop
    from the best point so far (``around``, a normal step of ``hop`` times the box), even
    ones uniform in the sampling box. ``box`` rows: limits lo, hi and sampling box slo,
    shi of the free joints; ``u`` (2 n_free,), ``lib_best`` (n_lib,) scratch."""
    nf = free.shape[0]
    if has_q0 and a == 0:
        for i in range(nf):
            x[i] = min(max(q0[free[i]], box[0, i]), box[1, i])
        return
    if not has_q0 and a < n_lib:
        if lib_idx[a] < 0:  # the nearest beyond the first: found when first needed,
            nearest(lib, target, n_lib, lib_idx, lib_best)  # spread in joint space
            spread(lib, lib_idx, n_lib, free, lib_best)
        for i in range(nf):
            x[i] = lib_value(lib, lib_idx[a], free[i])
        return
    uniforms(seed, key, np.uint64(a), u)
    if a % 2 == 1 and has_around:
        for i in range(nf):
            z = math.sqrt(-2.0 * math.log1p(-u[i])) * math.cos(2.0 * math.pi * u[nf + i])
            v = around[i] + z * hop * (box[3, i] - box[2, i])
            x[i] = min(max(v, box[0, i]), box[1, i])
    else:
        for i in range(nf):
            x[i] = box[2, i] + u[i] * (box[3, i] - box[2, i])


@kernel
def _sizes(plan: np.ndarray) -> tuple[int, int, int, int, int]:
    """``(n_free, dof, m, cap, small)``: the sizes of :func:`workspace`'s arrays."""
    nf, dof = int(plan[13]), int(plan[14])
    mode = int(plan[5])
    m = 6 if mode == 0 else (3 if mode == 1 else 4)
    cap = int(plan[7]) + 1
    return nf, dof, m, cap, 6 * nf + 2 * nf * nf + m + m * nf + 2 * cap + 32 + 7 * dof


@kernel
def workspace(plan: np.ndarray, lib: np.ndarray) -> tuple:
    """Scratch for :func:`solve_target`, allocated once per batch (or per thread's share
    of it): the lanes' state for ``restarts + 1`` attempts and the step's buffers."""
    nf, _dof, m, cap, small = _sizes(plan)
    lanes = np.empty((cap, 2 * nf + m + 5))
    jacs = np.empty((cap, m, nf))
    flags = np.empty((cap, 3), dtype=np.int64)
    lib_idx = np.empty(max(cap, 1), dtype=np.int64)
    free = plan[PLAN + 4 * nf:PLAN + 5 * nf].astype(np.int64)
    return lanes, jacs, flags, np.empty(small), lib_idx, free


@kernel
def _arrays(targets, n, q0, nq0, model, nrows, plan, nplan, lib, nlib, out, ncols, lanes,
            jacs, flags, small, lib_idx, free):
    """:func:`solve_target`'s arguments as arrays (views of the pointers; shapes from the
    plan). (A kernel of its own: ``carray`` in the C-callable solver itself compiles again
    in every process.)"""
    pl = carray(plan, (nplan,))
    nf, _dof, m, cap, size = _sizes(pl)
    return (carray(targets, (n, 4, 4)), carray(q0, (nq0,)), carray(model, (nrows, 10)), pl,
            carray(lib, (nlib,)), carray(out, (n, ncols)),
            (carray(lanes, (cap, 2 * nf + m + 5)), carray(jacs, (cap, m, nf)),
             carray(flags, (cap, 3)), carray(small, (size,)),
             carray(lib_idx, (max(cap, 1),)), carray(free, (nf,))))


_F64P, _I64P, _I64 = types.CPointer(types.float64), types.CPointer(types.int64), types.int64
#: The C signature of :func:`solve_target`: ``targets`` (n, 4, 4), ``t``, ``q0`` (nq0,),
#: ``model`` (nrows, 10), ``plan``, ``lib``, ``out`` (n, ncols) and the scratch of
#: :func:`workspace` (lanes, jacs, flags, small, lib_idx, free), each a data pointer.
SIGNATURE = types.void(_F64P, _I64, _I64, _F64P, _I64, _F64P, _I64, _F64P, _I64, _F64P, _I64,
                       _F64P, _I64, _F64P, _F64P, _I64P, _F64P, _I64P, _I64P)


def solve_target(targets_p, n, t, q0_p, nq0, model_p, nrows, plan_p, nplan, lib_p, nlib,
                 out_p, ncols, lanes_p, jacs_p, flags_p, small_p, idx_p, free_p):
    """Multi-start LM for ``targets[t]`` (see the module docstring) into ``out[t]``;
    ``q0`` (dof,) or (0,): none. Compiled as a C-callable kernel (:data:`SIGNATURE`, every
    array a data pointer, :func:`solver_address`): the batch entry calls it by address,
    so its code is optimised once, not again inside the entry (:mod:`.native`)."""
    targets, q0, model, plan, lib, out, ws = _arrays(
        targets_p, n, q0_p, nq0, model_p, nrows, plan_p, nplan, lib_p, nlib, out_p, ncols,
        lanes_p, jacs_p, flags_p, small_p, idx_p, free_p)
    has_q0 = nq0 > 0
    lanes, jacs, flags, small, lib_idx, free = ws
    target = targets[t]
    ptol, rtol, gain, max_step, hop = plan[0], plan[1], plan[2], plan[3], plan[4]
    mode, max_it, restarts = int(plan[5]), int(plan[6]), int(plan[7])
    burst, first, lib_starts = int(plan[8]), int(plan[9]), int(plan[10])
    seed = (np.uint64(plan[11]) << np.uint64(32)) | np.uint64(plan[12])
    nf, dof = int(plan[13]), int(plan[14])
    box = plan[PLAN:PLAN + 4 * nf].reshape((4, nf))
    q_fixed = plan[PLAN + 5 * nf:PLAN + 5 * nf + dof]
    lo = box[0]
    hi = box[1]
    m = 6 if mode == 0 else (3 if mode == 1 else 4)
    cap = restarts + 1
    n_lib = max(1, min(int(lib[0]), cap, lib_starts)) if not has_q0 and lib[0] > 0 else 0
    # lane state, one row per attempt: x, ref, e, then f, pe, ae, lam, fref; J in jacs
    ox, oref, oe, of = 0, nf, 2 * nf, 2 * nf + m
    # scratch
    p = 0
    qfull = small[p:p + dof].reshape((1, dof))
    p += dof
    pose = small[p:p + 16].reshape((1, 4, 4))
    p += 16
    j6 = small[p:p + 6 * dof].reshape((1, 6, dof))
    p += 6 * dof
    en = small[p:p + m]
    p += m
    jn = small[p:p + m * nf].reshape((m, nf))
    p += m * nf
    xn = small[p:p + nf]
    p += nf
    dx = small[p:p + nf]
    p += nf
    g = small[p:p + nf]
    p += nf
    w = small[p:p + nf]
    p += nf
    ref0 = small[p:p + nf]
    p += nf
    best_x = small[p:p + nf]
    p += nf
    h = small[p:p + nf * nf].reshape((nf, nf))
    p += nf * nf
    a_ = small[p:p + nf * nf].reshape((nf, nf))
    p += nf * nf
    u = small[p:p + 2 * nf]
    p += 2 * nf
    lib_best = small[p:p + max(n_lib, 1)]
    for i in range(dof):
        qfull[0, i] = q_fixed[i]
    # Out of reach (the reach bound): not tried.
    nr = model.shape[0] - 4
    dxb = target[0, 3] - model[nr, 0]
    dyb = target[1, 3] - model[nr, 1]
    dzb = target[2, 3] - model[nr, 2]
    if math.sqrt(dxb * dxb + dyb * dyb + dzb * dzb) > plan[15] + plan[16]:
        base = plan[PLAN + 5 * nf + dof:PLAN + 5 * nf + 2 * dof]
        for i in range(dof):
            qfull[0, i] = base[i]
        if has_q0:
            for i in range(nf):
                qfull[0, free[i]] = min(max(q0[free[i]], lo[i]), hi[i])
        _finish(qfull, q0, has_q0, math.inf, model, pose, j6, out, t, math.inf, math.inf,
                math.inf, -1.0, 0, 0)
        return
    key = target_key(targets, t)
    if has_q0:
        for i in range(nf):
            ref0[i] = min(max(q0[free[i]], lo[i]), hi[i])
    for i in range(n_lib):
        lib_idx[i] = -1
    if n_lib > 0:
        nearest(lib, target, 1, lib_idx, lib_best)
    best_score = math.inf
    best_pe = math.inf
    best_ae = math.inf
    has_best = False
    used = min(max(first, 1), cap)
    for s in range(used):
        _launch(s, target, key, seed, q0, has_q0, lib, lib_idx, n_lib, lib_best, free, box,
                hop, best_x, False, u, lanes, flags, ref0, nf)
    for i in range(nf):
        best_x[i] = lanes[0, ox + i]
    round_start = 0
    loop = 0
    total_it = 0
    lowest = 0  # first slot that may be alive
    converged = False
    while True:
        died = False
        any_alive = False
        for s in range(lowest, used):
            if flags[s, 1] == 0:
                if s == lowest:
                    lowest += 1
                continue
            ls = lanes[s]
            if flags[s, 2] == 1:
                flags[s, 2] = 0
                pe, ae, f = residual(ls[ox:ox + nf], target, mode, model, free, qfull, pose,
                                     j6, ls[oe:oe + m], jacs[s])
                ls[of], ls[of + 1], ls[of + 2] = f, pe, ae
                ls[of + 3] = LAMBDA0
                flags[s, 0] = 0
                ls[of + 4] = f
                fn, pn, an = f, pe, ae
                accept = True
                loose = pe <= ptol and ae <= rtol
                stalled = False
            else:
                geff = gain if ls[of] > 0.5e-12 else 0.0
                lm_step(jacs[s], ls[oe:oe + m], ls[ox:ox + nf],
                        ls[of + 3], lo, hi, geff, ls[oref:oref + nf], max_step, h, g, a_, w,
                        dx)
                for i in range(nf):
                    xn[i] = ls[ox + i] + dx[i]
                pn, an, fn = residual(xn, target, mode, model, free, qfull, pose, j6, en, jn)
                loose = pn <= ptol and an <= rtol
                accept = fn < ls[of] or loose
                if accept:
                    for i in range(nf):
                        ls[ox + i] = xn[i]
                    for r in range(m):
                        ls[oe + r] = en[r]
                        for i in range(nf):
                            jacs[s, r, i] = jn[r, i]
                    ls[of], ls[of + 1], ls[of + 2] = fn, pn, an
                    ls[of + 3] = max(ls[of + 3] * 0.1, LAMBDA_MIN)
                else:
                    ls[of + 3] *= 10.0
                flags[s, 0] += 1
                total_it += 1
                f = ls[of]
                window = flags[s, 0] % STALL_WINDOW == 0
                stalled = window and f > STALL_FACTOR * ls[of + 4] and (
                    f > STALL_NEAR or f > NEAR_STALL_FACTOR * ls[of + 4])
                if window:
                    ls[of + 4] = f
            f = ls[of]
            limit = NEAR_PATIENCE * max_it if f < STALL_NEAR else max_it
            if loose:
                score = -1.0 if (pn <= 0.5 * ptol and an <= 0.5 * rtol) else -0.5
            else:
                score = fn
            ended = ls[of + 3] > LAMBDA_MAX or flags[s, 0] >= limit or stalled
            if accept and score < best_score:
                best_score = score
                for i in range(nf):
                    best_x[i] = ls[ox + i]
                best_pe, best_ae = ls[of + 1], ls[of + 2]
                has_best = True
            if ended:
                died = True
                flags[s, 1] = 0
            else:
                any_alive = True
        if best_score == -1.0 or (died and best_score <= -0.5):
            converged = True
            break
        if used < cap and (not any_alive or loop - round_start >= ROUND_LOOPS):
            nb = min(max(used, burst), MAX_BURST, cap - used)
            for s in range(used, used + nb):
                _launch(s, target, key, seed, q0, has_q0, lib, lib_idx, n_lib, lib_best,
                        free, box, hop, best_x, has_best, u, lanes, flags, ref0, nf)
            used += nb
            round_start = loop
            any_alive = True
        if not any_alive:
            break
        loop += 1
    for i in range(nf):
        qfull[0, free[i]] = best_x[i]
    _finish(qfull, q0, has_q0, plan[17], model, pose, j6, out, t, best_score, best_pe,
            best_ae, 1.0 if converged else 0.0, total_it, used)


@kernel(inline=True)
def _launch(s: int, target: np.ndarray, key: np.uint64, seed: np.uint64, q0: np.ndarray,
            has_q0: bool, lib: np.ndarray, lib_idx: np.ndarray, n_lib: int,
            lib_best: np.ndarray, free: np.ndarray, box: np.ndarray, hop: float,
            around: np.ndarray, has_around: bool, u: np.ndarray, lanes: np.ndarray,
            flags: np.ndarray, ref0: np.ndarray, nf: int) -> None:
    """Start lane ``s`` (alive, its residual pending)."""
    ls = lanes[s]
    start(s, target, key, seed, q0, has_q0, lib, lib_idx, n_lib, lib_best, free, box, hop,
          around, has_around, u, ls[:nf])
    for i in range(nf):
        ls[nf + i] = ref0[i] if has_q0 else ls[i]
    flags[s, 1] = 1
    flags[s, 2] = 1


@kernel
def _finish(qfull: np.ndarray, q0: np.ndarray, has_q0: bool, max_jump: float,
            model: np.ndarray, pose: np.ndarray, j6: np.ndarray, out: np.ndarray, t: int,
            score: float, pe: float, ae: float, status: float, iterations: int,
            attempts: int) -> None:
    """Write the answer ``qfull[0]`` of target ``t`` and its figures into ``out[t]``; a
    solution farther than ``max_jump`` from ``q0`` is refused (``q0`` returned)."""
    dof = qfull.shape[1]
    jump = 0.0
    if has_q0:
        for i in range(dof):
            jump = max(jump, abs(qfull[0, i] - q0[i]))
        if status == 1.0 and jump > max_jump:
            for i in range(dof):
                qfull[0, i] = q0[i]
            status = 2.0
    none3, none4 = unwanted(pose)
    chain_pass(qfull, 0, model, 0, pose, j6, none3, none4, none3, 0)
    for i in range(dof):
        out[t, i] = qfull[0, i]
    out[t, dof + O_SCORE] = score
    out[t, dof + O_PE] = pe
    out[t, dof + O_AE] = ae
    out[t, dof + O_SIGMA] = sigma_min(j6[0])
    out[t, dof + O_STATUS] = status
    out[t, dof + O_ITER] = iterations
    out[t, dof + O_ATT] = attempts
    out[t, dof + O_JUMP] = jump


@kernel(inline=True)
def _verdict(out: np.ndarray, t: int, target: np.ndarray, model: np.ndarray,
             limits: np.ndarray, mode: int, q1: np.ndarray, pose: np.ndarray) -> None:
    """Column ``O_LIMITS`` of ``out[t]``: 1 when its ``q`` is within ``limits`` (dof, 2),
    0 when not, -1 when not finite; for a target out of reach (status -1, not tried) its
    errors become FK's of that ``q`` (:func:`r3kin.kernels.measure.measure_row`, the
    verdict's own measurement). ``q1`` (1, dof), ``pose`` (1, 4, 4): scratch."""
    dof = q1.shape[1]
    for i in range(dof):
        q1[0, i] = out[t, i]
    if finite_rows(q1):
        out[t, dof + O_LIMITS] = -1.0
        return
    if out[t, dof + O_STATUS] == -1.0:
        pe, ae, inside = measure_row(q1, 0, target, model, limits, mode, pose)
        out[t, dof + O_PE] = pe
        out[t, dof + O_AE] = ae
    else:
        inside = True
        for j in range(dof):
            if not (limits[j, 0] <= q1[0, j] <= limits[j, 1]):
                inside = False
    out[t, dof + O_LIMITS] = 1.0 if inside else 0.0


@kernel(nogil=True)
def solve_batch(targets: np.ndarray, q0: np.ndarray, model: np.ndarray, plan: np.ndarray,
                lib: np.ndarray, limits: np.ndarray, out: np.ndarray) -> None:
    """:func:`solve_target` for each of ``targets`` (N, 4, 4), one thread, and the
    verdict's measurements of each answer (:func:`_verdict`); ``q0`` (N, dof) or (1, 0)
    for none; ``limits`` (dof, 2); ``out`` (N, dof + OUT), C-contiguous (the inputs are
    copied when not: the solver reads data pointers); the solver's address is
    ``plan[PLAN - 1]`` (:func:`solver_address`). One target is N = 1; a large batch runs on
    parts in Python threads (:func:`r3kin.kernels.threads.split`: the kernel drops the
    GIL)."""
    if not out.flags.c_contiguous:
        raise ValueError("solve_batch writes `out` through its data pointer: C-contiguous")
    targets, q0 = np.ascontiguousarray(targets), np.ascontiguousarray(q0)  # (no copy when
    model, plan, lib = (np.ascontiguousarray(model), np.ascontiguousarray(plan),  # C)
                        np.ascontiguousarray(lib))
    lanes, jacs, flags, small, lib_idx, free = workspace(plan, lib)
    solver = int(plan[PLAN - 1])
    n = targets.shape[0]
    q1 = np.empty((1, out.shape[1] - OUT))
    pose = np.empty((1, 4, 4))
    for t in range(n):
        row = q0[min(t, q0.shape[0] - 1)]
        call(solver, (targets, n, t, row, row.shape[0], model, model.shape[0], plan,
                      plan.shape[0], lib, lib.shape[0], out, out.shape[1], lanes, jacs,
                      flags, small, lib_idx, free))
        _verdict(out, t, targets[t], model, limits, int(plan[5]), q1, pose)


_NATIVE: list[object] = []  # the compiled solve_target of this process


def solver_address() -> int:
    """The native address of :func:`solve_target` in this process (compiled, or loaded
    from the disk cache, on first use): the last slot of a plan's header. Raises
    :class:`~r3kin.kernels._jit.KernelCompileError` (one line) when numba cannot compile
    it."""
    if not _NATIVE:
        _NATIVE.append(c_kernel(SIGNATURE, solve_target, "solve_target"))
    return address_of(_NATIVE[0])
