"""A small arm with float geometry and dense float inertias, shared by the symbolic-dynamics
tests (both DH conventions): four joints, one prismatic, an off-grid twist, a turned base."""

from __future__ import annotations

import numpy as np
from sympy import Matrix

from moro import Robot
from moro.abc import q1, q2, q3, q4


def mixed_arm(convention: str) -> Robot:
    """Four joints (one prismatic), dense inertias, off-grid twist, a turned base."""
    robot = Robot(
        (0.1, np.pi / 2, 0.3, q1),
        (0.4, 0.2, 0.05, q2 + 0.3),
        (0.05, -np.pi / 2, q3 + 0.1, 0.4, "p"),
        (0.0, np.pi / 2, 0.2, q4),
        convention=convention,
        base=np.array([[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1.0]]),
    )
    rng = np.random.default_rng(11)
    robot.masses = [2.0, 1.5, 1.0, 0.5]
    robot.cm_positions = [tuple(rng.uniform(-0.1, 0.1, 3)) for _ in range(4)]
    tensors = []
    for _ in range(4):
        A = rng.uniform(-0.1, 0.1, (3, 3))
        tensors.append(Matrix((A @ A.T + 0.05 * np.eye(3)).tolist()))
    robot.inertia_tensors = tensors
    robot.gravity = (0.5, 0, -9.81)
    return robot
