"""The paper's snap strategies on the compiled snap: convex, concave, zigzag-a/b,
parallel, telescope, semi-automatic and the automatic ``parallel-plane`` (registered here).

Every branch not fixed by the strategy or an option is the one nearest ``q0`` (front,
wrist+, elbow up without ``q0``). One compiled path (:mod:`.snap_kernel`) serves one target
and a batch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ....chain import Array, per_chain
from ....kernels._jit import entry_point
from ...dispatch import SolverOutput, Strategy, quick_q0, register
from ...names import ArmElbow, Base, Wrist
from ...options import Option
from ...result import IKResult
from ...verdict import quick_result, strategy_name
from . import snap_kernel as K
from .labels import _ang, label_table, link_angles, silhouette
from .semi_kernel import silhouette_changed
from .structure import PlanarStructure, kernel_args, structure

if TYPE_CHECKING:
    from ...model import RobotModel as Robot

BoolArray = NDArray[np.bool_]
TWO_PI = 2.0 * math.pi
#: Newton polish stops when the FK residual is below this (m and rad).
POLISH_TOL = 1e-13

#: Sides (D, G) of the line C -> H' for the three-arm silhouettes.
SHAPES: dict[str, tuple[float, float]] = {
    "convex": (1.0, 1.0),
    "concave": (-1.0, -1.0),
    "zigzag-a": (1.0, -1.0),
    "zigzag-b": (-1.0, 1.0),
}
_SHAPE_CODE = {"same": K.SAME, "zig": K.ZIG, "two": K.TWO, "held": K.HELD, "semi": K.SEMI}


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


@per_chain
def _label_table(robot: Robot) -> list[str]:
    st = structure(robot)
    assert st is not None
    return label_table(st.n_catch)


def _theta_ref(robot: Robot, q: Array) -> Array:
    return np.asarray(robot.chain.joint_values(q), dtype=float)


def _reasons(st: PlanarStructure, code: NDArray[np.int64], rho: Array, pts: Array,
             semi: bool) -> list[str]:
    """Reason texts of the failure codes of :mod:`.snap_kernel` (first failure wins)."""
    if not code.any():
        return [""] * code.shape[0]
    out = []
    reach = float(np.sum(np.linalg.norm(st.links[:3], axis=1)))
    for i, c in enumerate(code.tolist()):
        if c == 0:
            out.append("")
        elif c == 1:
            out.append(f"target inside the base column (wrist point {rho[i]:.6g} m from the "
                       f"yaw axis, lateral offset {abs(st.lateral):.6g} m)")
        elif c == 2:
            out.append("orientation out of the wrist's reach")
        else:
            dist = float(np.linalg.norm(pts[i, 3] - pts[i, 0]))
            if semi and dist <= reach:
                out.append(f"no closing pose keeps q0's silhouette (C to H' {dist:.6g} m)")
            else:
                out.append(f"target out of reach for this silhouette (C to H' {dist:.6g} m)")
    return out


def snap(robot: Robot, st: PlanarStructure, targets: Array, q_hold: Array, *, shape: str,
         base: Array, wrist: Array, elbow: Array | None = None,
         g_angle: Array | None = None) -> Snap:
    """The snap process for ``targets`` (N, 4, 4), branch choices per target.

    shape : ``"same"``/``"zig"`` (three catching arms; sides from ``elbow`` as (N, 2)),
        ``"two"`` (two catching arms, ``elbow`` (N,) side of D), ``"held"`` (``G/H`` held
        at absolute angle ``g_angle`` (N,), ``C/D`` + ``E/F`` catch with side ``elbow``) or
        ``"semi"`` (semi-automatic).
    base : (N,) +1 front / -1 back; wrist : (N,) +-1 branch of the wrist split.
    q_hold : (N, dof) source values supplying held joints and singular-wrist preferences.
    """
    n = targets.shape[0]
    el = np.ones((n, 2)) if elbow is None else np.asarray(elbow, dtype=float)
    el = el if el.ndim == 2 else np.stack([el, el], axis=1)
    theta = np.empty((n, robot.dof))
    pts = np.empty((n, 4, 2))
    code = np.empty(n, dtype=np.int64)
    rho = np.empty(n)
    g = np.zeros(n) if g_angle is None else np.asarray(g_angle, dtype=float)
    K.snap_batch(np.ascontiguousarray(targets, dtype=float), _theta_ref(robot, q_hold),
                 _SHAPE_CODE[shape], np.asarray(base, dtype=float),
                 np.asarray(wrist, dtype=float), np.ascontiguousarray(el[:, 0]),
                 np.ascontiguousarray(el[:, 1]), 0, g, *kernel_args(robot)[:23], theta, pts,
                 code, rho)  # type: ignore[call-arg]
    return Snap(theta, code == 0, _reasons(st, code, rho, pts, shape == "semi"), pts[:, 0],
                pts[:, 1], pts[:, 2], pts[:, 3])


def to_source(robot: Robot, theta: Array, ref: Array) -> Array:
    """Source joint values of NVO values ``theta``; rotary joints wrapped by 2 pi into their
    limits, nearest to ``ref`` (N, dof)."""
    q = np.empty(theta.shape)
    K.to_source_batch(np.ascontiguousarray(theta, dtype=float),
                      np.ascontiguousarray(ref, dtype=float), *kernel_args(robot)[23:],
                      q)  # type: ignore[call-arg]
    return q


def _pose_error(robot: Robot, q: Array, targets: Array) -> tuple[Array, Array]:
    from ....rotation import rotation_log

    pose = robot.fk(q)
    e = np.empty((q.shape[0], 6))
    e[:, :3] = targets[:, :3, 3] - pose[:, :3, 3]
    e[:, 3:] = rotation_log(targets[:, :3, :3] @ np.swapaxes(pose[:, :3, :3], 1, 2))[0]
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



def _branch(value: Any, name: str, words: dict[str, float]) -> list[float]:
    if value is None or value == "auto":
        return list(dict.fromkeys(words.values()))
    if value in words:
        return [words[value]]
    if name == "elbow" and value in ("left", "right"):
        raise ValueError(f"Expected `elbow` to be 'up' or 'down' (D above / below the line "
                         f"C -> H'), got {value!r}: 'left'/'right' name a SCARA elbow side")
    raise ValueError(f"Expected `{name}` to be one of {sorted(words)} or None, got {value!r}")


_BASE = {"front": 1.0, "back": -1.0}
_WRIST = {"+": 1.0, "-": -1.0, "wrist+": 1.0, "wrist-": -1.0}
_ELBOW = {"up": 1.0, "down": -1.0}


def _prepare(robot: Robot, targets: Array, q0: Array | None, mode: str) -> tuple[Array, Array]:
    n = targets.shape[0]
    ref = np.empty((n, robot.dof))
    ref[:] = robot.zero() if q0 is None else q0
    if mode == "position":  # orientation free: keep the one of q0 (or mechanical zero)
        targets = targets.copy()
        targets[:, :3, :3] = robot.fk(ref)[:, :3, :3]
    return targets, ref


def _g_angle(st: PlanarStructure, theta: Array) -> Array:
    """Absolute in-plane angle (rad, from +z towards +x) of the third arm G/H."""
    return link_angles(st, theta)[:, 2] + _ang(st.links[2])


def _group(st: PlanarStructure, strategy: str, base: str | None, wrist: str | None,
           elbow: str | None) -> list[tuple[float, float, float, float, float]]:
    """The branch combinations (shape code, base, wrist, side of D, side of G) a strategy
    tries; "above" is the world's up side, front and back: the sides flip with the base."""
    bases = _branch(base, "base", _BASE)
    wrists = _branch(wrist, "wrist", _WRIST)
    sides: list[tuple[float, float]] = [(1.0, 1.0)]
    if strategy in SHAPES:
        sides = [SHAPES[strategy]]
        if st.n_catch == 3:
            shape = "same" if SHAPES[strategy][0] == SHAPES[strategy][1] else "zig"
        else:
            shape = "two"
    elif strategy in ("parallel", "telescope"):
        shape = "held"
        sides = [(e, e) for e in _branch(elbow, "elbow", _ELBOW)]
    elif strategy == "semi-automatic":
        shape = "semi" if st.n_catch == 3 else "two"
        if shape == "two":
            sides = [(e, e) for e in _branch(elbow, "elbow", _ELBOW)]
    else:  # pragma: no cover - guarded by the registry
        raise ValueError(f"unknown planar strategy {strategy!r}")
    code = float(_SHAPE_CODE[shape])
    return [(code, b, w, sd * b, sg * b) for b in bases for w in wrists for sd, sg in sides]


