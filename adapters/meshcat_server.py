"""The meshcat server of a live viewer, listening on 127.0.0.1 only.

Run as ``python -m moro.adapters.meshcat_server`` by
:class:`moro.adapters.meshcat.LiveMeshcatViewer`. meshcat's own server binds its web port
on every interface; this one binds both the ZeroMQ socket and the web port to the loopback
address. It prints ``zmq_url=...`` and ``web_url=...`` and exits when its standard input
closes, so it never outlives the Python process that started it.
"""

from __future__ import annotations

import os
import sys

LOOPBACK = "127.0.0.1"


def main() -> None:
    import tornado.ioloop
    import tornado.web
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LoopbackBridge(ZMQWebSocketBridge):
        def make_app(self) -> tornado.web.Application:
            app = super().make_app()
            listen = app.listen

            def listen_on_loopback(port: int, **kwargs: object) -> object:
                return listen(port, address=LOOPBACK, **kwargs)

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
