"""The minimum-norm contact forces at an attitude, what they do at the contacts, and the theorem's optimum.

Equilibrium of the object under n point-contact forces and its weight m·g acting at the COM::

    Σ f_i = −m g ĝ          (forces)
    Σ p_i × f_i = 0          (moments about the COM)

Write c = (1/n) Σ p_i for the contact centroid, q_i = p_i − c, F = −m g ĝ and
J = Σ (|q_i|² I − q_i q_iᵀ) (the contacts' second moment about their centroid; a scalar Σ|q_i|² in 2D).
The minimum-norm solution (the pseudo-inverse solution of the paper, zero internal force) is::

    f_i = F/n + λ_τ × q_i,   λ_τ = J⁻¹ (F × c),   V = Σ|f_i|² = |F|²/n + (F × c)ᵀ J⁻¹ (F × c)

with λ_τ [N/m] the Lagrange multiplier of the moment balance. So V ≥ (m g)²/n, with equality exactly when
ĝ ∥ c: gravity along the line through the COM and the contact centroid, every contact carrying an equal
share −m g ĝ / n (docs/theory.md §2–3 derive this).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly
from handplan.core.statics._vectors import cross2, cross3
from handplan.core.statics.grasp import COINCIDENT_TOL, EQUILIBRIUM_TOL, Grasp, grasp_matrix, unit_gravity_dir
from handplan.core.statics.orientation import paper_angles, rotation_gravity_down
from handplan.errors import GraspError

if TYPE_CHECKING:  # the friction solution's type only: statics never imports friction at run time
    from handplan.core.friction import FrictionSolution

__all__ = [
    "FORCE_SIGN_TOL",
    "AttitudeResult",
    "contact_force_cost",
    "equilibrium_residual",
    "forces_in_cones",
    "forces_push",
    "min_norm_forces",
    "normal_forces",
    "theorem_attitude",
    "theorem_gravity_dir",
]

FORCE_SIGN_TOL = 1e-9  # a normal force above −tol·m g still pushes; a cone is exceeded beyond tol·m g [-]

Array = NDArray[np.float64]


def _min_norm(grasp: Grasp, g: Array) -> Array:
    """Minimum-norm forces (n, d) [N] for a unit gravity direction g (d,).

    f_i = F/n + λ_τ × q_i with λ_τ [N/m] the Lagrange multiplier of the moment balance ((3,) in 3D; a scalar
    in 2D, where λ_τ × q_i means λ_τ ẑ × q_i).
    """
    F = -grasp.weight * g
    c, q, J = grasp.centroid, grasp.contacts - grasp.centroid, grasp.second_moment
    n = grasp.n
    if grasp.dim == 2:
        lam_tau = cross2(F, c) / J[0, 0]
        f = F / n + lam_tau * np.stack([-q[:, 1], q[:, 0]], axis=1)
        return f
    t = cross3(F, c)
    if grasp.rank_deficient:
        # Two contacts: no force along the contact line can balance a moment about it.
        u = q[1] - q[0]
        u = u / np.linalg.norm(u)
        moment = float(t @ u)  # [N·m], gravity's moment about the contact line (up to sign)
        scale = grasp.weight * max(float(np.abs(grasp.contacts).max()), COINCIDENT_TOL)
        if abs(moment) > EQUILIBRIUM_TOL * scale:
            axis = np.cross(grasp.contacts[0], grasp.contacts[1])
            raise GraspError(
                f"gravity_dir {np.round(g, 9).tolist()} cannot be held by two contacts: gravity has a moment of "
                f"{abs(moment):.3g} N·m about the contact line; accepted: directions in the plane through the "
                f"COM and both contacts (perpendicular to {np.round(axis / np.linalg.norm(axis), 9).tolist()})"
            )
        lam_tau = np.linalg.pinv(J) @ t
    else:
        lam_tau = np.linalg.solve(J, t)
    return F / n + cross3(lam_tau, q)


def min_norm_forces(grasp: Grasp, gravity_dir: ArrayLike) -> Array:
    """The least-norm contact forces that hold the object in static equilibrium.

    Args:
        grasp: the contacts, mass and gravity.
        gravity_dir: (d,) the direction gravity points, expressed in O (normalized here).

    Returns:
        (n, d) forces f_O [N] the fingers apply on the object: the pseudo-inverse solution with zero
        internal force.

    Raises:
        GraspError: a zero or non-finite gravity_dir of the wrong shape, or (two contacts in 3D) a direction
            in which gravity has a moment about the contact line, so no contact forces balance it.
    """
    f = _min_norm(grasp, unit_gravity_dir(grasp, gravity_dir))
    return readonly(f)


def contact_force_cost(grasp: Grasp, gravity_dir: ArrayLike) -> float:
    """V = Σ‖f_i‖² [N²] of the minimum-norm forces at this gravity direction (in O)."""
    return float((min_norm_forces(grasp, gravity_dir) ** 2).sum())


def equilibrium_residual(grasp: Grasp, gravity_dir: ArrayLike, forces: ArrayLike) -> Array:
    """Net wrench [N; N·m] on the object from forces (n, d) and its weight; zero in equilibrium."""
    g = unit_gravity_dir(grasp, gravity_dir)
    f = np.asarray(forces, dtype=float)
    w = grasp_matrix(grasp.contacts) @ f.ravel()
    w[: grasp.dim] += grasp.weight * g
    return w


def normal_forces(grasp: Grasp, forces: ArrayLike) -> Array | None:
    """f_n,i = −f_i·n_i [N] (n,): each force's component along the inward normal; None without normals."""
    if grasp.normals is None:
        return None
    f = np.asarray(forces, dtype=float)
    return readonly(-np.einsum("ij,ij->i", f, grasp.normals), copy=False)


