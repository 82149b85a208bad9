"""search(): every grasp it returns re-verified from scratch; regions respected; nothing found is an answer.

Independent checks (not handplan's code paths): fingertip positions by a Pinocchio model built here from the
result's URDF; the object's equilibrium from forces_W and its weight; pushing forces inside the cones;
torques τ = g(q) + Σ Jᵀf recomputed with Drake's own plant of the same URDF; region membership computed
here from the job-file regions with plain numpy; contacts on the surface by the box's closed form. Test
objects are made here with trimesh.creation and written to temporary OBJ/STL files.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yaml
from penetration import PENETRATION_TOLERANCE_M, floor_distances
from reference_torques import drake_torques

from handplan.core.regions import admissible, region_from_dict, regions_from_list
from handplan.errors import HandplanError, JobError, ObjectError
from handplan.robot.hands import hand_names, load_hand
from handplan.run.jobs import PlanOptions
from handplan.run.planner import plan
from handplan.run.search import NO_GRASP, read_grasps, search, search_job
from handplan.run.search_jobs import load_search_job, search_job_from_dict

BOX = {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}
MU = 0.8
SMALL = {"top": 3}  # the default 20000 configurations: enough for three grasps with the default margins
G = 9.81


# ---------------------------------------------------------------------------------------- independent checks
def _in_region(p: np.ndarray, region: dict) -> bool:
    """Membership computed here from the job-file form (not handplan.core.regions)."""
    ((kind, v),) = region.items()
    if kind == "box":
        lo, hi = np.asarray(v[0]), np.asarray(v[1])
        return bool(np.all(p >= lo - 1e-9) and np.all(p <= hi + 1e-9))
    if kind == "sphere":
        return bool(np.linalg.norm(p - np.asarray(v["center"])) <= v["radius"] + 1e-9)
    n = np.asarray(v["normal"], dtype=float)
    return bool(p @ n / np.linalg.norm(n) >= v["offset"] / np.linalg.norm(n) - 1e-9)


def _pinocchio_tips_W(result) -> np.ndarray:
    import pinocchio as pin

    hand = load_hand(result.hand)
    model = pin.buildModelFromUrdf(result.hand_urdf)
    data = model.createData()
    q = pin.neutral(model)
    for name, value in result.q.items():
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    X_WB = np.asarray(result.X_WB)
    return np.array(
        [
            X_WB[:3, :3] @ data.oMf[model.getFrameId(hand.tip_frames[f])].translation + X_WB[:3, 3]
            for f in result.fingers
        ]
    )


def verify(result, mass: float, mu: float, allowed=(), forbidden=()) -> None:
    """Assert the physics of one returned grasp."""
    assert result.status == "ok", result.reason
    assert result.ik.success and result.ik.collision_checked
    X_WO = np.asarray(result.X_WO)
    R_WO, p_WO = X_WO[:3, :3], X_WO[:3, 3]
    p_O, n_O = np.asarray(result.contacts_O), np.asarray(result.normals_O)
    # fingertips on the contacts, by forward kinematics
    targets_W = (p_O + result.tip_radius * n_O) @ R_WO.T + p_WO
    assert np.linalg.norm(_pinocchio_tips_W(result) - targets_W, axis=1).max() < 2e-4
    # gravity along the chosen direction
    assert np.arccos(np.clip(-(R_WO @ np.asarray(result.gravity_dir_O))[2], -1, 1)) < 1e-3
    # equilibrium about the COM
    f_W = np.asarray(result.forces_W)
    p_WC = p_O @ R_WO.T + p_WO
    com_W = R_WO @ np.asarray(result.com_O) + p_WO
    assert np.allclose(f_W.sum(axis=0) + [0.0, 0.0, -G * mass], 0.0, atol=1e-6)
    assert np.allclose(np.cross(p_WC - com_W, f_W).sum(axis=0), 0.0, atol=1e-6)
    # each finger pushes, inside its cone
    n_W = n_O @ R_WO.T
    fn = -(f_W * n_W).sum(axis=1)
    ft = np.linalg.norm(f_W + fn[:, None] * n_W, axis=1)
    assert (fn >= -1e-7).all(), fn
    assert (ft <= mu * fn + 1e-6).all(), (ft, fn)
    assert result.mu == pytest.approx(mu)
    # torques τ = g(q) + Σ Jᵀ f by Drake, within the limits
    tau = drake_torques(result)
    for j, t in result.torques.items():
        assert tau[j] == pytest.approx(t, abs=1e-7), j
        assert abs(t) <= result.effort_limits[j] + 1e-12
    # regions
    for p in p_O:
        assert not any(_in_region(p, r) for r in forbidden), (p, forbidden)
        if allowed:
            assert any(_in_region(p, r) for r in allowed), (p, allowed)
    # above the floor a fixed base stands on (coal's half space against the URDF's geometry)
    floor = load_hand(result.hand).floor
    if floor is not None:
        d_hand, link, d_obj = floor_distances(result, floor)
        assert d_hand >= -PENETRATION_TOLERANCE_M, (link, d_hand)
        assert d_obj is None or d_obj >= -PENETRATION_TOLERANCE_M, d_obj


def _on_box(p: np.ndarray, size) -> float:
    """Distance of a point from the box surface (closed form)."""
    q = np.abs(p) - 0.5 * np.asarray(size)
    return float(np.linalg.norm(np.maximum(q, 0.0)) + min(q.max(), 0.0))


# ------------------------------------------------------------------------------------------------ searches
@pytest.fixture(scope="module")
def allegro_box():
    return search("allegro_right", BOX, mu=MU, seed=0, **SMALL)


def test_allegro_box_grasps_are_verified_from_scratch(allegro_box):
    assert allegro_box.status == "ok", allegro_box.reason
    assert len(allegro_box.grasps) == SMALL["top"]
    for g in allegro_box.grasps:
        verify(g.result, BOX["mass"], MU)
        for p in g.result.contacts_O:
            assert abs(_on_box(np.asarray(p), BOX["size"])) < 1e-9


def test_grasps_are_ranked_by_epsilon_and_differ(allegro_box):
    eps = [g.epsilon for g in allegro_box.grasps]
    assert [g.rank for g in allegro_box.grasps] == list(range(1, len(eps) + 1))
    assert eps == sorted(eps, reverse=True)
    results = allegro_box.results
    for a in range(len(results)):
        for b in range(a):
            dc = np.linalg.norm(np.subtract(results[a].contacts_O, results[b].contacts_O), axis=1).max()
            dq = max(abs(results[a].q[j] - results[b].q[j]) for j in results[a].q)
            assert dc >= 0.01 or dq >= 0.25


def test_force_closure_candidates_first_give_better_grasps():
    """closure_first (the default) against the ε estimate's order alone, same seed.

    Without the disturbance margin: with it, the search screens out grasps resting on the fingers (they
    resist no sideways push) and both orders end with grasps in force closure.
    """
    options = PlanOptions(ik_restarts=2, disturbance_weights=0.0)
    first = search("allegro_right", BOX, mu=MU, seed=0, options=options, **SMALL)
    plain = search("allegro_right", BOX, mu=MU, seed=0, closure_first=False, options=options, **SMALL)
    assert first.status == "ok" and plain.status == "ok"

    def closure(r):
        return sum(g.force_closure for g in r.grasps), max(g.epsilon for g in r.grasps)

    (n_first, best_first), (n_plain, best_plain) = closure(first), closure(plain)
    assert n_first == len(first.grasps)  # the cube has enough closure candidates: every grasp is one
    assert n_first >= n_plain and best_first >= best_plain
    for g in first.grasps:  # a grasp in force closure has ε > 0, the others exactly 0
        assert (g.epsilon > 0) == g.force_closure


def test_the_same_seed_gives_the_same_grasps(allegro_box):
    again = search("allegro_right", BOX, mu=MU, seed=0, **SMALL)
    assert len(again.grasps) == len(allegro_box.grasps)
    for a, b in zip(again.grasps, allegro_box.grasps, strict=True):
        assert np.array_equal(a.result.contacts_O, b.result.contacts_O)
        assert a.result.q == b.result.q
        assert a.epsilon == b.epsilon


def test_a_forbidden_region_moves_the_grasps(allegro_box):
    """Forbid the half-space that holds the best grasp's thumb: no contact lands there, the best grasp goes."""
    best = allegro_box.grasps[0].result
    thumb = np.asarray(best.contacts_O[best.fingers.index("thumb")])
    axis = int(np.argmax(np.abs(thumb)))  # the face the thumb touches
    normal = [0.0, 0.0, 0.0]
    normal[axis] = float(np.sign(thumb[axis]))
    forbidden = [{"halfspace": {"normal": normal, "offset": 0.02}}]  # the slab within 1 cm of that face
    assert _in_region(thumb, forbidden[0])
    moved = search(
        "allegro_right", BOX, mu=MU, seed=0, forbidden=regions_from_list(forbidden, "forbidden"), **SMALL
    )
    assert moved.status == "ok", moved.reason
    for g in moved.grasps:
        verify(g.result, BOX["mass"], MU, forbidden=forbidden)
    assert not any(np.array_equal(g.result.contacts_O, best.contacts_O) for g in moved.grasps)
    assert moved.to_dict()["forbidden"] == [region_from_dict(forbidden[0]).to_dict()]


