"""The least contact forces inside Coulomb friction cones at one gravity direction: :func:`solve_contact_forces`.

With friction the fingers can only push, and only within their cones. For a gravity direction ĝ (in O) the
contact forces solve the second-order cone program (SOCP)::

    minimize    Σ ‖f_i‖²                                   [N²]
    subject to  G f = −m g [ĝ; 0]                          (static equilibrium about the COM)
                f_n,i = −f_i·n_i ≥ 0                       (n_i the OUTWARD normal: the finger pushes in)
                ‖f_i + f_n,i n_i‖ ≤ μ f_n,i                (tangential part inside the cone)
                f_n,i ≤ f_max,i                            (optional cap on the normal force)
                ‖f_t,i‖ ≤ μ (f_n,i − f_min,i)               (optional least normal force: the cone shifted)

Two solvers give the same answers (tests/test_friction.py checks them against each other and against cvxpy):

``"dual_newton"`` (default, ``solver="auto"``)
    A purpose-built semismooth Newton method on the *dual*, which has only 6 variables in 3D (3 in 2D)
    whatever the number of contacts. Writing K for the product of the (capped) cones, the Lagrangian
    minimizer over K is the projection f(λ) = Π_K(Gᵀλ), which has a closed form per contact
    (:mod:`~handplan.core.friction.cones`); the concave dual q(λ) = λᵀb + ½‖Gᵀλ − Π_K(Gᵀλ)‖² − ½‖Gᵀλ‖² has
    gradient b − G f(λ). Newton steps on q with the generalized Hessian G ∂Π_K Gᵀ (plus a
    Levenberg–Marquardt term) and an Armijo line search stop when ‖G f(λ) − b‖ is below tolerance; then
    f(λ) is inside the cones by construction and minimizes the Lagrangian, so it is the optimum (KKT). At a
    degenerate optimum (a contact at the apex of its shifted cone, where the dual is not unique) Newton can
    stall with the residual near 1e-9: a step that no longer halves a residual below NEWTON_STALL_TOL ends
    the solve there, f(λ) being the optimum for a right-hand side that far away (Clarabel's answers are
    accepted at 1e-7). When
    the iterates diverge the direction y = λ/‖λ‖ is checked as a Farkas certificate: bᵀy > max_{f∈K} yᵀG f
    proves that no forces inside the cones (and caps) balance the weight. If Newton neither converges nor
    certifies, the problem is re-solved by Clarabel. The iteration runs as compiled numba kernels
    (handplan/core/friction/_kernels.py) on plain float64 arrays.
``"clarabel"``
    The reference: Drake's MathematicalProgram solved by Clarabel (:mod:`~handplan.core.friction.clarabel`).

Forces are solved in units of the weight m g and with moments divided by a characteristic length (the
largest contact distance from the COM), so tolerances are relative (the scaled problem:
:class:`~handplan.core.friction.cones.ConeProblem`).

Infeasibility certificate. For any allowed x with A x = b: bᵀλ = ⟨Aᵀλ, x⟩ = Σ ⟨v_i, x_i⟩. A capped contact
contributes at most its support function cap_i·max(0, s_i + μ‖t_i‖); an uncapped one at most
‖Π_K(v_i)‖·‖x_i‖ (Moreau: the polar part of v_i has a non-positive product with x_i), with ‖x_i‖ bounded
by UNCAPPED_FORCE_BOUND weights. So bᵀλ > that bound proves that no such x exists.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly
from handplan.core.friction._compiled import kernels
from handplan.core.friction.clarabel import solve_clarabel
from handplan.core.friction.cones import (
    NO_CAPS,
    ConeProblem,
    check_caps,
    check_least,
    check_mu,
    check_normals,
    describe_caps,
    describe_least,
    describe_mu,
    unbalanced_reason,
)
from handplan.core.friction.solution import FrictionSolution, RawSolution, package_solution
from handplan.core.statics import EQUILIBRIUM_TOL, Grasp, unit_gravity_dir
from handplan.errors import GraspError

__all__ = [
    "ARMIJO_C",
    "PARAMS",
    "SOLVERS",
    "check_solver",
    "solve_contact_forces",
    "solve_loads",
    "solve_problem",
]

SOLVERS = ("auto", "dual_newton", "clarabel")

NEWTON_TOL = 1e-10  # equilibrium residual ‖G f − b‖∞ at convergence, in units of the weight m g [-]
NEWTON_STALL_TOL = 2e-9  # ... or when Newton stalls at a degenerate optimum (Clarabel's answers: 1e-7) [-]
NEWTON_MAX_ITER = (
    200  # Newton iterations before falling back to Clarabel (degenerate optima converge linearly)
)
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

Array = NDArray[np.float64]


def newton_params() -> Array:
    """The Newton tolerances as the kernels take them: a float vector in the order of their P_* indices."""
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
            NEWTON_STALL_TOL,
        ],
        dtype=float,
    )


PARAMS = newton_params()  # what every kernel call passes as prm

_FAIL_REASONS = {1: "singular Newton system", 2: "line search stalled"}


def fail_reason(code: int) -> str:
    """Why the dual Newton method gave up, from its kernel's fail code."""
    return _FAIL_REASONS.get(code, f"no convergence in {NEWTON_MAX_ITER} iterations")


