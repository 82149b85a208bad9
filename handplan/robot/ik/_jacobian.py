"""The Jacobian stage: the fingertips brought to their targets by Levenberg–Marquardt, before any SNOPT solve.

:func:`reach` solves the kinematic conditions of the program as a nonlinear least-squares problem: each
tip centre at its target in O, each flat pad's lever point (the point ``PAD_AXIS_LENGTH_M·a_i`` of T_i)
at its own, the joints in their limits, the mimic joints following their parents. The step is damped
Gauss–Newton (Levenberg–Marquardt with λ = ν·(E + bias), E = ½|r|², after Sugihara, "Solvability-unconcerned
inverse kinematics by the Levenberg–Marquardt method", IEEE T-RO 2011; ν shrinks after a step that lowers
E and grows after one that does not, which is then not taken). Forward kinematics and the point Jacobians
come from the hand's joint tree as Pinocchio parses the URDF (joint placements, axes, parents, the tip
frames' placements; :class:`ReachModel`), evaluated by one compiled kernel
(:mod:`~handplan.robot.ik._reach_kernel`): a start costs ~0.02–0.04 ms.

The attitude holds by construction: the object's rotation is R_WO = R_z(ψ) R0 with R0 g_O = −ẑ_W, so
R_WO g_O = −ẑ_W whatever ψ. The variables are the independent hand joints, a floating palm's pose (a
world-frame increment (δp, δω), applied as p_B += δp, R_WB ← exp([δω]×) R_WB), and for a fixed-base hand
whose object is free the object's yaw ψ and position (the position pinned when ``p_WO`` is given; nothing
of the object is free when its pose is fixed). Joint limits are kept by projection: a step is clipped to
the box, and a joint held at a bound that the step pushes past it is frozen for that step. A mimic joint
is no variable: it follows its parent, whose bounds are narrowed so that the child stays within its own.

A fast path, not a new promise: what it returns is verified by the caller exactly as SNOPT's answer is
(Drake forward kinematics of tips, pads, attitude, limits and couplings; the clearance measurement), and
a start it cannot bring to the targets goes on to SNOPT. A hand it cannot represent (a joint other than a
1-DoF revolute or prismatic one, a mimic of a mimic) is left to SNOPT entirely.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from handplan.errors import HandError
from handplan.robot.ik._program import PAD_AXIS_LENGTH_M
from handplan.robot.ik.result import TIP_TOLERANCE_M

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik._task import _Task
    from handplan.robot.ik.model import DrakeHandModel

__all__ = ["REACH_SOLVER_NAME", "ReachModel", "reach", "reach_model", "tip_kinematics", "warm_up"]

Array = NDArray[np.float64]

REACH_SOLVER_NAME = "LM"  # IKResult.solver when the Jacobian stage produced q
REACH_TOLERANCE_M = 0.1 * TIP_TOLERANCE_M  # converged when every point is within this of its target [m]
REACH_MAX_ITERATIONS = 60  # Levenberg–Marquardt iterations of one start
REACH_DAMPING_BIAS = 1e-8  # the bias of the damping λ = ν·(E + bias), E = ½|r|² [m²]
DAMPING_START = 1.0  # ν of the first step [-]
DAMPING_SHRINK = 0.3  # ν after an accepted step (towards Gauss–Newton) [-]
DAMPING_GROW = 10.0  # ν after a rejected step (towards gradient descent) [-]
DAMPING_RANGE = (1e-6, 1e6)  # bounds of ν [-]
MAX_REJECTED_STEPS = 8  # a start that rejects this many steps in a row has stalled
STALL_ITERATIONS = 15  # ... as has one whose error has not halved over this many iterations
BOUND_TOLERANCE = 1e-12  # a joint this close to a bound is at it [rad] or [m]


@dataclass
class ReachModel:
    """A hand's kinematic tree as plain arrays (from Pinocchio's parse of its URDF), indexed like Drake's q.

    Attributes:
        supported: False when the stage cannot represent the hand (a joint other than a 1-DoF revolute or
            prismatic one, a chained mimic, limits a coupling cannot meet): :func:`reach` then declines.
        pl_R, pl_p: (nj, 3, 3), (nj, 3) each joint's placement in its parent joint's frame (the palm's
            for parent −1), Pinocchio's ``jointPlacements``.
        parents: (nj,) parent joint index, −1 for the palm (URDF root).
        kinds, axes: (nj,) REVOLUTE or PRISMATIC, (nj, 3) the unit axis in the joint frame.
        drake_q: (nj,) the Drake q index of each joint.
        free: (k,) Drake indices of the variable joints (the hand's movable joints but mimic children).
        lower, upper: (k,) their bounds, narrowed so that each mimic child stays within its own.
        C, c0: (nj, k), (nj,) joint values jv = C z + c0 of the variables z (a row of C has at most one
            nonzero: a joint is a variable, a mimic of one, or fixed at its offset).
        frames: finger -> (parent joint index, (3, 3) rotation, (3,) translation) of its tip frame.
        links: link name -> (joint index, (3, 3) rotation, (3,) translation) of the link's frame in the
            frame of the joint that moves it (−1: the palm), for points on any link (the collision push).
        X_WB: (4, 4) the hand's mount (a floating palm's pose is in q instead).
        points: fingers -> the Jacobian stage's points for them (:func:`_points`), made on first use.
    """

    supported: bool
    pl_R: Array = field(default_factory=lambda: np.zeros((0, 3, 3)))
    pl_p: Array = field(default_factory=lambda: np.zeros((0, 3)))
    parents: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    kinds: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    axes: Array = field(default_factory=lambda: np.zeros((0, 3)))
    drake_q: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    free: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    lower: Array = field(default_factory=lambda: np.zeros(0))
    upper: Array = field(default_factory=lambda: np.zeros(0))
    C: Array = field(default_factory=lambda: np.zeros((0, 0)))
    c0: Array = field(default_factory=lambda: np.zeros(0))
    frames: dict[str, tuple[int, Array, Array]] = field(default_factory=dict)
    links: dict[str, tuple[int, Array, Array]] = field(default_factory=dict)
    X_WB: Array = field(default_factory=lambda: np.eye(4))
    points: dict[tuple[str, ...], tuple[NDArray[np.int64], Array, NDArray[np.bool_], tuple[Any, ...]]] = (
        field(default_factory=dict)
    )


def reach_model(model: DrakeHandModel) -> ReachModel:
    """The model's :class:`ReachModel`, built on first use (the caller holds ``model._lock``)."""
    if model._reach is None:
        model._reach = _build(model)
    return model._reach


