"""Inverse kinematics: a hand configuration whose fingertips meet the contacts at the required attitude.

Drake (``pydrake``) is imported here only, on first use. One :class:`HandModel` is built per hand (and
object collision geometry): a ``MultibodyPlant`` + ``SceneGraph`` diagram holding the hand URDF and a
**free object body** O, with its contexts and the optimization programs built once and reused; a solve
only updates constraint bounds and the initial guess.

The problem :func:`solve_ik` solves, in the decision variables q (hand joints, the palm's free pose for a
floating hand, the object's free pose)::

    p_O(T_i)(q) = p_i + r·n_i            for each finger i   (tip centre in the object frame O)
    R_OT_i(q) a_i = −n_i                 for flat-pad fingers (pad normal a_i in T_i faces the contact)
    R_WO(q) g_O = −ẑ_W                   (the object's gravity direction points down; yaw free)
    q_lower ≤ q ≤ q_upper,  |ζ| = 1      (joint limits, mimic couplings, unit quaternions ζ)
    minimize  Σ w (q_j − q_nominal,j)²   (posture cost over the hand's movable joints)

The gravity condition is imposed as two homogeneous quadratic equalities in the object's quaternion
(``(R(ζ) g_O)_x = (R(ζ) g_O)_y = 0`` times |ζ|², plus ``z < 0``), which is exact and well conditioned,
where an angle-between-vectors bound near zero angle has a vanishing gradient. For a floating hand the
world's rotation about the vertical is a symmetry of the problem, so the object's pose is fixed (at
``X_WO_fixed``, or at ``p_WO`` with the minimal rotation taking g_O to −ẑ) and the palm moves. A flat
pad's direction is a second position constraint on the point ``PAD_AXIS_LENGTH_M·a_i`` of T_i; it is
added only when the positions alone leave it off (for a parallel gripper they nearly fix it, and the
redundant rows slow the solver down).

Strategy: the first attempt starts at the nominal posture (or ``q_seed``) with the object placed to fit
the nominal fingertips (a yaw-only Procrustes fit for a fixed base; a Kabsch fit of the palm for a
floating hand); seeded restarts perturb the joints (the later half uniformly within the limits) and the
object yaw. A fixed-base hand whose fingers share no joint (the TriFinger) with the object pose fixed
separates exactly into one small problem per finger, solved one at a time. With the object free, the
joint problem moves the object and converges far more often than fingers solved against a guessed object
pose, so there the per-finger solve is only the fall-back.

No penetration: each configuration that reaches the contacts is measured (one signed-distance query)
against the object's collision geometry and against itself (every pair of hand geometries whose bodies
are not joined by a joint and do not already overlap in the hand's zero or nominal pose; this filter is
computed once per model). A configuration with any geometry more than :data:`PENETRATION_TOLERANCE_M`
inside the object or inside another link is re-solved (``collision=True``) with a signed-distance
bound on each pair that is inside or close (Drake ``DistanceConstraint``s, an active set grown over a
few rounds): warm-started at it, or, when a restart lands on a configuration already tried, from that
restart's perturbed start. If that fails too, the next restart is tried, within the restart budget.
The contact tips are held to the same rule: their geometry touches the object at the contact (signed
distance 0 for a tip sphere of radius ``tip_radius`` at the tip frame) and no part of it may be deeper
than the tolerance (finger_edu's tip is the end of its lower link's mesh, whose shaft must stay out).
Two tip spheres whose targets are closer than 2·``tip_radius`` fail before any solve. When every
configuration found penetrates, the result fails with a reason naming the deepest pair and its depth.

Every result is verified by forward kinematics of the returned configuration (tips, attitude, pads,
joint limits) and by the penetration measurement before it is reported as a success, whatever the
solver's exit status.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections import OrderedDict
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan._pydrake import pydrake as _drake
from handplan.core._arrays import readonly as _readonly
from handplan.errors import GraspError, HandError
from handplan.robot._mesh_copies import converted_copy

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.hands import Hand

__all__ = [
    "ATTITUDE_TOLERANCE_RAD",
    "PAD_ANGLE_TOLERANCE_RAD",
    "TIP_TOLERANCE_M",
    "PENETRATION_TOLERANCE_M",
    "Clearance",
    "CollisionGeometry",
    "as_collision_geometry",
    "HandModel",
    "IKResult",
    "get_hand_model",
    "solve_ik",
]

Array = NDArray[np.float64]

TIP_TOLERANCE_M = 1e-4  # a verified tip centre is within this of its target [m]
TIP_CONSTRAINT_HALF_WIDTH_M = 1e-6  # half-width of the tip position constraint box in the program [m]
PAD_AXIS_LENGTH_M = 0.05  # lever along a flat pad's normal whose end point fixes the pad's direction [m]
PAD_ANGLE_TOLERANCE_RAD = 1e-3  # a verified flat pad faces −n within this [rad]
ATTITUDE_TOLERANCE_RAD = 1e-3  # a verified gravity direction is within this of −ẑ_W [rad]
GRAVITY_Z_MAX = -0.5  # (R_WO g_O)_z·|ζ|² must be below this: selects the downward hemisphere [-]
POSTURE_WEIGHT = 1e-1  # weight of the posture cost [1/rad²] (or [1/m²] for prismatic joints)
DEFAULT_RESTARTS = 8  # random restarts after the first (nominal) attempt
RESTART_SPREAD = 0.3  # early restarts perturb each joint by up to this fraction of its range [-]
WIDE_RESTART_FRACTION = 0.5  # the later half of the restarts sample the joints uniformly in their limits
JOINT_LIMIT_TOLERANCE = 1e-6  # a verified joint is within its limits by this [rad] or [m]
RESTART_PALM_ANGLE_RAD = 0.4  # restart perturbation of a floating palm's orientation [rad]
RESTART_PALM_SHIFT_M = 0.02  # restart perturbation of a floating palm's position [m]
FREE_POSITION_BOUND_M = 10.0  # bound on free-body positions (keeps the program bounded) [m]
PENETRATION_TOLERANCE_M = 1e-3  # a verified configuration has no geometry deeper than this in another [m]
# Signed-distance lower bound of a bounded pair in the collision re-solve [m]. Slightly apart rather than
# touching: two boxes at exactly zero distance make Drake abort in its box–box gradient (drake#21947).
MIN_DISTANCE_M = 1e-4
# The contact tips' geometry touches the object (distance 0 at the contact): its bound sits below 0 so the
# touch is feasible, within the tolerance; it only bounds how deep the rest of that link may go.
TIP_MIN_DISTANCE_M = -0.5 * PENETRATION_TOLERANCE_M  # [m]
ACTIVE_PAIR_DISTANCE_M = 0.005  # pairs closer than this when a re-solve starts are bounded in it [m]
COLLISION_ROUNDS = 3  # solves of one re-solve, each bounding more pairs where the last one pushed some in
REPORT_NEAR_DISTANCE_M = 0.02  # a report's distances: pairs nearer than this first, the rest if needed [m]
SAME_CONFIGURATION_TOLERANCE = 1e-3  # restarts that land within this of each other found the same q [rad, m]
OBJECT_NAME = "object"  # how a reason or a report names the object in a pair
OBJECT_BODY_MASS_KG = 0.1  # placeholder inertia of the free object body (IK is kinematic) [kg]
OBJECT_BODY_RADIUS_M = 0.05  # placeholder inertia radius of the free object body [m]
OBJECT_BODY_NAME = "handplan_object"
SNOPT_OPTIONS: Mapping[str, float | int | str] = {
    "Verify level": -1,  # no finite-difference gradient check (Drake gives exact gradients)
    "Major feasibility tolerance": 1e-8,  # relative; the tips are checked in [m] by FK afterwards
    "Major optimality tolerance": 1e-4,  # the posture cost needs no tight optimum
    "Major iterations limit": 200,
    "Iterations limit": 10000,
}
IPOPT_OPTIONS: Mapping[str, float | int | str] = {"tol": 1e-8, "max_iter": 500, "print_level": 0}
# A collision re-solve that has not found its way out in this many iterations rarely does: the next
# restart is the better use of the time (a re-solve that succeeds takes a few tens).
COLLISION_MAJOR_ITERATIONS = 60
SNOPT_COLLISION_OPTIONS: Mapping[str, float | int | str] = {
    "Major iterations limit": COLLISION_MAJOR_ITERATIONS
}
IPOPT_COLLISION_OPTIONS: Mapping[str, float | int | str] = {"max_iter": 3 * COLLISION_MAJOR_ITERATIONS}
SHAPE_KINDS = ("box", "sphere", "cylinder", "convex")


# ---------------------------------------------------------------------------------------------------------
# Inputs and results
# ---------------------------------------------------------------------------------------------------------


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


def as_collision_geometry(obj: Any) -> CollisionGeometry | None:
    """Convert a :mod:`handplan.robot.objects` shape to a :class:`CollisionGeometry` (passes one or None through).

    Boxes, spheres and cylinders map one to one; a mesh is checked as the convex hull of its vertices.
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
        return CollisionGeometry.convex(np.asarray(obj.as_trimesh().vertices, dtype=float))
    raise GraspError(
        f"cannot use {obj!r} as collision geometry; accepted: a handplan.robot.objects shape "
        f"({', '.join(('box', 'sphere', 'cylinder', 'mesh'))}) or a CollisionGeometry"
    )


