"""The attitude that minimizes the contact forces with push-only fingers inside friction cones.

:func:`optimal_attitude_friction` minimizes V(ĝ) [N²], the least Σ‖f_i‖² of
:func:`~handplan.core.friction.solve.solve_contact_forces` at gravity direction ĝ, over the sphere of
directions (the circle in 2D and for two contacts in 3D; docs/theory.md §8). Its strategies, in the order
they are tried — each returns when it proves its answer, else hands on to the next:

1. **The theorem first.** The friction cost is never below the frictionless one, which is never below
   (m g)²/n; when the theorem's direction ĝ* (or −ĝ*) attains that bound inside the cones, it is the
   global optimum (``check_theorem=True``).
2. **Farthest-point ascent with seeds** (no caps; :mod:`~handplan.core.friction._ascent`). Without caps
   V = (m g)²/r(ĝ)², r the radial function of the convex set K of moment-free totals the cones supply: a
   monotone ascent to the farthest point of K from ±ĝ* and ASCENT_SEEDS_SPHERE spread seeds
   (ASCENT_SEEDS_CIRCLE on a circle), landing on creases (a contact's force reaching zero) exactly. When
   none of the seeds' support problems is feasible, no attitude is: every open hemisphere holds a seed.
   At a corner of K where the dual is unbounded, the ascent's own forces are the answer
   (``solver="farthest_ascent"``).
3. **With caps or least normal forces: the unbounded optimum, then rings + tangent ascent.** Caps
   and least normal forces (shifted cones) only remove force systems, so where the uncapped optimum's
   forces respect them it is the optimum too. Otherwise a
   Fibonacci grid (or a circle's) and rings of CAP_RING_RADII_RAD around the uncapped optimum are solved
   in compiled batches; on the sphere the tangent-plane ascent (:mod:`~handplan.core.friction._tangent`)
   runs from the best REFINE_STARTS distinct samples and lands on V's creases exactly. On a circle (one
   dimension) golden sections close in on the least cost within one grid spacing of each of those samples
   (:mod:`~handplan.core.friction._arc`). On the sphere with Clarabel, or where no tangent ascent
   converged: Riemannian gradient descent runs from those samples,
   gradient sampling follows a crease where the descent stopped at a kink, and a Nelder–Mead polish
   finishes at the corners where caps, cones and lift-offs meet (:mod:`~handplan.core.friction._descent`).
   The same grid and descent serve ``solver="clarabel"`` (no ascent) and an ascent that could not finish.
4. **Ties.** Symmetric grasps have several equal optima (within ASCENT_TIE_RTOL): the one nearest ĝ* is
   returned. The answer is always a cold solve at the chosen direction, as
   :func:`~handplan.core.friction.solve.solve_contact_forces` would give there.
5. **Remembered.** The last MEMO_SIZE searches are kept, keyed on their exact inputs (the grasp's bytes,
   μ, caps, shifts, options): a grasp search screens a candidate and then plans it, asking twice.
"""

from __future__ import annotations

import dataclasses
import math
import threading
from collections import OrderedDict
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly
from handplan.core.friction._arc import arc_search
from handplan.core.friction._ascent import ASCENT_TIE_RTOL, ascent_search
from handplan.core.friction._descent import REFINE_INIT_STEP_RAD, crease_search, refine, simplex_polish
from handplan.core.friction._directions import (
    Circle,
    circle_tangent,
    search_circle,
    sphere_grid,
    tangent_gradient,
)
from handplan.core.friction._evaluator import Evaluator
from handplan.core.friction._tangent import tangent_ascent
from handplan.core.friction.clarabel import FEASIBLE_TOL
from handplan.core.friction.cones import (
    ConeProblem,
    check_caps,
    check_least,
    check_mu,
    describe_caps,
    describe_least,
    describe_mu,
)
from handplan.core.friction.solution import FrictionSolution, RawSolution, package_solution
from handplan.core.friction.solve import check_solver, solve_contact_forces, solve_problem
from handplan.core.sphere import points_on_circle, tangent_basis
from handplan.core.statics import (
    AttitudeResult,
    Grasp,
    forces_push,
    paper_angles,
    rotation_gravity_down,
    theorem_gravity_dir,
)
from handplan.errors import GraspError