_COMBOS: dict[tuple[Any, ...], tuple[Array, NDArray[np.int64]]] = {}


def _combos(st: PlanarStructure, strategies: tuple[str, ...], base: str | None,
            wrist: str | None, elbow: str | None) -> tuple[Array, NDArray[np.int64]]:
    """:func:`_group` of each strategy stacked (K, 5) and the group bounds (G + 1,),
    memoised per option set (the arrays are read-only)."""
    key = (st.n_catch, strategies, base, wrist, elbow)
    hit = _COMBOS.get(key) if all(isinstance(v, str | None) for v in key[2:]) else None
    if hit is None:
        groups = [_group(st, name, base, wrist, elbow) for name in strategies]
        combos = np.array([c for g in groups for c in g])
        bounds = np.cumsum([0] + [len(g) for g in groups]).astype(np.int64)
        combos.flags.writeable = bounds.flags.writeable = False
        hit = (combos, bounds)
        if all(isinstance(v, str | None) for v in key[2:]):
            _COMBOS[key] = hit
    return hit


def _solve(robot: Robot, st: PlanarStructure, targets: Array, ref: Array, has_q0: bool,
           combos: Array, bounds: NDArray[np.int64], g_mode: int,
           g_value: Array) -> tuple[Array, Array, BoolArray, list[str], list[str]]:
    """The compiled branch choice over groups of combinations (see
    :func:`.snap_kernel.solve_batch`): q, points (N, 4, 2), ok, reasons, labels."""
    n = targets.shape[0]
    q = np.empty((n, robot.dof))
    theta = np.empty((n, robot.dof))
    pts = np.empty((n, 4, 2))
    code = np.empty(n, dtype=np.int64)
    rho = np.empty(n)
    pick = np.empty(n, dtype=np.int64)
    bits = np.empty(n, dtype=np.int64)
    K.solve_batch(np.ascontiguousarray(targets, dtype=float), ref, _theta_ref(robot, ref),
                  combos, bounds, g_mode, g_value, has_q0, *kernel_args(robot), q, theta,
                  pts, code, rho, pick, bits)  # type: ignore[call-arg]
    semi = bool(combos[0, 0] == K.SEMI)  # semi-automatic runs alone
    reasons = [r or "converged" for r in _reasons(st, code, rho, pts, semi)]
    table = _label_table(robot)
    return q, pts, code == 0, reasons, [table[k] for k in bits.tolist()]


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
    combos, bounds = _combos(st, (strategy,), base, wrist, elbow)
    g_mode, g_value = 0, np.zeros(n)
    if strategy in ("parallel", "telescope"):
        if axis is not None:
            g_value = np.broadcast_to(np.asarray(axis, dtype=float), (n,)).copy()
        elif q0 is None:
            g_mode = 1  # G/H along the line C -> H'
        else:
            g_value = _g_angle(st, _theta_ref(robot, ref))
            g_mode = 2 if strategy == "telescope" else 0  # telescope: along H's motion
    q, pts, ok, reasons, labels = _solve(robot, st, targets, ref, q0 is not None, combos,
                                         bounds, g_mode, g_value)
    if strategy == "semi-automatic" and q0 is not None:
        keep_ref = ref if keep is None else np.broadcast_to(np.asarray(keep, dtype=float),
                                                            ref.shape)
        q, ok, reasons = _keep_silhouette(robot, st, q, ok, reasons, ref, keep_ref)
    its = np.zeros(n, dtype=int)
    if polish_steps > 0 and np.any(ok):
        q, its = polish(robot, q, targets, ok, polish_steps)
    info: dict[str, Any] = {"silhouette": labels,
                            "points": {"C": pts[:, 0], "D": pts[:, 1], "G": pts[:, 2],
                                       "H'": pts[:, 3]}}
    return SolverOutput(q=q, iterations=its, reason=reasons, info=info)


