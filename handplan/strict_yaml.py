"""Strict YAML reading for job files and hand specs: a key written twice is an error, not a silent overwrite.

PyYAML's SafeLoader keeps the last of two equal keys, so a job that names a finger twice would quietly
lose a contact. :func:`load_yaml` rejects it and names both lines.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from handplan.errors import HandplanError, JobError

__all__ = ["load_yaml"]


class _DuplicateKey(Exception):
    def __init__(self, key: Any, first_line: int, second_line: int) -> None:
        super().__init__(key, first_line, second_line)
        self.key, self.first_line, self.second_line = key, first_line, second_line


class _UniqueKeyLoader(yaml.SafeLoader):
    """A SafeLoader that rejects repeated mapping keys."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise _DuplicateKey(key, seen[key] + 1, key_node.start_mark.line + 1)
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
# YAML 1.2 (and JSON) numbers such as 2e-1 or 1E5: PyYAML's YAML 1.1 rules read them as strings, so a job
# file's "mass: 2e-1" was refused while the same job as a JSON line was accepted.
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def load_yaml(text: str, source: str = "<string>", error: type[HandplanError] = JobError) -> Any:
    """Parse YAML text strictly; problems raise ``error`` with a message naming ``source`` and the line.

    Args:
        text: the YAML document.
        source: what to call it in messages (a file path, "hand spec …").
        error: the :class:`~handplan.errors.HandplanError` subclass to raise (JobError by default).
    """
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except _DuplicateKey as e:
        raise error(
            f"{source}: key {e.key!r} appears twice (lines {e.first_line} and {e.second_line}); "
            "each key, and each finger, may appear once"
        ) from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        what = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise error(f"{source} is not valid YAML{where}: {what}") from None
