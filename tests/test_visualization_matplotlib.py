"""Matplotlib backend, animations, save() and plot_workspace, headless (Agg).

Independent answers: the planar 2R closed form for the drawn points, and the contract's
counts (one link polyline, dof joint markers plus the base, three quivers of dof+1 arrows).
"""

from __future__ import annotations

import gc
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.animation import FuncAnimation
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d import Axes3D
from PIL import Image
from sympy import pi

import moro.robots
from moro import Robot
from moro.abc import l1, l2, q1, q2
from moro.trajectory import joint_trajectory
from moro.visualization import (
    MatplotlibBackend,
    RobotVisualizer,
    VisualizationStyle,
    evaluate_robot,
    plot_workspace,
)
from moro.workspace import sample_workspace

SYMBOLIC_2R = Robot((l1, 0, 0, q1, "r"), (l2, 0, 0, q2, "r"))
OUTPUT = Path(__file__).resolve().parents[1] / "test-output" / "visualization"
UR5_Q = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4]
# the tests inspect animations frame by frame instead of playing them
pytestmark = pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")
    gc.collect()  # unplayed animations warn when collected: let that happen under this filter


def closed_form(t1, t2, a1=1.0, a2=0.8):
    elbow = np.array([a1 * np.cos(t1), a1 * np.sin(t1), 0.0])
    return np.array(
        [np.zeros(3), elbow, elbow + a2 * np.array([np.cos(t1 + t2), np.sin(t1 + t2), 0.0])]
    )


def scatter_points(collection) -> np.ndarray:
    return np.column_stack([np.asarray(c, float) for c in collection._offsets3d])


def by_label(ax, label):
    return [c for c in ax.collections if c.get_label() == label]


@pytest.mark.parametrize(
    "values",
    [
        {l1: 1.0, l2: 0.8, q1: pi / 4, q2: -pi / 6},
        [np.pi / 4, -np.pi / 6],
        np.array([np.pi / 4, -np.pi / 6]),
    ],
)
def test_plot_artists(values):
    viz = RobotVisualizer(SYMBOLIC_2R)
    fig, ax = viz.plot(values, parameters={l1: 1.0, l2: 0.8})
    assert isinstance(fig, Figure) and isinstance(ax, Axes3D)
    expected = closed_form(np.pi / 4, -np.pi / 6)
    (line,) = ax.lines
    np.testing.assert_allclose(np.column_stack(line.get_data_3d()), expected, atol=1e-12)
    assert matplotlib.colors.to_hex(line.get_color()) == "#778877" and line.get_linewidth() == 3
    (joints,) = by_label(ax, "joints")
    np.testing.assert_allclose(scatter_points(joints), expected[1:], atol=1e-12)
    (base,) = by_label(ax, "base")
    np.testing.assert_allclose(scatter_points(base), expected[:1], atol=1e-12)
    assert matplotlib.colors.to_hex(base.get_facecolor()[0]) == "#ff00ff"
    quivers = [c for c in ax.collections if type(c).__name__ == "Line3DCollection"]
    assert len(quivers) == 3
    dimension = max(1.5 * np.abs(expected).max(), 1.0)
    scene = evaluate_robot(SYMBOLIC_2R, {l1: 1.0, l2: 0.8, q1: pi / 4, q2: -pi / 6})
    for axis, quiver in enumerate(quivers):
        shafts = np.array(quiver._segments3d)[:3]  # the first dof + 1 segments are the shafts
        tips = {tuple(np.round(p, 9)) for p in shafts.reshape(-1, 3)}
        for frame in scene.frames:
            assert tuple(np.round(frame.position + dimension / 5 * frame.T[:3, axis], 9)) in tips
    for limits in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim()):
        assert limits == pytest.approx((-dimension, dimension))
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("X", "Y", "Z")
    assert (ax.elev, ax.azim) == (30, 30)


def test_style_switches():
    viz = RobotVisualizer(moro.robots.planar_2r())
    style = VisualizationStyle(
        show_links=False, show_frames=False, show_base=False, show_grid=False
    )
    _, ax = viz.plot([0.1, 0.2], style=style, view_init=(10, -60))
    assert len(ax.lines) == 0 and len(ax.collections) == 1 and by_label(ax, "joints")
    assert ax._draw_grid is False
    assert (ax.elev, ax.azim) == (10, -60)
    _, ax = viz.plot(
        [0.1, 0.2],
        style=VisualizationStyle(show_joints=False, link_color="#123456", link_linewidth=7),
    )
    assert (
        not by_label(ax, "joints")
        and matplotlib.colors.to_hex(ax.lines[0].get_color()) == "#123456"
    )
    assert ax.lines[0].get_linewidth() == 7


def test_render_into_given_axes_and_bad_kwargs():
    scene = evaluate_robot(moro.robots.ur5(), [0.1] * 6)
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    returned_fig, returned_ax = MatplotlibBackend.render(scene, ax=ax)
    assert returned_fig is fig and returned_ax is ax and len(ax.lines) == 1
    with pytest.raises(ValueError, match="3-D"):
        MatplotlibBackend.render(scene, ax=plt.figure().add_subplot())
    with pytest.raises(TypeError):
        RobotVisualizer(moro.robots.ur5()).plot([0.1] * 6, colour="red")


