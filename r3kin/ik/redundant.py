"""Closed-form IK of 7-axis arms: one joint held, the other six in closed form.

The 3-D catch of a redundant arm has one free parameter (the self-motion). Where the
geometry allows it — read from the NVO table at mechanical zero, never from a robot's name —
r3kin reduces the catch to a closed-form 6R family of :mod:`r3kin.ik.families` and a 1-D
search over that parameter:

* **end-joint hold**: with the last joint (or the first) held at a value, the other six,
  read from the base or backwards from the tool, form a 6R family (three parallel axes, or
  a spherical wrist with a solvable shoulder). Panda- and xArm7-type arms (shoulder axes
  1-3 through one point, axes 5 and 6 meeting) qualify with joint 7 held and the six read
  backwards: their shoulder is then the "spherical wrist" of the reversed chain.
* **middle-joint hold** (iiwa-type): axes 1 and 2 meet and axes 5, 6, 7 meet; with joint 3
  held at ``t`` the six others are a spherical-shoulder arm whose axes 4-7 are turned by
  ``E3(t)`` (the rotation about joint 3's home axis line): ``E3(t) E4(q4) = E4'(q4) E3(t)``,
  so ``T* = E1 E2 E4' ... E7' (E3(t) M)``. The elbow (joint 4) by SP3, the shoulder by SP2,
  the wrist by Davenport angles; an arm per held value (:mod:`r3kin.ik.families.held`).

With an end joint held at NVO angle ``t`` (``E(t)``: the rotation about its home axis line,
``M``: the home tool pose) the six-axis target ``X`` is, for ``T* = E1 ... E7 M``::

    last held, forwards:   X = T* M^-1 E7(-t)        (X = E1 ... E6)
    last held, backwards:  X = E7(t) M T*^-1         (X = E6(-t6) ... E1(-t1))
    first held, forwards:  X = E1(-t) T*             (X = E2 ... E7 M)
    first held, backwards: X = M T*^-1 E1(t)         (X = E7(-t7) ... E2(-t2))

Redundancy (option ``redundancy``):

* ``"hold"`` (default): the held joint keeps its value in ``q0`` (without ``q0``: its value
  in the seed-library configuration whose pose is nearest the target, which also picks
  the branch), then the next three nearest seeds'. When no branch at that value is within
  the limits and FK-exact, values ``step`` (rad, default 5 deg) apart ever farther from it
  are tried over the joint's range (one turn about it where the limits span more), the
  nearest usable one wins. ``fixed={held joint: value}`` holds it at exactly that value
  (no search).
* ``"nearest"``: the self-motion value minimising ``|q - q0|`` (grid at ``step``, then two
  local grids refine it to ``step / 64``).
* ``"ratio"``: the paper's catch with a ratio of angular velocities: the held joint and the
  ``other`` joint (the one at the other end of the chain; joint 1 for a middle hold) move
  away from ``q0`` at the ratio ``ratio`` (held : other),
  ``t_h - t_h0 = ratio * (t_o - t_o0)``; solved per branch by brackets on a grid (within
  two steps of ``t_h0`` first, then the whole range) and Illinois false position, the
  root nearest ``q0`` within limits is taken.

``ik_all`` samples the self-motion at ``step``: every held value of the grid (and the
value in ``q0`` when given), up to 8 solutions each, labelled by the silhouette of the six
(shoulder / elbow / wrist, in the arm's own order) and ``info["held"]`` (joint, value).
Every answer is FK-checked (Newton steps on the six free joints first where its error is
above a quarter of the tolerances); targets no branch solves within the limits go to
:mod:`r3kin.ik.numeric`. See ``docs/ik-redundant.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from .. import kernels
from ..chain import per_chain
from . import analytic, families, numeric
from .dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    handed_to,
    register,
    solver_of,
)
from .families.held import held_kernel
from .names import Redundancy
from .options import Option
from .reduction import Reduction, distinct_slots
from .reduction import reduction as reduction  # public here too
from .redundant_one import hold_targets, newton_batch, verify_batch

if TYPE_CHECKING:
    from .model import RobotModel as Robot

#: Arrays of any dtype (float values, int indices, bool masks).
Array = NDArray[Any]

#: Default resolution (rad) of the self-motion grid.
STEP = math.radians(5.0)
#: Largest number of false-position steps of the ratio root search (usually < 12).
BISECTIONS = 60
#: Targets per block of the grid search (bounds memory: block * grid * 8 candidates).
BLOCK = 64
REDUNDANCY = ("hold", "nearest", "ratio")


# ---------------------------------------------------------------------------------------
# Detection
# ---------------------------------------------------------------------------------------


def _mode(red: Reduction) -> int:
    """The reduction's ``mode`` of :func:`r3kin.ik.families.held.held_kernel`."""
    if red.middle:
        return 4
    return (0 if red.joint == 6 else 2) + (1 if red.backwards else 0)


