"""Contact forces inside Coulomb friction cones, and the attitude that minimizes them.

With friction the fingers can only push, and only within their cones. For a gravity direction ĝ (in O) the
contact forces solve the second-order cone program (SOCP)::

    minimize    Σ ‖f_i‖²                                   [N²]
    subject to  G f = −m g [ĝ; 0]                          (static equilibrium about the COM)
                f_n,i = −f_i·n_i ≥ 0                       (n_i the OUTWARD normal: the finger pushes in)
                ‖f_i + f_n,i n_i‖ ≤ μ f_n,i                (tangential part inside the cone)
                f_n,i ≤ f_max,i                            (optional cap on the normal force)

Two solvers give the same answers (tests/test_friction.py checks them against each other and against cvxpy):

``"dual_newton"`` (default, ``solver="auto"``)
    A purpose-built semismooth Newton method on the *dual*, which has only 6 variables in 3D (3 in 2D)
    whatever the number of contacts. Writing K for the product of the (capped) cones, the Lagrangian
    minimizer over K is the projection f(λ) = Π_K(Gᵀλ), which has a closed form per contact; the concave
    dual q(λ) = λᵀb + ½‖Gᵀλ − Π_K(Gᵀλ)‖² − ½‖Gᵀλ‖² has gradient b − G f(λ). Newton steps on q with the
    generalized Hessian G ∂Π_K Gᵀ (plus a Levenberg–Marquardt term) and an Armijo line search stop when
    ‖G f(λ) − b‖ is below tolerance; then f(λ) is inside the cones by construction and minimizes the
    Lagrangian, so it is the optimum (KKT). When the iterates diverge the direction y = λ/‖λ‖ is checked
    as a Farkas certificate: bᵀy > max_{f∈K} yᵀG f proves that no forces inside the cones (and caps)
    balance the weight. If Newton neither converges nor certifies, the problem is re-solved by Clarabel.
    The iteration runs as compiled numba kernels (handplan/core/_friction_kernels.py) on plain float64 arrays;
    the first solve in a fresh environment compiles them (cached in ``__pycache__`` afterwards).
``"clarabel"``
    The reference: Drake's MathematicalProgram solved by Clarabel (interior point), built per call.

Forces are solved in units of the weight m g and with moments divided by a characteristic length (the
largest contact distance from the COM), so tolerances are relative.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan._pydrake import pydrake as _drake
from handplan.core._arrays import readonly as _readonly
from handplan.core.sphere import fibonacci_sphere, points_on_circle, tangent_basis
from handplan.core.statics import (
    EQUILIBRIUM_TOL,
    AttitudeResult,
    Grasp,
    forces_push,
    grasp_matrix,
    paper_angles,
    rotation_gravity_down,
    theorem_gravity_dir,
    unit_gravity_dir,
)
from handplan.errors import GraspError

__all__ = [
    "SOLVERS",
    "FrictionSolution",
    "optimal_attitude_friction",
    "solve_contact_forces",
]

SOLVERS = ("auto", "dual_newton", "clarabel")

NORMAL_SIDE_TOL = 1e-9  # relative: a contact with n_i·p_i < −tol·max‖p‖ has a normal pointing into the object
NEWTON_TOL = 1e-10  # equilibrium residual ‖G f − b‖∞ at convergence, in units of the weight m g [-]
NEWTON_MAX_ITER = 80  # Newton iterations before falling back to Clarabel
NEWTON_REG = 1e-7  # Levenberg–Marquardt weight: the Hessian gets + NEWTON_REG·‖∇q‖·I (relative) [-]
NEWTON_REG_MIN = 1e-12  # floor of that regularization [-]
ARMIJO_C = 1e-4  # sufficient-increase constant of the line search [-]
ARMIJO_MAX_HALVINGS = 30  # step halvings before the line search gives up
BACKTRACK_MIN, BACKTRACK_MAX = 0.1, 0.5  # bounds of a backtracking step as fractions of the last one [-]
RESIDUAL_DECREASE = 0.5  # ... or a step is accepted when it shrinks the residual by this factor [-]
CERTIFICATE_TOL = 1e-9  # relative margin bᵀy − σ_K(Gᵀy) > tol·‖y‖ for an infeasibility certificate [-]
UNCAPPED_FORCE_BOUND = 1e6  # certificates exclude forces up to this many weights at uncapped contacts [-]
LINEAR_REGIME = 0.9  # a Newton step whose gain is ≥ this fraction of its slope is expanded (doubled) [-]
EXPAND_MAX = 60  # step doublings at most per iteration
CLARABEL_TOL = 1e-11  # Clarabel's gap and feasibility tolerances (its defaults, 1e-8, move forces ~1e-4) [-]
CLARABEL_MAX_ITER = 200  # Clarabel iterations
FEASIBLE_TOL = 1e-7  # a Clarabel answer must satisfy equilibrium and cones to this (units of m g) [-]

# attitude search
GRID_POINTS_SPHERE = 200  # Fibonacci directions sampled on the sphere (3D)
GRID_POINTS_CIRCLE = 120  # directions sampled on a circle (2D, or two contacts in 3D)
REFINE_STARTS = 3  # distinct best samples refined locally
REFINE_SEPARATION_RAD = 0.3  # two refinement starts are at least this far apart [rad]
REFINE_MAX_ITER = 200  # local descent iterations per start
REFINE_STEP_TOL_RAD = 1e-8  # stop when a step moves less than this [rad]
REFINE_COST_RTOL = 1e-13  # ... or lowers the cost by less than this fraction [-]
REFINE_INIT_STEP_RAD = 0.05  # the first trial step of the local descent [rad]
THEOREM_COST_RTOL = 1e-9  # a cost within this (relative) of (m g)²/n attains the theorem's bound [-]
SMOOTH_MIN_RTOL = 1e-9  # a tangent gradient below this (× V per REFINE_INIT_STEP_RAD) is a smooth minimum [-]
PATTERN_INIT_STEP_RAD = 0.05  # first sampling radius of the crease search that follows the descent [rad]
PATTERN_DIRECTIONS = 8  # gradients sampled around the point per crease-search step
PATTERN_MIN_STEP_RAD = 1e-7  # the crease search stops below this radius [rad]
CREASE_COST_RTOL = 1e-10  # ... or when a step lowers the cost by less than this fraction (flat valleys) [-]
FARTHEST_MAX_ITER = 300  # fixed-point steps per start of the farthest-point ascent (uncapped problems)
ASCENT_SEEDS_SPHERE = 12  # spread starts of the ascent on the sphere (Fibonacci; every hemisphere holds one)
ASCENT_SEEDS_CIRCLE = 8  # ... and on a circle (2D, two contacts in 3D)
ASCENT_SCOUT_STEPS = 8  # every seed's first steps; then only the best few continue
ASCENT_KEEP = 3  # seeds run to convergence: the best distinct ones after scouting
ASCENT_KEEP_RATIO = 1.5  # ... whose cost after scouting is within this factor of the best's [-]
CAP_RING_RADII_RAD = (0.01, 0.04, 0.1, 0.2)  # with caps: rings of starts around the uncapped optimum [rad]
CAP_RING_POINTS = 8  # directions per ring
POLISH_INIT_STEP_RAD = 0.03  # with caps: the first simplex of the final Nelder–Mead polish [rad]
POLISH_XTOL_RAD = 1e-8  # ... stops when the simplex is this small [rad]
POLISH_MAX_EVALS = 300  # ... or after this many solves
ASCENT_TIE_RTOL = 1e-9  # optima this close in cost are equal: the one nearest ĝ* is returned [-]
ASCENT_SEPARATION_RAD = 0.05  # two scouted directions closer than this are one (the worse is dropped) [rad]
FARTHEST_STEP_TOL_RAD = 1e-10  # it has converged when a step turns ĝ by less than this [rad]
GRADIENT_STEP = 1e-6  # central-difference step on ĝ when the solver gives no dual (Clarabel) [-]

Array = NDArray[np.float64]

_KERNELS: Any = None


def _kernels() -> Any:
    """handplan.core._friction_kernels, imported on first use (numba's import costs ~0.25 s)."""
    global _KERNELS
    if _KERNELS is None:
        from handplan.core import _friction_kernels

        _KERNELS = _friction_kernels
    return _KERNELS


def _params() -> Array:
    """The Newton tolerances in the order of the kernels' P_* indices."""
    return np.array(
        [
            NEWTON_TOL,
            NEWTON_MAX_ITER,
            NEWTON_REG,
            NEWTON_REG_MIN,
            ARMIJO_C,
            ARMIJO_MAX_HALVINGS,
            BACKTRACK_MIN,
            BACKTRACK_MAX,
            RESIDUAL_DECREASE,
            CERTIFICATE_TOL,
            UNCAPPED_FORCE_BOUND,
            LINEAR_REGIME,
            EXPAND_MAX,
            EQUILIBRIUM_TOL,
        ],
        dtype=float,
    )


_PARAMS = _params()
_NO_CAPS = np.zeros(0)


# ------------------------------------------------------------------------------------------ validation


def _check_mu(mu: Any) -> float:
    try:
        x = float(mu)
    except (TypeError, ValueError):
        raise GraspError(f"mu must be a finite number ≥ 0 (0 = frictionless), got {mu!r}") from None
    if not math.isfinite(x) or x < 0.0:
        raise GraspError(f"mu must be a finite number ≥ 0 (0 = frictionless), got {mu!r}")
    return x


def _check_normals(grasp: Grasp) -> Array:
    if grasp.normals is None:
        raise GraspError(
            "friction needs the contact normals: build the Grasp with normals=(n, d) outward unit normals"
        )
    p, nrm = grasp.contacts, grasp.normals
    side = np.einsum("ij,ij->i", nrm, p)  # n_i·p_i [m]
    tol = NORMAL_SIDE_TOL * float(np.abs(p).max())
    bad = side < -tol
    if bad.any():
        i = int(np.argmax(bad))
        raise GraspError(
            f"normals[{i}] = {np.round(nrm[i], 6).tolist()} points into the object: n·p = {side[i]:.3g} m "
            f"at contact {i} {np.round(p[i], 6).tolist()} [m]; normals must point outward, away from the "
            "COM (n_i·p_i ≥ 0 for a convex object)"
        )
    return nrm


def _check_caps(max_normal_force: Any, n: int) -> Array | None:
    if max_normal_force is None:
        return None
    try:
        c = np.array(max_normal_force, dtype=float)
    except (TypeError, ValueError):
        raise GraspError(
            f"max_normal_force must be a positive number or ({n},) positive numbers [N], "
            f"got {max_normal_force!r}"
        ) from None
    if c.ndim == 0:
        c = np.full(n, float(c))
    if c.shape != (n,):
        raise GraspError(f"max_normal_force must be a scalar or have shape ({n},) [N], got shape {c.shape}")
    bad = ~(np.isfinite(c) & (c > 0.0))
    if bad.any():
        i = int(np.argmax(bad))
        raise GraspError(f"max_normal_force[{i}] is {c[i]!r}; every cap must be a positive finite force [N]")
    return c


# ------------------------------------------------------------------------------------------ the problem


def _contact_frames(normals: Array) -> Array:
    """(n, d, d) rotations whose columns are the push direction −n_i and tangent directions."""
    n, d = normals.shape
    R = np.empty((n, d, d))
    R[:, :, 0] = -normals
    if d == 2:
        R[:, 0, 1] = -normals[:, 1]
        R[:, 1, 1] = normals[:, 0]
        return R
    a = np.zeros((n, 3))
    use_x = np.abs(normals[:, 0]) < 0.9
    a[use_x, 0] = 1.0
    a[~use_x, 1] = 1.0
    t1 = a - np.einsum("ij,ij->i", a, normals)[:, None] * normals
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    R[:, :, 1] = t1
    R[:, :, 2] = np.cross(normals, t1)
    return R


@dataclass(frozen=True)
class _Problem:
    """The scaled SOCP of one grasp: A x = rhs(ĝ), x_i = R_iᵀ f_i / (m g) in the cone, x_s,i ≤ cap_i."""

    grasp: Grasp
    mu: float
    caps: Array | None  # (n,) [N] or None
    R: Array  # (n, d, d) contact frames
    A: Array  # (m, n·d) scaled grasp matrix in contact coordinates, m = 3 (2D) or 6 (3D)
    A3: Array  # (n, m, d) the same, one block per contact
    AAt_inv: Array  # (m, m) (A Aᵀ)⁺
    null_y: Array | None  # (m,) unit vector with Aᵀy = 0 (two contacts in 3D), else None
    caps_scaled: list[float] | None  # caps / (m g)
    length: float  # [m] moment scale: the largest contact distance from the COM
    wdim: int
    caps_arr: Array  # (n,) caps / (m g), or (0,) without caps (the kernels' form)
    y_arr: Array  # (m,) null_y, or zeros

    @staticmethod
    def build(grasp: Grasp, mu: float, caps: Array | None) -> _Problem:
        normals = _check_normals(grasp)
        n, d = grasp.n, grasp.dim
        R, A3, AAt_inv, y_arr, length = _kernels().build(grasp.contacts, normals, grasp.rank_deficient)
        m = A3.shape[1]
        A = A3.transpose(1, 0, 2).reshape(m, n * d)  # (m, n·d)
        null_y = y_arr if grasp.rank_deficient else None
        caps_arr = _NO_CAPS if caps is None else caps / grasp.weight
        caps_scaled = None if caps is None else caps_arr.tolist()
        return _Problem(grasp, mu, caps, R, A, A3, AAt_inv, null_y, caps_scaled, length, m, caps_arr, y_arr)

    def rhs(self, g: Array) -> tuple[Array, str | None]:
        """The scaled right-hand side for unit gravity direction g, or a reason it cannot be balanced."""
        b = np.zeros(self.wdim)
        b[: self.grasp.dim] = -g
        if self.null_y is not None:
            moment = float(b @ self.null_y)
            if abs(moment) > EQUILIBRIUM_TOL:
                return b, _unbalanced_reason(self.grasp, g, moment)
            b -= moment * self.null_y
        return b, None


def _unbalanced_reason(grasp: Grasp, g: Array, moment: float) -> str:
    axis = np.cross(grasp.contacts[0], grasp.contacts[1])
    axis_txt = np.round(axis / max(np.linalg.norm(axis), 1e-300), 6).tolist()
    return (
        f"two contacts cannot hold gravity_dir {np.round(g, 6).tolist()}: gravity has a moment "
        f"about the contact line ({abs(moment):.3g} in units of m g·L); only directions "
        f"perpendicular to {axis_txt} can be balanced"
    )


# ------------------------------------------------------------------------------------------ projection
#
# The cone in contact coordinates is {(s, t): ‖t‖ ≤ μ s}; a cap adds s ≤ cap. Projection of v = (s, t):
# inside: v itself (Jacobian I). In the polar cone (μ‖t‖ ≤ −s): 0. Otherwise onto the boundary ray through
# t: α (1, μ û), α = (s + μ‖t‖)/(1 + μ²), û = t/‖t‖, with Jacobian
#     (1/(1+μ²)) (1, μû)(1, μû)ᵀ + (αμ/‖t‖) [0, 0; 0, I − ûûᵀ].
# If the result exceeds the cap, the projection is onto the disk s = cap, ‖t‖ ≤ μ cap: the projection onto
# the intersection of a convex set with a half-space lies on the half-space's boundary whenever the
# projection onto the set alone violates it. Written per contact in plain floats: for the 2–5 contacts of a
# projection onto the set alone violates it. The kernels are in handplan/core/_friction_kernels.py (numba).


# ------------------------------------------------------------------------------------------ solvers
#
# Infeasibility certificate. For any allowed x with A x = b: bᵀλ = ⟨Aᵀλ, x⟩ = Σ ⟨v_i, x_i⟩. A capped contact
# contributes at most its support function cap_i·max(0, s_i + μ‖t_i‖); an uncapped one at most
# ‖Π_K(v_i)‖·‖x_i‖ (Moreau: the polar part of v_i has a non-positive product with x_i), with ‖x_i‖ bounded
# by UNCAPPED_FORCE_BOUND weights. So bᵀλ > that bound proves that no such x exists.


@dataclass(frozen=True)
class _RawSolution:
    status: str  # "optimal", "infeasible", "failed"
    x: Array | None  # (n, d) contact-frame forces in units of m g
    lam: Array | None  # (m,) dual multiplier of the scaled equilibrium
    iterations: int
    reason: str | None = None


_FAIL_REASONS = {1: "singular Newton system", 2: "line search stalled"}


def _fail_reason(code: int) -> str:
    return _FAIL_REASONS.get(code, f"no convergence in {NEWTON_MAX_ITER} iterations")


def _dual_newton(prob: _Problem, b: Array, lam0: Array | None = None) -> _RawSolution:
    """Semismooth Newton on the dual of the scaled SOCP (see the module docstring), warm-started at lam0."""
    K = _kernels()
    n, d, m = prob.grasp.n, prob.grasp.dim, prob.wdim
    x = np.empty((n, d))
    lam = np.empty(m)
    warm = lam0 is not None
    lam_in = np.asarray(lam0, dtype=float) if warm else lam
    status, code, it = K.newton(
        prob.A3, prob.AAt_inv, b, prob.mu, prob.caps_arr, prob.caps is not None, lam_in, warm, _PARAMS, x, lam
    )
    if status == K.OPTIMAL:
        return _RawSolution("optimal", x, lam, it)
    if status == K.INFEASIBLE:
        return _RawSolution(
            "infeasible", None, lam, it, _certificate_reason(prob.grasp, prob.mu, prob.caps, lam)
        )
    return _RawSolution("failed", None, None, it, _fail_reason(code))


def _caps_text(caps: Array | None) -> str:
    """The caps as a reason names them: "max_normal_force 0.01 N" (or one value per contact)."""
    if caps is None:
        return ""
    if np.all(caps == caps[0]):
        return f"max_normal_force {caps[0]:.4g} N"
    return "max_normal_force [" + ", ".join(f"{c:.4g}" for c in caps) + "] N"


def _mu_text(mu: float) -> str:
    return "mu = 0 (frictionless: normal forces only)" if mu == 0.0 else f"mu = {mu:g}"


def _certificate_reason(g: Grasp, mu: float, caps: Array | None, y: Array) -> str:
    d = g.dim
    bound = (
        f"their caps ({_caps_text(caps)})" if caps is not None else f"{UNCAPPED_FORCE_BOUND:.0e} × the weight"
    )
    # (uncapped: no forces of norm below that bound exist; see the comment above _RawSolution)
    return (
        f"no contact forces inside the friction cones ({_mu_text(mu)}) with normal forces below {bound} "
        f"balance the weight {g.weight:.4g} N: every allowed force has a non-positive component along the "
        f"wrench direction {np.round(y[:d], 4).tolist()} (force) / {np.round(y[d:], 4).tolist()} (moment/L) "
        "that holding the weight needs positive"
    )


def _clarabel(prob: _Problem, b: Array) -> _RawSolution:
    """The reference solve: Drake MathematicalProgram + Clarabel, in object-frame forces (units of m g)."""
    solvers = _drake("solvers")
    ClarabelSolver, MathematicalProgram = solvers.ClarabelSolver, solvers.MathematicalProgram
    SolutionResult, SolverOptions = solvers.SolutionResult, solvers.SolverOptions

    g = prob.grasp
    n, d = g.n, g.dim
    normals = g.normals
    assert normals is not None
    G = grasp_matrix(g.contacts)
    S = np.ones(G.shape[0])
    S[d:] = 1.0 / prob.length
    prog = MathematicalProgram()
    f = prog.NewContinuousVariables(n * d, "f")
    prog.AddLinearEqualityConstraint(S[:, None] * G, b, f)
    for i in range(n):
        fi = f[d * i : d * i + d]
        nv = normals[i]
        T = prob.R[i][:, 1:].T  # (d−1, d) tangent directions
        prog.AddLinearConstraint(-nv.reshape(1, d), [0.0], [np.inf], fi)
        if prob.caps_scaled is not None:
            prog.AddLinearConstraint(-nv.reshape(1, d), [-np.inf], [prob.caps_scaled[i]], fi)
        if prob.mu == 0.0:
            prog.AddLinearEqualityConstraint(T, np.zeros(d - 1), fi)
        else:
            Acone = np.vstack([-prob.mu * nv.reshape(1, d), T])
            prog.AddLorentzConeConstraint(Acone, np.zeros(d), fi)
    prog.AddQuadraticCost(2.0 * np.eye(n * d), np.zeros(n * d), f, is_convex=True)
    options = SolverOptions()
    for key in ("tol_gap_abs", "tol_gap_rel", "tol_feas", "tol_ktratio"):
        options.SetOption(ClarabelSolver.id(), key, CLARABEL_TOL)
    options.SetOption(ClarabelSolver.id(), "max_iter", CLARABEL_MAX_ITER)
    result = ClarabelSolver().Solve(prog, None, options)
    status = result.get_solution_result()
    if result.is_success():
        fO = result.GetSolution(f).reshape((n, d))
        # Clarabel's "solved" is judged by its own scaled tolerances: check equilibrium, cones and caps here.
        residual = float(np.abs(S * (G @ fO.reshape(-1)) - b).max())
        fn = -np.einsum("ij,ij->i", fO, normals)
        ft = np.linalg.norm(fO + fn[:, None] * normals, axis=1)
        worst = max(residual, float(np.max(-fn)), float(np.max(ft - prob.mu * fn)))
        if prob.caps_scaled is not None:
            worst = max(worst, float(np.max(fn - prob.caps_scaled)))
        if worst > FEASIBLE_TOL:
            return _RawSolution(
                "failed",
                None,
                None,
                -1,
                f"Clarabel's answer misses equilibrium or its cones by {worst:.2g} m g (tolerance "
                f"{FEASIBLE_TOL:g})",
            )
        x = np.einsum("nji,nj->ni", prob.R, fO)
        return _RawSolution("optimal", x, None, -1)
    if status in (SolutionResult.kInfeasibleConstraints, SolutionResult.kInfeasibleOrUnbounded):
        bound = f"their caps ({_caps_text(prob.caps)})" if prob.caps is not None else "any bound"
        return _RawSolution(
            "infeasible",
            None,
            None,
            -1,
            f"no contact forces inside the friction cones ({_mu_text(prob.mu)}) with normal forces below "
            f"{bound} balance the weight {g.weight:.4g} N (Clarabel: {status.name})",
        )
    return _RawSolution("failed", None, None, -1, f"Clarabel returned {status.name}")


# ------------------------------------------------------------------------------------------ result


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
        gravity_dir: (d,) unit gravity direction in O.
        mu: the friction coefficient.
        max_normal_force: (n,) caps [N], or None.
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
            "iterations": self.iterations,
            "residual": self.residual if self.feasible else None,
        }


