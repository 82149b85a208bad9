"""The hand in the scene: its URDF's visual meshes at the planned ``q``, coloured by torque use.

Loaded with Pinocchio's ``MeshcatVisualizer`` (which sends the URDF's STL/OBJ meshes; DAE meshes are sent
as STL converted once with trimesh, since the viewer keeps a DAE's own materials). Each link is coloured
by the torque use |τ|/limit of the joint moving it (its parent joint), see
:func:`~handplan.review.scene.style.usage_color`.

pinocchio is imported here only, inside the functions that need it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from handplan.errors import HandError
from handplan.results import PlanResult
from handplan.review.scene._poses import as_pose
from handplan.review.scene.style import NODES, usage_color

__all__ = ["as_stl", "draw_hand", "package_dirs"]


def package_dirs(result: PlanResult) -> list[str]:
    """Folders Pinocchio resolves the URDF's ``package://`` mesh URIs against: the hand spec's, then ERD's."""
    from handplan.robot.hands import erd_share_dir, load_hand

    dirs: list[str] = []
    if result.hand:
        try:
            dirs += load_hand(result.hand).pinocchio_package_dirs()
        except HandError:
            pass
    try:
        dirs.append(str(erd_share_dir().parent))
    except HandError:
        pass
    dirs.append(str(Path(result.hand_urdf).parent))
    return list(dict.fromkeys(dirs))


def draw_hand(vis: Any, result: PlanResult) -> tuple[dict[str, float | None], dict[str, str]]:
    """Load the hand's visual meshes at q, coloured by torque use; return per-geometry usage and joint."""
    import pinocchio as pin
    from pinocchio.visualize import MeshcatVisualizer

    urdf = str(result.hand_urdf)
    if not Path(urdf).is_file():
        raise HandError(f"the result's hand URDF {urdf!r} does not exist")
    model = pin.buildModelFromUrdf(urdf)  # fixed base: the URDF root is placed by base_X_W
    visual = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.VISUAL, package_dirs=package_dirs(result))
    usage_by_joint = result.torque_usage
    link_usage: dict[str, float | None] = {}
    link_joint: dict[str, str] = {}
    for g in visual.geometryObjects:
        joint = model.names[g.parentJoint]
        u = usage_by_joint.get(joint)
        u = u if u is not None and math.isfinite(u) else None
        link_usage[g.name] = u
        link_joint[g.name] = joint
        g.meshColor = np.array([*usage_color(u), 1.0])
        g.overrideMaterial = True
        if str(g.meshPath).lower().endswith(".dae"):
            g.meshPath = as_stl(g.meshPath)  # meshcat draws a DAE with its own materials, an STL with ours
    q = pin.neutral(model)
    for name, value in result.q.items():
        if model.existJointName(name):
            j = model.joints[model.getJointId(name)]
            if j.nq == 1:
                q[j.idx_q] = value
            elif j.nq == 2:  # continuous joints: (cos, sin)
                q[j.idx_q : j.idx_q + 2] = [math.cos(value), math.sin(value)]
    viz = MeshcatVisualizer(model, None, visual)
    viz.initViewer(viewer=vis)
    viz.loadViewerModel(rootNodeName=NODES["hand"])
    viz.display(q)
    vis[NODES["hand"]].set_transform(as_pose(result.base_X_W, "base_X_W"))
    return link_usage, link_joint


def as_stl(path: str) -> str:
    """The DAE mesh at ``path`` as a cached STL copy (its path), or ``path`` itself if it cannot be read.

    meshcat's viewer renders a DAE file with the materials inside it and ignores the one sent with it, so a
    DAE link (Panda, UR5) could not show its torque colour; the STL takes it. trimesh (with pycollada)
    reads the DAE with its scene transforms and units applied.
    """
    from handplan.robot._mesh_copies import converted_copy

    try:
        return str(converted_copy(Path(path), ".stl"))
    except Exception:  # noqa: BLE001 - any unreadable DAE keeps its own (uncoloured) rendering
        return path
