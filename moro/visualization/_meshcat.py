"""meshcat backend: the robot drawn by Pinocchio's ``MeshcatVisualizer``.

A DH robot is drawn with primitives attached to the bodies of its numeric (Pinocchio) model:
cylinders for the links between consecutive frame origins, spheres for the joints, a box for the
base and thin red/green/blue cylinders for the frame axes. A robot described by a URDF file is
drawn with the file's visual meshes. Two modes:

- static (:func:`static_page`): the viewer commands are recorded, no server is started and no
  port opened, and embedded with meshcat's bundled viewer script into one offline HTML page;
- live (:class:`LiveMeshcatViewer`): a meshcat server in a child process listening on 127.0.0.1
  only; ``close()`` ends it and checks that its ports are gone.

Poses are in the world frame (z up), lengths in metres.
"""

from __future__ import annotations

import base64
import html
import itertools
import os
import secrets
import signal
import socket
import subprocess
import sys
import time
from functools import lru_cache
from pathlib import Path
from typing import Self

import numpy as np

from moro.visualization._scene import VisualizationStyle

__all__ = ["LiveMeshcatViewer", "MeshcatPage", "MeshcatScene", "static_page"]

_ROOT = "pinocchio"
_AXIS_COLORS = ((1.0, 0.0, 0.0, 1.0), (0.0, 0.67, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0))


def _rgba(color) -> np.ndarray:
    from matplotlib.colors import to_rgba

    return np.array(to_rgba(color), dtype=float)


# ---------------------------------------------------------------------------- primitives
def _segment_object(name: str, body: int, a, b, radius: float, color):
    """A cylinder from ``a`` to ``b`` (body coordinates), or None when they coincide."""
    import coal
    import pinocchio as pin

    a, b = np.asarray(a, float), np.asarray(b, float)
    length = float(np.linalg.norm(b - a))
    if length < 1e-9:
        return None
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), (b - a) / length).matrix()
    placement = pin.SE3(rotation, (a + b) / 2)
    geometry = pin.GeometryObject(name, body, placement, coal.Cylinder(radius, length))
    geometry.meshColor = _rgba(color)
    return geometry


def _sphere_object(name: str, body: int, center, radius: float, color):
    import coal
    import pinocchio as pin

    geometry = pin.GeometryObject(
        name, body, pin.SE3(np.eye(3), np.asarray(center, float)), coal.Sphere(radius)
    )
    geometry.meshColor = _rgba(color)
    return geometry


def _box_object(name: str, body: int, placement: np.ndarray, size: float, color):
    import coal
    import pinocchio as pin

    geometry = pin.GeometryObject(name, body, pin.SE3(placement), coal.Box(size, size, size))
    geometry.meshColor = _rgba(color)
    return geometry


def _on_axis(point: np.ndarray, axis: np.ndarray) -> bool:
    return float(np.linalg.norm(point - point.dot(axis) * axis)) < 1e-9


def _apply(transform: np.ndarray, point) -> np.ndarray:
    return transform[:3, :3] @ np.asarray(point, float) + transform[:3, 3]


def link_segments(
    chain, frame_names: list[str], reach: float
) -> list[tuple[int, np.ndarray, np.ndarray, str]]:
    """Rigid pieces ``(body, start, end, kind)`` of the polyline through the frame origins.

    Consecutive origins ``A`` (on body ``j-1``) and ``B`` (on body ``j``) are joined by one
    cylinder on the body in which both stay fixed: body ``j-1`` when joint ``j`` is revolute and
    ``B`` is on its axis, body ``j`` when ``A`` is. Otherwise the piece splits at the joint
    origin; a prismatic joint adds a rail (kind ``"rail"``) on the parent body along its axis,
    over its limits clipped to ``±reach``. Points are in body (joint frame) coordinates.
    """
    points = [
        (chain.frame(name).parent, chain.frame(name).placement[:3, 3]) for name in frame_names
    ]
    pieces = []
    for (body_a, a), (body_b, b) in itertools.pairwise(points):
        if body_a == body_b:
            pieces.append((body_a, a, b, "link"))
            continue
        if body_b == body_a + 1:
            joint = chain.joints[body_b - 1]
            placement, axis = joint.placement, np.asarray(joint.axis, float)
            inverse = np.linalg.inv(placement)
            if joint.kind == "revolute" and _on_axis(b, axis):
                pieces.append((body_a, a, _apply(placement, b), "link"))
                continue
            if joint.kind == "revolute" and _on_axis(_apply(inverse, a), axis):
                pieces.append((body_b, _apply(inverse, a), b, "link"))
                continue
        start = a
        for body in range(body_a, body_b):
            joint = chain.joints[body]
            origin = joint.placement[:3, 3]
            pieces.append((body, start, origin, "link"))
            if joint.kind == "prismatic":
                axis = joint.placement[:3, :3] @ np.asarray(joint.axis, float)
                low, high = max(min(joint.lower, 0.0), -reach), min(max(joint.upper, 0.0), reach)
                pieces.append((body, origin + low * axis, origin + high * axis, "rail"))
            start = np.zeros(3)
        pieces.append((body_b, start, b, "link"))
    return pieces