def _package(prob: _Problem, g: Array, raw: _RawSolution, solver: str) -> FrictionSolution:
    grasp = prob.grasp
    n, d = grasp.n, grasp.dim
    caps = None if prob.caps is None else _readonly(prob.caps)
    if raw.status != "optimal" or raw.x is None:
        nan = np.full((n, d), np.nan)
        return FrictionSolution(
            False,
            _readonly(nan),
            _readonly(np.full(n, np.nan)),
            _readonly(nan),
            _readonly(np.full(n, np.nan)),
            math.inf,
            raw.reason,
            solver,
            _readonly(g),
            prob.mu,
            caps,
            raw.iterations,
            math.nan,
        )
    W = grasp.weight
    x = raw.x * W  # (n, d) contact-frame forces [N]
    f = np.einsum("nij,nj->ni", prob.R, x)  # (n, d) in O
    fn = x[:, 0]
    ft_norm = np.linalg.norm(x[:, 1:], axis=1)
    normals = grasp.normals
    assert normals is not None  # _Problem checked them
    ft = f + fn[:, None] * normals
    denom = prob.mu * fn
    use = np.divide(ft_norm, denom, out=np.zeros(n), where=denom > 0.0)
    w = prob.A @ raw.x.ravel()  # [force; moment/L] in units of m g
    w[:d] += g
    w[d:] *= prob.length
    w *= W
    return FrictionSolution(
        True,
        _readonly(f),
        _readonly(fn),
        _readonly(ft),
        _readonly(use),
        float((x * x).sum()),
        None,
        solver,
        _readonly(g),
        prob.mu,
        caps,
        raw.iterations,
        float(np.linalg.norm(w)),
        None if raw.lam is None else _readonly(raw.lam),
    )


