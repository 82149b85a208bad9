"""Statics of a grasped rigid object and the attitude that minimizes its contact forces.

The pure-numpy core of handplan: no Drake, Pinocchio or meshcat. Frames and signs (docs/conventions.md):
the object frame O has its origin at the centre of mass (COM); contact points ``p_OC`` and the gravity
direction ``g_O`` are expressed in O; ``f_O[i]`` is the force finger i applies *on* the object.

Equilibrium of the object under n point-contact forces and its weight m·g acting at the COM::

    Σ f_i = −m g ĝ          (forces)
    Σ p_i × f_i = 0          (moments about the COM)

Write c = (1/n) Σ p_i for the contact centroid, q_i = p_i − c, F = −m g ĝ and
J = Σ (|q_i|² I − q_i q_iᵀ) (the contacts' second moment about their centroid; a scalar Σ|q_i|² in 2D).
The minimum-norm solution (the pseudo-inverse solution of the paper, zero internal force) is::

    f_i = F/n + μ × q_i,   μ = J⁻¹ (F × c),   V = Σ|f_i|² = |F|²/n + (F × c)ᵀ J⁻¹ (F × c)

so V ≥ (m g)²/n, with equality exactly when ĝ ∥ c: gravity along the line through the COM and the
contact centroid, every contact carrying an equal share −m g ĝ / n (docs/theory.md derives this).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly as _readonly
from handplan.errors import GraspError

if TYPE_CHECKING:  # the friction solution's type only: statics never imports friction at run time
    from handplan.core.friction import FrictionSolution

__all__ = [
    "DEFAULT_GRAVITY",
    "AttitudeResult",
    "BatchAttitude",
    "Grasp",
    "contact_force_cost",
    "contact_force_cost_batch",
    "equilibrium_residual",
    "forces_in_cones",
    "forces_push",
    "grasp_matrix",
    "gravity_dir_from_angles",
    "min_norm_forces",
    "min_norm_forces_batch",
    "normal_forces",
    "theorem_attitude",
    "optimal_attitude_batch",
    "paper_angles",
    "rotation_gravity_down",
    "theorem_gravity_dir",
]

DEFAULT_GRAVITY = 9.81  # [m/s²]
UNIT_NORMAL_TOL = 1e-6  # allowed | ‖n‖ − 1 | for a contact normal [-]
RANK_TOL = 1e-9  # relative singular-value threshold for collinear / coincident contacts [-]
COINCIDENT_TOL = 1e-9  # contacts whose spread is below this are one point [m]
DEGENERATE_TOL = 1e-12  # a centroid closer to the COM than this (relative) makes every attitude optimal
EQUILIBRIUM_TOL = 1e-9  # relative moment about a two-contact line that still counts as balanced [-]
COLLINEAR_SCREEN = 1e-6  # e₂/tr² above this is certainly not collinear; below, the exact test decides [-]
FORCE_SIGN_TOL = 1e-9  # a normal force above −tol·m g still pushes; a cone is exceeded beyond tol·m g [-]

Array = NDArray[np.float64]


def _cross2(a: Array, b: Array) -> Array:
    """Z component of the cross product of 2D vectors (broadcasting over leading axes)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _frozen(a: Array) -> Array:
    """Mark an array this module just created read-only (no copy)."""
    a.setflags(write=False)
    return a


