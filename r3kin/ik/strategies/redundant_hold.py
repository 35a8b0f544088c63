"""Redundancy ``"hold"`` of :mod:`r3kin.ik.strategies.redundant`: one compiled loop over the
targets.

Per target, in one kernel call (one target is N = 1; a large batch runs in pieces on
Python threads, :func:`r3kin.kernels.threads.split`: the kernel drops the GIL):

1. the references: ``q0`` when given, else the 4 seed-library configurations whose poses
   are nearest the target (:func:`r3kin.kernels.seeds.nearest`, numeric's search; the next three
   looked up only when the nearest fails); ``held`` (a ``fixed`` held joint) replaces the
   first reference's held value;
2. the tries, in order until one has a usable candidate: the held value of each reference
   with that reference (one try each), then held values ``step`` ever farther from the
   first reference's (``+k``, ``-k`` at level ``k``, clipped to the joint's window, cost
   ``1e4 |offset|`` added; not with ``held``);
3. per try the 8 closed-form candidates (:func:`r3kin.ik.families.held.held_row`), mapped
   into the limits nearest the reference, are checked cheapest first
   (:func:`r3kin.ik.strategies.redundant_check.verified`); the usable one of least
   ``|q - ref|^2 + cost`` wins, and a try stops where no later candidate can come nearer.

When ``1e4 step`` exceeds every possible ``|q - ref|^2`` (always at the default step),
every level's candidates cost more than any of the level before, so the levels are tried
one by one; otherwise two levels at a time, which gives the same answers.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ...chain import per_chain
from ...kernels import threads
from ...kernels._jit import entry_point, njit
from ...kernels.limits import copy_row, wrap_row
from ...kernels.lm import free_joints, polish_scratch
from ...kernels.measure import measure_row
from ...kernels.seeds import nearest
from .. import families, seed_library
from ..families.dispatch import address
from ..families.held import held_row
from ..families.held import scratch as held_scratch
from ..model import Array
from ..reduction import Reduction, reduction
from .redundant_check import inside, verified

if TYPE_CHECKING:
    from ..model import RobotModel as Robot


#: Seed-library references tried before the search over held values (nearest first).
SEEDS = 4
#: Cost added per radian of held-value offset from the first reference.
OFFSET_COST = 1e4
_N_CONST = 136  # floats of :func:`_pack` before the library
#: Slack (rad) of the limit test before a candidate is checked (what Newton may move it).
SLACK = 1e-3


def _mode(red: Reduction) -> int:
    """The reduction's ``mode`` of :func:`r3kin.ik.families.held.held_row`."""
    if red.middle:
        return 4
    return (0 if red.joint == 6 else 2) + (1 if red.backwards else 0)


@per_chain
def _pack(robot: Robot) -> tuple[Array, Array]:
    """The hold's constants as two arrays (each array argument costs dispatch time):
    floats ``geo`` — the six's family ``H``, ``P``, the held axis and point, the home tool
    pose, the six's home rotation, the joints' offset, sign, limits and rotary flags, the
    seed library's rotation scale, the six's box of admitted angles (per family axis
    offset, sign, limits, :data:`SLACK`: :func:`r3kin.ik.families._wrist.admits`), the
    library (:class:`r3kin.ik.seed_library.Library` ``flat``, the layout
    :func:`r3kin.kernels.seeds.nearest` searches), its configurations and the chain's FK
    model; ints — mode, the six's family solver (its address in this process,
    :func:`r3kin.ik.families.dispatch.address`), held joint, the six's order, the sizes of the flat
    library, of the library and of the model."""
    red = reduction(robot)
    assert red is not None
    ch = robot.chain
    lib = seed_library.library(robot, seed_library.LIBRARY_SIZE)
    lo, hi = robot.limits[:, 0], robot.limits[:, 1]
    order6 = list(red.order)
    offset, sign = np.asarray(ch.offset, float), np.asarray(ch.sign, float)
    geo = np.concatenate([
        red.family.H.ravel(), red.family.P.ravel(), red.h, red.o, red.m.ravel(),
        red.home[:3, :3].ravel(), offset, sign, lo, hi, np.asarray(robot.is_rotary, float),
        [lib.scale], np.column_stack([offset[order6], sign[order6], lo[order6], hi[order6],
                                      np.full(6, SLACK)]).ravel(),
        lib.flat, np.asarray(lib.q, float).ravel(), np.asarray(ch.model, float).ravel()])
    n_model, n_lib = ch.model.shape[0], lib.q.shape[0]
    assert geo.size == _N_CONST + lib.flat.size + 7 * n_lib + 10 * n_model
    ints = np.concatenate([[_mode(red), address(families.KINDS.index(red.kind)), red.joint],
                           red.order, [lib.flat.size, n_lib, n_model]])
    return np.ascontiguousarray(geo), np.ascontiguousarray(ints, dtype=np.int64)


