"""Drake inverse kinematics: FK-generated reachable targets, verified by an independent FK (Pinocchio)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from handplan.errors import GraspError
from handplan.robot import ik, torques
from handplan.robot.hands import hand_names, load_hand
from handplan.robot.objects import Box

HANDS = hand_names()


def _random_rotation(rng):
    z = rng.normal(size=4)
    w, x, y, zz = z / np.linalg.norm(z)
    return np.array(
        [
            [1 - 2 * (y * y + zz * zz), 2 * (x * y - zz * w), 2 * (x * zz + y * w)],
            [2 * (x * y + zz * w), 1 - 2 * (x * x + zz * zz), 2 * (y * zz - x * w)],
            [2 * (x * zz - y * w), 2 * (y * zz + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def make_target(hand, rng):
    """A reachable target by construction: tips of a random in-limit q, a random object pose and normals.

    Returns (p_OC, n_O, g_O, X_WO) with contacts at tip centre − r·n; a flat pad's normal is the one it
    faces (n = −pad normal).
    """
    pm = torques.get_pinocchio_model(hand)
    q = {}
    for j in hand.joints:
        q[j.name] = rng.uniform(j.lower, j.upper) if j.mimic is None else None
    for j in hand.joints:
        if j.mimic is not None:
            q[j.name] = j.multiplier * q[j.mimic] + j.offset
    X_WB = np.asarray(hand.X_WB, dtype=float)
    pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(q, X_WB))
    tips_W = np.array([pm.data.oMf[pm.tip_frame_ids[f]].translation for f in hand.fingers])  # (n, 3)
    R_WO = _random_rotation(rng)
    p_WO = tips_W.mean(axis=0) + rng.normal(size=3) * 0.01
    c_O = (tips_W - p_WO) @ R_WO  # tip centres in O
    n_O = rng.normal(size=c_O.shape)
    n_O /= np.linalg.norm(n_O, axis=1)[:, None]
    for i, f in enumerate(hand.fingers):
        if f in hand.pad_normals:
            n_O[i] = -R_WO.T @ pm.data.oMf[pm.tip_frame_ids[f]].rotation @ hand.pad_normals[f]
    X_WO = np.eye(4)
    X_WO[:3, :3], X_WO[:3, 3] = R_WO, p_WO
    return c_O - hand.tip_radius * n_O, n_O, R_WO.T @ np.array([0.0, 0.0, -1.0]), X_WO


def independent_check(hand, res, p_OC, n_O, g_O):
    """Tip errors [m] and attitude error [rad] of an IKResult by Pinocchio forward kinematics."""
    pm = torques.get_pinocchio_model(hand)
    pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(res.q, res.X_WB))
    tips_W = np.array([pm.data.oMf[pm.tip_frame_ids[f]].translation for f in res.fingers])
    X_WO = np.asarray(res.X_WO)
    R_WO = X_WO[:3, :3]
    np.testing.assert_allclose(R_WO.T @ R_WO, np.eye(3), atol=1e-9)
    tips_O = (tips_W - X_WO[:3, 3]) @ R_WO
    errs = np.linalg.norm(tips_O - (p_OC + hand.tip_radius * n_O), axis=1)
    v = R_WO @ g_O
    att = math.atan2(math.hypot(v[0], v[1]), -v[2])
    return errs, att


def test_panda_pads_face_the_object():
    """The flat pads turn to face −n (checked by Pinocchio FK), not only touch at their centres."""
    hand = load_hand("panda")
    model = ik.get_hand_model(hand)
    rng = np.random.default_rng(12)
    pm = torques.get_pinocchio_model(hand)
    for k in range(3):
        p, n, g, _ = make_target(hand, rng)
        res = ik.solve_ik(model, p, n, g, seed=k)
        assert res.success, res.reason
        pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(res.q, res.X_WB))
        for i, f in enumerate(hand.fingers):
            pad_W = pm.data.oMf[pm.tip_frame_ids[f]].rotation @ hand.pad_normals[f]
            n_W = res.X_WO[:3, :3] @ n[i]
            assert math.acos(np.clip(-pad_W @ n_W, -1, 1)) <= ik.PAD_ANGLE_TOLERANCE_RAD


def _within_limits(hand, q):
    for j in hand.joints:
        assert j.lower - 1e-9 <= q[j.name] <= j.upper + 1e-9, j.name


@pytest.mark.parametrize("name", HANDS)
def test_fk_generated_targets_are_reached(name):
    hand = load_hand(name)
    model = ik.get_hand_model(hand)
    rng = np.random.default_rng(2024)
    for k in range(4):
        p, n, g, _ = make_target(hand, rng)
        res = ik.solve_ik(model, p, n, g, seed=k)
        assert res.success, res.reason
        assert res.solver in ("SNOPT", "IPOPT")
        errs, att = independent_check(hand, res, p, n, g)
        assert errs.max() <= ik.TIP_TOLERANCE_M
        assert att <= ik.ATTITUDE_TOLERANCE_RAD
        assert res.max_tip_error_m == pytest.approx(errs.max(), abs=1e-9)  # its own FK agrees with ours
        assert res.pad_angle_error_rad <= ik.PAD_ANGLE_TOLERANCE_RAD
        _within_limits(hand, res.q)
        if not hand.floating:
            np.testing.assert_array_equal(res.X_WB, hand.X_WB)
        for j in hand.joints:
            if j.mimic is not None:
                assert res.q[j.name] == pytest.approx(j.multiplier * res.q[j.mimic] + j.offset, abs=1e-6)


def test_floating_hand_fixes_the_object_position():
    hand = load_hand("allegro_right")
    model = ik.get_hand_model(hand)
    p, n, g, _ = make_target(hand, np.random.default_rng(1))
    p_WO = np.array([0.1, -0.2, 0.3])
    res = ik.solve_ik(model, p, n, g, p_WO=p_WO)
    assert res.success, res.reason
    np.testing.assert_allclose(res.X_WO[:3, 3], p_WO, atol=1e-9)
    errs, att = independent_check(hand, res, p, n, g)
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD


def test_fixed_object_pose_per_finger_on_trifinger():
    """With X_WO given, the TriFinger's independent fingers are solved one at a time."""
    hand = load_hand("trifinger")
    model = ik.get_hand_model(hand)
    assert model.separable
    rng = np.random.default_rng(5)
    for k in range(3):
        p, n, g, X_WO = make_target(hand, rng)
        res = ik.solve_ik(model, p, n, g, X_WO_fixed=X_WO, seed=k)
        assert res.success, res.reason
        np.testing.assert_allclose(res.X_WO, X_WO, atol=1e-9)
        errs, att = independent_check(hand, res, p, n, g)
        assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD


