"""Drake inverse kinematics: FK-generated reachable targets, verified by an independent FK (Pinocchio)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from penetration import PENETRATION_TOLERANCE_M, coal_hand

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


def random_clean_q(hand, rng):
    """A random in-limit configuration (mimic joints follow) whose links are not inside each other and, on a
    hand with a floor, not below it (coal)."""
    ch = coal_hand(hand.name)
    X_WB = np.asarray(hand.X_WB, dtype=float)
    while True:
        q = {}
        for j in hand.joints:
            q[j.name] = rng.uniform(j.lower, j.upper) if j.mimic is None else None
        for j in hand.joints:
            if j.mimic is not None:
                q[j.name] = j.multiplier * q[j.mimic] + j.offset
        qv = ch.q_vector(q, X_WB)
        if min(ch.self_distances(qv, X_WB))[0] >= 0.0 and (
            hand.floor is None or ch.floor_distance(qv, X_WB, hand.floor)[0] >= 0.0
        ):
            return q


def make_target(hand, rng, fingers=None):
    """A reachable target by construction: tips of a random clean q, a random object pose and normals.

    Returns (p_OC, n_O, g_O, X_WO) with contacts at tip centre − r·n for ``fingers`` (default all, in the
    hand's order); a flat pad's normal is the one it faces (n = −pad normal). The configuration has no
    links inside each other, so a solution that keeps the hand out of itself exists.
    """
    fingers = list(hand.fingers if fingers is None else fingers)
    pm = torques.get_pinocchio_model(hand)
    q = random_clean_q(hand, rng)
    X_WB = np.asarray(hand.X_WB, dtype=float)
    pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(q, X_WB))
    tips_W = np.array([pm.data.oMf[pm.tip_frame_ids[f]].translation for f in fingers])  # (n, 3)
    R_WO = _random_rotation(rng)
    p_WO = tips_W.mean(axis=0) + rng.normal(size=3) * 0.01
    c_O = (tips_W - p_WO) @ R_WO  # tip centres in O
    n_O = rng.normal(size=c_O.shape)
    n_O /= np.linalg.norm(n_O, axis=1)[:, None]
    for i, f in enumerate(fingers):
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


def well_posed_fingers(hand):
    """The fingers (most joints first) whose 3 tip coordinates each stay within the unknowns: a finger's
    independent joints, plus the 6 of a floating base. The Ability's 1-joint fingers (q2 mimics q1) make
    five tips 15 equations in 12 unknowns, a target reachable only on a measure-zero set that a local
    solver from its seeds does not find (tip error 26 mm); thumb, index and middle are 9 in 10."""
    free = {j.name for j in hand.joints if j.mimic is None}
    base = 6 if hand.floating else 0
    chosen: list[str] = []
    for f in sorted(hand.fingers, key=lambda f: -len(free & set(hand.finger_joints[f]))):
        joints = free & {j for g in [*chosen, f] for j in hand.finger_joints[g]}
        if 3 * (len(chosen) + 1) <= len(joints) + base:
            chosen.append(f)
    return [f for f in hand.fingers if f in chosen]


@pytest.mark.parametrize("name", HANDS)
def test_fk_generated_targets_are_reached(name):
    hand = load_hand(name)
    model = ik.get_hand_model(hand)
    rng = np.random.default_rng(2024)
    fingers = well_posed_fingers(hand)
    assert len(fingers) >= 2
    for k in range(4):
        p, n, g, _ = make_target(hand, rng, fingers)
        res = ik.solve_ik(model, p, n, g, seed=k, fingers=fingers)
        assert res.success, res.reason
        assert res.solver in ("SNOPT", "IPOPT", ik.REACH_SOLVER_NAME)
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


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), kind=st.sampled_from(["box", "sphere", "cylinder", "convex"]))
def test_collision_geometry_support_is_the_farthest_point_along_a_direction(seed, kind):
    """CollisionGeometry.support (the floor's bound on a free object): max of p·u over the shape's points in
    O, compared with trimesh's own mesh of the same shape placed at X_OG (exact for a box and a hull; a
    sphere's and a cylinder's mesh lie inside, by less than their chord sag)."""
    import trimesh
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(seed)
    X = np.eye(4)
    X[:3, :3] = Rotation.random(random_state=seed).as_matrix()
    X[:3, 3] = rng.normal(size=3) * 0.05
    a, b, c = rng.uniform(0.01, 0.08, 3)
    if kind == "box":
        geo, mesh, sag = ik.CollisionGeometry.box(a, b, c, X), trimesh.creation.box(extents=[a, b, c]), 1e-12
    elif kind == "sphere":
        geo, mesh = ik.CollisionGeometry.sphere(a, X), trimesh.creation.icosphere(subdivisions=5, radius=a)
        sag = 2e-3 * a
    elif kind == "cylinder":
        geo = ik.CollisionGeometry.cylinder(a, b, X)
        mesh, sag = trimesh.creation.cylinder(radius=a, height=b, sections=512), a * (1 - np.cos(np.pi / 512))
    else:
        pts = rng.normal(size=(20, 3)) * [a, b, c]
        geo, mesh, sag = ik.CollisionGeometry.convex(pts, X), trimesh.Trimesh(pts).convex_hull, 1e-12
    V = np.asarray(mesh.vertices) @ X[:3, :3].T + X[:3, 3]  # the shape's points in O
    for u in rng.normal(size=(8, 3)):
        u /= np.linalg.norm(u)
        best = float((V @ u).max())
        assert best - 1e-12 <= geo.support(u) <= best + sag + 1e-12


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
    """With X_WO given, the TriFinger's independent fingers are solved each on its own: the Jacobian stage
    keeps each finger from the start that reached it, the program solves them one at a time. Targets at
    the edge of the workspace (fingers nearly straight, up to 35 cm out) are among these 12: with SNOPT's
    per-finger solves alone (before the stage served fixed bases) 2 of them failed."""
    hand = load_hand("trifinger")
    model = ik.get_hand_model(hand)
    assert model.separable
    rng = np.random.default_rng(5)
    for k in range(12):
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


def _coal_distances(hand, model, res, geometry):
    """(min over hand geometry vs the object, link; min over checked self pairs) of an IKResult, by coal."""
    import coal

    ch = coal_hand(hand.name)
    X_WB = np.asarray(res.X_WB)
    qv = ch.q_vector(res.q, X_WB)
    X_WO = np.asarray(res.X_WO)
    shape = {"box": lambda: coal.Box(*geometry.size), "sphere": lambda: coal.Sphere(geometry.size[0])}[
        geometry.kind
    ]()
    obj = min(ch.object_distances(qv, X_WB, shape, coal.Transform3s(X_WO[:3, :3], X_WO[:3, 3])))
    return obj, min(ch.self_distances(qv, X_WB))[0]


def _box_grasp():
    """Thumb against three fingers on a 6 × 14 × 8 cm box (Allegro right): hand, box, model, p, n, g."""
    hand = load_hand("allegro_right")
    box = ik.CollisionGeometry.box(0.06, 0.14, 0.08)
    model = ik.get_hand_model(hand, box)
    p = np.array([[-0.03, 0.0, 0.0], [0.03, 0.045, 0.0], [0.03, 0.0, 0.0], [0.03, -0.045, 0.0]])
    n = np.array([[-1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0]])
    return hand, box, model, p, n, np.array([0.0, 0.0, -1.0])


def test_collision_free_grasp_of_a_box():
    """Thumb against three fingers on a box: unconstrained solves leave a link inside; the re-solve does not.

    With collision=False (no constrained re-solves) every restart's solution penetrates, and the result
    says so instead of returning one; with collision=True the re-solve finds a clean grasp.
    """
    hand, box, model, p, n, g = _box_grasp()
    free = ik.solve_ik(model, p, n, g, collision=False, restarts=4)
    res = ik.solve_ik(model, p, n, g, collision=True)
    assert res.success and res.collision_checked, res.reason
    (d_obj, link), d_self = _coal_distances(hand, model, res, box)
    assert d_obj >= -ik.PENETRATION_TOLERANCE_M, link
    assert d_self >= -ik.PENETRATION_TOLERANCE_M
    errs, att = independent_check(hand, res, p, n, g)
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD
    # without the re-solves: not a success, and the reason's link really is inside (coal agrees on depth)
    assert not free.success and free.collision_checked
    (d_obj, link), _ = _coal_distances(hand, model, free, box)
    assert d_obj < -ik.PENETRATION_TOLERANCE_M
    assert f"link {link!r} {-d_obj * 1e3:.1f} mm inside the object" in free.reason
    assert free.clearance.hand_object_m == pytest.approx(d_obj, abs=1e-6)


KNOWN_GRASPS = yaml.safe_load((Path(__file__).parent / "data" / "known_grasps.yaml").read_text())


def _pose(d):
    X = np.eye(4)
    X[:3, :3] = pin.rpy.rpyToMatrix(*d["rpy"])
    X[:3, 3] = d["xyz"]
    return X


@pytest.mark.parametrize("name", sorted(KNOWN_GRASPS))
def test_known_clean_grasps_are_solved_clean(name):
    """Each known grasp (tests/data/known_grasps.yaml) has a configuration touching its contacts with no
    link in the box or in another link (checked here by coal); the IK must find one as clean."""
    import coal

    g = KNOWN_GRASPS[name]
    hand = load_hand(name)
    box = ik.CollisionGeometry.box(*g["box"])
    X_WO = _pose(g["X_WO"])
    ch = coal_hand(name)
    X_WB = _pose(g["X_WB"]) if "X_WB" in g else np.asarray(hand.X_WB, dtype=float)
    qv = ch.q_vector(g["q"], X_WB)
    known_obj = min(
        ch.object_distances(qv, X_WB, coal.Box(*g["box"]), coal.Transform3s(X_WO[:3, :3], X_WO[:3, 3]))
    )
    assert known_obj[0] >= -PENETRATION_TOLERANCE_M and min(ch.self_distances(qv, X_WB))[0] >= 0.0  # premise
    fingers = list(g["contacts"])
    p = np.array([g["contacts"][f]["p_O"] for f in fingers], dtype=float)
    n = np.array([g["contacts"][f]["n_O"] for f in fingers], dtype=float)
    g_O = X_WO[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    model = ik.get_hand_model(hand, box)
    res = ik.solve_ik(model, p, n, g_O, X_WO_fixed=X_WO, fingers=fingers, restarts=20)
    assert res.success and res.collision_checked, res.reason
    (d_obj, link), d_self = _coal_distances(hand, model, res, box)
    assert d_obj >= -PENETRATION_TOLERANCE_M, link
    assert d_self >= -PENETRATION_TOLERANCE_M
    errs, att = independent_check(hand, res, p, n, g_O)
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD


def test_clearance_reports_the_smallest_distances_measured_by_coal():
    """The reported hand–object (tips apart), tip–object and hand–hand minima agree with coal."""
    hand = load_hand("allegro_right")
    sphere = ik.CollisionGeometry.sphere(0.035)
    model = ik.get_hand_model(hand, sphere)
    p = 0.035 * np.array([[-1.0, 0.0, 0.0], [0.6, 0.8, 0.0], [0.6, -0.8, 0.0]])
    n = p / 0.035
    res = ik.solve_ik(model, p, n, np.array([0.0, 0.0, -1.0]))
    assert res.success, res.reason
    c = res.clearance
    assert c.clean and c.tip_object_m == pytest.approx(0.0, abs=2e-6)  # the tip spheres touch
    ch = coal_hand(hand.name)
    X_WB, X_WO = np.asarray(res.X_WB), np.asarray(res.X_WO)
    qv = ch.q_vector(res.q, X_WB)
    import coal

    obj = ch.object_distances(qv, X_WB, coal.Sphere(0.035), coal.Transform3s(X_WO[:3, :3], X_WO[:3, 3]))
    tips = {hand.tip_frames[f] for f in res.fingers}
    d, link = min((d, link) for d, link in obj if link not in tips)
    assert c.hand_object_m == pytest.approx(d, abs=1e-6) and c.hand_object_pair == (link, "object")
    # the reported self pair is measured alike; Drake checks a superset of coal's pairs (Pinocchio merges a
    # tip link into its finger's last body), so coal's own minimum is no smaller
    a, b = c.hand_hand_pair
    ij = [(i, j) for i in range(ch.n) for j in range(ch.n) if ch.link(i) == a and ch.link(j) == b]
    assert c.hand_hand_m == pytest.approx(min(ch.self_distances(qv, X_WB, ij))[0], abs=1e-6)
    assert min(ch.self_distances(qv, X_WB))[0] >= c.hand_hand_m - 1e-6


def test_self_pairs_left_out_are_those_overlapping_in_the_zero_or_nominal_pose():
    """Only pairs that overlap in the zero or nominal pose (by coal) are left out of the self check."""
    for name in ("allegro_right", "panda"):
        hand = load_hand(name)
        model = ik.get_hand_model(hand)
        ch = coal_hand(name)
        excluded = set(model.excluded_hand_pairs)
        overlapping = set()
        lo, hi = ch.model.lowerPositionLimit[ch.k0 :], ch.model.upperPositionLimit[ch.k0 :]
        zero = pin.neutral(ch.model)
        zero[ch.k0 :] = np.clip(0.0, lo, hi)
        nominal = ch.q_vector({j: hand.nominal_position(j) for j in hand.joint_names}, np.eye(4))
        nominal[ch.k0 :] = np.clip(nominal[ch.k0 :], lo, hi)
        pairs = [(i, j) for i in range(ch.n) for j in range(i + 1, ch.n)]
        for qv in (zero, nominal):
            for d, a, b in ch.self_distances(qv, np.eye(4), pairs):
                if d < -1e-9 and a != b:
                    overlapping.add(tuple(sorted((a, b))))
        assert excluded, name  # both hands' collision models overlap somewhere in those poses
        assert excluded <= overlapping, (name, excluded - overlapping)
    allegro = ik.get_hand_model(load_hand("allegro_right"))
    assert ("link_13.0", "palm_link") in allegro.excluded_hand_pairs  # the thumb's base inside the palm box
    assert allegro.checked_hand_pairs > 150  # the finger links against each other are all checked


def test_fingertips_on_one_point_fail_before_any_solve():
    """Two tip spheres asked to be at one place cannot both be: the reason names the links and the depth."""
    hand = load_hand("allegro_right")
    model = ik.get_hand_model(hand)
    p = np.array([[0.03, 0.0, 0.0], [-0.03, 0.005, 0.0], [-0.03, -0.005, 0.0]])
    n = np.array([[1.0, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0]])
    res = ik.solve_ik(model, p, n, np.array([0.0, 0.0, -1.0]))
    assert not res.success
    depth_mm = (2 * hand.tip_radius - 0.010) * 1e3  # 12 mm spheres, centres 10 mm apart
    assert f"would be {depth_mm:.1f} mm inside each other" in res.reason
    assert "'link_3.0_tip'" in res.reason and "'link_7.0_tip'" in res.reason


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


def test_trifinger_contact_links_touch_at_the_tip_and_stay_out_elsewhere():
    """finger_edu's tip is the end of its lower link's mesh: it touches at the tip and stays out elsewhere.

    The lower link touches the cube at the contact (the tip sphere, about 0) and no part of it, nor any
    other link, is inside the cube beyond 1 mm.

    The code before excluded the whole lower link from the check: this grasp came back with a lower
    link 26 mm inside the cube.
    """
    hand = load_hand("trifinger")
    cube = ik.CollisionGeometry.box(0.065, 0.065, 0.065)
    model = ik.get_hand_model(hand, cube)
    for f in hand.fingers:
        assert model.tip_geometry[f]  # found through the weld to the lower link
    # each finger on a face of its own side (finger0 is mounted at -x; finger0 on +x and finger120 on -x
    # cross over the cube and put their middle links ~8 mm inside each other: no clean solution)
    p = np.array([[-0.0325, 0.01, 0.0], [0.0325, 0.0, 0.0], [0.0, -0.0325, 0.0]])
    n = np.array([[-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0]])
    X_WO = np.eye(4)
    X_WO[2, 3] = 0.0325  # resting on the arena floor
    res = ik.solve_ik(model, p, n, np.array([0.0, 0.0, -1.0]), X_WO_fixed=X_WO)
    assert res.success and res.collision_checked, res.reason
    (d_obj, link), d_self = _coal_distances(hand, model, res, cube)
    assert d_obj >= -PENETRATION_TOLERANCE_M, link
    assert d_self >= -PENETRATION_TOLERANCE_M
    assert abs(res.clearance.tip_object_m) <= PENETRATION_TOLERANCE_M  # the tips touch
    errs, att = independent_check(hand, res, p, n, np.array([0.0, 0.0, -1.0]))
    assert errs.max() <= ik.TIP_TOLERANCE_M


def test_model_cache_is_bounded_and_reuses_models():
    hand = load_hand("allegro_right")
    first = ik.get_hand_model(hand, ik.CollisionGeometry.box(0.05, 0.05, 0.05))
    assert ik.get_hand_model(hand, ik.CollisionGeometry.box(0.05, 0.05, 0.05)) is first
    for k in range(ik.MODEL_CACHE_SIZE + 2):
        ik.get_hand_model(hand, ik.CollisionGeometry.sphere(0.02 + 0.001 * k))
    assert ik.model_cache_info()["models"] <= ik.MODEL_CACHE_SIZE


def test_a_mesh_and_its_convex_hull_are_one_collision_geometry(tmp_path):
    """The planner, the search and a direct caller get the same geometry (and so the same cached model)."""
    from handplan.robot.objects import Mesh

    cup = Mesh(Path(__file__).resolve().parent.parent / "examples" / "assets" / "cup.obj")
    hull = cup.as_trimesh().convex_hull
    hull.export(tmp_path / "hull.obj")
    g_cup, g_hull = ik.as_collision_geometry(cup), ik.as_collision_geometry(Mesh(tmp_path / "hull.obj"))
    assert len(cup.as_trimesh().vertices) > len(g_cup.vertices)  # the cup's inner wall is not on its hull
    assert np.allclose(sorted(g_cup.vertices), sorted(g_hull.vertices), atol=1e-9)
    hand = load_hand("panda")
    assert ik.get_hand_model(hand, cup) is ik.get_hand_model(hand, ik.as_collision_geometry(cup))


def test_a_cleared_model_cache_builds_anew_and_an_equal_hand_reuses():
    hand = load_hand("trifinger")
    geometry = ik.CollisionGeometry.box(0.05, 0.05, 0.05)
    first = ik.get_hand_model(hand, geometry)
    # equal by value: the same hand loaded again, the same box written again
    assert ik.get_hand_model(load_hand("trifinger"), ik.CollisionGeometry.box(0.05, 0.05, 0.05)) is first
    ik.clear_model_cache()
    assert ik.model_cache_info()["models"] == 0
    again = ik.get_hand_model(hand, geometry)
    assert again is not first and again.nq == first.nq


# ---- the Jacobian stage (handplan.robot.ik._jacobian): fast answers, verified as the program's ----------


def _mimic_ok(hand, q):
    for j in hand.joints:
        if j.mimic is not None:
            assert q[j.name] == pytest.approx(j.multiplier * q[j.mimic] + j.offset, abs=1e-9), j.name


@pytest.mark.parametrize("name", HANDS)
def test_jacobian_stage_kinematics_match_pinocchio_and_finite_differences(name):
    """The stage's compiled FK puts each tip where Pinocchio's does; its Jacobian is FK's finite difference.

    Variables: the independent joints (a mimic joint moving with its parent) and, floating, the palm's
    world-frame increment (δp, δω) with R_WB ← exp([δω]×) R_WB.
    """
    from handplan.robot.ik._jacobian import reach_model, tip_kinematics

    hand = load_hand(name)
    model = ik.get_hand_model(hand)
    rm = reach_model(model)
    assert rm.supported
    pm = torques.get_pinocchio_model(hand)
    fingers = tuple(hand.fingers)
    rng = np.random.default_rng(11)

    def pin_tips(q):  # (n, 3) by Pinocchio, from the URDF
        X_WB = model.pose_in_world(q, model.base_frame) if hand.floating else np.asarray(hand.X_WB)
        pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(model.q_dict(q), X_WB))
        return np.array([pm.data.oMf[pm.tip_frame_ids[f]].translation for f in fingers])

    for _ in range(3):
        q = model.q_nominal.copy()
        lo, hi = model.q_lower[rm.free], model.q_upper[rm.free]
        q[rm.free] = rng.uniform(lo, hi)
        for i, m, mult, off in model.mimic:
            q[i] = mult * q[m] + off
        if hand.floating:
            R = _random_rotation(rng)
            q[model.base_q[:4]] = pin.Quaternion(R).coeffs()[[3, 0, 1, 2]]
            q[model.base_q[4:]] = rng.normal(size=3) * 0.1
        p_W, J = tip_kinematics(model, q, fingers)
        np.testing.assert_allclose(p_W, pin_tips(q), atol=1e-12)
        h = 1e-6
        for c in range(J.shape[1]):
            qp, qm = q.copy(), q.copy()
            if c < rm.free.size:
                qp[rm.free[c]] += h
                qm[rm.free[c]] -= h
                for qq in (qp, qm):
                    for i, m, mult, off in model.mimic:
                        qq[i] = mult * qq[m] + off
            else:
                d = np.zeros(6)
                d[c - rm.free.size] = h
                for qq, s in ((qp, 1.0), (qm, -1.0)):
                    w, *v = qq[model.base_q[:4]]
                    R = pin.Quaternion(w, *v).toRotationMatrix()
                    R = pin.exp3(s * d[3:]) @ R
                    qq[model.base_q[:4]] = pin.Quaternion(R).coeffs()[[3, 0, 1, 2]]
                    qq[model.base_q[4:]] += s * d[:3]
            fd = (pin_tips(qp) - pin_tips(qm)).reshape(-1) / (2 * h)
            np.testing.assert_allclose(J[:, c], fd, atol=1e-7)


@pytest.mark.parametrize("name", HANDS)
def test_jacobian_stage_answers_are_verified_by_pinocchio(name):
    """Answers of the Jacobian stage (solver "LM") reach the contacts by Pinocchio's FK from the URDF, at the
    gravity attitude, with the joints in their limits, mimic joints following and flat pads facing −n. A
    fixed-base hand is given the object's pose (the stage serves it then): the answer keeps that pose and
    no link goes through the floor."""
    hand = load_hand(name)
    model = ik.get_hand_model(hand)
    pm = torques.get_pinocchio_model(hand)
    rng = np.random.default_rng(2025)
    by_stage = 0
    for k in range(5):
        p, n, g, X_WO = make_target(hand, rng)
        res = ik.solve_ik(model, p, n, g, seed=k, X_WO_fixed=None if hand.floating else X_WO)
        assert res.success, res.reason
        if not hand.floating:
            np.testing.assert_allclose(res.X_WO, X_WO, atol=1e-12)
            if hand.floor is not None:
                ch = coal_hand(name)
                X_WB = np.asarray(res.X_WB)
                d_floor = ch.floor_distance(ch.q_vector(res.q, X_WB), X_WB, hand.floor)[0]
                assert d_floor >= -ik.PENETRATION_TOLERANCE_M
        if res.solver != ik.REACH_SOLVER_NAME:
            continue
        by_stage += 1
        errs, att = independent_check(hand, res, p, n, g)
        assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD
        _within_limits(hand, res.q)
        _mimic_ok(hand, res.q)
        pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(res.q, res.X_WB))
        for i, f in enumerate(hand.fingers):
            if f in hand.pad_normals:
                pad_W = pm.data.oMf[pm.tip_frame_ids[f]].rotation @ hand.pad_normals[f]
                assert (
                    math.acos(np.clip(-pad_W @ (res.X_WO[:3, :3] @ n[i]), -1, 1))
                    <= ik.PAD_ANGLE_TOLERANCE_RAD
                )
        # measured for penetration as every answer is: no link inside another (coal)
        ch, X_WB = coal_hand(name), np.asarray(res.X_WB)
        assert min(ch.self_distances(ch.q_vector(res.q, X_WB), X_WB))[0] >= -ik.PENETRATION_TOLERANCE_M
    assert by_stage >= 1  # the stage answers reachable targets (not only the program)


def test_jacobian_stage_keeps_joints_at_their_limits():
    """A target whose configuration has joints at their limits: the stage's answer stays inside them."""
    hand = load_hand("allegro_right")
    model = ik.get_hand_model(hand)
    pm = torques.get_pinocchio_model(hand)
    rng = np.random.default_rng(5)
    q = {
        j.name: float(np.clip(rng.uniform(j.lower - 0.5, j.upper + 0.5), j.lower, j.upper))
        for j in hand.joints
    }
    assert sum(q[j.name] in (j.lower, j.upper) for j in hand.joints) >= 4  # premise: several at a bound
    X_WB = np.asarray(hand.X_WB, dtype=float)
    pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(q, X_WB))
    tips_W = np.array([pm.data.oMf[pm.tip_frame_ids[f]].translation for f in hand.fingers])
    p_WO = tips_W.mean(axis=0)
    n = np.tile([0.0, 0.0, 1.0], (len(hand.fingers), 1))
    p = tips_W - p_WO - hand.tip_radius * n  # R_WO = I: gravity is −z in O
    res = ik.solve_ik(model, p, n, np.array([0.0, 0.0, -1.0]), collision=False)
    assert res.success and res.solver == ik.REACH_SOLVER_NAME, res.reason
    _within_limits(hand, res.q)
    errs, att = independent_check(hand, res, p, n, np.array([0.0, 0.0, -1.0]))
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD


