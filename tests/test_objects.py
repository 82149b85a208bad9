"""Geometry and physics facts about handplan.robot.objects: distances, projections, normals, mass properties."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from handplan.errors import HandplanError, ObjectError
from handplan.robot.objects import SHAPES, Box, Cylinder, Mesh, Shape, Sphere, object_from_dict

ASSETS = Path(__file__).resolve().parents[1] / "examples" / "assets"
CUP = ASSETS / "cup.obj"
# the cup's construction, from the header of examples/assets/cup.obj
CUP_R_OUT, CUP_R_IN, CUP_H, CUP_BOTTOM, CUP_SECTIONS = 0.04, 0.036, 0.09, 0.005, 20

BOX = Box((0.10, 0.06, 0.04), mass=0.3)
SPHERE = Sphere(0.03, mass=0.2)
CYL = Cylinder(0.025, 0.08, mass=0.25)
PRIMITIVES = {"box": BOX, "sphere": SPHERE, "cylinder": CYL}

PROPERTY = settings(max_examples=150, deadline=None)


def write_obj(mesh: trimesh.Trimesh, path: Path) -> Path:
    mesh.export(path)
    return path


@pytest.fixture(scope="module")
def mesh_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("meshes")
    write_obj(trimesh.creation.box(extents=BOX.size), d / "box.obj")
    write_obj(trimesh.creation.icosphere(subdivisions=2, radius=0.03), d / "ico.obj")
    holed = trimesh.creation.box(extents=(0.05, 0.05, 0.05))
    holed.update_faces(np.arange(len(holed.faces)) != 0)
    write_obj(holed, d / "holed.obj")
    write_obj(trimesh.creation.box(extents=(50.0, 30.0, 20.0)), d / "box_mm.stl")
    return d


@pytest.fixture(scope="module")
def box_mesh(mesh_dir: Path) -> Mesh:
    return Mesh(mesh_dir / "box.obj", mass=0.3)


@pytest.fixture(scope="module")
def ico_mesh(mesh_dir: Path) -> Mesh:
    return Mesh(mesh_dir / "ico.obj")


@pytest.fixture(scope="module")
def cup() -> Mesh:
    return Mesh(CUP, mass=0.35)


# ------------------------------------------------------------------------------------------------
# exact surface samples (independent of the code under test)
# ------------------------------------------------------------------------------------------------
def exact_surface_samples(shape: Shape, n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if isinstance(shape, Sphere):
        u = rng.normal(size=(n, 3))
        return shape.radius * u / np.linalg.norm(u, axis=1, keepdims=True)
    if isinstance(shape, Cylinder):
        r, h = shape.radius, shape.length / 2
        th = rng.uniform(0, 2 * np.pi, n)
        side = np.column_stack([r * np.cos(th), r * np.sin(th), rng.uniform(-h, h, n)])
        rho = r * np.sqrt(rng.uniform(0, 1, n))
        th2 = rng.uniform(0, 2 * np.pi, n)
        cap = np.column_stack(
            [rho * np.cos(th2), rho * np.sin(th2), np.where(rng.uniform(size=n) < 0.5, h, -h)]
        )
        return np.vstack([side, cap])
    # box or mesh: the (exact) triangle surface
    return trimesh.sample.sample_surface(shape.as_trimesh(), n, seed=seed)[0]


SAMPLES = {name: exact_surface_samples(s, 50000) for name, s in PRIMITIVES.items()}
CUP_SAMPLES = exact_surface_samples(Mesh(CUP), 50000)

coord = st.floats(min_value=-0.09, max_value=0.09, allow_nan=False)
points = st.tuples(coord, coord, coord).map(np.array)


def check_projection(shape: Shape, samples: np.ndarray, p: np.ndarray, resolution: float) -> None:
    S = shape.project(p)
    d = shape.signed_distance(p)
    assert abs(shape.signed_distance(S)) < 1e-12  # S is on the surface
    assert np.linalg.norm(p - S) == pytest.approx(abs(d), abs=1e-12)  # |p - S| is the distance
    nearest_sample = np.min(np.linalg.norm(samples - p, axis=1))
    assert nearest_sample >= abs(d) - 1e-12  # no surface point is closer than S
    assert nearest_sample <= abs(d) + resolution  # and S is not too far (sampling resolution)
    np.testing.assert_allclose(shape.project(S), S, atol=1e-12)  # projecting is idempotent


@PROPERTY
@given(p=points, name=st.sampled_from(sorted(PRIMITIVES)))
def test_projection_is_the_closest_surface_point(p: np.ndarray, name: str) -> None:
    check_projection(PRIMITIVES[name], SAMPLES[name], p, resolution=3e-3)


@PROPERTY
@given(p=points)
def test_mesh_projection_is_the_closest_surface_point(cup: Mesh, p: np.ndarray) -> None:
    check_projection(cup, CUP_SAMPLES, p, resolution=3e-3)


@PROPERTY
@given(
    p=points,
    name=st.sampled_from(sorted(PRIMITIVES)),
    snap=st.sampled_from(["none", "face", "edge", "corner"]),
)
def test_closest_is_projection_normal_and_distance_at_once(p: np.ndarray, name: str, snap: str) -> None:
    """closest(p) (a box's in one pass) is project(p), normal_at(project(p)) and signed_distance(p), on and
    off the surface, at a box's faces, edges and corners too (the points snapped there), and is physical:
    S on the surface |p − S| = |d| away, its normal a unit vector towards p outside."""
    shape = PRIMITIVES[name]
    if isinstance(shape, Box) and snap != "none":
        h = np.asarray(shape.size) / 2
        k = {"face": 1, "edge": 2, "corner": 3}[snap]
        p = p.copy()
        p[:k] = np.where(p[:k] >= 0.0, 1.0, -1.0) * h[:k]
    S, n, d = shape.closest(p)
    np.testing.assert_array_equal(S, shape.project(p))
    np.testing.assert_array_equal(n, shape.normal_at(shape.project(p)))
    assert d == shape.signed_distance(p)
    assert abs(shape.signed_distance(S)) < 1e-12 and np.linalg.norm(p - S) == pytest.approx(abs(d), abs=1e-12)
    assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
    if d > 1e-9:  # outside, p is on the side the normal points to (at an edge: the faces' mean normal)
        assert float(n @ (p - S)) > 0.0
    many = np.stack([p, S, 0.5 * p])
    S3, n3, d3 = shape.closest(many)
    np.testing.assert_array_equal(S3, shape.project(many))
    np.testing.assert_array_equal(n3, shape.normal_at(shape.project(many)))
    np.testing.assert_array_equal(d3, shape.signed_distance(many))


@PROPERTY
@given(p=points)
def test_mesh_closest_is_projection_normal_and_distance_at_once(cup: Mesh, p: np.ndarray) -> None:
    """A mesh's closest (two triangle queries instead of three) is project, normal_at(project) and
    signed_distance exactly; its hull's vertices are those of the hull of its trimesh."""
    many = np.stack([p, cup.project(p), 0.5 * p])
    S, n, d = cup.closest(many)
    np.testing.assert_array_equal(S, cup.project(many))
    np.testing.assert_array_equal(n, cup.normal_at(cup.project(many)))
    np.testing.assert_array_equal(d, cup.signed_distance(many))
    np.testing.assert_array_equal(cup.hull_vertices_O, cup.as_trimesh().convex_hull.vertices)


def kink_margin(shape: Shape, p: np.ndarray) -> float:
    """Distance-like margin from where the signed distance is not differentiable (test-side geometry)."""
    if isinstance(shape, Sphere):
        return float(np.linalg.norm(p))
    if isinstance(shape, Box):
        q = np.abs(p) - np.asarray(shape.size) / 2
        if q.max() >= 0:  # outside a convex body the distance is smooth
            return float(np.linalg.norm(np.maximum(q, 0)))
        top2 = np.sort(q)[1:]
        return min(float(top2[1] - top2[0]), abs(float(p[np.argmax(q)])))  # nearest face tie, centre plane
    rho = math.hypot(p[0], p[1])
    qs, qc = rho - shape.radius, abs(p[2]) - shape.length / 2
    if qs < 0 and qc < 0:
        return min(abs(qs - qc), rho, abs(p[2]))
    return math.hypot(max(qs, 0), max(qc, 0))


@PROPERTY
@given(p=points, name=st.sampled_from(sorted(PRIMITIVES)))
def test_normal_is_the_gradient_of_signed_distance(p: np.ndarray, name: str) -> None:
    shape = PRIMITIVES[name]
    # sd is C1 but not C2 across Voronoi-region boundaries, so the central difference errs by up to
    # h / (4 |sd|): keep h / margin small
    assume(kink_margin(shape, p) > 1e-3 and abs(shape.signed_distance(p)) > 1e-3)
    h = 1e-8
    grad = np.array(
        [(shape.signed_distance(p + h * e) - shape.signed_distance(p - h * e)) / (2 * h) for e in np.eye(3)]
    )
    n = shape.normal_at(p)
    assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(n, grad, atol=1e-5)


@PROPERTY
@given(p=points, name=st.sampled_from(sorted(PRIMITIVES)))
def test_normals_on_surface_are_unit_and_outward(p: np.ndarray, name: str) -> None:
    shape = PRIMITIVES[name]
    S = shape.project(p)
    n = shape.normal_at(S)
    eps = 1e-5
    assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
    # convex shapes: a step eps along any vector of the normal cone lands exactly eps outside
    assert shape.signed_distance(S + eps * n) == pytest.approx(eps, rel=1e-6)
    assert shape.signed_distance(S - eps * n) < 0.0


@PROPERTY
@given(p=points)
def test_cup_normals_are_outward_and_the_gradient(cup: Mesh, p: np.ndarray) -> None:
    S = cup.project(p)
    n = cup.normal_at(S)
    eps = 1e-5
    assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-12)
    assert cup.signed_distance(S + eps * n) > 0.0
    assert cup.signed_distance(S - eps * n) < 0.0
    # off the surface, where the closest point is inside a face, the normal is the FD gradient
    d = cup.signed_distance(p)
    assume(abs(d) > 1e-3)
    h = 1e-8
    grad = np.array(
        [(cup.signed_distance(p + h * e) - cup.signed_distance(p - h * e)) / (2 * h) for e in np.eye(3)]
    )
    assume(abs(np.linalg.norm(grad) - 1.0) < 1e-3)  # away from the medial axis the gradient has unit norm
    np.testing.assert_allclose(cup.normal_at(p), grad, atol=1e-5)


