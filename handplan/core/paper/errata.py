"""The paper's printed equations checked against its own model: every registered check, in the paper's order.

The checks are small functions, one per equation or equation group, registered with
:func:`~handplan.core.paper.checks.erratum` in one module per section of the paper: Sec. II (planar) in
:mod:`~handplan.core.paper.planar_errata`, Sec. III-A/B (spatial) in
:mod:`~handplan.core.paper.spatial_errata`, the centroid on Z (62)–(76) in
:mod:`~handplan.core.paper.centroid_errata`. A new check is a new decorated function there; docs/theory.md
§6 lists what they find.
"""

from __future__ import annotations

from handplan.core.paper import centroid_errata, planar_errata, spatial_errata
from handplan.core.paper.checks import ErratumCheck, registered

__all__ = ["SECTIONS", "ErratumCheck", "errata_checks"]

# the paper's order: Sec. II, Sec. III-A and III-B, then the centroid on Z (62)–(76)
SECTIONS = (planar_errata.__name__, spatial_errata.__name__, centroid_errata.__name__)


def errata_checks() -> tuple[ErratumCheck, ...]:
    """Check the paper's printed equations against its own model, with numbers from handplan.

    Returns:
        One :class:`ErratumCheck` per equation checked, in the paper's order; ``is_erratum`` marks those
        printed wrong.
    """
    return tuple(check() for section in SECTIONS for check in registered(section))
