"""Every IK solution of 6-axis arms without a closed form, by a 1-D search over joint 1.

For a 6R chain whose axes 5 and 6 meet in a point ``P`` (or, read backwards from the tool,
whose axes 1 and 2 meet) but which has neither three parallel axes nor a spherical wrist,
the target fixes where ``P`` must be: ``p* = T* M^-1 P``. With joint 1 at a trial angle
``t``, joints 2-4 place ``P`` there in closed form when two of their axes are parallel or
meet (``"parallel-23"``, ``"intersect-12"``, ``"intersect-23"``, 1-based among joints
2-4: two roots each of two subproblems, 4 *position branches*). Joints 5 and 6 then have
to turn the remaining rotation ``G(t)``; they can only when the tool axis keeps its angle to
axis 5::

    f(t) = h5 . G(t) h6 - h5 . h6 = 0

so the solutions are the roots of ``f`` on each branch over one turn of joint 1: bracketed
on a grid of ``step`` (default 2 deg) and refined by false position, then joints 5 and 6 by
two rotation subproblems and a Newton step (FK-checked, like every r3kin answer). Up to 16
solutions (4 branches x roots), labelled ``"shoulder=± elbow=± root=k"``.

Not a proof of completeness: two roots closer than the grid step on one branch (a
tangency) can be missed; the tests compare with the generating configuration and with
multi-start ``numeric``. See ``docs/ik-general.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..chain import per_chain
from . import _kernel, analytic, numeric
from .analytic import _apply, _dot, _line_meet, _rot, _skew, _split, sp1, sp2, sp3, sp4
from .dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    handed_to,
    register,
    solver_of,
)
from .options import Option
from .redundant import inverse_poses

if TYPE_CHECKING:
    from .model import RobotModel as Robot

#: Arrays of any dtype (float values, int indices, bool masks).
Array = NDArray[Any]

STEP = math.radians(2.0)
#: Roots kept per position branch (solution slots: 4 branches x this).
ROOTS = 6
#: Golden-section steps locating the peak of a branch's slack between two samples.
GOLDEN = 40
#: Samples between the end of a branch and the last exact grid sample before it.
END_SAMPLES = 16
#: Samples of the fine grid laid over two coarse intervals around a suspicious sample.
FINE = 65
#: A branch whose slack comes within this of 0 between two samples is looked at closely.
NEAR_SLACK = 0.25
#: |f| below this with no sign change (two close roots?) is looked at closely.
NEAR_F = 0.05
#: False-position steps of the root refinement (the bracket shrinks superlinearly).
REFINE = 60
#: Bisection steps locating the end of a position branch (2 deg / 2^32 ~ 1e-11 rad).
BISECT = 32
NEWTON_STEPS = 3
BLOCK = 32  # targets per block of the grid (bounds memory: block x grid x 4 rows)


@dataclass(frozen=True, eq=False)
class Searchable:
    """A 6R chain read as ``h`` (6, 3), ``o`` (6, 3) (home axes and points on them, m) and
    home tool ``m`` (4, 4), forwards or ``backwards`` (axes reversed and negated, target
    ``M T*^-1``, home I); ``p`` (3,) the meeting point of axes 5 and 6; ``case`` how joints
    2-4 place it; ``c`` (3,) their meeting point (intersect cases)."""

    backwards: bool
    h: Array
    o: Array
    m: Array
    home: Array  # the robot's own home tool pose (4, 4)
    p: Array
    case: str
    c: Array
    kx: Array = field(default_factory=lambda: np.zeros((6, 3, 3)))
    ref5: Array = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "kx", np.array([_skew(k) for k in self.h]))
        object.__setattr__(self, "ref5", analytic._perp(self.h[5]))


def searchable(robot: Robot) -> Searchable | None:
    """The 1-D search form of ``robot``'s chain, or None (see the module docstring)."""
    return _searchable(robot.chain)


