"""The lockstep iterations of the batch pose IK (:mod:`moro._ik.batch`): every running attempt
of a block of targets takes one damped least-squares step per iteration, in arrays with one
row (or column) per attempt.

The steps and stop rules are stated in the docstring of :mod:`moro._ik.batch`; the numbers are
the constants below. With a C compiler the trial points and the pose residuals with their
Jacobians are computed in C row by row (``adapters/damped_steps.c``, ``adapters/batch_pose.c``),
else in NumPy (:func:`_damped_step`, the batch kernel of
:mod:`moro._numeric.batch_kinematics`): the same numbers to rounding. Either way every step is
element-wise over the rows, so a target's numbers never depend on the others.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from moro._ik.solvers import GIVE_UP_FACTOR, GIVE_UP_WINDOW
from moro._numeric.batch_kinematics import CHUNK_ROWS, rotation_log_columns

if TYPE_CHECKING:
    from moro._ik.batch import BatchProblem

FIRST_DAMPING = 0.1  # lambda of an attempt's first step
DAMPING_SCALE = 0.5
PARALLEL_ATTEMPTS = 4  # attempts of one target run side by side once it restarts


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


def _trial_points_function(problem: BatchProblem):
    """``trial_points(J, e, lam, q, pending) -> q_trial``: :meth:`Lockstep._stepped` of every
    row that is not ``pending`` (``q`` itself for those), computed in C row by row; ``None``
    without a compiled kernel (NumPy then computes them, equal to rounding)."""
    from moro.adapters.ik_kernels import batch_trial_points_kernel

    return batch_trial_points_kernel(problem.limits, len(problem.lower))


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


class Lockstep:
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

    def __init__(self, kernel, problem: BatchProblem, targets: np.ndarray, q: np.ndarray):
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
