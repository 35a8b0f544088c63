"""Continuous path control: a straight-line helper and :func:`follow` (pure numpy, no I/O;
docs/ik-strategies.md, "Paths").

``follow`` solves the poses in order, each from the previous solution: held joints stay,
and every branch the strategy leaves open is the one nearest the *linear prediction*
``2 q[k-1] - q[k-2]`` (semi-automatic snaps every step from the hand pose ``q0``, so its
silhouette holds). With one strategy the silhouette stays and the joints move
continuously: ``|dq| <= L |dx|`` with ``L`` the largest norm of the strategy's inverse
along the path (:attr:`Motion.lipschitz`; halving the steps halves the largest joint step).
Telescope (paper Fig. 5c-f, 6d) fixes ``G/H``'s direction once, along the motion of ``H'``
from the first to the last pose; through the stretched singularity (``E/F`` collinear with
``C/D``) the prediction picks the branch that passes *through* it, as the paper describes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..chain import Array
from ..kernels.path import continue_from, predict
from ..rotation import quaternion, quaternion_matrix
from .dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    chain_of,
    check_target,
    quick_request,
    quick_strategy,
    solve,
)
from .names import StrategyName
from .options import check_q0
from .result import IKResult

if TYPE_CHECKING:
    from .model import RobotModel as Robot


@dataclass(frozen=True)
class Motion:
    """A solved joint trajectory (SI). ``N`` steps.

    q : (N, dof) joint values, continuous (rotary joints are not wrapped between steps).
    targets : (N, 4, 4) the requested poses.
    tcp : (N, 3) TCP positions reached (FK of ``q``), m.
    deviation : (N,) TCP position deviation from the target, m.
    orientation_error : (N,) rad.
    success : (N,) bool, per step as in :class:`~r3kin.ik.IKResult`.
    reasons : per step.
    joint_steps : (N - 1,) largest joint change per step (rad or m, infinity norm).
    lipschitz : largest ``joint_steps / |dx|`` over steps that move (rad per m).
    strategy : the solver that produced the steps (as :attr:`IKResult.strategy`; ``"mixed"``
        with the per-step names in ``info["strategy"]`` when several did).
    info : ``"start"`` — why step 0 is not ``q0`` when a ``q0`` was given and step 0
        differs from it (see :func:`start_note`); ``"axis"`` for ``telescope``.
    """

    q: Array
    targets: Array
    tcp: Array
    deviation: Array
    orientation_error: Array
    success: NDArray[np.bool_]
    reasons: list[str]
    joint_steps: Array
    lipschitz: float
    strategy: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Every step succeeded."""
        return bool(np.all(self.success))

    @property
    def max_deviation(self) -> float:
        return float(np.max(self.deviation)) if self.deviation.size else 0.0


# ---------------------------------------------------------------------------------------
# Straight line with slerp
# ---------------------------------------------------------------------------------------


def line(pose_a: ArrayLike, pose_b: ArrayLike, steps: int) -> Array:
    """``steps`` poses (steps, 4, 4) from ``pose_a`` to ``pose_b`` inclusive: position linear,
    orientation by spherical linear interpolation (the shorter way), both at the same rate."""
    a = check_target(pose_a)
    b = check_target(pose_b)
    if a.ndim != 2 or b.ndim != 2:
        raise ValueError("Expected `pose_a` and `pose_b` of shape (4, 4)")
    if int(steps) != steps or steps < 2:
        raise ValueError(f"Expected `steps` to be an integer >= 2, got {steps!r}")
    t = np.linspace(0.0, 1.0, int(steps))
    qa, qb = quaternion(a[:3, :3]), quaternion(b[:3, :3])  # w >= 0; the sign is free
    dot = float(qa @ qb)
    if dot < 0.0:
        qb, dot = -qb, -dot
    if dot > 1.0 - 1e-12:
        quat = qa[None] + t[:, None] * (qb - qa)[None]
    else:
        om = math.acos(min(dot, 1.0))
        quat = (np.sin((1.0 - t) * om)[:, None] * qa + np.sin(t * om)[:, None] * qb) / math.sin(om)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    out = np.zeros((int(steps), 4, 4))
    out[:, :3, :3] = quaternion_matrix(quat)
    out[:, :3, 3] = a[:3, 3] + t[:, None] * (b[:3, 3] - a[:3, 3])
    out[:, 3, 3] = 1.0
    return out


# ---------------------------------------------------------------------------------------
# Following a path
# ---------------------------------------------------------------------------------------


