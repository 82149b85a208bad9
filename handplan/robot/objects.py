"""The objects a hand grasps: boxes, spheres, cylinders and triangle meshes.

Every shape is described in its own frame O (the *shape frame*): a :class:`Box` and a :class:`Cylinder`
are centred on O (the cylinder's axis is O's z), a :class:`Sphere` is centred on O, and a :class:`Mesh`
uses the coordinates of its file (times ``scale``) as O coordinates. The centre of mass ``com_O`` [m] is
a point in O; it defaults to the shape's volume centroid.

All shapes share the :class:`Shape` interface:

* ``signed_distance(p_OQ)`` [m], negative inside; ``project(p_OQ)`` the closest surface point;
  ``normal_at(p_OQ)`` the outward unit normal (the gradient of the signed distance);
* ``check_contacts(p_OC, tol)`` projects contact points onto the surface and raises :class:`ObjectError`
  for a contact farther than ``tol`` from it;
* ``mass`` [kg], ``com_O`` [m], ``inertia_O`` [kg·m²] (about the COM, O axes), ``volume`` [m³],
  ``bounding_radius`` [m];
* ``to_dict()`` / ``Shape.from_dict(d)`` / :func:`object_from_dict` for job files::

      {shape: box, size: [x, y, z], mass: 0.2, com: [0, 0, 0]}
      {shape: sphere, size: r}
      {shape: cylinder, size: [radius, length]}
      {shape: mesh, file: mug.obj, mass: 0.3, scale: 0.001}

Pure numpy + trimesh: mesh distances use a vectorized closest-point-on-triangle search and the
generalized winding number for the inside test, so no spatial index (rtree) or ray engine (embree) is
needed. That is exact but O(points × triangles): meant for meshes of up to a few thousand triangles.
"""

from __future__ import annotations

import math
import os
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import trimesh

from handplan.core._arrays import readonly as _readonly
from handplan.errors import ObjectError

__all__ = [
    "DEFAULT_CONTACT_TOL",
    "DEFAULT_MASS",
    "MESH_FORMATS",
    "SHAPES",
    "Box",
    "Cylinder",
    "Mesh",
    "Shape",
    "Sphere",
    "object_from_dict",
    "resolve_mesh_path",
]

DEFAULT_MASS = 0.1  # [kg] mass of an object when none is given: a typical small hand-held object
DEFAULT_CONTACT_TOL = 1e-3  # [m] how far a contact may be from the surface in check_contacts
ON_SURFACE_TOL = 1e-9  # [m] a point this close to the surface (or to an edge) counts as on it
MESH_QUERY_BLOCK = 2**20  # number of (point, triangle) pairs evaluated at once in mesh queries
DEGENERATE_AREA = 1e-18  # [m²] triangles with a smaller area are dropped from a mesh
PRIMITIVE_MESH_SECTIONS = 64  # facets around a cylinder in as_trimesh()
PRIMITIVE_MESH_SUBDIVISIONS = 3  # icosphere subdivisions of a sphere in as_trimesh()
M_PER_MM = 1e-3  # [m/mm]
COM_OUTSIDE_TOL = 1e-6  # [m] a given com may lie this far outside the shape (rounding), no farther
MESH_FORMATS = ("OBJ", "STL", "PLY", "OFF")  # the mesh file formats handplan documents (trimesh reads more)

SHAPES = ("box", "sphere", "cylinder", "mesh")
_PRIMITIVE_KEYS = ("shape", "size", "mass", "com")
_MESH_KEYS = ("shape", "file", "mass", "scale", "com")


# --------------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------------
def _is_number(value: Any) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def _positive(value: Any, what: str) -> float:
    """Return ``value`` as a float, or raise ObjectError unless it is a positive finite number."""
    if not _is_number(value):
        raise ObjectError(f"{what} must be a positive finite number, got {value!r} ({type(value).__name__})")
    x = float(value)
    if not math.isfinite(x) or x <= 0.0:
        raise ObjectError(f"{what} must be a positive finite number, got {value!r}")
    return x


