"""Batches: every job gets exactly one complete line, whatever kills the batch, on either engine.

Real parts throughout: the real planner (``handplan.run.planner.plan_job``) on registered hands, a spawn
process pool, a real Dask LocalCluster with two worker processes, and real SIGKILL/SIGTERM/SIGINT sent
to a ``handplan batch`` subprocess.
"""

from __future__ import annotations

import io
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
from physical import check_plan

from handplan.core.regions import admissible, regions_from_list
from handplan.errors import JobError
from handplan.results import INVALID, STATUSES, PlanResult
from handplan.run.batch import (
    ENGINES,
    ERROR_JOB,
    LINE_KEY_PREFIX,
    job_fingerprint,
    read_jobs,
    read_results,
    run_batch,
)
from handplan.run.batch._results_file import ResultsFile
from handplan.run.cli import main
from handplan.run.jobs import job_from_dict
from handplan.run.planner import plan_job
from handplan.run.search import SearchGrasp

ROOT = Path(__file__).resolve().parents[1]
KILL_WAIT_S = 120.0  # longest wait for a batch subprocess to write its first lines [s]
EXIT_WAIT_S = 60.0  # longest wait for a signalled batch (and its workers) to exit [s]
Q_TOL = 1e-6  # joint positions of the same seeded IK on two engines [rad]
DIR_TOL = 1e-9  # gravity directions of the same job on two engines [-]
CUBE_M = 0.06  # edge of the test cube [m]
# Job variants, so that batches hold each kind of outcome: ok, friction_infeasible (μ far too small for
# the weight), torque_exceeded (limits 1000× below the platform's 0.36 N·m), ok with friction.
TINY_LIMITS = {"effort_limits": {"finger0_finger_upper_to_middle_joint": 3.6e-4}}  # [N·m]
VARIANTS = ({}, {"friction": 0.01}, TINY_LIMITS, {"friction": 1.0})


def cube_job(i: int) -> dict:
    """A cheap real job, different for every i: the TriFinger holding a cube, contacts moved by i."""
    h = CUBE_M / 2
    dz = 0.001 * (i % 7)  # [m] contact heights differ per job, so a result can be told from another's
    dy = 0.010 + 0.001 * (i % 5)
    return {
        "id": f"cube-{i:03d}",
        "hand": "trifinger",
        "object": {"shape": "box", "size": [CUBE_M] * 3, "mass": 0.05 + 0.01 * (i % 3)},
        "contacts": {
            "finger0": [-h, 0.0, dz],
            "finger120": [h, dy, 0.0],
            "finger240": [h, -dy, 0.0],
        },
        "ik": {"restarts": 1, "seed": i, "collision": False},
        **VARIANTS[i % len(VARIANTS)],
    }


def write_jsonl(path: Path, jobs: list[dict], extra_lines: tuple[str, ...] = ()) -> Path:
    with path.open("w") as f:
        for j in jobs:
            f.write(json.dumps(j) + "\n")
        for line in extra_lines:
            f.write(line + "\n")
    return path


def check_record_matches_job(record: dict, job: dict) -> PlanResult:
    """The record is a real plan of *this* job: its object and contacts are the job's."""
    result = PlanResult.from_dict(record["result"])
    assert result.status in STATUSES
    assert result.object["size"] == job["object"]["size"]
    assert math.isclose(result.object["mass"], job["object"]["mass"])
    by_finger = dict(zip(result.fingers, result.contacts_O, strict=True))
    for finger, p in job["contacts"].items():
        np.testing.assert_allclose(by_finger[finger], p, atol=job.get("contact_tolerance", 1e-3))
    return result


def lines_of(path: Path) -> list[bytes]:
    return path.read_bytes().splitlines(keepends=True)


def batch_cmd(jobs: Path, out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "handplan.run.cli", "batch", str(jobs), "--out", str(out), *extra]


def start_batch(jobs: Path, out: Path, *extra: str) -> subprocess.Popen:
    """The batch in a process group of its own (as a shell runs a foreground command)."""
    return subprocess.Popen(
        batch_cmd(jobs, out, *extra),
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )


