"""``calibrate``: identify an NVO table (and base, tool, joint offsets) from measured poses.

Pure numpy, no I/O: measurements come in as arrays (see :mod:`r3kin.measurements` for the
files). The steps: a closed-form start for base and tool, the identifiability analysis
(:mod:`.identify`) on the fit set, a robust Levenberg-Marquardt fit of the identifiable
parameters (:mod:`.solver`), then the calibrated table with base and tool folded in, and
before/after residuals on the fit set and on a hold-out set.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..robot import Robot
from ..rotation import Array
from ..table import NvoTable, segment_label
from .identify import Held, Identifiability, analyse
from .model import GROUPS, Model, Param, parameters
from .rigid import base_tool_start, kabsch, log_so3, pose
from .solver import Measurements, fit, residuals, weighted_jacobian


@dataclass(frozen=True)
class Residuals:
    """Per-configuration errors: position (M,) in m and rotation (M,) in rad (None for
    position-only measurements)."""

    position: Array
    rotation: Array | None = None

    @staticmethod
    def of(model: Model, meas: Measurements) -> Residuals:
        r = residuals(model, meas)
        rot = None if meas.rotations is None else np.linalg.norm(r[:, 3:], axis=1)
        return Residuals(np.linalg.norm(r[:, :3], axis=1), rot)

    def stats(self) -> dict[str, float]:
        """RMS and max of position (m) and rotation (rad)."""
        out = {"position_rms": _rms(self.position), "position_max": _max(self.position)}
        if self.rotation is not None:
            out |= {"rotation_rms": _rms(self.rotation), "rotation_max": _max(self.rotation)}
        return out


def _rms(x: Array) -> float:
    return float(np.sqrt(np.mean(x**2))) if len(x) else 0.0


def _max(x: Array) -> float:
    return float(np.max(x)) if len(x) else 0.0


@dataclass(frozen=True)
class Change:
    """A fitted value in the table's units: ``name``, ``value``, ``unit``."""

    name: str
    value: float
    unit: str


@dataclass(frozen=True)
class CalibrationResult:
    """What :func:`calibrate` found.

    robot : the calibrated robot (its table has base and tool folded in; row names, units,
        notes and frames kept).
    nominal : the robot it started from.
    model : the fitted table with base and tool kept apart (SI transforms).
    params : every parameter considered; ``held`` those not fitted and why;
        ``identifiability`` the condition number, observability index, singular values.
    changes : fitted values against the nominal table, in the table's units.
    before, after : residuals on the fit set; ``holdout_before/after`` on the hold-out set.
    """

    robot: Robot
    nominal: Robot
    model: Model
    params: tuple[Param, ...]
    held: tuple[Held, ...]
    identifiability: Identifiability
    changes: tuple[Change, ...]
    before: Residuals
    after: Residuals
    holdout_before: Residuals | None
    holdout_after: Residuals | None
    iterations: int
    converged: bool
    outliers: int
    seconds: float
    n_fit: int
    n_holdout: int
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def table(self) -> NvoTable:
        return self.robot.table

    @property
    def fitted(self) -> tuple[Param, ...]:
        return tuple(self.params[i] for i in self.identifiability.kept)

    def summary(self) -> str:
        """A plain-text report (what ``r3kin calibrate`` prints)."""
        from .text import summary_text

        return summary_text(self)

    def as_dict(self) -> dict[str, Any]:
        """Every figure as plain values (JSON-ready)."""
        from .text import result_dict

        return result_dict(self)


def parse_groups(params: str | Sequence[str] | None) -> tuple[str, ...]:
    """``"lengths,offsets"`` or a sequence of group names -> a tuple; None = every group;
    ``"all"`` as well."""
    if params is None:
        return GROUPS
    items = params.split(",") if isinstance(params, str) else list(params)
    names = [s.strip() for s in items if s.strip()]
    if "all" in names:
        return GROUPS
    for n in names:
        if n not in GROUPS:
            raise ValueError(f"unknown parameter group {n!r}; expected a comma-separated "
                             f"subset of {', '.join(GROUPS)} (or 'all')")
    if not names:
        raise ValueError("no parameter group selected")
    return tuple(g for g in GROUPS if g in names)


