"""Robot <-> URDF conversion: the logic behind :mod:`moro.urdf`, free of the ``Robot`` facade.

:func:`robot_to_urdf` writes the numeric chain of any robot :func:`moro._model.robot_chain`
accepts; :func:`robot_from_urdf` builds the DH rows of a URDF serial chain and hands them to
``robot_class(*rows, convention=..., base=..., tool=..., joint_names=...)``, then sets its joint
limits, continuous joints and inertials. ``moro.core`` calls this module (never the other way
round), so there is no import cycle. The conventions are stated in :mod:`moro.urdf`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple, TypeVar

import numpy as np
from sympy import Float, Integer, Matrix, pi

from moro._io.dh_from_axes import DEFAULT_TOLERANCE, JointAxis, fit_dh
from moro._io.urdf_bodies import link_meshes, rigid_bodies, warn_dropped_masses
from moro._model import checks
from moro._model.angles import snapped_angle
from moro._model.checks import choice, positive_number
from moro._model.joint_variables import joint_variable
from moro.chain import Inertial
from moro.errors import (
    InvalidFileError,
    InvalidTypeError,
    InvalidValueError,
    UnsupportedRobotError,
)

RobotT = TypeVar("RobotT")

MOVABLE = ("revolute", "continuous", "prismatic")


# ---------------------------------------------------------------------- export
def robot_to_urdf(
    robot: Any,
    path: str | os.PathLike | None = None,
    *,
    parameters: Mapping | None = None,
    name: str | None = None,
) -> str:
    """URDF text of ``robot`` (any robot :func:`~moro._model.robot_chain.robot_chain` takes);
    written to ``path`` when it is given. ``name`` defaults to ``"moro_robot"``."""
    from moro._io.files import export_document

    return export_document(robot, path, parameters, name, _render_urdf).decode("utf-8")


def _render_urdf(chain: Any, _reasons: Mapping, name: str, folder: Any) -> bytes:
    """The adapter's URDF bytes of ``chain``, in the argument order of
    ``files.export_document`` (the URDF needs no reasons: it writes what the chain has)."""
    from moro.adapters.urdf import chain_to_urdf

    return chain_to_urdf(chain, name, folder)


# ---------------------------------------------------------------------- reading the source
URDF_SUFFIXES = (".urdf", ".xml")


def _names_a_path(source: str) -> bool:
    """Whether a string that is not an arm name reads as a path: a URDF suffix or a separator."""
    return source.lower().endswith(URDF_SUFFIXES) or any(
        sep in source for sep in {"/", os.sep, os.altsep or "/"}
    )


class _Source(NamedTuple):
    """A URDF read: its bytes, its name in messages, the default ends of the chain, the file
    (``None`` for text) and the default folders of its meshes (``trusted``: given, not guessed).
    """

    document: bytes | str
    label: str
    base_link: str | None
    tip_link: str | None
    file: Path | None
    mesh_dirs: tuple[Path, ...]
    trusted: bool


def _read_source(source, max_bytes: int) -> _Source:
    """The :class:`_Source` of a path, text or arm name.

    Text is bytes, or a string starting with ``<`` (after white space). A string without a
    separator or a URDF suffix that names an example-robot-data arm is that arm, even when a
    file of that name exists in the working directory (write ``./ur5`` for the file); any other
    string, and any ``os.PathLike``, is a file path. The meshes of an arm are in the package's
    ``share`` folder; those of a file in a package above it that holds it (guessed folders).
    """
    from moro._io import example_robot_data as erd
    from moro.adapters.urdf import read_document

    if isinstance(source, (bytes, bytearray)):
        return _Source(bytes(source), "URDF text", None, None, None, (), True)
    if isinstance(source, str) and source.lstrip().startswith("<"):
        return _Source(source, "URDF text", None, None, None, (), True)
    if not isinstance(source, (str, os.PathLike)):
        raise InvalidTypeError(
            "source",
            source,
            "a path, URDF text or a robot name",
            f"source must be a path, URDF text or a robot name, got {type(source).__name__}",
        )
    if isinstance(source, str) and source in erd.ROBOTS:
        entry, file = erd.example_robot(source), erd.urdf_path(source)
        label = f"{source} ({entry.file})"
        folders = (erd.package_directory(),)
        document = read_document(file, max_bytes)
        return _Source(document, label, entry.base_link, entry.tip_link, file, folders, True)
    if isinstance(source, str) and not _names_a_path(source) and not Path(source).is_file():
        raise InvalidFileError(
            "source",
            source,
            "a URDF file, URDF text or an example-robot-data arm",
            f"source {source!r}: no such file, and not URDF text (starting with '<') or the "
            f"name of an example-robot-data arm ({', '.join(erd.ROBOTS)})",
        )
    document, file = read_document(source, max_bytes), Path(os.fspath(source))
    folders = tuple(file.resolve().parents)
    return _Source(document, os.fspath(source), None, None, file, folders, False)


# ---------------------------------------------------------------------- the serial chain
def _names(names, limit: int = 12) -> str:
    names = sorted(names)
    shown = ", ".join(repr(n) for n in names[:limit])
    return shown + (f", ... ({len(names)} in all)" if len(names) > limit else "")


class _Tree:
    """Parent and child maps of a URDF tree, checked: known links, one parent each, no cycle."""

    def __init__(self, tree, label: str):
        self.links, self.label = tree.links, label
        self.parent_joint, self.child_joints = {}, {name: [] for name in tree.links}
        for joint in tree.joints:
            for role, link in (("parent", joint.parent), ("child", joint.child)):
                if link not in self.links:
                    raise InvalidValueError(
                        label,
                        link,
                        "a <link> of the URDF",
                        f"{label} line {joint.line}: joint {joint.name!r} names the {role} link "
                        f"{link!r}, which is not a <link> of the URDF (missing link)",
                    )
            if joint.child in self.parent_joint:
                first = self.parent_joint[joint.child].name
                raise InvalidValueError(
                    label,
                    joint.child,
                    "a tree: one parent joint per link",
                    f"{label} line {joint.line}: link {joint.child!r} is the child of both joint "
                    f"{first!r} and joint {joint.name!r}; a URDF must be a tree (it has a cycle or "
                    "a closed loop)",
                )
            self.parent_joint[joint.child] = joint
            self.child_joints[joint.parent].append(joint)
        self._check_acyclic()

    def _check_acyclic(self) -> None:
        """``ValueError`` on a cycle; one walk up from each link, each link visited once."""
        done: set[str] = set()
        for start in self.links:
            chain, on_chain, link = [], set(), start
            while link not in done:
                if link in on_chain:
                    loop = chain[chain.index(link) :]
                    raise InvalidValueError(
                        self.label,
                        loop,
                        "a tree",
                        f"{self.label}: the joints form a cycle through the links {loop}; a URDF "
                        "must be a tree",
                    )
                chain.append(link)
                on_chain.add(link)
                if link not in self.parent_joint:
                    break
                link = self.parent_joint[link].parent
            done.update(chain)

    def ancestors(self, link: str) -> list[str]:
        """``[link, its parent, ..., the root]``; ``ValueError`` on a cycle."""
        chain, seen = [link], {link}
        while chain[-1] in self.parent_joint:
            parent = self.parent_joint[chain[-1]].parent
            if parent in seen:
                loop = chain[chain.index(parent) :]
                raise InvalidValueError(
                    self.label,
                    loop,
                    "a tree",
                    f"{self.label}: the joints form a cycle through the links {loop}; a URDF must "
                    "be a tree",
                )
            chain.append(parent)
            seen.add(parent)
        return chain

    def check_link(self, name: object, argument: str) -> str:
        """``name`` when it is a link of the tree; else an error listing the links."""
        if not isinstance(name, str) or name not in self.links:
            raise InvalidValueError(
                argument,
                name,
                f"a link of {self.label}",
                f"{argument} {name!r} is not a link of {self.label}; links: {_names(self.links)}",
            )
        return name

    def leaves_below(self, link: str) -> list[str]:
        leaves, stack = [], [link]
        while stack:
            current = stack.pop()
            children = [joint.child for joint in self.child_joints[current]]
            stack += children
            if not children:
                leaves.append(current)
        return leaves

    def root(self) -> str:
        if not self.links:
            raise InvalidValueError(
                self.label,
                "no <link>",
                "a robot with links and joints",
                f"{self.label} has no <link> and no <joint> elements; a URDF robot needs links "
                "joined by joints",
            )
        roots = [link for link in self.links if link not in self.parent_joint]
        if len(roots) != 1:
            raise InvalidValueError(
                "base_link",
                None,
                "one of the root links",
                f"{self.label} has the root links {_names(roots)}; pass base_link= one of them",
            )
        return roots[0]

    def path(self, base: str, tip: str) -> list[tuple[object, bool]]:
        """Joints from ``base`` to ``tip``, each with ``True`` when walked parent to child."""
        up, down = self.ancestors(base), self.ancestors(tip)
        below_tip = set(down)
        common = next((link for link in up if link in below_tip), None)
        if common is None:
            raise InvalidValueError(
                "tip_link",
                tip,
                f"a link connected to base_link {base!r}",
                f"base_link {base!r} and tip_link {tip!r} are not connected in {self.label}",
            )
        backwards = [self.parent_joint[link] for link in up[: up.index(common)]]
        forwards = [self.parent_joint[link] for link in reversed(down[: down.index(common)])]
        return [(joint, False) for joint in backwards] + [(joint, True) for joint in forwards]


def _combined(inertials: list[Inertial]) -> Inertial:
    """One rigid body from several, all in one frame (parallel-axis theorem)."""
    mass = sum(i.mass for i in inertials)
    com = sum(i.mass * i.com for i in inertials) / mass if mass > 0 else np.zeros(3)
    inertia = np.zeros((3, 3))
    for body in inertials:
        r = body.com - com
        inertia += body.inertia + body.mass * ((r @ r) * np.eye(3) - np.outer(r, r))
    return Inertial(mass, com, inertia)


def _physical(inertial: Inertial, link: str, tree: _Tree) -> Inertial:
    """``inertial`` when its inertia is positive semi-definite (principal moments >= 0)."""
    moments = np.linalg.eigvalsh((inertial.inertia + inertial.inertia.T) / 2)
    if moments[0] < -1e-9 * max(1.0, abs(moments[-1])):
        where = f"{tree.label} line {tree.links[link].line}"
        raise InvalidValueError(
            tree.label,
            moments.tolist(),
            "an inertia with principal moments >= 0",
            f"{where}: link {link!r} has an inertia no body can have (principal moments "
            f"{', '.join(f'{m:.6g}' for m in moments)}; a negative moment, e.g. ixx < 0)",
        )
    return inertial


def _rigid_body(tree: _Tree, group) -> tuple[Inertial | None, bool]:
    """Inertial (base_link frame at q = 0) of a body's links ``group`` (``(link, pose)``
    pairs); any declared?"""
    bodies = [
        _physical(tree.links[link].inertial, link, tree).transformed(H)
        for link, H in group
        if tree.links[link].inertial is not None
    ]
    return (_combined(bodies) if bodies else Inertial(0.0, np.zeros(3), np.zeros((3, 3)))), bool(
        bodies
    )


def _walk(tree: _Tree, base: str, tip: str):
    """Movable joints on the path, their axes and child-link poses at q = 0, and the tip pose."""
    joints, axes, poses, H = [], [], [], np.eye(4)
    for joint, forwards in tree.path(base, tip):
        where = f"{tree.label} line {joint.line}: joint {joint.name!r}"
        if not forwards:
            if joint.type != "fixed":
                raise UnsupportedRobotError(
                    "base_link",
                    base,
                    "a base_link above every movable joint of the chain",
                    f"{where} is {joint.type} and lies above base_link {base!r} on the way to "
                    f"tip_link {tip!r}; only fixed joints can be walked child to parent: choose a "
                    "base_link above it",
                )
            H = H @ np.linalg.inv(joint.origin)
            continue
        if joint.type in ("floating", "planar"):
            raise UnsupportedRobotError(
                tree.label,
                joint.type,
                "revolute, continuous, prismatic or fixed joints",
                f"{where} is {joint.type}: a DH chain has only revolute, continuous, prismatic and "
                "fixed joints",
            )
        if joint.mimic is not None and joint.type in MOVABLE:
            raise UnsupportedRobotError(
                tree.label,
                joint.name,
                "independent joints",
                f"{where} mimics joint {joint.mimic!r}: a coupled joint cannot be a DH row",
            )
        H = H @ joint.origin
        if joint.type in MOVABLE:
            kind = "p" if joint.type == "prismatic" else "r"
            joints.append(joint)
            axes.append(JointAxis(H[:3, 3].copy(), H[:3, :3] @ joint.axis, kind))
            poses.append(H.copy())
    if not joints:
        raise InvalidValueError(
            "tip_link",
            tip,
            f"a link beyond a movable joint below {base!r}",
            f"{tree.label} has no movable joint between base_link {base!r} and tip_link {tip!r}",
        )
    return joints, axes, poses, H


# ---------------------------------------------------------------------- numbers for SymPy
def _length(x: float, tiny: float = 1e-12):
    return Integer(0) if abs(x) < tiny else Float(x)


def _angle(x: float):
    """``x`` (rad) exact when within 1e-9 of a multiple of pi/12 (:mod:`moro._model.angles`)."""
    return snapped_angle(Float(x))


def _transform(H: np.ndarray):
    if np.abs(H - np.eye(4)).max() < 1e-12:
        return None
    return Matrix(
        4,
        4,
        lambda i, j: (
            Integer(round(H[i, j])) if abs(H[i, j] - round(H[i, j])) < 1e-12 else Float(H[i, j])
        ),
    )


def _dh_entries(row, q) -> tuple:
    if row.joint_type == "r":
        return (_length(row.a), _angle(row.alpha), _length(row.d0), q + _angle(row.theta0), "r")
    return (_length(row.a), _angle(row.alpha), q + _length(row.d0), _angle(row.theta0), "p")


def _chain_ends(tree: _Tree, base_link, tip_link, defaults: tuple) -> tuple[str, str]:
    """``(base, tip)``: the given links, else the source's defaults, else the root and its leaf."""
    default_base, default_tip = defaults
    base = tree.check_link(
        base_link if base_link is not None else default_base or tree.root(), "base_link"
    )
    if tip_link is None and default_tip is None:
        leaves = tree.leaves_below(base)
        if len(leaves) != 1:
            raise InvalidValueError(
                "tip_link",
                None,
                "one of the tips",
                f"{tree.label} branches below {base!r}: pass tip_link= one of the tips "
                f"{_names(leaves)}",
            )
        tip_link = leaves[0]
    return base, tree.check_link(tip_link if tip_link is not None else default_tip, "tip_link")


