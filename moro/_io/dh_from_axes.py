"""Denavit-Hartenberg rows from joint axes: the line-geometry construction.

Input: the joint axes of a serial chain at q = 0, as lines in the world frame (a point and a
unit direction, the direction being the joint's own axis so that q keeps its meaning and sign),
and the pose of the tip at q = 0. Output: numeric DH rows, ``base`` and ``tool`` such that the
DH model has the same forward kinematics at every q. (Product of exponentials: any frames whose
z-axes lie on the joint axes at q = 0, chained by the rows, reproduce the motion.)

Choices, for consecutive axes ``L_k``, ``L_{k+1}`` and their common normal:

- skew axes: the unique common normal;
- intersecting axes: ``a = 0``, the normal through the intersection, ``x = +-(z_k x z_{k+1})``;
- parallel axes (the normal is not unique): the normal through the previous frame's point on
  ``L_k``, so that ``d = 0`` there;
- coincident axes: no normal; ``a = d = 0`` and x is kept (``theta`` offset 0);
- the sign of every x-axis is chosen so that its ``theta`` offset lies in ``[-pi/2, pi/2]``, so
  ``a`` may be negative (as in the published UR tables); at exactly +-pi/2 the normal points
  from ``L_k`` to ``L_{k+1}`` (``a >= 0``), or along ``z_k x z_{k+1}`` for intersecting axes;
- a prismatic axis has a direction only: its line is placed through the joint's own origin;
- frame {0}: z along joint 1, origin at the foot of the world origin on that axis, x the world x
  projected (the world y when x is along the axis); ``base`` is its pose;
- the tip's z-line acts as axis n+1. Standard DH puts frame {n} on it (the normal through the
  tip origin when it is parallel to joint n, the tip frame itself when coincident), so ``tool``
  is a rotation about and a shift along z, the identity in the coincident case. Modified DH keeps
  frame {n} on joint n (Craig: ``d_n = 0`` and ``theta_n`` offset 0 when the tip's z-line is
  joint n's axis); ``tool`` is the rest.

Axes are parallel when the sine of their angle is below ``tolerance`` and intersect (or
coincide) when closer than ``tolerance`` metres: rounded numbers in a file (``1.5708`` for
pi/2) then give the intended table, at the price of a model error of about ``tolerance`` times
the reach. The rows make such axes exactly parallel (axis k+1 turned onto axis k's direction)
or exactly meeting (axis k+1 moved through the foot on axis k), and each next common normal is
taken with the rows' axis, so that fitting the rows' own axes again gives the same rows (a URDF
round trip is exact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from moro.chain import NumericDHRow, row_pre_post

DEFAULT_TOLERANCE = 1e-5


@dataclass(frozen=True)
class JointAxis:
    """A joint axis at q = 0: a point on it, its unit direction (world frame), ``"r"``/``"p"``."""

    point: np.ndarray
    direction: np.ndarray
    joint_type: str


@dataclass(frozen=True)
class DHFit:
    """Numeric DH rows, ``base`` ({0} in the world), ``tool`` (tip in {n}), frames {0..n}, q = 0."""

    rows: list[NumericDHRow]
    base: np.ndarray
    tool: np.ndarray
    frames: list[np.ndarray]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _frame(origin: np.ndarray, z: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Pose with the given origin, z-axis and (re-orthogonalised) x-axis."""
    z = _unit(z)
    x = _unit(x - (x @ z) * z)
    H = np.eye(4)
    H[:3, 0], H[:3, 1], H[:3, 2], H[:3, 3] = x, np.cross(z, x), z, origin
    return H