def _cross(a: Array, b: Array) -> Array:
    """Cross product of 3-vectors along the last axis (broadcasting); faster than np.cross for small arrays."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _check_positive(name: str, value: Any) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise GraspError(f"{name} must be a positive finite number, got {value!r}") from None
    if not math.isfinite(x) or x <= 0.0:
        raise GraspError(f"{name} must be a positive finite number, got {value!r}")
    return x


def _as_points(name: str, value: Any, dim: int | None = None) -> Array:
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise GraspError(f"{name} must be an (n, 2) or (n, 3) array of numbers, got {value!r}") from None
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise GraspError(f"{name} must have shape (n, 2) or (n, 3) [m], got shape {a.shape}")
    if dim is not None and a.shape[1] != dim:
        raise GraspError(f"{name} must have shape (n, {dim}) to match the contacts, got shape {a.shape}")
    bad = ~np.isfinite(a)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise GraspError(f"{name}[{i}][{j}] is {float(a[i, j])!r}; every coordinate must be a finite number")
    return a


@dataclass(frozen=True)
class Grasp:
    """A rigid object held by point contacts with friction, in the object frame O at the COM.

    Args:
        contacts: (n, 2) or (n, 3) contact points p_OC [m], expressed in O (origin at the COM).
        normals: optional (n, d) outward unit surface normals n_O at the contacts (needed for friction).
        mass: object mass [kg], positive.
        gravity: gravitational acceleration [m/s²], positive.

    Raises:
        GraspError: fewer than two contacts, coincident contacts, collinear contacts in 3D with n ≥ 3,
            non-finite numbers, wrong shapes, non-unit normals, or a mass or gravity that is not positive.
    """

    contacts: Array  # (n, d) [m]
    normals: Array | None = None  # (n, d), unit
    mass: float = 1.0  # [kg]
    gravity: float = DEFAULT_GRAVITY  # [m/s²]
    centroid: Array = field(init=False, repr=False)  # (d,) [m]
    second_moment: Array = field(init=False, repr=False)  # (3, 3) in 3D, (1, 1) in 2D [m²]
    rank_deficient: bool = field(init=False, repr=False)  # two contacts in 3D: the contact line is free
    degenerate: bool = field(init=False, repr=False)  # the contact centroid is at the COM

    if TYPE_CHECKING:  # pragma: no cover
        # The constructor takes anything array-like; __post_init__ stores validated read-only arrays.
        def __init__(
            self,
            contacts: ArrayLike,
            normals: ArrayLike | None = None,
            mass: float = 1.0,
            gravity: float = DEFAULT_GRAVITY,
        ) -> None: ...

    def __post_init__(self) -> None:
        p = _as_points("contacts", self.contacts)
        n, d = p.shape
        if n < 2:
            raise GraspError(
                f"a grasp needs at least 2 contacts, got {n}; accepted: n ≥ 2 in 2D, "
                "n = 2 or n ≥ 3 non-collinear in 3D"
            )
        normals = None
        if self.normals is not None:
            normals = _as_points("normals", self.normals, dim=d)
            if normals.shape[0] != n:
                raise GraspError(f"normals has {normals.shape[0]} rows but there are {n} contacts")
            lengths = np.linalg.norm(normals, axis=1)
            off = np.abs(lengths - 1.0) > UNIT_NORMAL_TOL
            if off.any():
                i = int(np.argmax(off))
                raise GraspError(
                    f"normals[{i}] has length {lengths[i]:.6g}; normals must be unit vectors "
                    f"(|‖n‖ − 1| ≤ {UNIT_NORMAL_TOL:g})"
                )
        mass = _check_positive("mass", self.mass)
        gravity = _check_positive("gravity", self.gravity)

        c = p.sum(axis=0) / n
        q = p - c
        S = q.T @ q  # (d, d) scatter of the contacts about their centroid [m²]
        spread2 = float(np.trace(S))  # Σ|q_i|², the sum of S's eigenvalues σ_k²
        scale = max(float(np.abs(p).max()), COINCIDENT_TOL)
        if spread2 <= (COINCIDENT_TOL * max(1.0, scale)) ** 2:
            raise GraspError(
                f"all {n} contacts coincide at {np.round(c, 9).tolist()} [m]; a grasp needs distinct contacts"
            )
        rank_deficient = False
        if d == 3:
            if n == 2:
                rank_deficient = True
            # Collinear ⇔ S has rank 1 ⇔ its second elementary symmetric function
            # e₂ = σ₁²σ₂² + σ₁²σ₃² + σ₂²σ₃² = Σ_{i<j} |q_i × q_j|² (Cauchy–Binet; no cancellation) vanishes
            # relative to tr² — e₂/tr² ≈ (σ₂/σ₁)².
            # The cheap form (tr² − ‖S‖²_F)/2 cancels badly near rank 1; use it only to skip the exact one.
            elif (
                0.5 * (spread2**2 - float((S * S).sum())) <= COLLINEAR_SCREEN * spread2**2
                and 0.5 * float((_cross(q[:, None, :], q[None, :, :]) ** 2).sum()) <= RANK_TOL**2 * spread2**2
            ):
                raise GraspError(
                    f"the {n} contacts {np.round(p, 6).tolist()} [m] are collinear; in 3D a grasp with n ≥ 3 "
                    "contacts needs non-collinear contacts (two contacts are accepted as a pinch)"
                )
            J = spread2 * np.eye(3) - S
        else:
            J = np.array([[spread2]])
        object.__setattr__(self, "contacts", _frozen(p))  # p and normals are fresh copies of the input
        object.__setattr__(self, "normals", None if normals is None else _frozen(normals))
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "gravity", gravity)
        object.__setattr__(self, "centroid", _frozen(c))
        object.__setattr__(self, "second_moment", _frozen(J))
        object.__setattr__(self, "rank_deficient", rank_deficient)
        # every attitude is equally good when the centroid is at the COM
        object.__setattr__(self, "degenerate", math.sqrt(float(c @ c)) <= DEGENERATE_TOL * scale)

    @property
    def n(self) -> int:
        """Number of contacts."""
        return int(self.contacts.shape[0])

    @property
    def dim(self) -> int:
        """Spatial dimension, 2 or 3."""
        return int(self.contacts.shape[1])

    @property
    def weight(self) -> float:
        """m·g [N]."""
        return self.mass * self.gravity

    @property
    def min_cost(self) -> float:
        """The least cost over all attitudes, V* = (m g)²/n [N²]."""
        return self.weight**2 / self.n

    def with_mass(self, mass: float) -> Grasp:
        """The same contacts and normals with another mass [kg]."""
        return Grasp(self.contacts, self.normals, mass, self.gravity)


def grasp_matrix(contacts: ArrayLike) -> Array:
    """The grasp matrix G mapping stacked contact forces to the wrench about the COM.

    Args:
        contacts: (n, d) contact points p_OC [m] in O.

    Returns:
        (3, 2n) in 2D — rows fx, fy, τz — or (6, 3n) in 3D — rows f, τ — with force i in columns
        d·i … d·i + d − 1, so that ``G @ f.ravel()`` is the net force and moment the contacts exert.
    """
    p = _as_points("contacts", contacts)
    n, d = p.shape
    if d == 2:
        G = np.zeros((3, 2 * n))
        G[0, 0::2] = 1.0
        G[1, 1::2] = 1.0
        G[2, 0::2] = -p[:, 1]
        G[2, 1::2] = p[:, 0]
        return G
    G = np.zeros((6, 3 * n))
    for i, (x, y, z) in enumerate(p):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = [[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]]
    return G


def _unit_gravity_dir(grasp: Grasp, gravity_dir: ArrayLike) -> Array:
    try:
        g = np.array(gravity_dir, dtype=float)
    except (TypeError, ValueError):
        raise GraspError(
            f"gravity_dir must be a vector of {grasp.dim} numbers, got {gravity_dir!r}"
        ) from None
    if g.shape != (grasp.dim,):
        raise GraspError(f"gravity_dir must have shape ({grasp.dim},) to match the contacts, got {g.shape}")
    if not np.isfinite(g).all():
        raise GraspError(f"gravity_dir must be finite, got {g.tolist()}")
    norm = float(np.linalg.norm(g))
    if norm <= 1e-12:
        raise GraspError(f"gravity_dir must be a nonzero direction, got {g.tolist()}")
    return g / norm


def _min_norm(grasp: Grasp, g: Array) -> tuple[Array, Array]:
    """Minimum-norm forces (n, d) and the multiplier μ for a unit gravity direction g (d,)."""
    F = -grasp.weight * g
    c, q, J = grasp.centroid, grasp.contacts - grasp.centroid, grasp.second_moment
    n = grasp.n
    if grasp.dim == 2:
        mu = _cross2(F, c) / J[0, 0]
        f = F / n + mu * np.stack([-q[:, 1], q[:, 0]], axis=1)
        return f, np.array([mu])
    t = _cross(F, c)
    if grasp.rank_deficient:
        # Two contacts: no force along the contact line can balance a moment about it.
        u = q[1] - q[0]
        u = u / np.linalg.norm(u)
        moment = float(t @ u)  # [N·m], gravity's moment about the contact line (up to sign)
        scale = grasp.weight * max(float(np.abs(grasp.contacts).max()), COINCIDENT_TOL)
        if abs(moment) > EQUILIBRIUM_TOL * scale:
            axis = np.cross(grasp.contacts[0], grasp.contacts[1])
            raise GraspError(
                f"gravity_dir {np.round(g, 9).tolist()} cannot be held by two contacts: gravity has a moment of "
                f"{abs(moment):.3g} N·m about the contact line; accepted: directions in the plane through the "
                f"COM and both contacts (perpendicular to {np.round(axis / np.linalg.norm(axis), 9).tolist()})"
            )
        mu = np.linalg.pinv(J) @ t
    else:
        mu = np.linalg.solve(J, t)
    return F / n + _cross(mu, q), mu


def min_norm_forces(grasp: Grasp, gravity_dir: ArrayLike) -> Array:
    """The least-norm contact forces that hold the object in static equilibrium.

    Args:
        grasp: the contacts, mass and gravity.
        gravity_dir: (d,) the direction gravity points, expressed in O (normalized here).

    Returns:
        (n, d) forces f_O [N] the fingers apply on the object: the pseudo-inverse solution with zero
        internal force.

    Raises:
        GraspError: a zero or non-finite gravity_dir of the wrong shape, or (two contacts in 3D) a direction
            in which gravity has a moment about the contact line, so no contact forces balance it.
    """
    f, _ = _min_norm(grasp, _unit_gravity_dir(grasp, gravity_dir))
    return _readonly(f)


def contact_force_cost(grasp: Grasp, gravity_dir: ArrayLike) -> float:
    """V = Σ‖f_i‖² [N²] of the minimum-norm forces at this gravity direction (in O)."""
    return float((min_norm_forces(grasp, gravity_dir) ** 2).sum())


def equilibrium_residual(grasp: Grasp, gravity_dir: ArrayLike, forces: ArrayLike) -> Array:
    """Net wrench [N; N·m] on the object from forces (n, d) and its weight; zero in equilibrium."""
    g = _unit_gravity_dir(grasp, gravity_dir)
    f = np.asarray(forces, dtype=float)
    w = grasp_matrix(grasp.contacts) @ f.ravel()
    w[: grasp.dim] += grasp.weight * g
    return w


def normal_forces(grasp: Grasp, forces: ArrayLike) -> Array | None:
    """f_n,i = −f_i·n_i [N] (n,): each force's component along the inward normal; None without normals."""
    if grasp.normals is None:
        return None
    f = np.asarray(forces, dtype=float)
    return _frozen(-np.einsum("ij,ij->i", f, grasp.normals))