def forces_push(grasp: Grasp, forces: ArrayLike) -> bool | None:
    """Whether every force (n, d) [N] on the object pushes: f_n,i = −f_i·n_i ≥ 0 for the outward normals n_i.

    A fingertip can only push. Rounding of FORCE_SIGN_TOL·m g is allowed. None when the grasp has no normals
    (the direction of a push is then unknown); False when a force is not finite.
    """
    fn = normal_forces(grasp, forces)
    if fn is None:
        return None
    return bool(np.all(fn >= -FORCE_SIGN_TOL * grasp.weight))


def forces_in_cones(grasp: Grasp, forces: ArrayLike, mu: float) -> bool | None:
    """Whether every force (n, d) [N] pushes and stays in its Coulomb cone, ‖f_t,i‖ ≤ μ f_n,i.

    f_t,i = f_i + f_n,i n_i is the tangential part. Rounding of FORCE_SIGN_TOL·m g is allowed; μ = 0 admits
    normal forces only. None when the grasp has no normals; False when a force is not finite.
    """
    fn = normal_forces(grasp, forces)
    if fn is None:
        return None
    assert grasp.normals is not None
    f = np.asarray(forces, dtype=float)
    ft = np.linalg.norm(f + fn[:, None] * grasp.normals, axis=1)
    tol = FORCE_SIGN_TOL * grasp.weight
    return bool(np.all(fn >= -tol) and np.all(ft <= float(mu) * np.maximum(fn, 0.0) + tol))