def test_an_allowed_region_holds_every_contact():
    """Allowed: the lower half of the cube (z ≤ 0.005) only."""
    allowed = [{"halfspace": {"normal": [0.0, 0.0, -1.0], "offset": -0.005}}]
    r = search("allegro_right", BOX, mu=MU, seed=1, allowed=regions_from_list(allowed, "allowed"), **SMALL)
    assert r.status == "ok", r.reason
    for g in r.grasps:
        verify(g.result, BOX["mass"], MU, allowed=allowed)


@pytest.mark.parametrize(
    ("allowed", "forbidden"),
    [
        ([{"sphere": {"center": [1.0, 1.0, 1.0], "radius": 0.05}}], []),  # allowed nowhere near the object
        ([], [{"box": [[-0.1, -0.1, -0.1], [0.1, 0.1, 0.1]]}]),  # the whole object forbidden
    ],
    ids=["allowed-far-away", "all-forbidden"],
)
def test_regions_that_exclude_every_point_give_the_no_grasp_answer(allowed, forbidden):
    r = search(
        "allegro_right",
        BOX,
        mu=MU,
        allowed=regions_from_list(allowed, "allowed"),
        forbidden=regions_from_list(forbidden, "forbidden"),
        **SMALL,
    )
    assert r.status == NO_GRASP and not r.ok and r.grasps == ()
    assert "regions" in r.reason and ("allowed" in r.reason or "forbidden" in r.reason)
    assert r.funnel["in_regions"] == 0 and r.funnel["clean_contacts"] > 0