def forces_push(grasp: Grasp, forces: ArrayLike) -> bool | None:
    """Whether every force (n, d) [N] on the object pushes: f_n,i = −f_i·n_i ≥ 0 for the outward normals n_i.

    A fingertip can only push. Rounding of FORCE_SIGN_TOL·m g is allowed. None when the grasp has no normals
    (the direction of a push is then unknown); False when a force is not finite.
    """
    fn = normal_forces(grasp, forces)
    if fn is None:
        return None
    return bool(np.all(fn >= -FORCE_SIGN_TOL * grasp.weight))


def forces_in_cones(grasp: Grasp, forces: ArrayLike, mu: float) -> bool | None:
    """Whether every force (n, d) [N] pushes and stays in its Coulomb cone, ‖f_t,i‖ ≤ μ f_n,i.

    f_t,i = f_i + f_n,i n_i is the tangential part. Rounding of FORCE_SIGN_TOL·m g is allowed; μ = 0 admits
    normal forces only. None when the grasp has no normals; False when a force is not finite.
    """
    fn = normal_forces(grasp, forces)
    if fn is None:
        return None
    assert grasp.normals is not None
    f = np.asarray(forces, dtype=float)
    ft = np.linalg.norm(f + fn[:, None] * grasp.normals, axis=1)
    tol = FORCE_SIGN_TOL * grasp.weight
    return bool(np.all(fn >= -tol) and np.all(ft <= float(mu) * np.maximum(fn, 0.0) + tol))