@per_chain
def _searchable(chain: Any) -> Searchable | None:
    if chain.dof != 6 or not np.all(chain.is_rotary):
        return None
    if analytic._structure_cached(chain) is not None:
        return None  # closed form: the analytic strategy
    h, o = analytic.home_axes(chain)
    m = analytic.home_pose(chain)
    tol = analytic.GEOMETRY_TOL
    for i in range(6):
        for j in range(i + 1, 6):
            if analytic._cross_norm(h[i], h[j]) < tol and analytic._on_line(o[j], o[i], h[i], tol):
                return None  # two joints on one axis line: fewer than 6 degrees of freedom
    for backwards in (False, True):
        hh, oo = (-h[::-1], o[::-1]) if backwards else (h, o)
        home = np.eye(4) if backwards else m
        p = _line_meet(oo[4], hh[4], oo[5], hh[5])
        if p is None:
            continue
        if analytic._cross_norm(hh[1], hh[2]) < tol and analytic._cross_norm(hh[2], hh[3]) > tol:
            return Searchable(backwards, hh, oo, home, m, p, "parallel-23", np.zeros(3))
        for case, (i, j) in (("intersect-12", (1, 2)), ("intersect-23", (2, 3))):
            c = _line_meet(oo[i], hh[i], oo[j], hh[j])
            if c is not None:
                return Searchable(backwards, hh, oo, home, m, p, case, c)
    return None


# ---------------------------------------------------------------------------------------
# f(t) on every position branch
# ---------------------------------------------------------------------------------------


def _slack(h: Array, k: Array, p: Array, d: Array) -> Array:
    """How far inside its range the cosine of the subproblem ``h . R3(k, a) p = d`` is
    (``1 - |cos|``, negative: no exact root; the quantity :func:`analytic.sp4` tests)."""
    kp = p @ k
    hk = _dot(h, k) if h.ndim > 1 else h @ k
    a_ = (_dot(h, p) if h.ndim > 1 else p @ h) - kp * hk
    b_ = _dot(h, np.cross(k, p))
    r = np.hypot(a_, b_)
    return np.where(r > analytic.GEOMETRY_TOL, 1.0 - np.abs(d - kp * hk) / np.where(
        r > analytic.GEOMETRY_TOL, r, 1.0), -1.0)


def _slack3(k: Array, p: Array, q: Array, d: Array) -> Array:
    """:func:`_slack` of :func:`analytic.sp3` ``|R3(k, a) p - q| = d``."""
    return _slack(q, k, p, 0.5 * (_dot(p, p) + _dot(q, q) - d * d))