__all__ = ["GRID_POINTS_CIRCLE", "GRID_POINTS_SPHERE", "clear_cache", "optimal_attitude_friction", "warm_up"]

GRID_POINTS_SPHERE = 200  # Fibonacci directions sampled on the sphere (3D)
GRID_POINTS_CIRCLE = 120  # directions sampled on a circle (2D, or two contacts in 3D)
REFINE_STARTS = 3  # distinct best samples refined locally
REFINE_SEPARATION_RAD = 0.3  # two refinement starts are at least this far apart [rad]
THEOREM_COST_RTOL = 1e-9  # a cost within this (relative) of (m g)²/n attains the theorem's bound [-]
SMOOTH_MIN_RTOL = 1e-9  # a tangent gradient below this (× V per REFINE_INIT_STEP_RAD) is a smooth minimum [-]
CAP_RING_RADII_RAD = (0.01, 0.04, 0.1, 0.2)  # with caps: rings of starts around the uncapped optimum [rad]
CAP_RING_POINTS = 8  # directions per ring
MEMO_SIZE = 64  # searches remembered (a search screens a candidate, then plans it with the same inputs)

_MEMO: OrderedDict[tuple[object, ...], AttitudeResult] = OrderedDict()
_MEMO_LOCK = threading.Lock()

Array = NDArray[np.float64]
Result = Callable[[Array, FrictionSolution], AttitudeResult]


def optimal_attitude_friction(
    grasp: Grasp,
    mu: float,
    *,
    max_normal_force: float | ArrayLike | None = None,
    min_normal_force: float | ArrayLike | None = None,
    solver: str = "auto",
    grid_points: int | None = None,
    check_theorem: bool = True,
) -> AttitudeResult:
    """The attitude minimizing Σ‖f_i‖² [N²] with push-only contacts inside Coulomb friction cones.

    The strategies and their order are in the module docstring: the theorem's direction when its forces
    fit the cones; without caps a farthest-point ascent from ±ĝ* and spread seeds; with caps (or with
    ``solver="clarabel"``) a grid, rings around the uncapped optimum, gradient descent (the gradient is the
    dual, ∂V/∂ĝ = −2 (m g)² λ_force), a crease search and a simplex polish.

    Args:
        grasp: contacts, outward unit normals, mass and gravity.
        mu: Coulomb friction coefficient ≥ 0.
        max_normal_force: optional cap on each normal force [N], scalar or (n,).
        min_normal_force: optional least normal force [N], scalar or (n,): the cones are shifted (see
            :func:`~handplan.core.friction.solve.solve_contact_forces`). Like caps, it only removes force
            systems, so it is searched as caps are (step 3).
        solver: as for :func:`~handplan.core.friction.solve.solve_contact_forces`.
        grid_points: directions of the grid search (caps or Clarabel; default GRID_POINTS_SPHERE = 200 on the
            sphere, GRID_POINTS_CIRCLE = 120 on a circle).
        check_theorem: return the theorem's attitude at once when its forces fit the cones (default). With
            False the search runs regardless (used by tests to show it finds the same attitude).

    Returns:
        An :class:`~handplan.core.statics.AttitudeResult` with ``cost`` the friction cost, ``min_cost`` the
        theorem's (m g)²/n, ``mu`` and ``friction`` (the
        :class:`~handplan.core.friction.solution.FrictionSolution` at the optimum) filled. If no attitude
        is feasible, ``friction.feasible`` is False with a reason and ``cost`` is inf.

    Raises:
        GraspError: as for :func:`~handplan.core.friction.solve.solve_contact_forces`, or grid_points < 4.
    """
    mu_ = check_mu(mu)
    solver = check_solver(solver)
    caps = check_caps(max_normal_force, grasp.n)
    least = check_least(min_normal_force, grasp.n, caps)
    key = _memo_key(grasp, mu_, caps, least, solver, grid_points, check_theorem)
    with _MEMO_LOCK:
        hit = _MEMO.get(key)
        if hit is not None:
            _MEMO.move_to_end(key)
    if hit is not None:
        return dataclasses.replace(hit, angles=dict(hit.angles))
    out = _search(grasp, mu_, caps, least, solver, grid_points, check_theorem)
    with _MEMO_LOCK:
        _MEMO[key] = out
        while len(_MEMO) > MEMO_SIZE:
            _MEMO.popitem(last=False)
    return dataclasses.replace(out, angles=dict(out.angles))


