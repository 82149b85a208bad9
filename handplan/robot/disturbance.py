"""The disturbance margin: the planned grasp resists a stated push on the object, in any direction.

After IK, with the hand at its planned configuration q and the object at X_WO, a force F [N] of the stated
magnitude pushes the object through its COM along each of the 26 DISTURBANCE_DIRECTIONS_W: up and down, and
eight azimuths 45° apart at the elevations 0 and ±35.26° (±x, ±y, ±z, the eight diagonals (±1, ±1, ±1)/√3 of W
and the same set turned 45° about z, so that no horizontal push lies more than 22.5° from one of them whatever
the hand's yaw). For each the fingers must balance the weight and the push together
with forces inside the planning cones (μ_plan and the least normal forces, at the same contacts) and the
joints must hold them within their limits: τ = g(q) + Σ Jᵢᵀ fᵢ from Pinocchio with the real Jacobians
(:func:`~handplan.robot.torques.hold_torques`).

The load −m g ẑ + F û is a weight of another size and direction, so each check is one force solve of the
same grasp with an effective mass |m g ẑ − F û| / g at the gravity direction of that load (in O): the 26
loads are right-hand sides of one prepared cone problem (:func:`~handplan.core.friction.solve.solve_loads`).

Two point contacts (a pinch) carry no moment about the line through them: a push with a moment about that
line cannot be resisted by any forces, and a simulation with point contact lets the object swing. Those
directions are reported as ``unbalanced`` (not failed): the grasp's own weight is balanced by the plan, and
no point-contact pinch resists them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core.friction.solve import solve_loads
from handplan.core.statics import Grasp
from handplan.robot.hands import Hand
from handplan.robot.torques import actuator_loads_many

__all__ = [
    "DISTURBANCE_DIRECTIONS_W",
    "DisturbanceCheck",
    "check_disturbance",
    "push_forces",
    "pushes_resisted",
    "resisted_pushes",
]

Array = NDArray[np.float64]


def _directions() -> Array:
    axes = np.vstack([np.eye(3), -np.eye(3)])
    corners = np.array([[x, y, z] for x in (1, -1) for y in (1, -1) for z in (1, -1)], dtype=float)
    d14 = np.vstack([axes, corners / math.sqrt(3.0)])
    c = s = math.sqrt(0.5)
    turned = d14 @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T  # the same, 45° about z
    return np.vstack([d14, turned[np.abs(turned[:, 2]) < 0.99]])  # ±z once


DISTURBANCE_DIRECTIONS_W = _directions()  # (26, 3) unit push directions in W (the module docstring)
LOAD_FLOOR_N = 1e-9  # a total load (weight + push) below this is no load: nothing to resist [N]


@dataclass(frozen=True)
class DisturbanceCheck:
    """How the grasp resists a push of ``force_N`` along each direction of ``directions_W``.

    Attributes:
        force_N: the push's magnitude [N].
        directions_W: (k, 3) unit push directions in W.
        status: per direction "ok", "friction" (no forces in the planning cones balance weight and push),
            "torque" (forces exist but some joint exceeds its limit) or "unbalanced" (two point contacts:
            the push has a moment about their line).
        torque_usage: per direction the largest |τ| / limit over the joints [-] (NaN unless forces exist).
        worst_joint: per direction the joint of that usage ("" unless forces exist).
        max_normal_force_N: per direction the largest finger normal force [N] (NaN unless forces exist).
        reason: per direction why it is not ok ("" when ok).
    """

    force_N: float
    directions_W: tuple[tuple[float, float, float], ...]
    status: tuple[str, ...]
    torque_usage: tuple[float, ...]
    worst_joint: tuple[str, ...]
    max_normal_force_N: tuple[float, ...]
    reason: tuple[str, ...]

    @property
    def passed(self) -> bool:
        """Every direction is ok or, for two contacts, unbalanced by any forces (see the module docstring)."""
        return all(s in ("ok", "unbalanced") for s in self.status)

    @property
    def first_failure(self) -> int | None:
        """Index of the first direction that failed (friction or torque), or None."""
        for k, s in enumerate(self.status):
            if s not in ("ok", "unbalanced"):
                return k
        return None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (docs/results.md, ``margins.disturbance``)."""
        return {
            "force_N": self.force_N,
            "passed": self.passed,
            "directions_W": [list(d) for d in self.directions_W],
            "status": list(self.status),
            "torque_usage": [None if not math.isfinite(u) else u for u in self.torque_usage],
            "worst_joint": list(self.worst_joint),
            "max_normal_force_N": [None if not math.isfinite(u) else u for u in self.max_normal_force_N],
            "reason": list(self.reason),
        }