def _position(s: Searchable, y: Array) -> tuple[Array, Array, Array, Array, Array]:
    """Joints 2-4 (NVO angles (4K,) each, branch order (shoulder, elbow)) placing ``p`` at
    ``y`` (K, 3), exactness and slack (the smaller of the two subproblems' :func:`_slack`)
    (4K,). Rows of branch b of target k at 4 k + b."""
    h, o, kx, p = s.h, s.o, s.kx, s.p
    k = y.shape[0]
    perm = np.arange(4 * k).reshape(k, 2, 2).transpose(0, 2, 1).reshape(-1)
    if s.case == "parallel-23":
        pb = np.broadcast_to(p - o[3], (k, 3))
        d3 = (y - o[3]) @ h[1]
        sl = _slack(np.broadcast_to(h[1], (k, 3)), h[3], pb, d3)
        a3, ok = sp4(h[1], h[3], kx[3], p - o[3], d3)
        a3, ok, y, sl = _split(a3, ok, y, sl)
        u = _apply(h[3], kx[3], a3, np.broadcast_to(p - o[3], (2 * k, 3))) + o[3]
        d1 = np.linalg.norm(u - o[2], axis=1)
        q1 = np.broadcast_to(o[2] - o[1], (2 * k, 3))
        sl = np.minimum(sl, _slack3(h[1], q1, y - o[1], d1))
        a1, ok1 = sp3(h[1], kx[1], o[2] - o[1], y - o[1], d1)
        a1, ok, y, u, a3, sl = _split(a1, ok & ok1, y, u, a3, sl)
        x = _apply(h[1], kx[1], -a1, y - o[1]) + o[1]
        a2 = sp1(h[2], kx[2], u - o[2], x - o[2])
        # order (joint-4 root, joint-2 root) -> (shoulder = joint 2, elbow = joint 4)
        return a1[perm], a2[perm], a3[perm], ok[perm], sl[perm]
    c = s.c
    if s.case == "intersect-12":
        pb = np.broadcast_to(p - o[3], (k, 3))
        cb = np.broadcast_to(c - o[3], (k, 3))
        dy = np.linalg.norm(y - c, axis=1)
        sl = _slack3(h[3], pb, cb, dy)
        a3, ok = sp3(h[3], kx[3], p - o[3], cb, dy)
        a3, ok, y, sl = _split(a3, ok, y, sl)
        u = _apply(h[3], kx[3], a3, np.broadcast_to(p - o[3], (2 * k, 3))) + o[3]
        sl = np.minimum(sl, _slack(np.broadcast_to(h[2], (2 * k, 3)), h[1], y - c,
                                   (u - c) @ h[2]))
        m1, a2, ok12 = sp2(h[1], kx[1], h[2], kx[2], y - c, u - c)
        ok, sl = np.repeat(ok & ok12, 2), np.repeat(sl, 2)
        a1, a2, a3 = -m1.reshape(-1), a2.reshape(-1), np.repeat(a3, 2)
        return a1[perm], a2[perm], a3[perm], ok[perm], sl[perm]
    # intersect-23: axes 3 and 4 (1-based) meet in c
    cb = np.broadcast_to(c - o[1], (k, 3))
    dp = np.full(k, np.linalg.norm(p - c))
    sl = _slack3(h[1], y - o[1], cb, dp)
    m1, ok = sp3(h[1], kx[1], y - o[1], cb, dp)
    m1, ok, y, sl = _split(m1, ok, y, sl)
    x = _apply(h[1], kx[1], m1, y - o[1]) + o[1]
    pc = np.broadcast_to(p - c, (2 * k, 3))
    sl = np.minimum(sl, _slack(np.broadcast_to(h[3], (2 * k, 3)), h[2], x - c, pc @ h[3]))
    m2, a3, ok23 = sp2(h[2], kx[2], h[3], kx[3], x - c, pc)
    ok, sl = np.repeat(ok & ok23, 2), np.repeat(sl, 2)
    return -np.repeat(m1, 2), -m2.reshape(-1), a3.reshape(-1), ok, sl


def _residual(s: Searchable, x: Array, t: Array) -> tuple[Array, Array, Array, Array]:
    """For six-axis targets ``x`` (K, 4, 4) and joint-1 angles ``t`` (K,): the angles of
    joints 1-4 (4K, 4) on the 4 branches, ``f`` (4K,), exactness and slack (4K,)."""
    h, o, kx = s.h, s.o, s.kx
    g = x[:, :3, :3] @ s.m[:3, :3].T  # rotation of E1 ... E6
    pstar = (g @ (s.p - s.m[:3, 3])[:, None])[..., 0] + x[:, :3, 3]
    y = _apply(h[0], kx[0], -t, pstar - o[0]) + o[0]
    a1, a2, a3, ok, sl = _position(s, y)
    t4 = np.repeat(t, 4)
    r = _rot(kx[0], t4) @ _rot(kx[1], a1) @ _rot(kx[2], a2) @ _rot(kx[3], a3)
    gg = np.swapaxes(r, 1, 2) @ np.repeat(g, 4, axis=0)  # R5 R6
    f = (gg @ h[5]) @ h[4] - float(h[4] @ h[5])
    return np.stack([t4, a1, a2, a3], axis=1), f, ok, sl


def _on_branch(s: Searchable, x: Array, branch: Array, t: Array
               ) -> tuple[Array, Array, Array, Array]:
    """:func:`_residual` of rows (M,) each on its own ``branch``: joints 1-4 (M, 4), f,
    exactness, slack (M,)."""
    a14, f, ok, sl = _residual(s, x, t)
    i = np.arange(t.shape[0]) * 4 + branch
    return a14[i], f[i], ok[i], sl[i]


