"""The restart strategy: kinematic candidates restart after restart, each measured and, if it penetrates, re-solved.

The first attempt starts at the nominal posture (or ``q_seed``) with the object placed to fit the nominal
fingertips; seeded restarts perturb the joints (the later half uniformly within the limits) and the object
yaw. A separable hand with the object fixed is solved one finger at a time; with the object free, the
joint problem first and the per-finger solve only as the fall-back.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, replace
from itertools import chain
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from handplan.core.rotations import rotation_z
from handplan.robot.ik._jacobian import REACH_SOLVER_NAME, _wxyz, reach
from handplan.robot.ik._push import PUSH_MAX_DEPTH_M, push_out
from handplan.robot.ik._resolve import _collision_solve
from handplan.robot.ik._task import _Check, _check, _solve_program, _Task
from handplan.robot.ik.clearance import (
    PENETRATION_TOLERANCE_M,
    TIP_GAP_REPORT_M,
    TIP_GAP_TOLERANCE_M,
    Clearance,
    tip_gaps,
)
from handplan.robot.ik.result import PAD_ANGLE_TOLERANCE_RAD

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik.model import DrakeHandModel

Array = NDArray[np.float64]

DEFAULT_RESTARTS = 8  # random restarts after the first (nominal) attempt
RESTART_SPREAD = 0.3  # early restarts perturb each joint by up to this fraction of its range [-]
WIDE_RESTART_FRACTION = 0.5  # the later half of the restarts sample the joints uniformly in their limits
RESTART_PALM_ANGLE_RAD = 0.4  # restart perturbation of a floating palm's orientation [rad]
RESTART_PALM_SHIFT_M = 0.02  # restart perturbation of a floating palm's position [m]
REACH_STARTS = 4  # Jacobian-stage starts (the first attempt's and restarts) before the program's solver
REACH_STARTS_PER_FINGER = 32  # ... per finger of a separable hand with the object fixed (_reach_per_finger)
REACH_ROUNDS = 4  # ... and its rounds: configurations, each finger re-solved from a new start [-]
REACH_RNG_STREAM = 0x4C4D  # the Jacobian stage's restarts draw from default_rng((this, seed)) [-]
# A Jacobian-stage configuration this little inside is re-solved at once, not after the stage's other
# starts: on a grasp the first start is typically 1–4 mm in (its re-solve ~7 ms), random restarts 15–20 mm.
SHALLOW_DEPTH_M = 0.005
SAME_CONFIGURATION_TOLERANCE = 1e-3  # restarts that land within this of each other found the same q [rad, m]
START_TIPS_CACHE_SIZE = 8  # (start, fingers) pairs whose palm-frame tips a model keeps (_tips_B)


def _fit_object_pose(
    model: DrakeHandModel, fingers: tuple[str, ...], targets: Array, R0: Array, x0: Array
) -> Array:
    """Guess X_WO for a fixed-base hand: gravity down, yaw and position fitting the nominal tips."""
    t_W = np.array([model.tip_positions_W(x0, f) for f in fingers])  # (n, 3)
    c_W0 = targets @ R0.T  # (n, 3) tip targets rotated so gravity is down, yaw 0
    if len(fingers) == 1:
        psi, pos = 0.0, t_W[0] - c_W0[0]
    else:
        psi, pos = _yaw_fit(c_W0, t_W)
    X = np.eye(4)
    X[:3, :3] = rotation_z(psi) @ R0
    X[:3, 3] = pos
    return X


def _place(model: DrakeHandModel, x0: Array, X_WO: Array, task: _Task) -> Array:
    """Return x0 with the object at X_WO and a floating palm placed so its nominal tips meet the targets."""
    if model.hand.floating:  # the fit and the quaternions compiled (_reach_kernel.place_palm)
        from handplan.robot.ik._reach_kernel import place_palm

        return place_palm(
            np.array(x0, dtype=float),
            model.object_q,
            model.base_q,
            np.array(X_WO, dtype=float),
            _tips_B(model, x0, task.fingers),
            np.ascontiguousarray(task.tips),
            np.array(model.hand.X_WB, dtype=float),
        )
    x = x0.copy()
    x[model.object_q[:4]] = _wxyz(X_WO[:3, :3])
    x[model.object_q[4:]] = X_WO[:3, 3]
    return x


def _tips_B(model: DrakeHandModel, x0: Array, fingers: tuple[str, ...]) -> Array:
    """(n, 3) the tip-frame origins of ``fingers`` in the palm frame B at x0 [m], by Drake FK.

    The first attempt's start (the nominal posture, or a seed a caller passes again) is the same call after
    call: the last :data:`START_TIPS_CACHE_SIZE` (start, fingers) pairs' tips are kept on the model (exactly
    what Drake returned for that x0), a restart's perturbed start is computed.
    """
    key = (x0.tobytes(), fingers)
    tB = model._start_tips.get(key)
    if tB is None:
        model.set_q(x0)
        tB = np.array(
            [
                model.plant.CalcRelativeTransform(model.plant_context, model.base_frame, model.tip_frames[f])
                .translation()
                .copy()
                for f in fingers
            ]
        )
        if len(model._start_tips) >= START_TIPS_CACHE_SIZE:
            model._start_tips.pop(next(iter(model._start_tips)))  # the oldest
        model._start_tips[key] = tB
    return tB


def _perturb(
    model: DrakeHandModel, x: Array, rng: np.random.Generator, joints: Array, wide: bool = False
) -> Array:
    """Return x with ``joints`` at random in-limit values: near the nominal posture, or anywhere (wide)."""
    y = x.copy()
    lo, hi = model.q_lower[joints], model.q_upper[joints]
    span = np.where(np.isfinite(hi - lo), hi - lo, 2 * math.pi)
    spread = 1.0 if wide else RESTART_SPREAD
    y[joints] = np.clip(model.q_nominal[joints] + spread * span * rng.uniform(-1, 1, joints.size), lo, hi)
    for i, m, mult, off in model.mimic:
        y[i] = mult * y[m] + off
    return y


@dataclass
class _Search:
    """What :func:`_solve_clean` found."""

    ok: bool  # q reaches the contacts (verified by FK) and penetrates nothing beyond the tolerance
    q: Array  # the clean configuration; else the least deep one that reaches; else the closest attempt
    used: int  # restarts used
    how: str  # the strategy, for reasons
    reached: int  # configurations found that reach the contacts (clean or not)
    clearance: Clearance | None = None  # of q, when measured with every pair (the report's)
    solver: str = ""  # what produced q: REACH_SOLVER_NAME for the Jacobian stage, "" for the program's solver
    check: _Check | None = None  # q's forward-kinematics verification, when already made
    touching: bool = False  # every finger's own tip geometry measured touching the object at its contact


@dataclass(frozen=True)
class _Candidate:
    """One attempt of the kinematic search."""

    verified: bool  # q reaches the contacts (FK-verified); False: the closest attempt when restarts ran out
    q: Array  # (nq,)
    start: Array  # (nq,) the start it was solved from
    used: int  # restarts used so far
    how: str  # the strategy
    solver: str = ""  # what produced q: REACH_SOLVER_NAME for the Jacobian stage, "" for the program's solver
    check: _Check | None = None  # q's forward-kinematics verification, when already made


def _solve_clean(model: DrakeHandModel, task: _Task, x0: Array, collision: bool) -> _Search:
    """Restart until a configuration reaches the contacts without penetration, within the restart budget.

    Each configuration the kinematic search verifies is measured (:meth:`~DrakeHandModel.clearance`). The
    Jacobian stage's come first; a clean one is the answer. With the object's pose fixed (a floating
    hand, or ``X_WO_fixed``) and a hand that is not solved finger by finger, one of them that penetrates
    by at most :data:`SHALLOW_DEPTH_M` is re-solved at once with the pairs bounded (``collision``; its
    other starts' configurations are seldom cleaner, and a shallow one is re-solved in a few ms); a
    deeper one waits, as the next start (~0.2 ms with its check) may be clean: when none is, the least deep is
    re-solved once. Then the program's restarts run as they would without the stage. A program
    configuration that penetrates is re-solved at once: warm-started at it the first time, and, when a
    later restart's kinematic solve lands on the same configuration again (the posture cost often draws
    restarts to one optimum), from that restart's perturbed start instead. When the re-solve fails too,
    the search goes on to its next restart. ``task.resolves`` caps the re-solves of the whole call (None:
    no cap); past it, configurations that penetrate are only measured. The floor a fixed base stands on
    is one of the pairs measured and bounded (:class:`~handplan.robot.ik.model.DrakeHandModel`). A clean
    configuration is the answer only when each finger's own tip geometry touches the object at its contact
    (within ``TIP_GAP_TOLERANCE_M``, :func:`~handplan.robot.ik.clearance.tip_gaps`); one whose tip sphere
    sticks out of the fingertip is passed over, and returned only when nothing else is found.
    """
    closest: Array | None = None
    best: tuple[float, Array, str] | None = None  # (depth [m], q, solver) of the least deep one reached
    pending: tuple[float, _Candidate] | None = None  # the least deep Jacobian-stage configuration
    # A Jacobian-stage configuration has had its re-solve. Only one with the object's pose fixed gets one
    # (and not a separable hand's, whose per-finger solves follow): the stage places a free object
    # anywhere that fits the tips, and a re-solve from there, which moves the hand only locally, fares
    # worse than the program's own start, whose posture cost also places the object.
    resolved_reach = not task.object_fixed or model.separable
    seen: list[Array] = []  # configurations reached that penetrated
    used, how, reached = 0, "", 0
    resolves_left = math.inf if task.resolves is None else int(task.resolves)  # collision re-solves
    untouched: _Search | None = None  # the first clean configuration whose tip geometry misses the object

    def touching(found: _Search) -> _Search | None:
        """``found`` when each finger's own tip geometry touches the object at its contact, else None.

        A clean configuration whose tip sphere sticks out of a fingertip's geometry (the planned contact
        is not where the finger touches) is no answer: the search goes on, and keeps the first such one
        for solve_ik's reason when nothing else is found.
        """
        nonlocal untouched
        if not model.object_geometry_ids:
            return found
        gaps = tip_gaps(model, found.q, task.fingers, TIP_GAP_REPORT_M)
        if all(d <= TIP_GAP_TOLERANCE_M for d in gaps.values()):
            return replace(found, touching=True)
        untouched = untouched or found
        return None

    def resolve(cand: _Candidate) -> _Search | None:
        """Re-solve a Jacobian-stage configuration with its pairs bounded; the clean result or None."""
        nonlocal best, resolves_left
        seen.append(cand.q)
        if resolves_left <= 0:
            return None
        resolves_left -= 1
        q_col = _collision_solve(model, task, cand.q, cand.q)
        if _check(model, q_col, task).ok:
            depth_col = model.clearance(q_col, task.fingers, 0.0).depth_m
            if depth_col <= PENETRATION_TOLERANCE_M:
                return touching(_Search(True, q_col, cand.used, cand.how, reached))
            if best is None or depth_col < best[0]:
                best = (depth_col, q_col, "")
        return None

    for cand in chain(_reach_candidates(model, task, x0), [None], _candidates(model, task, x0)):
        if cand is None:  # the Jacobian stage is done
            if pending is not None and collision and not resolved_reach:
                resolved_reach = True
                if (found := resolve(pending[1])) is not None:
                    return found
            continue
        used, how = cand.used, cand.how
        if not cand.verified:
            closest = cand.q if closest is None else closest
            continue
        reached += 1
        q, solver = cand.q, cand.solver
        clearance = model.clearance(q, task.fingers)  # all pairs: most first solutions are the answer
        depth = clearance.depth_m
        if depth <= PENETRATION_TOLERANCE_M:
            if found := touching(_Search(True, q, used, how, reached, clearance, cand.solver, cand.check)):
                return found
            continue
        if solver == REACH_SOLVER_NAME and collision and depth <= PUSH_MAX_DEPTH_M:
            # the push first (~2 ms, a small QP a round): out of the object with the tips kept; verified as
            # any answer is
            q_push = push_out(model, task, q)
            if q_push is not None and (check_push := _check(model, q_push, task)).ok:
                clearance_push = model.clearance(q_push, task.fingers)
                if clearance_push.depth_m <= PENETRATION_TOLERANCE_M and (
                    found := touching(
                        _Search(True, q_push, used, how, reached, clearance_push, solver, check_push)
                    )
                ):
                    return found
        if solver == REACH_SOLVER_NAME:
            if collision and not resolved_reach and depth <= SHALLOW_DEPTH_M:
                resolved_reach = True
                if (found := resolve(cand)) is not None:
                    return found
            elif pending is None or depth < pending[0]:
                pending = (depth, cand)
        elif collision and resolves_left > 0:
            resolves_left -= 1
            again = any(np.max(np.abs(q - s)) <= SAME_CONFIGURATION_TOLERANCE for s in seen)
            seen.append(q)
            q_col = _collision_solve(model, task, cand.start if again else q, q)
            if _check(model, q_col, task).ok:
                depth_col = model.clearance(q_col, task.fingers, 0.0).depth_m
                if depth_col <= PENETRATION_TOLERANCE_M and (
                    found := touching(_Search(True, q_col, used, how, reached))
                ):
                    return found
                if depth_col < depth:
                    q, depth, solver = q_col, depth_col, ""
        if best is None or depth < best[0]:
            best = (depth, q, solver)
    if untouched is not None:  # clean, but a tip misses: solve_ik's touch check names the finger
        return untouched
    if best is not None:
        return _Search(False, best[1], used, how, reached, None, best[2])
    return _Search(False, x0 if closest is None else closest, used, how, 0)


def _candidates(model: DrakeHandModel, task: _Task, x0: Array) -> Iterator[_Candidate]:
    """Each configuration the kinematic search finds that reaches the contacts, restart after restart.

    When a strategy's restarts run out it yields its closest attempt, with ``verified`` False. A
    separable hand with the object fixed decomposes exactly into one small problem per finger. With the
    object free the joint problem (which moves the object) converges far more often than fingers solved
    against a guessed object pose, so there the per-finger solve is only the fall-back.
    """
    if model.separable and task.object_fixed:
        for verified, q, start, used in _per_finger_candidates(model, task, x0):
            yield _Candidate(verified, q, start, used, "one finger at a time")
        return
    for verified, q, start, used in _joint_candidates(model, task, x0):
        yield _Candidate(verified, q, start, used, "joint problem")
    if model.separable:
        for verified, q, start, used in _per_finger_candidates(model, task, x0):
            yield _Candidate(
                verified, q, start, task.restarts + used, "joint problem, then one finger at a time"
            )


def _joint_candidates(
    model: DrakeHandModel, task: _Task, x0: Array
) -> Iterator[tuple[bool, Array, Array, int]]:
    """All fingers (and the free palm / object) in one program, with seeded random restarts."""
    prg = model.program(task.fingers, with_pads=False)
    q = x0
    for k in range(task.restarts + 1):
        x = x0 if k == 0 else _restart_start(model, task, x0, task.rng, k)
        _, q = _solve_program(model, prg, task, task.lower, task.upper, x)
        check = _check(model, q, task)
        if not check.ok and model.pad_axes and check.pad_angle > PAD_ANGLE_TOLERANCE_RAD:
            # flat pads: positions alone nearly fix their direction; finish with the pad constraints
            _, q = _solve_program(model, model.program(task.fingers), task, task.lower, task.upper, q)
            check = _check(model, q, task)
        if check.ok:  # verified by FK, whatever the solver's exit status
            yield True, q, x, k
    yield False, q, x, task.restarts


def _restart_start(model: DrakeHandModel, task: _Task, x0: Array, rng: np.random.Generator, k: int) -> Array:
    """The start of restart k > 0: perturbed joints, and a new object yaw or a re-placed, jittered palm."""
    x = _perturb(model, x0, rng, model.hand_q, wide=k > WIDE_RESTART_FRACTION * task.restarts)
    if not task.object_fixed:  # a new yaw for the object guess
        X = task.X_WO0.copy()
        X[:3, :3] = rotation_z(rng.uniform(-math.pi, math.pi)) @ task.R0
        x = _place(model, x, X, task)
    elif model.hand.floating:  # the palm placed for the perturbed fingers, then jittered
        x = _place(model, x, task.X_WO0, task)
        w, *v = x[model.base_q[:4]]
        R = (
            _random_rotation_small(rng, RESTART_PALM_ANGLE_RAD)
            @ Rotation.from_quat([*v, w]).as_matrix()  # scipy's order is (x, y, z, w)
        )
        x[model.base_q[:4]] = _wxyz(R)
        x[model.base_q[4:]] += rng.uniform(-RESTART_PALM_SHIFT_M, RESTART_PALM_SHIFT_M, 3)
    return x


def _reach_candidates(model: DrakeHandModel, task: _Task, x0: Array) -> Iterator[_Candidate]:
    """The Jacobian stage's configurations that reach the contacts, verified by Drake FK (see ``_jacobian``).

    Its starts are the first attempt's and up to ``REACH_STARTS − 1`` restarts drawn like the program's,
    from their own random stream (``task.rng`` is left to the program's restarts, which therefore start
    exactly as they would without this stage). A separable hand with the object fixed is solved one
    finger at a time (:func:`_reach_per_finger`).

    A fixed-base hand that also chooses where the object is starts the stage at its nominal posture with
    the object fitted to the nominal tips (:func:`_nominal_start`), whatever the caller's ``q_seed``: the
    stage has no posture cost, and from the search's sampled configurations its answers sat wherever the
    samples were (Panda, 30 plans of `benchmarks/bench_passrate.py`: 6 of its 19 answers left the arm
    unable to lift the object 5.5 cm, objects held up to 1.01 m high; from the nominal start none of its
    21, nor of SNOPT's 11 and 9). The program's restarts still start from ``q_seed``.
    """
    nominal = np.array_equal(x0[model.hand_q], model.q_nominal[model.hand_q])  # solve_ik fitted it there
    if not (model.hand.floating or nominal or _object_position_pinned(model, task)):
        task, x0 = _nominal_start(model, task)
    if model.separable and task.object_fixed:
        yield from _reach_per_finger(model, task, x0)
        return
    rng: np.random.Generator | None = None  # made for the first restart (~20 us; most solves need none)
    for k in range(min(REACH_STARTS, task.restarts + 1)):
        if k > 0 and rng is None:
            rng = np.random.default_rng((REACH_RNG_STREAM, task.seed))
        x = x0 if rng is None else _restart_start(model, task, x0, rng, k)
        converged, q = reach(model, task, x)
        if converged and (check := _check(model, q, task)).ok:
            yield _Candidate(True, q, x, k, "Jacobian stage", REACH_SOLVER_NAME, check)


def _reach_per_finger(model: DrakeHandModel, task: _Task, x0: Array) -> Iterator[_Candidate]:
    """The Jacobian stage on a separable hand with the object fixed: each finger its own chain, solved alone.

    A finger starts at x0, then at up to ``REACH_STARTS_PER_FINGER − 1`` random starts of its own joints
    (uniform in their limits; ~0.05 ms each with its check): a finger whose contact lies at the edge of
    its workspace (nearly straight) is reached from one start in five or so, and one finger's failure no
    longer spoils the others'. When every finger is reached, the configuration is yielded (verified as
    any is); up to ``REACH_ROUNDS − 1`` further rounds re-solve every finger from a new random start (a
    posture with a link in another or in the object is replaced). A finger no start reaches ends the
    stage: the program's per-finger solves follow. ``restarts`` 0: one start per finger, one round.
    """
    rng = np.random.default_rng((REACH_RNG_STREAM, task.seed))
    tries = REACH_STARTS_PER_FINGER if task.restarts > 0 else 1
    q = x0.copy()
    subtasks = {
        f: replace(task, fingers=(f,), tips=task.tips[i : i + 1], normals=task.normals[i : i + 1])
        for i, f in enumerate(task.fingers)
    }
    for rnd in range(REACH_ROUNDS if task.restarts > 0 else 1):
        for f in task.fingers:
            idx = model.finger_q[f]
            for j in range(tries if rnd == 0 else 1):
                x = q if rnd == 0 and j == 0 else _perturb(model, q, rng, idx, wide=True)
                converged, qf = reach(model, subtasks[f], x)
                if converged and _check(model, qf, task, (f,)).ok:
                    q[idx] = qf[idx]
                    break
            else:
                if rnd == 0:
                    return  # out of the stage's reach from these starts
        if (check := _check(model, q, task)).ok:
            yield _Candidate(
                True, q.copy(), x0, rnd, "Jacobian stage, one finger at a time", REACH_SOLVER_NAME, check
            )


def _nominal_start(model: DrakeHandModel, task: _Task) -> tuple[_Task, Array]:
    """(task, x0) for the stage from the nominal posture, the object placed to fit its tips.

    The object's yaw and position fit the nominal tips (its height kept above the floor), and the task's
    first object guess is that pose (the stage's restarts turn it), so nothing of the stage depends on
    the caller's ``q_seed``.
    """
    x = model.q_nominal.copy()
    X_WO = _fit_object_pose(model, task.fingers, task.tips, task.R0, x)
    X_WO[2, 3] = max(X_WO[2, 3], task.lower[model.object_q[6]])
    return replace(task, X_WO0=X_WO), _place(model, x, X_WO, task)


def _object_position_pinned(model: DrakeHandModel, task: _Task) -> bool:
    """The object's position is given: its three position bounds are equal."""
    i = model.object_q[4:]
    return bool(np.all(task.lower[i] == task.upper[i]))


def _per_finger_candidates(
    model: DrakeHandModel, task: _Task, x0: Array
) -> Iterator[tuple[bool, Array, Array, int]]:
    """Each finger alone with the object fixed, in rounds.

    A further round (object free: another object yaw; object fixed: perturbed starts of every finger) is
    only asked for after a configuration that penetrated, or, object free, one a finger could not reach.
    """
    rng = task.rng
    used = 0
    x = x0
    for k in range(task.restarts + 1):
        X_WO = task.X_WO0.copy()
        if k > 0 and not task.object_fixed:  # another yaw, the targets' centroid kept in place
            X_WO[:3, :3] = rotation_z(rng.uniform(-math.pi, math.pi)) @ task.R0
            c = task.tips.mean(axis=0)
            X_WO[:3, 3] = task.X_WO0[:3, :3] @ c + task.X_WO0[:3, 3] - X_WO[:3, :3] @ c
        x = _place(model, x0, X_WO, task)
        start = x.copy()  # each finger's start of the solve that reached its contact
        all_ok = True
        for f in task.fingers:
            idx = model.finger_q[f]
            lo_f, hi_f = x.copy(), x.copy()  # everything pinned at the current x but this finger
            lo_f[idx], hi_f[idx] = task.lower[idx], task.upper[idx]
            prg = model.program((f,))
            for j in range(task.restarts + 1):
                wide = j > WIDE_RESTART_FRACTION * task.restarts
                first = j == 0 and not (k > 0 and task.object_fixed)
                xf = x if first else _perturb(model, x, rng, idx, wide=wide)
                _, qf = _solve_program(model, prg, task, lo_f, hi_f, xf)
                used = max(used, j, k)
                if _check(model, qf, task, (f,)).ok:
                    x = qf
                    start[idx] = xf[idx]
                    break
            else:
                all_ok = False
                break
        if all_ok:
            yield True, x, start, used
        elif k == 0 and task.object_fixed:
            break  # with the object fixed, each finger already had its restarts: one is out of reach
    yield False, x, x0, used


def _yaw_fit(c_W0: Array, t_W: Array) -> tuple[float, Array]:
    """Yaw ψ and translation p minimizing Σ |R_z(ψ) c_i + p − t_i|² for (n, 3) point sets."""
    c_bar, t_bar = c_W0.mean(axis=0), t_W.mean(axis=0)
    cc, tt = c_W0 - c_bar, t_W - t_bar  # (n, 3)
    s = float(np.sum(cc[:, 0] * tt[:, 1] - cc[:, 1] * tt[:, 0]))
    c = float(np.sum(cc[:, 0] * tt[:, 0] + cc[:, 1] * tt[:, 1]))
    psi = math.atan2(s, c) if abs(s) + abs(c) > 0 else 0.0
    return psi, t_bar - rotation_z(psi) @ c_bar


def _random_rotation_small(rng: np.random.Generator, angle: float) -> Array:
    """A rotation by a uniform angle in [−angle, angle] [rad] about a random axis."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    th = rng.uniform(-angle, angle)
    return Rotation.from_rotvec(th * axis).as_matrix()
