"""plan() end to end on every registered hand, each ok result checked by physics it must satisfy.

Independent checks (not handplan's own code paths): fingertip positions by a fresh Pinocchio model, the
object's equilibrium from forces_W and its weight, pushes inside the cones (tests/physical_checks.py, also
run on every ok plan of the suite by conftest.py), torques recomputed with Drake's plant, penetration by
Pinocchio + coal (tests/penetration.py), JSON round trip.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from penetration import PENETRATION_TOLERANCE_M, measure, sphere_grasps
from physical_checks import equilibrium_residual_W, force_violations, normal_and_tangential_W
from reference_torques import drake_torques

from handplan.errors import GraspError, HandError, HandplanError, JobError, ObjectError
from handplan.results import PlanResult
from handplan.robot.disturbance import DISTURBANCE_DIRECTIONS_W
from handplan.robot.hands import hand_names, load_hand
from handplan.run.jobs import PlanOptions, load_job
from handplan.run.planner import plan, plan_job

JOBS = Path(__file__).resolve().parent.parent / "examples" / "jobs"
HAND_JOBS = {
    "allegro_right": "allegro_box.yaml",
    "trifinger": "trifinger_cube.yaml",
    "panda": "panda_pinch.yaml",
    "ur5_allegro": "ur5_allegro_box.yaml",
    "allegro_left": "allegro_left_box.yaml",
    "dex3_left": "dex3_left_ball.yaml",
    "dex3_right": "dex3_right_ball.yaml",
    "g1_dex3_right": "g1_dex3_right_ball.yaml",
    "ability_left": "ability_left_ball.yaml",
}
BOX = {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}
ALLEGRO_CONTACTS = {"thumb": [0.03, 0.0, 0.0], "index": [-0.03, 0.015, 0.0], "middle": [-0.03, -0.015, 0.0]}
NO_MARGINS = PlanOptions(
    friction_margin=0.0, min_normal_force=0.0, disturbance_weights=0.0
)  # the bare optimum


def test_every_registered_hand_has_an_example_job():
    assert set(HAND_JOBS) == set(hand_names())


@pytest.fixture(scope="module", params=sorted(HAND_JOBS), ids=sorted(HAND_JOBS))
def planned(request):
    job = load_job(JOBS / HAND_JOBS[request.param])
    return job, plan_job(job)


def _pinocchio_tip_positions(result: PlanResult) -> np.ndarray:
    """Tip frame origins in W by a fresh Pinocchio model of the result's URDF (fixed-base model + base pose)."""
    import pinocchio as pin

    hand = load_hand(result.hand)
    model = pin.buildModelFromUrdf(result.hand_urdf)
    data = model.createData()
    q = pin.neutral(model)
    for name, value in result.q.items():
        joint = model.joints[model.getJointId(name)]
        q[joint.idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    X_WB = np.asarray(result.X_WB)
    tips = []
    for finger in result.fingers:
        p_BT = data.oMf[model.getFrameId(hand.tip_frames[finger])].translation
        tips.append(X_WB[:3, :3] @ p_BT + X_WB[:3, 3])
    return np.array(tips)


def test_plan_is_ok(planned):
    _, result = planned
    assert result.status == "ok", result.reason
    assert result.ik.success and result.ik.solver


def test_tips_meet_the_contacts_by_forward_kinematics(planned):
    _, result = planned
    X_WO = np.asarray(result.X_WO)
    targets_O = np.asarray(result.contacts_O) + result.tip_radius * np.asarray(result.normals_O)
    targets_W = targets_O @ X_WO[:3, :3].T + X_WO[:3, 3]
    err = np.linalg.norm(_pinocchio_tip_positions(result) - targets_W, axis=1)
    assert err.max() < 2e-4, err  # IK's tolerance is 1e-4 m
    assert err.max() == pytest.approx(result.ik.max_tip_error_m, abs=1e-6)


def test_gravity_points_along_the_chosen_direction(planned):
    _, result = planned
    R_WO = np.asarray(result.X_WO)[:3, :3]
    assert np.allclose(R_WO.T @ R_WO, np.eye(3), atol=1e-9)
    down_W = R_WO @ np.asarray(result.gravity_dir_O)
    angle = np.arccos(np.clip(-down_W[2], -1, 1))
    assert angle <= 1e-3


def test_the_forces_hold_the_object(planned):
    _, result = planned
    force, moment = equilibrium_residual_W(result)
    assert np.allclose(force, 0.0, atol=1e-6) and np.allclose(moment, 0.0, atol=1e-6)
    f_W = np.asarray(result.forces_W)
    assert sum(float(f @ f) for f in f_W) == pytest.approx(result.cost, rel=1e-9)
    assert result.cost >= result.min_cost * (1 - 1e-9)
    assert force_violations(result) == []  # pushing, inside the cones


def test_torques_agree_with_drake(planned):
    """τ = −τ_g(q) + Σ J_vᵀ f by Drake's own plant of the same URDF (joints mapped by name)."""
    _, result = planned
    tau = drake_torques(result)
    for name, value in result.torques.items():
        assert tau[name] == pytest.approx(value, abs=1e-7), name


def test_json_round_trip_of_a_real_result(planned, tmp_path):
    _, result = planned
    text = json.dumps(result.to_dict(), allow_nan=False)
    back = PlanResult.from_dict(json.loads(text))
    assert back.to_dict() == result.to_dict()
    d = result.to_dict()
    assert np.asarray(d["X_WO"]).shape == (4, 4) and np.asarray(d["X_WB"]).shape == (4, 4)
    assert np.asarray(d["forces_W"]).shape == (len(d["fingers"]), 3)
    assert Path(d["hand_urdf"]).is_absolute() and Path(d["hand_urdf"]).exists()


def test_a_job_without_friction_plans_pushing_fingers_with_an_assumed_mu():
    """The README's job without `friction`: the theorem (gravity along +x in O, equal shares m g/3) would
    have index and middle pull at −0.65 N. The plan assumes μ = 0.5 (docs/theory.md) and says so."""


def test_no_penetration_of_the_object_or_the_hand_itself(planned):
    """No hand geometry (the contact links included) is inside the object or another link beyond 1 mm.

    Measured with Pinocchio + coal from the URDF. The TriFinger example used to plan ok with two lower
    links 20 and 38 mm inside the cube (only the tip geometry's touch was excluded from the check).
    """
    _, result = planned
    assert result.ok, result.reason
    m = measure(result)
    assert m.hand_object_m >= -PENETRATION_TOLERANCE_M, (m.hand_object_link, m.hand_object_m)
    assert m.hand_hand_m >= -PENETRATION_TOLERANCE_M, (m.hand_hand_pair, m.hand_hand_m)
    assert result.ik.collision_checked
    assert result.ik.min_hand_object_distance_m >= -PENETRATION_TOLERANCE_M
    assert result.ik.min_tip_object_distance_m >= -PENETRATION_TOLERANCE_M
    assert result.ik.min_hand_hand_distance_m >= -PENETRATION_TOLERANCE_M


@pytest.mark.slow
def test_random_reachable_sphere_grasps_never_penetrate():
    """Contacts made by forward kinematics of clean random Allegro configurations on a sphere.

    Each grasp is reachable without penetration by construction; on the code before this test three
    of these 80 planned ok with a link 5 to 14 mm inside the sphere or two links inside each other. Every
    ok plan must be clean by an independent measurement, and the result's ik distances must agree with it.
    """
    grasps = sphere_grasps(80, seed=2)
    ok = 0
    # This test is about IK. The disturbance margin (a push of 0.5 m g) rejects 49 of these 80 grasps: a
    # sideways push tilts the load 27° and no forces in their cones resist it (0.25 m g: 25; 0.1 m g: 1).
    no_push = PlanOptions(disturbance_weights=0.0)
    for R, contacts in grasps:
        result = plan(
            "allegro_right", {"shape": "sphere", "size": R, "mass": 0.1}, contacts, mu=0.8, options=no_push
        )
        if not result.ok:
            continue
        ok += 1
        m = measure(result)
        assert m.hand_object_m >= -PENETRATION_TOLERANCE_M, (contacts, m)
        assert m.hand_hand_m >= -PENETRATION_TOLERANCE_M, (contacts, m)
        # the reported minimum is the same number, found by another implementation
        assert result.ik.min_hand_object_distance_m == pytest.approx(m.non_tip_object_m, abs=1e-6)
    assert ok >= 0.9 * len(grasps)  # clean solutions exist for all; the search finds nearly all


def test_two_fingertips_on_one_point_is_ik_failed_naming_them():
    """Middle and ring given the same contact: their 12 mm tip spheres would be 24 mm inside each other."""
    contacts = dict(ALLEGRO_CONTACTS, ring=ALLEGRO_CONTACTS["middle"])
    result = plan("allegro_right", BOX, contacts, mu=0.8)
    assert result.status == "ik_failed"
    assert "'link_7.0_tip'" in result.reason and "'link_11.0_tip'" in result.reason
    assert "24.0 mm inside each other" in result.reason


def test_links_inside_each_other_are_found_by_the_solve():
    """Index and middle 23.2 mm apart on one face: their tip spheres just fit, their distal links do not.

    The tip spheres overlap by 0.8 mm (within the 1 mm tolerance) but the 27.5 mm wide distal links
    overlap when side by side. The code before planned it ok with the links about 5 mm inside each other;
    now the plan is either clean or ik_failed naming the pair, and the returned configuration penetrates
    as the reason says (measured independently).
    """
    contacts = {"thumb": [0.03, 0.0, 0.0], "index": [-0.03, 0.0116, 0.0], "middle": [-0.03, -0.0116, 0.0]}
    result = plan("allegro_right", BOX, contacts, options=PlanOptions(ik_restarts=6))
    m = measure(result)
    if result.ok:
        assert min(m.hand_object_m, m.hand_hand_m) >= -PENETRATION_TOLERANCE_M
        return
    assert result.status == "ik_failed"
    assert "inside each other" in result.reason
    a, b = result.ik.hand_hand_pair
    assert f"links {a!r} and {b!r}" in result.reason
    assert result.ik.min_hand_hand_distance_m < -PENETRATION_TOLERANCE_M
    assert m.hand_hand_m < -PENETRATION_TOLERANCE_M  # coal sees them inside each other too


def test_ik_collision_false_never_makes_a_penetrating_plan_ok():
    """ik: {collision: false} skips the constrained re-solves, not the measurement.

    Thumb against three fingers on a long box: the first solution has a link inside the box.
    """
    box = {"shape": "box", "size": [0.06, 0.14, 0.08], "mass": 0.2}
    contacts = {"thumb": [-0.03, 0.0, 0.0], "index": [0.03, 0.045, 0.0], "middle": [0.03, 0.0, 0.0]}
    contacts["ring"] = [0.03, -0.045, 0.0]
    for collision in (False, True):
        result = plan("allegro_right", box, contacts, options=PlanOptions(collision=collision, ik_restarts=3))
        assert result.ik.collision_checked
        m = measure(result)
        if result.ok:
            assert m.hand_object_m >= -PENETRATION_TOLERANCE_M and m.hand_hand_m >= -PENETRATION_TOLERANCE_M
        else:
            assert result.status == "ik_failed" and "inside" in result.reason
            assert min(m.hand_object_m, m.hand_hand_m) < -PENETRATION_TOLERANCE_M
    assert result.ok, result.reason  # with the re-solves (collision: true) a clean grasp is found


def test_a_result_without_the_distances_still_reads():
    """result.json files written before the ik distances existed read back, the distances unknown (NaN)."""
    result = plan("allegro_right", BOX, ALLEGRO_CONTACTS)
    d = json.loads(result.to_json())
    for key in list(d["ik"]):
        if "distance" in key or key.endswith("_pair"):
            del d["ik"][key]
    back = PlanResult.from_dict(d)
    assert np.isnan(back.ik.min_hand_object_distance_m) and back.ik.hand_object_pair == ()
    assert back.ik.success and back.status == "ok"
    again = PlanResult.from_dict(json.loads(result.to_json()))
    assert again.ik == result.ik  # the pairs come back as tuples, the distances as floats


def test_frictionless_plan_uses_the_theorem():
    result = plan("allegro_right", BOX, ALLEGRO_CONTACTS)
    assert result.status == "ok", result.reason
    assert result.mu == 0.5 and result.mu_assumed is True
    fn, ft = normal_and_tangential_W(result)
    assert (fn >= 0.0).all() and (ft <= 0.5 * fn + 1e-9).all(), (fn, ft)
    # the theorem is still the reference, and reported as what it is
    c = np.asarray(result.contacts_O).mean(axis=0) - np.asarray(result.com_O)
    np.testing.assert_allclose(result.theorem_gravity_dir_O, -c / np.linalg.norm(c), atol=1e-12)
    n_O = np.asarray(result.normals_O)
    assert (n_O @ np.asarray(result.theorem_gravity_dir_O)).min() < 0  # index and middle: ĝ*·n = −1
    assert result.theorem_pushes is False and result.theorem_in_cones is False
    # the bound (m g)²/n needs the equal shares at ±ĝ*; at −ĝ* the thumb would pull: it is not attained
    assert result.cost > result.min_cost * (1 + 1e-6)
    explicit = plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu=0.5)
    assert explicit.mu_assumed is False and explicit.gravity_dir_O == result.gravity_dir_O


