"""Robust weighted Levenberg-Marquardt over the kept parameters of a :class:`Model`.

Each pose's residual (position in m, rotation in rad) is divided by its standard deviation
(``sigma``); poses whose weighted residual norm exceeds ``HUBER_K`` times the median are
down-weighted as in Huber's estimator (iteratively re-weighted least squares). Steps solve
the column-scaled damped normal equations by least squares. Pure numpy, no I/O.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..rotation import Array
from .jacobian import identification_jacobian, pose_residuals
from .model import Model, Param

#: Huber threshold, in multiples of the median weighted residual norm of a pose.
HUBER_K = 3.0


@dataclass(frozen=True)
class Measurements:
    """Joint values ``q`` (M, dof) in SI, measured ``positions`` (M, 3) in m and, for pose
    measurements, ``rotations`` (M, 3, 3); ``None`` for position-only (points)."""

    q: Array
    positions: Array
    rotations: Array | None = None

    @property
    def rows_per_pose(self) -> int:
        return 3 if self.rotations is None else 6

    def subset(self, idx: NDArray[np.intp]) -> Measurements:
        return Measurements(self.q[idx], self.positions[idx],
                            None if self.rotations is None else self.rotations[idx])

    def __len__(self) -> int:
        return int(self.q.shape[0])


def row_weights(meas: Measurements, sigma: tuple[float, float]) -> Array:
    """Per residual row: 1 / sigma_position (3 rows) then 1 / sigma_rotation (3 rows)."""
    w = [1.0 / sigma[0]] * 3 + ([1.0 / sigma[1]] * 3 if meas.rotations is not None else [])
    return np.array(w)


def residuals(model: Model, meas: Measurements) -> Array:
    """``(M, 3 or 6)`` measured minus predicted."""
    return pose_residuals(model.poses(meas.q), meas.positions, meas.rotations)


def weighted_jacobian(model: Model, meas: Measurements, params: list[Param],
                      sigma: tuple[float, float]) -> Array:
    """``(M * rows, P)`` identification Jacobian, rows divided by sigma."""
    jac = identification_jacobian(model, meas.q, params)[:, : meas.rows_per_pose]
    jac = jac * row_weights(meas, sigma)[None, :, None]
    return np.asarray(jac.reshape(-1, len(params)), dtype=float)


def _huber(norms: Array, c: float) -> tuple[Array, float]:
    """Weights and total Huber loss of per-pose residual norms for threshold ``c``."""
    if not np.isfinite(c):
        return np.ones_like(norms), float(0.5 * np.sum(norms**2))
    w = np.where(norms <= c, 1.0, c / np.maximum(norms, 1e-300))
    loss = np.where(norms <= c, 0.5 * norms**2, c * norms - 0.5 * c * c)
    return w, float(np.sum(loss))


@dataclass(frozen=True)
class FitResult:
    model: Model
    iterations: int
    converged: bool
    outliers: int  # poses down-weighted at the end


def fit(model: Model, meas: Measurements, params: list[Param], *,
        sigma: tuple[float, float] = (1e-4, 1e-4), robust: bool = True, max_iter: int = 60,
        progress: Callable[[int, float], None] | None = None) -> FitResult:
    """Minimise the (Huber-)weighted residuals of ``meas`` over ``params``."""
    wrow = row_weights(meas, sigma)
    lam = 1e-6
    it = 0
    converged = False
    n_out = 0
    if not params:
        return FitResult(model, 0, True, 0)
    for it in range(1, max_iter + 1):
        r = residuals(model, meas) * wrow
        norms = np.linalg.norm(r, axis=1)
        c = HUBER_K * float(np.median(norms)) if robust else np.inf
        c = max(c, 1e-300)
        w, loss = _huber(norms, c)
        n_out = int(np.count_nonzero(w < 1.0))
        if progress is not None:
            progress(it, float(np.sqrt(np.mean(norms**2))))
        if loss == 0.0:
            converged = True
            break
        sw = np.sqrt(w)
        jac = weighted_jacobian(model, meas, params, sigma)
        a = jac * np.repeat(sw, meas.rows_per_pose)[:, None]
        b = (r * sw[:, None]).reshape(-1)
        scale = np.linalg.norm(a, axis=0)
        scale = np.where(scale > 0, scale, 1.0)
        a_s = a / scale
        # Normal equations of the column-scaled problem (unit diagonal): one small solve per
        # damping value (tall LAPACK factorisations are slow where BLAS threads compete).
        gram = np.dot(a_s.T, a_s)  # np.dot: matmul of a transposed view is slow here
        g = np.dot(a_s.T, b)
        eye = np.eye(len(params))
        accepted = False
        for _ in range(12):
            try:
                step_s = np.linalg.solve(gram + lam * eye, g)
            except np.linalg.LinAlgError:
                lam *= 10.0
                continue
            step = step_s / scale
            trial = model.step(params, step)
            rt = residuals(trial, meas) * wrow
            _, loss_t = _huber(np.linalg.norm(rt, axis=1), c)
            if loss_t <= loss:
                model = trial
                lam = max(lam / 10.0, 1e-12)
                accepted = True
                break
            lam *= 10.0
        if not accepted:  # no descent even with heavy damping: at the minimum
            converged = True
            break
        if np.linalg.norm(step_s) < 1e-12 or loss - loss_t <= 1e-15 * loss:
            converged = True
            break
    return FitResult(model, it, converged, n_out)
