"""report.html: every section, the tables equal the result, the V map's minimum is the theorem's attitude."""

from __future__ import annotations

import html
import math
import re

import numpy as np
import pytest
from viewer_results import allegro_box_result

from handplan.core import statics
from handplan.results import PlanResult
from handplan.review.report import attitude_cost_map, contact_table, report_html, write_outputs, write_report

SECTIONS = ("summary", "forces", "torques", "attitude-map", "scene")
GRID_STEP = math.radians(2.0)  # the map's default spacing in both angles


@pytest.fixture(scope="module")
def result():
    return allegro_box_result()


@pytest.fixture(scope="module")
def page(result):
    return report_html(result)


def _angle(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))


def test_every_section_is_there_and_self_contained(result, page):
    for s in SECTIONS:
        assert f'<section id="{s}">' in page, s
    assert html.escape(result.status) in page and "V* = (m g)²/n" in page
    assert page.count("data:image/png;base64,") >= 2  # torque chart and V map, inline
    # the scene rides along in srcdoc, with meshcat's viewer inlined; nothing is fetched from elsewhere
    assert 'srcdoc="' in page and "MeshCat.Viewer" in html.unescape(page)
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page, re.I)


def test_torque_table_equals_the_results_torques(result, page):
    rows = dict(re.findall(r'<tr data-joint="([^"]+)" data-torque="([^"]+)"', page))
    assert {html.unescape(k): float(v) for k, v in rows.items()} == result.torques
    use = result.torque_usage
    for j in result.torques:
        assert abs(result.torques[j]) / result.effort_limits[j] == pytest.approx(use[j])


def test_contact_table_decomposes_the_forces_in_O(result):
    rows = contact_table(result)
    R_WO = np.asarray(result.X_WO)[:3, :3]
    assert [r["finger"] for r in rows] == list(result.fingers)
    f_sum = np.zeros(3)
    for r, f_W, n in zip(rows, np.asarray(result.forces_W), np.asarray(result.normals_O), strict=True):
        f_O = np.linalg.solve(R_WO, f_W)
        np.testing.assert_allclose(r["f_O"], f_O, atol=1e-12)
        # f = −f_n n + t with t ⟂ n, |t| = f_t
        t = f_O + r["f_n"] * n
        assert t @ n == pytest.approx(0.0, abs=1e-12) and np.linalg.norm(t) == pytest.approx(
            r["f_t"], abs=1e-12
        )
        assert r["norm"] == pytest.approx(math.hypot(r["f_n"], r["f_t"]))
        f_sum += f_O
    # equilibrium: the contact forces carry the weight, −m g ĝ
    weight = result.object["mass"] * statics.DEFAULT_GRAVITY
    np.testing.assert_allclose(f_sum, -weight * np.asarray(result.gravity_dir_O), atol=1e-3 * weight)


def test_cost_map_minimum_is_the_theorems_attitude(result):
    cm = attitude_cost_map(result)
    assert cm.V.shape == (len(cm.polar), len(cm.azimuth))
    assert np.isfinite(cm.V).all()  # three non-collinear contacts balance every attitude
    # V* is a lower bound everywhere, attained (to grid accuracy) at the grid's minimum
    assert np.nanmin(cm.V) >= cm.min_cost * (1 - 1e-9)
    assert np.nanmin(cm.V) == pytest.approx(cm.min_cost, rel=1e-3)
    g_grid = statics.gravity_dir_from_angles(**cm.argmin_angles)
    g_star = np.asarray(result.theorem_gravity_dir_O)
    # with pulling allowed V(ĝ) = V(−ĝ), so the grid may find the antipode; either is within a grid cell
    assert min(_angle(g_grid, g_star), _angle(g_grid, -g_star)) <= GRID_STEP * math.sqrt(2)
    assert cm.min_cost == pytest.approx(result.min_cost, rel=1e-9)


def test_two_contacts_leave_most_attitudes_blank():
    p = np.array([[0.03, 0.0, 0.01], [-0.03, 0.0, 0.01]])
    grasp = statics.Grasp(p, mass=0.1)
    g = statics.theorem_gravity_dir(grasp)
    r = PlanResult(
        status="ok",
        contacts_O=p,
        com_O=[0, 0, 0],
        object={"shape": "box", "size": [0.06] * 3, "mass": 0.1},
        gravity_dir_O=list(g),
        theorem_gravity_dir_O=list(g),
        min_cost=grasp.min_cost,
        cost=grasp.min_cost,
    )
    cm = attitude_cost_map(r)
    finite = np.isfinite(cm.V)
    assert 0 < finite.mean() < 0.1  # only the plane through the COM and both contacts is balanced
    page = report_html(r, scene=False)
    assert '<section id="attitude-map">' in page and 'id="attitude-map-img"' in page


def test_2d_grasp_gets_a_curve_whose_minimum_is_the_theorem():
    p = np.array([[0.04, -0.01], [-0.02, -0.03], [-0.01, 0.03]]) + [0.0, -0.02]
    grasp = statics.Grasp(p, mass=0.3)
    g = statics.theorem_gravity_dir(grasp)
    r = PlanResult(
        status="ok",
        contacts_O=p,
        com_O=[0, 0],
        object={"mass": 0.3},
        gravity_dir_O=list(g),
        theorem_gravity_dir_O=list(g),
        min_cost=grasp.min_cost,
        cost=grasp.min_cost,
    )
    cm = attitude_cost_map(r)
    assert cm.V.ndim == 1 and cm.polar.size == 0
    th = cm.argmin_angles["theta"]
    th_star = statics.paper_angles(g)["theta"]
    d = min(
        abs(math.remainder(th - th_star, 2 * math.pi)),
        abs(math.remainder(th - th_star - math.pi, 2 * math.pi)),
    )
    assert d <= cm.azimuth[1] - cm.azimuth[0]
    assert 'id="attitude-map-img"' in report_html(r, scene=False)


def test_write_report_writes_one_file(result, tmp_path):
    out = write_report(result, tmp_path / "sub" / "report.html")
    assert out.is_file() and list(out.parent.iterdir()) == [out]
    assert '<section id="scene">' in out.read_text()


def test_write_outputs_never_leaves_a_result_beside_pages_it_did_not_write(result, tmp_path):
    out = tmp_path / "out"
    assert {p.name for p in write_outputs(result, out)} == {"result.json", "scene.html", "report.html"}
    (out / "report.html").unlink()
    (out / "report.html").mkdir()  # this time the report cannot be written
    with pytest.raises(OSError):
        write_outputs(result, out)
    # result.json comes last: a run that failed part-way shows none, not the earlier run's "ok"
    assert not (out / "result.json").exists()
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]  # no temporary files left


def test_simulation_section_lists_every_test_with_its_verdict_and_drift(result):
    from handplan.physics import simulate

    sim = simulate(result, ["hold", "gravity6"], mu=0.8, duration_s=0.05)  # the theorem's plan, some friction
    page = report_html(result, scene=False, simulation=sim)
    assert '<section id="simulation">' in page and '<section id="simulation">' not in report_html(
        result, scene=False
    )
    section = page.split('<section id="simulation">')[1].split("</section>")[0]
    for t in sim.tests:
        row = section.split(f'data-test="{t.label}"')[1].split("</tr>")[0]
        assert ("pass" if t.passed else "FAIL") in row and f"{t.drift_mm:.3g}" in row
    assert section.count("data:image/png;base64,") == 1  # the drift plot
