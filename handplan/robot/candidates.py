"""Candidate grasps from sampled hand configurations: place the object among the fingertips, snap, filter.

For every sampled configuration (:mod:`handplan.robot.workspace`) and a few object orientations, the
object is placed where its surface best meets the fingertips (a damped Gauss–Newton fit of its position
so that each tip centre lies one tip radius outside the surface), each tip is snapped to its closest
surface point, and the set is kept when

- every tip is within ``snap_tol_m`` of touching (|signed distance − r| small: IK moves it the rest),
- the surface normal at each contact points from the contact to the tip centre (no edge or corner
  contact), or, for a flat pad, against the pad's normal,
- where a tip's collision geometry is not round, it reaches little past the tip sphere along the contact
  direction (:mod:`handplan.robot.tip_geometry`; the object is first turned to face the tips' caps),
- no two fingertip spheres overlap, and every outward normal points away from the COM (the friction
  model needs n·p > 0 about the COM),
- every contact is in an allowed region (when any is given) and in no forbidden one.

The survivors are scored in batch (:func:`score_candidates`): the theorem's attitude (closed form), whether
its forces push inside the friction cones, and an estimate of the Ferrari–Canny ε from the support
function of the primitive wrenches along fixed directions (an upper bound of ε, cheap for thousands).

Frames: B the hand base (URDF root), O the object's shape frame; ``X_BO`` places O in B. For a floating
hand the planner is free to move B, for a fixed one B is the mount (``hand.X_WB``).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from handplan.core.regions import Region, admissible
from handplan.core.statics import optimal_attitude_batch
from handplan.robot.tip_geometry import TIP_EXCESS_MAX_M, cap_axis, tip_excess

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.hands import Hand
    from handplan.robot.objects import Shape
    from handplan.robot.workspace import Workspace

__all__ = [
    "CandidateSet",
    "Funnel",
    "SurfaceQuery",
    "compose_q",
    "generate_candidates",
    "surface_query",
    "score_candidates",
]

CLEARANCE_QUERY_M = 0.01  # sample_clearance measures pairs this near; farther ones count as clear [m]

Array = NDArray[np.float64]

DEFAULT_SNAP_TOL_M = 0.004  # a tip may be this far from touching the surface; IK closes the gap [m]
FIT_JITTER = (
    0.3  # the fit starts from the tips' centroid moved by up to this fraction of the object's reach [-]
)
FIT_ITERATIONS = 5  # Gauss–Newton steps of the object position fit
FIT_DAMPING = 1e-3  # Levenberg damping of the position fit (keeps two-finger fits bounded) [-]
FIT_MAX_STEP_M = 0.05  # largest position step of one Gauss–Newton iteration [m]
CONTACT_NORMAL_MAX_RAD = math.radians(15.0)  # tip centre within this of the contact's normal line [rad]
PAD_NORMAL_MAX_RAD = math.radians(3.0)  # a flat pad faces the surface within this [rad]
PAD_OFFSET_MAX_M = 1e-3  # ... and its contact lies this close to the pad's centre line [m]
PAD_ALIGN_ITERATIONS = 2  # fit iterations that turn the object to face a flat pad (then position steps)
CAP_ALIGN_ITERATIONS = (
    2  # fit iterations that turn the object so its normals face the tips' caps (before them)
)
TIP_CLEARANCE_M = 1e-3  # fingertip spheres of two contacts keep at least this gap [m]
MESH_SURFACE_SAMPLES = 20000  # surface points of a mesh's nearest-point index (≈1 mm apart, hand-sized)
# A point farther than this from every surface sample is measured against the convex hull's planes [m]
# (more than the snap tolerance and a fit step from touching).
MESH_NEAR_M = 0.02
MESH_TANGENT_MAX_SPACINGS = 2.0  # a tangent-plane projection this many sample spacings off is redone exactly
EPSILON_DIRECTIONS = 2048  # wrench directions of the ε estimate
EPSILON_PYRAMID_EDGES = 6  # friction-pyramid edges per contact in the ε estimate
NORMAL_SIDE_MIN = 1e-3  # n·(p − com)/|p − com| must exceed this (normals pointing away from the COM) [-]
LINK_MARGIN_PER_TIP_RADIUS = (
    1.0  # link axis points stay this many tip radii outside (links are ~tip-thick) [-]
)
HULL_CONTACT_TOL_M = 1e-4  # a mesh contact this close to the mesh's convex hull is on it [m]
COMBINED_TRIES = 24  # samples tested per finger and pose (≈15 % of a ball's tips touch a hand-sized box)
COMBINED_POSES_PER_SAMPLES = 16  # independent fingers: one object pose per this many samples × orientations
SPREAD_SLACK_M = (
    0.01  # tips farther apart than the object's diameter plus tip spheres plus this are skipped [m]
)
EPSILON_SEED = 20240613  # fixed seed of the ε-estimate directions (the same directions for every search)


class SurfaceQuery:
    """Closest surface points, outward normals and signed distances of a shape, for (k, 3) points in O.

    Boxes, spheres and cylinders are exact (the shape's own functions). A mesh uses a nearest-point index
    over ``MESH_SURFACE_SAMPLES`` surface samples and the tangent plane of the nearest one, which is exact
    on flat faces and within a fraction of a millimetre elsewhere; :meth:`exact` projects the few points
    that matter with the mesh's exact closest-point search. :meth:`hull_distance` measures against the
    mesh's convex hull, which is what the planner's collision check uses for a mesh.

    Attributes:
        center_O: (3,) the centre c_O of the object's bounding box in O (a primitive's origin) [m].
        radius_m: the farthest the object reaches from c_O [m] (a mesh whose origin lies off its body is
            placed by this, not by its distance from O's origin).
    """

    def __init__(self, shape: Shape, seed: int = 0) -> None:
        self.shape = shape
        self.is_mesh = shape.shape == "mesh"
        self._tree = None
        if self.is_mesh:
            import trimesh
            from scipy.spatial import cKDTree

            mesh = shape.as_trimesh()
            pts, face = trimesh.sample.sample_surface(mesh, MESH_SURFACE_SAMPLES, seed=seed)
            self._samples = np.asarray(pts, dtype=float)
            self._normals = np.asarray(mesh.face_normals[face], dtype=float)
            # unbalanced, 64 points a leaf: the same nearest samples, found ~2.5× faster (surface samples are
            # clustered on a 2D sheet, where the median splits of a balanced tree make deep, thin cells)
            self._tree = cKDTree(self._samples, leafsize=64, balanced_tree=False, compact_nodes=False)
            spacing = math.sqrt(float(mesh.area) / MESH_SURFACE_SAMPLES)  # mean distance between samples [m]
            self._tangent_max = MESH_TANGENT_MAX_SPACINGS * spacing
            lo, hi = mesh.bounds
            self.center_O = 0.5 * (np.asarray(lo) + np.asarray(hi))
            self.radius_m = float(np.linalg.norm(np.asarray(mesh.vertices) - self.center_O, axis=1).max())
            from scipy.spatial import ConvexHull

            self._hull = ConvexHull(np.asarray(mesh.vertices)).equations  # (f, 4): a·x + b ≤ 0 inside
        else:
            self.center_O = np.zeros(3)
            self.radius_m = float(shape.bounding_radius)
            self._hull = None

    def hull_distance(self, P: Array) -> Array:
        """(k,) how far points P (k, 3) are outside the convex hull [m]: the largest facet-plane distance.

        Exact inside (minus the distance to the nearest facet) and along facet normals outside; for the
        convex primitives, the shape's own signed distance.
        """
        if self._hull is None:
            return np.asarray(self.shape.signed_distance(P), dtype=float).reshape(-1)
        return np.max(P @ self._hull[:, :3].T + self._hull[:, 3], axis=1)

    def closest(self, P: Array, refine: bool = False) -> tuple[Array, Array, Array]:
        """(S, n, sd) for points P (k, 3) in O: closest surface points, outward normals, signed distances [m].

        With ``refine``, a mesh point whose tangent-plane projection lands farther than
        ``MESH_TANGENT_MAX_SPACINGS`` sample spacings from its nearest sample (past an edge of its face) is
        projected exactly instead.
        """
        if self._tree is None:
            return self.exact(P)
        # Points farther than MESH_NEAR_M from every sample (no tip that far touches) take the nearest plane
        # of the convex hull instead: a k-d tree's search for them visits thousands of samples (a point on
        # a cylinder's axis is nearly equidistant from all) and was most of a mesh search's time.
        dist, idx = self._tree.query(P, distance_upper_bound=MESH_NEAR_M)
        beyond = ~np.isfinite(dist)
        idx[beyond] = 0
        n = self._normals[idx]
        sd = np.einsum("ki,ki->k", P - self._samples[idx], n)
        if beyond.any():
            planes = P[beyond] @ self._hull[:, :3].T + self._hull[:, 3]  # (k', f) outward facet distances
            j = np.argmax(planes, axis=1)
            n[beyond] = self._hull[j, :3]
            sd[beyond] = planes[np.arange(j.size), j]
        S = P - sd[:, None] * n
        if refine:
            far = np.flatnonzero(np.linalg.norm(S - self._samples[idx], axis=1) > self._tangent_max)
            if far.size:
                S[far], n[far], sd[far] = self.exact(P[far])
        return S, n, sd

    def distance(self, P: Array) -> Array:
        """(k,) signed distances [m] of points P (k, 3) in O (a mesh: to the nearest sample's tangent plane)."""
        if self._tree is None:
            return np.asarray(self.shape.signed_distance(P), dtype=float).reshape(-1)
        return self.closest(P)[2]

    def exact(self, P: Array) -> tuple[Array, Array, Array]:
        """(S, n, sd) by the shape's exact queries (the normal is the one at the projected point S)."""
        if len(P) == 0:
            return np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0)
        S, n, sd = self.shape.closest(np.asarray(P, dtype=float).reshape(-1, 3))
        return S, n, sd


@dataclass(frozen=True)
class Funnel:
    """How many candidates survived each filter (for the search's report and its no-grasp reason).

    Attributes:
        configurations: sampled hand configurations.
        placements: (configuration, orientation) pairs whose tips could fit around the object.
        touching: placements where every tip is within the snap tolerance of the surface.
        links_outside: of those, no joint origin or link midpoint of the hand inside the object.
        clean_contacts: of those, contacts on faces (normal towards the tip or the pad), tips apart,
            normals away from the COM, (meshes) on the convex hull, and where a tip's geometry is not
            round, within its reach past the tip sphere (:mod:`handplan.robot.tip_geometry`).
        in_regions: of those, every contact in an allowed region and none in a forbidden one.
    """

    configurations: int = 0
    placements: int = 0
    touching: int = 0
    links_outside: int = 0
    clean_contacts: int = 0
    in_regions: int = 0

    def to_dict(self) -> dict[str, int]:
        """A JSON-ready dict."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class CandidateSet:
    """Candidate grasps: contact sets on the surface, with the sampled configuration that nearly makes them.

    Attributes:
        fingers: the fingers, in the hand's order (the second axis of the contact arrays).
        sample: (M, F) for each candidate and each of the hand's fingers (``ws.fingers``), the workspace
            sample its joints come from: one sample for all fingers of a hand whose fingers share joints
            (a palm, an arm), one per finger for independent fingers (the TriFinger). See :func:`compose_q`.
        X_BO: (M, 4, 4) pose of the object frame O in the hand base B.
        p_OC: (M, n, 3) contact points on the surface, in O [m].
        n_O: (M, n, 3) outward unit normals at the contacts, in O.
        snap_m: (M,) the largest distance a tip must move to touch its contact [m].
        funnel: the :class:`Funnel` of the generation.
    """

    fingers: tuple[str, ...]
    sample: NDArray[np.int64]
    X_BO: Array
    p_OC: Array
    n_O: Array
    snap_m: Array
    funnel: Funnel = field(default_factory=Funnel)

    def __len__(self) -> int:
        return int(self.sample.shape[0])

    def q_dict(self, ws: Workspace, m: int) -> dict[str, float]:
        """Joint name → position of candidate m's configuration."""
        return {j: float(v) for j, v in zip(ws.joints, compose_q(ws, self.sample[m : m + 1])[0], strict=True)}

    def take(self, idx: NDArray[np.int64]) -> CandidateSet:
        """The candidates at ``idx``, in that order."""
        return CandidateSet(
            self.fingers,
            self.sample[idx],
            self.X_BO[idx],
            self.p_OC[idx],
            self.n_O[idx],
            self.snap_m[idx],
            self.funnel,
        )


def _random_rotations(rng: np.random.Generator, k: int) -> Array:
    """(k, 3, 3) rotations uniform on SO(3) (normalized Gaussian quaternions)."""
    q = rng.normal(size=(4, k))
    q /= np.linalg.norm(q, axis=0)
    w, x, y, z = q
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
        ],
        axis=1,
    )


