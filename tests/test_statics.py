"""Physics of handplan.core.statics: equilibrium, the minimum-norm forces, and the optimal-attitude theorem.

Every expected value here is computed independently of the code under test: equilibrium from the force and
moment sums, the minimum-norm forces from ``np.linalg.pinv`` of the grasp matrix, V over attitudes from the
quadratic form V(ĝ) = (m g)² ĝᵀ A ĝ with A the force block of (G Gᵀ)⁻¹, optima by scipy from several starts.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from handplan.core.attitude import optimal_attitude
from handplan.core.statics import (
    DEFAULT_GRAVITY,
    Grasp,
    contact_force_cost,
    contact_force_cost_batch,
    equilibrium_residual,
    forces_in_cones,
    grasp_matrix,
    gravity_dir_from_angles,
    min_norm_forces,
    min_norm_forces_batch,
    optimal_attitude_batch,
    paper_angles,
    rotation_gravity_down,
    theorem_gravity_dir,
)
from handplan.errors import GraspError

PROPERTY = settings(max_examples=60, deadline=None)
FEW = settings(max_examples=15, deadline=None)

coords = st.floats(-0.1, 0.1, allow_nan=False, allow_infinity=False)
masses = st.floats(0.05, 5.0)


def cross2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def well_conditioned(p: np.ndarray) -> bool:
    """Distinct contacts (and, in 3D, clearly non-collinear) with the centroid clearly off the COM."""
    q = p - p.mean(axis=0)
    sv = np.linalg.svd(q, compute_uv=False)
    if sv[0] < 5e-3:
        return False
    if p.shape[1] == 3 and sv[1] < 0.1 * sv[0]:
        return False
    return bool(np.linalg.norm(p.mean(axis=0)) > 5e-3)


@st.composite
def contact_sets(draw, dim: int | None = None, n_min: int = 2, n_max: int = 8) -> np.ndarray:
    """(n, d) contacts, n ≥ 3 in 3D (two contacts in 3D are tested on their own)."""
    d = draw(st.sampled_from([2, 3])) if dim is None else dim
    n = draw(st.integers(max(n_min, 3 if d == 3 else 2), n_max))
    p = draw(hnp.arrays(np.float64, (n, d), elements=coords))
    assume(well_conditioned(p))
    return p


@st.composite
def unit_vectors(draw, d: int) -> np.ndarray:
    v = draw(hnp.arrays(np.float64, (d,), elements=st.floats(-1.0, 1.0)))
    assume(np.linalg.norm(v) > 0.1)
    return v / np.linalg.norm(v)


@st.composite
def grasp_and_dir(draw, dim: int | None = None):
    p = draw(contact_sets(dim))
    return p, draw(unit_vectors(p.shape[1])), draw(masses)


def wrench_of_gravity(d: int, weight: float, g: np.ndarray) -> np.ndarray:
    """The wrench the contacts must supply: force −m g ĝ, moment 0."""
    w = np.zeros(3 if d == 2 else 6)
    w[:d] = -weight * g
    return w


def pinv_forces(p: np.ndarray, weight: float, g: np.ndarray) -> np.ndarray:
    """Minimum-norm forces (n, d) from the pseudo-inverse of an independently built grasp matrix."""
    n, d = p.shape
    if d == 2:
        G = np.vstack([np.tile(np.eye(2), n), np.ravel(np.column_stack([-p[:, 1], p[:, 0]]))])
    else:
        cols = []
        for x, y, z in p:
            skew = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
            cols.append(np.vstack([np.eye(3), skew]))
        G = np.hstack(cols)
    return (np.linalg.pinv(G) @ wrench_of_gravity(d, weight, g)).reshape(n, d)


def force_block(p: np.ndarray) -> np.ndarray:
    """A (d, d) with V(ĝ) = (m g)² ĝᵀ A ĝ: the force block of (G Gᵀ)⁻¹ (G built by hand, n ≥ 3 in 3D)."""
    n, d = p.shape
    if d == 2:
        GGt = np.zeros((3, 3))
        GGt[:2, :2] = n * np.eye(2)
        GGt[0, 2] = GGt[2, 0] = -p[:, 1].sum()
        GGt[1, 2] = GGt[2, 1] = p[:, 0].sum()
        GGt[2, 2] = (p**2).sum()
        return np.linalg.inv(GGt)[:2, :2]
    G = np.hstack([np.vstack([np.eye(3), skew(pi)]) for pi in p])
    return np.linalg.inv(G @ G.T)[:3, :3]


def skew(v: np.ndarray) -> np.ndarray:
    x, y, z = v
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def net_wrench(p: np.ndarray, f: np.ndarray, weight: float, g: np.ndarray) -> np.ndarray:
    """Σ fᵢ + m g ĝ and Σ pᵢ × fᵢ, computed directly."""
    force = f.sum(axis=0) + weight * g
    moment = cross2(p, f).sum() if p.shape[1] == 2 else np.cross(p, f).sum(axis=0)
    return np.concatenate([force, np.atleast_1d(moment)])


def random_sphere(d: int, count: int, seed: int) -> np.ndarray:
    v = np.random.default_rng(seed).normal(size=(count, d))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def line_angle(a: np.ndarray, b: np.ndarray) -> float:
    return math.acos(min(1.0, abs(float(a @ b)) / (np.linalg.norm(a) * np.linalg.norm(b))))


# ------------------------------------------------------------------------------------------ equilibrium


@PROPERTY
@given(grasp_and_dir())
def test_min_norm_forces_are_in_equilibrium(data):
    p, g, m = data
    grasp = Grasp(p, mass=m)
    f = min_norm_forces(grasp, g)
    W = m * DEFAULT_GRAVITY
    assert f.shape == p.shape
    assert np.abs(net_wrench(p, f, W, g)).max() <= 1e-9 * W
    # the library's own residual agrees with the direct sums
    assert np.allclose(equilibrium_residual(grasp, g, f), net_wrench(p, f, W, g), atol=1e-9 * W)


@PROPERTY
@given(grasp_and_dir())
def test_min_norm_forces_equal_pseudo_inverse_and_carry_no_internal_force(data):
    p, g, m = data
    grasp = Grasp(p, mass=m)
    W = m * DEFAULT_GRAVITY
    f = min_norm_forces(grasp, g)
    assert np.allclose(f, pinv_forces(p, W, g), atol=1e-9 * W)
    # orthogonal to every internal force (the null space of G)
    _, sv, vt = np.linalg.svd(grasp_matrix(p))
    null = vt[int((sv > 1e-10 * sv[0]).sum()) :]
    assert null.shape[0] == p.size - (3 if p.shape[1] == 2 else 6)
    assert np.abs(null @ f.ravel()).max() <= 1e-9 * W
    # adding any internal force raises V (the min-norm property itself)
    V = contact_force_cost(grasp, g)
    for e in null[:3]:
        assert float(((f.ravel() + 0.1 * W * e) ** 2).sum()) > V


def test_grasp_matrix_maps_forces_to_net_force_and_moment():
    rng = np.random.default_rng(3)
    for d in (2, 3):
        p = rng.normal(size=(5, d)) * 0.05
        f = rng.normal(size=(5, d))
        w = grasp_matrix(p) @ f.ravel()
        expected = net_wrench(p, f, 0.0, np.ones(d))
        assert np.allclose(w, expected)


# ------------------------------------------------------------------------------------------- the theorem


@PROPERTY
@given(contact_sets(), masses)
def test_optimum_is_least_over_thousands_of_attitudes(p, m):
    grasp = Grasp(p, mass=m)
    res = optimal_attitude(grasp)
    A = force_block(p)
    W2 = (m * DEFAULT_GRAVITY) ** 2
    G = random_sphere(p.shape[1], 3000, seed=len(p))
    V_samples = W2 * np.einsum("bi,ij,bj->b", G, A, G)
    assert res.cost <= V_samples.min() * (1 + 1e-12)
    # and the library's cost at those attitudes is the same quadratic form
    V_lib = contact_force_cost_batch(np.broadcast_to(p, (len(G), *p.shape)), G, m)
    assert np.allclose(V_lib, V_samples, rtol=1e-9)


@PROPERTY
@given(contact_sets(), masses)
def test_optimum_cost_is_weight_squared_over_n_with_equal_vertical_shares(p, m):
    grasp = Grasp(p, mass=m)
    res = optimal_attitude(grasp)
    n, d = p.shape
    W = m * DEFAULT_GRAVITY
    c = p.mean(axis=0)
    assert math.isclose(res.cost, W**2 / n, rel_tol=1e-9)
    assert math.isclose(res.min_cost, W**2 / n, rel_tol=1e-12)
    assert np.allclose(res.gravity_dir_O, -c / np.linalg.norm(c), atol=1e-12)
    # every contact carries the same force, straight up in W, of magnitude m g / n
    up = np.zeros(d)
    up[-1] = W / n
    f_W = res.forces @ np.asarray(res.R_WO).T
    assert np.allclose(f_W, up, atol=1e-9 * W)
    assert np.abs(net_wrench(p, res.forces, W, res.gravity_dir_O)).max() <= 1e-9 * W


@FEW
@given(contact_sets(), masses)
def test_closed_form_equals_scipy_minimum_from_several_starts(p, m):
    grasp = Grasp(p, mass=m)
    res = optimal_attitude(grasp)
    d = p.shape[1]
    W = m * DEFAULT_GRAVITY

    A = force_block(p)  # V(ĝ) = (m g)² ĝᵀ A ĝ, from the pseudo-inverse normal equations

    def V(x):
        g = x / np.linalg.norm(x)
        return float(W**2 * g @ A @ g)

    g0 = random_sphere(d, 3, seed=11)[0]
    assert math.isclose(V(g0), float((pinv_forces(p, W, g0) ** 2).sum()), rel_tol=1e-9)

    best = None
    for x0 in random_sphere(d, 4, seed=7):
        r = minimize(V, x0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-14, "maxiter": 5000})
        if best is None or r.fun < best.fun:
            best = r
    g_num = best.x / np.linalg.norm(best.x)
    assert math.isclose(best.fun, res.cost, rel_tol=1e-9)
    assert line_angle(g_num, res.gravity_dir_O) < 1e-4  # ±ĝ: V(ĝ) = V(−ĝ)


@PROPERTY
@given(grasp_and_dir())
def test_cost_is_even_in_gravity_direction(data):
    p, g, m = data
    grasp = Grasp(p, mass=m)
    assert math.isclose(contact_force_cost(grasp, g), contact_force_cost(grasp, -g), rel_tol=1e-12)


@PROPERTY
@given(grasp_and_dir(dim=3), st.integers(0, 2**32 - 1))
def test_cost_unchanged_when_contacts_and_gravity_rotate_together(data, seed):
    p, g, m = data
    R = Rotation.random(random_state=seed).as_matrix()
    V = contact_force_cost(Grasp(p, mass=m), g)
    V_rot = contact_force_cost(Grasp(p @ R.T, mass=m), R @ g)
    assert math.isclose(V, V_rot, rel_tol=1e-9)
    f = min_norm_forces(Grasp(p, mass=m), g)
    f_rot = min_norm_forces(Grasp(p @ R.T, mass=m), R @ g)
    assert np.allclose(f_rot, f @ R.T, atol=1e-9 * m * DEFAULT_GRAVITY)


@PROPERTY
@given(grasp_and_dir(dim=2), st.floats(-math.pi, math.pi))
def test_cost_unchanged_when_planar_contacts_and_gravity_rotate_together(data, a):
    p, g, m = data
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    assert math.isclose(
        contact_force_cost(Grasp(p, mass=m), g),
        contact_force_cost(Grasp(p @ R.T, mass=m), R @ g),
        rel_tol=1e-9,
    )


@PROPERTY
@given(grasp_and_dir(), st.floats(0.1, 10.0))
def test_cost_scales_as_mass_squared(data, k):
    p, g, m = data
    V1 = contact_force_cost(Grasp(p, mass=m), g)
    Vk = contact_force_cost(Grasp(p, mass=k * m), g)
    assert math.isclose(Vk, k**2 * V1, rel_tol=1e-9)
    assert math.isclose(contact_force_cost(Grasp(p, mass=m).with_mass(k * m), g), Vk, rel_tol=1e-12)


@PROPERTY
@given(contact_sets(), hnp.arrays(np.float64, (3,), elements=st.floats(-0.05, 0.05)))
def test_moving_the_com_moves_the_optimum_onto_the_new_centroid_line(p, t3):
    t = t3[: p.shape[1]]
    q = p - t  # the same contacts, seen from a COM moved to t
    assume(np.linalg.norm(q.mean(axis=0)) > 5e-3)
    res = optimal_attitude(Grasp(q))
    expected = -(p.mean(axis=0) - t)
    expected /= np.linalg.norm(expected)
    assert np.allclose(res.gravity_dir_O, expected, atol=1e-9)
    # independently: the least eigenvector of the quadratic form, eigenvalue 1/n
    w, v = np.linalg.eigh(force_block(q))
    assert math.isclose(w[0], 1.0 / len(p), rel_tol=1e-8)
    assert line_angle(v[:, 0], expected) < 1e-6
    # the old optimum is no better than the new one, and strictly worse unless the lines coincide
    old = optimal_attitude(Grasp(p)).gravity_dir_O
    V_old = contact_force_cost(Grasp(q), old)
    assert V_old >= res.cost * (1 - 1e-12)
    if line_angle(old, expected) > 1e-3:
        assert V_old > res.cost


# ---------------------------------------------------------------------------------- two contacts in 3D


@st.composite
def pinches(draw):
    p = draw(hnp.arrays(np.float64, (2, 3), elements=coords))
    assume(np.linalg.norm(p[1] - p[0]) > 1e-2)
    k = np.cross(p[0], p[1])
    assume(np.linalg.norm(k) > 1e-4 * np.linalg.norm(p[0]) * np.linalg.norm(p[1]) + 1e-6)
    assume(np.linalg.norm(p.mean(axis=0)) > 5e-3)
    return p


def feasible_circle(p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normal k of the plane through the COM and both contacts, and an orthonormal basis (e1, e2) of it."""
    k = np.cross(p[0], p[1])
    k /= np.linalg.norm(k)
    e1 = p[1] - p[0]
    e1 -= (e1 @ k) * k
    e1 /= np.linalg.norm(e1)
    return k, e1, np.cross(k, e1)


