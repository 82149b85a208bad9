"""handplan: grasp planning for robot hands.

The object attitude that minimizes the contact forces (a closed form, or a search with friction cones),
Drake inverse kinematics that places the fingers, and Pinocchio torques that check the motors can hold it.

The statics core (``Grasp``, ``optimal_attitude``, …) imports only numpy. Everything that needs Drake,
Pinocchio or meshcat is imported on first use, so ``import handplan`` stays fast.
"""

from __future__ import annotations

import importlib
from typing import Any

from handplan.errors import GraspError, HandError, HandplanError, JobError, ObjectError, SimulationError
from handplan.statics import (
    AttitudeResult,
    Grasp,
    contact_force_cost,
    min_norm_forces,
    optimal_attitude,
    optimal_attitude_batch,
)

__version__ = "0.1.0"

# name -> module, imported lazily on first attribute access (keeps pydrake/pinocchio off the import path)
_LAZY = {
    "solve_contact_forces": "handplan.friction",
    "FrictionSolution": "handplan.friction",
    "load_hand": "handplan.hands",
    "hand_names": "handplan.hands",
    "Hand": "handplan.hands",
    "plan": "handplan.planner",
    "PlanResult": "handplan.results",
    "simulate": "handplan.simulation",
    "SimulationResult": "handplan.simulation",
}

__all__ = [
    "AttitudeResult",
    "Grasp",
    "GraspError",
    "HandError",
    "HandplanError",
    "JobError",
    "ObjectError",
    "SimulationError",
    "contact_force_cost",
    "min_norm_forces",
    "optimal_attitude",
    "optimal_attitude_batch",
]  # the lazy names are public too, but kept out of `import *` (it would import them all)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'handplan' has no attribute {name!r}")
