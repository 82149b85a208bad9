"""The report's plots, drawn with matplotlib's Agg canvas (no pyplot state, no display), as base64 PNG text.

- :func:`cost_map_png`: the cost V over all attitudes, the theorem's optimum and the chosen attitude;
- :func:`torque_png`: the joint torques against their limits;
- :func:`drift_png`: a simulation's drift over time.
"""

from __future__ import annotations

import base64
import io
import math
from typing import Any

import numpy as np

from handplan.core.statics import paper_angles
from handplan.results import PlanResult
from handplan.review.report.quantities import CostMap

__all__ = ["cost_map_png", "drift_png", "png_base64", "torque_png"]

FIG_DPI = 110
MAP_FIGSIZE = (8.0, 4.2)  # [in]
BAR_HEIGHT_PER_JOINT = 0.28  # [in]
DRIFT_FIGSIZE = (8.0, 3.2)  # [in]
DRIFT_PLOT_LIMITS = 3.0  # the drift axes end at this many times the largest pass limit [-]


def png_base64(fig: Any) -> str:
    """The figure drawn on matplotlib's Agg canvas, as base64 PNG text."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIG_DPI, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def cost_map_png(result: PlanResult, cmap_: CostMap) -> str:
    """V over the attitudes (a heat map over θ, φ; a curve V(θ) in 2D), the optimum and the chosen attitude marked."""
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    fig = Figure(figsize=MAP_FIGSIZE)
    ax = fig.add_subplot()
    marks: list[tuple[str, dict[str, float], dict[str, Any]]] = []  # label, paper angles, scatter style
    attitudes: tuple[tuple[str, list[float], dict[str, Any]], ...] = (
        (
            "theorem optimum",
            result.theorem_gravity_dir_O,
            dict(marker="*", s=220, c="white", edgecolors="black"),
        ),
        (
            "chosen attitude",
            result.gravity_dir_O,
            dict(marker="o", s=90, facecolors="none", edgecolors="red", linewidths=2),
        ),
    )
    for label, g, style in attitudes:
        if len(g):
            marks.append((label, paper_angles(g), style))
    if len(result.theorem_gravity_dir_O):
        # with pulling allowed V(ĝ) = V(−ĝ): the antipode of the optimum is equally low
        anti = [-float(x) for x in result.theorem_gravity_dir_O]
        marks.append(
            (
                "antipode (same V, fingers pull)",
                paper_angles(anti),
                dict(marker="*", s=90, c="lightgray", edgecolors="black"),
            )
        )
    if cmap_.V.ndim == 1:
        ax.plot(np.degrees(cmap_.azimuth), cmap_.V, color="tab:blue", label="V(θ)")
        ax.axhline(cmap_.min_cost, color="gray", ls="--", label="V* = (m g)²/n")
        for label, a, style in marks:
            th = a["theta"]
            ax.scatter(
                [math.degrees(th)], [np.interp(th, cmap_.azimuth, cmap_.V)], label=label, zorder=3, **style
            )
        ax.set_xlabel("θ [deg] (clockwise from O's −y)")
        ax.set_ylabel("V = Σ|f|² [N²]")
    else:
        V = np.ma.masked_invalid(cmap_.V)
        im = ax.imshow(
            V,
            origin="lower",
            aspect="auto",
            cmap="viridis",
            extent=(-180, 180, 0, 180),
            interpolation="nearest",
        )
        fig.colorbar(im, ax=ax, label="V = Σ|f|² [N²]")
        finite = np.isfinite(cmap_.V)
        if finite.any() and finite.mean() < 0.05:
            # two contacts: only a great circle of attitudes is balanced; draw it thick enough to see
            i, j = np.nonzero(finite)
            norm = im.norm
            assert isinstance(norm, Normalize)  # imshow's default norm
            ax.scatter(
                np.degrees(cmap_.azimuth[j]),
                np.degrees(cmap_.polar[i]),
                c=cmap_.V[i, j],
                s=6,
                cmap="viridis",
                norm=norm,
            )
        for label, a, style in marks:
            ax.scatter([math.degrees(a["theta"])], [math.degrees(a["phi"])], label=label, zorder=3, **style)
        ax.set_xlabel("θ, azimuth of gravity in O's x–y plane [deg]")
        ax.set_ylabel("φ, angle of gravity from O's −z [deg]")
        ax.set_xlim(-180, 180)
        ax.set_ylim(0, 180)
    ax.set_title("cost of the least-norm contact forces over all attitudes")
    if marks:
        ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
    return png_base64(fig)


def torque_png(result: PlanResult) -> str:
    """|τ| per joint as bars coloured like the scene's links, against the joint's limit."""
    from matplotlib.figure import Figure

    from handplan.review.scene.style import usage_color

    joints = list(result.torques)
    tau = np.array([abs(result.torques[j]) for j in joints])
    lim = np.array([result.effort_limits.get(j, math.nan) or math.nan for j in joints], dtype=float)
    use = result.torque_usage
    fig = Figure(figsize=(7.0, max(1.6, 0.6 + BAR_HEIGHT_PER_JOINT * len(joints))))
    ax = fig.add_subplot()
    y = np.arange(len(joints))
    colors = [usage_color(use.get(j)) for j in joints]
    ax.barh(y, tau, color=colors, edgecolor="black", linewidth=0.4, label="|τ|")
    ax.scatter(lim, y, marker="|", s=250, color="black", linewidths=2, label="limit", zorder=3)
    ax.set_yticks(y, joints, fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("joint torque |τ| [N·m] (revolute) or force [N] (prismatic)")
    top = np.nanmax(np.concatenate([tau, lim, [0.0]])) if len(joints) else 1.0
    ax.set_xlim(0, 1.08 * top if top > 0 else 1.0)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("joint torque against its limit")
    return png_base64(fig)


def drift_png(sim: Any) -> str:
    """The drift of each simulation test over time (position and rotation), with the pass limits dashed."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=DRIFT_FIGSIZE)
    ax_mm, ax_deg = fig.subplots(1, 2)
    for t in sim.tests:
        line = ax_mm.plot(t.t_s, t.drift_mm_t, label=t.label, linewidth=1.2)[0]
        ax_deg.plot(t.t_s, t.drift_deg_t, color=line.get_color(), linewidth=1.2)
    for ax, tol_key, series_key in ((ax_mm, "tol_mm", "drift_mm_t"), (ax_deg, "tol_deg", "drift_deg_t")):
        tols = [getattr(t, tol_key) for t in sim.tests]
        for tol in sorted(set(tols)):
            ax.axhline(tol, color="black", linestyle="--", linewidth=0.8)
        top = max(max(tols), *(max(getattr(t, series_key)) for t in sim.tests))
        ax.set_ylim(0.0, min(1.15 * top, DRIFT_PLOT_LIMITS * max(tols)))  # a dropped object leaves the axes
        ax.set_xlabel("t [s]")
    ax_mm.set_ylabel("COM drift relative to the palm [mm]")
    ax_deg.set_ylabel("rotation relative to the palm [°]")
    ax_mm.legend(fontsize=7, loc="upper left")
    fig.suptitle("drift over time (dashed: pass limits; curves above the axes left the hand)", fontsize=9)
    return png_base64(fig)
