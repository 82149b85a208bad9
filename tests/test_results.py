"""PlanResult: JSON round trip, schema keys, immutability."""

import json
import math

import numpy as np
import pytest

from handplan.errors import JobError
from handplan.results import IKReport, PlanResult, read_result, write_result

REQUIRED = {
    "status",
    "reason",
    "hand",
    "hand_urdf",
    "fingers",
    "tip_frames",
    "tip_radius",
    "contacts_O",
    "normals_O",
    "com_O",
    "gravity_dir_O",
    "cost",
    "X_WO",
    "X_WB",
    "q",
    "forces_W",
    "torques",
    "effort_limits",
    "ik",
}


def _result():
    return PlanResult(
        status="ok",
        hand="h",
        fingers=["a", "b"],
        tip_radius=0.01,
        contacts_O=np.array([[0.1, 0, 0], [-0.1, 0, 0]]),
        gravity_dir_O=np.array([0.0, 0.0, -1.0]),
        cost=math.nan,  # non-finite numbers become null in JSON
        X_WO=np.eye(4),
        q={"j1": 0.25},
        torques={"j1": -0.5},
        effort_limits={"j1": 2.0},
        ik=IKReport(success=True, solver="SNOPT", time_s=0.01, max_tip_error_m=1e-6, attitude_error_rad=1e-5),
    )


def test_json_round_trip_and_schema(tmp_path):
    r = _result()
    d = r.to_dict()
    assert REQUIRED <= set(d)
    assert set(d["ik"]) >= {"success", "solver", "time_s", "max_tip_error_m", "attitude_error_rad"}
    text = json.dumps(d, allow_nan=False)  # strict JSON: no NaN
    back = PlanResult.from_dict(json.loads(text))
    assert back.to_dict() == d
    path = write_result(r, tmp_path / "out" / "result.json")
    assert read_result(path).to_dict() == d


def test_torque_usage_and_ok():
    r = _result()
    assert r.ok
    assert r.torque_usage == {"j1": 0.25}


def test_status_is_checked_and_result_is_frozen():
    with pytest.raises(ValueError, match="status must be one of"):
        PlanResult(status="fine")
    r = _result()
    with pytest.raises(AttributeError):
        r.status = "ik_failed"  # type: ignore[misc]


def test_reading_bad_result_files(tmp_path):
    with pytest.raises(JobError, match="does not exist"):
        read_result(tmp_path / "none.json")
    p = tmp_path / "r.json"
    p.write_text("{not json")
    with pytest.raises(JobError, match="not valid JSON"):
        read_result(p)
    p.write_text(json.dumps({"status": "ok", "colour": "red"}))
    with pytest.raises(JobError, match=r"unknown keys in plan result: \['colour'\]"):
        read_result(p)


def test_result_files_from_before_the_friction_fields_still_read():
    """Files written before every plan had a finite μ lack mu_assumed, theorem_pushes, theorem_in_cones."""
    d = _result().to_dict()
    assert d["mu_assumed"] is False and d["theorem_pushes"] is None and d["theorem_in_cones"] is None
    for key in ("mu_assumed", "theorem_pushes", "theorem_in_cones"):
        del d[key]
    back = PlanResult.from_dict(d)
    assert back.mu_assumed is False and back.theorem_pushes is None and back.theorem_in_cones is None
    full = PlanResult.from_dict(
        _result().to_dict() | {"mu": 0.5, "mu_assumed": True, "theorem_pushes": False}
    )
    assert full.mu == 0.5 and full.mu_assumed is True and full.theorem_pushes is False


def test_a_version_1_file_is_read_with_its_base_pose_renamed(tmp_path):
    X = [[1.0, 0, 0, 0.1], [0, 1.0, 0, 0.2], [0, 0, 1.0, 0.3], [0, 0, 0, 1.0]]
    d = _result().to_dict()
    assert d["schema_version"] == 2 and "base_X_W" not in d
    d.pop("X_WB")
    d.update(schema_version=1, base_X_W=X)
    path = tmp_path / "old.json"
    path.write_text(json.dumps(d))
    assert read_result(path).X_WB == X
    d["schema_version"] = 3  # a file from a newer handplan
    with pytest.raises(JobError, match="schema_version 3"):
        PlanResult.from_dict(d)