def primitive_model(numeric, frame_names: list[str], dimension: float, style: VisualizationStyle):
    """A Pinocchio ``GeometryModel`` drawing ``numeric``'s chain with primitives."""
    import pinocchio as pin

    chain = numeric.chain
    frame_scale, joint_size, base_size = style.resolved(dimension)
    link_radius = 0.004 * dimension * style.link_linewidth
    objects = []
    if style.show_links:
        for k, (body, a, b, kind) in enumerate(link_segments(chain, frame_names, dimension)):
            radius = link_radius if kind == "link" else 0.5 * link_radius
            objects.append(_segment_object(f"{kind}{k}", body, a, b, radius, style.link_color))
    frames = [chain.frame(name) for name in frame_names]
    if style.show_joints:
        for k, frame in enumerate(frames[1:], start=1):
            objects.append(
                _sphere_object(
                    f"joint{k}",
                    frame.parent,
                    frame.placement[:3, 3],
                    joint_size / 2,
                    style.joint_color,
                )
            )
    if style.show_base:
        objects.append(
            _box_object("base", frames[0].parent, frames[0].placement, base_size, style.base_color)
        )
    if style.show_frames:
        for k, frame in enumerate(frames):
            origin = frame.placement[:3, 3]
            for axis, color in enumerate(_AXIS_COLORS):
                tip = origin + frame_scale * frame.placement[:3, axis]
                objects.append(
                    _segment_object(
                        f"frame{k}_{'xyz'[axis]}",
                        frame.parent,
                        origin,
                        tip,
                        0.03 * frame_scale,
                        color,
                    )
                )
    model = pin.GeometryModel()
    for geometry in objects:
        if geometry is not None:
            model.addGeometryObject(geometry)
    return model


# ---------------------------------------------------------------------------- URDF files
@lru_cache(maxsize=8)
def _urdf_models(path: str, package_dirs: tuple[str, ...]):
    import pinocchio as pin

    model = pin.buildModelFromUrdf(path)
    visual = pin.buildGeomFromUrdf(
        model, path, pin.GeometryType.VISUAL, package_dirs=list(package_dirs)
    )
    return model, visual


def urdf_configuration_map(model, joint_names: list[str]):
    """A function mapping the robot's joint vector onto ``model``'s configuration.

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
            raise ValueError(f"urdf has no joints named {missing}; its joints are {names}")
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
class _RecordingWindow:
    """A meshcat window that keeps the encoded commands instead of sending them."""

    def __init__(self):
        self.commands: list[bytes] = []

    def send(self, command) -> None:
        import umsgpack

        self.commands.append(umsgpack.packb(command.lower()))

    def close(self) -> None:
        pass


class MeshcatScene:
    """A robot in a meshcat viewer: Pinocchio model, visual geometry and configuration map."""

    def __init__(self, viewer, model, visual_model, configuration, dimension: float):
        import pinocchio as pin
        from pinocchio.visualize import MeshcatVisualizer

        self._pin = pin
        self.configuration = configuration
        self.visualizer = MeshcatVisualizer(model, None, visual_model)
        self.visualizer.initViewer(viewer=viewer)
        self.visualizer.loadViewerModel(rootNodeName=_ROOT)
        self.set_camera(dimension)

    def set_camera(self, dimension: float) -> None:
        """Camera at about 1.4 ``dimension`` from the origin, looking from (1, -1, 0.8)."""
        x, y, z = 0.85 * dimension * np.array([1.0, -1.0, 0.8])
        # the camera node lives in meshcat's y-up frame: world (x, y, z) is (x, z, -y) there
        self.visualizer.viewer["/Cameras/default/rotated/<object>"].set_property(
            "position", [x, z, -y]
        )

    def show(self, q: np.ndarray) -> None:
        """Place the bodies at the robot configuration ``q`` (dof,)."""
        self.visualizer.display(self.configuration(q))

    def animate(
        self, qs: list[np.ndarray], fps: float, play: bool = True, repetitions: int = 1
    ) -> None:
        """Record a meshcat animation with one frame per configuration, ``fps`` frames a second."""
        from meshcat.animation import Animation

        pin, viz = self._pin, self.visualizer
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


def build_scene(
    viewer, robot, numeric, frame_names, dimension, style, urdf=None, package_dirs=None
) -> MeshcatScene:
    """The meshcat scene of ``robot``: primitives from ``numeric``, or the meshes of ``urdf``.

    ``package_dirs`` are the folders in which ``package://`` mesh paths of the URDF resolve;
    by default every folder above the URDF file.
    """
    if urdf is None:
        model = numeric.model
        return MeshcatScene(
            viewer,
            model,
            primitive_model(numeric, frame_names, dimension, style),
            lambda q: q,
            dimension,
        )
    path = os.fspath(urdf)
    if not os.path.isfile(path):
        raise ValueError(f"urdf must be the path of a URDF file, got {path!r} (no such file)")
    path = os.path.abspath(path)
    if package_dirs is None:  # package://NAME/... resolves in a folder above the file
        package_dirs = [os.fspath(p) for p in Path(path).parents]
    model, visual = _urdf_models(path, tuple(os.fspath(d) for d in package_dirs))
    return MeshcatScene(
        viewer, model, visual, urdf_configuration_map(model, robot.joint_names), dimension
    )


# ---------------------------------------------------------------------------- static page
@lru_cache(maxsize=1)
def _viewer_script() -> str:
    import meshcat

    path = os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist", "main.min.js")
    with open(path, encoding="utf-8") as file:
        return file.read()


class MeshcatPage:
    """A recorded meshcat scene as one offline HTML document (``html``).

    ``save(path)`` writes it; in a notebook it shows in an isolated ``iframe``.
    """

    def __init__(self, document: str, width: int, height: int):
        self.html = document
        self.width, self.height = width, height

    def save(self, path) -> str:
        """Write the page to ``path`` (UTF-8) and return the path."""
        with open(path, "w", encoding="utf-8") as file:
            file.write(self.html)
        return os.fspath(path)

    def _repr_html_(self) -> str:
        source = html.escape(self.html, quote=True)
        return (
            f'<iframe srcdoc="{source}" style="width:{self.width}px;height:{self.height}px;border:none" '
            'title="moro meshcat viewer"></iframe>'
        )


def static_page(
    commands: list[bytes], width: int = 800, height: int = 600, title: str = "moro robot"
) -> MeshcatPage:
    """The page replaying the recorded viewer ``commands`` with meshcat's bundled viewer."""
    uid = secrets.token_hex(6)
    encoded = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in commands)
    document = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ margin: 0; }} #moro-meshcat-{uid} {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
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
    return MeshcatPage(document, width, height)


