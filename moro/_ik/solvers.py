"""The iterative inverse-kinematics kernels: Newton, Levenberg-Marquardt and CCD.

They work on NumPy arrays only (q in rad or m, shape ``(dof,)``) and on a *task* from
:mod:`moro._numeric.resolver` (``evaluate(q) -> (residual, error, converged)``, ``jacobian()``).
Inputs are validated by :mod:`moro.inverse_kinematics`; these loops only count, stop and report
which of the message constants applies. They never raise on trouble while iterating, only for a
non-finite evaluation at the initial guess.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from moro._ik.results import (
    MSG_CONVERGED,
    MSG_MAX_ITER,
    MSG_NUMERICAL_CCD,
    MSG_NUMERICAL_FK,
    MSG_NUMERICAL_JACOBIAN,
    MSG_NUMERICAL_UPDATE,
    MSG_STAGNATED_STEP,
    MSG_TIME_BUDGET,
)
from moro._ik.settings import IKSettings
from moro._model.checks import is_finite
from moro.errors import InvalidValueError

TWO_PI = 2.0 * math.pi
_INF = math.inf
_SAMPLING_SPAN = {"r": TWO_PI, "p": 2.0}  # width of the random-guess interval of an unbounded joint


class Task(Protocol):
    """What the kernels ask of a task (:mod:`moro._ik.tasks`): the residual, its norm and the
    convergence test at ``q``, then the Jacobian of the residual at the ``q`` last evaluated."""

    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, float, bool]: ...

    def jacobian(self) -> np.ndarray: ...


@dataclass
class Attempt:
    """Outcome of one solve from one initial guess."""

    q: np.ndarray
    converged: bool
    iterations: int
    message: str
    error: float


Kernel = Callable[[Task, np.ndarray, "JointBox", IKSettings, bool], Attempt]


def _wrapped(value: float, lower: float, upper: float) -> float | None:
    """``value + 2 pi k`` inside ``[lower, upper]`` nearest to ``value`` (outside them), if any."""
    if value < lower:
        wrapped = lower + (value - lower) % TWO_PI
    else:
        wrapped = upper - (upper - value) % TWO_PI
    return wrapped if lower <= wrapped <= upper else None


class JointBox:
    """Joint limits ``lower <= q <= upper`` (bounds may be infinite) and how trial points enter.

    A revolute value outside its limits is first wrapped by a multiple of 2 pi into them when
    one fits (the representative nearest to the value); anything still outside is clipped.
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray, joint_types: list[str]) -> None:
        self.lower, self.upper = lower, upper
        revolute = np.array([kind == "r" for kind in joint_types], dtype=bool)
        self.revolute = revolute
        self.identity = np.eye(lower.size)
        self._stops = (~(revolute & (upper - lower >= TWO_PI))).tolist()
        self._held_masks: dict[tuple[int, ...], tuple] = {}
        self.wraps = bool(revolute.any())
        # plain floats and bools for the per-joint wrap of project and project_joint
        self._bounds = list(zip(lower.tolist(), upper.tolist(), revolute.tolist()))
        span = np.array([_SAMPLING_SPAN.get(kind, 2.0) for kind in joint_types])
        finite_lower, finite_upper = np.isfinite(lower), np.isfinite(upper)
        self.sample_lower = np.where(
            finite_lower, lower, np.where(finite_upper, upper - span, -span / 2)
        )
        self.sample_upper = np.where(finite_upper, upper, self.sample_lower + span)

    @functools.cached_property
    def packed_limits(self) -> np.ndarray:
        """``[lower, upper, stops, revolute]`` (``(4 dof,)``, 1.0 / 0.0 for the flags) as the
        compiled kernels read the limits; ``stops`` is 0.0 for a revolute joint whose limits
        span a full turn or more (it wraps, and is never held at a limit)."""
        flags = [np.array(self._stops, dtype=float), self.revolute.astype(float)]
        return np.concatenate([self.lower, self.upper, *flags])

    def project(self, q: np.ndarray) -> np.ndarray:
        """``q`` wrapped (revolute joints) and clipped into the limits, as a new array."""
        projected, moved, _ = self.project_with_contacts(q)
        return projected if moved else q.copy()

    def project_with_contacts(self, q: np.ndarray) -> tuple[np.ndarray, bool, list[int]]:
        """:meth:`project` (``q`` itself when it is within the limits), whether it changed ``q``
        (a joint wrapped or clipped) and the joints it clipped onto a limit."""
        bounds = self._bounds
        values = q.tolist()
        for value, (lower, upper, _) in zip(values, bounds):  # floats: cheaper than arrays
            if not lower <= value <= upper:
                break
        else:
            return q, False, []
        clipped = np.minimum(np.maximum(q, self.lower), self.upper)
        contacts = []
        for i in (clipped != q).nonzero()[0].tolist():  # the few joints outside their limits
            lower, upper, revolute = bounds[i]
            wrapped = _wrapped(values[i], lower, upper) if revolute else None
            if wrapped is None:
                contacts.append(i)
            else:
                clipped[i] = wrapped
        return clipped, True, contacts

    def contacts(self, q: np.ndarray) -> list[int]:
        """The joints of ``q`` at one of their limits (or beyond)."""
        return [
            i
            for i, (value, (lower, upper, _)) in enumerate(zip(q.tolist(), self._bounds))
            if not lower < value < upper
        ]

    def blocked(self, q: np.ndarray, dq: np.ndarray, contacts: list[int]) -> list[int]:
        """The joints of ``contacts`` (at a limit) that the step ``dq`` pushes further out; a
        revolute joint whose limits span a full turn or more wraps, and never blocks."""
        held = []
        for i in contacts:
            lower, upper, _ = self._bounds[i]
            step, value = dq.item(i), q.item(i)
            if self._stops[i] and ((step < 0 and value <= lower) or (step > 0 and value >= upper)):
                held.append(i)
        return held

    def held_masks(self, held: list[int]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For the joints ``held`` out of a step: the ``(dof, dof)`` mask of ``J^T J`` that
        zeroes their rows and columns, the identity on them (a diagonal that keeps the system
        positive definite; their gradient is zero, so their step too) and the ``(dof,)`` mask of
        the gradient (made once per set of joints)."""
        key = tuple(held)
        masks = self._held_masks.get(key)
        if masks is None:
            free = np.ones(self.lower.size)
            free[held] = 0.0
            masks = self._held_masks[key] = (np.outer(free, free), np.diag(1.0 - free), free)
        return masks

    def project_joint(self, q: np.ndarray, i: int, value: float) -> None:
        """Set ``q[i]`` to ``value`` wrapped and clipped like :meth:`project`."""
        lower, upper, revolute = self._bounds[i]
        if revolute and not lower <= value <= upper:
            wrapped = _wrapped(value, lower, upper)
            if wrapped is not None:
                q[i] = wrapped
                return
        q[i] = min(max(value, lower), upper)

    def sample_many(self, rng: np.random.Generator, count: int) -> np.ndarray:
        """``count`` guesses as by :meth:`sample`, ``(count, dof)``, the same random numbers."""
        return self.sample_lower + (self.sample_upper - self.sample_lower) * rng.random(
            (count, self.lower.size)
        )

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A uniform random guess in the limits (unbounded revolute joints in [-pi, pi]).

        Equal to ``rng.uniform(lower, upper)`` for finite limits; an unbounded side is replaced
        by the finite one -/+ 2 pi (revolute) or 2 m (prismatic), or by +-pi / +-1 m.
        """
        return self.sample_lower + (self.sample_upper - self.sample_lower) * rng.random(
            self.lower.size
        )


# An attempt that a restart follows gives up (as stagnated) when its best error has not
# dropped by GIVE_UP_FACTOR within the last GIVE_UP_WINDOW iterations, or after
# GIVE_UP_ITERATIONS iterations: hopeless attempts cost a few iterations instead of max_iter.
GIVE_UP_WINDOW = 4
GIVE_UP_FACTOR = 1.5
GIVE_UP_ITERATIONS = 40
# The adaptive LM sets lambda to at most ERROR_DAMPING times the error at the start and after
# each accepted step (1 / m, 1 / rad; a rejected step still divides lambda by damping_scale).
ERROR_DAMPING = 0.1


class _StopRules:
    """Stagnation counters, the iteration limit and the deadline, checked after each completed
    iteration.

    With ``give_up`` (an attempt that a restart follows) the attempt also stops, as stagnated,
    by the GIVE_UP_* rule above (``best_error`` is the lowest error so far). Past
    ``settings.deadline`` (``time.monotonic()``) it stops with ``MSG_TIME_BUDGET``.
    """

    __slots__ = (
        "deadline",
        "error_change_tol",
        "errors",
        "give_up",
        "history",
        "lm",
        "max_iter",
        "stagnated",
        "stagnation_iterations",
        "step_tol",
        "steps",
    )

    def __init__(self, settings: IKSettings, lm: bool, give_up: bool, start_error: float) -> None:
        self.lm, self.give_up = lm, give_up
        self.step_tol, self.error_change_tol = settings.step_tol, settings.error_change_tol
        self.stagnation_iterations, self.max_iter = (
            settings.stagnation_iterations,
            settings.max_iter,
        )
        self.stagnated = settings.stagnation_message
        self.deadline = settings.deadline
        self.steps = self.errors = 0
        self.history = [start_error] if give_up else None

    def check(
        self,
        iterations: int,
        step: float,
        improvement: float,
        accepted: bool = True,
        best_error: float = _INF,
    ) -> str | None:
        step_tol = self.step_tol
        self.steps = self.steps + 1 if step_tol > 0 and step <= step_tol else 0
        self.errors = self.errors + 1 if improvement <= self.error_change_tol else 0
        n = self.stagnation_iterations
        if self.steps >= n and (accepted or not self.lm or n > 1):
            return MSG_STAGNATED_STEP
        if self.errors >= n:
            return self.stagnated
        if iterations >= self.max_iter:
            return MSG_MAX_ITER
        if self.deadline is not None and time.monotonic() >= self.deadline:
            return MSG_TIME_BUDGET
        history = self.history
        if history is not None:
            history.append(best_error)
            if iterations >= GIVE_UP_ITERATIONS or (
                iterations >= GIVE_UP_WINDOW
                and best_error * GIVE_UP_FACTOR > history[iterations - GIVE_UP_WINDOW]
            ):
                return self.stagnated
        return None


def _jacobian_matrix(task: Task, dof: int) -> Callable[[], np.ndarray]:
    """``task.jacobian`` as a ``(rows, dof)`` matrix, for one joint too (the engine may give the
    single column of a 1-joint robot as a vector: hostile-inputs A1)."""
    if dof > 1:
        return task.jacobian
    return lambda: np.reshape(task.jacobian(), (-1, 1))


def _initial(task: Task, q: np.ndarray, jacobian: Callable[[], np.ndarray] | None) -> tuple:
    """Residual, error, convergence and Jacobian (``jacobian()``, when given) at the initial guess.

    Raises :class:`~moro.errors.InvalidValueError` when they are not finite there.
    """
    r, error, converged = task.evaluate(q)
    if not math.isfinite(error):
        message = f"the forward kinematics at the initial guess q0 = {q.tolist()} is not finite"
        raise InvalidValueError("q0", q.tolist(), "a guess with finite kinematics", message)
    if converged or jacobian is None:
        return r, error, converged, None
    J = jacobian()
    if not is_finite(J):
        message = f"the Jacobian at the initial guess q0 = {q.tolist()} is not finite"
        raise InvalidValueError("q0", q.tolist(), "a guess with a finite Jacobian", message)
    return r, error, converged, J


_LAPACK: list = []  # [dposv, dgesv], imported on first use (SciPy is not loaded by ``import moro``)


def _lapack():
    if not _LAPACK:
        from scipy.linalg.lapack import dgesv, dposv

        _LAPACK.extend((dposv, dgesv))
    return _LAPACK


def _pseudo_inverse_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``pinv(A) b``, NaN when the SVD itself fails (non-finite input)."""
    try:
        return np.linalg.pinv(A) @ b
    except np.linalg.LinAlgError:
        return np.full(A.shape[1], np.nan)


def _bad_gradient_message(J: np.ndarray, JtJ: np.ndarray, g: np.ndarray) -> str | None:
    """Why ``g = J^T r`` has a non-finite squared norm: non-finite entries in ``J`` (which always
    reach ``g``), an overflow of ``J^T J`` or ``g`` (a hopeless step), or ``None`` when only the
    squared norm overflowed."""
    if not np.isfinite(J).all():
        return MSG_NUMERICAL_JACOBIAN
    if not (np.isfinite(JtJ).all() and np.isfinite(g).all()):
        return MSG_NUMERICAL_UPDATE
    return None


def levenberg_marquardt(
    task: Task, q: np.ndarray, box: JointBox, settings: IKSettings, give_up: bool = False
) -> Attempt:
    """LM: ``dq = (J^T J + lambda^2 I)^-1 J^T r``; accept iff the error strictly drops.

    An accepted step multiplies ``lambda`` by ``damping_scale``, a rejected one (q unchanged,
    still an iteration) divides it. With ``settings.adaptive_lm`` the joints at a limit that
    ``dq`` pushes further out (:meth:`JointBox.blocked`) are left out of the step (their
    columns of ``J`` zeroed, the step solved again), so that the others still move, and
    ``lambda`` is brought down to ``ERROR_DAMPING * e`` (:data:`ERROR_DAMPING`, ``e`` the
    error) at the start and after each accepted step (Gauss-Newton steps near a solution,
    where the error then drops quadratically). ``give_up``: see :class:`_StopRules`.
    """
    dposv = _lapack()[0]
    jacobian = _jacobian_matrix(task, q.size)
    r, error, converged, J = _initial(task, q, jacobian)
    if converged:
        return Attempt(q, True, 0, MSG_CONVERGED, error)
    rules = _StopRules(settings, True, give_up, error)
    check, evaluate, project = rules.check, task.evaluate, box.project_with_contacts
    identity, sqrt = box.identity, math.sqrt
    adaptive = settings.adaptive_lm
    contacts = box.contacts(q) if adaptive else []
    JtJ, g = J.T.dot(J), J.T.dot(r)
    if not g.dot(g) < _INF:  # NaN or inf in J always reaches g
        message = _bad_gradient_message(J, JtJ, g)
        if message is not None:
            return Attempt(q, False, 0, message, error)
    lam, scale = settings.damping, settings.damping_scale
    if adaptive:
        lam = min(lam, ERROR_DAMPING * error)
    iterations = 0
    while True:
        lam2 = lam * lam
        if not 0.0 <= lam2 < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_UPDATE, error)
        A = JtJ + lam2 * identity
        dq = _damped_step(dposv, A, g)
        held = box.blocked(q, dq, contacts) if contacts else contacts
        if held:  # the step without the held joints: their rows and columns of J^T J zeroed
            mask, held_identity, free = box.held_masks(held)
            dq = _damped_step(dposv, A * mask + held_identity, g * free)
        dq2 = dq.dot(dq)
        if not dq2 < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_UPDATE, error)
        q_trial, moved, clipped = project(q + dq)
        r_trial, error_trial, converged_trial = evaluate(q_trial)
        if not error_trial < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_FK, error)
        iterations += 1
        accepted = error_trial < error
        if accepted:
            if moved:
                difference = q_trial - q
                step = sqrt(difference.dot(difference))
            else:  # the joint update is dq (up to the rounding of q + dq)
                step = sqrt(dq2)
            improvement = error - error_trial
            q, r, error = q_trial, r_trial, error_trial
            if adaptive:  # the held joints did not move: still at their limits
                contacts = clipped + held if held else clipped
            lam *= scale
            if adaptive:
                lam = min(lam, ERROR_DAMPING * error)
            if converged_trial:
                return Attempt(q, True, iterations, MSG_CONVERGED, error)
            J = jacobian()
            JtJ, g = J.T.dot(J), J.T.dot(r)
            if not g.dot(g) < _INF:
                message = _bad_gradient_message(J, JtJ, g)
                if message is not None:
                    return Attempt(q, False, iterations, message, error)
        else:
            step = improvement = 0.0
            lam /= scale
        stop = check(iterations, step, improvement, accepted, error)
        if stop is not None:
            return Attempt(q, False, iterations, stop, error)


def _damped_step(dposv, A: np.ndarray, g: np.ndarray) -> np.ndarray:
    """``A^-1 g`` for the damped normal matrix ``A``: Cholesky (LAPACK ``dposv``), else the
    pseudo-inverse when ``A`` is not positive definite in floating point."""
    _, dq, info = dposv(A, g)
    return dq if info == 0 else _pseudo_inverse_solve(A, g)


def newton(
    task: Task, q: np.ndarray, box: JointBox, settings: IKSettings, give_up: bool = False
) -> Attempt:
    """Newton-Raphson: ``dq = solve(J, r)`` for square ``J`` (pinv if singular), else ``pinv(J) r``.

    Every step is taken. ``give_up``: see :class:`_StopRules`.
    """
    dgesv = _lapack()[1]
    jacobian = _jacobian_matrix(task, q.size)
    r, error, converged, J = _initial(task, q, jacobian)
    best_error = error
    if converged:
        return Attempt(q, True, 0, MSG_CONVERGED, error)
    rules = _StopRules(settings, False, give_up, error)
    square = J.shape[0] == J.shape[1]
    iterations = 0
    while True:
        if square:
            _, _, dq, info = dgesv(J, r)
            if info != 0:
                dq = _pseudo_inverse_solve(J, r)
        else:
            dq = _pseudo_inverse_solve(J, r)
        if not dq.dot(dq) < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_UPDATE, error)
        q_next = box.project(q + dq)
        r_next, error_next, converged = task.evaluate(q_next)
        if not error_next < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_FK, error)
        iterations += 1
        difference = q_next - q
        step, improvement = math.sqrt(difference.dot(difference)), error - error_next
        q, r, error = q_next, r_next, error_next
        if converged:
            return Attempt(q, True, iterations, MSG_CONVERGED, error)
        J = jacobian()
        if not np.isfinite(J).all():
            return Attempt(q, False, iterations, MSG_NUMERICAL_JACOBIAN, error)
        best_error = min(best_error, error)
        stop = rules.check(iterations, step, improvement, True, best_error)
        if stop is not None:
            return Attempt(q, False, iterations, stop, error)


def _rotation_towards(axis, origin, p, target) -> float | None:
    """Signed angle about ``axis`` taking ``p - origin`` towards ``target - origin`` (projected
    onto the plane normal to the axis); ``None`` if a projection is shorter than 1e-12."""
    v1, v2 = p - origin, target - origin
    v1 = v1 - v1.dot(axis) * axis
    v2 = v2 - v2.dot(axis) * axis
    if math.sqrt(v1.dot(v1)) <= 1e-12 or math.sqrt(v2.dot(v2)) <= 1e-12:
        return None
    return math.atan2(np.cross(v1, v2).dot(axis), v1.dot(v2))


def cyclic_coordinate_descent(
    model: Any,
    task: Task,
    q: np.ndarray,
    box: JointBox,
    settings: IKSettings,
    give_up: bool = False,
) -> Attempt:
    """CCD: one iteration sweeps joints n..1, each update wrapped/clipped at once.

    Revolute joint ``i`` turns about its axis by the angle from ``p - o`` to ``target - o``
    (projected normal to the axis); prismatic joint ``i`` slides by ``axis . (target - p)``.
    ``give_up``: see :class:`_StopRules`.
    """
    target = task.target
    _, error, converged, _ = _initial(task, q, None)
    best_error = error
    if converged:
        return Attempt(q, True, 0, MSG_CONVERGED, error)
    rules = _StopRules(settings, False, give_up, error)
    revolute = box.revolute
    iterations = 0
    while True:
        q_before = q
        q = q.copy()
        for i in range(q.size - 1, -1, -1):
            axis, origin = model.joint_axis_and_origin(q, i + 1)
            p = model.position(q)
            if not (np.isfinite(p).all() and np.isfinite(axis).all() and np.isfinite(origin).all()):
                return Attempt(q_before, False, iterations, MSG_NUMERICAL_FK, error)
            if revolute[i]:
                angle = _rotation_towards(axis, origin, p, target)
                if angle is None:
                    continue
                value = q[i] + angle
            else:
                value = q[i] + axis.dot(target - p)
            if not math.isfinite(value):
                return Attempt(q_before, False, iterations, MSG_NUMERICAL_CCD, error)
            box.project_joint(q, i, value)
        _, error_next, converged = task.evaluate(q)
        if not error_next < _INF:
            return Attempt(q_before, False, iterations, MSG_NUMERICAL_FK, error)
        iterations += 1
        difference = q - q_before
        step, improvement = math.sqrt(difference.dot(difference)), error - error_next
        error = error_next
        if converged:
            return Attempt(q, True, iterations, MSG_CONVERGED, error)
        best_error = min(best_error, error)
        stop = rules.check(iterations, step, improvement, True, best_error)
        if stop is not None:
            return Attempt(q, False, iterations, stop, error)
