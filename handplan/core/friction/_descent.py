"""Local refinement of the attitude search: gradient descent, a crease search and a simplex polish.

From a good start ĝ₀ (a grid sample, the ascent's answer) these lower V(ĝ) [N²] on the sphere (circle):

- :func:`refine` — Riemannian gradient descent with Barzilai–Borwein steps and Armijo backtracking, the
  gradient being the dual (∂V/∂ĝ = −2 (m g)² λ_force);
- :func:`crease_search` — gradient sampling (Burke, Lewis & Overton) where V has a kink: the creases where
  a contact's force reaches zero and the cheapest contact set changes, along which descent zigzags;
- :func:`simplex_polish` — Nelder–Mead in the tangent plane, which needs no gradient, for the corners where
  caps, cones and lift-offs meet (caps only).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handplan.core.friction._directions import Circle, circle_tangent, retract, tangent_gradient
from handplan.core.friction._evaluator import Evaluator
from handplan.core.friction.solve import ARMIJO_C
from handplan.core.sphere import points_on_circle, tangent_basis

__all__ = ["REFINE_INIT_STEP_RAD", "crease_search", "refine", "simplex_polish"]

REFINE_MAX_ITER = 200  # local descent iterations per start
REFINE_STEP_TOL_RAD = 1e-8  # stop when a step moves less than this [rad]
REFINE_COST_RTOL = 1e-13  # ... or lowers the cost by less than this fraction [-]
REFINE_INIT_STEP_RAD = 0.05  # the first trial step of the local descent [rad]
PATTERN_INIT_STEP_RAD = 0.05  # first sampling radius of the crease search that follows the descent [rad]
PATTERN_DIRECTIONS = 8  # gradients sampled around the point per crease-search step
PATTERN_MIN_STEP_RAD = 1e-7  # the crease search stops below this radius [rad]
CREASE_COST_RTOL = 1e-10  # ... or when a step lowers the cost by less than this fraction (flat valleys) [-]
POLISH_INIT_STEP_RAD = 0.03  # with caps: the first simplex of the final Nelder–Mead polish [rad]
POLISH_XTOL_RAD = 1e-8  # ... stops when the simplex is this small [rad]
POLISH_MAX_EVALS = 300  # ... or after this many solves

Array = NDArray[np.float64]


def refine(
    ev: Evaluator, g: Array, cost: float, lam: Array | None, circle: Circle | None
) -> tuple[Array, float, Array | None]:
    """Riemannian gradient descent (Barzilai–Borwein steps, Armijo backtracking) on the sphere/circle.

    From g (d,) with cost V [N²] and its dual lam (None: a finite-difference gradient); returns (ĝ, V, λ).
    """
    W2 = ev.W2
    ev.lam = None if lam is None else lam.copy()
    grad = tangent_gradient(g, ev.gradient(g, lam), circle)
    alpha = REFINE_INIT_STEP_RAD / max(float(np.linalg.norm(grad)), 1e-300)
    for _ in range(REFINE_MAX_ITER):
        gn2 = float(grad @ grad)
        if gn2 == 0.0 or not math.isfinite(gn2) or not math.isfinite(alpha):
            break  # a finite-difference gradient next to infeasible directions can be inf or NaN
        while True:
            g_t = retract(g - alpha * grad, circle)
            cost_t, lam_t = ev.cost(g_t)
            if cost_t <= cost - ARMIJO_C * alpha * gn2:
                break
            alpha *= 0.5
            ev.lam = None if lam is None else lam.copy()
            if alpha * math.sqrt(gn2) < REFINE_STEP_TOL_RAD:
                return g, cost, lam
        grad_t = tangent_gradient(g_t, ev.gradient(g_t, lam_t), circle)
        s, y = g_t - g, grad_t - grad
        moved = float(np.linalg.norm(s))
        gain = cost - cost_t
        g, cost, lam, grad = g_t, cost_t, lam_t, grad_t
        if moved < REFINE_STEP_TOL_RAD or gain <= REFINE_COST_RTOL * cost:
            break
        sy = float(s @ y)
        alpha = float(s @ s) / sy if sy > 1e-30 * W2 else 2.0 * alpha  # BB1 step
    return g, cost, lam


def _min_norm_hull_point(P: Array) -> Array:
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


def crease_search(ev: Evaluator, g: Array, cost: float, circle: Circle | None) -> tuple[Array, float, bool]:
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
        grads = [tangent_gradient(g, ev.gradient(g, lam0), circle)]
        if circle is None:
            t1, t2 = tangent_basis(g).T
            dirs = points_on_circle(t1, t2, ang)
        else:
            t = circle_tangent(g, circle)
            dirs = np.stack([t, -t])
        for u in dirs:
            g_s = retract(g + eps * u, circle)
            ev.lam = None if lam0 is None else lam0.copy()
            c_s, lam_s = ev.cost(g_s)
            if lam_s is not None:
                gr_s = ev.gradient(g_s, lam_s)
                grads.append(tangent_gradient(g, gr_s, circle))
        d = _min_norm_hull_point(np.array(grads))
        dn = float(np.linalg.norm(d))
        step = 4.0 * eps
        found = False
        while dn > 0.0 and step >= 0.25 * eps:
            g_t = retract(g - step * d / dn, circle)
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


def simplex_polish(ev: Evaluator, g: Array, cost: float, circle: Circle | None) -> tuple[Array, float]:
    """Nelder–Mead on the tangent plane (line) at g, from where the gradient-based searches stopped.

    Where caps, cones and lift-offs meet, V has corners at which those searches stop short (seen: 0.2 %
    above a point 2° away); a simplex needs no gradient. POLISH_MAX_EVALS solves at most (~10 ms).
    """
    from scipy.optimize import minimize

    if circle is None:
        T = tangent_basis(g).T
    else:
        T = circle_tangent(g, circle)[None, :]

    def direction(z: Array) -> Array:
        return retract(g + z @ T, circle)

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
