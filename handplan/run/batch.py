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
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import json
import math
import multiprocessing
import os
import signal
import sys
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from handplan.errors import HandplanError, JobError
from handplan.results import INVALID, STATUSES, PlanResult
from handplan.run.fingerprint import job_fingerprint, raw_fingerprint
from handplan.run.jobs import Job, job_from_dict, load_job
from handplan.run.paths import os_error_reason, writable_file

__all__ = [
    "ENGINES",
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

ENGINES = ("local", "dask")
JOB_FILE_SUFFIXES = (".yaml", ".yml")  # job files a JOBS folder may hold
LINE_KEY_PREFIX = "line:"  # record id of a JSONL line without a usable id: "line:<n>" (1-based)
ERROR_JOB = "job"  # the "error" of a record whose job could not be planned (bad input)
MP_CONTEXT = "spawn"  # start method of local workers: no fork of a process that has Drake loaded
PREFETCH_PER_WORKER = 2  # tasks in flight per worker: keeps workers busy, keeps a stop prompt [-]
CHUNK_TARGET_S = 0.05  # a task carries as many jobs as take about this long on a worker [s]
CHUNK_MAX = 16  # ... but never more than this many jobs
POLL_S = 0.2  # how often the parent wakes to check for a stop request [s]
DASK_POLL_S = 0.01  # longest wait between checks of Dask's as_completed queue [s]
DASK_PREFETCH_PER_THREAD = 4  # Dask tasks in flight per worker thread: covers the scheduler round trip [-]
DASK_CAPACITY_REFRESH_S = 5.0  # how often the number of Dask worker threads is asked again [s]
STOP_GRACE_S = 10.0  # after SIGINT/SIGTERM, how long in-flight jobs may still finish [s]
PROGRESS_INTERVAL_S = 10.0  # period of the plain progress lines when stderr is not a terminal [s]
MAX_WORKER_DEATHS = 2  # a job in flight when this many worker processes died is given up (this run)
POOL_WARM_TIMEOUT_S = 300.0  # longest wait for every local worker to start and build its models [s]
EXIT_COMPLETE = 0  # every job has a line (whatever the plan statuses)
EXIT_INTERNAL = 1  # some jobs hit an internal error and have no line; re-running retries them
EXIT_SIGNAL_BASE = 128  # interrupted by signal s: exit 128 + s (130 SIGINT, 143 SIGTERM)
CHANGED_IDS_SHOWN = 5  # ids named in the message about records of other jobs
# (A batch that cannot run at all raises JobError: the CLI exits 2.)
DASK_DASHBOARD = None  # LocalCluster dashboard address (None: no dashboard; bokeh is not a dependency)


# ------------------------------------------------------------------------------------------------ jobs
@dataclass(frozen=True)
class BatchJob:
    """One entry of a batch: a validated job, or the reason it could not be read.

    Attributes:
        key: the record id: the job's id (JSONL), the file stem (folder), or ``line:<n>`` for a JSONL
            line without a usable id, or the file name for a second file with the same stem.
        source: where the job came from, ``file.jsonl:<line>`` or the job file's name.
        job: the :class:`~handplan.run.jobs.Job`, or None when ``error`` is set.
        error: why the job could not be read (becomes an error record), or None.
        fingerprint: the job's fingerprint (:func:`job_fingerprint`; for an entry with ``error``, a hash
            of what was read); "" to have :func:`run_batch` compute it.
    """

    key: str
    source: str
    job: Job | None = None
    error: str | None = None
    fingerprint: str = ""

    def with_fingerprint(self) -> BatchJob:
        """Return the entry with its fingerprint filled in."""
        if self.fingerprint:
            return self
        if self.job is not None:
            return replace(self, fingerprint=job_fingerprint(self.job))
        return replace(self, fingerprint=raw_fingerprint(str(self.error).encode()))


def _read_jsonl(path: Path) -> list[BatchJob]:
    entries: list[BatchJob] = []
    first_line: dict[str, int] = {}
    with path.open("rb") as f:
        for n, raw in enumerate(f, start=1):
            source = f"{path.name}:{n}"
            fallback = f"{LINE_KEY_PREFIX}{n}"
            if not raw.strip():
                continue
            try:
                data = json.loads(raw)
            except (UnicodeDecodeError, json.JSONDecodeError) as e:
                error = f"{source} is not valid JSON: {e}"
                entries.append(BatchJob(fallback, source, error=error, fingerprint=raw_fingerprint(raw)))
                continue
            fingerprint = raw_fingerprint(data)  # until the job validates
            raw_id = data.get("id") if isinstance(data, dict) else None
            if isinstance(raw_id, bool) or not isinstance(raw_id, str | int) or str(raw_id) == "":
                why = "has no 'id'" if raw_id is None else f"has id {raw_id!r}"
                why += "; each JSONL job needs a unique string id"
                entries.append(BatchJob(fallback, source, error=f"{source} {why}", fingerprint=fingerprint))
                continue
            key = str(raw_id)
            if key in first_line:
                entries.append(
                    BatchJob(
                        fallback,
                        source,
                        error=(
                            f"{source}: duplicate id {key!r} (first on line {first_line[key]}); ids must be "
                            "unique, so this line was not planned"
                        ),
                        fingerprint=fingerprint,
                    )
                )
                continue
            first_line[key] = n
            try:
                job = job_from_dict(data, base_dir=path.resolve().parent, source=source)
            except HandplanError as e:
                entries.append(BatchJob(key, source, error=str(e), fingerprint=fingerprint))
                continue
            entries.append(BatchJob(key, source, job=job).with_fingerprint())
    return entries


def _read_folder(folder: Path) -> list[BatchJob]:
    files = sorted(p for p in folder.iterdir() if p.suffix in JOB_FILE_SUFFIXES and p.is_file())
    entries: list[BatchJob] = []
    first_file: dict[str, str] = {}
    for path in files:
        key = path.stem
        try:
            fingerprint = raw_fingerprint(path.read_bytes())  # until the job validates
        except OSError:
            fingerprint = raw_fingerprint(str(path.absolute()).encode())
        if key in first_file:
            entries.append(
                BatchJob(
                    path.name,
                    path.name,
                    error=(
                        f"{path.name}: duplicate id {key!r} (also {first_file[key]}); in a folder the "
                        "file stem is the id, so this file was not planned"
                    ),
                    fingerprint=fingerprint,
                )
            )
            continue
        first_file[key] = path.name
        try:
            job = load_job(path)
        except HandplanError as e:
            entries.append(BatchJob(key, path.name, error=str(e), fingerprint=fingerprint))
            continue
        if job.id is not None and job.id != key:
            entries.append(
                BatchJob(
                    key,
                    path.name,
                    error=(
                        f"{path.name}: id {job.id!r} differs from the file stem {key!r}; "
                        "in a folder the stem is the id"
                    ),
                    fingerprint=fingerprint,
                )
            )
            continue
        entries.append(BatchJob(key, path.name, job=replace(job, id=key)).with_fingerprint())
    return entries


def read_jobs(source: str | Path) -> list[BatchJob]:
    """Read a batch's jobs: a JSONL file (one job a line, with an ``id``) or a folder of YAML job files.

    Bad entries do not raise: each becomes a :class:`BatchJob` with ``error`` set (malformed JSON or YAML,
    a missing or duplicate id, a key the job schema does not accept). The first of two jobs with the
    same id is kept.

    Raises:
        JobError: ``source`` does not exist, or is a folder with no ``*.yaml``/``*.yml`` files.
    """
    path = Path(source)
    try:
        if path.is_dir():
            entries = _read_folder(path)
            if not entries:
                raise JobError(f"job folder {str(path)!r} has no job files ({', '.join(JOB_FILE_SUFFIXES)})")
            return entries
        if not path.exists():
            raise JobError(
                f"jobs {str(path)!r} do not exist; give a JSONL file or a folder of YAML job files"
            )
        return _read_jsonl(path)
    except OSError as e:
        where = path if e.filename is None else Path(e.filename)
        raise JobError(f"cannot read the jobs {str(where)!r}: {os_error_reason(e, where)}") from None


# --------------------------------------------------------------------------------------------- records
def _record_line(
    key: str, source: str, fingerprint: str, result: PlanResult, error: str | None = None
) -> bytes:
    """One results line (JSON, no NaN, ends with a newline)."""
    record: dict[str, Any] = {"id": key, "source": source, "job_fingerprint": fingerprint}
    if error is not None:
        record["error"] = error
    record["result"] = result.to_dict()
    return (json.dumps(record, separators=(",", ":"), allow_nan=False, ensure_ascii=False) + "\n").encode()


@dataclass(frozen=True)
class _Outcome:
    """What a worker sends back: the line to write, or an internal error (nothing to write)."""

    key: str
    status: str | None
    line: bytes | None
    internal_error: str | None = None
    seconds: float = 0.0  # the worker's wall time on this job [s]


def _plan_chunk(items: Sequence[tuple[Job, str, str, str]]) -> list[_Outcome]:
    """Plan (job, key, source, fingerprint) items in a worker, one outcome each (module level: picklable).

    Several short jobs per task keep the parent's per-task work (pickling, the pool's pipes, futures)
    from taking a core's share the workers need.
    """
    out = []
    for job, key, source, fingerprint in items:
        t0 = time.perf_counter()
        outcome = _plan_entry(job, key, source, fingerprint)
        out.append(replace(outcome, seconds=time.perf_counter() - t0))
    return out


def _plan_entry(job: Job, key: str, source: str, fingerprint: str) -> _Outcome:
    """Plan one job in a worker process (module level so the pool and Dask can pickle it)."""
    from handplan.run.planner import plan_job

    try:
        result = plan_job(job)
        error = None
    except HandplanError as e:
        result = PlanResult.invalid(str(e))
        error = ERROR_JOB
    except Exception as e:  # a bug: reported by the parent, not written, retried by a re-run
        return _Outcome(key, None, None, internal_error=f"{type(e).__name__}: {e}")
    try:
        line = _record_line(key, source, fingerprint, result, error)
    except (TypeError, ValueError) as e:
        return _Outcome(key, None, None, internal_error=f"result is not JSON-serializable: {e}")
    return _Outcome(key, result.status, line)


def _job_of(entry: BatchJob) -> Job:
    if entry.job is None:
        raise JobError(f"job {entry.key!r} has nothing to plan: {entry.error}")
    return entry.job


def _read_done(path: Path) -> tuple[dict[str, str | None], int]:
    """Id → job fingerprint of each complete line in the results file, and the bytes up to the last one.

    The fingerprint is None for an older record without one. Of two lines with one id, the last counts.

    Raises:
        JobError: a complete line (one ending in a newline) is not a JSON record with an ``id``.
    """
    done: dict[str, str | None] = {}
    good = 0
    if not path.exists():
        return done, good
    with path.open("rb") as f:
        for n, raw in enumerate(f, start=1):
            if not raw.endswith(b"\n"):
                break  # a torn last line: cut off and redone
            try:
                record = json.loads(raw)
                key = record["id"]
                fingerprint = record.get("job_fingerprint")
                if not isinstance(key, str) or not isinstance(record["result"], dict):
                    raise TypeError
                if fingerprint is not None and not isinstance(fingerprint, str):
                    raise TypeError
            except (ValueError, KeyError, TypeError):
                raise JobError(
                    f"results file {str(path)!r} line {n} is not a handplan batch record "
                    '({"id": ..., "result": {...}}); give a new --out file or repair that line'
                ) from None
            done[key] = fingerprint
            good += len(raw)
    return done, good


def read_results(path: str | Path) -> dict[str, dict[str, Any]]:
    """Read a batch's results file: id → record (``{"id", "source", "result", ["error"]}``).

    A torn last line (left by a kill mid-write) is ignored. If an id appears twice, the last line wins.
    """
    records: dict[str, dict[str, Any]] = {}
    with Path(path).open("rb") as f:
        for raw in f:
            if raw.endswith(b"\n"):
                record = json.loads(raw)
                records[record["id"]] = record
    return records


class _ResultsFile:
    """The single writer: an append-only results file, locked, torn tail cut, every append fsync'd."""

    def __init__(self, path: Path) -> None:
        self.path = writable_file(path, "results file")
        created = not path.exists()
        try:
            self.fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_APPEND, 0o644)
        except OSError as e:
            raise JobError(
                f"cannot open the results file {str(path)!r}: {os_error_reason(e, path)}"
            ) from None
        try:
            self._lock()
            self.fingerprints, good = _read_done(path)
            self.done = set(self.fingerprints)
            size = os.fstat(self.fd).st_size
            self.cut_bytes = size - good
            if self.cut_bytes:
                os.ftruncate(self.fd, good)
                os.fsync(self.fd)
            if created:
                _fsync_dir(path.parent)
        except BaseException:
            os.close(self.fd)
            raise

    def _lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock, one batch per results file is up to the user
            return
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise JobError(
                f"results file {str(self.path)!r} is being written by another handplan batch; "
                "wait for it or give another --out"
            ) from None

    def append(self, line: bytes) -> None:
        view = memoryview(line)
        while view:
            n = os.write(self.fd, view)
            view = view[n:]
        os.fsync(self.fd)

    def close(self) -> None:
        os.close(self.fd)