def test_an_object_out_of_reach_gives_the_no_grasp_answer_naming_reach():
    """The TriFinger's object fixed 2 m above its arena: no finger reaches it."""
    r = search(
        "trifinger",
        EXAMPLES["trifinger"][0],
        mu=1.0,
        options=PlanOptions(object_position=(0.0, 0.0, 2.0)),
        **SMALL,
    )
    assert r.status == NO_GRASP
    assert "reach" in r.reason and r.funnel["touching"] == 0


def test_joints_too_weak_for_any_grasp_give_the_no_grasp_answer_naming_torque():
    """Effort limits a thousandth of the Allegro's: no candidate's sampled configuration holds the cube
    within them (the hand's own weight alone exceeds them), so none is planned and the reason says torque."""
    hand = load_hand("allegro_right")
    weak = {j: 1e-3 * hand.effort_limit(j) for j in hand.joint_names}
    r = search("allegro_right", BOX, mu=MU, options=PlanOptions(effort_limits=weak), **SMALL)
    assert r.status == NO_GRASP and r.grasps == ()
    assert "torque" in r.reason and r.funnel.get("torque_screen", 0) > 0
    assert r.funnel.get("planned", 0) == 0, r.funnel


def test_trifinger_grasps_stay_above_the_arena_floor():
    """Two TriFinger fingers on a 5 cm cube, the third idle: the object's position is the IK's to choose,
    and once it chose one 17.5 mm through the arena floor (z = 0) while the idle finger hung 46.5 mm
    into it. Every grasp (verify: coal against the floor) is above it; an object fixed below it is no plan."""
    obj = {"shape": "box", "size": [0.05, 0.05, 0.05], "mass": 0.05}
    r = search("trifinger", obj, mu=1.0, top=4, seed=54, fingers=["finger0", "finger120"])
    assert r.status == "ok" and len(r.grasps) == 4, r.reason
    for g in r.grasps:
        verify(g.result, obj["mass"], 1.0)
    best = r.grasps[0].result
    contacts = dict(zip(best.fingers, np.asarray(best.contacts_O).tolist(), strict=True))
    low = PlanOptions(object_position=(0.0, 0.0, 0.01), ik_restarts=1)  # the cube's centre 1 cm up
    sunk = plan("trifinger", obj, contacts, mu=1.0, options=low)
    assert sunk.status == "ik_failed" and "floor" in sunk.reason, (sunk.status, sunk.reason)