@PROPERTY
@given(pinches(), st.floats(-math.pi, math.pi), st.floats(0.05, 1.5), masses)
def test_two_contacts_balance_only_in_the_plane_through_com_and_contacts(p, a, tilt, m):
    grasp = Grasp(p, mass=m)
    assert grasp.rank_deficient
    k, e1, e2 = feasible_circle(p)
    W = m * DEFAULT_GRAVITY
    g_on = math.cos(a) * e1 + math.sin(a) * e2
    f = min_norm_forces(grasp, g_on)
    assert np.abs(net_wrench(p, f, W, g_on)).max() <= 1e-9 * W
    assert np.allclose(f, pinv_forces(p, W, g_on), atol=1e-9 * W)
    # tilted out of the plane: gravity has a moment about the contact line that no contact force can cancel
    g_off = math.cos(tilt) * g_on + math.sin(tilt) * k
    u = (p[1] - p[0]) / np.linalg.norm(p[1] - p[0])
    assume(abs(np.cross(p[0], -W * g_off) @ u) > 1e-6 * W * np.abs(p).max())
    with pytest.raises(GraspError, match="cannot be held by two contacts"):
        min_norm_forces(grasp, g_off)
    # the pseudo-inverse "solution" there is not in equilibrium: the physics behind the error
    f_ls = pinv_forces(p, W, g_off)
    assert np.abs(net_wrench(p, f_ls, W, g_off)).max() > 1e-7 * W


