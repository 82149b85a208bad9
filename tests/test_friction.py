"""Physics of handplan.core.friction: Coulomb cones, the contact-force SOCP and the attitude search."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from handplan.core.attitude import optimal_attitude
from handplan.core.friction import FEASIBLE_TOL, optimal_attitude_friction, solve_contact_forces
from handplan.core.statics import Grasp, equilibrium_residual, min_norm_forces
from handplan.errors import GraspError

MU_CONE_TOL = 1e-9  # relative slack allowed on cone constraints


def random_grasp(seed: int, n: int, dim: int = 3) -> Grasp:
    """Contacts on a sphere of radius 5 cm whose centre is offset from the COM; normals radial (outward)."""
    rng = np.random.default_rng(seed)
    centre = rng.uniform(-1, 1, size=dim) * 0.025
    dirs = rng.normal(size=(n, dim))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    return Grasp(centre + 0.05 * dirs, dirs, mass=float(rng.uniform(0.1, 2.0)))


def assert_physical(grasp: Grasp, g, sol, caps=None) -> None:
    """Equilibrium holds and every force is push-only, inside its cone and below its cap.

    The dual Newton solver's answers hold to 1e-8 m g (equilibrium) and 1e-9 (cones); an interior-point
    (Clarabel) answer is accepted by the package at FEASIBLE_TOL = 1e-7 m g, and is checked at that.
    """
    W = grasp.weight
    clarabel = "clarabel" in sol.solver
    tol_eq, tol_cone = (FEASIBLE_TOL, FEASIBLE_TOL) if clarabel else (1e-8, MU_CONE_TOL)
    assert np.linalg.norm(equilibrium_residual(grasp, g, sol.forces)) <= tol_eq * W
    fn = -np.einsum("ij,ij->i", sol.forces, grasp.normals)
    np.testing.assert_allclose(fn, sol.normal_forces, atol=1e-12 * W)
    assert (fn >= -tol_cone * W).all()
    ft = sol.forces + fn[:, None] * grasp.normals
    np.testing.assert_allclose(ft, sol.tangential_forces, atol=1e-12 * W)
    # a conic solver's accuracy is relative to the forces, which can be hundreds of weights near infeasibility
    scale = max(W, float(np.abs(sol.forces).max()))
    assert (np.linalg.norm(ft, axis=1) <= sol.mu * fn + tol_cone * scale).all()
    if caps is not None:
        assert (fn <= np.asarray(caps) + tol_cone * W).all()
    assert sol.cost == pytest.approx(float((sol.forces**2).sum()), rel=1e-12)


# ------------------------------------------------------------------------------------------ closed forms


@pytest.mark.parametrize("solver", ["auto", "clarabel"])
@pytest.mark.parametrize("mu", [0.2, 0.5, 1.3])
def test_antipodal_pinch_needs_mg_over_2mu(solver: str, mu: float) -> None:
    """Two fingers squeeze a box from ±x, gravity −z: friction carries the weight, each f_t = m g/2.

    The cost f_n² + f_t² per finger with f_t = m g/2 fixed is least at the smallest f_n with ‖f_t‖ ≤ μ f_n,
    i.e. f_n = m g/(2μ): both contacts on the edge of the cone (friction use 1).
    """
    a, m = 0.04, 0.7
    grasp = Grasp([[a, 0, 0], [-a, 0, 0]], [[1, 0, 0], [-1, 0, 0]], mass=m)
    sol = solve_contact_forces(grasp, [0, 0, -1], mu, solver=solver)
    assert sol.feasible
    W = grasp.weight
    np.testing.assert_allclose(sol.normal_forces, W / (2 * mu), rtol=1e-7)
    np.testing.assert_allclose(sol.friction_use, 1.0, rtol=1e-6)
    np.testing.assert_allclose(sol.forces[:, 2], W / 2, rtol=1e-7)
    assert sol.cost == pytest.approx(2 * ((W / (2 * mu)) ** 2 + (W / 2) ** 2), rel=1e-7)
    assert_physical(grasp, [0, 0, -1], sol)


def test_contacts_only_on_top_face_cannot_hold() -> None:
    """Fingers on the top face (normals +z) can only push down; gravity also points down: infeasible."""
    p = [[0.02, 0, 0.05], [-0.01, 0.02, 0.05], [-0.01, -0.02, 0.05]]
    grasp = Grasp(p, [[0, 0, 1]] * 3)
    for solver in ("auto", "clarabel"):
        sol = solve_contact_forces(grasp, [0, 0, -1], 0.8, solver=solver)
        assert not sol.feasible
        assert "friction cones" in sol.reason
        assert math.isinf(sol.cost) and np.isnan(sol.forces).all()
        assert sol.to_dict()["forces_O_N"] is None


def test_flipping_gravity_makes_top_face_contacts_a_table() -> None:
    """The same contacts hold the object when gravity points +z (they support it from below)."""
    p = [[0.02, 0, 0.05], [-0.01, 0.02, 0.05], [-0.01, -0.02, 0.05]]
    grasp = Grasp(p, [[0, 0, 1]] * 3, mass=0.5)
    sol = solve_contact_forces(grasp, [0, 0, 1], 0.0)
    assert sol.feasible
    assert sol.normal_forces.sum() == pytest.approx(grasp.weight, rel=1e-9)
    assert_physical(grasp, [0, 0, 1], sol)


def test_normal_force_cap_turns_pinch_infeasible_at_the_closed_form_limit() -> None:
    a, m, mu = 0.04, 0.5, 0.5
    grasp = Grasp([[a, 0, 0], [-a, 0, 0]], [[1, 0, 0], [-1, 0, 0]], mass=m)
    need = grasp.weight / (2 * mu)
    ok = solve_contact_forces(grasp, [0, 0, -1], mu, max_normal_force=need * 1.01)
    assert ok.feasible
    assert_physical(grasp, [0, 0, -1], ok, caps=[need * 1.01] * 2)
    for solver in ("auto", "clarabel"):
        bad = solve_contact_forces(
            grasp, [0, 0, -1], mu, max_normal_force=[need * 0.99, need * 5], solver=solver
        )
        assert not bad.feasible and "caps" in bad.reason


def test_two_contacts_3d_rank_deficient() -> None:
    """Two contacts: balanced only when gravity has no moment about the contact line."""
    grasp = Grasp([[0.03, 0.0, 0.01], [-0.03, 0.0, 0.01]], [[1, 0, 0], [-1, 0, 0]], mass=0.4)
    bad = solve_contact_forces(grasp, [0, 1, -1], 1.0)  # moment about the x-axis contact line
    assert not bad.feasible and "moment about the contact line" in bad.reason
    good = solve_contact_forces(grasp, [0.3, 0.0, -1.0], 1.0)  # in the plane y = 0 through COM and contacts
    assert good.feasible
    assert_physical(grasp, [0.3, 0.0, -1.0], good)
    ref = solve_contact_forces(grasp, [0.3, 0.0, -1.0], 1.0, solver="clarabel")
    np.testing.assert_allclose(good.forces, ref.forces, atol=2e-5 * grasp.weight)


def test_2d_grasp_matches_clarabel() -> None:
    grasp = Grasp([[0.03, 0.01], [-0.03, 0.0], [0.0, -0.04]], [[1, 0], [-1, 0], [0, -1]], mass=0.3)
    for g in ([0, -1], [1, -0.2], [-0.3, 1]):
        a = solve_contact_forces(grasp, g, 0.4)
        b = solve_contact_forces(grasp, g, 0.4, solver="clarabel")
        assert a.feasible == b.feasible
        if a.feasible:
            assert_physical(grasp, g, a)
            np.testing.assert_allclose(a.forces, b.forces, atol=2e-5 * grasp.weight)


# ------------------------------------------------------------------------------------------ random grasps


AGREEMENT_FEASIBLE_DRAWS = 40  # feasible draws compared force by force against both references
MIN_FEASIBLE_SHARE = 0.1  # of the non-degenerate draws; measured 0.37–0.47 (40 of 86–109 draws)


def test_dual_newton_agrees_with_clarabel_and_cvxpy() -> None:
    """The purpose-built solver, Drake+Clarabel and an independent cvxpy formulation give one answer.

    Every draw checks that the three agree on feasibility. Only a feasible draw compares forces and costs,
    so hypothesis draws until AGREEMENT_FEASIBLE_DRAWS of them have been compared (``assume`` rejects the
    infeasible and the degenerate ones), and the tally afterwards requires that it got there, with at least
    MIN_FEASIBLE_SHARE of the draws feasible: a strategy that drew mostly infeasible grasps would otherwise
    pass having compared no forces at all.
    """
    tally = {"drawn": 0, "feasible": 0}

    @settings(
        max_examples=AGREEMENT_FEASIBLE_DRAWS,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )
    @given(
        seed=st.integers(0, 10_000),
        n=st.integers(2, 5),
        mu=st.floats(0.0, 1.5),
        gx=st.floats(-1, 1),
        gy=st.floats(-1, 1),
        gz=st.floats(-1, 1),
        capped=st.booleans(),
    )
    def agree(seed, n, mu, gx, gy, gz, capped) -> None:
        g = np.array([gx, gy, gz])
        if np.linalg.norm(g) < 1e-3:
            g = np.array([0.0, 0.0, -1.0])
        grasp = random_grasp(seed, n)
        if grasp.rank_deficient:  # put gravity in the balanced plane
            axis = np.cross(*grasp.contacts)
            g = g - (g @ axis) / (axis @ axis) * axis
            assume(np.linalg.norm(g) >= 1e-3)  # gravity normal to that plane: no direction left to test
        tally["drawn"] += 1
        caps = 2.0 * grasp.weight if capped else None
        ours = solve_contact_forces(grasp, g, mu, caps)
        ref = solve_contact_forces(grasp, g, mu, caps, solver="clarabel")
        cvx = _cvxpy_solve(grasp, g, mu, caps)
        W = grasp.weight
        if not ours.feasible == ref.feasible == (cvx is not None):
            # Only at the edge of feasibility (e.g. μ ≈ 1e-7 on a grasp that needs friction), where holding
            # would take ~1e5+ weights: interior-point answers there are not solutions (their residual shows
            # it) and our certificate excludes forces below 1e6 weights.
            assert not ours.feasible, "dual Newton found forces the references call infeasible"
            for f in [ref.forces if ref.feasible else None, cvx]:
                if f is not None:
                    residual = float(np.linalg.norm(equilibrium_residual(grasp, g, f)))
                    assert np.abs(f).max() >= 1e4 * W or residual >= 1e-6 * W
        assume(ours.feasible)  # the infeasible draw was checked above; it does not count as compared
        tally["feasible"] += 1
        assert_physical(grasp, g, ours, None if caps is None else [caps] * n)
        # ours can only be cheaper than an interior-point answer (strong convexity: force error ~ √cost error),
        # up to the conditioning of the draw: near the edge of feasibility (μ ~ 1e-3 needing forces of
        # thousands of weights) the references' own equilibrium errors buy them a relative ~1e-8 per weight
        conditioning = max(1.0, float(np.abs(ours.forces).max()) / W)
        assert ours.cost <= ref.cost * (1 + 1e-8 * conditioning) + 1e-12 * W**2
        assert ours.cost <= float((cvx**2).sum()) * (1 + 1e-7 * conditioning) + 1e-12 * W**2
        np.testing.assert_allclose(ours.forces, ref.forces, atol=1e-4 * W)
        np.testing.assert_allclose(ours.forces, cvx, atol=3e-4 * W)
        # friction cost ≥ frictionless (min-norm) cost at the same attitude
        assert ours.cost >= float((min_norm_forces(grasp, g) ** 2).sum()) * (1 - 1e-9)

    agree()
    assert tally["feasible"] >= AGREEMENT_FEASIBLE_DRAWS, f"only {tally['feasible']} feasible draws compared"
    assert tally["feasible"] >= MIN_FEASIBLE_SHARE * tally["drawn"], f"mostly infeasible draws: {tally}"


def _cvxpy_solve(grasp: Grasp, g, mu: float, cap, least=None):
    """An independent formulation: object-frame forces, cones built from the normals, cvxpy + Clarabel.

    ``least`` (n,) [N]: least normal forces, f_n ≥ f_min and ‖f_t‖ ≤ μ (f_n − f_min).
    """
    import cvxpy as cp

    n, d = grasp.n, grasp.dim
    W = grasp.weight
    gu = np.asarray(g, float) / np.linalg.norm(g)
    f = cp.Variable((n, d))
    cons = [cp.sum(f, axis=0) == -gu]  # units of the weight
    L = float(np.linalg.norm(grasp.contacts, axis=1).max())
    cons.append(
        sum(
            cp.hstack(
                [
                    p[1] * f[i, 2] - p[2] * f[i, 1],
                    p[2] * f[i, 0] - p[0] * f[i, 2],
                    p[0] * f[i, 1] - p[1] * f[i, 0],
                ]
            )
            for i, p in enumerate(grasp.contacts / L)
        )
        == 0
    )
    for i in range(n):
        nv = grasp.normals[i]
        fn = -nv @ f[i]
        lo = 0.0 if least is None else float(least[i]) / W
        cons += [fn >= lo, cp.norm(f[i] + fn * nv) <= mu * (fn - lo)]
        if cap is not None:
            cons.append(fn <= cap / W)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(f)), cons)
    prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10)
    if prob.status not in ("optimal", "optimal_inaccurate"):
        return None
    return f.value * W


def test_cost_gradient_is_the_dual_multiplier() -> None:
    """∂V/∂ĝ from the dual equals a central finite difference of the optimal cost."""
    from handplan.core.friction._evaluator import Evaluator
    from handplan.core.friction.cones import ConeProblem
    from handplan.core.friction.solve import dual_newton

    grasp = random_grasp(3, 4)
    mu = 0.6
    prob = ConeProblem.build(grasp, mu, None)
    ev = Evaluator(prob, "auto")
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(20):
        g = rng.normal(size=3)
        g /= np.linalg.norm(g)
        ev.lam = None
        cost, lam = ev.cost(g)
        if lam is None:
            continue
        assert cost == pytest.approx(solve_contact_forces(grasp, g, mu, solver="clarabel").cost, rel=1e-6)
        grad = ev.gradient(g, lam)
        h = 1e-6
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            # V as a function of the unnormalized rhs −m g [ĝ; 0], differenced directly
            cost_p = float((dual_newton(prob, prob.rhs(g + e)[0]).x ** 2).sum()) * grasp.weight**2
            cost_m = float((dual_newton(prob, prob.rhs(g - e)[0]).x ** 2).sum()) * grasp.weight**2
            fd = (cost_p - cost_m) / (2 * h)
            assert grad[k] == pytest.approx(fd, rel=1e-4, abs=1e-6 * grasp.weight**2)
        checked += 1
    assert checked >= 5


# ------------------------------------------------------------------------------------------ attitude


def _rim_grasp() -> Grasp:
    """Three fingertips under the rim of a mushroom-shaped object, 2 cm above its COM.

    The outward normals (0.6 r̂ − 0.8 ẑ) face down and out; n·p = 0.03 − 0.016 > 0 m (outward). The theorem's
    attitude hangs the object from the contacts (gravity −z): each finger pushes straight up with m g/3,
    normal part 0.8·m g/3 and tangential 0.6·m g/3, inside the cone for μ ≥ 0.75.
    """
    ang = np.array([0.0, 2 * np.pi / 3, 4 * np.pi / 3])
    r_hat = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    p = 0.05 * r_hat + [0, 0, 0.02]
    nrm = 0.6 * r_hat - [0, 0, 0.8]
    return Grasp(p, nrm, mass=0.4)


@pytest.mark.parametrize("mu", [0.8, 2.0])
def test_theorem_attitude_is_kept_when_its_forces_fit_the_cones(mu: float) -> None:
    grasp = _rim_grasp()
    frictionless = optimal_attitude(grasp)
    np.testing.assert_allclose(frictionless.gravity_dir_O, [0, 0, -1], atol=1e-12)
    res = optimal_attitude(grasp, mu=mu)  # core.attitude dispatches to friction
    assert res.friction.feasible
    assert res.angle_from_theorem_rad <= 1e-12
    assert res.cost == pytest.approx(frictionless.cost, rel=1e-9)
    assert res.min_cost == pytest.approx(grasp.min_cost)
    np.testing.assert_allclose(res.friction.friction_use, 0.75 / mu, rtol=1e-9)
    # the search without the shortcut finds the same attitude
    searched = optimal_attitude_friction(grasp, mu, check_theorem=False)
    assert searched.angle_from_theorem_rad <= 1e-3
    assert searched.cost == pytest.approx(grasp.min_cost, rel=1e-6)


def test_theorem_attitude_moves_when_friction_is_too_small() -> None:
    """Below μ = 0.75 the equal shares slip: hanging needs extra squeeze, so the bound is not attained."""
    grasp = _rim_grasp()
    res = optimal_attitude_friction(grasp, 0.5)
    hanging = solve_contact_forces(grasp, [0, 0, -1], 0.5)
    assert hanging.cost > grasp.min_cost * (1 + 1e-6)  # squeezing adds internal force
    assert res.friction.feasible
    assert res.cost <= hanging.cost * (1 + 1e-12)  # the theorem's ĝ* is −z only to rounding (≈1e-16)
    assert res.cost > grasp.min_cost * (1 + 1e-6)
    rng = np.random.default_rng(4)
    for g in rng.normal(size=(100, 3)):
        assert res.cost <= solve_contact_forces(grasp, g, 0.5).cost * (1 + 1e-7)


def test_resting_on_fingertips_is_the_theorems_antipode() -> None:
    """Fingertips on the top face with upward normals, object upside down on them: −ĝ* is optimal."""
    p = np.array([[0.03, 0.0, 0.05], [-0.015, 0.026, 0.05], [-0.015, -0.026, 0.05]])
    grasp = Grasp(p, [[0, 0, 1]] * 3, mass=0.4)
    res = optimal_attitude_friction(grasp, 0.3)
    np.testing.assert_allclose(res.gravity_dir_O, -np.array(res.theorem_gravity_dir_O), atol=1e-12)
    assert res.cost == pytest.approx(grasp.min_cost, rel=1e-9)


@pytest.mark.parametrize("mu", [1.0, 0.4])
def test_friction_optimum_beats_sampled_attitudes(mu: float) -> None:
    p = np.array([[0.04, 0.0, 0.03], [-0.04, 0.02, 0.03], [-0.04, -0.02, 0.03]])
    grasp = Grasp(p, [[1, 0, 0], [-1, 0, 0], [-1, 0, 0]], mass=0.3)
    res = optimal_attitude_friction(grasp, mu)
    assert res.friction.feasible and res.mu == mu
    assert res.cost >= grasp.min_cost
    assert_physical(grasp, res.gravity_dir_O, res.friction)
    rng = np.random.default_rng(2)
    for g in rng.normal(size=(300, 3)):
        s = solve_contact_forces(grasp, g, mu)
        assert res.cost <= s.cost * (1 + 1e-7)
    # the attitude's rotation puts gravity straight down
    np.testing.assert_allclose(res.R_WO @ res.gravity_dir_O, [0, 0, -1], atol=1e-12)
    assert res.to_dict()["friction"]["feasible"] is True


@pytest.mark.parametrize("seed", [0, 3, 7, 12, 21, 33])
def test_attitude_search_beats_a_dense_grid_of_attitudes(seed: int) -> None:
    """No direction of a 1500-point Fibonacci grid (7× the search's grid) holds the object more cheaply."""
    n = 3 + seed % 2
    mu = [0.3, 0.5, 0.8][seed % 3]
    grasp = random_grasp(seed, n)
    res = optimal_attitude_friction(grasp, mu, check_theorem=False)
    assert res.friction.feasible
    assert_physical(grasp, res.gravity_dir_O, res.friction)
    ref = solve_contact_forces(grasp, res.gravity_dir_O, mu, solver="clarabel")
    assert res.cost == pytest.approx(ref.cost, rel=1e-6)
    best = min(solve_contact_forces(grasp, g, mu).cost for g in _fibonacci(1500))
    assert np.isfinite(best)
    assert res.cost <= best * (1 + 1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_thumb_against_two_fingers_rests_the_object_on_the_two(seed: int) -> None:
    """A thumb on one face, two fingers on the opposite one (the demo's grasp), μ = 0.8.

    The frictionless optimum ±ĝ* would need the pair to pull, so friction moves it. The object then rests
    on the two fingers with the thumb idle: gravity points from the COM through their midpoint, each
    carries m g/2 straight up, and V = (m g)²/2 — the two-contact theorem for the pair (a point where V has
    a crease: the thumb's force just reaches zero there).
    """
    rng = np.random.default_rng(seed)
    dy, dz = rng.uniform(-0.005, 0.005, size=(2, 3))
    p = np.array([[0.03, dy[0], dz[0]], [-0.03, 0.015 + dy[1], dz[1]], [-0.03, -0.015 + dy[2], dz[2]]])
    grasp = Grasp(p, [[1, 0, 0], [-1, 0, 0], [-1, 0, 0]], mass=0.2)
    res = optimal_attitude_friction(grasp, 0.8)
    assert_physical(grasp, res.gravity_dir_O, res.friction)
    W = grasp.weight
    assert res.cost == pytest.approx(W**2 / 2, rel=1e-9)
    assert res.friction.normal_forces[0] <= 1e-7 * W
    mid = p[1:].mean(axis=0)
    assert np.arccos(min(1.0, float(res.gravity_dir_O @ mid) / np.linalg.norm(mid))) <= 1e-6
    np.testing.assert_allclose(
        res.friction.forces[1:], np.tile(-W / 2 * res.gravity_dir_O, (2, 1)), atol=1e-6 * W
    )


@pytest.mark.parametrize("seed", [1, 4, 9, 16])
def test_capped_search_agrees_with_the_uncapped_ascent_when_caps_are_loose(seed: int) -> None:
    """Caps of 10⁴ weights never bind, so the optimum is the uncapped one (caps only remove force systems).
    With caps that bind (grid + descent + gradient sampling along creases) the capped optimum costs no
    less and still beats sampled attitudes."""
    n, mu = 3 + seed % 2, [0.4, 0.8][seed % 2]
    grasp = random_grasp(seed, n)
    free = optimal_attitude_friction(grasp, mu, check_theorem=False)
    loose = optimal_attitude_friction(grasp, mu, max_normal_force=1e4 * grasp.weight, check_theorem=False)
    assert free.friction.feasible and loose.friction.feasible
    assert free.cost <= loose.cost * (1 + 1e-9)  # the ascent is never the worse of the two
    assert loose.cost == pytest.approx(free.cost, rel=1e-5)
    # cap the hardest-pushing finger just below its push at the free optimum: the shortcut cannot apply
    fn = free.friction.normal_forces
    cap = np.full(n, 1e4 * grasp.weight)
    cap[int(np.argmax(fn))] = 0.97 * float(fn.max())
    assert not solve_contact_forces(grasp, free.gravity_dir_O, mu, max_normal_force=cap).cost <= free.cost
    tight = optimal_attitude_friction(grasp, mu, max_normal_force=cap)
    assert tight.friction.feasible
    assert_physical(grasp, tight.gravity_dir_O, tight.friction, caps=cap)
    assert tight.cost > free.cost * (1 + 1e-9)  # the binding cap costs something
    rng = np.random.default_rng(seed)
    for g in rng.normal(size=(200, 3)):
        s = solve_contact_forces(grasp, g, mu, max_normal_force=cap)
        assert tight.cost <= s.cost * (1 + 1e-7)


@pytest.mark.timeout(60)
def test_capped_search_next_to_infeasible_attitudes_ends_at_the_best() -> None:
    """A cap at 97 % of one finger's push at the free optimum: the capped optimum lies next to attitudes
    that cannot be held, where a finite-difference gradient is inf or NaN (this once looped forever).
    The search ends, and no direction of a 1500-point grid is cheaper."""
    grasp = random_grasp(7009, 3)
    mu = 0.5
    free = optimal_attitude_friction(grasp, mu, check_theorem=False)
    fn = free.friction.normal_forces
    cap = np.full(3, 1e4 * grasp.weight)
    cap[int(np.argmax(fn))] = 0.97 * float(fn.max())
    res = optimal_attitude_friction(grasp, mu, max_normal_force=cap)
    assert res.friction.feasible
    assert_physical(grasp, res.gravity_dir_O, res.friction, caps=cap)
    assert res.cost > free.cost
    best = min(solve_contact_forces(grasp, g, mu, max_normal_force=cap).cost for g in _fibonacci(1500))
    assert res.cost <= best * (1 + 1e-7)


@pytest.mark.parametrize(("seed", "n"), [(1010, 4), (1270, 3), (1330, 3)])
def test_a_sliver_of_feasible_attitudes_is_found(seed: int, n: int) -> None:
    """With μ = 0.2 these grasps hold the object only within a few degrees of attitude: none of 200
    spread directions can hold it, yet the search finds the best attitude of the sliver."""
    mu = 0.2
    grasp = random_grasp(seed, n)
    assert not any(solve_contact_forces(grasp, g, mu).feasible for g in _fibonacci(200))
    res = optimal_attitude_friction(grasp, mu)
    assert res.friction.feasible
    assert_physical(grasp, res.gravity_dir_O, res.friction)
    costs = [solve_contact_forces(grasp, g, mu).cost for g in _fibonacci(5000)]
    assert np.isfinite(costs).sum() >= 1  # the sliver is real
    assert res.cost <= min(costs) * (1 + 1e-9)


def test_optimum_on_the_edge_of_the_feasible_attitudes() -> None:
    """2D, two contacts, μ = 0.1: only a 57° arc of attitudes can be held, and V is least at its end.

    There the cones allow a single force solution (the dual of the force problem is unbounded, so a solve
    at exactly that direction does not converge); the result carries the ascent's forces, which hold it.
    """
    grasp = random_grasp(5384, 2, dim=2)
    mu = 0.1
    res = optimal_attitude_friction(grasp, mu)
    assert res.friction.feasible
    assert_physical(grasp, res.gravity_dir_O, res.friction)
    th = np.linspace(0, 2 * np.pi, 3600, endpoint=False)
    costs = np.array([solve_contact_forces(grasp, [np.cos(t), np.sin(t)], mu).cost for t in th])
    assert 500 <= np.isfinite(costs).sum() <= 700  # the arc: ~57° of 360°
    assert res.cost <= costs.min() * (1 + 1e-9)
    a = math.atan2(res.gravity_dir_O[1], res.gravity_dir_O[0])
    side = [solve_contact_forces(grasp, [math.cos(a + s), math.sin(a + s)], mu) for s in (-1e-3, 1e-3)]
    assert sum(s.feasible for s in side) == 1  # at the edge: one side cannot be held
    assert all(s.cost > res.cost for s in side if s.feasible)


def _fibonacci(k: int) -> np.ndarray:
    i = np.arange(k) + 0.5
    z = 1.0 - 2.0 * i / k
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    rho = np.sqrt(1.0 - z * z)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=1)


@pytest.mark.parametrize("mu", [0.5, 0.8, 1.5])
def test_gripper_pads_above_the_com_hang_the_object(mu: float) -> None:
    """Two pads pinching 2 cm above the COM (the Panda's job). Hanging below them (ĝ = −z, the theorem's
    direction) each pad carries m g/2 by friction with normal force m g/(2μ): V = (m g)²/2 (1 + 1/μ²).
    Other attitudes can cost the same (with μ = 0.8 one ~129° away, to 1e-12); the search returns the one
    nearest the theorem's direction, and no attitude on the feasible circle is cheaper."""
    grasp = Grasp([[0.0, -0.02, 0.02], [0.0, 0.02, 0.02]], [[0, -1, 0], [0, 1, 0]], mass=0.3)
    W = grasp.weight
    res = optimal_attitude_friction(grasp, mu)
    assert_physical(grasp, res.gravity_dir_O, res.friction)
    assert res.cost == pytest.approx(W**2 / 2 * (1 + 1 / mu**2), rel=1e-9)
    for th in np.linspace(0, 2 * np.pi, 720, endpoint=False):
        assert res.cost <= solve_contact_forces(grasp, [0.0, np.sin(th), np.cos(th)], mu).cost * (1 + 1e-9)
    np.testing.assert_allclose(res.gravity_dir_O, [0, 0, -1], atol=1e-9)
    np.testing.assert_allclose(res.friction.normal_forces, W / (2 * mu), rtol=1e-9)


def test_two_contact_search_stays_on_the_feasible_circle() -> None:
    grasp = Grasp([[0.03, 0.0, 0.01], [-0.03, 0.0, 0.01]], [[1, 0, 0], [-1, 0, 0]], mass=0.4)
    res = optimal_attitude_friction(grasp, 0.7)
    assert res.friction.feasible
    assert abs(res.gravity_dir_O[1]) <= 1e-9  # in the plane y = 0 through the COM and both contacts
    for th in np.linspace(0, 2 * np.pi, 90, endpoint=False):
        s = solve_contact_forces(grasp, [np.cos(th), 0.0, np.sin(th)], 0.7)
        assert res.cost <= s.cost * (1 + 1e-7)


@pytest.mark.parametrize("seed", range(16))
def test_bounded_pinch_search_is_the_circles_least_cost(seed: int) -> None:
    """Two contacts in 3D with least normal forces (and caps on some seeds): the search's optimum lies on the
    circle of balanced directions, is physical, costs no more than any of 3,600 directions of that circle
    (to 1e-7) and no more than its neighbours 10⁻⁶ rad away (a local minimum, kinks included)."""
    from handplan.core.friction._directions import search_circle

    rng = np.random.default_rng(500 + seed)
    d = rng.normal(size=3)
    d /= np.linalg.norm(d)
    offset = rng.normal(scale=0.01, size=3)
    tilt = rng.normal(scale=0.2, size=(2, 3))
    nrm = np.array([d, -d]) + tilt
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    grasp = Grasp(np.array([0.03 * d, -0.03 * d]) + offset, nrm, mass=float(rng.uniform(0.1, 1.0)))
    W = grasp.weight
    mu = float(rng.uniform(0.4, 1.2))
    kw: dict = {"min_normal_force": rng.uniform(0.05, 0.5, 2) * W}
    if seed % 2:
        kw["max_normal_force"] = kw["min_normal_force"] + rng.uniform(1.0, 4.0, 2) * W
    res = optimal_attitude_friction(grasp, mu, **kw)
    e1, e2 = search_circle(grasp)
    costs = [
        solve_contact_forces(
            grasp,
            np.cos(t) * e1 + np.sin(t) * e2,
            mu,
            kw.get("max_normal_force"),
            min_normal_force=kw["min_normal_force"],
        ).cost
        for t in np.linspace(0.0, 2.0 * np.pi, 3600, endpoint=False)
    ]
    if not res.friction.feasible:
        assert not np.isfinite(costs).any()
        return
    g = np.asarray(res.gravity_dir_O)
    assert abs(g @ np.cross(e1, e2)) <= 1e-9
    assert_physical(grasp, g, res.friction, kw.get("max_normal_force"))
    assert res.cost <= min(costs) * (1 + 1e-7)
    t0 = math.atan2(g @ e2, g @ e1)
    for dt in (-1e-6, 1e-6):
        near = solve_contact_forces(
            grasp,
            np.cos(t0 + dt) * e1 + np.sin(t0 + dt) * e2,
            mu,
            kw.get("max_normal_force"),
            min_normal_force=kw["min_normal_force"],
        )
        assert res.cost <= near.cost * (1 + 1e-9)


def test_2d_attitude_search() -> None:
    grasp = Grasp([[0.03, 0.02], [-0.03, 0.02]], [[1, 0], [-1, 0]], mass=0.2)
    res = optimal_attitude_friction(grasp, 0.5)
    assert res.friction.feasible
    for th in np.linspace(0, 2 * np.pi, 360, endpoint=False):
        s = solve_contact_forces(grasp, [np.cos(th), np.sin(th)], 0.5)
        assert res.cost <= s.cost * (1 + 1e-7)


def test_no_feasible_attitude_is_a_result() -> None:
    """Frictionless pinch above the COM: pushes that balance the moments have zero net force."""
    grasp = Grasp([[0.03, 0.0, 0.01], [-0.03, 0.0, 0.01]], [[1, 0, 0], [-1, 0, 0]], mass=0.2)
    res = optimal_attitude_friction(grasp, 0.0)
    assert not res.friction.feasible
    assert "no attitude is feasible" in res.friction.reason
    assert "certified" in res.friction.reason
    assert math.isinf(res.cost)
    # certified, not sampled: no direction of the feasible circle (y = 0) holds it either
    for th in np.linspace(0, 2 * np.pi, 360, endpoint=False):
        assert not solve_contact_forces(grasp, [np.cos(th), 0.0, np.sin(th)], 0.0).feasible


# ------------------------------------------------------------------------------------------ bad input


def test_bad_input_raises_grasp_error() -> None:
    grasp = Grasp([[0.03, 0, 0], [-0.03, 0, 0]], [[1, 0, 0], [-1, 0, 0]])
    for mu in (-0.1, float("nan"), float("inf"), "x"):
        with pytest.raises(GraspError, match="mu must be"):
            solve_contact_forces(grasp, [0, 0, -1], mu)
    with pytest.raises(GraspError, match="normals"):
        solve_contact_forces(Grasp([[0.03, 0, 0], [-0.03, 0, 0]]), [0, 0, -1], 0.5)
    with pytest.raises(GraspError, match=r"normals\[1\].*points into the object"):
        solve_contact_forces(Grasp([[0.03, 0, 0], [-0.03, 0, 0]], [[1, 0, 0], [1, 0, 0]]), [0, 0, -1], 0.5)
    for cap in (0.0, -1.0, [1.0, float("nan")], [1.0, 2.0, 3.0]):
        with pytest.raises(GraspError, match="max_normal_force"):
            solve_contact_forces(grasp, [0, 0, -1], 0.5, max_normal_force=cap)
    with pytest.raises(GraspError, match="unknown solver"):
        solve_contact_forces(grasp, [0, 0, -1], 0.5, solver="mosek")
    with pytest.raises(GraspError):
        solve_contact_forces(grasp, [0, 0, 0], 0.5)
    with pytest.raises(GraspError, match="mu must be"):
        optimal_attitude(grasp, mu=-1)


# ------------------------------------------------------------------------------------------ frictionless


# The README's grasp of a 6 cm cube: thumb on the +x face, index and middle on the −x face, all at z = 0.
THUMB_VS_TWO = np.array([[0.03, 0.0, 0.0], [-0.03, 0.015, 0.0], [-0.03, -0.015, 0.0]])
X_NORMALS = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])


