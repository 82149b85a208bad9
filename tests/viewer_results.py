"""The plan results the viewer tests (test_scene, test_report, test_browser) draw: real plan() output."""

from __future__ import annotations

import functools

from handplan.planner import plan
from handplan.results import PlanResult

BOX = {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}
CONTACTS = {"thumb": [0.03, 0.0, 0.0], "index": [-0.03, 0.015, 0.0], "middle": [-0.03, -0.015, 0.0]}


@functools.cache
def allegro_box_result(mu: float | None = None) -> PlanResult:
    """The Allegro hand holding a 6 cm cube with thumb, index and middle, planned for real."""
    result = plan("allegro_right", BOX, CONTACTS, mu=mu)
    assert result.ok, f"the viewer tests' job no longer plans: {result.status}: {result.reason}"
    return result
