"""The live viewer answers pages of this machine only: Host and Origin on every request.

A web page on another site can make its own name resolve to 127.0.0.1 (DNS rebinding) and then
talk to the loopback server as a same-origin page; the server must refuse any request whose
``Host`` is not a loopback name with its own port, or whose ``Origin`` is set and is not a page
of the server itself (``Origin: null`` included). The requests are written by hand on a raw
socket, so the headers are exactly the ones under test (no HTTP client adds or fixes any).
"""

from __future__ import annotations

import base64
import os
import socket

import pytest

from moro.adapters.meshcat import LiveMeshcatViewer
from moro.adapters.meshcat_server import allowed_host, allowed_origin

pytestmark = pytest.mark.filterwarnings(
    "ignore:zmq.eventloop.ioloop is deprecated:DeprecationWarning"
)

GOOD, BAD_HOST, BAD_ORIGIN = "good", "bad host", "bad origin"


@pytest.fixture(scope="module")
def live():
    viewer = LiveMeshcatViewer()
    try:
        yield viewer
    finally:
        viewer.close()


def exchange(
    port: int, path: str, headers: dict[str, str], version: str = "1.1", until: bytes = b""
) -> bytes:
    """The raw answer to one GET request: up to the end of its headers, and on until ``until``
    appears (or 0.5 s passes without data, or the server closes)."""
    lines = [f"GET {path} HTTP/{version}"] + [f"{key}: {value}" for key, value in headers.items()]
    request = ("\r\n".join(lines) + "\r\n\r\n").encode("latin-1")
    with socket.create_connection(("127.0.0.1", port), timeout=10) as connection:
        connection.sendall(request)
        answer = b""
        while b"\r\n\r\n" not in answer or (until and until not in answer):
            try:
                chunk = connection.recv(65536)
            except TimeoutError:
                break
            if not chunk:
                break
            answer += chunk
            if b"\r\n\r\n" in answer:
                connection.settimeout(0.5)
    return answer


def status(answer: bytes) -> int:
    return int(answer.split(b" ", 2)[1])


def upgrade(headers: dict[str, str]) -> dict[str, str]:
    """Websocket upgrade headers added to ``headers``."""
    key = base64.b64encode(os.urandom(16)).decode()
    return {
        **headers,
        "Upgrade": "websocket",
        "Connection": "Upgrade",
        "Sec-WebSocket-Key": key,
        "Sec-WebSocket-Version": "13",
    }


def cases(port: int) -> list[tuple[str, dict[str, str], str]]:
    """(description, headers, verdict) of the Host and Origin headers a request may carry."""
    other = port + 1
    return [
        ("127.0.0.1, no Origin", {"Host": f"127.0.0.1:{port}"}, GOOD),
        ("localhost, no Origin", {"Host": f"localhost:{port}"}, GOOD),
        ("[::1], no Origin", {"Host": f"[::1]:{port}"}, GOOD),
        ("upper-case name", {"Host": f"LOCALHOST:{port}"}, GOOD),
        (
            "own page as Origin",
            {"Host": f"127.0.0.1:{port}", "Origin": f"http://127.0.0.1:{port}"},
            GOOD,
        ),
        (
            "localhost page on 127.0.0.1",
            {"Host": f"127.0.0.1:{port}", "Origin": f"http://localhost:{port}"},
            GOOD,
        ),
        ("DNS rebinding", {"Host": f"evil.example:{port}"}, BAD_HOST),
        (
            "DNS rebinding from its own page",
            {"Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"},
            BAD_HOST,
        ),
        ("another port", {"Host": f"127.0.0.1:{other}"}, BAD_HOST),
        ("no port", {"Host": "127.0.0.1"}, BAD_HOST),
        ("a loopback look-alike", {"Host": f"127.0.0.1.evil.example:{port}"}, BAD_HOST),
        ("another loopback address", {"Host": f"127.0.0.2:{port}"}, BAD_HOST),
        (
            "another site's page",
            {"Host": f"127.0.0.1:{port}", "Origin": "http://evil.example"},
            BAD_ORIGIN,
        ),
        ("Origin null", {"Host": f"127.0.0.1:{port}", "Origin": "null"}, BAD_ORIGIN),
        (
            "https Origin",
            {"Host": f"127.0.0.1:{port}", "Origin": f"https://127.0.0.1:{port}"},
            BAD_ORIGIN,
        ),
        (
            "a page on another local port",
            {"Host": f"localhost:{port}", "Origin": f"http://localhost:{other}"},
            BAD_ORIGIN,
        ),
    ]


def test_host_and_origin_rules():
    assert allowed_host("127.0.0.1:7000", 7000) and allowed_host("[::1]:7000", 7000)
    assert not allowed_host(None, 7000) and not allowed_host("evil.example:7000", 7000)
    assert allowed_origin(None, 7000) and allowed_origin("http://localhost:7000", 7000)
    assert not allowed_origin("null", 7000) and not allowed_origin("http://localhost", 7000)


@pytest.mark.parametrize("path", ["/static/", "/static/main.min.js", "/static/index.html"])
def test_every_viewer_file_checks_host_and_origin(live, path):
    port = live.ports[1]
    for description, headers, verdict in cases(port):
        answer = exchange(port, path, headers)
        expected = 200 if verdict == GOOD else 403
        assert status(answer) == expected, (description, answer[:200])
        if verdict != GOOD:
            assert b"MeshCat" not in answer and b"viewer" not in answer.lower(), description


def test_the_websocket_upgrade_checks_host_and_origin(live):
    live.viewer["probe"].set_object(_box())  # a scene the refused ones must not receive
    port = live.ports[1]
    for description, headers, verdict in cases(port):
        answer = exchange(port, "/", upgrade(headers), until=b"probe")
        expected = 101 if verdict == GOOD else 403
        assert status(answer) == expected, (description, answer[:200])
        assert (b"probe" in answer) == (verdict == GOOD), description


def test_unknown_paths_and_a_request_without_host_are_refused(live):
    port = live.ports[1]
    assert status(exchange(port, "/nowhere", {"Host": f"127.0.0.1:{port}"})) == 404
    assert status(exchange(port, "/nowhere", {"Host": f"evil.example:{port}"})) == 403
    assert status(exchange(port, "/static/", {}, version="1.0")) == 403
    refused = exchange(port, "/", {"Host": f"127.0.0.1:{port}", "Origin": "http://evil.example"})
    assert status(refused) == 403  # a plain GET of the websocket route, too


def test_the_viewer_url_itself_passes(live):
    """What a browser sends for ``live.url`` and for the page's own websocket is accepted."""
    port = live.ports[1]
    host = live.url.split("/")[2]
    assert status(exchange(port, "/static/", {"Host": host})) == 200
    page = {"Host": host, "Origin": f"http://{host}"}
    assert status(exchange(port, "/", upgrade(page))) == 101


def _box():
    import meshcat.geometry

    return meshcat.geometry.Box([0.1, 0.1, 0.1])