def test_batched_queries_match_single_point_queries(cup: Mesh) -> None:
    P = np.random.default_rng(1).uniform(-0.06, 0.1, (50, 3))
    for shape in [*PRIMITIVES.values(), cup]:
        d = shape.signed_distance(P)
        assert d.shape == (50,) and not d.flags.writeable
        np.testing.assert_array_equal(d, [shape.signed_distance(p) for p in P])
        np.testing.assert_array_equal(shape.project(P), [shape.project(p) for p in P])
        np.testing.assert_array_equal(shape.normal_at(P), [shape.normal_at(p) for p in P])


# ------------------------------------------------------------------------------------------------
# specific geometry
# ------------------------------------------------------------------------------------------------
def test_box_distances_and_edge_rule() -> None:
    b = Box((0.1, 0.2, 0.3))
    assert b.signed_distance([0.0, 0.0, 0.0]) == pytest.approx(-0.05)  # nearest face is x = ±0.05
    assert b.signed_distance([0.08, 0.13, 0.0]) == pytest.approx(math.hypot(0.03, 0.03))  # off an edge
    np.testing.assert_allclose(b.normal_at([0.05, 0.0, 0.0]), [1, 0, 0])
    np.testing.assert_allclose(b.normal_at([0.05, -0.1, 0.0]), np.array([1, -1, 0]) / math.sqrt(2))
    np.testing.assert_allclose(b.normal_at([-0.05, 0.1, 0.15]), np.array([-1, 1, 1]) / math.sqrt(3))


