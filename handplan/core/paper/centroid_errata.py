"""The paper's analysis of three contacts whose centroid is on Z checked: (62)–(76).

LLᵀ (62)–(69) and the form of V (70) are right; the case analysis (71)–(76) misses the stationary points
at φ = π/2. Each function is one registered check (:func:`~handplan.core.paper.checks.erratum`), in the
paper's order, on the scalene triangle SCALENE_CONTACTS.
"""

from __future__ import annotations

import math

import numpy as np

from handplan.core._arrays import readonly
from handplan.core.paper.cases import PAPER_MASS
from handplan.core.paper.checks import (
    SAMPLE_ANGLES_3D,
    STATIONARY_TOL,
    ErratumCheck,
    angles_cost,
    central_difference,
    compare,
    erratum,
)
from handplan.core.statics import DEFAULT_GRAVITY, Grasp, grasp_matrix

__all__ = ["SCALENE_CONTACTS", "equation_70", "equations_62_to_69", "equations_71_to_76"]

WEIGHT = PAPER_MASS * DEFAULT_GRAVITY  # M g [N]
WEIGHT_SQ = WEIGHT * WEIGHT  # (M g)² [N²]

# Three contacts whose centroid (0, 0, 0.05) m is on Z, no two alike (a scalene triangle) [m]
SCALENE_CONTACTS = readonly([[0.05, 0.01, 0.04], [-0.03, 0.04, 0.06], [-0.02, -0.05, 0.05]])
SCALENE_WHERE = "scalene triangle (0.05, 0.01, 0.04), (−0.03, 0.04, 0.06), (−0.02, −0.05, 0.05) m"
STATIONARY_GRID = 3601  # θ samples on [0, π] bracketing the stationary points at φ = π/2 [-]
BISECTION_STEPS = 60  # halvings of each bracket [-]
ROOT_EDGE = 1e-6  # sign changes this close to θ = 0 or π (the grid's ends) are left out [rad]
ROOT_DECIMALS = 9  # stationary points equal to this many decimals [rad] are one


@erratum
def equations_62_to_69() -> ErratumCheck:
    """(62)–(69): LLᵀ for three contacts whose centroid is on Z, against G Gᵀ of the model."""
    x, y, z = SCALENE_CONTACTS.T
    Zs = z.sum()
    al, be, ga = (y**2 + z**2).sum(), (z**2 + x**2).sum(), (x**2 + y**2).sum()
    la, ka, nu = -(x * y).sum(), -(z * x).sum(), -(y * z).sum()
    LLt62 = np.array(
        [
            [3, 0, 0, 0, Zs, 0],
            [0, 3, 0, -Zs, 0, 0],
            [0, 0, 3, 0, 0, 0],
            [0, -Zs, 0, al, la, ka],
            [Zs, 0, 0, la, be, nu],
            [0, 0, 0, ka, nu, ga],
        ]
    )
    G3 = grasp_matrix(SCALENE_CONTACTS)
    return compare(
        "(62)–(69)",
        "LLᵀ (6×6) for contacts with centroid on Z [1, m, m²]",
        "(62) with (63)–(69)",
        "correct as printed",
        LLt62.ravel(),
        (G3 @ G3.T).ravel(),
        LLt62.ravel(),
        0.01,
        SCALENE_WHERE,
        "",
    )


def _scalene_e() -> tuple[float, float, float, float]:
    """(E1, E2, E3, E4) of (70) with E0 = 1 [-], from the closed form.

    V = (Mg)² [1/3 + h² (g_y, −g_x) A (g_y, −g_x)ᵀ], A the X–Y block of J⁻¹, the centroid at (0, 0, h).
    """
    sc = Grasp(SCALENE_CONTACTS, mass=PAPER_MASS)
    hgt = float(sc.centroid[2])
    A = np.linalg.inv(sc.second_moment)[:2, :2]
    return (
        hgt**2 * (A[1, 1] - A[0, 0]),
        -(hgt**2) * A[0, 0],
        -2 * hgt**2 * A[0, 1],
        1 / 3 + hgt**2 * A[0, 0],
    )


