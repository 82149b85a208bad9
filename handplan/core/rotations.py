"""Rotation helpers, one of each (numpy and scipy only): skew matrices, elementary rotations, quaternions, fits.

The gravity-down rotation of an attitude is :func:`handplan.core.statics.rotation_gravity_down`; the rest
delegates to :class:`scipy.spatial.transform.Rotation` where scipy has the operation.
Quaternions are (w, x, y, z), scalar first (Drake's order), with w ≥ 0.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

__all__ = ["fit_rotation", "quaternion_wxyz", "rotation_from_rpy", "rotation_z", "skew"]

Array = NDArray[np.float64]


def skew(v: ArrayLike) -> Array:
    """(3, 3) cross-product matrix [v]× of a (3,) vector: ``skew(v) @ w == np.cross(v, w)``."""
    x, y, z = (float(c) for c in np.asarray(v, dtype=float).reshape(3))
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rotation_z(psi: float) -> Array:
    """(3, 3) rotation by ``psi`` [rad] about z.

    Written out: scipy's ``from_euler("z", psi)`` differs in the last bit, and the IK's restarts (whose
    object yaw this sets) carry such a bit into another local optimum.
    """
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rotation_from_rpy(rpy: ArrayLike) -> Array:
    """(3, 3) rotation of URDF roll-pitch-yaw [rad]: R = Rz(yaw) Ry(pitch) Rx(roll) (extrinsic x, y, z)."""
    return Rotation.from_euler("xyz", np.asarray(rpy, dtype=float).reshape(3)).as_matrix()


def quaternion_wxyz(R: ArrayLike) -> Array:
    """(4,) unit quaternion (w, x, y, z), w ≥ 0, of a (3, 3) rotation matrix."""
    return np.roll(Rotation.from_matrix(np.asarray(R, dtype=float)).as_quat(canonical=True), 1)


def fit_rotation(a: ArrayLike, b: ArrayLike) -> tuple[Array, Array]:
    """Rotation R (3, 3) and translation p (3,) minimizing Σ |R a_i + p − b_i|² for (n, 3) point sets [m].

    The Kabsch fit of the centred sets (scipy's ``align_vectors``). With two points (or all on one line)
    the rotation about that line is free: any of the optimal rotations is returned, without a warning.
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    a_bar, b_bar = a.mean(axis=0), b.mean(axis=0)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Optimal rotation is not uniquely")
        rot, _ = Rotation.align_vectors(b - b_bar, a - a_bar)
    R = rot.as_matrix()
    return R, b_bar - R @ a_bar
