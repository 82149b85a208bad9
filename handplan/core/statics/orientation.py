"""A gravity direction in O as an attitude: the rotation R_WO that turns it down, and the paper's angles.

The attitude fixes only where gravity points in the object frame O; :func:`rotation_gravity_down` picks the
smallest rotation into a world frame W (z up; y up in 2D) under which it points straight down, and
:func:`paper_angles` / :func:`gravity_dir_from_angles` convert to and from the seed paper's (θ, φ).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly
from handplan.errors import GraspError

__all__ = ["gravity_dir_from_angles", "paper_angles", "rotation_gravity_down"]

Array = NDArray[np.float64]


def rotation_gravity_down(g_O: ArrayLike, yaw: float = 0.0) -> Array:
    """A rotation R_WO under which the object-frame direction g_O points straight down in W.

    In 3D W has z up, so R_WO @ ĝ = (0, 0, −1); the rotation is the smallest one that does this, followed by
    ``yaw`` [rad] about W's z (any yaw is equally valid: the attitude fixes only the gravity direction).
    In 2D W has y up and R_WO @ ĝ = (0, −1).
    """
    g = np.asarray(g_O, dtype=float)
    g = g / math.sqrt(float(g @ g))
    if g.shape == (2,):
        # rotation by angle a with R @ g = (0, -1)
        a = math.atan2(-1.0, 0.0) - math.atan2(g[1], g[0])
        ca, sa = math.cos(a), math.sin(a)
        return readonly([[ca, -sa], [sa, ca]])
    # Rodrigues' formula for the rotation taking g to d = (0, 0, −1): axis k = g × d / s, angle with
    # cos = g·d = −g_z and sin = s; written out in scalars (this runs once per plan, on 3-vectors).
    gx, gy, gz = float(g[0]), float(g[1]), float(g[2])
    vx, vy = -gy, gx  # g × d = (−g_y, g_x, 0)
    s = math.hypot(vx, vy)
    cth = -gz
    if s < 1e-12:
        R = np.eye(3) if cth > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        kx, ky = vx / s, vy / s
        one_c = 1.0 - cth
        R = np.array(
            [
                [cth + kx * kx * one_c, kx * ky * one_c, ky * s],
                [kx * ky * one_c, cth + ky * ky * one_c, -kx * s],
                [-ky * s, kx * s, cth],
            ]
        )
    if yaw == 0.0:
        return readonly(R)
    cy, sy = math.cos(yaw), math.sin(yaw)
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return readonly(Rz @ R)


def paper_angles(g_O: ArrayLike) -> dict[str, float]:
    """The seed paper's angles [rad] of a gravity direction in O.

    2D: ``theta``, clockwise from O's −y axis, ĝ = (−sin θ, −cos θ).
    3D: ``phi`` the angle between ĝ and O's −Z axis and ``theta`` the azimuth of ĝ from X in the X–Y plane,
    ĝ = (sin φ cos θ, sin φ sin θ, −cos φ).
    """
    g = np.asarray(g_O, dtype=float)
    g = g / math.sqrt(float(g @ g))
    if g.shape == (2,):
        return {"theta": math.atan2(-g[0], -g[1])}
    # atan2 rather than acos(−g_z): accurate near φ = 0 and φ = π too
    return {"phi": math.atan2(math.hypot(g[0], g[1]), -g[2]), "theta": math.atan2(g[1], g[0])}


def gravity_dir_from_angles(**angles: float) -> Array:
    """The inverse of :func:`paper_angles`: ``theta`` (2D) or ``phi`` and ``theta`` (3D) [rad] → ĝ in O."""
    if set(angles) == {"theta"}:
        th = angles["theta"]
        return readonly([-math.sin(th), -math.cos(th)])
    if set(angles) == {"phi", "theta"}:
        ph, th = angles["phi"], angles["theta"]
        return readonly([math.sin(ph) * math.cos(th), math.sin(ph) * math.sin(th), -math.cos(ph)])
    raise GraspError(f"angles must be theta (2D) or phi and theta (3D), got {sorted(angles)}")