def test_cylinder_and_sphere_specific_points() -> None:
    np.testing.assert_allclose(CYL.project([0.1, 0.0, 0.0]), [0.025, 0.0, 0.0])
    np.testing.assert_allclose(CYL.project([0.0, 0.0, 0.03]), [0.0, 0.0, 0.04])  # cap 10 mm away, side 25 mm
    np.testing.assert_allclose(CYL.project([0.0, 0.01, 0.01]), [0.0, 0.025, 0.01])  # side 15 mm, cap 30 mm
    assert CYL.signed_distance([0.0, 0.0, 0.0]) == pytest.approx(-0.025)
    np.testing.assert_allclose(CYL.normal_at([0.0, 0.025, 0.04]), np.array([0, 1, 1]) / math.sqrt(2))
    np.testing.assert_allclose(SPHERE.normal_at([0.0, -0.1, 0.0]), [0, -1, 0])
    assert SPHERE.signed_distance([0.0, 0.0, 0.0]) == pytest.approx(-0.03)


def test_cup_is_hollow_and_normals_point_out_of_the_material(cup: Mesh) -> None:
    apothem_in = CUP_R_IN * math.cos(math.pi / CUP_SECTIONS)  # distance from axis to the inner facets
    assert cup.signed_distance([0.0, 0.0, 0.05]) == pytest.approx(apothem_in, abs=1e-6)  # in the cavity
    assert cup.signed_distance([0.0, 0.0, 0.002]) == pytest.approx(-0.002, abs=1e-6)  # in the bottom
    # mid-facet on the inner wall: the normal points towards the axis (out of the material)
    th = math.pi / CUP_SECTIONS
    p_in = np.array([apothem_in * math.cos(th), apothem_in * math.sin(th), 0.05])
    np.testing.assert_allclose(cup.normal_at(p_in), [-math.cos(th), -math.sin(th), 0.0], atol=1e-6)
    p_out = np.array([CUP_R_OUT * math.cos(math.pi / CUP_SECTIONS) * math.cos(th), 0.0, 0.05])
    p_out[1] = p_out[0] * math.tan(th)
    np.testing.assert_allclose(cup.normal_at(p_out), [math.cos(th), math.sin(th), 0.0], atol=1e-6)


