"""SCARA inverse kinematics: closed-form top-view trigonometry (paper, "Special Case SCARA").

Applies to chains of the form (read from the NVO table)::

    rows whose joints all act along +-z: exactly three rotary (shoulder, elbow, roll, in
    chain order) and one telescope (the stroke), any fixed rows (the horizontal arms)
    then optionally a ball joint: two rotary rows with non-vertical axes, fixed rows after

— the Fig. 3 SCARA (A/B shoulder, C/D elbow, E/F roll + stroke, F/G + G/H ball joint,
H/I ... L/M end effector) and the plain 4-axis SCARA. All rotations of the vertical block
are about z, so the arm is a 2-D problem in top view; no snapping is needed.

Modes (``mode=`` of :meth:`Robot.ik`):

``pose`` (default) — with a ball joint, the full 6-D pose: ``R = Rz(yaw) R3(b1, t1)
    R3(b2, t2)`` is split into the yaw and the two ball angles (two ball branches; the
    limits usually leave one). Without a ball joint only vertical-axis tool rotations are
    reachable.
``position+yaw`` — the classic 4-axis task: position and the heading of the TCP x axis in
    top view; the ball joint is held at ``q0`` (default 0).
``position`` — position only; roll and ball held at ``q0``.

Elbow: ``elbow="left"`` / ``"right"`` (the elbow point left / right of the line from the
shoulder axis to the wrist axis, seen from above), or nearest to ``q0`` (``"right"``
without ``q0``). Strategies ``scara`` (auto), ``left`` and ``right``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..chain import Array, per_chain
from ..coupling import has_coupling
from ..rotation import r3_unchecked
from .planar import _wrapdist, davenport, davenport1, to_source
from .solve import SolverOutput, Strategy, register

if TYPE_CHECKING:
    from ..robot import Robot

IntArray = NDArray[np.intp]
_Z = np.array([0.0, 0.0, 1.0])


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


@per_chain
def structure(robot: Robot) -> ScaraStructure | None:
    """The SCARA structure of ``robot``'s chain, or None."""
    return _detect(robot)


def _vertical(u: Array) -> float:
    return float(np.sign(u[2])) if abs(abs(u[2]) - 1.0) < 1e-12 else 0.0


def _detect(robot: Robot) -> ScaraStructure | None:
    ch = robot.chain
    if has_coupling(ch):  # closed forms read one free joint per moving row
        return None
    n = ch.n_rows
    kb = n  # first row of the tail
    for k in range(n):
        if ch.rot_joint[k] >= 0 and _vertical(ch.u[k]) == 0.0:
            kb = k
            break
    z_rows = [k for k in range(kb) if ch.rot_joint[k] >= 0]
    t_rows = [k for k in range(kb) if ch.tel_joint[k] >= 0]
    if len(z_rows) != 3 or len(t_rows) != 1 or _vertical(ch.u[t_rows[0]]) == 0.0:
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
        z_sign=np.array([_vertical(ch.u[k]) for k in z_rows]),
        stroke=int(ch.tel_joint[t_rows[0]]),
        stroke_dir=_vertical(ch.u[t_rows[0]]),
        shoulder=ch.base[:2] + hz[:r1 + 1].sum(axis=0),
        links=links,
        z0=float(ch.base[2] + vec[:kb, 2].sum()),
        ball_joints=np.array([ch.rot_joint[k] for k in ball], dtype=np.intp),
        ball_axes=ch.u[ball].copy().reshape(len(ball), 3),
        tail_rows=np.array(tail, dtype=np.intp),
    )


def _tail(robot: Robot, st: ScaraStructure, theta: Array) -> tuple[Array, Array]:
    """Ball rotation (N, 3, 3) and tail vector (N, 3) in the frame before the yaw."""
    ch = robot.chain
    nt = theta.shape[0]
    rot = np.broadcast_to(np.eye(3), (nt, 3, 3)).copy()
    off = np.zeros((nt, 3))
    for k in st.tail_rows:
        if ch.length[k] != 0.0:
            off += ch.length[k] * (rot @ ch.u[k])
        if ch.rot_joint[k] >= 0:
            rot = rot @ r3_unchecked(ch.u[k], theta[:, ch.rot_joint[k]])
    return rot, off


def _elbow_side(value: Any) -> list[float]:
    if value is None or value == "auto":
        return [-1.0, 1.0]
    if value in ("left", "right"):
        return [1.0 if value == "left" else -1.0]
    raise ValueError(f"Expected `elbow` to be 'left', 'right' or None, got {value!r}")


