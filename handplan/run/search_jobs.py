"""Search jobs: a plan job without contacts, plus the fingers and the surface regions to search.

::

    hand: allegro_right
    object: {shape: box, size: [0.06, 0.06, 0.06], mass: 0.2}
    friction: 0.8
    fingers: [thumb, index, middle]          # optional: default a documented set per hand
    allowed:                                 # optional: every contact in one of these (shape frame O)
      - {halfspace: {normal: [0, 0, -1], offset: -0.02}}
    forbidden:                               # optional: no contact in any of these
      - {box: [[-0.04, -0.04, 0.025], [0.04, 0.04, 0.04]]}
    search: {top: 5, seed: 0}                # optional

Every key of a plan job (:mod:`handplan.run.jobs`) but ``contacts`` is accepted and validated by the
plan job's own rules; unknown keys, wrong types and NaN are :class:`~handplan.errors.JobError` s that
name the key and what is accepted.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from handplan.core.regions import REGION_KINDS, Region, regions_from_list
from handplan.errors import JobError
from handplan.run.jobs import JOB_KEYS, PlanOptions, job_from_dict, read_job_yaml

__all__ = ["SEARCH_JOB_KEYS", "SEARCH_KEYS", "SearchJob", "load_search_job", "search_job_from_dict"]

_REGIONS = "; ".join(REGION_KINDS.values())
SEARCH_JOB_KEYS = {k: v for k, v in JOB_KEYS.items() if k != "contacts"} | {
    "fingers": "a list of finger names (default: a documented set per hand, docs/search.md)",
    "allowed": f"a list of regions, each contact must lie in one: {_REGIONS}",
    "forbidden": f"a list of regions no contact may lie in: {_REGIONS}",
    "search": "{top: int ≥ 1, seed: int ≥ 0, configurations: int ≥ 1, orientations: int ≥ 1, "
    "max_plans: int ≥ 1, closure_first: bool}",
}
SEARCH_KEYS = {
    "top": 1,
    "seed": 0,
    "configurations": 1,
    "orientations": 1,
    "max_plans": 1,
    "closure_first": False,
}  # key -> least accepted value (False: a boolean)
_PLACEHOLDER_FINGER = "__search__"  # the plan-job validator needs a contact; it is dropped right after


@dataclass(frozen=True)
class SearchJob:
    """One search request, validated.

    Attributes:
        hand: hand name or spec path.
        object: the object spec dict.
        mu: friction coefficient, or None (the search's default, marked assumed).
        options: :class:`~handplan.run.jobs.PlanOptions` for every plan of the search; ``ik_restarts_given``
            says whether the job set ``ik.restarts`` (else the search's own default applies).
        fingers: the fingers that touch, or None for the hand's default set.
        allowed, forbidden: the regions.
        settings: the ``search`` mapping (top, seed, configurations, orientations, max_plans,
            closure_first), as given.
        id: job identifier, or None.
        base_dir: folder relative paths resolve against, or None.
    """

    hand: str
    object: Mapping[str, Any]
    mu: float | None = None
    options: PlanOptions = field(default_factory=PlanOptions)
    ik_restarts_given: bool = False
    fingers: tuple[str, ...] | None = None
    allowed: tuple[Region, ...] = ()
    forbidden: tuple[Region, ...] = ()
    settings: Mapping[str, int | bool] = field(default_factory=dict)
    id: str | None = None
    base_dir: Path | None = None

    def with_settings(self, **settings: int | None) -> SearchJob:
        """The job with some ``search`` settings replaced (None leaves a setting as it is)."""
        merged = dict(self.settings)
        for key, value in settings.items():
            if value is not None:
                merged[key] = _setting(key, value, "search")
        return replace(self, settings=merged)


def _setting(key: str, value: Any, source: str) -> int | bool:
    if key not in SEARCH_KEYS:
        raise JobError(f"{source}: unknown search setting {key!r}; accepted: {sorted(SEARCH_KEYS)}")
    least = SEARCH_KEYS[key]
    if least is False:
        if not isinstance(value, bool):
            raise JobError(f"{source}: search.{key} must be true or false, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise JobError(f"{source}: search.{key} must be an integer ≥ {least}, got {value!r}")
    return int(value)


def search_job_from_dict(d: Any, base_dir: str | Path | None = None, source: str = "search job") -> SearchJob:
    """Validate a search job dict (from YAML, a JSON line or Python) into a :class:`SearchJob`.

    Raises:
        JobError: not a mapping, ``contacts`` given, unknown keys, wrong types, NaN, malformed regions.
    """
    if not isinstance(d, Mapping):
        raise JobError(
            f"{source} must be a mapping with keys {sorted(SEARCH_JOB_KEYS)}, got {type(d).__name__}"
        )
    if "contacts" in d:
        raise JobError(
            f"{source}: a search job has no contacts (the search chooses them); use `handplan plan` for a "
            "job with contacts, or remove the key"
        )
    unknown = sorted(set(d) - set(SEARCH_JOB_KEYS))
    if unknown:
        listing = "; ".join(f"{k}: {v}" for k, v in SEARCH_JOB_KEYS.items())
        raise JobError(f"{source}: unknown key(s) {unknown}; accepted keys are {listing}")
    plan_part = {k: v for k, v in d.items() if k in JOB_KEYS}
    plan_part["contacts"] = {_PLACEHOLDER_FINGER: [0.0, 0.0, 0.0]}
    job = job_from_dict(plan_part, base_dir=base_dir, source=source)
    fingers = d.get("fingers")
    if fingers is not None:
        if (
            isinstance(fingers, str | bytes)
            or not isinstance(fingers, list | tuple)
            or not fingers
            or not all(isinstance(f, str) and f for f in fingers)
        ):
            raise JobError(f"{source}: fingers must be a non-empty list of finger names, got {fingers!r}")
        if len(set(fingers)) != len(fingers):
            raise JobError(f"{source}: fingers names a finger twice: {list(fingers)}")
        fingers = tuple(fingers)
    settings_in = d.get("search") or {}
    if not isinstance(settings_in, Mapping):
        raise JobError(f"{source}: search must be a mapping {SEARCH_JOB_KEYS['search']}, got {settings_in!r}")
    settings = {str(k): _setting(str(k), v, source) for k, v in settings_in.items()}
    ik = d.get("ik") or {}
    return SearchJob(
        hand=job.hand,
        object=job.object,
        mu=job.mu,
        options=job.options,
        ik_restarts_given="restarts" in ik,
        fingers=fingers,
        allowed=regions_from_list(d.get("allowed"), f"{source}: allowed"),
        forbidden=regions_from_list(d.get("forbidden"), f"{source}: forbidden"),
        settings=settings,
        id=job.id,
        base_dir=job.base_dir,
    )


def load_search_job(path: str | Path) -> SearchJob:
    """Read and validate a YAML search job; relative paths in it resolve against its folder."""
    path = Path(path)
    return search_job_from_dict(read_job_yaml(path), base_dir=path.resolve().parent, source=str(path))
