"""``--simulate``: plans, batches and searches whose grasps are checked in Drake (handplan.run.simulated).

Real parts throughout: the example jobs, the planner, Drake's simulation, a spawn worker pool, the search.
A plan whose object leaves the hand in simulation is not ok (status simulation_failed, exit 3); the
simulation is stored with the result, and a batch neither loses nor duplicates a simulated result.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest

from handplan.errors import JobError, SimulationError
from handplan.physics import SimulationResult, simulate
from handplan.physics.plant import get_sim_plant
from handplan.physics.runner import Case, constant, run
from handplan.results import OK, SIMULATION_FAILED, PlanResult, read_result
from handplan.robot.hands import load_hand
from handplan.robot.objects import object_from_dict
from handplan.run.batch import read_results, run_batch
from handplan.run.cli import EXIT_INVALID, EXIT_OK, EXIT_PLAN_FAILED, main
from handplan.run.jobs import job_from_dict, load_job
from handplan.run.planner import plan_job
from handplan.run.search import read_grasps, search
from handplan.run.simulated import parse_tests, simulate_plan

ROOT = Path(__file__).resolve().parents[1]
JOBS = ROOT / "examples" / "jobs"
FIRST_MS_TOL_WEIGHTS = 0.25  # after the first 1 ms step each finger's force is within this of commanded [m g]


@functools.cache
def planned(job: str) -> PlanResult:
    result = plan_job(load_job(JOBS / f"{job}.yaml"))
    assert result.ok, result.reason
    return result


# --------------------------------------------------------------------------------------- the start state
def test_the_contacts_carry_their_commanded_forces_from_the_first_step():
    """The tips start pressed in by their commanded forces: no finger starts at zero force (touching only,
    the thumb of the Allegro cube carried nothing for the first steps)."""
    result = planned("allegro_box")
    hand = load_hand(result.hand)
    sp = get_sim_plant(
        hand, object_from_dict(result.object), result.mu, result.effort_limits, fingers=result.fingers
    )
    case = Case(result, hand, sp, result.mu)
    g_S = case.gravity_S(np.array([0.0, 0.0, -1.0]))
    with sp.lock:
        rec = run(case, 0.001, g_S, constant(case.q, case.torques), press_W=case.forces_W)
    weight = float(result.object["mass"]) * case.g
    first = np.asarray(rec.rows["f"][-1])  # (n, 3) after one step
    assert np.all(np.linalg.norm(first, axis=1) > 0.05 * weight)  # every finger pushes (least: 0.1 m g)
    np.testing.assert_allclose(first, case.forces_W, atol=FIRST_MS_TOL_WEIGHTS * weight)
    X_SO = sp.object_pose()
    np.testing.assert_allclose(rec.rows["p"][0], np.asarray(result.X_WO)[:3, 3], atol=1e-12)  # not moved
    assert np.linalg.norm(X_SO[:3, 3] - case.X_SO[:3, 3]) < 1e-5


def test_a_searched_cube_grasp_holds_against_gravity_in_all_six_directions():
    """Seed 0's Allegro cube grasps, pressed in as commanded: every gravity direction whose forces fit the
    cones and whose feed-forward torques fit the motors holds (started touching at zero force, a grasp was
    pushed off the thumb under gravity +y and settled 5.7 mm / 16.5° away). A direction whose torques exceed
    the Allegro's driver limits (0.24–0.56 N·m, robots/allegro_right.yaml) is beyond the hand: no claim."""
    found = search("allegro_right", {"shape": "box", "size": [0.06] * 3, "mass": 0.2}, mu=0.8, top=2, seed=0)
    assert len(found.grasps) == 2
    held = 0
    for g in found.grasps:
        sim = simulate(g.result, ["gravity6"])
        for t in sim.tests:
            assert t.forces_feasible, (g.rank, t.label)
            if t.clipped:
                continue  # the motors cannot supply this direction's torques
            held += 1
            assert t.passed, (g.rank, t.label, t.drift_mm, t.drift_deg)
            # the steady forces balance this gravity: Σ f = −m g d
            weight = float(g.result.object["mass"]) * 9.81
            d_W = np.asarray(g.result.X_WO)[:3, :3] @ np.asarray(t.gravity_dir_O)
            np.testing.assert_allclose(np.sum(t.steady_forces_W, axis=0), -weight * d_W, atol=0.02 * weight)
    # of the 12 directions at least half are within the motors: how many depends on the joint configuration
    # IK lands in (a rounding-level change of the planned attitude moved the first grasp's joint_1.0 by
    # 0.03 rad and put its −x direction 8 → 7 over a driver limit); each one counted must hold
    assert held >= 6


# ---------------------------------------------------------------------------------------- plan --simulate
def test_plan_simulate_stores_the_simulation_and_keeps_ok(tmp_path, capsys):
    out = tmp_path / "ur5"
    code = main(["plan", str(JOBS / "ur5_allegro_box.yaml"), "--out", str(out), "--simulate"])
    assert code == EXIT_OK
    result = read_result(out / "result.json")
    assert result.status == OK and result.simulation is not None
    sim = SimulationResult.from_dict(result.simulation)
    assert [t.label for t in sim.tests] == ["hold", "lift"]  # the default on an arm
    assert sim.passed and all(t.drift_mm < t.tol_mm for t in sim.tests)
    report = (out / "report.html").read_text()
    assert 'id="simulation"' in report and 'data-test="lift"' in report  # the report shows it
    assert "simulation: passed" in capsys.readouterr().out


