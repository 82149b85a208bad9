"""The collision push: a Jacobian-stage configuration that penetrates, moved out with its tips kept in place.

The Jacobian stage (:mod:`~handplan.robot.ik._jacobian`) reaches the contacts without knowing the object
or the other links, so its answer often has a link a few millimetres inside the object (on the Allegro, a
distal link beside its own tip sphere: a corner of its box through the face the sphere touches).
SNOPT's collision re-solve (:mod:`~handplan.robot.ik._resolve`) fixes that in ~20 ms. The push tries
first, in ~2 ms, by sequential quadratic programming on the hand's variables (the independent joints and
the floating palm). Each round measures the pairs within :data:`PUSH_NEAR_M` of their bound (one
signed-distance query) and takes the step Δ of least weighted norm with

* the tip centres on their targets, as equalities (J_tip Δ = t − p_tip);
* each near pair's points at least their bound plus :data:`PUSH_MARGIN_M` from the plane through the
  other side's witness point, along the pair's normal (one-sided rows, first order). The points are the
  pair's witness point and the points of the link's geometry nearest that plane (a box's corners, a
  convex mesh's hull vertices, a sphere's or capsule's centres with their radius), fixed in the link: a
  pair that is only near stays out, and pushing one corner out does not push another in;
* each variable within its limits and the round's trust region (:data:`PUSH_MAX_STEP`, the palm's
  :data:`PUSH_PALM_STEP_M` and :data:`PUSH_PALM_TURN_STEP`);

the inequalities softened by slacks of large weight (:data:`PUSH_SLACK_M`), so that the step exists when
the first-order rows conflict: a corner that no small turn brings out, towards which the step then goes as
far as the trust region lets it. This least-distance program is solved exactly by non-negative least
squares (Lawson and Hanson, "Solving Least Squares Problems", 1974, ch. 23; ~0.1 ms). The stage's
Levenberg–Marquardt then puts the tips back on their targets exactly; as the step kept them to first
order and every near point's row, that moves the hand by the step's second order only.

The push ends at a configuration with no pair past its bound (and the tips within
:data:`~handplan.robot.ik._jacobian.REACH_TOLERANCE_M` of their targets); after :data:`PUSH_ROUNDS`
rounds; or after :data:`PUSH_PATIENCE` rounds in a row whose deepest pair is a contacting tip's own
geometry (Dex3's finger meshes) and that are no less deep, by :data:`PUSH_PROGRESS_M`, than the least
deep before them: that geometry comes out only by turning its link about the held tip centre, which
rounds like these show the hand cannot do nearby. Then it returns, of the configurations it measured
with the tips on their targets (within :data:`~handplan.robot.ik.result.TIP_TOLERANCE_M`, as the
caller's forward kinematics checks them), the one whose deepest penetration is least (the caller's
clearance criterion): never one deeper than q.

A fast path, not a promise: the caller verifies what it returns exactly as it verifies any answer (Drake
forward kinematics, the clearance measurement with every pair), and goes on to the SNOPT re-solve when
it is not clean. Only a floating hand with the object's pose fixed and no flat pad among the contacting
fingers is pushed (the stage's own scope, the pads' orientation rows left out).

Frames: W world, J the frame of the joint that moves a link, L a link's frame, G a geometry's frame.
"""

from __future__ import annotations

import math
import weakref
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from handplan._pydrake import pydrake as _drake
from handplan.robot.ik._jacobian import REACH_TOLERANCE_M, _pose, _wxyz, point_kinematics, reach, reach_model
from handplan.robot.ik._resolve import MIN_DISTANCE_M, TIP_MIN_DISTANCE_M
from handplan.robot.ik.result import TIP_TOLERANCE_M

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik._jacobian import ReachModel
    from handplan.robot.ik._task import _Task
    from handplan.robot.ik.model import DrakeHandModel

Array = NDArray[np.float64]

