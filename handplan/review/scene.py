"""The 3D scene of a plan: the hand, the object, the forces and the theorem, in meshcat.

:func:`build_scene` draws a :class:`~handplan.results.PlanResult` into a ``meshcat.Visualizer``:

* the hand at its planned configuration ``q`` with its URDF root at ``base_X_W``, loaded with
  Pinocchio's ``MeshcatVisualizer`` (which sends the URDF's STL/OBJ meshes; DAE meshes are sent as STL
  converted once with trimesh, since the viewer keeps a DAE's own materials), each link coloured by the
  torque use |τ|/limit of the joint moving it (its parent joint) from green (0) through yellow (0.5) to
  red (≥ 1); links no joint moves, or whose joint has no limit, are grey;
* the object at ``X_WO``, semi-transparent so the arrows inside it show;
* a black dot at each contact point;
* each contact force as an arrow from the contact point along f (the force the finger applies on the
  object), its length ``|f|·force_scale``;
* the weight m·g as an arrow at the centre of mass, with the same scale;
* the gravity line through the contact centroid and the COM: the theorem says the cost is least when
  gravity points along it (the weight arrow lies on this line);
* the friction cone at each contact when μ is set (apex at the contact, opening into the object with
  half-angle atan μ: a force inside its cone needs no more friction than μ);
* a ground grid at z = 0 (1 cm cells).

Node paths are fixed (``/meshcat/handplan/...``, see ``NODES``) so tests and users can find them.

A static page needs no server: :func:`scene_html` records the commands in process (the same tree the
meshcat server keeps) and writes the page the server's ``static_html()`` would, with meshcat's viewer
JavaScript inlined, so it opens with no network. :func:`serve_live` runs meshcat's server bound to
127.0.0.1 only (meshcat-python binds its ZeroMQ socket to 127.0.0.1 but its web server to every
interface) until Ctrl-C.

meshcat and pinocchio are imported here only (inside the functions that need them).
"""

from __future__ import annotations

import base64
import colorsys
import contextlib
import html as html_lib
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from handplan.core.statics import DEFAULT_GRAVITY
from handplan.errors import HandError, HandplanError, JobError
from handplan.results import PlanResult, read_result

__all__ = [
    "LOOPBACK",
    "NODES",
    "LiveScene",
    "SceneInfo",
    "build_scene",
    "nice_force_scale",
    "scene_commands",
    "scene_html",
    "scene_page",
    "serve_live",
    "start_live",
    "usage_color",
    "view",
    "write_scene_html",
]

# ----------------------------------------------------------------------------------------- constants
LOOPBACK = "127.0.0.1"  # the only address the live server listens on
ROOT = "handplan"  # every node of ours is under /meshcat/handplan
NODES = {
    "hand": f"{ROOT}/hand",  # Pinocchio's visuals under hand/visuals/<geometry name>
    "object": f"{ROOT}/object",
    "contacts": f"{ROOT}/contacts",  # contacts/<finger>
    "forces": f"{ROOT}/forces",  # forces/<finger>/{shaft,head}
    "weight": f"{ROOT}/weight",  # weight/{shaft,head}
    "gravity_line": f"{ROOT}/gravity_line",
    "cones": f"{ROOT}/friction_cones",  # friction_cones/<finger>
    "ground": f"{ROOT}/ground",
}

ARROW_TARGET_LENGTH = 0.06  # [m] the longest force arrow is drawn about this long (scale rounded down)
NICE_MANTISSAS = (1.0, 2.0, 2.5, 5.0)  # force scales are m·10^k [m/N] with m one of these
ARROW_SHAFT_RADIUS = 0.0015  # [m]
ARROW_HEAD_RADIUS = 0.004  # [m]
ARROW_HEAD_LENGTH = 0.012  # [m], at most half the arrow
MIN_ARROW_LENGTH = 1e-6  # [m] shorter arrows (zero forces) are not drawn
CONTACT_DOT_RADIUS = 0.003  # [m]
GRAVITY_LINE_RADIUS = 0.0008  # [m] drawn as a thin cylinder: WebGL lines are one pixel wide
GRAVITY_LINE_OVERHANG = 1.5  # the line reaches this many object bounding radii beyond COM and centroid
CONE_MIN_HEIGHT = 0.02  # [m] friction cones are as long as the longest arrow, at least this
GROUND_HALF_WIDTH = 0.3  # [m]
GROUND_CELL = 0.01  # [m]
CAMERA_DISTANCE_FACTOR = 2.2  # camera distance / radius of the scene's extent [-]
CAMERA_MIN_DISTANCE = 0.35  # [m]
CAMERA_DIRECTION_W = (1.0, 0.8, 0.55)  # camera offset from the target, in W (normalized)