def wait_for_lines(proc: subprocess.Popen, out: Path, n: int) -> None:
    deadline = time.monotonic() + KILL_WAIT_S
    while time.monotonic() < deadline:
        if out.exists() and out.read_bytes().count(b"\n") >= n:
            return
        if proc.poll() is not None:
            pytest.fail(f"batch exited early ({proc.returncode}): {proc.stderr.read()}")
        time.sleep(0.01)
    proc.kill()
    pytest.fail(f"no {n} lines within {KILL_WAIT_S} s")


def reap(procs: list[psutil.Process]) -> list[psutil.Process]:
    """Wait for processes to exit; kill (by pid) and return those still alive after EXIT_WAIT_S."""
    _, alive = psutil.wait_procs(procs, timeout=EXIT_WAIT_S)
    for p in alive:
        p.kill()
    return alive


# ----------------------------------------------------------------------------------------- reading jobs
def test_jsonl_bad_lines_become_error_entries(tmp_path):
    good = [cube_job(0), cube_job(1)]
    dup = dict(cube_job(2), id="cube-000")
    no_id = {k: v for k, v in cube_job(3).items() if k != "id"}
    unknown_key = dict(cube_job(4), colour="red")
    path = write_jsonl(
        tmp_path / "jobs.jsonl",
        good,
        ("{not json", json.dumps(dup), json.dumps(no_id), "", json.dumps(unknown_key), json.dumps([1, 2])),
    )
    entries = read_jobs(path)
    by_key = {e.key: e for e in entries}
    assert len(by_key) == len(entries) == 7  # the blank line is no job; every key is unique
    first = by_key["cube-000"].job  # the first of the two lines with this id is kept
    assert first is not None and first.contacts["finger0"] == tuple(cube_job(0)["contacts"]["finger0"])
    assert by_key["cube-001"].error is None
    assert "not valid JSON" in by_key[f"{LINE_KEY_PREFIX}3"].error
    assert "duplicate id 'cube-000'" in by_key[f"{LINE_KEY_PREFIX}4"].error
    assert "no 'id'" in by_key[f"{LINE_KEY_PREFIX}5"].error
    assert "colour" in by_key["cube-004"].error  # valid id kept: the user sees their id
    assert by_key[f"{LINE_KEY_PREFIX}8"].job is None


def test_folder_ids_are_file_stems(tmp_path):
    d = tmp_path / "jobs"
    d.mkdir()
    job = {k: v for k, v in cube_job(0).items() if k != "id"}
    (d / "a.yaml").write_text(json.dumps(job))  # JSON is YAML
    (d / "a.yml").write_text(json.dumps(job))  # same stem: a duplicate id
    (d / "b.yaml").write_text(json.dumps(dict(job, id="not-b")))
    (d / "c.yaml").write_text("hand: [unclosed")
    (d / "notes.txt").write_text("not a job")
    by_key = {e.key: e for e in read_jobs(d)}
    assert sorted(by_key) == ["a", "a.yml", "b", "c"]
    assert by_key["a"].job is not None and by_key["a"].job.id == "a"
    assert by_key["a"].job.base_dir == d.resolve()
    assert "duplicate id 'a'" in by_key["a.yml"].error
    assert "differs from the file stem" in by_key["b"].error
    assert "not valid YAML" in by_key["c"].error


def test_missing_jobs_and_empty_folder_raise(tmp_path):
    with pytest.raises(JobError, match="do not exist"):
        read_jobs(tmp_path / "nope.jsonl")
    with pytest.raises(JobError, match="no job files"):
        read_jobs(tmp_path)


