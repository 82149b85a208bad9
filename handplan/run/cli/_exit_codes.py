"""The exit codes of the ``handplan`` command (``batch`` has its own: docs/batch.md)."""

from __future__ import annotations

EXIT_OK = 0
EXIT_INTERNAL = 1  # an unexpected error (a bug), reported in one line; batches: jobs left without a line
EXIT_INVALID = 2
EXIT_PLAN_FAILED = 3
EXIT_INTERRUPTED = 130
