"""Generate the friction figures of docs/theory.md (section 8) (PNG files next to this script).

.venv/bin/python docs/figures/make_friction_figures.py
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from handplan.core.friction import optimal_attitude_friction, solve_contact_forces  # noqa: E402
from handplan.core.statics import Grasp, contact_force_cost  # noqa: E402

OUT = Path(__file__).resolve().parent


def rim_grasp() -> Grasp:
    """Three fingertips under the rim of an object, one moved: theorem forces fit the cones for large μ."""
    ang = np.array([0.0, 2.2, 4.3])
    r_hat = np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], axis=1)
    p = 0.05 * r_hat + [0, 0, 0.02]
    nrm = 0.6 * r_hat - [0, 0, 0.8]
    return Grasp(p, nrm, mass=0.4)


def angle_vs_mu() -> None:
    """friction_angle_vs_mu.png: how far the optimum turns from ±ĝ*, and its cost, as μ falls."""
    grasp = rim_grasp()
    mus = np.linspace(0.15, 1.2, 22)
    angles, ratios = [], []
    for mu in mus:
        res = optimal_attitude_friction(grasp, float(mu), grid_points=120)
        if not res.friction.feasible:
            angles.append(np.nan)
            ratios.append(np.nan)
            continue
        c = abs(float(res.gravity_dir_O @ res.theorem_gravity_dir_O))
        angles.append(math.degrees(math.acos(min(1.0, c))))  # from the nearer of ±ĝ*
        ratios.append(res.cost / res.min_cost)
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.plot(mus, angles, "o-", label="angle from theorem (±ĝ*) [deg]")
    ax.set_xlabel("friction coefficient μ")
    ax.set_ylabel("angle [deg]")
    ax2 = ax.twinx()
    ax2.plot(mus, ratios, "s--", color="C1", label="cost / (m g)²/n")
    ax2.set_ylabel("cost ratio")
    ax.set_title("Optimal attitude under friction, 3 contacts under a rim")
    fig.legend(loc="upper right", bbox_to_anchor=(0.88, 0.88))
    fig.tight_layout()
    fig.savefig(OUT / "friction_angle_vs_mu.png", dpi=120)
    plt.close(fig)


def cost_over_circle() -> None:
    """friction_cost_circle.png: V over the circle of attitudes of a 2D grasp for several μ."""
    grasp = Grasp([[0.03, 0.01], [-0.035, 0.0], [0.005, -0.04]], [[1, 0], [-1, 0], [0, -1]], mass=0.3)
    th = np.linspace(-math.pi, math.pi, 721)
    dirs = np.stack([-np.sin(th), -np.cos(th)], axis=1)  # the paper's θ: clockwise from −y
    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.plot(
        np.degrees(th),
        [contact_force_cost(grasp, g) for g in dirs],
        "k-",
        label="frictionless (pull allowed)",
    )
    for mu in (1.0, 0.5, 0.3):
        cost = [solve_contact_forces(grasp, g, mu).cost for g in dirs]
        line = ax.plot(np.degrees(th), cost, label=f"μ = {mu}")
        res = optimal_attitude_friction(grasp, mu)
        t_opt = math.degrees(math.atan2(-res.gravity_dir_O[0], -res.gravity_dir_O[1]))
        ax.plot([t_opt], [res.cost], "o", color=line[0].get_color())
    ax.axhline(grasp.min_cost, color="gray", ls=":", label="(m g)²/n")
    ax.set_ylim(0, 6 * grasp.min_cost)
    ax.set_xlabel("θ [deg] (gravity clockwise from the object's −y)")
    ax.set_ylabel("Σ‖f‖² [N²]")
    ax.set_title("Contact-force cost over attitudes, 2D, 3 contacts (dots: optima)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "friction_cost_circle.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    angle_vs_mu()
    cost_over_circle()
    print("wrote", sorted(p.name for p in OUT.glob("friction_*.png")))
