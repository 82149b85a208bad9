"""Grasp quality: the Ferrari–Canny ε metric and the weight margin under a cap on normal forces.

ε (Ferrari & Canny 1992, the L∞-in-contacts / "L1" variant): with each contact pushing with a *unit* normal
force anywhere inside its friction cone, the set of wrenches the grasp can apply is the convex hull of the
primitive wrenches w_ij = (f_ij, p_i × f_ij / L), f_ij the k edges of a pyramid inscribed in cone i. ε is the
radius of the largest ball about the origin inside that hull: the smallest disturbance wrench (in the
scaled norm) that a unit total normal effort can always resist. ε > 0 ⇔ force closure (for the pyramids).

The moment is divided by a characteristic length L [m] so force and moment are comparable; ε depends on L
and the result states it (default: the largest contact distance from the COM).

The weight margin asks a different question at one attitude: how heavy may the object be before some
finger must push harder than its cap? Forces scale linearly with the weight (the feasible set for weight W
is W times the feasible set for unit weight), so the largest weight solves ONE SOCP:

    minimize t   subject to   A x = b(ĝ) for unit weight,   x_i in cone i,   f_n,i(x) ≤ t · cap_i

and W_max = 1/t*, m_max = W_max / g. (A bisection on the mass with the friction solver gives the same
number; tests/test_quality.py checks it that way.)

Requires scipy (scipy.spatial.ConvexHull) for ε; the weight margin uses Drake's Clarabel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan._pydrake import pydrake as _drake
from handplan.core._arrays import readonly as _readonly
from handplan.core.friction import (
    ConeProblem,
    check_caps,
    check_mu,
    clarabel_options,
    solve_contact_forces,
)
from handplan.core.statics import Grasp, check_positive, unit_gravity_dir
from handplan.errors import GraspError

__all__ = [
    "DEFAULT_PYRAMID_EDGES",
    "EpsilonQuality",
    "WeightMargin",
    "epsilon_quality",
    "force_closure",
    "weight_margin",
]

DEFAULT_PYRAMID_EDGES = 8  # edges of the pyramid approximating each 3D friction cone
FORCE_CLOSURE_TOL = 1e-9  # ε above this (in units of a unit normal force) counts as force closure [-]
# force_closure: a strictly positive combination of the wrenches within this of zero exists [-]
CLOSURE_RESIDUAL_TOL = 1e-9
# Tried in turn. "Q0" (no pre-merging) is ~3.5× faster than qhull's default in 6D and gives the same facets
# to rounding where it succeeds; on degenerate inputs (symmetric box grasps: ~1 in 8) it raises a precision
# error and the default (None: "Qbb Qc Qz Qx") decides; "QJ" joggles the points by ~1e-11 (relative).
QHULL_OPTIONS = ("Q0", None, "Qt Q12", "QJ")

Array = NDArray[np.float64]


@dataclass(frozen=True)
class EpsilonQuality:
    """The Ferrari–Canny ε of a grasp.

    Attributes:
        epsilon: radius of the largest origin-centred ball in the hull of the primitive wrenches, in units
            of a unit normal force [-] (forces [N per N of normal force]; moments scaled by 1/L).
        length_scale_m: the L [m] dividing the moments.
        k: edges per cone actually used: the requested k in 3D, 2 in 2D (a 2D cone is exactly its two
            edges), 1 when mu = 0 (the normal only).
        force_closure: ε > 0: the contacts can resist every wrench.
        mu: the friction coefficient.
    """

    epsilon: float
    length_scale_m: float
    k: int
    force_closure: bool
    mu: float

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {
            "epsilon": self.epsilon,
            "length_scale_m": self.length_scale_m,
            "k": self.k,
            "force_closure": self.force_closure,
            "mu": self.mu,
        }


def primitive_wrenches(
    grasp: Grasp, mu: float, k: int = DEFAULT_PYRAMID_EDGES, length_scale_m: float | None = None
) -> Array:
    """The (n·k, 3) in 2D or (n·k, 6) in 3D primitive wrenches (f, p × f / L) of unit normal forces.

    Edge j of cone i is f_ij = −n_i + μ (cos θ_j t1_i + sin θ_j t2_i), θ_j = 2πj/k (in 2D the two edges
    −n_i ± μ t_i); the edges lie on the cone, so the pyramid is inscribed in it.
    """
    mu = check_mu(mu)
    if grasp.normals is None:
        raise GraspError("the ε metric needs the contact normals: build the Grasp with normals")
    R = ConeProblem.build(grasp, mu, None).R  # (n, d, d): columns −n, t1(, t2); checks the normals' sides
    p, d = grasp.contacts, grasp.dim
    L = _length(grasp, length_scale_m)
    if d == 2:
        dirs = np.array([[1.0, 1.0], [1.0, -1.0]]) if mu > 0 else np.array([[1.0, 0.0]])
        dirs = dirs * np.array([1.0, mu])
    else:
        if mu == 0.0:
            dirs = np.array([[1.0, 0.0, 0.0]])
        else:
            th = 2.0 * math.pi * np.arange(k) / k
            dirs = np.stack([np.ones(k), mu * np.cos(th), mu * np.sin(th)], axis=1)
    f = np.einsum("nij,kj->nki", R, dirs).reshape(-1, d)  # (n·k, d)
    pk = np.repeat(p, dirs.shape[0], axis=0)
    if d == 2:
        tau = (pk[:, 0] * f[:, 1] - pk[:, 1] * f[:, 0])[:, None]
    else:
        tau = np.cross(pk, f)
    return np.concatenate([f, tau / L], axis=1)


def _length(grasp: Grasp, length_scale_m: float | None) -> float:
    if length_scale_m is None:
        return float(np.linalg.norm(grasp.contacts, axis=1).max())
    return check_positive("length_scale_m", length_scale_m, "m")


def epsilon_quality(
    grasp: Grasp, mu: float, k: int = DEFAULT_PYRAMID_EDGES, length_scale_m: float | None = None
) -> EpsilonQuality:
    """The Ferrari–Canny ε: the largest origin-centred ball inside the hull of the primitive wrenches.

    Args:
        grasp: contacts and outward unit normals in O (origin at the COM; moments are about the COM).
        mu: Coulomb friction coefficient ≥ 0.
        k: pyramid edges per 3D cone (≥ 3; ignored in 2D).
        length_scale_m: L [m] dividing the moments; default the largest contact distance from the COM.

    Returns:
        An :class:`EpsilonQuality`; ε = 0 and force_closure False when the origin is not strictly inside
        the hull (including hulls that are flat, e.g. frictionless contacts whose normals meet at the COM).
    """
    from scipy.spatial import ConvexHull, QhullError

    if grasp.dim == 3 and (not isinstance(k, (int, np.integer)) or k < 3):
        raise GraspError(f"k must be an integer ≥ 3 (edges of each friction pyramid), got {k!r}")
    mu_ = check_mu(mu)
    L = _length(grasp, length_scale_m)
    w = primitive_wrenches(grasp, mu_, k, L)
    w = np.unique(w, axis=0)
    k_used = 2 if grasp.dim == 2 else int(k)
    if mu_ == 0.0:
        k_used = 1
    eps = 0.0
    dim = w.shape[1]
    if w.shape[0] > dim and np.linalg.matrix_rank(w - w.mean(axis=0)) == dim:
        hull = None
        for options in QHULL_OPTIONS:  # symmetric grasps can trip qhull's merging; retry more tolerantly
            try:
                hull = ConvexHull(w, qhull_options=options)
                break
            except QhullError:
                continue
        if hull is not None:
            offsets = hull.equations[:, -1]  # unit normals a, offsets c: a·x + c ≤ 0 inside
            eps = max(0.0, float(-offsets.max()))
    closure = eps > FORCE_CLOSURE_TOL
    return EpsilonQuality(eps if closure else 0.0, L, k_used, closure, mu_)


def force_closure(grasp: Grasp, mu: float, k: int = DEFAULT_PYRAMID_EDGES) -> bool:
    """Whether the grasp is in force closure for k-edge pyramids (:func:`epsilon_quality`'s ε > 0), hull-free.

    The origin is inside the hull of the primitive wrenches w_j exactly when they positively span the
    wrench space: they span it (rank 6 in 3D, 3 in 2D) and some strictly positive combination Σ λ_j w_j
    vanishes. With λ = 1 + μ, μ ≥ 0, that is a non-negative least-squares problem, min ‖W μ + W 1‖ (scipy's
    Lawson–Hanson ``nnls``, exact in finitely many steps): its residual is zero (to rounding) in closure,
    and otherwise at least Σ_j |u·w_j| > 0 for the direction u of a supporting plane through the origin
    (u·w_j ≤ 0 for all j, not all zero), so the test needs no hull and no tolerance on a distance. About
    10× faster than ε in 6D (0.1 against 1.0 ms on a 4-contact box grasp); the search tests every candidate
    it plans first with it.

    Args:
        grasp: contacts and outward unit normals in O (origin at the COM).
        mu: Coulomb friction coefficient ≥ 0.
        k: pyramid edges per 3D cone (≥ 3; ignored in 2D).
    """
    from scipy.optimize import nnls

    if grasp.dim == 3 and (not isinstance(k, (int, np.integer)) or k < 3):
        raise GraspError(f"k must be an integer ≥ 3 (edges of each friction pyramid), got {k!r}")
    W = primitive_wrenches(grasp, check_mu(mu), k).T  # (dim, n·k), forces of unit normal force
    if W.shape[1] <= W.shape[0] or np.linalg.matrix_rank(W) < W.shape[0]:
        return False
    _, residual = nnls(W, -W.sum(axis=1))
    return bool(residual <= CLOSURE_RESIDUAL_TOL)


@dataclass(frozen=True)
class WeightMargin:
    """The heaviest object the grasp holds at one attitude with capped normal forces.

    Attributes:
        max_mass_kg: the largest mass [kg] (0 when no forces in the cones hold the object at all).
        ratio: max_mass_kg / grasp.mass (> 1: the actual object is held with margin).
        feasible: False when no mass can be held (the cones alone cannot balance gravity here).
        limiting_contacts: indices of contacts at their cap at the largest mass.
        forces: (n, d) forces f_O [N] at the largest mass (NaN when infeasible).
        gravity_dir: (d,) unit gravity direction in O.
        mu: the friction coefficient.
        max_normal_force: (n,) the caps [N].
        reason: why nothing can be held (None when feasible).
    """

    max_mass_kg: float
    ratio: float
    feasible: bool
    limiting_contacts: tuple[int, ...]
    forces: Array
    gravity_dir_O: Array
    mu: float
    max_normal_force: Array
    reason: str | None = None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {
            "max_mass_kg": self.max_mass_kg,
            "ratio": self.ratio,
            "feasible": self.feasible,
            "limiting_contacts": list(self.limiting_contacts),
            "forces_O_N": self.forces.tolist() if self.feasible else None,
            "gravity_dir_O": self.gravity_dir_O.tolist(),
            "mu": self.mu,
            "max_normal_force_N": self.max_normal_force.tolist(),
            "reason": self.reason,
        }


LIMITING_RTOL = 1e-6  # a contact within this fraction of its cap counts as limiting [-]


def weight_margin(
    grasp: Grasp, gravity_dir: ArrayLike, mu: float, max_normal_force: float | ArrayLike
) -> WeightMargin:
    """The largest object mass [kg] held at this attitude with every normal force at most its cap.

    One SOCP (see the module docstring), solved by Drake's MathematicalProgram with Clarabel.

    Args:
        grasp: contacts, outward unit normals, mass (for the ratio) and gravity.
        gravity_dir: (d,) gravity direction in O.
        mu: Coulomb friction coefficient ≥ 0.
        max_normal_force: cap [N] on each normal force, scalar or (n,), positive.

    Returns:
        A :class:`WeightMargin`.
    """
    solvers = _drake("solvers")
    ClarabelSolver, MathematicalProgram = solvers.ClarabelSolver, solvers.MathematicalProgram

    mu_ = check_mu(mu)
    caps = check_caps(max_normal_force, grasp.n)
    if caps is None:
        raise GraspError("max_normal_force is required for the weight margin: a positive cap [N]")
    g = unit_gravity_dir(grasp, gravity_dir)
    unit = grasp.with_mass(1.0 / grasp.gravity)  # weight 1 N: the scaled problem in newtons
    prob = ConeProblem.build(unit, mu_, None)
    n, d = grasp.n, grasp.dim
    b, reason = prob.rhs(g)
    nan = _readonly(np.full((n, d), np.nan))
    if reason is not None:
        return WeightMargin(0.0, 0.0, False, (), nan, _readonly(g), mu_, _readonly(caps), reason)
    prog = MathematicalProgram()
    x = prog.NewContinuousVariables(n * d, "x")  # contact-frame forces [N] per newton of weight
    t = prog.NewContinuousVariables(1, "t")[0]
    prog.AddLinearEqualityConstraint(prob.A, b, x)
    for i in range(n):
        xi = x[d * i : d * i + d]
        prog.AddLinearConstraint(xi[0] >= 0.0)
        prog.AddLinearConstraint(xi[0] <= t * caps[i])
        if mu_ == 0.0:
            for j in range(1, d):
                prog.AddLinearConstraint(xi[j] == 0.0)
        else:
            prog.AddLorentzConeConstraint(np.eye(d) * np.r_[mu_, np.ones(d - 1)], np.zeros(d), xi)
    prog.AddLinearCost(t)
    res = ClarabelSolver().Solve(prog, None, clarabel_options())
    if not res.is_success() or res.GetSolution(t) <= 0.0:
        why = solve_contact_forces(grasp, g, mu_).reason or f"Clarabel: {res.get_solution_result().name}"
        return WeightMargin(0.0, 0.0, False, (), nan, _readonly(g), mu_, _readonly(caps), why)
    t_star = float(res.GetSolution(t))
    W_max = 1.0 / t_star  # [N]
    m_max = W_max / grasp.gravity
    xs = res.GetSolution(x).reshape((n, d)) * W_max  # [N] at the largest weight
    f = np.einsum("nij,nj->ni", prob.R, xs)
    limiting = tuple(int(i) for i in np.flatnonzero(xs[:, 0] >= caps * (1.0 - LIMITING_RTOL)))
    return WeightMargin(
        m_max, m_max / grasp.mass, True, limiting, _readonly(f), _readonly(g), mu_, _readonly(caps)
    )