def dual_newton(prob: ConeProblem, b: Array, lam0: Array | None = None) -> RawSolution:
    """Semismooth Newton on the dual of the scaled SOCP (see the module docstring), warm-started at lam0."""
    K = kernels()
    n, d, m = prob.grasp.n, prob.grasp.dim, prob.wdim
    x = np.empty((n, d))
    lam = np.empty(m)
    warm = lam0 is not None
    lam_in = np.asarray(lam0, dtype=float) if warm else lam
    status, code, it = K.newton(
        prob.A3,
        prob.AAt_inv,
        b,
        prob.mu,
        prob.caps_arr,
        prob.caps is not None,
        prob.lo_arr,
        lam_in,
        warm,
        PARAMS,
        x,
        lam,
    )
    if status == K.OPTIMAL:
        return RawSolution("optimal", x, lam, it)
    if status == K.INFEASIBLE:
        return RawSolution(
            "infeasible", None, lam, it, certificate_reason(prob.grasp, prob.mu, prob.caps, lam, prob.least)
        )
    return RawSolution("failed", None, None, it, fail_reason(code))


def certificate_reason(g: Grasp, mu: float, caps: Array | None, y: Array, least: Array | None = None) -> str:
    """Why no forces exist, from the Farkas direction y (m,) the dual Newton method certified."""
    d = g.dim
    bound = (
        f"their caps ({describe_caps(caps)})"
        if caps is not None
        else f"{UNCAPPED_FORCE_BOUND:.0e} × the weight"
    )
    # (uncapped: no forces of norm below that bound exist; see the module docstring)
    if least is not None:
        bound += f" and at least {describe_least(least)}"
    return (
        f"no contact forces inside the friction cones ({describe_mu(mu)}) with normal forces below {bound} "
        f"balance the weight {g.weight:.4g} N: every allowed force has a non-positive component along the "
        f"wrench direction {np.round(y[:d], 4).tolist()} (force) / {np.round(y[d:], 4).tolist()} (moment/L) "
        "that holding the weight needs positive"
    )


def solve_problem(prob: ConeProblem, g: Array, solver: str, lam0: Array | None = None) -> FrictionSolution:
    """The forces of ``prob`` at unit gravity direction g (d,) by ``solver`` (checked), warm-started at lam0."""
    b, reason = prob.rhs(g)
    if reason is not None:
        return package_solution(
            prob, g, RawSolution("infeasible", None, None, 0, reason), "equilibrium check"
        )
    if solver == "clarabel":
        return package_solution(prob, g, solve_clarabel(prob, b), "clarabel")
    raw = dual_newton(prob, b, lam0)
    if raw.status != "failed":
        return package_solution(prob, g, raw, "dual_newton")
    return package_solution(
        prob, g, solve_clarabel(prob, b), f"clarabel (fallback: dual_newton {raw.reason})"
    )


def check_solver(solver: Any) -> str:
    """``solver`` if it is one of SOLVERS; GraspError otherwise."""
    if solver not in SOLVERS:
        raise GraspError(f"unknown solver {solver!r}; solvers are: {', '.join(SOLVERS)}")
    return str(solver)


