"""SCARA inverse kinematics: closed-form top-view trigonometry (paper, "Special Case SCARA";
docs/ik-strategies.md, "SCARA").

Applies to chains of the form (read from the NVO table)::

    rows whose joints all act along +-z: exactly three rotary (shoulder, elbow, roll, in
    chain order) and one telescope (the stroke), any fixed rows (the horizontal arms)
    then optionally a ball joint: two rotary rows with non-vertical axes, fixed rows after

— the Fig. 3 SCARA and the plain 4-axis SCARA: a 2-D problem in top view, no snapping.
Modes: ``pose`` (with a ball joint the full pose, ``R = Rz(yaw) R3(b1, t1) R3(b2, t2)``
split into yaw and two ball branches; without one only vertical-axis tool rotations),
``position+yaw`` (position and the TCP x axis' heading; ball held at ``q0``), ``position``
(roll and ball held at ``q0``). Elbow ``"left"`` / ``"right"`` of the line shoulder -> roll
axis seen from above, or nearest ``q0`` (``"right"`` without it). Strategies ``scara``
(auto), ``left`` and ``right``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np

from ...chain import Array, IntArray, per_chain
from ...coupling import has_coupling
from ...geometry._vec import add, col, m3, mm, mmt, mv, scale, v3
from ...geometry._vec import rot as rot3
from ...geometry.lines import parallel_sign
from ...geometry.turn_split import turn_split_one
from ...kernels._jit import njit
from ...kernels.limits import copy_row, sq_distance, to_source_row
from ...kernels.measure import measure_row
from ...kernels.path import keep_step, predict
from ...kernels.trig import cos_sin
from ..dispatch import SolverOutput, Strategy, one_target, quick_q0, register
from ..names import Ball, ScaraElbow
from ..options import Option
from ..result import IKResult
from ..verdict import quick_result, strategy_name

if TYPE_CHECKING:
    from ..model import RobotModel as Robot


@dataclass(frozen=True, eq=False)
class ScaraStructure:
    """A SCARA chain in top view (SI).

    z_joints, z_sign : shoulder, elbow, roll joints and +-1 for an axis along +-z.
    stroke, stroke_dir : the telescope joint and +-1 for +-z.
    shoulder : (2,) top-view position of the shoulder axis.
    links : (3, 2) top-view home vectors turning with the shoulder, elbow and roll.
    z0 : height of the last vertical-block point at zero stroke.
    ball_joints, ball_axes : the ball joint's (0 or 2) joints and home axes.
    tail_rows : rows after the vertical block (fixed rows and the ball rows).
    """

    z_joints: IntArray
    z_sign: Array
    stroke: int
    stroke_dir: float
    shoulder: Array
    links: Array
    z0: float
    ball_joints: IntArray
    ball_axes: Array
    tail_rows: IntArray


_Z = np.array([0.0, 0.0, 1.0])


@per_chain
def structure(robot: Robot) -> ScaraStructure | None:
    """The SCARA structure of ``robot``'s chain, or None."""
    ch = robot.chain
    if has_coupling(ch):  # closed forms read one free joint per moving row
        return None
    n = ch.n_rows
    kb = n  # first row of the tail
    for k in range(n):
        if ch.rot_joint[k] >= 0 and parallel_sign(ch.u[k], _Z) == 0.0:
            kb = k
            break
    z_rows = [k for k in range(kb) if ch.rot_joint[k] >= 0]
    t_rows = [k for k in range(kb) if ch.tel_joint[k] >= 0]
    if len(z_rows) != 3 or len(t_rows) != 1 or parallel_sign(ch.u[t_rows[0]], _Z) == 0.0:
        return None
    tail = list(range(kb, n))
    if any(ch.tel_joint[k] >= 0 for k in tail):
        return None
    ball = [k for k in tail if ch.rot_joint[k] >= 0]
    if len(ball) not in (0, 2):
        return None
    vec = ch.length[:, None] * ch.u
    hz = vec[:, :2]
    r1, r2, r3 = z_rows
    links = np.array([hz[r1 + 1:r2 + 1].sum(axis=0), hz[r2 + 1:r3 + 1].sum(axis=0),
                      hz[r3 + 1:kb].sum(axis=0)])
    if np.any(np.linalg.norm(links[:2], axis=1) < 1e-9):
        return None
    return ScaraStructure(
        z_joints=np.array([ch.rot_joint[k] for k in z_rows], dtype=np.intp),
        z_sign=np.array([parallel_sign(ch.u[k], _Z) for k in z_rows]),
        stroke=int(ch.tel_joint[t_rows[0]]),
        stroke_dir=parallel_sign(ch.u[t_rows[0]], _Z),
        shoulder=ch.base[:2] + hz[:r1 + 1].sum(axis=0),
        links=links,
        z0=float(ch.base[2] + vec[:kb, 2].sum()),
        ball_joints=np.array([ch.rot_joint[k] for k in ball], dtype=np.intp),
        ball_axes=ch.u[ball].copy().reshape(len(ball), 3),
        tail_rows=np.array(tail, dtype=np.intp),
    )


