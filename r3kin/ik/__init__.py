"""Inverse kinematics: the paper's snapping strategies, SCARA closed form, general solvers.

:func:`solve` (module :mod:`r3kin.ik.dispatch`) is the one entry point behind
:meth:`r3kin.Robot.ik`. It validates the
target, picks a strategy, runs it, and then — for every strategy alike — *measures* the
result by forward kinematics and the joint limits, so ``success`` never rests on a solver's
own claim.

Strategies register themselves in :data:`STRATEGIES` (see :func:`register`); a strategy is a
function ``solver(robot, target, q0, **options) -> SolverOutput`` for one ``(4, 4)`` target,
with an optional vectorized ``batch(robot, targets, q0, **options)`` for ``(N, 4, 4)``, and
declares its ``options`` (:class:`Option`); an undeclared keyword raises ``TypeError``.
Strategies see the robot through :class:`r3kin.ik.model.RobotModel` (``r3kin.ik`` never
imports ``r3kin.robot``). Names, silhouette words and statuses are ``str`` enums
(:mod:`r3kin.ik.names`); plain strings work wherever they are accepted.
"""

from __future__ import annotations

from .dispatch import (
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
)
from .names import (
    ArmElbow,
    Ball,
    Base,
    Mode,
    Redundancy,
    ScaraElbow,
    Shape,
    Status,
    StrategyName,
    Wrist,
)
from .options import Option
from .result import IKResult, IKSolutions, IKSolutionSet
from .solutions import solve_all, solve_all_batch

__all__ = [
    "DEFAULT_ORIENTATION_TOL",
    "DEFAULT_POSITION_TOL",
    "STRATEGIES",
    "ArmElbow",
    "Ball",
    "Base",
    "IKResult",
    "IKSolutionSet",
    "IKSolutions",
    "Mode",
    "Option",
    "Redundancy",
    "ScaraElbow",
    "Shape",
    "SolverOutput",
    "Status",
    "Strategy",
    "StrategyName",
    "Wrist",
    "auto_strategies",
    "check_target",
    "evaluate",
    "register",
    "solve",
    "solve_all",
    "solve_all_batch",
]
