"""moro: kinematics and dynamics of serial robot manipulators.

One Denavit-Hartenberg description gives a SymPy model (``robot.T``, ``robot.J``, the equations
of motion) and a Pinocchio model (``robot.numeric()``) for fast numbers. Solvers, trajectories,
dynamics, workspaces, URDF and visualization live in their submodules.
"""

from moro.core import Robot
from moro.transformations import (
    axa2rot,
    dh,
    eul2rot,
    htm2rot,
    htm2tra,
    htmrot,
    htmtra,
    invhtm,
    rot2axa,
    rot2eul,
    rot2htm,
    rotx,
    roty,
    rotz,
    rt2htm,
)
from moro.util import enable_vprinting
from moro.version import __version__

__all__ = [
    "Robot",
    "__version__",
    "axa2rot",
    "dh",
    "enable_vprinting",
    "eul2rot",
    "htm2rot",
    "htm2tra",
    "htmrot",
    "htmtra",
    "invhtm",
    "rot2axa",
    "rot2eul",
    "rot2htm",
    "rotx",
    "roty",
    "rotz",
    "rt2htm",
]
