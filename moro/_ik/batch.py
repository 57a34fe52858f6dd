"""Pose inverse kinematics of many targets at once: closed form, else damped least squares in
lockstep.

Targets are ``(N, 4, 4)`` world poses of the tool; joint values are rad (revolute) or m
(prismatic); the residual of a target is ``[p_t - p; log(R_t R^T)]`` in world axes (m, rad)
and it is solved when ``||p_t - p|| <= tol`` and ``||log(R_t R^T)|| <= tol``.

Solved without iterating (``iterations`` 0): a target whose ``q0`` already meets the
tolerances keeps it; on a robot with a closed form (:func:`moro._ik.analytic.closed_form`, the
UR arms, the Puma 560), a target takes the closed-form solution in the joint limits nearest its
``q0`` (Euclidean in joint space; the first branch without ``q0``), which the closed form has
checked by forward kinematics to 1e-9 m and rad, once its residual meets the tolerances too.
A target left with a branch (a ``tol`` below the closed form's check) iterates from it; the
others (no branch in the limits, or no closed form) iterate as follows.

Every iteration (:mod:`moro._ik.lockstep`) evaluates the pose and the Jacobian of all unsolved
targets at once (the batch kernel
:meth:`~moro._numeric.batch_kinematics.BatchKinematics.pose_and_jacobian`, or C row by row when
the machine has a compiler) and takes one Levenberg-Marquardt step per target:
``dq = J^T (J J^T + lambda^2 I)^-1 e`` (with ``(J^T J + lambda^2 I)^-1 J^T e`` for fewer than 6
joints), solved by a Cholesky factorisation per target. Each target has its own damping
``lambda`` (first :data:`~moro._ik.lockstep.FIRST_DAMPING`; times
:data:`~moro._ik.lockstep.DAMPING_SCALE` after a step that lowers the error, divided by it after
one that does not, which is then undone). A joint at a limit that the step pushes further out
is left out of that step (its Jacobian column zeroed, the step solved again), so the other
joints still move instead of the clipped step stalling. Solved targets leave the batch.

Starts and restarts: two *codebooks* of configurations are drawn from
``numpy.random.default_rng(random_state)`` and their tool poses computed once:
:data:`CODEBOOK_SIZE` *starts* uniformly in the central :data:`START_SPAN` of each joint's range
(an unbounded revolute joint's range is [-pi, pi]), then :data:`CODEBOOK_SIZE` restart
configurations uniformly in the whole range. Without ``q0`` (and without a closed-form branch)
a target's first attempt starts from the start whose pose is nearest to it (position and
rotation matrix, the rotation scaled by the spread of the restart codebook's positions); its
restart ``k`` starts from the ``k``-th nearest restart configuration. Once a target has
restarted, up to :data:`~moro._ik.lockstep.PARALLEL_ATTEMPTS` of its attempts run side by side
(each ending one takes the next restart), so the few slow targets do not drag the loop on for
long; the target is solved by its first attempt to meet the tolerances, and ``iterations``
counts the iterations of all its attempts. An attempt ends, unsolved, after ``max_iter``
iterations or as soon as its error has not dropped by a factor 1.5 within 4 iterations (the
give-up rule of the single-target solvers' restarts, :mod:`moro._ik.solvers`, here for the last
attempt too: a target out of reach costs a few iterations per attempt, and the lockstep loop
runs as long as its slowest target). A target's numbers therefore depend only on the target, its
``q0`` and the codebooks, never on the other targets (every step is element-wise over the
targets, with no BLAS product whose rounding depends on the batch size): any split of the batch
gives the same result bit for bit.
"""

from __future__ import annotations

import functools
import weakref
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from moro._ik.analytic import closed_form
from moro._ik.codebook import pose_features, rotation_scale
from moro._ik.lockstep import Lockstep
from moro._ik.solvers import JointBox
from moro._model import checks
from moro._model.checks import integer, positive_number, random_generator
from moro._numeric.batch_kinematics import CHUNK_ROWS, batch_kinematics, rotation_log_columns
from moro._numeric.executors import CHUNKS_PER_WORKER, checked_executor, map_chunks
from moro._numeric.resolver import numeric_robot
from moro.errors import InvalidValueError

if TYPE_CHECKING:
    from concurrent.futures import Executor

    from distributed import Client

    from moro.core import Robot
    from moro.numeric import NumericRobot