@PROPERTY
@given(pinches(), masses)
def test_two_contact_optimum_is_half_the_weight_squared_at_the_midpoint(p, m):
    grasp = Grasp(p, mass=m)
    res = optimal_attitude(grasp)
    W = m * DEFAULT_GRAVITY
    c = p.mean(axis=0)
    assert np.allclose(res.gravity_dir_O, -c / np.linalg.norm(c), atol=1e-12)
    assert math.isclose(res.cost, W**2 / 2, rel_tol=1e-9)
    assert np.allclose(res.forces, -W * res.gravity_dir_O / 2, atol=1e-9 * W)
    k, e1, e2 = feasible_circle(p)
    assert abs(res.gravity_dir_O @ k) < 1e-9  # the optimum lies on the feasible circle
    t = np.linspace(0, 2 * math.pi, 2000, endpoint=False)
    circle = np.outer(np.cos(t), e1) + np.outer(np.sin(t), e2)
    V = [float((pinv_forces(p, W, g) ** 2).sum()) for g in circle[::10]]
    assert res.cost <= min(V) * (1 + 1e-12)


# --------------------------------------------------------------------------------------------- batched


@PROPERTY
@given(st.sampled_from([2, 3]), st.integers(2, 6), st.integers(0, 2**32 - 1))
def test_batched_forms_equal_single_forms_row_by_row(d, n, seed):
    rng = np.random.default_rng(seed)
    B = 12
    P = rng.uniform(-0.1, 0.1, size=(B, n, d))
    G = rng.normal(size=(B, d))
    M = rng.uniform(0.1, 3.0, size=B)
    if d == 3 and n == 2:  # put each direction on its feasible circle
        for b in range(B):
            k = np.cross(P[b, 0], P[b, 1])
            G[b] -= (G[b] @ k) / (k @ k) * k
    batch = optimal_attitude_batch(P, M)
    F = min_norm_forces_batch(P, G, M)
    V = contact_force_cost_batch(P, G, M)
    assert batch.prehensile.all()
    for b in range(B):
        grasp = Grasp(P[b], mass=M[b])
        single = optimal_attitude(grasp)
        assert np.allclose(batch.gravity_dir_O[b], single.gravity_dir_O, atol=1e-12)
        assert math.isclose(batch.cost[b], single.cost, rel_tol=1e-9)
        assert batch.degenerate[b] == single.degenerate
        assert np.allclose(F[b], min_norm_forces(grasp, G[b]), atol=1e-9 * M[b] * DEFAULT_GRAVITY)
        assert math.isclose(V[b], contact_force_cost(grasp, G[b]), rel_tol=1e-9)


