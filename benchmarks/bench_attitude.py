"""The closed-form attitude against what a user without the theorem would run, on the same grasps.

    .venv/bin/python benchmarks/bench_attitude.py           # full
    .venv/bin/python benchmarks/bench_attitude.py --smoke   # quick: checks it runs and answers agree

Baseline: minimize V(ĝ) = ‖G⁺ w(ĝ)‖² over the sphere with scipy.optimize.minimize (BFGS on the unit
vector, from several starts, the best kept) — the pseudo-inverse model of the paper, no theorem. The
answers must agree to 1e-9 rad (up to the ±ĝ symmetry of V). Then the batched theorem on 1,000,000
random three-contact grasps, prehensility check included, one core.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from handplan.core.attitude import optimal_attitude  # noqa: E402
from handplan.core.statics import Grasp, grasp_matrix, optimal_attitude_batch  # noqa: E402

AGREE_RAD = 1e-9
STARTS = 4  # multi-start: V has two antipodal minima and the user does not know where they are
TARGET_CALL = 100.0
TARGET_BATCH = 10_000.0
TARGET_RATE = 10_000_000.0  # grasps/s


def scipy_attitude(contacts: np.ndarray, mass: float, rng: np.random.Generator) -> np.ndarray:
    """What a user would write: least ‖G⁺ w‖² over unit vectors, BFGS from several random starts.

    V(ĝ) = ĝᵀ A ĝ with A = (m g)² (G⁺ᵀ G⁺)[:3, :3]; the user supplies its exact gradient on u (ĝ = u/‖u‖),
    (2/‖u‖)(I − ĝĝᵀ) A ĝ, so that BFGS can converge to 1e-9 rad at all.
    """
    G_pinv = np.linalg.pinv(grasp_matrix(contacts))
    A = (mass * 9.81) ** 2 * (G_pinv.T @ G_pinv)[:3, :3]

    def cost(u: np.ndarray) -> tuple[float, np.ndarray]:
        r = np.linalg.norm(u)
        g = u / r
        Ag = A @ g
        return float(g @ Ag), 2.0 / r * (Ag - (g @ Ag) * g)

    best = None
    for _ in range(STARTS):
        r = minimize(cost, rng.normal(size=3), jac=True, method="BFGS", options={"gtol": 1e-14})
        if best is None or r.fun < best.fun:
            best = r
    # The cost is flat to rounding within ~1e-8 rad of the minimum, so a careful user polishes the best
    # start with Newton steps in the tangent plane (exact gradient and Hessian) to reach 1e-9 rad.
    g = best.x / np.linalg.norm(best.x)
    for _ in range(3):
        a = np.array([1.0, 0.0, 0.0]) if abs(g[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        t1 = np.cross(g, a)
        t1 /= np.linalg.norm(t1)
        T = np.stack([t1, np.cross(g, t1)], axis=1)  # (3, 2) tangent basis at g
        V = float(g @ A @ g)
        step = np.linalg.solve(T.T @ (A - V * np.eye(3)) @ T, -(T.T @ (A @ g)))
        g = g + T @ step
        g /= np.linalg.norm(g)
    return g


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle [rad] between directions up to sign (V(ĝ) = V(−ĝ)); accurate for tiny angles."""
    return float(np.arctan2(np.linalg.norm(np.cross(a, b)), abs(a @ b)))


def _random_grasps(count: int, rng: np.random.Generator) -> np.ndarray:
    p = rng.normal(scale=0.03, size=(count, 3, 3))
    p[:, :, 2] += 0.02  # contacts mostly above the COM
    return p


def run(smoke: bool = False) -> list[dict]:
    rng = np.random.default_rng(7)
    n_grasps = 10 if smoke else 100
    grasps = _random_grasps(n_grasps, rng)
    mass = 0.2

    # One API call per grasp.
    t0 = time.perf_counter()
    ours = [optimal_attitude(Grasp(p, mass=mass)).gravity_dir_O for p in grasps]
    ours_s = (time.perf_counter() - t0) / n_grasps
    t0 = time.perf_counter()
    base = [scipy_attitude(p, mass, rng) for p in grasps]
    base_s = (time.perf_counter() - t0) / n_grasps
    worst = max(_angle(a, b) for a, b in zip(ours, base, strict=True))
    if worst > AGREE_RAD:
        raise AssertionError(f"closed form and scipy disagree by {worst:.3g} rad (> {AGREE_RAD:g})")

    # The batched form, per grasp, on the same grasps (repeated to time it above the clock's noise).
    reps = np.repeat(grasps, 1000, axis=0)
    optimal_attitude_batch(reps[:10])
    t0 = time.perf_counter()
    batch = optimal_attitude_batch(reps, mass=mass)
    batch_s = (time.perf_counter() - t0) / len(reps)
    if max(_angle(a, b) for a, b in zip(batch.gravity_dir_O[::1000], base, strict=True)) > AGREE_RAD:
        raise AssertionError("batched closed form and scipy disagree")

    # Throughput on 1,000,000 random grasps (the smoke run uses 100,000).
    big = _random_grasps(100_000 if smoke else 1_000_000, np.random.default_rng(1))
    optimal_attitude_batch(big)  # first touch of the output pages is not the algorithm's cost
    times = []
    for _ in range(3 if smoke else 7):
        t0 = time.perf_counter()
        out = optimal_attitude_batch(big)
        times.append(time.perf_counter() - t0)
    rate = len(big) / float(np.median(times))
    # the same answers as the single-grasp path on a sample
    for i in range(0, len(big), len(big) // 50):
        if out.prehensile[i]:
            single = optimal_attitude(Grasp(big[i])).gravity_dir_O
            if _angle(single, out.gravity_dir_O[i]) > AGREE_RAD:
                raise AssertionError(f"batched and single disagree on grasp {i}")

    return [
        {
            "benchmark": "attitude, one call per grasp [µs]",
            "ours": ours_s * 1e6,
            "baseline": base_s * 1e6,
            "ratio": base_s / ours_s,
            "target": f"≥ {TARGET_CALL:g}×; agree ≤ {AGREE_RAD:g} rad (worst {worst:.1e})",
        },
        {
            "benchmark": "attitude, batched, per grasp [µs]",
            "ours": batch_s * 1e6,
            "baseline": base_s * 1e6,
            "ratio": base_s / batch_s,
            "target": f"≥ {TARGET_BATCH:,.0f}×",
        },
        {
            "benchmark": f"batched attitude, {len(big):,} 3-contact grasps [grasps/s]",
            "ours": rate,
            "baseline": None,
            "ratio": None,
            "target": f"≥ {TARGET_RATE:,.0f}/s on one core",
        },
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--smoke", action="store_true")
    args = ap.parse_args(argv)
    for row in run(args.smoke):
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