OBJECT_COLOR = 0x6FA8DC
OBJECT_OPACITY = 0.45
CONTACT_COLOR = 0x111111
FORCE_COLOR = 0x1F5FD6
WEIGHT_COLOR = 0x8E24AA
GRAVITY_LINE_COLOR = 0x222222
CONE_COLOR = 0xFF9800
CONE_OPACITY = 0.25
GROUND_COLOR = 0x9E9E9E
UNKNOWN_USAGE_RGB = (0.6, 0.6, 0.6)  # links no limited joint moves
USAGE_GREEN_HUE = 1.0 / 3.0  # hue of usage 0 (green); usage 1 is hue 0 (red)

SERVER_START_TIMEOUT = 20.0  # [s] for the meshcat server to print its URLs
SERVER_STOP_TIMEOUT = 5.0  # [s] to wait after SIGTERM before SIGKILL
# Signals that stop a live view as Ctrl-C does (the server is stopped first): `kill PID`, a closed terminal.
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name))
_COMMAND_RE = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)')


# ------------------------------------------------------------------------------------------- colours
def usage_color(usage: float | None) -> tuple[float, float, float]:
    """RGB in [0, 1] for a torque use |τ|/limit: green at 0, yellow at 0.5, red at 1 and beyond.

    None, NaN or infinity (no limit) give grey.
    """
    if usage is None or not math.isfinite(usage):
        return UNKNOWN_USAGE_RGB
    u = min(max(float(usage), 0.0), 1.0)
    return colorsys.hsv_to_rgb(USAGE_GREEN_HUE * (1.0 - u), 0.85, 0.9)