def follow(robot: Robot, poses: ArrayLike, *, strategy: str | None = None,
           q0: ArrayLike | None = None, mode: str = "pose", **options: Any) -> Motion:
    """Solve ``poses`` (N, 4, 4) in order with one strategy; see the module docstring.

    ``q0`` (dof,) selects the start branches and supplies the held joints; options are
    passed to the strategy (e.g. ``base``, ``wrist``, ``elbow``, ``axis``). Steps that fail
    keep the previous ``q`` (the trajectory never contains NaN) and are marked. Each step
    is what one :func:`~r3kin.ik.dispatch.solve` gives (telescope's fixed axis on the quick
    path too, :func:`~r3kin.ik.strategies.planar.quick_axis`); the steps a snap strategy's
    or SCARA's quick kernel solves cleanly run in one compiled loop (:func:`_compiled_loop`).
    """
    targets = check_target(poses, mode)
    if targets.ndim == 2:
        targets = targets[None]
    n = targets.shape[0]
    prev = check_q0(robot, q0, None)
    opts = dict(options)
    if strategy == "telescope" and "axis" not in opts and n >= 2:
        from .strategies.planar import telescope_axis

        opts["axis"] = telescope_axis(robot, targets[0], targets[-1], prev)
    step = _stepper(robot, strategy, mode, opts)
    loop = _compiled_loop(robot, strategy, mode, opts)
    semi = strategy == "semi-automatic" and prev is not None
    qs = np.empty((n, robot.dof))
    dev = np.empty(n)
    rot = np.empty(n)
    ok = np.zeros(n, dtype=bool)
    reasons: list[str] = []
    solvers: list[str] = []
    rotary = np.ascontiguousarray(robot.chain.is_rotary, dtype=float)
    limits = robot.limits  # (the follow kernels' type: one compile of continue_from)
    cand = np.empty(robot.dof)
    hand = None if not semi else np.array(prev, dtype=float)  # own, writeable copies:
    flat = np.array(targets, dtype=float, order="C")  # the compiled loop's argument types
    k = 0
    while k < n:
        if loop is not None and k >= 1:  # the clean steps in one compiled call
            stop, name = loop(flat, qs, dev, rot, k, hand)
            ok[k:stop] = True
            reasons.extend(["converged"] * (stop - k))
            solvers.extend([name] * (stop - k))
            k = stop
            if k == n:
                break
        guess = prev
        if k >= 1:  # semi-automatic: the hand pose (its silhouette holds), else linear
            guess = np.empty(robot.dof)
            predict(qs, k, semi, cand if hand is None else hand, guess)
        res = step(targets[k], guess)
        solvers.append(res.strategy)
        q = np.asarray(res.q, dtype=float)
        success, reason = bool(res.success), str(res.reason)
        if k > 0:  # unwrap rotary joints to the previous step (continuous angles)
            bad = continue_from(q, qs[k - 1], rotary, limits, cand)
            if bad < 0:
                q = cand
            elif success:  # the continuous value leaves the limits: a 2 pi jump, refused
                success = False
                reason = (f"joint {robot.joint_names[bad]!r} would leave its limits here "
                          f"(continuing needs {cand[bad]:.6g}); refused instead of a jump")
        if not success and k > 0:
            q = qs[k - 1]
        qs[k] = q
        ok[k] = success
        reasons.append(reason)
        dev[k] = float(res.position_error)
        rot[k] = float(res.orientation_error)
        k += 1
    used = (StrategyName.NONE if not solvers else
            solvers[0] if len(set(solvers)) == 1 else StrategyName.MIXED)
    info: dict[str, Any] = {"axis": opts.get("axis")} if "axis" in opts else {}
    if used == StrategyName.MIXED:
        info["strategy"] = solvers
    note = None if prev is None else start_note(robot, prev, qs[0], targets[0], used)
    if note is not None:
        info["start"] = note
    pose = robot.fk(qs)
    dev = np.linalg.norm(pose[:, :3, 3] - targets[:, :3, 3], axis=1)
    steps = np.max(np.abs(np.diff(qs, axis=0)), axis=1) if n > 1 else np.zeros(0)
    dx = np.linalg.norm(np.diff(targets[:, :3, 3], axis=0), axis=1) if n > 1 else np.zeros(0)
    moving = dx > 1e-12
    lip = float(np.max(steps[moving] / dx[moving])) if np.any(moving) else 0.0
    return Motion(q=qs, targets=targets, tcp=pose[:, :3, 3], deviation=dev,
                  orientation_error=rot, success=ok, reasons=reasons, joint_steps=steps,
                  lipschitz=lip, strategy=used, info=info)


