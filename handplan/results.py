"""PlanResult: everything one grasp plan found, and its JSON schema (docs/results.md).

A plan either succeeds (status ``ok``) or fails with a status and a plain-language reason; both are
results, never exceptions. ``to_dict()`` is the documented JSON schema, ``from_dict()`` reads it back.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from handplan.errors import JobError

__all__ = [
    "SCHEMA_VERSION",
    "SIMULATION_FAILED",
    "STATUSES",
    "IKReport",
    "PlanResult",
    "read_json",
    "read_result",
    "write_result",
    "write_text_atomic",
]

SCHEMA_VERSION = 2  # 2: the base pose is X_WB (version 1 called it base_X_W)
RENAMED_IN_V2 = {"base_X_W": "X_WB"}  # version-1 key -> version-2 key
NEW_FILE_MODE = 0o666  # permissions of written files before the umask, as Python's open() uses
OK = "ok"
IK_FAILED = "ik_failed"
TORQUE_EXCEEDED = "torque_exceeded"
FRICTION_INFEASIBLE = "friction_infeasible"
INVALID = "invalid"
SIMULATION_FAILED = "simulation_failed"  # statically ok, but the object moved in simulation (--simulate)
STATUSES = (OK, IK_FAILED, TORQUE_EXCEEDED, FRICTION_INFEASIBLE, SIMULATION_FAILED, INVALID)
# IKReport's float fields that JSON writes as null when not finite (read back as NaN)
IK_DISTANCE_KEYS = (
    "max_tip_error_m",
    "attitude_error_rad",
    "min_hand_object_distance_m",
    "min_tip_object_distance_m",
    "min_hand_hand_distance_m",
)


def _jsonable(x: Any) -> Any:
    """Numpy arrays and scalars to lists and floats; non-finite floats to None (JSON has no NaN)."""
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return _jsonable(x.item())
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


@dataclass(frozen=True)
class IKReport:
    """How the inverse kinematics went.

    Attributes:
        success: the solver converged and forward kinematics confirms the contacts and attitude.
        solver: the solver's name (e.g. "SNOPT").
        time_s: wall time of the IK solve [s], restarts included.
        max_tip_error_m: largest distance between a fingertip centre and its target, by FK [m].
        attitude_error_rad: angle between W's −z and the gravity direction carried by the object [rad].
        restarts: solves tried beyond the first.
        collision_checked: the hand–object distances were measured (with success: nothing deeper than
            1 mm in the object); hand–hand distances are always measured.
        min_hand_object_distance_m: smallest signed distance [m] (negative: penetration) between the
            object and the hand geometry other than the contact tips'; hand_object_pair: [link, "object"].
        min_tip_object_distance_m: the same for the contact tips' geometry (about 0: they touch);
            tip_object_pair: [link, "object"].
        min_hand_hand_distance_m: smallest signed distance [m] over the checked pairs of hand geometries;
            hand_hand_pair: [link, link].
        Distances are NaN (null in JSON, and in results written before they existed) when not measured.
    """

    success: bool = False
    solver: str = ""
    time_s: float = 0.0
    max_tip_error_m: float = math.nan
    attitude_error_rad: float = math.nan
    restarts: int = 0
    collision_checked: bool = False
    min_hand_object_distance_m: float = math.nan
    hand_object_pair: tuple[str, ...] = ()
    min_tip_object_distance_m: float = math.nan
    tip_object_pair: tuple[str, ...] = ()
    min_hand_hand_distance_m: float = math.nan
    hand_hand_pair: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("hand_object_pair", "tip_object_pair", "hand_hand_pair"):
            object.__setattr__(self, name, tuple(getattr(self, name)))


@dataclass(frozen=True)
class PlanResult:
    """The outcome of :func:`handplan.plan`.

    Frames: W world (z up), O the object's shape frame, B the hand's URDF root. Lists are in finger order.

    Attributes:
        status: one of ok, ik_failed, torque_exceeded, friction_infeasible, simulation_failed, invalid.
        reason: why the plan is not ok ("" when ok).
        hand: the hand's name; hand_urdf the absolute path of the URDF used.
        fingers: finger names in order; tip_frames finger → fingertip frame; tip_radius [m].
        object: the object spec (job-file form).
        contacts_O: (n, 3) contact points on the surface, in O [m]; normals_O (n, 3) outward unit normals.
        com_O: (3,) centre of mass in O [m].
        gravity_dir_O: (3,) the chosen attitude: the direction gravity points, in O.
        theorem_gravity_dir_O: (3,) the closed form's direction ĝ* (from the contact centroid through the
            COM), always reported; gravity_dir_O is ĝ* (or −ĝ*, of equal cost) whenever those forces fit the
            cones.
        theorem_pushes: the theorem's own forces −m g ĝ*/n push at every contact (ĝ*·n_i ≥ 0 for the outward
            normals n_i); False means some finger would have to pull. None when not computed (invalid
            results, files from before this field).
        theorem_in_cones: those forces also lie in the friction cones (each n_i within atan μ of ĝ*), so
            the plan keeps the theorem's attitude and its cost (m g)²/n; None when not computed.
        mu: the friction coefficient planned with (always finite; None only in invalid results and old files).
        mu_assumed: True when the job gave no friction and ``mu`` is the default
            :data:`handplan.run.jobs.DEFAULT_MU` (rubber fingertips on common objects).
        cost: Σ‖f_i‖² at the chosen attitude [N²]; min_cost the theorem's bound (m g)²/n [N²].
        X_WO: (4, 4) pose of O in W; X_WB (4, 4) pose of the URDF root in W (fixed bases too).
        q: joint name → position [rad or m] of the hand's movable joints.
        forces_W: (n, 3) force of each finger on the object, in W [N].
        torques: joint → torque holding the grasp [N·m]; effort_limits joint → limit [N·m].
        effort_sources: joint → where its limit comes from (the hand spec's ``effort_sources``, a
            datasheet or ``unverified: ...``; ``the job's effort_limits`` for a job override); empty in files
            from before it.
        wrist_wrench_W: for a floating hand, the wrench [N, N·m] the wrist applies to the palm, in W, about
            the palm origin; None for fixed bases.
        friction: the friction solution's numbers (normal forces, friction use, …) at the planning cones
            (μ_plan, least normal forces), or None.
        margins: the margins planned with (docs/results.md "Margins"): ``friction`` (m_μ), ``mu_plan`` =
            μ (1 − m_μ), ``min_normal_force_N`` (finger → N), ``idle_fingers``, ``disturbance_weights`` and
            ``disturbance_N``; after IK ``disturbance`` (the push check, per direction), and
            ``unmargined_cost_N2`` (the optimum's Σ‖f‖² without margins, the margins' force cost). None in
            invalid results and files from before margins.
        ik: an :class:`IKReport`.
        timing_s: stage → wall time [s].
        simulation: with ``--simulate``, the simulation of the plan (handplan.physics.SimulationResult's
            dict, docs/simulation.md); status ``simulation_failed`` when it did not pass. None otherwise.
    """

    status: str
    reason: str = ""
    hand: str = ""
    hand_urdf: str = ""
    fingers: tuple[str, ...] = ()
    tip_frames: dict[str, str] = field(default_factory=dict)
    tip_radius: float = math.nan
    object: dict[str, Any] = field(default_factory=dict)
    contacts_O: list[list[float]] = field(default_factory=list)
    normals_O: list[list[float]] = field(default_factory=list)
    com_O: list[float] = field(default_factory=list)
    gravity_dir_O: list[float] = field(default_factory=list)
    theorem_gravity_dir_O: list[float] = field(default_factory=list)
    theorem_pushes: bool | None = None
    theorem_in_cones: bool | None = None
    mu: float | None = None
    mu_assumed: bool = False
    cost: float = math.nan
    min_cost: float = math.nan
    X_WO: list[list[float]] = field(default_factory=list)
    X_WB: list[list[float]] = field(default_factory=list)
    q: dict[str, float] = field(default_factory=dict)
    forces_W: list[list[float]] = field(default_factory=list)
    torques: dict[str, float] = field(default_factory=dict)
    effort_limits: dict[str, float] = field(default_factory=dict)
    effort_sources: dict[str, str] = field(default_factory=dict)
    wrist_wrench_W: list[float] | None = None
    friction: dict[str, Any] | None = None
    margins: dict[str, Any] | None = None
    ik: IKReport = field(default_factory=IKReport)
    timing_s: dict[str, float] = field(default_factory=dict)
    simulation: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {', '.join(STATUSES)}, got {self.status!r}")
        # Store plain lists/floats so the result is immutable in practice and JSON-ready.
        for name in (
            "contacts_O",
            "normals_O",
            "com_O",
            "gravity_dir_O",
            "theorem_gravity_dir_O",
            "X_WO",
            "X_WB",
            "forces_W",
            "wrist_wrench_W",
        ):
            value = getattr(self, name)
            if isinstance(value, np.ndarray):
                object.__setattr__(self, name, value.tolist())
        object.__setattr__(self, "fingers", tuple(self.fingers))

    @property
    def ok(self) -> bool:
        """True when the plan succeeded."""
        return self.status == OK

    @property
    def torque_usage(self) -> dict[str, float]:
        """Joint → |τ| / limit [-] (1 means at the limit)."""
        return {
            j: abs(t) / self.effort_limits[j] if self.effort_limits.get(j) else math.inf
            for j, t in self.torques.items()
        }

    def to_dict(self) -> dict[str, Any]:
        """The JSON schema of a plan result (docs/results.md)."""
        d = asdict(self)
        d["fingers"] = list(self.fingers)
        d["schema_version"] = SCHEMA_VERSION
        return _jsonable(d)

    def to_json(self, indent: int | None = 2) -> str:
        """The result as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> PlanResult:
        """Read a result back from :meth:`to_dict`'s form."""
        if not isinstance(d, dict) or "status" not in d:
            raise JobError("a plan result must be a JSON object with a 'status' key")
        d = dict(d)
        version = d.pop("schema_version", 1)
        if not isinstance(version, int) or isinstance(version, bool) or not 1 <= version <= SCHEMA_VERSION:
            raise JobError(
                f"plan result schema_version {version!r} is not one this handplan reads (1 to {SCHEMA_VERSION})"
            )
        if version == 1:
            for old, new in RENAMED_IN_V2.items():
                if old in d:
                    d[new] = d.pop(old)
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(d) - known)
        if unknown:
            raise JobError(f"unknown keys in plan result: {unknown}; accepted: {sorted(known)}")
        ik = d.pop("ik", None) or {}
        for k in IK_DISTANCE_KEYS:
            if ik.get(k) is None:
                ik[k] = math.nan
        for k in ("tip_radius", "cost", "min_cost"):
            if k in d and d[k] is None:
                d[k] = math.nan
        return cls(ik=IKReport(**ik), **d)

    @classmethod
    def invalid(cls, reason: str, **known: Any) -> PlanResult:
        """A result for input that could not be planned at all (used by the CLI and batches)."""
        return cls(status=INVALID, reason=reason, **known)


