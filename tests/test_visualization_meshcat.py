"""meshcat backend: primitives on Pinocchio bodies, URDF meshes, the static page, the live server.

Independent answers: the frame origins of the numeric robot (``evaluate_robot``) for where the
primitives must sit, Pinocchio's own URDF model for the URDF robots, ``/proc/net/tcp`` for the
sockets of the live server. Screenshots go to ``test-output/visualization/``; the link check
counts pixels of the link hue (grey-green, lit, so not one exact colour).
"""

from __future__ import annotations

import base64
import re
import struct
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import umsgpack
from _chromium import (  # noqa: F401 (output_folder is a fixture)
    OUTPUT,
    UR5_A,
    UR5_B,
    needs_chromium,
    output_folder,
    remote_references,
    screenshot,
)

import moro.robots
from moro import Robot
from moro._io.example_robot_data import urdf_path
from moro.abc import q1, q2
from moro.adapters import meshcat as meshcat_adapter
from moro.errors import EngineError, InvalidFileError
from moro.visualization import RobotVisualizer, VisualizationStyle, _meshcat, evaluate_robot
from moro.visualization._scene import frame_indices

pytestmark = [
    pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated:DeprecationWarning"),
    pytest.mark.usefixtures("output_folder"),  # screenshots are written there
]


def world(numeric, q, body: int, point) -> np.ndarray:
    pin.forwardKinematics(numeric.model, numeric.data, np.asarray(q, float))
    return numeric.data.oMi[body].act(np.asarray(point, float))


def drawn_frames(robot, values):
    numeric = robot.numeric()
    return numeric, [numeric.frame_names[i] for i in frame_indices(numeric)]


def with_base() -> Robot:
    base = np.eye(4)
    base[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    base[:3, 3] = (0.2, -0.1, 0.3)
    return Robot((0.5, np.pi / 2, 0.2, q1), (0.4, 0, 0, q2), base=base)


@pytest.mark.parametrize(
    "make_robot",
    [
        moro.robots.planar_2r,
        moro.robots.ur5,
        moro.robots.puma560,
        moro.robots.stanford,
        moro.robots.panda,
        with_base,
    ],
)
def test_link_pieces_chain_through_every_frame_origin(make_robot):
    robot = make_robot()
    numeric, names = drawn_frames(robot, None)
    rng = np.random.default_rng(7)
    pieces = _meshcat.link_segments(numeric.chain, names, reach=3.0)
    for _ in range(3):
        lower, upper = np.clip(numeric.joint_limits.T, -np.pi, np.pi)
        q = rng.uniform(lower, upper)
        points = evaluate_robot(robot, q).joints
        current, visited = points[0], 1
        for body, start, end, kind in pieces:
            a, b = world(numeric, q, body, start), world(numeric, q, body, end)
            if kind == "rail":  # the rail carries the joint's zero position and its sliding child
                child = world(numeric, q, body + 1, np.zeros(3))
                for point in (current, child):
                    t = np.dot(point - a, b - a) / np.dot(b - a, b - a)
                    assert -1e-12 <= t <= 1 + 1e-12 and np.allclose(
                        a + t * (b - a), point, atol=1e-9
                    )
                current = child
                continue
            np.testing.assert_allclose(a, current, atol=1e-9)
            current = b
            while visited < len(points) and np.allclose(current, points[visited], atol=1e-9):
                visited += 1
        assert visited == len(points)


def test_primitives_sit_on_the_frames():
    robot = moro.robots.ur5()
    numeric, names = drawn_frames(robot, None)
    style = VisualizationStyle(frame_scale=0.2)
    model = meshcat_adapter.geometry_model(_meshcat.primitives(numeric.chain, names, 1.5, style))
    data = model.createData()
    pin.forwardKinematics(numeric.model, numeric.data, np.array(UR5_A))
    pin.updateGeometryPlacements(numeric.model, numeric.data, model, data)
    scene = evaluate_robot(robot, UR5_A)
    placement = {
        g.name: data.oMg[model.getGeometryId(g.name)].homogeneous for g in model.geometryObjects
    }
    for k, point in enumerate(scene.joints[1:], start=1):
        np.testing.assert_allclose(placement[f"joint{k}"][:3, 3], point, atol=1e-9)
    np.testing.assert_allclose(placement["base"], scene.frames[0].T, atol=1e-9)
    for k, frame in enumerate(scene.frames):
        for axis, name in enumerate("xyz"):
            T = placement[f"frame{k}_{name}"]
            np.testing.assert_allclose(
                T[:3, 3], frame.position + 0.1 * frame.T[:3, axis], atol=1e-9
            )
            np.testing.assert_allclose(T[:3, 2], frame.T[:3, axis], atol=1e-9)
    colors = {g.name: g.meshColor for g in model.geometryObjects}
    np.testing.assert_allclose(colors["joint1"], [1.0, 0x14 / 255, 0x93 / 255, 1.0])
    plain = meshcat_adapter.geometry_model(
        _meshcat.primitives(
            numeric.chain, names, 1.5, VisualizationStyle(show_frames=False, show_base=False)
        )
    )
    assert plain.ngeoms == len(model.geometryObjects) - 1 - 3 * len(scene.frames)


# ---------------------------------------------------------------------------- engine boundary
ENGINES = ("pinocchio", "coal", "meshcat", "pinocchio.visualize", "umsgpack", "zmq")


def test_scene_description_loads_no_engine():
    """The backend describes primitives from a Chain with numbers only: no engine is imported
    until the adapter builds the scene (``moro.adapters.meshcat`` imports its engines lazily)."""
    code = f"""
import sys
import numpy as np
import moro.visualization
from moro.chain import NumericDHRow, dh_chain
from moro.visualization import VisualizationStyle, _meshcat
from moro.adapters import meshcat

rows = [NumericDHRow(1.0, 0.0, 0.0, 0.0, "r"), NumericDHRow(0.5, 0.0, 0.0, 0.0, "r")]
chain = dh_chain(rows, "standard", base=np.eye(4), tool=np.eye(4), names=["j1", "j2"],
                 limits=[(-3.0, 3.0)] * 2, inertials=None, gravity=np.zeros(3))
shapes = _meshcat.primitives(chain, ["frame0", "frame1", "frame2"], 2.0, VisualizationStyle())
assert shapes and all(isinstance(s, meshcat.Primitive) for s in shapes)
print([m for m in {ENGINES!r} if m in sys.modules])
"""
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True
    )
    assert result.stdout.strip() == "[]"


