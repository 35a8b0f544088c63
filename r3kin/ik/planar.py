"""Inverse parallel-plane kinematics: the paper's snapping strategies.

See docs/conventions.md, "Inverse kinematics".

Applies to chains of the form (read from the NVO table, never from a robot's name)::

    [fixed / telescope rows]  one rotary row along +-z (the base yaw)
    [fixed rows]  m >= 3 rotary rows whose axes are parallel to one horizontal p  (swivel arms)
    [fixed rows]  two more rotary rows w1, w2 (the wrist)  [fixed rows: the tool]

— the Fig. 2 arm (five parallel +-y swivels B/C ... J/K, wrist K/L roll + L/M pitch), its
Fig. 1b footpoint and gantry variants (gantry strokes held), and UR-type arms (shoulder,
elbow, wrist 1 parallel; wrist 2, wrist 3).

The solve follows the paper's snap process, every step vectorized over a batch of targets:

1. *Target arm, "forward kinematics backwards".* The TCP orientation gives the rotation after
   the last joint, so the start point ``W`` of the last rotary row (M' ... ) is known.
2. *Rotate the arm to zero about z.* The base yaw turns ``W`` into the plane of the swivel
   arms; the sum of the lateral (``p``) offsets fixes it up to front/back (no solution inside
   the base column, the cylinder of that radius about the yaw axis).
3. *Wrist.* ``R = Rz(yaw) Rp(phi) R3(w1, t1) R3(w2, t2)`` is split (Davenport angles; two
   wrist branches), giving ``phi``, the direction of the last swivel arm.
4. *Target arm in 2-D.* From ``W`` back along the swivel arms whose joints the strategy holds
   (their values come from ``q0``, default mechanical zero) to the point ``H'``.
5. *Catch.* The remaining arms ``C/D`` (about the start arm's axis), ``E/F`` (the middle
   element) and ``G/H`` (about ``H'``) close the gap; the strategy fixes the silhouette.

Options: ``base`` ("front"/"back"), ``wrist`` ("+"/"-"), ``elbow`` ("up"/"down", two-arm
catches), ``axis`` (parallel / telescope: in-plane angle of G/H, rad from +z towards +x),
``keep`` (semi-automatic: the configuration whose silhouette must be kept, default ``q0``),
``polish_steps`` (Newton steps on the FK residual, default 0: the snap is closed form).

Strategies (each a registered :class:`~r3kin.ik.solve.Strategy`; see docs/ik-strategies.md):
``convex``, ``concave``, ``zigzag-a``, ``zigzag-b`` (three catching arms), ``parallel`` and
``telescope`` (``G/H`` held, ``C/D`` snaps alone) and ``semi-automatic`` (the closing pose
nearest a hand-posed ``q0`` that keeps every joint on ``q0``'s side of its singular values).
With two catching arms (UR type) ``convex`` / ``concave``
are elbow up / down. "Above" means on the left of the line from the first swivel point ``C``
to ``H'`` in the arm plane seen along ``+p`` (x outward, z up) — for an arm reaching outward,
above; for the "back" branch (reaching over the yaw axis) the plane is mirrored, so above is
again the world's up side.

Redundancy (the Fig. 2 arm has 8 joints for a 6-D pose): the wrist pitch ``J/K`` — every
swivel joint after the third catching arm — is held at its ``q0`` value (default 0: ``I/J``
collinear with the roll axis ``K/L``), which leaves one degree of freedom in the catch, fixed
by the strategy's silhouette rule. Gantry strokes (rows before the yaw) are held at ``q0``.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..chain import Array, per_chain
from ..coupling import has_coupling
from ..rotation import r3_unchecked
from .solve import SolverOutput, Strategy, register

if TYPE_CHECKING:
    from ..robot import Robot

IntArray = NDArray[np.intp]
BoolArray = NDArray[np.bool_]
TWO_PI = 2.0 * math.pi
#: |v_perp| below which the wrist counts as singular (w2's image parallel to the swivel axis).
WRIST_SINGULAR = 1e-10
#: Newton polish stops when the FK residual is below this (m and rad).
POLISH_TOL = 1e-13
SEMI_SAMPLES = 240
SEMI_REFINE = 7


# ---------------------------------------------------------------------------------------
# Structure detection
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PlanarStructure:
    """A parallel-plane chain, as the snap process sees it (SI; planar coords are (x, z)).

    pre_joints : joints of rows before the yaw row (telescopes; held at ``q0``).
    yaw_row, yaw_joint, yaw_sign : the base yaw row, its joint, +1 for +z, -1 for -z.
    p, ex, ez : swivel axis (home), outward direction ``p x z`` and up ``z``.
    par_joints, par_sign : the m parallel joints and the sign of their axis along ``p``.
    links : (m, 2) in-plane home vector of the arm after each parallel joint.
    start : (2,) in-plane position of ``C`` (first swivel point) relative to the yaw point.
    lateral : total offset along ``p`` from the yaw point to ``W``.
    w1, w2, w1_joint, w2_joint : the wrist's home axes and joints.
    tail : (3,) home vector from ``W`` to the TCP (rows from the last rotary row on).
    n_catch : catching arms (3, or 2 for UR type); held : parallel joints held at ``q0``.
    """

    pre_joints: IntArray
    pre_rows: IntArray
    yaw_row: int
    yaw_joint: int
    yaw_sign: float
    p: Array
    ex: Array
    ez: Array
    par_joints: IntArray
    par_sign: Array
    links: Array
    start: Array
    lateral: float
    w1: Array
    w2: Array
    w1_joint: int
    w2_joint: int
    tail: Array
    n_catch: int
    held: IntArray


@per_chain
def structure(robot: Robot) -> PlanarStructure | None:
    """The parallel-plane structure of ``robot``'s chain, or None when it has none."""
    return _detect(robot)


def _parallel(a: Array, b: Array) -> float:
    """+1 / -1 when unit vectors ``a`` and ``b`` are (anti)parallel, else 0."""
    d = float(a @ b)
    return float(np.sign(d)) if abs(abs(d) - 1.0) < 1e-12 else 0.0


def _detect(robot: Robot) -> PlanarStructure | None:
    ch = robot.chain
    if has_coupling(ch):  # closed forms read one free joint per moving row
        return None
    n = ch.n_rows
    rot_rows = [k for k in range(n) if ch.rot_joint[k] >= 0]
    if len(rot_rows) < 6:
        return None
    yaw = rot_rows[0]
    z = np.array([0.0, 0.0, 1.0])
    yaw_sign = _parallel(ch.u[yaw], z)
    if yaw_sign == 0.0 or ch.tel_joint[yaw] >= 0:
        return None
    if any(ch.tel_joint[k] >= 0 for k in range(yaw, n)):
        return None
    p = ch.u[rot_rows[1]]
    if abs(p @ z) > 1e-12:
        return None
    par = [rot_rows[1]]
    for k in rot_rows[2:]:
        if _parallel(ch.u[k], p) != 0.0:
            par.append(k)
        else:
            break
    rest = [k for k in rot_rows if k > par[-1]]
    if len(par) < 3 or len(rest) != 2:
        return None
    w1_row, w2_row = rest
    if _parallel(ch.u[w1_row], p) != 0.0:
        return None
    if np.any(ch.length[w1_row + 1:w2_row] != 0.0):
        return None  # arm lengths between the two wrist rotations are not supported
    ex = np.cross(p, z)
    vec = ch.length[:, None] * ch.u  # (n, 3) home row vectors

    def planar(v: Array) -> Array:
        return np.array([v @ ex, v @ z])

    start3 = vec[yaw:par[0] + 1].sum(axis=0)
    bounds = [*par, w2_row]
    links3 = [vec[bounds[i] + 1:bounds[i + 1] + (1 if i < len(par) - 1 else 0)].sum(axis=0)
              for i in range(len(par))]
    # rows j_i+1 .. j_{i+1} (the next parallel row's own length is before its rotation);
    # the last arm runs up to the row before w2 (w1's own length included).
    links = np.array([planar(v) for v in links3])
    lateral = float(start3 @ p + sum(v @ p for v in links3))
    m = len(par)
    n_catch = 3 if m >= 4 else 2
    if np.any(np.linalg.norm(links[:n_catch], axis=1) < 1e-9):
        return None
    pre_rows = np.arange(yaw)
    pre_joints = np.array([ch.tel_joint[k] for k in pre_rows if ch.tel_joint[k] >= 0],
                          dtype=np.intp)
    return PlanarStructure(
        pre_joints=pre_joints,
        pre_rows=pre_rows.astype(np.intp),
        yaw_row=yaw,
        yaw_joint=int(ch.rot_joint[yaw]),
        yaw_sign=yaw_sign,
        p=p.copy(),
        ex=ex,
        ez=z,
        par_joints=np.array([ch.rot_joint[k] for k in par], dtype=np.intp),
        par_sign=np.array([_parallel(ch.u[k], p) for k in par]),
        links=links,
        start=planar(start3),
        lateral=lateral,
        w1=ch.u[w1_row].copy(),
        w2=ch.u[w2_row].copy(),
        w1_joint=int(ch.rot_joint[w1_row]),
        w2_joint=int(ch.rot_joint[w2_row]),
        tail=vec[w2_row:].sum(axis=0),
        n_catch=n_catch,
        held=np.array([ch.rot_joint[k] for k in par[n_catch + 1:]], dtype=np.intp),
    )


