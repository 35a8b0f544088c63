"""The FK-measured verdict shared by every IK strategy: target checks, errors, success.

:func:`verdict` is the one place ``success`` is decided: the strategy's ``q`` is measured by
forward kinematics against the target and by the joint limits; a non-finite ``q`` is never a
success. Nothing here runs a solver (see :mod:`r3kin.ik.dispatch`).
"""

from __future__ import annotations

import math
import operator
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import kernels
from ..rotation import rotation_distance
from .names import StrategyName
from .result import CONVERGED_OUTSIDE_LIMITS, Array, IKResult, new_result

if TYPE_CHECKING:
    from .dispatch import SolverOutput
    from .model import RobotModel as Robot

#: Default tolerances (m, rad) on the FK-measured error of the returned ``q``.
DEFAULT_POSITION_TOL = 1e-9
DEFAULT_ORIENTATION_TOL = 1e-9

#: Target modes: full pose, position only, or position plus rotation about the CCR z axis.
MODES = ("pose", "position", "position+yaw")

#: Largest accepted target coordinate (m): beyond it squared distances would overflow.
MAX_COORDINATE = 1e100


def strategy_name(name: str) -> str:
    """A built-in strategy's name as its :class:`StrategyName` member, others unchanged."""
    return _NAMES.get(name, name)


_NAMES: dict[str, str] = {m.value: m for m in StrategyName}


def solver_of_one(out: SolverOutput) -> str | None:
    """The solver of a one-target output (``out.solver`` or its first entry)."""
    s = out.solver
    return s if s is None or isinstance(s, str) else s[0]


def solver_names(strategy: str, out: SolverOutput, n: int) -> list[str]:
    """Per target, the solver that produced ``out.q`` (``out.solver``, else ``strategy``)."""
    s = out.solver
    if s is None:
        return [strategy] * n
    if isinstance(s, str):
        return [s] * n
    return [strategy if x is None else str(x) for x in s]


