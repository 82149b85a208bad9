"""The seed paper's case studies, reproduced by handplan, and its printed equations checked against its model.

S. Ito, Y. Mizukoshi, K. Ishihara, M. Sasaki, *Optimal Direction of Grasped Object Minimizing Contact
Forces*. The paper's model is handplan's frictionless statics (rigid object, point contacts, unlimited
friction, forces that may pull, O at the COM); docs/theory.md derives the closed form and lists the errata
that :func:`errata_checks` verifies here. ``handplan paper`` prints :func:`format_paper_table`.

Pure numpy. The numerical minimization uses scipy when it can be imported (a dev dependency only) and a
pure-numpy pattern search otherwise; both start from the best points of a dense grid on the sphere (circle).

Conventions as in handplan.core.statics: contacts p_OC [m] in a frame O at the COM, gravity direction ĝ in O,
forces [N] on the object, V = Σ‖f_i‖² [N²]. The paper's own F is the force the object exerts *on the
fingers* (−f) and its M is the weight m g ĝ, so its ``L F = M`` is our ``G f = −m g ĝ``; V is the same.
Its angles: 2D θ clockwise from −y, ĝ = (−sin θ, −cos θ); 3D ĝ = (sin φ cos θ, sin φ sin θ, −cos φ).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core.statics import (
    DEFAULT_GRAVITY,
    Grasp,
    contact_force_cost_batch,
    grasp_matrix,
    gravity_dir_from_angles,
    optimal_attitude,
    paper_angles,
)

__all__ = [
    "PAPER_MASS",
    "CaseResult",
    "ErratumCheck",
    "NumericalMinimum",
    "PaperCase",
    "case_definitions",
    "equilateral_v_corrected",
    "equilateral_v_printed",
    "errata_checks",
    "format_paper_table",
    "isosceles_v_corrected",
    "isosceles_v_printed",
    "numerical_minimum",
    "paper_cases",
    "rectangle_contacts_fig1",
    "rectangle_grasp_matrix_corrected",
    "rectangle_grasp_matrix_printed",
    "solve_case",
]

Array = NDArray[np.float64]
CostFn = Callable[[Array], Array]  # (B, d) unit gravity directions -> (B,) costs

PAPER_MASS = 2.0  # [kg] any mass would do; not 1 so that the printed "M g²" and (M g)² differ
CM = 0.01  # [m] per cm: the paper's 3D coordinates (44)–(51) carry no unit; read as cm (V is scale-free)
SQRT3 = math.sqrt(3.0)

# Sec. II-A rectangle (Fig. 1): edge L1 along O's y, edge L2 along O's x, contacts r1 on the L1 edge and r2 on
# the L2 edge from their shared vertex (+L2/2, +L1/2). Concrete values chosen here [m].
RECT_L1 = 0.30  # [m]
RECT_L2 = 0.20  # [m]
RECT_R1 = 0.10  # [m]
RECT_R2 = 0.05  # [m]

# Numerical minimization
GRID_POINTS_SPHERE = 4000  # Fibonacci points on S² for the coarse search [-]
GRID_POINTS_CIRCLE = 720  # points on S¹ [-]
N_STARTS = 4  # local refinements from the best distinct grid points [-]
REFINE_XTOL = 1e-11  # tangent-step tolerance of the local refinement [rad]
START_SEPARATION = 0.2  # grid starts closer than this (as lines, ±ĝ) are one start [rad]
# Comparisons
AGREE_ANGLE = 1e-5  # closed form vs numerical optimum, as lines (±ĝ) [rad]
AGREE_COST_REL = 1e-9  # closed form vs numerical V*, relative [-]
FORMULA_RTOL = 1e-6  # a printed formula "matches" the model to this relative tolerance [-]
FD_STEP = 1e-6  # central-difference step for derivatives of V [rad]
STATIONARY_TOL = 1e-6  # |∇V| / (m g)² below this is a stationary point [1/rad]

# Sample attitudes at which printed formulas are compared with the model [rad]
SAMPLE_THETA_2D = (0.1, 0.45, 0.8, 1.2, 2.0, -0.7)
SAMPLE_ANGLES_3D = ((0.3, 0.7), (-1.0, 1.2), (2.0, 0.2), (-2.6, 0.45), (1.1, 1.4), (0.0, 0.9))  # (θ, φ)


def _ro(a: ArrayLike) -> Array:
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


# ------------------------------------------------------------------------------------------- the cases


def rectangle_contacts_fig1(L1: float, L2: float, r1: float, r2: float) -> Array:
    """Return the contacts (2, 2) [m] of Sec. II-A as Fig. 1 describes them, in O at the rectangle's centre.

    Contact 1 on the edge of length L1 (O's y direction, at x = +L2/2), r1 below the shared vertex
    (+L2/2, +L1/2); contact 2 on the edge of length L2 (y = +L1/2), r2 left of it.
    """
    return _ro([[L2 / 2, L1 / 2 - r1], [L2 / 2 - r2, L1 / 2]])


def rectangle_grasp_matrix_printed(L1: float, L2: float, r1: float, r2: float) -> Array:
    """Return the paper's grasp matrix (2), columns (N1, F1, N2, F2), as printed."""
    return _ro([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0], [L1 / 2 - r1, L2 / 2, -L2 / 2 + r2, -L1 / 2]])