def _known_grasp(name):
    """tests/data/known_grasps.yaml's grasp of ``name``: (hand, box, model with the box, X_WO, fingers,
    p_OC, n_O, g_O)."""
    g = KNOWN_GRASPS[name]
    hand = load_hand(name)
    box = ik.CollisionGeometry.box(*g["box"])
    X_WO = _pose(g["X_WO"])
    fingers = list(g["contacts"])
    p = np.array([g["contacts"][f]["p_O"] for f in fingers], dtype=float)
    n = np.array([g["contacts"][f]["n_O"] for f in fingers], dtype=float)
    g_O = X_WO[:3, :3].T @ np.array([0.0, 0.0, -1.0])
    return hand, box, ik.get_hand_model(hand, box), X_WO, fingers, p, n, g_O


@pytest.mark.parametrize("pose_given", [True, False])
@pytest.mark.parametrize("name", ["panda", "trifinger"])
def test_fixed_base_hands_are_answered_clean(name, pose_given):
    """A known clean grasp of a box (tests/data/known_grasps.yaml). With the object's pose given, a
    fixed-base hand's answer comes from the Jacobian stage and keeps the pose; with it free, the object
    moves and stays above the floor. Either answer is clean and verified independently (coal distances,
    Pinocchio FK)."""
    hand, box, model, X_WO, fingers, p, n, g_O = _known_grasp(name)
    res = ik.solve_ik(model, p, n, g_O, X_WO_fixed=X_WO if pose_given else None, fingers=fingers)
    solvers = (ik.REACH_SOLVER_NAME,) if pose_given else ("SNOPT", "IPOPT", ik.REACH_SOLVER_NAME)
    assert res.success and res.collision_checked and res.solver in solvers, (res.solver, res.reason)
    if pose_given:
        np.testing.assert_allclose(res.X_WO, X_WO, atol=1e-9)
    else:  # the box's lowest point (its support along gravity) above the floor
        assert float(res.X_WO[2, 3]) - box.support(g_O) >= hand.floor - 1e-9
    (d_obj, link), d_self = _coal_distances(hand, model, res, box)
    assert d_obj >= -PENETRATION_TOLERANCE_M, link
    assert d_self >= -PENETRATION_TOLERANCE_M
    errs, att = independent_check(hand, res, p, n, g_O)
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD
    _within_limits(hand, res.q)