@pytest.mark.parametrize(
    "robot",
    [moro.robots.stanford(), Robot((0, 0, -1, q1), (1, 0, 0, q2))],
    ids=["stanford", "down"],
)
def test_cylinders_join_their_end_points(robot):
    """A link cylinder's placement puts its axis (z) along the segment and its centre at the
    middle; the length is the distance. The first link of "down" runs along -z (half a turn)."""
    numeric, names = drawn_frames(robot, None)
    style = VisualizationStyle(show_frames=False, show_joints=False, show_base=False)
    shapes = {s.name: s for s in _meshcat.primitives(numeric.chain, names, 2.0, style)}
    pieces = _meshcat.link_segments(numeric.chain, names, reach=2.0)
    assert set(shapes) <= {f"{kind}{k}" for k, (_, _, _, kind) in enumerate(pieces)}
    directions = []
    for k, (body, a, b, kind) in enumerate(pieces):
        shape = shapes.get(f"{kind}{k}")
        if shape is None:  # a zero-length piece draws nothing
            assert np.linalg.norm(b - a) < 1e-9
            continue
        radius, length = shape.size
        assert shape.shape == "cylinder" and shape.body == body and radius > 0
        np.testing.assert_allclose(length, np.linalg.norm(b - a), atol=1e-12)
        R, p = shape.placement[:3, :3], shape.placement[:3, 3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(p - 0.5 * length * R[:, 2], a, atol=1e-9)
        np.testing.assert_allclose(p + 0.5 * length * R[:, 2], b, atol=1e-9)
        directions.append(R[:, 2])
    assert directions
    if robot.dof == 2:
        np.testing.assert_allclose(directions[0], [0, 0, -1], atol=1e-12)


def test_an_unloadable_mesh_is_an_engine_error(two_link_urdf):
    """coal cannot read the mesh: a moro EngineError that is still the ValueError it was."""
    (two_link_urdf.parent / "meshes" / "cube.stl").write_bytes(b"not a mesh")
    viz = RobotVisualizer(Robot.from_urdf(str(two_link_urdf)))
    with pytest.raises(EngineError, match="could not be drawn") as error:
        viz.plot([0.0, 0.0], backend="meshcat", urdf=two_link_urdf)
    assert isinstance(error.value, ValueError) and error.value.argument == "urdf"
    assert error.value.__cause__ is not None


def decoded_commands(document: str) -> list[dict]:
    block = re.search(r"var commands = \[(.*?)\];", document, re.DOTALL).group(1)
    return [
        umsgpack.unpackb(base64.b64decode(text))
        for text in re.findall(r'"([A-Za-z0-9+/=]+)"', block)
    ]


def test_static_page_starts_no_server(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the static page must not start a process or a server")

    import meshcat.visualizer

    monkeypatch.setattr(subprocess, "Popen", refuse)
    monkeypatch.setattr(meshcat.visualizer.ViewerWindow, "__init__", refuse)
    page = RobotVisualizer(moro.robots.planar_2r()).plot([0.2, 0.4], backend="meshcat")
    assert isinstance(page, _meshcat.MeshcatPage)
    assert "<html" in page.html and remote_references(page.html) == []
    commands = decoded_commands(page.html)
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {
        "/meshcat/pinocchio/visuals/joint1",
        "/meshcat/pinocchio/visuals/base",
        "/meshcat/pinocchio/visuals/link0",
    } <= objects
    transforms = {
        c["path"]: np.array(c["matrix"]).reshape(4, 4).T
        for c in commands
        if c["type"] == "set_transform"
    }
    np.testing.assert_allclose(
        transforms["/meshcat/pinocchio/visuals/joint2"][:3, 3],
        evaluate_robot(moro.robots.planar_2r(), [0.2, 0.4]).joints[2],
        atol=1e-6,
    )
    assert 'srcdoc="' in page._repr_html_() and "<iframe" in page._repr_html_()


def test_static_animation_records_every_frame(tmp_path):
    qs = np.column_stack([np.linspace(0, 1, 5), np.linspace(0, 2, 5)])
    path = RobotVisualizer(moro.robots.planar_2r()).save(
        tmp_path / "animation.html", qs, backend="meshcat"
    )
    document = Path(path).read_text(encoding="utf-8")
    (animation,) = [c for c in decoded_commands(document) if c["type"] == "set_animation"]
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    tracks = {t["name"]: t for t in clips["/meshcat/pinocchio/visuals/joint2"]["tracks"]}
    positions = [key["value"] for key in tracks[".position"]["keys"]]
    expected = [evaluate_robot(moro.robots.planar_2r(), q).joints[2] for q in qs]
    np.testing.assert_allclose(positions, expected, atol=1e-9)
    with pytest.raises(ValueError, match="one set of geometry parameters"):
        RobotVisualizer(Robot((q1 * 0 + 1, 0, 0, q1), (1, 0, 0, q2))).animate(
            [{q1: 0, q2: 0}, {q1: 0, q2: 0, moro.abc.l1: 2}], backend="meshcat"
        )


def link_hue(pixels: np.ndarray) -> np.ndarray:
    """Pixels of the lit link colour #778877: green a little above equal red and blue."""
    r, g, b = (pixels[..., k].astype(int) for k in range(3))
    return (g >= 40) & (g - r >= 0.04 * g) & (g - r <= 0.25 * g) & (np.abs(r - b) <= 0.05 * g + 3)


@needs_chromium
@pytest.mark.parametrize(
    "name, robot, config_a, config_b",
    [
        ("planar_2r", moro.robots.planar_2r(), [0.4, 0.9], [2.2, -1.7]),
        ("ur5", moro.robots.ur5(), UR5_A, UR5_B),
    ],
)
def test_static_page_screenshots(name, robot, config_a, config_b):
    viz = RobotVisualizer(robot)
    masks = []
    for label, q in (("a", config_a), ("b", config_b)):
        page = Path(viz.save(OUTPUT / f"meshcat_{name}_{label}.html", q, backend="meshcat"))
        pixels = screenshot(page, OUTPUT / f"meshcat_{name}_{label}.png", wait_ms=2500)
        mask = link_hue(pixels)
        assert 300 < mask.sum() < 0.2 * mask.size, f"{mask.sum()} link-coloured pixels in {page}"
        masks.append(mask)
    assert np.logical_xor(*masks).sum() > 0.5 * max(m.sum() for m in masks)


# ---------------------------------------------------------------------------- URDF robots
def binary_stl(half: float) -> bytes:
    """A cube of half-size ``half`` as a binary STL (12 triangles)."""
    corners = np.array(
        [[x, y, z] for x in (-half, half) for y in (-half, half) for z in (-half, half)]
    )
    faces = [
        (0, 1, 3),
        (0, 3, 2),
        (4, 6, 7),
        (4, 7, 5),
        (0, 4, 5),
        (0, 5, 1),
        (2, 3, 7),
        (2, 7, 6),
        (0, 2, 6),
        (0, 6, 4),
        (1, 5, 7),
        (1, 7, 3),
    ]
    body = b"".join(
        struct.pack("<12fH", 0, 0, 0, *corners[a], *corners[b], *corners[c], 0) for a, b, c in faces
    )
    return b"\0" * 80 + struct.pack("<I", len(faces)) + body


MESH = '<mesh filename="package://two_link/meshes/cube.stl"'
URDF = f"""<robot name="two_link">
  <material name="orange"><color rgba="1 0.5 0 1"/></material>
  <link name="base_link"/>
  <link name="arm"><visual><origin xyz="0.25 0 0"/>
    <geometry>{MESH} scale="2.5 0.5 0.5"/></geometry><material name="orange"/></visual></link>
  <link name="forearm"><visual>
    <geometry>{MESH}/></geometry><material name="orange"/></visual></link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base_link"/><child link="arm"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="continuous"><parent link="arm"/><child link="forearm"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 1 0"/></joint>
  <joint name="flange" type="fixed"><parent link="forearm"/><child link="tip"/>
    <origin xyz="0.4 0 0"/></joint>
</robot>
"""


@pytest.fixture
def two_link_urdf(tmp_path) -> Path:
    package = tmp_path / "two_link"
    (package / "meshes").mkdir(parents=True)
    (package / "meshes" / "cube.stl").write_bytes(binary_stl(0.1))
    path = package / "two_link.urdf"
    path.write_text(URDF, encoding="utf-8")
    return path


def test_urdf_robot_frames_and_meshes(two_link_urdf):
    robot = Robot.from_urdf(str(two_link_urdf))
    model = pin.buildModelFromUrdf(str(two_link_urdf))
    data = model.createData()
    tip = model.getFrameId("tip")
    viz = RobotVisualizer(robot)
    for q in ([0.0, 0.0], [0.7, -1.1], [-2.0, 2.5]):
        pin.framesForwardKinematics(model, data, np.array([q[0], np.cos(q[1]), np.sin(q[1])]))
        scene = evaluate_robot(robot, q)
        np.testing.assert_allclose(scene.joints[-1], data.oMf[tip].translation, atol=1e-9)
        _, ax = viz.plot(q)
        np.testing.assert_allclose(
            np.column_stack(ax.lines[0].get_data_3d())[-1], data.oMf[tip].translation, atol=1e-9
        )
    page = viz.plot([0.7, -1.1], backend="meshcat", urdf=two_link_urdf)
    commands = decoded_commands(page.html)
    meshes = [
        c
        for c in commands
        if c["type"] == "set_object"
        and "geometries" in c["object"]
        and c["object"]["geometries"][0].get("format") == "stl"
    ]
    assert len(meshes) == 2
    transforms = {
        c["path"]: np.array(c["matrix"]).reshape(4, 4).T
        for c in commands
        if c["type"] == "set_transform"
    }
    pin.framesForwardKinematics(model, data, np.array([0.7, np.cos(-1.1), np.sin(-1.1)]))
    forearm = transforms[
        next(p for p in transforms if p.startswith("/meshcat/pinocchio/visuals/forearm"))
    ]
    np.testing.assert_allclose(
        forearm[:3, 3], data.oMi[model.getJointId("elbow")].translation, atol=1e-6
    )
    with pytest.raises(ValueError, match="urdf"):
        viz.plot([0, 0], backend="meshcat", urdf=two_link_urdf.parent / "missing.urdf")


@needs_chromium
def test_ur5_urdf_meshes_page():
    viz = RobotVisualizer(Robot.from_urdf("ur5"))
    page = Path(
        viz.save(OUTPUT / "meshcat_ur5_urdf.html", UR5_A, backend="meshcat", urdf=urdf_path("ur5"))
    )
    document = page.read_text(encoding="utf-8")
    assert remote_references(document) == [] and document.count("_meshfile") >= 7
    pixels = screenshot(page, OUTPUT / "meshcat_ur5_urdf.png", wait_ms=3000).astype(int)
    # meshcat's background is a vertical gradient: foreground pixels differ from their row's median
    background = np.median(pixels, axis=1, keepdims=True)
    foreground = np.abs(pixels - background).max(axis=-1) > 40
    assert foreground.mean() > 0.03, f"only {foreground.mean():.2%} of {page} shows the robot"


# ---------------------------------------------------------------------------- live viewer
def listening_sockets(pid: int) -> list[tuple[str, int]]:
    """(address, port) of the TCP sockets in LISTEN state owned by process ``pid``."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = fd.readlink().as_posix()
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # 0A: LISTEN
                address, port = fields[1].split(":")
                if len(address) == 8:
                    address = ".".join(str(b) for b in bytes.fromhex(address)[::-1])
                found.append((address, int(port, 16)))
    return found


def listening_ports() -> set[int]:
    ports = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A":
                ports.add(int(fields[1].split(":")[1], 16))
    return ports


def test_live_viewer_listens_on_loopback_and_leaves_nothing():
    viz = RobotVisualizer(moro.robots.planar_2r())
    live = viz.plot([0.3, 0.6], backend="meshcat", live=True)
    try:
        assert isinstance(live, _meshcat.LiveMeshcatViewer) and live.url.startswith(
            "http://127.0.0.1:"
        )
        sockets = listening_sockets(live.pid)
        assert sockets and all(address == "127.0.0.1" for address, _ in sockets), sockets
        assert set(live.ports) <= {port for _, port in sockets}
        with urllib.request.urlopen(live.url, timeout=10) as response:
            assert response.status == 200 and b"MeshCat" in response.read()
        again = viz.animate([[0, 0], [0.5, 0.5]], backend="meshcat", live=True)
        assert again is live and live.scene is not None
    finally:
        viz.close()
    assert live.closed
    assert not set(live.ports) & listening_ports()
    assert (
        not Path(f"/proc/{live.pid}").exists()
        or "zombie" in Path(f"/proc/{live.pid}/status").read_text()
    )


def test_live_server_ends_with_its_python_process():
    script = (
        "from moro.visualization._meshcat import LiveMeshcatViewer\n"
        "viewer = LiveMeshcatViewer()\n"
        "print(viewer.pid, *viewer.ports, flush=True)\n"
        "import os; os._exit(0)\n"  # no close(), no atexit: the server must notice by itself
    )
    result = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=60, check=True
    )
    pid, *ports = (int(x) for x in result.stdout.split())
    deadline = time.monotonic() + 10
    while Path(f"/proc/{pid}").exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not Path(f"/proc/{pid}").exists(), "the meshcat server outlived its parent"
    assert not set(ports) & listening_ports()


@pytest.mark.parametrize(
    "mesh",
    ["file:///etc/passwd", "/etc/hostname", "../outside.stl", "package://etc/passwd"],
)
def test_meshes_outside_the_urdf_package_are_refused(two_link_urdf, mesh):
    """A URDF drawn in meshcat reads meshes only under its folder and its package (a shared
    page would otherwise embed any file of the disk), unless the caller opts in."""
    (two_link_urdf.parent.parent / "outside.stl").write_bytes(binary_stl(0.1))
    hostile = two_link_urdf.with_name("hostile.urdf")
    hostile.write_text(URDF.replace("package://two_link/meshes/cube.stl", mesh), encoding="utf-8")
    viz = RobotVisualizer(Robot.from_urdf(str(two_link_urdf)))
    with pytest.raises(InvalidFileError, match="mesh") as error:
        viz.plot([0.0, 0.0], backend="meshcat", urdf=hostile)
    assert error.value.argument == "mesh"
    if mesh == "../outside.stl":  # a real mesh: drawn once the caller allows any path
        page = viz.plot([0.0, 0.0], backend="meshcat", urdf=hostile, allow_any_mesh_path=True)
        assert "set_object" in str(decoded_commands(page.html))


def test_a_urdf_limit_without_effort_is_drawn(tmp_path):
    """moro's import accepts a <limit> without effort; the meshcat path must draw it too (it
    used to fail in Pinocchio's URDF parser, with C++ messages on stderr)."""
    path = tmp_path / "no_effort.urdf"
    path.write_text(
        '<robot name="a"><link name="base"/><link name="l1"><visual><geometry>'
        '<box size="0.1 0.1 0.1"/></geometry></visual></link><joint name="j1" type="revolute">'
        '<parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" velocity="1"/></joint></robot>',
        encoding="utf-8",
    )
    page = RobotVisualizer(Robot.from_urdf(str(path))).plot([0.1], backend="meshcat", urdf=path)
    boxes = [
        c
        for c in decoded_commands(page.html)
        if c["type"] == "set_object" and "geometries" in c["object"]
    ]
    assert boxes


def _stl_meshes(commands: list[dict]) -> list[dict]:
    return [
        c
        for c in commands
        if c["type"] == "set_object"
        and "geometries" in c["object"]
        and c["object"]["geometries"][0].get("format") == "stl"
    ]


def test_a_robot_imported_with_meshes_is_drawn_with_them_without_the_urdf(two_link_urdf):
    """robot.meshes (kept by from_urdf) on the numeric model's bodies: each mesh where
    Pinocchio's model of the file puts its link, times the visual origin and scale."""
    robot = Robot.from_urdf(two_link_urdf)
    assert [m.path is not None for m in robot.meshes] == [True, True]
    q = [0.7, -1.1]
    commands = decoded_commands(RobotVisualizer(robot).plot(q, backend="meshcat").html)
    assert len(_stl_meshes(commands)) == 2
    assert not any(c["type"] == "set_object" and "cylinder" in str(c) for c in commands)
    model = pin.buildModelFromUrdf(str(two_link_urdf))
    data = model.createData()
    pin.forwardKinematics(model, data, np.array([q[0], np.cos(q[1]), np.sin(q[1])]))
    arm = data.oMi[model.getJointId("shoulder")].homogeneous
    arm = arm @ np.array([[2.5, 0, 0, 0.25], [0, 0.5, 0, 0], [0, 0, 0.5, 0], [0, 0, 0, 1]])
    expected = {"mesh0": arm, "mesh1": data.oMi[model.getJointId("elbow")].homogeneous}
    transforms = {
        c["path"].rsplit("/", 1)[-1]: np.array(c["matrix"]).reshape(4, 4).T
        for c in commands
        if c["type"] == "set_transform" and "/visuals/mesh" in c["path"]
    }
    assert sorted(transforms) == ["mesh0", "mesh1"]
    for name, H in expected.items():
        np.testing.assert_allclose(transforms[name], H, atol=1e-9)


def test_meshes_without_a_trusted_file_are_named_and_not_drawn(two_link_urdf):
    robot = Robot.from_urdf(two_link_urdf.read_text())  # text: package:// found nowhere
    assert [m.path for m in robot.meshes] == [None, None]
    with pytest.warns(UserWarning, match="meshcat draws no file for the meshes.*cube.stl"):
        page = RobotVisualizer(robot).plot([0.0, 0.0], backend="meshcat")
    assert _stl_meshes(decoded_commands(page.html)) == []  # the primitives instead