def rectangle_grasp_matrix_corrected(L1: float, L2: float, r1: float, r2: float) -> Array:
    """Return the grasp matrix (2) for Fig. 1's geometry: moment-row entries 1 and 3 change sign."""
    return _ro([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0], [r1 - L1 / 2, L2 / 2, L2 / 2 - r2, -L1 / 2]])


def _contacts_of_planar_matrix(L: Array) -> Array:
    """Return the contacts (2, 2) a 3×4 matrix in (2)'s column layout (N1 ∥ x, F1 ∥ y, N2 ∥ y, F2 ∥ x) places.

    The moment of a force (fx, fy) at (x, y) is x fy − y fx, so a y-force column's moment entry is x and an
    x-force column's is −y.
    """
    return _ro([[L[2, 1], -L[2, 0]], [L[2, 2], -L[2, 3]]])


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
    rect_printed = _contacts_of_planar_matrix(rectangle_grasp_matrix_printed(L1, L2, r1, r2))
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
            _ro(rectangle_contacts_fig1(L1, L2, r1, r2)),
            _ro(gravity_dir_from_angles(theta=theta11)),
            rect_claim,
        ),
        PaperCase(
            "rect_printed_L",
            "II-A rectangle, contacts as the printed matrix (2) places them",
            rect_printed,
            _ro(gravity_dir_from_angles(theta=theta11)),
            rect_claim,
        ),
        PaperCase(
            "equilateral",
            "III-B-1 equilateral triangle (44)–(46) [cm]",
            _ro(eq),
            _ro(gravity_dir_from_angles(phi=0.0, theta=0.0)),
            "(48) φ = 0 (θ arbitrary)",
        ),
        PaperCase(
            "isosceles",
            "III-B-2 isosceles right triangle (49)–(51) [cm]",
            _ro(iso),
            _ro(gravity_dir_from_angles(phi=math.pi / 6, theta=-math.pi / 2)),
            "(55) (θ, φ) = (−π/2, π/6)",
        ),
        PaperCase("planar_3", "generalized: 2D, three contacts", _ro(three_2d), None, "(theorem)"),
        PaperCase("five_3d", "generalized: 3D, five contacts", _ro(five), None, "(theorem)"),
        PaperCase(
            "pinch_3d", "generalized: 3D, two contacts (parallel gripper)", _ro(pinch), None, "(theorem)"
        ),
    )


# ----------------------------------------------------------------------------------- numerical minimum


@dataclass(frozen=True)
class NumericalMinimum:
    """A numerical minimum of a cost over unit gravity directions.

    Attributes:
        gravity_dir: (d,) the minimizing unit direction.
        cost: the least cost found.
        method: "scipy Nelder–Mead" or "numpy pattern search", after a grid of ``grid`` points.
        grid: number of grid points.
    """

    gravity_dir: Array
    cost: float
    method: str
    grid: int


def _sphere_grid(k: int, count: int) -> Array:
    """(count, k) roughly uniform unit vectors on S^{k−1}, k = 2 or 3."""
    if k == 2:
        t = np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
        return np.stack([np.cos(t), np.sin(t)], axis=1)
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - z * z)
    a = math.pi * (3.0 - math.sqrt(5.0)) * i
    return np.stack([r * np.cos(a), r * np.sin(a), z], axis=1)


def _tangent_basis(u: Array) -> Array:
    """(k, k−1) orthonormal basis of the tangent space of S^{k−1} at u."""
    _, _, vt = np.linalg.svd(u[None, :])
    return vt[1:].T


def _refine_scipy(f: Callable[[Array], float], u0: Array, step: float) -> tuple[Array, float] | None:
    try:
        from scipy.optimize import minimize
    except ImportError:
        return None
    B = _tangent_basis(u0)

    def unit(x: Array) -> Array:
        v = u0 + B @ x
        return v / np.linalg.norm(v)

    k1 = B.shape[1]
    simplex = np.vstack([np.zeros(k1), step * np.eye(k1)])
    res = minimize(
        lambda x: f(unit(x)),
        np.zeros(k1),
        method="Nelder-Mead",
        options={"initial_simplex": simplex, "xatol": REFINE_XTOL, "fatol": 0.0, "maxiter": 4000},
    )
    u = unit(res.x)
    return u, f(u)


def _refine_numpy(f: Callable[[Array], float], u0: Array, step: float) -> tuple[Array, float]:
    """Compass search on the sphere: try ±step along each tangent direction, halve the step on failure."""
    u, fu = u0, f(u0)
    while step > REFINE_XTOL:
        moved = False
        for b in _tangent_basis(u).T:
            for s in (step, -step):
                v = u + s * b
                v = v / np.linalg.norm(v)
                fv = f(v)
                if fv < fu:
                    u, fu, moved = v, fv, True
                    break
            if moved:
                break
        if not moved:
            step *= 0.5
    return u, fu


