"""Every serial arm of example-robot-data, imported as DH rows, against Pinocchio's own model.

The oracle is ``pinocchio.buildModelFromUrdf`` on the same file (model only, no meshes): the
pose of ``tip_link`` in ``base_link`` at random q must equal the DH robot's tool pose. With
the default tolerance (axes within 1e-5 count as parallel or intersecting, which absorbs files
that round pi/2 to 1.5708) the error stays below 1e-6 m; with a tight tolerance the DH model is
exact to 1e-9. Where the whole tree is the chain, RNEA (with the merged inertials) agrees too.
"""

from __future__ import annotations

import importlib.metadata

import numpy as np
import pinocchio as pin
import pytest
import sympy

from moro import Robot, robots
from moro._io.example_robot_data import (
    ROBOTS,
    example_robot,
    package_directory,
    robots_directory,
    urdf_path,
)
from moro.urdf import robot_from_urdf

# Arms whose every movable joint is on the chain, with a base_link whose z is the root's z:
# Pinocchio's RNEA of the whole file is then the DH robot's RNEA.
WHOLE_CHAIN = {"ur3", "ur5", "ur10", "ur5_gripper", "kinova", "xarm7", "double_pendulum", "double_pendulum_continuous",
               "double_pendulum_simple", "asr_twodof", "finger_edu", "borinot_flying_arm_2", "hextilt_flying_arm_5"}  # fmt: skip


def _pinocchio_configuration(model, robot: Robot, q: np.ndarray) -> np.ndarray:
    """Pinocchio's q for the DH joint values ``q`` (by joint name; continuous joints as cos, sin)."""
    configuration = pin.neutral(model)
    for value, name in zip(q, robot.joint_names):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:
            configuration[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
        else:
            configuration[joint.idx_q] = value
    return configuration


def _largest_fk_error(name: str, robot: Robot, samples: int = 10) -> float:
    entry = example_robot(name)
    model = pin.buildModelFromUrdf(str(urdf_path(name)))
    data = model.createData()
    base, tip = (model.getFrameId(link, pin.BODY) for link in (entry.base_link, entry.tip_link))
    numeric, error = robot.numeric(), 0.0
    for q in np.random.default_rng(7).uniform(-np.pi, np.pi, (samples, robot.dof)):
        pin.framesForwardKinematics(model, data, _pinocchio_configuration(model, robot, q))
        expected = data.oMf[base].actInv(data.oMf[tip]).homogeneous
        error = max(error, float(np.abs(numeric.fk(q) - expected).max()))
    return error


@pytest.mark.parametrize("name", list(ROBOTS))
def test_fk_equals_pinocchio_model_of_the_same_urdf(name):
    robot = robots.load(name)
    assert _largest_fk_error(name, robot) < 1e-6


@pytest.mark.parametrize(
    "name", ["so101", "hextilt_flying_arm_5", "kinova", "tiago_arm", "baxter_left_arm"]
)
def test_with_a_tight_tolerance_the_dh_model_is_exact(name):
    """The arms with rounded angles in their files (and a few more) at tolerance 1e-10."""
    assert _largest_fk_error(name, robot_from_urdf(name, tolerance=1e-10)) < 1e-9


@pytest.mark.parametrize("name", list(ROBOTS))
def test_joint_names_and_limits_come_from_the_file(name):
    robot = robots.load(name)
    model = pin.buildModelFromUrdf(str(urdf_path(name)))
    assert all(model.existJointName(joint) for joint in robot.joint_names)
    for k, joint_name in enumerate(robot.joint_names, start=1):
        joint = model.joints[model.getJointId(joint_name)]
        if k in robot.continuous_joints:
            assert joint.nq == 2 and robot.joint_limits[k - 1] == (-sympy.pi, sympy.pi)
        else:
            lower, upper = robot.joint_limits[k - 1]
            assert (lower, upper) == pytest.approx(
                (model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q])
            )


@pytest.mark.parametrize("name", sorted(WHOLE_CHAIN))
def test_rnea_equals_pinocchio_where_the_whole_tree_is_the_chain(name):
    robot = robots.load(name)
    model = pin.buildModelFromUrdf(str(urdf_path(name)))
    data = model.createData()
    rng = np.random.default_rng(8)
    for _ in range(3):
        q, qd, qdd = rng.uniform(-1, 1, (3, robot.dof))
        configuration = _pinocchio_configuration(model, robot, q)
        columns = [model.joints[model.getJointId(n)].idx_v for n in robot.joint_names]
        velocity, acceleration = np.zeros(model.nv), np.zeros(model.nv)
        velocity[columns], acceleration[columns] = qd, qdd
        expected = pin.rnea(model, data, configuration, velocity, acceleration)[columns]
        # the file's <dynamics damping friction>, as Pinocchio reads them (its RNEA omits them)
        expected += model.damping[columns] * qd + model.friction[columns] * np.sign(qd)
        assert np.abs(robot.numeric().rnea(q, qd, qdd) - expected).max() < 1e-6 * max(
            1, np.abs(expected).max()
        )


def test_the_files_are_found_through_the_package_metadata():
    distribution = importlib.metadata.distribution("example-robot-data")
    directory = robots_directory()
    assert directory.is_dir() and directory.name == "robots"
    assert (directory / "ur_description" / "urdf" / "ur5_robot.urdf").is_file()
    assert str(directory).startswith(str(distribution.locate_file("")))
    assert (package_directory() / "example-robot-data" / "robots") == directory
    assert all(urdf_path(name).is_file() for name in ROBOTS)


def test_a_missing_distribution_is_a_clear_import_error(monkeypatch):
    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    robots_directory.cache_clear()
    monkeypatch.setattr(importlib.metadata, "distribution", missing)
    try:
        with pytest.raises(ImportError, match="pip install example-robot-data"):
            robots_directory()
    finally:
        monkeypatch.undo()
        robots_directory.cache_clear()
    assert robots_directory().is_dir()


def test_available_lists_both_kinds():
    names = robots.available()
    assert names["catalogue"] == [
        "planar_2r",
        "puma560",
        "stanford",
        "ur5",
        "ur5e",
        "ur10",
        "panda",
    ]
    assert names["example-robot-data"] == list(ROBOTS)
    for name in names["catalogue"]:
        robot = robots.CATALOGUE[name]()
        assert isinstance(robot, Robot) and robot.numeric().dof == robot.dof


def test_load_gives_the_dh_catalogue_robot_for_the_ur5():
    robot, reference = robots.load("ur5"), robots.ur5()
    for q in np.random.default_rng(9).uniform(-np.pi, np.pi, (5, 6)):
        np.testing.assert_allclose(robot.numeric().fk(q), reference.numeric().fk(q), atol=1e-10)
    assert robot.joint_names == reference.joint_names


def test_load_of_an_unknown_name_lists_the_names():
    with pytest.raises(
        ValueError, match="'ur7' is not an example-robot-data arm; expected one of ur3, ur5"
    ):
        robots.load("ur7")
    with pytest.raises(ValueError, match="is not an example-robot-data arm"):
        robots.load(urdf_path("ur5"))  # a path is for Robot.from_urdf, not load


def test_public_urdf_path_finds_the_installed_files():
    path = robots.urdf_path("panda")
    assert path.is_file() and path.as_posix().endswith("panda_description/urdf/panda.urdf")
    with pytest.raises(ValueError):
        robots.urdf_path("no_such_robot")
