"""Joint limits modulo 2 pi and joint-space distances.

A ``rotary`` mask (dof,) is float64 everywhere (1.0 rotary, 0.0 telescope), as the packed
setups carry it: one compiled specialisation of each kernel here, not one per mask type."""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel

TWO_PI = 2.0 * math.pi
#: ``1 / (2 pi)``: turns counted by a multiply, not a division (a rounding case moves a
#: value by one turn at most where both representatives are equally near).
PER_TURN = 1.0 / TWO_PI


@kernel(inline=True)
def copy_row(src: np.ndarray, dst: np.ndarray) -> None:
    """``dst[:] = src`` for joint vectors (n,) by a loop: numpy's slice assignment in a
    kernel brings the formatted shape-mismatch error, ~2.5 s of each cold compile."""
    for j in range(src.shape[0]):
        dst[j] = src[j]


@kernel
def wrap(v: float, ref: float, lo: float, hi: float) -> float:
    """A rotary value ``v`` shifted by a multiple of 2 pi: the representative nearest
    ``ref``, stepped into ``[lo, hi]`` when that one is outside and another is inside
    (else the nearest one, outside)."""
    near = v + TWO_PI * np.rint((ref - v) * PER_TURN)
    if lo <= near <= hi:
        return near
    x = near
    if x < lo:
        x = x + TWO_PI * math.ceil((lo - x) * PER_TURN)
    if x > hi:
        x = x - TWO_PI * math.ceil((x - hi) * PER_TURN)
    return x if lo <= x <= hi else near


@kernel
def to_source_row(theta: np.ndarray, ref: np.ndarray, sign: np.ndarray, offset: np.ndarray,
                  rotary: np.ndarray, lo: np.ndarray, hi: np.ndarray, q: np.ndarray) -> bool:
    """Source values ``q`` (dof,) of NVO values ``theta`` (dof,), ``(theta - offset) * sign``,
    rotary joints wrapped by 2 pi into their limits nearest ``ref`` (:func:`wrap`). Returns
    whether every joint is inside its limits."""
    inside = True
    for j in range(theta.shape[0]):
        v = (theta[j] - offset[j]) * sign[j]
        if rotary[j]:
            v = wrap(v, ref[j], lo[j], hi[j])
        q[j] = v
        if not lo[j] <= v <= hi[j]:
            inside = False
    return inside


@kernel
def wrap_row(q: np.ndarray, ref: np.ndarray, lo: np.ndarray, hi: np.ndarray,
             rotary: np.ndarray, held: int) -> bool:
    """Every rotary entry of ``q`` (dof,) but ``held`` (-1: none) wrapped in place nearest
    ``ref`` (:func:`wrap`); whether a value changed."""
    shifted = False
    for k in range(q.shape[0]):
        if k != held and rotary[k]:
            v = wrap(q[k], ref[k], lo[k], hi[k])
            shifted = shifted or v != q[k]
            q[k] = v
    return shifted


@kernel
def wrap_pi(x: float) -> float:
    """``x`` (rad) wrapped into ``[-pi, pi)``: ``(x + pi) % 2 pi - pi``."""
    return (x + math.pi) % TWO_PI - math.pi


@kernel
def sq_distance(a: np.ndarray, b: np.ndarray, rotary: np.ndarray) -> float:
    """Squared distance ``sum (a - b)^2`` of two joint vectors (dof,), rotary differences
    wrapped into ``[-pi, pi)`` (:func:`wrap_pi`)."""
    out = 0.0
    for j in range(a.shape[0]):
        d = wrap_pi(a[j] - b[j]) if rotary[j] else a[j] - b[j]
        out += d * d
    return out


@kernel
def within(a: np.ndarray, b: np.ndarray, rotary: np.ndarray, tol: float) -> bool:
    """Whether every joint difference ``|a - b|`` (rad / m; rotary joints modulo 2 pi) is
    at most ``tol``; stops at the first that is not (a NaN difference counts as within)."""
    for j in range(a.shape[0]):
        d = a[j] - b[j]
        if rotary[j]:
            d = d - TWO_PI * np.rint(d * PER_TURN)
        if abs(d) > tol:
            return False
    return True


@kernel
def keep_distinct(q: np.ndarray, conv: np.ndarray, rotary: np.ndarray, tol: float,
                  keep: np.ndarray) -> None:
    """``keep`` (S,): the slots of ``q`` (S, dof) that converged (``conv`` (S,)) and are not
    :func:`within` ``tol`` of an earlier kept slot."""
    for a in range(q.shape[0]):
        keep[a] = conv[a]
        if not keep[a]:
            continue
        for b in range(a):
            if keep[b] and within(q[a], q[b], rotary, tol):
                keep[a] = False
                break


@kernel
def wrap_batch(q: np.ndarray, ref: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               rotary: np.ndarray, out: np.ndarray) -> None:
    """:func:`wrap` of every rotary entry of ``q`` (M, dof) towards ``ref`` (M, dof) or
    (1, dof) (a shared reference); other joints are copied."""
    for i in range(q.shape[0]):
        r = ref[min(i, ref.shape[0] - 1)]
        for j in range(q.shape[1]):
            out[i, j] = wrap(q[i, j], r[j], lo[j], hi[j]) if rotary[j] else q[i, j]