def _keep_silhouette(robot: Robot, st: PlanarStructure, q: Array, ok: BoolArray,
                     reasons: list[str], ref: Array,
                     keep: Array) -> tuple[Array, BoolArray, list[str]]:
    """Semi-automatic: refuse (return ``q0``) a solution whose branch signs differ from
    those of ``keep`` (default ``q0``) wherever ``keep`` is not on a singular value."""
    bad = np.empty(q.shape[0], dtype=np.bool_)
    args = kernel_args(robot)
    silhouette_changed(_theta_ref(robot, q), _theta_ref(robot, keep), args[15], args[16],
                       args[17], args[18], args[19], args[20], st.w1_joint, _wrist_zero(st),
                       bad)
    bad &= ok
    q = np.where(bad[:, None], ref, q)
    for i in np.flatnonzero(bad):
        reasons[i] = _REFUSED
    return q, ok & ~bad, reasons


_REFUSED = ("reaching the target would change q0's silhouette (a joint crosses a singular "
            "value)")


def _wrist_zero(st: PlanarStructure) -> float:
    """The wrist's reference angle of the silhouette test (rad)."""
    k = float(st.w1 @ st.w2)
    return math.atan2(float(st.p @ np.cross(st.w1, st.w2)),
                      float(st.p @ st.w2) - k * float(st.p @ st.w1))


