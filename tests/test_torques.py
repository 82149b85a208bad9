"""Joint torques by Pinocchio: agreement with Drake, virtual work, wrist equilibrium, limits."""

from __future__ import annotations

import gc
import os
import weakref

import numpy as np
import pinocchio as pin
import pytest
import yaml

from handplan.robot import ik, torques
from handplan.robot.hands import hand_names, load_hand

HANDS = hand_names()


def _random_state(name, rng):
    """A random in-limit configuration (and palm pose for a floating hand) on the Drake model."""
    hand = load_hand(name)
    m = ik.get_hand_model(hand)
    q = m.q_nominal.copy()
    q[m.hand_q] = rng.uniform(m.q_lower[m.hand_q], m.q_upper[m.hand_q])
    if hand.floating:
        z = rng.normal(size=4)
        q[m.base_q[:4]] = z / np.linalg.norm(z)
        q[m.base_q[4:]] = rng.normal(size=3) * 0.2
    X_WB = m.pose_in_world(q, m.base_body.body_frame()) if hand.floating else np.asarray(hand.X_WB)
    return hand, m, q, m.q_dict(q), X_WB


@pytest.mark.parametrize("name", HANDS)
def test_matches_drake_gravity_and_jacobians(name):
    from pydrake.multibody.tree import JacobianWrtVariable

    rng = np.random.default_rng(7)
    for _ in range(3):
        hand, m, q, qd, X_WB = _random_state(name, rng)
        n = len(hand.fingers)
        f_W = rng.normal(size=(n, 3)) * 5.0
        p_TC = rng.normal(size=(n, 3)) * 0.01
        res = torques.hold_torques(hand, qd, X_WB, f_W, p_TC)
        plant, ctx = m.plant, m.plant_context
        m.set_q(q)
        tau = -plant.CalcGravityGeneralizedForces(ctx)
        W = plant.world_frame()
        for i, f in enumerate(hand.fingers):
            J = plant.CalcJacobianTranslationalVelocity(
                ctx, JacobianWrtVariable.kV, m.tip_frames[f], p_TC[i], W, W
            )
            tau = tau + J.T @ f_W[i]
        assert set(res.joints) == set(m.joint_names)
        for j in res.joints:
            expected = tau[plant.GetJointByName(j).velocity_start()]
            assert abs(res.torque[j] - expected) <= 1e-9 * max(1.0, abs(expected)), j
        if hand.floating:
            v0 = m.base_body.floating_velocities_start_in_v()  # Drake: [moment; force] in W about B
            np.testing.assert_allclose(res.wrist_wrench_W[:3], tau[v0 + 3 : v0 + 6], atol=1e-9)
            np.testing.assert_allclose(res.wrist_wrench_W[3:], tau[v0 : v0 + 3], atol=1e-9)
        else:
            assert res.wrist_wrench_W is None


def _drake_gravity_and_jacobians(hand, m, q, p_TC):
    """Drake's gravity torques g(q) (nv,) and each finger's translational Jacobian at p_TC (3, nv), in W."""
    from pydrake.multibody.tree import JacobianWrtVariable

    plant, ctx = m.plant, m.plant_context
    m.set_q(q)
    W = plant.world_frame()
    Js = [
        plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, m.tip_frames[f], p_TC[i], W, W)
        for i, f in enumerate(hand.fingers)
    ]
    return -plant.CalcGravityGeneralizedForces(ctx), Js


