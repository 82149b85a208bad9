"""Contact geometry and frames for the simulation: the URDF as Drake reads it, the palm, pads, the object.

Helpers of :mod:`handplan.physics.plant`, apart so that the plant reads as the plant:

- the hand URDF with visuals dropped and collision kept only where it is needed
  (:func:`handplan.robot.ik.model.drake_urdf_text`, the one IK reads);
- the palm P, the deepest link on every finger's chain, against which drift is measured (:func:`palm_link`);
- a flat pad's face as a grid of small spheres (:func:`pad_points`): in point contact a face-on-face box
  pair touches at one corner that jumps between steps, so the pad is sampled instead;
- the object's Drake shape (a mesh as its convex hull) and sizes for hydroelastic resolution hints.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from handplan._pydrake import pydrake as _drake
from handplan.errors import SimulationError

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.hands import Hand
    from handplan.robot.objects import Shape

__all__ = [
    "PAD_GRID",
    "PAD_SPHERE_RADIUS_M",
    "drake_shape_size",
    "hull_depths",
    "object_shape",
    "pad_points",
    "palm_link",
    "quaternion_wxyz",
    "smallest_size",
    "welded_links",
]

Array = NDArray[np.float64]

PAD_SPHERE_RADIUS_M = 1e-3  # spheres that stand for a flat pad's face in point contact [m]
PAD_GRID = 3  # PAD_GRID × PAD_GRID spheres over the pad face [-]
PAD_FACE_TOL_M = 1e-4  # the pad frame's origin lies on a face of one of its boxes within this [m]
PAD_NORMAL_TOL = 1e-3  # the pad normal is along that face's normal within this (1 − cos) [-]


def welded_links(hand: Hand, link: str) -> set[str]:
    """The links joined to ``link`` by chains of fixed URDF joints, ``link`` included."""
    root = ET.parse(hand.urdf).getroot()
    edges: dict[str, set[str]] = {}
    for j in root.findall("joint"):
        parent_el, child_el = j.find("parent"), j.find("child")
        if j.get("type") == "fixed" and parent_el is not None and child_el is not None:
            a, b = parent_el.get("link", ""), child_el.get("link", "")
            edges.setdefault(a, set()).add(b)
            edges.setdefault(b, set()).add(a)
    group, todo = {link}, [link]
    while todo:
        for nxt in edges.get(todo.pop(), ()):
            if nxt not in group:
                group.add(nxt)
                todo.append(nxt)
    return group


def palm_link(hand: Hand) -> str:
    """The palm P: the deepest URDF link on the root → tip path of every finger (the root for a TriFinger)."""
    root = ET.parse(hand.urdf).getroot()
    parent_of = {}
    for j in root.findall("joint"):
        parent_el, child_el = j.find("parent"), j.find("child")
        if parent_el is not None and child_el is not None:
            parent_of[child_el.get("link", "")] = parent_el.get("link", "")
    paths = []
    for f in hand.fingers:
        link, path = hand.tip_frames[f], []
        while True:
            path.append(link)
            if link not in parent_of:
                break
            link = parent_of[link]
        paths.append(path[::-1])  # root first
    common = hand.root_link
    for links in zip(*paths, strict=False):
        if len(set(links)) != 1:
            break
        common = links[0]
    return common


def object_shape(shape: Shape, drake_geometry: Any) -> Any:
    """The object's Drake shape in O: a box, sphere or cylinder as itself, a mesh as its convex hull."""
    d = shape.to_dict()
    kind = d["shape"]
    if kind == "box":
        return drake_geometry.Box(*d["size"])
    if kind == "sphere":
        return drake_geometry.Sphere(d["size"])
    if kind == "cylinder":
        return drake_geometry.Cylinder(*d["size"])
    if kind == "mesh":
        hull = shape.as_trimesh().convex_hull
        return drake_geometry.Convex(np.asarray(hull.vertices, dtype=float).T, "handplan_object_hull")
    raise SimulationError(
        f"cannot simulate an object of shape {kind!r}; shapes are box, sphere, cylinder, mesh"
    )


def hull_depths(shape: Shape, p_OC: Array) -> Array:
    """(n,) depth [m] of each point inside the convex hull of a mesh shape (0 on the hull, <0 outside).

    A contact on a mesh lies on its hull unless it is in a concavity, where the hull (the geometry Drake
    simulates for a mesh) would be touched instead, away from where the plan puts the finger.
    """
    hull = shape.as_trimesh().convex_hull
    normals = np.asarray(hull.face_normals, dtype=float)  # (k, 3) outward
    offsets = np.einsum("kj,kj->k", normals, np.asarray(hull.triangles, dtype=float)[:, 0])  # (k,)
    p = np.atleast_2d(np.asarray(p_OC, dtype=float))  # (n, 3)
    return np.min(offsets[None, :] - p @ normals.T, axis=1)


