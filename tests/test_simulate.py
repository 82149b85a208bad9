"""The Drake simulation of a plan (handplan.physics): real Drake, real Pinocchio, the example jobs.

Each test states physics: an object that stays put or falls, contact forces that balance the weight, torques
that Drake's own Jacobians reproduce, a coupled gripper that stays coupled, contact where the plan puts it.
"""

from __future__ import annotations

import dataclasses
import functools
import json
from pathlib import Path

import numpy as np
import pytest

import handplan
from handplan.core.statics import DEFAULT_GRAVITY
from handplan.errors import SimulationError
from handplan.physics import SimulationResult, read_simulation, simulate
from handplan.physics.plant import get_sim_plant
from handplan.physics.protocol import LIFT_HEIGHT_M
from handplan.results import PlanResult, write_result
from handplan.robot.hands import load_hand
from handplan.robot.objects import object_from_dict
from handplan.robot.torques import contact_points_in_tips, hold_torques
from handplan.run import cli
from handplan.run.jobs import load_job
from handplan.run.planner import plan_job

JOBS = Path(__file__).resolve().parent.parent / "examples" / "jobs"
EXAMPLES = {
    "allegro_right": "allegro_box",
    "panda": "panda_pinch",
    "trifinger": "trifinger_cube",
    "ur5_allegro": "ur5_allegro_box",
    "allegro_left": "allegro_left_box",
    "dex3_left": "dex3_left_ball",
    "dex3_right": "dex3_right_ball",
    "g1_dex3_right": "g1_dex3_right_ball",
    # before its compliant gains (robots/ability_left.yaml) the index lifted off: 11 m and 65°
    "ability_left": "ability_left_ball",
}
FORCE_TOL_WEIGHTS = 0.05  # steady simulated force within this many object weights of the planned one [-]
EQUILIBRIUM_TOL_WEIGHTS = 0.02  # Σ steady forces balance the weight within this many weights [-]
AMPLE_MU = 1.6  # twice the Panda pinch's μ = 0.8 (without margins its forces sat on the cone edge)
SCANT_MU = 0.2  # a quarter of it
SCANT_FRACTION = 0.1  # of the friction a plan's forces need: far below it, the object slides out


def scant_mu(result: PlanResult) -> float:
    """SCANT_MU, or a tenth of the friction the plan's forces need (their largest ‖f_t‖ / f_n) if less.

    A quarter is not always enough to drop a pinch: in another gripper posture (a Jacobian-stage answer,
    tried for fixed bases and reverted) the Panda's box, pinched 3 cm from its end, slid 27 mm and hung from
    its end edge between the pads at μ = 0.15; at a tenth it fell 3.9 m in 1 s.
    """
    need = max(result.friction["friction_use"]) * result.margins["mu_plan"]
    return min(SCANT_MU, SCANT_FRACTION * need)


@functools.cache
def planned(job: str) -> PlanResult:
    result = plan_job(load_job(JOBS / f"{job}.yaml"))
    assert result.ok, result.reason
    return result


@functools.cache
def pure_pinch() -> PlanResult:
    """The Panda pinch with gravity along the pads, friction carrying the whole weight: planned without the
    least normal force (with it the optimum leans the box on one pad, which then holds it with no friction)."""
    from handplan.run.jobs import job_from_dict

    job = load_job(JOBS / "panda_pinch.yaml")
    result = plan_job(
        job_from_dict(job.to_dict() | {"margins": {"min_normal_force": 0}}, base_dir=job.base_dir)
    )
    assert result.ok, result.reason
    return result


def weight(result: PlanResult) -> float:
    return float(result.object["mass"]) * DEFAULT_GRAVITY


def fell_mm(test) -> float:
    """How far the object's frame dropped in W over the test [mm] (positive: down)."""
    return 1e3 * (test.p_WO[0][2] - test.p_WO[-1][2])


def normals_W(result: PlanResult) -> np.ndarray:
    return np.asarray(result.normals_O) @ np.asarray(result.X_WO)[:3, :3].T


