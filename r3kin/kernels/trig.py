"""cos / sin of one angle and atan2 for the kernels, quicker than libm's.

libm's ``sin``, ``cos`` and ``atan2`` are calls of ~25 ns each; a closed-form batch makes
~70 cos/sin pairs and ~27 atan2 per target and an FK pass one pair per rotary row. These
are fdlibm's algorithms, within 1 ulp of libm's results (tests/test_trig.py),
branch-free where the branch would depend on the angle, and libm's own functions for
arguments outside their range (huge, infinite, NaN, both zero).
"""

from __future__ import annotations

import math

import numpy as np

from ._jit import kernel

# fdlibm's methods and minimax coefficients (e_rem_pio2.c, k_sin.c, k_cos.c, s_atan.c,
# e_atan2.c of FreeBSD's msun). Their notice: "Copyright (C) 1993 by Sun Microsystems,
# Inc. All rights reserved. Developed at SunPro, a Sun Microsystems, Inc. business.
# Permission to use, copy, modify, and distribute this software is freely granted,
# provided that this notice is preserved."
_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e+00  # the first 33 bits of pi / 2
_PIO2_2 = 6.07710050630396597660e-11  # the next 33 bits
_PIO2_3 = 2.02226624871116645580e-21  # the next 33 bits
_PIO2_3T = 8.47842766036889956997e-32  # pi / 2 - _PIO2_1 - _PIO2_2 - _PIO2_3
_S1, _S2, _S3, _S4, _S5, _S6 = (
    -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04,
    2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10)
_C1, _C2, _C3, _C4, _C5, _C6 = (
    4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
    -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11)


@kernel
def cos_sin(x: float) -> tuple[float, float]:
    """``(cos x, sin x)`` within 1 ulp of libm's, in ~60 % of its time: ``x`` reduced to
    ``y0 + y1`` in [-pi/4, pi/4] by three 33-bit parts of pi/2 (exact to ~150 bits for
    |x| < 1e6, x near a multiple of pi/2 included), then fdlibm's polynomials (one
    reduction for both). |x| >= 1e6, inf and NaN: libm's."""
    if not abs(x) < 1e6:
        return math.cos(x), math.sin(x)
    fn = np.rint(x * _INV_PIO2)
    t = x - fn * _PIO2_1  # exact: a product of <= 53 bits, then Sterbenz
    r = t - fn * _PIO2_2
    w = fn * _PIO2_3
    t, r = r, r - w
    w = fn * _PIO2_3T - ((t - r) - w)
    y0 = r - w
    y1 = (r - y0) - w
    z = y0 * y0
    v = z * y0
    ps = _S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))
    s = y0 - ((z * (0.5 * y1 - v * ps) - y1) - v * _S1)
    pc = z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    hz = 0.5 * z
    wc = 1.0 - hz
    c = wc + (((1.0 - wc) - hz) + (z * pc - y0 * y1))
    # quadrant k = fn mod 4: (c, s), (-s, c), (-c, -s), (s, -c) — selects and exact sign
    # factors, no branch (a branch on k mispredicts on random angles)
    k = int(fn)
    odd = (k & 1) == 1
    cb = s if odd else c
    sb = c if odd else s
    return cb * (1.0 - float((k + 1) & 2)), sb * (1.0 - float(k & 2))


#: atan's argument reduction per interval of ``t = |y / x|`` (edges 7/16, 11/16, 19/16,
#: 39/16): ``atan t = hi + atan((a t - b) / (c + d t))``, ``lo`` the tail of ``hi``.
#: Columns a, b, c, d, hi, lo.
_ATAN_STEPS = np.array([
    [1.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    [2.0, 1.0, 2.0, 1.0, 4.63647609000806093515e-01, 2.26987774529616870924e-17],
    [1.0, 1.0, 1.0, 1.0, 7.85398163397448278999e-01, 3.06161699786838301793e-17],
    [1.0, 1.5, 1.0, 1.5, 9.82793723247329054082e-01, 1.39033110312309984516e-17],
    [0.0, 1.0, 0.0, 1.0, 1.57079632679489655800e+00, 6.12323399573676603587e-17]])
_AT = (3.33333333333329318027e-01, -1.99999999998764832476e-01, 1.42857142725034663711e-01,
       -1.11111104054623557880e-01, 9.09088713343650656196e-02, -7.69187620504482999495e-02,
       6.66107313738753120669e-02, -5.83357013379057348645e-02, 4.97687799461593236017e-02,
       -3.65315727442169155270e-02, 1.62858201153657823623e-02)
_PI = 3.1415926535897931160e+00
_PI_LO = 1.2246467991473531772e-16  # pi - _PI


@kernel
def atan2(y: float, x: float) -> float:
    """``atan2(y, x)`` (rad) within 1 ulp of libm's: ``atan |y / x|`` by fdlibm's reduction
    (the interval picked by index, not by branch) and polynomial, then the quadrant. x = 0,
    an overflowing quotient, inf and NaN: libm's."""
    ax = abs(x)
    t = abs(y) / ax
    if not (t < math.inf and ax < math.inf):
        return math.atan2(y, x)
    k = (t >= 0.4375) + (t >= 0.6875) + (t >= 1.1875) + (t >= 2.4375)
    st = _ATAN_STEPS
    xr = (st[k, 0] * t - st[k, 1]) / (st[k, 2] + st[k, 3] * t)
    z = xr * xr
    w = z * z
    s1 = z * (_AT[0] + w * (_AT[2] + w * (_AT[4] + w * (_AT[6] + w * (_AT[8] + w * _AT[10])))))
    s2 = w * (_AT[1] + w * (_AT[3] + w * (_AT[5] + w * (_AT[7] + w * _AT[9]))))
    a = st[k, 4] - ((xr * (s1 + s2) - st[k, 5]) - xr)
    return math.copysign(_PI - (a - _PI_LO) if x < 0.0 else a, y)
