"""Progress of a batch on stderr: a tqdm bar on a terminal, else a plain line every few seconds."""

from __future__ import annotations

import time
from collections import Counter
from typing import Any


class Progress:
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
        """One more line written; ``counts`` is status → lines written by this run."""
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