def test_mesh_of_a_box_agrees_with_box(box_mesh: Mesh) -> None:
    P = np.random.default_rng(2).uniform(-0.08, 0.08, (400, 3))
    np.testing.assert_allclose(box_mesh.signed_distance(P), BOX.signed_distance(P), atol=1e-12)
    outside = BOX.signed_distance(P) > 1e-6  # the projection is unique outside a convex body
    np.testing.assert_allclose(box_mesh.project(P[outside]), BOX.project(P[outside]), atol=1e-12)
    np.testing.assert_allclose(box_mesh.normal_at(P[outside]), BOX.normal_at(P[outside]), atol=1e-9)
    # points on faces, edges and corners: same normals under the documented averaging rule
    h = np.asarray(BOX.size) / 2
    on = np.array([[h[0], 0.01, -0.005], [0.02, -h[1], 0.0], [0.0, 0.0, h[2]], [h[0], h[1], 0.0], h, -h])
    np.testing.assert_allclose(box_mesh.normal_at(on), BOX.normal_at(on), atol=1e-9)
    assert box_mesh.volume == pytest.approx(BOX.volume, rel=1e-12)
    np.testing.assert_allclose(box_mesh.inertia_O, BOX.inertia_O, rtol=1e-9, atol=1e-15)


def test_mesh_scale_converts_file_units(mesh_dir: Path) -> None:
    m = Mesh(mesh_dir / "box_mm.stl", scale=1e-3)
    assert m.volume == pytest.approx(0.05 * 0.03 * 0.02, rel=1e-9)
    assert m.signed_distance([0.0, 0.0, 0.0]) == pytest.approx(-0.01)
    assert m.bounding_radius == pytest.approx(math.sqrt(0.025**2 + 0.015**2 + 0.01**2))


# ------------------------------------------------------------------------------------------------
# mass properties
# ------------------------------------------------------------------------------------------------
def test_primitive_volumes_and_inertias_match_closed_forms() -> None:
    a, b, c = BOX.size
    assert BOX.volume == pytest.approx(a * b * c)
    np.testing.assert_allclose(
        np.diag(BOX.inertia_O), 0.3 / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    )
    assert SPHERE.volume == pytest.approx(4 / 3 * math.pi * 0.03**3)
    np.testing.assert_allclose(SPHERE.inertia_O, 2 / 5 * 0.2 * 0.03**2 * np.eye(3))
    r, L = CYL.radius, CYL.length
    assert CYL.volume == pytest.approx(math.pi * r * r * L)
    np.testing.assert_allclose(
        np.diag(CYL.inertia_O), 0.25 * np.array([(3 * r * r + L * L) / 12] * 2 + [r * r / 2])
    )
    for s in PRIMITIVES.values():
        np.testing.assert_array_equal(s.com_O, [0, 0, 0])
        I_O = s.inertia_O
        np.testing.assert_allclose(I_O, I_O.T)
        ev = np.linalg.eigvalsh(I_O)
        assert (
            ev.min() > 0 and ev.max() <= ev.sum() - ev.max() + 1e-15
        )  # triangle inequality (Drake checks it)


