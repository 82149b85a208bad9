"""The seed paper's cases and errata (handplan.core.paper), checked against the paper's model computed here.

The model values come from the statics of the paper's own assumptions, built in this file: the grasp matrix
by hand, V(ĝ) = (m g)² ĝᵀ A ĝ with A the force block of (G Gᵀ)⁻¹ (the pseudo-inverse solution), optima by
scipy. The printed formulas are typed from the paper; the corrected ones from docs/theory.md's derivation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from handplan.core.paper import (
    CM,
    PAPER_MASS,
    RECT_L1,
    RECT_L2,
    RECT_R1,
    RECT_R2,
    case_definitions,
    errata_checks,
    format_paper_table,
    numerical_minimum,
    paper_cases,
    rectangle_contacts_fig1,
    rectangle_grasp_matrix_printed,
)
from handplan.core.statics import DEFAULT_GRAVITY

S3 = math.sqrt(3.0)
W = PAPER_MASS * DEFAULT_GRAVITY  # [N]
ANGLES = settings(max_examples=40, deadline=None)
phis = st.floats(0.05, math.pi / 2 - 0.05)
thetas = st.floats(-math.pi, math.pi)

# The paper's data, typed from the paper [cm → m]
EQUILATERAL = np.array([[6, -2 * S3, 4], [-6, -2 * S3, 4], [0, 4 * S3, 4]]) * 0.01  # (44)–(46)
ISOSCELES = np.array([[4 * S3, 0, 4], [-4 * S3, 0, 4], [0, 4 * S3, 4]]) * 0.01  # (49)–(51)


def skew(v):
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def grasp_matrix_by_hand(p: np.ndarray) -> np.ndarray:
    if p.shape[1] == 2:
        return np.vstack([np.tile(np.eye(2), len(p)), np.ravel(np.column_stack([-p[:, 1], p[:, 0]]))])
    return np.hstack([np.vstack([np.eye(3), skew(q)]) for q in p])


def model_V(p: np.ndarray, g: np.ndarray, weight: float = W) -> float:
    """V = ‖G⁺ w‖² for the weight's wrench w = (−m g ĝ, 0), directly by the pseudo-inverse."""
    G = grasp_matrix_by_hand(p)
    w = np.zeros(G.shape[0])
    w[: p.shape[1]] = -weight * np.asarray(g) / np.linalg.norm(g)
    return float(np.sum((np.linalg.pinv(G) @ w) ** 2))


def g3(theta: float, phi: float) -> np.ndarray:
    """The paper's 3D direction: φ from −Z, azimuth θ from X (Sec. III-A, Fig. 3)."""
    return np.array([math.sin(phi) * math.cos(theta), math.sin(phi) * math.sin(theta), -math.cos(phi)])


def g2(theta: float) -> np.ndarray:
    """The paper's 2D direction: θ clockwise from −y, so the weight is (−Mg sin θ, −Mg cos θ), (4), (12)."""
    return np.array([-math.sin(theta), -math.cos(theta)])


