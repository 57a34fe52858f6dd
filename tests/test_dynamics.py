"""Tests of moro.dynamics (contract section 10, plus inverse_dynamics_batch).

Independent answers: a textbook Lagrangian written here with NumPy (own DH kinematics, CoM
Jacobians ``z x (p - o)``, ``M = sum m Jv^T Jv + Jw^T R I R^T Jw``, ``C qd = Mdot qd -
1/2 d(qd^T M qd)/dq`` and ``G = dP/dq`` with complex-step derivatives, exact to rounding), the
published Puma 560 holding torques (reference-robots.md, Corke and Armstrong-Helouvry), a closed
form for a constant force on a sliding mass, energy conservation, and the symbolic
``inertia_matrix``/``coriolis_matrix``/``gravity_vector`` when the Robot provides them.
"""

from __future__ import annotations

from dataclasses import dataclass

import _reference_values as ref
import numpy as np
import pytest
import scipy.integrate
import sympy

import moro
from moro import dynamics
from moro.abc import g, l1, m1, q1, q2, q3
from moro.dynamics import (
    DynamicsSolution,
    forward_dynamics,
    inverse_dynamics,
    inverse_dynamics_batch,
    simulate,
    state_derivative,
)
from moro.robots import puma560

# --------------------------------------------------------------------------- independent model


@dataclass
class Spec:
    """A robot in numbers: rows (a, alpha, d0, theta0, type), links' mass, CoM in {i}, inertia."""

    rows: list
    masses: list
    coms: list
    inertias: list
    gravity: tuple

    def robot(self) -> moro.Robot:
        joints = (q1, q2, q3)
        rows = []
        for (a, alpha, d0, theta0, kind), q in zip(self.rows, joints):
            rows.append(
                (a, alpha, d0, q + theta0, "r") if kind == "r" else (a, alpha, q + d0, theta0, "p")
            )
        robot = moro.Robot(*rows)
        robot.masses = self.masses
        robot.cm_positions = self.coms
        robot.inertia_tensors = [np.asarray(I).tolist() for I in self.inertias]
        robot.gravity = self.gravity
        return robot


def dh_matrix(a, alpha, d, theta):
    """Standard DH ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``; works for complex ``d``, ``theta``."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    zero, one = 0 * ct, 0 * ct + 1
    return np.array(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [zero, zero + sa, zero + ca, d + zero],
            [zero, zero, zero, one],
        ]
    )


def frames(spec: Spec, q):
    """Poses of {0}..{n} in {0}."""
    T = np.eye(4, dtype=complex)
    out = [T]
    for (a, alpha, d0, theta0, kind), qi in zip(spec.rows, q):
        T = T @ (
            dh_matrix(a, alpha, d0, theta0 + qi)
            if kind == "r"
            else dh_matrix(a, alpha, d0 + qi, theta0)
        )
        out.append(T)
    return out


def centres_of_mass(spec: Spec, q):
    return [
        F[:3, :3] @ np.asarray(c, float) + F[:3, 3] for F, c in zip(frames(spec, q)[1:], spec.coms)
    ]


def mass_matrix(spec: Spec, q):
    F, n = frames(spec, q), len(q)
    M = np.zeros((n, n), dtype=complex)
    for i in range(1, n + 1):
        R, p = F[i][:3, :3], F[i][:3, :3] @ np.asarray(spec.coms[i - 1], float) + F[i][:3, 3]
        Jv, Jw = np.zeros((3, n), complex), np.zeros((3, n), complex)
        for j in range(1, i + 1):
            z, o = F[j - 1][:3, 2], F[j - 1][:3, 3]
            if spec.rows[j - 1][4] == "r":
                Jv[:, j - 1], Jw[:, j - 1] = np.cross(z, p - o), z
            else:
                Jv[:, j - 1] = z
        I = np.asarray(spec.inertias[i - 1], float)
        M += spec.masses[i - 1] * Jv.T @ Jv + Jw.T @ R @ I @ R.T @ Jw
    return M


def potential_energy(spec: Spec, q):
    gravity = np.asarray(spec.gravity, float)
    return -sum(m * gravity @ r for m, r in zip(spec.masses, centres_of_mass(spec, q)))


def lagrangian_terms(spec: Spec, q, qd):
    """``M``, ``C qd`` and ``G`` by complex-step differentiation of the Lagrangian's parts."""
    h, n = 1e-30, len(q)
    q, qd = np.asarray(q, float), np.asarray(qd, float)
    M = mass_matrix(spec, q).real
    M_dot = mass_matrix(spec, q + 1j * h * qd).imag / h
    unit = np.eye(n)
    dT = np.array([(qd @ mass_matrix(spec, q + 1j * h * unit[k]) @ qd).imag / h for k in range(n)])
    G = np.array([potential_energy(spec, q + 1j * h * unit[k]).imag / h for k in range(n)])
    return M, M_dot @ qd - 0.5 * dT, G