# ---------------------------------------------------------------------------------------
# Small vectorized geometry
# ---------------------------------------------------------------------------------------


def _ang(v: Array) -> Array:
    """Planar angle of (x, z) vectors, measured from +z towards +x (rad), (...,)."""
    return np.arctan2(v[..., 0], v[..., 1])


def _rot(phi: Array, v: Array) -> Array:
    """Rotate in-plane vectors ``v`` (..., 2) by ``phi`` (...,): the swivel rotation."""
    c, s = np.cos(phi), np.sin(phi)
    return np.stack([v[..., 0] * c + v[..., 1] * s, -v[..., 0] * s + v[..., 1] * c], axis=-1)


def _normal(d: Array) -> Array:
    """Left normal of in-plane directions (x, z): for d = +x (outward) it is +z (up)."""
    return np.stack([-d[..., 1], d[..., 0]], axis=-1)


def _unit(d: Array, fallback: Array) -> tuple[Array, Array]:
    n = np.linalg.norm(d, axis=-1)
    safe = n > 1e-15
    out = np.where(safe[..., None], d / np.where(safe, n, 1.0)[..., None], fallback)
    return out, n


def _rotv(axis: Array, angle: Array, v: Array) -> Array:
    """Rotate vectors ``v`` (N, 3) by ``R3(axis, angle)`` (Rodrigues on vectors)."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + _cross(axis, v) * s + np.outer(v @ axis, axis) * (1.0 - c)


def _cross(a: Array, b: Array) -> Array:
    """Cross product of (3,) or (N, 3) with (N, 3), without numpy.cross's overhead."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def davenport(m: Array, p: Array, w1: Array, w2: Array, branch: Array,
              phi_pref: Array) -> tuple[Array, Array, Array, BoolArray, BoolArray]:
    """Split rotations ``m`` (N, 3, 3) as ``R3(p, phi) R3(w1, t1) R3(w2, t2)``.

    ``branch`` (N,) +-1 picks one of the two ``t1``; where the split is singular (``w2``'s
    image parallel to ``p``) ``phi = phi_pref``. Returns ``phi, t1, t2, feasible, singular``
    (rad, (N,) each); infeasible rotations get the clamped nearest ``t1``.
    """
    k = float(w1 @ w2)
    w12 = np.cross(w1, w2)
    c0 = k * float(p @ w1)
    a = float(p @ w2) - c0
    b = float(p @ w12)
    r = math.hypot(a, b)
    mw = m @ w2  # (N, 3)
    lhs = mw @ p
    x = (lhs - c0) / r if r > 0 else np.zeros_like(lhs)
    feasible = np.abs(x) <= 1.0 + 1e-12
    t1 = math.atan2(b, a) + branch * np.arccos(np.clip(x, -1.0, 1.0))
    c1, s1 = np.cos(t1)[:, None], np.sin(t1)[:, None]
    v = w2 * c1 + w12 * s1 + (k * w1) * (1.0 - c1)  # R3(w1, t1) w2
    vp = v - np.outer(v @ p, p)
    mp = mw - np.outer(lhs, p)
    singular = (np.sqrt(np.sum(vp * vp, axis=1)) < WRIST_SINGULAR) | (
        np.sqrt(np.sum(mp * mp, axis=1)) < WRIST_SINGULAR)
    phi = np.arctan2(_cross(vp, mp) @ p, np.sum(vp * mp, axis=1))
    phi = np.where(singular, phi_pref, phi)
    xa = np.cross(w2, [1.0, 0.0, 0.0] if abs(w2[0]) < 0.9 else [0.0, 1.0, 0.0])
    xa = xa / np.linalg.norm(xa)
    # R3(w2, t2) xa = R3(w1, -t1) R3(p, -phi) m xa
    nx = _rotv(w1, -t1, _rotv(p, -phi, m @ xa))
    t2 = np.arctan2(_cross(xa, nx) @ w2, nx @ xa)
    return phi, t1, t2, feasible, singular


def two_link(s: Array, t: Array, a: float, b: float, side: Array,
             pref: Array) -> tuple[Array, BoolArray]:
    """Elbow point ``D`` (N, 2) with ``|D - s| = a``, ``|t - D| = b`` on ``side`` (+1: left
    of s->t). Out of reach: the stretched / folded arm towards ``t``. ``pref`` (N, 2) is the
    unit direction of ``D - s`` used when ``s = t`` (the singular fold). Returns D, ok."""
    d, length = _unit(t - s, pref)
    x = (length**2 + a * a - b * b) / (2.0 * np.maximum(length, 1e-300))
    h2 = a * a - x * x
    ok = (h2 >= -1e-18 * a * a) & (length > 1e-12)
    fold = length <= 1e-12
    ok |= fold & (abs(a - b) < 1e-12)
    x = np.clip(x, -a, a)
    h = np.sqrt(np.maximum(a * a - x * x, 0.0))
    dpt = s + x[:, None] * d + (side * h)[:, None] * _normal(d)
    dpt = np.where(fold[:, None], s + a * pref, dpt)
    return dpt, ok


def catch3(s: Array, t: Array, a: float, b: float, c: float, side_d: Array, side_g: Array,
           pref: Array) -> tuple[Array, Array, BoolArray]:
    """Three arms ``a`` (about ``s``), ``b`` (middle), ``c`` (about ``t``) closing the gap.

    Same sides (convex / concave): equal angles ``s`` of both outer arms to the line s->t
    (the snap with mirrored angular velocities), ``4ac u^2 - 2L(a+c) u + L^2 + (c-a)^2 - b^2
    = 0`` with ``u = cos s``, the smaller root. Opposite sides (zigzag): the outer arms are
    parallel, ``u = (L^2 + (a+c)^2 - b^2) / (2L(a+c))``. Returns ``D, G`` (N, 2), ok.
    """
    d, length = _unit(t - s, pref)
    nrm = _normal(d)
    same = side_d == side_g
    big = np.maximum(length, 1e-300)
    kk = length**2 + (c - a) ** 2 - b * b
    disc = length**2 * (a + c) ** 2 - 4.0 * a * c * kk
    u_same = (length * (a + c) - np.sqrt(np.maximum(disc, 0.0))) / (4.0 * a * c)
    ok_same = disc >= 0.0
    u_zig = (length**2 + (a + c) ** 2 - b * b) / (2.0 * big * (a + c))
    u = np.where(same, u_same, u_zig)
    ok = np.where(same, ok_same, True) & (u <= 1.0 + 1e-12) & (u >= -1.0 - 1e-12)
    ok &= length > 1e-12
    u = np.clip(u, -1.0, 1.0)
    sn = np.sqrt(np.maximum(1.0 - u * u, 0.0))
    dpt = s + a * (u[:, None] * d + (side_d * sn)[:, None] * nrm)
    gpt = t + c * (-u[:, None] * d + (side_g * sn)[:, None] * nrm)
    return dpt, gpt, ok


# ---------------------------------------------------------------------------------------
# The snap process
# ---------------------------------------------------------------------------------------


@dataclass
class Snap:
    """One batch of snap solutions (NVO joint values and the arm's in-plane points)."""

    theta: Array  # (N, dof)
    ok: BoolArray  # (N,) the geometry closed (no clamping)
    reason: list[str]
    c: Array  # (N, 2) first swivel point C (in-plane, relative to the yaw point)
    d: Array  # (N, 2) end of the first catching arm (D)
    g: Array  # (N, 2) start of the last catching arm (G)
    h: Array  # (N, 2) the target arm's point H'


def _theta_ref(robot: Robot, q: Array) -> Array:
    return np.asarray(robot.chain.joint_values(q), dtype=float)


def link_angles(st: PlanarStructure, theta: Array) -> Array:
    """Absolute swivel angles ``Phi_i`` (N, m) of the parallel arms for NVO values."""
    return np.cumsum(theta[:, st.par_joints] * st.par_sign, axis=1)


def arm_points(st: PlanarStructure, theta: Array) -> Array:
    """In-plane points (N, m + 1, 2): C, then the end of every parallel arm."""
    phis = link_angles(st, theta)
    vecs = _rot(phis, np.broadcast_to(st.links, (theta.shape[0], *st.links.shape)))
    pts = np.concatenate([np.broadcast_to(st.start, (theta.shape[0], 1, 2)), vecs], axis=1)
    return np.cumsum(pts, axis=1)


