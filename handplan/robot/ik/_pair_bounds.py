"""Lower bounds on the measured pairs' signed distances, from oriented boxes: the clearance's nearest-first search.

Every collision geometry of the model (the hand's links, the object's, the floor) is enclosed in a box
fixed in its geometry frame G: a box is its own, a sphere, cylinder, capsule or ellipsoid its bounding box,
a mesh or convex shape the bounding box of the convex hull Drake measures it by. At a configuration q the
boxes are placed by the Jacobian stage's forward kinematics of the hand's tree (:class:`~handplan.robot.ik.
_jacobian.ReachModel`, every joint read from q), compiled: a few µs for all. A pair's bound is the largest
gap between its boxes' projections over the 15 separating axes (:func:`~handplan.robot.ik._reach_kernel.
box_gaps`; the enclosing spheres' for pairs beyond any distance asked for): nothing inside the one box is
nearer the other than that, and when negative no penetration is deeper, so Drake's signed distance of the
pair is at least the bound. The clearance asks Drake for the
exact distance of the pairs in the order of their bounds and stops when no bound left can beat what it
found (:func:`~handplan.robot.ik.clearance.measure_clearance`, which :meth:`DrakeHandModel.clearance
<handplan.robot.ik.model.DrakeHandModel.clearance>` hands the model's bounds): the same minima as
Drake's query of every pair, from two or three pairs' distances instead of all (~20–200).

Made once per model and checked against Drake's own geometry poses at the nominal posture, the zero
posture and a few random ones (palm and object moved too). A model the stage cannot represent, a shape
with no box here, or poses that disagree by more than :data:`POSE_TOLERANCE_M` get no bounds; their
clearance reads every pair from Drake's query as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from handplan._pydrake import pydrake as _drake

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik._jacobian import ReachModel
    from handplan.robot.ik.model import DrakeHandModel

__all__ = ["PairBounds", "pair_bounds"]

Array = NDArray[np.float64]

POSE_TOLERANCE_M = 1e-9  # the boxes' kinematics must agree with Drake's geometry poses to this [m], [-]
CHECK_POSES = 4  # random configurations the kinematics is checked at, besides the nominal and zero postures
CHECK_SEED = 0  # their generator's seed [-]


@dataclass(frozen=True)
class PairBounds:
    """A model's boxes and the pairs Drake measures, for :meth:`lower_bounds`.

    Attributes:
        ids: (ng,) the geometries' Drake ids.
        attached: (ng,) what each box is fixed to: a joint of the tree (≥ 0), or
            :data:`~handplan.robot.ik._reach_kernel.PALM`, ``WORLD``, ``OBJECT``.
        R_AG, p_AG, half: (ng, 3, 3), (ng, 3), (ng, 3) the box's axes and centre in that frame [m], and
            its half sizes [m].
        pairs: the pairs Drake's query measures (collision filters applied), as (id_A, id_B), in Drake's
            order (by id): of equally near pairs the first here is the one Drake's query reports first.
        ia, ib: (npairs,) their boxes' indices.
    """

    ids: tuple[Any, ...]
    attached: NDArray[np.int64]
    R_AG: Array
    p_AG: Array
    half: Array
    pairs: tuple[tuple[Any, Any], ...]
    ia: NDArray[np.int64]
    ib: NDArray[np.int64]

    def lower_bounds(self, model: DrakeHandModel, q: Array, cutoff: float = math.inf) -> Array:
        """(npairs,) lower bounds [m] on the pairs' signed distances at the full position vector q.

        A bound above ``cutoff`` [m] may be a looser one (that of the boxes' enclosing spheres).
        """
        from handplan.robot.ik._jacobian import reach_model
        from handplan.robot.ik._reach_kernel import box_gaps

        R_WG, p_WG = _box_frames(model, reach_model(model), self, q)
        return box_gaps(R_WG, p_WG, self.half, self.ia, self.ib, float(cutoff))


def pair_bounds(model: DrakeHandModel) -> PairBounds | None:
    """The model's :class:`PairBounds`, made and checked on first use (None: the model has none)."""
    if model._pair_bounds is None:
        model._pair_bounds = _build(model) or False
    return model._pair_bounds or None


def _box_frames(model: DrakeHandModel, rm: ReachModel, pb: PairBounds, q: Array) -> tuple[Array, Array]:
    from handplan.robot.ik._reach_kernel import box_frames

    return box_frames(
        rm.pl_R,
        rm.pl_p,
        rm.parents,
        rm.kinds,
        rm.axes,
        rm.drake_q,
        np.ascontiguousarray(q, dtype=float),
        bool(model.hand.floating),
        model.base_q,
        rm.X_WB,
        model.object_q,
        pb.attached,
        pb.R_AG,
        pb.p_AG,
    )


def _build(model: DrakeHandModel) -> PairBounds | None:
    from handplan.robot.ik._jacobian import reach_model
    from handplan.robot.ik._reach_kernel import OBJECT, PALM, WORLD

    rm = reach_model(model)
    if not rm.supported:
        return None
    plant, inspector = model.plant, model.scene_graph.model_inspector()
    ids = tuple(model.geometry_link)
    attached, R_AG, p_AG, half, centres = [], [], [], [], []
    for g in ids:
        box = _box(inspector, g)
        if box is None:
            return None
        c_G, h = box
        centres.append(c_G)
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(g))
        X_BG = inspector.GetPoseInFrame(g).GetAsMatrix4()  # in its body's frame
        if body.index() == plant.world_body().index():
            a, X_AB = WORLD, np.eye(4)
        elif body.index() == model.object_body.index():
            a, X_AB = OBJECT, np.eye(4)
        elif body.name() in rm.links:
            j, R_JL, p_JL = rm.links[body.name()]
            a = PALM if j < 0 else j
            X_AB = np.eye(4)
            X_AB[:3, :3], X_AB[:3, 3] = R_JL, p_JL
        else:
            return None
        X_AG = X_AB @ X_BG
        attached.append(a)
        R_AG.append(X_AG[:3, :3])
        p_AG.append(X_AG[:3, :3] @ c_G + X_AG[:3, 3])
        half.append(h)
    index = {g: i for i, g in enumerate(ids)}
    model.set_q(model.q_nominal)
    query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
    pairs = tuple((p.id_A, p.id_B) for p in query.ComputeSignedDistancePairwiseClosestPoints(math.inf))
    pb = PairBounds(
        ids,
        np.array(attached, dtype=np.int64),
        np.array(R_AG, dtype=float).reshape(-1, 3, 3),
        np.array(p_AG, dtype=float).reshape(-1, 3),
        np.array(half, dtype=float).reshape(-1, 3),
        pairs,
        np.array([index[a] for a, _ in pairs], dtype=np.int64),
        np.array([index[b] for _, b in pairs], dtype=np.int64),
    )
    return pb if _agrees_with_drake(model, rm, pb, np.array(centres).reshape(-1, 3)) else None


