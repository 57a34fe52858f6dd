"""Which closed-form inverse-kinematics family a 6-joint chain belongs to, read from its geometry.

A chain from DH rows is ``T(q) = B_0 Z_1(q_1) B_1 Z_2(q_2) ... B_5 Z_6(q_6) B_6`` with ``B_0`` the
placement of joint 1 in the world (base included), ``B_i`` the placement of joint ``i + 1`` on
joint ``i``, ``B_6`` the tool on joint 6 and ``Z_i`` the joint motion ``Rz(q)`` (revolute) or
``Tz(q)`` (prismatic) about the local z axis. The joint axes are lines fixed in their links, so
properties of their relative placement (parallel, meeting in a point) read at ``q = 0`` hold for
every ``q``. Two families have closed-form solutions here:

- ``"spherical_wrist"`` (Pieper): joints 4, 5, 6 revolute with axes meeting in one point (the
  wrist centre), joints 1, 2 revolute and either axes 1 and 2 meeting in a point (joint 3
  revolute or prismatic: Puma 560, Stanford arm) or axes 2 and 3 parallel, joint 3 revolute
  and axis 2 not parallel to axis 1 (KUKA-, ABB-, Fanuc-like arms with a shoulder offset);
- ``"three_parallel"`` (UR-type): all revolute, axes 2, 3, 4 parallel and not parallel to axis
  1, axes 5 and 6 meeting in a point, axis 5 not parallel to axis 4 (UR3/5/10 and e-series).

Lengths in m, angles in rad; two directions count as parallel within 1e-9 rad, two lines as
meeting when they pass within 1e-9 times the size of the robot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from moro.chain import PRISMATIC, REVOLUTE, Chain

SPHERICAL_WRIST = "spherical_wrist"
THREE_PARALLEL = "three_parallel"
FAMILIES = (SPHERICAL_WRIST, THREE_PARALLEL)
ANGLE_TOL = 1e-9  # rad: two directions closer than this are parallel
LENGTH_TOL = 1e-9  # times the size of the robot: two lines closer than this meet
EZ = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Geometry:
    """The constant transforms of a 6-joint chain and its joint axes at ``q = 0``.

    ``B`` is ``(7, 4, 4)`` (``B_0`` .. ``B_6`` of the module docstring), ``prismatic`` flags the
    joints, ``points`` and ``axes`` ``(6, 3)`` are a point and the unit direction of each
    joint axis in the frame of joint 1 (``B_0^-1`` applied), ``scale`` the size in m.
    """

    B: np.ndarray
    prismatic: tuple[bool, ...]
    points: np.ndarray
    axes: np.ndarray
    scale: float

    @property
    def length_tol(self) -> float:
        return LENGTH_TOL * self.scale


@dataclass(frozen=True)
class Family:
    """The family of a chain (``name`` is one of :data:`FAMILIES` or ``None``), the variant
    of the spherical wrist (``"intersecting_12"`` or ``"parallel_23"``), the geometry, and
    ``reason``: why the chain is in no family (``""`` when it is in one)."""

    name: str | None
    variant: str
    geometry: Geometry | None
    reason: str


def chain_geometry(chain: Chain) -> Geometry | str:
    """The :class:`Geometry` of ``chain``, or why it has none (not 6 joints about local z)."""
    if chain.dof != 6:
        return f"it has {chain.dof} joints, not 6"
    for i, joint in enumerate(chain.joints, start=1):
        if joint.kind not in (REVOLUTE, PRISMATIC) or not np.allclose(joint.axis, EZ):
            return f"joint {i} is not a DH joint about its local z axis"
    tool = chain.frame(chain.tool_frame)
    if tool.parent != 6:
        return "its tool frame is not carried by joint 6"
    B = np.array([joint.placement for joint in chain.joints] + [tool.placement], dtype=float)
    frames = [np.eye(4)]  # joint i's frame at q = 0 in joint 1's: B_1 ... B_{i-1}
    for i in range(1, 6):
        frames.append(frames[-1] @ B[i])
    frames = np.array(frames)
    return Geometry(
        B,
        tuple(joint.kind == PRISMATIC for joint in chain.joints),
        frames[:, :3, 3].copy(),
        frames[:, :3, 2].copy(),
        1.0 + float(np.abs(B[1:, :3, 3]).sum()),
    )


def _angle(d1: np.ndarray, d2: np.ndarray) -> float:
    """Angle between two lines of unit directions ``d1``, ``d2`` (0 .. pi / 2, rad)."""
    return float(np.arcsin(min(1.0, np.linalg.norm(np.cross(d1, d2)))))


def line_distance(p1, d1, p2, d2) -> float:
    """Shortest distance between the lines ``p1 + s d1`` and ``p2 + t d2`` (unit ``d``), m."""
    normal = np.cross(d1, d2)
    size = np.linalg.norm(normal)
    if size < ANGLE_TOL:
        return float(np.linalg.norm(np.cross(p2 - p1, d1)))
    return float(abs((p2 - p1).dot(normal)) / size)


def meeting_point(p1, d1, p2, d2) -> np.ndarray:
    """The midpoint of the closest points of two non-parallel lines (unit directions)."""
    w, b = p1 - p2, d1.dot(d2)
    d, e = d1.dot(w), d2.dot(w)
    s, t = (b * e - d) / (1 - b * b), (e - b * d) / (1 - b * b)
    return 0.5 * (p1 + s * d1 + p2 + t * d2)


def _point_line_distance(point, p, d) -> float:
    return float(np.linalg.norm(np.cross(point - p, d)))


def _meet(g: Geometry, i: int, j: int) -> str:
    """Why axes ``i`` and ``j`` (1-based) do not meet in one point, ``""`` if they do."""
    p, d = g.points, g.axes
    if _angle(d[i - 1], d[j - 1]) < ANGLE_TOL:
        return f"axes {i} and {j} are parallel"
    distance = line_distance(p[i - 1], d[i - 1], p[j - 1], d[j - 1])
    if distance > g.length_tol:
        return f"axes {i} and {j} pass {distance:.6g} m apart"
    return ""


def wrist_centre(g: Geometry) -> np.ndarray:
    """Where axes 4 and 5 meet, in joint 1's frame at ``q = 0`` (m)."""
    p, d = g.points, g.axes
    return meeting_point(p[3], d[3], p[4], d[4])