@per_chain
def _kernel_args(robot: Robot) -> tuple[tuple[Any, ...], tuple[float, float]]:
    """The chain and structure arrays :func:`_scara_kernel` takes (built once per robot)
    and the arms' reach (m, nearest and farthest)."""
    st = structure(robot)
    assert st is not None
    ch = robot.chain
    tr = st.tail_rows
    a, b = (float(np.linalg.norm(v)) for v in st.links[:2])
    return (np.ascontiguousarray(ch.tool, dtype=float), ch.sign.astype(float),
            ch.offset.astype(float), ch.is_rotary.astype(float),
            robot.limits[:, 0].astype(float), robot.limits[:, 1].astype(float),
            st.z_joints.astype(np.int64), st.z_sign.astype(float), int(st.stroke),
            float(st.stroke_dir), st.shoulder.astype(float), st.links.astype(float),
            float(st.z0), st.ball_joints.astype(np.int64),
            np.ascontiguousarray(st.ball_axes, dtype=float).reshape(-1, 3),
            ch.length[tr].astype(float), np.ascontiguousarray(ch.u[tr], dtype=float),
            ch.rot_joint[tr].astype(np.int64)), (abs(a - b), a + b)


_MODES = {"pose": 0, "position+yaw": 1, "position": 2}


#: Elbow sides (+1 left) tried per ``elbow=`` option; ball branches.
_ELBOWS = {None: np.array([-1.0, 1.0]), "auto": np.array([-1.0, 1.0]),
           "left": np.array([1.0]), "right": np.array([-1.0])}
_BALLS = {True: np.array([1.0]), False: np.array([-1.0])}
_BOTH = np.array([1.0, -1.0])


def run(robot: Robot, targets: Array, q0: Array | None, *, mode: str = "pose",
        elbow: str | None = None, ball: str | None = None, **_: Any) -> SolverOutput:
    """Solve ``targets`` (N, 4, 4); branches not fixed by options are nearest ``q0``
    (source values (N, dof) or (dof,)). One compiled kernel serves N = 1 and large N."""
    st = structure(robot)
    if st is None:
        raise ValueError(f"robot {robot.name!r} is not a SCARA chain")
    n = targets.shape[0]
    ref = np.empty((n, robot.dof))
    ref[:] = robot.zero() if q0 is None else q0
    elbows = _ELBOWS.get(elbow) if isinstance(elbow, str) or elbow is None else None
    if elbows is None:
        hint = (" ('up'/'down' is the parallel-plane arm's elbow; a SCARA elbow is left or "
                "right of the line shoulder -> roll axis seen from above)"
                if elbow in ("up", "down") else "")
        raise ValueError(f"Expected `elbow` to be 'left', 'right' or None, got {elbow!r}{hint}")
    if ball is not None and ball not in ("+", "-", "ball+", "ball-", "auto"):
        raise ValueError(f"Expected `ball` to be '+', '-' (or 'ball+', 'ball-') or None, got "
                         f"{ball!r}")
    if ball == "auto":
        ball = None
    with_ball = st.ball_joints.size == 2 and mode == "pose"
    balls = (_BALLS[ball in ("+", "ball+")] if ball is not None else _BOTH) if with_ball \
        else _BALLS[True]
    q = np.empty((n, robot.dof))
    code = np.empty(n, dtype=np.int64)
    dist = np.empty(n)
    pick = np.empty((n, 2))
    args, reach = _kernel_args(robot)
    _scara_kernel(np.ascontiguousarray(targets, dtype=float), ref, *args,
                  _MODES.get(mode, 1), elbows, balls, q0 is not None, q, code, dist,
                  pick)  # type: ignore[call-arg]
    reasons = [_reason(c, d, reach) for c, d in zip(code.tolist(), dist.tolist())]
    labels = [_label(e, bb, with_ball) for e, bb in pick.tolist()]
    return SolverOutput(q=q, iterations=np.zeros(n, dtype=int), reason=reasons,
                        info={"silhouette": labels})


