"""Symbolic dynamics of ``Robot`` (contract sections 4.4-4.8, 13).

Where the truth comes from: textbook closed forms (planar 2R as in Spong, Hutchinson and
Vidyasagar, "Robot Modeling and Control", section 7.4; a vertical slider carrying a pendulum), the
Puma 560 holding torques of shared/spec/reference-robots.md, an independent textbook recursive
Newton-Euler written below in NumPy (world frame, moments about the world origin), and the
Pinocchio-backed ``robot.numeric()``.
"""

from __future__ import annotations

import warnings

import _reference_values as ref
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sympy import (
    Float,
    Function,
    ImmutableMatrix,
    MatAdd,
    Matrix,
    Number,
    Rational,
    cos,
    diag,
    expand,
    pi,
    simplify,
    sin,
    symbols,
    zeros,
)

from moro import Robot, abc
from moro.abc import g, l1, l2, lc1, lc2, m1, m2, q1, q2, q3, q4, t

JOINTS = (abc.q1, abc.q2, abc.q3, abc.q4, abc.q5, abc.q6)


# ----------------------------------------------------------------------------- independent numerics
def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    H = np.eye(4)
    if axis == "z":
        H[:2, :2] = [[c, -s], [s, c]]
    else:
        H[1:3, 1:3] = [[c, -s], [s, c]]
    return H


def _tra(axis: str, distance: float) -> np.ndarray:
    H = np.eye(4)
    H["xyz".index(axis), 3] = distance
    return H


class NumericArm:
    """A DH arm in plain numbers: rows ``(a, alpha, d, theta, kind)`` with the joint offsets."""

    def __init__(self, rows, convention, masses, cms, inertias, gravity, base=None):
        self.rows, self.convention = rows, convention
        self.masses, self.cms = np.array(masses, float), np.array(cms, float)
        self.inertias, self.gravity = np.array(inertias, float), np.array(gravity, float)
        self.base = np.eye(4) if base is None else np.array(base, float)

    @property
    def dof(self) -> int:
        return len(self.rows)

    def robot(self) -> Robot:
        """The same arm as a symbolic ``Robot`` with ``moro.abc`` joints and float parameters."""
        rows = []
        for (a, alpha, d, theta, kind), q in zip(self.rows, JOINTS):
            rows.append((a, alpha, d, q + theta) if kind == "r" else (a, alpha, q + d, theta, "p"))
        robot = Robot(
            *rows,
            convention=self.convention,
            base=None if np.allclose(self.base, np.eye(4)) else self.base,
        )
        robot.masses = [float(m) for m in self.masses]
        robot.cm_positions = [tuple(float(x) for x in c) for c in self.cms]
        robot.inertia_tensors = [Matrix(I.tolist()) for I in self.inertias]
        robot.gravity = tuple(float(x) for x in self.gravity)
        return robot

    def rnea(self, q, qd, qdd, gravity=True) -> np.ndarray:
        """Textbook Newton-Euler in the world frame; moments about the world origin."""
        T = self.base.copy()
        axes, points, poses = [], [], []
        for (a, alpha, d, theta, kind), qi in zip(self.rows, q):
            theta, d = (theta + qi, d) if kind == "r" else (theta, d + qi)
            if self.convention == "standard":
                axes.append(T[:3, 2].copy())
                points.append(T[:3, 3].copy())
                T = T @ _rot("z", theta) @ _tra("z", d) @ _tra("x", a) @ _rot("x", alpha)
            else:
                T = T @ _rot("x", alpha) @ _tra("x", a)
                axes.append(T[:3, 2].copy())
                points.append(T[:3, 3].copy())
                T = T @ _rot("z", theta) @ _tra("z", d)
            poses.append(T.copy())
        g_vec = self.gravity if gravity else np.zeros(3)
        w, wd, acc, origin = np.zeros(3), np.zeros(3), np.zeros(3), self.base[:3, 3].copy()
        loads = []
        for i, (a_, alpha, d_, theta_, kind) in enumerate(self.rows):
            z, P, o, R = axes[i], points[i], poses[i][:3, 3], poses[i][:3, :3]
            if kind == "r":
                acc_axis = acc + np.cross(wd, P - origin) + np.cross(w, np.cross(w, P - origin))
                w_new = w + qd[i] * z
                wd_new = wd + qdd[i] * z + np.cross(w, qd[i] * z)
                acc = acc_axis + np.cross(wd_new, o - P) + np.cross(w_new, np.cross(w_new, o - P))
            else:
                coincident = acc + np.cross(wd, o - origin) + np.cross(w, np.cross(w, o - origin))
                w_new, wd_new = w, wd
                acc = coincident + 2 * np.cross(w, qd[i] * z) + qdd[i] * z
            w, wd, origin = w_new, wd_new, o
            c = o + R @ self.cms[i]
            acc_cm = acc + np.cross(wd, c - o) + np.cross(w, np.cross(w, c - o))
            inertia = R @ self.inertias[i] @ R.T
            force = self.masses[i] * (acc_cm - g_vec)
            moment = inertia @ wd + np.cross(w, inertia @ w) + np.cross(c, force)
            loads.append((force, moment))
        tau, f, n = np.zeros(self.dof), np.zeros(3), np.zeros(3)
        for i in reversed(range(self.dof)):
            f, n = f + loads[i][0], n + loads[i][1]
            tau[i] = (
                axes[i] @ (n - np.cross(points[i], f)) if self.rows[i][4] == "r" else axes[i] @ f
            )
        return tau

    def mass_matrix(self, q) -> np.ndarray:
        zero = np.zeros(self.dof)
        return np.column_stack([self.rnea(q, zero, e, gravity=False) for e in np.eye(self.dof)])