def rotation_gravity_down(g_O: ArrayLike, yaw: float = 0.0) -> Array:
    """A rotation R_WO under which the object-frame direction g_O points straight down in W.

    In 3D W has z up, so R_WO @ ĝ = (0, 0, −1); the rotation is the smallest one that does this, followed by
    ``yaw`` [rad] about W's z (any yaw is equally valid: the attitude fixes only the gravity direction).
    In 2D W has y up and R_WO @ ĝ = (0, −1).
    """
    g = np.asarray(g_O, dtype=float)
    g = g / math.sqrt(float(g @ g))
    if g.shape == (2,):
        # rotation by angle a with R @ g = (0, -1)
        a = math.atan2(-1.0, 0.0) - math.atan2(g[1], g[0])
        ca, sa = math.cos(a), math.sin(a)
        return _readonly([[ca, -sa], [sa, ca]])
    # Rodrigues' formula for the rotation taking g to d = (0, 0, −1): axis k = g × d / s, angle with
    # cos = g·d = −g_z and sin = s; written out in scalars (this runs once per plan, on 3-vectors).
    gx, gy, gz = float(g[0]), float(g[1]), float(g[2])
    vx, vy = -gy, gx  # g × d = (−g_y, g_x, 0)
    s = math.hypot(vx, vy)
    cth = -gz
    if s < 1e-12:
        R = np.eye(3) if cth > 0 else np.diag([1.0, -1.0, -1.0])
    else:
        kx, ky = vx / s, vy / s
        one_c = 1.0 - cth
        R = np.array(
            [
                [cth + kx * kx * one_c, kx * ky * one_c, ky * s],
                [kx * ky * one_c, cth + ky * ky * one_c, -kx * s],
                [-ky * s, kx * s, cth],
            ]
        )
    if yaw == 0.0:
        return _readonly(R)
    cy, sy = math.cos(yaw), math.sin(yaw)
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return _readonly(Rz @ R)


