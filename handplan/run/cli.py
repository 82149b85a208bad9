"""The ``handplan`` command.

Exit codes: 0 the plan is ok (a search found a grasp); 3 a valid plan that failed (ik_failed,
torque_exceeded, friction_infeasible; a search that found no grasp); 2 invalid input (the message
says what and why; never a traceback); 130 interrupted.
Commands that need no Drake or Pinocchio (``attitude``, ``hands``, ``paper``) do not import them.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from handplan.errors import HandplanError, JobError

EXIT_OK = 0
EXIT_INVALID = 2
EXIT_PLAN_FAILED = 3
EXIT_INTERRUPTED = 130

# The built-in example of `handplan demo`: the Allegro hand lifting a 6 cm cube with three fingers.
DEMO_JOB: dict[str, Any] = {
    "hand": "allegro_right",
    "object": {"shape": "box", "size": [0.06, 0.06, 0.06], "mass": 0.2},
    "contacts": {
        "thumb": [0.03, 0.0, 0.0],
        "index": [-0.03, 0.015, 0.0],
        "middle": [-0.03, -0.015, 0.0],
    },
    "friction": 0.8,
}
DEMO_OUT = Path("out/demo")


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors with our invalid-input exit code."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.print_usage(sys.stderr)
        print(f"handplan: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_INVALID)


def _parse_points(text: str, what: str) -> np.ndarray:
    """'x,y,z; x,y,z' → (n, d) array."""
    rows = [r.strip() for r in text.split(";") if r.strip()]
    try:
        pts = [[float(v) for v in r.replace(" ", ",").split(",") if v] for r in rows]
    except ValueError:
        raise JobError(
            f"{what} must look like 'x,y,z; x,y,z; ...' (numbers in metres), got {text!r}"
        ) from None
    if not pts or len({len(p) for p in pts}) != 1:
        raise JobError(f"{what} must be points of equal dimension 2 or 3 separated by ';', got {text!r}")
    return np.array(pts, dtype=float)


def _cmd_attitude(args: argparse.Namespace) -> int:
    from handplan.core.statics import Grasp, optimal_attitude

    p = _parse_points(args.contacts, "--contacts")
    normals = None if args.normals is None else _parse_points(args.normals, "--normals")
    if normals is not None:
        normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    grasp = Grasp(p, normals, mass=args.mass, gravity=args.gravity)
    if args.mu is not None and normals is None:
        raise JobError("--mu needs --normals (outward unit normals at the contacts, 'x,y,z; ...')")
    result = optimal_attitude(grasp, mu=args.mu)
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return EXIT_OK
    g = result.gravity_dir
    print(f"contacts: {grasp.n} in {grasp.dim}D, mass {grasp.mass:g} kg")
    if result.degenerate:
        print("the contact centroid is at the centre of mass: every attitude is equally good")
    print("gravity direction in O: [" + ", ".join(f"{x:+.6f}" for x in g) + "]")
    print(
        "paper angles [deg]:     " + ", ".join(f"{k} = {np.degrees(v):.3f}" for k, v in result.angles.items())
    )
    print(f"cost V = Σ|f|²:         {result.cost:.6g} N²   (theorem V* = (mg)²/n = {result.min_cost:.6g} N²)")
    if result.mu is not None:
        fr = result.friction
        print(f"friction μ = {result.mu:g}: " + ("feasible" if fr.feasible else f"infeasible: {fr.reason}"))
        print(f"moved from the theorem's attitude by {np.degrees(result.angle_from_theorem_rad):.3f} deg")
    print("forces on the object [N]:")
    for i, f in enumerate(result.forces):
        print(f"  {i}: [" + ", ".join(f"{x:+.4f}" for x in f) + "]")
    return EXIT_OK


def _cmd_hands(args: argparse.Namespace) -> int:
    from handplan.robot.hands import hand_names, load_hand

    rows = []
    for name in hand_names():
        h = load_hand(name)
        base = "floating" if h.floating else "fixed"
        rows.append((name, base, ", ".join(h.fingers), h.description))
    if args.json:
        print(
            json.dumps(
                [{"name": n, "base": b, "fingers": f.split(", "), "description": d} for n, b, f, d in rows]
            )
        )
        return EXIT_OK
    width = max(len(r[0]) for r in rows)
    for name, base, fingers, _ in rows:
        print(f"{name:<{width}}  {base:<8}  {fingers}")
    return EXIT_OK


def _summary(result: Any) -> str:
    lines = [f"status: {result.status}" + (f" — {result.reason}" if result.reason else "")]
    if result.gravity_dir_O:
        g = ", ".join(f"{x:+.4f}" for x in result.gravity_dir_O)
        lines.append(
            f"attitude: gravity along [{g}] in O; cost {result.cost:.4g} N² (theorem V* {result.min_cost:.4g} N²)"
        )
    if result.ik.solver:
        ik = result.ik
        lines.append(
            f"IK: {'ok' if ik.success else 'failed'} with {ik.solver} in {ik.time_s * 1e3:.1f} ms, "
            f"tip error {ik.max_tip_error_m * 1e3:.3f} mm, attitude error {ik.attitude_error_rad:.2e} rad"
        )
    if result.torques:
        usage = result.torque_usage
        worst = max(usage, key=usage.get)
        lines.append(
            f"torques: worst joint {worst} at {abs(result.torques[worst]):.3g} N·m "
            f"({usage[worst]:.0%} of {result.effort_limits[worst]:.3g} N·m)"
        )
    return "\n".join(lines)


def _run_plan(job: Any, out: Path, html: bool, quiet: bool = False) -> int:
    from handplan.run.planner import plan_job
    from handplan.review.report import write_outputs

    result = plan_job(job)
    written = write_outputs(result, out, html_pages=html)
    if not quiet:
        print(_summary(result))
        for p in written:
            print(f"wrote {p}")
    return EXIT_OK if result.ok else EXIT_PLAN_FAILED


def _cmd_plan(args: argparse.Namespace) -> int:
    from handplan.run.jobs import load_job
    from handplan.results import PlanResult, write_result

    out = Path(args.out)
    try:
        job = load_job(args.job)
        return _run_plan(job, out, html=not args.no_html, quiet=args.quiet)
    except HandplanError as e:
        # Bad input loses nothing: the reason is written where the result would have been.
        write_result(PlanResult.invalid(str(e)), out / "result.json")
        raise


def _cmd_demo(args: argparse.Namespace) -> int:
    from handplan.run.jobs import job_from_dict

    print("handplan demo: the Allegro hand holds a 6 cm, 200 g cube with thumb, index and middle (μ = 0.8)")
    job = job_from_dict(DEMO_JOB, source="demo job")
    return _run_plan(job, Path(args.out), html=not args.no_html)


def _cmd_paper(args: argparse.Namespace) -> int:
    from handplan.core.paper import format_paper_table

    print(format_paper_table())
    return EXIT_OK


def _cmd_view(args: argparse.Namespace) -> int:
    from handplan.review.scene import view

    view(Path(args.result), html=None if args.html is None else Path(args.html))
    return EXIT_OK


def _cmd_search(args: argparse.Namespace) -> int:
    from handplan.run.search import run_search_cli

    return run_search_cli(args)


def _cmd_batch(args: argparse.Namespace) -> int:
    from handplan.run.batch import run_batch_cli

    return run_batch_cli(args)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``handplan`` command."""
    p = _Parser(prog="handplan", description="Grasp planning for robot hands.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("plan", help="plan one grasp from a YAML job file")
    s.add_argument("job", help="job file (YAML)")
    s.add_argument("--out", required=True, help="output folder for result.json, scene.html, report.html")
    s.add_argument("--no-html", action="store_true", help="write result.json only")
    s.add_argument("--quiet", action="store_true", help="print nothing on success")
    s.set_defaults(func=_cmd_plan)

    s = sub.add_parser("attitude", help="the optimal attitude of contact points (no hand)")
    s.add_argument("--contacts", required=True, help="'x,y,z; x,y,z; ...' in the object frame at the COM [m]")
    s.add_argument("--normals", help="outward unit normals 'x,y,z; ...' (needed with --mu)")
    s.add_argument("--mass", type=float, default=1.0, help="object mass [kg] (default 1)")
    s.add_argument("--gravity", type=float, default=9.81, help="gravity [m/s²] (default 9.81)")
    s.add_argument("--mu", type=float, help="friction coefficient (default: unlimited friction, the theorem)")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.set_defaults(func=_cmd_attitude)

    s = sub.add_parser("hands", help="list the registered hands and their fingers")
    s.add_argument("--json", action="store_true", help="print JSON")
    s.set_defaults(func=_cmd_hands)

    s = sub.add_parser("demo", help="plan the built-in Allegro example")
    s.add_argument("--out", default=str(DEMO_OUT), help=f"output folder (default {DEMO_OUT})")
    s.add_argument("--no-html", action="store_true", help="write result.json only")
    s.set_defaults(func=_cmd_demo)

    s = sub.add_parser("paper", help="the seed paper's cases: closed form, numerical check, errata")
    s.set_defaults(func=_cmd_paper)

    s = sub.add_parser("view", help="view a result: a live meshcat server, or --html FILE")
    s.add_argument("result", help="result.json")
    s.add_argument("--html", help="write a static page instead of serving")
    s.set_defaults(func=_cmd_view)

    s = sub.add_parser("search", help="find grasps: the planner chooses the contacts (a job without contacts)")
    s.add_argument("job", help="search job (YAML): a plan job without contacts, plus fingers, allowed, forbidden")
    s.add_argument("--out", required=True, help="output folder: grasps.jsonl, overview.html, grasp_NN/, search.json")
    s.add_argument("--top", type=int, help="grasps to find (default: the job's search.top, else 5)")
    s.add_argument("--seed", type=int, help="random seed (default: the job's search.seed, else 0)")
    s.add_argument("--no-html", action="store_true", help="no pages: grasps.jsonl, result.json files, search.json")
    s.add_argument("--quiet", action="store_true", help="no progress bar, print nothing on success")
    s.set_defaults(func=_cmd_search)

    s = sub.add_parser("batch", help="plan many jobs; resumable; local processes or Dask")
    s.add_argument("jobs", help="a JSONL file (one job a line, with an id) or a folder of job files")
    s.add_argument("--out", required=True, help="results JSONL (appended; re-running resumes)")
    s.add_argument("--workers", type=int, default=1, help="worker processes (default 1)")
    s.add_argument("--engine", choices=("local", "dask"), default="local")
    s.add_argument("--scheduler", help="Dask scheduler address tcp://host:port (default: a LocalCluster)")
    s.set_defaults(func=_cmd_batch)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``handplan`` command; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except HandplanError as e:
        print(f"handplan: error: {e}", file=sys.stderr)
        return EXIT_INVALID
    except KeyboardInterrupt:
        print("handplan: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # output piped into e.g. `head`, which closed early
        sys.stderr.close()
        return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
