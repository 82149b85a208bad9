"""The local engine: a pool of spawned worker processes on this machine (``--engine local``).

Workers are started with **spawn** (a process that has Drake loaded is never forked), ignore the
terminal's Ctrl-C (the parent stops the batch), exit when the parent dies (even by SIGKILL), and live for
the whole batch, so the hand models they build are reused by every job they plan. A worker that dies
breaks the pool: the engine starts a new one and returns the jobs that were in flight, to be retried.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import time
from collections.abc import Sequence

from handplan.errors import JobError
from handplan.run.batch._engine import Finished, children_ignore_sigint, items, pair
from handplan.run.batch._read_jobs import BatchJob
from handplan.run.batch._worker import init_worker, plan_chunk
from handplan.run.jobs import Job

MP_CONTEXT = "spawn"  # start method of local workers: no fork of a process that has Drake loaded
PREFETCH_PER_WORKER = 2  # tasks in flight per worker: keeps workers busy, keeps a stop prompt [-]
POOL_WARM_TIMEOUT_S = 300.0  # longest wait for every local worker to start and build its models [s]
TERMINATE_JOIN_S = 10.0  # longest wait for a terminated worker process to exit [s]


def start_all_workers(pool: cf.ProcessPoolExecutor, workers: int) -> None:
    """Make a spawn pool start all its processes now (it starts one per submit while none is idle)."""
    with children_ignore_sigint():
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
        initializer=init_worker,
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


def terminate_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Stop a pool now: cancel queued jobs and end its worker processes (by pid) without waiting."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        with contextlib.suppress(Exception):
            p.terminate()
    for p in processes:
        with contextlib.suppress(Exception):
            p.join(timeout=TERMINATE_JOIN_S)


class LocalEngine:
    """The :class:`~handplan.run.batch._engine.Engine` of a local spawn pool.

    ``pool`` given (a ready :func:`local_pool`): used and kept open; None: the engine starts its own of
    ``workers`` processes and shuts it down at the end.
    """

    def __init__(self, workers: int, pool: cf.ProcessPoolExecutor | None) -> None:
        self.workers = workers
        self.owned = pool is None
        self.pool = pool or local_pool(workers)
        if self.owned:
            start_all_workers(self.pool, workers)
        self.capacity = workers * PREFETCH_PER_WORKER
        self.slots = workers
        self.pending: dict[cf.Future, list[BatchJob]] = {}

    def submit(self, chunk: list[BatchJob]) -> None:
        try:
            fut = self.pool.submit(plan_chunk, items(chunk))
        except cf.process.BrokenProcessPool as exc:  # a worker died since the last wait(): let wait() say so
            fut = cf.Future()
            fut.set_exception(exc)
        self.pending[fut] = chunk

    def wait(self, timeout: float) -> Finished:
        if not self.pending:
            return []
        done, _ = cf.wait(list(self.pending), timeout=timeout, return_when=cf.FIRST_COMPLETED)
        out: Finished = []
        for fut in done:
            chunk = self.pending.pop(fut)
            exc = fut.exception()
            out += pair(chunk, exc if exc is not None else fut.result())
        return out

    def restart_needed(self, exc: BaseException) -> bool:
        return isinstance(exc, cf.process.BrokenProcessPool)

    def restart(self) -> list[BatchJob]:
        """Replace a broken pool (a worker died: every in-flight job is lost); return those jobs."""
        lost = [e for chunk in self.pending.values() for e in chunk]
        self.pending.clear()
        terminate_pool(self.pool)
        self.pool = local_pool(self.workers)
        start_all_workers(self.pool, self.workers)
        self.owned = True
        return lost

    def cancel_queued(self) -> None:
        for fut in list(self.pending):
            if fut.cancel():
                self.pending.pop(fut)

    def close(self, interrupted: bool) -> None:
        if interrupted:
            terminate_pool(self.pool)
        elif self.owned:
            self.pool.shutdown(wait=True)

    def describe(self) -> str:
        return f"{self.workers} local worker process{'es' if self.workers > 1 else ''}"
