"""The seed paper's case studies, reproduced by handplan, and its printed equations checked against its model.

S. Ito, Y. Mizukoshi, K. Ishihara, M. Sasaki, *Optimal Direction of Grasped Object Minimizing Contact
Forces*. The paper's model is handplan's frictionless statics (rigid object, point contacts, unlimited
friction, forces that may pull, O at the COM); docs/theory.md derives the closed form and lists the errata
that :func:`errata_checks` verifies here. ``handplan paper`` prints :func:`format_paper_table`.

Conventions as in handplan.core.statics: contacts p_OC [m] in a frame O at the COM, gravity direction ĝ in O,
forces [N] on the object, V = Σ‖f_i‖² [N²]. The paper's own F is the force the object exerts *on the
fingers* (−f) and its M is the weight m g ĝ, so its ``L F = M`` is our ``G f = −m g ĝ``; V is the same.
Its angles: 2D θ clockwise from −y, ĝ = (−sin θ, −cos θ); 3D ĝ = (sin φ cos θ, sin φ sin θ, −cos φ).

One concept a module:

- :mod:`~handplan.core.paper.cases` — the cases as data (:class:`PaperCase`), each solved by the closed form
  and numerically (:func:`solve_case`, :func:`paper_cases` → :class:`CaseResult`);
- :mod:`~handplan.core.paper.minimize` — the independent numerical minimum (a grid on the sphere or circle,
  then scipy Nelder–Mead) that checks the closed form;
- :mod:`~handplan.core.paper.formulas` — the paper's printed equations and their corrected forms;
- :mod:`~handplan.core.paper.checks` — :class:`ErratumCheck`, the ``@erratum`` registry, the comparisons;
- :mod:`~handplan.core.paper.planar_errata`, :mod:`~handplan.core.paper.spatial_errata` — one registered
  check per equation (group) of Sec. II and Sec. III;
- :mod:`~handplan.core.paper.errata` — :func:`errata_checks`: every registered check, in the paper's order;
- :mod:`~handplan.core.paper.table` — :func:`format_paper_table`.
"""

from __future__ import annotations

from handplan.core.paper.cases import (
    CM,
    PAPER_MASS,
    RECT_L1,
    RECT_L2,
    RECT_R1,
    RECT_R2,
    CaseResult,
    PaperCase,
    case_definitions,
    paper_cases,
    rectangle_contacts_fig1,
    solve_case,
)
from handplan.core.paper.checks import SAMPLE_ANGLES_3D, SAMPLE_THETA_2D, ErratumCheck
from handplan.core.paper.errata import errata_checks
from handplan.core.paper.formulas import (
    equilateral_v_corrected,
    equilateral_v_printed,
    isosceles_v_corrected,
    isosceles_v_printed,
    rectangle_grasp_matrix_corrected,
    rectangle_grasp_matrix_printed,
)
from handplan.core.paper.minimize import NumericalMinimum, numerical_minimum
from handplan.core.paper.table import format_paper_table

__all__ = [
    "CM",
    "PAPER_MASS",
    "RECT_L1",
    "RECT_L2",
    "RECT_R1",
    "RECT_R2",
    "SAMPLE_ANGLES_3D",
    "SAMPLE_THETA_2D",
    "CaseResult",
    "ErratumCheck",
    "NumericalMinimum",
    "PaperCase",
    "case_definitions",
    "equilateral_v_corrected",
    "equilateral_v_printed",
    "errata_checks",
    "format_paper_table",
    "isosceles_v_corrected",
    "isosceles_v_printed",
    "numerical_minimum",
    "paper_cases",
    "rectangle_contacts_fig1",
    "rectangle_grasp_matrix_corrected",
    "rectangle_grasp_matrix_printed",
    "solve_case",
]