_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _build(model: DrakeHandModel) -> ReachModel:
    import pinocchio as pin

    from handplan.robot.ik._reach_kernel import PRISMATIC, REVOLUTE

    hand = model.hand
    try:
        pm = pin.buildModelFromXML(hand.resolved_urdf_xml(), pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError):  # pragma: no cover - a registered hand parses
        return ReachModel(False)
    nj = pm.njoints - 2  # 0: the universe, 1: the free-flyer root (the palm)
    pl_R, pl_p = np.zeros((nj, 3, 3)), np.zeros((nj, 3))
    parents, kinds = np.zeros(nj, dtype=np.int64), np.zeros(nj, dtype=np.int64)
    axes, drake_q = np.zeros((nj, 3)), np.zeros(nj, dtype=np.int64)
    for j in range(nj):
        jid = j + 2
        name, short = pm.names[jid], pm.joints[jid].shortname()
        if name not in model.joint_index:
            return ReachModel(False)
        if short.startswith("JointModelR") and short[-1] in _AXES and len(short) == 12:
            kinds[j], axes[j] = REVOLUTE, _AXES[short[-1]]
        elif short.startswith("JointModelP") and short[-1] in _AXES and len(short) == 12:
            kinds[j], axes[j] = PRISMATIC, _AXES[short[-1]]
        elif short in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
            kinds[j] = REVOLUTE if "Revolute" in short else PRISMATIC
            axes[j] = np.asarray(pm.joints[jid].extract().axis, dtype=float)
        else:  # continuous (2 positions), planar, spherical, mimic models...
            return ReachModel(False)
        M = pm.jointPlacements[jid]
        pl_R[j], pl_p[j] = M.rotation, M.translation
        parents[j] = int(pm.parents[jid]) - 2  # −1: the palm
        drake_q[j] = model.joint_index[name]
    if sorted(drake_q.tolist()) != sorted(int(i) for i in model.hand_q):
        return ReachModel(False)
    children = {i: (m, mult, off) for i, m, mult, off in model.mimic}
    free = [int(i) for i in model.hand_q if int(i) not in children]
    column = {i: c for c, i in enumerate(free)}
    row = {int(i): j for j, i in enumerate(drake_q)}
    lower, upper = model.q_lower[free].copy(), model.q_upper[free].copy()
    C, c0 = np.zeros((nj, len(free))), np.zeros(nj)
    for i in free:
        C[row[i], column[i]] = 1.0
    for i, (m, mult, off) in children.items():
        if m not in column:
            return ReachModel(False)  # a mimic of a mimic
        c = column[m]
        C[row[i], c], c0[row[i]] = mult, off
        if mult != 0.0:  # the child's limits, as limits of its parent
            a, b = sorted(((model.q_lower[i] - off) / mult, (model.q_upper[i] - off) / mult))
            lower[c], upper[c] = max(lower[c], a), min(upper[c], b)
        elif not model.q_lower[i] <= off <= model.q_upper[i]:
            return ReachModel(False)
    if np.any(lower > upper):
        return ReachModel(False)
    frames = {}
    for f in hand.fingers:
        link = hand.tip_frames[f]
        if not pm.existFrame(link):
            return ReachModel(False)
        fr = pm.frames[pm.getFrameId(link)]
        frames[f] = (
            int(fr.parentJoint) - 2,
            np.array(fr.placement.rotation),
            np.array(fr.placement.translation),
        )
    links = {}
    for fr in pm.frames:  # every link (a BODY frame), welded links included, on its movable joint
        if fr.type == pin.FrameType.BODY and int(fr.parentJoint) >= 1:
            links[fr.name] = (
                int(fr.parentJoint) - 2,
                np.array(fr.placement.rotation),
                np.array(fr.placement.translation),
            )
    return ReachModel(
        True,
        pl_R,
        pl_p,
        parents,
        kinds,
        axes,
        drake_q,
        np.array(free, dtype=np.int64),
        lower,
        upper,
        C,
        c0,
        frames,
        links,
        np.array(hand.X_WB, dtype=float),
    )


