"""What a contact-force solve returns: :class:`FrictionSolution`, built from a solver's raw answer.

The solvers (:mod:`~handplan.core.friction.solve`'s dual Newton, :mod:`~handplan.core.friction.clarabel`)
answer in contact coordinates and units of the weight (:class:`RawSolution`); :func:`package_solution` turns
that into forces in O [N], their normal and friction parts, the friction use and the equilibrium residual.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handplan.core._arrays import readonly
from handplan.core.friction.cones import ConeProblem

__all__ = ["FrictionSolution", "RawSolution", "package_solution"]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class RawSolution:
    """A solver's answer in the scaled problem (:class:`~handplan.core.friction.cones.ConeProblem`).

    Attributes:
        status: "optimal", "infeasible" or "failed".
        x: (n, d) contact-frame forces in units of m g (None unless optimal).
        lam: (m,) dual multiplier of the scaled equilibrium (the unit Farkas direction when infeasible), or
            None (Clarabel gives none).
        iterations: Newton iterations (−1 for Clarabel).
        reason: why no forces exist, or why the solver failed (None when optimal).
    """

    status: str
    x: Array | None
    lam: Array | None
    iterations: int
    reason: str | None = None


@dataclass(frozen=True)
class FrictionSolution:
    """Contact forces with Coulomb friction at one gravity direction.

    Attributes:
        feasible: True when forces inside the cones (and below the caps) hold the object.
        forces: (n, d) forces f_O [N] the fingers apply on the object, in O (NaN when infeasible).
        normal_forces: (n,) f_n,i = −f_i·n_i ≥ 0 [N] (NaN when infeasible).
        tangential_forces: (n, d) the friction part f_i + f_n,i n_i [N] as vectors in O, perpendicular to
            n_i; its norms are the friction magnitudes (NaN when infeasible).
        friction_use: (n,) ‖f_t,i‖ / (μ f_n,i) ∈ [0, 1]: 1 means the contact is about to slip; 0 where
            the contact carries no force or μ = 0 (NaN when infeasible).
        cost: Σ‖f_i‖² [N²] (inf when infeasible).
        reason: why no forces exist (None when feasible).
        solver: which solver produced the answer: ``dual_newton``, ``clarabel``, or
            ``clarabel (fallback: …)`` when the Newton method did not converge; ``farthest_ascent`` for an
            attitude optimum at the edge of the feasible attitudes, where only the ascent's forces exist.
        gravity_dir_O: (d,) unit gravity direction in O.
        mu: the friction coefficient.
        max_normal_force: (n,) caps [N], or None.
        min_normal_force: (n,) least normal forces [N] (the shifted cones), or None.
        iterations: Newton iterations (−1 for Clarabel).
        residual: ‖net wrench‖ [N; N·m] of forces and weight (NaN when infeasible).
    """

    feasible: bool
    forces: Array
    normal_forces: Array
    tangential_forces: Array
    friction_use: Array
    cost: float
    reason: str | None
    solver: str
    gravity_dir_O: Array
    mu: float
    max_normal_force: Array | None
    iterations: int
    residual: float
    dual: Array | None = field(default=None, repr=False)  # (m,) scaled multiplier (internal: ∂cost/∂ĝ)
    min_normal_force: Array | None = None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (arrays as lists, None where infeasible)."""

        def arr(a: Array) -> list[Any] | None:
            return a.tolist() if self.feasible else None

        return {
            "feasible": self.feasible,
            "forces_O_N": arr(self.forces),
            "normal_forces_N": arr(self.normal_forces),
            "tangential_forces_O_N": arr(self.tangential_forces),
            "friction_use": arr(self.friction_use),
            "cost_N2": self.cost if self.feasible else None,
            "reason": self.reason,
            "solver": self.solver,
            "gravity_dir_O": self.gravity_dir_O.tolist(),
            "mu": self.mu,
            "max_normal_force_N": None if self.max_normal_force is None else self.max_normal_force.tolist(),
            "min_normal_force_N": None if self.min_normal_force is None else self.min_normal_force.tolist(),
            "iterations": self.iterations,
            "residual": self.residual if self.feasible else None,
        }


def package_solution(prob: ConeProblem, g: Array, raw: RawSolution, solver: str) -> FrictionSolution:
    """The :class:`FrictionSolution` of ``raw`` at unit gravity direction g (d,), naming ``solver``."""
    grasp = prob.grasp
    n, d = grasp.n, grasp.dim
    caps = None if prob.caps is None else readonly(prob.caps)
    least = None if prob.least is None else readonly(prob.least)
    if raw.status != "optimal" or raw.x is None:
        nan = np.full((n, d), np.nan)
        return FrictionSolution(
            False,
            readonly(nan),
            readonly(np.full(n, np.nan)),
            readonly(nan),
            readonly(np.full(n, np.nan)),
            math.inf,
            raw.reason,
            solver,
            readonly(g),
            prob.mu,
            caps,
            raw.iterations,
            math.nan,
            None,
            least,
        )
    W = grasp.weight
    x = raw.x * W  # (n, d) contact-frame forces [N]
    f = np.einsum("nij,nj->ni", prob.R, x)  # (n, d) in O
    fn = x[:, 0]
    ft_norm = np.linalg.norm(x[:, 1:], axis=1)
    normals = grasp.normals
    assert normals is not None  # ConeProblem.build checked them
    ft = f + fn[:, None] * normals
    denom = prob.mu * fn
    use = np.divide(ft_norm, denom, out=np.zeros(n), where=denom > 0.0)
    w = prob.A @ raw.x.ravel()  # [force; moment/L] in units of m g
    w[:d] += g
    w[d:] *= prob.length
    w *= W
    return FrictionSolution(
        True,
        readonly(f),
        readonly(fn),
        readonly(ft),
        readonly(use),
        float((x * x).sum()),
        None,
        solver,
        readonly(g),
        prob.mu,
        caps,
        raw.iterations,
        float(np.linalg.norm(w)),
        None if raw.lam is None else readonly(raw.lam),
        least,
    )