PUSH_ROUNDS = 8  # measure-and-step rounds of one push, at most
PUSH_MARGIN_M = 2e-4  # a row asks its point this far past the pair's bound [m]
PUSH_NEAR_M = 0.004  # pairs, and the points of their geometry, this near their bound are rows [m]
PUSH_POINTS_PER_PAIR = 8  # a side of a pair gives at most this many points of its geometry [-]
PUSH_MAX_STEP = 0.3  # a joint moves at most this much in one round [rad] or [m] (the trust region)
PUSH_PALM_STEP_M = 0.05  # ... the palm's position, along each axis [m]
PUSH_PALM_TURN_STEP = 0.1  # ... the palm's orientation, about each axis [rad]
PUSH_PALM_LEVER_M = 0.1  # in the step's norm, a palm translation weighs as a turn at this lever [m]
PUSH_SLACK_M = 1e-3  # a pair's row missed by this much costs as much as a step of norm 1 [m]
# ... a contacting tip's own geometry's row: only a turn about its held centre helps it, and the step
# should not chase it as hard [m]
PUSH_TIP_SLACK_M = 3e-3
PUSH_LIMIT_SLACK = 1e-4  # ... a variable's limit or trust region passed by this much [rad] or [m]
PUSH_NEAR_TIP_M = 1e-3  # tips this near their targets: a tip geometry's depth is its own, not a miss [m]
PUSH_PROGRESS_M = 1e-4  # a round less deep than the rounds before it by less has made no progress [m]
PUSH_PATIENCE = 2  # this many such rounds in a row, a contacting tip's own geometry deepest, end a push [-]
PUSH_CYLINDER_POINTS = 16  # a cylinder's rims are sampled at this many points each [-]
RANK_TOLERANCE = 1e-9  # singular values below this fraction of the largest are zero [-]
NNLS_ITERATIONS_PER_ROW = 50  # the non-negative least squares' iteration cap, per row [-]
PUSH_MAX_DEPTH_M = (
    0.005  # a configuration deeper than this is not pushed (the re-solve's, or a restart's) [m]
)


class _PushModel(NamedTuple):
    """What the push keeps of a hand model: its geometry's points, and which joints move which points.

    Hand geometry g (``i = number[g]``) is the convex hull of its points swept by a ball of ``radius[i]``;
    the points are fixed in the frame J of the joint that moves its link.
    """

    number: dict[Any, int]  # hand geometry id -> i; none for a link the stage does not know
    joint: NDArray[np.int64]  # (ng,) the joint (the stage tree's index, −1: the palm) that moves geometry i
    R_JG: Array  # (ng, 3, 3) geometry i's frame G in J
    p_JG: Array  # (ng, 3) [m]
    radius: Array  # (ng,) [m]
    points: list[Array]  # per geometry, (m, 3) in J [m]: corners, hull vertices, sphere centres (or none)
    points_G: list[Array]  # ... the same in G [m]
    support: NDArray[np.bool_]  # (nj + 1, nj): row j + 1, the joints that move a point fixed in joint j


class _Measured(NamedTuple):
    """One round's measurement: the tips and the near pairs' first-order rows G Δ ≥ h."""

    tip_W: Array  # (3n,) the tip centres in W [m]
    J_tip: Array  # (3n, N) their Jacobian with respect to the stage's variables
    G: Array  # (m, N) the rows
    h: Array  # (m,) [m]
    slack: Array  # (m,) each row's slack scale [m] (PUSH_SLACK_M or PUSH_TIP_SLACK_M)
    depth: float  # the largest bound − distance over the pairs [m] (≤ 0: none past its bound)
    penetration: float  # the largest − distance over the pairs [m]: what the caller's clearance measures
    tip_deepest: bool  # the deepest pair is a contacting tip's own geometry against the object


_PUSH_MODELS: weakref.WeakKeyDictionary[Any, _PushModel] = weakref.WeakKeyDictionary()