def state_values(robot, q, qd=None, qdd=None) -> dict:
    """Substitution of joint values, rates and accelerations (rates before the variables)."""
    values = {}
    for k, variable in enumerate(robot.qs):
        rate = robot.q_dot(k + 1)
        if qdd is not None:
            values[rate.diff(t)] = Float(float(qdd[k]))
        if qd is not None:
            values[rate] = Float(float(qd[k]))
        values[variable] = Float(float(q[k]))
    return values


def evaluate(matrix, values) -> np.ndarray:
    return np.array(Matrix(matrix).xreplace(values).evalf(), dtype=float)


def assert_close(actual, expected, tol=1e-9):
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(actual, expected, rtol=tol, atol=tol * scale)


def non_integer_rationals(expression) -> set:
    return {x for x in expression.atoms(Number) if x.is_Rational and not x.is_Integer}


# ----------------------------------------------------------------------------- robots
def planar_2r(gravity=(0, -g, 0)) -> Robot:
    """Planar 2R; ``lc_i`` measured from joint i (so the CoM in frame {i} is ``lc_i - l_i``)."""
    robot = Robot((l1, 0, 0, q1), (l2, 0, 0, q2))
    robot.masses = None
    robot.cm_positions = [(lc1 - l1, 0, 0), (lc2 - l2, 0, 0)]
    robot.inertia_tensors = None
    robot.gravity = gravity
    return robot


PUMA = NumericArm(
    rows=[
        (0, np.pi / 2, 0, 0, "r"),
        (0.4318, 0, 0, 0, "r"),
        (0.0203, -np.pi / 2, 0.15005, 0, "r"),
        (0, np.pi / 2, 0.4318, 0, "r"),
        (0, -np.pi / 2, 0, 0, "r"),
        (0, 0, 0, 0, "r"),
    ],
    convention="standard",
    masses=[0, 17.4, 4.8, 0.82, 0.34, 0.09],
    cms=[
        (0, 0, 0),
        (-0.3638, 0.006, 0.2275),
        (-0.0203, -0.0141, 0.070),
        (0, 0.019, 0),
        (0, 0, 0),
        (0, 0, 0.032),
    ],
    inertias=[
        np.diag(d)
        for d in [
            (0, 0.35, 0),
            (0.13, 0.524, 0.539),
            (0.066, 0.086, 0.0125),
            (1.8e-3, 1.3e-3, 1.8e-3),
            (0.3e-3, 0.4e-3, 0.3e-3),
            (0.15e-3, 0.15e-3, 0.04e-3),
        ]
    ],
    gravity=(0, 0, -9.81),
)


def puma_robot() -> Robot:
    """Puma 560 with exact twists (pi/2), the float geometry and dynamics of the reference file."""
    robot = Robot(
        (0, pi / 2, 0, q1),
        (0.4318, 0, 0, q2),
        (0.0203, -pi / 2, 0.15005, q3),
        (0, pi / 2, 0.4318, q4),
        (0, -pi / 2, 0, abc.q5),
        (0, 0, 0, abc.q6),
    )
    robot.masses = list(PUMA.masses)
    robot.cm_positions = [tuple(c) for c in PUMA.cms]
    robot.inertia_tensors = [Matrix(I.tolist()) for I in PUMA.inertias]
    robot.gravity = (0, 0, -9.81)
    return robot


@pytest.fixture(scope="module")
def puma():
    return puma_robot()


@pytest.fixture(scope="module")
def rr():
    return planar_2r()