def as_measurements(robot: Robot, q: ArrayLike, poses_or_points: ArrayLike) -> Measurements:
    """Check shapes and build :class:`Measurements` from ``q`` (M, dof) and poses
    (M, 4, 4) or points (M, 3), all SI."""
    qa = np.asarray(q, dtype=float)
    if qa.ndim != 2 or qa.shape[1] != robot.dof:
        raise ValueError(f"Expected `q` of shape (M, {robot.dof}), got {qa.shape}")
    m = np.asarray(poses_or_points, dtype=float)
    if m.shape == (len(qa), 4, 4):
        rot = m[:, :3, :3].copy()
        meas = Measurements(qa, m[:, :3, 3].copy(), rot)
        err = np.abs(np.swapaxes(rot, -1, -2) @ rot - np.eye(3))
        if np.any(err.max(axis=(1, 2)) > 1e-6) or np.any(np.linalg.det(rot) < 0):
            bad = int(np.argmax(err.max(axis=(1, 2))))
            raise ValueError(f"measurement {bad}: the rotation is not orthonormal")
    elif m.shape == (len(qa), 3):
        meas = Measurements(qa, m.copy(), None)
    else:
        raise ValueError(f"Expected poses (M, 4, 4) or points (M, 3) with M = {len(qa)}, got "
                         f"{m.shape}")
    if not (np.all(np.isfinite(qa)) and np.all(np.isfinite(m))):
        raise ValueError("Expected finite joint values and measurements")
    return meas


def start_model(model: Model, meas: Measurements, groups: tuple[str, ...]) -> Model:
    """Closed-form start: the base (and, for poses, tool) transform that best aligns the
    predicted poses with the measured ones; kept only if it lowers the residual."""
    if "base" not in groups:
        return model
    pred = model.poses(meas.q)
    if meas.rotations is not None and "tool" in groups and len(meas) >= 3:
        b, t = base_tool_start(pred, pose(meas.rotations, meas.positions))
        cand = Model(model.table, b @ model.base, model.tool @ t)
    elif len(meas) >= 3:
        pa, pm = pred[:, :3, 3], meas.positions
        ca, cm = pa.mean(axis=0), pm.mean(axis=0)
        rb = kabsch(pa - ca, pm - cm)
        cand = Model(model.table, pose(rb, cm - rb @ ca) @ model.base, model.tool)
    else:
        return model
    def cost(m: Model) -> float:
        return float(np.sum(residuals(m, meas)[:, :3] ** 2))
    return cand if cost(cand) < cost(model) else model


