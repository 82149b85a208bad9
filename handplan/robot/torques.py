"""Joint torques that hold a grasp, by Pinocchio, checked against the effort limits.

Static equilibrium of the hand, with f_i the force finger i applies ON the object (so −f_i acts on the
finger at the contact point C_i)::

    τ = g(q) + Σ_i J_i(q)ᵀ f_i

where g(q) is the generalized gravity force (the torque that holds the hand's own weight) and J_i the
(3, nv) translational Jacobian, world-aligned, of the point C_i fixed to fingertip link T_i. The contact
point is on the tip sphere: ``p_TC = R_TW·(−r·n_i)`` from the tip centre, expressed in T.

URDF ``<mimic>`` joints are not actuated: a follower f with ``q_f = k·q_l + c`` moves with its leader l,
so by virtual work (δq_f = k·δq_l) the leader's actuator carries ``τ_l + k·τ_f`` and the pair is limited
by ``e_l + |k|·e_f`` (each joint's limit is its share of the one actuator, as in the simulation's
actuators, :mod:`handplan.physics.plant`). Limits are checked per actuator.

Pinocchio (``pinocchio``) is imported here only, on first use. One model + data pair is built per hand
and reused. Every hand gets a free-flyer root joint: for a floating hand it is the palm, whose 6
generalized forces are the wrench the wrist must supply; for a fixed base it is set to the mount pose
``X_WB`` and its 6 entries are the reaction at the mount (not reported). Joints are matched by name
(Pinocchio and Drake order them differently).
"""

from __future__ import annotations

import functools
import math
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly as _readonly
from handplan.core.statics import DEFAULT_GRAVITY
from handplan.errors import GraspError, HandError

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.hands import Hand

__all__ = [
    "ActuatorLoads",
    "PinocchioHandModel",
    "TorqueResult",
    "actuator_loads_many",
    "get_pinocchio_model",
    "hold_torques",
    "hold_torques_many",
]

Array = NDArray[np.float64]

ROOT_JOINT_NAME = "root_joint"  # Pinocchio's name of the added free-flyer
BASE_DOFS = 6  # free-flyer velocity dimension (linear, angular)
PINOCCHIO_CACHE_SIZE = 16  # Pinocchio hand models kept per process, least recently used dropped


@dataclass(frozen=True)
class TorqueResult:
    """Joint torques holding a grasp, and their use of the effort limits.

    Attributes:
        joints: the hand's movable joints (Pinocchio order).
        torque: joint -> τ [N·m] (revolute) or [N] (prismatic): gravity plus contact forces, the generalized
            force of each joint's own coordinate (a mimic follower's included).
        g_q: joint -> the gravity part g(q) of τ [N·m] or [N].
        limit: joint -> effort limit [N·m] or [N] (``hand.effort_limit`` over the URDF's).
        actuators: the actuated joints (every movable joint but the mimic followers), Pinocchio order.
        actuator_torque: actuator -> what its actuator carries, τ_l + Σ k·τ_f over its followers [N·m] or
            [N] (τ_l when it has none).
        actuator_limit: actuator -> e_l + Σ |k|·e_f [N·m] or [N].
        margin: actuator -> actuator_limit − |actuator_torque| [N·m] or [N] (negative when exceeded).
        usage: actuator -> |actuator_torque| / actuator_limit [-] (1 at the limit).
        within_limits: every actuator within its limit.
        worst_joint: the actuator of largest usage.
        wrist_wrench_W: (6,) for a floating hand, the wrench the wrist applies ON the palm to hold the hand
            still: force [N] then moment [N·m] about the palm (URDF root B) origin, both expressed in W;
            None for a fixed base.
        wrist_gravity_W: (6,) the part of ``wrist_wrench_W`` that holds the hand's own weight; None for a
            fixed base.
    """

    joints: tuple[str, ...]
    torque: Mapping[str, float]
    g_q: Mapping[str, float]
    limit: Mapping[str, float]
    margin: Mapping[str, float]
    usage: Mapping[str, float]
    within_limits: bool
    worst_joint: str
    wrist_wrench_W: Array | None
    wrist_gravity_W: Array | None
    actuators: tuple[str, ...] = ()
    actuator_torque: Mapping[str, float] = field(default_factory=dict)
    actuator_limit: Mapping[str, float] = field(default_factory=dict)

    @property
    def max_usage(self) -> float:
        """Largest |τ| / limit over the joints [-]."""
        return float(self.usage[self.worst_joint]) if self.joints else 0.0


