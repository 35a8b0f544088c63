"""The Pinocchio cross-check harness behind ``r3kin validate`` (needs ``r3kin[validate]``).

For every robot it compares r3kin's forward kinematics, named frames, kink points, joint axes
and Jacobian against independent references (Pinocchio's model of the same URDF, the DH
product and a Pinocchio model of the same DH rows, or Pinocchio's model of the table's own
URDF export), checks batched against single calls, and cross-checks inverse kinematics with
Pinocchio FK. See ``docs/validation.md``.

Modules: :mod:`.pinocchio_model` (the reference), :mod:`.dh_reference`, :mod:`.cases` (what to
compare with what), :mod:`.checks`, :mod:`.ik_check`, :mod:`.runner`, :mod:`.report` (terminal,
Markdown, JSON, JUnit), :mod:`.plots`.

``r3kin`` itself never imports this package or Pinocchio.
"""

from __future__ import annotations

from typing import Any

from .results import CheckResult, IKSummary, RobotReport, Thresholds

# The runner imports Pinocchio: load it on first use, so that `r3kin --help` (which reads
# this package's defaults) works without Pinocchio installed.
_LAZY = {"RunConfig", "RunReport", "bundled_robots", "run"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        from . import runner

        return getattr(runner, name)
    raise AttributeError(f"module 'validation' has no attribute {name!r}")


__all__ = [
    "CheckResult",
    "IKSummary",
    "RobotReport",
    "RunConfig",
    "RunReport",
    "Thresholds",
    "bundled_robots",
    "run",
]