def calibrate(robot: Robot, q: ArrayLike, poses_or_points: ArrayLike, *,
              params: str | Sequence[str] | None = None,
              sigma: tuple[float, float] = (1e-4, 1e-4), robust: bool = True,
              holdout: float = 0.0, seed: int = 0, max_iter: int = 60,
              progress: Callable[[int, float], None] | None = None) -> CalibrationResult:
    """Calibrate ``robot`` from measured TCP poses or flange points.

    Parameters
    ----------
    robot : the nominal robot.
    q : (M, dof) joint values of the measurements (SI: rad, m).
    poses_or_points : (M, 4, 4) measured TCP poses, or (M, 3) measured positions of a point
        fixed to the flange (its offset is the tool translation; then the tool rotation is
        unidentifiable and reported so).
    params : parameter groups to fit (``"lengths,offsets"``, a sequence; default all of
        base, tool, offsets, lengths, directions).
    sigma : (position m, rotation rad) standard deviations: the weights of the residuals.
    robust : Huber-weight poses with large residuals (outliers).
    holdout : fraction of the measurements kept out of the fit and used to report
        prediction error.
    seed : of the hold-out split.
    progress : called as ``progress(iteration, weighted_rms)`` once per iteration.
    """
    t0 = time.perf_counter()
    groups = parse_groups(params)
    if not (sigma[0] > 0 and sigma[1] > 0):
        raise ValueError(f"Expected positive sigma, got {sigma}")
    if not 0.0 <= holdout < 1.0:
        raise ValueError(f"Expected holdout in [0, 1), got {holdout}")
    meas = as_measurements(robot, q, poses_or_points)
    n = len(meas)
    order = np.random.default_rng(seed).permutation(n)
    n_hold = round(holdout * n)
    hold_idx, fit_idx = np.sort(order[:n_hold]), np.sort(order[n_hold:])
    if len(fit_idx) < 1:
        raise ValueError("no measurements left to fit")
    train = meas.subset(fit_idx)
    test = meas.subset(hold_idx) if n_hold else None
    nominal = Model(robot.table)
    all_params = parameters(robot.table, groups)
    model = start_model(nominal, train, groups)
    ident = analyse(weighted_jacobian(model, train, all_params, sigma), all_params,
                    len(train))
    kept = [all_params[i] for i in ident.kept]
    result = fit(model, train, kept, sigma=sigma, robust=robust, max_iter=max_iter,
                 progress=progress)
    final = result.model
    calibrated = Robot(_provenance(final.baked(), robot.table))
    return CalibrationResult(
        robot=calibrated, nominal=robot, model=final, params=tuple(all_params),
        held=ident.held, identifiability=ident, changes=tuple(changes(nominal, final)),
        before=Residuals.of(nominal, train), after=Residuals.of(final, train),
        holdout_before=None if test is None else Residuals.of(nominal, test),
        holdout_after=None if test is None else Residuals.of(final, test),
        iterations=result.iterations, converged=result.converged, outliers=result.outliers,
        seconds=time.perf_counter() - t0, n_fit=len(train), n_holdout=n_hold,
        options={"params": list(groups), "sigma": list(sigma), "robust": robust,
                 "holdout": holdout, "seed": seed,
                 "measurements": "poses" if meas.rotations is not None else "points"},
    )


def _provenance(table: NvoTable, nominal: NvoTable) -> NvoTable:
    from dataclasses import replace

    source: dict[str, Any] = {"kind": "calibrated", "nominal": nominal.name or "unnamed"}
    if nominal.source.get("kind"):
        source["nominal_kind"] = str(nominal.source["kind"])
    return replace(table, source=source)


def changes(nominal: Model, final: Model) -> list[Change]:
    """Fitted values against the nominal model, in the nominal table's units."""
    t0, t1 = nominal.table, final.table
    lu, au = t0.units.length, t0.units.angle
    ls, ans = t0.units.length_scale, t0.units.angle_scale
    out: list[Change] = []
    for name, tf in (("base", final.base @ np.linalg.inv(nominal.base)),
                     ("tool", np.linalg.inv(nominal.tool) @ final.tool)):
        for a, v in zip("xyz", tf[:3, 3]):
            out.append(Change(f"{name}.{a}", float(v) / ls, lu))
        for a, v in zip("xyz", log_so3(tf[:3, :3])):
            out.append(Change(f"{name}.r{a}", float(v) / ans, au))
    for j0, j1 in zip(t0.joints, t1.joints):
        o1 = j1.offset if j1.sign == j0.sign else -j1.offset  # a flipped row negates both
        out.append(Change(f"offset {j0.name}", float(o1 - j0.offset),
                          au if j0.kind == "rotary" else lu))
    for k, (r0, r1) in enumerate(zip(t0.rows, t1.rows)):
        u0, u1 = np.asarray(r0.nvo), np.asarray(r1.nvo)
        u0, u1 = u0 / np.linalg.norm(u0), u1 / np.linalg.norm(u1)
        flip = float(u0 @ u1) < 0
        l1 = -r1.length if flip else r1.length
        out.append(Change(f"length {segment_label(k)}", float(l1 - r0.length), lu))
        ang = rotation_angle_between(u0, -u1 if flip else u1)
        out.append(Change(f"direction {segment_label(k)}", ang / ans, au))
    return out


def rotation_angle_between(u: Array, v: Array) -> float:
    """Angle (rad) between unit vectors, accurate for small angles."""
    return float(np.arctan2(np.linalg.norm(np.cross(u, v)), float(u @ v)))


__all__ = ["CalibrationResult", "Change", "Residuals", "calibrate", "parse_groups"]
