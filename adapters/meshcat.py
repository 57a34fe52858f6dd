"""meshcat engine calls: shapes and URDF meshes on a Pinocchio model, recorded pages, live viewer.

The caller describes what to draw in plain terms, :class:`Primitive` (a shape, its size, its
placement on a body of the Pinocchio model, a colour), and hands the Pinocchio model over as an
opaque object; this module turns them into coal shapes, Pinocchio's ``MeshcatVisualizer`` and
meshcat viewers. Two viewers:

- recorded (:func:`recording_viewer`): a ``meshcat.Visualizer`` that keeps its encoded commands
  (no server, no port); :func:`static_document` replays them with meshcat's bundled viewer
  script in one offline HTML document;
- live (:class:`LiveMeshcatViewer`): the loopback server :mod:`moro.adapters.meshcat_server` in
  a child process, ended by ``close()``, on garbage collection and when this process ends.

Poses are 4x4 homogeneous matrices, world frame z up, metres. Engine exceptions leave as
:class:`moro.errors.EngineError`. meshcat, Pinocchio and coal are imported when first used.
"""

from __future__ import annotations

import base64
import contextlib
import html
import os
import re
import secrets
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, Self

import numpy as np

from moro.adapters.meshcat_server import LOOPBACK
from moro.errors import EngineError, InvalidValueError

__all__ = [
    "LiveMeshcatViewer",
    "MeshFile",
    "MeshcatScene",
    "Primitive",
    "RecordingWindow",
    "URDFGeometryError",
    "geometry_model",
    "recording_viewer",
    "static_document",
    "urdf_configuration_map",
    "urdf_models",
]

ROOT = "pinocchio"  # the viewer node under which Pinocchio's MeshcatVisualizer draws


class URDFGeometryError(EngineError, ValueError):
    """Pinocchio or coal could not build a URDF file's model or visual meshes.

    Also a ``ValueError``, as the Pinocchio error it replaces was.
    """


@dataclass(frozen=True)
class Primitive:
    """A shape fixed to joint ``body`` of the Pinocchio model (0: the world).

    ``shape`` is ``"cylinder"`` (``size = (radius, length)``, along the z axis of its
    placement), ``"sphere"`` (``(radius,)``) or ``"box"`` (edges ``(x, y, z)``), in metres;
    ``placement`` is its 4x4 pose in the body frame; ``rgba`` four numbers in 0..1.
    """

    name: str
    body: int
    shape: str
    size: tuple[float, ...]
    placement: np.ndarray
    rgba: tuple[float, float, float, float]


@dataclass(frozen=True)
class MeshFile:
    """A mesh file (``.dae``, ``.obj`` or ``.stl`` at ``path``) fixed to joint ``body`` of the
    Pinocchio model (0: the world) at ``placement`` (4x4, body frame), its coordinates scaled by
    ``scale``. The viewer reads the file as it is (never parsed here) and embeds it."""

    name: str
    body: int
    path: str
    scale: tuple[float, float, float]
    placement: np.ndarray


# ---------------------------------------------------------------------------- geometry
def geometry_model(primitives: Iterable[Primitive], meshes: Iterable[MeshFile] = ()) -> Any:
    """A Pinocchio ``GeometryModel`` of ``primitives`` (coal shapes), then ``meshes`` (by file
    name only: no collision geometry is built), in their order."""
    import coal
    import pinocchio as pin

    shapes = {"cylinder": coal.Cylinder, "sphere": coal.Sphere, "box": coal.Box}
    model = pin.GeometryModel()
    for primitive in primitives:
        geometry = pin.GeometryObject(
            primitive.name,
            primitive.body,
            pin.SE3(np.asarray(primitive.placement, dtype=float)),
            shapes[primitive.shape](*primitive.size),
        )
        geometry.meshColor = np.array(primitive.rgba, dtype=float)
        model.addGeometryObject(geometry)
    for mesh in meshes:
        placement = pin.SE3(np.asarray(mesh.placement, dtype=float))
        scale = np.array(mesh.scale, dtype=float)
        model.addGeometryObject(
            pin.GeometryObject(mesh.name, mesh.body, placement, None, mesh.path, scale)
        )
    return model


