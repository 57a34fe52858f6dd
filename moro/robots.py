"""A catalogue of serial robots with published Denavit-Hartenberg tables.

Each function returns a fresh :class:`~moro.Robot` with symbolic joints (``moro.abc.q1..q7``)
and numeric geometry in metres and radians, with its joint limits. Each takes ``base=`` (pose of
frame {0} in the world frame) and ``tool=`` (pose of the tool frame in the last DH frame {n}),
4x4 transforms as for :class:`~moro.Robot`. Sources are cited per robot; see
``shared/spec/reference-robots.md`` for the values the tests check.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from sympy import Expr, diag, pi, rad

from moro._model import checks
from moro.abc import q1, q2, q3, q4, q5, q6, q7
from moro.core import Robot
from moro.errors import UnphysicalInertiaWarning
from moro.transformations import htmtra

__all__ = [
    "available",
    "load",
    "package_directory",
    "panda",
    "planar_2r",
    "puma560",
    "stanford",
    "ur5",
    "ur5e",
    "ur10",
    "urdf_path",
]


def planar_2r(
    l1: Expr | float = 1, l2: Expr | float = 1, *, base: Any = None, tool: Any = None
) -> Robot:
    """Planar RR arm in the xy-plane with link lengths ``l1``, ``l2`` (numbers or symbols, m).

    Parameters
    ----------
    l1, l2 : number or SymPy expression
        Link lengths (m).
    base : 4x4 matrix, optional
        Pose of frame {0} in the world frame (SymPy or numeric), identity by default.
    tool : 4x4 matrix, optional
        Pose of the tool frame in frame {2}, identity by default.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError, TypeError
        For a length that is not a finite real number or expression, or a bad transform.
    """
    l1, l2 = checks.real_expression(l1, "l1"), checks.real_expression(l2, "l2")
    return Robot((l1, 0, 0, q1, "r"), (l2, 0, 0, q2, "r"), base=base, tool=tool)


def puma560(*, base: Any = None, tool: Any = None) -> Robot:
    """Puma 560, standard DH (Corke and Armstrong-Helouvry), rigid-body dynamics, no pedestal.

    Gravity is ``(0, 0, -9.81)`` in the world frame; add the 0.67183 m pedestal as
    ``puma560(base=htmtra(z=0.67183))`` if wanted.

    Parameters
    ----------
    base : 4x4 matrix, optional
        Pose of frame {0} in the world frame (SymPy or numeric), identity by default.
    tool : 4x4 matrix, optional
        Pose of the tool frame in frame {6}, identity by default.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError, TypeError
        When ``base`` or ``tool`` is not a 4x4 rigid transform.
    """
    robot = Robot(
        (0, pi / 2, 0, q1),
        (0.4318, 0, 0, q2),
        (0.0203, -pi / 2, 0.15005, q3),
        (0, pi / 2, 0.4318, q4),
        (0, -pi / 2, 0, q5),
        (0, 0, 0, q6),
        base=base,
        tool=tool,
    )
    robot.joint_limits = [(rad(-a), rad(a)) for a in (160, 110, 135, 266, 100, 266)]
    robot.masses = [0, 17.4, 4.8, 0.82, 0.34, 0.09]
    robot.cm_positions = [
        (0, 0, 0),
        (-0.3638, 0.006, 0.2275),
        (-0.0203, -0.0141, 0.070),
        (0, 0.019, 0),
        (0, 0, 0),
        (0, 0, 0.032),
    ]
    with warnings.catch_warnings():  # the published link 3 violates I1 + I2 >= I3: kept as is
        warnings.simplefilter("ignore", UnphysicalInertiaWarning)
        robot.inertia_tensors = _PUMA560_INERTIAS
    robot.gravity = (0, 0, -9.81)
    return robot


# Inertia tensors about the centres of mass (kg m^2), Armstrong, Khatib and Burdick (1986) as
# tabulated by Corke: link 3's principal moments violate the triangle inequality (as published).
_PUMA560_INERTIAS = (
    diag(0, 0.35, 0),
    diag(0.13, 0.524, 0.539),
    diag(0.066, 0.086, 0.0125),
    diag(1.8e-3, 1.3e-3, 1.8e-3),
    diag(0.3e-3, 0.4e-3, 0.3e-3),
    diag(0.15e-3, 0.15e-3, 0.04e-3),
)


def stanford(*, base: Any = None, tool: Any = None) -> Robot:
    """Stanford arm, standard DH; joint 3 is prismatic with ``d3`` in [0.3048, 1.27] m.

    Parameters
    ----------
    base : 4x4 matrix, optional
        Pose of frame {0} in the world frame (SymPy or numeric), identity by default.
    tool : 4x4 matrix, optional
        Pose of the tool frame in frame {6}, identity by default.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError, TypeError
        When ``base`` or ``tool`` is not a 4x4 rigid transform.
    """
    robot = Robot(
        (0, -pi / 2, 0.412, q1),
        (0, pi / 2, 0.154, q2),
        (0.0203, 0, q3, -pi / 2, "p"),
        (0, -pi / 2, 0, q4),
        (0, pi / 2, 0, q5),
        (0, 0, 0, q6),
        base=base,
        tool=tool,
    )
    robot.joint_limits = [(-pi, pi), (-pi, pi), (0.3048, 1.27), (-pi, pi), (-pi, pi), (-pi, pi)]
    return robot


def _universal_robot(a, d, base: Any, tool: Any) -> Robot:
    """A Universal Robots arm from its published standard-DH ``a`` and ``d`` (limits +-2 pi),
    placed by ``base`` and ``tool``."""
    alphas = (pi / 2, 0, 0, pi / 2, -pi / 2, 0)
    joints = (q1, q2, q3, q4, q5, q6)
    names = [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ]
    robot = Robot(*zip(a, alphas, d, joints), joint_names=names, base=base, tool=tool)
    robot.joint_limits = [(-2 * pi, 2 * pi)] * 6
    return robot


def ur5(*, base: Any = None, tool: Any = None) -> Robot:
    """Universal Robots UR5 (CB3), manufacturer's standard DH; the tip is the ``tool0`` flange.

    Parameters
    ----------
    base : 4x4 matrix, optional
        Pose of frame {0} in the world frame (SymPy or numeric), identity by default.
    tool : 4x4 matrix, optional
        Pose of the tool frame in frame {6}, identity by default.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError, TypeError
        When ``base`` or ``tool`` is not a 4x4 rigid transform.
    """
    return _universal_robot(
        (0, -0.425, -0.39225, 0, 0, 0), (0.089159, 0, 0, 0.10915, 0.09465, 0.0823), base, tool
    )


def ur5e(*, base: Any = None, tool: Any = None) -> Robot:
    """Universal Robots UR5e, manufacturer's standard DH.

    Parameters
    ----------
    base : 4x4 matrix, optional
        Pose of frame {0} in the world frame (SymPy or numeric), identity by default.
    tool : 4x4 matrix, optional
        Pose of the tool frame in frame {6}, identity by default.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError, TypeError
        When ``base`` or ``tool`` is not a 4x4 rigid transform.
    """
    return _universal_robot(
        (0, -0.425, -0.3922, 0, 0, 0), (0.1625, 0, 0, 0.1333, 0.0997, 0.0996), base, tool
    )


def ur10(*, base: Any = None, tool: Any = None) -> Robot:
    """Universal Robots UR10 (CB3), manufacturer's standard DH.

    Parameters
    ----------
    base : 4x4 matrix, optional
        Pose of frame {0} in the world frame (SymPy or numeric), identity by default.
    tool : 4x4 matrix, optional
        Pose of the tool frame in frame {6}, identity by default.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError, TypeError
        When ``base`` or ``tool`` is not a 4x4 rigid transform.
    """
    return _universal_robot(
        (0, -0.612, -0.5723, 0, 0, 0), (0.1273, 0, 0, 0.163941, 0.1157, 0.0922), base, tool
    )


def panda(*, base: Any = None, tool: Any = None) -> Robot:
    """Franka Emika Panda, manufacturer's modified (Craig) DH, the flange (0.107 m) as tool.

    Parameters
    ----------
    base : 4x4 matrix, optional
        Pose of frame {0} in the world frame (SymPy or numeric), identity by default.
    tool : 4x4 matrix, optional
        Pose of the tool frame in frame {7}; by default the flange, ``htmtra(z=0.107)``. A
        hand mounted on the flange at ``H`` is ``tool=htmtra(z=0.107) * H``.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError, TypeError
        When ``base`` or ``tool`` is not a 4x4 rigid transform.
    """
    robot = Robot(
        (0, 0, 0.333, q1),
        (0, -pi / 2, 0, q2),
        (0, pi / 2, 0.316, q3),
        (0.0825, pi / 2, 0, q4),
        (-0.0825, -pi / 2, 0.384, q5),
        (0, pi / 2, 0, q6),
        (0.088, pi / 2, 0, q7),
        convention="modified",
        base=base,
        tool=htmtra(z=0.107) if tool is None else tool,
        joint_names=[f"panda_joint{i}" for i in range(1, 8)],
    )
    robot.joint_limits = [
        (-2.8973, 2.8973),
        (-1.7628, 1.7628),
        (-2.8973, 2.8973),
        (-3.0718, -0.0698),
        (-2.8973, 2.8973),
        (-0.0175, 3.7525),
        (-2.8973, 2.8973),
    ]
    return robot


def available() -> dict[str, list[str]]:
    """Robot names by kind: ``"catalogue"`` (the DH functions of this module) and
    ``"example-robot-data"`` (the serial arms :func:`load` imports from that package's URDFs).

    Returns
    -------
    dict of str to list of str
    """
    from moro._io.example_robot_data import ROBOTS

    return {"catalogue": list(CATALOGUE), "example-robot-data": list(ROBOTS)}


def load(name: str) -> Robot:
    """The example-robot-data arm ``name`` as a DH robot (standard DH), from its URDF.

    The file is found through the installed package's metadata; the chain runs from the arm's
    base to its tip as listed in :mod:`moro._io.example_robot_data` (see
    :func:`moro.urdf.robot_from_urdf`).

    Parameters
    ----------
    name : str
        One of ``available()["example-robot-data"]``.

    Returns
    -------
    Robot

    Raises
    ------
    ValueError
        For an unknown name.
    ImportError
        When example-robot-data is not installed.
    """
    from moro._io.example_robot_data import example_robot
    from moro.urdf import robot_from_urdf

    example_robot(name)
    return robot_from_urdf(name)


CATALOGUE = {f.__name__: f for f in (planar_2r, puma560, stanford, ur5, ur5e, ur10, panda)}


def urdf_path(name: str) -> Path:
    """Path of the URDF file of the example-robot-data arm ``name`` (see :func:`available`).

    Found through the installed package's metadata, e.g. for meshes in
    ``RobotVisualizer.plot(..., backend="meshcat", urdf=urdf_path("panda"))``.

    Parameters
    ----------
    name : str
        One of ``available()["example-robot-data"]``.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        For an unknown name.
    ImportError
        When example-robot-data is not installed or the file is missing.
    """
    from moro._io.example_robot_data import urdf_path as located

    return located(name)


def package_directory() -> Path:
    """The folder in which example-robot-data's ``package://example-robot-data/...`` meshes
    resolve: the ``package_dirs`` entry for a URDF file that names them.

    E.g. ``Robot.from_urdf(path, package_dirs=[package_directory()])`` for a file written by
    ``Robot.from_urdf("ur5").to_urdf(path)``, whose meshes stay ``package://`` names.

    Returns
    -------
    pathlib.Path
        The installed distribution's ``share`` folder (found through its metadata).

    Raises
    ------
    ImportError
        When example-robot-data is not installed.
    """
    from moro._io.example_robot_data import package_directory as located

    return located()
