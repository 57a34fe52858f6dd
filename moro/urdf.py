"""Robot <-> URDF: export a DH robot to URDF, import a URDF serial chain as DH rows.

Export (:func:`robot_to_urdf`, also ``robot.to_urdf``): the robot's numeric chain becomes a
URDF written with yourdfpy: ``base_link`` is the world frame, link ``k`` the frame of joint ``k``
(for standard DH that is frame {k-1} turned by ``q_k``), ``tool0`` the tool frame on a fixed
joint. Position limits come from ``robot.joint_limits``, velocity and effort limits from
``robot.velocity_limits`` and ``robot.effort_limits``; URDF requires both attributes and has no
word for "no limit", so a joint without one (``math.inf``) is written ``0``. Inertials are
written when masses, centres of mass and inertia tensors are all set and numeric. Cylinders
along the links and spheres at the joints give every viewer something to show. Only the file
``path`` is written.

Import (:func:`robot_from_urdf`, also ``Robot.from_urdf``): the serial chain from ``base_link``
to ``tip_link`` becomes DH rows (standard, or modified on request) by the line-geometry
construction of :mod:`moro._io.dh_from_axes` (the choices for parallel, intersecting and
coincident axes are listed there). Fixed joints are folded into the placements; fixed joints
may be walked backwards (child to parent) between ``base_link`` and the first movable joint, so
a UR's ``base`` frame can be the base. ``base`` is frame {0} in the ``base_link`` frame,
``tool`` the ``tip_link`` frame in {n}. The joint variables ``q_1(t) .. q_n(t)`` mean what the
URDF's joint positions mean (same zero, same sign). Joint names and position limits are kept;
continuous joints get the limits ``(-pi, pi)`` (every angle once) and are listed, 1-based, in
``robot.continuous_joints``; the numeric model leaves them unbounded. Velocity and effort limits
go to ``robot.velocity_limits`` and ``robot.effort_limits`` (``0`` or absent: ``math.inf``, no
limit; a negative one is refused). The inertials of the links rigidly attached to each moving
link are merged and moved into DH frame {k}; links behind
movable joints off the chain (fingers) are left out; gravity is ``(0, 0, -9.81)`` in the world,
i.e. the ``base_link`` frame (URDF worlds are z-up). Floating and planar joints, and mimic joints,
are errors only on the chain itself.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from moro._io import urdf_conversion
from moro._io.dh_from_axes import DEFAULT_TOLERANCE
from moro._model import checks
from moro._model.link_meshes import LinkMesh
from moro.core import Robot

__all__ = ["LinkMesh", "robot_from_urdf", "robot_to_urdf"]


def robot_to_urdf(
    robot: Robot,
    path: str | os.PathLike | None = None,
    *,
    parameters: dict | None = None,
    name: str | None = None,
) -> str:
    """URDF text of ``robot`` (see the module docstring); written to ``path`` when it is given.

    Parameters
    ----------
    robot : Robot
        The DH robot to export.
    path : str or os.PathLike, optional
        File to write (through a temporary file beside it); nothing is written without it.
    parameters : dict, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.
    name : str, optional
        The URDF robot name (default ``"moro_robot"``).

    Returns
    -------
    str
        The URDF document.

    Raises
    ------
    ValueError
        For a bad ``name`` or ``path``, or symbols left without a value (moro errors).
    TypeError
        For a ``robot`` that is not a :class:`~moro.core.Robot`, or a ``path`` that is not a
        file path.
    """
    checks.instance(robot, "robot", Robot)
    return urdf_conversion.robot_to_urdf(robot, path, parameters=parameters, name=name)


def robot_from_urdf(
    source: str | bytes | os.PathLike,
    *,
    base_link: str | None = None,
    tip_link: str | None = None,
    convention: str = "standard",
    tolerance: float = DEFAULT_TOLERANCE,
    max_bytes: int | None = None,
    max_elements: int | None = None,
    package_dirs: Sequence[str | os.PathLike] | None = None,
) -> Robot:
    """The DH robot of the serial chain from ``base_link`` to ``tip_link`` of a URDF.

    Parameters
    ----------
    source : str, bytes or os.PathLike
        A URDF file path, URDF text, or the name of an example-robot-data arm (see
        ``moro.robots.available()``; its own base and tip are the defaults). Bytes, and a
        string starting with ``<`` (after white space), are text; a string naming an arm is
        that arm, even when a file of that name is in the working directory (pass ``"./ur5"``
        or a ``Path`` for the file); any other string is a file path.
    base_link : str, optional
        The link of frame {0}'s parent; defaults to the root link.
    tip_link : str, optional
        The tool link; defaults to the only leaf below ``base_link`` (a branching tree needs it).
    convention : {"standard", "modified"}
        The DH convention of the rows.
    tolerance : float
        Axes closer than this (sine of the angle, metres) count as parallel or intersecting.
    max_bytes : int, optional
        The largest document read (default 50,000,000 bytes), checked before reading.
    max_elements : int, optional
        The most ``<link>`` and ``<joint>`` elements (default 100,000), and 20 times as many XML
        elements in all, counted before parsing.
    package_dirs : sequence of str or os.PathLike, optional
        Folders where ``package://NAME/...`` meshes are found (``DIR/NAME/...``) and trusted;
        by default an arm's package folder, or the folders above a file that hold it.

    Returns
    -------
    Robot

    Raises
    ------
    InvalidFileError
        (a ``ValueError``) for a missing or unreadable file, or a document over a limit.
    ValueError
        For a document, chain or argument that cannot give a DH robot (moro errors naming it).
    TypeError
        For a ``source`` that is not a path, text or name.
    """
    ends = {"base_link": base_link, "tip_link": tip_link}
    limits = {"max_bytes": max_bytes, "max_elements": max_elements, "package_dirs": package_dirs}
    return urdf_conversion.robot_from_urdf(
        source, convention=convention, tolerance=tolerance, robot_class=Robot, **ends, **limits
    )