def solve_contact_forces(
    grasp: Grasp,
    gravity_dir: ArrayLike,
    mu: float,
    max_normal_force: float | ArrayLike | None = None,
    *,
    min_normal_force: float | ArrayLike | None = None,
    solver: str = "auto",
) -> FrictionSolution:
    """The least contact forces Σ‖f_i‖² that hold the object inside Coulomb friction cones.

    Args:
        grasp: contacts, outward unit normals (required), mass and gravity, in O at the COM.
        gravity_dir: (d,) direction gravity points, in O (normalized here).
        mu: Coulomb friction coefficient, finite and ≥ 0 (0 = frictionless contacts).
        max_normal_force: optional cap on each normal force [N], a scalar or (n,), positive.
        min_normal_force: optional least normal force [N], a scalar or (n,), ≥ 0 and below the caps: each
            cone is shifted, ‖f_t,i‖ ≤ μ (f_n,i − f_min,i) (a planning margin: no idle finger).
        solver: ``"auto"`` (purpose-built dual Newton with a Clarabel fallback), ``"dual_newton"`` (the same),
            or ``"clarabel"`` (Drake MathematicalProgram + Clarabel, the reference).

    Returns:
        A :class:`FrictionSolution`; an infeasible problem is a result with ``feasible=False`` and a reason.

    Raises:
        GraspError: mu negative or not finite, normals missing or pointing into the object, a cap that is
            not positive, a bad gravity_dir, or an unknown solver.
    """
    mu_ = check_mu(mu)
    solver = check_solver(solver)
    caps = check_caps(max_normal_force, grasp.n)
    least = check_least(min_normal_force, grasp.n, caps)
    if solver == "clarabel":
        prob = ConeProblem.build(grasp, mu_, caps, least)
        return solve_problem(prob, unit_gravity_dir(grasp, gravity_dir), solver)
    normals = check_normals(grasp)
    g = unit_gravity_dir(grasp, gravity_dir)
    K = kernels()
    W = grasp.weight
    capped = caps is not None
    status, code, it, f, fn, ft, use, cost, res, lam, mom = K.solve_one(
        grasp.contacts,
        normals,
        g,
        W,
        mu_,
        NO_CAPS if caps is None else caps / W,
        capped,
        NO_CAPS if least is None else least / W,
        grasp.rank_deficient,
        NO_CAPS,
        False,
        PARAMS,
    )
    if status == K.FAILED:  # rare: the reference solver decides
        prob = ConeProblem.build(grasp, mu_, caps, least)
        b, _ = prob.rhs(g)
        return package_solution(
            prob, g, solve_clarabel(prob, b), f"clarabel (fallback: dual_newton {fail_reason(code)})"
        )
    g = readonly(g, copy=False)
    caps_ro = None if caps is None else readonly(caps, copy=False)
    least_ro = None if least is None else readonly(least, copy=False)
    f, fn, ft, use = (readonly(a, copy=False) for a in (f, fn, ft, use))  # the kernel's fresh arrays, frozen
    if status == K.OPTIMAL:
        dual = readonly(lam, copy=False)
        return FrictionSolution(
            True, f, fn, ft, use, cost, None, "dual_newton", g, mu_, caps_ro, it, res, dual, least_ro
        )
    if status == K.INFEASIBLE:
        reason, solver_name = certificate_reason(grasp, mu_, caps, lam, least), "dual_newton"
    else:
        reason, solver_name = unbalanced_reason(grasp, g, mom), "equilibrium check"
    return FrictionSolution(
        False, f, fn, ft, use, math.inf, reason, solver_name, g, mu_, caps_ro, it, math.nan, None, least_ro
    )


def _solve_many(prob: ConeProblem, G: Array) -> tuple[list[Any], Array]:
    """The optimal solutions of ``prob`` at the loads G (K, d) [units of m g], from one kernel call.

    Per load, (f_O, f_n, f_t, use, cost [N²], residual, iterations, λ) as read-only arrays, or
    None where the kernel's cold Newton solve is not optimal (the caller solves that one on its own);
    and the kernel's status per load (K,).
    """
    K_ = kernels()
    n, m, d = prob.A3.shape
    k = G.shape[0]
    normals = prob.grasp.normals
    assert normals is not None  # ConeProblem.build checked them
    f, ft = np.empty((k, n, d)), np.empty((k, n, d))
    fn, use = np.empty((k, n)), np.empty((k, n))
    out = np.zeros((k, 4 + m))
    K_.solve_many(
        prob.R, prob.A3, prob.AAt_inv, prob.y_arr, prob.grasp.rank_deficient, normals,
        np.ascontiguousarray(G), prob.grasp.weight, prob.mu, prob.caps_arr, prob.caps is not None,
        prob.lo_arr, prob.length, PARAMS, f, fn, ft, use, out,
    )  # fmt: skip
    lam = out[:, 4:]
    for a in (f, fn, ft, use, lam):
        a.setflags(write=False)  # the results' rows are views of these
    rows: list[Any] = [
        (f[i], fn[i], ft[i], use[i], float(out[i, 2]), float(out[i, 3]), int(out[i, 1]), lam[i])
        if out[i, 0] == K_.OPTIMAL
        else None
        for i in range(k)
    ]
    return rows, out[:, 0]


