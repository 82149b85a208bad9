"""A batch's jobs: a JSONL file (one job a line, with an ``id``) or a folder of YAML job files.

A job without ``contacts`` is a search job (:mod:`handplan.run.search_jobs`): the batch runs the search and
its record holds the :class:`~handplan.run.search.SearchResult` (``"kind": "search"``).

Bad entries do not raise: each becomes a :class:`BatchJob` with ``error`` set, which the run writes as an
error record (docs/batch.md, "Bad jobs: error records").
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

from handplan.errors import HandplanError, JobError
from handplan.run.fingerprint import job_fingerprint, raw_fingerprint, search_fingerprint
from handplan.run.jobs import Job, job_from_dict, read_job_yaml
from handplan.run.paths import os_error_reason
from handplan.run.search_jobs import SearchJob, search_job_from_dict

AnyJob = Job | SearchJob  # what a batch entry holds: a plan job, or a search job (no contacts)

JOB_FILE_SUFFIXES = (".yaml", ".yml")  # job files a JOBS folder may hold
LINE_KEY_PREFIX = "line:"  # record id of a JSONL line without a usable id: "line:<n>" (1-based)


@dataclass(frozen=True)
class BatchJob:
    """One entry of a batch: a validated job, or the reason it could not be read.

    Attributes:
        key: the record id: the job's id (JSONL), the file stem (folder), or ``line:<n>`` for a JSONL
            line without a usable id, or the file name for a second file with the same stem.
        source: where the job came from, ``file.jsonl:<line>`` or the job file's name.
        job: the :class:`~handplan.run.jobs.Job` (or :class:`~handplan.run.search_jobs.SearchJob` for a job
            without contacts), or None when ``error`` is set.
        error: why the job could not be read (becomes an error record), or None.
        fingerprint: the job's fingerprint (:func:`job_fingerprint`; for an entry with ``error``, a hash
            of what was read); "" to have :func:`run_batch` compute it.
    """

    key: str
    source: str
    job: AnyJob | None = None
    error: str | None = None
    fingerprint: str = ""

    def with_fingerprint(self) -> BatchJob:
        """Return the entry with its fingerprint filled in."""
        if self.fingerprint:
            return self
        if isinstance(self.job, SearchJob):
            return replace(self, fingerprint=search_fingerprint(self.job))
        if self.job is not None:
            return replace(self, fingerprint=job_fingerprint(self.job))
        return replace(self, fingerprint=raw_fingerprint(str(self.error).encode()))


def _any_job(data: object, base_dir: Path, source: str) -> AnyJob:
    """A plan job, or a search job when the mapping has no ``contacts``."""
    if isinstance(data, dict) and "contacts" not in data:
        return search_job_from_dict(data, base_dir=base_dir, source=source)
    return job_from_dict(data, base_dir=base_dir, source=source)


def _read_jsonl(path: Path) -> list[BatchJob]:
    entries: list[BatchJob] = []
    first_line: dict[str, int] = {}
    with path.open("rb") as f:
        for n, raw in enumerate(f, start=1):
            source = f"{path.name}:{n}"
            fallback = f"{LINE_KEY_PREFIX}{n}"
            if not raw.strip():
                continue
            try:
                data = json.loads(raw)
            except (UnicodeDecodeError, json.JSONDecodeError) as e:
                error = f"{source} is not valid JSON: {e}"
                entries.append(BatchJob(fallback, source, error=error, fingerprint=raw_fingerprint(raw)))
                continue
            fingerprint = raw_fingerprint(data)  # until the job validates
            raw_id = data.get("id") if isinstance(data, dict) else None
            if isinstance(raw_id, bool) or not isinstance(raw_id, str | int) or str(raw_id) == "":
                why = "has no 'id'" if raw_id is None else f"has id {raw_id!r}"
                why += "; each JSONL job needs a unique string id"
                entries.append(BatchJob(fallback, source, error=f"{source} {why}", fingerprint=fingerprint))
                continue
            key = str(raw_id)
            if key.startswith(LINE_KEY_PREFIX):
                entries.append(
                    BatchJob(
                        fallback,
                        source,
                        error=(
                            f"{source} has id {key!r}: ids starting with {LINE_KEY_PREFIX!r} are reserved for "
                            "the records of lines without a usable id; choose another id"
                        ),
                        fingerprint=fingerprint,
                    )
                )
                continue
            if key in first_line:
                entries.append(
                    BatchJob(
                        fallback,
                        source,
                        error=(
                            f"{source}: duplicate id {key!r} (first on line {first_line[key]}); ids must be "
                            "unique, so this line was not planned"
                        ),
                        fingerprint=fingerprint,
                    )
                )
                continue
            first_line[key] = n
            try:
                job = _any_job(data, path.resolve().parent, source)
            except HandplanError as e:
                entries.append(BatchJob(key, source, error=str(e), fingerprint=fingerprint))
                continue
            entries.append(BatchJob(key, source, job=job).with_fingerprint())
    return entries


def _read_folder(folder: Path) -> list[BatchJob]:
    files = sorted(p for p in folder.iterdir() if p.suffix in JOB_FILE_SUFFIXES and p.is_file())
    entries: list[BatchJob] = []
    first_file: dict[str, str] = {}
    for path in files:
        key = path.stem
        try:
            fingerprint = raw_fingerprint(path.read_bytes())  # until the job validates
        except OSError:
            fingerprint = raw_fingerprint(str(path.absolute()).encode())
        if key in first_file:
            entries.append(
                BatchJob(
                    path.name,
                    path.name,
                    error=(
                        f"{path.name}: duplicate id {key!r} (also {first_file[key]}); in a folder the "
                        "file stem is the id, so this file was not planned"
                    ),
                    fingerprint=fingerprint,
                )
            )
            continue
        first_file[key] = path.name
        try:
            job = _any_job(read_job_yaml(path), path.resolve().parent, str(path))
        except HandplanError as e:
            entries.append(BatchJob(key, path.name, error=str(e), fingerprint=fingerprint))
            continue
        if job.id is not None and job.id != key:
            entries.append(
                BatchJob(
                    key,
                    path.name,
                    error=(
                        f"{path.name}: id {job.id!r} differs from the file stem {key!r}; "
                        "in a folder the stem is the id"
                    ),
                    fingerprint=fingerprint,
                )
            )
            continue
        entries.append(BatchJob(key, path.name, job=replace(job, id=key)).with_fingerprint())
    return entries


def read_jobs(source: str | Path) -> list[BatchJob]:
    """Read a batch's jobs: a JSONL file (one job a line, with an ``id``) or a folder of YAML job files.

    Bad entries do not raise: each becomes a :class:`BatchJob` with ``error`` set (malformed JSON or YAML,
    a missing or duplicate id, a key the job schema does not accept). The first of two jobs with the
    same id is kept.

    Raises:
        JobError: ``source`` does not exist, is a folder with no ``*.yaml``/``*.yml`` files, or is one such
            file (a batch of one job is a folder of one file).
    """
    path = Path(source)
    try:
        if path.is_dir():
            entries = _read_folder(path)
            if not entries:
                raise JobError(f"job folder {str(path)!r} has no job files ({', '.join(JOB_FILE_SUFFIXES)})")
            return entries
        if not path.exists():
            raise JobError(
                f"jobs {str(path)!r} do not exist; give a JSONL file or a folder of YAML job files"
            )
        if path.suffix.lower() in JOB_FILE_SUFFIXES:
            raise JobError(
                f"jobs {str(path)!r} is one YAML job file; a batch reads a JSONL file (one job a line) or a "
                "folder of YAML job files: put it in a folder, or run it with `handplan plan` / `handplan search`"
            )
        return _read_jsonl(path)
    except OSError as e:
        where = path if e.filename is None else Path(e.filename)
        raise JobError(f"cannot read the jobs {str(where)!r}: {os_error_reason(e, where)}") from None


def job_of(entry: BatchJob) -> AnyJob:
    """The entry's job.

    Raises:
        JobError: the entry is an error entry (nothing to plan).
    """
    if entry.job is None:
        raise JobError(f"job {entry.key!r} has nothing to plan: {entry.error}")
    return entry.job
