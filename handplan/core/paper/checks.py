"""One erratum check: the record, the registry its functions join, and the comparisons they share.

A check is a function of no arguments that returns an :class:`ErratumCheck`, decorated with
:func:`erratum`; :func:`~handplan.core.paper.errata.errata_checks` calls every registered check, section by
section. The comparisons: a printed value "matches" the model to FORMULA_RTOL, derivatives of the model
are central differences (FD_STEP), and formulas are sampled at SAMPLE_THETA_2D / SAMPLE_ANGLES_3D.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from handplan.core._arrays import readonly
from handplan.core.paper.minimize import CostFn, grasp_cost
from handplan.core.statics import Grasp, gravity_dir_from_angles, paper_angles

__all__ = [
    "FD_STEP",
    "FORMULA_RTOL",
    "SAMPLE_ANGLES_3D",
    "SAMPLE_THETA_2D",
    "STATIONARY_TOL",
    "ErratumCheck",
    "ErratumFn",
    "angles_cost",
    "compare",
    "erratum",
    "central_difference",
    "formula_cost",
    "matches",
    "registered",
]

Array = NDArray[np.float64]

FORMULA_RTOL = 1e-6  # a printed formula "matches" the model to this relative tolerance [-]
FD_STEP = 1e-6  # central-difference step for derivatives of V [rad]
STATIONARY_TOL = 1e-6  # |∇V| / (m g)² below this is a stationary point [1/rad]

# Sample attitudes at which printed formulas are compared with the model [rad]
SAMPLE_THETA_2D = (0.1, 0.45, 0.8, 1.2, 2.0, -0.7)
SAMPLE_ANGLES_3D = ((0.3, 0.7), (-1.0, 1.2), (2.0, 0.2), (-2.6, 0.45), (1.1, 1.4), (0.0, 0.9))  # (θ, φ)


@dataclass(frozen=True)
class ErratumCheck:
    """One printed equation of the paper compared with the paper's own model computed by handplan.

    Attributes:
        equation: the paper's equation number(s), e.g. "(47)".
        quantity: what is compared, with units.
        printed: the equation as printed.
        corrected: the corrected form (or "correct as printed").
        printed_value: the printed equation evaluated (at ``where``).
        model_value: the model's value (handplan statics; derivatives by central differences).
        corrected_value: the corrected form evaluated.
        printed_matches: the printed value equals the model's (FORMULA_RTOL).
        corrected_matches: the corrected value equals the model's.
        where: the sample points.
        note: what the discrepancy is and what follows from it.
    """

    equation: str
    quantity: str
    printed: str
    corrected: str
    printed_value: Array
    model_value: Array
    corrected_value: Array
    printed_matches: bool
    corrected_matches: bool
    where: str
    note: str

    @property
    def is_erratum(self) -> bool:
        """The printed equation disagrees with the paper's own model."""
        return not self.printed_matches


ErratumFn = Callable[[], ErratumCheck]

_REGISTRY: dict[str, list[ErratumFn]] = {}  # module name -> its checks, in definition order


def erratum(fn: ErratumFn) -> ErratumFn:
    """Register ``fn`` (no arguments → its :class:`ErratumCheck`) as a check of its module's section."""
    _REGISTRY.setdefault(fn.__module__, []).append(fn)
    return fn


def registered(module: str) -> tuple[ErratumFn, ...]:
    """The checks registered by the module named ``module``, in the order it defines them."""
    return tuple(_REGISTRY.get(module, ()))


def matches(a: ArrayLike, b: ArrayLike, scale: float) -> bool:
    """Whether a and b have one shape and agree to FORMULA_RTOL, relative and absolute (× ``scale``, their unit)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.allclose(a, b, rtol=FORMULA_RTOL, atol=FORMULA_RTOL * scale))


def compare(
    equation: str,
    quantity: str,
    printed: str,
    corrected: str,
    pv: ArrayLike,
    mv: ArrayLike,
    cv: ArrayLike,
    scale: float,
    where: str,
    note: str,
) -> ErratumCheck:
    """The :class:`ErratumCheck` of printed, model and corrected values ``pv``, ``mv``, ``cv``.

    ``scale`` is the size of the values (their unit: (M g)², M g, a length, 1) for the absolute tolerance.
    """
    return ErratumCheck(
        equation,
        quantity,
        printed,
        corrected,
        readonly(pv),
        readonly(mv),
        readonly(cv),
        matches(pv, mv, scale),
        matches(cv, mv, scale),
        where,
        note,
    )


def angles_cost(grasp: Grasp) -> Callable[[float, float], float]:
    """V(θ, φ) [N²] of the model at the paper's 3D angles."""
    cost = grasp_cost(grasp)
    return lambda th, ph: float(cost(np.asarray(gravity_dir_from_angles(phi=ph, theta=th))[None, :])[0])


def central_difference(f: Callable[[float, float], float], th: float, ph: float) -> tuple[float, float]:
    """(∂f/∂θ, ∂f/∂φ) at (θ, φ) by central differences of step FD_STEP [rad]."""
    h = FD_STEP
    return ((f(th + h, ph) - f(th - h, ph)) / (2 * h), (f(th, ph + h) - f(th, ph - h)) / (2 * h))


def formula_cost(fn: Callable[[float, float, float], float], weight: float) -> CostFn:
    """Wrap a printed 3D formula V(θ, φ) as a cost over unit directions (angles by the paper's definition)."""

    def cost(G: Array) -> Array:
        out = np.empty(G.shape[0])
        for i, g in enumerate(G):
            a = paper_angles(g)
            out[i] = fn(a["theta"], a["phi"], weight)
        return out

    return cost
