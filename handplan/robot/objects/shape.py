"""The interface every object shape shares, and the job-file form that builds one.

:class:`Shape` is the base of :class:`~handplan.robot.objects.primitives.Box`, ``Sphere``, ``Cylinder``
and :class:`~handplan.robot.objects.mesh.Mesh`: the public queries (signed distance, projection,
normals, contact checks), the mass properties, equality by value and ``to_dict()``.
:func:`object_from_dict` builds a shape from its job-file dict: each concrete shape registers under its
name (``Box.shape == "box"``) when its class is defined and parses its own keys (``_from_spec``), so this
module needs no import of the shapes below it.
"""

from __future__ import annotations

import os
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np
import trimesh

from handplan.core._arrays import readonly as _readonly
from handplan.errors import ObjectError
from handplan.robot.objects._validate import points, positive, vector3

__all__ = [
    "DEFAULT_CONTACT_TOL",
    "DEFAULT_MASS",
    "SHAPES",
    "Shape",
    "object_from_dict",
    "row_max",
    "row_norms",
    "unit_rows",
]

DEFAULT_MASS = 0.1  # [kg] mass of an object when none is given: a typical small hand-held object
DEFAULT_CONTACT_TOL = 1e-3  # [m] how far a contact may be from the surface in check_contacts
ON_SURFACE_TOL = 1e-9  # [m] a point this close to the surface (or to an edge) counts as on it
M_PER_MM = 1e-3  # [m/mm]
COM_OUTSIDE_TOL = 1e-6  # [m] a given com may lie this far outside the shape (rounding), no farther

SHAPES = ("box", "sphere", "cylinder", "mesh")  # the job file's shape names, in the order messages list them
_CLASSES: dict[str, type[Shape]] = {}  # shape name -> class, filled as the classes are defined


def row_norms(v: np.ndarray) -> np.ndarray:
    """(k,) Euclidean norms of the rows of ``v`` (k, 3), as ``np.linalg.norm(v, axis=1)`` gives them.

    Column by column: numpy's reductions along an axis of length 3 cost several times the arithmetic
    (the candidates' surface queries run on ~10⁴ points at a time).
    """
    x, y, z = v[:, 0], v[:, 1], v[:, 2]
    return np.sqrt(x * x + y * y + z * z)


def row_max(v: np.ndarray) -> np.ndarray:
    """(k,) the largest entry of each row of ``v`` (k, 3), as ``v.max(axis=1)`` (column by column)."""
    return np.maximum(np.maximum(v[:, 0], v[:, 1]), v[:, 2])


def unit_rows(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Normalize the rows of ``v`` (k, 3); rows of (near) zero length become ``fallback``."""
    s = row_max(np.abs(v))  # scale first: squaring tiny components would lose precision
    w = v / np.where(s > 0.0, s, 1.0)[:, None]
    n = row_norms(w)
    return np.where(s[:, None] > 0.0, w / np.where(n > 0.0, n, 1.0)[:, None], fallback)


def _shift_inertia(I_G: np.ndarray, mass: float, d: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: inertia about point G + d of a body whose inertia about its COM G is I_G."""
    return I_G + mass * (float(d @ d) * np.eye(3) - np.outer(d, d))


class Shape(ABC):
    """Common interface of the objects a hand grasps; all quantities are in the shape frame O.

    Subclasses are frozen dataclasses with a ``mass`` [kg] and a ``com_O`` (3,) [m]. The inertia
    ``inertia_O`` is that of the shape filled with uniform density, taken about ``com_O`` (by the
    parallel-axis theorem when ``com_O`` is not the volume centroid) and expressed in O's axes.
    """

    shape: ClassVar[str]
    mass: float
    com_O: np.ndarray

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Register a concrete shape under its job-file name (``shape: box``) for :func:`object_from_dict`."""
        super().__init_subclass__(**kwargs)
        name = cls.__dict__.get("shape")
        if name is not None:
            assert name in SHAPES and name not in _CLASSES, f"shape {name!r} must be one of {SHAPES}, once"
            _CLASSES[name] = cls

    @classmethod
    @abstractmethod
    def _from_spec(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None) -> Shape:
        """Build the shape from its job-file dict ``d`` (``d['shape']`` is this class's name)."""

    @classmethod
    def _check_keys(cls, d: Mapping[str, Any], accepted: tuple[str, ...]) -> None:
        unknown = [k for k in d if k not in accepted]
        if unknown:
            raise ObjectError(
                f"unknown key(s) {unknown!r} in {cls.shape} object; accepted keys: {', '.join(accepted)}"
            )

    # ---- per-shape geometry (batched, (k, 3) -> (k,) / (k, 3)) ----
    @abstractmethod
    def _sd(self, P: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _project(self, P: np.ndarray) -> np.ndarray: ...

    @abstractmethod
    def _normal(self, P: np.ndarray) -> np.ndarray: ...

    def _closest(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(S, n, sd) of points P (k, 3): the projections, the normals at them and the signed distances.

        A shape may compute the three in one pass (the box does); this default asks for each.
        """
        S = self._project(P)
        return S, self._normal(S), self._sd(P)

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
        object.__setattr__(self, "mass", positive(self.mass, f"{self.shape} mass [kg]"))
        if self.com_O is None:
            com = _readonly(self._centroid())
        else:
            com = vector3(self.com_O, f"{self.shape} com [m]")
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
        P, single = points(p_OQ, "p_OQ")
        d = self._sd(P)  # (k,)
        return float(d[0]) if single else _readonly(d)

    def project(self, p_OQ: Any) -> np.ndarray:
        """Closest surface point(s) p_OS [m] to point(s) Q, (3,) or (k, 3) like the input.

        Points equidistant from several faces (on a medial surface inside the shape) go to one of them.
        """
        P, single = points(p_OQ, "p_OQ")
        S = self._project(P)  # (k, 3)
        return _readonly(S[0] if single else S)

    def closest(self, p_OQ: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p_OS, n_O, d): :meth:`project`, :meth:`normal_at` and :meth:`signed_distance` of point(s) Q at once.

        Shaped as those methods return them ((3,), (3,), float for one point; (k, 3), (k, 3), (k,) for k);
        read-only. The normal is the one at the projection S.
        """
        P, single = points(p_OQ, "p_OQ")
        S, n, d = self._closest(P)
        if single:
            return _readonly(S[0]), _readonly(n[0]), float(d[0])  # type: ignore[return-value]
        return _readonly(S), _readonly(n), _readonly(d)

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
        P, single = points(p_OQ, "p_OQ")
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
        tol = positive(tol, "contact tolerance tol [m]")
        P, _ = points(p_OC, "p_OC")  # (n, 3)
        if names is not None:
            names = list(names)
            if len(names) != len(P):
                raise ObjectError(f"names has {len(names)} entries {names!r} but p_OC has {len(P)} contacts")
        # (n, 3), (n, 3), (n,): one pass where the shape has one (a mesh: 2 queries)
        S, n, d = self._closest(P)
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
    return _CLASSES[shape]._from_spec(d, base_dir)
