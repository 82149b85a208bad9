"""The Drake hand model: a hand URDF and a free object body in one MultibodyPlant, built once and reused.

The plant holds the hand (welded at its mount, or with a free palm) and a free object body O carrying the
object's :class:`~handplan.robot.ik.geometry.CollisionGeometry`; the contexts, the self-collision filter
(pairs that overlap at rest) and the solver are made once, the programs on first use. Drake is imported on
first use only.
"""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan._pydrake import pydrake as _drake
from handplan.core.rotations import quaternion_wxyz
from handplan.errors import HandError
from handplan.robot._mesh_copies import converted_copy
from handplan.robot.ik import _pair_bounds
from handplan.robot.ik._jacobian import _wxyz
from handplan.robot.ik._program import _make_solver, _Program, build_program
from handplan.robot.ik.clearance import (
    FLOOR_NAME,
    OBJECT_NAME,
    Clearance,
    measure_clearance,
    pair_distances,
)
from handplan.robot.ik.geometry import CollisionGeometry

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.hands import Hand

__all__ = ["DrakeHandModel", "drake_urdf_text"]

Array = NDArray[np.float64]

FREE_POSITION_BOUND_M = 10.0  # bound on free-body positions (keeps the program bounded) [m]
OBJECT_BODY_MASS_KG = 0.1  # placeholder inertia of the free object body (IK is kinematic) [kg]
OBJECT_BODY_RADIUS_M = 0.05  # placeholder inertia radius of the free object body [m]
OBJECT_BODY_NAME = "handplan_object"
FLOOR_SIZE_M = 20.0  # side of the floor slab (beyond any reach) [m]
FLOOR_THICKNESS_M = 1.0  # its depth below the floor [m]


