"""Batches: plan many jobs on local worker processes or a Dask cluster, resumably (docs/batch.md).

``handplan batch JOBS --out RESULTS.jsonl`` reads JOBS — a JSONL file (one job a line: the job-file
schema plus an ``id``) or a folder of YAML job files (the id is the file stem) — and appends one line per
job to RESULTS.jsonl::

    {"id": "cube-17", "source": "jobs.jsonl:17", "job_fingerprint": "9f2c...", "result": {...}}

A job that cannot be planned at all (a malformed line, an unknown hand, a contact off the surface, a
duplicate id) gets an *error record*: the same shape, a result with status ``invalid`` and a reason,
and ``"error": "job"``. One bad job never stops the batch.

Nothing is lost: workers return results, and the parent process alone appends them, one complete line
per job, flushed and fsync'd as each task's results arrive. Re-running the same command after a kill
(SIGINT, SIGTERM or SIGKILL) plans only the jobs without a line; a torn last line left by a kill mid-write
is cut off first.
SIGINT/SIGTERM stop the submission, write what finishes within a grace period and exit with 130/143.

Each record carries its job's fingerprint (``handplan.run.fingerprint``: a hash of the normalized job). A
resume skips a job only when its record's fingerprint is the job's: if a record with the job's id holds
another job (the results of another jobs file, or a job edited since), the batch stops before planning
anything (JobError: exit 2) and names the ids. Records without a fingerprint (older files) are kept
unchecked and counted in the summary.

An *internal* error (an unexpected exception in the planner, i.e. a bug, or a worker process that died
planning the job) is not a result: it is reported, not written, so a re-run retries the job.

Workers are long-lived processes (a ``spawn`` process pool, or Dask worker processes); the hand models
that :func:`handplan.robot.ik.get_hand_model` and the torque module cache per process are built once per
worker and reused by every job it plans.

The package's parts: :mod:`~handplan.run.batch._read_jobs` (JOBS → :class:`BatchJob` entries),
:mod:`~handplan.run.batch._results_file` (the locked, fsync'd results file; torn-line repair; the
fingerprint check on resume), :mod:`~handplan.run.batch._worker` (what a worker process runs),
:mod:`~handplan.run.batch._engine` (what the run asks of an engine), :mod:`~handplan.run.batch._local` and
:mod:`~handplan.run.batch._dask` (the engines), :mod:`~handplan.run.batch._run` (the queue and the run
loop), :mod:`~handplan.run.batch._summary` (:class:`BatchSummary`, exit codes) and
:mod:`~handplan.run.batch._progress` (the bar or progress lines).
"""

from __future__ import annotations

from handplan.run.batch._local import local_pool, warm_local_pool
from handplan.run.batch._read_jobs import LINE_KEY_PREFIX, BatchJob, read_jobs
from handplan.run.batch._results_file import ERROR_JOB, read_results
from handplan.run.batch._run import ENGINES, run_batch, run_batch_cli
from handplan.run.batch._summary import BatchSummary
from handplan.run.fingerprint import job_fingerprint

__all__ = [
    "ENGINES",
    "ERROR_JOB",
    "LINE_KEY_PREFIX",
    "BatchJob",
    "BatchSummary",
    "job_fingerprint",
    "local_pool",
    "read_jobs",
    "read_results",
    "run_batch",
    "run_batch_cli",
    "warm_local_pool",
]
