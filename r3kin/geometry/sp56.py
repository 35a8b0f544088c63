"""Subproblems 5 and 6 (IK-Geo's), by elimination to one trigonometric quadratic.

* **SP6** — two angles in two scalar equations::

      h1 . R(k1, a1) p1 + h2 . R(k2, a2) p2 = d1
      h3 . R(k3, a1) p3 + h4 . R(k4, a2) p4 = d2

  Each term is ``h.k k.p + cos(a) (h.p - h.k k.p) + sin(a) h.(k x p)``, so with
  ``u_i = (cos a_i, sin a_i)`` the pair is linear, ``M u1 + N u2 = e`` (2x2 blocks). The
  better-conditioned block is inverted (say ``u2 = N^-1 (e - M u1)``) and ``|u2| = 1``
  leaves one trigonometric quadratic in ``a1``,
  ``A0 + A1 cos a + B1 sin a + A2 cos 2a + B2 sin 2a = 0``, a quartic in ``tan(a/2)``:
  up to 4 solutions. Its roots (Aberth iteration) are polished by Newton steps on the
  trigonometric form. No least-squares form: no root, no solution.
* **SP5** — three angles, ``p0 + R(k1, a1) p1 = R(k2, a2) (p2 + R(k3, a3) p3)``. A rotation
  about ``k2`` maps ``v3 = p2 + R(k3, a3) p3`` onto ``v1 = p0 + R(k1, a1) p1`` iff both have
  the same component along ``k2`` and the same length: two equations of SP6's form in
  ``(a1, a3)`` (``k2 . R1 p1 - k2 . R3 p3 = k2 . (p2 - p0)`` and
  ``p0 . R1 p1 - p2 . R3 p3 = (|p2|^2 + |p3|^2 - |p0|^2 - |p1|^2) / 2``), then ``a2`` by SP1:
  up to 4 solutions.

Both write their solutions into caller-provided arrays (length >= 4) and return how many.
"""

from __future__ import annotations

import math

from ..kernels._jit import njit
from ..kernels.trig import cos_sin
from ._vec import add, cross, dot, rotv
from .subproblems import sp1_one


@njit(cache=True)
def _terms(h, k, p):
    """``h . R(k, a) p = c0 + cc cos a + cs sin a``: ``(c0, cc, cs)``."""
    c0 = dot(h, k) * dot(k, p)
    return c0, dot(h, p) - c0, dot(h, cross(k, p))


@njit(cache=True)
def _trig(a0, a1, b1, a2, b2, t):
    return (a0 + a1 * math.cos(t) + b1 * math.sin(t) + a2 * math.cos(2.0 * t)
            + b2 * math.sin(2.0 * t))


@njit(cache=True)
def _dtrig(a1, b1, a2, b2, t):
    return (-a1 * math.sin(t) + b1 * math.cos(t) - 2.0 * a2 * math.sin(2.0 * t)
            + 2.0 * b2 * math.cos(2.0 * t))


@njit(cache=True)
def trig_quadratic_roots(a0, a1, b1, a2, b2, out):
    """Real roots ``a`` (rad, in (-pi, pi]) of
    ``a0 + a1 cos a + b1 sin a + a2 cos 2a + b2 sin 2a = 0`` written to ``out`` (>= 4);
    returns their number (0 when the form is constant)."""
    scale_ = abs(a0) + abs(a1) + abs(b1) + abs(a2) + abs(b2)
    if abs(a1) + abs(b1) + abs(a2) + abs(b2) <= 1e-14 * (scale_ + 1e-300):
        return 0
    # Shift the variable so that the quartic's leading coefficient f(pi + s) is not small.
    best = -1.0
    s = 0.0
    for i in range(6):
        si = 0.5 * i
        v = abs(_trig(a0, a1, b1, a2, b2, math.pi + si))
        if v > best:
            best = v
            s = si
    (cs, ss), (c2, s2) = cos_sin(s), cos_sin(2.0 * s)
    x1, y1 = a1 * cs + b1 * ss, b1 * cs - a1 * ss
    x2, y2 = a2 * c2 + b2 * s2, b2 * c2 - a2 * s2
    # f(t) (1 + t^2)^2 with t = tan(phi / 2), phi = a - s: coefficients t^4 .. t^0.
    c4 = a0 - x1 + x2
    c3 = 2.0 * y1 - 4.0 * y2
    c2_ = 2.0 * a0 - 6.0 * x2
    c1 = 2.0 * y1 + 4.0 * y2
    c0 = a0 + x1 + x2
    n = 0
    r = _quartic(c4, c3, c2_, c1, c0)
    for i in range(4):
        z = r[i]
        if abs(z.imag) > 1e-5 * (1.0 + abs(z.real)):
            continue
        t = 2.0 * math.atan(z.real) + s
        for _ in range(4):  # Newton on the trigonometric form
            d = _dtrig(a1, b1, a2, b2, t)
            if abs(d) <= 1e-300:
                break
            t -= _trig(a0, a1, b1, a2, b2, t) / d
        if abs(_trig(a0, a1, b1, a2, b2, t)) > 1e-9 * scale_:
            continue
        t = math.atan2(math.sin(t), math.cos(t))
        dup = False
        for j in range(n):
            dt = t - out[j]
            if abs(math.atan2(math.sin(dt), math.cos(dt))) <= 1e-9:
                dup = True
        if not dup:
            out[n] = t
            n += 1
    return n


