"""Comparisons of r3kin against a reference, one :class:`CheckResult` per quantity.

No Pinocchio here: a reference is anything that fills a
:class:`~r3kin_validation.pinocchio_model.ReferenceResult` (Pinocchio, the DH product).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from r3kin import Robot
from r3kin.rotation import rotation_distance

from .pinocchio_model import ReferenceResult
from .results import Array, CheckResult, Thresholds


def _worst(errors: Array, names: Sequence[str], q: Array, threshold: float
           ) -> tuple[Array, str, list[float], int]:
    """Per-sample maximum over items of ``errors`` (K, n_items), the item to name, the worst
    sample's q, and how many items exceed ``threshold`` there.

    The item named is, for a failing check, the *first* item in chain order over the
    threshold at the worst sample — where the error starts, since every later frame inherits
    it — and otherwise the item with the largest error.
    """
    if errors.ndim == 1:
        errors = errors[:, None]
    if errors.shape[1] == 0:  # nothing to compare (a robot without joints has no Jacobian)
        return np.zeros(errors.shape[0]), "", q[0].tolist() if q.size else [], 0
    per_sample = errors.max(axis=1)
    s = int(np.argmax(per_sample))
    over = np.flatnonzero(~(errors[s] <= threshold))  # NaN counts as over
    i = int(over[0]) if over.size else int(np.argmax(errors[s]))
    item = names[i] if names else ""
    return per_sample, item, q[s].tolist(), int(over.size)


def _check(name: str, reference: str, unit: str, errors: Array, names: Sequence[str],
           q: Array, threshold: float) -> CheckResult:
    per_sample, item, worst_q, n_over = _worst(errors, names, q, threshold)
    return CheckResult(name, reference, unit, per_sample, threshold, item, worst_q,
                       items=max(1, len(names)), items_over=n_over)


def compare(robot: Robot, q: Array, ref: ReferenceResult, reference: str,
            thresholds: Thresholds) -> list[CheckResult]:
    """Every quantity ``ref`` provides, against r3kin at ``q`` (K, dof)."""
    ptol = thresholds.position_for(robot.reach)
    rtol = thresholds.rotation
    out: list[CheckResult] = []
    tcp = robot.fk(q)
    out.append(_check("tcp_position", reference, "m",
                      np.linalg.norm(tcp[:, :3, 3] - ref.tcp[:, :3, 3], axis=-1), [], q, ptol))
    out.append(_check("tcp_rotation", reference, "rad",
                      rotation_distance(tcp[:, :3, :3], ref.tcp[:, :3, :3]), [], q, rtol))
    if ref.frames:
        names = list(ref.frames)
        mine = robot.frames(q)
        index = {n: i for i, n in enumerate(robot.frame_names)}
        theirs = np.stack([ref.frames[n] for n in names], axis=1)  # (K, F, 4, 4)
        ours = mine[:, [index[n] for n in names]]
        out.append(_check("frame_position", reference, "m",
                          np.linalg.norm(ours[..., :3, 3] - theirs[..., :3, 3], axis=-1),
                          names, q, ptol))
        out.append(_check("frame_rotation", reference, "rad",
                          rotation_distance(ours[..., :3, :3], theirs[..., :3, :3]),
                          names, q, rtol))
    if ref.points:
        idx = sorted(ref.points)
        labels = [robot.point_names[i] for i in idx]
        fwd = robot.forward(q)
        theirs_p = np.stack([ref.points[i] for i in idx], axis=1)
        out.append(_check("point_position", reference, "m",
                          np.linalg.norm(fwd.points[:, idx] - theirs_p, axis=-1),
                          labels, q, ptol))
        if ref.point_rotations:
            # rotations[:, i] is the cumulative rotation after the rows before point i.
            theirs_r = np.stack([ref.point_rotations[i] for i in idx], axis=1)
            out.append(_check("point_rotation", reference, "rad",
                              rotation_distance(fwd.rotations[:, idx], theirs_r),
                              labels, q, rtol))
    if ref.joint_axes:
        out += _joint_checks(robot, q, ref, reference, ptol, rtol)
    if ref.jacobian is not None:
        jac = robot.jacobian(q)
        diff = np.abs(jac - ref.jacobian)  # (K, 6, dof)
        names = list(robot.joint_names)
        out.append(_check("jacobian_linear", reference, "m", diff[:, :3].max(axis=1),
                          names, q, ptol))
        out.append(_check("jacobian_angular", reference, "rad", diff[:, 3:].max(axis=1),
                          names, q, rtol))
    return out


def _joint_checks(robot: Robot, q: Array, ref: ReferenceResult, reference: str, ptol: float,
                  rtol: float) -> list[CheckResult]:
    """Joint axes (angle between the directions) and joint origins (distance of the
    reference's joint origin from r3kin's axis line, which runs through the row's start
    point along its current direction)."""
    fwd = robot.forward(q)
    chain = robot.chain
    j_index = {n: i for i, n in enumerate(robot.joint_names)}
    # A table driver (a mimic driver off the chain) turns no row: no axis on the chain.
    names = [n for n in robot.joint_names if n in ref.joint_axes
             and chain.joint_row[j_index[n]] >= 0]
    axis_err = np.empty((q.shape[0], len(names)))
    line_err = np.empty((q.shape[0], len(names)))
    for c, name in enumerate(names):
        j = j_index[name]
        row = int(chain.joint_row[j])
        d = fwd.directions[:, row] * chain.sign[j]
        a = ref.joint_axes[name]
        a = a / np.linalg.norm(a, axis=-1, keepdims=True)
        cross = np.linalg.norm(np.cross(d, a), axis=-1)
        axis_err[:, c] = np.arctan2(cross, np.sum(d * a, axis=-1))
        rel = ref.joint_origins[name] - fwd.points[:, row]
        line_err[:, c] = np.linalg.norm(np.cross(rel, d), axis=-1)
    return [
        _check("joint_axis", reference, "rad", axis_err, names, q, rtol),
        _check("joint_origin", reference, "m", line_err, names, q, ptol),
    ]


#: Samples checked one by one for the Jacobian, frames and points (the TCP pose: all).
SINGLE_CALL_SAMPLES = 200


def batch_consistency(robot: Robot, q: Array, thresholds: Thresholds) -> CheckResult:
    """One batched call against single calls: the TCP pose for every sample; the Jacobian,
    named frames and kink points for the first :data:`SINGLE_CALL_SAMPLES`.

    The error is the largest entry difference (m for positions and linear Jacobian rows,
    unitless for rotation entries); the threshold is the position threshold.
    """
    calls: list[tuple[str, Callable[..., Array], int]] = [
        ("fk", robot.fk, q.shape[0]),
        ("jacobian", robot.jacobian, SINGLE_CALL_SAMPLES),
        ("points", robot.points, SINGLE_CALL_SAMPLES)]
    if robot.frame_names:
        calls.append(("frames", robot.frames, SINGLE_CALL_SAMPLES))
    err = np.zeros((q.shape[0], len(calls)))
    for c, (_, fn, limit) in enumerate(calls):
        sub = q[:limit]
        batched = fn(sub)
        single = np.stack([fn(qi) for qi in sub])
        diff = np.abs(batched - single).reshape(sub.shape[0], -1)
        err[: sub.shape[0], c] = diff.max(axis=1) if diff.shape[1] else 0.0
    return _check("batch_vs_single", "r3kin", "m", err, [n for n, *_ in calls], q,
                  thresholds.position_for(robot.reach))


def failed_check(name: str, reference: str, message: str) -> CheckResult:
    """A check that could not run (a model that does not load, a mapping that fails)."""
    return CheckResult(name, reference, "", np.zeros(0), 0.0, message=message)
