"""URDF in and out: safe XML parsing into plain numbers, and a chain written with yourdfpy.

Reading never resolves entities, never loads a DTD or anything from the network, and refuses a
document that declares entities or names an external DTD (that is how external-entity reads
and entity-expansion bombs work); malformed XML becomes an
:class:`~moro.errors.InvalidValueError` naming the document and the line, and any other refusal
of lxml or yourdfpy an :class:`~moro.errors.EngineError`.
Origins follow the URDF rule ``H = T(xyz) Rz(yaw) Ry(pitch) Rx(roll)``; an ``<inertial>`` is
returned in its link frame (centre of mass, inertia about it with the link axes), and so are the
``<visual>`` and ``<collision>`` meshes (file name as written, origin, scale); a joint's
``<limit velocity effort>`` of 0 or none is ``inf`` and its ``<dynamics damping friction>``
default to 0. Mesh files are found and checked by :func:`resolve_mesh`. Units: metres, radians,
kilograms.

Writing: :func:`chain_to_urdf` turns a :class:`~moro.chain.Chain` into URDF text built from
yourdfpy objects: ``base_link`` (the world), one link per joint (the joint frame of the chain),
a fixed joint ``tool0_joint`` to ``tool0`` (the chain's tool frame), inertials, limits,
``<dynamics>``, and the chain's meshes or else simple visual and collision geometry (a cylinder
along each link, a sphere at each joint). Generated
names never take a joint's name: a clash gets a suffix (``tool0_link``, ``tool0_joint_tool``).
Names with control characters or lone surrogates are refused.
"""

from __future__ import annotations

import io
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from moro._io.link_shapes import GREY, JOINT_SPHERE_SCALE, ORANGE, link_segments
from moro._model import checks
from moro._numeric.batch_kinematics import rotation_taking_z_to
from moro.chain import MESH_KINDS, PRISMATIC, Chain, Inertial, Mesh
from moro.errors import EngineError, InvalidFileError, InvalidValueError

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
DEFAULT_MAX_BYTES = 50_000_000
"""The largest URDF document read by default (bytes); ``max_bytes=`` overrides it."""
DEFAULT_MAX_ELEMENTS = 100_000
"""The most ``<link>`` and ``<joint>`` elements read by default; ``max_elements=`` overrides it."""


@dataclass(frozen=True)
class UrdfMesh:
    """A ``<mesh>`` of a ``<visual>`` or ``<collision>`` (``kind``): ``filename`` as written,
    ``origin`` (4x4, the mesh frame in the link frame), ``scale`` (3 factors), source line."""

    kind: str
    filename: str
    origin: np.ndarray
    scale: tuple[float, float, float]
    line: int


@dataclass(frozen=True)
class UrdfLink:
    """A ``<link>``: its name, inertial in the link frame (or ``None``), source line, meshes."""

    name: str
    inertial: Inertial | None
    line: int
    meshes: tuple[UrdfMesh, ...] = ()