def closed_form(robot: Robot, targets: Array, held: Array) -> tuple[Array, Array]:
    """Raw candidates ``(K, 8, 7)`` in source joint values (before wrapping and polishing)
    of ``targets`` (K, 4, 4) with the held joint at source values ``held`` (K,), and
    whether every subproblem had an exact root ``(K, 8)`` (one compiled kernel,
    :mod:`r3kin.ik.families.held`)."""
    red = reduction(robot)
    if red is None:
        raise ValueError(f"robot {robot.name!r} has no closed-form reduction")
    ch = robot.chain
    t = np.ascontiguousarray(targets, dtype=float)
    k = t.shape[0]
    q = np.empty((k, 8, 7))
    ok = np.empty((k, 8), dtype=np.bool_)
    f64 = np.ascontiguousarray
    held_kernel(_mode(red), families.KINDS.index(red.kind), red.family.H, red.family.P,
                f64(red.h[None]), f64(red.o[None]), f64(red.m), f64(red.home[:3, :3]),
                np.asarray(red.order, dtype=np.int64), red.joint, f64(ch.offset, dtype=float),
                f64(ch.sign, dtype=float), t,
                f64(np.broadcast_to(held, (k,)), dtype=float), q, ok)
    return q, ok


def _newton(robot: Robot, q: Array, targets: Array) -> Array:
    """Up to :data:`r3kin.ik.redundant_one.NEWTON_STEPS` Gauss-Newton steps on the six free
    joints of the rows of ``q`` (M, dof) whose error is within 1e-3 of their targets
    (M, 4, 4); the held joint keeps its value (:func:`r3kin.ik.redundant_one.newton_batch`)."""
    red = reduction(robot)
    assert red is not None
    f64 = np.ascontiguousarray
    out = np.empty((q.shape[0], robot.dof))
    kernel: Any = newton_batch  # a compiled dispatcher
    kernel(f64(robot.chain.model), red.joint, f64(q, dtype=float), f64(targets, dtype=float),
           out)
    return out


def candidates(robot: Robot, targets: Array, held: Array, ref: Array | None = None,
               inside_only: bool = True, **opts: Any) -> tuple[Array, Array, Array]:
    """Checked candidates of ``targets`` (N, 4, 4) at held values ``held`` (N, G):
    ``q`` (N, G, 8, dof), converged (N, G, 8), usable = converged and within limits
    (N, G, 8); ``ref`` (N, dof) or (N, G, dof) picks the representatives modulo 2 pi;
    ``inside_only``: candidates outside the limits are not checked (not converged)."""
    n, g = held.shape
    tk = np.repeat(targets, g, axis=0)
    rk = None if ref is None else (ref.reshape(n * g, -1) if ref.ndim == 3 else
                                   np.repeat(ref, g, axis=0))
    raw, ok = closed_form(robot, tk, held.reshape(-1))
    q, conv, usable = _checked(robot, raw, ok, tk, rk, opts, inside_only)
    return (q.reshape(n, g, 8, robot.dof), conv.reshape(n, g, 8), usable.reshape(n, g, 8))


@per_chain
def _range(robot: Robot) -> tuple[float, float]:
    """The held joint's search range: its limits, cut to one turn (numeric's sampling box)."""
    red = reduction(robot)
    assert red is not None
    slo, shi = numeric._sampling_box(robot)
    return float(slo[red.joint]), float(shi[red.joint])


def window(robot: Robot, centre: Array) -> tuple[Array, Array]:
    """Per-target search interval ``(lo, hi)`` (N,) of the held joint around ``centre``
    (N,): its limits, or one turn about ``centre`` within them when they span more."""
    red = reduction(robot)
    assert red is not None
    lo, hi = robot.limits[red.joint]
    if hi - lo <= 2.0 * math.pi:
        return np.full(centre.shape, lo), np.full(centre.shape, hi)
    return np.maximum(lo, centre - math.pi), np.minimum(hi, centre + math.pi)


