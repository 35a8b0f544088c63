"""Closed-form IK of 7-axis arms: one joint held, the other six in closed form
(``docs/ik-redundant.md`` has the derivations, formulas and figures).

The self-motion's one free parameter becomes a held joint value; where the table allows it
(read at mechanical zero, never from a robot's name) the other six form a closed-form 6R
family of :mod:`r3kin.ik.families`, solved per held value:

* **end-joint hold**: the last (or first) joint held, the six read from the base or
  backwards from the tool (Panda / xArm7: joint 7 held, their shoulder is then the
  spherical wrist of the reversed chain);
* **middle-joint hold** (iiwa-type: axes 1, 2 meet and axes 5, 6, 7 meet): joint 3 held,
  the six a spherical-shoulder arm turned by it (:mod:`r3kin.ik.families.held`).

Redundancy (option ``redundancy``): ``"hold"`` (default) keeps the held joint at ``q0``'s
value (without ``q0``: the nearest seed-library pose's, then the next three's), then tries
values ``step`` (rad) apart ever farther from it, or exactly ``fixed={held joint: value}``;
``"nearest"`` takes the self-motion value nearest ``q0`` (grid at ``step``, refined to
``step / 64``); ``"ratio"`` the paper's catch with a ratio of angular velocities,
``t_h - t_h0 = ratio * (t_o - t_o0)`` (``o``: the joint at the other end; joint 1 for a
middle hold), the root nearest ``q0`` within limits. ``ik_all`` samples the self-motion at
``step`` (up to 8 solutions per held value, ``info["held"]`` = (joint, value)). Every answer
is FK-checked (Newton on the six free joints first where its error is above a quarter of
the tolerances); targets no branch solves within the limits go to ``numeric``.

Modules: :mod:`r3kin.ik.reduction` (detection), :mod:`.redundant_check` (the compiled
candidate check), :mod:`.redundant_hold` (``"hold"``, one compiled loop over targets),
:mod:`.redundant_candidates` / :mod:`.redundant_modes` (``"nearest"``, ``"ratio"``),
:mod:`.redundant_all` (``ik_all``); this module registers the strategy.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ...chain import per_chain
from .. import seed_library
from ..dispatch import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    SolverOutput,
    Strategy,
    first_row,
    hand_over,
    left_to_fallback,
    register,
)
from ..names import Redundancy
from ..options import Option
from ..reduction import Reduction
from ..reduction import reduction as reduction  # public here too
from ..result import IKResult
from ..verdict import quick_result, strategy_name
from .redundant_all import all_solutions, all_solutions_batch
from .redundant_candidates import STEP as STEP
from .redundant_candidates import candidates as candidates
from .redundant_candidates import grid as grid
from .redundant_candidates import window as window
from .redundant_hold import closed_form as closed_form
from .redundant_hold import hold
from .redundant_hold import quick as hold_quick
from .redundant_modes import nearest_mode, ratio_mode

if TYPE_CHECKING:
    from ..model import Array
    from ..model import RobotModel as Robot


REDUNDANCY = ("hold", "nearest", "ratio")


def _seeds(robot: Robot, targets: Array, k: int) -> Array:
    """The ``k`` seed-library configurations (N, k, dof) whose poses are nearest each
    target, nearest first."""
    lib = seed_library.library(robot, seed_library.LIBRARY_SIZE)
    return np.asarray(lib.q[seed_library.nearest_seeds(lib, targets, k)], dtype=float)


@per_chain
def _about(robot: Robot) -> tuple[Reduction, str]:
    """The reduction and the held joint's name (``Robot.joint_names`` is built on each
    access), one workspace look-up."""
    red = reduction(robot)
    assert red is not None
    return red, str(robot.joint_names[red.joint])


def _want(red: Reduction, silhouette: str | None) -> int | None:
    """The branch index of ``silhouette`` (None: any branch)."""
    if silhouette is None:
        return None
    if silhouette not in red.labels:
        raise ValueError(f"unknown silhouette {silhouette!r}; expected one of {red.labels}")
    return red.labels.index(silhouette)


def _step(step: Any) -> float:
    step = float(step)
    if not (step > 0 and math.isfinite(step)):
        raise ValueError(f"Expected a positive self-motion `step` (rad), got {step}")
    return step


def _hold(robot: Robot, targets: Array, q0: Array | None, held: float | None,
          want: int | None, step: float, opts: dict[str, Any]) -> Array:
    """:func:`.redundant_hold.hold` with the tolerances of ``opts``: (N, 8), ``q`` and the
    branch (-1: none)."""
    return hold(robot, targets, q0, held, want, step,
                float(opts.get("position_tol", DEFAULT_POSITION_TOL)),
                float(opts.get("orientation_tol", DEFAULT_ORIENTATION_TOL)))


def solve_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                redundancy: str = "hold", step: float = STEP, ratio: float = 0.0,
                silhouette: str | None = None, mode: str = "pose",
                fixed: dict[str | int, float] | None = None, **options: Any) -> SolverOutput:
    """``N`` targets ``(N, 4, 4)``; ``q0`` ``(N, dof)``, ``(dof,)`` or None. Options:
    ``redundancy`` (module docstring), ``step`` (rad), ``ratio``, ``silhouette`` (a label
    of :data:`r3kin.ik.reduction.BRANCHES` in the arm's order), ``fixed`` (the held joint only).
    Targets no branch solves within limits go to :mod:`numeric` (not with a
    ``silhouette``)."""
    targets = np.asarray(targets, dtype=float)
    red = reduction(robot)
    assert red is not None
    held = _held_fixed(robot, red, fixed)
    opts = dict(options, mode=mode)
    if mode != "pose" or (fixed and held is None):
        return left_to_fallback(robot, targets)  # the fallback's (numeric)
    if redundancy not in REDUNDANCY:
        raise ValueError(f"unknown redundancy {redundancy!r}; expected one of {REDUNDANCY}")
    want = _want(red, silhouette)
    step = _step(step)
    n = targets.shape[0]
    if held is not None or redundancy == "hold":
        got = _hold(robot, targets, q0, held, want, step, opts)
        q, branch = np.ascontiguousarray(got[:, :7]), got[:, 7].astype(np.int64)
        found = branch >= 0
    else:
        ref = _seeds(robot, targets, 1)[:, 0] if q0 is None else \
            np.array(np.broadcast_to(q0, (n, robot.dof)), dtype=float)
        picked = (nearest_mode(robot, red, targets, ref, want, step, opts)
                  if redundancy == "nearest" else
                  ratio_mode(robot, red, targets, ref, float(ratio), want, step, opts))
        q, branch, found = picked.q, picked.branch, picked.found
    return _finish(robot, red, targets, q0, q, branch, found,
                   handed=want is None and held is None and redundancy == "hold",
                   why=(f"no branch within limits with redundancy {redundancy!r}"
                        if held is None else
                        f"no branch within limits with {robot.joint_names[red.joint]} "
                        f"held at {held:g}"), opts=opts)


def _finish(robot: Robot, red: Reduction, targets: Array, q0: Array | None, q: Array,
            branch: Array, found: Array, handed: bool, why: str, opts: dict[str, Any]
            ) -> SolverOutput:
    """The output of the targets ``found`` (their ``q`` (N, dof) and ``branch`` (N,)); the
    others go to :mod:`numeric` (``handed``), or keep the start (``q0`` or the nearest
    seed) as the answer the verdict then rejects, with the reason ``why``."""
    n = targets.shape[0]
    reasons = ["converged" if f else "" for f in found]
    iters = np.zeros(n, dtype=np.int64)
    miss = np.flatnonzero(~found)
    if miss.size and not handed:
        for t in miss:
            reasons[t] = why
        q[miss] = (_seeds(robot, targets[miss], 1)[:, 0] if q0 is None else
                   np.broadcast_to(q0, (n, robot.dof))[miss])
    sil = [red.labels[b] if f else "" for b, f in zip(branch, found)]
    out = SolverOutput(q=q, iterations=iters, reason=reasons,
                       info={"silhouette": sil, "held": _about(robot)[1]})
    return hand_over(out, miss) if handed else out


def _held_fixed(robot: Robot, red: Reduction, fixed: dict[str | int, float] | None
                ) -> float | None:
    """The value ``fixed`` gives the held joint, when it names that joint only."""
    if not fixed or len(fixed) != 1:
        return None
    (key, value), = fixed.items()
    idx = robot.joint_names.index(key) if isinstance(key, str) and key in robot.joint_names \
        else key
    return float(value) if idx == red.joint else None


def solve_one(robot: Robot, target: Array, q0: Array | None = None, **options: Any
              ) -> SolverOutput:
    """One target ``(4, 4)``: :func:`solve_batch` with ``N = 1`` (``"hold"`` without the
    batch's bookkeeping when it finds a branch; else the batch, with its fallbacks)."""
    options.pop("scalar", None)
    red, name = _about(robot)
    target = np.asarray(target, float)
    fixed = options.get("fixed")
    held = _held_fixed(robot, red, fixed)
    if (options.get("mode", "pose") == "pose" and options.get("redundancy", "hold") == "hold"
            and (not fixed or held is not None)):
        want = _want(red, options.get("silhouette"))
        q1 = None if q0 is None else np.asarray(q0, float)[None]
        got = _hold(robot, target[None], q1, held, want, _step(options.get("step", STEP)),
                    options)
        if got[0, 7] >= 0:
            return SolverOutput(q=got[0, :7], iterations=0, reason="converged",
                                info={"silhouette": red.labels[int(got[0, 7])],
                                      "held": name})
    return first_row(solve_batch(robot, target[None], None if q0 is None else
                                 np.asarray(q0, float)[None], **options))


def quick_one(robot: Robot, target: Array, q0: Array | None, position_tol: float,
              orientation_tol: float) -> IKResult | None:
    """``Robot.ik`` of one C-contiguous float pose ``target`` (4, 4), default options, no
    ``q0``: the hold and the FK verdict of its answer in one compiled call
    (:func:`r3kin.ik.strategies.redundant_hold.quick`), what :func:`solve_one` + the
    verdict give. None when no branch qualifies (numeric's fallback) or with a ``q0``."""
    if q0 is not None:
        return None
    b, pe, ae, within, q = hold_quick(robot, target, STEP, position_tol, orientation_tol)
    if b < 0:
        return None
    red, name = _about(robot)
    return quick_result(q, pe, ae, within, 0, _NAME, "converged",
                        {"silhouette": red.labels[b], "held": name}, position_tol,
                        orientation_tol)


_NAME = strategy_name("redundant")


def _applies(robot: Robot) -> bool:
    return reduction(robot) is not None


#: The options of ``redundant``; besides these it takes numeric's, for the targets it hands
#: to ``numeric`` (no branch within limits, a mode other than ``pose``, ``fixed`` joints
#: other than the held one).
OPTIONS: dict[str, Option] = {
    "redundancy": Option("str", "hold", "how the redundancy is resolved", Redundancy),
    "step": Option("float", STEP, "grid step of the held joint's search (rad)"),
    "ratio": Option("float", 0.0, "redundancy='ratio': the ratio of the two joints"),
    "silhouette": Option("str", None, "one branch label (no numeric fallback)"),
    "fixed": Option("joint_values", None, "{joint: value}: the held joint at a value "
                    "(others: numeric)"),
    "scalar": Option("bool", True, "ignored (kept for compatibility: one target is the "
                     "batch's compiled loop with N = 1)"),
}


register(Strategy(
    name="redundant",
    solve=solve_one,
    applies=_applies,
    batch=solve_batch,
    priority=55,
    description="7-axis arms whose six other axes have a closed form with the first or "
                "last joint held: closed form plus a 1-D search over the held joint",
    all_solutions=all_solutions,
    all_batch=all_solutions_batch,
    options=OPTIONS,
    fallback="numeric",
    quick=quick_one,
))
