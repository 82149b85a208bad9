"""Test settings shared by every test module, and the physical check of every ok plan."""

from __future__ import annotations

import functools
import os

from hypothesis import settings
from physical_checks import check_plan_forces

import handplan.planner

# CI runs a fixed sequence of examples (a red CI must be reproducible, not an unlucky draw); a local run
# explores new ones each time, and hypothesis keeps any failure it finds in .hypothesis/ for the next run.
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

# Every ok result that plan() returns in this test process (directly, through plan_job, the CLI's main or
# handplan.plan) is checked against what an ok promises: forces that push, inside their cones and caps, in
# equilibrium (tests/physical_checks.py). conftest runs before the test modules import plan, so they bind
# the checked one. The planner itself runs unchanged.
_plan = handplan.planner.plan


@functools.wraps(_plan)
def _checked_plan(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
    result = _plan(*args, **kwargs)
    check_plan_forces(result)
    return result


handplan.planner.plan = _checked_plan