def test_a_penetrating_jacobian_answer_goes_to_the_collision_resolve(monkeypatch):
    """The box grasp of test_collision_free_grasp_of_a_box: the stage reaches the contacts with a link inside
    the box (coal agrees); that is no answer: with collision on, the push moves it out with the tips kept
    (coal and Pinocchio agree), and without the push the program's re-solve returns a clean one."""
    from handplan.robot.ik import _restarts

    hand, box, model, p, n, g = _box_grasp()
    free = ik.solve_ik(model, p, n, g, collision=False, restarts=3)  # the stage's starts only
    assert not free.success and free.solver == ik.REACH_SOLVER_NAME
    errs, _ = independent_check(hand, free, p, n, g)
    assert errs.max() <= ik.TIP_TOLERANCE_M  # it reached the contacts ...
    (d_obj, _), _ = _coal_distances(hand, model, free, box)
    assert d_obj < -ik.PENETRATION_TOLERANCE_M  # ... with a link inside the box
    pushed = ik.solve_ik(model, p, n, g, collision=True)
    assert pushed.success and pushed.solver == ik.REACH_SOLVER_NAME, pushed.reason  # the push's answer
    monkeypatch.setattr(_restarts, "PUSH_MAX_DEPTH_M", -1.0)  # no push: SNOPT's re-solve
    res = ik.solve_ik(model, p, n, g, collision=True)
    assert res.success and res.solver in ("SNOPT", "IPOPT"), res.reason
    for r in (pushed, res):
        (d_obj, link), d_self = _coal_distances(hand, model, r, box)
        assert d_obj >= -ik.PENETRATION_TOLERANCE_M, link
        assert d_self >= -ik.PENETRATION_TOLERANCE_M
        errs, att = independent_check(hand, r, p, n, g)
        assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD
        _within_limits(hand, r.q)