def recording_viewer():
    """A ``meshcat.Visualizer`` that records its commands (no server, no port)."""
    import meshcat

    window = _RecordingWindow()
    return meshcat.Visualizer(window=window), window


# ---------------------------------------------------------------------------- live viewer
def _port_open(host: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.settimeout(0.5)
        return probe.connect_ex((host, port)) == 0


class LiveMeshcatViewer:
    """A meshcat server on 127.0.0.1 in a child process, and a visualizer connected to it.

    ``url`` is the page to open in a browser. ``close()`` (also on ``with`` exit) ends the
    server and waits until its ports are closed. The server also exits by itself when this
    Python process ends (it watches its standard input).
    """

    def __init__(self, timeout: float = 30.0):
        import meshcat
        import zmq
        from meshcat.visualizer import ViewerWindow

        self._process = subprocess.Popen(
            [sys.executable, "-u", "-m", "moro.adapters.meshcat_server"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
        )
        urls = {}
        deadline = time.monotonic() + timeout
        while len(urls) < 2:
            line = self._process.stdout.readline().decode("utf-8").strip()
            if not line and (self._process.poll() is not None or time.monotonic() > deadline):
                self._stop()
                raise RuntimeError("the meshcat server did not start (no zmq_url/web_url printed)")
            key, _, value = line.partition("=")
            if key in ("zmq_url", "web_url"):
                urls[key] = value
        self.zmq_url, self.url = urls["zmq_url"], urls["web_url"]
        self.ports = (
            int(self.zmq_url.rsplit(":", 1)[1]),
            int(self.url.split(":")[2].split("/")[0]),
        )

        class Window(ViewerWindow):
            def __init__(self, zmq_url, web_url):  # connect to our server; print nothing
                self.server_proc, self.zmq_url, self.web_url = None, zmq_url, web_url
                self.connect_zmq()

            def connect_zmq(self):
                super().connect_zmq()
                self.zmq_socket.setsockopt(zmq.RCVTIMEO, int(timeout * 1000))
                self.zmq_socket.setsockopt(zmq.LINGER, 0)

            def close(self):
                self.zmq_socket.close(linger=0)

        self.viewer = meshcat.Visualizer(window=Window(self.zmq_url, self.url))
        self.scene: MeshcatScene | None = None

    @property
    def pid(self) -> int:
        return self._process.pid

    @property
    def closed(self) -> bool:
        return self._process.poll() is not None

    def _stop(self) -> None:
        if self._process.poll() is None:
            try:
                os.killpg(self._process.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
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
        while any(_port_open("127.0.0.1", port) for port in getattr(self, "ports", ())):
            if time.monotonic() > deadline:
                raise RuntimeError(f"meshcat server ports {self.ports} still open after close()")
            time.sleep(0.05)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        process = getattr(self, "_process", None)
        if process is not None and process.poll() is None:
            self._stop()

    def __repr__(self) -> str:
        return f"LiveMeshcatViewer(url={self.url!r}, closed={self.closed})"

    def _repr_html_(self) -> str:
        return f'<iframe src="{html.escape(self.url)}" style="width:100%;height:500px;border:none"></iframe>'
