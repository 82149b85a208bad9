"""IK success rate and solve time on forward-kinematics-generated (reachable) targets, per hand, against peers.

    .venv/bin/python benchmarks/bench_ik.py            # 100 targets per hand, handplan and both peers
    .venv/bin/python benchmarks/bench_ik.py --smoke    # 5 targets per hand
    .venv/bin/python benchmarks/bench_ik.py --hands allegro_right --targets 300 --peers dls

Each target: a uniformly random in-limit joint configuration (mimic joints follow) whose links are not
inside each other nor through the hand's floor (such a sample is drawn again: its tips are no reachable
target), its tip centres,
a uniformly random object orientation placed at the tips' centroid, random unit normals (a flat pad's:
minus its pad normal), and contacts at tip centre − r·n. Success means verified by forward kinematics
(tips within 0.1 mm, attitude within 1 mrad, flat pads within 1 mrad). Time is wall-clock per target,
restarts included (the models are built before timing).

The peers (benchmarks/ik_peers.py) solve the same targets at the same tolerance, one target after the
other with handplan (back to back, so the shared machine's drift hits all alike): a plain Pinocchio
damped-least-squares loop and pink, each with the nominal start and 20 random restarts. They are given
the object's pose and check no collision; handplan's every answer is measured for penetration (the
object, when the model has one, and the hand itself). A fixed-base hand is run twice by handplan: with
the object's pose free (it finds the yaw and position too) and given (``X_WO_fixed``: the peers'
problem). The project's targets are >= 99 % success and a median <= 5 ms on Allegro.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from handplan.core.statics import rotation_gravity_down  # noqa: E402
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
    """(p_OC, n_O, g_O, X_WO): contacts, normals, gravity in O, and the object pose they were made at."""
    hand = model.hand
    q = model.q_nominal.copy()
    while True:
        q[model.hand_q] = rng.uniform(model.q_lower[model.hand_q], model.q_upper[model.hand_q])
        for i, m, mult, off in model.mimic:
            q[i] = mult * q[m] + off
        if model.clearance(q, ()).clean:
            break  # no links inside each other, none through the floor a fixed base stands on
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
    X_WO = np.eye(4)
    X_WO[:3, :3], X_WO[:3, 3] = R_WO, tips_W.mean(axis=0)
    return c_O - hand.tip_radius * n_O, n_O, R_WO.T @ np.array([0.0, 0.0, -1.0]), X_WO


PEERS = ("dls", "pink")  # benchmarks/ik_peers.py


def _row(name: str, solver: str, times: list[float], ok: list[bool], restarts: list[int], **extra) -> dict:
    t = np.array(times)
    return {
        "hand": name,
        "solver": solver,
        "n": len(times),
        "ok": int(sum(ok)),
        "median_ms": 1e3 * float(np.median(t)),
        "p90_ms": 1e3 * float(np.quantile(t, 0.9)),
        "max_ms": 1e3 * float(t.max()),
        "mean_restarts": float(np.mean(restarts)),
        **extra,
    }


def bench(name: str, n_targets: int, seed: int, peers: tuple[str, ...] = PEERS) -> list[dict]:
    """handplan's solve_ik and each peer on the same targets, back to back: one row each."""
    from ik_peers import Peer, run_peer

    hand = load_hand(name)
    t0 = time.perf_counter()
    model = ik.get_hand_model(hand)
    ik.warm_up()  # the Jacobian stage's kernel, loaded from numba's cache (or compiled) before timing
    build_s = time.perf_counter() - t0
    rng = np.random.default_rng(seed)
    targets = [make_target(model, rng) for _ in range(n_targets)]
    peer_models = {kind: Peer(hand, kind) for kind in peers}
    for peer in peer_models.values():  # their first calls' imports and set-up, before timing
        run_peer(peer, [(targets[0][0], targets[0][1], targets[0][3])], seed)
    peer_results: dict[str, list] = {kind: [] for kind in peers}
    # handplan's runs: a floating hand's object pose is its own (fixed); a fixed-base hand is run with the
    # pose free (handplan finds the yaw and position) and given (X_WO_fixed, the peers' problem)
    modes = ("",) if hand.floating else ("pose free", "pose given")
    runs: dict[str, dict[str, list]] = {
        m: {"t": [], "r": [], "ok": [], "fails": [], "solver": []} for m in modes
    }
    for k, (p, n, g, X_WO) in enumerate(targets):
        for mode in modes:
            res = ik.solve_ik(model, p, n, g, seed=k, X_WO_fixed=X_WO if mode == "pose given" else None)
            run = runs[mode]
            run["t"].append(res.time_s)
            run["r"].append(res.restarts_used)
            run["ok"].append(res.success)
            run["solver"].append(res.solver)
            if not res.success:
                run["fails"].append(res.reason)
        if hand.floating:  # the pose handplan fixes for a floating hand: gravity down, yaw 0, origin
            X_WO = np.eye(4)
            X_WO[:3, :3] = rotation_gravity_down(g)
        for kind, peer in peer_models.items():  # the same target, right after
            peer_results[kind] += run_peer(peer, [(p, n, X_WO)], seed, first=k)
    rows = []
    for mode, run in runs.items():
        lm = run["solver"].count(ik.REACH_SOLVER_NAME)
        rows.append(
            _row(
                name,
                f"handplan solve_ik{', object ' + mode if mode else ''} ({lm} by its Jacobian stage, "
                f"{len(run['solver']) - lm} by {model.solver_name})",
                run["t"],
                run["ok"],
                run["r"],
                build_s=build_s,
                fails=run["fails"],
                checks="tips, attitude, pads, limits, mimic, collision",
            )
        )
    for kind in peers:
        res_p = peer_results[kind]
        checks = "tips, pads, limits (clipped), mimic; object pose given" + (
            "" if hand.floating else " (yaw and position too)"
        )
        rows.append(
            _row(
                name,
                f"peer: {kind}",
                [r.time_s for r in res_p],
                [r.success for r in res_p],
                [r.restarts for r in res_p],
                fails=[],
                checks=checks + "; no collision",
            )
        )
    return rows