# A <limit> without effort: moro's URDF import accepts it, Pinocchio's URDF parser refuses it.
_LIMIT_WITHOUT_EFFORT = re.compile(r"<limit\b(?![^>]*\beffort\s*=)")


@lru_cache(maxsize=8)
def urdf_models(path: str, package_dirs: tuple[str, ...]) -> tuple[Any, Any]:
    """Pinocchio's model and visual ``GeometryModel`` of the URDF file ``path`` (cached).

    ``package://`` mesh paths resolve in ``package_dirs``. A ``<limit>`` without ``effort``
    (which moro's import accepts) gets ``effort="0"`` for Pinocchio. A file, or a mesh, that
    Pinocchio or coal cannot load raises :class:`URDFGeometryError`.
    """
    import pinocchio as pin

    dirs = list(package_dirs)
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    try:
        if _LIMIT_WITHOUT_EFFORT.search(text):
            text = _LIMIT_WITHOUT_EFFORT.sub('<limit effort="0"', text)
            model = pin.buildModelFromXML(text)
            visual = pin.buildGeomFromUrdfString(
                model, text, pin.GeometryType.VISUAL, package_dirs=dirs
            )
        else:
            model = pin.buildModelFromUrdf(path)
            visual = pin.buildGeomFromUrdf(model, path, pin.GeometryType.VISUAL, package_dirs=dirs)
    except (ValueError, RuntimeError) as error:
        raise URDFGeometryError(
            "urdf",
            path,
            "a URDF file whose model and visual meshes load",
            f"urdf {path!r} could not be drawn (Pinocchio: {error})",
        ) from error
    return model, visual


def urdf_configuration_map(model: Any, joint_names: Sequence[str]) -> Callable:
    """A function mapping the robot's joint vector onto ``model``'s configuration vector.

    Joints are matched by name; a model with as many 1-coordinate joints as the robot and no
    matching names is matched in order. Continuous joints take ``(cos q, sin q)``.
    """
    import pinocchio as pin

    names = list(model.names)[1:]
    matched = [model.getJointId(name) for name in joint_names if name in names]
    if len(matched) != len(joint_names):
        if model.nq == len(joint_names) and model.njoints - 1 == len(joint_names):
            matched = list(range(1, model.njoints))
        else:
            missing = [name for name in joint_names if name not in names]
            raise InvalidValueError(
                "urdf",
                names,
                f"joints named {list(joint_names)}",
                f"urdf has no joints named {missing}; its joints are {names}",
            )
    neutral = pin.neutral(model)
    slots = [(model.joints[j].idx_q, model.joints[j].nq) for j in matched]

    def configuration(q: np.ndarray) -> np.ndarray:
        q_model = neutral.copy()
        for value, (index, nq) in zip(q, slots):
            if nq == 1:
                q_model[index] = value
            else:
                q_model[index : index + 2] = (np.cos(value), np.sin(value))
        return q_model

    return configuration