def _vector3(value: Any, what: str) -> np.ndarray:
    """Return ``value`` as a read-only finite (3,) float array, or raise ObjectError."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise ObjectError(f"{what} must be a list of 3 finite numbers [x, y, z] in metres, got {value!r}")
    items = list(np.asarray(value, dtype=object).ravel()) if isinstance(value, np.ndarray) else list(value)
    if len(items) != 3 or not all(_is_number(v) for v in items):
        raise ObjectError(f"{what} must be a list of 3 finite numbers [x, y, z] in metres, got {value!r}")
    v = np.array([float(x) for x in items])
    if not np.all(np.isfinite(v)):
        raise ObjectError(f"{what} must be a list of 3 finite numbers [x, y, z] in metres, got {value!r}")
    v.flags.writeable = False
    return v


def _points(p: Any, what: str = "point") -> tuple[np.ndarray, bool]:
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


def _unit_rows(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Normalize the rows of ``v`` (k, 3); rows of (near) zero length become ``fallback``."""
    s = np.max(np.abs(v), axis=1)  # scale first: squaring tiny components would lose precision
    w = v / np.where(s > 0.0, s, 1.0)[:, None]
    n = np.linalg.norm(w, axis=1)
    return np.where(s[:, None] > 0.0, w / np.where(n > 0.0, n, 1.0)[:, None], fallback)