@dataclass(frozen=True)
class AttitudeResult:
    """The attitude of the object that minimizes its contact forces.

    Attributes:
        gravity_dir_O: (d,) unit direction gravity points at the optimum, in O.
        cost: V = Σ‖f_i‖² at the optimum [N²].
        forces: (n, d) contact forces f_O [N] on the object at the optimum.
        degenerate: True when every attitude is equally good (contact centroid at the COM).
        R_WO: (d, d) a rotation taking O to a world frame W with z up (y up in 2D) in which gravity points
            down; the yaw about W's vertical is free and chosen as the smallest rotation.
        angles: the paper's angles of gravity_dir_O [rad] (see :func:`~handplan.core.statics.paper_angles`).
        min_cost: the theorem's bound (m g)²/n [N²]; equals ``cost`` without friction.
        theorem_gravity_dir_O: (d,) the closed-form direction: from the contact centroid through the COM.
        mu: the friction coefficient used, or None for the theorem alone (pulling forces allowed).
        friction: the friction solution at the optimum (handplan.core.friction), or None.
        pushes: whether every force in ``forces`` pushes (has a non-negative component along the inward
            normal, f_i·n_i ≤ 0 for the outward n_i: :func:`forces_push`). For the theorem this is
            ĝ*·n_i ≥ 0 for every i: when it is False some finger would have to pull, which no fingertip
            can. None when the grasp has no normals (nothing says which way is in), or when no forces
            exist (an infeasible friction search).
    """

    gravity_dir_O: Array
    cost: float
    forces: Array
    degenerate: bool
    R_WO: Array
    angles: dict[str, float]
    min_cost: float
    theorem_gravity_dir_O: Array
    mu: float | None = None
    friction: FrictionSolution | None = None
    pushes: bool | None = None

    @property
    def angle_from_theorem_rad(self) -> float:
        """Angle [rad] between this optimum and the theorem's direction."""
        c = float(np.clip(self.gravity_dir_O @ self.theorem_gravity_dir_O, -1.0, 1.0))
        return math.acos(c)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict of the result."""
        out: dict[str, Any] = {
            "gravity_dir_O": self.gravity_dir_O.tolist(),
            "cost_N2": self.cost,
            "min_cost_N2": self.min_cost,
            "forces_O": self.forces.tolist(),
            "degenerate": self.degenerate,
            "R_WO": self.R_WO.tolist(),
            "angles_rad": dict(self.angles),
            "theorem_gravity_dir_O": self.theorem_gravity_dir_O.tolist(),
            "angle_from_theorem_rad": self.angle_from_theorem_rad,
            "mu": self.mu,
            "pushes": self.pushes,
        }
        if self.friction is not None:
            out["friction"] = self.friction.to_dict()
        return out


def theorem_gravity_dir(grasp: Grasp) -> Array:
    """The closed-form optimum: the unit direction from the contact centroid through the COM, in O.

    V(ĝ) = V(−ĝ) without friction, so −ĝ is optimal too; this is the direction in which the contacts lie
    above the COM (the object hangs from them). For a degenerate grasp (centroid at the COM) every direction
    is optimal and O's −z (−y in 2D) is returned.
    """
    if grasp.degenerate:
        g = np.zeros(grasp.dim)
        g[-1] = -1.0
        return readonly(g)
    c = grasp.centroid
    return readonly(c * (-1.0 / math.sqrt(float(c @ c))), copy=False)


def theorem_attitude(grasp: Grasp) -> AttitudeResult:
    """The theorem's attitude: the closed form for forces of any direction (pulling included, friction unbounded).

    Gravity points from the contact centroid through the COM, and V* = (m g)²/n. The result's ``pushes``
    says whether those forces push (it needs the grasp's normals). With friction cones and push-only fingers
    use :func:`handplan.core.attitude.optimal_attitude` with ``mu``, which starts from this answer.

    Returns:
        An :class:`AttitudeResult`.
    """
    g = theorem_gravity_dir(grasp)
    # At the theorem's direction every contact carries an equal share: f_i = −m g ĝ / n (docs/theory.md).
    f = np.empty((grasp.n, grasp.dim))
    f[:] = g * (-grasp.weight / grasp.n)
    f = readonly(f, copy=False)
    return AttitudeResult(
        gravity_dir_O=g,
        cost=float((f**2).sum()),
        forces=f,
        degenerate=grasp.degenerate,
        R_WO=rotation_gravity_down(g),
        angles=paper_angles(g),
        min_cost=grasp.min_cost,
        theorem_gravity_dir_O=g,
        pushes=forces_push(grasp, f),
    )
