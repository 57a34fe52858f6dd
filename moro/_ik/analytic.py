"""Closed-form pose inverse kinematics of the families of :mod:`moro._ik.families`, in NumPy.

Every solver works on ``G = B_0^-1 T B_6^-1`` (``(N, 4, 4)``: the pose of joint 6's frame, base
and tool removed, in joint 1's frame before its motion) and returns the joint values of its 8
branches, ``(N, 8, 6)`` (rad, m for a prismatic joint 3), NaN where a branch has no real
solution. Branch ``b = 4 i + 2 j + k`` takes root ``i`` of the first equation solved, ``j`` of
the second and ``k`` of the third (root 0 is ``atan2(b, a) + acos(...)``, root 1 the minus sign):

- spherical wrist, axes 1 and 2 meeting: ``i`` for joint 3 (distance of the wrist centre from
  the shoulder), ``j`` for joint 2 (its height along axis 1), ``k`` for joint 5 (wrist);
- spherical wrist, axes 2 and 3 parallel: ``i`` for joint 1 (shoulder), ``j`` for joint 3
  (elbow), ``k`` for joint 5 (wrist);
- UR-type: ``i`` for joint 1 (shoulder), ``j`` for joint 3 (elbow), ``k`` for joint 5 (wrist).

A free angle at a singular configuration (joint 4 with axes 4 and 6 aligned, joint 6 with axis 6
parallel to axes 2-4, joint 1 with the wrist centre on axis 1) is set by the formula's
``atan2`` of the vanishing components: any value is a solution, the others follow it.
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from moro._ik.families import (
    SPHERICAL_WRIST,
    Family,
    Geometry,
    chain_family,
    meeting_point,
    wrist_centre,
)
from moro.errors import UnsupportedRobotError

VERIFY_TOL = 1e-9  # m and rad: a branch whose FK misses the target by more is dropped
LIMIT_SLACK = 1e-12  # rad or m: values this close outside a limit are clipped onto it
TRIG_SLACK = 1e-10  # |c| / r up to 1 + this still counts as a (double) root of a cos + b sin = c
EZ = np.array([0.0, 0.0, 1.0])


def _roots(a, b, c) -> np.ndarray:
    """Both ``x`` with ``a cos x + b sin x = c`` (arrays broadcast), stacked on a new last axis.

    NaN where ``|c| > sqrt(a^2 + b^2)`` (no real root); where ``a = b = 0`` both roots are 0
    if ``c`` vanishes too (the angle is free), NaN otherwise.
    """
    r = np.hypot(a, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = c / r
    free = r < 1e-12
    ratio = np.where(free, np.where(np.abs(c) < 1e-12, 1.0, np.nan), ratio)
    ratio = np.where(np.abs(ratio) <= 1 + TRIG_SLACK, np.clip(ratio, -1.0, 1.0), np.nan)
    phi = np.where(free, 0.0, np.arctan2(b, a))
    delta = np.arccos(ratio)
    return np.stack((phi + delta, phi - delta), axis=-1)


def _trig_coefficients(k: np.ndarray, v: np.ndarray) -> tuple:
    """``(a, b, c0)`` with ``k . Rz(x) v = a cos x + b sin x + c0`` (vectors on the last axis)."""
    kx, ky, kz = k[..., 0], k[..., 1], k[..., 2]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    return kx * vx + ky * vy, ky * vx - kx * vy, kz * vz


def _rotate_z(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """``Rz(angle) v`` for vectors ``(..., 3)`` and angles ``(...)`` (broadcast)."""
    c, s = np.cos(angle), np.sin(angle)
    x, y = v[..., 0], v[..., 1]
    return np.stack((c * x - s * y, s * x + c * y, np.broadcast_to(v[..., 2], c.shape)), -1)


def _rz(angle: np.ndarray) -> np.ndarray:
    """Rotation matrices about z, ``(..., 3, 3)``."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros((*angle.shape, 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def _heading(v: np.ndarray) -> np.ndarray:
    """Angle of the xy part of vectors ``(..., 3)`` about z."""
    return np.arctan2(v[..., 1], v[..., 0])


