"""``form="cse"`` of ``inertia_matrix``, ``coriolis_matrix`` and ``gravity_vector`` (issue 14).

Each form is evaluated at random states and compared with Pinocchio (``robot.numeric()``: CRBA,
``computeCoriolisMatrix``, ``computeGeneralizedGravity``) to 1e-9, and on an exact robot with the
expanded form (the same matrix, so their difference simplifies to zero).
"""

from __future__ import annotations

import numpy as np
import pytest
from _dense_arms import mixed_arm
from sympy import count_ops, lambdify, pi, simplify, zeros

from moro import Robot
from moro.abc import g, l1, l2, lc1, lc2, q1, q2, q3, t
from moro.errors import InvalidValueError
from moro.robots import planar_2r

METHODS = ("inertia_matrix", "coriolis_matrix", "gravity_vector")


def evaluate(form, robot: Robot, q, qd) -> np.ndarray:
    """A ``(replacements, matrix)`` form (or a plain matrix) at ``q``, ``qd``, as floats."""
    replacements, matrix = form if isinstance(form, tuple) else ((), form)
    rates = [variable.diff(t) for variable in robot.qs]
    function = lambdify(
        [list(robot.qs), rates], matrix, modules="numpy", cse=lambda e: (list(replacements), e)
    )
    return np.array(function(q, qd), dtype=float)


def reference(robot: Robot, method: str, q, qd) -> np.ndarray:
    numeric = robot.numeric()
    if method == "inertia_matrix":
        return numeric.mass_matrix(q)
    if method == "coriolis_matrix":
        return numeric.coriolis_matrix(q, qd)
    return numeric.gravity(q).reshape(-1, 1)


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("method", METHODS)
def test_cse_and_expanded_forms_match_pinocchio(convention, method):
    robot = mixed_arm(convention)
    compact, expanded = getattr(robot, method)(form="cse"), getattr(robot, method)()
    rng = np.random.default_rng(5)
    for q, qd in rng.uniform(-2, 2, (2, 2, 4)):
        expected = reference(robot, method, q, qd)
        np.testing.assert_allclose(evaluate(compact, robot, q, qd), expected, atol=1e-9)
        np.testing.assert_allclose(evaluate(expanded, robot, q, qd), expected, atol=1e-9)


def test_cse_inertia_matrix_includes_the_armature():
    robot = mixed_arm("standard")
    robot.armature = [0.1, 0.2, 0.3, 0.4]
    q, qd = np.random.default_rng(6).uniform(-2, 2, (2, 4))
    np.testing.assert_allclose(
        evaluate(robot.inertia_matrix(form="cse"), robot, q, qd),
        robot.numeric().mass_matrix(q),
        atol=1e-9,
    )
    assert (
        robot.numeric().mass_matrix(q)[3, 3]
        > reference(mixed_arm("standard"), "inertia_matrix", q, qd)[3, 3]
    )


@pytest.mark.parametrize("method", METHODS)
def test_cse_form_of_an_exact_robot_is_the_expanded_matrix(method):
    robot = Robot((l1, 0, 0, q1), (l2, pi / 2, 0, q2), (0, 0, q3, 0, "p"))
    robot.masses = None  # symbolic m_i, diagonal symbolic inertias
    robot.inertia_tensors = None
    robot.cm_positions = [(-lc1, 0, 0), (-lc2, 0, 0), (0, 0, 0)]
    robot.gravity = (0, -g, 0)
    replacements, matrix = getattr(robot, method)(form="cse")
    assert all(symbol not in robot.qs for symbol, _ in replacements)
    substituted = getattr(robot, method)(form="cse").substituted()
    assert (substituted - getattr(robot, method)()).applyfunc(simplify) == zeros(*matrix.shape)


def test_cse_lines_stay_short_for_seven_joints():
    from moro.robots import panda

    robot = panda()
    robot.masses = None
    robot.inertia_tensors = None
    robot.cm_positions = [(0, 0, 0)] * 7
    robot.gravity = (0, 0, -9.81)
    replacements, M = robot.inertia_matrix(form="cse")
    assert M.shape == (7, 7) and M == M.T
    assert max(count_ops(e) for _, e in replacements) < 60


def test_a_bad_form_is_refused_naming_it():
    robot = planar_2r()
    for method in METHODS:
        with pytest.raises(InvalidValueError, match="form") as error:
            getattr(robot, method)(form="factored")
        assert isinstance(error.value, ValueError)


@pytest.mark.slow
def test_imported_panda_forms_match_pinocchio():
    robot = Robot.from_urdf("panda", tip_link="panda_link8", convention="modified")
    rng = np.random.default_rng(2)
    q, qd = rng.uniform(-1.5, 1.5, (2, 7))
    for method in METHODS:
        expected = reference(robot, method, q, qd)
        np.testing.assert_allclose(
            evaluate(getattr(robot, method)(form="cse"), robot, q, qd), expected, atol=1e-9
        )