def check_target(target: ArrayLike, mode: str = "pose") -> Array:
    """Validate a target: ``(4, 4)`` or ``(N, 4, 4)`` homogeneous poses in the CCR (m).

    For ``mode="position"`` a ``(3,)`` or ``(N, 3)`` point is accepted too.
    """
    if mode not in MODES:
        raise ValueError(f"Expected `mode` to be one of {MODES}, got {mode!r}")
    t = np.asarray(target, dtype=float)
    if t.shape == (4, 4) and mode != "position" and kernels.pose_ok(t, MAX_COORDINATE):
        return t  # one valid pose, checked in one compiled call (the checks below)
    if (t.ndim == 3 and t.shape[1:] == (4, 4) and mode != "position" and t.flags.c_contiguous
            and kernels.poses_ok(t, MAX_COORDINATE)):
        return t  # valid poses, likewise
    if mode == "position" and t.shape[-1:] == (3,) and t.ndim in (1, 2):
        pose = np.broadcast_to(np.eye(4), (*t.shape[:-1], 4, 4)).copy()
        pose[..., :3, 3] = t
        t = pose
    if t.shape[-2:] != (4, 4) or t.ndim not in (2, 3):
        raise ValueError(f"Expected `target` to have shape (4, 4) or (N, 4, 4), got {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("Expected a finite `target`, got NaN or inf")
    if np.abs(t).max(initial=0.0) > MAX_COORDINATE:
        raise ValueError(f"Expected `target` entries within +-{MAX_COORDINATE:g} (m), got "
                         f"{float(np.abs(t).max()):g}")
    if np.abs(t[..., 3, :] - _LAST_ROW).max(initial=0.0) > 1e-12:
        raise ValueError("Expected the last row of `target` to be [0, 0, 0, 1]")
    if mode != "position":
        rot = t[..., :3, :3]
        ortho = np.abs(np.swapaxes(rot, -1, -2) @ rot - _EYE3).max(initial=0.0)
        # det by cofactors along the first row (np.linalg.det and np.cross cost ~10 us each)
        r = rot
        det = (r[..., 0, 0] * (r[..., 1, 1] * r[..., 2, 2] - r[..., 1, 2] * r[..., 2, 1])
               - r[..., 0, 1] * (r[..., 1, 0] * r[..., 2, 2] - r[..., 1, 2] * r[..., 2, 0])
               + r[..., 0, 2] * (r[..., 1, 0] * r[..., 2, 1] - r[..., 1, 1] * r[..., 2, 0]))
        if ortho > 1e-6 or np.abs(det - 1.0).max(initial=0.0) > 1e-6:
            raise ValueError("Expected the rotation part of `target` to be a rotation matrix "
                             "(orthonormal, det +1 within 1e-6)")
    return t


_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_EYE3 = np.eye(3)


def evaluate(
    robot: Robot,
    q: Array,
    target: Array,
    *,
    mode: str = "pose",
    position_tol: float = DEFAULT_POSITION_TOL,
    orientation_tol: float = DEFAULT_ORIENTATION_TOL,
) -> tuple[Any, Any, Any, Any]:
    """FK-measured errors of ``q`` (..., dof) against ``target`` (..., 4, 4).

    Returns ``(success, position_error, orientation_error, within_limits)``. For
    ``position+yaw`` the orientation error is the angle between the TCP x axes projected on
    the CCR's xy plane.
    """
    q = np.asarray(q, dtype=float)
    fast = _evaluate_compiled(robot, q, target, mode, position_tol, orientation_tol)
    if fast is not None:
        return fast
    # a non-finite q (or a wrong shape, which robot.fk names): measured in numpy
    pose = robot.fk(q)
    if pose.ndim == 2:
        return _evaluate_one(robot, q, pose, target, mode, position_tol, orientation_tol)
    pos_err = np.linalg.norm(pose[..., :3, 3] - target[..., :3, 3], axis=-1)
    if mode == "pose":
        rot_err = rotation_distance(pose[..., :3, :3], target[..., :3, :3])
    elif mode == "position+yaw":
        a = pose[..., :2, 0]
        b = target[..., :2, 0]
        cross = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
        dot = np.sum(a * b, axis=-1)
        rot_err = np.abs(np.arctan2(cross, dot))
    else:
        rot_err = np.zeros_like(pos_err)
    inside = robot.within_limits(q)
    ok = (pos_err <= position_tol) & (rot_err <= orientation_tol) & inside
    return ok, pos_err, rot_err, inside


def _evaluate_compiled(robot: Robot, q: Array, target: Array, mode: str, position_tol: float,
                       orientation_tol: float) -> tuple[Any, Any, Any, Any] | None:
    """:func:`evaluate` in one compiled call (:func:`r3kin.kernels.measure_batch`) for a
    finite ``q`` of the right shape; None otherwise (numpy measures and names the error)."""
    if q.ndim >= 1 and q.shape[-1] == robot.dof:
        if q.ndim == 1:
            got = _measure_one(robot, q, target, mode)
            if got is not None:
                p, a, inside = got
                ok = p <= position_tol and a <= orientation_tol and inside
                return np.bool_(ok), np.float64(p), np.float64(a), np.bool_(inside)
        else:
            lead = q.shape[:-1]
            m = 1
            for d in lead:
                m *= d
            flat = np.ascontiguousarray(q.reshape(m, robot.dof))
            ts = np.require(np.broadcast_to(target, (*lead, 4, 4)).reshape(m, 4, 4),
                            requirements=("C", "W"))  # one kernel type: writeable C
            out = np.empty((flat.shape[0], 3))
            if kernels.measure_batch(flat, ts, robot.chain.model, robot.limits,
                                     _MODE_CODE[mode], out) == 0:
                perr, aerr = out[:, 0].reshape(lead), out[:, 1].reshape(lead)
                ins = (out[:, 2] > 0.5).reshape(lead)
                return (perr <= position_tol) & (aerr <= orientation_tol) & ins, perr, aerr, ins
    return None


_MODE_CODE = {"pose": 0, "position": 1, "position+yaw": 2}


def _measure_one(robot: Robot, q: Array, target: Array, mode: str
                 ) -> tuple[float, float, bool] | None:
    """Position error (m), orientation error (rad) and the limit test of one finite ``q``
    (dof,) against ``target`` (4, 4): one compiled call (:func:`r3kin.kernels.measure_one`,
    the same row kernel as the batch's loop, so both agree bit for bit); None for a
    non-finite q."""
    if not (q.flags.c_contiguous and target.flags.c_contiguous):
        q, target = np.ascontiguousarray(q), np.ascontiguousarray(target)
    p, a, inside, finite = kernels.measure_one(q, target, robot.chain.model, robot.limits,
                                               _MODE_CODE[mode])
    return (p, a, inside) if finite else None


def _evaluate_one(robot: Robot, q: Array, pose: Array, target: Array, mode: str,
                  position_tol: float, orientation_tol: float) -> tuple[Any, Any, Any, Any]:
    """:func:`evaluate` for one configuration in Python floats (numpy calls on 3x3 arrays
    cost more than the arithmetic). Same formulas as :func:`r3kin.rotation.rotation_angle`."""
    p, t = pose.tolist(), target.tolist()
    pos_err = math.sqrt(sum((p[i][3] - t[i][3]) ** 2 for i in range(3)))
    if mode == "pose":
        # M = R_pose^T R_target; angle = atan2(|vee(M - M^T)| / 2, (tr M - 1) / 2)
        m = [[sum(p[k][i] * t[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        w = (m[2][1] - m[1][2], m[0][2] - m[2][0], m[1][0] - m[0][1])
        rot_err = math.atan2(0.5 * math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2),
                             0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0))
    elif mode == "position+yaw":
        cross = p[0][0] * t[1][0] - p[1][0] * t[0][0]
        dot = p[0][0] * t[0][0] + p[1][0] * t[1][0]
        rot_err = abs(math.atan2(cross, dot))
    else:
        rot_err = 0.0
    lim = robot.limits
    inside = all(lo <= v <= hi for v, lo, hi in zip(q.tolist(), lim[:, 0].tolist(),
                                                    lim[:, 1].tolist()))
    ok = pos_err <= position_tol and rot_err <= orientation_tol and inside
    return np.bool_(ok), np.float64(pos_err), np.float64(rot_err), np.bool_(inside)


def verdict(strategy: str, robot: Robot, out: SolverOutput, t: Array,
            common: dict[str, Any]) -> IKResult:
    """Measure a strategy's output by FK and the limits: the one place success is decided.

    ``IKResult.strategy`` is the solver that produced ``q`` (``out.solver`` when the
    strategy handed off; then ``info["requested"]`` is ``strategy``); a batch solved by
    several solvers says :attr:`StrategyName.MIXED` with the names in ``info["strategy"]``.
    A single pose-mode answer whose strategy measured exactly this ``q`` by FK
    (``out.measured``) keeps those errors (the tolerances and limits are applied here).
    """
    q = np.asarray(out.q, dtype=float)
    info = out.info
    if q.ndim == 1:
        name = strategy_name(strategy if out.solver is None else str(solver_of_one(out)))
        if name != strategy:
            info = {**info, "requested": strategy_name(strategy)}
        finite = all(map(math.isfinite, q.tolist()))
    elif out.solver is None:  # the strategy itself solved every target
        name = strategy_name(strategy)
        info = {**info, "strategy": [name] * q.shape[0]}
        finite = bool(np.isfinite(q).all())
    else:
        names = solver_names(strategy, out, q.shape[0])
        if any(n != strategy for n in names):
            info = {**info, "requested": strategy_name(strategy)}
        members = {n: strategy_name(n) for n in set(names)}
        info = {**info, "strategy": [members[n] for n in names]}
        name = strategy_name(names[0]) if len(set(names)) == 1 else StrategyName.MIXED
        finite = bool(np.isfinite(q).all())
    if finite:
        bad = None
    else:  # never measure (or pass) a non-finite q: errors inf, success False
        bad = ~np.isfinite(q).all(axis=-1)
        q_fk = np.where(bad[..., None], robot.zero(), q)
    ptol, rtol = common["position_tol"], common["orientation_tol"]
    mode = common.get("mode", "pose")
    if q.ndim == 1 and bad is None:
        if out.measured is not None and mode == "pose":
            return _verdict_measured(name, robot, out, ptol, rtol, info)
        got = _measure_one(robot, q, t, mode) if q.shape[0] == robot.dof else None
        if got is not None:  # one compiled FK + error + limits call, Python floats after
            mp, ma, m_in = got
            m_ok = mp <= ptol and ma <= rtol and m_in
            return new_result(q, m_ok, mp, ma, int(out.iterations), name,
                               _reasons(out.reason, m_ok, mp, ma, m_in, ptol, rtol), m_in,
                               info)
    if q.ndim == 2 and bad is None and out.measured is not None and mode == "pose":
        # the errors the strategy measured of exactly these q (no second FK)
        pos_err, rot_err = (np.asarray(x, dtype=float) for x in out.measured)
        inside = np.asarray(robot.within_limits(q), dtype=bool)
        ok = (pos_err <= ptol) & (rot_err <= rtol) & inside
    else:
        ok, pos_err, rot_err, inside = evaluate(robot, q if bad is None else q_fk, t,
                                                **common)
    reason = _reasons(out.reason, ok, pos_err, rot_err, inside, ptol, rtol)
    if bad is not None:
        ok, inside = np.where(bad, False, ok), np.where(bad, False, inside)
        pos_err, rot_err = np.where(bad, np.inf, pos_err), np.where(bad, np.inf, rot_err)
        if q.ndim == 1:
            reason = f"the solver returned a non-finite q ({reason})"
        else:
            reason = [f"the solver returned a non-finite q ({r})" if b else r
                      for r, b in zip(reason, bad)]
    if q.ndim == 1:
        return IKResult(q, bool(ok), float(pos_err), float(rot_err), int(out.iterations),
                        name, reason, bool(inside), info)
    return IKResult(q, np.asarray(ok, dtype=bool), np.asarray(pos_err, dtype=float),
                    np.asarray(rot_err, dtype=float), np.asarray(out.iterations), name, reason,
                    np.asarray(inside, dtype=bool), info)


def _verdict_measured(name: str, robot: Robot, out: SolverOutput, ptol: float,
                      rtol: float, info: dict[str, Any] | None = None) -> IKResult:
    """The verdict of a ``q`` the strategy measured by FK already (the same ``q`` against
    the same target, ``out.measured``): those errors, the tolerances and the limits, in
    Python floats."""
    q = np.asarray(out.q, dtype=float)
    assert out.measured is not None
    p, a = out.measured
    lo, hi = limit_lists(robot)
    ql = q.tolist()
    inside = all(map(operator.le, lo, ql)) and all(map(operator.le, ql, hi))
    ok = p <= ptol and a <= rtol and inside
    if ok:
        reason = out.reason or "converged"
    elif not inside and out.reason == "converged":  # _reasons' text, formed at once
        reason = CONVERGED_OUTSIDE_LIMITS
    else:
        reason = _reasons(out.reason, ok, p, a, inside, ptol, rtol)
    return new_result(q, ok, p, a, int(out.iterations), name, reason, inside,
                       out.info if info is None else info)


def quick_result(q: Array, p: float, a: float, inside: bool, iterations: int, name: str,
                 raw: str, info: dict[str, Any], ptol: float, rtol: float) -> IKResult:
    """The verdict of one finite ``q`` (dof,) whose FK errors ``p`` (m), ``a`` (rad) and
    limit test ``inside`` a strategy's compiled quick path measured: the tolerances
    applied and the reason ``raw`` corrected as :func:`verdict` does (the same fields, bit
    for bit). The one result builder of every ``Strategy.quick``."""
    ok = p <= ptol and a <= rtol and inside
    reason = raw if ok and raw else _reasons(raw, ok, p, a, inside, ptol, rtol)
    return new_result(q, ok, p, a, iterations, name, reason, inside, info)


def limit_lists(robot: Robot) -> tuple[list[float], list[float]]:
    """``robot.limits`` as two lists of floats (cached by the identity of the limits
    array, which ``Robot`` caches)."""
    lim = robot.limits
    hit = _LIMIT_LISTS.get(id(lim))
    if hit is None or hit[0] is not lim:
        if len(_LIMIT_LISTS) > 256:
            _LIMIT_LISTS.clear()
        hit = _LIMIT_LISTS[id(lim)] = (lim, lim[:, 0].tolist(), lim[:, 1].tolist())
    return hit[1], hit[2]


_LIMIT_LISTS: dict[int, tuple[Array, list[float], list[float]]] = {}


def _reasons(raw: Any, ok: Any, pos: Any, rot: Any, inside: Any, ptol: float,
             rtol: float) -> Any:
    """The solver's reason, corrected where the FK check disagrees with it."""
    if ok is True and type(raw) is str:  # the common one-target success
        return raw if raw else "converged"
    def one(r: str, ok: bool, p: float, a: float, lim: bool) -> str:
        if ok:
            return r if r else "converged"
        if not lim:
            return f"{r}; solution outside joint limits" if r else "solution outside joint limits"
        if r in ("", "converged"):
            return f"residual {p:.3g} m / {a:.3g} rad above tolerance {ptol:g} m / {rtol:g} rad"
        return r
    if np.ndim(ok) == 0:
        return one(str(raw), bool(ok), float(pos), float(rot), bool(inside))
    raws = raw if isinstance(raw, list) else [raw] * len(ok)
    out = [r if r else "converged" for r in map(str, raws)]  # one(...) of a success
    for k in np.flatnonzero(~np.asarray(ok, dtype=bool)).tolist():
        out[k] = one(str(raws[k]), False, float(pos[k]), float(rot[k]), bool(inside[k]))
    return out