_REASONS = ("converged", "tool tilt out of the ball joint's reach")


def _reason(code: int, dist: float, reach: tuple[float, float]) -> str:
    """The reason of the kernel's failure ``code`` (0: none; ``dist``: wrist axis to
    shoulder axis, m)."""
    if code < 2:
        return _REASONS[code]
    return (f"target out of reach (wrist axis {dist:.6g} m from the shoulder axis; the "
            f"arms reach {reach[0]:.6g} to {reach[1]:.6g} m)")


def _label(elbow: float, ball: float, with_ball: bool) -> str:
    return ("left" if elbow > 0 else "right") + (
        ("/ball+" if ball > 0 else "/ball-") if with_ball else "")


@njit(cache=True)
def _quick_kernel(target, ref, args, elbows, balls, has_q0, model, limits, q, pick):
    """:func:`_scara_kernel` of one pose ``target`` (4, 4) (mode ``pose``; ``ref`` (1, dof),
    ``args``: :func:`_kernel_args`) into ``q`` (1, dof) and ``pick`` (1, 2), and the
    verdict's measurement of that ``q`` (:func:`r3kin.kernels.measure.measure_row`):
    (code, distance, position error, orientation error, within limits)."""
    code = np.empty(1, dtype=np.int64)
    dist = np.empty(1)
    _scara_kernel(target.reshape((1, 4, 4)), ref, *args, 0, elbows, balls, has_q0, q, code,
                  dist, pick)  # type: ignore[call-arg]
    pe, ae, within = measure_row(q, 0, target, model, limits, 0, np.empty((1, 4, 4)))
    return code[0], dist[0], pe, ae, within


def _quick(robot: Robot, target: Array, q0: Array | None, position_tol: float,
           orientation_tol: float, name: str, fixed: str | None) -> IKResult | None:
    """``Robot.ik`` of one C-contiguous float pose (4, 4) in mode ``pose``, default
    options (``elbow`` ``fixed`` by the strategy), ``q0`` None or (dof,): one compiled call
    and the verdict, what ``run`` + the verdict give (a failure too: the dispatcher takes
    it only when no other strategy follows). None for a ``q0`` that is not finite."""
    if not quick_q0(q0, robot.dof):
        return None
    args, reach = _kernel_args(robot)
    balls, with_ball = _default_balls(robot)
    dof = robot.dof
    ref = np.zeros((1, dof)) if q0 is None else q0.reshape(1, dof)
    q = np.empty((1, dof))
    pick = np.empty((1, 2))
    code, dist, pe, ae, within = _quick_kernel(
        target, ref, args, _ELBOWS[fixed], balls, q0 is not None, robot.chain.model,
        robot.limits, q, pick)
    e, bb = pick[0].tolist()
    if not (math.isfinite(pe) and math.isfinite(ae)):
        return None  # a non-finite q: the verdict's own case
    return quick_result(q[0], pe, ae, within, 0, name, _reason(code, dist, reach),
                        {"silhouette": _label(e, bb, with_ball)}, position_tol,
                        orientation_tol)


def _default_balls(robot: Robot) -> tuple[Array, bool]:
    """The ball branches the default options try (both, nearest ``q0``, for a ball
    joint; else the one) and whether the arm has a ball joint."""
    st = structure(robot)
    assert st is not None
    with_ball = st.ball_joints.size == 2
    return (_BOTH if with_ball else _BALLS[True]), with_ball


@njit(cache=True)
def _follow_kernel(targets, qs, pe_out, ae_out, start, args, elbows, balls, model, limits,
                   ptol, rtol, rotary):
    """Steps ``start >= 1`` on of :func:`r3kin.ik.path.follow` (targets (N, 4, 4), ``qs``
    (N, dof), rows before ``start`` filled), each :func:`_quick_kernel` from the path's
    guess (:func:`r3kin.kernels.path.predict`); a step is kept
    (:func:`r3kin.kernels.path.keep_step`) only when it is solved within the tolerances
    and the limits, continued too. Returns the first step that is not (N when all are)."""
    n, dof = qs.shape
    ref = np.empty((1, dof))
    q = np.empty((1, dof))
    pick = np.empty((1, 2))
    cand = np.empty(dof)
    for k in range(start, n):
        predict(qs, k, False, cand, ref[0])
        code, _dist, pe, ae, within = _quick_kernel(targets[k], ref, args, elbows, balls,
                                                    True, model, limits, q, pick)
        clean = code == 0 and pe <= ptol and ae <= rtol and within
        if not keep_step(clean, q[0], qs, k, pe, ae, rotary, limits, cand, pe_out, ae_out):
            return k
    return n