def smallest_size(shape: Shape) -> float:
    """The object's smallest extent [m] (for the hydroelastic resolution hint)."""
    d = shape.to_dict()
    kind = d["shape"]
    if kind == "box":
        return float(min(d["size"]))
    if kind == "sphere":
        return 2.0 * float(d["size"])
    if kind == "cylinder":
        return float(min(2.0 * d["size"][0], d["size"][1]))
    ext = shape.as_trimesh().extents
    return float(min(ext))


def weld_parent(plant: Any, body: Any) -> tuple[Any, Array] | None:
    """(parent body, X_PB (4, 4)) when ``body`` is welded to a parent, else None (before Finalize too)."""
    for ji in plant.GetJointIndices(body.model_instance()):
        joint = plant.get_joint(ji)
        if joint.child_body().index() == body.index() and joint.type_name() == "weld":
            X_PF = joint.frame_on_parent().GetFixedPoseInBodyFrame().GetAsMatrix4()
            X_BM = joint.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4()
            X_FM = joint.X_FM().GetAsMatrix4()
            return joint.parent_body(), X_PF @ X_FM @ np.linalg.inv(X_BM)
    return None


def pad_points(plant: Any, scene_graph: Any, hand: Hand, finger: str, frame: Any) -> tuple[Any, list[Array]]:
    """A flat pad's face: the body carrying it and PAD_GRID² sphere centres in that body's frame [m].

    The face is the face of a collision box of the tip body (or of a body it is welded to) on which the
    pad frame's origin lies, with the pad normal as its outward normal; the spheres' outer points lie on
    it, spread over it (inset by their radius).
    """
    inspector = scene_graph.model_inspector()
    n_T = np.asarray(hand.pad_normals[finger], dtype=float)
    X_BT = frame.GetFixedPoseInBodyFrame().GetAsMatrix4()
    body = frame.body()
    while body is not None:
        for gid in list(plant.GetCollisionGeometriesForBody(body)):
            shape = inspector.GetShape(gid)
            if not hasattr(shape, "depth"):  # boxes only
                continue
            X_BG = inspector.GetPoseInFrame(gid).GetAsMatrix4()
            half = 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
            X_GT = np.linalg.inv(X_BG) @ X_BT
            p_G, n_G = X_GT[:3, 3], X_GT[:3, :3] @ n_T
            k = int(np.argmax(np.abs(n_G)))
            sign = float(np.sign(n_G[k]))
            if 1.0 - abs(n_G[k]) > PAD_NORMAL_TOL or abs(p_G[k] - sign * half[k]) > PAD_FACE_TOL_M:
                continue
            u, v = [i for i in range(3) if i != k]
            grid = np.linspace(-1.0, 1.0, PAD_GRID)
            points = []
            for a in grid:
                for b in grid:
                    c_G = np.zeros(3)
                    c_G[k] = sign * (half[k] - PAD_SPHERE_RADIUS_M)
                    c_G[u] = a * (half[u] - PAD_SPHERE_RADIUS_M)
                    c_G[v] = b * (half[v] - PAD_SPHERE_RADIUS_M)
                    points.append(X_BG[:3, :3] @ c_G + X_BG[:3, 3])
            return body, points
        parent = weld_parent(plant, body)
        if parent is None:
            break
        body, X_PB = parent
        X_BT = X_PB @ X_BT
    raise SimulationError(
        f"hand {hand.name!r} finger {finger!r} is a flat pad (tip radius 0), but no collision box of its tip "
        f"link {hand.tip_frames[finger]!r} or the links welded to it has a face at the pad frame's origin "
        f"facing along its pad normal {n_T.tolist()}"
    )


def drake_shape_size(shape: Any) -> float:
    """Smallest extent [m] of a Drake shape (for the hydroelastic resolution hint)."""
    for attr in ("width", "radius"):
        if hasattr(shape, attr):
            if attr == "width":
                return float(min(shape.width(), shape.depth(), shape.height()))
            return 2.0 * float(shape.radius())
    return 0.01


def inertia_args(I_O: Array) -> tuple[float, ...]:
    """(Ixx, Iyy, Izz, Ixy, Ixz, Iyz) of a (3, 3) rotational inertia, Drake's RotationalInertia order."""
    return (I_O[0, 0], I_O[1, 1], I_O[2, 2], I_O[0, 1], I_O[0, 2], I_O[1, 2])


def quaternion_wxyz(R: Array) -> Array:
    """(4,) unit quaternion (w, x, y, z) of the rotation nearest to R (re-orthonormalized by SVD)."""
    RotationMatrix = _drake("math").RotationMatrix
    U, _, Vt = np.linalg.svd(np.asarray(R, dtype=float))
    return np.asarray(RotationMatrix(U @ Vt).ToQuaternion().wxyz())
