"""The simple shapes both exports draw: a cylinder along each link, a sphere at each joint.

A link runs straight from its joint's origin to the next joint's origin (the tool's for the
last one); the world's link runs from the world origin to the first joint. One radius serves
all: 3 % of the robot's total link length, within 5 mm and 5 cm; a joint sphere is 1.6 times
as large. Units: metres; colours are RGBA in [0, 1].
"""

from __future__ import annotations

import math

import numpy as np

from moro.chain import Chain

GREY = (0.6, 0.6, 0.62, 1.0)  # links
ORANGE = (0.95, 0.5, 0.1, 1.0)  # joints
JOINT_SPHERE_SCALE = 1.6  # joint sphere radius / link radius


def link_segments(chain: Chain) -> tuple[list[np.ndarray], float]:
    """Where each drawn link ends, and the one link radius.

    Parameters
    ----------
    chain : Chain

    Returns
    -------
    ends : list of numpy.ndarray, shape (3,)
        ``dof + 1`` points, m: ``ends[0]`` is the first joint's origin in the world frame,
        ``ends[k]`` the origin of joint ``k + 1`` (the tool for ``k = dof``) in joint ``k``'s
        frame.
    radius : float
        m, rounded to 0.1 mm.
    """
    placements = [joint.placement for joint in chain.joints]
    placements.append(chain.frame(chain.tool_frame).placement)
    ends = [np.asarray(H, dtype=float)[:3, 3].copy() for H in placements]
    reach = sum(math.hypot(*end) for end in ends)
    return ends, round(min(max(0.03 * reach, 0.005), 0.05), 4)