def test_frictionless_forces_are_normal_pushes_only() -> None:
    """μ = 0 at gravity +x (the theorem's direction): only the thumb, below the object, can hold it.

    Frictionless forces lie along ±x here. The moment about z of index and middle (y = ±0.015) cancels only
    if they push equally, a ≥ 0 each, and the thumb then pushes W + 2a: the least cost is a = 0, thumb W,
    cost W². (The theorem's equal shares W/3 each would need index and middle to pull.)
    """
    grasp = Grasp(THUMB_VS_TWO, X_NORMALS, mass=0.2)
    W = grasp.weight
    for solver in ("auto", "clarabel"):  # the purpose-built solver, and the reference
        sol = solve_contact_forces(grasp, [1.0, 0.0, 0.0], 0.0, solver=solver)
        assert sol.feasible, sol.reason
        assert_physical(grasp, [1.0, 0.0, 0.0], sol)
        np.testing.assert_allclose(sol.normal_forces, [W, 0.0, 0.0], atol=1e-7 * W)
        assert sol.cost == pytest.approx(W**2, rel=1e-7)


def test_frictionless_attitude_rests_the_object_on_the_two_fingers() -> None:
    """μ = 0: only gravity along ±x can be balanced; −x (resting on index and middle, W/2 each) costs W²/2,
    +x (on the thumb alone) W², so the optimum is −x with normal forces (0, W/2, W/2)."""
    grasp = Grasp(THUMB_VS_TWO, X_NORMALS, mass=0.2)
    W = grasp.weight
    res = optimal_attitude_friction(grasp, 0.0)
    assert res.friction.feasible
    np.testing.assert_allclose(res.gravity_dir_O, [-1.0, 0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(res.friction.normal_forces, [0.0, W / 2, W / 2], atol=1e-7 * W)
    np.testing.assert_allclose(np.linalg.norm(res.friction.tangential_forces, axis=1), 0.0, atol=1e-12)
    assert res.cost == pytest.approx(W**2 / 2, rel=1e-9)
    assert res.pushes is True
    assert optimal_attitude(grasp).pushes is False  # the theorem's forces pull at index and middle


def test_frictionless_box_squeezed_off_its_axis_cannot_be_held() -> None:
    """Thumb at z = +2 cm, index and middle at z = −1 cm on the opposite face, μ = 0.

    The forces lie along ±x, so only gravity along ±x could be balanced; their moment about y is
    Σ a_i s_i z_i with s = −1 for the thumb and +1 for the others: −0.02 a_t − 0.01 (a_i + a_m) = 0 forces
    every push a ≥ 0 to zero. No attitude can be held. The contact centroid is on the x axis, so the
    theorem's equal shares lie exactly along the normals (index and middle pulling).
    """
    p = np.array([[0.03, 0.0, 0.02], [-0.03, 0.01, -0.01], [-0.03, -0.01, -0.01]])
    grasp = Grasp(p, X_NORMALS, mass=0.2)
    np.testing.assert_array_equal(optimal_attitude(grasp).gravity_dir_O, [1.0, 0.0, 0.0])
    res = optimal_attitude_friction(grasp, 0.0)
    assert not res.friction.feasible
    assert math.isinf(res.cost) and res.pushes is None
    assert "frictionless" in res.friction.reason and "no attitude is feasible" in res.friction.reason
    for g in ([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]):
        assert not solve_contact_forces(grasp, g, 0.0).feasible
        assert not solve_contact_forces(grasp, g, 0.0, solver="clarabel").feasible
    # a little friction holds it: the cones let the fingers carry a moment
    assert optimal_attitude_friction(grasp, 0.5).friction.feasible


def test_frictionless_contacts_whose_normals_span_hold_the_object() -> None:
    """Four pushes along −x, ∓y and +z on a box's faces, each line through the COM (μ = 0).

    No push has a moment about the COM, so any pushes a_i ≥ 0 are in equilibrium when their sum is −W ĝ:
    possible for every ĝ with g_x ≥ 0 and g_z ≤ 0, at cost W²(g_x² + g_y² + g_z²) = W² (each axis needs
    |g_k| W from the pushes along it). At ĝ = −z the bottom finger carries W alone.
    """
    p = np.array([[0.03, 0.0, 0.0], [0.0, 0.03, 0.0], [0.0, -0.03, 0.0], [0.0, 0.0, -0.03]])
    normals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    grasp = Grasp(p, normals, mass=0.3)
    W = grasp.weight
    sol = solve_contact_forces(grasp, [0.0, 0.0, -1.0], 0.0)
    assert sol.feasible
    assert_physical(grasp, [0.0, 0.0, -1.0], sol)
    np.testing.assert_allclose(sol.normal_forces, [0.0, 0.0, 0.0, W], atol=1e-7 * W)
    res = optimal_attitude_friction(grasp, 0.0)
    assert res.friction.feasible and res.pushes is True
    assert_physical(grasp, res.gravity_dir_O, res.friction)
    assert res.gravity_dir_O[0] >= -1e-9 and res.gravity_dir_O[2] <= 1e-9
    assert res.cost == pytest.approx(W**2, rel=1e-9)


def test_caps_are_named_in_the_reason() -> None:
    grasp = Grasp(THUMB_VS_TWO, X_NORMALS, mass=0.2)
    res = optimal_attitude_friction(grasp, 0.5, max_normal_force=0.01)
    assert not res.friction.feasible
    assert "max_normal_force 0.01 N" in res.friction.reason


@pytest.mark.parametrize("seed", [37, 39])
def test_a_feasible_answer_balances_the_weight_even_when_clarabel_says_solved(seed):
    # Near-frictionless (μ = 1e-5) grasps where the Newton solve gives up and Clarabel reports success with
    # forces ~1800 weights that miss equilibrium by ~4e-4 m g: such an answer must not be called feasible.
    grasp = random_grasp(seed, 4)
    sol = solve_contact_forces(grasp, [0.0, 0.0, -1.0], 1e-5)
    if sol.feasible:
        f = np.asarray(sol.forces)
        net = f.sum(axis=0) + grasp.weight * np.array([0.0, 0.0, -1.0])
        moment = np.cross(grasp.contacts, f).sum(axis=0)
        assert np.linalg.norm(net) <= 1e-6 * grasp.weight
        assert np.linalg.norm(moment) <= 1e-6 * grasp.weight * np.abs(grasp.contacts).max()
    else:
        assert sol.reason


# ------------------------------------------------------------------------------------------ least normal forces


@pytest.mark.parametrize("solver", ["auto", "clarabel"])
def test_least_normal_force_pinch_has_the_closed_form(solver: str) -> None:
    """Antipodal pinch, gravity along the pads: each pad's friction is at most μ (f_n − f_min), so the least
    forces are f_n = f_min + m g/(2μ) each, feasible exactly while that is below the cap."""
    a, m, mu, least = 0.04, 0.5, 0.5, 0.7
    grasp = Grasp([[a, 0, 0], [-a, 0, 0]], [[1, 0, 0], [-1, 0, 0]], mass=m)
    W = grasp.weight
    need = least + W / (2 * mu)
    sol = solve_contact_forces(grasp, [0, 0, -1], mu, min_normal_force=least, solver=solver)
    assert sol.feasible
    np.testing.assert_allclose(sol.normal_forces, [need, need], rtol=1e-7)
    np.testing.assert_allclose(sol.forces[:, 2], [W / 2, W / 2], rtol=1e-7)  # friction carries the weight
    ok = solve_contact_forces(grasp, [0, 0, -1], mu, need * 1.01, min_normal_force=least, solver=solver)
    assert ok.feasible
    bad = solve_contact_forces(grasp, [0, 0, -1], mu, need * 0.99, min_normal_force=least, solver=solver)
    assert not bad.feasible and "min_normal_force 0.7 N" in bad.reason, bad.reason
    without = solve_contact_forces(grasp, [0, 0, -1], mu, need * 0.99, solver=solver)
    assert without.feasible  # the cap alone admits forces: the least force is what makes it infeasible


@pytest.mark.parametrize("seed", range(12))
def test_least_normal_forces_agree_with_cvxpy(seed: int) -> None:
    """Shifted cones against an independent cvxpy formulation of f_n ≥ f_min, ‖f_t‖ ≤ μ (f_n − f_min)."""
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(3, 6))
    grasp = random_grasp(seed, n)
    mu = float(rng.uniform(0.3, 1.2))
    least = rng.uniform(0.0, 0.5, size=n) * grasp.weight
    least[0] = 0.0  # one idle finger allowed
    g = rng.normal(size=3)
    g /= np.linalg.norm(g)
    ours = solve_contact_forces(grasp, g, mu, min_normal_force=least)
    cvx = _cvxpy_solve(grasp, g, mu, None, least)
    assert ours.feasible == (cvx is not None)
    if not ours.feasible:
        return
    W = grasp.weight
    f = ours.forces
    assert np.linalg.norm(equilibrium_residual(grasp, g, f)) <= 1e-8 * W
    fn = -np.einsum("ij,ij->i", f, grasp.normals)
    ft = np.linalg.norm(f + fn[:, None] * grasp.normals, axis=1)
    assert (fn >= least - 1e-9 * W).all(), (fn, least)
    assert (ft <= mu * (fn - least) + 1e-9 * W).all()
    np.testing.assert_allclose(f, cvx, atol=3e-4 * W)
    assert ours.cost <= float((cvx**2).sum()) * (1 + 1e-7) + 1e-12 * W**2


def test_least_normal_force_search_beats_every_sampled_attitude() -> None:
    """The attitude search with shifted cones: no direction of a dense Fibonacci grid is cheaper, and its
    forces push at least f_min everywhere (before, the optimum left the thumb idle: f_n = 0)."""
    grasp = Grasp(
        [[0.03, 0.0, 0.0], [-0.03, 0.015, 0.0], [-0.03, -0.015, 0.0]],
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]],
        mass=0.2,
    )
    least = 0.1 * grasp.weight
    bare = optimal_attitude_friction(grasp, 0.64)
    assert bare.friction.normal_forces.min() < 1e-9  # the idle thumb of the unmargined optimum
    att = optimal_attitude_friction(grasp, 0.64, min_normal_force=least)
    fn = att.friction.normal_forces
    assert (fn >= least * (1 - 1e-9)).all(), fn
    assert att.cost >= bare.cost
    k = 800
    i = np.arange(k) + 0.5
    z = 1 - 2 * i / k
    phi = np.pi * (1 + 5**0.5) * i
    G = np.stack([np.sqrt(1 - z**2) * np.cos(phi), np.sqrt(1 - z**2) * np.sin(phi), z], axis=1)
    costs = [solve_contact_forces(grasp, g, 0.64, min_normal_force=least).cost for g in G]
    assert att.cost <= min(costs) * (1 + 1e-9)