def test_the_resolve_cap_bounds_the_collision_resolves(monkeypatch):
    """The same box grasp without the push: its clean answer comes from a collision re-solve, so with no
    re-solve allowed (resolves=0) every configuration reached penetrates and the IK says so; with one it is
    solved clean (the search passes 1). A cap never turns a penetrating configuration into an answer."""
    from handplan.robot.ik import _restarts

    hand, box, model, p, n, g = _box_grasp()
    monkeypatch.setattr(_restarts, "PUSH_MAX_DEPTH_M", -1.0)
    calls = []
    real = _restarts._collision_solve
    monkeypatch.setattr(_restarts, "_collision_solve", lambda *a: calls.append(1) or real(*a))
    none = ik.solve_ik(model, p, n, g, collision=True, restarts=3, resolves=0)
    assert not calls and not none.success and "penetrates" in none.reason, none.reason
    one = ik.solve_ik(model, p, n, g, collision=True, restarts=3, resolves=1)
    assert len(calls) == 1 and one.success, one.reason
    (d_obj, link), d_self = _coal_distances(hand, model, one, box)
    assert d_obj >= -ik.PENETRATION_TOLERANCE_M and d_self >= -ik.PENETRATION_TOLERANCE_M, link
    errs, att = independent_check(hand, one, p, n, g)
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD


