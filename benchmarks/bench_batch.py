"""Batch throughput: grasps/s with 1 and 2 local worker processes (warm), and the Dask engine.

    .venv/bin/python benchmarks/bench_batch.py            # mixed, no-friction-given and Dask runs
    .venv/bin/python benchmarks/bench_batch.py --smoke    # 40 mixed jobs, local engine only

Jobs: real plans (``handplan.run.planner.plan_job``) of a 6 cm cube held by the TriFinger and by the Allegro
hand, contact points moved a little per job (so no two jobs are the same), IK seeded per job. The
"mixed" set gives friction (μ = FRICTION_MU) on half the jobs and none (μ = 0.5 assumed) on the others;
the "no friction given" set gives it on none: ~5 ms jobs, where the parent's per-result work (unpickle,
write, fsync) and the round trip to the workers weigh most. Every job runs the attitude search with
friction cones (a plan always has a finite μ).

Timed part: ``run_batch`` from the first submission to the last result, on *warm* workers — the pool
is started and each worker has planned one job of each hand (so its Drake plant and Pinocchio model
are built and cached) before the clock starts. The start-up (process spawn, imports, model build) is
reported on its own row. The target is 2 workers ≥ 1.8× the throughput of 1 worker on a 2-core machine.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from handplan.run.batch import BatchJob, local_pool, run_batch, warm_local_pool  # noqa: E402
from handplan.run.jobs import job_from_dict  # noqa: E402

SPEEDUP_TARGET = 1.8  # 2 workers vs 1 on 2 cores [-]
FULL_JOBS = 960  # ~10 s of work for one worker: long enough that start and tail effects stay small
ROUNDS = 8  # alternating 1-worker / 2-worker rounds the jobs are split into
SMOKE_JOBS = 40
CHEAP_JOBS_FACTOR = 1  # the no-friction-given run has this many times the jobs of the mixed one
CUBE_M = 0.06  # cube edge [m]
CUBE_MASS_KG = 0.1
FRICTION_MU = 1.0
MIXED_FRICTION_EVERY = 2  # half the jobs with friction: the "typical" mix


def make_jobs(n: int, friction_every: int = 0) -> list[BatchJob]:
    """n real jobs, alternating TriFinger and Allegro, each with slightly different contacts.

    Every ``friction_every``-th pair of jobs gives friction (μ = FRICTION_MU); the others give none, so
    the planner assumes μ = 0.5; 0 means no job gives it.
    """
    h = CUBE_M / 2
    entries = []
    for i in range(n):
        dz = 0.001 * (i % 7)  # [m]
        dy = 0.010 + 0.001 * (i % 5)  # [m]
        if i % 2 == 0:
            hand = "trifinger"
            contacts = {"finger0": [-h, 0.0, dz], "finger120": [h, dy, 0.0], "finger240": [h, -dy, 0.0]}
        else:
            hand = "allegro_right"
            contacts = {"thumb": [h, 0.0, dz], "index": [-h, dy, 0.0], "middle": [-h, -dy, 0.0]}
        d = {
            "id": f"{hand}-{i:04d}",
            "hand": hand,
            "object": {"shape": "box", "size": [CUBE_M] * 3, "mass": CUBE_MASS_KG},
            "contacts": contacts,
            "ik": {"seed": i},
        }
        if friction_every and (i // 2) % friction_every == 0:
            d["friction"] = FRICTION_MU
        entries.append(BatchJob(d["id"], f"bench:{i}", job=job_from_dict(d)))
    return entries


def warm_jobs() -> list:
    """Each hand with and without friction: what a worker plans at start, so the timed run finds its
    models built (and the friction solver imported)."""
    return [e.job for e in make_jobs(4, friction_every=MIXED_FRICTION_EVERY)]


def _start(workers: int) -> tuple[cf.ProcessPoolExecutor, float]:
    """A local pool whose workers have built their models, and the seconds that took."""
    t0 = time.perf_counter()
    pool = local_pool(workers, warm_jobs=warm_jobs())
    warm_local_pool(pool, workers)
    return pool, time.perf_counter() - t0


def bench_local(jobs: list[BatchJob], folder: Path, tag: str, rounds: int) -> dict:
    """1 and 2 warm workers on the same jobs, in alternating rounds (1, 2, then 2, 1, ...).

    The machine's speed drifts over tens of seconds (a shared VM); alternating short rounds exposes both
    worker counts to the same drift, and the ratio is the median of the rounds' ratios.
    """
    pools: dict[int, cf.ProcessPoolExecutor] = {}
    startup: dict[int, float] = {}
    rates: dict[int, list[float]] = {1: [], 2: []}
    try:
        for w in (1, 2):
            pools[w], startup[w] = _start(w)
        size = -(-len(jobs) // rounds)
        for r in range(rounds):
            part = jobs[r * size : (r + 1) * size]
            for w in (1, 2) if r % 2 == 0 else (2, 1):
                out = folder / f"{tag}-local{w}-{r}.jsonl"  # a fresh file per run: nothing is resumed
                summary = run_batch(part, out, workers=w, pool=pools[w], progress=False)
                if summary.planned != len(part) or summary.written != len(part):
                    raise AssertionError(
                        f"{w} worker(s) planned {summary.planned} and wrote {summary.written} of {len(part)}"
                    )
                rates[w].append(summary.grasps_per_s)
    finally:
        for pool in pools.values():
            pool.shutdown(wait=True)
    ratios = [b / a for a, b in zip(rates[1], rates[2], strict=True)]
    return {
        "startup_s": startup,
        "gps": {w: statistics.median(v) for w, v in rates.items()},
        "ratio": statistics.median(ratios),
        "ratios": ratios,
    }


def bench_dask(jobs: list[BatchJob], workers: int, folder: Path) -> dict:
    from distributed import Client, LocalCluster

    from handplan.run.batch._worker import warm_worker

    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    with cluster, Client(cluster) as client:
        client.run(warm_worker, warm_jobs())
        startup = time.perf_counter() - t0
        out = folder / f"dask{workers}.jsonl"
        summary = run_batch(jobs, out, engine="dask", client=client, progress=False)
    return {"startup_s": startup, "gps": summary.grasps_per_s, "summary": summary}


def speedup_row(name: str, res: dict, n: int, rounds: int) -> dict:
    spread = f"{min(res['ratios']):.2f}–{max(res['ratios']):.2f}" if rounds > 1 else ""
    return {
        "benchmark": f"batch grasps/s, 2 local workers vs 1, {name} (warm, {n} jobs in {rounds} alternating rounds"
        f"{', ratios ' + spread if spread else ''}, {os.cpu_count()} cores)",
        "ours": res["gps"][2],
        "baseline": res["gps"][1],
        "ratio": res["ratio"],
        "target": SPEEDUP_TARGET,
    }


def run(smoke: bool) -> list[dict]:
    """Rows {benchmark, ours, baseline, ratio, target}: 2 workers vs 1 (warm), start-up, Dask vs local."""
    n = SMOKE_JOBS if smoke else FULL_JOBS
    rounds = 1 if smoke else ROUNDS
    mixed = make_jobs(n, friction_every=MIXED_FRICTION_EVERY)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        res = bench_local(mixed, folder, "mixed", rounds)
        rows.append(speedup_row("half with friction", res, n, rounds))
        rows.append(
            {
                "benchmark": "batch start-up: spawn + imports + hand models [s], 2 workers vs 1",
                "ours": res["startup_s"][2],
                "baseline": res["startup_s"][1],
                "ratio": res["startup_s"][2] / res["startup_s"][1],
                "target": None,
            }
        )
        if not smoke:
            cheap = make_jobs(CHEAP_JOBS_FACTOR * n)
            res_c = bench_local(cheap, folder, "cheap", rounds)
            rows.append(speedup_row("no friction given (~5 ms jobs)", res_c, len(cheap), rounds))
            dask = bench_dask(mixed, 2, folder)
            rows.append(
                {
                    "benchmark": "batch grasps/s, Dask LocalCluster 2 workers vs local pool 2 (warm, mixed)",
                    "ours": dask["gps"],
                    "baseline": res["gps"][2],
                    "ratio": dask["gps"] / res["gps"][2] if res["gps"][2] else float("nan"),
                    "target": None,
                }
            )
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help=f"{SMOKE_JOBS} jobs, local engine only")
    args = ap.parse_args(argv)
    load0 = os.getloadavg()[0]
    rows = run(args.smoke)
    # Other processes on the machine take cores the second worker needs: say how busy it was.
    load1 = os.getloadavg()[0]
    print(f"load average (1 min) before / after: {load0:.2f} / {load1:.2f} on {os.cpu_count()} cores")
    print("| benchmark | ours | baseline | ratio | target |")
    print("|---|---:|---:|---:|---:|")
    for r in rows:
        target = "" if r["target"] is None else f"≥ {r['target']:g}"
        print(f"| {r['benchmark']} | {r['ours']:.3g} | {r['baseline']:.3g} | {r['ratio']:.2f} | {target} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
