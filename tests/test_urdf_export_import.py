"""DH -> URDF -> DH: export, import and the round trip, checked by Pinocchio and yourdfpy.

Truth comes from outside moro: Pinocchio's own URDF parser (``buildModelFromXML``) for every
export, yourdfpy's validator, the published UR5 and Panda tables
(``shared/spec/reference-robots.md``), and the original robot for the round trips (random
robots, hypothesis, derandomized: both conventions, prismatic joints, base, tool, inertias).
"""

from __future__ import annotations

import io
import math

import _reference_values as ref
import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sympy import Matrix, pi
from sympy.physics.vector import dynamicsymbols

from moro import Robot, robots
from moro._io.example_robot_data import urdf_path
from moro.errors import InvalidFileError
from moro.urdf import robot_from_urdf

TOL = 1e-9


def _rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q @ np.diag(np.sign(np.diag(R)))
    return Q if np.linalg.det(Q) > 0 else -Q


def _transform(rng) -> Matrix:
    H = np.eye(4)
    H[:3, :3], H[:3, 3] = _rotation(rng), rng.uniform(-0.5, 0.5, 3)
    return Matrix(H)


def _pinocchio_pose(model, data, q, frame: str) -> np.ndarray:
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame)].homogeneous


def _close(x, y, tol=TOL) -> bool:
    x, y = np.asarray(x, float), np.asarray(y, float)
    return np.abs(x - y).max() <= tol * max(1.0, np.abs(y).max())


# ---------------------------------------------------------------------- export
@pytest.mark.parametrize("name", list(robots.CATALOGUE))
def test_every_catalogue_export_loads_in_pinocchio_and_yourdfpy_with_the_same_fk(name):
    robot = robots.CATALOGUE[name]()
    text = robot.to_urdf()
    assert text.startswith("<?xml") and '<robot name="moro_robot">' in text
    urdf = yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=True, load_meshes=False)
    assert urdf.validate(), urdf.errors
    model = pin.buildModelFromXML(text)
    data = model.createData()
    assert model.nq == robot.dof
    assert [model.names[k] for k in range(1, model.njoints)] == robot.joint_names
    numeric = robot.numeric()
    for q in np.random.default_rng(1).uniform(-1, 1, (5, robot.dof)):
        assert _close(_pinocchio_pose(model, data, q, "tool0"), numeric.fk(q))
    np.testing.assert_allclose(model.lowerPositionLimit, numeric.joint_limits[:, 0])
    np.testing.assert_allclose(model.upperPositionLimit, numeric.joint_limits[:, 1])
    # catalogue robots state no velocity or effort limit: URDF's "0", read back as none (inf)
    np.testing.assert_array_equal(model.velocityLimit, 0.0)
    np.testing.assert_array_equal(model.effortLimit, 0.0)
    assert Robot.from_urdf(text).velocity_limits == robot.velocity_limits == [math.inf] * robot.dof


def test_puma_export_carries_the_inertials_pinocchio_rnea_agrees():
    robot = robots.puma560()
    model = pin.buildModelFromXML(robot.to_urdf())
    data = model.createData()
    rng = np.random.default_rng(2)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-1, 1, (3, 6))
        assert _close(pin.rnea(model, data, q, qd, qdd), robot.numeric().rnea(q, qd, qdd))
    np.testing.assert_allclose(
        [model.inertias[k].mass for k in range(1, 7)], [0, 17.4, 4.8, 0.82, 0.34, 0.09]
    )


def test_export_has_cylinders_along_links_and_spheres_at_joints():
    urdf = yourdfpy.URDF.load(
        io.BytesIO(robots.ur5().to_urdf().encode()), build_scene_graph=False, load_meshes=False
    )
    link = urdf.link_map["link2"]
    kinds = [("sphere" if v.geometry.sphere else "cylinder") for v in link.visuals]
    assert kinds == ["sphere", "cylinder"] and len(link.collisions) == 2
    cylinder = link.visuals[1]
    # The cylinder runs from the joint-2 frame origin to joint 3: length 0.425 m, centred halfway.
    assert cylinder.geometry.cylinder.length == pytest.approx(0.425)
    assert urdf.link_map["tool0"].visuals == [] and "base_link" in urdf.link_map