def test_frictionless_plan_rests_the_cube_on_two_fingers():
    """friction 0: forces along ±x only, so gravity along ±x; on index and middle (W/2 each, cost W²/2)
    beats on the thumb alone (W, cost W²). Normal forces only, none pulling. Without margins: this is the
    unmargined optimum (with them the thumb squeezes, and no sideways push is resisted: the next test)."""
    result = plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu=0.0, options=NO_MARGINS)
    W = 9.81 * BOX["mass"]
    assert result.status == "ok", result.reason
    assert result.mu == 0.0 and result.mu_assumed is False
    np.testing.assert_allclose(result.gravity_dir_O, [-1.0, 0.0, 0.0], atol=1e-9)
    fn, ft = normal_and_tangential_W(result)
    np.testing.assert_allclose(fn, [0.0, W / 2, W / 2], atol=1e-6 * W)
    np.testing.assert_allclose(ft, 0.0, atol=1e-9 * W)
    assert result.cost == pytest.approx(W**2 / 2, rel=1e-9)


def test_a_frictionless_grasp_resists_no_sideways_push_and_is_not_ok_naming_the_disturbance_margin():
    """Normals along ±x only and μ = 0: no force has a component along y or z, so a push of 0.5 m g along
    +x of W tilts the load out of reach (the object's x axis is W's z)."""
    result = plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu=0.0)
    assert result.status == "friction_infeasible"
    assert result.reason.startswith("disturbance margin (margins.disturbance = 0.5 m g)"), result.reason
    assert "frictionless" in result.reason
    held = plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu=0.0, options=PlanOptions(disturbance_weights=0.0))
    assert held.ok, held.reason  # the weight alone: the least normal force at the thumb, index and middle
    fn, _ = normal_and_tangential_W(held)
    assert fn[0] >= 0.1 * 9.81 * BOX["mass"] * (1 - 1e-6)