def paper_angles(g_O: ArrayLike) -> dict[str, float]:
    """The seed paper's angles [rad] of a gravity direction in O.

    2D: ``theta``, clockwise from O's −y axis, ĝ = (−sin θ, −cos θ).
    3D: ``phi`` the angle between ĝ and O's −Z axis and ``theta`` the azimuth of ĝ from X in the X–Y plane,
    ĝ = (sin φ cos θ, sin φ sin θ, −cos φ).
    """
    g = np.asarray(g_O, dtype=float)
    g = g / math.sqrt(float(g @ g))
    if g.shape == (2,):
        return {"theta": math.atan2(-g[0], -g[1])}
    # atan2 rather than acos(−g_z): accurate near φ = 0 and φ = π too
    return {"phi": math.atan2(math.hypot(g[0], g[1]), -g[2]), "theta": math.atan2(g[1], g[0])}


def gravity_dir_from_angles(**angles: float) -> Array:
    """The inverse of :func:`paper_angles`: ``theta`` (2D) or ``phi`` and ``theta`` (3D) [rad] → ĝ in O."""
    if set(angles) == {"theta"}:
        th = angles["theta"]
        return _readonly([-math.sin(th), -math.cos(th)])
    if set(angles) == {"phi", "theta"}:
        ph, th = angles["phi"], angles["theta"]
        return _readonly([math.sin(ph) * math.cos(th), math.sin(ph) * math.sin(th), -math.cos(ph)])
    raise GraspError(f"angles must be theta (2D) or phi and theta (3D), got {sorted(angles)}")


