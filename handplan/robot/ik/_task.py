"""One solve's data (:class:`_Task`), its verification by forward kinematics, and one program solve."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan._pydrake import pydrake as _drake
from handplan.errors import GraspError
from handplan.robot.ik._program import (
    _DISABLED_GRAVITY_FORMS,
    PAD_AXIS_LENGTH_M,
    TIP_CONSTRAINT_HALF_WIDTH_M,
    _gravity_forms,
    _Program,
)
from handplan.robot.ik.result import ATTITUDE_TOLERANCE_RAD, PAD_ANGLE_TOLERANCE_RAD, TIP_TOLERANCE_M

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik.model import DrakeHandModel

Array = NDArray[np.float64]

JOINT_LIMIT_TOLERANCE = 1e-6  # a verified joint is within its limits by this [rad] or [m]


def _check_inputs(
    model: DrakeHandModel, p_OC: ArrayLike, n_O: ArrayLike, g_O: ArrayLike, fingers: Sequence[str] | None
) -> tuple[Array, Array, Array, tuple[str, ...]]:
    hand = model.hand
    p = np.asarray(p_OC, dtype=float)
    n = np.asarray(n_O, dtype=float)
    g = np.asarray(g_O, dtype=float).reshape(-1)
    if p.ndim != 2 or p.shape[1] != 3:
        raise GraspError(f"p_OC must have shape (n, 3), got {p.shape}")
    if n.shape != p.shape:
        raise GraspError(f"n_O must have the shape of p_OC {p.shape}, got {n.shape}")
    g_norm = math.sqrt(g.dot(g)) if g.shape == (3,) else math.nan  # as np.linalg.norm sums
    if g.shape != (3,) or not np.isfinite(g).all() or g_norm < 1e-12:
        raise GraspError(f"g_O must be a finite nonzero 3-vector, got {np.asarray(g_O)!r}")
    if not (np.isfinite(p).all() and np.isfinite(n).all()):
        raise GraspError("p_OC and n_O must be finite")
    norms = np.sqrt((n * n).sum(axis=1))  # as np.linalg.norm(n, axis=1) sums
    if (norms < 1e-12).any():
        raise GraspError(f"contact normals must be nonzero, got norms {norms}")
    fingers_t = tuple(hand.fingers[: p.shape[0]]) if fingers is None else tuple(fingers)
    for f in fingers_t:
        if f not in hand.fingers:
            raise GraspError(f"unknown finger {f!r}; fingers of {hand.name} are: {', '.join(hand.fingers)}")
    if len(set(fingers_t)) != len(fingers_t):
        raise GraspError(f"fingers must be distinct, got {fingers_t}")
    if len(fingers_t) != p.shape[0]:
        raise GraspError(
            f"{p.shape[0]} contacts but {len(fingers_t)} fingers {fingers_t} "
            f"(hand {hand.name} has {len(hand.fingers)}: {', '.join(hand.fingers)})"
        )
    return p, n / norms[:, None], g / g_norm, fingers_t


@dataclass
class _Task:
    """One solve_ik call's data, shared by the solve stages."""

    fingers: tuple[str, ...]
    tips: Array  # (n, 3) tip-centre targets in O [m]
    normals: Array  # (n, 3) outward unit normals in O
    g: Array  # (3,) unit gravity direction in O
    R0: Array  # (3, 3) R_WO with g down and yaw 0
    lower: Array  # (nq,) bounds on q (object pose pinned when fixed)
    upper: Array
    X_WO0: Array  # (4, 4) object pose of the first guess
    object_fixed: bool
    restarts: int
    seed: int  # of solve_ik's restarts: the program's draw from default_rng(seed), the Jacobian stage's
    resolves: int | None = None  # collision re-solves allowed (None: one per configuration that penetrates)
    _rng: np.random.Generator | None = None
    _Qg: tuple[Array, Array, Array] | None = None

    @property
    def rng(self) -> np.random.Generator:
        """The program's restarts' generator, default_rng(seed), made on first use (most solves need none)."""
        if self._rng is None:
            self._rng = np.random.default_rng(self.seed)
        return self._rng

    @property
    def Qg(self) -> tuple[Array, Array, Array]:
        """The gravity quadratic forms of g (:func:`_gravity_forms`), made on first use (by the program)."""
        if self._Qg is None:
            self._Qg = _gravity_forms(self.g)
        return self._Qg

    def tip(self, f: str) -> Array:
        return self.tips[self.fingers.index(f)]

    def pad(self, f: str) -> Array:
        """Target in O of the point PAD_AXIS_LENGTH_M along finger f's pad normal (the pad faces −n)."""
        i = self.fingers.index(f)
        return self.tips[i] - PAD_AXIS_LENGTH_M * self.normals[i]


