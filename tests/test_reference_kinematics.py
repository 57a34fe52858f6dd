"""Forward kinematics and Jacobians of the catalogue robots against published values.

Source of every number: /work/shared/spec/reference-robots.md (the project's table of published
values: Corke and Armstrong-Helouvry for the Puma 560, the Universal Robots DH page for the UR5,
the Franka Emika documentation for the Panda). Values are rounded to 4-5 decimals, so they are
compared with a tolerance of 5e-5. Each value is checked twice: with the symbolic model
(``robot.T``/``robot.J`` with the configuration substituted) and with the Pinocchio-backed
``robot.numeric()``.
"""

from __future__ import annotations

import numpy as np
import pytest
from _reference_values import (
    PANDA_POSES,
    PUBLISHED_TOLERANCE,
    PUMA_FK_QZ_POSITION,
    PUMA_JACOBIAN_QN,
    PUMA_PEDESTAL,
    PUMA_QN,
    PUMA_QZ,
    UR5_POSES,
)
from sympy import Matrix, cos, eye, lambdify, pi, sin

from moro import Robot
from moro.abc import l1, l2, q1, q2, q3, q4, q5, q6
from moro.robots import panda, planar_2r, puma560, stanford, ur5
from moro.transformations import dh, htmtra

AGREEMENT_TOLERANCE = 1e-9  # symbolic against numeric at the same numbers (compat-api.md 1)


def substituted(robot: Robot, matrix, q) -> np.ndarray:
    """``matrix`` (symbolic, in the robot's joints) at the configuration ``q`` (exact or float)."""
    return np.array(matrix.subs(dict(zip(robot.qs, q))).evalf(), dtype=float)


def as_float(q) -> np.ndarray:
    return np.array([float(x) for x in q])


def check_pose(robot: Robot, q, rotation, position) -> None:
    """Symbolic and numeric tool pose at ``q`` equal the published ``rotation`` and ``position``."""
    expected = np.eye(4)
    expected[:3, :3], expected[:3, 3] = rotation, position
    np.testing.assert_allclose(substituted(robot, robot.T, q), expected, atol=PUBLISHED_TOLERANCE)
    np.testing.assert_allclose(robot.numeric().fk(as_float(q)), expected, atol=PUBLISHED_TOLERANCE)


def random_configurations(robot: Robot, count: int, seed: int) -> np.ndarray:
    """``(count, dof)`` configurations drawn uniformly inside the robot's joint limits."""
    limits = np.array([[float(lo), float(hi)] for lo, hi in robot.joint_limits])
    return np.random.default_rng(seed).uniform(limits[:, 0], limits[:, 1], (count, robot.dof))


def lambdified(robot: Robot, matrix):
    function = lambdify([robot.qs], matrix, "numpy", cse=True)
    return lambda q: np.array(function(q), dtype=float)


# ---------------------------------------------------------------------------- Puma 560


def test_puma560_fk_at_qz():
    # reference-robots.md, Puma 560: FK without a pedestal at qz, R = I, p = (0.4521, -0.15005, 0.4318)
    check_pose(puma560(), PUMA_QZ, np.eye(3), PUMA_FK_QZ_POSITION)


def test_puma560_fk_at_qz_on_its_pedestal():
    # reference-robots.md: the 0.67183 m pedestal as a base transform gives z = 1.10363
    robot = Robot(*puma560().dh_parameters, base=htmtra(z=PUMA_PEDESTAL))
    check_pose(robot, PUMA_QZ, np.eye(3), (0.4521, -0.15005, 1.10363))


def test_puma560_jacobian_at_qn():
    # reference-robots.md, Puma 560: geometric Jacobian at qn, base frame, rows vx vy vz wx wy wz
    expected = np.array(PUMA_JACOBIAN_QN, dtype=float)
    robot = puma560()
    np.testing.assert_allclose(
        substituted(robot, robot.J, PUMA_QN), expected, atol=PUBLISHED_TOLERANCE
    )
    np.testing.assert_allclose(
        robot.numeric().jacobian(as_float(PUMA_QN)), expected, atol=PUBLISHED_TOLERANCE
    )


# ---------------------------------------------------------------------------- UR5
@pytest.mark.parametrize(
    ("q", "rotation", "position"), list(UR5_POSES.values()), ids=list(UR5_POSES)
)
def test_ur5_fk(q, rotation, position):
    check_pose(ur5(), q, np.array(rotation, dtype=float), position)


# ---------------------------------------------------------------------------- Panda
@pytest.mark.parametrize(
    ("q", "rotation", "position"), list(PANDA_POSES.values()), ids=list(PANDA_POSES)
)
def test_panda_flange(q, rotation, position):
    robot = panda()
    assert robot.convention == "modified" and robot.dof == 7
    check_pose(robot, q, np.array(rotation, dtype=float), position)


def panda_standard_twin() -> Robot:
    """reference-robots.md: the Panda's equivalent standard-DH table (flange included in d7)."""
    d = (0.333, 0, 0.316, 0, 0.384, 0, 0.107)
    a = (0, 0, 0.0825, -0.0825, 0, 0.088, 0)
    alpha = (-pi / 2, pi / 2, pi / 2, -pi / 2, pi / 2, pi / 2, 0)
    return Robot(*zip(a, alpha, d, panda().qs))


