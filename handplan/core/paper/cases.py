"""The paper's case studies and handplan's generalizations, each solved by the closed form and numerically.

Sec. II-A's rectangle (Fig. 1, and the contacts its printed (2) places), Sec. III-B's two triangles, and
three grasps the paper has no case for. :func:`solve_case` compares the closed form
(handplan.core.statics.theorem_attitude) with an independent numerical minimum of V
(:func:`~handplan.core.paper.minimize.numerical_minimum`) and with the paper's claimed optimum.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handplan.core._arrays import readonly
from handplan.core.paper.formulas import SQRT3, contacts_of_planar_matrix, rectangle_grasp_matrix_printed
from handplan.core.paper.minimize import NumericalMinimum, grasp_cost, line_angle, numerical_minimum
from handplan.core.statics import DEFAULT_GRAVITY, Grasp, gravity_dir_from_angles, theorem_attitude

__all__ = [
    "AGREE_ANGLE",
    "AGREE_COST_REL",
    "CM",
    "PAPER_MASS",
    "RECT_L1",
    "RECT_L2",
    "RECT_R1",
    "RECT_R2",
    "CaseResult",
    "PaperCase",
    "case_definitions",
    "paper_cases",
    "rectangle_contacts_fig1",
    "solve_case",
]

Array = NDArray[np.float64]

PAPER_MASS = 2.0  # [kg] any mass would do; not 1 so that the printed "M g²" and (M g)² differ
CM = 0.01  # [m] per cm: the paper's 3D coordinates (44)–(51) carry no unit; read as cm (V is scale-free)

# Sec. II-A rectangle (Fig. 1): edge L1 along O's y, edge L2 along O's x, contacts r1 on the L1 edge and r2 on
# the L2 edge from their shared vertex (+L2/2, +L1/2). Concrete values chosen here [m].
RECT_L1 = 0.30  # [m]
RECT_L2 = 0.20  # [m]
RECT_R1 = 0.10  # [m]
RECT_R2 = 0.05  # [m]

AGREE_ANGLE = 1e-5  # closed form vs numerical optimum, as lines (±ĝ) [rad]
AGREE_COST_REL = 1e-9  # closed form vs numerical V*, relative [-]


def rectangle_contacts_fig1(L1: float, L2: float, r1: float, r2: float) -> Array:
    """Return the contacts (2, 2) [m] of Sec. II-A as Fig. 1 describes them, in O at the rectangle's centre.

    Contact 1 on the edge of length L1 (O's y direction, at x = +L2/2), r1 below the shared vertex
    (+L2/2, +L1/2); contact 2 on the edge of length L2 (y = +L1/2), r2 left of it.
    """
    return readonly([[L2 / 2, L1 / 2 - r1], [L2 / 2 - r2, L1 / 2]])


@dataclass(frozen=True)
class PaperCase:
    """One case study: contacts in O at the COM and, if the paper states one, its claimed optimum.

    Attributes:
        key: short identifier.
        title: what the case is, with the paper's equation numbers.
        contacts: (n, d) contact points p_OC [m].
        claimed_gravity_dir: (d,) the optimum the paper claims (from its angles), or None (not a paper case).
        claimed: the paper's statement of the optimum, as text.
        mass: [kg].
    """

    key: str
    title: str
    contacts: Array
    claimed_gravity_dir: Array | None
    claimed: str
    mass: float = PAPER_MASS


def case_definitions() -> tuple[PaperCase, ...]:
    """Return the paper's cases (Sec. II-A, III-B-1, III-B-2) and handplan's generalizations, as data."""
    L1, L2, r1, r2 = RECT_L1, RECT_L2, RECT_R1, RECT_R2
    theta11 = math.atan((L2 - r2) / (L1 - r1))  # the paper's (11)
    rect_printed = contacts_of_planar_matrix(rectangle_grasp_matrix_printed(L1, L2, r1, r2))
    eq = np.array([[6, -2 * SQRT3, 4], [-6, -2 * SQRT3, 4], [0, 4 * SQRT3, 4]]) * CM
    iso = np.array([[4 * SQRT3, 0, 4], [-4 * SQRT3, 0, 4], [0, 4 * SQRT3, 4]]) * CM
    # A five-fingered grasp from above, the COM below and off the centroid's vertical (a handle on a mug).
    five = np.array(
        [
            [0.04, 0.00, 0.05],
            [0.012, 0.038, 0.06],
            [-0.032, 0.024, 0.055],
            [-0.032, -0.024, 0.05],
            [0.012, -0.038, 0.045],
        ]
    ) + np.array([0.015, -0.01, 0.0])
    three_2d = np.array([[0.05, 0.02], [-0.04, 0.06], [0.01, 0.09]])
    pinch = np.array([[0.04, 0.01, 0.03], [-0.04, 0.03, 0.05]])
    rect_claim = f"(11) θ* = atan((L2−r2)/(L1−r1)) = {math.degrees(theta11):.4f}°"
    return (
        PaperCase(
            "rect_fig1",
            f"II-A rectangle, Fig. 1 geometry (L1={L1}, L2={L2}, r1={r1}, r2={r2} m)",
            readonly(rectangle_contacts_fig1(L1, L2, r1, r2)),
            readonly(gravity_dir_from_angles(theta=theta11)),
            rect_claim,
        ),
        PaperCase(
            "rect_printed_L",
            "II-A rectangle, contacts as the printed matrix (2) places them",
            rect_printed,
            readonly(gravity_dir_from_angles(theta=theta11)),
            rect_claim,
        ),
        PaperCase(
            "equilateral",
            "III-B-1 equilateral triangle (44)–(46) [cm]",
            readonly(eq),
            readonly(gravity_dir_from_angles(phi=0.0, theta=0.0)),
            "(48) φ = 0 (θ arbitrary)",
        ),
        PaperCase(
            "isosceles",
            "III-B-2 isosceles right triangle (49)–(51) [cm]",
            readonly(iso),
            readonly(gravity_dir_from_angles(phi=math.pi / 6, theta=-math.pi / 2)),
            "(55) (θ, φ) = (−π/2, π/6)",
        ),
        PaperCase("planar_3", "generalized: 2D, three contacts", readonly(three_2d), None, "(theorem)"),
        PaperCase("five_3d", "generalized: 3D, five contacts", readonly(five), None, "(theorem)"),
        PaperCase(
            "pinch_3d", "generalized: 3D, two contacts (parallel gripper)", readonly(pinch), None, "(theorem)"
        ),
    )


@dataclass(frozen=True)
class CaseResult:
    """A case solved by the closed form and by numerical minimization.

    Attributes:
        case: the :class:`PaperCase`.
        gravity_dir: (d,) closed-form optimum (centroid → COM) in O.
        angles: its paper angles [rad].
        cost: V* of the closed form [N²].
        bound: the theorem's (m g)²/n [N²].
        numerical: the numerical minimum.
        angle_error: angle [rad] between the closed-form and numerical optima as lines (±ĝ).
        cost_error: |V_num − V*| / V* [-].
        claimed_angle_error: angle [rad] between the paper's claimed optimum and the closed form (lines), or
            None.
        claimed_cost: V at the paper's claimed optimum [N²], or None.
    """

    case: PaperCase
    gravity_dir_O: Array
    angles: dict[str, float]
    cost: float
    bound: float
    numerical: NumericalMinimum
    angle_error: float
    cost_error: float
    claimed_angle_error: float | None
    claimed_cost: float | None

    @property
    def agrees(self) -> bool:
        """Closed form and numerical minimum agree (AGREE_ANGLE, AGREE_COST_REL)."""
        return self.angle_error <= AGREE_ANGLE and self.cost_error <= AGREE_COST_REL

    @property
    def claim_holds(self) -> bool | None:
        """The paper's claimed optimum is the optimum (None for handplan's own cases)."""
        if self.claimed_angle_error is None:
            return None
        return self.claimed_angle_error <= AGREE_ANGLE


def solve_case(case: PaperCase) -> CaseResult:
    """Solve one case by the closed form and by an independent numerical minimization of V."""
    grasp = Grasp(case.contacts, mass=case.mass, gravity=DEFAULT_GRAVITY)
    res = theorem_attitude(grasp)
    normal = None
    if grasp.rank_deficient:
        axis = np.cross(grasp.contacts[0], grasp.contacts[1])
        if np.linalg.norm(axis) > 0.0:
            normal = axis
    num = numerical_minimum(grasp_cost(grasp), grasp.dim, plane_normal=normal)
    claimed_err = claimed_cost = None
    if case.claimed_gravity_dir is not None:
        claimed_err = line_angle(case.claimed_gravity_dir, res.gravity_dir_O)
        claimed_cost = float(grasp_cost(grasp)(np.asarray(case.claimed_gravity_dir)[None, :])[0])
    return CaseResult(
        case=case,
        gravity_dir_O=res.gravity_dir_O,
        angles=res.angles,
        cost=res.cost,
        bound=grasp.min_cost,
        numerical=num,
        angle_error=line_angle(num.gravity_dir_O, res.gravity_dir_O),
        cost_error=abs(num.cost - res.cost) / res.cost,
        claimed_angle_error=claimed_err,
        claimed_cost=claimed_cost,
    )


def paper_cases() -> tuple[CaseResult, ...]:
    """Every case of :func:`case_definitions`, solved."""
    return tuple(solve_case(c) for c in case_definitions())