@pytest.mark.parametrize("name", ["allegro_right", "panda", "ability_left"])
def test_many_force_sets_match_drake_one_by_one(name):
    """hold_torques_many (the disturbance check's 26 pushes on one configuration): each set's torques are
    Drake's g(q) + Σ J_iᵀ f_i for that set, actuator sums included."""
    rng = np.random.default_rng(5)
    hand, m, q, qd, X_WB = _random_state(name, rng)
    n = len(hand.fingers)
    F = rng.normal(size=(4, n, 3)) * 3.0
    p_TC = rng.normal(size=(n, 3)) * 0.01
    many = torques.hold_torques_many(hand, qd, X_WB, F, p_TC)
    plant = m.plant
    g, Js = _drake_gravity_and_jacobians(hand, m, q, p_TC)
    assert len(many) == len(F)
    for res, f_W in zip(many, F, strict=True):
        tau = g + sum(J.T @ f for J, f in zip(Js, f_W, strict=True))
        for j in res.joints:
            expected = tau[plant.GetJointByName(j).velocity_start()]
            assert abs(res.torque[j] - expected) <= 1e-9 * max(1.0, abs(expected)), j
        one = torques.hold_torques(hand, qd, X_WB, f_W, p_TC)
        assert res.actuator_torque == pytest.approx(one.actuator_torque, rel=1e-12, abs=1e-12)
        assert res.within_limits == one.within_limits


@pytest.mark.parametrize("name", ["allegro_right", "panda", "ability_left"])
def test_actuator_loads_are_drakes_torques_summed_over_mimic_followers(name):
    """actuator_loads_many (the search's torque screen and the disturbance check): each actuator carries
    Drake's g(q) + Σ J_iᵀ f_i at its joint plus k times its mimic followers'; usage against the summed
    limits, as hold_torques reports it (the Panda's and the Ability's mimic joints)."""
    rng = np.random.default_rng(11)
    hand, m, q, qd, X_WB = _random_state(name, rng)
    n = len(hand.fingers)
    F = rng.normal(size=(5, n, 3)) * 2.0
    p_TC = rng.normal(size=(n, 3)) * 0.01
    overrides = {hand.joint_names[0]: 0.05}
    loads = torques.actuator_loads_many(hand, qd, X_WB, F, p_TC, effort_limits=overrides)
    plant = m.plant
    g, Js = _drake_gravity_and_jacobians(hand, m, q, p_TC)
    followers = {}
    for j in hand.joints:
        if j.mimic is not None:
            followers.setdefault(j.mimic, []).append((j.name, float(j.multiplier)))
    pm = torques.get_pinocchio_model(hand)
    limit = dict(pm.limits) | overrides
    assert set(loads.actuators) == set(hand.joint_names) - {f for fs in followers.values() for f, _ in fs}
    for r, f_W in enumerate(F):
        tau = g + sum(J.T @ f for J, f in zip(Js, f_W, strict=True))
        v = {j: tau[plant.GetJointByName(j).velocity_start()] for j in hand.joint_names}
        for c, a in enumerate(loads.actuators):
            expected = v[a] + sum(k * v[f] for f, k in followers.get(a, ()))
            assert loads.torque[r, c] == pytest.approx(expected, rel=1e-9, abs=1e-9), a
            lim = limit[a] + sum(abs(k) * limit[f] for f, k in followers.get(a, ()))
            assert loads.limit[c] == pytest.approx(lim)
            assert loads.usage[r, c] == pytest.approx(abs(expected) / lim, rel=1e-9)
        one = torques.hold_torques(hand, qd, X_WB, f_W, p_TC, effort_limits=overrides)
        assert loads.max_usage[r] == pytest.approx(one.max_usage, rel=1e-12)
        assert bool(loads.within_limits[r]) == one.within_limits


def _potential_and_points(pm, qv, fingers, p_TC, gravity):
    """Gravity potential energy [J] and contact points in W [m] by forward kinematics (no Jacobians)."""
    com = pin.centerOfMass(pm.model, pm.data, qv)
    U = pin.computeTotalMass(pm.model) * gravity * com[2]
    pin.framesForwardKinematics(pm.model, pm.data, qv)
    pts = np.array([pm.data.oMf[pm.tip_frame_ids[f]].act(p_TC[i]) for i, f in enumerate(fingers)])
    return U, pts


