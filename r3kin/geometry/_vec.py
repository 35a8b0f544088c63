"""3-vectors and 3x3 matrices as tuples of floats inside compiled kernels.

Tuples live in registers (no allocation), so a kernel that composes many small steps per
target costs only its arithmetic. ``V3`` is ``(x, y, z)``; ``M3`` is three row tuples.
Rotations are right-handed: ``rot(k, a)`` turns by ``a`` (rad) about the unit axis ``k``.
"""

from __future__ import annotations

import math

from ..kernels._jit import njit
from ..kernels.rotation import r3
from ..kernels.trig import cos_sin


@njit(cache=True)
def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True)
def scale(s, a):
    return (s * a[0], s * a[1], s * a[2])


@njit(cache=True)
def sgn(x):
    """The sign of the float ``x``: 1.0, -1.0 or 0.0."""
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@njit(cache=True)
def norm(a):
    return math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])


@njit(cache=True)
def rot(k, a):
    """The rotation matrix ``R(k, a)`` (rows): the package's one Rodrigues formula,
    :func:`r3kin.kernels.rotation.r3`, as three row tuples."""
    c, s = cos_sin(a)
    m = r3(k[0], k[1], k[2], c, s)
    return ((m[0], m[1], m[2]), (m[3], m[4], m[5]), (m[6], m[7], m[8]))


@njit(cache=True)
def rotv(k, a, p):
    """``R(k, a) p``."""
    return mv(rot(k, a), p)


@njit(cache=True)
def mv(m, v):
    """``m v``."""
    return (dot(m[0], v), dot(m[1], v), dot(m[2], v))


@njit(cache=True)
def mtv(m, v):
    """``m^T v``."""
    return (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])


@njit(cache=True)
def col(m, j):
    return (m[0][j], m[1][j], m[2][j])


@njit(cache=True)
def mm(a, b):
    """``a b``."""
    c0, c1, c2 = col(b, 0), col(b, 1), col(b, 2)
    return ((dot(a[0], c0), dot(a[0], c1), dot(a[0], c2)),
            (dot(a[1], c0), dot(a[1], c1), dot(a[1], c2)),
            (dot(a[2], c0), dot(a[2], c1), dot(a[2], c2)))


@njit(cache=True)
def transpose(m):
    """``m^T``."""
    return col(m, 0), col(m, 1), col(m, 2)


@njit(cache=True)
def mmt(a, b):
    """``a b^T``."""
    return ((dot(a[0], b[0]), dot(a[0], b[1]), dot(a[0], b[2])),
            (dot(a[1], b[0]), dot(a[1], b[1]), dot(a[1], b[2])),
            (dot(a[2], b[0]), dot(a[2], b[1]), dot(a[2], b[2])))


@njit(cache=True)
def mtm(a, b):
    """``a^T b``."""
    a0, a1, a2 = col(a, 0), col(a, 1), col(a, 2)
    c0, c1, c2 = col(b, 0), col(b, 1), col(b, 2)
    return ((dot(a0, c0), dot(a0, c1), dot(a0, c2)),
            (dot(a1, c0), dot(a1, c1), dot(a1, c2)),
            (dot(a2, c0), dot(a2, c1), dot(a2, c2)))


@njit(cache=True)
def v3(a, i):
    """Row ``i`` of a (n, 3) array as a V3."""
    return (a[i, 0], a[i, 1], a[i, 2])


@njit(cache=True)
def m3(a, i):
    """The 3x3 block of the (n, >=3, >=3) array ``a[i]`` as an M3."""
    return ((a[i, 0, 0], a[i, 0, 1], a[i, 0, 2]), (a[i, 1, 0], a[i, 1, 1], a[i, 1, 2]),
            (a[i, 2, 0], a[i, 2, 1], a[i, 2, 2]))
