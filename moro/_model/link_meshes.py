"""Mesh files on the links of a DH robot: what a URDF's ``<visual>`` and ``<collision>`` meshes
become on import, what the viewers draw and what ``to_urdf`` writes back.

A :class:`LinkMesh` sits on link ``link`` of the robot: 0 is the base (fixed to the world, its
``origin`` in DH frame {0}), ``k`` in ``1..dof`` the link moved by joint ``k`` (``origin`` in DH
frame {k}). ``origin`` is the 4x4 pose of the mesh file's frame, in metres; ``scale`` multiplies
the file's coordinates along its three axes. ``filename`` is the mesh as the URDF wrote it
(``package://...``, a relative or an absolute path); ``path`` the file it was found to be (under
the URDF's folder or a package directory), or ``None`` when it was not found or lies elsewhere:
such a mesh is kept and written back, never read. A ``path`` given by hand is trusted as it
is: the meshcat viewer reads that file and embeds it in its page.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from moro._model import checks
from moro.chain import MESH_KINDS
from moro.errors import InvalidIndexError, InvalidValueError


@dataclass(frozen=True)
class LinkMesh:
    """A mesh file on link ``link`` of a robot (0: the base), placed at ``origin`` in DH frame
    {link} (see the module docstring).

    Parameters
    ----------
    link : int
        0 (the base, frame {0}) to ``dof`` (the last link, frame {n}).
    kind : {"visual", "collision"}
        Drawn by the viewers, or the collision geometry.
    filename : str
        The mesh as the URDF writes it.
    origin : array_like, shape (4, 4)
        The mesh frame in DH frame {link} (a rigid transform, metres).
    scale : sequence of 3 float
        Factors along the mesh's x, y and z axes.
    path : str, optional
        The mesh file found for ``filename``; ``None`` when none was found or trusted.

    Raises
    ------
    InvalidValueError, InvalidTypeError
        For a bad entry, naming it (``mesh origin``, ``mesh scale``, ...).
    """

    link: int
    kind: str
    filename: str
    origin: np.ndarray = field(default_factory=lambda: np.eye(4))
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    path: str | None = None

    def __post_init__(self) -> None:
        set_field = object.__setattr__  # frozen: the checked values replace the given ones
        set_field(self, "link", checks.integer(self.link, "mesh link", minimum=0))
        set_field(self, "kind", checks.exact_choice(self.kind, "mesh kind", MESH_KINDS))
        checks.text(self.filename, "mesh filename")
        set_field(self, "origin", checks.rigid_transform(self.origin, "mesh origin"))
        scale = checks.fresh_float_array(self.scale, "mesh scale")
        if scale.shape != (3,):
            raise InvalidValueError("mesh scale", self.scale, "3 finite numbers")
        set_field(self, "scale", tuple(scale.tolist()))
        if self.path is not None:
            checks.text(self.path, "mesh path")

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, LinkMesh):
            return NotImplemented
        return (self.link, self.kind, self.filename, self.scale, self.path) == (
            other.link,
            other.kind,
            other.filename,
            other.scale,
            other.path,
        ) and bool(np.array_equal(self.origin, other.origin))

    __hash__ = None  # an array field: not hashable


def checked_meshes(meshes: Any, dof: int) -> tuple[LinkMesh, ...]:
    """``meshes`` as a tuple of :class:`LinkMesh` on links ``0..dof``.

    Parameters
    ----------
    meshes : sequence of LinkMesh or None
        ``None`` for no meshes.
    dof : int
        The robot's number of joints.

    Returns
    -------
    tuple of LinkMesh

    Raises
    ------
    InvalidTypeError
        For a value that is not a sequence, or an entry that is not a ``LinkMesh``.
    InvalidIndexError
        For a mesh on a link above ``dof``.
    """
    if meshes is None:
        return ()
    checks.collection(meshes, "meshes")
    checked = []
    for k, mesh in enumerate(meshes):
        checks.instance(mesh, f"meshes[{k}]", LinkMesh)
        if mesh.link > dof:
            raise InvalidIndexError(
                f"meshes[{k}]",
                mesh.link,
                f"a link 0 to {dof}",
                f"meshes[{k}] is on link {mesh.link}; this robot has the links 0 (base) to {dof}",
            )
        checked.append(mesh)
    return tuple(checked)
