"""The commands on a written plan (a result.json): ``view`` (the scene) and ``simulate`` (Drake)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from handplan.errors import JobError
from handplan.run.cli._exit_codes import EXIT_OK, EXIT_PLAN_FAILED
from handplan.run.paths import folder_path, writable_folder


def cmd_view(args: argparse.Namespace) -> int:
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


def _simulate_carry(args: argparse.Namespace) -> int:
    """``simulate DIR/transport.json``: the carry test (handplan.physics.carry) with DIR/result.json's grasp."""
    from handplan.physics import write_simulation
    from handplan.physics.carry import simulate_carry
    from handplan.results import read_json, read_result

    data = read_json(args.result, "transport file")
    if data.get("status") != "ok" or len(data.get("waypoints") or []) < 2:
        raise JobError(
            f"transport file {args.result!r} is not an ok carry of two or more samples: nothing to simulate"
        )
    plan = read_result(Path(args.result).with_name("result.json"))
    folder_path(args.out, "--out")
    sim = simulate_carry(plan, data["waypoints"], mu=args.mu)
    path = write_simulation(sim, writable_folder(args.out, "--out") / "simulation.json")
    t = sim.tests[0]
    print(
        f"carry: {'pass' if sim.passed else 'FAIL'} — the object moved up to {t.max_drift_mm:.3f} mm and "
        f"{t.max_drift_deg:.3f}° in the hand (limits {t.tol_mm:g} mm, {t.tol_deg:g}°); wrote {path}"
    )
    return EXIT_OK if sim.passed else EXIT_PLAN_FAILED


def cmd_simulate(args: argparse.Namespace) -> int:
    from handplan.physics import simulate, write_simulation
    from handplan.results import read_result

    if Path(args.result).name == "transport.json":
        return _simulate_carry(args)
    result = read_result(args.result)
    folder_path(args.out, "--out")  # made once the simulation has run: bad tests leave nothing behind
    tests = [t.strip() for t in args.tests.split(",") if t.strip()]
    options: dict[str, Any] = {} if args.duration is None else {"duration_s": args.duration}
    sim = simulate(result, tests, mu=args.mu, contact=args.contact, **options)
    out = writable_folder(args.out, "--out")
    path = write_simulation(sim, out / "simulation.json")
    written = [path]
    if not args.no_html:  # the plan's report with the simulation's section
        from handplan.review.report import write_report

        written.append(write_report(result, out / "report.html", simulation=sim))
    print(f"simulation: {'passed' if sim.passed else 'failed'} (μ = {sim.mu:g}, {sim.contact} contact)")
    for t in sim.tests:
        print(
            f"  {t.label:<12} {'pass' if t.passed else 'FAIL'}  {t.drift_mm:8.3f} mm {t.drift_deg:7.3f}°  "
            f"(limits {t.tol_mm:g} mm, {t.tol_deg:g}°)"
        )
    print(f"{sim.sim_time_s:g} s simulated in {sim.wall_time_s:.2f} s; wrote {', '.join(map(str, written))}")
    return EXIT_OK if sim.passed else EXIT_PLAN_FAILED