def test_origins_are_written_exactly_also_at_gimbal_lock():
    """yourdfpy's own rpy loses up to 0.06 near pitch +-pi/2; moro writes the origins itself."""
    from moro.adapters.urdf import matrix_rpy, rpy_matrix

    rng = np.random.default_rng(0)
    for k in range(300):
        pitch = (
            rng.choice([-1, 1]) * np.pi / 2 + rng.normal() * 10.0 ** rng.uniform(-16, -2)
            if k % 2
            else rng.normal()
        )
        R = pin.rpy.rpyToMatrix(rng.normal(), pitch, rng.normal())
        np.testing.assert_allclose(rpy_matrix(*matrix_rpy(R)), R, atol=1e-15)
        np.testing.assert_allclose(
            rpy_matrix(*matrix_rpy(R)), pin.rpy.rpyToMatrix(*matrix_rpy(R)), atol=1e-15
        )
    robot = Robot(
        (0, pi / 2, 0, dynamicsymbols("q_1")),
        tool=Matrix(
            pin.SE3(pin.rpy.rpyToMatrix(0.3, np.pi / 2 - 1e-9, -0.2), np.ones(3)).homogeneous
        ),
    )
    model = pin.buildModelFromXML(robot.to_urdf())
    assert _close(
        _pinocchio_pose(model, model.createData(), np.array([0.4]), "tool0"),
        robot.numeric().fk([0.4]),
        2e-15,
    )


def test_export_writes_only_the_file_asked_for_and_returns_its_text(tmp_path):
    target = tmp_path / "arm.urdf"
    text = robots.stanford().to_urdf(target, name="stanford")
    assert target.read_text(encoding="utf-8") == text and '<robot name="stanford">' in text
    assert [p.name for p in tmp_path.iterdir()] == ["arm.urdf"]
    assert "prismatic" in text


def test_export_with_parameters_and_symbolic_geometry():
    from moro.abc import l1, l2

    robot = robots.planar_2r(l1, l2)
    with pytest.raises(ValueError, match="no numerical value"):
        robot.to_urdf()
    text = robot.to_urdf(parameters={l1: 1.0, l2: 0.8})
    model = pin.buildModelFromXML(text)
    pose = _pinocchio_pose(model, model.createData(), np.array([np.pi / 4, -np.pi / 6]), "tool0")
    expected = [
        np.cos(np.pi / 4) + 0.8 * np.cos(np.pi / 12),
        np.sin(np.pi / 4) + 0.8 * np.sin(np.pi / 12),
        0,
    ]
    np.testing.assert_allclose(pose[:3, 3], expected, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        ({"name": ""}, ValueError, "name must be a non-empty string"),
        ({"name": 3}, ValueError, "name"),
        ({"path": 3}, TypeError, "path must be a file path"),
    ],
)
def test_export_argument_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        robots.planar_2r().to_urdf(**kwargs)


