"""handplan.core.rotations against independent references: the cross product, Drake's rotations, a known fit."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from pydrake.math import RollPitchYaw, RotationMatrix

from handplan.core.rotations import fit_rotation, quaternion_wxyz, rotation_from_rpy, rotation_z, skew

RNG = np.random.default_rng(7)


def _random_rotation() -> np.ndarray:
    Q, R = np.linalg.qr(RNG.normal(size=(3, 3)))
    Q = Q @ np.diag(np.sign(np.diag(R)))
    return Q * np.sign(np.linalg.det(Q))


@pytest.mark.parametrize("k", range(5))
def test_skew_is_the_cross_product(k):
    v, w = RNG.normal(size=3), RNG.normal(size=3)
    assert np.allclose(skew(v) @ w, np.cross(v, w), atol=1e-14)
    assert np.allclose(skew(v), -skew(v).T)


@pytest.mark.parametrize("rpy", [(0.3, -0.7, 1.9), (0.0, math.pi / 2, 0.0), (-2.5, 0.1, -3.0)])
def test_rpy_is_urdfs_roll_pitch_yaw(rpy):
    assert np.allclose(rotation_from_rpy(rpy), RollPitchYaw(*rpy).ToRotationMatrix().matrix(), atol=1e-14)


def test_rotation_z_turns_x_toward_y():
    assert np.allclose(rotation_z(math.pi / 2) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)
    assert np.allclose(rotation_z(0.4) @ rotation_z(-0.4), np.eye(3), atol=1e-15)


@pytest.mark.parametrize("k", range(5))
def test_quaternion_is_drakes_with_w_nonnegative(k):
    R = _random_rotation()
    q = quaternion_wxyz(R)
    assert q[0] >= 0.0 and abs(np.linalg.norm(q) - 1.0) < 1e-14
    assert np.allclose(q, RotationMatrix(R).ToQuaternion().wxyz(), atol=1e-14)


@pytest.mark.parametrize("n", [3, 4, 8])
def test_fit_rotation_recovers_a_rigid_motion(n):
    R, p = _random_rotation(), RNG.normal(size=3)
    a = RNG.normal(size=(n, 3))
    R_fit, p_fit = fit_rotation(a, a @ R.T + p)
    assert np.allclose(R_fit, R, atol=1e-12) and np.allclose(p_fit, p, atol=1e-12)


def test_fit_rotation_of_two_points_aligns_their_direction_without_a_warning():
    a = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    R = _random_rotation()
    b = a @ R.T + 0.5
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        R_fit, p_fit = fit_rotation(a, b)
    assert np.allclose(a @ R_fit.T + p_fit, b, atol=1e-12)
    assert abs(np.linalg.det(R_fit) - 1.0) < 1e-12