__all__ = ["PoseIKBatchSolution", "solve_pose_ik_batch"]

CODEBOOK_SIZE = 512  # configurations whose poses seed the attempts
# first starts are drawn in this central part of each joint's range: an attempt that reaches a
# limit often stalls there (Panda: 32 % of first attempts from the whole range fail, mostly at
# a limit; 14 % from the central 60 %), while restarts still cover the whole range
START_SPAN = 0.6
DEFAULT_RESTARTS = 30
DEFAULT_MAX_ITER = 40  # iterations of one attempt
# rows of one matrix product of the scores: a fixed size (the last block padded), so a target's
# scores never depend on the others, and small enough that OpenBLAS runs it on one thread
# (it spreads m * n * k above 262,144 over its threads, which cost more CPU than they save)
_PRODUCT_ROWS = 32
LOCKSTEP_ROWS = 65_536  # targets iterated together (the kernel runs by CHUNK_ROWS of them)
# targets given to the closed form at a time: its (n, 8, 3, 3) temporaries stay in cache
# (42 against 50 us a UR5 target for 65,536 at once), and two worker processes share less of it
CLOSED_FORM_ROWS = 4096
_TWO_PI = 2.0 * np.pi


@dataclass(frozen=True, eq=False)
class PoseIKBatchSolution:
    """Result of :func:`solve_pose_ik_batch`: one row per target, read-only arrays.

    Parameters
    ----------
    q : array_like, shape (N, dof)
        Joint values (rad or m): the solution, or the attempt with the lowest error.
    converged : array_like of bool, shape (N,)
        Whether both tolerances were met.
    iterations : array_like of int, shape (N,)
        Iterations of every attempt of the target (evaluations of a step), ``>= 0``.
    position_error, orientation_error : array_like, shape (N,)
        ``||p_t - p(q)||`` (m) and ``||log(R_t R(q)^T)||`` (rad) at ``q``, world frame.

    Raises
    ------
    InvalidValueError
        For arrays of other shapes, or negative iteration counts or errors.
    """

    q: np.ndarray
    converged: np.ndarray
    iterations: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray

    def __post_init__(self) -> None:
        q = np.array(self.q, dtype=float)
        if q.ndim != 2:
            raise InvalidValueError("q", q.shape, "shape (N, dof)")
        fields = {
            "q": q,
            "converged": np.array(self.converged, dtype=bool),
            "iterations": np.array(self.iterations, dtype=np.int64),
            "position_error": np.array(self.position_error, dtype=float),
            "orientation_error": np.array(self.orientation_error, dtype=float),
        }
        for name, array in fields.items():
            if name != "q" and array.shape != (len(q),):
                raise InvalidValueError(name, array.shape, f"shape ({len(q)},), one per target")
            if name not in ("q", "converged") and (array < 0).any():
                raise InvalidValueError(name, array.min(), "values >= 0")
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    def __len__(self) -> int:
        return int(self.q.shape[0])

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    @property
    def success_rate(self) -> float:
        """Fraction of the targets solved (1.0 for no target)."""
        return float(self.converged.mean()) if len(self) else 1.0

    def _summary(self) -> list[tuple[str, str]]:
        solved = self.converged
        worst = (
            f"{self.position_error[solved].max():.2e} m, "
            f"{self.orientation_error[solved].max():.2e} rad"
            if solved.any()
            else "-"
        )
        return [
            ("targets", str(len(self))),
            ("dof", str(self.dof)),
            ("converged", f"{int(solved.sum())} ({100 * self.success_rate:.2f} %)"),
            ("iterations (mean)", f"{self.iterations.mean():.1f}" if len(self) else "-"),
            ("largest error of a solved target", worst),
        ]

    def __repr__(self) -> str:
        return (
            f"PoseIKBatchSolution(targets={len(self)}, dof={self.dof}, "
            f"converged={int(self.converged.sum())} ({100 * self.success_rate:.2f} %))"
        )

    def _repr_html_(self) -> str:
        from moro._display.html import html_table

        return html_table("PoseIKBatchSolution", self._summary(), header=("field", "value"))