def _wrist(s: Searchable, x: Array, a14: Array) -> Array:
    """Joints 5 and 6 (M, 2) for six-axis targets ``x`` (M, 4, 4) and joints 1-4 (M, 4)."""
    h, kx = s.h, s.kx
    g = x[:, :3, :3] @ s.m[:3, :3].T
    r = _rot(kx[0], a14[:, 0]) @ _rot(kx[1], a14[:, 1]) @ _rot(kx[2], a14[:, 2]) \
        @ _rot(kx[3], a14[:, 3])
    gg = np.swapaxes(r, 1, 2) @ g
    a4 = sp1(h[4], kx[4], np.broadcast_to(h[5], (x.shape[0], 3)), gg @ h[5])
    r5 = np.swapaxes(_rot(kx[4], a4), 1, 2) @ gg
    a5 = sp1(h[5], kx[5], np.broadcast_to(s.ref5, (x.shape[0], 3)), r5 @ s.ref5)
    return np.stack([a4, a5], axis=1)


def _sub_targets(s: Searchable, targets: Array) -> Array:
    if not s.backwards:
        return targets
    return s.home @ inverse_poses(targets)


# ---------------------------------------------------------------------------------------
# Roots
# ---------------------------------------------------------------------------------------


def _brackets(s: Searchable, x: Array, branch: Array, t: Array, f: Array, ok: Array,
              ) -> tuple[Array, Array, Array, Array, Array]:
    """Sign-change brackets of rows (M,) sampled at sorted angles ``t`` (M, G) with values
    ``f`` and exactness ``ok`` (M, G): between exact samples, and, where a branch ends
    between two samples, on samples from the last exact one to the end (found by
    bisection). Returns row, a, b, f(a), f(b)."""
    ri, gi = np.nonzero(ok[:, :-1] & ok[:, 1:] & (np.sign(f[:, :-1]) != np.sign(f[:, 1:])))
    row, a, b = [ri], [t[ri, gi]], [t[ri, gi + 1]]
    fa, fb = [f[ri, gi]], [f[ri, gi + 1]]
    ei, eg = np.nonzero(ok[:, :-1] != ok[:, 1:])
    if ei.size:
        first_ok = ok[ei, eg]
        inner = np.where(first_ok, t[ei, eg], t[ei, eg + 1])
        outer = np.where(first_ok, t[ei, eg + 1], t[ei, eg])
        end, _ = _branch_end(s, x[ei], branch[ei], inner, outer)
        # Near its end a branch moves like sqrt(end - t): samples even in sqrt(end - t)
        # (K + 1 from the end to the last exact grid sample) resolve roots close to it.
        u = np.linspace(0.0, 1.0, END_SAMPLES + 1) ** 2
        te = end[:, None] + (inner - end)[:, None] * u  # (E, K + 1), all on the branch
        fe = _on_branch(s, np.repeat(x[ei], u.size, axis=0), np.repeat(branch[ei], u.size),
                        te.reshape(-1))[1].reshape(te.shape)
        ci, ck = np.nonzero(np.sign(fe[:, :-1]) != np.sign(fe[:, 1:]))
        row.append(ei[ci])
        a.append(te[ci, ck])
        b.append(te[ci, ck + 1])
        fa.append(fe[ci, ck])
        fb.append(fe[ci, ck + 1])
    return (np.concatenate(row), np.concatenate(a), np.concatenate(b),
            np.concatenate(fa), np.concatenate(fb))


def _suspicious(f: Array, ok: Array, sl: Array) -> tuple[Array, Array, Array, Array]:
    """Interior samples near which the coarse grid may hide roots: ``(row, g)`` where a
    branch comes close to existing between two samples (a local maximum of the slack,
    below 0 but above -:data:`NEAR_SLACK`), and ``(row, g)`` where ``|f|`` has a local
    minimum below :data:`NEAR_F` on exact samples without a sign change (two close roots,
    or roots just before the branch ends)."""
    c, lft, rgt = slice(1, -1), slice(None, -2), slice(2, None)
    window = (~ok[:, c] & (sl[:, c] >= sl[:, lft]) & (sl[:, c] >= sl[:, rgt])
              & (sl[:, c] > -NEAR_SLACK))
    af = np.where(ok, np.abs(f), np.inf)
    same = (~ok[:, lft] | (np.sign(f[:, lft]) == np.sign(f[:, c]))) & \
        (~ok[:, rgt] | (np.sign(f[:, c]) == np.sign(f[:, rgt])))
    dip = ok[:, c] & (af[:, c] <= af[:, lft]) & (af[:, c] <= af[:, rgt]) & \
        (af[:, c] < NEAR_F) & same
    wi, wg = np.nonzero(window)
    di, dg = np.nonzero(dip)
    return wi, wg + 1, di, dg + 1