def write_result(result: PlanResult, path: str | Path) -> Path:
    """Write result.json atomically (see :func:`write_text_atomic`); folders are created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomic(path, result.to_json() + "\n")


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` so that a reader, or a kill part-way, sees the old file or the new.

    The text goes to a temporary file in the same folder, is flushed to disk and renamed over ``path``;
    on any error the temporary file is removed and ``path`` is left as it was.

    Raises:
        OSError: the folder cannot be written, or ``path`` is a folder.
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, NEW_FILE_MODE)  # the umask applies, as for open()
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return path


def read_json(path: str | Path, what: str) -> Any:
    """The JSON content of a file the user names (``what``: e.g. "result file"), or a JobError naming it."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise JobError(f"{what} {str(path)!r} does not exist") from None
    except IsADirectoryError:
        raise JobError(
            f"{what} {str(path)!r} is a folder; give the file in it (e.g. {str(path / 'result.json')!r})"
        ) from None
    except OSError as e:
        raise JobError(f"{what} {str(path)!r} cannot be read: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise JobError(f"{what} {str(path)!r} is not a text (JSON) file") from None
    except json.JSONDecodeError as e:
        raise JobError(f"{what} {str(path)!r} is not valid JSON: {e}") from None


def read_result(path: str | Path) -> PlanResult:
    """Read a result.json written by :func:`write_result` or ``handplan plan``."""
    return PlanResult.from_dict(read_json(path, "result file"))