def _spherical_wrist(g: Geometry) -> tuple[str, str]:
    """``(variant, "")`` for a spherical-wrist chain, else ``("", the failing condition)``."""
    if any(g.prismatic[3:]) or any(g.prismatic[:2]):
        return "", "joints 1, 2, 4, 5 and 6 are not all revolute"
    for i, j in ((4, 5), (5, 6)):
        reason = _meet(g, i, j)
        if reason:
            return "", f"axes 4, 5, 6 do not meet in one point ({reason})"
    p, d, centre = g.points, g.axes, wrist_centre(g)
    off = _point_line_distance(centre, p[5], d[5])
    if off > g.length_tol:
        return "", f"axes 4, 5, 6 do not meet in one point (axis 6 passes {off:.6g} m away)"
    on_axis_3 = not g.prismatic[2] and _point_line_distance(centre, p[2], d[2]) <= g.length_tol
    if on_axis_3:
        return "", "the wrist centre lies on axis 3"
    meet_12 = _meet(g, 1, 2)
    if not meet_12:
        return "intersecting_12", ""
    if g.prismatic[2]:
        return "", f"joint 3 is prismatic and {meet_12}"
    if _angle(d[1], d[2]) >= ANGLE_TOL:
        return "", f"{meet_12} and axes 2 and 3 are not parallel"
    if _angle(d[0], d[1]) < ANGLE_TOL:
        return "", "axes 1, 2 and 3 are parallel"
    return "parallel_23", ""


def _three_parallel(g: Geometry) -> str:
    """``""`` for a UR-type chain, else the failing condition."""
    if any(g.prismatic):
        return "not all joints are revolute"
    d = g.axes
    for j in (3, 4):
        angle = _angle(d[1], d[j - 1])
        if angle >= ANGLE_TOL:
            return f"axes 2, 3, 4 are not parallel (axis {j} is {angle:.6g} rad from axis 2)"
    if _angle(d[0], d[1]) < ANGLE_TOL:
        return "axis 1 is parallel to axes 2, 3, 4"
    if _angle(d[3], d[4]) < ANGLE_TOL:
        return "axis 5 is parallel to axes 2, 3, 4"
    reason = _meet(g, 5, 6)
    return f"axes 5 and 6 do not meet ({reason})" if reason else ""


def chain_family(chain: Chain) -> Family:
    """The closed-form family of ``chain`` (the spherical wrist first when both apply)."""
    g = chain_geometry(chain)
    if isinstance(g, str):
        return Family(None, "", None, f"the closed forms need 6 joints about local z: {g}")
    variant, wrist = _spherical_wrist(g)
    if variant:
        return Family(SPHERICAL_WRIST, variant, g, "")
    parallel = _three_parallel(g)
    if not parallel:
        return Family(THREE_PARALLEL, "", g, "")
    reason = f"not a spherical wrist: {wrist}; not UR-type (three_parallel): {parallel}"
    return Family(None, "", g, reason)