@pytest.mark.parametrize(
    ("shape", "tess", "rtol"),
    [
        (BOX, trimesh.creation.box(extents=BOX.size), 1e-12),
        (SPHERE, trimesh.creation.icosphere(subdivisions=5, radius=0.03), 2e-3),
        (CYL, trimesh.creation.cylinder(radius=0.025, height=0.08, sections=512), 1e-3),
    ],
    ids=["box", "sphere", "cylinder"],
)
def test_mass_properties_match_trimesh_of_the_same_shape(
    shape: Shape, tess: trimesh.Trimesh, rtol: float
) -> None:
    assert shape.volume == pytest.approx(tess.volume, rel=rtol)
    I_tess = tess.moment_inertia * shape.mass / tess.mass  # trimesh: density 1, about center_mass
    np.testing.assert_allclose(shape.inertia_O, I_tess, rtol=rtol, atol=1e-12 * shape.mass)
    np.testing.assert_allclose(shape.com_O, tess.center_mass, atol=1e-9)


def test_offset_com_shifts_inertia_by_parallel_axis() -> None:
    d = np.array([0.01, -0.02, 0.0])
    b = Box(BOX.size, mass=0.3, com_O=d)
    extra = b.inertia_O - BOX.inertia_O
    # about an axis through com_O, the centroid is at distance |d x e|: I += m (|d|² 1 - d dᵀ)
    np.testing.assert_allclose(extra, 0.3 * (d @ d * np.eye(3) - np.outer(d, d)), atol=1e-15)
    np.testing.assert_allclose(b.com_O, d)


def test_cup_mass_properties_match_solid_of_revolution(cup: Mesh) -> None:
    R, r, H, t, N = CUP_R_OUT, CUP_R_IN, CUP_H, CUP_BOTTOM, CUP_SECTIONS
    # each z-slice is a regular N-gon ring of circumradius rho(z): area (N/2) sin(2pi/N) (rho_out² - rho_in²)
    k = N / 2 * math.sin(2 * math.pi / N)
    volume = k * (R * R * H - r * r * (H - t))
    z_com = 0.5 * (R * R * H * H - r * r * (H * H - t * t)) / (R * R * H - r * r * (H - t))
    assert cup.is_watertight
    assert cup.volume == pytest.approx(volume, rel=1e-7)  # vertices are stored to 9 significant digits
    np.testing.assert_allclose(cup.com_O, [0.0, 0.0, z_com], atol=1e-6)
    I_O = cup.inertia_O
    assert I_O[0, 0] == pytest.approx(I_O[1, 1], rel=1e-6)  # N-fold symmetry about z
    assert cup.bounding_radius == pytest.approx(math.hypot(R, H), rel=1e-5)


# ------------------------------------------------------------------------------------------------
# contacts
# ------------------------------------------------------------------------------------------------
def test_check_contacts_projects_and_returns_normals() -> None:
    p_OC = np.array([[0.0503, 0.01, 0.0], [0.0, -0.0299, 0.005]])
    p_OS, n_O = BOX.check_contacts(p_OC, tol=1e-3, names=["thumb", "index"])
    np.testing.assert_allclose(p_OS, [[0.05, 0.01, 0.0], [0.0, -0.03, 0.005]])
    np.testing.assert_allclose(n_O, [[1, 0, 0], [0, -1, 0]])
    assert not p_OS.flags.writeable and not n_O.flags.writeable