def _window(s: Searchable, x: Array, branch: Array, lo: Array, hi: Array
            ) -> tuple[Array, Array, Array, Array]:
    """The largest slack of rows' branches over ``[lo, hi]`` (golden-section search): a
    3-sample grid (M, 3) ``lo, t_max, hi`` with its f and exactness, for :func:`_brackets`
    (which finds where the window opens and closes and the roots in it)."""
    inv = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo.copy(), hi.copy()
    c1, c2 = b - inv * (b - a), a + inv * (b - a)
    s1, s2 = _on_branch(s, x, branch, c1)[3], _on_branch(s, x, branch, c2)[3]
    for _ in range(GOLDEN):
        left = s1 >= s2  # the maximum is in [a, c2]
        b = np.where(left, c2, b)
        a = np.where(left, a, c1)
        c1n, c2n = b - inv * (b - a), a + inv * (b - a)
        new = np.where(left, c1n, c2n)
        sn = _on_branch(s, x, branch, new)[3]
        c1, c2 = np.where(left, c1n, c2), np.where(left, c1, c2n)
        s1, s2 = np.where(left, sn, s2), np.where(left, s1, sn)
    mid = 0.5 * (a + b)
    t = np.stack([lo, mid, hi], axis=1)
    _, f, ok, _ = _on_branch(s, np.repeat(x, 3, axis=0), np.repeat(branch, 3), t.reshape(-1))
    return t, f.reshape(-1, 3), ok.reshape(-1, 3), mid


def _branch_end(s: Searchable, x: Array, branch: Array, inner: Array, outer: Array
                ) -> tuple[Array, Array]:
    """Where each branch (index ``branch`` (M,)) of targets ``x`` (M, 4, 4) stops having an
    exact position root between joint-1 angles ``inner`` (exact) and ``outer`` (not), by
    bisection to ~1e-11 rad: the last exact angle and ``f`` there."""
    for _ in range(BISECT):
        mid = 0.5 * (inner + outer)
        good = _on_branch(s, x, branch, mid)[2]
        inner, outer = np.where(good, mid, inner), np.where(good, outer, mid)
    return inner, _on_branch(s, x, branch, inner)[1]


def _refine(s: Searchable, x: Array, branch: Array, a: Array, b: Array, fa: Array,
            fb: Array) -> Array:
    """Roots (M,) of the brackets ``[a, b]`` (f(a), f(b) of opposite signs) of rows on their
    branches, by Illinois false position on all at once."""
    for _ in range(REFINE):
        live = np.abs(b - a) > 1e-15
        if not live.any():
            break
        mid = np.where(live & (fb != fa), b - fb * (b - a) / (fb - fa), 0.5 * (a + b))
        fm = _on_branch(s, x, branch, mid)[1]
        same = np.sign(fm) == np.sign(fb)
        a, fa = np.where(same, a, b), np.where(same, 0.5 * fa, fb)
        b, fb = mid, fm
        a = np.where(fm == 0.0, mid, a)
    return 0.5 * (a + b)


