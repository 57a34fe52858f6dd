"""Monte Carlo sampling of a robot's reachable workspace.

``sample_workspace`` draws joint configurations uniformly inside the joint limits with
``numpy.random.default_rng(seed).uniform(lower, upper, (samples, dof))`` and evaluates the
end-effector (tool frame) position of each one on the numeric robot, in one vectorised batch:
``(N, 3)`` points in metres, world frame, next to the ``(N, dof)`` configurations (rad or m).
Very large samplings can be spread over the workers of any ``concurrent.futures.Executor``
(a process pool, a Dask client's executor); the result is identical to the serial one.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from moro._display.progress import ProgressBar
from moro._model.checks import joint_limit_pairs
from moro._model.parameters import checked_parameters, missing_values_error
from moro.core import Robot
from moro.numeric import NumericRobot

__all__ = ["Workspace", "sample_workspace"]

_CHUNK_SAMPLES = 10_000  # batch FK is fastest on chunks that stay in cache
_MIN_EXECUTOR_CHUNKS = 8  # so that every worker of an executor gets work


def _numeric_robot(robot, parameters=None):
    """The :class:`~moro.numeric.NumericRobot` a numerical function evaluates ``robot`` with.

    A ``moro.Robot`` gives ``robot.numeric(parameters)`` (which raises "no numerical value" for
    unresolved geometry); a ``NumericRobot`` is used as it is and takes no ``parameters``.
    """
    if isinstance(robot, Robot):
        return robot.numeric(parameters)
    if isinstance(robot, NumericRobot):
        if parameters:
            raise ValueError(
                "parameters only apply to a symbolic moro.Robot; a NumericRobot already holds "
                f"numbers, got parameters={parameters!r}"
            )
        return robot
    raise TypeError(f"robot must be a moro.Robot or a NumericRobot, got {type(robot).__name__}")


@dataclass(eq=False)
class Workspace:
    """Sampled workspace: tool positions and the joint configurations that reach them.

    ``points`` ``(N, 3)`` world-frame positions (m); ``configurations`` ``(N, dof)`` joint values
    (rad or m), each inside ``joint_limits`` (a tuple of ``dof`` ``(lower, upper)`` float pairs);
    ``seed`` the random seed used (``None`` when drawn from fresh entropy).
    """

    points: np.ndarray
    configurations: np.ndarray
    joint_limits: tuple
    seed: int | None = None

    def __post_init__(self):
        self.points = np.array(self.points, dtype=float)
        self.configurations = np.array(self.configurations, dtype=float)
        if self.points.ndim != 2 or self.points.shape[1] != 3 or self.points.shape[0] < 1:
            raise ValueError(f"points must have shape (N, 3) with N >= 1, got {self.points.shape}")
        if not np.isfinite(self.points).all():
            raise ValueError("points must be finite, got NaN or infinite coordinates")
        n, dof = self.configurations.shape if self.configurations.ndim == 2 else (None, None)
        if n != self.points.shape[0]:
            raise ValueError(
                f"configurations must have shape (N, dof) with the N = {self.points.shape[0]} rows "
                f"of points, got {self.configurations.shape}"
            )
        try:
            limits = tuple((float(lower), float(upper)) for lower, upper in self.joint_limits)
        except (TypeError, ValueError) as error:
            raise ValueError(
                f"joint_limits must be (lower, upper) pairs of numbers, got {self.joint_limits!r}"
            ) from error
        if len(limits) != dof:
            raise ValueError(
                f"joint_limits must hold one pair per joint ({dof}), got {len(limits)}"
            )
        self.joint_limits = limits
        lower, upper = np.array(limits).T
        outside = ~((self.configurations >= lower) & (self.configurations <= upper)).all(axis=1)
        if outside.any():
            k = int(np.argmax(outside))
            raise ValueError(
                f"configuration {k} {self.configurations[k].tolist()} lies outside the joint "
                f"limits {limits}"
            )

    @property
    def samples(self) -> int:
        """Number of sampled configurations N."""
        return int(self.points.shape[0])

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.configurations.shape[1])

    @property
    def bounds(self) -> tuple[tuple[float, float], ...]:
        """``((xmin, xmax), (ymin, ymax), (zmin, zmax))`` of the points (m)."""
        low, high = self.points.min(axis=0), self.points.max(axis=0)
        return tuple((float(a), float(b)) for a, b in zip(low, high))

    def _repr_html_(self) -> str:
        from moro._display.html import fields_table

        return fields_table(self, ("samples", "dof", "seed", "bounds"))

    def __repr__(self) -> str:
        return f"Workspace(samples={self.samples}, dof={self.dof}, seed={self.seed})"


def _checked_samples(samples) -> int:
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 1:
        raise ValueError(f"samples must be a positive integer, got {samples!r}")
    return int(samples)


def _checked_seed(seed):
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)):
        message = f"seed must be None or an integer, got the Boolean {seed!r}"
        raise ValueError(message)
    if not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be None or an integer, got {type(seed).__name__} {seed!r}")
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed}")
    return int(seed)


def _override_pairs(joint_limits, parameters):
    """The pairs of a ``joint_limits`` override, ``parameters`` substituted into SymPy entries."""
    from sympy import Basic

    if isinstance(joint_limits, np.ndarray):
        joint_limits = joint_limits.tolist()
    try:
        pairs = list(joint_limits)
    except TypeError:
        return joint_limits  # joint_limit_pairs reports what was given
    values, missing, resolved = checked_parameters(parameters), set(), []
    for k, pair in enumerate(pairs, start=1):
        if isinstance(pair, np.ndarray):
            pair = tuple(pair.tolist())
        if pair is None or (isinstance(pair, (list, tuple)) and any(x is None for x in pair)):
            raise ValueError(
                f"Partial joint-limit overrides are not supported: joint {k} has {pair!r}; give "
                "(lower, upper) for every joint, or joint_limits=None for the robot's limits"
            )
        if isinstance(pair, (list, tuple)):
            pair = tuple(x.xreplace(values) if isinstance(x, Basic) else x for x in pair)
            missing |= set().union(*(x.free_symbols for x in pair if isinstance(x, Basic)))
        resolved.append(pair)
    if missing:
        raise missing_values_error(missing)
    return resolved


def _sampling_limits(joint_limits, numeric, parameters) -> tuple[np.ndarray, np.ndarray]:
    """``(lower, upper)`` float arrays: the override or the robot's limits, ``lower < upper``."""
    if joint_limits is None:
        pairs = [tuple(pair) for pair in numeric.joint_limits.tolist()]
    else:
        pairs = _override_pairs(joint_limits, parameters)
    pairs = joint_limit_pairs(pairs, numeric.dof)
    lower, upper = np.array([[float(lo), float(hi)] for lo, hi in pairs]).T
    for k, (lo, hi) in enumerate(zip(lower, upper), start=1):
        if not lo < hi:
            raise ValueError(f"joint {k}: sampling needs lower < upper, got ({lo}, {hi})")
    return lower, upper


