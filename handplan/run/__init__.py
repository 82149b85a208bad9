"""The run layer: the ways a user asks for plans, and the arrows that connect the layers.

- :mod:`~handplan.run.jobs` — job files (YAML / JSON lines), validated;
- :mod:`~handplan.run.planner` — ``plan()``: contacts → attitude → IK → torques → PlanResult;
- :mod:`~handplan.run.search` — ``search()``: the planner chooses the contacts, inside allowed regions;
- :mod:`~handplan.run.search_jobs` — search jobs (a plan job without contacts);
- :mod:`~handplan.run.batch` — resumable batches on local workers or Dask;
- :mod:`~handplan.run.cli` — the ``handplan`` command.
"""

from __future__ import annotations

from handplan._lazy import lazy_getattr

_NAMES = {
    **dict.fromkeys(("Job", "PlanOptions", "job_from_dict", "load_job"), "handplan.run.jobs"),
    **dict.fromkeys(("plan", "plan_job"), "handplan.run.planner"),
    **dict.fromkeys(("read_jobs", "read_results", "run_batch"), "handplan.run.batch"),
    **dict.fromkeys(("search_job", "SearchResult", "SearchGrasp"), "handplan.run.search"),
    **dict.fromkeys(("SearchJob", "load_search_job", "search_job_from_dict"), "handplan.run.search_jobs"),
    "main": "handplan.run.cli",
}
__all__ = sorted(_NAMES)
__getattr__ = lazy_getattr(__name__, _NAMES)
