"""Output paths the user names (``plan --out``, ``batch --out``, ``view --html``): checked before any work.

Each check either returns a path that can be written or raises :class:`~handplan.errors.JobError` with a
message that names the path and what is wrong with it (a file where a folder is needed, a folder where a
file is needed, a folder that cannot be created or written). The CLI turns that into exit code 2.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from handplan.errors import JobError

__all__ = ["folder_path", "os_error_reason", "writable_file", "writable_folder"]


def os_error_reason(exc: OSError, path: str | Path) -> str:
    """Plain words for an OSError met on ``path``: the part of it that is a file, or the system's reason."""
    above = _file_above(Path(path))
    if above is not None:
        return f"{str(above)!r} is a file, not a folder"
    return exc.strerror or str(exc)


def _file_above(path: Path) -> Path | None:
    """The nearest existing one of ``path`` and its ancestors, when it is not a folder; else None."""
    for parent in (path, *path.parents):
        if parent.exists():
            return None if parent.is_dir() else parent
    return None


def _can_write_into(folder: Path) -> None:
    with tempfile.TemporaryFile(dir=folder):  # the real test: permissions, read-only mounts, ACLs
        pass


def _make_folder(folder: Path, what: str, path: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise JobError(
            f"{what} {str(path)!r}: cannot create {str(folder)!r}: {os_error_reason(e, folder)}"
        ) from None
    try:
        _can_write_into(folder)
    except OSError as e:
        raise JobError(
            f"{what} {str(path)!r}: cannot write into {str(folder)!r}: {e.strerror or e}"
        ) from None


def folder_path(path: str | Path, what: str) -> Path:
    """Check, creating nothing, that ``path`` can become a folder: not a file, not under one.

    For a command that validates the rest of its input before it makes its output folder
    (:func:`writable_folder` then creates it).

    Raises:
        JobError: ``path`` is a file or lies under one.
    """
    path = Path(path)
    above = _file_above(path)
    if above == path:
        raise JobError(f"{what} {str(path)!r} is a file; give a folder")
    if above is not None:
        raise JobError(f"{what} {str(path)!r}: {str(above)!r} is a file, not a folder")
    return path


def writable_folder(path: str | Path, what: str) -> Path:
    """Create the folder ``path`` (and its parents) if needed and check that files can be written in it.

    Args:
        path: the folder.
        what: how the user named it, for messages (e.g. ``"--out"``).

    Raises:
        JobError: ``path`` is a file, lies under a file, or cannot be created or written.
    """
    path = folder_path(path, what)
    _make_folder(path, what, path)
    return path


def writable_file(path: str | Path, what: str) -> Path:
    """Check that the file ``path`` can be written (its folder is created if needed); nothing is written.

    Raises:
        JobError: ``path`` is a folder, lies under a file, or its folder cannot be created or written.
    """
    path = Path(path)
    if path.is_dir():
        raise JobError(f"{what} {str(path)!r} is a folder; give a file path")
    _make_folder(path.parent, what, path)
    return path
