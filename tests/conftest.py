"""Test settings shared by every test module."""

from __future__ import annotations

import os

from hypothesis import settings

# CI runs a fixed sequence of examples (a red CI must be reproducible, not an unlucky draw); a local run
# explores new ones each time, and hypothesis keeps any failure it finds in .hypothesis/ for the next run.
settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
