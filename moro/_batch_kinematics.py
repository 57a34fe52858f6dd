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
    """Cross products of two ``(3, N)`` arrays of column vectors."""
    return np.stack((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]))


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

    @staticmethod
    def _place(columns: np.ndarray, p: np.ndarray, R_place: np.ndarray, p_place: np.ndarray):
        """World pose of a frame placed at ``(R_place, p_place)`` in the frame ``(columns, p)``.

        Batches are component-major: ``columns[k, i]`` is the ``(N,)`` array of entry ``(i, k)``
        of the rotations and ``p[i]`` that of the positions, so a placement is two matrix
        products over the whole batch and a joint motion only touches contiguous rows.
        """
        flat = columns.reshape(3, -1)
        placed = (R_place.T @ flat).reshape(columns.shape)
        return placed, p + (p_place @ flat).reshape(p.shape)

    def joint_poses(self, q: np.ndarray):
        """World poses of every joint frame before and after its motion, for ``(N, dof)`` q.

        Returns two lists of ``(columns, p)`` pairs, shapes ``(3, 3, N)`` and ``(3, N)``.
        """
        n = q.shape[0]
        q_rows = np.ascontiguousarray(q.T)
        cosines, sines = np.cos(q_rows), np.sin(q_rows)
        columns = np.repeat(np.eye(3)[:, :, None], n, axis=2)
        p = np.zeros((3, n))
        axes, bodies = [], []
        for i, (R_place, p_place) in enumerate(self.placements):
            columns, p = self._place(columns, p, R_place, p_place)
            axes.append((columns, p))
            if self.revolute[i]:
                c, s = cosines[i], sines[i]
                x, y, z = columns
                columns = np.stack((x * c + y * s, y * c - x * s, z))
            else:
                p = p + columns[2] * q_rows[i]
            bodies.append((columns, p))
        return axes, bodies

    def _frame_pose(self, name: str, bodies, n: int):
        parent, R_frame, p_frame = self.frames[name]
        if parent == 0:
            return np.repeat(R_frame.T[:, :, None], n, axis=2), np.repeat(p_frame[:, None], n, axis=1)
        return self._place(*bodies[parent - 1], R_frame, p_frame)

    def poses(self, q: np.ndarray, names) -> np.ndarray:
        """``(N, len(names), 4, 4)`` world poses of the named frames."""
        n = q.shape[0]
        _, bodies = self.joint_poses(q)
        out = np.zeros((n, len(names), 4, 4))
        out[:, :, 3, 3] = 1.0
        for k, name in enumerate(names):
            columns, p = self._frame_pose(name, bodies, n)
            out[:, k, :3, :3] = columns.transpose(2, 1, 0)
            out[:, k, :3, 3] = p.T
        return out

    def jacobian(self, q: np.ndarray, name: str) -> np.ndarray:
        """``(N, 6, dof)`` Jacobians of the origin of frame ``name``, rows ``[v; w]``, world axes."""
        n, dof = q.shape
        axes, bodies = self.joint_poses(q)
        parent = self.frames[name][0]
        _, point = self._frame_pose(name, bodies, n)
        J = np.zeros((6, dof, n))
        for i in range(parent):
            columns, p_joint = axes[i]
            z = columns[2]
            if self.revolute[i]:
                J[:3, i] = _cross(z, point - p_joint)
                J[3:, i] = z
            else:
                J[:3, i] = z
        return J.transpose(2, 0, 1).copy()