def energy(spec: Spec, q, qd):
    return 0.5 * qd @ mass_matrix(spec, q).real @ qd + potential_energy(spec, q).real


def inertia(a, b, c, xy=0.0, xz=0.0, yz=0.0):
    return np.array([[a, xy, xz], [xy, b, yz], [xz, yz, c]])


RP = Spec(
    rows=[(0.1, -np.pi / 2, 0.4, 0.3, "r"), (0.05, 0.0, 0.2, -0.2, "p")],
    masses=[2.0, 1.5],
    coms=[(-0.05, 0.02, 0.1), (0.01, -0.03, -0.15)],
    inertias=[
        inertia(0.03, 0.04, 0.02, 0.002, -0.001, 0.003),
        inertia(0.02, 0.02, 0.005, 0.001, 0.0, -0.002),
    ],
    gravity=(0.3, -0.2, -9.81),
)
R3 = Spec(
    rows=[
        (0.1, np.pi / 2, 0.3, 0.2, "r"),
        (0.5, 0.0, 0.05, -0.3, "r"),
        (0.4, -np.pi / 2, 0.0, 0.1, "r"),
    ],
    masses=[3.0, 2.0, 1.2],
    coms=[(-0.05, 0.1, 0.02), (-0.25, 0.01, 0.03), (-0.2, -0.02, 0.05)],
    inertias=[
        inertia(0.05, 0.04, 0.03, 0.004, 0.002, -0.001),
        inertia(0.02, 0.06, 0.05, -0.003, 0.001, 0.002),
        inertia(0.01, 0.03, 0.03, 0.001, -0.002, 0.001),
    ],
    gravity=(0.0, 0.0, -9.81),
)
SPECS = {"RP": RP, "3R": R3}


def random_states(dof, count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.uniform(-1.5, 1.5, dof)
        yield q, rng.uniform(-2, 2, dof), rng.uniform(-3, 3, dof)


def close(actual, expected, tol=1e-9):
    scale = max(1.0, float(np.max(np.abs(expected))))
    np.testing.assert_allclose(actual, expected, rtol=0, atol=tol * scale)


# --------------------------------------------------------------------------- the model


def test_all_exact():
    expected = {
        "inverse_dynamics",
        "forward_dynamics",
        "state_derivative",
        "simulate",
        "DynamicsSolution",
    }
    assert set(dynamics.__all__) == expected and len(dynamics.__all__) == 5


@pytest.mark.parametrize("name", SPECS)
def test_inverse_dynamics_equals_the_lagrangian(name):
    spec = SPECS[name]
    robot = spec.robot()
    for q, qd, qdd in random_states(robot.dof, 5, seed=1):
        M, Cqd, G = lagrangian_terms(spec, q, qd)
        tau = inverse_dynamics(robot, q, qd, qdd)
        assert tau.shape == (robot.dof,) and tau.dtype == np.float64
        close(tau, M @ qdd + Cqd + G)
        close(inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q)), G)


@pytest.mark.parametrize("name", SPECS)
def test_coriolis_only_with_zero_acceleration_and_no_gravity(name):
    spec = SPECS[name]
    weightless = Spec(spec.rows, spec.masses, spec.coms, spec.inertias, (0.0, 0.0, 0.0))
    robot = weightless.robot()
    for q, qd, _ in random_states(robot.dof, 5, seed=2):
        _, Cqd, G = lagrangian_terms(weightless, q, qd)
        assert np.abs(G).max() == 0
        assert np.abs(Cqd).max() > 1e-3  # the check is not vacuous
        close(inverse_dynamics(robot, q, qd, np.zeros_like(q)), Cqd)


@pytest.mark.parametrize("name", SPECS)
def test_forward_and_inverse_dynamics_are_inverse(name):
    spec = SPECS[name]
    robot = spec.robot()
    for q, qd, qdd in random_states(robot.dof, 5, seed=3):
        close(forward_dynamics(robot, q, qd, inverse_dynamics(robot, q, qd, qdd)), qdd)
        tau = qdd * 10  # any torque
        close(inverse_dynamics(robot, q, qd, forward_dynamics(robot, q, qd, tau)), tau)
        M, Cqd, G = lagrangian_terms(spec, q, qd)
        close(forward_dynamics(robot, q, qd, tau), np.linalg.solve(M, tau - Cqd - G))


def test_puma560_holding_torques_match_the_published_values():
    robot = puma560()
    qn = np.array(ref.PUMA_QN, dtype=float)
    zero = np.zeros(6)
    np.testing.assert_allclose(
        inverse_dynamics(robot, qn, zero, zero), ref.PUMA_GRAVITY_QN, atol=ref.PUBLISHED_TOLERANCE
    )
    np.testing.assert_allclose(
        inverse_dynamics(robot, zero, zero, zero), ref.PUMA_GRAVITY_QZ, atol=ref.PUBLISHED_TOLERANCE
    )


