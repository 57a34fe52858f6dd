"""Vectorised forward kinematics and Jacobians of a chain over a batch of configurations.

For batches NumPy beats a Python loop over Pinocchio calls: every joint costs a few array
operations on ``(N, 3)`` and ``(N, 3, 3)`` arrays. Joint axes are first turned into the z-axis
of their joint frame (the constant rotation is folded into the placements), so a revolute
motion only mixes the x and y columns of the orientation.

Poses are in the world frame; the Jacobian has rows ``[v; w]`` in world axes (Pinocchio's
``LOCAL_WORLD_ALIGNED``) for the origin of the chosen frame.
"""

from __future__ import annotations

import numpy as np

from moro.chain import REVOLUTE, Chain


def rotation_taking_z_to(axis: np.ndarray) -> np.ndarray:
    """A 3x3 rotation ``A`` with ``A @ e_z = axis`` (``axis`` a unit vector)."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, axis)
    c = float(z @ axis)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of two ``(N, 3)`` arrays."""
    out = np.empty_like(b)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class BatchKinematics:
    """Batch FK and Jacobians of ``chain``; configurations are ``(N, dof)`` arrays."""

    def __init__(self, chain: Chain):
        self.revolute = [joint.kind == REVOLUTE for joint in chain.joints]
        self.placements = []  # (R, p) of each joint, axis turned into z
        previous_alignment = np.eye(3)
        alignments = []
        for joint in chain.joints:
            A = rotation_taking_z_to(joint.axis)
            R = previous_alignment.T @ joint.placement[:3, :3] @ A
            p = previous_alignment.T @ joint.placement[:3, 3]
            self.placements.append((R, p))
            alignments.append(A)
            previous_alignment = A
        self.frames = {}  # name -> (parent joint, R, p) in the aligned joint frame
        for frame in chain.frames:
            A = alignments[frame.parent - 1] if frame.parent > 0 else np.eye(3)
            self.frames[frame.name] = (frame.parent, A.T @ frame.placement[:3, :3], A.T @ frame.placement[:3, 3])

    def joint_poses(self, q: np.ndarray):
        """World ``(R, p)`` of every joint frame before and after its motion, for ``(N, dof)`` q."""
        n = q.shape[0]
        R = np.broadcast_to(np.eye(3), (n, 3, 3))
        p = np.zeros((n, 3))
        axes, bodies = [], []
        for i, (R_place, p_place) in enumerate(self.placements):
            R_joint = (R.reshape(-1, 3) @ R_place).reshape(n, 3, 3)
            p_joint = p + R @ p_place
            axes.append((R_joint, p_joint))
            if self.revolute[i]:
                c, s = np.cos(q[:, i])[:, None], np.sin(q[:, i])[:, None]
                R = np.empty_like(R_joint)
                R[:, :, 0] = R_joint[:, :, 0] * c + R_joint[:, :, 1] * s
                R[:, :, 1] = R_joint[:, :, 1] * c - R_joint[:, :, 0] * s
                R[:, :, 2] = R_joint[:, :, 2]
                p = p_joint
            else:
                R = R_joint
                p = p_joint + R_joint[:, :, 2] * q[:, i : i + 1]
            bodies.append((R, p))
        return axes, bodies

    def _frame_pose(self, name: str, bodies, n: int):
        parent, R_frame, p_frame = self.frames[name]
        if parent == 0:
            return np.broadcast_to(R_frame, (n, 3, 3)), np.broadcast_to(p_frame, (n, 3))
        R, p = bodies[parent - 1]
        return (R.reshape(-1, 3) @ R_frame).reshape(n, 3, 3), p + R @ p_frame

    def poses(self, q: np.ndarray, names) -> np.ndarray:
        """``(N, len(names), 4, 4)`` world poses of the named frames."""
        n = q.shape[0]
        _, bodies = self.joint_poses(q)
        out = np.zeros((n, len(names), 4, 4))
        out[:, :, 3, 3] = 1.0
        for k, name in enumerate(names):
            R, p = self._frame_pose(name, bodies, n)
            out[:, k, :3, :3] = R
            out[:, k, :3, 3] = p
        return out

    def jacobian(self, q: np.ndarray, name: str) -> np.ndarray:
        """``(N, 6, dof)`` Jacobians of the origin of frame ``name``, rows ``[v; w]``, world axes."""
        n, dof = q.shape
        axes, bodies = self.joint_poses(q)
        parent = self.frames[name][0]
        _, point = self._frame_pose(name, bodies, n)
        J = np.zeros((n, 6, dof))
        for i in range(parent):
            R_joint, p_joint = axes[i]
            z = R_joint[:, :, 2]
            if self.revolute[i]:
                J[:, :3, i] = _cross(z, point - p_joint)
                J[:, 3:, i] = z
            else:
                J[:, :3, i] = z
        return J