def solve_loads(
    grasp: Grasp,
    loads_O: ArrayLike,
    mu: float,
    max_normal_force: float | ArrayLike | None = None,
    *,
    min_normal_force: float | ArrayLike | None = None,
    stop_at_infeasible: bool = False,
) -> list[FrictionSolution]:
    """The least contact forces that hold each of k loads through the COM, the grasp prepared once.

    A load L [N] (the weight and a push together, say) is a weight of another size and direction: the
    forces balance it exactly as :func:`solve_contact_forces` balances the weight of a grasp of mass |L|/g
    at gravity direction L/|L|. Here the cone problem is built once and each load is a right-hand side
    L/(m g) in units of the grasp's own weight (caps and least normal forces are in newtons, so they do
    not change with the load). A load that cannot be held is solved again as its own grasp, so that its
    reason names that load.

    Args:
        grasp: contacts, outward normals, mass and gravity, in O at the COM.
        loads_O: (k, d) loads on the object [N], in O; a zero row is not allowed.
        mu: Coulomb friction coefficient, as for :func:`solve_contact_forces`.
        max_normal_force: optional cap on each normal force [N], a scalar or (n,).
        min_normal_force: optional least normal force [N], a scalar or (n,) (the shifted cones).
        stop_at_infeasible: return at the first load no forces hold (its solution last, its reason the
            prepared problem's, not solved again; an unbalanced pinch moment, solver "equilibrium check",
            does not stop): a screen that only asks whether all are held.

    Returns:
        One :class:`FrictionSolution` per load (up to the first infeasible one with
        ``stop_at_infeasible``), its ``gravity_dir_O`` the load's direction.

    Raises:
        GraspError: as for :func:`solve_contact_forces`, or a load that is not finite or is zero.
    """
    L = np.asarray(loads_O, dtype=float)
    if L.ndim != 2 or L.shape[1] != grasp.dim:
        raise GraspError(f"loads_O must have shape (k, {grasp.dim}), got {L.shape}")
    sizes = np.linalg.norm(L, axis=1)
    if not (np.all(np.isfinite(L)) and np.all(sizes > 0.0)):
        raise GraspError("every load must be finite and non-zero")
    mu_ = check_mu(mu)
    caps = check_caps(max_normal_force, grasp.n)
    least = check_least(min_normal_force, grasp.n, caps)
    prob = ConeProblem.build(grasp, mu_, caps, least)
    W = grasp.weight
    # every load at once in the kernel; the optimal ones packaged here
    fast, status = _solve_many(prob, L / W)
    nan_n, nan_nd = readonly(np.full(grasp.n, np.nan)), readonly(np.full((grasp.n, grasp.dim), np.nan))
    caps_ro = None if caps is None else readonly(caps)
    least_ro = None if least is None else readonly(least)
    out: list[FrictionSolution] = []
    for k, (load, size) in enumerate(zip(L, sizes, strict=True)):
        if fast[k] is not None:
            f, fn, ft, use, cost, res, it, lam = fast[k]
            out.append(
                FrictionSolution(
                    True, f, fn, ft, use, cost, None, "dual_newton", readonly(load / size), mu_, caps_ro, it, res,
                    lam, least_ro,
                )
            )  # fmt: skip
            continue
        g = load / size
        if status[k] == kernels().UNBALANCED:
            moment = -float(g @ prob.y_arr[: grasp.dim])  # of the load as its own grasp's unit gravity
            if abs(moment) > EQUILIBRIUM_TOL:  # what that grasp's solve would find first, and say
                reason = unbalanced_reason(grasp, g, moment)
                out.append(
                    FrictionSolution(
                        False, nan_nd, nan_n, nan_nd, nan_n, math.inf, reason, "equilibrium check", readonly(g),
                        mu_, caps_ro, 0, math.nan, None, least_ro,
                    )
                )  # fmt: skip
                continue
        sol = solve_problem(prob, load / W, "auto")  # not optimal in the kernel: solved and named one by one
        if sol.feasible:
            out.append(dataclasses.replace(sol, gravity_dir_O=readonly(load / size)))
            continue
        if stop_at_infeasible:  # the screen's question needs no load-named reason
            out.append(dataclasses.replace(sol, gravity_dir_O=readonly(load / size)))
            if sol.solver != "equilibrium check":
                break
            continue
        loaded = Grasp(grasp.contacts, grasp.normals, mass=size / grasp.gravity, gravity=grasp.gravity)
        out.append(solve_contact_forces(loaded, load / size, mu_, caps, min_normal_force=least))
    return out
