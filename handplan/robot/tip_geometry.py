"""The shape a fingertip really touches with: its collision geometry against the modelled tip sphere.

The planner models a fingertip as a sphere of radius r about the tip frame's origin: a contact with
outward object normal n puts the tip centre at p + r·n. The collision geometry the IK keeps out of the
object is the finger's own (the tip link's, or the distal link's welded to it): on the Allegro it is
that sphere, but on a hand whose tip sphere was inscribed in a mesh's end (the Unitree Dex3-1) the
distal link's hull reaches past the sphere by up to 4 mm on the pad side and 7 mm sideways. When the
tip centre sits one radius from a flat face, the geometry penetrates the face by its *excess* along the
contact direction u = −n (in the tip frame T),

    e(u) = max_v (v · u) − r,      v the geometry's hull vertices in T,

so a contact whose direction has an excess beyond the penetration tolerance cannot be verified in that
tip orientation: IK must turn the distal link until the direction falls in the part of the tip where
e ≤ the tolerance (the *cap*), which its collision re-solve often fails to do (~110 ms per failure).

:func:`tip_points` reads each finger's tip geometry from the planner's Drake model (hull vertices of a
mesh or convex, a box's corners, points on spheres, cylinders and capsules), once per model;
:func:`tip_excess` evaluates e for batches of directions; :func:`cap_axis` gives the direction in T
about which a finger's cap lies (None for a round tip, whose cap is nearly every direction).

Frames: T the tip frame of a finger (origin at the tip sphere's centre).
"""

from __future__ import annotations

import math
import threading
import weakref
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik.model import DrakeHandModel

__all__ = [
    "CAP_EXCESS_M",
    "ROUND_TIP_FRACTION",
    "TIP_EXCESS_MAX_M",
    "cap_axis",
    "tip_excess",
    "tip_points",
]

Array = NDArray[np.float64]

# The cap: the directions where the geometry reaches at most this far past the sphere, which a verified
# configuration may penetrate (handplan.robot.ik.clearance.PENETRATION_TOLERANCE_M) [m].
CAP_EXCESS_M = 1e-3
# A candidate whose sampled tip reaches this far past its sphere along the contact direction is refused
# before IK. More than CAP_EXCESS_M: IK moves each tip up to the snap tolerance and turns the distal links
# a little. Dex3 right hand, 6 cm cube, 20 grasps (seed 0): 1 mm found 10 (10 of 11 plans ok), 1.5 mm 14
# (14 of 46), 2 mm 20 (20 of 75), 2.5 mm 20 (20 of 33), 3 mm 20 (20 of 39); without the check 20 of 119 [m].
TIP_EXCESS_MAX_M = 2.5e-3
CAP_DIRECTIONS = 2000  # Fibonacci directions over which a finger's cap is measured
# A tip whose cap holds this share of all directions is round at its end: its sphere touches wherever the
# finger can (the cap is the front half or more), so the search neither filters nor turns for it. Shares at
# CAP_EXCESS_M: Allegro 1.0 (a sphere), TriFinger 0.49 (the hemisphere ahead of the link), Ability fingers
# 0.49 and thumb 0.27, Dex3-1 0.26 (the pad reaches 2-5 mm past the sphere, the sides 7 mm), with the tip
# centres `hands add` fits (handplan.robot.hands._tips.fit_tip_centre) [-]
ROUND_TIP_FRACTION = 0.4
SURFACE_POINTS = 64  # points per sphere, cylinder rim or capsule end that bound a round geometry


def _fibonacci(k: int) -> Array:
    """(k, 3) roughly uniform unit vectors."""
    i = np.arange(k) + 0.5
    z = 1.0 - 2.0 * i / k
    a = math.pi * (1.0 + math.sqrt(5.0)) * i
    s = np.sqrt(1.0 - z * z)
    return np.c_[s * np.cos(a), s * np.sin(a), z]