def _loads_W(grasp: Grasp, force_N: float, U: Array) -> tuple[Array, NDArray[np.int64]]:
    """(k, 3) the weight and a push of ``force_N`` [N] along each direction U (k, 3), in W; the rows with a load."""
    weight_W = np.array([0.0, 0.0, -grasp.mass * grasp.gravity])  # the object's weight in W [N]
    load_W = weight_W + force_N * U  # (k, 3) weight and push together [N]
    return load_W, np.flatnonzero(np.linalg.norm(load_W, axis=1) >= LOAD_FLOOR_N)


def push_forces(
    grasp: Grasp,
    R_WO: ArrayLike,
    *,
    force_N: float,
    mu: float,
    max_normal_force: ArrayLike | None = None,
    min_normal_force: ArrayLike | None = None,
    directions_W: ArrayLike | None = None,
) -> list[Any]:
    """The contact forces that balance the weight and a push of ``force_N`` [N] along each direction.

    The force half of :func:`check_disturbance`, without the hand: it needs only the object's attitude, so a
    search screens candidates with it before IK.

    Args:
        grasp: contacts and outward normals about the COM, in O, and the object's mass [kg].
        R_WO: (3, 3) the object's orientation in W (gravity along −z of W).
        force_N: the push [N] (≥ 0).
        mu: the planning friction coefficient.
        max_normal_force: caps (n,) [N], or None.
        min_normal_force: least normal forces (n,) [N], or None.
        directions_W: (k, 3) unit push directions in W (default DISTURBANCE_DIRECTIONS_W).

    Returns:
        Per direction a :class:`~handplan.core.friction.FrictionSolution` (forces in O), or None where weight
        and push cancel (no load).
    """
    R = np.asarray(R_WO, dtype=float)
    U = DISTURBANCE_DIRECTIONS_W if directions_W is None else np.asarray(directions_W, dtype=float)
    load_W, held = _loads_W(grasp, force_N, U)
    out: list[Any] = [None] * len(U)
    if held.size:
        sols = solve_loads(
            grasp,
            load_W[held] @ R,  # in O: R_WOᵀ L_W
            mu,
            max_normal_force,
            min_normal_force=min_normal_force,
        )
        for k, sol in zip(held, sols, strict=True):
            out[int(k)] = sol
    return out


def resisted_pushes(
    grasp: Grasp,
    R_WO: ArrayLike,
    *,
    force_N: float,
    mu: float,
    max_normal_force: ArrayLike | None = None,
    min_normal_force: ArrayLike | None = None,
) -> list[Any] | None:
    """The feasible push solutions of :func:`push_forces`, or None as soon as one push is not resisted.

    The search's screen: the same forces, without solving the remaining pushes (nor, for the failing one,
    the reason) once the answer is no. A pinch's unbalanced moments count as resisted, as in
    :func:`pushes_resisted`.
    """
    R = np.asarray(R_WO, dtype=float)
    load_W, held = _loads_W(grasp, force_N, DISTURBANCE_DIRECTIONS_W)
    if not held.size:
        return []
    sols = solve_loads(
        grasp,
        load_W[held] @ R,
        mu,
        max_normal_force,
        min_normal_force=min_normal_force,
        stop_at_infeasible=True,
    )
    if not pushes_resisted(sols):
        return None
    return [s for s in sols if s.feasible]


def pushes_resisted(sols: Sequence[Any]) -> bool:
    """Whether every push of :func:`push_forces` has forces (a pinch's unbalanced moments excepted)."""
    return all(s is None or s.feasible or s.solver == "equilibrium check" for s in sols)