def _transposed(R: np.ndarray) -> np.ndarray:
    return np.swapaxes(R, -1, -2)


class _Constants:
    """The rotations ``R[i]`` and translations ``t[i]`` of the placements ``B_i``."""

    def __init__(self, g: Geometry) -> None:
        self.R, self.t = g.B[:, :3, :3].copy(), g.B[:, :3, 3].copy()
        frames = [np.eye(4)]
        for i in range(1, 6):
            frames.append(frames[-1] @ g.B[i])
        self.frames = np.array(frames)  # joint i's frame at q = 0 (joint 1's frame)

    def local(self, point: np.ndarray, joint: int) -> np.ndarray:
        """``point`` (joint 1's frame at q = 0) in the frame of ``joint`` (1-based)."""
        F = self.frames[joint - 1]
        return F[:3, :3].T @ (point - F[:3, 3])


class _Wrist:
    """Joints 4, 5, 6 from ``R_w = Rz(q4) C4 Rz(q5) C5 Rz(q6)`` (axes 4, 5, 6 meeting)."""

    def __init__(self, c: _Constants) -> None:
        self.C4, self.C5 = c.R[4], c.R[5]
        self.k = self.C4.T @ EZ
        self.m = self.C5 @ EZ

    def solve(self, R_w: np.ndarray) -> np.ndarray:
        """``(..., 2, 3)`` joint values of both wrist branches for ``R_w`` ``(..., 3, 3)``."""
        a, b, c0 = _trig_coefficients(self.k, self.m)
        q5 = _roots(a, b, R_w[..., 2, 2] - c0)  # (..., 2)
        y = _rotate_z(self.m, q5) @ self.C4.T  # C4 Rz(q5) m
        x = R_w[..., None, :, 2]
        q4 = _heading(x) - _heading(y)
        head = _rz(q4) @ self.C4 @ _rz(q5) @ self.C5
        M = _transposed(head) @ R_w[..., None, :, :]
        q6 = np.arctan2(M[..., 1, 0], M[..., 0, 0])
        return np.stack((q4, q5, q6), axis=-1)


def _planar(a2, R2, b2, target) -> tuple[np.ndarray, np.ndarray]:
    """Joints 2 and 3 of a planar pair: ``Rz(q2) (a + R2 Rz(q3) b) = target`` in xy.

    ``a2``, ``b2`` are 3-vectors (their xy parts are used), ``R2`` maps z to +-z, ``target``
    ``(..., 3)``. Returns ``q3`` ``(..., 2)`` and ``q2`` ``(..., 2)``.
    """
    a, b = np.array([a2[0], a2[1], 0.0]), np.array([b2[0], b2[1], 0.0])
    k = R2.T @ a
    coeff_a, coeff_b, _ = _trig_coefficients(k, b)
    rhs = 0.5 * ((target[..., 0] ** 2 + target[..., 1] ** 2) - a.dot(a) - b.dot(b))
    q3 = _roots(coeff_a, coeff_b, rhs)
    reach = a + _rotate_z(b, q3) @ R2.T
    q2 = _heading(target[..., None, :]) - _heading(reach)
    return q3, q2