def _closed_form(robot: Robot, st: ScaraStructure, targets: Array, ref: Array, mode: str,
                 elbow: Array, ball: Array) -> tuple[Array, NDArray[np.bool_], list[str]]:
    """NVO values (N, dof), ok flags and reasons for one elbow side and ball branch each."""
    ch = robot.chain
    nt = targets.shape[0]
    theta_r = np.asarray(ch.joint_values(ref), dtype=float)
    theta = theta_r.copy()
    ok = np.ones(nt, dtype=bool)
    reasons = [""] * nt
    r_n = targets[:, :3, :3] @ ch.tool.T
    zsum = np.sum(theta_r[:, st.z_joints] * st.z_sign, axis=1)  # q0's yaw
    if mode == "pose" and st.ball_joints.size == 2:
        phi, t1, t2, feas, _ = davenport(r_n, _Z, st.ball_axes[0], st.ball_axes[1], ball,
                                         zsum)
        theta[:, st.ball_joints[0]] = t1
        theta[:, st.ball_joints[1]] = t2
        for i in np.flatnonzero(~feas):
            reasons[i] = "tool tilt out of the ball joint's reach"
        ok &= feas
        yaw = phi
        brot, tail = _tail(robot, st, theta)
    else:
        brot, tail = _tail(robot, st, theta)
        if mode == "position":
            yaw = zsum
        else:  # heading of the TCP x axis in top view (position+yaw; pose without ball)
            xt = targets[:, :2, 0]
            xh = (brot @ ch.tool)[:, :2, 0]
            yaw = np.arctan2(xt[:, 1], xt[:, 0]) - np.arctan2(xh[:, 1], xh[:, 0])
    rz = r3_unchecked(_Z, yaw)
    f = targets[:, :3, 3] - np.einsum("nij,nj->ni", rz, tail)
    # Stroke.
    theta[:, st.stroke] = (f[:, 2] - st.z0) * st.stroke_dir
    # Top view: shoulder -> elbow -> wrist axis (the roll axis) -> F.
    c, s = np.cos(yaw), np.sin(yaw)
    l3 = st.links[2]
    wrist = f[:, :2] - np.stack([c * l3[0] - s * l3[1], s * l3[0] + c * l3[1]], axis=1)
    d = wrist - st.shoulder
    dist = np.linalg.norm(d, axis=1)
    a, b = (float(np.linalg.norm(v)) for v in st.links[:2])
    x = (dist**2 + a * a - b * b) / (2.0 * np.maximum(dist, 1e-300))
    reach = (x * x <= a * a * (1 + 1e-12)) & (dist > 1e-12)
    for i in np.flatnonzero(~reach & ok):
        reasons[i] = (f"target out of reach (wrist axis {dist[i]:.6g} m from the shoulder "
                      f"axis; the arms reach {abs(a - b):.6g} to {a + b:.6g} m)")
    ok &= reach
    x = np.clip(x, -a, a)
    h = np.sqrt(np.maximum(a * a - x * x, 0.0))
    safe = np.maximum(dist, 1e-300)[:, None]
    du = np.where(dist[:, None] > 1e-12, d / safe, np.array([1.0, 0.0]))
    left = np.stack([-du[:, 1], du[:, 0]], axis=1)
    elb = st.shoulder + x[:, None] * du + (elbow * h)[:, None] * left
    ang = [np.arctan2(v[1], v[0]) for v in st.links[:2]]
    e1 = elb - st.shoulder
    e2 = wrist - elb
    phi1 = np.arctan2(e1[:, 1], e1[:, 0]) - ang[0]
    phi2 = np.arctan2(e2[:, 1], e2[:, 0]) - ang[1]
    theta[:, st.z_joints[0]] = st.z_sign[0] * phi1
    theta[:, st.z_joints[1]] = st.z_sign[1] * (phi2 - phi1)
    theta[:, st.z_joints[2]] = st.z_sign[2] * (yaw - phi2)
    return theta, ok, reasons