@dataclass(frozen=True)
class UrdfJoint:
    """A ``<joint>``: origin (4x4, child frame in the parent frame at q = 0), unit axis, limits
    (``velocity`` and ``effort`` ``inf`` when the file states none, or 0), ``<dynamics>``."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float
    effort: float
    mimic: str | None
    line: int
    damping: float = 0.0
    friction: float = 0.0


@dataclass(frozen=True)
class UrdfTree:
    """The links and joints of a URDF document, in document order."""

    name: str
    links: dict[str, UrdfLink]
    joints: tuple[UrdfJoint, ...]


# ---------------------------------------------------------------------- reading
def _refuse_entities(names, source: str) -> None:
    raise InvalidValueError(
        source,
        sorted(set(names)),
        "a document without entity declarations",
        f"{source} declares the XML entities {sorted(set(names))} in its DOCTYPE; entity "
        "declarations "
        "are refused (they can read local files or expand into an entity-expansion bomb)",
    )


def _too_large(source: str, size: int, max_bytes: int) -> InvalidFileError:
    return InvalidFileError(
        source,
        size,
        f"at most {max_bytes} bytes",
        f"{source} has {size} bytes, more than the limit of {max_bytes} bytes; pass "
        "max_bytes= a larger number to read it",
    )


def read_document(path: str | os.PathLike, max_bytes: int = DEFAULT_MAX_BYTES) -> bytes:
    """The bytes of the file ``path``, refused unread when larger than ``max_bytes``.

    Parameters
    ----------
    path : str or os.PathLike
        The file.
    max_bytes : int
        The size limit, checked with ``os.stat`` before reading.

    Returns
    -------
    bytes

    Raises
    ------
    InvalidFileError
        For a missing, unreadable or too large file (``argument`` is the path).
    """
    source = os.fspath(path)
    try:
        with open(source, "rb") as file:
            size = os.fstat(file.fileno()).st_size
            if size > max_bytes:
                raise _too_large(source, size, max_bytes)
            document = file.read(max_bytes + 1)
    except FileNotFoundError:
        raise InvalidFileError(
            source, source, "an existing file", f"{source}: no such file"
        ) from None
    except OSError as error:
        raise InvalidFileError(
            source, source, "a readable file", f"{source} cannot be read: {error.strerror}"
        ) from error
    if len(document) > max_bytes:  # a file that grew, or a pipe
        raise _too_large(source, len(document), max_bytes)
    return document


XML_ELEMENTS_PER_ROBOT_ELEMENT = 20
"""The whole document may hold this many XML elements per allowed ``<link>`` or ``<joint>``."""


def _over_limit(source: str, what: str, limit: int) -> InvalidFileError:
    return InvalidFileError(
        source,
        f"more than {limit} {what}",
        f"at most {limit} {what}",
        f"{source} has more than {limit} {what} (the limit); pass max_elements= a larger "
        "number to read it",
    )


def _count_elements(document: bytes, source: str, max_elements: int) -> None:
    """Refuse more than ``max_elements`` ``<link>`` and ``<joint>`` elements, or more than
    ``XML_ELEMENTS_PER_ROBOT_ELEMENT`` times as many XML elements, counted without a tree."""
    max_total = XML_ELEMENTS_PER_ROBOT_ELEMENT * max_elements
    robot_bound = document.count(b"<link") + document.count(b"<joint")  # upper bounds: every
    if robot_bound <= max_elements and document.count(b"<") <= max_total:  # element starts so
        return
    robot, total = 0, 0
    events = etree.iterparse(
        io.BytesIO(document), events=("start",), resolve_entities=False, no_network=True,
        load_dtd=False, huge_tree=False, remove_comments=True, remove_pis=True,
    )  # fmt: skip
    try:
        for _, element in events:
            total += 1
            parent = element.getparent()
            if parent is not None and parent.getparent() is None:
                robot += element.tag in ("link", "joint")
                if element.getprevious() is not None:
                    del parent[0]  # keep the partial tree small
            if robot > max_elements:
                raise _over_limit(source, "<link> and <joint> elements", max_elements)
            if total > max_total:
                raise _over_limit(source, "XML elements", max_total)
    except etree.LxmlError:  # malformed: the parser proper reports it with its line
        return


def _safe_root(document: bytes, source: str, max_elements: int = DEFAULT_MAX_ELEMENTS):
    declared = re.findall(rb"<!ENTITY\s+(?:%\s+)?([^\s>]+)", document)
    if declared:  # refused before parsing: libxml2 would expand or fetch some of them
        _refuse_entities([name.decode("utf-8", "replace") for name in declared], source)
    _count_elements(document, source, max_elements)
    parser = etree.XMLParser(
        resolve_entities=False, no_network=True, load_dtd=False, dtd_validation=False,
        huge_tree=False, remove_comments=True, remove_pis=True,
    )  # fmt: skip
    try:
        root = etree.fromstring(document, parser)
    except etree.XMLSyntaxError as error:
        raise InvalidValueError(
            source,
            f"line {error.lineno}",
            "well-formed XML",
            f"{source} is not well-formed XML: line {error.lineno}: {error.msg}",
        ) from None
    except etree.LxmlError as error:  # any other refusal of the parser (size limits, encoding)
        raise EngineError(
            source, type(error).__name__, "a document lxml can parse", f"{source}: lxml: {error}"
        ) from error
    info = root.getroottree().docinfo
    dtd = info.internalDTD
    entities = sorted(entity.name for entity in dtd.iterentities()) if dtd is not None else []
    if entities:  # declarations the byte scan cannot see (a UTF-16 document, say)
        _refuse_entities(entities, source)
    if info.system_url or info.public_id:
        raise InvalidValueError(
            source,
            info.system_url or info.public_id,
            "no external DTD",
            f"{source} names the external DTD {info.system_url or info.public_id!r}; it is refused",
        )
    if root.tag != "robot":
        raise InvalidValueError(
            source,
            root.tag,
            "a <robot> root element",
            f"{source} must have a <robot> root element, got <{root.tag}> (line {root.sourceline})",
        )
    return root


def _floats(element, attribute: str, count: int, default: str | None, source: str) -> list[float]:
    """``count`` finite floats from a space-separated ``attribute`` of ``element``."""
    text = element.get(attribute, default)
    where = f"{source} line {element.sourceline}"
    if text is None:
        raise InvalidValueError(
            source,
            element.tag,
            f"the attribute {attribute!r}",
            f"{where}: <{element.tag}> needs the attribute {attribute!r}",
        )
    try:
        values = [float(x) for x in text.split()]
    except ValueError:
        raise InvalidValueError(
            source,
            text,
            f"{count} numbers",
            f"{where}: <{element.tag} {attribute}={text!r}> must hold {count} numbers",
        ) from None
    if len(values) != count or not all(map(math.isfinite, values)):
        raise InvalidValueError(
            source,
            text,
            f"{count} finite numbers",
            f"{where}: <{element.tag} {attribute}={text!r}> must hold {count} finite numbers",
        )
    return values


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF rotation ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    cr, sr, cp, sp, cy, sy = (f(x) for x in (roll, pitch, yaw) for f in (math.cos, math.sin))
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])  # fmt: skip


def matrix_rpy(R: np.ndarray) -> tuple[float, float, float]:
    """``(roll, pitch, yaw)`` of a rotation, accurate also at pitch = +-pi/2 (gimbal lock).

    The yaw is taken first; the rest, ``Rz(-yaw) R = Ry(pitch) Rx(roll)``, gives pitch and roll
    from entries that never degenerate.
    """
    yaw = math.atan2(R[1, 0], R[0, 0])
    M = (
        np.array([[math.cos(yaw), math.sin(yaw), 0], [-math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
        @ R
    )
    return math.atan2(-M[1, 2], M[1, 1]), math.atan2(-M[2, 0], M[0, 0]), yaw


_IDENTITY = np.eye(4)


def _children(element) -> dict:
    """The first child element of each tag (one pass over the children; ``find`` is slower)."""
    children: dict = {}
    for child in element.iterchildren():
        children.setdefault(child.tag, child)
    return children


def _origin(element, source: str, origin=False) -> np.ndarray:
    """``element``'s ``<origin>`` (or the given ``origin`` element, ``None`` for none) as 4x4."""
    H = _IDENTITY.copy()
    if origin is False:
        origin = element.find("origin")
    if origin is not None:
        H[:3, 3] = _floats(origin, "xyz", 3, "0 0 0", source)
        rpy = _floats(origin, "rpy", 3, "0 0 0", source)
        if any(rpy):
            H[:3, :3] = rpy_matrix(*rpy)
    return H