def snap(robot: Robot, st: PlanarStructure, targets: Array, q_hold: Array, *, shape: str,
         base: Array, wrist: Array, elbow: Array | None = None,
         g_angle: Array | None = None) -> Snap:
    """The snap process for ``targets`` (N, 4, 4), branch choices per target.

    shape : ``"same"``/``"zig"`` (three catching arms; sides from ``elbow`` as (N, 2)),
        ``"two"`` (two catching arms, ``elbow`` (N,) side of D), or ``"held"`` (``G/H`` held
        at absolute angle ``g_angle`` (N,), ``C/D`` + ``E/F`` catch with side ``elbow``).
    base : (N,) +1 front / -1 back; wrist : (N,) +-1 branch of the wrist split.
    q_hold : (N, dof) source values supplying held joints and singular-wrist preferences.
    """
    ch = robot.chain
    nt = targets.shape[0]
    theta_h = _theta_ref(robot, q_hold)
    theta = theta_h.copy()
    reasons = [""] * nt
    ok = np.ones(nt, dtype=bool)
    # Yaw point: base plus the (held) pre-yaw rows.
    y0 = np.broadcast_to(ch.base, (nt, 3)).copy()
    for k in st.pre_rows:
        ln = ch.length[k] + (theta_h[:, ch.tel_joint[k]] if ch.tel_joint[k] >= 0 else 0.0)
        y0 = y0 + np.asarray(ln)[..., None] * ch.u[k]
    r_n = targets[:, :3, :3] @ ch.tool.T
    w = targets[:, :3, 3] - r_n @ st.tail - y0
    # Rotate to zero about z: the lateral offset fixes the yaw up to front / back.
    wx, wp = w @ st.ex, w @ st.p
    rho = np.hypot(wx, wp)
    beta = np.arctan2(wp, wx)
    ratio = st.lateral / np.maximum(rho, 1e-300)
    inside = np.abs(ratio) > 1.0
    gamma = np.arcsin(np.clip(ratio, -1.0, 1.0))
    gamma = np.where(base > 0, gamma, math.pi - gamma)
    alpha = beta - gamma
    theta[:, st.yaw_joint] = st.yaw_sign * alpha
    r_plane = rho * np.cos(gamma)
    wpl = np.stack([np.where(inside, 0.0, r_plane), w[:, 2]], axis=1)
    ok &= ~inside
    for i in np.flatnonzero(inside):
        reasons[i] = (f"target inside the base column (wrist point {rho[i]:.6g} m from the "
                      f"yaw axis, lateral offset {abs(st.lateral):.6g} m)")
    # Wrist split.
    rz = r3_unchecked(np.array([0.0, 0.0, 1.0]), alpha)
    mz = np.swapaxes(rz, 1, 2) @ r_n
    phi_pref = link_angles(st, theta_h)[:, -1]
    phi, t1, t2, feas, _sing = davenport(mz, st.p, st.w1, st.w2, wrist, phi_pref)
    theta[:, st.w1_joint] = t1
    theta[:, st.w2_joint] = t2
    for i in np.flatnonzero(~feas & ok):
        reasons[i] = "orientation out of the wrist's reach"
    ok &= feas
    # Target arm backwards: the last arm (direction phi), then the held arms.
    m = st.par_joints.shape[0]
    links = st.links
    phis = np.empty((nt, m))
    phis[:, m - 1] = phi
    pt = wpl - _rot(phi, np.broadcast_to(links[m - 1], (nt, 2)))
    for ih in range(m - 2, st.n_catch - 1, -1):  # arms held by the joint after them
        jh = int(st.par_joints[ih + 1])
        phis[:, ih] = phis[:, ih + 1] - st.par_sign[ih + 1] * theta_h[:, jh]
        pt = pt - _rot(phis[:, ih], np.broadcast_to(links[ih], (nt, 2)))
    hpt = pt
    cpt = np.broadcast_to(st.start, (nt, 2)).copy()
    la = np.linalg.norm(links, axis=1)
    ref = arm_points(st, theta_h)
    pref = _unit(ref[:, 1] - ref[:, 0], np.array([1.0, 0.0]))[0]  # q0's C -> D
    if shape in ("same", "zig"):
        assert elbow is not None
        dpt, gpt, cok = catch3(cpt, hpt, la[0], la[1], la[2], elbow[:, 0], elbow[:, 1],
                               np.array([1.0, 0.0]))
        phis[:, 0] = _ang(dpt - cpt) - _ang(links[0])
        phis[:, 1] = _ang(gpt - dpt) - _ang(links[1])
        phis[:, 2] = _ang(hpt - gpt) - _ang(links[2])
    elif shape == "held":
        assert elbow is not None and g_angle is not None
        phis[:, 2] = g_angle - _ang(links[2])
        gpt = hpt - _rot(phis[:, 2], np.broadcast_to(links[2], (nt, 2)))
        dpt, cok = two_link(cpt, gpt, la[0], la[1], elbow, pref)
        phis[:, 0] = _ang(dpt - cpt) - _ang(links[0])
        phis[:, 1] = _ang(gpt - dpt) - _ang(links[1])
    elif shape == "semi":
        psi4 = phis[:, 3] + _ang(links[3]) if m > 3 and la[3] > 1e-12 else None
        dpt, gpt, cok = _semi_catch(st, cpt, hpt, link_angles(st, theta_h), psi4)
        phis[:, 0] = _ang(dpt - cpt) - _ang(links[0])
        phis[:, 1] = _ang(gpt - dpt) - _ang(links[1])
        phis[:, 2] = _ang(hpt - gpt) - _ang(links[2])
    else:  # two catching arms
        assert elbow is not None
        gpt = hpt
        dpt, cok = two_link(cpt, gpt, la[0], la[1], elbow, pref)
        phis[:, 0] = _ang(dpt - cpt) - _ang(links[0])
        phis[:, 1] = _ang(gpt - dpt) - _ang(links[1])
    for i in np.flatnonzero(~cok & ok):
        dist = float(np.linalg.norm(hpt[i] - cpt[i]))
        if shape == "semi" and dist <= la[0] + la[1] + la[2]:
            reasons[i] = f"no closing pose keeps q0's silhouette (C to H' {dist:.6g} m)"
        else:
            reasons[i] = f"target out of reach for this silhouette (C to H' {dist:.6g} m)"
    ok &= cok
    rel = np.diff(phis, axis=1, prepend=0.0)
    theta[:, st.par_joints] = rel * st.par_sign
    theta[:, st.held] = theta_h[:, st.held]  # exactly as held (no round-off from the sums)
    return Snap(theta, ok, reasons, cpt, dpt, gpt, hpt)


def _semi_catch(st: PlanarStructure, c: Array, h: Array, phis0: Array,
                psi4: Array | None) -> tuple[Array, Array, BoolArray]:
    """Semi-automatic catch: the point of the closure curve ``|G - D| = |E/F|`` nearest the
    hand pose ``q0`` on which every joint keeps ``q0``'s side of its singular values.

    The curve is walked as the paper's snap does — C/D turning about C, G about H' on the
    side of ``q0``'s G — sampled at ``SEMI_SAMPLES`` angles of C/D, the best admissible sample
    refined by Newton steps on the cost (central differences, shrinking bracket). The
    closure is exact at every sample (circle intersection), so
    the refinement only decides *which* closing pose; "nearest" is the sum of squared changes
    of the swivel joints B/C, D/E, F/G, H/I."""
    la = np.linalg.norm(st.links, axis=1)
    a, b, cc = la[0], la[1], la[2]
    nt = c.shape[0]
    k0 = min(4, phis0.shape[1])
    psi0 = phis0[:, :k0] + np.array([math.atan2(v[0], v[1]) for v in st.links[:k0]])[None]
    q_turns = np.sin(np.diff(psi0[:, :3], axis=1))  # D/E, F/G turns of q0
    want = np.where(np.abs(q_turns) < 1e-9, 0.0, np.sign(q_turns))
    # side of G w.r.t. the line D -> H' in q0 (the branch of the circle intersection)
    d0 = c + a * np.stack([np.sin(psi0[:, 0]), np.cos(psi0[:, 0])], axis=1)
    g0 = d0 + b * np.stack([np.sin(psi0[:, 1]), np.cos(psi0[:, 1])], axis=1)
    h0 = g0 + cc * np.stack([np.sin(psi0[:, 2]), np.cos(psi0[:, 2])], axis=1)
    side0 = np.sign(_cross2(h0 - d0, g0 - d0))
    side0 = np.where(side0 == 0, 1.0, side0)
    want4 = None
    if psi4 is not None and psi0.shape[1] > 3:
        w4 = np.sin(psi0[:, 3] - psi0[:, 2])
        want4 = np.where(np.abs(w4) < 1e-9, 0.0, np.sign(w4))

    def evaluate(psi1: Array) -> tuple[Array, Array, Array]:
        """Cost (inf where inadmissible), D and G for angles ``psi1`` (nt, k)."""
        dd = c[:, None] + a * np.stack([np.sin(psi1), np.cos(psi1)], axis=-1)
        v = h[:, None] - dd
        ln = np.linalg.norm(v, axis=-1)
        x = (ln * ln + b * b - cc * cc) / (2.0 * np.maximum(ln, 1e-300))
        hh2 = b * b - x * x
        ok = (hh2 >= 0.0) & (ln > 1e-12)
        u = v / np.maximum(ln, 1e-300)[..., None]
        nrm = np.stack([-u[..., 1], u[..., 0]], axis=-1)
        hh = side0[:, None] * np.sqrt(np.maximum(hh2, 0.0))
        gg = dd + x[..., None] * u + hh[..., None] * nrm
        psi2 = _ang(gg - dd)
        psi3 = _ang(h[:, None] - gg)
        t1, t2 = np.sin(psi2 - psi1), np.sin(psi3 - psi2)
        ok &= ((want[:, :1] == 0) | (np.sign(t1) == want[:, :1])) & (np.abs(t1) > 1e-9)
        ok &= ((want[:, 1:2] == 0) | (np.sign(t2) == want[:, 1:2])) & (np.abs(t2) > 1e-9)
        rel = [psi1 - psi0[:, :1], (psi2 - psi1) - (psi0[:, 1:2] - psi0[:, :1]),
               (psi3 - psi2) - (psi0[:, 2:3] - psi0[:, 1:2])]
        if want4 is not None and psi4 is not None:
            t3 = np.sin(psi4[:, None] - psi3)
            ok &= ((want4[:, None] == 0) | (np.sign(t3) == want4[:, None])) & (np.abs(t3) > 1e-9)
            rel.append((psi4[:, None] - psi3) - (psi0[:, 3:4] - psi0[:, 2:3]))
        cost = sum(((r + math.pi) % TWO_PI - math.pi) ** 2 for r in rel)
        return np.where(ok, cost, np.inf), dd, gg

    grid = psi0[:, :1] + np.linspace(-math.pi, math.pi, SEMI_SAMPLES, endpoint=False)[None]
    cost, _, _ = evaluate(grid)
    best = np.argmin(cost, axis=1)
    found = np.isfinite(cost[np.arange(nt), best])
    idx = np.arange(nt)
    x = grid[idx, best]
    hw = np.full(nt, 0.5 * TWO_PI / SEMI_SAMPLES)
    for _ in range(SEMI_REFINE):  # Newton on the cost from central differences
        pts = x[:, None] + hw[:, None] * np.array([-1.0, 0.0, 1.0])
        f = evaluate(pts)[0]
        with np.errstate(invalid="ignore", divide="ignore"):  # inf: inadmissible samples
            curv = f[:, 2] - 2.0 * f[:, 1] + f[:, 0]
            newton = x - hw * (f[:, 2] - f[:, 0]) / (2.0 * curv)
        good = np.isfinite(f).all(axis=1) & (curv > 0) & (np.abs(newton - x) <= hw)
        x = np.where(good, newton, pts[idx, np.argmin(f, axis=1)])
        hw = hw * np.where(good, 0.25, 0.5)
    cand = np.stack([x, grid[idx, best]], axis=1)
    cc_, dd, gg = evaluate(cand)
    pick = np.argmin(cc_, axis=1)
    ok = found & np.isfinite(cc_[idx, pick])
    return dd[idx, pick], gg[idx, pick], ok