def check_disturbance(
    hand: Hand,
    q: Mapping[str, float],
    X_WB: ArrayLike,
    X_WO: ArrayLike,
    grasp: Grasp,
    p_TC: ArrayLike,
    *,
    fingers: Sequence[str],
    force_N: float,
    mu: float,
    max_normal_force: ArrayLike | None = None,
    min_normal_force: ArrayLike | None = None,
    effort_limits: Mapping[str, float] | None = None,
    directions_W: ArrayLike | None = None,
) -> DisturbanceCheck:
    """Check that the grasp resists a push of ``force_N`` [N] through the COM along every direction.

    Args:
        hand: the hand.
        q: its configuration, joint → position [rad or m].
        X_WB: (4, 4) pose of its base in W (as for :func:`~handplan.robot.torques.hold_torques`).
        X_WO: (4, 4) pose of the object frame O in W.
        grasp: contacts and outward normals about the COM, in O, and the object's mass [kg].
        p_TC: (n, 3) contact points in the tip frames [m].
        fingers: the finger of each contact.
        force_N: the push [N] (≥ 0).
        mu: the planning friction coefficient (the job's μ less the friction margin).
        max_normal_force: caps (n,) [N], or None.
        min_normal_force: least normal forces (n,) [N], or None.
        effort_limits: joint → limit overrides [N·m].
        directions_W: (k, 3) unit push directions in W (default DISTURBANCE_DIRECTIONS_W).

    Returns:
        A :class:`DisturbanceCheck`.
    """
    R_WO = np.asarray(X_WO, dtype=float)[:3, :3]
    U = DISTURBANCE_DIRECTIONS_W if directions_W is None else np.asarray(directions_W, dtype=float)
    status: list[str] = []
    usage: list[float] = []
    worst: list[str] = []
    fmax: list[float] = []
    reasons: list[str] = []
    sols = push_forces(
        grasp,
        R_WO,
        force_N=force_N,
        mu=mu,
        max_normal_force=max_normal_force,
        min_normal_force=min_normal_force,
        directions_W=U,
    )
    held = [k for k, sol in enumerate(sols) if sol is not None and sol.feasible]
    F_W = np.array([np.asarray(sols[k].forces) @ R_WO.T for k in held]).reshape(len(held), grasp.n, 3)
    loads = actuator_loads_many(hand, q, X_WB, F_W, p_TC, fingers=tuple(fingers), effort_limits=effort_limits)
    row = {k: r for r, k in enumerate(held)}
    within = loads.within_limits  # (len(held),): computed once, not per push
    # the first of the largest usage of each push
    first_worst = np.argmax(loads.usage, axis=1) if loads.actuators else None

    def where(u: Any) -> str:
        return f"a push of {force_N:.3g} N along {np.round(u, 3).tolist()} (W)"

    for k, (u, sol) in enumerate(zip(U, sols, strict=True)):
        if sol is None:  # no load
            status.append("ok")
            usage.append(0.0)
            worst.append("")
            fmax.append(0.0)
            reasons.append("")
            continue
        if not sol.feasible:
            unbalanced = sol.solver == "equilibrium check"
            status.append("unbalanced" if unbalanced else "friction")
            usage.append(math.nan)
            worst.append("")
            fmax.append(math.nan)
            reasons.append(f"{where(u)}: {sol.reason}")
            continue
        r = row[k]
        a = int(first_worst[r]) if first_worst is not None else -1
        j = loads.actuators[a] if a >= 0 else ""
        usage.append(float(loads.usage[r, a]) if a >= 0 else 0.0)
        worst.append(j)
        fmax.append(float(np.max(sol.normal_forces)))
        if within[r]:
            status.append("ok")
            reasons.append("")
        else:
            status.append("torque")
            reasons.append(
                f"{where(u)}: joint {j!r} needs {abs(loads.torque[r, a]):.3g} N·m but its limit is "
                f"{loads.limit[a]:.3g} N·m "
                f"({loads.usage[r, a]:.0%} of it)"
            )
    return DisturbanceCheck(
        float(force_N),
        tuple(tuple(float(x) for x in u) for u in U),  # type: ignore[misc]
        tuple(status),
        tuple(usage),
        tuple(worst),
        tuple(fmax),
        tuple(reasons),
    )