SYMBOLIC_METHODS = (
    "inertia_matrix",
    "coriolis_matrix",
    "gravity_vector",
    "kinetic_energy",
    "potential_energy",
)
needs_symbolic_dynamics = pytest.mark.skipif(
    not all(hasattr(moro.Robot, name) for name in SYMBOLIC_METHODS),
    reason="the symbolic dynamics of Robot (inertia_matrix, ...) is not available",
)
DIAGONAL_3R = Spec(
    R3.rows, R3.masses, R3.coms, [np.diag(np.diag(I)) for I in R3.inertias], R3.gravity
)


def substituted(robot, expressions, q, qd):
    """SymPy matrices evaluated at joint values ``q`` and velocities ``qd``."""
    values = dict(zip([v.diff(moro.abc.t) for v in robot.qs], qd)) | dict(
        zip(robot.qs, q)
    )  # derivatives first
    return [np.array(X.subs(values).evalf(), dtype=float) for X in expressions]


@needs_symbolic_dynamics
@pytest.mark.parametrize("spec", [RP, DIAGONAL_3R], ids=["RP", "3R"])
def test_inverse_dynamics_equals_the_symbolic_model_substituted(spec):
    robot = spec.robot()
    M, C, G = robot.inertia_matrix(), robot.coriolis_matrix(), robot.gravity_vector()
    for q, qd, qdd in random_states(robot.dof, 2, seed=4):
        M_, C_, G_ = substituted(robot, (M, C, G), q, qd)
        close(inverse_dynamics(robot, q, qd, qdd), M_ @ qdd + C_ @ qd + G_.ravel())
        close(inverse_dynamics(robot, q, np.zeros_like(q), np.zeros_like(q)), G_.ravel())


@needs_symbolic_dynamics
def test_coriolis_only_equals_the_symbolic_coriolis_matrix():
    robot = Spec(
        DIAGONAL_3R.rows, DIAGONAL_3R.masses, DIAGONAL_3R.coms, DIAGONAL_3R.inertias, (0, 0, 0)
    ).robot()
    C = robot.coriolis_matrix()
    for q, qd, _ in random_states(3, 2, seed=6):
        (C_,) = substituted(robot, (C,), q, qd)
        assert np.abs(C_ @ qd).max() > 1e-3
        close(inverse_dynamics(robot, q, qd, np.zeros(3)), C_ @ qd)


@needs_symbolic_dynamics
def test_simulation_conserves_the_symbolic_energy():
    robot = DIAGONAL_3R.robot()
    total = robot.kinetic_energy()[0] + robot.potential_energy()[0]
    qds = [v.diff(moro.abc.t) for v in robot.qs]
    energy_of = sympy.lambdify([*robot.qs, *qds], total, "numpy")
    sol = simulate(
        robot, (0, 1), [0.3, -0.5, 0.8], [1.0, -0.5, 0.7], method="DOP853", rtol=1e-12, atol=1e-12
    )
    energies = np.array([energy_of(*q, *qd) for q, qd in zip(sol.q, sol.qd)])
    close(energies[:3], [energy(DIAGONAL_3R, q, qd) for q, qd in zip(sol.q[:3], sol.qd[:3])])
    assert np.max(np.abs(energies - energies[0])) / abs(energies[0]) < 1e-7


# --------------------------------------------------------------------------- parameters and errors


def symbolic_1r():
    robot = moro.Robot((l1, 0, 0, q1))
    robot.masses = [m1]
    robot.cm_positions = [(-l1 / 2, 0, 0)]
    robot.inertia_tensors = [sympy.diag(0, 0, m1 * l1**2 / 12)]
    robot.gravity = (0, -g, 0)
    return robot


def numeric_1r():
    robot = moro.Robot((0.8, 0, 0, q1))
    robot.masses = [2.0]
    robot.cm_positions = [(-0.4, 0, 0)]
    robot.inertia_tensors = [np.diag([0, 0, 2.0 * 0.64 / 12]).tolist()]
    robot.gravity = (0, -9.81, 0)
    return robot


VALUES = {l1: 0.8, m1: 2.0, g: 9.81}


def test_symbolic_parameters_work_end_to_end():
    symbolic, numeric = symbolic_1r(), numeric_1r()
    q, qd, qdd = [0.3], [0.5], [-1.0]
    close(
        inverse_dynamics(symbolic, q, qd, qdd, parameters=VALUES),
        inverse_dynamics(numeric, q, qd, qdd),
    )
    close(
        forward_dynamics(symbolic, q, qd, [1.0], parameters=VALUES),
        forward_dynamics(numeric, q, qd, [1.0]),
    )
    close(
        state_derivative(symbolic, 0.0, [0.3, 0.5], parameters=VALUES),
        state_derivative(numeric, 0.0, [0.3, 0.5]),
    )
    a = simulate(symbolic, (0, 0.5), 0.3, parameters=VALUES)
    assert (
        symbolic.masses == [m1] and symbolic.gravity[1] == -g
    )  # parameters never mutate the robot
    b = simulate(numeric, (0, 0.5), 0.3)
    np.testing.assert_array_equal(a.t, b.t)
    close(a.q, b.q)
    close(a.qdd, b.qdd)
    # pendulum: qdd = -(m g lc cos q) / (m lc^2 + I)  with lc = l/2, I = m l^2 / 12
    expected = -(2.0 * 9.81 * 0.4 * np.cos(0.3)) / (2.0 * 0.16 + 2.0 * 0.64 / 12)
    close(forward_dynamics(numeric, [0.3], [0.0], [0.0]), [expected])