# ----------------------------------------------------------------------------------------------- hold
def test_a_held_grasp_passes_hold():
    result = planned("allegro_box")  # on index and middle, the thumb at the least normal force; μ = 0.8
    sim = simulate(result)
    hold = sim.test("hold")
    assert sim.passed and hold.passed and sim.mu == result.mu
    assert hold.drift_mm < hold.tol_mm and hold.drift_deg < hold.tol_deg
    assert abs(fell_mm(hold)) < hold.tol_mm  # the palm is held: relative drift is drift in W
    assert len(hold.t_s) == len(hold.p_WO) == len(hold.forces_W) and hold.t_s[-1] == pytest.approx(2.0)
    np.testing.assert_allclose(hold.p_WO[0], np.asarray(result.X_WO)[:3, 3], atol=1e-9)  # starts as planned


def test_friction_far_below_the_plans_need_drops_the_object():
    result = planned("panda_pinch")  # a pinch: friction carries the weight
    # the friction the plan's forces need (their largest ‖f_t‖ / f_n), and a tenth of it: a pinch that
    # hangs below its line squeezes harder than the least-force one that stood on it (core/pinch.py)
    held = simulate(result, mu=AMPLE_MU, duration_s=1.0).test("hold")
    dropped = simulate(result, mu=scant_mu(result), duration_s=1.0).test("hold")
    assert held.passed and abs(fell_mm(held)) < 1.0
    assert not dropped.passed
    assert fell_mm(dropped) > 100.0  # it fell: more than 10 cm in 1 s (free fall: 4.9 m)


def test_a_plan_whose_fingers_would_pull_fails():
    """The Panda's forces with their normal parts reversed: the pads pull (no adhesion), with the torques."""
    result = pure_pinch()
    hand = load_hand(result.hand)
    n_W = normals_W(result)
    f_push = np.asarray(result.forces_W)
    f_n = -np.einsum("ij,ij->i", f_push, n_W)  # (n,) push along −n > 0
    assert np.all(f_n > 0)
    f_pull = f_push + 2.0 * f_n[:, None] * n_W  # same tangential part, normal part pulling
    X_WB = np.asarray(result.X_WB)
    p_TC = contact_points_in_tips(hand, result.q, X_WB, n_W, fingers=result.fingers)
    tq = hold_torques(
        hand, result.q, X_WB, f_pull, p_TC, fingers=result.fingers, effort_limits=result.effort_limits
    )
    assert tq.within_limits  # an "ok" plan by the torque check
    pulling = dataclasses.replace(result, forces_W=f_pull.tolist(), torques=dict(tq.torque))
    finger = "panda_finger_joint1"
    assert np.sign(pulling.torques[finger]) == -np.sign(result.torques[finger])  # the gripper opens

    held = simulate(result, mu=AMPLE_MU, duration_s=1.0).test("hold")
    pulled = simulate(pulling, mu=AMPLE_MU, duration_s=1.0).test("hold")
    assert held.passed
    assert not pulled.passed and fell_mm(pulled) > 100.0
    assert np.allclose(pulled.steady_forces_W, 0.0)  # the pads let go: nothing touches at the end


@pytest.mark.parametrize("job, mu", [("allegro_box", None), ("pure_pinch", AMPLE_MU)])
def test_steady_contact_forces_agree_with_the_planned_forces(job, mu):
    """Within 5 % of the object's weight per finger (measured: ≤ 1.5 %), and in equilibrium with it.

    The pinch is the pure one (gravity along the pads): the default plan leans the box on one pad, where
    the two pads' share of the friction is statically indeterminate (measured: 9 % of the weight apart).
    """
    result = pure_pinch() if job == "pure_pinch" else planned(job)
    hold = simulate(result, mu=mu).test("hold")
    assert hold.passed
    steady = np.asarray(hold.steady_forces_W)  # (n, 3) [N]
    err = np.linalg.norm(steady - np.asarray(result.forces_W), axis=1)
    assert err.max() <= FORCE_TOL_WEIGHTS * weight(result), (err, weight(result))
    total = steady.sum(axis=0)  # the fingers hold the weight: Σ f = m g ẑ
    np.testing.assert_allclose(
        total, [0.0, 0.0, weight(result)], atol=EQUILIBRIUM_TOL_WEIGHTS * weight(result)
    )