def _applies_shape(n_catch: tuple[int, ...]) -> Any:
    def applies(robot: Robot) -> bool:
        st = structure(robot)
        return st is not None and st.n_catch in n_catch
    return applies


def _single(out: SolverOutput) -> SolverOutput:
    """Row 0 of a one-target batch output."""
    info = {"silhouette": out.info["silhouette"][0]}
    if "points" in out.info:
        info["points"] = {k: v[0] for k, v in out.info["points"].items()}
    return SolverOutput(q=out.q[0], iterations=int(out.iterations[0]), reason=out.reason[0],
                        info=info)


def _make(strategy: str) -> tuple[Any, Any, Any]:
    def batch(robot: Robot, targets: Array, q0: Array | None, **opts: Any) -> SolverOutput:
        return run(robot, targets, q0, strategy, **opts)

    def one(robot: Robot, target: Array, q0: Array | None, **opts: Any) -> SolverOutput:
        return _single(run(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                           strategy, **opts))

    def quick(robot: Robot, target: Array, q0: Array | None, position_tol: float,
              orientation_tol: float) -> IKResult | None:
        return _quick(robot, target, q0, position_tol, orientation_tol, strategy)
    return one, batch, quick


def _quick(robot: Robot, target: Array, q0: Array | None, position_tol: float,
           orientation_tol: float, strategy: str | None,
           axis: float | None = None) -> IKResult | None:
    """``Robot.ik`` of one C-contiguous float pose (4, 4) in mode ``pose`` with default
    options and ``q0`` None or (dof,): the snap of ``strategy`` (None: ``parallel-plane``)
    and the verdict of its ``q`` in one compiled call (:func:`.snap_kernel.quick_one`),
    what ``run`` / ``_auto_batch`` + the verdict give (a failure too: the dispatcher takes
    it only when no other strategy follows). ``axis`` (parallel / telescope): the option
    of that name, one float (rad). None for a non-finite ``q0``."""
    if not quick_q0(q0, robot.dof):
        return None
    ws = robot.chain.workspace
    try:
        qs: _QuickSetup = ws.peek(("planar.quick", strategy))
    except KeyError:
        qs = ws.get(("planar.quick", strategy), lambda: _quick_setup(robot, strategy))
    dof = robot.dof
    ref = qs.zero if q0 is None else q0.reshape(1, dof)
    g_mode, g_value, g_ref = _held(qs, strategy, axis, q0 is not None)
    q = np.empty((1, dof))
    pts = np.empty((1, 4, 2))
    args = (target, ref, qs.combos, qs.bounds, g_mode, g_value, g_ref, q0 is not None,
            qs.kargs, qs.model, qs.limits, qs.keep and q0 is not None, qs.wr0, q, pts)
    run = qs.entry
    if run is None:  # the compiled entry for this chain's argument types (fixed per chain)
        run = qs.entry = entry_point(K.quick_one, *args)
    pe, ae, within, code, rho, bits, refused = run(*args)
    if not (math.isfinite(pe) and math.isfinite(ae)):
        return None  # a non-finite q: the verdict's own case
    if refused:
        reason = _REFUSED
    else:
        reason = "converged" if code == 0 else _reasons(
            qs.st, np.array([code]), np.array([rho]), pts, qs.semi)[0]
    info: dict[str, Any] = {"silhouette": qs.labels[bits]}
    if strategy is not None:
        p = pts[0]
        info["points"] = {"C": p[0], "D": p[1], "G": p[2], "H'": p[3]}
    return quick_result(q[0], pe, ae, within, 0, qs.name, reason, info, position_tol,
                        orientation_tol)