def _hex(rgb: Sequence[float]) -> int:
    r, g, b = (int(round(255 * min(max(c, 0.0), 1.0))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


# ------------------------------------------------------------------------------------------- geometry
def nice_force_scale(max_force: float, target_length: float = ARROW_TARGET_LENGTH) -> float:
    """Return a round scale [m/N] (1, 2, 2.5 or 5 × 10^k) drawing ``max_force`` [N] at most ``target_length``.

    Returns ``target_length`` per newton when there is no force.
    """
    if not (max_force > 0.0 and math.isfinite(max_force)):
        return target_length
    raw = target_length / max_force
    k = math.floor(math.log10(raw))
    best = 10.0**k
    for m in NICE_MANTISSAS:
        if m * 10.0**k <= raw * (1 + 1e-12):
            best = m * 10.0**k
    return best


def _frame_y_along(d: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """(4, 4) pose with y axis along d and origin ``origin`` (three.js cylinders run along y)."""
    y = d / np.linalg.norm(d)
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    X = np.eye(4)
    X[:3, 0], X[:3, 1], X[:3, 2], X[:3, 3] = x, y, z, origin
    return X


def _translation(p: ArrayLike) -> np.ndarray:
    X = np.eye(4)
    X[:3, 3] = p
    return X


def _as_pose(value: Any, name: str) -> np.ndarray:
    if value is None or (hasattr(value, "__len__") and len(value) == 0):
        return np.eye(4)
    X = np.asarray(value, dtype=float)
    if X.shape != (4, 4):
        raise JobError(f"{name} must be a 4x4 pose matrix, got shape {X.shape}")
    return X


# ---------------------------------------------------------------------------------------- scene info
@dataclass(frozen=True)
class SceneInfo:
    """What :func:`build_scene` drew.

    Attributes:
        force_scale: arrow length per newton [m/N], for the contact forces and the weight.
        arrow_lengths: finger → drawn arrow length [m] (= |f|·force_scale).
        weight_arrow_length: the weight arrow's length [m] (= m·g·force_scale).
        link_usage: hand geometry name → torque use of the joint moving it (None: none, or no limit).
        link_joint: hand geometry name → the joint moving it ("universe" for the base).
        cones: whether friction cones were drawn (μ set).
        nodes: node name → meshcat path of what was drawn.
        target_W: (3,) the point the camera looks at, in W [m] (the drawing is shifted by −target_W).
    """

    force_scale: float
    arrow_lengths: dict[str, float] = field(default_factory=dict)
    weight_arrow_length: float = 0.0
    link_usage: dict[str, float | None] = field(default_factory=dict)
    link_joint: dict[str, str] = field(default_factory=dict)
    cones: bool = False
    nodes: dict[str, str] = field(default_factory=dict)
    target_W: tuple[float, float, float] = (0.0, 0.0, 0.0)


# ------------------------------------------------------------------------------------------- drawing
def _arrow(vis: Any, tail: np.ndarray, vec: np.ndarray, color: int) -> float:
    """Draw an arrow (shaft + cone head) from ``tail`` along ``vec`` [m]; return its length [m]."""
    import meshcat.geometry as mg

    length = float(np.linalg.norm(vec))
    if length < MIN_ARROW_LENGTH:
        return 0.0
    head = min(ARROW_HEAD_LENGTH, 0.5 * length)
    shaft = length - head
    material = mg.MeshLambertMaterial(color=color)
    vis["shaft"].set_object(mg.Cylinder(shaft, ARROW_SHAFT_RADIUS), material)
    vis["shaft"].set_transform(_translation([0.0, 0.5 * shaft, 0.0]))
    vis["head"].set_object(mg.Cylinder(head, radiusTop=0.0, radiusBottom=ARROW_HEAD_RADIUS), material)
    vis["head"].set_transform(_translation([0.0, shaft + 0.5 * head, 0.0]))
    vis.set_transform(_frame_y_along(vec, tail))
    return length


def _object_geometry(spec: Mapping[str, Any]) -> tuple[Any, np.ndarray, float]:
    """Meshcat geometry of the object, its pose in O, and its bounding radius [m]."""
    import meshcat.geometry as mg

    from handplan.robot.objects import Box, Cylinder, Sphere, object_from_dict

    shape = object_from_dict(spec)
    X_OG = np.eye(4)
    if isinstance(shape, Box):
        geom = mg.Box(list(shape.size))
    elif isinstance(shape, Sphere):
        geom = mg.Sphere(shape.radius)
    elif isinstance(shape, Cylinder):
        geom = mg.Cylinder(shape.length, shape.radius)
        X_OG[:3, :3] = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]  # three.js y → O's z axis
    else:
        tm = shape.as_trimesh()
        geom = mg.TriangularMeshGeometry(np.asarray(tm.vertices), np.asarray(tm.faces))
    return geom, X_OG, float(shape.bounding_radius)


def _package_dirs(result: PlanResult) -> list[str]:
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


def _draw_hand(vis: Any, result: PlanResult) -> tuple[dict[str, float | None], dict[str, str]]:
    """Load the hand's visual meshes at q, coloured by torque use; return per-geometry usage and joint."""
    import pinocchio as pin
    from pinocchio.visualize import MeshcatVisualizer

    urdf = str(result.hand_urdf)
    if not Path(urdf).is_file():
        raise HandError(f"the result's hand URDF {urdf!r} does not exist")
    model = pin.buildModelFromUrdf(urdf)  # fixed base: the URDF root is placed by base_X_W
    visual = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.VISUAL, package_dirs=_package_dirs(result))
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
            g.meshPath = _as_stl(g.meshPath)  # meshcat draws a DAE with its own materials, an STL with ours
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
    vis[NODES["hand"]].set_transform(_as_pose(result.base_X_W, "base_X_W"))
    return link_usage, link_joint


def _as_stl(path: str) -> str:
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


def _ground(vis: Any) -> None:
    import meshcat.geometry as mg

    ticks = np.arange(-GROUND_HALF_WIDTH, GROUND_HALF_WIDTH + 0.5 * GROUND_CELL, GROUND_CELL)
    h = GROUND_HALF_WIDTH
    segs = []
    for t in ticks:
        segs += [[t, -h, 0.0], [t, h, 0.0], [-h, t, 0.0], [h, t, 0.0]]
    pts = np.array(segs, dtype=np.float32).T  # (3, 4·k)
    vis.set_object(mg.LineSegments(mg.PointsGeometry(pts), mg.LineBasicMaterial(color=GROUND_COLOR)))


def _camera(vis: Any, radius: float) -> None:
    """Put the camera at a distance for a scene of this radius [m], looking at the viewer's origin."""
    d = np.asarray(CAMERA_DIRECTION_W, dtype=float)
    d = d / np.linalg.norm(d) * max(CAMERA_MIN_DISTANCE, CAMERA_DISTANCE_FACTOR * radius)
    # meshcat 0.3.2's orbit controls always look at the viewer's origin, so the scene is shifted there
    # instead (see build_scene). The camera sits in a y-up frame rotated +90° about x: an offset
    # (x, y, z) in W is (x, z, −y) there.
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(d[0]), float(d[2]), float(-d[1])]
    )