def window_grid(robot: Robot, centre: Array, step: float) -> Array:
    """Held values (N, G) at ``step`` over each target's :func:`window`, ends included."""
    lo, hi = window(robot, centre)
    count = max(2, math.ceil(float(np.max(hi - lo)) / step) + 1)
    return np.asarray(lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, count),
                      dtype=float)


def grid(robot: Robot, step: float = STEP) -> Array:
    """Held-joint values (source units) spread over its range at ``step`` (rad), ends
    included."""
    lo, hi = _range(robot)
    if not step > 0:
        raise ValueError(f"Expected a positive self-motion `step` (rad), got {step}")
    count = max(2, math.ceil((hi - lo) / step) + 1)
    return np.linspace(lo, hi, count)


# ---------------------------------------------------------------------------------------
# Selection
# ---------------------------------------------------------------------------------------


def _seeds(robot: Robot, targets: Array, k: int) -> Array:
    """The ``k`` seed-library configurations (N, k, dof) whose poses are nearest each
    target, nearest first."""
    lib = numeric._library(robot, numeric.LIBRARY_SIZE)
    return np.asarray(lib.q[numeric._nearest_seeds(lib, targets, k)], dtype=float)


def _pick(q: Array, usable: Array, cost: Array) -> tuple[Array, Array, Array]:
    """Per target the usable candidate of least cost among (G, 8): q (N, dof), the flat
    index over (G, 8) and whether one was found (N,)."""
    n = q.shape[0]
    c = np.where(usable, cost, np.inf).reshape(n, -1)
    best = np.argmin(c, axis=1)
    found = np.isfinite(c[np.arange(n), best])
    return q.reshape(n, -1, q.shape[-1])[np.arange(n), best], best, found


def _only(usable: Array, want: int | None) -> Array:
    """``usable`` (..., 8) restricted to branch ``want`` (all branches for None)."""
    if want is None:
        return usable
    return usable & (np.arange(8) == want)


def _dist2(q: Array, ref: Array) -> Array:
    """Squared distance of candidates (N, G, 8, dof) to references (N, dof) or (N, G, dof)."""
    d = q - (ref[:, None, None, :] if ref.ndim == 2 else ref[:, :, None, :])
    return np.einsum("ngbd,ngbd->ngb", d, d)


@dataclass
class _Picked:
    """Per-target answers being filled in: q (N, dof), branch (N,), found (N,)."""

    q: Array
    branch: Array
    found: Array

    @classmethod
    def empty(cls, n: int, dof: int) -> _Picked:
        return cls(np.zeros((n, dof)), np.zeros(n, dtype=np.intp), np.zeros(n, dtype=bool))

    def take(self, rows: Array, q: Array, usable: Array, cost: Array) -> None:
        """Fill the targets ``rows`` that have a usable candidate (least ``cost``)."""
        qs, ix, fs = _pick(q, usable, np.broadcast_to(cost, usable.shape))
        sel = rows[fs]
        self.q[sel], self.branch[sel], self.found[sel] = qs[fs], ix[fs] % 8, True


