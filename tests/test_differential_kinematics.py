"""Tests of moro.differential_kinematics (contract section 7).

Independent answers: the closed-form Jacobian of the planar 2R arm, NumPy's SVD of it, the
identity manipulability = |l1 l2 sin q2|, and the published Puma 560 Jacobian and Yoshikawa
manipulability at ``qn`` (shared/spec/reference-robots.md, Corke).
"""

from __future__ import annotations

import dataclasses
import math

import _reference_values as ref
import numpy as np
import pytest
import sympy
from sympy import Matrix, Rational, cos, pi, sin, symbols

from moro import Robot, robots
from moro import differential_kinematics as dk

Q = (0.3, 0.5)


def planar_jacobian(q1, q2, l1=1.0, l2=1.0) -> np.ndarray:
    """Closed-form 6x2 geometric Jacobian of the planar 2R arm."""
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    return np.array(
        [
            [-l1 * s1 - l2 * s12, -l2 * s12],
            [l1 * c1 + l2 * c12, l2 * c12],
            [0, 0],
            [0, 0],
            [0, 0],
            [1, 1],
        ]
    )


def floats(column) -> np.ndarray:
    """A SymPy column of floats as a 1-D NumPy array."""
    return np.array(column, dtype=float).ravel()


class JacobianOnly:
    """A robot-like object with only ``J``, ``qs`` and ``dof``."""

    def __init__(self, J, qs, dof):
        self.J, self.qs, self.dof = J, qs, dof


@pytest.fixture(scope="module")
def arm():
    return robots.planar_2r()


# ---------------------------------------------------------------------- interface
def test_all_names():
    assert sorted(dk.__all__) == sorted(
        [
            "task_jacobian",
            "cartesian_velocity",
            "singular_values",
            "jacobian_rank",
            "condition_number",
            "is_singular",
            "manipulability",
            "solve_velocity_ik",
            "VelocityIKSolution",
        ]
    )
    assert len(dk.__all__) == 9


def test_duck_typed_object_matches_robot(arm):
    duck = JacobianOnly(arm.J, arm.qs, arm.dof)
    for task in ("twist", ["vx", "vy"]):
        robot_values = floats(dk.singular_values(arm, Q, task=task))
        duck_values = floats(dk.singular_values(duck, Q, task=task))
        np.testing.assert_allclose(duck_values, robot_values, rtol=1e-12, atol=1e-14)
    assert dk.task_jacobian(duck, Q) == dk.task_jacobian(arm, Q)
    assert dk.manipulability(duck, Q, task=["vx", "vy"]) == pytest.approx(
        abs(math.sin(Q[1])), rel=1e-12
    )


def test_duck_typed_object_with_parameters_and_functions_of_time():
    t, l1, l2 = symbols("t l1 l2")
    q1, q2 = sympy.Function("q1")(t), sympy.Function("q2")(t)
    symbolic = Robot((l1, 0, 0, q1), (l2, 0, 0, q2))
    duck = JacobianOnly(symbolic.J, symbolic.qs, symbolic.dof)
    sigma = floats(dk.singular_values(duck, Q, task=["vx", "vy"], parameters={l1: 1.0, l2: 0.8}))
    np.testing.assert_allclose(
        sigma, np.linalg.svd(planar_jacobian(*Q, 1.0, 0.8)[:2], compute_uv=False), rtol=1e-12
    )
    with pytest.raises(ValueError, match="no numerical value for l1, l2"):
        dk.singular_values(duck, Q)


def test_missing_attribute_is_a_type_error_naming_it(arm):
    class NoJacobian:
        qs, dof = arm.qs, 2

    with pytest.raises(TypeError, match="differential-kinematics interface") as error:
        dk.singular_values(NoJacobian(), Q)
    assert "missing: J" in str(error.value)

    class Nothing:
        pass

    with pytest.raises(TypeError, match="missing: J, qs, dof"):
        dk.task_jacobian(Nothing())


