"""MJCF export, checked by MuJoCo itself against the numeric (Pinocchio) model.

Truth comes from outside the writer: MuJoCo compiles every document
(``MjModel.from_xml_string``) and computes, at random states, the pose of every DH frame and
the tool (sites, ``mj_kinematics``), the mass matrix (``mj_fullM``), inverse dynamics
(``mj_inverse``, no contacts) and forward dynamics (``mj_forward`` under ``qfrc_applied``); the
numeric model (``robot.numeric()``: ``fk``, ``mass_matrix``, ``rnea``, ``aba``) must agree to
1e-9. Random robots come from the strategy of ``test_robot_sizes``
(hypothesis, derandomized): 1-7 joints, revolute, prismatic and mixed, both DH conventions,
base and tool, physical random inertials, random gravity, limits and continuous joints.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest
from hypothesis import given
from sympy import Matrix, Symbol, symbols
from test_robot_sizes import _settings, robots

from moro import Robot
from moro import robots as catalogue
from moro._io.mjcf import MINIMUM_INERTIAL
from moro.errors import MissingParameterError

TOL = 1e-9


def _model(robot: Robot, **options) -> tuple[mujoco.MjModel, mujoco.MjData]:
    model = mujoco.MjModel.from_xml_string(robot.to_mjcf(**options))
    return model, mujoco.MjData(model)


def _site_pose(model, data, name: str) -> np.ndarray:
    site = model.site(name).id
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = data.site_xmat[site].reshape(3, 3), data.site_xpos[site]
    return H


def _unlocked(robot: Robot) -> Robot:
    """``robot`` with each locked joint (``lower == upper``) given a range: MuJoCo needs one."""
    robot.joint_limits = [(lo, lo + 1.0) if lo == hi else (lo, hi) for lo, hi in robot.joint_limits]
    return robot


def _errors(robot: Robot, rng, states: int = 3, forward: bool = True, **options) -> dict:
    """Largest differences of MuJoCo's frames, mass matrix, inverse dynamics and forward dynamics
    (relative to the largest acceleration, when above 1) from moro's."""
    model, data = _model(robot, **options)
    numeric = robot.numeric(options.get("parameters"))
    lower, upper = numeric.joint_limits.T
    lower, upper = np.maximum(lower, -np.pi), np.minimum(upper, np.pi)
    errors = dict.fromkeys(("pose", "mass matrix", "inverse dynamics", "forward dynamics"), 0.0)
    M = np.zeros((robot.dof, robot.dof))
    for _ in range(states):
        q = rng.uniform(lower, upper)
        qd, qdd = rng.uniform(-2, 2, (2, robot.dof))
        data.qpos[:], data.qvel[:], data.qacc[:] = q, qd, qdd
        mujoco.mj_inverse(model, data)  # runs kinematics and the mass matrix first
        for k in range(robot.dof + 1):
            difference = _site_pose(model, data, f"frame{k}") - numeric.fk(q, k)
            errors["pose"] = max(errors["pose"], np.abs(difference).max())
        difference = _site_pose(model, data, "tool") - numeric.fk(q)
        errors["pose"] = max(errors["pose"], np.abs(difference).max())
        mujoco.mj_fullM(model, data, M)
        difference = M - numeric.mass_matrix(q)
        errors["mass matrix"] = max(errors["mass matrix"], np.abs(difference).max())
        difference = data.qfrc_inverse - numeric.rnea(q, qd, qdd)
        errors["inverse dynamics"] = max(errors["inverse dynamics"], np.abs(difference).max())
        if not forward:  # a singular mass matrix (a massless link): no accelerations to compare
            continue
        data.qfrc_applied[:] = tau = rng.uniform(-5, 5, robot.dof)
        mujoco.mj_forward(model, data)  # the joint accelerations under the forces tau
        expected = numeric.aba(q, qd, tau)
        difference = (data.qacc - expected) / max(1.0, np.abs(expected).max())
        errors["forward dynamics"] = max(errors["forward dynamics"], np.abs(difference).max())
    return errors


# ---------------------------------------------------------------------- random robots
@_settings(40)
@given(robots(max_dof=7))
def test_mujoco_frames_mass_matrix_and_dynamics_equal_the_numeric_model(case):
    robot, rng = case
    errors = _errors(_unlocked(robot), rng)
    assert max(errors.values()) < TOL, errors


