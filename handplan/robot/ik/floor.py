"""The floor a fixed base stands on: no moving link and no part of the object below it.

A hand spec's ``floor`` (the TriFinger's arena, the table an arm is bolted to) is a plane z = floor in W.
The planner's model knows nothing of it otherwise, so it is kept in two places:

- the object's position bound: with the object at the gravity attitude (R_WO g_O = −ẑ_W) its lowest
  point is s = max over the object (and the contacts) of p·g_O below its origin, whatever the yaw, so a
  free object position gets z ≥ floor + s as a bound of the IK's decision variable;
- the verification: every collision geometry of a body that moves (not welded to the world) is bounded by
  points (hull vertices, points on round surfaces; :func:`handplan.robot.tip_geometry.shape_points`) whose
  lowest height must be at least floor − the penetration tolerance, and so must the object's.

Frames: W world (z up), O object, B a body of the plant.
"""

from __future__ import annotations

import threading
import weakref
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from handplan.robot.ik.clearance import PENETRATION_TOLERANCE_M

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik.model import DrakeHandModel

__all__ = ["fixed_object_reason", "floor_reason", "lowest_link", "object_depth"]

Array = NDArray[np.float64]

_CACHE: weakref.WeakKeyDictionary[Any, list[tuple[Any, str, Array]]] = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()


def _moving_points(model: DrakeHandModel) -> list[tuple[Any, str, Array]]:
    """(body, link name, (m, 3) points in the body frame [m]) of each moving body's collision geometry."""
    from handplan.robot.tip_geometry import shape_points

    with _LOCK:
        cached = _CACHE.get(model)
        if cached is not None:
            return cached
        plant = model.plant
        inspector = model.scene_graph.model_inspector()
        welded = {b.index() for b in plant.GetBodiesWeldedTo(plant.world_body())}
        by_body: dict[Any, list[Array]] = {}
        bodies: dict[Any, Any] = {}
        for g in model.geometry_link:
            if g in model.object_geometry_ids:
                continue
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(g))
            if body.index() in welded:
                continue
            P = shape_points(inspector.GetShape(g))
            if not len(P):
                continue
            X_BG = inspector.GetPoseInFrame(g)
            by_body.setdefault(body.index(), []).append(P @ X_BG.rotation().matrix().T + X_BG.translation())
            bodies[body.index()] = body
        out = [(bodies[i], bodies[i].name(), np.vstack(pts)) for i, pts in by_body.items()]
        _CACHE[model] = out
        return out


def lowest_link(model: DrakeHandModel, q: Array) -> tuple[float, str]:
    """(height [m], link) of the lowest point of the hand's moving collision geometry at q (inf, "" if none).

    Sets the model's positions to q.
    """
    model.set_q(q)
    best, name = np.inf, ""
    for body, link, P in _moving_points(model):
        X = model.plant.EvalBodyPoseInWorld(model.plant_context, body)
        z = float((P @ X.rotation().matrix()[2] + X.translation()[2]).min())
        if z < best:
            best, name = z, link
    return best, name


def object_depth(model: DrakeHandModel, p_OC: Array, g_O: Array) -> float:
    """How far [m] the object reaches below its origin along the unit gravity direction g_O (in O).

    The largest p·g_O over its collision geometry (when the model has one) and the contacts p_OC (n, 3).
    """
    depth = float(np.max(np.asarray(p_OC, dtype=float) @ g_O))
    if model.geometry is not None:
        depth = max(depth, model.geometry.support(g_O))
    return depth


def fixed_object_reason(model: DrakeHandModel, z_WO: float | None, depth_m: float) -> str:
    """Why an object whose position the job fixes at height z_WO [m] cannot be there ("" when it can).

    ``depth_m``: :func:`object_depth`; None z_WO (a free position) or no floor: "".
    """
    floor = model.hand.floor
    if floor is None or z_WO is None or z_WO - depth_m >= floor - PENETRATION_TOLERANCE_M:
        return ""
    return (
        f"the object's fixed position (z = {z_WO:.4g} m) puts it {1e3 * (floor - (z_WO - depth_m)):.1f} mm "
        f"through the floor at z = {floor:g} m (the hand spec's floor; tolerance "
        f"{1e3 * PENETRATION_TOLERANCE_M:g} mm): it reaches {1e3 * depth_m:.1f} mm below its origin at this "
        "attitude"
    )


def floor_reason(model: DrakeHandModel, q: Array, depth_m: float) -> str:
    """Why configuration q is below the hand's floor ("" when it is not, or there is no floor).

    ``depth_m``: :func:`object_depth` at the planned attitude.
    """
    floor = model.hand.floor
    if floor is None:
        return ""
    tol = PENETRATION_TOLERANCE_M
    X_WO = model.pose_in_world(q, model.object_frame)
    z_obj = float(X_WO[2, 3]) - depth_m
    z_link, link = lowest_link(model, q)
    parts = []
    if z_obj < floor - tol:
        parts.append(f"the object reaches {1e3 * (floor - z_obj):.1f} mm below it")
    if z_link < floor - tol:
        parts.append(f"link {link!r} reaches {1e3 * (floor - z_link):.1f} mm below it")
    if not parts:
        return ""
    return (
        f"the configuration goes through the floor at z = {floor:g} m (the hand spec's floor; tolerance "
        f"{1e3 * tol:g} mm): " + " and ".join(parts)
    )
