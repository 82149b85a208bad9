"""Points on the unit sphere and circle, and tangent bases: the grids and local frames of direction searches.

Every search over gravity directions in handplan samples the unit sphere S² (3D) or circle S¹ (2D, or the
great circle of two contacts in 3D) and then refines locally in the tangent space of the sphere. This module
is the one place those grids and bases are built. Pure numpy; every result is a new float64 array.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["circle_points", "fibonacci_sphere", "tangent_basis"]

Array = NDArray[np.float64]

GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))  # [rad] azimuth step of the Fibonacci lattice (≈ 137.5°)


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
    return np.stack([np.cos(t), np.sin(t)], axis=1)


def tangent_basis(u: ArrayLike) -> Array:
    """An orthonormal basis of the tangent space of the sphere S^{k−1} at u: the vectors orthogonal to u.

    Args:
        u: (k,) a nonzero vector (unit for a point of the sphere); k ≥ 2.

    Returns:
        (k, k−1) orthonormal columns, each orthogonal to u. Their orientation is whatever the SVD gives; in
        3D (u, b₁, b₂) need not be right-handed.
    """
    _, _, vt = np.linalg.svd(np.asarray(u, dtype=float)[None, :])
    return vt[1:].T