def test_the_document_has_the_joints_limits_gravity_and_inertials_of_the_robot():
    robot = catalogue.stanford()
    robot.masses = [1.0, 2.0, 3.0, 0.5, 0.4, 0.3]
    robot.cm_positions = [(0.1, 0, 0.05)] * 6
    robot.inertia_tensors = [Matrix.diag(0.02, 0.03, 0.04)] * 6
    robot.gravity = (0.5, -0.2, -9.7)
    robot.continuous_joints = [6]
    model, _ = _model(robot, name="stanford")
    assert mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, 0) == "world"
    assert [model.joint(k).name for k in range(6)] == robot.joint_names
    hinge, slide = mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE
    assert list(model.jnt_type) == [hinge if k == "r" else slide for k in robot.joint_types]
    limits = np.array(robot.numeric().joint_limits, float)
    np.testing.assert_array_equal(model.jnt_limited, [1, 1, 1, 1, 1, 0])
    np.testing.assert_array_equal(model.jnt_range[:5], limits[:5])
    np.testing.assert_array_equal(model.opt.gravity, [0.5, -0.2, -9.7])
    np.testing.assert_allclose(model.body_mass[1:], [1.0, 2.0, 3.0, 0.5, 0.4, 0.3], rtol=1e-15)
    assert model.ngeom > 0 and not model.geom_contype.any() and not model.geom_conaffinity.any()


# ---------------------------------------------------------------------- joint dynamics
@_settings(10)
@given(robots(max_dof=7))
def test_armature_and_damping_enter_mujoco_as_in_the_numeric_model(case):
    robot, rng = case
    robot = _unlocked(robot)
    armature, damping = rng.uniform(0.01, 0.5, (2, robot.dof))
    robot.armature, robot.viscous_friction = armature.tolist(), damping.tolist()
    errors = _errors(robot, rng)
    assert max(errors.values()) < TOL, errors
    model, data = _model(robot)
    np.testing.assert_array_equal(model.dof_armature, armature)
    np.testing.assert_array_equal(model.dof_damping, damping)
    data.qpos[:], data.qvel[:] = 0.1, rng.uniform(-2, 2, robot.dof)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.qfrc_passive, -damping * data.qvel, rtol=1e-15, atol=0)
    robot.armature = [0.0] * robot.dof  # MuJoCo's own mass matrix grows by the armature
    rigid, _ = _model(robot)
    M, M_rigid = np.zeros((2, robot.dof, robot.dof))
    mujoco.mj_fullM(model, data, M)
    mujoco.mj_forward(rigid, rigid_data := mujoco.MjData(rigid))
    rigid_data.qpos[:] = data.qpos
    mujoco.mj_forward(rigid, rigid_data)
    mujoco.mj_fullM(rigid, rigid_data, M_rigid)
    np.testing.assert_allclose(M - M_rigid, np.diag(armature), atol=1e-12)


def test_coulomb_friction_is_frictionloss_and_only_set_coefficients_are_written():
    robot = catalogue.planar_2r(1.0, 0.8)
    robot.coulomb_friction = [0.0, 1.5]
    robot.viscous_friction = [0.3, 0.0]
    text = robot.to_mjcf()
    joints = ET.fromstring(text).findall(".//joint")
    assert [sorted(j.attrib) for j in joints] == [
        ["axis", "damping", "name", "range", "type"],
        ["axis", "frictionloss", "name", "range", "type"],
    ]
    model = mujoco.MjModel.from_xml_string(text)
    np.testing.assert_array_equal(model.dof_frictionloss, [0.0, 1.5])
    np.testing.assert_array_equal(model.dof_damping, [0.3, 0.0])


def test_finite_effort_limits_are_the_actuator_force_range():
    robot = catalogue.planar_2r(1.0, 0.8)
    robot.effort_limits = [40.0, float("inf")]
    model, _ = _model(robot)
    np.testing.assert_array_equal(model.jnt_actfrclimited, [1, 0])
    np.testing.assert_array_equal(model.jnt_actfrcrange[0], [-40.0, 40.0])


# ---------------------------------------------------------------------- inertials MuJoCo refuses
def _planar_3r(convention: str = "standard") -> Robot:
    q1, q2, q3 = symbols("q1:4")
    return Robot((0.5, 0, 0, q1), (0.4, 0, 0, q2), (0.3, 0, 0, q3), convention=convention)


