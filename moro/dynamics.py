"""Numerical rigid-body dynamics of a robot: inverse and forward dynamics, simulation.

The model is ``tau = M(q) qdd + C(q, qd) qd + G(q)`` with the dynamic parameters of the robot
(masses, centres of mass in the link frames, inertia tensors about the centres of mass,
gravity as the acceleration vector in frame {0}) after ``parameters``, evaluated on the
Pinocchio-backed numeric robot ``robot.numeric(parameters)``: RNEA for inverse dynamics, ABA for
forward dynamics. Joint positions are in rad (revolute) or m (prismatic), torques in N m or N,
time in s. State vectors hold exactly ``dof`` values; histories are time-major ``(N, dof)``.
The joints' ``robot.armature`` is part of ``M``, and their friction ``Fv qd + Fc sign(qd)``
(``robot.viscous_friction``, ``robot.coulomb_friction``, zero by default) is added to the
torques of inverse dynamics and taken from the torques given to forward dynamics and simulation.

Beyond the compatible API (not in ``__all__``): :func:`inverse_dynamics_batch` evaluates the
torques along a whole ``(N, dof)`` trajectory in one call; :func:`simulate` bounds its number
of solver steps (``max_steps``) and stops, not raising, when the computation overflows.
"""

from __future__ import annotations

import inspect
import math
import weakref
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from sympy.core.function import AppliedUndef

from moro._display.time_series import TimeSampled
from moro._model import checks
from moro._model.checks import (
    integer,
    positive_number,
    real_array,
    real_number,
    state,
)
from moro._numeric.executors import checked_executor, map_chunks
from moro._numeric.resolver import numeric_robot
from moro.abc import t as TIME
from moro.core import Robot
from moro.errors import InvalidTypeError, InvalidValueError

# ends the message of a state of the wrong shape
BATCH_HINT = " (use inverse_dynamics_batch for (N, dof) trajectories)"
# the method names of scipy.integrate.solve_ivp
SCIPY_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")
DEFAULT_MAX_STEPS = 1_000_000  # solver steps of one simulate call
TAU_SIGNATURE = "tau(t, q, qd)"

if TYPE_CHECKING:
    from concurrent.futures import Executor

    from distributed import Client

    from moro.numeric import NumericRobot

__all__ = [
    "DynamicsSolution",
    "forward_dynamics",
    "inverse_dynamics",
    "simulate",
    "state_derivative",
]

_TIME_DEPENDENT: weakref.WeakSet = weakref.WeakSet()  # robots whose joint variables are q_k(t)
Torque = Sequence[float] | np.ndarray | Callable[[float, np.ndarray, np.ndarray], Any] | None


# --------------------------------------------------------------------------- validation


def _dynamics_model(robot, parameters):
    """The numeric robot of ``robot``, whose joint variables must be functions of time."""
    if isinstance(robot, Robot) and robot not in _TIME_DEPENDENT:
        for k, variable in enumerate(robot.qs, start=1):
            if not (isinstance(variable, AppliedUndef) and variable.args == (TIME,)):
                raise InvalidValueError(
                    f"joint {k}",
                    variable,
                    f"a function of time such as q_{k}(t)",
                    f"joint {k}: the joint variable {variable} is not time-dependent; dynamics "
                    f"needs functions of time such as moro.abc.q{k} = q_{k}(t)",
                )
        _TIME_DEPENDENT.add(robot)  # the rows of a Robot never change
    return numeric_robot(robot, parameters)


def _check_torque_signature(tau: Callable, dof: int) -> None:
    """Refuse a callable ``tau`` that cannot be called as ``tau(t, q, qd)`` (its signature is
    bound to sample arguments once; a signature that cannot be read is not checked)."""
    try:
        signature = inspect.signature(tau)
    except (TypeError, ValueError):  # a builtin or an extension object: called as it is
        return
    try:
        signature.bind(0.0, np.zeros(dof), np.zeros(dof))
    except TypeError as error:
        raise InvalidTypeError(
            "tau",
            tau,
            f"a callable {TAU_SIGNATURE}",
            f"tau must be a callable {TAU_SIGNATURE} taking the time (s), the joint positions "
            f"and the joint velocities; {getattr(tau, '__name__', 'it')}{signature} cannot "
            f"take these three arguments ({error})",
        ) from None