def clear_cache() -> None:
    """Forget the remembered searches (MEMO_SIZE of them, keyed on their exact inputs)."""
    with _MEMO_LOCK:
        _MEMO.clear()


def _memo_key(
    grasp: Grasp,
    mu: float,
    caps: Array | None,
    least: Array | None,
    solver: str,
    grid_points: int | None,
    check_theorem: bool,
) -> tuple[object, ...]:
    """The exact inputs of a search, as bytes: equal keys have bit-identical grasps, cones and options."""

    def raw(a: Array | None) -> bytes | None:
        return None if a is None else np.ascontiguousarray(a, dtype=float).tobytes()

    return (
        grasp.contacts.shape,
        raw(grasp.contacts),
        raw(grasp.normals),
        float(grasp.mass),
        float(grasp.gravity),
        mu,
        raw(caps),
        raw(least),
        solver,
        grid_points,
        check_theorem,
    )


def _search(
    grasp: Grasp,
    mu_: float,
    caps: Array | None,
    least: Array | None,
    solver: str,
    grid_points: int | None,
    check_theorem: bool,
) -> AttitudeResult:
    """The search of :func:`optimal_attitude_friction`, on checked inputs (uncached)."""
    prob = ConeProblem.build(grasp, mu_, caps, least)
    if grid_points is not None and (isinstance(grid_points, bool) or int(grid_points) < 4):
        raise GraspError(f"grid_points must be an integer ≥ 4, got {grid_points!r}")
    circle = search_circle(grasp)
    ev = Evaluator(prob, solver)
    g_star = np.array(theorem_gravity_dir(grasp))

    def result(g: Array, sol: FrictionSolution) -> AttitudeResult:
        return AttitudeResult(
            gravity_dir_O=readonly(g),
            cost=sol.cost,
            forces=sol.forces,
            degenerate=grasp.degenerate,
            R_WO=readonly(rotation_gravity_down(g), copy=False),
            angles=paper_angles(g),
            min_cost=grasp.min_cost,
            theorem_gravity_dir_O=readonly(g_star),
            mu=mu_,
            friction=sol,
            pushes=forces_push(grasp, sol.forces) if sol.feasible else None,
        )

    def infeasible(why: str) -> AttitudeResult:
        sol_star = solve_problem(prob, g_star, solver)
        capped = "" if prob.caps is None else f" and {describe_caps(prob.caps)}"
        if prob.least is not None:
            capped += f" and {describe_least(prob.least)}"
        reason = (
            f"no attitude is feasible with {describe_mu(mu_)}{capped}: {why}; at the theorem's direction: "
            f"{sol_star.reason}"
        )
        return result(g_star, dataclasses.replace(sol_star, reason=reason))

    # 1. the theorem's direction and its antipode: the bound (m g)²/n attained there is the global optimum
    pair = np.stack([g_star, -g_star])
    pair_cost, pair_lam = ev.batch(pair, np.array([-1, -1], dtype=np.int64))
    if check_theorem:
        for k in range(2):
            if pair_cost[k] <= grasp.min_cost * (1.0 + THEOREM_COST_RTOL):
                return result(pair[k], solve_problem(prob, pair[k], solver, _warm(pair_lam[k], solver)))

    # 2. the farthest-point ascent (kernels only)
    ascent = None if solver == "clarabel" else ascent_search(ev, pair, circle)
    if ascent is not None and ascent.g is None and not ascent.failed:
        return infeasible(
            f"the fingers' pushes within the cones give no net force without a net moment (certified along "
            f"{ascent.seeds} directions that cover every half-{'sphere' if circle is None else 'circle'})"
        )
    if not prob.bounded and ascent is not None and ascent.g is not None:
        sol = solve_problem(prob, ascent.g, solver)
        if sol.feasible:
            return result(ascent.g, sol)
        if ascent.x is not None:
            # The optimum is at the edge of the feasible attitudes (a corner of K where the cones allow one
            # force solution only): the dual of a solve there is unbounded. The ascent's forces hold it.
            held = package_solution(
                prob, ascent.g, RawSolution("optimal", ascent.x, None, 0), "farthest_ascent"
            )
            if held.residual <= FEASIBLE_TOL * grasp.weight:
                return result(ascent.g, held)
    if prob.bounded and ascent is not None and ascent.g is not None:
        # 3. Caps (and least normal forces) only remove force systems, so V_capped ≥ V_uncapped ≥ the
        # uncapped optimum everywhere: where the uncapped optimum's forces respect them, it is the optimum.
        sol = solve_problem(prob, ascent.g, solver)
        if sol.feasible and sol.cost <= ascent.cost * (1.0 + THEOREM_COST_RTOL):
            return result(ascent.g, sol)

    # 3. the grid search: caps (V is not homogeneous), Clarabel, or an ascent that could not finish
    k = (
        int(grid_points)
        if grid_points is not None
        else GRID_POINTS_SPHERE
        if circle is None
        else GRID_POINTS_CIRCLE
    )
    if circle is None:
        grid, parent = sphere_grid(k)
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
    chosen = _distinct_best(G, costs, feasible)
    if prob.bounded and circle is None and solver != "clarabel":
        tangent = _tangent_best(ev, G, costs, chosen, pair[0])
        if tangent is not None:
            return _final(prob, solver, tangent, G[chosen[0]], result)
    if prob.bounded and circle is not None:  # one dimension: golden sections about the best samples
        best_g, _ = arc_search(ev, G, costs, chosen, circle, 2.0 * math.pi / k)
        return _final(prob, solver, best_g, G[chosen[0]], result)
    best_g, best_cost = _descend(ev, G, costs, lams, chosen, circle, solver)
    if prob.bounded:
        best_g, best_cost = simplex_polish(ev, best_g, best_cost, circle)
    return _final(prob, solver, best_g, G[chosen[0]], result)


