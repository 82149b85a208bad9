"""The paper's Sec. II (planar grasps) checked: (2), (10), (11), (15)–(18), (21), (24)–(26).

The rectangle's grasp matrix (2), its derivative (10) and optimum (11); the convex object's grasp matrix
(15)–(18), LLᵀ (21), (24) and V (25), (26). Each function is one registered check
(:func:`~handplan.core.paper.checks.erratum`), in the paper's order. The rectangle is Fig. 1's with RECT_L1,
RECT_L2, RECT_R1, RECT_R2; the convex object an ellipse.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handplan.core.paper.cases import PAPER_MASS, RECT_L1, RECT_L2, RECT_R1, RECT_R2, rectangle_contacts_fig1
from handplan.core.paper.checks import FD_STEP, SAMPLE_THETA_2D, ErratumCheck, compare, erratum
from handplan.core.paper.formulas import (
    contacts_of_planar_matrix,
    rect_dv_corrected,
    rect_dv_printed,
    rectangle_grasp_matrix_corrected,
    rectangle_grasp_matrix_printed,
)
from handplan.core.paper.minimize import CostFn, grasp_cost, lower_sign, numerical_minimum
from handplan.core.statics import DEFAULT_GRAVITY, Grasp, grasp_matrix, gravity_dir_from_angles, paper_angles

__all__ = [
    "equation_2",
    "equation_2_implies_11",
    "equation_10",
    "equation_11",
    "equations_15_to_18",
    "equations_21_24",
    "equations_25_26",
]

Array = NDArray[np.float64]

WEIGHT = PAPER_MASS * DEFAULT_GRAVITY  # M g [N]
WEIGHT_SQ = WEIGHT * WEIGHT  # (M g)² [N²]
RECT_WHERE = f"L1={RECT_L1}, L2={RECT_L2}, r1={RECT_R1}, r2={RECT_R2} m"

# Sec. II-B convex object: an ellipse x²/a² + y²/b² = 1 with contacts at two parameter values.
ELLIPSE_A = 0.08  # [m]
ELLIPSE_B = 0.05  # [m]
ELLIPSE_T = (0.4, 2.0)  # contact i at (a cos tᵢ, b sin tᵢ) [rad]
ELLIPSE_WHERE = f"ellipse a={ELLIPSE_A}, b={ELLIPSE_B} m, contacts at t={ELLIPSE_T[0]}, {ELLIPSE_T[1]} rad"


def _rect() -> Grasp:
    """Fig. 1's rectangle grasp, mass PAPER_MASS."""
    return Grasp(rectangle_contacts_fig1(RECT_L1, RECT_L2, RECT_R1, RECT_R2), mass=PAPER_MASS)


def _theta11() -> float:
    """The paper's (11): θ* = atan((L2 − r2)/(L1 − r1)) [rad]."""
    return math.atan((RECT_L2 - RECT_R2) / (RECT_L1 - RECT_R1))


def _ellipse_contacts() -> Array:
    """(2, 2) the ellipse's contacts [m]."""
    return np.array([[ELLIPSE_A * math.cos(t), ELLIPSE_B * math.sin(t)] for t in ELLIPSE_T])


@erratum
def equation_2() -> ErratumCheck:
    """(2): the moment row of the grasp matrix for Fig. 1's geometry.

    Paper columns (N1, F1, N2, F2) are the forces along (x1, y1, y2, x2); the paper's F is the force on the
    finger, so L = G with those columns.
    """
    L1, L2, r1, r2 = RECT_L1, RECT_L2, RECT_R1, RECT_R2
    G = grasp_matrix(_rect().contacts)[:, [0, 1, 3, 2]]
    Lp = rectangle_grasp_matrix_printed(L1, L2, r1, r2)
    Lc = rectangle_grasp_matrix_corrected(L1, L2, r1, r2)
    pc = contacts_of_planar_matrix(Lp)
    return compare(
        "(2)",
        "moment row of L [m]",
        "(L1/2 − r1, L2/2, −L2/2 + r2, −L1/2)",
        "(r1 − L1/2, L2/2, L2/2 − r2, −L1/2)",
        Lp[2],
        G[2],
        Lc[2],
        L1,
        RECT_WHERE,
        "the printed row puts the contacts at "
        f"{np.round(pc, 4).tolist()} m: L1−r1 and L2−r2 from the shared vertex (each measured from "
        "the far end of its edge), not r1 and r2 as Fig. 1 says; entries 1 and 3 have the wrong sign",
    )


