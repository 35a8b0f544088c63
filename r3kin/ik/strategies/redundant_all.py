"""``ik_all`` of :mod:`r3kin.ik.strategies.redundant`: the self-motion sampled at ``step``.

Every held value of the grid over the held joint's range (:func:`.redundant_candidates.grid`,
plus ``q0``'s value for one target) times the 8 branches of the six, each FK-checked
(:func:`.redundant_candidates.candidates`, within limits or not), branches that coincide
kept once (:func:`r3kin.ik.reduction.distinct_slots`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..dispatch import SolverOutput
from ..reduction import distinct_slots, reduction
from .redundant_candidates import BLOCK, STEP, candidates, grid

if TYPE_CHECKING:
    from ..model import Array
    from ..model import RobotModel as Robot


def all_solutions(robot: Robot, target: Array, q0: Array | None = None, *,
                  step: float = STEP, **options: Any) -> list[SolverOutput]:
    """The self-motion of one target sampled at ``step`` (rad): at every held value of
    :func:`grid` (plus ``q0``'s), each converged branch (coinciding branches once, as in
    :func:`all_solutions_batch`), labelled; within limits or not."""
    red = reduction(robot)
    assert red is not None
    values = grid(robot, step)
    if q0 is not None:
        values = np.unique(np.append(values, float(np.asarray(q0)[red.joint])))
    t = np.asarray(target, float)[None]
    ref = None if q0 is None else np.asarray(q0, float)[None]
    q, conv, _ = candidates(robot, t, values[None], ref, inside_only=False, **options)
    keep = distinct_slots(q[0], conv[0], robot.is_rotary)  # branches that coincide: once
    name = robot.joint_names[red.joint]
    out = []
    for g, b in zip(*np.nonzero(keep)):
        out.append(SolverOutput(q=q[0, g, b], iterations=0, reason="converged",
                                info={"silhouette": red.labels[b],
                                      "branch": tuple(int(s) for s in red.branches[b]),
                                      "held": (name, float(values[g])),
                                      "structure": f"{red.kind} ({name} held)"}))
    return out


def all_solutions_batch(robot: Robot, targets: Array, q0: Array | None = None, *,
                        step: float = STEP, **options: Any) -> SolverOutput:
    """The self-motion of ``N`` targets ``(N, 4, 4)`` sampled at ``step`` in fixed slots:
    ``G`` held values of :func:`grid` times the 8 branches, ``q`` ``(N, G * 8, dof)``,
    slot labels ``"<silhouette> <joint>=<value>"``; ``q0`` picks representatives modulo
    2 pi. No loop over targets (blocks of :data:`BLOCK` bound the memory)."""
    red = reduction(robot)
    assert red is not None
    targets = np.asarray(targets, float)
    n, dof = targets.shape[0], robot.dof
    values = grid(robot, step)
    g = values.size
    ref = None if q0 is None else np.array(np.broadcast_to(q0, (n, dof)), dtype=float)
    q = np.empty((n, g, 8, dof))
    keep = np.zeros((n, g, 8), dtype=bool)
    for lo in range(0, n, BLOCK):
        sub = slice(lo, min(n, lo + BLOCK))
        m = targets[sub].shape[0]
        qs, conv, _ = candidates(robot, targets[sub], np.broadcast_to(values, (m, g)),
                                 None if ref is None else ref[sub], inside_only=False,
                                 **options)
        q[sub] = qs
        keep[sub] = distinct_slots(qs.reshape(m * g, 8, dof), conv.reshape(m * g, 8),
                                   robot.is_rotary).reshape(m, g, 8)
    name = robot.joint_names[red.joint]
    labels = tuple(f"{lab} {name}={v:+.4f}" for v in values for lab in red.labels)
    return SolverOutput(q=q.reshape(n, g * 8, dof), iterations=0, reason="converged",
                        info={"candidate": keep.reshape(n, g * 8), "labels": labels,
                              "branch": np.tile(red.branches, (g, 1)),
                              "held": (name, values),
                              "structure": f"{red.kind} ({name} held)"})
