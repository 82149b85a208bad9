"""The ``handplan`` command.

Exit codes: 0 the plan is ok; 3 a valid plan that failed (ik_failed, torque_exceeded,
friction_infeasible; a search that found no grasp); 2 invalid input, paths included (the message says
what and why; never a traceback);
1 an internal error (a bug, in one line; ``HANDPLAN_DEBUG=1`` shows the traceback); 130 interrupted.
``batch`` has its own (docs/batch.md): 0 complete, 1 jobs left without a line, 2, 130/143.
Commands that need no Drake or Pinocchio (``attitude``, ``hands``, ``paper``) do not import them.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from handplan.errors import HandplanError, JobError

EXIT_OK = 0
EXIT_INTERNAL = 1  # an unexpected error (a bug), reported in one line; batches: jobs left without a line
EXIT_INVALID = 2
EXIT_PLAN_FAILED = 3
EXIT_INTERRUPTED = 130
DEBUG_ENV = "HANDPLAN_DEBUG"  # set (non-empty) to see the traceback of an internal error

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
    from handplan.core.attitude import optimal_attitude
    from handplan.core.statics import Grasp, theorem_attitude

    p = _parse_points(args.contacts, "--contacts")
    normals = None if args.normals is None else _parse_points(args.normals, "--normals")
    if normals is not None:
        normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    grasp = Grasp(p, normals, mass=args.mass, gravity=args.gravity)
    if args.mu is not None and normals is None:
        raise JobError("--mu needs --normals (outward unit normals at the contacts, 'x,y,z; ...')")
    result = optimal_attitude(grasp, mu=args.mu)
    theorem = result if args.mu is None else theorem_attitude(grasp)
    if args.json:
        print(json.dumps(result.to_dict() | {"theorem_pushes": theorem.pushes}, indent=2))
        return EXIT_OK
    g = result.gravity_dir_O
    print(f"contacts: {grasp.n} in {grasp.dim}D, mass {grasp.mass:g} kg")
    if result.degenerate:
        print("the contact centroid is at the centre of mass: every attitude is equally good")
    print("gravity direction in O: [" + ", ".join(f"{x:+.6f}" for x in g) + "]")
    print(
        "paper angles [deg]:     " + ", ".join(f"{k} = {np.degrees(v):.3f}" for k, v in result.angles.items())
    )
    print(f"cost V = Σ|f|²:         {result.cost:.6g} N²   (theorem V* = (mg)²/n = {result.min_cost:.6g} N²)")
    print("the theorem's forces push: " + _pushes_text(grasp, theorem))
    if result.mu is not None:
        fr = result.friction
        feasible = fr is not None and fr.feasible
        why = fr.reason if fr is not None else "no friction solution"
        print(f"friction μ = {result.mu:g}: " + ("feasible" if feasible else f"infeasible: {why}"))
        print(f"moved from the theorem's attitude by {np.degrees(result.angle_from_theorem_rad):.3f} deg")
    print("forces on the object [N]:")
    for i, f in enumerate(result.forces):
        print(f"  {i}: [" + ", ".join(f"{x:+.4f}" for x in f) + "]")
    return EXIT_OK


def _pushes_text(grasp: Any, theorem: Any) -> str:
    """Whether the theorem's forces push, and which contacts would pull (normal force < 0)."""
    from handplan.core.statics import normal_forces

    if theorem.pushes is None:
        return "unknown (give --normals, the outward normals, to check)"
    if theorem.pushes:
        return "yes (every force has a non-negative component along its inward normal)"
    fn = normal_forces(grasp, theorem.forces)
    assert fn is not None  # pushes is not None: the grasp has normals
    pulls = ", ".join(f"{i} ({fn[i]:+.4g} N)" for i in range(grasp.n) if fn[i] < 0)
    return f"no: contact(s) {pulls} would pull, which a fingertip cannot (normal force < 0)"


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
    if result.mu is not None:
        assumed = " (assumed: the job gives no friction)" if result.mu_assumed else ""
        cap = ""
        if result.friction and result.friction.get("max_normal_force_N"):
            cap = f", normal forces ≤ {max(result.friction['max_normal_force_N']):.4g} N"
        lines.append(f"friction: μ = {result.mu:g}{assumed}{cap}")
    if result.gravity_dir_O:
        g = ", ".join(f"{x:+.4f}" for x in result.gravity_dir_O)
        lines.append(
            f"attitude: gravity along [{g}] in O; cost {result.cost:.4g} N² (theorem V* {result.min_cost:.4g} N²)"
        )
    if result.theorem_pushes is not None and result.theorem_gravity_dir_O:
        g = ", ".join(f"{x:+.4f}" for x in result.theorem_gravity_dir_O)
        fits = (
            "push and fit the cones"
            if result.theorem_in_cones
            else "push but leave the cones"
            if result.theorem_pushes
            else "would pull at some finger"
        )
        lines.append(f"theorem: gravity along [{g}] in O; its forces {fits}")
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


