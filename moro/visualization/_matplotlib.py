"""Matplotlib backend: a robot scene on 3-D axes, and animations of scenes.

Links are one polyline through the joints, joints are scatter markers (the base a square in
``base_color``), frames are red/green/blue quivers of length ``frame_scale`` (x, y, z axes).
The axes box is cubic, ``±dimension`` on x, y and z (metres). Works headless (Agg).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np

from moro._model.checks import instance
from moro.errors import InvalidTypeError, InvalidValueError
from moro.visualization._scene import (
    SceneData,
    VisualizationStyle,
    check_topology,
    checked_style,
    end_effector_path,
)

__all__ = ["MatplotlibBackend"]

_AXIS_COLORS = ("red", "green", "blue")


def _marker_area(size: float, dimension: float, ax) -> float:
    """Scatter area (points^2) of a marker ``size`` metres wide in the cube ``±dimension``.

    The projected cube edge spans about half the width of the 3-D axes at the default zoom.
    """
    width_points = ax.get_position().width * ax.figure.get_figwidth() * 72.0
    diameter = max(size / (2.0 * dimension) * 0.5 * width_points, 2.0)
    return diameter**2


class MatplotlibBackend:
    """Static methods drawing :class:`SceneData` with Matplotlib (see the module docstring)."""

    @staticmethod
    def render(
        scene_data: SceneData,
        ax: Any = None,
        figsize: tuple[float, float] = (10, 8),
        view_init: tuple[float, float] = (30, 30),
        style: VisualizationStyle | None = None,
    ) -> tuple[Any, Any]:
        """Draw ``scene_data`` on 3-D axes, cube ``±dimension`` (world frame, metres).

        Parameters
        ----------
        scene_data : SceneData
            The scene, from :func:`evaluate_robot`.
        ax : mpl_toolkits.mplot3d.Axes3D, optional
            Axes to draw on; a new figure of ``figsize`` (inches) when ``None``.
        figsize : tuple of float
            Size of the new figure, inches.
        view_init : tuple of float
            ``(elevation, azimuth)`` in degrees.
        style : VisualizationStyle, optional
            Drawing options (the default style when ``None``).

        Returns
        -------
        tuple
            ``(fig, ax)``; ``fig`` is ``ax.figure`` when ``ax`` is given.

        Raises
        ------
        TypeError
            For a ``scene_data`` that is not a ``SceneData`` or a ``style`` of the wrong kind.
        ValueError
            For 2-D axes.
        """
        scene = instance(scene_data, "scene_data", SceneData)
        style = checked_style(style)
        if ax is None:
            import matplotlib.pyplot as plt

            fig = plt.figure(figsize=figsize)
            ax = fig.add_subplot(projection="3d")
        elif getattr(ax, "name", None) != "3d":
            raise InvalidValueError(
                "ax",
                ax,
                "a 3-D Axes",
                f"ax must be a 3-D Axes (projection='3d'), got {type(ax).__name__}",
            )
        fig = ax.figure
        _draw_scene(ax, scene, style)
        _set_box(ax, scene.dimension, style)
        ax.view_init(*view_init)
        return fig, ax

    @staticmethod
    def animate(
        scene_data_list: Iterable[SceneData],
        interval: float = 100,
        figsize: tuple[float, float] = (10, 8),
        style: VisualizationStyle | None = None,
        **kwargs: Any,
    ) -> Any:
        """A ``FuncAnimation`` with one frame per scene, ``interval`` ms apart (metres, world).

        Every frame clears the axes and renders its scene; limits are fixed and cover all
        scenes. With ``style.show_trajectory`` one more line traces the end-effector: the whole
        path (``"full"``) or the path so far (``"trace"``).

        Parameters
        ----------
        scene_data_list : iterable of SceneData
            The frames, all of one topology (joints and frames counts).
        interval : float
            Milliseconds between frames.
        figsize : tuple of float
            Figure size, inches.
        style : VisualizationStyle, optional
            Drawing options (the default style when ``None``).
        **kwargs
            Passed to :meth:`render` (``view_init``); ``ax`` is not accepted.

        Returns
        -------
        matplotlib.animation.FuncAnimation

        Raises
        ------
        TypeError
            For an entry that is not a ``SceneData``, or ``ax`` in ``kwargs``.
        ValueError
            For no scenes or scenes of different topologies.
        """
        import matplotlib.pyplot as plt
        from matplotlib.animation import FuncAnimation

        scenes = [instance(s, "scene_data", SceneData) for s in scene_data_list]
        check_topology(scenes)
        style = checked_style(style)
        if "ax" in kwargs:
            raise InvalidTypeError(
                "ax", kwargs["ax"], "no ax", "animate() draws on its own figure; ax is not accepted"
            )
        dimension = max(s.dimension for s in scenes)
        fixed = [SceneData(s.joints, s.frames, dimension) for s in scenes]
        fig = plt.figure(figsize=figsize)
        draw = _frame_drawer(fig.add_subplot(projection="3d"), fixed, style, kwargs)
        draw(0)
        return FuncAnimation(fig, draw, frames=len(fixed), interval=interval, blit=False)


def _frame_drawer(ax, scenes: list[SceneData], style: VisualizationStyle, options: dict):
    """The function drawing frame ``index`` of ``scenes`` on ``ax`` (and the trajectory)."""
    path = end_effector_path(scenes)  # the last joints, already inside every scene's dimension

    def draw(index: int) -> list:
        ax.clear()
        MatplotlibBackend.render(scenes[index], ax=ax, style=style, **options)
        if style.show_trajectory:
            shown = path if style.trajectory_mode == "full" else path[: index + 1]
            ax.plot(
                shown[:, 0],
                shown[:, 1],
                shown[:, 2],
                color=style.trajectory_color,
                linewidth=style.trajectory_linewidth,
            )
        return ax.lines

    return draw


def _draw_scene(ax, scene: SceneData, style: VisualizationStyle) -> None:
    frame_scale, joint_size, base_size = style.resolved(scene.dimension)
    points = np.array(scene.joints, dtype=float).reshape(-1, 3)
    if style.show_links and len(points) > 1:
        ax.plot(
            points[:, 0],
            points[:, 1],
            points[:, 2],
            color=style.link_color,
            linewidth=style.link_linewidth,
        )
    if style.show_joints and len(points) > 1:
        others = points[1:]
        ax.scatter(
            others[:, 0],
            others[:, 1],
            others[:, 2],
            color=style.joint_color,
            s=_marker_area(joint_size, scene.dimension, ax),
            depthshade=False,
            label="joints",
        )
    if style.show_base and len(points):
        ax.scatter(
            points[:1, 0],
            points[:1, 1],
            points[:1, 2],
            color=style.base_color,
            marker="s",
            s=_marker_area(base_size, scene.dimension, ax),
            depthshade=False,
            label="base",
        )
    if style.show_frames and scene.frames:
        origins = np.array([frame.T[:3, 3] for frame in scene.frames])
        for axis, color in enumerate(_AXIS_COLORS):
            directions = np.array([frame.T[:3, axis] for frame in scene.frames]) * frame_scale
            ax.quiver(
                origins[:, 0],
                origins[:, 1],
                origins[:, 2],
                directions[:, 0],
                directions[:, 1],
                directions[:, 2],
                color=color,
                arrow_length_ratio=0.15,
                linewidth=1.5,
            )


def _set_box(ax, dimension: float, style: VisualizationStyle) -> None:
    ax.set_xlim(-dimension, dimension)
    ax.set_ylim(-dimension, dimension)
    ax.set_zlim(-dimension, dimension)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("X")
    ax.set_ylabel("Y")
    ax.set_zlabel("Z")
    ax.grid(style.show_grid)