def _set_inertials(robot, tree: _Tree, groups, frames) -> None:
    """Masses, centres of mass and inertias of the moving bodies ``groups`` in the DH frames
    ``frames`` (q = 0, base_link frame), when the URDF declares any."""
    bodies = [_rigid_body(tree, group) for group in groups]
    if not any(declared for _, declared in bodies):
        return
    in_dh_frames = [body.transformed(np.linalg.inv(F)) for (body, _), F in zip(bodies, frames)]
    robot.masses = [Float(body.mass) for body in in_dh_frames]
    robot.cm_positions = [[_length(x) for x in body.com] for body in in_dh_frames]
    symmetric = [(body.inertia + body.inertia.T) / 2 for body in in_dh_frames]  # no float noise
    robot.inertia_tensors = [
        Matrix(3, 3, [_length(x, 1e-15) for x in inertia.ravel()]) for inertia in symmetric
    ]
    robot.gravity = (0, 0, -9.81)


def _options(convention, tolerance, max_bytes, max_elements) -> tuple[str, dict[str, int]]:
    """The checked convention, and the document limits (``None``: the adapter's defaults)."""
    from moro.adapters.urdf import DEFAULT_MAX_BYTES, DEFAULT_MAX_ELEMENTS

    try:
        convention = choice(convention, "convention", ("standard", "modified"))
    except (InvalidTypeError, InvalidValueError):
        raise InvalidValueError(
            "convention",
            convention,
            "'standard' or 'modified'",
            f"convention must be 'standard' or 'modified', got {convention!r}",
        ) from None
    if not positive_number(tolerance, "tolerance", wrong_type=InvalidValueError) < 1e-2:
        raise InvalidValueError(
            "tolerance",
            tolerance,
            "a number in (0, 0.01)",
            f"tolerance must be a number in (0, 0.01), got {tolerance!r}",
        )
    limits = {
        "max_bytes": DEFAULT_MAX_BYTES if max_bytes is None else max_bytes,
        "max_elements": DEFAULT_MAX_ELEMENTS if max_elements is None else max_elements,
    }
    for key, value in limits.items():
        limits[key] = checks.integer(value, key, minimum=1)
    return convention, limits


