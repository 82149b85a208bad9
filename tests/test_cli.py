"""The handplan command: exit codes, messages without tracebacks, outputs."""

from __future__ import annotations

import ctypes
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from viewer_results import allegro_box_result

from handplan.results import write_result
from handplan.run.cli import EXIT_INVALID, EXIT_OK, EXIT_PLAN_FAILED, main

ROOT = Path(__file__).resolve().parent.parent
JOB = """\
hand: allegro_right
object: {shape: box, size: [0.06, 0.06, 0.06], mass: 0.2}
contacts:
  thumb: [0.03, 0.0, 0.0]
  index: [-0.03, 0.015, 0.0]
  middle: [-0.03, -0.015, 0.0]
"""


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "handplan.run.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=300,
    )


def test_plan_writes_result_and_exits_zero(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB)
    out = tmp_path / "out"
    assert main(["plan", str(job), "--out", str(out), "--no-html", "--quiet"]) == EXIT_OK
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "ok"
    assert result["fingers"] == ["thumb", "index", "middle"]


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (JOB.replace("allegro_right", "allegro_lefty"), "allegro_lefty"),
        (JOB.replace("  middle: [-0.03, -0.015, 0.0]", "  thumb: [-0.03, -0.015, 0.0]"), "appears twice"),
        (JOB.replace("[0.03, 0.0, 0.0]", "[0.03, .nan, 0.0]"), "finite"),
        (JOB.replace("[0.03, 0.0, 0.0]", "[0.05, 0.0, 0.0]"), "20.0 mm"),
        (JOB + "friction: lots\n", "friction must be a number"),
        ("hand: [unclosed\n", "not valid YAML"),
        (JOB.replace("thumb:", "pinky:"), "pinky"),
    ],
    ids=[
        "unknown-hand",
        "finger-twice",
        "nan",
        "off-surface",
        "wrong-type",
        "malformed-yaml",
        "unknown-finger",
    ],
)
def test_bad_input_exits_2_with_a_message_and_no_traceback(tmp_path, text, needle):
    job = tmp_path / "job.yaml"
    job.write_text(text)
    p = run("plan", str(job), "--out", str(tmp_path / "out"), "--no-html")
    assert p.returncode == EXIT_INVALID, p.stderr
    assert needle in p.stderr
    assert "Traceback" not in p.stderr
    # the failure is recorded where the result would have been
    written = json.loads((tmp_path / "out" / "result.json").read_text())
    assert written["status"] == "invalid" and needle in written["reason"]


def test_a_job_without_friction_is_planned_with_the_assumed_mu_and_pushing_fingers(tmp_path):
    """The README's job without `friction`: before, index and middle pulled at −0.65 N and it was ok."""
    job = tmp_path / "job.yaml"
    job.write_text(JOB)
    p = run("plan", str(job), "--out", str(tmp_path / "out"), "--no-html")
    assert p.returncode == EXIT_OK, p.stderr
    assert "μ = 0.5 (assumed" in p.stdout and "its forces would pull" in p.stdout
    d = json.loads((tmp_path / "out" / "result.json").read_text())
    assert d["mu"] == 0.5 and d["mu_assumed"] is True and d["theorem_pushes"] is False
    R_WO = np.asarray(d["X_WO"])[:3, :3]
    n_W = np.asarray(d["normals_O"]) @ R_WO.T
    f_W = np.asarray(d["forces_W"])
    fn = -(f_W * n_W).sum(axis=1)
    ft = np.linalg.norm(f_W + fn[:, None] * n_W, axis=1)
    assert (fn >= 0).all() and (ft <= 0.5 * fn + 1e-9).all(), (fn, ft)