def test_a_fixed_object_position_is_kept():
    where = (0.0, 0.0, 0.1)
    obj, mu = EXAMPLES["trifinger"]
    r = search("trifinger", obj, mu=mu, options=PlanOptions(object_position=where, ik_restarts=2), **SMALL)
    assert r.status == "ok", r.reason
    for g in r.grasps:
        verify(g.result, obj["mass"], mu)
        assert np.allclose(np.asarray(g.result.X_WO)[:3, 3], where, atol=1e-6)


# each registered hand's example object (examples/jobs) and friction
EXAMPLES = {
    "allegro_right": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}, 0.8),
    "panda": ({"shape": "box", "size": [0.04, 0.04, 0.10], "mass": 0.3}, 0.8),
    "trifinger": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.05}, 1.0),
    "ur5_allegro": ({"shape": "box", "size": [0.05, 0.10, 0.06], "mass": 0.15}, 0.8),
    "allegro_left": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}, 0.8),
    "dex3_left": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.1}, 0.8),
    "dex3_right": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.1}, 0.8),
    "g1_dex3_right": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.1}, 0.8),
    # default fingers thumb, index, middle (robot/mobility: its five one-joint fingers fix 15 tip
    # coordinates with 12 degrees of freedom, and every candidate of all five failed IK)
    "ability_left": ({"shape": "box", "size": [0.03, 0.03, 0.03], "mass": 0.05}, 0.8),
}


def test_every_registered_hand_has_an_example():
    assert set(EXAMPLES) == set(hand_names())


@pytest.mark.parametrize("hand", sorted(EXAMPLES))
def test_every_hand_finds_verified_grasps_on_its_example_object(hand):
    obj, mu = EXAMPLES[hand]
    r = search(hand, obj, mu=mu, seed=0, top=3)
    assert r.status == "ok", r.reason
    assert len(r.grasps) == 3, r.reason
    for g in r.grasps:
        verify(g.result, obj["mass"], mu)
        for p in g.result.contacts_O:
            assert abs(_on_box(np.asarray(p), obj["size"])) < 1e-9


# the search example jobs (examples/jobs/search_*.yaml), one or more per registered hand
SEARCH_JOBS = sorted((Path(__file__).resolve().parent.parent / "examples" / "jobs").glob("search_*.yaml"))


def test_every_registered_hand_has_a_search_example_job():
    assert {yaml.safe_load(p.read_text())["hand"] for p in SEARCH_JOBS} == set(hand_names())


@pytest.mark.parametrize("path", SEARCH_JOBS, ids=lambda p: p.stem)
def test_every_search_example_job_finds_verified_grasps_inside_its_regions(path):
    """Two grasps of each example (its own object, friction and regions, read here from the YAML)."""
    spec = yaml.safe_load(path.read_text())
    r = search_job(load_search_job(path).with_settings(top=2))
    assert r.status == "ok" and len(r.grasps) == 2, r.reason
    for g in r.grasps:
        verify(
            g.result,
            spec["object"]["mass"],
            spec["friction"],
            allowed=spec.get("allowed", ()),
            forbidden=spec.get("forbidden", ()),
        )


# -------------------------------------------------------------------------------------------------- meshes
@pytest.fixture(scope="module")
def mesh_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("meshes")
    cyl = trimesh.creation.cylinder(radius=0.03, height=0.08, sections=32)  # convex
    ring = trimesh.creation.annulus(r_min=0.015, r_max=0.035, height=0.05, sections=32)  # not convex
    open_box = trimesh.creation.box(extents=[0.06, 0.06, 0.06])
    open_box.update_faces(np.arange(len(open_box.faces)) >= 2)  # one face (two triangles) removed
    paths = {
        "cylinder": folder / "cylinder.stl",
        "ring": folder / "ring.obj",
        "open_box": folder / "open.stl",
    }
    cyl.export(paths["cylinder"])
    ring.export(paths["ring"])
    open_box.export(paths["open_box"])
    assert cyl.is_convex and not ring.is_convex and ring.is_watertight and not open_box.is_watertight
    return paths


@pytest.mark.parametrize("name", ["cylinder", "ring"])
def test_mesh_grasps_are_verified(mesh_files, name):
    obj = {"shape": "mesh", "file": str(mesh_files[name]), "mass": 0.15}
    r = search("allegro_right", obj, mu=MU, seed=0, configurations=8000, top=2)
    assert r.status == "ok", r.reason
    for g in r.grasps:
        verify(g.result, obj["mass"], MU)
        if name == "ring":  # contacts on the outside (the convex hull), never in the hole
            rho = np.linalg.norm(np.asarray(g.result.contacts_O)[:, :2], axis=1)
            z = np.abs(np.asarray(g.result.contacts_O)[:, 2])
            assert np.all((rho > 0.034) | (z > 0.0249)), (rho, z)