@erratum
def equation_70() -> ErratumCheck:
    """(70): the form of V(θ, φ) for a centroid on Z, its E's from the closed form."""
    E1, E2, E3, E4 = _scalene_e()
    v_sc = angles_cost(Grasp(SCALENE_CONTACTS, mass=PAPER_MASS))

    def v70(th: float, ph: float) -> float:
        sp2, ct, st = math.sin(ph) ** 2, math.cos(th), math.sin(th)
        return WEIGHT_SQ * (E1 * ct**2 * sp2 + E2 * math.cos(ph) ** 2 + E3 * ct * st * sp2 + E4)

    return compare(
        "(70)",
        "V(θ, φ), centroid on Z [N²]",
        "(Mg)²/E0 (E1 cos²θ sin²φ + E2 cos²φ + E3 cos θ sin θ sin²φ + E4)",
        "correct as printed (E0 = 1, E1 = h²(A₂₂ − A₁₁), E2 = −h²A₁₁, E3 = −2h²A₁₂, E4 = 1/3 + h²A₁₁)",
        [v70(th, ph) for th, ph in SAMPLE_ANGLES_3D],
        [v_sc(th, ph) for th, ph in SAMPLE_ANGLES_3D],
        [v70(th, ph) for th, ph in SAMPLE_ANGLES_3D],
        WEIGHT_SQ,
        "scalene triangle, (θ, φ) samples",
        "A = the X–Y block of J⁻¹, h the centroid's height",
    )


@erratum
def equations_71_to_76() -> ErratumCheck:
    """(71)–(76): the stationary points of V at φ = π/2 that the case analysis misses.

    On φ = π/2, ∂V/∂φ ∝ sin φ cos φ vanishes, and ∂V/∂θ vanishes where (73) tan 2θ = E3/E1 holds.
    """
    W2 = WEIGHT_SQ
    E1, _, E3, _ = _scalene_e()
    v_sc = angles_cost(Grasp(SCALENE_CONTACTS, mass=PAPER_MASS))
    half = math.pi / 2
    th_c = sorted(((0.5 * math.atan2(E3, E1)) + k * math.pi / 2) % math.pi for k in range(2))
    ths = np.linspace(0.0, math.pi, STATIONARY_GRID)
    vals = np.array([v_sc(t, half) for t in ths])
    d = np.gradient(vals, ths)
    roots = []
    for i in np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]:
        lo, hi = ths[i], ths[i + 1]
        for _ in range(BISECTION_STEPS):
            mid = 0.5 * (lo + hi)
            if np.sign(central_difference(v_sc, mid, half)[0]) == np.sign(
                central_difference(v_sc, lo, half)[0]
            ):
                lo = mid
            else:
                hi = mid
        grad = central_difference(v_sc, 0.5 * (lo + hi), half)
        if math.hypot(*grad) <= STATIONARY_TOL * W2:
            roots.append(0.5 * (lo + hi))
    roots = sorted(set(round(r, ROOT_DECIMALS) for r in roots if ROOT_EDGE < r < math.pi - ROOT_EDGE))
    return compare(
        "(71)–(76)",
        "θ [rad] of stationary points of V at φ = π/2 (θ mod π)",
        "(75)–(76): the branch sin φ ≠ 0 'rarely' holds, so φ = 0 is the solution",
        "(72) also vanishes at cos φ = 0; with (73) tan 2θ = E3/E1 this always gives stationary points",
        [],
        roots,
        th_c,
        1.0,
        SCALENE_WHERE,
        "the case analysis misses the factor cos φ of (72): φ = π/2 with tan 2θ = E3/E1 is always "
        "stationary "
        f"(V there = {min(v_sc(t, half) for t in th_c) / W2:.4f} and "
        f"{max(v_sc(t, half) for t in th_c) / W2:.4f} (Mg)² > 1/3); φ = 0 is the minimum by the "
        "Cauchy–Schwarz bound of docs/theory.md, not by elimination",
    )
