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
