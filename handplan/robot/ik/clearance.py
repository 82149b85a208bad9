"""Clearance: the signed distances of a configuration, hand against object and hand against itself.

Drake's signed distances of the model's SceneGraph, per configuration; a :class:`Clearance` keeps the
smallest distance of each kind of pair and the pair that attains it. The pairs are measured nearest first
by conservative box bounds (:mod:`~handplan.robot.ik._pair_bounds`) until no pair left can be nearer:
the same minima as one query of every pair (:func:`pair_distances`), which a model without bounds uses.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from handplan.robot.ik._pair_bounds import PairBounds
    from handplan.robot.ik.model import DrakeHandModel

__all__ = [
    "BOUND_MARGIN_M",
    "FLOOR_NAME",
    "OBJECT_NAME",
    "PENETRATION_TOLERANCE_M",
    "TIP_GAP_TOLERANCE_M",
    "Clearance",
    "measure_clearance",
    "pair_distances",
    "tip_gaps",
]

Array = NDArray[np.float64]

PENETRATION_TOLERANCE_M = 1e-3  # a verified configuration has no geometry deeper than this in another [m]
# ... and each contacting finger's own tip geometry is no farther than this from the object: the planned
# contact (the tip sphere, or a pad) must be where the finger's real geometry touches [m]
TIP_GAP_TOLERANCE_M = 1e-3
TIP_GAP_REPORT_M = 0.005  # tip-object pairs farther than this are not measured for the touch check [m]
REPORT_NEAR_DISTANCE_M = 0.02  # a report's distances: pairs nearer than this first, the rest if needed [m]
# A pair whose box bound is within this of the nearest distance found is still measured: covers the
# rounding of the boxes' kinematics and of Drake's distance (its convex-mesh distances are iterative) [m].
BOUND_MARGIN_M = 1e-5
OBJECT_NAME = "object"  # how a reason or a report names the object in a pair
FLOOR_NAME = "floor"  # ... and the floor a fixed base stands on (hand.floor)


@dataclass(frozen=True)
class Clearance:
    """Smallest signed distances of a configuration [m]: negative is penetration depth.

    Each minimum comes with the pair that attains it: link names, or a link and ``"object"``. A minimum
    is NaN (pair empty) when there is nothing to measure: no object geometry, or no checked hand pairs.

    Attributes:
        hand_object_m: over the hand geometry that does not touch the object (every link but the contact
            tips' geometry) against the object.
        hand_object_pair: (link, "object").
        tip_object_m: over the contact tips' geometry (each contacting finger's tip link, or the links
            welded to it when it has none) against the object: about 0 where a tip touches.
        tip_object_pair: (link, "object").
        hand_hand_m: over the checked pairs of hand geometries (see :class:`DrakeHandModel`).
        hand_hand_pair: (link, link).
        floor_m: over the moving hand geometry and the object against the floor a fixed base stands on
            (``hand.floor``; NaN without one, or when nothing is within the report's near distance).
        floor_pair: (link or "object", "floor").
    """

    hand_object_m: float = math.nan
    hand_object_pair: tuple[str, ...] = ()
    tip_object_m: float = math.nan
    tip_object_pair: tuple[str, ...] = ()
    hand_hand_m: float = math.nan
    hand_hand_pair: tuple[str, ...] = ()
    floor_m: float = math.nan
    floor_pair: tuple[str, ...] = ()

    @property
    def depth_m(self) -> float:
        """Deepest penetration over all measured pairs [m] (≤ 0 when nothing penetrates)."""
        d = [
            x
            for x in (self.hand_object_m, self.tip_object_m, self.hand_hand_m, self.floor_m)
            if not math.isnan(x)
        ]
        return -min(d, default=math.inf)

    @property
    def clean(self) -> bool:
        """No pair deeper than :data:`PENETRATION_TOLERANCE_M`."""
        return self.depth_m <= PENETRATION_TOLERANCE_M

    def describe(self) -> str:
        """The pairs deeper than the tolerance, deepest first, e.g. "link 'link_2.0' 12.4 mm inside the object"."""
        items = []
        for d, pair in (
            (self.hand_object_m, self.hand_object_pair),
            (self.tip_object_m, self.tip_object_pair),
            (self.hand_hand_m, self.hand_hand_pair),
            (self.floor_m, self.floor_pair),
        ):
            if not math.isnan(d) and -d > PENETRATION_TOLERANCE_M:
                a, b = pair
                if b == FLOOR_NAME:
                    who = "the object" if a == OBJECT_NAME else f"link {a!r}"
                    what = f"{who} {-d * 1e3:.1f} mm through the floor"
                elif b == OBJECT_NAME:
                    what = f"link {a!r} {-d * 1e3:.1f} mm inside the object"
                else:
                    what = f"links {a!r} and {b!r} {-d * 1e3:.1f} mm inside each other"
                items.append((d, what))
        return "; ".join(w for _, w in sorted(items))


def pair_distances(model: DrakeHandModel, q: Array, max_distance: float) -> list[tuple[Any, Any, float]]:
    """(geometry A, geometry B, signed distance [m]) of the unfiltered pairs closer than max_distance."""
    model.set_q(q)
    query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
    return [
        (p.id_A, p.id_B, float(p.distance))
        for p in query.ComputeSignedDistancePairwiseClosestPoints(max_distance)
    ]


def tip_gaps(
    model: DrakeHandModel, q: Array, fingers: Sequence[str], max_distance: float
) -> dict[str, float]:
    """Finger → the signed distance [m] from its own tip geometry to the object at q (inf beyond max_distance).

    Fingers without tip geometry of their own are left out.
    """
    obj = set(model.object_geometry_ids)
    owner = {g: f for f in fingers for g in model.tip_geometry[f]}
    out = {f: math.inf for f in fingers if model.tip_geometry[f]}
    for a, b, d in pair_distances(model, q, max_distance):
        f = owner.get(a) if b in obj else owner.get(b) if a in obj else None
        if f is not None:
            out[f] = min(out[f], d)
    return out


def measure_clearance(
    model: DrakeHandModel,
    q: Array,
    fingers: Sequence[str],
    max_distance: float = math.inf,
    bounds: PairBounds | None = None,
) -> Clearance:
    """Smallest signed distances at q [m]: hand–object, contact tips–object, hand–hand (checked pairs), floor.

    ``fingers`` are the contacting fingers, whose :attr:`~DrakeHandModel.tip_geometry` counts as the tips'.
    Pairs farther apart than ``max_distance`` [m] are not counted (a minimum over none is NaN): a check
    for penetration needs only ``max_distance = 0``. With the default (all pairs) the near pairs are
    searched first and the far ones only when a kind of pair has none near. Each minimum is Drake's signed
    distance of its pair; with the model's ``bounds`` the pairs that cannot attain one are left unmeasured
    (:func:`_closest_pairs`), without them every pair is read from one query.
    """
    tips = {g for f in fingers for g in model.tip_geometry[f]}
    # the kinds of pair the model has ("self" when hand pairs are checked; "tip" and "hand" with an object,
    # the latter when some hand geometry is no contact tip's; "floor" with one), and of those the kinds a
    # report needs even when far (the floor's only when near: what matters is whether it is crossed)
    kinds = {"self"} if model.checked_hand_pairs else set()
    if model.object_geometry_ids:
        kinds |= {"tip"} if tips else set()
        kinds |= {"hand"} if len(model.geometry_link) - len(model.object_geometry_ids) > len(tips) else set()
    expected = set(kinds)
    if model.floor_geometry_ids:
        kinds.add("floor")
    best = _closest_pairs(model, q, tips, min(max_distance, REPORT_NEAR_DISTANCE_M), len(kinds), bounds)
    if max_distance > REPORT_NEAR_DISTANCE_M and not expected <= best.keys():
        best = _closest_pairs(model, q, tips, max_distance, len(kinds), bounds)
    nothing = (math.nan, ())
    (ho, hop), (to, top), (hh, hhp), (fl, flp) = (
        best.get(k, nothing) for k in ("hand", "tip", "self", "floor")
    )
    return Clearance(ho, hop, to, top, hh, hhp, fl, flp)


def _closest_pairs(
    model: DrakeHandModel,
    q: Array,
    tips: set[Any],
    max_distance: float,
    n_kinds: int,
    bounds: PairBounds | None,
) -> dict[str, tuple[float, tuple[str, ...]]]:
    """Kind ("hand", "tip", "self" or "floor") -> (smallest signed distance [m], its pair) over the near pairs.

    Drake measures the pairs nearest first by their box ``bounds`` (:mod:`~handplan.robot.ik._pair_bounds`):
    a pair whose bound exceeds its kind's nearest distance found (by :data:`BOUND_MARGIN_M`) is not
    measured, and the search ends when no bound left can beat any kind's nearest, or exceeds
    ``max_distance``; of equally near pairs the one Drake's query of every pair lists first wins.
    ``n_kinds``: the kinds the model can have. Without bounds every pair is measured by that query
    (:func:`_all_pairs`).
    """
    if bounds is None:
        return _all_pairs(model, q, tips, max_distance, n_kinds)
    limit = max_distance + BOUND_MARGIN_M  # no pair bounded above this is near enough, or can beat a kind
    lb = bounds.lower_bounds(model, q, limit)
    lower, order = lb.tolist(), np.argsort(lb, kind="stable").tolist()
    model.set_q(q)
    query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
    best: dict[str, tuple[float, int, tuple[str, ...]]] = {}  # kind -> (distance, Drake's rank, pair)
    for k in order:
        if lower[k] > limit:
            break
        a, b = bounds.pairs[k]
        kind, pair = _kind(model, a, b, tips)
        found = best.get(kind)
        if found is not None and lower[k] > found[0] + BOUND_MARGIN_M:
            continue
        d = float(query.ComputeSignedDistancePairClosestPoints(a, b).distance)
        if d <= max_distance and (found is None or (d, k) < found[:2]):
            best[kind] = (d, k, pair)
            if len(best) == n_kinds:
                limit = min(max_distance, max(v[0] for v in best.values())) + BOUND_MARGIN_M
    return {kind: (d, pair) for kind, (d, _, pair) in best.items()}


def _all_pairs(
    model: DrakeHandModel, q: Array, tips: set[Any], max_distance: float, n_kinds: int
) -> dict[str, tuple[float, tuple[str, ...]]]:
    """:func:`_closest_pairs` from Drake's query of every pair nearer than ``max_distance``.

    The pairs are read nearest first (a stable sort, so of equally near pairs the first Drake lists wins)
    until ``n_kinds`` kinds have their nearest: a pair's geometry ids cost several times its distance to
    read from Drake, and most pairs are no kind's nearest.
    """
    model.set_q(q)
    query = model.scene_graph.get_query_output_port().Eval(model.sg_context)
    pairs = query.ComputeSignedDistancePairwiseClosestPoints(max_distance)
    d = [p.distance for p in pairs]
    best: dict[str, tuple[float, tuple[str, ...]]] = {}
    for i in sorted(range(len(d)), key=d.__getitem__):
        kind, pair = _kind(model, pairs[i].id_A, pairs[i].id_B, tips)
        if kind not in best:
            best[kind] = (float(d[i]), pair)
            if len(best) == n_kinds:
                break
    return best


def _kind(model: DrakeHandModel, a: Any, b: Any, tips: set[Any]) -> tuple[str, tuple[str, ...]]:
    """The kind of the pair of geometries a, b ("floor", "tip", "hand" or "self") and its names."""
    obj, floor = model.object_geometry_ids, model.floor_geometry_ids
    if a in floor or b in floor:
        return "floor", (model.geometry_link[b if a in floor else a], FLOOR_NAME)
    if a in obj or b in obj:
        h = b if a in obj else a
        return ("tip" if h in tips else "hand"), (model.geometry_link[h], OBJECT_NAME)
    return "self", (model.geometry_link[a], model.geometry_link[b])
