"""The clearance's box bounds: below Drake's signed distances, and the nearest-first search finds its minima."""

from __future__ import annotations

import math

import numpy as np
import pytest

from handplan.robot import ik
from handplan.robot.hands import hand_names, load_hand
from handplan.robot.ik import _pair_bounds

HANDS = hand_names()
OBJECTS = {
    "box": ik.CollisionGeometry.box(0.04, 0.05, 0.06),
    "cylinder": ik.CollisionGeometry.cylinder(0.02, 0.08),
    "convex": ik.CollisionGeometry.convex(np.random.default_rng(1).normal(size=(30, 3)) * 0.02),
}


def _configurations(model, rng, count):
    """Random in-limit joints (mimic joints follow), the object at a random attitude among the fingertips:
    many of them put links inside each other and the object inside the hand."""
    out = []
    for _ in range(count):
        q = model.q_nominal.copy()
        q[model.hand_q] = rng.uniform(np.maximum(model.hand_lower, -3.0), np.minimum(model.hand_upper, 3.0))
        for i, m, mult, off in model.mimic:
            q[i] = mult * q[m] + off
        tips = np.array([model.tip_positions_W(q, f) for f in model.hand.fingers])
        w = rng.normal(size=4)
        q[model.object_q[:4]] = w / np.linalg.norm(w)
        q[model.object_q[4:]] = tips.mean(axis=0) + 0.01 * rng.normal(size=3)
        out.append(q)
    return out


@pytest.mark.parametrize("name", HANDS)
def test_every_hand_gets_bounds_whose_kinematics_agree_with_drake(name):
    """The stage's kinematics of the hand's tree places every geometry where Drake does (checked when made)."""
    for geometry in (None, OBJECTS["box"]):
        assert _pair_bounds.pair_bounds(ik.get_hand_model(load_hand(name), geometry)) is not None


@pytest.mark.parametrize("name", HANDS)
def test_box_bounds_never_exceed_drakes_signed_distances(name):
    """Every measured pair's bound is at most Drake's signed distance, penetrating pairs included."""
    model = ik.get_hand_model(load_hand(name), OBJECTS["box"])
    pb = _pair_bounds.pair_bounds(model)
    inside = 0
    for q in _configurations(model, np.random.default_rng(3), 8):
        bounds = pb.lower_bounds(model, q)
        model.set_q(q)
        query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
        for (a, b), bound in zip(pb.pairs, bounds, strict=True):
            d = query.ComputeSignedDistancePairClosestPoints(a, b).distance
            assert bound <= d + 1e-9, (model.geometry_link[a], model.geometry_link[b], bound, d)
            inside += d < 0.0
    assert inside > 0  # premise: penetrating pairs were among them


@pytest.mark.parametrize("name", HANDS)
@pytest.mark.parametrize("kind", [None, *OBJECTS])
def test_clearance_minima_equal_those_of_every_pair(name, kind, monkeypatch):
    """The nearest-first search reports what Drake's query of every pair gives: each kind's smallest
    distance and its pair, for the near pairs, a penetration check and all pairs, any contacting fingers."""
    model = ik.get_hand_model(load_hand(name), None if kind is None else OBJECTS[kind])
    fingers_sets = (model.hand.fingers, model.hand.fingers[:2], ())
    searched = []
    for q in _configurations(model, np.random.default_rng(5), 6):
        for fingers in fingers_sets:
            for max_distance in (0.0, 0.02, math.inf):
                searched.append(model.clearance(q, fingers, max_distance))
    monkeypatch.setattr(_pair_bounds, "pair_bounds", lambda model: None)  # every pair, from Drake's query
    every = [
        model.clearance(q, fingers, max_distance)
        for q in _configurations(model, np.random.default_rng(5), 6)
        for fingers in fingers_sets
        for max_distance in (0.0, 0.02, math.inf)
    ]
    assert [repr(c) for c in searched] == [repr(c) for c in every]  # repr: NaN compares equal
    assert kind is None or any(not c.clean for c in every)  # premise: the object is inside the hand in some
