"""Physics of handplan.core.quality: the Ferrari–Canny ε on closed-form cases and the weight margin."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from handplan.core.friction import solve_contact_forces
from handplan.core.quality import epsilon_quality, force_closure, primitive_wrenches, weight_margin
from handplan.core.statics import Grasp
from handplan.errors import GraspError


@pytest.mark.parametrize("mu", [0.1, 0.5, 1.0, 3.0])
def test_epsilon_2d_antipodal_closed_form(mu: float) -> None:
    """Two antipodal contacts at (±a, 0), normals (±1, 0), L = a.

    Primitive wrenches (f_x, f_y, τ/L): contact at (a, 0) pushes (−1, ±μ) with τ = a·(±μ), so
    A = (−1, μ, μ), B = (−1, −μ, −μ); contact at (−a, 0) pushes (1, ±μ) with τ = −a·(±μ), so
    C = (1, μ, −μ), D = (1, −μ, μ). The hull is a tetrahedron with congruent faces (a disphenoid). Face ABC
    has normal (B − A) × (C − A) = (4μ², −4μ, 4μ), so its distance from the origin is
    |n·A|/‖n‖ = 4μ² / (4μ √(μ² + 2)) = μ/√(μ² + 2) = ε.
    """
    a = 0.04
    grasp = Grasp([[a, 0], [-a, 0]], [[1, 0], [-1, 0]])
    q = epsilon_quality(grasp, mu)
    assert q.force_closure
    assert q.length_scale_m == pytest.approx(a)
    assert q.epsilon == pytest.approx(mu / np.sqrt(mu**2 + 2), rel=1e-9)


def test_epsilon_2d_frictionless_pinwheel_closed_form() -> None:
    """Four frictionless contacts on a square of half-side a, offset s along the faces.

    Contacts (a, s), (s, a), (−a, −s), (−s, −a) with normals ±x, ±y push (−1, 0), (0, −1), (1, 0), (0, 1) with
    moments s, −s, s, −s, i.e. wrenches (∓1, 0, σ) and (0, ∓1, −σ), σ = s/L, L = √(a² + s²). Face through
    (−1, 0, σ), (1, 0, σ), (0, −1, −σ) has normal (2, 0, 0) × (1, −1, −2σ) = (0, 4σ, −2) and distance
    2σ/√(16σ² + 4) = σ/√(1 + 4σ²); all four faces are congruent, so ε = σ/√(1 + 4σ²).
    """
    a, s = 0.03, 0.01
    grasp = Grasp([[a, s], [s, a], [-a, -s], [-s, -a]], [[1, 0], [0, 1], [-1, 0], [0, -1]])
    q = epsilon_quality(grasp, 0.0)
    sigma = s / np.hypot(a, s)
    assert q.force_closure and q.k == 1
    assert q.epsilon == pytest.approx(sigma / np.sqrt(1 + 4 * sigma**2), rel=1e-9)


def test_epsilon_zero_without_closure() -> None:
    """Three frictionless contacts 120° apart with radial normals: no moment about the centre, ε = 0.

    Every primitive wrench (−n_i, p_i × (−n_i)) has zero moment since p_i ∥ n_i, so the hull lies in the
    plane τ = 0 and contains no ball. In 3D two contacts can never resist a moment about their line.
    """
    ang = np.array([0, 2 * np.pi / 3, 4 * np.pi / 3])
    n = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    q = epsilon_quality(Grasp(0.05 * n, n), 0.0)
    assert not q.force_closure and q.epsilon == 0.0
    q3 = epsilon_quality(Grasp([[0.04, 0, 0], [-0.04, 0, 0]], [[1, 0, 0], [-1, 0, 0]]), 1.0)
    assert not q3.force_closure and q3.epsilon == 0.0


def test_epsilon_3d_is_the_least_support_value() -> None:
    """ε is the distance from the origin to the hull boundary: min over unit u of max_j u·w_j, and the
    pyramid with 2k edges contains the one with k, so ε(2k) ≥ ε(k); scaling the object leaves ε unchanged."""
    ang = np.array([0, 2 * np.pi / 3, 4 * np.pi / 3])
    nrm = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    grasp = Grasp(0.05 * nrm + [0, 0, 0.01], nrm)
    q = epsilon_quality(grasp, 0.6, k=8)
    assert q.force_closure
    w = primitive_wrenches(grasp, 0.6, 8, q.length_scale_m)
    u = np.random.default_rng(0).normal(size=(20000, 6))
    u /= np.linalg.norm(u, axis=1)[:, None]
    support = (u @ w.T).max(axis=1)
    assert q.epsilon <= support.min() + 1e-12
    assert epsilon_quality(grasp, 0.6, k=16).epsilon >= q.epsilon - 1e-12
    scaled = Grasp(grasp.contacts * 3.0, nrm)
    assert epsilon_quality(scaled, 0.6, k=8).epsilon == pytest.approx(q.epsilon, rel=1e-9)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 5), mu=st.floats(0.0, 1.5), k=st.integers(3, 8))
def test_force_closure_agrees_with_the_hull(seed: int, n: int, mu: float, k: int) -> None:
    """The hull-free test (non-negative least squares) and ε's convex hull decide force closure alike.

    Random contacts about a sphere with normals tilted up to ~60° from radial: in and out of closure. Where
    they are in closure, a random wrench direction u has a primitive wrench on its positive side (the
    hull contains a ball about the origin); out of it, qhull's ε is 0.
    """
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    nrm = d + rng.normal(scale=0.5, size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    try:
        grasp = Grasp(0.04 * d + rng.normal(scale=0.01, size=(n, 3)), nrm, mass=0.2)
        q = epsilon_quality(grasp, mu, k=k)
    except GraspError:  # a normal pointing into the object from its contact: no grasp to test
        return
    closed = force_closure(grasp, mu, k)
    if 0.0 < q.epsilon < 1e-7:  # at the boundary the two tolerances may differ
        return
    assert closed == q.force_closure
    if closed:
        w = primitive_wrenches(grasp, mu, k, q.length_scale_m)
        u = rng.normal(size=(50, 6))
        assert ((u @ w.T).max(axis=1) > 0.0).all()


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(3, 5),
    box=st.booleans(),
    mu=st.sampled_from([0.3, 0.64, 1.0]),
)
def test_epsilon_is_the_merged_hulls_least_facet_distance(seed: int, n: int, box: bool, mu: float) -> None:
    """ε from the fast hull (no pre-merging, falling back to qhull's default) equals the least facet distance
    of qhull's default hull (exact merging) and is no larger than the support function in any direction
    (nor than 0 where some direction's support is negative: the origin is outside).

    Box-face grasps (axis normals, contacts on a coarse grid) are the degenerate inputs where the fast hull
    gives up; random ones where it answers.
    """
    from scipy.spatial import ConvexHull, QhullError

    rng = np.random.default_rng(seed)
    if box:
        axis, sign = rng.integers(0, 3, n), rng.choice([-1.0, 1.0], n)
        nrm = np.zeros((n, 3))
        nrm[np.arange(n), axis] = sign
        p = 0.03 * nrm + (1 - np.abs(nrm)) * np.round(rng.uniform(-0.03, 0.03, (n, 3)), 2)
    else:
        nrm = rng.normal(size=(n, 3))
        nrm /= np.linalg.norm(nrm, axis=1)[:, None]
        p = 0.03 * nrm
    try:
        grasp = Grasp(p, nrm, mass=0.2)
    except GraspError:
        return
    w = np.unique(primitive_wrenches(grasp, mu, 8), axis=0)
    try:
        reference = max(0.0, float(-ConvexHull(w).equations[:, -1].max()))
    except QhullError:  # flat: no ball inside
        reference = 0.0
    q = epsilon_quality(grasp, mu, k=8)
    assert q.epsilon == pytest.approx(reference if reference > 1e-9 else 0.0, abs=1e-12)
    u = rng.normal(size=(200, 6))
    u /= np.linalg.norm(u, axis=1)[:, None]
    assert q.epsilon <= max((u @ w.T).max(axis=1).min(), 0.0) + 1e-12


def test_force_closure_false_where_no_moment_about_the_line_is_resisted() -> None:
    """Two point contacts in 3D never resist a moment about their line; frictionless radial normals none."""
    assert not force_closure(Grasp([[0.04, 0, 0], [-0.04, 0, 0]], [[1, 0, 0], [-1, 0, 0]]), 1.0)
    ang = np.array([0, 2 * np.pi / 3, 4 * np.pi / 3])
    n = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    assert not force_closure(Grasp(0.05 * n, n), 0.0)
    assert force_closure(Grasp(0.05 * n + [0, 0, 0.01], n), 0.6)


def test_weight_margin_pinch_closed_form_and_bisection() -> None:
    """Pinch with caps f_max: each finger needs f_n = m g/(2μ), so m_max = 2 μ f_max / g.

    Forces scale with the mass, so the friction solve with the cap is feasible just below m_max and not
    just above (checked independently with the dual-Newton solver)."""
    a, mu, cap = 0.04, 0.5, 8.0
    grasp = Grasp([[a, 0, 0], [-a, 0, 0]], [[1, 0, 0], [-1, 0, 0]], mass=0.3)
    wm = weight_margin(grasp, [0, 0, -1], mu, cap)
    m_max = 2 * mu * cap / grasp.gravity
    assert wm.feasible and wm.max_mass_kg == pytest.approx(m_max, rel=1e-7)
    assert wm.ratio == pytest.approx(m_max / 0.3, rel=1e-7)
    assert wm.limiting_contacts == (0, 1)
    for m, ok in ((m_max * 0.999, True), (m_max * 1.001, False)):
        assert solve_contact_forces(grasp.with_mass(m), [0, 0, -1], mu, cap).feasible is ok


def test_weight_margin_random_grasp_by_bisection() -> None:
    rng = np.random.default_rng(3)
    dirs = rng.normal(size=(4, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    grasp = Grasp(0.05 * dirs + [0.005, -0.004, 0.003], dirs, mass=0.5)
    caps = np.array([5.0, 6.0, 7.0, 8.0])
    bisected = 0
    for g in rng.normal(size=(10, 3)):
        if not solve_contact_forces(grasp, g, 0.7).feasible:
            assert not weight_margin(grasp, g, 0.7, caps).feasible
            continue
        wm = weight_margin(grasp, g, 0.7, caps)
        assert wm.feasible
        assert solve_contact_forces(grasp.with_mass(wm.max_mass_kg * 0.999), g, 0.7, caps).feasible
        assert not solve_contact_forces(grasp.with_mass(wm.max_mass_kg * 1.001), g, 0.7, caps).feasible
        bisected += 1
    assert bisected >= 5  # all 10 attitudes hold this grasp: an all-infeasible run would check no margin


def test_quality_bad_input() -> None:
    grasp = Grasp([[0.04, 0, 0], [-0.04, 0, 0]], [[1, 0, 0], [-1, 0, 0]])
    with pytest.raises(GraspError, match="mu"):
        epsilon_quality(grasp, -1.0)
    with pytest.raises(GraspError, match="k must be"):
        epsilon_quality(grasp, 0.5, k=2)
    with pytest.raises(GraspError, match="k must be"):
        force_closure(grasp, 0.5, k=2)
    with pytest.raises(GraspError, match="length_scale_m"):
        epsilon_quality(grasp, 0.5, length_scale_m=0.0)
    with pytest.raises(GraspError, match="max_normal_force"):
        weight_margin(grasp, [0, 0, -1], 0.5, -3.0)
