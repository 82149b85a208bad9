"""The primitive shapes: :class:`Box`, :class:`Sphere` and :class:`Cylinder`, centred on O.

Closed forms throughout: signed distance, projection and normal per point (batched over (k, 3) arrays),
volume and the uniform-density inertia. A box's edges and a cylinder's axis (z) run along O's axes.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import trimesh

from handplan.errors import ObjectError
from handplan.robot.objects._validate import is_number, positive
from handplan.robot.objects.shape import DEFAULT_MASS, ON_SURFACE_TOL, Shape, row_max, row_norms, unit_rows

__all__ = ["Box", "Cylinder", "Sphere"]

PRIMITIVE_MESH_SECTIONS = 64  # facets around a cylinder in as_trimesh()
PRIMITIVE_MESH_SUBDIVISIONS = 3  # icosphere subdivisions of a sphere in as_trimesh()
_PRIMITIVE_KEYS = ("shape", "size", "mass", "com")  # the keys of a primitive's job-file dict


def _spec_size(cls: type[Shape], d: Mapping[str, Any], accepted: str) -> Any:
    """The ``size`` of a primitive's job-file dict, after checking its keys; ``accepted`` names its form."""
    cls._check_keys(d, _PRIMITIVE_KEYS)
    if "size" not in d:
        raise ObjectError(f"{cls.shape} object needs size: {accepted} [m]")
    return d["size"]


