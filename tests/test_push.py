"""The collision push (handplan.robot.ik._push): penetrating Jacobian-stage answers of real searches, pushed out.

Each case is a configuration the stage reached in an Allegro search of a 6 cm cube with a link inside the
cube (Drake's clearance, as the search measured it); the push's answer is checked by Pinocchio forward
kinematics and coal distances, independently of the Drake model that the push and its caller use.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest
from penetration import PENETRATION_TOLERANCE_M, coal_hand, object_shape

from handplan.robot import ik, torques
from handplan.robot.ik import _push, _restarts
from handplan.robot.ik._task import _check
from handplan.run.search import search

CUBE = {"shape": "box", "size": [0.06] * 3, "mass": 0.2}
SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def allegro_pushes():
    """(model, task, q) of every push in Allegro cube searches (seeds SEEDS, 5 grasps each)."""
    cases = []
    real = _restarts.push_out

    def observed(model, task, q):
        cases.append((model, task, q.copy()))
        return real(model, task, q)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(_restarts, "push_out", observed)
        for seed in SEEDS:
            search("allegro_right", CUBE, mu=0.8, top=5, seed=seed)
    return cases


def _independent(model, task, q):
    """(largest tip-centre error in O [m] by Pinocchio FK, smallest hand–cube distance [m] and link by coal)."""
    hand = model.hand
    X_WB = model.pose_in_world(q, model.base_frame)
    X_WO = model.pose_in_world(q, model.object_frame)
    pm = torques.get_pinocchio_model(hand)
    pin.framesForwardKinematics(pm.model, pm.data, pm.q_vector(model.q_dict(q), X_WB))
    tips_W = np.array([pm.data.oMf[pm.tip_frame_ids[f]].translation for f in task.fingers])
    tips_O = (tips_W - X_WO[:3, 3]) @ X_WO[:3, :3]
    ch = coal_hand(hand.name)
    shape, X_OG = object_shape(CUBE)
    X_WG = X_WO @ X_OG
    d = ch.object_distances(
        ch.q_vector(model.q_dict(q), X_WB), X_WB, shape, coal.Transform3s(X_WG[:3, :3], X_WG[:3, 3])
    )
    return float(np.linalg.norm(tips_O - task.tips, axis=1).max()), min(d)


def test_the_push_brings_the_allegros_penetrating_answers_out_with_the_tips_on_their_targets(allegro_pushes):
    """The stage's answers that a search pushes have a link 0.5–5 mm inside the cube (a distal link beside
    its own tip sphere, typically). The push brings nearly all of them out (coal finds no hand geometry
    deeper than the tolerance) with every tip centre on its target (Pinocchio FK); the push with one
    witness row per pair that it replaced brought out about 70 % (36 of 51 pushes of three 20-grasp
    searches). Whatever it returns keeps the tips and is no deeper than it came."""
    assert len(allegro_pushes) >= 8
    clean, failed = 0, []
    for model, task, q in allegro_pushes:
        before = model.clearance(q, task.fingers).depth_m
        assert PENETRATION_TOLERANCE_M < before <= _push.PUSH_MAX_DEPTH_M  # what the search pushes
        out = _push.push_out(model, task, q)
        assert out is not None
        check = _check(model, out, task)  # Drake FK, as the caller verifies
        tip_error, (distance, link) = _independent(model, task, out)
        assert check.ok and tip_error <= ik.TIP_TOLERANCE_M, (check, tip_error)
        assert -distance <= before + 1e-6, (link, distance, before)  # never deeper than it came
        after = model.clearance(out, task.fingers).depth_m
        assert after == pytest.approx(-distance, abs=1e-6)  # coal and Drake agree on the depth
        if after <= PENETRATION_TOLERANCE_M:
            clean += 1
        else:
            failed.append(f"{link} {-distance * 1e3:.2f} mm (from {before * 1e3:.2f} mm)")
    assert clean >= 0.9 * len(allegro_pushes), failed


@pytest.mark.parametrize("seed", range(6))
def test_the_least_distance_step_is_the_programs_optimum(seed):
    """Δ minimizes f(Δ) = |w ∘ Δ|² + Σ_i max(0, h_i − G_i Δ)² / s_i² subject to A Δ = b (the program the
    step solves, with its slacks at their optimum): A Δ = b holds, and f does not decrease along any
    direction that keeps A Δ = b. f is convex, so that is its minimum."""
    rng = np.random.default_rng(seed)
    N, e, m = 22, 9, 14
    A, b = rng.normal(size=(e, N)), rng.normal(size=e) * 1e-3
    G, h = rng.normal(size=(m, N)), rng.normal(size=m) * 3e-3
    slack = rng.choice([1e-4, 1e-3, 3e-3], size=m)
    w = rng.uniform(0.5, 10.0, size=N)

    def f(x):
        return float(np.sum((w * x) ** 2) + np.sum((np.maximum(h - G @ x, 0.0) / slack) ** 2))

    x = _push._least_distance_step(A, b, G, h, slack, w)
    np.testing.assert_allclose(A @ x, b, atol=1e-12)
    null = np.linalg.svd(A)[2][e:]  # (N − e, N): the directions that keep A Δ = b
    fx = f(x)
    for _ in range(200):
        d = rng.normal(size=null.shape[0]) @ null
        for t in (1e-2, 1e-4, 1e-6):
            assert f(x + t * d) >= fx - 1e-9 * max(fx, 1.0)
