"""The simulation protocol: whether a plan holds its object in physics.

:func:`simulate` puts the plan's hand and object in a Drake plant (:mod:`handplan.simulation.plant`), the
hand PD-held at the planned q with a feed-forward of joint torques, the object free at its planned pose and
at rest, and runs the tests:

``hold``
    The planned gravity for ``duration_s`` (2 s). Feed-forward: the plan's own torques
    τ = g(q) + Σ Jᵢᵀ fᵢ. Pass: the object ends within 5 mm and 5° of its planned pose relative to the palm.
``gravity6``
    Gravity along +x, −x, +y, −y, +z, −z of the object frame O, ``duration_s`` each, at the same contacts.
    The feed-forward is re-solved per direction: the least contact forces inside the friction cones that
    hold the object against that gravity (:func:`handplan.friction.solve_contact_forces`), mapped through
    Jᵀ with the hand's own gravity torque in that direction (:func:`handplan.torques.hold_torques`). Where
    no such forces exist the plan's forces are commanded and the test says so. Pass: 10 mm and 10° in
    every direction.
``lift``
    Hands on an arm (a fixed base whose fingers share joints: panda, ur5_allegro). The palm moves
    LIFT_HEIGHT_M (10 cm) against gravity in LIFT_TIME_S (1 s) on a minimum-jerk profile, then holds for
    LIFT_HOLD_S (1 s). The arm's joint targets come from a differential IK of the palm's straight-line path
    (Newton steps on the 6-D pose error at LIFT_WAYPOINTS waypoints, interpolated in the path parameter),
    with their velocities; the feed-forward is the plan's torques plus the change of the hand's own gravity
    torque along the path (the object's acceleration, ≤ 6 % of g, is left to the finger servos). Pass:
    10 mm and 10° relative to the palm.

Drift is the COM's displacement and the object's rotation relative to the palm P, each against its value
at t = 0 (the planned pose), taken at the end of the test. Steady contact forces are the mean over the last
STEADY_WINDOW_S of the recorded samples.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from handplan._pydrake import pydrake as _drake
from handplan.errors import HandError, SimulationError
from handplan.simulation.geometry import hull_depths, quaternion_wxyz
from handplan.simulation.plant import CONTACT_MODELS, LINK_GEOMETRY, TIME_STEP_S, SimPlant, get_sim_plant
from handplan.simulation.result import SimulationResult, SimulationTest
from handplan.statics import DEFAULT_GRAVITY

if TYPE_CHECKING:  # pragma: no cover
    from handplan.hands import Hand
    from handplan.results import PlanResult

__all__ = ["TESTS", "simulate"]

Array = NDArray[np.float64]

TESTS = ("hold", "gravity6", "lift")
DEFAULT_DURATION_S = 2.0  # hold, and each gravity6 direction [s]
HOLD_TOL_MM, HOLD_TOL_DEG = 5.0, 5.0  # [mm], [deg]
GRAVITY6_TOL_MM, GRAVITY6_TOL_DEG = 10.0, 10.0  # [mm], [deg]
LIFT_TOL_MM, LIFT_TOL_DEG = 10.0, 10.0  # [mm], [deg]
LIFT_HEIGHT_M = 0.10  # [m]
LIFT_TIME_S = 1.0  # [s]
LIFT_HOLD_S = 1.0  # [s]
LIFT_WAYPOINTS = 20  # differential-IK waypoints along the lift [-]
LIFT_IK_ITERATIONS = 30  # Newton steps per waypoint, at most [-]
LIFT_IK_TOL = 1e-7  # waypoint pose error ‖[rotation [rad]; position [m]]‖ [-]
RECORD_PERIOD_S = 0.02  # sample period of the recorded time series [s]
STEADY_WINDOW_S = 0.5  # steady contact forces: the mean over the last this much of a test [s]
M_TO_MM = 1e3
MESH_HULL_TOL_M = 1e-3  # a mesh contact may lie this far inside the mesh's convex hull [m]
ANTIPARALLEL_TOL = 1e-9  # 1 + cos(angle) below which a direction counts as straight up [-]
AXES = (  # gravity6: label, direction in O
    ("+x", (1, 0, 0)),
    ("-x", (-1, 0, 0)),
    ("+y", (0, 1, 0)),
    ("-y", (0, -1, 0)),
    ("+z", (0, 0, 1)),
    ("-z", (0, 0, -1)),
)


# --------------------------------------------------------------------------------------------- checks
def _resolve_hand(result: PlanResult, hand: Hand | str | None) -> Hand:
    from pathlib import Path

    from handplan.hands import Hand, load_hand

    if isinstance(hand, Hand):
        h = hand
    else:
        try:
            h = load_hand(hand or result.hand)
        except HandError as e:
            raise SimulationError(
                f"cannot load the plan's hand {result.hand!r} to simulate it ({e}); pass hand= (a Hand or a "
                "spec path)"
            ) from None
    if result.hand_urdf and Path(result.hand_urdf).resolve() != Path(h.urdf).resolve():
        raise SimulationError(
            f"the plan was made with the URDF {result.hand_urdf}, but hand {h.name!r} is {h.urdf}; pass the "
            "plan's hand as hand="
        )
    return h


def _resolve_mu(result: PlanResult, mu: float | None) -> float:
    value = mu
    if value is None:
        value = result.mu if result.mu is not None else getattr(result, "mu_assumed", None)
    if value is None:
        raise SimulationError(
            "the plan assumed unlimited friction (mu = null), which a simulation cannot model; give a "
            "finite mu= (--mu)"
        )
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not (math.isfinite(value) and value >= 0)
    ):
        raise SimulationError(f"friction coefficient mu must be a finite number >= 0, got {value!r}")
    return float(value)


def _check_tests(tests: Sequence[str] | str, hand: Hand, fingers: Sequence[str]) -> tuple[str, ...]:
    names = (tests,) if isinstance(tests, str) else tuple(tests)
    if not names:
        raise SimulationError(f"no tests given; tests are: {', '.join(TESTS)}")
    for t in names:
        if t not in TESTS:
            raise SimulationError(f"unknown simulation test {t!r}; tests are: {', '.join(TESTS)}")
    dup = sorted({t for t in names if names.count(t) > 1})
    if dup:
        raise SimulationError(f"test(s) {', '.join(dup)} given more than once")
    if "lift" in names and not arm_joints(hand, fingers):
        raise SimulationError(
            f"the lift test needs a hand on an arm (a fixed base whose fingers share joints), but hand "
            f"{hand.name!r} is {'floating' if hand.floating else 'fixed with independent fingers'}; its tests "
            "are hold and gravity6"
        )
    return names


def arm_joints(hand: Hand, fingers: Sequence[str] | None = None) -> tuple[str, ...]:
    """The arm's joints: for a fixed base, the joints every finger's chain shares (empty otherwise)."""
    if hand.floating:
        return ()
    sel = tuple(hand.fingers if fingers is None else fingers)
    if len(sel) < 2:
        return ()
    common = set(hand.finger_joints[sel[0]])
    for f in sel[1:]:
        common &= set(hand.finger_joints[f])
    return tuple(j for j in hand.joint_names if j in common)


# --------------------------------------------------------------------------------------------- frames
def _rotation_angle_deg(R: Array) -> float:
    return math.degrees(math.acos(max(-1.0, min(1.0, (float(np.trace(R)) - 1.0) / 2.0))))


def _quat_wxyz(R: Array) -> list[float]:
    return [float(x) for x in quaternion_wxyz(R)]


def _rotation_to_down(d: Array) -> Array:
    """A rotation R with R d = −ẑ (d a unit vector)."""
    down = np.array([0.0, 0.0, -1.0])
    v = np.cross(d, down)
    c = float(d @ down)
    if 1.0 + c < ANTIPARALLEL_TOL:  # d points up: a half turn about x
        return np.diag([1.0, -1.0, -1.0])
    vx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


# --------------------------------------------------------------------------------------------- commands
class _Case:
    """Everything a test needs from the plan, in S (the simulation world) and W (the plan's world)."""

    def __init__(self, result: PlanResult, hand: Hand, sp: SimPlant, mu: float) -> None:
        self.result, self.hand, self.sp, self.mu = result, hand, sp, mu
        self.fingers = tuple(result.fingers)
        self.X_WB = np.asarray(result.base_X_W, dtype=float)
        self.X_SW = sp.X_SW(self.X_WB)
        self.X_WS = np.linalg.inv(self.X_SW)
        self.X_WO = np.asarray(result.X_WO, dtype=float)
        self.X_SO = self.X_SW @ self.X_WO
        self.com_O = np.asarray(result.com_O, dtype=float)
        self.q = dict(result.q)
        self.torques = dict(result.torques)
        self.forces_W = np.asarray(result.forces_W, dtype=float).reshape(len(self.fingers), 3)
        self.g = DEFAULT_GRAVITY

    def gravity_S(self, d_W: Array) -> Array:
        return self.X_SW[:3, :3] @ (self.g * np.asarray(d_W, dtype=float))

    def torques_for(self, d_O: Array) -> tuple[dict[str, float], Array, bool, str]:
        """Feed-forward, commanded forces f_W (n, 3), feasibility and a note for gravity along d_O (in O)."""
        from handplan.friction import solve_contact_forces
        from handplan.statics import Grasp
        from handplan.torques import contact_points_in_tips, hold_torques

        r = self.result
        p_O = np.asarray(r.contacts_O, dtype=float) - self.com_O
        n_O = np.asarray(r.normals_O, dtype=float)
        grasp = Grasp(p_O, n_O, mass=float(r.object["mass"]), gravity=self.g)
        sol = solve_contact_forces(grasp, d_O, self.mu)
        R_WO = self.X_WO[:3, :3]
        if sol.feasible:
            f_W = np.asarray(sol.forces) @ R_WO.T
            note = "feed-forward: the least forces in the friction cones against this gravity, through Jᵀ"
        else:
            f_W = self.forces_W
            note = (
                f"no forces in the friction cones resist this gravity ({sol.reason}); the plan's forces are "
                "commanded"
            )
        # hold_torques takes gravity along −z of its world: express the pose and forces in a world W'
        # rotated so that this gravity direction is −z' (joint torques do not depend on the world frame).
        d_W = R_WO @ np.asarray(d_O, dtype=float)
        R = _rotation_to_down(d_W / np.linalg.norm(d_W))
        X_W2B = np.eye(4)
        X_W2B[:3, :3] = R @ self.X_WB[:3, :3]
        X_W2B[:3, 3] = R @ self.X_WB[:3, 3]
        n_W = n_O @ R_WO.T
        p_TC = contact_points_in_tips(self.hand, self.q, self.X_WB, n_W, fingers=self.fingers)
        tq = hold_torques(
            self.hand,
            self.q,
            X_W2B,
            f_W @ R.T,
            p_TC,
            fingers=self.fingers,
            gravity=self.g,
            effort_limits=r.effort_limits,
        )
        return dict(tq.torque), f_W, bool(sol.feasible), note


class _Recorder:
    def __init__(self, case: _Case) -> None:
        self.case = case
        sp = case.sp
        X_PO = np.linalg.inv(sp.palm_pose()) @ sp.object_pose()
        self.p_PC0 = X_PO[:3, :3] @ case.com_O + X_PO[:3, 3]
        self.R_PO0 = X_PO[:3, :3]
        self.rows: dict[str, list[Any]] = {k: [] for k in ("t", "p", "quat", "mm", "deg", "f", "q")}

    def sample(self, t: float) -> None:
        c, sp = self.case, self.case.sp
        X_SO = sp.object_pose()
        X_PO = np.linalg.inv(sp.palm_pose()) @ X_SO
        p_PC = X_PO[:3, :3] @ c.com_O + X_PO[:3, 3]
        X_WO = c.X_WS @ X_SO
        self.rows["t"].append(round(t, 9))
        self.rows["p"].append(X_WO[:3, 3].tolist())
        self.rows["quat"].append(_quat_wxyz(X_WO[:3, :3]))
        self.rows["mm"].append(M_TO_MM * float(np.linalg.norm(p_PC - self.p_PC0)))
        self.rows["deg"].append(_rotation_angle_deg(self.R_PO0.T @ X_PO[:3, :3]))
        self.rows["f"].append((sp.finger_forces_S(c.fingers) @ c.X_SW[:3, :3]).tolist())
        self.rows["q"].append(sp.joint_positions())


def _run(case: _Case, duration: float, gravity_S: Array, schedule: Any, steered_s: float = 0.0) -> _Recorder:
    """Reset, then simulate ``duration`` seconds, recording every RECORD_PERIOD_S.

    ``schedule(t)`` gives the command (q_d, v_d, u_ff) held over the step that starts at t, or None to keep
    the last one. It is asked at t = 0 and, while t < ``steered_s``, at every step; after that the plant
    runs from sample to sample (a Simulator call per step costs more than the step).
    """
    sp = case.sp
    sp.reset(case.q, case.X_SO, gravity_S)
    rec = _Recorder(case)
    rec.sample(0.0)
    n_steps = int(round(duration / TIME_STEP_S))
    per_sample = max(1, int(round(RECORD_PERIOD_S / TIME_STEP_S)))
    k = 0
    while k < n_steps:
        t = k * TIME_STEP_S
        cmd = schedule(t) if (k == 0 or t < steered_s) else None
        if cmd is not None:
            sp.command(*cmd)
        step = 1 if t < steered_s else per_sample - k % per_sample
        k = min(n_steps, k + step)
        sp.advance_to(k * TIME_STEP_S)
        if k % per_sample == 0 or k == n_steps:
            rec.sample(k * TIME_STEP_S)
    return rec


def _constant(q_d: Mapping[str, float], u_ff: Mapping[str, float]) -> Any:
    """A schedule that commands (q_d, v_d = 0, u_ff) at t = 0 and keeps it."""
    return lambda t: (q_d, {}, u_ff) if t == 0.0 else None


def _test_result(
    name: str,
    direction: str,
    rec: _Recorder,
    tol: tuple[float, float],
    g_O: Array,
    duration: float,
    planned_W: Array,
    feasible: bool,
    ff: Mapping[str, float],
    clipped: Sequence[str],
    note: str,
) -> SimulationTest:
    r = rec.rows
    t = np.asarray(r["t"])
    steady = t >= t[-1] - STEADY_WINDOW_S - 1e-9
    forces = np.asarray(r["f"])  # (k, n, 3)
    mm, deg = float(r["mm"][-1]), float(r["deg"][-1])
    passed = bool(np.isfinite(mm) and mm <= tol[0] and deg <= tol[1])
    joints = list(r["q"][0])
    return SimulationTest(
        name=name,
        direction=direction,
        passed=passed,
        drift_mm=mm,
        drift_deg=deg,
        max_drift_mm=float(max(r["mm"])),
        max_drift_deg=float(max(r["deg"])),
        tol_mm=tol[0],
        tol_deg=tol[1],
        gravity_dir_O=[float(x) for x in g_O],
        duration_s=duration,
        t_s=r["t"],
        p_WO=r["p"],
        quat_WO=r["quat"],
        drift_mm_t=r["mm"],
        drift_deg_t=r["deg"],
        forces_W=r["f"],
        q_t={j: [row[j] for row in r["q"]] for j in joints},
        steady_forces_W=forces[steady].mean(axis=0).tolist(),
        planned_forces_W=np.asarray(planned_W).tolist(),
        steady_window_s=STEADY_WINDOW_S,
        forces_feasible=feasible,
        feedforward={j: float(v) for j, v in ff.items()},
        clipped=tuple(clipped),
        note=note,
    )


def _clipped(case: _Case, ff: Mapping[str, float]) -> list[str]:
    out = []
    for a in case.sp.actuators:
        u = ff.get(a.joint, 0.0) + sum(m * ff.get(f, 0.0) for f, m in a.followers)
        if abs(u) > a.effort_limit:
            out.append(a.joint)
    return out


def _hold(case: _Case, duration: float) -> SimulationTest:
    g_S = case.gravity_S(np.array([0.0, 0.0, -1.0]))
    rec = _run(case, duration, g_S, _constant(case.q, case.torques))
    return _test_result(
        "hold",
        "",
        rec,
        (HOLD_TOL_MM, HOLD_TOL_DEG),
        np.asarray(case.result.gravity_dir_O),
        duration,
        case.forces_W,
        True,
        case.torques,
        _clipped(case, case.torques),
        "feed-forward: the plan's torques g(q) + Σ Jᵀf",
    )


def _gravity6(case: _Case, duration: float) -> list[SimulationTest]:
    out = []
    R_WO = case.X_WO[:3, :3]
    for label, axis in AXES:
        d_O = np.asarray(axis, dtype=float)
        ff, f_W, feasible, note = case.torques_for(d_O)
        rec = _run(case, duration, case.gravity_S(R_WO @ d_O), _constant(case.q, ff))
        out.append(
            _test_result(
                "gravity6",
                label,
                rec,
                (GRAVITY6_TOL_MM, GRAVITY6_TOL_DEG),
                d_O,
                duration,
                f_W,
                feasible,
                ff,
                _clipped(case, ff),
                note,
            )
        )
    return out


def _lift_path(case: _Case, arm: Sequence[str]) -> tuple[Array, Array]:
    """(K+1,) path parameters and (K+1, len(arm)) arm joint positions tracing the palm's straight lift."""
    sp = case.sp
    plant, ctx = sp.plant, sp.scratch_context
    JacobianWrtVariable = _drake("multibody.tree").JacobianWrtVariable
    positions = plant.GetPositions(ctx).copy()
    for name, i in sp.joint_q.items():
        positions[i] = float(case.q.get(name, case.hand.nominal_position(name)))
    plant.SetPositions(ctx, positions)
    X0 = sp.palm_frame.CalcPoseInWorld(ctx).GetAsMatrix4()
    up_S = case.X_SW[:3, :3] @ np.array([0.0, 0.0, 1.0])
    qi = np.array([sp.joint_q[j] for j in arm])
    vi = np.array([sp.joint_v[j] for j in arm])
    lo = np.array([case.hand.joint(j).lower for j in arm])
    hi = np.array([case.hand.joint(j).upper for j in arm])
    s = np.linspace(0.0, 1.0, LIFT_WAYPOINTS + 1)
    qs = [positions[qi].copy()]
    for sk in s[1:]:
        target = X0[:3, 3] + LIFT_HEIGHT_M * sk * up_S
        for _ in range(LIFT_IK_ITERATIONS):
            X = sp.palm_frame.CalcPoseInWorld(ctx).GetAsMatrix4()
            R_err = X0[:3, :3] @ X[:3, :3].T
            w = _rotation_vector(R_err)
            e = np.concatenate([w, target - X[:3, 3]])
            if np.linalg.norm(e) < LIFT_IK_TOL:
                break
            J = plant.CalcJacobianSpatialVelocity(
                ctx,
                JacobianWrtVariable.kV,
                sp.palm_frame,
                np.zeros(3),
                plant.world_frame(),
                plant.world_frame(),
            )[:, vi]
            dq = np.linalg.lstsq(J, e, rcond=None)[0]
            positions[qi] = np.clip(positions[qi] + dq, lo, hi)
            plant.SetPositions(ctx, positions)
        else:
            raise SimulationError(
                f"the lift path is out of the arm's reach: the palm cannot rise {LIFT_HEIGHT_M * sk * 100:.1f} cm "
                f"from its planned pose within the joint limits (pose error {np.linalg.norm(e):.2e})"
            )
        qs.append(positions[qi].copy())
    return s, np.array(qs)


def _rotation_vector(R: Array) -> Array:
    angle = math.acos(max(-1.0, min(1.0, (float(np.trace(R)) - 1.0) / 2.0)))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return 0.5 * w
    return angle / (2.0 * math.sin(angle)) * w


def _min_jerk(tau: float) -> tuple[float, float]:
    """s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] and ds/dτ."""
    tau = min(max(tau, 0.0), 1.0)
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5, 30 * tau**2 - 60 * tau**3 + 30 * tau**4


def _lift(case: _Case, arm: Sequence[str]) -> SimulationTest:
    s_k, q_k = _lift_path(case, arm)
    g_S = case.gravity_S(np.array([0.0, 0.0, -1.0]))
    g0 = case.sp.gravity_torques(case.q, g_S)
    dq_ds = np.gradient(q_k, s_k, axis=0)

    def schedule(t: float) -> Any:
        s, ds = _min_jerk(t / LIFT_TIME_S)
        q_d = dict(case.q)
        v_d = {}
        for i, j in enumerate(arm):
            q_d[j] = float(np.interp(s, s_k, q_k[:, i]))
            v_d[j] = float(np.interp(s, s_k, dq_ds[:, i])) * ds / LIFT_TIME_S
        g = case.sp.gravity_torques(q_d, g_S)
        u = {j: case.torques.get(j, 0.0) + g[j] - g0[j] for j in case.torques}
        return q_d, v_d, u

    duration = LIFT_TIME_S + LIFT_HOLD_S
    rec = _run(case, duration, g_S, schedule, steered_s=LIFT_TIME_S + TIME_STEP_S)
    return _test_result(
        "lift",
        "",
        rec,
        (LIFT_TOL_MM, LIFT_TOL_DEG),
        np.asarray(case.result.gravity_dir_O),
        duration,
        case.forces_W,
        True,
        case.torques,
        _clipped(case, case.torques),
        f"the palm rises {LIFT_HEIGHT_M * 100:g} cm in {LIFT_TIME_S:g} s (minimum jerk, differential-IK joint "
        f"targets) and holds {LIFT_HOLD_S:g} s; feed-forward: the plan's torques plus the change of the hand's "
        "own gravity torque",
    )


# --------------------------------------------------------------------------------------------- entry point
def simulate(
    result: PlanResult,
    tests: Sequence[str] | str = ("hold",),
    *,
    mu: float | None = None,
    duration_s: float = DEFAULT_DURATION_S,
    contact: str = "point",
    link_geometry: str = "tips",
    hand: Hand | str | None = None,
) -> SimulationResult:
    """Simulate a plan in Drake and judge whether its grasp holds (docs/simulation.md).

    Args:
        result: an ok :class:`~handplan.results.PlanResult`.
        tests: any of ``hold``, ``gravity6``, ``lift`` (lift only for a hand on an arm).
        mu: Coulomb friction to simulate [-]; default the plan's ``mu``.
        duration_s: length of hold and of each gravity6 direction [s] (lift: LIFT_TIME_S + LIFT_HOLD_S).
        contact: ``point`` (default) or ``hydroelastic``.
        link_geometry: ``tips`` (only the fingertips touch, default) or ``links`` (the URDF's link geometry
            touches too).
        hand: the plan's hand, when ``result.hand`` is not a registered name (a spec path or a Hand).

    Returns:
        A :class:`~handplan.simulation.result.SimulationResult`; ``passed`` when every test passed.

    Raises:
        SimulationError: the plan is not ok, the friction is unlimited and no mu is given, an unknown test,
            lift for a hand without an arm, an unsupported hand or object, a bad duration.
    """
    from handplan.objects import object_from_dict
    from handplan.results import PlanResult

    if not isinstance(result, PlanResult):
        raise SimulationError(f"simulate() takes a PlanResult, got {type(result).__name__}")
    if not result.ok:
        raise SimulationError(
            f"only ok plans can be simulated; this plan is {result.status}"
            + (f": {result.reason}" if result.reason else "")
        )
    if (
        isinstance(duration_s, bool)
        or not isinstance(duration_s, int | float)
        or not (math.isfinite(duration_s) and duration_s >= TIME_STEP_S)
    ):
        raise SimulationError(f"duration_s must be a finite number >= {TIME_STEP_S} s, got {duration_s!r}")
    if contact not in CONTACT_MODELS:
        raise SimulationError(f"contact must be one of {', '.join(CONTACT_MODELS)}, got {contact!r}")
    if link_geometry not in LINK_GEOMETRY:
        raise SimulationError(
            f"link_geometry must be one of {', '.join(LINK_GEOMETRY)}, got {link_geometry!r}"
        )
    h = _resolve_hand(result, hand)
    mu_ = _resolve_mu(result, mu)
    names = _check_tests(tests, h, result.fingers)
    bad_limits = [
        j
        for j in h.joint_names
        if not (isinstance(result.effort_limits.get(j), int | float) and result.effort_limits[j] > 0)
    ]
    if bad_limits:
        raise SimulationError(
            f"the plan gives no positive effort limit for joint(s) {', '.join(bad_limits)}; the simulation "
            "clips each actuator at the limit the plan was checked against"
        )
    shape = object_from_dict(result.object)
    if shape.shape == "mesh":
        depth = hull_depths(shape, np.asarray(result.contacts_O, dtype=float))
        deep = [(f, d) for f, d in zip(result.fingers, depth, strict=True) if d > MESH_HULL_TOL_M]
        if deep:
            raise SimulationError(
                "the simulation models a mesh by its convex hull, but "
                + ", ".join(f"finger {f!r}'s contact lies {d * M_TO_MM:.1f} mm inside it" for f, d in deep)
                + f" (in a concavity; accepted: {MESH_HULL_TOL_M * M_TO_MM:g} mm); use a convex object"
            )

    sp = get_sim_plant(
        h,
        shape,
        mu_,
        result.effort_limits,
        contact=contact,
        link_geometry=link_geometry,
        fingers=result.fingers,
    )
    case = _Case(result, h, sp, mu_)
    out: list[SimulationTest] = []
    with sp.lock:
        t1 = time.perf_counter()
        for name in names:
            if name == "hold":
                out.append(_hold(case, float(duration_s)))
            elif name == "gravity6":
                out += _gravity6(case, float(duration_s))
            else:
                out.append(_lift(case, arm_joints(h, result.fingers)))
        wall = time.perf_counter() - t1
    sim_time = sum(t.duration_s for t in out)
    failed = [t for t in out if not t.passed]
    reason = "; ".join(
        f"{t.label}: the object moved {t.drift_mm:.3g} mm and {t.drift_deg:.3g}° (limits {t.tol_mm:g} mm, "
        f"{t.tol_deg:g}°)"
        for t in failed
    )
    return SimulationResult(
        passed=not failed,
        reason=reason,
        hand=h.name,
        fingers=tuple(result.fingers),
        mu=mu_,
        plan_mu=result.mu,
        contact=contact,
        link_geometry=link_geometry,
        time_step_s=TIME_STEP_S,
        tests=tuple(out),
        gains={a.joint: [a.kp, a.kd] for a in sp.actuators},
        effort_limits={a.joint: a.effort_limit for a in sp.actuators},
        palm=sp.palm,
        sim_time_s=sim_time,
        wall_time_s=wall,
    )
