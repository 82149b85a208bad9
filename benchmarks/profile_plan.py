"""Where plan()'s time goes: per-stage medians from PlanResult.timing_s, and the hottest functions.

    .venv/bin/python benchmarks/profile_plan.py              # 100 warm plans, friction given or not
    .venv/bin/python benchmarks/profile_plan.py --plans 20 --top 15

The grasps are bench_plan's (the demo's contacts slid by up to 5 mm). Stages: "attitude" (contact checks,
the closed form, the friction search with the job's μ or the assumed 0.5), "ik" (Drake: program set-up,
SNOPT, the collision re-check, forward-kinematics verification), "torques" (Pinocchio) and "rest" (the
result's assembly).
Then cProfile's top functions by own time over the same plans. Not a benchmark: no baseline, no ratio.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bench_plan import BOX, _jobs  # noqa: E402

from handplan.run.planner import plan  # noqa: E402

STAGES = ("attitude", "ik", "torques")


def stage_table(jobs: list[dict], mu: float | None) -> str:
    plan("allegro_right", BOX, jobs[0], mu)  # build the models
    rows = []
    for c in jobs:
        t = plan("allegro_right", BOX, c, mu).timing_s
        rows.append(
            [t.get(s, 0.0) for s in STAGES] + [t["total"] - sum(t.get(s, 0.0) for s in STAGES), t["total"]]
        )
    med = 1e3 * np.median(np.array(rows), axis=0)
    label = "no friction given (μ = 0.5 assumed)" if mu is None else f"μ = {mu:g}"
    cells = " | ".join(f"{m:.2f}" for m in med)
    return f"| {label} | {cells} | {1e3 / med[-1]:.0f} |"


def hot_functions(jobs: list[dict], mu: float | None, top: int) -> str:
    prof = cProfile.Profile()
    prof.enable()
    for c in jobs:
        plan("allegro_right", BOX, c, mu)
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    return out.getvalue()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plans", type=int, default=100, help="plans per case (default 100)")
    ap.add_argument("--top", type=int, default=12, help="functions listed per profile (default 12)")
    args = ap.parse_args(argv)
    if args.plans < 1:
        ap.error(f"--plans must be ≥ 1, got {args.plans}")
    jobs = _jobs(args.plans, np.random.default_rng(3))
    print("median ms per plan() call, allegro_right, warm\n")
    print("| case | " + " | ".join(STAGES) + " | rest | total | grasps/s |")
    print("|---|" + "---:|" * (len(STAGES) + 3))
    for mu in (None, 0.8):
        print(stage_table(jobs, mu))
    for mu in (None, 0.8):
        print(f"\ncProfile, {'μ = 0.5 assumed' if mu is None else f'μ = {mu:g}'}, {len(jobs)} plans:")
        print(hot_functions(jobs, mu, args.top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