def raw_solutions(robot: Robot, targets: Array, step: float = STEP) -> tuple[Array, Array]:
    """Unpolished solutions of ``targets`` (N, 4, 4): source joint values
    ``(N, 4 * ROOTS, 6)`` in slots (branch, root in order of joint 1) and which slots hold
    one ``(N, 4 * ROOTS)``."""
    s = searchable(robot)
    if s is None:
        raise ValueError(f"robot {robot.name!r} has no 1-D search form")
    targets = np.asarray(targets, float)
    n = targets.shape[0]
    out = np.zeros((n, 4, ROOTS, 6))
    have = np.zeros((n, 4, ROOTS), dtype=bool)
    grid = np.linspace(-math.pi, math.pi, max(8, math.ceil(2 * math.pi / step)) + 1)
    g = grid.size
    x_all = _sub_targets(s, targets)
    for lo in range(0, n, BLOCK):
        sub = np.arange(lo, min(n, lo + BLOCK))
        m = sub.size
        x = x_all[sub]
        _, f, ok, sl = _residual(s, np.repeat(x, g, axis=0), np.tile(grid, m))
        # rows (target, branch) over the grid
        f, ok, sl = (v.reshape(m, g, 4).transpose(0, 2, 1).reshape(m * 4, g)
                     for v in (f, ok, sl))
        rt, rb = np.repeat(np.arange(m), 4), np.tile(np.arange(4), m)
        row, a, b, fa, fb = _brackets(s, x[rt], rb, np.broadcast_to(grid, (m * 4, g)), f, ok)
        tgt, br = rt[row], rb[row]
        wi, wg, di, dg = _suspicious(f, ok, sl)
        extra = []
        if wi.size:  # a window between two samples: where its slack peaks
            tw, fw, okw, _ = _window(s, x[rt[wi]], rb[wi], grid[wg - 1], grid[wg + 1])
            extra.append((wi, tw, fw, okw))
        if di.size:  # a fine grid over the two intervals around a dip of |f|
            fine = grid[dg - 1, None] + (grid[dg + 1] - grid[dg - 1])[:, None] * \
                np.linspace(0.0, 1.0, FINE)
            _, f2, ok2, _ = _on_branch(s, np.repeat(x[rt[di]], FINE, axis=0),
                                       np.repeat(rb[di], FINE), fine.reshape(-1))
            extra.append((di, fine, f2.reshape(-1, FINE), ok2.reshape(-1, FINE)))
        for ri, tt, ff, oo in extra:
            r2, a2, b2, fa2, fb2 = _brackets(s, x[rt[ri]], rb[ri], tt, ff, oo)
            tgt = np.concatenate([tgt, rt[ri][r2]])
            br = np.concatenate([br, rb[ri][r2]])
            a, b = np.concatenate([a, a2]), np.concatenate([b, b2])
            fa, fb = np.concatenate([fa, fa2]), np.concatenate([fb, fb2])
        if tgt.size == 0:
            continue
        root = _refine(s, x[tgt], br, a, b, fa, fb)
        a14, _, okr, _ = _on_branch(s, x[tgt], br, root)
        ang = np.concatenate([a14, _wrist(s, x[tgt], a14)], axis=1)
        # slot: k-th distinct root of (target, branch) in order of joint 1
        key = tgt * 4 + br
        order = np.lexsort((root, key))
        key, tgt, br, ang, okr, root = (v[order] for v in (key, tgt, br, ang, okr, root))
        new = np.r_[True, (key[1:] != key[:-1]) | (np.abs(np.diff(root)) > 1e-9)]
        key, tgt, br, ang, okr = key[new], tgt[new], br[new], ang[new], okr[new]
        first = np.r_[True, key[1:] != key[:-1]]
        start = np.maximum.accumulate(np.where(first, np.arange(key.size), 0))
        kth = np.arange(key.size) - start
        keep = (kth < ROOTS) & okr
        out[sub[tgt[keep]], br[keep], kth[keep]] = ang[keep]
        have[sub[tgt[keep]], br[keep], kth[keep]] = True
    theta = out[..., ::-1] if s.backwards else out  # the six in the arm's own order
    ch = robot.chain
    q = (theta - ch.offset) * ch.sign
    return q.reshape(n, 4 * ROOTS, 6), have.reshape(n, 4 * ROOTS)


def _labels(s: Searchable) -> tuple[str, ...]:
    names = ("shoulder", "elbow")
    out = []
    for sh in (1, -1):
        for el in (1, -1):
            signs = " ".join(f"{n}={'+' if v > 0 else '-'}" for n, v in zip(names, (sh, el)))
            out += [f"{signs} root={k}" for k in range(ROOTS)]
    return tuple(out)


