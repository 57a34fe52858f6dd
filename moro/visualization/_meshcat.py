"""meshcat backend: what to draw of a robot, handed to :mod:`moro.adapters.meshcat`.

A DH robot is drawn with primitives attached to the bodies of its numeric (Pinocchio) model:
cylinders for the links between consecutive frame origins, spheres for the joints, a box for the
base and thin red/green/blue cylinders for the frame axes (:func:`primitives`). A robot with
visual meshes (``robot.meshes``, kept by ``Robot.from_urdf``) is drawn with them on the same
bodies, and its frame axes; a URDF file given as ``urdf=`` is drawn with the file's own meshes.
The adapter makes the engine objects; two modes:

- static (:func:`static_page`): the viewer commands are recorded, no server is started and no
  port opened, and embedded with meshcat's bundled viewer script into one offline HTML page;
- live (:class:`LiveMeshcatViewer`): a meshcat server in a child process listening on 127.0.0.1
  only; ``close()`` ends it and checks that its ports are gone.

Poses are in the world frame (z up), lengths in metres.
"""

from __future__ import annotations

import html
import itertools
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from moro._model import checks
from moro._numeric.resolver import numeric_robot
from moro.adapters.meshcat import (
    LiveMeshcatViewer,
    MeshcatScene,
    MeshFile,
    Primitive,
    geometry_model,
    recording_viewer,
    static_document,
    urdf_configuration_map,
    urdf_models,
)
from moro.chain import Chain
from moro.errors import InvalidTypeError, InvalidValueError
from moro.visualization._scene import (
    VisualizationStyle,
    checked_style,
    evaluate_configurations,
    frame_indices,
)

if TYPE_CHECKING:
    from moro.core import Robot
    from moro.numeric import NumericRobot

__all__ = [
    "LiveMeshcatViewer",
    "MeshcatPage",
    "RobotDrawing",
    "build_scene",
    "link_segments",
    "play",
    "primitives",
    "recording_viewer",
    "robot_drawing",
    "static_page",
    "urdf_file",
]

_AXIS_COLORS = ((1.0, 0.0, 0.0, 1.0), (0.0, 0.67, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0))


def _rgba(color: Any) -> tuple[float, float, float, float]:
    from matplotlib.colors import to_rgba

    return tuple(float(c) for c in to_rgba(color))


# ---------------------------------------------------------------------------- primitives
def _rotation_z_to(direction: np.ndarray) -> np.ndarray:
    """The smallest rotation (3x3) taking the z axis onto the unit vector ``direction``."""
    z = np.array([0.0, 0.0, 1.0])
    cosine = float(direction @ z)
    if cosine < -1.0 + 1e-12:  # opposite: half a turn about x
        return np.diag([1.0, -1.0, -1.0])
    v = np.cross(z, direction)
    skew = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + skew + skew @ skew / (1.0 + cosine)