def _cross2(a: Array, b: Array) -> Array:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


# ---------------------------------------------------------------------------------------
# From NVO values to source values; polish; branch choice
# ---------------------------------------------------------------------------------------


def to_source(robot: Robot, theta: Array, ref: Array) -> Array:
    """Source joint values of NVO values ``theta``; rotary joints wrapped by 2 pi into their
    limits, nearest to ``ref`` (N, dof)."""
    ch = robot.chain
    q = (theta - ch.offset) * ch.sign
    rot = ch.is_rotary
    lo, hi = robot.limits[:, 0], robot.limits[:, 1]
    base = q[:, rot] + TWO_PI * np.round((ref[:, rot] - q[:, rot]) / TWO_PI)
    best = base.copy()
    lo_r, hi_r = lo[rot], hi[rot]
    inside = (base >= lo_r) & (base <= hi_r)
    for k in (1, -1, 2, -2):
        cand = base + k * TWO_PI
        take = ~inside & (cand >= lo_r) & (cand <= hi_r)
        best = np.where(take, cand, best)
        inside |= take
    q[:, rot] = best
    return q


def _pose_error(robot: Robot, q: Array, targets: Array) -> tuple[Array, Array]:
    from ._kernel import log_rotation

    pose = robot.fk(q)
    e = np.empty((q.shape[0], 6))
    e[:, :3] = targets[:, :3, 3] - pose[:, :3, 3]
    e[:, 3:] = log_rotation(targets[:, :3, :3] @ np.swapaxes(pose[:, :3, :3], 1, 2))
    return e, np.maximum(np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1))


def polish(robot: Robot, q: Array, targets: Array, active: BoolArray,
           iterations: int = 3) -> tuple[Array, Array]:
    """Newton steps (least-norm, full Jacobian) on the FK residual of the ``active`` rows.

    The closed-form snap is already at ~1e-13; this removes rounding left by near-singular
    splits. Steps larger than 1e-3 rad are refused (the silhouette must not move)."""
    q = q.copy()
    its = np.zeros(q.shape[0], dtype=int)
    for _ in range(iterations):
        e, err = _pose_error(robot, q, targets)
        act = active & (err > POLISH_TOL) & (err < 1e-4)
        if not np.any(act):
            break
        jac = robot.jacobian(q[act])
        dq = np.einsum("nij,nj->ni", np.linalg.pinv(jac, rcond=1e-10), e[act])
        small = np.max(np.abs(dq), axis=1) < 1e-3
        idx = np.flatnonzero(act)[small]
        q[idx] += dq[small]
        its[idx] += 1
    return q, its




def signature(st: PlanarStructure, theta: Array) -> Array:
    """Branch signs (N, k) of NVO values: front/back (in-plane x of ``W``), the turn of every
    swivel arm relative to the previous one, and the wrist. ``0`` marks a configuration on a
    singular value (collinear arms, wrist aligned, ``W`` on the yaw plane): "don't care"."""
    phis = link_angles(st, theta)
    nz = np.linalg.norm(st.links, axis=1) > 1e-12
    psi = (phis + _ang(st.links))[:, nz]
    turns = np.sin(np.diff(psi, axis=1))
    k = float(st.w1 @ st.w2)
    a = float(st.p @ st.w2) - k * float(st.p @ st.w1)
    b = float(st.p @ np.cross(st.w1, st.w2))
    wr = np.sin(theta[:, st.w1_joint] - math.atan2(b, a))
    x = arm_points(st, theta)[:, -1, 0]
    raw = np.concatenate([x[:, None], turns, wr[:, None]], axis=1)
    return np.where(np.abs(raw) < 1e-9, 0.0, np.sign(raw))


def silhouette(st: PlanarStructure, sn: Snap, base: Array, wrist: Array) -> list[str]:
    """Labels ``front|back / convex|concave|zigzag-a|zigzag-b / wrist+|wrist-`` per row;
    the shape is measured from the solution's points: the sides of D and G w.r.t. the line
    C -> H' (elbow-up / elbow-down with two catching arms)."""
    d, _ = _unit(sn.h - sn.c, np.array([1.0, 0.0]))
    nrm = _normal(d) * base[:, None]  # reaching back (over the yaw axis) mirrors the plane
    sd = np.sum((sn.d - sn.c) * nrm, axis=1) >= 0
    sg = np.sum((sn.g - sn.c) * nrm, axis=1) >= 0
    out = []
    for i in range(sd.shape[0]):
        if st.n_catch == 2:
            shape = "elbow-up" if sd[i] else "elbow-down"
        else:
            shape = {(True, True): "convex", (False, False): "concave",
                     (True, False): "zigzag-a", (False, True): "zigzag-b"}[
                (bool(sd[i]), bool(sg[i]))]
        out.append(f"{'front' if base[i] > 0 else 'back'}/{shape}/"
                   f"{'wrist+' if wrist[i] > 0 else 'wrist-'}")
    return out


# ---------------------------------------------------------------------------------------
# Strategies
# ---------------------------------------------------------------------------------------

#: Sides (D, G) of the line C -> H' for the three-arm silhouettes.
SHAPES: dict[str, tuple[float, float]] = {
    "convex": (1.0, 1.0),
    "concave": (-1.0, -1.0),
    "zigzag-a": (1.0, -1.0),
    "zigzag-b": (-1.0, 1.0),
}


def _wrapdist(robot: Robot, q: Array, ref: Array) -> Array:
    d = q - ref
    rot = robot.chain.is_rotary
    d[..., rot] = (d[..., rot] + math.pi) % TWO_PI - math.pi
    return np.sum(d * d, axis=-1)


def _branch(value: Any, name: str, words: dict[str, float]) -> list[float]:
    if value is None or value == "auto":
        return list(dict.fromkeys(words.values()))
    if value in words:
        return [words[value]]
    raise ValueError(f"Expected `{name}` to be one of {sorted(words)} or None, got {value!r}")


_BASE = {"front": 1.0, "back": -1.0}
_WRIST = {"+": 1.0, "-": -1.0, "wrist+": 1.0, "wrist-": -1.0}
_ELBOW = {"up": 1.0, "down": -1.0, "left": 1.0, "right": -1.0}


def _prepare(robot: Robot, targets: Array, q0: Array | None, mode: str) -> tuple[Array, Array]:
    n = targets.shape[0]
    ref = np.broadcast_to(robot.zero() if q0 is None else np.asarray(q0, dtype=float),
                          (n, robot.dof)).copy()
    if mode == "position":  # orientation free: keep the one of q0 (or mechanical zero)
        targets = targets.copy()
        targets[:, :3, :3] = robot.fk(ref)[:, :3, :3]
    return targets, ref


def _g_angle(st: PlanarStructure, theta: Array) -> Array:
    """Absolute in-plane angle (rad, from +z towards +x) of the third arm G/H."""
    return link_angles(st, theta)[:, 2] + _ang(st.links[2])