def _pose_tuple(X: ArrayLike | None) -> tuple[tuple[float, ...], ...]:
    M = np.eye(4) if X is None else np.asarray(X, dtype=float)
    if M.shape != (4, 4):
        raise GraspError(f"a pose must be a 4x4 matrix, got shape {M.shape}")
    return tuple(tuple(map(float, row)) for row in M)


@dataclass(frozen=True)
class Clearance:
    """Smallest signed distances of a configuration [m]: negative is penetration depth.

    Each minimum comes with the pair that attains it: link names, or a link and ``"object"``. A minimum
    is NaN (pair empty) when there is nothing to measure: no object geometry, or no checked hand pairs.

    Attributes:
        hand_object_m: over the hand geometry that does not touch the object (every link but the contact
            tips' geometry) against the object.
        hand_object_pair: (link, "object").
        tip_object_m: over the contact tips' geometry (each contacting finger's tip link, or the links
            welded to it when it has none) against the object: about 0 where a tip touches.
        tip_object_pair: (link, "object").
        hand_hand_m: over the checked pairs of hand geometries (see :class:`HandModel`).
        hand_hand_pair: (link, link).
    """

    hand_object_m: float = math.nan
    hand_object_pair: tuple[str, ...] = ()
    tip_object_m: float = math.nan
    tip_object_pair: tuple[str, ...] = ()
    hand_hand_m: float = math.nan
    hand_hand_pair: tuple[str, ...] = ()

    @property
    def depth_m(self) -> float:
        """Deepest penetration over all measured pairs [m] (≤ 0 when nothing penetrates)."""
        d = [x for x in (self.hand_object_m, self.tip_object_m, self.hand_hand_m) if not math.isnan(x)]
        return -min(d, default=math.inf)

    @property
    def clean(self) -> bool:
        """No pair deeper than :data:`PENETRATION_TOLERANCE_M`."""
        return self.depth_m <= PENETRATION_TOLERANCE_M

    def describe(self) -> str:
        """The pairs deeper than the tolerance, deepest first, e.g. "link 'link_2.0' 12.4 mm inside the object"."""
        items = []
        for d, pair in (
            (self.hand_object_m, self.hand_object_pair),
            (self.tip_object_m, self.tip_object_pair),
            (self.hand_hand_m, self.hand_hand_pair),
        ):
            if not math.isnan(d) and -d > PENETRATION_TOLERANCE_M:
                a, b = pair
                what = (
                    f"link {a!r} {-d * 1e3:.1f} mm inside the object"
                    if b == OBJECT_NAME
                    else f"links {a!r} and {b!r} {-d * 1e3:.1f} mm inside each other"
                )
                items.append((d, what))
        return "; ".join(w for _, w in sorted(items))


@dataclass(frozen=True)
class IKResult:
    """Outcome of :func:`solve_ik`.

    Attributes:
        success: True when the solver converged *and* forward kinematics of ``q`` confirms every tip
            within :data:`TIP_TOLERANCE_M`, the attitude within :data:`ATTITUDE_TOLERANCE_RAD` and any
            flat pad's direction within :data:`PAD_ANGLE_TOLERANCE_RAD`.
        solver: name of the solver that produced ``q`` (``"SNOPT"`` or ``"IPOPT"``).
        time_s: wall time of the whole call [s].
        max_tip_error_m: largest distance between a tip centre and its target, recomputed by FK [m].
        attitude_error_rad: angle between R_WO g_O and −ẑ_W, recomputed by FK [rad].
        q: joint name -> position [rad] or [m], the hand's movable joints only.
        X_WB: (4, 4) pose of the hand base (URDF root) in W; for a fixed base the mount.
        X_WO: (4, 4) pose of the object frame O in W.
        restarts_used: number of random restarts after the first attempt (0: the first attempt worked).
        collision_checked: True when the hand–object distances of ``q`` were measured (the model has the
            object's collision geometry); hand–hand distances are always measured. A success with it
            True has no geometry deeper than :data:`PENETRATION_TOLERANCE_M` in the object.
        reason: empty on success, otherwise why it failed.
        tip_errors_m: (n,) per-finger tip errors recomputed by FK [m], in finger order.
        fingers: the fingers, in the order of the contacts.
        pad_angle_error_rad: for flat-pad fingers (``hand.pad_normals``), the largest angle between a
            pad's normal and −n_i, recomputed by FK [rad]; 0 for spherical tips.
        clearance: the signed distances measured at ``q`` (negative: penetration), see :class:`Clearance`.
    """

    success: bool
    solver: str
    time_s: float
    max_tip_error_m: float
    attitude_error_rad: float
    q: dict[str, float]
    X_WB: Array
    X_WO: Array
    restarts_used: int
    collision_checked: bool
    reason: str
    tip_errors_m: Array = field(default_factory=lambda: _readonly(np.zeros(0)))
    fingers: tuple[str, ...] = ()
    pad_angle_error_rad: float = 0.0
    clearance: Clearance = field(default_factory=Clearance)


# ---------------------------------------------------------------------------------------------------------
# Small geometry helpers (numpy only)
# ---------------------------------------------------------------------------------------------------------