def push_out(model: DrakeHandModel, task: _Task, q: Array) -> Array | None:
    """Move q out of the object (and the hand out of itself) with the tips kept; the pushed q, or None.

    None when the push does not apply (see the module docstring) or a pair has a link the stage does not
    know. The result may still penetrate or miss a tip: the caller verifies it.
    """
    rm = reach_model(model)
    if (
        not rm.supported
        or not model.hand.floating
        or not task.object_fixed
        or any(f in model.pad_axes for f in task.fingers)
    ):
        return None
    pm = _push_model(model, rm)
    tips = {g for f in task.fingers for g in model.tip_geometry[f]}
    obj_pose = _object_poses(model, q)
    tip_parent = np.array([rm.frames[f][0] for f in task.fingers], dtype=np.int64)
    tip_local = np.array([rm.frames[f][2] for f in task.fingers])
    X_WO = model.pose_in_world(q, model.object_frame)
    t_W = (task.tips @ X_WO[:3, :3].T + X_WO[:3, 3]).ravel()  # (3n,) the tip targets in W [m]
    k = rm.free.size
    weight = np.concatenate([np.ones(k), np.full(3, 1.0 / PUSH_PALM_LEVER_M), np.ones(3)])  # (k + 6,)
    box = np.vstack([np.eye(k + 6), -np.eye(k + 6)])  # (2(k + 6), k + 6): the variables' room
    box_slack = np.full(2 * (k + 6), PUSH_LIMIT_SLACK)
    best: tuple[float, Array] | None = None  # (penetration [m], q): the least measured with the tips on
    least = math.inf  # the least depth past the bounds measured so far [m]
    stalled = 0  # rounds in a row that a contacting tip's own geometry was deepest, no less deep than that
    for round_ in range(PUSH_ROUNDS + 1):
        z, R_WB, p_WB = _palm_and_joints(model, rm, q)
        m = _measure(model, rm, pm, q, z, R_WB, p_WB, tips, obj_pose, tip_parent, tip_local)
        if m is None:
            return None  # a link the stage does not know: no push
        tip_error = float(np.abs(m.tip_W - t_W).max())
        if m.depth <= 0.0 and tip_error <= REACH_TOLERANCE_M:
            return q
        no_progress = m.depth > least - PUSH_PROGRESS_M
        stalled = stalled + 1 if m.tip_deepest and tip_error <= PUSH_NEAR_TIP_M and no_progress else 0
        least = min(least, m.depth)
        if tip_error <= TIP_TOLERANCE_M and (best is None or m.penetration < best[0]):
            best = (m.penetration, q)
        if stalled >= PUSH_PATIENCE or round_ == PUSH_ROUNDS:
            break
        step = _least_distance_step(
            m.J_tip,
            t_W - m.tip_W,
            np.vstack([m.G, box]),
            np.concatenate([m.h, *_room(rm, z)]),
            np.concatenate([m.slack, box_slack]),
            weight,
        )
        # the step kept the tips to first order; the stage's Levenberg–Marquardt puts them back exactly
        q = reach(model, task, _moved(model, rm, q, step))[1]
    return q if best is None else best[1]


def _palm_and_joints(model: DrakeHandModel, rm: ReachModel, q: Array) -> tuple[Array, Array, Array]:
    """(z (k,), R_WB (3, 3), p_WB (3,) [m]): the stage's joint variables and the palm's pose at q."""
    X_WB = _pose(q[model.base_q])
    return (
        np.ascontiguousarray(q[rm.free]),
        np.ascontiguousarray(X_WB[:3, :3]),
        np.ascontiguousarray(X_WB[:3, 3]),
    )


def _room(rm: ReachModel, z: Array) -> tuple[Array, Array]:
    """(lo, −hi), (k + 6,) each: the variables' room at z, within their limits and the trust region.

    Joints [rad] or [m], then the palm's translation [m] and turn [rad]: lo ≤ Δ ≤ hi.
    """
    palm = np.array([PUSH_PALM_STEP_M] * 3 + [PUSH_PALM_TURN_STEP] * 3)
    lo = np.concatenate([np.maximum(rm.lower - z, -PUSH_MAX_STEP), -palm])
    hi = np.concatenate([np.minimum(rm.upper - z, PUSH_MAX_STEP), palm])
    return lo, -hi


def _moved(model: DrakeHandModel, rm: ReachModel, q: Array, step: Array) -> Array:
    """The configuration q moved by a step (k + 6,) of the stage's variables (the joints clipped to their limits)."""
    from handplan.robot.ik._reach_kernel import _so3_exp  # compiled; imported when first needed

    k = rm.free.size
    X_WB = _pose(q[model.base_q])
    x = q.copy()
    x[rm.free] = np.clip(q[rm.free] + step[:k], rm.lower, rm.upper)
    for i, m, mult, off in model.mimic:
        x[i] = mult * x[m] + off
    x[model.base_q[4:]] = X_WB[:3, 3] + step[k : k + 3]
    # the palm turned as the stage turns it: R ← exp([δω]×) R
    x[model.base_q[:4]] = _wxyz(_so3_exp(np.ascontiguousarray(step[k + 3 : k + 6])) @ X_WB[:3, :3])
    return x


