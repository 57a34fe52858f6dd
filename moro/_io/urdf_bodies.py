"""The rigid bodies of a URDF serial chain: which links move together, their meshes, and the
masses an import leaves out.

Body 0 is every link joined to ``base_link`` by fixed joints (walked both ways: it is the
world's body); body ``k`` is the child link of the chain's movable joint ``k`` and every link
fixed below it. Link poses are at q = 0 in the ``base_link`` frame (4x4, metres). A movable
joint off the chain that hangs on a moving body (``k >= 1``) takes its whole subtree out of the
DH robot: the masses there are reported with :class:`~moro.errors.DroppedMassWarning`. Subtrees
hanging on body 0 are fixed to the world and play no part in the arm's dynamics.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from moro._model.link_meshes import LinkMesh
from moro.chain import MESH_KINDS
from moro.errors import DroppedMassWarning, InvalidFileError

Group = list[tuple[str, np.ndarray]]  # (link name, pose at q = 0 in the base_link frame)


def fixed_group(tree: Any, start: str, pose: np.ndarray, *, both_ways: bool) -> Group:
    """``start`` and the links joined to it by fixed joints (below it; also above when
    ``both_ways``), breadth first in document order, with their poses."""
    group, seen, index = [(start, pose)], {start}, 0
    while index < len(group):
        link, H = group[index]
        index += 1
        neighbours = [(j.child, H @ j.origin) for j in tree.child_joints[link] if j.type == "fixed"]
        parent = tree.parent_joint.get(link)
        if both_ways and parent is not None and parent.type == "fixed":
            neighbours.append((parent.parent, H @ np.linalg.inv(parent.origin)))
        for other, G in neighbours:
            if other not in seen:
                seen.add(other)
                group.append((other, G))
    return group


def rigid_bodies(tree: Any, base: str, joints: Sequence, poses: Sequence) -> list[Group]:
    """Body 0 (on ``base``) and the body of each movable chain joint (``joints``, whose child
    links sit at ``poses``), as link groups (module docstring)."""
    bodies = [fixed_group(tree, base, np.eye(4), both_ways=True)]
    for joint, pose in zip(joints, poses):
        bodies.append(fixed_group(tree, joint.child, pose, both_ways=False))
    return bodies


def warn_dropped_masses(tree: Any, bodies: list[Group], joints: Sequence) -> None:
    """A :class:`DroppedMassWarning` naming the links with mass behind movable joints off the
    chain that hang on a moving body (``bodies[1:]``); nothing when there are none."""
    on_chain = {joint.name for joint in joints}
    dropped, stack = [], []
    for group in bodies[1:]:
        for link, _ in group:
            stack += [
                j.child
                for j in tree.child_joints[link]
                if j.type != "fixed" and j.name not in on_chain
            ]
    while stack:
        link = stack.pop()
        inertial = tree.links[link].inertial
        if inertial is not None and inertial.mass > 0:
            dropped.append((link, inertial.mass))
        stack += [j.child for j in tree.child_joints[link]]
    if dropped:
        names = ", ".join(f"{link!r} ({mass:g} kg)" for link, mass in sorted(dropped))
        warnings.warn(
            f"{tree.label}: the links {names} move on joints off the chain and are left out; "
            f"the DH robot's dynamics lack their {sum(m for _, m in dropped):g} kg",
            DroppedMassWarning,
            stacklevel=4,
        )


def link_meshes(
    tree: Any,
    bodies: list[Group],
    frames: Sequence[np.ndarray],
    urdf: str | os.PathLike | None,
    package_dirs: Sequence,
    trusted_dirs: bool,
) -> list[LinkMesh]:
    """The meshes of each body's links, placed in DH frame {k} (``frames[k]``, q = 0, in the
    ``base_link`` frame); each file found by :func:`moro.adapters.urdf.resolve_mesh` for the
    URDF file ``urdf`` (``None`` for text) in ``package_dirs``, or left unread (``path=None``);
    per body, the visual meshes come first."""
    from moro.adapters.urdf import resolve_mesh

    meshes = []
    for k, (group, frame) in enumerate(zip(bodies, frames)):
        to_dh = np.linalg.inv(frame)
        in_order = [  # visual meshes first, as a URDF link lists them
            (H, mesh)
            for kind in MESH_KINDS
            for link, H in group
            for mesh in tree.links[link].meshes
            if mesh.kind == kind
        ]
        for H, mesh in in_order:
            try:
                file = resolve_mesh(mesh.filename, urdf, package_dirs, trusted_dirs=trusted_dirs)
            except InvalidFileError:  # not found or not trusted: kept, written, never read
                file = None
            path = os.fspath(file) if file is not None and file.is_file() else None
            origin = to_dh @ H @ mesh.origin
            meshes.append(LinkMesh(k, mesh.kind, mesh.filename, origin, mesh.scale, path))
    return meshes
