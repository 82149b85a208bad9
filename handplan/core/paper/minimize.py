"""An independent numerical minimum of a cost over gravity directions, to check the closed form against.

A dense grid on the sphere (:func:`~handplan.core.sphere.fibonacci_sphere`) or circle
(:func:`~handplan.core.sphere.circle_points`), then scipy's Nelder–Mead in the tangent plane from the best
few distinct grid points. It knows nothing of the theorem: it only evaluates the cost.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize

from handplan.core._arrays import readonly
from handplan.core.sphere import circle_points, fibonacci_sphere, tangent_basis
from handplan.core.statics import Grasp, contact_force_cost_batch

__all__ = [
    "GRID_POINTS_CIRCLE",
    "GRID_POINTS_SPHERE",
    "N_STARTS",
    "CostFn",
    "NumericalMinimum",
    "grasp_cost",
    "line_angle",
    "lower_sign",
    "numerical_minimum",
]

Array = NDArray[np.float64]
CostFn = Callable[[Array], Array]  # (B, d) unit gravity directions -> (B,) costs

GRID_POINTS_SPHERE = 4000  # Fibonacci points on S² for the coarse search [-]
GRID_POINTS_CIRCLE = 720  # points on S¹ [-]
N_STARTS = 4  # local refinements from the best distinct grid points [-]
REFINE_XTOL = 1e-11  # tangent-step tolerance of the local refinement [rad]
REFINE_MAXITER = 4000  # Nelder–Mead iterations per start [-]
START_SEPARATION = 0.2  # grid starts closer than this (as lines, ±ĝ) are one start [rad]
METHOD = "scipy Nelder–Mead"


@dataclass(frozen=True)
class NumericalMinimum:
    """A numerical minimum of a cost over unit gravity directions.

    Attributes:
        gravity_dir: (d,) the minimizing unit direction.
        cost: the least cost found.
        method: "scipy Nelder–Mead after a ``grid``-point grid".
        grid: number of grid points.
    """

    gravity_dir_O: Array
    cost: float
    method: str
    grid: int


def _refine(f: Callable[[Array], float], u0: Array, step: float) -> tuple[Array, float]:
    """Nelder–Mead from u0 in its tangent plane, the initial simplex of edge ``step`` [rad]; (u, f(u))."""
    B = tangent_basis(u0)

    def unit(x: Array) -> Array:
        v = u0 + B @ x
        return v / np.linalg.norm(v)

    k1 = B.shape[1]
    simplex = np.vstack([np.zeros(k1), step * np.eye(k1)])
    res = minimize(
        lambda x: f(unit(x)),
        np.zeros(k1),
        method="Nelder-Mead",
        options={"initial_simplex": simplex, "xatol": REFINE_XTOL, "fatol": 0.0, "maxiter": REFINE_MAXITER},
    )
    u = unit(res.x)
    return u, f(u)


def numerical_minimum(
    cost: CostFn,
    dim: int,
    plane_normal: ArrayLike | None = None,
    grid: int | None = None,
    starts: int = N_STARTS,
) -> NumericalMinimum:
    """Minimize a cost over unit gravity directions: a dense grid, then local refinement from several starts.

    Args:
        cost: maps (B, dim) unit directions to (B,) costs (NaN = infeasible).
        dim: 2 or 3.
        plane_normal: (3,) restricts the search to the great circle perpendicular to it (two contacts in 3D).
        grid: grid size; defaults to GRID_POINTS_SPHERE on S², GRID_POINTS_CIRCLE on a circle.
        starts: number of distinct grid minima refined (scipy Nelder–Mead each).

    Returns:
        A :class:`NumericalMinimum` (the direction is the best over all starts; ±ĝ are not merged).
    """
    if plane_normal is not None:
        k = np.asarray(plane_normal, dtype=float)
        k = k / np.linalg.norm(k)
        E = tangent_basis(k)  # (3, 2): the feasible plane
    else:
        E = np.eye(dim)
    kdim = E.shape[1]
    count = grid or (GRID_POINTS_CIRCLE if kdim == 2 else GRID_POINTS_SPHERE)
    U = circle_points(count) if kdim == 2 else fibonacci_sphere(count)  # (count, kdim)
    vals = np.asarray(cost(U @ E.T), dtype=float)
    vals = np.where(np.isfinite(vals), vals, np.inf)
    spacing = 2.0 * math.pi / count if kdim == 2 else math.sqrt(4.0 * math.pi / count)
    chosen: list[Array] = []
    for i in np.argsort(vals):
        if not np.isfinite(vals[i]):
            break
        if all(abs(float(U[i] @ u)) < math.cos(START_SEPARATION) for u in chosen):
            chosen.append(U[i])
        if len(chosen) == starts:
            break

    def f(u: Array) -> float:
        v = float(np.asarray(cost((E @ u)[None, :]), dtype=float)[0])
        return v if math.isfinite(v) else math.inf

    best: tuple[Array, float] | None = None
    for u0 in chosen:
        out = _refine(f, u0, spacing)
        if best is None or out[1] < best[1]:
            best = out
    if best is None:
        raise ValueError("the cost is infeasible (NaN) at every grid direction")
    return NumericalMinimum(
        readonly(E @ best[0]), float(best[1]), f"{METHOD} after a {count}-point grid", count
    )


def grasp_cost(grasp: Grasp) -> CostFn:
    """The model's V [N²] of a grasp as a cost over (B, d) unit gravity directions (the pseudo-inverse forces)."""

    def cost(G: Array) -> Array:
        P = np.broadcast_to(grasp.contacts, (G.shape[0], *grasp.contacts.shape))
        return contact_force_cost_batch(P, G, grasp.mass, grasp.gravity)

    return cost


def line_angle(a: Array, b: Array) -> float:
    """Angle [rad] between the lines spanned by unit vectors a and b (±a are the same line)."""
    return math.acos(min(1.0, abs(float(a @ b))))


def lower_sign(g: Array) -> Array:
    """Pick the sign of ±ĝ with a non-positive last component (the paper's 0 ≤ θ ≤ π/2, 0 ≤ φ ≤ π/2)."""
    return readonly(-g if g[-1] > 0 else g)