def _inertial(link, source: str) -> Inertial | None:
    element = link.find("inertial")
    if element is None:
        return None
    mass_element = element.find("mass")
    mass = (
        float(_floats(mass_element, "value", 1, None, source)[0])
        if mass_element is not None
        else 0.0
    )
    if mass < 0:
        raise InvalidValueError(
            source,
            mass,
            "a mass >= 0",
            f"{source} line {mass_element.sourceline}: link {link.get('name')!r} has the "
            f"negative mass {mass}",
        )
    tensor = element.find("inertia")
    names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    ixx, ixy, ixz, iyy, iyz, izz = (
        float(_floats(tensor, name, 1, "0", source)[0]) if tensor is not None else 0.0
        for name in names
    )
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return Inertial(mass, np.zeros(3), inertia).transformed(_origin(element, source))


def _named(element, what: str, source: str) -> str:
    name = element.get("name")
    if not name:
        raise InvalidValueError(
            source, what, "a name", f"{source} line {element.sourceline}: a <{what}> has no name"
        )
    return name


def _joint_link(joint, children: dict, role: str, name: str, source: str) -> str:
    element = children.get(role)
    if element is None or not element.get("link"):
        raise InvalidValueError(
            source,
            name,
            f"a <{role} link=...> element",
            f'{source} line {joint.sourceline}: joint {name!r} needs <{role} link="..."/>',
        )
    return element.get("link")


