"""Lazy, untyped access to pydrake: imported on first use, so ``import handplan`` stays light.

pydrake's bundled stubs annotate arrays as ``ndarray[float64, Any]`` (a dtype where numpy 2's stubs want a
shape), so correct calls with numpy arrays fail type checking; through :func:`pydrake` they are ``Any``.
"""

from __future__ import annotations

import importlib
from typing import Any


def pydrake(module: str) -> Any:
    """``pydrake.<module>`` (e.g. ``"solvers"``), imported now if it was not yet."""
    return importlib.import_module(f"pydrake.{module}")