def run(robot: Robot, targets: Array, q0: Array | None, strategy: str, *,
        mode: str = "pose", base: str | None = None, wrist: str | None = None,
        elbow: str | None = None, axis: Any = None, polish_steps: int = 0,
        keep: Array | None = None, **_: Any) -> SolverOutput:
    """Solve ``targets`` (N, 4, 4) with a paper strategy; every branch not fixed by the
    strategy or an option is the one nearest ``q0`` (front, wrist+, elbow up without q0)."""
    st = structure(robot)
    if st is None:
        raise ValueError(f"robot {robot.name!r} has no parallel-plane structure")
    targets, ref = _prepare(robot, targets, q0, mode)
    n = targets.shape[0]
    theta_ref = _theta_ref(robot, ref)
    bases = _branch(base, "base", _BASE)
    wrists = _branch(wrist, "wrist", _WRIST)
    elbows: list[float] = [0.0]
    g_angle = None
    if strategy in SHAPES:
        if st.n_catch == 3:
            shape = "same" if SHAPES[strategy][0] == SHAPES[strategy][1] else "zig"
        else:
            shape = "two"
            elbows = [SHAPES[strategy][0]]
    elif strategy in ("parallel", "telescope"):
        shape = "held"
        elbows = _branch(elbow, "elbow", _ELBOW)
        g_angle = _g_angle(st, theta_ref)
        if axis is not None:
            g_angle = np.broadcast_to(np.asarray(axis, dtype=float), (n,)).copy()
        elif q0 is None:
            g_angle = None  # filled per target below: G/H along the line C -> H'
    elif strategy == "semi-automatic":
        shape = "semi" if st.n_catch == 3 else "two"
        if shape == "two":
            elbows = _branch(elbow, "elbow", _ELBOW)
    else:  # pragma: no cover - guarded by the registry
        raise ValueError(f"unknown planar strategy {strategy!r}")
    combos = [(b, w, e) for b in bases for w in wrists for e in elbows]
    nc = len(combos)
    cb = np.repeat(np.array(combos), n, axis=0)  # (nc * n, 3), combo-major
    tt = np.tile(targets, (nc, 1, 1))
    rr = np.tile(ref, (nc, 1))
    if shape in ("same", "zig"):
        sides = np.array(SHAPES[strategy])[None, :] * cb[:, :1]  # "above" in the world
        sn = snap(robot, st, tt, rr, shape=shape, base=cb[:, 0], wrist=cb[:, 1], elbow=sides)
    elif shape == "held":
        if g_angle is None:
            g_angle = _default_g(robot, st, tt, rr, cb)
        elif strategy == "telescope" and axis is None:
            g_angle = _telescope_axis(robot, st, tt, rr, cb, np.tile(g_angle, nc))
        else:
            g_angle = np.tile(g_angle, nc)
        sn = snap(robot, st, tt, rr, shape=shape, base=cb[:, 0], wrist=cb[:, 1],
                  elbow=cb[:, 2] * cb[:, 0], g_angle=g_angle)
    else:
        sn = snap(robot, st, tt, rr, shape=shape, base=cb[:, 0], wrist=cb[:, 1],
                  elbow=cb[:, 2] * cb[:, 0])
    q = to_source(robot, sn.theta, rr)
    # Choose per target: a closed snap first, then nearest q0 (or the first combo).
    score = _wrapdist(robot, q, rr) if q0 is not None else np.repeat(np.arange(nc), n) * 1.0
    score = score + np.where(sn.ok, 0.0, 1e12) + np.where(robot.within_limits(q), 0.0, 1e6)
    pick = np.argmin(score.reshape(nc, n), axis=0)
    idx = pick * n + np.arange(n)
    q = q[idx]
    ok = sn.ok[idx]
    reasons = [sn.reason[i] or "converged" for i in idx]
    info: dict[str, Any] = {"silhouette": None}
    sub = Snap(sn.theta[idx], ok, reasons, sn.c[idx], sn.d[idx], sn.g[idx], sn.h[idx])
    labels = silhouette(st, sub, cb[idx, 0], cb[idx, 1])
    if strategy == "semi-automatic" and q0 is not None:
        keep_ref = ref if keep is None else np.broadcast_to(np.asarray(keep, dtype=float),
                                                            ref.shape)
        q, ok, reasons = _keep_silhouette(robot, st, q, ok, reasons, ref, keep_ref)
    its = np.zeros(n, dtype=int)
    if polish_steps > 0 and np.any(ok):
        q, its = polish(robot, q, targets, ok, polish_steps)
    info["silhouette"] = labels
    info["points"] = {"C": sub.c, "D": sub.d, "G": sub.g, "H'": sub.h}
    return SolverOutput(q=q, iterations=its, reason=reasons, info=info)


def _keep_silhouette(robot: Robot, st: PlanarStructure, q: Array, ok: BoolArray,
                     reasons: list[str], ref: Array,
                     keep: Array) -> tuple[Array, BoolArray, list[str]]:
    """Semi-automatic: refuse (return ``q0``) a solution whose branch signs differ from
    those of ``keep`` (default ``q0``) wherever ``keep`` is not on a singular value."""
    s_new = signature(st, _theta_ref(robot, q))
    s_old = signature(st, _theta_ref(robot, keep))
    bad = np.any((s_old != 0) & (s_new != s_old), axis=1) & ok
    q = np.where(bad[:, None], ref, q)
    for i in np.flatnonzero(bad):
        reasons[i] = "reaching the target would change q0's silhouette (a joint crosses a " \
                     "singular value)"
    return q, ok & ~bad, reasons


def _default_g(robot: Robot, st: PlanarStructure, tt: Array, rr: Array, cb: Array) -> Array:
    """Without ``q0``: G/H along the line from C to the target arm's point H'."""
    probe = snap(robot, st, tt, rr, shape="same", base=cb[:, 0], wrist=cb[:, 1],
                 elbow=np.ones((tt.shape[0], 2)))
    return _ang(probe.h - probe.c)


def _telescope_axis(robot: Robot, st: PlanarStructure, tt: Array, rr: Array, cb: Array,
                    g_ref: Array) -> Array:
    """Telescope: G/H along the motion of H, from ``q0``'s H to the target's H' (in-plane
    angle, rad), with the sign nearest ``q0``'s G/H; ``q0``'s G/H when H does not move."""
    h0 = arm_points(st, _theta_ref(robot, rr))[:, 3]
    probe = snap(robot, st, tt, rr, shape="same", base=cb[:, 0], wrist=cb[:, 1],
                 elbow=np.ones((tt.shape[0], 2)))
    move = probe.h - h0
    ang = _ang(move)
    ang = np.where(np.cos(ang - g_ref) < 0, ang + math.pi, ang)
    return np.where(np.linalg.norm(move, axis=1) < 1e-9, g_ref, ang)


def _applies_shape(n_catch: tuple[int, ...]) -> Any:
    def applies(robot: Robot) -> bool:
        st = structure(robot)
        return st is not None and st.n_catch in n_catch
    return applies


def _make(strategy: str) -> tuple[Any, Any]:
    def batch(robot: Robot, targets: Array, q0: Array | None, **opts: Any) -> SolverOutput:
        return run(robot, targets, q0, strategy, **opts)

    def one(robot: Robot, target: Array, q0: Array | None, **opts: Any) -> SolverOutput:
        fast = run_one(robot, target, q0, strategy, **opts)
        if fast is not None:
            return fast
        out = run(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                  strategy, **opts)
        return SolverOutput(q=out.q[0], iterations=int(out.iterations[0]),
                            reason=out.reason[0],
                            info={"silhouette": out.info["silhouette"][0],
                                  "points": {k: v[0] for k, v in out.info["points"].items()}})
    return one, batch


def all_solutions(robot: Robot, target: Array, *, mode: str = "pose", q0: Array | None = None,
                  **opts: Any) -> list[SolverOutput]:
    """Every branch combination: base front/back x wrist +/- x silhouette (convex, concave,
    zigzag-a, zigzag-b; or elbow up/down with two catching arms). Snaps that do not close
    are left out; the rest are labelled in ``info["silhouette"]``."""
    st = structure(robot)
    assert st is not None
    targets, ref = _prepare(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                            mode)
    combos = np.array([(b, w) for b in (1.0, -1.0) for w in (1.0, -1.0)])
    tt = np.repeat(targets, 4, axis=0)
    rr = np.repeat(ref, 4, axis=0)
    outs: list[SolverOutput] = []
    seen: list[Array] = []
    for name in (SHAPES if st.n_catch == 3 else ("convex", "concave")):
        sides = np.array(SHAPES[name])[None, :] * combos[:, :1]
        if st.n_catch == 3:
            shape = "same" if SHAPES[name][0] == SHAPES[name][1] else "zig"
            sn = snap(robot, st, tt, rr, shape=shape, base=combos[:, 0], wrist=combos[:, 1],
                      elbow=sides)
        else:
            sn = snap(robot, st, tt, rr, shape="two", base=combos[:, 0], wrist=combos[:, 1],
                      elbow=sides[:, 0])
        qs = to_source(robot, sn.theta, rr)
        labels = silhouette(st, sn, combos[:, 0], combos[:, 1])
        for i in np.flatnonzero(sn.ok):
            if any(np.max(np.abs(qs[i] - s)) < 1e-9 for s in seen):
                continue
            seen.append(qs[i])
            outs.append(SolverOutput(q=qs[i], reason="converged",
                                     info={"silhouette": labels[i]}))
    return outs