def test_contact_5mm_off_a_face_names_contact_distance_and_tolerance() -> None:
    p_OC = np.array([[0.05, 0.0, 0.0], [0.0, 0.0, 0.025]])  # second is 5 mm above the z = 0.02 face
    with pytest.raises(ObjectError) as err:
        BOX.check_contacts(p_OC, tol=1e-3, names=["thumb", "index"])
    msg = str(err.value)
    assert (
        "contact 1" in msg and "'index'" in msg and "5.0 mm" in msg and "1.0 mm" in msg and "outside" in msg
    )
    assert "contact 0" not in msg
    with pytest.raises(ObjectError, match=r"contact 0 at .* is 5\.0 mm inside"):
        BOX.check_contacts([[0.045, 0.0, 0.0]], tol=1e-3)
    with pytest.raises(ObjectError, match="2 contacts"):
        BOX.check_contacts(p_OC, names=["thumb"])


def test_check_contacts_on_cup(cup: Mesh) -> None:
    p = np.array([[0.0, CUP_R_OUT * math.cos(math.pi / CUP_SECTIONS) + 5e-4, 0.05]])  # facet centre + 0.5 mm
    p_OS, n_O = cup.check_contacts(p)
    assert abs(cup.signed_distance(p_OS[0])) < 1e-12
    np.testing.assert_allclose(n_O[0], [0.0, 1.0, 0.0], atol=1e-9)


# ------------------------------------------------------------------------------------------------
# dicts
# ------------------------------------------------------------------------------------------------
def test_round_trip(cup: Mesh, box_mesh: Mesh) -> None:
    shapes = [*PRIMITIVES.values(), Box((0.1, 0.1, 0.1), mass=0.5, com_O=[0.01, 0, 0]), cup, box_mesh]
    P = np.random.default_rng(3).uniform(-0.05, 0.05, (20, 3))
    for s in shapes:
        d = s.to_dict()
        assert d["shape"] in SHAPES
        back = object_from_dict(d)
        assert back == s and type(back) is type(s)
        assert type(s).from_dict(d) == s
        np.testing.assert_array_equal(back.signed_distance(P), s.signed_distance(P))
        np.testing.assert_array_equal(back.inertia_O, s.inertia_O)
    assert object_from_dict({"shape": "sphere", "size": 0.02}) == Sphere(0.02)
    assert object_from_dict({"shape": "cylinder", "size": [0.01, 0.05], "mass": 0.2}) == Cylinder(
        0.01, 0.05, 0.2
    )
    with pytest.raises(ObjectError, match="'box'"):
        Sphere.from_dict({"shape": "box", "size": [1, 1, 1]})