def test_massless_links_and_robots_without_masses_get_the_least_mass():
    robot = catalogue.puma560()
    robot.masses = [0, 17.4, 4.8, 0.0, 0.34, 0.0]
    robot.cm_positions = [(0, 0, 0)] * 6
    robot.inertia_tensors = [Matrix.zeros(3)] + [Matrix.diag(0.1, 0.2, 0.25)] * 5
    model, _ = _model(robot)
    masses = [MINIMUM_INERTIAL, 17.4, 4.8, MINIMUM_INERTIAL, 0.34, MINIMUM_INERTIAL]
    np.testing.assert_array_equal(model.body_mass[1:], masses)
    assert model.body_inertia[1].min() >= MINIMUM_INERTIAL * (1 - 1e-9)
    errors = _errors(robot, np.random.default_rng(5))
    assert max(errors.values()) < TOL, errors
    text = catalogue.ur5().to_mjcf()  # no dynamic parameters: kinematics only
    assert "no dynamic parameters (masses are not defined" in text
    model = mujoco.MjModel.from_xml_string(text)
    np.testing.assert_array_equal(model.body_mass[1:], MINIMUM_INERTIAL)
    np.testing.assert_array_equal(model.opt.gravity, [0, 0, -9.81])  # MuJoCo's: none given
    assert "<option" not in text and "no gravity given" in text


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_idealised_inertias_of_links_turning_about_one_axis_are_completed(convention):
    # Planar links (every axis parallel) feel only Izz: diag(0, 0, Izz) breaks the triangle
    # inequality MuJoCo demands, yet the written tensor keeps every force and torque.
    robot = _planar_3r(convention)
    robot.masses = [2.0, 1.5, 0.0]
    robot.cm_positions = [(-0.25, 0, 0), (-0.2, 0.01, 0), (0, 0, 0)]
    robot.inertia_tensors = [Matrix.diag(0, 0, 0.05), Matrix.diag(0, 0, 0.02), Matrix.zeros(3)]
    robot.gravity = (0, -9.81, 0)
    errors = _errors(robot, np.random.default_rng(1), states=5, forward=False)  # link 3 massless
    assert max(errors.values()) < TOL, errors
    model, _ = _model(robot)
    np.testing.assert_allclose(model.body_inertia[1], [0.05, 0.05, 0.05], rtol=1e-12)


def test_links_that_never_turn_get_an_isotropic_inertia_of_the_same_trace():
    d1, d2, q3 = symbols("d1 d2 q3")
    robot = Robot((0, -np.pi / 2, d1, 0, "p"), (0.1, np.pi / 2, d2, 0.3, "p"), (0.3, 0, 0, q3))
    robot.masses = [3.0, 2.0, 1.0]
    robot.cm_positions = [(0, 0.1, 0), (0.05, 0, 0), (-0.15, 0, 0.02)]
    robot.inertia_tensors = [
        Matrix.diag(0, 0, 0.3),
        Matrix.diag(0, 0.2, 0),
        Matrix.diag(0, 0, 0.01),
    ]
    robot.gravity = (0.3, -1.0, -9.81)
    errors = _errors(robot, np.random.default_rng(4), states=5)
    assert max(errors.values()) < TOL, errors
    model, _ = _model(robot)
    np.testing.assert_allclose(model.body_inertia[1:3], [[0.1] * 3, [0.2 / 3] * 3], rtol=1e-12)


def test_an_idealised_inertia_on_a_link_that_turns_about_several_axes_is_refused():
    robot = catalogue.puma560()
    robot.masses = [1.0] * 6
    robot.cm_positions = [(0, 0, 0)] * 6
    robot.inertia_tensors = [Matrix.diag(0, 0, 0.35)] + [Matrix.diag(0.1, 0.1, 0.1)] * 5
    model, _ = _model(robot)  # link 1 turns about joint 1's axis only: completed
    errors = _errors(robot, np.random.default_rng(2))
    assert max(errors.values()) < TOL, errors
    robot.inertia_tensors = [Matrix.diag(0.1, 0.1, 0.1)] * 2 + [Matrix.diag(0, 0.01, 0.3)] * 4
    with pytest.raises(ValueError, match=r"inertia tensor of link 3 .* I1 \+ I2 < I3") as info:
        robot.to_mjcf()
    assert info.value.argument == "inertia tensor of link 3"


