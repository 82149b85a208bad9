"""A plan's output folder: result.json, scene.html and report.html, with result.json written last.

Whatever fails part-way, the folder never shows a result.json beside pages of another plan.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from handplan.results import PlanResult
from handplan.review.report.page import report_html

__all__ = ["OUTPUT_FILES", "PAGE_FILES", "RESULT_FILE", "remove_outputs", "write_outputs"]

RESULT_FILE = "result.json"
PAGE_FILES = ("scene.html", "report.html")
OUTPUT_FILES = (RESULT_FILE, *PAGE_FILES)  # what a plan writes into its output folder


def remove_outputs(out_dir: str | Path, names: Sequence[str] = OUTPUT_FILES) -> list[Path]:
    """Remove what an earlier plan wrote into ``out_dir`` (regular files among ``names``); return them.

    Raises:
        OSError: a file cannot be removed.
    """
    removed = []
    for name in names:
        path = Path(out_dir) / name
        if path.is_file() or path.is_symlink():
            path.unlink()
            removed.append(path)
    return removed


def write_outputs(result: PlanResult, out_dir: str | Path, *, html_pages: bool = True) -> list[Path]:
    """Write out_dir/result.json and, for a result with a configuration, scene.html and report.html.

    Returns the paths written, result.json first. The scene is drawn once and embedded in the report.
    Whatever fails part-way, the folder never shows a result.json beside pages of another plan: an older
    result.json is removed first, the pages are written (each atomically), then result.json, atomically,
    last; pages an older run left are removed when this result has none (no configuration, or
    ``html_pages=False``).

    Raises:
        OSError: the folder cannot be written (a path that is a file, a page path that is a folder, ...).
    """
    from handplan.results import write_result, write_text_atomic

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    remove_outputs(out_dir, (RESULT_FILE,))
    pages: list[Path] = []
    if html_pages and result.X_WO and result.q:
        from handplan.review.scene.page import scene_page

        page = scene_page(result)
        scene_path, report_path = (out_dir / name for name in PAGE_FILES)
        pages.append(write_text_atomic(scene_path, page[0]))
        pages.append(write_text_atomic(report_path, report_html(result, page=page)))
    else:
        remove_outputs(out_dir, PAGE_FILES)
    return [write_result(result, out_dir / RESULT_FILE), *pages]
