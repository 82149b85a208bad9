"""The handplan command: exit codes, messages without tracebacks, outputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from handplan.cli import EXIT_INVALID, EXIT_OK, EXIT_PLAN_FAILED, main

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
        [sys.executable, "-m", "handplan.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=300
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
    from handplan.hands import hand_names, load_hand

    p = run("hands", "--json")
    assert p.returncode == EXIT_OK
    listed = {h["name"]: h["fingers"] for h in json.loads(p.stdout)}
    assert listed == {n: list(load_hand(n).fingers) for n in hand_names()}


def test_attitude_and_hands_do_not_import_drake_or_pinocchio():
    code = (
        "import sys; from handplan.cli import main; main(['attitude', '--contacts', '1,0,0; 0,1,0; 0,0,1']);"
        "main(['hands']); assert 'pydrake' not in sys.modules and 'pinocchio' not in sys.modules, 'heavy import'"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