def follow_steps(robot: Robot, name: str, targets: Array, qs: Array, pe: Array, ae: Array,
                 start: int, position_tol: float, orientation_tol: float) -> tuple[int, str]:
    """Steps ``start`` on of :func:`r3kin.ik.path.follow` with the quick path of the SCARA
    strategy ``name`` (``scara``, ``left``, ``right``; default options) in one compiled
    loop (:func:`_follow_kernel`), writing ``qs``, ``pe``, ``ae`` of the steps it keeps;
    returns the first step left to the per-step path and the strategy's name."""
    fixed = _FIXED[name]
    args, _reach = _kernel_args(robot)
    rotary = np.ascontiguousarray(robot.chain.is_rotary, dtype=float)
    stop = _follow_kernel(targets, qs, pe, ae, start, args, _ELBOWS[fixed],
                          _default_balls(robot)[0], robot.chain.model, robot.limits,
                          position_tol, orientation_tol, rotary)
    return int(stop), strategy_name(name)


@njit(cache=True)
def _tail(tail_len, tail_u, tail_rj, theta):
    """Ball rotation (M3) and tail vector (V3) in the frame before the yaw."""
    rot = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    off = (0.0, 0.0, 0.0)
    for k in range(tail_len.shape[0]):
        u = v3(tail_u, k)
        if tail_len[k] != 0.0:
            off = add(off, scale(tail_len[k], mv(rot, u)))
        if tail_rj[k] >= 0:
            rot = mm(rot, rot3(u, theta[tail_rj[k]]))
    return rot, off