def _shape_points(shape: Any) -> Array:
    """(m, 3) points whose convex hull bounds a Drake shape, in the geometry's frame [m]."""
    name = type(shape).__name__
    u = _fibonacci(SURFACE_POINTS)
    if name in ("Mesh", "Convex"):
        hull = shape.GetConvexHull()
        return np.array([hull.vertex(i) for i in range(hull.num_vertices())], dtype=float)
    if name == "Box":
        s = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
        return np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * s
    if name == "Sphere":
        return shape.radius() * u
    if name == "Ellipsoid":
        return u * np.array([shape.a(), shape.b(), shape.c()])
    a = np.linspace(0.0, 2.0 * math.pi, SURFACE_POINTS, endpoint=False)
    if name == "Cylinder":
        rim = np.c_[shape.radius() * np.cos(a), shape.radius() * np.sin(a)]
        return np.vstack([np.c_[rim, np.full(len(a), z * shape.length())] for z in (-0.5, 0.5)])
    if name == "Capsule":
        half = 0.5 * shape.length()
        return np.vstack([shape.radius() * u + [0.0, 0.0, z] for z in (-half, half)])
    return np.zeros((0, 3))  # a half space or an unknown shape: no bound (no excess counted)


_CACHE: weakref.WeakKeyDictionary[Any, dict[str, Array]] = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()


def tip_points(model: DrakeHandModel) -> dict[str, Array]:
    """Finger → (m, 3) points of its tip geometry in its tip frame T [m] (cached per model).

    The geometry is the model's :attr:`~handplan.robot.ik.DrakeHandModel.tip_geometry`: what touches the
    object at a contact and what the planner's penetration check measures there.
    """
    with _LOCK:
        cached = _CACHE.get(model)
        if cached is not None:
            return cached
        inspector = model.scene_graph.model_inspector()
        plant = model.plant
        out: dict[str, Array] = {}
        with model._lock:
            for f, geometries in model.tip_geometry.items():
                T = model.tip_frames[f]
                pts = []
                for g in geometries:
                    body = plant.GetBodyFromFrameId(inspector.GetFrameId(g))
                    X_TG = plant.CalcRelativeTransform(model.plant_context, T, body.body_frame()).multiply(
                        inspector.GetPoseInFrame(g)
                    )
                    P = _shape_points(inspector.GetShape(g))
                    if len(P):
                        pts.append(P @ X_TG.rotation().matrix().T + X_TG.translation())
                out[f] = np.vstack(pts) if pts else np.zeros((0, 3))
        _CACHE[model] = out
        return out


def tip_excess(points_T: Array, u_T: Array, radius: float) -> Array:
    """How far the tip geometry reaches past the tip sphere along directions ``u_T`` (…, 3) in T [m].

    ``max_v (v · u) − radius``: the penetration of the geometry into a plane the sphere touches with
    contact direction u (unit, from the tip centre into the object). 0 for a geometry without points.
    """
    u = np.asarray(u_T, dtype=float)
    if len(points_T) == 0:
        return np.zeros(u.shape[:-1])
    return (u @ np.asarray(points_T).T).max(axis=-1) - float(radius)


def cap_axis(points_T: Array, radius: float, tol_m: float = CAP_EXCESS_M) -> Array | None:
    """The unit direction in T about which the tip's cap (excess ≤ ``tol_m``) lies, or None when round.

    The normalized mean of the cap's directions; None when the cap holds at least
    :data:`ROUND_TIP_FRACTION` of all directions (a sphere tip) or none of them.
    """
    u = _fibonacci(CAP_DIRECTIONS)
    ok = tip_excess(points_T, u, radius) <= tol_m
    share = float(ok.mean())
    if share >= ROUND_TIP_FRACTION or share == 0.0:
        return None
    m = u[ok].mean(axis=0)
    norm = float(np.linalg.norm(m))
    return m / norm if norm > 0.0 else None
