"""moro.visualization: contract names, scene evaluation, styles, input forms and their errors.

Independent answers: the planar 2R closed form (joint i at l1 (cos q1, sin q1, 0), ...), the
symbolic model ``robot.T_i0(i)`` substituted with SymPy, and the contract's default values.
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sympy import Symbol, pi

import moro.robots
import moro.visualization as mv
from moro import Robot, rotz
from moro.abc import l1, l2, q1, q2
from moro.trajectory import joint_trajectory
from moro.visualization import FrameData, SceneData, VisualizationStyle, evaluate_robot
from moro.visualization._scene import configuration_list, split_values

SYMBOLIC_2R = Robot((l1, 0, 0, q1, "r"), (l2, 0, 0, q2, "r"))


def planar_points(a1, a2, t1, t2):
    """Frame origins of the planar 2R, closed form."""
    elbow = np.array([a1 * np.cos(t1), a1 * np.sin(t1), 0.0])
    tip = elbow + a2 * np.array([np.cos(t1 + t2), np.sin(t1 + t2), 0.0])
    return np.array([np.zeros(3), elbow, tip])


def test_contract_names():
    assert mv.__all__ == [
        "RobotVisualizer",
        "MatplotlibBackend",
        "ThreeJSBackend",
        "evaluate_robot",
        "SceneData",
        "FrameData",
        "VisualizationStyle",
        "plot_workspace",
    ]
    import moro.visualization.workspace as workspace_module

    assert workspace_module.__all__ == ["plot_workspace"]
    assert mv.plot_workspace is workspace_module.plot_workspace


def test_import_moro_loads_no_plotting_module():
    code = (
        "import sys, moro, moro.visualization\n"
        "names = ('matplotlib', 'matplotlib.pyplot', 'IPython', 'pinocchio', 'meshcat')\n"
        "heavy = [m for m in names if m in sys.modules]\n"
        "print(heavy)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "[]"


def test_robot_visualizer_needs_a_robot():
    with pytest.raises(TypeError, match="Expected a Robot instance") as error:
        mv.RobotVisualizer("x")
    assert "str" in str(error.value)
    robot = moro.robots.planar_2r()
    assert mv.RobotVisualizer(robot).robot is robot


def test_straight_2r_scene():
    scene = evaluate_robot(moro.robots.planar_2r(), {q1: 0, q2: 0})
    assert scene.dimension == 3.0
    assert len(scene.joints) == 3 and len(scene.frames) == 3
    np.testing.assert_array_equal(scene.frames[0].T, np.eye(4))
    np.testing.assert_allclose(
        np.array(scene.joints), [[0, 0, 0], [1, 0, 0], [2, 0, 0]], atol=1e-15
    )


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.floats(0.1, 3.0), st.floats(0.1, 3.0), st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi))
def test_scene_matches_closed_form(a1, a2, t1, t2):
    scene = evaluate_robot(SYMBOLIC_2R, {l1: a1, l2: a2, q1: t1, q2: t2})
    expected = planar_points(a1, a2, t1, t2)
    np.testing.assert_allclose(np.array(scene.joints), expected, atol=1e-12)
    np.testing.assert_allclose(
        scene.frames[2].rotation[:2, :2],
        [[np.cos(t1 + t2), -np.sin(t1 + t2)], [np.sin(t1 + t2), np.cos(t1 + t2)]],
        atol=1e-12,
    )
    assert scene.dimension == pytest.approx(max(1.5 * np.abs(expected).max(), 1.0))


def test_ur5_frames_equal_the_symbolic_model():
    robot = moro.robots.ur5()
    q = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4]
    scene = evaluate_robot(robot, q)
    values = dict(zip(robot.qs, q))
    for i, frame in enumerate(scene.frames):
        expected = np.array(robot.T_i0(i).subs(values).evalf(), dtype=float)
        np.testing.assert_allclose(frame.T, expected, atol=1e-9)


def test_tool_frame_is_an_extra_point():
    tool = np.eye(4)
    tool[:3, 3] = (0.0, 0.0, 0.1)
    robot = Robot((1, 0, 0, q1), (1, 0, 0, q2), tool=tool)
    scene = evaluate_robot(robot, [0, 0])
    assert len(scene.frames) == 4
    np.testing.assert_allclose(scene.joints[-1], [2, 0, 0.1], atol=1e-12)


def test_base_transform_moves_frame_zero():
    base = np.array(rotz(pi / 2).evalf(), dtype=float)
    H = np.eye(4)
    H[:3, :3] = base
    H[:3, 3] = (0.5, 0, 0)
    scene = evaluate_robot(Robot((1, 0, 0, q1), (1, 0, 0, q2), base=H), [0, 0])
    np.testing.assert_allclose(scene.frames[0].T, H, atol=1e-12)
    np.testing.assert_allclose(scene.joints[2], [0.5, 2, 0], atol=1e-12)


# ---------------------------------------------------------------------------- input forms
@pytest.mark.parametrize(
    "values",
    [
        {l1: 1.0, l2: 0.8, q1: pi / 4, q2: -pi / 6},
        {l1: 1, l2: 0.8, q1: 0.7853981633974483, q2: -0.5235987755982988},
    ],
)
def test_mapping_with_sympy_numbers(values):
    q, parameters = split_values(SYMBOLIC_2R, values)
    np.testing.assert_allclose(q, [np.pi / 4, -np.pi / 6], atol=1e-15)
    assert set(parameters) == {l1, l2}


@pytest.mark.parametrize("vector", [[0.5, 0.8], (0.5, 0.8), np.array([0.5, 0.8]), [pi / 6, 0.8]])
def test_vectors_with_parameters(vector):
    scene = evaluate_robot(SYMBOLIC_2R, vector, parameters={l1: 1.0, l2: 0.5})
    t1 = float(vector[0])
    np.testing.assert_allclose(scene.joints[1], [np.cos(t1), np.sin(t1), 0], atol=1e-12)


def test_vector_for_symbolic_lengths_names_them():
    with pytest.raises(ValueError, match="no numerical value") as error:
        evaluate_robot(SYMBOLIC_2R, [0.1, 0.2])
    assert "l_1" in str(error.value) and "l_2" in str(error.value)
    with pytest.raises(ValueError, match="no numerical value"):
        evaluate_robot(SYMBOLIC_2R, {q1: 0.1, q2: 0.2, l1: 1})


def test_missing_joint_value_names_it():
    with pytest.raises(ValueError, match="no numerical value") as error:
        evaluate_robot(moro.robots.planar_2r(), {q1: 0.1})
    assert "q_2" in str(error.value)


@pytest.mark.parametrize(
    "values, keyword",
    [
        ([0.1, 0.2, 0.3], "robot.dof"),
        ([[0.1, 0.2]], "robot.dof"),
        ([0.1, np.nan], "finite"),
        ([0.1, np.inf], "finite"),
        ([0.1, 1j], "real"),
        (np.array([0.1, 1j]), "real"),
        ({q1: 0.1, q2: np.inf}, "finite"),
    ],
)
def test_bad_vectors(values, keyword):
    with pytest.raises(ValueError, match=keyword):
        evaluate_robot(moro.robots.planar_2r(), values)


def test_bad_kinds_are_type_errors():
    with pytest.raises(TypeError):
        evaluate_robot(moro.robots.planar_2r(), "0 0")
    with pytest.raises(TypeError):
        evaluate_robot(moro.robots.planar_2r(), 0.5)
    with pytest.raises(TypeError, match="Expected a Robot instance"):
        evaluate_robot("robot", [0, 0])
    with pytest.raises(TypeError, match="Expected a Robot instance") as error:
        evaluate_robot(3, [0, 0])
    assert "argument robot, got int" in str(error.value)  # the message names the argument


def test_configuration_sequences():
    robot = moro.robots.planar_2r()
    trajectory = joint_trajectory([0, 0], [1, 2], np.linspace(0, 1, 7))
    for source in (
        trajectory,
        trajectory.q,
        trajectory.q.tolist(),
        [dict(zip(robot.qs, row)) for row in trajectory.q],
    ):
        configurations = configuration_list(robot, source)
        assert len(configurations) == 7
        np.testing.assert_allclose([q for q, _ in configurations], trajectory.q)

    class IKPath:  # like IKTrajectorySolution: a .qs list of lists
        def __init__(self):
            self.qs = [[0.0, 0.1], [0.2, 0.3]]

    assert len(configuration_list(robot, IKPath())) == 2
    with pytest.raises(ValueError, match="at least one configuration"):
        configuration_list(robot, [])
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        configuration_list(robot, np.zeros((4, 3)))
    # regression (hostile inputs): a ragged list; the message names the argument
    with pytest.raises(ValueError, match=r"num_vals_list has shape \(2,\), expected \(N, 2\)"):
        configuration_list(robot, [[0, 0], [0]])
    with pytest.raises(ValueError, match="finite"):
        configuration_list(robot, [[0, 0], [0, np.nan]])
    with pytest.raises(ValueError, match="real"):
        configuration_list(robot, np.array([[0, 0], [0, 1j]]))


# ---------------------------------------------------------------------------- data classes
def test_frame_data_copies_and_validates():
    matrix = np.eye(4)
    frame = FrameData(matrix)
    matrix[0, 3] = 5.0
    assert frame.T[0, 3] == 0.0 and frame.T.dtype == np.float64
    T = np.array(
        moro.robots.ur5().T_i0(1).subs(dict.fromkeys(moro.robots.ur5().qs, 0.3)).evalf(),
        dtype=float,
    )
    frame = FrameData(T)
    np.testing.assert_array_equal(frame.position, T[:3, 3])
    np.testing.assert_array_equal(frame.rotation, T[:3, :3])
    np.testing.assert_array_equal(np.column_stack([frame.x, frame.y, frame.z]), T[:3, :3])
    with pytest.raises(ValueError, match=r"\(4, 4\)"):
        FrameData(np.eye(3))
    assert dataclasses.is_dataclass(FrameData) and hasattr(FrameData, "__slots__")
    assert hasattr(SceneData, "__slots__") and [f.name for f in dataclasses.fields(SceneData)] == [
        "joints",
        "frames",
        "dimension",
    ]


def test_style_defaults_exactly():
    fields = [(f.name, f.default) for f in dataclasses.fields(VisualizationStyle)]
    assert fields == [
        ("show_frames", True),
        ("show_links", True),
        ("show_joints", True),
        ("show_base", True),
        ("show_grid", True),
        ("link_color", "#778877"),
        ("joint_color", "#ff1493"),
        ("base_color", "#ff00ff"),
        ("frame_scale", None),
        ("joint_size", None),
        ("base_size", None),
        ("link_linewidth", 3),
        ("show_trajectory", False),
        ("trajectory_color", "#1565c0"),
        ("trajectory_linewidth", 2),
        ("trajectory_mode", "full"),
    ]
    assert hasattr(VisualizationStyle, "__slots__")
    assert VisualizationStyle().resolved(10.0) == pytest.approx((2.0, 0.25, 0.35), rel=1e-15)
    assert VisualizationStyle().resolved(1.0) == pytest.approx((0.2, 0.1, 0.15), rel=1e-15)
    assert VisualizationStyle(frame_scale=0.5, joint_size=0.2, base_size=0.3).resolved(10.0) == (
        0.5,
        0.2,
        0.3,
    )
    with pytest.raises(ValueError, match="'full' or 'trace'"):
        VisualizationStyle(trajectory_mode="x")
    with pytest.raises(ValueError, match="joint_size"):
        VisualizationStyle(joint_size=-1)


def test_unknown_backend():
    viz = mv.RobotVisualizer(moro.robots.planar_2r())
    with pytest.raises(ValueError, match="Unknown backend") as error:
        viz.plot([0, 0], backend="vtk")
    assert "'matplotlib', 'threejs'" in str(error.value)
    with pytest.raises(ValueError, match="Unknown backend"):
        viz.animate([[0, 0]], backend="vtk")


def test_symbol_keys_other_than_robot_symbols_are_ignored_by_the_geometry():
    extra = Symbol("unused")
    scene = evaluate_robot(SYMBOLIC_2R, {l1: 1, l2: 1, q1: 0, q2: 0, extra: 3})
    assert scene.dimension == 3.0


@pytest.mark.filterwarnings("ignore:FigureCanvasAgg is non-interactive")
def test_seed_documents_visualization_lines():
    """The visualization lines of shared/seeds (planar-2r-example.md, quick-start.md) as written."""
    import matplotlib

    matplotlib.use("Agg")
    from IPython.display import HTML
    from matplotlib.figure import Figure

    # planar-2r-example.md
    from moro.visualization import RobotVisualizer

    robot = Robot(
        (l1, 0, 0, q1, "r"),
        (l2, 0, 0, q2, "r"),
    )
    values = {
        l1: 1.0,
        l2: 0.8,
        q1: pi / 4,
        q2: -pi / 6,
    }
    viz = RobotVisualizer(robot)
    fig, ax = viz.plot(
        values,
        backend="matplotlib",
    )
    import matplotlib.pyplot as plt

    plt.show()
    assert isinstance(fig, Figure) and len(ax.lines) == 1
    page = viz.plot(
        values,
        backend="threejs",
    )
    assert isinstance(page, HTML)
    second = viz.plot(
        {
            l1: 1.0,
            l2: 0.8,
            q1: pi / 2,
            q2: -pi / 3,
        },
        backend="threejs",
    )
    assert isinstance(second, HTML) and second.data != page.data
    fig, ax = viz.plot(values)
    assert isinstance(fig, Figure)
    # quick-start.md
    values = {
        l1: 1,
        l2: 1,
        q1: 0.5,
        q2: 0.8,
    }
    viz = RobotVisualizer(robot)
    fig, ax = viz.plot(values)
    np.testing.assert_allclose(
        np.column_stack(ax.lines[0].get_data_3d()), planar_points(1, 1, 0.5, 0.8), atol=1e-12
    )
    assert isinstance(viz.plot(values, backend="threejs"), HTML)
    plt.close("all")
