"""Dynamic regressor and base parameters, in both models.

Independent answers: Pinocchio's RNEA and ``computeJointTorqueRegressor`` (the numeric model),
the symbolic RNEA and the Lagrangian dynamic model (the symbolic one), Pinocchio's own change of
frame of an inertia, and the base-parameter counts that the grouping rules of Gautier and Khalil
give for the Puma 560's structure.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sympy import Matrix, Symbol, simplify, sympify

from moro import Robot, robots
from moro.abc import q1, q2, q3, q4, t
from moro.errors import InvalidTypeError, InvalidValueError, UnphysicalInertiaWarning

TOLERANCE = 1e-9


def random_robot(rng, kinds, convention="standard", base=False, tool=False):
    """A robot of random DH rows, dynamic parameters, armature and friction (numbers only)."""
    rows = []
    for q, kind in zip((q1, q2, q3, q4), kinds):
        a, alpha, d, theta = rng.uniform(-1, 1, 4)
        rows.append((a, alpha, q, theta, "p") if kind == "p" else (a, alpha, d, q, "r"))
    transform = np.eye(4)
    transform[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    robot = Robot(
        *rows,
        convention=convention,
        base=transform if base else None,
        tool=transform if tool else None,
    )
    n = len(kinds)
    robot.masses = list(rng.uniform(0.5, 3, n))
    robot.cm_positions = [tuple(rng.uniform(-0.3, 0.3, 3)) for _ in range(n)]
    tensors = []
    for _ in range(n):
        A = rng.uniform(-0.2, 0.2, (3, 3))
        tensors.append(A @ A.T + 0.05 * np.eye(3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnphysicalInertiaWarning)
        robot.inertia_tensors = tensors
    robot.gravity = tuple(rng.uniform(-10, 10, 3))
    robot.armature = list(rng.uniform(0, 0.5, n))
    robot.viscous_friction = list(rng.uniform(0, 2, n))
    robot.coulomb_friction = list(rng.uniform(0, 1, n))
    return robot


def random_states(rng, n, count=4):
    q, qd, qdd = (rng.uniform(-2, 2, (count, n)) for _ in range(3))
    qd[0, 0] = 0.0  # sign(0) = 0 on the Coulomb column
    return q, qd, qdd


def parameter_vector(robot):
    return np.array(robot.dynamic_parameters_vector(), dtype=float).ravel()


CASES = [
    ("rrr", "standard", False, False),
    ("rpr", "modified", True, True),
    ("prrp", "standard", True, False),
]


@pytest.mark.parametrize(("kinds", "convention", "base", "tool"), CASES)
def test_regressor_times_parameters_is_the_inverse_dynamics_in_both_models(
    kinds, convention, base, tool
):
    rng = np.random.default_rng(len(kinds) + 7 * base)
    robot = random_robot(rng, kinds, convention, base, tool)
    q, qd, qdd = random_states(rng, robot.dof)
    pi = parameter_vector(robot)
    numeric = robot.numeric()
    Y_numeric = numeric.regressor(q, qd, qdd)
    Y_symbolic = robot.dynamic_regressor_function()(q, qd, qdd)
    assert Y_numeric.shape == Y_symbolic.shape == (4, robot.dof, 13 * robot.dof)
    # the symbolic regressor is Pinocchio's, mapped from its joint frames to the DH frames
    np.testing.assert_allclose(Y_symbolic, Y_numeric, atol=TOLERANCE)
    tau = numeric.rnea(q, qd, qdd)  # Pinocchio RNEA with armature, plus friction
    np.testing.assert_allclose(Y_numeric @ pi, tau, atol=TOLERANCE)
    np.testing.assert_allclose(robot.inverse_dynamics_function()(q, qd, qdd), tau, atol=TOLERANCE)
    single = numeric.regressor(q[1], qd[1], qdd[1])
    np.testing.assert_allclose(single, Y_numeric[1], atol=1e-12)


def test_symbolic_regressor_is_exactly_the_lagrangian_dynamic_model():
    # planar RP arm with symbolic lengths, masses, inertias and friction: Y pi - (M qdd + C qd +
    # G + F) simplifies to zero
    l1 = Symbol("l_1", positive=True)
    robot = Robot((l1, 0, 0, q1), (0, -sympify(1) * 0, q2, 0, "p"))
    robot.masses, robot.inertia_tensors = None, None
    robot.cm_positions = [(Symbol("c_1", real=True), 0, 0), (0, 0, Symbol("c_2", real=True))]
    robot.gravity = (0, -Symbol("g", positive=True), 0)
    robot.armature, robot.viscous_friction, robot.coulomb_friction = None, None, None
    Y = robot.dynamic_regressor().substituted()
    pi = robot.dynamic_parameters_vector()
    lagrangian = robot.dynamic_model().lhs.doit()
    difference = (Y * pi - lagrangian).applyfunc(simplify)
    assert difference == Matrix([0, 0])
    assert Y.shape == (2, 26)


def test_parameters_vector_follows_the_documented_layout():
    robot = Robot((1, 0, 0, q1))
    robot.masses, robot.cm_positions = [2.0], [(0.1, 0.2, 0.3)]
    robot.inertia_tensors = [np.diag([0.5, 0.6, 0.7])]
    robot.armature, robot.viscous_friction, robot.coulomb_friction = [0.3], [0.4], [0.5]
    pi = parameter_vector(robot)
    c, m = np.array([0.1, 0.2, 0.3]), 2.0
    about_origin = np.diag([0.5, 0.6, 0.7]) + m * (c @ c * np.eye(3) - np.outer(c, c))
    entries = [about_origin[r, k] for r, k in ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))]
    np.testing.assert_allclose(pi, [m, *(m * c), *entries, 0.3, 0.4, 0.5])


def test_change_of_frame_of_link_parameters_is_pinocchios():
    import pinocchio as pin

    from moro._numeric.regressor import frame_change_matrix, parameters_seen_from

    rng = np.random.default_rng(3)
    A = rng.uniform(-1, 1, (3, 3))
    inertia = pin.Inertia(1.7, rng.uniform(-1, 1, 3), A @ A.T + np.eye(3))
    placement = pin.SE3.Random()
    expected = placement.act(inertia).toDynamicParameters()
    pi = inertia.toDynamicParameters()
    np.testing.assert_allclose(parameters_seen_from(pi, placement.homogeneous), expected)
    np.testing.assert_allclose(frame_change_matrix(placement.homogeneous) @ pi, expected)


# ---------------------------------------------------------------------- base parameters
def test_puma560_base_parameter_counts_match_the_grouping_rules():
    # Gautier and Khalil's grouping rules (IEEE T-RA 6(3), 1990) for a 6R whose first axis is
    # along gravity: link 1 keeps only its inertia about axis 1, every other revolute link
    # groups YY, MZ and M into its parent, so 1 + 7 * 5 = 36 rigid-body base parameters (the
    # PUMA 560's count). The rotor inertias add Ia3..Ia6 only: Ia1 groups with link 1's inertia
    # about its fixed axis, Ia2 with ZZ2 (axis 2 is perpendicular to axis 1), as in Khalil and
    # Dombre's rules: 40. Viscous and Coulomb friction add 2 per joint: 52.
    from moro._symbolic.base_parameters import independent_columns

    robot = robots.puma560()
    base = robot.base_parameters()
    assert len(base.columns) == 52
    rng = np.random.default_rng(8)
    W = robot.numeric().regressor(*random_states(rng, 6, count=40)).reshape(-1, 78)
    armature = [60 + 3 * j for j in range(6)]
    assert len(independent_columns(W[:, :60])[0]) == 36
    assert len(independent_columns(W[:, list(range(60)) + armature])[0]) == 40
    friction = [c for c in range(60, 78) if c not in armature]
    assert set(friction) <= set(base.columns)  # friction is always identifiable
    joined = {str(s) for e in base.expressions for s in e.free_symbols if "Ia_1" in str(e)}
    assert {"Ia_1", "YY_1"} <= joined  # axis 1 is y of the standard DH frame {1}
    expressions, reduced = base  # unpacks as (expressions, regressor)
    assert expressions.shape == (52, 1) and reduced.Y.shape == (6, 52)


def test_base_parameters_reproduce_the_torques_and_their_expressions_evaluate():
    robot = random_robot(np.random.default_rng(21), "rrpr")
    base = robot.base_parameters()
    pi = parameter_vector(robot)
    values = dict(zip(_symbols(robot.dof), pi))
    pi_base = np.array([float(e.xreplace(values)) for e in base.expressions])
    np.testing.assert_allclose(pi_base, base.combination @ pi, rtol=1e-10, atol=1e-12)
    rng = np.random.default_rng(4)
    q, qd, qdd = random_states(rng, robot.dof)
    numeric = robot.numeric()
    Y_base = numeric.regressor(q, qd, qdd)[..., list(base.columns)]
    np.testing.assert_allclose(Y_base @ pi_base, numeric.rnea(q, qd, qdd), atol=1e-8)
    assert base.regressor.Y == robot.dynamic_regressor().Y[:, list(base.columns)]


def _symbols(dof):
    from moro._symbolic.regressor import parameter_symbols

    return parameter_symbols(dof)


def test_parameter_symbols_are_those_the_robot_generates():
    robot = robots.planar_2r()
    robot.masses = None
    robot.armature, robot.viscous_friction, robot.coulomb_friction = None, None, None
    symbols = _symbols(2)
    assert symbols[0] == robot.masses[0] and symbols[10] == robot.masses[1]
    assert symbols[20:23] == [robot.armature[0], robot.viscous_friction[0],
                              robot.coulomb_friction[0]]  # fmt: skip


# ---------------------------------------------------------------------- errors
def test_regressor_needs_gravity_and_checks_its_states():
    robot = robots.planar_2r()
    with pytest.raises(InvalidValueError, match="gravity"):
        robot.dynamic_regressor()
    with pytest.raises(InvalidValueError, match="gravity"):
        robot.numeric().regressor([0, 0], [0, 0], [0, 0])
    with pytest.raises(InvalidValueError, match="gravity"):
        robot.base_parameters()
    robot.gravity = (0, -9.81, 0)
    numeric = robot.numeric()
    assert numeric.regressor([0, 0], [0, 0], [0, 0]).shape == (2, 26)
    with pytest.raises(InvalidValueError, match="qd"):
        numeric.regressor([0, 0], [0, 0, 0], [0, 0])
    with pytest.raises(InvalidValueError, match="finite"):
        numeric.regressor([0, np.nan], [0, 0], [0, 0])
    with pytest.raises(InvalidTypeError, match="random_state"):
        robot.base_parameters(random_state="seed")


def test_regressor_symbols_without_values_are_named():
    length = Symbol("L", positive=True)
    robot = robots.planar_2r(length, 1)
    robot.gravity = (0, -9.81, 0)
    with pytest.raises(ValueError, match="L"):
        robot.dynamic_regressor_function()
    function = robot.dynamic_regressor_function({length: 0.5})
    reference = robots.planar_2r(0.5, 1)
    reference.gravity = (0, -9.81, 0)
    state = (np.array([0.3, -0.2]), np.array([1.0, 0.5]), np.array([0.1, 0.2]))
    np.testing.assert_allclose(function(*state), reference.numeric().regressor(*state), atol=1e-12)
    assert t in robot.qs[0].free_symbols