def _segment(name: str, body: int, a, b, radius: float, rgba) -> Primitive | None:
    """A cylinder from ``a`` to ``b`` (body coordinates), or None when they coincide."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    length = float(np.linalg.norm(b - a))
    if length < 1e-9:
        return None
    placement = np.eye(4)
    placement[:3, :3] = _rotation_z_to((b - a) / length)
    placement[:3, 3] = (a + b) / 2
    return Primitive(name, body, "cylinder", (radius, length), placement, rgba)


def _sphere(name: str, body: int, center, radius: float, rgba) -> Primitive:
    placement = np.eye(4)
    placement[:3, 3] = center
    return Primitive(name, body, "sphere", (radius,), placement, rgba)


def _on_axis(point: np.ndarray, axis: np.ndarray) -> bool:
    return float(np.linalg.norm(point - point.dot(axis) * axis)) < 1e-9


def _apply(transform: np.ndarray, point) -> np.ndarray:
    return transform[:3, :3] @ np.asarray(point, float) + transform[:3, 3]


def link_segments(
    chain: Chain, frame_names: list[str], reach: float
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


def primitives(
    chain: Chain,
    frame_names: Sequence[str],
    dimension: float,
    style: VisualizationStyle,
    meshes_drawn: bool = False,
) -> list[Primitive]:
    """The shapes drawing ``chain`` (a :class:`moro.chain.Chain`) through ``frame_names``.

    Links are cylinders of radius ``0.004 dimension link_linewidth`` (rails half as thick),
    joints spheres of diameter ``joint_size``, the base a cube of edge ``base_size`` at frame
    {0}, frame axes red/green/blue cylinders of length ``frame_scale`` (sizes from
    :meth:`VisualizationStyle.resolved`, metres). Placements are in body coordinates. With
    ``meshes_drawn`` (the robot's meshes show it) only the frame axes are drawn.
    """
    frame_scale, joint_size, base_size = style.resolved(dimension)
    link_radius = 0.004 * dimension * style.link_linewidth
    shapes: list[Primitive | None] = []
    if meshes_drawn:
        style = replace(style, show_links=False, show_joints=False, show_base=False)
    if style.show_links:
        link_rgba = _rgba(style.link_color)
        for k, (body, a, b, kind) in enumerate(link_segments(chain, frame_names, dimension)):
            radius = link_radius if kind == "link" else 0.5 * link_radius
            shapes.append(_segment(f"{kind}{k}", body, a, b, radius, link_rgba))
    frames = [chain.frame(name) for name in frame_names]
    if style.show_joints:
        joint_rgba = _rgba(style.joint_color)
        for k, frame in enumerate(frames[1:], start=1):
            center = frame.placement[:3, 3]
            shapes.append(_sphere(f"joint{k}", frame.parent, center, joint_size / 2, joint_rgba))
    if style.show_base:
        base = frames[0]
        size = (base_size,) * 3
        shapes.append(
            Primitive("base", base.parent, "box", size, base.placement, _rgba(style.base_color))
        )
    if style.show_frames:
        for k, frame in enumerate(frames):
            origin = frame.placement[:3, 3]
            for axis, rgba in enumerate(_AXIS_COLORS):
                tip = origin + frame_scale * frame.placement[:3, axis]
                name = f"frame{k}_{'xyz'[axis]}"
                shapes.append(_segment(name, frame.parent, origin, tip, 0.03 * frame_scale, rgba))
    return [shape for shape in shapes if shape is not None]


MESH_SUFFIXES = (".dae", ".obj", ".stl")  # the mesh files meshcat's viewer reads


def visual_meshes(chain: Chain) -> list[MeshFile]:
    """The chain's visual meshes meshcat can draw: files found and trusted on import (``path``)
    that exist and that meshcat reads (``MESH_SUFFIXES``); a ``UserWarning`` names the others."""
    drawn, skipped = [], []
    for k, mesh in enumerate(m for m in chain.meshes if m.kind == "visual"):
        path = mesh.path
        if path is not None and Path(path).suffix.lower() in MESH_SUFFIXES and Path(path).is_file():
            drawn.append(MeshFile(f"mesh{k}", mesh.parent, path, mesh.scale, mesh.placement))
        else:
            skipped.append(mesh.filename)
    if skipped:
        warnings.warn(
            f"meshcat draws no file for the meshes {skipped}: not found, not under the URDF's "
            "folder or package_dirs, or not .dae, .obj or .stl",
            UserWarning,
            stacklevel=5,
        )
    return drawn


def urdf_file(urdf: Any) -> str:
    """The absolute path of the URDF file ``urdf`` (``str`` or path-like)."""
    try:
        path = os.fspath(urdf)
    except TypeError:
        raise InvalidTypeError("urdf", urdf, "the path of a URDF file (str or path-like)") from None
    if not os.path.isfile(path):
        raise InvalidValueError(
            "urdf",
            path,
            "the path of a URDF file",
            f"urdf must be the path of a URDF file, got {path!r} (no such file)",
        )
    return os.path.abspath(path)


@dataclass(frozen=True)
class RobotDrawing:
    """What to draw of a robot: its numeric model, the drawn frames, the scene size (m), the
    joint configurations ``qs`` (each ``(dof,)``) and the style."""

    joint_names: Sequence[str]
    numeric: NumericRobot
    frame_names: list[str]
    dimension: float
    qs: list[np.ndarray]
    style: VisualizationStyle


def robot_drawing(
    robot: Robot, configurations: list[tuple[np.ndarray, dict]], style: VisualizationStyle | None
) -> RobotDrawing:
    """The drawing of ``robot`` at ``configurations`` (``(q, parameters)`` pairs), all of one
    parameter set (a meshcat scene has one geometry)."""
    from moro._model.parameters import checked_parameters

    style = checked_style(style)
    keys = {frozenset(checked_parameters(values).items()) for _, values in configurations}
    if len(keys) > 1:
        raise InvalidValueError(
            "num_vals_list",
            configurations,
            "one set of geometry parameters",
            "a meshcat animation needs one set of geometry parameters for every configuration",
        )
    scenes = evaluate_configurations(robot, configurations)
    numeric = numeric_robot(robot, configurations[0][1])
    frame_names = [numeric.frame_names[i] for i in frame_indices(numeric)]
    dimension = max(scene.dimension for scene in scenes)
    qs = [q for q, _ in configurations]
    return RobotDrawing(robot.joint_names, numeric, frame_names, dimension, qs, style)


def build_scene(
    viewer: Any,
    drawing: RobotDrawing,
    urdf: Any = None,
    package_dirs: Sequence[Any] | None = None,
    allow_any_mesh_path: bool = False,
) -> MeshcatScene:
    """The meshcat scene of a drawing: its robot's visual meshes (:func:`visual_meshes`) or
    primitives on its numeric model, or ``urdf``'s meshes.

    ``package_dirs`` are the folders in which ``package://`` mesh paths of the URDF resolve (by
    default every folder above the URDF file, for packages that hold the URDF); meshes are read
    only under the URDF's folder and those package folders unless ``allow_any_mesh_path``; URDF
    joints match the robot's by name. The camera sits at ``0.85 dimension (1, -1, 0.8)`` (world
    frame, m).
    """
    camera = 0.85 * drawing.dimension * np.array([1.0, -1.0, 0.8])
    if urdf is None:
        numeric = drawing.numeric
        meshes = visual_meshes(numeric.chain) if drawing.style.show_links else []
        shapes = primitives(
            numeric.chain, drawing.frame_names, drawing.dimension, drawing.style, bool(meshes)
        )
        model = geometry_model(shapes, meshes)
        return MeshcatScene(viewer, numeric.model, model, None, camera)
    path = urdf_file(urdf)
    checks.flag(allow_any_mesh_path, "allow_any_mesh_path")
    given = package_dirs is not None
    if not given:  # package://NAME/... resolves in a folder above the file
        package_dirs = Path(path).parents
    from moro.adapters.urdf import mesh_files  # lxml: only when a URDF is drawn

    mesh_files(path, package_dirs, allow_any_mesh_path, trusted_dirs=given)
    model, visual = urdf_models(path, tuple(os.fspath(d) for d in package_dirs))
    configuration = urdf_configuration_map(model, drawing.joint_names)
    return MeshcatScene(viewer, model, visual, configuration, camera)


def play(
    viewer: Any,
    drawing: RobotDrawing,
    *,
    animated: bool,
    urdf: Any = None,
    package_dirs: Sequence[Any] | None = None,
    allow_any_mesh_path: bool = False,
    interval: float = 100,
    autoplay: bool = True,
    repetitions: int = 1,
) -> MeshcatScene:
    """Draw ``drawing`` in ``viewer``: its first configuration, or (``animated``) a meshcat
    animation of all of them, ``interval`` ms apart, played ``repetitions`` times."""
    checks.positive_number(interval, "interval", wrong_type=InvalidValueError)
    scene = build_scene(viewer, drawing, urdf, package_dirs, allow_any_mesh_path)
    if animated:
        scene.animate(drawing.qs, fps=1000.0 / interval, play=autoplay, repetitions=repetitions)
    else:
        scene.show(drawing.qs[0])
    return scene


# ---------------------------------------------------------------------------- static page
class MeshcatPage:
    """A recorded meshcat scene as one offline HTML document (``html``).

    ``save(path)`` writes it; in a notebook it shows in an isolated ``iframe``.
    """

    def __init__(self, document: str, width: int, height: int) -> None:
        self.html = document
        self.width, self.height = width, height

    def save(self, path: Any) -> str:
        """Write the page to ``path`` (UTF-8) and return the path.

        The page goes to a temporary file beside ``path``, renamed over it: a failing write
        leaves an old file intact, and a link at ``path`` is replaced, never written through.
        """
        from moro._io.files import write_atomically

        write_atomically(path, self.html)
        return os.fspath(path)

    def _repr_html_(self) -> str:
        source = html.escape(self.html, quote=True)
        size = f"width:{self.width}px;height:{self.height}px"
        return (
            f'<iframe srcdoc="{source}" style="{size};border:none" '
            'title="moro meshcat viewer"></iframe>'
        )


def static_page(
    commands: Sequence[bytes], width: int = 800, height: int = 600, title: str = "moro robot"
) -> MeshcatPage:
    """The page replaying the recorded viewer ``commands``, ``width`` x ``height`` px inline."""
    return MeshcatPage(static_document(commands, title), width, height)
