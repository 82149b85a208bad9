"""The Dask engine (``--engine dask``): tasks on a dask.distributed cluster, results as they complete.

Without a scheduler address a ``LocalCluster`` of worker processes (one thread each) is started for the
batch and closed after it; with one, the cluster's workers are used as they are. Dask reschedules the
tasks of a worker that died itself, so this engine never restarts anything.
"""

from __future__ import annotations

import contextlib
import math
import time
from typing import Any

from handplan.errors import JobError
from handplan.run.batch._engine import Finished, children_ignore_sigint, items, pair
from handplan.run.batch._read_jobs import BatchJob
from handplan.run.batch._worker import plan_chunk

DASK_POLL_S = 0.01  # longest wait between checks of Dask's as_completed queue [s]
DASK_PREFETCH_PER_THREAD = 4  # Dask tasks in flight per worker thread: covers the scheduler round trip [-]
DASK_CAPACITY_REFRESH_S = 5.0  # how often the number of Dask worker threads is asked again [s]
DASK_DASHBOARD = None  # LocalCluster dashboard address (None: no dashboard; bokeh is not a dependency)


class DaskEngine:
    """The :class:`~handplan.run.batch._engine.Engine` of a Dask cluster.

    ``client`` given: used and kept open; else a client of ``scheduler``, or of a LocalCluster of
    ``workers`` processes started here (both closed at the end).
    """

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
            with children_ignore_sigint():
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
        fut = self.client.submit(plan_chunk, items(chunk), pure=False)
        self.pending[fut.key] = chunk
        self.ac.add(fut)

    def wait(self, timeout: float) -> Finished:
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
        out: Finished = []
        for fut, res in batch:
            chunk = self.pending.pop(fut.key, None)
            if chunk is None:
                continue  # cancelled
            if fut.status == "error":
                _, exc, _ = res
                out += pair(chunk, exc)
            elif fut.status == "cancelled" or not isinstance(res, list):
                out += pair(chunk, RuntimeError(f"the Dask task ended as {fut.status}"))
            else:
                out += pair(chunk, res)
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