def _solve(prob: _Problem, g: Array, solver: str, lam0: Array | None = None) -> FrictionSolution:
    b, reason = prob.rhs(g)
    if reason is not None:
        return _package(prob, g, _RawSolution("infeasible", None, None, 0, reason), "equilibrium check")
    if solver == "clarabel":
        return _package(prob, g, _clarabel(prob, b), "clarabel")
    raw = _dual_newton(prob, b, lam0)
    if raw.status != "failed":
        return _package(prob, g, raw, "dual_newton")
    return _package(prob, g, _clarabel(prob, b), f"clarabel (fallback: dual_newton {raw.reason})")


def _check_solver(solver: Any) -> str:
    if solver not in SOLVERS:
        raise GraspError(f"unknown solver {solver!r}; solvers are: {', '.join(SOLVERS)}")
    return str(solver)


def solve_contact_forces(
    grasp: Grasp,
    gravity_dir: ArrayLike,
    mu: float,
    max_normal_force: float | ArrayLike | None = None,
    *,
    solver: str = "auto",
) -> FrictionSolution:
    """The least contact forces Σ‖f_i‖² that hold the object inside Coulomb friction cones.

    Args:
        grasp: contacts, outward unit normals (required), mass and gravity, in O at the COM.
        gravity_dir: (d,) direction gravity points, in O (normalized here).
        mu: Coulomb friction coefficient, finite and ≥ 0 (0 = frictionless contacts).
        max_normal_force: optional cap on each normal force [N], a scalar or (n,), positive.
        solver: ``"auto"`` (purpose-built dual Newton with a Clarabel fallback), ``"dual_newton"`` (the same),
            or ``"clarabel"`` (Drake MathematicalProgram + Clarabel, the reference).

    Returns:
        A :class:`FrictionSolution`; an infeasible problem is a result with ``feasible=False`` and a reason.

    Raises:
        GraspError: mu negative or not finite, normals missing or pointing into the object, a cap that is
            not positive, a bad gravity_dir, or an unknown solver.
    """
    mu_ = _check_mu(mu)
    solver = _check_solver(solver)
    caps = _check_caps(max_normal_force, grasp.n)
    if solver == "clarabel":
        prob = _Problem.build(grasp, mu_, caps)
        return _solve(prob, unit_gravity_dir(grasp, gravity_dir), solver)
    normals = _check_normals(grasp)
    g = unit_gravity_dir(grasp, gravity_dir)
    K = _kernels()
    W = grasp.weight
    capped = caps is not None
    status, code, it, f, fn, ft, use, cost, res, lam, mom = K.solve_one(
        grasp.contacts,
        normals,
        g,
        W,
        mu_,
        _NO_CAPS if caps is None else caps / W,
        capped,
        grasp.rank_deficient,
        _NO_CAPS,
        False,
        _PARAMS,
    )
    if status == K.FAILED:  # rare: the reference solver decides
        prob = _Problem.build(grasp, mu_, caps)
        b, _ = prob.rhs(g)
        return _package(prob, g, _clarabel(prob, b), f"clarabel (fallback: dual_newton {_fail_reason(code)})")
    g = _readonly(g, copy=False)
    caps_ro = None if caps is None else _readonly(caps, copy=False)
    if status == K.OPTIMAL:
        return FrictionSolution(
            True,
            _readonly(f, copy=False),
            _readonly(fn, copy=False),
            _readonly(ft, copy=False),
            _readonly(use, copy=False),
            cost,
            None,
            "dual_newton",
            g,
            mu_,
            caps_ro,
            it,
            res,
            _readonly(lam, copy=False),
        )
    if status == K.INFEASIBLE:
        reason, solver_name = _certificate_reason(grasp, mu_, caps, lam), "dual_newton"
    else:
        reason, solver_name = _unbalanced_reason(grasp, g, mom), "equilibrium check"
    return FrictionSolution(
        False,
        _readonly(f, copy=False),
        _readonly(fn, copy=False),
        _readonly(ft, copy=False),
        _readonly(use, copy=False),
        math.inf,
        reason,
        solver_name,
        g,
        mu_,
        caps_ro,
        it,
        math.nan,
    )