def test_relative_mesh_path_resolves_against_base_dir_not_cwd(
    mesh_dir: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    write_obj(trimesh.creation.box(extents=(1.0, 1.0, 1.0)), tmp_path / "box.obj")  # decoy in the cwd
    monkeypatch.chdir(tmp_path)
    m = object_from_dict({"shape": "mesh", "file": "box.obj", "mass": 0.3}, base_dir=mesh_dir)
    assert m.file == mesh_dir / "box.obj"
    assert m.volume == pytest.approx(BOX.volume)
    assert object_from_dict({"shape": "mesh", "file": "box.obj"}).volume == pytest.approx(
        1.0
    )  # base_dir None: cwd
    assert object_from_dict({"shape": "mesh", "file": "cup.obj"}, base_dir=ASSETS).is_watertight


def test_non_watertight_mesh_needs_explicit_com(mesh_dir: Path) -> None:
    path = mesh_dir / "holed.obj"
    with pytest.raises(ObjectError, match="not watertight") as err:
        Mesh(path)
    assert str(path) in str(err.value)
    m = Mesh(path, com_O=[0, 0, 0])  # allowed with a given COM; distances still work
    assert m.signed_distance([0.0, 0.0, 0.1]) == pytest.approx(0.075)
    with pytest.raises(ObjectError, match="watertight"):
        _ = m.volume
    with pytest.raises(ObjectError, match="watertight"):
        _ = m.inertia_O


def _garbage(tmp: Path, name: str, content: bytes) -> str:
    (tmp / name).write_bytes(content)
    return str(tmp / name)


BAD = [
    ({"shape": "cone", "size": 0.1}, ["'cone'", "box, sphere, cylinder, mesh"]),
    ({"size": 0.1}, ["None", "box, sphere, cylinder, mesh"]),
    ({"shape": "box", "size": [0.1, 0.2]}, ["[0.1, 0.2]", "3"]),
    ({"shape": "box", "size": "big"}, ["'big'"]),
    ({"shape": "box", "size": [0.1, -0.2, 0.3]}, ["-0.2", "positive"]),
    ({"shape": "box", "size": [0.1, 0.2, float("inf")]}, ["inf"]),
    ({"shape": "box"}, ["size", "[x, y, z]"]),
    ({"shape": "sphere", "size": float("nan")}, ["nan"]),
    ({"shape": "sphere", "size": [0.1, 0.2]}, ["[0.1, 0.2]", "radius"]),
    ({"shape": "sphere", "size": 0.0}, ["0.0"]),
    ({"shape": "cylinder", "size": 0.1}, ["0.1", "[radius, length]"]),
    ({"shape": "cylinder", "size": [0.1, 0]}, ["0", "length"]),
    ({"shape": "box", "size": [0.1, 0.1, 0.1], "mass": 0}, ["0", "mass"]),
    ({"shape": "box", "size": [0.1, 0.1, 0.1], "mass": float("inf")}, ["inf", "mass"]),
    ({"shape": "box", "size": [0.1, 0.1, 0.1], "mass": "heavy"}, ["'heavy'", "mass"]),
    ({"shape": "box", "size": [0.1, 0.1, 0.1], "mass": True}, ["True", "mass"]),
    ({"shape": "box", "size": [0.1, 0.1, 0.1], "com": [0, float("nan"), 0]}, ["nan", "com"]),
    ({"shape": "box", "size": [0.1, 0.1, 0.1], "com": [0, 0]}, ["[0, 0]", "com"]),
    ({"shape": "box", "size": [0.1, 0.1, 0.1], "colour": "red"}, ["colour", "shape, size, mass, com"]),
    ({"shape": "mesh", "file": "cup.obj", "size": 1}, ["size", "shape, file, mass, scale, com"]),
    ({"shape": "mesh"}, ["file"]),
    ({"shape": "mesh", "file": "cup.obj", "scale": -1}, ["-1", "scale"]),
    ({"shape": "mesh", "file": "no_such_mug.obj"}, ["no_such_mug.obj", "does not exist"]),
]


@pytest.mark.parametrize(("d", "fragments"), BAD, ids=[str(i) for i in range(len(BAD))])
def test_bad_dicts_raise_object_error_naming_the_value(d: dict, fragments: list[str]) -> None:
    with pytest.raises(ObjectError) as err:
        object_from_dict(d, base_dir=ASSETS)
    for f in fragments:
        assert f in str(err.value), (f, str(err.value))
    assert isinstance(err.value, HandplanError) and isinstance(err.value, ValueError)


def test_unreadable_and_empty_mesh_files(tmp_path: Path) -> None:
    with pytest.raises(ObjectError, match="cannot read") as err:
        Mesh(_garbage(tmp_path, "thing.xyz", b"\x00\x01garbage"))
    assert "thing.xyz" in str(err.value)
    with pytest.raises(ObjectError, match="no triangles"):
        Mesh(_garbage(tmp_path, "points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n"))
    with pytest.raises(ObjectError, match="does not exist"):
        Mesh(tmp_path)  # a folder
    with pytest.raises(ObjectError, match="12"):
        Mesh(12)


def test_bad_query_arguments() -> None:
    with pytest.raises(ObjectError, match=r"\(2, 2\)"):
        BOX.signed_distance(np.zeros((2, 2)))
    with pytest.raises(ObjectError, match="finite"):
        BOX.project([0.0, float("nan"), 0.0])
    with pytest.raises(ObjectError, match="-0.001"):
        BOX.check_contacts([[0.05, 0, 0]], tol=-1e-3)


def test_pickle_round_trip_keeps_geometry_and_read_only_arrays(cup: Mesh) -> None:
    import pickle

    P = np.random.default_rng(4).uniform(-0.06, 0.1, (10, 3))
    for s in [*PRIMITIVES.values(), cup]:
        t = pickle.loads(pickle.dumps(s))  # what Dask does to send an object to a worker
        assert t == s and not t.com_O.flags.writeable
        np.testing.assert_array_equal(t.signed_distance(P), s.signed_distance(P))