def _prepare_out(out: Path, html: bool) -> None:
    """Check ``--out`` before any planning, then remove what an older run left there.

    Raises:
        JobError: ``out`` is a file, cannot be created or written, or holds a folder where a file goes
            (a path error changes nothing on disk).
    """
    from handplan.review.report import OUTPUT_FILES, RESULT_FILE, remove_outputs
    from handplan.run.paths import writable_folder

    writable_folder(out, "--out")
    for name in OUTPUT_FILES if html else (RESULT_FILE,):
        if (out / name).is_dir():
            raise JobError(
                f"--out {str(out)!r} holds a folder {name!r} where the plan writes its {name}; "
                "move it away or give another --out folder"
            )
    try:
        remove_outputs(out)  # a run that fails part-way must not leave an older run's result or pages
    except OSError as e:
        raise JobError(f"--out {str(out)!r}: cannot remove the older {e.filename!r}: {e.strerror}") from None


def _write_outputs(result: Any, out: Path, html: bool) -> list[Path]:
    from handplan.review.report import write_outputs
    from handplan.run.paths import os_error_reason

    try:
        return write_outputs(result, out, html_pages=html)
    except OSError as e:
        where = out if e.filename is None else Path(e.filename)
        raise JobError(
            f"--out {str(out)!r}: cannot write {str(where)!r}: {os_error_reason(e, where)}"
        ) from None


def _plan_into(load: Callable[[], Any], out: Path, html: bool, quiet: bool = False) -> int:
    """Load a job, plan it and write its outputs into ``out``; the exit code.

    Bad input loses nothing: the reason is written where the result would have been (an ``invalid``
    result.json), and the error goes on to ``main``.
    """
    from handplan.results import PlanResult
    from handplan.run.planner import plan_job

    _prepare_out(out, html)
    try:
        result = plan_job(load())
        written = _write_outputs(result, out, html)
    except HandplanError as e:  # bad input, or a page that cannot be drawn or written
        with contextlib.suppress(HandplanError):  # the original error is the one to report
            _write_outputs(PlanResult.invalid(str(e)), out, html)
        raise
    if not quiet:
        print(_summary(result))
        for p in written:
            print(f"wrote {p}")
    return EXIT_OK if result.ok else EXIT_PLAN_FAILED


def _cmd_plan(args: argparse.Namespace) -> int:
    from handplan.run.jobs import load_job

    return _plan_into(lambda: load_job(args.job), Path(args.out), html=not args.no_html, quiet=args.quiet)


def _cmd_demo(args: argparse.Namespace) -> int:
    from handplan.run.jobs import job_from_dict

    print("handplan demo: the Allegro hand holds a 6 cm, 200 g cube with thumb, index and middle (μ = 0.8)")
    return _plan_into(
        lambda: job_from_dict(DEMO_JOB, source="demo job"), Path(args.out), html=not args.no_html
    )


def _cmd_paper(args: argparse.Namespace) -> int:
    from handplan.core.paper import format_paper_table

    print(format_paper_table())
    return EXIT_OK


def _cmd_view(args: argparse.Namespace) -> int:
    from handplan.review.scene import view
    from handplan.run.paths import os_error_reason, writable_file

    if args.html is None:
        view(Path(args.result))  # the live view, until Ctrl-C, SIGTERM or SIGHUP
        return EXIT_OK
    html = writable_file(Path(args.html), "--html")
    try:
        written = view(Path(args.result), html=html)
    except OSError as e:
        where = html if e.filename is None else Path(e.filename)
        raise JobError(
            f"--html {str(html)!r}: cannot write {str(where)!r}: {os_error_reason(e, where)}"
        ) from None
    if written is not None:
        print(f"wrote {written}")
    return EXIT_OK