# ------------------------------------------------------------------------------------------ attitude


def _search_circle(grasp: Grasp) -> tuple[Array, Array] | None:
    """An orthonormal pair spanning the plane of feasible gravity directions, or None for the sphere."""
    if grasp.dim == 2:
        return np.array([1.0, 0.0]), np.array([0.0, 1.0])
    if not grasp.rank_deficient:
        return None
    p0, p1 = grasp.contacts
    axis = np.cross(p0, p1)
    scale = float(np.abs(grasp.contacts).max())
    if np.linalg.norm(axis) <= EQUILIBRIUM_TOL * scale * scale:
        return None  # the contact line passes through the COM: every direction has zero moment about it
    axis /= np.linalg.norm(axis)
    e1 = (p1 - p0) / np.linalg.norm(p1 - p0)
    return e1, np.cross(axis, e1)


@functools.lru_cache(maxsize=8)
def _sphere_grid(k: int) -> tuple[Array, NDArray[np.int64]]:
    """The Fibonacci grid (k, 3) and, per point, the nearest earlier point (−1 for the first): warm starts."""
    grid = fibonacci_sphere(k)
    C = grid @ grid.T  # (k, k) cosines
    C[np.triu_indices(k)] = -np.inf
    parent = np.argmax(C, axis=1).astype(np.int64)
    parent[0] = -1
    grid.setflags(write=False)
    parent.setflags(write=False)
    return grid, parent