def _checked(robot: Robot, q: Array, ok: Array, targets: Array, ref: Array | None,
             opts: dict[str, Any], inside_only: bool = True) -> tuple[Array, Array, Array]:
    """Wrap the exact-root rows of ``q`` (K, 8, dof) into the limits (nearest ``ref``
    (K, dof)), make them exact and FK-check them against ``targets`` (K, 4, 4): ``q``,
    converged (K, 8), usable = converged and within limits (K, 8). Rows without an exact
    root are not converged; with ``inside_only`` neither are rows outside the limits (by
    more than Newton could move them) — they are not worked on."""
    k, dof = q.shape[0], robot.dof
    rows = np.flatnonzero(ok.reshape(-1))
    rk = None if ref is None else ref[rows // 8]
    q = q.reshape(k * 8, dof).copy()
    q[rows] = _wrapped(robot, q[rows], rk)
    if inside_only:
        near = _near_limits(robot, q[rows])
        rows = rows[near]
        rk = None if rk is None else rk[near]
    conv = np.zeros(k * 8, dtype=bool)
    if rows.size:
        q[rows], conv[rows] = _verify(robot, q[rows], targets[rows // 8], rk, opts)
    q = q.reshape(k, 8, dof)
    inside = np.all((q >= robot.limits[:, 0]) & (q <= robot.limits[:, 1]), axis=2)
    conv = conv.reshape(k, 8)
    return q, conv, inside & conv


def _wrapped(robot: Robot, q: Array, ref: Array | None) -> Array:
    """:func:`analytic.wrap_into_limits` of ``q`` (M, dof), the held value kept as given."""
    j = reduction(robot).joint  # type: ignore[union-attr]
    out = analytic.wrap_into_limits(q, robot, ref)
    out[:, j] = q[:, j]  # not shifted by 2 pi
    return out


def _wrap_joint(robot: Robot, k: int, v: Array, ref: Array) -> Array:
    """Values ``v`` of joint ``k`` (any shape) mapped as :func:`analytic.wrap_into_limits`
    maps them, nearest ``ref`` (broadcast with ``v``)."""
    v, ref = np.broadcast_arrays(np.asarray(v, dtype=float), np.asarray(ref, dtype=float))
    flat = np.ascontiguousarray(v.reshape(-1, 1))
    out = np.empty_like(flat)
    f64 = np.ascontiguousarray
    kernels.wrap_batch(flat, f64(ref.reshape(-1, 1)), f64(robot.limits[k:k + 1, 0]),
                       f64(robot.limits[k:k + 1, 1]), f64(robot.is_rotary[k:k + 1]), out)
    return out.reshape(v.shape)


def _near_limits(robot: Robot, q: Array) -> Array:
    """(M,) rows within the limits up to 1e-3 (what Newton could still move them by)."""
    return np.all((q >= robot.limits[:, 0] - 1e-3) & (q <= robot.limits[:, 1] + 1e-3),
                  axis=1)


def _verify(robot: Robot, q: Array, targets: Array, ref: Array | None,
            opts: dict[str, Any]) -> tuple[Array, Array]:
    """Make wrapped candidates ``q`` (M, dof) exact — Newton on the six free joints where
    the FK error is above a quarter of the tolerances (always, for an approximate
    geometry's first guesses) — and FK-check them against ``targets`` (M, 4, 4): ``q``
    and converged (M,) (within the tolerances, and not moved off the branch). The hold's
    own check (:func:`r3kin.ik.redundant_one.verify_batch`)."""
    ptol = float(opts.get("position_tol", DEFAULT_POSITION_TOL))
    rtol = float(opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL))
    red = reduction(robot)
    assert red is not None
    f64 = np.ascontiguousarray
    m = q.shape[0]
    refs = np.zeros((m, robot.dof)) if ref is None else f64(ref, dtype=float)
    qp = np.empty((m, robot.dof))
    good = np.empty(m, dtype=np.bool_)
    kernel: Any = verify_batch  # a compiled dispatcher
    kernel(f64(robot.chain.model), red.joint, f64(robot.limits[:, 0]),
           f64(robot.limits[:, 1]), f64(robot.is_rotary, dtype=np.bool_), f64(q, dtype=float),
           f64(targets, dtype=float), refs, ptol, rtol, qp, good)
    return qp, good


def _hold(robot: Robot, red: Reduction, targets: Array, q0: Array | None,
          held: float | None, want: int | None, step: float, opts: dict[str, Any]
          ) -> _Picked:
    """Redundancy ``"hold"`` (module docstring), one compiled loop over the targets
    (:func:`r3kin.ik.redundant_one.hold_targets`): the held value of ``q0`` (or ``held``);
    without ``q0`` the nearest seed's, then the next three seeds'; then values at
    ``step`` ever farther from the first, over the range, four per round."""
    n, j = targets.shape[0], red.joint
    out = _Picked.empty(n, robot.dof)
    first = _seeds(robot, targets, 1) if q0 is None else \
        np.array(np.broadcast_to(q0, (n, robot.dof)), dtype=float)[:, None, :]
    if held is not None:
        first = first.copy()
        first[:, 0, j] = held
    ptol = float(opts.get("position_tol", DEFAULT_POSITION_TOL))
    rtol = float(opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL))
    wlo, whi = window(robot, first[:, 0, j])

    def run(rows: Array, seeds: Array, count: int, rings: bool) -> None:
        b = np.empty(rows.size, dtype=np.int64)
        q = np.empty((rows.size, robot.dof))
        kernel: Any = hold_targets  # a compiled dispatcher
        kernel(*_one_args(robot), np.ascontiguousarray(targets[rows], dtype=float),
               np.ascontiguousarray(seeds, dtype=float), count,
               np.ascontiguousarray(wlo[rows]), np.ascontiguousarray(whi[rows]),
               float(step), rings, -1 if want is None else want, ptol, rtol, q, b)
        got = b >= 0
        out.q[rows[got]], out.branch[rows[got]], out.found[rows[got]] = q[got], b[got], True

    everyone = np.arange(n)
    run(everyone, first, 1, False)
    if held is not None:
        return out
    pending = np.flatnonzero(~out.found)
    if q0 is None and pending.size:  # the next three seeds (the first is the nearest)
        run(pending, _seeds(robot, targets[pending], 4)[:, 1:], 3, False)
        pending = np.flatnonzero(~out.found)
    if pending.size:  # rings about the first value
        run(pending, first[pending], 0, True)
    return out


def _nearest(robot: Robot, red: Reduction, targets: Array, ref: Array, want: int | None,
             step: float, opts: dict[str, Any]) -> _Picked:
    """Redundancy ``"nearest"``: the grid value of least ``|q - ref|``, refined twice by
    a local grid of 9 values at an eighth of the spacing, on the same branch."""
    n, j = targets.shape[0], red.joint
    out = _Picked.empty(n, robot.dof)
    for lo in range(0, n, BLOCK):
        sub = np.arange(lo, min(n, lo + BLOCK))
        hv = window_grid(robot, ref[sub, j], step)
        q, _, usable = candidates(robot, targets[sub], hv, ref[sub], **opts)
        out.take(sub, q, _only(usable, want), _dist2(q, ref[sub]))
        spacing = float(np.max(hv[:, 1] - hv[:, 0]))
        wlo, whi = window(robot, ref[:, j])
        for _ in range(2):
            spacing /= 8.0
            done = sub[out.found[sub]]
            if done.size == 0:
                break
            hv = np.clip(out.q[done, j, None] + spacing * np.arange(-4, 5),
                         wlo[done, None], whi[done, None])
            q, _, usable = candidates(robot, targets[done], hv, ref[done], **opts)
            keep = usable & (np.arange(8) == out.branch[done, None, None])
            out.take(done, q, keep, _dist2(q, ref[done]))
    return out


def _ratio(robot: Robot, red: Reduction, targets: Array, ref: Array, ratio: float,
           want: int | None, step: float, opts: dict[str, Any]) -> _Picked:
    """Redundancy ``"ratio"``: per branch the roots of ``f(v) = (v - h0) - ratio (o(v) -
    o0)`` over the held value ``v`` (``o(v)``: the joint at the other end on that branch,
    ``h0``, ``o0``: their values in ``ref``), by sign changes on a grid and bisection;
    the root nearest ``ref`` within limits wins, searched within two steps of ``h0`` first,
    then over the whole range."""
    n, j, k = targets.shape[0], red.joint, red.other
    out = _Picked.empty(n, robot.dof)

    def f(v: Array, qk: Array, r: Array) -> Array:
        # The other joint as it will be returned: the representative within its limits
        # nearest the reference (a jump of 2 pi where it leaves them is no root).
        x = _wrap_joint(robot, k, qk, r[..., k])
        return (v - r[..., j]) - ratio * (x - r[..., k])

    def search(sub: Array, hv: Array) -> None:
        g = hv.shape[1]
        tk = np.repeat(targets[sub], g, axis=0)
        raw, ok = closed_form(robot, tk, hv.reshape(-1))
        if red.approximate:
            raw[ok] = _newton(robot, raw[ok], np.repeat(tk, 8, axis=0)[ok.reshape(-1)])
        raw = raw.reshape(sub.size, g, 8, robot.dof)
        ok = ok.reshape(sub.size, g, 8)
        fv = f(hv[:, :, None], raw[..., k], ref[sub, None, None, :])
        change = ok[:, :-1] & ok[:, 1:] & (np.sign(fv[:, :-1]) != np.sign(fv[:, 1:])) \
            & (np.abs(fv[:, :-1] - fv[:, 1:]) < math.pi)  # not a 2 pi wrap of `other`
        ti, gi, bi = np.nonzero(change)  # brackets: (target, interval, branch)
        if ti.size == 0:
            return
        a, b = hv[ti, gi], hv[ti, gi + 1]
        fa, fb = fv[ti, gi, bi], fv[ti, gi + 1, bi]
        tg, rr, rows = targets[sub][ti], ref[sub][ti], np.arange(ti.size)
        # Illinois false position on every bracket at once (superlinear; bisection's
        # safety: the root stays bracketed).
        for _ in range(BISECTIONS):
            live = np.abs(b - a) > 1e-14
            if not live.any():
                break
            mid = np.where(fb != fa, b - fb * (b - a) / (fb - fa), 0.5 * (a + b))
            mid = np.where(live, mid, a)
            qm = closed_form(robot, tg, mid)[0][rows, bi]
            if red.approximate:
                qm = _newton(robot, qm, tg)
            fm = f(mid, qm[:, k], rr)
            same = np.sign(fm) == np.sign(fb)  # root in [a, mid]: b <- mid, halve f(a)
            a, fa, b, fb = (np.where(same, a, b), np.where(same, 0.5 * fa, fb),
                            mid, fm)
            done = (fm == 0.0) | ~live
            a, b = np.where(done, mid, a), np.where(done, mid, b)
        root = 0.5 * (a + b)
        raw, ok = closed_form(robot, tg, root)
        qc, _, usable = _checked(robot, raw, ok, tg, rr, opts)
        qsel = qc[rows, bi]
        # A sign change across a jump of the branch (a singular crossing) is no root.
        good = _only(usable, want)[rows, bi] & (np.abs(f(root, qsel[:, k], rr)) < 1e-9)
        cost = np.where(good, np.sum((qsel - rr) ** 2, axis=1), np.inf)
        for r in np.argsort(cost):  # nearest root first; each target takes its first
            t = sub[ti[r]]
            if not np.isfinite(cost[r]):
                break
            if not out.found[t]:
                out.q[t], out.branch[t], out.found[t] = qsel[r], bi[r], True

    # Near q0's held value first (a path's next step), then the whole range.
    wlo, whi = window(robot, ref[:, j])
    for lo in range(0, n, BLOCK):
        sub = np.arange(lo, min(n, lo + BLOCK))
        search(sub, np.clip(ref[sub, j, None] + step * np.arange(-2.0, 3.0),
                            wlo[sub, None], whi[sub, None]))
        sub = sub[~out.found[sub]]
        if sub.size:
            search(sub, window_grid(robot, ref[sub, j], step))
    return out


def solve_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                redundancy: str = "hold", step: float = STEP, ratio: float = 0.0,
                silhouette: str | None = None, mode: str = "pose",
                fixed: dict[str | int, float] | None = None, **options: Any) -> SolverOutput:
    """``N`` targets ``(N, 4, 4)``; ``q0`` ``(N, dof)``, ``(dof,)`` or None. Options:
    ``redundancy`` (module docstring), ``step`` (rad), ``ratio``, ``silhouette`` (a label
    of :data:`r3kin.ik.reduction.BRANCHES` in the arm's order), ``fixed`` (the held joint only).
    Targets no branch solves within limits go to :mod:`numeric` (not with a
    ``silhouette``)."""
    targets = np.asarray(targets, dtype=float)
    red = reduction(robot)
    assert red is not None
    held_fixed = _held_fixed(robot, red, fixed)
    opts = dict(options, mode=mode)
    if mode != "pose" or (fixed and held_fixed is None):
        return handed_to("numeric", numeric.solve_batch(robot, targets, q0, fixed=fixed,
                                                        **opts))
    if redundancy not in REDUNDANCY:
        raise ValueError(f"unknown redundancy {redundancy!r}; expected one of {REDUNDANCY}")
    want = None
    if silhouette is not None:
        if silhouette not in red.labels:
            raise ValueError(f"unknown silhouette {silhouette!r}; expected one of "
                             f"{red.labels}")
        want = red.labels.index(silhouette)
    n = targets.shape[0]
    if held_fixed is not None or redundancy == "hold":
        got = _hold(robot, red, targets, q0, held_fixed, want, step, opts)
    else:
        ref = _seeds(robot, targets, 1)[:, 0] if q0 is None else \
            np.array(np.broadcast_to(q0, (n, robot.dof)), dtype=float)
        got = (_nearest(robot, red, targets, ref, want, step, opts)
               if redundancy == "nearest" else
               _ratio(robot, red, targets, ref, float(ratio), want, step, opts))
    q, br, found = got.q, got.branch, got.found
    reasons = ["converged" if f else "" for f in found]
    iters = np.zeros(n, dtype=np.int64)
    miss = np.flatnonzero(~found)
    if miss.size and want is None and held_fixed is None and redundancy == "hold":
        numeric.fill_rows(robot, targets, q0, miss, q, iters, reasons, opts)
    else:
        for t in miss:
            reasons[t] = (f"no branch within limits with redundancy {redundancy!r}"
                          if held_fixed is None else
                          f"no branch within limits with {robot.joint_names[red.joint]} "
                          f"held at {held_fixed:g}")
        if miss.size:  # the start (or seed) as the answer the verdict then rejects
            q[miss] = (_seeds(robot, targets[miss], 1)[:, 0] if q0 is None else
                       np.broadcast_to(q0, (n, robot.dof))[miss])
    sil = [red.labels[b] if f else "" for b, f in zip(br, found)]
    out = SolverOutput(q=q, iterations=iters, reason=reasons,
                       info={"silhouette": sil, "held": robot.joint_names[red.joint]})
    handed = miss.size and want is None and held_fixed is None and redundancy == "hold"
    return handed_to("numeric", out, miss, n) if handed else out