@dataclass(frozen=True)
class _Codebook:
    """Configurations ``(M, dof)``, their tool poses as features ``(M, 12)`` ``[p, scale *
    R.ravel()]`` and the features' squared norms ``(M,)``."""

    configurations: np.ndarray
    features: np.ndarray
    norms: np.ndarray

    def reduced_scores(self, features: np.ndarray, reduce) -> np.ndarray:
        """``reduce(scores)`` of each block of at most :data:`_PRODUCT_ROWS` target features
        (rows of ``(n, 12)``), concatenated; ``scores`` ``(k, M)`` is ``|f_c|^2 - 2 f_t . f_c``
        for every target feature ``f_t`` of the block and codebook pose (the squared distance
        minus ``|f_t|^2``: the same ranking). The scores of many targets are never held at
        once: a block stays in cache, where a ``(n, M)`` matrix costs more in page faults than
        the products."""
        n, size = len(features), len(self.features)
        padded = np.zeros((-(-n // _PRODUCT_ROWS) * _PRODUCT_ROWS, features.shape[1]))
        padded[:n] = features
        block, transposed = np.empty((_PRODUCT_ROWS, size)), self.features.T
        reduced = []
        for start in range(0, n, _PRODUCT_ROWS):
            np.matmul(padded[start : start + _PRODUCT_ROWS], transposed, out=block)
            block *= -2.0
            block += self.norms  # bit for bit norms - 2 products
            reduced.append(reduce(block[: min(_PRODUCT_ROWS, n - start)]))
        return np.concatenate(reduced)


@dataclass(frozen=True)
class BatchProblem:
    """What every chunk of a batch solve shares (small, pickled with each chunk's task)."""

    frame: str
    lower: np.ndarray
    upper: np.ndarray
    revolute: np.ndarray
    limits: np.ndarray  # [lower, upper, stops, revolute], as the compiled kernels read them
    starts: _Codebook  # first attempts: drawn in the central part of the limits
    codebook: _Codebook  # restarts: drawn in the whole limits
    scale: float  # of the rotation in the features (m)
    tol: float
    max_iter: int
    restarts: int

    def project(self, q: np.ndarray) -> np.ndarray:
        """``q`` ``(n, dof)`` brought into the limits as :meth:`JointBox.project` does: a
        revolute value outside them is wrapped by a multiple of 2 pi when that lands inside,
        anything else is clipped."""
        clipped = np.minimum(np.maximum(q, self.lower), self.upper)
        rows = np.flatnonzero(((clipped != q) & self.revolute).any(axis=1))
        if not rows.size:
            return clipped
        q, lower, upper = q[rows], self.lower, self.upper
        with np.errstate(invalid="ignore"):
            wrapped = np.where(
                q < lower, lower + np.mod(q - lower, _TWO_PI), upper - np.mod(upper - q, _TWO_PI)
            )
            inside = (clipped[rows] != q) & self.revolute & (wrapped >= lower) & (wrapped <= upper)
        clipped[rows] = np.where(inside, wrapped, clipped[rows])
        return clipped

    def blocked(self, q: np.ndarray, step: np.ndarray) -> np.ndarray:
        """``(n, dof)``: the joints at a limit that ``step`` pushes further out (a revolute
        joint whose limits span a full turn or more wraps instead, and is never blocked)."""
        stops = ~(self.revolute & (self.upper - self.lower >= _TWO_PI))
        return stops & (((q <= self.lower) & (step < 0)) | ((q >= self.upper) & (step > 0)))

    def nearest(self, targets: np.ndarray) -> np.ndarray:
        """The start configuration whose pose is nearest to each target, ``(n, dof)``."""
        picks = self.starts.reduced_scores(self._features(targets), lambda s: np.argmin(s, 1))
        return self.starts.configurations[picks]

    def ranking(self, targets: np.ndarray) -> np.ndarray:
        """Indices of the ``restarts`` (at least 1) restart-codebook poses nearest to each
        target, nearest first (ties by index), ``(n, max(restarts, 1))``."""
        return self.codebook.reduced_scores(
            self._features(targets), functools.partial(_nearest_first, max(self.restarts, 1))
        )

    def _features(self, targets: np.ndarray) -> np.ndarray:
        return pose_features(targets, self.scale)


def _nearest_first(count: int, scores: np.ndarray) -> np.ndarray:
    """Indices of the ``count`` lowest ``scores`` of each row, lowest first (ties by index)."""
    if count < scores.shape[1]:
        nearest = np.argpartition(scores, count - 1, axis=1)[:, :count]
    else:
        nearest = np.broadcast_to(np.arange(scores.shape[1]), scores.shape)
    chosen = np.take_along_axis(scores, nearest, axis=1)
    order = np.lexsort((nearest, chosen), axis=1)
    return np.take_along_axis(nearest, order, axis=1)


_CODEBOOKS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _codebooks(numeric, size: int, random_state) -> tuple[_Codebook, _Codebook, float]:
    """``(starts, codebook, scale)``: :data:`CODEBOOK_SIZE` first-attempt starts drawn in the
    central :data:`START_SPAN` of each joint's range, then ``size`` restart configurations drawn
    in the whole range, from ``random_state``, and the features' rotation scale (m). Kept on the
    numeric robot for an integer seed (the same numbers each time), drawn afresh for ``None``
    or a Generator (which the draws advance, as without a cache)."""
    cache = _CODEBOOKS.setdefault(numeric, {}) if isinstance(random_state, int) else {}
    entry = cache.get((random_state, size))
    if entry is None:
        box = _joint_box(numeric)
        rng = random_generator(random_state)
        middle = 0.5 * (box.sample_lower + box.sample_upper)
        starts = middle + START_SPAN * (box.sample_many(rng, CODEBOOK_SIZE) - middle)
        configurations = np.concatenate([starts, box.sample_many(rng, size)])
        poses = numeric.fk(configurations)
        scale = rotation_scale(poses[CODEBOOK_SIZE:, :3, 3], 1.0)
        features = pose_features(poses, scale)
        books = []
        for rows in (slice(0, CODEBOOK_SIZE), slice(CODEBOOK_SIZE, None)):
            arrays = (configurations[rows], features[rows], (features[rows] ** 2).sum(axis=1))
            for array in arrays:
                array.setflags(write=False)
            books.append(_Codebook(*arrays))
        entry = cache[random_state, size] = (*books, scale)
    return entry


def _joint_box(numeric) -> JointBox:
    lower, upper = (np.array(column) for column in numeric.joint_limits.T)
    kinds = ["r" if joint.kind == "revolute" else "p" for joint in numeric.chain.joints]
    return JointBox(lower, upper, kinds)


def _problem(numeric, tol: float, max_iter: int, restarts: int, random_state) -> BatchProblem:
    box = _joint_box(numeric)
    starts, codebook, scale = _codebooks(numeric, max(CODEBOOK_SIZE, restarts), random_state)
    return BatchProblem(
        numeric.chain.tool_frame,
        box.lower,
        box.upper,
        box.revolute,
        box.packed_limits,
        starts,
        codebook,
        scale,
        tol,
        max_iter,
        restarts,
    )


def solve_chunk(numeric, targets: np.ndarray, q0: np.ndarray | None, *, problem: BatchProblem):
    """Solve ``(n, 4, 4)`` targets, by lockstep blocks of at most ``LOCKSTEP_ROWS``: the arrays
    ``q``, ``converged``, ``iterations``, ``position_error``, ``orientation_error`` (a task of
    :func:`~moro._numeric.executors.map_chunks`)."""
    n, dof = len(targets), numeric.dof
    out = (np.empty((n, dof)), np.zeros(n, bool), np.zeros(n, np.int64), np.empty(n), np.empty(n))
    kernel = batch_kinematics(numeric)
    closed = closed_form(numeric)
    closed = closed if closed.family.name is not None else None
    for start in range(0, n, LOCKSTEP_ROWS):
        rows = np.arange(start, min(start + LOCKSTEP_ROWS, n))
        guesses = None if q0 is None else q0[rows]
        _solve_block(kernel, problem, closed, targets[rows], guesses, out, rows)
    return out


def _solve_block(kernel, problem: BatchProblem, closed, targets, q0, out: tuple, out_rows) -> None:
    """Solve one block of targets into the rows ``out_rows`` of ``out``: a ``q0`` that meets
    the tolerances is kept, then the closed-form solutions that meet them are taken (both with
    0 iterations); the lockstep iterations solve the rest."""
    groups = []  # (targets of the block, their first guesses)
    left = np.arange(len(targets))
    if q0 is not None:
        left = _keep_solved(kernel, problem, targets, q0, left, out, out_rows)
    if closed is not None and left.size:
        branch, found = _closed_form_starts(closed, targets[left], None if q0 is None else q0[left])
        rows = left[found]
        unsolved = _keep_solved(kernel, problem, targets, branch[found], rows, out, out_rows)
        # left with a tolerance below the closed form's 1e-9 check: iterate from the branch
        groups.append((unsolved, branch[found][np.isin(rows, unsolved)]))
        left = left[~found]
    if left.size:
        groups.append((left, problem.nearest(targets[left]) if q0 is None else q0[left]))
    for rows, first in groups:
        if rows.size:
            Lockstep(kernel, problem, targets[rows], first).run(out, out_rows[rows])


def _keep_solved(kernel, problem, targets, q, rows, out: tuple, out_rows) -> np.ndarray:
    """Write out, with 0 iterations, the targets ``rows`` whose ``q`` (one row each) meets the
    tolerances; returns the other rows."""
    pe2, oe2 = _squared_errors(kernel, problem.frame, targets[rows], q)
    tol2 = problem.tol * problem.tol
    done = (pe2 <= tol2) & (oe2 <= tol2)
    q_out, solved, iterations, position_error, orientation_error = out
    at = out_rows[rows[done]]
    q_out[at], solved[at], iterations[at] = q[done], True, 0
    position_error[at], orientation_error[at] = np.sqrt(pe2[done]), np.sqrt(oe2[done])
    return rows[~done]


def _closed_form_starts(closed, targets: np.ndarray, q0: np.ndarray | None) -> tuple:
    """``(q (n, 6), found (n,))``: for each target the closed-form solution in the joint limits
    nearest to its ``q0`` (Euclidean in joint space, the first branch among equals), or the
    first in branch order without ``q0``; ``found`` is False (and ``q`` NaN) where none is."""
    branches = np.concatenate(  # (n, 8, 6), verified by FK, NaN rows where none
        [
            closed.solve(targets[start : start + CLOSED_FORM_ROWS])
            for start in range(0, len(targets), CLOSED_FORM_ROWS)
        ]
    )
    valid = ~np.isnan(branches[:, :, 0])
    if q0 is None:
        pick = np.argmax(valid, axis=1)
    else:
        gaps = branches - q0[:, None, :]
        pick = np.argmin(np.where(valid, np.add.reduce(gaps * gaps, axis=2), np.inf), axis=1)
    return branches[np.arange(len(targets)), pick], valid.any(axis=1)


def _squared_errors(kernel, frame: str, targets: np.ndarray, q: np.ndarray) -> tuple:
    """``(||p_t - p||^2, ||log(R_t R^T)||^2)`` at ``q`` ``(n, dof)``, each ``(n,)``, computed as
    the lockstep computes them, by kernel chunks of ``CHUNK_ROWS``."""
    pe2, oe2 = np.empty(len(q)), np.empty(len(q))
    for start in range(0, len(q), CHUNK_ROWS):
        rows = slice(start, min(start + CHUNK_ROWS, len(q)))
        columns, p = kernel.pose(q[rows], frame)
        position_residual = targets[rows, :3, 3].T - p
        target_columns = np.ascontiguousarray(targets[rows, :3, :3].transpose(2, 1, 0))
        log = rotation_log_columns(target_columns, columns)
        pe2[rows] = np.add.reduce(position_residual * position_residual)
        oe2[rows] = np.add.reduce(log * log)
    return pe2, oe2


def _starting_guesses(q0: Any, targets: int, dof: int) -> np.ndarray | None:
    """``q0`` as ``(targets, dof)`` first guesses (one ``(dof,)`` guess serves every target)."""
    if q0 is None:
        return None
    q0 = checks.state(q0, "q0", dof)
    if q0.ndim == 1:
        return np.broadcast_to(q0, (targets, dof))
    if len(q0) != targets:
        message = (
            f"q0 has {len(q0)} rows for {targets} targets; expected ({dof},) or ({targets}, {dof})"
        )
        raise InvalidValueError("q0", q0.shape, f"shape ({dof},) or ({targets}, {dof})", message)
    return q0


def _checked_targets(value: Any) -> np.ndarray:
    """``value`` as ``(N, 4, 4)`` rigid transforms (``N`` may be 0), checked by
    :func:`~moro._model.checks.se3_stack`; a single ``(4, 4)`` pose is refused."""
    if isinstance(value, np.ndarray) and value.shape == (0, 4, 4):
        return np.zeros((0, 4, 4))
    stack, single = checks.se3_stack(value, "targets")
    if single:
        message = (
            "targets must have shape (N, 4, 4), got one (4, 4) pose: pass targets[None] for "
            "a batch of one, or use solve_pose_ik"
        )
        raise InvalidValueError("targets", (4, 4), "shape (N, 4, 4)", message)
    return stack


def _checked_options(tol: Any, max_iter: Any, restarts: Any, random_state: Any) -> tuple:
    """The solver options, each checked (a wrong type of number is a ``ValueError``)."""
    return (
        positive_number(tol, "tol", wrong_type=InvalidValueError),
        integer(max_iter, "max_iter", minimum=1, wrong_type=InvalidValueError),
        integer(restarts, "restarts", minimum=0, wrong_type=InvalidValueError),
        checks.random_state(random_state),
    )


def _empty(dof: int) -> PoseIKBatchSolution:
    return PoseIKBatchSolution(np.empty((0, dof)), [], [], [], [])


def solve_pose_ik_batch(
    robot: Robot | NumericRobot,
    targets: ArrayLike,
    *,
    q0: ArrayLike | None = None,
    parameters: Mapping | None = None,
    tol: float = 1e-6,
    max_iter: int = DEFAULT_MAX_ITER,
    restarts: int = DEFAULT_RESTARTS,
    random_state: int | np.random.Generator | None = None,
    executor: Executor | Client | None = None,
) -> PoseIKBatchSolution:
    """Joint values placing the tool at each of ``N`` poses: the closed form where the robot has
    one, damped least squares in lockstep for the rest.

    Target ``k`` is solved when ``||p_k - p(q)|| <= tol`` (m) and ``||log(R_k R(q)^T)|| <= tol``
    (rad), world frame; q stays in the joint limits (revolute values wrapped by 2 pi when they
    fit, else clipped). Each result depends on its target only, whatever the batch or executor
    (steps, damping, starts and restarts: :mod:`moro._ik.batch`).

    Parameters
    ----------
    robot : Robot or NumericRobot
    targets : array_like, shape (N, 4, 4)
        Tool poses in the world frame, rigid transforms (m); ``N`` may be 0.
    q0 : array_like, shape (dof,) or (N, dof), optional
        First guesses (rad or m), brought into the limits: one that meets the tolerances is
        the solution, else the closed-form solution nearest it (robots with a closed form) or
        the start of the iterations; ``None`` takes the first closed-form solution, or starts
        from the nearest pose of a codebook of random configurations.
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols (not for a ``NumericRobot``).
    tol : float
        Position (m) and orientation (rad) tolerance, ``> 0``.
    max_iter : int
        Iterations of one attempt, ``>= 1``.
    restarts : int
        Attempts after the first for a target that is not solved, ``>= 0``.
    random_state : None, int or numpy.random.Generator
        Seed of the codebook (``None``: fresh entropy).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Solves chunks of the targets on its workers (the model is sent once per worker).

    Returns
    -------
    PoseIKBatchSolution
        ``q`` ``(N, dof)``, ``converged``, ``iterations``, ``position_error`` (m) and
        ``orientation_error`` (rad), each ``(N,)``.

    Raises
    ------
    ValueError
        For targets that are not ``(N, 4, 4)`` finite rigid transforms, a ``q0`` of the wrong
        shape or not finite, or an option out of range.
    TypeError
        For a robot, ``random_state`` or ``executor`` of the wrong kind.
    """
    options = _checked_options(tol, max_iter, restarts, random_state)
    executor = checked_executor(executor)
    numeric = numeric_robot(robot, parameters)
    targets = _checked_targets(targets)
    starts = _starting_guesses(q0, len(targets), numeric.dof)
    if not len(targets):
        return _empty(numeric.dof)
    problem = _problem(numeric, *options)
    if starts is not None:
        starts = problem.project(starts)
    task = functools.partial(solve_chunk, problem=problem)
    # iterative solves: one chunk per worker (a chunk's last iterations, its few slowest
    # targets, cost the same whatever its size, so fewer, larger chunks waste less); closed
    # forms cost the same per target, and a few chunks per worker let the transfer of one
    # overlap the work on another (100,000 UR5 targets on 2 processes: 1.62x -> 1.82x)
    per_worker = CHUNKS_PER_WORKER if closed_form(numeric).family.name is not None else 1
    parts = list(map_chunks(executor, task, numeric, [targets, starts], len(targets), per_worker))
    return PoseIKBatchSolution(*(np.concatenate(column) for column in zip(*parts)))