class _Evaluator:
    """Cost V(ĝ) [N²] (inf where infeasible) and its gradient in O, warm-started from the last dual λ."""

    def __init__(self, prob: _Problem, solver: str) -> None:
        self.prob, self.solver = prob, solver
        self.W2 = prob.grasp.weight**2
        self.lam: Array | None = None  # the last optimal dual
        self.evaluations = 0
        self._K = None if solver == "clarabel" else _kernels()
        self._lam_t = np.empty(prob.wdim)
        self._capped = prob.caps is not None
        self._rank_def = prob.grasp.rank_deficient

    def cost(self, g: Array) -> tuple[float, Array | None]:
        """(V(g) [N²], λ or None); keeps λ as the next warm start when g is feasible."""
        self.evaluations += 1
        if self._K is None:
            sol = _solve(self.prob, g, self.solver)
            return sol.cost, None
        P, K = self.prob, self._K
        warm = self.lam is not None
        lam = self._lam_t
        st, c, _ = K.solve_at(
            P.A3,
            P.AAt_inv,
            P.y_arr,
            self._rank_def,
            g,
            P.mu,
            P.caps_arr,
            self._capped,
            self.lam if warm else lam,
            warm,
            _PARAMS,
            lam,
        )
        if st == K.FAILED:  # rare (degenerate duals at the edge of the feasible attitudes): Clarabel decides
            return _solve(self.prob, g, "clarabel").cost, None
        if st != K.OPTIMAL:
            return math.inf, None
        self.lam = lam.copy()
        return c * self.W2, self.lam

    def batch(self, G: Array, parent: NDArray[np.int64]) -> tuple[Array, Array]:
        """Costs (B,) [N²] and duals (B, m) at directions G (B, d); each warm-starts from its parent."""
        B = G.shape[0]
        self.evaluations += B
        lam = np.zeros((B, self.prob.wdim))
        if self._K is None:
            return np.array([_solve(self.prob, g, self.solver).cost for g in G]), lam
        P, K = self.prob, self._K
        cost = np.empty(B)
        status = np.empty(B, dtype=np.int64)
        iters = np.empty(B, dtype=np.int64)
        K.solve_batch(
            P.A3,
            P.AAt_inv,
            P.y_arr,
            self._rank_def,
            G,
            P.mu,
            P.caps_arr,
            self._capped,
            parent,
            _PARAMS,
            cost,
            lam,
            status,
            iters,
        )
        cost *= self.W2
        for i in np.flatnonzero(status == K.FAILED):  # rare: Clarabel decides (no dual: λ stays 0)
            cost[i] = _solve(self.prob, G[i], "clarabel").cost
        return cost, lam

    def gradient(self, g: Array, lam: Array | None) -> Array:
        """∂V/∂ĝ = −2 (m g)² λ_force: the dual multiplier is the sensitivity of ½‖x‖² to the rhs −[ĝ; 0]."""
        d = self.prob.grasp.dim
        if lam is not None:
            return -2.0 * self.W2 * lam[:d]
        h = GRADIENT_STEP
        out = np.zeros(d)
        for k in range(d):
            e = np.zeros(d)
            e[k] = h
            out[k] = (self.cost(g + e)[0] - self.cost(g - e)[0]) / (2.0 * h)
        return out


def _circle_tangent(g: Array, circle: tuple[Array, Array]) -> Array:
    """The unit tangent at g of the circle spanned by the orthonormal pair ``circle`` (g on it)."""
    e1, e2 = circle
    return -(g @ e2) * e1 + (g @ e1) * e2


def _tangent_gradient(g: Array, grad: Array, circle: tuple[Array, Array] | None) -> Array:
    if circle is None:
        return grad - (grad @ g) * g
    t = _circle_tangent(g, circle)
    return (grad @ t) * t


def _retract(g: Array, circle: tuple[Array, Array] | None) -> Array:
    if circle is not None:
        e1, e2 = circle
        g = (g @ e1) * e1 + (g @ e2) * e2
    return g / np.linalg.norm(g)


def _refine(
    ev: _Evaluator, g: Array, cost: float, lam: Array | None, circle: tuple[Array, Array] | None
) -> tuple[Array, float, Array | None]:
    """Riemannian gradient descent (Barzilai–Borwein steps, Armijo backtracking) on the sphere/circle."""
    W2 = ev.W2
    ev.lam = None if lam is None else lam.copy()
    grad = _tangent_gradient(g, ev.gradient(g, lam), circle)
    alpha = REFINE_INIT_STEP_RAD / max(float(np.linalg.norm(grad)), 1e-300)
    for _ in range(REFINE_MAX_ITER):
        gn2 = float(grad @ grad)
        if gn2 == 0.0 or not math.isfinite(gn2) or not math.isfinite(alpha):
            break  # a finite-difference gradient next to infeasible directions can be inf or NaN
        while True:
            g_t = _retract(g - alpha * grad, circle)
            cost_t, lam_t = ev.cost(g_t)
            if cost_t <= cost - ARMIJO_C * alpha * gn2:
                break
            alpha *= 0.5
            ev.lam = None if lam is None else lam.copy()
            if alpha * math.sqrt(gn2) < REFINE_STEP_TOL_RAD:
                return g, cost, lam
        grad_t = _tangent_gradient(g_t, ev.gradient(g_t, lam_t), circle)
        s, y = g_t - g, grad_t - grad
        moved = float(np.linalg.norm(s))
        gain = cost - cost_t
        g, cost, lam, grad = g_t, cost_t, lam_t, grad_t
        if moved < REFINE_STEP_TOL_RAD or gain <= REFINE_COST_RTOL * cost:
            break
        sy = float(s @ y)
        alpha = float(s @ s) / sy if sy > 1e-30 * W2 else 2.0 * alpha  # BB1 step
    return g, cost, lam


