"""Every closed-form candidate of a family checked, refined and deduplicated — one compiled
loop over the targets (N = 1 for a single target is the same code).

Per target and slot (branch order of :data:`r3kin.ik.families.BRANCHES`):

1. the family's angles ``theta`` become source values ``(theta - offset) * sign``, each
   rotary one shifted by 2 pi into the limits nearest ``ref`` (:func:`r3kin.kernels.limits.wrap`);
2. FK (:func:`r3kin.kernels.fk.chain_pass`) measures the position (m) and orientation (rad)
   errors, the pass resumed after the rows the slot's joints share with the previous
   pass (a wrist root after its twin: the wrist rows only; bit for bit a whole pass);
3. a near-solution (both errors below 1e-6) above :data:`POLISH_ABOVE` of the tolerances
   takes one damped Gauss-Newton step (kept only when it lowers the error); if still
   above, it is
   re-solved by the closed form of its own branch for the compensated target
   ``T* F(q)^-1 T*`` (kept when it lowers the error and stays within 0.1 rad) and polished
   by up to ``iterations`` more Gauss-Newton steps; a polish that moved more than 0.1 rad
   left its branch (not converged); a moved candidate is wrapped again and, if shifted,
   measured again;
4. ``conv``: errors within the tolerances; ``keep``: converged and not within
   ``dup_tol`` (rotary joints modulo 2 pi) of an earlier kept slot.

The entry points, :func:`one` for one target and :func:`batch`, serve every family: they
call the family's solver through its native address, a value of the packed setup
(:func:`r3kin.ik.families.dispatch.solve_family`), so they are compiled once, with no
family's code in them. They take the per-chain constants packed in one array
(:func:`pack`): numba's dispatch costs per argument.
"""

from __future__ import annotations

import math

import numpy as np

from ...kernels._jit import kernel
from ...kernels.fk import chain_pass, first_rows
from ...kernels.limits import keep_distinct, to_source_row, wrap_row
from ...kernels.lm import polish, polish_scratch
from ...kernels.measure import pose_ok
from ...kernels.rotation import Mat, log
from .dispatch import KINDS, address, solve_family

#: Family kinds by code (the ``kind`` argument of :func:`pack`).
KIND_CODES = {k: i for i, k in enumerate(KINDS)}

#: A root whose FK errors exceed this fraction of the tolerances is refined (step 3); one
#: within it is returned as the closed form gave it. The margin, 1 % of the tolerance
#: (1e-14 at 1e-12), is ~25x the difference between this FK's errors and Pinocchio's
#: (<= 4e-16 m / rad on the bundled arms' raw roots), so a root accepted here is within
#: the tolerance by any FK; a table that deviates slightly from its family (Kinova: axes
#: meeting within ~3e-12 m, raw roots off by up to 1.1e-12 m) is refined only where it
#: must be (3 % of the Kinova arm's roots at 1e-12; a 10 % margin refined 10 %).
POLISH_ABOVE = 0.99


@kernel(inline=True)
def _relative(pose: np.ndarray, t: np.ndarray, i: int) -> Mat:
    """``M = R* R^T`` of target ``t[i]`` and FK ``pose[0]`` (9-tuple, row-major)."""
    return (t[i, 0, 0] * pose[0, 0, 0] + t[i, 0, 1] * pose[0, 0, 1] + t[i, 0, 2] * pose[0, 0, 2],
            t[i, 0, 0] * pose[0, 1, 0] + t[i, 0, 1] * pose[0, 1, 1] + t[i, 0, 2] * pose[0, 1, 2],
            t[i, 0, 0] * pose[0, 2, 0] + t[i, 0, 1] * pose[0, 2, 1] + t[i, 0, 2] * pose[0, 2, 2],
            t[i, 1, 0] * pose[0, 0, 0] + t[i, 1, 1] * pose[0, 0, 1] + t[i, 1, 2] * pose[0, 0, 2],
            t[i, 1, 0] * pose[0, 1, 0] + t[i, 1, 1] * pose[0, 1, 1] + t[i, 1, 2] * pose[0, 1, 2],
            t[i, 1, 0] * pose[0, 2, 0] + t[i, 1, 1] * pose[0, 2, 1] + t[i, 1, 2] * pose[0, 2, 2],
            t[i, 2, 0] * pose[0, 0, 0] + t[i, 2, 1] * pose[0, 0, 1] + t[i, 2, 2] * pose[0, 0, 2],
            t[i, 2, 0] * pose[0, 1, 0] + t[i, 2, 1] * pose[0, 1, 1] + t[i, 2, 2] * pose[0, 1, 2],
            t[i, 2, 0] * pose[0, 2, 0] + t[i, 2, 1] * pose[0, 2, 1] + t[i, 2, 2] * pose[0, 2, 2])