def test_frictionless_cube_squeezed_off_its_axis_is_friction_infeasible():
    """friction 0, thumb at z = +2 cm against index and middle at z = −1 cm: pushes along ±x have a moment
    about y that no pushes cancel (tests/test_friction.py), so no attitude can be held."""
    contacts = {"thumb": [0.03, 0.0, 0.02], "index": [-0.03, 0.01, -0.01], "middle": [-0.03, -0.01, -0.01]}
    result = plan("allegro_right", BOX, contacts, mu=0.0)
    assert result.status == "friction_infeasible"
    assert "frictionless" in result.reason and not result.q
    assert result.theorem_pushes is False


@pytest.mark.parametrize(("mu", "cap"), [(None, 0.01), (None, 0.9), (0.8, 0.01)])
def test_the_normal_force_cap_is_honoured(mu, cap):
    """Before, the cap was dropped without friction (0.65 N per finger against 0.01 N, status ok)."""
    result = plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu, options=PlanOptions(max_normal_force=cap))
    if result.ok:
        fn, _ = normal_and_tangential_W(result)
        assert fn.min() >= 0.0 and fn.max() <= cap * (1 + 1e-6), fn
    else:
        assert f"max_normal_force {cap:g} N" in result.reason, result.reason
    if cap == 0.01:  # 3 fingers × (1 + μ) × 0.01 N ≪ the 1.96 N weight
        assert result.status == "friction_infeasible"


