"""IK success rate and solve time on forward-kinematics-generated (reachable) targets, per hand.

    .venv/bin/python benchmarks/bench_ik.py            # 100 targets per hand
    .venv/bin/python benchmarks/bench_ik.py --smoke    # 5 targets per hand
    .venv/bin/python benchmarks/bench_ik.py --hands allegro_right --targets 300

Each target: a uniformly random in-limit joint configuration (mimic joints follow) whose links are not
inside each other (a self-penetrating sample is drawn again: its tips are no reachable target), its tip centres,
a uniformly random object orientation placed at the tips' centroid, random unit normals (a flat pad's:
minus its pad normal), and contacts at tip centre − r·n. Success means verified by forward kinematics
(tips within 0.1 mm, attitude within 1 mrad, flat pads within 1 mrad). Prints a markdown table; the
project's targets are >= 99 % success and a median <= 5 ms on Allegro. Time is wall-clock per
solve_ik call (the model is built before timing).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from handplan.robot import ik  # noqa: E402
from handplan.robot.hands import hand_names, load_hand  # noqa: E402

SUCCESS_TARGET = 0.99
MEDIAN_TARGET_S = 5e-3  # on allegro_right


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    w, x, y, z = (v := rng.normal(size=4)) / np.linalg.norm(v)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def make_target(model: ik.DrakeHandModel, rng: np.random.Generator):
    hand = model.hand
    q = model.q_nominal.copy()
    while True:
        q[model.hand_q] = rng.uniform(model.q_lower[model.hand_q], model.q_upper[model.hand_q])
        for i, m, mult, off in model.mimic:
            q[i] = mult * q[m] + off
        if model.clearance(q, ()).clean:
            break
    tips_W = np.array([model.tip_positions_W(q, f) for f in hand.fingers])  # (n, 3)
    R_WO = random_rotation(rng)
    c_O = (tips_W - tips_W.mean(axis=0)) @ R_WO
    n_O = rng.normal(size=c_O.shape)
    n_O /= np.linalg.norm(n_O, axis=1)[:, None]
    for i, f in enumerate(hand.fingers):  # a flat pad faces its contact: n = −pad normal
        if f in model.pad_axes:
            model.set_q(q)
            R_WT = model.tip_frames[f].CalcPoseInWorld(model.plant_context).rotation().matrix()
            n_O[i] = -R_WO.T @ R_WT @ model.pad_axes[f]
    return c_O - hand.tip_radius * n_O, n_O, R_WO.T @ np.array([0.0, 0.0, -1.0])


def bench(name: str, n_targets: int, seed: int) -> dict:
    hand = load_hand(name)
    t0 = time.perf_counter()
    model = ik.get_hand_model(hand)
    build_s = time.perf_counter() - t0
    rng = np.random.default_rng(seed)
    times, restarts, ok, fails = [], [], 0, []
    for k in range(n_targets):
        p, n, g = make_target(model, rng)
        res = ik.solve_ik(model, p, n, g, seed=k)
        times.append(res.time_s)
        restarts.append(res.restarts_used)
        ok += res.success
        if not res.success:
            fails.append(res.reason)
    t = np.array(times)
    return {
        "hand": name,
        "n": n_targets,
        "ok": ok,
        "median_ms": 1e3 * np.median(t),
        "p90_ms": 1e3 * np.quantile(t, 0.9),
        "max_ms": 1e3 * t.max(),
        "mean_restarts": np.mean(restarts),
        "build_s": build_s,
        "fails": fails,
    }


def _cold_ms(name: str, n_targets: int, seed: int) -> float:
    """Median ms of what a script without a model cache pays: build the plant and programs, then solve."""
    hand = load_hand(name)
    rng = np.random.default_rng(seed + 1)
    probe = ik.get_hand_model(hand)
    targets = [make_target(probe, rng) for _ in range(n_targets)]
    times = []
    for k, (p, n, g) in enumerate(targets):
        t0 = time.perf_counter()
        model = ik.DrakeHandModel(hand)
        ik.solve_ik(model, p, n, g, seed=k)
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def run(smoke: bool = False) -> list[dict]:
    """Rows for benchmarks/run.py: per hand, success rate and median solve time against a cold solve."""
    n = 5 if smoke else 100
    rows = []
    for name in hand_names():
        r = bench(name, n, seed=0)
        cold = _cold_ms(name, 2 if smoke else 5, seed=0)
        target = "≥ 99 % ok" + ("; median ≤ 5 ms" if name == "allegro_right" else "")
        rows.append(
            {
                "benchmark": f"IK {name} [ms] ({100 * r['ok'] / r['n']:.0f} % of {r['n']} reachable targets ok)",
                "ours": r["median_ms"],
                "baseline": cold,
                "ratio": cold / r["median_ms"],
                "target": target + " (baseline: plant and program built per solve)",
            }
        )
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--smoke", action="store_true", help="5 targets per hand")
    ap.add_argument("--targets", type=int, default=100, help="targets per hand (default 100)")
    ap.add_argument("--hands", nargs="*", default=None, help="hands (default: all registered)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    n = 5 if args.smoke else args.targets
    rows = [bench(h, n, args.seed) for h in (args.hands or hand_names())]
    print(f"IK on FK-generated reachable targets ({model_solver()}; {n} per hand)\n")
    print(
        "| hand | targets | success | median [ms] | p90 [ms] | max [ms] | mean restarts | model build [s] |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['hand']} | {r['n']} | {100 * r['ok'] / r['n']:.1f} % | {r['median_ms']:.2f} | "
            f"{r['p90_ms']:.2f} | {r['max_ms']:.1f} | {r['mean_restarts']:.2f} | {r['build_s']:.2f} |"
        )
    for r in rows:
        for reason in r["fails"][:3]:
            print(f"\nfailure ({r['hand']}): {reason}")
    if args.smoke:
        return 0  # too few targets for the success-rate target; the smoke run only shows it works
    bad = [r["hand"] for r in rows if r["ok"] / r["n"] < SUCCESS_TARGET]
    slow = [
        r["hand"] for r in rows if r["hand"] == "allegro_right" and r["median_ms"] > 1e3 * MEDIAN_TARGET_S
    ]
    if bad or slow:
        print(f"\nbelow target: success {bad}, median time {slow}")
    return 0


def model_solver() -> str:
    from pydrake.solvers import SnoptSolver

    return "SNOPT" if SnoptSolver().available() else "IPOPT"


if __name__ == "__main__":
    raise SystemExit(main())
