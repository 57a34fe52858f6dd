"""The iterative inverse-kinematics kernels: Newton, Levenberg-Marquardt and CCD.

They work on NumPy arrays only (q in rad or m, shape ``(dof,)``) and on a *task* from
:mod:`moro._numeric_model` (``evaluate(q) -> (residual, error, converged)``, ``jacobian()``).
Inputs are validated by :mod:`moro.inverse_kinematics`; these loops only count, stop and report
which of the message constants applies. They never raise on trouble while iterating, only for a
non-finite evaluation at the initial guess.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from moro._ik_results import (
    MSG_CONVERGED,
    MSG_MAX_ITER,
    MSG_NUMERICAL_CCD,
    MSG_NUMERICAL_FK,
    MSG_NUMERICAL_JACOBIAN,
    MSG_NUMERICAL_UPDATE,
    MSG_STAGNATED_STEP,
)

TWO_PI = 2.0 * math.pi
_INF = math.inf
_SAMPLING_SPAN = {"r": TWO_PI, "p": 2.0}  # width of the random-guess interval of an unbounded joint


class Settings(NamedTuple):
    """Validated solver options (see ``solve_position_ik``)."""

    max_iter: int
    damping: float
    damping_scale: float
    step_tol: float
    error_change_tol: float
    stagnation_iterations: int
    stagnation_message: str


@dataclass
class Attempt:
    """Outcome of one solve from one initial guess."""

    q: np.ndarray
    converged: bool
    iterations: int
    message: str
    error: float


class JointBox:
    """Joint limits ``lower <= q <= upper`` (bounds may be infinite) and how trial points enter.

    A revolute value outside its limits is first wrapped by a multiple of 2 pi into them when
    one fits (the representative nearest to the value); anything still outside is clipped.
    """

    def __init__(self, lower: np.ndarray, upper: np.ndarray, joint_types: list[str]):
        self.lower, self.upper = lower, upper
        revolute = np.array([kind == "r" for kind in joint_types], dtype=bool)
        self.revolute = revolute
        self.identity = np.eye(lower.size)
        self.wraps = bool(revolute.any())
        span = np.array([_SAMPLING_SPAN.get(kind, 2.0) for kind in joint_types])
        finite_lower, finite_upper = np.isfinite(lower), np.isfinite(upper)
        self.sample_lower = np.where(
            finite_lower, lower, np.where(finite_upper, upper - span, -span / 2)
        )
        self.sample_upper = np.where(finite_upper, upper, self.sample_lower + span)

    def project(self, q: np.ndarray) -> np.ndarray:
        """``q`` wrapped (revolute joints) and clipped into the limits, as a new array."""
        clipped = np.minimum(np.maximum(q, self.lower), self.upper)
        if not self.wraps or clipped.tobytes() == q.tobytes():
            return clipped
        wrapped = q.copy()
        below = self.revolute & (q < self.lower)
        above = self.revolute & (q > self.upper)
        wrapped[below] = self.lower[below] + np.mod(q[below] - self.lower[below], TWO_PI)
        wrapped[above] = self.upper[above] - np.mod(self.upper[above] - q[above], TWO_PI)
        inside = (wrapped >= self.lower) & (wrapped <= self.upper)
        return np.where(inside, wrapped, clipped)

    def project_joint(self, q: np.ndarray, i: int, value: float) -> None:
        """Set ``q[i]`` to ``value`` wrapped and clipped like :meth:`project`."""
        lower, upper = self.lower[i], self.upper[i]
        if self.revolute[i] and not lower <= value <= upper:
            if value < lower:
                wrapped = lower + (value - lower) % TWO_PI
            else:
                wrapped = upper - (upper - value) % TWO_PI
            if lower <= wrapped <= upper:
                q[i] = wrapped
                return
        q[i] = min(max(value, lower), upper)

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        """A uniform random guess in the limits (unbounded revolute joints in [-pi, pi]).

        Equal to ``rng.uniform(lower, upper)`` for finite limits; an unbounded side is replaced
        by the finite one -/+ 2 pi (revolute) or 2 m (prismatic), or by +-pi / +-1 m.
        """
        return self.sample_lower + (self.sample_upper - self.sample_lower) * rng.random(
            self.lower.size
        )


class _StopRules:
    """Stagnation counters and the iteration limit, checked after each completed iteration.

    ``patience`` (``None``: unlimited) also stops a solve, as stagnated, after that many
    non-improving iterations in all (rejected LM steps count), consecutive or not.
    """

    __slots__ = ("errors", "lm", "non_improving", "patience", "settings", "steps")

    def __init__(self, settings: Settings, lm: bool, patience: int | None):
        self.settings, self.lm = settings, lm
        self.patience = math.inf if patience is None else patience
        self.steps = self.errors = self.non_improving = 0

    def check(
        self, iterations: int, step: float, improvement: float, accepted: bool = True
    ) -> str | None:
        s = self.settings
        self.steps = self.steps + 1 if s.step_tol > 0 and step <= s.step_tol else 0
        if improvement <= s.error_change_tol:
            self.errors += 1
            self.non_improving += 1
        else:
            self.errors = 0
        if self.steps >= s.stagnation_iterations and (
            accepted or not self.lm or s.stagnation_iterations > 1
        ):
            return MSG_STAGNATED_STEP
        if self.errors >= s.stagnation_iterations or self.non_improving >= self.patience:
            return s.stagnation_message
        if iterations >= s.max_iter:
            return MSG_MAX_ITER
        return None


def _initial(task, q: np.ndarray, needs_jacobian: bool = True):
    """Residual, error, convergence and Jacobian at the initial guess (``ValueError`` if not finite)."""
    r, error, converged = task.evaluate(q)
    if not math.isfinite(error):
        raise ValueError(
            f"the forward kinematics at the initial guess q0 = {q.tolist()} is not finite"
        )
    if converged or not needs_jacobian:
        return r, error, converged, None
    J = task.jacobian()
    if not np.isfinite(J).all():
        raise ValueError(f"the Jacobian at the initial guess q0 = {q.tolist()} is not finite")
    return r, error, converged, J


def _pseudo_inverse_solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``pinv(A) b``, NaN when the SVD itself fails (non-finite input)."""
    try:
        return np.linalg.pinv(A) @ b
    except np.linalg.LinAlgError:
        return np.full(A.shape[1], np.nan)


