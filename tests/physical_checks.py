"""What an ok plan promises about its forces, checked from the result's own numbers (no handplan code).

Every ok :class:`~handplan.results.PlanResult` must describe forces a real hand can apply: each finger
pushes (non-negative component along the inward normal), stays inside its Coulomb cone and under its cap,
and together with the weight they hold the object still (net force and net moment about the COM zero, in
W where gravity is −z); and it keeps the margins it states (``margins``: each finger's least normal force,
friction within μ (1 − friction margin) of the shifted cone). Only the result's contacts_O, normals_O, com_O,
X_WO, forces_W, mu, margins and object mass are used.

conftest.py runs :func:`check_plan_forces` on every ok result that ``handplan.run.planner.plan`` returns
while the tests run, so a plan anywhere in the suite that breaks these promises fails its test.
"""

from __future__ import annotations

import numpy as np

GRAVITY = 9.81  # [m/s²], gravity along −z in W
FORCE_ABS_TOL = 1e-9  # [units of the weight m g] rounding allowed on a push or a cone
CONE_REL_TOL = 1e-6  # [-] relative slack on ‖f_t‖ ≤ μ f_n and on a cap
EQUILIBRIUM_TOL = 1e-6  # [units of m g, and of m g times the object's size for moments]


def normal_and_tangential_W(result) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    """Per contact: the normal force f_n = −f·n (n the outward normal in W) [N] and ‖f_t‖ [N]."""
    R_WO = np.asarray(result.X_WO, dtype=float)[:3, :3]
    n_W = np.asarray(result.normals_O, dtype=float) @ R_WO.T
    f_W = np.asarray(result.forces_W, dtype=float)
    fn = -np.einsum("ij,ij->i", f_W, n_W)
    ft = np.linalg.norm(f_W + fn[:, None] * n_W, axis=1)
    return fn, ft


def equilibrium_residual_W(result) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    """Net force ΣF + m g [N] and net moment about the COM Σ (p − c) × f [N·m] on the object, in W."""
    X_WO = np.asarray(result.X_WO, dtype=float)
    R_WO, p_WO = X_WO[:3, :3], X_WO[:3, 3]
    f_W = np.asarray(result.forces_W, dtype=float)
    p_WC = np.asarray(result.contacts_O, dtype=float) @ R_WO.T + p_WO
    p_Wcom = R_WO @ np.asarray(result.com_O, dtype=float) + p_WO
    weight_W = np.array([0.0, 0.0, -GRAVITY * float(result.object["mass"])])
    return f_W.sum(axis=0) + weight_W, np.cross(p_WC - p_Wcom, f_W).sum(axis=0)


def force_violations(result) -> list[str]:  # noqa: ANN001
    """What is physically wrong with an ok result's forces (empty when nothing is)."""
    problems = []
    W = GRAVITY * float(result.object["mass"])
    if result.mu is None or not np.isfinite(result.mu) or result.mu < 0:
        problems.append(f"an ok plan needs a finite friction coefficient, got mu = {result.mu!r}")
        return problems
    fn, ft = normal_and_tangential_W(result)
    for finger, a, b in zip(result.fingers, fn, ft, strict=True):
        if a < -FORCE_ABS_TOL * W:
            problems.append(f"{finger} pulls: normal force {a:.4g} N")
        if b > result.mu * max(a, 0.0) * (1.0 + CONE_REL_TOL) + FORCE_ABS_TOL * W:
            problems.append(f"{finger} leaves its cone: ‖f_t‖ = {b:.4g} N > μ f_n = {result.mu * a:.4g} N")
    margins = getattr(result, "margins", None)
    if margins:  # the margins it states: μ (1 − m) and each finger's least push, ‖f_t‖ ≤ μ_plan (f_n − f_min)
        mu_plan = result.mu * (1.0 - float(margins["friction"]))
        least = margins["min_normal_force_N"]
        for finger, a, b in zip(result.fingers, fn, ft, strict=True):
            lo = float(least[finger])
            if a < lo * (1.0 - CONE_REL_TOL) - FORCE_ABS_TOL * W:
                problems.append(f"{finger} pushes {a:.4g} N, below its least normal force {lo:.4g} N")
            if b > mu_plan * max(a - lo, 0.0) * (1.0 + CONE_REL_TOL) + FORCE_ABS_TOL * W:
                problems.append(
                    f"{finger} leaves its planning cone: ‖f_t‖ = {b:.4g} N > μ (1 − m)(f_n − f_min) = "
                    f"{mu_plan * (a - lo):.4g} N"
                )
    caps = (result.friction or {}).get("max_normal_force_N")
    if caps is not None:
        for finger, a, cap in zip(result.fingers, fn, caps, strict=True):
            if a > cap * (1.0 + CONE_REL_TOL):
                problems.append(f"{finger} exceeds its cap: normal force {a:.4g} N > {cap:.4g} N")
    force, moment = equilibrium_residual_W(result)
    size = float(np.abs(np.asarray(result.contacts_O, dtype=float) - np.asarray(result.com_O)).max())
    if np.linalg.norm(force) > EQUILIBRIUM_TOL * W:
        problems.append(f"net force on the object {force.tolist()} N is not zero")
    if np.linalg.norm(moment) > EQUILIBRIUM_TOL * W * size:
        problems.append(f"net moment about the COM {moment.tolist()} N·m is not zero")
    return problems


def check_plan_forces(result) -> None:  # noqa: ANN001
    """Raise AssertionError naming every broken promise of an ok result's forces; nothing if not ok."""
    if result.status != "ok":
        return
    problems = force_violations(result)
    assert not problems, f"an ok plan ({result.hand}, {list(result.fingers)}): " + "; ".join(problems)