def test_missing_parameter_is_named_before_integration(monkeypatch):
    def never(*args, **kwargs):
        raise AssertionError("solve_ivp was called")

    monkeypatch.setattr(scipy.integrate, "solve_ivp", never)
    for call in (
        lambda p: simulate(symbolic_1r(), (0, 1), [0.1], parameters=p),
        lambda p: inverse_dynamics(symbolic_1r(), [0.1], [0], [0], parameters=p),
        lambda p: forward_dynamics(symbolic_1r(), [0.1], [0], [0], parameters=p),
        lambda p: state_derivative(symbolic_1r(), 0.0, [0.1, 0], parameters=p),
    ):
        for missing in (l1, m1, g):
            values = {k: v for k, v in VALUES.items() if k != missing}
            with pytest.raises(ValueError, match="no numerical value") as error:
                call(values)
            assert str(missing) in str(error.value)


def test_unset_dynamic_parameters_raise_not_defined():
    robot = moro.Robot((1, 0, 0, q1), (1, 0, 0, q2))
    with pytest.raises(ValueError, match="masses.*not defined"):
        inverse_dynamics(robot, [0, 0], [0, 0], [0, 0])
    robot.masses = [1, 1]
    robot.cm_positions = [(0, 0, 0)] * 2
    robot.inertia_tensors = [np.eye(3).tolist()] * 2
    with pytest.raises(ValueError, match="Gravity acceleration.*not defined"):
        simulate(robot, (0, 1), [0, 0])
    robot.gravity = (0, 0, 0)
    assert inverse_dynamics(robot, [0, 0], [0, 0], [0, 0]).tolist() == [0, 0]


def test_static_joint_variable_raises_time_dependent():
    x = sympy.Symbol("x")
    robot = moro.Robot((1, 0, 0, q1), (1, 0, 0, x))
    robot.masses, robot.cm_positions = [1, 1], [(0, 0, 0)] * 2
    robot.inertia_tensors, robot.gravity = [np.eye(3).tolist()] * 2, (0, 0, -9.81)
    for call in (
        lambda: inverse_dynamics(robot, [0, 0], [0, 0], [0, 0]),
        lambda: forward_dynamics(robot, [0, 0], [0, 0], [0, 0]),
        lambda: state_derivative(robot, 0.0, [0, 0, 0, 0]),
        lambda: simulate(robot, (0, 1), [0, 0]),
    ):
        with pytest.raises(ValueError, match="time-dependent") as error:
            call()
        assert "joint 2" in str(error.value)


def singular_3r():
    robot = R3.robot()
    robot.masses = [3.0, 2.0, 0]
    robot.inertia_tensors = [
        R3.inertias[0].tolist(),
        R3.inertias[1].tolist(),
        np.zeros((3, 3)).tolist(),
    ]
    return robot


def test_singular_mass_matrix_raises_linalgerror():
    robot = singular_3r()
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        forward_dynamics(robot, [0.1, 0.2, 0.3], [0, 0, 0], [0, 0, 0])
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        simulate(robot, (0, 1), [0.1, 0.2, 0.3])
    inverse_dynamics(robot, [0.1, 0.2, 0.3], [0, 0, 0], [0, 0, 0])  # inverse dynamics is fine


@pytest.mark.parametrize(
    "value, error, keyword",
    [
        (0.5, ValueError, "broadcasting is not supported"),
        ([0.1, 0.2], ValueError, "shape"),
        ([0.1, 0.2, 0.3, 0.4], ValueError, "shape"),
        ([0.1, np.nan, 0.3], ValueError, "finite"),
        (np.array([0.1, np.inf, 0.3]), ValueError, "finite"),
        ([0.1, 1j, 0.3], ValueError, "real"),
        (np.zeros((2, 3)), ValueError, r"\(3,\)"),
        ("abc", TypeError, "string"),
        ([[0.1, 0.2], [0.3]], ValueError, "real numbers"),
    ],
)
def test_state_vector_validation(value, error, keyword):
    robot = R3.robot()
    with pytest.raises(error, match=keyword):
        inverse_dynamics(robot, value, [0, 0, 0], [0, 0, 0])
    with pytest.raises(error, match=keyword):
        forward_dynamics(robot, [0, 0, 0], [0, 0, 0], value)
    with pytest.raises(error, match=keyword):
        simulate(robot, (0, 1), value)


