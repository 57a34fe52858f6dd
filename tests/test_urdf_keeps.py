"""URDF that keeps everything: velocity and effort limits, joint dynamics, meshes, dropped masses.

Truth comes from the files themselves (the ``<limit>`` attributes read by yourdfpy, an
independent parser), from Pinocchio's own URDF parser on the exported text, and from the round
trip URDF -> Robot -> URDF -> Robot of the example-robot-data arms (model only, no meshes
loaded: the mesh files are compared by path and placement).
"""

from __future__ import annotations

import io
import math

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from moro import Robot, robots
from moro._io.example_robot_data import urdf_path
from moro.errors import InvalidTypeError, InvalidValueError


def _yourdfpy_joints(name: str) -> dict:
    urdf = yourdfpy.URDF.load(
        str(urdf_path(name)), build_scene_graph=False, load_meshes=False, load_collision_meshes=False
    )
    return {joint.name: joint for joint in urdf.robot.joints}


def _one_joint_urdf(limit: str) -> str:
    return (
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        f'<parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" {limit}/>'
        "</joint></robot>"
    )


# ---------------------------------------------------------------------- velocity, effort limits
def test_velocity_and_effort_limits_default_to_none_and_are_set_per_joint():
    robot = robots.planar_2r(1, 1)
    assert robot.velocity_limits == [math.inf, math.inf] == robot.effort_limits
    numeric = robot.numeric()
    robot.velocity_limits = [2, np.float64(3.5)]
    robot.effort_limits = np.array([40.0, math.inf])
    assert robot.velocity_limits == [2.0, 3.5] and robot.effort_limits == [40.0, math.inf]
    assert robot.numeric() is not numeric  # the numeric model carries them: rebuilt
    model = robot.numeric().model
    np.testing.assert_array_equal(model.velocityLimit, [2.0, 3.5])
    np.testing.assert_array_equal(model.effortLimit, [40.0, math.inf])
    robot.velocity_limits = None
    assert robot.velocity_limits == [math.inf, math.inf]


@pytest.mark.parametrize(
    ("value", "error", "argument"),
    [
        ([1.0], InvalidValueError, "velocity_limits"),
        ([1.0, 0.0], InvalidValueError, "velocity_limits[1]"),
        ([-1.0, 1.0], InvalidValueError, "velocity_limits[0]"),
        ([math.nan, 1.0], InvalidValueError, "velocity_limits[0]"),
        ([1.0, "fast"], InvalidTypeError, "velocity_limits[1]"),
        (3.0, InvalidTypeError, "velocity_limits"),
    ],
)
def test_bad_velocity_limits_are_refused_naming_the_entry(value, error, argument):
    robot = robots.planar_2r(1, 1)
    with pytest.raises(error) as info:
        robot.velocity_limits = value
    assert info.value.argument == argument
    with pytest.raises(error) as info:
        robot.effort_limits = value
    assert info.value.argument == argument.replace("velocity", "effort")
    assert robot.velocity_limits == [math.inf] * 2 == robot.effort_limits  # unchanged


@pytest.mark.parametrize("name", ["ur5", "panda", "kinova", "tiago_arm", "double_pendulum"])
def test_import_keeps_the_files_velocity_and_effort_limits(name):
    robot = Robot.from_urdf(name)
    joints = _yourdfpy_joints(name)

    def stated(value):  # URDF's 0 (or nothing) is "no limit"
        return math.inf if value is None or value == 0 else value

    assert robot.velocity_limits == [stated(joints[n].limit.velocity) for n in robot.joint_names]
    assert robot.effort_limits == [stated(joints[n].limit.effort) for n in robot.joint_names]


def test_export_writes_the_limits_pinocchio_reads_and_import_reads_them_back():
    robot = robots.ur5()
    robot.velocity_limits = [3.15, 3.15, 3.15, 3.2, 3.2, math.inf]
    robot.effort_limits = [150, 150, 150, 28, 28, 28]
    text = robot.to_urdf()
    model = pin.buildModelFromXML(text)
    np.testing.assert_array_equal(model.velocityLimit, [3.15, 3.15, 3.15, 3.2, 3.2, 0.0])
    np.testing.assert_array_equal(model.effortLimit, [150, 150, 150, 28, 28, 28])
    urdf = yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=False)
    assert urdf.robot.joints[5].limit.velocity == 0.0
    back = Robot.from_urdf(text)
    assert back.velocity_limits == robot.velocity_limits
    assert back.effort_limits == [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]


def test_a_negative_velocity_limit_in_a_file_is_refused_naming_the_line():
    with pytest.raises(InvalidValueError, match=r"line 1: joint 'j' has the negative velocity"):
        Robot.from_urdf(_one_joint_urdf('velocity="-1" effort="1"'))
    robot = Robot.from_urdf(_one_joint_urdf('effort="2"'))  # no velocity: none
    assert robot.velocity_limits == [math.inf] and robot.effort_limits == [2.0]
