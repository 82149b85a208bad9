"""The attitude search's domain: the unit sphere of gravity directions, or the circle it is confined to.

In 2D every direction lies on the circle S¹; two contacts in 3D balance only the directions in the plane
through the COM and both contacts (a great circle); otherwise the search runs on the sphere S². A circle is
an orthonormal pair (e₁, e₂) of its plane (:data:`Circle`), None stands for the sphere. Here: that domain
for a grasp, its sampling grid with warm-start parents, tangents, and the retraction back onto it.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import NDArray

from handplan.core.sphere import fibonacci_sphere
from handplan.core.statics import EQUILIBRIUM_TOL, Grasp

__all__ = ["Circle", "circle_tangent", "retract", "search_circle", "sphere_grid", "tangent_gradient"]

Array = NDArray[np.float64]
Circle = tuple[Array, Array]  # an orthonormal pair (e₁, e₂) spanning the plane of the search circle


def search_circle(grasp: Grasp) -> Circle | None:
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
def sphere_grid(k: int) -> tuple[Array, NDArray[np.int64]]:
    """The Fibonacci grid (k, 3) and, per point, the nearest earlier point (−1 for the first): warm starts."""
    grid = fibonacci_sphere(k)
    C = grid @ grid.T  # (k, k) cosines
    C[np.triu_indices(k)] = -np.inf
    parent = np.argmax(C, axis=1).astype(np.int64)
    parent[0] = -1
    grid.setflags(write=False)
    parent.setflags(write=False)
    return grid, parent


def circle_tangent(g: Array, circle: Circle) -> Array:
    """The unit tangent at g of the circle spanned by the orthonormal pair ``circle`` (g on it)."""
    e1, e2 = circle
    return -(g @ e2) * e1 + (g @ e1) * e2


def tangent_gradient(g: Array, grad: Array, circle: Circle | None) -> Array:
    """The part of a gradient grad (d,) at g along the sphere (circle): its tangent projection."""
    if circle is None:
        return grad - (grad @ g) * g
    t = circle_tangent(g, circle)
    return (grad @ t) * t


def retract(g: Array, circle: Circle | None) -> Array:
    """The point of the sphere (circle) nearest g (d,): g projected onto the circle's plane, normalized."""
    if circle is not None:
        e1, e2 = circle
        g = (g @ e1) * e1 + (g @ e2) * e2
    return g / np.linalg.norm(g)
