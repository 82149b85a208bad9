"""SimulationResult: what a simulation of a plan found, and its JSON schema (docs/simulation.md).

``handplan simulate RESULT.json --out DIR`` writes ``DIR/simulation.json``: :meth:`SimulationResult.to_dict`.
Frames: W the plan's world (z up), O the object, P the palm. Lists of fingers are in the plan's order.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from handplan.errors import JobError, SimulationError
from handplan.results import read_json, write_text_atomic

__all__ = [
    "SIMULATION_SCHEMA_VERSION",
    "SimulationResult",
    "SimulationTest",
    "read_simulation",
    "write_simulation",
]

SIMULATION_SCHEMA_VERSION = 1


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if hasattr(x, "tolist"):
        return _jsonable(x.tolist())
    return x


@dataclass(frozen=True)
class SimulationTest:
    """One test of the protocol in one gravity direction.

    Attributes:
        name: ``hold``, ``gravity6`` or ``lift``.
        direction: for gravity6 the axis of O gravity points along (``+x``, ``-x``, … ``-z``); ``""`` else.
        passed: the object ended within ``tol_mm`` and ``tol_deg`` of its planned pose relative to the palm.
        drift_mm: distance [mm] the COM moved relative to the palm, at the end of the test.
        drift_deg: rotation [deg] of the object relative to the palm, at the end.
        max_drift_mm, max_drift_deg: the largest drifts over the test [mm], [deg].
        tol_mm, tol_deg: the pass limits [mm], [deg].
        gravity_dir_O: (3,) unit direction gravity points, in O.
        duration_s: simulated time [s].
        t_s: (k,) sample times [s].
        p_WO: (k, 3) object frame origin in W [m]; quat_WO: (k, 4) its orientation (w, x, y, z).
        drift_mm_t, drift_deg_t: (k,) drifts at the samples [mm], [deg].
        forces_W: (k, n, 3) force each finger applies on the object, in W [N] (0 when not touching).
        q_t: joint -> (k,) positions [rad] or [m].
        steady_forces_W: (n, 3) mean of ``forces_W`` over the last ``steady_window_s`` [N].
        planned_forces_W: (n, 3) the forces the feed-forward commands, in W [N].
        steady_window_s: the averaging window [s].
        forces_feasible: the friction solver found forces inside the cones for this direction (hold and
            lift: the plan's own, always True).
        feedforward: joint -> the commanded feed-forward torque at t = 0 [N·m] or [N] (before clipping).
        clipped: joints whose feed-forward exceeds their effort limit (the actuator clips it).
        note: how the command was made, or why the forces are not the planner's.
    """

    name: str
    direction: str
    passed: bool
    drift_mm: float
    drift_deg: float
    max_drift_mm: float
    max_drift_deg: float
    tol_mm: float
    tol_deg: float
    gravity_dir_O: list[float]
    duration_s: float
    t_s: list[float] = field(default_factory=list)
    p_WO: list[list[float]] = field(default_factory=list)
    quat_WO: list[list[float]] = field(default_factory=list)
    drift_mm_t: list[float] = field(default_factory=list)
    drift_deg_t: list[float] = field(default_factory=list)
    forces_W: list[list[list[float]]] = field(default_factory=list)
    q_t: dict[str, list[float]] = field(default_factory=dict)
    steady_forces_W: list[list[float]] = field(default_factory=list)
    planned_forces_W: list[list[float]] = field(default_factory=list)
    steady_window_s: float = 0.0
    forces_feasible: bool = True
    feedforward: dict[str, float] = field(default_factory=dict)
    clipped: tuple[str, ...] = ()
    note: str = ""

    @property
    def label(self) -> str:
        """``hold``, ``lift`` or ``gravity6 +x`` etc."""
        return f"{self.name} {self.direction}" if self.direction else self.name


@dataclass(frozen=True)
class SimulationResult:
    """The outcome of :func:`handplan.physics.simulate`.

    Attributes:
        passed: every test passed.
        reason: the failed tests and by how much ("" when passed).
        hand: the hand's name; fingers the plan's fingers (the order of the force rows).
        mu: the Coulomb friction simulated [-]; plan_mu the plan's (None for unlimited friction).
        contact: ``point`` or ``hydroelastic``; link_geometry ``tips`` or ``links``.
        time_step_s: the plant's discrete step [s].
        tests: one :class:`SimulationTest` per test and direction.
        gains: joint -> [kp, kd] of each PD actuator; effort_limits joint -> |u| bound [N·m] or [N].
        palm: the link drift is measured against.
        sim_time_s: simulated time over all tests [s]; wall_time_s the wall time they took [s].
    """

    passed: bool
    reason: str
    hand: str
    fingers: tuple[str, ...]
    mu: float
    plan_mu: float | None
    contact: str
    link_geometry: str
    time_step_s: float
    tests: tuple[SimulationTest, ...]
    gains: dict[str, list[float]] = field(default_factory=dict)
    effort_limits: dict[str, float] = field(default_factory=dict)
    palm: str = ""
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0

    @property
    def realtime_factor(self) -> float:
        """Simulated seconds per wall second [-]."""
        return self.sim_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def test(self, label: str) -> SimulationTest:
        """The test of that label (``hold``, ``lift``, ``gravity6 -z``, …).

        Raises:
            SimulationError: no such test (the labels are listed).
        """
        for t in self.tests:
            if t.label == label:
                return t
        raise SimulationError(f"no test {label!r}; tests are: {', '.join(t.label for t in self.tests)}")

    def to_dict(self) -> dict[str, Any]:
        """The JSON schema of simulation.json (docs/simulation.md)."""
        d = asdict(self)
        d["schema_version"] = SIMULATION_SCHEMA_VERSION
        d["realtime_factor"] = self.realtime_factor
        return _jsonable(d)

    def to_json(self, indent: int | None = None) -> str:
        """The result as JSON text (compact by default: the time series are long)."""
        return json.dumps(self.to_dict(), indent=indent)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SimulationResult:
        """Read a result back from :meth:`to_dict`'s form.

        Raises:
            JobError: not a simulation result (a key missing or unknown).
        """
        if not isinstance(d, dict) or "tests" not in d:
            raise JobError("a simulation result must be a JSON object with a 'tests' key")
        d = dict(d)
        d.pop("schema_version", None)
        d.pop("realtime_factor", None)
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise JobError(f"unknown keys in simulation result: {unknown}; accepted: {sorted(known)}")
        test_known = {f.name for f in fields(SimulationTest)}
        tests = []
        for t in d.pop("tests"):
            bad = sorted(set(t) - test_known)
            if bad:
                raise JobError(f"unknown keys in a simulation test: {bad}; accepted: {sorted(test_known)}")
            t = {
                k: (math.nan if v is None and k.startswith(("drift", "max_drift")) else v)
                for k, v in t.items()
            }
            t["clipped"] = tuple(t.get("clipped", ()))
            tests.append(SimulationTest(**t))
        d["fingers"] = tuple(d.get("fingers", ()))
        return cls(tests=tuple(tests), **d)


def write_simulation(result: SimulationResult, path: str | Path) -> Path:
    """Write simulation.json atomically (:func:`handplan.results.write_text_atomic`); folders are created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text_atomic(path, result.to_json() + "\n")


def read_simulation(path: str | Path) -> SimulationResult:
    """Read a simulation.json written by :func:`write_simulation` or ``handplan simulate``."""
    return SimulationResult.from_dict(read_json(path, "simulation file"))