def build_scene(
    vis: Any,
    result: PlanResult,
    *,
    force_scale: float | None = None,
    show_hand: bool = True,
    show_object: bool = True,
    camera: bool = True,
) -> SceneInfo:
    """Draw a plan result into a meshcat visualizer.

    Args:
        vis: a ``meshcat.Visualizer`` (live, or the in-process recorder :func:`scene_html` uses).
        result: the plan. Parts it lacks (no hand URDF, no forces) are left out.
        force_scale: arrow length per newton [m/N]; default a round number drawing the largest contact
            force about ``ARROW_TARGET_LENGTH`` long (see :func:`nice_force_scale`).
        show_hand: draw the hand (False is for comparison pictures).
        show_object: draw the object.
        camera: aim the default camera at the object: the whole drawing (node ``handplan``) is shifted by
            −COM so the viewer's orbit centre is the object's COM, and meshcat's axes are hidden.

    Returns:
        A :class:`SceneInfo` with the scale and what was drawn.

    Raises:
        HandError: the result names a hand URDF that does not exist.
        ObjectError: the result's object spec is invalid.
    """
    import meshcat.geometry as mg

    vis[ROOT].delete()
    nodes: dict[str, str] = {}
    X_WO = _as_pose(result.X_WO, "X_WO")
    R_WO, p_WO = X_WO[:3, :3], X_WO[:3, 3]
    fingers = list(result.fingers) or [f"contact_{i}" for i in range(len(result.contacts_O))]
    p_OC = np.asarray(result.contacts_O, dtype=float).reshape(-1, 3)  # (n, 3)
    p_WC = p_OC @ R_WO.T + p_WO  # (n, 3)
    f_W = np.asarray(result.forces_W, dtype=float).reshape(-1, 3)  # (n, 3)
    spec = dict(result.object)
    mass = float(spec.get("mass", 0.0) or 0.0)
    com_O = np.asarray(result.com_O if len(result.com_O) else spec.get("com") or [0.0, 0.0, 0.0], dtype=float)
    p_WCom = R_WO @ com_O + p_WO
    weight = mass * DEFAULT_GRAVITY  # [N]

    finite = np.isfinite(f_W).all(axis=1)
    max_f = float(np.linalg.norm(f_W[finite], axis=1).max()) if finite.any() else 0.0
    scale = float(force_scale) if force_scale is not None else nice_force_scale(max_f)
    if not (scale > 0.0 and math.isfinite(scale)):
        raise JobError(f"force_scale must be a positive number [m/N], got {force_scale!r}")

    radius = 0.05
    if spec and show_object:
        geom, X_OG, radius = _object_geometry(spec)
        vis[NODES["object"]].set_object(
            geom, mg.MeshLambertMaterial(color=OBJECT_COLOR, opacity=OBJECT_OPACITY, transparent=True)
        )
        vis[NODES["object"]].set_transform(X_WO @ X_OG)
        nodes["object"] = NODES["object"]
    elif spec:
        from handplan.robot.objects import object_from_dict

        radius = float(object_from_dict(spec).bounding_radius)

    link_usage: dict[str, float | None] = {}
    link_joint: dict[str, str] = {}
    if show_hand and result.hand_urdf and result.q:  # no q: no configuration was found to draw
        link_usage, link_joint = _draw_hand(vis, result)
        nodes["hand"] = NODES["hand"]

    dot = mg.MeshLambertMaterial(color=CONTACT_COLOR)
    for name, p in zip(fingers, p_WC, strict=False):
        node = f"{NODES['contacts']}/{name}"
        vis[node].set_object(mg.Sphere(CONTACT_DOT_RADIUS), dot)
        vis[node].set_transform(_translation(p))
        nodes[f"contact/{name}"] = node

    arrow_lengths: dict[str, float] = {}
    for name, p, f in zip(fingers, p_WC, f_W, strict=False):
        if not np.isfinite(f).all():
            continue
        node = f"{NODES['forces']}/{name}"
        length = _arrow(vis[node], p, f * scale, FORCE_COLOR)
        if length > 0.0:
            arrow_lengths[name] = length
            nodes[f"force/{name}"] = node

    weight_len = 0.0
    if weight > 0.0:
        weight_len = _arrow(vis[NODES["weight"]], p_WCom, np.array([0.0, 0.0, -weight * scale]), WEIGHT_COLOR)
        if weight_len > 0.0:
            nodes["weight"] = NODES["weight"]

    if len(p_WC) >= 2:
        c_W = p_WC.mean(axis=0)
        axis = p_WCom - c_W  # from the contact centroid through the COM: where gravity should point
        if np.linalg.norm(axis) > MIN_ARROW_LENGTH:
            u = axis / np.linalg.norm(axis)
            start = c_W - GRAVITY_LINE_OVERHANG * radius * u
            end = p_WCom + GRAVITY_LINE_OVERHANG * radius * u
            length = float(np.linalg.norm(end - start))
            vis[NODES["gravity_line"]].set_object(
                mg.Cylinder(length, GRAVITY_LINE_RADIUS), mg.MeshBasicMaterial(color=GRAVITY_LINE_COLOR)
            )
            vis[NODES["gravity_line"]].set_transform(_frame_y_along(u, 0.5 * (start + end)))
            nodes["gravity_line"] = NODES["gravity_line"]

    cones = False
    if result.mu is not None and len(result.normals_O) == len(p_WC):
        mu = float(result.mu)
        n_W = np.asarray(result.normals_O, dtype=float).reshape(-1, 3) @ R_WO.T  # (n, 3)
        h = max(CONE_MIN_HEIGHT, max(arrow_lengths.values(), default=0.0))
        material = mg.MeshLambertMaterial(color=CONE_COLOR, opacity=CONE_OPACITY, transparent=True)
        for name, p, n in zip(fingers, p_WC, n_W, strict=False):
            node = f"{NODES['cones']}/{name}"
            # apex (radius 0, three.js top = +y) at the contact, +y along the outward normal
            vis[node].set_object(mg.Cylinder(h, radiusTop=0.0, radiusBottom=mu * h), material)
            vis[node].set_transform(_frame_y_along(n, p - 0.5 * h * n / np.linalg.norm(n)))
            nodes[f"cone/{name}"] = node
        cones = True

    _ground(vis[NODES["ground"]])
    nodes["ground"] = NODES["ground"]
    vis["/Grid"].set_property("visible", False)  # meshcat's own grid has 0.5 m cells: too coarse for a hand

    target = p_WCom if spec else (p_WC.mean(axis=0) if len(p_WC) else np.zeros(3))
    if camera:
        vis[ROOT].set_transform(_translation(-target))  # the orbit centre (viewer origin) at the COM
        vis["/Axes"].set_property("visible", False)  # they would mark the COM, not W's origin
        _camera(vis, max(radius, 0.1))
    return SceneInfo(
        force_scale=scale,
        arrow_lengths=arrow_lengths,
        weight_arrow_length=weight_len,
        link_usage=link_usage,
        link_joint=link_joint,
        cones=cones,
        nodes=nodes,
        target_W=(float(target[0]), float(target[1]), float(target[2])),
    )