def _torque_source(tau, dof: int) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
    """``tau(t, q, qd)`` from ``None`` (zero), a constant vector or a callable giving dof values.

    A callable gets its own copies of ``q`` and ``qd``: changing them changes nothing else.
    """
    if tau is None:
        zero = np.zeros(dof)
        return lambda t, q, qd: zero
    if callable(tau):
        _check_torque_signature(tau, dof)

        def controller(t, q, qd):
            return checks.joint_vector(
                tau(t, q.copy(), qd.copy()), "tau (returned by the callable)", dof, BATCH_HINT
            )

        return controller
    constant = checks.joint_vector(tau, "tau", dof, BATCH_HINT)
    return lambda t, q, qd: constant


# --------------------------------------------------------------------------- dynamics


def _forward(numeric, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """ABA; a result that overflows is checked against a singular mass matrix."""
    try:
        return numeric.aba(q, qd, tau)
    except InvalidValueError:  # the inputs are finite: the result is not
        M = numeric.mass_matrix(q)
        singular_values = np.linalg.svd(M, compute_uv=False)
        if singular_values[-1] <= 1e-12 * singular_values[0] or singular_values[0] == 0:
            raise np.linalg.LinAlgError(
                f"the mass matrix M(q) is singular at q = {q.tolist()} (singular values "
                f"{singular_values.tolist()}): some joint moves no mass or inertia"
            ) from None
        raise


def inverse_dynamics(
    robot: Robot | NumericRobot,
    q: Sequence[float] | np.ndarray,
    qd: Sequence[float] | np.ndarray,
    qdd: Sequence[float] | np.ndarray,
    *,
    parameters: Mapping | None = None,
) -> np.ndarray:
    """Joint torques ``tau = M(q) qdd + C(q, qd) qd + G(q)``, shape ``(dof,)`` (N m or N).

    Parameters
    ----------
    robot : Robot or NumericRobot
        The robot, with its dynamic parameters set.
    q, qd, qdd : array_like, shape (dof,)
        Joint positions (rad or m), velocities and accelerations.
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols (not for a ``NumericRobot``).

    Returns
    -------
    numpy.ndarray, shape (dof,)

    Raises
    ------
    ValueError
        For a state of the wrong shape or with non-finite values, or unset dynamics.
    TypeError
        For a robot or a state of the wrong kind.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    return numeric.rnea(
        checks.joint_vector(q, "q", dof, BATCH_HINT),
        checks.joint_vector(qd, "qd", dof, BATCH_HINT),
        checks.joint_vector(qdd, "qdd", dof, BATCH_HINT),
    )


def inverse_dynamics_batch(
    robot: Robot | NumericRobot,
    q: np.ndarray,
    qd: np.ndarray,
    qdd: np.ndarray,
    *,
    parameters: Mapping | None = None,
    executor: Executor | Client | None = None,
) -> np.ndarray:
    """Joint torques along a trajectory: ``(N, dof)`` arrays in, ``(N, dof)`` torques out.

    Row ``k`` equals ``inverse_dynamics(robot, q[k], qd[k], qdd[k])``; long trajectories run in
    parallel threads inside Pinocchio. Accepts e.g. ``traj.q, traj.qd, traj.qdd``. With an
    ``executor`` the rows are split into a few chunks per worker (the model is sent once per
    worker); the result equals the serial one bit for bit.

    Parameters
    ----------
    robot : Robot or NumericRobot
    q, qd, qdd : array_like, shape (N, dof)
        Joint positions (rad or m), velocities and accelerations, of identical shapes.
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols.
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Evaluates chunks of rows on its workers (a process pool, a Dask client or its
        ``get_executor()``).

    Returns
    -------
    numpy.ndarray, shape (N, dof)

    Raises
    ------
    ValueError
        For arrays that are not ``(N, dof)`` of identical shapes, or non-finite values.
    TypeError
        For a robot or an ``executor`` of the wrong kind.
    """
    executor = checked_executor(executor)
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    arrays = [state(value, name, dof) for name, value in (("q", q), ("qd", qd), ("qdd", qdd))]
    for name, array in zip(("q", "qd", "qdd"), arrays):
        if array.ndim != 2 or array.shape != arrays[0].shape:
            raise InvalidValueError(
                name,
                array.shape,
                f"shape (N, {dof}) like q",
                f"{name} has shape {array.shape}; q, qd and qdd must be (N, {dof}) arrays of "
                "identical shapes",
            )
    if executor is None:
        return numeric.rnea(*arrays)
    return np.concatenate(list(map_chunks(executor, _torques, numeric, arrays, len(arrays[0]))))


def _torques(numeric, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """RNEA torques of one chunk of rows (a picklable task of ``inverse_dynamics_batch``).

    Run by pieces below ``PARALLEL_RNEA_BATCH`` rows, so Pinocchio's thread pool is never
    entered on a worker: the executor's workers are the parallelism, and a worker forked from a
    process that used the pool would hang in it (OpenMP is not fork-safe). Rows are computed
    alike either way (same numbers bit for bit).
    """
    from moro.numeric import PARALLEL_RNEA_BATCH

    rows = PARALLEL_RNEA_BATCH - 1
    parts = [
        numeric.rnea(q[start : start + rows], qd[start : start + rows], qdd[start : start + rows])
        for start in range(0, len(q), rows)
    ]
    return np.concatenate(parts) if parts else numeric.rnea(q, qd, qdd)


def forward_dynamics(
    robot: Robot | NumericRobot,
    q: Sequence[float] | np.ndarray,
    qd: Sequence[float] | np.ndarray,
    tau: Sequence[float] | np.ndarray,
    *,
    parameters: Mapping | None = None,
) -> np.ndarray:
    """Joint accelerations ``qdd = M(q)^-1 (tau - C(q, qd) qd - G(q))``, shape ``(dof,)``.

    Parameters
    ----------
    robot : Robot or NumericRobot
    q, qd : array_like, shape (dof,)
        Joint positions (rad or m) and velocities.
    tau : array_like, shape (dof,)
        Joint torques (N m) or forces (N).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols.

    Returns
    -------
    numpy.ndarray, shape (dof,)

    Raises
    ------
    numpy.linalg.LinAlgError
        When ``M(q)`` is singular.
    ValueError
        For a state of the wrong shape or with non-finite values.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    return _forward(
        numeric,
        checks.joint_vector(q, "q", dof, BATCH_HINT),
        checks.joint_vector(qd, "qd", dof, BATCH_HINT),
        checks.joint_vector(tau, "tau", dof, BATCH_HINT),
    )


def state_derivative(
    robot: Robot | NumericRobot,
    t: float,
    state: Sequence[float] | np.ndarray,
    tau: Torque = None,
    *,
    parameters: Mapping | None = None,
) -> np.ndarray:
    """``d/dt [q, qd] = [qd, qdd]`` at time ``t`` (s), shape ``(2*dof,)``.

    Parameters
    ----------
    robot : Robot or NumericRobot
    t : float
        Time (s), passed to a callable ``tau``.
    state : array_like, shape (2*dof,)
        ``[q, qd]``.
    tau : None, array_like of shape (dof,) or callable
        Zero torque, a constant vector or ``tau(t, q, qd)`` returning ``dof`` values.
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols.

    Returns
    -------
    numpy.ndarray, shape (2*dof,)

    Raises
    ------
    ValueError
        For a state that is not ``(2*dof,)`` finite values, a bad torque or a non-finite ``t``.
    TypeError
        For a ``t`` that is not a real number.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    t = real_number(t, "t")
    vector = real_array(state, "state", wrong_type=InvalidValueError)
    if vector.shape != (2 * dof,):
        raise InvalidValueError(
            "state",
            state,
            f"shape ({2 * dof},)",
            f"state must be a 1-D array of shape ({2 * dof},) ordered [q, qd], got {state!r}",
        )
    q, qd = vector[:dof].copy(), vector[dof:].copy()
    return np.concatenate((qd, _forward(numeric, q, qd, _torque_source(tau, dof)(t, q, qd))))


# --------------------------------------------------------------------------- simulation


@dataclass(eq=False)
class DynamicsSolution(TimeSampled):
    """A simulated motion: times ``t`` ``(N,)`` (s) and ``q``, ``qd``, ``qdd`` ``(N, dof)``.

    ``success`` and ``message`` come from the integrator; ``method`` names it.
    """

    _display_fields = ("samples", "dof", "duration", "success", "method", "message")

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    success: bool
    message: str
    method: str

    def __post_init__(self) -> None:
        self.t = real_array(self.t, "t", wrong_type=InvalidValueError)
        if self.t.ndim != 1 or self.t.size < 1:
            raise InvalidValueError(
                "t",
                self.t.shape,
                "a 1-D array with at least 1 sample",
                f"t must be a 1-D array with at least 1 sample, got shape {self.t.shape}",
            )
        if not (np.diff(self.t) > 0).all():
            raise InvalidValueError(
                "t",
                self.t.tolist(),
                "strictly increasing times",
                f"t must be finite and strictly increasing, got {self.t.tolist()}",
            )
        self.q, self.qd, self.qdd = (np.array(x, dtype=float) for x in (self.q, self.qd, self.qdd))
        shapes = {x.shape for x in (self.q, self.qd, self.qdd)}
        if len(shapes) != 1 or self.q.ndim != 2:
            raise InvalidValueError(
                "q, qd, qdd",
                [x.shape for x in (self.q, self.qd, self.qdd)],
                "(N, dof) arrays of identical shapes",
                f"q, qd and qdd must be (N, dof) arrays of identical shapes, got "
                f"{self.q.shape}, {self.qd.shape} and {self.qdd.shape}",
            )
        if self.q.shape[0] != self.t.size:
            raise InvalidValueError(
                "q, qd, qdd",
                self.q.shape[0],
                f"{self.t.size} rows",
                f"q, qd and qdd must have one row per time sample ({self.t.size}), "
                f"got {self.q.shape[0]}",
            )
        self.success = bool(self.success)
        self.message = str(self.message)
        self.method = str(self.method)

    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    def __repr__(self) -> str:
        return (
            f"DynamicsSolution(samples={self.samples}, dof={self.dof}, duration={self.duration}, "
            f"success={self.success}, method={self.method!r})"
        )


def _time_span(t_span) -> tuple[float, float]:
    """``(t0, tf)``: two finite real numbers with ``tf > t0``."""
    try:
        first, last = t_span
    except (TypeError, ValueError) as error:
        raise InvalidValueError(
            "t_span",
            t_span,
            "a pair (t0, tf)",
            f"t_span must be a pair (t0, tf) of numbers, got {t_span!r}",
        ) from error
    t0, tf = (real_number(x, "t_span", wrong_type=InvalidValueError) for x in (first, last))
    if not tf > t0:
        raise InvalidValueError(
            "t_span", t_span, "tf > t0", f"t_span must be finite with tf > t0, got {t_span!r}"
        )
    return t0, tf


def _sample_times(t_eval, t0: float, tf: float) -> np.ndarray | None:
    if t_eval is None:
        return None
    times = real_array(t_eval, "t_eval", wrong_type=InvalidValueError)
    if times.ndim != 1 or times.size < 1:
        raise InvalidValueError(
            "t_eval",
            times.shape,
            "a non-empty 1-D array",
            f"t_eval must be a non-empty 1-D array, got shape {times.shape}",
        )
    if not (np.diff(times) > 0).all() or not (times[0] >= t0 and times[-1] <= tf):
        raise InvalidValueError(
            "t_eval",
            times.tolist(),
            f"strictly increasing times in [{t0}, {tf}]",
            f"t_eval must be strictly increasing and inside t_span [{t0}, {tf}], "
            f"got {times.tolist()}",
        )
    return times


def _check_method_name(method: Any) -> None:
    """The name of a SciPy ``solve_ivp`` method, one of :data:`SCIPY_METHODS`."""
    names = ", ".join(repr(name) for name in SCIPY_METHODS)
    message = f"method must be the name of a SciPy solve_ivp method ({names}), got {method!r}"
    checks.text(method, "method", wrong_type=InvalidValueError, message=message)
    if method not in SCIPY_METHODS:
        raise InvalidValueError("method", method, f"one of {names}", message)


def _step_budget(max_steps: Any, max_step: float | None, t0: float, tf: float) -> int:
    """``max_steps`` checked (an int >= 1); refused up front when ``max_step`` alone needs more
    steps than that over ``[t0, tf]``."""
    budget = integer(max_steps, "max_steps", minimum=1)
    if max_step is not None and (tf - t0) / max_step > budget:
        steps = (tf - t0) / max_step
        raise InvalidValueError(
            "max_step",
            max_step,
            f"a max_step >= (tf - t0) / max_steps = {(tf - t0) / budget:g}",
            f"max_step={max_step!r} over t_span ({t0}, {tf}) needs at least {steps:.3g} solver "
            f"steps, more than max_steps={budget}: raise max_step or max_steps",
        )
    return budget


def _solver_options(rtol, atol, max_step, dof: int) -> dict:
    """The tolerances that were given, each ``> 0`` (``atol`` may be ``2*dof`` values;
    ``max_step`` may be infinite, SciPy's own default); passed on as given."""
    options = {}
    if rtol is not None:
        positive_number(rtol, "rtol", wrong_type=InvalidValueError)
        options["rtol"] = rtol
    if atol is not None:
        array = real_array(atol, "atol", wrong_type=InvalidValueError)
        if array.shape not in ((), (2 * dof,)) or not (array > 0).all():
            raise InvalidValueError("atol", atol, f"a number > 0 or {2 * dof} numbers > 0")
        options["atol"] = atol
    if max_step is not None:
        if not real_number(max_step, "max_step", finite=False, wrong_type=InvalidValueError) > 0:
            raise InvalidValueError("max_step", max_step, "a real number > 0 (inf allowed)")
        options["max_step"] = max_step
    return options


class _Overflow(Exception):
    """The state or the accelerations stopped being finite at time ``t`` (inside ``_integrate``)."""

    def __init__(self, t: float) -> None:
        super().__init__(t)
        self.t = float(t)


class _StepCounter:
    """A terminal ``solve_ivp`` event counting the solver's accepted steps: SciPy evaluates it
    once per step at a new, later time (and inside the last step when it locates a root).

    It stays positive until the step count passes ``budget``, then is ``t_stop - t``, zero at
    the end of that step, where the integration stops. With ``keep`` it keeps the accepted
    ``(t, y)`` (the history of an overflow when there is no ``t_eval``).
    """

    terminal = True

    def __init__(self, t0: float, y0: np.ndarray, budget: int, keep: bool) -> None:
        self.budget, self.steps, self.latest, self.t_stop = budget, 0, t0, math.inf
        self.history = [(t0, y0)] if keep else None

    def __call__(self, t: float, y: np.ndarray) -> float:
        if t > self.latest:  # an accepted step
            self.latest, self.steps = t, self.steps + 1
            if self.history is not None:
                self.history.append((t, y.copy()))
            if self.steps > self.budget and self.t_stop == math.inf:
                self.t_stop = t
        return 1.0 if self.t_stop == math.inf else self.t_stop - t


def _right_hand_side(numeric, torque) -> Callable[[float, np.ndarray], np.ndarray]:
    """``d/dt [q, qd]``; ``_Overflow`` when a trial state or the accelerations are not finite."""
    dof = numeric.dof

    def rhs(t, y):
        q, qd = y[:dof].copy(), y[dof:].copy()
        tau = torque(t, q, qd)  # a copy of its own: q, qd stay the solver's
        try:
            return np.concatenate((qd, _forward(numeric, q, qd, tau)))
        except InvalidValueError:  # q or qd of a trial stage not finite, or ABA overflowed
            raise _Overflow(t) from None

    return rhs


def _integrate(numeric, torque, y0: np.ndarray, method, t0: float, tf: float, times, options):
    """``(t, y, success, message)`` of ``solve_ivp`` on ``[q, qd]``, at most ``max_steps``
    steps (``options``); ``y`` is ``(N, 2*dof)``, at least the initial state (SciPy gives empty
    lists when no ``t_eval`` time was reached). On an overflow, the history before it."""
    from scipy.integrate import solve_ivp

    options = dict(options)
    counter = _StepCounter(t0, y0, options.pop("max_steps"), keep=times is None)
    rhs = _right_hand_side(numeric, torque)
    try:
        result = solve_ivp(
            rhs, (t0, tf), y0, method=method, t_eval=times, events=counter, **options
        )
    except _Overflow as overflow:
        message = (
            f"the computation overflowed at t = {overflow.t} s: the state or the joint "
            f"accelerations are not finite (the history stops at the solver's last step before)"
        )
        return (*_history_before_overflow(rhs, counter, y0, method, t0, times, options), message)
    success, message = bool(result.success), str(result.message)
    if result.status == 1:  # the step counter stopped it
        success = False
        message = (
            f"stopped after max_steps = {counter.budget} solver steps, at t = {counter.t_stop}"
        )
        if counter.history is not None:  # the steps themselves, not the event's interpolation
            t, y = zip(*counter.history)
            return np.array(t), np.array(y), success, message
    if not len(result.t):
        return np.array([t0]), y0[None, :], success, message
    t, y = np.asarray(result.t, dtype=float), np.asarray(result.y, dtype=float).T
    return t, y, success, message


def _history_before_overflow(rhs, counter, y0, method, t0: float, times, options) -> tuple:
    """``(t, y, False)`` up to the last step accepted before an overflow: the steps kept by
    ``counter``, or (with ``t_eval``) the samples of a second run that ends at that step."""
    from scipy.integrate import solve_ivp

    if counter.history is not None:
        t, y = zip(*counter.history)
        return np.array(t), np.array(y), False
    kept = times[times <= counter.latest]
    if counter.latest > t0 and kept.size:
        again = _StepCounter(t0, y0, counter.budget, keep=False)
        try:
            result = solve_ivp(
                rhs, (t0, counter.latest), y0, method=method, t_eval=kept, events=again, **options
            )
        except _Overflow:  # not again in practice: the first run passed these steps
            result = None
        if result is not None and len(result.t):
            return np.asarray(result.t, dtype=float), np.asarray(result.y, dtype=float).T, False
    return np.array([t0]), y0[None, :], False


def _states(numeric, torque, t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
    """``q``, ``qd`` and the model accelerations ``qdd`` at the samples ``y`` (each ``(N, dof)``;
    a controller gets copies)."""
    dof = numeric.dof
    q, qd = y[:, :dof].copy(), y[:, dof:].copy()
    qdd = [_forward(numeric, q[k], qd[k], torque(float(t[k]), q[k], qd[k])) for k in range(t.size)]
    return q, qd, np.array(qdd).reshape(t.size, dof)


def simulate(
    robot: Robot | NumericRobot,
    t_span: tuple[float, float],
    q0: Sequence[float] | np.ndarray,
    qd0: Sequence[float] | np.ndarray | None = None,
    *,
    tau: Torque = None,
    parameters: Mapping | None = None,
    t_eval: Sequence[float] | np.ndarray | None = None,
    method: str = "RK45",
    rtol: float | None = None,
    atol: float | np.ndarray | None = None,
    max_step: float | None = None,
    max_steps: int = DEFAULT_MAX_STEPS,
) -> DynamicsSolution:
    """Integrate ``M qdd + C qd + G = tau`` from ``(q0, qd0)`` over ``t_span = (t0, tf)`` (s).

    ``scipy.integrate.solve_ivp`` on ``[q, qd]`` (``rtol``, ``atol``, ``max_step`` only when
    given); joint limits are not enforced; ``qdd`` is the model's acceleration at every sample. A
    failed integration (also past ``max_steps`` steps, or an overflow: then the solver's steps
    before it) returns ``success=False`` and the history so far (at least the start).

    Parameters
    ----------
    robot : Robot or NumericRobot
    t_span : (float, float)
        ``(t0, tf)`` in s, ``tf > t0``.
    q0, qd0 : array_like, shape (dof,)
        Initial positions (rad or m) and velocities; ``qd0=None`` is rest.
    tau : None, array_like of shape (dof,) or callable ``tau(t, q, qd)`` (given copies)
    parameters : mapping, optional
    t_eval : array_like, optional
        Strictly increasing sample times inside ``t_span``.
    method, rtol, atol, max_step, max_steps
        The ``solve_ivp`` method (one of :data:`SCIPY_METHODS`) and settings (each ``> 0``;
        ``atol`` may be ``2*dof`` values); the most solver steps (an int, default 1,000,000),
        a ``max_step`` that needs more over ``t_span`` being refused up front.

    Returns
    -------
    DynamicsSolution

    Raises
    ------
    numpy.linalg.LinAlgError
        When ``M(q0)`` is singular.
    ValueError
        For a bad state, time span, sample times, method or setting, or an initial state whose
        dynamics overflow; ``TypeError`` for a ``tau`` not callable as ``tau(t, q, qd)``.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    q0 = checks.joint_vector(q0, "q0", dof, BATCH_HINT)
    qd0 = np.zeros(dof) if qd0 is None else checks.joint_vector(qd0, "qd0", dof, BATCH_HINT)
    torque = _torque_source(tau, dof)
    settings = _integration_settings(t_span, t_eval, method, (rtol, atol, max_step, max_steps), dof)
    y0 = _initial_state(numeric, q0, qd0)
    t, y, success, message = _integrate(numeric, torque, y0, method, *settings)
    q, qd, qdd = _states(numeric, torque, t, y)
    return DynamicsSolution(t, q, qd, qdd, success, message, method)


def _integration_settings(t_span, t_eval, method, tolerances: tuple, dof: int) -> tuple:
    """``(t0, tf, t_eval, options)`` checked; ``tolerances`` is ``(rtol, atol, max_step,
    max_steps)``, the options only those given (and ``max_steps``)."""
    rtol, atol, max_step, max_steps = tolerances
    t0, tf = _time_span(t_span)
    times = _sample_times(t_eval, t0, tf)
    _check_method_name(method)
    options = _solver_options(rtol, atol, max_step, dof)
    options["max_steps"] = _step_budget(max_steps, options.get("max_step"), t0, tf)
    return t0, tf, times, options


def _initial_state(numeric, q0: np.ndarray, qd0: np.ndarray) -> np.ndarray:
    """``[q0, qd0]``; unset dynamics, a singular ``M(q0)`` or an overflow there fail first."""
    try:
        _forward(numeric, q0, qd0, np.zeros(numeric.dof))
    except InvalidValueError as error:
        raise InvalidValueError(
            "q0, qd0",
            [q0.tolist(), qd0.tolist()],
            "an initial state whose dynamics are finite",
            f"the computation overflowed at the initial state q0 = {q0.tolist()}, qd0 = "
            f"{qd0.tolist()}: the joint accelerations are not finite ({error})",
        ) from error
    return np.concatenate((q0, qd0))