def test_animation_frames_and_trajectory():
    robot = moro.robots.planar_2r()
    trajectory = joint_trajectory([0, 0], [np.pi / 2, -np.pi / 2], np.linspace(0, 1, 12))
    viz = RobotVisualizer(robot)

    class Simulation:  # stands in for a DynamicsSolution: an object with a (N, dof) .q
        q = trajectory.q

    sources = [
        trajectory,
        trajectory.q,
        Simulation(),
        [dict(zip(robot.qs, row)) for row in trajectory.q],
    ]
    for source in sources:
        animation = viz.animate(source, interval=50)
        assert isinstance(animation, FuncAnimation)
        assert len(list(animation.new_frame_seq())) == 12 and animation._interval == 50
    full = viz.animate(trajectory, style=VisualizationStyle(show_trajectory=True))
    trace = viz.animate(
        trajectory, style=VisualizationStyle(show_trajectory=True, trajectory_mode="trace")
    )
    tips = np.array([closed_form(a, b, 1, 1)[-1] for a, b in trajectory.q])
    for k in (0, 5, 11):
        lines = full._func(k)
        assert len(lines) == 2
        np.testing.assert_allclose(np.column_stack(lines[1].get_data_3d()), tips, atol=1e-12)
        np.testing.assert_allclose(
            np.column_stack(lines[0].get_data_3d()), closed_form(*trajectory.q[k], 1, 1), atol=1e-12
        )
        lines = trace._func(k)
        np.testing.assert_allclose(
            np.column_stack(lines[1].get_data_3d()), tips[: k + 1], atol=1e-12
        )
        assert trace._fig.axes[0].get_xlim() == pytest.approx((-3, 3))
    assert len(viz.animate(trajectory)._func(3)) == 1


def test_animation_limits_cover_every_scene():
    robot = Robot((1, 0, 0, q1), (1, 0, q2, 0, "p"))
    animation = RobotVisualizer(robot).animate([[0, 0], [0, 3]])
    animation._func(0)
    assert animation._fig.axes[0].get_zlim() == pytest.approx((-4.5, 4.5))


def test_animation_errors():
    viz = RobotVisualizer(moro.robots.planar_2r())
    with pytest.raises(ValueError, match="at least one configuration"):
        viz.animate([])
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        viz.animate(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="finite"):
        viz.animate(np.array([[0, 0], [np.nan, 0]]))
    with pytest.raises(ValueError, match="at least one scene"):
        MatplotlibBackend.animate([])
    with pytest.raises(ValueError, match="no numerical value"):
        RobotVisualizer(SYMBOLIC_2R).animate([[0, 0], [1, 1]])
    assert (
        len(
            list(
                RobotVisualizer(SYMBOLIC_2R)
                .animate([[0, 0], [1, 1]], parameters={l1: 1, l2: 1})
                .new_frame_seq()
            )
        )
        == 2
    )


def test_save_picture_and_gif(tmp_path):
    OUTPUT.mkdir(parents=True, exist_ok=True)
    png = RobotVisualizer(moro.robots.ur5()).save(
        OUTPUT / "matplotlib_ur5.png", UR5_Q, dpi=60, view_init=(25, -60)
    )
    with Image.open(png) as image:
        assert image.format == "PNG" and image.size == (600, 480)
    viz = RobotVisualizer(moro.robots.planar_2r())
    gif = viz.save(tmp_path / "robot.gif", [[0, 0], [0.5, 0.5], [1, 1]], interval=200)
    with Image.open(gif) as image:
        assert image.format == "GIF" and image.n_frames == 3
    with pytest.raises(ValueError, match=r"\.gif or \.html"):
        viz.save(tmp_path / "robot.png", [[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="path must end in"):
        viz.save(tmp_path / "robot.txt", [0, 0])


# ---------------------------------------------------------------------------- plot_workspace
def test_plot_workspace_projections():
    planar = sample_workspace(moro.robots.planar_2r(), samples=200, seed=1)
    _, ax = plot_workspace(planar)
    assert ax.name != "3d" and (ax.get_xlabel(), ax.get_ylabel()) == ("X", "Y")
    np.testing.assert_allclose(ax.collections[0].get_offsets(), planar.points[:, :2])
    assert ax.get_aspect() == 1.0
    spatial = sample_workspace(moro.robots.ur5(), samples=200, seed=2)
    _, ax = plot_workspace(spatial, marker_size=3, alpha=0.2)
    assert ax.name == "3d" and ax.collections[0].get_alpha() == 0.2
    np.testing.assert_allclose(scatter_points(ax.collections[0]), spatial.points)
    spans = [np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())]
    assert spans == pytest.approx([spans[0]] * 3)
    _, ax = plot_workspace(spatial, projection="XZ")
    np.testing.assert_allclose(ax.collections[0].get_offsets(), spatial.points[:, [0, 2]])
    _, ax = plot_workspace(spatial, projection="yz")
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("Y", "Z")


def test_plot_workspace_errors():
    planar = sample_workspace(moro.robots.planar_2r(), samples=20, seed=1)
    with pytest.raises(TypeError, match="Workspace"):
        plot_workspace(planar.points)
    with pytest.raises(ValueError, match="projection"):
        plot_workspace(planar, projection="xyz")
    with pytest.raises(ValueError, match="3-D"):
        plot_workspace(planar, ax=plt.figure().add_subplot(projection="3d"))
    with pytest.raises(ValueError, match="3-D"):
        plot_workspace(planar, projection="3d", ax=plt.figure().add_subplot())
    for bad in ({"marker_size": 0}, {"marker_size": -1}, {"alpha": 1.5}, {"alpha": -0.1}):
        with pytest.raises(ValueError):
            plot_workspace(planar, **bad)
    ax = plt.figure().add_subplot()
    fig, returned = plot_workspace(planar, ax=ax)
    assert returned is ax and fig is ax.figure