class SphericalWristSolver:
    """Pieper's decoupling: the wrist centre gives joints 1-3, the wrist rotation 4-6."""

    def __init__(self, family: Family) -> None:
        g = family.geometry
        c = self.c = _Constants(g)
        self.variant = family.variant
        centre = wrist_centre(g)
        self.w6, self.w3 = c.local(centre, 6), c.local(centre, 3)
        self.prismatic_3 = g.prismatic[2]
        self.wrist = _Wrist(c)
        if self.variant == "intersecting_12":
            o = meeting_point(g.points[0], g.axes[0], g.points[1], g.axes[1])
            self.h = float(o[2])  # the shoulder point, on axis 1 (joint 1's z axis)
            self.t1 = c.t[1] - self.h * EZ
            self.lam = float((c.R[1].T @ self.t1)[2])
        else:
            self.n1 = c.R[1][:, 2]
            self.delta = float(self.n1.dot(centre))

    def solve(self, G: np.ndarray) -> np.ndarray:
        """``(N, 8, 6)`` branches for the joint-6 poses ``G`` ``(N, 4, 4)``."""
        R_G, p_G = G[:, :3, :3], G[:, :3, 3]
        W = R_G @ self.w6 + p_G
        if self.variant == "intersecting_12":
            q1, q2, q3 = self._arm_intersecting(W)
        else:
            q1, q2, q3 = self._arm_parallel(W)
        c = self.c
        R_03 = _rz(q1) @ c.R[1] @ _rz(q2) @ c.R[2]
        if not self.prismatic_3:
            R_03 = R_03 @ _rz(q3)
        R_w = _transposed(R_03 @ c.R[3]) @ R_G[:, None, None, :, :]
        wrist = self.wrist.solve(R_w)  # (N, 2, 2, 2, 3)
        arm = np.broadcast_to(np.stack((q1, q2, q3), -1)[..., None, :], wrist.shape)
        return np.concatenate((arm, wrist), axis=-1).reshape(len(G), 8, 6)

    def _arm_intersecting(self, W: np.ndarray) -> tuple:
        """Joints 1-3 when axes 1 and 2 meet: ``|W - o|`` fixes joint 3, the height joint 2."""
        c = self.c
        W = W - self.h * EZ
        radius2 = (W * W).sum(-1)
        a = c.t[2] + self.lam * EZ
        if self.prismatic_3:
            a = a + c.R[2] @ self.w3
            e = c.R[2] @ EZ
            ae = a.dot(e)
            with np.errstate(invalid="ignore"):
                root = np.sqrt(ae * ae - a.dot(a) + radius2)
            q3 = np.stack((-ae + root, -ae - root), -1)  # (N, 2)
            u = c.t[2] + (self.w3 + q3[..., None] * EZ) @ c.R[2].T
        else:
            k = c.R[2].T @ a
            coeff_a, coeff_b, c0 = _trig_coefficients(k, self.w3)
            rhs = 0.5 * (radius2 - a.dot(a) - self.w3.dot(self.w3)) - c0
            q3 = _roots(coeff_a, coeff_b, rhs)
            u = c.t[2] + _rotate_z(self.w3, q3) @ c.R[2].T  # (N, 2, 3)
        k1 = c.R[1].T @ EZ
        coeff_a, coeff_b, c0 = _trig_coefficients(k1, u)
        q2 = _roots(coeff_a, coeff_b, (W[:, 2] - self.t1[2])[:, None] - c0)  # (N, 2, 2)
        v = _rotate_z(u[:, :, None, :], q2) @ c.R[1].T + self.t1
        q1 = _heading(W[:, None, None, :]) - _heading(v)
        q3 = np.broadcast_to(q3[:, :, None], q2.shape)
        return q1, q2, q3

    def _arm_parallel(self, W: np.ndarray) -> tuple:
        """Joints 1-3 when axes 2 and 3 are parallel: joint 1 puts the wrist centre in the arm's
        plane, then a planar pair."""
        c = self.c
        coeff_a, coeff_b, c0 = _trig_coefficients(W, self.n1)
        q1 = _roots(coeff_a, coeff_b, self.delta - c0)  # (N, 2): Rz(q1) n1 . W = delta
        W1 = _rotate_z(W[:, None, :], -q1)
        W2 = (W1 - c.t[1]) @ c.R[1]
        q3, q2 = _planar(c.t[2], c.R[2], self.w3, W2)  # (N, 2, 2)
        return np.broadcast_to(q1[:, :, None], q2.shape), q2, q3


