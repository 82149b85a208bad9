"""The ``handplan`` command (``handplan.run.cli:main``).

Exit codes: 0 the plan is ok; 3 a valid plan that failed (ik_failed, torque_exceeded,
friction_infeasible; a search that found no grasp); 2 invalid input, paths included (the message says
what and why; never a traceback);
1 an internal error (a bug, in one line; ``HANDPLAN_DEBUG=1`` shows the traceback); 130 interrupted.
``batch`` has its own (docs/batch.md): 0 complete, 1 jobs left without a line, 2, 130/143.
Commands that need no Drake or Pinocchio (``attitude``, ``hands``, ``paper``) do not import them.

The parts: :mod:`~handplan.run.cli._main` (the argument parser, ``main``: errors to exit codes),
:mod:`~handplan.run.cli._info` (attitude, hands, paper: no planning), :mod:`~handplan.run.cli._plan` (plan,
demo, batch, search), :mod:`~handplan.run.cli._result` (view, simulate: commands on a result.json) and
:mod:`~handplan.run.cli._exit_codes`.
"""

from __future__ import annotations

from handplan.run.cli._exit_codes import (
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_INVALID,
    EXIT_OK,
    EXIT_PLAN_FAILED,
)
from handplan.run.cli._main import DEBUG_ENV, build_parser, main
from handplan.run.cli._plan import DEMO_JOB

__all__ = [
    "DEBUG_ENV",
    "DEMO_JOB",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_INVALID",
    "EXIT_OK",
    "EXIT_PLAN_FAILED",
    "build_parser",
    "main",
]