# ------------------------------------------------------------------------------------ the results file
def test_torn_last_line_is_cut_and_a_corrupt_middle_line_refused(tmp_path):
    out = tmp_path / "r.jsonl"
    good = b'{"id":"a","result":{"status":"ok"}}\n'
    out.write_bytes(good + b'{"id":"b","res')
    w = ResultsFile(out)
    try:
        assert w.done == {"a"} and w.cut_bytes == len(b'{"id":"b","res')
        w.append(b'{"id":"b","result":{"status":"invalid"}}\n')
    finally:
        w.close()
    assert set(read_results(out)) == {"a", "b"}
    out.write_bytes(b"garbage\n" + good)
    with pytest.raises(JobError, match="line 1 is not a handplan batch record"):
        ResultsFile(out)
    assert out.read_bytes() == b"garbage\n" + good  # refused, untouched


def test_a_second_writer_is_refused(tmp_path):
    out = tmp_path / "r.jsonl"
    first = ResultsFile(out)
    try:
        with pytest.raises(JobError, match="another handplan batch"):
            ResultsFile(out)
    finally:
        first.close()
    ResultsFile(out).close()  # free again once the first writer is gone


# ---------------------------------------------------------------------------------------------- batches
def test_bad_jobs_get_error_records_and_the_rest_are_planned(tmp_path):
    jobs = [cube_job(i) for i in range(4)]
    unknown_hand = dict(cube_job(10), hand="no_such_hand")
    off_surface = dict(cube_job(11))
    off = [-CUBE_M / 2 - 0.02, 0.0, 0.0]  # 2 cm off the face
    off_surface["contacts"] = dict(off_surface["contacts"], finger0=off)
    unknown_finger = dict(cube_job(12))
    unknown_finger["contacts"] = {"pinky": [-CUBE_M / 2, 0.0, 0.0], **unknown_finger["contacts"]}
    duplicate = dict(cube_job(13), id="cube-001")
    path = write_jsonl(
        tmp_path / "jobs.jsonl",
        jobs,
        ("{torn", *(json.dumps(j) for j in (unknown_hand, off_surface, unknown_finger, duplicate))),
    )
    out = tmp_path / "results.jsonl"
    summary = run_batch(path, out, workers=2)
    assert summary.exit_code == 0 and summary.remaining == 0, summary.format()
    keys = [json.loads(line)["id"] for line in lines_of(out)]
    assert len(keys) == len(set(keys)) == 9
    records = read_results(out)
    for job in jobs:
        result = check_record_matches_job(records[job["id"]], job)
        assert result.status != INVALID and "error" not in records[job["id"]]
        assert result.gravity_dir_O  # the attitude was found: the planner ran
    errors = {k: r for k, r in records.items() if r.get("error") == ERROR_JOB}
    assert set(errors) == {"line:5", "cube-010", "cube-011", "cube-012", "line:9"}
    for r in errors.values():
        assert r["result"]["status"] == INVALID and r["result"]["reason"]
    assert "no_such_hand" in errors["cube-010"]["result"]["reason"]
    assert "finger0" in errors["cube-011"]["result"]["reason"]  # names the contact off the surface
    assert "pinky" in errors["cube-012"]["result"]["reason"]
    assert "duplicate id 'cube-001'" in errors["line:9"]["result"]["reason"]
    assert summary.counts[INVALID] == 5 and summary.planned == 7  # 2 read errors need no worker
    # Re-running finds everything done: nothing planned, nothing appended.
    before = out.read_bytes()
    again = run_batch(path, out, workers=1)
    assert again.already_done == 9 and again.written == 0 and out.read_bytes() == before


def test_an_id_of_the_reserved_line_form_is_refused_so_ids_stay_unique_and_resume_works(tmp_path):
    """Line 3 is not JSON (its record is line:3) and line 4 names itself "line:3": once both were written
    with one id, the reader dropped one and the same command then stopped with a mismatch. The job with a
    reserved id is an error record of its own line; every id is written once; a re-run appends nothing."""
    taken = dict(cube_job(1), id="line:3")
    path = write_jsonl(tmp_path / "jobs.jsonl", [cube_job(0)], ("", "{torn", json.dumps(taken)))
    out = tmp_path / "results.jsonl"
    summary = run_batch(path, out, workers=1)
    assert summary.exit_code == 0, summary.format()
    keys = [json.loads(line)["id"] for line in lines_of(out)]
    assert sorted(keys) == ["cube-000", "line:3", "line:4"]
    records = read_results(out)
    assert "not valid JSON" in records["line:3"]["result"]["reason"]
    assert (
        "reserved" in records["line:4"]["result"]["reason"]
        and "'line:3'" in records["line:4"]["result"]["reason"]
    )
    before = out.read_bytes()
    again = run_batch(path, out, workers=1)
    assert again.exit_code == 0 and again.written == 0 and out.read_bytes() == before


