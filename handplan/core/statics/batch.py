"""The theorem and the minimum-norm forces for B grasps at once, on (B, n, d) arrays.

Invalid rows (non-finite, coincident or collinear contacts, a mass that is not positive, a direction two
contacts cannot balance) come back flagged or NaN instead of raising, so one bad grasp never stops a batch.
The three-contact 3D case, the grasp search's, has a chunked fast path with no (B, ...) temporaries.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core.statics._vectors import cross2, cross3
from handplan.core.statics.grasp import (
    COINCIDENT_TOL,
    DEFAULT_GRAVITY,
    DEGENERATE_TOL,
    EQUILIBRIUM_TOL,
    RANK_TOL,
    check_positive,
)
from handplan.errors import GraspError

__all__ = [
    "BATCH_CHUNK",
    "BatchAttitude",
    "contact_force_cost_batch",
    "min_norm_forces_batch",
    "optimal_attitude_batch",
]

Array = NDArray[np.float64]


def _batch_points(contacts: ArrayLike) -> Array:
    try:
        p = np.asarray(contacts, dtype=float)
    except (TypeError, ValueError):
        raise GraspError("contacts must be a (B, n, d) array of numbers") from None
    if p.ndim != 3 or p.shape[2] not in (2, 3) or p.shape[1] < 2:
        raise GraspError(f"contacts must have shape (B, n ≥ 2, 2 or 3) [m], got shape {p.shape}")
    return p


def _batch_second_moment(q: Array) -> Array:
    """(B, 3, 3) J = Σ(|q|² I − q qᵀ), or (B,) Σ|q|² in 2D."""
    sq = np.einsum("bnd,bnd->b", q, q)
    if q.shape[2] == 2:
        return sq
    J = -np.einsum("bni,bnj->bij", q, q)
    J[:, [0, 1, 2], [0, 1, 2]] += sq[:, None]
    return J


def _batch_prehensile(p: Array, q: Array, J: Array) -> Array:
    """(B,) True where the contacts are finite, distinct and (3D, n ≥ 3) not collinear."""
    finite = np.isfinite(p).all(axis=(1, 2))
    scale = np.maximum(np.abs(np.nan_to_num(p)).max(axis=(1, 2)), 1.0)
    if p.shape[2] == 2:
        ok = J > (COINCIDENT_TOL * scale) ** 2
    elif p.shape[1] == 2:
        d = q[:, 1] - q[:, 0]
        ok = np.einsum("bd,bd->b", d, d) > (COINCIDENT_TOL * scale) ** 2
    else:
        # Non-collinear ⇔ J positive definite; J's eigenvalues are sums of squared spreads, so compare
        # det J against (tr J / 2)³ with the squared relative rank tolerance.
        tr = np.trace(J, axis1=1, axis2=2)
        with np.errstate(invalid="ignore"):
            det = np.linalg.det(J)
        ok = (tr > (COINCIDENT_TOL * scale) ** 2) & (det > RANK_TOL**2 * (tr / 2.0) ** 3)
    return finite & ok


@dataclass(frozen=True)
class BatchAttitude:
    """Closed-form optima of B grasps at once (rows where ``prehensile`` is False are NaN).

    Attributes:
        gravity_dir_O: (B, d) unit gravity directions in each grasp's O.
        cost: (B,) V* = (m g)²/n [N²].
        degenerate: (B,) centroid at the COM (every attitude optimal; gravity_dir_O is then O's −z / −y).
        prehensile: (B,) the contacts form a valid grasp (finite, distinct, not collinear in 3D).
    """

    gravity_dir_O: Array
    cost: Array
    degenerate: NDArray[np.bool_]
    prehensile: NDArray[np.bool_]


BATCH_CHUNK = 8192  # grasps per chunk of the three-contact fast path: its work arrays stay in cache


def _batch_three_contacts(p: Array) -> tuple[Array, NDArray[np.bool_], NDArray[np.bool_]]:
    """The theorem for (B, 3, 3) contacts: gravity directions, prehensile and degenerate masks.

    Three contacts are prehensile when they are finite and not collinear: |a × b|² > tol² |a|² |b|² with
    a = p₁ − p₀, b = p₂ − p₀ (NaN and inf fail every comparison, so they are flagged too). The direction is
    −s/|s| with s = p₀ + p₁ + p₂ = 3c. Work is done in cache-sized chunks on preallocated buffers, with
    the nine coordinates as strided rows: one pass, no (B, ...) temporaries.
    """
    B = p.shape[0]
    g = np.empty((B, 3))
    ok = np.empty(B, dtype=bool)
    degenerate = np.empty(B, dtype=bool)
    w = np.empty((16, min(BATCH_CHUNK, B)))
    with np.errstate(all="ignore"):  # NaN/inf rows are flagged by the comparisons below
        _three_contact_chunks(p, g, ok, degenerate, w)
    degenerate &= ok
    return g, ok, degenerate


def _three_contact_chunks(
    p: Array, g: Array, ok: NDArray[np.bool_], degenerate: NDArray[np.bool_], w: Array
) -> None:
    B = p.shape[0]
    for start in range(0, B, BATCH_CHUNK):
        stop = min(start + BATCH_CHUNK, B)
        k = stop - start
        P = p[start:stop].reshape(k, 9).T  # (9, k) view: rows x0 y0 z0 x1 y1 z1 x2 y2 z2
        sx, sy, sz, ax, ay, az, bx, by, bz, cx, cy, cz, cc, aa, bb, t = (w[i, :k] for i in range(16))
        np.add(P[0], P[3], out=sx)
        sx += P[6]
        np.add(P[1], P[4], out=sy)
        sy += P[7]
        np.add(P[2], P[5], out=sz)
        sz += P[8]
        np.subtract(P[3], P[0], out=ax)
        np.subtract(P[4], P[1], out=ay)
        np.subtract(P[5], P[2], out=az)
        np.subtract(P[6], P[0], out=bx)
        np.subtract(P[7], P[1], out=by)
        np.subtract(P[8], P[2], out=bz)
        for out, u1, v2, u2, v1 in ((cx, ay, bz, az, by), (cy, az, bx, ax, bz), (cz, ax, by, ay, bx)):
            np.multiply(u1, v2, out=out)
            np.multiply(u2, v1, out=t)
            out -= t
        for out, (u, v, r) in ((cc, (cx, cy, cz)), (aa, (ax, ay, az)), (bb, (bx, by, bz))):
            np.multiply(u, u, out=out)
            np.multiply(v, v, out=t)
            out += t
            np.multiply(r, r, out=t)
            out += t
        np.add(aa, bb, out=t)
        t *= DEGENERATE_TOL**2  # |s|² at or below this: the centroid is at the COM
        aa *= bb
        aa *= RANK_TOL**2
        np.greater(cc, aa, out=ok[start:stop])
        np.multiply(sx, sx, out=cc)
        np.multiply(sy, sy, out=bb)
        cc += bb
        np.multiply(sz, sz, out=bb)
        cc += bb
        np.less_equal(cc, t, out=degenerate[start:stop])
        np.sqrt(cc, out=cc)
        np.divide(-1.0, cc, out=cc)
        G = g[start:stop]
        np.multiply(sx, cc, out=G[:, 0])
        np.multiply(sy, cc, out=G[:, 1])
        np.multiply(sz, cc, out=G[:, 2])


def optimal_attitude_batch(
    contacts: ArrayLike, mass: ArrayLike = 1.0, gravity: float = DEFAULT_GRAVITY
) -> BatchAttitude:
    """The theorem for B grasps at once.

    Args:
        contacts: (B, n, d) contact points [m], each grasp in its own O at its COM.
        mass: scalar or (B,) masses [kg].
        gravity: gravitational acceleration [m/s²].

    Returns:
        A :class:`BatchAttitude`; invalid grasps are flagged, not raised, so one bad row never stops a batch.
    """
    p = _batch_points(contacts)
    B, n, d = p.shape
    gravity = check_positive("gravity", gravity)
    m = np.broadcast_to(np.asarray(mass, dtype=float), (B,))
    if n == 3 and d == 3 and B > 0:
        g, ok, degenerate = _batch_three_contacts(np.ascontiguousarray(p))
        if m.ndim and m.strides[0] != 0:  # per-grasp masses
            ok &= np.isfinite(m) & (m > 0)
        elif not (math.isfinite(float(m[0])) and m[0] > 0):
            ok[:] = False
        fix = np.flatnonzero(degenerate)
        g[fix] = (0.0, 0.0, -1.0)
        cost = (m * gravity) ** 2 / n
        bad = np.flatnonzero(~ok)
        if bad.size:
            g[bad] = np.nan
            cost = cost.copy()
            cost[bad] = np.nan
        return BatchAttitude(g, cost, degenerate, ok)
    c = p.mean(axis=1)
    q = p - c[:, None, :]
    ok = _batch_prehensile(p, q, _batch_second_moment(q)) & np.isfinite(m) & (m > 0)
    norm = np.linalg.norm(c, axis=1)
    scale = np.abs(np.nan_to_num(p)).max(axis=(1, 2))
    degenerate = ok & (norm <= DEGENERATE_TOL * scale)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = -c / norm[:, None]
    g[degenerate] = 0.0
    g[degenerate, -1] = -1.0
    cost = (m * gravity) ** 2 / n
    g[~ok] = np.nan
    cost = np.where(ok, cost, np.nan)
    return BatchAttitude(g, cost, degenerate, ok)


def min_norm_forces_batch(
    contacts: ArrayLike, gravity_dirs: ArrayLike, mass: ArrayLike = 1.0, gravity: float = DEFAULT_GRAVITY
) -> Array:
    """Minimum-norm forces (B, n, d) [N] for B grasps (B, n, d) at gravity directions (B, d) in O.

    Rows whose contacts are not prehensile, whose direction is zero, or (two contacts in 3D) whose
    direction cannot be balanced are NaN.
    """
    p = _batch_points(contacts)
    B, n, d = p.shape
    g = np.asarray(gravity_dirs, dtype=float)
    if g.shape != (B, d):
        raise GraspError(f"gravity_dirs must have shape ({B}, {d}) to match contacts, got {g.shape}")
    gravity = check_positive("gravity", gravity)
    m = np.broadcast_to(np.asarray(mass, dtype=float), (B,))
    gn = np.linalg.norm(g, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        g = g / gn[:, None]
    F = -(m * gravity)[:, None] * g  # (B, d)
    c = p.mean(axis=1)
    q = p - c[:, None, :]
    J = _batch_second_moment(q)
    ok = _batch_prehensile(p, q, J) & (gn > 1e-12) & np.isfinite(gn) & np.isfinite(m) & (m > 0)
    if d == 2:
        with np.errstate(invalid="ignore", divide="ignore"):
            lam_tau = cross2(F, c) / J  # (B,) the moment multiplier λ_τ [N/m]: f_i = F/n + λ_τ ẑ × q_i
        perp = np.stack([-q[..., 1], q[..., 0]], axis=-1)
        f = F[:, None, :] / n + lam_tau[:, None, None] * perp
    else:
        t = cross3(F, c)
        if n == 2:
            u = q[:, 1] - q[:, 0]
            with np.errstate(invalid="ignore", divide="ignore"):
                u = u / np.linalg.norm(u, axis=1, keepdims=True)
            moment = np.einsum("bd,bd->b", t, u)
            scale = (m * gravity) * np.maximum(np.abs(np.nan_to_num(p)).max(axis=(1, 2)), COINCIDENT_TOL)
            ok &= np.abs(moment) <= EQUILIBRIUM_TOL * scale
            safe = np.where(ok[:, None, None], J, np.eye(3))
            lam_tau = np.einsum("bij,bj->bi", np.linalg.pinv(safe), t)
        else:
            safe = np.where(ok[:, None, None], J, np.eye(3))
            # asarray only narrows the type: solve's result is float64 already, so nothing is copied
            lam_tau = np.asarray(np.linalg.solve(safe, t[..., None])[..., 0], dtype=float)
        f = F[:, None, :] / n + cross3(lam_tau[:, None, :], q)  # λ_τ (B, 3), the moment multiplier [N/m]
    f[~ok] = np.nan
    return f


def contact_force_cost_batch(
    contacts: ArrayLike, gravity_dirs: ArrayLike, mass: ArrayLike = 1.0, gravity: float = DEFAULT_GRAVITY
) -> Array:
    """V (B,) [N²] of the minimum-norm forces of B grasps; NaN where no equilibrium exists."""
    f = min_norm_forces_batch(contacts, gravity_dirs, mass, gravity)
    return np.einsum("bnd,bnd->b", f, f)
