"""Numeric dynamic parameters of a link and their change of reference frame.

A link's 10 parameters ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (Pinocchio's
``dynamicParameters`` order) are its mass, first moment and inertia about the origin of a frame
A, in A's axes. Seen from a frame B in which A sits at ``(R, p)``, they are ``m``,
``R h + m p`` and ``R I Rᵀ − [Rh]×[p]× − [p]×[Rh]× − m [p]×²``: linear in the parameters, so
one 10 x 10 matrix per link maps the regressor of one frame to the other's.
"""

from __future__ import annotations

import numpy as np

from moro._model.dynamic_parameters import INERTIA_ENTRIES

PARAMETERS_PER_LINK = 10


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def parameters_seen_from(parameters: np.ndarray, placement: np.ndarray) -> np.ndarray:
    """A link's 10 parameters about frame A moved to frame B, A at ``placement`` in B.

    Parameters
    ----------
    parameters : numpy.ndarray, shape (10,)
        ``[m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` about A's origin, A's axes (kg, kg m,
        kg m^2).
    placement : numpy.ndarray, shape (4, 4)
        Pose of A in B.

    Returns
    -------
    numpy.ndarray, shape (10,)
        The same body's parameters about B's origin, in B's axes.
    """
    R, p = placement[:3, :3], placement[:3, 3]
    mass, h = parameters[0], R @ parameters[1:4]
    inertia = np.zeros((3, 3))
    for value, (r, k) in zip(parameters[4:], INERTIA_ENTRIES):
        inertia[r, k] = inertia[k, r] = value
    P, H = _skew(p), _skew(h)
    moved = R @ inertia @ R.T - H @ P - P @ H - mass * P @ P
    first_moment = h + mass * p
    return np.array([mass, *first_moment, *(moved[r, k] for r, k in INERTIA_ENTRIES)])


def frame_change_matrix(placement: np.ndarray) -> np.ndarray:
    """The 10 x 10 matrix ``X`` with ``π_B = X π_A`` (see :func:`parameters_seen_from`).

    Parameters
    ----------
    placement : numpy.ndarray, shape (4, 4)
        Pose of frame A in frame B.

    Returns
    -------
    numpy.ndarray, shape (10, 10)
    """
    return np.column_stack(
        [parameters_seen_from(unit, placement) for unit in np.eye(PARAMETERS_PER_LINK)]
    )