def _box(inspector: Any, g: Any) -> tuple[Array, Array] | None:
    """(centre (3,), half sizes (3,)) in G [m] of a box enclosing geometry g's shape, or None."""
    geometry = _drake("geometry")
    shape = inspector.GetShape(g)
    if isinstance(shape, geometry.Box):
        return np.zeros(3), 0.5 * np.array([shape.width(), shape.depth(), shape.height()])
    if isinstance(shape, geometry.Sphere):
        return np.zeros(3), np.full(3, shape.radius())
    if isinstance(shape, geometry.Cylinder):
        return np.zeros(3), np.array([shape.radius(), shape.radius(), 0.5 * shape.length()])
    if isinstance(shape, geometry.Capsule):
        r = shape.radius()
        return np.zeros(3), np.array([r, r, 0.5 * shape.length() + r])
    if isinstance(shape, geometry.Ellipsoid):
        return np.zeros(3), np.array([shape.a(), shape.b(), shape.c()])
    if isinstance(shape, geometry.Mesh | geometry.Convex):
        hull = inspector.GetConvexHull(g)
        if hull is None or hull.num_vertices() == 0:
            return None
        V = np.array([hull.vertex(i) for i in range(hull.num_vertices())], dtype=float).reshape(-1, 3)
        lo, hi = V.min(axis=0), V.max(axis=0)
        return 0.5 * (lo + hi), 0.5 * (hi - lo)
    return None


def _agrees_with_drake(model: DrakeHandModel, rm: ReachModel, pb: PairBounds, c_G: Array) -> bool:
    """The boxes' kinematics gives Drake's geometry poses at test postures: axes R_WG, centres X_WG c_G (ng, 3)."""
    rng = np.random.default_rng(CHECK_SEED)
    q_zero = model.q_nominal.copy()
    q_zero[model.hand_q] = np.clip(0.0, model.hand_lower, model.hand_upper)
    postures = [model.q_nominal, q_zero]
    for _ in range(CHECK_POSES):
        q = model.q_nominal.copy()
        q[model.hand_q] = rng.uniform(
            np.maximum(model.hand_lower, -math.pi), np.minimum(model.hand_upper, math.pi)
        )
        for idx in (model.base_q, model.object_q):
            if idx.size:  # a random palm and object pose
                w = rng.normal(size=4)
                q[idx[:4]] = w / np.linalg.norm(w)
                q[idx[4:]] = rng.uniform(-0.2, 0.2, 3)
        postures.append(q)
    for q in postures:
        R_WG, p_WG = _box_frames(model, rm, pb, q)
        model.set_q(q)
        query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
        for i, g in enumerate(pb.ids):
            X_WG = query.GetPoseInWorld(g)
            R = X_WG.rotation().matrix()
            if np.max(np.abs(R_WG[i] - R)) > POSE_TOLERANCE_M:
                return False
            if np.max(np.abs(X_WG.translation() + R @ c_G[i] - p_WG[i])) > POSE_TOLERANCE_M:
                return False
    return True