@dataclass
class _Check:
    tip_errors: Array  # (n,) [m]
    attitude: float  # [rad]
    pad_angle: float  # [rad], largest over the flat-pad fingers (0 for none)
    joint_violation: (
        float  # [rad] or [m], largest excursion past a joint limit, mimic coupling or object bound
    )

    @property
    def ok(self) -> bool:
        return (
            float(self.tip_errors.max(initial=0.0)) <= TIP_TOLERANCE_M
            and self.attitude <= ATTITUDE_TOLERANCE_RAD
            and self.pad_angle <= PAD_ANGLE_TOLERANCE_RAD
            and self.joint_violation <= JOINT_LIMIT_TOLERANCE
        )


def _check(model: DrakeHandModel, q: Array, task: _Task, fingers: tuple[str, ...] | None = None) -> _Check:
    """Verify q by forward kinematics: tip errors, attitude and pad directions (of ``fingers``), limits.

    The limits: each hand joint's, each mimic coupling, and the object position's bounds in ``task`` (a
    given position, or a free object's height above the floor a fixed base stands on).
    """
    fingers = task.fingers if fingers is None else fingers
    model.set_q(q)
    plant, ctx, frame_O = model.plant, model.plant_context, model.object_frame
    errs, pad = [], 0.0
    for f in fingers:
        i = task.fingers.index(f)
        X_OT = plant.CalcRelativeTransform(ctx, frame_O, model.tip_frames[f])
        e = X_OT.translation() - task.tips[i]
        errs.append(math.sqrt(e.dot(e)))  # np.linalg.norm's sum, without its overhead
        if f in model.pad_axes:
            a = X_OT.rotation().matrix() @ model.pad_axes[f]
            pad = max(pad, float(math.acos(np.clip(-a @ task.normals[i], -1.0, 1.0))))
    R_WO = frame_O.CalcPoseInWorld(ctx).rotation().matrix()
    qh = q[model.hand_q]
    viol = float(np.maximum(model.hand_lower - qh, qh - model.hand_upper).max(initial=0.0))
    # the object's position within the task's bounds (a free object above the floor a fixed base stands on)
    io = model.object_q[4:]
    viol = max(viol, float(np.maximum(task.lower[io] - q[io], q[io] - task.upper[io]).max()))
    if model.mimic:
        qs = q.tolist()
        for i, m, mult, off in model.mimic:
            viol = max(viol, abs(qs[i] - mult * qs[m] - off))
    return _Check(np.array(errs), _angle_to_down(R_WO @ task.g), pad, viol)


def _solve_program(
    model: DrakeHandModel,
    prg: _Program,
    task: _Task,
    lower: Array,
    upper: Array,
    x0: Array,
    options: Any = None,
) -> tuple[bool, Array]:
    """Update the cached program's bounds for ``task``, solve from x0; (solver success, q)."""
    MathematicalProgramResult = _drake("solvers").MathematicalProgramResult

    h = TIP_CONSTRAINT_HALF_WIDTH_M
    for f, c in prg.tip_constraints.items():
        c.set_bounds(task.tip(f) - h, task.tip(f) + h)
    for f, c in prg.pad_constraints.items():
        c.set_bounds(task.pad(f) - h, task.pad(f) + h)
    object_fixed = bool(np.all(lower[model.object_q] == upper[model.object_q]))
    for k in range(3):
        # A fixed object pose carries the attitude (checked by the caller): the gravity rows are then made
        # trivially true (0 = 0, and −|ζ|² = −1 ≤ GRAVITY_Z_MAX), as their bounds cannot be changed.
        prg.gravity[k].UpdateCoefficients(
            _DISABLED_GRAVITY_FORMS[k] if object_fixed else task.Qg[k], np.zeros(4)
        )
    prg.box.set_bounds(lower, upper)
    result = MathematicalProgramResult()
    model._solver.Solve(prg.prog, x0, model._options if options is None else options, result)
    q = np.asarray(result.GetSolution(prg.prog.decision_variables()), dtype=float)
    return bool(result.is_success()), q


def _angle_to_down(v_W: Array) -> float:
    """Angle [rad] between v_W and −ẑ_W."""
    x, y, z = (v_W / math.sqrt(v_W.dot(v_W))).tolist()  # np.linalg.norm's sum, without its overhead
    return math.atan2(math.hypot(x, y), -z)
