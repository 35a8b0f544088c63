"""Identifiability: which parameters the measurements determine, from the SVD and a
rank-revealing pass over the weighted identification Jacobian.

Columns are scaled to unit norm first (so metres and radians compare). Walking through the
parameters in :data:`~r3kin.calibration.model.GROUPS` order, a parameter is *kept* when its
column has a component of relative size above ``tol`` outside the span of the columns kept
before it; otherwise it is *held* (not fitted): either it has no effect on the measurements
(unidentifiable) or it is a combination of kept parameters (coupled — the report names them).
Pure numpy, no I/O.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..rotation import Array
from .model import Param

#: A column with an RMS effect (in weighted units per unit step) below this has no effect.
NO_EFFECT = 1e-8
#: A column whose part outside the kept span is below this fraction of its norm is coupled.
COUPLED = 1e-5


@dataclass(frozen=True)
class Held:
    """A parameter the fit holds at its nominal value, and why."""

    param: Param
    reason: str  # "unidentifiable" or "coupled"
    partners: tuple[str, ...] = ()

    def describe(self) -> str:
        if self.reason == "unidentifiable":
            return f"{self.param.name}: unidentifiable (no effect on these measurements)"
        with_ = ", ".join(self.partners) if self.partners else "other parameters"
        return f"{self.param.name}: coupled with {with_} (held)"


@dataclass(frozen=True)
class Identifiability:
    """Result of :func:`analyse`.

    kept : indices (into the parameter list) of the parameters that are fitted.
    held : the others, with reasons.
    singular_values : of the column-scaled Jacobian of the kept parameters, descending.
    condition : their ratio largest / smallest (1 is ideal).
    observability : the index O1 = (s_1 ... s_r)^(1/r) / sqrt(K) for K configurations
        (Borm & Menq), of the same scaled Jacobian; larger is better.
    """

    kept: tuple[int, ...]
    held: tuple[Held, ...]
    singular_values: Array
    condition: float
    observability: float


def analyse(jac: Array, params: list[Param], n_configs: int, *, tol: float = COUPLED,
            no_effect: float = NO_EFFECT) -> Identifiability:
    """Identifiability of ``params`` from the weighted Jacobian ``jac`` (rows, P)."""
    rows = jac.shape[0]
    norms = np.linalg.norm(jac, axis=0)
    scaled = jac / np.where(norms > 0, norms, 1.0)
    gram = np.dot(scaled.T, scaled)  # (P, P): the pass below works on it alone
    kept: list[int] = []
    held: list[Held] = []
    for c, p in enumerate(params):
        if norms[c] / np.sqrt(max(rows, 1)) < no_effect:
            held.append(Held(p, "unidentifiable"))
            continue
        coef = _project(gram, kept, c)
        outside = gram[c, c] - (gram[c, kept] @ coef if kept else 0.0)
        if outside > tol * tol:
            kept.append(c)
        else:
            big = np.argsort(-np.abs(coef))
            partners = tuple(params[kept[i]].name for i in big[:4]
                             if abs(coef[i]) > 0.05 * np.max(np.abs(coef)))
            held.append(Held(p, "coupled", partners))
    sub = gram[np.ix_(kept, kept)]
    sv = np.sqrt(np.maximum(np.linalg.eigvalsh(sub)[::-1], 0.0)) if kept else np.zeros(0)
    cond = float(sv[0] / sv[-1]) if len(sv) and sv[-1] > 0 else float("inf")
    return Identifiability(tuple(kept), tuple(held), sv, cond, observability(sv, n_configs))


def _project(gram: Array, kept: list[int], c: int) -> Array:
    """Coefficients of column ``c`` on the kept columns (least squares, via the Gram)."""
    if not kept:
        return np.zeros(0)
    sub = gram[np.ix_(kept, kept)]
    return np.asarray(np.linalg.solve(sub, gram[kept, c]), dtype=float)


def observability(singular_values: Array, n_configs: int) -> float:
    """O1 = geometric mean of the singular values / sqrt(configurations)."""
    sv = np.asarray(singular_values, dtype=float)
    if len(sv) == 0 or np.any(sv <= 0):
        return 0.0
    return float(np.exp(np.mean(np.log(sv))) / np.sqrt(max(n_configs, 1)))
