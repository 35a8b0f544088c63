"""R3 (Rodrigues) and its inverse, the rotation log — the package's only implementation.

Scalar helpers on 3x3 matrices held as 9-tuples (row-major), so that numba keeps them in
registers; :func:`r3_batch` and :func:`log_batch` are the array forms for Python callers.
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel
from .trig import atan2, cos_sin

Mat = tuple[float, float, float, float, float, float, float, float, float]


@kernel(inline=True)
def r3(x: float, y: float, z: float, c: float, s: float) -> Mat:
    """``R3(u, a) = cos a I + sin a [u]x + (1 - cos a) u u^T`` for the unit axis
    ``(x, y, z)``, given ``c = cos a``, ``s = sin a`` (the paper's matrix, element by
    element)."""
    v = 1.0 - c
    return (x * x * v + c, x * y * v - z * s, x * z * v + y * s,
            y * x * v + z * s, y * y * v + c, y * z * v - x * s,
            z * x * v - y * s, z * y * v + x * s, z * z * v + c)


@kernel(inline=True)
def mul(a: Mat, b: Mat) -> Mat:
    """The product ``a b`` of two 3x3 matrices (9-tuples, row-major)."""
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
            a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
            a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
            a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
            a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


@kernel(inline=True)
def turn(r: Mat, x: float, y: float, z: float, c: float, s: float) -> Mat:
    """``r R3(u, a)`` (:func:`mul` of ``r`` and :func:`r3`) for the unit axis ``u = (x, y,
    z)``, given ``c = cos a``, ``s = sin a``. A coordinate axis ``u = +-e_i`` (most NVO
    rows) takes the same products with R3's zeros and ones left out: 13 multiplications
    instead of 27 plus R3's 24, the exact diagonal 1 instead of ``(1 - c) + c``."""
    if y == 0.0 and z == 0.0:  # +-e_x: R3 = [[1, 0, 0], [0, c, -s'], [0, s', c]]
        s = x * s
        return (r[0], r[1] * c + r[2] * s, r[2] * c - r[1] * s,
                r[3], r[4] * c + r[5] * s, r[5] * c - r[4] * s,
                r[6], r[7] * c + r[8] * s, r[8] * c - r[7] * s)
    if x == 0.0 and z == 0.0:  # +-e_y: R3 = [[c, 0, s'], [0, 1, 0], [-s', 0, c]]
        s = y * s
        return (r[0] * c - r[2] * s, r[1], r[0] * s + r[2] * c,
                r[3] * c - r[5] * s, r[4], r[3] * s + r[5] * c,
                r[6] * c - r[8] * s, r[7], r[6] * s + r[8] * c)
    if x == 0.0 and y == 0.0:  # +-e_z: R3 = [[c, -s', 0], [s', c, 0], [0, 0, 1]]
        s = z * s
        return (r[0] * c + r[1] * s, r[1] * c - r[0] * s, r[2],
                r[3] * c + r[4] * s, r[4] * c - r[3] * s, r[5],
                r[6] * c + r[7] * s, r[7] * c - r[6] * s, r[8])
    return mul(r, r3(x, y, z, c, s))


@kernel
def log(m: Mat) -> tuple[float, float, float, float]:
    """Rotation vector (axis * angle, rad) and angle in [0, pi] of the rotation ``m``.

    ``atan2(|vee(m - m^T)| / 2, (tr m - 1) / 2)`` keeps full precision near 0 (below
    1e-4 rad asin's series of the first, equal to rounding), where the quotient
    angle / (2 sin angle) takes its series; near pi the axis comes from the symmetric part
    (the skew part vanishes there).
    """
    vx = m[7] - m[5]
    vy = m[2] - m[6]
    vz = m[3] - m[1]
    s2 = math.sqrt(vx * vx + vy * vy + vz * vz)  # 2 sin(angle)
    c = 0.5 * (m[0] + m[4] + m[8] - 1.0)
    if c > 0.0 and s2 < 2e-4:
        # asin's series: sin a = h < 1e-4 gives a = h + h^3 / 6 within 3 h^5 / 40 < 1e-20
        # of it (the pose errors' usual case, without atan2's ~30 ns)
        h = 0.5 * s2
        ang = h + h * h * h / 6.0
    else:
        ang = atan2(0.5 * s2, c)
    if c < 0.0 and s2 < 1e-5:
        # 0.5 (m + m^T + I) ~ a a^T (1 - cos) / 2 + ...: its largest diagonal column is a.
        d0, d1, d2 = m[0] + 1.0, m[4] + 1.0, m[8] + 1.0
        if d0 >= d1 and d0 >= d2:
            ax, ay, az = d0, 0.5 * (m[3] + m[1]), 0.5 * (m[6] + m[2])
        elif d1 >= d2:
            ax, ay, az = 0.5 * (m[1] + m[3]), d1, 0.5 * (m[7] + m[5])
        else:
            ax, ay, az = 0.5 * (m[2] + m[6]), 0.5 * (m[5] + m[7]), d2
        n = math.sqrt(ax * ax + ay * ay + az * az)
        ax, ay, az = ax / n, ay / n, az / n
        if ax * vx + ay * vy + az * vz < 0.0:
            ax, ay, az = -ax, -ay, -az
        return ax * ang, ay * ang, az * ang, ang
    fac = ang / s2 if s2 > 1e-8 else 0.5 + ang * ang / 12.0
    return vx * fac, vy * fac, vz * fac, ang


@kernel
def _r3_batch(u: np.ndarray, a: np.ndarray, out: np.ndarray) -> None:
    for i in range(a.shape[0]):
        c, sn = cos_sin(a[i])
        m = r3(u[i, 0], u[i, 1], u[i, 2], c, sn)
        for k in range(9):
            out[i, k // 3, k % 3] = m[k]


@kernel
def _log_batch(r: np.ndarray, w: np.ndarray, ang: np.ndarray) -> None:
    for i in range(r.shape[0]):
        m = (r[i, 0, 0], r[i, 0, 1], r[i, 0, 2], r[i, 1, 0], r[i, 1, 1], r[i, 1, 2],
             r[i, 2, 0], r[i, 2, 1], r[i, 2, 2])
        w[i, 0], w[i, 1], w[i, 2], ang[i] = log(m)