@kernel(inline=True)
def _errors(pose: np.ndarray, t: np.ndarray, i: int) -> tuple[float, float]:
    """Position (m) and orientation (rad) errors of FK ``pose[0]`` against target ``t[i]``
    (the angle of :func:`r3kin.kernels.rotation.log`)."""
    ex = t[i, 0, 3] - pose[0, 0, 3]
    ey = t[i, 1, 3] - pose[0, 1, 3]
    ez = t[i, 2, 3] - pose[0, 2, 3]
    return math.sqrt(ex * ex + ey * ey + ez * ez), log(_relative(pose, t, i))[3]


@kernel(nrt=False)  # (allocates nothing: no reference counts per call, ~3 % of a batch)
def _measure(q: np.ndarray, model: np.ndarray, t: np.ndarray, i: int, pose: np.ndarray,
             pts: np.ndarray, rots: np.ndarray, none: np.ndarray, last: np.ndarray,
             first: np.ndarray) -> tuple[float, float]:
    """FK errors of ``q`` (1, dof) against ``t[i]``. The pass resumes after the rows that
    ``q`` shares with ``last`` (dof,), the configuration whose pass ``pts`` / ``rots`` hold
    (NaN: none), at the first row (``first``, :func:`~r3kin.kernels.fk.first_rows`) of a
    joint that differs: a wrist root after its twin recomputes the wrist rows only.
    ``last`` becomes ``q``. ``none`` (1, 0, 3): the Jacobian, not wanted (nor the
    directions: an empty view of ``pts``)."""
    start = model.shape[0] - 4
    for j in range(q.shape[1]):
        v = q[0, j]
        if v != last[j]:
            start = 0 if last[j] != last[j] else min(start, first[j])
            last[j] = v
    chain_pass(q, 0, model, 0, pose, none, pts, rots, pts[:, :0], start)
    return _errors(pose, t, i)