def _common_normal(p1, u1, p2, u2, reference, tolerance):
    """Feet ``P`` on line 1 and ``Q`` on line 2 of the common normal, and its unit direction.

    Parallel lines: the normal through the foot of ``reference`` on line 1. Coincident lines:
    ``P = Q`` = that foot and the direction ``None``.
    """
    w, r = np.cross(u1, u2), p2 - p1
    sine = np.linalg.norm(w)
    if sine < tolerance:
        P = p1 + ((reference - p1) @ u1) * u1
        offset = r - (r @ u1) * u1
        distance = np.linalg.norm(offset)
        return (P, P, None) if distance < tolerance else (P, P + offset, offset / distance)
    P = p1 + (np.cross(r, u2) @ w) / sine**2 * u1
    Q = p2 + (np.cross(r, u1) @ w) / sine**2 * u2
    distance = np.linalg.norm(Q - P)
    if distance < tolerance:  # line 2 is moved through P: the rows' axes meet exactly
        return P, P, w / sine
    return P, Q, (Q - P) / distance


def _oriented(x: np.ndarray, previous_x: np.ndarray) -> np.ndarray:
    """``x`` or ``-x``: the one at most pi/2 away from ``previous_x`` (``x`` itself on a tie)."""
    return -x if x @ previous_x < -1e-12 else x


def _angle(x0: np.ndarray, x1: np.ndarray, about: np.ndarray) -> float:
    return math.atan2(np.cross(x0, x1) @ about, x0 @ x1)


def _row(F0: np.ndarray, F1: np.ndarray, joint_type: str, convention: str) -> NumericDHRow:
    (x0, z0, o0), (x1, z1, o1) = (
        (F0[:3, 0], F0[:3, 2], F0[:3, 3]),
        (F1[:3, 0], F1[:3, 2], F1[:3, 3]),
    )
    step = o1 - o0
    if convention == "standard":
        return NumericDHRow(
            step @ x1, _angle(z0, z1, x1), step @ z0, _angle(x0, x1, z0), joint_type
        )
    return NumericDHRow(step @ x0, _angle(z0, z1, x0), step @ z1, _angle(x0, x1, z1), joint_type)


def _first_frame(axis: JointAxis) -> np.ndarray:
    u = axis.direction
    origin = axis.point - (axis.point @ u) * u
    x = np.array([1.0, 0.0, 0.0])
    if np.linalg.norm(x - (x @ u) * u) < 1e-6:
        x = np.array([0.0, 1.0, 0.0])
    return _frame(origin, u, x)


def fit_dh(
    axes: list[JointAxis], tip: np.ndarray, convention: str, tolerance: float = DEFAULT_TOLERANCE
) -> DHFit:
    """DH rows of the chain whose joint axes at q = 0 are ``axes`` and whose tip pose is ``tip``.

    ``convention`` is ``"standard"`` or ``"modified"``; see the module docstring for the choices.
    """
    n = len(axes)
    lines = [(a.point, _unit(a.direction)) for a in axes] + [(tip[:3, 3], tip[:3, 2])]
    ideal = [_first_frame(axes[0])]
    previous_Q, previous_x = ideal[0][:3, 3], ideal[0][:3, 0]
    for k in range(n):
        (p1, u1), (p2, u2) = lines[k], lines[k + 1]
        if np.linalg.norm(np.cross(u1, u2)) < tolerance:  # parallel within tolerance: exactly
            u2 = u1 if u1 @ u2 > 0 else -u1
        last = k == n - 1
        P, Q, x = _common_normal(p1, u1, p2, u2, tip[:3, 3] if last else previous_Q, tolerance)
        lines[k + 1] = (Q, u2)  # the rows' axis k+1 (through Q), for the next common normal
        if x is None and last and convention == "standard":
            P, Q, x = previous_Q, tip[:3, 3], tip[:3, 0]
        elif x is None:
            P, Q, x = previous_Q, previous_Q, previous_x
        else:
            x = _oriented(x, previous_x)
        ideal.append(_frame(Q, u2, x) if convention == "standard" else _frame(P, u1, x))
        previous_Q, previous_x = Q, x
    rows = [_row(ideal[k], ideal[k + 1], axes[k].joint_type, convention) for k in range(n)]
    frames = [ideal[0]]
    for row in rows:
        pre, post = row_pre_post(row, convention)
        frames.append(frames[-1] @ pre @ post)
    return DHFit(rows, ideal[0], np.linalg.inv(frames[-1]) @ tip, frames)
