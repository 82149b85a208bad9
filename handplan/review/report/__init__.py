"""report.html, the one page a person reads about a plan, and the output folder a plan writes.

- :mod:`.page` — :func:`report_html` / :func:`write_report`: the sections (summary, forces, torques,
  cost over attitudes, simulation, scene) as one self-contained HTML page;
- :mod:`.plots` — its matplotlib figures (cost map, torques, drift) as base64 PNG;
- :mod:`.quantities` — the numbers it computes beyond the result's own: :func:`attitude_cost_map`
  (:class:`CostMap`) and :func:`contact_table`;
- :mod:`.outputs` — :func:`write_outputs`: result.json, scene.html and report.html into a folder,
  result.json last.
"""

from __future__ import annotations

from handplan.review.report.outputs import (
    OUTPUT_FILES,
    PAGE_FILES,
    RESULT_FILE,
    remove_outputs,
    write_outputs,
)
from handplan.review.report.page import report_html, write_report
from handplan.review.report.quantities import CostMap, attitude_cost_map, contact_table

__all__ = [
    "OUTPUT_FILES",
    "PAGE_FILES",
    "RESULT_FILE",
    "CostMap",
    "attitude_cost_map",
    "contact_table",
    "remove_outputs",
    "report_html",
    "write_outputs",
    "write_report",
]
