"""Per-joint armature and friction: storage, checks, the chain, and both dynamic models.

The reference answers are hand-computed one-joint cases (a pendulum with a rotor and friction)
and the rigid-body models plus the closed-form terms ``Ia qdd + Fv qd + Fc sign(qd)``.
"""

from __future__ import annotations

import numpy as np
import pytest
from sympy import Symbol

from moro import Robot, robots
from moro.abc import q1
from moro.errors import InvalidTypeError, InvalidValueError, MissingParameterError

COEFFICIENTS = ("armature", "viscous_friction", "coulomb_friction")


# ---------------------------------------------------------------------- attributes
@pytest.mark.parametrize("name", COEFFICIENTS)
def test_coefficients_are_zero_by_default_and_kept_as_given(name):
    robot = robots.planar_2r()
    assert getattr(robot, name) == [0, 0]
    setattr(robot, name, [0.5, Symbol("b", real=True)])
    assert getattr(robot, name) == [0.5, Symbol("b", real=True)]
    setattr(robot, name, None)
    prefix = {"armature": "Ia", "viscous_friction": "Fv", "coulomb_friction": "Fc"}[name]
    assert getattr(robot, name) == [Symbol(f"{prefix}_{i}", real=True) for i in (1, 2)]
    values = getattr(robot, name)
    values.append(1)  # a new list: the robot is not changed through it
    assert len(getattr(robot, name)) == 2


@pytest.mark.parametrize(
    ("name", "value", "error", "fragments"),
    [
        ("armature", [0.1, -0.2], InvalidValueError, ["armature of joint 2", ">= 0", "kg m^2"]),
        ("viscous_friction", [np.nan, 0], InvalidValueError, ["viscous friction of joint 1"]),
        ("coulomb_friction", [0, 1j], InvalidValueError, ["Coulomb friction of joint 2", "real"]),
        ("armature", [0.1], InvalidValueError, ["armature", "must equal the DOF (2), got 1"]),
        ("viscous_friction", 3.0, InvalidTypeError, ["one entry per joint"]),
        ("coulomb_friction", [0, "x"], InvalidTypeError, ["Coulomb friction of joint 2"]),
        ("armature", [True, 0], InvalidTypeError, ["armature of joint 1"]),
        ("viscous_friction", [0, float("inf")], InvalidValueError, ["joint 2", "finite"]),
    ],
)
def test_bad_coefficients_are_refused_naming_the_joint(name, value, error, fragments):
    robot = robots.planar_2r()
    with pytest.raises(error) as info:
        setattr(robot, name, value)
    for fragment in fragments:
        assert fragment in str(info.value)
    assert getattr(robot, name) == [0, 0]  # a refused value leaves the robot as it was


@pytest.mark.parametrize("name", COEFFICIENTS)
def test_setting_a_coefficient_drops_the_numeric_model(name):
    robot = robots.planar_2r()
    before = robot.numeric()
    setattr(robot, name, [0.25, 0.5])
    after = robot.numeric()
    assert after is not before
    assert [getattr(joint, name) for joint in after.chain.joints] == [0.25, 0.5]


def test_chain_fields_resolve_symbols_with_parameters():
    robot = robots.planar_2r()
    b = Symbol("b", real=True)
    robot.armature, robot.viscous_friction, robot.coulomb_friction = [b, 0.1], [0.2, 2 * b], [0, 1]
    joints = robot.numeric({b: 0.5}).chain.joints
    assert [(j.armature, j.viscous_friction, j.coulomb_friction) for j in joints] == [
        (0.5, 0.2, 0.0),
        (0.1, 1.0, 1.0),
    ]


