"""Inverse kinematics: the paper's snapping strategies, SCARA closed form, general solvers.

:func:`solve` is the one entry point behind :meth:`r3kin.Robot.ik`. It validates the
target, picks a strategy, runs it, and then — for every strategy alike — *measures* the
result by forward kinematics and the joint limits, so ``success`` never rests on a solver's
own claim.

Strategies register themselves in :data:`STRATEGIES` (see :func:`register`); a strategy is a
function ``solver(robot, target, q0, **options) -> SolverOutput`` for one ``(4, 4)`` target,
with an optional vectorized ``batch(robot, targets, q0, **options)`` for ``(N, 4, 4)``.
"""

from __future__ import annotations

from .result import IKResult, IKSolutions
from .solve import (
    DEFAULT_ORIENTATION_TOL,
    DEFAULT_POSITION_TOL,
    STRATEGIES,
    SolverOutput,
    Strategy,
    auto_strategies,
    check_target,
    evaluate,
    register,
    solve,
    solve_all,
    solve_all_batch,
)

__all__ = [
    "DEFAULT_ORIENTATION_TOL",
    "DEFAULT_POSITION_TOL",
    "STRATEGIES",
    "IKResult",
    "IKSolutions",
    "SolverOutput",
    "Strategy",
    "auto_strategies",
    "check_target",
    "evaluate",
    "register",
    "solve",
    "solve_all",
    "solve_all_batch",
]