def test_results_agree_with_planning_in_this_process(tmp_path):
    """A batch returns what plan_job returns here: same status, attitude and (seeded IK) joints."""
    jobs = [cube_job(i) for i in range(4)]
    out = tmp_path / "results.jsonl"
    log = io.StringIO()  # not a terminal: plain progress lines (here after every result)
    run_batch(write_jsonl(tmp_path / "jobs.jsonl", jobs), out, workers=2, stream=log, progress_interval_s=0)
    progress = [line for line in log.getvalue().splitlines() if " jobs (" in line]
    assert [int(line.split()[2].split("/")[0]) for line in progress] == [1, 2, 3, 4]
    assert progress[-1].startswith("handplan batch: 4/4 jobs (100%), ") and "grasps/s" in progress[-1]
    records = read_results(out)
    for job in jobs:
        here = plan_job(job_from_dict(job))
        there = check_record_matches_job(records[job["id"]], job)
        assert there.status == here.status
        np.testing.assert_allclose(there.gravity_dir_O, here.gravity_dir_O, atol=DIR_TOL)
        assert there.q.keys() == here.q.keys()
        np.testing.assert_allclose(list(there.q.values()), list(here.q.values()), atol=Q_TOL)


def test_progress_counts_every_line_when_a_task_carries_several_jobs(tmp_path):
    # Jobs the planner rejects at once (an unknown hand) take microseconds, so after the first result the
    # run packs up to CHUNK_MAX of them into one task: its lines come back, and are written, together.
    jobs = [dict(cube_job(i), hand="no_such_hand") for i in range(40)]
    out = tmp_path / "results.jsonl"
    log = io.StringIO()
    summary = run_batch(
        write_jsonl(tmp_path / "jobs.jsonl", jobs), out, workers=1, stream=log, progress_interval_s=0
    )
    assert summary.written == len(lines_of(out)) == 40 and summary.counts == {INVALID: 40}
    progress = [line for line in log.getvalue().splitlines() if " jobs (" in line]
    counts = [int(line.split()[2].split("/")[0]) for line in progress]
    assert counts == list(range(1, 41))  # one step per line written, whatever the task sizes
    assert progress[-1].startswith("handplan batch: 40/40 jobs (100%), ") and "invalid 40" in progress[-1]