@pytest.mark.parametrize("hand", ["trifinger", "allegro_right"])
def test_a_mesh_whose_origin_lies_off_its_body_is_searched_like_the_centred_one(tmp_path, hand):
    """A 5 × 4 × 3 cm box mesh whose file origin is 15 cm from its body: the TriFinger's candidates once looked
    for fingertips about the origin (none there: "reach") and took 32 s to say so. Its grasps are verified
    (the contacts on the offset faces) like the centred mesh's."""
    offset = np.array([0.12, -0.08, 0.05])
    box = trimesh.creation.box(extents=[0.05, 0.04, 0.03])
    box.apply_translation(offset)
    path = tmp_path / "offset_box.obj"
    box.export(path)
    obj = {"shape": "mesh", "file": str(path), "mass": 0.05}
    r = search(hand, obj, mu=0.9, seed=3, top=2)
    assert r.status == "ok" and r.grasps, r.reason
    for g in r.grasps:
        verify(g.result, obj["mass"], 0.9)
        on = [abs(_on_box(c - offset, [0.05, 0.04, 0.03])) for c in np.asarray(g.result.contacts_O)]
        assert max(on) < 1e-6, on


def test_a_mesh_that_is_not_watertight_is_refused_without_com_and_searched_with_it(mesh_files):
    obj = {"shape": "mesh", "file": str(mesh_files["open_box"]), "mass": 0.15}
    with pytest.raises(ObjectError, match="watertight"):
        search("allegro_right", obj, mu=MU, **SMALL)
    r = search("allegro_right", dict(obj, com=[0.0, 0.0, 0.0]), mu=MU, seed=0, configurations=8000, top=1)
    assert r.status == "ok", r.reason
    verify(r.grasps[0].result, obj["mass"], MU)


# ------------------------------------------------------------------------------------------- job and CLI
def test_search_job_validation_names_the_key():
    base = {"hand": "allegro_right", "object": BOX}
    with pytest.raises(JobError, match="no contacts"):
        search_job_from_dict(dict(base, contacts={"thumb": [0.03, 0, 0]}))
    with pytest.raises(JobError, match="unknown key"):
        search_job_from_dict(dict(base, region=[]))
    with pytest.raises(JobError, match=r"allowed\[0\].*lower corner"):
        search_job_from_dict(dict(base, allowed=[{"box": [[0.1, 0, 0], [0, 0.1, 0.1]]}]))
    with pytest.raises(JobError, match=r"forbidden\[1\].*radius"):
        search_job_from_dict(
            dict(
                base,
                forbidden=[
                    {"sphere": {"center": [0, 0, 0], "radius": 1}},
                    {"sphere": {"center": [0, 0, 0], "radius": 0}},
                ],
            )
        )
    with pytest.raises(JobError, match="non-zero"):
        search_job_from_dict(dict(base, allowed=[{"halfspace": {"normal": [0, 0, 0], "offset": 0}}]))
    with pytest.raises(JobError, match="unknown region kind"):
        search_job_from_dict(dict(base, allowed=[{"cone": {}}]))
    with pytest.raises(JobError, match="search.top"):
        search_job_from_dict(dict(base, search={"top": 0}))
    with pytest.raises(JobError, match="search.closure_first must be true or false"):
        search_job_from_dict(dict(base, search={"closure_first": 1}))
    with pytest.raises(JobError, match="friction"):
        search_job_from_dict(dict(base, friction=float("nan")))
    job = search_job_from_dict(dict(base, fingers=["thumb", "index"], search={"top": 2}))
    assert job.fingers == ("thumb", "index") and job.settings == {"top": 2}
    with pytest.raises(HandplanError, match="pinky"):
        search_job(search_job_from_dict(dict(base, fingers=["thumb", "pinky"])))


def test_regions_membership_closed_forms():
    p = np.array([[0.0, 0.0, 0.03], [0.0, 0.0, -0.03], [0.05, 0.0, 0.0]])
    top = region_from_dict({"halfspace": {"normal": [0, 0, 2], "offset": 0.04}})  # z ≥ 0.02
    ball = region_from_dict({"sphere": {"center": [0.05, 0, 0], "radius": 0.001}})
    box = region_from_dict({"box": [[-0.01, -0.01, -0.04], [0.01, 0.01, -0.02]]})
    assert top.contains(p).tolist() == [True, False, False]
    assert ball.contains(p).tolist() == [False, False, True]
    assert box.contains(p).tolist() == [False, True, False]
    assert admissible(p, (top, box), ()).tolist() == [True, True, False]
    assert admissible(p, (), (top,)).tolist() == [False, True, True]
    assert admissible(p, (top, ball), (ball,)).tolist() == [True, False, False]


