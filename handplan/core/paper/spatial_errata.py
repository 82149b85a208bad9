"""The paper's Sec. III-A and III-B (spatial grasps) checked: (35), (39), (47), (52)–(55).

The weight's Z component (35), the null space of L (39), the equilateral (47) and the isosceles right
(52)–(55) triangles. Each function is one registered check (:func:`~handplan.core.paper.checks.erratum`),
in the paper's order. The triangles are :func:`~handplan.core.paper.cases.case_definitions`'s.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numpy.typing import NDArray

from handplan.core.paper.cases import PAPER_MASS, case_definitions
from handplan.core.paper.checks import (
    SAMPLE_ANGLES_3D,
    ErratumCheck,
    angles_cost,
    central_difference,
    compare,
    erratum,
    formula_cost,
    matches,
)
from handplan.core.paper.formulas import (
    equilateral_v_corrected,
    equilateral_v_printed,
    isosceles_dv_corrected,
    isosceles_dv_printed,
    isosceles_v_corrected,
    isosceles_v_printed,
)
from handplan.core.paper.minimize import grasp_cost, lower_sign, numerical_minimum
from handplan.core.statics import DEFAULT_GRAVITY, Grasp, grasp_matrix, gravity_dir_from_angles, paper_angles

__all__ = [
    "equation_35",
    "equation_39",
    "equation_47",
    "equation_52",
    "equation_52_implies_55",
    "equation_53",
    "equation_54",
    "equation_55",
]

Array = NDArray[np.float64]

WEIGHT = PAPER_MASS * DEFAULT_GRAVITY  # M g [N]
WEIGHT_SQ = WEIGHT * WEIGHT  # (M g)² [N²]
ANGLES_WHERE = f"(θ, φ) ∈ {SAMPLE_ANGLES_3D} rad"
RANK_RTOL = 1e-12  # singular values below this × the largest span the null space [-]


def _case_contacts(key: str) -> Array:
    """(n, 3) contacts [m] of the case ``key`` of case_definitions()."""
    return next(c.contacts for c in case_definitions() if c.key == key)


@erratum
def equation_35() -> ErratumCheck:
    """(35): M_z, the z component of the weight m g ĝ."""
    W = WEIGHT
    pv = [W * math.cos(th) for th, _ in SAMPLE_ANGLES_3D]
    mv = [W * float(gravity_dir_from_angles(phi=ph, theta=th)[2]) for th, ph in SAMPLE_ANGLES_3D]
    cv = [-W * math.cos(ph) for _, ph in SAMPLE_ANGLES_3D]
    return compare(
        "(35)",
        "M_z, weight along Z [N]",
        "M_z = Mg cos θ",
        "M_z = −Mg cos φ",
        pv,
        mv,
        cv,
        W,
        ANGLES_WHERE,
        "θ for φ, and the sign: φ is measured from −Z, so the weight's Z component is −Mg cos φ "
        "(with (33), (34) as printed)",
    )


@erratum
def equation_39() -> ErratumCheck:
    """(39): the null space of L (6×9) lies in R⁹."""
    _, sv, vt = np.linalg.svd(grasp_matrix(_case_contacts("isosceles")))
    null = vt[int((sv > RANK_RTOL * sv[0]).sum()) :]
    return compare(
        "(39)",
        "length of the null-space vectors eᵢ (and how many) [-]",
        "eᵢ ∈ R⁶ (i = 1, 2, 3)",
        "eᵢ ∈ R⁹ (i = 1, 2, 3)",
        [6, 3],
        [null.shape[1], null.shape[0]],
        [9, 3],
        1.0,
        "(49)–(51)",
        "the internal forces are 9-vectors (three 3D forces)",
    )


@erratum
def equation_47() -> ErratumCheck:
    """(47): V(θ, φ) of the equilateral triangle."""
    W, W2 = WEIGHT, WEIGHT_SQ
    v_eq = angles_cost(Grasp(_case_contacts("equilateral"), mass=PAPER_MASS))
    return compare(
        "(47)",
        "V(θ, φ), equilateral (44)–(46) [N²]",
        "(Mg)²/9 (5 − cos φ)",
        "(Mg)²/9 (5 − 2 cos² φ)",
        [equilateral_v_printed(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
        [v_eq(th, ph) for th, ph in SAMPLE_ANGLES_3D],
        [equilateral_v_corrected(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
        W2,
        ANGLES_WHERE,
        f"at φ = 0 the printed form gives {equilateral_v_printed(0, 0, 1):.6f} (Mg)², the model "
        f"{v_eq(0.0, 0.0) / W2:.6f} (Mg)² = (Mg)²/3; (48) φ = 0 still holds",
    )


def _isosceles() -> Grasp:
    """The isosceles right triangle (49)–(51), mass PAPER_MASS."""
    return Grasp(_case_contacts("isosceles"), mass=PAPER_MASS)


@erratum
def equation_52() -> ErratumCheck:
    """(52): V(θ, φ) of the isosceles right triangle."""
    W, W2 = WEIGHT, WEIGHT_SQ
    v_iso = angles_cost(_isosceles())
    g_flip = [v_iso(th, math.pi - ph) for th, ph in SAMPLE_ANGLES_3D]  # ĝ_z → −ĝ_z: M_z = +Mg cos φ
    flip_ok = matches([isosceles_v_printed(th, ph, W) for th, ph in SAMPLE_ANGLES_3D], g_flip, W2)
    return compare(
        "(52)",
        "V(θ, φ), isosceles right (49)–(51) [N²]",
        "(Mg)²/24 (13 cos²θ sin²φ + 20 sin²θ sin²φ − 8√3 sin θ sin φ cos φ + 12 cos²φ)",
        "(Mg)²/24 (13 cos²θ sin²φ + 20 sin²θ sin²φ + 8√3 sin θ sin φ cos φ + 12 cos²φ)",
        [isosceles_v_printed(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
        [v_iso(th, ph) for th, ph in SAMPLE_ANGLES_3D],
        [isosceles_v_corrected(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
        W2,
        ANGLES_WHERE,
        "the sign of the cross term; the printed form "
        + ("is exactly" if flip_ok else "is not")
        + " the model's V with M_z = +Mg cos φ (gravity mirrored in the X–Y plane)",
    )


def _isosceles_derivatives(i: int) -> tuple[list[float], list[float], list[float], list[float]]:
    """Component i (0: ∂/∂θ, 1: ∂/∂φ) of ∇V [N²/rad] of the isosceles triangle at SAMPLE_ANGLES_3D.

    Returns:
        The model's (central differences), (53)/(54) as printed, corrected, and the central difference of
        the printed (52).
    """
    W = WEIGHT
    v_iso = angles_cost(_isosceles())

    def v52(th: float, ph: float) -> float:
        return isosceles_v_printed(th, ph, W)

    s = SAMPLE_ANGLES_3D
    return (
        [central_difference(v_iso, th, ph)[i] for th, ph in s],
        [isosceles_dv_printed(th, ph, W)[i] for th, ph in s],
        [isosceles_dv_corrected(th, ph, W)[i] for th, ph in s],
        [central_difference(v52, th, ph)[i] for th, ph in s],
    )


@erratum
def equation_53() -> ErratumCheck:
    """(53): ∂V/∂θ of the isosceles right triangle, and whether it is the θ-derivative of the printed (52)."""
    d_model, d_pr, d_co, d52 = _isosceles_derivatives(0)
    own53 = matches(d_pr, d52, WEIGHT_SQ)
    return compare(
        "(53)",
        "∂V/∂θ [N²/rad]",
        "(Mg)²/24 (14 cos θ sin θ sin²φ − 8√3 cos θ sin φ)",
        "(Mg)²/24 (14 cos θ sin θ sin²φ + 8√3 cos θ sin φ cos φ)",
        d_pr,
        d_model,
        d_co,
        WEIGHT_SQ,
        ANGLES_WHERE,
        "besides (52)'s sign, the printed (53) is "
        + ("" if own53 else "not ")
        + "the θ-derivative of the printed (52): its last term lacks a factor cos φ",
    )


@erratum
def equation_54() -> ErratumCheck:
    """(54): ∂V/∂φ of the isosceles right triangle, and whether it is the φ-derivative of the printed (52)."""
    d_model, d_pr, d_co, d52 = _isosceles_derivatives(1)
    own54 = matches(d_pr, d52, WEIGHT_SQ)
    half54 = matches([2 * d for d in d_pr], d52, WEIGHT_SQ)
    return compare(
        "(54)",
        "∂V/∂φ [N²/rad]",
        "−(Mg)²/24 (7 cos²θ sin φ cos φ − 8 cos φ sin φ + 8√3 sin θ cos²φ − 4√3 sin θ)",
        "−(Mg)²/12 (7 cos²θ sin φ cos φ − 8 cos φ sin φ − 8√3 sin θ cos²φ + 4√3 sin θ)",
        d_pr,
        d_model,
        d_co,
        WEIGHT_SQ,
        ANGLES_WHERE,
        "besides (52)'s sign, the printed (54) is "
        + ("" if own54 else "not ")
        + "the φ-derivative of the printed (52)"
        + ("; it is half of it (factor 1/24 should be 1/12)" if half54 else ""),
    )


@functools.lru_cache(maxsize=1)
def _isosceles_optimum() -> Array:
    """ĝ (3,) minimizing the model's V for the isosceles right triangle, numerically, sign as (55)'s."""
    return lower_sign(numerical_minimum(grasp_cost(_isosceles()), 3).gravity_dir_O)


@erratum
def equation_55() -> ErratumCheck:
    """(55): the isosceles optimum against the numerical minimum of the model's V."""
    g55 = np.asarray(gravity_dir_from_angles(phi=math.pi / 6, theta=-math.pi / 2))
    return compare(
        "(55)",
        "optimal ĝ (isosceles) [-]",
        "(θ, φ) = (−π/2, π/6)",
        "correct as printed",
        g55,
        _isosceles_optimum(),
        g55,
        1.0,
        "numerical minimum of the model's V",
        "(55) is the model's optimum (gravity from the centroid through the COM)",
    )


@erratum
def equation_52_implies_55() -> ErratumCheck:
    """(52)→(55): the numerical minima of the printed and the corrected (52) against the model's optimum."""
    g52 = lower_sign(numerical_minimum(formula_cost(isosceles_v_printed, WEIGHT), 3).gravity_dir_O)
    g52c = lower_sign(numerical_minimum(formula_cost(isosceles_v_corrected, WEIGHT), 3).gravity_dir_O)
    a52 = paper_angles(g52)
    return compare(
        "(52)→(55)",
        "ĝ minimizing (52) over φ ∈ [0, π/2] [-]",
        "(52) as printed, minimized numerically",
        "(52) corrected, minimized numerically",
        g52,
        _isosceles_optimum(),
        g52c,
        1.0,
        "numerical minima of the printed and corrected (52) and of the model's V",
        f"the printed (52) is least at (θ, φ) = ({a52['theta']:.6f}, {a52['phi']:.6f}) rad = (π/2, π/6), "
        "so (55) does not follow from (52)–(54) as printed; it does from the corrected ones",
    )
