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

Every iteration evaluates the pose and the Jacobian of all unsolved targets in one call of the
batch kernel (:meth:`~moro._numeric.batch_kinematics.BatchKinematics.pose_and_jacobian`) and
takes one Levenberg-Marquardt step per target: ``dq = J^T (J J^T + lambda^2 I)^-1 e`` (with
``(J^T J + lambda^2 I)^-1 J^T e`` for fewer than 6 joints), solved by a Cholesky factorisation
written over the whole batch. Each target has its own damping ``lambda`` (first
:data:`FIRST_DAMPING`; times :data:`DAMPING_SCALE` after a step that lowers the error, divided
by it after one that does not, which is then undone). A joint at a limit that the step
pushes further out is left out of that step (its Jacobian column zeroed, the step solved again),
so the other joints still move instead of the clipped step stalling. Solved targets leave the
batch.

Starts and restarts: two *codebooks* of configurations are drawn from
``numpy.random.default_rng(random_state)`` and their tool poses computed once:
:data:`CODEBOOK_SIZE` *starts* uniformly in the central :data:`START_SPAN` of each joint's range
(an unbounded revolute joint's range is [-pi, pi]), then :data:`CODEBOOK_SIZE` restart
configurations uniformly in the whole range. Without ``q0`` (and without a closed-form branch)
a target's first attempt starts from the start whose pose is nearest to it (position and
rotation matrix, the rotation scaled by the spread of the restart codebook's positions); its
restart ``k`` starts from the ``k``-th nearest restart configuration. Once a target has
restarted, up to :data:`PARALLEL_ATTEMPTS` of its attempts run side by side (each ending one
takes the next restart), so the few slow targets do not drag the loop on for long; the target
is solved by its first attempt to meet the tolerances, and ``iterations`` counts the iterations
of all its attempts. An attempt ends, unsolved, after ``max_iter`` iterations or as soon as its
error has not dropped by a factor 1.5 within 4 iterations (the give-up rule of the
single-target solvers' restarts, :mod:`moro._ik.solvers`, here for the last attempt too: a
target out of reach costs a few iterations per attempt, and the lockstep loop runs as long as
its slowest target). A target's numbers therefore depend only on the target, its ``q0`` and
the codebooks, never on the other targets (every step is element-wise over the targets, with no
BLAS product whose rounding depends on the batch size): any split of the batch gives the same
result bit for bit.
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
from moro._ik.solvers import GIVE_UP_FACTOR, GIVE_UP_WINDOW, JointBox
from moro._model import checks
from moro._model.checks import integer, positive_number, random_generator
from moro._numeric.batch_kinematics import CHUNK_ROWS, batch_kinematics, rotation_log_columns
from moro._numeric.executors import checked_executor, map_chunks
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
FIRST_DAMPING = 0.1  # lambda of an attempt's first step
DAMPING_SCALE = 0.5
DEFAULT_RESTARTS = 30
DEFAULT_MAX_ITER = 40  # iterations of one attempt
PARALLEL_ATTEMPTS = 4  # attempts of one target run side by side once it restarts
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
class _Problem:
    """What every chunk of a batch solve shares (small, pickled with each chunk's task)."""

    frame: str
    lower: np.ndarray
    upper: np.ndarray
    revolute: np.ndarray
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


def _problem(numeric, tol: float, max_iter: int, restarts: int, random_state) -> _Problem:
    box = _joint_box(numeric)
    starts, codebook, scale = _codebooks(numeric, max(CODEBOOK_SIZE, restarts), random_state)
    return _Problem(
        numeric.chain.tool_frame,
        box.lower,
        box.upper,
        box.revolute,
        starts,
        codebook,
        scale,
        tol,
        max_iter,
        restarts,
    )


def _gram(vectors: np.ndarray, damping2: np.ndarray) -> list[list[np.ndarray]]:
    """Lower triangle ``A[i][k] = sum(v_i * v_k) + damping2 [i == k]`` of the ``(K, m)`` rows
    ``v_i`` of ``vectors`` ``(rows, K, m)`` (each entry an ``(m,)`` array; sums over the first
    axis, in order; one product buffer for all)."""
    product = np.empty(vectors.shape[1:])
    A = [[None] * len(vectors) for _ in vectors]
    for i, v_i in enumerate(vectors):
        for k in range(i + 1):
            np.multiply(v_i, vectors[k], out=product)
            A[i][k] = np.add.reduce(product)
        A[i][i] += damping2
    return A


def _cholesky_solve(A: list[list[np.ndarray]], b: list[np.ndarray]) -> np.ndarray:
    """``x`` ``(size, m)`` with ``A x = b`` for ``m`` symmetric positive definite systems given
    by their lower triangles (lists of ``(m,)`` arrays, overwritten); NaN where a system is not
    positive definite in floating point."""
    size = len(b)
    L = A  # L[i][j] takes the place of A[i][j] once computed
    inverse = [None] * size  # 1 / L[i][i]
    product = np.empty_like(b[0])
    with np.errstate(invalid="ignore", divide="ignore"):
        for i in range(size):
            for j in range(i + 1):
                s = A[i][j]
                for k in range(j):
                    s -= np.multiply(L[i][k], L[j][k], out=product)
                if i == j:
                    inverse[i] = 1.0 / np.sqrt(s)
                else:
                    s *= inverse[j]
        z = []
        for i in range(size):
            s = b[i].copy()
            for k in range(i):
                s -= np.multiply(L[i][k], z[k], out=product)
            s *= inverse[i]
            z.append(s)
        x = [None] * size
        for i in reversed(range(size)):
            s = z[i]
            for k in range(i + 1, size):
                s -= np.multiply(L[k][i], x[k], out=product)
            s *= inverse[i]
            x[i] = s
    return np.array(x)


def _damped_step(J: np.ndarray, e: np.ndarray, damping2: np.ndarray) -> np.ndarray:
    """Levenberg-Marquardt steps ``(dof, m)`` of component-major ``J`` ``(6, dof, m)`` and
    ``e`` ``(6, m)``: ``J^T (J J^T + l^2 I)^-1 e`` for 6 joints or more, else
    ``(J^T J + l^2 I)^-1 J^T e`` (the same step, on the smaller system)."""
    rows, dof = J.shape[:2]
    if dof >= rows:
        y = _cholesky_solve(_gram(J, damping2), list(e))
        return np.add.reduce(J * y[:, None, :])
    gradient = [np.add.reduce(J[:, i] * e) for i in range(dof)]
    return _cholesky_solve(_gram(J.transpose(1, 0, 2), damping2), gradient)


def _trial_points_function(problem: _Problem):
    """``trial_points(J, e, lam, q, pending) -> q_trial``: :meth:`_Lockstep._stepped` of every
    row that is not ``pending`` (``q`` itself for those), computed in C row by row; ``None``
    without a compiled kernel (NumPy then computes them, equal to rounding)."""
    from moro.adapters.ik_kernels import batch_trial_points_kernel

    stops = ~(problem.revolute & (problem.upper - problem.lower >= _TWO_PI))
    flags = [stops.astype(float), problem.revolute.astype(float)]
    limits = np.concatenate([problem.lower, problem.upper, *flags])
    return batch_trial_points_kernel(limits, len(problem.lower))


def _pose_errors_function(kernel, frame: str):
    """``errors(q, target_p, target_columns) -> (e, J)``: the residuals ``[p_t - p; log(R_t
    R^T)]`` ``(6, m)`` and world Jacobians ``(6, dof, m)`` of ``frame`` at ``q`` ``(m, dof)``,
    computed in C row by row; ``None`` without a compiled kernel (the NumPy batch kernel
    ``kernel`` and :func:`rotation_log_columns` then give them)."""
    from moro._ik.compiled_lm import chain_array
    from moro.adapters.ik_kernels import batch_pose_errors_kernel

    chain, parent = chain_array(kernel, frame)
    return batch_pose_errors_kernel(chain, len(kernel.placements), parent)


# the arrays of a lockstep solve with one entry per attempt (row), and their row axis
_ROW_AXES = {
    "index": 0,
    "targets": 0,
    "target_columns": 2,
    "target_p": 1,
    "q": 0,
    "e": 1,
    "J": 2,
    "err2": 0,
    "pe2": 0,
    "oe2": 0,
    "lam": 0,
    "pending": 0,
    "steps": 0,
    "reference": 0,
    "since": 0,
}


def _first_of_each(owners: np.ndarray) -> np.ndarray:
    """Positions of the first entry of each distinct value of ``owners``, in order."""
    return np.unique(owners, return_index=True)[1]


class _Lockstep:
    """The running attempts of one block of targets, one row (or column) of every array each.

    A target runs one attempt at first; once it has to restart, up to
    :data:`PARALLEL_ATTEMPTS` of its attempts run side by side (the next codebook ranks), so
    its last iterations are shared by several attempts instead of following each other; the
    target is solved by its first attempt (in rank order) that meets the tolerances. Rows
    ``index`` name their target; ``q``, ``e``, ``J``, ``err2`` (``pe2 + oe2``) hold an
    attempt's accepted state, ``pending`` a new attempt whose start is yet to be evaluated.
    The per-target arrays (``next_attempt``, ``live``, ``best_*``, ``iterations``, ``ranks``)
    are indexed by target.
    """

    def __init__(self, kernel, problem: _Problem, targets: np.ndarray, q: np.ndarray):
        n, dof = q.shape
        self.kernel, self.problem = kernel, problem
        self.index = np.arange(n)
        self.targets = targets
        self.target_columns = np.ascontiguousarray(targets[:, :3, :3].transpose(2, 1, 0))
        self.target_p = np.ascontiguousarray(targets[:, :3, 3].T)
        self.q, self.best_q = q.copy(), q.copy()
        self.e, self.J = np.zeros((6, n)), np.zeros((6, dof, n))
        for name in ("err2", "pe2", "oe2", "reference", "best_err2", "best_pe2", "best_oe2"):
            setattr(self, name, np.full(n, np.inf))
        self.lam = np.full(n, FIRST_DAMPING)
        self.pending = np.ones(n, dtype=bool)
        self.steps, self.since, self.iterations = (np.zeros(n, dtype=np.int64) for _ in range(3))
        self.next_attempt, self.live = np.ones(n, dtype=np.int64), np.ones(n, dtype=np.int64)
        self.solved = np.zeros(n, dtype=bool)
        self.ranks = np.full((n, max(problem.restarts, 1)), -1, dtype=np.int64)  # on demand
        self.trial_points = _trial_points_function(problem)
        self.pose_errors = _pose_errors_function(kernel, problem.frame)

    def run(self, out: tuple, out_rows: np.ndarray) -> None:
        """Iterate until every target is solved or out of attempts; write target ``k`` into
        row ``out_rows[k]`` of ``out``."""
        while self.index.size:
            q_trial = self._candidates()
            if self.pose_errors is None:
                columns, p, J = self._evaluate(q_trial)
                position_residual = self.target_p - p
                log = rotation_log_columns(self.target_columns, columns)
            else:  # the same numbers in C, to rounding
                e, J = self.pose_errors(q_trial, self.target_p, self.target_columns)
                position_residual, log = e[:3], e[3:]
            self._update(q_trial, position_residual, log, J)
            self._stop_or_restart(out, out_rows)

    def _evaluate(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose (component-major) and Jacobian at ``q``, by kernel chunks of ``CHUNK_ROWS``."""
        kernel, frame, n = self.kernel, self.problem.frame, len(q)
        if n <= CHUNK_ROWS:
            return kernel.pose_and_jacobian(q, frame)
        columns, p, J = np.empty((3, 3, n)), np.empty((3, n)), np.empty((6, q.shape[1], n))
        for start in range(0, n, CHUNK_ROWS):
            rows = slice(start, min(start + CHUNK_ROWS, n))
            columns[..., rows], p[:, rows], J[..., rows] = kernel.pose_and_jacobian(q[rows], frame)
        return columns, p, J

    def _candidates(self) -> np.ndarray:
        """The next point of every attempt: a damped step, or a new attempt's start (whose
        point is its start: no step is solved for it)."""
        if self.trial_points is not None:  # the same points in C, to rounding
            return self.trial_points(self.J, self.e, self.lam, self.q, self.pending)
        if not self.pending.any():
            return self._stepped(self.q, self.J, self.e, self.lam)
        q_trial = self.q.copy()
        rows = np.flatnonzero(~self.pending)
        if rows.size:
            J, e, lam = self.J[:, :, rows], self.e[:, rows], self.lam[rows]
            q_trial[rows] = self._stepped(self.q[rows], J, e, lam)
        return q_trial

    def _stepped(self, q, J, e, lam) -> np.ndarray:
        """``q`` ``(m, dof)`` after its damped steps, brought into the limits."""
        with np.errstate(invalid="ignore", over="ignore"):
            step = _damped_step(J, e, lam * lam)
            blocked = self.problem.blocked(q, step.T)
            rows = np.flatnonzero(blocked.any(axis=1))
            if rows.size:  # step again without the joints that a limit stops
                J = J[:, :, rows] * ~blocked[rows].T
                step[:, rows] = _damped_step(J, e[:, rows], lam[rows] ** 2)
            return self.problem.project(q + step.T)

    def _update(self, q_trial, position_residual, log, J) -> None:
        """Accept the points that lower the error (and every new start), adapt the damping."""
        pe2 = np.add.reduce(position_residual * position_residual)
        oe2 = np.add.reduce(log * log)
        err2 = np.fmin(pe2 + oe2, np.inf)  # NaN (a pose that overflowed) counts as inf
        pending = self.pending
        accepted = (err2 < self.err2) | pending
        self.q = np.where(accepted[:, None], q_trial, self.q)
        self.e = np.where(accepted, np.concatenate([position_residual, log]), self.e)
        np.copyto(self.J, J, where=accepted)
        self.err2 = np.where(accepted, err2, self.err2)
        self.pe2, self.oe2 = np.where(accepted, pe2, self.pe2), np.where(accepted, oe2, self.oe2)
        damping = np.where(accepted, self.lam * DAMPING_SCALE, self.lam / DAMPING_SCALE)
        self.lam = np.where(pending, FIRST_DAMPING, damping)
        stepped = ~pending
        self.steps += stepped
        self.iterations += np.bincount(self.index, stepped, len(self.iterations)).astype(np.int64)
        self.pending = np.zeros_like(pending)
        tol2 = self.problem.tol * self.problem.tol
        self.solved = accepted & (pe2 <= tol2) & (oe2 <= tol2)
        error = np.sqrt(self.err2)
        dropped = error * GIVE_UP_FACTOR < self.reference
        self.reference = np.where(dropped, error, self.reference)
        self.since = np.where(dropped, 0, self.since + 1)

    def _keep_best(self, rows: np.ndarray) -> None:
        """Remember the attempts ``rows`` (in row order) where they beat their target's best:
        the lowest error, the first row among equals."""
        order = rows[np.lexsort((rows, self.err2[rows]))]
        order = order[_first_of_each(self.index[order])]
        owners = self.index[order]
        better = self.err2[order] < self.best_err2[owners]
        order, owners = order[better], owners[better]
        self.best_q[owners] = self.q[order]
        for name in ("err2", "pe2", "oe2"):
            getattr(self, "best_" + name)[owners] = getattr(self, name)[order]

    def _stop_or_restart(self, out: tuple, out_rows: np.ndarray) -> None:
        """Write out solved targets, restart (and add) attempts, drop the finished ones."""
        problem = self.problem
        if self.solved.any():
            rows = np.flatnonzero(self.solved)
            rows = rows[_first_of_each(self.index[rows])]  # a target's first solved attempt
            self.best_err2[self.index[rows]] = -1.0  # solved: no other attempt is better
            self._write(rows, out, out_rows)
        dead = self.best_err2[self.index] < 0  # attempts of solved targets
        ended = ~dead & ((self.since >= GIVE_UP_WINDOW) | (self.steps >= problem.max_iter))
        if ended.any():
            rows = np.flatnonzero(ended)
            self._keep_best(rows)
            dead |= self._restart(rows)
        if ended.any() or dead.any():
            self._regroup(np.flatnonzero(~dead))
            self._finish_exhausted(out, out_rows)

    def _restart(self, rows: np.ndarray) -> np.ndarray:
        """Give the ended attempts ``rows`` their target's next attempt numbers (in row order);
        returns the mask of rows left without one."""
        owners = self.index[rows]
        order = np.argsort(owners, kind="stable")
        rows, owners = rows[order], owners[order]
        group_start = np.searchsorted(owners, owners)  # first position of each row's target
        attempts = self.next_attempt[owners] + np.arange(len(rows)) - group_start
        np.add.at(self.next_attempt, owners, 1)
        alive = attempts <= self.problem.restarts
        self._start_attempts(rows[alive], attempts[alive])
        dead = np.zeros(len(self.index), dtype=bool)
        dead[rows[~alive]] = True
        np.subtract.at(self.live, owners[~alive], 1)
        return dead

    def _start_attempts(self, rows: np.ndarray, attempts: np.ndarray) -> None:
        """Put attempt numbers ``attempts`` (``>= 1``) on the rows ``rows``: codebook starts."""
        owners = self.index[rows]
        fresh = np.unique(owners[self.ranks[owners, 0] < 0])
        if fresh.size:
            self.ranks[fresh] = self.problem.ranking(self.targets[_first_rows(self.index, fresh)])
        self.q[rows] = self.problem.codebook.configurations[self.ranks[owners, attempts - 1]]
        self.pending[rows] = True
        for name in ("err2", "reference"):
            getattr(self, name)[rows] = np.inf
        self.since[rows] = self.steps[rows] = 0

    def _regroup(self, keep: np.ndarray) -> None:
        """Keep the rows ``keep`` and add attempts to the targets that have restarted and run
        fewer than PARALLEL_ATTEMPTS (one gather of every row array)."""
        index = self.index[keep]
        owners = np.unique(index)
        want = np.minimum(
            PARALLEL_ATTEMPTS - self.live[owners],
            self.problem.restarts + 1 - self.next_attempt[owners],
        )
        want[self.next_attempt[owners] < 2] = 0  # a target still on its first attempt
        owners = np.repeat(owners, np.maximum(want, 0))
        if len(keep) == len(self.index) and not owners.size:
            return
        rows = np.concatenate([keep, keep[_first_rows(index, owners)]])
        for name, axis in _ROW_AXES.items():
            setattr(self, name, np.take(getattr(self, name), rows, axis=axis))
        self.solved = np.zeros(len(rows), dtype=bool)
        if owners.size:
            group_start = np.searchsorted(owners, owners)
            attempts = self.next_attempt[owners] + np.arange(len(owners)) - group_start
            np.add.at(self.next_attempt, owners, 1)
            np.add.at(self.live, owners, 1)
            self._start_attempts(np.arange(len(keep), len(rows)), attempts)

    def _finish_exhausted(self, out: tuple, out_rows: np.ndarray) -> None:
        """Write out the targets whose attempts have all ended unsolved."""
        exhausted = np.flatnonzero(
            (self.live == 0) & (self.next_attempt > self.problem.restarts) & (self.best_err2 >= 0)
        )
        if exhausted.size:
            self.best_err2[exhausted] = -1.0  # written
            self._write_best(exhausted, out, out_rows)

    def _write(self, rows: np.ndarray, out: tuple, out_rows: np.ndarray) -> None:
        """Write out the solved attempts ``rows`` (one per target)."""
        q, solved, iterations, position_error, orientation_error = out
        targets = self.index[rows]
        at = out_rows[targets]
        q[at] = self.q[rows]
        solved[at] = True
        iterations[at] = self.iterations[targets]
        position_error[at] = np.sqrt(self.pe2[rows])
        orientation_error[at] = np.sqrt(self.oe2[rows])

    def _write_best(self, targets: np.ndarray, out: tuple, out_rows: np.ndarray) -> None:
        """Write out the best attempts of unsolved ``targets``."""
        q, solved, iterations, position_error, orientation_error = out
        at = out_rows[targets]
        q[at] = self.best_q[targets]
        solved[at] = False
        iterations[at] = self.iterations[targets]
        position_error[at] = np.sqrt(self.best_pe2[targets])
        orientation_error[at] = np.sqrt(self.best_oe2[targets])


def _first_rows(index: np.ndarray, owners: np.ndarray) -> np.ndarray:
    """For each entry of ``owners``, the first row of ``index`` that belongs to it."""
    order = np.argsort(index, kind="stable")
    return order[np.searchsorted(index[order], owners)]


def solve_chunk(numeric, targets: np.ndarray, q0: np.ndarray | None, *, problem: _Problem):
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


def _solve_block(kernel, problem: _Problem, closed, targets, q0, out: tuple, out_rows) -> None:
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
            _Lockstep(kernel, problem, targets[rows], first).run(out, out_rows[rows])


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
    # one chunk per worker: a chunk's last iterations (its few slowest targets) cost the same
    # whatever its size, so fewer, larger chunks waste less
    parts = list(map_chunks(executor, task, numeric, [targets, starts], len(targets), 1))
    return PoseIKBatchSolution(*(np.concatenate(column) for column in zip(*parts)))
