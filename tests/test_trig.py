"""The kernels' cos / sin and atan2 (r3kin.kernels.trig) against libm (Python's math)."""

from __future__ import annotations

import math

import numpy as np

from r3kin.kernels import trig
from r3kin.rotation import r3


def _within_one_ulp(got: np.ndarray, ref: np.ndarray) -> bool:
    """Every value within 1 ulp of libm's (correctly rounded on glibc), and 3 in 4 of them
    equal to it (a dropped tail term stays within 1 ulp but rounds the other way often)."""
    return bool(np.all(np.abs(got - ref) <= np.spacing(np.abs(ref)))
                and np.mean(got == ref) >= 0.75)


def test_cos_and_sin_within_one_ulp_of_libm():
    # cos_sin through R3 about e_z (whose entries are cos and sin exactly): uniform angles,
    # huge ones (libm's fallback), multiples of pi/2 and their neighbours (where the
    # reduction cancels), tiny and special values.
    rng = np.random.default_rng(7)
    k = np.pi / 2 * np.arange(-4000, 4001)
    a = np.concatenate([rng.uniform(-12, 12, 100_000), rng.uniform(-2e6, 2e6, 5_000), k,
                        np.nextafter(k, np.inf), np.nextafter(k, -np.inf),
                        [0.0, -0.0, 1e-300, 5e-324, -1e-9, 999_999.9, 1e6, 1e300]])
    m = r3([0.0, 0.0, 1.0], a)
    assert _within_one_ulp(m[:, 0, 0], np.array([math.cos(x) for x in a]))
    assert _within_one_ulp(m[:, 1, 0], np.array([math.sin(x) for x in a]))
    assert all(math.isnan(v) for v in trig.cos_sin(math.nan))
    assert all(math.isnan(v) for v in trig.cos_sin(-math.inf))


def test_atan2_within_one_ulp_of_libm():
    # Every quadrant, each interval of the reduction and its edges, ratios from 1e-20 to
    # 1e20, and the cases left to libm (a zero x, infinities, NaN) with their signed zeros.
    rng = np.random.default_rng(8)
    y = np.concatenate([rng.normal(size=40_000), rng.normal(size=20_000)
                        * 10.0 ** rng.uniform(-20, 20, 20_000)])
    x = np.concatenate([rng.normal(size=40_000), rng.normal(size=20_000)
                        * 10.0 ** rng.uniform(-20, 20, 20_000)])
    edges = np.array([0.4375, 0.6875, 1.1875, 2.4375])
    y = np.concatenate([y, edges, np.nextafter(edges, 0), -edges])
    x = np.concatenate([x, np.ones(8), -np.ones(4)])
    got = np.array([trig.atan2(a, b) for a, b in zip(y, x)])
    assert _within_one_ulp(got, np.array([math.atan2(a, b) for a, b in zip(y, x)]))
    special = [(0.0, 1.0), (-0.0, 1.0), (0.0, -1.0), (-0.0, -1.0), (1.0, 0.0), (-1.0, -0.0),
               (math.inf, 1.0), (1.0, -math.inf), (1e300, 1e-300), (5e-324, 1.0),
               (0.0, 0.0), (-0.0, -0.0)]
    for a, b in special:
        v, ref = trig.atan2(a, b), math.atan2(a, b)
        assert v == ref and math.copysign(1.0, v) == math.copysign(1.0, ref), (a, b)
    assert math.isnan(trig.atan2(math.nan, 1.0)) and math.isnan(trig.atan2(1.0, math.nan))