def _non_negative(element, key: str, where: str, source: str) -> float:
    """The number ``key`` of ``element`` (``<limit>``, ``<dynamics>``; 0 when either is absent),
    refused when negative."""
    value = _floats(element, key, 1, "0", source)[0] if element is not None else 0.0
    if value < 0:
        raise InvalidValueError(
            source,
            value,
            f"a {key} >= 0",
            f"{where} has the negative {key} {value}; expected a number >= 0",
        )
    return value


def _axis(children: dict, kind: str, where: str, source: str) -> np.ndarray:
    """The joint's ``<axis xyz>`` (default x), a unit vector for a movable joint."""
    element = children.get("axis")
    axis = np.array(
        _floats(element, "xyz", 3, "1 0 0", source) if element is not None else [1.0, 0, 0]
    )
    if kind not in ("revolute", "continuous", "prismatic"):
        return axis
    norm = np.linalg.norm(axis)
    if norm < 1e-12:
        raise InvalidValueError(
            source,
            axis.tolist(),
            "a nonzero axis",
            f"{where} has the zero axis {axis.tolist()}; expected a nonzero direction",
        )
    return axis / norm


def _position_limits(limit, kind: str, name: str, where: str, source: str) -> tuple[float, float]:
    """``(lower, upper)`` of a revolute or prismatic joint, infinite for the other types."""
    if kind not in ("revolute", "prismatic"):
        return -math.inf, math.inf
    if limit is None:
        raise InvalidValueError(
            source,
            name,
            "a <limit> element",
            f"{where} is {kind} but has no <limit lower=... upper=...>; URDF requires one",
        )
    lower, upper = (float(_floats(limit, key, 1, "0", source)[0]) for key in ("lower", "upper"))
    if lower > upper:
        raise InvalidValueError(
            source,
            (lower, upper),
            "lower <= upper",
            f"{where} has the limits lower={lower} > upper={upper}; expected lower <= upper",
        )
    return lower, upper


def _joint(element, source: str) -> UrdfJoint:
    name = _named(element, "joint", source)
    kind = element.get("type")
    where = f"{source} line {element.sourceline}: joint {name!r}"
    if kind not in JOINT_TYPES:
        raise InvalidValueError(
            source,
            kind,
            f"one of {', '.join(JOINT_TYPES)}",
            f"{where} has the type {kind!r}; expected one of {', '.join(JOINT_TYPES)}",
        )
    children = _children(element)
    limit, dynamics, mimic = (children.get(tag) for tag in ("limit", "dynamics", "mimic"))
    velocity, effort = (
        _non_negative(limit, key, where, source) or math.inf for key in ("velocity", "effort")
    )  # 0 or absent: no limit
    return UrdfJoint(
        name, kind,
        _joint_link(element, children, "parent", name, source),
        _joint_link(element, children, "child", name, source),
        _origin(element, source, children.get("origin")), _axis(children, kind, where, source),
        *_position_limits(limit, kind, name, where, source), velocity, effort,
        mimic.get("joint") if mimic is not None else None, element.sourceline,
        *(_non_negative(dynamics, key, where, source) for key in ("damping", "friction")),
    )  # fmt: skip


def _meshes(link, source: str) -> tuple[UrdfMesh, ...]:
    """The ``<mesh>`` geometries of ``link``'s ``<visual>`` and ``<collision>`` elements."""
    meshes = []
    for kind in ("visual", "collision"):
        for element in link.iterchildren(kind):
            mesh = element.find("geometry/mesh")
            if mesh is None:
                continue
            filename = mesh.get("filename")
            if not filename:
                raise InvalidValueError(
                    source,
                    link.get("name"),
                    "a <mesh filename=...>",
                    f"{source} line {mesh.sourceline}: a <mesh> of link {link.get('name')!r} "
                    "has no filename",
                )
            scale = tuple(_floats(mesh, "scale", 3, "1 1 1", source))
            meshes.append(
                UrdfMesh(kind, filename, _origin(element, source), scale, mesh.sourceline)
            )
    return tuple(meshes)


def _links_of(root, source: str) -> dict[str, UrdfLink]:
    """The ``<link>`` children of ``root`` by name, in document order; names are distinct."""
    links: dict[str, UrdfLink] = {}
    for element in root.iterchildren("link"):
        name = _named(element, "link", source)
        if name in links:
            raise InvalidValueError(
                source,
                name,
                "distinct link names",
                f"{source} line {element.sourceline}: link {name!r} is defined twice (first at "
                f"line {links[name].line})",
            )
        links[name] = UrdfLink(
            name, _inertial(element, source), element.sourceline, _meshes(element, source)
        )
    return links


