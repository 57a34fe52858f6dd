"""URDF -> Robot -> URDF -> Robot for one example-robot-data arm, and what changed on the way.

Shared by ``tests/test_urdf_keeps.py`` and ``tests/benchmarks/bench_urdf_round_trip.py``. The
first robot is imported from the package's file; the second from the file ``to_urdf`` wrote
into a temporary folder, with the package's ``share`` folder as ``package_dirs`` (the meshes
are ``package://example-robot-data/...`` and are written back as such). Nothing loads a mesh:
meshes are compared by kind, link, file found, scale and placement.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from dataclasses import dataclass

import numpy as np

from moro import Robot, robots
from moro._io.dh_from_axes import DEFAULT_TOLERANCE
from moro.errors import DroppedMassWarning
from moro.urdf import robot_from_urdf


@dataclass(frozen=True)
class RoundTrip:
    """Largest differences between the two robots at random states (NaN: no dynamics)."""

    name: str
    dof: int
    fk: float
    jacobian: float
    mass_matrix: float
    rnea: float
    limits_equal: bool  # position, velocity, effort limits and continuous joints
    friction_equal: bool  # viscous and Coulomb friction
    meshes: tuple[int, int]  # how many meshes before and after
    meshes_found: int  # of the first robot's meshes, how many have a file
    meshes_equal: bool  # kind, link, filename, file, scale
    mesh_placement: float  # largest difference of the meshes' world poses


def _limits(robot: Robot) -> tuple:
    positions = [(float(lo), float(hi)) for lo, hi in robot.joint_limits]
    return positions, robot.continuous_joints, robot.velocity_limits, robot.effort_limits


def _friction(robot: Robot) -> tuple:
    return [float(x) for x in robot.viscous_friction], [float(x) for x in robot.coulomb_friction]


def _dynamics_error(first, second, rng, samples: int) -> tuple[float, float]:
    M = rnea = 0.0
    for _ in range(samples):
        q, qd, qdd = rng.uniform(-1, 1, (3, first.dof))
        M = max(M, np.abs(first.mass_matrix(q) - second.mass_matrix(q)).max())
        rnea = max(rnea, np.abs(first.rnea(q, qd, qdd) - second.rnea(q, qd, qdd)).max())
    return float(M), float(rnea)


def _mesh_pose_error(a, b, first: Robot, second: Robot, q: np.ndarray) -> float:
    """Largest difference of the meshes' world poses at ``q`` (DH frame {link} times origin)."""
    poses = [[robot.fk(q, k) for k in range(a.dof + 1)] for robot in (a, b)]
    return max(
        (
            float(np.abs(poses[0][m.link] @ m.origin - poses[1][n.link] @ n.origin).max())
            for m, n in zip(first.meshes, second.meshes)
        ),
        default=0.0,
    )


def round_trip(
    name: str, samples: int = 5, seed: int = 3, tolerance: float = DEFAULT_TOLERANCE
) -> RoundTrip:
    """The round trip of the example-robot-data arm ``name`` (module docstring), both imports
    with the DH fit's ``tolerance``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DroppedMassWarning)  # fingers: the same on both sides
        first = robot_from_urdf(name, tolerance=tolerance)
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, f"{name}.urdf")
            first.to_urdf(path)
            dirs = [robots.package_directory()]
            second = robot_from_urdf(path, package_dirs=dirs, tolerance=tolerance)
    a, b = first.numeric(), second.numeric()
    rng = np.random.default_rng(seed)
    fk = jacobian = placement = 0.0
    for q in rng.uniform(-np.pi, np.pi, (samples, first.dof)):
        fk = max(fk, np.abs(a.fk(q) - b.fk(q)).max())
        jacobian = max(jacobian, np.abs(a.jacobian(q) - b.jacobian(q)).max())
        placement = max(placement, _mesh_pose_error(a, b, first, second, q))
    has_dynamics = first.numeric().chain.has_inertials
    M, rnea = _dynamics_error(a, b, rng, samples) if has_dynamics else (np.nan, np.nan)
    pairs = list(zip(first.meshes, second.meshes))
    same = all(
        (m.kind, m.link, m.filename, m.path, m.scale)
        == (n.kind, n.link, n.filename, n.path, n.scale)
        for m, n in pairs
    )
    return RoundTrip(
        name,
        first.dof,
        float(fk),
        float(jacobian),
        M,
        rnea,
        _limits(first) == _limits(second),
        _friction(first) == _friction(second),
        (len(first.meshes), len(second.meshes)),
        sum(m.path is not None for m in first.meshes),
        same and len(first.meshes) == len(second.meshes),
        placement,
    )
