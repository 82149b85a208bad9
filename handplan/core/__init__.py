"""The math core: numpy, scipy and numba; no Pinocchio or meshcat, and Drake only as pydrake.solvers (Clarabel, lazily).

- :mod:`~handplan.core.statics` — grasps, the closed-form optimal attitude (the theorem), batched (a package:
  grasp, theorem, orientation, batch);
- :mod:`~handplan.core.friction` — friction cones, the contact-force solve and the attitude search (a
  package: cones, solve, clarabel, solution, search, and the numba kernels);
- :mod:`~handplan.core.attitude` — ``optimal_attitude``: the theorem, or the search with friction;
- :mod:`~handplan.core.quality` — the Ferrari–Canny ε and the weight margin;
- :mod:`~handplan.core.paper` — the seed paper's cases and its errata, checked;
- :mod:`~handplan.core.sphere` — points on the sphere and circle, tangent bases (the direction searches' grids).
"""

from __future__ import annotations

from handplan._lazy import lazy_getattr

_NAMES = {
    **dict.fromkeys(
        (
            "AttitudeResult",
            "Grasp",
            "contact_force_cost",
            "min_norm_forces",
            "theorem_attitude",
            "optimal_attitude_batch",
            "rotation_gravity_down",
        ),
        "handplan.core.statics",
    ),
    **dict.fromkeys(
        ("FrictionSolution", "solve_contact_forces", "optimal_attitude_friction"), "handplan.core.friction"
    ),
    **dict.fromkeys(("epsilon_quality", "weight_margin"), "handplan.core.quality"),
    "optimal_attitude": "handplan.core.attitude",
}
__all__ = sorted(_NAMES)
__getattr__ = lazy_getattr(__name__, _NAMES)