def test_state_vector_forms_accepted():
    robot = R3.robot()
    q = [0.1, 0.2, 0.3]
    expected = inverse_dynamics(robot, np.array(q), np.zeros(3), np.zeros(3))
    for form in (
        tuple(q),
        np.array(q, dtype=object),
        sympy.Matrix(q),
        sympy.Matrix([q]),
        np.array([1, 2, 3]) / 10,
    ):
        close(inverse_dynamics(robot, form, [0, 0, 0], (0, 0, 0)), expected)
    one = numeric_1r()  # a scalar is a state vector when dof == 1
    close(inverse_dynamics(one, 0.3, 0.0, 1), inverse_dynamics(one, [0.3], [0.0], [1.0]))


def test_robot_argument_forms():
    robot = R3.robot()
    q = np.array([0.1, 0.2, 0.3])
    close(inverse_dynamics(robot.numeric(), q, q, q), inverse_dynamics(robot, q, q, q))
    with pytest.raises(TypeError, match="str"):
        inverse_dynamics("robot", q, q, q)


def test_inverse_dynamics_batch_equals_rows():
    robot = R3.robot()
    rng = np.random.default_rng(5)
    q, qd, qdd = (rng.uniform(-1, 1, (100, 3)) for _ in range(3))  # >= 64 rows: Pinocchio's threads
    tau = inverse_dynamics_batch(robot, q, qd, qdd)
    assert tau.shape == (100, 3)
    close(tau, np.array([inverse_dynamics(robot, *row) for row in zip(q, qd, qdd)]), 1e-12)
    close(inverse_dynamics_batch(robot, q[:5], qd[:5], qdd[:5]), tau[:5], 1e-12)
    with pytest.raises(ValueError, match="identical shapes"):
        inverse_dynamics_batch(robot, q, qd[:5], qdd)
    with pytest.raises(ValueError, match="identical shapes"):
        inverse_dynamics_batch(robot, q[0], qd[0], qdd[0])


# --------------------------------------------------------------------------- state derivative


def test_state_derivative_returns_velocity_and_acceleration():
    robot = R3.robot()
    q, qd = np.array([0.1, -0.2, 0.4]), np.array([0.5, 0.1, -0.3])
    tau = np.array([1.0, -2.0, 0.5])
    derivative = state_derivative(robot, 0.0, np.concatenate((q, qd)), tau)
    assert derivative.shape == (6,) and derivative.dtype == np.float64
    close(derivative, np.concatenate((qd, forward_dynamics(robot, q, qd, tau))))
    close(
        state_derivative(robot, 1, list(np.concatenate((q, qd)))),
        np.concatenate((qd, forward_dynamics(robot, q, qd, [0, 0, 0]))),
    )
    seen = []

    def controller(t, q_, qd_):
        seen.append((type(t), type(q_), q_.shape, qd_.shape))
        return -q_ - qd_

    close(
        state_derivative(robot, 2.0, np.concatenate((q, qd)), controller),
        np.concatenate((qd, forward_dynamics(robot, q, qd, -q - qd))),
    )
    assert seen == [(float, np.ndarray, (3,), (3,))]