def _cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "handplan", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def test_cli_search_writes_the_grasps_and_pages(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(
        "hand: allegro_right\nobject: {shape: box, size: [0.06, 0.06, 0.06], mass: 0.2}\nfriction: 0.8\n"
        "search: {configurations: 8000}\n"
    )
    out = tmp_path / "out"
    p = _cli("search", job, "--out", out, "--top", 2, "--seed", 0)
    assert p.returncode == 0, p.stderr
    assert "handplan search" in p.stderr  # the progress bar
    grasps = read_grasps(out / "grasps.jsonl")
    assert [g.rank for g in grasps] == [1, 2]
    for g in grasps:
        verify(g.result, 0.2, 0.8)
        assert (out / f"grasp_{g.rank:02d}" / "scene.html").stat().st_size > 1000
        assert (out / f"grasp_{g.rank:02d}" / "report.html").exists()
        assert json.loads((out / f"grasp_{g.rank:02d}" / "result.json").read_text())["status"] == "ok"
    page = (out / "overview.html").read_text()
    assert "grasp_01/scene.html" in page and "grasp_02/report.html" in page
    summary = json.loads((out / "search.json").read_text())
    assert summary["status"] == "ok" and summary["found"] == 2 and summary["seed"] == 0
    same = search_job(load_search_job(job).with_settings(top=2, seed=0))
    assert [g.result.contacts_O for g in same.grasps] == [g.result.contacts_O for g in grasps]


def test_cli_no_grasp_exits_3_and_bad_input_exits_2(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(
        "hand: allegro_right\nobject: {shape: box, size: [0.06, 0.06, 0.06], mass: 0.2}\nfriction: 0.8\n"
        "allowed: [{sphere: {center: [1, 1, 1], radius: 0.01}}]\nsearch: {configurations: 2000}\n"
    )
    out = tmp_path / "out"
    p = _cli("search", job, "--out", out)
    assert p.returncode == 3, p.stderr
    assert "no grasp" in p.stdout and "regions" in p.stdout
    summary = json.loads((out / "search.json").read_text())
    assert summary["status"] == "no_grasp" and "regions" in summary["reason"]
    assert (out / "grasps.jsonl").read_text() == ""
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "hand: allegro_right\nobject: {shape: box, size: [0.06, 0.06, 0.06]}\ncontacts: {thumb: [0.03, 0, 0]}\n"
    )
    p = _cli("search", bad, "--out", tmp_path / "bad")
    assert p.returncode == 2 and "Traceback" not in p.stderr and "no contacts" in p.stderr
    p = _cli("search", job, "--out", job)  # --out an existing file
    assert p.returncode == 2 and "is a file" in p.stderr


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_candidate_alignment_is_the_least_squares_rotation(k: int) -> None:
    """The candidates' cap alignment (batched Kabsch) is a proper rotation with scipy's least-squares cost
    (Rotation.align_vectors, one pair at a time); the fit's 3×3 solve is numpy's."""
    from scipy.spatial.transform import Rotation

    from handplan.robot.candidates import _facing_rotations, _solve3

    rng = np.random.default_rng(k)
    a, b = rng.normal(size=(200, k, 3)), rng.normal(size=(200, k, 3))
    a /= np.linalg.norm(a, axis=2, keepdims=True)
    b /= np.linalg.norm(b, axis=2, keepdims=True)
    R = _facing_rotations(a, b)
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    for m in range(len(a)):
        cost = float(((a[m] @ R[m].T - b[m]) ** 2).sum())
        ref, _ = Rotation.align_vectors(b[m], a[m])  # ref maps a onto b
        assert cost <= float(((ref.apply(a[m]) - b[m]) ** 2).sum()) + 1e-9
    A = rng.normal(size=(200, 3, 3))
    A = A @ A.transpose(0, 2, 1) + 1e-3 * np.eye(3)
    y = rng.normal(size=(200, 3))
    np.testing.assert_allclose(_solve3(A, y), np.linalg.solve(A, y[..., None])[..., 0], rtol=1e-9, atol=1e-12)
