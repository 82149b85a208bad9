"""Cross products of small vectors, broadcast over leading axes (faster than np.cross for these sizes)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def cross2(a: Array, b: Array) -> Array:
    """Z component of the cross product of 2D vectors (broadcasting over leading axes)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def cross3(a: Array, b: Array) -> Array:
    """Cross product of 3-vectors along the last axis (broadcasting); faster than np.cross for small arrays."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)