def parse_urdf(
    document: bytes | str,
    source: str = "URDF",
    *,
    max_bytes: int = DEFAULT_MAX_BYTES,
    max_elements: int = DEFAULT_MAX_ELEMENTS,
) -> UrdfTree:
    """The links and joints of a URDF document, parsed safely (see the module docstring).

    Parameters
    ----------
    document : bytes or str
        The URDF text.
    source : str
        The document's name in error messages (a file name or ``"URDF text"``).
    max_bytes : int
        A longer document is refused unparsed.
    max_elements : int
        A document with more ``<link>`` and ``<joint>`` elements, or more than
        ``XML_ELEMENTS_PER_ROBOT_ELEMENT`` (20) times as many XML elements, is refused unparsed.

    Returns
    -------
    UrdfTree

    Raises
    ------
    InvalidValueError
        For a malformed, hostile or invalid document; ``argument`` is ``source``.
    InvalidFileError
        For a document over a limit.
    EngineError
        For any other refusal of lxml.
    """
    if isinstance(document, str):
        document = document.encode("utf-8", "surrogatepass")
    if len(document) > max_bytes:
        raise _too_large(source, len(document), max_bytes)
    root = _safe_root(document, source, max_elements)
    links = _links_of(root, source)
    joints, seen = [], {}
    for element in root.iterchildren("joint"):
        joint = _joint(element, source)
        if joint.name in seen:
            raise InvalidValueError(
                source,
                joint.name,
                "distinct joint names",
                f"{source} line {joint.line}: joint {joint.name!r} is defined twice (first at "
                f"line {seen[joint.name]})",
            )
        seen[joint.name] = joint.line
        joints.append(joint)
    return UrdfTree(root.get("name", ""), links, tuple(joints))


# ---------------------------------------------------------------------- writing
def _unique(name: str, taken: set[str], suffix: str) -> str:
    """``name``, with ``suffix`` appended until it is not ``taken``; then taken too."""
    while name in taken:
        name += suffix
    taken.add(name)
    return name


def _segment_shapes(end: np.ndarray, radius: float, is_joint_link: bool):
    """(origin, geometry, colour) of a cylinder from the link origin to ``end``, a joint sphere."""
    import yourdfpy

    shapes = []
    if is_joint_link:
        sphere = yourdfpy.Sphere(radius=round(JOINT_SPHERE_SCALE * radius, 4))
        shapes.append((np.eye(4), yourdfpy.Geometry(sphere=sphere), ORANGE))
    length = math.hypot(*end)  # scaled: finite for every finite end short of 1.8e308 m
    if not math.isfinite(length):
        raise InvalidValueError(
            "robot",
            end.tolist(),
            "links shorter than 1.8e308 m",
            f"to_urdf overflowed: a link from its joint to {end.tolist()} has no finite length",
        )
    if length > 1e-9:
        H = np.eye(4)
        H[:3, :3] = rotation_taking_z_to(end / length)
        H[:3, 3] = end / 2
        shapes.append(
            (H, yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=radius, length=length)), GREY)
        )
    return shapes


def _link(name: str, inertial: Inertial | None, visual, collision, origins: list) -> object:
    """A yourdfpy link; ``visual`` and ``collision`` are ``(origin, geometry, rgba)`` shapes
    (``rgba`` ``None`` for a mesh, whose file has its own colours)."""
    import yourdfpy

    urdf_inertial = None
    if inertial is not None:
        urdf_inertial = yourdfpy.Inertial(
            origin=np.eye(4), mass=float(inertial.mass), inertia=np.array(inertial.inertia, float)
        )
        H = np.eye(4)
        H[:3, 3] = inertial.com
        origins.append(H)
    visuals = []
    for k, (H, geometry, rgba) in enumerate(visual):
        material = None
        if rgba is not None:
            material = yourdfpy.Material(
                name=f"moro_{'orange' if rgba == ORANGE else 'grey'}",
                color=yourdfpy.Color(rgba=np.array(rgba)),
            )
        visuals.append(
            yourdfpy.Visual(
                name=f"{name}_visual{k}", origin=H, geometry=geometry, material=material
            )
        )
    collisions = [
        yourdfpy.Collision(name=f"{name}_collision{k}", origin=H, geometry=geometry)
        for k, (H, geometry, _) in enumerate(collision)
    ]
    origins.extend([H for H, _, _ in [*visual, *collision]])
    return yourdfpy.Link(name=name, inertial=urdf_inertial, visuals=visuals, collisions=collisions)


