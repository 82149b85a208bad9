"""search(): a hand and an object in; the best verified grasps out, the planner choosing the contacts.

The arrows (docs/search.md)::

    sampled hand configurations (forward kinematics, once per hand)
      → the object placed among the fingertips, tips snapped to the surface  (thousands of candidates)
      → region, contact and clearance filters; the theorem and an ε estimate in batch  → ranked candidates
      → plan() on the best, in rank order (friction search, IK, torques)  → verified grasps
      → K grasps that differ in contacts or in hand configuration, ranked by their Ferrari–Canny ε

A grasp is *verified* when its plan is ``ok`` and its configuration was checked free of hand–object
penetration (``ik.collision_checked``). Nothing found is an answer: a :class:`SearchResult` with status
``no_grasp`` and a reason that names the step that removed the last candidate (reach, regions, friction,
IK, torques), never an exception. The same seed gives the same grasps.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from handplan.core.quality import epsilon_quality, force_closure
from handplan.core.regions import Region, admissible
from handplan.core.statics import DEFAULT_GRAVITY, Grasp
from handplan.errors import GraspError, HandError, HandplanError, JobError
from handplan.results import (
    FRICTION_INFEASIBLE,
    IK_FAILED,
    OK,
    SIMULATION_FAILED,
    TORQUE_EXCEEDED,
    PlanResult,
)
from handplan.robot.hands import Hand
from handplan.robot.mobility import Mobility, fitting_fingers, mobility
from handplan.robot.objects import Shape
from handplan.run.jobs import DEFAULT_MU, PlanOptions

__all__ = [
    "DEFAULT_CONFIGURATIONS",
    "DEFAULT_FINGERS",
    "DEFAULT_MU",
    "DEFAULT_TOP",
    "NO_GRASP",
    "SearchGrasp",
    "SearchResult",
    "default_fingers",
    "read_grasps",
    "search",
    "search_job",
    "simulate_grasps",
    "write_search_outputs",
]

DEFAULT_TOP = 5  # grasps returned
DEFAULT_CONFIGURATIONS = 20000  # hand configurations sampled (once per hand and process, then cached)
WORKSPACE_SEED = 0  # the configurations' seed: a hand's samples are the same for every search
CHUNK_CONFIGURATIONS = 2500  # candidates are made and ranked from this many configurations at a time
DEFAULT_ORIENTATIONS = 4  # object orientations tried per configuration
DEFAULT_IK_RESTARTS = 2  # IK restarts per candidate: a failed candidate is cheaper replaced than retried
# Collision re-solves per candidate's IK on a floating hand. Of the re-solves that succeeded in 20-grasp
# cube searches, every one was its IK's first (Dex3-1 right 3 of 116, Ability 2 of 27, Allegro 9 of 9): later
# ones only cost time (~26 ms each; 2.9 of the Dex3's 10 s). A fixed base's program restarts land elsewhere
# and their re-solves do succeed (UR5 + Allegro cube: 12 of 36 plans ik_failed with one, 4 of 29 without a
# cap, and 18 instead of 20 grasps found on seed 1): no cap there [-]
IK_RESOLVES_FLOATING = 1
PLANS_PER_GRASP = 8  # at most this many plans per requested grasp before the search gives up [-]
MIN_PLANS = 40  # ... but at least this many
DIVERSITY_CONTACT_M = 0.01  # two grasps differ when some contact moved this far [m] ...
DIVERSITY_JOINT_RAD = 0.25  # ... or some joint this far [rad]
CLOSURE_PYRAMID_EDGES = 4  # friction-pyramid edges of the force-closure test before planning (ε > 0)
CLEARANCE_TOL_M = 0.005  # a sampled configuration may penetrate this much and still go to IK, whose collision
# constraints move the links out: 0.1 mm let 3-12 of 20000 configurations through in a region and found 12 of 24
# requested grasps on the cube over 8 searches; 3 mm found 23, 8 mm 24 (in the same time) [m]
NO_GRASP = "no_grasp"
DISTURBANCE = "disturbance"  # funnel key: candidates screened out by the disturbance margin before IK
TORQUE_SCREEN = "torque_screen"  # funnel key: a floating hand's sampled configuration exceeds its joints
# A floating hand's candidate is not planned when its sampled configuration needs more than this share of
# some joint's limit to hold it or resist the pushes; IK then moves the joints only a little. Allegro
# right, 6 cm cube, 3 searches of 20: of the 26 plans torque_exceeded the sample's usage was 0.68–4.5
# (19 above 1.25), of the 60 ok 0.34–1.27 (one above 1.25) [-]
SCREEN_TORQUE_USAGE = 1.25
SEARCH_STATUSES = (OK, NO_GRASP)

# Fingers a search uses when the job names none: thumb and two opposing fingers for the Allegro hands
# (the ring finger adds reach problems more than grip); for the other hands every finger whose contacts
# the IK can meet (handplan.robot.mobility.fitting_fingers: the Ability's five one-joint fingers fix 15
# tip coordinates with 12 degrees of freedom, so it searches with thumb, index and middle).
DEFAULT_FINGERS: Mapping[str, tuple[str, ...]] = {
    "allegro_right": ("thumb", "index", "middle"),
    # the left hand as the right (with all four, 16 of 20000 configurations gave clean contact sets on the
    # 6 cm cube and 5 of 20 grasps were found; with these three, 20 of 20 in 5 s)
    "allegro_left": ("thumb", "index", "middle"),
    "ur5_allegro": ("thumb", "index", "middle"),
}


def default_fingers(hand: Hand) -> tuple[str, ...]:
    """The fingers a search uses by default.

    :data:`DEFAULT_FINGERS` for registered hands, else :func:`~handplan.robot.mobility.fitting_fingers`
    (all fingers when the IK can meet their contacts).
    """
    return DEFAULT_FINGERS.get(hand.name) or fitting_fingers(hand)


@dataclass(frozen=True)
class SearchGrasp:
    """One verified grasp of a search.

    Attributes:
        rank: 1 for the best (largest ε), then 2, 3, ...
        epsilon: the Ferrari–Canny ε of the contacts with the search's μ (handplan.core.quality) [-].
        force_closure: ε > 0.
        candidate: the candidate's number in the order the search looked at them (0 = first).
        snap_m: how far the sampled configuration's tips were from touching [m].
        result: the full :class:`~handplan.results.PlanResult` (status ok).
    """

    rank: int
    epsilon: float
    force_closure: bool
    candidate: int
    snap_m: float
    result: PlanResult

    @property
    def quality(self) -> dict[str, Any]:
        """The grasp's quality numbers (ε, force closure, the worst torque use and friction use)."""
        usage = self.result.torque_usage
        fr = self.result.friction or {}
        use = fr.get("friction_use") or []
        return {
            "epsilon": self.epsilon,
            "force_closure": self.force_closure,
            "max_torque_use": max(usage.values()) if usage else None,
            "max_friction_use": max(use) if use else None,
        }

    def to_dict(self) -> dict[str, Any]:
        """One line of grasps.jsonl: the plan result's keys plus ``search`` (rank, quality, candidate)."""
        d = self.result.to_dict()
        d["search"] = {
            "rank": self.rank,
            "quality": self.quality,
            "candidate": self.candidate,
            "snap_m": self.snap_m,
        }
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SearchGrasp:
        """Read a grasps.jsonl line back."""
        d = dict(d)
        info = d.pop("search", None)
        if not isinstance(info, Mapping) or "rank" not in info:
            raise JobError("a search grasp must carry a 'search' mapping with its rank and quality")
        q = info.get("quality") or {}
        eps = q.get("epsilon")
        return cls(
            rank=int(info["rank"]),
            epsilon=math.nan if eps is None else float(eps),
            force_closure=bool(q.get("force_closure", False)),
            candidate=int(info.get("candidate", -1)),
            snap_m=math.nan if info.get("snap_m") is None else float(info["snap_m"]),
            result=PlanResult.from_dict(d),
        )


