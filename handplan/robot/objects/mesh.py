"""Triangle-mesh objects: :class:`Mesh`, a solid bounded by a mesh file (OBJ, STL, PLY, ...).

The file's coordinates times ``scale`` are O coordinates [m]. Distances use the closest point on every
triangle and the inside test the generalized winding number (:mod:`._mesh_kernels`), so no spatial index
(rtree) or ray engine (embree) is needed. That is exact but O(points × triangles): meant for meshes of up
to a few thousand triangles.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import trimesh

from handplan.core._arrays import readonly as _readonly
from handplan.errors import ObjectError
from handplan.robot.objects._mesh_kernels import closest_on_triangles, winding_numbers
from handplan.robot.objects._validate import positive
from handplan.robot.objects.shape import DEFAULT_MASS, ON_SURFACE_TOL, Shape, unit_rows

__all__ = ["MESH_FORMATS", "Mesh", "resolve_mesh_path"]

MESH_FORMATS = ("OBJ", "STL", "PLY", "OFF")  # the mesh file formats handplan documents (trimesh reads more)
MESH_QUERY_BLOCK = 2**20  # number of (point, triangle) pairs evaluated at once in mesh queries
DEGENERATE_AREA = 1e-18  # [m²] triangles with a smaller area are dropped from a mesh
_MESH_KEYS = ("shape", "file", "mass", "scale", "com")  # the keys of a mesh's job-file dict


FLAT_RATIO = 1e-9  # a mesh whose vertex cloud is this much thinner than it is long is flat (no volume) [-]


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

    @classmethod
    def _from_spec(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] | None) -> Mesh:
        cls._check_keys(d, _MESH_KEYS)
        if "file" not in d:
            raise ObjectError("mesh object needs a file: PATH (OBJ/STL/PLY)")
        file = d["file"]
        if not isinstance(file, str | os.PathLike) or str(file) == "":
            raise ObjectError(f"mesh file must be a path string, got {file!r}")
        return cls(
            resolve_mesh_path(file, base_dir),
            mass=d.get("mass", DEFAULT_MASS),
            com_O=d.get("com"),
            scale=d.get("scale", 1.0),
        )

    def __post_init__(self) -> None:
        if not isinstance(self.file, str | os.PathLike) or str(self.file) == "":
            raise ObjectError(f"mesh file must be a path to an OBJ/STL/PLY file, got {self.file!r}")
        path = Path(os.path.expanduser(os.fspath(self.file))).absolute()
        object.__setattr__(self, "file", path)
        object.__setattr__(self, "scale", positive(self.scale, f"mesh scale of {path}"))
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
            mesh = trimesh.load(path, force="mesh", process=False)  # processing drops non-finite vertices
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
        if not np.all(np.isfinite(mesh.vertices)):
            bad = int(np.count_nonzero(~np.isfinite(np.asarray(mesh.vertices)).all(axis=1)))
            raise ObjectError(
                f"mesh file {str(path)!r} has {bad} vertex(es) with a NaN or infinite coordinate; every vertex "
                "must be finite"
            )
        mesh = mesh.copy()
        mesh.process()  # as trimesh.load(process=True): duplicate vertices merged
        mesh.apply_scale(self.scale)
        mesh.update_faces(mesh.area_faces > DEGENERATE_AREA)
        mesh.remove_unreferenced_vertices()
        if len(mesh.faces) == 0:
            raise ObjectError(f"mesh file {str(path)!r} has only degenerate (zero-area) triangles")
        V = np.asarray(mesh.vertices)
        spread = np.linalg.svd(V - V.mean(axis=0), compute_uv=False)  # (3,) extents of the vertex cloud
        if spread[2] <= FLAT_RATIO * spread[0]:
            raise ObjectError(
                f"mesh file {str(path)!r} is flat (all its vertices lie in one plane, or on one line): a grasped "
                "object needs a body with volume"
            )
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
            Q = closest_on_triangles(Pb, A, B, C)  # (kb, m, 3)
            d = np.linalg.norm(Q - Pb[:, None, :], axis=2)  # (kb, m)
            j = np.argmin(d, axis=1)
            rows = np.arange(len(Pb))
            S[i0 : i0 + block] = Q[rows, j]
            dist[i0 : i0 + block] = d[rows, j]
            w = winding_numbers(Pb, A, B, C)
            sign[i0 : i0 + block] = np.where(w > 0.5, -1.0, 1.0)
            dmin = d[rows, j][:, None]
            near.extend(np.flatnonzero(r) for r in d <= dmin + ON_SURFACE_TOL)
        return S, dist, sign, near

    def _sd(self, P: np.ndarray) -> np.ndarray:
        _, dist, sign, _ = self._query(P)
        return sign * dist

    def _project(self, P: np.ndarray) -> np.ndarray:
        return self._query(P)[0]

    def _closest(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_project`, :meth:`_normal` at the projection and :meth:`_sd` from two queries, not three."""
        S, dist, sign, _ = self._query(P)
        return S, self._normal(S), sign * dist

    def _normal(self, P: np.ndarray) -> np.ndarray:
        S, dist, sign, near = self._query(P)
        n = sign[:, None] * unit_rows(P - S, np.array([0.0, 0.0, 1.0]))
        face_normals = self._mesh.face_normals
        for i in np.flatnonzero(dist <= ON_SURFACE_TOL):
            distinct = np.unique(np.round(face_normals[near[i]], 9), axis=0)
            n[i] = unit_rows(distinct.sum(axis=0)[None, :], np.array([0.0, 0.0, 1.0]))[0]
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

    @property
    def hull_vertices_O(self) -> np.ndarray:
        """(h, 3) the vertices of the mesh's convex hull in O [m] (computed once: trimesh caches the hull)."""
        return _readonly(self._mesh.convex_hull.vertices)

    def _geometry_dict(self) -> dict[str, Any]:
        return {"file": str(self.file), "scale": float(self.scale)}


def resolve_mesh_path(file: str | os.PathLike[str], base_dir: str | os.PathLike[str] | None = None) -> Path:
    """The path a job's mesh ``file`` names: ``~`` expanded, a relative path taken against ``base_dir``.

    Only when ``base_dir`` is None is a relative path left relative (to the current directory).
    """
    path = Path(os.path.expanduser(os.fspath(file)))
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    return path