def test_panda_standard_twin_equals_the_modified_table():
    modified, standard = panda(), panda_standard_twin()
    T_modified, J_modified = lambdified(modified, modified.T), lambdified(modified, modified.J)
    T_standard, J_standard = lambdified(standard, standard.T), lambdified(standard, standard.J)
    numeric_modified, numeric_standard = modified.numeric(), standard.numeric()
    for q in random_configurations(modified, 4, seed=7):
        np.testing.assert_allclose(T_modified(q), T_standard(q), atol=1e-12)
        np.testing.assert_allclose(J_modified(q), J_standard(q), atol=1e-12)
        np.testing.assert_allclose(numeric_modified.fk(q), numeric_standard.fk(q), atol=1e-12)
        np.testing.assert_allclose(
            numeric_modified.jacobian(q), J_modified(q), atol=AGREEMENT_TOLERANCE
        )


# ---------------------------------------------------------------------------- Stanford arm
def test_stanford_arm_equals_the_product_of_dh_matrices():
    # reference-robots.md, Stanford arm: joint 3 prismatic with the constant theta = -pi/2
    robot = stanford()
    assert robot.joint_types == ["r", "r", "p", "r", "r", "r"] and str(robot) == "Robot RRPRRR"
    assert robot.qs == [q1, q2, q3, q4, q5, q6]
    product = (
        dh(0, -pi / 2, 0.412, q1)
        * dh(0, pi / 2, 0.154, q2)
        * dh(0.0203, 0, q3, -pi / 2)
        * dh(0, -pi / 2, 0, q4)
        * dh(0, pi / 2, 0, q5)
        * dh(0, 0, 0, q6)
    )
    T_product, T_robot = lambdified(robot, product), lambdified(robot, robot.T)
    numeric = robot.numeric()
    configurations = random_configurations(robot, 4, seed=11)
    assert np.all((configurations[:, 2] >= 0.3048) & (configurations[:, 2] <= 1.27))
    for q in configurations:
        np.testing.assert_allclose(T_robot(q), T_product(q), atol=1e-12)
        np.testing.assert_allclose(numeric.fk(q), T_product(q), atol=AGREEMENT_TOLERANCE)


# ---------------------------------------------------------------------------- planar 2R seed
def test_planar_2r_seed_value():
    # reference-robots.md, planar 2R: l1 = 1.0, l2 = 0.8, q = (pi/4, -pi/6)
    expected = np.array(
        [
            np.cos(np.pi / 4) + 0.8 * np.cos(np.pi / 12),
            np.sin(np.pi / 4) + 0.8 * np.sin(np.pi / 12),
            0,
        ]
    )
    q = (pi / 4, -pi / 6)
    numeric_lengths = planar_2r(1.0, 0.8)
    assert np.allclose(
        substituted(numeric_lengths, numeric_lengths.T, q)[:3, 3],
        expected,
        atol=PUBLISHED_TOLERANCE,
    )
    assert np.allclose(
        numeric_lengths.numeric().fk(as_float(q))[:3, 3], expected, atol=PUBLISHED_TOLERANCE
    )
    symbolic_lengths = planar_2r(l1, l2)
    p = symbolic_lengths.T[:3, 3].subs({l1: 1.0, l2: 0.8, q1: pi / 4, q2: -pi / 6})
    np.testing.assert_allclose(
        np.array(p.evalf(), dtype=float).ravel(), expected, atol=PUBLISHED_TOLERANCE
    )
    parameters = {l1: 1.0, l2: 0.8}
    np.testing.assert_allclose(
        symbolic_lengths.numeric(parameters).fk(as_float(q))[:3, 3],
        expected,
        atol=PUBLISHED_TOLERANCE,
    )
    J = symbolic_lengths.numeric(parameters).jacobian(as_float(q))
    closed_form = Matrix(
        [
            [-l1 * sin(q1) - l2 * sin(q1 + q2), -l2 * sin(q1 + q2)],
            [l1 * cos(q1) + l2 * cos(q1 + q2), l2 * cos(q1 + q2)],
        ]
    )
    values = {l1: 1.0, l2: 0.8, q1: pi / 4, q2: -pi / 6}
    np.testing.assert_allclose(
        J[:2], np.array(closed_form.subs(values).evalf(), dtype=float), atol=1e-12
    )


# ---------------------------------------------------------------------------- symbolic = numeric
@pytest.mark.parametrize("factory", [puma560, stanford, ur5, panda], ids=lambda f: f.__name__)
def test_symbolic_model_agrees_with_the_numeric_robot(factory):
    """compat-api.md 1.1: numeric results agree with the symbolic model to 1e-9."""
    robot = factory()
    T, J = lambdified(robot, robot.T), lambdified(robot, robot.J)
    frame_3 = lambdified(robot, robot.T_i0(3))
    numeric = robot.numeric()
    configurations = random_configurations(robot, 3, seed=3)
    for q in configurations:
        np.testing.assert_allclose(numeric.fk(q), T(q), atol=AGREEMENT_TOLERANCE)
        np.testing.assert_allclose(numeric.jacobian(q), J(q), atol=AGREEMENT_TOLERANCE)
        np.testing.assert_allclose(numeric.fk(q, frame=3), frame_3(q), atol=AGREEMENT_TOLERANCE)
    np.testing.assert_allclose(
        numeric.fk(configurations),
        np.array([T(q) for q in configurations]),
        atol=AGREEMENT_TOLERANCE,
    )
    assert robot.T_i0(0) == eye(4)