@pytest.mark.parametrize("name", HANDS)
def test_virtual_work_finite_differences(name):
    """τ·δq = δU_gravity + Σ f_i·δp_Ci for a small joint perturbation δq (central differences)."""
    rng = np.random.default_rng(11)
    hand, _, _, qd, X_WB = _random_state(name, rng)
    n = len(hand.fingers)
    f_W = rng.normal(size=(n, 3)) * 3.0
    p_TC = rng.normal(size=(n, 3)) * 0.01
    res = torques.hold_torques(hand, qd, X_WB, f_W, p_TC)
    pm = torques.get_pinocchio_model(hand)
    h = 1e-6
    for _ in range(3):
        dq = dict(zip(res.joints, rng.normal(size=len(res.joints)), strict=True))
        qp = pm.q_vector({j: qd[j] + h * dq[j] for j in res.joints}, X_WB)
        qm = pm.q_vector({j: qd[j] - h * dq[j] for j in res.joints}, X_WB)
        Up, Pp = _potential_and_points(pm, qp, hand.fingers, p_TC, 9.81)
        Um, Pm = _potential_and_points(pm, qm, hand.fingers, p_TC, 9.81)
        work = (Up - Um) / (2 * h) + float(np.sum(f_W * (Pp - Pm))) / (2 * h)
        predicted = sum(res.torque[j] * dq[j] for j in res.joints)
        assert abs(work - predicted) <= 1e-6 * max(1.0, abs(predicted))


def test_floating_wrist_wrench_balances_the_hand():
    """Wrist force = hand weight (up) + Σ f_i; moment about B = (c − p_B) × M g ẑ + Σ (p_Ci − p_B) × f_i."""
    rng = np.random.default_rng(3)
    hand, _, _, qd, X_WB = _random_state("allegro_right", rng)
    f_W = rng.normal(size=(4, 3))
    p_TC = rng.normal(size=(4, 3)) * 0.01
    res = torques.hold_torques(hand, qd, X_WB, f_W, p_TC)
    pm = torques.get_pinocchio_model(hand)
    qv = pm.q_vector(qd, X_WB)
    M = pin.computeTotalMass(pm.model)
    c = pin.centerOfMass(pm.model, pm.data, qv)
    _, pts = _potential_and_points(pm, qv, hand.fingers, p_TC, 9.81)
    weight = np.array([0.0, 0.0, M * 9.81])
    p_B = X_WB[:3, 3]
    np.testing.assert_allclose(res.wrist_wrench_W[:3], weight + f_W.sum(axis=0), atol=1e-9)
    moment = np.cross(c - p_B, weight) + np.cross(pts - p_B, f_W).sum(axis=0)
    np.testing.assert_allclose(res.wrist_wrench_W[3:], moment, atol=1e-9)
    np.testing.assert_allclose(res.wrist_gravity_W, np.r_[weight, np.cross(c - p_B, weight)], atol=1e-9)


@pytest.mark.parametrize("name", HANDS)
def test_zero_forces_and_zero_gravity_give_zero(name):
    rng = np.random.default_rng(5)
    hand, _, _, qd, X_WB = _random_state(name, rng)
    n = len(hand.fingers)
    res = torques.hold_torques(hand, qd, X_WB, np.zeros((n, 3)), rng.normal(size=(n, 3)) * 0.01, gravity=0.0)
    assert max(abs(t) for t in res.torque.values()) < 1e-12
    assert res.within_limits
    # gravity only: the contact part is zero, so τ is g(q) exactly
    res_g = torques.hold_torques(hand, qd, X_WB, np.zeros((n, 3)), np.zeros((n, 3)))
    assert res_g.torque == res_g.g_q
    assert max(abs(t) for t in res_g.torque.values()) > 1e-6  # the links have mass


def test_usage_margin_and_limits_are_consistent():
    rng = np.random.default_rng(9)
    hand, _, _, qd, X_WB = _random_state("trifinger", rng)
    for scale in (0.1, 100.0):
        res = torques.hold_torques(hand, qd, X_WB, rng.normal(size=(3, 3)) * scale, np.zeros((3, 3)))
        for j in res.joints:
            assert res.margin[j] == pytest.approx(res.limit[j] - abs(res.torque[j]))
            assert res.usage[j] == pytest.approx(abs(res.torque[j]) / res.limit[j])
        assert res.worst_joint == max(res.joints, key=res.usage.get)
        assert res.within_limits == all(u <= 1.0 for u in res.usage.values())
    assert not res.within_limits  # 100 N at a fingertip is far beyond 0.36 N·m motors