def _least_distance_step(A: Array, b: Array, G: Array, h: Array, slack: Array, weight: Array) -> Array:
    """Δ (N,) of least |weight ∘ Δ|² + |s|² with A Δ = b and G Δ + slack ∘ s ≥ h.

    A (e, N), b (e,) the equalities (in the least-squares sense where they are inconsistent); G (m, N),
    h (m,), slack (m,) the softened inequalities, s (m,) their slacks (at the optimum s ≥ 0: a row is
    missed by slack_i·s_i). In ξ = weight ∘ Δ the equalities leave ξ = ξ₀ + Z y (ξ₀ their least-norm
    solution, Z an orthonormal basis of their null space, ξ₀ ⟂ Z), so |ξ|² = |ξ₀|² + |y|²: a
    least-distance program in (y, s) with full-rank rows, which non-negative least squares solves exactly
    (Lawson and Hanson, "Solving Least Squares Problems", 1974, ch. 23).
    """
    from scipy.optimize import nnls

    U, sv, Vt = np.linalg.svd(A / weight)
    rank = int(np.sum(sv > sv[0] * RANK_TOLERANCE)) if sv.size else 0
    xi0 = Vt[:rank].T @ ((U[:, :rank].T @ b) / sv[:rank])  # (N,)
    Z = Vt[rank:].T  # (N, N − rank)
    G_w = G / weight
    h_y = h - G_w @ xi0  # (m,)
    if not np.any(h_y > 0.0):
        return xi0 / weight  # the equalities' least-norm step meets every row
    # min |(y, s)| subject to [G_w Z, diag(slack)] (y, s) ≥ h_y, as min |E u − e_last| over u ≥ 0
    E = np.vstack([(G_w @ Z).T, np.diag(slack), h_y[None, :]])
    f = np.zeros(E.shape[0])
    f[-1] = 1.0
    u, _ = nnls(E, f, maxiter=NNLS_ITERATIONS_PER_ROW * E.shape[1])
    r = E @ u - f
    if abs(r[-1]) <= 1e-12:  # pragma: no cover - the slacks make the rows consistent
        return xi0 / weight
    return (xi0 + Z @ (-r[: Z.shape[1]] / r[-1])) / weight


