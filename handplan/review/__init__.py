"""The review layer: what a person looks at.

- :mod:`~handplan.review.scene` — the meshcat scene: a live viewer or a self-contained HTML page;
- :mod:`~handplan.review.report` — the one-page HTML report with its plots.

Imports physics, robot and core; never run.
"""

from __future__ import annotations

from handplan._lazy import lazy_getattr

_NAMES = {
    **dict.fromkeys(("build_scene", "scene_html", "write_scene_html", "start_live"), "handplan.review.scene"),
    **dict.fromkeys(("report_html", "write_report"), "handplan.review.report"),
}
__all__ = sorted(_NAMES)
__getattr__ = lazy_getattr(__name__, _NAMES)