def robot_from_urdf(
    source: str | bytes | os.PathLike,
    *,
    base_link: str | None = None,
    tip_link: str | None = None,
    convention: str = "standard",
    tolerance: float = DEFAULT_TOLERANCE,
    robot_class: type[RobotT],
    max_bytes: int | None = None,
    max_elements: int | None = None,
    package_dirs: Sequence | None = None,
) -> RobotT:
    """The DH robot (a ``robot_class``) of the serial chain from ``base_link`` to ``tip_link``.

    ``source`` is a URDF file path, URDF text or the name of an example-robot-data arm (its own
    base and tip are the defaults); ``max_bytes`` and ``max_elements`` (``None``: the defaults
    of :mod:`moro.adapters.urdf`) limit the document; ``package_dirs`` (``None``: the arm's
    package, or guessed folders above a file) are where ``package://`` meshes are found; see
    :func:`moro.urdf.robot_from_urdf`.
    """
    from moro.adapters.urdf import parse_urdf

    convention, limits = _options(convention, tolerance, max_bytes, max_elements)
    read = _read_source(source, limits["max_bytes"])
    tree = _Tree(parse_urdf(read.document, read.label, **limits), read.label)
    base, tip = _chain_ends(tree, base_link, tip_link, (read.base_link, read.tip_link))
    joints, axes, poses, tip_pose = _walk(tree, base, tip)
    fit = fit_dh(axes, tip_pose, convention, tolerance)
    qs = [joint_variable(f"q_{k}") for k in range(1, len(joints) + 1)]
    robot = robot_class(
        *(_dh_entries(row, q) for row, q in zip(fit.rows, qs)),
        convention=convention,
        base=_transform(fit.base),
        tool=_transform(fit.tool),
        joint_names=[joint.name for joint in joints],
    )
    _set_joint_data(robot, joints)
    bodies = rigid_bodies(tree, base, joints, poses)
    _set_inertials(robot, tree, bodies[1:], fit.frames[1:])
    warn_dropped_masses(tree, bodies, joints)
    given = _package_dirs(package_dirs)
    dirs, trusted = (read.mesh_dirs, read.trusted) if given is None else (given, True)
    robot.meshes = link_meshes(tree, bodies, fit.frames, read.file, dirs, trusted)
    return robot


def _package_dirs(value: Any) -> tuple[Path, ...] | None:
    """``package_dirs`` as paths (``None`` kept): a sequence of ``str`` or path-like folders."""
    if value is None:
        return None
    checks.collection(value, "package_dirs")
    for k, folder in enumerate(value):
        checks.instance(folder, f"package_dirs[{k}]", (str, os.PathLike))
    return tuple(Path(os.fspath(folder)) for folder in value)


def _set_joint_data(robot, joints) -> None:
    """Position, velocity and effort limits, continuous joints, ``<dynamics>`` friction."""
    robot.joint_limits = [
        (-pi, pi) if j.type == "continuous" else (j.lower, j.upper) for j in joints
    ]
    robot.continuous_joints = tuple(
        k for k, j in enumerate(joints, start=1) if j.type == "continuous"
    )
    robot.velocity_limits = [joint.velocity for joint in joints]
    robot.effort_limits = [joint.effort for joint in joints]
    if any(joint.damping or joint.friction for joint in joints):
        robot.viscous_friction = [Float(joint.damping) for joint in joints]
        robot.coulomb_friction = [Float(joint.friction) for joint in joints]