def test_batched_forms_flag_invalid_rows_without_raising():
    good = np.array([[0.05, 0.0, 0.03], [-0.03, 0.04, 0.04], [-0.02, -0.04, 0.05]])
    collinear = np.array([[0.0, 0.0, 0.01], [0.01, 0.0, 0.01], [0.02, 0.0, 0.01]])
    with_nan = good.copy()
    with_nan[1, 2] = np.nan
    coincident = np.full((3, 3), 0.02)
    P = np.stack([good, collinear, with_nan, coincident, good])
    G = np.tile([0.0, 0.0, -1.0], (5, 1))
    G[4] = 0.0  # a zero direction
    batch = optimal_attitude_batch(P, 0.5)
    assert batch.prehensile.tolist() == [True, False, False, False, True]
    assert np.isnan(batch.gravity_dir_O[1:4]).all() and np.isnan(batch.cost[1:4]).all()
    assert np.isfinite(batch.gravity_dir_O[[0, 4]]).all()
    F = min_norm_forces_batch(P, G, 0.5)
    assert np.isfinite(F[0]).all() and np.isnan(F[1:]).all()
    assert np.allclose(F[0], min_norm_forces(Grasp(good, mass=0.5), G[0]))
    # an unbalanced two-contact row is NaN, its balanced neighbour is not
    pinch = np.array([[[0.04, 0.0, 0.03], [-0.04, 0.0, 0.03]]] * 2)
    V = contact_force_cost_batch(pinch, [[0.0, 0.0, -1.0], [0.0, 1.0, -1.0]])
    assert math.isclose(V[0], DEFAULT_GRAVITY**2 / 2, rel_tol=1e-9) and np.isnan(V[1])
    # bad masses are flagged per row too
    masses_ = np.array([1.0, 1.0, 1.0, 1.0, -1.0])
    assert not optimal_attitude_batch(P, masses_).prehensile[4]