def numerical_minimum(
    cost: CostFn,
    dim: int,
    plane_normal: ArrayLike | None = None,
    grid: int | None = None,
    starts: int = N_STARTS,
    use_scipy: bool = True,
) -> NumericalMinimum:
    """Minimize a cost over unit gravity directions: a dense grid, then local refinement from several starts.

    Args:
        cost: maps (B, dim) unit directions to (B,) costs (NaN = infeasible).
        dim: 2 or 3.
        plane_normal: (3,) restricts the search to the great circle perpendicular to it (two contacts in 3D).
        grid: grid size; defaults to GRID_POINTS_SPHERE on S², GRID_POINTS_CIRCLE on a circle.
        starts: number of distinct grid minima refined.
        use_scipy: refine with scipy's Nelder–Mead if importable, else (or if False) a numpy compass search.

    Returns:
        A :class:`NumericalMinimum` (the direction is the best over all starts; ±ĝ are not merged).
    """
    if plane_normal is not None:
        k = np.asarray(plane_normal, dtype=float)
        k = k / np.linalg.norm(k)
        E = _tangent_basis(k)  # (3, 2): the feasible plane
    else:
        E = np.eye(dim)
    kdim = E.shape[1]
    count = grid or (GRID_POINTS_CIRCLE if kdim == 2 else GRID_POINTS_SPHERE)
    U = _sphere_grid(kdim, count)  # (count, k)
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
    method = "numpy compass search"
    for u0 in chosen:
        out = _refine_scipy(f, u0, spacing) if use_scipy else None
        if out is not None:
            method = "scipy Nelder–Mead"
        else:
            out = _refine_numpy(f, u0, spacing)
        if best is None or out[1] < best[1]:
            best = out
    if best is None:
        raise ValueError("the cost is infeasible (NaN) at every grid direction")
    return NumericalMinimum(_ro(E @ best[0]), float(best[1]), f"{method} after a {count}-point grid", count)


def _grasp_cost(grasp: Grasp) -> CostFn:
    def cost(G: Array) -> Array:
        P = np.broadcast_to(grasp.contacts, (G.shape[0], *grasp.contacts.shape))
        return contact_force_cost_batch(P, G, grasp.mass, grasp.gravity)

    return cost


def _line_angle(a: Array, b: Array) -> float:
    """Angle [rad] between the lines spanned by unit vectors a and b (±a are the same line)."""
    return math.acos(min(1.0, abs(float(a @ b))))


def _lower(g: Array) -> Array:
    """Pick the sign of ±ĝ with a non-positive last component (the paper's 0 ≤ θ ≤ π/2, 0 ≤ φ ≤ π/2)."""
    return _ro(-g if g[-1] > 0 else g)


# ------------------------------------------------------------------------------------------ case results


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
    gravity_dir: Array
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


def solve_case(case: PaperCase, use_scipy: bool = True) -> CaseResult:
    """Solve one case by the closed form and by an independent numerical minimization of V."""
    grasp = Grasp(case.contacts, mass=case.mass, gravity=DEFAULT_GRAVITY)
    res = optimal_attitude(grasp)
    normal = None
    if grasp.rank_deficient:
        axis = np.cross(grasp.contacts[0], grasp.contacts[1])
        if np.linalg.norm(axis) > 0.0:
            normal = axis
    num = numerical_minimum(_grasp_cost(grasp), grasp.dim, plane_normal=normal, use_scipy=use_scipy)
    claimed_err = claimed_cost = None
    if case.claimed_gravity_dir is not None:
        claimed_err = _line_angle(case.claimed_gravity_dir, res.gravity_dir)
        claimed_cost = float(_grasp_cost(grasp)(np.asarray(case.claimed_gravity_dir)[None, :])[0])
    return CaseResult(
        case=case,
        gravity_dir=res.gravity_dir,
        angles=res.angles,
        cost=res.cost,
        bound=grasp.min_cost,
        numerical=num,
        angle_error=_line_angle(num.gravity_dir, res.gravity_dir),
        cost_error=abs(num.cost - res.cost) / res.cost,
        claimed_angle_error=claimed_err,
        claimed_cost=claimed_cost,
    )


def paper_cases(use_scipy: bool = True) -> tuple[CaseResult, ...]:
    """Every case of :func:`case_definitions`, solved."""
    return tuple(solve_case(c, use_scipy) for c in case_definitions())


# ------------------------------------------------------------------------------- the printed formulas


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


def _isosceles_dv_printed(theta: float, phi: float, weight: float) -> tuple[float, float]:
    """(53), (54) as printed: (∂V/∂θ, ∂V/∂φ) [N²/rad]."""
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    w = weight**2 / 24.0
    d_th = w * (14 * ct * st * sp**2 - 8 * SQRT3 * ct * sp)
    d_ph = -w * (7 * ct**2 * sp * cp - 8 * cp * sp + 8 * SQRT3 * st * cp**2 - 4 * SQRT3 * st)
    return d_th, d_ph


def _isosceles_dv_corrected(theta: float, phi: float, weight: float) -> tuple[float, float]:
    """(53), (54) corrected (derivatives of the corrected (52)) [N²/rad]."""
    st, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    d_th = weight**2 / 24.0 * (14 * ct * st * sp**2 + 8 * SQRT3 * ct * sp * cp)
    d_ph = -(weight**2) / 12.0 * (7 * ct**2 * sp * cp - 8 * cp * sp - 8 * SQRT3 * st * cp**2 + 4 * SQRT3 * st)
    return d_th, d_ph


def _rect_dv_printed(theta: float, mass: float, L1: float, L2: float, r1: float, r2: float) -> float:
    """(10) as printed, its factor "M g²" read literally [kg·m²/s⁴ — not N²]."""
    return _rect_dv_bracket(theta, L1, L2, r1, r2) * mass * DEFAULT_GRAVITY**2 / (r1**2 + r2**2)


def _rect_dv_corrected(theta: float, mass: float, L1: float, L2: float, r1: float, r2: float) -> float:
    """(10) with the factor (M g)² [N²/rad]."""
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


# ---------------------------------------------------------------------------------------------- errata