@njit(cache=True)
def _scara_kernel(targets, ref, tool, sign, offset, rotary, lo, hi, z_joints, z_sign, stroke,
                  stroke_dir, shoulder, links, z0, ball_joints, ball_axes, tail_len, tail_u,
                  tail_rj, mode, elbows, balls, has_q0, q_out, code_out, dist_out, pick_out):
    """Top-view closed form for every target and branch (elbow outer, ball inner), the
    branch nearest ``ref`` (or the first, without q0) kept; penalties: 1e12 unsolved
    (code 1 tilt, 2 reach), 1e6 outside the limits."""
    n, dof = ref.shape
    ne, nb = elbows.shape[0], balls.shape[0]
    with_ball = mode == 0 and ball_joints.shape[0] == 2
    a = math.hypot(links[0, 0], links[0, 1])
    b = math.hypot(links[1, 0], links[1, 1])
    ang0 = math.atan2(links[0, 1], links[0, 0])
    ang1 = math.atan2(links[1, 1], links[1, 0])
    sh0, sh1 = shoulder[0], shoulder[1]
    tool_m = m3(tool.reshape(1, 3, 3), 0)
    theta = np.empty(dof)
    q = np.empty(dof)
    for i in range(n):
        rn = mmt(m3(targets, i), tool_m)
        zsum = 0.0
        for m in range(3):
            zsum += (ref[i, z_joints[m]] * sign[z_joints[m]] + offset[z_joints[m]]) * z_sign[m]
        best = np.inf
        for c in range(ne * nb):
            e, bb = elbows[c // nb], balls[c % nb]
            for j in range(dof):
                theta[j] = ref[i, j] * sign[j] + offset[j]
            code = 0
            yaw = zsum
            if with_ball:
                yaw, t1, t2, feas = turn_split_one(rn, (0.0, 0.0, 1.0), v3(ball_axes, 0),
                                                   v3(ball_axes, 1), bb, zsum)
                theta[ball_joints[0]] = t1
                theta[ball_joints[1]] = t2
                if not feas:
                    code = 1
            brot, tail = _tail(tail_len, tail_u, tail_rj, theta)
            if not with_ball and mode != 2:  # heading of the TCP x axis in top view
                xh = mv(brot, col(tool_m, 0))
                yaw = (math.atan2(targets[i, 1, 0], targets[i, 0, 0])
                       - math.atan2(xh[1], xh[0]))
            cy, sy = cos_sin(yaw)
            f0 = targets[i, 0, 3] - (cy * tail[0] - sy * tail[1])
            f1 = targets[i, 1, 3] - (sy * tail[0] + cy * tail[1])
            f2 = targets[i, 2, 3] - tail[2]
            theta[stroke] = (f2 - z0) * stroke_dir
            # top view: shoulder -> elbow -> wrist axis (the roll axis) -> F
            wx = f0 - (cy * links[2, 0] - sy * links[2, 1]) - sh0
            wy = f1 - (sy * links[2, 0] + cy * links[2, 1]) - sh1
            dist = math.hypot(wx, wy)
            x = (dist * dist + a * a - b * b) / (2.0 * max(dist, 1e-300))
            if not (x * x <= a * a * (1 + 1e-12) and dist > 1e-12) and code == 0:
                code = 2
            x = max(-a, min(a, x))
            h = math.sqrt(max(a * a - x * x, 0.0))
            dux, duy = (wx / dist, wy / dist) if dist > 1e-12 else (1.0, 0.0)
            ex = sh0 + x * dux - e * h * duy
            ey = sh1 + x * duy + e * h * dux
            phi1 = math.atan2(ey - sh1, ex - sh0) - ang0
            phi2 = math.atan2(sh1 + wy - ey, sh0 + wx - ex) - ang1
            theta[z_joints[0]] = z_sign[0] * phi1
            theta[z_joints[1]] = z_sign[1] * (phi2 - phi1)
            theta[z_joints[2]] = z_sign[2] * (yaw - phi2)
            inside = to_source_row(theta, ref[i], sign, offset, rotary, lo, hi, q)
            score = sq_distance(q, ref[i], rotary) if has_q0 else float(c)
            score += (1e12 if code != 0 else 0.0) + (0.0 if inside else 1e6)
            if score < best:
                best = score
                copy_row(q, q_out[i])  # (not q_out[i] = q: numba's shape error)
                code_out[i] = code
                dist_out[i] = dist
                pick_out[i, 0] = e
                pick_out[i, 1] = bb


def all_solutions(robot: Robot, target: Array, *, mode: str = "pose", q0: Array | None = None,
                  **_: Any) -> list[SolverOutput]:
    """Both elbows (and both ball branches for full poses); snaps out of reach left out."""
    st = structure(robot)
    assert st is not None
    outs = []
    for e in ("left", "right"):
        for b in (("+", "-") if st.ball_joints.size == 2 and mode == "pose" else ("+",)):
            out = run(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                      mode=mode, elbow=e, ball=b)
            if out.reason[0] == "converged":
                outs.append(SolverOutput(q=out.q[0], reason="converged",
                                         info={"silhouette": out.info["silhouette"][0]}))
    return outs


def _applies(robot: Robot) -> bool:
    return structure(robot) is not None


#: The options of ``scara`` (``left`` / ``right`` fix the elbow and take only ``ball``).
OPTIONS: dict[str, Option] = {
    "elbow": Option("str", None, "elbow side seen from above (default: nearest q0)",
                    ScaraElbow),
    "ball": Option("str", None, "ball joint branch (default: nearest q0)", Ball),
}
#: The elbow each SCARA strategy fixes (None: nearest q0); their quick paths are
#: :func:`_quick` (``follow_steps`` runs them).
_FIXED: dict[str, str | None] = {"scara": None, "left": "left", "right": "right"}
SCARA_QUICK = frozenset(_FIXED)
for _name, _fixed, _prio, _desc in (
    ("scara", None, 10, "SCARA closed form in top view; elbow nearest q0 (or elbow=...)"),
    ("left", "left", None, "SCARA closed form, elbow left of the shoulder-wrist line"),
    ("right", "right", None, "SCARA closed form, elbow right of the shoulder-wrist line"),
):
    _batch = run if _fixed is None else partial(run, elbow=_fixed)
    register(Strategy(name=_name, solve=one_target(_batch), applies=_applies, batch=_batch,
                      priority=_prio, description=_desc, all_solutions=all_solutions,
                      quick=partial(_quick, name=strategy_name(_name), fixed=_fixed),
                      options=OPTIONS if _fixed is None else {"ball": OPTIONS["ball"]}))

