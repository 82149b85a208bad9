"""Points on the unit sphere and circle, and tangent bases: the grids and local frames of direction searches.

Every search over gravity directions in handplan samples the unit sphere S² (3D) or circle S¹ (2D, or the
great circle of two contacts in 3D) and then refines locally in the tangent space of the sphere. This module
is the one place those grids and bases are built. Pure numpy; every result is a new float64 array.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["circle_points", "fibonacci_sphere", "points_on_circle", "tangent_basis"]

Array = NDArray[np.float64]

GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))  # [rad] azimuth step of the Fibonacci lattice (≈ 137.5°)
TANGENT_SWITCH = 0.9  # |û_x| from which a 3D tangent basis starts from the y axis instead of x [-]


def fibonacci_sphere(count: int) -> Array:
    """Nearly uniform unit vectors on S²: the Fibonacci (golden-angle) lattice.

    Point i (i = 0 … count−1) has height z = 1 − (2i + 1)/count, so the points split the sphere into bands of
    equal area, and azimuth i·GOLDEN_ANGLE [rad], so consecutive points are never stacked.

    Args:
        count: number of points, ≥ 1.

    Returns:
        (count, 3) unit vectors, from near +z to near −z.
    """
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - z * z)
    a = GOLDEN_ANGLE * i
    return np.stack([r * np.cos(a), r * np.sin(a), z], axis=1)


def circle_points(count: int) -> Array:
    """Equally spaced unit vectors on S¹, at angles 2π i / count [rad] from +x toward +y.

    Args:
        count: number of points, ≥ 1.

    Returns:
        (count, 2) unit vectors, the first (1, 0).
    """
    t = np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
    return points_on_circle(np.array([1.0, 0.0]), np.array([0.0, 1.0]), t)


def points_on_circle(e1: ArrayLike, e2: ArrayLike, angles_rad: ArrayLike) -> Array:
    """Points cos θ e₁ + sin θ e₂ of the unit circle spanned by an orthonormal pair, at angles θ from e₁.

    The circle may lie in any plane of R^k (e.g. the great circle of the gravity directions two contacts can
    balance in 3D); e₁ = (1, 0), e₂ = (0, 1) give the points of S¹ themselves.

    Args:
        e1: (k,) unit vector, the direction of θ = 0.
        e2: (k,) unit vector orthogonal to e1, the direction of θ = π/2.
        angles_rad: (m,) angles θ [rad].

    Returns:
        (m, k) unit vectors.
    """
    t = np.asarray(angles_rad, dtype=float)
    return np.cos(t)[:, None] * np.asarray(e1, dtype=float) + np.sin(t)[:, None] * np.asarray(e2, dtype=float)


def tangent_basis(u: ArrayLike) -> Array:
    """An orthonormal basis of the tangent space of the sphere S^{k−1} at u: the vectors orthogonal to u.

    In 3D, with û = u/‖u‖: b₁ is the x axis made orthogonal to û (the y axis when û is within ~26° of ±x,
    |û_x| ≥ TANGENT_SWITCH) and b₂ = û × b₁, so (û, b₁, b₂) is right-handed and costs no factorization (the
    friction search builds one per step). In other dimensions the basis is whatever the SVD gives.

    Args:
        u: (k,) a nonzero vector (unit for a point of the sphere); k ≥ 2.

    Returns:
        (k, k−1) orthonormal columns, each orthogonal to u.
    """
    v = np.asarray(u, dtype=float)
    if v.shape == (3,):
        g = v / np.linalg.norm(v)
        a = np.array([1.0, 0.0, 0.0]) if abs(g[0]) < TANGENT_SWITCH else np.array([0.0, 1.0, 0.0])
        t1 = a - (a @ g) * g
        t1 /= np.linalg.norm(t1)
        return np.stack([t1, np.cross(g, t1)], axis=1)
    _, _, vt = np.linalg.svd(v[None, :])
    return vt[1:].T