@pytest.mark.parametrize(
    ("extra", "code", "needles"),
    [
        ("max_normal_force: 0.01\n", EXIT_PLAN_FAILED, ["friction_infeasible", "max_normal_force 0.01 N"]),
        ("friction: 0.8\nmax_normal_force: 0.01\n", EXIT_PLAN_FAILED, ["max_normal_force 0.01 N"]),
        ("object_yaw: 0.5\n", EXIT_INVALID, ["object_yaw (0.5 rad)", "object_position", "would do nothing"]),
        ("ik: {restarts: 0, seed: 3}\n", EXIT_INVALID, ["ik.seed (3)", "would do nothing"]),
    ],
    ids=["cap-without-friction", "cap-with-friction", "yaw-without-position", "seed-without-restarts"],
)
def test_no_option_is_ignored(tmp_path, extra, code, needles):
    """A cap is applied in every plan; an option that would do nothing is refused with exit 2 saying why."""
    job = tmp_path / "job.yaml"
    job.write_text(JOB + extra)
    p = run("plan", str(job), "--out", str(tmp_path / "out"), "--no-html")
    assert p.returncode == code, (p.stdout, p.stderr)
    assert "Traceback" not in p.stderr
    written = json.loads((tmp_path / "out" / "result.json").read_text())
    for needle in needles:
        assert needle in p.stdout + p.stderr
        assert needle in written["status"] + written["reason"]


