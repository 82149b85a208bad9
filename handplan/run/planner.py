"""plan(): a hand, an object and contact points in; a PlanResult out.

The arrows of the pipeline (docs/architecture.md), and nothing else::

    contacts on the surface → Grasp at the COM → attitude (the theorem where its forces fit the cones, else
      the friction search; μ is always finite: the job's, or DEFAULT_MU, marked assumed; the cones are the
      planning margins' μ_plan, shifted by the least normal forces: handplan.run.margins)
      → Drake IK (X_WO, q, base pose) → forces in W → Pinocchio torques → the disturbance margin → PlanResult

Malformed input raises a :class:`~handplan.errors.HandplanError`; a plan that fails (friction infeasible,
unreachable, torque exceeded) is a result with that status and a reason.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from handplan.core.attitude import optimal_attitude
from handplan.core.pinch import hanging_attitude
from handplan.core.statics import Grasp, forces_in_cones, theorem_attitude
from handplan.errors import GraspError, HandError, JobError
from handplan.results import (
    FRICTION_INFEASIBLE,
    IK_FAILED,
    OK,
    TORQUE_EXCEEDED,
    IKReport,
    PlanResult,
)
from handplan.robot.hands import Hand, load_hand
from handplan.robot.objects import Shape, object_from_dict
from handplan.run.jobs import DEFAULT_MU, Job, PlanOptions
from handplan.run.margins import resolve_margins

__all__ = ["plan", "plan_job", "resolve_job_hand"]

JOB_EFFORT_SOURCE = "the job's effort_limits"  # PlanResult.effort_sources of a limit the job overrides


def _as_hand(hand: Hand | str) -> Hand:
    return hand if isinstance(hand, Hand) else load_hand(hand)


def _as_object(obj: Shape | Mapping[str, Any], base_dir: Any = None) -> Shape:
    if isinstance(obj, Shape):
        return obj
    if isinstance(obj, Mapping):
        return object_from_dict(obj, base_dir=base_dir)
    raise JobError(f"object must be a Shape or a mapping like {{shape: box, size: [...]}}, got {obj!r}")


def _ordered_contacts(
    hand: Hand, contacts: Mapping[str, Sequence[float]] | Sequence[Any]
) -> tuple[tuple[str, ...], np.ndarray]:
    """Finger names (in the hand's order) and their contact points (n, 3) [m]."""
    if isinstance(contacts, Mapping):
        pairs = list(contacts.items())
    else:
        try:
            pairs = [(f, p) for f, p in contacts]
        except (TypeError, ValueError):
            raise JobError(
                f"contacts must map finger -> [x, y, z] or be a list of (finger, point) pairs, got {contacts!r}"
            ) from None
    seen: set[str] = set()
    for finger, _ in pairs:
        if finger in seen:
            raise JobError(f"finger {finger!r} is given two contacts; each finger touches the object once")
        seen.add(finger)
    names = hand.check_fingers([f for f, _ in pairs])
    by_name = dict(pairs)
    fingers = tuple(f for f in hand.fingers if f in by_name)
    try:
        p = np.array([by_name[f] for f in fingers], dtype=float)
    except (TypeError, ValueError):
        raise JobError(f"each contact must be [x, y, z] in metres, got {dict(pairs)!r}") from None
    if p.shape != (len(names), 3):
        raise JobError(f"each contact must be [x, y, z] in metres, got {dict(pairs)!r}")
    bad = ~np.isfinite(p)
    if bad.any():
        i = int(np.argwhere(bad)[0][0])
        raise JobError(
            f"contact of finger {fingers[i]!r} is {p[i].tolist()}; coordinates must be finite numbers"
        )
    return fingers, p


def plan(
    hand: Hand | str,
    obj: Shape | Mapping[str, Any],
    contacts: Mapping[str, Sequence[float]] | Sequence[Any],
    mu: float | None = None,
    *,
    options: PlanOptions | None = None,
    base_dir: Any = None,
    q_seed: Mapping[str, float] | None = None,
    ik_resolves: int | None = None,
) -> PlanResult:
    """Plan a grasp: the optimal attitude, a hand configuration that realizes it, and the torques.

    Args:
        hand: a :class:`~handplan.robot.hands.Hand`, a registered hand name or a hand spec path.
        obj: a :class:`~handplan.robot.objects.Shape` or its job-file dict (``{shape: box, size: [...], mass}``).
        contacts: finger → contact point on the surface, in the shape frame O [m].
        mu: Coulomb friction coefficient ≥ 0 (0: frictionless, normal forces only), or None for
            :data:`~handplan.run.jobs.DEFAULT_MU` (the result says ``mu_assumed``). Every plan has fingers that
            only push, inside their cones: unlimited friction is no physical contact (docs/theory.md §9).
        options: :class:`~handplan.run.jobs.PlanOptions` (normal-force cap, fixed object pose, IK settings).
        base_dir: folder that a mesh file path in the ``obj`` mapping is relative to (not with a Shape).
        q_seed: joint name → position [rad or m] for IK's first attempt in place of the nominal posture
            (the search passes the sampled configuration that nearly touches the contacts); joints not
            named keep their nominal values.
        ik_resolves: at most this many collision-constrained IK re-solves (None: no cap; the search passes
            1 for a floating hand, see :func:`~handplan.robot.ik.solve_ik`).

    Returns:
        A :class:`~handplan.results.PlanResult` with status ok, friction_infeasible, ik_failed or
        torque_exceeded and, when not ok, a reason.

    Raises:
        HandplanError: unknown hand or finger, malformed object, a contact off the surface, NaN, a finger
            named twice, contacts that do not make a prehensile grasp, or an argument that would do
            nothing (``base_dir`` with a Shape).
    """
    t0 = time.perf_counter()
    timing: dict[str, float] = {}
    options = options or PlanOptions()
    if base_dir is not None and isinstance(obj, Shape):
        raise JobError(
            f"base_dir ({str(base_dir)!r}) resolves a mesh file path in an object mapping, but the object is "
            f"an already loaded {type(obj).__name__}: it would do nothing; drop base_dir"
        )
    hand = _as_hand(hand)
    shape = _as_object(obj, base_dir)
    if mu is not None and (
        not isinstance(mu, int | float) or isinstance(mu, bool) or not np.isfinite(mu) or mu < 0
    ):
        raise GraspError(f"friction coefficient mu must be a finite number ≥ 0 (0: frictionless), got {mu!r}")
    mu_assumed = mu is None
    mu_ = DEFAULT_MU if mu is None else float(mu)
    unknown = sorted(set(options.effort_limits) - set(hand.joint_names))
    if unknown:
        raise HandError(
            f"effort_limits name unknown joint(s) {unknown}; joints are: {', '.join(hand.joint_names)}"
        )
    fingers, p_raw = _ordered_contacts(hand, contacts)
    p_OC, n_O = shape.check_contacts(p_raw, tol=options.contact_tolerance, names=list(fingers))
    com_O = np.asarray(shape.com_O, dtype=float)
    grasp = Grasp(p_OC - com_O, n_O, mass=shape.mass)
    theorem = theorem_attitude(grasp)  # pulling allowed: the bound every attitude's cost is measured against
    margins = resolve_margins(options, mu_, fingers, grasp.weight)
    least = margins.least
    base: dict[str, Any] = dict(
        hand=hand.name,
        hand_urdf=str(hand.urdf),
        fingers=fingers,
        tip_frames={f: hand.tip_frame(f) for f in fingers},
        tip_radius=hand.tip_radius,
        object=shape.to_dict(),
        contacts_O=p_OC,
        normals_O=n_O,
        com_O=com_O,
        theorem_gravity_dir_O=theorem.gravity_dir_O,
        theorem_pushes=theorem.pushes,
        theorem_in_cones=forces_in_cones(grasp, theorem.forces, margins.mu_plan),
        mu=mu_,
        mu_assumed=mu_assumed,
        min_cost=grasp.min_cost,
        effort_limits=hand.effort_limits() | dict(options.effort_limits),
        effort_sources=hand.effort_sources() | dict.fromkeys(options.effort_limits, JOB_EFFORT_SOURCE),
        margins=margins.to_dict(),
    )

    # Attitude: pushing forces inside the cones (and under the caps). The search returns the theorem's
    # attitude (or its antipode) at once when those forces fit, and otherwise searches from it.
    caps = None if options.max_normal_force is None else np.full(len(fingers), options.max_normal_force)
    if caps is not None and least is not None and np.any(least >= caps):
        return PlanResult(
            status=FRICTION_INFEASIBLE,
            reason=(
                f"the least normal force (margins.min_normal_force = {float(least.max()):.3g} N) is not below "
                f"the cap (max_normal_force {options.max_normal_force:.4g} N): no force meets both"
            ),
            timing_s={"attitude": time.perf_counter() - t0},
            **base,
        )
    attitude = optimal_attitude(grasp, mu=margins.mu_plan, max_normal_force=caps, min_normal_force=least)
    # a pinch hangs its object below the line (handplan.core.pinch): standing on it, it tips over
    attitude, standing = hanging_attitude(grasp, attitude, margins.mu_plan, caps, least)
    if standing:
        return PlanResult(
            status=FRICTION_INFEASIBLE,
            reason=standing,
            gravity_dir_O=attitude.gravity_dir_O.tolist(),
            timing_s={"attitude": time.perf_counter() - t0},
            **base,
        )
    friction = attitude.friction
    if friction is None or not friction.feasible:
        timing["attitude"] = time.perf_counter() - t0
        why = getattr(friction, "reason", "") or "no attitude admits forces inside the friction cones"
        if margins.describe():
            why += f" (planned with the {margins.describe()}{margins.blame(grasp, caps)})"
        if mu_assumed:
            why += (
                f" (mu = {DEFAULT_MU:g} was assumed: the job gives no friction; give `friction:` for "
                "these fingertips and this object)"
            )
        return PlanResult(
            status=FRICTION_INFEASIBLE,
            reason=why,
            gravity_dir_O=attitude.gravity_dir_O.tolist(),
            timing_s=timing,
            **base,
        )
    f_O = np.asarray(friction.forces)
    g_O = np.asarray(attitude.gravity_dir_O)
    base.update(gravity_dir_O=g_O, cost=float(attitude.cost), friction=friction.to_dict())
    if margins.describe():  # the margins' force cost: the optimum without them
        bare = optimal_attitude(grasp, mu=mu_, max_normal_force=caps)
        bare_cost = float(bare.cost) if bare.friction is not None and bare.friction.feasible else None
        base["margins"] = margins.to_dict() | {"unmargined_cost_N2": bare_cost}
    else:
        base["margins"] = margins.to_dict() | {"unmargined_cost_N2": float(attitude.cost)}
    timing["attitude"] = time.perf_counter() - t0

    # Inverse kinematics (Drake).
    from handplan.robot.ik import as_collision_geometry, get_hand_model, solve_ik

    t1 = time.perf_counter()
    # The object's geometry is always in the model: every configuration is measured for penetration
    # (ik collision: false only skips the collision-constrained re-solves).
    model = get_hand_model(hand, as_collision_geometry(shape))
    X_WO_fixed = None
    if options.object_position is not None and options.object_yaw is not None:
        from handplan.core.statics import rotation_gravity_down

        X_WO_fixed = np.eye(4)
        X_WO_fixed[:3, :3] = rotation_gravity_down(g_O, yaw=options.object_yaw)
        X_WO_fixed[:3, 3] = options.object_position
    ik = solve_ik(
        model,
        p_OC,
        n_O,
        g_O,
        X_WO_fixed=X_WO_fixed,
        p_WO=options.object_position if X_WO_fixed is None else None,
        fingers=fingers,
        seed=options.ik_seed,
        restarts=options.ik_restarts,
        q_seed=q_seed,
        collision=options.collision,
        resolves=ik_resolves,
    )
    timing["ik"] = time.perf_counter() - t1
    report = IKReport(
        success=ik.success,
        solver=ik.solver,
        time_s=ik.time_s,
        max_tip_error_m=ik.max_tip_error_m,
        attitude_error_rad=ik.attitude_error_rad,
        restarts=ik.restarts_used,
        collision_checked=ik.collision_checked,
        min_hand_object_distance_m=ik.clearance.hand_object_m,
        hand_object_pair=ik.clearance.hand_object_pair,
        min_tip_object_distance_m=ik.clearance.tip_object_m,
        tip_object_pair=ik.clearance.tip_object_pair,
        min_hand_hand_distance_m=ik.clearance.hand_hand_m,
        hand_hand_pair=ik.clearance.hand_hand_pair,
    )
    X_WO = np.asarray(ik.X_WO)
    base.update(ik=report, X_WO=X_WO, X_WB=np.asarray(ik.X_WB), q=dict(ik.q))
    if not (ik.success and ik.collision_checked):  # a configuration not measured for penetration is no plan
        timing["total"] = time.perf_counter() - t0
        reason = ik.reason or "inverse kinematics failed"
        if ik.success:
            reason = "the configuration was not checked for penetration of the object"
        return PlanResult(status=IK_FAILED, reason=reason, timing_s=timing, **base)

    # Forces into W, torques (Pinocchio).
    from handplan.robot.torques import contact_points_in_tips, hold_torques

    t2 = time.perf_counter()
    R_WO = X_WO[:3, :3]
    f_W = f_O @ R_WO.T  # (n, 3) force of each finger on the object, in W
    n_W = np.asarray(n_O) @ R_WO.T  # (n, 3)
    X_WB = np.asarray(ik.X_WB)
    p_TC = contact_points_in_tips(hand, ik.q, X_WB, n_W, fingers=fingers)  # (n, 3) contacts in the tips
    tq = hold_torques(hand, ik.q, X_WB, f_W, p_TC, fingers=fingers, effort_limits=options.effort_limits)
    timing["torques"] = time.perf_counter() - t2
    timing["total"] = time.perf_counter() - t0
    base.update(
        forces_W=f_W,
        torques=dict(tq.torque),
        effort_limits=dict(tq.limit),
        wrist_wrench_W=None if tq.wrist_wrench_W is None else np.asarray(tq.wrist_wrench_W),
    )
    if not tq.within_limits:
        j = tq.worst_joint
        return PlanResult(
            status=TORQUE_EXCEEDED,
            reason=(
                f"joint {j!r} needs {abs(tq.actuator_torque[j]):.3g} N·m to hold the grasp but its limit is "
                f"{tq.actuator_limit[j]:.3g} N·m ({tq.usage[j]:.0%} of it)"
            ),
            timing_s=timing,
            **base,
        )
    if margins.disturbance_N > 0.0:  # the disturbance margin, with the real Jacobians and limits
        from handplan.robot.disturbance import check_disturbance

        t3 = time.perf_counter()
        push = check_disturbance(
            hand,
            ik.q,
            X_WB,
            X_WO,
            grasp,
            p_TC,
            fingers=fingers,
            force_N=margins.disturbance_N,
            mu=margins.mu_plan,
            max_normal_force=caps,
            min_normal_force=least,
            effort_limits=options.effort_limits,
        )
        timing["disturbance"] = time.perf_counter() - t3
        timing["total"] = time.perf_counter() - t0
        base["margins"] = base["margins"] | {"disturbance": push.to_dict()}
        k = push.first_failure
        if k is not None:
            why = (
                f"disturbance margin (margins.disturbance = {margins.disturbance_weights:g} m g): "
                f"{push.reason[k]}"
            )
            status = FRICTION_INFEASIBLE if push.status[k] == "friction" else TORQUE_EXCEEDED
            return PlanResult(status=status, reason=why, timing_s=timing, **base)
    return PlanResult(status=OK, timing_s=timing, **base)


def job_hand_source(job: Job) -> str | Path:
    """What a job's ``hand`` names: a registered hand's name, or the path of its spec file.

    A name in ``robots/`` is a registered hand. Anything else is a spec path; a relative one is taken
    against the job file's folder (``job.base_dir``), never the current folder. A job without a
    ``base_dir`` (built in Python) passes its ``hand`` on to :func:`~handplan.robot.hands.load_hand` as is.
    """
    from handplan.robot.hands import hand_names

    if job.hand in hand_names() or job.base_dir is None:
        return job.hand
    path = Path(job.hand).expanduser()
    return path if path.is_absolute() else job.base_dir / path


def resolve_job_hand(job: Job) -> Hand:
    """The job's hand: a registered name, or a spec path relative to the job file's folder.

    Raises:
        HandError: the hand is neither registered nor a spec file at that path (the message names both).
    """
    from handplan.robot.hands import hand_names

    source = job_hand_source(job)
    if isinstance(source, Path) and not source.is_file():
        raise HandError(
            f"hand {job.hand!r} is not a registered hand ({', '.join(hand_names())}) and there is no hand "
            f"spec file {str(source)!r}: a spec path is relative to the job file's folder {str(job.base_dir)!r}"
        )
    return load_hand(source)


def plan_job(job: Job) -> PlanResult:
    """Plan a validated :class:`~handplan.run.jobs.Job` (and simulate the plan when ``job.simulate``)."""
    hand = resolve_job_hand(job)
    result = plan(hand, job.object, job.contacts, job.mu, options=job.options, base_dir=job.base_dir)
    if job.simulate:
        from handplan.run.simulated import simulate_plan

        result = simulate_plan(result, job.simulate, hand)
    return result