def _fsync_dir(folder: Path) -> None:
    with contextlib.suppress(OSError):  # not every platform can open a directory
        fd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


# ------------------------------------------------------------------------------------------- local pool
def _exit_when_parent_dies() -> None:
    parent = multiprocessing.parent_process()
    if parent is None:
        return
    parent.join()  # returns when the parent's sentinel closes, i.e. the parent died (even by SIGKILL)
    os._exit(EXIT_SIGNAL_BASE + signal.SIGTERM)


def _init_worker(warm_jobs: Sequence[Job] = ()) -> None:
    """Worker start: the parent handles Ctrl-C; die with the parent; optionally build hand models."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_when_parent_dies, name="handplan-parent-watch", daemon=True).start()
    _warm_worker(warm_jobs)


def _warm_worker(warm_jobs: Sequence[Job] = ()) -> int:
    """Import the planner and plan ``warm_jobs`` once, so their hand models are cached; returns the pid."""
    from handplan.run.planner import plan_job

    for job in warm_jobs:
        with contextlib.suppress(Exception):
            plan_job(job)
    return os.getpid()


@contextlib.contextmanager
def _children_ignore_sigint() -> Iterator[None]:
    """Ignore SIGINT while worker processes are started, so that they inherit SIG_IGN across exec.

    A Ctrl-C on a terminal goes to the whole process group; the workers must not die of it (the parent
    stops the batch and lets in-flight jobs finish). A SIGINT arriving inside this short window is lost.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _start_all_workers(pool: cf.ProcessPoolExecutor, workers: int) -> None:
    """Make a spawn pool start all its processes now (it starts one per submit while none is idle)."""
    with _children_ignore_sigint():
        for _ in range(workers):
            pool.submit(os.getpid)