def _min_norm_hull_2(P: Array) -> Array:
    """The least-norm point of the boundary of the convex hull of the rows of P (k, dim), all in a plane.

    (When the hull contains 0 the answer is not 0 but a boundary point; the caller's line search then
    fails and shrinks its radius, as it would for 0.)
    """
    a, c = np.triu_indices(len(P), 1)
    E = P[c] - P[a]  # (pairs, dim) edges
    ee = np.einsum("ij,ij->i", E, E)
    t = np.clip(-np.einsum("ij,ij->i", P[a], E) / np.where(ee > 0.0, ee, 1.0), 0.0, 1.0)
    Q = np.concatenate([P, P[a] + t[:, None] * E])  # vertices and the nearest point of each edge
    return Q[int(np.argmin(np.einsum("ij,ij->i", Q, Q)))]


def _crease_search(
    ev: _Evaluator, g: Array, cost: float, circle: tuple[Array, Array] | None
) -> tuple[Array, float, bool]:
    """Gradient sampling on the sphere/circle (Burke, Lewis & Overton); returns (ĝ, V, moved).

    V has creases where the cheapest contact set changes (a contact's force reaching zero) and narrow
    valleys along them, where plain descent stalls. The descent direction is the least-norm convex
    combination of the tangent gradients at ĝ and at PATTERN_DIRECTIONS points a radius ε around it;
    ε shrinks when no step along it lowers V.
    """
    eps = PATTERN_INIT_STEP_RAD
    moved = False
    ang = 2.0 * math.pi * np.arange(PATTERN_DIRECTIONS) / PATTERN_DIRECTIONS
    for _ in range(REFINE_MAX_ITER):
        if eps < PATTERN_MIN_STEP_RAD:
            break
        ev.lam = None
        c0, lam0 = ev.cost(g)
        if lam0 is None:
            break
        grads = [_tangent_gradient(g, ev.gradient(g, lam0), circle)]
        if circle is None:
            t1, t2 = tangent_basis(g).T
            dirs = np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2
        else:
            t = _circle_tangent(g, circle)
            dirs = np.stack([t, -t])
        for u in dirs:
            g_s = _retract(g + eps * u, circle)
            ev.lam = None if lam0 is None else lam0.copy()
            c_s, lam_s = ev.cost(g_s)
            if lam_s is not None:
                gr_s = ev.gradient(g_s, lam_s)
                grads.append(_tangent_gradient(g, gr_s, circle))
        d = _min_norm_hull_2(np.array(grads))
        dn = float(np.linalg.norm(d))
        step = 4.0 * eps
        found = False
        while dn > 0.0 and step >= 0.25 * eps:
            g_t = _retract(g - step * d / dn, circle)
            ev.lam = None if lam0 is None else lam0.copy()
            c_t, _ = ev.cost(g_t)
            if c_t < cost - ARMIJO_C * step * dn:
                gain = cost - c_t
                g, cost, found, moved = g_t, c_t, True, True
                break
            step *= 0.5
        if not found:
            eps *= 0.5
        elif gain <= CREASE_COST_RTOL * cost:  # along a flat valley: more steps buy nothing
            break
    return g, cost, moved