def run(robot: Robot, targets: Array, q0: Array | None, *, mode: str = "pose",
        elbow: str | None = None, ball: str | None = None, **_: Any) -> SolverOutput:
    """Solve ``targets`` (N, 4, 4); branches not fixed by options are nearest ``q0``."""
    st = structure(robot)
    if st is None:
        raise ValueError(f"robot {robot.name!r} is not a SCARA chain")
    n = targets.shape[0]
    ref = np.broadcast_to(robot.zero() if q0 is None else np.asarray(q0, dtype=float),
                          (n, robot.dof)).copy()
    elbows = _elbow_side(elbow)
    balls = [1.0, -1.0] if ball is None else [1.0 if ball in ("+", "ball+") else -1.0]
    if st.ball_joints.size == 0 or mode != "pose":
        balls = [1.0]
    combos = [(e, b) for e in elbows for b in balls]
    nc = len(combos)
    cb = np.repeat(np.array(combos), n, axis=0)
    tt = np.tile(targets, (nc, 1, 1))
    rr = np.tile(ref, (nc, 1))
    theta, ok, reasons = _closed_form(robot, st, tt, rr, mode, cb[:, 0], cb[:, 1])
    q = to_source(robot, theta, rr)
    inside = robot.within_limits(q)
    score = (_wrapdist(robot, q, rr) if q0 is not None else np.repeat(np.arange(nc), n) * 1.0)
    score = score + np.where(ok, 0.0, 1e12) + np.where(inside, 0.0, 1e6)
    pick = np.argmin(score.reshape(nc, n), axis=0)
    idx = pick * n + np.arange(n)
    labels = [("left" if cb[i, 0] > 0 else "right")
              + ("" if st.ball_joints.size == 0 or mode != "pose" else
                 ("/ball+" if cb[i, 1] > 0 else "/ball-")) for i in idx]
    return SolverOutput(q=q[idx], iterations=np.zeros(n, dtype=int),
                        reason=[reasons[i] or "converged" for i in idx],
                        info={"silhouette": labels})


def _r3rows(u: tuple[float, float, float], a: float) -> list[list[float]]:
    c, s = math.cos(a), math.sin(a)
    v = 1.0 - c
    x, y, z = u
    return [[x * x * v + c, x * y * v - z * s, x * z * v + y * s],
            [y * x * v + z * s, y * y * v + c, y * z * v - x * s],
            [z * x * v - y * s, z * y * v + x * s, z * z * v + c]]


def _mm(a: list[list[float]], b: list[list[float]]) -> list[list[float]]:
    return [[a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] for j in range(3)]
            for i in range(3)]