def run(smoke: bool = False) -> list[dict]:
    """Rows for benchmarks/run.py: per hand and peer, handplan's median solve time against the peer's."""
    n = 5 if smoke else 100
    rows = []
    for name in hand_names():
        result = bench(name, n, seed=0)
        ours_rows = [r for r in result if r["solver"].startswith("handplan")]
        peers = [r for r in result if not r["solver"].startswith("handplan")]
        target = "≥ 99 % ok" + ("; median ≤ 5 ms" if name == "allegro_right" else "")
        for ours in ours_rows:
            mode = ours["solver"].split(" (")[0].removeprefix("handplan solve_ik")  # "", ", object pose …"
            for peer in peers:
                rows.append(
                    {
                        "benchmark": f"IK {name}{mode} [ms] ({100 * ours['ok'] / ours['n']:.0f} % of "
                        f"{ours['n']} reachable targets ok; {peer['solver']} "
                        f"{100 * peer['ok'] / peer['n']:.0f} % ok, p90 {ours['p90_ms']:.3g} vs "
                        f"{peer['p90_ms']:.3g} ms)",
                        "ours": ours["median_ms"],
                        "baseline": peer["median_ms"],
                        "ratio": peer["median_ms"] / ours["median_ms"],
                        "target": target
                        + f" (baseline: Pinocchio {peer['solver'][6:]}, same targets, object "
                        "pose given, no collision check)",
                    }
                )
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--smoke", action="store_true", help="5 targets per hand")
    ap.add_argument("--targets", type=int, default=100, help="targets per hand (default 100)")
    ap.add_argument("--hands", nargs="*", default=None, help="hands (default: all registered)")
    ap.add_argument("--peers", nargs="*", default=list(PEERS), help=f"peers (default: {' '.join(PEERS)})")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    n = 5 if args.smoke else args.targets
    rows = [r for h in (args.hands or hand_names()) for r in bench(h, n, args.seed, tuple(args.peers))]
    print(f"IK on FK-generated reachable targets ({n} per hand; wall time per target, restarts included)\n")
    print("| hand | solver | success | median [ms] | p90 [ms] | max [ms] | mean restarts | checks |")
    print("|---|---|---:|---:|---:|---:|---:|---|")
    for r in rows:
        print(
            f"| {r['hand']} | {r['solver']} | {100 * r['ok'] / r['n']:.1f} % | {r['median_ms']:.2f} | "
            f"{r['p90_ms']:.2f} | {r['max_ms']:.1f} | {r['mean_restarts']:.2f} | {r['checks']} |"
        )
    for r in rows:
        for reason in r["fails"][:3]:
            print(f"\nfailure ({r['hand']}): {reason}")
    if args.smoke:
        return 0  # too few targets for the success-rate target; the smoke run only shows it works
    ours = [r for r in rows if r["solver"].startswith("handplan")]
    bad = [r["hand"] for r in ours if r["ok"] / r["n"] < SUCCESS_TARGET]
    slow = [
        r["hand"] for r in ours if r["hand"] == "allegro_right" and r["median_ms"] > 1e3 * MEDIAN_TARGET_S
    ]
    if bad or slow:
        print(f"\nbelow target: success {bad}, median time {slow}")
    return 0


def model_solver() -> str:
    from pydrake.solvers import SnoptSolver

    return "SNOPT" if SnoptSolver().available() else "IPOPT"


if __name__ == "__main__":
    raise SystemExit(main())
