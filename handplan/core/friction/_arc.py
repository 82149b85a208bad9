"""The arc search: the local attitude search on the circle of balanced gravity directions, with caps or shifts.

Two contacts in 3D (and every 2D grasp) balance only the gravity directions of one circle (the plane through
the COM and both contacts, :func:`~handplan.core.friction._directions.search_circle`): the attitude search
is one-dimensional, V(θ) [N²] at ĝ(θ) = cos θ e₁ + sin θ e₂. With caps or least normal forces V is not
homogeneous (the farthest-point ascent does not apply) and its minima sit on creases where a contact is held
at a bound. On a line a crease is only a kink: a golden-section search brackets the minimum near each of the
best grid samples (± one grid spacing) and closes in on it to :data:`ARC_TOL_RAD` without derivatives,
kinks or not, in ~40 evaluations where gradient descent, crease search and a simplex polish took ~450.
Each evaluation is one solve of the prepared problem (:class:`~handplan.core.friction._evaluator.Evaluator`,
warm-started from the last optimal dual); an infeasible direction costs inf and is never chosen.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handplan.core.friction._directions import Circle
from handplan.core.friction._evaluator import Evaluator

__all__ = ["ARC_TOL_RAD", "arc_search"]

ARC_TOL_RAD = 1e-13  # the bracket is closed when it is this narrow [rad] (V rises ~10³ N²/rad off a kink)
_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0  # 1/φ: interior points there keep one for the next, narrower bracket

Array = NDArray[np.float64]


def _on_circle(theta: float, circle: Circle) -> Array:
    e1, e2 = circle
    return math.cos(theta) * e1 + math.sin(theta) * e2


def _golden(
    ev: Evaluator, circle: Circle, a: float, b: float, theta0: float, cost0: float
) -> tuple[float, float]:
    """(θ [rad], V(θ) [N²]) of the least cost found in [a, b] by golden sections, no worse than (θ0, cost0)."""
    best_t, best_v = theta0, cost0
    c = b - _INV_PHI * (b - a)
    d = a + _INV_PHI * (b - a)
    fc = ev.cost(_on_circle(c, circle))[0]
    fd = ev.cost(_on_circle(d, circle))[0]
    while b - a > ARC_TOL_RAD:
        if fc <= fd:  # the minimum of a unimodal V lies in [a, d]
            b, d, fd = d, c, fc
            c = b - _INV_PHI * (b - a)
            fc = ev.cost(_on_circle(c, circle))[0]
        else:
            a, c, fc = c, d, fd
            d = a + _INV_PHI * (b - a)
            fd = ev.cost(_on_circle(d, circle))[0]
        for t, v in ((c, fc), (d, fd)):
            if v < best_v:
                best_t, best_v = t, v
    return best_t, best_v


def arc_search(
    ev: Evaluator, G: Array, costs: Array, chosen: list[int], circle: Circle, spacing_rad: float
) -> tuple[Array, float]:
    """The least-cost direction (d,) on the circle and its V [N²], refined from the chosen samples of G.

    Args:
        ev: the prepared problem's evaluator (kernels or Clarabel).
        G: (k, d) sampled unit directions on the circle.
        costs: (k,) their V [N²] (inf where infeasible).
        chosen: indices of the samples to refine from (finite costs), best first.
        circle: the orthonormal pair (e₁, e₂) spanning the circle's plane.
        spacing_rad: the grid's spacing; each bracket is the sample ± this.

    Returns:
        The best direction found and its cost: never worse than the best chosen sample.
    """
    e1, e2 = circle
    best_g, best_v = G[chosen[0]], float(costs[chosen[0]])
    for i in chosen:
        t0 = math.atan2(float(G[i] @ e2), float(G[i] @ e1))
        t, v = _golden(ev, circle, t0 - spacing_rad, t0 + spacing_rad, t0, float(costs[i]))
        if v < best_v:
            best_g, best_v = _on_circle(t, circle), v
    return best_g, best_v