def test_state_derivative_validation():
    robot = R3.robot()
    state = np.zeros(6)
    for t in (True, np.nan, np.inf, "0", None):
        with pytest.raises((ValueError, TypeError), match="t"):
            state_derivative(robot, t, state)
    for bad in (np.zeros(5), np.zeros((2, 3)), np.zeros((6, 1)), 0.0):
        with pytest.raises(ValueError, match=r"\(6,\)"):
            state_derivative(robot, 0.0, bad)
    with pytest.raises(ValueError, match="finite"):
        state_derivative(robot, 0.0, [0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="tau"):
        state_derivative(robot, 0.0, state, lambda t, q, qd: [1.0, 2.0])
    with pytest.raises(ValueError, match="broadcasting"):
        state_derivative(robot, 0.0, state, lambda t, q, qd: 1.0)
    with pytest.raises(ValueError, match="finite"):
        state_derivative(robot, 0.0, state, lambda t, q, qd: [1.0, np.nan, 0])
    with pytest.raises(ValueError, match="broadcasting"):
        state_derivative(robot, 0.0, state, 2.0)


def failing_controller(t, q, qd):
    raise RuntimeError("controller failed")


def test_controller_exceptions_propagate_unchanged():
    robot = R3.robot()
    with pytest.raises(RuntimeError, match="^controller failed$"):
        state_derivative(robot, 0.0, np.zeros(6), failing_controller)
    with pytest.raises(RuntimeError, match="^controller failed$"):
        simulate(robot, (0, 1), [0, 0, 0], tau=failing_controller)


# --------------------------------------------------------------------------- simulation


def slider(mass=2.0):
    """One prismatic joint along z of {0} carrying ``mass``, gravity -9.81 along z."""
    robot = moro.Robot((0, 0, q1, 0, "p"))
    robot.masses = [mass]
    robot.cm_positions = [(0, 0, 0)]
    robot.inertia_tensors = [np.eye(3).tolist()]
    robot.gravity = (0, 0, -9.81)
    return robot


def test_constant_force_on_a_slider_matches_the_closed_form():
    t = np.linspace(0, 2, 21)
    sol = simulate(slider(2.0), (0, 2), [0.5], [1.0], tau=[30.0], t_eval=t)
    a = 30.0 / 2.0 - 9.81
    assert sol.success and sol.q.shape == (21, 1) and sol.q.dtype == np.float64
    np.testing.assert_array_equal(sol.t, t)
    close(sol.q[:, 0], 0.5 + 1.0 * t + 0.5 * a * t**2)
    close(sol.qd[:, 0], 1.0 + a * t)
    close(sol.qdd[:, 0], np.full(21, a))
    assert (
        repr(sol)
        == "DynamicsSolution(samples=21, dof=1, duration=2.0, success=True, method='RK45')"
    )


def test_qdd_is_recomputed_from_the_model_at_every_sample():
    robot = R3.robot()

    def controller(t, q, qd):
        return np.array([np.sin(3 * t), -2.0 * qd[1], 1.0 - q[2]])

    sol = simulate(robot, (0, 0.5), [0.1, 0.2, 0.3], [0, 0.5, 0], tau=controller, method="DOP853")
    assert sol.samples > 2 and sol.qdd.shape == sol.q.shape
    for k in range(sol.samples):
        tau = controller(sol.t[k], sol.q[k], sol.qd[k])
        np.testing.assert_array_equal(sol.qdd[k], forward_dynamics(robot, sol.q[k], sol.qd[k], tau))
    assert sol.t[0] == 0 and sol.t[-1] == 0.5 and sol.duration == 0.5 and sol.dof == 3
    rest = simulate(robot, (0, 0.1), [0.1, 0.2, 0.3])  # qd0=None is rest
    np.testing.assert_array_equal(rest.qd[0], np.zeros(3))


def test_unforced_frictionless_motion_conserves_energy():
    robot = R3.robot()
    q0, qd0 = np.array([0.3, -0.5, 0.8]), np.array([1.0, -0.5, 0.7])
    sol = simulate(robot, (0, 1), q0, qd0, method="DOP853", rtol=1e-12, atol=1e-12)
    assert sol.success and sol.samples > 10
    energies = np.array([energy(R3, q, qd) for q, qd in zip(sol.q, sol.qd)])
    drift = np.max(np.abs(energies - energies[0])) / abs(energies[0])
    assert drift < 1e-7
    assert np.ptp(sol.q[:, 1]) > 0.1  # it did move


def test_solver_options_are_passed_only_when_given(monkeypatch):
    calls = []
    real = scipy.integrate.solve_ivp

    def spy(*args, **kwargs):
        calls.append(kwargs)
        return real(*args, **kwargs)

    monkeypatch.setattr(scipy.integrate, "solve_ivp", spy)
    robot = R3.robot()
    simulate(robot, (0, 0.1), [0, 0, 0])
    assert not {"rtol", "atol", "max_step"} & calls[-1].keys()
    assert calls[-1]["method"] == "RK45"
    simulate(robot, (0, 0.1), [0, 0, 0], rtol=1e-6)
    assert calls[-1]["rtol"] == 1e-6 and not {"atol", "max_step"} & calls[-1].keys()
    simulate(robot, (0, 0.1), [0, 0, 0], method="LSODA", atol=1e-8, max_step=0.01)
    assert calls[-1]["atol"] == 1e-8 and calls[-1]["max_step"] == 0.01 and "rtol" not in calls[-1]
    assert calls[-1]["method"] == "LSODA"


def test_failed_integration_returns_partial_history():
    robot = slider(1.0)

    def blow_up(t, q, qd):  # qdd = 1 + qd^2: qd = tan(t) escapes to infinity at t = pi/2
        return [1.0 + 9.81 + qd[0] ** 2]

    sol = simulate(robot, (0, 3), [0.0], tau=blow_up)
    assert sol.success is False and sol.message
    assert 1.0 < sol.t[-1] < np.pi / 2 + 1e-6
    assert sol.q.shape == sol.qd.shape == sol.qdd.shape == (sol.samples, 1)
    assert "success=False" in repr(sol)
    early = simulate(robot, (0, 3), [0.0], tau=blow_up, t_eval=[2.0, 3.0])  # no t_eval time reached
    assert early.success is False and early.samples == 1 and early.t[0] == 0.0


def test_simulate_argument_validation():
    robot = R3.robot()
    q0 = [0, 0, 0]
    for span in ((1, 1), (1, 0), (0, np.inf), (0,), "ab", None):
        with pytest.raises(ValueError, match="t_span"):
            simulate(robot, span, q0)
    for t_eval in ([0.5, 0.2], [0.0, 0.0, 1.0], [-0.1, 0.5], [0.5, 1.5], []):
        with pytest.raises(ValueError, match="t_eval"):
            simulate(robot, (0, 1), q0, t_eval=t_eval)
    for method in ("", "  ", None, 3):
        with pytest.raises(ValueError, match="method"):
            simulate(robot, (0, 1), q0, method=method)
    with pytest.raises(ValueError, match="method"):
        simulate(robot, (0, 1), q0, method="Euler")  # SciPy's own message names it
    for name in ("rtol", "atol", "max_step"):
        for bad in (0, -1e-3, np.nan, "x", True):
            with pytest.raises(ValueError, match=name):
                simulate(robot, (0, 1), q0, **{name: bad})
    with pytest.raises(ValueError, match="qd0"):
        simulate(robot, (0, 1), q0, [0, 0])
    with pytest.raises(ValueError, match="tau"):
        simulate(robot, (0, 1), q0, tau=[1, 2])
    with pytest.raises(ValueError, match="broadcasting"):
        simulate(robot, (0, 1), q0, 0.0)


def test_dynamics_solution_dataclass():
    t = np.linspace(0, 1, 11)
    q = np.zeros((11, 3))
    sol = DynamicsSolution(t, q, q, q, True, "ok", "RK45")
    assert (
        repr(sol)
        == "DynamicsSolution(samples=11, dof=3, duration=1.0, success=True, method='RK45')"
    )
    assert (sol.samples, sol.dof, sol.duration) == (11, 3, 1.0) and type(sol.duration) is float
    sol.message = "changed"  # mutable
    assert sol.message == "changed"
    single = DynamicsSolution([0.5], [[1.0]], [[0.0]], [[0.0]], False, "stopped", "LSODA")
    assert (
        repr(single)
        == "DynamicsSolution(samples=1, dof=1, duration=0.0, success=False, method='LSODA')"
    )
    with pytest.raises(ValueError, match="identical shapes"):
        DynamicsSolution(t, q, np.zeros((11, 2)), q, True, "", "RK45")
    with pytest.raises(ValueError, match="identical shapes"):
        DynamicsSolution(t, np.zeros(11), np.zeros(11), np.zeros(11), True, "", "RK45")
    with pytest.raises(ValueError, match="one row per time sample"):
        DynamicsSolution(t[:5], q, q, q, True, "", "RK45")
    with pytest.raises(ValueError, match="strictly increasing"):
        DynamicsSolution(t[::-1], q, q, q, True, "", "RK45")
    with pytest.raises(ValueError, match="at least 1 sample"):
        DynamicsSolution([], np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), True, "", "RK45")