class DrakeHandModel:
    """A hand's Drake model with a free object body, built once and reused by :func:`solve_ik`.

    Attributes:
        hand: the :class:`handplan.robot.hands.Hand`.
        geometry: the object's :class:`CollisionGeometry`, or None (the object is a bare frame).
        plant, scene_graph, diagram: the Drake systems; ``context`` the diagram context,
            ``plant_context`` the plant's subcontext (both created once).
        joint_index: movable hand joint name -> index into the plant's position vector q.
        joint_names: the movable hand joints in plant order.
        finger_q: finger -> indices into q of that finger's joints (from ``hand.finger_joints``).
        hand_lower, hand_upper: the limits of the movable hand joints, in ``hand_q`` order [rad] or [m].
        base_q: indices of the floating palm's 7 positions (quaternion wxyz, then xyz), or empty.
        object_q: indices of the object's 7 positions (quaternion wxyz, then xyz).
        separable: True when each finger can be solved on its own (fixed base, fingers share no joint).
        geometry_link: collision geometry id -> the link it belongs to (``"object"`` for the object's,
            ``"floor"`` for the floor's).
        floor_geometry_ids: the floor slab's geometry (one, when ``hand.floor`` is set; else empty).
        tip_geometry: finger -> the geometry that touches the object at its contact: the tip link's, or
            the links' welded to it when it has none (finger_edu's lower link, the Panda's finger).
        excluded_hand_pairs: (link, link) pairs of hand geometries not checked against each other because
            they overlap in the zero pose (joints at 0, clipped to their limits) or the nominal pose;
            Drake's plant already leaves out the pairs of bodies joined by a joint.
        checked_hand_pairs: the number of hand geometry pairs checked for self-penetration.
    """

    def __init__(self, hand: Hand, geometry: CollisionGeometry | None = None) -> None:
        drake_geometry = _drake("geometry")
        Box = drake_geometry.Box
        CollisionFilterDeclaration = drake_geometry.CollisionFilterDeclaration
        Convex = drake_geometry.Convex
        Cylinder = drake_geometry.Cylinder
        GeometrySet = drake_geometry.GeometrySet
        ProximityProperties = drake_geometry.ProximityProperties
        Sphere = drake_geometry.Sphere
        RigidTransform = _drake("math").RigidTransform
        Parser = _drake("multibody.parsing").Parser
        AddMultibodyPlantSceneGraph = _drake("multibody.plant").AddMultibodyPlantSceneGraph
        SpatialInertia = _drake("multibody.tree").SpatialInertia
        DiagramBuilder = _drake("systems.framework").DiagramBuilder
        # the program's and the collision re-solve's constraints: imported with the model (~30 ms), not in
        # the middle of the first solve that needs one
        _drake("multibody.inverse_kinematics")

        self.hand = hand
        self.geometry = geometry
        self._lock = threading.Lock()
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
        parser = Parser(plant)
        for pkg, path in hand.package_map.items():
            if not parser.package_map().Contains(pkg):
                parser.package_map().Add(pkg, str(path))
        drake_log = logging.getLogger("drake")
        level = drake_log.level
        drake_log.setLevel(logging.ERROR)  # URDF inertia/friction warnings are irrelevant to kinematics
        try:
            instances = parser.AddModelsFromString(drake_urdf_text(hand), "urdf")
        except RuntimeError as exc:  # pragma: no cover - a registered hand parses
            raise HandError(
                f"Drake cannot parse the URDF of hand {hand.name!r} ({hand.urdf}): {exc}"
            ) from exc
        finally:
            drake_log.setLevel(level)
        self.model_instances = tuple(instances)

        # The URDF root: the body of the hand's model instances that no joint has as child.
        bodies = [b for mi in instances for b in (plant.get_body(i) for i in plant.GetBodyIndices(mi))]
        children = {plant.get_joint(j).child_body().index() for j in plant.GetJointIndices()}
        roots = [b for b in bodies if b.index() not in children]
        X_WB = np.asarray(hand.X_WB, dtype=float)
        if hand.floating:
            if len(roots) != 1:
                raise HandError(
                    f"floating hand {hand.name!r} must have one free root link, found "
                    f"{[b.name() for b in roots]}"
                )
        else:
            for b in roots:  # a root welded to nothing yet goes on the mount; 'world' is welded already
                plant.WeldFrames(plant.world_frame(), b.body_frame(), RigidTransform(X_WB))
        self.base_body = roots[0] if roots else None

        obj_instance = plant.AddModelInstance(OBJECT_BODY_NAME)
        self.object_body = plant.AddRigidBody(
            OBJECT_BODY_NAME,
            obj_instance,
            SpatialInertia.SolidSphereWithMass(OBJECT_BODY_MASS_KG, OBJECT_BODY_RADIUS_M),
        )
        self.object_geometry_ids: list[Any] = []
        if geometry is not None:
            if geometry.kind == "box":
                shape = Box(*geometry.size)
            elif geometry.kind == "sphere":
                shape = Sphere(geometry.size[0])
            elif geometry.kind == "cylinder":
                shape = Cylinder(*geometry.size)
            else:
                shape = Convex(np.asarray(geometry.vertices, dtype=float).T, "handplan_object_hull")
            gid = plant.RegisterCollisionGeometry(
                self.object_body,
                RigidTransform(np.asarray(geometry.X_OG, dtype=float)),
                shape,
                "object",
                ProximityProperties(),
            )
            self.object_geometry_ids.append(gid)
        # The floor a fixed base stands on (hand.floor): a slab under z = floor on the world body (Drake measures
        # no signed distance between a half space and a mesh); the bodies welded to the world (the base on
        # it) are not checked against it, as Drake filters geometry welded together.
        self.floor_geometry_ids: list[Any] = []
        if hand.floor is not None:
            self.floor_geometry_ids.append(
                plant.RegisterCollisionGeometry(
                    plant.world_body(),
                    RigidTransform([0.0, 0.0, float(hand.floor) - 0.5 * FLOOR_THICKNESS_M]),
                    Box(FLOOR_SIZE_M, FLOOR_SIZE_M, FLOOR_THICKNESS_M),
                    FLOOR_NAME,
                    ProximityProperties(),
                )
            )
        plant.Finalize()
        self.diagram = builder.Build()
        self.plant, self.scene_graph = plant, scene_graph
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = plant.GetMyMutableContextFromRoot(self.context)
        self.sg_context = scene_graph.GetMyMutableContextFromRoot(self.context)
        self.world_frame = plant.world_frame()
        self.object_frame = self.object_body.body_frame()

        # Joints, by name.
        self.nq = plant.num_positions()
        self.joint_index: dict[str, int] = {}
        q_lo = np.full(self.nq, -np.inf)
        q_hi = np.full(self.nq, np.inf)
        for mi in instances:
            for ji in plant.GetJointIndices(mi):
                joint = plant.get_joint(ji)
                if joint.num_positions() == 1:
                    i = joint.position_start()
                    self.joint_index[joint.name()] = i
                    q_lo[i], q_hi[i] = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        self.joint_names = tuple(sorted(self.joint_index, key=self.joint_index.__getitem__))
        self.hand_q = np.array([self.joint_index[n] for n in self.joint_names], dtype=int)
        self.base_q = np.zeros(0, dtype=int)
        if hand.floating and self.base_body is not None:
            s0 = self.base_body.floating_positions_start()
            self.base_q = np.arange(s0, s0 + 7)
        s = self.object_body.floating_positions_start()
        self.object_q = np.arange(s, s + 7)
        for idx in (self.base_q, self.object_q):
            if idx.size:
                q_lo[idx[:4]], q_hi[idx[:4]] = -1.0, 1.0
                q_lo[idx[4:]], q_hi[idx[4:]] = -FREE_POSITION_BOUND_M, FREE_POSITION_BOUND_M
        self.q_lower, self.q_upper = q_lo, q_hi
        self.hand_lower, self.hand_upper = q_lo[self.hand_q], q_hi[self.hand_q]
        for f in hand.fingers:
            for j in hand.finger_joints[f]:
                if j not in self.joint_index:
                    raise HandError(
                        f"hand {hand.name!r} finger {f!r} names joint {j!r}, which is not a "
                        f"movable joint of its URDF; joints are: {', '.join(self.joint_names)}"
                    )
        self.finger_q = {
            f: np.array([self.joint_index[j] for j in hand.finger_joints[f]], dtype=int) for f in hand.fingers
        }
        sets = [set(v.tolist()) for v in self.finger_q.values()]
        covered = set().union(*sets) if sets else set()
        self.separable = (
            not hand.floating
            and sum(len(s) for s in sets) == len(covered)
            and covered == set(self.hand_q.tolist())
        )
        self.tip_frames = {}
        for f in hand.fingers:
            link = hand.tip_frames[f]
            if not plant.HasFrameNamed(link):
                raise HandError(f"hand {hand.name!r} finger {f!r}: tip frame {link!r} is not in its URDF")
            self.tip_frames[f] = plant.GetFrameByName(link)

        # Flat pads (e.g. a parallel gripper): finger -> (3,) unit pad normal in its tip frame.
        self.pad_axes = {
            f: np.asarray(v, dtype=float) / np.linalg.norm(v)
            for f, v in getattr(hand, "pad_normals", {}).items()
            if f in self.tip_frames
        }

        # Nominal configuration: nominal posture (clipped to limits), palm at X_WB, object at the origin.
        q0 = plant.GetDefaultPositions().copy()
        for name in self.joint_names:
            q0[self.joint_index[name]] = hand.nominal_position(name)
        # URDF <mimic> couplings q_j = multiplier·q_m + offset, imposed as linear equalities.
        self.mimic: tuple[tuple[int, int, float, float], ...] = tuple(
            (self.joint_index[j.name], self.joint_index[j.mimic], float(j.multiplier), float(j.offset))
            for j in hand.joints
            if j.mimic is not None and j.name in self.joint_index and j.mimic in self.joint_index
        )
        q0[self.hand_q] = np.clip(q0[self.hand_q], q_lo[self.hand_q], q_hi[self.hand_q])
        for i, m, mult, off in self.mimic:
            q0[i] = mult * q0[m] + off
        if hand.floating:
            q0[self.base_q[:4]] = quaternion_wxyz(X_WB[:3, :3])
            q0[self.base_q[4:]] = X_WB[:3, 3]
        q0[self.object_q] = [1, 0, 0, 0, 0, 0, 0]
        self.q_nominal = q0
        plant.SetPositions(self.plant_context, q0)

        # Collision geometry of the hand, the link each belongs to, and the contact tips' geometry.
        inspector = scene_graph.model_inspector()
        hand_ids = [
            g
            for b in bodies
            for g in plant.GetCollisionGeometriesForBody(b)
            if inspector.GetProximityProperties(g) is not None
        ]
        self.geometry_link: dict[Any, str] = {
            g: plant.GetBodyFromFrameId(inspector.GetFrameId(g)).name() for g in hand_ids
        }
        for g in self.object_geometry_ids:
            self.geometry_link[g] = OBJECT_NAME
        for g in self.floor_geometry_ids:
            self.geometry_link[g] = FLOOR_NAME
        # The geometry that must touch the object at a contact: the tip body's, or, when the tip frame's
        # body has none (finger_edu: the tip is part of the lower link's mesh), that of the bodies welded
        # to it.
        self.tip_geometry: dict[str, list[Any]] = {}
        for f in hand.fingers:
            body = self.tip_frames[f].body()
            geoms = list(plant.GetCollisionGeometriesForBody(body))
            if not geoms:
                geoms = [
                    g
                    for b in plant.GetBodiesWeldedTo(body)
                    if b.index() != plant.world_body().index()
                    for g in plant.GetCollisionGeometriesForBody(b)
                ]
            self.tip_geometry[f] = [g for g in geoms if inspector.GetProximityProperties(g) is not None]
        # Self-collision: Drake already filters the pairs of bodies joined by a joint; the pairs that
        # overlap in the zero or the nominal pose (geometry drawn generously, e.g. the Allegro palm box
        # and the thumb's link_13.0) are filtered too, once, here.
        q_zero = q0.copy()
        q_zero[self.hand_q] = np.clip(0.0, q_lo[self.hand_q], q_hi[self.hand_q])
        for i, m, mult, off in self.mimic:
            q_zero[i] = mult * q_zero[m] + off
        hand_set = set(hand_ids)
        overlapping: set[frozenset[Any]] = set()
        for q_pose in (q_zero, q0):
            for a, b, d in self._pair_distances(q_pose, 0.0):
                if d < 0.0 and a in hand_set and b in hand_set:
                    overlapping.add(frozenset((a, b)))
        self.excluded_hand_pairs: tuple[tuple[str, str], ...] = ()
        if overlapping:
            manager = scene_graph.collision_filter_manager(self.sg_context)
            declaration = CollisionFilterDeclaration()
            names: list[tuple[str, str]] = []
            for ga, gb in sorted((tuple(pair) for pair in overlapping), key=str):
                declaration.ExcludeBetween(GeometrySet([ga]), GeometrySet([gb]))
                la, lb = sorted((self.geometry_link[ga], self.geometry_link[gb]))
                names.append((la, lb))
            manager.Apply(declaration)
            self.excluded_hand_pairs = tuple(sorted(set(names)))
        self.checked_hand_pairs = sum(
            1 for a, b in inspector.GetCollisionCandidates() if a in hand_set and b in hand_set
        ) - len(overlapping)
        plant.SetPositions(self.plant_context, q0)
        self._programs: dict[tuple[Any, ...], _Program] = {}
        self._reach: Any = None  # the Jacobian stage's Pinocchio model (ik._jacobian), built on first use
        self._start_tips: dict[Any, Array] = {}  # (start q, fingers) -> tips in the palm frame (ik._restarts)
        self._pair_bounds: Any = None  # the clearance's box bounds (ik._pair_bounds; False: none)
        self.solver_name, self._solver, self._options, self._collision_options = _make_solver()

    # ---- kinematics ---------------------------------------------------------------------------------

    def set_q(self, q: Array) -> None:
        """Set the plant's positions (the full vector, plant order)."""
        self.plant.SetPositions(self.plant_context, q)

    def tip_positions_O(self, q: Array, fingers: Sequence[str]) -> Array:
        """(n, 3) tip-frame origins in the object frame O for the full position vector q [m]."""
        self.set_q(q)
        return np.array(
            [
                self.plant.CalcRelativeTransform(
                    self.plant_context, self.object_frame, self.tip_frames[f]
                ).translation()
                for f in fingers
            ]
        )

    @property
    def base_frame(self) -> Any:
        """The frame of the hand base B (URDF root); the world frame when the URDF root is 'world'."""
        return self.base_body.body_frame() if self.base_body is not None else self.world_frame

    def tip_positions_W(self, q: Array, finger: str) -> Array:
        """(3,) tip-frame origin of ``finger`` in W for the full position vector q [m]."""
        self.set_q(q)
        return self.tip_frames[finger].CalcPoseInWorld(self.plant_context).translation().copy()

    def tip_positions_B(self, q: Array, finger: str) -> Array:
        """(3,) tip-frame origin of ``finger`` in the hand base frame B for q [m]."""
        self.set_q(q)
        return (
            self.plant.CalcRelativeTransform(self.plant_context, self.base_frame, self.tip_frames[finger])
            .translation()
            .copy()
        )

    def pose_in_world(self, q: Array, frame: Any) -> Array:
        """(4, 4) pose of a frame of the plant in W for the full position vector q."""
        self.set_q(q)
        return frame.CalcPoseInWorld(self.plant_context).GetAsMatrix4()

    def _pair_distances(self, q: Array, max_distance: float) -> list[tuple[Any, Any, float]]:
        """(geometry A, geometry B, signed distance [m]) of the unfiltered pairs closer than max_distance."""
        return pair_distances(self, q, max_distance)

    def clearance(self, q: Array, fingers: Sequence[str], max_distance: float = math.inf) -> Clearance:
        """Smallest signed distances at q [m]; see :func:`~handplan.robot.ik.clearance.measure_clearance`.

        Measured with the model's box bounds (:func:`~handplan.robot.ik._pair_bounds.pair_bounds`, made on
        first use) when it has them.
        """
        return measure_clearance(self, q, fingers, max_distance, _pair_bounds.pair_bounds(self))

    def q_dict(self, q: Array) -> dict[str, float]:
        """Joint name -> position of the hand's movable joints."""
        values = q.tolist()
        return {n: values[self.joint_index[n]] for n in self.joint_names}

    def q_full(
        self, q_named: Mapping[str, float], X_WB: ArrayLike | None = None, X_WO: ArrayLike | None = None
    ) -> Array:
        """Assemble the full position vector from joint values, a palm pose (floating) and an object pose."""
        q = self.q_nominal.copy()
        for name, v in q_named.items():
            if name not in self.joint_index:
                raise HandError(
                    f"unknown joint {name!r} of hand {self.hand.name!r}; joints are: "
                    f"{', '.join(self.joint_names)}"
                )
            if (
                isinstance(v, bool)
                or not isinstance(v, int | float | np.floating | np.integer)
                or not math.isfinite(v)
            ):
                raise HandError(
                    f"joint {name!r} of hand {self.hand.name!r} must be a finite number [rad] or [m], got {v!r}"
                )
            q[self.joint_index[name]] = v
        if X_WB is not None and self.base_q.size:
            X = np.asarray(X_WB, dtype=float)
            q[self.base_q[:4]] = _wxyz(X[:3, :3])
            q[self.base_q[4:]] = X[:3, 3]
        if X_WO is not None:
            X = np.asarray(X_WO, dtype=float)
            q[self.object_q[:4]] = _wxyz(X[:3, :3])
            q[self.object_q[4:]] = X[:3, 3]
        return q

    # ---- programs -----------------------------------------------------------------------------------

    def program(self, fingers: tuple[str, ...], with_pads: bool = True) -> _Program:
        """Return the cached program constraining ``fingers`` (built on first use).

        ``with_pads`` adds the flat-pad direction constraints (only where the hand has flat pads).
        """
        with_pads = with_pads and any(f in self.pad_axes for f in fingers)
        key = (fingers, with_pads)
        prog = self._programs.get(key)
        if prog is None:
            prog = build_program(self, fingers, with_pads)
            self._programs[key] = prog
        return prog


def drake_urdf_text(hand: Hand, keep_collision: set[str] | None = None) -> str:
    """The hand URDF rewritten for Drake, as text (IK and the simulation read the same).

    Visuals are dropped (neither needs them); collision is kept on the links in ``keep_collision`` only
    (None: every link). Drake's proximity engine reads only .obj/.vtk/.gltf meshes, so an STL collision mesh
    is converted once (with trimesh) into a per-user folder; mesh references become absolute paths.
    """
    import xml.etree.ElementTree as ET

    root = ET.parse(hand.urdf).getroot()
    for link in root.iter("link"):
        for vis in list(link.findall("visual")):
            link.remove(vis)
        if keep_collision is not None and link.get("name") not in keep_collision:
            for col in list(link.findall("collision")):
                link.remove(col)
    for mesh in root.iter("mesh"):
        path = hand.resolve_uri(mesh.get("filename", ""))
        if path.suffix.lower() == ".stl":
            path = converted_copy(path, ".obj")
        mesh.set("filename", path.resolve().as_uri())
    return ET.tostring(root, encoding="unicode")