@erratum
def equation_11() -> ErratumCheck:
    """(11) against the numerical minimum of the model's V for Fig. 1's geometry."""
    theta11 = _theta11()
    num = numerical_minimum(grasp_cost(_rect()), 2)
    th_model = paper_angles(lower_sign(num.gravity_dir_O))["theta"]
    return compare(
        "(11)",
        "θ* for Fig. 1's geometry [rad]",
        "θ* = atan((L2 − r2)/(L1 − r1))",
        "correct as printed",
        [theta11],
        [th_model],
        [theta11],
        1.0,
        RECT_WHERE,
        "the numerical minimum of the model's V agrees with (11)",
    )


def _v_of_matrix(L: Array) -> CostFn:
    """V = Mᵀ(LLᵀ)⁻¹M [N²] for a planar matrix L (3×4), M the weight M g ĝ with zero moment."""
    LLt_inv = np.linalg.inv(L @ L.T)

    def cost(Gd: Array) -> Array:
        M = np.concatenate([WEIGHT * Gd, np.zeros((Gd.shape[0], 1))], axis=1)  # weight m g ĝ, zero moment
        return np.einsum("bi,ij,bj->b", M, LLt_inv, M)

    return cost


@erratum
def equation_2_implies_11() -> ErratumCheck:
    """(2)→(11): (11) against the numerical minimum of V with L as printed in (2)."""
    L1, L2, r1, r2 = RECT_L1, RECT_L2, RECT_R1, RECT_R2
    theta11 = _theta11()
    Lp = rectangle_grasp_matrix_printed(L1, L2, r1, r2)
    pc = contacts_of_planar_matrix(Lp)
    th_printed_L = paper_angles(lower_sign(numerical_minimum(_v_of_matrix(Lp), 2).gravity_dir_O))
    return compare(
        "(2)→(11)",
        "θ* minimizing Mᵀ(LLᵀ)⁻¹M with L as printed in (2) [rad]",
        "(11) θ* = atan((L2 − r2)/(L1 − r1))",
        "θ* = atan(r2/r1) for the printed (2); (11) holds for Fig. 1",
        [theta11],
        [th_printed_L["theta"]],
        [math.atan(r2 / r1)],
        1.0,
        RECT_WHERE,
        "(11) does not follow from (2) as printed: its contacts' midpoint is (r2, r1)/2 = "
        f"{np.round(pc.mean(axis=0), 4).tolist()} m",
    )


@erratum
def equation_10() -> ErratumCheck:
    """(10): dV/dθ, against central differences of the model's V(θ)."""
    L1, L2, r1, r2, m = RECT_L1, RECT_L2, RECT_R1, RECT_R2, PAPER_MASS
    rect_cost = grasp_cost(_rect())

    def v_rect(th: float) -> float:
        return float(rect_cost(np.asarray(gravity_dir_from_angles(theta=th))[None, :])[0])

    h = FD_STEP
    mv = [(v_rect(t + h) - v_rect(t - h)) / (2 * h) for t in SAMPLE_THETA_2D]
    return compare(
        "(10)",
        "∂V/∂θ [N²/rad]",
        "[…] M g²/(r1² + r2²)",
        "[…] (M g)²/(r1² + r2²)",
        [rect_dv_printed(t, m, L1, L2, r1, r2) for t in SAMPLE_THETA_2D],
        mv,
        [rect_dv_corrected(t, m, L1, L2, r1, r2) for t in SAMPLE_THETA_2D],
        WEIGHT_SQ,
        f"θ ∈ {SAMPLE_THETA_2D} rad, M = {m} kg",
        "the bracket is right (for Fig. 1's geometry, not for (2)); the factor must be (M g)², as in (25)",
    )


