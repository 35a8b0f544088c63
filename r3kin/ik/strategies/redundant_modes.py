"""Redundancy modes ``"nearest"`` and ``"ratio"`` of :mod:`r3kin.ik.strategies.redundant`: 1-D
searches over the held joint's value on grids of checked closed-form candidates
(:mod:`r3kin.ik.strategies.redundant_candidates`), a block of targets at a time.

* ``"nearest"``: the grid value of least ``|q - q0|`` at ``step``, refined by two local
  grids of 9 values to ``step / 64`` on the same branch.
* ``"ratio"``: per branch the roots of ``(v - h0) - ratio (o(v) - o0)`` over the held
  value ``v`` — bracketed on a grid, refined by Illinois false position; the root
  nearest ``q0`` within limits.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..reduction import Reduction
from .redundant_candidates import (
    BLOCK,
    Picked,
    candidates,
    checked,
    dist2,
    newton,
    only,
    window,
    window_grid,
    wrap_joint,
)
from .redundant_hold import closed_form

if TYPE_CHECKING:
    from ..model import Array
    from ..model import RobotModel as Robot


#: Largest number of false-position steps of the ratio root search (usually < 12).
BISECTIONS = 60


def nearest_mode(robot: Robot, red: Reduction, targets: Array, ref: Array, want: int | None,
                 step: float, opts: dict[str, Any]) -> Picked:
    """Redundancy ``"nearest"``: the grid value of least ``|q - ref|``, refined twice by
    a local grid of 9 values at an eighth of the spacing, on the same branch."""
    n, j = targets.shape[0], red.joint
    out = Picked.empty(n, robot.dof)
    for lo in range(0, n, BLOCK):
        sub = np.arange(lo, min(n, lo + BLOCK))
        hv = window_grid(robot, ref[sub, j], step)
        q, _, usable = candidates(robot, targets[sub], hv, ref[sub], **opts)
        out.take(sub, q, only(usable, want), dist2(q, ref[sub]))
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
            out.take(done, q, keep, dist2(q, ref[done]))
    return out


def ratio_mode(robot: Robot, red: Reduction, targets: Array, ref: Array, ratio: float,
               want: int | None, step: float, opts: dict[str, Any]) -> Picked:
    """Redundancy ``"ratio"``: per branch the roots of ``f(v) = (v - h0) - ratio (o(v) -
    o0)`` over the held value ``v`` (``o(v)``: the joint at the other end on that branch,
    ``h0``, ``o0``: their values in ``ref``), by sign changes on a grid and bisection;
    the root nearest ``ref`` within limits wins, searched within two steps of ``h0`` first,
    then over the whole range."""
    n, j, k = targets.shape[0], red.joint, red.other
    out = Picked.empty(n, robot.dof)

    def f(v: Array, qk: Array, r: Array) -> Array:
        # The other joint as it will be returned: the representative within its limits
        # nearest the reference (a jump of 2 pi where it leaves them is no root).
        x = wrap_joint(robot, k, qk, r[..., k])
        return (v - r[..., j]) - ratio * (x - r[..., k])

    def search(sub: Array, hv: Array) -> None:
        g = hv.shape[1]
        tk = np.repeat(targets[sub], g, axis=0)
        raw, ok = closed_form(robot, tk, hv.reshape(-1))
        if red.approximate:
            raw[ok] = newton(robot, raw[ok], np.repeat(tk, 8, axis=0)[ok.reshape(-1)])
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
                qm = newton(robot, qm, tg)
            fm = f(mid, qm[:, k], rr)
            same = np.sign(fm) == np.sign(fb)  # root in [a, mid]: b <- mid, halve f(a)
            a, fa, b, fb = (np.where(same, a, b), np.where(same, 0.5 * fa, fb),
                            mid, fm)
            done = (fm == 0.0) | ~live
            a, b = np.where(done, mid, a), np.where(done, mid, b)
        root = 0.5 * (a + b)
        raw, ok = closed_form(robot, tg, root)
        qc, _, usable = checked(robot, raw, ok, tg, rr, opts)
        qsel = qc[rows, bi]
        # A sign change across a jump of the branch (a singular crossing) is no root.
        good = only(usable, want)[rows, bi] & (np.abs(f(root, qsel[:, k], rr)) < 1e-9)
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