# ---------------------------------------------------------------------------------------- bad input


GOOD3 = [[0.05, 0.0, 0.03], [-0.03, 0.04, 0.04], [-0.02, -0.04, 0.05]]


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"contacts": [[0.01, 0.02, 0.03]]}, "got 1"),
        ({"contacts": [[0.0, 0.0, 0.0], [0.01, 0.01, 0.01], [0.02, 0.02, 0.02]]}, "collinear"),
        ({"contacts": [[0.01, 0.01, 0.01]] * 3}, "coincide"),
        ({"contacts": [[0.02, 0.01]] * 2}, "coincide"),
        (
            {"contacts": [[0.05, 0.0, 0.03], [-0.03, float("nan"), 0.04], [0.0, 0.0, 0.0]]},
            "contacts[1][1] is nan",
        ),
        (
            {"contacts": [[0.05, 0.0, 0.03], [-0.03, 0.0, 0.04], [0.0, 0.0, float("inf")]]},
            "contacts[2][2] is inf",
        ),
        ({"contacts": [0.01, 0.02, 0.03]}, "got shape (3,)"),
        ({"contacts": [[0.01, 0.02, 0.03, 0.04]] * 3}, "got shape (3, 4)"),
        ({"contacts": "abc"}, "'abc'"),
        ({"contacts": GOOD3, "mass": 0}, "got 0"),
        ({"contacts": GOOD3, "mass": -1}, "got -1"),
        ({"contacts": GOOD3, "mass": float("nan")}, "got nan"),
        ({"contacts": GOOD3, "mass": float("inf")}, "got inf"),
        ({"contacts": GOOD3, "mass": "abc"}, "got 'abc'"),
        ({"contacts": GOOD3, "gravity": 0}, "gravity must be a positive finite number, got 0"),
        ({"contacts": GOOD3, "gravity": -9.81}, "got -9.81"),
        ({"contacts": GOOD3, "gravity": float("nan")}, "got nan"),
        ({"contacts": GOOD3, "gravity": float("inf")}, "got inf"),
        ({"contacts": GOOD3, "gravity": "abc"}, "got 'abc'"),
        ({"contacts": GOOD3, "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 2]]}, "normals[2] has length 2"),
        ({"contacts": GOOD3, "normals": [[0, 0, 1], [0, 0, 1]]}, "normals has 2 rows"),
    ],
)
def test_bad_grasps_raise_grasp_error_naming_the_value(kwargs, needle):
    with pytest.raises(GraspError) as info:
        Grasp(**kwargs)
    assert needle in str(info.value)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize(
    ("gravity_dir", "needle"),
    [
        ([0.0, 0.0, 0.0], "[0.0, 0.0, 0.0]"),
        ([0.0, float("nan"), -1.0], "nan"),
        ([0.0, 0.0, float("-inf")], "-inf"),
        ([0.0, -1.0], "got (2,)"),
        ("down", "'down'"),
    ],
)
def test_bad_gravity_directions_raise_grasp_error_naming_the_value(gravity_dir, needle):
    with pytest.raises(GraspError) as info:
        min_norm_forces(Grasp(GOOD3), gravity_dir)
    assert needle in str(info.value)