# ------------------------------------------------------------------------------------- static page
class _RecordingWindow:
    """A stand-in for meshcat's ViewerWindow that keeps the scene tree in process (no server, no ports).

    It applies commands exactly as meshcat's ZMQ server does (set_object resets a node's properties;
    delete removes a subtree) and renders the page the server's ``get_scene`` renders.
    """

    def __init__(self) -> None:
        from meshcat.servers.tree import SceneTree

        self._new_tree = SceneTree
        self.tree = SceneTree()
        self.zmq_url = None
        self.web_url = None
        self.server_proc = None

    def send(self, command: Any) -> None:
        import umsgpack
        from meshcat.servers.tree import find_node

        data = command.lower()
        kind = data["type"]
        path = [p for p in data.get("path", "").split("/") if p]
        packed = umsgpack.packb(data)
        if kind == "set_object":
            node = find_node(self.tree, path)
            node.object = packed
            node.properties = []
        elif kind == "set_transform":
            find_node(self.tree, path).transform = packed
        elif kind == "set_property":
            find_node(self.tree, path).properties.append(packed)
        elif kind == "set_animation":
            find_node(self.tree, path).animation = packed
        elif kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = self._new_tree()

    def commands(self) -> list[bytes]:
        from meshcat.servers.tree import walk

        out: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                out.append(node.animation)
        return out

    def get_scene(self) -> str:
        return _static_page(self.commands())


