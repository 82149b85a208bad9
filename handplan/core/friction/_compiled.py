"""The compiled kernels (:mod:`handplan.core.friction._kernels`), imported on first use.

Importing numba costs ~0.25 s, so the friction modules import without it and load the kernels at the
first solve. The kernels are ``numba.njit(cache=True)``: numba's on-disk cache sits in
``handplan/core/friction/__pycache__`` next to ``_kernels.py`` and is keyed on that file, so the first solve
in a fresh environment compiles them (``make install`` does it once, by :func:`~handplan.core.friction.warm_up`)
and every later process loads the machine code.
"""

from __future__ import annotations

from typing import Any

_KERNELS: Any = None


def kernels() -> Any:
    """handplan.core.friction._kernels (the module; untyped, as numba's dispatchers are)."""
    global _KERNELS
    if _KERNELS is None:
        from handplan.core.friction import _kernels

        _KERNELS = _kernels
    return _KERNELS