def _tangent_best(ev: Evaluator, G: Array, costs: Array, chosen: list[int], g_star: Array) -> Array | None:
    """The best end of the tangent-plane ascents from the chosen samples (caps or shifts, on the sphere).

    None when no ascent converged (the descent, crease search and simplex then take over). Ends equal in cost
    to ASCENT_TIE_RTOL: the one nearest the theorem's direction g_star.
    """
    ends = [tangent_ascent(ev, G[i], float(costs[i])) for i in chosen]
    done = [e for e in ends if e.converged]
    if not done:
        return None
    least = min(e.cost for e in ends)
    if min(e.cost for e in done) > least * (1.0 + ASCENT_TIE_RTOL):
        return None  # an unfinished ascent got further than every finished one: let the descent finish it
    ties = [e for e in done if e.cost <= least * (1.0 + ASCENT_TIE_RTOL)]
    return max(ties, key=lambda e: float(e.g @ g_star)).g


def _distinct_best(G: Array, costs: Array, feasible: NDArray[np.intp]) -> list[int]:
    """Indices of the REFINE_STARTS cheapest samples, each at least REFINE_SEPARATION_RAD from the others."""
    order = feasible[np.argsort(costs[feasible], kind="stable")]
    chosen: list[int] = []
    cos_sep = math.cos(REFINE_SEPARATION_RAD)
    for i in order:
        if all(float(G[i] @ G[j]) < cos_sep for j in chosen):
            chosen.append(int(i))
        if len(chosen) == REFINE_STARTS:
            break
    return chosen