def mesh_filename(mesh: Mesh, folder: str | os.PathLike | None) -> str:
    """What ``<mesh filename>`` to write for ``mesh``: a ``package://`` name as it is; a found
    file relative to ``folder`` (the output file's; its absolute path without one); else the
    name as read."""
    if mesh.filename.startswith("package://") or mesh.path is None:
        return mesh.filename
    if folder is None:
        return os.path.abspath(mesh.path)
    return Path(os.path.relpath(mesh.path, os.path.abspath(folder))).as_posix()


def _mesh_shapes(chain: Chain, body: int, kind: str, folder) -> list:
    """``(origin, geometry, None)`` of the chain's ``kind`` meshes on ``body`` (0: the world)."""
    import yourdfpy

    shapes = []
    for mesh in chain.meshes:
        if mesh.parent == body and mesh.kind == kind:
            filename = checks.xml_name(mesh_filename(mesh, folder), "meshes", "a mesh file")
            scale = None if mesh.scale == (1.0, 1.0, 1.0) else np.array(mesh.scale, float)
            geometry = yourdfpy.Geometry(mesh=yourdfpy.Mesh(filename=filename, scale=scale))
            shapes.append((np.asarray(mesh.placement, float), geometry, None))
    return shapes


def _joint_type(joint) -> str:
    bounded = math.isfinite(joint.lower) and math.isfinite(joint.upper)
    if joint.kind == PRISMATIC:
        if not bounded:
            raise InvalidValueError(
                f"joint {joint.name!r}",
                (joint.lower, joint.upper),
                "finite limits",
                f"joint {joint.name!r} is prismatic with infinite limits; URDF needs finite ones",
            )
        return "prismatic"
    if bounded:
        return "revolute"
    if math.isinf(joint.lower) and math.isinf(joint.upper):
        return "continuous"
    raise InvalidValueError(
        f"joint {joint.name!r}",
        (joint.lower, joint.upper),
        "finite or infinite limits on both sides",
        f"joint {joint.name!r} has the half-open limits ({joint.lower}, {joint.upper}); URDF "
        "cannot write them",
    )


def _numbers(values) -> str:
    """Shortest round-trip text of floats; rounding noise below 1e-14 is written as 0."""
    return " ".join(repr(float(x) if abs(x) >= 1e-14 else 0.0) for x in values)


def _set_origin(element, H: np.ndarray) -> None:
    element.set("xyz", _numbers(H[:3, 3]))
    element.set("rpy", _numbers(matrix_rpy(H[:3, :3])))


def _rate(limit: float) -> float:
    """A velocity or effort limit as URDF writes it: ``0`` for none (``inf``)."""
    return float(limit) if math.isfinite(limit) else 0.0


def _dynamics(joint) -> object | None:
    """``<dynamics damping friction>``: the joint's viscous and Coulomb friction, if any."""
    import yourdfpy

    damping, friction = float(joint.viscous_friction), float(joint.coulomb_friction)
    return yourdfpy.Dynamics(damping=damping, friction=friction) if damping or friction else None


def _joints(chain: Chain, link_names: list[str], tool: np.ndarray, tool_joint: str) -> list:
    """The yourdfpy joints of ``chain`` between ``link_names``, and the fixed joint to the tool."""
    import yourdfpy

    joints = []
    for k, joint in enumerate(chain.joints):
        kind = _joint_type(joint)
        limit = yourdfpy.Limit(effort=_rate(joint.effort), velocity=_rate(joint.velocity))
        if kind != "continuous":
            limit.lower, limit.upper = float(joint.lower), float(joint.upper)
        joints.append(
            yourdfpy.Joint(
                name=joint.name,
                type=kind,
                parent=link_names[k],
                child=link_names[k + 1],
                origin=np.asarray(joint.placement, float),
                axis=np.asarray(joint.axis, float),
                limit=limit,
                dynamics=_dynamics(joint),
            )
        )
    joints.append(
        yourdfpy.Joint(
            name=tool_joint,
            type="fixed",
            parent=link_names[-2],
            child=link_names[-1],
            origin=tool,
            axis=np.array([0.0, 0.0, 1.0]),
        )
    )
    return joints