@pytest.mark.parametrize("name", ["allegro_right", "trifinger", "panda"])
def test_unreachable_target_falls_back_to_the_program_as_before(name, monkeypatch):
    """Out of reach, the stage finds nothing and the program's restarts run exactly as without the stage:
    the same configuration, reason and restart count as with the stage switched off (REACH_STARTS = 0)."""
    from handplan.robot.ik import _restarts

    hand = load_hand(name)
    model = ik.get_hand_model(hand)
    k = len(hand.fingers)
    p = np.zeros((k, 3))
    p[0] = [2.0, 0.0, 0.0]  # two contacts 2 m apart
    n = np.tile([0.0, 0.0, 1.0], (k, 1))
    g = np.array([0.0, 0.0, -1.0])
    res = ik.solve_ik(model, p, n, g, restarts=2, seed=4)
    monkeypatch.setattr(_restarts, "REACH_STARTS", 0)
    old = ik.solve_ik(model, p, n, g, restarts=2, seed=4)
    assert not res.success and res.solver in ("SNOPT", "IPOPT")
    assert res.q == old.q and res.reason == old.reason and res.restarts_used == old.restarts_used
    np.testing.assert_array_equal(res.tip_errors_m, old.tip_errors_m)
    np.testing.assert_array_equal(res.X_WO, old.X_WO)