@pytest.mark.parametrize(
    "J, qs, dof",
    [
        ("rows5", "qs", 2),  # J with 5 rows
        ("J", "qs", 3),  # columns != dof
        ("J", "qs1", 2),  # len(qs) != dof
    ],
)
def test_inconsistent_sizes_raise_value_error(arm, J, qs, dof):
    jacobians = {"J": arm.J, "rows5": arm.J[:5, :]}
    variables = {"qs": arm.qs, "qs1": arm.qs[:1]}
    with pytest.raises(ValueError):
        dk.singular_values(JacobianOnly(jacobians[J], variables[qs], dof), [0.1] * dof)


# ---------------------------------------------------------------------- task
def test_task_presets_subsets_and_row_order(arm):
    J = Matrix(arm.J)
    assert dk.task_jacobian(arm) == J
    assert dk.task_jacobian(arm, task="linear") == J[:3, :]
    assert dk.task_jacobian(arm, task="angular") == J[3:, :]
    assert dk.task_jacobian(arm, task="TWIST") == J
    ordered = dk.task_jacobian(arm, task=["wz", "VX", "vy"])
    assert ordered == Matrix.vstack(J[5, :], J[0, :], J[1, :])
    numeric = np.array(dk.task_jacobian(arm, Q, task=("vy", "vx")), dtype=float)
    np.testing.assert_allclose(numeric, planar_jacobian(*Q)[[1, 0]], atol=1e-15)
    sigma = floats(dk.singular_values(arm, Q, task=["vy", "wz"]))
    np.testing.assert_allclose(
        sigma, np.linalg.svd(planar_jacobian(*Q)[[1, 5]], compute_uv=False), rtol=1e-12
    )


@pytest.mark.parametrize(
    "task, error, keyword",
    [
        ("planar", ValueError, "Unknown task preset"),
        (["vx", "ux"], ValueError, "Unknown task component"),
        (["vx", "VX"], ValueError, "duplicate"),
        ([], ValueError, "empty"),
        (["vx", 3], TypeError, "strings"),
        (5, TypeError, "task"),
        ({"vx", "vy"}, TypeError, "task"),
    ],
)
def test_task_errors(arm, task, error, keyword):
    with pytest.raises(error, match=keyword):
        dk.task_jacobian(arm, task=task)
    with pytest.raises(error, match=keyword):
        dk.singular_values(arm, Q, task=task)


# ---------------------------------------------------------------------- q and parameters
def test_q_forms_accepted(arm):
    expected = floats(dk.singular_values(arm, Q))
    for q in (
        [0.3, 0.5],
        (0.3, 0.5),
        Matrix([0.3, 0.5]),
        Matrix([[0.3, 0.5]]),
        np.array(Q),
        np.array([Q]),
    ):
        np.testing.assert_allclose(floats(dk.singular_values(arm, q)), expected, rtol=1e-14)