def test_the_panda_gripper_stays_coupled_while_it_squeezes():
    sim = simulate(planned("panda_pinch"), mu=AMPLE_MU, duration_s=0.5)
    q = sim.test("hold").q_t
    left, right = np.asarray(q["panda_finger_joint1"]), np.asarray(q["panda_finger_joint2"])
    assert np.max(np.abs(left - right)) < 1e-5  # the mimic coupler holds q2 = q1 [m]
    assert "panda_finger_joint2" not in sim.gains  # one actuator drives both fingers


def test_a_reset_plant_reproduces_a_fresh_plants_run():
    """The plant is built once per hand and object; a reset must leave nothing of the previous test."""
    from handplan.physics import plant as sim_plant

    result = planned("panda_pinch")
    sim_plant.clear_plant_cache()  # a fresh plant on purpose
    fresh = simulate(result, duration_s=0.3).test("hold")
    simulate(result, ["gravity6"], duration_s=0.1)  # other gravity, other commands, in between
    again = simulate(result, duration_s=0.3).test("hold")
    assert again.p_WO == fresh.p_WO and again.forces_W == fresh.forces_W and again.q_t == fresh.q_t


# ------------------------------------------------------------------------------------------- geometry
@pytest.mark.parametrize("hand", sorted(EXAMPLES))
def test_contact_geometry_touches_the_object_where_the_plan_puts_it(hand):
    """At the planned configuration each finger's contact geometry touches the object at its contact."""
    result = planned(EXAMPLES[hand])
    h = load_hand(result.hand)
    sp = get_sim_plant(
        h, object_from_dict(result.object), float(result.mu), result.effort_limits, fingers=result.fingers
    )
    X_SW = sp.X_SW(np.asarray(result.X_WB))
    with sp.lock:
        sp.reset(result.q, X_SW @ np.asarray(result.X_WO), np.zeros(3))
        query = sp.scene_graph.get_query_output_port().Eval(sp.scene_graph.GetMyContextFromRoot(sp.context))
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(0.01)
        X_SO = sp.object_pose()
    p_SC = (np.asarray(result.contacts_O) @ X_SO[:3, :3].T) + X_SO[:3, 3]  # (n, 3) planned contacts in S
    for i, finger in enumerate(result.fingers):
        rows = []
        for p in pairs:
            for gid, on_object in ((p.id_A, p.p_BCb), (p.id_B, p.p_ACa)):
                if sp.finger_of_geometry.get(gid) == finger:
                    rows.append(
                        (p.distance, np.linalg.norm(X_SO[:3, :3] @ on_object + X_SO[:3, 3] - p_SC[i]))
                    )
        assert rows, f"finger {finger!r} has no contact geometry near the object"
        assert min(abs(d) for d, _ in rows) < 5e-5  # touching: within 0.05 mm
        assert min(e for _, e in rows) < 1e-3  # at the planned contact point: within 1 mm


def test_the_other_link_geometry_does_not_touch_unless_asked():
    result = planned("allegro_box")
    hand = load_hand(result.hand)
    shape = object_from_dict(result.object)
    args = (hand, shape, float(result.mu), result.effort_limits)
    tips = get_sim_plant(*args, fingers=result.fingers)
    links = get_sim_plant(*args, fingers=result.fingers, link_geometry="links")
    candidates = [len(sp.scene_graph.model_inspector().GetCollisionCandidates()) for sp in (tips, links)]
    assert len(result.fingers) < len(hand.fingers)  # the ring finger is not in the plan
    assert candidates[0] == len(result.fingers)  # only the plan's tip spheres can touch the object
    assert candidates[1] > candidates[0]


# ------------------------------------------------------------------------------------------- gravity6
def test_gravity6_reports_six_directions_with_forces_that_balance_each():
    result = planned("allegro_box")
    sim = simulate(result, ["gravity6"], duration_s=0.2)
    assert [t.label for t in sim.tests] == [f"gravity6 {a}" for a in ("+x", "-x", "+y", "-y", "+z", "-z")]
    R_WO = np.asarray(result.X_WO)[:3, :3]
    for t in sim.tests:
        assert t.duration_s == pytest.approx(0.2) and t.tol_mm == 10.0 and t.tol_deg == 10.0
        d_O = np.asarray(t.gravity_dir_O)
        assert np.sort(np.abs(d_O)).tolist() == [0.0, 0.0, 1.0]
        if t.forces_feasible:  # the commanded forces hold the object against this gravity
            total = np.asarray(t.planned_forces_W).sum(axis=0)
            np.testing.assert_allclose(total, -weight(result) * (R_WO @ d_O), atol=1e-6)
    assert sim.passed == all(t.passed for t in sim.tests)


