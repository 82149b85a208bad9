"""The commands that plan nothing, and import neither Drake nor Pinocchio.

``attitude`` (the theorem, or the friction search, on contact points), ``hands`` (the registry) and
``paper`` (the seed paper's cases).
"""

from __future__ import annotations

import argparse
import json
from typing import Any

import numpy as np

from handplan.errors import JobError
from handplan.run.cli._exit_codes import EXIT_OK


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


def cmd_attitude(args: argparse.Namespace) -> int:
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


def cmd_hands(args: argparse.Namespace) -> int:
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


def cmd_paper(args: argparse.Namespace) -> int:
    from handplan.core.paper import format_paper_table

    print(format_paper_table())
    return EXIT_OK