def _bounded_grasp(seed: int) -> tuple[Grasp, float, dict]:
    """A random grasp with least normal forces (0–0.3 m g) and/or caps (50–120 % of its unbounded optimum's)."""
    rng = np.random.default_rng(500 + seed)
    n = int(rng.integers(3, 6))
    grasp = random_grasp(1000 + seed, n)
    mu = float(rng.uniform(0.3, 1.0))
    W = grasp.weight
    kw: dict = {}
    if seed % 3 in (0, 2):
        kw["min_normal_force"] = rng.uniform(0.0, 0.3, n) * W
    if seed % 3 in (1, 2):
        bare = optimal_attitude_friction(grasp, mu)
        fn = bare.friction.normal_forces if bare.friction.feasible else np.full(n, W)
        caps = np.maximum(fn, 0.05 * W) * rng.uniform(0.5, 1.2, n)
        if "min_normal_force" in kw:
            caps = np.maximum(caps, 1.5 * kw["min_normal_force"] + 0.01 * W)
        kw["max_normal_force"] = caps
    return grasp, mu, kw


@pytest.mark.parametrize("seed", range(24))
def test_tangent_ascent_matches_the_descent(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """With caps or least normal forces, the tangent-plane ascent ends where gradient descent, gradient sampling
    and the simplex polish end (or lower), and no direction of a 1500-point grid is cheaper."""
    import handplan.core.friction.search as search_module

    grasp, mu, kw = _bounded_grasp(seed)
    res = optimal_attitude_friction(grasp, mu, **kw)
    monkeypatch.setattr(search_module, "_tangent_best", lambda *a, **k: None)  # the descent's path
    search_module.clear_cache()  # the same inputs: not the remembered answer
    old = optimal_attitude_friction(grasp, mu, **kw)
    search_module.clear_cache()
    monkeypatch.undo()
    assert res.friction.feasible == old.friction.feasible
    if not res.friction.feasible:
        return
    assert_physical(grasp, res.gravity_dir_O, res.friction, kw.get("max_normal_force"))
    assert res.cost <= old.cost * (1 + 1e-6)
    least = kw.get("min_normal_force")
    if least is not None:
        assert (res.friction.normal_forces >= least - 1e-9 * grasp.weight).all()
    caps, lo = kw.get("max_normal_force"), kw.get("min_normal_force")
    best = min(solve_contact_forces(grasp, g, mu, caps, min_normal_force=lo).cost for g in _fibonacci(1500))
    assert res.cost <= best * (1 + 1e-9)


@pytest.mark.parametrize("seed", range(24))
def test_compiled_tangent_ascent_ends_where_the_python_steps_end(
    seed: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The tangent-plane ascent's compiled kernel takes the steps its Python form takes (each trial cost from
    the evaluator): the same optimum to 1e-7 of its cost (the kernel inverts the tangent problem's Gram
    matrix by Cholesky, Python by LU), both balanced inside the cones."""
    import handplan.core.friction._tangent as tangent_module
    import handplan.core.friction.search as search_module

    grasp, mu, kw = _bounded_grasp(seed)
    search_module.clear_cache()
    compiled = optimal_attitude_friction(grasp, mu, **kw)
    monkeypatch.setattr(search_module, "tangent_ascent", tangent_module._tangent_ascent_python)
    search_module.clear_cache()
    python = optimal_attitude_friction(grasp, mu, **kw)
    search_module.clear_cache()
    assert compiled.friction.feasible == python.friction.feasible
    if not compiled.friction.feasible:
        return
    assert compiled.cost == pytest.approx(python.cost, rel=1e-7)
    for res in (compiled, python):
        assert_physical(grasp, res.gravity_dir_O, res.friction, kw.get("max_normal_force"))


@pytest.mark.parametrize("seed", range(12))
def test_newton_solves_next_to_a_bounded_optimum(seed: int) -> None:
    """At and around a bounded optimum (fingers held at their least force: the apex of a shifted cone, where the
    dual is not unique) the dual Newton method answers itself, balancing the weight to 1e-8 m g, at
    Clarabel's cost; it used to run out of iterations there and hand over to Clarabel."""
    grasp, mu, kw = _bounded_grasp(3 * seed)  # least normal forces only (seed % 3 == 0)
    lo = kw["min_normal_force"]
    res = optimal_attitude_friction(grasp, mu, min_normal_force=lo)
    if not res.friction.feasible:
        return
    g0 = np.asarray(res.gravity_dir_O)
    rng = np.random.default_rng(seed)
    for _ in range(8):
        g = g0 + 1e-5 * rng.normal(size=3)
        ours = solve_contact_forces(grasp, g, mu, min_normal_force=lo)
        ref = solve_contact_forces(grasp, g, mu, min_normal_force=lo, solver="clarabel")
        assert ours.solver == "dual_newton", ours.solver
        assert_physical(grasp, g / np.linalg.norm(g), ours)
        assert ours.cost == pytest.approx(ref.cost, rel=1e-6)


def test_a_pinchs_loads_are_refused_as_their_own_grasps_refuse_them() -> None:
    """Two contacts hold only loads in the plane through the COM and both contacts: solve_loads answers every
    other load as a grasp of that load's weight would (unbalanced, the same reason), and holds the in-plane
    ones at that grasp's cost; the screen's early-stopping form keeps going past the unbalanced ones."""
    from handplan.core.friction.solve import solve_loads

    grasp = Grasp([[0.03, 0.0, 0.01], [-0.03, 0.0, 0.01]], [[1, 0, 0], [-1, 0, 0]], mass=0.3)
    W = grasp.weight
    rng = np.random.default_rng(7)
    U = rng.normal(size=(8, 3))
    U[:3, 1] = 0.0  # three loads in the plane y = 0 through the contacts and the COM
    U /= np.linalg.norm(U, axis=1)[:, None]
    loads = np.array([0.0, 0.0, -W]) * (U[:, 1:2] != 0) + 0.5 * W * U
    sols = solve_loads(grasp, loads, 0.8, min_normal_force=0.1 * W)
    assert sum(s.solver == "equilibrium check" for s in sols) == 5
    for L, sol in zip(loads, sols, strict=True):
        size = float(np.linalg.norm(L))
        own = Grasp(grasp.contacts, grasp.normals, mass=size / grasp.gravity)
        ref = solve_contact_forces(own, L / size, 0.8, min_normal_force=0.1 * W)
        assert (sol.feasible, sol.solver, sol.reason) == (ref.feasible, ref.solver, ref.reason)
        if sol.feasible:
            assert sol.cost == pytest.approx(ref.cost, rel=1e-7)
    short = solve_loads(grasp, loads, 0.8, min_normal_force=0.1 * W, stop_at_infeasible=True)
    assert [s.feasible for s in short] == [s.feasible for s in sols]


def test_a_remembered_search_is_the_search() -> None:
    """Asked twice with the same inputs, the search answers the same (remembered, as a fresh object whose
    arrays cannot be written to); another μ is another search."""
    from handplan.core.friction.search import clear_cache

    grasp, mu, kw = _bounded_grasp(0)
    clear_cache()
    first = optimal_attitude_friction(grasp, mu, **kw)
    again = optimal_attitude_friction(grasp, mu, **kw)
    assert again is not first and again.angles is not first.angles
    assert again.cost == first.cost
    np.testing.assert_array_equal(again.gravity_dir_O, first.gravity_dir_O)
    other_mu = optimal_attitude_friction(grasp, 0.5 * mu, **kw)
    assert other_mu.mu == pytest.approx(0.5 * mu) and other_mu.cost != first.cost
    for a in (first.gravity_dir_O, first.forces, first.R_WO, first.friction.forces):
        assert not a.flags.writeable  # nothing a caller can change in what is remembered


@given(seed=st.integers(0, 10_000), push=st.floats(0.0, 2.0))
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_loads_are_held_as_weights_of_their_size(seed: int, push: float) -> None:
    """solve_loads (one prepared problem, the disturbance check's 26 pushes): each load L is balanced —
    Σ f = −L, no moment about the COM — inside the shifted cones, at the cost of a grasp of weight |L| solved
    on its own; loads that cannot be held are refused as that grasp refuses them."""
    from handplan.core.friction.solve import solve_loads

    rng = np.random.default_rng(seed)
    grasp = random_grasp(seed, int(rng.integers(3, 6)))
    W = grasp.weight
    mu = float(rng.uniform(0.3, 1.0))
    least = rng.uniform(0.0, 0.2, grasp.n) * W
    U = rng.normal(size=(6, 3))
    U /= np.linalg.norm(U, axis=1)[:, None]
    loads = np.array([0.0, 0.0, -W]) + push * W * U  # weight and a push, in O
    assume(np.all(np.linalg.norm(loads, axis=1) > 1e-3 * W))
    sols = solve_loads(grasp, loads, mu, min_normal_force=least)
    for L, sol in zip(loads, sols, strict=True):
        size = float(np.linalg.norm(L))
        own = Grasp(grasp.contacts, grasp.normals, mass=size / grasp.gravity)
        ref = solve_contact_forces(own, L / size, mu, min_normal_force=least)
        assert sol.feasible == ref.feasible
        if not sol.feasible:
            assert sol.reason == ref.reason
            continue
        np.testing.assert_allclose(sol.gravity_dir_O, L / size, atol=1e-12)
        f = np.asarray(sol.forces)
        assert np.linalg.norm(f.sum(axis=0) + L) <= 1e-8 * max(W, size)
        assert np.linalg.norm(np.cross(grasp.contacts, f).sum(axis=0)) <= 1e-8 * max(W, size) * 0.1
        fn = -np.einsum("ij,ij->i", f, grasp.normals)
        ft = np.linalg.norm(f + fn[:, None] * grasp.normals, axis=1)
        assert (ft <= mu * (fn - least) + 1e-9 * max(W, size)).all()
        assert sol.cost == pytest.approx(ref.cost, rel=1e-7)
        # the packaged parts are those of these forces (the batch kernel's, as the single solve's)
        np.testing.assert_allclose(sol.normal_forces, fn, atol=1e-12 * max(W, size))
        np.testing.assert_allclose(sol.tangential_forces, f + fn[:, None] * grasp.normals, atol=1e-12 * size)
        use = np.divide(ft, mu * fn, out=np.zeros_like(ft), where=mu * fn > 0.0)
        np.testing.assert_allclose(sol.friction_use, use, atol=1e-9)
        assert sol.residual <= 1e-8 * max(W, size) and sol.cost == pytest.approx(
            float((f * f).sum()), rel=1e-9
        )
        assert not (sol.forces.flags.writeable or sol.friction_use.flags.writeable)
    # the screen's early stop: the same solutions up to the first load no forces hold, which ends the list
    short = solve_loads(grasp, loads, mu, min_normal_force=least, stop_at_infeasible=True)
    held = [s.feasible or s.solver == "equilibrium check" for s in sols]
    stop = held.index(False) + 1 if not all(held) else len(sols)
    assert len(short) == stop
    for a, b in zip(short, sols, strict=False):
        assert a.feasible == b.feasible
        if a.feasible:
            np.testing.assert_array_equal(a.forces, b.forces)
