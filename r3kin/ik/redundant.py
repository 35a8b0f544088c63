"""Closed-form IK of 7-axis arms: one end joint held, the other six in closed form.

The 3-D catch of a redundant arm has one free parameter (the self-motion). Where the
geometry allows it — read from the NVO table at mechanical zero, never from a robot's name —
r3kin reduces the catch to the closed-form steps of :mod:`r3kin.ik.analytic` and a 1-D
search over that parameter: with the last joint (or the first) held at a value, the other
six axes, read from the base or backwards from the tool, form a 6-axis chain with a closed
form (three parallel axes, or three axes through one point). Panda- and xArm7-type arms
(shoulder axes 1-3 through one point, axes 5 and 6 meeting) qualify with joint 7 held and
the six read backwards: their shoulder is then the "spherical wrist" of the reversed chain.

With the held joint at NVO angle ``t`` (``E(t)``: the rotation about its home axis line,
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
  joint at the other end of the chain move away from ``q0`` at the ratio ``ratio``
  (held : other), ``t_h - t_h0 = ratio * (t_o - t_o0)``; solved per branch by brackets on a
  grid (within two steps of ``t_h0`` first, then the whole range) and Illinois false
  position, the root nearest ``q0`` within limits is taken.

``ik_all`` samples the self-motion at ``step``: every held value of the grid (and the
value in ``q0`` when given), up to 8 solutions each, labelled by the silhouette of the six
(shoulder / elbow / wrist, in the arm's own order) and ``info["held"]`` (joint, value).
Every answer is FK-checked (Newton steps on the six free joints first where its error is
above a quarter of the tolerances); targets no branch solves within the limits go to
:mod:`r3kin.ik.numeric`. See ``docs/ik-redundant.md``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..chain import per_chain
from ..rotation import r3
from . import _kernel, analytic, numeric
from .analytic import BRANCHES, Structure
from .dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    handed_to,
    register,
    solver_of,
)
from .names import Redundancy
from .options import Option

if TYPE_CHECKING:
    from .model import RobotModel as Robot

#: Arrays of any dtype (float values, int indices, bool masks).
Array = NDArray[Any]

#: Default resolution (rad) of the self-motion grid.
STEP = math.radians(5.0)
#: Looser geometric tolerance (m, and sine of an angle) for axes that meet or are parallel
#: only up to the rounding of the source (xArm's URDF writes pi/2 as 1.5708): the closed
#: form is then a first guess that :data:`NEWTON_STEPS` Gauss-Newton steps make exact.
APPROX_TOL = 1e-5
NEWTON_STEPS = 3
#: Largest number of false-position steps of the ratio root search (usually < 12).
BISECTIONS = 60
#: Held values times pending targets evaluated together per ring round of "hold".
RING_BATCH = 512
#: Targets per block of the grid search (bounds memory: block * grid * 8 candidates).
BLOCK = 64
REDUNDANCY = ("hold", "nearest", "ratio")


# ---------------------------------------------------------------------------------------
# Detection
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Reduction:
    """How a 7-axis chain reduces to a closed form.

    joint : index of the held joint (0 or 6); other : the joint at the other end.
    backwards : the six are read from the tool (their order reversed, axes negated).
    order : (6,) indices of the six joints in the order of ``st``'s axes.
    st : the closed-form structure of the six.
    h, o : (3,) the held joint's home axis direction and a point on it (m).
    m : (4, 4) the home tool pose of the seven.
    branches : (8, 3) silhouette signs (shoulder, elbow, wrist) of ``st``'s 8 branches
        in the arm's own order (reversed when ``backwards``).
    approximate : the geometry holds only to :data:`APPROX_TOL` (first guess + Newton).
    """

    joint: int
    other: int
    backwards: bool
    order: tuple[int, ...]
    st: Structure
    h: Array
    o: Array
    m: Array
    branches: Array
    approximate: bool = False

    minv: Array = field(default_factory=lambda: np.eye(4))  # (4, 4) inverse of m

    hx: Array = field(default_factory=lambda: np.zeros((3, 3)))  # [h]x
    hh: Array = field(default_factory=lambda: np.zeros((3, 3)))  # h h^T

    def __post_init__(self) -> None:
        object.__setattr__(self, "minv", np.linalg.inv(self.m))
        object.__setattr__(self, "hx", analytic._skew(self.h))
        object.__setattr__(self, "hh", np.outer(self.h, self.h))
        object.__setattr__(self, "labels", tuple(analytic._label(b) for b in self.branches))

    labels: tuple[str, ...] = ()  # silhouette labels of the 8 branches


def reduction(robot: Robot) -> Reduction | None:
    """The reduction of ``robot``'s chain, or None (see the module docstring)."""
    return _reduction(robot.chain)