def _held_fixed(robot: Robot, red: Reduction, fixed: dict[str | int, float] | None
                ) -> float | None:
    """The value ``fixed`` gives the held joint, when it names that joint only."""
    if not fixed or len(fixed) != 1:
        return None
    (key, value), = fixed.items()
    idx = robot.joint_names.index(key) if isinstance(key, str) and key in robot.joint_names \
        else key
    return float(value) if idx == red.joint else None


@per_chain
def _one_args(robot: Robot) -> tuple[Any, ...]:
    """The constant arguments of :func:`r3kin.ik.redundant_one.hold_round`."""
    red = reduction(robot)
    assert red is not None
    ch = robot.chain
    f64 = np.ascontiguousarray
    return (_mode(red), families.KINDS.index(red.kind), red.family.H, red.family.P,
            f64(red.h[None]), f64(red.o[None]), f64(red.m), f64(red.home[:3, :3]),
            np.asarray(red.order, dtype=np.int64), red.joint, f64(ch.offset, dtype=float),
            f64(ch.sign, dtype=float), f64(ch.model), f64(robot.limits[:, 0]),
            f64(robot.limits[:, 1]), f64(robot.is_rotary, dtype=np.bool_))


def solve_one(robot: Robot, target: Array, q0: Array | None = None, **options: Any
              ) -> SolverOutput:
    """One target ``(4, 4)``: :func:`solve_batch` with ``N = 1`` (its ``"hold"`` directly,
    without the batch's bookkeeping, when it finds a branch)."""
    options.pop("scalar", None)
    red = reduction(robot)
    assert red is not None
    target = np.asarray(target, float)
    fixed = options.get("fixed")
    held = _held_fixed(robot, red, fixed)
    if (options.get("mode", "pose") == "pose" and options.get("redundancy", "hold") == "hold"
            and (not fixed or held is not None)):
        sil = options.get("silhouette")
        if sil is not None and sil not in red.labels:
            raise ValueError(f"unknown silhouette {sil!r}; expected one of {red.labels}")
        want = None if sil is None else red.labels.index(sil)
        got = _hold(robot, red, target[None], None if q0 is None else
                    np.asarray(q0, float)[None], held, want, options.get("step", STEP),
                    options)
        if got.found[0]:
            return SolverOutput(q=got.q[0], iterations=0, reason="converged",
                                info={"silhouette": red.labels[int(got.branch[0])],
                                      "held": robot.joint_names[red.joint]})
    out = solve_batch(robot, np.asarray(target, float)[None],
                      None if q0 is None else np.asarray(q0, float)[None], **options)
    sil = out.info.get("silhouette")  # absent when numeric solved the target
    info = {"silhouette": "" if sil is None else sil[0]}
    if "held" in out.info:
        info["held"] = out.info["held"]
    return SolverOutput(q=out.q[0], iterations=int(out.iterations[0]), reason=out.reason[0],
                        info=info, solver=solver_of(out, 0))


