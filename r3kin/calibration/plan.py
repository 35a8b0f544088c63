"""Well-conditioned measurement configurations for a table (``r3kin calibrate --plan N``).

Candidates are drawn uniformly inside the joint limits; configurations are then picked one
at a time, each the candidate that most increases ``log det`` of the information matrix of
the identifiable parameters (greedy D-optimal design) — the same quantity the observability
index O1 measures. Pure numpy, no I/O.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..robot import Robot
from ..rotation import Array
from .fit import parse_groups
from .identify import analyse, observability
from .model import Model, parameters
from .solver import Measurements, weighted_jacobian


def sampling_box(robot: Robot) -> Array:
    """``(dof, 2)`` bounds to draw from: the limits; +-pi for continuous rotary joints,
    +-max(0.1 m, reach / 2) for unlimited telescope joints."""
    box = np.array(robot.limits, dtype=float)
    for j in range(robot.dof):
        span = np.pi if robot.is_rotary[j] else max(0.1, robot.reach / 2)
        box[j, 0] = box[j, 0] if np.isfinite(box[j, 0]) else -span
        box[j, 1] = box[j, 1] if np.isfinite(box[j, 1]) else span
    return box


def random_configurations(robot: Robot, n: int, seed: int = 0) -> Array:
    """``(n, dof)`` configurations uniform inside :func:`sampling_box`."""
    box = sampling_box(robot)
    return np.random.default_rng(seed).uniform(box[:, 0], box[:, 1], size=(n, robot.dof))


@dataclass(frozen=True)
class Plan:
    """``q`` (N, dof) proposed configurations (SI); ``observability`` their index O1 and
    ``random_observability`` that of N random configurations, for comparison."""

    q: Array
    observability: float
    random_observability: float
    identifiable: int
    parameters: int


def plan_configurations(robot: Robot, n: int, *, params: str | Sequence[str] | None = None,
                        points: bool = False, sigma: tuple[float, float] = (1e-4, 1e-4),
                        candidates: int | None = None, exchanges: int = 2,
                        seed: int = 0) -> Plan:
    """Propose ``n`` measurement configurations for ``robot`` (see the module docstring).

    ``points``: plan for position-only measurements. ``candidates`` defaults to
    ``max(500, 5 n)`` (capped at 3000); ``exchanges`` passes then swap chosen
    configurations for better candidates.
    """
    if n < 1:
        raise ValueError(f"Expected at least 1 configuration, got {n}")
    k = candidates or min(3000, max(500, 5 * n))
    groups = parse_groups(params)
    q = random_configurations(robot, k, seed)
    fake = np.zeros((k, 3))
    meas = Measurements(q, fake, None if points else np.broadcast_to(np.eye(3), (k, 3, 3)))
    model = Model(robot.table)
    all_params = parameters(robot.table, groups)
    rows = meas.rows_per_pose
    jac_all = weighted_jacobian(model, meas, all_params, sigma)
    ident = analyse(jac_all, all_params, k)
    jac = jac_all[:, list(ident.kept)]
    jac = jac / np.where(np.linalg.norm(jac, axis=0) > 0, np.linalg.norm(jac, axis=0), 1.0)
    jac *= np.sqrt(k)  # columns of RMS 1 per configuration
    x = jac.reshape(k, rows, -1)
    p = x.shape[2]
    sq = np.sum(x**2, axis=1)  # (k, p): each candidate's share of the diagonal

    def gains(info: Array) -> Array:
        """Increase of log det of the column-normalised information for each candidate."""
        chol = np.linalg.cholesky(info)
        y = np.linalg.solve(chol, x.reshape(-1, p).T).T.reshape(k, rows, p)
        logdet = np.linalg.slogdet(y @ np.swapaxes(y, -1, -2) + np.eye(rows))[1]
        return np.asarray(logdet - np.sum(np.log1p(sq / np.diag(info)), axis=1), dtype=float)

    ridge = 1e-6 * np.eye(p)
    info = ridge.copy()
    chosen: list[int] = []
    free = np.ones(k, dtype=bool)
    for _ in range(min(n, k)):  # greedy additions
        gain = gains(info)
        gain[~free] = -np.inf
        best = int(np.argmax(gain))
        chosen.append(best)
        free[best] = False
        info = info + x[best].T @ x[best]
    for _ in range(exchanges):  # then exchange passes: swap a chosen one for a better one
        swapped = False
        for slot in range(len(chosen)):
            old = chosen[slot]
            reduced = info - x[old].T @ x[old]
            gain = gains(reduced)
            keep = gain[old]
            gain[~free] = -np.inf
            best = int(np.argmax(gain))
            if gain[best] > keep + 1e-9:
                free[old], free[best] = True, False
                chosen[slot] = best
                info = reduced + x[best].T @ x[best]
                swapped = True
        if not swapped:
            break
    picked = q[np.array(chosen)]

    kept_jac = jac_all[:, list(ident.kept)].reshape(k, rows, -1)

    def o1(idx: NDArray[np.intp]) -> float:
        """O1 of the configurations ``idx``, scaled as :func:`analyse` scales a fit set."""
        sub = kept_jac[idx].reshape(len(idx) * rows, -1)
        sub = sub / np.where(np.linalg.norm(sub, axis=0) > 0, np.linalg.norm(sub, axis=0), 1)
        sv = np.sqrt(np.maximum(np.linalg.eigvalsh(np.dot(sub.T, sub)), 0.0))
        return observability(np.asarray(sv, dtype=float), len(idx))

    rand = np.random.default_rng(seed + 1).choice(k, size=min(n, k), replace=False)
    return Plan(picked, o1(np.array(chosen)), o1(rand), len(ident.kept), len(all_params))