def local_pool(workers: int, warm_jobs: Sequence[Job] = ()) -> cf.ProcessPoolExecutor:
    """Start a process pool of ``workers`` spawned processes (Drake is never forked), optionally warm.

    Each worker ignores SIGINT (the parent stops the batch), exits when the parent dies, and plans
    ``warm_jobs`` at start so that the hand models those jobs need are built before timing starts.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise JobError(f"workers must be an integer ≥ 1, got {workers!r}")
    return cf.ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context(MP_CONTEXT),
        initializer=_init_worker,
        initargs=(tuple(warm_jobs),),
    )


def warm_local_pool(
    pool: cf.ProcessPoolExecutor, workers: int, timeout_s: float = POOL_WARM_TIMEOUT_S
) -> None:
    """Block until all ``workers`` processes of ``pool`` have started and run their initializer."""
    pids: set[int] = set()
    deadline = time.monotonic() + timeout_s
    while len(pids) < workers:
        if time.monotonic() > deadline:
            raise TimeoutError(f"only {len(pids)} of {workers} workers started within {timeout_s:g} s")
        futures = [pool.submit(os.getpid) for _ in range(workers)]
        pids.update(f.result(timeout=timeout_s) for f in futures)


def _terminate_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel queued jobs and end its worker processes (by pid) without waiting."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        with contextlib.suppress(Exception):
            p.terminate()
    for p in processes:
        with contextlib.suppress(Exception):
            p.join(timeout=STOP_GRACE_S)


def _items(chunk: list[BatchJob]) -> list[tuple[Job, str, str, str]]:
    return [(_job_of(e), e.key, e.source, e.fingerprint) for e in chunk]


def _pair(
    chunk: list[BatchJob], result: list[_Outcome] | BaseException
) -> list[tuple[BatchJob, _Outcome | BaseException]]:
    """Each job of a finished task with its outcome (or the task's exception, for all of them)."""
    if isinstance(result, BaseException):
        return [(e, result) for e in chunk]
    if len(result) != len(chunk):
        err = RuntimeError(f"a task of {len(chunk)} jobs returned {len(result)} outcomes")
        return [(e, err) for e in chunk]
    return list(zip(chunk, result, strict=True))


def _chunk_size(queued: int, slots: int, job_s: float | None) -> int:
    """Jobs per task: about CHUNK_TARGET_S of work, at most CHUNK_MAX.

    Small enough near the end that every worker still gets a share; one job per task until a job's time
    has been seen.
    """
    if job_s is None:
        return 1
    k = int(CHUNK_TARGET_S / max(job_s, 1e-6))
    return max(1, min(k, CHUNK_MAX, queued // (2 * max(slots, 1))))


class _LocalEngine:
    def __init__(self, workers: int, pool: cf.ProcessPoolExecutor | None) -> None:
        self.workers = workers
        self.owned = pool is None
        self.pool = pool or local_pool(workers)
        if self.owned:
            _start_all_workers(self.pool, workers)
        self.capacity = workers * PREFETCH_PER_WORKER
        self.slots = workers
        self.pending: dict[cf.Future, list[BatchJob]] = {}

    def submit(self, chunk: list[BatchJob]) -> None:
        try:
            fut = self.pool.submit(_plan_chunk, _items(chunk))
        except cf.process.BrokenProcessPool as exc:  # a worker died since the last wait(): let wait() say so
            fut = cf.Future()
            fut.set_exception(exc)
        self.pending[fut] = chunk

    def wait(self, timeout: float) -> list[tuple[BatchJob, _Outcome | BaseException]]:
        if not self.pending:
            return []
        done, _ = cf.wait(list(self.pending), timeout=timeout, return_when=cf.FIRST_COMPLETED)
        out: list[tuple[BatchJob, _Outcome | BaseException]] = []
        for fut in done:
            chunk = self.pending.pop(fut)
            exc = fut.exception()
            out += _pair(chunk, exc if exc is not None else fut.result())
        return out

    def restart_needed(self, exc: BaseException) -> bool:
        return isinstance(exc, cf.process.BrokenProcessPool)

    def restart(self) -> list[BatchJob]:
        """Replace a broken pool (a worker died: every in-flight job is lost); return those jobs."""
        lost = [e for chunk in self.pending.values() for e in chunk]
        self.pending.clear()
        _terminate_pool(self.pool)
        self.pool = local_pool(self.workers)
        _start_all_workers(self.pool, self.workers)
        self.owned = True
        return lost

    def cancel_queued(self) -> None:
        for fut in list(self.pending):
            if fut.cancel():
                self.pending.pop(fut)

    def close(self, interrupted: bool) -> None:
        if interrupted:
            _terminate_pool(self.pool)
        elif self.owned:
            self.pool.shutdown(wait=True)

    def describe(self) -> str:
        return f"{self.workers} local worker process{'es' if self.workers > 1 else ''}"


# ------------------------------------------------------------------------------------------------- dask
class _DaskEngine:
    def __init__(self, workers: int, scheduler: str | None, client: Any = None) -> None:
        try:
            import distributed
        except ImportError:
            raise JobError(
                "--engine dask needs dask.distributed: pip install 'handplan[dask]' (on every machine)"
            ) from None
        self.distributed = distributed
        self.cluster = None
        self.owned = client is None
        if client is not None:
            self.client = client
        elif scheduler:
            try:
                self.client = distributed.Client(scheduler)
            except OSError as e:
                raise JobError(f"cannot reach the Dask scheduler {scheduler!r}: {e}") from None
        else:
            with _children_ignore_sigint():
                self.cluster = distributed.LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=DASK_DASHBOARD
                )
            self.client = distributed.Client(self.cluster)
        self.where = scheduler or getattr(self.client.scheduler, "address", "a client's scheduler")
        self.ac = distributed.as_completed(loop=self.client.loop, with_results=True, raise_errors=False)
        self.pending: dict[str, list[BatchJob]] = {}
        self._threads, self._threads_at = 1, -math.inf

    @property
    def slots(self) -> int:
        """Worker threads of the cluster (asked again every few seconds: it may grow or shrink)."""
        now = time.monotonic()
        if now - self._threads_at > DASK_CAPACITY_REFRESH_S:
            self._threads, self._threads_at = sum(self.client.nthreads().values()) or 1, now
        return self._threads

    @property
    def capacity(self) -> int:
        """Tasks in flight: DASK_PREFETCH_PER_THREAD per worker thread."""
        return self.slots * DASK_PREFETCH_PER_THREAD

    def submit(self, chunk: list[BatchJob]) -> None:
        fut = self.client.submit(_plan_chunk, _items(chunk), pure=False)
        self.pending[fut.key] = chunk
        self.ac.add(fut)

    def wait(self, timeout: float) -> list[tuple[BatchJob, _Outcome | BaseException]]:
        deadline = time.monotonic() + timeout
        batch = self.ac.next_batch(block=False)
        condition = getattr(self.ac, "thread_condition", None)  # notified by as_completed on each result
        while not batch and self.pending and time.monotonic() < deadline:
            if condition is None:
                time.sleep(DASK_POLL_S)
            else:
                with condition:
                    if not self.ac.has_ready():
                        condition.wait(timeout=DASK_POLL_S)
            batch = self.ac.next_batch(block=False)
        out: list[tuple[BatchJob, _Outcome | BaseException]] = []
        for fut, res in batch:
            chunk = self.pending.pop(fut.key, None)
            if chunk is None:
                continue  # cancelled
            if fut.status == "error":
                _, exc, _ = res
                out += _pair(chunk, exc)
            elif fut.status == "cancelled" or not isinstance(res, list):
                out += _pair(chunk, RuntimeError(f"the Dask task ended as {fut.status}"))
            else:
                out += _pair(chunk, res)
        return out

    def restart_needed(self, exc: BaseException) -> bool:
        return False  # Dask reschedules on worker death itself (KilledWorker after allowed-failures)

    def restart(self) -> list[BatchJob]:  # pragma: no cover - never called
        return []

    def cancel_queued(self) -> None:
        """Keep every submitted task: at most ``capacity`` are in flight, they finish within the grace."""

    def _cancel_all(self) -> None:
        futs = [f for f in self.ac.futures if f.key in self.pending]
        with contextlib.suppress(Exception):
            self.client.cancel(futs)
        self.pending.clear()

    def close(self, interrupted: bool) -> None:
        if interrupted:
            self._cancel_all()
        if self.owned:
            with contextlib.suppress(Exception):
                self.client.close()
            if self.cluster is not None:
                with contextlib.suppress(Exception):
                    self.cluster.close()

    def describe(self) -> str:
        n = len(self.client.nthreads())
        return f"Dask ({n} worker{'s' if n != 1 else ''} at {self.where})"


# -------------------------------------------------------------------------------------------- progress
class _Progress:
    """A tqdm bar on a terminal; otherwise a plain line every ``interval_s``."""

    def __init__(self, total: int, initial: int, bar: bool | None, interval_s: float, stream: Any) -> None:
        self.total = total
        self.count = initial
        self.initial = initial
        self.stream = stream
        self.interval_s = interval_s
        self.t0 = time.perf_counter()
        self.last = self.t0
        if bar is None:
            bar = bool(getattr(stream, "isatty", lambda: False)())
        self.bar = None
        if bar:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=initial, unit="job", file=stream, dynamic_ncols=True)

    def update(self, counts: Counter) -> None:
        self.count += 1
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix_str(" ".join(f"{k} {v}" for k, v in counts.items()), refresh=False)
            return
        now = time.perf_counter()
        if now - self.last >= self.interval_s:
            self.last = now
            rate = (self.count - self.initial) / max(now - self.t0, 1e-9)
            statuses = ", ".join(f"{k} {v}" for k, v in counts.items())
            print(
                f"handplan batch: {self.count}/{self.total} jobs ({self.count / max(self.total, 1):.0%}), "
                f"{rate:.1f} grasps/s ({statuses})",
                file=self.stream,
                flush=True,
            )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# ---------------------------------------------------------------------------------------------- summary
@dataclass(frozen=True)
class BatchSummary:
    """What a batch run did.

    Attributes:
        out: the results file.
        total: jobs in JOBS (error records included).
        already_done: jobs that had a line before this run (skipped).
        written: lines written by this run.
        counts: status → lines written by this run with that status (error records count as invalid).
        planned: jobs a worker planned in this run (error records found while reading JOBS excluded).
        internal_errors: id → message of jobs that hit a bug or lost their worker (not written).
        plan_time_s: wall time from the first submission to the last result [s] (workers' imports and
            model builds included unless the pool or client passed in was warm).
        elapsed_s: wall time of the whole run, start-up included [s].
        interrupted_by: the signal number that stopped the run, or None.
        cut_bytes: bytes of a torn last line cut off the results file before appending.
        unchecked: jobs skipped on the word of an older record that has no job fingerprint.
    """

    out: Path
    total: int
    already_done: int
    written: int
    counts: dict[str, int] = field(default_factory=dict)
    planned: int = 0
    internal_errors: dict[str, str] = field(default_factory=dict)
    plan_time_s: float = 0.0
    elapsed_s: float = 0.0
    interrupted_by: int | None = None
    cut_bytes: int = 0
    unchecked: int = 0

    @property
    def remaining(self) -> int:
        """Jobs without a line after this run."""
        return self.total - self.already_done - self.written

    @property
    def grasps_per_s(self) -> float:
        """Throughput: jobs planned by workers per second of planning wall time [1/s]."""
        return self.planned / self.plan_time_s if self.plan_time_s > 0 else 0.0

    @property
    def exit_code(self) -> int:
        """0 complete, 130/143 interrupted, 1 internal errors left jobs without a line."""
        if self.interrupted_by is not None:
            return EXIT_SIGNAL_BASE + self.interrupted_by
        return EXIT_INTERNAL if self.internal_errors else EXIT_COMPLETE

    def format(self) -> str:
        """Return the end-of-batch summary the CLI prints."""
        lines = []
        if self.interrupted_by is not None:
            name = signal.Signals(self.interrupted_by).name
            lines.append(
                f"handplan batch: interrupted by {name}: stopped submitting and wrote the results that "
                f"finished; {self.total - self.remaining} of {self.total} jobs have a line in {self.out}. "
                f"Re-run the same command to plan the remaining {self.remaining}."
            )
        statuses = ", ".join(f"{s} {self.counts[s]}" for s in STATUSES if self.counts.get(s)) or "none"
        lines.append(
            f"handplan batch: {self.written} written this run ({statuses}); {self.already_done} already "
            f"had a result; {self.remaining} without a result"
        )
        if self.cut_bytes:
            lines.append(f"handplan batch: cut a torn last line ({self.cut_bytes} bytes) and redid that job")
        if self.unchecked:
            lines.append(
                f"handplan batch: {self.unchecked} job(s) were skipped on older records without a job "
                "fingerprint, unchecked: they are taken to be these jobs' results"
            )
        lines.append(
            f"handplan batch: {self.planned} planned in {self.plan_time_s:.2f} s = "
            f"{self.grasps_per_s:.2f} grasps/s ({self.elapsed_s:.2f} s in all)"
        )
        if self.internal_errors:
            first = next(iter(self.internal_errors.items()))
            lines.append(
                f"handplan batch: {len(self.internal_errors)} job(s) hit an internal error and were not "
                f"written (re-running retries them); first: {first[0]}: {first[1]}"
            )
        return "\n".join(lines)


# ------------------------------------------------------------------------------------------------- run
@contextlib.contextmanager
def _stop_on_signals(stop: list[int]) -> Iterator[None]:
    """SIGINT/SIGTERM append their number to ``stop`` (the main loop checks it) instead of raising."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum: int, _frame: Any) -> None:
        stop.append(signum)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _plan_queue(
    queue: deque[BatchJob],
    write: Callable[[list[tuple[bytes, str]]], None],
    internal: dict[str, str],
    stop: list[int],
    *,
    engine: str,
    workers: int,
    scheduler: str | None,
    pool: cf.ProcessPoolExecutor | None,
    client: Any,
    stop_grace_s: float,
    stream: Any,
    already: int,
    out: Path,
) -> tuple[int, float, float]:
    """Send the queued jobs to the engine and write results as they come; (planned, t_start, t_end)."""
    eng: _LocalEngine | _DaskEngine
    eng = _LocalEngine(workers, pool) if engine == "local" else _DaskEngine(workers, scheduler, client)
    print(
        f"handplan batch: {len(queue)} job(s) to plan ({already} already done) on {eng.describe()} -> {out}",
        file=stream,
        flush=True,
    )
    planned = 0
    job_s, timed = 0.0, 0  # the workers' total time on the jobs they planned [s], and how many
    t_plan = time.perf_counter()
    deaths: Counter[str] = Counter()
    stop_deadline: float | None = None
    try:
        while queue or eng.pending:
            if stop and stop_deadline is None:
                eng.cancel_queued()
                queue.clear()
                stop_deadline = time.monotonic() + stop_grace_s
            if stop_deadline is not None and (len(stop) > 1 or time.monotonic() > stop_deadline):
                break
            while queue and not stop and len(eng.pending) < eng.capacity:
                k = _chunk_size(len(queue), eng.slots, job_s / timed if timed else None)
                eng.submit([queue.popleft() for _ in range(min(k, len(queue)))])
            broken: list[BatchJob] = []
            lines: list[tuple[bytes, str]] = []
            for entry, outcome in eng.wait(POLL_S):
                if isinstance(outcome, _Outcome):
                    planned += 1
                    job_s += outcome.seconds
                    timed += 1
                    if outcome.line is not None:
                        lines.append((outcome.line, outcome.status or INVALID))
                    else:
                        internal[entry.key] = outcome.internal_error or "unknown error"
                elif eng.restart_needed(outcome):
                    broken.append(entry)
                else:
                    internal[entry.key] = f"{type(outcome).__name__}: {outcome}"
            if lines:  # the results that came back together: one write and one fsync
                write(lines)
            if broken:  # a worker died: its pool is gone; retry what was in flight on a new one
                lost = [*broken, *eng.restart()]
                print(
                    f"handplan batch: a worker process died; started new workers, retrying the {len(lost)} "
                    "job(s) it had in flight",
                    file=stream,
                    flush=True,
                )
                for e in reversed(lost):
                    deaths[e.key] += 1
                    if deaths[e.key] >= MAX_WORKER_DEATHS:
                        internal[e.key] = f"its worker process died ({deaths[e.key]} times)"
                    elif not stop:
                        queue.appendleft(e)
    finally:
        t_end = time.perf_counter()
        eng.close(interrupted=bool(stop))
    return planned, t_plan, t_end


def run_batch(
    jobs: str | Path | Sequence[BatchJob],
    out: str | Path,
    *,
    workers: int = 1,
    engine: str = "local",
    scheduler: str | None = None,
    pool: cf.ProcessPoolExecutor | None = None,
    client: Any = None,
    progress: bool | None = None,
    progress_interval_s: float = PROGRESS_INTERVAL_S,
    stop_grace_s: float = STOP_GRACE_S,
    stream: Any = None,
) -> BatchSummary:
    """Plan every job of ``jobs`` that has no line in ``out`` yet, appending one line per job.

    Args:
        jobs: a JSONL file or a folder of YAML job files (see :func:`read_jobs`), or the entries.
        out: the results JSONL file; created, or appended to (resuming).
        workers: local worker processes, or LocalCluster workers for ``engine="dask"`` without
            ``scheduler`` (ignored with a scheduler: the cluster has its workers).
        engine: ``"local"`` (a process pool) or ``"dask"`` (dask.distributed).
        scheduler: a Dask scheduler address ``tcp://host:8786``; None starts a LocalCluster.
        pool: a ready :func:`local_pool` to use (local engine; kept open), e.g. pre-warmed.
        client: a ready ``distributed.Client`` to use (dask engine; kept open).
        progress: True a tqdm bar, False plain lines, None a bar when ``stream`` is a terminal.
        progress_interval_s: period of the plain progress lines [s].
        stop_grace_s: after SIGINT/SIGTERM, how long in-flight jobs may still finish [s]; a second signal
            stops at once.
        stream: where progress goes (default stderr).

    Returns:
        A :class:`BatchSummary`; ``interrupted_by`` is set when a signal stopped the run.

    Raises:
        JobError: JOBS missing, an unknown engine, a corrupt or locked results file, an unreachable
            scheduler.
    """
    t_start = time.perf_counter()
    stream = sys.stderr if stream is None else stream
    if engine not in ENGINES:
        raise JobError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise JobError(f"workers must be an integer ≥ 1, got {workers!r}")
    entries = list(jobs) if not isinstance(jobs, str | Path) else read_jobs(jobs)
    entries = [e.with_fingerprint() for e in entries]
    writer = _ResultsFile(Path(out))
    try:
        unchecked = _check_fingerprints(entries, writer.fingerprints, writer.path)
    except BaseException:
        writer.close()
        raise
    counts: Counter[str] = Counter()
    internal: dict[str, str] = {}
    written = 0
    planned = 0
    stop: list[int] = []
    with _stop_on_signals(stop):
        try:
            todo = [e for e in entries if e.key not in writer.done]
            already = len(entries) - len(todo)
            bar = _Progress(len(entries), already, progress, progress_interval_s, stream)

            def write(lines: list[tuple[bytes, str]]) -> None:
                nonlocal written
                writer.append(b"".join(line for line, _ in lines))
                written += len(lines)
                counts.update(status for _, status in lines)
                bar.update(counts)

            # Error records need no worker.
            queue: deque[BatchJob] = deque()
            for e in todo:
                if stop:
                    break
                if e.error is not None:
                    invalid = PlanResult.invalid(e.error)
                    write([(_record_line(e.key, e.source, e.fingerprint, invalid, ERROR_JOB), INVALID)])
                else:
                    queue.append(e)
            t_plan = t_end = time.perf_counter()
            if queue and not stop:
                planned, t_plan, t_end = _plan_queue(
                    queue,
                    write,
                    internal,
                    stop,
                    engine=engine,
                    workers=workers,
                    scheduler=scheduler,
                    pool=pool,
                    client=client,
                    stop_grace_s=stop_grace_s,
                    stream=stream,
                    already=already,
                    out=writer.path,
                )
            bar.close()
        finally:
            writer.close()
    interrupted = bool(stop)
    return BatchSummary(
        out=Path(out),
        total=len(entries),
        already_done=already,
        written=written,
        counts=dict(counts),
        planned=planned,
        internal_errors=internal,
        plan_time_s=t_end - t_plan,
        elapsed_s=time.perf_counter() - t_start,
        interrupted_by=stop[0] if interrupted else None,
        cut_bytes=writer.cut_bytes,
        unchecked=unchecked,
    )


def _check_fingerprints(entries: Sequence[BatchJob], recorded: dict[str, str | None], out: Path) -> int:
    """Refuse a results file whose records with these ids hold other jobs; count unchecked old records.

    Raises:
        JobError: a record's fingerprint differs from its job's (the message names the ids and what to do).
    """
    changed = [e.key for e in entries if recorded.get(e.key, e.fingerprint) not in (None, e.fingerprint)]
    if changed:
        shown = ", ".join(repr(k) for k in changed[:CHANGED_IDS_SHOWN])
        more = f" and {len(changed) - CHANGED_IDS_SHOWN} more" if len(changed) > CHANGED_IDS_SHOWN else ""
        raise JobError(
            f"{len(changed)} job(s) have a record in the results file {str(out)!r} that was planned from a "
            f"different job with the same id: {shown}{more}. The file holds another jobs file's results, or "
            "these jobs changed since; nothing was planned. Give another --out file to start afresh, or "
            "delete those ids' lines from it to plan them again"
        )
    return sum(1 for e in entries if e.key in recorded and recorded[e.key] is None)


def run_batch_cli(args: Any) -> int:
    """Run ``handplan batch``: :func:`run_batch` on parsed arguments; print the summary; return the exit code.

    ``args`` has ``jobs``, ``out``, ``workers``, ``engine`` and ``scheduler`` (see ``handplan.run.cli``).
    """
    if args.scheduler and args.engine != "dask":
        raise JobError("--scheduler needs --engine dask")
    summary = run_batch(
        args.jobs, args.out, workers=args.workers, engine=args.engine, scheduler=args.scheduler
    )
    print(summary.format(), file=sys.stderr if summary.interrupted_by is not None else sys.stdout, flush=True)
    return summary.exit_code