@dataclass(frozen=True)
class ErratumCheck:
    """One printed equation of the paper compared with the paper's own model computed by handplan.

    Attributes:
        equation: the paper's equation number(s), e.g. "(47)".
        quantity: what is compared, with units.
        printed: the equation as printed.
        corrected: the corrected form (or "correct as printed").
        printed_value: the printed equation evaluated (at ``where``).
        model_value: the model's value (handplan statics; derivatives by central differences).
        corrected_value: the corrected form evaluated.
        printed_matches: the printed value equals the model's (FORMULA_RTOL).
        corrected_matches: the corrected value equals the model's.
        where: the sample points.
        note: what the discrepancy is and what follows from it.
    """

    equation: str
    quantity: str
    printed: str
    corrected: str
    printed_value: Array
    model_value: Array
    corrected_value: Array
    printed_matches: bool
    corrected_matches: bool
    where: str
    note: str

    @property
    def is_erratum(self) -> bool:
        """The printed equation disagrees with the paper's own model."""
        return not self.printed_matches


def _matches(a: ArrayLike, b: ArrayLike, scale: float) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=FORMULA_RTOL, atol=FORMULA_RTOL * scale))


def _check(
    equation: str,
    quantity: str,
    printed: str,
    corrected: str,
    pv: ArrayLike,
    mv: ArrayLike,
    cv: ArrayLike,
    scale: float,
    where: str,
    note: str,
) -> ErratumCheck:
    return ErratumCheck(
        equation,
        quantity,
        printed,
        corrected,
        _ro(pv),
        _ro(mv),
        _ro(cv),
        _matches(pv, mv, scale),
        _matches(cv, mv, scale),
        where,
        note,
    )


def _angles_cost(grasp: Grasp) -> Callable[[float, float], float]:
    """V(θ, φ) [N²] of the model at the paper's 3D angles."""
    cost = _grasp_cost(grasp)
    return lambda th, ph: float(cost(np.asarray(gravity_dir_from_angles(phi=ph, theta=th))[None, :])[0])


def _fd(f: Callable[[float, float], float], th: float, ph: float) -> tuple[float, float]:
    h = FD_STEP
    return ((f(th + h, ph) - f(th - h, ph)) / (2 * h), (f(th, ph + h) - f(th, ph - h)) / (2 * h))


def _formula_cost(fn: Callable[[float, float, float], float], weight: float) -> CostFn:
    """Wrap a printed 3D formula V(θ, φ) as a cost over unit directions (angles by the paper's definition)."""

    def cost(G: Array) -> Array:
        out = np.empty(G.shape[0])
        for i, g in enumerate(G):
            a = paper_angles(g)
            out[i] = fn(a["theta"], a["phi"], weight)
        return out

    return cost