def test_argument_errors_are_moro_errors_naming_the_argument():
    from moro.errors import InvalidTypeError, InvalidValueError, MoroError

    robot = R3.robot()
    with pytest.raises(InvalidValueError) as error:
        inverse_dynamics(robot, [0.1, 0.2], [0, 0, 0], [0, 0, 0])
    assert error.value.argument == "q" and isinstance(error.value, MoroError)
    with pytest.raises(InvalidTypeError) as error:
        forward_dynamics(robot, [0, 0, 0], "abc", [0, 0, 0])
    assert error.value.argument == "qd"
    with pytest.raises(InvalidValueError) as error:
        simulate(robot, (0, 1), [0, 0, 0], rtol=-1.0)
    assert error.value.argument == "rtol"
    with pytest.raises(InvalidTypeError) as error:
        state_derivative(robot, "0", np.zeros(6))
    assert error.value.argument == "t"


# --------------------------------------------------------------------------- budgets and hostile inputs


def test_a_wrong_tau_signature_is_named():
    """Hostile inputs: ``tau=lambda t: 0`` failed with "takes 1 positional argument but 3 were
    given" from deep inside the integration."""
    from moro.errors import InvalidTypeError

    robot = R3.robot()
    for tau in (lambda t: 0, lambda t, q: 0, lambda t, q, qd, extra: 0):
        with pytest.raises(InvalidTypeError, match=r"tau\(t, q, qd\)") as error:
            simulate(robot, (0, 1), [0, 0, 0], tau=tau)
        assert error.value.argument == "tau" and "three arguments" in str(error.value)
        with pytest.raises(InvalidTypeError, match=r"tau\(t, q, qd\)"):
            state_derivative(robot, 0.0, np.zeros(6), tau)
    flexible = simulate(robot, (0, 0.1), [0, 0, 0], tau=lambda *args, **kwargs: [0, 0, 0])
    assert flexible.success
    assert simulate(slider(), (0, 0.1), [0.0], tau=max).success  # no signature: called as it is