_DESCRIPTIONS = {
    "convex": "parallel-plane snap, middle arm E/F above the line C -> H' (arch); "
              "two catching arms: elbow up",
    "concave": "parallel-plane snap, middle arm below the line C -> H'; two arms: elbow down",
    "zigzag-a": "parallel-plane snap, D above and G below the line C -> H' (outer arms "
                "parallel)",
    "zigzag-b": "parallel-plane snap, D below and G above the line C -> H'",
    "parallel": "parallel-plane snap with G/H held at q0's direction (end effector moves "
                "parallel to itself); C/D snaps alone",
    "telescope": "parallel-plane snap with G/H along the motion of H (telescopic "
                 "extension); C/D snaps alone",
    "semi-automatic": "iterative snap from a hand-posed q0 without changing its silhouette",
}
_PRIORITY: dict[str, int] = {}
_APPLIES = {name: _applies_shape((2, 3)) for name in ("convex", "concave", "semi-automatic")}
for _name in ("zigzag-a", "zigzag-b", "parallel", "telescope"):
    _APPLIES[_name] = _applies_shape((3,))

for _name, _desc in _DESCRIPTIONS.items():
    _one, _batch = _make(_name)
    register(Strategy(
        name=_name,
        solve=_one,
        applies=_APPLIES[_name],
        batch=_batch,
        priority=_PRIORITY.get(_name),
        description=_desc,
        all_solutions=all_solutions if _name == "convex" else None,
    ))


def telescope_axis(robot: Robot, pose_a: Array, pose_b: Array, q0: Array | None) -> float:
    """In-plane angle (rad) of the motion of H' from ``pose_a`` to ``pose_b`` (branches
    nearest ``q0``), signed to agree with ``q0``'s G/H: the path's telescope axis."""
    st = structure(robot)
    if st is None or st.n_catch != 3:
        raise ValueError(f"robot {robot.name!r} has no telescope strategy")
    ref = None if q0 is None else np.broadcast_to(np.asarray(q0, dtype=float), (2, robot.dof))
    out = run(robot, np.stack([pose_a, pose_b]), ref, "convex")
    h = out.info["points"]["H'"]
    ang = float(_ang(h[1] - h[0]))
    g_ref = float(_g_angle(st, _theta_ref(robot, robot.zero()[None] if q0 is None
                                          else np.asarray(q0, dtype=float)[None]))[0])
    if q0 is not None and math.cos(ang - g_ref) < 0:
        ang += math.pi
    return ang


# ---------------------------------------------------------------------------------------
# Single-target fast path: the same snap in Python floats (numpy's per-call overhead
# dominates a single (4, 4) target; tests/test_ik_planar.py checks both paths agree).
# ---------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Scalars:
    p: tuple[float, float, float]
    ex: tuple[float, float, float]
    w1: tuple[float, float, float]
    w2: tuple[float, float, float]
    w12: tuple[float, float, float]
    xa: tuple[float, float, float]
    k: float
    c0: float
    a: float
    b: float
    r: float
    t0: float
    links: tuple[tuple[float, float], ...]
    lens: tuple[float, ...]
    angs: tuple[float, ...]
    start: tuple[float, float]
    tail: tuple[float, float, float]
    par: tuple[int, ...]
    sgn: tuple[float, ...]
    held: tuple[int, ...]
    pre: tuple[tuple[float, float, float, float, int], ...]  # L, u, telescope joint
    base: tuple[float, float, float]
    tool: tuple[tuple[float, ...], ...] | None
    sign: tuple[float, ...]
    offset: tuple[float, ...]
    rotary: tuple[bool, ...]
    lo: tuple[float, ...]
    hi: tuple[float, ...]


_SCALARS: weakref.WeakKeyDictionary[Any, _Scalars] = weakref.WeakKeyDictionary()


def _t3(v: Any) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def _scalars(robot: Robot, st: PlanarStructure) -> _Scalars:
    ch = robot.chain
    if ch in _SCALARS:
        return _SCALARS[ch]
    k = float(st.w1 @ st.w2)
    w12 = np.cross(st.w1, st.w2)
    c0 = k * float(st.p @ st.w1)
    a = float(st.p @ st.w2) - c0
    b = float(st.p @ w12)
    xa = np.cross(st.w2, [1.0, 0.0, 0.0] if abs(st.w2[0]) < 0.9 else [0.0, 1.0, 0.0])
    xa = xa / np.linalg.norm(xa)
    tool = None if np.array_equal(ch.tool, np.eye(3)) else tuple(
        tuple(float(x) for x in row) for row in ch.tool)
    sc = _Scalars(
        p=_t3(st.p), ex=_t3(st.ex), w1=_t3(st.w1), w2=_t3(st.w2), w12=_t3(w12), xa=_t3(xa),
        k=k, c0=c0, a=a, b=b, r=math.hypot(a, b), t0=math.atan2(b, a),
        links=tuple((float(v[0]), float(v[1])) for v in st.links),
        lens=tuple(float(x) for x in np.linalg.norm(st.links, axis=1)),
        angs=tuple(math.atan2(float(v[0]), float(v[1])) for v in st.links),
        start=(float(st.start[0]), float(st.start[1])), tail=_t3(st.tail),
        par=tuple(int(j) for j in st.par_joints), sgn=tuple(float(s) for s in st.par_sign),
        held=tuple(int(j) for j in st.held),
        pre=tuple((float(ch.length[kk]), *_t3(ch.u[kk]), int(ch.tel_joint[kk]))
                  for kk in st.pre_rows),
        base=_t3(ch.base), tool=tool,
        sign=tuple(float(x) for x in ch.sign), offset=tuple(float(x) for x in ch.offset),
        rotary=tuple(bool(x) for x in ch.is_rotary),
        lo=tuple(float(x) for x in robot.limits[:, 0]),
        hi=tuple(float(x) for x in robot.limits[:, 1]),
    )
    _SCALARS[ch] = sc
    return sc


def _rotv1(u: tuple[float, float, float], ang: float,
           v: tuple[float, float, float]) -> tuple[float, float, float]:
    c, s = math.cos(ang), math.sin(ang)
    d = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) * (1.0 - c)
    return (v[0] * c + (u[1] * v[2] - u[2] * v[1]) * s + u[0] * d,
            v[1] * c + (u[2] * v[0] - u[0] * v[2]) * s + u[1] * d,
            v[2] * c + (u[0] * v[1] - u[1] * v[0]) * s + u[2] * d)


