"""plan() end to end: warm grasps/s against a cold plan, and `handplan demo` cold wall time.

    .venv/bin/python benchmarks/bench_plan.py [--smoke]

Warm: the hand's Drake plant and programs and its Pinocchio model are built (first call), then plan()
is timed over the example job with the contacts moved slightly each call (no answer is cached). The
baseline is what a script that rebuilds everything per grasp pays: a fresh process-level cache each time
(model build + solve). Cold: `handplan demo --no-html` in a new process, imports included.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from handplan.robot import ik, torques  # noqa: E402
from handplan.run.planner import plan  # noqa: E402

BOX = {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}
TARGET_RATE = 100.0  # grasps/s, one core
TARGET_COLD_S = 5.0


def _jobs(count: int, rng: np.random.Generator) -> list[dict]:
    """The demo's contacts slid along their faces by up to 5 mm."""
    out = []
    for _ in range(count):
        dy, dz = rng.uniform(-0.005, 0.005, size=(2, 3))
        out.append(
            {
                "thumb": [0.03, dy[0], dz[0]],
                "index": [-0.03, 0.015 + dy[1], dz[1]],
                "middle": [-0.03, -0.015 + dy[2], dz[2]],
            }
        )
    return out


def _rate(jobs: list[dict], mu: float | None) -> tuple[float, int]:
    plan("allegro_right", BOX, jobs[0], mu)  # build the models
    t0 = time.perf_counter()
    ok = sum(plan("allegro_right", BOX, c, mu).ok for c in jobs)
    return len(jobs) / (time.perf_counter() - t0), ok


def _cold_plan_s(jobs: list[dict]) -> float:
    times = []
    for c in jobs:
        ik.clear_model_cache()  # the baseline rebuilds per grasp on purpose
        torques._cached_model.cache_clear()  # noqa: SLF001
        t0 = time.perf_counter()
        plan("allegro_right", BOX, c)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def run(smoke: bool = False) -> list[dict]:
    rng = np.random.default_rng(3)
    jobs = _jobs(10 if smoke else 200, rng)
    rate, ok = _rate(jobs, None)
    rate_mu, ok_mu = _rate(jobs[: max(5, len(jobs) // 4)], 0.8)
    cold = _cold_plan_s(jobs[: 3 if smoke else 10])
    t0 = time.perf_counter()
    p = subprocess.run(
        [
            str(ROOT / ".venv" / "bin" / "handplan"),
            "demo",
            "--no-html",
            "--out",
            str(ROOT / "out" / "bench-demo"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    demo_s = time.perf_counter() - t0
    if p.returncode != 0:
        raise AssertionError(f"handplan demo failed: {p.stderr}")
    return [
        {
            "benchmark": f"plan() warm, allegro, no friction given (μ = 0.5 assumed) [grasps/s] ({ok}/{len(jobs)} ok)",
            "ours": rate,
            "baseline": 1.0 / cold,
            "ratio": rate * cold,
            "target": f"≥ {TARGET_RATE:g}/s on one core (baseline: models rebuilt per grasp)",
        },
        {
            "benchmark": f"plan() warm, allegro, μ = 0.8 [grasps/s] ({ok_mu} ok)",
            "ours": rate_mu,
            "baseline": 1.0 / cold,
            "ratio": rate_mu * cold,
            "target": f"≥ {TARGET_RATE:g}/s on one core",
        },
        {
            "benchmark": "`handplan demo` cold wall time [s]",
            "ours": demo_s,
            "baseline": None,
            "ratio": None,
            "target": f"≤ {TARGET_COLD_S:g} s",
        },
    ]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--smoke", action="store_true")
    for row in run(ap.parse_args(argv).smoke):
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