@kernel(inline=True)  # (into both entries)
def candidates(solver: int, h: np.ndarray, p: np.ndarray, home_t: np.ndarray,
               targets: np.ndarray, ref: np.ndarray, model: np.ndarray, joint: np.ndarray,
               rotary: np.ndarray, tol: np.ndarray, iterations: int, q: np.ndarray,
               conv: np.ndarray, perr: np.ndarray, aerr: np.ndarray,
               keep: np.ndarray, inside: np.ndarray, first: bool) -> None:
    """The checked candidates of ``targets`` (N, 4, 4) (TCP poses, m) into ``q``
    (N, 8, dof) source values, ``conv`` / ``keep`` / ``inside`` (``q`` within the limits)
    (N, 8) and the FK errors ``perr`` (m) / ``aerr`` (rad) (N, 8) of exactly the ``q``
    written (see the module docstring). ``first``: a target's slots after its first
    converged one within the limits are not worked out (``conv`` / ``keep`` / ``inside``
    False; what :func:`choose` without a reference needs).

    ``solver``: the family solver's address (:func:`r3kin.ik.families.dispatch.address`);
    ``h`` (6, 3), ``p`` (7, 3): the family's axes and offsets; ``home_t`` (3, 3): the
    TCP's home rotation transposed; ``ref`` (N or 1, dof);
    ``joint`` (4, dof): offset, sign, lower and upper limit; ``tol`` (3,): position,
    orientation and duplicate tolerances."""
    n = targets.shape[0]
    dof = q.shape[2]
    off, sign, lo, hi = joint[0], joint[1], joint[2], joint[3]
    ptol, rtol, dup = tol[0], tol[1], tol[2]
    fine_p, fine_r = POLISH_ABOVE * ptol, POLISH_ABOVE * rtol
    ft = np.empty((n, 4, 4))  # the family's targets: R* R_home^T, p*
    for i in range(n):
        for a in range(4):
            for b in range(4):
                ft[i, a, b] = targets[i, a, b]
        for a in range(3):
            for b in range(3):
                ft[i, a, b] = (targets[i, a, 0] * home_t[0, b] + targets[i, a, 1] * home_t[1, b]
                               + targets[i, a, 2] * home_t[2, b])
    theta = np.empty((n, 8, 6))
    exact = np.empty((n, 8), dtype=np.bool_)
    nobox = theta[:0, 0, :5]  # (no box of admitted angles: an empty view, no allocation)
    solve_family(solver, h, p, ft, theta, exact, nobox)
    # (an allocation costs ~80 ns, a view nothing: a single target's call is short)
    rows = np.empty((3, 1, dof))
    cur, orig, trial = rows[0], rows[1], rows[2]
    pose = np.empty((1, 4, 4))
    nrow = model.shape[0] - 3
    # The last pass's rows (:func:`_measure`), as views: the pass then has the argument
    # types of every other caller's (:func:`r3kin.kernels.fk.unwanted`), one compile.
    none = np.empty((1, 0, 3))
    pts = np.empty((1, nrow, 3))[:, :]
    rots = np.empty((1, nrow, 3, 3))[:, :]
    last = np.full(dof, np.nan)
    first_row = first_rows(model, dof)
    free = np.arange(dof)
    sc = polish_scratch(dof, dof)
    for i in range(n):
        ri = min(i, ref.shape[0] - 1)
        for s in range(8):
            to_source_row(theta[i, s], ref[ri], sign, off, rotary, lo, hi, orig[0])
            for j in range(dof):
                cur[0, j] = orig[0, j]
            pe, ae = _measure(cur, model, targets, i, pose, pts, rots, none, last, first_row)
            moved = False
            near = pe < 1e-6 and ae < 1e-6
            if (pe > fine_p or ae > fine_r) and near and iterations > 0:
                # First one Gauss-Newton step: a root off by the float noise of the closed
                # form or by the table's model mismatch (axes meeting within 1e-9 m, not
                # exactly) converges quadratically, at the cost of one FK with Jacobian.
                pe, ae, moved = polish(model, free, targets[i], cur[0], 1, fine_p, fine_r,
                                       np.inf, True, sc)
                if pe > fine_p or ae > fine_r:
                    # Still above (near a singular pose): the closed form of the branch
                    # for the compensated target T1 = A T*, A = R* R^T,
                    # p1 = A (p* - p) + p*, with (R, p) the FK of the original root.
                    _measure(orig, model, targets, i, pose, pts, rots, none, last, first_row)
                    am = np.empty((3, 3))
                    one_t = np.zeros((1, 4, 4))
                    one_th = np.empty((1, 8, 6))
                    one_ok = np.empty((1, 8), dtype=np.bool_)
                    for a in range(3):
                        for b in range(3):
                            am[a, b] = (targets[i, a, 0] * pose[0, b, 0]
                                        + targets[i, a, 1] * pose[0, b, 1]
                                        + targets[i, a, 2] * pose[0, b, 2])
                    for a in range(3):
                        for b in range(3):
                            one_t[0, a, b] = (am[a, 0] * ft[i, 0, b] + am[a, 1] * ft[i, 1, b]
                                              + am[a, 2] * ft[i, 2, b])
                        one_t[0, a, 3] = (am[a, 0] * (targets[i, 0, 3] - pose[0, 0, 3])
                                          + am[a, 1] * (targets[i, 1, 3] - pose[0, 1, 3])
                                          + am[a, 2] * (targets[i, 2, 3] - pose[0, 2, 3])
                                          + targets[i, a, 3])
                    one_t[0, 3, 3] = 1.0
                    solve_family(solver, h, p, one_t, one_th, one_ok, nobox)
                    to_source_row(one_th[0, s], ref[ri], sign, off, rotary, lo, hi, trial[0])
                    pc, ac = _measure(trial, model, targets, i, pose, pts, rots, none,
                                      last, first_row)
                    far = 0.0
                    for j in range(dof):
                        far = max(far, abs(trial[0, j] - orig[0, j]))
                    if pc + ac < pe + ae and far <= 0.1:
                        for j in range(dof):
                            cur[0, j] = trial[0, j]
                        pe, ae = pc, ac
                        moved = True
                    pe, ae, more = polish(model, free, targets[i], cur[0], iterations,
                                          fine_p, fine_r, np.inf, True, sc)
                    moved = moved or more
            ok = True
            if moved:
                far = 0.0
                for j in range(dof):
                    far = max(far, abs(cur[0, j] - orig[0, j]))
                ok = far <= 0.1  # a move of more than 0.1 rad left the branch
                if wrap_row(cur[0], ref[ri], lo, hi, rotary, -1):  # errors of the q written
                    pe, ae = _measure(cur, model, targets, i, pose, pts, rots, none, last,
                                      first_row)
            for j in range(dof):
                q[i, s, j] = cur[0, j]
            perr[i, s] = pe
            aerr[i, s] = ae
            conv[i, s] = ok and pe <= ptol and ae <= rtol
            within = True
            for j in range(dof):
                if not (lo[j] <= cur[0, j] <= hi[j]):
                    within = False
            inside[i, s] = within
            if first and conv[i, s] and within:
                for r in range(s + 1, 8):
                    conv[i, r] = False
                    inside[i, r] = False
                    perr[i, r] = np.inf
                    aerr[i, r] = np.inf
                break
        keep_distinct(q[i], conv[i], rotary, dup, keep[i])  # duplicates: slots in order