@per_chain
def _reduction(chain: Any) -> Reduction | None:
    if chain.dof != 7 or not np.all(chain.is_rotary):
        return None
    h, o = analytic.home_axes(chain)
    m = analytic.home_pose(chain)
    for tol in (analytic.GEOMETRY_TOL, APPROX_TOL):
        for joint in (6, 0):
            rest = [j for j in range(7) if j != joint]
            for backwards in (False, True):
                order = rest[::-1] if backwards else rest
                home = m if (joint == 0 and not backwards) else np.eye(4)
                st = analytic.detect(-h[order] if backwards else h[order], o[order], home, tol)
                if st is not None:
                    br = BRANCHES[:, ::-1] if backwards else BRANCHES
                    return Reduction(joint, 6 - joint, backwards, tuple(order), st, h[joint],
                                     o[joint], m, br.copy(), tol > analytic.GEOMETRY_TOL)
    return None


# ---------------------------------------------------------------------------------------
# Candidates
# ---------------------------------------------------------------------------------------


def _held_pose(red: Reduction, t: Array) -> Array:
    """Rotations about the held joint's home axis line by NVO angles ``t`` (K,): (K, 4, 4)."""
    r = r3(np.broadcast_to(red.h, (t.shape[0], 3)), t)
    e = np.zeros((t.shape[0], 4, 4))
    e[:, :3, :3] = r
    e[:, :3, 3] = red.o - r @ red.o
    e[:, 3, 3] = 1.0
    return e


def inverse_poses(t: Array) -> Array:
    """Inverses (K, 4, 4) of rigid poses ``t`` (K, 4, 4)."""
    out = np.zeros_like(t)
    rt = np.swapaxes(t[:, :3, :3], 1, 2)
    out[:, :3, :3] = rt
    out[:, :3, 3] = -(rt @ t[:, :3, 3, None])[..., 0]
    out[:, 3, 3] = 1.0
    return out


def subtargets(red: Reduction, targets: Array, t: Array) -> Array:
    """The six-axis targets ``X`` (K, 4, 4) of ``targets`` (K, 4, 4) with the held joint at
    NVO angles ``t`` (K,) (the table in the module docstring)."""
    if red.joint == 6:
        if not red.backwards:
            return targets @ red.minv @ _held_pose(red, -t)
        return _held_pose(red, t) @ red.m @ inverse_poses(targets)
    if not red.backwards:
        return _held_pose(red, -t) @ targets
    return red.m @ inverse_poses(targets) @ _held_pose(red, t)


def closed_form(robot: Robot, targets: Array, held: Array) -> tuple[Array, Array]:
    """Raw candidates ``(K, 8, 7)`` in source joint values (before wrapping and polishing)
    of ``targets`` (K, 4, 4) with the held joint at source values ``held`` (K,), and
    whether every subproblem had an exact root ``(K, 8)``."""
    red = reduction(robot)
    if red is None:
        raise ValueError(f"robot {robot.name!r} has no closed-form reduction")
    ch = robot.chain
    j = red.joint
    t = held * ch.sign[j] + ch.offset[j]
    six, ok = analytic.closed_form_angles(red.st, subtargets(red, targets, t))
    theta = np.empty((*six.shape[:2], 7))
    theta[..., list(red.order)] = six
    theta[..., j] = t[:, None]
    q = (theta - ch.offset) * ch.sign
    q[..., j] = held[:, None]  # exactly the held value
    return q, ok


def _newton(robot: Robot, q: Array, targets: Array, above: float = 1e-15) -> Array:
    """Up to :data:`NEWTON_STEPS` Gauss-Newton steps on the six free joints of the rows of
    ``q`` (M, dof) whose error (largest component, m or rad) is within 1e-3 of their
    targets (M, 4, 4) and above ``above``; the held joint keeps its value."""
    return _kernel.gauss_newton(robot.chain, q, targets, NEWTON_STEPS, window=1e-3,
                                above=above, free=_free(robot))