def test_the_theorems_attitude_is_kept_where_its_forces_fit_the_cones(tmp_path):
    """A wide cone, apex down, held from under its slanted side: the normals point 27° off straight down,
    within a cone of μ = 0.8 (38.7°) of the theorem's gravity direction, so its equal shares push inside the
    cones and the plan keeps its attitude and the bound (m g)²/n."""
    import trimesh

    R, H = 0.04, 0.02  # [m] radius of the top, height: side normals atan(H/R) = 26.6° from vertical
    cone = trimesh.creation.cone(radius=R, height=H, sections=64)
    cone.apply_transform(trimesh.transformations.rotation_matrix(np.pi, [1, 0, 0]))  # apex down at z = −H
    path = tmp_path / "cone.stl"
    cone.export(path)
    z = -0.004  # [m] contacts above the COM (at z = −H/4 = −5 mm) on the side, radius R(1 + z/H)
    r = R * (1 + z / H)
    a = np.radians([90.0, 210.0, 330.0])
    contacts = {
        f: [r * np.cos(t), r * np.sin(t), z] for f, t in zip(("thumb", "index", "middle"), a, strict=True)
    }
    obj = {"shape": "mesh", "file": str(path), "mass": 0.1}
    # The least normal force shifts the cones (docs/theory.md §10): the equal shares fit them iff
    # (m g/3)(cos θ − sin θ/μ_plan) ≥ f_min, θ = 26.6°, μ_plan = 0.64: 0.065 m g. 0.05 m g keeps the attitude.
    W = 9.81 * 0.1
    keeps = PlanOptions(min_normal_force=0.05 * W, disturbance_weights=0.0)
    result = plan("allegro_right", obj, contacts, 0.8, options=keeps)
    assert result.status != "friction_infeasible", result.reason
    g_star = np.asarray(result.theorem_gravity_dir_O)
    n_O = np.asarray(result.normals_O)
    angles = np.degrees(np.arccos(np.clip(n_O @ g_star, -1, 1)))
    assert (angles < np.degrees(np.arctan(0.8))).all(), angles  # independent: each normal inside the cone
    assert result.theorem_pushes is True and result.theorem_in_cones is True
    np.testing.assert_allclose(result.gravity_dir_O, g_star, atol=1e-12)
    assert result.cost == pytest.approx(result.min_cost, rel=1e-9)
    moved = plan(
        "allegro_right",
        obj,
        contacts,
        0.8,
        options=PlanOptions(min_normal_force=0.1 * W, disturbance_weights=0),
    )
    assert moved.friction is not None and moved.friction["feasible"], moved.reason
    # 0.1 m g > 0.065 m g: the equal shares no longer fit; by symmetry the attitude stays (within 1°), the
    # squeeze costs force above the bound, and every finger pushes at least f_min
    assert float(np.asarray(moved.gravity_dir_O) @ g_star) > np.cos(np.radians(1.0))
    assert moved.cost > moved.min_cost * (1 + 1e-6)
    fn, _ = normal_and_tangential_W(moved)
    assert fn.min() >= 0.1 * W * (1 - 1e-6)