@njit(cache=True)
def _views(geo, ints):
    """The named views of :func:`_pack`'s arrays."""
    n_flat, n_lib, n_model = ints[9], ints[10], ints[11]
    c = _N_CONST
    lib = geo[c:c + n_flat]
    c += n_flat
    lib_q = geo[c:c + 7 * n_lib].reshape((n_lib, 7))
    c += 7 * n_lib
    model = geo[c:c + 10 * n_model].reshape((n_model, 10))
    return (geo[0:18].reshape((6, 3)), geo[18:39].reshape((7, 3)),
            geo[39:42].reshape((1, 3)), geo[42:45].reshape((1, 3)),
            geo[45:61].reshape((4, 4)), geo[61:70].reshape((3, 3)), geo[70:77],
            geo[77:84], geo[84:91], geo[91:98], geo[98:105], geo[105], lib, lib,
            lib, lib, lib_q, geo[106:136].reshape((6, 5)), model)


@njit(cache=True, inline=True)  # (into the entry: its one call site)
def _try(solver, v, ints, model, target, vals, refs, pen, cnt, want, ptol, rtol, ws, out_q,
         out_e):
    """One try: the usable candidate of least ``|q - ref|^2 + pen`` over the held values
    ``vals[:cnt]`` (references ``refs``, costs ``pen``); returns its branch (-1: none),
    its values in ``out_q`` (7,), its errors in ``out_e`` (2,). ``solver``: the six's
    family solver (``ints[1]``)."""
    H, P, hj, oj, m, home_r, offset, sign, lo, hi, rotary = v[:11]
    mode, j = ints[0], ints[2]
    order = ints[3:9]
    free, sc, hsc, q8, ok8, cost, by_cost, qn = ws
    for a in range(cnt):
        held_row(mode, solver, H, P, hj, oj, m, home_r, order, j, offset, sign, target,
                 vals[a], q8, ok8, a, hsc, v[17])
    nc = cnt * 8
    live = 0
    for c in range(nc):
        cost[c] = np.inf
        a, s = c // 8, c % 8
        if not ok8[a, s] or (want >= 0 and s != want):
            continue
        q = q8[a, s]
        wrap_row(q, refs[a], lo, hi, rotary, j)
        if inside(q, lo, hi, SLACK):
            d = 0.0
            for k in range(7):
                d += (q[k] - refs[a, k]) ** 2
            cost[c] = d + pen[a]
            live += 1
    if live == 0:
        return -1
    idx = by_cost[:nc]  # the candidates by cost: insertion sort (nc <= 32; numpy's argsort
    for c in range(nc):  # of a small array is one too, and costs ~1.5 s to compile)
        x, m = cost[c], c
        while m > 0 and cost[idx[m - 1]] > x:
            idx[m] = idx[m - 1]
            m -= 1
        idx[m] = c
    best = np.inf
    branch = -1
    bound = 0.1 * math.sqrt(6.0) + 1e-9  # largest move of an accepted Newton
    for c in idx:
        d0 = cost[c]
        if not np.isfinite(d0):
            break
        if branch >= 0 and math.sqrt(d0) > math.sqrt(best) + bound:
            break
        a, s = c // 8, c % 8
        good, pe, ae = verified(model, free, target, q8[a, s], refs[a], lo, hi, rotary, j,
                                ptol, rtol, sc, qn)
        if not good or not inside(qn, lo, hi, 0.0):
            continue
        dd = pen[a]
        for k in range(7):
            dd += (qn[k] - refs[a, k]) ** 2
        if dd < best:
            best, branch = dd, s
            copy_row(qn, out_q)
            out_e[0], out_e[1] = pe, ae
    return branch


