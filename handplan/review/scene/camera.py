"""Where the scene opens: the camera framed on the object and the hand.

:func:`frame_points` takes the points that must be in view (the object's and the hand's drawn geometry,
the contacts, the arrows' ends and the friction cones' bases, in W) and returns a :class:`Framing`: an
orbit centre on which their picture is centred, and the nearest camera distance along
``CAMERA_DIRECTION_W`` at which every point lies inside the view (with a margin), so the grasp fills the
picture as it opens.

meshcat 0.3.2's orbit controls always look at the viewer's origin, so :func:`aim_camera` shifts the whole
drawing (node ``handplan``) by −target instead and puts the camera at the distance. Its default camera
has a vertical field of view of 75°, with W's z up on the screen, and takes the window's aspect ratio:
the framing assumes a window at least as wide as tall (a browser, the report's frame), where the
horizontal field of view is at least the vertical one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from handplan.review.scene._poses import translation
from handplan.review.scene.style import ROOT

__all__ = ["CAMERA_DIRECTION_W", "CAMERA_FOV_DEG", "Framing", "aim_camera", "frame_points", "view_axes"]

CAMERA_FOV_DEG = 75.0  # [deg] vertical field of view of meshcat 0.3.2's default camera (viewer/dist)
CAMERA_MARGIN = 1.15  # the half-view / the farthest point's offset from the view's centre, in the picture [-]
CAMERA_MIN_DISTANCE = 0.05  # [m] the nearest camera (a scene of one point still gets a view)
FRAMING_STEPS = 3  # moves of the target that centre the picture (each leaves a small perspective error)
CAMERA_DIRECTION_W = (1.0, 0.8, 0.55)  # camera offset from the target, in W (normalized)
CAMERA_NODE = "/Cameras/default/rotated/<object>"  # meshcat's default camera


@dataclass(frozen=True)
class Framing:
    """How the camera frames a set of points.

    Attributes:
        target_W: (3,) the orbit centre, in W [m]: the picture of the points is centred on it.
        direction_W: (3,) unit vector from the target to the camera, in W.
        distance: camera distance from ``target_W`` [m].
    """

    target_W: tuple[float, float, float]
    direction_W: tuple[float, float, float]
    distance: float


def view_axes(direction_W: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera's right, up and backward unit vectors in W for a camera offset along ``direction_W``.

    Backward is ``direction_W`` normalized (the camera looks along its opposite); up is W's z made
    orthogonal to it, as three.js keeps the camera's up vector; right completes them.
    """
    back = np.asarray(direction_W, dtype=float)
    back = back / np.linalg.norm(back)
    up = np.array([0.0, 0.0, 1.0]) - back[2] * back
    up /= np.linalg.norm(up)
    return np.cross(up, back), up, back


def frame_points(p_W: ArrayLike, direction_W: ArrayLike = CAMERA_DIRECTION_W) -> Framing:
    """The framing of points (k, 3) in W [m]: the camera nearest the points that shows them all, centred.

    A point at offset s from the target, with s·right = x, s·up = y and s·back = z (:func:`view_axes`), is
    in view of a camera at distance d when max(|x|, |y|) ≤ (d − z)·tan(fov/2). The distance is the least d
    at which every point is within ``1 / CAMERA_MARGIN`` of that, and at least ``CAMERA_MIN_DISTANCE``. The target
    starts at the centre of the points' bounding box and is moved across the view until the picture of
    the points is centred (``FRAMING_STEPS`` steps: each centres it to within the perspective's change).
    No points frame W's origin.
    """
    P = np.asarray(p_W, dtype=float).reshape(-1, 3)
    P = P[np.isfinite(P).all(axis=1)]
    right, up, back = view_axes(direction_W)
    if not len(P):
        return Framing((0.0, 0.0, 0.0), _tuple(back), CAMERA_MIN_DISTANCE)
    half = math.tan(0.5 * math.radians(CAMERA_FOV_DEG))
    target = 0.5 * (P.min(axis=0) + P.max(axis=0))
    for _ in range(FRAMING_STEPS):
        s = P - target  # (k, 3)
        x, y, z = s @ right, s @ up, s @ back  # (k,) each
        need = z + CAMERA_MARGIN * np.maximum(np.abs(x), np.abs(y)) / half  # (k,) least distance per point
        distance = max(CAMERA_MIN_DISTANCE, float(need.max()))
        u, v = x / (distance - z), y / (distance - z)  # (k,) where each point appears, × tan(fov/2)
        shift = 0.5 * (u.min() + u.max()) * right + 0.5 * (v.min() + v.max()) * up
        target = target + distance * shift  # the picture's centre moves onto the view axis
    s = P - target
    need = s @ back + CAMERA_MARGIN * np.maximum(np.abs(s @ right), np.abs(s @ up)) / half
    distance = max(CAMERA_MIN_DISTANCE, float(need.max()))
    return Framing(_tuple(target), _tuple(back), distance)


def _tuple(v: np.ndarray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))


def aim_camera(vis: Any, framing: Framing) -> None:
    """Shift the drawing so ``framing.target_W`` is the orbit centre and put the camera at its distance."""
    vis[ROOT].set_transform(translation(-np.asarray(framing.target_W)))  # the orbit centre: viewer origin
    vis["/Axes"].set_property("visible", False)  # they would mark the target, not W's origin
    d = np.asarray(framing.direction_W) * framing.distance
    # The camera sits in a y-up frame rotated +90° about x: an offset (x, y, z) in W is (x, z, −y) there.
    vis[CAMERA_NODE].set_property("position", [float(d[0]), float(d[2]), float(-d[1])])
