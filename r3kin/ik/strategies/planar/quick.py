"""The snap strategies' single-target path: ``Robot.ik`` of one pose and the steps of
:func:`r3kin.ik.path.follow`, snap and verdict in one compiled call
(:func:`.snap_kernel.quick_one`, :func:`.snap_kernel.follow_steps`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ....chain import Array
from ....kernels._jit import entry_point
from ...dispatch import quick_q0
from ...result import IKResult
from ...verdict import quick_result, strategy_name
from . import snap_kernel as K
from .branches import (
    REFUSED,
    auto_shapes,
    branch_combos,
    chain_labels,
    failure_reasons,
)
from .labels import wrist_zero
from .structure import PlanarStructure, kernel_args, structure

if TYPE_CHECKING:
    from ...model import RobotModel as Robot

_G_ZERO = np.zeros(1)


@dataclass(eq=False)
class _QuickSetup:
    """Per chain and strategy (None: ``parallel-plane``), what :func:`quick` passes."""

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
    table, bounds = branch_combos(st, (strategy,) if strategy else auto_shapes(robot), None,
                                  None, None)
    return _QuickSetup(st, table, bounds, 1 if strategy in ("parallel", "telescope") else -1,
                       bool(table[0, 0] == K.SEMI), strategy == "semi-automatic",
                       wrist_zero(st), chain_labels(robot),
                       strategy_name(strategy or "parallel-plane"), kernel_args(robot),
                       robot.chain.model, robot.limits, np.zeros((1, robot.dof)))


def _setup(robot: Robot, strategy: str | None) -> _QuickSetup:
    return robot.chain.workspace.get(("planar.quick", strategy),
                                     lambda: _quick_setup(robot, strategy))


def quick(robot: Robot, target: Array, q0: Array | None, position_tol: float,
          orientation_tol: float, strategy: str | None,
          axis: float | None = None) -> IKResult | None:
    """``Robot.ik`` of one C-contiguous float pose (4, 4) in mode ``pose`` with default
    options and ``q0`` None or (dof,): the snap of ``strategy`` (None: ``parallel-plane``)
    and the verdict of its ``q`` in one compiled call, what the batch path + the verdict
    give (a failure too: the dispatcher takes it only when no other strategy follows).
    ``axis`` (parallel / telescope): the option of that name, one float (rad). None for a
    non-finite ``q0``."""
    if not quick_q0(q0, robot.dof):
        return None
    try:
        qs: _QuickSetup = robot.chain.workspace.peek(("planar.quick", strategy))
    except KeyError:
        qs = _setup(robot, strategy)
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
        reason = REFUSED
    else:
        reason = "converged" if code == 0 else failure_reasons(
            qs.st, np.array([code]), np.array([rho]), pts, qs.semi)[0]
    info: dict[str, Any] = {"silhouette": qs.labels[bits]}
    if strategy is not None:
        p = pts[0]
        info["points"] = {"C": p[0], "D": p[1], "G": p[2], "H'": p[3]}
    return quick_result(q[0], pe, ae, within, 0, qs.name, reason, info, position_tol,
                        orientation_tol)


def _held(qs: _QuickSetup, strategy: str | None, axis: float | None,
          has_q0: bool) -> tuple[int, Array, bool]:
    """The G/H arguments of the compiled quick path (``g_mode``, ``g_value``, ``g_ref``):
    ``axis`` given, else parallel / telescope from ``q0`` (in the kernel), else the
    strategy's default."""
    if qs.g_mode >= 0 and axis is not None:
        return 0, np.full(1, axis), False
    if qs.g_mode >= 0 and has_q0:
        return (2 if strategy == "telescope" else 0), _G_ZERO, True
    return max(qs.g_mode, 0), _G_ZERO, False


def quick_axis(robot: Robot, target: Array, q0: Array | None, position_tol: float,
               orientation_tol: float, strategy: str, axis: float) -> IKResult | None:
    """``Robot.ik(target, strategy=strategy, q0=q0, axis=axis)`` for ``parallel`` /
    ``telescope`` with one float ``axis`` (rad) on the quick path (see :func:`quick`:
    the same layout conditions; None where the general path must run)."""
    return quick(robot, target, q0, position_tol, orientation_tol, strategy, axis)


def follow_steps(robot: Robot, strategy: str | None, targets: Array, qs: Array, pe: Array,
                 ae: Array, start: int, hand: Array | None, axis: float | None,
                 position_tol: float, orientation_tol: float) -> tuple[int, str]:
    """Steps ``start`` on of :func:`r3kin.ik.path.follow` with ``strategy``'s quick path
    (None: ``parallel-plane``) in one compiled loop (``hand``: the semi-automatic hand
    pose that every step snaps from, or None), writing ``qs``, ``pe``, ``ae`` of the steps
    it keeps; returns the first step left to the per-step path and the strategy's name."""
    setup = _setup(robot, strategy)
    g_mode, g_value, g_ref = _held(setup, strategy, axis, True)
    rotary = robot.chain.workspace.get(
        ("planar.rotary",), lambda: np.ascontiguousarray(robot.chain.is_rotary, dtype=float))
    stop = K.follow_steps(targets, qs, pe, ae, start, hand is not None,
                          setup.zero[0] if hand is None else hand, setup.combos, setup.bounds,
                          g_mode, g_value, g_ref, setup.kargs, setup.model, setup.limits,
                          setup.keep, setup.wr0, position_tol, orientation_tol, rotary)
    return int(stop), setup.name
