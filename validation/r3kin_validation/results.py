"""Plain result records of a validation run (no Pinocchio, no I/O): what the writers print."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: Default thresholds: metres (per metre of reach above 1 m) and radians.
DEFAULT_POSITION_TOL = 1e-12
DEFAULT_ROTATION_TOL = 1e-12
#: Default sample counts and seed: ``r3kin validate --all`` stays well under a minute on 2 cores.
DEFAULT_SAMPLES = 1000
DEFAULT_IK_SAMPLES = 50
DEFAULT_SEED = 0


@dataclass(frozen=True)
class Thresholds:
    """Pass/fail limits of one run.

    position : m; the limit applied to a robot is ``position * max(1, reach / 1 m)``, because
        rounding errors of a sum of vectors grow with the size of its terms.
    rotation : rad, applied as is (rotation errors do not grow with size).
    ik_required : IK figures count toward PASS/FAIL only when True.
    ik_min_success : fraction of IK targets that must be solved when ``ik_required``.
    ik_position, ik_rotation : m, rad; an IK answer is a success when Pinocchio's FK of it is
        this close to the target (r3kin's own default solver tolerances).
    """

    position: float = DEFAULT_POSITION_TOL
    rotation: float = DEFAULT_ROTATION_TOL
    ik_required: bool = False
    ik_min_success: float = 0.99
    ik_position: float = 1e-9
    ik_rotation: float = 1e-9

    def position_for(self, reach: float) -> float:
        """Position limit (m) for a robot of ``reach`` metres."""
        return self.position * max(1.0, float(reach))

    def as_dict(self) -> dict[str, Any]:
        return {
            "position_m": self.position,
            "position_scaling": "position_m * max(1, reach / 1 m)",
            "rotation_rad": self.rotation,
            "ik_required": self.ik_required,
            "ik_min_success": self.ik_min_success,
            "ik_position_m": self.ik_position,
            "ik_rotation_rad": self.ik_rotation,
        }


@dataclass
class CheckResult:
    """One check of one robot against one reference.

    name : what is compared, e.g. ``"tcp_position"``.
    reference : what it is compared against, e.g. ``"pinocchio-urdf"``.
    unit : unit of ``errors`` (``"m"``, ``"rad"``).
    errors : (K,) the error of each sample (for several items, the largest).
    threshold : the limit for the largest error (same unit).
    worst_item : frame, point or joint with the largest error ("" for single items).
    items : how many items (frames, points, joints) the check compares per sample.
    message : why a check could not run (then ``errors`` is empty and it fails).
    """

    name: str
    reference: str
    unit: str
    errors: Array
    threshold: float
    worst_item: str = ""
    worst_q: list[float] = field(default_factory=list)
    items: int = 1
    items_over: int = 0
    message: str = ""

    @property
    def key(self) -> str:
        return f"{self.reference}:{self.name}"

    @property
    def max(self) -> float:
        return float(np.max(self.errors)) if self.errors.size else float("nan")

    @property
    def median(self) -> float:
        return float(np.median(self.errors)) if self.errors.size else float("nan")

    @property
    def p95(self) -> float:
        return float(np.percentile(self.errors, 95)) if self.errors.size else float("nan")

    @property
    def worst_sample(self) -> int:
        return int(np.argmax(self.errors)) if self.errors.size else -1

    @property
    def passed(self) -> bool:
        # NaN errors fail: `nan <= t` is False.
        return not self.message and self.errors.size > 0 and bool(self.max <= self.threshold)

    def describe(self) -> str:
        """One line naming the check, the error size and where it occurred."""
        if self.message:
            return f"{self.key}: {self.message}"
        where = f" at {self.worst_item}" if self.worst_item else ""
        if self.worst_item and self.items_over > 1:
            where += f" (first of {self.items_over} of {self.items} over the limit)"
        verdict = "<=" if self.passed else ">"
        return (f"{self.key}: max error {self.max:.3e} {self.unit}{where} (sample "
                f"{self.worst_sample}) {verdict} threshold {self.threshold:.1e} {self.unit}")

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "reference": self.reference,
            "unit": self.unit,
            "passed": self.passed,
            "threshold": self.threshold,
            "samples": int(self.errors.size),
            "items": self.items,
            "max": _num(self.max),
            "median": _num(self.median),
            "p95": _num(self.p95),
            "mean": _num(float(np.mean(self.errors))) if self.errors.size else None,
            "worst_sample": self.worst_sample,
            "worst_item": self.worst_item,
            "items_over": self.items_over,
            "worst_q": self.worst_q,
            "message": self.message,
        }


@dataclass
class IKSummary:
    """The IK cross-check of one strategy on one robot (errors measured by Pinocchio FK).

    available : False when no strategy applies; then only ``reason`` is meaningful.
    position_errors, rotation_errors : (N,) m, rad, Pinocchio FK of r3kin's answer vs target.
    solved : (N,) the answer is within the IK tolerances and the joint limits.
    limit_violations : answers outside the joint limits.
    seconds : wall time of the batched ``Robot.ik`` call (after one warm-up target, so one-time
        kernel compilation and setup are not counted).
    primary : the strategy ``Robot.ik`` picks by itself for this robot (the first applicable
        one by priority; the best one when no strategy is automatic). ``--ik-required``
        judges this one; the others are reported.
    solutions, solutions_in_limits : (N,) solutions per target from the strategy's batched
        ``ik_all`` (each re-measured by Pinocchio FK), and those within the limits; empty
        when the strategy cannot enumerate solutions in a batch.
    contains_generator : fraction of targets whose solutions include the configuration
        that generated the target (modulo 2 pi; None on redundant arms, whose solution
        set is a continuum that ``ik_all`` samples).
    """

    strategy: str
    available: bool
    reason: str = ""
    position_errors: Array = field(default_factory=lambda: np.zeros(0))
    rotation_errors: Array = field(default_factory=lambda: np.zeros(0))
    solved: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))
    r3kin_success: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))
    limit_violations: int = 0
    seconds: float = 0.0
    min_success: float = 0.99
    primary: bool = False
    solutions: Array = field(default_factory=lambda: np.zeros(0))
    solutions_in_limits: Array = field(default_factory=lambda: np.zeros(0))
    contains_generator: float | None = None

    @property
    def solutions_text(self) -> str:
        """Mean solutions per target (within limits), or "—"."""
        if not self.solutions.size:
            return "—"
        return f"{np.mean(self.solutions):.3g} ({np.mean(self.solutions_in_limits):.3g})"

    @property
    def n(self) -> int:
        return int(self.solved.size)

    @property
    def success_rate(self) -> float:
        return float(np.mean(self.solved)) if self.n else float("nan")

    @property
    def disagreements(self) -> int:
        """Targets where r3kin's own ``success`` differs from the Pinocchio-measured one."""
        if self.r3kin_success.shape != self.solved.shape:
            return 0
        return int(np.sum(self.r3kin_success != self.solved))

    @property
    def time_per_solve(self) -> float:
        return self.seconds / self.n if self.n else float("nan")

    @property
    def passed(self) -> bool:
        return self.available and self.n > 0 and self.success_rate >= self.min_success

    def percentile(self, which: str, pct: float) -> float:
        err = self.position_errors if which == "position" else self.rotation_errors
        return float(np.percentile(err, pct)) if err.size else float("nan")

    def describe(self) -> str:
        if not self.available:
            return f"IK: not available ({self.reason})"
        return (f"IK[{self.strategy}]: {self.success_rate:.1%} of {self.n} targets solved "
                f"(need {self.min_success:.0%}), p95 position error "
                f"{self.percentile('position', 95):.2e} m, {self.limit_violations} outside limits, "
                f"{self.time_per_solve * 1e3:.3g} ms per solve")

    def as_dict(self) -> dict[str, Any]:
        if not self.available:
            return {"strategy": self.strategy, "available": False, "reason": self.reason}
        return {
            "strategy": self.strategy,
            "available": True,
            "reason": self.reason,
            "targets": self.n,
            "success_rate": self.success_rate,
            "r3kin_success_rate": float(np.mean(self.r3kin_success)) if self.n else None,
            "verdict_disagreements": self.disagreements,
            "position_error_m": {f"p{p}": _num(self.percentile("position", p))
                                 for p in (50, 95, 100)},
            "rotation_error_rad": {f"p{p}": _num(self.percentile("rotation", p))
                                   for p in (50, 95, 100)},
            "limit_violations": self.limit_violations,
            "solutions_per_target": (_num(float(np.mean(self.solutions)))
                                     if self.solutions.size else None),
            "solutions_within_limits_per_target": (
                _num(float(np.mean(self.solutions_in_limits)))
                if self.solutions.size else None),
            "contains_generator": self.contains_generator,
            "seconds": self.seconds,
            "seconds_per_solve": self.time_per_solve,
            "min_success": self.min_success,
            "primary": self.primary,
            "passed": self.passed,
        }


@dataclass
class RobotReport:
    """Every check of one robot.

    kind : ``"urdf"`` (table from a URDF), ``"dh"``, ``"export"`` (a table without a source
        model, checked through its own URDF export) or ``"unknown"`` when loading failed.
    error : why the robot could not be loaded or checked (then it fails).
    """

    name: str
    kind: str
    source: str = ""
    dof: int = 0
    samples: int = 0
    reach: float = 0.0
    position_tol: float = DEFAULT_POSITION_TOL
    rotation_tol: float = DEFAULT_ROTATION_TOL
    checks: list[CheckResult] = field(default_factory=list)
    ik: list[IKSummary] = field(default_factory=list)
    ik_required: bool = False
    error: str = ""
    seconds: float = 0.0

    @property
    def failures(self) -> list[str]:
        """One line per failed check (empty when the robot passes)."""
        out = [f"{self.name}: {c.describe()}" for c in self.checks if not c.passed]
        if self.error:
            out.insert(0, f"{self.name}: {self.error}")
        if self.ik_required:
            judged = [s for s in self.ik if s.primary]
            out += [f"{self.name}: {s.describe()}" for s in judged if not s.passed]
            if not judged:
                out.append(f"{self.name}: IK required but not run")
        return out

    @property
    def passed(self) -> bool:
        return not self.failures

    def largest(self, names: tuple[str, ...]) -> float:
        vals = [c.max for c in self.checks if c.name in names and c.errors.size]
        return max(vals) if vals else float("nan")

    def median_of(self, names: tuple[str, ...]) -> float:
        vals = [c.median for c in self.checks if c.name in names and c.errors.size]
        return max(vals) if vals else float("nan")

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "source": self.source,
            "dof": self.dof,
            "samples": self.samples,
            "reach_m": self.reach,
            "thresholds": {"position_m": self.position_tol, "rotation_rad": self.rotation_tol},
            "passed": self.passed,
            "error": self.error,
            "failures": self.failures,
            "seconds": self.seconds,
            "checks": [c.as_dict() for c in self.checks],
            "ik": [s.as_dict() for s in self.ik],
        }


#: Check names grouped by what the terminal table shows.
POSITION_CHECKS = ("tcp_position", "frame_position", "point_position", "joint_origin")
ROTATION_CHECKS = ("tcp_rotation", "frame_rotation", "point_rotation", "joint_axis")
JACOBIAN_CHECKS = ("jacobian_linear", "jacobian_angular")


def _num(x: float) -> float | None:
    return None if not np.isfinite(x) else float(x)
