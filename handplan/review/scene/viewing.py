"""``handplan view``: the scene of a result file, written as a page or served live."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from handplan.errors import HandplanError, JobError
from handplan.results import read_result
from handplan.review.scene.live import serve_live
from handplan.review.scene.page import write_scene_html

__all__ = ["view"]


def view(result_path: str | Path, html: str | Path | None = None, **options: Any) -> Path | None:
    """``handplan view``: write the scene of a result.json to ``html``, or serve it live when html is None.

    Ctrl-C, SIGTERM and SIGHUP end a live session: the server is stopped, and this returns.

    Returns:
        The written page's path, or None after a live session.

    Raises:
        JobError: the result file is missing, unreadable or not a plan result, or it has nothing to draw
            (no object and no contacts, as an ``invalid`` result).
        OSError: the page cannot be written.
    """
    try:
        result = read_result(result_path)
    except OSError as e:
        raise JobError(f"cannot read the result file {str(result_path)!r}: {e.strerror or e}") from None
    except (TypeError, ValueError) as e:  # JSON whose keys are a result's but whose values are not
        if isinstance(e, HandplanError):
            raise
        raise JobError(f"result file {str(result_path)!r} is not a handplan plan result: {e}") from None
    if not result.object and not result.contacts_O:
        why = f": {result.reason}" if result.reason else ""
        raise JobError(
            f"result file {str(result_path)!r} has nothing to draw (status {result.status}{why}); "
            "a scene needs a result with an object and contacts"
        )
    if html is not None:
        return write_scene_html(result, html, **options)
    serve_live(result, **options)
    return None