def test_the_push_keeps_the_tips_and_never_goes_deeper(monkeypatch):
    """In a real search (Allegro, 6 cm cube), every penetrating stage answer that is pushed keeps its tips on
    their targets (Drake FK) and comes out no deeper (Drake's signed distances over every pair); most come out
    clean, which the SNOPT re-solve would otherwise have had to do."""
    from handplan.robot.ik import _restarts
    from handplan.run.search import search

    seen = []
    push = _restarts.push_out

    def observed(model, task, q):
        out = push(model, task, q)
        if out is not None:
            before = model.clearance(q, task.fingers, 0.0).depth_m
            after = model.clearance(out, task.fingers, 0.0).depth_m
            seen.append((before, after, _restarts._check(model, out, task).ok))
        return out

    monkeypatch.setattr(_restarts, "push_out", observed)
    r = search("allegro_right", {"shape": "box", "size": [0.06] * 3, "mass": 0.2}, mu=0.8, top=5, seed=0)
    assert len(r.grasps) == 5 and len(seen) >= 3
    assert all(ok for _, _, ok in seen)
    assert all(after <= before + 1e-9 for before, after, _ in seen)
    clean = [b for b, a, _ in seen if a <= ik.PENETRATION_TOLERANCE_M]
    assert len(clean) >= len(seen) / 2 and max(clean) > ik.PENETRATION_TOLERANCE_M


