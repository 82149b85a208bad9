"""The live view: a meshcat server on 127.0.0.1 showing a plan, and stopping it however the viewer ends.

:func:`start_live` starts the server (:mod:`._server`) as a child process, draws the plan into it and
returns a :class:`LiveScene`; :func:`serve_live` serves until Ctrl-C, SIGTERM or SIGHUP (or a duration)
and then stops the server. The server also exits by itself when the process that started it is gone:
its stdin is a pipe from that process.
"""

from __future__ import annotations

import contextlib
import math
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

from handplan.results import PlanResult
from handplan.review.scene._server import SERVER_CODE
from handplan.review.scene.drawing import SceneInfo, build_scene

__all__ = ["SERVER_STOP_TIMEOUT", "LiveScene", "serve_live", "start_live"]

SERVER_START_TIMEOUT = 20.0  # [s] for the meshcat server to print its URLs
SERVER_STOP_TIMEOUT = 5.0  # [s] to wait after SIGTERM before SIGKILL
# Signals that stop a live view as Ctrl-C does (the server is stopped first): `kill PID`, a closed terminal.
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name))


@dataclass
class LiveScene:
    """A running meshcat server (bound to 127.0.0.1) showing a plan; stop it with :meth:`close`.

    Attributes:
        url: the page to open in a browser.
        zmq_url: the server's ZeroMQ endpoint.
        vis: the ``meshcat.Visualizer`` connected to it.
        info: what :func:`build_scene` drew.
        server_proc: the server process.
    """

    url: str
    zmq_url: str
    vis: Any
    info: SceneInfo
    server_proc: subprocess.Popen

    def close(self) -> None:
        """Stop the server process (meshcat 0.3.2's ``Visualizer.close()`` is broken)."""
        proc = self.server_proc
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=SERVER_STOP_TIMEOUT)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for stream in (proc.stdin, proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()
        try:
            self.vis.window.zmq_socket.close(linger=0)
        except AttributeError:
            pass

    def __enter__(self) -> LiveScene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _read_line(proc: subprocess.Popen, deadline: float, log: Any = None) -> str:
    import select

    out = proc.stdout
    if out is None:
        raise RuntimeError("the meshcat server was started without a stdout pipe")
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            err = ""
            if log is not None:
                log.seek(0)
                err = log.read().decode(errors="replace")[-2000:]
            raise RuntimeError(f"the meshcat server exited with code {proc.returncode}: {err.strip()}")
        ready, _, _ = select.select([out], [], [], 0.1)
        if ready:
            return out.readline().decode().strip()
    raise RuntimeError(f"the meshcat server printed no URL within {SERVER_START_TIMEOUT} s")


def start_live(result: PlanResult, **options: Any) -> LiveScene:
    """Start a meshcat server on 127.0.0.1, draw the plan into it and return the running :class:`LiveScene`.

    ``options`` go to :func:`build_scene`. The caller must :meth:`LiveScene.close` it (or use ``with``).
    """
    import io
    import tempfile

    import meshcat
    from meshcat.visualizer import ViewerWindow

    log = tempfile.TemporaryFile()  # the server's stderr (a pipe nobody reads could fill and block it)
    proc = subprocess.Popen(
        [sys.executable, "-u", "-c", SERVER_CODE],
        stdin=subprocess.PIPE,  # held open by this process: the server exits when it closes
        stdout=subprocess.PIPE,
        stderr=log,
        start_new_session=True,
        bufsize=0,  # unbuffered: select() then sees every line
    )
    try:
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        urls: dict[str, str] = {}
        while len(urls) < 2:
            line = _read_line(proc, deadline, log)
            key, sep, value = line.partition("=")
            if sep and key in ("zmq_url", "web_url"):
                urls[key] = value
        with contextlib.redirect_stdout(io.StringIO()):  # ViewerWindow prints the URL; we print it once
            window = ViewerWindow(zmq_url=urls["zmq_url"], start_server=False, server_args=[])
        window.server_proc = proc
        vis = meshcat.Visualizer(window=window)
        info = build_scene(vis, result, **options)
    except BaseException:
        proc.kill()
        proc.wait()
        log.close()
        raise
    log.close()
    return LiveScene(url=urls["web_url"], zmq_url=urls["zmq_url"], vis=vis, info=info, server_proc=proc)


def serve_live(
    result: PlanResult,
    *,
    duration: float | None = None,
    print_fn: Callable[[str], None] | None = None,
    **options: Any,
) -> None:
    """Show the plan in a live meshcat server on 127.0.0.1 until Ctrl-C (or ``duration`` s), then stop it.

    Args:
        result: the plan.
        duration: stop after this many seconds [s]; None waits for Ctrl-C.
        print_fn: where the URL line goes (default: stdout, flushed, so a pipe sees it at once).
        **options: passed to :func:`build_scene`.
    """
    print_fn = print_fn or _print_now
    with _interrupt_on(STOP_SIGNALS):
        try:
            live = start_live(result, **options)
        except KeyboardInterrupt:
            return  # stopped while starting: start_live stopped the server
        try:
            print_fn(f"meshcat scene of {result.hand or 'the plan'}: open {live.url}  (Ctrl-C to stop)")
            print_fn(f"force arrows: 1 N = {live.info.force_scale * 1000:.4g} mm")
            end = math.inf if duration is None else time.monotonic() + duration
            while time.monotonic() < end:
                time.sleep(min(0.2, max(0.0, end - time.monotonic())))
        except KeyboardInterrupt:
            pass
        finally:
            live.close()


def _print_now(text: str) -> None:
    print(text, flush=True)


@contextlib.contextmanager
def _interrupt_on(signals: Sequence[int]) -> Iterator[None]:
    """Make ``signals`` raise KeyboardInterrupt, as SIGINT does, so that the server is stopped on them.

    Python's default SIGTERM ends the process without running ``finally`` blocks, and the server runs in
    its own session (a Ctrl-C on the terminal must reach the viewer only): it would be left running.
    Only the first signal raises (a second one must not cut the server's stop short). Signal handlers
    can only be set in the main thread; elsewhere nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []

    def handler(signum: int, _frame: Any) -> None:
        if not received:
            received.append(signum)
            raise KeyboardInterrupt(signal.Signals(signum).name)

    old = {s: signal.signal(s, handler) for s in signals}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
