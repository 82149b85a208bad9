"""The physics layer: Drake simulations of a plan (hold, six gravity directions, lift).

Imports robot and core; never review or run.
"""

from __future__ import annotations

from handplan._lazy import lazy_getattr

_NAMES: dict[str, str] = {}
__all__ = sorted(_NAMES)
__getattr__ = lazy_getattr(__name__, _NAMES)