def _panda_free_object_solve(monkeypatch):
    """The Panda's known box grasp solved with the object free: (hand, box, model, p, g_O, result, task),
    the task as solve_ik handed it to the search (its bounds: the object above the floor)."""
    from handplan.robot.ik import solve as solve_module

    hand, box, model, _, fingers, p, n, g_O = _known_grasp("panda")
    seen = {}
    solve_clean = solve_module._solve_clean

    def keep_task(model_, task, x0, collision):
        seen["task"] = task
        return solve_clean(model_, task, x0, collision)

    monkeypatch.setattr(solve_module, "_solve_clean", keep_task)
    res = ik.solve_ik(model, p, n, g_O, fingers=fingers)
    assert res.success, res.reason
    return hand, box, model, p, g_O, res, seen["task"]


def test_the_check_holds_a_free_object_above_the_floor(monkeypatch):
    """A fixed-base hand's free object is bounded above the floor (its lowest point, at this attitude, on
    z = floor): the FK check that every answer passes rejects a configuration with the object moved below
    that bound, whatever the tips do, and accepts the answer itself."""
    from handplan.robot.ik import _task

    hand, box, model, p, g_O, res, task = _panda_free_object_solve(monkeypatch)
    iz = model.object_q[6]
    lowest = hand.floor + box.support(g_O)  # the box's lowest point at the floor
    assert task.lower[iz] == pytest.approx(max(lowest, float(np.max(p @ g_O)) + hand.floor))
    q = model.q_full(res.q)
    q[model.object_q[4:]] = res.X_WO[:3, 3]
    assert _task._check(model, q, task).ok
    below = q.copy()
    below[iz] = task.lower[iz] - 1e-3
    check = _task._check(model, below, task)
    assert check.joint_violation == pytest.approx(1e-3, rel=1e-6) and not check.ok


