"""Statics of a grasped rigid object and the attitude that minimizes its contact forces (the theorem).

The pure-numpy core of handplan: no Drake, Pinocchio or meshcat. Frames and signs (docs/conventions.md):
the object frame O has its origin at the centre of mass (COM); contact points ``p_OC`` and the gravity
direction ``g_O`` are expressed in O; ``f_O[i]`` is the force finger i applies *on* the object.

The least-norm forces that hold the object at gravity direction ĝ are f_i = F/n + λ_τ × q_i (F = −m g ĝ,
q_i = p_i − c about the contact centroid c, λ_τ the multiplier of the moment balance), and their cost
V = Σ‖f_i‖² ≥ (m g)²/n, with equality exactly when gravity points from the centroid through the COM
(docs/theory.md §2–3).

One concept a module:

- :mod:`~handplan.core.statics.grasp` — :class:`Grasp` (contacts and normals in O, validated),
  :func:`grasp_matrix`, :func:`unit_gravity_dir`, the tolerances;
- :mod:`~handplan.core.statics.theorem` — the minimum-norm forces and their cost, the checks of a force
  system (equilibrium residual, normal forces, pushes, in cones), the theorem's direction and
  :class:`AttitudeResult`;
- :mod:`~handplan.core.statics.orientation` — ĝ as an attitude: R_WO with gravity down, the paper's angles;
- :mod:`~handplan.core.statics.batch` — the theorem and the minimum-norm forces for B grasps at once.
"""

from __future__ import annotations

from handplan.core.statics.batch import (
    BatchAttitude,
    contact_force_cost_batch,
    min_norm_forces_batch,
    optimal_attitude_batch,
)
from handplan.core.statics.grasp import (
    DEFAULT_GRAVITY,
    EQUILIBRIUM_TOL,
    Grasp,
    check_positive,
    grasp_matrix,
    unit_gravity_dir,
)
from handplan.core.statics.orientation import gravity_dir_from_angles, paper_angles, rotation_gravity_down
from handplan.core.statics.theorem import (
    AttitudeResult,
    contact_force_cost,
    equilibrium_residual,
    forces_in_cones,
    forces_push,
    min_norm_forces,
    normal_forces,
    theorem_attitude,
    theorem_gravity_dir,
)

__all__ = [
    "DEFAULT_GRAVITY",
    "EQUILIBRIUM_TOL",
    "AttitudeResult",
    "BatchAttitude",
    "Grasp",
    "check_positive",
    "contact_force_cost",
    "contact_force_cost_batch",
    "equilibrium_residual",
    "forces_in_cones",
    "forces_push",
    "grasp_matrix",
    "gravity_dir_from_angles",
    "min_norm_forces",
    "min_norm_forces_batch",
    "normal_forces",
    "optimal_attitude_batch",
    "paper_angles",
    "rotation_gravity_down",
    "theorem_attitude",
    "theorem_gravity_dir",
    "unit_gravity_dir",
]
