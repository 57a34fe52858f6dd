"""URDF that keeps everything: velocity and effort limits, joint dynamics, meshes, dropped masses.

Truth comes from the files themselves (the ``<limit>`` attributes read by yourdfpy, an
independent parser), from Pinocchio's own URDF parser on the exported text, and from the round
trip URDF -> Robot -> URDF -> Robot of the example-robot-data arms (model only, no meshes
loaded: the mesh files are compared by path and placement). Dropped-mass warnings of the arms
with fingers are expected here; one test checks them.
"""

from __future__ import annotations

import io
import math
import warnings
from collections import Counter

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy
from _round_trip import round_trip

from moro import Robot, robots
from moro._io.dh_from_axes import DEFAULT_TOLERANCE
from moro._io.example_robot_data import example_robot, urdf_path
from moro.errors import DroppedMassWarning, InvalidIndexError, InvalidTypeError, InvalidValueError
from moro.urdf import LinkMesh

pytestmark = pytest.mark.filterwarnings("ignore::moro.errors.DroppedMassWarning")


def _yourdfpy_joints(name: str) -> dict:
    urdf = yourdfpy.URDF.load(
        str(urdf_path(name)),
        build_scene_graph=False,
        load_meshes=False,
        load_collision_meshes=False,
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


# ---------------------------------------------------------------------- <dynamics>
def test_import_reads_dynamics_damping_and_friction_as_viscous_and_coulomb_friction():
    robot = Robot.from_urdf("panda")  # damping 0.003, friction 0 on every arm joint
    joints = _yourdfpy_joints("panda")
    assert [float(x) for x in robot.viscous_friction] == [
        float(joints[n].dynamics.damping) for n in robot.joint_names
    ]
    assert [float(x) for x in robot.coulomb_friction] == [0.0] * 7


def test_export_writes_dynamics_that_pinocchio_reads_and_armature_is_not_written():
    robot = robots.planar_2r(1, 1)
    robot.viscous_friction = [0.5, 0.0]
    robot.coulomb_friction = [0.0, 1.25]
    robot.armature = [0.1, 0.2]
    text = robot.to_urdf()
    model = pin.buildModelFromXML(text)
    np.testing.assert_array_equal(model.damping, [0.5, 0.0])
    np.testing.assert_array_equal(model.friction, [0.0, 1.25])
    np.testing.assert_array_equal(model.armature, [0.0, 0.0])  # no URDF tag: not written
    back = Robot.from_urdf(text)
    assert [float(x) for x in back.viscous_friction] == [0.5, 0.0]
    assert [float(x) for x in back.coulomb_friction] == [0.0, 1.25]
    assert "<dynamics" not in robots.planar_2r(1, 1).to_urdf()  # none without friction


def test_a_negative_damping_in_a_file_is_refused():
    text = _one_joint_urdf('velocity="1" effort="1"').replace(
        "</joint>", '<dynamics damping="-0.1"/></joint>'
    )
    with pytest.raises(InvalidValueError, match="negative damping"):
        Robot.from_urdf(text)


# ---------------------------------------------------------------------- meshes
@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_imported_meshes_sit_where_yourdfpy_puts_them(name):
    """Every mesh of the file (each arm's whole tree is its chain) at its world pose at q."""
    robot = Robot.from_urdf(name)
    entry = example_robot(name)
    urdf = yourdfpy.URDF.load(
        str(urdf_path(name)), build_scene_graph=True, load_meshes=False, load_collision_meshes=False
    )
    expected = []  # (kind, filename, link, origin in the link frame)
    for link in urdf.robot.links:
        for kind, elements in (("visual", link.visuals), ("collision", link.collisions)):
            for element in elements:
                if element.geometry.mesh is not None:
                    origin = element.origin if element.origin is not None else np.eye(4)
                    expected.append((kind, element.geometry.mesh.filename, link.name, origin))
    assert Counter((m.kind, m.filename) for m in robot.meshes) == Counter(e[:2] for e in expected)
    assert all(m.path is not None and m.path.endswith(m.filename[-12:]) for m in robot.meshes)
    numeric = robot.numeric()
    for q in np.random.default_rng(5).uniform(-np.pi, np.pi, (3, robot.dof)):
        urdf.update_cfg(dict(zip(robot.joint_names, q)))
        wanted = [
            (kind, filename, urdf.get_transform(link, entry.base_link) @ origin)
            for kind, filename, link, origin in expected
        ]
        for mesh in robot.meshes:  # one of the file's meshes of that name is there
            pose = numeric.fk(q, mesh.link) @ mesh.origin
            errors = [
                np.abs(pose - H).max() for k, f, H in wanted if (k, f) == (mesh.kind, mesh.filename)
            ]
            assert min(errors) < 1e-9, (mesh.filename, min(errors))


def test_fixed_children_meshes_join_their_link_and_off_chain_ones_are_left_out():
    robot = Robot.from_urdf("panda")  # the hand is fixed to link8 (link 7); fingers move
    links = {m.filename.split("/")[-1]: m.link for m in robot.meshes if m.kind == "visual"}
    assert links["hand.dae"] == 7 and links["link0.dae"] == 0 and links["link7.dae"] == 7
    assert "finger.dae" not in links


def test_export_writes_package_meshes_as_they_are_and_files_relative_to_the_output(tmp_path):
    source = tmp_path / "src"
    (source / "meshes").mkdir(parents=True)
    (source / "meshes" / "part.stl").write_bytes(b"solid never read\nendsolid\n")
    text = _one_joint_urdf('velocity="1" effort="1"').replace(
        '<link name="b"/>',
        '<link name="b"><visual><origin xyz="0.1 0 0" rpy="0 0 0.5"/><geometry>'
        '<mesh filename="meshes/part.stl" scale="0.001 0.001 0.001"/></geometry></visual>'
        '<visual><geometry><mesh filename="package://pkg/m.dae"/></geometry></visual></link>',
    )
    (source / "arm.urdf").write_text(text)
    robot = Robot.from_urdf(source / "arm.urdf")
    part, package_mesh = robot.meshes
    assert part.path == str((source / "meshes" / "part.stl").resolve())
    assert part.scale == (0.001, 0.001, 0.001) and part.link == 1
    assert package_mesh.path is None  # no package folder holds it: kept, never read
    out = tmp_path / "out" / "arm.urdf"
    out.parent.mkdir()
    written = robot.to_urdf(out)
    assert 'filename="../src/meshes/part.stl"' in written
    assert 'filename="package://pkg/m.dae"' in written
    back = Robot.from_urdf(out, package_dirs=[tmp_path])  # the mesh lies outside out/: trusted
    assert back.meshes[0].path == part.path and back.meshes[1].filename == "package://pkg/m.dae"
    np.testing.assert_allclose(
        back.numeric().fk([0.3], 1) @ back.meshes[0].origin,
        robot.numeric().fk([0.3], 1) @ part.origin,
        atol=1e-12,
    )
    assert str(part.path) in robot.to_urdf()  # text without a file: the absolute path


@pytest.mark.parametrize(
    "filename",
    ["../../../../etc/passwd", "file:///etc/passwd", "/etc/passwd", "package://etc/passwd"],
)
def test_a_mesh_outside_the_trusted_folders_is_kept_by_name_and_never_read(tmp_path, filename):
    text = _one_joint_urdf('velocity="1" effort="1"').replace(
        '<link name="b"/>',
        f'<link name="b"><visual><geometry><mesh filename="{filename}"/></geometry></visual></link>',
    )
    (tmp_path / "arm.urdf").write_text(text)
    (mesh,) = Robot.from_urdf(tmp_path / "arm.urdf").meshes
    assert mesh.filename == filename and mesh.path is None
    assert f'filename="{filename}"' in Robot.from_urdf(tmp_path / "arm.urdf").to_urdf()


def test_link_meshes_are_checked_where_they_are_set():
    robot = robots.planar_2r(1, 1)
    with pytest.raises(InvalidValueError, match="mesh origin"):
        LinkMesh(1, "visual", "a.stl", np.diag([1.0, 2.0, 1.0, 1.0]))
    with pytest.raises(InvalidValueError, match="mesh kind"):
        LinkMesh(1, "drawing", "a.stl")
    with pytest.raises(InvalidValueError, match="mesh scale"):
        LinkMesh(1, "visual", "a.stl", scale=(1.0, math.nan, 1.0))
    with pytest.raises(InvalidIndexError, match=r"meshes\[0\] is on link 3"):
        robot.meshes = [LinkMesh(3, "visual", "a.stl")]
    with pytest.raises(InvalidTypeError, match=r"meshes\[1\]"):
        robot.meshes = [LinkMesh(2, "visual", "a.stl"), "b.stl"]
    robot.meshes = [LinkMesh(2, "visual", "a.stl")]
    assert robot.numeric().chain.meshes[0].parent == 2


# ---------------------------------------------------------------------- dropped masses
def test_masses_behind_movable_joints_off_the_chain_are_named_in_a_warning():
    with pytest.warns(DroppedMassWarning, match=r"'panda_leftfinger' \(0.015 kg\), 'panda_rightf"):
        Robot.from_urdf("panda")
    with pytest.warns(DroppedMassWarning, match="'wrist_2_link'.*'wrist_3_link'") as record:
        Robot.from_urdf("ur5", tip_link="wrist_1_link")
    assert "'ee_link'" not in str(record[0].message)  # massless
    with warnings.catch_warnings():
        warnings.simplefilter("error", DroppedMassWarning)
        Robot.from_urdf("ur5")  # the whole tree
    with pytest.warns(DroppedMassWarning) as record:  # the right arm and head: on the torso
        Robot.from_urdf("baxter_left_arm")
    assert "l_gripper_l_finger" in str(record[0].message) and "right" not in str(record[0].message)


# ---------------------------------------------------------------------- round trips
def test_package_directory_is_where_example_robot_data_package_names_resolve():
    share = robots.package_directory()
    assert (share / "example-robot-data" / "robots" / example_robot("ur5").file).is_file()
    assert urdf_path("ur5") == share / "example-robot-data" / "robots" / example_robot("ur5").file


@pytest.mark.parametrize(
    ("name", "tolerance"),
    [("ur5", DEFAULT_TOLERANCE), ("panda", DEFAULT_TOLERANCE), ("kinova", DEFAULT_TOLERANCE),
     ("tiago_arm", DEFAULT_TOLERANCE), ("so101", DEFAULT_TOLERANCE),
     ("hextilt_flying_arm_5", DEFAULT_TOLERANCE), ("so101", 1e-10)],
)  # fmt: skip
def test_example_robot_data_round_trip_keeps_kinematics_dynamics_limits_and_meshes(name, tolerance):
    result = round_trip(name, samples=3, tolerance=tolerance)
    assert max(result.fk, result.jacobian, result.mass_matrix, result.rnea) < 1e-9, result
    assert result.limits_equal and result.friction_equal, result
    assert result.meshes[0] == result.meshes[1] == result.meshes_found > 0, result
    assert result.meshes_equal and result.mesh_placement < 1e-9, result


def test_fixed_children_are_merged_and_the_fingers_dropped_as_pinocchio_without_them():
    """Pinocchio's model of the Panda file with its finger links and joints cut out (the hand
    stays, fixed to link8) has the dynamics of the imported DH robot, friction included."""
    from lxml import etree

    root = etree.fromstring(urdf_path("panda").read_bytes())
    for element in list(root):
        if "finger" in (element.get("name") or ""):
            root.remove(element)
    model = pin.buildModelFromXML(etree.tostring(root).decode())
    data = model.createData()
    numeric = Robot.from_urdf("panda").numeric()
    assert model.nq == 7
    for q, qd, qdd in np.random.default_rng(9).uniform(-1, 1, (3, 3, 7)):
        expected = pin.rnea(model, data, q, qd, qdd) + model.damping * qd
        np.testing.assert_allclose(numeric.rnea(q, qd, qdd), expected, atol=1e-9)
        np.testing.assert_allclose(numeric.mass_matrix(q), pin.crba(model, data, q), atol=1e-9)