def reach(model: DrakeHandModel, task: _Task, x: Array) -> tuple[bool, Array]:
    """Levenberg–Marquardt from the full position vector x; (every point within tolerance, q).

    ``q`` is x with the hand joints, a floating palm and a free object moved; the object keeps R_WO =
    R_z(ψ) R0. The caller verifies it with Drake (the stage's own convergence is not the promise).
    """
    from handplan.robot.ik._reach_kernel import reach_q

    rm = reach_model(model)
    if not rm.supported:
        return False, x
    floating = bool(model.hand.floating)
    yaw_free = not task.object_fixed
    pos_free = yaw_free and bool(np.any(task.lower[model.object_q[4:]] < task.upper[model.object_q[4:]]))
    pt_parent, local, support, pads = _points(model, rm, task.fingers)
    if pads:  # (m, 3) the points' targets in O: each tip centre, then its flat pad's lever point
        targets = np.array([task.tips[i] if f is None else task.pad(f) for i, f in pads])
    else:
        targets = np.ascontiguousarray(task.tips)
    converged, q = reach_q(
        rm.pl_R,
        rm.pl_p,
        rm.parents,
        rm.kinds,
        rm.axes,
        pt_parent,
        local,
        support,
        rm.C,
        rm.c0,
        rm.lower,
        rm.upper,
        rm.drake_q,
        rm.free,
        model.base_q,
        model.object_q,
        np.ascontiguousarray(x, dtype=float),
        rm.X_WB,
        floating,
        yaw_free,
        pos_free,
        np.ascontiguousarray(task.R0),
        targets,
        _PARAMS,
    )
    return bool(converged), q