@per_chain
def _free(robot: Robot) -> Array:
    """Indices of the six joints that are not held."""
    red = reduction(robot)
    assert red is not None
    return np.array([i for i in range(7) if i != red.joint])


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


def _near_limits(robot: Robot, q: Array) -> Array:
    """(M,) rows within the limits up to 1e-3 (what Newton could still move them by)."""
    return np.all((q >= robot.limits[:, 0] - 1e-3) & (q <= robot.limits[:, 1] + 1e-3),
                  axis=1)


def _verify(robot: Robot, q: Array, targets: Array, ref: Array | None,
            opts: dict[str, Any]) -> tuple[Array, Array]:
    """Make wrapped candidates ``q`` (M, dof) exact — Newton on the six free joints where
    the FK error is above a quarter of the tolerances (always, for an approximate
    geometry's first guesses) — and FK-check them against ``targets`` (M, 4, 4): ``q``
    and converged (M,) (within the tolerances, and not moved off the branch)."""
    ptol = opts.get("position_tol", DEFAULT_POSITION_TOL)
    rtol = opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL)
    _, perr, aerr = analytic.polish(robot, q, targets, 0)  # FK errors only
    qp = q.copy()
    need = np.flatnonzero(((perr > 0.25 * ptol) | (aerr > 0.25 * rtol))
                          & (perr < 1e-3) & (aerr < 1e-3))
    if need.size:
        qp[need] = _newton(robot, q[need], targets[need], 0.25 * min(ptol, rtol))
        _, perr[need], aerr[need] = analytic.polish(robot, qp[need], targets[need], 0)
    good = (perr <= ptol) & (aerr <= rtol)
    if need.size:  # a Newton that moved more than 0.1 rad left its branch
        good[need] &= np.max(np.abs(qp[need] - q[need]), axis=1) <= 0.1
        qp[need] = _wrapped(robot, qp[need], None if ref is None else ref[need])
    return qp, good


