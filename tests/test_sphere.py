"""handplan.core.sphere: the grids are on the sphere (circle) and spread evenly; tangent bases are orthonormal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from handplan.core.sphere import circle_points, fibonacci_sphere, points_on_circle, tangent_basis

PROPERTY = settings(max_examples=60, deadline=None)


@pytest.mark.parametrize("count", [1, 2, 12, 200, 4000])
def test_fibonacci_sphere_points_are_unit_vectors(count):
    P = fibonacci_sphere(count)
    assert P.shape == (count, 3) and P.dtype == np.float64
    assert np.allclose(np.linalg.norm(P, axis=1), 1.0, atol=1e-12)


def test_fibonacci_sphere_splits_the_sphere_into_bands_of_equal_area():
    # Archimedes: the area of S² above height z is 2π(1 − z), so a uniform set has n(1 − z)/2 points above z
    n = 4000
    z = fibonacci_sphere(n)[:, 2]
    for z0 in np.linspace(-0.95, 0.95, 39):
        assert abs(int((z > z0).sum()) - n * (1.0 - z0) / 2.0) <= 1.0


def test_fibonacci_sphere_fills_every_cap_in_proportion_to_its_area():
    # a cap of angular radius α holds the fraction (1 − cos α)/2 of the sphere, about any axis
    n = 4000
    P = fibonacci_sphere(n)
    rng = np.random.default_rng(3)
    for axis in rng.normal(size=(20, 3)):
        axis /= np.linalg.norm(axis)
        for alpha in (0.3, 1.0, math.pi / 2, 2.5):
            share = float((P @ axis > math.cos(alpha)).mean())
            assert abs(share - (1.0 - math.cos(alpha)) / 2.0) < 0.01, (axis, alpha)


@pytest.mark.parametrize("count", [1, 3, 8, 720])
def test_circle_points_are_equally_spaced_unit_vectors_from_x(count):
    C = circle_points(count)
    assert C.shape == (count, 2)
    assert np.allclose(np.linalg.norm(C, axis=1), 1.0, atol=1e-12)
    assert np.allclose(C[0], [1.0, 0.0])
    # consecutive points (and the last back to the first) are 2π/count apart, counter-clockwise
    nxt = np.roll(C, -1, axis=0)
    ang = np.arctan2(C[:, 0] * nxt[:, 1] - C[:, 1] * nxt[:, 0], (C * nxt).sum(axis=1)) % (2 * math.pi)
    step = 2 * math.pi / count
    assert np.allclose(ang, step if count > 1 else 0.0, atol=1e-12)


@PROPERTY
@given(hnp.arrays(np.float64, st.sampled_from([2, 3, 4]), elements=st.floats(-10.0, 10.0)))
def test_tangent_basis_is_orthonormal_and_orthogonal_to_u(u):
    assume(np.linalg.norm(u) > 1e-3)
    B = tangent_basis(u)
    k = u.size
    assert B.shape == (k, k - 1)
    assert np.allclose(B.T @ B, np.eye(k - 1), atol=1e-12)
    assert np.allclose(u @ B, 0.0, atol=1e-12 * np.linalg.norm(u))
    # with u/‖u‖ the columns complete an orthonormal basis of R^k
    full = np.column_stack([u / np.linalg.norm(u), B])
    assert math.isclose(abs(np.linalg.det(full)), 1.0, rel_tol=1e-12)


@PROPERTY
@given(hnp.arrays(np.float64, 3, elements=st.floats(-10.0, 10.0)))
def test_tangent_basis_in_3d_completes_a_right_handed_frame(u):
    # (û, b₁, b₂) is a rotation: the friction search's rings and polish simplex are laid out in this frame
    assume(np.linalg.norm(u) > 1e-3)
    B = tangent_basis(u)
    R = np.column_stack([u / np.linalg.norm(u), B])
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert math.isclose(np.linalg.det(R), 1.0, rel_tol=1e-12)
    assert np.allclose(np.cross(R[:, 0], R[:, 1]), R[:, 2], atol=1e-12)


def test_points_on_circle_lie_on_the_circle_of_the_pair_at_their_angles():
    e1 = np.array([1.0, 2.0, 2.0]) / 3.0
    e2 = np.array([2.0, 1.0, -2.0]) / 3.0  # e1·e2 = 0
    th = np.array([0.0, 0.3, math.pi / 2, 2.0, -1.0])
    P = points_on_circle(e1, e2, th)
    assert P.shape == (5, 3)
    assert np.allclose(np.linalg.norm(P, axis=1), 1.0, atol=1e-12)
    assert np.allclose(P @ np.cross(e1, e2), 0.0, atol=1e-12)  # in the plane of the pair
    assert np.allclose(np.arctan2(P @ e2, P @ e1), np.arctan2(np.sin(th), np.cos(th)), atol=1e-12)
