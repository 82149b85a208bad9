"""How the scene looks: its node paths, sizes and colours, and the torque-use colour scale.

Node paths are fixed (``/meshcat/handplan/...``, see :data:`NODES`) so tests and users can find them.
"""

from __future__ import annotations

import colorsys
import math
from collections.abc import Sequence

__all__ = ["MIN_ARROW_LENGTH", "NODES", "ROOT", "hex_color", "usage_color"]

ROOT = "handplan"  # every node of ours is under /meshcat/handplan
NODES = {
    "hand": f"{ROOT}/hand",  # Pinocchio's visuals under hand/visuals/<geometry name>
    "object": f"{ROOT}/object",
    "contacts": f"{ROOT}/contacts",  # contacts/<finger>
    "forces": f"{ROOT}/forces",  # forces/<finger>/{shaft,head}
    "weight": f"{ROOT}/weight",  # weight/{shaft,head}
    "gravity_line": f"{ROOT}/gravity_line",
    "cones": f"{ROOT}/friction_cones",  # friction_cones/<finger>
    "ground": f"{ROOT}/ground",
}

ARROW_SHAFT_RADIUS = 0.0015  # [m]
ARROW_HEAD_RADIUS = 0.004  # [m]
ARROW_HEAD_LENGTH = 0.012  # [m], at most half the arrow
MIN_ARROW_LENGTH = 1e-6  # [m] shorter arrows (zero forces) are not drawn
CONTACT_DOT_RADIUS = 0.003  # [m]
GRAVITY_LINE_RADIUS = 0.0008  # [m] drawn as a thin cylinder: WebGL lines are one pixel wide
GRAVITY_LINE_OVERHANG = 1.5  # the line reaches this many object bounding radii beyond COM and centroid
CONE_MIN_HEIGHT = 0.02  # [m] friction cones are as long as the longest arrow, at least this
GROUND_HALF_WIDTH = 0.3  # [m]
GROUND_CELL = 0.01  # [m]

OBJECT_COLOR = 0x6FA8DC
OBJECT_OPACITY = 0.45
CONTACT_COLOR = 0x111111
FORCE_COLOR = 0x1F5FD6
WEIGHT_COLOR = 0x8E24AA
GRAVITY_LINE_COLOR = 0x222222
CONE_COLOR = 0xFF9800
CONE_OPACITY = 0.25
GROUND_COLOR = 0x9E9E9E
UNKNOWN_USAGE_RGB = (0.6, 0.6, 0.6)  # links no limited joint moves
USAGE_GREEN_HUE = 1.0 / 3.0  # hue of usage 0 (green); usage 1 is hue 0 (red)


def usage_color(usage: float | None) -> tuple[float, float, float]:
    """RGB in [0, 1] for a torque use |τ|/limit: green at 0, yellow at 0.5, red at 1 and beyond.

    None, NaN or infinity (no limit) give grey.
    """
    if usage is None or not math.isfinite(usage):
        return UNKNOWN_USAGE_RGB
    u = min(max(float(usage), 0.0), 1.0)
    return colorsys.hsv_to_rgb(USAGE_GREEN_HUE * (1.0 - u), 0.85, 0.9)


def hex_color(rgb: Sequence[float]) -> int:
    """The 0xRRGGBB integer of an RGB colour in [0, 1] (clipped)."""
    r, g, b = (int(round(255 * min(max(c, 0.0), 1.0))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b