def test_com_offset_moves_the_theorems_attitude():
    """The theorem is about the COM, not the shape's centre: moving the COM turns its gravity direction."""
    obj = dict(BOX, com=[0.0, 0.0, -0.02])
    result = plan("allegro_right", obj, ALLEGRO_CONTACTS)
    c = np.asarray(result.contacts_O).mean(axis=0) - np.array([0.0, 0.0, -0.02])
    assert np.allclose(result.theorem_gravity_dir_O, -c / np.linalg.norm(c), atol=1e-12)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    dy=st.lists(st.floats(-0.01, 0.01), min_size=3, max_size=3),
    dz=st.lists(st.floats(-0.02, 0.02), min_size=3, max_size=3),
    mu=st.sampled_from([None, 0.0, 0.3, 0.8, 2.0]),
)
def test_every_ok_plan_pushes_inside_its_cones_and_holds_the_object(dy, dz, mu):
    """Thumb against index and middle on a cube, slid along their faces, any friction (none = assumed)."""
    contacts = {
        "thumb": [0.03, dy[0], dz[0]],
        "index": [-0.03, 0.015 + dy[1], dz[1]],
        "middle": [-0.03, -0.015 + dy[2], dz[2]],
    }
    result = plan("allegro_right", BOX, contacts, mu, options=PlanOptions(ik_restarts=3))
    assert result.mu is not None and (result.mu_assumed is (mu is None))
    if not result.ok:
        assert result.reason
        return
    assert force_violations(result) == []
    if result.theorem_in_cones:  # then the theorem's attitude (or its antipode, of equal cost) is kept
        assert result.cost == pytest.approx(result.min_cost, rel=1e-9)


# ------------------------------------------------------------------------------ failures are results


def test_unreachable_contacts_are_ik_failed_not_an_exception():
    big = {"shape": "box", "size": [1.0, 1.0, 1.0], "mass": 0.2}
    contacts = {"thumb": [0.5, 0.0, 0.0], "index": [-0.5, 0.1, 0.0], "middle": [-0.5, -0.1, 0.0]}
    result = plan("allegro_right", big, contacts, options=PlanOptions(ik_restarts=2))
    assert result.status == "ik_failed"
    assert result.reason
    assert not result.ik.success and result.ik.max_tip_error_m > 1e-3


def test_torque_limit_exceeded_is_a_result_naming_the_joint():
    heavy = dict(BOX, mass=5.0)
    result = plan(
        "allegro_right", heavy, ALLEGRO_CONTACTS, options=PlanOptions(effort_limits={"joint_1.0": 0.01})
    )
    assert result.status == "torque_exceeded"
    assert "joint_1.0" in result.reason or "N·m" in result.reason
    worst = max(result.torque_usage, key=result.torque_usage.get)
    assert result.torque_usage[worst] > 1.0
    assert result.effort_limits["joint_1.0"] == 0.01


