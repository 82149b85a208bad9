"""Open a page in the system's headless Chromium through Playwright: a screenshot and what the page logged.

Test code (test_browser), also run by hand for the examples' pictures::

    .venv/bin/python tests/browser_pages.py examples/output/grasp_allegro/scene.html \
        examples/screenshots/grasp_allegro.png

Playwright (the ``dev`` extra) drives Debian's ``chromium`` (``apt-get install chromium``) given by
``executable_path``: no browser is downloaded, so ``playwright install`` is never needed. WebGL runs on
SwiftShader (``--enable-unsafe-swiftshader``), so meshcat draws with no GPU. Console messages, uncaught
exceptions and failed loads are collected with their level, so a test can require a page to log no errors.

``$HANDPLAN_CHROMIUM`` names another browser. With no browser found a test skips, except under ``CI``
(set by .ci/run's caller), where it fails: CI must run the browser tests, not skip them.
"""

from __future__ import annotations

import argparse
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import pytest
from playwright.sync_api import Browser, ConsoleMessage, Error, Request, sync_playwright

CHROMIUM_ENV = "HANDPLAN_CHROMIUM"  # an explicit browser path wins
CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
CHROMIUM_ARGS = ("--enable-unsafe-swiftshader",)  # WebGL on the CPU: headless Chromium has no GPU here
DEFAULT_SIZE = (1280, 800)  # [px]
SETTLE_MS = 2000  # [ms] after the load event, for the page's scripts and WebGL to draw
LOAD_TIMEOUT_MS = 90_000  # [ms] for loading a page


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome executable ($HANDPLAN_CHROMIUM, then PATH, then /usr/bin), or None."""
    env = os.environ.get(CHROMIUM_ENV)
    if env:
        return env if Path(env).is_file() else None
    for name in CHROMIUM_CANDIDATES:
        found = shutil.which(name) or (f"/usr/bin/{name}" if Path(f"/usr/bin/{name}").is_file() else None)
        if found:
            return found
    return None


def chromium_or_skip() -> str:
    """The browser to test with; skip the test when there is none, but fail under CI (CI must run them)."""
    exe = find_chromium()
    if exe is None:
        env = os.environ.get(CHROMIUM_ENV)
        why = (
            f"${CHROMIUM_ENV}={env} is not a file"
            if env
            else f"no Chromium found (looked for ${CHROMIUM_ENV}, {', '.join(CHROMIUM_CANDIDATES)})"
        )
        if os.environ.get("CI"):
            pytest.fail(f"{why}: CI must run the browser tests; .ci/run installs Debian's chromium")
        pytest.skip(f"{why}; apt-get install chromium")
    return exe


@contextmanager
def launch(executable: str) -> Iterator[Browser]:
    """A headless Chromium at ``executable`` driven by Playwright; closed on exit."""
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=executable, headless=True, args=list(CHROMIUM_ARGS))
        try:
            yield browser
        finally:
            browser.close()


@dataclass(frozen=True)
class Logged:
    """One thing the page reported: ``level`` is debug, info, log, warning or error."""

    level: str
    text: str


@dataclass(frozen=True)
class PageRun:
    """The result of :func:`render`.

    Attributes:
        png: the screenshot written, or None.
        messages: every console message, uncaught exception (level error) and failed load (level error).
        title: the page's title.
    """

    png: Path | None
    messages: tuple[Logged, ...]
    title: str

    @property
    def errors(self) -> list[Logged]:
        """The messages of level error."""
        return [m for m in self.messages if m.level == "error"]


_LEVELS = {"warning": "warning", "error": "error", "assert": "error", "debug": "debug", "info": "info"}


def render(
    browser: Browser,
    page_path: str | Path,
    png_path: str | Path | None = None,
    size: tuple[int, int] = DEFAULT_SIZE,
    settle_ms: int = SETTLE_MS,
) -> PageRun:
    """Load an HTML file, wait ``settle_ms`` after its load event, screenshot it to ``png_path`` (if given)."""
    path = Path(page_path).resolve()
    if not path.is_file():
        raise FileNotFoundError(f"no such page: {path}")
    messages: list[Logged] = []

    def on_console(m: ConsoleMessage) -> None:
        messages.append(Logged(_LEVELS.get(m.type, "log"), m.text))

    def on_pageerror(e: Error) -> None:
        messages.append(Logged("error", f"uncaught: {e.name}: {e.message}"))

    def on_requestfailed(r: Request) -> None:
        messages.append(Logged("error", f"failed to load {r.url}: {r.failure}"))

    context = browser.new_context(viewport={"width": size[0], "height": size[1]}, device_scale_factor=1)
    try:
        page = context.new_page()
        page.on("console", on_console)
        page.on("pageerror", on_pageerror)
        page.on("requestfailed", on_requestfailed)
        page.goto(path.as_uri(), wait_until="load", timeout=LOAD_TIMEOUT_MS)
        page.wait_for_timeout(settle_ms)
        title = page.title()
        png = None
        if png_path is not None:
            png = Path(png_path)
            png.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=png)
        return PageRun(png=png, messages=tuple(messages), title=title)
    finally:
        context.close()


def main(argv: list[str] | None = None) -> int:
    """Screenshot one page: ``browser_pages.py PAGE.html OUT.png [--size W H]``; print its errors."""
    parser = argparse.ArgumentParser(
        description="Screenshot an HTML page with the system's headless Chromium."
    )
    parser.add_argument("page", type=Path)
    parser.add_argument("png", type=Path)
    parser.add_argument("--size", type=int, nargs=2, default=DEFAULT_SIZE, metavar=("W", "H"), help="[px]")
    args = parser.parse_args(argv)
    exe = find_chromium()
    if exe is None:
        parser.error(f"no Chromium found (apt-get install chromium, or set ${CHROMIUM_ENV})")
    with launch(exe) as browser:
        run = render(browser, args.page, args.png, size=tuple(args.size))
    for m in run.errors:
        print(f"error: {m.text}")
    print(f"wrote {run.png}")
    return 1 if run.errors else 0


if __name__ == "__main__":
    raise SystemExit(main())
