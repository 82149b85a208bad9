"""Penetration measured independently of handplan.robot.ik: Pinocchio + coal collision models built from the URDF.

handplan.robot.ik measures with Drake's SceneGraph; these helpers rebuild the hand's collision geometry with
Pinocchio (``buildGeomFromUrdfString``) and measure with coal, so a test compares two implementations.
A mesh is measured as its convex hull, as Drake does. Hand pairs checked for self-penetration: geometries
on bodies that are not parent and child of one joint and do not overlap in the zero pose (joints at 0,
clipped to their limits) or the nominal pose: the rule of docs/results.md, implemented anew here.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache

import coal
import numpy as np
import pinocchio as pin

from handplan.results import PlanResult
from handplan.robot.hands import Hand, load_hand

PENETRATION_TOLERANCE_M = 1e-3  # the promise: nothing deeper than 1 mm [m]


@dataclass(frozen=True)
class Measured:
    """Smallest signed distances [m] (negative: penetration) and the links that attain them."""

    hand_object_m: float  # over every hand geometry, the contact tips' included
    hand_object_link: str
    non_tip_object_m: float  # over the geometry not attached to a contacting finger's tip frame
    non_tip_object_link: str
    hand_hand_m: float  # over the checked self pairs
    hand_hand_pair: tuple[str, str]


class CoalHand:
    """A hand's collision geometry as Pinocchio + coal objects."""

    def __init__(self, hand: Hand) -> None:
        self.hand = hand
        xml = hand.resolved_urdf_xml()
        self.model = (
            pin.buildModelFromXML(xml, pin.JointModelFreeFlyer())
            if hand.floating
            else pin.buildModelFromXML(xml)
        )
        self.data = self.model.createData()
        self.geom = pin.buildGeomFromUrdfString(self.model, xml, pin.COLLISION)
        for g in self.geom.geometryObjects:
            if isinstance(g.geometry, coal.BVHModelBase):  # a mesh: its convex hull, as Drake measures it
                g.geometry.buildConvexHull(True, "Qt")
                g.geometry = g.geometry.convex
        self.geom_data = self.geom.createData()
        self.n = len(self.geom.geometryObjects)
        self.k0 = 7 if hand.floating else 0  # first joint coordinate after a free flyer
        self.pairs = self._checked_pairs()

    def link(self, i: int) -> str:
        return self.model.frames[self.geom.geometryObjects[i].parentFrame].name

    def q_vector(self, q: Mapping[str, float], X_WB: np.ndarray) -> np.ndarray:
        qv = pin.neutral(self.model)
        for name, value in q.items():
            qv[self.model.joints[self.model.getJointId(name)].idx_q] = value
        if self.hand.floating:
            qv[:3] = X_WB[:3, 3]
            qv[3:7] = pin.Quaternion(X_WB[:3, :3]).coeffs()
        return qv

    def placements(self, qv: np.ndarray, X_WB: np.ndarray) -> list[coal.Transform3s]:
        """Pose in W of each geometry (a fixed base is mounted at X_WB; a floating one is in qv)."""
        pin.forwardKinematics(self.model, self.data, qv)
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.geom_data)
        mount = pin.SE3.Identity() if self.hand.floating else pin.SE3(X_WB[:3, :3], X_WB[:3, 3])
        out = []
        for i in range(self.n):
            M = mount * self.geom_data.oMg[i]
            out.append(coal.Transform3s(M.rotation, M.translation))
        return out

    def _distance(self, a, Xa, b, Xb) -> float:
        return float(coal.distance(a, Xa, b, Xb, coal.DistanceRequest(), coal.DistanceResult()))

    def self_distances(self, qv: np.ndarray, X_WB: np.ndarray, pairs=None) -> list[tuple[float, str, str]]:
        X = self.placements(qv, X_WB)
        g = self.geom.geometryObjects
        return [
            (self._distance(g[i].geometry, X[i], g[j].geometry, X[j]), self.link(i), self.link(j))
            for i, j in (self.pairs if pairs is None else pairs)
        ]

    def object_distances(self, qv: np.ndarray, X_WB: np.ndarray, shape, X_WG: coal.Transform3s):
        X = self.placements(qv, X_WB)
        g = self.geom.geometryObjects
        return [(self._distance(g[i].geometry, X[i], shape, X_WG), self.link(i)) for i in range(self.n)]

    def floor_distance(self, qv: np.ndarray, X_WB: np.ndarray, floor: float) -> tuple[float, str]:
        """(distance [m], link): the moving geometry's (not on the universe joint) least signed distance above
        the plane z = floor, coal's half space {z ≤ floor}."""
        X = self.placements(qv, X_WB)
        ground, X_I = _ground(floor)
        g = self.geom.geometryObjects
        return min(
            (self._distance(g[i].geometry, X[i], ground, X_I), self.link(i))
            for i in range(self.n)
            if self.hand.floating or self.model.frames[g[i].parentFrame].parentJoint != 0
        )

    def _checked_pairs(self) -> list[tuple[int, int]]:
        m = self.model
        joint = [m.frames[g.parentFrame].parentJoint for g in self.geom.geometryObjects]
        pairs = [
            (i, j)
            for i, j in itertools.combinations(range(self.n), 2)
            if not (
                joint[i] == joint[j] or m.parents[joint[i]] == joint[j] or m.parents[joint[j]] == joint[i]
            )
        ]
        lo, hi = m.lowerPositionLimit[self.k0 :], m.upperPositionLimit[self.k0 :]
        zero = pin.neutral(m)
        zero[self.k0 :] = np.clip(0.0, lo, hi)
        nominal = self.q_vector({j: self.hand.nominal_position(j) for j in self.hand.joint_names}, np.eye(4))
        nominal[self.k0 :] = np.clip(nominal[self.k0 :], lo, hi)
        overlapping = set()
        for qv in (zero, nominal):
            for (d, _, _), ij in zip(self.self_distances(qv, np.eye(4), pairs), pairs, strict=True):
                if d < 0.0:
                    overlapping.add(ij)
        return [ij for ij in pairs if ij not in overlapping]


