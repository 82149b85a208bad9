"""Open a page in headless Chromium, screenshot it, and collect what its console reported.

Used for the examples' pictures and by the tests that check a scene really renders. It drives Debian's
``chromium`` through the DevTools protocol over a WebSocket written with the standard library only (no
websocket package, no Selenium): the browser listens on 127.0.0.1 at a port it picks, in a fresh
temporary profile, with WebGL on SwiftShader (``--enable-unsafe-swiftshader``) so meshcat draws with no
GPU. Console messages (``console.*``), uncaught exceptions and browser log entries (failed loads, …)
are returned with their level, so a caller can require a page to log no errors.
"""

from __future__ import annotations

import base64
import json
import os
import re
import secrets
import select
import shutil
import signal
import socket
import struct
import subprocess
import tempfile
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = [
    "CHROMIUM_FLAGS",
    "ConsoleMessage",
    "PageRun",
    "find_chromium",
    "render_page",
    "screenshot",
]

CHROMIUM_CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
CHROMIUM_ENV = "HANDPLAN_CHROMIUM"  # an explicit browser path wins
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--no-default-browser-check",
    "--hide-scrollbars",
    "--mute-audio",
)
DEFAULT_SIZE = (1280, 800)  # [px]
SETTLE_S = 2.0  # [s] after the load event, for the page's scripts and WebGL to draw
START_TIMEOUT_S = 30.0  # [s] for the browser to open its DevTools port
BROWSER_STOP_TIMEOUT_S = 5.0  # [s] to wait for the browser's processes to exit
PAGE_TIMEOUT_S = 90.0  # [s] for loading and capturing a page
_DEVTOOLS_RE = re.compile(r"DevTools listening on (ws://[^\s]+)")
_WS_GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11"


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome executable ($HANDPLAN_CHROMIUM, then PATH, then /usr/bin), or None."""
    env = os.environ.get(CHROMIUM_ENV)
    if env and Path(env).is_file():
        return env
    for name in CHROMIUM_CANDIDATES:
        found = shutil.which(name) or (f"/usr/bin/{name}" if Path(f"/usr/bin/{name}").is_file() else None)
        if found:
            return found
    return None


@dataclass(frozen=True)
class ConsoleMessage:
    """One thing the page reported: ``level`` is debug, info, log, warning or error."""

    level: str
    text: str
    source: str = ""


@dataclass(frozen=True)
class PageRun:
    """The result of :func:`render_page`.

    Attributes:
        png: the screenshot written, or None.
        messages: every console message, uncaught exception (level error) and browser log entry.
        title: the page's title.
    """

    png: Path | None
    messages: tuple[ConsoleMessage, ...]
    title: str = ""

    @property
    def errors(self) -> list[ConsoleMessage]:
        """The messages of level error."""
        return [m for m in self.messages if m.level == "error"]


# --------------------------------------------------------------------------------------- websocket
class _WebSocket:
    """A minimal RFC 6455 client: text frames, masking, fragmentation, ping/pong and close."""

    def __init__(self, url: str, timeout: float) -> None:
        m = re.match(r"ws://([^/:]+):(\d+)(/.*)", url)
        if not m:
            raise RuntimeError(f"unsupported DevTools URL {url!r}")
        host, port, path = m.group(1), int(m.group(2)), m.group(3)
        self.sock = socket.create_connection((host, port), timeout=timeout)
        key = base64.b64encode(secrets.token_bytes(16)).decode()
        self.sock.sendall(
            (
                f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise RuntimeError("the browser closed the DevTools connection during the handshake")
            head += chunk
        head, self._buf = head.split(b"\r\n\r\n", 1)
        if b" 101 " not in head.split(b"\r\n", 1)[0]:
            raise RuntimeError(f"DevTools refused the WebSocket: {head.decode(errors='replace')}")

    def _read(self, n: int) -> bytes:
        while len(self._buf) < n:
            chunk = self.sock.recv(max(65536, n - len(self._buf)))
            if not chunk:
                raise ConnectionError("the browser closed the DevTools connection")
            self._buf += chunk
        out, self._buf = self._buf[:n], self._buf[n:]
        return out

    def _send_frame(self, opcode: int, payload: bytes) -> None:
        n = len(payload)
        if n < 126:
            header = struct.pack("!BB", 0x80 | opcode, 0x80 | n)
        elif n < 1 << 16:
            header = struct.pack("!BBH", 0x80 | opcode, 0x80 | 126, n)
        else:
            header = struct.pack("!BBQ", 0x80 | opcode, 0x80 | 127, n)
        mask = secrets.token_bytes(4)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.sock.sendall(header + mask + masked)

    def send(self, text: str) -> None:
        self._send_frame(0x1, text.encode())

    def pending(self, timeout: float) -> bool:
        """Whether a frame can be read within ``timeout`` [s]."""
        if self._buf:
            return True
        ready, _, _ = select.select([self.sock], [], [], timeout)
        return bool(ready)

    def recv(self) -> str:
        message = b""
        while True:
            b0, b1 = self._read(2)
            opcode, n = b0 & 0x0F, b1 & 0x7F
            if n == 126:
                (n,) = struct.unpack("!H", self._read(2))
            elif n == 127:
                (n,) = struct.unpack("!Q", self._read(8))
            mask = self._read(4) if b1 & 0x80 else b""
            data = self._read(n)
            if mask:
                data = bytes(b ^ mask[i % 4] for i, b in enumerate(data))
            if opcode == 0x8:
                raise ConnectionError("the browser closed the DevTools connection")
            if opcode == 0x9:
                self._send_frame(0xA, data)
                continue
            if opcode in (0x0, 0x1, 0x2):
                message += data
                if b0 & 0x80:
                    return message.decode()

    def close(self) -> None:
        try:
            self._send_frame(0x8, b"")
        except OSError:
            pass
        self.sock.close()


class _DevTools:
    """Request/response and event bookkeeping over one page's DevTools WebSocket."""

    def __init__(self, ws: _WebSocket) -> None:
        self.ws = ws
        self.next_id = 0
        self.events: list[dict[str, Any]] = []

    def call(self, method: str, timeout: float, **params: Any) -> dict[str, Any]:
        self.next_id += 1
        mid = self.next_id
        self.ws.send(json.dumps({"id": mid, "method": method, "params": params}))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if not self.ws.pending(0.2):
                continue
            msg = json.loads(self.ws.recv())
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"DevTools {method} failed: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self.events.append(msg)
        raise TimeoutError(f"DevTools {method} got no answer within {timeout} s")

    def pump(self, seconds: float) -> None:
        """Collect events for ``seconds``."""
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            if self.ws.pending(min(0.2, left)):
                msg = json.loads(self.ws.recv())
                if "method" in msg:
                    self.events.append(msg)

    def wait_event(self, method: str, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if any(e["method"] == method for e in self.events):
                return True
            self.pump(0.2)
        return False


def _messages(events: list[dict[str, Any]]) -> tuple[ConsoleMessage, ...]:
    out: list[ConsoleMessage] = []
    for e in events:
        p = e.get("params", {})
        if e["method"] == "Runtime.consoleAPICalled":
            level = {
                "warning": "warning",
                "error": "error",
                "assert": "error",
                "debug": "debug",
                "info": "info",
            }.get(p.get("type", "log"), "log")
            text = " ".join(
                str(a.get("value", a.get("description", a.get("type", "")))) for a in p.get("args", [])
            )
            frames = (p.get("stackTrace") or {}).get("callFrames") or [{}]
            out.append(ConsoleMessage(level, text, frames[0].get("url", "")))
        elif e["method"] == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            text = (d.get("exception") or {}).get("description") or d.get("text", "exception")
            out.append(ConsoleMessage("error", f"uncaught: {text}", d.get("url", "")))
        elif e["method"] == "Log.entryAdded":
            entry = p.get("entry", {})
            level = {"verbose": "debug"}.get(entry.get("level", "info"), entry.get("level", "info"))
            out.append(ConsoleMessage(level, entry.get("text", ""), entry.get("url", "")))
    return tuple(out)


def _page_ws_url(port: int, timeout: float) -> str:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5) as r:  # noqa: S310
            targets = json.load(r)
        pages = [t for t in targets if t.get("type") == "page" and t.get("webSocketDebuggerUrl")]
        if pages:
            return pages[0]["webSocketDebuggerUrl"]
        time.sleep(0.1)
    raise RuntimeError("the browser opened no page target")


