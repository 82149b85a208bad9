"""Friction: median time per solve (3D, 3 and 4 contacts) and per attitude search, against cvxpy + Clarabel.

    .venv/bin/python benchmarks/bench_friction.py [--smoke]

The baseline is given every advantage: one parametrized (DPP) cvxpy problem per contact count, compiled once,
so each solve only updates parameters and calls Clarabel. Ours is the public ``solve_contact_forces`` call,
validation and setup included. Drake MathematicalProgram + Clarabel (our reference path) is timed too.
Answers are compared (max force difference relative to the weight) and must agree to FORCE_AGREE.

The attitude search (``optimal_attitude_friction``) is timed against what a user would write around the
same compiled cvxpy problem: V(ĝ) over spherical angles, sampled at SEARCH_SAMPLES random directions, then
scipy's Nelder–Mead from the best SEARCH_STARTS feasible ones (infeasible directions cost inf). Ours must
be at least as good: V_ours ≤ V_baseline (1 + 1e-6).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy.optimize import minimize

from handplan.core.friction import optimal_attitude_friction, solve_contact_forces
from handplan.core.statics import Grasp, grasp_matrix

MU = 0.5
TARGET_US = 100.0
TARGET_RATIO = 10.0
FORCE_AGREE = 1e-3  # max |Δf| / (m g) between our forces and an interior-point solver's [-]
SEARCH_MU = 0.8
SEARCH_SAMPLES = 50  # random directions the baseline samples before its local searches
SEARCH_STARTS = 4  # Nelder–Mead starts (the best feasible samples)
SEARCH_COST_RTOL = 1e-6  # our optimum may not cost more than the baseline's by this fraction [-]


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

    def __init__(self, n: int, mu: float = MU) -> None:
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
            cons += [fn >= 0, cp.SOC(mu * fn, self.T[i] @ xi)]
        self.prob = cp.Problem(cp.Minimize(cp.sum_squares(self.x)), cons)

    def cost(self, grasp: Grasp, g: np.ndarray) -> float:
        """V(ĝ) [N²], inf where no push-only forces in the cones hold the object."""
        try:
            f = self.solve(grasp, g / np.linalg.norm(g))
        except self.cp.error.SolverError:
            return float("inf")
        if self.prob.status != self.cp.OPTIMAL or f is None:
            return float("inf")
        return float((f**2).sum())

    def solve(self, grasp: Grasp, g: np.ndarray) -> np.ndarray | None:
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
        if self.x.value is None:
            return None
        return self.x.value.reshape(n, 3) * grasp.weight


def _direction(a: np.ndarray) -> np.ndarray:
    az, el = a
    return np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])


def baseline_search(base: _CvxpyBaseline, grasp: Grasp, rng: np.random.Generator) -> tuple[float, np.ndarray]:
    """Random samples, then Nelder–Mead over (azimuth, elevation) from the best feasible ones."""
    angles = np.stack(
        [rng.uniform(-np.pi, np.pi, SEARCH_SAMPLES), np.arcsin(rng.uniform(-1, 1, SEARCH_SAMPLES))], 1
    )
    costs = np.array([base.cost(grasp, _direction(a)) for a in angles])
    best_v, best_a = float("inf"), angles[0]
    for i in np.argsort(costs)[:SEARCH_STARTS]:
        if not np.isfinite(costs[i]):
            break
        r = minimize(
            lambda a: base.cost(grasp, _direction(a)),
            angles[i],
            method="Nelder-Mead",
            options={"xatol": 1e-9, "fatol": 1e-12 * costs[i], "maxfev": 400},
        )
        if r.fun < best_v:
            best_v, best_a = float(r.fun), r.x
    return best_v, _direction(best_a)


def _search_grasps(count: int, seed: int) -> list[Grasp]:
    """Thumb against two fingers (the demo's grasp, slid by up to 5 mm) and random 4-contact grasps."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        if len(out) % 2 == 0:
            dy, dz = rng.uniform(-0.005, 0.005, size=(2, 3))
            p = np.array(
                [[0.03, dy[0], dz[0]], [-0.03, 0.015 + dy[1], dz[1]], [-0.03, -0.015 + dy[2], dz[2]]]
            )
            out.append(Grasp(p, [[1.0, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0]], mass=0.2))
        else:
            dirs = rng.normal(size=(4, 3))
            dirs /= np.linalg.norm(dirs, axis=1)[:, None]
            grasp = Grasp(
                0.05 * dirs + rng.uniform(-1, 1, 3) * 0.025, dirs, mass=float(rng.uniform(0.1, 2.0))
            )
            if np.isfinite(optimal_attitude_friction(grasp, SEARCH_MU).cost):
                out.append(grasp)
    return out


def search_row(smoke: bool) -> dict:
    grasps = _search_grasps(2 if smoke else 10, seed=11)
    bases = {n: _CvxpyBaseline(n, SEARCH_MU) for n in {g.n for g in grasps}}
    rng = np.random.default_rng(5)
    ours_t, base_t, worst = [], [], -np.inf
    for grasp in grasps:
        optimal_attitude_friction(grasp, SEARCH_MU)  # warm (kernels loaded)
        t = time.perf_counter()
        ours = optimal_attitude_friction(grasp, SEARCH_MU)
        ours_t.append(time.perf_counter() - t)
        t = time.perf_counter()
        v_base, _ = baseline_search(bases[grasp.n], grasp, rng)
        base_t.append(time.perf_counter() - t)
        if ours.cost > v_base * (1 + SEARCH_COST_RTOL):
            raise AssertionError(f"attitude search: ours {ours.cost:.9g} N² > baseline {v_base:.9g} N²")
        worst = max(worst, (ours.cost - v_base) / v_base)
    ours_ms, base_ms = 1e3 * statistics.median(ours_t), 1e3 * statistics.median(base_t)
    return {
        "benchmark": f"friction attitude search, μ = {SEARCH_MU:g} [ms] ({len(grasps)} grasps; ours − baseline "
        f"cost ≤ {worst:+.1e} relative)",
        "ours": ours_ms,
        "baseline": base_ms,
        "ratio": base_ms / ours_ms,
        "target": "V ≤ baseline's (baseline: random samples + Nelder–Mead on cvxpy + Clarabel solves)",
    }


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
        if max(diff_cvx, diff_drake) > FORCE_AGREE:
            raise AssertionError(
                f"{n} contacts: forces differ by {max(diff_cvx, diff_drake):.2e} m g from Clarabel"
            )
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
    rows.append(search_row(smoke))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="a quick run on a few problems")
    args = ap.parse_args()
    rows = run(args.smoke)
    search = rows.pop()
    print(f"{search['benchmark']}: ours {search['ours']:.2f} ms, baseline {search['baseline']:.0f} ms")
    for r in rows:
        print(
            f"{r['benchmark']}: ours {r['ours']:.0f} µs, cvxpy+Clarabel {r['baseline']:.0f} µs "
            f"(ratio {r['ratio']:.1f}×), Drake+Clarabel {r['drake_clarabel_us']:.0f} µs; "
            f"max |Δf|/mg vs cvxpy {r['max_force_diff_vs_cvxpy_rel']:.1e}, vs Drake "
            f"{r['max_force_diff_vs_drake_clarabel_rel']:.1e}; {r['problems']} problems, "
            f"{r['fallbacks_to_clarabel']} fallbacks; target: {r['target']}"
        )


if __name__ == "__main__":
    main()
