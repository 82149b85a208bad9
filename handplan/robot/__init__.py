"""The robot layer: hands and objects, and the Drake and Pinocchio adapters that move and load them.

- :mod:`~handplan.robot.hands` — hand specs and the registry (``robots/``);
- :mod:`~handplan.robot.objects` — object shapes: primitives and triangle meshes;
- :mod:`~handplan.robot.ik` — Drake inverse kinematics: fingertips on the contacts, no penetration (a package:
  geometry, model, cache, clearance, solve, result);
- :mod:`~handplan.robot.torques` — Pinocchio joint torques τ = g(q) + Σ Jᵢᵀ fᵢ against the limits;
- :mod:`~handplan.robot.disturbance` — the disturbance margin: the grasp resists a push in any direction.

Imports the core; never the layers above (physics, review, run).
"""

from __future__ import annotations

from handplan._lazy import lazy_getattr

_NAMES = {
    **dict.fromkeys(("Hand", "load_hand", "hand_names"), "handplan.robot.hands"),
    **dict.fromkeys(("Shape", "object_from_dict"), "handplan.robot.objects"),
    **dict.fromkeys(("DrakeHandModel", "IKResult", "get_hand_model", "solve_ik"), "handplan.robot.ik"),
    **dict.fromkeys(("TorqueResult", "hold_torques"), "handplan.robot.torques"),
    **dict.fromkeys(("DisturbanceCheck", "check_disturbance"), "handplan.robot.disturbance"),
}
__all__ = sorted(_NAMES)
__getattr__ = lazy_getattr(__name__, _NAMES)
