"""The plan results the viewer tests (test_scene, test_report, test_browser) draw: real plan() output."""

from __future__ import annotations

import functools

from handplan.results import PlanResult
from handplan.run.planner import plan

BOX = {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}
CONTACTS = {"thumb": [0.03, 0.0, 0.0], "index": [-0.03, 0.015, 0.0], "middle": [-0.03, -0.015, 0.0]}


@functools.cache
def allegro_box_result(mu: float | None = None) -> PlanResult:
    """The Allegro hand holding a 6 cm cube with thumb, index and middle, planned for real."""
    result = plan("allegro_right", BOX, CONTACTS, mu=mu)
    assert result.ok, f"the viewer tests' job no longer plans: {result.status}: {result.reason}"
    return result


@functools.cache
def panda_pinch_result() -> PlanResult:
    """The Panda's gripper pinching a 4 × 4 × 10 cm box (its visual meshes are DAE files)."""
    box = {"shape": "box", "size": [0.04, 0.04, 0.10], "mass": 0.3}
    result = plan("panda", box, {"left": [0.0, -0.02, 0.02], "right": [0.0, 0.02, 0.02]}, mu=0.8)
    assert result.ok, f"the viewer tests' Panda job no longer plans: {result.status}: {result.reason}"
    return result
