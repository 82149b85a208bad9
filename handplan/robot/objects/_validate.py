"""Input checks of the object shapes: numbers, lengths, 3-vectors and point arrays in metres.

Each raises :class:`~handplan.errors.ObjectError` naming the value and what is accepted.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from handplan.errors import ObjectError

__all__ = ["is_number", "points", "positive", "vector3"]


def is_number(value: Any) -> bool:
    """Whether ``value`` is a real number (a Python or numpy int or float), not a bool."""
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def positive(value: Any, what: str) -> float:
    """Return ``value`` as a float, or raise ObjectError unless it is a positive finite number."""
    if not is_number(value):
        raise ObjectError(f"{what} must be a positive finite number, got {value!r} ({type(value).__name__})")
    x = float(value)
    if not math.isfinite(x) or x <= 0.0:
        raise ObjectError(f"{what} must be a positive finite number, got {value!r}")
    return x


def vector3(value: Any, what: str) -> np.ndarray:
    """Return ``value`` as a read-only finite (3,) float array, or raise ObjectError."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise ObjectError(f"{what} must be a list of 3 finite numbers [x, y, z] in metres, got {value!r}")
    items = list(np.asarray(value, dtype=object).ravel()) if isinstance(value, np.ndarray) else list(value)
    if len(items) != 3 or not all(is_number(v) for v in items):
        raise ObjectError(f"{what} must be a list of 3 finite numbers [x, y, z] in metres, got {value!r}")
    v = np.array([float(x) for x in items])
    if not np.all(np.isfinite(v)):
        raise ObjectError(f"{what} must be a list of 3 finite numbers [x, y, z] in metres, got {value!r}")
    v.flags.writeable = False
    return v


def points(p: Any, what: str = "point") -> tuple[np.ndarray, bool]:
    """Return points as a (k, 3) float array and whether the input was a single (3,) point."""
    try:
        P = np.asarray(p, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ObjectError(f"{what} must be a (3,) or (k, 3) array of numbers in metres, got {p!r}") from exc
    if P.shape == (3,):
        single = True
        P = P[None, :]
    elif P.ndim == 2 and P.shape[1] == 3:
        single = False
    else:
        raise ObjectError(f"{what} must be a (3,) or (k, 3) array in metres, got shape {P.shape}")
    if not np.all(np.isfinite(P)):
        raise ObjectError(f"{what} must be finite, got {P.tolist()}")
    return P, single