def _points(
    model: DrakeHandModel, rm: ReachModel, fingers: tuple[str, ...]
) -> tuple[NDArray[np.int64], Array, NDArray[np.bool_], tuple[tuple[int, str | None], ...]]:
    """The stage's points for ``fingers``, made once per finger tuple (cached on ``rm``).

    Returns each point's joint (m,), its position (m, 3) in that joint's frame [m], the joints that move it
    (m, nj), and, when a finger has a flat pad, each point's (contact index, None for the tip centre or the
    finger for its pad's lever point); () without pads, the targets then being the tip centres.
    """
    cached = rm.points.get(fingers)
    if cached is not None:
        return cached
    parent, local = [], []
    rows: list[tuple[int, str | None]] = []
    for i, f in enumerate(fingers):
        a, R_JT, p_JT = rm.frames[f]
        parent.append(a)
        local.append(p_JT)  # the tip frame's origin in its joint's frame
        rows.append((i, None))
        if f in model.pad_axes:
            parent.append(a)
            local.append(p_JT + R_JT @ (PAD_AXIS_LENGTH_M * model.pad_axes[f]))
            rows.append((i, f))
    pt_parent = np.array(parent, dtype=np.int64)
    pads = tuple(rows) if any(f is not None for _, f in rows) else ()
    out = (pt_parent, np.array(local), _support(rm, pt_parent), pads)
    rm.points[fingers] = out
    return out


_PARAMS = np.array(  # the kernel's prm, in its P_* order
    [
        REACH_TOLERANCE_M**2,
        REACH_MAX_ITERATIONS,
        REACH_DAMPING_BIAS,
        DAMPING_START,
        DAMPING_SHRINK,
        DAMPING_GROW,
        DAMPING_RANGE[0],
        DAMPING_RANGE[1],
        MAX_REJECTED_STEPS,
        STALL_ITERATIONS,
        BOUND_TOLERANCE,
    ],
    dtype=float,
)


