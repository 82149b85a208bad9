"""Surface regions: where on the object a finger may, or may not, touch.

A search job (docs/search.md) lists ``allowed`` and ``forbidden`` regions in the shape frame O. A contact
point is admissible when it lies in at least one allowed region (if any are given) and in no forbidden
one. Three kinds, each a closed set of points p_O [m]::

    {box: [[xmin, ymin, zmin], [xmax, ymax, zmax]]}      axis-aligned in O
    {sphere: {center: [x, y, z], radius: r}}            the ball |p − c| ≤ r
    {halfspace: {normal: [nx, ny, nz], offset: d}}      the points with n·p ≥ d

Membership is vectorized over (k, 3) point arrays. A point within ``REGION_TOL_M`` of a region's boundary
counts as inside it (contacts are projected onto the surface, so a region bounded by a face plane still
holds the contacts on that face). Pure numpy.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.errors import JobError

__all__ = [
    "REGION_KINDS",
    "REGION_TOL_M",
    "BoxRegion",
    "HalfspaceRegion",
    "Region",
    "SphereRegion",
    "admissible",
    "region_from_dict",
    "regions_from_list",
]

REGION_TOL_M = 1e-9  # a point this close to a region's boundary counts as inside [m]
REGION_KINDS = {
    "box": "{box: [[xmin, ymin, zmin], [xmax, ymax, zmax]]} in the shape frame O [m]",
    "sphere": "{sphere: {center: [x, y, z], radius: r}} in O [m]",
    "halfspace": "{halfspace: {normal: [nx, ny, nz], offset: d}}: the points with n·p ≥ d [m]",
}

Array = NDArray[np.float64]


def _finite(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise JobError(f"{what} must be a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise JobError(f"{what} must be finite, got {value!r}")
    return x


def _vec3(value: Any, what: str) -> tuple[float, float, float]:
    if isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 3:
        raise JobError(f"{what} must be a list of 3 numbers [x, y, z], got {value!r}")
    x, y, z = (_finite(v, f"{what}[{i}]") for i, v in enumerate(value))
    return (x, y, z)


def _points(p_O: ArrayLike) -> Array:
    P = np.asarray(p_O, dtype=float)
    if P.ndim == 1:
        P = P[None, :]
    if P.ndim != 2 or P.shape[1] != 3:
        raise JobError(f"points must be (3,) or (k, 3) [m], got shape {P.shape}")
    return P


@dataclass(frozen=True)
class BoxRegion:
    """The axis-aligned box lower ≤ p ≤ upper in O [m]."""

    lower: tuple[float, float, float]
    upper: tuple[float, float, float]

    def contains(self, p_O: ArrayLike) -> NDArray[np.bool_]:
        """(k,) whether each point (k, 3) [m] lies in the box (boundary included)."""
        P = _points(p_O)
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        return np.all((P >= lo - REGION_TOL_M) & (P <= hi + REGION_TOL_M), axis=1)

    def to_dict(self) -> dict[str, Any]:
        """The job-file form."""
        return {"box": [list(self.lower), list(self.upper)]}

    def describe(self) -> str:
        """A short text for messages, e.g. ``box [0, 0, 0]–[0.1, 0.1, 0.1] m``."""
        return f"box {_fmt(self.lower)}–{_fmt(self.upper)} m"


@dataclass(frozen=True)
class SphereRegion:
    """The ball |p − center| ≤ radius in O [m]."""

    center: tuple[float, float, float]
    radius: float

    def contains(self, p_O: ArrayLike) -> NDArray[np.bool_]:
        """(k,) whether each point (k, 3) [m] lies in the ball (boundary included)."""
        P = _points(p_O)
        return np.linalg.norm(P - np.asarray(self.center), axis=1) <= self.radius + REGION_TOL_M

    def to_dict(self) -> dict[str, Any]:
        """The job-file form."""
        return {"sphere": {"center": list(self.center), "radius": self.radius}}

    def describe(self) -> str:
        """A short text for messages."""
        return f"sphere of radius {self.radius:g} m about {_fmt(self.center)}"


@dataclass(frozen=True)
class HalfspaceRegion:
    """The half-space n·p ≥ offset in O, with n a unit normal (a given normal is normalized, d with it)."""

    normal: tuple[float, float, float]
    offset: float

    def contains(self, p_O: ArrayLike) -> NDArray[np.bool_]:
        """(k,) whether each point (k, 3) [m] satisfies n·p ≥ offset (boundary included)."""
        P = _points(p_O)
        return P @ np.asarray(self.normal) >= self.offset - REGION_TOL_M

    def to_dict(self) -> dict[str, Any]:
        """The job-file form."""
        return {"halfspace": {"normal": list(self.normal), "offset": self.offset}}

    def describe(self) -> str:
        """A short text for messages."""
        return f"half-space {_fmt(self.normal)}·p ≥ {self.offset:g} m"


Region = BoxRegion | SphereRegion | HalfspaceRegion


def _fmt(v: Sequence[float]) -> str:
    return "[" + ", ".join(f"{x:g}" for x in v) + "]"


def region_from_dict(d: Any, where: str = "region") -> Region:
    """Validate one region of a job file.

    Args:
        d: ``{box: [[..], [..]]}``, ``{sphere: {center, radius}}`` or ``{halfspace: {normal, offset}}``.
        where: the region's place in the job (``allowed[0]``), used in messages.

    Raises:
        JobError: not a mapping of exactly one known kind, wrong shapes, NaN, a box whose lower corner
            exceeds its upper, a radius ≤ 0 or a zero normal.
    """
    accepted = "; ".join(REGION_KINDS.values())
    if not isinstance(d, Mapping) or len(d) != 1:
        raise JobError(f"{where} must be a mapping with one key, one of: {accepted}; got {d!r}")
    ((kind, value),) = d.items()
    if kind not in REGION_KINDS:
        raise JobError(f"{where}: unknown region kind {kind!r}; accepted: {accepted}")
    if kind == "box":
        if isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 2:
            raise JobError(f"{where}.box must be [[xmin, ymin, zmin], [xmax, ymax, zmax]] [m], got {value!r}")
        lo, hi = _vec3(value[0], f"{where}.box[0]"), _vec3(value[1], f"{where}.box[1]")
        bad = [i for i in range(3) if lo[i] > hi[i]]
        if bad:
            raise JobError(
                f"{where}.box has lower corner {list(lo)} above its upper corner {list(hi)} along "
                f"{', '.join('xyz'[i] for i in bad)}; give [[xmin, ymin, zmin], [xmax, ymax, zmax]]"
            )
        return BoxRegion(lo, hi)
    keys = {"sphere": ("center", "radius"), "halfspace": ("normal", "offset")}[kind]
    if not isinstance(value, Mapping) or set(value) != set(keys):
        raise JobError(
            f"{where}.{kind} must be a mapping with keys {list(keys)}: {REGION_KINDS[kind]}; got {value!r}"
        )
    if kind == "sphere":
        center = _vec3(value["center"], f"{where}.sphere.center")
        radius = _finite(value["radius"], f"{where}.sphere.radius")
        if radius <= 0.0:
            raise JobError(f"{where}.sphere.radius must be > 0 [m], got {value['radius']!r}")
        return SphereRegion(center, radius)
    normal = np.asarray(_vec3(value["normal"], f"{where}.halfspace.normal"))
    offset = _finite(value["offset"], f"{where}.halfspace.offset")
    length = float(np.linalg.norm(normal))
    if not length > 0.0:
        raise JobError(f"{where}.halfspace.normal must be a non-zero vector, got {value['normal']!r}")
    u = normal / length
    return HalfspaceRegion((float(u[0]), float(u[1]), float(u[2])), offset / length)


def regions_from_list(value: Any, key: str) -> tuple[Region, ...]:
    """Validate a job's ``allowed`` or ``forbidden`` list (None or [] → no regions).

    Raises:
        JobError: not a list, or a malformed region (the message names ``key[i]``).
    """
    if value is None:
        return ()
    if isinstance(value, Mapping):
        value = [value]  # one region written without the list brackets
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        raise JobError(f"{key} must be a list of regions ({'; '.join(REGION_KINDS.values())}), got {value!r}")
    return tuple(region_from_dict(d, f"{key}[{i}]") for i, d in enumerate(value))


def admissible(
    p_O: ArrayLike, allowed: Sequence[Region] = (), forbidden: Sequence[Region] = ()
) -> NDArray[np.bool_]:
    """(k,) whether each point (k, 3) [m] is in some allowed region (or none is given) and in no forbidden one."""
    P = _points(p_O)
    ok = np.ones(len(P), dtype=bool)
    if allowed:
        inside = np.zeros(len(P), dtype=bool)
        for r in allowed:
            inside |= r.contains(P)
        ok &= inside
    for r in forbidden:
        ok &= ~r.contains(P)
    return ok
