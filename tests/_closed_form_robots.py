"""Random robots of the closed-form families, shared by the closed-form IK tests."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from moro.abc import q1, q2, q3, q4, q5, q6


def random_family_rows(rng, family: str, convention: str, prismatic_3: bool) -> list:
    """Random DH rows of a robot in ``family`` (the conditions written per convention)."""
    a = rng.uniform(-0.6, 0.6, 6)
    d = rng.uniform(-0.4, 0.4, 6)
    alpha = rng.choice([-1, 1], 6) * rng.uniform(0.3, 2.8, 6)
    offsets = rng.uniform(-math.pi, math.pi, 6)
    # row k (0-based) carries the a, alpha of link k (standard) or of link k - 1 (modified)
    link = (lambda k: k) if convention == "standard" else (lambda k: k + 1)
    if family == "intersecting_12":
        a[link(0)] = 0.0
    if family == "parallel_23":
        alpha[link(1)] = 0.0
    if family == "three_parallel":
        alpha[link(1)] = alpha[link(2)] = 0.0
        a[link(4)] = 0.0
    else:  # spherical wrist: axes 4, 5, 6 meet
        a[link(3)] = a[link(4)] = 0.0
        d[4] = 0.0
    rows, joints = [], (q1, q2, q3, q4, q5, q6)
    for k in range(6):
        if k == 2 and prismatic_3:
            rows.append((a[k], alpha[k], joints[k], offsets[k], "p"))
        else:
            rows.append((a[k], alpha[k], d[k], joints[k] + offsets[k]))
    return rows


def random_pose(rng) -> np.ndarray:
    """A random rigid transform: uniform rotation, position in [-1, 1]^3 (m)."""
    T = np.eye(4)
    T[:3, :3] = Rotation.random(random_state=rng).as_matrix()
    T[:3, 3] = rng.uniform(-1, 1, 3)
    return T