def _take_best(robot: Robot, out: _Picked, rows: Array, targets: Array, held: Array,
               ref: Array, want: int | None, penalty: Array | None, opts: dict[str, Any]
               ) -> None:
    """Fill ``out`` for the targets ``rows`` (M,) with their least-cost candidate that
    passes the FK check, among the held values ``held`` (M, G) x 8 branches; cost = the
    ``penalty`` (G,) of the held value + the squared distance to ``ref`` (M, dof) or
    (M, G, dof). Candidates are checked best first, in rounds of 1, 2, 4 ... per target
    (one check per target when the best one passes), not all of them."""
    m, g = held.shape
    dof = robot.dof
    tk = np.repeat(targets, g, axis=0)
    rk = ref.reshape(m * g, dof) if ref.ndim == 3 else np.repeat(ref, g, axis=0)
    raw, ok = closed_form(robot, tk, held.reshape(-1))
    if want is not None:
        ok = ok & (np.arange(8) == want)
    flat = raw.reshape(m * g * 8, dof)
    cand = np.flatnonzero(ok.reshape(-1))
    rc = rk[cand // 8]
    flat[cand] = _wrapped(robot, flat[cand], rc)
    cand = cand[_near_limits(robot, flat[cand])]
    d = flat[cand] - rk[cand // 8]
    cost = np.full(m * g * 8, np.inf)
    cost[cand] = np.einsum("ij,ij->i", d, d) + (
        0.0 if penalty is None else np.repeat(np.tile(penalty, m), 8)[cand])
    cost = cost.reshape(m, g * 8)
    order = np.argsort(cost, axis=1)
    pending = np.arange(m)
    lo, width = 0, 1
    while pending.size and lo < g * 8:
        idx = order[pending, lo:lo + width]  # (P, w) the next candidates of each target
        c = np.take_along_axis(cost[pending], idx, axis=1)
        live = np.isfinite(c)
        pi, ki = np.nonzero(live)
        if pi.size == 0:
            break
        slots = pending[pi] * g * 8 + idx[pi, ki]
        qv, good = _verify(robot, flat[slots], tk[slots // 8], rk[slots // 8], opts)
        good &= np.all((qv >= robot.limits[:, 0]) & (qv <= robot.limits[:, 1]), axis=1)
        best = np.full(live.shape, np.inf)
        best[pi[good], ki[good]] = c[pi[good], ki[good]]
        win = np.argmin(best, axis=1)
        done = np.isfinite(best[np.arange(pending.size), win])
        where = np.full(live.shape, -1)
        where[pi, ki] = np.arange(pi.size)
        for_t = where[np.flatnonzero(done), win[done]]
        t = rows[pending[done]]
        out.q[t], out.found[t] = qv[for_t], True
        out.branch[t] = idx[np.flatnonzero(done), win[done]] % 8
        pending = pending[~done & live.all(axis=1)]  # an inf cost: no candidates left
        lo, width = lo + width, width * 2


def _hold(robot: Robot, red: Reduction, targets: Array, q0: Array | None,
          held: float | None, want: int | None, step: float, opts: dict[str, Any]
          ) -> _Picked:
    """Redundancy ``"hold"`` (module docstring): the held value of ``q0`` (or ``held``);
    without ``q0`` the nearest seed's, then the next three seeds'; then values at
    ``step`` ever farther from the first, over the range: two rings per round, more as
    fewer targets are left (about :data:`RING_BATCH` candidates per round)."""
    n, j = targets.shape[0], red.joint
    out = _Picked.empty(n, robot.dof)
    seeds = _seeds(robot, targets, 1) if q0 is None else \
        np.array(np.broadcast_to(q0, (n, robot.dof)), dtype=float)[:, None, :]
    ref = seeds[:, 0]
    held0 = np.full(n, held) if held is not None else ref[:, j]
    _take_best(robot, out, np.arange(n), targets, held0[:, None], ref, want, None, opts)
    if held is not None:
        return out
    pending = np.flatnonzero(~out.found)
    more = _seeds(robot, targets[pending], 4) if q0 is None and pending.size else \
        np.zeros((pending.size, 1, robot.dof))
    for i in range(1, more.shape[1]):  # the next seeds, one at a time
        keep = ~out.found[pending]
        pending, more = pending[keep], more[keep]
        if pending.size == 0:
            break
        s = more[:, i]
        _take_best(robot, out, pending, targets[pending], s[:, j, None], s, want, None, opts)
    lo, hi = window(robot, held0)
    rings = math.ceil(float(np.max(np.maximum(hi - held0, held0 - lo))) / step)
    k = 1
    while k <= rings:
        pending = np.flatnonzero(~out.found)
        if pending.size == 0:
            break
        # As fewer targets are left, more rings per round (about RING_BATCH candidates):
        # the nearest usable value still wins, as ring by ring.
        width = max(2, min(rings - k + 1, RING_BATCH // (2 * pending.size)))
        ks = np.arange(k, k + width, dtype=float)
        off = step * np.stack([ks, -ks], axis=1).reshape(-1)
        k += width
        hv = np.clip(held0[pending, None] + off, lo[pending, None], hi[pending, None])
        _take_best(robot, out, pending, targets[pending], hv, ref[pending], want,
                   1e4 * np.abs(off), opts)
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
    klo, khi = robot.limits[k]
    two = 2.0 * math.pi

    def f(v: Array, qk: Array, r: Array) -> Array:
        # The other joint as it will be returned: the representative within its limits
        # nearest the reference (a jump of 2 pi where it leaves them is no root).
        x = qk + two * np.round((r[..., k] - qk) / two)
        x = np.where(x < klo, x + two * np.ceil((klo - x) / two), x)
        x = np.where(x > khi, x - two * np.ceil((x - khi) / two), x)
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
    of :data:`analytic.BRANCHES` in the arm's order), ``fixed`` (the held joint only).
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
        sub = numeric.solve_batch(robot, targets[miss], None if q0 is None else
                                  np.broadcast_to(q0, (n, robot.dof))[miss], **opts)
        q[miss] = sub.q
        iters[miss] = sub.iterations
        for i, t in enumerate(miss):
            reasons[t] = sub.reason[i] + " (numeric fallback)"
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


# ---------------------------------------------------------------------------------------
# One target in Python floats (numpy calls on (1, ...) arrays cost more than the arithmetic)
# ---------------------------------------------------------------------------------------


def _held_pose_one(red: Reduction, t: float) -> Array:
    c, s = math.cos(t), math.sin(t)
    r = c * np.eye(3) + s * red.hx + (1.0 - c) * red.hh
    e = np.eye(4)
    e[:3, :3] = r
    e[:3, 3] = red.o - r @ red.o
    return e


def _subtarget_one(red: Reduction, target: Array, t: float) -> Array:
    """:func:`subtargets` of one target (4, 4) at one NVO angle ``t``."""
    if red.joint == 6:
        if not red.backwards:
            return target @ red.minv @ _held_pose_one(red, -t)
        return _held_pose_one(red, t) @ red.m @ inverse_poses(target[None])[0]
    if not red.backwards:
        return _held_pose_one(red, -t) @ target
    return red.m @ inverse_poses(target[None])[0] @ _held_pose_one(red, t)


def _tries(robot: Robot, red: Reduction, target: Array, q0: Array | None,
           held: float | None, step: float
           ) -> Iterator[list[tuple[float, list[float], float]]]:
    """The rounds of :func:`_hold` for one target: lists of (held value, reference, cost
    added to the squared distance to the reference)."""
    if q0 is not None:
        seeds = [[float(v) for v in q0]]
    else:
        seeds = _seeds(robot, target[None], 4)[0].tolist()
    if held is not None:
        yield [(held, seeds[0], 0.0)]
        return
    for s in seeds:
        yield [(s[red.joint], s, 0.0)]
    h0 = seeds[0][red.joint]
    lo, hi = (float(x[0]) for x in window(robot, np.array([h0])))
    rings = math.ceil(max(hi - h0, h0 - lo) / step)
    for k in range(1, rings + 1, 2):
        offs = [k * step, -k * step, (k + 1) * step, -(k + 1) * step]
        yield [(min(max(h0 + o, lo), hi), seeds[0], 1e4 * abs(o)) for o in offs]


def _newton_one(ctx: Any, free: Array, q: list[float], tp: list[float],
                tr: list[list[float]]) -> list[float]:
    """:func:`_newton` of one configuration in Python floats (NumPy for the 7x7 solve)."""
    x = np.array(q)
    for _ in range(NEWTON_STEPS):
        e, jac, pe, ae = numeric._scalar_residual(ctx.prob, ctx.sk, x, tp, tr)
        if not (max(pe, ae) > 1e-16 and pe < 1e-3 and ae < 1e-3):
            break
        jf = jac[:, free]
        x[free] += np.linalg.solve(jf.T @ jf + 1e-14 * np.eye(6), jf.T @ e)
    return [float(v) for v in x]


def _solve_one_scalar(robot: Robot, red: Reduction, target: Array, q0: Array | None,
                      held: float | None, want: int | None, step: float,
                      opts: dict[str, Any]
                      ) -> tuple[list[float], int, tuple[float, float]] | None:
    """Redundancy ``"hold"`` of one target: (q, branch) of the first try with a usable
    candidate (the one nearest that try's reference), or None."""
    ctx = analytic._context(robot)
    closed = analytic._generated(red.st, "scalar")  # straight-line code, Python floats
    j, order = red.joint, red.order
    sj, oj = float(robot.chain.sign[j]), float(robot.chain.offset[j])
    tl = target.tolist()
    tp = [tl[0][3], tl[1][3], tl[2][3]]
    tr = [row[:3] for row in tl[:3]]
    ptol = opts.get("position_tol", DEFAULT_POSITION_TOL)
    rtol = opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL)
    bound = 0.1 * math.sqrt(7.0) + 1e-9  # largest move of an accepted polish
    for group in _tries(robot, red, target, q0, held, step):
        best: tuple[float, list[float], int, tuple[float, float]] | None = None
        for value, ref, penalty in group:
            t = value * sj + oj
            raw = []
            sub = _subtarget_one(red, target, t).tolist()
            for b, (six, ok) in enumerate(closed(sub, analytic.GEOMETRY_TOL)):
                if not ok or (want is not None and b != want):
                    continue
                theta = [0.0] * 7
                for i, a in zip(order, six):
                    theta[i] = a
                theta[j] = t
                q = [(a - o) * s for a, o, s in zip(theta, ctx.offset, ctx.sign)]
                q[j] = value
                q = analytic._wrap_one(q, ctx.lo, ctx.hi, ctx.rotary, ref)
                q[j] = value  # the held value as given, not shifted by 2 pi
                if all(lo - 1e-3 <= v <= hi + 1e-3 for v, lo, hi in zip(q, ctx.lo, ctx.hi)):
                    raw.append((sum((a - c) * (a - c) for a, c in zip(q, ref)), b, q))
            raw.sort(key=lambda c: c[0])
            for d0, b, q in raw:
                if best is not None and math.sqrt(d0 + penalty) > \
                        math.sqrt(best[0]) + bound:
                    break
                qp, pe, ae = analytic._check_one(ctx, q, tp, tr, 0, ptol, rtol)
                if (pe > 0.25 * ptol or ae > 0.25 * rtol) and pe < 1e-3 and ae < 1e-3:
                    qp = _newton_one(ctx, _free(robot), q, tp, tr)  # held joint kept
                    if max(abs(a - c) for a, c in zip(qp, q)) > 0.1:
                        continue  # Newton left the branch
                    qp = analytic._wrap_one(qp, ctx.lo, ctx.hi, ctx.rotary, ref)
                    qp[j] = q[j]
                    qp, pe, ae = analytic._check_one(ctx, qp, tp, tr, 0, ptol, rtol)
                if not (pe <= ptol and ae <= rtol):
                    continue
                if not all(lo <= v <= hi for v, lo, hi in zip(qp, ctx.lo, ctx.hi)):
                    continue
                d = sum((a - c) * (a - c) for a, c in zip(qp, ref)) + penalty
                if best is None or d < best[0]:
                    best = (d, list(qp), b, (pe, ae))
        if best is not None:
            return best[1], best[2], best[3]
    return None


def solve_one(robot: Robot, target: Array, q0: Array | None = None, *,
              scalar: bool = True, **options: Any) -> SolverOutput:
    """One target ``(4, 4)``: :func:`solve_batch` with ``N = 1``; redundancy ``"hold"`` in
    Python floats unless ``scalar`` is False (same schedule, same answer)."""
    red = reduction(robot)
    assert red is not None
    target = np.asarray(target, float)
    fixed = options.get("fixed")
    held = _held_fixed(robot, red, fixed)
    if (scalar and options.get("mode", "pose") == "pose"
            and options.get("redundancy", "hold") == "hold"
            and (not fixed or held is not None)):
        sil = options.get("silhouette")
        if sil is not None and sil not in red.labels:
            raise ValueError(f"unknown silhouette {sil!r}; expected one of {red.labels}")
        want = None if sil is None else red.labels.index(sil)
        got = _solve_one_scalar(robot, red, target, None if q0 is None else
                                np.asarray(q0, float), held, want,
                                options.get("step", STEP), options)
        if got is not None:
            return SolverOutput(q=np.array(got[0]), iterations=0, reason="converged",
                                measured=got[2],  # FK errors of exactly this q
                                info={"silhouette": red.labels[got[1]],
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
    :func:`grid` (plus ``q0``'s), each converged branch, labelled; within limits or not."""
    red = reduction(robot)
    assert red is not None
    values = grid(robot, step)
    if q0 is not None:
        values = np.unique(np.append(values, float(np.asarray(q0)[red.joint])))
    t = np.asarray(target, float)[None]
    ref = None if q0 is None else np.asarray(q0, float)[None]
    q, conv, _ = candidates(robot, t, values[None], ref, inside_only=False, **options)
    name = robot.joint_names[red.joint]
    out = []
    for g, b in zip(*np.nonzero(conv[0])):
        out.append(SolverOutput(q=q[0, g, b], iterations=0, reason="converged",
                                info={"silhouette": red.labels[b],
                                      "branch": tuple(int(s) for s in red.branches[b]),
                                      "held": (name, float(values[g])),
                                      "structure": f"{red.st.kind} ({name} held)"}))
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
        keep[sub] = analytic._first_distinct(qs.reshape(m * g, 8, dof),
                                             conv.reshape(m * g, 8),
                                             robot.is_rotary).reshape(m, g, 8)
    name = robot.joint_names[red.joint]
    labels = tuple(f"{lab} {name}={v:+.4f}" for v in values for lab in red.labels)
    return SolverOutput(q=q.reshape(n, g * 8, dof), iterations=0, reason="converged",
                        info={"candidate": keep.reshape(n, g * 8), "labels": labels,
                              "branch": np.tile(red.branches, (g, 1)),
                              "held": (name, values),
                              "structure": f"{red.st.kind} ({name} held)"})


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
