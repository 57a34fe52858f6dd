"""Joint sliders in a notebook: one ipywidgets slider per joint redrawing a Matplotlib view.

Each slider holds one joint value (rad for a revolute joint, m for a prismatic one) and ranges
over the joint's limits from the numeric robot (``robot.joint_limits``; ``-pi..pi`` for a
continuous joint). Moving a slider redraws the robot at the sliders' configuration with the
Matplotlib backend (world frame, z up, metres) and shows it as a PNG in an ``Image`` widget
(no output capture, so every frontend shows it). The figure is a bare
``matplotlib.figure.Figure`` (no pyplot state). ipywidgets is the optional extra ``widgets``
(``pip install "moro[widgets]"``), imported only here.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from moro._model import checks
from moro.errors import InvalidValueError
from moro.visualization._matplotlib import MatplotlibBackend
from moro.visualization._scene import VisualizationStyle, checked_style, evaluate_robot

__all__ = ["JointSliders", "interact"]

SLIDER_STEPS = 400  # slider resolution: the joint range in this many steps


def _ipywidgets() -> Any:
    try:
        import ipywidgets
    except ImportError as error:
        raise ImportError(
            'robot.interact() needs ipywidgets, the optional extra "widgets": '
            'pip install "moro[widgets]"'
        ) from error
    return ipywidgets


def slider_ranges(numeric: Any) -> np.ndarray:
    """``(dof, 2)`` slider ranges: the joint limits, ``-pi..pi`` where a limit is infinite."""
    limits = np.array(numeric.joint_limits, dtype=float)
    return np.where(np.isfinite(limits), limits, np.sign(limits) * np.pi)


def start_configuration(q0: Any, ranges: np.ndarray) -> np.ndarray:
    """``q0`` checked against ``ranges``; ``None`` gives zero, or the nearest limit to zero."""
    if q0 is None:
        return np.clip(np.zeros(len(ranges)), ranges[:, 0], ranges[:, 1])
    q = checks.joint_vector(q0, "q0", len(ranges)).astype(float)
    for k, (value, (lower, upper)) in enumerate(zip(q, ranges)):
        if not lower <= value <= upper:
            raise InvalidValueError(
                f"q0[{k}]",
                value,
                f"a value in [{lower:.6g}, {upper:.6g}]",
                f"q0[{k}] = {value:.6g} is outside the slider range [{lower:.6g}, {upper:.6g}] of "
                f"joint {k + 1} (its joint limits)",
            )
    return q


class JointSliders:
    """Sliders for the joints of ``robot`` and the Matplotlib view they redraw.

    Build it with :func:`interact` (or ``robot.interact()``); in a notebook it displays as the
    sliders above the picture.

    Attributes
    ----------
    robot : moro.Robot
        The drawn robot.
    sliders : list of ipywidgets.FloatSlider
        One per joint, in ``robot.qs`` order; setting ``value`` redraws the view.
    figure, ax : matplotlib Figure and 3-D Axes
        The view, drawn at the sliders' configuration.
    image : bytes
        The PNG of the last drawing, the value of ``picture``.
    picture : ipywidgets.Image
        Where the drawing is shown.
    widget : ipywidgets.VBox
        The sliders and the picture, as displayed.
    """

    def __init__(
        self, robot: Any, q0: Any, parameters: Any, options: dict, continuous_update: bool
    ) -> None:
        widgets = _ipywidgets()
        from matplotlib.figure import Figure

        self.robot, self._parameters, self._options = robot, parameters, options
        ranges = slider_ranges(robot.numeric(parameters))
        start = start_configuration(q0, ranges)
        self.sliders = [
            widgets.FloatSlider(
                value=value,
                min=lower,
                max=upper,
                step=(upper - lower) / SLIDER_STEPS or 0.01,
                description=name,
                readout_format=".3f",
                continuous_update=continuous_update,
                style={"description_width": "initial"},
            )
            for name, value, (lower, upper) in zip(robot.joint_names, start, ranges)
        ]
        self.figure = Figure(figsize=options.pop("figsize"))
        self.ax = self.figure.add_subplot(projection="3d")
        self.picture = widgets.Image(format="png")
        self.widget = widgets.VBox([*self.sliders, self.picture])
        self.image = b""
        for slider in self.sliders:
            slider.observe(self.redraw, names="value")
        self.redraw()

    @property
    def q(self) -> np.ndarray:
        """The sliders' joint values, shape ``(dof,)`` (rad or m)."""
        return np.array([slider.value for slider in self.sliders], dtype=float)

    def redraw(self, change: Any = None) -> None:
        """Draw the robot at :attr:`q` and show the picture (``change``: the slider event)."""
        scene = evaluate_robot(self.robot, self.q, parameters=self._parameters)
        self.ax.cla()
        MatplotlibBackend.render(scene, ax=self.ax, **self._options)
        buffer = io.BytesIO()
        self.figure.savefig(buffer, format="png")
        self.image = self.picture.value = buffer.getvalue()

    def _repr_mimebundle_(self, **kwargs: Any) -> Any:
        return self.widget._repr_mimebundle_(**kwargs)

    def __repr__(self) -> str:
        return f"JointSliders({self.robot}, q={np.round(self.q, 6).tolist()})"


def interact(
    robot: Any,
    q0: Any = None,
    *,
    parameters: Any = None,
    figsize: tuple[float, float] = (6, 5),
    view_init: tuple[float, float] = (30, 30),
    style: VisualizationStyle | None = None,
    continuous_update: bool = False,
) -> JointSliders:
    """Sliders for the joint values of ``robot`` that redraw its Matplotlib view (a notebook).

    Parameters
    ----------
    robot : moro.Robot
        The robot to move.
    q0 : array_like, shape (dof,), optional
        Start configuration (rad or m) within the joint limits; zero (or the limit nearest to
        zero) by default.
    parameters : mapping, optional
        Values of the robot's other symbols (link lengths, ...).
    figsize : tuple of float
        Figure size, inches.
    view_init : tuple of float
        ``(elevation, azimuth)`` in degrees.
    style : VisualizationStyle, optional
        Drawing options.
    continuous_update : bool
        Redraw while a slider is dragged (``True``) or when it is released (``False``).

    Returns
    -------
    JointSliders
        Its ``sliders`` and ``widget``; displayed in a notebook.

    Raises
    ------
    ImportError
        When ipywidgets (the extra ``widgets``) is not installed.
    InvalidTypeError, InvalidValueError
        For a robot that is not a ``moro.Robot``, a ``q0`` of the wrong shape or outside the
        limits, bad ``parameters`` (``MissingParameterError`` for a symbol without a value),
        or a bad ``continuous_update`` or ``style``.
    """
    from moro.core import Robot

    checks.instance(robot, "robot", Robot)
    size = checks.short_sequence(figsize, "figsize", (2,), "(width, height) in inches")
    angles = checks.short_sequence(view_init, "view_init", (2,), "(elevation, azimuth)")
    options = {
        "figsize": tuple(checks.positive_number(v, "figsize") for v in size),
        "view_init": tuple(checks.real_number(v, "view_init") for v in angles),
        "style": checked_style(style),
    }
    update = checks.flag(continuous_update, "continuous_update")
    return JointSliders(robot, q0, parameters, options, update)
