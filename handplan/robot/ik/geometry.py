"""The object's collision geometry for the Drake hand model, and the one shape → collision-geometry converter.

:class:`CollisionGeometry` is a frozen dataclass of tuples, so it compares and hashes by value (the model
cache's key). :func:`as_collision_geometry` is the only conversion from a :mod:`handplan.robot.objects`
shape: the planner, the search and the candidates all check against what it returns.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from handplan.errors import GraspError

__all__ = ["SHAPE_KINDS", "CollisionGeometry", "as_collision_geometry"]

SHAPE_KINDS = ("box", "sphere", "cylinder", "convex")


@dataclass(frozen=True)
class CollisionGeometry:
    """Collision geometry of the object, expressed in the object frame O.

    Attributes:
        kind: ``"box"`` (size = full lengths x, y, z [m]), ``"sphere"`` (size = (radius,) [m]),
            ``"cylinder"`` (size = (radius, length) [m], axis along the shape's z) or ``"convex"``
            (``vertices`` (m, 3) [m]: the convex hull is used, e.g. of a triangle mesh).
        size: the shape's dimensions [m] (see ``kind``); empty for ``"convex"``.
        vertices: (m, 3) vertices of a convex shape [m] as a tuple of triples; empty otherwise.
        X_OG: pose of the shape frame G in O as a row-major 4x4 tuple of tuples (default identity).
    """

    kind: str
    size: tuple[float, ...] = ()
    vertices: tuple[tuple[float, float, float], ...] = ()
    X_OG: tuple[tuple[float, ...], ...] = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))

    def __post_init__(self) -> None:
        if self.kind not in SHAPE_KINDS:
            raise GraspError(
                f"unknown collision geometry kind {self.kind!r}; kinds are: {', '.join(SHAPE_KINDS)}"
            )
        expected = {"box": 3, "sphere": 1, "cylinder": 2, "convex": 0}[self.kind]
        if len(self.size) != expected:
            raise GraspError(f"collision geometry {self.kind!r} needs {expected} sizes, got {self.size!r}")
        if any(not (s > 0) for s in self.size):
            raise GraspError(f"collision geometry sizes must be positive [m], got {self.size!r}")
        if self.kind == "convex" and len(self.vertices) < 4:
            raise GraspError(f"a convex collision geometry needs >= 4 vertices, got {len(self.vertices)}")
        if np.asarray(self.X_OG, dtype=float).shape != (4, 4):
            raise GraspError(f"X_OG must be a 4x4 pose, got shape {np.asarray(self.X_OG).shape}")

    @classmethod
    def box(cls, lx: float, ly: float, lz: float, X_OG: ArrayLike | None = None) -> CollisionGeometry:
        """Make a box of full side lengths lx, ly, lz [m] centred at the shape frame."""
        return cls("box", (float(lx), float(ly), float(lz)), X_OG=_pose_tuple(X_OG))

    @classmethod
    def sphere(cls, radius: float, X_OG: ArrayLike | None = None) -> CollisionGeometry:
        """Make a sphere of the given radius [m] centred at the shape frame."""
        return cls("sphere", (float(radius),), X_OG=_pose_tuple(X_OG))

    @classmethod
    def cylinder(cls, radius: float, length: float, X_OG: ArrayLike | None = None) -> CollisionGeometry:
        """Make a cylinder of radius and length [m] along the shape frame's z axis, centred at its origin."""
        return cls("cylinder", (float(radius), float(length)), X_OG=_pose_tuple(X_OG))

    @classmethod
    def convex(cls, vertices: ArrayLike, X_OG: ArrayLike | None = None) -> CollisionGeometry:
        """Make the convex hull of (m, 3) vertices [m] (a mesh is checked as its convex hull)."""
        v = np.asarray(vertices, dtype=float).reshape(-1, 3)  # (m, 3)
        verts = tuple((float(x), float(y), float(z)) for x, y, z in v)
        return cls("convex", (), verts, X_OG=_pose_tuple(X_OG))

    def support(self, u_O: ArrayLike) -> float:
        """How far [m] the geometry reaches along a direction u (3,) in O: the largest p·u over its points."""
        u = np.asarray(u_O, dtype=float).reshape(3)
        X = np.asarray(self.X_OG, dtype=float)
        c = float(X[:3, 3] @ u)
        v = X[:3, :3].T @ u  # u in the geometry's frame G
        if self.kind == "box":
            return c + 0.5 * float(np.abs(v) @ np.asarray(self.size))
        if self.kind == "sphere":
            return c + self.size[0] * float(np.linalg.norm(v))
        if self.kind == "cylinder":
            r, length = self.size
            return c + r * float(np.hypot(v[0], v[1])) + 0.5 * length * abs(float(v[2]))
        return c + float(np.max(np.asarray(self.vertices) @ v))


def as_collision_geometry(obj: Any) -> CollisionGeometry | None:
    """Convert a :mod:`handplan.robot.objects` shape to a :class:`CollisionGeometry` (passes one or None through).

    Boxes, spheres and cylinders map one to one; a mesh is checked as its convex hull (the hull's vertices:
    Drake's ``Convex`` takes the hull of whatever it is given, and fewer vertices make a smaller cache key).
    """
    if obj is None or isinstance(obj, CollisionGeometry):
        return obj
    kind = getattr(obj, "shape", None)
    if kind == "box":
        return CollisionGeometry.box(*obj.size)
    if kind == "sphere":
        return CollisionGeometry.sphere(obj.radius)
    if kind == "cylinder":
        return CollisionGeometry.cylinder(obj.radius, obj.length)
    if kind == "mesh":
        return CollisionGeometry.convex(np.asarray(obj.hull_vertices_O, dtype=float))
    raise GraspError(
        f"cannot use {obj!r} as collision geometry; accepted: a handplan.robot.objects shape "
        f"({', '.join(('box', 'sphere', 'cylinder', 'mesh'))}) or a CollisionGeometry"
    )


def _pose_tuple(X: ArrayLike | None) -> tuple[tuple[float, ...], ...]:
    M = np.eye(4) if X is None else np.asarray(X, dtype=float)
    if M.shape != (4, 4):
        raise GraspError(f"a pose must be a 4x4 matrix, got shape {M.shape}")
    return tuple(tuple(map(float, row)) for row in M)