@pytest.mark.slow
def test_resume_after_sigkill_plans_each_job_exactly_once(tmp_path):
    n = 48
    jobs = [cube_job(i) for i in range(n)]
    path = write_jsonl(tmp_path / "jobs.jsonl", jobs)
    out = tmp_path / "results.jsonl"
    proc = start_batch(path, out, "--workers", "2")
    try:
        wait_for_lines(proc, out, 5)
        workers = psutil.Process(proc.pid).children(recursive=True)
        proc.send_signal(signal.SIGKILL)
        proc.wait(EXIT_WAIT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL
    # Orphaned workers notice their parent died and exit by themselves.
    assert reap(workers) == []
    first = out.read_bytes()
    first_keys = {json.loads(line)["id"] for line in first.splitlines(keepends=True) if line.endswith(b"\n")}
    assert 5 <= len(first_keys) < n, "the kill should land mid-batch"
    # Simulate a kill in the middle of a write: a torn line at the end.
    with out.open("ab") as f:
        f.write(b'{"id":"cube-047","source":"jobs.jsonl:48","result":{"status":"o')
    done = subprocess.run(batch_cmd(path, out, "--workers", "2"), cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "cut a torn last line" in done.stdout
    assert f"{n - len(first_keys)} written this run" in done.stdout
    data = out.read_bytes()
    assert data.endswith(b"\n") and data.startswith(first)  # the first run's lines are kept as they were
    keys = [json.loads(line)["id"] for line in data.splitlines()]  # every line is complete JSON
    assert sorted(keys) == sorted(j["id"] for j in jobs)  # each id exactly once
    records = read_results(out)
    for job in jobs:
        check_record_matches_job(records[job["id"]], job)


@pytest.mark.slow
def test_a_killed_worker_is_replaced_and_its_jobs_redone(tmp_path):
    n = 48
    jobs = [cube_job(i) for i in range(n)]
    path = write_jsonl(tmp_path / "jobs.jsonl", jobs)
    out = tmp_path / "results.jsonl"
    proc = start_batch(path, out, "--workers", "2")
    try:
        wait_for_lines(proc, out, 3)
        children = psutil.Process(proc.pid).children(recursive=True)
        pool_workers = [p for p in children if "spawn_main" in " ".join(p.cmdline())]
        assert len(pool_workers) == 2
        pool_workers[0].kill()  # e.g. the OOM killer, or a segfault in a solver
        stdout, stderr = proc.communicate(timeout=KILL_WAIT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    assert f"{n} written this run" in stdout
    keys = [json.loads(line)["id"] for line in out.read_bytes().splitlines()]
    assert sorted(keys) == sorted(j["id"] for j in jobs)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("sig", "engine", "group"),
    [
        (signal.SIGTERM, "local", False),  # `kill PID`
        (signal.SIGINT, "local", True),  # Ctrl-C on a terminal: the whole process group gets SIGINT
        (signal.SIGINT, "dask", True),
    ],
)
def test_sigterm_and_sigint_stop_cleanly_and_resume(tmp_path, sig, engine, group):
    n = 48
    jobs = [cube_job(i) for i in range(n)]
    path = write_jsonl(tmp_path / "jobs.jsonl", jobs)
    out = tmp_path / "results.jsonl"
    proc = start_batch(path, out, "--workers", "2", "--engine", engine)
    try:
        wait_for_lines(proc, out, 3)
        workers = psutil.Process(proc.pid).children(recursive=True)
        if group:
            os.killpg(proc.pid, sig)  # the group start_batch created: the batch and its workers
        else:
            proc.send_signal(sig)
        _, stderr = proc.communicate(timeout=EXIT_WAIT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 128 + sig, stderr
    assert f"interrupted by {signal.Signals(sig).name}" in stderr and "Re-run the same command" in stderr
    assert "Traceback" not in stderr  # workers did not die of the Ctrl-C: the parent stopped them
    assert reap(workers) == []  # no stray workers
    data = out.read_bytes()
    assert data.endswith(b"\n")  # a clean stop leaves no torn line
    first = [json.loads(line)["id"] for line in data.splitlines()]
    assert len(first) == len(set(first)) < n
    done = subprocess.run(batch_cmd(path, out, "--workers", "2"), cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert f"{n - len(first)} written this run" in done.stdout
    keys = [json.loads(line)["id"] for line in out.read_bytes().splitlines()]
    assert sorted(keys) == sorted(j["id"] for j in jobs)


@pytest.mark.slow
def test_local_and_dask_engines_give_the_same_results(tmp_path):
    jobs = [cube_job(i) for i in range(8)]
    path = write_jsonl(tmp_path / "jobs.jsonl", jobs, ('{"id": "bad", "hand": "no_such_hand"}',))
    local = run_batch(path, tmp_path / "local.jsonl", workers=2, engine="local")
    dask = run_batch(path, tmp_path / "dask.jsonl", workers=2, engine="dask")
    assert local.exit_code == dask.exit_code == 0, (local.format(), dask.format())
    a, b = read_results(tmp_path / "local.jsonl"), read_results(tmp_path / "dask.jsonl")
    assert a.keys() == b.keys() == {j["id"] for j in jobs} | {"bad"}
    assert a["bad"]["result"]["reason"] == b["bad"]["result"]["reason"]
    for job in jobs:
        ra, rb = check_record_matches_job(a[job["id"]], job), check_record_matches_job(b[job["id"]], job)
        assert ra.status == rb.status
        np.testing.assert_allclose(ra.gravity_dir_O, rb.gravity_dir_O, atol=DIR_TOL)
        assert ra.q.keys() == rb.q.keys()
        np.testing.assert_allclose(list(ra.q.values()), list(rb.q.values()), atol=Q_TOL)
        np.testing.assert_allclose(ra.X_WO, rb.X_WO, atol=Q_TOL)


def test_workers_must_be_positive(tmp_path):
    path = write_jsonl(tmp_path / "jobs.jsonl", [cube_job(0)])
    with pytest.raises(JobError, match="workers"):
        run_batch(path, tmp_path / "r.jsonl", workers=0)
    with pytest.raises(JobError, match="engine"):
        run_batch(path, tmp_path / "r.jsonl", engine="ray")
    assert not (tmp_path / "r.jsonl").exists()


# ------------------------------------------------------------------- job fingerprints (issue 10, item 4)
def batch_main(jobs: Path, out: Path, *extra: str) -> int:
    return main(["batch", str(jobs), "--out", str(out), *extra])


def written_otherwise(job: dict) -> dict:
    """The same job as another person would write it: keys and contacts in reverse order, integers for
    whole floats, options at their defaults written out."""
    j = {k: job[k] for k in reversed(list(job))}
    j["contacts"] = {f: job["contacts"][f] for f in reversed(list(job["contacts"]))}
    j["object"] = {k: job["object"][k] for k in reversed(list(job["object"]))}
    if isinstance(j.get("friction"), float) and j["friction"].is_integer():
        j["friction"] = int(j["friction"])
    j["contacts"] = {f: [0 if x == 0 else x for x in p] for f, p in j["contacts"].items()}
    j.setdefault("contact_tolerance", 0.001)
    return j


def test_records_carry_their_jobs_fingerprint_and_a_job_written_otherwise_resumes(tmp_path, capsys):
    jobs = [cube_job(i) for i in range(4)]  # ok, friction_infeasible, torque_exceeded, ok with μ = 1
    path = write_jsonl(tmp_path / "jobs.jsonl", jobs, ("{not json",))
    out = tmp_path / "results.jsonl"
    assert batch_main(path, out) == 0
    records = read_results(out)
    for job in jobs:
        assert records[job["id"]]["job_fingerprint"] == job_fingerprint(job_from_dict(job))
    assert re.fullmatch(r"[0-9a-f]{64}", records["line:5"]["job_fingerprint"])  # error records too
    # The same jobs written otherwise, from another folder: the same jobs, so nothing is planned again.
    (tmp_path / "moved").mkdir()
    again = write_jsonl(
        tmp_path / "moved" / "jobs.jsonl", [written_otherwise(j) for j in jobs], ("{not json",)
    )
    before = out.read_bytes()
    capsys.readouterr()
    assert batch_main(again, out) == 0
    assert "0 written this run" in capsys.readouterr().out and out.read_bytes() == before


def test_resume_onto_records_of_other_jobs_stops_with_exit_2(tmp_path, capsys):
    jobs = [cube_job(i) for i in range(3)]
    out = tmp_path / "results.jsonl"
    assert batch_main(write_jsonl(tmp_path / "jobs.jsonl", jobs), out) == 0
    before = out.read_bytes()
    # Another jobs file with the same ids: another hand's, another object's jobs.
    other = [dict(cube_job(i + 3), id=j["id"]) for i, j in enumerate(jobs)]
    capsys.readouterr()
    assert batch_main(write_jsonl(tmp_path / "other_jobs.jsonl", other), out) == 2
    err = capsys.readouterr().err
    assert "3 job(s)" in err and all(repr(j["id"]) in err for j in jobs)
    assert str(out) in err and "--out" in err and "Traceback" not in err
    assert out.read_bytes() == before  # nothing planned, nothing written
    # One job edited since (its mass): that id alone is named.
    edited = [*jobs[:2], dict(jobs[2], object=dict(jobs[2]["object"], mass=0.3))]
    assert batch_main(write_jsonl(tmp_path / "edited.jsonl", edited), out) == 2
    err = capsys.readouterr().err
    assert "1 job(s)" in err and repr(jobs[2]["id"]) in err and repr(jobs[0]["id"]) not in err
    assert out.read_bytes() == before


def test_records_without_a_fingerprint_are_kept_unchecked_and_counted(tmp_path, capsys):
    jobs = [cube_job(i) for i in range(2)]
    path = write_jsonl(tmp_path / "jobs.jsonl", jobs)
    out = tmp_path / "results.jsonl"
    assert batch_main(path, out) == 0
    old = b"".join(
        (json.dumps({k: v for k, v in json.loads(line).items() if k != "job_fingerprint"}) + "\n").encode()
        for line in lines_of(out)
    )  # as an older handplan wrote them
    out.write_bytes(old)
    capsys.readouterr()
    assert batch_main(path, out) == 0
    stdout = capsys.readouterr().out
    assert (
        "0 written this run" in stdout
        and "2 job(s) were skipped on older records without a job fingerprint" in stdout
    )
    assert out.read_bytes() == old


def test_fingerprint_is_the_planners_input_not_its_spelling(tmp_path):
    """Equal for what the planner cannot tell apart; different for anything it would plan differently."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    cube_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
    (tmp_path / "a" / "thing.obj").write_text(cube_obj)
    (tmp_path / "b" / "thing.obj").write_text(cube_obj)
    base = {
        "hand": "trifinger",
        "object": {"shape": "mesh", "file": "thing.obj", "scale": 0.05, "com": [0.01, 0.01, 0.01]},
        "contacts": {
            "finger0": [0.0, 0.01, 0.01],
            "finger120": [0.01, 0.0, 0.01],
            "finger240": [0.01, 0.01, 0.0],
        },
    }

    def fp(d: dict, folder: str = "a") -> str:
        return job_fingerprint(job_from_dict(d, base_dir=tmp_path / folder))

    ref = fp(base)
    assert fp(dict(base, id="another-id")) == ref
    assert fp(base, "b") == ref  # the same mesh bytes elsewhere: the same object
    assert fp(dict(base, object=dict(base["object"], mass=0.1))) == ref  # the default mass written out
    assert fp(dict(base, ik={"restarts": 20, "seed": 0, "collision": True})) == ref  # default options
    assert fp(dict(base, contacts={**base["contacts"], "finger0": [-0.0, 0.01, 0.01]})) == ref
    moved = {**base["contacts"], "finger0": [0.0, 0.01, 0.01 + 1e-9]}  # a nanometre is another contact
    for changed in (
        dict(base, contacts=moved),
        dict(base, friction=0.5),
        dict(base, object=dict(base["object"], scale=0.051)),
        dict(base, ik={"seed": 1}),
        dict(base, hand="allegro_right"),
    ):
        assert fp(changed) != ref, changed
    (tmp_path / "b" / "thing.obj").write_text(cube_obj.replace("v 0 0 1", "v 0 0 2"))
    assert fp(base, "b") != ref  # the mesh file changed


def test_batch_out_a_folder_or_under_a_file_exits_2(tmp_path, capsys):
    path = write_jsonl(tmp_path / "jobs.jsonl", [cube_job(0)])
    assert batch_main(path, tmp_path) == 2
    err = capsys.readouterr().err
    assert str(tmp_path) in err and "is a folder" in err
    (tmp_path / "afile").write_text("")
    assert batch_main(path, tmp_path / "afile" / "results.jsonl") == 2
    err = capsys.readouterr().err
    assert str(tmp_path / "afile") in err and "is a file, not a folder" in err


def test_a_task_sent_to_a_pool_whose_worker_just_died_comes_back_as_lost_not_raised(tmp_path):
    # The race the kill test sometimes hits: a worker dies between wait() and the next submit(). The
    # submit must not raise; the chunk must come back from wait() as lost to a broken pool (then retried).
    import concurrent.futures as cf

    from handplan.run.batch._local import LocalEngine

    path = write_jsonl(tmp_path / "jobs.jsonl", [cube_job(0)])
    entries = read_jobs(path)
    eng = LocalEngine(1, None)
    try:
        for p in psutil.Process().children(recursive=True):
            if "spawn_main" in " ".join(p.cmdline()):
                p.kill()
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:  # the pool notices the death
            try:
                eng.pool.submit(int, 0).result(timeout=1)
            except cf.process.BrokenProcessPool:
                break
            except cf.TimeoutError:
                pass
        eng.submit(entries)
        back = eng.wait(5.0)
        assert [e.key for e, _ in back] == [entries[0].key]
        assert eng.restart_needed(back[0][1])
        assert [e.key for e in eng.restart()] == []  # nothing else was in flight
    finally:
        eng.close(interrupted=True)


PINCH_SEARCH = {  # examples/jobs/search_panda.yaml, two grasps
    "hand": "panda",
    "object": {"shape": "box", "size": [0.04, 0.04, 0.10], "mass": 0.3},
    "friction": 0.8,
    "allowed": [{"box": [[-0.05, -0.05, -0.03], [0.05, 0.05, 0.03]]}],
    "search": {"top": 2, "seed": 0},
}


def test_batch_runs_search_jobs_beside_plan_jobs_on_both_engines_and_resumes(tmp_path):
    """A job without contacts is a search: its record holds every grasp in full, each a sound plan."""
    jobs = [cube_job(0), cube_job(3), {"id": "pinch", **PINCH_SEARCH}]
    bad = '{"id": "bad-search", "hand": "panda", "object": {"shape": "sphere", "radius": 0.03}, "search": {"tops": 1}}'
    path = write_jsonl(tmp_path / "jobs.jsonl", jobs, (bad,))
    records = {}
    for engine in ENGINES:
        out = tmp_path / f"{engine}.jsonl"
        summary = run_batch(path, out, workers=2, engine=engine)
        assert summary.exit_code == 0 and summary.written == 4, summary.format()
        records[engine] = read_results(out)
        again = run_batch(path, out, workers=1, engine=engine)  # resumed: nothing planned twice
        assert again.written == 0 and again.already_done == 4
        assert len(lines_of(out)) == 4
    a, b = records["local"], records["dask"]
    assert a["bad-search"]["error"] == ERROR_JOB and "tops" in a["bad-search"]["result"]["reason"]
    allowed = regions_from_list(PINCH_SEARCH["allowed"], "allowed")
    for rec in (a["pinch"], b["pinch"]):
        assert rec["kind"] == "search" and rec["result"]["status"] == "ok"
        grasps = rec["result"]["grasps"]
        assert [g["search"]["rank"] for g in grasps] == [1, 2]
        for g in grasps:  # each a real, sound plan of this object inside the allowed box
            r = SearchGrasp.from_dict(g).result
            assert r.ok and r.hand == "panda" and r.object["size"] == PINCH_SEARCH["object"]["size"]
            assert admissible(np.asarray(r.contacts_O), allowed, ()).all()
            assert check_plan(r) == []
    for g, h in zip(a["pinch"]["result"]["grasps"], b["pinch"]["result"]["grasps"], strict=True):
        np.testing.assert_allclose(g["contacts_O"], h["contacts_O"], atol=1e-9)
    for job in jobs[:2]:  # the plan jobs beside it are plans, not searches
        assert "kind" not in a[job["id"]]
        check_record_matches_job(a[job["id"]], job)


def test_a_search_job_edited_since_its_record_stops_the_resume(tmp_path):
    path = write_jsonl(tmp_path / "jobs.jsonl", [{"id": "pinch", **PINCH_SEARCH}])
    out = tmp_path / "out.jsonl"
    assert run_batch(path, out, workers=1).written == 1
    edited = {**PINCH_SEARCH, "search": {"top": 1, "seed": 0}}
    write_jsonl(path, [{"id": "pinch", **edited}])
    with pytest.raises(JobError, match="pinch"):
        run_batch(path, out, workers=1)
    assert len(lines_of(out)) == 1