def optimal_attitude_friction(
    grasp: Grasp,
    mu: float,
    *,
    max_normal_force: float | ArrayLike | None = None,
    solver: str = "auto",
    grid_points: int | None = None,
    check_theorem: bool = True,
) -> AttitudeResult:
    """The attitude minimizing Σ‖f_i‖² [N²] with push-only contacts inside Coulomb friction cones.

    The theorem's direction is optimal whenever its (min-norm) forces already lie inside the cones: the
    friction cost is never below the frictionless one, which is never below (m g)²/n. Otherwise V(ĝ) of
    :func:`solve_contact_forces` is minimized over gravity directions (docs/theory.md §8). Without caps
    V(ĝ) = (m g)²/r(ĝ)², r the radial function of the convex set K of moment-free totals the cones supply,
    and the search is a monotone farthest-point ascent on K from the theorem's direction, its antipode and
    ASCENT_SEEDS_SPHERE spread directions (ASCENT_SEEDS_CIRCLE on the circle in 2D and for two contacts in
    3D): it lands on creases (a contact's force reaching zero) exactly, and when none of the seeds' support
    problems is feasible no attitude is (every open hemisphere holds a seed). With caps, or with
    ``solver="clarabel"``, a Fibonacci grid (or a circle's) is solved in one compiled call, then
    Riemannian gradient descent (the gradient is the dual, ∂V/∂ĝ = −2 (m g)² λ_force) and gradient
    sampling along creases run from the best few distinct samples and the uncapped optimum.

    Args:
        grasp: contacts, outward unit normals, mass and gravity.
        mu: Coulomb friction coefficient ≥ 0.
        max_normal_force: optional cap on each normal force [N], scalar or (n,).
        solver: as for :func:`solve_contact_forces`.
        grid_points: directions of the grid search (caps or Clarabel; default 200 on the sphere, 120 on a
            circle).
        check_theorem: return the theorem's attitude at once when its forces fit the cones (default). With
            False the search runs regardless (used by tests to show it finds the same attitude).

    Returns:
        An :class:`~handplan.core.statics.AttitudeResult` with ``cost`` the friction cost, ``min_cost`` the
        theorem's (m g)²/n, ``mu`` and ``friction`` (the :class:`FrictionSolution` at the optimum) filled. If
        no attitude is feasible, ``friction.feasible`` is False with a reason and ``cost`` is inf.

    Raises:
        GraspError: as for :func:`solve_contact_forces`, or grid_points < 4.
    """
    mu_ = _check_mu(mu)
    solver = _check_solver(solver)
    prob = _Problem.build(grasp, mu_, _check_caps(max_normal_force, grasp.n))
    if grid_points is not None and (isinstance(grid_points, bool) or int(grid_points) < 4):
        raise GraspError(f"grid_points must be an integer ≥ 4, got {grid_points!r}")
    circle = _search_circle(grasp)
    ev = _Evaluator(prob, solver)
    g_star = np.array(theorem_gravity_dir(grasp))

    def result(g: Array, sol: FrictionSolution) -> AttitudeResult:
        return AttitudeResult(
            gravity_dir_O=_readonly(g),
            cost=sol.cost,
            forces=sol.forces,
            degenerate=grasp.degenerate,
            R_WO=rotation_gravity_down(g),
            angles=paper_angles(g),
            min_cost=grasp.min_cost,
            theorem_gravity_dir_O=_readonly(g_star),
            mu=mu_,
            friction=sol,
            pushes=forces_push(grasp, sol.forces) if sol.feasible else None,
        )

    def infeasible(why: str) -> AttitudeResult:
        sol_star = _solve(prob, g_star, solver)
        capped = "" if prob.caps is None else f" and {_caps_text(prob.caps)}"
        reason = (
            f"no attitude is feasible with {_mu_text(mu_)}{capped}: {why}; at the theorem's direction: "
            f"{sol_star.reason}"
        )
        return result(g_star, dataclasses.replace(sol_star, reason=reason))

    # the theorem's direction and its antipode: the bound (m g)²/n attained there is the global optimum
    pair = np.stack([g_star, -g_star])
    pair_cost, pair_lam = ev.batch(pair, np.array([-1, -1], dtype=np.int64))
    if check_theorem:
        for k in range(2):
            if pair_cost[k] <= grasp.min_cost * (1.0 + THEOREM_COST_RTOL):
                return result(pair[k], _solve(prob, pair[k], solver, _warm(pair_lam[k], solver)))

    ascent = None if solver == "clarabel" else _ascent_search(ev, pair, circle)
    if ascent is not None and ascent.g is None and not ascent.failed:
        return infeasible(
            f"the fingers' pushes within the cones give no net force without a net moment (certified along "
            f"{ascent.seeds} directions that cover every half-{'sphere' if circle is None else 'circle'})"
        )
    if prob.caps is None and ascent is not None and ascent.g is not None:
        sol = _solve(prob, ascent.g, solver)
        if sol.feasible:
            return result(ascent.g, sol)
        if ascent.x is not None:
            # The optimum is at the edge of the feasible attitudes (a corner of K where the cones allow one
            # force solution only): the dual of a solve there is unbounded. The ascent's forces hold it.
            held = _package(prob, ascent.g, _RawSolution("optimal", ascent.x, None, 0), "farthest_ascent")
            if held.residual <= FEASIBLE_TOL * grasp.weight:
                return result(ascent.g, held)
    if prob.caps is not None and ascent is not None and ascent.g is not None:
        # Caps only remove force systems, so V_capped ≥ V_uncapped ≥ the uncapped optimum everywhere: where
        # the uncapped optimum's forces respect the caps, it is the capped optimum too.
        sol = _solve(prob, ascent.g, solver)
        if sol.feasible and sol.cost <= ascent.cost * (1.0 + THEOREM_COST_RTOL):
            return result(ascent.g, sol)

    # the grid search: caps (V is not homogeneous), Clarabel, or an ascent that could not finish
    k = (
        int(grid_points)
        if grid_points is not None
        else GRID_POINTS_SPHERE
        if circle is None
        else GRID_POINTS_CIRCLE
    )
    if circle is None:
        grid, parent = _sphere_grid(k)
    else:
        grid = points_on_circle(*circle, 2.0 * math.pi * np.arange(k) / k)
        parent = np.arange(-1, k - 1, dtype=np.int64)
    grid_cost, grid_lam = ev.batch(np.ascontiguousarray(grid), parent)
    G, costs, lams = (
        np.concatenate([pair, grid]),
        np.concatenate([pair_cost, grid_cost]),
        np.concatenate([pair_lam, grid_lam]),
    )
    if ascent is not None and ascent.g is not None:
        # The uncapped optimum and rings around it: a binding cap usually moves the optimum by a few degrees,
        # often less than the grid's spacing, and may make the uncapped optimum itself infeasible.
        near = _rings(ascent.g, circle)
        c_a, l_a = ev.batch(near, np.full(len(near), -1, dtype=np.int64))
        G, costs, lams = np.concatenate([G, near]), np.concatenate([costs, c_a]), np.concatenate([lams, l_a])
    feasible = np.flatnonzero(np.isfinite(costs))
    if feasible.size == 0:
        return infeasible(f"none of {k} sampled gravity directions nor the theorem's can be held")

    order = feasible[np.argsort(costs[feasible], kind="stable")]
    chosen: list[int] = []
    cos_sep = math.cos(REFINE_SEPARATION_RAD)
    for i in order:
        if all(float(G[i] @ G[j]) < cos_sep for j in chosen):
            chosen.append(int(i))
        if len(chosen) == REFINE_STARTS:
            break
    best_g, best_cost = G[chosen[0]], float(costs[chosen[0]])
    for i in chosen:
        g_r, cost_r, _ = _refine(ev, G[i], float(costs[i]), _warm(lams[i], solver), circle)
        if cost_r < best_cost:
            best_g, best_cost = g_r, cost_r
    ev.lam = None
    _, lam_b = ev.cost(best_g)
    grad_b = _tangent_gradient(best_g, ev.gradient(best_g, lam_b), circle)
    moved = False
    if float(np.linalg.norm(grad_b)) * REFINE_INIT_STEP_RAD > SMOOTH_MIN_RTOL * best_cost:
        # the descent stopped where V has a kink (not a smooth minimum): follow the crease
        g_p, cost_p, moved = _crease_search(ev, best_g, best_cost, circle)
    if moved:
        ev.lam = None
        cost_0, lam_0 = ev.cost(g_p)
        g_p, cost_p, _ = (
            _refine(ev, g_p, cost_0, lam_0, circle) if math.isfinite(cost_0) else (g_p, cost_p, None)
        )
        if cost_p < best_cost:
            best_g, best_cost = g_p, cost_p
    if prob.caps is not None:
        best_g, best_cost = _simplex_polish(ev, best_g, best_cost, circle)
    return _final(prob, solver, best_g, G[chosen[0]], result)


def _simplex_polish(
    ev: _Evaluator, g: Array, cost: float, circle: tuple[Array, Array] | None
) -> tuple[Array, float]:
    """Nelder–Mead on the tangent plane (line) at g, from where the gradient-based searches stopped.

    Where caps, cones and lift-offs meet, V has corners at which those searches stop short (seen: 0.2 %
    above a point 2° away); a simplex needs no gradient. POLISH_MAX_EVALS solves at most (~10 ms).
    """
    from scipy.optimize import minimize

    if circle is None:
        T = tangent_basis(g).T
    else:
        T = _circle_tangent(g, circle)[None, :]

    def direction(z: Array) -> Array:
        return _retract(g + z @ T, circle)

    def f(z: Array) -> float:
        ev.lam = None
        return ev.cost(direction(z))[0]

    k = T.shape[0]
    simplex = np.vstack([np.zeros(k), POLISH_INIT_STEP_RAD * np.eye(k)])
    r = minimize(
        f,
        np.zeros(k),
        method="Nelder-Mead",
        options={
            "initial_simplex": simplex,
            "xatol": POLISH_XTOL_RAD,
            "fatol": REFINE_COST_RTOL * cost,
            "maxfev": POLISH_MAX_EVALS,
        },
    )
    if math.isfinite(r.fun) and r.fun < cost:
        return direction(r.x), float(r.fun)
    return g, cost


def _rings(g: Array, circle: tuple[Array, Array] | None) -> Array:
    """The direction g and rings of CAP_RING_RADII_RAD around it (CAP_RING_POINTS each; ± on a circle)."""
    out = [g]
    if circle is None:
        t1, t2 = tangent_basis(g).T
        ang = 2.0 * math.pi * np.arange(CAP_RING_POINTS) / CAP_RING_POINTS
        for r in CAP_RING_RADII_RAD:
            ring = math.cos(r) * g + math.sin(r) * (np.cos(ang)[:, None] * t1 + np.sin(ang)[:, None] * t2)
            out.extend(ring)
    else:
        t = _circle_tangent(g, circle)
        for r in CAP_RING_RADII_RAD:
            out.extend([math.cos(r) * g + math.sin(r) * t, math.cos(r) * g - math.sin(r) * t])
    return np.ascontiguousarray(np.array(out))