def solutions(robot: Robot, targets: Array, q0: Array | None = None, *, step: float = STEP,
              **opts: Any) -> tuple[Array, Array, Array, Array, Array]:
    """Polished, FK-checked solutions of ``targets`` (N, 4, 4) in fixed slots:
    ``q`` (N, S, 6), converged (N, S) (duplicates masked), within limits (N, S), and the
    FK errors (N, S) (m, rad); ``q0`` picks the representatives modulo 2 pi."""
    targets = np.asarray(targets, float)
    n = targets.shape[0]
    q, have = raw_solutions(robot, targets, step)
    ref = None if q0 is None else np.broadcast_to(q0, (n, robot.dof))[:, None, :]
    q = analytic.wrap_into_limits(q, robot, ref)
    ptol = opts.get("position_tol", DEFAULT_POSITION_TOL)
    rtol = opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL)
    s = q.shape[1]
    rows = np.flatnonzero(have.reshape(-1))
    flat = q.reshape(n * s, 6)
    tk = targets[rows // s]
    qn = _newton(robot, flat[rows], tk)
    _, perr, aerr = analytic.polish(robot, qn, tk, 0)
    moved = np.max(np.abs(qn - flat[rows]), axis=1) if rows.size else np.zeros(0)
    good = (perr <= ptol) & (aerr <= rtol) & (moved <= 0.1)
    if rows.size:
        qn = analytic.wrap_into_limits(qn, robot, None if ref is None else
                                       np.repeat(ref[:, 0], s, axis=0)[rows])
    flat = flat.copy()
    flat[rows] = qn
    conv = np.zeros(n * s, dtype=bool)
    conv[rows] = good
    pe = np.full(n * s, np.inf)
    ae = np.full(n * s, np.inf)
    pe[rows], ae[rows] = perr, aerr
    q = flat.reshape(n, s, 6)
    conv = conv.reshape(n, s)
    conv &= _distinct(q, conv, robot.is_rotary)
    inside = np.all((q >= robot.limits[:, 0]) & (q <= robot.limits[:, 1]), axis=2)
    return q, conv, inside, pe.reshape(n, s), ae.reshape(n, s)


def _newton(robot: Robot, q: Array, targets: Array) -> Array:
    """Up to :data:`NEWTON_STEPS` Gauss-Newton steps on rows within 1e-4 of their targets."""
    return _kernel.gauss_newton(robot.chain, q, targets, NEWTON_STEPS, window=1e-4,
                                above=1e-16)


def _distinct(q: Array, conv: Array, rotary: Array) -> Array:
    """(N, S): slots that are not within 1e-6 (modulo 2 pi) of an earlier converged slot."""
    keep = conv.copy()
    for i in range(1, q.shape[1]):
        d = q[:, :i] - q[:, i:i + 1]
        d = np.where(rotary, d - 2.0 * np.pi * np.round(d / (2.0 * np.pi)), d)
        dup = np.any(keep[:, :i] & (np.max(np.abs(d), axis=2) <= analytic.DUPLICATE_TOL),
                     axis=1)
        keep[:, i] &= ~dup
    return keep


# ---------------------------------------------------------------------------------------
# The strategy
# ---------------------------------------------------------------------------------------


def solve_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                mode: str = "pose", step: float = STEP, silhouette: str | None = None,
                **options: Any) -> SolverOutput:
    """``N`` targets ``(N, 4, 4)``: the solution nearest ``q0`` (or the named
    ``silhouette``) within limits; the others go to :mod:`numeric`."""
    if mode != "pose" or options.get("fixed"):
        return handed_to("numeric", numeric.solve_batch(robot, targets, q0, mode=mode,
                                                        **options))
    s = searchable(robot)
    assert s is not None
    targets = np.asarray(targets, float)
    n = targets.shape[0]
    labels = _labels(s)
    q, conv, inside, _, _ = solutions(robot, targets, q0, step=step, **options)
    usable = conv & inside
    if silhouette is not None:
        if silhouette not in labels:
            raise ValueError(f"unknown silhouette {silhouette!r}; expected one of {labels}")
        usable &= np.array([lab == silhouette for lab in labels])
    cost = np.zeros(usable.shape) if q0 is None else \
        np.sum((q - np.broadcast_to(q0, (n, 6))[:, None, :]) ** 2, axis=2)
    cost = np.where(usable, cost, np.inf)
    pick = np.argmin(cost, axis=1)
    found = np.isfinite(cost[np.arange(n), pick])
    out_q = q[np.arange(n), pick]
    reasons = ["converged" if f else "" for f in found]
    iters = np.zeros(n, dtype=np.int64)
    miss = np.flatnonzero(~found)
    if miss.size and silhouette is None:
        sub = numeric.solve_batch(robot, targets[miss], None if q0 is None else
                                  np.broadcast_to(q0, (n, 6))[miss], **options)
        out_q[miss] = sub.q
        iters[miss] = sub.iterations
        for i, t in enumerate(miss):
            reasons[t] = sub.reason[i] + " (numeric fallback)"
    else:
        for t in miss:
            reasons[t] = f"silhouette {silhouette!r} has no solution within limits"
    sil = [labels[p] if f else "" for p, f in zip(pick, found)]
    out = SolverOutput(q=out_q, iterations=iters, reason=reasons, info={"silhouette": sil})
    return handed_to("numeric", out, miss, n) if silhouette is None else out