def _held(qs: _QuickSetup, strategy: str | None, axis: float | None,
          has_q0: bool) -> tuple[int, Array, bool]:
    """The G/H arguments of :func:`.snap_kernel.quick_one` (``g_mode``, ``g_value``,
    ``g_ref``): ``axis`` given, else parallel / telescope from ``q0`` (in the kernel), else
    the strategy's default."""
    if qs.g_mode >= 0 and axis is not None:
        return 0, np.full(1, axis), False
    if qs.g_mode >= 0 and has_q0:
        return (2 if strategy == "telescope" else 0), _G_ZERO, True
    return max(qs.g_mode, 0), _G_ZERO, False


def follow_steps(robot: Robot, strategy: str | None, targets: Array, qs: Array, pe: Array,
                 ae: Array, start: int, hand: Array | None, axis: float | None,
                 position_tol: float, orientation_tol: float) -> tuple[int, str]:
    """Steps ``start`` on of :func:`r3kin.ik.path.follow` with ``strategy``'s quick path
    (None: ``parallel-plane``) in one compiled loop (:func:`.snap_kernel.follow_steps`:
    ``hand`` the semi-automatic hand pose that every step snaps from, or None), writing
    ``qs``, ``pe``, ``ae`` of the steps it keeps; returns the first step left to the
    per-step path and the strategy's name."""
    ws = robot.chain.workspace
    setup: _QuickSetup = ws.get(("planar.quick", strategy),
                                lambda: _quick_setup(robot, strategy))
    g_mode, g_value, g_ref = _held(setup, strategy, axis, True)
    rotary = robot.chain.workspace.get(
        ("planar.rotary",), lambda: np.ascontiguousarray(robot.chain.is_rotary, dtype=bool))
    stop = K.follow_steps(targets, qs, pe, ae, start, hand is not None,
                          setup.zero[0] if hand is None else hand, setup.combos, setup.bounds,
                          g_mode, g_value, g_ref, setup.kargs, setup.model, setup.limits,
                          setup.keep, setup.wr0, position_tol, orientation_tol, rotary)
    return int(stop), setup.name


@dataclass(eq=False)
class _QuickSetup:
    """Per chain and strategy (None: ``parallel-plane``), what :func:`_quick` passes."""

    st: PlanarStructure
    combos: Array
    bounds: NDArray[np.int64]
    g_mode: int  # -1: no G/H angle; else without q0
    semi: bool  # the semi-automatic catch (its reasons' words)
    keep: bool  # semi-automatic: the silhouette test from q0
    wr0: float  # the wrist's reference angle of that test
    labels: list[str]
    name: str
    kargs: tuple[Any, ...]
    model: Array
    limits: Array
    zero: Array
    entry: Any = None


def _quick_setup(robot: Robot, strategy: str | None) -> _QuickSetup:
    st = structure(robot)
    assert st is not None
    combos, bounds = _combos(st, (strategy,) if strategy else _auto_shapes(robot), None,
                             None, None)
    return _QuickSetup(st, combos, bounds, 1 if strategy in ("parallel", "telescope") else -1,
                       bool(combos[0, 0] == K.SEMI), strategy == "semi-automatic",
                       _wrist_zero(st), _label_table(robot),
                       strategy_name(strategy or "parallel-plane"), kernel_args(robot),
                       robot.chain.model, robot.limits, np.zeros((1, robot.dof)))


_G_ZERO = np.zeros(1)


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
        labels = silhouette(st, np.stack([sn.c, sn.d, sn.g, sn.h], axis=1), combos[:, 0],
                            combos[:, 1])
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
#: The strategies whose quick path is :func:`_quick` (``follow_steps`` runs them).
SNAP_QUICK = frozenset((*_DESCRIPTIONS, "parallel-plane"))
_PRIORITY: dict[str, int] = {}
_APPLIES = {name: _applies_shape((2, 3)) for name in ("convex", "concave", "semi-automatic")}
for _name in ("zigzag-a", "zigzag-b", "parallel", "telescope"):
    _APPLIES[_name] = _applies_shape((3,))

