"""The floor a fixed base stands on: a free object's height bound, and an object fixed through it.

A hand spec's ``floor`` (the TriFinger's arena, the table an arm is bolted to) is the plane z = floor in W.
The IK model carries it as a collision slab under that plane (:class:`~handplan.robot.ik.model.DrakeHandModel`),
so every configuration is measured against it and the collision re-solve bounds the pairs that go through
it, like any other pair. Two things are known before any solve:

- with the object at the gravity attitude (R_WO g_O = −ẑ_W) its lowest point lies s = max over the object
  (and the contacts) of p·g_O below its origin, whatever the yaw: a free object position gets z ≥ floor + s
  as a bound of the IK's decision variable;
- a position the job fixes lower than that is no plan (:func:`fixed_object_reason`).

Frames: W world (z up), O object.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from handplan.robot.ik.clearance import PENETRATION_TOLERANCE_M

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik.model import DrakeHandModel

__all__ = ["fixed_object_reason", "object_depth"]

Array = NDArray[np.float64]


def object_depth(model: DrakeHandModel, p_OC: Array, g_O: Array) -> float:
    """How far [m] the object reaches below its origin along the unit gravity direction g_O (in O).

    The largest p·g_O over its collision geometry (when the model has one) and the contacts p_OC (n, 3).
    """
    depth = float((np.asarray(p_OC, dtype=float) @ g_O).max())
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