def _measure(  # noqa: PLR0913
    model: DrakeHandModel,
    rm: ReachModel,
    pm: _PushModel,
    q: Array,
    z: Array,
    R_WB: Array,
    p_WB: Array,
    tips: set[Any],
    obj_pose: dict[Any, tuple[Array, Array]],
    tip_parent: NDArray[np.int64],
    tip_local: Array,
) -> _Measured | None:
    """The tips and the near pairs at q (z, R_WB, p_WB its stage variables): one query, one kinematics call.

    The rows G Δ ≥ h: for each pair within :data:`PUSH_NEAR_M` of its bound and each hand side of it,
    n·(J_P − J_C) Δ ≥ bound + margin − d_P for its points P within :data:`PUSH_NEAR_M` of the bound: its
    witness point, and the :data:`PUSH_POINTS_PER_PAIR` points of its geometry lowest along n. n is the
    pair's normal out of the other side, C the other side's witness point (J_C = 0 for the object's,
    which the push does not move), d_P = n·(P − C) − radius the signed distance from the plane through C
    of the geometry's support at P. A contacting tip's own geometry against the object counts only when
    inside its bound (its centre is held by the tips' equalities). The bounds: such a tip may touch the
    object (:data:`~handplan.robot.ik._resolve.TIP_MIN_DISTANCE_M`), other pairs stay apart
    (:data:`~handplan.robot.ik._resolve.MIN_DISTANCE_M`). None when a pair has a link the stage does not
    know.
    """
    obj = obj_pose.keys()
    model.set_q(q)
    query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
    depth, penetration, tip_deepest = -math.inf, -math.inf, False
    wit_g: list[int] = []  # the hand sides' witness points: their geometry, and the point in G
    wit_p: list[Any] = []
    # per hand side of a pair: (geometry, its witness, the other side's witness or −1 for the object's,
    # the object's witness in W [m], the normal n out of the other side in W, the bound [m], a tip's pair)
    sides: list[tuple[int, int, int, Any, Array, float, bool]] = []
    side_pts: list[Array] = []  # per side, its geometry's points that may make rows, in J [m]
    for p in query.ComputeSignedDistancePairwiseClosestPoints(PUSH_NEAR_M + MIN_DISTANCE_M):
        a, b = p.id_A, p.id_B
        a_obj, b_obj = a in obj, b in obj
        tip_pair = (a_obj and b in tips) or (b_obj and a in tips)
        bound = TIP_MIN_DISTANCE_M if tip_pair else MIN_DISTANCE_M
        need = bound - p.distance
        penetration = max(penetration, -p.distance)
        if tip_pair and need <= 0.0:
            continue
        if need > depth:
            depth, tip_deepest = need, tip_pair
        n_BA = np.ravel(p.nhat_BA_W)
        if a_obj or b_obj:  # a hand geometry against the object: n out of the object
            g, p_G, o, p_O, n_W = (b, p.p_BCb, a, p.p_ACa, -n_BA) if a_obj else (a, p.p_ACa, b, p.p_BCb, n_BA)
            i = pm.number.get(g)
            if i is None:
                return None
            R_WG, p_WG = obj_pose[o]
            wit_g.append(i)
            wit_p.append(p_G)
            sides.append((i, len(wit_g) - 1, -1, R_WG @ np.ravel(p_O) + p_WG, n_W, bound, tip_pair))
            side_pts.append(_lowest_points(pm, i, query, g, n_W))
        else:  # two hand geometries: each side against the plane through the other's witness
            i, j = pm.number.get(a), pm.number.get(b)
            if i is None or j is None:
                return None
            wit_g.extend((i, j))
            wit_p.extend((p.p_ACa, p.p_BCb))
            w = len(wit_g)
            sides.append((i, w - 2, w - 1, None, n_BA, bound, False))
            sides.append((j, w - 1, w - 2, None, -n_BA, bound, False))
            side_pts.extend((_lowest_points(pm, i, query, a, n_BA), _lowest_points(pm, j, query, b, -n_BA)))
    nt, nw, ns = tip_parent.size, len(wit_g), len(sides)
    if not ns:
        p_W, J = _kinematics(rm, pm, tip_parent, tip_local, z, R_WB, p_WB)
        nothing = np.zeros((0, J.shape[1])), np.zeros(0), np.zeros(0)
        return _Measured(p_W, J, *nothing, depth, penetration, tip_deepest)
    wg = np.array(wit_g)
    side_g = np.array([s[0] for s in sides])
    count = np.array([len(x) for x in side_pts])
    wit_J = np.einsum("wij,wj->wi", pm.R_JG[wg], np.array(wit_p, dtype=float).reshape(nw, 3)) + pm.p_JG[wg]
    parent = np.concatenate([tip_parent, pm.joint[wg], np.repeat(pm.joint[side_g], count)])
    p_W, J = _kinematics(rm, pm, parent, np.vstack([tip_local, wit_J, *side_pts]), z, R_WB, p_WB)
    N = J.shape[1]
    P3, J3 = p_W.reshape(-1, 3), J.reshape(-1, 3, N)
    # each side's candidates, by point index into P3: its own witness (with radius 0), then its points
    anchor = np.array([nt + s[2] if s[2] >= 0 else -1 for s in sides])  # (ns,) the plane's moving point
    c_W = np.array([s[3] if s[2] < 0 else P3[nt + s[2]] for s in sides])  # (ns, 3) a point of the plane [m]
    normal = np.array([s[4] for s in sides])  # (ns, 3)
    side_bound = np.array([s[5] for s in sides])
    side_slack = np.array([PUSH_TIP_SLACK_M if s[6] else PUSH_SLACK_M for s in sides])
    side = np.concatenate([np.arange(ns), np.repeat(np.arange(ns), count)])  # (M,)
    point = np.concatenate([nt + np.array([s[1] for s in sides]), nt + nw + np.arange(int(count.sum()))])
    radius = np.concatenate([np.zeros(ns), np.repeat(pm.radius[side_g], count)])
    n, bound = normal[side], side_bound[side]
    d = np.einsum("mi,mi->m", P3[point] - c_W[side], n) - radius  # (M,) from the planes [m]
    keep = np.flatnonzero(d <= bound + PUSH_NEAR_M)
    J_rows = J3[point[keep]]
    moving = anchor[side[keep]]
    J_rows[moving >= 0] -= J3[moving[moving >= 0]]
    G = np.einsum("mi,mij->mj", n[keep], J_rows)
    h = bound[keep] + PUSH_MARGIN_M - d[keep]
    return _Measured(
        p_W[: 3 * nt], J[: 3 * nt], G, h, side_slack[side[keep]], depth, penetration, tip_deepest
    )


def _kinematics(
    rm: ReachModel,
    pm: _PushModel,
    parent: NDArray[np.int64],
    local: Array,
    z: Array,
    R_WB: Array,
    p_WB: Array,
) -> tuple[Array, Array]:
    """Points fixed in joint frames (parent (m,), local (m, 3) [m]): (3m,) in W [m], Jacobian (3m, k + 6)."""
    return point_kinematics(rm, parent, local, z, R_WB, p_WB, True, support=pm.support[parent + 1])


