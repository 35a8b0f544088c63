"""The subproblems against random instances built from their answer (hypothesis seeds).

Every instance is constructed from random axes and angles first; the recovered set must
contain the generating angles (modulo 2 pi) and every returned solution must satisfy the
equation, checked with scipy's rotation (an independent Rodrigues)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from r3kin import geometry as g

seeds = st.integers(0, 2**32 - 1)
B = 40  # instances per example


def _unit(rng: np.random.Generator, n: int = B) -> np.ndarray:
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _rot(k: np.ndarray, a: np.ndarray) -> np.ndarray:
    return Rotation.from_rotvec(k * np.asarray(a)[..., None]).as_matrix()


def _ap(k: np.ndarray, a: np.ndarray, p: np.ndarray) -> np.ndarray:
    return np.einsum("nij,nj->ni", _rot(k, a), p)


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * a)))


@given(seeds)
def test_sp1_exact_and_least_squares(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k, p, a = _unit(rng), rng.normal(size=(B, 3)), rng.uniform(-np.pi, np.pi, B)
    q = _ap(k, a, p)
    got, exact = g.sp1(k, p, q)
    assert exact.all() and _wrap(got - a).max() < 1e-12
    # Off the circle: the angle minimises |R p - q| (against a fine grid) and is flagged.
    q2 = q + 0.3 * rng.normal(size=(B, 3))
    got, exact = g.sp1(k, p, q2)
    assert not exact.any()
    grid = np.linspace(-np.pi, np.pi, 721)
    best = np.array([np.linalg.norm(_ap(np.repeat(k[i:i + 1], 721, 0), grid,
                                        np.repeat(p[i:i + 1], 721, 0)) - q2[i], axis=1).min()
                     for i in range(B)])
    assert np.all(np.linalg.norm(_ap(k, got, p) - q2, axis=1) <= best + 1e-12)


@given(seeds, st.floats(1e-4, 1e-1))
def test_sp1_near_its_axis_is_as_accurate_as_the_data(seed: int, off: float) -> None:
    # p and q within `off` of k's line: the angle is fixed only to ~eps |p| / |p_perp| by
    # the data's rounding; SP1 must not lose more (p . q - (k.p)(k.q) cancels: 1 / off
    # times more, caught here)
    rng = np.random.default_rng(seed)
    k = _unit(rng)
    p = k * rng.uniform(0.5, 2.0, (B, 1)) + off * rng.normal(size=(B, 3))
    a = rng.uniform(-np.pi, np.pi, B)
    got, exact = g.sp1(k, p, _ap(k, a, p))
    perp = np.linalg.norm(p - np.sum(k * p, axis=1, keepdims=True) * k, axis=1)
    bound = 8 * np.finfo(float).eps * np.linalg.norm(p, axis=1) / perp
    assert exact.all() and np.all(_wrap(got - a) <= bound)


@given(seeds)
def test_sp4_and_sp3_contain_the_generator_and_every_root_solves(seed: int) -> None:
    rng = np.random.default_rng(seed)
    h, k, p, a = _unit(rng), _unit(rng), rng.normal(size=(B, 3)), rng.uniform(-3, 3, B)
    d = np.sum(h * _ap(k, a, p), axis=1)
    got, exact = g.sp4(h, k, p, d)
    assert exact.all()
    assert np.min(_wrap(got - a[:, None]), axis=1).max() < 1e-9
    for j in range(2):
        assert np.abs(np.sum(h * _ap(k, got[:, j], p), axis=1) - d).max() < 1e-12
    q = rng.normal(size=(B, 3))
    dist = np.linalg.norm(_ap(k, a, p) - q, axis=1)
    got, exact = g.sp3(k, p, q, dist)
    assert exact.all()
    assert np.min(_wrap(got - a[:, None]), axis=1).max() < 1e-9
    for j in range(2):
        assert np.abs(np.linalg.norm(_ap(k, got[:, j], p) - q, axis=1) - dist).max() < 1e-12
    # Out of reach: flagged, the distance returned is the nearest one.
    far = dist + np.linalg.norm(p, axis=1) + np.linalg.norm(q, axis=1) + 1.0
    got, exact = g.sp3(k, p, q, far)
    assert not exact.any()
    grid = np.linspace(-np.pi, np.pi, 721)
    for i in range(5):
        dd = np.linalg.norm(_ap(np.repeat(k[i:i + 1], 721, 0), grid,
                                np.repeat(p[i:i + 1], 721, 0)) - q[i], axis=1)
        mine = np.linalg.norm(_ap(k[i:i + 1], got[i:i + 1, 0], p[i:i + 1]) - q[i])
        assert abs(mine - far[i]) <= np.abs(dd - far[i]).min() + 1e-12


@given(seeds)
def test_sp2(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k1, k2, p2 = _unit(rng), _unit(rng), rng.normal(size=(B, 3))
    a1, a2 = rng.uniform(-3, 3, B), rng.uniform(-3, 3, B)
    p1 = np.einsum("nji,nj->ni", _rot(k1, a1), _ap(k2, a2, p2))  # R1^T R2 p2
    g1, g2, exact = g.sp2(k1, k2, p1, p2)
    assert exact.all()
    hit = np.maximum(_wrap(g1 - a1[:, None]), _wrap(g2 - a2[:, None])).min(axis=1)
    assert hit.max() < 1e-8
    for j in range(2):
        assert np.abs(_ap(k1, g1[:, j], p1) - _ap(k2, g2[:, j], p2)).max() < 1e-12


@given(seeds)
def test_sp5(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k1, k2, k3 = _unit(rng), _unit(rng), _unit(rng)
    p1, p2, p3 = (rng.normal(size=(B, 3)) for _ in range(3))
    a = rng.uniform(-3, 3, (B, 3))
    p0 = _ap(k2, a[:, 1], p2 + _ap(k3, a[:, 2], p3)) - _ap(k1, a[:, 0], p1)
    sol, n = g.sp5(p0, p1, p2, p3, k1, k2, k3)
    for i in range(B):
        s = sol[i, :n[i]]
        assert n[i] >= 1
        err = _wrap(s - a[i]).max(axis=1)
        assert err.min() < 1e-7
        m = len(s)
        r0, r1, r2, r3 = (np.repeat(x[i:i + 1], m, 0) for x in (p0, p1, p2, p3))
        j1, j2, j3 = (np.repeat(x[i:i + 1], m, 0) for x in (k1, k2, k3))
        lhs = r0 + _ap(j1, s[:, 0], r1)
        rhs = _ap(j2, s[:, 1], r2 + _ap(j3, s[:, 2], r3))
        assert np.abs(lhs - rhs).max() < 1e-10


@given(seeds)
def test_sp6(seed: int) -> None:
    rng = np.random.default_rng(seed)
    h = np.stack([_unit(rng) for _ in range(4)], axis=1)
    k = np.stack([_unit(rng) for _ in range(4)], axis=1)
    p = rng.normal(size=(B, 4, 3))
    a = rng.uniform(-3, 3, (B, 2))

    def lhs(x: np.ndarray) -> np.ndarray:  # (B, 2) -> (B, 2)
        t = [np.sum(h[:, j] * _ap(k[:, j], x[:, j % 2], p[:, j]), axis=1) for j in range(4)]
        return np.stack([t[0] + t[1], t[2] + t[3]], axis=1)

    d = lhs(a)
    sol, n = g.sp6(h, k, p, d)
    assert (n >= 1).all()
    for i in range(B):
        assert _wrap(sol[i, :n[i]] - a[i]).max(axis=1).min() < 1e-7
    for j in range(4):
        ok = n > j
        assert np.abs(lhs(sol[:, j])[ok] - d[ok]).max(initial=0.0) < 1e-10


@given(seeds)
def test_common_normal(seed: int) -> None:
    rng = np.random.default_rng(seed)
    o1, o2, h1, h2 = rng.normal(size=(B, 3)), rng.normal(size=(B, 3)), _unit(rng), _unit(rng)
    c1, c2, dist, par = g.common_normal(o1, h1, o2, h2)
    assert not par.any()
    n = c2 - c1
    assert np.abs(np.cross(c1 - o1, h1)).max() < 1e-12
    assert np.abs(np.cross(c2 - o2, h2)).max() < 1e-12
    assert np.abs(np.sum(n * h1, axis=1)).max() < 1e-12
    assert np.abs(np.sum(n * h2, axis=1)).max() < 1e-12
    assert np.allclose(dist, np.linalg.norm(n, axis=1), atol=1e-14)
    # Lines built through one point meet there.
    m = rng.normal(size=(B, 3))
    c1, c2, dist, par = g.common_normal(m + 0.7 * h1, h1, m - 1.3 * h2, h2)
    assert dist.max() < 1e-12 and np.abs(c1 - m).max() < 1e-12
    _, _, _, par = g.common_normal(o1, h1, o2, -h1)
    assert par.all()


@given(seeds)
def test_davenport_angles(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k1, k2, k3 = _unit(rng), _unit(rng), _unit(rng)
    a = rng.uniform(-3, 3, (B, 3))
    r = _rot(k1, a[:, 0]) @ _rot(k2, a[:, 1]) @ _rot(k3, a[:, 2])
    got, exact = g.davenport3(k1, k2, k3, r)
    assert exact.all()
    assert np.min(_wrap(got - a[:, None]).max(axis=2), axis=1).max() < 1e-8
    for j in range(2):
        back = _rot(k1, got[:, j, 0]) @ _rot(k2, got[:, j, 1]) @ _rot(k3, got[:, j, 2])
        assert np.abs(back - r).max() < 1e-12
    r2 = _rot(k1, a[:, 0]) @ _rot(k2, a[:, 1])
    got, exact = g.davenport2(k1, k2, r2)
    assert exact.all() and _wrap(got - a[:, :2]).max() < 1e-9
    _, exact = g.davenport2(k1, k2, r)  # a third turn: not such a product
    assert not exact.any()


def test_shapes_broadcast_and_errors() -> None:
    a, ok = g.sp1([0, 0, 1], [1, 0, 0], [0, 1, 0])
    assert a.shape == (1,) and abs(a[0] - np.pi / 2) < 1e-15 and ok[0]
    a, ok = g.sp4([0, 0, 1], [1, 0, 0], np.eye(3), [0.0, 0.0, 0.5])
    assert a.shape == (3, 2)
    try:
        g.sp1([0, 0, 1, 0], [1, 0, 0], [0, 1, 0])
    except ValueError as e:
        assert "shape" in str(e)
    else:
        raise AssertionError("a 4-vector was accepted")