def test_tau_gets_copies_of_q_and_qd():
    """Hostile inputs: a ``tau`` that changed its ``q``/``qd`` arguments in place changed the
    integration."""
    robot = R3.robot()
    q0, qd0 = [0.1, 0.2, 0.3], [0.0, 0.5, 0.0]

    def controller(t, q, qd):
        return np.array([np.sin(3 * t), -2.0 * qd[1], 1.0 - q[2]])

    def vandal(t, q, qd):
        tau = controller(t, q, qd)
        q[:], qd[:] = 1e3, -1e3  # changes its own copies only
        return tau

    options = {"t_eval": np.linspace(0, 0.5, 6), "method": "DOP853"}
    expected = simulate(robot, (0, 0.5), q0, qd0, tau=controller, **options)
    changed = simulate(robot, (0, 0.5), q0, qd0, tau=vandal, **options)
    for name in ("t", "q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(changed, name), getattr(expected, name))
    state = np.array(q0 + qd0)
    np.testing.assert_array_equal(
        state_derivative(robot, 0.2, state, vandal), state_derivative(robot, 0.2, state, controller)
    )
    assert state.tolist() == q0 + qd0


def test_an_unknown_method_lists_scipys_names():
    robot = R3.robot()
    with pytest.raises(ValueError) as error:
        simulate(robot, (0, 1), [0, 0, 0], method="Euler")
    message = str(error.value)
    assert error.value.argument == "method" and "'Euler'" in message
    assert all(f"'{name}'" in message for name in dynamics.SCIPY_METHODS)
    assert "<class" not in message  # not SciPy's dict of classes
    assert set(dynamics.SCIPY_METHODS) == set(scipy.integrate._ivp.ivp.METHODS)
    for method in dynamics.SCIPY_METHODS:
        assert simulate(robot, (0, 0.05), [0, 0, 0], method=method).success


def test_an_overflowing_initial_state_says_so():
    """Hostile inputs: ``[1e200, 0], [1e200, 0]`` said "q must be finite, got [nan, nan]"."""
    from moro.errors import InvalidValueError

    robot = RP.robot()
    with pytest.raises(InvalidValueError, match="overflowed") as error:
        simulate(robot, (0, 1), [1e200, 0], [1e200, 0])
    assert "q0" in error.value.argument and "must be finite" not in str(error.value)


def test_an_overflow_while_integrating_stops_it():
    robot = slider(0.1)

    def kick(t, q, qd):  # qdd = 1e308 / 0.1 overflows once t > 0.5
        return [1e308 if t > 0.5 else 0.0]

    sol = simulate(robot, (0, 1), [0.0], tau=kick)
    assert sol.success is False and "overflowed" in sol.message
    assert 0 < sol.t[-1] <= 0.5 + 1e-9 and sol.samples >= 2
    assert np.isfinite(sol.q).all() and np.isfinite(sol.qdd).all()
    np.testing.assert_allclose(sol.q[:, 0], -9.81 / 2 * sol.t**2, rtol=1e-9, atol=1e-12)
    samples = np.linspace(0, 1, 11)
    sampled = simulate(robot, (0, 1), [0.0], tau=kick, t_eval=samples)
    assert sampled.success is False and "overflowed" in sampled.message
    np.testing.assert_array_equal(sampled.t, samples[samples <= sol.t[-1]])  # no step history
    np.testing.assert_allclose(sampled.q[:, 0], -9.81 / 2 * sampled.t**2, rtol=1e-9, atol=1e-12)


def test_max_steps_bounds_the_integration():
    """Hostile inputs: ``max_step=1e-12`` over 1 s ran unbounded."""
    from moro.errors import InvalidTypeError, InvalidValueError

    robot = R3.robot()
    assert dynamics.DEFAULT_MAX_STEPS == 1_000_000
    with pytest.raises(InvalidValueError, match="max_steps") as error:
        simulate(robot, (0, 1), [0, 0, 0], max_step=1e-12)
    assert error.value.argument == "max_step" and "1e+12" in str(error.value)
    with pytest.raises(InvalidValueError, match="max_steps"):
        simulate(robot, (0, 1), [0, 0, 0], max_step=0.01, max_steps=99)
    assert simulate(robot, (0, 1), [0, 0, 0], max_step=0.01, max_steps=200).success
    for bad in (0, -5):
        with pytest.raises(InvalidValueError, match="max_steps"):
            simulate(robot, (0, 1), [0, 0, 0], max_steps=bad)
    for bad in (2.5, "10", True):
        with pytest.raises(InvalidTypeError, match="max_steps"):
            simulate(robot, (0, 1), [0, 0, 0], max_steps=bad)
    q0, qd0 = [0.3, -0.5, 0.8], [1.0, -0.5, 0.7]
    full = simulate(robot, (0, 1), q0, qd0, rtol=1e-9, atol=1e-9)
    assert full.success and full.samples > 12
    cut = simulate(robot, (0, 1), q0, qd0, rtol=1e-9, atol=1e-9, max_steps=10)
    assert cut.success is False and "max_steps = 10" in cut.message
    assert cut.samples == 12  # the start and 11 steps: the count passed 10
    np.testing.assert_array_equal(cut.t, full.t[:12])
    np.testing.assert_array_equal(cut.q, full.q[:12])
    samples = np.linspace(0, 1, 101)
    sampled = simulate(robot, (0, 1), q0, qd0, rtol=1e-9, atol=1e-9, max_steps=10, t_eval=samples)
    assert sampled.success is False and sampled.t[-1] <= cut.t[-1]
    np.testing.assert_array_equal(sampled.t, samples[: sampled.samples])