def _lowest_points(pm: _PushModel, i: int, query: Any, g: Any, n_W: Array) -> Array:
    """Geometry i's points in J [m], or the :data:`PUSH_POINTS_PER_PAIR` of them lowest along n_W."""
    p_J = pm.points[i]
    if len(p_J) <= PUSH_POINTS_PER_PAIR:
        return p_J
    height = pm.points_G[i] @ (query.GetPoseInWorld(g).rotation().matrix().T @ n_W)  # (m,), offset aside
    return p_J[np.argpartition(height, PUSH_POINTS_PER_PAIR)[:PUSH_POINTS_PER_PAIR]]


def _object_poses(model: DrakeHandModel, q: Array) -> dict[Any, tuple[Array, Array]]:
    """Object geometry id -> (R_WG (3, 3), p_WG (3,) [m]) at q (the push does not move the object)."""
    model.set_q(q)
    query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
    out = {}
    for g in model.object_geometry_ids:
        X_WG = query.GetPoseInWorld(g)
        out[g] = (X_WG.rotation().matrix(), X_WG.translation())
    return out


def _push_model(model: DrakeHandModel, rm: ReachModel) -> _PushModel:
    """The model's :class:`_PushModel`, made on first use (the caller holds ``model._lock``)."""
    cached = _PUSH_MODELS.get(model)
    if cached is not None:
        return cached
    geometry = _drake("geometry")
    inspector = model.scene_graph.model_inspector()
    outside = set(model.object_geometry_ids) | set(model.floor_geometry_ids)
    number: dict[Any, int] = {}
    joint: list[int] = []
    R_JG: list[Array] = []
    p_JG: list[Array] = []
    radius: list[float] = []
    points: list[Array] = []
    points_G: list[Array] = []
    for g, link in model.geometry_link.items():
        if g in outside or link not in rm.links:
            continue
        j, R_JL, p_JL = rm.links[link]
        X_LG = inspector.GetPoseInFrame(g)  # in its body's frame, the link's
        R, p = R_JL @ X_LG.rotation().matrix(), R_JL @ X_LG.translation() + p_JL
        p_G, r = _shape_points(geometry, inspector.GetShape(g))
        number[g] = len(joint)
        joint.append(int(j))
        R_JG.append(R)
        p_JG.append(p)
        radius.append(r)
        points.append(p_G @ R.T + p)
        points_G.append(p_G)
    nj = rm.parents.size
    support = np.zeros((nj + 1, nj), dtype=np.bool_)
    for j in range(nj):
        a = j
        while a >= 0:
            support[j + 1, a] = True
            a = int(rm.parents[a])
    pm = _PushModel(
        number,
        np.array(joint, dtype=np.int64),
        np.array(R_JG).reshape(-1, 3, 3),
        np.array(p_JG).reshape(-1, 3),
        np.array(radius, dtype=float),
        points,
        points_G,
        support,
    )
    _PUSH_MODELS[model] = pm
    return pm


def _shape_points(geometry: Any, shape: Any) -> tuple[Array, float]:
    """(points (m, 3) in G [m], radius [m]): the shape is their convex hull swept by a ball of the radius.

    Exact for a box, sphere, capsule and convex or mesh shape (Drake's proximity uses a mesh's convex
    hull); a cylinder's rims are sampled at :data:`PUSH_CYLINDER_POINTS` points each; another shape has
    none (its pairs' witness points alone make rows).
    """
    if isinstance(shape, geometry.Box):
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        return 0.5 * corners * np.array([shape.width(), shape.depth(), shape.height()]), 0.0
    if isinstance(shape, geometry.Sphere):
        return np.zeros((1, 3)), float(shape.radius())
    if isinstance(shape, geometry.Capsule):
        return np.array([[0.0, 0.0, -0.5], [0.0, 0.0, 0.5]]) * float(shape.length()), float(shape.radius())
    if isinstance(shape, geometry.Cylinder):
        t = np.linspace(0.0, 2.0 * math.pi, PUSH_CYLINDER_POINTS, endpoint=False)
        rim = float(shape.radius()) * np.column_stack([np.cos(t), np.sin(t)])
        half = 0.5 * float(shape.length())
        return np.vstack([np.column_stack([rim, np.full(t.size, s * half)]) for s in (-1.0, 1.0)]), 0.0
    if isinstance(shape, geometry.Convex | geometry.Mesh):
        hull = shape.GetConvexHull()
        return np.array([hull.vertex(i) for i in range(hull.num_vertices())], dtype=float).reshape(-1, 3), 0.0
    return np.zeros((0, 3)), 0.0
