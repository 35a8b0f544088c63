"""Starts of the numeric IK: the seed library's nearest poses (a grid search) and the
counter-based random numbers of the restarts — compiled.

The seed library is one flat array ``lib`` (built by :mod:`r3kin.ik.seed_library`), its
``K`` configurations sorted by the grid cell of their TCP position::

    lib[0:16]   header: K, dof, scale, cell (m), nx, ny, nz, origin (3, m), h1, h16
                (first half-widths, m, of the search box for 1 and for more neighbours),
                number of cells
    starts      (cells + 1,) first library index of each cell (x fastest, then y, z)
    feat        (K, FEAT) pose features f = [p, scale * R] (12), -|f|^2 / 2, padding
    q           (K, dof) the configurations

The pose distance ``|f - f_t|^2 = |f_t|^2 - 2 score`` with ``score = f_t . f - |f|^2 / 2``
(larger is nearer). The search scores the library points in a box of cells around the
target's position and grows the box until the k-th best distance is within the box's
distance to the target: only points whose *position* alone is farther can be left out, so
the answer is the full scan's (same scores, same order; ties: the lower index first).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel

HEADER = 16
#: Values per library pose in ``feat`` (13, padded to two cache lines).
FEAT = 16


# -- counter-based random numbers -------------------------------------------------------


@kernel
def splitmix(z: np.uint64) -> np.uint64:
    """SplitMix64 finaliser (a bijective hash, wraps modulo 2^64)."""
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@kernel
def uniforms(seed: np.uint64, key: np.uint64, attempt: np.uint64, out: np.ndarray) -> None:
    """Uniforms in [0, 1) into ``out`` (n,), a function of ``(seed, key, attempt, column)``
    only: the same values for a target alone or in any batch."""
    z = splitmix(seed) ^ key
    z = splitmix(splitmix(z) ^ attempt)
    for c in range(out.shape[0]):
        bits = splitmix(z + np.uint64(c))
        out[c] = np.float64(bits >> np.uint64(11)) * 2.0 ** -53


@kernel
def uniforms_batch(seed: np.uint64, key: np.ndarray, attempt: np.ndarray,
                   out: np.ndarray) -> None:
    """:func:`uniforms` per row: ``key``, ``attempt`` (R,) uint64, ``out`` (R, n)."""
    for r in range(key.shape[0]):
        uniforms(seed, key[r], attempt[r], out[r])


@kernel
def target_key(targets: np.ndarray, t: int) -> np.uint64:
    """The restart generator's key of ``targets[t]`` (N, 4, 4): a hash of its 16 values'
    bits (its answer does not depend on the batch it is in)."""
    bits = targets[t].reshape(16).view(np.uint64)
    z = np.uint64(0x6A09E667F3BCC909)
    for i in range(16):
        z = splitmix(z ^ bits[i])
    return z


# -- the seed library ---------------------------------------------------------------------


@kernel(inline=True)
def _insert(s: float, i: int, k: int, best: np.ndarray, idx: np.ndarray) -> None:
    """Put score ``s`` of point ``i`` into the top-``k`` list ordered by score descending,
    then index ascending (the order of a full scan that keeps the first of equal
    scores)."""
    p = k - 1
    while p > 0 and (s > best[p - 1] or (s == best[p - 1] and i < idx[p - 1])):
        best[p] = best[p - 1]
        idx[p] = idx[p - 1]
        p -= 1
    best[p] = s
    idx[p] = i


@kernel(inline=True)
def _gap(p: float, o: float, cell: float, i: int) -> float:
    """Distance along one axis from ``p`` to cell ``i`` (0 inside it)."""
    lo = o + i * cell
    return lo - p if p < lo else (p - lo - cell if p > lo + cell else 0.0)


@kernel(inline=True)
def _cell(v: float, o: float, cell: float, dim: int) -> int:
    """The grid cell of coordinate ``v`` along one axis, clamped to the grid."""
    return math.floor(min(max((v - o) / cell, 0.0), dim - 1.0))


@kernel(inline=True)
def _offset(a: int) -> int:
    """0, 1, -1, 2, -2, ...: rows are visited outwards from the target's."""
    return (a + 1) // 2 if a % 2 == 1 else -(a // 2)