@pytest.mark.parametrize("excess", [0.0, 1e-11])  # a flat plate: I1 + I2 = I3, or rounding above
def test_inertias_on_the_triangle_edge_load_and_keep_the_dynamics(excess):
    robot = catalogue.puma560()
    robot.inertia_tensors = [Matrix.diag(0.1, 0.2, 0.3 + excess)] * 6
    errors = _errors(robot, np.random.default_rng(7))
    assert max(errors.values()) < TOL, errors


def test_a_locked_joint_is_refused_naming_it():
    robot = catalogue.planar_2r(1.0, 0.8)
    robot.joint_limits = [(-1, 1), (0.5, 0.5)]
    with pytest.raises(ValueError, match=r"joint 2 \('joint2'\) is locked \(lower == upper == 0.5"):
        robot.to_mjcf()


# ---------------------------------------------------------------------- arguments and files
def test_symbolic_geometry_needs_parameters_and_then_matches_the_closed_form():
    from moro.abc import l1, l2

    robot = catalogue.planar_2r(l1, l2)
    with pytest.raises(MissingParameterError, match="no numerical value for l_1, l_2") as info:
        robot.to_mjcf()
    assert info.value.symbols == (l1, l2)
    model, data = _model(robot, parameters={l1: 1.0, l2: 0.8})
    data.qpos[:] = np.pi / 4, -np.pi / 6
    mujoco.mj_kinematics(model, data)
    tip = [
        np.cos(np.pi / 4) + 0.8 * np.cos(np.pi / 12),
        np.sin(np.pi / 4) + 0.8 * np.sin(np.pi / 12),
    ]
    np.testing.assert_allclose(_site_pose(model, data, "tool")[:3, 3], [*tip, 0], atol=1e-15)


def test_export_writes_only_the_file_asked_for_and_returns_its_text(tmp_path):
    target = tmp_path / "arm.xml"
    text = catalogue.stanford().to_mjcf(target, name="stanford")
    assert target.read_text(encoding="utf-8") == text and '<mujoco model="stanford">' in text
    assert [p.name for p in tmp_path.iterdir()] == ["arm.xml"]
    assert mujoco.MjModel.from_xml_path(str(target)).nq == 6


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"name": ""}, ValueError, "name must be a non-empty string"),
        ({"name": 3}, ValueError, "name must be a non-empty string, got 3"),
        ({"name": "arm\x00"}, ValueError, r"the robot is named .*U\+0000"),
        ({"path": 3}, TypeError, "path must be a file path"),
        ({"parameters": 3}, TypeError, "parameters"),
    ],
)
def test_export_argument_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        catalogue.planar_2r().to_mjcf(**kwargs)


def test_a_joint_name_xml_cannot_hold_is_refused_and_nothing_is_written(tmp_path):
    q1, q2 = symbols("q1 q2")
    robot = Robot((1, 0, 0, q1), (1, 0, 0, q2), joint_names=["shoulder", "elbow\x1b"])
    with pytest.raises(ValueError, match=r"joint 2 is named 'elbow\\x1b'.*U\+001B"):
        robot.to_mjcf(tmp_path / "arm.xml")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------- command line