def test_subset_of_fingers():
    hand = load_hand("allegro_right")
    model = ik.get_hand_model(hand)
    p, n, g, _ = make_target(hand, np.random.default_rng(8))
    res = ik.solve_ik(model, p[[0, 2]], n[[0, 2]], g, fingers=["thumb", "middle"])
    assert res.success, res.reason
    assert res.fingers == ("thumb", "middle")
    errs, _ = independent_check(hand, res, p[[0, 2]], n[[0, 2]], g)
    assert errs.max() <= ik.TIP_TOLERANCE_M


@pytest.mark.parametrize("name", ["allegro_right", "trifinger"])
def test_unreachable_target_fails_with_reason(name):
    hand = load_hand(name)
    model = ik.get_hand_model(hand)
    k = len(hand.fingers)
    p = np.zeros((k, 3))
    p[0] = [2.0, 0.0, 0.0]  # two contacts 2 m apart
    n = np.tile([0.0, 0.0, 1.0], (k, 1))
    res = ik.solve_ik(model, p, n, np.array([0.0, 0.0, -1.0]), restarts=2)
    assert not res.success
    assert res.reason
    assert res.max_tip_error_m > ik.TIP_TOLERANCE_M  # the verification saw it too


def test_model_and_programs_are_built_once():
    hand = load_hand("allegro_right")
    m1 = ik.get_hand_model(hand)
    m2 = ik.get_hand_model(load_hand("allegro_right"))
    assert m1 is m2
    p, n, g, _ = make_target(hand, np.random.default_rng(4))
    ik.solve_ik(m1, p, n, g)
    programs = dict(m1._programs)
    ik.solve_ik(m1, p, n, g)
    assert m1._programs.keys() == programs.keys()
    assert all(m1._programs[k] is programs[k] for k in programs)
    assert ik.get_hand_model(hand, Box((0.05, 0.05, 0.05))) is not m1  # another geometry, another model


def test_same_seed_same_answer():
    hand = load_hand("ur5_allegro")
    model = ik.get_hand_model(hand)
    p, n, g, _ = make_target(hand, np.random.default_rng(6))
    a = ik.solve_ik(model, p, n, g, seed=3)
    b = ik.solve_ik(model, p, n, g, seed=3)
    assert a.q == b.q
    np.testing.assert_array_equal(a.X_WO, b.X_WO)