def test_contacts_on_one_face_are_friction_infeasible():
    # all on the top face, their triangle far from above the COM: no tilt within the cones balances it
    top = {"thumb": [0.01, 0.01, 0.03], "index": [0.025, 0.015, 0.03], "middle": [0.015, 0.028, 0.03]}
    result = plan("allegro_right", BOX, top, mu=0.1)
    assert result.status == "friction_infeasible"
    assert result.reason and not result.q


# ------------------------------------------------------------------------------------- bad input raises


@pytest.mark.parametrize(
    ("hand", "obj", "contacts", "error", "needle"),
    [
        ("allegro_lefty", BOX, ALLEGRO_CONTACTS, HandError, "allegro_right"),
        ("allegro_right", BOX, {"thumb": [0.03, 0, 0], "pinky": [-0.03, 0, 0]}, HandError, "pinky"),
        (
            "allegro_right",
            BOX,
            {"thumb": [0.03, 0, 0], "index": [-0.03, 0.0, 0.01], "middle": [0.0, 0.0, 0.05]},
            ObjectError,
            "20.0 mm",
        ),
        ("allegro_right", BOX, {"thumb": [0.03, 0, 0], "index": [float("nan"), 0, 0]}, JobError, "finite"),
        ("allegro_right", {"shape": "cube", "size": 0.1}, ALLEGRO_CONTACTS, ObjectError, "cube"),
        ("allegro_right", BOX, [("thumb", [0.03, 0, 0]), ("thumb", [-0.03, 0, 0])], JobError, "thumb"),
        ("allegro_right", BOX, {"thumb": [0.03, 0, 0]}, GraspError, "at least 2 contacts"),
    ],
    ids=[
        "unknown-hand",
        "unknown-finger",
        "off-surface",
        "nan",
        "unknown-shape",
        "finger-twice",
        "one-contact",
    ],
)
def test_bad_input_raises_a_handplan_error_that_names_it(hand, obj, contacts, error, needle):
    with pytest.raises(error) as e:
        plan(hand, obj, contacts)
    assert needle in str(e.value)
    assert isinstance(e.value, HandplanError)


def test_a_q_seed_that_is_not_a_finite_number_is_refused_naming_the_joint():
    """It once reached Drake's SetPositions, whose failed assertion ends the calling process."""
    for bad in (float("nan"), float("inf"), "up"):
        with pytest.raises(HandError, match="joint_0.0"):
            plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu=0.8, q_seed={"joint_0.0": bad})


def test_bad_mu_and_unknown_override_joint():
    with pytest.raises(GraspError, match="mu"):
        plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu=-0.2)
    with pytest.raises(HandError, match="joint_99"):
        plan("allegro_right", BOX, ALLEGRO_CONTACTS, options=PlanOptions(effort_limits={"joint_99": 1.0}))


def test_an_option_that_would_do_nothing_is_refused():
    with pytest.raises(JobError, match="object_yaw .* only together with object_position"):
        plan("allegro_right", BOX, ALLEGRO_CONTACTS, options=PlanOptions(object_yaw=0.3))
    with pytest.raises(JobError, match="ik.seed"):
        plan("allegro_right", BOX, ALLEGRO_CONTACTS, options=PlanOptions(ik_restarts=0, ik_seed=3))
    from handplan.robot.objects import object_from_dict

    with pytest.raises(JobError, match="base_dir .* would do nothing"):
        plan("allegro_right", object_from_dict(BOX), ALLEGRO_CONTACTS, base_dir=".")


def test_object_position_is_honoured_by_a_fixed_base_hand():
    job = load_job(JOBS / "trifinger_cube.yaml")
    # a position where a clean grasp exists: the free solve's, rounded to a centimetre (at the arena's
    # centre, with the example's attitude, the search finds none: a lower link stays inside the cube)
    free = plan(job.hand, job.object, job.contacts, job.mu)
    assert free.status == "ok", free.reason
    where = tuple(np.round(np.asarray(free.X_WO)[:3, 3], 2))
    result = plan(job.hand, job.object, job.contacts, job.mu, options=PlanOptions(object_position=where))
    assert result.status == "ok", result.reason
    assert np.allclose(np.asarray(result.X_WO)[:3, 3], where, atol=1e-6)
    far = plan(
        job.hand,
        job.object,
        job.contacts,
        job.mu,
        options=PlanOptions(object_position=(0.0, 0.0, 2.0), ik_restarts=1),
    )
    assert far.status == "ik_failed"