def errata_checks(use_scipy: bool = True) -> tuple[ErratumCheck, ...]:
    """Check the paper's printed equations against its own model, with numbers from handplan.

    Returns:
        One :class:`ErratumCheck` per equation checked; ``is_erratum`` marks those printed wrong.
    """
    out: list[ErratumCheck] = []
    L1, L2, r1, r2, m = RECT_L1, RECT_L2, RECT_R1, RECT_R2, PAPER_MASS
    W = m * DEFAULT_GRAVITY  # [N]
    W2 = W * W  # [N²]
    rect = Grasp(rectangle_contacts_fig1(L1, L2, r1, r2), mass=m)
    rect_cost = _grasp_cost(rect)

    # (2): the moment row of the grasp matrix for Fig. 1's geometry. Paper columns (N1, F1, N2, F2) are the
    # forces along (x1, y1, y2, x2); the paper's F is the force on the finger, so L = G with those columns.
    G = grasp_matrix(rect.contacts)[:, [0, 1, 3, 2]]
    Lp = rectangle_grasp_matrix_printed(L1, L2, r1, r2)
    Lc = rectangle_grasp_matrix_corrected(L1, L2, r1, r2)
    pc = _contacts_of_planar_matrix(Lp)
    out.append(
        _check(
            "(2)",
            "moment row of L [m]",
            "(L1/2 − r1, L2/2, −L2/2 + r2, −L1/2)",
            "(r1 − L1/2, L2/2, L2/2 − r2, −L1/2)",
            Lp[2],
            G[2],
            Lc[2],
            L1,
            f"L1={L1}, L2={L2}, r1={r1}, r2={r2} m",
            "the printed row puts the contacts at "
            f"{np.round(pc, 4).tolist()} m: L1−r1 and L2−r2 from the shared vertex (each measured from "
            "the far end of its edge), not r1 and r2 as Fig. 1 says; entries 1 and 3 have the wrong sign",
        )
    )

    # (11) against the model of Fig. 1, and against the printed (2).
    theta11 = math.atan((L2 - r2) / (L1 - r1))
    num = numerical_minimum(rect_cost, 2, use_scipy=use_scipy)
    th_model = paper_angles(_lower(num.gravity_dir))["theta"]

    def v_of_matrix(L: Array) -> CostFn:
        LLt_inv = np.linalg.inv(L @ L.T)

        def cost(Gd: Array) -> Array:
            M = np.concatenate([W * Gd, np.zeros((Gd.shape[0], 1))], axis=1)  # weight m g ĝ, zero moment
            return np.einsum("bi,ij,bj->b", M, LLt_inv, M)

        return cost

    th_printed_L = paper_angles(
        _lower(numerical_minimum(v_of_matrix(Lp), 2, use_scipy=use_scipy).gravity_dir)
    )
    out.append(
        _check(
            "(11)",
            "θ* for Fig. 1's geometry [rad]",
            "θ* = atan((L2 − r2)/(L1 − r1))",
            "correct as printed",
            [theta11],
            [th_model],
            [theta11],
            1.0,
            f"L1={L1}, L2={L2}, r1={r1}, r2={r2} m",
            "the numerical minimum of the model's V agrees with (11)",
        )
    )
    out.append(
        _check(
            "(2)→(11)",
            "θ* minimizing Mᵀ(LLᵀ)⁻¹M with L as printed in (2) [rad]",
            "(11) θ* = atan((L2 − r2)/(L1 − r1))",
            "θ* = atan(r2/r1) for the printed (2); (11) holds for Fig. 1",
            [theta11],
            [th_printed_L["theta"]],
            [math.atan(r2 / r1)],
            1.0,
            f"L1={L1}, L2={L2}, r1={r1}, r2={r2} m",
            "(11) does not follow from (2) as printed: its contacts' midpoint is (r2, r1)/2 = "
            f"{np.round(pc.mean(axis=0), 4).tolist()} m",
        )
    )

    # (10): dV/dθ, against central differences of the model's V(θ).
    def v_rect(th: float) -> float:
        return float(rect_cost(np.asarray(gravity_dir_from_angles(theta=th))[None, :])[0])

    h = FD_STEP
    mv = [(v_rect(t + h) - v_rect(t - h)) / (2 * h) for t in SAMPLE_THETA_2D]
    out.append(
        _check(
            "(10)",
            "∂V/∂θ [N²/rad]",
            "[…] M g²/(r1² + r2²)",
            "[…] (M g)²/(r1² + r2²)",
            [_rect_dv_printed(t, m, L1, L2, r1, r2) for t in SAMPLE_THETA_2D],
            mv,
            [_rect_dv_corrected(t, m, L1, L2, r1, r2) for t in SAMPLE_THETA_2D],
            W2,
            f"θ ∈ {SAMPLE_THETA_2D} rad, M = {m} kg",
            "the bracket is right (for Fig. 1's geometry, not for (2)); the factor must be (M g)², "
            "as in (25)",
        )
    )

    # II-B convex object: (15)–(18), (21), (25). An ellipse x²/a² + y²/b² = 1 with contacts at two angles.
    a_ell, b_ell, t1, t2 = 0.08, 0.05, 0.4, 2.0
    P = np.array([[a_ell * math.cos(t), b_ell * math.sin(t)] for t in (t1, t2)])
    phis = [math.atan2(2 * y / b_ell**2, 2 * x / a_ell**2) for x, y in P]  # (13)
    printed_moments, model_moments = [], []
    for (x, y), ph in zip(P, phis, strict=True):
        printed_moments += [-x * math.sin(ph) + y * math.cos(ph), -x * math.cos(ph) - y * math.sin(ph)]
        n_dir, t_dir = (math.cos(ph), math.sin(ph)), (-math.sin(ph), math.cos(ph))  # columns of (14)
        model_moments += [x * n_dir[1] - y * n_dir[0], x * t_dir[1] - y * t_dir[0]]  # p × u, as in (2)
    out.append(
        _check(
            "(15)–(18)",
            "moment entries L31…L34 of (14) [m]",
            "L31 = −x1 sin φ1 + y1 cos φ1, L32 = −x1 cos φ1 − y1 sin φ1, …",
            "L31 = x1 sin φ1 − y1 cos φ1, L32 = x1 cos φ1 + y1 sin φ1, … (or flip (21))",
            printed_moments,
            model_moments,
            [-v for v in printed_moments],
            a_ell,
            f"ellipse a={a_ell}, b={b_ell} m, contacts at t={t1}, {t2} rad",
            "(15)–(18) use the moment −(p × f), opposite to (2) and to (21): with them LLᵀ has +Y, −X "
            "where (21) prints −Y, X. Harmless: the moment entry of M is 0, so V is unchanged",
        )
    )
    Gc = grasp_matrix(P)
    X, Y = P[:, 0].sum(), P[:, 1].sum()
    lam = float((P**2).sum())
    LLt = Gc @ Gc.T
    out.append(
        _check(
            "(21), (24)",
            "LLᵀ entries (1,3), (2,3), (3,3) [m, m, m²]",
            "(−Y, X, λ), λ = Σ xᵢ² + yᵢ²",
            "correct as printed (moment p × f)",
            [-Y, X, lam],
            [LLt[0, 2], LLt[1, 2], LLt[2, 2]],
            [-Y, X, lam],
            a_ell,
            f"ellipse a={a_ell}, b={b_ell} m, contacts at t={t1}, {t2} rad",
            "",
        )
    )
    conv = Grasp(P, mass=m)
    conv_cost = _grasp_cost(conv)
    Delta = 2 * float(((P[0] - P[1]) ** 2).sum())

    def v25(th: float) -> float:
        return W2 / Delta * (2 * lam - (X * math.sin(th) + Y * math.cos(th)) ** 2)

    out.append(
        _check(
            "(25), (26)",
            "V(θ) at α = 0 [N²]",
            "(Mg)²/Δ (2λ − (X sin θ + Y cos θ)²), Δ = 2|p1 − p2|²",
            "correct as printed",
            [v25(t) for t in SAMPLE_THETA_2D],
            [
                float(conv_cost(np.asarray(gravity_dir_from_angles(theta=t))[None, :])[0])
                for t in SAMPLE_THETA_2D
            ],
            [v25(t) for t in SAMPLE_THETA_2D],
            W2,
            f"θ ∈ {SAMPLE_THETA_2D} rad",
            "",
        )
    )

    # (35): M_z, the z component of the weight m g ĝ.
    pv = [W * math.cos(th) for th, _ in SAMPLE_ANGLES_3D]
    mv = [W * float(gravity_dir_from_angles(phi=ph, theta=th)[2]) for th, ph in SAMPLE_ANGLES_3D]
    cv = [-W * math.cos(ph) for _, ph in SAMPLE_ANGLES_3D]
    out.append(
        _check(
            "(35)",
            "M_z, weight along Z [N]",
            "M_z = Mg cos θ",
            "M_z = −Mg cos φ",
            pv,
            mv,
            cv,
            W,
            f"(θ, φ) ∈ {SAMPLE_ANGLES_3D} rad",
            "θ for φ, and the sign: φ is measured from −Z, so the weight's Z component is −Mg cos φ "
            "(with (33), (34) as printed)",
        )
    )

    # (39): the null space of L (6×9) lies in R⁹.
    iso_p = case_definitions()[3].contacts
    _, sv, vt = np.linalg.svd(grasp_matrix(iso_p))
    null = vt[int((sv > 1e-12 * sv[0]).sum()) :]
    out.append(
        _check(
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
    )

    # (47) equilateral.
    eq = Grasp(case_definitions()[2].contacts, mass=m)
    v_eq = _angles_cost(eq)
    out.append(
        _check(
            "(47)",
            "V(θ, φ), equilateral (44)–(46) [N²]",
            "(Mg)²/9 (5 − cos φ)",
            "(Mg)²/9 (5 − 2 cos² φ)",
            [equilateral_v_printed(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
            [v_eq(th, ph) for th, ph in SAMPLE_ANGLES_3D],
            [equilateral_v_corrected(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
            W2,
            f"(θ, φ) ∈ {SAMPLE_ANGLES_3D} rad",
            f"at φ = 0 the printed form gives {equilateral_v_printed(0, 0, 1):.6f} (Mg)², the model "
            f"{v_eq(0.0, 0.0) / W2:.6f} (Mg)² = (Mg)²/3; (48) φ = 0 still holds",
        )
    )

    # (52)–(55) isosceles.
    iso = Grasp(iso_p, mass=m)
    v_iso = _angles_cost(iso)
    g_flip = [v_iso(th, math.pi - ph) for th, ph in SAMPLE_ANGLES_3D]  # ĝ_z → −ĝ_z: M_z = +Mg cos φ
    flip_ok = _matches([isosceles_v_printed(th, ph, W) for th, ph in SAMPLE_ANGLES_3D], g_flip, W2)
    out.append(
        _check(
            "(52)",
            "V(θ, φ), isosceles right (49)–(51) [N²]",
            "(Mg)²/24 (13 cos²θ sin²φ + 20 sin²θ sin²φ − 8√3 sin θ sin φ cos φ + 12 cos²φ)",
            "(Mg)²/24 (13 cos²θ sin²φ + 20 sin²θ sin²φ + 8√3 sin θ sin φ cos φ + 12 cos²φ)",
            [isosceles_v_printed(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
            [v_iso(th, ph) for th, ph in SAMPLE_ANGLES_3D],
            [isosceles_v_corrected(th, ph, W) for th, ph in SAMPLE_ANGLES_3D],
            W2,
            f"(θ, φ) ∈ {SAMPLE_ANGLES_3D} rad",
            "the sign of the cross term; the printed form "
            + ("is exactly" if flip_ok else "is not")
            + " the model's V with M_z = +Mg cos φ (gravity mirrored in the X–Y plane)",
        )
    )
    d_model = [_fd(v_iso, th, ph) for th, ph in SAMPLE_ANGLES_3D]
    d_pr = [_isosceles_dv_printed(th, ph, W) for th, ph in SAMPLE_ANGLES_3D]
    d_co = [_isosceles_dv_corrected(th, ph, W) for th, ph in SAMPLE_ANGLES_3D]

    def v52(th: float, ph: float) -> float:
        return isosceles_v_printed(th, ph, W)

    d52 = [_fd(v52, th, ph) for th, ph in SAMPLE_ANGLES_3D]
    own53 = _matches([d[0] for d in d_pr], [d[0] for d in d52], W2)
    own54 = _matches([d[1] for d in d_pr], [d[1] for d in d52], W2)
    half54 = _matches([2 * d[1] for d in d_pr], [d[1] for d in d52], W2)
    out.append(
        _check(
            "(53)",
            "∂V/∂θ [N²/rad]",
            "(Mg)²/24 (14 cos θ sin θ sin²φ − 8√3 cos θ sin φ)",
            "(Mg)²/24 (14 cos θ sin θ sin²φ + 8√3 cos θ sin φ cos φ)",
            [d[0] for d in d_pr],
            [d[0] for d in d_model],
            [d[0] for d in d_co],
            W2,
            f"(θ, φ) ∈ {SAMPLE_ANGLES_3D} rad",
            "besides (52)'s sign, the printed (53) is "
            + ("" if own53 else "not ")
            + "the θ-derivative of the printed (52): its last term lacks a factor cos φ",
        )
    )
    out.append(
        _check(
            "(54)",
            "∂V/∂φ [N²/rad]",
            "−(Mg)²/24 (7 cos²θ sin φ cos φ − 8 cos φ sin φ + 8√3 sin θ cos²φ − 4√3 sin θ)",
            "−(Mg)²/12 (7 cos²θ sin φ cos φ − 8 cos φ sin φ − 8√3 sin θ cos²φ + 4√3 sin θ)",
            [d[1] for d in d_pr],
            [d[1] for d in d_model],
            [d[1] for d in d_co],
            W2,
            f"(θ, φ) ∈ {SAMPLE_ANGLES_3D} rad",
            "besides (52)'s sign, the printed (54) is "
            + ("" if own54 else "not ")
            + "the φ-derivative of the printed (52)"
            + ("; it is half of it (factor 1/24 should be 1/12)" if half54 else ""),
        )
    )
    g55 = np.asarray(gravity_dir_from_angles(phi=math.pi / 6, theta=-math.pi / 2))
    g_model = _lower(numerical_minimum(_grasp_cost(iso), 3, use_scipy=use_scipy).gravity_dir)
    g52 = _lower(numerical_minimum(_formula_cost(isosceles_v_printed, W), 3, use_scipy=use_scipy).gravity_dir)
    g52c = _lower(
        numerical_minimum(_formula_cost(isosceles_v_corrected, W), 3, use_scipy=use_scipy).gravity_dir
    )
    a52 = paper_angles(g52)
    out.append(
        _check(
            "(55)",
            "optimal ĝ (isosceles) [-]",
            "(θ, φ) = (−π/2, π/6)",
            "correct as printed",
            g55,
            g_model,
            g55,
            1.0,
            "numerical minimum of the model's V",
            "(55) is the model's optimum (gravity from the centroid through the COM)",
        )
    )
    out.append(
        _check(
            "(52)→(55)",
            "ĝ minimizing (52) over φ ∈ [0, π/2] [-]",
            "(52) as printed, minimized numerically",
            "(52) corrected, minimized numerically",
            g52,
            g_model,
            g52c,
            1.0,
            "numerical minima of the printed and corrected (52) and of the model's V",
            f"the printed (52) is least at (θ, φ) = ({a52['theta']:.6f}, {a52['phi']:.6f}) rad = (π/2, π/6), "
            "so (55) does not follow from (52)–(54) as printed; it does from the corrected ones",
        )
    )

    # (62)–(69): LLᵀ for three contacts whose centroid is on Z, against G Gᵀ of the model.
    sc_p = np.array([[0.05, 0.01, 0.04], [-0.03, 0.04, 0.06], [-0.02, -0.05, 0.05]])  # centroid (0, 0, 0.05)
    x, y, z = sc_p.T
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
    G3 = grasp_matrix(sc_p)
    out.append(
        _check(
            "(62)–(69)",
            "LLᵀ (6×6) for contacts with centroid on Z [1, m, m²]",
            "(62) with (63)–(69)",
            "correct as printed",
            LLt62.ravel(),
            (G3 @ G3.T).ravel(),
            LLt62.ravel(),
            0.01,
            "scalene triangle (0.05, 0.01, 0.04), (−0.03, 0.04, 0.06), (−0.02, −0.05, 0.05) m",
            "",
        )
    )

    # (70)–(76): a scalene triangle whose centroid is on Z. V has the form (70); its E's follow from the
    # closed form V = (Mg)² [1/3 + h² (g_y, −g_x) A (g_y, −g_x)ᵀ], A the X–Y block of J⁻¹, centroid (0, 0, h).
    sc = Grasp(sc_p, mass=m)
    hgt = float(sc.centroid[2])
    A = np.linalg.inv(sc.second_moment)[:2, :2]
    E1, E2, E3, E4 = (
        hgt**2 * (A[1, 1] - A[0, 0]),
        -(hgt**2) * A[0, 0],
        -2 * hgt**2 * A[0, 1],
        1 / 3 + hgt**2 * A[0, 0],
    )
    v_sc = _angles_cost(sc)

    def v70(th: float, ph: float) -> float:
        sp2, ct, st = math.sin(ph) ** 2, math.cos(th), math.sin(th)
        return W2 * (E1 * ct**2 * sp2 + E2 * math.cos(ph) ** 2 + E3 * ct * st * sp2 + E4)

    out.append(
        _check(
            "(70)",
            "V(θ, φ), centroid on Z [N²]",
            "(Mg)²/E0 (E1 cos²θ sin²φ + E2 cos²φ + E3 cos θ sin θ sin²φ + E4)",
            "correct as printed (E0 = 1, E1 = h²(A₂₂ − A₁₁), E2 = −h²A₁₁, E3 = −2h²A₁₂, E4 = 1/3 + h²A₁₁)",
            [v70(th, ph) for th, ph in SAMPLE_ANGLES_3D],
            [v_sc(th, ph) for th, ph in SAMPLE_ANGLES_3D],
            [v70(th, ph) for th, ph in SAMPLE_ANGLES_3D],
            W2,
            "scalene triangle, (θ, φ) samples",
            "A = the X–Y block of J⁻¹, h the centroid's height",
        )
    )
    # Stationary points on φ = π/2: ∂V/∂φ ∝ sin φ cos φ vanishes, and ∂V/∂θ vanishes where (73) holds.
    th_c = sorted(((0.5 * math.atan2(E3, E1)) + k * math.pi / 2) % math.pi for k in range(2))
    ths = np.linspace(0.0, math.pi, 3601)
    vals = np.array([v_sc(t, math.pi / 2) for t in ths])
    d = np.gradient(vals, ths)
    roots = []
    for i in np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]:
        lo, hi = ths[i], ths[i + 1]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if np.sign(_fd(v_sc, mid, math.pi / 2)[0]) == np.sign(_fd(v_sc, lo, math.pi / 2)[0]):
                lo = mid
            else:
                hi = mid
        grad = _fd(v_sc, 0.5 * (lo + hi), math.pi / 2)
        if math.hypot(*grad) <= STATIONARY_TOL * W2:
            roots.append(0.5 * (lo + hi))
    roots = sorted(set(round(r, 9) for r in roots if 1e-6 < r < math.pi - 1e-6))
    out.append(
        _check(
            "(71)–(76)",
            "θ [rad] of stationary points of V at φ = π/2 (θ mod π)",
            "(75)–(76): the branch sin φ ≠ 0 'rarely' holds, so φ = 0 is the solution",
            "(72) also vanishes at cos φ = 0; with (73) tan 2θ = E3/E1 this always gives stationary points",
            [],
            roots,
            th_c,
            1.0,
            "scalene triangle (0.05, 0.01, 0.04), (−0.03, 0.04, 0.06), (−0.02, −0.05, 0.05) m",
            "the case analysis misses the factor cos φ of (72): φ = π/2 with tan 2θ = E3/E1 is always "
            "stationary "
            f"(V there = {min(v_sc(t, math.pi / 2) for t in th_c) / W2:.4f} and "
            f"{max(v_sc(t, math.pi / 2) for t in th_c) / W2:.4f} (Mg)² > 1/3); φ = 0 is the minimum by the "
            "Cauchy–Schwarz bound of docs/theory.md, not by elimination",
        )
    )
    return tuple(out)


# ------------------------------------------------------------------------------------------------ table


def _fmt_vec(v: Array) -> str:
    return "(" + ", ".join(f"{x + 0.0:+.6f}" for x in np.round(v, 9)) + ")"


def _fmt_angles(a: dict[str, float]) -> str:
    if "phi" in a:
        return f"φ={math.degrees(a['phi']):8.4f}° θ={math.degrees(a['theta']):9.4f}°"
    return f"θ={math.degrees(a['theta']):9.4f}°"


def _fmt_vals(v: Array) -> str:
    if v.size == 0:
        return "—"
    if v.size <= 3:
        return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
    return f"[{v[0]:.6g}, {v[1]:.6g}, … ({v.size})]"


def format_paper_table(use_scipy: bool = True) -> str:
    """Format every case (closed form beside a numerical minimum) and the errata checks as a table."""
    lines = [
        "Seed paper (Ito et al., Optimal Direction of Grasped Object Minimizing Contact Forces), by handplan",
        f"m = {PAPER_MASS} kg, g = {DEFAULT_GRAVITY} m/s²; V = Σ‖fᵢ‖² [N²]; ĝ = gravity direction in O "
        "(closed form: from the contact centroid through the COM); ±ĝ give equal V",
        "",
    ]
    results = paper_cases(use_scipy)
    for r in results:
        c, n = r.case, r.case.contacts.shape[0]
        W2 = (c.mass * DEFAULT_GRAVITY) ** 2
        lines.append(f"[{c.key}] {c.title}  (n={n}, {c.contacts.shape[1]}D)")
        lines.append(f"  closed form   ĝ={_fmt_vec(r.gravity_dir)}  {_fmt_angles(r.angles)}")
        lines.append(
            f"                V*={r.cost:.9g} N² = {r.cost / W2:.9f} (mg)²   bound (mg)²/n = {r.bound:.9g}"
        )
        g_num = (
            r.numerical.gravity_dir
            if float(r.numerical.gravity_dir @ r.gravity_dir) >= 0
            else -r.numerical.gravity_dir
        )
        lines.append(
            f"  numerical     ĝ={_fmt_vec(g_num)}  V={r.numerical.cost:.9g} N²  ({r.numerical.method})"
        )
        lines.append(
            f"  agreement     angle {r.angle_error:.2e} rad, cost {r.cost_error:.2e} rel  "
            f"{'OK' if r.agrees else 'DISAGREE'}"
        )
        if r.claimed_cost is not None:
            verdict = "holds" if r.claim_holds else "does NOT hold"
            lines.append(
                f"  paper claims  {c.claimed}: {verdict} (off by {r.claimed_angle_error:.4g} rad; "
                f"V there = {r.claimed_cost / W2:.9f} (mg)²)"
            )
        lines.append("")
    lines.append("Errata: the paper's printed equations against its own model (numbers from handplan)")
    for e in errata_checks(use_scipy):
        status = "ERRATUM" if e.is_erratum else "ok     "
        lines.append(f"  {status} {e.equation:10s} {e.quantity}")
        lines.append(f"          printed   {e.printed}  →  {_fmt_vals(e.printed_value)}")
        lines.append(f"          model               →  {_fmt_vals(e.model_value)}")
        if e.is_erratum:
            ok = "matches" if e.corrected_matches else "DOES NOT match"
            lines.append(
                f"          corrected {e.corrected}  →  {_fmt_vals(e.corrected_value)} ({ok} the model)"
            )
        if e.note:
            lines.append(f"          {e.note}")
        lines.append(f"          at {e.where}")
    return "\n".join(lines)
