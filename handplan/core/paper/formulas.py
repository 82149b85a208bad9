"""The paper's printed equations, typed as printed, beside their corrected forms.

Each function evaluates one equation at given angles; :mod:`~handplan.core.paper.errata` compares both with
the paper's own model computed by handplan.core.statics. Angles are the paper's (θ, φ) [rad]
(handplan.core.statics.paper_angles); ``weight`` is M g [N]. docs/theory.md §6 derives the corrections.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handplan.core._arrays import readonly
from handplan.core.statics import DEFAULT_GRAVITY

__all__ = [
    "SQRT3",
    "contacts_of_planar_matrix",
    "equilateral_v_corrected",
    "equilateral_v_printed",
    "isosceles_dv_corrected",
    "isosceles_dv_printed",
    "isosceles_v_corrected",
    "isosceles_v_printed",
    "rect_dv_corrected",
    "rect_dv_printed",
    "rectangle_grasp_matrix_corrected",
    "rectangle_grasp_matrix_printed",
]

Array = NDArray[np.float64]

SQRT3 = math.sqrt(3.0)


# --------------------------------------------------------------------------- Sec. II-A: the rectangle


def rectangle_grasp_matrix_printed(L1: float, L2: float, r1: float, r2: float) -> Array:
    """Return the paper's grasp matrix (2), columns (N1, F1, N2, F2), as printed."""
    return readonly(
        [[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0], [L1 / 2 - r1, L2 / 2, -L2 / 2 + r2, -L1 / 2]]
    )


def rectangle_grasp_matrix_corrected(L1: float, L2: float, r1: float, r2: float) -> Array:
    """Return the grasp matrix (2) for Fig. 1's geometry: moment-row entries 1 and 3 change sign."""
    return readonly([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0], [r1 - L1 / 2, L2 / 2, L2 / 2 - r2, -L1 / 2]])


def contacts_of_planar_matrix(L: Array) -> Array:
    """Return the contacts (2, 2) a 3×4 matrix in (2)'s column layout (N1 ∥ x, F1 ∥ y, N2 ∥ y, F2 ∥ x) places.

    The moment of a force (fx, fy) at (x, y) is x fy − y fx, so a y-force column's moment entry is x and an
    x-force column's is −y.
    """
    return readonly([[L[2, 1], -L[2, 0]], [L[2, 2], -L[2, 3]]])


def rect_dv_printed(theta: float, mass: float, L1: float, L2: float, r1: float, r2: float) -> float:
    """(10) as printed, its factor "M g²" read literally [kg·m²/s⁴ — not N²]; mass [kg], lengths [m]."""
    return _rect_dv_bracket(theta, L1, L2, r1, r2) * mass * DEFAULT_GRAVITY**2 / (r1**2 + r2**2)


def rect_dv_corrected(theta: float, mass: float, L1: float, L2: float, r1: float, r2: float) -> float:
    """(10) with the factor (M g)² [N²/rad]; mass [kg], lengths [m]."""
    return _rect_dv_bracket(theta, L1, L2, r1, r2) * (mass * DEFAULT_GRAVITY) ** 2 / (r1**2 + r2**2)


def _rect_dv_bracket(theta: float, L1: float, L2: float, r1: float, r2: float) -> float:
    c, s = math.cos(theta), math.sin(theta)
    return (
        (-2 * L1 * L2 + 2 * L1 * r2 + 2 * r1 * L2 - 2 * r1 * r2) * c**2
        + ((L1 - r1) ** 2 - (L2 - r2) ** 2) * c * s
        + L1 * L2
        - L1 * r2
        - r1 * L2
        + r1 * r2
    )


# ------------------------------------------------------------------- Sec. III-B: the two triangles


def equilateral_v_printed(theta: float, phi: float, weight: float) -> float:
    """(47) as printed: V = (Mg)²/9 (5 − cos φ) [N²]; weight = M g [N]."""
    return weight**2 / 9.0 * (5.0 - math.cos(phi))


def equilateral_v_corrected(theta: float, phi: float, weight: float) -> float:
    """(47) corrected: V = (Mg)²/9 (5 − 2 cos² φ) = (Mg)²/9 (3 + 2 sin² φ) [N²]."""
    return weight**2 / 9.0 * (5.0 - 2.0 * math.cos(phi) ** 2)


def isosceles_v_printed(theta: float, phi: float, weight: float) -> float:
    """(52) as printed [N²]."""
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    return (
        weight**2 / 24.0 * (13 * ct**2 * sp**2 + 20 * st**2 * sp**2 - 8 * SQRT3 * st * sp * cp + 12 * cp**2)
    )


def isosceles_v_corrected(theta: float, phi: float, weight: float) -> float:
    """(52) corrected: the cross term is +8√3 sin θ sin φ cos φ [N²]."""
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    return (
        weight**2 / 24.0 * (13 * ct**2 * sp**2 + 20 * st**2 * sp**2 + 8 * SQRT3 * st * sp * cp + 12 * cp**2)
    )


def isosceles_dv_printed(theta: float, phi: float, weight: float) -> tuple[float, float]:
    """(53), (54) as printed: (∂V/∂θ, ∂V/∂φ) [N²/rad]."""
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    w = weight**2 / 24.0
    d_th = w * (14 * ct * st * sp**2 - 8 * SQRT3 * ct * sp)
    d_ph = -w * (7 * ct**2 * sp * cp - 8 * cp * sp + 8 * SQRT3 * st * cp**2 - 4 * SQRT3 * st)
    return d_th, d_ph


def isosceles_dv_corrected(theta: float, phi: float, weight: float) -> tuple[float, float]:
    """(53), (54) corrected (derivatives of the corrected (52)) [N²/rad]."""
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    d_th = weight**2 / 24.0 * (14 * ct * st * sp**2 + 8 * SQRT3 * ct * sp * cp)
    d_ph = -(weight**2) / 12.0 * (7 * ct**2 * sp * cp - 8 * cp * sp - 8 * SQRT3 * st * cp**2 + 4 * SQRT3 * st)
    return d_th, d_ph
