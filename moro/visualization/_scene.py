"""What every backend draws: frame poses of one configuration, and the style to draw them in.

Poses are 4x4 homogeneous matrices in the world frame (frame {0} unless the robot has a
``base``), lengths in metres. :func:`evaluate_robot` computes them through the numeric robot
(``robot.numeric(parameters).frames(q)``), never by SymPy substitution.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from moro._model import checks
from moro._model.checks import choice, collection, instance
from moro._numeric.resolver import numeric_robot
from moro.errors import InvalidValueError, MissingParameterError

if TYPE_CHECKING:
    from moro.core import Robot
    from moro.numeric import NumericRobot

__all__ = ["FrameData", "SceneData", "VisualizationStyle", "evaluate_robot"]


@dataclass(slots=True)
class FrameData:
    """A coordinate frame: its 4x4 pose ``T`` in the world frame (stored as a float64 copy).

    Parameters
    ----------
    T : array_like, shape (4, 4)
        Homogeneous transform of the frame in the world frame, metres.

    Raises
    ------
    ValueError
        For another shape, or entries that are not finite real numbers.
    """

    T: np.ndarray

    def __post_init__(self) -> None:
        matrix = np.array(checks.real_array(self.T, "T", wrong_type=InvalidValueError))
        if matrix.shape != (4, 4):
            raise InvalidValueError(
                "T", self.T, "a 4x4 matrix", f"T has shape {matrix.shape}, expected (4, 4)"
            )
        self.T = matrix

    @property
    def position(self) -> np.ndarray:
        """Origin in the world frame (m), shape (3,)."""
        return self.T[:3, 3].copy()

    @property
    def rotation(self) -> np.ndarray:
        """Orientation, shape (3, 3); its columns are the unit axes in world coordinates."""
        return self.T[:3, :3].copy()

    @property
    def x(self) -> np.ndarray:
        """Unit x axis in world coordinates, shape (3,)."""
        return self.T[:3, 0].copy()

    @property
    def y(self) -> np.ndarray:
        """Unit y axis in world coordinates, shape (3,)."""
        return self.T[:3, 1].copy()

    @property
    def z(self) -> np.ndarray:
        """Unit z axis in world coordinates, shape (3,)."""
        return self.T[:3, 2].copy()


@dataclass(slots=True)
class SceneData:
    """One drawn configuration: joint points ``(3,)`` (base first), frames, scene size (m).

    Parameters
    ----------
    joints : list of ndarray, shape (3,)
        Joint positions in the world frame (m), base first.
    frames : list of FrameData
        The drawn frames, {0} first.
    dimension : float
        Half the edge of the cube the scene fits in (m).
    """

    joints: list
    frames: list
    dimension: float


@dataclass(slots=True)
class VisualizationStyle:
    """Drawing options shared by the backends; ``None`` sizes follow the scene dimension.

    Derived sizes: ``frame_scale = dimension / 5``, ``joint_size = max(0.025 dimension, 0.1)``,
    ``base_size = max(0.035 dimension, 0.15)`` (see :meth:`resolved`). ``trajectory_mode`` is
    ``"full"`` (whole end-effector path) or ``"trace"`` (the path up to the current frame).
    Colours are Matplotlib colour strings; sizes in metres, line widths in points.

    Raises
    ------
    ValueError
        For a ``trajectory_mode`` other than ``"full"`` or ``"trace"`` (case-insensitive), or
        a size or line width that is not a finite number > 0.
    """

    show_frames: bool = True
    show_links: bool = True
    show_joints: bool = True
    show_base: bool = True
    show_grid: bool = True
    link_color: str = "#778877"
    joint_color: str = "#ff1493"
    base_color: str = "#ff00ff"
    frame_scale: float | None = None
    joint_size: float | None = None
    base_size: float | None = None
    link_linewidth: float = 3
    show_trajectory: bool = False
    trajectory_color: str = "#1565c0"
    trajectory_linewidth: float = 2
    trajectory_mode: str = "full"

    def __post_init__(self) -> None:
        self.trajectory_mode = choice(
            self.trajectory_mode,
            "trajectory_mode",
            ("full", "trace"),
            wrong_type=InvalidValueError,
            message=f"trajectory_mode must be 'full' or 'trace', got {self.trajectory_mode!r}",
        )
        for name in ("frame_scale", "joint_size", "base_size"):
            if getattr(self, name) is not None:
                checks.positive_number(getattr(self, name), name, wrong_type=InvalidValueError)
        for name in ("link_linewidth", "trajectory_linewidth"):
            checks.positive_number(getattr(self, name), name, wrong_type=InvalidValueError)

    def resolved(self, dimension: float) -> tuple[float, float, float]:
        """The drawn sizes in metres, ``None`` ones derived from the scene ``dimension``.

        Parameters
        ----------
        dimension : float
            Scene size (m), as :attr:`SceneData.dimension`.

        Returns
        -------
        tuple of float
            ``(frame_scale, joint_size, base_size)``.
        """
        frame_scale = dimension / 5 if self.frame_scale is None else float(self.frame_scale)
        joint_size = (
            max(0.025 * dimension, 0.1) if self.joint_size is None else float(self.joint_size)
        )
        base_size = (
            max(0.035 * dimension, 0.15) if self.base_size is None else float(self.base_size)
        )
        return frame_scale, joint_size, base_size


def checked_style(style: VisualizationStyle | None) -> VisualizationStyle:
    """``style`` or the default style; anything else is a ``TypeError``."""
    if style is None:
        return VisualizationStyle()
    return instance(
        style,
        "style",
        VisualizationStyle,
        f"style must be a VisualizationStyle or None, got {type(style).__name__}",
    )


# ---------------------------------------------------------------------------- configurations
def _joint_value(value: Any, name: str) -> float:
    """``value`` (Python, NumPy or SymPy number) as a finite float.

    A SymPy expression that still holds symbols, a complex or a non-finite number is a
    ``ValueError``; a string, a bool or another object a ``TypeError``.
    """
    expression = checks.real_expression(value, name)
    return checks.real_number(expression, name, wrong_type=InvalidValueError)


def _flat(values):
    """A SymPy row or column as a flat list; anything else unchanged."""
    from sympy import MatrixBase

    if isinstance(values, MatrixBase) and 1 in values.shape:
        return list(values)
    return values


def _vector(values: Any, dof: int, name: str) -> np.ndarray:
    """A 1-D configuration of ``dof`` real numbers (robot.dof entries, finite, real)."""
    array = values if type(values) is np.ndarray else np.asarray(_flat(values), dtype=object)
    if array.ndim != 1 or len(array) != dof:
        raise InvalidValueError(
            name,
            values,
            f"robot.dof = {dof} joint values",
            f"{name} has shape {np.shape(array)}, expected robot.dof = {dof} joint values",
        )
    if array.dtype.kind in "biufc":
        return checks.real_array(array, name)
    return np.array([_joint_value(v, f"{name}[{k}]") for k, v in enumerate(array)])


def split_values(robot: Robot, num_vals: Any, parameters: Any = None) -> tuple[np.ndarray, dict]:
    """``num_vals`` as joint values ``q (dof,)`` and the parameters for ``robot.numeric``.

    A mapping's keys that are joint variables (``robot.qs``) give ``q``; its other keys join
    ``parameters`` (the mapping wins on a clash). A vector is ``q`` itself, in ``robot.qs`` order.
    """
    from moro._model.parameters import checked_parameters

    extra = checked_parameters(parameters)
    joint_set = set(robot.qs)
    if isinstance(num_vals, Mapping):  # the form of the input, not a check
        values = checked_parameters(num_vals)
        missing = [symbol for symbol in robot.qs if values.get(symbol, extra.get(symbol)) is None]
        if missing:
            raise MissingParameterError(missing)
        q = [
            _joint_value(values.get(symbol, extra.get(symbol)), f"num_vals[{symbol}]")
            for symbol in robot.qs
        ]
        merged = {k: v for k, v in extra.items() if k not in joint_set}
        merged.update({k: v for k, v in values.items() if k not in joint_set})
        return np.array(q, dtype=float), merged
    collection(
        num_vals,
        "num_vals",
        f"num_vals must be a mapping {{symbol: value}} or a vector of robot.dof = {robot.dof} "
        f"joint values, got {type(num_vals).__name__}",
    )
    return _vector(num_vals, robot.dof, "num_vals"), {
        k: v for k, v in extra.items() if k not in joint_set
    }


def _configuration_source(num_vals_list: Any) -> Any:
    """The configurations ``num_vals_list`` holds: itself, its ``.q`` or ``.qs``, as a list."""
    source = num_vals_list
    if type(source) not in (np.ndarray, list, tuple) and not isinstance(source, Mapping):
        for attribute in ("q", "qs"):
            if hasattr(source, attribute):
                source = getattr(source, attribute)
                break
    collection(
        source,
        "num_vals_list",
        "num_vals_list must be a sequence of configurations, a (N, dof) array or a result with "
        f"a .q array, got {type(num_vals_list).__name__}",
    )
    if type(source) is np.ndarray:
        return source
    if callable(getattr(source, "tolist", None)):
        return np.asarray(source.tolist())
    return [item if isinstance(item, Mapping) else _flat(item) for item in source]


def configuration_list(
    robot: Robot, num_vals_list: Any, parameters: Any = None
) -> list[tuple[np.ndarray, dict]]:
    """A sequence of configurations as ``[(q, parameters), ...]`` (at least one).

    Accepts mappings or vectors, a 2-D array ``(N, dof)``, or an object with a ``.q`` array
    ``(N, dof)`` (trajectories, simulations) or a ``.qs`` list of configurations (IK paths).
    """
    source = _configuration_source(num_vals_list)
    if len(source) == 0:
        raise InvalidValueError(
            "num_vals_list",
            num_vals_list,
            "at least one configuration",
            "num_vals_list must hold at least one configuration, got an empty sequence",
        )
    if type(source) is np.ndarray or not any(isinstance(item, Mapping) for item in source):
        shape = (source if type(source) is np.ndarray else np.asarray(source, dtype=object)).shape
        if len(shape) != 2 or shape[1] != robot.dof:
            raise InvalidValueError(
                "num_vals_list",
                num_vals_list,
                f"shape (N, {robot.dof})",
                f"num_vals_list has shape {shape}, expected (N, {robot.dof}) for this "
                f"{robot.dof}-joint robot: one row of {robot.dof} joint values per configuration",
            )
    return [split_values(robot, item, parameters) for item in source]


# ---------------------------------------------------------------------------- evaluation
def frame_indices(numeric: NumericRobot) -> list[int]:
    """Indices in ``numeric.frames(q)`` of the DH frames {0}..{n}, then the tool if not identity."""
    names = numeric.frame_names
    indices = [names.index(f"frame{i}") for i in range(numeric.dof + 1)]
    tool = names.index(numeric.chain.tool_frame)
    last = numeric.chain.frame(f"frame{numeric.dof}")
    tool_frame = numeric.chain.frame(numeric.chain.tool_frame)
    if tool_frame.parent != last.parent or not np.allclose(
        tool_frame.placement, last.placement, atol=1e-12
    ):
        indices.append(tool)
    return indices


def scene_dimension(points: np.ndarray) -> float:
    """``max(1.5 max |coordinate|, 1.0)`` over ``points`` of shape ``(..., 3)``."""
    return max(1.5 * float(np.abs(points).max(initial=0.0)), 1.0)


def scene_from_poses(poses: np.ndarray) -> SceneData:
    """A scene from frame poses ``(F, 4, 4)``: joints are their origins."""
    frames = [FrameData(T) for T in poses]
    joints = [pose[:3, 3].copy() for pose in poses]
    return SceneData(joints, frames, scene_dimension(poses[:, :3, 3]))


def evaluate_robot(robot: Robot, num_vals: Any, *, parameters: Any = None) -> SceneData:
    """The frames of ``robot`` at ``num_vals``: 4x4 poses in the world frame, metres.

    ``frames`` are the base frame {0} and ``T_i0(i)`` for ``i = 1..dof`` (``dof + 1`` entries;
    one more, the tool, when the robot has a non-identity tool); ``joints`` are their origins.
    ``dimension = max(1.5 max |coordinate of a joint|, 1.0)``.

    Parameters
    ----------
    robot : moro.Robot
        The robot to draw.
    num_vals : mapping or array_like, shape (dof,)
        ``{symbol: value}`` (joint variables and, optionally, geometry symbols) or the joint
        values in ``robot.qs`` order (rad for revolute joints, m for prismatic).
    parameters : mapping, optional
        Values of the other symbols of the robot (link lengths, ...).

    Returns
    -------
    SceneData

    Raises
    ------
    TypeError
        When ``robot`` is not a ``moro.Robot`` or ``num_vals`` neither a mapping nor a vector.
    ValueError
        For a vector of the wrong length, non-finite or complex values, or symbols left
        without a value (``MissingParameterError``).
    """
    from moro.core import Robot

    instance(
        robot,
        "robot",
        Robot,
        f"Expected a Robot instance for the argument robot, got {type(robot).__name__}",
    )
    q, values = split_values(robot, num_vals, parameters)
    numeric = numeric_robot(robot, values)
    return scene_from_poses(numeric.frames(q)[frame_indices(numeric)])


def evaluate_configurations(
    robot: Robot, configurations: list[tuple[np.ndarray, dict]]
) -> list[SceneData]:
    """Scenes of many ``(q, parameters)`` pairs, batched per parameter set."""
    from moro._model.parameters import checked_parameters

    scenes: list = [None] * len(configurations)
    groups: dict = {}
    for k, (_, values) in enumerate(configurations):
        groups.setdefault(frozenset(checked_parameters(values).items()), []).append(k)
    for members in groups.values():
        numeric = numeric_robot(robot, configurations[members[0]][1])
        poses = numeric.frames(np.array([configurations[k][0] for k in members]))
        indices = frame_indices(numeric)
        for k, frame_poses in zip(members, poses):
            scenes[k] = scene_from_poses(frame_poses[indices])
    return scenes


def end_effector_path(scenes: list[SceneData]) -> np.ndarray:
    """Origins of the last frame of every scene, shape ``(N, 3)``."""
    return np.array([scene.joints[-1] for scene in scenes], dtype=float).reshape(-1, 3)


def check_topology(scenes: list[SceneData]) -> None:
    """All scenes must have the same number of joints and frames (and there is one at least)."""
    if not scenes:
        raise InvalidValueError(
            "scene_data_list",
            scenes,
            "at least one scene",
            "scene_data_list must hold at least one scene, got an empty list",
        )
    counts = {(len(s.joints), len(s.frames)) for s in scenes}
    if len(counts) > 1:
        raise InvalidValueError(
            "scene_data_list",
            sorted(counts),
            "scenes of one topology",
            f"all scenes must have the same topology, got (joints, frames) counts {sorted(counts)}",
        )