def test_export_to_a_missing_directory_or_a_directory_writes_nothing(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        robots.planar_2r().to_urdf(tmp_path / "missing" / "arm.urdf")
    with pytest.raises(ValueError, match="is a directory"):
        robots.planar_2r().to_urdf(tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_joint_names_that_clash_with_link_names_are_kept():
    robot = Robot(
        (1, 0, 0, dynamicsymbols("q_1")),
        (1, 0, 0, dynamicsymbols("q_2")),
        joint_names=["link1", "tool0"],
    )
    model = pin.buildModelFromXML(robot.to_urdf())
    assert list(model.names)[1:] == ["link1", "tool0"]
    assert _close(
        _pinocchio_pose(model, model.createData(), np.zeros(2), "tool0_link"),
        robot.numeric().fk([0, 0]),
    )


# ---------------------------------------------------------------------- round trip
LENGTHS = st.one_of(st.just(0.0), st.floats(0.05, 0.8), st.floats(-0.8, -0.05))
ANGLES = st.one_of(
    st.sampled_from([0.0, np.pi / 2, -np.pi / 2, np.pi]),
    st.floats(0.15, 3.0),
    st.floats(-3.0, -0.15),
)


@st.composite
def random_robots(draw):
    """A random numeric robot: 1-5 joints, either convention, limits, base, tool, inertials."""
    dof = draw(st.integers(1, 5))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    rows = []
    for k in range(1, dof + 1):
        q, kind = dynamicsymbols(f"q_{k}"), draw(st.sampled_from("rrp"))
        a, alpha, d, theta = draw(LENGTHS), draw(ANGLES), draw(LENGTHS), draw(ANGLES)
        rows.append((a, alpha, d, q + theta, "r") if kind == "r" else (a, alpha, q + d, theta, "p"))
    robot = Robot(
        *rows,
        convention=draw(st.sampled_from(["standard", "modified"])),
        base=_transform(rng) if draw(st.booleans()) else None,
        tool=_transform(rng) if draw(st.booleans()) else None,
        joint_names=[f"j{k}_{draw(st.sampled_from('abc'))}" for k in range(1, dof + 1)],
    )
    robot.joint_limits = [tuple(sorted(rng.uniform(-2, 2, 2))) for _ in range(dof)]
    robot.masses = list(rng.uniform(0.1, 5, dof))
    robot.cm_positions = [rng.uniform(-0.3, 0.3, 3) for _ in range(dof)]
    tensors = []
    for _ in range(dof):
        R = _rotation(rng)
        tensors.append(Matrix(R @ np.diag(rng.uniform(0.05, 0.1, 3)) @ R.T))
    robot.inertia_tensors = tensors
    robot.gravity = (0, 0, -9.81)
    return robot


@settings(max_examples=35, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(random_robots(), st.sampled_from(["standard", "modified"]))
def test_dh_to_urdf_to_dh_keeps_fk_jacobian_rnea_limits_and_names(robot, convention):
    text = robot.to_urdf()
    assert yourdfpy.URDF.load(
        io.BytesIO(text.encode()), build_scene_graph=False, load_meshes=False
    ).validate()
    back = Robot.from_urdf(text, convention=convention)
    assert back.convention == convention and back.joint_types == robot.joint_types
    assert back.joint_names == robot.joint_names
    np.testing.assert_allclose(
        np.array(back.joint_limits, float), np.array(robot.joint_limits, float)
    )
    original, imported = robot.numeric(), back.numeric()
    rng = np.random.default_rng(robot.dof)
    for _ in range(4):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, robot.dof))
        assert _close(imported.fk(q), original.fk(q))
        assert _close(imported.jacobian(q), original.jacobian(q))
        assert _close(imported.rnea(q, qd, qdd), original.rnea(q, qd, qdd))
    assert _close(pin.buildModelFromXML(text).lowerPositionLimit, original.joint_limits[:, 0])


def test_urdf_to_dh_to_urdf_keeps_pinocchio_fk():
    """The other way round: a real URDF (the Panda, modified DH), exported again."""
    robot = robots.load("panda")
    again = pin.buildModelFromXML(robot.to_urdf())
    source = pin.buildModelFromUrdf(str(urdf_path("panda")))
    data_again, data_source = again.createData(), source.createData()
    for q in np.random.default_rng(3).uniform(-1, 1, (5, 7)):
        q_source = pin.neutral(source)
        q_source[:7] = q
        pin.framesForwardKinematics(source, data_source, q_source)
        expected = data_source.oMf[source.getFrameId("panda_link8")].homogeneous
        assert _close(_pinocchio_pose(again, data_again, q, "tool0"), expected)


def test_continuous_joints_are_unbounded_and_written_back_as_continuous():
    robot = robots.load("double_pendulum_continuous")
    assert robot.continuous_joints == (1, 2)
    assert robot.joint_limits == [(-pi, pi), (-pi, pi)]
    assert np.isinf(robot.numeric().joint_limits).all()
    text = robot.to_urdf()
    assert text.count('type="continuous"') == 2
    assert Robot.from_urdf(text).continuous_joints == (1, 2)
    assert pin.buildModelFromXML(text).nq == 4  # Pinocchio's (cos, sin) pairs


# ---------------------------------------------------------------------- import against published tables
def _numeric_table(robot) -> np.ndarray:
    """``(a, alpha, d, theta)`` rows with the joint variables at zero."""
    return np.array(
        [[float(x.subs(q, 0)) for x in row] for row, q in zip(robot.dh_parameters, robot.qs)]
    )


def test_ur5_urdf_gives_the_published_dh_table():
    """From frame ``base`` (the DH base) to ``tool0``; reference-robots.md, UR5 section."""
    robot = Robot.from_urdf(urdf_path("ur5"), base_link="base", tip_link="tool0")
    table = _numeric_table(robot)
    published = np.array([
        (0, np.pi / 2, 0.089159, 0), (-0.425, 0, 0, 0), (-0.39225, 0, 0, 0),
        (0, np.pi / 2, 0.10915, 0), (0, -np.pi / 2, 0.09465, 0), (0, 0, 0.0823, 0),
    ])  # fmt: skip
    np.testing.assert_allclose(
        table, published, atol=1e-10
    )  # the file rounds pi/2 to 1.57079632679
    assert robot.base == Matrix.eye(4) and robot.tool == Matrix.eye(4)
    reference = robots.ur5().numeric()
    for q in np.random.default_rng(4).uniform(-np.pi, np.pi, (10, 6)):
        assert _close(robot.numeric().fk(q), reference.fk(q), 1e-10)


def test_ur5_base_link_differs_from_the_dh_base_by_rz_pi():
    robot = Robot.from_urdf(urdf_path("ur5"), base_link="base_link", tip_link="tool0")
    assert robot.base == Matrix.eye(4)  # x0 is base_link's x: the rows differ, not the motion
    reference = robots.ur5().numeric()
    q = np.random.default_rng(5).uniform(-np.pi, np.pi, 6)
    Rz_pi = np.diag([-1.0, -1.0, 1.0, 1.0])
    assert _close(robot.numeric().fk(q), Rz_pi @ reference.fk(q), 1e-10)


def test_panda_urdf_in_modified_dh_is_the_published_table_with_the_flange_as_tool():
    robot = Robot.from_urdf("panda", convention="modified")
    np.testing.assert_allclose(_numeric_table(robot), _numeric_table(robots.panda()), atol=1e-12)
    np.testing.assert_allclose(
        np.array(robot.tool, float), np.array(robots.panda().tool, float), atol=1e-12
    )
    assert robot.joint_limits == robots.panda().joint_limits
    # The equivalent standard table of reference-robots.md gives the same flange pose.
    standard = Robot.from_urdf("panda")
    assert standard.convention == "standard"
    q_ready, _, flange = ref.PANDA_POSES["ready"]
    q = np.array(q_ready, dtype=float)
    np.testing.assert_allclose(
        standard.numeric().fk(q)[:3, 3], flange, atol=ref.PUBLISHED_TOLERANCE
    )


def test_inertials_move_into_the_dh_frames():
    """A one-link URDF with an offset, rotated inertial: the DH link frame is the tip frame."""
    text = """<robot name="one">
      <link name="base"/>
      <link name="arm"><inertial><origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
        <mass value="2.0"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
      <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/>
        <origin xyz="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="2"/></joint>
    </robot>"""
    robot = Robot.from_urdf(text)
    # Frame {1} sits at the tip (the arm link frame), {0} at the foot of the axis: d1 = 0.5.
    assert robot.dh_parameters[0][2] == pytest.approx(0.5) and robot.tool == Matrix.eye(4)
    assert float(robot.masses[0]) == 2.0
    np.testing.assert_allclose(np.array(robot.cm_positions[0], float).ravel(), [0.1, 0.2, 0.3])
    np.testing.assert_allclose(np.array(robot.inertia_tensors[0], float), np.diag([2.0, 1.0, 3.0]))
    assert robot.joint_limits == [(-1.0, 1.0)] and robot.joint_names == ["hinge"]
    assert np.array(robot.gravity, float).ravel().tolist() == [0, 0, -9.81]


def test_fixed_links_fold_into_the_moving_link_and_flipped_axes_keep_the_sign_of_q():
    text = """<robot name="flip">
      <link name="base"/><link name="a"><inertial><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
      <link name="b"><inertial><origin xyz="1 0 0"/><mass value="1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 -1"/>
        <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
      <joint name="weld" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 0.2"/></joint>
    </robot>"""
    robot = Robot.from_urdf(text)
    assert float(robot.masses[0]) == 2.0
    pose = robot.numeric().fk([0.3])  # tip b turns by -0.3 about z
    np.testing.assert_allclose(pose[:3, :3], pin.rpy.rpyToMatrix(0, 0, -0.3), atol=1e-12)
    # The merged centre of mass is halfway between the two unit masses, in frame {1} = the tip b.
    np.testing.assert_allclose(
        np.array(robot.r_cm(1).subs(robot.q(1), 0.0), float).ravel(), [0.5, 0, 0.1], atol=1e-12
    )


def _chain_urdf(*joints: tuple[str, str, str, str]) -> str:
    """A serial URDF from ``(type, origin xyz, origin rpy, axis)`` per joint."""
    links = "".join(f'<link name="l{k}"/>' for k in range(len(joints) + 1))
    body = "".join(
        f'<joint name="j{k}" type="{kind}"><parent link="l{k - 1}"/><child link="l{k}"/>'
        f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
        '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
        for k, (kind, xyz, rpy, axis) in enumerate(joints, start=1)
    )
    return f'<robot name="c">{links}{body}</robot>'


DEGENERATE = {
    # a revolute and a prismatic joint on one axis: coincident axes, a = d = 0 between them
    "coincident": _chain_urdf(("revolute", "0 0 0.3", "0 0 0", "0 0 1"), ("prismatic", "0 0 0.2", "0 0 0.4", "0 0 1"),
                              ("revolute", "0.1 0 0", "0 0 0", "0 1 0")),
    # antiparallel axes (alpha = pi) and a parallel pair offset in x (the normal through {0}: d = 0)
    "antiparallel": _chain_urdf(("revolute", "0 0 0", "0 0 0", "0 0 1"), ("revolute", "0.5 0 0.1", "0 0 0", "0 0 -1"),
                                ("revolute", "0.4 0.2 0", "0 0 0", "0 0 -1")),
    # joint 1 along x (frame {0} takes the world y as x), skew axes, a flipped tip
    "along_x": _chain_urdf(("revolute", "0 0 0.1", "0 0 0", "1 0 0"), ("revolute", "0.2 0.3 0", "0.3 0 0", "0 1 0"),
                           ("continuous", "0 0.1 0.4", "0 3.141592653589793 0", "0 0 1")),
}  # fmt: skip


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("name", list(DEGENERATE))
def test_parallel_intersecting_and_coincident_axes_give_pinocchio_fk(name, convention):
    text = DEGENERATE[name]
    robot = Robot.from_urdf(text, convention=convention)
    model = pin.buildModelFromXML(text)
    data = model.createData()
    for q in np.random.default_rng(6).uniform(-2, 2, (5, robot.dof)):
        q_model = np.concatenate(
            [[np.cos(x), np.sin(x)] if j.nq == 2 else [x] for x, j in zip(q, model.joints[1:])]
        )
        assert _close(robot.numeric().fk(q), _pinocchio_pose(model, data, q_model, f"l{robot.dof}"))
    table = _numeric_table(robot)
    if name == "coincident" and convention == "standard":
        np.testing.assert_allclose(table[0, :3], [0, 0, 0], atol=1e-12)  # a1 = alpha1 = d1 = 0
    if name == "antiparallel" and convention == "standard":
        # Parallel pairs: the normal through the previous origin (d = 0); frame {3} at the tip.
        np.testing.assert_allclose(table[:, 2], [0, 0, -0.1], atol=1e-12)
        assert abs(table[0, 1]) == pytest.approx(np.pi) and table[1, 1] == 0


# ---------------------------------------------------------------------- import errors
def _two_joint(joint_type_1="revolute", extra=""):
    return f"""<robot name="t">
      <link name="l0"/><link name="l1"/><link name="l2"/>
      <joint name="j1" type="{joint_type_1}"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/>
        <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>{extra}
    </robot>"""


@pytest.mark.parametrize(
    "text, kwargs, match",
    [
        (_two_joint("floating"), {}, "joint 'j1' is floating"),
        (_two_joint("planar"), {}, "joint 'j1' is planar"),
        (_two_joint("spherical"), {}, "joint 'j1' has the type 'spherical'"),
        (_two_joint(extra='<link name="l3"/><joint name="j3" type="fixed"><parent link="l1"/><child link="l3"/></joint>'),
         {}, r"branches below 'l0': pass tip_link= one of the tips 'l2', 'l3'"),
        (_two_joint(), {"base_link": "l2", "tip_link": "l0"}, "joint 'j2' is revolute and lies above base_link"),
        (_two_joint(), {"tip_link": "nowhere"}, "tip_link 'nowhere' is not a link"),
        (_two_joint(), {"base_link": "l1", "tip_link": "l1"}, "no movable joint between"),
        (_two_joint(extra='<link name="x"/>'), {}, "root links 'l0', 'x'"),
        (_two_joint(extra='<link name="x"/>'), {"base_link": "l0", "tip_link": "x"}, "not connected"),
        (_two_joint().replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>', 1), {}, "zero axis"),
        (_two_joint().replace('"j2" type="revolute"', '"j2" type="revolute"><mimic joint="j1"/', 1), {}, "mimics joint 'j1'"),
        (_two_joint(), {"convention": "craig"}, "convention must be 'standard' or 'modified'"),
    ],
)  # fmt: skip
def test_import_errors_name_the_culprit(text, kwargs, match):
    with pytest.raises(ValueError, match=match):
        Robot.from_urdf(text, **kwargs)


def test_mimic_joints_off_the_chain_and_branches_behind_movable_joints_are_ignored():
    robot = Robot.from_urdf(urdf_path("panda"), tip_link="panda_link8")
    assert robot.dof == 7  # the finger joints (one a mimic) are off the chain


def test_a_branching_real_urdf_lists_its_tips():
    with pytest.raises(ValueError, match="'base', 'ee_link', 'tool0'"):
        Robot.from_urdf(urdf_path("ur5"))


def test_source_errors():
    with pytest.raises(InvalidFileError, match="'no_such_robot': no such file, and not URDF text"):
        Robot.from_urdf("no_such_robot")
    with pytest.raises(TypeError, match="source must be a path"):
        Robot.from_urdf(42)
    with pytest.raises(ValueError, match="tolerance"):
        robot_from_urdf(_two_joint(), tolerance=0)


def test_bytes_and_path_sources():
    expected = Robot.from_urdf(_two_joint()).numeric().fk([0.2, 0.3])
    np.testing.assert_allclose(
        Robot.from_urdf(_two_joint().encode()).numeric().fk([0.2, 0.3]), expected
    )


# ---------------------------------------------------------------------- scale (B24)
def test_a_30000_link_chain_loads_in_linear_time():
    """Tree building is linear (one walk over the parent map): a few seconds at most, not 117 s;
    the time itself is measured by ``tests/benchmarks/bench_urdf_scale.py``."""
    links = 30_000
    parts = ['<robot name="long">', *(f'<link name="l{k}"/>' for k in range(links + 1))]
    parts.append(
        '<joint name="j0" type="revolute"><parent link="l0"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )
    parts += [
        f'<joint name="j{k}" type="fixed"><parent link="l{k}"/><child link="l{k + 1}"/>'
        '<origin xyz="0.0001 0 0"/></joint>'
        for k in range(1, links)
    ]
    robot = Robot.from_urdf("\n".join([*parts, "</robot>"]))
    assert robot.dof == 1 and robot.joint_names == ["j0"]
    pose = robot.numeric().fk([np.pi / 2])
    np.testing.assert_allclose(pose[:3, 3], [0, (links - 1) * 1e-4, 0], atol=1e-9)
