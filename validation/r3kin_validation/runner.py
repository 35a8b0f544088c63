"""Run the cross-check: for every robot, sample, compare with each reference, run IK.

:func:`run` never raises for a robot that cannot be loaded or checked: that robot's report
carries the error and fails.
"""

from __future__ import annotations

import platform
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import r3kin

from .cases import Case, build_case, make_workdir
from .checks import batch_consistency, compare, failed_check
from .description_cases import disagreement_checks, note_check
from .ik_check import ik_cross_check
from .results import (
    DEFAULT_IK_SAMPLES,
    DEFAULT_SAMPLES,
    DEFAULT_SEED,
    IKSummary,
    RobotReport,
    Thresholds,
)
from .sampling import sample_q

#: Steps reported to the progress callback per robot: load, references, batch, IK.
STEPS_PER_ROBOT = 4

Progress = Callable[[str], None]


@dataclass
class RunConfig:
    """Everything a run depends on (recorded in the JSON report)."""

    samples: int = DEFAULT_SAMPLES
    seed: int = DEFAULT_SEED
    thresholds: Thresholds = field(default_factory=Thresholds)
    ik_samples: int = DEFAULT_IK_SAMPLES
    ik: bool = True
    base_link: str | None = None
    tip_link: str | None = None
    #: Engines to compare with ("pinocchio", "mujoco"); None: Pinocchio (MuJoCo for MJCF).
    references: tuple[str, ...] | None = None
    #: For description files: MJCF tip site, xacro package map and arguments, report name.
    tip_site: str | None = None
    packages: dict[str, str] = field(default_factory=dict)
    xacro_args: dict[str, str] = field(default_factory=dict)
    name: str | None = None


@dataclass
class RunReport:
    """The reports of every robot plus what is needed to reproduce them."""

    robots: list[RobotReport]
    config: RunConfig
    versions: dict[str, str]
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.robots) and bool(self.robots)

    @property
    def failures(self) -> list[str]:
        return [f for r in self.robots for f in r.failures]

    def as_dict(self) -> dict[str, Any]:
        th = self.config.thresholds
        return {
            "passed": self.passed,
            "seed": self.config.seed,
            "samples": self.config.samples,
            "ik_samples": self.config.ik_samples if self.config.ik else 0,
            "thresholds": th.as_dict(),
            "references": list(self.config.references or ()),
            "versions": self.versions,
            "seconds": self.seconds,
            "failures": self.failures,
            "robots": [r.as_dict() for r in self.robots],
        }


def versions() -> dict[str, str]:
    """Versions of r3kin, Pinocchio, numpy and Python."""
    import pinocchio as pin

    from .mujoco_model import versions as mujoco_versions

    return {
        "r3kin": str(r3kin.__version__),
        "pinocchio": str(pin.__version__),
        **mujoco_versions(),
        "numpy": str(np.__version__),
        "python": platform.python_version(),
    }


def bundled_robots() -> list[str]:
    """Every bundled robot table (``r3kin.robots()``)."""
    return list(r3kin.robots())


def validate_case(case: Case, config: RunConfig, progress: Progress | None = None
                  ) -> RobotReport:
    """Every check of one loaded case."""
    tick = progress or (lambda _msg: None)
    robot = case.robot
    th = config.thresholds
    rep = RobotReport(case.name, case.kind, case.source, robot.dof, config.samples,
                      robot.reach, th.position_for(robot.reach), th.rotation,
                      ik_required=th.ik_required)
    q = sample_q(robot, config.samples, config.seed)
    for label, message in case.mapping_errors.items():
        rep.checks.append(failed_check("model", label, message))
    results = {}
    for label, ref in case.references.items():
        try:
            results[label] = ref.evaluate(q)
            rep.checks += compare(robot, q, results[label], label, th)
        except Exception as exc:
            rep.checks.append(failed_check("compare", label, _err(exc)))
    if len(results) > 1:
        rep.checks += disagreement_checks(case, q, results, th)
    rep.checks += [note_check(label, msg) for label, msg in case.notes.items()]
    if not case.references and not case.mapping_errors:
        rep.checks.append(failed_check("model", "none", "no reference model for this robot"))
    tick(f"{case.name}: batch")
    try:
        rep.checks.append(batch_consistency(robot, q, th))
    except Exception as exc:
        rep.checks.append(failed_check("batch_vs_single", "r3kin", _err(exc)))
    tick(f"{case.name}: IK")
    if config.ik:
        if case.ik_reference is None:
            rep.ik = [IKSummary("none", False, "no Pinocchio model to make targets",
                                min_success=th.ik_min_success, primary=True)]
        else:
            rep.ik = ik_cross_check(robot, case.ik_reference, config.ik_samples, config.seed,
                                    th)
    return rep


def validate_one(spec: str, config: RunConfig, workdir: Path,
                 progress: Progress | None = None) -> RobotReport:
    """Load ``spec`` and check it; a failure to load becomes a failing report."""
    tick = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    name = config.name or (Path(spec).stem if ("/" in spec or spec.endswith(
        (".toml", ".urdf", ".xml", ".xacro"))) else spec)
    tick(f"{name}: load")
    try:
        case = build_case(spec, workdir, base_link=config.base_link, tip_link=config.tip_link,
                          references=config.references, tip_site=config.tip_site,
                          packages=config.packages, xacro_args=config.xacro_args,
                          name=config.name)
    except Exception as exc:
        for _ in range(STEPS_PER_ROBOT - 1):
            tick(f"{name}: failed")
        return RobotReport(name, "unknown", spec, error=f"cannot load: {_err(exc)}",
                           ik_required=config.thresholds.ik_required,
                           position_tol=config.thresholds.position,
                           rotation_tol=config.thresholds.rotation,
                           seconds=time.perf_counter() - t0)
    tick(f"{case.name}: compare")
    try:
        rep = validate_case(case, config, progress)
    except Exception as exc:
        rep = RobotReport(case.name, case.kind, case.source, case.robot.dof,
                          error=f"validation crashed: {_err(exc)}\n{traceback.format_exc()}",
                          ik_required=config.thresholds.ik_required)
    rep.seconds = time.perf_counter() - t0
    return rep


def run(specs: Sequence[str], config: RunConfig | None = None,
        progress: Progress | None = None, *,
        jobs: Sequence[tuple[str, RunConfig]] | None = None,
        finished: Callable[[RobotReport], None] | None = None) -> RunReport:
    """Validate every robot in ``specs`` (names, table files, URDF/xacro/MJCF files), or
    every ``(spec, config)`` of ``jobs`` (one chain each, e.g. ``--all-chains``);
    ``finished(report)`` is called as each robot's report is complete."""
    config = config or RunConfig()
    todo = list(jobs) if jobs is not None else [(s, config) for s in specs]
    t0 = time.perf_counter()
    reports = []
    with make_workdir() as tmp:
        for s, c in todo:
            reports.append(validate_one(s, c, Path(tmp), progress))
            if finished is not None:
                finished(reports[-1])
    return RunReport(reports, config, versions(), time.perf_counter() - t0)


def _err(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"
