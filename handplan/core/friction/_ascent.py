"""The farthest-point ascent: the attitude search without caps, run from spread seeds.

Without caps V is homogeneous in the forces, V(ĝ) = (m g)²/r(ĝ)² with r the radial function of the convex
set K of moment-free total forces the cones supply with ‖x‖ ≤ 1, so the least cost is the farthest point of
K. Each step of the kernel (``_kernels.farthest``) maximizes c·u over K for c the current direction and
turns c to the maximizer: r rises monotonically and stops at a KKT point, corners of K (the creases of V,
where a contact's force reaches zero) included. :func:`ascent_search` runs it from the theorem's direction,
its antipode and a hemisphere-covering set of seeds (:func:`ascent_seeds`), scouts them all, finishes the
best few and breaks ties toward the theorem's direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handplan.core.friction._descent import refine
from handplan.core.friction._directions import Circle, retract
from handplan.core.friction._evaluator import Evaluator
from handplan.core.friction.solve import PARAMS
from handplan.core.sphere import fibonacci_sphere, points_on_circle

__all__ = ["Ascent", "ascent_search", "ascent_seeds"]

FARTHEST_MAX_ITER = 300  # fixed-point steps per start of the farthest-point ascent (uncapped problems)
ASCENT_SEEDS_SPHERE = 12  # spread starts of the ascent on the sphere (Fibonacci; every hemisphere holds one)
ASCENT_SEEDS_CIRCLE = 8  # ... and on a circle (2D, two contacts in 3D)
ASCENT_SCOUT_STEPS = 8  # every seed's first steps; then only the best few continue
ASCENT_KEEP = 3  # seeds run to convergence: the best distinct ones after scouting
ASCENT_KEEP_RATIO = 1.5  # ... whose cost after scouting is within this factor of the best's [-]
ASCENT_TIE_RTOL = 1e-9  # optima this close in cost are equal: the one nearest ĝ* is returned [-]
ASCENT_SEPARATION_RAD = 0.05  # two scouted directions closer than this are one (the worse is dropped) [rad]
FARTHEST_STEP_TOL_RAD = 1e-10  # it has converged when a step turns ĝ by less than this [rad]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Ascent:
    """What the ascent found.

    Attributes:
        g: (d,) the best direction found, None when no seed's support problem was feasible.
        cost: its cost [N²] (an upper bound until solved cold), inf when g is None.
        x: (n, d) contact-frame forces [units of m g] that hold the object at g with that cost, or None once
            a refinement moved g away from them.
        failed: some seed's Newton solve failed (then "no g" proves nothing).
        seeds: how many starts were tried (±ĝ* and the spread seeds).
    """

    g: Array | None
    cost: float
    x: Array | None
    failed: bool
    seeds: int


def ascent_seeds(circle: Circle | None) -> Array:
    """Spread directions such that every open hemisphere (half-circle) holds one."""
    if circle is None:
        return fibonacci_sphere(ASCENT_SEEDS_SPHERE)
    return points_on_circle(
        *circle, 2.0 * math.pi * (np.arange(ASCENT_SEEDS_CIRCLE) + 0.5) / ASCENT_SEEDS_CIRCLE
    )


def ascent_search(ev: Evaluator, pair: Array, circle: Circle | None) -> Ascent:
    """The farthest-point ascent of the kernels from ±ĝ* and the spread seeds (no caps: V = (m g)²/r²).

    Without caps V is homogeneous: V(ĝ) = (m g)²/r(ĝ)², r the radius of the convex set K of moment-free totals
    the cones supply with ‖x‖ ≤ 1. Maximizing c·u over K for c = the current ĝ and stepping to the maximizer's
    direction raises r monotonically and stops at a KKT point, corners of K (creases of V, where a contact's
    force reaching zero) included, in tens of ~2 µs steps. A seed c need not be a feasible attitude: its
    support problem is feasible whenever K has a point u with c·u > 0, so if K ≠ {0} some seed of every
    hemisphere-covering set starts. Every seed takes ASCENT_SCOUT_STEPS steps; the best ASCENT_KEEP distinct
    ones within ASCENT_KEEP_RATIO of the best cost then run to convergence (local maxima far behind converge
    slowest, ~200 steps, and are dropped); a start that does not converge is finished by
    :func:`~handplan.core.friction._descent.refine`.
    """
    K = ev.K
    assert K is not None, "the ascent runs on the kernels, never for solver='clarabel'"
    prob = ev.prob
    d = prob.grasp.dim
    seeds = np.concatenate([pair, ascent_seeds(circle)])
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
            PARAMS,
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
        scouted.append((v, converged, retract(g_out, circle), x_out))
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
    x_r: Array | None  # None once refine has moved g_r away from the ascent's forces
    for v, converged, g_r, x_r in kept:
        if not converged:
            st, v2, converged, g_out, x_out = run(g_r, FARTHEST_MAX_ITER)
            if st == K.OPTIMAL and v2 <= v:
                v, g_r, x_r = v2, retract(g_out, circle), x_out
        cost_r: float = v * ev.W2
        if not converged:
            ev.lam = None
            c0, lam0 = ev.cost(g_r)
            if math.isfinite(c0):
                g_r, cost_r, _ = refine(ev, g_r, c0, lam0, circle)
                x_r = None
        finals.append((cost_r, g_r, x_r))
    if finals:
        # Equal optima (symmetric grasps have several): the one nearest the theorem's direction ĝ* = pair[0].
        least = min(c for c, _, _ in finals)
        ties = [f for f in finals if f[0] <= least * (1.0 + ASCENT_TIE_RTOL)]
        best_cost, best_g, best_x = max(ties, key=lambda f: float(f[1] @ pair[0]))
    return Ascent(best_g, best_cost, best_x, failed, len(seeds))
