"""The ``k`` poses of a library nearest a target, visiting only the cells that can hold them.

A pose is the feature vector ``f = [p, s R]`` (12,): position (m) and the rotation scaled
by ``s`` (m), as in :mod:`r3kin.ik.numeric`'s seed library. Its squared distance to the
target's ``f_t`` is ``|f_t|^2 - 2 score`` with ``score = f_t . f - |f|^2 / 2`` (the form of
:func:`r3kin.kernels.lm.library_scores`), and it is at least the squared position
distance. :func:`index` sorts the library into a grid of cells over the positions once;
:func:`nearest` scores the members of a cell only when the cell's box of positions is
nearer than the current ``k``-th best distance (first the cell nearest the target), so
the answer is the exhaustive one's — the ``k`` largest scores, ties to the lower library
index — at a fraction of the work.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel

#: Slack (m^2) on the pruning bound: the scores' rounding never prunes a cell it should visit.
BOUND_SLACK = 1e-9


def index(aug_t: np.ndarray, per_axis: int = 6
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The library ``aug_t`` (13, K) — features as rows 0-11, ``-|f|^2 / 2`` as row 12 —
    sorted into cells of a ``per_axis``^3 grid over its positions: ``pos`` (K, 3) and
    ``rows`` (K, 13) the library's positions and columns in cell order (the positions
    apart: most members are rejected by them, and they stay in cache), ``box`` (C, 7) (the
    box of each non-empty cell's positions, min xyz then max xyz, and the row of its first
    member) and ``order`` int64 (K,) the library index of each row."""
    pos = aug_t[:3].T
    lo, hi = pos.min(axis=0), pos.max(axis=0)
    width = np.maximum(hi - lo, 1e-12) / per_axis
    ijk = np.minimum(((pos - lo) / width).astype(np.int64), per_axis - 1)
    cell = (ijk[:, 0] * per_axis + ijk[:, 1]) * per_axis + ijk[:, 2]
    order = np.argsort(cell, kind="stable")
    ids, starts = np.unique(cell[order], return_index=True)
    bounds = np.append(starts, order.size)
    box = np.empty((ids.size, 7))
    for c in range(ids.size):
        member = pos[order[bounds[c]:bounds[c + 1]]]
        box[c, :3], box[c, 3:6], box[c, 6] = member.min(axis=0), member.max(axis=0), bounds[c]
    return (np.ascontiguousarray(pos[order]), np.ascontiguousarray(aug_t.T[order]),
            np.ascontiguousarray(box),
            order.astype(np.int64))


@kernel(inline=True)
def _box_distance2(box: np.ndarray, c: int, x: float, y: float, z: float) -> float:
    """Squared distance (m^2) from ``(x, y, z)`` to cell ``c``'s box."""
    gx = max(box[c, 0] - x, 0.0, x - box[c, 3])
    gy = max(box[c, 1] - y, 0.0, y - box[c, 4])
    gz = max(box[c, 2] - z, 0.0, z - box[c, 5])
    return gx * gx + gy * gy + gz * gz


@kernel(inline=True)
def _visit(c: int, ft: np.ndarray, ft2: float, pos: np.ndarray, rows: np.ndarray,
           box: np.ndarray,
           order: np.ndarray, k: int, best: np.ndarray, out: np.ndarray) -> None:
    """Score cell ``c``'s members into the ``k`` best (largest score, then lower index)."""
    first = int(box[c, 6])
    last = int(box[c + 1, 6]) if c + 1 < box.shape[0] else order.shape[0]
    for m in range(first, last):
        gx, gy, gz = pos[m, 0] - ft[0], pos[m, 1] - ft[1], pos[m, 2] - ft[2]
        if gx * gx + gy * gy + gz * gz > ft2 - 2.0 * best[k - 1] + BOUND_SLACK:
            continue  # its position alone is farther than the k-th best
        s = rows[m, 12]
        for r in range(12):
            s += ft[r] * rows[m, r]
        insert(s, order[m], k, best, out)


@kernel(inline=True)
def insert(s: float, i: int, k: int, best: np.ndarray, out: np.ndarray) -> None:
    """Score ``s`` of index ``i`` into the ``k`` best ``best`` (k,) / ``out`` (k,), kept in
    order of larger score, then lower index (any order of arrival gives the same list)."""
    if s < best[k - 1] or (s == best[k - 1] and i > out[k - 1]):
        return
    p = k - 1
    while p > 0 and (s > best[p - 1] or (s == best[p - 1] and i < out[p - 1])):
        best[p] = best[p - 1]
        out[p] = out[p - 1]
        p -= 1
    best[p] = s
    out[p] = i


@kernel
def nearest(target: np.ndarray, scale: float, pos: np.ndarray, rows: np.ndarray,
            box: np.ndarray,
            order: np.ndarray, k: int, best: np.ndarray, out: np.ndarray) -> None:
    """Library indices of the ``k`` poses nearest ``target`` (4, 4) into ``out`` (k,),
    nearest first (``best`` (k,): their scores); ``pos``, ``rows``, ``box``, ``order`` from
    :func:`index`, ``scale`` (m) the rotation's weight. Needs ``k <= K``."""
    ft = np.empty(12)
    for i in range(3):
        ft[i] = target[i, 3]
        for j in range(3):
            ft[3 + 3 * i + j] = scale * target[i, j]
    ft2 = 0.0
    for r in range(12):
        ft2 += ft[r] * ft[r]
    for p in range(k):
        best[p] = -np.inf
        out[p] = order.shape[0]  # above every index: loses a tie
    x, y, z = ft[0], ft[1], ft[2]
    n_cells = box.shape[0]
    first = 0
    nearest_d = math.inf
    for c in range(n_cells):
        d = _box_distance2(box, c, x, y, z)
        if d < nearest_d:
            first, nearest_d = c, d
    _visit(first, ft, ft2, pos, rows, box, order, k, best, out)
    for c in range(n_cells):
        # distance^2 >= position distance^2: a cell farther than the k-th best is skipped
        if c == first or _box_distance2(box, c, x, y, z) > ft2 - 2.0 * best[k - 1] + \
                BOUND_SLACK:
            continue
        _visit(c, ft, ft2, pos, rows, box, order, k, best, out)