def test_a_clean_configuration_whose_tip_misses_is_passed_over(monkeypatch):
    """A clean configuration whose finger's own tip geometry does not touch the object is no answer: the
    search goes on to the next configuration (here the first clean one is reported as 2 mm off, the next
    as touching: the answer is another configuration, verified as any), and when every clean one misses,
    the result fails naming the finger."""
    from handplan.robot.ik import _restarts

    hand, box, model, X_WO, fingers, p, n, g_O = _known_grasp("allegro_right")
    plain = ik.solve_ik(model, p, n, g_O, X_WO_fixed=X_WO, fingers=fingers)
    assert plain.success, plain.reason
    measured = []
    real_gaps = _restarts.tip_gaps

    def first_misses(model_, q, fingers_, max_distance):
        gaps = real_gaps(model_, q, fingers_, max_distance)
        measured.append(q.copy())
        return gaps if len(measured) > 1 else {f: 2e-3 for f in gaps}

    monkeypatch.setattr(_restarts, "tip_gaps", first_misses)
    res = ik.solve_ik(model, p, n, g_O, X_WO_fixed=X_WO, fingers=fingers)
    assert res.success, res.reason
    assert len(measured) >= 2
    assert max(abs(res.q[j] - plain.q[j]) for j in plain.q) > 1e-6  # not the configuration passed over
    errs, att = independent_check(hand, res, p, n, g_O)
    assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD
    (d_obj, link), d_self = _coal_distances(hand, model, res, box)
    assert d_obj >= -PENETRATION_TOLERANCE_M and d_self >= -PENETRATION_TOLERANCE_M

    monkeypatch.setattr(_restarts, "tip_gaps", lambda m, q, f, d: {x: 2e-3 for x in f})
    from handplan.robot.ik import solve as solve_module

    monkeypatch.setattr(solve_module, "tip_gaps", lambda m, q, f, d: {x: 2e-3 for x in f})
    never = ik.solve_ik(model, p, n, g_O, X_WO_fixed=X_WO, fingers=fingers, restarts=2)
    assert not never.success and "own tip geometry does not touch the object" in never.reason


@pytest.mark.parametrize("name", ["panda", "ur5_allegro"])
def test_a_fixed_base_choosing_the_object_pose_starts_the_stage_at_its_nominal_posture(name):
    """A fixed-base hand with the object free: the Jacobian stage starts at the nominal posture whatever
    q_seed says (its answers from sampled configurations sat where the samples were, at the top of a
    Panda's reach), so two seeds the stage answers from give the same configuration; each answer is
    verified by Pinocchio FK, in its limits, the object above the floor."""
    hand = load_hand(name)
    model = ik.get_hand_model(hand)
    rng = np.random.default_rng(31)
    fingers = well_posed_fingers(hand)
    answered = 0
    for _ in range(6):
        p, n, g, _ = make_target(hand, rng, fingers)
        seeds = [random_clean_q(hand, rng) for _ in range(2)]
        res = [ik.solve_ik(model, p, n, g, fingers=fingers, q_seed=q) for q in seeds]
        for r in res:
            assert r.success, r.reason
            errs, att = independent_check(hand, r, p, n, g)
            assert errs.max() <= ik.TIP_TOLERANCE_M and att <= ik.ATTITUDE_TOLERANCE_RAD
            _within_limits(hand, r.q)
            if hand.floor is not None:
                assert float(r.X_WO[2, 3]) - float(np.max(p @ g)) >= hand.floor - 1e-9
        if all(r.solver == ik.REACH_SOLVER_NAME for r in res):
            answered += 1
            assert max(abs(res[0].q[j] - res[1].q[j]) for j in res[0].q) < 1e-9
            np.testing.assert_allclose(res[0].X_WO, res[1].X_WO, atol=1e-12)
    assert answered >= 1  # the stage answers some of them