# ---------------------------------------------------------------------------- the scene
class MeshcatScene:
    """A robot in a meshcat ``viewer``: Pinocchio model, visual geometry, configuration map.

    ``configuration`` maps the robot's joint vector to ``model``'s (``None``: the same vector);
    the camera is placed at ``camera_position`` (world frame, m), looking at the origin.
    """

    def __init__(
        self,
        viewer: Any,
        model: Any,
        visual_model: Any,
        configuration: Callable | None,
        camera_position: np.ndarray,
    ) -> None:
        from pinocchio.visualize import MeshcatVisualizer

        self.configuration = configuration or (lambda q: q)
        self.visualizer = MeshcatVisualizer(model, None, visual_model)
        self.visualizer.initViewer(viewer=viewer)
        self.visualizer.loadViewerModel(rootNodeName=ROOT)
        x, y, z = (float(c) for c in camera_position)
        # the camera node lives in meshcat's y-up frame: world (x, y, z) is (x, z, -y) there
        self.visualizer.viewer["/Cameras/default/rotated/<object>"].set_property(
            "position", [x, z, -y]
        )

    def show(self, q: np.ndarray) -> None:
        """Place the bodies at the robot configuration ``q`` (dof,)."""
        self.visualizer.display(self.configuration(q))

    def animate(
        self, qs: Sequence[np.ndarray], fps: float, play: bool = True, repetitions: int = 1
    ) -> None:
        """Record a meshcat animation with one frame per configuration, ``fps`` frames a second."""
        import pinocchio as pin
        from meshcat.animation import Animation

        viz = self.visualizer
        self.show(qs[0])
        animation = Animation(default_framerate=fps)
        model, data = viz.visual_model, viz.visual_data
        for index, q in enumerate(qs):
            pin.forwardKinematics(viz.model, viz.data, self.configuration(q))
            pin.updateGeometryPlacements(viz.model, viz.data, model, data)
            with animation.at_frame(viz.viewer, index) as frame:
                for geometry in model.geometryObjects:
                    node = frame[viz.getViewerNodeName(geometry, pin.GeometryType.VISUAL)]
                    node.set_transform(data.oMg[model.getGeometryId(geometry.name)].homogeneous)
                    if not np.allclose(geometry.meshScale, 1.0):
                        node.set_property(
                            "scale", "vector3", [float(s) for s in geometry.meshScale]
                        )
        viz.viewer.set_animation(animation, play=play, repetitions=repetitions)


# ---------------------------------------------------------------------------- static page
class RecordingWindow:
    """A meshcat window that keeps the encoded commands (``commands``) instead of sending them."""

    def __init__(self) -> None:
        self.commands: list[bytes] = []

    def send(self, command: Any) -> None:
        import umsgpack

        self.commands.append(umsgpack.packb(command.lower()))

    def close(self) -> None:
        pass


def recording_viewer() -> tuple[Any, RecordingWindow]:
    """A ``meshcat.Visualizer`` recording its commands into the returned window (no server)."""
    import meshcat

    window = RecordingWindow()
    return meshcat.Visualizer(window=window), window


@lru_cache(maxsize=1)
def _viewer_script() -> str:
    import meshcat

    path = os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist", "main.min.js")
    with open(path, encoding="utf-8") as file:
        return file.read()


def static_document(commands: Sequence[bytes], title: str) -> str:
    """The HTML page replaying the recorded viewer ``commands`` with meshcat's bundled viewer."""
    uid = secrets.token_hex(6)
    encoded = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in commands)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ margin: 0; }}
