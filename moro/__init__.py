"""moro: kinematics and dynamics of serial robot manipulators.

One Denavit-Hartenberg description gives a SymPy model (``robot.T``, ``robot.J``, the equations
of motion) and a Pinocchio model (``robot.numeric()``) for fast numbers.
"""

from moro.core import Robot
from moro.transformations import dh, htmrot, htmtra, rot2htm, rotx, roty, rotz
from moro.version import __version__

__all__ = ["__version__", "Robot", "rotx", "roty", "rotz", "htmtra", "htmrot", "rot2htm", "dh"]