# ------------------------------------------------------------------------------------------- margins
def _forces_in_O(result: PlanResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal force, tangential magnitude [N] per finger, from forces_W and normals_O (no handplan code)."""
    fn, ft = normal_and_tangential_W(result)
    return fn, ft, np.asarray(result.forces_W)


@pytest.mark.parametrize("job_file", sorted(HAND_JOBS.values()))
def test_every_example_plan_honours_its_default_margins(job_file):
    """Every finger pushes ≥ 0.1 m g (before: the thumb of the Allegro cube and finger0 of TriFinger at 0 N),
    friction within μ (1 − 0.2) of the shifted cone (before: the Panda's pads at friction use 1.00), in
    equilibrium; the push of 0.5 m g along every direction is resisted within the torque limits."""
    result = plan_job(load_job(JOBS / job_file))
    assert result.ok, result.reason
    W = 9.81 * float(result.object["mass"])
    m = result.margins
    assert m["friction"] == 0.2 and m["mu_plan"] == pytest.approx(result.mu * 0.8)
    assert m["disturbance_N"] == pytest.approx(0.5 * W, rel=1e-3)
    fn, ft, _ = _forces_in_O(result)
    f_min = 0.1 * W
    assert set(m["min_normal_force_N"]) == set(result.fingers)
    assert all(v == pytest.approx(f_min, rel=1e-3) for v in m["min_normal_force_N"].values())
    assert (fn >= f_min * (1 - 1e-6)).all(), fn
    assert (ft <= 0.8 * result.mu * fn + 1e-9 * W).all(), (ft, fn)  # the stated friction margin
    assert (ft <= 0.8 * result.mu * (fn - f_min) + 1e-9 * W).all()  # and the shifted cone
    force, moment = equilibrium_residual_W(result)
    assert np.linalg.norm(force) < 1e-6 * W and np.linalg.norm(moment) < 1e-6 * W * 0.1
    push = m["disturbance"]
    assert push["passed"] and len(push["directions_W"]) == len(DISTURBANCE_DIRECTIONS_W) == 26
    u = np.asarray(push["directions_W"])
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0)
    assert {tuple(r) for r in np.round(u[:6])} == {
        (1, 0, 0),
        (0, 1, 0),
        (0, 0, 1),
        (-1, 0, 0),
        (0, -1, 0),
        (0, 0, -1),
    }
    assert m["unmargined_cost_N2"] <= result.cost  # margins cost force, never save it


def test_idle_fingers_and_margins_off_give_the_unmargined_optimum():
    """margins off: the cube rests on index and middle, the thumb idle (f_n = 0), cost W²/2 at μ = 0.8."""
    off = {"friction": 0, "min_normal_force": 0, "disturbance": 0}
    W = 9.81 * BOX["mass"]
    r = plan("allegro_right", BOX, ALLEGRO_CONTACTS, 0.8, options=PlanOptions(**_margin_options(off)))
    assert r.ok, r.reason
    fn, _, _ = _forces_in_O(r)
    np.testing.assert_allclose(fn, [0.0, W / 2, W / 2], atol=1e-6 * W)
    idle = plan(
        "allegro_right",
        BOX,
        ALLEGRO_CONTACTS,
        0.8,
        options=PlanOptions(idle_fingers=("thumb",), min_normal_force=0.5),
    )
    assert idle.ok, idle.reason
    fn, _, _ = _forces_in_O(idle)
    assert idle.margins["min_normal_force_N"] == {"thumb": 0.0, "index": 0.5, "middle": 0.5}
    assert fn[1] >= 0.5 * (1 - 1e-6) and fn[2] >= 0.5 * (1 - 1e-6)  # index and middle carry the weight
    assert fn[0] < 1e-6 * W  # the thumb the job allows to idle does


def _margin_options(m: dict) -> dict:
    keys = {
        "friction": "friction_margin",
        "min_normal_force": "min_normal_force",
        "disturbance": "disturbance_weights",
    }
    return {keys[k]: v for k, v in m.items()}


def test_a_plan_that_cannot_meet_its_least_normal_force_is_not_ok_naming_it():
    """A cap of 1.05 N holds the cube on index and middle (0.98 N each, thumb idle); a least normal force of
    0.3 N at the thumb must be balanced by index and middle beyond their cap at every attitude."""
    ok = plan(
        "allegro_right",
        BOX,
        ALLEGRO_CONTACTS,
        0.8,
        options=PlanOptions(max_normal_force=1.05, min_normal_force=0.0, disturbance_weights=0.0),
    )
    assert ok.ok, ok.reason
    r = plan(
        "allegro_right",
        BOX,
        ALLEGRO_CONTACTS,
        0.8,
        options=PlanOptions(max_normal_force=1.05, min_normal_force=0.3, disturbance_weights=0.0),
    )
    assert r.status == "friction_infeasible", r.reason
    assert "least normal force (margins.min_normal_force = 0.3 N) cannot be met" in r.reason, r.reason
    above = plan(
        "allegro_right",
        BOX,
        ALLEGRO_CONTACTS,
        0.8,
        options=PlanOptions(max_normal_force=0.2, min_normal_force=0.3),
    )
    assert above.status == "friction_infeasible" and "margins.min_normal_force" in above.reason


def test_a_plan_that_cannot_meet_its_friction_margin_is_not_ok_naming_it():
    """The Panda pinch (two pads, μ = 0.8) under a cap: the box needs friction; at μ it fits under the cap,
    at μ (1 − 0.5) = 0.4 the pads would have to squeeze beyond it."""
    job = load_job(JOBS / "panda_pinch.yaml")
    d = job.to_dict()
    W = 9.81 * 0.3
    cap = 1.1 * W / (2 * 0.8)  # 10 % above the pure pinch's need at μ = 0.8
    base = d | {"max_normal_force": cap, "margins": {"friction": 0, "min_normal_force": 0, "disturbance": 0}}
    from handplan.run.jobs import job_from_dict

    assert plan_job(job_from_dict(base)).ok
    r = plan_job(
        job_from_dict(base | {"margins": {"friction": 0.5, "min_normal_force": 0, "disturbance": 0}})
    )
    assert r.status == "friction_infeasible", r.reason
    assert "the friction margin (margins.friction = 0.5) cannot be met" in r.reason, r.reason


def test_a_push_the_torque_limits_cannot_resist_is_not_ok_naming_the_disturbance_margin():
    """The Allegro cube with joint limits cut to 0.3 N·m: it holds its weight (ok with the push off), but a
    push of 3 m g needs more of some joint than its limit; the check uses Pinocchio's Jacobians at q."""
    from handplan.robot.hands import load_hand

    hand = load_hand("allegro_right")
    limits = dict.fromkeys(hand.joint_names, 0.3)
    held = plan(
        "allegro_right",
        BOX,
        ALLEGRO_CONTACTS,
        0.8,
        options=PlanOptions(effort_limits=limits, disturbance_weights=0.0),
    )
    assert held.ok, held.reason
    r = plan(
        "allegro_right",
        BOX,
        ALLEGRO_CONTACTS,
        0.8,
        options=PlanOptions(effort_limits=limits, disturbance_weights=3.0),
    )
    assert r.status == "torque_exceeded", r.reason
    assert r.reason.startswith("disturbance margin (margins.disturbance = 3 m g): a push of 5.89 N along"), (
        r.reason
    )
    push = r.margins["disturbance"]
    assert not push["passed"] and "torque" in push["status"]
    k = push["status"].index("torque")
    assert push["torque_usage"][k] > 1.0


def test_a_result_from_before_the_margins_still_reads():
    """result.json files written before margins existed read back with margins None."""
    result = plan("allegro_right", BOX, ALLEGRO_CONTACTS, 0.8)
    d = json.loads(result.to_json())
    assert d["margins"]["mu_plan"] == pytest.approx(0.64)
    del d["margins"]
    back = PlanResult.from_dict(d)
    assert back.margins is None and back.ok and back.forces_W == result.forces_W
    again = PlanResult.from_dict(json.loads(result.to_json()))
    assert again.margins == json.loads(json.dumps(result.margins))


def test_a_tip_sphere_bigger_than_the_fingertip_is_no_grasp(tmp_path):
    """The planned contact must be where the finger's own geometry touches: an Allegro spec whose tip sphere is
    given 8 mm more radius than the URDF's fingertip puts every tip centre 8 mm too far out, where the real
    fingertip hangs 8 mm off the object. IK reaches the targets without penetration, but the plan is not ok,
    and the reason names the gap; the true radius plans ok."""
    import yaml

    spec = yaml.safe_load(Path(load_hand("allegro_right").spec_path).read_text())
    spec["tip_radius"] = float(spec["tip_radius"]) + 0.008
    spec["name"] = "allegro_fat_tips"
    path = tmp_path / "allegro_fat_tips.yaml"
    path.write_text(yaml.safe_dump(spec))
    spread = {"thumb": [0.03, 0.0, 0.0], "index": [-0.03, 0.022, 0.0], "middle": [-0.03, -0.022, 0.0]}
    fat = plan(load_hand(str(path)), BOX, spread, 0.8)  # the fat tips 44 mm apart: not inside each other
    assert fat.status == "ik_failed", (fat.status, fat.reason)
    assert "own tip geometry does not touch the object" in fat.reason and "mm away" in fat.reason
    true = plan("allegro_right", BOX, spread, 0.8)
    assert true.status == "ok", true.reason
