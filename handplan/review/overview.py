"""The overview page of a search: a table of the grasps found and a scene that steps through them.

One self-contained HTML file beside the grasps' own pages: the table links each grasp's scene and report
(``grasp_01/scene.html``, ...), and the viewer frame shows one grasp's scene at a time, with buttons (and
the ← → keys) to step through them. The page needs no server; the scenes are the static meshcat pages of
:mod:`handplan.review.scene`.
"""

from __future__ import annotations

import html
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

__all__ = ["overview_html", "write_overview"]

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; text-align: right; }
th { background: #f3f3f3; }
td.l, th.l { text-align: left; }
tr.current { background: #fff6d5; }
.status-ok { color: #1a7f37; } .status-no_grasp { color: #b3261e; }
#viewer { width: 100%; height: 70vh; border: 1px solid #ccc; }
button { font-size: 1em; margin-right: 0.5em; }
"""

_SCRIPT = """
const scenes = SCENES;
let current = 0;
function show(i) {
  if (!scenes.length) return;
  current = (i + scenes.length) % scenes.length;
  document.getElementById('viewer').src = scenes[current];
  document.getElementById('which').textContent = 'grasp ' + (current + 1) + ' of ' + scenes.length;
  document.querySelectorAll('tr.grasp').forEach((row, k) => row.classList.toggle('current', k === current));
}
document.addEventListener('keydown', e => {
  if (e.key === 'ArrowRight') show(current + 1);
  if (e.key === 'ArrowLeft') show(current - 1);
});
window.addEventListener('load', () => show(0));
"""


def _cell(value: Any) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.4g}"
    return html.escape(str(value))


def overview_html(
    rows: Sequence[Mapping[str, Any]],
    *,
    title: str,
    summary: Sequence[tuple[str, str]],
    scenes: Sequence[str],
    links: Sequence[Mapping[str, str]] = (),
) -> str:
    """The overview page.

    Args:
        rows: one mapping per grasp, best first; its keys are the table's columns (the first row's order).
        title: the page title.
        summary: (label, text) pairs shown above the table (status, reason, funnel, ...).
        scenes: each grasp's scene page, relative to the overview page (stepped through in the frame).
        links: per grasp, label → relative URL shown in a last column (e.g. scene, report).
    """
    head = "".join(
        f"<tr><th class='l'>{html.escape(k)}</th><td class='l'>{html.escape(v)}</td></tr>" for k, v in summary
    )
    table = ""
    if rows:
        cols = list(rows[0])
        th = "".join(f"<th>{html.escape(c)}</th>" for c in cols) + (
            "<th class='l'>pages</th>" if links else ""
        )
        body = []
        for k, row in enumerate(rows):
            tds = "".join(f"<td>{_cell(row.get(c))}</td>" for c in cols)
            if links:
                a = " ".join(
                    f"<a href='{html.escape(url)}'>{html.escape(label)}</a>"
                    for label, url in links[k].items()
                )
                tds += f"<td class='l'>{a} <button onclick='show({k})'>show</button></td>"
            body.append(f"<tr class='grasp'>{tds}</tr>")
        table = f"<table><tr>{th}</tr>{''.join(body)}</table>"
    viewer = ""
    if scenes:
        viewer = (
            "<p><button onclick='show(current - 1)'>← previous</button>"
            "<button onclick='show(current + 1)'>next →</button> <span id='which'></span></p>"
            "<iframe id='viewer' title='grasp scene'></iframe>"
        )
    script = _SCRIPT.replace("SCENES", json.dumps(list(scenes)))
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>"
        f"<h1>{html.escape(title)}</h1><table>{head}</table>{table}{viewer}"
        f"<script>{script}</script></body></html>"
    )


def write_overview(path: str | Path, rows: Sequence[Mapping[str, Any]], **options: Any) -> Path:
    """Write :func:`overview_html` to ``path`` (folders created); return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(overview_html(rows, **options), encoding="utf-8")
    return path
