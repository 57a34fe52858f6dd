"""Monte Carlo sampling of a robot's reachable workspace.

``sample_workspace`` draws joint configurations uniformly inside the joint limits with
``numpy.random.default_rng(seed).uniform(lower, upper, (samples, dof))`` and evaluates the
end-effector (tool frame) position of each one on the numeric robot, in vectorised chunks:
``(N, 3)`` points in metres, world frame, next to the ``(N, dof)`` configurations (rad or m).
Very large samplings can be spread over the workers of any ``concurrent.futures.Executor``
(a process pool), a ``dask.distributed.Client`` or its ``get_executor()``: the numeric model
travels once per worker, each worker draws the configurations of its rows itself (only row
numbers travel out) and writes them with their points into the result's arrays (shared memory
on a local process pool, see ``moro._numeric.executors.fill_chunks``), and the result equals
the serial one bit for bit.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from moro._display.progress import ProgressBar
from moro._model import checks
from moro._model.checks import integer, joint_limit_pairs, real_array
from moro._model.parameters import checked_parameters, missing_values_error
from moro._numeric.executors import checked_executor, chunk_count, fill_chunks
from moro._numeric.resolver import numeric_robot
from moro.errors import InvalidValueError

if TYPE_CHECKING:
    from concurrent.futures import Executor

    from distributed import Client

    from moro.core import Robot
    from moro.numeric import NumericRobot

__all__ = ["Workspace", "sample_workspace"]

_CHUNK_SAMPLES = 10_000  # batch FK is fastest on chunks that stay in cache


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

    def __post_init__(self) -> None:
        self.points = real_array(self.points, "points", wrong_type=InvalidValueError)
        self.configurations = np.array(self.configurations, dtype=float)
        if self.points.ndim != 2 or self.points.shape[1] != 3 or self.points.shape[0] < 1:
            raise InvalidValueError(
                "points",
                self.points.shape,
                "shape (N, 3) with N >= 1",
                f"points must have shape (N, 3) with N >= 1, got {self.points.shape}",
            )
        n, dof = self.configurations.shape if self.configurations.ndim == 2 else (None, None)
        if n != self.points.shape[0]:
            raise InvalidValueError(
                "configurations",
                self.configurations.shape,
                f"shape (N, dof) with N = {self.points.shape[0]}",
                f"configurations must have shape (N, dof) with the N = {self.points.shape[0]} rows "
                f"of points, got {self.configurations.shape}",
            )
        pairs = joint_limit_pairs(self.joint_limits, dof, "joint_limits", allow_infinite=True)
        limits = tuple((float(lower), float(upper)) for lower, upper in pairs)
        self.joint_limits = limits
        lower, upper = np.array(limits).T
        inside = (self.configurations >= lower) & (self.configurations <= upper)  # NaN: False
        if not inside.all():  # (the row of the first one only then: .all(axis=1) is slow)
            k = int(np.argmin(inside.all(axis=1)))
            raise InvalidValueError(
                "configurations",
                self.configurations[k].tolist(),
                f"inside the joint limits {limits}",
                f"configuration {k} {self.configurations[k].tolist()} lies outside the joint "
                f"limits {limits}",
            )

    @classmethod
    def _checked(cls, points, configurations, joint_limits: tuple, seed) -> Workspace:
        """A Workspace of the arrays ``sample_workspace`` filled, taken as they are (the
        constructor would copy and check them again): float64, ``points`` checked finite chunk by
        chunk, ``configurations`` inside ``joint_limits`` (float pairs) by construction (see
        ``_sampled_rows``)."""
        workspace = object.__new__(cls)
        workspace.points, workspace.configurations = points, configurations
        workspace.joint_limits, workspace.seed = joint_limits, seed
        return workspace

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
            raise InvalidValueError(
                f"joint_limits[{k - 1}]",
                pair,
                "a (lower, upper) pair for every joint",
                f"Partial joint-limit overrides are not supported: joint {k} has {pair!r}; give "
                "(lower, upper) for every joint, or joint_limits=None for the robot's limits",
            )
        if isinstance(pair, (list, tuple)):
            pair = tuple(x.xreplace(values) if isinstance(x, Basic) else x for x in pair)
            missing |= set().union(*(x.free_symbols for x in pair if isinstance(x, Basic)))
        resolved.append(pair)
    if missing:
        raise missing_values_error(missing)
    return resolved


_UNBOUNDED = (-math.inf, math.inf)


def _sampling_limits(joint_limits, numeric, parameters) -> tuple[np.ndarray, np.ndarray]:
    """``(lower, upper)`` float arrays: the override or the robot's limits, ``lower < upper``.

    A continuous joint of the robot (revolute, unbounded) is sampled over one turn
    ``(-pi, pi)``, which reaches every pose it can reach."""
    if joint_limits is None:
        pairs = [
            (-math.pi, math.pi) if joint.kind == "revolute" and (lo, hi) == _UNBOUNDED else (lo, hi)
            for joint, (lo, hi) in zip(numeric.chain.joints, numeric.joint_limits.tolist())
        ]
    else:
        pairs = _override_pairs(joint_limits, parameters)
    pairs = joint_limit_pairs(pairs, numeric.dof)
    lower, upper = np.array([[float(lo), float(hi)] for lo, hi in pairs]).T
    for k, (lo, hi) in enumerate(zip(lower.tolist(), upper.tolist()), start=1):
        if not lo < hi:
            raise InvalidValueError(
                f"joint {k}",
                (lo, hi),
                "lower < upper",
                f"joint {k}: sampling needs lower < upper, got ({lo}, {hi})",
            )
        if not checks.is_finite(np.array(hi - lo)):  # a float range wider than 1.8e308
            raise InvalidValueError(
                "joint_limits",
                (lo, hi),
                "a range upper - lower below 1.8e308",
                f"joint_limits of joint {k}: the range ({lo}, {hi}) is too wide to sample "
                "(upper - lower overflows)",
            )
    return lower, upper


def _tool_positions(numeric, configurations: np.ndarray) -> np.ndarray:
    """``(N, 3)`` tool positions of ``(N, dof)`` configurations; a row whose pose overflows
    (``fk`` refuses the batch) is NaN, for the caller to name."""
    try:
        return numeric.fk(configurations)[:, :3, 3]
    except InvalidValueError:  # the configurations are finite: some pose overflowed
        return np.array([_tool_position_or_nan(numeric, q) for q in configurations])


def _tool_position_or_nan(numeric, q: np.ndarray) -> np.ndarray:
    try:
        return numeric.fk(q)[:3, 3]
    except InvalidValueError:
        return np.full(3, np.nan)


def _sampled_rows(
    numeric, rows: range, configurations, points, *, state: dict, lower, upper
) -> int | None:
    """Draw the configurations of the sampling's ``rows`` into ``configurations`` and their tool
    positions into ``points`` (a chunk's task, serial or on a worker); return the first of these
    samples (its row in the whole sampling) whose point is not finite, ``None`` when all are.

    The generator of state ``state`` advanced past the earlier rows draws exactly the numbers
    ``default_rng(seed).uniform(lower, upper, (samples, dof))`` gives these rows (PCG64 spends
    one 64-bit output per float), so only row numbers travel, not configurations; ``low +
    (high - low) * u`` is evaluated as NumPy does, on flat arrays (the bounds tiled to the
    chunk: a broadcast over ``dof`` columns costs 3 times more). Drawn and evaluated by
    ``_CHUNK_SAMPLES`` rows, which stay in cache.

    Every value lies in ``[low, high]`` by construction: ``u <= 1 - 2**-53`` makes
    ``x = fl(d * u)`` smaller than ``d = fl(high - low)``, so ``x`` is at most the exact
    ``high - low`` (``d`` is the nearest float to it), and ``low + x`` rounds to at most ``high``.
    """
    dof = len(lower)
    generator = np.random.PCG64()
    generator.state = state
    generator.advance(rows.start * dof)
    rng = np.random.Generator(generator)
    rows_per_block = min(_CHUNK_SAMPLES, len(rows))
    low = np.tile(lower, rows_per_block)
    span = np.tile(np.subtract(upper, lower), rows_per_block)
    for start in range(0, len(rows), _CHUNK_SAMPLES):
        block = slice(start, min(start + _CHUNK_SAMPLES, len(rows)))
        q = configurations[block]
        flat, size = q.reshape(-1), q.size  # a view: the rows are C-contiguous
        rng.random(out=flat)
        flat *= span[:size]
        flat += low[:size]
        points[block] = _tool_positions(numeric, q)
        if not checks.is_finite(points[block]):
            return rows.start + start + int(np.argmin(np.isfinite(points[block]).all(axis=1)))
    return None


def _sample(numeric, samples: int, limits: tuple, seed, executor, progress: bool) -> tuple:
    """``(configurations, points, first_nonfinite)``: the samples, their ``(N, 3)`` tool
    positions and the first sample whose point is not finite (``None`` when all are); by
    chunks, each drawing its own rows (``_CHUNK_SAMPLES`` serially, a few per worker on an
    ``executor``)."""
    lower, upper = limits
    state = np.random.default_rng(seed).bit_generator.state
    task = functools.partial(_sampled_rows, state=state, lower=lower, upper=upper)
    (configurations, points), firsts = fill_chunks(
        executor, task, numeric, [range(samples)], [(len(lower),), (3,)], _CHUNK_SAMPLES
    )
    chunks = chunk_count(executor, samples, _CHUNK_SAMPLES)
    with ProgressBar(chunks, f"sampling {samples} configurations", progress) as bar:
        for first in firsts:  # in row order: the first found is the first
            bar.update()
            if first is not None:
                return configurations, points, first
    return configurations, points, None


def _nonfinite_point_error(k: int, points, configurations) -> InvalidValueError:
    return InvalidValueError(
        "robot",
        points[k].tolist(),
        "finite tool positions",
        f"Workspace sample {k} gives a non-finite position {points[k].tolist()} at "
        f"configuration {configurations[k].tolist()}",
    )


def sample_workspace(
    robot: Robot | NumericRobot,
    *,
    samples: int = 1000,
    joint_limits: Sequence | np.ndarray | None = None,
    parameters: Mapping | None = None,
    seed: int | None = None,
    executor: Executor | Client | None = None,
    progress: bool = False,
) -> Workspace:
    """Sample ``samples`` configurations uniformly in the joint limits and their tool positions.

    Configurations are exactly ``numpy.random.default_rng(seed).uniform(lower, upper,
    (samples, dof))``; points are the tool-frame origins in the world frame (``robot.T[:3, 3]``).
    On an ``executor`` each worker draws the configurations of its chunk of rows itself (the
    same numbers, from the generator's state advanced to the chunk) and evaluates their points;
    the result is the serial one bit for bit.

    Parameters
    ----------
    robot : Robot or NumericRobot
    samples : int
        Number of configurations N, ``>= 1``.
    joint_limits : sequence of (lower, upper), optional
        ``dof`` pairs (rad or m) overriding the robot's limits; SymPy entries take ``parameters``.
        Without it, a continuous joint of the robot is sampled over one turn ``(-pi, pi)``.
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.
    seed : int, optional
        Seed of ``numpy.random.default_rng`` (``None``: fresh entropy).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Evaluates the chunks (a process or thread pool, a Dask client or its
        ``get_executor()``), a few per worker; the model is sent once per worker.
    progress : bool
        Show a progress bar over the chunks, on standard error.

    Returns
    -------
    Workspace
        ``points`` ``(N, 3)`` (m, world frame) and ``configurations`` ``(N, dof)``.

    Raises
    ------
    ValueError
        For bad ``samples``, ``seed`` or limits (``lower < upper``), or unresolved symbols.
    TypeError
        For a ``robot`` of another kind, a ``seed`` that is not an integer or an ``executor``
        that is neither an ``Executor`` nor a Dask client.
    """
    samples = integer(samples, "samples", minimum=1, wrong_type=InvalidValueError)
    seed = checks.seed(seed)
    executor = checked_executor(executor)
    numeric = numeric_robot(robot, parameters)
    lower, upper = _sampling_limits(joint_limits, numeric, parameters)
    configurations, points, nonfinite = _sample(
        numeric, samples, (lower, upper), seed, executor, progress
    )
    if nonfinite is not None:
        raise _nonfinite_point_error(nonfinite, points, configurations)
    limits = tuple(zip(lower.tolist(), upper.tolist()))
    return Workspace._checked(points, configurations, limits, seed)