class ThreeParallelSolver:
    """UR-type: joint 1 from the offset of axes 5-6 along axes 2-4, joint 5 from the angle of
    axis 6 to them, joint 6 from the direction of that axis in the tool, then a planar 3R."""

    def __init__(self, family: Family) -> None:
        g = family.geometry
        c = self.c = _Constants(g)
        centre = meeting_point(g.points[4], g.axes[4], g.points[5], g.axes[5])
        self.w6 = c.local(centre, 6)
        self.n1 = c.R[1][:, 2]
        self.delta = float(self.n1.dot(centre))
        n4 = (c.R[2] @ c.R[3]).T @ EZ
        self.k = c.R[4].T @ n4
        self.m = c.R[5] @ EZ

    def solve(self, G: np.ndarray) -> np.ndarray:
        """``(N, 8, 6)`` branches for the joint-6 poses ``G`` ``(N, 4, 4)``."""
        c = self.c
        R_G, p_G = G[:, :3, :3], G[:, :3, 3]
        coeff_a, coeff_b, c0 = _trig_coefficients(R_G @ self.w6 + p_G, self.n1)
        q1 = _roots(coeff_a, coeff_b, self.delta - c0)  # (N, 2)
        n_G = _rotate_z(self.n1, q1)  # (N, 2, 3)
        z6 = R_G[:, None, :, 2]
        coeff_a, coeff_b, c0 = _trig_coefficients(self.k, self.m)
        q5 = _roots(coeff_a, coeff_b, (n_G * z6).sum(-1) - c0)  # (N, 2, 2)
        n6 = (n_G[..., None, :] @ R_G[:, None, :, :])[..., 0, :]  # R_G^T n_G, (N, 2, 3)
        h = _rotate_z(self.k, -q5) @ c.R[5]  # C5^T Rz(q5)^T k, (N, 2, 2, 3)
        q6 = _heading(h) - _heading(n6[:, :, None, :])
        head = c.R[4] @ _rz(q5)
        R_X = head @ c.R[5] @ _rz(q6)
        t_X = c.t[4] + head @ c.t[5]
        R_GX = R_G[:, None, None] @ _transposed(R_X)
        t_G = p_G[:, None, None, :] - (R_GX @ t_X[..., None])[..., 0]
        R_1 = _rz(-q1)[:, :, None]  # Rz(q1)^T
        R_L = c.R[1].T @ R_1 @ R_GX
        t_L = ((R_1 @ t_G[..., None])[..., 0] - c.t[1]) @ c.R[1]
        q3, q2 = _planar(c.t[2], c.R[2], c.t[3], t_L)  # (N, 2, 2, 2)
        M = _transposed(_rz(q2) @ c.R[2] @ _rz(q3) @ c.R[3]) @ R_L[..., None, :, :]
        q4 = np.arctan2(M[..., 1, 0], M[..., 0, 0])
        shape = q3.shape
        q = np.stack(
            [np.broadcast_to(x, shape) for x in (q1[:, :, None, None], q2, q3, q4)]
            + [np.broadcast_to(x[..., None], shape) for x in (q5, q6)],
            axis=-1,
        )  # (N, shoulder, wrist, elbow, 6)
        return np.swapaxes(q, 2, 3).reshape(len(G), 8, 6)


def solver(family: Family) -> SphericalWristSolver | ThreeParallelSolver:
    """The solver of ``family`` (a chain in one of the families)."""
    if family.name == SPHERICAL_WRIST:
        return SphericalWristSolver(family)
    return ThreeParallelSolver(family)


