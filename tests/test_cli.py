"""The handplan command: exit codes, messages without tracebacks, outputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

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
        [sys.executable, "-m", "handplan.run.cli", *args], capture_output=True, text=True, cwd=cwd, timeout=300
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