# ----------------------------------------------------------------------------- closed forms
def test_planar_2r_inertia_matrix_is_the_textbook_one(rr):
    I1, I2 = rr.I_cm(1)[2, 2], rr.I_cm(2)[2, 2]
    c2 = cos(q2)
    M11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    M12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    expected = Matrix([[M11, M12], [M12, m2 * lc2**2 + I2]])
    M = rr.inertia_matrix()
    assert isinstance(M, ImmutableMatrix)
    assert M == expected.applyfunc(expand)  # already reduced: no simplify needed
    assert M.T == M


def test_planar_2r_coriolis_and_gravity_are_the_textbook_ones(rr):
    h = -m2 * l1 * lc2 * sin(q2)
    qd1, qd2 = abc.qd1, abc.qd2
    expected_C = Matrix([[h * qd2, h * qd2 + h * qd1], [-h * qd1, 0]])
    expected_G = Matrix(
        [
            (m1 * lc1 + m2 * l1) * g * cos(q1) + m2 * lc2 * g * cos(q1 + q2),
            m2 * lc2 * g * cos(q1 + q2),
        ]
    )
    assert (rr.coriolis_matrix() - expected_C).applyfunc(simplify) == zeros(2, 2)
    assert (rr.gravity_vector() - expected_G).applyfunc(simplify) == zeros(2, 1)


def test_planar_2r_mdot_minus_2c_is_skew_symmetric(rr):
    M, C = rr.inertia_matrix(), rr.coriolis_matrix()
    N = M.diff(t) - 2 * C
    assert (N + N.T).applyfunc(expand) == zeros(2, 2)


def test_slider_pendulum_closed_form():
    """Vertical slider (joint 1, along z0) carrying a pendulum swinging in the x-z plane."""
    robot = Robot((0, pi / 2, q1, 0, "p"), (l2, 0, 0, q2))
    robot.masses = None
    robot.cm_positions = [(0, 0, 0), (lc2 - l2, 0, 0)]
    robot.inertia_tensors = None
    robot.gravity = (0, 0, -g)
    Izz2 = robot.I_cm(2)[2, 2]
    expected_M = Matrix([[m1 + m2, m2 * lc2 * cos(q2)], [m2 * lc2 * cos(q2), m2 * lc2**2 + Izz2]])
    expected_C = Matrix([[0, -m2 * lc2 * sin(q2) * abc.qd2], [0, 0]])
    expected_G = Matrix([(m1 + m2) * g, m2 * lc2 * g * cos(q2)])
    assert robot.inertia_matrix() == expected_M
    assert robot.coriolis_matrix() == expected_C
    assert robot.gravity_vector() == expected_G.applyfunc(expand)


def test_polar_rp_closed_form():
    """Revolute base, a radial slider in the horizontal plane; link 2's CoM at radius q2 - lc2."""
    robot = Robot((0, pi / 2, 0, q1), (0, 0, q2, 0, "p"))
    robot.masses = None
    robot.cm_positions = [(0, 0, 0), (0, 0, -lc2)]
    robot.inertia_tensors = None
    robot.gravity = (0, -g, 0)
    Iyy1, Iyy2 = robot.I_cm(1)[1, 1], robot.I_cm(2)[1, 1]
    r = q2 - lc2
    assert robot.inertia_matrix() == Matrix([[Iyy1 + Iyy2 + m2 * r**2, 0], [0, m2]]).applyfunc(
        expand
    )
    expected_C = Matrix([[m2 * r * abc.qd2, m2 * r * abc.qd1], [-m2 * r * abc.qd1, 0]])
    assert robot.coriolis_matrix() == expected_C.applyfunc(expand)
    assert robot.gravity_vector() == Matrix([m2 * g * r * sin(q1), -m2 * g * cos(q1)]).applyfunc(
        expand
    )


def test_christoffel_symbols_keep_the_exact_half():
    robot = planar_2r()
    M = Matrix(2, 2, lambda i, j: Function(f"M{min(i, j) + 1}{max(i, j) + 1}")(q1, q2))
    c = robot.christoffel_symbols(1, 1, 2, M)
    assert Rational(1, 2) in c.atoms(Rational)
    assert expand(c - M[0, 0].diff(q2) / 2) == 0
    assert robot.christoffel_symbols(1, 2, 2) == -m2 * l1 * lc2 * sin(q2)
    with pytest.raises(IndexError, match="joint index 3 out of range"):
        robot.christoffel_symbols(1, 1, 3, M)
    with pytest.raises(ValueError, match="2x2"):
        robot.christoffel_symbols(1, 1, 1, Matrix([1]))