def test_q_errors():
    q1 = symbols("q1", real=True)
    one_joint = Robot((1, 0, 0, q1))
    with pytest.raises(TypeError):
        dk.singular_values(one_joint, 0.3)  # a scalar, even for dof == 1
    with pytest.raises(TypeError):
        dk.task_jacobian(one_joint, 0.3)
    two = robots.planar_2r()
    with pytest.raises(ValueError, match="exactly 2 components"):
        dk.singular_values(two, [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="exactly 2 components"):
        dk.task_jacobian(two, [0.1])
    with pytest.raises(ValueError, match="None"):
        dk.singular_values(two, [0.1, None])
    with pytest.raises(ValueError, match="None"):
        dk.cartesian_velocity(two, [None, 0.1], [1, 1])


def test_parameters_errors(arm):
    with pytest.raises(TypeError):
        dk.singular_values(arm, Q, parameters={"l1": 1})
    with pytest.raises(TypeError):
        dk.singular_values(arm, Q, parameters=[(symbols("l1"), 1)])
    with pytest.raises(ValueError):
        dk.singular_values(arm, Q, parameters={symbols("l1"): None})


def test_numerical_evaluation_errors(arm):
    x = symbols("x")
    with pytest.raises(ValueError, match="unresolved"):
        dk.singular_values(arm, [x, 0.2])
    assert (
        dk.jacobian_rank(arm, [x, 0.2], parameters={x: 0.1}) == 2
    )  # parameters fill q entries too
    with pytest.raises(ValueError, match="complex"):
        dk.condition_number(arm, [sympy.I, 0.2])
    with pytest.raises(ValueError, match="finite"):
        dk.manipulability(arm, [math.inf, 0.2], task="twist")
    l1, l2 = symbols("l1 l2")
    with pytest.raises(ValueError, match="l1, l2"):
        dk.is_singular(robots.planar_2r(l1, l2), Q)


# ---------------------------------------------------------------------- diagnostics on the 2R
def test_planar_singular_values_and_manipulability(arm):
    for task, rows in (("twist", list(range(6))), ("linear", [0, 1, 2]), (["vx", "vy"], [0, 1])):
        sigma = dk.singular_values(arm, Q, task=task)
        assert isinstance(sigma, sympy.MatrixBase) and sigma.shape == (2, 1)
        assert all(isinstance(x, sympy.Float) for x in sigma)
        values = floats(sigma)
        assert values[0] >= values[1]
        np.testing.assert_allclose(
            values, np.linalg.svd(planar_jacobian(*Q)[rows], compute_uv=False), rtol=1e-12
        )
    assert dk.manipulability(arm, Q, task="linear") == 0.0  # m = 3 > n = 2
    assert dk.manipulability(arm, Q, task=["vx", "vy"]) == pytest.approx(
        abs(math.sin(Q[1])), rel=1e-12
    )
    l1, l2 = symbols("l1 l2")
    value = dk.manipulability(
        robots.planar_2r(l1, l2), Q, task=["vx", "vy"], parameters={l1: 1.0, l2: 0.8}
    )
    assert value == pytest.approx(0.8 * abs(math.sin(Q[1])), rel=1e-12)
    sigma = np.linalg.svd(planar_jacobian(*Q)[:2], compute_uv=False)
    assert dk.condition_number(arm, Q, task=["vx", "vy"]) == pytest.approx(
        sigma[0] / sigma[1], rel=1e-12
    )
    assert dk.jacobian_rank(arm, Q) == 2 and not dk.is_singular(arm, Q)


def test_manipulability_task_is_required_and_keyword_only(arm):
    with pytest.raises(TypeError):
        dk.manipulability(arm, Q)
    with pytest.raises(TypeError):
        dk.manipulability(arm, Q, "twist")


def test_singular_configuration(arm):
    q = (0.3, 0.0)
    task = ["vx", "vy"]
    assert dk.is_singular(arm, q, task=task) is True
    assert dk.condition_number(arm, q, task=task) == math.inf
    assert dk.jacobian_rank(arm, q, task=task) == 1
    assert dk.manipulability(arm, q, task=task) == 0.0
    assert dk.jacobian_rank(arm, (0.3, 1e-6), task=task) == 2  # default threshold is relative
    assert dk.jacobian_rank(arm, (0.3, 1e-6), task=task, tol=1e-3) == 1  # explicit tol is absolute
    assert dk.is_singular(arm, (0.3, 1e-6), task=task, tol=1e-3) is True


@pytest.mark.parametrize(
    "tol, error",
    [
        (True, TypeError),
        ("1e-3", TypeError),
        (0, ValueError),
        (-1e-3, ValueError),
        (math.nan, ValueError),
        (math.inf, ValueError),
    ],
)
def test_rank_tolerance_errors(arm, tol, error):
    with pytest.raises(error, match="tol"):
        dk.jacobian_rank(arm, Q, tol=tol)
    with pytest.raises(error, match="tol"):
        dk.is_singular(arm, Q, tol=tol)


def test_puma_at_qn_against_published_values():
    # Corke, reference-robots.md: Jacobian at qn and Yoshikawa manipulability 0.0786.
    published = np.array(ref.PUMA_JACOBIAN_QN, dtype=float)
    puma = robots.puma560()
    qn = list(ref.PUMA_QN)
    sigma = floats(dk.singular_values(puma, qn))
    np.testing.assert_allclose(sigma, np.linalg.svd(published, compute_uv=False), atol=5e-5)
    value = dk.manipulability(puma, qn, task="twist")
    assert value == pytest.approx(ref.PUMA_MANIPULABILITY_QN, abs=5e-4)
    assert value == pytest.approx(math.sqrt(np.linalg.det(published @ published.T)), abs=5e-5)
    duck = JacobianOnly(puma.J, puma.qs, puma.dof)
    assert dk.manipulability(duck, qn, task="twist") == pytest.approx(value, rel=1e-12)
    assert dk.condition_number(puma, qn) == pytest.approx(sigma[0] / sigma[-1], rel=1e-9)


# ---------------------------------------------------------------------- symbolic functions
def test_task_jacobian_symbolic_and_exact(arm):
    q1, q2 = arm.qs
    J = dk.task_jacobian(arm, task="linear")
    assert J[0, 0] == -sin(q1) - sin(q1 + q2)
    exact = dk.task_jacobian(arm, [0, pi / 2], task=["vx", "vy"])
    assert exact == Matrix([[-1, -1], [1, 0]])
    l1, l2 = symbols("l1 l2")
    symbolic = robots.planar_2r(l1, l2)
    kept = dk.task_jacobian(symbolic, [0, pi / 2], task=["vx"])
    assert kept == Matrix([[-l2, -l2]])  # unresolved symbols may stay
    assert dk.task_jacobian(
        symbolic, [0, pi / 2], task=["vx"], parameters={l2: Rational(1, 3)}
    ) == Matrix([[Rational(-1, 3)] * 2])
    assert dk.task_jacobian(symbolic, task=["vy"], parameters={l1: 2})[0, 0] == 2 * cos(
        symbolic.qs[0]
    ) + l2 * cos(sum(symbolic.qs))


def test_cartesian_velocity_exact_and_unresolved():
    l1, l2 = symbols("l1 l2")
    symbolic = robots.planar_2r(l1, l2)
    v = dk.cartesian_velocity(symbolic, [0, pi / 2], [1, 2], parameters={l1: 1, l2: Rational(1, 2)})
    # J(0, pi/2) = [[-l2, -l2], [l1, 0], 0, 0, 0, [1, 1]] times (1, 2)
    assert v == Matrix([Rational(-3, 2), 1, 0, 0, 0, 3])
    assert all(x.is_Rational for x in v)
    assert dk.cartesian_velocity(
        symbolic, [0, pi / 2], [1, 2], task=["wz"], parameters={l1: 1}
    ) == Matrix([3])
    with pytest.raises(ValueError, match="unresolved symbols") as error:
        dk.cartesian_velocity(symbolic, [0, pi / 2], [1, 2], parameters={l1: 1})
    assert "l2" in str(error.value) and "l1," not in str(error.value)


# ---------------------------------------------------------------------- velocity IK
def test_pinv_reproduces_a_reachable_twist(arm):
    qd_true = np.array([0.4, -0.7])
    twist = planar_jacobian(*Q) @ qd_true
    solution = dk.solve_velocity_ik(arm, Q, twist)
    assert [f.name for f in dataclasses.fields(solution)] == [
        "qd", "unconstrained_qd", "desired_velocity", "achieved_velocity", "residual",
        "residual_norm", "rank", "condition_number", "method", "success", "limited", "message",
    ]  # fmt: skip
    assert solution.success and not solution.limited and solution.method == "pinv"
    np.testing.assert_allclose(floats(solution.qd), qd_true, atol=1e-12)
    for name in ("qd", "unconstrained_qd", "desired_velocity", "achieved_velocity", "residual"):
        value = getattr(solution, name)
        assert isinstance(value, sympy.MatrixBase) and value.shape[1] == 1
    assert solution.desired_velocity.shape == (6, 1)
    assert solution.rank == 2
    sigma = np.linalg.svd(planar_jacobian(*Q), compute_uv=False)
    assert solution.condition_number == pytest.approx(sigma[0] / sigma[1], rel=1e-12)
    assert solution.residual_norm <= 1e-9
    assert "achieved within tolerance" in solution.message and "limiting" not in solution.message
    with pytest.raises(dataclasses.FrozenInstanceError):
        solution.success = False


def test_dls_matches_the_damped_formula(arm):
    J = planar_jacobian(*Q)[:2]
    v = np.array([0.2, -0.1])
    solution = dk.solve_velocity_ik(arm, Q, v, task=["vx", "vy"], method="DLS", damping=0.1)
    expected = J.T @ np.linalg.solve(J @ J.T + 0.01 * np.eye(2), v)
    np.testing.assert_allclose(floats(solution.qd), expected, rtol=1e-12)
    assert solution.method == "dls"
    assert solution.residual_norm == pytest.approx(np.linalg.norm(v - J @ expected), rel=1e-9)


def test_velocity_ik_argument_errors(arm):
    v = [0.1, 0.2]
    task = ["vx", "vy"]
    with pytest.raises(ValueError, match="damping is required"):
        dk.solve_velocity_ik(arm, Q, v, task=task, method="dls")
    with pytest.raises(ValueError, match="damping") as error:
        dk.solve_velocity_ik(arm, Q, v, task=task, damping=0.1)
    assert "None" in str(error.value)
    with pytest.raises(ValueError, match="'pinv' or 'dls'"):
        dk.solve_velocity_ik(arm, Q, v, task=task, method="svd")
    with pytest.raises(TypeError):
        dk.solve_velocity_ik(arm, Q, v, task=task, method=1)
    for damping in (0, -1.0):
        with pytest.raises(ValueError, match="damping"):
            dk.solve_velocity_ik(arm, Q, v, task=task, method="dls", damping=damping)
    with pytest.raises(TypeError, match="damping"):
        dk.solve_velocity_ik(arm, Q, v, task=task, method="dls", damping=True)
    with pytest.raises(ValueError, match="exactly 2 components"):
        dk.solve_velocity_ik(arm, Q, [0.1, 0.2, 0.3], task=task)
    for limits in ([1.0], [1.0, -1.0], [1.0, (1.0, 0.5)], [1.0, (0, 1, 2)]):
        with pytest.raises(ValueError, match="joint_velocity_limits"):
            dk.solve_velocity_ik(arm, Q, v, task=task, joint_velocity_limits=limits)


def test_velocity_ik_four_messages():
    q1, q2, q3 = symbols("q1 q2 q3", real=True)
    # Third joint at the tip with zero length: its column of the position task is zero.
    arm = Robot((1, 0, 0, q1), (1, 0, 0, q2), (0, 0, 0, q3))
    task = ["vx", "vy"]
    v = (planar_jacobian(*Q) @ [0.4, -0.7])[:2]
    plain = dk.solve_velocity_ik(arm, (*Q, 0.0), v, task=task)
    assert plain.success and not plain.limited and "achieved within tolerance" in plain.message
    shifted = dk.solve_velocity_ik(
        arm, (*Q, 0.0), v, task=task, joint_velocity_limits=[5, 5, (0.1, 0.2)]
    )
    assert shifted.success and shifted.limited
    assert "achieved within tolerance" in shifted.message and "after limiting" in shifted.message
    assert float(shifted.qd[2]) == 0.1 and float(shifted.unconstrained_qd[2]) == pytest.approx(
        0.0, abs=1e-12
    )
    unreachable = dk.solve_velocity_ik(arm, (*Q, 0.0), [0, 0, 1, 0, 0, 0], task="twist")
    assert not unreachable.success and not unreachable.limited
    assert "not achieved" in unreachable.message and "limiting" not in unreachable.message
    clipped = dk.solve_velocity_ik(
        arm, (*Q, 0.0), v, task=task, joint_velocity_limits=[0.1, 0.1, 0.1]
    )
    assert not clipped.success and clipped.limited
    assert "not achieved" in clipped.message and "limiting" in clipped.message
    np.testing.assert_allclose(np.abs(floats(clipped.qd)).max(), 0.1)
    messages = {plain.message, shifted.message, unreachable.message, clipped.message}
    assert len(messages) == 4


def test_velocity_ik_pinv_drops_singular_directions(arm):
    q = (0.3, 0.0)
    solution = dk.solve_velocity_ik(arm, q, [1.0, 1.0], task=["vx", "vy"])
    J = planar_jacobian(*q)[:2]
    np.testing.assert_allclose(
        floats(solution.qd), np.linalg.pinv(J, rcond=1e-12) @ [1.0, 1.0], atol=1e-12
    )
    assert solution.rank == 1 and solution.condition_number == math.inf and not solution.success


def test_duck_typed_jacobian_is_lambdified_once_per_object(arm, monkeypatch):
    calls = []
    original = sympy.lambdify

    def counting(*args, **kwargs):
        calls.append(args)
        return original(*args, **kwargs)

    monkeypatch.setattr(sympy, "lambdify", counting)
    duck = JacobianOnly(arm.J, arm.qs, arm.dof)
    for q in (Q, (0.1, 0.2), (0.4, -0.3)):
        dk.singular_values(duck, q)
        dk.manipulability(duck, q, task=["vx", "vy"])
    assert len(calls) == 1
    dk.singular_values(JacobianOnly(arm.J, arm.qs, arm.dof), Q)  # another object: its own
    assert len(calls) == 2
    dk.singular_values(arm, Q)  # a Robot runs on its numeric model: no lambdify
    assert len(calls) == 2


def test_numeric_diagnostics_agree_with_the_symbolic_jacobian():
    ur5 = robots.ur5()
    q = [0.3, -1.1, 0.9, 0.2, -0.7, 1.3]
    J = np.array(ur5.J.subs(dict(zip(ur5.qs, q))).evalf(), dtype=float)
    for task, rows in (("twist", list(range(6))), ("linear", [0, 1, 2]), (["wz", "vx"], [5, 0])):
        expected = np.linalg.svd(J[rows], compute_uv=False)
        np.testing.assert_allclose(
            floats(dk.singular_values(ur5, q, task=task)), expected, rtol=1e-9, atol=1e-12
        )
        manipulability = dk.manipulability(ur5, q, task=task)
        assert manipulability == pytest.approx(np.prod(expected), rel=1e-9)


def test_velocity_ik_solution_html(arm):
    """The notebook display: a table of the main fields; the text repr is the dataclass one."""
    from html.parser import HTMLParser

    solution = dk.solve_velocity_ik(arm, [0.3, 0.5], [0.1, 0.2], task=["vx", "vy"])
    html = solution._repr_html_()
    cells = []

    class Cells(HTMLParser):
        def handle_data(self, data):
            cells.append(data)

    Cells().feed(html)
    assert html.startswith("<table>") and cells[0] == "VelocityIKSolution: success"
    assert (
        cells[cells.index("qd") + 1]
        == "[" + ", ".join(f"{float(x):.6g}" for x in solution.qd) + "]"
    )
    assert cells[cells.index("rank") + 1] == "2"
    assert cells[cells.index("residual norm") + 1] == f"{solution.residual_norm:.2e}"
    assert cells[cells.index("message") + 1] == solution.message
    assert repr(solution).startswith("VelocityIKSolution(qd=Matrix(")
    limited = dk.solve_velocity_ik(
        arm, [0.3, 0.5], [1.0, 2.0], task=["vx", "vy"], joint_velocity_limits=[0.1, 0.1]
    )
    assert "VelocityIKSolution: failed" in limited._repr_html_()


def test_argument_errors_are_moro_errors_naming_the_argument(arm):
    from moro.errors import InvalidTypeError, InvalidValueError

    with pytest.raises(InvalidValueError) as error:
        dk.singular_values(arm, Q, task=["vx", "ux"])
    assert error.value.argument == "task component" and error.value.value == "ux"
    with pytest.raises(InvalidTypeError) as error:
        dk.jacobian_rank(arm, Q, tol="1e-3")
    assert error.value.argument == "tol"
    with pytest.raises(InvalidValueError) as error:
        dk.solve_velocity_ik(arm, Q, [0.1, 0.2], task=["vx", "vy"], joint_velocity_limits=[1, -1])
    assert error.value.argument == "joint_velocity_limits[1]"


def test_numerical_functions_take_a_numeric_robot(arm):
    """Regression: a ``NumericRobot`` (which ``moro.dynamics`` and ``moro.workspace`` take) was
    refused by the numerical functions ("missing: J, qs"); it gives the answers of its Robot."""
    numeric = robots.planar_2r(1.0, 1.0).numeric()
    np.testing.assert_allclose(
        floats(dk.singular_values(numeric, Q)),
        np.linalg.svd(planar_jacobian(*Q), compute_uv=False),
        atol=1e-12,
    )
    assert dk.jacobian_rank(numeric, Q) == 2
    assert not dk.is_singular(numeric, Q, task=["vx", "vy"])
    assert dk.manipulability(numeric, Q, task=["vx", "vy"]) == pytest.approx(abs(math.sin(Q[1])))
    sigma = np.linalg.svd(planar_jacobian(*Q)[:2], compute_uv=False)
    assert dk.condition_number(numeric, Q, task="angular") == math.inf  # rank 1 of 2
    assert dk.condition_number(numeric, Q, task=["vx", "vy"]) == pytest.approx(sigma[0] / sigma[1])
    solution = dk.solve_velocity_ik(numeric, Q, [0.1, -0.2], task=["vx", "vy"])
    assert solution.success
    np.testing.assert_allclose(
        planar_jacobian(*Q)[:2] @ floats(solution.qd), [0.1, -0.2], atol=1e-12
    )
    with pytest.raises(ValueError, match="parameters only apply to a symbolic moro.Robot"):
        dk.singular_values(numeric, Q, parameters={sympy.Symbol("l1"): 1.0})
    with pytest.raises(ValueError, match="q"):
        dk.singular_values(numeric, [0.1])
    with pytest.raises(TypeError, match="differential-kinematics interface"):
        dk.task_jacobian(numeric)  # symbolic: a NumericRobot has no J


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan, sympy.oo, sympy.zoo, sympy.nan])
def test_cartesian_velocity_refuses_rates_that_are_not_finite(arm, bad):
    """Regression (hostile inputs): ``qd = [inf, 0]`` gave a velocity of ``oo`` and ``nan``."""
    with pytest.raises(ValueError, match=r"qd\[0, 0\] must be a finite real number") as error:
        dk.cartesian_velocity(arm, Q, [bad, 0])
    assert error.value.argument == "qd[0, 0]"


@pytest.mark.parametrize("bad", [math.inf, math.nan, sympy.oo, sympy.zoo])
def test_symbolic_functions_refuse_joint_values_that_are_not_finite(arm, bad):
    """Regression: ``q = [inf, 0.5]`` gave ``AccumBounds(-2, 2)`` entries, ``nan`` gave nan."""
    with pytest.raises(ValueError, match=r"q\[0, 0\] must be a finite real number"):
        dk.task_jacobian(arm, [bad, 0.5])
    with pytest.raises(ValueError, match=r"q\[0, 0\] must be a finite real number"):
        dk.cartesian_velocity(arm, [bad, 0.5], [1, 0])
