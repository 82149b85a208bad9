"""The attitude search's objective: V(ĝ) [N²], the least friction cost at a gravity direction, and ∂V/∂ĝ.

Each evaluation is one contact-force solve of a prepared :class:`~handplan.core.friction.cones.ConeProblem`
(a compiled kernel call, warm-started from the last optimal dual λ); its gradient is free, the dual itself:
∂V/∂ĝ = −2 (m g)² λ_force (docs/theory.md §8). With ``solver="clarabel"`` every evaluation is a Clarabel
solve and the gradient a central difference.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handplan.core.friction._compiled import kernels
from handplan.core.friction.cones import ConeProblem
from handplan.core.friction.solve import PARAMS, solve_problem

__all__ = ["GRADIENT_STEP", "Evaluator"]

GRADIENT_STEP = 1e-6  # central-difference step on ĝ when the solver gives no dual (Clarabel) [-]

Array = NDArray[np.float64]


class Evaluator:
    """Cost V(ĝ) [N²] (inf where infeasible) and its gradient in O, warm-started from the last dual λ."""

    def __init__(self, prob: ConeProblem, solver: str) -> None:
        self.prob, self.solver = prob, solver
        self.W2 = prob.grasp.weight**2
        self.lam: Array | None = None  # the last optimal dual
        self.evaluations = 0
        self.K = None if solver == "clarabel" else kernels()  # the compiled kernels (None: Clarabel only)
        self._lam_t = np.empty(prob.wdim)
        # the kernels' arguments before and after the direction(s): the prepared grasp, then μ, caps, shifts
        self._grasp_args = (prob.A3, prob.AAt_inv, prob.y_arr, prob.grasp.rank_deficient)
        self._cone_args = (prob.mu, prob.caps_arr, prob.caps is not None, prob.lo_arr)

    def cost(self, g: Array) -> tuple[float, Array | None]:
        """(V(g) [N²], λ or None); keeps λ as the next warm start when g is feasible."""
        self.evaluations += 1
        if self.K is None:
            sol = solve_problem(self.prob, g, self.solver)
            return sol.cost, None
        K = self.K
        warm = self.lam is not None
        lam = self._lam_t
        lam0 = self.lam if warm else lam
        st, c, _ = K.solve_at(*self._grasp_args, g, *self._cone_args, lam0, warm, PARAMS, lam)
        if st == K.FAILED:  # rare (degenerate duals at the edge of the feasible attitudes): Clarabel decides
            return solve_problem(self.prob, g, "clarabel").cost, None
        if st != K.OPTIMAL:
            return math.inf, None
        self.lam = lam.copy()
        return c * self.W2, self.lam

    def batch(self, G: Array, parent: NDArray[np.int64]) -> tuple[Array, Array]:
        """Costs (B,) [N²] and duals (B, m) at directions G (B, d); each warm-starts from its parent."""
        B = G.shape[0]
        self.evaluations += B
        lam = np.zeros((B, self.prob.wdim))
        if self.K is None:
            return np.array([solve_problem(self.prob, g, self.solver).cost for g in G]), lam
        K = self.K
        cost = np.empty(B)
        status = np.empty(B, dtype=np.int64)
        iters = np.empty(B, dtype=np.int64)
        K.solve_batch(*self._grasp_args, G, *self._cone_args, parent, PARAMS, cost, lam, status, iters)
        cost *= self.W2
        for i in np.flatnonzero(status == K.FAILED):  # rare: Clarabel decides (no dual: λ stays 0)
            cost[i] = solve_problem(self.prob, G[i], "clarabel").cost
        return cost, lam

    def gradient(self, g: Array, lam: Array | None) -> Array:
        """∂V/∂ĝ = −2 (m g)² λ_force: the dual multiplier is the sensitivity of ½‖x‖² to the rhs −[ĝ; 0]."""
        d = self.prob.grasp.dim
        if lam is not None:
            return -2.0 * self.W2 * lam[:d]
        h = GRADIENT_STEP
        out = np.zeros(d)
        for k in range(d):
            e = np.zeros(d)
            e[k] = h
            out[k] = (self.cost(g + e)[0] - self.cost(g - e)[0]) / (2.0 * h)
        return out