def _dot(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _snap1(sc: _Scalars, rot: list[list[float]], pos: list[float], th: list[float],
           yaw_joint: int, yaw_sign: float, w1j: int, w2j: int, lateral: float,
           n_catch: int, shape: str, base: float, wrist: float, elbow: float,
           g_angle: float | None) -> tuple[list[float], bool, str, tuple[tuple[float, float],
                                                                        ...]]:
    """:func:`snap` for one target; ``rot``/``pos`` the target, ``th`` q_hold's NVO values.
    Returns NVO values, ok, reason and the in-plane points (C, D, G, H')."""
    arm = _arm1(sc, rot, pos, th, yaw_joint, yaw_sign, w1j, w2j, lateral, n_catch, base,
                wrist)
    return _catch1(sc, arm, th, shape, elbow, g_angle)


_Arm = tuple[list[float], bool, str, list[float], float, float]


def _arm1(sc: _Scalars, rot: list[list[float]], pos: list[float], th: list[float],
          yaw_joint: int, yaw_sign: float, w1j: int, w2j: int, lateral: float,
          n_catch: int, base: float, wrist: float) -> _Arm:
    """Steps 1-4 of the snap for one target: yaw, wrist, target arm back to H'. Returns
    NVO values so far, ok, reason, swivel angles so far and H' (x, z)."""
    theta = list(th)
    reason = ""
    ok = True
    y0 = list(sc.base)
    for ln, ux, uy, uz, tj in sc.pre:
        ln = ln + (th[tj] if tj >= 0 else 0.0)
        y0[0] += ln * ux
        y0[1] += ln * uy
        y0[2] += ln * uz
    if sc.tool is not None:  # R_n = R_target tool^T: (R t^T)[i][j] = sum_m R[i][m] t[j][m]
        t = sc.tool
        rot = [[sum(rot[i][m] * t[j][m] for m in range(3)) for j in range(3)] for i in range(3)]
    tl = sc.tail
    w = [pos[i] - (rot[i][0] * tl[0] + rot[i][1] * tl[1] + rot[i][2] * tl[2]) - y0[i]
         for i in range(3)]
    p, ex = sc.p, sc.ex
    wx = w[0] * ex[0] + w[1] * ex[1] + w[2] * ex[2]
    wp = w[0] * p[0] + w[1] * p[1] + w[2] * p[2]
    rho = math.hypot(wx, wp)
    beta = math.atan2(wp, wx)
    ratio = lateral / rho if rho > 0 else math.inf
    inside = abs(ratio) > 1.0
    gamma = math.asin(max(-1.0, min(1.0, ratio)))
    if base < 0:
        gamma = math.pi - gamma
    alpha = beta - gamma
    theta[yaw_joint] = yaw_sign * alpha
    if inside:
        ok = False
        reason = (f"target inside the base column (wrist point {rho:.6g} m from the yaw axis, "
                  f"lateral offset {abs(lateral):.6g} m)")
    wpl = (0.0 if inside else rho * math.cos(gamma), w[2])
    ca, sa = math.cos(alpha), math.sin(alpha)
    mrow = [[ca * rot[0][j] + sa * rot[1][j] for j in range(3)],
            [-sa * rot[0][j] + ca * rot[1][j] for j in range(3)],
            [rot[2][j] for j in range(3)]]

    def mv(v: tuple[float, float, float]) -> tuple[float, float, float]:
        return (_dot(tuple(mrow[0]), v), _dot(tuple(mrow[1]), v), _dot(tuple(mrow[2]), v))

    mw = mv(sc.w2)
    lhs = _dot(p, mw)
    x = (lhs - sc.c0) / sc.r if sc.r > 0 else 0.0
    if abs(x) > 1.0 + 1e-12 and ok:
        ok, reason = False, "orientation out of the wrist's reach"
    t1 = sc.t0 + wrist * math.acos(max(-1.0, min(1.0, x)))
    c1, s1 = math.cos(t1), math.sin(t1)
    v = tuple(sc.w2[i] * c1 + sc.w12[i] * s1 + sc.k * sc.w1[i] * (1.0 - c1) for i in range(3))
    vpd = _dot(v, p)
    vp = tuple(v[i] - vpd * p[i] for i in range(3))
    mp = tuple(mw[i] - lhs * p[i] for i in range(3))
    if math.sqrt(_dot(vp, vp)) < WRIST_SINGULAR or math.sqrt(_dot(mp, mp)) < WRIST_SINGULAR:
        phi = 0.0
        for j, s in zip(sc.par, sc.sgn):
            phi += th[j] * s
    else:
        cr = (vp[1] * mp[2] - vp[2] * mp[1], vp[2] * mp[0] - vp[0] * mp[2],
              vp[0] * mp[1] - vp[1] * mp[0])
        phi = math.atan2(_dot(cr, p), _dot(vp, mp))
    nx = _rotv1(sc.w1, -t1, _rotv1(p, -phi, mv(sc.xa)))
    xa, w2 = sc.xa, sc.w2
    cr = (xa[1] * nx[2] - xa[2] * nx[1], xa[2] * nx[0] - xa[0] * nx[2],
          xa[0] * nx[1] - xa[1] * nx[0])
    theta[w1j] = t1
    theta[w2j] = math.atan2(_dot(cr, w2), _dot(xa, nx))
    m = len(sc.par)
    phis = [0.0] * m
    phis[m - 1] = phi

    def rot2(ang: float, vv: tuple[float, float]) -> tuple[float, float]:
        c, s = math.cos(ang), math.sin(ang)
        return (vv[0] * c + vv[1] * s, -vv[0] * s + vv[1] * c)

    lv = rot2(phi, sc.links[m - 1])
    hx, hz = wpl[0] - lv[0], wpl[1] - lv[1]
    for ih in range(m - 2, n_catch - 1, -1):
        phis[ih] = phis[ih + 1] - sc.sgn[ih + 1] * th[sc.par[ih + 1]]
        lv = rot2(phis[ih], sc.links[ih])
        hx, hz = hx - lv[0], hz - lv[1]
    return theta, ok, reason, phis, hx, hz


def _catch1(sc: _Scalars, arm: _Arm, th: list[float], shape: str, elbow: float,
            g_angle: float | None) -> tuple[list[float], bool, str,
                                            tuple[tuple[float, float], ...]]:
    """Step 5 of the snap for one target: the catch with the strategy's shape."""
    theta0, ok, reason, phis0, hx, hz = arm
    theta = list(theta0)
    phis = list(phis0)

    def rot2(ang: float, vv: tuple[float, float]) -> tuple[float, float]:
        c, s = math.cos(ang), math.sin(ang)
        return (vv[0] * c + vv[1] * s, -vv[0] * s + vv[1] * c)

    cx, cz = sc.start
    la, lb = sc.lens[0], sc.lens[1]
    cok = True
    if shape in ("same", "zig"):
        lc = sc.lens[2]
        dx, dz = hx - cx, hz - cz
        ln = math.hypot(dx, dz)
        if ln > 1e-15:
            dx, dz = dx / ln, dz / ln
        else:
            dx, dz = 1.0, 0.0
        nxx, nzz = -dz, dx
        if shape == "same":
            kk = ln * ln + (lc - la) ** 2 - lb * lb
            disc = ln * ln * (la + lc) ** 2 - 4.0 * la * lc * kk
            u = (ln * (la + lc) - math.sqrt(max(disc, 0.0))) / (4.0 * la * lc)
            cok = disc >= 0.0
            sd = sg = elbow
        else:
            u = (ln * ln + (la + lc) ** 2 - lb * lb) / (2.0 * max(ln, 1e-300) * (la + lc))
            sd, sg = elbow, -elbow
        cok = cok and -1.0 - 1e-12 <= u <= 1.0 + 1e-12 and ln > 1e-12
        u = max(-1.0, min(1.0, u))
        sn = math.sqrt(max(1.0 - u * u, 0.0))
        dpt = (cx + la * (u * dx + sd * sn * nxx), cz + la * (u * dz + sd * sn * nzz))
        gpt = (hx + lc * (-u * dx + sg * sn * nxx), hz + lc * (-u * dz + sg * sn * nzz))
        phis[0] = math.atan2(dpt[0] - cx, dpt[1] - cz) - sc.angs[0]
        phis[1] = math.atan2(gpt[0] - dpt[0], gpt[1] - dpt[1]) - sc.angs[1]
        phis[2] = math.atan2(hx - gpt[0], hz - gpt[1]) - sc.angs[2]
    else:
        if shape == "held":
            assert g_angle is not None
            phis[2] = g_angle - sc.angs[2]
            lv = rot2(phis[2], sc.links[2])
            gpt = (hx - lv[0], hz - lv[1])
        else:
            gpt = (hx, hz)
        dx, dz = gpt[0] - cx, gpt[1] - cz
        ln = math.hypot(dx, dz)
        if ln <= 1e-12:  # the fold: D along q_hold's C -> D
            a0 = sum(th[j] * s for j, s in zip(sc.par[:1], sc.sgn[:1])) + sc.angs[0]
            dpt = (cx + la * math.sin(a0), cz + la * math.cos(a0))
            cok = abs(la - lb) < 1e-12
        else:
            dx, dz = dx / ln, dz / ln
            xx = (ln * ln + la * la - lb * lb) / (2.0 * ln)
            h2 = la * la - xx * xx
            cok = h2 >= -1e-18 * la * la
            xx = max(-la, min(la, xx))
            hh = math.sqrt(max(la * la - xx * xx, 0.0))
            dpt = (cx + xx * dx - elbow * hh * dz, cz + xx * dz + elbow * hh * dx)
        phis[0] = math.atan2(dpt[0] - cx, dpt[1] - cz) - sc.angs[0]
        phis[1] = math.atan2(gpt[0] - dpt[0], gpt[1] - dpt[1]) - sc.angs[1]
    if not cok and ok:
        ok = False
        reason = (f"target out of reach for this silhouette (C to H' "
                  f"{math.hypot(hx - cx, hz - cz):.6g} m)")
    prev = 0.0
    for i, (j, s) in enumerate(zip(sc.par, sc.sgn)):
        theta[j] = (phis[i] - prev) * s
        prev = phis[i]
    for j in sc.held:
        theta[j] = th[j]
    return theta, ok, reason, ((cx, cz), dpt, gpt, (hx, hz))


def _source1(sc: _Scalars, theta: list[float], ref: list[float]) -> list[float]:
    q = [(t - o) * s for t, o, s in zip(theta, sc.offset, sc.sign)]
    for j, rotary in enumerate(sc.rotary):
        if not rotary:
            continue
        v = q[j] + TWO_PI * round((ref[j] - q[j]) / TWO_PI)
        if not sc.lo[j] <= v <= sc.hi[j]:
            for kk in (1, -1, 2, -2):
                cand = v + kk * TWO_PI
                if sc.lo[j] <= cand <= sc.hi[j]:
                    v = cand
                    break
        q[j] = v
    return q


def run_one(robot: Robot, target: Array, q0: Array | None, strategy: str, *,
            mode: str = "pose", base: str | None = None, wrist: str | None = None,
            elbow: str | None = None, axis: Any = None, **opts: Any) -> SolverOutput | None:
    """The fast path of :func:`run` for one target (closed-form strategies only); None
    when the request needs the vectorized path (semi-automatic, polish, position mode)."""
    st = structure(robot)
    if (st is None or strategy == "semi-automatic" or mode == "position"
            or opts.get("polish_steps", 0) or opts.get("keep") is not None):
        return None
    sc = _scalars(robot, st)
    ref_q = robot.zero() if q0 is None else np.asarray(q0, dtype=float)
    ref = [float(x) for x in ref_q]
    th = [(x * s + o) for x, s, o in zip(ref, sc.sign, sc.offset)]
    rot = target[:3, :3].tolist()
    pos = [float(x) for x in target[:3, 3]]
    bases = _branch(base, "base", _BASE)
    wrists = _branch(wrist, "wrist", _WRIST)
    elbows = [0.0]
    g_fixed: float | None = None
    if strategy in SHAPES:
        if st.n_catch == 3:
            shape = "same" if SHAPES[strategy][0] == SHAPES[strategy][1] else "zig"
        else:
            shape = "two"
        elbows = [SHAPES[strategy][0]]
    else:  # parallel / telescope
        shape = "held"
        elbows = _branch(elbow, "elbow", _ELBOW)
        if axis is not None:
            g_fixed = float(axis)
        elif q0 is not None:
            g_fixed = sum(th[j] * s for j, s in zip(sc.par[:3], sc.sgn[:3])) + sc.angs[2]
    args = (st.yaw_joint, st.yaw_sign, st.w1_joint, st.w2_joint, st.lateral, st.n_catch)
    best: tuple[float, list[float], bool, str, Any, float, float] | None = None
    arms: dict[tuple[float, float], _Arm] = {}
    for i, (b, w, e) in enumerate((b, w, e) for b in bases for w in wrists for e in elbows):
        g = g_fixed
        arm = arms.get((b, w))
        if arm is None:
            arm = arms[(b, w)] = _arm1(sc, rot, pos, th, *args, b, w)
        if shape == "held" and (g is None or (strategy == "telescope" and axis is None)):
            hx, hz = arm[4], arm[5]
            if g is None:  # no q0: G/H along the line C -> H'
                g = math.atan2(hx - sc.start[0], hz - sc.start[1])
            else:  # telescope: along the motion of H from q0
                ph = [sum(th[j] * s for j, s in zip(sc.par[:k + 1], sc.sgn[:k + 1]))
                      for k in range(3)]
                h0 = list(sc.start)
                for k in range(3):
                    c, s_ = math.cos(ph[k]), math.sin(ph[k])
                    vx, vz = sc.links[k]
                    h0[0] += vx * c + vz * s_
                    h0[1] += -vx * s_ + vz * c
                mx, mz = hx - h0[0], hz - h0[1]
                if math.hypot(mx, mz) >= 1e-9:
                    ang = math.atan2(mx, mz)
                    g = ang + math.pi if math.cos(ang - g) < 0 else ang
        side = e * b  # "above" is the world's up side, front and back
        theta, ok, reason, pts = _catch1(sc, arm, th, shape, side, g)
        q = _source1(sc, theta, ref)
        inside = all(lo <= x <= hi for x, lo, hi in zip(q, sc.lo, sc.hi))
        if q0 is not None:
            dist = 0.0
            for j, (x, r) in enumerate(zip(q, ref)):
                d = x - r
                if sc.rotary[j]:
                    d = (d + math.pi) % TWO_PI - math.pi
                dist += d * d
        else:
            dist = float(i)
        score = dist + (0.0 if ok else 1e12) + (0.0 if inside else 1e6)
        if best is None or score < best[0]:
            best = (score, q, ok, reason, pts, b, w)
        if q0 is None and ok and inside:
            break  # without q0 the first good branch wins
    assert best is not None
    _, q, ok, reason, pts, b, w = best
    (cx, cz), d, g2, (hx, hz) = pts
    lx, lz = hx - cx, hz - cz
    ln = math.hypot(lx, lz) or 1.0
    nx_, nz_ = -lz / ln * b, lx / ln * b
    sd = (d[0] - cx) * nx_ + (d[1] - cz) * nz_ >= 0
    sg = (g2[0] - cx) * nx_ + (g2[1] - cz) * nz_ >= 0
    if st.n_catch == 2:
        label = "elbow-up" if sd else "elbow-down"
    else:
        label = {(True, True): "convex", (False, False): "concave", (True, False): "zigzag-a",
                 (False, True): "zigzag-b"}[(sd, sg)]
    sil = f"{'front' if b > 0 else 'back'}/{label}/{'wrist+' if w > 0 else 'wrist-'}"
    pts_info = {"C": np.array(pts[0]), "D": np.array(d), "G": np.array(g2),
                "H'": np.array(pts[3])}
    return SolverOutput(q=np.array(q), iterations=0, reason=reason or "converged",
                        info={"silhouette": sil, "points": pts_info})


def davenport1(m: list[list[float]], p: tuple[float, float, float],
               w1: tuple[float, float, float], w2: tuple[float, float, float], branch: float,
               phi_pref: float) -> tuple[float, float, float, bool]:
    """:func:`davenport` for one rotation ``m`` (rows); returns ``phi, t1, t2, feasible``."""
    k = _dot(w1, w2)
    w12 = (w1[1] * w2[2] - w1[2] * w2[1], w1[2] * w2[0] - w1[0] * w2[2],
           w1[0] * w2[1] - w1[1] * w2[0])
    c0 = k * _dot(p, w1)
    a = _dot(p, w2) - c0
    b = _dot(p, w12)
    r = math.hypot(a, b)

    def mv(v: tuple[float, float, float]) -> tuple[float, float, float]:
        return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
                m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
                m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])

    mw = mv(w2)
    lhs = _dot(p, mw)
    x = (lhs - c0) / r if r > 0 else 0.0
    feasible = abs(x) <= 1.0 + 1e-12
    t1 = math.atan2(b, a) + branch * math.acos(max(-1.0, min(1.0, x)))
    c1, s1 = math.cos(t1), math.sin(t1)
    v = (w2[0] * c1 + w12[0] * s1 + k * w1[0] * (1 - c1),
         w2[1] * c1 + w12[1] * s1 + k * w1[1] * (1 - c1),
         w2[2] * c1 + w12[2] * s1 + k * w1[2] * (1 - c1))
    vpd = _dot(v, p)
    vp = (v[0] - vpd * p[0], v[1] - vpd * p[1], v[2] - vpd * p[2])
    mp = (mw[0] - lhs * p[0], mw[1] - lhs * p[1], mw[2] - lhs * p[2])
    if math.sqrt(_dot(vp, vp)) < WRIST_SINGULAR or math.sqrt(_dot(mp, mp)) < WRIST_SINGULAR:
        phi = phi_pref
    else:
        cr = (vp[1] * mp[2] - vp[2] * mp[1], vp[2] * mp[0] - vp[0] * mp[2],
              vp[0] * mp[1] - vp[1] * mp[0])
        phi = math.atan2(_dot(cr, p), _dot(vp, mp))
    xa0 = (1.0, 0.0, 0.0) if abs(w2[0]) < 0.9 else (0.0, 1.0, 0.0)
    xa = (w2[1] * xa0[2] - w2[2] * xa0[1], w2[2] * xa0[0] - w2[0] * xa0[2],
          w2[0] * xa0[1] - w2[1] * xa0[0])
    nrm = math.sqrt(_dot(xa, xa))
    xa = (xa[0] / nrm, xa[1] / nrm, xa[2] / nrm)
    nx = _rotv1(w1, -t1, _rotv1(p, -phi, mv(xa)))
    cr = (xa[1] * nx[2] - xa[2] * nx[1], xa[2] * nx[0] - xa[0] * nx[2],
          xa[0] * nx[1] - xa[1] * nx[0])
    return phi, t1, math.atan2(_dot(cr, w2), _dot(xa, nx)), feasible