def _tool_positions(numeric, configurations: np.ndarray) -> np.ndarray:
    """``(N, 3)`` tool positions of ``(N, dof)`` configurations (a picklable task)."""
    return np.ascontiguousarray(numeric.fk(configurations)[:, :3, 3])


def _counted(part: np.ndarray, bar: ProgressBar) -> np.ndarray:
    bar.update()
    return part


def sample_workspace(
    robot,
    *,
    samples: int = 1000,
    joint_limits=None,
    parameters=None,
    seed: int | None = None,
    executor=None,
    progress: bool = False,
) -> Workspace:
    """Sample ``samples`` configurations uniformly in the joint limits and their tool positions.

    Configurations are exactly ``numpy.random.default_rng(seed).uniform(lower, upper,
    (samples, dof))`` with the limits of ``joint_limits`` (``dof`` pairs, ``lower < upper``) or of
    the robot; points are the tool-frame origins in the world frame (``robot.T[:3, 3]``).
    ``executor`` (any ``concurrent.futures.Executor``) evaluates chunks of the samples, all drawn
    first in the calling process, on its workers: the result equals the serial one.
    ``progress=True`` shows a progress bar over the chunks (on standard error).
    """
    samples = _checked_samples(samples)
    seed = _checked_seed(seed)
    numeric = _numeric_robot(robot, parameters)
    lower, upper = _sampling_limits(joint_limits, numeric, parameters)
    configurations = np.random.default_rng(seed).uniform(lower, upper, (samples, numeric.dof))
    chunks = math.ceil(samples / _CHUNK_SAMPLES)
    if executor is None:
        parts = map(
            _tool_positions, itertools.repeat(numeric), np.array_split(configurations, chunks)
        )
    else:
        chunks = min(samples, max(_MIN_EXECUTOR_CHUNKS, chunks))
        parts = executor.map(
            _tool_positions,
            itertools.repeat(numeric, chunks),
            np.array_split(configurations, chunks),
        )
    with ProgressBar(chunks, f"sampling {samples} configurations", progress) as bar:
        points = np.concatenate([_counted(part, bar) for part in parts])
    bad = ~np.isfinite(points).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(
            f"Workspace sample {k} gives a non-finite position {points[k].tolist()} at "
            f"configuration {configurations[k].tolist()}"
        )
    return Workspace(points, configurations, tuple(zip(lower.tolist(), upper.tolist())), seed)