class PinocchioHandModel:
    """A hand's Pinocchio model (free-flyer root) and data, built once per hand.

    Attributes:
        hand: the :class:`handplan.robot.hands.Hand`.
        model, data: Pinocchio's model and data.
        joint_names: the hand's movable joints in Pinocchio order.
        idx_q, idx_v: joint name -> index into q / v (1-DoF joints).
        tip_frame_ids: finger -> Pinocchio frame id of its tip link.
        urdf_effort: joint name -> the URDF's effort limit as Pinocchio read it.
    """

    def __init__(self, hand: Hand) -> None:
        import pinocchio as pin

        self.hand = hand
        self._lock = threading.Lock()
        try:
            self.model = pin.buildModelFromXML(hand.resolved_urdf_xml(), pin.JointModelFreeFlyer())
        except (RuntimeError, ValueError) as exc:  # pragma: no cover - a registered hand parses
            raise HandError(
                f"Pinocchio cannot parse the URDF of hand {hand.name!r} ({hand.urdf}): {exc}"
            ) from exc
        self.data = self.model.createData()
        m = self.model
        self.idx_q: dict[str, int] = {}
        self.idx_v: dict[str, int] = {}
        self.urdf_effort: dict[str, float] = {}
        names = []
        for jid in range(1, m.njoints):
            name = m.names[jid]
            if name == ROOT_JOINT_NAME:
                continue
            if m.nvs[jid] != 1:
                raise HandError(
                    f"hand {hand.name!r}: joint {name!r} has {m.nvs[jid]} DoFs; only 1-DoF "
                    "joints are supported after the root"
                )
            names.append(name)
            self.idx_q[name] = int(m.idx_qs[jid])
            self.idx_v[name] = int(m.idx_vs[jid])
            self.urdf_effort[name] = float(m.effortLimit[m.idx_vs[jid]])
        self.joint_names = tuple(names)
        self.tip_frame_ids = {}
        for f in hand.fingers:
            link = hand.tip_frames[f]
            if not m.existFrame(link):
                raise HandError(f"hand {hand.name!r} finger {f!r}: tip frame {link!r} is not in its URDF")
            self.tip_frame_ids[f] = m.getFrameId(link)
        self.limits = {j: float(hand.effort_limit(j, self.urdf_effort[j])) for j in self.joint_names}
        self.couplings = mimic_couplings(hand, self.joint_names)
        followers = {f for fs in self.couplings.values() for f, _ in fs}
        self.actuators = tuple(j for j in self.joint_names if j not in followers)

    def actuator_map(self, limit: Mapping[str, float]) -> tuple[Array, Array]:
        """(A (actuators, nv), limits (actuators,)): actuator torques A τ and limits, as :class:`TorqueResult`'s.

        Row a of A picks τ_a plus k·τ_f of each mimic follower f; its limit is e_a + Σ |k|·e_f.
        """
        A = np.zeros((len(self.actuators), self.model.nv))
        lim = np.zeros(len(self.actuators))
        for r, a in enumerate(self.actuators):
            A[r, self.idx_v[a]] = 1.0
            lim[r] = limit[a]
            for f, k in self.couplings.get(a, ()):
                A[r, self.idx_v[f]] += k
                lim[r] += abs(k) * limit[f]
        return A, lim

    def q_vector(self, q: Mapping[str, float], X_WB: ArrayLike) -> Array:
        """Pinocchio's (nq,) configuration: the free-flyer at X_WB and joints by name (others nominal)."""
        import pinocchio as pin

        X = np.asarray(X_WB, dtype=float)
        if X.shape != (4, 4):
            raise GraspError(f"X_WB must be a 4x4 pose, got shape {X.shape}")
        qv = np.zeros(self.model.nq)
        qv[:7] = pin.SE3ToXYZQUAT(pin.SE3(X[:3, :3], X[:3, 3]))
        for name in self.joint_names:
            qv[self.idx_q[name]] = self.hand.nominal_position(name)
        for name, value in q.items():
            if name not in self.idx_q:
                raise HandError(
                    f"unknown joint {name!r} of hand {self.hand.name!r}; joints are: "
                    f"{', '.join(self.joint_names)}"
                )
            qv[self.idx_q[name]] = float(value)
        return qv

    def contact_jacobian(self, qv: Array, finger: str, p_TC: ArrayLike) -> Array:
        """(3, nv) world-aligned translational Jacobian of the point p_TC [m] fixed in finger's tip frame.

        Requires ``pin.computeJointJacobians`` and ``pin.updateFramePlacements`` at qv (done by callers).
        """
        import pinocchio as pin

        fid = self.tip_frame_ids[finger]
        J = pin.getFrameJacobian(self.model, self.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        # J: (6, nv), linear rows first
        R_WT = self.data.oMf[fid].rotation
        r = R_WT @ np.asarray(p_TC, dtype=float)  # (3,) offset of C from the tip origin, in W
        return J[:3] - pin.skew(r) @ J[3:]  # v_C = v_T + ω × r


def mimic_couplings(hand: Hand, joints: tuple[str, ...]) -> dict[str, tuple[tuple[str, float], ...]]:
    """Leader -> ((follower, multiplier k), ...) of the URDF's ``<mimic>`` joints among ``joints``."""
    out: dict[str, list[tuple[str, float]]] = {}
    for j in hand.joints:
        if j.mimic is not None and j.name in joints and j.mimic in joints:
            out.setdefault(j.mimic, []).append((j.name, float(j.multiplier)))
    return {k: tuple(v) for k, v in out.items()}


_BUILD_LOCK = threading.Lock()  # one build per hand when threads ask for the same model at once


@functools.lru_cache(maxsize=PINOCCHIO_CACHE_SIZE)
def _cached_model(hand: Hand) -> PinocchioHandModel:
    return PinocchioHandModel(hand)


def get_pinocchio_model(hand: Hand) -> PinocchioHandModel:
    """Return the cached :class:`PinocchioHandModel` of ``hand`` (built on first use).

    Cached by the hand's value (:attr:`Hand.key <handplan.robot.hands.Hand>`): a spec loaded again
    unchanged reuses the model; at most ``PINOCCHIO_CACHE_SIZE`` models are kept, least recently used
    dropped.
    """
    with _BUILD_LOCK:
        return _cached_model(hand)


def hold_torques(
    hand: Hand,
    q: Mapping[str, float],
    X_WB: ArrayLike,
    f_W: ArrayLike,
    p_TC: ArrayLike,
    *,
    fingers: tuple[str, ...] | list[str] | None = None,
    gravity: float = DEFAULT_GRAVITY,
    effort_limits: Mapping[str, float] | None = None,
) -> TorqueResult:
    """Joint torques τ = g(q) + Σ J_iᵀ f_i that hold the hand still while it applies the contact forces.

    Args:
        hand: a :class:`handplan.robot.hands.Hand`.
        q: joint name -> position [rad] or [m]; joints not given take their nominal value.
        X_WB: (4, 4) pose of the hand base B (URDF root) in W: the palm for a floating hand, the mount
            for a fixed base.
        f_W: (n, 3) force finger i applies ON the object, expressed in W [N].
        p_TC: (n, 3) contact point of finger i in its tip frame T_i [m] (``R_TW·(−r·n_W)`` on a sphere).
        fingers: the finger of each row (default the hand's first n fingers).
        gravity: magnitude of the gravitational acceleration along −ẑ_W [m/s²].
        effort_limits: joint -> limit [N·m] or [N] overriding the hand's (e.g. a job's overrides).

    Returns:
        A :class:`TorqueResult`.

    Raises:
        GraspError: malformed forces or contact points, or an unknown finger.
        HandError: an unknown joint name in ``q``.
    """
    f = np.asarray(f_W, dtype=float)
    if f.ndim != 2 or f.shape[1] != 3:
        raise GraspError(f"f_W must have shape (n, 3), got {f.shape}")
    return hold_torques_many(
        hand, q, X_WB, f[None], p_TC, fingers=fingers, gravity=gravity, effort_limits=effort_limits
    )[0]


def hold_torques_many(
    hand: Hand,
    q: Mapping[str, float],
    X_WB: ArrayLike,
    f_W: ArrayLike,
    p_TC: ArrayLike,
    *,
    fingers: tuple[str, ...] | list[str] | None = None,
    gravity: float = DEFAULT_GRAVITY,
    effort_limits: Mapping[str, float] | None = None,
) -> list[TorqueResult]:
    """:func:`hold_torques` for k sets of contact forces on one configuration, g(q) and J computed once.

    Force sets on one configuration share its gravity torques and contact Jacobians, computed once; each
    set then costs one product Σ J_iᵀ f_i (:func:`actuator_loads_many` gives the same numbers as arrays).

    Args:
        hand: a :class:`handplan.robot.hands.Hand`.
        q: joint name -> position [rad] or [m]; joints not given take their nominal value.
        X_WB: (4, 4) pose of the hand base B in W.
        f_W: (k, n, 3) the k force sets [N], each as ``f_W`` of :func:`hold_torques`.
        p_TC: (n, 3) contact point of finger i in its tip frame T_i [m].
        fingers: the finger of each row (default the hand's first n fingers).
        gravity: magnitude of the gravitational acceleration along −ẑ_W [m/s²].
        effort_limits: joint -> limit [N·m] or [N] overriding the hand's.

    Returns:
        One :class:`TorqueResult` per force set, in order.
    """
    pm, g, tau_c, limit = _generalized_forces(hand, q, X_WB, f_W, p_TC, fingers, gravity, effort_limits)
    R_WB = np.asarray(X_WB, dtype=float)[:3, :3]
    A, lim = pm.actuator_map(limit)
    return [_torque_result(hand, pm, g + t, g, limit, R_WB, A, lim) for t in tau_c]


@dataclass(frozen=True)
class ActuatorLoads:
    """What each actuator carries for k force sets (:func:`actuator_loads_many`).

    Attributes:
        actuators: the actuated joints (:attr:`TorqueResult.actuators`).
        torque: (k, a) actuator torques τ_l + Σ k·τ_f [N·m] or [N].
        limit: (a,) actuator limits e_l + Σ |k|·e_f [N·m] or [N].
        usage: (k, a) |torque| / limit [-] (inf where a limit is 0).
    """

    actuators: tuple[str, ...]
    torque: Array
    limit: Array
    usage: Array

    @property
    def max_usage(self) -> Array:
        """(k,) the largest usage of each force set [-] (0 without actuators)."""
        return self.usage.max(axis=1, initial=0.0)

    @property
    def within_limits(self) -> NDArray[np.bool_]:
        """(k,) every actuator within its limit (|torque| ≤ limit), as :attr:`TorqueResult.within_limits`."""
        return np.all(np.abs(self.torque) <= self.limit, axis=1)


def actuator_loads_many(
    hand: Hand,
    q: Mapping[str, float],
    X_WB: ArrayLike,
    f_W: ArrayLike,
    p_TC: ArrayLike,
    *,
    fingers: tuple[str, ...] | list[str] | None = None,
    gravity: float = DEFAULT_GRAVITY,
    effort_limits: Mapping[str, float] | None = None,
) -> ActuatorLoads:
    """:func:`hold_torques_many`'s actuator torques, limits and usages as arrays, without per-joint reports.

    The same arguments and the same numbers as each :class:`TorqueResult`'s ``actuator_torque``,
    ``actuator_limit`` and ``usage``, in one array product (~20× faster for the 27 force sets of a
    disturbance check).
    """
    pm, g, tau_c, limit = _generalized_forces(hand, q, X_WB, f_W, p_TC, fingers, gravity, effort_limits)
    A, lim = pm.actuator_map(limit)
    a_tau = (g + tau_c) @ A.T  # (k, actuators)
    usage = np.where(lim > 0.0, np.abs(a_tau) / np.where(lim > 0.0, lim, 1.0), math.inf)
    return ActuatorLoads(pm.actuators, a_tau, lim, usage)


def _generalized_forces(
    hand: Hand,
    q: Mapping[str, float],
    X_WB: ArrayLike,
    f_W: ArrayLike,
    p_TC: ArrayLike,
    fingers: tuple[str, ...] | list[str] | None,
    gravity: float,
    effort_limits: Mapping[str, float] | None,
) -> tuple[PinocchioHandModel, Array, Array, dict[str, float]]:
    """(model, g (nv,), Σ_i J_iᵀ f_i (k, nv), joint limits) of :func:`hold_torques_many`'s arguments, checked."""
    import pinocchio as pin

    F = np.asarray(f_W, dtype=float)
    p = np.asarray(p_TC, dtype=float)
    if F.ndim != 3 or F.shape[2] != 3:
        raise GraspError(f"f_W must have shape (k, n, 3), got {F.shape}")
    if p.shape != F.shape[1:]:
        raise GraspError(f"p_TC must have the shape of f_W {F.shape[1:]}, got {p.shape}")
    if not (np.all(np.isfinite(F)) and np.all(np.isfinite(p))):
        raise GraspError("f_W and p_TC must be finite")
    if not (math.isfinite(gravity) and gravity >= 0):
        raise GraspError(f"gravity must be a finite magnitude >= 0 [m/s²], got {gravity!r}")
    n = F.shape[1]
    fingers_t = tuple(hand.fingers[:n]) if fingers is None else tuple(fingers)
    if len(fingers_t) != n:
        raise GraspError(f"{n} forces but {len(fingers_t)} fingers {fingers_t}")
    for name in fingers_t:
        if name not in hand.fingers:
            raise GraspError(
                f"unknown finger {name!r}; fingers of {hand.name} are: {', '.join(hand.fingers)}"
            )

    pm = get_pinocchio_model(hand)
    with pm._lock:
        model, data = pm.model, pm.data
        qv = pm.q_vector(q, X_WB)
        model.gravity.linear = np.array([0.0, 0.0, -gravity])
        g = np.array(pin.computeGeneralizedGravity(model, data, qv))  # (nv,)
        pin.computeJointJacobians(model, data, qv)
        pin.updateFramePlacements(model, data)
        J = np.stack([pm.contact_jacobian(qv, name, p[i]) for i, name in enumerate(fingers_t)])  # (n, 3, nv)
    tau_c = np.einsum("icv,kic->kv", J, F)  # (k, nv): Σ_i J_iᵀ f_i per force set
    limit = dict(pm.limits)
    for j, value in (effort_limits or {}).items():
        if j not in limit:
            raise HandError(
                f"effort limit given for unknown joint {j!r}; joints are: {', '.join(pm.joint_names)}"
            )
        limit[j] = float(value)
    return pm, g, tau_c, limit


def _torque_result(
    hand: Hand,
    pm: PinocchioHandModel,
    tau: Array,
    g: Array,
    limit: dict[str, float],
    R_WB: Array,
    A: Array,
    lim: Array,
) -> TorqueResult:
    """The :class:`TorqueResult` of generalized forces tau (nv,) with gravity part g (nv,).

    ``A``, ``lim``: :meth:`PinocchioHandModel.actuator_map` of ``limit``.
    """
    names = pm.joint_names
    torque = {j: float(tau[pm.idx_v[j]]) for j in names}
    g_q = {j: float(g[pm.idx_v[j]]) for j in names}
    acts = pm.actuators
    a_tau = dict(zip(acts, (A @ tau).tolist(), strict=True))
    a_lim = dict(zip(acts, lim.tolist(), strict=True))
    margin = {a: a_lim[a] - abs(a_tau[a]) for a in acts}
    usage = {a: (abs(a_tau[a]) / a_lim[a] if a_lim[a] > 0 else math.inf) for a in acts}
    worst = max(acts, key=usage.__getitem__) if acts else ""
    wrench = wrench_g = None
    if hand.floating:
        # Free-flyer generalized forces: [force; moment] in B about B's origin.
        wrench = _readonly(np.concatenate([R_WB @ tau[:3], R_WB @ tau[3:6]]))
        wrench_g = _readonly(np.concatenate([R_WB @ g[:3], R_WB @ g[3:6]]))
    return TorqueResult(
        joints=names,
        torque=torque,
        g_q=g_q,
        limit=dict(limit),
        margin=margin,
        usage=usage,
        within_limits=all(abs(a_tau[a]) <= a_lim[a] for a in acts),
        worst_joint=worst,
        wrist_wrench_W=wrench,
        wrist_gravity_W=wrench_g,
        actuators=acts,
        actuator_torque=a_tau,
        actuator_limit=a_lim,
    )


def contact_points_in_tips(
    hand: Hand,
    q: Mapping[str, float],
    X_WB: ArrayLike,
    n_W: ArrayLike,
    fingers: tuple[str, ...] | list[str] | None = None,
) -> Array:
    """(n, 3) contact points p_TC [m] on the tip spheres: −r·n_i from each tip centre, in the tip frame.

    Args:
        hand: the hand.
        q: joint name -> position.
        X_WB: (4, 4) base pose in W.
        n_W: (n, 3) outward object normals at the contacts, in W.
        fingers: the finger of each row (default the hand's first n fingers).
    """
    import pinocchio as pin

    n = np.asarray(n_W, dtype=float)
    fingers_t = tuple(hand.fingers[: n.shape[0]]) if fingers is None else tuple(fingers)
    pm = get_pinocchio_model(hand)
    with pm._lock:
        qv = pm.q_vector(q, X_WB)
        pin.framesForwardKinematics(pm.model, pm.data, qv)
        R = [pm.data.oMf[pm.tip_frame_ids[f]].rotation.copy() for f in fingers_t]
    return np.array([R[i].T @ (-hand.tip_radius * n[i] / np.linalg.norm(n[i])) for i in range(len(R))])
