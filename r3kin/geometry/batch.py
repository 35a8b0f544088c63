"""The subproblems over batches: ``(N, 3)`` arrays in, ``(N, ...)`` arrays out.

Each public function broadcasts its arguments (a single ``(3,)`` vector serves every row),
then one compiled kernel loops over the ``N`` rows calling the one-target kernel of
:mod:`r3kin.geometry.subproblems`, :mod:`~r3kin.geometry.sp56`, :mod:`~r3kin.geometry.lines`
or :mod:`~r3kin.geometry.angles` (the formulas are in their docstrings). Angles in rad,
lengths in m; ``exact`` (N,) is False where the least-squares angles are returned.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..kernels._jit import njit
from ._vec import m3, v3
from .angles import davenport2_one, davenport3_one
from .lines import common_normal_one
from .sp56 import sp5_one, sp6_one
from .subproblems import sp1_one, sp2_one, sp3_one, sp4_one

Array = NDArray[Any]


def _rows(*arrays: Any, width: tuple[int, ...] = (3,)) -> list[Array]:
    """Broadcast vectors to ``(N, *width)`` float64 C arrays (N >= 1)."""
    arr = [np.asarray(a, dtype=float) for a in arrays]
    for a in arr:
        if a.shape[a.ndim - len(width):] != width or a.ndim > len(width) + 1:
            raise ValueError(f"expected shape {width} or (N, {', '.join(map(str, width))}), "
                             f"got {a.shape}")
    n = max([a.shape[0] if a.ndim > len(width) else 1 for a in arr])
    return [np.ascontiguousarray(np.broadcast_to(a, (n, *width))) for a in arr]


def _scalars(x: Any, n: int) -> Array:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (n,)))


@njit(cache=True)
def _sp1(k, p, q, a, ok):
    for i in range(k.shape[0]):
        a[i], ok[i] = sp1_one(v3(k, i), v3(p, i), v3(q, i))


@njit(cache=True)
def _sp2(k1, k2, p1, p2, a1, a2, ok):
    for i in range(k1.shape[0]):
        a1[i, 0], a2[i, 0], a1[i, 1], a2[i, 1], ok[i] = sp2_one(
            v3(k1, i), v3(k2, i), v3(p1, i), v3(p2, i))


@njit(cache=True)
def _sp34(three, h, k, p, d, a, ok):
    for i in range(k.shape[0]):
        if three:
            a[i, 0], a[i, 1], ok[i] = sp3_one(v3(k, i), v3(p, i), v3(h, i), d[i])
        else:
            a[i, 0], a[i, 1], ok[i] = sp4_one(v3(h, i), v3(k, i), v3(p, i), d[i])


@njit(cache=True)
def _sp5(p0, p1, p2, p3, k1, k2, k3, a, n):
    for i in range(p0.shape[0]):
        n[i] = sp5_one(v3(p0, i), v3(p1, i), v3(p2, i), v3(p3, i), v3(k1, i), v3(k2, i),
                       v3(k3, i), a[i, 0], a[i, 1], a[i, 2])


@njit(cache=True)
def _sp6(h, k, p, d, a, n):
    for i in range(h.shape[0]):
        hh, kk, pp = h[i], k[i], p[i]
        n[i] = sp6_one(v3(hh, 0), v3(kk, 0), v3(pp, 0), v3(hh, 1), v3(kk, 1), v3(pp, 1),
                       v3(hh, 2), v3(kk, 2), v3(pp, 2), v3(hh, 3), v3(kk, 3), v3(pp, 3),
                       d[i, 0], d[i, 1], a[i, 0], a[i, 1])


@njit(cache=True)
def _normal(o1, h1, o2, h2, tol, c1, c2, dist, par):
    for i in range(o1.shape[0]):
        x, y, dist[i], par[i] = common_normal_one(v3(o1, i), v3(h1, i), v3(o2, i),
                                                  v3(h2, i), tol)
        c1[i, 0], c1[i, 1], c1[i, 2] = x
        c2[i, 0], c2[i, 1], c2[i, 2] = y


@njit(cache=True)
def _daven(k1, k2, k3, r, a, ok):
    for i in range(k1.shape[0]):
        if a.shape[1] == 2:
            (a[i, 0, 0], a[i, 0, 1], a[i, 0, 2], a[i, 1, 0], a[i, 1, 1], a[i, 1, 2],
             ok[i]) = davenport3_one(v3(k1, i), v3(k2, i), v3(k3, i), m3(r, i))
        else:
            a[i, 0, 0], a[i, 0, 1], ok[i] = davenport2_one(v3(k1, i), v3(k2, i), m3(r, i))


def sp1(k: Any, p: Any, q: Any) -> tuple[Array, Array]:
    """SP1 ``R(k, a) p = q``: angles ``(N,)``, exact ``(N,)``."""
    k, p, q = _rows(k, p, q)
    a, ok = np.empty(k.shape[0]), np.empty(k.shape[0], dtype=np.bool_)
    _sp1(k, p, q, a, ok)
    return a, ok


def sp2(k1: Any, k2: Any, p1: Any, p2: Any) -> tuple[Array, Array, Array]:
    """SP2 ``R(k1, a1) p1 = R(k2, a2) p2``: ``a1`` ``(N, 2)``, ``a2`` ``(N, 2)`` (pairs by
    column), exact ``(N,)``."""
    k1, k2, p1, p2 = _rows(k1, k2, p1, p2)
    n = k1.shape[0]
    a1, a2, ok = np.empty((n, 2)), np.empty((n, 2)), np.empty(n, dtype=np.bool_)
    _sp2(k1, k2, p1, p2, a1, a2, ok)
    return a1, a2, ok


def sp3(k: Any, p: Any, q: Any, d: Any) -> tuple[Array, Array]:
    """SP3 ``|R(k, a) p - q| = d``: both roots ``(N, 2)``, exact ``(N,)``."""
    k, p, q = _rows(k, p, q)
    n = k.shape[0]
    a, ok = np.empty((n, 2)), np.empty(n, dtype=np.bool_)
    _sp34(True, q, k, p, _scalars(d, n), a, ok)
    return a, ok


def sp4(h: Any, k: Any, p: Any, d: Any) -> tuple[Array, Array]:
    """SP4 ``h . R(k, a) p = d``: both roots ``(N, 2)``, exact ``(N,)``."""
    h, k, p = _rows(h, k, p)
    n = k.shape[0]
    a, ok = np.empty((n, 2)), np.empty(n, dtype=np.bool_)
    _sp34(False, h, k, p, _scalars(d, n), a, ok)
    return a, ok


def sp5(p0: Any, p1: Any, p2: Any, p3: Any, k1: Any, k2: Any, k3: Any
        ) -> tuple[Array, Array]:
    """SP5 ``p0 + R(k1, a1) p1 = R(k2, a2) (p2 + R(k3, a3) p3)``: solutions
    ``(N, 4, 3)`` (``[i, j] = (a1, a2, a3)``, first ``count[i]`` valid), count ``(N,)``."""
    rows = _rows(p0, p1, p2, p3, k1, k2, k3)
    n = rows[0].shape[0]
    a, cnt = np.zeros((n, 3, 4)), np.zeros(n, dtype=np.int64)  # C rows for the kernel
    _sp5(*rows, a, cnt)  # type: ignore[call-arg]
    return np.ascontiguousarray(a.transpose(0, 2, 1)), cnt


def sp6(h: Any, k: Any, p: Any, d: Any) -> tuple[Array, Array]:
    """SP6 (``h``, ``k``, ``p`` ``(N, 4, 3)`` the four terms, ``d`` ``(N, 2)``):
    solutions ``(N, 4, 2)`` (first ``count[i]`` valid), count ``(N,)``."""
    h, k, p = _rows(h, k, p, width=(4, 3))
    n = h.shape[0]
    dd = np.ascontiguousarray(np.broadcast_to(np.asarray(d, dtype=float), (n, 2)))
    a, cnt = np.zeros((n, 2, 4)), np.zeros(n, dtype=np.int64)  # C rows for the kernel
    _sp6(h, k, p, dd, a, cnt)
    return np.ascontiguousarray(a.transpose(0, 2, 1)), cnt


def common_normal(o1: Any, h1: Any, o2: Any, h2: Any, tol: float = 1e-9
                  ) -> tuple[Array, Array, Array, Array]:
    """Feet ``c1``, ``c2`` ``(N, 3)`` (m) of the common normal of two lines, their
    distance ``(N,)`` (m) and whether they are parallel ``(N,)``."""
    o1, h1, o2, h2 = _rows(o1, h1, o2, h2)
    n = o1.shape[0]
    c1, c2 = np.empty((n, 3)), np.empty((n, 3))
    dist, par = np.empty(n), np.empty(n, dtype=np.bool_)
    _normal(o1, h1, o2, h2, float(tol), c1, c2, dist, par)
    return c1, c2, dist, par


def line_meet(o1: Any, h1: Any, o2: Any, h2: Any, tol: float = 1e-9) -> Array | None:
    """Where two lines (points ``o`` (3,), unit directions ``h`` (3,)) meet — the foot of
    their common normal on the first (m) — or None when they are parallel or farther than
    ``tol`` (m) apart."""
    c1, _, dist, par = common_normal(o1, h1, o2, h2, tol)
    return None if par[0] or dist[0] > tol else np.asarray(c1[0])


def davenport3(k1: Any, k2: Any, k3: Any, r: Any) -> tuple[Array, Array]:
    """Both splits ``r = R(k1, a1) R(k2, a2) R(k3, a3)``: angles ``(N, 2, 3)``, exact
    ``(N,)``; ``r`` ``(3, 3)`` or ``(N, 3, 3)``."""
    k1, k2, k3 = _rows(k1, k2, k3)
    (rr,) = _rows(r, width=(3, 3))
    n = max(k1.shape[0], rr.shape[0])
    k1, k2, k3 = (np.ascontiguousarray(np.broadcast_to(x, (n, 3))) for x in (k1, k2, k3))
    rr = np.ascontiguousarray(np.broadcast_to(rr, (n, 3, 3)))
    a, ok = np.empty((n, 2, 3)), np.empty(n, dtype=np.bool_)
    _daven(k1, k2, k3, rr, a, ok)
    return a, ok


def davenport2(k1: Any, k2: Any, r: Any) -> tuple[Array, Array]:
    """The split ``r = R(k1, a1) R(k2, a2)``: angles ``(N, 2)``, exact ``(N,)``."""
    k1, k2 = _rows(k1, k2)
    (rr,) = _rows(r, width=(3, 3))
    n = max(k1.shape[0], rr.shape[0])
    k1, k2 = (np.ascontiguousarray(np.broadcast_to(x, (n, 3))) for x in (k1, k2))
    rr = np.ascontiguousarray(np.broadcast_to(rr, (n, 3, 3)))
    a, ok = np.empty((n, 1, 3)), np.empty(n, dtype=np.bool_)
    _daven(k1, k2, k2, rr, a, ok)
    return a[:, 0, :2].copy(), ok
