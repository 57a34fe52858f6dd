"""MJCF export: a robot's numeric chain as a MuJoCo model (bodies, joints, inertials, sites).

The document has one body per joint, nested base to tip: body ``link{k}`` is the frame of
joint ``k`` of the :class:`~moro.chain.Chain` (its ``pos`` and ``quat``, scalar first, are the
joint's placement in the parent body, the world for ``link1``, so the base transform sits in
``link1``), and it carries that joint: a ``hinge`` (revolute) or ``slide`` (prismatic) along
the chain's axis at the body origin, ``qpos = 0`` at the DH zero. A joint with finite limits
gets ``range`` (radians or metres; ``autolimits``), a continuous one none; the armature,
viscous friction and Coulomb friction of a joint become its ``armature``, ``damping`` and
``frictionloss`` where they are non-zero, a finite effort limit its ``actuatorfrcrange``
(MJCF has no joint velocity limit). Each body has an explicit ``<inertial>``: ``pos`` the
centre of mass, ``mass``, and ``fullinertia`` ``(Ixx Iyy Izz Ixy Ixz Iyz)`` about the centre of
mass in the body axes (``inertiafromgeom="false"``). Sites ``frame0`` (on the world) to
``frame{n}`` are the DH frames and site ``tool`` the tool frame. Gravity is the robot's
(``<option gravity>``; MuJoCo's ``0 0 -9.81`` when the robot sets none). The geometry is the
URDF export's (a cylinder along each link, a sphere at each joint); the robot's mesh files
that MuJoCo reads (STL, OBJ, MSH, found on disk) are ``<asset>`` meshes, written relative to
the output file's folder (absolute without one): visual meshes (geom group 2) in place of the
drawn shapes, collision meshes in group 3. No geom collides (``contype="0"
conaffinity="0"``). Units: metres, radians, kilograms, seconds.

MuJoCo refuses a moving body whose mass or principal moment is below ``1e-15`` and an inertia
with ``I1 + I2 < I3``. A mass below :data:`MINIMUM_INERTIAL` is written as that value, and an
inertia as ``I + delta * eye(3)`` with the least ``delta >= 0`` that makes every principal moment
and the margin ``I1 + I2 - I3`` at least :data:`MINIMUM_INERTIAL`; a massless link (or a robot
without dynamic parameters, whose every link is then written so) thus moves as a body of
negligible mass. A body whose revolute joints up to it are all parallel turns about one axis
only (:func:`rotation_directions`): its moments about the other axes never act, and an
idealised tensor (``diag(0, 0, Izz)``) is completed into a physical one with the same ``I a``
(:func:`_completed`). Elsewhere an inertia that would need more than rounding noise is refused,
as is a locked joint (``lower == upper``), which MuJoCo cannot limit. What the document lacks
(dynamic parameters, armature and friction, gravity) is said in an XML comment with the reason.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from moro._io.link_shapes import GREY, JOINT_SPHERE_SCALE, ORANGE, link_segments
from moro._model import checks
from moro.chain import PRISMATIC, Chain, Inertial, Joint, Mesh
from moro.errors import InvalidValueError

MINIMUM_INERTIAL = 1e-12  # kg and kg m^2: the least mass, principal moment and triangle margin
NOISE = 1e-9  # relative: an inertia needing a larger shift is refused, not rounded


def robot_to_mjcf(
    robot: Any,
    path: str | os.PathLike | None = None,
    *,
    parameters: Mapping | None = None,
    name: str | None = None,
) -> str:
    """MJCF text of ``robot`` (any robot :func:`~moro._model.robot_chain.robot_chain` takes);
    written atomically to ``path`` when it is given. ``name`` defaults to ``"moro_robot"``.

    Parameters
    ----------
    robot : Robot
    path : str or path-like, optional
        File to write.
    parameters : mapping, optional
        Values of the non-joint symbols.
    name : str, optional
        The model name (``<mujoco model>``).

    Returns
    -------
    str

    Raises
    ------
    MissingParameterError
        When the geometry keeps a symbol without a value.
    InvalidValueError
        For a bad ``name`` or ``path``, a locked joint, an inertia MuJoCo refuses.
    """
    from moro._io.files import export_document

    return export_document(robot, path, parameters, name, _render)


def _render(chain: Chain, reasons: Mapping, name: str, folder: Path | None) -> str:
    """:func:`chain_to_mjcf` in the argument order of ``files.export_document``."""
    return chain_to_mjcf(chain, name, reasons, folder)


def chain_to_mjcf(
    chain: Chain,
    name: str,
    reasons: Mapping[str, str | None],
    folder: str | os.PathLike | None = None,
) -> str:
    """MJCF text of ``chain`` (module docstring); ``reasons`` as :func:`robot_chain` gives them.

    Parameters
    ----------
    chain : Chain
    name : str
        The model name.
    reasons : mapping
        ``"inertials"``, ``"friction"`` and ``"gravity"`` to the reason they are missing, or
        ``None``.
    folder : str or os.PathLike, optional
        The folder of the file written, to which mesh files are relative (absolute without).

    Returns
    -------
    str
        The document, indented, without an XML declaration.

    Raises
    ------
    InvalidValueError
        For a name XML cannot hold, a locked joint or an inertia MuJoCo refuses.
    """
    checks.xml_name(name, "name", "the robot")
    for k, joint in enumerate(chain.joints, start=1):
        checks.xml_name(joint.name, "joint_names", f"joint {k}")
    root = ET.Element("mujoco", model=name)
    _notes(root, reasons)
    meshes = _mesh_assets(root, chain, folder)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true", inertiafromgeom="false")
    if reasons.get("gravity") is None:
        ET.SubElement(root, "option", gravity=_numbers(chain.gravity))
    ET.SubElement(ET.SubElement(root, "default"), "geom", contype="0", conaffinity="0")
    world = ET.SubElement(root, "worldbody")
    _site(world, "frame0", chain.frame("frame0").placement)
    ends, radius = link_segments(chain)
    _shapes(world, 0, meshes, ends[0], radius)
    parent = world
    for k, (joint, direction) in enumerate(zip(chain.joints, rotation_directions(chain)), 1):
        inertial = mujoco_inertial(joint.inertial if chain.has_inertials else None, k, direction)
        parent = _body(parent, k, joint, inertial)
        _shapes(parent, k, meshes, ends[k], radius)
        _site(parent, f"frame{k}", chain.frame(f"frame{k}").placement)
    _site(parent, "tool", chain.frame(chain.tool_frame).placement)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


NOTES = {
    "inertials": "no dynamic parameters ({}): every link has the placeholder mass "
    f"{MINIMUM_INERTIAL} kg",
    "friction": "no armature or friction written ({})",
    "gravity": "no gravity given ({}): MuJoCo's default 0 0 -9.81 applies",
}


def _notes(root: ET.Element, reasons: Mapping[str, str | None]) -> None:
    """An XML comment for each part of the robot the document lacks, saying why."""
    for key, note in NOTES.items():
        if reasons.get(key) is not None:
            text = note.format(reasons[key]).replace("--", "- -")  # "--" ends a comment
            root.append(ET.Comment(f" {text} "))


def _numbers(values) -> str:
    """Shortest round-trip text of floats (``-0.0`` written as ``0.0``)."""
    return " ".join(repr(float(x) + 0.0) for x in np.ravel(values))


def _placement(element: ET.Element, H: np.ndarray) -> None:
    """``pos`` and ``quat`` (``[w, x, y, z]``, ``w >= 0``) of the 4x4 ``H``."""
    from scipy.spatial.transform import Rotation

    H = np.asarray(H, dtype=float)
    quaternion = Rotation.from_matrix(H[:3, :3]).as_quat(scalar_first=True)
    element.set("pos", _numbers(H[:3, 3]))
    element.set("quat", _numbers(quaternion if quaternion[0] >= 0 else -quaternion))


def _site(parent: ET.Element, name: str, H: np.ndarray) -> None:
    _placement(ET.SubElement(parent, "site", name=name, size="0.005"), H)


def _body(parent: ET.Element, k: int, joint: Joint, inertial: tuple) -> ET.Element:
    """Body ``link{k}`` under ``parent``: placement, joint and ``(mass, com, inertia)``."""
    body = ET.SubElement(parent, "body", name=f"link{k}")
    _placement(body, joint.placement)
    element = ET.SubElement(
        body,
        "joint",
        name=joint.name,
        type="slide" if joint.kind == PRISMATIC else "hinge",
        axis=_numbers(joint.axis),
    )
    for key, value in _joint_attributes(joint, k).items():
        element.set(key, value)
    mass, com, inertia = inertial
    ET.SubElement(
        body,
        "inertial",
        pos=_numbers(com),
        mass=_numbers([mass]),
        fullinertia=_numbers(inertia[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]),
    )
    return body


def _joint_attributes(joint: Joint, k: int) -> dict[str, str]:
    """``range``, ``armature``, ``damping``, ``frictionloss``, ``actuatorfrcrange`` where set."""
    attributes = {}
    lower, upper = float(joint.lower), float(joint.upper)  # both finite, or continuous: both inf
    if math.isfinite(lower):
        if not lower < upper:
            raise InvalidValueError(
                f"joint {joint.name!r}",
                (lower, upper),
                "lower < upper",
                f"joint {k} ({joint.name!r}) is locked (lower == upper == {lower}); MuJoCo "
                "needs lower < upper for a joint range: widen its limits",
            )
        attributes["range"] = _numbers([lower, upper])
    for key, value in (
        ("armature", joint.armature),
        ("damping", joint.viscous_friction),
        ("frictionloss", joint.coulomb_friction),
    ):
        if value != 0:
            attributes[key] = _numbers([value])
    if math.isfinite(joint.effort):
        attributes["actuatorfrcrange"] = _numbers([-joint.effort, joint.effort])
    return attributes


def rotation_directions(chain: Chain) -> list[np.ndarray | None]:
    """Per body, the one direction (body axes) its angular velocity always has, if it has one.

    Body ``k`` turns only about the axes of the revolute joints ``1..k``; when those are all
    parallel (at ``q = 0``, hence at every ``q``), its angular velocity keeps one direction in
    its own axes.

    Parameters
    ----------
    chain : Chain

    Returns
    -------
    list of numpy.ndarray or None
        Per joint: a unit vector, zeros for a body that never turns (only prismatic joints up
        to it), ``None`` for a body that turns about several directions.
    """
    directions, rotation, common = [], np.eye(3), None
    general = False
    for joint in chain.joints:
        rotation = rotation @ np.asarray(joint.placement, float)[:3, :3]
        if joint.kind != PRISMATIC:
            axis = rotation @ (np.asarray(joint.axis, float) / np.linalg.norm(joint.axis))
            common = axis if common is None else common
            general = general or np.linalg.norm(np.cross(common, axis)) > 1e-12
        directions.append(
            None if general else np.zeros(3) if common is None else rotation.T @ common
        )
    return directions


def _inertia_shift(inertia: np.ndarray) -> tuple[float, float]:
    """``(delta, scale)``: the least ``delta`` making ``inertia + delta * eye(3)`` acceptable."""
    moments = np.linalg.eigvalsh(inertia)
    scale = max(1.0, abs(moments[-1]))
    margin = moments[0] + moments[1] - moments[2]
    return max(0.0, MINIMUM_INERTIAL - moments[0], MINIMUM_INERTIAL * scale - margin), scale


def _completed(inertia: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """``inertia`` with the moments that never act made physical (module docstring).

    In axes ``(a, u, v)``, ``a`` the direction of the angular velocity, the block about ``u``
    and ``v`` becomes ``c * eye(2)`` with ``c = alpha + 4 |b|^2 / alpha`` (``alpha`` the moment
    about ``a``, at least the minimum, ``b`` its products with ``u`` and ``v``): then
    ``I a`` is kept and the triangle inequality holds. A body that never turns gets the
    isotropic tensor of the same trace.
    """
    from moro._numeric.batch_kinematics import rotation_taking_z_to

    if not direction.any():
        return max(np.trace(inertia) / 3, MINIMUM_INERTIAL) * np.eye(3)
    basis = rotation_taking_z_to(direction)[:, [2, 0, 1]]  # columns a, u, v
    local = basis.T @ inertia @ basis
    alpha, b = max(local[0, 0], MINIMUM_INERTIAL), local[1:, 0]
    local = np.zeros((3, 3))
    local[0, 0], local[0, 1:], local[1:, 0] = alpha, b, b
    local[1:, 1:] = (alpha + 4 * (b @ b) / alpha) * np.eye(2)
    return basis @ local @ basis.T


def mujoco_inertial(
    inertial: Inertial | None, link: int, direction: np.ndarray | None = None
) -> tuple[float, np.ndarray, np.ndarray]:
    """``(mass, com, inertia)`` as MuJoCo accepts them (module docstring: the least values).

    Parameters
    ----------
    inertial : Inertial or None
        The link's inertial in its joint frame; ``None`` for a link without one (massless).
    link : int
        The link's index (1-based), for messages.
    direction : numpy.ndarray, shape (3,), optional
        The one direction of the body's angular velocity (:func:`rotation_directions`), if any.

    Returns
    -------
    mass : float
        kg, at least :data:`MINIMUM_INERTIAL`.
    com : numpy.ndarray, shape (3,)
        m, the joint frame.
    inertia : numpy.ndarray, shape (3, 3)
        kg m^2 about the centre of mass, joint axes.

    Raises
    ------
    InvalidValueError
        For a tensor with ``I1 + I2 < I3`` beyond rounding noise (``1e-9`` relative) on a body
        that turns about several directions: MuJoCo cannot hold it, and its moments act.
    """
    if inertial is None:
        inertial = Inertial(0.0, np.zeros(3), np.zeros((3, 3)))
    inertia = (np.asarray(inertial.inertia, float) + np.asarray(inertial.inertia, float).T) / 2
    delta, scale = _inertia_shift(inertia)
    if delta > NOISE * scale + MINIMUM_INERTIAL and direction is not None:
        inertia = _completed(inertia, direction)
        delta, scale = _inertia_shift(inertia)
    if delta > NOISE * scale + MINIMUM_INERTIAL:
        moments = np.linalg.eigvalsh(inertia)
        raise InvalidValueError(
            f"inertia tensor of link {link}",
            moments.tolist(),
            "principal moments with I1 + I2 >= I3",
            f"inertia tensor of link {link} has the principal moments "
            f"{', '.join(f'{m:.6g}' for m in moments)}, with I1 + I2 < I3 (no rigid body, or "
            "an idealised one such as diag(0, 0, Izz)), on a link that turns about several "
            "axes; MuJoCo refuses it: give a tensor with I1 + I2 >= I3",
        )
    mass = max(float(inertial.mass), MINIMUM_INERTIAL)
    return mass, np.asarray(inertial.com, float), inertia + delta * np.eye(3)


MESH_SUFFIXES = (".stl", ".obj", ".msh")  # the mesh files MuJoCo reads
MESH_GROUPS = {"visual": "2", "collision": "3"}  # geom groups (the drawn shapes are group 0)


def _mesh_assets(root: ET.Element, chain: Chain, folder) -> list[tuple[str, Mesh]]:
    """``(asset name, mesh)`` of the chain's meshes MuJoCo can read, declared in ``<asset>``;
    a comment says how many are left out (not found, or in another format such as COLLADA)."""
    readable = [
        mesh
        for mesh in chain.meshes
        if mesh.path is not None and mesh.path.lower().endswith(MESH_SUFFIXES)
    ]
    if len(readable) < len(chain.meshes):
        root.append(
            ET.Comment(
                f" {len(chain.meshes) - len(readable)} of the robot's {len(chain.meshes)} mesh "
                "files are left out: not found, or not STL, OBJ or MSH, which MuJoCo reads "
            )
        )
    if not readable:
        return []
    asset, names, named = ET.SubElement(root, "asset"), {}, []
    for mesh in readable:  # one asset per file and scale
        if (mesh.path, mesh.scale) not in names:
            names[mesh.path, mesh.scale] = name = f"mesh{len(names)}"
            file = mesh.path if folder is None else os.path.relpath(mesh.path, folder)
            element = ET.SubElement(asset, "mesh", name=name, file=file)
            checks.xml_name(file, "meshes", "a mesh file")
            if mesh.scale != (1.0, 1.0, 1.0):
                element.set("scale", _numbers(mesh.scale))
        named.append((names[mesh.path, mesh.scale], mesh))
    return named


def _shapes(body: ET.Element, k: int, meshes: list, end: np.ndarray, radius: float) -> None:
    """The geoms of body ``k`` (0: the world): its visual meshes when the robot has any, else
    the drawn link and joint; its collision meshes in group 3."""
    if not any(mesh.kind == "visual" for _, mesh in meshes):
        _link_geoms(body, end, radius, joint_sphere=k > 0)
    for asset, mesh in meshes:
        if mesh.parent == k:
            geom = ET.SubElement(
                body, "geom", type="mesh", mesh=asset, group=MESH_GROUPS[mesh.kind]
            )
            _placement(geom, mesh.placement)


def _link_geoms(body: ET.Element, end: np.ndarray, radius: float, joint_sphere: bool) -> None:
    """A sphere at the joint (``joint_sphere``) and a cylinder from the body origin to ``end``."""
    if joint_sphere:
        ET.SubElement(
            body,
            "geom",
            type="sphere",
            size=_numbers([round(JOINT_SPHERE_SCALE * radius, 4)]),
            rgba=_numbers(ORANGE),
        )
    if math.hypot(*end) > 1e-9:
        ET.SubElement(
            body,
            "geom",
            type="cylinder",
            fromto=_numbers([0.0, 0.0, 0.0, *end]),
            size=_numbers([radius]),
            rgba=_numbers(GREY),
        )