# ----------------------------------------------------------------------------- model form, symbols
def test_dynamic_model_is_an_unevaluated_eq_of_the_matrix_form(rr):
    model = rr.dynamic_model()
    assert isinstance(model.lhs, MatAdd)
    assert isinstance(model.rhs, ImmutableMatrix)
    assert model.rhs == Matrix([abc.tau1, abc.tau2])
    qd = Matrix([abc.qd1, abc.qd2])
    qdd = Matrix([abc.qdd1, abc.qdd2])
    expected = rr.inertia_matrix() * qdd + rr.coriolis_matrix() * qd + rr.gravity_vector()
    assert (Matrix(model.lhs.doit()) - expected).applyfunc(expand) == zeros(2, 1)
    with pytest.warns(DeprecationWarning, match=r"deprecated.*dynamic_model\(\)"):
        alias = rr.dynamic_model_matrix_form()
    assert alias == model


def test_euler_lagrange_equations_equal_the_matrix_model(rr):
    equations = rr.euler_lagrange_equations()
    assert [e.rhs for e in equations] == [abc.tau1, abc.tau2]
    lhs = rr.dynamic_model().lhs.doit()
    assert all(expand(e.lhs - lhs[k]) == 0 for k, e in enumerate(equations))


def test_generated_symbols_match_moro_abc():
    robot = planar_2r()
    assert robot.masses == [abc.m1, abc.m2]
    assert robot.m(2) == abc.m2
    taus = robot.dynamic_model().rhs
    assert list(taus) == [abc.tau1, abc.tau2] and all(x.is_real for x in taus)


def test_exact_input_gives_exact_results(rr):
    for result in (
        rr.inertia_matrix(),
        rr.coriolis_matrix(),
        rr.gravity_vector(),
        rr.kinetic_energy(),
        rr.potential_energy(),
        rr.lagrangian(),
        rr.I_cm0(2),
    ):
        assert not result.atoms(Float)
    energy = rr.kinetic_energy()[0]
    assert energy.has(Rational(1, 2))
    # reduced: no sin**2 + cos**2 pairs left
    assert not energy.has(sin(q1) ** 2) and not energy.has(cos(q2) ** 2)


def test_float_input_stays_float_and_is_never_rationalised():
    robot = Robot((l1, 0, 0, q1), (l2, 0, 0, q2))
    robot.masses = [1.5, 1.0]
    robot.cm_positions = [(-0.5, 0, 0), (-0.4, 0, 0)]
    robot.inertia_tensors = [diag(0, 0, 0.1), diag(0, 0, 0.05)]
    robot.gravity = (0, -9.81, 0)
    G = robot.gravity_vector()
    assert G.atoms(Float)
    for result in (
        G,
        robot.inertia_matrix(),
        robot.coriolis_matrix(),
        robot.kinetic_energy(),
        robot.potential_energy(),
        robot.lagrangian(),
        *[e.lhs for e in robot.euler_lagrange_equations()],
    ):
        assert not non_integer_rationals(result), result


