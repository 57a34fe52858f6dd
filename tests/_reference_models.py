"""Independent reference models for the tests: plain NumPy, written from the textbook.

Nothing here uses moro's chain, its Pinocchio adapter or its symbolic kinematics: forward
kinematics is the product of elementary DH matrices, and inverse dynamics is the recursive
Newton-Euler algorithm in world coordinates (Siciliano et al., Robotics, ch. 7.5), so that both
halves of moro can be checked against it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    H = np.eye(4)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    H[i, i], H[i, j], H[j, i], H[j, j] = c, -s, s, c
    return H


def _trans(axis: int, distance: float) -> np.ndarray:
    H = np.eye(4)
    H[axis, 3] = distance
    return H


@dataclass
class ReferenceArm:
    """A serial arm from numeric DH rows ``(a, alpha, d, theta, joint_type)``.

    The joint value is added to ``theta`` (revolute) or ``d`` (prismatic); ``theta``/``d`` then
    hold the offsets. Inertials are in DH link frames {i}: mass, CoM, inertia about the CoM.
    """

    rows: list
    convention: str = "standard"
    base: np.ndarray | None = None
    tool: np.ndarray | None = None
    masses: list | None = None
    coms: list | None = None
    inertias: list | None = None
    gravity: np.ndarray | None = None

    def _row_motions(self, row, value):
        """Elementary matrices of one row at joint value ``value``, and the joint's position."""
        a, alpha, d, theta, kind = row
        if kind == "r":
            theta = theta + value
        else:
            d = d + value
        joint_side = [_rot(2, theta), _trans(2, d)]
        joint_index = 0 if kind == "r" else 1
        if self.convention == "standard":
            return joint_side + [_trans(0, a), _rot(0, alpha)], joint_index
        return [_rot(0, alpha), _trans(0, a)] + joint_side, joint_index + 2

    def kinematics(self, q):
        """World poses of frames {0}..{n} and the tool, and world (axis, point) of each joint."""
        H = np.eye(4) if self.base is None else np.asarray(self.base, float)
        frames, axes = [H], []
        for row, value in zip(self.rows, q):
            motions, joint_index = self._row_motions(row, value)
            for k, motion in enumerate(motions):
                if k == joint_index:
                    axes.append((H[:3, 2].copy(), H[:3, 3].copy()))
                H = H @ motion
            frames.append(H)
        tool = frames[-1] @ (np.eye(4) if self.tool is None else np.asarray(self.tool, float))
        return frames + [tool], axes

    def rnea(self, q, qd, qdd, gravity=True) -> np.ndarray:
        """Joint torques by recursive Newton-Euler, every vector in world coordinates."""
        frames, axes = self.kinematics(q)
        n = len(self.rows)
        g = (
            np.zeros(3)
            if (not gravity or self.gravity is None)
            else np.asarray(self.gravity, float)
        )
        kinds = [row[4] for row in self.rows]
        omega, alpha = np.zeros(3), np.zeros(3)
        a_point, point = -g, frames[0][:3, 3]  # acceleration of a point of the base (gravity trick)
        coms, inertias, a_coms, omegas, alphas = [], [], [], [], []
        for i in range(n):
            z, o = axes[i]
            a_o = a_point + np.cross(alpha, o - point) + np.cross(omega, np.cross(omega, o - point))
            if kinds[i] == "r":
                alpha = alpha + qdd[i] * z + np.cross(omega, qd[i] * z)
                omega = omega + qd[i] * z
            else:
                a_o = a_o + qdd[i] * z + 2 * np.cross(omega, qd[i] * z)
            R, p = frames[i + 1][:3, :3], frames[i + 1][:3, 3]
            c = p + R @ np.asarray(self.coms[i], float)
            a_c = a_o + np.cross(alpha, c - o) + np.cross(omega, np.cross(omega, c - o))
            coms.append(c)
            inertias.append(R @ np.asarray(self.inertias[i], float) @ R.T)
            a_coms.append(a_c)
            omegas.append(omega.copy())
            alphas.append(alpha.copy())
            a_point, point = a_o, o
        tau = np.zeros(n)
        force, moment, next_point = np.zeros(3), np.zeros(3), np.zeros(3)
        for i in reversed(range(n)):
            z, o = axes[i]
            c, I, w = coms[i], inertias[i], omegas[i]
            new_force = self.masses[i] * a_coms[i] + force
            moment = (
                moment
                + np.cross(next_point - c, force)
                - np.cross(o - c, new_force)
                + I @ alphas[i]
                + np.cross(w, I @ w)
            )
            force, next_point = new_force, o
            tau[i] = z @ (moment if kinds[i] == "r" else force)
        return tau

    def mass_matrix(self, q) -> np.ndarray:
        n = len(self.rows)
        return np.column_stack([self.rnea(q, np.zeros(n), e, gravity=False) for e in np.eye(n)])