def test_unbalanced_two_contact_direction_names_the_direction_and_the_feasible_plane():
    grasp = Grasp([[0.04, 0.0, 0.03], [-0.04, 0.0, 0.03]])
    with pytest.raises(GraspError) as info:
        contact_force_cost(grasp, [0.0, 0.6, -0.8])
    msg = str(info.value)
    assert "[0.0, 0.6, -0.8]" in msg
    # the plane through the COM and both contacts is y = 0: its normal is ±(0, 1, 0)
    assert "[0.0, 1.0, 0.0]" in msg or "[0.0, -1.0, 0.0]" in msg or "[-0.0, 1.0, 0.0]" in msg


def test_friction_options_without_friction_are_rejected():
    with pytest.raises(GraspError, match="max_iter"):
        optimal_attitude(Grasp(GOOD3), max_iter=3)


# ------------------------------------------------------------------------------- do the forces push?


def rim_grasp(tilt_deg: float = 36.87) -> Grasp:
    """Three fingertips under a rim at height 2 cm, radius 4 cm, 120° apart; normals tilted down and out:
    n = sin(tilt) r̂ − cos(tilt) ẑ (0.6 r̂ − 0.8 ẑ at the default tilt of atan 0.75)."""
    a = np.radians([90.0, 210.0, 330.0])
    r_hat = np.column_stack([np.cos(a), np.sin(a), np.zeros(3)])
    t = math.radians(tilt_deg)
    return Grasp(0.04 * r_hat + [0, 0, 0.02], math.sin(t) * r_hat - [0, 0, math.cos(t)], mass=0.4)