#moro-meshcat-{uid} {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head><body>
<div id="moro-meshcat-{uid}" data-status="loading"></div>
<script>if (!window.MeshCat) {{ (function () {{ var define, exports, module;
{_viewer_script()}
}})(); }}</script>
<script>
(function () {{
  var pane = document.getElementById("moro-meshcat-{uid}");
  try {{
    var viewer = new MeshCat.Viewer(pane);
    var commands = [{encoded}];
    commands.forEach(function (text) {{
      var raw = atob(text), bytes = new Uint8Array(raw.length);
      for (var i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
      viewer.handle_command_bytearray(bytes);
    }});
    window["moroMeshcat_{uid}"] = viewer;
    pane.setAttribute("data-status", "ready");
  }} catch (error) {{
    pane.setAttribute("data-status", "error");
    pane.textContent = "moro meshcat viewer: " + error;
  }}
}})();
</script>
</body></html>
"""


# ---------------------------------------------------------------------------- live viewer
def _port_open(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.settimeout(0.5)
        return probe.connect_ex((host, port)) == 0


def _connected_visualizer(zmq_url: str, web_url: str, timeout: float) -> Any:
    """A ``meshcat.Visualizer`` talking to the server at ``zmq_url`` (starting none)."""
    import meshcat
    import zmq
    from meshcat.visualizer import ViewerWindow

    class Window(ViewerWindow):
        def __init__(self) -> None:  # connect to our server; print nothing
            self.server_proc, self.zmq_url, self.web_url = None, zmq_url, web_url
            self.connect_zmq()

        def connect_zmq(self) -> None:
            super().connect_zmq()
            self.zmq_socket.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
            self.zmq_socket.setsockopt(zmq.LINGER, 0)

        def close(self) -> None:
            self.zmq_socket.close(linger=0)

    return meshcat.Visualizer(window=Window())


class LiveMeshcatViewer:
    """A meshcat server on 127.0.0.1 in a child process, and a visualizer connected to it.

    ``url`` is the page to open in a browser; ``viewer`` the ``meshcat.Visualizer``; ``scene``
    the :class:`MeshcatScene` last drawn. ``close()`` (also on ``with`` exit and on garbage
    collection) ends the server and waits until its ports are closed. The server also exits by
    itself when this Python process ends (it watches its standard input). It answers 403 to any
    request whose ``Host`` is not a loopback name with its port or whose ``Origin`` is set and
    is not one of its own pages (DNS rebinding; see :mod:`moro.adapters.meshcat_server`).
    """

    def __init__(self, timeout: float = 30.0) -> None:
        self._process = subprocess.Popen(
            [sys.executable, "-u", "-m", "moro.adapters.meshcat_server"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        )
        urls = self._read_urls(timeout)
        self.zmq_url, self.url = urls["zmq_url"], urls["web_url"]
        self.ports = (
            int(self.zmq_url.rsplit(":", 1)[1]),
            int(self.url.split(":")[2].split("/")[0]),
        )
        self.viewer = _connected_visualizer(self.zmq_url, self.url, timeout)
        self.scene: MeshcatScene | None = None

    def _read_urls(self, timeout: float) -> dict[str, str]:
        """The ``zmq_url`` and ``web_url`` the server prints; ``EngineError`` if it does not."""
        urls: dict[str, str] = {}
        deadline = time.monotonic() + timeout
        while len(urls) < 2:
            line = self._process.stdout.readline().decode("utf-8").strip()
            if not line and (self._process.poll() is not None or time.monotonic() > deadline):
                self._stop()
                raise EngineError(
                    "live",
                    True,
                    "a meshcat server that starts",
                    "the meshcat server did not start (no zmq_url/web_url printed)",
                )
            key, _, value = line.partition("=")
            if key in ("zmq_url", "web_url"):
                urls[key] = value
        return urls

    @property
    def pid(self) -> int:
        """Process id of the server."""
        return self._process.pid

    @property
    def closed(self) -> bool:
        """True once the server has ended."""
        return self._process.poll() is not None

    def clear(self) -> None:
        """Delete the robot drawn last (the tree under the Pinocchio root node)."""
        self.viewer[ROOT].delete()

    def _stop(self) -> None:
        if self._process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self._process.pid, signal.SIGTERM)
            try:
                self._process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                os.killpg(self._process.pid, signal.SIGKILL)
                self._process.wait(timeout=5)
        for stream in (self._process.stdin, self._process.stdout):
            if stream is not None and not stream.closed:
                stream.close()

    def close(self) -> None:
        """End the server and wait (up to 5 s) until its ports no longer accept connections."""
        if getattr(self, "viewer", None) is not None:
            self.viewer.window.close()
        self._stop()
        deadline = time.monotonic() + 5
        while any(_port_open(LOOPBACK, port) for port in getattr(self, "ports", ())):
            if time.monotonic() > deadline:
                raise EngineError(
                    "ports",
                    self.ports,
                    "closed ports after close()",
                    f"meshcat server ports {self.ports} still open after close()",
                )
            time.sleep(0.05)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        process = getattr(self, "_process", None)
        if process is not None and process.poll() is None:
            self._stop()

    def __repr__(self) -> str:
        return f"LiveMeshcatViewer(url={self.url!r}, closed={self.closed})"

    def _repr_html_(self) -> str:
        source = html.escape(self.url)
        return f'<iframe src="{source}" style="width:100%;height:500px;border:none"></iframe>'
