"""The numbers the report shows beyond the result's own: the cost over all attitudes, the contact forces' parts.

:func:`attitude_cost_map` evaluates the theorem's cost V (minimum-norm forces, unlimited friction) over a
grid of gravity directions; :func:`contact_table` splits each contact force into its normal push and
tangential part and the friction it needs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from handplan.core.statics import DEFAULT_GRAVITY, contact_force_cost_batch
from handplan.results import PlanResult

__all__ = ["CostMap", "attitude_cost_map", "contact_table", "grasp_arrays"]

MAP_AZIMUTH_STEPS = 181  # θ samples over [−π, π] (2° apart)
MAP_POLAR_STEPS = 91  # φ samples over [0, π] (2° apart)
CURVE_STEPS = 721  # θ samples of the 2D curve (0.5° apart)
NORMAL_FORCE_TOL = 1e-9  # [N] a normal force below this needs infinite friction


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


def grasp_arrays(result: PlanResult) -> tuple[np.ndarray, float]:
    """The result's contacts relative to the COM, (n, d) in O [m], and the object's mass [kg] (0 if none)."""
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
    p, mass = grasp_arrays(result)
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