@PROPERTY
@given(st.integers(3, 6), st.integers(0, 2**32 - 1), st.floats(0.02, 0.08))
def test_on_a_sphere_about_the_com_the_theorems_forces_never_all_push(n, seed, r):
    """Outward normals n_i = p_i/r: Σ ĝ*·n_i = −(c/‖c‖)·Σ p_i/r = −n‖c‖/r < 0, so some finger pulls."""
    p = r * random_sphere(3, n, seed)
    assume(well_conditioned(p))
    grasp = Grasp(p, p / r, mass=0.3)
    res = optimal_attitude(grasp)
    assert res.pushes is False
    outward = np.einsum("ij,ij->i", res.forces, p / r)  # f_i·n_i > 0: the force points out of the object
    assert outward.max() > 0.0
    assert forces_in_cones(grasp, res.forces, 10.0) is False


def test_fingertips_under_a_rim_hold_the_theorems_attitude_by_pushing():
    """ĝ* = −z (the centroid is on the z axis above the COM); each force W/3 up has f·n = −0.8 W/3 < 0.

    Its tangential part is 0.6 W/3, so it fits a cone of μ ≥ 0.6/0.8 = 0.75 and no smaller one.
    """
    grasp = rim_grasp()
    res = optimal_attitude(grasp)
    np.testing.assert_allclose(res.gravity_dir_O, [0, 0, -1], atol=1e-12)
    assert res.pushes is True
    assert (np.einsum("ij,ij->i", res.forces, grasp.normals) < 0).all()
    assert forces_in_cones(grasp, res.forces, 0.76) is True
    assert forces_in_cones(grasp, res.forces, 0.74) is False
    assert forces_in_cones(grasp, res.forces, 0.0) is False
    # the rim turned up (normals up and out): the same equal shares would pull
    up = Grasp(grasp.contacts, grasp.normals * [1, 1, -1], mass=0.4)
    assert optimal_attitude(up).pushes is False


def test_without_normals_nobody_knows_which_way_pushes():
    res = optimal_attitude(Grasp(GOOD3))
    assert res.pushes is None
    assert res.to_dict()["pushes"] is None
    assert forces_in_cones(Grasp(GOOD3), res.forces, 0.5) is None


# ---------------------------------------------------------------------------------------- degenerate


@pytest.mark.parametrize("d", [2, 3])
def test_centroid_at_com_makes_every_attitude_equally_good(d):
    rng = np.random.default_rng(d)
    p = rng.normal(size=(4, d)) * 0.05
    p -= p.mean(axis=0)  # centroid exactly at the COM
    grasp = Grasp(p, mass=0.7)
    assert grasp.degenerate
    res = optimal_attitude(grasp)
    assert res.degenerate
    W = 0.7 * DEFAULT_GRAVITY
    V = [contact_force_cost(grasp, g) for g in random_sphere(d, 200, seed=1)]
    assert np.allclose(V, W**2 / 4, rtol=1e-9)
    assert math.isclose(res.cost, W**2 / 4, rel_tol=1e-9)
    assert not Grasp(p + 0.01).degenerate


# ------------------------------------------------------------------------------------------ rotations