#: Options of the parallel-plane strategies (each declares the ones it reads).
OPTIONS: dict[str, Option] = {
    "base": Option("str", None, "front / back of the yaw axis (default: nearest q0)", Base),
    "wrist": Option("str", None, "wrist branch (default: nearest q0)", Wrist),
    "polish_steps": Option("int", 0, "Newton steps on the FK residual (0: closed form)"),
    "elbow": Option("str", None, "D above / below the line C -> H' (default: nearest q0)",
                    ArmElbow),
    "axis": Option("array", None, "in-plane angle of G/H (rad, from +z towards +x), one "
                   "or one per target"),
    "keep": Option("array", None, "the configuration whose silhouette must be kept "
                   "(default q0)"),
}
_SHAPE_OPTIONS = {k: OPTIONS[k] for k in ("base", "wrist", "polish_steps")}
_OPTIONS_OF = {name: _SHAPE_OPTIONS for name in SHAPES}
_OPTIONS_OF.update({
    "parallel": {**_SHAPE_OPTIONS, "elbow": OPTIONS["elbow"], "axis": OPTIONS["axis"]},
    "telescope": {**_SHAPE_OPTIONS, "elbow": OPTIONS["elbow"], "axis": OPTIONS["axis"]},
    "semi-automatic": {**_SHAPE_OPTIONS, "elbow": OPTIONS["elbow"], "keep": OPTIONS["keep"]},
})

for _name, _desc in _DESCRIPTIONS.items():
    _one, _batch, _quick_one = _make(_name)
    register(Strategy(
        name=_name,
        solve=_one,
        applies=_APPLIES[_name],
        batch=_batch,
        priority=_PRIORITY.get(_name),
        description=_desc,
        all_solutions=all_solutions if _name == "convex" else None,
        options=_OPTIONS_OF[_name],
        quick=_quick_one,
    ))


def quick_axis(robot: Robot, target: Array, q0: Array | None, position_tol: float,
               orientation_tol: float, strategy: str, axis: float) -> IKResult | None:
    """``Robot.ik(target, strategy=strategy, q0=q0, axis=axis)`` for ``parallel`` /
    ``telescope`` with one float ``axis`` (rad) on the quick path (see :func:`_quick`:
    the same layout conditions; None where the general path must run)."""
    return _quick(robot, target, q0, position_tol, orientation_tol, strategy, axis)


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
# auto: the paper's silhouettes in order, the first that closes inside the joint limits
# ---------------------------------------------------------------------------------------

AUTO_ORDER = ("convex", "concave", "zigzag-a", "zigzag-b")


def _auto_shapes(robot: Robot) -> tuple[str, ...]:
    st = structure(robot)
    return AUTO_ORDER if st is not None and st.n_catch == 3 else AUTO_ORDER[:2]


def _auto_batch(robot: Robot, targets: Array, q0: Array | None, *, mode: str = "pose",
                base: str | None = None, wrist: str | None = None, polish_steps: int = 0,
                **_: Any) -> SolverOutput:
    """Each silhouette on all targets; per target the first (or, with ``q0``, the nearest)
    that closes inside the limits (one compiled pass, a group per silhouette)."""
    st = structure(robot)
    if st is None:
        raise ValueError(f"robot {robot.name!r} has no parallel-plane structure")
    targets, ref = _prepare(robot, targets, q0, mode)
    n = targets.shape[0]
    combos, bounds = _combos(st, _auto_shapes(robot), base, wrist, None)
    q, _pts, ok, reasons, labels = _solve(robot, st, targets, ref, q0 is not None, combos,
                                          bounds, 0, np.zeros(n))
    if polish_steps > 0 and np.any(ok):
        q, _its = polish(robot, q, targets, ok, polish_steps)
    return SolverOutput(q=q, iterations=np.zeros(n, dtype=int), reason=reasons,
                        info={"silhouette": labels})


def _auto_one(robot: Robot, target: Array, q0: Array | None, **opts: Any) -> SolverOutput:
    return _single(_auto_batch(robot, target[None],
                               None if q0 is None else np.asarray(q0)[None], **opts))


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
    options=_SHAPE_OPTIONS,
    quick=lambda robot, target, q0, ptol, rtol: _quick(robot, target, q0, ptol, rtol, None),
))
