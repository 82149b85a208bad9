"""Median time per friction solve (3D, 3 and 4 contacts): handplan's dual Newton vs cvxpy + Clarabel.

    .venv/bin/python benchmarks/bench_friction.py [--smoke]

The baseline is given every advantage: one parametrized (DPP) cvxpy problem per contact count, compiled once,
so each solve only updates parameters and calls Clarabel. Ours is the public ``solve_contact_forces`` call,
validation and setup included. Drake MathematicalProgram + Clarabel (our reference path) is timed too.
Answers are compared (max force difference relative to the weight).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from handplan.friction import solve_contact_forces
from handplan.statics import Grasp, grasp_matrix

MU = 0.5
TARGET_US = 100.0
TARGET_RATIO = 10.0


def _problems(n: int, count: int, seed: int) -> list[tuple[Grasp, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        dirs = rng.normal(size=(n, 3))
        dirs /= np.linalg.norm(dirs, axis=1)[:, None]
        grasp = Grasp(0.05 * dirs + rng.uniform(-1, 1, 3) * 0.025, dirs, mass=float(rng.uniform(0.1, 2.0)))
        g = rng.normal(size=3)
        g /= np.linalg.norm(g)
        if solve_contact_forces(grasp, g, MU).feasible:
            out.append((grasp, g))
    return out


class _CvxpyBaseline:
    """min ‖f‖² s.t. equilibrium and cones, with the grasp as cvxpy Parameters (compiled once)."""

    def __init__(self, n: int) -> None:
        import cvxpy as cp

        self.cp = cp
        self.x = cp.Variable(3 * n)
        self.G = cp.Parameter((6, 3 * n))
        self.b = cp.Parameter(6)
        self.N = [cp.Parameter(3) for _ in range(n)]
        self.T = [cp.Parameter((2, 3)) for _ in range(n)]
        cons = [self.G @ self.x == self.b]
        for i in range(n):
            xi = self.x[3 * i : 3 * i + 3]
            fn = -(self.N[i] @ xi)
            cons += [fn >= 0, cp.SOC(MU * fn, self.T[i] @ xi)]
        self.prob = cp.Problem(cp.Minimize(cp.sum_squares(self.x)), cons)

    def solve(self, grasp: Grasp, g: np.ndarray) -> np.ndarray:
        n = grasp.n
        L = float(np.linalg.norm(grasp.contacts, axis=1).max())
        G = grasp_matrix(grasp.contacts)
        G[3:] /= L
        self.G.value = G
        self.b.value = np.r_[-g, np.zeros(3)]
        for i, nv in enumerate(grasp.normals):
            a = np.array([1.0, 0, 0]) if abs(nv[0]) < 0.9 else np.array([0, 1.0, 0])
            t1 = a - (a @ nv) * nv
            t1 /= np.linalg.norm(t1)
            self.N[i].value = nv
            self.T[i].value = np.stack([t1, np.cross(nv, t1)])
        self.prob.solve(solver=self.cp.CLARABEL)
        return self.x.value.reshape(n, 3) * grasp.weight


def _median_us(fn, items) -> tuple[float, list]:
    times, outs = [], []
    for item in items:
        t = time.perf_counter()
        outs.append(fn(*item))
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e6, outs


def run(smoke: bool = False) -> list[dict]:
    count = 20 if smoke else 200
    rows = []
    for n in (3, 4):
        probs = _problems(n, count, seed=n)
        base = _CvxpyBaseline(n)
        base.solve(*probs[0])  # compile once, outside the timing
        for grasp, g in probs[:5]:  # warm up
            solve_contact_forces(grasp, g, MU)
        ours_us, ours = _median_us(lambda gr, g: solve_contact_forces(gr, g, MU), probs)
        cvx_us, cvx = _median_us(base.solve, probs)
        drake_us, drake = _median_us(lambda gr, g: solve_contact_forces(gr, g, MU, solver="clarabel"), probs)
        diff_cvx = max(
            float(np.abs(o.forces - c).max() / gr.weight)
            for o, c, (gr, _) in zip(ours, cvx, probs, strict=True)
        )
        diff_drake = max(
            float(np.abs(o.forces - d.forces).max() / gr.weight)
            for o, d, (gr, _) in zip(ours, drake, probs, strict=True)
        )
        fallbacks = sum("fallback" in o.solver for o in ours)
        rows.append(
            {
                "benchmark": f"friction_solve_3d_{n}_contacts_us",
                "ours": ours_us,
                "baseline": cvx_us,
                "ratio": cvx_us / ours_us,
                "target": f"ours ≤ {TARGET_US:g} µs and ratio ≥ {TARGET_RATIO:g}",
                "drake_clarabel_us": drake_us,
                "max_force_diff_vs_cvxpy_rel": diff_cvx,
                "max_force_diff_vs_drake_clarabel_rel": diff_drake,
                "problems": len(probs),
                "fallbacks_to_clarabel": fallbacks,
            }
        )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="a quick run on a few problems")
    args = ap.parse_args()
    for r in run(args.smoke):
        print(
            f"{r['benchmark']}: ours {r['ours']:.0f} µs, cvxpy+Clarabel {r['baseline']:.0f} µs "
            f"(ratio {r['ratio']:.1f}×), Drake+Clarabel {r['drake_clarabel_us']:.0f} µs; "
            f"max |Δf|/mg vs cvxpy {r['max_force_diff_vs_cvxpy_rel']:.1e}, vs Drake "
            f"{r['max_force_diff_vs_drake_clarabel_rel']:.1e}; {r['problems']} problems, "
            f"{r['fallbacks_to_clarabel']} fallbacks; target: {r['target']}"
        )


if __name__ == "__main__":
    main()