def _viewer_js() -> str:
    import meshcat

    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    return path.read_text(encoding="utf-8")


def _static_page(commands: Sequence[bytes], overlay: str = "") -> str:
    """Render the page meshcat's server renders for ``static_html()``, with an optional HTML overlay."""
    js = _viewer_js().replace("</script", "<\\/script")
    calls = "".join(
        'fetch("data:application/octet-binary;base64,{}")\n'
        "    .then(res => res.arrayBuffer())\n"
        "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n".format(
            base64.b64encode(c).decode("ascii")
        )
        for c in commands
    )
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>handplan scene</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#handplan-legend {{ position: absolute; left: 8px; bottom: 8px; padding: 6px 9px; font: 12px sans-serif;
  background: rgba(255,255,255,0.85); border-radius: 4px; color: #222; pointer-events: none; }}
#handplan-legend .sw {{ display: inline-block; width: 10px; height: 10px; margin: 0 3px 0 8px; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
{overlay}
<script>
{js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{calls}
</script>
</body>
</html>
"""


def _legend(result: PlanResult, info: SceneInfo) -> str:
    mm_per_n = info.force_scale * 1000.0
    sw = '<span class="sw" style="background:#{:06x}"></span>{}'
    parts = [
        f"<b>{html_lib.escape(result.hand or 'hand')}</b> · status {html_lib.escape(result.status)}",
        f"arrows: 1 N = {mm_per_n:.4g} mm",
        sw.format(FORCE_COLOR, "contact force"),
        sw.format(WEIGHT_COLOR, "weight m·g at COM"),
        sw.format(GRAVITY_LINE_COLOR, "line centroid→COM"),
    ]
    if info.cones:
        parts.append(sw.format(CONE_COLOR, f"friction cone μ = {result.mu:g}"))
    parts.append(
        "links: torque use "
        + sw.format(_hex(usage_color(0.0)), "0")
        + sw.format(_hex(usage_color(0.5)), "0.5")
        + sw.format(_hex(usage_color(1.0)), "≥1")
        + sw.format(_hex(usage_color(None)), "n/a")
    )
    return '<div id="handplan-legend">' + "<br>".join(parts) + "</div>"


def scene_page(result: PlanResult, *, legend: bool = True, **options: Any) -> tuple[str, SceneInfo]:
    """Return the static scene page and what was drawn; see :func:`scene_html`."""
    import meshcat

    window = _RecordingWindow()
    vis = meshcat.Visualizer(window=window)
    info = build_scene(vis, result, **options)
    return _static_page(window.commands(), _legend(result, info) if legend else ""), info


def scene_html(result: PlanResult, *, legend: bool = True, **options: Any) -> str:
    """Return a self-contained static page of the scene (opens with no network and no server).

    Args:
        result: the plan.
        legend: overlay the force scale and colour key in the page's corner.
        **options: passed to :func:`build_scene` (``force_scale``, ``show_hand``, ...).

    Returns:
        The HTML text: meshcat's viewer JavaScript inlined, followed by the scene's commands.
    """
    return scene_page(result, legend=legend, **options)[0]


def scene_commands(page: str) -> list[dict[str, Any]]:
    """Decode the meshcat commands embedded in a static scene page (ours or meshcat's ``static_html()``)."""
    import umsgpack

    return [umsgpack.unpackb(base64.b64decode(m)) for m in _COMMAND_RE.findall(page)]


def write_scene_html(result: PlanResult, path: str | Path, **options: Any) -> Path:
    """Write the static scene page to ``path`` (folders created); return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(scene_html(result, **options), encoding="utf-8")
    return path


# ---------------------------------------------------------------------------------------- live view
_SERVER_CODE = (
    "from handplan.review.scene import _run_loopback_server; _run_loopback_server(watch_stdin=True)"
)


def _exit_at_end_of_stdin() -> None:
    """In the server process: stdin is a pipe from the viewer; its end means the viewer is gone."""
    with contextlib.suppress(OSError, ValueError):
        while sys.stdin.buffer.read(1):
            pass
    os._exit(0)


def _run_loopback_server(watch_stdin: bool = False) -> None:
    """Run meshcat's ZMQ/websocket bridge with both sockets on 127.0.0.1 (the live server process).

    With ``watch_stdin`` the server exits when its stdin pipe closes: when the process that started it
    ends, however it ends (even by SIGKILL), no server is left behind.
    """
    import tornado.web
    from meshcat.servers import zmqserver as zs

    if watch_stdin:
        threading.Thread(target=_exit_at_end_of_stdin, name="handplan-viewer-watch", daemon=True).start()

    class _LoopbackApp(tornado.web.Application):
        def listen(self, port: int, address: str | None = LOOPBACK, **kwargs: Any) -> Any:  # noqa: D102
            return super().listen(port, address=LOOPBACK, **kwargs)

    class _LoopbackBridge(zs.ZMQWebSocketBridge):
        def make_app(self) -> tornado.web.Application:  # noqa: D102
            return _LoopbackApp(
                [
                    (
                        r"/static/(.*)",
                        zs.StaticFileHandlerNoCache,
                        {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML},
                    ),
                    (r"/", zs.WebSocketHandler, {"bridge": self}),
                ]
            )

    bridge = _LoopbackBridge(host=LOOPBACK)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


@dataclass
class LiveScene:
    """A running meshcat server (bound to 127.0.0.1) showing a plan; stop it with :meth:`close`.

    Attributes:
        url: the page to open in a browser.
        zmq_url: the server's ZeroMQ endpoint.
        vis: the ``meshcat.Visualizer`` connected to it.
        info: what :func:`build_scene` drew.
        server_proc: the server process.
    """

    url: str
    zmq_url: str
    vis: Any
    info: SceneInfo
    server_proc: subprocess.Popen

    def close(self) -> None:
        """Stop the server process (meshcat 0.3.2's ``Visualizer.close()`` is broken)."""
        proc = self.server_proc
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=SERVER_STOP_TIMEOUT)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for stream in (proc.stdin, proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()
        try:
            self.vis.window.zmq_socket.close(linger=0)
        except AttributeError:
            pass

    def __enter__(self) -> LiveScene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _read_line(proc: subprocess.Popen, deadline: float, log: Any = None) -> str:
    import select

    out = proc.stdout
    if out is None:
        raise RuntimeError("the meshcat server was started without a stdout pipe")
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            err = ""
            if log is not None:
                log.seek(0)
                err = log.read().decode(errors="replace")[-2000:]
            raise RuntimeError(f"the meshcat server exited with code {proc.returncode}: {err.strip()}")
        ready, _, _ = select.select([out], [], [], 0.1)
        if ready:
            return out.readline().decode().strip()
    raise RuntimeError(f"the meshcat server printed no URL within {SERVER_START_TIMEOUT} s")


def start_live(result: PlanResult, **options: Any) -> LiveScene:
    """Start a meshcat server on 127.0.0.1, draw the plan into it and return the running :class:`LiveScene`.

    ``options`` go to :func:`build_scene`. The caller must :meth:`LiveScene.close` it (or use ``with``).
    """
    import contextlib
    import io
    import tempfile

    import meshcat
    from meshcat.visualizer import ViewerWindow

    log = tempfile.TemporaryFile()  # the server's stderr (a pipe nobody reads could fill and block it)
    proc = subprocess.Popen(
        [sys.executable, "-u", "-c", _SERVER_CODE],
        stdin=subprocess.PIPE,  # held open by this process: the server exits when it closes
        stdout=subprocess.PIPE,
        stderr=log,
        start_new_session=True,
        bufsize=0,  # unbuffered: select() then sees every line
    )
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        urls: dict[str, str] = {}
        while len(urls) < 2:
            line = _read_line(proc, deadline, log)
            key, sep, value = line.partition("=")
            if sep and key in ("zmq_url", "web_url"):
                urls[key] = value
        with contextlib.redirect_stdout(io.StringIO()):  # ViewerWindow prints the URL; we print it once
            window = ViewerWindow(zmq_url=urls["zmq_url"], start_server=False, server_args=[])
        window.server_proc = proc
        vis = meshcat.Visualizer(window=window)
        info = build_scene(vis, result, **options)
    except BaseException:
        proc.kill()
        proc.wait()
        log.close()
        raise
    log.close()
    return LiveScene(url=urls["web_url"], zmq_url=urls["zmq_url"], vis=vis, info=info, server_proc=proc)


def serve_live(
    result: PlanResult,
    *,
    duration: float | None = None,
    print_fn: Callable[[str], None] | None = None,
    **options: Any,
) -> None:
    """Show the plan in a live meshcat server on 127.0.0.1 until Ctrl-C (or ``duration`` s), then stop it.

    Args:
        result: the plan.
        duration: stop after this many seconds [s]; None waits for Ctrl-C.
        print_fn: where the URL line goes (default: stdout, flushed, so a pipe sees it at once).
        **options: passed to :func:`build_scene`.
    """
    print_fn = print_fn or _print_now
    with _interrupt_on(STOP_SIGNALS):
        try:
            live = start_live(result, **options)
        except KeyboardInterrupt:
            return  # stopped while starting: start_live stopped the server
        try:
            print_fn(f"meshcat scene of {result.hand or 'the plan'}: open {live.url}  (Ctrl-C to stop)")
            print_fn(f"force arrows: 1 N = {live.info.force_scale * 1000:.4g} mm")
            end = math.inf if duration is None else time.monotonic() + duration
            while time.monotonic() < end:
                time.sleep(min(0.2, max(0.0, end - time.monotonic())))
        except KeyboardInterrupt:
            pass
        finally:
            live.close()


def _print_now(text: str) -> None:
    print(text, flush=True)


@contextlib.contextmanager
def _interrupt_on(signals: Sequence[int]) -> Iterator[None]:
    """Make ``signals`` raise KeyboardInterrupt, as SIGINT does, so that the server is stopped on them.

    Python's default SIGTERM ends the process without running ``finally`` blocks, and the server runs in
    its own session (a Ctrl-C on the terminal must reach the viewer only): it would be left running.
    Only the first signal raises (a second one must not cut the server's stop short). Signal handlers
    can only be set in the main thread; elsewhere nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def handler(signum: int, _frame: Any) -> None:
        if not received:
            received.append(signum)
            raise KeyboardInterrupt(signal.Signals(signum).name)

    old = {s: signal.signal(s, handler) for s in signals}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def view(result_path: str | Path, html: str | Path | None = None, **options: Any) -> Path | None:
    """``handplan view``: write the scene of a result.json to ``html``, or serve it live when html is None.

    Ctrl-C, SIGTERM and SIGHUP end a live session: the server is stopped, and this returns.

    Returns:
        The written page's path, or None after a live session.

    Raises:
        JobError: the result file is missing, unreadable or not a plan result, or it has nothing to draw
            (no object and no contacts, as an ``invalid`` result).
        OSError: the page cannot be written.
    """
    try:
        result = read_result(result_path)
    except OSError as e:
        raise JobError(f"cannot read the result file {str(result_path)!r}: {e.strerror or e}") from None
    except (TypeError, ValueError) as e:  # JSON whose keys are a result's but whose values are not
        if isinstance(e, HandplanError):
            raise
        raise JobError(f"result file {str(result_path)!r} is not a handplan plan result: {e}") from None
    if not result.object and not result.contacts_O:
        why = f": {result.reason}" if result.reason else ""
        raise JobError(
            f"result file {str(result_path)!r} has nothing to draw (status {result.status}{why}); "
            "a scene needs a result with an object and contacts"
        )
    if html is not None:
        return write_scene_html(result, html, **options)
    serve_live(result, **options)
    return None