@njit(cache=True, inline=True)  # (into the entry)
def _rows(solver, geo, ints, targets, q0, held, want, step, ptol, rtol, first, last, out):
    """:func:`hold` for the targets ``first .. last - 1`` (module docstring)."""
    v = _views(geo, ints)
    model = v[18]
    lo, hi, lib, lib_q = v[8], v[9], v[12], v[16]
    j = ints[2]
    ws = (free_joints(7, j), polish_scratch(7, 6), held_scratch(v[1]), np.empty((4, 8, 7)),
          np.empty((4, 8), dtype=np.bool_), np.empty(32), np.empty(32, dtype=np.int64),
          np.empty(7))
    seeds = np.empty((SEEDS, 7))
    nbest = np.empty(SEEDS)
    near = np.empty(SEEDS, dtype=np.int64)
    vals = np.empty(4)
    refs = np.empty((4, 7))
    pen = np.empty(4)
    q = np.empty(7)
    err = np.empty(2)
    fixed = not np.isnan(held)
    for i in range(first, last):
        target = targets[i]
        out[i, 7] = -1.0
        if q0.shape[0] > 0:
            copy_row(q0[min(i, q0.shape[0] - 1)], seeds[0])
            ns = 1
        else:  # the nearest seed first: the next three only when it fails (same order)
            nearest(lib, target, 1, near, nbest)
            copy_row(lib_q[near[0]], seeds[0])
            ns = 1 if fixed else SEEDS
        if fixed:
            seeds[0, j] = held
        h0 = seeds[0, j]
        # The tries, in order: each reference's own held value (r < ns), then (not with
        # ``held``) the levels k = 1, 1 + per, ... of held values about h0.
        r, k, levels, per = 0, 1, 0, 1
        wlo, whi = lo[j], hi[j]
        prev_up, prev_down = h0, h0  # values tried already (their candidates failed)
        while True:
            cnt = 0
            if r < ns:
                if r == 1:
                    nearest(lib, target, SEEDS, near, nbest)
                    for a in range(1, SEEDS):
                        copy_row(lib_q[near[a]], seeds[a])
                vals[0], pen[0] = seeds[r, j], 0.0
                copy_row(seeds[r], refs[0])
                cnt = 1
            elif fixed:
                break
            else:
                if r == ns:  # the levels' window, count and stride
                    if whi - wlo > 2.0 * math.pi:  # one turn about h0
                        wlo, whi = max(wlo, h0 - math.pi), min(whi, h0 + math.pi)
                    levels = 2 * ((math.ceil(max(whi - h0, h0 - wlo) / step) + 1) // 2)
                    # every |q - ref|^2 of a candidate within the limits (+ SLACK) is
                    # below `spread`
                    spread = 0.0
                    for a in range(7):
                        d = max(hi[a] + SLACK, seeds[0, a]) - min(lo[a] - SLACK, seeds[0, a])
                        spread += d * d
                    per = 1 if OFFSET_COST * step > spread else 2  # levels per try
                    for a in range(4):
                        copy_row(seeds[0], refs[a])
                if k > levels:
                    break
                for lv in range(k, k + per):
                    for sgn in (1.0, -1.0):
                        off = step * lv * sgn
                        val = min(max(h0 + off, wlo), whi)
                        if per == 1:  # a clipped value tried before failed before
                            if val == (prev_up if sgn > 0 else prev_down):
                                continue
                            if sgn > 0:
                                prev_up = val
                            else:
                                prev_down = val
                        vals[cnt], pen[cnt] = val, OFFSET_COST * abs(off)
                        cnt += 1
                k += per
            r += 1
            if cnt == 0:
                continue
            b = _try(solver, v, ints, model, target, vals, refs, pen, cnt, want, ptol, rtol,
                     ws, q, err)
            if b >= 0:
                copy_row(q, out[i, :7])
                out[i, 7] = b
                break


#: The operations of :func:`run`: the hold of a range of targets, the hold of one target
#: with its verdict, the raw candidates (all branches, or ``WITHIN``: those that can be
#: within the limits).
HOLD, QUICK, RAW, WITHIN = 0, 1, 2, 3


@njit(cache=True, nogil=True)
def run(op, geo, ints, targets, q0, held, want, step, ptol, rtol, first, last, out, limits,
        values, q, ok):
    """The hold's one compiled entry, for every family (the six's solver ``ints[1]``; one
    kernel for every use: each kernel re-optimises the whole tree it links,
    docs/kernels.md). By ``op`` (the GIL released: :func:`hold` runs pieces in threads):

    - ``HOLD``: :func:`_rows` of ``targets[first:last]`` into ``out`` (N, 8); returns
      zeros;
    - ``QUICK``: :func:`hold` of ``targets[0]`` (``q0`` (0, 7), ``held`` NaN, ``want`` -1)
      into ``out`` (1, 8) and the verdict's measurement of the ``q`` found: (branch (-1:
      none), position error (m), orientation error (rad), within ``limits`` (dof, 2)) —
      :func:`r3kin.kernels.measure.measure_row`, the verdict's;
    - ``RAW`` / ``WITHIN``: :func:`held_row` of each target with its held value ``values``
      (K,) into ``q`` (K, 8, 7) and ``ok`` (K, 8) (see :func:`closed_form`); returns
      zeros."""
    solver = ints[1]
    if op >= RAW:
        v = _views(geo, ints)
        sc = held_scratch(v[1])
        for i in range(targets.shape[0]):
            held_row(ints[0], solver, v[0], v[1], v[2], v[3], v[4], v[5], ints[3:9], ints[2],
                     v[6], v[7], targets[i], values[i], q, ok, i, sc,
                     v[17] if op == WITHIN else v[17][:0])
        return 0, 0.0, 0.0, False
    _rows(solver, geo, ints, targets, q0, held, want, step, ptol, rtol, first, last, out)
    if op == HOLD:
        return 0, 0.0, 0.0, False
    branch = int(out[0, 7])
    if branch < 0:
        return branch, 0.0, 0.0, False
    pe, ae, within = measure_row(np.ascontiguousarray(out[:, :7]), 0, targets[0],
                                 _views(geo, ints)[18], limits, 0, np.empty((1, 4, 4)))
    return branch, pe, ae, within


def hold(robot: Robot, targets: Array, q0: Array | None, held: float | None,
         want: int | None, step: float, ptol: float, rtol: float) -> Array:
    """Redundancy ``"hold"`` (module docstring) of ``targets`` (N, 4, 4): (N, 8), per
    target ``q`` (7,) and the branch (-1: no usable candidate; ``q`` is then undefined).
    ``q0`` (dof,), (N, dof) or None; ``held`` a ``fixed`` value of the held joint."""
    geo, ints = _pack(robot)
    t = np.ascontiguousarray(targets, dtype=float)
    n = t.shape[0]
    refs = _NO_Q0 if q0 is None else np.ascontiguousarray(np.reshape(q0, (-1, 7)), dtype=float)
    out = np.empty((n, 8))
    args = (HOLD, geo, ints, t, refs, math.nan if held is None else float(held),  # one type
            -1 if want is None else int(want), float(step), float(ptol), float(rtol))
    limits = robot.limits
    # (in the caller when small)
    threads.split(n, lambda lo, hi: run(*args, lo, hi, out, limits, *_NO_RAW))
    return out


_NO_Q0 = np.empty((0, 7))
_NO_RAW = (np.empty(0), np.empty((0, 8, 7)), np.empty((0, 8), dtype=np.bool_))  # unused


def quick(robot: Robot, target: Array, step: float, ptol: float, rtol: float
          ) -> tuple[int, float, float, bool, Array]:
    """:func:`hold` of one C-contiguous float pose ``target`` (4, 4) without ``q0`` and the
    FK verdict of its answer in one compiled call: (branch (-1: none), position error (m),
    orientation error (rad), within the limits, ``q`` (7,))."""
    geo, ints = _pack(robot)
    out = np.empty((1, 8))
    args = (QUICK, geo, ints, target.reshape((1, 4, 4)), _NO_Q0, math.nan, -1, step, ptol,
            rtol, 0, 1, out, robot.limits, *_NO_RAW)
    call = _ENTRY.get("run")
    if call is None:
        call = _ENTRY["run"] = entry_point(run, *args)
    b, pe, ae, within = call(*args)
    return b, pe, ae, within, out[0, :7]


_ENTRY: dict[str, Any] = {}  # the entry's machine code, called directly by quick


def closed_form(robot: Robot, targets: Array, held: Array, within: bool = False
                ) -> tuple[Array, Array]:
    """Raw candidates ``(K, 8, 7)`` in source joint values (before wrapping and checking)
    of ``targets`` (K, 4, 4) with the held joint at source values ``held`` (K,) (or one
    value for all), and whether every subproblem had an exact root ``(K, 8)``
    (:func:`r3kin.ik.families.held.held_row`). ``within``: branches that cannot be within
    the limits (+ :data:`SLACK`) may be skipped (NaN, not exact), as the hold does."""
    if reduction(robot) is None:
        raise ValueError(f"robot {robot.name!r} has no closed-form reduction")
    geo, ints = _pack(robot)
    t = np.ascontiguousarray(targets, dtype=float)
    k = t.shape[0]
    q = np.empty((k, 8, 7))
    ok = np.empty((k, 8), dtype=np.bool_)
    values = np.require(np.broadcast_to(held, (k,)), dtype=float, requirements=("C", "W"))
    run(WITHIN if within else RAW, geo, ints, t, _NO_Q0, math.nan, -1, 0.0, 0.0, 0.0, 0, 0,
        _NO_OUT, robot.limits, values, q, ok)
    return q, ok


_NO_OUT = np.empty((0, 8))