def _rotation_wxyz(wxyz: Array) -> Array:
    """(3, 3) rotation of a unit quaternion (w, x, y, z) (normalized here)."""
    v = np.asarray(wxyz, dtype=float)
    w, x, y, z = (v / math.sqrt(v.dot(v))).tolist()  # np.linalg.norm's sum, without its overhead
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _wxyz(R: Array) -> Array:
    """(4,) unit quaternion (w, x, y, z), w ≥ 0, of a rotation matrix (Shepperd's method; scipy's takes ~40×).

    On Python floats (a call is a few µs of a solve's fast path); NaN where a root's argument is negative
    (no rotation matrix).
    """
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = np.asarray(R, dtype=float).tolist()
    tr = m00 + m11 + m22
    i = max(range(4), key=(tr, m00, m11, m22).__getitem__)  # the first largest, as np.argmax
    if i == 0:
        s = 2.0 * _sqrt(1.0 + tr)
        v = [0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s]
    elif i == 1:
        s = 2.0 * _sqrt(1.0 + m00 - m11 - m22)
        v = [(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s]
    elif i == 2:
        s = 2.0 * _sqrt(1.0 + m11 - m00 - m22)
        v = [(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s]
    else:
        s = 2.0 * _sqrt(1.0 + m22 - m00 - m11)
        v = [(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s]
    q = np.array(v)
    q /= math.sqrt(q.dot(q))  # np.linalg.norm's sum, without its overhead
    return -q if q[0] < 0 else q


def _sqrt(a: float) -> float:
    """√a, NaN for a < 0 (as np.sqrt, without its warning)."""
    return math.sqrt(a) if a >= 0.0 else math.nan


def _pose(wxyz_xyz: Array) -> Array:
    """(4, 4) pose of a free body's 7 positions (quaternion wxyz, then xyz)."""
    X = np.eye(4)
    X[:3, :3] = _rotation_wxyz(wxyz_xyz[:4])
    X[:3, 3] = wxyz_xyz[4:]
    return X


def tip_kinematics(model: DrakeHandModel, q: Array, fingers: tuple[str, ...]) -> tuple[Array, Array]:
    """The kernel's forward kinematics at the full position vector q: tip origins and their Jacobian.

    Returns p_W (n, 3) the tip frames' origins in W [m] and J (3n, k [+ 6]) their derivative with respect
    to the stage's variables: the independent joints (:attr:`ReachModel.free`; a mimic joint moves with its
    parent) and, for a floating hand, the palm's world-frame increment (δp [m], δω [rad]). For tests and
    diagnostics; :func:`reach` uses the same kernel.
    """
    rm = reach_model(model)
    if not rm.supported:
        raise HandError(f"the Jacobian stage cannot represent hand {model.hand.name!r}")
    floating = bool(model.hand.floating)
    parent = np.array([rm.frames[f][0] for f in fingers], dtype=np.int64)
    local = np.array([rm.frames[f][2] for f in fingers])
    X_WB = _pose(q[model.base_q]) if floating else np.asarray(model.hand.X_WB, dtype=float)
    r, J = point_kinematics(
        rm,
        parent,
        local,
        np.ascontiguousarray(q[rm.free]),
        np.ascontiguousarray(X_WB[:3, :3]),
        np.ascontiguousarray(X_WB[:3, 3]),
        floating,
    )
    return r.reshape(-1, 3), J


def point_kinematics(
    rm: ReachModel,
    parent: NDArray[np.int64],
    local: Array,
    z: Array,
    R_WB: Array,
    p_WB: Array,
    floating: bool,
    support: NDArray[np.bool_] | None = None,
) -> tuple[Array, Array]:
    """Points fixed in joint frames: their positions (3m,) in W [m] and Jacobian (3m, k [+ 6]) at z and the palm.

    ``parent`` (m,) the joint each point is fixed in (−1: the palm), ``local`` (m, 3) its position there;
    the columns as in :func:`tip_kinematics`. ``support``: the points' joint supports when the caller has
    them already (the push keeps them per hand), else computed here.
    """
    from handplan.robot.ik._reach_kernel import evaluate_points

    return evaluate_points(
        rm.pl_R,
        rm.pl_p,
        rm.parents,
        rm.kinds,
        rm.axes,
        parent,
        np.ascontiguousarray(local),
        _support(rm, parent) if support is None else support,
        rm.C,
        rm.c0,
        z,
        R_WB,
        p_WB,
        floating,
    )


def _support(rm: ReachModel, parent: NDArray[np.int64]) -> NDArray[np.bool_]:
    """(m, nj): joint j moves point i (it is the point's joint or one of its ancestors)."""
    support = np.zeros((parent.size, rm.parents.size), dtype=np.bool_)
    for i, a in enumerate(parent.tolist()):
        while a >= 0:
            support[i, a] = True
            a = int(rm.parents[a])
    return support


def warm_up() -> None:
    """Compile (or load from numba's cache) the Jacobian stage's kernels, so the first solve is fast.

    A fresh environment compiles them in a few seconds (``make install`` calls this once); later processes
    load the machine code from ``handplan/robot/ik/__pycache__``.
    """
    from handplan.robot.ik._reach_kernel import box_frames, box_gaps, evaluate_points, place_palm, reach_q

    eye, z3, eye4 = np.eye(3), np.zeros(3), np.eye(4)
    tree = (eye[None], z3[None], np.array([-1]), np.array([0]), np.array([[0.0, 0.0, 1.0]]))
    pt = (np.array([0]), np.array([[0.1, 0.0, 0.0]]), np.ones((1, 1), dtype=np.bool_))
    coupling = (np.ones((1, 1)), np.zeros(1))
    evaluate_points(*tree, *pt, *coupling, np.zeros(1), eye, z3, True)
    x = np.zeros(15)  # one joint, then the palm's and the object's quaternion and position
    x[[1, 8]] = 1.0
    drake_q, free, base_q, object_q = np.array([0]), np.array([0]), np.arange(1, 8), np.arange(8, 15)
    place_palm(x, object_q, base_q, eye4, eye[:2].copy(), eye[1:].copy(), eye4)
    bounds, targets = (np.array([-1.0]), np.array([1.0])), np.array([[0.0, 0.1, 0.0]])
    reach_q(
        *tree,
        *pt,
        *coupling,
        *bounds,
        drake_q,
        free,
        base_q,
        object_q,
        x,
        eye4,
        True,
        True,
        True,
        eye,
        targets,
        _PARAMS,
    )
    one = np.array([0])
    R_WG, p_WG = box_frames(*tree, drake_q, x, True, base_q, eye4, object_q, one, eye[None], z3[None])
    box_gaps(R_WG, p_WG, np.ones((1, 3)), one, one, 0.02)