@kernel
def choose(q: np.ndarray, conv: np.ndarray, joint: np.ndarray, want: int, ref: np.ndarray,
           has_ref: bool, pick: np.ndarray, out: np.ndarray) -> int:
    """Per target, the slot of ``q`` (N, 8, dof) to return into ``pick`` (N,): converged,
    within the limits ``joint[2:4]`` (dof,), slot ``want`` only when ``want >= 0``, and
    nearest ``ref`` (N or 1, dof) in squared joint distance when ``has_ref`` (else the
    first such slot); -1 when none qualifies. ``out`` (N, dof): that slot's ``q`` (slot 0
    when none). Returns the number of targets without a slot."""
    missed = 0
    for i in range(q.shape[0]):
        ri = min(i, ref.shape[0] - 1)
        best = np.inf
        pick[i] = -1
        for s in range(8):
            if not conv[i, s] or (want >= 0 and s != want):
                continue
            inside = True
            cost = 0.0
            for j in range(q.shape[2]):
                v = q[i, s, j]
                if not (joint[2, j] <= v <= joint[3, j]):
                    inside = False
                    break
                if has_ref:
                    d = v - ref[ri, j]
                    cost += d * d
            if inside and cost < best:
                best = cost
                pick[i] = s
                if not has_ref:
                    break
        missed += pick[i] < 0
        for j in range(q.shape[2]):
            out[i, j] = q[i, max(pick[i], 0), j]
    return missed


# ---------------------------------------------------------------------------------------
# Entry points with few arguments: numba's dispatch costs ~0.2 us per array argument, so
# the per-chain constants travel in one packed array built once per chain (:func:`pack`).
# ---------------------------------------------------------------------------------------

#: Header of a packed setup: the family solver's address in this process (an integer
#: below 2**53, exact in a float), dof, duplicate tolerance (rad), largest accepted target
#: coordinate (m); then ``h`` (18), ``p`` (21), ``home_t`` (9), ``joint`` (4 dof) and the
#: rotary mask (dof, 1.0 / 0.0).
HEAD = 4


def pack(kind: int, h: np.ndarray, p: np.ndarray, home_t: np.ndarray, joint: np.ndarray,
         rotary: np.ndarray, dup: float, max_coordinate: float) -> np.ndarray:
    """The constants of :func:`candidates` for one chain as one float array (see
    :data:`HEAD`), the first argument of :func:`one` and :func:`batch`; ``kind`` the
    family's code (:data:`KIND_CODES`), whose solver's address it holds."""
    dof = joint.shape[1]
    solver = address(kind)  # (below 2**53: exact in a float, native.address_of)
    return np.ascontiguousarray(np.concatenate([
        [float(solver), float(dof), dup, max_coordinate], np.ravel(h), np.ravel(p),
        np.ravel(home_t), np.ravel(joint), np.asarray(rotary, dtype=float)]))


@kernel(inline=True)
def _unpack(pk: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                      np.ndarray]:
    """``(solver, h, p, home_t, joint, rotary)`` of a packed setup: the family solver's
    address and views, no copies (``rotary`` as 1.0 / 0.0)."""
    dof = int(pk[1])
    o = HEAD
    h = pk[o:o + 18].reshape((6, 3))
    p = pk[o + 18:o + 39].reshape((7, 3))
    home_t = pk[o + 39:o + 48].reshape((3, 3))
    joint = pk[o + 48:o + 48 + 4 * dof].reshape((4, dof))
    rotary = pk[o + 48 + 4 * dof:o + 48 + 5 * dof]
    return int(pk[0]), h, p, home_t, joint, rotary