def _in_ball(rng: np.random.Generator, k: int, radius: float) -> Array:
    """(k, 3) points uniform in a ball of ``radius`` [m] about the origin."""
    v = rng.normal(size=(k, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return v * (radius * rng.random((k, 1)) ** (1.0 / 3.0))


def _pairwise_tip_distances(t: Array) -> Array:
    """(M, n(n−1)/2) distances between the tip centres (M, n, 3)."""
    i, j = np.triu_indices(t.shape[1], k=1)
    return np.linalg.norm(t[:, i] - t[:, j], axis=2)


def compose_q(ws: Workspace, S: NDArray[np.int64]) -> Array:
    """(M, J) joint positions of configurations composed per finger: joint j from sample S[m, owner(j)].

    Joints no single finger owns (palm, arm) come from the first finger's sample.
    """
    owner = np.where(ws.joint_owner >= 0, ws.joint_owner, 0)
    return np.asarray(ws.q)[S[:, owner], np.arange(len(ws.joints))]


def _compose_links(ws: Workspace, S: NDArray[np.int64]) -> Array:
    """(M, L, 3) link points of composed configurations (see :func:`compose_q`)."""
    owner = np.where(ws.link_owner >= 0, ws.link_owner, 0)
    return np.asarray(ws.p_BL)[S[:, owner], np.arange(ws.p_BL.shape[1])]


_TREES: dict[tuple[int, int], tuple[Workspace, Any]] = {}


def _tip_tree(ws: Workspace, col: int) -> Any:
    """A k-d tree of finger ``col``'s tip centres in B (built once per workspace)."""
    from scipy.spatial import cKDTree

    entry = _TREES.get((id(ws), col))
    if entry is None or entry[0] is not ws:
        entry = (ws, cKDTree(np.asarray(ws.p_BT[:, col])))
        _TREES[(id(ws), col)] = entry
    return entry[1]


def _aligned_proposals(
    ws: Workspace, cols: NDArray[np.int64], reach_m: float, r: float, k: int, rows: tuple[int, int]
) -> NDArray[np.int64]:
    """(M, F) one sample for every finger, ``k`` times each: the samples of ``rows`` whose tips could surround it."""
    T = np.asarray(ws.p_BT[rows[0] : rows[1], cols])
    d = _pairwise_tip_distances(T)
    fit = (d.max(axis=1) <= 2.0 * reach_m + SPREAD_SLACK_M) & (d.min(axis=1) >= 2.0 * r + TIP_CLEARANCE_M)
    keep = np.repeat(rows[0] + np.flatnonzero(fit), k)
    return np.repeat(keep[:, None], len(ws.fingers), axis=1)


def _combined_proposals(
    ws: Workspace,
    cols: NDArray[np.int64],
    surface: SurfaceQuery,
    r: float,
    reach_m: float,
    snap_tol_m: float,
    rng: np.random.Generator,
    count: int,
    R: Array,
    centres: Array,
) -> tuple[NDArray[np.int64], Array, Array]:
    """Independent fingers: object poses first, then for each finger a sample whose tip touches the object.

    ``centres`` (count, 3) and ``R`` (count, 3, 3) place the object in B (O's origin at ``centres``); each
    finger's tip cloud is searched (a k-d tree, in the ball of ``reach_m`` about the object's centre c_O) for
    samples whose tip centre is within ``snap_tol_m`` of one tip radius outside the surface, and one of them
    is drawn at random (among COMBINED_TRIES random samples in the ball about the pose).
    Returns the (M, F) samples and the kept poses' R and centres.
    """
    F = len(ws.fingers)
    chosen = np.zeros((count, F), dtype=np.int64)
    ok = np.ones(count, dtype=bool)
    middles = centres + np.einsum("mij,j->mi", R, surface.center_O)  # the object's centre c_O in B
    for c in cols:
        tips = np.asarray(ws.p_BT[:, c])
        hits = _tip_tree(ws, int(c)).query_ball_point(middles, reach_m + snap_tol_m, return_sorted=False)
        lens = np.fromiter((len(h) for h in hits), dtype=np.int64, count=count)
        if not lens.sum():
            return np.zeros((0, F), dtype=np.int64), R[:0], centres[:0]
        owner = np.repeat(np.arange(count), lens)
        idx = np.concatenate([np.asarray(h, dtype=np.int64) for h in hits if h])
        # at most COMBINED_TRIES random samples in each pose's ball are tested for touching
        key = rng.random(owner.size)
        # by owner (ascending already), then key: one float sort in place of lexsort (owner + key < owner + 1)
        order = np.argsort(owner + key, kind="stable")
        owner, idx = owner[order], idx[order]
        start = np.repeat(np.cumsum(lens) - lens, lens)
        tried = np.arange(owner.size) - start < COMBINED_TRIES
        owner, idx = owner[tried], idx[tried]
        x = np.einsum("mji,mj->mi", R[owner], tips[idx] - centres[owner])  # tips in O
        touch = np.abs(surface.distance(x) - r) <= snap_tol_m
        owner, idx = owner[touch], idx[touch]
        first = np.unique(owner, return_index=True)  # the first touching one (a random draw) per pose
        has = np.zeros(count, dtype=bool)
        has[first[0]] = True
        chosen[first[0], c] = idx[first[1]]
        ok &= has
    for c in range(F):  # fingers not in the grasp take the first grasping finger's sample
        if c not in cols:
            chosen[:, c] = chosen[:, cols[0]]
    keep = np.flatnonzero(ok)
    return chosen[keep], R[keep], centres[keep]


_CAP_AXES: dict[tuple[bytes, float], Array | None] = {}  # a tip geometry's cap axis, by its points and radius


def _cap_axis(P: Array, r: float) -> Array | None:
    """:func:`~handplan.robot.tip_geometry.cap_axis` of a tip's points, remembered (the same for every chunk)."""
    key = (np.ascontiguousarray(P, dtype=float).tobytes() + str(P.shape).encode(), float(r))
    if key not in _CAP_AXES:
        if len(_CAP_AXES) > 64:
            _CAP_AXES.clear()
        _CAP_AXES[key] = cap_axis(P, r)
    return _CAP_AXES[key]


def _solve3(A: Array, b: Array) -> Array:
    """The solutions x (M, 3) of A x = b for symmetric positive definite A (M, 3, 3), by the adjugate."""
    a, bb, c = A[:, 0, 0], A[:, 0, 1], A[:, 0, 2]
    d, e, f = A[:, 1, 1], A[:, 1, 2], A[:, 2, 2]
    adj = np.empty_like(A)
    adj[:, 0, 0] = d * f - e * e
    adj[:, 0, 1] = adj[:, 1, 0] = c * e - bb * f
    adj[:, 0, 2] = adj[:, 2, 0] = bb * e - c * d
    adj[:, 1, 1] = a * f - c * c
    adj[:, 1, 2] = adj[:, 2, 1] = bb * c - a * e
    adj[:, 2, 2] = a * d - bb * bb
    det = a * adj[:, 0, 0] + bb * adj[:, 0, 1] + c * adj[:, 0, 2]
    return (adj @ b[:, :, None])[:, :, 0] / det[:, None]


def generate_candidates(
    ws: Workspace,
    hand: Hand,
    shape: Shape,
    fingers: tuple[str, ...],
    *,
    rng: np.random.Generator,
    orientations: int = 4,
    R_BO_fixed: Array | None = None,
    p_BO_fixed: Array | None = None,
    allowed: tuple[Region, ...] = (),
    forbidden: tuple[Region, ...] = (),
    snap_tol_m: float = DEFAULT_SNAP_TOL_M,
    surface: SurfaceQuery | None = None,
    rows: tuple[int, int] | None = None,
    tip_points: Mapping[str, Array] | None = None,
) -> CandidateSet:
    """Contact sets the sampled configurations nearly touch, placed and snapped onto the object.

    A hand whose fingers share joints (a palm, an arm) uses each sampled configuration as a whole, with
    ``orientations`` random object orientations each; a fixed-base hand with independent fingers combines
    fingers from different samples around ``len(ws) · orientations / 4`` random object poses instead.

    Args:
        ws: sampled configurations of ``hand``.
        hand: the hand (tip radius, flat pads).
        shape: the object.
        fingers: the fingers that touch (a subset of ``ws.fingers``, in the hand's order).
        rng: the random generator (object orientations).
        orientations: object orientations tried per configuration (ignored when ``R_BO_fixed`` is given).
        R_BO_fixed: (3, 3) one fixed orientation of O in B, or None for random ones.
        p_BO_fixed: (3,) a fixed position of O in B [m], or None to fit it.
        allowed: regions a contact must lie in (one of them), when any.
        forbidden: regions no contact may lie in.
        snap_tol_m: the farthest a tip may be from touching [m].
        surface: a prepared :class:`SurfaceQuery` of ``shape`` (built here when None).
        rows: the workspace samples (first, stop) to use (default all): a search goes through them in
            chunks. Independent fingers draw ``(stop − first) · orientations / COMBINED_POSES_PER_SAMPLES``
            object poses and combine tips from all samples.
        tip_points: finger → (m, 3) points of its tip geometry in its tip frame T
            (:func:`handplan.robot.tip_geometry.tip_points`), or None to trust the tip sphere. With them a
            contact is kept only where the geometry reaches at most ``TIP_EXCESS_MAX_M`` past the sphere
            along the contact direction, and the object is first turned so that the contact normals face
            the fingers' caps (the fit's first ``CAP_ALIGN_ITERATIONS`` steps; round tips have no cap).

    Returns:
        A :class:`CandidateSet` (possibly empty) with its :class:`Funnel`.
    """
    surface = surface or SurfaceQuery(shape)
    rows = (0, len(ws)) if rows is None else (int(rows[0]), int(min(rows[1], len(ws))))
    r = float(hand.tip_radius)
    cols = np.array([ws.fingers.index(f) for f in fingers], dtype=np.int64)
    n = cols.size
    funnel = {"configurations": rows[1] - rows[0]}
    reach = surface.radius_m + r  # the farthest a touching tip centre is from the object's centre c_O [m]
    c_O = surface.center_O
    independent = not hand.floating and bool(np.all(ws.joint_owner >= 0)) and not hand.shared_joints(fingers)
    k = 1 if R_BO_fixed is not None else int(orientations)
    if independent:
        count = max(1, (rows[1] - rows[0]) * k // COMBINED_POSES_PER_SAMPLES)
        R = _random_rotations(rng, count) if R_BO_fixed is None else np.tile(R_BO_fixed, (count, 1, 1))
        if p_BO_fixed is not None:
            centres = np.tile(np.asarray(p_BO_fixed, dtype=float), (count, 1))
        else:  # object centres where every finger reaches: among the grasping fingers' tip clouds
            tips = np.asarray(ws.p_BT[:, cols]).reshape(-1, 3)
            centres = tips[rng.integers(0, len(tips), count)] + rng.uniform(-reach, reach, (count, 3))
        centres = centres - np.einsum("mij,j->mi", R, c_O)
        S, R, p = _combined_proposals(ws, cols, surface, r, reach, snap_tol_m, rng, count, R, centres)
    else:
        S = _aligned_proposals(ws, cols, reach, r, k, rows)
        M = S.shape[0]
        R = _random_rotations(rng, M) if R_BO_fixed is None else np.tile(R_BO_fixed, (M, 1, 1))
        t = np.asarray(ws.p_BT)[S[:, cols], cols]
        p = (
            np.tile(np.asarray(p_BO_fixed, dtype=float), (M, 1))
            if p_BO_fixed is not None
            # the object's centre among the tips, shifted at random so contacts spread over the faces
            else t.mean(axis=1) - np.einsum("mij,j->mi", R, c_O) + _in_ball(rng, M, FIT_JITTER * reach)
        )
    M = S.shape[0]
    funnel["placements"] = M
    t = np.asarray(ws.p_BT)[S[:, cols], cols]  # (M, n, 3) tip centres in B
    pads = [(fingers.index(f), ws.fingers.index(f)) for f in fingers if f in hand.pad_normals]
    a_B = {
        i: np.einsum("mij,j->mi", np.asarray(ws.R_BT)[S[:, c], c], hand.pad_normals[fingers[i]])
        for i, c in pads
    }
    tip_T = {} if tip_points is None else {i: np.asarray(tip_points[f]) for i, f in enumerate(fingers)}
    tip_T = {i: P for i, P in tip_T.items() if len(P) and fingers[i] not in hand.pad_normals}
    caps = {i: a for i, P in tip_T.items() if (a := _cap_axis(P, r)) is not None}
    tip_T = {i: P for i, P in tip_T.items() if i in caps}  # round tips: the sphere is what touches
    c_B = {i: np.einsum("mij,j->mi", np.asarray(ws.R_BT)[S[:, cols[i]], cols[i]], a) for i, a in caps.items()}
    aligning = CAP_ALIGN_ITERATIONS if caps and not pads and R_BO_fixed is None else 0
    if p_BO_fixed is None:
        for it in range(FIT_ITERATIONS + aligning):
            x = (t - p[:, None, :]) @ R  # (M, n, 3) tips in O: R_BOᵀ (t − p) per row
            _, nrm, sd = surface.closest(x.reshape(-1, 3))
            e = sd.reshape(M, n) - r  # (M, n) how far each tip is from touching
            nB = nrm.reshape(M, n, 3) @ R.transpose(0, 2, 1)  # normals in B
            if it < aligning:
                # turn the object about the tips' centroid so the contact normals face the caps (−n ≈ axis)
                dR = _facing_rotations(nB[:, list(c_B)], -np.stack(list(c_B.values()), axis=1))
                c = t.mean(axis=1)
                R = dR @ R
                p = np.einsum("mij,mj->mi", dR, p - c) + c
                continue
            if pads and it < PAD_ALIGN_ITERATIONS:
                # turn the object about the tips' centroid so the first pad's surface normal faces the pad
                i0, _ = pads[0]
                dR = _rotations_taking(nB[:, i0], -a_B[i0])
                c = t.mean(axis=1)
                R = dR @ R
                p = np.einsum("mij,mj->mi", dR, p - c) + c
                continue
            # residual e_i(p) with ∂e_i/∂p = −n_B,i: solve (JᵀJ + λI) Δ = −Jᵀe with J = −n_B
            A = nB.transpose(0, 2, 1) @ nB + FIT_DAMPING * np.eye(3)
            step = _solve3(A, (e[:, None, :] @ nB)[:, 0])
            norm = np.linalg.norm(step, axis=1, keepdims=True)
            step *= np.minimum(1.0, FIT_MAX_STEP_M / np.maximum(norm, 1e-12))
            p += step
    x = (t - p[:, None, :]) @ R  # (M, n, 3) tips in O
    sd = surface.distance(x.reshape(-1, 3))
    e = np.abs(sd.reshape(M, n) - r)
    keep = e.max(axis=1) <= snap_tol_m
    funnel["touching"] = int(keep.sum())
    # A point of a link's axis inside the object, or closer to it than a link's half thickness (taken as
    # the tip radius), is penetration; the exact check with the links' collision geometry comes later.
    # (A mesh is checked against its convex hull, as the planner's collision check does.)
    idx = np.flatnonzero(keep)
    xl = (_compose_links(ws, S[idx]) - p[idx, None, :]) @ R[idx]  # (M', L, 3) in O
    flat = xl.reshape(-1, 3)
    sd_l = surface.hull_distance(flat)  # a primitive's own signed distance
    keep[idx] = np.all(sd_l.reshape(idx.size, ws.p_BL.shape[1]) > LINK_MARGIN_PER_TIP_RADIUS * r, axis=1)
    funnel["links_outside"] = int(keep.sum())
    idx = np.flatnonzero(keep)
    S, R, p, x, e = S[idx], R[idx], p[idx], x[idx], e[idx]
    a_B = {i: a[idx] for i, a in a_B.items()}
    M = idx.size

    # Contacts and normals: exact for primitives; a mesh's within a fraction of a millimetre (the planner
    # projects them onto the exact surface, and the search re-checks the regions on its projections).
    C, nrm, _ = surface.closest(x.reshape(-1, 3), refine=True)
    C, nrm = C.reshape(M, n, 3), nrm.reshape(M, n, 3)
    good = np.ones(M, dtype=bool)
    if r > 0.0:
        u = x - C
        cos = np.einsum("mni,mni->mn", u, nrm) / np.maximum(np.linalg.norm(u, axis=2), 1e-12)
        good &= np.all(cos >= math.cos(CONTACT_NORMAL_MAX_RAD), axis=1)
    for i, _ in pads:  # a flat pad faces its contact, centred on it
        a_O = np.einsum("mji,mj->mi", R, a_B[i])
        good &= np.einsum("mi,mi->m", a_O, -nrm[:, i]) >= math.cos(PAD_NORMAL_MAX_RAD)
        off = x[:, i] - C[:, i]
        good &= (
            np.linalg.norm(off - np.einsum("mi,mi->m", off, a_O)[:, None] * a_O, axis=1) <= PAD_OFFSET_MAX_M
        )
    for i, P in tip_T.items():  # the tip's geometry, not only its sphere, touches the face
        alive = np.flatnonzero(good)  # only the candidates still standing (a mesh tip has ~1000 points)
        R_BT = np.asarray(ws.R_BT)[S[alive, cols[i]], cols[i]]
        u_T = np.einsum("mji,mjk,mk->mi", R_BT, R[alive], -nrm[alive, i])  # contact direction in T
        good[alive] = tip_excess(P, u_T, r) <= TIP_EXCESS_MAX_M
    targets = C + r * nrm
    if n > 1:
        good &= _pairwise_tip_distances(targets).min(axis=1) >= 2.0 * r + TIP_CLEARANCE_M
    rel = C - np.asarray(shape.com_O)
    side = np.einsum("mni,mni->mn", rel, nrm) / np.maximum(np.linalg.norm(rel, axis=2), 1e-12)
    good &= np.all(side > NORMAL_SIDE_MIN, axis=1)
    if surface.is_mesh:  # a contact in a concavity is inside the hull the planner keeps the hand out of
        good &= np.all(surface.hull_distance(C.reshape(-1, 3)).reshape(M, n) >= -HULL_CONTACT_TOL_M, axis=1)
    funnel["clean_contacts"] = int(good.sum())
    if allowed or forbidden:
        good &= admissible(C.reshape(-1, 3), allowed, forbidden).reshape(M, n).all(axis=1)
    funnel["in_regions"] = int(good.sum())
    idx = np.flatnonzero(good)
    X = np.tile(np.eye(4), (idx.size, 1, 1))
    X[:, :3, :3] = R[idx]
    X[:, :3, 3] = p[idx]
    return CandidateSet(
        fingers=tuple(fingers),
        sample=S[idx].astype(np.int64),
        X_BO=X,
        p_OC=C[idx],
        n_O=nrm[idx],
        snap_m=e[idx].max(axis=1) if idx.size else np.zeros(0),
        funnel=Funnel(**funnel),
    )


def _facing_rotations(a: Array, b: Array) -> Array:
    """(M, 3, 3) rotations R minimizing Σ_k |R a_k − b_k|² for unit vectors a, b (M, k, 3) (Kabsch).

    With one pair (k = 1), the smallest rotation taking a to b.
    """
    if a.shape[1] == 1:
        return _rotations_taking(a[:, 0], b[:, 0])
    H = a.transpose(0, 2, 1) @ b  # Σ_k a_k b_kᵀ
    U, _, Vt = np.linalg.svd(H)
    V = Vt.transpose(0, 2, 1)
    d = np.sign(np.linalg.det(V @ U.transpose(0, 2, 1)))
    V[:, :, 2] *= np.where(d == 0.0, 1.0, d)[:, None]  # V diag(1, 1, d): no reflection
    return V @ U.transpose(0, 2, 1)


def _rotations_taking(a: Array, b: Array) -> Array:
    """(M, 3, 3) the smallest rotations taking unit vectors a (M, 3) to b (M, 3) (antipodes: about a ⟂ axis)."""
    v = np.cross(a, b)
    c = np.einsum("mi,mi->m", a, b)
    K = np.zeros((len(a), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    K -= np.transpose(K, (0, 2, 1))
    scale = 1.0 / np.maximum(1.0 + c, 1e-9)
    out = np.eye(3) + K + np.einsum("mij,mjk->mik", K, K) * scale[:, None, None]
    flip = c < -1.0 + 1e-9
    if np.any(flip):  # opposite vectors: a half turn about an axis perpendicular to a
        ax = np.cross(a[flip], np.where(np.abs(a[flip, :1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]]))
        ax /= np.linalg.norm(ax, axis=1, keepdims=True)
        out[flip] = 2.0 * np.einsum("mi,mj->mij", ax, ax) - np.eye(3)
    return out


@dataclass(frozen=True)
class Scores:
    """Batched scores of candidates.

    Attributes:
        gravity_dir_O: (M, 3) the theorem's attitude of each candidate (gravity direction in O).
        theorem_in_cones: (M,) the theorem's equal-share forces push inside every friction cone.
        epsilon_estimate: (M,) an upper estimate of the Ferrari–Canny ε (support function along
            ``EPSILON_DIRECTIONS`` fixed wrench directions); ≤ 0 means certainly no force closure.
    """

    gravity_dir_O: Array
    theorem_in_cones: NDArray[np.bool_]
    epsilon_estimate: Array


def _unit_directions(k: int, dim: int) -> Array:
    v = np.random.default_rng(EPSILON_SEED).normal(size=(k, dim))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


_EPS_DIRECTIONS = _unit_directions(EPSILON_DIRECTIONS, 6)
_EPS_DIRECTIONS_T = np.ascontiguousarray(_EPS_DIRECTIONS.T)  # (6, D)
SCORE_CHUNK = 64  # candidates whose ε estimate is computed in one product


def score_candidates(cands: CandidateSet, com_O: Array, mass: float, mu: float) -> Scores:
    """The theorem's attitude, whether its forces fit the cones, and the ε estimate, for every candidate.

    Args:
        cands: the candidates.
        com_O: (3,) the centre of mass in O [m].
        mass: the object's mass [kg].
        mu: the friction coefficient.
    """
    M, n = cands.p_OC.shape[:2]
    if M == 0:
        z = np.zeros((0, 3))
        return Scores(z, np.zeros(0, dtype=bool), np.zeros(0))
    p = cands.p_OC - np.asarray(com_O)  # (M, n, 3) at the COM
    nrm = cands.n_O
    g = optimal_attitude_batch(p, mass).gravity_dir_O  # (M, 3); NaN where not prehensile
    cos_cone = 1.0 / math.sqrt(1.0 + mu * mu)
    with np.errstate(invalid="ignore"):
        in_cones = np.all(np.einsum("mi,mni->mn", g, nrm) >= cos_cone, axis=1)
    # primitive wrenches of unit normal forces on the edges of each friction pyramid
    helper = np.where(np.abs(nrm[..., 0:1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(nrm, helper)
    t1 /= np.linalg.norm(t1, axis=2, keepdims=True)
    t2 = np.cross(nrm, t1)
    th = 2.0 * math.pi * np.arange(EPSILON_PYRAMID_EDGES) / EPSILON_PYRAMID_EDGES
    f = (
        -nrm[:, :, None, :]
        + mu * np.cos(th)[None, None, :, None] * t1[:, :, None, :]
        + mu * np.sin(th)[None, None, :, None] * t2[:, :, None, :]
    )  # (M, n, k, 3)
    L = np.linalg.norm(p, axis=2).max(axis=1)  # (M,) the moment scale, as handplan.core.quality
    tau = np.cross(p[:, :, None, :], f) / L[:, None, None, None]
    w = np.concatenate([f, tau], axis=3).reshape(M, -1, 6)  # (M, n·k, 6)
    # min over directions of the hull's support function (max over wrenches), SCORE_CHUNK candidates at a time
    # (the (chunk, n·k, D) products stay in cache: ~4× faster than one (M, n·k, D) array on 1,500 candidates)
    eps = np.empty(M)
    for s in range(0, M, SCORE_CHUNK):
        eps[s : s + SCORE_CHUNK] = (w[s : s + SCORE_CHUNK] @ _EPS_DIRECTIONS_T).max(axis=1).min(axis=1)
    eps = np.where(np.isfinite(g).all(axis=1), eps, -np.inf)
    return Scores(g, in_cones & np.isfinite(g).all(axis=1), eps)


SURFACE_CACHE_SIZE = 8  # prepared shapes kept (a mesh's index costs ~0.1 s to build)


@functools.lru_cache(maxsize=SURFACE_CACHE_SIZE)
def _cached_surface(shape: Shape, seed: int) -> SurfaceQuery:
    return SurfaceQuery(shape, seed=seed)


def surface_query(shape: Shape, seed: int = 0) -> SurfaceQuery:
    """The :class:`SurfaceQuery` of ``shape`` (cached by value: equal shapes share one)."""
    return _cached_surface(shape, int(seed))


def sample_clearance(model: Any, ws: Workspace, cands: CandidateSet, X_WB: Array | None = None) -> Array:
    """(M,) the smallest signed distance [m] of each candidate's sampled configuration.

    Its links (the tips of the candidate's fingers left out: they must touch) against the object and against
    each other; not the floor a fixed base stands on, out of which IK lifts the object and moves the links
    (with it counted, UR5 + Allegro cube searches ran out of candidates: 19 of 20 grasps). The object sits
    at the candidate's ``X_BO``. Uses the Drake model :func:`handplan.robot.ik.get_hand_model` builds for
    the planner.

    Args:
        model: a :class:`handplan.robot.ik.DrakeHandModel` with the object's collision geometry.
        ws: the workspace the candidates were sampled from.
        cands: the candidates.
        X_WB: (4, 4) the base pose in W (default: the identity for a floating hand, the mount otherwise).
    """
    hand = model.hand
    X_WB = np.eye(4) if X_WB is None else np.asarray(X_WB, dtype=float)
    if not hand.floating:
        X_WB = np.asarray(hand.X_WB, dtype=float)
    out = np.full(len(cands), math.inf)
    if not model.object_geometry_ids or len(cands) == 0:
        return out
    with model._lock:  # the model's own measure: tips apart, other links against the object and each other
        for m in range(len(cands)):
            q = model.q_full(cands.q_dict(ws, m), X_WB=X_WB, X_WO=X_WB @ cands.X_BO[m])
            c = model.clearance(q, cands.fingers, max_distance=CLEARANCE_QUERY_M)
            d = [x for x in (c.hand_object_m, c.hand_hand_m) if not math.isnan(x)]
            out[m] = min(d, default=math.inf)
    return out
