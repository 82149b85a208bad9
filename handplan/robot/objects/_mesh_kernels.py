"""The numpy kernels of mesh queries: closest points on triangles and generalized winding numbers.

Both are vectorized over (points × triangles): exact, with no spatial index (rtree) or ray engine
(embree), and O(points × triangles) in time and memory, so :class:`~handplan.robot.objects.Mesh` calls
them on blocks of points.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["closest_on_triangles", "winding_numbers"]


def closest_on_triangles(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Closest points on each triangle to each point (Ericson, Real-Time Collision Detection §5.1.5).

    Args:
        P: points (k, 3).
        A: first vertices of the m triangles (m, 3).
        B: second vertices (m, 3).
        C: third vertices (m, 3).

    Returns:
        (k, m, 3) closest points.
    """
    P = P[:, None, :]  # (k, 1, 3)
    ab, ac = B - A, C - A  # (m, 3)
    ap, bp, cp = P - A, P - B, P - C  # (k, m, 3)
    d1, d2 = np.einsum("kmi,mi->km", ap, ab), np.einsum("kmi,mi->km", ap, ac)
    d3, d4 = np.einsum("kmi,mi->km", bp, ab), np.einsum("kmi,mi->km", bp, ac)
    d5, d6 = np.einsum("kmi,mi->km", cp, ab), np.einsum("kmi,mi->km", cp, ac)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2

    def safe_div(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a / np.where(b != 0.0, b, 1.0)

    # interior (the last case of Ericson's test order); earlier cases overwrite it below, in reverse order
    denom = va + vb + vc
    v, w = safe_div(vb, denom), safe_div(vc, denom)
    Q = A + ab * v[..., None] + ac * w[..., None]
    # edge BC
    e_bc = (va <= 0.0) & (d4 - d3 >= 0.0) & (d5 - d6 >= 0.0)
    t = safe_div(d4 - d3, (d4 - d3) + (d5 - d6))
    Q = np.where(e_bc[..., None], B + (C - B) * t[..., None], Q)
    # edge AC
    e_ac = (vb <= 0.0) & (d2 >= 0.0) & (d6 <= 0.0)
    t = safe_div(d2, d2 - d6)
    Q = np.where(e_ac[..., None], A + ac * t[..., None], Q)
    # vertex C
    Q = np.where(((d6 >= 0.0) & (d5 <= d6))[..., None], np.broadcast_to(C, Q.shape), Q)
    # edge AB
    e_ab = (vc <= 0.0) & (d1 >= 0.0) & (d3 <= 0.0)
    t = safe_div(d1, d1 - d3)
    Q = np.where(e_ab[..., None], A + ab * t[..., None], Q)
    # vertex B
    Q = np.where(((d3 >= 0.0) & (d4 <= d3))[..., None], np.broadcast_to(B, Q.shape), Q)
    # vertex A
    Q = np.where(((d1 <= 0.0) & (d2 <= 0.0))[..., None], np.broadcast_to(A, Q.shape), Q)
    return Q


def winding_numbers(P: np.ndarray, A: np.ndarray, B: np.ndarray, C: np.ndarray) -> np.ndarray:
    """Generalized winding numbers (k,) of a closed, outward-oriented triangle soup around points P.

    ≈1 inside, ≈0 outside (Jacobson et al. 2013; solid angles by Van Oosterom & Strackee 1983).
    """
    a, b, c = A - P[:, None, :], B - P[:, None, :], C - P[:, None, :]  # (k, m, 3)
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("kmi,kmi->km", a, np.cross(b, c))
    dot = lambda x, y: np.einsum("kmi,kmi->km", x, y)  # noqa: E731
    den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb
    return np.sum(2.0 * np.arctan2(det, den), axis=1) / (4.0 * math.pi)