class ClosedForm:
    """The closed-form solver of one numeric robot: family, branches, limits and verification.

    ``solve(T)`` takes world poses of the tool ``(N, 4, 4)`` and returns ``(N, 8, 6)``: every
    branch brought into the joint limits (a revolute angle first into ``[-pi, pi)``, then
    shifted by the multiple of 2 pi that lands it in its limits, if any) and checked by forward
    kinematics (tool pose within :data:`VERIFY_TOL` in m and rad); NaN rows elsewhere.
    """

    def __init__(self, numeric) -> None:
        self.dof = numeric.dof
        self.family = family = chain_family(numeric.chain)
        if family.name is None:
            return
        B = family.geometry.B
        self.B = B
        self.solver = solver(family)
        self.base_inverse, self.tool_inverse = np.linalg.inv(B[0]), np.linalg.inv(B[6])
        self.lower, self.upper = numeric.joint_limits[:, 0], numeric.joint_limits[:, 1]
        self.revolute = ~np.array(family.geometry.prismatic)

    def check_supported(self) -> None:
        """:class:`~moro.errors.UnsupportedRobotError` saying why the robot has no closed form."""
        if self.family.name is None:
            message = f"no closed-form inverse kinematics for this robot: {self.family.reason}"
            expected = "a robot of a closed-form family"
            raise UnsupportedRobotError("robot", self.dof, expected, message)

    def solve(self, targets: np.ndarray) -> np.ndarray:
        """The ``(N, 8, 6)`` branches for the world tool poses ``targets`` ``(N, 4, 4)``."""
        G = self.base_inverse @ targets @ self.tool_inverse
        with np.errstate(all="ignore"):
            q = self._into_limits(self.solver.solve(G))
            reached = self._reaches(q, targets)
        q[~reached] = np.nan
        return q

    def _into_limits(self, q: np.ndarray) -> np.ndarray:
        revolute, lower, upper = self.revolute, self.lower, self.upper
        q[..., revolute] = np.mod(q[..., revolute] + math.pi, 2 * math.pi) - math.pi
        shifted = lower + np.mod(q - lower, 2 * math.pi)
        q = np.where(revolute & ((q < lower) | (q > upper)), shifted, q)
        inside = (q >= lower - LIMIT_SLACK) & (q <= upper + LIMIT_SLACK)
        q = np.clip(q, lower, upper)
        q[~inside.all(-1)] = np.nan
        return q

    def forward(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World rotations ``(..., 3, 3)`` and positions ``(..., 3)`` of the tool at ``q``."""
        B = self.B
        R = np.broadcast_to(B[0, :3, :3], (*q.shape[:-1], 3, 3))
        p = np.broadcast_to(B[0, :3, 3], (*q.shape[:-1], 3))
        for i in range(6):
            if self.revolute[i]:
                R = R @ _rz(q[..., i])
            else:
                p = p + q[..., i, None] * R[..., :, 2]
            p = p + R @ B[i + 1, :3, 3]
            R = R @ B[i + 1, :3, :3]
        return R, p

    def _reaches(self, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Whether the tool at each row of ``q`` ``(N, 8, 6)`` is within VERIFY_TOL of target."""
        R, p = self.forward(q)
        position = np.linalg.norm(p - targets[:, None, :3, 3], axis=-1)
        rotation = np.abs(R - targets[:, None, :3, :3]).max(axis=(-1, -2))
        return (position <= VERIFY_TOL) & (rotation <= VERIFY_TOL)


def distinct(branches: np.ndarray) -> np.ndarray:
    """The solutions among ``branches`` ``(8, dof)``: rows without NaN, in branch order, each
    kept once (a row within 1e-9 of an earlier one is dropped), ``(k, dof)``."""
    rows = []
    for row in branches[~np.isnan(branches).any(axis=1)]:
        if all(np.abs(row - kept).max() > VERIFY_TOL for kept in rows):
            rows.append(row)
    return np.array(rows).reshape(len(rows), branches.shape[1])


_SOLVERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def closed_form(numeric) -> ClosedForm:
    """The :class:`ClosedForm` of a numeric robot, made once and kept while the robot lives."""
    solver_ = _SOLVERS.get(numeric)
    if solver_ is None:
        solver_ = _SOLVERS[numeric] = ClosedForm(numeric)
    return solver_