def test_collision_free_grasp_of_a_box():
    """Thumb against three fingers on a box: the re-solve keeps the links out of the box."""
    hand = load_hand("allegro_right")
    box = Box((0.06, 0.14, 0.08))
    model = ik.get_hand_model(hand, box)
    p = np.array([[-0.03, 0.0, 0.0], [0.03, 0.045, 0.0], [0.03, 0.0, 0.0], [0.03, -0.045, 0.0]])
    n = np.array([[-1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    g = np.array([0.0, 0.0, -1.0])
    free = ik.solve_ik(model, p, n, g, collision=False)
    res = ik.solve_ik(model, p, n, g, collision=True)
    assert free.success and res.success, (free.reason, res.reason)
    assert res.collision_checked and not free.collision_checked
    # independent check: sample each link's collision geometry? use Drake's distance query with only the
    # hand's own pairs filtered: the contact tips touch (≈ 0), every other link keeps out
    q_free = model.q_full(free.q, free.X_WB, free.X_WO)
    q_res = model.q_full(res.q, res.X_WB, res.X_WO)
    assert model.min_hand_object_distance(q_free) < -1e-3  # without the constraint, a link is inside
    assert model.min_hand_object_distance(q_res) >= -1e-4 - ik.TIP_CONSTRAINT_HALF_WIDTH_M
    errs, att = independent_check(hand, res, p, n, g)
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD


def test_bad_input_raises():
    hand = load_hand("allegro_right")
    model = ik.get_hand_model(hand)
    p = np.zeros((2, 3))
    n = np.tile([0.0, 0.0, 1.0], (2, 1))
    g = np.array([0.0, 0.0, -1.0])
    with pytest.raises(GraspError, match="pinky"):
        ik.solve_ik(model, p, n, g, fingers=["thumb", "pinky"])
    with pytest.raises(GraspError, match="shape"):
        ik.solve_ik(model, np.zeros((2, 2)), n, g)
    with pytest.raises(GraspError, match="g_O"):
        ik.solve_ik(model, p, n, np.zeros(3))
    with pytest.raises(GraspError, match="X_WO_fixed"):
        ik.solve_ik(model, p, n, g, X_WO_fixed=np.diag([1.0, -1.0, -1.0, 1.0]))  # gravity points up in O


def test_collision_on_trifinger_excludes_only_the_touching_links():
    """finger_edu's tip is part of its lower link's mesh: that link may touch, the others must keep out."""
    from pydrake.geometry import Role

    hand = load_hand("trifinger")
    model = ik.get_hand_model(hand, Box((0.065, 0.065, 0.065)))
    for f in hand.fingers:
        assert model.tip_geometry[f]  # found through the weld to the lower link
    p = np.array([[0.0325, 0.0, 0.0], [-0.0325, 0.01, 0.0], [0.0, -0.0325, 0.0]])
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, -1.0, 0]])
    X_WO = np.eye(4)
    X_WO[2, 3] = 0.0325  # resting on the arena floor
    res = ik.solve_ik(model, p, n, np.array([0.0, 0.0, -1.0]), X_WO_fixed=X_WO)
    assert res.success and res.collision_checked, res.reason
    q = model.q_full(res.q, res.X_WB, res.X_WO)
    model.set_q(q)
    query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
    touching = {g for f in hand.fingers for g in model.tip_geometry[f]}
    obj = set(model.object_geometry_ids)
    others = set(query.inspector().GetAllGeometryIds(Role.kProximity)) - obj - touching
    assert obj and others
    # every pair the query does not filter, at any distance: each other link must be among them, apart
    checked = set()
    for pair in query.ComputeSignedDistancePairwiseClosestPoints():
        ids = {pair.id_A, pair.id_B}
        if ids & obj and not ids & touching:
            assert pair.distance >= -1e-4
            checked |= ids - obj
    assert checked == others  # no link but the touching ones is excluded from collision with the object


def test_model_cache_is_bounded_and_reuses_models():
    hand = load_hand("allegro_right")
    first = ik.get_hand_model(hand, ik.CollisionGeometry.box(0.05, 0.05, 0.05))
    assert ik.get_hand_model(hand, ik.CollisionGeometry.box(0.05, 0.05, 0.05)) is first
    for k in range(ik.MODEL_CACHE_SIZE + 2):
        ik.get_hand_model(hand, ik.CollisionGeometry.sphere(0.02 + 0.001 * k))
    assert ik.model_cache_info()["models"] <= ik.MODEL_CACHE_SIZE