@cache
def coal_hand(name: str) -> CoalHand:
    return CoalHand(load_hand(name))


def object_shape(obj: Mapping) -> tuple[coal.CollisionGeometry, np.ndarray]:
    """The object of a result (job form) as a coal shape and its pose in the shape frame O (4x4)."""
    kind, size = obj["shape"], obj.get("size")
    if kind == "box":
        return coal.Box(*map(float, size)), np.eye(4)
    if kind == "sphere":
        return coal.Sphere(float(size)), np.eye(4)
    if kind == "cylinder":
        return coal.Cylinder(float(size[0]), float(size[1])), np.eye(4)
    raise NotImplementedError(f"no coal shape for {kind!r} in these tests")


def measure(result: PlanResult) -> Measured:
    """The smallest distances of a planned configuration, measured with Pinocchio + coal."""
    ch = coal_hand(result.hand)
    X_WB = np.asarray(result.X_WB, dtype=float)
    qv = ch.q_vector(result.q, X_WB)
    shape, X_OG = object_shape(result.object)
    X_WG = np.asarray(result.X_WO, dtype=float) @ X_OG
    obj = ch.object_distances(qv, X_WB, shape, coal.Transform3s(X_WG[:3, :3], X_WG[:3, 3]))
    tips = {result.tip_frames[f] for f in result.fingers}
    d_all, link_all = min(obj)
    d_free, link_free = min((d, link) for d, link in obj if link not in tips)
    d_self, a, b = min(ch.self_distances(qv, X_WB))
    return Measured(d_all, link_all, d_free, link_free, d_self, (a, b))