def _final(
    prob: _Problem,
    solver: str,
    best_g: Array,
    g_sample: Array,
    result: Callable[[Array, FrictionSolution], Any],
) -> AttitudeResult:
    """The answer as a cold solve, as solve_contact_forces would give at that direction.

    Warm-started costs differ from cold ones by rounding, so a refinement that only moved by rounding is
    checked against the best sample solved the same way.
    """
    sol = _solve(prob, best_g, solver)
    if best_g is not g_sample:
        sol_0 = _solve(prob, g_sample, solver)
        if sol_0.cost <= sol.cost:
            best_g, sol = g_sample, sol_0
    return result(best_g, sol)


@dataclass(frozen=True)
class _Ascent:
    g: Array | None  # the best direction found, None when no seed's support problem was feasible
    cost: float  # its cost [N²] (an upper bound until solved cold), inf when g is None
    x: Array | None  # (n, d) contact-frame forces [units of m g] that hold the object at g with that cost
    failed: bool  # some seed's Newton solve failed (then "no g" proves nothing)
    seeds: int


def _ascent_seeds(circle: tuple[Array, Array] | None) -> Array:
    """Spread directions such that every open hemisphere (half-circle) holds one."""
    if circle is None:
        return fibonacci_sphere(ASCENT_SEEDS_SPHERE)
    return points_on_circle(
        *circle, 2.0 * math.pi * (np.arange(ASCENT_SEEDS_CIRCLE) + 0.5) / ASCENT_SEEDS_CIRCLE
    )


def _ascent_search(ev: _Evaluator, pair: Array, circle: tuple[Array, Array] | None) -> _Ascent:
    """The farthest-point ascent of the kernels from ±ĝ* and the spread seeds (no caps: V = (m g)²/r²).

    Without caps V is homogeneous: V(ĝ) = (m g)²/r(ĝ)², r the radius of the convex set K of moment-free totals
    the cones supply with ‖x‖ ≤ 1. Maximizing c·u over K for c = the current ĝ and stepping to the maximizer's
    direction raises r monotonically and stops at a KKT point, corners of K (creases of V, where a contact's
    force reaching zero) included, in tens of ~2 µs steps. A seed c need not be a feasible attitude: its
    support problem is feasible whenever K has a point u with c·u > 0, so if K ≠ {0} some seed of every
    hemisphere-covering set starts. Every seed takes ASCENT_SCOUT_STEPS steps; the best ASCENT_KEEP distinct
    ones within ASCENT_KEEP_RATIO of the best cost then run to convergence (local maxima far behind converge
    slowest, ~200 steps, and are dropped); a start that does not converge is finished by :func:`_refine`.
    """
    K = ev._K  # noqa: SLF001 - the evaluator's kernels
    assert K is not None, "the ascent runs on the kernels, never for solver='clarabel'"
    prob = ev.prob
    d = prob.grasp.dim
    seeds = np.concatenate([pair, _ascent_seeds(circle)])
    failed = False
    lam = np.zeros(1 + prob.wdim - d)

    def run(c: Array, steps: int) -> tuple[int, float, bool, Array, Array]:
        g_out = np.empty(d)
        x_out = np.empty((prob.grasp.n, d))
        st, v, _, converged = K.farthest(
            prob.A3,
            prob.mu,
            np.ascontiguousarray(c),
            steps,
            FARTHEST_STEP_TOL_RAD,
            _PARAMS,
            g_out,
            lam,
            x_out,
        )
        return st, v, converged, g_out, x_out

    scouted = []
    for c in seeds:
        st, v, converged, g_out, x_out = run(c, ASCENT_SCOUT_STEPS)
        if st != K.OPTIMAL:
            failed |= st != K.INFEASIBLE
            continue
        scouted.append((v, converged, _retract(g_out, circle), x_out))
    # cheapest first; among costs equal to ASCENT_TIE_RTOL, the nearest to ĝ* = pair[0] first
    v_least = min((t[0] for t in scouted), default=math.inf)
    scouted.sort(
        key=lambda t: (
            (0.0, -float(t[2] @ pair[0])) if t[0] <= v_least * (1.0 + ASCENT_TIE_RTOL) else (1.0, t[0])
        )
    )
    kept: list[tuple[float, bool, Array, Array]] = []
    cos_sep = math.cos(ASCENT_SEPARATION_RAD)
    for item in scouted:
        if item[0] > ASCENT_KEEP_RATIO * scouted[0][0]:
            break  # far behind the best after scouting: not worth converging
        if all(float(item[2] @ k[2]) < cos_sep for k in kept):
            kept.append(item)
        if len(kept) == ASCENT_KEEP:
            break
    best_g: Array | None = None
    best_x: Array | None = None
    best_cost = math.inf
    finals: list[tuple[float, Array, Array | None]] = []
    x_r: Array | None  # None once _refine has moved g_r away from the ascent's forces
    for v, converged, g_r, x_r in kept:
        if not converged:
            st, v2, converged, g_out, x_out = run(g_r, FARTHEST_MAX_ITER)
            if st == K.OPTIMAL and v2 <= v:
                v, g_r, x_r = v2, _retract(g_out, circle), x_out
        cost_r: float = v * ev.W2
        if not converged:
            ev.lam = None
            c0, lam0 = ev.cost(g_r)
            if math.isfinite(c0):
                g_r, cost_r, _ = _refine(ev, g_r, c0, lam0, circle)
                x_r = None
        finals.append((cost_r, g_r, x_r))
    if finals:
        # Equal optima (symmetric grasps have several): the one nearest the theorem's direction ĝ* = pair[0].
        least = min(c for c, _, _ in finals)
        ties = [f for f in finals if f[0] <= least * (1.0 + ASCENT_TIE_RTOL)]
        best_cost, best_g, best_x = max(ties, key=lambda f: float(f[1] @ pair[0]))
    return _Ascent(best_g, best_cost, best_x, failed, len(seeds))


def _warm(lam: Array, solver: str) -> Array | None:
    """A dual usable as a warm start (None for Clarabel, which has none)."""
    return None if solver == "clarabel" else np.array(lam)


def warm_up() -> None:
    """Compile (or load from numba's cache) every friction kernel, so the first real call is fast.

    ``make`` runs this once after installing; it takes ~20 s on a fresh install, well under a second after.
    """
    from handplan.core.statics import Grasp

    grasp = Grasp(
        [[0.03, 0.0, 0.0], [-0.03, 0.015, 0.0], [-0.03, -0.015, 0.0]],
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
        mass=0.2,
    )
    solve_contact_forces(grasp, [0.0, 0.0, -1.0], 0.8)
    optimal_attitude_friction(grasp, 0.8)
    planar = Grasp([[0.03, 0.0], [-0.03, 0.01]], [[1.0, 0.0], [-1.0, 0.0]], mass=0.2)
    optimal_attitude_friction(planar, 0.8)
