"""Immutable float arrays: what the result types of handplan hold (a result never changes under its user)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def readonly(a: ArrayLike) -> NDArray[np.float64]:
    """A float64 copy of ``a`` that cannot be written to."""
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out
