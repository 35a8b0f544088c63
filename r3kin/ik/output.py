"""What a strategy returns — :class:`SolverOutput`, its best ``q`` without a verdict — and the
helpers that shape one: a one-target answer from a batch strategy (:func:`one_target`,
:func:`first_row`) and the targets left to the strategy's fallback (:func:`hand_over`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from .result import Array

if TYPE_CHECKING:
    from .model import RobotModel as Robot


@dataclass
class SolverOutput:
    """What a strategy returns: its best ``q`` and how it got there (no verdict).

    ``measured``: optional ``(position m, orientation rad)`` pose errors of exactly this
    ``q`` against the target (floats, or arrays shaped like ``q`` without its last axis),
    measured by the strategy with FK. :func:`solve_all` / :func:`solve_all_batch` then use
    them instead of a second FK of the same ``q`` (the tolerances and limits are still
    applied there).
    """

    q: Array
    iterations: Any = 0
    reason: Any = "converged"
    info: dict[str, Any] = field(default_factory=dict)
    measured: tuple[Any, Any] | None = None
    #: The solver that produced ``q`` when the strategy handed the work to another one
    #: (e.g. ``"numeric"`` for analytic's fallback): one name, or one per target of a
    #: batch; None: the strategy itself.
    solver: str | list[str] | None = None
    #: Targets the strategy leaves to its :attr:`Strategy.fallback` (the dispatcher solves
    #: them, :func:`hand_over`): ``True`` for all of them (a request the strategy does not
    #: handle), else the row indices of a batch (empty: none; for one target ``[0]``).
    unsolved: Any = None


def solver_of(out: SolverOutput, i: int) -> str | None:
    """The solver of target ``i`` of a batch output (None: the strategy itself)."""
    s = out.solver
    return s if s is None or isinstance(s, str) else s[i]


def first_row(out: SolverOutput) -> SolverOutput:
    """A one-target batch output as one target's: row 0 of ``q``, ``iterations``,
    ``reason``, ``measured`` and of the per-target entries of ``info`` (lists and arrays,
    also inside a dict; anything else is kept as it is)."""
    m = out.measured
    return SolverOutput(q=out.q[0], iterations=int(out.iterations[0]), reason=out.reason[0],
                        info=_row0(out.info), solver=solver_of(out, 0),
                        unsolved=unsolved_of(out, 0),
                        measured=None if m is None else (float(m[0][0]), float(m[1][0])))


_PER_TARGET = (list, np.ndarray)


def _row0(v: Any) -> Any:
    if isinstance(v, _PER_TARGET):
        return v[0]
    if isinstance(v, dict):
        return {k: _row0(x) for k, x in v.items()}
    return v


def one_target(batch: Callable[..., SolverOutput]) -> Callable[..., SolverOutput]:
    """The one-target ``solve`` of a strategy's ``batch``: ``target`` (4, 4) and ``q0``
    (dof,) as a batch of one, its :func:`first_row` returned."""
    def solve(robot: Robot, target: Array, q0: Array | None = None,
              **options: Any) -> SolverOutput:
        return first_row(batch(robot, np.asarray(target, dtype=float)[None],
                               None if q0 is None else np.asarray(q0, dtype=float)[None],
                               **options))
    return solve


def hand_over(out: SolverOutput, rows: Any = True) -> SolverOutput:
    """``out`` with the targets ``rows`` (row indices of a batch; ``True``: all) left to
    the strategy's :attr:`Strategy.fallback`, which the dispatcher runs on them."""
    if rows is not True:
        rows = np.asarray(rows, dtype=np.intp)
        if rows.size == 0:
            return out
    return replace(out, unsolved=rows)


def left_to_fallback(robot: Robot, targets: Array) -> SolverOutput:
    """A batch ``targets`` (N, 4, 4) the strategy does not handle at all (a mode or an
    option only its fallback serves): all of it the fallback's."""
    n = np.asarray(targets).shape[0]
    return SolverOutput(q=np.zeros((n, robot.dof)), iterations=np.zeros(n, dtype=np.int64),
                        reason=[""] * n, unsolved=True)


def unsolved_of(out: SolverOutput, i: int) -> Any:
    """``unsolved`` of target ``i`` of a batch output as one target's: ``True`` (the whole
    request is the fallback's), ``[0]`` (this target is), or None."""
    u = out.unsolved
    if u is None or u is True:
        return u
    return [0] if i in np.asarray(u).tolist() else None