def _shift_inertia(I_G: np.ndarray, mass: float, d: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: inertia about point G + d of a body whose inertia about its COM G is I_G."""
    return I_G + mass * (float(d @ d) * np.eye(3) - np.outer(d, d))


# --------------------------------------------------------------------------------------------------
# base class
# --------------------------------------------------------------------------------------------------
class Shape(ABC):
    """Common interface of the objects a hand grasps; all quantities are in the shape frame O.

    Subclasses are frozen dataclasses with a ``mass`` [kg] and a ``com_O`` (3,) [m]. The inertia
    ``inertia_O`` is that of the shape filled with uniform density, taken about ``com_O`` (by the
    parallel-axis theorem when ``com_O`` is not the volume centroid) and expressed in O's axes.
    """

    shape: ClassVar[str]
    mass: float
    com_O: np.ndarray

    # ---- per-shape geometry (batched, (k, 3) -> (k,) / (k, 3)) ----
    @abstractmethod
    def _sd(self, P: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _project(self, P: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _normal(self, P: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _centroid_inertia_unit_mass(self) -> np.ndarray:
        """Inertia [m²] per kg of the uniform-density shape about its volume centroid."""

    @abstractmethod
    def _centroid(self) -> np.ndarray: ...

    @abstractmethod
    def as_trimesh(self) -> trimesh.Trimesh:
        """Return a triangle mesh of the shape in O [m] (primitives are tessellated), e.g. for viewers."""

    @abstractmethod
    def _geometry_dict(self) -> dict[str, Any]: ...

    @property
    @abstractmethod
    def volume(self) -> float:
        """Volume [m³]."""

    @property
    @abstractmethod
    def bounding_radius(self) -> float:
        """Radius [m] of the smallest sphere centred on O's origin that contains the shape."""

    # ---- common validation of mass / com ----
    def _init_mass_com(self) -> None:
        object.__setattr__(self, "mass", _positive(self.mass, f"{self.shape} mass [kg]"))
        if self.com_O is None:
            com = _readonly(self._centroid())
        else:
            com = _vector3(self.com_O, f"{self.shape} com [m]")
            outside = self._outside_hull(com)
            if outside > COM_OUTSIDE_TOL:
                hull = " (its convex hull)" if self.shape == "mesh" else ""
                raise ObjectError(
                    f"{self.shape} com = {np.round(com, 6).tolist()} m lies {outside / M_PER_MM:.1f} mm outside "
                    f"the {self.shape}{hull}; the centre of mass of a solid lies within its convex hull, so "
                    f"give com inside the object (shape frame O [m]) or omit it for the volume centroid"
                )
        object.__setattr__(self, "com_O", com)

    def _outside_hull(self, p_OQ: np.ndarray) -> float:
        """How far [m] the point Q (3,) lies outside the shape's convex hull (0 inside or on it).

        Box, sphere and cylinder are convex: their signed distance; a mesh overrides this with its hull.
        """
        return max(float(self._sd(np.asarray(p_OQ, dtype=float).reshape(1, 3))[0]), 0.0)

    # ---- public queries ----
    def signed_distance(self, p_OQ: Any) -> float | np.ndarray:
        """Signed distance [m] from point(s) Q to the surface: negative inside, positive outside.

        Args:
            p_OQ: a point (3,) or points (k, 3) in O [m].

        Returns:
            A float for one point, a read-only (k,) array for k points.
        """
        P, single = _points(p_OQ, "p_OQ")
        d = self._sd(P)  # (k,)
        return float(d[0]) if single else _readonly(d)

    def project(self, p_OQ: Any) -> np.ndarray:
        """Closest surface point(s) p_OS [m] to point(s) Q, (3,) or (k, 3) like the input.

        Points equidistant from several faces (on a medial surface inside the shape) go to one of them.
        """
        P, single = _points(p_OQ, "p_OQ")
        S = self._project(P)  # (k, 3)
        return _readonly(S[0] if single else S)

    def normal_at(self, p_OQ: Any) -> np.ndarray:
        """Outward unit normal(s) n_O, (3,) or (k, 3), at the projection of point(s) Q onto the surface.

        Off the surface this is the gradient of :meth:`signed_distance` (where that is differentiable;
        at a face point it is the face's normal). On the surface (within ``ON_SURFACE_TOL``) at an edge
        or corner, where the gradient is undefined, it is the normalized mean of the distinct normals of
        the faces meeting there (a box corner gets (±1, ±1, ±1)/√3); inside on a medial surface,
        likewise the mean over the nearest faces, except that a tie between two opposite faces (a
        box's or cylinder's mid-plane) goes to the face on the + side. Contacts should lie on faces,
        where there is no ambiguity.
        """
        P, single = _points(p_OQ, "p_OQ")
        n = self._normal(P)  # (k, 3)
        return _readonly(n[0] if single else n)

    def check_contacts(
        self, p_OC: Any, tol: float = DEFAULT_CONTACT_TOL, names: Sequence[str] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Project contact points onto the surface and return them with their outward normals.

        Args:
            p_OC: contact points C_i in O [m], (n, 3) (a single (3,) point is taken as n = 1).
            tol: how far [m] a contact may lie from the surface; default ``DEFAULT_CONTACT_TOL``.
            names: optional finger names, one per contact, used in error messages.

        Returns:
            ``(p_OS, n_O)``: the projected points (n, 3) [m] and the outward unit normals (n, 3) at them,
            both read-only.

        Raises:
            ObjectError: a contact is farther than ``tol`` from the surface (the message names every
                such contact by index and finger, with its distance in mm and the tolerance), or the
                inputs are malformed.
        """
        tol = _positive(tol, "contact tolerance tol [m]")
        P, _ = _points(p_OC, "p_OC")  # (n, 3)
        if names is not None:
            names = list(names)
            if len(names) != len(P):
                raise ObjectError(f"names has {len(names)} entries {names!r} but p_OC has {len(P)} contacts")
        d = self._sd(P)  # (n,)
        bad = np.flatnonzero(np.abs(d) > tol)
        if bad.size:
            lines = []
            for i in bad:
                who = f"contact {i}" + (f" ({names[i]!r})" if names is not None else "")
                side = "outside" if d[i] > 0 else "inside"
                lines.append(
                    f"{who} at p_OC = {np.round(P[i], 6).tolist()} m is {abs(d[i]) / M_PER_MM:.1f} mm "
                    f"{side} the {self.shape} surface"
                )
            raise ObjectError(
                "; ".join(lines) + f"; contacts must lie within tol = {tol / M_PER_MM:.1f} mm of the surface"
            )
        S = self._project(P)  # (n, 3)
        n = self._normal(S)  # (n, 3)
        return _readonly(S), _readonly(n)

    @property
    def inertia_O(self) -> np.ndarray:
        """Rotational inertia [kg·m²] (3, 3) about ``com_O``, in O axes, of the uniform-density shape."""
        I_G = self.mass * self._centroid_inertia_unit_mass()
        return _readonly(_shift_inertia(I_G, self.mass, np.asarray(self.com_O) - self._centroid()))

    # ---- serialization ----
    def to_dict(self) -> dict[str, Any]:
        """Return the job-file form, e.g. ``{'shape': 'box', 'size': [x, y, z], 'mass': m, 'com': [..]}``.

        ``com`` is always written (the derived centroid when none was given); a mesh's ``file`` is its
        absolute path. ``object_from_dict(shape.to_dict()) == shape``.
        """
        d: dict[str, Any] = {"shape": self.shape}
        d.update(self._geometry_dict())
        d["mass"] = float(self.mass)
        d["com"] = [float(x) for x in self.com_O]
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None = None) -> Shape:
        """Build a shape from its job-file dict; see :func:`object_from_dict`.

        Called on a subclass (``Box.from_dict``) it also checks that ``d['shape']`` names that subclass.
        """
        obj = object_from_dict(d, base_dir=base_dir)
        if cls is not Shape and not isinstance(obj, cls):
            raise ObjectError(
                f"{cls.__name__}.from_dict got shape {d.get('shape')!r}; expected {cls.shape!r}"
            )
        return obj

    def __setstate__(self, state: dict[str, Any]) -> None:
        # unpickling (e.g. on a Dask worker) restores arrays writeable; keep com_O read-only
        self.__dict__.update(state)
        self.__dict__["com_O"] = _readonly(state["com_O"])

    # ---- equality by value ----
    def _key(self) -> tuple[Any, ...]:
        return (type(self), tuple(sorted((k, repr(v)) for k, v in self.to_dict().items())))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Shape):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())


# --------------------------------------------------------------------------------------------------
# box
# --------------------------------------------------------------------------------------------------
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
        size = tuple(_positive(v, f"box size {self.size!r}: each length [m]") for v in items)
        object.__setattr__(self, "size", size)
        self._init_mass_com()

    @property
    def _h(self) -> np.ndarray:
        return 0.5 * np.asarray(self.size)  # (3,) half extents

    def _sd(self, P: np.ndarray) -> np.ndarray:
        q = np.abs(P) - self._h  # (k, 3)
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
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
        sd = self._sd(P)
        sign = np.where(P >= 0.0, 1.0, -1.0)
        # off the surface, outside: the gradient (P - S)/|P - S|
        n_out = _unit_rows(P - np.clip(P, -h, h), np.array([0.0, 0.0, 1.0]))
        # on the surface or inside: faces at (or tied for) the largest q
        active = q >= (q.max(axis=1, keepdims=True) - ON_SURFACE_TOL)
        n_in = _unit_rows(active * sign, np.array([0.0, 0.0, 1.0]))
        return np.where((sd > ON_SURFACE_TOL)[:, None], n_out, n_in)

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


# --------------------------------------------------------------------------------------------------
# sphere
# --------------------------------------------------------------------------------------------------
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

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive(self.radius, "sphere size (radius) [m]"))
        self._init_mass_com()

    def _sd(self, P: np.ndarray) -> np.ndarray:
        return np.linalg.norm(P, axis=1) - self.radius

    def _project(self, P: np.ndarray) -> np.ndarray:
        return self.radius * _unit_rows(P, np.array([0.0, 0.0, 1.0]))

    def _normal(self, P: np.ndarray) -> np.ndarray:
        return _unit_rows(P, np.array([0.0, 0.0, 1.0]))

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


# --------------------------------------------------------------------------------------------------
# cylinder
# --------------------------------------------------------------------------------------------------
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

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive(self.radius, "cylinder radius [m]"))
        object.__setattr__(self, "length", _positive(self.length, "cylinder length [m]"))
        self._init_mass_com()

    def _parts(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        rho = np.hypot(P[:, 0], P[:, 1])  # (k,)
        u = _unit_rows(np.column_stack([P[:, 0], P[:, 1], np.zeros(len(P))]), np.array([1.0, 0.0, 0.0]))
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
        n_out = _unit_rows(P - self._clamp(P), np.array([0.0, 0.0, 1.0]))
        e_cap = np.outer(np.where(P[:, 2] >= 0.0, 1.0, -1.0), [0.0, 0.0, 1.0])
        qmax = np.maximum(qs, qc)
        side_on = (qs >= qmax - ON_SURFACE_TOL)[:, None]
        cap_on = (qc >= qmax - ON_SURFACE_TOL)[:, None]
        n_in = _unit_rows(side_on * u + cap_on * e_cap, np.array([0.0, 0.0, 1.0]))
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


# --------------------------------------------------------------------------------------------------
# mesh
# --------------------------------------------------------------------------------------------------
def _closest_on_triangles(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Closest points on each triangle to each point (Ericson, Real-Time Collision Detection §5.1.5).

    Args:
        P: points (k, 3).
        A: first vertices of the m triangles (m, 3).
        B: second vertices (m, 3).
        C: third vertices (m, 3).

    Returns:
        (k, m, 3) closest points.
    """
    P = P[:, None, :]  # (k, 1, 3)
    ab, ac = B - A, C - A  # (m, 3)
    ap, bp, cp = P - A, P - B, P - C  # (k, m, 3)
    d1, d2 = np.einsum("kmi,mi->km", ap, ab), np.einsum("kmi,mi->km", ap, ac)
    d3, d4 = np.einsum("kmi,mi->km", bp, ab), np.einsum("kmi,mi->km", bp, ac)
    d5, d6 = np.einsum("kmi,mi->km", cp, ab), np.einsum("kmi,mi->km", cp, ac)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2

    def safe_div(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a / np.where(b != 0.0, b, 1.0)

    # interior (the last case of Ericson's test order); earlier cases overwrite it below, in reverse order
    denom = va + vb + vc
    v, w = safe_div(vb, denom), safe_div(vc, denom)
    Q = A + ab * v[..., None] + ac * w[..., None]
    # edge BC
    e_bc = (va <= 0.0) & (d4 - d3 >= 0.0) & (d5 - d6 >= 0.0)
    t = safe_div(d4 - d3, (d4 - d3) + (d5 - d6))
    Q = np.where(e_bc[..., None], B + (C - B) * t[..., None], Q)
    # edge AC
    e_ac = (vb <= 0.0) & (d2 >= 0.0) & (d6 <= 0.0)
    t = safe_div(d2, d2 - d6)
    Q = np.where(e_ac[..., None], A + ac * t[..., None], Q)
    # vertex C
    Q = np.where(((d6 >= 0.0) & (d5 <= d6))[..., None], np.broadcast_to(C, Q.shape), Q)
    # edge AB
    e_ab = (vc <= 0.0) & (d1 >= 0.0) & (d3 <= 0.0)
    t = safe_div(d1, d1 - d3)
    Q = np.where(e_ab[..., None], A + ab * t[..., None], Q)
    # vertex B
    Q = np.where(((d3 >= 0.0) & (d4 <= d3))[..., None], np.broadcast_to(B, Q.shape), Q)
    # vertex A
    Q = np.where(((d1 <= 0.0) & (d2 <= 0.0))[..., None], np.broadcast_to(A, Q.shape), Q)
    return Q


def _winding_numbers(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Generalized winding numbers (k,) of a closed, outward-oriented triangle soup around points P.

    ≈1 inside, ≈0 outside (Jacobson et al. 2013; solid angles by Van Oosterom & Strackee 1983).
    """
    a, b, c = A - P[:, None, :], B - P[:, None, :], C - P[:, None, :]  # (k, m, 3)
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("kmi,kmi->km", a, np.cross(b, c))
    dot = lambda x, y: np.einsum("kmi,kmi->km", x, y)  # noqa: E731
    den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb
    return np.sum(2.0 * np.arctan2(det, den), axis=1) / (4.0 * math.pi)


@dataclass(frozen=True, eq=False)
class Mesh(Shape):
    """A solid bounded by a triangle mesh file (OBJ, STL, PLY, ... anything trimesh loads).

    The file's coordinates times ``scale`` are O coordinates in metres (``scale=0.001`` for a file in
    millimetres). A file holding several bodies is concatenated into one mesh.

    Attributes:
        file: path of the mesh file; a relative path is taken against the current directory here (job
            files go through :func:`object_from_dict`, which resolves against the job file's folder).
            Stored as an absolute :class:`~pathlib.Path`.
        mass: [kg], default ``DEFAULT_MASS``.
        com_O: centre of mass in O [m]; default trimesh's ``center_mass`` (the volume centroid), which
            needs a watertight mesh.
        scale: positive factor from file units to metres, default 1.

    The inside test uses the generalized winding number, which is robust to small holes; ``volume`` and
    ``inertia_O`` need a watertight mesh and raise ObjectError otherwise.
    """

    shape: ClassVar[str] = "mesh"
    file: Any
    mass: float = DEFAULT_MASS
    com_O: Any = None
    scale: float = 1.0
    _mesh: trimesh.Trimesh = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.file, str | os.PathLike) or str(self.file) == "":
            raise ObjectError(f"mesh file must be a path to an OBJ/STL/PLY file, got {self.file!r}")
        path = Path(os.path.expanduser(os.fspath(self.file))).absolute()
        object.__setattr__(self, "file", path)
        object.__setattr__(self, "scale", _positive(self.scale, f"mesh scale of {path}"))
        if not path.is_file():
            raise ObjectError(f"mesh file {str(path)!r} does not exist (or is not a file)")
        accepted = f"accepted formats are {', '.join(MESH_FORMATS)}"
        kind = path.suffix.lstrip(".").lower()
        if kind not in trimesh.available_formats():
            raise ObjectError(
                f"cannot read mesh file {str(path)!r}: {path.suffix or 'no suffix'} is not a mesh file type; "
                f"{accepted} (by file suffix)"
            )
        try:
            mesh = trimesh.load(path, force="mesh", process=True)
        except Exception as exc:  # trimesh raises many types for unreadable files
            # Bytes that are neither binary nor text mesh data end in a decoding error, or in trimesh
            # reaching for an optional charset detector: say what is wrong with the file, not that.
            undecodable = isinstance(exc, UnicodeDecodeError | ImportError)
            detail = "its bytes are not mesh data" if undecodable else f"{type(exc).__name__}: {exc}"
            raise ObjectError(
                f"cannot read mesh file {str(path)!r}: not a valid {kind.upper()} triangle mesh ({detail}); "
                f"{accepted}"
            ) from None
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            raise ObjectError(f"mesh file {str(path)!r} contains no triangles; a triangle mesh is required")
        mesh = mesh.copy()
        mesh.apply_scale(self.scale)
        mesh.update_faces(mesh.area_faces > DEGENERATE_AREA)
        mesh.remove_unreferenced_vertices()
        if len(mesh.faces) == 0:
            raise ObjectError(f"mesh file {str(path)!r} has only degenerate (zero-area) triangles")
        if mesh.is_watertight and mesh.volume < 0.0:
            mesh.invert()  # inward-facing triangles: make the normals point out
        object.__setattr__(self, "_mesh", mesh)
        if self.com_O is None and not mesh.is_watertight:
            raise ObjectError(
                f"mesh file {str(path)!r} is not watertight, so its centre of mass cannot be derived; "
                f"give com: [x, y, z] [m] explicitly or repair the mesh"
            )
        self._init_mass_com()

    def _outside_hull(self, p_OQ: np.ndarray) -> float:
        hull = self._mesh.convex_hull
        n = np.asarray(hull.face_normals)  # (f, 3) outward unit normals
        v = np.asarray(hull.vertices)[np.asarray(hull.faces)[:, 0]]  # (f, 3) a vertex of each face
        return max(float(np.max(np.einsum("ij,ij->i", n, np.asarray(p_OQ) - v))), 0.0)

    def _require_watertight(self, what: str) -> None:
        if not self._mesh.is_watertight:
            raise ObjectError(
                f"{what} of mesh {str(self.file)!r} needs a watertight mesh; this one has holes"
            )

    def _query(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
        """Closest points S (k, 3), unsigned distances (k,), signs (k,), near-face index sets per point."""
        V, F = self._mesh.vertices, self._mesh.faces
        A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]  # (m, 3)
        m = len(F)
        block = max(1, MESH_QUERY_BLOCK // m)
        S = np.empty_like(P)
        dist = np.empty(len(P))
        sign = np.empty(len(P))
        near: list[np.ndarray] = []
        for i0 in range(0, len(P), block):
            Pb = P[i0 : i0 + block]
            Q = _closest_on_triangles(Pb, A, B, C)  # (kb, m, 3)
            d = np.linalg.norm(Q - Pb[:, None, :], axis=2)  # (kb, m)
            j = np.argmin(d, axis=1)
            rows = np.arange(len(Pb))
            S[i0 : i0 + block] = Q[rows, j]
            dist[i0 : i0 + block] = d[rows, j]
            w = _winding_numbers(Pb, A, B, C)
            sign[i0 : i0 + block] = np.where(w > 0.5, -1.0, 1.0)
            dmin = d[rows, j][:, None]
            near.extend(np.flatnonzero(r) for r in d <= dmin + ON_SURFACE_TOL)
        return S, dist, sign, near

    def _sd(self, P: np.ndarray) -> np.ndarray:
        _, dist, sign, _ = self._query(P)
        return sign * dist

    def _project(self, P: np.ndarray) -> np.ndarray:
        return self._query(P)[0]

    def _normal(self, P: np.ndarray) -> np.ndarray:
        S, dist, sign, near = self._query(P)
        n = sign[:, None] * _unit_rows(P - S, np.array([0.0, 0.0, 1.0]))
        face_normals = self._mesh.face_normals
        for i in np.flatnonzero(dist <= ON_SURFACE_TOL):
            distinct = np.unique(np.round(face_normals[near[i]], 9), axis=0)
            n[i] = _unit_rows(distinct.sum(axis=0)[None, :], np.array([0.0, 0.0, 1.0]))[0]
        return n

    def _centroid(self) -> np.ndarray:
        self._require_watertight("the volume centroid")
        return np.asarray(self._mesh.center_mass, dtype=float)

    def _centroid_inertia_unit_mass(self) -> np.ndarray:
        self._require_watertight("the inertia")
        # trimesh's moment_inertia is about center_mass for density mesh.density (mass = density·volume)
        return np.asarray(self._mesh.moment_inertia, dtype=float) / float(self._mesh.mass)

    @property
    def volume(self) -> float:
        """Enclosed volume [m³] (watertight meshes only)."""
        self._require_watertight("the volume")
        return float(self._mesh.volume)

    @property
    def bounding_radius(self) -> float:
        """Largest distance [m] from O's origin to a vertex."""
        return float(np.max(np.linalg.norm(self._mesh.vertices, axis=1)))

    @property
    def is_watertight(self) -> bool:
        """Whether the mesh is closed (every edge shared by exactly two triangles)."""
        return bool(self._mesh.is_watertight)

    def as_trimesh(self) -> trimesh.Trimesh:
        """Return a copy of the loaded mesh, scaled to metres, in O."""
        return self._mesh.copy()

    def _geometry_dict(self) -> dict[str, Any]:
        return {"file": str(self.file), "scale": float(self.scale)}


# --------------------------------------------------------------------------------------------------
# dicts (job files)
# --------------------------------------------------------------------------------------------------
def _check_keys(d: Mapping[str, Any], accepted: tuple[str, ...], shape: str) -> None:
    unknown = [k for k in d if k not in accepted]
    if unknown:
        raise ObjectError(
            f"unknown key(s) {unknown!r} in {shape} object; accepted keys: {', '.join(accepted)}"
        )


def object_from_dict(d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None = None) -> Shape:
    """Build a shape from its job-file dict.

    Accepted forms (``mass`` [kg] and ``com`` [m] optional everywhere)::

        {shape: box, size: [x, y, z], mass: 0.2, com: [x, y, z]}
        {shape: sphere, size: r}
        {shape: cylinder, size: [radius, length]}
        {shape: mesh, file: PATH, mass: 0.3, scale: 0.001}

    Args:
        d: the dict.
        base_dir: folder a relative mesh ``file`` is resolved against (the job file's folder). Only when
            it is None is a relative path taken against the current directory.

    Raises:
        ObjectError: unknown shape or keys, wrong size length or type, non-positive or non-finite
            size/mass/scale, non-finite com, missing/unreadable/empty mesh, or a non-watertight mesh
            without an explicit com.
    """
    if not isinstance(d, Mapping):
        raise ObjectError(f"an object must be a mapping like {{shape: box, size: [x, y, z]}}, got {d!r}")
    shape = d.get("shape")
    if shape not in SHAPES:
        raise ObjectError(f"unknown object shape {shape!r}; shapes are: {', '.join(SHAPES)}")
    mass = d.get("mass", DEFAULT_MASS)
    com = d.get("com")
    if shape == "mesh":
        _check_keys(d, _MESH_KEYS, shape)
        if "file" not in d:
            raise ObjectError("mesh object needs a file: PATH (OBJ/STL/PLY)")
        file = d["file"]
        if not isinstance(file, str | os.PathLike) or str(file) == "":
            raise ObjectError(f"mesh file must be a path string, got {file!r}")
        return Mesh(resolve_mesh_path(file, base_dir), mass=mass, com_O=com, scale=d.get("scale", 1.0))
    _check_keys(d, _PRIMITIVE_KEYS, shape)
    if "size" not in d:
        accepted = {"box": "[x, y, z]", "sphere": "r", "cylinder": "[radius, length]"}[shape]
        raise ObjectError(f"{shape} object needs size: {accepted} [m]")
    size = d["size"]
    if shape == "box":
        return Box(size, mass=mass, com_O=com)
    if shape == "sphere":
        if isinstance(size, Sequence) and not isinstance(size, str) and len(size) == 1:
            size = size[0]
        if not _is_number(size):
            raise ObjectError(f"sphere size must be the radius r [m] (one number), got {size!r}")
        return Sphere(size, mass=mass, com_O=com)
    # cylinder
    if isinstance(size, str | bytes) or not isinstance(size, Sequence | np.ndarray) or len(size) != 2:
        raise ObjectError(f"cylinder size must be [radius, length] in metres, got {size!r}")
    return Cylinder(size[0], size[1], mass=mass, com_O=com)


def resolve_mesh_path(file: str | os.PathLike[str], base_dir: str | os.PathLike[str] | None = None) -> Path:
    """The path a job's mesh ``file`` names: ``~`` expanded, a relative path taken against ``base_dir``.

    Only when ``base_dir`` is None is a relative path left relative (to the current directory).
    """
    path = Path(os.path.expanduser(os.fspath(file)))
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    return path
