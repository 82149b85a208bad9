"""The attitude that minimizes the contact forces: the theorem alone, or the search with friction cones.

One small module above both :mod:`handplan.core.statics` (the closed form) and :mod:`handplan.core.friction`
(cones, push-only fingers), so that neither imports the other to dispatch.
"""

from __future__ import annotations

from typing import Any

from handplan.core.statics import AttitudeResult, Grasp, theorem_attitude
from handplan.errors import GraspError

__all__ = ["optimal_attitude"]


def optimal_attitude(grasp: Grasp, mu: float | None = None, **friction_options: Any) -> AttitudeResult:
    """The attitude that minimizes the contact forces.

    Args:
        grasp: contacts (and, for friction, outward normals n_O), mass [kg] and gravity [m/s²].
        mu: Coulomb friction coefficient [-]. None (default) gives the theorem alone
            (:func:`~handplan.core.statics.theorem_attitude`): gravity from the contact centroid through the
            COM, V* = (m g)²/n [N²], forces of any direction; its ``pushes`` says whether they push. A number
            searches the attitudes for the least cost with friction cones and push-only fingers
            (:func:`~handplan.core.friction.optimal_attitude_friction`), starting from the theorem's answer;
            0 means frictionless contacts (normal forces only).
        **friction_options: passed to :func:`~handplan.core.friction.optimal_attitude_friction` (e.g.
            ``max_normal_force`` [N]); refused without ``mu``.

    Returns:
        An :class:`~handplan.core.statics.AttitudeResult`.

    Raises:
        GraspError: friction options without ``mu``, or a malformed grasp.
    """
    if mu is not None:
        from handplan.core.friction import (
            optimal_attitude_friction,  # on first use: keeps import handplan light
        )

        return optimal_attitude_friction(grasp, mu, **friction_options)
    if friction_options:
        raise GraspError(f"options {sorted(friction_options)} apply only with friction (mu=...)")
    return theorem_attitude(grasp)