def _cmd_search(args: argparse.Namespace) -> int:
    from handplan.run.search import run_search_cli

    return run_search_cli(args)


def _cmd_batch(args: argparse.Namespace) -> int:
    from handplan.run.batch import run_batch_cli

    return run_batch_cli(args)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from handplan.physics import simulate, write_simulation
    from handplan.results import read_result

    result = read_result(args.result)
    tests = [t.strip() for t in args.tests.split(",") if t.strip()]
    options: dict[str, Any] = {} if args.duration is None else {"duration_s": args.duration}
    sim = simulate(result, tests, mu=args.mu, contact=args.contact, **options)
    path = write_simulation(sim, Path(args.out) / "simulation.json")
    written = [path]
    if not args.no_html:  # the plan's report with the simulation's section
        from handplan.review.report import write_report

        written.append(write_report(result, Path(args.out) / "report.html", simulation=sim))
    print(f"simulation: {'passed' if sim.passed else 'failed'} (μ = {sim.mu:g}, {sim.contact} contact)")
    for t in sim.tests:
        print(
            f"  {t.label:<12} {'pass' if t.passed else 'FAIL'}  {t.drift_mm:8.3f} mm {t.drift_deg:7.3f}°  "
            f"(limits {t.tol_mm:g} mm, {t.tol_deg:g}°)"
        )
    print(f"{sim.sim_time_s:g} s simulated in {sim.wall_time_s:.2f} s; wrote {', '.join(map(str, written))}")
    return EXIT_OK if sim.passed else EXIT_PLAN_FAILED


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
    s.add_argument(
        "--normals", help="outward unit normals 'x,y,z; ...' (needed with --mu; say whether the forces push)"
    )
    s.add_argument("--mass", type=float, default=1.0, help="object mass [kg] (default 1)")
    s.add_argument("--gravity", type=float, default=9.81, help="gravity [m/s²] (default 9.81)")
    s.add_argument(
        "--mu",
        type=float,
        help="friction coefficient: search the attitudes with push-only fingers in their cones "
        "(default: the theorem alone, pulling allowed)",
    )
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

    s = sub.add_parser("simulate", help="simulate a plan in Drake: does the grasp hold? (docs/simulation.md)")
    s.add_argument("result", help="result.json of an ok plan")
    s.add_argument("--out", required=True, help="output folder for simulation.json")
    s.add_argument("--tests", default="hold", help="comma-separated: hold, gravity6, lift (default hold)")
    s.add_argument("--mu", type=float, help="friction coefficient to simulate (default: the plan's)")
    s.add_argument("--contact", choices=("point", "hydroelastic"), default="point", help="contact model")
    s.add_argument(
        "--duration", type=float, help="length of hold and of each gravity6 direction [s] (default 2)"
    )
    s.add_argument("--no-html", action="store_true", help="write simulation.json only (no report.html)")
    s.set_defaults(func=_cmd_simulate)

    s = sub.add_parser(
        "search", help="find grasps: the planner chooses the contacts (a job without contacts)"
    )
    s.add_argument(
        "job", help="search job (YAML): a plan job without contacts, plus fingers, allowed, forbidden"
    )
    s.add_argument(
        "--out", required=True, help="output folder: grasps.jsonl, overview.html, grasp_NN/, search.json"
    )
    s.add_argument("--top", type=int, help="grasps to find (default: the job's search.top, else 5)")
    s.add_argument("--seed", type=int, help="random seed (default: the job's search.seed, else 0)")
    s.add_argument(
        "--no-html", action="store_true", help="no pages: grasps.jsonl, result.json files, search.json"
    )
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
    except Exception as e:  # a bug: one line, not a traceback, unless asked for
        if os.environ.get(DEBUG_ENV):
            raise
        print(
            f"handplan: internal error (a bug in handplan, please report it): {type(e).__name__}: {e} "
            f"(set {DEBUG_ENV}=1 for the traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
