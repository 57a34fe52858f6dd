"""Float hygiene (issue 14, item 1): float angles on the pi/12 grid become exact, float noise in
the symbolic kernels vanishes, and the symbolic and numeric models use the same snapped values.

The independent answers: the same robot written with exact angles (identical expressions), the
Pinocchio model (``robot.numeric()``) and plain NumPy arithmetic.
"""

from __future__ import annotations

import numpy as np
import pytest
from sympy import Dummy, Float, Matrix, cos, count_ops, eye, pi, sqrt

from moro import Robot
from moro._model.angles import ANGLE_TOLERANCE, snapped_angle, snapped_transform
from moro._symbolic.trig_polynomial import TrigAlgebra
from moro.abc import q1, q2, q3
from moro.robots import load
from moro.transformations import htmtra, rotx, rotz


def test_floats_near_multiples_of_pi_over_12_become_exact():
    assert snapped_angle(Float(np.pi / 2)) == pi / 2
    assert snapped_angle(Float(-np.pi / 4 + 0.9 * ANGLE_TOLERANCE)) == -pi / 4
    assert snapped_angle(Float(5 * np.pi / 12)) == 5 * pi / 12
    assert snapped_angle(Float(np.pi)) == pi
    assert snapped_angle(Float(1.57079632679)) == pi / 2  # as URDF files print it
    assert snapped_angle(Float(4.9e-12)) == 0


def test_other_angles_and_exact_or_symbolic_ones_are_left_alone():
    off_grid = Float(np.pi / 2 + 2 * ANGLE_TOLERANCE)
    assert snapped_angle(off_grid) is off_grid
    assert snapped_angle(Float(0.3)) == Float(0.3)
    exact = pi / 7
    assert snapped_angle(exact) is exact
    assert snapped_angle(q1 + 1.5707963267948966) == q1 + 1.5707963267948966


def test_dh_rows_snap_angles_and_keep_lengths():
    robot = Robot(
        (0.3, np.pi / 2, 0.1, q1 + np.pi / 4),
        (0.2, 0.3, 0, q2),
        (0, -np.pi / 2, q3 + 0.05, np.pi / 6, "p"),
    )
    assert robot.dh_parameters[0] == (Float(0.3), pi / 2, Float(0.1), q1 + pi / 4)
    assert robot.dh_parameters[1][1] == Float(0.3)
    assert robot.dh_parameters[2] == (0, -pi / 2, q3 + Float(0.05), pi / 6)


def _arm(half, quarter):
    return Robot(
        (0.1, half, 0.4, q1),
        (0.5, 0, 0, q2 + quarter),
        (0.05, -half, 0.2, q3),
        convention="modified",
        tool=htmtra(z=0.1),
    )


def _with_dynamics(robot):
    robot.masses = [2.0, 1.5, 0.5]
    robot.cm_positions = [(0.0, 0.1, -0.05), (0.25, 0.0, 0.01), (0.0, 0.02, 0.1)]
    robot.inertia_tensors = [
        Matrix([[0.03, 0.001, 0.0], [0.001, 0.04, 0.002], [0.0, 0.002, 0.05]]) for _ in range(3)
    ]
    robot.gravity = (0, 0, -9.81)
    return robot


def test_a_robot_written_with_np_pi_has_the_model_of_the_exact_one():
    exact, floats = _arm(pi / 2, pi / 4), _arm(np.pi / 2, np.pi / 4)
    assert floats.T == exact.T and floats.J == exact.J
    assert count_ops(floats.T) == count_ops(exact.T)
    assert _with_dynamics(floats).inertia_matrix() == _with_dynamics(exact).inertia_matrix()


