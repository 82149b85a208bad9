"""``handplan paper``'s table: every case (closed form beside a numerical minimum), then every erratum check."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from handplan.core.paper.cases import PAPER_MASS, paper_cases
from handplan.core.paper.errata import errata_checks
from handplan.core.statics import DEFAULT_GRAVITY

__all__ = ["format_paper_table"]

Array = NDArray[np.float64]


def _fmt_vec(v: Array) -> str:
    return "(" + ", ".join(f"{x + 0.0:+.6f}" for x in np.round(v, 9)) + ")"


def _fmt_angles(a: dict[str, float]) -> str:
    if "phi" in a:
        return f"φ={math.degrees(a['phi']):8.4f}° θ={math.degrees(a['theta']):9.4f}°"
    return f"θ={math.degrees(a['theta']):9.4f}°"


def _fmt_vals(v: Array) -> str:
    if v.size == 0:
        return "—"
    if v.size <= 3:
        return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
    return f"[{v[0]:.6g}, {v[1]:.6g}, … ({v.size})]"


def format_paper_table() -> str:
    """Format every case (closed form beside a numerical minimum) and the errata checks as a table."""
    lines = [
        "Seed paper (Ito et al., Optimal Direction of Grasped Object Minimizing Contact Forces), by handplan",
        f"m = {PAPER_MASS} kg, g = {DEFAULT_GRAVITY} m/s²; V = Σ‖fᵢ‖² [N²]; ĝ = gravity direction in O "
        "(closed form: from the contact centroid through the COM); ±ĝ give equal V",
        "",
    ]
    for r in paper_cases():
        c, n = r.case, r.case.contacts.shape[0]
        W2 = (c.mass * DEFAULT_GRAVITY) ** 2
        lines.append(f"[{c.key}] {c.title}  (n={n}, {c.contacts.shape[1]}D)")
        lines.append(f"  closed form   ĝ={_fmt_vec(r.gravity_dir_O)}  {_fmt_angles(r.angles)}")
        lines.append(
            f"                V*={r.cost:.9g} N² = {r.cost / W2:.9f} (mg)²   bound (mg)²/n = {r.bound:.9g}"
        )
        g_num = (
            r.numerical.gravity_dir_O
            if float(r.numerical.gravity_dir_O @ r.gravity_dir_O) >= 0
            else -r.numerical.gravity_dir_O
        )
        lines.append(
            f"  numerical     ĝ={_fmt_vec(g_num)}  V={r.numerical.cost:.9g} N²  ({r.numerical.method})"
        )
        lines.append(
            f"  agreement     angle {r.angle_error:.2e} rad, cost {r.cost_error:.2e} rel  "
            f"{'OK' if r.agrees else 'DISAGREE'}"
        )
        if r.claimed_cost is not None:
            verdict = "holds" if r.claim_holds else "does NOT hold"
            lines.append(
                f"  paper claims  {c.claimed}: {verdict} (off by {r.claimed_angle_error:.4g} rad; "
                f"V there = {r.claimed_cost / W2:.9f} (mg)²)"
            )
        lines.append("")
    lines.append("Errata: the paper's printed equations against its own model (numbers from handplan)")
    for e in errata_checks():
        status = "ERRATUM" if e.is_erratum else "ok     "
        lines.append(f"  {status} {e.equation:10s} {e.quantity}")
        lines.append(f"          printed   {e.printed}  →  {_fmt_vals(e.printed_value)}")
        lines.append(f"          model               →  {_fmt_vals(e.model_value)}")
        if e.is_erratum:
            ok = "matches" if e.corrected_matches else "DOES NOT match"
            lines.append(
                f"          corrected {e.corrected}  →  {_fmt_vals(e.corrected_value)} ({ok} the model)"
            )
        if e.note:
            lines.append(f"          {e.note}")
        lines.append(f"          at {e.where}")
    return "\n".join(lines)
