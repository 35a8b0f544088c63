"""Path following's per-step rules, compiled (:func:`r3kin.ik.path.follow` and the
strategies' compiled follow loops call these, so each rule exists once)."""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel
from .limits import TWO_PI, copy_row


@kernel
def predict(qs: np.ndarray, k: int, semi: bool, hand: np.ndarray, out: np.ndarray) -> None:
    """The guess of step ``k >= 1`` into ``out`` (dof,): ``hand`` with ``semi`` (every
    semi-automatic step snaps from the hand pose), else the linear prediction
    ``2 qs[k-1] - qs[k-2]`` (``qs[0]`` for ``k = 1``); ``qs`` (N, dof)."""
    for j in range(out.shape[0]):
        if semi:
            out[j] = hand[j]
        elif k >= 2:
            out[j] = 2.0 * qs[k - 1, j] - qs[k - 2, j]
        else:
            out[j] = qs[0, j]


@kernel
def continue_from(q: np.ndarray, prev: np.ndarray, rotary: np.ndarray, limits: np.ndarray,
                  out: np.ndarray) -> int:
    """``out`` = ``q`` (dof,) with every rotary entry moved by a multiple of 2 pi to within
    pi of ``prev`` (``prev + (q - prev + pi) % 2 pi - pi``: a path's continuous angles).
    Returns -1 when ``out`` is inside ``limits`` (dof, 2), else the joint whose value
    changed most (the first of equals): continuing there leaves the limits."""
    inside = True
    for j in range(q.shape[0]):
        v = q[j]
        if rotary[j]:
            v = prev[j] + (q[j] - prev[j] + math.pi) % TWO_PI - math.pi
        out[j] = v
        inside = inside and limits[j, 0] <= v <= limits[j, 1]
    if inside:
        return -1
    bad, worst = 0, -1.0
    for j in range(q.shape[0]):
        d = abs(q[j] - out[j])
        if d > worst:
            bad, worst = j, d
    return bad


@kernel
def keep_step(clean: bool, q: np.ndarray, qs: np.ndarray, k: int, pe: float, ae: float,
              rotary: np.ndarray, limits: np.ndarray, cand: np.ndarray, pe_out: np.ndarray,
              ae_out: np.ndarray) -> bool:
    """A compiled follow loop's step ``k``: a ``clean`` solution ``q`` (dof,) (solved,
    within the tolerances and ``limits`` (dof, 2)) continued from ``qs[k-1]`` stored in
    ``qs[k]`` with its errors ``pe`` (m) / ``ae`` (rad); False (nothing stored) when it is
    not clean or continuing leaves the limits — the per-step path's case."""
    if not clean or continue_from(q, qs[k - 1], rotary, limits, cand) >= 0:
        return False
    copy_row(cand, qs[k])
    pe_out[k] = pe
    ae_out[k] = ae
    return True