@PROPERTY
@given(unit_vectors(3), st.floats(-math.pi, math.pi))
def test_rotation_gravity_down_is_a_rotation_taking_g_to_minus_z(g, yaw):
    R = rotation_gravity_down(g, yaw)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert math.isclose(np.linalg.det(R), 1.0, rel_tol=1e-12)
    assert np.allclose(R @ g, [0.0, 0.0, -1.0], atol=1e-12)
    # yaw turns about W's z only
    R0 = rotation_gravity_down(g)
    Rz = R @ R0.T
    assert np.allclose(Rz[2], [0, 0, 1], atol=1e-12)
    assert math.isclose(math.atan2(Rz[1, 0], Rz[0, 0]), yaw, abs_tol=1e-9) or abs(abs(yaw) - math.pi) < 1e-9


@pytest.mark.parametrize("g", [[0, 0, -1], [0, 0, 1], [1e-14, 0, -1], [0, 1e-14, 1]])
def test_rotation_gravity_down_handles_the_poles(g):
    R = rotation_gravity_down(g)
    g = np.asarray(g, float) / np.linalg.norm(g)
    assert np.allclose(R @ R.T, np.eye(3)) and math.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R @ g, [0, 0, -1], atol=1e-12)


@PROPERTY
@given(unit_vectors(2))
def test_planar_rotation_gravity_down_takes_g_to_minus_y(g):
    R = rotation_gravity_down(g)
    assert np.allclose(R @ R.T, np.eye(2), atol=1e-12) and math.isclose(np.linalg.det(R), 1.0)
    assert np.allclose(R @ g, [0.0, -1.0], atol=1e-12)


# -------------------------------------------------------------------------------------- paper angles


@PROPERTY
@given(unit_vectors(3))
def test_paper_angles_3d_are_polar_angle_from_minus_z_and_azimuth(g):
    a = paper_angles(g)
    # the defining relations cos φ = −g_z and sin φ = |g_xy| (acos alone loses precision near φ = 0, π)
    assert math.isclose(math.cos(a["phi"]), -g[2], abs_tol=1e-12)
    assert math.isclose(math.sin(a["phi"]), math.hypot(g[0], g[1]), abs_tol=1e-12)
    assert 0.0 <= a["phi"] <= math.pi
    if math.hypot(g[0], g[1]) > 1e-6:
        assert math.isclose(math.cos(a["theta"]), g[0] / math.hypot(g[0], g[1]), abs_tol=1e-9)
        assert math.isclose(math.sin(a["theta"]), g[1] / math.hypot(g[0], g[1]), abs_tol=1e-9)
    assert np.allclose(gravity_dir_from_angles(**a), g, atol=1e-12)


@PROPERTY
@given(unit_vectors(2))
def test_paper_angle_2d_is_clockwise_from_minus_y(g):
    a = paper_angles(g)
    th = a["theta"]
    # rotating −y clockwise by θ gives ĝ
    cw = np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]])
    assert np.allclose(cw @ [0.0, -1.0], g, atol=1e-12)
    assert np.allclose(gravity_dir_from_angles(**a), g, atol=1e-12)


@PROPERTY
@given(st.floats(0.0, math.pi), st.floats(-math.pi, math.pi))
def test_gravity_dir_from_angles_inverts_paper_angles(phi, theta):
    g = gravity_dir_from_angles(phi=phi, theta=theta)
    assert math.isclose(np.linalg.norm(g), 1.0, rel_tol=1e-12)
    a = paper_angles(g)
    assert math.isclose(a["phi"], phi, abs_tol=1e-7)
    if 1e-6 < phi < math.pi - 1e-6:
        assert math.isclose(math.cos(a["theta"] - theta), 1.0, abs_tol=1e-9)


def test_gravity_dir_from_angles_rejects_other_angle_names():
    with pytest.raises(GraspError, match="psi"):
        gravity_dir_from_angles(psi=0.3)


def test_theorem_direction_points_from_centroid_through_com():
    p = np.array([[0.05, 0.0, 0.03], [-0.03, 0.04, 0.04], [-0.02, -0.04, 0.05]])
    g = theorem_gravity_dir(Grasp(p))
    c = p.mean(axis=0)
    # the line c + s ĝ passes through the COM (origin) for s = |c|: gravity goes from c through O
    assert np.allclose(c + np.linalg.norm(c) * g, 0.0, atol=1e-15)
