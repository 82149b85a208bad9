"""The scene and the report in a real browser: headless Chromium draws the hand and logs no errors.

Playwright drives the system's Chromium (tests/browser_pages.py); with none found these tests skip, and
under CI they fail.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from browser_pages import chromium_or_skip, launch, render
from viewer_results import allegro_box_result

from handplan.review.report import write_report
from handplan.review.scene import write_scene_html

pytestmark = pytest.mark.slow
SIZE = (960, 640)
DIFF_LEVEL = 40  # a pixel differs when a channel differs by more than this [0–255]
HAND_HEIGHT_SHARE = 0.6  # the hand's picture spans at least this share of the scene's height [-]


def _png_rgb(path: Path) -> np.ndarray:
    from PIL import Image  # Pillow comes with meshcat

    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _centre(img: np.ndarray) -> np.ndarray:
    h, w, _ = img.shape
    return img[h // 4 : 3 * h // 4, w // 4 : 3 * w // 4].astype(int)


@pytest.fixture(scope="module")
def browser():
    with launch(chromium_or_skip()) as b:
        yield b


@pytest.fixture(scope="module")
def pages(tmp_path_factory):
    d = tmp_path_factory.mktemp("pages")
    r = allegro_box_result()
    return {
        "full": write_scene_html(r, d / "scene.html"),
        "no_hand": write_scene_html(r, d / "no_hand.html", show_hand=False),
        "report": write_report(r, d / "report.html"),
        "dir": d,
    }


@pytest.fixture(scope="module")
def renders(browser, pages):
    d = pages["dir"]
    return render(browser, pages["full"], d / "full.png", size=SIZE), render(
        browser, pages["no_hand"], d / "bare.png", size=SIZE
    )


def test_scene_draws_the_hand_and_logs_no_errors(renders):
    full, bare = renders
    assert full.errors == [] and bare.errors == [], full.errors + bare.errors
    a, b = _centre(_png_rgb(full.png)), _centre(_png_rgb(bare.png))
    differs = (np.abs(a - b) > DIFF_LEVEL).any(axis=-1)
    assert differs.mean() > 0.03, f"only {differs.mean():.2%} of the centre changed with the hand drawn"

    # the hand's links are torque-coloured (green → red); the bare scene has almost no such pixels
    def coloured(img):
        g, bl = img[..., 1], img[..., 2]
        return ((g > bl + 60) & (g > 100)).mean()

    assert coloured(a) > 0.01 > coloured(b) + 0.005


def test_report_renders_without_errors(browser, pages):
    run = render(browser, pages["report"], pages["dir"] / "report.png", size=(1280, 2400))
    assert run.errors == [], run.errors
    assert run.title.startswith("handplan report")
    img = _png_rgb(run.png)
    assert (np.abs(img.astype(int) - 255) > DIFF_LEVEL).any(axis=-1).mean() > 0.05  # not a blank page


def test_console_errors_are_caught(browser, tmp_path):
    """What the pages' tests rely on: a console error, an uncaught exception and a failed load are errors."""
    page = tmp_path / "bad.html"
    page.write_text(
        "<html><body><img src='missing.png'>"
        "<script>console.error('boom'); undefinedFunction();</script></body></html>"
    )
    run = render(browser, page, settle_ms=200)
    texts = [m.text for m in run.errors]
    assert any("boom" in t for t in texts), texts
    assert any("undefinedFunction" in t for t in texts), texts
    assert any("missing.png" in t for t in texts), texts


def test_the_scene_opens_with_the_hand_filling_the_view(renders):
    """Issue 12: the picture opens on the grasp, not on the floor with the hand small in the middle.

    Both pages frame the same (the framing does not depend on show_hand), so the pixels that differ are
    the hand's picture: it spans most of the picture's height.
    """
    full, bare = renders
    differs = (np.abs(_png_rgb(full.png).astype(int) - _png_rgb(bare.png).astype(int)) > DIFF_LEVEL).any(
        axis=-1
    )
    rows = np.flatnonzero(differs.any(axis=1))
    span = (rows.max() - rows.min() + 1) / differs.shape[0]
    assert span >= HAND_HEIGHT_SHARE, f"the hand spans {span:.0%} of the picture's height"


DROP_FRACTION = (
    0.1  # of the friction the pinch's forces need: far below it, the box falls out (test_simulate)
)
ANIMATION_SETTLE_MS = 1500  # into the 3 s animation: the box has fallen ≥ 10 cm by then [ms]
MOVED_SHARE = 0.01  # of the centre crop's pixels that must differ once the box has left it [-]


def test_the_simulation_plays_in_the_scene_with_no_console_errors(browser, tmp_path):
    """A pinch simulated at a tenth of the friction its forces need drops the box: the animated scene, 1.5 s after it
    loads, no longer shows the box where the static scene draws it, and neither page logs an error."""
    import dataclasses

    from viewer_results import panda_pinch_result

    from handplan.physics import simulate
    from handplan.review.scene import scene_commands

    result = panda_pinch_result()
    need = max(result.friction["friction_use"]) * result.margins["mu_plan"]  # the largest ‖f_t‖ / f_n
    sim = simulate(result, ["hold"], mu=DROP_FRACTION * need, duration_s=3.0)
    assert not sim.passed and sim.test("hold").drift_mm > 100.0
    animated = dataclasses.replace(result, simulation=sim.to_dict())
    still = write_scene_html(result, tmp_path / "still.html")
    moving = write_scene_html(animated, tmp_path / "moving.html")
    anim = [c for c in scene_commands(moving.read_text()) if c["type"] == "set_animation"]
    assert len(anim) == 1 and anim[0]["options"]["play"]
    tracks = {a["path"]: a["clip"] for a in anim[0]["animations"]}
    obj = tracks["/meshcat/handplan/object"]
    assert obj["fps"] == 50 and len(obj["tracks"][0]["keys"]) == len(sim.test("hold").t_s)
    a = render(browser, still, tmp_path / "still.png", size=SIZE, settle_ms=ANIMATION_SETTLE_MS)
    b = render(browser, moving, tmp_path / "moving.png", size=SIZE, settle_ms=ANIMATION_SETTLE_MS)
    assert a.errors == [] and b.errors == [], a.errors + b.errors
    differs = (np.abs(_centre(_png_rgb(a.png)) - _centre(_png_rgb(b.png))) > DIFF_LEVEL).any(axis=-1)
    # The box fills ~2 % of the centre crop: once it has fallen out of it, about that share differs (a box that
    # stayed would leave none but antialiasing noise, which DIFF_LEVEL filters).
    assert differs.mean() > MOVED_SHARE, (
        f"only {differs.mean():.2%} of the centre changed: the box did not move"
    )