@dataclass(frozen=True, eq=False)
class Box(Shape):
    """A solid box of edge lengths ``size`` = (x, y, z) [m] centred on O, edges along O's axes.

    Attributes:
        size: edge lengths (x, y, z) [m], each positive.
        mass: [kg], default ``DEFAULT_MASS``.
        com_O: centre of mass in O [m], default the centre (0, 0, 0).
    """

    shape: ClassVar[str] = "box"
    size: tuple[float, float, float]
    mass: float = DEFAULT_MASS
    com_O: Any = None

    @classmethod
    def _from_spec(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None) -> Box:
        return cls(_spec_size(cls, d, "[x, y, z]"), mass=d.get("mass", DEFAULT_MASS), com_O=d.get("com"))

    def __post_init__(self) -> None:
        if isinstance(self.size, str | bytes) or not isinstance(self.size, Sequence | np.ndarray):
            raise ObjectError(
                f"box size must be a list of 3 positive lengths [x, y, z] in metres, got {self.size!r}"
            )
        items = (
            list(np.asarray(self.size, dtype=object).ravel())
            if isinstance(self.size, np.ndarray)
            else list(self.size)
        )
        if len(items) != 3:
            raise ObjectError(
                f"box size must be a list of 3 positive lengths [x, y, z] in metres, got {self.size!r} "
                f"({len(items)} values)"
            )
        size = tuple(positive(v, f"box size {self.size!r}: each length [m]") for v in items)
        object.__setattr__(self, "size", size)
        self._init_mass_com()

    @property
    def _h(self) -> np.ndarray:
        return 0.5 * np.asarray(self.size)  # (3,) half extents

    def _sd(self, P: np.ndarray) -> np.ndarray:
        return self._sd_of(np.abs(P) - self._h)

    @staticmethod
    def _sd_of(q: np.ndarray) -> np.ndarray:
        """Signed distances (k,) from q = |P| − h (k, 3)."""
        outside = row_norms(np.maximum(q, 0.0))
        inside = np.minimum(row_max(q), 0.0)
        return outside + inside

    def _project(self, P: np.ndarray) -> np.ndarray:
        h = self._h
        S = np.clip(P, -h, h)  # outside (and on the surface): clamping is the projection
        q = np.abs(P) - h
        inside = np.all(q < 0.0, axis=1)
        if np.any(inside):
            Pi = P[inside]
            axis = np.argmax(q[inside], axis=1)  # the nearest face
            rows = np.arange(len(Pi))
            sign = np.where(Pi[rows, axis] >= 0.0, 1.0, -1.0)
            Si = Pi.copy()
            Si[rows, axis] = sign * h[axis]
            S[inside] = Si
        return S

    def _normal(self, P: np.ndarray) -> np.ndarray:
        h = self._h
        q = np.abs(P) - h  # (k, 3)
        sign = np.where(P >= 0.0, 1.0, -1.0)
        # on the surface or inside: faces at (or tied for) the largest q
        active = q >= (row_max(q)[:, None] - ON_SURFACE_TOL)
        n = unit_rows(active * sign, np.array([0.0, 0.0, 1.0]))
        off = np.flatnonzero(self._sd_of(q) > ON_SURFACE_TOL)
        if off.size:  # off the surface, outside: the gradient (P - S)/|P - S|
            Po = P[off]
            n[off] = unit_rows(Po - np.clip(Po, -h, h), np.array([0.0, 0.0, 1.0]))
        return n

    def _closest(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_project`, :meth:`_normal` at the projection and :meth:`_sd` from one q = |P| − h.

        At the projection S the faces within ON_SURFACE_TOL of the largest q are those P lies beyond (or
        within the tolerance of), and for a point inside also the nearest face it is moved to: S's normal
        is their mean, as ``_normal(S)`` gives it (S is on the surface, so its off-surface branch is idle).
        """
        h = self._h
        q = np.abs(P) - h
        qmax = row_max(q)
        sd = row_norms(np.maximum(q, 0.0)) + np.minimum(qmax, 0.0)
        S = np.clip(P, -h, h)
        active = q >= -ON_SURFACE_TOL
        inside = qmax < 0.0
        if np.any(inside):
            rows = np.flatnonzero(inside)
            axis = np.argmax(q[rows], axis=1)  # the nearest face
            S[rows, axis] = np.where(P[rows, axis] >= 0.0, 1.0, -1.0) * h[axis]
            active[rows, axis] = True
        v = np.where(S >= 0.0, 1.0, -1.0) * active  # the faces' normals, each ±1 along its axis
        count = v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2]  # ≥ 1: S is on some face
        return S, v / np.sqrt(count)[:, None], sd  # unit_rows of v: the same divisions

    def _centroid(self) -> np.ndarray:
        return np.zeros(3)

    def _centroid_inertia_unit_mass(self) -> np.ndarray:
        x, y, z = self.size
        return np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) / 12.0

    @property
    def volume(self) -> float:
        """Volume [m³] = x·y·z."""
        return float(np.prod(self.size))

    @property
    def bounding_radius(self) -> float:
        """Half the box diagonal [m]."""
        return float(np.linalg.norm(self._h))

    def as_trimesh(self) -> trimesh.Trimesh:
        """Return a 12-triangle mesh of the box in O [m]."""
        return trimesh.creation.box(extents=self.size)

    def _geometry_dict(self) -> dict[str, Any]:
        return {"size": [float(x) for x in self.size]}


@dataclass(frozen=True, eq=False)
class Sphere(Shape):
    """A solid ball of ``radius`` [m] centred on O.

    Attributes:
        radius: [m], positive.
        mass: [kg], default ``DEFAULT_MASS``.
        com_O: centre of mass in O [m], default the centre (0, 0, 0).

    At the centre, where every direction is nearest, ``project`` and ``normal_at`` use +z.
    """

    shape: ClassVar[str] = "sphere"
    radius: float
    mass: float = DEFAULT_MASS
    com_O: Any = None

    @classmethod
    def _from_spec(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None) -> Sphere:
        size = _spec_size(cls, d, "r")
        if isinstance(size, Sequence) and not isinstance(size, str) and len(size) == 1:
            size = size[0]
        if not is_number(size):
            raise ObjectError(f"sphere size must be the radius r [m] (one number), got {size!r}")
        return cls(size, mass=d.get("mass", DEFAULT_MASS), com_O=d.get("com"))

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", positive(self.radius, "sphere size (radius) [m]"))
        self._init_mass_com()

    def _sd(self, P: np.ndarray) -> np.ndarray:
        return row_norms(P) - self.radius

    def _project(self, P: np.ndarray) -> np.ndarray:
        return self.radius * unit_rows(P, np.array([0.0, 0.0, 1.0]))

    def _normal(self, P: np.ndarray) -> np.ndarray:
        return unit_rows(P, np.array([0.0, 0.0, 1.0]))

    def _centroid(self) -> np.ndarray:
        return np.zeros(3)

    def _centroid_inertia_unit_mass(self) -> np.ndarray:
        return 0.4 * self.radius**2 * np.eye(3)

    @property
    def volume(self) -> float:
        """Volume [m³] = 4/3·π·r³."""
        return 4.0 / 3.0 * math.pi * self.radius**3

    @property
    def bounding_radius(self) -> float:
        """The radius [m]."""
        return self.radius

    def as_trimesh(self) -> trimesh.Trimesh:
        """Return an icosphere of the sphere in O [m] (vertices on the sphere)."""
        return trimesh.creation.icosphere(subdivisions=PRIMITIVE_MESH_SUBDIVISIONS, radius=self.radius)

    def _geometry_dict(self) -> dict[str, Any]:
        return {"size": float(self.radius)}


@dataclass(frozen=True, eq=False)
class Cylinder(Shape):
    """A solid circular cylinder of ``radius`` and ``length`` [m], axis along O's z, centred on O.

    Attributes:
        radius: [m], positive.
        length: [m] along z, positive (the caps are at z = ±length/2).
        mass: [kg], default ``DEFAULT_MASS``.
        com_O: centre of mass in O [m], default the centre (0, 0, 0).

    On the axis, where the radial direction is undefined, the side's normal is taken along +x. At the
    rim (side meets cap) ``normal_at`` on the surface is the normalized mean of the side and cap normals.
    """

    shape: ClassVar[str] = "cylinder"
    radius: float
    length: float
    mass: float = DEFAULT_MASS
    com_O: Any = None

    @classmethod
    def _from_spec(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None) -> Cylinder:
        size = _spec_size(cls, d, "[radius, length]")
        if isinstance(size, str | bytes) or not isinstance(size, Sequence | np.ndarray) or len(size) != 2:
            raise ObjectError(f"cylinder size must be [radius, length] in metres, got {size!r}")
        return cls(size[0], size[1], mass=d.get("mass", DEFAULT_MASS), com_O=d.get("com"))

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", positive(self.radius, "cylinder radius [m]"))
        object.__setattr__(self, "length", positive(self.length, "cylinder length [m]"))
        self._init_mass_com()

    def _parts(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        rho = np.hypot(P[:, 0], P[:, 1])  # (k,)
        u = unit_rows(np.column_stack([P[:, 0], P[:, 1], np.zeros(len(P))]), np.array([1.0, 0.0, 0.0]))
        q_side = rho - self.radius
        q_cap = np.abs(P[:, 2]) - 0.5 * self.length
        return rho, u, q_side, q_cap

    def _sd(self, P: np.ndarray) -> np.ndarray:
        _, _, qs, qc = self._parts(P)
        return np.hypot(np.maximum(qs, 0.0), np.maximum(qc, 0.0)) + np.minimum(np.maximum(qs, qc), 0.0)

    def _clamp(self, P: np.ndarray) -> np.ndarray:
        rho, u, _, _ = self._parts(P)
        h = 0.5 * self.length
        return u * np.minimum(rho, self.radius)[:, None] + np.column_stack(
            [np.zeros((len(P), 2)), np.clip(P[:, 2], -h, h)]
        )

    def _project(self, P: np.ndarray) -> np.ndarray:
        rho, u, qs, qc = self._parts(P)
        h = 0.5 * self.length
        S = self._clamp(P)
        inside = (qs < 0.0) & (qc < 0.0)
        to_side = inside & (qs >= qc)
        to_cap = inside & ~to_side
        S[to_side] = u[to_side] * self.radius + np.outer(P[to_side, 2], [0.0, 0.0, 1.0])
        S[to_cap, 2] = np.where(P[to_cap, 2] >= 0.0, h, -h)
        return S

    def _normal(self, P: np.ndarray) -> np.ndarray:
        _, u, qs, qc = self._parts(P)
        sd = self._sd(P)
        n_out = unit_rows(P - self._clamp(P), np.array([0.0, 0.0, 1.0]))
        e_cap = np.outer(np.where(P[:, 2] >= 0.0, 1.0, -1.0), [0.0, 0.0, 1.0])
        qmax = np.maximum(qs, qc)
        side_on = (qs >= qmax - ON_SURFACE_TOL)[:, None]
        cap_on = (qc >= qmax - ON_SURFACE_TOL)[:, None]
        n_in = unit_rows(side_on * u + cap_on * e_cap, np.array([0.0, 0.0, 1.0]))
        return np.where((sd > ON_SURFACE_TOL)[:, None], n_out, n_in)

    def _centroid(self) -> np.ndarray:
        return np.zeros(3)

    def _centroid_inertia_unit_mass(self) -> np.ndarray:
        r2, L2 = self.radius**2, self.length**2
        I_xx = (3.0 * r2 + L2) / 12.0
        return np.diag([I_xx, I_xx, 0.5 * r2])

    @property
    def volume(self) -> float:
        """Volume [m³] = π·r²·length."""
        return math.pi * self.radius**2 * self.length

    @property
    def bounding_radius(self) -> float:
        """Distance [m] from the centre to the rim, √(r² + (length/2)²)."""
        return math.hypot(self.radius, 0.5 * self.length)

    def as_trimesh(self) -> trimesh.Trimesh:
        """Return a prism approximating the cylinder in O [m] (rim vertices on the true rim)."""
        return trimesh.creation.cylinder(
            radius=self.radius, height=self.length, sections=PRIMITIVE_MESH_SECTIONS
        )

    def _geometry_dict(self) -> dict[str, Any]:
        return {"size": [float(self.radius), float(self.length)]}
