"""Checked closed-form candidates of :mod:`r3kin.ik.strategies.redundant` at given held values, and
the grids of held values the 1-D searches (``ik_all``, ``"nearest"``, ``"ratio"``) use.

The candidates of a (target, held value) pair come from the compiled closed form
(:func:`r3kin.ik.strategies.redundant_hold.closed_form`) and are checked by the hold's own compiled
check (:mod:`r3kin.ik.strategies.redundant_check`): wrapped into the limits nearest a reference,
made exact by Newton on the six free joints where needed, FK-checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ... import kernels
from ...chain import per_chain
from ...kernels.lm import polish_rows
from .. import seed_library
from ..dispatch import DEFAULT_ORIENTATION_TOL, DEFAULT_POSITION_TOL
from ..limits import wrap_into_limits
from ..reduction import reduction
from .redundant_check import NEWTON_STEPS, verify_batch
from .redundant_hold import closed_form

if TYPE_CHECKING:
    from ..model import Array
    from ..model import RobotModel as Robot


#: Default resolution (rad) of the self-motion grid.
STEP = math.radians(5.0)
#: Targets per block of a grid search (bounds memory: block * grid * 8 candidates).
BLOCK = 64


def newton(robot: Robot, q: Array, targets: Array) -> Array:
    """Up to :data:`.redundant_check.NEWTON_STEPS` Gauss-Newton steps on the six free joints
    of the rows of ``q`` (M, dof) whose error is within 1e-3 of their targets (M, 4, 4);
    the held joint keeps its value (:func:`r3kin.kernels.lm.polish_rows`)."""
    red = reduction(robot)
    assert red is not None
    f64 = np.ascontiguousarray
    out = np.empty((q.shape[0], robot.dof))
    kernel: Any = polish_rows  # a compiled dispatcher
    kernel(f64(robot.chain.model), red.joint, f64(q, dtype=float), f64(targets, dtype=float),
           NEWTON_STEPS, 1e-3, out)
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
    q, conv, usable = checked(robot, raw, ok, tk, rk, opts, inside_only)
    return (q.reshape(n, g, 8, robot.dof), conv.reshape(n, g, 8), usable.reshape(n, g, 8))


@per_chain
def _range(robot: Robot) -> tuple[float, float]:
    """The held joint's search range: its limits, cut to one turn (numeric's sampling box)."""
    red = reduction(robot)
    assert red is not None
    slo, shi = seed_library.sampling_box(robot)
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


def only(usable: Array, want: int | None) -> Array:
    """``usable`` (..., 8) restricted to branch ``want`` (all branches for None)."""
    if want is None:
        return usable
    return usable & (np.arange(8) == want)


def dist2(q: Array, ref: Array) -> Array:
    """Squared distance of candidates (N, G, 8, dof) to references (N, dof) or (N, G, dof)."""
    d = q - (ref[:, None, None, :] if ref.ndim == 2 else ref[:, :, None, :])
    return np.einsum("ngbd,ngbd->ngb", d, d)


@dataclass
class Picked:
    """Per-target answers being filled in: q (N, dof), branch (N,), found (N,)."""

    q: Array
    branch: Array
    found: Array

    @classmethod
    def empty(cls, n: int, dof: int) -> Picked:
        return cls(np.zeros((n, dof)), np.zeros(n, dtype=np.intp), np.zeros(n, dtype=bool))

    def take(self, rows: Array, q: Array, usable: Array, cost: Array) -> None:
        """Fill the targets ``rows`` that have a usable candidate among ``q``
        (N, G, 8, dof): the one of least ``cost`` (N, G, 8)."""
        n = q.shape[0]
        c = np.where(usable, cost, np.inf).reshape(n, -1)
        best = np.argmin(c, axis=1)
        fs = np.isfinite(c[np.arange(n), best])
        qs = q.reshape(n, -1, q.shape[-1])[np.arange(n), best]
        sel = rows[fs]
        self.q[sel], self.branch[sel], self.found[sel] = qs[fs], best[fs] % 8, True


def checked(robot: Robot, q: Array, ok: Array, targets: Array, ref: Array | None,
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
    """:func:`r3kin.ik.limits.wrap_into_limits` of ``q`` (M, dof), the held value kept as given."""
    j = reduction(robot).joint  # type: ignore[union-attr]
    out = wrap_into_limits(q, robot, ref)
    out[:, j] = q[:, j]  # not shifted by 2 pi
    return out


def wrap_joint(robot: Robot, k: int, v: Array, ref: Array) -> Array:
    """Values ``v`` of joint ``k`` (any shape) mapped as :func:`r3kin.ik.limits.wrap_into_limits`
    maps them, nearest ``ref`` (broadcast with ``v``)."""
    v, ref = np.broadcast_arrays(np.asarray(v, dtype=float), np.asarray(ref, dtype=float))
    flat = np.ascontiguousarray(v.reshape(-1, 1))
    out = np.empty_like(flat)
    f64 = np.ascontiguousarray
    kernels.wrap_batch(flat, f64(ref.reshape(-1, 1)), f64(robot.limits[k:k + 1, 0]),
                       f64(robot.limits[k:k + 1, 1]),
                       f64(robot.is_rotary[k:k + 1], dtype=float), out)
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
    own check (:func:`r3kin.ik.strategies.redundant_check.verify_batch`)."""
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
           f64(robot.limits[:, 1]), f64(robot.is_rotary, dtype=float), f64(q, dtype=float),
           f64(targets, dtype=float), refs, ptol, rtol, qp, good)
    return qp, good