# ---------------------------------------------------------------------------------------
# auto: the paper's silhouettes in order, the first that closes inside the joint limits
# ---------------------------------------------------------------------------------------

AUTO_ORDER = ("convex", "concave", "zigzag-a", "zigzag-b")


def _auto_shapes(robot: Robot) -> tuple[str, ...]:
    st = structure(robot)
    return AUTO_ORDER if st is not None and st.n_catch == 3 else AUTO_ORDER[:2]


def _auto_batch(robot: Robot, targets: Array, q0: Array | None, **opts: Any) -> SolverOutput:
    """Each silhouette on all targets; per target the first (or, with ``q0``, the nearest)
    that closes inside the limits."""
    outs = [run(robot, targets, q0, name, **opts) for name in _auto_shapes(robot)]
    n = targets.shape[0]
    ref = np.broadcast_to(robot.zero() if q0 is None else np.asarray(q0, dtype=float),
                          (n, robot.dof))
    score = np.empty((len(outs), n))
    for k, out in enumerate(outs):
        good = np.array([r == "converged" for r in out.reason]) & robot.within_limits(out.q)
        base = _wrapdist(robot, out.q, ref) if q0 is not None else np.full(n, float(k))
        score[k] = base + np.where(good, 0.0, 1e12)
    pick = np.argmin(score, axis=0)
    idx = np.arange(n)
    q = np.stack([o.q for o in outs])[pick, idx]
    reasons = [outs[k].reason[i] for i, k in enumerate(pick)]
    labels = [outs[k].info["silhouette"][i] for i, k in enumerate(pick)]
    return SolverOutput(q=q, iterations=np.zeros(n, dtype=int), reason=reasons,
                        info={"silhouette": labels})


def _auto_one(robot: Robot, target: Array, q0: Array | None, **opts: Any) -> SolverOutput:
    best: tuple[float, SolverOutput] | None = None
    for k, name in enumerate(_auto_shapes(robot)):
        out = run_one(robot, target, q0, name, **opts)
        if out is None:
            b = _auto_batch(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                            **opts)
            return SolverOutput(q=b.q[0], reason=b.reason[0],
                                info={"silhouette": b.info["silhouette"][0]})
        good = out.reason == "converged" and bool(robot.within_limits(out.q))
        if good and q0 is None:
            return out
        score = (float(_wrapdist(robot, out.q, np.asarray(q0, dtype=float)))
                 if q0 is not None else float(k)) + (0.0 if good else 1e12)
        if best is None or score < best[0]:
            best = (score, out)
    assert best is not None
    return best[1]


register(Strategy(
    name="parallel-plane",
    solve=_auto_one,
    applies=_applies_shape((2, 3)),
    batch=_auto_batch,
    priority=20,
    description="the paper's parallel-plane snapping, silhouettes convex, concave, zigzag-a, "
                "zigzag-b in that order: the first that closes inside the limits (nearest q0 "
                "when given)",
    all_solutions=all_solutions,
))
