"""The tangent-plane ascent: the local attitude search with caps or least normal forces (docs/theory.md §8).

With caps or shifted cones V(ĝ) [N²] is no longer homogeneous in the forces, so the farthest-point ascent
(:mod:`~handplan.core.friction._ascent`) does not apply, and V's minima sit on its creases (a contact held
at its least normal force or at its cap), where gradient descent zigzags. This step solves, at the current
direction c, the convex *tangent problem*

    minimize ‖x‖²  subject to  c·u = 1,  no net moment,  x in the (shifted, capped) cones,

with u = −A_f x the total force the contacts supply [units of m g]: only the component of u along c is
fixed, its tangential part is free. Its answer u* says where the contacts would rather hold the weight;
the step turns c towards ĝ' = u*/‖u*‖ (backtracking until V falls). At a fixed point u* = c, so no
tangential change of the gravity direction lowers the cost to first order — kinks included, since the
tangent problem meets the creases exactly. Without caps and shifts this is the farthest-point ascent's
own step. Each iteration is two compiled Newton solves (the tangent problem, warm-started, and V at the
trial direction); tens of iterations replace the hundreds of solves of descent, crease search and simplex.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from handplan.core.friction._evaluator import Evaluator
from handplan.core.friction.solve import PARAMS

__all__ = ["TANGENT_MAX_ITER", "TangentAscent", "tangent_ascent"]

TANGENT_MAX_ITER = 100  # tangent steps per start
TANGENT_STEP_TOL_RAD = 1e-10  # converged when a step turns ĝ by less than this [rad]
TANGENT_COST_RTOL = 1e-14  # ... or lowers V by less than this fraction [-]
TANGENT_MIN_FRACTION = 1e-3  # backtracking gives up below this fraction of the step to ĝ' [-]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class TangentAscent:
    """Where one tangent-plane ascent ended.

    Attributes:
        g: (3,) the last accepted unit gravity direction in O.
        cost: V(g) [N²].
        converged: it stopped at a fixed point (a step below TANGENT_STEP_TOL_RAD or no gain), not at
            TANGENT_MAX_ITER nor at a tangent problem the kernel could not solve.
        iterations: tangent steps taken.
    """

    g: Array
    cost: float
    converged: bool
    iterations: int


TANGENT_PARAMS = np.array([TANGENT_MAX_ITER, TANGENT_STEP_TOL_RAD, TANGENT_COST_RTOL, TANGENT_MIN_FRACTION])


def tangent_ascent(ev: Evaluator, g0: Array, cost0: float) -> TangentAscent:
    """Tangent-plane steps from the unit direction g0 (3,) of cost V(g0) = cost0 [N²] (finite).

    Only for the sphere (three or more contacts not on a line): the kernels' evaluator ``ev`` prepares the
    grasp, its cones, caps and shifts. Every accepted step lowers V. The steps run in one compiled kernel
    (``_kernels.tangent``); where a trial solve fails there (Clarabel then decides that cost), the same
    steps run here, from g0, with the evaluator (:func:`_tangent_ascent_python`).
    """
    K = ev.K
    assert K is not None, "the tangent ascent runs on the kernels, never for solver='clarabel'"
    prob = ev.prob
    g = np.empty(prob.grasp.dim)
    lam_last = np.empty(prob.wdim)
    info = np.zeros(6)
    K.tangent(
        prob.A3, prob.AAt_inv, prob.y_arr, prob.grasp.rank_deficient, prob.mu, prob.caps_arr,
        prob.caps is not None, prob.lo_arr, np.ascontiguousarray(g0, dtype=float), float(cost0), ev.W2,
        TANGENT_PARAMS, PARAMS, g, lam_last, info,
    )  # fmt: skip
    if info[5] != 0.0:
        return _tangent_ascent_python(ev, g0, cost0)
    ev.evaluations += int(info[3])
    if info[4] >= 0.0:  # the evaluator's warm start, as its own trial solves would leave it
        ev.lam = lam_last if info[4] > 0.0 else None
    return TangentAscent(g, float(info[0]), bool(info[1]), int(info[2]))


def _tangent_ascent_python(ev: Evaluator, g0: Array, cost0: float) -> TangentAscent:
    """:func:`tangent_ascent`'s steps in Python, each trial cost from the evaluator (Clarabel where it fails)."""
    K = ev.K
    assert K is not None
    prob = ev.prob
    n, m, d = prob.A3.shape
    mp = 1 + m - d  # one force row (along c) and the moment rows
    A3p = np.empty((n, mp, d))
    A3p[:, 1:, :] = prob.A3[:, d:, :]
    b = np.zeros(mp)
    b[0] = -1.0  # c·(A_f x) = −1: c·u = 1 weight
    lam = np.zeros(mp)
    lam_out = np.empty(mp)
    x = np.empty((n, d))
    has_caps = prob.caps is not None
    g, cost = np.array(g0, dtype=float), float(cost0)
    warm = False
    converged = False
    iterations = 0
    for iterations in range(1, TANGENT_MAX_ITER + 1):  # noqa: B007 - the count is returned
        A3p[:, 0, :] = np.einsum("k,ikj->ij", g, prob.A3[:, :d, :])
        M = np.einsum("iaj,icj->ac", A3p, A3p)
        try:
            Minv = np.linalg.inv(M)
        except np.linalg.LinAlgError:
            break
        st, _, _ = K.newton(
            A3p, Minv, b, prob.mu, prob.caps_arr, has_caps, prob.lo_arr, lam, warm, PARAMS, x, lam_out
        )
        if st == K.FAILED and warm:
            st, _, _ = K.newton(
                A3p, Minv, b, prob.mu, prob.caps_arr, has_caps, prob.lo_arr, lam, False, PARAMS, x, lam_out
            )
        if st != K.OPTIMAL:
            break
        lam[:] = lam_out
        warm = True
        u = -np.einsum("ikj,ij->k", prob.A3[:, :d, :], x)
        step = u / math.sqrt(float(u @ u)) - g
        t = 1.0
        moved = False
        while t >= TANGENT_MIN_FRACTION:
            g_t = g + t * step
            g_t /= math.sqrt(float(g_t @ g_t))
            ev.lam = None
            cost_t, _ = ev.cost(g_t)
            if cost_t < cost:
                moved = True
                break
            t *= 0.5
        if not moved:
            converged = True  # no direction towards ĝ' lowers V: the fixed point, to rounding
            break
        turned = math.acos(min(1.0, float(g_t @ g)))
        gain = cost - cost_t
        g, cost = g_t, cost_t
        if turned < TANGENT_STEP_TOL_RAD or gain <= TANGENT_COST_RTOL * cost:
            converged = True
            break
    return TangentAscent(g, cost, converged, iterations)