def test_gravity6_feedforward_is_what_drake_computes_for_that_gravity():
    """τ_ff = g_d(q) + Σ Jᵢᵀ fᵢ, from Drake's gravity forces and Jacobians (the protocol uses Pinocchio)."""
    result = planned("allegro_box")
    hand = load_hand(result.hand)
    sim = simulate(result, ["gravity6"], duration_s=0.01)
    sp = get_sim_plant(
        hand, object_from_dict(result.object), float(result.mu), result.effort_limits, fingers=result.fingers
    )
    JacobianWrtVariable = pytest.importorskip("pydrake.multibody.tree").JacobianWrtVariable
    X_SW = sp.X_SW(np.asarray(result.X_WB))
    R_WO = np.asarray(result.X_WO)[:3, :3]
    n_S = normals_W(result) @ X_SW[:3, :3].T
    plant, ctx = sp.plant, sp.scratch_context
    for t in sim.tests:
        g_S = X_SW[:3, :3] @ (DEFAULT_GRAVITY * (R_WO @ np.asarray(t.gravity_dir_O)))
        tau = sp.gravity_torques(result.q, g_S)  # sets ctx to the planned q
        tau_c = np.zeros(plant.num_velocities())
        for i, finger in enumerate(result.fingers):
            # the contact point fixed to the tip link: on the tip sphere, −r·n from its centre
            frame = plant.GetFrameByName(hand.tip_frames[finger])
            R_TS = frame.CalcPoseInWorld(ctx).rotation().matrix().T
            p_TC = R_TS @ (-result.tip_radius * n_S[i])
            J = plant.CalcJacobianTranslationalVelocity(
                ctx, JacobianWrtVariable.kV, frame, p_TC, plant.world_frame(), plant.world_frame()
            )
            tau_c += J.T @ (X_SW[:3, :3] @ np.asarray(t.planned_forces_W[i]))
        for joint, u in t.feedforward.items():
            assert u == pytest.approx(tau[joint] + tau_c[sp.joint_v[joint]], abs=1e-7), (t.label, joint)


# ----------------------------------------------------------------------------------------------- lift
def test_an_arm_lifts_the_object_ten_centimetres_and_it_stays_in_the_hand():
    result = planned("ur5_allegro_box")
    lift = simulate(result, ["lift"]).test("lift")
    assert lift.passed and lift.drift_mm < lift.tol_mm and lift.drift_deg < lift.tol_deg
    assert -fell_mm(lift) == pytest.approx(1e3 * LIFT_HEIGHT_M, abs=lift.tol_mm)  # it rose with the palm
    assert lift.t_s[-1] == pytest.approx(2.0)


# ------------------------------------------------------------------------------------------ contact
def test_hydroelastic_contact_holds_the_pinch_with_ample_friction():
    sim = simulate(planned("panda_pinch"), mu=AMPLE_MU, duration_s=0.5, contact="hydroelastic")
    hold = sim.test("hold")
    assert sim.contact == "hydroelastic" and hold.passed
    steady = np.asarray(hold.steady_forces_W)
    assert np.all(np.abs(steady[:, 1]) > 0.5 * np.abs(np.asarray(planned("panda_pinch").forces_W)[:, 1]))


# --------------------------------------------------------------------------------------------- errors
def test_what_cannot_be_simulated_raises_a_simulation_error_that_says_why():
    result = planned("allegro_box")
    cases = [
        (dataclasses.replace(result, status="ik_failed", reason="no"), {}, "ik_failed"),
        (dataclasses.replace(result, mu=None), {}, "unlimited friction"),
        (result, {"tests": ["squeeze"]}, "hold, gravity6, lift"),
        (result, {"tests": ["lift"]}, "floating"),
        (planned("trifinger_cube"), {"tests": ["lift"]}, "independent fingers"),
        (result, {"tests": ["hold", "hold"]}, "more than once"),
        (result, {"mu": -1.0}, "-1.0"),
        (result, {"duration_s": 0.0}, "duration_s"),
        (result, {"contact": "soft"}, "point, hydroelastic"),
        (dataclasses.replace(result, hand_urdf="/nowhere/hand.urdf"), {}, "/nowhere/hand.urdf"),
    ]
    for r, kwargs, needle in cases:
        with pytest.raises(SimulationError, match=None) as e:
            simulate(r, **kwargs)
        assert needle in str(e.value), (needle, str(e.value))
    assert issubclass(SimulationError, handplan.HandplanError)