@dataclass(frozen=True)
class AttitudeResult:
    """The attitude of the object that minimizes its contact forces.

    Attributes:
        gravity_dir: (d,) unit direction gravity points at the optimum, in O.
        cost: V = Σ‖f_i‖² at the optimum [N²].
        forces: (n, d) contact forces f_O [N] on the object at the optimum.
        degenerate: True when every attitude is equally good (contact centroid at the COM).
        R_WO: (d, d) a rotation taking O to a world frame W with z up (y up in 2D) in which gravity points
            down; the yaw about W's vertical is free and chosen as the smallest rotation.
        angles: the paper's angles of gravity_dir [rad] (see :func:`paper_angles`).
        min_cost: the theorem's bound (m g)²/n [N²]; equals ``cost`` without friction.
        theorem_gravity_dir: (d,) the closed-form direction: from the contact centroid through the COM.
        mu: the friction coefficient used, or None for the theorem alone (pulling forces allowed).
        friction: the friction solution at the optimum (handplan.core.friction), or None.
        pushes: whether every force in ``forces`` pushes (has a non-negative component along the inward
            normal, f_i·n_i ≤ 0 for the outward n_i: :func:`forces_push`). For the theorem this is
            ĝ*·n_i ≥ 0 for every i: when it is False some finger would have to pull, which no fingertip
            can. None when the grasp has no normals (nothing says which way is in), or when no forces
            exist (an infeasible friction search).
    """

    gravity_dir_O: Array
    cost: float
    forces: Array
    degenerate: bool
    R_WO: Array
    angles: dict[str, float]
    min_cost: float
    theorem_gravity_dir_O: Array
    mu: float | None = None
    friction: FrictionSolution | None = None
    pushes: bool | None = None

    @property
    def angle_from_theorem_rad(self) -> float:
        """Angle [rad] between this optimum and the theorem's direction."""
        c = float(np.clip(self.gravity_dir_O @ self.theorem_gravity_dir_O, -1.0, 1.0))
        return math.acos(c)

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict of the result."""
        out: dict[str, Any] = {
            "gravity_dir_O": self.gravity_dir_O.tolist(),
            "cost_N2": self.cost,
            "min_cost_N2": self.min_cost,
            "forces_O": self.forces.tolist(),
            "degenerate": self.degenerate,
            "R_WO": self.R_WO.tolist(),
            "angles_rad": dict(self.angles),
            "theorem_gravity_dir_O": self.theorem_gravity_dir_O.tolist(),
            "angle_from_theorem_rad": self.angle_from_theorem_rad,
            "mu": self.mu,
            "pushes": self.pushes,
        }
        if self.friction is not None:
            out["friction"] = self.friction.to_dict()
        return out


def theorem_gravity_dir(grasp: Grasp) -> Array:
    """The closed-form optimum: the unit direction from the contact centroid through the COM, in O.

    V(ĝ) = V(−ĝ) without friction, so −ĝ is optimal too; this is the direction in which the contacts lie
    above the COM (the object hangs from them). For a degenerate grasp (centroid at the COM) every direction
    is optimal and O's −z (−y in 2D) is returned.
    """
    if grasp.degenerate:
        g = np.zeros(grasp.dim)
        g[-1] = -1.0
        return _readonly(g)
    c = grasp.centroid
    return _frozen(c * (-1.0 / math.sqrt(float(c @ c))))


def theorem_attitude(grasp: Grasp) -> AttitudeResult:
    """The theorem's attitude: the closed form for forces of any direction (pulling included, friction unbounded).

    Gravity points from the contact centroid through the COM, and V* = (m g)²/n. The result's ``pushes``
    says whether those forces push (it needs the grasp's normals). With friction cones and push-only fingers
    use :func:`handplan.core.attitude.optimal_attitude` with ``mu``, which starts from this answer.

    Returns:
        An :class:`AttitudeResult`.
    """
    g = theorem_gravity_dir(grasp)
    # At the theorem's direction every contact carries an equal share: f_i = −m g ĝ / n (docs/theory.md).
    f = np.empty((grasp.n, grasp.dim))
    f[:] = g * (-grasp.weight / grasp.n)
    f = _frozen(f)
    return AttitudeResult(
        gravity_dir_O=g,
        cost=float((f**2).sum()),
        forces=f,
        degenerate=grasp.degenerate,
        R_WO=rotation_gravity_down(g),
        angles=paper_angles(g),
        min_cost=grasp.min_cost,
        theorem_gravity_dir_O=g,
        pushes=forces_push(grasp, f),
    )


# ----------------------------------------------------------------------------------------------- batched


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
        gravity_dir: (B, d) unit gravity directions in each grasp's O.
        cost: (B,) V* = (m g)²/n [N²].
        degenerate: (B,) centroid at the COM (every attitude optimal; gravity_dir is then O's −z / −y).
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
    gravity = _check_positive("gravity", gravity)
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
    gravity = _check_positive("gravity", gravity)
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
            mu = _cross2(F, c) / J  # (B,)
        perp = np.stack([-q[..., 1], q[..., 0]], axis=-1)
        f = F[:, None, :] / n + mu[:, None, None] * perp
    else:
        t = _cross(F, c)
        if n == 2:
            u = q[:, 1] - q[:, 0]
            with np.errstate(invalid="ignore", divide="ignore"):
                u = u / np.linalg.norm(u, axis=1, keepdims=True)
            moment = np.einsum("bd,bd->b", t, u)
            scale = (m * gravity) * np.maximum(np.abs(np.nan_to_num(p)).max(axis=(1, 2)), COINCIDENT_TOL)
            ok &= np.abs(moment) <= EQUILIBRIUM_TOL * scale
            safe = np.where(ok[:, None, None], J, np.eye(3))
            mu = np.einsum("bij,bj->bi", np.linalg.pinv(safe), t)
        else:
            safe = np.where(ok[:, None, None], J, np.eye(3))
            # asarray only narrows the type: solve's result is float64 already, so nothing is copied
            mu = np.asarray(np.linalg.solve(safe, t[..., None])[..., 0], dtype=float)
        f = F[:, None, :] / n + _cross(mu[:, None, :], q)
    f[~ok] = np.nan
    return f


def contact_force_cost_batch(
    contacts: ArrayLike, gravity_dirs: ArrayLike, mass: ArrayLike = 1.0, gravity: float = DEFAULT_GRAVITY
) -> Array:
    """V (B,) [N²] of the minimum-norm forces of B grasps; NaN where no equilibrium exists."""
    f = min_norm_forces_batch(contacts, gravity_dirs, mass, gravity)
    return np.einsum("bnd,bnd->b", f, f)
