"""The 4×4 poses the scene is drawn with (meshcat takes homogeneous matrices)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from handplan.errors import JobError

__all__ = ["as_pose", "frame_y_along", "translation"]


def frame_y_along(d: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """(4, 4) pose with y axis along d and origin ``origin`` (three.js cylinders run along y)."""
    y = d / np.linalg.norm(d)
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    X = np.eye(4)
    X[:3, 0], X[:3, 1], X[:3, 2], X[:3, 3] = x, y, z, origin
    return X


def translation(p: ArrayLike) -> np.ndarray:
    """(4, 4) pose translating by ``p`` (3,) [m]."""
    X = np.eye(4)
    X[:3, 3] = p
    return X


def as_pose(value: Any, name: str) -> np.ndarray:
    """``value`` as a (4, 4) pose; the identity when it is empty or None (a result without one)."""
    if value is None or (hasattr(value, "__len__") and len(value) == 0):
        return np.eye(4)
    X = np.asarray(value, dtype=float)
    if X.shape != (4, 4):
        raise JobError(f"{name} must be a 4x4 pose matrix, got shape {X.shape}")
    return X
