"""The meshcat server of a live viewer, listening on 127.0.0.1 only, for this machine's pages only.

Run as ``python -m moro.adapters.meshcat_server`` by
:class:`moro.adapters.meshcat.LiveMeshcatViewer`. meshcat's own server binds its web port
on every interface; this one binds both the ZeroMQ socket and the web port to the loopback
address. It prints ``zmq_url=...`` and ``web_url=...`` and exits when its standard input
closes, so it never outlives the Python process that started it.

Binding the loopback address does not stop a web page from elsewhere: a page on
``evil.example`` can make its own name resolve to 127.0.0.1 (DNS rebinding) and then read the
scene as a same-origin page. So every request, on every route (the viewer files, the websocket
upgrade, any unknown path), is answered 403 unless

- its ``Host`` header is ``127.0.0.1``, ``localhost`` or ``[::1]`` with the server's own port,
  and
- its ``Origin`` header is absent (a program on this machine, not a browser page) or
  ``http://127.0.0.1:<port>``, ``http://localhost:<port>`` or ``http://[::1]:<port>``.

``Origin: null`` is refused: browsers send it from ``file://`` pages, sandboxed frames and
data URLs, that is from documents of any provenance, and the viewer's own page never sends it.
"""

from __future__ import annotations

import os
import sys

LOOPBACK = "127.0.0.1"
LOOPBACK_NAMES = ("127.0.0.1", "localhost", "[::1]")
PORT_SETTING = "moro_loopback_port"


def allowed_host(host: str | None, port: int) -> bool:
    """Whether a ``Host`` header names this loopback server.

    Parameters
    ----------
    host : str or None
        The header's value (None when absent).
    port : int
        The server's web port.

    Returns
    -------
    bool
        True for ``127.0.0.1``, ``localhost`` or ``[::1]`` followed by ``:port``.
    """
    if host is None:
        return False
    return host.strip().lower() in {f"{name}:{port}" for name in LOOPBACK_NAMES}


def allowed_origin(origin: str | None, port: int) -> bool:
    """Whether an ``Origin`` header is absent or a page of this loopback server.

    Parameters
    ----------
    origin : str or None
        The header's value (None when absent).
    port : int
        The server's web port.

    Returns
    -------
    bool
        True when absent or ``http://<loopback name>:port``; ``null`` is refused.
    """
    if origin is None:
        return True
    return origin.strip().lower() in {f"http://{name}:{port}" for name in LOOPBACK_NAMES}


def _guarded_handlers() -> tuple[type, type, type]:
    """meshcat's static-file and websocket handlers, and a 404 handler, checking Host and Origin."""
    import tornado.web
    from meshcat.servers.zmqserver import StaticFileHandlerNoCache, WebSocketHandler

    class LoopbackOnly:
        def prepare(self) -> None:
            port = self.application.settings[PORT_SETTING]
            headers = self.request.headers
            if not allowed_host(headers.get("Host"), port):
                raise tornado.web.HTTPError(403, reason="Host not allowed")
            if not allowed_origin(headers.get("Origin"), port):
                raise tornado.web.HTTPError(403, reason="Origin not allowed")
            return super().prepare()

    class StaticFiles(LoopbackOnly, StaticFileHandlerNoCache):
        pass

    class Scene(LoopbackOnly, WebSocketHandler):
        def check_origin(self, origin: str) -> bool:  # tornado's own check, made strict
            return allowed_origin(origin, self.application.settings[PORT_SETTING])

    class NotFound(LoopbackOnly, tornado.web.RequestHandler):
        def prepare(self) -> None:
            super().prepare()
            raise tornado.web.HTTPError(404)

    return StaticFiles, Scene, NotFound


def main() -> None:
    """Serve the live viewer on the loopback address until standard input closes."""
    import tornado.ioloop
    import tornado.web
    from meshcat.servers.zmqserver import VIEWER_HTML, VIEWER_ROOT, ZMQWebSocketBridge

    static_files, scene, not_found = _guarded_handlers()

    class LoopbackBridge(ZMQWebSocketBridge):
        def make_app(self) -> tornado.web.Application:
            files = {"path": VIEWER_ROOT, "default_filename": VIEWER_HTML}
            app = tornado.web.Application(
                [(r"/static/(.*)", static_files, files), (r"/", scene, {"bridge": self})],
                default_handler_class=not_found,
            )
            listen = app.listen

            def listen_on_loopback(port: int, **kwargs: object) -> object:
                server = listen(port, address=LOOPBACK, **kwargs)
                app.settings[PORT_SETTING] = port
                return server

            app.listen = listen_on_loopback
            return app

    bridge = LoopbackBridge(host=LOOPBACK)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    loop = tornado.ioloop.IOLoop.current()

    def on_stdin(fd: int, events: int) -> None:
        if not os.read(fd, 4096):
            loop.stop()

    loop.add_handler(sys.stdin.fileno(), on_stdin, tornado.ioloop.IOLoop.READ)
    loop.start()


if __name__ == "__main__":
    main()