def test_static_symbol_joints_warn_time_dependent():
    x1, x2 = symbols("x1 x2", real=True)
    robot = Robot((l1, 0, 0, x1), (l2, 0, 0, x2))
    robot.masses, robot.inertia_tensors = None, None
    robot.cm_positions = [(-lc1, 0, 0), (-lc2, 0, 0)]
    robot.gravity = (0, -g, 0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot.T, robot.J, robot.inertia_matrix(), robot.gravity_vector(), robot.potential_energy()
    calls = [
        lambda: robot.w(1),
        lambda: robot.w_rel0(2),
        lambda: robot.v_cm(2),
        lambda: robot.link_kinetic_energy(1),
        robot.kinetic_energy,
        robot.lagrangian,
        robot.coriolis_matrix,
        robot.euler_lagrange_equations,
        robot.dynamic_model,
        robot.inverse_dynamics_expression,
    ]
    for call in calls:
        with pytest.warns(UserWarning, match="time-dependent"):
            call()
    with pytest.warns(UserWarning):
        assert robot.coriolis_matrix() == zeros(2, 2)


def test_time_dependent_joints_do_not_warn(rr):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rr.coriolis_matrix(), rr.kinetic_energy(), rr.w(2), rr.v_cm(1)


# ------------------------------------------------------------------ errors, caching, copies
LINK_METHODS = [
    "r_cm",
    "J_cm_i",
    "Jv_cm_i",
    "Jw_cm_i",
    "v_cm",
    "w",
    "w_rel0",
    "m",
    "I_cm",
    "I_cm0",
    "link_kinetic_energy",
    "link_potential_energy",
]


@pytest.mark.parametrize("name", LINK_METHODS)
def test_link_index_validation(rr, name):
    method = getattr(rr, name)
    for bad in (0, 3, -1):
        with pytest.raises(IndexError, match=rf"link index {bad} out of range.*1 to 2"):
            method(bad)
    with pytest.raises(TypeError, match="index must be an integer.*float"):
        method(1.0)


def test_missing_parameters_raise_their_not_defined_errors():
    robot = Robot((l1, 0, 0, q1))
    with pytest.raises(ValueError, match="masses.*not defined"):
        robot.inertia_matrix()
    robot.masses = None
    with pytest.raises(ValueError, match="Center of mass.*not defined"):
        robot.r_cm(1)
    robot.cm_positions = [(-lc1, 0, 0)]
    with pytest.raises(ValueError, match="Inertia tensors.*not defined"):
        robot.coriolis_matrix()
    robot.inertia_tensors = None
    robot.inertia_matrix()
    with pytest.raises(ValueError, match="Gravity acceleration.*not defined"):
        robot.gravity_vector()
    with pytest.raises(ValueError, match="Gravity acceleration.*not defined"):
        robot.potential_energy()


def test_setting_a_parameter_takes_effect_and_results_are_fresh_copies(rr):
    robot = planar_2r()
    before = robot.inertia_matrix()
    robot.masses = [abc.m3, abc.m4]
    assert robot.inertia_matrix() != before and robot.inertia_matrix().has(abc.m3)
    for getter in (
        robot.coriolis_matrix,
        robot.gravity_vector,
        robot.kinetic_energy,
        lambda: robot.I_cm(1),
        lambda: robot.J_cm_i(2),
        lambda: robot.r_cm(1),
    ):
        first = getter()
        first[0] = 12345
        assert getter()[0] != 12345


# ----------------------------------------------------------------------------- CoM kinematics
def test_com_kinematics_helpers(rr):
    assert rr.r_cm(2) == (rr.r_o(2) + rr.R_i0(2) * rr.cm_positions[1]).applyfunc(expand)
    assert rr.J_cm_i(2) == rr.J_point(rr.cm_positions[1], 2)
    assert rr.Jv_cm_i(1) == rr.J_cm_i(1)[:3, :] and rr.Jw_cm_i(1) == rr.J_cm_i(1)[3:, :]
    assert (rr.v_cm(2) - rr.r_cm(2).diff(t)).applyfunc(expand) == zeros(3, 1)
    assert rr.w(2) == Matrix([0, 0, abc.qd1 + abc.qd2])
    assert rr.w_rel0(2) == Matrix([0, 0, abc.qd2])
    R = rr.R_i0(2)
    rotated = rr.I_cm0(2)
    assert rotated[2, 2] == rr.I_cm(2)[2, 2] and not rotated.has(cos(q1 + q2) ** 2)
    numbers = {
        symbol: Float(0.1 * k + 0.3)
        for k, symbol in enumerate(sorted(rotated.free_symbols, key=str))
    }
    numbers.update(state_values(rr, [0.4, -1.2]))
    assert_close(evaluate(rotated, numbers), evaluate(R * rr.I_cm(2) * R.T, numbers))


def test_link_energies_match_their_definitions():
    arm = NumericArm(
        [(0.3, 0.4, 0.2, 0.1, "r"), (0.5, -1.1, 0.1, 0.0, "r"), (0.2, 0.7, 0.3, 0.5, "p")],
        "standard",
        [1.2, 0.8, 0.5],
        [(0.1, -0.05, 0.02), (-0.2, 0.03, 0.1), (0.0, 0.05, -0.1)],
        [
            np.diag([0.02, 0.03, 0.04]),
            [[0.05, 0.01, 0], [0.01, 0.04, 0.002], [0, 0.002, 0.03]],
            np.diag([0.01, 0.01, 0.02]),
        ],
        (0.1, -0.3, -9.7),
    )
    robot = arm.robot()
    q, qd = [0.3, -0.7, 0.25], [0.9, -0.4, 0.6]
    values = state_values(robot, q, qd)
    total = 0.0
    for i in (1, 2, 3):
        v, w = evaluate(robot.v_cm(i), values).ravel(), evaluate(robot.w(i), values).ravel()
        inertia = evaluate(robot.I_cm0(i), values)
        expected = 0.5 * float(robot.m(i)) * v @ v + 0.5 * w @ inertia @ w
        assert_close(evaluate(robot.link_kinetic_energy(i), values), [[expected]])
        r = evaluate(robot.r_cm(i), values).ravel()
        assert_close(
            evaluate(robot.link_potential_energy(i), values),
            [[-float(robot.m(i)) * arm.gravity @ r]],
        )
        total += expected
    assert_close(evaluate(robot.kinetic_energy(), values), [[total]])
    M = evaluate(robot.inertia_matrix(), values)
    assert_close(0.5 * np.array(qd) @ M @ np.array(qd), total)


# ----------------------------------------------------------------------------- cross-checks
@st.composite
def numeric_arms(draw):
    dof = draw(st.integers(1, 4))
    unit = st.floats(-1, 1, allow_nan=False)
    alphas = st.sampled_from([0.0, np.pi / 2, -np.pi / 2]) | unit
    rows, cms, inertias = [], [], []
    for _ in range(dof):
        kind = draw(st.sampled_from("rrp"))
        rows.append((draw(unit), draw(alphas), draw(unit), draw(unit), kind))
        cms.append([draw(unit) * 0.5 for _ in range(3)])
        A = np.array([[draw(unit) for _ in range(3)] for _ in range(3)])
        inertias.append(A @ A.T + 0.05 * np.eye(3))
    masses = [draw(st.floats(0.1, 3)) for _ in range(dof)]
    gravity = [draw(unit) * 10 for _ in range(3)]
    convention = draw(st.sampled_from(["standard", "standard", "modified"]))
    return NumericArm(rows, convention, masses, cms, inertias, gravity)


def check_against_reference(arm: NumericArm, robot: Robot, rng, states=2):
    M, C, G = robot.inertia_matrix(), robot.coriolis_matrix(), robot.gravity_vector()
    tau_function = robot.inverse_dynamics_function()
    for _ in range(states):
        q, qd, qdd = rng.uniform(-np.pi, np.pi, (3, arm.dof))
        values = state_values(robot, q, qd)
        zero = np.zeros(arm.dof)
        assert_close(evaluate(M, values), arm.mass_matrix(q))
        assert_close(evaluate(C, values) @ qd, arm.rnea(q, qd, zero, gravity=False))
        assert_close(evaluate(G, values).ravel(), arm.rnea(q, zero, zero))
        assert_close(tau_function(q, qd, qdd), arm.rnea(q, qd, qdd))


@pytest.mark.slow
@settings(max_examples=10, deadline=None, derandomize=True)
@given(numeric_arms())
def test_random_arms_match_the_numeric_newton_euler(arm):
    check_against_reference(arm, arm.robot(), np.random.default_rng(0), states=1)


@pytest.mark.slow
def test_euler_lagrange_torques_equal_newton_euler():
    arm = NumericArm(
        [
            (0.4, np.pi / 2, 0.1, 0.0, "r"),
            (0.3, 0.2, -0.2, 0.3, "r"),
            (0.1, -np.pi / 2, 0.2, 0.0, "p"),
        ],
        "modified",
        [1.0, 2.0, 0.5],
        [(0.1, 0.2, 0.0), (-0.1, 0.0, 0.1), (0.0, 0.1, -0.2)],
        [np.diag([0.1, 0.2, 0.3]), np.diag([0.05, 0.04, 0.03]), np.diag([0.01, 0.02, 0.02])],
        (0.0, 0.0, -9.81),
    )
    robot = arm.robot()
    equations = robot.euler_lagrange_equations()
    rng = np.random.default_rng(3)
    for _ in range(2):
        q, qd, qdd = rng.uniform(-2, 2, (3, 3))
        values = state_values(robot, q, qd, qdd)
        assert_close(
            [float(e.lhs.xreplace(values).evalf()) for e in equations], arm.rnea(q, qd, qdd)
        )


def test_fully_symbolic_3r_evaluates_to_the_numeric_answer():
    a2, a3, d1 = abc.a2, abc.a3, abc.d1
    robot = Robot((0, pi / 2, d1, q1), (a2, 0, 0, q2), (a3, 0, 0, q3))
    robot.masses = None
    robot.inertia_tensors = None
    cm_symbols = [symbols(f"x_c{i} y_c{i} z_c{i}", real=True) for i in (1, 2, 3)]
    robot.cm_positions = cm_symbols
    robot.gravity = (0, 0, -g)
    model = robot.dynamic_model()
    assert not model.lhs.atoms(Float)
    numbers = {d1: 0.3, a2: 0.5, a3: 0.4, g: 9.81, abc.m1: 2.0, abc.m2: 1.5, abc.m3: 0.7}
    cms = [(0.01, -0.1, 0.02), (-0.2, 0.01, 0.03), (-0.15, 0.0, -0.02)]
    diagonals = [(0.03, 0.02, 0.01), (0.01, 0.04, 0.05), (0.02, 0.02, 0.01)]
    for (x, y, z), values in zip(cm_symbols, cms):
        numbers.update(zip((x, y, z), values))
    for i, values in enumerate(diagonals, start=1):
        numbers.update(zip(robot.I_cm(i).diagonal(), values))
    arm = NumericArm(
        [(0, np.pi / 2, 0.3, 0, "r"), (0.5, 0, 0, 0, "r"), (0.4, 0, 0, 0, "r")],
        "standard",
        [2.0, 1.5, 0.7],
        cms,
        [np.diag(d) for d in diagonals],
        (0, 0, -9.81),
    )
    q, qd, qdd = np.array([0.4, -0.9, 1.3]), np.array([0.5, 0.7, -1.1]), np.array([-0.3, 0.2, 0.8])
    values = state_values(robot, q, qd, qdd)
    lhs = Matrix(model.lhs.doit()).xreplace(numbers)
    assert_close(evaluate(lhs, values).ravel(), arm.rnea(q, qd, qdd))
    tau = robot.inverse_dynamics_function({**{k: Float(v) for k, v in numbers.items()}})
    assert_close(tau(q, qd, qdd), arm.rnea(q, qd, qdd))


def test_puma_gravity_torques_match_the_reference(puma):
    # shared/spec/reference-robots.md: holding torques, g = 9.81 along -z of the base
    G = puma.gravity_vector()
    qn, tolerance = list(ref.PUMA_QN), ref.PUBLISHED_TOLERANCE
    np.testing.assert_allclose(
        evaluate(G, state_values(puma, qn)).ravel(), ref.PUMA_GRAVITY_QN, atol=tolerance
    )
    np.testing.assert_allclose(
        evaluate(G, state_values(puma, list(ref.PUMA_QZ))).ravel(),
        ref.PUMA_GRAVITY_QZ,
        atol=tolerance,
    )
    assert G.subs(dict(zip(puma.qs, qn)))[1].evalf() == pytest.approx(
        ref.PUMA_GRAVITY_QN[1], abs=tolerance
    )


@pytest.mark.slow
def test_puma_model_matches_newton_euler_and_pinocchio(puma):
    check_against_reference(PUMA, puma, np.random.default_rng(560), states=2)
    numeric = puma.numeric()
    rng = np.random.default_rng(7)
    M, C, G = puma.inertia_matrix(), puma.coriolis_matrix(), puma.gravity_vector()
    q, qd = rng.uniform(-np.pi, np.pi, (2, 6))
    values = state_values(puma, q, qd)
    assert_close(evaluate(M, values), numeric.mass_matrix(q))
    assert_close(evaluate(C, values) @ qd, numeric.coriolis_matrix(q, qd) @ qd)
    assert_close(evaluate(G, values).ravel(), numeric.gravity(q))


def test_random_arms_match_pinocchio_including_a_rotated_base():
    rng = np.random.default_rng(11)
    base = np.eye(4)
    base[:3, :3] = [[0, -1, 0], [0, 0, -1], [1, 0, 0]]
    base[:3, 3] = [0.1, 0.2, 0.3]
    arm = NumericArm(
        [(0.3, np.pi / 2, 0.1, 0.2, "r"), (0.4, 0.3, 0.0, 0.0, "p"), (0.2, -0.5, 0.1, 0.0, "r")],
        "standard",
        [1.0, 0.7, 0.4],
        [(0.1, 0, 0.05), (0, 0.1, -0.1), (-0.1, 0.02, 0)],
        [np.diag([0.1, 0.2, 0.15]), np.diag([0.05, 0.05, 0.02]), np.diag([0.01, 0.03, 0.02])],
        (0.5, -1.0, -9.7),
        base,
    )
    robot = arm.robot()
    check_against_reference(arm, robot, rng, states=1)
    numeric = robot.numeric()
    q, qd, qdd = rng.uniform(-2, 2, (3, 3))
    tau = robot.inverse_dynamics_function()(q, qd, qdd)
    assert_close(tau, numeric.rnea(q, qd, qdd))
    values = state_values(robot, q, qd)
    assert_close(evaluate(robot.gravity_vector(), values).ravel(), numeric.gravity(q))


# ----------------------------------------------------------------------------- RNEA route
def test_inverse_dynamics_expression_equals_the_lagrangian_model(rr):
    expression = rr.inverse_dynamics_expression()
    subexpressions, tau = expression
    assert subexpressions and all(
        isinstance(pair, tuple) and len(pair) == 2 for pair in subexpressions
    )
    assert tau.shape == (2, 1)
    lagrangian_model = Matrix(rr.dynamic_model().lhs.doit())
    substituted = expression.substituted()
    rng = np.random.default_rng(4)
    for _ in range(3):
        parameters = sorted(
            (lagrangian_model.free_symbols | substituted.free_symbols) - {t}, key=str
        )
        numbers = {
            symbol: Float(x) for symbol, x in zip(parameters, rng.uniform(0.1, 2, len(parameters)))
        }
        numbers.update(state_values(rr, *rng.uniform(-2, 2, (3, 2))))
        assert_close(evaluate(substituted, numbers), evaluate(lagrangian_model, numbers))


def test_inverse_dynamics_function_batches_and_names_missing_values(rr):
    with pytest.raises(ValueError, match=r"no numerical value.*I_\{z_1z_1\}.*l_1.*l_c1.*m_1"):
        rr.inverse_dynamics_function({g: 9.81})
    numbers = {
        l1: 1.0,
        l2: 0.8,
        lc1: 0.5,
        lc2: 0.4,
        m1: 1.2,
        m2: 0.9,
        g: 9.81,
        rr.I_cm(1)[2, 2]: 0.1,
        rr.I_cm(2)[2, 2]: 0.05,
    }
    tau = rr.inverse_dynamics_function(numbers)
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-2, 2, (3, 5, 2))
    batch = tau(q, qd, qdd)
    assert batch.shape == (5, 2) and batch.dtype == np.float64
    assert_close(batch[3], tau(q[3], qd[3], qdd[3]))
    arm = NumericArm(
        [(1.0, 0, 0, 0, "r"), (0.8, 0, 0, 0, "r")],
        "standard",
        [1.2, 0.9],
        [(-0.5, 0, 0), (-0.4, 0, 0)],
        [np.diag([0, 0, 0.1]), np.diag([0, 0, 0.05])],
        (0, -9.81, 0),
    )
    assert_close(batch[0], arm.rnea(q[0], qd[0], qdd[0]))
    with pytest.raises(ValueError, match="shape"):
        tau(q[0], qd[0], qdd)
    with pytest.raises(ValueError, match=r"q has shape \(3,\)"):
        tau([0, 0, 0], [0, 0], [0, 0])