@kernel
def nearest(lib: np.ndarray, target: np.ndarray, k: int, idx: np.ndarray,
            best: np.ndarray) -> None:
    """Indices ``idx[:k]`` of the ``k`` library poses nearest ``target`` (4, 4), nearest
    first (-1 where the library has fewer); ``best`` (>= k,) scratch.

    Exact: rows of cells (along x) are visited outwards from the target's cell, each cut
    to the cells whose position distance is within the search radius — the distance of the
    k-th best so far, or a first guess ``h`` (header) while fewer than k are known; when
    the guess was too small the search repeats with it doubled.
    """
    scale, cell = lib[2], lib[3]
    nx, ny, nz = int(lib[4]), int(lib[5]), int(lib[6])
    ox, oy, oz = lib[7], lib[8], lib[9]
    guess = lib[10] if k == 1 else lib[11]
    s0 = HEADER
    f0 = s0 + nx * ny * nz + 1
    px, py, pz = target[0, 3], target[1, 3], target[2, 3]
    r0, r1, r2 = scale * target[0, 0], scale * target[0, 1], scale * target[0, 2]
    r3, r4, r5 = scale * target[1, 0], scale * target[1, 1], scale * target[1, 2]
    r6, r7, r8 = scale * target[2, 0], scale * target[2, 1], scale * target[2, 2]
    f2 = (px * px + py * py + pz * pz + r0 * r0 + r1 * r1 + r2 * r2 + r3 * r3 + r4 * r4
          + r5 * r5 + r6 * r6 + r7 * r7 + r8 * r8)
    cy, cz = _cell(py, oy, cell, ny), _cell(pz, oz, cell, nz)
    # the farthest corner of the grid: a radius beyond it has scanned everything
    far2 = (max(abs(px - ox), abs(ox + nx * cell - px)) ** 2
            + max(abs(py - oy), abs(oy + ny * cell - py)) ** 2
            + max(abs(pz - oz), abs(oz + nz * cell - pz)) ** 2)
    feat = lib[f0:f0 + FEAT * int(lib[0])].reshape((int(lib[0]), FEAT))
    while True:
        for j in range(k):
            best[j] = -math.inf
            idx[j] = -1
        rad2 = guess * guess
        # cells farther than guess from the target's cell along an axis are out of reach
        span = 2 * min(int(guess / cell) + 2, max(nx, ny, nz)) + 1
        for az in range(span):
            iz = cz + _offset(az)
            if iz < 0 or iz >= nz:
                continue
            gz = _gap(pz, oz, cell, iz)
            if gz * gz > rad2:
                continue
            for ay in range(span):
                iy = cy + _offset(ay)
                if iy < 0 or iy >= ny:
                    continue
                gy = _gap(py, oy, cell, iy)
                rem = rad2 - gz * gz - gy * gy
                if rem < 0.0:
                    continue
                w = math.sqrt(rem)
                row = s0 + (iz * ny + iy) * nx
                x0 = _cell(px - w, ox, cell, nx)
                x1 = _cell(px + w, ox, cell, nx)
                # (unsigned: no negative-index wrap on the loads)
                for ui in range(np.uint64(lib[row + x0]), np.uint64(lib[row + x1 + 1])):
                    i = np.int64(ui)
                    f = feat[ui]
                    # (four independent partial sums: the additions overlap)
                    s = ((f[12] + px * f[0] + py * f[1] + pz * f[2])
                         + (r0 * f[3] + r1 * f[4] + r2 * f[5])
                         + (r3 * f[6] + r4 * f[7] + r5 * f[8])
                         + (r6 * f[9] + r7 * f[10] + r8 * f[11]))
                    if s > best[k - 1] or (s == best[k - 1] and i < idx[k - 1]):
                        _insert(s, i, k, best, idx)
                        if idx[k - 1] >= 0:
                            rad2 = min(rad2, f2 - 2.0 * best[k - 1])
        if idx[k - 1] >= 0 and f2 - 2.0 * best[k - 1] <= guess * guess:
            return
        if guess * guess >= far2:  # the whole library was scanned
            return
        guess = 2.0 * guess


@kernel
def nearest_batch(lib: np.ndarray, targets: np.ndarray, k: int, out: np.ndarray) -> None:
    """:func:`nearest` for each of ``targets`` (N, 4, 4) into ``out`` (N, k) int64."""
    best = np.empty(k)
    for t in range(targets.shape[0]):
        nearest(lib, targets[t], k, out[t], best)


@kernel
def spread(lib: np.ndarray, idx: np.ndarray, n: int, free: np.ndarray, d: np.ndarray
           ) -> None:
    """Reorder the library poses ``idx[1:n]`` (nearest first, as :func:`nearest` leaves
    them) for the restarts after a failed first start ``idx[0]``: greedily, each next one
    is the pose farthest in joint space (the free joints ``free``, squared distance) from
    all before it — a second start in the same basin as the first tends to fail alike.
    Ties keep the nearer pose first. ``d`` (>= n,) scratch."""
    for j in range(1, n):
        d[j] = math.inf
    for j in range(1, n):
        far, at = -1.0, j
        for c in range(j, n):
            s = 0.0
            for f in free:
                v = lib_value(lib, idx[c], f) - lib_value(lib, idx[j - 1], f)
                s += v * v
            d[c] = min(d[c], s)
            if d[c] > far:
                far, at = d[c], c
        pick, dp = idx[at], d[at]  # moved to j, the ones between shifted (order kept)
        for c in range(at, j, -1):
            idx[c] = idx[c - 1]
            d[c] = d[c - 1]
        idx[j], d[j] = pick, dp


@kernel
def lib_value(lib: np.ndarray, i: int, j: int) -> float:
    """Joint ``j`` of library configuration ``i``."""
    n_lib, dof = int(lib[0]), int(lib[1])
    cells = int(lib[4]) * int(lib[5]) * int(lib[6])
    return lib[HEADER + cells + 1 + FEAT * n_lib + i * dof + j]