def all_solutions(robot: Robot, target: Array, q0: Array | None = None, *,
                  step: float = STEP, **options: Any) -> list[SolverOutput]:
    """The self-motion of one target sampled at ``step`` (rad): at every held value of
    :func:`grid` (plus ``q0``'s), each converged branch (coinciding branches once, as in
    :func:`all_solutions_batch`), labelled; within limits or not."""
    red = reduction(robot)
    assert red is not None
    values = grid(robot, step)
    if q0 is not None:
        values = np.unique(np.append(values, float(np.asarray(q0)[red.joint])))
    t = np.asarray(target, float)[None]
    ref = None if q0 is None else np.asarray(q0, float)[None]
    q, conv, _ = candidates(robot, t, values[None], ref, inside_only=False, **options)
    keep = distinct_slots(q[0], conv[0], robot.is_rotary)  # branches that coincide: once
    name = robot.joint_names[red.joint]
    out = []
    for g, b in zip(*np.nonzero(keep)):
        out.append(SolverOutput(q=q[0, g, b], iterations=0, reason="converged",
                                info={"silhouette": red.labels[b],
                                      "branch": tuple(int(s) for s in red.branches[b]),
                                      "held": (name, float(values[g])),
                                      "structure": f"{red.kind} ({name} held)"}))
    return out


