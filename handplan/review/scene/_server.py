"""The live server process: meshcat's ZeroMQ/WebSocket bridge with both sockets on 127.0.0.1.

meshcat-python binds its ZeroMQ socket to 127.0.0.1 but its web server to every interface; this process
binds both to :data:`LOOPBACK`. :mod:`.live` starts it as ``python -c`` :data:`SERVER_CODE` and reads
the two URLs it prints. tornado and meshcat's server are imported only in the server process.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
from typing import Any

__all__ = ["LOOPBACK", "SERVER_CODE", "run_loopback_server"]

LOOPBACK = "127.0.0.1"  # the only address the live server listens on
# What the server process runs (``python -c``): this module, by its path.
SERVER_CODE = f"from {__name__} import run_loopback_server; run_loopback_server(watch_stdin=True)"


def _exit_at_end_of_stdin() -> None:
    """In the server process: stdin is a pipe from the viewer; its end means the viewer is gone."""
    with contextlib.suppress(OSError, ValueError):
        while sys.stdin.buffer.read(1):
            pass
    os._exit(0)


def run_loopback_server(watch_stdin: bool = False) -> None:
    """Run meshcat's ZMQ/websocket bridge with both sockets on 127.0.0.1 (the live server process).

    With ``watch_stdin`` the server exits when its stdin pipe closes: when the process that started it
    ends, however it ends (even by SIGKILL), no server is left behind.
    """
    import tornado.web
    from meshcat.servers import zmqserver as zs

    if watch_stdin:
        threading.Thread(target=_exit_at_end_of_stdin, name="handplan-viewer-watch", daemon=True).start()

    class _LoopbackApp(tornado.web.Application):
        def listen(self, port: int, address: str | None = LOOPBACK, **kwargs: Any) -> Any:  # noqa: D102
            return super().listen(port, address=LOOPBACK, **kwargs)

    class _LoopbackBridge(zs.ZMQWebSocketBridge):
        def make_app(self) -> tornado.web.Application:  # noqa: D102
            return _LoopbackApp(
                [
                    (
                        r"/static/(.*)",
                        zs.StaticFileHandlerNoCache,
                        {"path": zs.VIEWER_ROOT, "default_filename": zs.VIEWER_HTML},
                    ),
                    (r"/", zs.WebSocketHandler, {"bridge": self}),
                ]
            )

    bridge = _LoopbackBridge(host=LOOPBACK)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