@dataclass(frozen=True)
class SearchResult:
    """The outcome of :func:`search`.

    Attributes:
        status: ``ok`` (at least one verified grasp) or ``no_grasp``.
        reason: why fewer grasps than requested were found ("" when all were).
        hand: the hand's name; fingers the fingers used; object the object spec.
        mu: the friction coefficient the grasps were planned with; mu_assumed True when it is the default.
        top: how many grasps were asked for; seed the random seed.
        allowed, forbidden: the regions, in job-file form.
        grasps: the verified grasps, best first.
        funnel: candidate counts after each step (configurations, placements, touching, clean contacts,
            in regions, clear of the object at the sample, planned, and the plans' statuses).
        timing_s: step → wall time [s].
    """

    status: str
    reason: str = ""
    hand: str = ""
    fingers: tuple[str, ...] = ()
    object: dict[str, Any] = field(default_factory=dict)
    mu: float = math.nan
    mu_assumed: bool = False
    top: int = DEFAULT_TOP
    seed: int = 0
    allowed: tuple[dict[str, Any], ...] = ()
    forbidden: tuple[dict[str, Any], ...] = ()
    grasps: tuple[SearchGrasp, ...] = ()
    funnel: dict[str, int] = field(default_factory=dict)
    timing_s: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.status not in SEARCH_STATUSES:
            raise ValueError(f"status must be one of {', '.join(SEARCH_STATUSES)}, got {self.status!r}")

    @property
    def ok(self) -> bool:
        """True when at least one verified grasp was found."""
        return self.status == OK

    @property
    def results(self) -> list[PlanResult]:
        """The grasps' plan results, best first."""
        return [g.result for g in self.grasps]

    def to_record(self) -> dict[str, Any]:
        """The summary with every grasp in full (rank, quality and its PlanResult): a batch record's result."""
        return self.to_dict() | {"grasps": [g.to_dict() for g in self.grasps]}

    def to_dict(self) -> dict[str, Any]:
        """The search summary (search.json): everything but the grasps, which go to grasps.jsonl."""
        return {
            "status": self.status,
            "reason": self.reason,
            "hand": self.hand,
            "fingers": list(self.fingers),
            "object": self.object,
            "mu": self.mu,
            "mu_assumed": self.mu_assumed,
            "top": self.top,
            "seed": self.seed,
            "allowed": list(self.allowed),
            "forbidden": list(self.forbidden),
            "found": len(self.grasps),
            "grasps": [{"rank": g.rank, "epsilon": g.epsilon, "candidate": g.candidate} for g in self.grasps],
            "funnel": dict(self.funnel),
            "timing_s": dict(self.timing_s),
        }


