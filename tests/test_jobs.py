"""Job parsing: strict, every mistake named; round trip of the job form."""

import math

import pytest

from handplan.errors import HandplanError, JobError
from handplan.run.jobs import job_from_dict, load_job, load_yaml

GOOD = """
hand: allegro_right
object: {shape: box, size: [0.06, 0.06, 0.06], mass: 0.2}
contacts:
  thumb: [0.03, 0.0, 0.0]
  index: [-0.03, 0.015, 0.0]
friction: 0.8
"""


def test_good_job_parses_in_written_order(tmp_path):
    path = tmp_path / "job.yaml"
    path.write_text(GOOD)
    job = load_job(path)
    assert job.hand == "allegro_right"
    assert list(job.contacts) == ["thumb", "index"]
    assert job.contacts["index"] == (-0.03, 0.015, 0.0)
    assert job.mu == 0.8
    assert job.base_dir == tmp_path.resolve()


def test_round_trip_of_the_job_form():
    job = job_from_dict(
        load_yaml(GOOD)
        | {"id": "a1", "ik": {"restarts": 3, "seed": 4}, "object_position": [0, 0, 0.1], "object_yaw": 0.5}
    )
    again = job_from_dict(job.to_dict())
    assert again == job


def test_duplicate_finger_is_named_with_lines():
    text = GOOD.replace("  index: [-0.03, 0.015, 0.0]", "  thumb: [-0.03, 0.015, 0.0]")
    with pytest.raises(JobError, match=r"'thumb' appears twice \(lines 5 and 6\)"):
        load_yaml(text, "job.yaml")


@pytest.mark.parametrize(
    ("patch", "needle"),
    [
        ({"frction": 0.8}, "unknown key(s) ['frction']"),
        ({"friction": -1}, "friction must be ≥ 0, got -1"),
        ({"friction": math.nan}, "friction must be finite"),
        ({"friction": "high"}, "friction must be a number, got 'high'"),
        ({"contacts": {"thumb": [0.0, math.inf, 0.0]}}, "contacts.thumb[1] must be finite"),
        ({"contacts": {"thumb": [0.0, 0.0]}}, "contacts.thumb must be a list of 3 numbers"),
        ({"contacts": {}}, "contacts must be a non-empty mapping"),
        ({"hand": 3}, "hand must be a hand name"),
        ({"object": "box"}, "object must be a mapping"),
        ({"max_normal_force": 0}, "max_normal_force must be > 0"),
        ({"ik": {"restart": 3}}, "ik must be a mapping with keys"),
        ({"ik": {"restarts": -1}}, "ik.restarts must be an integer ≥ 0, got -1"),
        ({"effort_limits": {"joint_0.0": "big"}}, "effort_limits.joint_0.0 must be a number"),
    ],
)
def test_bad_jobs_raise_job_error_naming_the_value(patch, needle):
    d = load_yaml(GOOD) | patch
    with pytest.raises(JobError) as e:
        job_from_dict(d)
    assert needle in str(e.value)
    assert isinstance(e.value, HandplanError) and isinstance(e.value, ValueError)


@pytest.mark.parametrize(
    ("patch", "needles"),
    [
        ({"object_yaw": 0.5}, ["object_yaw (0.5 rad)", "object_position", "would do nothing"]),
        ({"ik": {"restarts": 0, "seed": 7}}, ["ik.seed (7)", "ik.restarts", "would do nothing"]),
    ],
    ids=["yaw-without-position", "seed-without-restarts"],
)
def test_an_option_that_would_do_nothing_is_refused_saying_why(patch, needles):
    """Before, object_yaw without object_position and a seed without restarts were silently ignored."""
    with pytest.raises(JobError) as e:
        job_from_dict(load_yaml(GOOD) | patch, source="job.yaml")
    assert str(e.value).startswith("job.yaml: ")
    for needle in needles:
        assert needle in str(e.value)


def test_missing_key_and_malformed_yaml(tmp_path):
    d = load_yaml(GOOD)
    del d["contacts"]
    with pytest.raises(JobError, match="missing required key 'contacts'"):
        job_from_dict(d)
    bad = tmp_path / "bad.yaml"
    bad.write_text("hand: [unclosed\n")
    with pytest.raises(JobError, match="is not valid YAML"):
        load_job(bad)
    with pytest.raises(JobError, match="does not exist"):
        load_job(tmp_path / "nope.yaml")
    with pytest.raises(JobError, match="must be a mapping"):
        job_from_dict([1, 2, 3])


def test_margins_parse_and_round_trip():
    job = job_from_dict(
        load_yaml(GOOD)
        | {
            "margins": {
                "friction": 0.3,
                "min_normal_force": 0.25,
                "idle_fingers": ["index"],
                "disturbance": 1,
            }
        }
    )
    o = job.options
    assert (o.friction_margin, o.min_normal_force, o.idle_fingers, o.disturbance_weights) == (
        0.3,
        0.25,
        ("index",),
        1.0,
    )
    assert job_from_dict(job.to_dict()) == job
    default = job_from_dict(load_yaml(GOOD))
    assert "margins" not in default.to_dict()  # the defaults are not written out
    assert (default.options.friction_margin, default.options.disturbance_weights) == (0.2, 0.5)
    assert default.options.min_normal_force is None  # resolved at plan time: 0.1 m g


@pytest.mark.parametrize(
    ("margins", "needle"),
    [
        (
            {"frictoin": 0.2},
            "margins must be a mapping with keys ['disturbance', 'friction', 'idle_fingers', ",
        ),
        ({"friction": 1.0}, "margins.friction must be below 1"),
        ({"friction": -0.1}, "margins.friction must be ≥ 0, got -0.1"),
        ({"friction": "wide"}, "margins.friction must be a number, got 'wide'"),
        ({"min_normal_force": -1}, "margins.min_normal_force must be ≥ 0, got -1"),
        ({"min_normal_force": math.inf}, "margins.min_normal_force must be finite"),
        ({"disturbance": -2}, "margins.disturbance must be ≥ 0, got -2"),
        ({"idle_fingers": "thumb"}, "margins.idle_fingers must be a list of finger names, got 'thumb'"),
        ({"idle_fingers": ["ring"]}, "margins.idle_fingers names ['ring'], which the job's contacts do not"),
        ({"idle_fingers": ["thumb", "thumb"]}, "margins.idle_fingers names a finger twice"),
        ([0.2], "margins must be a mapping"),
    ],
)
def test_bad_margins_raise_job_error_naming_the_value(margins, needle):
    with pytest.raises(JobError) as e:
        job_from_dict(load_yaml(GOOD) | {"margins": margins})
    assert needle in str(e.value), str(e.value)