def test_frictionless_job_that_no_attitude_holds_exits_3(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(
        JOB.replace("[0.03, 0.0, 0.0]", "[0.03, 0.0, 0.02]")
        .replace("[-0.03, 0.015, 0.0]", "[-0.03, 0.01, -0.01]")
        .replace("[-0.03, -0.015, 0.0]", "[-0.03, -0.01, -0.01]")
        + "friction: 0\n"
    )
    code = main(["plan", str(job), "--out", str(tmp_path / "o"), "--no-html", "--quiet"])
    assert code == EXIT_PLAN_FAILED
    d = json.loads((tmp_path / "o" / "result.json").read_text())
    assert d["status"] == "friction_infeasible" and "frictionless" in d["reason"]


def test_failed_plan_exits_3(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB + "effort_limits: {joint_1.0: 0.001}\n")
    code = main(["plan", str(job), "--out", str(tmp_path / "o"), "--no-html", "--quiet"])
    assert code == EXIT_PLAN_FAILED
    assert json.loads((tmp_path / "o" / "result.json").read_text())["status"] == "torque_exceeded"


def test_missing_job_file_and_usage_errors(tmp_path):
    p = run("plan", str(tmp_path / "nope.yaml"), "--out", str(tmp_path))
    assert p.returncode == EXIT_INVALID and "does not exist" in p.stderr and "Traceback" not in p.stderr
    p = run("plan")
    assert p.returncode == EXIT_INVALID and "usage" in p.stderr


def test_attitude_json_matches_the_theorem():
    p = run(
        "attitude",
        "--contacts",
        "0.03,0,0.01; -0.03,0.015,0.01; -0.03,-0.015,0.01",
        "--mass",
        "0.2",
        "--json",
    )
    assert p.returncode == EXIT_OK, p.stderr
    d = json.loads(p.stdout)
    c = np.array([[0.03, 0, 0.01], [-0.03, 0.015, 0.01], [-0.03, -0.015, 0.01]]).mean(axis=0)
    assert np.allclose(d["gravity_dir_O"], -c / np.linalg.norm(c))
    assert d["cost_N2"] == pytest.approx((0.2 * 9.81) ** 2 / 3)


def test_attitude_says_whether_the_theorems_forces_push():
    """The README's contacts with their normals: index and middle would pull (−m g/3 = −0.654 N)."""
    args = ["--contacts", "0.03,0,0; -0.03,0.015,0; -0.03,-0.015,0", "--normals", "1,0,0; -1,0,0; -1,0,0"]
    p = run("attitude", *args, "--mass", "0.2")
    assert p.returncode == EXIT_OK, p.stderr
    assert "the theorem's forces push: no: contact(s) 1 (-0.654 N), 2 (-0.654 N) would pull" in p.stdout
    d = json.loads(run("attitude", *args, "--mass", "0.2", "--json").stdout)
    assert d["pushes"] is False and d["mu"] is None
    assert np.allclose(d["gravity_dir_O"], [1, 0, 0])  # still the pure theorem
    rim = "0,0.04,0.02; -0.034641,-0.02,0.02; 0.034641,-0.02,0.02"
    normals = "0,0.6,-0.8; -0.519615,-0.3,-0.8; 0.519615,-0.3,-0.8"
    p = run("attitude", "--contacts", rim, "--normals", normals)
    assert "the theorem's forces push: yes" in p.stdout
    p = run("attitude", "--contacts", rim)
    assert "the theorem's forces push: unknown (give --normals" in p.stdout


def test_attitude_rejects_bad_contacts_clearly():
    p = run("attitude", "--contacts", "0,0,0; 1,1,1; 2,2,2")
    assert p.returncode == EXIT_INVALID and "collinear" in p.stderr and "Traceback" not in p.stderr
    p = run("attitude", "--contacts", "a,b,c; 1,2,3")
    assert p.returncode == EXIT_INVALID and "x,y,z" in p.stderr
    p = run("attitude", "--contacts", "0.03,0,0; -0.03,0,0; 0,0.03,0", "--mu", "0.5")
    assert p.returncode == EXIT_INVALID and "--normals" in p.stderr


def test_attitude_with_friction_reports_feasibility():
    p = run(
        "attitude",
        "--contacts",
        "0.03,0,0; -0.03,0,0",
        "--normals",
        "1,0,0; -1,0,0",
        "--mu",
        "0.5",
        "--mass",
        "0.1",
    )
    assert p.returncode == EXIT_OK, p.stderr
    assert "feasible" in p.stdout


def test_hands_lists_every_registered_hand_with_fingers():
    from handplan.robot.hands import hand_names, load_hand

    p = run("hands", "--json")
    assert p.returncode == EXIT_OK
    listed = {h["name"]: h["fingers"] for h in json.loads(p.stdout)}
    assert listed == {n: list(load_hand(n).fingers) for n in hand_names()}


def test_attitude_and_hands_do_not_import_drake_or_pinocchio():
    code = (
        "import sys; from handplan.run.cli import main; main(['attitude', '--contacts', '1,0,0; 0,1,0; 0,0,1']);"
        "main(['hands']); assert 'pydrake' not in sys.modules and 'pinocchio' not in sys.modules, 'heavy import'"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr


# ------------------------------------------------------------------------------- paths (issue 10, item 5)
CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH = 1, 2  # linux/capability.h
PR_CAPBSET_DROP = 24  # linux/prctl.h


def _trifinger_spec(name: str) -> str:
    """The registered TriFinger's spec under another name, its URDF by absolute path (copyable anywhere)."""
    text = (ROOT / "robots" / "trifinger.yaml").read_text()
    text = text.replace("name: trifinger", f"name: {name}")
    return text.replace("urdf: trifinger.urdf", f"urdf: {ROOT / 'robots' / 'trifinger.urdf'}")


TRIFINGER_JOB = """\
hand: {hand}
object: {{shape: box, size: [0.06, 0.06, 0.06], mass: 0.05}}
contacts:
  finger0: [-0.03, 0.0, 0.0]
  finger120: [0.03, 0.01, 0.0]
  finger240: [0.03, -0.01, 0.0]
ik: {{restarts: 1, collision: false}}
"""


def assert_clean_exit_2(p: subprocess.CompletedProcess, *needles: str) -> None:
    assert p.returncode == EXIT_INVALID, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr, p.stderr
    for needle in needles:
        assert needle in p.stderr, (needle, p.stderr)


def test_plan_out_an_existing_file_exits_2_and_leaves_it(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB)
    target = tmp_path / "notes.txt"
    target.write_text("mine\n")
    p = run("plan", str(job), "--out", str(target))
    assert_clean_exit_2(p, str(target), "is a file")
    assert target.read_text() == "mine\n"


def test_plan_out_holding_a_folder_named_scene_html_exits_2_before_planning(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB)
    out = tmp_path / "out"
    (out / "scene.html").mkdir(parents=True)
    p = run("plan", str(job), "--out", str(out))
    assert_clean_exit_2(p, str(out), "scene.html")
    assert not (out / "result.json").exists()  # no result saying ok for a run that failed
    assert sorted(q.name for q in out.iterdir()) == ["scene.html"]


def test_plan_out_under_a_file_exits_2(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB)
    (tmp_path / "afile").write_text("")
    p = run("plan", str(job), "--out", str(tmp_path / "afile" / "out"))
    assert_clean_exit_2(p, str(tmp_path / "afile"), "is a file, not a folder")


def _without_file_override() -> None:
    """In the child, before exec: drop the capabilities that let root write any folder (Linux)."""
    libc = ctypes.CDLL(None, use_errno=True)
    for cap in (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH):
        if libc.prctl(PR_CAPBSET_DROP, cap, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP) failed")


def _run_unable_to_write(folder: Path, *args: str) -> subprocess.CompletedProcess:
    """Run handplan with ``folder`` made read-only (mode 0555) and the command unable to override that.

    Root writes anywhere through CAP_DAC_OVERRIDE: as root, the command runs without it (and without
    CAP_DAC_READ_SEARCH), so the folder's mode binds it as it binds any user.
    """
    folder.chmod(0o555)
    if os.geteuid() != 0:
        if os.access(folder, os.W_OK):
            pytest.skip("this user may write a folder of mode 0555 (capabilities): the case cannot arise")
        return run(*args)
    try:
        return subprocess.run(
            [sys.executable, "-m", "handplan.run.cli", *args],
            capture_output=True,
            text=True,
            timeout=300,
            preexec_fn=_without_file_override,  # runs in the child between fork and exec
        )
    except subprocess.SubprocessError as e:
        pytest.skip(f"cannot drop root's file-permission override here ({e}): the case cannot arise")


def test_plan_out_in_a_folder_the_user_cannot_write_exits_2(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB)
    locked = tmp_path / "locked"
    locked.mkdir()
    try:
        p = _run_unable_to_write(locked, "plan", str(job), "--out", str(locked / "out"))
        assert_clean_exit_2(p, str(locked / "out"), "Permission denied")
        p = _run_unable_to_write(locked, "plan", str(job), "--out", str(locked))
        assert_clean_exit_2(p, str(locked), "cannot write into", "Permission denied")
        assert list(locked.iterdir()) == []
    finally:
        locked.chmod(0o755)  # pytest must be able to clean up


def test_failed_plan_into_a_folder_removes_the_earlier_runs_pages(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB + "friction: 0.8\n")
    out = tmp_path / "out"
    assert main(["plan", str(job), "--out", str(out), "--quiet"]) == EXIT_OK
    assert {q.name for q in out.iterdir()} == {"result.json", "scene.html", "report.html"}
    job.write_text(JOB.replace("[0.03, 0.0, 0.0]", "[0.05, 0.0, 0.0]"))  # thumb 2 cm off the surface
    p = run("plan", str(job), "--out", str(out))
    assert_clean_exit_2(p, "20.0 mm")
    assert {q.name for q in out.iterdir()} == {"result.json"}  # no pages of the earlier plan
    assert json.loads((out / "result.json").read_text())["status"] == "invalid"


def test_no_html_plan_removes_the_earlier_runs_pages(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB + "friction: 0.8\n")
    out = tmp_path / "out"
    assert main(["plan", str(job), "--out", str(out), "--quiet"]) == EXIT_OK
    job.write_text(JOB + "friction: 0.8\neffort_limits: {joint_1.0: 0.001}\n")
    assert main(["plan", str(job), "--out", str(out), "--quiet", "--no-html"]) == EXIT_PLAN_FAILED
    assert {q.name for q in out.iterdir()} == {"result.json"}  # the pages showed the earlier, ok plan
    assert json.loads((out / "result.json").read_text())["status"] == "torque_exceeded"


def test_view_html_under_a_file_exits_2(tmp_path):
    result = write_result(allegro_box_result(0.8), tmp_path / "result.json")
    (tmp_path / "afile").write_text("")
    p = run("view", str(result), "--html", str(tmp_path / "afile" / "scene.html"))
    assert_clean_exit_2(p, str(tmp_path / "afile"), "is a file, not a folder")
    p = run("view", str(result), "--html", str(tmp_path))
    assert_clean_exit_2(p, str(tmp_path), "is a folder")


def test_view_of_a_result_with_nothing_to_draw_exits_2(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB.replace("allegro_right", "allegro_lefty"))
    assert run("plan", str(job), "--out", str(tmp_path / "out")).returncode == EXIT_INVALID
    result = tmp_path / "out" / "result.json"
    assert json.loads(result.read_text())["status"] == "invalid"
    page = tmp_path / "scene.html"
    p = run("view", str(result), "--html", str(page))
    assert_clean_exit_2(p, str(result), "nothing to draw", "allegro_lefty")
    assert not page.exists()
    p = run("view", str(result))  # the live view refuses too, before starting a server
    assert_clean_exit_2(p, "nothing to draw")


def test_view_of_a_folder_or_a_non_result_exits_2(tmp_path):
    p = run("view", str(tmp_path), "--html", str(tmp_path / "scene.html"))
    assert_clean_exit_2(p, str(tmp_path))
    bad = tmp_path / "bad.json"
    bad.write_text('{"status": "ok", "ik": {"no_such_field": 1}}')
    p = run("view", str(bad), "--html", str(tmp_path / "scene.html"))
    assert_clean_exit_2(p, str(bad), "not a handplan plan result")


# ---------------------------------------------------------------------- messages (issue 10, item 6)
def test_mesh_of_random_bytes_names_the_file_and_the_formats(tmp_path):
    mesh = tmp_path / "thing.stl"
    mesh.write_bytes(np.random.default_rng(10).bytes(2000))  # neither binary nor ASCII STL
    job = tmp_path / "job.yaml"
    job.write_text(
        JOB.replace("{shape: box, size: [0.06, 0.06, 0.06], mass: 0.2}", "{shape: mesh, file: thing.stl}")
    )
    p = run("plan", str(job), "--out", str(tmp_path / "out"))
    assert_clean_exit_2(p, str(mesh), "STL", "OBJ, STL, PLY")
    assert "charset" not in p.stderr and "No module" not in p.stderr


@pytest.mark.parametrize(
    ("vertices", "needle"),
    [
        ("v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0.05 0.05 0\n", "is flat"),
        ("v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv nan 0 0.05\n", "NaN or infinite"),
    ],
    ids=["flat", "nan-vertex"],
)
def test_a_mesh_without_a_body_is_refused_naming_the_file(tmp_path, vertices, needle):
    """A flat mesh and one with a NaN vertex (given a com, so no watertightness check stops them first) once
    reached qhull and ended as an internal error (exit 1)."""
    mesh = tmp_path / "thing.obj"
    mesh.write_text(vertices + "f 1 2 3\nf 2 4 3\nf 1 2 4\nf 1 3 4\n")
    job = tmp_path / "job.yaml"
    job.write_text(
        JOB.replace(
            "{shape: box, size: [0.06, 0.06, 0.06], mass: 0.2}",
            "{shape: mesh, file: thing.obj, mass: 0.2, com: [0.01, 0.01, 0.0]}",
        )
    )
    p = run("plan", str(job), "--out", str(tmp_path / "out"), "--no-html")
    assert_clean_exit_2(p, str(mesh), needle)


def test_simulate_given_a_folder_or_an_out_that_is_a_file_exits_2(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB + "friction: 0.8\n")
    out = tmp_path / "plan"
    assert main(["plan", str(job), "--out", str(out), "--no-html", "--quiet"]) == EXIT_OK
    p = run("simulate", str(out), "--out", str(tmp_path / "sim"))
    assert_clean_exit_2(p, str(out), "is a folder", "result.json")
    taken = tmp_path / "a_file"
    taken.write_text("")
    p = run("simulate", str(out / "result.json"), "--out", str(taken), "--tests", "hold")
    assert_clean_exit_2(p, str(taken), "is a file")


def test_yaml_numbers_with_an_exponent_are_numbers_as_in_json(tmp_path):
    """PyYAML reads 2e-1 as a string (YAML 1.1); the same job as a JSON line was accepted."""
    job = tmp_path / "job.yaml"
    job.write_text(JOB.replace("mass: 0.2", "mass: 2e-1") + "friction: 8E-1\n")
    out = tmp_path / "out"
    assert main(["plan", str(job), "--out", str(out), "--no-html", "--quiet"]) == EXIT_OK
    result = json.loads((out / "result.json").read_text())
    assert result["object"]["mass"] == pytest.approx(0.2) and result["mu"] == pytest.approx(0.8)


def test_batch_of_one_yaml_job_file_exits_2_saying_what_a_batch_reads(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB)
    p = run("batch", str(job), "--out", str(tmp_path / "r.jsonl"))
    assert_clean_exit_2(p, str(job), "one YAML job file", "folder")
    assert not (tmp_path / "r.jsonl").exists()


def test_com_outside_the_object_is_reported_as_a_com_problem(tmp_path):
    job = tmp_path / "job.yaml"
    job.write_text(JOB.replace("mass: 0.2}", "mass: 0.2, com: [0.2, 0.0, 0.0]}"))
    p = run("plan", str(job), "--out", str(tmp_path / "out"))
    assert_clean_exit_2(p, "com = [0.2, 0.0, 0.0]", "170.0 mm outside the box")
    assert "normal" not in p.stderr
    # The check is the object's convex hull, with no margin: a COM 1 mm inside a face plans.
    job.write_text(JOB.replace("mass: 0.2}", "mass: 0.2, com: [0.0, 0.0, 0.029]}") + "friction: 0.8\n")
    code = main(["plan", str(job), "--out", str(tmp_path / "out"), "--no-html", "--quiet"])
    assert code in (EXIT_OK, EXIT_PLAN_FAILED)
    assert json.loads((tmp_path / "out" / "result.json").read_text())["com_O"] == [0.0, 0.0, 0.029]


def test_hand_spec_path_is_looked_up_beside_the_job_file_only(tmp_path):
    jobs, elsewhere = tmp_path / "jobs", tmp_path / "elsewhere"
    jobs.mkdir()
    elsewhere.mkdir()
    (elsewhere / "myhand.yaml").write_text(_trifinger_spec("cwd_hand"))  # the current folder's spec
    job = jobs / "job.yaml"
    job.write_text(TRIFINGER_JOB.format(hand="myhand.yaml"))
    p = run("plan", str(job), "--out", str(tmp_path / "out"), "--no-html", cwd=elsewhere)
    assert_clean_exit_2(p, str(jobs / "myhand.yaml"), "job file's folder")
    # beside the job file it is found, from any current folder
    (jobs / "myhand.yaml").write_text(_trifinger_spec("beside_hand"))
    p = run("plan", str(job), "--out", str(tmp_path / "out"), "--no-html", cwd=elsewhere)
    assert p.returncode in (EXIT_OK, EXIT_PLAN_FAILED), p.stderr
    assert json.loads((tmp_path / "out" / "result.json").read_text())["hand"] == "beside_hand"
    # a registered name is still a registered hand, whatever files lie beside the job
    (jobs / "trifinger").write_text(_trifinger_spec("impostor"))
    job.write_text(TRIFINGER_JOB.format(hand="trifinger"))
    p = run("plan", str(job), "--out", str(tmp_path / "out"), "--no-html", cwd=jobs)
    assert p.returncode in (EXIT_OK, EXIT_PLAN_FAILED), p.stderr
    assert json.loads((tmp_path / "out" / "result.json").read_text())["hand"] == "trifinger"