def test_a_plan_that_drops_its_object_in_simulation_is_not_ok(tmp_path, capsys):
    """The Panda pinch: two pads hold no moment about the line through them, so gravity along ±x of O
    turns the box out of the grip (≈ 97°): simulation_failed, exit 3, the reason names the tests."""
    out = tmp_path / "pinch"
    code = main(
        [
            "plan",
            str(JOBS / "panda_pinch.yaml"),
            "--out",
            str(out),
            "--simulate",
            "hold,gravity6",
            "--no-html",
        ]
    )
    assert code == EXIT_PLAN_FAILED
    result = read_result(out / "result.json")
    assert result.status == SIMULATION_FAILED and not result.ok
    assert "gravity6 +x" in result.reason and "gravity6 -x" in result.reason
    sim = SimulationResult.from_dict(result.simulation)
    assert sim.test("hold").passed and not sim.test("gravity6 +x").passed
    assert sim.test("gravity6 +x").drift_deg > 45.0
    # everything the plan found is kept, and it can be simulated again
    assert result.forces_W == planned("panda_pinch").forces_W and result.q == planned("panda_pinch").q
    again = simulate_plan(result, ["hold"])
    assert again.status == OK and again.reason == ""
    assert "status: simulation_failed" in capsys.readouterr().out


def test_a_plan_that_is_not_ok_is_not_simulated():
    job = load_job(JOBS / "trifinger_cube.yaml")
    bad = plan_job(job_from_dict(job.to_dict() | {"friction": 0.01}, base_dir=job.base_dir))
    assert not bad.ok  # μ = 0.01 for a pinch of three: forces beyond what the fingers can make
    assert simulate_plan(bad, ["hold"]) is bad


def test_simulate_tests_are_validated():
    assert (
        parse_tests(None) == () and parse_tests("") == ("default",) and parse_tests("default") == ("default",)
    )
    assert parse_tests("hold, gravity6") == ("hold", "gravity6")
    with pytest.raises(JobError, match="unknown test 'hodl'.*hold, gravity6, lift"):
        parse_tests("hodl")
    with pytest.raises(JobError, match="more than once"):
        parse_tests("hold,hold")
    base = load_job(JOBS / "trifinger_cube.yaml").to_dict()
    assert job_from_dict(base | {"simulate": True}).simulate == ("default",)
    assert job_from_dict(base | {"simulate": ["gravity6"]}).simulate == ("gravity6",)
    assert job_from_dict(base | {"simulate": ["gravity6"]}).to_dict()["simulate"] == ["gravity6"]
    with pytest.raises(JobError, match="simulate: unknown test 'drop'"):
        job_from_dict(base | {"simulate": ["drop"]})
    with pytest.raises(JobError, match="simulate must be true, false or a list"):
        job_from_dict(base | {"simulate": 3})


def test_lift_named_for_a_hand_without_an_arm_exits_2(tmp_path, capsys):
    code = main(["plan", str(JOBS / "trifinger_cube.yaml"), "--out", str(tmp_path), "--simulate", "lift"])
    assert code == EXIT_INVALID
    assert "lift test needs a hand on an arm" in capsys.readouterr().err
    with pytest.raises(SimulationError):
        simulate_plan(planned("trifinger_cube"), ["lift"])


# --------------------------------------------------------------------------------------- batch --simulate
def test_batch_simulate_stores_each_simulation_and_resumes_without_loss(tmp_path):
    job = load_job(JOBS / "trifinger_cube.yaml").to_dict()
    jobs = tmp_path / "jobs.jsonl"
    lines = [job | {"id": "cube"}, job | {"id": "slippery", "friction": 0.01}]
    jobs.write_text("".join(json.dumps(j) + "\n" for j in lines))
    out = tmp_path / "results.jsonl"
    summary = run_batch(
        jobs, out, workers=1, simulate=("hold",), progress=False, stream=open("/dev/null", "w")
    )
    assert summary.written == 2 and summary.exit_code == 0
    records = read_results(out)
    cube = PlanResult.from_dict(records["cube"]["result"])
    assert cube.status == OK and SimulationResult.from_dict(cube.simulation).test("hold").passed
    assert PlanResult.from_dict(records["slippery"]["result"]).simulation is None  # not ok: not simulated
    again = run_batch(jobs, out, workers=1, simulate=("hold",), progress=False, stream=open("/dev/null", "w"))
    assert again.written == 0 and again.already_done == 2
    assert len(out.read_bytes().splitlines()) == 2  # nothing duplicated
    # the simulation is part of the job: results made without it are not taken for simulated ones
    with pytest.raises(JobError, match="cube"):
        run_batch(jobs, out, workers=1, progress=False, stream=open("/dev/null", "w"))
    assert len(out.read_bytes().splitlines()) == 2


# -------------------------------------------------------------------------------------- search --simulate
def test_search_simulate_carries_each_grasps_simulation(tmp_path):
    out = tmp_path / "s"
    code = main(
        [
            "search",
            str(JOBS / "search_trifinger.yaml"),
            "--out",
            str(out),
            "--top",
            "2",
            "--quiet",
            "--simulate",
        ]
    )
    grasps = read_grasps(out / "grasps.jsonl")
    assert len(grasps) == 2
    sims = [SimulationResult.from_dict(g.result.simulation) for g in grasps]
    assert all([t.label for t in s.tests] == ["hold"] for s in sims)
    for g, s in zip(grasps, sims, strict=True):
        assert (g.result.status == OK) == s.passed
    assert code == (EXIT_OK if any(s.passed for s in sims) else EXIT_PLAN_FAILED)
    overview = (out / "overview.html").read_text()
    assert "<th>simulation</th>" in overview
    assert overview.count("pass: hold") == sum(s.passed for s in sims)