def test_limit_overrides_are_honoured():
    hand = load_hand("trifinger")
    pm = torques.get_pinocchio_model(hand)
    assert all(v == pytest.approx(1000.0) for v in pm.urdf_effort.values())  # the URDF's placeholder
    res = torques.hold_torques(hand, {}, hand.X_WB, np.zeros((3, 3)), np.zeros((3, 3)))
    assert all(res.limit[j] == pytest.approx(hand.effort_limit(j)) for j in res.joints)
    assert all(res.limit[j] == pytest.approx(0.36) for j in res.joints)


def test_contact_points_in_tips_are_minus_r_n():
    rng = np.random.default_rng(2)
    hand, _, _, qd, X_WB = _random_state("allegro_right", rng)
    n_W = rng.normal(size=(4, 3))
    n_W /= np.linalg.norm(n_W, axis=1)[:, None]
    p_TC = torques.contact_points_in_tips(hand, qd, X_WB, n_W)
    pm = torques.get_pinocchio_model(hand)
    pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(qd, X_WB))
    for i, f in enumerate(hand.fingers):
        X = pm.data.oMf[pm.tip_frame_ids[f]]
        np.testing.assert_allclose(X.act(p_TC[i]) - X.translation, -hand.tip_radius * n_W[i], atol=1e-12)


def test_bad_input_raises():
    from handplan.errors import GraspError, HandError

    hand = load_hand("allegro_right")
    with pytest.raises(GraspError, match="shape"):
        torques.hold_torques(hand, {}, hand.X_WB, np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(GraspError, match="pinky"):
        torques.hold_torques(hand, {}, hand.X_WB, np.zeros((1, 3)), np.zeros((1, 3)), fingers=["pinky"])
    with pytest.raises(HandError, match="joint_99"):
        torques.hold_torques(hand, {"joint_99": 0.0}, hand.X_WB, np.zeros((1, 3)), np.zeros((1, 3)))


FINGER_EDU = "package://example-robot-data/robots/finger_edu_description/robots/finger_edu.urdf"


def one_finger_spec(path, tip_radius: float = 0.0095, effort: float = 0.36):
    spec = {
        "name": "one_finger",
        "urdf": FINGER_EDU,
        "base": "fixed",
        "tip_radius": tip_radius,
        "fingers": {"f": "finger_tip_link"},
        "effort_limits": {"default": effort},
    }
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def test_a_reloaded_hand_reuses_its_model_and_an_edited_one_gets_its_own(tmp_path):
    spec = one_finger_spec(tmp_path / "hand.yaml")
    a = load_hand(spec)
    pm = torques.get_pinocchio_model(a)
    st = spec.stat()
    os.utime(spec, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))  # touched: a new Hand, the same hand
    b = load_hand(spec)
    assert b is not a and torques.get_pinocchio_model(b) is pm
    c = load_hand(one_finger_spec(spec, effort=0.5))  # edited: another hand, another model
    pc = torques.get_pinocchio_model(c)
    assert pc is not pm and pc.hand is c
    assert all(v == pytest.approx(0.5) for v in pc.limits.values())
    assert all(v == pytest.approx(0.36) for v in pm.limits.values())


def test_the_model_cache_is_bounded(tmp_path):
    # A batch over many hand specs must not keep every model: the least recently used are dropped.
    size = torques.PINOCCHIO_CACHE_SIZE
    hands = [
        load_hand(one_finger_spec(tmp_path / f"h{k}.yaml", tip_radius=0.001 * (k + 1)))
        for k in range(size + 1)
    ]
    first = weakref.ref(torques.get_pinocchio_model(hands[0]))
    for hand in hands[1:]:
        torques.get_pinocchio_model(hand)
    gc.collect()
    assert first() is None
    assert torques.get_pinocchio_model(hands[-1]).hand is hands[-1]
