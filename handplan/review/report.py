"""report.html: one self-contained page a person reads about one plan.

Sections (each a ``<section id=...>``):

* ``summary``: status and reason, the hand and object, the attitude (gravity direction in O and the
  paper's angles φ, θ), the cost V = Σ|f_i|² against the theorem's least cost V* = (m g)²/n, IK numbers;
* ``forces``: per contact the force [N], its normal part (pushing into the object is positive), its
  tangential part and the friction it needs (|f_t| / f_n, and the use |f_t| / (μ f_n) when μ is set);
* ``torques``: per joint τ [N·m], the limit, the use |τ|/limit, and a bar chart of |τ| against the limit;
* ``attitude-map``: V over every attitude, an equirectangular heat map over the paper's angles
  (θ azimuth, φ polar from O's −z) of the minimum-norm cost, with the theorem's optimum and the chosen
  attitude marked (NaN, where no contact forces balance gravity, is left blank); in 2D a curve V(θ);
* ``simulation`` (when a :class:`~handplan.physics.SimulationResult` is given, e.g. by
  ``handplan simulate``): per test the verdict, the drifts against their limits, the steady contact forces
  beside the commanded ones, and a plot of the drift over time;
* ``scene``: the 3D scene (scene.py's static page) in an ``<iframe srcdoc>``.

Plots are drawn with matplotlib's Agg canvas (no pyplot state, no display) and embedded as base64 PNG:
the page has no side files and needs no network.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handplan.core.statics import DEFAULT_GRAVITY, contact_force_cost_batch, paper_angles
from handplan.results import PlanResult

__all__ = ["CostMap", "attitude_cost_map", "contact_table", "report_html", "write_report"]

MAP_AZIMUTH_STEPS = 181  # θ samples over [−π, π] (2° apart)
MAP_POLAR_STEPS = 91  # φ samples over [0, π] (2° apart)
CURVE_STEPS = 721  # θ samples of the 2D curve (0.5° apart)
FIG_DPI = 110
MAP_FIGSIZE = (8.0, 4.2)  # [in]
BAR_HEIGHT_PER_JOINT = 0.28  # [in]
NORMAL_FORCE_TOL = 1e-9  # [N] a normal force below this needs infinite friction
SCENE_IFRAME_HEIGHT = 560  # [px]
DRIFT_FIGSIZE = (8.0, 3.2)  # [in]
DRIFT_PLOT_LIMITS = 3.0  # the drift axes end at this many times the largest pass limit [-]


# -------------------------------------------------------------------------------------------- data
@dataclass(frozen=True)
class CostMap:
    """The cost V [N²] of the minimum-norm contact forces over all attitudes of a grasp.

    3D: ``V[i, j]`` at polar angle ``polar[i]`` (φ, from O's −z) and azimuth ``azimuth[j]`` (θ), gravity
    ĝ = (sin φ cos θ, sin φ sin θ, −cos φ) in O. 2D: ``V[j]`` at ``azimuth[j]`` (θ, clockwise from −y),
    ĝ = (−sin θ, −cos θ); ``polar`` is empty. NaN where no forces balance gravity.
    """

    azimuth: np.ndarray  # (A,) [rad]
    polar: np.ndarray  # (P,) [rad], empty in 2D
    V: np.ndarray  # (P, A) or (A,) [N²]
    min_cost: float  # (m g)²/n [N²]

    @property
    def argmin_angles(self) -> dict[str, float]:
        """The grid point of least V: ``{'phi', 'theta'}`` (3D) or ``{'theta'}`` (2D) [rad]."""
        k = int(np.nanargmin(self.V))
        if self.V.ndim == 1:
            return {"theta": float(self.azimuth[k])}
        i, j = np.unravel_index(k, self.V.shape)
        return {"phi": float(self.polar[i]), "theta": float(self.azimuth[j])}


def _grasp_arrays(result: PlanResult) -> tuple[np.ndarray, float]:
    p_OC = np.asarray(result.contacts_O, dtype=float)
    dim = p_OC.shape[1] if p_OC.ndim == 2 else 3
    com = np.asarray(result.com_O, dtype=float) if len(result.com_O) else np.zeros(dim)
    mass = float(result.object.get("mass", 0.0) or 0.0) if result.object else 0.0
    return p_OC - com, mass


def attitude_cost_map(
    result: PlanResult, azimuth_steps: int = MAP_AZIMUTH_STEPS, polar_steps: int = MAP_POLAR_STEPS
) -> CostMap:
    """V over a grid of attitudes for the result's grasp (contacts relative to the COM, in O).

    Uses :func:`handplan.core.statics.contact_force_cost_batch` (unlimited friction, the theorem's cost).
    """
    p, mass = _grasp_arrays(result)
    mass = mass if mass > 0 else 1.0
    n, d = p.shape
    if d == 2:
        th = np.linspace(
            -math.pi, math.pi, CURVE_STEPS if azimuth_steps == MAP_AZIMUTH_STEPS else azimuth_steps
        )
        g = np.stack([-np.sin(th), -np.cos(th)], axis=1)
        V = contact_force_cost_batch(np.broadcast_to(p, (len(th), n, 2)), g, mass)
        return CostMap(th, np.empty(0), V, (mass * DEFAULT_GRAVITY) ** 2 / n)
    th = np.linspace(-math.pi, math.pi, azimuth_steps)
    ph = np.linspace(0.0, math.pi, polar_steps)
    PH, TH = np.meshgrid(ph, th, indexing="ij")
    g = np.stack([np.sin(PH) * np.cos(TH), np.sin(PH) * np.sin(TH), -np.cos(PH)], axis=-1).reshape(-1, 3)
    V = contact_force_cost_batch(np.broadcast_to(p, (len(g), n, 3)), g, mass).reshape(PH.shape)
    return CostMap(th, ph, V, (mass * DEFAULT_GRAVITY) ** 2 / n)


def contact_table(result: PlanResult) -> list[dict[str, Any]]:
    """Per contact: the force in O and its normal / tangential parts [N] and the friction it needs.

    ``f_n`` = f·(−n) is the push into the object (n the outward normal), ``f_t`` = |f − (f·n) n|,
    ``needed_mu`` = f_t / f_n (0 for an unloaded contact, inf when f_n ≤ 0 with a tangential force) and
    ``friction_use`` = needed_mu / μ (NaN without μ).
    f_O = R_WOᵀ f_W with R_WO = X_WO[:3, :3].
    """
    if not len(result.forces_W) or not len(result.X_WO):
        return []
    R_WO = np.asarray(result.X_WO, dtype=float)[:3, :3]
    f_O = np.asarray(result.forces_W, dtype=float) @ R_WO  # (n, 3): rows R_WOᵀ f_W
    normals = (
        np.asarray(result.normals_O, dtype=float) if len(result.normals_O) else np.full_like(f_O, np.nan)
    )
    fingers = list(result.fingers) or [f"contact {i}" for i in range(len(f_O))]
    rows: list[dict[str, Any]] = []
    for name, f, nrm in zip(fingers, f_O, normals, strict=False):
        fn = float(-(f @ nrm))
        ft = float(np.linalg.norm(f + fn * nrm))
        if fn > NORMAL_FORCE_TOL:
            need = ft / fn
        else:  # a finger that carries nothing needs no friction; one that pulls needs infinite friction
            need = 0.0 if ft <= NORMAL_FORCE_TOL else math.inf
        use = need / result.mu if result.mu else math.nan
        rows.append(
            {
                "finger": name,
                "f_O": f.tolist(),
                "norm": float(np.linalg.norm(f)),
                "f_n": fn,
                "f_t": ft,
                "needed_mu": need,
                "friction_use": use,
            }
        )
    return rows


# ------------------------------------------------------------------------------------------- plots
def _png(fig: Any) -> str:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIG_DPI, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _img(b64: str, alt: str, ident: str) -> str:
    return f'<img id="{ident}" alt="{html.escape(alt)}" src="data:image/png;base64,{b64}">'


def _map_plot(result: PlanResult, cmap_: CostMap) -> str:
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
    return _png(fig)


def _torque_plot(result: PlanResult) -> str:
    from matplotlib.figure import Figure

    from handplan.review.scene import usage_color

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
    return _png(fig)


def _drift_plot(sim: Any) -> str:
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
    return _png(fig)


def _simulation(sim: Any) -> str:
    head = (
        "<tr><th>test</th><th>verdict</th><th>drift [mm]</th><th>rotation [°]</th><th>limits</th>"
        "<th>steady forces f_W [N] (commanded)</th></tr>"
    )
    body = ""
    for t in sim.tests:
        cls = "ok" if t.passed else "fail"
        forces = "<br>".join(
            f"{html.escape(f)}: {_vec(s, 3)} ({_vec(c, 3)})"
            for f, s, c in zip(sim.fingers, t.steady_forces_W, t.planned_forces_W, strict=False)
        )
        body += (
            f'<tr data-test="{html.escape(t.label)}"><td>{html.escape(t.label)}</td>'
            f'<td class="{cls}">{"pass" if t.passed else "FAIL"}</td><td>{_fmt(t.drift_mm, 3)}</td>'
            f"<td>{_fmt(t.drift_deg, 3)}</td><td>{_fmt(t.tol_mm)} mm, {_fmt(t.tol_deg)}°</td><td>{forces}</td></tr>"
        )
    verdict = "passed" if sim.passed else "failed"
    note = (
        f"Drake, {sim.contact} contact, μ = {_fmt(sim.mu)}, step {_fmt(sim.time_step_s * 1000)} ms; the hand "
        f"PD-held at the planned q with the plan's torques as feed-forward; drift relative to {sim.palm}. "
        f"{_fmt(sim.sim_time_s)} s simulated in {_fmt(sim.wall_time_s, 3)} s. See docs/simulation.md."
    )
    return (
        f'<section id="simulation"><h2>Simulation: <span class="{"ok" if sim.passed else "fail"}">{verdict}'
        f'</span></h2><table class="grid">{head}{body}</table>'
        f"{_img(_drift_plot(sim), 'drift over time', 'drift-plot')}<p class=note>{html.escape(note)}</p></section>"
    )


# ------------------------------------------------------------------------------------------- page
def _fmt(x: Any, digits: int = 4) -> str:
    if x is None:
        return "—"
    if isinstance(x, float | int | np.floating) and not isinstance(x, bool):
        x = float(x)
        if math.isnan(x):
            return "—"
        if math.isinf(x):
            return "∞"
        return f"{x:.{digits}g}"
    return html.escape(str(x))


def _vec(v: Sequence[float] | NDArray[np.float64], digits: int = 4) -> str:
    return "[" + ", ".join(_fmt(float(x), digits) for x in v) + "]" if len(v) else "—"


def _rows(pairs: Sequence[tuple[str, str]]) -> str:
    return "".join(f"<tr><th>{html.escape(k)}</th><td>{v}</td></tr>" for k, v in pairs)


def _mu_text(result: PlanResult) -> str:
    if result.mu is None:
        return "—"
    if result.mu == 0.0:
        return "0 (frictionless: normal forces only)"
    return _fmt(result.mu) + (" (assumed: the job gives no friction)" if result.mu_assumed else "")


def _summary(result: PlanResult) -> str:
    status_cls = "ok" if result.ok else "fail"
    pairs: list[tuple[str, str]] = [
        ("status", f'<span class="{status_cls}">{html.escape(result.status)}</span>'),
        ("reason", html.escape(result.reason) or "—"),
        ("hand", f"{html.escape(result.hand)} <small>{html.escape(result.hand_urdf)}</small>"),
        ("fingers", html.escape(", ".join(result.fingers)) or "—"),
        ("object", html.escape(", ".join(f"{k}: {v}" for k, v in result.object.items())) or "—"),
        ("μ (friction)", _mu_text(result)),
    ]
    if len(result.gravity_dir_O):
        g = result.gravity_dir_O
        angles = paper_angles(g)
        ang = ", ".join(f"{k} = {math.degrees(v):.2f}°" for k, v in angles.items())
        pairs.append(("attitude: gravity in O", f"{_vec(g)} &nbsp; ({ang})"))
    if len(result.theorem_gravity_dir_O):
        gt = np.asarray(result.theorem_gravity_dir_O, dtype=float)
        ang = ", ".join(f"{k} = {math.degrees(v):.2f}°" for k, v in paper_angles(gt).items())
        off = ""
        if len(result.gravity_dir_O):
            gc = np.asarray(result.gravity_dir_O, dtype=float)
            c = float(np.clip(gc @ gt / (np.linalg.norm(gc) * np.linalg.norm(gt)), -1.0, 1.0))
            off = f"; chosen is {math.degrees(math.acos(c)):.2f}° from it"
        if result.theorem_pushes is not None:
            off += (
                "; its forces push and fit the cones"
                if result.theorem_in_cones
                else "; its forces push but leave the cones"
                if result.theorem_pushes
                else "; its forces would pull at some finger"
            )
        pairs.append(("theorem: centroid → COM", f"{_vec(gt)} &nbsp; ({ang}){off}"))
    ratio = result.cost / result.min_cost if result.min_cost and math.isfinite(result.min_cost) else math.nan
    pairs.append(
        (
            "cost V = Σ|f|²",
            f"{_fmt(result.cost)} N² &nbsp; = {_fmt(ratio)} × V* "
            f"(V* = (m g)²/n = {_fmt(result.min_cost)} N²)",
        )
    )
    ik = result.ik
    pairs.append(
        (
            "inverse kinematics",
            f"{'converged' if ik.success else 'failed'} ({html.escape(ik.solver) or '—'}), "
            f"tip error {_fmt(ik.max_tip_error_m * 1000)} mm, attitude error "
            f"{_fmt(math.degrees(ik.attitude_error_rad))}°, restarts {ik.restarts}, "
            f"collision checked: {'yes' if ik.collision_checked else 'no'}",
        )
    )
    if result.wrist_wrench_W is not None:
        pairs.append(("wrist wrench (W) [N, N·m]", _vec(result.wrist_wrench_W)))
    if result.timing_s:
        pairs.append(("time", ", ".join(f"{html.escape(k)} {v:.3g} s" for k, v in result.timing_s.items())))
    return f'<section id="summary"><h2>Summary</h2><table class="kv">{_rows(pairs)}</table></section>'


def _forces(result: PlanResult, force_scale: float | None) -> str:
    rows = contact_table(result)
    head = (
        "<tr><th>finger</th><th>contact p_OC [m]</th><th>force f_O [N]</th><th>|f| [N]</th>"
        "<th>normal f_n [N]</th><th>tangential f_t [N]</th><th>needed μ = f_t/f_n</th>"
        "<th>friction use f_t/(μ f_n)</th></tr>"
    )
    body = ""
    contacts = list(result.contacts_O)
    for k, r in enumerate(rows):
        body += (
            f'<tr data-finger="{html.escape(str(r["finger"]))}"><td>{html.escape(str(r["finger"]))}</td>'
            f"<td>{_vec(contacts[k]) if k < len(contacts) else '—'}</td><td>{_vec(r['f_O'])}</td>"
            f"<td>{_fmt(r['norm'])}</td><td>{_fmt(r['f_n'])}</td><td>{_fmt(r['f_t'])}</td>"
            f"<td>{_fmt(r['needed_mu'])}</td><td>{_fmt(r['friction_use'])}</td></tr>"
        )
    note = "Forces are those the fingers apply on the object, expressed in O (f_O = R_WOᵀ f_W). "
    note += "f_n > 0 pushes into the object; a friction use above 1 would leave the friction cone."
    if force_scale is not None:
        note += f" In the scene the arrows are drawn at 1 N = {force_scale * 1000:.4g} mm."
    if not rows:
        body = '<tr><td colspan="8">no forces in this result</td></tr>'
    return (
        f'<section id="forces"><h2>Contact forces</h2><table class="grid">{head}{body}</table>'
        f"<p class=note>{html.escape(note)}</p></section>"
    )


def _torques(result: PlanResult) -> str:
    use = result.torque_usage
    head = "<tr><th>joint</th><th>τ [N·m]</th><th>limit [N·m]</th><th>use |τ|/limit</th></tr>"
    body = ""
    for j, t in result.torques.items():
        u = use.get(j, math.nan)
        cls = ' class="over"' if math.isfinite(u) and u > 1.0 else ""
        body += (
            f'<tr data-joint="{html.escape(j)}" data-torque="{float(t)!r}"{cls}><td>{html.escape(j)}</td>'
            f"<td>{_fmt(t)}</td><td>{_fmt(result.effort_limits.get(j))}</td><td>{_fmt(u, 3)}</td></tr>"
        )
    if not result.torques:
        return '<section id="torques"><h2>Joint torques</h2><p>no torques in this result</p></section>'
    return (
        f'<section id="torques"><h2>Joint torques</h2><div class="pair"><table class="grid">{head}{body}'
        f"</table>{_img(_torque_plot(result), 'joint torque against limit', 'torque-chart')}</div></section>"
    )


def _attitude_map(result: PlanResult) -> str:
    p, _ = _grasp_arrays(result)
    if p.ndim != 2 or p.shape[0] < 2:
        return (
            '<section id="attitude-map"><h2>Cost over attitudes</h2><p>no grasp in this result</p></section>'
        )
    cm = attitude_cost_map(result)
    if not np.isfinite(cm.V).any():
        return (
            '<section id="attitude-map"><h2>Cost over attitudes</h2><p>no attitude is balanced by these '
            "contacts</p></section>"
        )
    best = ", ".join(f"{k} = {math.degrees(v):.1f}°" for k, v in cm.argmin_angles.items())
    text = (
        f"Least V on the grid: {_fmt(float(np.nanmin(cm.V)))} N² at {best}; the theorem's V* = "
        f"{_fmt(cm.min_cost)} N², reached when gravity points from the contact centroid through the COM. "
        "Unlimited friction (pulling allowed); blank where no contact forces balance gravity."
    )
    return (
        f'<section id="attitude-map"><h2>Cost over attitudes</h2>'
        f"{_img(_map_plot(result, cm), 'V over attitudes', 'attitude-map-img')}"
        f"<p class=note>{html.escape(text)}</p></section>"
    )


_CSS = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 24px auto; max-width: 1180px; color: #222;
  padding: 0 16px; }
h1 { font-size: 22px; }
h2 { font-size: 17px; border-bottom: 1px solid #ddd; padding-bottom: 3px; margin-top: 28px; }
table { border-collapse: collapse; } td, th { padding: 3px 8px; text-align: left; vertical-align: top; }
table.grid td, table.grid th { border: 1px solid #ddd; } table.grid td { font-variant-numeric: tabular-nums; }
table.kv th { color: #555; font-weight: 600; white-space: nowrap; }
.ok { color: #1b7f2a; font-weight: 700; } .fail { color: #b3261e; font-weight: 700; }
tr.over td { background: #fde2e0; } .note { color: #555; font-size: 13px; }
.pair { display: flex; gap: 20px; align-items: flex-start; flex-wrap: wrap; } img { max-width: 100%; }
iframe { width: 100%; border: 1px solid #ccc; }
"""


def report_html(
    result: PlanResult, *, scene: bool = True, page: tuple[str, Any] | None = None, simulation: Any = None
) -> str:
    """Return the report page as HTML text (self-contained: inline CSS, base64 plots, the scene in srcdoc).

    ``page`` is a ready ``scene_page(result)`` (html, info) to embed, so a caller that also writes
    scene.html draws the scene once. ``simulation``: a SimulationResult of this plan, shown in its section.
    """
    scene_part = ""
    force_scale = None
    if scene:
        from handplan.review.scene import scene_page

        try:
            page_html, info = page if page is not None else scene_page(result)
            force_scale = info.force_scale
            srcdoc = html.escape(page_html, quote=True)
            scene_part = (
                f'<section id="scene"><h2>Scene</h2><iframe title="3D scene" height="{SCENE_IFRAME_HEIGHT}" '
                f'srcdoc="{srcdoc}"></iframe><p class=note>Drag to orbit, scroll to zoom. Arrows: '
                f"1 N = {force_scale * 1000:.4g} mm; links coloured by torque use (green 0 → red ≥ 1, "
                "grey: no limit or the base).</p></section>"
            )
        except Exception as exc:  # the report still serves without its scene (e.g. a missing mesh)
            scene_part = (
                f'<section id="scene"><h2>Scene</h2><p class="fail">the scene could not be drawn: '
                f"{html.escape(str(exc))}</p></section>"
            )
    title = f"handplan report — {result.hand or 'plan'} — {result.status}"
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        f"<style>{_CSS}</style></head><body><h1>{html.escape(title)}</h1>"
        f"{_summary(result)}{_forces(result, force_scale)}{_torques(result)}{_attitude_map(result)}"
        f"{'' if simulation is None else _simulation(simulation)}{scene_part}</body></html>\n"
    )


def write_report(result: PlanResult, path: str | Path, **options: Any) -> Path:
    """Write report.html to ``path`` (folders created); return the path.

    ``options`` go to :func:`report_html`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(report_html(result, **options), encoding="utf-8")
    return path


RESULT_FILE = "result.json"
PAGE_FILES = ("scene.html", "report.html")
OUTPUT_FILES = (RESULT_FILE, *PAGE_FILES)  # what a plan writes into its output folder


def remove_outputs(out_dir: str | Path, names: Sequence[str] = OUTPUT_FILES) -> list[Path]:
    """Remove what an earlier plan wrote into ``out_dir`` (regular files among ``names``); return them.

    Raises:
        OSError: a file cannot be removed.
    """
    removed = []
    for name in names:
        path = Path(out_dir) / name
        if path.is_file() or path.is_symlink():
            path.unlink()
            removed.append(path)
    return removed


def write_outputs(result: PlanResult, out_dir: str | Path, *, html_pages: bool = True) -> list[Path]:
    """Write out_dir/result.json and, for a result with a configuration, scene.html and report.html.

    Returns the paths written, result.json first. The scene is drawn once and embedded in the report.
    Whatever fails part-way, the folder never shows a result.json beside pages of another plan: an older
    result.json is removed first, the pages are written (each atomically), then result.json, atomically,
    last; pages an older run left are removed when this result has none (no configuration, or
    ``html_pages=False``).

    Raises:
        OSError: the folder cannot be written (a path that is a file, a page path that is a folder, ...).
    """
    from handplan.results import write_result, write_text_atomic

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    remove_outputs(out_dir, (RESULT_FILE,))
    pages: list[Path] = []
    if html_pages and result.X_WO and result.q:
        from handplan.review.scene import scene_page

        page = scene_page(result)
        scene_path, report_path = (out_dir / name for name in PAGE_FILES)
        pages.append(write_text_atomic(scene_path, page[0]))
        pages.append(write_text_atomic(report_path, report_html(result, page=page)))
    else:
        remove_outputs(out_dir, PAGE_FILES)
    return [write_result(result, out_dir / RESULT_FILE), *pages]
