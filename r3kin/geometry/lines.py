"""Two lines in space: their common normal, and whether they meet or are parallel.

A line is a point ``o`` (m) and a unit direction ``h``. For non-parallel lines the common
normal runs along ``n = h1 x h2``; its feet are ``c1 = o1 + t1 h1`` and ``c2 = o2 + t2 h2``
with ``t1 = ((o2 - o1) x h2) . n / |n|^2`` and ``t2 = ((o2 - o1) x h1) . n / |n|^2``; the
lines meet when ``|c1 - c2|`` (their distance) vanishes. Parallel lines (``|n| <= tol``)
have no unique normal: ``c1 = o1`` and ``c2`` is its foot on line 2.
"""

from __future__ import annotations

import numpy as np

from ..kernels._jit import njit
from ._vec import add, cross, dot, norm, scale, sub


@njit(cache=True)
def common_normal_one(o1, h1, o2, h2, tol):
    """``(c1, c2, distance, parallel)``: the feet (m) of the common normal of the lines
    ``(o1, h1)`` and ``(o2, h2)``, their distance (m) and whether ``|h1 x h2| <= tol``."""
    n = cross(h1, h2)
    nn = dot(n, n)
    d = sub(o2, o1)
    if nn <= tol * tol:
        c2 = add(o2, scale(dot(sub(o1, o2), h2), h2))
        return o1, c2, norm(sub(c2, o1)), True
    t1 = dot(cross(d, h2), n) / nn
    t2 = dot(cross(d, h1), n) / nn
    c1 = add(o1, scale(t1, h1))
    c2 = add(o2, scale(t2, h2))
    return c1, c2, norm(sub(c2, c1)), False


def parallel_sign(a: np.ndarray, b: np.ndarray) -> float:
    """+1 / -1 when the unit vectors ``a`` and ``b`` (3,) are (anti)parallel to 1e-12, else
    0 (structure detection on a chain's axes; plain numpy)."""
    d = float(a @ b)
    return float(np.sign(d)) if abs(abs(d) - 1.0) < 1e-12 else 0.0
