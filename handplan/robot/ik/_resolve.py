"""The collision re-solve: a configuration that penetrates, solved again with its close pairs bounded apart."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from handplan._pydrake import pydrake as _drake
from handplan.robot.ik._task import _check, _solve_program, _Task
from handplan.robot.ik.clearance import PENETRATION_TOLERANCE_M

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik.model import DrakeHandModel

Array = NDArray[np.float64]

# Signed-distance lower bound of a bounded pair in the collision re-solve [m]. Slightly apart rather than
# touching: two boxes at exactly zero distance make Drake abort in its box–box gradient (drake#21947).
MIN_DISTANCE_M = 1e-4
# The contact tips' geometry touches the object (distance 0 at the contact): its bound sits below 0 so the
# touch is feasible, within the tolerance; it only bounds how deep the rest of that link may go.
TIP_MIN_DISTANCE_M = -0.5 * PENETRATION_TOLERANCE_M  # [m]
ACTIVE_PAIR_DISTANCE_M = 0.005  # pairs closer than this when a re-solve starts are bounded in it [m]
COLLISION_ROUNDS = 3  # solves of one re-solve, each bounding more pairs where the last one pushed some in


def _collision_solve(model: DrakeHandModel, task: _Task, start: Array, q_bad: Array) -> Array:
    """Solve from ``start`` with a lower bound on the signed distance of each pair that is close or inside.

    The bounded pairs are an active set: those within :data:`ACTIVE_PAIR_DISTANCE_M` in ``q_bad`` (the
    configuration that penetrated) or in ``start`` (the contact tips' pairs with the object only when
    they are inside it beyond :data:`TIP_MIN_DISTANCE_M`), then, for up to :data:`COLLISION_ROUNDS`
    solves, the pairs near any that the last solve pushed inside (a round goes on from where the last
    one stopped while that pushes new pairs in or gets less deep). Each pair is its own
    ``DistanceConstraint`` (exact gradients, no penalty over a sum of pairs), added to the cached
    kinematic program for the solve and removed after it; the posture cost is off meanwhile.
    """
    DistanceConstraint = _drake("multibody.inverse_kinematics").DistanceConstraint

    prg = model.program(task.fingers)
    variables = prg.prog.decision_variables()
    tips = {g for f in task.fingers for g in model.tip_geometry[f]}
    obj = set(model.object_geometry_ids)
    bounded: set[tuple[Any, Any]] = set()
    bindings = []

    def bound(qs: Sequence[Array]) -> None:
        for qq in qs:
            for a, b, d in model._pair_distances(qq, ACTIVE_PAIR_DISTANCE_M):
                tip_pair = (a in tips and b in obj) or (b in tips and a in obj)
                if (a, b) in bounded or (tip_pair and d >= TIP_MIN_DISTANCE_M):
                    continue
                lower = TIP_MIN_DISTANCE_M if tip_pair else MIN_DISTANCE_M
                c = DistanceConstraint(model.plant, (a, b), model.plant_context, lower, math.inf)
                bindings.append(prg.prog.AddConstraint(c, variables))
                bounded.add((a, b))

    q = start
    depth = model.clearance(q, task.fingers, 0.0).depth_m
    # A feasibility problem: the posture cost already chose q_bad (or the start); kept, it pulls the fingers
    # back to the parallel nominal posture that made them collide.
    Q0, b0, c0 = prg.posture.Q().copy(), prg.posture.b().copy(), prg.posture.c()
    prg.posture.UpdateCoefficients(np.zeros_like(Q0), np.zeros_like(b0), 0.0)
    try:
        bound([q_bad] if start is q_bad else [q_bad, start])
        for _ in range(COLLISION_ROUNDS):
            _, q = _solve_program(model, prg, task, task.lower, task.upper, q, model._collision_options)
            last, depth = depth, model.clearance(q, task.fingers, 0.0).depth_m
            if depth <= PENETRATION_TOLERANCE_M and _check(model, q, task).ok:
                break
            inside = {(a, b) for a, b, d in model._pair_distances(q, 0.0) if d < -PENETRATION_TOLERANCE_M}
            if not inside - bounded and depth >= last:
                break  # no new pair inside and no progress: another round would not help
            bound([q])
    finally:
        for binding in bindings:
            prg.prog.RemoveConstraint(binding)
        prg.posture.UpdateCoefficients(Q0, b0, c0)
    return q