def _links(chain: Chain, link_names: list[str], origins: list, folder) -> list:
    """The yourdfpy links: the base, one per joint (inertial and shapes), the tool. A chain with
    meshes of a kind (visual, collision) has those in place of the primitive shapes of that kind.
    """
    ends, radius = link_segments(chain)
    has_meshes = {kind: any(m.kind == kind for m in chain.meshes) for kind in MESH_KINDS}
    links = []
    for k in range(chain.dof + 1):  # 0: the world's link, k: joint k's
        joint = chain.joints[k - 1] if k else None
        inertial = joint.inertial if joint is not None and chain.has_inertials else None
        shapes = _segment_shapes(ends[k], radius, k > 0)
        visual, collision = (
            _mesh_shapes(chain, k, kind, folder) if has_meshes[kind] else shapes
            for kind in MESH_KINDS
        )
        links.append(_link(link_names[k], inertial, visual, collision, origins))
    links.append(_link(link_names[-1], None, [], [], origins))
    return links


def chain_to_urdf(chain: Chain, name: str, folder: str | os.PathLike | None = None) -> bytes:
    """URDF text (UTF-8, with XML declaration) of ``chain`` named ``name`` (module docstring).

    Link ``k`` (1-based) is the frame of joint ``k`` in the chain, so its inertial is the
    chain's. Velocity and effort limits are the chain's (``0`` for none), and so are the
    ``<dynamics>`` damping (viscous friction) and friction (Coulomb friction) of a joint that
    has any; a revolute joint with infinite limits becomes ``continuous``. The chain's meshes
    are written as :func:`mesh_filename` says, with ``folder`` the output file's folder.

    Parameters
    ----------
    chain : Chain
    name : str
        The URDF robot name.
    folder : str or os.PathLike, optional
        The folder of the file written, to which mesh files are relative.

    Returns
    -------
    bytes

    Raises
    ------
    InvalidValueError
        For limits URDF cannot write (an infinite prismatic or half-open range).
    EngineError
        When yourdfpy cannot write the document.
    """
    import yourdfpy

    tool = np.asarray(chain.frame(chain.tool_frame).placement, float)
    checks.xml_name(name, "name", "the robot")
    taken = {
        checks.xml_name(joint.name, "joint_names", f"joint {k}")
        for k, joint in enumerate(chain.joints, start=1)
    }
    tool_joint = _unique("tool0_joint", taken, "_tool")  # generated names never take a user's
    link_names = [
        _unique(n, taken, "_link")
        for n in ["base_link", *(f"link{k}" for k in range(1, chain.dof + 1)), "tool0"]
    ]
    origins: list[np.ndarray] = []  # every <origin> in document order, written after yourdfpy
    links = _links(chain, link_names, origins, folder)
    joints = _joints(chain, link_names, tool, tool_joint)
    tree = _written_tree(yourdfpy.Robot(name=name, links=links, joints=joints))
    origins += [np.asarray(j.origin, float) for j in joints]
    _write_origins(tree, origins)
    return etree.tostring(tree, pretty_print=True, xml_declaration=True, encoding="utf-8")


def _written_tree(robot) -> object:
    """The lxml tree yourdfpy writes for its ``robot`` (mesh file names written as given)."""
    import yourdfpy

    try:
        return yourdfpy.URDF(
            robot=robot,
            build_scene_graph=False,
            load_meshes=False,
            filename_handler=yourdfpy.filename_handler_null,
        ).write_xml()
    except Exception as error:  # yourdfpy raises assorted types for a document it cannot write
        raise EngineError(
            "chain",
            robot.name,
            "a chain yourdfpy can write",
            f"yourdfpy could not write {robot.name!r}: {error}",
        ) from error


def _write_origins(tree, origins: list[np.ndarray]) -> None:
    """Every ``<origin>`` of yourdfpy's ``tree`` rewritten exactly (shortest round-trip text)."""
    elements = tree.getroot().findall("link//origin") + tree.getroot().findall("joint/origin")
    if len(elements) != len(origins):
        raise EngineError(
            "chain",
            len(elements),
            f"{len(origins)} <origin> elements",
            f"yourdfpy wrote {len(elements)} <origin> elements, expected {len(origins)}",
        )
    for element, H in zip(elements, origins):
        _set_origin(element, H)


# ---------------------------------------------------------------------- mesh files
def _inside(path: Path, roots: list[Path]) -> bool:
    return any(path == root or root in path.parents for root in roots)