def _quat_rotation_forms() -> Array:
    """Return A (3, 3, 4, 4) with R(ζ)[k, j] = ζᵀ A[k, j] ζ for a unit quaternion ζ = (w, x, y, z)."""
    # R = (w² − |v|²) I + 2 v vᵀ + 2 w [v]×, each entry a quadratic form in ζ.
    A = np.zeros((3, 3, 4, 4))
    for k in range(3):
        A[k, k, 0, 0] += 1.0
        for m in range(3):
            A[k, k, 1 + m, 1 + m] -= 1.0
        for j in range(3):
            A[k, j, 1 + k, 1 + j] += 1.0
            A[k, j, 1 + j, 1 + k] += 1.0
    # 2 w [v]×: [v]× = [[0, −z, y], [z, 0, −x], [−y, x, 0]]
    cross = {
        (0, 1): (3, -1.0),
        (0, 2): (2, 1.0),
        (1, 0): (3, 1.0),
        (1, 2): (1, -1.0),
        (2, 0): (2, -1.0),
        (2, 1): (1, 1.0),
    }
    for (k, j), (idx, sign) in cross.items():
        A[k, j, 0, idx] += sign
        A[k, j, idx, 0] += sign
    return A


_QUAT_FORMS = _quat_rotation_forms()


def _rotation_taking(a: Array, b: Array) -> Array:
    """Return the minimal rotation R (3, 3) with R a = b for unit vectors a, b."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    v = np.cross(a, b)
    c = float(a @ b)
    if c < -1.0 + 1e-12:  # opposite: rotate by π about any axis ⟂ a
        axis = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-6:
            axis = np.cross(a, [0.0, 1.0, 0.0])
        axis /= np.linalg.norm(axis)
        return 2.0 * np.outer(axis, axis) - np.eye(3)
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1.0 + c)


def _rot_z(psi: float) -> Array:
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _yaw_fit(c_W0: Array, t_W: Array) -> tuple[float, Array]:
    """Yaw ψ and translation p minimizing Σ |R_z(ψ) c_i + p − t_i|² for (n, 3) point sets."""
    c_bar, t_bar = c_W0.mean(axis=0), t_W.mean(axis=0)
    cc, tt = c_W0 - c_bar, t_W - t_bar  # (n, 3)
    s = float(np.sum(cc[:, 0] * tt[:, 1] - cc[:, 1] * tt[:, 0]))
    c = float(np.sum(cc[:, 0] * tt[:, 0] + cc[:, 1] * tt[:, 1]))
    psi = math.atan2(s, c) if abs(s) + abs(c) > 0 else 0.0
    return psi, t_bar - _rot_z(psi) @ c_bar


def _kabsch(a: Array, b: Array) -> tuple[Array, Array]:
    """Rotation R and translation p minimizing Σ |R a_i + p − b_i|² for (n, 3) point sets."""
    a_bar, b_bar = a.mean(axis=0), b.mean(axis=0)
    H = (a - a_bar).T @ (b - b_bar)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    return R, b_bar - R @ a_bar


def _angle_to_down(v_W: Array) -> float:
    """Angle [rad] between v_W and −ẑ_W."""
    v = v_W / np.linalg.norm(v_W)
    return float(math.atan2(math.hypot(v[0], v[1]), -v[2]))


def _random_rotation_small(rng: np.random.Generator, angle: float) -> Array:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    th = rng.uniform(-angle, angle)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K


def _rot_to_quat(R: Array) -> Array:
    RotationMatrix = _drake("math").RotationMatrix

    return RotationMatrix(R).ToQuaternion().wxyz()


# ---------------------------------------------------------------------------------------------------------
# The model
# ---------------------------------------------------------------------------------------------------------


@dataclass
class _Program:
    """One reusable MathematicalProgram: its variables and the bindings whose bounds a solve updates."""

    prog: Any
    fingers: tuple[str, ...]
    tip_constraints: dict[str, Any]  # finger -> PositionConstraint evaluator
    pad_constraints: dict[str, Any]  # finger -> PositionConstraint on a point along its pad normal
    box: Any  # BoundingBoxConstraint over all q
    gravity: tuple[Any, Any, Any]  # QuadraticConstraint evaluators: x, y components and z sign
    posture: Any = None  # the posture cost's QuadraticCost evaluator


class HandModel:
    """A hand's Drake model with a free object body, built once and reused by :func:`solve_ik`.

    Attributes:
        hand: the :class:`handplan.robot.hands.Hand`.
        geometry: the object's :class:`CollisionGeometry`, or None (the object is a bare frame).
        plant, scene_graph, diagram: the Drake systems; ``context`` the diagram context,
            ``plant_context`` the plant's subcontext (both created once).
        joint_index: movable hand joint name -> index into the plant's position vector q.
        joint_names: the movable hand joints in plant order.
        finger_q: finger -> indices into q of that finger's joints (from ``hand.finger_joints``).
        base_q: indices of the floating palm's 7 positions (quaternion wxyz, then xyz), or empty.
        object_q: indices of the object's 7 positions (quaternion wxyz, then xyz).
        separable: True when each finger can be solved on its own (fixed base, fingers share no joint).
        geometry_link: collision geometry id -> the link it belongs to (``"object"`` for the object's).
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
            instances = parser.AddModelsFromString(_drake_urdf_text(hand), "urdf")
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
            q0[self.base_q[:4]] = _rot_to_quat(X_WB[:3, :3])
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
        self.set_q(q)
        query = self.scene_graph.get_query_output_port().Eval(self.sg_context)
        return [
            (p.id_A, p.id_B, float(p.distance))
            for p in query.ComputeSignedDistancePairwiseClosestPoints(max_distance)
        ]

    def clearance(self, q: Array, fingers: Sequence[str], max_distance: float = math.inf) -> Clearance:
        """Smallest signed distances at q [m]: hand–object, contact tips–object, hand–hand (checked pairs).

        ``fingers`` are the contacting fingers, whose :attr:`tip_geometry` counts as the tips'. Pairs
        farther apart than ``max_distance`` [m] are not computed (a minimum over none is NaN): a check for
        penetration needs only ``max_distance = 0``. With the default (all pairs) the near pairs are
        computed first and the far ones only when a kind of pair has none near.
        """
        tips = {g for f in fingers for g in self.tip_geometry[f]}
        best = self._closest_pairs(q, tips, min(max_distance, REPORT_NEAR_DISTANCE_M))
        expected = {"self"} if self.checked_hand_pairs else set()
        if self.object_geometry_ids:
            expected |= {"tip"} if tips else set()
            expected |= (
                {"hand"} if len(self.geometry_link) - len(self.object_geometry_ids) > len(tips) else set()
            )
        if max_distance > REPORT_NEAR_DISTANCE_M and not expected <= best.keys():
            best = self._closest_pairs(q, tips, max_distance)
        nothing = (math.nan, ())
        (ho, hop), (to, top), (hh, hhp) = (best.get(k, nothing) for k in ("hand", "tip", "self"))
        return Clearance(ho, hop, to, top, hh, hhp)

    def _closest_pairs(
        self, q: Array, tips: set[Any], max_distance: float
    ) -> dict[str, tuple[float, tuple[str, ...]]]:
        """Kind ("hand", "tip" or "self") -> (smallest signed distance [m], its pair) over the near pairs."""
        obj = set(self.object_geometry_ids)
        best: dict[str, tuple[float, tuple[str, ...]]] = {}
        for a, b, d in self._pair_distances(q, max_distance):
            if a in obj or b in obj:
                h = b if a in obj else a
                kind, pair = ("tip" if h in tips else "hand"), (self.geometry_link[h], OBJECT_NAME)
            else:
                kind, pair = "self", (self.geometry_link[a], self.geometry_link[b])
            if kind not in best or d < best[kind][0]:
                best[kind] = (d, pair)
        return best

    def q_dict(self, q: Array) -> dict[str, float]:
        """Joint name -> position of the hand's movable joints."""
        return {n: float(q[self.joint_index[n]]) for n in self.joint_names}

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
            q[self.joint_index[name]] = v
        if X_WB is not None and self.base_q.size:
            X = np.asarray(X_WB, dtype=float)
            q[self.base_q[:4]] = _rot_to_quat(X[:3, :3])
            q[self.base_q[4:]] = X[:3, 3]
        if X_WO is not None:
            X = np.asarray(X_WO, dtype=float)
            q[self.object_q[:4]] = _rot_to_quat(X[:3, :3])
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
            prog = self._build_program(fingers, with_pads)
            self._programs[key] = prog
        return prog

    def _build_program(self, fingers: tuple[str, ...], with_pads: bool) -> _Program:
        drake_ik = _drake("multibody.inverse_kinematics")
        PositionConstraint = drake_ik.PositionConstraint
        drake_solvers = _drake("solvers")
        MathematicalProgram = drake_solvers.MathematicalProgram
        QuadraticConstraint = drake_solvers.QuadraticConstraint

        plant = self.plant
        prog = MathematicalProgram()
        q = prog.NewContinuousVariables(self.nq, "q")
        box = prog.AddBoundingBoxConstraint(self.q_lower, self.q_upper, q).evaluator()
        for idx in (self.base_q, self.object_q):
            if idx.size:
                prog.AddConstraint(_unit_quaternion_constraint(), q[idx[:4]])
        for i, m, mult, off in self.mimic:
            prog.AddLinearEqualityConstraint(np.array([[1.0, -mult]]), np.array([off]), q[[i, m]])
        tips = {}
        for f in fingers:
            c = PositionConstraint(
                plant,
                self.object_frame,
                np.zeros(3),
                np.zeros(3),
                self.tip_frames[f],
                np.zeros(3),
                self.plant_context,
            )
            prog.AddConstraint(c, q)
            tips[f] = c
        pads = {}
        for f in fingers:
            if with_pads and f in self.pad_axes:
                c = PositionConstraint(
                    plant,
                    self.object_frame,
                    np.zeros(3),
                    np.zeros(3),
                    self.tip_frames[f],
                    PAD_AXIS_LENGTH_M * self.pad_axes[f],
                    self.plant_context,
                )
                prog.AddConstraint(c, q)
                pads[f] = c
        zero_Q = np.zeros((4, 4))
        grav = []
        for _ in range(2):
            g = QuadraticConstraint(
                zero_Q, np.zeros(4), 0.0, 0.0, QuadraticConstraint.HessianType.kIndefinite
            )
            prog.AddConstraint(g, q[self.object_q[:4]])
            grav.append(g)
        gz = QuadraticConstraint(
            zero_Q, np.zeros(4), -np.inf, GRAVITY_Z_MAX, QuadraticConstraint.HessianType.kIndefinite
        )
        prog.AddConstraint(gz, q[self.object_q[:4]])
        grav.append(gz)
        W = POSTURE_WEIGHT * np.eye(self.hand_q.size)
        cost = prog.AddQuadraticErrorCost(W, self.q_nominal[self.hand_q], q[self.hand_q]).evaluator()
        return _Program(prog, fingers, tips, pads, box, (grav[0], grav[1], grav[2]), cost)


def _drake_urdf_text(hand: Hand) -> str:
    """Rewrite the hand URDF for Drake: visuals dropped (IK needs none), STL collision meshes as OBJ.

    Drake's proximity engine reads only .obj/.vtk/.gltf meshes; an STL collision mesh is converted once
    (with trimesh) into a per-user temporary folder. Mesh references become absolute paths.
    """
    import xml.etree.ElementTree as ET

    root = ET.parse(hand.urdf).getroot()
    for link in root.iter("link"):
        for vis in list(link.findall("visual")):
            link.remove(vis)
    for mesh in root.iter("mesh"):
        path = hand.resolve_uri(mesh.get("filename", ""))
        if path.suffix.lower() == ".stl":
            path = converted_copy(path, ".obj")
        mesh.set("filename", path.resolve().as_uri())
    return ET.tostring(root, encoding="unicode")


def _unit_quaternion_constraint() -> Any:
    QuadraticConstraint = _drake("solvers").QuadraticConstraint

    return QuadraticConstraint(
        2.0 * np.eye(4), np.zeros(4), 1.0, 1.0, QuadraticConstraint.HessianType.kPositiveSemidefinite
    )


def _make_solver() -> tuple[str, Any, Any, Any]:
    """(solver name, solver, options, options of the collision re-solves)."""
    drake_solvers = _drake("solvers")
    IpoptSolver = drake_solvers.IpoptSolver
    SnoptSolver = drake_solvers.SnoptSolver
    SolverOptions = drake_solvers.SolverOptions

    options, collision_options = SolverOptions(), SolverOptions()
    snopt = SnoptSolver()
    if snopt.available() and snopt.enabled():
        for opts, extra in ((options, {}), (collision_options, SNOPT_COLLISION_OPTIONS)):
            for k, v in {**SNOPT_OPTIONS, **extra}.items():
                opts.SetOption(snopt.solver_id(), k, v)
        return "SNOPT", snopt, options, collision_options
    ipopt = IpoptSolver()
    if ipopt.available() and ipopt.enabled():  # pragma: no cover - SNOPT ships with the wheel
        for opts, extra in ((options, {}), (collision_options, IPOPT_COLLISION_OPTIONS)):
            for k, v in {**IPOPT_OPTIONS, **extra}.items():
                opts.SetOption(ipopt.solver_id(), k, v)
        return "IPOPT", ipopt, options, collision_options
    raise HandError("neither SNOPT nor IPOPT is available in this Drake build")  # pragma: no cover


MODEL_CACHE_SIZE = 16  # hand models (hand × object geometry) kept per process, least recently used dropped
_MODEL_CACHE: OrderedDict[tuple[Any, ...], HandModel] = OrderedDict()
_MODEL_CACHE_LOCK = threading.Lock()


def _hand_key(hand: Hand) -> tuple[Any, ...]:
    """Everything of a Hand that the model or a solve depends on (Hand itself compares by identity)."""
    return (
        hand.name,
        str(hand.urdf),
        bool(hand.floating),
        float(hand.tip_radius),
        tuple(hand.fingers),
        tuple(sorted(hand.tip_frames.items())),
        tuple(sorted((j, hand.nominal_position(j)) for j in hand.joint_names)),
        tuple(np.asarray(hand.X_WB, dtype=float).ravel().round(12)),
    )


def get_hand_model(hand: Hand, object_geometry: Any = None) -> HandModel:
    """Return the cached :class:`HandModel` of ``hand`` with ``object_geometry`` (built on first use).

    Args:
        hand: a :class:`handplan.robot.hands.Hand`.
        object_geometry: the object's collision geometry in O (a :class:`CollisionGeometry` or a
            :mod:`handplan.robot.objects` shape), or None for a bare object frame.

    Returns:
        The same model object for equal (hand, geometry) pairs; at most ``MODEL_CACHE_SIZE`` models are
        kept (least recently used dropped).
    """
    object_geometry = as_collision_geometry(object_geometry)
    key = (_hand_key(hand), object_geometry)
    with _MODEL_CACHE_LOCK:
        model = _MODEL_CACHE.get(key)
        if model is None:
            model = HandModel(hand, object_geometry)
            _MODEL_CACHE[key] = model
            while len(_MODEL_CACHE) > MODEL_CACHE_SIZE:  # a batch over many object sizes stays bounded
                _MODEL_CACHE.popitem(last=False)
        else:
            _MODEL_CACHE.move_to_end(key)
        return model


def model_cache_info() -> dict[str, int]:
    """Count the cached hand models (for tests and diagnostics)."""
    return {"models": len(_MODEL_CACHE)}


# ---------------------------------------------------------------------------------------------------------
# Solving
# ---------------------------------------------------------------------------------------------------------


def _check_inputs(
    model: HandModel, p_OC: ArrayLike, n_O: ArrayLike, g_O: ArrayLike, fingers: Sequence[str] | None
) -> tuple[Array, Array, Array, tuple[str, ...]]:
    hand = model.hand
    p = np.asarray(p_OC, dtype=float)
    n = np.asarray(n_O, dtype=float)
    g = np.asarray(g_O, dtype=float).reshape(-1)
    if p.ndim != 2 or p.shape[1] != 3:
        raise GraspError(f"p_OC must have shape (n, 3), got {p.shape}")
    if n.shape != p.shape:
        raise GraspError(f"n_O must have the shape of p_OC {p.shape}, got {n.shape}")
    if g.shape != (3,) or not np.all(np.isfinite(g)) or np.linalg.norm(g) < 1e-12:
        raise GraspError(f"g_O must be a finite nonzero 3-vector, got {np.asarray(g_O)!r}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(n))):
        raise GraspError("p_OC and n_O must be finite")
    norms = np.linalg.norm(n, axis=1)
    if np.any(norms < 1e-12):
        raise GraspError(f"contact normals must be nonzero, got norms {norms}")
    fingers_t = tuple(hand.fingers[: p.shape[0]]) if fingers is None else tuple(fingers)
    for f in fingers_t:
        if f not in hand.fingers:
            raise GraspError(f"unknown finger {f!r}; fingers of {hand.name} are: {', '.join(hand.fingers)}")
    if len(set(fingers_t)) != len(fingers_t):
        raise GraspError(f"fingers must be distinct, got {fingers_t}")
    if len(fingers_t) != p.shape[0]:
        raise GraspError(
            f"{p.shape[0]} contacts but {len(fingers_t)} fingers {fingers_t} "
            f"(hand {hand.name} has {len(hand.fingers)}: {', '.join(hand.fingers)})"
        )
    return p, n / norms[:, None], g / np.linalg.norm(g), fingers_t


def _gravity_forms(g_O: Array) -> tuple[Array, Array, Array]:
    """4x4 Q_k (for 0.5 ζᵀ Q ζ) with 0.5 ζᵀ Q_k ζ = |ζ|² (R(ζ) g_O)_k, k = x, y, z."""
    Qx, Qy, Qz = (2.0 * np.einsum("j,jab->ab", g_O, _QUAT_FORMS[k]) for k in range(3))
    return Qx, Qy, Qz


_DISABLED_GRAVITY_FORMS = (np.zeros((4, 4)), np.zeros((4, 4)), -2.0 * np.eye(4))


@dataclass
class _Task:
    """One solve_ik call's data, shared by the solve stages."""

    fingers: tuple[str, ...]
    tips: Array  # (n, 3) tip-centre targets in O [m]
    normals: Array  # (n, 3) outward unit normals in O
    g: Array  # (3,) unit gravity direction in O
    Qg: tuple[Array, Array, Array]  # gravity quadratic forms
    R0: Array  # (3, 3) R_WO with g down and yaw 0
    lower: Array  # (nq,) bounds on q (object pose pinned when fixed)
    upper: Array
    X_WO0: Array  # (4, 4) object pose of the first guess
    object_fixed: bool
    rng: np.random.Generator
    restarts: int

    def tip(self, f: str) -> Array:
        return self.tips[self.fingers.index(f)]

    def pad(self, f: str) -> Array:
        """Target in O of the point PAD_AXIS_LENGTH_M along finger f's pad normal (the pad faces −n)."""
        i = self.fingers.index(f)
        return self.tips[i] - PAD_AXIS_LENGTH_M * self.normals[i]


@dataclass
class _Check:
    tip_errors: Array  # (n,) [m]
    attitude: float  # [rad]
    pad_angle: float  # [rad], largest over the flat-pad fingers (0 for none)
    joint_violation: float  # [rad] or [m], largest excursion past a joint limit or mimic coupling

    @property
    def ok(self) -> bool:
        return (
            float(self.tip_errors.max(initial=0.0)) <= TIP_TOLERANCE_M
            and self.attitude <= ATTITUDE_TOLERANCE_RAD
            and self.pad_angle <= PAD_ANGLE_TOLERANCE_RAD
            and self.joint_violation <= JOINT_LIMIT_TOLERANCE
        )


def _check(model: HandModel, q: Array, task: _Task, fingers: tuple[str, ...] | None = None) -> _Check:
    """Verify q by forward kinematics: tip errors, attitude and pad directions (of ``fingers``)."""
    fingers = task.fingers if fingers is None else fingers
    idx = [task.fingers.index(f) for f in fingers]
    model.set_q(q)
    errs, pad = [], 0.0
    for f, i in zip(fingers, idx, strict=True):
        X_OT = model.plant.CalcRelativeTransform(model.plant_context, model.object_frame, model.tip_frames[f])
        errs.append(float(np.linalg.norm(X_OT.translation() - task.tips[i])))
        if f in model.pad_axes:
            a = X_OT.rotation().matrix() @ model.pad_axes[f]
            pad = max(pad, float(math.acos(np.clip(-a @ task.normals[i], -1.0, 1.0))))
    R_WO = model.object_frame.CalcPoseInWorld(model.plant_context).rotation().matrix()
    qh, lo, hi = q[model.hand_q], model.q_lower[model.hand_q], model.q_upper[model.hand_q]
    viol = float(np.max(np.maximum(lo - qh, qh - hi), initial=0.0))
    for i, m, mult, off in model.mimic:
        viol = max(viol, abs(q[i] - mult * q[m] - off))
    return _Check(np.array(errs), _angle_to_down(R_WO @ task.g), pad, viol)


def _solve_program(
    model: HandModel,
    prg: _Program,
    task: _Task,
    lower: Array,
    upper: Array,
    x0: Array,
    options: Any = None,
) -> tuple[bool, Array]:
    """Update the cached program's bounds for ``task``, solve from x0; (solver success, q)."""
    MathematicalProgramResult = _drake("solvers").MathematicalProgramResult

    h = TIP_CONSTRAINT_HALF_WIDTH_M
    for f, c in prg.tip_constraints.items():
        c.set_bounds(task.tip(f) - h, task.tip(f) + h)
    for f, c in prg.pad_constraints.items():
        c.set_bounds(task.pad(f) - h, task.pad(f) + h)
    object_fixed = bool(np.all(lower[model.object_q] == upper[model.object_q]))
    for k in range(3):
        # A fixed object pose carries the attitude (checked by the caller): the gravity rows are then made
        # trivially true (0 = 0, and −|ζ|² = −1 ≤ GRAVITY_Z_MAX), as their bounds cannot be changed.
        prg.gravity[k].UpdateCoefficients(
            _DISABLED_GRAVITY_FORMS[k] if object_fixed else task.Qg[k], np.zeros(4)
        )
    prg.box.set_bounds(lower, upper)
    result = MathematicalProgramResult()
    model._solver.Solve(prg.prog, x0, model._options if options is None else options, result)
    q = np.asarray(result.GetSolution(prg.prog.decision_variables()), dtype=float)
    return bool(result.is_success()), q


def solve_ik(
    model: HandModel,
    p_OC: ArrayLike,
    n_O: ArrayLike,
    g_O: ArrayLike,
    *,
    X_WO_fixed: ArrayLike | None = None,
    p_WO: ArrayLike | None = None,
    fingers: Sequence[str] | None = None,
    seed: int = 0,
    restarts: int = DEFAULT_RESTARTS,
    q_seed: Mapping[str, float] | None = None,
    collision: bool = True,
) -> IKResult:
    """Find hand joint positions whose fingertips touch the contacts with the object at the gravity attitude.

    Args:
        model: from :func:`get_hand_model`.
        p_OC: (n, 3) contact points in O [m], one per finger, in finger order.
        n_O: (n, 3) outward unit surface normals at the contacts, in O (normalized here). A spherical
            tip's centre goes to p + r·n; a flat pad (``hand.pad_normals``) also turns to face −n.
        g_O: (3,) the gravity direction expressed in O (normalized here); R_WO g_O is made −ẑ_W.
        X_WO_fixed: (4, 4) fix the object pose in W (its R_WO must already satisfy R_WO g_O ≈ −ẑ_W).
        p_WO: (3,) object position in W [m]: for a floating hand the object's pose is then fixed there
            (default the origin); for a fixed-base hand the position is fixed and the yaw stays free
            (default: both free). Ignored when ``X_WO_fixed`` is given.
        fingers: the finger of each contact (default the hand's first n fingers).
        seed: seed of the random restarts (the result is reproducible for a given seed).
        restarts: number of random restarts after the first attempt from the nominal posture.
        q_seed: joint name -> initial value for the first attempt (e.g. a previous solution).
        collision: also keep the hand out of the object's collision geometry (when the model has one).

    Returns:
        An :class:`IKResult`; ``success`` False with a ``reason`` when no verified solution was found.

    Raises:
        GraspError: on malformed contacts, normals, gravity direction, finger names or ``X_WO_fixed``.
    """
    t_start = time.perf_counter()
    p, n, g, fingers_t = _check_inputs(model, p_OC, n_O, g_O, fingers)
    hand = model.hand
    targets = p + float(hand.tip_radius) * n  # (n, 3) tip centres in O
    R0 = _rotation_taking(g, np.array([0.0, 0.0, -1.0]))  # R_WO with yaw 0

    # Object pose: fixed (given / floating hand) or free with an initial guess.
    fixed_X_WO: Array | None = None
    if X_WO_fixed is not None:
        fixed_X_WO = np.asarray(X_WO_fixed, dtype=float)
        if fixed_X_WO.shape != (4, 4):
            raise GraspError(f"X_WO_fixed must be a 4x4 pose, got shape {fixed_X_WO.shape}")
        tilt = _angle_to_down(fixed_X_WO[:3, :3] @ g)
        if tilt > ATTITUDE_TOLERANCE_RAD:
            raise GraspError(
                f"X_WO_fixed puts g_O at {tilt:.3g} rad from -z_W (accepted: <= "
                f"{ATTITUDE_TOLERANCE_RAD:g} rad)"
            )
    elif hand.floating:
        fixed_X_WO = np.eye(4)
        fixed_X_WO[:3, :3] = R0
        if p_WO is not None:
            fixed_X_WO[:3, 3] = np.asarray(p_WO, dtype=float).reshape(3)

    with model._lock:
        x0 = model.q_nominal.copy() if q_seed is None else model.q_full(q_seed)
        X_WO0 = fixed_X_WO if fixed_X_WO is not None else _fit_object_pose(model, fingers_t, targets, R0, x0)
        if fixed_X_WO is None and p_WO is not None:
            X_WO0 = X_WO0.copy()
            X_WO0[:3, 3] = np.asarray(p_WO, dtype=float).reshape(3)
        lower, upper = model.q_lower.copy(), model.q_upper.copy()
        if fixed_X_WO is not None:
            lower[model.object_q] = upper[model.object_q] = model.q_full({}, X_WO=fixed_X_WO)[model.object_q]
        elif p_WO is not None:  # fixed-base hand: the object's position is given, its yaw stays free
            lower[model.object_q[4:]] = upper[model.object_q[4:]] = np.asarray(p_WO, dtype=float).reshape(3)
        task = _Task(
            fingers_t,
            targets,
            n,
            g,
            _gravity_forms(g),
            R0,
            lower,
            upper,
            X_WO0,
            fixed_X_WO is not None,
            np.random.default_rng(seed),
            int(restarts),
        )
        x0 = _place(model, x0, X_WO0, task)

        overlap = _overlapping_tips(model, task)
        search = _Search(False, x0, 0, "", 0) if overlap else _solve_clean(model, task, x0, collision)
        q = search.q
        check = _check(model, q, task)
        clearance = search.clearance or model.clearance(q, fingers_t)  # every pair, for the report
        success = search.ok and check.ok and clearance.clean
        reason = overlap or ("" if success else _search_failure_reason(search, check, clearance, collision))
        X_WB = (
            model.pose_in_world(q, model.base_frame) if hand.floating else np.asarray(hand.X_WB, dtype=float)
        )
        X_WO = model.pose_in_world(q, model.object_frame)
        q_named = model.q_dict(q)
    return IKResult(
        success=bool(success),
        solver=model.solver_name,
        time_s=time.perf_counter() - t_start,
        max_tip_error_m=float(check.tip_errors.max()),
        attitude_error_rad=float(check.attitude),
        q=q_named,
        X_WB=_readonly(X_WB),
        X_WO=_readonly(X_WO),
        restarts_used=int(search.used),
        collision_checked=bool(model.object_geometry_ids),
        reason=reason,
        tip_errors_m=_readonly(check.tip_errors),
        fingers=fingers_t,
        pad_angle_error_rad=float(check.pad_angle),
        clearance=clearance,
    )


def _overlapping_tips(model: HandModel, task: _Task) -> str:
    """Why two fingertips cannot both be at their contacts, or "".

    A tip is a ball of radius ``tip_radius`` centred at its target p + r·n, whatever the configuration:
    two targets closer than 2r put the balls inside each other by the difference.
    """
    r = float(model.hand.tip_radius)
    if r <= 0.0:
        return ""
    worst: tuple[float, int, int] | None = None
    for i in range(len(task.fingers)):
        for j in range(i + 1, len(task.fingers)):
            depth = 2.0 * r - float(np.linalg.norm(task.tips[i] - task.tips[j]))
            if depth > PENETRATION_TOLERANCE_M and (worst is None or depth > worst[0]):
                worst = (depth, i, j)
    if worst is None:
        return ""
    depth, i, j = worst
    fi, fj = task.fingers[i], task.fingers[j]
    return (
        f"the fingertips of {fi!r} and {fj!r} (links {model.hand.tip_frames[fi]!r} and "
        f"{model.hand.tip_frames[fj]!r}) would be {depth * 1e3:.1f} mm inside each other: their centres "
        f"(contact + r·n) are {(2.0 * r - depth) * 1e3:.1f} mm apart, less than two tip radii "
        f"({2e3 * r:.0f} mm; tolerance {PENETRATION_TOLERANCE_M * 1e3:g} mm)"
    )


def _search_failure_reason(search: _Search, check: _Check, clearance: Clearance, collision: bool) -> str:
    if not search.reached:
        return _failure_reason(check, search.used, search.how)
    resolve = (
        "with collision-constrained re-solves"
        if collision
        else "collision-constrained re-solves off (ik collision: false)"
    )
    return (
        f"inverse kinematics reached the contacts {search.reached} time(s) in {search.used} restart(s) "
        f"({search.how}; {resolve}), but each configuration penetrates (tolerance "
        f"{PENETRATION_TOLERANCE_M * 1e3:g} mm); the least deep has {clearance.describe()}"
    )


def _failure_reason(check: _Check, used: int, how: str) -> str:
    e = float(check.tip_errors.max())
    pad = f", pad angle error {check.pad_angle:.2e} rad" if check.pad_angle > 0 else ""
    return (
        f"inverse kinematics found no verified configuration after {used} restart(s) ({how}); the "
        f"closest had tip error {e * 1e3:.2f} mm (tolerance {TIP_TOLERANCE_M * 1e3:g} mm), attitude "
        f"error {check.attitude:.2e} rad (tolerance {ATTITUDE_TOLERANCE_RAD:g}){pad}: the contacts are "
        f"likely out of the hand's reach"
    )


def _fit_object_pose(
    model: HandModel, fingers: tuple[str, ...], targets: Array, R0: Array, x0: Array
) -> Array:
    """Guess X_WO for a fixed-base hand: gravity down, yaw and position fitting the nominal tips."""
    t_W = np.array([model.tip_positions_W(x0, f) for f in fingers])  # (n, 3)
    c_W0 = targets @ R0.T  # (n, 3) tip targets rotated so gravity is down, yaw 0
    if len(fingers) == 1:
        psi, pos = 0.0, t_W[0] - c_W0[0]
    else:
        psi, pos = _yaw_fit(c_W0, t_W)
    X = np.eye(4)
    X[:3, :3] = _rot_z(psi) @ R0
    X[:3, 3] = pos
    return X


def _place(model: HandModel, x0: Array, X_WO: Array, task: _Task) -> Array:
    """Return x0 with the object at X_WO and a floating palm placed so its nominal tips meet the targets."""
    x = x0.copy()
    x[model.object_q[:4]] = _rot_to_quat(X_WO[:3, :3])
    x[model.object_q[4:]] = X_WO[:3, 3]
    if model.hand.floating:
        tB = np.array([model.tip_positions_B(x0, f) for f in task.fingers])  # (n, 3)
        tW = task.tips @ X_WO[:3, :3].T + X_WO[:3, 3]
        if len(task.fingers) == 1:
            X_WB0 = np.asarray(model.hand.X_WB, dtype=float)
            R, pos = X_WB0[:3, :3], tW[0] - X_WB0[:3, :3] @ tB[0]
        else:
            R, pos = _kabsch(tB, tW)
        x[model.base_q[:4]] = _rot_to_quat(R)
        x[model.base_q[4:]] = pos
    return x


def _perturb(
    model: HandModel, x: Array, rng: np.random.Generator, joints: Array, wide: bool = False
) -> Array:
    """Return x with ``joints`` at random in-limit values: near the nominal posture, or anywhere (wide)."""
    y = x.copy()
    lo, hi = model.q_lower[joints], model.q_upper[joints]
    span = np.where(np.isfinite(hi - lo), hi - lo, 2 * math.pi)
    spread = 1.0 if wide else RESTART_SPREAD
    y[joints] = np.clip(model.q_nominal[joints] + spread * span * rng.uniform(-1, 1, joints.size), lo, hi)
    for i, m, mult, off in model.mimic:
        y[i] = mult * y[m] + off
    return y


@dataclass
class _Search:
    """What :func:`_solve_clean` found."""

    ok: bool  # q reaches the contacts (verified by FK) and penetrates nothing beyond the tolerance
    q: Array  # the clean configuration; else the least deep one that reaches; else the closest attempt
    used: int  # restarts used
    how: str  # the strategy, for reasons
    reached: int  # configurations found that reach the contacts (clean or not)
    clearance: Clearance | None = None  # of q, when measured with every pair (the report's)


@dataclass(frozen=True)
class _Candidate:
    """One attempt of the kinematic search."""

    verified: bool  # q reaches the contacts (FK-verified); False: the closest attempt when restarts ran out
    q: Array  # (nq,)
    start: Array  # (nq,) the start it was solved from
    used: int  # restarts used so far
    how: str  # the strategy


def _solve_clean(model: HandModel, task: _Task, x0: Array, collision: bool) -> _Search:
    """Restart until a configuration reaches the contacts without penetration, within the restart budget.

    Each configuration the kinematic search verifies is measured (one signed-distance query). One that
    penetrates is re-solved with the pairs bounded (``collision``): warm-started at it the first time,
    and, when a later restart's kinematic solve lands on the same configuration again (the posture cost
    often draws restarts to one optimum), from that restart's perturbed start instead. When the re-solve
    fails too, the search goes on to its next restart.
    """
    closest: Array | None = None
    best: tuple[float, Array] | None = None  # (depth [m], q) of the least deep configuration reached
    seen: list[Array] = []  # configurations reached that penetrated
    used, how, reached = 0, "", 0
    for cand in _candidates(model, task, x0):
        used, how = cand.used, cand.how
        if not cand.verified:
            closest = cand.q if closest is None else closest
            continue
        reached += 1
        q = cand.q
        clearance = model.clearance(q, task.fingers)  # all pairs: most first solutions are the answer
        depth = clearance.depth_m
        if depth <= PENETRATION_TOLERANCE_M:
            return _Search(True, q, used, how, reached, clearance)
        if collision:
            again = any(np.max(np.abs(q - s)) <= SAME_CONFIGURATION_TOLERANCE for s in seen)
            seen.append(q)
            q_col = _collision_solve(model, task, cand.start if again else q, q)
            if _check(model, q_col, task).ok:
                depth_col = model.clearance(q_col, task.fingers, 0.0).depth_m
                if depth_col <= PENETRATION_TOLERANCE_M:
                    return _Search(True, q_col, used, how, reached)
                if depth_col < depth:
                    q, depth = q_col, depth_col
        if best is None or depth < best[0]:
            best = (depth, q)
    if best is not None:
        return _Search(False, best[1], used, how, reached)
    return _Search(False, x0 if closest is None else closest, used, how, 0)


def _candidates(model: HandModel, task: _Task, x0: Array) -> Iterator[_Candidate]:
    """Each configuration the kinematic search finds that reaches the contacts, restart after restart.

    When a strategy's restarts run out it yields its closest attempt, with ``verified`` False. A
    separable hand with the object fixed decomposes exactly into one small problem per finger. With the
    object free the joint problem (which moves the object) converges far more often than fingers solved
    against a guessed object pose, so there the per-finger solve is only the fall-back.
    """
    if model.separable and task.object_fixed:
        for verified, q, start, used in _per_finger_candidates(model, task, x0):
            yield _Candidate(verified, q, start, used, "one finger at a time")
        return
    for verified, q, start, used in _joint_candidates(model, task, x0):
        yield _Candidate(verified, q, start, used, "joint problem")
    if model.separable:
        for verified, q, start, used in _per_finger_candidates(model, task, x0):
            yield _Candidate(
                verified, q, start, task.restarts + used, "joint problem, then one finger at a time"
            )


def _joint_candidates(model: HandModel, task: _Task, x0: Array) -> Iterator[tuple[bool, Array, Array, int]]:
    """All fingers (and the free palm / object) in one program, with seeded random restarts."""
    prg = model.program(task.fingers, with_pads=False)
    rng = task.rng
    q = x0
    for k in range(task.restarts + 1):
        x = x0
        if k > 0:
            x = _perturb(model, x0, rng, model.hand_q, wide=k > WIDE_RESTART_FRACTION * task.restarts)
            if not task.object_fixed:  # a new yaw for the object guess
                X = task.X_WO0.copy()
                X[:3, :3] = _rot_z(rng.uniform(-math.pi, math.pi)) @ task.R0
                x = _place(model, x, X, task)
            elif model.hand.floating:  # the palm placed for the perturbed fingers, then jittered
                x = _place(model, x, task.X_WO0, task)
                Quaternion = _drake("common.eigen_geometry").Quaternion
                zeta = x[model.base_q[:4]]
                R = (
                    _random_rotation_small(rng, RESTART_PALM_ANGLE_RAD)
                    @ Quaternion(zeta / np.linalg.norm(zeta)).rotation()
                )
                x[model.base_q[:4]] = _rot_to_quat(R)
                x[model.base_q[4:]] += rng.uniform(-RESTART_PALM_SHIFT_M, RESTART_PALM_SHIFT_M, 3)
        _, q = _solve_program(model, prg, task, task.lower, task.upper, x)
        check = _check(model, q, task)
        if not check.ok and model.pad_axes and check.pad_angle > PAD_ANGLE_TOLERANCE_RAD:
            # flat pads: positions alone nearly fix their direction; finish with the pad constraints
            _, q = _solve_program(model, model.program(task.fingers), task, task.lower, task.upper, q)
            check = _check(model, q, task)
        if check.ok:  # verified by FK, whatever the solver's exit status
            yield True, q, x, k
    yield False, q, x, task.restarts


def _per_finger_candidates(
    model: HandModel, task: _Task, x0: Array
) -> Iterator[tuple[bool, Array, Array, int]]:
    """Each finger alone with the object fixed, in rounds.

    A further round (object free: another object yaw; object fixed: perturbed starts of every finger) is
    only asked for after a configuration that penetrated, or, object free, one a finger could not reach.
    """
    rng = task.rng
    used = 0
    x = x0
    for k in range(task.restarts + 1):
        X_WO = task.X_WO0.copy()
        if k > 0 and not task.object_fixed:  # another yaw, the targets' centroid kept in place
            X_WO[:3, :3] = _rot_z(rng.uniform(-math.pi, math.pi)) @ task.R0
            c = task.tips.mean(axis=0)
            X_WO[:3, 3] = task.X_WO0[:3, :3] @ c + task.X_WO0[:3, 3] - X_WO[:3, :3] @ c
        x = _place(model, x0, X_WO, task)
        start = x.copy()  # each finger's start of the solve that reached its contact
        all_ok = True
        for f in task.fingers:
            idx = model.finger_q[f]
            lo_f, hi_f = x.copy(), x.copy()  # everything pinned at the current x but this finger
            lo_f[idx], hi_f[idx] = task.lower[idx], task.upper[idx]
            prg = model.program((f,))
            for j in range(task.restarts + 1):
                wide = j > WIDE_RESTART_FRACTION * task.restarts
                first = j == 0 and not (k > 0 and task.object_fixed)
                xf = x if first else _perturb(model, x, rng, idx, wide=wide)
                _, qf = _solve_program(model, prg, task, lo_f, hi_f, xf)
                used = max(used, j, k)
                if _check(model, qf, task, (f,)).ok:
                    x = qf
                    start[idx] = xf[idx]
                    break
            else:
                all_ok = False
                break
        if all_ok:
            yield True, x, start, used
        elif k == 0 and task.object_fixed:
            break  # with the object fixed, each finger already had its restarts: one is out of reach
    yield False, x, x0, used


def _collision_solve(model: HandModel, task: _Task, start: Array, q_bad: Array) -> Array:
    """Solve from ``start`` with a lower bound on the signed distance of each pair that is close or inside.

    The bounded pairs are an active set: those within :data:`ACTIVE_PAIR_DISTANCE_M` in ``q_bad`` (the
    configuration that penetrated) or in ``start`` (the contact tips' pairs with the object only when
    they are inside it beyond :data:`TIP_MIN_DISTANCE_M`), then, for up to :data:`COLLISION_ROUNDS`
    solves, the pairs near any that the last solve pushed inside (a round goes on from where the last
    one stopped while that pushes new pairs in or gets less deep). Each pair is its own
    ``DistanceConstraint`` (exact gradients, no penalty over a sum of pairs), added to the cached
    kinematic program for the solve and removed after it; the posture cost is off meanwhile.
    """
    DistanceConstraint = _drake("multibody.inverse_kinematics").DistanceConstraint

    prg = model.program(task.fingers)
    variables = prg.prog.decision_variables()
    tips = {g for f in task.fingers for g in model.tip_geometry[f]}
    obj = set(model.object_geometry_ids)
    bounded: set[tuple[Any, Any]] = set()
    bindings = []

    def bound(qs: Sequence[Array]) -> None:
        for qq in qs:
            for a, b, d in model._pair_distances(qq, ACTIVE_PAIR_DISTANCE_M):
                tip_pair = (a in tips and b in obj) or (b in tips and a in obj)
                if (a, b) in bounded or (tip_pair and d >= TIP_MIN_DISTANCE_M):
                    continue
                lower = TIP_MIN_DISTANCE_M if tip_pair else MIN_DISTANCE_M
                c = DistanceConstraint(model.plant, (a, b), model.plant_context, lower, math.inf)
                bindings.append(prg.prog.AddConstraint(c, variables))
                bounded.add((a, b))

    q = start
    depth = model.clearance(q, task.fingers, 0.0).depth_m
    # A feasibility problem: the posture cost already chose q_bad (or the start); kept, it pulls the fingers
    # back to the parallel nominal posture that made them collide.
    Q0, b0, c0 = prg.posture.Q().copy(), prg.posture.b().copy(), prg.posture.c()
    prg.posture.UpdateCoefficients(np.zeros_like(Q0), np.zeros_like(b0), 0.0)
    try:
        bound([q_bad] if start is q_bad else [q_bad, start])
        for _ in range(COLLISION_ROUNDS):
            _, q = _solve_program(model, prg, task, task.lower, task.upper, q, model._collision_options)
            last, depth = depth, model.clearance(q, task.fingers, 0.0).depth_m
            if depth <= PENETRATION_TOLERANCE_M and _check(model, q, task).ok:
                break
            inside = {(a, b) for a, b, d in model._pair_distances(q, 0.0) if d < -PENETRATION_TOLERANCE_M}
            if not inside - bounded and depth >= last:
                break  # no new pair inside and no progress: another round would not help
            bound([q])
    finally:
        for binding in bindings:
            prg.prog.RemoveConstraint(binding)
        prg.posture.UpdateCoefficients(Q0, b0, c0)
    return q