def test_an_unresolved_coefficient_keeps_kinematics_and_blocks_dynamics():
    robot = robots.planar_2r()
    robot.masses, robot.cm_positions, robot.inertia_tensors = [1, 1], [(0, 0, 0)] * 2, None
    robot.gravity = (0, -9.81, 0)
    robot.viscous_friction = None
    numeric = robot.numeric(
        {Symbol(f"I_{{{a}_{i}{a}_{i}}}", real=True): 0.1 for a in "xyz" for i in (1, 2)}
    )
    assert numeric.fk([0.0, 0.0]).shape == (4, 4)
    with pytest.raises(InvalidValueError, match="Fv_1, Fv_2"):
        numeric.rnea([0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    assert issubclass(MissingParameterError, ValueError)


def test_a_coefficient_made_negative_by_parameters_is_refused():
    robot = robots.planar_2r()
    b = Symbol("b", real=True)
    robot.coulomb_friction = [b, 0]
    with pytest.raises(InvalidValueError, match="Coulomb friction of joint 1.*>= 0"):
        robot.numeric({b: -1.0})


def test_one_joint_robot_takes_one_coefficient():
    robot = Robot((1, 0, 0, q1))
    robot.armature = [0.3]
    assert robot.armature == [0.3]


# ---------------------------------------------------------------------- a pendulum by hand
# One revolute joint about z, link of length L along x1, point mass m at the link's middle plus
# Izz about its centre of mass, gravity -g along y0: by hand,
#   tau = (Izz + m L^2/4 + Ia) qdd + m g (L/2) cos(q) + Fv qd + Fc sign(qd).
L, MASS, IZZ, G = 0.8, 2.0, 0.05, 9.81
IA, FV, FC = 0.3, 0.7, 1.5


def pendulum(armature=IA, viscous=FV, coulomb=FC, gravity=G):
    robot = Robot((L, 0, 0, q1))
    robot.masses = [MASS]
    robot.cm_positions = [(-L / 2, 0, 0)]
    robot.inertia_tensors = [np.diag([0.0, IZZ, IZZ])]
    robot.gravity = (0, -gravity, 0)
    robot.armature, robot.viscous_friction, robot.coulomb_friction = (
        [armature],
        [viscous],
        [coulomb],
    )
    return robot


def pendulum_torque(q, qd, qdd):
    inertia = IZZ + MASS * L**2 / 4 + IA
    return inertia * qdd + MASS * G * L / 2 * np.cos(q) + FV * qd + FC * np.sign(qd)


STATES = [(0.3, 1.2, -0.4), (-1.1, -0.5, 2.0), (2.0, 0.0, 0.7)]  # qd = 0: sign(0) = 0


@pytest.mark.parametrize(("q", "qd", "qdd"), STATES)
def test_numeric_pendulum_matches_the_hand_computed_torque(q, qd, qdd):
    numeric = pendulum().numeric()
    tau = numeric.rnea([q], [qd], [qdd])
    assert tau[0] == pytest.approx(pendulum_torque(q, qd, qdd), abs=1e-12)
    assert numeric.aba([q], [qd], tau)[0] == pytest.approx(qdd, abs=1e-12)
    assert numeric.mass_matrix([q])[0, 0] == pytest.approx(IZZ + MASS * L**2 / 4 + IA)
    assert numeric.friction([qd])[0] == pytest.approx(FV * qd + FC * np.sign(qd))
    rigid = MASS * G * L / 2 * np.cos(q)  # gravity and nle stay rigid-body
    assert numeric.gravity([q])[0] == pytest.approx(rigid)
    assert numeric.nle([q], [qd])[0] == pytest.approx(rigid)


def test_numeric_batches_include_friction_on_both_batch_paths():
    numeric = pendulum().numeric()
    rng = np.random.default_rng(5)
    for n in (3, 70):  # per-row path and Pinocchio's parallel RNEA (from 64 rows)
        q, qd, qdd = (rng.uniform(-2, 2, (n, 1)) for _ in range(3))
        qd[0] = 0.0
        tau = numeric.rnea(q, qd, qdd)
        np.testing.assert_allclose(tau, pendulum_torque(q, qd, qdd), atol=1e-12)
        np.testing.assert_allclose(numeric.aba(q, qd, tau), qdd, atol=1e-12)


def test_symbolic_pendulum_matches_the_hand_computed_model():
    from sympy import cos, sign

    from moro.abc import t

    robot = pendulum()
    q, qd, qdd = q1, q1.diff(t), q1.diff(t, 2)
    inertia = IZZ + MASS * L**2 / 4 + IA
    expected = inertia * qdd + MASS * G * L / 2 * cos(q) + FV * qd + FC * sign(qd)
    assert (robot.inertia_matrix()[0, 0] - (IZZ + MASS * L**2 / 4 + IA)) == pytest.approx(0)
    model = robot.dynamic_model().lhs.doit()[0]
    values = {qdd: 0.4, qd: -1.2, q: 0.3}  # derivatives first: q1 appears inside them
    for left in (model, robot.euler_lagrange_equations()[0].lhs):
        assert float(left.subs(values)) == pytest.approx(float(expected.subs(values)))
    tau = robot.inverse_dynamics_expression().substituted()[0]
    assert float(tau.subs(values)) == pytest.approx(float(expected.subs(values)))
    function = robot.inverse_dynamics_function()
    for state in STATES:
        assert function(*(np.array([x]) for x in state))[0] == pytest.approx(
            pendulum_torque(*state)
        )
    kinetic = robot.kinetic_energy()[0].subs(values)
    assert float(kinetic) == pytest.approx(0.5 * (IZZ + MASS * L**2 / 4 + IA) * 1.2**2)


def test_simulated_spin_down_follows_the_closed_form():
    # no gravity, no Coulomb friction: (I + Ia) qdd = -Fv qd, so qd(t) = qd0 exp(-Fv t / (I + Ia))
    from moro.dynamics import simulate

    robot = pendulum(coulomb=0.0, gravity=0.0)
    times = np.linspace(0, 1, 6)
    solution = simulate(robot, (0, 1), [0.0], [3.0], t_eval=times, rtol=1e-9, atol=1e-12)
    inertia = IZZ + MASS * L**2 / 4 + IA
    np.testing.assert_allclose(solution.qd[:, 0], 3.0 * np.exp(-FV * times / inertia), rtol=1e-6)


def test_coulomb_friction_brakes_at_a_constant_rate_until_rest():
    # (I + Ia) qdd = -Fc sign(qd): from qd0 = 1 the joint decelerates at Fc / (I + Ia)
    from moro.dynamics import forward_dynamics

    robot = pendulum(viscous=0.0, gravity=0.0)
    inertia = IZZ + MASS * L**2 / 4 + IA
    assert forward_dynamics(robot, [0.0], [1.0], [0.0])[0] == pytest.approx(-FC / inertia)
    assert forward_dynamics(robot, [0.0], [-1.0], [0.0])[0] == pytest.approx(FC / inertia)
    assert forward_dynamics(robot, [0.0], [0.0], [0.2])[0] == pytest.approx(0.2 / inertia)


# ---------------------------------------------------------------------- a 6R robot
def test_puma_terms_add_to_the_rigid_body_model_in_both_halves():
    rigid, robot = robots.puma560(), robots.puma560()
    armature, viscous, coulomb = [1.1, 2.0, 0.5, 0.03, 0.03, 0.02], [1.5] * 6, [0.4] * 6
    robot.armature, robot.viscous_friction, robot.coulomb_friction = armature, viscous, coulomb
    rng = np.random.default_rng(11)
    q, qd, qdd = (rng.uniform(-1.5, 1.5, (5, 6)) for _ in range(3))
    qd[0, 2] = 0.0
    expected = rigid.numeric().rnea(q, qd, qdd) + (
        np.array(armature) * qdd + np.array(viscous) * qd + np.array(coulomb) * np.sign(qd)
    )
    numeric = robot.numeric()
    np.testing.assert_allclose(numeric.rnea(q, qd, qdd), expected, atol=1e-10)
    np.testing.assert_allclose(robot.inverse_dynamics_function()(q, qd, qdd), expected, atol=1e-9)
    np.testing.assert_allclose(
        numeric.mass_matrix(q) - rigid.numeric().mass_matrix(q),
        np.broadcast_to(np.diag(armature), (5, 6, 6)),
        atol=1e-12,
    )
    np.testing.assert_allclose(numeric.aba(q, qd, expected), qdd, atol=1e-8)