def _stop_group(proc: subprocess.Popen) -> None:
    """Stop the browser we started and its helper processes (its own session, process group proc.pid)."""
    for sig, wait_s in ((signal.SIGTERM, BROWSER_STOP_TIMEOUT_S), (signal.SIGKILL, None)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            pass
        try:
            proc.wait(timeout=wait_s)
            # give the group's other members (renderer, GPU process) a moment to exit as well
            deadline = time.monotonic() + BROWSER_STOP_TIMEOUT_S
            while time.monotonic() < deadline:
                try:
                    os.killpg(proc.pid, 0)
                except ProcessLookupError:
                    return
                time.sleep(0.05)
        except subprocess.TimeoutExpired:
            continue


def render_page(
    url_or_path: str | Path,
    png_path: str | Path | None = None,
    size: tuple[int, int] = DEFAULT_SIZE,
    settle_s: float = SETTLE_S,
    timeout_s: float = PAGE_TIMEOUT_S,
    chromium: str | None = None,
) -> PageRun:
    """Load a page (a file path or URL) in headless Chromium, wait ``settle_s`` after it loads, screenshot it.

    Args:
        url_or_path: an http(s)/file URL, or a path of an HTML file.
        png_path: where to write the screenshot; None takes none.
        size: viewport (width, height) [px].
        settle_s: time after the load event for scripts and WebGL to draw [s].
        timeout_s: limit for loading the page and each DevTools call [s].
        chromium: browser executable; default :func:`find_chromium`.

    Returns:
        A :class:`PageRun` with the console messages (check ``.errors``).

    Raises:
        FileNotFoundError: no Chromium found, or the HTML file does not exist.
        RuntimeError: the browser failed to start or to load the page.
    """
    exe = chromium or find_chromium()
    if exe is None:
        raise FileNotFoundError(
            f"no Chromium found (looked for ${CHROMIUM_ENV}, {', '.join(CHROMIUM_CANDIDATES)})"
        )
    target = str(url_or_path)
    if not re.match(r"^[a-z]+://", target):
        path = Path(target).resolve()
        if not path.is_file():
            raise FileNotFoundError(f"no such page: {path}")
        target = path.as_uri()
    with tempfile.TemporaryDirectory(prefix="handplan-chromium-", ignore_cleanup_errors=True) as profile:
        proc = subprocess.Popen(
            [
                exe,
                *CHROMIUM_FLAGS,
                f"--user-data-dir={profile}",
                "--remote-debugging-address=127.0.0.1",
                "--remote-debugging-port=0",
                f"--window-size={size[0]},{size[1]}",
                "about:blank",
            ],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            start_new_session=True,
        )
        stderr = proc.stderr
        assert stderr is not None  # stderr=subprocess.PIPE
        ws = None
        try:
            ws_url, deadline, err = None, time.monotonic() + START_TIMEOUT_S, b""
            while ws_url is None:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"Chromium did not start: {err.decode(errors='replace')[-2000:]}")
                ready, _, _ = select.select([stderr], [], [], 0.2)
                if ready:
                    line = stderr.readline()
                    err += line
                    m = _DEVTOOLS_RE.search(line.decode(errors="replace"))
                    if m:
                        ws_url = m.group(1)
            port_m = re.match(r"ws://[^:]+:(\d+)/", ws_url)
            if port_m is None:
                raise RuntimeError(f"Chromium reported a DevTools address without a port: {ws_url}")
            port = int(port_m.group(1))
            ws = _WebSocket(_page_ws_url(port, START_TIMEOUT_S), timeout_s)
            dt = _DevTools(ws)
            for domain in ("Runtime", "Log", "Page"):
                dt.call(f"{domain}.enable", timeout_s)
            dt.call(
                "Emulation.setDeviceMetricsOverride",
                timeout_s,
                width=size[0],
                height=size[1],
                deviceScaleFactor=1,
                mobile=False,
            )
            nav = dt.call("Page.navigate", timeout_s, url=target)
            if nav.get("errorText"):
                raise RuntimeError(f"Chromium could not load {target}: {nav['errorText']}")
            if not dt.wait_event("Page.loadEventFired", timeout_s):
                raise RuntimeError(f"{target} did not finish loading within {timeout_s} s")
            dt.pump(settle_s)
            title = dt.call("Runtime.evaluate", timeout_s, expression="document.title").get("result", {})
            png = None
            if png_path is not None:
                shot = dt.call("Page.captureScreenshot", timeout_s, format="png")
                png = Path(png_path)
                png.parent.mkdir(parents=True, exist_ok=True)
                png.write_bytes(base64.b64decode(shot["data"]))
            dt.pump(0.1)
            return PageRun(png=png, messages=_messages(dt.events), title=str(title.get("value", "")))
        finally:
            if ws is not None:
                ws.close()
            _stop_group(proc)
            stderr.close()


def screenshot(
    html_path: str | Path, png_path: str | Path, size: tuple[int, int] = DEFAULT_SIZE, **options: Any
) -> PageRun:
    """Screenshot a page (scene.html, report.html) to a PNG; see :func:`render_page` for ``options``."""
    return render_page(html_path, png_path, size=size, **options)
