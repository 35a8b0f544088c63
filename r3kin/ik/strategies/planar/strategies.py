"""The paper's snap strategies on the compiled snap: convex, concave, zigzag-a/b,
parallel, telescope, semi-automatic and the automatic ``parallel-plane`` (registered here).

Every branch not fixed by the strategy or an option is the one nearest ``q0`` (front,
wrist+, elbow up without ``q0``). One compiled path (:mod:`.snap_kernel`) serves one target
and a batch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ....chain import Array
from ...dispatch import SolverOutput, Strategy, one_target, register
from ...names import ArmElbow, Base, Wrist
from ...options import Option
from . import snap_kernel as K
from .branches import (
    REFUSED,
    SHAPE_CODE,
    SHAPES,
    auto_shapes,
    branch_combos,
    chain_labels,
    failure_reasons,
    g_angle,
    prepare,
    theta_ref,
)
from .labels import _ang, wrist_zero
from .quick import quick
from .semi_kernel import silhouette_changed
from .structure import PlanarStructure, kernel_args, structure

if TYPE_CHECKING:
    from ...model import RobotModel as Robot

BoolArray = NDArray[np.bool_]
#: Newton polish stops when the FK residual is below this (m and rad).
POLISH_TOL = 1e-13


@dataclass
class Snap:
    """One batch of snap solutions (NVO joint values and the arm's in-plane points)."""

    theta: Array  # (N, dof)
    ok: BoolArray  # (N,) the geometry closed (no clamping)
    reason: list[str]
    #: (N, 4, 2) in-plane points relative to the yaw point: the first swivel point C, the
    #: end D of the first catching arm, the start G of the last one, the target arm's H'.
    pts: Array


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
    K.snap_batch(np.ascontiguousarray(targets, dtype=float), theta_ref(robot, q_hold),
                 SHAPE_CODE[shape], np.asarray(base, dtype=float),
                 np.asarray(wrist, dtype=float), np.ascontiguousarray(el[:, 0]),
                 np.ascontiguousarray(el[:, 1]), 0, g, *kernel_args(robot)[:23], theta, pts,
                 code, rho)  # type: ignore[call-arg]
    return Snap(theta, code == 0, failure_reasons(st, code, rho, pts, shape == "semi"), pts)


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
    K.solve_batch(np.ascontiguousarray(targets, dtype=float), ref, theta_ref(robot, ref),
                  combos, bounds, g_mode, g_value, has_q0, *kernel_args(robot), q, theta,
                  pts, code, rho, pick, bits)  # type: ignore[call-arg]
    semi = bool(combos[0, 0] == K.SEMI)  # semi-automatic runs alone
    reasons = [r or "converged" for r in failure_reasons(st, code, rho, pts, semi)]
    table = chain_labels(robot)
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
    targets, ref = prepare(robot, targets, q0, mode)
    n = targets.shape[0]
    combos, bounds = branch_combos(st, (strategy,), base, wrist, elbow)
    g_mode, g_value = 0, np.zeros(n)
    if strategy in ("parallel", "telescope"):
        if axis is not None:
            g_value = np.broadcast_to(np.asarray(axis, dtype=float), (n,)).copy()
        elif q0 is None:
            g_mode = 1  # G/H along the line C -> H'
        else:
            g_value = g_angle(st, theta_ref(robot, ref))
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
    silhouette_changed(theta_ref(robot, q), theta_ref(robot, keep), args[15], args[16],
                       args[17], args[18], args[19], args[20], st.w1_joint, wrist_zero(st),
                       bad)
    bad &= ok
    q = np.where(bad[:, None], ref, q)
    for i in np.flatnonzero(bad):
        reasons[i] = REFUSED
    return q, ok & ~bad, reasons


def _applies_shape(n_catch: tuple[int, ...]) -> Any:
    def applies(robot: Robot) -> bool:
        st = structure(robot)
        return st is not None and st.n_catch in n_catch
    return applies


def all_solutions(robot: Robot, target: Array, *, mode: str = "pose", q0: Array | None = None,
                  **opts: Any) -> list[SolverOutput]:
    """Every branch combination: base front/back x wrist +/- x silhouette (convex, concave,
    zigzag-a, zigzag-b; or elbow up/down with two catching arms). Snaps that do not close
    are left out; the rest are labelled in ``info["silhouette"]``."""
    st = structure(robot)
    assert st is not None
    targets, ref = prepare(robot, target[None], None if q0 is None else np.asarray(q0)[None],
                           mode)
    combos = np.array([(b, w) for b in (1.0, -1.0) for w in (1.0, -1.0)])
    tt = np.repeat(targets, 4, axis=0)
    rr = np.repeat(ref, 4, axis=0)
    table = chain_labels(robot)
    outs: list[SolverOutput] = []
    seen: list[Array] = []
    for name in (SHAPES if st.n_catch == 3 else ("convex", "concave")):
        sides = np.array(SHAPES[name])[None, :] * combos[:, :1]
        if st.n_catch == 3:
            shape = "same" if SHAPES[name][0] == SHAPES[name][1] else "zig"
        else:
            shape, sides = "two", sides[:, 0]
        sn = snap(robot, st, tt, rr, shape=shape, base=combos[:, 0], wrist=combos[:, 1],
                  elbow=sides)
        qs = to_source(robot, sn.theta, rr)
        for i in np.flatnonzero(sn.ok):
            if any(np.max(np.abs(qs[i] - s)) < 1e-9 for s in seen):
                continue
            seen.append(qs[i])
            label = table[K.label_bits(sn.pts[i], combos[i, 0], combos[i, 1])]
            outs.append(SolverOutput(q=qs[i], reason="converged", info={"silhouette": label}))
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
#: The strategies whose quick path is :func:`.quick.quick` (``follow_steps`` runs them).
SNAP_QUICK = frozenset((*_DESCRIPTIONS, "parallel-plane"))
_APPLIES = {name: _applies_shape((2, 3) if name in ("convex", "concave", "semi-automatic")
                                  else (3,)) for name in _DESCRIPTIONS}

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
    _batch = partial(run, strategy=_name)
    register(Strategy(
        name=_name,
        solve=one_target(_batch),
        applies=_APPLIES[_name],
        batch=_batch,
        description=_desc,
        all_solutions=all_solutions if _name == "convex" else None,
        options=_OPTIONS_OF[_name],
        quick=partial(quick, strategy=_name),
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
    g_ref = float(g_angle(st, theta_ref(robot, robot.zero()[None] if q0 is None
                                        else np.asarray(q0, dtype=float)[None]))[0])
    if q0 is not None and math.cos(ang - g_ref) < 0:
        ang += math.pi
    return ang


def _auto_batch(robot: Robot, targets: Array, q0: Array | None, *, mode: str = "pose",
                base: str | None = None, wrist: str | None = None, polish_steps: int = 0,
                **_: Any) -> SolverOutput:
    """Each silhouette on all targets; per target the first (or, with ``q0``, the nearest)
    that closes inside the limits (one compiled pass, a group per silhouette)."""
    st = structure(robot)
    if st is None:
        raise ValueError(f"robot {robot.name!r} has no parallel-plane structure")
    targets, ref = prepare(robot, targets, q0, mode)
    n = targets.shape[0]
    combos, bounds = branch_combos(st, auto_shapes(robot), base, wrist, None)
    q, _pts, ok, reasons, labels = _solve(robot, st, targets, ref, q0 is not None, combos,
                                          bounds, 0, np.zeros(n))
    if polish_steps > 0 and np.any(ok):
        q, _its = polish(robot, q, targets, ok, polish_steps)
    return SolverOutput(q=q, iterations=np.zeros(n, dtype=int), reason=reasons,
                        info={"silhouette": labels})


register(Strategy(
    name="parallel-plane",
    solve=one_target(_auto_batch),
    applies=_applies_shape((2, 3)),
    batch=_auto_batch,
    priority=20,
    description="the paper's parallel-plane snapping, silhouettes convex, concave, zigzag-a, "
                "zigzag-b in that order: the first that closes inside the limits (nearest q0 "
                "when given)",
    all_solutions=all_solutions,
    options=_SHAPE_OPTIONS,
    quick=partial(quick, strategy=None),
))
