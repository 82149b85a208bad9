"""solve_ik: the fingertips on the contacts at the gravity attitude, verified, with no penetration."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly as _readonly
from handplan.core.statics import rotation_gravity_down
from handplan.errors import GraspError
from handplan.robot.ik._jacobian import _wxyz
from handplan.robot.ik._restarts import DEFAULT_RESTARTS, _fit_object_pose, _place, _Search, _solve_clean
from handplan.robot.ik._task import _angle_to_down, _Check, _check, _check_inputs, _Task
from handplan.robot.ik.clearance import (
    PENETRATION_TOLERANCE_M,
    TIP_GAP_REPORT_M,
    TIP_GAP_TOLERANCE_M,
    Clearance,
    tip_gaps,
)
from handplan.robot.ik.floor import fixed_object_reason, object_depth
from handplan.robot.ik.model import DrakeHandModel
from handplan.robot.ik.result import ATTITUDE_TOLERANCE_RAD, TIP_TOLERANCE_M, IKResult

__all__ = ["solve_ik"]

Array = NDArray[np.float64]


OVERLAP_SCREEN_MARGIN_M = (
    1e-9  # the tip-overlap screen's margin over rounding (a pair this near is measured) [m]
)


def solve_ik(
    model: DrakeHandModel,
    p_OC: ArrayLike,
    n_O: ArrayLike,
    g_O: ArrayLike,
    *,
    X_WO_fixed: ArrayLike | None = None,
    p_WO: ArrayLike | None = None,
    fingers: Sequence[str] | None = None,
    seed: int = 0,
    restarts: int = DEFAULT_RESTARTS,
    q_seed: Mapping[str, float] | None = None,
    collision: bool = True,
    resolves: int | None = None,
) -> IKResult:
    """Find hand joint positions whose fingertips touch the contacts with the object at the gravity attitude.

    Args:
        model: from :func:`get_hand_model`.
        p_OC: (n, 3) contact points in O [m], one per finger, in finger order.
        n_O: (n, 3) outward unit surface normals at the contacts, in O (normalized here). A spherical
            tip's centre goes to p + r·n; a flat pad (``hand.pad_normals``) also turns to face −n.
        g_O: (3,) the gravity direction expressed in O (normalized here); R_WO g_O is made −ẑ_W.
        X_WO_fixed: (4, 4) fix the object pose in W (its R_WO must already satisfy R_WO g_O ≈ −ẑ_W).
        p_WO: (3,) object position in W [m]: for a floating hand the object's pose is then fixed there
            (default the origin); for a fixed-base hand the position is fixed and the yaw stays free
            (default: both free). Ignored when ``X_WO_fixed`` is given.
        fingers: the finger of each contact (default the hand's first n fingers).
        seed: seed of the random restarts (the result is reproducible for a given seed).
        restarts: number of random restarts after the first attempt from the nominal posture.
        q_seed: joint name -> initial value for the first attempt (e.g. a previous solution).
        collision: also keep the hand out of the object's collision geometry (when the model has one).
        resolves: at most this many collision-constrained re-solves (~10–30 ms each) of configurations that
            reach the contacts but penetrate, over all restarts (None: no cap). The search passes 1 for a
            floating hand: on the Dex3-1 and Ability hands a first re-solve that fails is nearly never
            followed by one that succeeds, and a candidate is cheaper replaced than retried.

    Returns:
        An :class:`IKResult`; ``success`` False with a ``reason`` when no verified solution was found.

    Raises:
        GraspError: on malformed contacts, normals, gravity direction, finger names or ``X_WO_fixed``.
    """
    t_start = time.perf_counter()
    p, n, g, fingers_t = _check_inputs(model, p_OC, n_O, g_O, fingers)
    hand = model.hand
    targets = p + float(hand.tip_radius) * n  # (n, 3) tip centres in O
    R0 = np.array(rotation_gravity_down(g))  # R_WO with yaw 0

    # Object pose: fixed (given / floating hand) or free with an initial guess.
    fixed_X_WO: Array | None = None
    if X_WO_fixed is not None:
        fixed_X_WO = np.asarray(X_WO_fixed, dtype=float)
        if fixed_X_WO.shape != (4, 4):
            raise GraspError(f"X_WO_fixed must be a 4x4 pose, got shape {fixed_X_WO.shape}")
        tilt = _angle_to_down(fixed_X_WO[:3, :3] @ g)
        if tilt > ATTITUDE_TOLERANCE_RAD:
            raise GraspError(
                f"X_WO_fixed puts g_O at {tilt:.3g} rad from -z_W (accepted: <= "
                f"{ATTITUDE_TOLERANCE_RAD:g} rad)"
            )
    elif hand.floating:
        fixed_X_WO = np.eye(4)
        fixed_X_WO[:3, :3] = R0
        if p_WO is not None:
            fixed_X_WO[:3, 3] = np.asarray(p_WO, dtype=float).reshape(3)

    with model._lock:
        x0 = model.q_nominal.copy() if q_seed is None else model.q_full(q_seed)
        X_WO0 = fixed_X_WO if fixed_X_WO is not None else _fit_object_pose(model, fingers_t, targets, R0, x0)
        if fixed_X_WO is None and p_WO is not None:
            X_WO0 = X_WO0.copy()
            X_WO0[:3, 3] = np.asarray(p_WO, dtype=float).reshape(3)
        lower, upper = model.q_lower.copy(), model.q_upper.copy()
        # how far the object reaches below its origin at this attitude (what a floor needs)
        depth = object_depth(model, p, g) if hand.floor is not None else 0.0
        if fixed_X_WO is not None:  # its 7 positions (quaternion wxyz, then xyz), as q_full sets them
            lower[model.object_q] = upper[model.object_q] = np.concatenate(
                (_wxyz(fixed_X_WO[:3, :3]), fixed_X_WO[:3, 3])
            )
        elif p_WO is not None:  # fixed-base hand: the object's position is given, its yaw stays free
            lower[model.object_q[4:]] = upper[model.object_q[4:]] = np.asarray(p_WO, dtype=float).reshape(3)
        elif hand.floor is not None:  # a free object stays above the floor the base stands on
            lower[model.object_q[6]] = max(lower[model.object_q[6]], hand.floor + depth)
            X_WO0 = X_WO0.copy()
            X_WO0[2, 3] = max(X_WO0[2, 3], lower[model.object_q[6]])
        task = _Task(
            fingers_t,
            targets,
            n,
            g,
            R0,
            lower,
            upper,
            X_WO0,
            fixed_X_WO is not None,
            int(restarts),
            int(seed),
            None if resolves is None else int(resolves),
        )
        x0 = _place(model, x0, X_WO0, task)

        z_fixed = (
            float(fixed_X_WO[2, 3])
            if fixed_X_WO is not None
            else (None if p_WO is None else float(np.asarray(p_WO, dtype=float).reshape(3)[2]))
        )
        # no solve where the answer is known: tip balls inside each other, an object fixed through the floor
        refused = _overlapping_tips(model, task) or fixed_object_reason(model, z_fixed, depth)
        search = _Search(False, x0, 0, "", 0) if refused else _solve_clean(model, task, x0, collision)
        q = search.q
        check = search.check or _check(model, q, task)  # the verification by forward kinematics of q
        clearance = search.clearance or model.clearance(q, fingers_t)  # every pair, for the report
        success = search.ok and check.ok and clearance.clean
        reason = refused or ("" if success else _search_failure_reason(search, check, clearance, collision))
        if success and model.object_geometry_ids and not search.touching:
            # the planned contact must be where the finger's own geometry touches: a tip sphere that sticks
            # out of the fingertip's hull touches the object where the real finger does not
            gaps = tip_gaps(model, q, fingers_t, TIP_GAP_REPORT_M)
            far = {f: d for f, d in gaps.items() if d > TIP_GAP_TOLERANCE_M}
            if far:
                success = False
                reason = "; ".join(_gap_reason(f, d) for f, d in far.items())
        model.set_q(q)
        X_WB = (
            model.base_frame.CalcPoseInWorld(model.plant_context).GetAsMatrix4()
            if hand.floating
            else np.asarray(hand.X_WB, dtype=float)
        )
        X_WO = model.object_frame.CalcPoseInWorld(model.plant_context).GetAsMatrix4()
        q_named = model.q_dict(q)
    return IKResult(
        success=bool(success),
        solver=search.solver or model.solver_name,
        time_s=time.perf_counter() - t_start,
        max_tip_error_m=float(check.tip_errors.max()),
        attitude_error_rad=float(check.attitude),
        q=q_named,
        X_WB=_readonly(X_WB, copy=not hand.floating),  # a floating palm's pose is a fresh array
        X_WO=_readonly(X_WO, copy=False),
        restarts_used=int(search.used),
        collision_checked=bool(model.object_geometry_ids),
        reason=reason,
        tip_errors_m=_readonly(check.tip_errors, copy=False),
        fingers=fingers_t,
        pad_angle_error_rad=float(check.pad_angle),
        clearance=clearance,
    )


def _overlapping_tips(model: DrakeHandModel, task: _Task) -> str:
    """Why two fingertips cannot both be at their contacts, or "".

    A tip is a ball of radius ``tip_radius`` centred at its target p + r·n, whatever the configuration:
    two targets closer than 2r put the balls inside each other by the difference.
    """
    r = float(model.hand.tip_radius)
    if r <= 0.0:
        return ""
    # a screen on squared distances in Python floats (the targets are seldom near): only a pair within
    # 2r (and a rounding margin) of each other is measured as below
    near = 2.0 * r - PENETRATION_TOLERANCE_M + OVERLAP_SCREEN_MARGIN_M
    t = task.tips.tolist()
    if all(
        (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2 >= near * near
        for i, a in enumerate(t)
        for b in t[i + 1 :]
    ):
        return ""
    worst: tuple[float, int, int] | None = None
    for i in range(len(task.fingers)):
        for j in range(i + 1, len(task.fingers)):
            depth = 2.0 * r - float(np.linalg.norm(task.tips[i] - task.tips[j]))
            if depth > PENETRATION_TOLERANCE_M and (worst is None or depth > worst[0]):
                worst = (depth, i, j)
    if worst is None:
        return ""
    depth, i, j = worst
    fi, fj = task.fingers[i], task.fingers[j]
    return (
        f"the fingertips of {fi!r} and {fj!r} (links {model.hand.tip_frames[fi]!r} and "
        f"{model.hand.tip_frames[fj]!r}) would be {depth * 1e3:.1f} mm inside each other: their centres "
        f"(contact + r·n) are {(2.0 * r - depth) * 1e3:.1f} mm apart, less than two tip radii "
        f"({2e3 * r:.0f} mm; tolerance {PENETRATION_TOLERANCE_M * 1e3:g} mm)"
    )


def _search_failure_reason(search: _Search, check: _Check, clearance: Clearance, collision: bool) -> str:
    if not search.reached:
        return _failure_reason(check, search.used, search.how)
    resolve = (
        "with collision-constrained re-solves"
        if collision
        else "collision-constrained re-solves off (ik collision: false)"
    )
    return (
        f"inverse kinematics reached the contacts {search.reached} time(s) in {search.used} restart(s) "
        f"({search.how}; {resolve}), but each configuration penetrates (tolerance "
        f"{PENETRATION_TOLERANCE_M * 1e3:g} mm); the least deep has {clearance.describe()}"
    )


def _failure_reason(check: _Check, used: int, how: str) -> str:
    e = float(check.tip_errors.max())
    pad = f", pad angle error {check.pad_angle:.2e} rad" if check.pad_angle > 0 else ""
    return (
        f"inverse kinematics found no verified configuration after {used} restart(s) ({how}); the "
        f"closest had tip error {e * 1e3:.2f} mm (tolerance {TIP_TOLERANCE_M * 1e3:g} mm), attitude "
        f"error {check.attitude:.2e} rad (tolerance {ATTITUDE_TOLERANCE_RAD:g}){pad}: the contacts are "
        f"likely out of the hand's reach"
    )


def _gap_reason(finger: str, gap_m: float) -> str:
    """Why a configuration whose finger's own tip geometry is ``gap_m`` [m] from the object is no grasp."""
    far = f"more than {1e3 * TIP_GAP_REPORT_M:g}" if math.isinf(gap_m) else f"{1e3 * gap_m:.2f}"
    return (
        f"finger {finger!r}'s own tip geometry does not touch the object at its contact ({far} mm away; "
        f"tolerance {1e3 * TIP_GAP_TOLERANCE_M:g} mm): the tip sphere sticks out of the fingertip there"
    )