def check_mesh_path(
    path: str | os.PathLike,
    allowed_roots: Sequence[str | os.PathLike],
    allow_any: bool = False,
    *,
    name: str | None = None,
) -> Path:
    """The real path of the mesh file ``path`` when it lies under one of ``allowed_roots``.

    Links are resolved first, so a link under a root that points elsewhere is refused too.

    Parameters
    ----------
    path : str or os.PathLike
        A file path or a ``file://`` URI.
    allowed_roots : sequence of paths
        Folders the mesh may be read from (the URDF's folder and the package directories).
    allow_any : bool
        Skip the check (the caller's explicit opt-in to read meshes anywhere).
    name : str, optional
        The mesh as the URDF writes it, for the message (default ``path``).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InvalidFileError
        Naming the mesh, for a path outside every root.
    """
    text = os.fspath(path)
    if text.startswith("file://"):
        text = text[len("file://") :]
    resolved = Path(text).resolve()
    if allow_any:
        return resolved
    roots = [Path(root).resolve() for root in allowed_roots]
    if not _inside(resolved, roots):
        shown = name if name is not None else os.fspath(path)
        raise InvalidFileError(
            "mesh",
            shown,
            "a mesh under the URDF's folder or a package directory",
            f"the mesh {shown!r} is the file {str(resolved)!r}, outside the URDF's folder and "
            f"the package directories ({', '.join(str(r) for r in roots)}); pass "
            "allow_any_mesh_path=True to read meshes anywhere",
        )
    return resolved


def resolve_mesh(
    written: str,
    urdf: str | os.PathLike | None,
    package_dirs: Sequence[str | os.PathLike] = (),
    allow_any: bool = False,
    *,
    trusted_dirs: bool = True,
) -> Path:
    """The file of the mesh ``written`` (a ``<mesh filename>``) of the URDF file ``urdf``.

    ``package://NAME/REST`` is ``DIR/NAME/REST`` for the first of ``package_dirs`` where it
    exists (allowed under ``DIR/NAME`` only); other paths are relative to the URDF's folder
    (allowed under it or a package directory; ``urdf=None``, URDF text, has no folder: only
    absolute paths under a package directory). With ``trusted_dirs=False`` (folders guessed,
    not given by the caller, such as every folder above the URDF) a package must hold the URDF
    file itself, and other paths must stay under the URDF's folder.

    Raises
    ------
    InvalidFileError
        Naming the mesh, for one outside the allowed folders or a package mesh found nowhere.
    """
    urdf_file = Path(os.fspath(urdf)).resolve() if urdf is not None else None
    dirs = [Path(os.fspath(d)) for d in package_dirs]
    if not written.startswith("package://"):
        local = written[len("file://") :] if written.startswith("file://") else written
        folders = [urdf_file.parent] if urdf_file is not None else []
        if urdf_file is None and not Path(local).is_absolute():
            raise InvalidFileError(
                "mesh",
                written,
                "a mesh path relative to a URDF file",
                f"the mesh {written!r} is relative to the URDF's folder, and URDF text has none",
            )
        base = urdf_file.parent if urdf_file is not None else Path("/")
        roots = [*folders, *dirs] if trusted_dirs else folders
        return check_mesh_path(base / local, roots, allow_any, name=written)
    package, _, rest = written[len("package://") :].partition("/")
    found = [
        (d / package, d / package / rest)
        for d in dirs
        if (d / package / rest).exists()
        and (
            trusted_dirs
            or (urdf_file is not None and urdf_file.is_relative_to((d / package).resolve()))
        )
    ]
    if not found:
        raise InvalidFileError(
            "mesh",
            written,
            "a mesh in a package directory",
            f"the mesh {written!r} is in none of the package directories "
            f"({', '.join(str(d) for d in dirs) or 'none given'})",
        )
    package_folder, file = found[0]
    return check_mesh_path(file, [package_folder], allow_any, name=written)


def mesh_files(
    urdf: str | os.PathLike,
    package_dirs: Sequence[str | os.PathLike] = (),
    allow_any: bool = False,
    *,
    trusted_dirs: bool = True,
) -> list[Path]:
    """The mesh files of the URDF file ``urdf``, each found and checked by :func:`resolve_mesh`.

    Raises
    ------
    InvalidFileError
        Naming the mesh, for one outside the allowed folders or a package mesh found nowhere.
    """
    root = _safe_root(read_document(urdf), os.fspath(urdf))
    return [
        resolve_mesh(
            element.get("filename", ""), urdf, package_dirs, allow_any, trusted_dirs=trusted_dirs
        )
        for element in root.iter("mesh")
    ]