def _check_int(name: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise JobError(f"{name} must be an integer ≥ {minimum}, got {value!r}")
    return int(value)


def _differs(a: PlanResult, b: PlanResult) -> bool:
    """Two grasps differ when some contact moved DIVERSITY_CONTACT_M or some joint DIVERSITY_JOINT_RAD."""
    dc = np.linalg.norm(np.asarray(a.contacts_O) - np.asarray(b.contacts_O), axis=1).max()
    dq = max(abs(a.q[j] - b.q.get(j, a.q[j])) for j in a.q) if a.q else 0.0
    return bool(dc >= DIVERSITY_CONTACT_M or dq >= DIVERSITY_JOINT_RAD)


def _no_grasp_reason(
    funnel: Mapping[str, int],
    regions: str,
    mu: float,
    top: int,
    found: int,
    budget: int,
    margins: str = "",
    disturbance: str = "",
    overconstrained: str = "",
) -> str:
    """The step that removed the last candidate, in words (``margins``: the friction margins, described).

    ``overconstrained``: when the fingers' contacts fix more coordinates than the IK has degrees of freedom
    (:func:`handplan.robot.mobility.mobility`), that in words; it is appended, whatever the step.
    """
    text = _last_step(funnel, regions, mu, top, found, budget, margins, disturbance)
    return f"{text}; {overconstrained}" if overconstrained else text


def _overconstrained(hand: Hand, reach: Mobility) -> str:
    """'' when the IK can meet the contacts counted in ``reach``, else the count and a set that fits."""
    if reach.fits:
        return ""
    fewer = fitting_fingers(hand)
    hint = f": choose fewer fingers, e.g. {', '.join(fewer)}" if mobility(hand, fewer).fits else ""
    return reach.describe() + hint


def _last_step(
    funnel: Mapping[str, int],
    regions: str,
    mu: float,
    top: int,
    found: int,
    budget: int,
    margins: str,
    disturbance: str,
) -> str:
    f = funnel
    head = f"found {found} of {top} requested grasp(s)" if found else "no grasp found"
    steps = [
        (
            "placements",
            f"no sampled hand configuration ({f['configurations']}) spreads its fingertips around "
            "an object of this size (reach)",
        ),
        (
            "touching",
            f"in none of {f['placements']} placements of the object among the fingertips do all "
            "fingertips touch its surface (reach)",
        ),
        (
            "clean_contacts",
            f"none of {f['touching']} touching placements has every contact on a face with "
            "its normal toward the fingertip and away from the centre of mass",
        ),
        (
            "in_regions",
            f"none of {f['clean_contacts']} reachable contact sets lies inside the regions ({regions})",
        ),
        (
            "clear",
            f"in none of {f['in_regions']} reachable contact sets inside the regions is the sampled "
            "hand clear of the object (reach without penetration)",
        ),
    ]
    for key, text in steps:
        if f.get(key, 0) == 0:
            return f"{head}: {text}"
    planned = f.get("planned", 0)
    parts = []
    for key, text in (
        (
            FRICTION_INFEASIBLE,
            f"friction infeasible with μ = {mu:g}" + (f" and the {margins}" if margins else ""),
        ),
        (DISTURBANCE, f"unable to resist the disturbance margin's push ({disturbance})"),
        (
            TORQUE_SCREEN,
            f"over {SCREEN_TORQUE_USAGE:g}× a joint's torque limit in the sampled configuration (torque)",
        ),
        (IK_FAILED, "inverse kinematics failed (reach, penetration)"),
        (TORQUE_EXCEEDED, "torque limits exceeded"),
        ("unverified", "not verified free of penetration"),
        ("outside_regions", "moved out of the regions by the projection onto the surface"),
        ("duplicate", "the same grasp as a better one"),
        ("invalid", "rejected by the planner's input checks"),
    ):
        if f.get(key):
            parts.append(f"{f[key]} {text}")
    clear = f.get("clear", 0)
    tried = (
        f"of {clear} clear candidate(s) ({planned} planned), " + ", ".join(parts)
        if parts
        else f"{planned} planned"
    )
    more = (
        f"; the plan budget ({budget} plans) ran out before the candidates did" if planned >= budget else ""
    )
    return f"{head}: {tried}{more}"


def search(
    hand: Hand | str,
    obj: Shape | Mapping[str, Any],
    *,
    fingers: Sequence[str] | None = None,
    mu: float | None = None,
    allowed: Sequence[Region] = (),
    forbidden: Sequence[Region] = (),
    top: int = DEFAULT_TOP,
    seed: int = 0,
    options: PlanOptions | None = None,
    base_dir: Any = None,
    configurations: int = DEFAULT_CONFIGURATIONS,
    orientations: int = DEFAULT_ORIENTATIONS,
    max_plans: int | None = None,
    closure_first: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> SearchResult:
    """Find up to ``top`` verified grasps of ``obj`` by ``hand`` with contacts inside the allowed regions.

    Args:
        hand: a :class:`~handplan.robot.hands.Hand`, a registered name or a spec path.
        obj: a :class:`~handplan.robot.objects.Shape` or its job-file dict (primitives, OBJ/STL meshes).
        fingers: the fingers that touch (default :func:`default_fingers`).
        mu: Coulomb friction coefficient (default :data:`DEFAULT_MU`, reported as assumed).
        allowed: regions (handplan.core.regions) of which every contact must lie in one, when any.
        forbidden: regions no contact may lie in.
        top: how many grasps to return, ≥ 1.
        seed: random seed of the object orientations and poses (the hand's configurations are sampled
            once, with WORKSPACE_SEED); the same seed gives the same grasps.
        options: planner options (IK restarts default to :data:`DEFAULT_IK_RESTARTS` when not given;
            ``object_position`` and ``object_yaw`` fix the object of a fixed-base hand).
        base_dir: folder a relative mesh path in ``obj`` is relative to.
        configurations: hand configurations sampled (gone through CHUNK_CONFIGURATIONS at a time, each chunk's
            candidates ranked and planned best first, until ``top`` grasps are found).
        orientations: object orientations tried per configuration.
        max_plans: at most this many plan() calls (default max(MIN_PLANS, PLANS_PER_GRASP · top)).
        closure_first: with three or more fingers, plan candidates in force closure (ε > 0) before those
            that rest on the fingers (better grasps; slower where closure is rare). False: ε-estimate order.
        progress: called as progress(found, planned) after every plan (the CLI's progress bar).

    Returns:
        A :class:`SearchResult`: ``ok`` with the grasps best first, or ``no_grasp`` with the reason.

    Raises:
        HandplanError: an unknown hand or finger, a malformed object, region or option.
    """
    from handplan.core.attitude import optimal_attitude
    from handplan.core.statics import rotation_gravity_down
    from handplan.robot.candidates import (
        generate_candidates,
        sample_clearance,
        score_candidates,
        surface_query,
    )
    from handplan.robot.disturbance import resisted_pushes
    from handplan.robot.ik import as_collision_geometry, get_hand_model
    from handplan.robot.tip_geometry import tip_points
    from handplan.robot.torques import actuator_loads_many, contact_points_in_tips
    from handplan.robot.workspace import sample_workspace
    from handplan.run.margins import resolve_margins
    from handplan.run.planner import _as_hand, _as_object, plan

    t0 = time.perf_counter()
    timing: dict[str, float] = {}
    hand = _as_hand(hand)
    shape = _as_object(obj, base_dir)
    top = _check_int("top", top, 1)
    seed = _check_int("seed", seed, 0)
    configurations = _check_int("configurations", configurations, 1)
    orientations = _check_int("orientations", orientations, 1)
    budget = (
        max(MIN_PLANS, PLANS_PER_GRASP * top) if max_plans is None else _check_int("max_plans", max_plans, 1)
    )
    mu_assumed = mu is None
    mu_ = DEFAULT_MU if mu is None else mu
    if isinstance(mu_, bool) or not isinstance(mu_, int | float) or not math.isfinite(mu_) or mu_ < 0:
        raise GraspError(f"friction coefficient mu must be a finite number ≥ 0, got {mu!r}")
    mu_ = float(mu_)
    finger_set = hand.check_fingers(default_fingers(hand) if fingers is None else list(fingers))
    if len(finger_set) < 2:
        raise HandError(f"a search needs at least 2 fingers, got {list(finger_set)}")
    order_f = tuple(f for f in hand.fingers if f in finger_set)
    if options is None:
        options = PlanOptions(ik_restarts=DEFAULT_IK_RESTARTS)
    reach = mobility(
        hand,
        order_f,
        object_position_fixed=options.object_position is not None,
        object_yaw_fixed=options.object_yaw is not None,
    )
    if options.object_yaw is not None and options.object_position is None:
        raise JobError("object_yaw needs object_position: a fixed yaw alone does not place the object")
    allowed, forbidden = tuple(allowed), tuple(forbidden)
    # The plan's margins (handplan.run.margins): candidates are ranked, tested for closure and screened for
    # friction in the same narrowed, shifted cones plan() plans in, so the plan budget goes to candidates
    # that can meet them.
    margins = resolve_margins(options, mu_, order_f, float(shape.mass) * DEFAULT_GRAVITY)
    mu_plan = margins.mu_plan
    caps = None if options.max_normal_force is None else np.full(len(order_f), options.max_normal_force)

    # Sample the hand (once per hand: a fixed seed), then candidates chunk by chunk, best first in each.
    ws = sample_workspace(hand, configurations, WORKSPACE_SEED)
    timing["workspace"] = time.perf_counter() - t0
    rng = np.random.default_rng(seed)
    p_BO = None
    if options.object_position is not None and not hand.floating:
        X_WB = np.asarray(hand.X_WB, dtype=float)
        p_BO = X_WB[:3, :3].T @ (np.asarray(options.object_position) - X_WB[:3, 3])
    surface = surface_query(shape)
    model = get_hand_model(hand, as_collision_geometry(shape) if options.collision else None)
    # the tips' collision geometry: contacts only where it touches as the tip sphere does (no penetration)
    tips_T = tip_points(model) if options.collision else None
    verified: list[tuple[int, float, PlanResult]] = []
    funnel: dict[str, int] = {}
    counts = {"clear": 0, "planned": 0}
    clearance_s = candidates_s = 0.0
    tried = 0  # candidates looked at, over all chunks (their running index is the candidate number)
    # With three or more fingers, candidates in force closure (ε > 0) are planned first; a two-finger
    # point-contact pinch is never in force closure, so there the order is the ε estimate's alone.
    if not isinstance(closure_first, bool):
        raise JobError(f"closure_first must be true or false, got {closure_first!r}")
    needs_closure = closure_first and len(order_f) >= 3
    deferred: list[tuple[int, Any, int]] = []
    com_O = np.asarray(shape.com_O)

    def _closure(cands: Any, i: int) -> bool:
        try:
            grasp = Grasp(cands.p_OC[i] - com_O, cands.n_O[i], mass=shape.mass)
        except HandplanError:
            return False
        return force_closure(grasp, mu_plan, k=CLOSURE_PYRAMID_EDGES)

    def _screen(cands: Any, i: int) -> str:
        """The margin a candidate cannot meet before IK ("" when none): its plan's first step, the push, torques.

        Friction: some attitude gives forces inside the margined cones (what plan() finds first). Push: at that
        attitude, with the hand's yaw not yet known (yaw 0 taken; the 26 directions leave no horizontal push
        more than 22.5° from one of them), forces in the same cones resist the disturbance. Torques (a floating
        hand): the hold's and the pushes' forces within SCREEN_TORQUE_USAGE of the joints' limits at the sampled
        configuration. plan() checks the push and the torques again after IK, with the real yaw and joints.
        """
        try:
            grasp = Grasp(cands.p_OC[i] - com_O, cands.n_O[i], mass=shape.mass)
        except HandplanError:
            return ""  # plan() refuses it with its own reason
        att = optimal_attitude(grasp, mu=mu_plan, max_normal_force=caps, min_normal_force=margins.least)
        if att.friction is None or not att.friction.feasible:
            return FRICTION_INFEASIBLE
        R_WO = rotation_gravity_down(np.asarray(att.gravity_dir_O), yaw=0.0)
        forces_O = [np.asarray(att.friction.forces)]  # (n, 3) each: the hold's, then each push's
        if margins.disturbance_N > 0.0:
            sols = resisted_pushes(
                grasp,
                R_WO,
                force_N=margins.disturbance_N,
                mu=mu_plan,
                max_normal_force=caps,
                min_normal_force=margins.least,
            )
            if sols is None:
                return DISTURBANCE
            forces_O += [np.asarray(sol.forces) for sol in sols]
        if hand.floating and _sampled_usage(cands, i, R_WO, np.array(forces_O)) > SCREEN_TORQUE_USAGE:
            return TORQUE_SCREEN
        return ""

    def _sampled_usage(cands: Any, i: int, R_WO: Any, F_O: Any) -> float:
        """The largest joint-torque usage of forces F_O (k, n, 3) at candidate i's sampled configuration.

        A floating hand's object pose after IK is R_WO at the origin (yaw 0), so the palm sits at
        X_WO X_BO⁻¹ and only the joints move between the sample and the IK's answer (a few mm at the tips).
        """
        X_WO = np.eye(4)
        X_WO[:3, :3] = R_WO
        X_WB = X_WO @ np.linalg.inv(cands.X_BO[i])
        q = cands.q_dict(ws, i)
        p_TC = contact_points_in_tips(hand, q, X_WB, cands.n_O[i] @ R_WO.T, fingers=order_f)
        loads = actuator_loads_many(
            hand, q, X_WB, F_O @ R_WO.T, p_TC, fingers=order_f, effort_limits=options.effort_limits
        )
        return float(loads.max_usage.max())

    def try_candidate(number: int, cands: Any, i: int) -> None:
        nonlocal clearance_s
        if any(
            np.linalg.norm(cands.p_OC[i] - np.asarray(r.contacts_O), axis=1).max() < DIVERSITY_CONTACT_M
            for _, _, r in verified
        ):  # the planner would find the same configuration for these contacts again
            counts["near_duplicate"] = counts.get("near_duplicate", 0) + 1
            return
        if options.collision:
            tc = time.perf_counter()
            clear = float(sample_clearance(model, ws, cands.take(np.array([i])))[0]) >= -CLEARANCE_TOL_M
            clearance_s += time.perf_counter() - tc
            if not clear:
                return
        counts["clear"] += 1
        why = _screen(cands, i)  # cheaper screened here than planned
        if why:
            counts[why] = counts.get(why, 0) + 1
            return
        contacts = {f: cands.p_OC[i, k].tolist() for k, f in enumerate(order_f)}
        counts["planned"] += 1
        try:
            # IK starts from the sampled configuration that nearly touches these contacts (mu None: the
            # planner's DEFAULT_MU, assumed)
            result = plan(
                hand,
                shape,
                contacts,
                mu,
                options=options,
                q_seed=cands.q_dict(ws, i),
                ik_resolves=IK_RESOLVES_FLOATING if hand.floating else None,
            )
        except HandplanError:  # a candidate the planner's own checks refuse is skipped, not fatal
            counts["invalid"] = counts.get("invalid", 0) + 1
            return
        status = result.status
        if status == OK and not result.ik.collision_checked:
            status = "unverified"
        elif status == OK and not admissible(np.asarray(result.contacts_O), allowed, forbidden).all():
            status = "outside_regions"  # the planner's projection onto the surface left a region
        elif status == OK and not all(_differs(result, r) for _, _, r in verified):
            status = "duplicate"
        counts[status] = counts.get(status, 0) + 1
        if status == OK:
            verified.append((number, float(cands.snap_m[i]), result))
        if progress is not None:
            progress(len(verified), counts["planned"])

    t2 = time.perf_counter()
    for first in range(0, len(ws), CHUNK_CONFIGURATIONS):
        if len(verified) >= top or counts["planned"] >= budget:
            break
        t1 = time.perf_counter()
        cands = generate_candidates(
            ws,
            hand,
            shape,
            order_f,
            rng=rng,
            orientations=orientations,
            p_BO_fixed=p_BO,
            allowed=allowed,
            forbidden=forbidden,
            surface=surface,
            rows=(first, first + CHUNK_CONFIGURATIONS),
            tip_points=tips_T,
        )
        scores = score_candidates(cands, np.asarray(shape.com_O), float(shape.mass), mu_plan)
        # best ε estimate first; ties by the sampled configuration's closeness to touching, then by index
        order = np.lexsort((np.arange(len(cands)), cands.snap_m, -scores.epsilon_estimate))
        for key, value in cands.funnel.to_dict().items():
            funnel[key] = funnel.get(key, 0) + value
        candidates_s += time.perf_counter() - t1
        for i in order:
            if len(verified) >= top or counts["planned"] >= budget:
                break
            tried += 1
            # (a clearly negative estimate rules closure out without the exact test)
            if needs_closure and not (scores.epsilon_estimate[i] > 0.0 and _closure(cands, int(i))):
                deferred.append((tried - 1, cands, int(i)))
                counts["deferred"] = counts.get("deferred", 0) + 1
                continue
            try_candidate(tried - 1, cands, int(i))
    for number, cands, i in deferred:  # no more force-closure candidates: those resting on the fingers
        if len(verified) >= top or counts["planned"] >= budget:
            break
        try_candidate(number, cands, i)
    timing["candidates"] = candidates_s
    timing["clearance"] = clearance_s
    timing["plans"] = time.perf_counter() - t2 - candidates_s - clearance_s
    funnel.update(counts)

    # Quality and rank.
    t3 = time.perf_counter()
    graded = []
    for cand_i, snap, result in verified:
        com = np.asarray(result.com_O)
        grasp = Grasp(np.asarray(result.contacts_O) - com, np.asarray(result.normals_O), mass=shape.mass)
        eq = epsilon_quality(grasp, mu_)
        graded.append((eq.epsilon, eq.force_closure, cand_i, snap, result))
    graded.sort(key=lambda g: (-g[0], g[2]))
    grasps = tuple(
        SearchGrasp(rank=k + 1, epsilon=e, force_closure=fc, candidate=c, snap_m=s, result=r)
        for k, (e, fc, c, s, r) in enumerate(graded)
    )
    timing["quality"] = time.perf_counter() - t3
    timing["total"] = time.perf_counter() - t0
    regions = (
        "; ".join(
            [f"allowed: {' or '.join(r.describe() for r in allowed)}"] * bool(allowed)
            + [f"forbidden: {', '.join(r.describe() for r in forbidden)}"] * bool(forbidden)
        )
        or "none given"
    )
    reason = (
        ""
        if len(grasps) >= top
        else _no_grasp_reason(
            funnel,
            regions,
            mu_,
            top,
            len(grasps),
            budget,
            margins.describe(),
            f"margins.disturbance = {margins.disturbance_weights:g} m g = {margins.disturbance_N:.3g} N",
            _overconstrained(hand, reach),
        )
    )
    return SearchResult(
        status=OK if grasps else NO_GRASP,
        reason=reason,
        hand=hand.name,
        fingers=order_f,
        object=shape.to_dict(),
        mu=mu_,
        mu_assumed=mu_assumed,
        top=top,
        seed=seed,
        allowed=tuple(r.to_dict() for r in allowed),
        forbidden=tuple(r.to_dict() for r in forbidden),
        grasps=grasps,
        funnel=funnel,
        timing_s=timing,
    )


def search_job(job: Any, progress: Callable[[int, int], None] | None = None) -> SearchResult:
    """Run a validated :class:`~handplan.run.search_jobs.SearchJob` (the function a batch calls).

    The job's ``search`` settings (top, seed, configurations, orientations, max_plans, closure_first) apply; its IK
    restarts are :data:`DEFAULT_IK_RESTARTS` unless the job sets ``ik.restarts``.
    """
    from dataclasses import replace

    from handplan.run.planner import resolve_job_hand

    options = job.options if job.ik_restarts_given else replace(job.options, ik_restarts=DEFAULT_IK_RESTARTS)
    s = dict(job.settings)
    return search(
        resolve_job_hand(job),
        job.object,
        fingers=job.fingers,
        mu=job.mu,
        allowed=job.allowed,
        forbidden=job.forbidden,
        top=s.get("top", DEFAULT_TOP),
        seed=s.get("seed", 0),
        options=options,
        base_dir=job.base_dir,
        configurations=s.get("configurations", DEFAULT_CONFIGURATIONS),
        orientations=s.get("orientations", DEFAULT_ORIENTATIONS),
        max_plans=s.get("max_plans"),
        closure_first=bool(s.get("closure_first", True)),
        progress=progress,
    )


def simulate_grasps(found: SearchResult, tests: Sequence[str], hand: Hand | None = None) -> SearchResult:
    """A search's grasps, each simulated (:func:`simulate_plan`); best first as before, none dropped.

    A grasp whose simulation fails keeps its rank with status ``simulation_failed``. The search stays
    ``ok`` while one grasp passes; when every grasp fails it is ``no_grasp`` and the reason says so.
    """
    import dataclasses

    from handplan.robot.hands import load_hand
    from handplan.run.simulated import simulate_plan

    if not tests or not found.grasps:
        return found
    h = hand if hand is not None else load_hand(found.hand)
    grasps = tuple(dataclasses.replace(g, result=simulate_plan(g.result, tests, h)) for g in found.grasps)
    failed = [g for g in grasps if g.result.status == SIMULATION_FAILED]
    if len(failed) < len(grasps):
        reason = found.reason
        if failed:
            ranks = ", ".join(f"#{g.rank}" for g in failed)
            reason = "; ".join(
                filter(None, (reason, f"{len(failed)} grasp(s) failed the simulation ({ranks})"))
            )
        return dataclasses.replace(found, grasps=grasps, reason=reason)
    return dataclasses.replace(
        found,
        status=NO_GRASP,
        grasps=grasps,
        reason=f"all {len(grasps)} grasp(s) found failed the simulation: "
        + "; ".join(f"#{g.rank} {g.result.reason.removeprefix('simulation: ')}" for g in grasps),
    )


GRASP_DIR = "grasp_{:02d}"  # the folder of the k-th grasp's result.json, scene.html and report.html


def _write_atomic(path: Any, text: str) -> None:
    from pathlib import Path

    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def write_search_outputs(result: SearchResult, out_dir: Any, *, html_pages: bool = True) -> list[Any]:
    """Write a search's files into ``out_dir`` and return their paths.

    - ``grasps.jsonl``: one verified grasp per line, best first (:meth:`SearchGrasp.to_dict`);
    - ``grasp_NN/result.json`` (and ``scene.html``, ``report.html``) for each grasp, NN its rank;
    - ``overview.html``: the table of the grasps and a scene that steps through them;
    - ``search.json``: the summary (:meth:`SearchResult.to_dict`), written last.

    Folders ``grasp_NN`` left by an earlier run with more grasps are removed, so no stale page remains.

    Raises:
        JobError: ``out_dir`` is an existing file or cannot be written.
    """
    import json
    import shutil
    from pathlib import Path

    from handplan.review.overview import write_overview
    from handplan.review.report import write_outputs

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise JobError(f"--out {str(out)!r} is a file; give a folder for grasps.jsonl and the pages")
    try:
        out.mkdir(parents=True, exist_ok=True)
        stale = out / "search.json"
        if stale.exists():
            stale.unlink()  # a run that fails half-way leaves no summary of an earlier one
        written: list[Path] = []
        _write_atomic(
            out / "grasps.jsonl",
            "".join(json.dumps(g.to_dict(), allow_nan=False) + "\n" for g in result.grasps),
        )
        written.append(out / "grasps.jsonl")
        for old in out.glob("grasp_[0-9][0-9]"):
            if old.is_dir() and int(old.name[-2:]) > len(result.grasps):
                shutil.rmtree(old)
        rows, scenes, links = [], [], []
        for g in result.grasps:
            folder = out / GRASP_DIR.format(g.rank)
            written += write_outputs(g.result, folder, html_pages=html_pages)
            r, q = g.result, g.quality
            rows.append(
                {
                    "rank": g.rank,
                    "ε": g.epsilon,
                    "force closure": "yes" if g.force_closure else "no",
                    "max torque use": q["max_torque_use"],
                    "max friction use": q["max_friction_use"],
                    "cost [N²]": r.cost,
                    "IK [ms]": r.ik.time_s * 1e3,
                    **({"simulation": _simulation_cell(r.simulation)} if r.simulation else {}),
                    "contacts (O) [mm]": "; ".join(
                        f"{f} " + ",".join(f"{1e3 * x:.0f}" for x in p)
                        for f, p in zip(r.fingers, r.contacts_O, strict=True)
                    ),
                }
            )
            if html_pages:
                scenes.append(f"{folder.name}/scene.html")
                links.append({"scene": f"{folder.name}/scene.html", "report": f"{folder.name}/report.html"})
            else:
                links.append({"result": f"{folder.name}/result.json"})
        if html_pages:
            funnel = ", ".join(f"{k} {v}" for k, v in result.funnel.items())
            mu = f"{result.mu:g}" + (" (assumed: the job gives no friction)" if result.mu_assumed else "")
            summary = [
                ("status", result.status + (f" — {result.reason}" if result.reason else "")),
                ("hand", f"{result.hand} ({', '.join(result.fingers)})"),
                ("object", json.dumps(result.object)),
                ("μ", mu),
                ("allowed", json.dumps(list(result.allowed)) if result.allowed else "anywhere"),
                ("forbidden", json.dumps(list(result.forbidden)) if result.forbidden else "nothing"),
                ("found", f"{len(result.grasps)} of {result.top} (seed {result.seed})"),
                ("candidates", funnel),
                ("time", f"{result.timing_s.get('total', 0.0):.2f} s"),
            ]
            written.append(
                write_overview(
                    out / "overview.html",
                    rows,
                    title=f"handplan search: {result.hand}",
                    summary=summary,
                    scenes=scenes,
                    links=links,
                )
            )
        _write_atomic(out / "search.json", json.dumps(result.to_dict(), indent=2, allow_nan=False) + "\n")
        written.append(out / "search.json")
    except OSError as e:
        raise JobError(f"cannot write the search's outputs into {str(out)!r}: {e}") from None
    return written


def _simulation_cell(sim: Mapping[str, Any]) -> str:
    """The overview's simulation column: pass with the tests run, or FAIL with the failed tests' drifts."""
    if sim["passed"]:
        return "pass: " + ", ".join(dict.fromkeys(t["name"] for t in sim["tests"]))
    return "FAIL: " + ", ".join(
        f"{t['name']}{' ' + t['direction'] if t['direction'] else ''} {t['drift_mm'] or 0:.3g} mm "
        f"{t['drift_deg'] or 0:.3g}°"
        for t in sim["tests"]
        if not t["passed"]
    )


def read_grasps(path: Any) -> list[SearchGrasp]:
    """Read a grasps.jsonl written by :func:`write_search_outputs`, best first."""
    import json
    from pathlib import Path

    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as e:
        raise JobError(f"cannot read grasps file {str(path)!r}: {e}") from None
    out = []
    for k, line in enumerate(lines, 1):
        if line.strip():
            try:
                out.append(SearchGrasp.from_dict(json.loads(line)))
            except json.JSONDecodeError as e:
                raise JobError(f"{path}:{k} is not valid JSON: {e}") from None
    return out


EXIT_OK, EXIT_INVALID, EXIT_NO_GRASP = 0, 2, 3  # as handplan.run.cli


def _summary_lines(result: SearchResult) -> str:
    lines = [
        f"status: {result.status}" + (f" — {result.reason}" if result.reason else ""),
        f"{len(result.grasps)} of {result.top} grasp(s), {result.hand} ({', '.join(result.fingers)}), "
        f"μ = {result.mu:g}{' (assumed)' if result.mu_assumed else ''}, "
        f"{result.timing_s.get('total', 0.0):.2f} s",
    ]
    for g in result.grasps:
        q = g.quality
        sim = g.result.simulation
        lines.append(
            f"  #{g.rank}: ε = {g.epsilon:.4g}, max torque use {q['max_torque_use']:.0%}, "
            f"cost {g.result.cost:.4g} N²" + (f", simulation {_simulation_cell(sim)}" if sim else "")
        )
    return "\n".join(lines)


def run_search_cli(args: Any) -> int:
    """Run ``handplan search``: load the job, search with a progress bar on stderr, write the outputs.

    ``args`` has ``job``, ``out``, ``top``, ``seed``, ``no_html``, ``quiet`` and ``simulate`` (see
    ``handplan.run.cli``). Returns 0 when a grasp was found (with ``--simulate``: one that passed), 3 when
    none was (the reason is printed and in search.json).
    """
    import sys
    from pathlib import Path

    from handplan.run.search_jobs import load_search_job
    from handplan.run.simulated import parse_tests

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise JobError(f"--out {str(out)!r} is a file; give a folder for grasps.jsonl and the pages")
    tests = parse_tests(getattr(args, "simulate", None))
    job = load_search_job(args.job).with_settings(top=args.top, seed=args.seed)
    top = int(job.settings.get("top", DEFAULT_TOP))
    bar = None
    if not args.quiet:
        from tqdm import tqdm

        bar = tqdm(total=top, unit="grasp", desc="handplan search", file=sys.stderr, dynamic_ncols=True)

    def progress(found: int, planned: int) -> None:
        if bar is not None:
            bar.update(found - bar.n)
            bar.set_postfix_str(f"planned {planned}", refresh=True)

    try:
        result = search_job(job, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    result = simulate_grasps(result, tests)
    written = write_search_outputs(result, out, html_pages=not args.no_html)
    if not args.quiet:
        print(_summary_lines(result))
        print(f"wrote {len(written)} files in {out}/ (grasps.jsonl, overview.html, search.json)")
    return EXIT_OK if result.ok else EXIT_NO_GRASP