#: The operations of the single-target entry :func:`one`: every solution of one target
#: (``ALL``), its first converged slot within the limits (``ONE``).
ALL, ONE = 0, 1


@kernel
def one(op: int, pk: np.ndarray, model: np.ndarray, t: np.ndarray, ptol: float, rtol: float,
        iterations: int, out: np.ndarray) -> tuple[int, float, float, bool]:
    """:func:`candidates` of one target ``t`` (4, 4) (tolerances ``ptol`` (m) / ``rtol``
    (rad), reference 0) for the packed setup ``pk`` (:func:`pack`), by ``op``:

    - ``ALL`` (``Robot.ik_all`` of one pose): the kept slots (converged, first of its
      duplicates), in slot order, into the first rows of ``out`` (8, dof + 2): ``q``
      (dof), position and orientation errors (m, rad). Returns ``(pattern, 0, 0,
      False)``, the slots' pattern ``sum(kept_s << s) + sum(inside_s << (8 + s))``
      (``inside``: ``q`` within the limits);
    - ``ONE`` (``Robot.ik`` without ``q0``, :func:`choose`): the first converged slot
      within the limits into ``out[0, :dof]`` (``out`` (1, dof + 2)) and the verdict of
      exactly that ``q``: ``(slot, position error, orientation error, within
      limits)``; slot -2: none qualifies (``out`` not written).

    Slot -1 (``out`` not written): ``t`` is not a valid pose
    (:func:`r3kin.kernels.measure.pose_ok`; the caller's checks name what is wrong).
    A kernel of its own beside :func:`batch` (eight arguments, not fourteen: numba's
    dispatch charges per argument, docs/kernels.md)."""
    if not pose_ok(t, pk[3]):
        return -1, 0.0, 0.0, False
    solver, h, p, home_t, joint, rotary = _unpack(pk)
    dof = joint.shape[1]
    tt = np.empty((1, 4, 4))
    for a in range(4):
        for b in range(4):
            tt[0, a, b] = t[a, b]
    tol = np.empty(3)
    tol[0], tol[1], tol[2] = ptol, rtol, pk[2]
    q = np.empty((1, 8, dof))
    flags = np.empty((3, 1, 8), dtype=np.bool_)
    errs = np.empty((2, 1, 8))
    conv, keep, inside, perr, aerr = flags[0], flags[1], flags[2], errs[0], errs[1]
    zero = np.zeros((1, dof))
    candidates(solver, h, p, home_t, tt, zero, model, joint, rotary, tol, iterations, q,
               conv, perr, aerr, keep, inside, op == ONE)
    if op == ONE:
        pick = np.empty(1, dtype=np.int64)
        if choose(q, conv, joint, -1, zero, False, pick, out):
            return -2, 0.0, 0.0, False
        s = pick[0]
        return s, perr[0, s], aerr[0, s], inside[0, s]
    row = 0
    code = 0
    for s in range(8):
        if not keep[0, s]:
            continue
        for j in range(dof):
            out[row, j] = q[0, s, j]
        out[row, dof] = perr[0, s]
        out[row, dof + 1] = aerr[0, s]
        code |= 1 << s
        if inside[0, s]:
            code |= 1 << (8 + s)
        row += 1
    return code, 0.0, 0.0, False


@kernel(nogil=True)
def batch(pk: np.ndarray, model: np.ndarray, targets: np.ndarray, ref: np.ndarray,
          ptol: float, rtol: float, iterations: int, q: np.ndarray, conv: np.ndarray,
          perr: np.ndarray, aerr: np.ndarray, keep: np.ndarray, inside: np.ndarray,
          first: bool) -> None:
    """:func:`candidates` of ``targets`` (N, 4, 4) with a packed setup ``pk``; ``ptol`` (m)
    / ``rtol`` (rad) the tolerances; ``first`` as for :func:`candidates`."""
    solver, h, p, home_t, joint, rotary = _unpack(pk)
    tol = np.empty(3)
    tol[0], tol[1], tol[2] = ptol, rtol, pk[2]
    candidates(solver, h, p, home_t, targets, ref, model, joint, rotary, tol, iterations,
               q, conv, perr, aerr, keep, inside, first)