def _compiled_loop(robot: Robot, strategy: str | None, mode: str,
                   opts: dict[str, Any]) -> Callable[..., tuple[int, str]] | None:
    """``(targets, qs, pe, ae, start, hand) -> (stop, name)``: the steps from ``start`` on
    that the quick path solves cleanly, in one compiled loop (``follow_steps`` of the
    snap strategies, :mod:`~r3kin.ik.strategies.planar`, and of SCARA), for a request
    whose steps would all take that quick path (mode ``pose``, default tolerances, no
    options but a float ``axis`` for parallel / telescope); None otherwise."""
    axis = opts.get("axis")
    if mode != "pose" or set(opts) - {"axis"} or (axis is not None and not (
            isinstance(axis, float) and math.isfinite(axis))):
        return None
    strat = quick_strategy(robot, strategy, "quick")
    if strat is None:
        return None
    from .strategies import planar, scara

    name, ptol, rtol = strat.name, DEFAULT_POSITION_TOL, DEFAULT_ORIENTATION_TOL
    if name in scara.SCARA_QUICK and axis is None:
        def scara_loop(targets: Array, qs: Array, pe: Array, ae: Array, start: int,
                       hand: Array | None) -> tuple[int, str]:
            return scara.follow_steps(robot, name, targets, qs, pe, ae, start, ptol, rtol)

        return scara_loop
    if name not in planar.SNAP_QUICK or (axis is not None and
                                         name not in ("parallel", "telescope")):
        return None
    key = None if name == "parallel-plane" else name

    def snap_loop(targets: Array, qs: Array, pe: Array, ae: Array, start: int,
                  hand: Array | None) -> tuple[int, str]:
        return planar.follow_steps(robot, key, targets, qs, pe, ae, start, hand, axis, ptol,
                                   rtol)

    return snap_loop


def _stepper(robot: Robot, strategy: str | None, mode: str,
             opts: dict[str, Any]) -> Callable[[Array, Array | None], IKResult]:
    """One step of :func:`follow`: ``(target (4, 4), guess (dof,) or None) -> IKResult``,
    what ``solve(robot, target, q0=guess, strategy=..., mode=..., **opts)`` returns."""
    axis = opts.get("axis")
    if (strategy == "telescope" and set(opts) == {"axis"} and isinstance(axis, float)
            and math.isfinite(axis)):
        from .strategies.planar import quick_axis

        single = len(chain_of(robot, strategy)) == 1

        def telescope(target: Array, guess: Array | None) -> IKResult:
            if quick_request(target, mode, DEFAULT_POSITION_TOL, DEFAULT_ORIENTATION_TOL,
                             guess):
                res = quick_axis(robot, target, guess, DEFAULT_POSITION_TOL,
                                 DEFAULT_ORIENTATION_TOL, "telescope", axis)
                if res is not None and (res.success or single):
                    return res
            return solve(robot, target, q0=guess, strategy=strategy, mode=mode, **opts)

        return telescope

    def general(target: Array, guess: Array | None) -> IKResult:
        return solve(robot, target, q0=guess, strategy=strategy, mode=mode, **opts)

    return general


def start_note(robot: Robot, q0: Array, q_first: Array, first: Array,
               strategy: str) -> str | None:
    """Why step 0 (``q_first``) is not ``q0``, or None when it is (rotary joints modulo
    2 pi, 1e-9 rad / m)."""
    d = q_first - q0
    rot = robot.chain.is_rotary
    d = np.where(rot, np.remainder(d + math.pi, 2 * math.pi) - math.pi, d)
    if not d.size or float(np.max(np.abs(d))) <= 1e-9:
        return None
    j = int(np.argmax(np.abs(d)))
    change = (f"joint {robot.joint_names[j]!r} differs by {float(d[j]):.6g} "
              f"{'rad' if rot[j] else 'm'}")
    p = robot.fk(q0)
    if float(np.linalg.norm(p[:3, 3] - first[:3, 3])) > 1e-9 or \
            float(np.max(np.abs(p[:3, :3] - first[:3, :3]))) > 1e-9:
        return f"step 0 is not q0 ({change}): the start pose is not q0's pose"
    return (f"step 0 is not q0 ({change}): strategy {str(strategy)!r} reaches q0's pose "
            f"with its own silhouette (q0 only picks the open branches and held joints); "
            f"strategy 'semi-automatic' or 'numeric' starts at q0")
