"""The cache of Drake hand models: one :class:`DrakeHandModel` per (hand, object geometry), by value."""

from __future__ import annotations

import functools
import threading
from typing import TYPE_CHECKING, Any

from handplan.robot.ik.geometry import CollisionGeometry, as_collision_geometry
from handplan.robot.ik.model import DrakeHandModel

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.hands import Hand

__all__ = ["MODEL_CACHE_SIZE", "clear_model_cache", "get_hand_model", "model_cache_info"]

MODEL_CACHE_SIZE = 16  # hand models (hand × object geometry) kept per process, least recently used dropped
_BUILD_LOCK = threading.Lock()  # one build when threads ask for the same model at once


@functools.lru_cache(maxsize=MODEL_CACHE_SIZE)
def _cached_model(hand: Hand, geometry: CollisionGeometry | None) -> DrakeHandModel:
    return DrakeHandModel(hand, geometry)


def get_hand_model(hand: Hand, object_geometry: Any = None) -> DrakeHandModel:
    """Return the cached :class:`DrakeHandModel` of ``hand`` with ``object_geometry`` (built on first use).

    Args:
        hand: a :class:`handplan.robot.hands.Hand`.
        object_geometry: the object's collision geometry in O (a :class:`CollisionGeometry` or a
            :mod:`handplan.robot.objects` shape), or None for a bare object frame.

    Returns:
        The same model object for equal (hand, geometry) pairs, compared by value (:attr:`Hand.key
        <handplan.robot.hands.Hand>`, the geometry's fields); at most ``MODEL_CACHE_SIZE`` models are kept
        (least recently used dropped).
    """
    geometry = as_collision_geometry(object_geometry)
    with _BUILD_LOCK:
        return _cached_model(hand, geometry)


def model_cache_info() -> dict[str, int]:
    """Count the cached hand models (for tests and diagnostics)."""
    return {"models": _cached_model.cache_info().currsize}


def clear_model_cache() -> None:
    """Drop every cached hand model (a benchmark's cold start)."""
    with _BUILD_LOCK:
        _cached_model.cache_clear()