def test_a_contact_in_a_mesh_concavity_cannot_be_simulated():
    from handplan.physics.geometry import hull_depths

    cup = object_from_dict({"shape": "mesh", "file": str(JOBS.parent / "assets" / "cup.obj")})
    # outer wall, outer bottom, inner bottom (5 mm deep in the hull), inner wall (4 mm in: 40 − 36 mm)
    depth = hull_depths(cup, [[0.04, 0.0, 0.05], [0.0, 0.0, 0.0], [0.0, 0.0, 0.005], [0.036, 0.0, 0.05]])
    np.testing.assert_allclose(depth[:3], [0.0, 0.0, 0.005], atol=1e-9)
    assert 0.003 < depth[3] < 0.004  # the 20-gon's inner wall, at its vertex radius


# ------------------------------------------------------------------------------------- API, JSON, CLI
def test_lazy_export_and_json_round_trip(tmp_path):
    assert handplan.physics.simulate is simulate and handplan.SimulationResult is SimulationResult
    sim = simulate(planned("allegro_box"), duration_s=0.1)
    path = tmp_path / "simulation.json"
    path.write_text(sim.to_json())
    back = read_simulation(path)
    assert back == sim
    d = json.loads(path.read_text())
    assert d["schema_version"] == 1 and d["tests"][0]["name"] == "hold"
    assert set(d) >= {"passed", "mu", "tests"} and set(d["tests"][0]) >= {
        "name",
        "passed",
        "drift_mm",
        "drift_deg",
        "gravity_dir_O",
        "p_WO",
        "quat_WO",
        "forces_W",
        "steady_forces_W",
        "planned_forces_W",
    }


def test_cli_simulate_exit_codes(tmp_path, capsys):
    ok, pinch = tmp_path / "ok.json", tmp_path / "pinch.json"
    write_result(planned("allegro_box"), ok)
    write_result(planned("panda_pinch"), pinch)
    assert cli.main(["simulate", str(ok), "--out", str(tmp_path / "a"), "--duration", "0.2"]) == 0
    assert read_simulation(tmp_path / "a" / "simulation.json").passed
    assert '<section id="simulation">' in (tmp_path / "a" / "report.html").read_text()
    args = ["--mu", str(scant_mu(planned("panda_pinch"))), "--duration", "0.5", "--no-html"]
    assert cli.main(["simulate", str(pinch), "--out", str(tmp_path / "b"), *args]) == 3
    assert not read_simulation(tmp_path / "b" / "simulation.json").passed
    assert not (tmp_path / "b" / "report.html").exists()
    assert cli.main(["simulate", str(ok), "--out", str(tmp_path / "c"), "--tests", "hold,lift"]) == 2
    err = capsys.readouterr().err
    assert "lift" in err and "Traceback" not in err and not (tmp_path / "c").exists()
    write_result(PlanResult.invalid("bad job"), tmp_path / "bad.json")
    assert cli.main(["simulate", str(tmp_path / "bad.json"), "--out", str(tmp_path / "d")]) == 2
    assert "invalid" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------- examples
def test_every_registered_hand_has_an_example_here():
    from handplan.robot.hands import hand_names

    assert set(EXAMPLES) == set(hand_names())


@pytest.mark.slow
@pytest.mark.parametrize("hand", sorted(EXAMPLES))
def test_every_example_passes_hold_and_the_arm_examples_pass_lift(hand):
    """With the default planning margins (before them the Panda pinch dropped its box: both pads at friction
    use 1.00; measured with them: every example within 0.02 mm and 0.03°)."""
    result = planned(EXAMPLES[hand])
    h = load_hand(result.hand)
    tests = ["hold", "lift"] if (not h.floating and h.shared_joints(result.fingers)) else ["hold"]
    sim = simulate(result, tests)
    assert sim.passed, sim.reason