def solve_one(robot: Robot, target: Array, q0: Array | None = None, **options: Any
              ) -> SolverOutput:
    """One target ``(4, 4)``: :func:`solve_batch` with ``N = 1``."""
    out = solve_batch(robot, np.asarray(target, float)[None],
                      None if q0 is None else np.asarray(q0, float)[None], **options)
    sil = out.info.get("silhouette")  # absent when numeric solved the target
    return SolverOutput(q=out.q[0], iterations=int(out.iterations[0]), reason=out.reason[0],
                        info={"silhouette": "" if sil is None else sil[0]},
                        solver=solver_of(out, 0))


def all_solutions(robot: Robot, target: Array, q0: Array | None = None, *,
                  step: float = STEP, **options: Any) -> list[SolverOutput]:
    """Every solution of one target found by the search, labelled; within limits or not."""
    s = searchable(robot)
    assert s is not None
    labels = _labels(s)
    q, conv, _, pe, ae = solutions(robot, np.asarray(target, float)[None],
                                   None if q0 is None else np.asarray(q0, float)[None],
                                   step=step, **options)
    return [SolverOutput(q=q[0, k], iterations=0, reason="converged",
                         info={"silhouette": labels[k], "structure": f"1-D search ({s.case})"},
                         measured=(float(pe[0, k]), float(ae[0, k])))
            for k in np.flatnonzero(conv[0])]


def all_solutions_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                        step: float = STEP, **options: Any) -> SolverOutput:
    """Every solution of ``N`` targets in ``4 * ROOTS`` slots (see :func:`solutions`)."""
    s = searchable(robot)
    assert s is not None
    q, conv, _, pe, ae = solutions(robot, targets, q0, step=step, **options)
    return SolverOutput(q=q, iterations=0, reason="converged",
                        info={"candidate": conv, "labels": _labels(s),
                              "structure": f"1-D search ({s.case})"},
                        measured=(pe, ae))


def _applies(robot: Robot) -> bool:
    return searchable(robot) is not None


#: The options of ``search``; besides these it takes numeric's, for the targets it hands
#: to ``numeric`` (no solution within limits, a mode other than ``pose``, ``fixed``).
OPTIONS: dict[str, Option] = {
    "step": Option("float", STEP, "grid step of the joint-1 root search (rad)"),
    "silhouette": Option("str", None, "one slot label, e.g. 'shoulder=+ elbow=- root=0' "
                         "(no numeric fallback)"),
}


register(Strategy(
    name="search",
    solve=solve_one,
    applies=_applies,
    batch=solve_batch,
    priority=110,  # after numeric for ik (~30 ms per single target); first for ik_all
    all_priority=60,
    description="6-axis arms with axes 5 and 6 meeting (or 1 and 2) but no closed form: "
                "joints 2-6 in closed form per joint-1 angle, 1-D root search; every "
                "solution",
    all_solutions=all_solutions,
    all_batch=all_solutions_batch,
    options={**numeric.OPTIONS, **OPTIONS},
))