def scipy_minimum(p: np.ndarray) -> tuple[np.ndarray, float]:
    """Least V over the sphere (or circle; for two contacts in 3D, their feasible great circle)."""
    d = p.shape[1]
    if d == 3 and len(p) == 2:
        k = np.cross(p[0], p[1])
        k /= np.linalg.norm(k)
        e1 = np.cross(k, [1.0, 0.0, 0.0] if abs(k[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(k, e1)

        def V(x):
            return model_V(p, math.cos(x[0]) * e1 + math.sin(x[0]) * e2)

        starts = [np.array([a]) for a in np.linspace(0, 2 * math.pi, 6, endpoint=False)]
        to_g = lambda x: math.cos(x[0]) * e1 + math.sin(x[0]) * e2  # noqa: E731
    else:

        def V(x):
            return model_V(p, x)

        rng = np.random.default_rng(5)
        starts = list(rng.normal(size=(5, d)))
        to_g = lambda x: x / np.linalg.norm(x)  # noqa: E731
    best = min(
        (minimize(V, x0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-13}) for x0 in starts),
        key=lambda r: r.fun,
    )
    return to_g(best.x), float(best.fun)


def line_angle(a, b) -> float:
    return math.acos(min(1.0, abs(float(np.dot(a, b))) / (np.linalg.norm(a) * np.linalg.norm(b))))


@pytest.fixture(scope="module")
def results():
    return {r.case.key: r for r in paper_cases()}


@pytest.fixture(scope="module")
def errata():
    return {e.equation: e for e in errata_checks()}


# ---------------------------------------------------------------------------------------------- cases


def test_cases_use_the_papers_contact_points():
    cases = {c.key: c for c in case_definitions()}
    assert np.allclose(cases["equilateral"].contacts, EQUILATERAL)
    assert np.allclose(cases["isosceles"].contacts, ISOSCELES)
    assert CM == 0.01
    # Fig. 1: contacts on adjacent edges, r1 and r2 from their shared vertex (L2/2, L1/2)
    p = cases["rect_fig1"].contacts
    vertex = np.array([RECT_L2 / 2, RECT_L1 / 2])
    assert math.isclose(np.linalg.norm(p[0] - vertex), RECT_R1) and math.isclose(p[0, 0], RECT_L2 / 2)
    assert math.isclose(np.linalg.norm(p[1] - vertex), RECT_R2) and math.isclose(p[1, 1], RECT_L1 / 2)
    assert len(cases["five_3d"].contacts) == 5


@pytest.mark.parametrize("key", [c.key for c in case_definitions()])
def test_each_case_closed_form_agrees_with_an_independent_numerical_minimum(results, key):
    r = results[key]
    p = r.case.contacts
    g_num, V_num = scipy_minimum(p)
    W2 = (r.case.mass * DEFAULT_GRAVITY) ** 2
    assert math.isclose(V_num, W2 / len(p), rel_tol=1e-9)  # the theorem's (m g)²/n
    assert math.isclose(r.cost, V_num, rel_tol=1e-9)
    assert line_angle(r.gravity_dir_O, g_num) < 1e-4
    # the closed form: gravity from the contact centroid through the COM, with the contacts above
    c = p.mean(axis=0)
    assert np.allclose(r.gravity_dir_O, -c / np.linalg.norm(c), atol=1e-12)
    # the module's own numerical minimum agrees too
    assert r.agrees
    assert line_angle(r.numerical.gravity_dir_O, g_num) < 1e-4


def test_the_papers_claimed_optima(results):
    # (11) for Fig. 1's rectangle, (48) and (55) hold; (11) is not the optimum of the contacts (2) encodes
    assert results["rect_fig1"].claim_holds
    assert results["equilateral"].claim_holds
    assert results["isosceles"].claim_holds
    assert results["rect_printed_L"].claim_holds is False
    assert results["rect_printed_L"].claimed_cost > results["rect_printed_L"].cost
    assert results["five_3d"].claim_holds is None
    th = math.atan((RECT_L2 - RECT_R2) / (RECT_L1 - RECT_R1))
    assert math.isclose(model_V(results["rect_fig1"].case.contacts, g2(th)), W**2 / 2, rel_tol=1e-12)
    assert math.isclose(model_V(ISOSCELES, g3(-math.pi / 2, math.pi / 6)), W**2 / 3, rel_tol=1e-12)
    assert math.isclose(model_V(EQUILATERAL, g3(0.7, 0.0)), W**2 / 3, rel_tol=1e-12)


def test_every_case_is_refined_by_scipy_to_the_closed_form(results):
    # the numerical check is scipy's Nelder–Mead after the grid, and lands on the closed form's line
    for r in results.values():
        assert r.agrees, r.case.key
        assert "scipy Nelder–Mead" in r.numerical.method
        assert line_angle(r.numerical.gravity_dir_O, r.gravity_dir_O) < 1e-5


def _quadratic_form(A: np.ndarray):
    return lambda G: np.einsum("bi,ij,bj->b", G, A, G)


@pytest.mark.parametrize("dim", [2, 3])
def test_numerical_minimum_finds_the_least_eigenvector_of_a_quadratic_form(dim):
    # min over unit ĝ of ĝᵀ A ĝ is A's least eigenvalue, at its eigenvector (±): numpy's eigh is the reference
    rng = np.random.default_rng(11 + dim)
    Q, _ = np.linalg.qr(rng.normal(size=(dim, dim)))
    A = Q @ np.diag(np.linspace(1.0, 3.0, dim)) @ Q.T
    res = numerical_minimum(_quadratic_form(A), dim)
    w, v = np.linalg.eigh(A)
    assert math.isclose(res.cost, w[0], rel_tol=1e-9)
    assert line_angle(res.gravity_dir_O, v[:, 0]) < 1e-5
    assert math.isclose(np.linalg.norm(res.gravity_dir_O), 1.0, rel_tol=1e-12)


def test_numerical_minimum_on_a_great_circle_stays_on_it():
    # with plane_normal k the minimum is over unit ĝ ⟂ k: A's least eigenvalue restricted to that plane
    rng = np.random.default_rng(7)
    M = rng.normal(size=(3, 3))
    A = M @ M.T + np.eye(3)
    k = np.array([0.3, -0.5, 0.8])
    e1 = np.cross(k, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(k, e1) / np.linalg.norm(k)
    E = np.column_stack([e1, e2])  # (3, 2) orthonormal basis of the plane ⟂ k
    w, v = np.linalg.eigh(E.T @ A @ E)
    res = numerical_minimum(_quadratic_form(A), 3, plane_normal=k)
    assert abs(float(res.gravity_dir_O @ k)) < 1e-12
    assert math.isclose(res.cost, w[0], rel_tol=1e-9)
    assert line_angle(res.gravity_dir_O, E @ v[:, 0]) < 1e-5


# --------------------------------------------------------------------------------------------- errata


def test_equation_2_contradicts_fig_1_and_11():
    L1, L2, r1, r2 = RECT_L1, RECT_L2, RECT_R1, RECT_R2
    # (2) as printed (columns N1, F1, N2, F2 = forces along x1, y1, y2, x2)
    L = np.array([[1, 0, 0, 1], [0, 1, 1, 0], [L1 / 2 - r1, L2 / 2, -L2 / 2 + r2, -L1 / 2]])
    assert np.allclose(rectangle_grasp_matrix_printed(L1, L2, r1, r2), L)
    # the grasp matrix of Fig. 1's contacts in (2)'s layout
    G = grasp_matrix_by_hand(rectangle_contacts_fig1(L1, L2, r1, r2))[:, [0, 1, 3, 2]]
    assert not np.allclose(G, L)
    assert np.allclose(G[2], [r1 - L1 / 2, L2 / 2, L2 / 2 - r2, -L1 / 2])  # the corrected row
    # V from (2) as printed, minimized over the paper's range 0 ≤ θ ≤ π/2
    inv = np.linalg.inv(L @ L.T)
    th = np.linspace(0, math.pi / 2, 200001)
    M = W * np.stack([-np.sin(th), -np.cos(th), np.zeros_like(th)], axis=1)
    th_printed = th[np.argmin(np.einsum("bi,ij,bj->b", M, inv, M))]
    assert abs(th_printed - math.atan(r2 / r1)) < 1e-4
    assert abs(th_printed - math.atan((L2 - r2) / (L1 - r1))) > 0.1  # (11) does not follow from (2)
    inv_c = np.linalg.inv(G @ G.T)
    th_fig1 = th[np.argmin(np.einsum("bi,ij,bj->b", M, inv_c, M))]
    assert abs(th_fig1 - math.atan((L2 - r2) / (L1 - r1))) < 1e-4  # (11) holds for Fig. 1


@ANGLES
@given(st.floats(-math.pi, math.pi))
def test_equation_10_needs_mg_squared(theta):
    L1, L2, r1, r2, m = RECT_L1, RECT_L2, RECT_R1, RECT_R2, PAPER_MASS
    p = rectangle_contacts_fig1(L1, L2, r1, r2)
    h = 1e-6
    dV = (model_V(p, g2(theta + h)) - model_V(p, g2(theta - h))) / (2 * h)
    c, s = math.cos(theta), math.sin(theta)
    bracket = (
        (-2 * L1 * L2 + 2 * L1 * r2 + 2 * r1 * L2 - 2 * r1 * r2) * c**2
        + ((L1 - r1) ** 2 - (L2 - r2) ** 2) * c * s
        + L1 * L2
        - L1 * r2
        - r1 * L2
        + r1 * r2
    )
    assert math.isclose(
        dV, bracket * (m * DEFAULT_GRAVITY) ** 2 / (r1**2 + r2**2), rel_tol=1e-5, abs_tol=1e-6
    )
    if abs(bracket) > 1e-3:
        assert not math.isclose(dV, bracket * m * DEFAULT_GRAVITY**2 / (r1**2 + r2**2), rel_tol=1e-3)


@ANGLES
@given(thetas, st.floats(0.0, math.pi))
def test_equation_35_mz_is_minus_mg_cos_phi(theta, phi):
    weight_z = W * g3(theta, phi)[2]  # the weight m g ĝ along Z
    assert math.isclose(weight_z, -W * math.cos(phi), abs_tol=1e-12)


def test_equation_35_printed_is_wrong():
    theta, phi = 0.3, 1.1
    assert not math.isclose(W * g3(theta, phi)[2], W * math.cos(theta), rel_tol=1e-3)


@ANGLES
@given(thetas, phis)
def test_equation_47_equilateral(theta, phi):
    V = model_V(EQUILATERAL, g3(theta, phi))
    printed = W**2 / 9 * (5 - math.cos(phi))
    corrected = W**2 / 9 * (5 - 2 * math.cos(phi) ** 2)
    assert math.isclose(V, corrected, rel_tol=1e-9)
    # printed and model agree only where cos φ = 2 cos² φ (φ = π/3, π/2): away from there they differ
    if abs(math.cos(phi) - 2 * math.cos(phi) ** 2) > 0.05:
        assert not math.isclose(V, printed, rel_tol=1e-3)


def test_equation_47_printed_gives_the_wrong_minimum():
    assert math.isclose(model_V(EQUILATERAL, g3(0.0, 0.0)), W**2 / 3, rel_tol=1e-12)
    assert math.isclose(W**2 / 9 * (5 - math.cos(0.0)), 4 * W**2 / 9)  # printed: 4/9, not 1/3


@ANGLES
@given(thetas, phis)
def test_equation_52_isosceles_cross_term_sign(theta, phi):
    st_, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    V = model_V(ISOSCELES, g3(theta, phi))
    base = 13 * ct**2 * sp**2 + 20 * st_**2 * sp**2 + 12 * cp**2
    cross = 8 * S3 * st_ * sp * cp
    assert math.isclose(V, W**2 / 24 * (base + cross), rel_tol=1e-9)
    if abs(cross) > 1e-3 * base:
        assert not math.isclose(V, W**2 / 24 * (base - cross), rel_tol=1e-6)
    # the printed form is the model with gravity mirrored in the X–Y plane (M_z = +Mg cos φ)
    mirrored = g3(theta, phi) * np.array([1, 1, -1])
    assert math.isclose(model_V(ISOSCELES, mirrored), W**2 / 24 * (base - cross), rel_tol=1e-9)


@ANGLES
@given(thetas, phis)
def test_equations_53_54_derivatives(theta, phi):
    st_, ct, sp, cp = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    h = 1e-6
    dth = (model_V(ISOSCELES, g3(theta + h, phi)) - model_V(ISOSCELES, g3(theta - h, phi))) / (2 * h)
    dph = (model_V(ISOSCELES, g3(theta, phi + h)) - model_V(ISOSCELES, g3(theta, phi - h))) / (2 * h)
    tol = 1e-6 * W**2
    corrected53 = W**2 / 24 * (14 * ct * st_ * sp**2 + 8 * S3 * ct * sp * cp)
    corrected54 = -(W**2) / 12 * (7 * ct**2 * sp * cp - 8 * cp * sp - 8 * S3 * st_ * cp**2 + 4 * S3 * st_)
    assert abs(dth - corrected53) < tol
    assert abs(dph - corrected54) < tol
    printed53 = W**2 / 24 * (14 * ct * st_ * sp**2 - 8 * S3 * ct * sp)
    printed54 = -(W**2) / 24 * (7 * ct**2 * sp * cp - 8 * cp * sp + 8 * S3 * st_ * cp**2 - 4 * S3 * st_)
    if abs(ct) > 0.05:
        assert abs(dth - printed53) > 100 * tol
    assert abs(dph - printed54) > 100 * tol or abs(dph) < 1e-3 * W**2


def test_equation_55_is_the_model_optimum_but_not_that_of_the_printed_52():
    g55 = g3(-math.pi / 2, math.pi / 6)
    g_num, V_num = scipy_minimum(ISOSCELES)
    assert line_angle(g_num, g55) < 1e-4 and math.isclose(V_num, W**2 / 3, rel_tol=1e-9)

    def printed52(th, ph):
        s, c, sp, cp = math.sin(th), math.cos(th), math.sin(ph), math.cos(ph)
        return W**2 / 24 * (13 * c**2 * sp**2 + 20 * s**2 * sp**2 - 8 * S3 * s * sp * cp + 12 * cp**2)

    # over the paper's range 0 ≤ φ ≤ π/2 the printed (52) is least at (θ, φ) = (π/2, π/6), not at (55)
    TH, PH = np.meshgrid(np.linspace(-math.pi, math.pi, 721), np.linspace(0, math.pi / 2, 181))
    vals = np.vectorize(printed52)(TH, PH)
    i = np.unravel_index(np.argmin(vals), vals.shape)
    assert abs(TH[i] - math.pi / 2) < 1e-2 and abs(PH[i] - math.pi / 6) < 1e-2
    assert printed52(-math.pi / 2, math.pi / 6) > printed52(math.pi / 2, math.pi / 6) + 0.1 * W**2


def test_equation_39_null_space_lives_in_r9():
    G = grasp_matrix_by_hand(ISOSCELES)
    _, sv, vt = np.linalg.svd(G)
    null = vt[int((sv > 1e-12 * sv[0]).sum()) :]
    assert null.shape == (3, 9)
    assert np.allclose(G @ null.T, 0.0, atol=1e-12)


def test_equations_71_to_76_miss_stationary_points_at_phi_half_pi():
    p = np.array([[0.05, 0.01, 0.04], [-0.03, 0.04, 0.06], [-0.02, -0.05, 0.05]])  # centroid on Z
    assert np.allclose(p.mean(axis=0)[:2], 0.0)
    h = 1e-6
    th = np.linspace(0, math.pi, 721)
    Vh = np.array([model_V(p, g3(t, math.pi / 2)) for t in th])
    i = int(np.argmax(Vh))  # the worst horizontal direction: a stationary point of V on the sphere
    res = minimize(
        lambda x: -model_V(p, g3(x[0], math.pi / 2)),
        [th[i]],
        method="Nelder-Mead",
        options={"xatol": 1e-10, "fatol": 1e-14},
    )
    t_s = float(res.x[0])
    d_th = (model_V(p, g3(t_s + h, math.pi / 2)) - model_V(p, g3(t_s - h, math.pi / 2))) / (2 * h)
    d_ph = (model_V(p, g3(t_s, math.pi / 2 + h)) - model_V(p, g3(t_s, math.pi / 2 - h))) / (2 * h)
    assert abs(d_th) < 1e-6 * W**2 and abs(d_ph) < 1e-6 * W**2
    assert model_V(p, g3(t_s, math.pi / 2)) > W**2 / 3 * 1.5  # a stationary point that is not the minimum


def test_errata_records_flag_exactly_the_wrong_equations(errata):
    wrong = {
        "(2)",
        "(2)→(11)",
        "(10)",
        "(15)–(18)",
        "(35)",
        "(39)",
        "(47)",
        "(52)",
        "(53)",
        "(54)",
        "(52)→(55)",
        "(71)–(76)",
    }
    right = {"(11)", "(21), (24)", "(25), (26)", "(55)", "(62)–(69)", "(70)"}
    assert set(errata) == wrong | right
    for eq in wrong:
        e = errata[eq]
        assert e.is_erratum, eq
        assert e.corrected_matches, eq
        same_shape = e.printed_value.shape == e.model_value.shape
        assert not same_shape or not np.allclose(e.printed_value, e.model_value), eq
        assert np.allclose(e.corrected_value, e.model_value, rtol=1e-6, atol=1e-9 * W**2), eq
    for eq in right:
        assert errata[eq].printed_matches, eq


def test_errata_model_numbers_are_the_models(errata):
    # spot-check the records' model numbers against this file's independent model
    e = errata["(47)"]
    from handplan.core.paper import SAMPLE_ANGLES_3D

    expected = [model_V(EQUILATERAL, g3(th, ph)) for th, ph in SAMPLE_ANGLES_3D]
    assert np.allclose(e.model_value, expected, rtol=1e-9)
    e = errata["(52)"]
    assert np.allclose(
        e.model_value, [model_V(ISOSCELES, g3(th, ph)) for th, ph in SAMPLE_ANGLES_3D], rtol=1e-9
    )
    e = errata["(2)→(11)"]
    assert math.isclose(e.model_value[0], math.atan(RECT_R2 / RECT_R1), abs_tol=1e-6)


def test_format_paper_table_lists_cases_and_errata():
    text = format_paper_table()
    for c in case_definitions():
        assert f"[{c.key}]" in text
    for eq in ("(2)", "(35)", "(47)", "(52)", "(53)", "(54)"):
        assert f"ERRATUM {eq}" in text
    assert "DISAGREE" not in text and "DOES NOT match" not in text