def _descend(
    ev: Evaluator,
    G: Array,
    costs: Array,
    lams: Array,
    chosen: list[int],
    circle: Circle | None,
    solver: str,
) -> tuple[Array, float]:
    """Gradient descent from each chosen sample, then the crease search where the best stopped at a kink."""
    best_g, best_cost = G[chosen[0]], float(costs[chosen[0]])
    for i in chosen:
        g_r, cost_r, _ = refine(ev, G[i], float(costs[i]), _warm(lams[i], solver), circle)
        if cost_r < best_cost:
            best_g, best_cost = g_r, cost_r
    ev.lam = None
    _, lam_b = ev.cost(best_g)
    grad_b = tangent_gradient(best_g, ev.gradient(best_g, lam_b), circle)
    moved = False
    if float(np.linalg.norm(grad_b)) * REFINE_INIT_STEP_RAD > SMOOTH_MIN_RTOL * best_cost:
        # the descent stopped where V has a kink (not a smooth minimum): follow the crease
        g_p, cost_p, moved = crease_search(ev, best_g, best_cost, circle)
    if moved:
        ev.lam = None
        cost_0, lam_0 = ev.cost(g_p)
        g_p, cost_p, _ = (
            refine(ev, g_p, cost_0, lam_0, circle) if math.isfinite(cost_0) else (g_p, cost_p, None)
        )
        if cost_p < best_cost:
            best_g, best_cost = g_p, cost_p
    return best_g, best_cost


def _rings(g: Array, circle: Circle | None) -> Array:
    """The direction g and rings of CAP_RING_RADII_RAD around it (CAP_RING_POINTS each; ± on a circle)."""
    out = [g]
    if circle is None:
        t1, t2 = tangent_basis(g).T
        ang = 2.0 * math.pi * np.arange(CAP_RING_POINTS) / CAP_RING_POINTS
        for r in CAP_RING_RADII_RAD:
            out.extend(math.cos(r) * g + math.sin(r) * points_on_circle(t1, t2, ang))
    else:
        t = circle_tangent(g, circle)
        for r in CAP_RING_RADII_RAD:
            out.extend([math.cos(r) * g + math.sin(r) * t, math.cos(r) * g - math.sin(r) * t])
    return np.ascontiguousarray(np.array(out))


def _final(prob: ConeProblem, solver: str, best_g: Array, g_sample: Array, result: Result) -> AttitudeResult:
    """The answer as a cold solve, as solve_contact_forces would give at that direction.

    Warm-started costs differ from cold ones by rounding, so a refinement that only moved by rounding is
    checked against the best sample solved the same way.
    """
    sol = solve_problem(prob, best_g, solver)
    if best_g is not g_sample:
        sol_0 = solve_problem(prob, g_sample, solver)
        if sol_0.cost <= sol.cost:
            best_g, sol = g_sample, sol_0
    return result(best_g, sol)


def _warm(lam: Array, solver: str) -> Array | None:
    """A dual usable as a warm start (None for Clarabel, which has none)."""
    return None if solver == "clarabel" else np.array(lam)


def warm_up() -> None:
    """Compile (or load from numba's cache) every friction kernel, so the first real call is fast.

    ``make install`` runs this once; it takes ~20 s on a fresh install, well under a second after (the cache
    is in handplan/core/friction/__pycache__).
    """
    grasp = Grasp(
        [[0.03, 0.0, 0.0], [-0.03, 0.015, 0.0], [-0.03, -0.015, 0.0]],
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
        mass=0.2,
    )
    solve_contact_forces(grasp, [0.0, 0.0, -1.0], 0.8)
    optimal_attitude_friction(grasp, 0.8)
    planar = Grasp([[0.03, 0.0], [-0.03, 0.01]], [[1.0, 0.0], [-1.0, 0.0]], mass=0.2)
    optimal_attitude_friction(planar, 0.8)
    # one warm-started solve at a direction (the tangent ascent's Python steps call it alone)
    ev = Evaluator(ConeProblem.build(grasp, 0.8, None, None), "auto")
    ev.cost(np.array([0.0, 0.0, -1.0]))
    ev.cost(np.array([0.0, 0.1, -1.0]) / math.hypot(0.1, 1.0))
