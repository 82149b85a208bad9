"""plan() end to end on every registered hand, each ok result checked by physics it must satisfy.

Independent checks (not handplan's own code paths): fingertip positions by a fresh Pinocchio model, the
object's equilibrium from forces_W and its weight, torques recomputed with Drake's plant, penetration by
Pinocchio + coal (tests/penetration.py), JSON round trip.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from penetration import PENETRATION_TOLERANCE_M, measure, sphere_grasps

from handplan.errors import GraspError, HandError, HandplanError, JobError, ObjectError
from handplan.hands import hand_names, load_hand
from handplan.jobs import PlanOptions, load_job
from handplan.planner import plan, plan_job
from handplan.results import PlanResult

JOBS = Path(__file__).resolve().parent.parent / "examples" / "jobs"
HAND_JOBS = {
    "allegro_right": "allegro_box.yaml",
    "trifinger": "trifinger_cube.yaml",
    "panda": "panda_pinch.yaml",
    "ur5_allegro": "ur5_allegro_box.yaml",
}
BOX = {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}
ALLEGRO_CONTACTS = {"thumb": [0.03, 0.0, 0.0], "index": [-0.03, 0.015, 0.0], "middle": [-0.03, -0.015, 0.0]}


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
    X_WB = np.asarray(result.base_X_W)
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
    X_WO = np.asarray(result.X_WO)
    f_W = np.asarray(result.forces_W)
    p_WC = np.asarray(result.contacts_O) @ X_WO[:3, :3].T + X_WO[:3, 3]
    p_Wcom = X_WO[:3, :3] @ np.asarray(result.com_O) + X_WO[:3, 3]
    weight = np.array([0.0, 0.0, -9.81 * result.object["mass"]])
    assert np.allclose(f_W.sum(axis=0) + weight, 0.0, atol=1e-6)
    assert np.allclose(np.cross(p_WC - p_Wcom, f_W).sum(axis=0), 0.0, atol=1e-6)
    assert sum(float(f @ f) for f in f_W) == pytest.approx(result.cost, rel=1e-9)
    assert result.cost >= result.min_cost * (1 - 1e-9)
    if result.mu is not None:  # pushing forces inside the cones
        n_W = np.asarray(result.normals_O) @ X_WO[:3, :3].T
        fn = -(f_W * n_W).sum(axis=1)
        ft = np.linalg.norm(f_W + fn[:, None] * n_W, axis=1)
        assert (fn >= -1e-7).all()
        assert (ft <= result.mu * fn + 1e-6).all()


def test_torques_agree_with_drake(planned):
    """τ = −τ_g(q) + Σ J_vᵀ f by Drake's own plant of the same URDF (joints mapped by name)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import JacobianWrtVariable

    _, result = planned
    hand = load_hand(result.hand)
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    for name, path in hand.package_map.items():
        parser.package_map().Add(name, str(path))
    parser.AddModels(result.hand_urdf)
    root = plant.GetFrameByName(hand.root_link)
    X_WB = RigidTransform(np.asarray(result.base_X_W))
    if not hand.floating:
        plant.WeldFrames(plant.world_frame(), root, X_WB)
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    if hand.floating:
        plant.SetFreeBodyPose(ctx, root.body(), X_WB)
    q = plant.GetPositions(ctx)
    for name, value in result.q.items():
        q[plant.GetJointByName(name).position_start()] = value
    plant.SetPositions(ctx, q)
    tau = -plant.CalcGravityGeneralizedForces(ctx)
    R_WO = np.asarray(result.X_WO)[:3, :3]
    n_W = np.asarray(result.normals_O) @ R_WO.T
    for finger, f, n in zip(result.fingers, np.asarray(result.forces_W), n_W, strict=True):
        # the contact point fixed to the tip link: on the tip sphere, −r·n from its centre
        frame = plant.GetFrameByName(hand.tip_frames[finger])
        R_TW = plant.CalcRelativeTransform(ctx, frame, plant.world_frame()).rotation().matrix()
        p_TC = R_TW @ (-result.tip_radius * n)
        J = plant.CalcJacobianTranslationalVelocity(
            ctx, JacobianWrtVariable.kV, frame, p_TC, plant.world_frame(), plant.world_frame()
        )
        tau += J.T @ f
    for name, value in result.torques.items():
        joint = plant.GetJointByName(name)
        assert tau[joint.velocity_start()] == pytest.approx(value, abs=1e-7), name


def test_json_round_trip_of_a_real_result(planned, tmp_path):
    _, result = planned
    text = json.dumps(result.to_dict(), allow_nan=False)
    back = PlanResult.from_dict(json.loads(text))
    assert back.to_dict() == result.to_dict()
    d = result.to_dict()
    assert np.asarray(d["X_WO"]).shape == (4, 4) and np.asarray(d["base_X_W"]).shape == (4, 4)
    assert np.asarray(d["forces_W"]).shape == (len(d["fingers"]), 3)
    assert Path(d["hand_urdf"]).is_absolute() and Path(d["hand_urdf"]).exists()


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
    for R, contacts in grasps:
        result = plan("allegro_right", {"shape": "sphere", "size": R, "mass": 0.1}, contacts, mu=0.8)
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
    assert result.cost == pytest.approx(result.min_cost, rel=1e-9)
    c = np.asarray(result.contacts_O).mean(axis=0) - np.asarray(result.com_O)
    assert np.allclose(result.gravity_dir_O, -c / np.linalg.norm(c), atol=1e-12)


def test_com_offset_moves_the_attitude():
    """The theorem is about the COM, not the shape's centre: moving the COM turns the gravity direction."""
    obj = dict(BOX, com=[0.0, 0.0, -0.02])
    result = plan("allegro_right", obj, ALLEGRO_CONTACTS)
    c = np.asarray(result.contacts_O).mean(axis=0) - np.array([0.0, 0.0, -0.02])
    assert np.allclose(result.gravity_dir_O, -c / np.linalg.norm(c), atol=1e-12)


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


def test_bad_mu_and_unknown_override_joint():
    with pytest.raises(GraspError, match="mu"):
        plan("allegro_right", BOX, ALLEGRO_CONTACTS, mu=-0.2)
    with pytest.raises(HandError, match="joint_99"):
        plan("allegro_right", BOX, ALLEGRO_CONTACTS, options=PlanOptions(effort_limits={"joint_99": 1.0}))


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