def run_one(robot: Robot, target: Array, q0: Array | None, *, mode: str = "pose",
            elbow: str | None = None, ball: str | None = None, **_: Any) -> SolverOutput:
    """:func:`run` for one target in Python floats (numpy's per-call overhead dominates a
    single target); tests/test_ik_scara.py checks both paths agree."""
    st = structure(robot)
    if st is None:
        raise ValueError(f"robot {robot.name!r} is not a SCARA chain")
    ch = robot.chain
    ref = [float(x) for x in (robot.zero() if q0 is None else np.asarray(q0, dtype=float))]
    sign = ch.sign.tolist()
    off = ch.offset.tolist()
    th = [x * s + o for x, s, o in zip(ref, sign, off)]
    rot = (target[:3, :3] @ ch.tool.T).tolist()
    pos = target[:3, 3].tolist()
    elbows = _elbow_side(elbow)
    balls = [1.0, -1.0] if ball is None else [1.0 if ball in ("+", "ball+") else -1.0]
    nball = int(st.ball_joints.size)
    if nball == 0 or mode != "pose":
        balls = [1.0]
    zj = [int(j) for j in st.z_joints]
    zs = [float(x) for x in st.z_sign]
    zsum = sum(th[j] * s for j, s in zip(zj, zs))
    a = math.hypot(*st.links[0])
    b = math.hypot(*st.links[1])
    ang = [math.atan2(float(v[1]), float(v[0])) for v in st.links[:2]]
    l3 = (float(st.links[2][0]), float(st.links[2][1]))
    sh = (float(st.shoulder[0]), float(st.shoulder[1]))
    lo, hi = robot.limits[:, 0].tolist(), robot.limits[:, 1].tolist()
    rotary = ch.is_rotary.tolist()
    tail_rows = [(float(ch.length[k]), tuple(float(x) for x in ch.u[k]), int(ch.rot_joint[k]))
                 for k in st.tail_rows]
    best: tuple[float, list[float], str, str] | None = None
    for ib, bb in enumerate(balls):
        theta = list(th)
        reason = ""
        if mode == "pose" and nball == 2:
            b1 = tuple(float(x) for x in st.ball_axes[0])
            b2 = tuple(float(x) for x in st.ball_axes[1])
            yaw, t1, t2, feas = davenport1(rot, (0.0, 0.0, 1.0), b1, b2, bb,  # type: ignore[arg-type]
                                           zsum)
            theta[int(st.ball_joints[0])] = t1
            theta[int(st.ball_joints[1])] = t2
            if not feas:
                reason = "tool tilt out of the ball joint's reach"
        brot = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        tail = [0.0, 0.0, 0.0]
        for ln, u, rj in tail_rows:
            if ln != 0.0:
                for i in range(3):
                    tail[i] += ln * (brot[i][0] * u[0] + brot[i][1] * u[1] + brot[i][2] * u[2])
            if rj >= 0:
                brot = _mm(brot, _r3rows(u, theta[rj]))  # type: ignore[arg-type]
        if not (mode == "pose" and nball == 2):
            if mode == "position":
                yaw = zsum
            else:
                t = ch.tool
                xh0 = sum(brot[0][m] * t[m, 0] for m in range(3))
                xh1 = sum(brot[1][m] * t[m, 0] for m in range(3))
                yaw = (math.atan2(float(target[1, 0]), float(target[0, 0]))
                       - math.atan2(xh1, xh0))
        c, s = math.cos(yaw), math.sin(yaw)
        f = [pos[0] - (c * tail[0] - s * tail[1]), pos[1] - (s * tail[0] + c * tail[1]),
             pos[2] - tail[2]]
        theta[st.stroke] = (f[2] - st.z0) * st.stroke_dir
        wx = f[0] - (c * l3[0] - s * l3[1]) - sh[0]
        wy = f[1] - (s * l3[0] + c * l3[1]) - sh[1]
        dist = math.hypot(wx, wy)
        x = (dist * dist + a * a - b * b) / (2.0 * max(dist, 1e-300))
        if not (x * x <= a * a * (1 + 1e-12) and dist > 1e-12) and not reason:
            reason = (f"target out of reach (wrist axis {dist:.6g} m from the shoulder axis; "
                      f"the arms reach {abs(a - b):.6g} to {a + b:.6g} m)")
        x = max(-a, min(a, x))
        h = math.sqrt(max(a * a - x * x, 0.0))
        dux, duy = (wx / dist, wy / dist) if dist > 1e-12 else (1.0, 0.0)
        for ie, e in enumerate(elbows):
            ex_ = sh[0] + x * dux - e * h * duy
            ey_ = sh[1] + x * duy + e * h * dux
            phi1 = math.atan2(ey_ - sh[1], ex_ - sh[0]) - ang[0]
            phi2 = math.atan2(sh[1] + wy - ey_, sh[0] + wx - ex_) - ang[1]
            th2 = list(theta)
            th2[zj[0]] = zs[0] * phi1
            th2[zj[1]] = zs[1] * (phi2 - phi1)
            th2[zj[2]] = zs[2] * (yaw - phi2)
            q = [(t_ - o) * sg for t_, o, sg in zip(th2, off, sign)]
            for j, isrot in enumerate(rotary):
                if isrot:
                    v = q[j] + 2 * math.pi * round((ref[j] - q[j]) / (2 * math.pi))
                    if not lo[j] <= v <= hi[j]:
                        for kk in (1, -1, 2, -2):
                            if lo[j] <= v + kk * 2 * math.pi <= hi[j]:
                                v += kk * 2 * math.pi
                                break
                    q[j] = v
            inside = all(lo_ <= v <= hi_ for v, lo_, hi_ in zip(q, lo, hi))
            if q0 is not None:
                dist2 = 0.0
                for j, (v, r) in enumerate(zip(q, ref)):
                    d = v - r
                    if rotary[j]:
                        d = (d + math.pi) % (2 * math.pi) - math.pi
                    dist2 += d * d
            else:
                dist2 = float(ie * len(balls) + ib)
            score = dist2 + (1e12 if reason else 0.0) + (0.0 if inside else 1e6)
            label = ("left" if e > 0 else "right") + (
                "" if nball == 0 or mode != "pose" else ("/ball+" if bb > 0 else "/ball-"))
            if best is None or score < best[0]:
                best = (score, q, reason, label)
    assert best is not None
    return SolverOutput(q=np.array(best[1]), iterations=0, reason=best[2] or "converged",
                        info={"silhouette": best[3]})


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


def _make(fixed: str | None) -> tuple[Any, Any]:
    def batch(robot: Robot, targets: Array, q0: Array | None, **opts: Any) -> SolverOutput:
        if fixed is not None:
            opts["elbow"] = fixed
        return run(robot, targets, q0, **opts)

    def one(robot: Robot, target: Array, q0: Array | None, **opts: Any) -> SolverOutput:
        if fixed is not None:
            opts["elbow"] = fixed
        return run_one(robot, target, q0, **opts)
    return one, batch


for _name, _fixed, _prio, _desc in (
    ("scara", None, 10, "SCARA closed form in top view; elbow nearest q0 (or elbow=...)"),
    ("left", "left", None, "SCARA closed form, elbow left of the shoulder-wrist line"),
    ("right", "right", None, "SCARA closed form, elbow right of the shoulder-wrist line"),
):
    _one, _batch = _make(_fixed)
    register(Strategy(name=_name, solve=_one, applies=_applies, batch=_batch, priority=_prio,
                      description=_desc, all_solutions=all_solutions))