def test_the_mjcf_command_writes_a_file_mujoco_reads(capsys, tmp_path):
    from moro.cli import main

    target = tmp_path / "stanford.xml"
    assert main(["mjcf", "stanford", "-o", str(target), "--name", "arm"]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out == f"wrote {target}: 6 joints, robot 'arm'\n"
    model = mujoco.MjModel.from_xml_path(str(target))
    assert model.nq == 6 and [p.name for p in tmp_path.iterdir()] == ["stanford.xml"]


def test_the_mjcf_command_prints_an_imported_urdf_arm_and_refuses_in_one_line(capsys):
    from moro.cli import main
    from moro.urdf import robot_from_urdf

    assert main(["mjcf", "erd:ur5"]) == 0
    out, _ = capsys.readouterr()
    assert out.startswith('<mujoco model="ur5">')
    model = mujoco.MjModel.from_xml_string(out)
    errors = _errors(robot_from_urdf("ur5"), np.random.default_rng(3))
    assert model.nq == 6 and max(errors.values()) < TOL, errors
    assert main(["mjcf", "puma560"]) == 1  # the published link 3 breaks I1 + I2 >= I3
    _, err = capsys.readouterr()
    assert err.startswith("moro: error: inertia tensor of link 3 has the principal moments")
    assert err.count("\n") == 1


def test_what_the_document_lacks_is_said_in_comments_that_stay_comments():
    robot = catalogue.planar_2r(1.0, 0.8)
    robot.armature = [Symbol("Ia--1"), 0]  # "--" would end an XML comment
    text = robot.to_mjcf()
    comments = [line.strip() for line in text.splitlines() if line.strip().startswith("<!--")]
    assert len(comments) == 3 and all(c.count("--") == 2 for c in comments), comments
    assert "no armature or friction written (no numerical value for Ia- -1" in comments[1]
    assert "no gravity given" in comments[2]
    assert mujoco.MjModel.from_xml_string(text).dof_armature.tolist() == [0.0, 0.0]
    robot.armature = [0.2, 0]
    assert robot.to_mjcf(parameters={}).count("<!--") == 2


# ---------------------------------------------------------------------- meshes
def _mesh_frame_in_world(model, data, geom: int) -> np.ndarray:
    """The pose of a mesh geom's file frame: MuJoCo moves the geom to the mesh's centroid."""
    G, offset = np.eye(4), np.eye(4)
    G[:3, :3], G[:3, 3] = data.geom_xmat[geom].reshape(3, 3), data.geom_xpos[geom]
    mesh = model.geom_dataid[geom]
    mujoco.mju_quat2Mat(rotation := np.zeros(9), model.mesh_quat[mesh])
    offset[:3, :3], offset[:3, 3] = rotation.reshape(3, 3), model.mesh_pos[mesh]
    return G @ np.linalg.inv(offset)


def test_meshes_mujoco_reads_are_placed_as_the_robot_says_and_the_others_noted():
    from moro.urdf import robot_from_urdf

    robot = robot_from_urdf("ur5")  # visual COLLADA meshes, collision STL meshes
    text = robot.to_mjcf()
    assert "7 of the robot's 14 mesh files are left out: not found, or not STL" in text
    model, data = _model(robot)
    collision = [m for m in robot.meshes if m.kind == "collision"]
    geoms = [g for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(geoms) == len(collision) == 7 and set(model.geom_group[geoms]) == {3}
    assert model.ngeom > 7  # the COLLADA visuals are drawn as cylinders and spheres
    data.qpos[:] = np.random.default_rng(6).uniform(-np.pi, np.pi, 6)
    mujoco.mj_kinematics(model, data)
    numeric = robot.numeric()
    for geom, mesh in zip(geoms, collision):
        expected = numeric.fk(data.qpos, mesh.link) @ mesh.origin
        assert np.abs(_mesh_frame_in_world(model, data, geom) - expected).max() < TOL


TETRAHEDRON = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def test_visual_meshes_replace_the_drawn_shapes_with_files_relative_to_the_output(tmp_path):
    from moro.urdf import LinkMesh

    (tmp_path / "meshes").mkdir()
    obj = tmp_path / "meshes" / "tetra.obj"
    obj.write_text(TETRAHEDRON)
    robot = catalogue.planar_2r(1.0, 0.8)
    origin = np.eye(4)
    origin[:3, 3] = (-0.5, 0.02, 0)
    robot.meshes = [
        LinkMesh(1, "visual", "tetra.obj", origin, (2.0, 1.0, 1.0), str(obj)),
        LinkMesh(2, "visual", "tetra.obj", np.eye(4), path=str(obj)),
    ]
    target = tmp_path / "out" / "arm.xml"
    target.parent.mkdir()
    text = robot.to_mjcf(target)
    assert 'file="../meshes/tetra.obj"' in text and "cylinder" not in text
    assert text.count("<mesh ") == 2  # one asset per file and scale
    model = mujoco.MjModel.from_xml_path(str(target))
    data = mujoco.MjData(model)
    assert list(model.geom_group) == [2, 2]
    data.qpos[:] = 0.4, -1.1
    mujoco.mj_kinematics(model, data)
    for geom, mesh in enumerate(robot.meshes):
        expected = robot.numeric().fk(data.qpos, mesh.link) @ mesh.origin
        assert np.abs(_mesh_frame_in_world(model, data, geom) - expected).max() < TOL