def test_symbolic_6r_inverse_dynamics_takes_seconds():
    """A fully symbolic 6R (lengths, masses, CoMs, inertias): a short straight-line program."""
    rows = [
        (getattr(abc, f"a{i}"), alpha, getattr(abc, f"d{i}"), q)
        for i, (alpha, q) in enumerate(
            zip((pi / 2, 0, -pi / 2, pi / 2, -pi / 2, 0), JOINTS), start=1
        )
    ]
    robot = Robot(*rows)
    robot.masses = None
    robot.inertia_tensors = None
    robot.cm_positions = [symbols(f"x_c{i} y_c{i} z_c{i}", real=True) for i in range(1, 7)]
    robot.gravity = (0, 0, -g)
    subexpressions, _ = robot.inverse_dynamics_expression()
    assert 100 < len(subexpressions) < 1000
    assert all(e.count_ops() < 60 for _, e in subexpressions)


# ------------------------------------------------------------------ canonical trig polynomials
def test_trig_polynomials_cancel_identities_and_keep_number_kinds():
    from sympy import Dummy, sqrt

    from moro._symbolic.trig_polynomial import TrigAlgebra

    x, y, a = Dummy("x"), Dummy("y"), symbols("a", real=True)
    algebra = TrigAlgebra([x, y])
    convert = algebra.convert
    assert not (convert(cos(x) ** 2 + sin(x) ** 2) - 1).terms
    identity = cos(x) * cos(x + y) + sin(x) * sin(x + y) - cos(y)
    assert not convert(identity).terms
    assert algebra.to_sympy(convert(2 * cos(x) ** 2)) == 1 + cos(2 * x)
    assert algebra.to_sympy(convert(a * cos(x + pi / 4))) == expand(
        sqrt(2) * a * (cos(x) - sin(x)) / 2
    )
    float_result = algebra.to_sympy(convert(0.3 * a * sin(x) ** 2))
    assert float_result.atoms(Float) and not non_integer_rationals(float_result)
    assert isinstance(convert(Float(0.5)).terms[(0, 0)], float)
    # products and derivatives agree with SymPy at random points
    p = 1.5 * a * cos(x) * sin(y) - sin(x - 2 * y) ** 2 + a**2 * cos(x + y)
    q_ = cos(2 * x) + a * sin(y) - Rational(1, 3)
    rng = np.random.default_rng(8)
    product = algebra.to_sympy(convert(p) * convert(q_))
    derivative = algebra.to_sympy(convert(p).diff_angle(0))
    for values in rng.uniform(-2, 2, (4, 3)):
        point = dict(zip((x, y, a), values))
        assert float(product.subs(point)) == pytest.approx(float((p * q_).subs(point)), rel=1e-12)
        assert float(derivative.subs(point)) == pytest.approx(
            float(p.diff(x).subs(point)), rel=1e-12
        )