def all_solutions_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                        step: float = STEP, **options: Any) -> SolverOutput:
    """The self-motion of ``N`` targets ``(N, 4, 4)`` sampled at ``step`` in fixed slots:
    ``G`` held values of :func:`grid` times the 8 branches, ``q`` ``(N, G * 8, dof)``,
    slot labels ``"<silhouette> <joint>=<value>"``; ``q0`` picks representatives modulo
    2 pi. No loop over targets (blocks of :data:`BLOCK` bound the memory)."""
    red = reduction(robot)
    assert red is not None
    targets = np.asarray(targets, float)
    n, dof = targets.shape[0], robot.dof
    values = grid(robot, step)
    g = values.size
    ref = None if q0 is None else np.array(np.broadcast_to(q0, (n, dof)), dtype=float)
    q = np.empty((n, g, 8, dof))
    keep = np.zeros((n, g, 8), dtype=bool)
    for lo in range(0, n, BLOCK):
        sub = slice(lo, min(n, lo + BLOCK))
        m = targets[sub].shape[0]
        qs, conv, _ = candidates(robot, targets[sub], np.broadcast_to(values, (m, g)),
                                 None if ref is None else ref[sub], inside_only=False,
                                 **options)
        q[sub] = qs
        keep[sub] = distinct_slots(qs.reshape(m * g, 8, dof), conv.reshape(m * g, 8),
                                   robot.is_rotary).reshape(m, g, 8)
    name = robot.joint_names[red.joint]
    labels = tuple(f"{lab} {name}={v:+.4f}" for v in values for lab in red.labels)
    return SolverOutput(q=q.reshape(n, g * 8, dof), iterations=0, reason="converged",
                        info={"candidate": keep.reshape(n, g * 8), "labels": labels,
                              "branch": np.tile(red.branches, (g, 1)),
                              "held": (name, values),
                              "structure": f"{red.kind} ({name} held)"})


def _applies(robot: Robot) -> bool:
    return reduction(robot) is not None


#: The options of ``redundant``; besides these it takes numeric's, for the targets it hands
#: to ``numeric`` (no branch within limits, a mode other than ``pose``, ``fixed`` joints
#: other than the held one).
OPTIONS: dict[str, Option] = {
    "redundancy": Option("str", "hold", "how the redundancy is resolved", Redundancy),
    "step": Option("float", STEP, "grid step of the held joint's search (rad)"),
    "ratio": Option("float", 0.0, "redundancy='ratio': the ratio of the two joints"),
    "silhouette": Option("str", None, "one branch label (no numeric fallback)"),
    "fixed": Option("joint_values", None, "{joint: value}: the held joint at a value "
                    "(others: numeric)"),
    "scalar": Option("bool", True, "one target on Python floats (False: the numpy path)"),
}


register(Strategy(
    name="redundant",
    solve=solve_one,
    applies=_applies,
    batch=solve_batch,
    priority=55,
    description="7-axis arms whose six other axes have a closed form with the first or "
                "last joint held: closed form plus a 1-D search over the held joint",
    all_solutions=all_solutions,
    all_batch=all_solutions_batch,
    options={**numeric.OPTIONS, **OPTIONS},
))