def _bad_jacobian_message(J: np.ndarray) -> str:
    """For a Jacobian whose normal matrix overflowed: non-finite entries, or a hopeless step."""
    return MSG_NUMERICAL_UPDATE if np.isfinite(J).all() else MSG_NUMERICAL_JACOBIAN


def levenberg_marquardt(
    task, q: np.ndarray, box: JointBox, settings: Settings, patience: int | None = None
) -> Attempt:
    """LM: ``dq = (J^T J + lambda^2 I)^-1 J^T r``; accept iff the error strictly drops.

    An accepted step multiplies ``lambda`` by ``damping_scale``, a rejected one (q unchanged,
    still an iteration) divides it.
    """
    from scipy.linalg.lapack import dposv

    r, error, converged, J = _initial(task, q)
    if converged:
        return Attempt(q, True, 0, MSG_CONVERGED, error)
    rules = _StopRules(settings, True, patience)
    identity = box.identity
    JtJ, g = J.T.dot(J), J.T.dot(r)
    if not JtJ.trace() < _INF:
        return Attempt(q, False, 0, MSG_NUMERICAL_UPDATE, error)
    lam, scale = settings.damping, settings.damping_scale
    iterations = 0
    while True:
        lam2 = lam * lam
        if not 0.0 <= lam2 < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_UPDATE, error)
        _, dq, info = dposv(JtJ + lam2 * identity, g)
        if info != 0:
            dq = _pseudo_inverse_solve(JtJ + lam2 * identity, g)
        if not dq.dot(dq) < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_UPDATE, error)
        q_trial = box.project(q + dq)
        r_trial, error_trial, converged_trial = task.evaluate(q_trial)
        if not error_trial < _INF:
            return Attempt(q, False, iterations, MSG_NUMERICAL_FK, error)
        iterations += 1
        accepted = error_trial < error
        if accepted:
            difference = q_trial - q
            step, improvement = math.sqrt(difference.dot(difference)), error - error_trial
            q, r, error = q_trial, r_trial, error_trial
            lam *= scale
            if converged_trial:
                return Attempt(q, True, iterations, MSG_CONVERGED, error)
            J = task.jacobian()
            JtJ, g = J.T.dot(J), J.T.dot(r)
            if not JtJ.trace() < _INF:  # also catches NaN and inf in J
                return Attempt(q, False, iterations, _bad_jacobian_message(J), error)
        else:
            step = improvement = 0.0
            lam /= scale
        stop = rules.check(iterations, step, improvement, accepted)
        if stop is not None:
            return Attempt(q, False, iterations, stop, error)


def newton(
    task, q: np.ndarray, box: JointBox, settings: Settings, patience: int | None = None
) -> Attempt:
    """Newton-Raphson: ``dq = solve(J, r)`` for square ``J`` (pinv if singular), else ``pinv(J) r``.

    Every step is taken.
    """
    from scipy.linalg.lapack import dgesv

    r, error, converged, J = _initial(task, q)
    if converged:
        return Attempt(q, True, 0, MSG_CONVERGED, error)
    rules = _StopRules(settings, False, patience)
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
        J = task.jacobian()
        if not np.isfinite(J).all():
            return Attempt(q, False, iterations, MSG_NUMERICAL_JACOBIAN, error)
        stop = rules.check(iterations, step, improvement)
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
    model, task, q: np.ndarray, box: JointBox, settings: Settings, patience: int | None = None
) -> Attempt:
    """CCD: one iteration sweeps joints n..1, each update wrapped/clipped at once.

    Revolute joint ``i`` turns about its axis by the angle from ``p - o`` to ``target - o``
    (projected normal to the axis); prismatic joint ``i`` slides by ``axis . (target - p)``.
    """
    target = task.target
    _, error, converged, _ = _initial(task, q, needs_jacobian=False)
    if converged:
        return Attempt(q, True, 0, MSG_CONVERGED, error)
    rules = _StopRules(settings, False, patience)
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
        stop = rules.check(iterations, step, improvement)
        if stop is not None:
            return Attempt(q, False, iterations, stop, error)
