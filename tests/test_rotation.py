"""The R3 matrix against independent references and its group properties."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.linalg import expm
from scipy.spatial.transform import Rotation
from strategies import angles, rotations, unit_vectors

from r3kin.rotation import r3, rotation_angle, rotation_distance, rotation_log, skew

BATCH_SHAPES = [(), (1,), (3, 1, 2)]


@given(unit_vectors(axis_aligned_bias=False), angles)
def test_r3_is_a_proper_rotation(u, a):
    r = r3(u, a)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-14)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-14)


@given(unit_vectors(), angles, angles)
def test_r3_composes_about_one_axis(u, a, b):
    np.testing.assert_allclose(r3(u, a) @ r3(u, b), r3(u, a + b), atol=2e-14)


@given(unit_vectors(), angles)
def test_r3_leaves_its_axis_fixed(u, a):
    np.testing.assert_allclose(r3(u, a) @ np.array(u), u, atol=1e-15)


@given(unit_vectors(axis_aligned_bias=False), angles)
def test_r3_equals_matrix_exponential_of_skew(u, a):
    np.testing.assert_allclose(r3(u, a), expm(a * skew(u)), atol=1e-13)


@given(unit_vectors(axis_aligned_bias=False), angles)
def test_r3_equals_scipy_rotvec(u, a):
    ref = Rotation.from_rotvec(a * np.asarray(u)).as_matrix()
    np.testing.assert_allclose(r3(u, a), ref, atol=1e-14)


def test_r3_right_handed_about_z():
    # A quarter turn about +z takes x to y (right-handed, active rotation).
    np.testing.assert_allclose(r3([0, 0, 1], np.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-16)


@pytest.mark.parametrize("shape", BATCH_SHAPES)
def test_r3_batches_like_single_calls(shape):
    rng = np.random.default_rng(1)
    u = rng.normal(size=(*shape, 3))
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    a = rng.uniform(-7, 7, size=shape)
    out = r3(u, a)
    assert out.shape == (*shape, 3, 3)
    for idx in np.ndindex(*shape):
        np.testing.assert_array_equal(out[idx], r3(u[idx], a[idx]))


@pytest.mark.parametrize(
    ("axis", "angle", "message"),
    [
        ([0, 0, 2], 0.1, "unit vector"),
        ([0, 0], 0.1, r"shape \(\.\.\., 3\)"),
        ([0, np.nan, 1], 0.1, "finite"),
        ([0, 0, 1], np.inf, "finite"),
    ],
)
def test_r3_rejects_bad_input(axis, angle, message):
    with pytest.raises(ValueError, match=message):
        r3(axis, angle)


@given(rotations(), unit_vectors(axis_aligned_bias=False),
       st.floats(0.0, np.pi, allow_nan=False))
def test_rotation_distance_recovers_angle(r, u, a):
    # Exact for small angles too (atan2 form), checked against the angle we applied.
    assert rotation_distance(r, r @ r3(u, a)) == pytest.approx(a, abs=1e-13)


def test_rotation_angle_small_angles_keep_precision():
    assert rotation_angle(r3([1, 0, 0], 1e-9)) == pytest.approx(1e-9, rel=1e-6)


@given(unit_vectors(axis_aligned_bias=False))
def test_rotation_log_matches_scipy_at_every_magnitude(u):
    # Rotations built by expm (not r3kin's Rodrigues), 48 angles from 1e-15 to 3.1 rad: the
    # vector and the angle to ~1e-13 of the angle against scipy's quaternion route, on both
    # sides of the small-angle series (below 1e-4 rad) and the atan2 form.
    for a in np.logspace(-15.0, np.log10(3.1), 48):  # (at pi, -w is as right as w)
        m = expm(skew(np.asarray(u) * a))
        w, ang = rotation_log(m)
        ref = Rotation.from_matrix(m).as_rotvec()
        assert abs(ang - a) <= 1e-13 * a + 4e-16, a
        assert np.abs(w - ref).max() <= 1e-13 * a + 4e-16, a
