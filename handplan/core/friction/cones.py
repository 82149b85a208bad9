"""Coulomb friction cones at the contacts, in contact coordinates: the public cone API of handplan.

A finger at contact i pushes with f_i; with n_i the OUTWARD unit normal its normal part is f_n,i = −f_i·n_i
and its friction (tangential) part f_t,i = f_i + f_n,i n_i. The cone of friction coefficient μ ≥ 0 is
‖f_t,i‖ ≤ μ f_n,i with f_n,i ≥ 0 (μ = 0: normal forces only); an optional cap adds f_n,i ≤ f_max,i [N].

A least normal force f_min,i ≥ 0 [N] (a planning margin: no idle finger) shifts cone i along the push
direction: f_i − f_min,i (−n_i) ∈ K_μ, i.e. ‖f_t,i‖ ≤ μ (f_n,i − f_min,i). Every force of the shifted cone
pushes with at least f_min,i and keeps its friction inside the unshifted cone with slack μ f_min,i.

Contact coordinates. The frame R_i (d, d) of contact i has the push direction −n_i as its first column and
tangent directions after it; x_i = R_iᵀ f_i / (m g) = (s, t) is the force in units of the weight, s the
normal part and t the tangential one, so the cone is {(s, t): ‖t‖ ≤ μ s} and the cap s ≤ f_max,i / (m g).
Equilibrium about the COM at gravity direction ĝ is then A x = b(ĝ) with b = [−ĝ; 0] and the moment rows
divided by a length L (the largest contact distance from the COM): :class:`ConeProblem` holds R, A and b.

Projection onto the cone (what the dual Newton kernels evaluate, per contact, in plain floats): for
v = (s, t), inside the cone Π(v) = v (Jacobian I); in the polar cone (μ‖t‖ ≤ −s) Π(v) = 0; otherwise v
goes onto the boundary ray through t, Π(v) = α (1, μ û) with α = (s + μ‖t‖)/(1 + μ²), û = t/‖t‖, and Jacobian
(1/(1+μ²)) (1, μû)(1, μû)ᵀ + (αμ/‖t‖) [0, 0; 0, I − ûûᵀ]. If that exceeds the cap, the projection is onto
the disk s = cap, ‖t‖ ≤ μ cap: the projection onto the intersection of a convex set with a half-space lies
on the half-space's boundary whenever the projection onto the set alone violates it. The shifted cone
a + K (a = (lo_i, 0), lo_i = f_min,i / (m g)) projects as Π_{a+K}(v) = a + Π_K(v − a), with the same
Jacobian; with a cap, K is capped at cap_i − lo_i.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from handplan.core.friction._compiled import kernels
from handplan.core.statics import EQUILIBRIUM_TOL, Grasp
from handplan.errors import GraspError

__all__ = [
    "NORMAL_SIDE_TOL",
    "ConeProblem",
    "check_caps",
    "check_least",
    "check_mu",
    "check_normals",
    "describe_caps",
    "describe_mu",
    "unbalanced_reason",
]

NORMAL_SIDE_TOL = 1e-9  # relative: a contact with n_i·p_i < −tol·max‖p‖ has a normal pointing into the object

Array = NDArray[np.float64]

NO_CAPS = np.zeros(0)  # the kernels' "no caps" (a (0,) array)


# ------------------------------------------------------------------------------------------ validation


def check_mu(mu: Any) -> float:
    """The friction coefficient μ as a float; GraspError unless it is finite and ≥ 0 (0 = frictionless)."""
    try:
        x = float(mu)
    except (TypeError, ValueError):
        raise GraspError(f"mu must be a finite number ≥ 0 (0 = frictionless), got {mu!r}") from None
    if not math.isfinite(x) or x < 0.0:
        raise GraspError(f"mu must be a finite number ≥ 0 (0 = frictionless), got {mu!r}")
    return x


def check_normals(grasp: Grasp) -> Array:
    """The grasp's outward unit normals (n, d); GraspError when it has none or one points into the object.

    Outward means n_i·p_i ≥ 0 (up to NORMAL_SIDE_TOL·max‖p‖), as every normal of a convex object about its COM.
    """
    if grasp.normals is None:
        raise GraspError(
            "friction needs the contact normals: build the Grasp with normals=(n, d) outward unit normals"
        )
    p, nrm = grasp.contacts, grasp.normals
    side = np.einsum("ij,ij->i", nrm, p)  # n_i·p_i [m]
    tol = NORMAL_SIDE_TOL * float(np.abs(p).max())
    bad = side < -tol
    if bad.any():
        i = int(np.argmax(bad))
        raise GraspError(
            f"normals[{i}] = {np.round(nrm[i], 6).tolist()} points into the object: n·p = {side[i]:.3g} m "
            f"at contact {i} {np.round(p[i], 6).tolist()} [m]; normals must point outward, away from the "
            "COM (n_i·p_i ≥ 0 for a convex object)"
        )
    return nrm


def check_caps(max_normal_force: Any, n: int) -> Array | None:
    """Caps on the normal forces as (n,) [N] (a scalar applies to every contact), or None for no caps.

    Raises:
        GraspError: a cap that is not a positive finite force, or a shape other than () or (n,).
    """
    if max_normal_force is None:
        return None
    try:
        c = np.array(max_normal_force, dtype=float)
    except (TypeError, ValueError):
        raise GraspError(
            f"max_normal_force must be a positive number or ({n},) positive numbers [N], "
            f"got {max_normal_force!r}"
        ) from None
    if c.ndim == 0:
        c = np.full(n, float(c))
    if c.shape != (n,):
        raise GraspError(f"max_normal_force must be a scalar or have shape ({n},) [N], got shape {c.shape}")
    bad = ~(np.isfinite(c) & (c > 0.0))
    if bad.any():
        i = int(np.argmax(bad))
        raise GraspError(f"max_normal_force[{i}] is {c[i]!r}; every cap must be a positive finite force [N]")
    return c


def check_least(min_normal_force: Any, n: int, caps: Array | None = None) -> Array | None:
    """Least normal forces as (n,) [N] (a scalar applies to every contact), or None for none (all zero).

    Raises:
        GraspError: a value that is not a finite force ≥ 0, a shape other than () or (n,), or a least force
            at or above that contact's cap (no force would be left inside the cone).
    """
    if min_normal_force is None:
        return None
    try:
        lo = np.array(min_normal_force, dtype=float)
    except (TypeError, ValueError):
        raise GraspError(
            f"min_normal_force must be a number ≥ 0 or ({n},) numbers ≥ 0 [N], got {min_normal_force!r}"
        ) from None
    if lo.ndim == 0:
        lo = np.full(n, float(lo))
    if lo.shape != (n,):
        raise GraspError(f"min_normal_force must be a scalar or have shape ({n},) [N], got shape {lo.shape}")
    bad = ~(np.isfinite(lo) & (lo >= 0.0))
    if bad.any():
        i = int(np.argmax(bad))
        raise GraspError(
            f"min_normal_force[{i}] is {lo[i]!r}; every least normal force must be finite and ≥ 0 [N]"
        )
    if caps is not None and np.any(lo >= caps):
        i = int(np.argmax(lo >= caps))
        raise GraspError(
            f"min_normal_force[{i}] = {lo[i]:.4g} N is not below max_normal_force[{i}] = {caps[i]:.4g} N: "
            "the least normal force must be below the cap"
        )
    if not lo.any():
        return None
    return lo


# ------------------------------------------------------------------------------------------ the problem


@dataclass(frozen=True)
class ConeProblem:
    """One grasp's contact forces in contact coordinates: A x = b(ĝ), x_i = R_iᵀ f_i / (m g) in cone i.

    Built once per grasp (:meth:`build`) and solved at many gravity directions (:meth:`rhs`). x_i = (s, t)
    as in the module docstring; with caps, s_i ≤ caps_arr[i]; with least normal forces, ‖t_i‖ ≤ μ (s_i −
    lo_arr[i]).

    Attributes:
        grasp: the grasp (contacts, outward normals, mass, gravity).
        mu: the friction coefficient.
        caps: (n,) caps on the normal forces [N], or None.
        R: (n, d, d) contact frames: columns −n_i, then the tangents (t₂ = n_i × t₁ in 3D).
        A: (m, n·d) the scaled grasp matrix in contact coordinates, m = 3 (2D) or 6 (3D): rows force, then
            moment / L.
        A3: (n, m, d) the same, one block per contact (the kernels' form).
        AAt_inv: (m, m) (A Aᵀ)⁺.
        null_y: (m,) unit vector with Aᵀy = 0 (two contacts in 3D: the moment about the contact line no
            contact force makes), else None.
        caps_scaled: caps / (m g) as a list, or None.
        length: L [m], the moment scale: the largest contact distance from the COM.
        wdim: m, the wrench dimension.
        caps_arr: (n,) caps / (m g), or (0,) without caps (the kernels' form).
        y_arr: (m,) null_y, or zeros.
        least: (n,) least normal forces [N] (the shifted cones), or None.
        lo_arr: (n,) least / (m g), or (0,) without (the kernels' form).
    """

    grasp: Grasp
    mu: float
    caps: Array | None
    R: Array
    A: Array
    A3: Array
    AAt_inv: Array
    null_y: Array | None
    caps_scaled: list[float] | None
    length: float
    wdim: int
    caps_arr: Array
    y_arr: Array
    least: Array | None = None
    lo_arr: Array = field(default_factory=lambda: NO_CAPS)

    @property
    def bounded(self) -> bool:
        """True with caps or least normal forces: the cost is then not homogeneous in the weight."""
        return self.caps is not None or self.least is not None

    @staticmethod
    def build(grasp: Grasp, mu: float, caps: Array | None, least: Array | None = None) -> ConeProblem:
        """The problem of ``grasp`` with friction ``mu``, optional caps (n,) and least normal forces (n,) [N].

        ``caps`` and ``least`` are checked by :func:`check_caps` and :func:`check_least`.

        Raises:
            GraspError: the grasp has no normals, or one points into the object.
        """
        normals = check_normals(grasp)
        n, d = grasp.n, grasp.dim
        R, A3, AAt_inv, y_arr, length = kernels().build(grasp.contacts, normals, grasp.rank_deficient)
        m = A3.shape[1]
        A = A3.transpose(1, 0, 2).reshape(m, n * d)  # (m, n·d)
        null_y = y_arr if grasp.rank_deficient else None
        caps_arr = NO_CAPS if caps is None else caps / grasp.weight
        caps_scaled = None if caps is None else caps_arr.tolist()
        lo_arr = NO_CAPS if least is None else least / grasp.weight
        return ConeProblem(
            grasp, mu, caps, R, A, A3, AAt_inv, null_y, caps_scaled, length, m, caps_arr, y_arr, least, lo_arr
        )

    def rhs(self, g: Array) -> tuple[Array, str | None]:
        """The scaled right-hand side b (m,) for unit gravity direction g (d,), or a reason it cannot be balanced.

        Two contacts in 3D balance only directions in the plane through the COM and both contacts: elsewhere
        the reason says so (and b is returned unprojected).
        """
        b = np.zeros(self.wdim)
        b[: self.grasp.dim] = -g
        if self.null_y is not None:
            moment = float(b @ self.null_y)
            if abs(moment) > EQUILIBRIUM_TOL:
                return b, unbalanced_reason(self.grasp, g, moment)
            b -= moment * self.null_y
        return b, None


# ------------------------------------------------------------------------------------------ reasons


def unbalanced_reason(grasp: Grasp, g: Array, moment: float) -> str:
    """Why two contacts cannot hold gravity direction g: its moment about the contact line (units of m g·L).

    On Python floats (a pinch's disturbance check names ~24 of its 26 pushes so: numpy's cross, norm and
    round on 3-vectors took ~60 µs a reason, 12 % of a Panda search).
    """
    (ax, ay, az), (bx, by, bz) = grasp.contacts[0].tolist(), grasp.contacts[1].tolist()
    axis = (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)
    size = max(math.sqrt(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2), 1e-300)
    axis_txt = [round(a / size, 6) + 0.0 for a in axis]  # + 0.0: no "-0.0"
    g_txt = [round(x, 6) + 0.0 for x in np.asarray(g, dtype=float).tolist()]
    return (
        f"two contacts cannot hold gravity_dir {g_txt}: gravity has a moment "
        f"about the contact line ({abs(moment):.3g} in units of m g·L); only directions "
        f"perpendicular to {axis_txt} can be balanced"
    )


def describe_caps(caps: Array | None) -> str:
    """The caps as a reason names them: "max_normal_force 0.01 N" (or one value per contact); "" for None."""
    if caps is None:
        return ""
    if np.all(caps == caps[0]):
        return f"max_normal_force {caps[0]:.4g} N"
    return "max_normal_force [" + ", ".join(f"{c:.4g}" for c in caps) + "] N"


def describe_least(least: Array | None) -> str:
    """Least normal forces as a reason names them: "min_normal_force 0.2 N" (or per contact); "" for None."""
    if least is None:
        return ""
    if np.all(least == least[0]):
        return f"min_normal_force {least[0]:.4g} N"
    return "min_normal_force [" + ", ".join(f"{c:.4g}" for c in least) + "] N"


def describe_mu(mu: float) -> str:
    """μ as a reason names it: "mu = 0.5", or "mu = 0 (frictionless: normal forces only)"."""
    return "mu = 0 (frictionless: normal forces only)" if mu == 0.0 else f"mu = {mu:g}"