def test_symbolic_and_numeric_models_agree_on_float_angles():
    robot = _with_dynamics(
        Robot(
            (0.1, np.pi / 2, 0.4, q1 + 1e-10),
            (0.5, 0.2, 0, q2 - np.pi / 3),
            (0.05, -np.pi / 2, 0.2, q3),
            base=np.array([[0, -1, 0, 0.1], [1, 0, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1.0]]),
        )
    )
    numeric = robot.numeric()
    rng = np.random.default_rng(4)
    for q in rng.uniform(-np.pi, np.pi, (3, 3)):
        values = dict(zip(robot.qs, q))
        T = np.array(robot.T.xreplace(values).evalf(), dtype=float)
        np.testing.assert_allclose(T, numeric.fk(q), atol=1e-12)
        M = np.array(robot.inertia_matrix().xreplace(values).evalf(), dtype=float)
        np.testing.assert_allclose(M, numeric.mass_matrix(q), atol=1e-12)


def test_base_and_tool_rotations_on_the_grid_become_exact():
    turned = eye(4)
    turned[:3, :3] = rotz(np.pi / 2) * rotx(-np.pi / 12)
    turned[0, 3] = 0.25
    robot = Robot((1, 0, 0, q1), base=turned, tool=np.eye(4))
    expected = Matrix(turned)
    expected[:3, :3] = rotz(pi / 2) * rotx(-pi / 12)
    assert (robot.base - expected).applyfunc(lambda x: x.expand()) == Matrix.zeros(4, 4)
    assert robot.base[0, 3] == Float(0.25)
    assert not robot.base[:3, :3].atoms(Float)
    assert robot.base[:3, :3].atoms(sqrt(6).func)  # cos(pi/12) = (sqrt(2) + sqrt(6))/4


def test_rotations_off_the_grid_keep_their_floats():
    H = eye(4)
    H[:3, :3] = rotz(0.3)
    assert snapped_transform(H) is H
    assert Robot((1, 0, 0, q1), tool=H).tool == H


def test_urdf_import_snaps_within_the_tolerance():
    ur5 = load("ur5")
    assert ur5.dh_parameters[1][3] == ur5.qs[1]  # q_2(t), not q_2(t) - 4.9e-12
    assert not any(entry.atoms(Float) for row in ur5.dh_parameters for entry in row[1::2])


def test_float_residues_of_cancelling_terms_vanish():
    x = Dummy("x")
    convert = TrigAlgebra([x]).convert
    noisy = (
        convert(Float(0.1) * cos(x)) + convert(Float(0.2) * cos(x)) - convert(Float(0.3) * cos(x))
    )
    assert 0.1 + 0.2 - 0.3 != 0 and not noisy.terms
    product = (convert(Float(0.1) + cos(x)) * convert(Float(0.1) - cos(x))) + convert(cos(x) ** 2)
    assert product.terms == {(0, 0): pytest.approx(0.01, rel=1e-15)}


def test_kinematics_drop_float_terms_below_the_relative_tolerance():
    """A 1e-20 m length beside 1 m lengths is rounding noise in T and J (1e-14 of the entry's
    largest coefficient); an entry made only of small terms keeps them (the rule is relative),
    exact coefficients always stay, and the numeric model agrees to 1e-12."""
    robot = Robot((1e-20, 0, 0, q1), (1.0, 0, 0.5, q2), (0.3, 0, 1e-17, q3))
    c12, c123 = cos(q1 + q2), cos(q1 + q2 + q3)
    assert robot.T[0, 3] == Float(1.0) * c12 + Float(0.3) * c123
    assert robot.T[2, 3] == Float(0.5)
    assert not robot.J.has(Float(1e-20)) and not robot.T.has(Float(1e-17))
    small = Robot((1e-20, 0, 0, q1), (2e-20, 0, 0, q2))
    assert small.T[0, 3] == Float(1e-20) * cos(q1) + Float(2e-20) * cos(q1 + q2)
    exact = Robot((pi / 10**20, 0, 0, q1), (1, 0, 0, q2))
    assert exact.T[0, 3] == pi / 10**20 * cos(q1) + cos(q1 + q2)
    q = np.array([0.3, -0.4, 0.9])
    symbolic = np.array(robot.T.subs(dict(zip(robot.qs, q))).evalf(), dtype=float)
    np.testing.assert_allclose(symbolic, robot.numeric().fk(q), atol=1e-12)