@erratum
def equations_15_to_18() -> ErratumCheck:
    """(15)–(18): the moment entries of the convex object's grasp matrix (14)."""
    P = _ellipse_contacts()
    phis = [math.atan2(2 * y / ELLIPSE_B**2, 2 * x / ELLIPSE_A**2) for x, y in P]  # (13)
    printed_moments, model_moments = [], []
    for (x, y), ph in zip(P, phis, strict=True):
        printed_moments += [-x * math.sin(ph) + y * math.cos(ph), -x * math.cos(ph) - y * math.sin(ph)]
        n_dir, t_dir = (math.cos(ph), math.sin(ph)), (-math.sin(ph), math.cos(ph))  # columns of (14)
        model_moments += [x * n_dir[1] - y * n_dir[0], x * t_dir[1] - y * t_dir[0]]  # p × u, as in (2)
    return compare(
        "(15)–(18)",
        "moment entries L31…L34 of (14) [m]",
        "L31 = −x1 sin φ1 + y1 cos φ1, L32 = −x1 cos φ1 − y1 sin φ1, …",
        "L31 = x1 sin φ1 − y1 cos φ1, L32 = x1 cos φ1 + y1 sin φ1, … (or flip (21))",
        printed_moments,
        model_moments,
        [-v for v in printed_moments],
        ELLIPSE_A,
        ELLIPSE_WHERE,
        "(15)–(18) use the moment −(p × f), opposite to (2) and to (21): with them LLᵀ has +Y, −X "
        "where (21) prints −Y, X. Harmless: the moment entry of M is 0, so V is unchanged",
    )


def _ellipse_sums() -> tuple[float, float, float]:
    """(X, Y, λ) of (21)–(24): X = Σ xᵢ, Y = Σ yᵢ [m], λ = Σ xᵢ² + yᵢ² [m²]."""
    P = _ellipse_contacts()
    return P[:, 0].sum(), P[:, 1].sum(), float((P**2).sum())


@erratum
def equations_21_24() -> ErratumCheck:
    """(21), (24): the entries of LLᵀ that hold the contacts, against G Gᵀ of the model."""
    X, Y, lam = _ellipse_sums()
    Gc = grasp_matrix(_ellipse_contacts())
    LLt = Gc @ Gc.T
    return compare(
        "(21), (24)",
        "LLᵀ entries (1,3), (2,3), (3,3) [m, m, m²]",
        "(−Y, X, λ), λ = Σ xᵢ² + yᵢ²",
        "correct as printed (moment p × f)",
        [-Y, X, lam],
        [LLt[0, 2], LLt[1, 2], LLt[2, 2]],
        [-Y, X, lam],
        ELLIPSE_A,
        ELLIPSE_WHERE,
        "",
    )


@erratum
def equations_25_26() -> ErratumCheck:
    """(25), (26): V(θ) of the convex object at α = 0."""
    P = _ellipse_contacts()
    X, Y, lam = _ellipse_sums()
    conv_cost = grasp_cost(Grasp(P, mass=PAPER_MASS))
    Delta = 2 * float(((P[0] - P[1]) ** 2).sum())

    def v25(th: float) -> float:
        return WEIGHT_SQ / Delta * (2 * lam - (X * math.sin(th) + Y * math.cos(th)) ** 2)

    return compare(
        "(25), (26)",
        "V(θ) at α = 0 [N²]",
        "(Mg)²/Δ (2λ − (X sin θ + Y cos θ)²), Δ = 2|p1 − p2|²",
        "correct as printed",
        [v25(t) for t in SAMPLE_THETA_2D],
        [float(conv_cost(np.asarray(gravity_dir_from_angles(theta=t))[None, :])[0]) for t in SAMPLE_THETA_2D],
        [v25(t) for t in SAMPLE_THETA_2D],
        WEIGHT_SQ,
        f"θ ∈ {SAMPLE_THETA_2D} rad",
        "",
    )
