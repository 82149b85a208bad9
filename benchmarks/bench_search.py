"""search(): verified grasps per second of wall time, per hand, on a primitive and a mesh; a random baseline.

    .venv/bin/python benchmarks/bench_search.py [--smoke] [--hands ability_left dex3_left ...]

Verified means plan() ok (IK with the collision check, torques within limits, forces pushing inside the
cones) and the configuration checked free of penetration. Warm: the compiled kernels loaded (friction's
and IK's ``warm_up``), each hand's Drake model, Pinocchio model and sampled workspace built by a first
search (of another seed), then one search for K grasps per seed (0, 1, 2; the smoke run seed 0 alone) is
timed and the rate is the grasps found over the summed wall time, force-closure candidates first (the
default) and, for three or more fingers, in the ε estimate's order alone (``closure_first=False``). The
baseline draws random contact sets on the surface (one point per finger, uniform by area) and runs each
through the full plan() with the same options, counting the verified ones per second. One core.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from handplan.robot.hands import load_hand  # noqa: E402
from handplan.robot.objects import object_from_dict  # noqa: E402
from handplan.run.jobs import PlanOptions  # noqa: E402
from handplan.run.planner import plan  # noqa: E402
from handplan.run.search import DEFAULT_IK_RESTARTS, default_fingers, search  # noqa: E402

TARGET_RATE = 50.0  # verified grasps/s on one core (BODex: 49.8/s on an RTX 3090)
SEEDS = (0, 1, 2)  # one timed search per seed (a single ~0.4 s search varied by ±15 % from run to run)
# each hand's example object (examples/jobs) and friction, and a mesh of similar size
CASES = {
    "allegro_right": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}, 0.8, (0.03, 0.08)),
    "panda": ({"shape": "box", "size": [0.04, 0.04, 0.10], "mass": 0.3}, 0.8, (0.02, 0.10)),
    "trifinger": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.05}, 1.0, (0.03, 0.06)),
    "ur5_allegro": ({"shape": "box", "size": [0.05, 0.10, 0.06], "mass": 0.15}, 0.8, (0.03, 0.08)),
    "allegro_left": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2}, 0.8, (0.03, 0.08)),
    "dex3_left": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.1}, 0.8, (0.03, 0.08)),
    "dex3_right": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.1}, 0.8, (0.03, 0.08)),
    "ability_left": ({"shape": "box", "size": [0.03, 0.03, 0.03], "mass": 0.05}, 0.8, (0.015, 0.04)),
    "g1_dex3_right": ({"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.1}, 0.8, (0.03, 0.08)),
}


def _verified(result) -> bool:
    return result.ok and result.ik.collision_checked


def _search_rate(
    hand: str, obj: dict, mu: float, top: int, closure_first: bool = True, seeds: tuple[int, ...] = SEEDS
) -> tuple[float, int]:
    """Verified grasps per second over one search per seed (grasps found / their summed wall time), found."""
    search(hand, obj, mu=mu, top=2, seed=99)  # warm: models and workspace (the kernels: run())
    found, dt = 0, 0.0
    for seed in seeds:
        t0 = time.perf_counter()
        r = search(hand, obj, mu=mu, top=top, seed=seed, closure_first=closure_first)
        dt += time.perf_counter() - t0
        if not all(_verified(g.result) for g in r.grasps):
            raise AssertionError(f"search returned an unverified grasp for {hand}")
        found += len(r.grasps)
    return found / dt, found


def _baseline_rate(
    hand: str, obj: dict, mu: float, count: int, rng: np.random.Generator
) -> tuple[float, int]:
    h = load_hand(hand)
    shape = object_from_dict(obj)
    fingers = default_fingers(h)
    mesh = shape.as_trimesh()
    options = PlanOptions(ik_restarts=DEFAULT_IK_RESTARTS)
    points = [trimesh.sample.sample_surface(mesh, count * len(fingers), seed=int(rng.integers(1 << 31)))[0]]
    p = np.asarray(shape.project(points[0])).reshape(count, len(fingers), 3)
    plan(h, shape, dict(zip(fingers, p[0].tolist(), strict=True)), mu, options=options)  # warm
    ok = 0
    t0 = time.perf_counter()
    for k in range(count):
        try:
            result = plan(h, shape, dict(zip(fingers, p[k].tolist(), strict=True)), mu, options=options)
        except ValueError:  # e.g. collinear contacts or a normal towards the COM: not a grasp
            continue
        ok += _verified(result)
    return ok / (time.perf_counter() - t0), ok


def run(smoke: bool = False, hands: list[str] | None = None) -> list[dict]:
    """Rows for benchmarks/run.py, for ``hands`` (default: every hand of CASES, in its order)."""
    from handplan.core.friction import warm_up as warm_friction
    from handplan.robot.ik import warm_up as warm_ik

    warm_friction()  # every compiled kernel loaded from numba's cache (a warm search's first call of a
    warm_ik()  # kernel its warm-up did not reach took ~40 ms of the timed search's 400)
    top = 3 if smoke else 20
    count = 10 if smoke else 60
    rng = np.random.default_rng(7)
    rows = []
    unknown = sorted(set(hands or ()) - set(CASES))
    if unknown:
        raise SystemExit(f"--hands: no case for {', '.join(unknown)}; the hands are {', '.join(CASES)}")
    with tempfile.TemporaryDirectory() as tmp:
        for hand, (box, mu, (radius, height)) in CASES.items():
            if hands and hand not in hands:
                continue
            mesh_file = Path(tmp) / f"{hand}_cylinder.stl"
            trimesh.creation.cylinder(radius=radius, height=height, sections=32).export(mesh_file)
            mesh = {"shape": "mesh", "file": str(mesh_file), "mass": box["mass"]}
            cases = [
                ("box", box, True),
                ("box, ε-estimate order", box, False),
                (f"cylinder mesh (r {radius:g}, h {height:g} m)", mesh, True),
            ]
            for label, obj, closure_first in cases:
                if not closure_first and hand == "panda":
                    continue  # two fingers: the order is the ε estimate's anyway
                seeds = SEEDS[:1] if smoke else SEEDS
                rate, found = _search_rate(hand, obj, mu, top, closure_first, seeds)
                base, base_ok = _baseline_rate(hand, obj, mu, count, rng)
                rows.append(
                    {
                        "benchmark": f"search {hand}, {label} [verified grasps/s] ({found}/{top * len(seeds)} "
                        f"found in {len(seeds)} search(es), seeds {seeds[0]}–{seeds[-1]}; baseline "
                        f"{base_ok}/{count} random contact sets verified)",
                        "ours": rate,
                        "baseline": base,
                        "ratio": rate / base if base > 0 else None,
                        "target": f"≥ {TARGET_RATE:g}/s on one core (baseline: random surface contacts → plan())",
                    }
                )
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--smoke", action="store_true")
    ap.add_argument("--hands", nargs="+", metavar="HAND", help="only these hands (default: all of CASES)")
    args = ap.parse_args(argv)
    for row in run(args.smoke, args.hands):
        print(row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