def floor_distances(result: PlanResult, floor: float) -> tuple[float, str, float | None]:
    """(hand [m], link, object [m]): the smallest signed distances above the plane z = floor, by coal.

    The hand's: over the geometry on moving joints (not on Pinocchio's universe joint: welded to W); the
    object's: its coal shape at X_WO (None for a mesh). The floor is coal's half space {z ≤ floor}.
    """
    ch = coal_hand(result.hand)
    X_WB = np.asarray(result.X_WB, dtype=float)
    d_hand, link = ch.floor_distance(ch.q_vector(result.q, X_WB), X_WB, floor)
    if result.object["shape"] not in ("box", "sphere", "cylinder"):
        return d_hand, link, None
    shape, X_OG = object_shape(result.object)
    X_WG = np.asarray(result.X_WO, dtype=float) @ X_OG
    d_obj = ch._distance(shape, coal.Transform3s(X_WG[:3, :3], X_WG[:3, 3]), *_ground(floor))
    return d_hand, link, d_obj


def _ground(floor: float) -> tuple[coal.Halfspace, coal.Transform3s]:
    """The floor as coal's half space {z ≤ floor}, and its (identity) pose."""
    return coal.Halfspace(np.array([0.0, 0.0, 1.0]), float(floor)), coal.Transform3s()


def sphere_grasps(
    count: int,
    seed: int,
    finger_sets: Sequence[tuple[str, ...]] = (
        ("thumb", "index", "middle"),
        ("thumb", "middle", "ring"),
        ("thumb", "index", "ring"),
    ),
    radius_range_m: tuple[float, float] = (0.025, 0.05),
) -> list[tuple[float, dict[str, list[float]]]]:
    """Reachable, penetration-free Allegro sphere grasps: (radius [m], finger -> contact in O [m]).

    Each is made by forward kinematics: a random in-limit configuration whose three fingertip spheres lie
    on a sphere of radius R + tip_radius (R random), kept only when no hand geometry enters the object
    of radius R (tips touch at 0) and no checked pair of links overlaps. O is the sphere's centre.
    """
    hand = load_hand("allegro_right")
    ch = coal_hand(hand.name)
    rng = np.random.default_rng(seed)
    r = hand.tip_radius
    tip_links = {hand.tip_frames[f] for f in hand.fingers}
    out: list[tuple[float, dict[str, list[float]]]] = []
    while len(out) < count:
        q = {j.name: rng.uniform(j.lower, j.upper) for j in hand.joints}
        qv = ch.q_vector(q, np.eye(4))
        pin.framesForwardKinematics(ch.model, ch.data, qv)
        fingers = finger_sets[rng.integers(len(finger_sets))]
        t = np.array([ch.data.oMf[ch.model.getFrameId(hand.tip_frames[f])].translation for f in fingers])
        R = rng.uniform(*radius_range_m)
        rho = R + r  # tip centres are at this distance from the sphere's centre
        a, b, c = t
        ab, ac = b - a, c - a
        normal = np.cross(ab, ac)
        if np.linalg.norm(normal) < 1e-6:
            continue
        circumcentre = a + (ac @ ac * np.cross(normal, ab) + ab @ ab * np.cross(ac, normal)) / (
            2 * normal @ normal
        )
        rc = np.linalg.norm(a - circumcentre)
        if rc >= rho:
            continue
        h = np.sqrt(rho**2 - rc**2) * normal / np.linalg.norm(normal)
        clean = []
        for centre in (circumcentre + h, circumcentre - h):
            X = coal.Transform3s(np.eye(3), centre)
            dist = ch.object_distances(qv, np.eye(4), coal.Sphere(R), X)
            if all(d >= 0.0 or (link in tip_links and d >= -1e-9) for d, link in dist):
                clean.append(centre)
        if not clean or min(ch.self_distances(qv, np.eye(4)))[0] < 0.0:
            continue
        centre = clean[rng.integers(len(clean))]
        out.append(
            (
                R,
                {
                    f: (R * (ti - centre) / np.linalg.norm(ti - centre)).tolist()
                    for f, ti in zip(fingers, t, strict=True)
                },
            )
        )
    return out