@njit(cache=True)
def _quartic(c4, c3, c2, c1, c0):
    """The 4 complex roots of ``c4 t^4 + ... + c0`` (``c4 != 0``), Aberth-Ehrlich."""
    b3, b2, b1, b0 = c3 / c4, c2 / c4, c1 / c4, c0 / c4
    rad = 1.0 + max(max(abs(b3), abs(b2)), max(abs(b1), abs(b0)))
    z = [complex(rad * math.cos(0.4 + 1.5707963267948966 * i),
                 rad * math.sin(0.4 + 1.5707963267948966 * i)) for i in range(4)]
    for _ in range(80):
        big = 0.0
        for i in range(4):
            x = z[i]
            p = (((x + b3) * x + b2) * x + b1) * x + b0
            dp = ((4.0 * x + 3.0 * b3) * x + 2.0 * b2) * x + b1
            if p == 0:
                continue
            ratio = p / dp if dp != 0 else complex(1e-3, 1e-3)
            acc = 0j
            for j in range(4):
                if j != i:
                    acc += 1.0 / (x - z[j])
            w = ratio / (1.0 - ratio * acc)
            z[i] = x - w
            big = max(big, abs(w) / (1.0 + abs(x)))
        if big < 1e-15:
            break
    return z


@njit(cache=True)
def sp6_one(h1, k1, p1, h2, k2, p2, h3, k3, p3, h4, k4, p4, d1, d2,
            out1, out2):
    """SP6: solutions ``(out1[i], out2[i])`` (rad) for ``i < n``; returns ``n`` (0-4)."""
    e01, m00, m01 = _terms(h1, k1, p1)
    e02, n00, n01 = _terms(h2, k2, p2)
    e03, m10, m11 = _terms(h3, k3, p3)
    e04, n10, n11 = _terms(h4, k4, p4)
    e0 = d1 - e01 - e02
    e1 = d2 - e03 - e04
    f00, f01, f10, f11 = m00, m01, m10, m11  # a1's terms, equation 1 then 2
    g00, g01, g10, g11 = n00, n01, n10, n11  # a2's
    dm = m00 * m11 - m01 * m10
    dn = n00 * n11 - n01 * n10
    swap = abs(dm) > abs(dn)
    if swap:  # free variable a2: u1 = M^-1 (e - N u2)
        m00, m01, m10, m11, n00, n01, n10, n11 = n00, n01, n10, n11, m00, m01, m10, m11
        dm, dn = dn, dm
    if abs(dn) <= 1e-14 * (abs(n00) + abs(n01) + abs(n10) + abs(n11)) ** 2 + 1e-300:
        return 0
    # other = g - Q u with g = N^-1 e, Q = N^-1 M.
    i00, i01, i10, i11 = n11 / dn, -n01 / dn, -n10 / dn, n00 / dn
    g0, g1 = i00 * e0 + i01 * e1, i10 * e0 + i11 * e1
    q00, q01 = i00 * m00 + i01 * m10, i00 * m01 + i01 * m11
    q10, q11 = i10 * m00 + i11 * m10, i10 * m01 + i11 * m11
    s00 = q00 * q00 + q10 * q10
    s01 = q00 * q01 + q10 * q11
    s11 = q01 * q01 + q11 * q11
    w0, w1 = q00 * g0 + q10 * g1, q01 * g0 + q11 * g1
    free = out2 if swap else out1
    n = trig_quadratic_roots(g0 * g0 + g1 * g1 - 1.0 + 0.5 * (s00 + s11), -2.0 * w0,
                             -2.0 * w1, 0.5 * (s00 - s11), s01, free)
    other = out1 if swap else out2
    for i in range(n):
        c, s = cos_sin(free[i])
        other[i] = math.atan2(g1 - q10 * c - q11 * s, g0 - q00 * c - q01 * s)
        out1[i], out2[i] = _newton2(f00, f01, f10, f11, g00, g01, g10, g11, e0, e1,
                                    out1[i], out2[i])
    return n


@njit(cache=True)
def _newton2(f00, f01, f10, f11, g00, g01, g10, g11, e0, e1, a, b):
    """Newton steps on both equations ``F u(a) + G u(b) = e`` at once (the root of the
    eliminated form leaves the other angle's ``|u| = 1`` only approximately)."""
    for _ in range(3):
        (ca, sa), (cb, sb) = cos_sin(a), cos_sin(b)
        r0 = f00 * ca + f01 * sa + g00 * cb + g01 * sb - e0
        r1 = f10 * ca + f11 * sa + g10 * cb + g11 * sb - e1
        j00, j01 = -f00 * sa + f01 * ca, -g00 * sb + g01 * cb
        j10, j11 = -f10 * sa + f11 * ca, -g10 * sb + g11 * cb
        det = j00 * j11 - j01 * j10
        if abs(det) <= 1e-300:
            break
        a -= (j11 * r0 - j01 * r1) / det
        b -= (j00 * r1 - j10 * r0) / det
    return math.atan2(math.sin(a), math.cos(a)), math.atan2(math.sin(b), math.cos(b))


@njit(cache=True)
def sp5_one(p0, p1, p2, p3, k1, k2, k3, out1, out2, out3):
    """SP5: solutions ``(out1[i], out2[i], out3[i])`` (rad) for ``i < n``; returns ``n``."""
    nk2 = (-k2[0], -k2[1], -k2[2])
    np2 = (-p2[0], -p2[1], -p2[2])
    d1 = dot(k2, p2) - dot(k2, p0)
    d2 = 0.5 * (dot(p2, p2) + dot(p3, p3) - dot(p0, p0) - dot(p1, p1))
    n = sp6_one(k2, k1, p1, nk2, k3, p3, p0, k1, p1, np2, k3, p3, d1, d2, out1, out3)
    for i in range(n):
        v1 = add(p0, rotv(k1, out1[i], p1))
        v3 = add(p2, rotv(k3, out3[i], p3))
        out2[i], _ = sp1_one(k2, v3, v1)
    return n
