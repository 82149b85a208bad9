"""A grasped rigid object: contacts (and normals) in the object frame O at the COM, validated once.

:class:`Grasp` is the input of every statics and friction computation; :func:`grasp_matrix` maps stacked
contact forces to the wrench about the COM; :func:`unit_gravity_dir` checks and normalizes a gravity
direction for a grasp. Frames and signs: docs/conventions.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly
from handplan.core.rotations import skew
from handplan.core.statics._vectors import cross3
from handplan.errors import GraspError

__all__ = [
    "COINCIDENT_TOL",
    "DEFAULT_GRAVITY",
    "DEGENERATE_TOL",
    "EQUILIBRIUM_TOL",
    "RANK_TOL",
    "Grasp",
    "check_positive",
    "grasp_matrix",
    "unit_gravity_dir",
]

DEFAULT_GRAVITY = 9.81  # [m/s²]
UNIT_NORMAL_TOL = 1e-6  # allowed | ‖n‖ − 1 | for a contact normal [-]
RANK_TOL = 1e-9  # relative singular-value threshold for collinear / coincident contacts [-]
COINCIDENT_TOL = 1e-9  # contacts whose spread is below this are one point [m]
DEGENERATE_TOL = 1e-12  # a centroid closer to the COM than this (relative) makes every attitude optimal
EQUILIBRIUM_TOL = 1e-9  # relative moment about a two-contact line that still counts as balanced [-]
COLLINEAR_SCREEN = 1e-6  # e₂/tr² above this is certainly not collinear; below, the exact test decides [-]

Array = NDArray[np.float64]


def check_positive(name: str, value: Any, unit: str = "") -> float:
    """``value`` as a float; GraspError naming ``name`` (and ``unit``) unless it is a positive finite number."""
    what = f"{name} must be a positive finite number{f' [{unit}]' if unit else ''}, got {value!r}"
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise GraspError(what) from None
    if not math.isfinite(x) or x <= 0.0:
        raise GraspError(what)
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
        mass = check_positive("mass", self.mass)
        gravity = check_positive("gravity", self.gravity)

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
                and 0.5 * float((cross3(q[:, None, :], q[None, :, :]) ** 2).sum()) <= RANK_TOL**2 * spread2**2
            ):
                raise GraspError(
                    f"the {n} contacts {np.round(p, 6).tolist()} [m] are collinear; in 3D a grasp with n ≥ 3 "
                    "contacts needs non-collinear contacts (two contacts are accepted as a pinch)"
                )
            J = spread2 * np.eye(3) - S
        else:
            J = np.array([[spread2]])
        object.__setattr__(
            self, "contacts", readonly(p, copy=False)
        )  # p and normals are fresh copies of the input
        object.__setattr__(self, "normals", None if normals is None else readonly(normals, copy=False))
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "gravity", gravity)
        object.__setattr__(self, "centroid", readonly(c, copy=False))
        object.__setattr__(self, "second_moment", readonly(J, copy=False))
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
    for i, p_i in enumerate(p):
        G[:3, 3 * i : 3 * i + 3] = np.eye(3)
        G[3:, 3 * i : 3 * i + 3] = skew(p_i)  # the moment p_i × f_i
    return G


def unit_gravity_dir(grasp: Grasp, gravity_dir: ArrayLike) -> Array:
    """The unit vector along gravity_dir (d,) in O; GraspError for a wrong shape, non-finite or zero vector."""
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
