"""Immutable float arrays: what the result types of handplan hold (a result never changes under its user)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def readonly(a: ArrayLike, *, copy: bool = True) -> NDArray[np.float64]:
    """``a`` as a float64 array that cannot be written to.

    Args:
        a: anything array-like.
        copy: True (default): a new array, so the caller's ``a`` stays writable. False: a float64 ndarray is
            frozen in place and returned without a copy — for an array the caller has just made and hands
            over (hot paths: a result's fields); anything else is converted first.
    """
    out = np.array(a, dtype=float) if copy else np.asarray(a, dtype=float)
    out.setflags(write=False)
    return out
