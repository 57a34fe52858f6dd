"""Numerical rigid-body dynamics of a robot: inverse and forward dynamics, simulation.

The model is ``tau = M(q) qdd + C(q, qd) qd + G(q)`` with the dynamic parameters of the robot
(masses, centres of mass in the link frames, inertia tensors about the centres of mass,
gravity as the acceleration vector in frame {0}) after ``parameters``, evaluated on the
Pinocchio-backed numeric robot ``robot.numeric(parameters)``: RNEA for inverse dynamics, ABA for
forward dynamics. Joint positions are in rad (revolute) or m (prismatic), torques in N m or N,
time in s. State vectors hold exactly ``dof`` values; histories are time-major ``(N, dof)``.

Beyond the compatible API (not in ``__all__``): :func:`inverse_dynamics_batch` evaluates the
torques along a whole ``(N, dof)`` trajectory in one call.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from sympy.core.function import AppliedUndef

from moro._display.time_series import TimeSampled
from moro.abc import t as TIME
from moro.core import Robot
from moro.numeric import _as_state, _finite_vector
from moro.workspace import _numeric_robot

__all__ = [
    "DynamicsSolution",
    "forward_dynamics",
    "inverse_dynamics",
    "simulate",
    "state_derivative",
]

_FLOAT64 = np.dtype(np.float64)
_PLAIN_NUMBERS = (float, int)  # a list of these converts directly (bool is not one of them)
_TIME_DEPENDENT: weakref.WeakSet = weakref.WeakSet()  # robots whose joint variables are q_k(t)


# --------------------------------------------------------------------------- validation


def _dynamics_model(robot, parameters):
    """The numeric robot of ``robot``, whose joint variables must be functions of time."""
    if isinstance(robot, Robot) and robot not in _TIME_DEPENDENT:
        for k, variable in enumerate(robot.qs, start=1):
            if not (isinstance(variable, AppliedUndef) and variable.args == (TIME,)):
                raise ValueError(
                    f"joint {k}: the joint variable {variable} is not time-dependent; dynamics "
                    f"needs functions of time such as moro.abc.q{k} = q_{k}(t)"
                )
        _TIME_DEPENDENT.add(robot)  # the rows of a Robot never change
    return _numeric_robot(robot, parameters)


def _plain_vector(value, dof: int) -> np.ndarray | None:
    """The fast path: a finite float64 ``(dof,)`` array or list/tuple of ``dof`` floats and ints."""
    if type(value) is np.ndarray:
        array = value if value.shape == (dof,) and value.dtype is _FLOAT64 else None
    elif (
        type(value) in (list, tuple)
        and len(value) == dof
        and all(type(x) in _PLAIN_NUMBERS for x in value)
    ):
        try:
            array = np.array(value, dtype=float)
        except OverflowError:  # a huge integer: the full check reports it
            return None
    else:
        return None
    return array if array is not None and _finite_vector(array) else None


def _state_vector(value, name: str, dof: int) -> np.ndarray:
    """``value`` as a float64 ``(dof,)`` array of finite reals (a scalar only when dof == 1).

    A ``(dof, 1)`` column or ``(1, dof)`` row (e.g. a SymPy Matrix of numbers) is flattened.
    """
    array = _plain_vector(value, dof)
    if array is not None:
        return array
    if isinstance(value, str):
        raise TypeError(f"{name} must be {dof} real numbers, got the string {value!r}")
    try:
        shape = np.shape(value)
    except ValueError as error:  # ragged nesting
        raise ValueError(f"{name} must be {dof} real numbers, got {value!r}") from error
    if shape == ():
        if dof != 1:
            raise ValueError(
                f"{name} is the scalar {value!r} for a {dof}-joint robot; broadcasting is not "
                f"supported, give exactly {dof} values"
            )
        value = [value]
    elif len(shape) == 2 and 1 in shape and math.prod(shape) == dof:
        value = np.reshape(value, dof)
    try:
        array = _as_state(value, name, dof)
    except OverflowError as error:
        raise ValueError(f"{name} must be finite real numbers, got {value!r}") from error
    if array.ndim != 1:
        raise ValueError(
            f"{name} has shape {array.shape}, expected ({dof},) for this {dof}-joint robot "
            "(use inverse_dynamics_batch for (N, dof) trajectories)"
        )
    return array


def _finite_real(value, name: str) -> float:
    """A finite real scalar (bool rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.integer, np.floating)
    ):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return float(value)


def _torque_source(tau, dof: int) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
    """``tau(t, q, qd)`` from ``None`` (zero), a constant vector or a callable giving dof values."""
    if tau is None:
        zero = np.zeros(dof)
        return lambda t, q, qd: zero
    if callable(tau):

        def controller(t, q, qd):
            return _state_vector(tau(t, q, qd), "tau (returned by the callable)", dof)

        return controller
    constant = _state_vector(tau, "tau", dof)
    return lambda t, q, qd: constant


# --------------------------------------------------------------------------- dynamics


def _forward(numeric, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """ABA; a non-finite result is checked against a singular mass matrix."""
    qdd = numeric.aba(q, qd, tau)
    if not np.isfinite(qdd).all():
        M = numeric.mass_matrix(q)
        singular_values = np.linalg.svd(M, compute_uv=False)
        if singular_values[-1] <= 1e-12 * singular_values[0] or singular_values[0] == 0:
            raise np.linalg.LinAlgError(
                f"the mass matrix M(q) is singular at q = {q.tolist()} (singular values "
                f"{singular_values.tolist()}): some joint moves no mass or inertia"
            )
    return qdd


def inverse_dynamics(robot, q, qd, qdd, *, parameters=None) -> np.ndarray:
    """Joint torques ``tau = M(q) qdd + C(q, qd) qd + G(q)``, shape ``(dof,)`` (N m or N).

    ``q``, ``qd``, ``qdd``: ``dof`` joint positions (rad or m), velocities and accelerations.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    return numeric.rnea(
        _state_vector(q, "q", dof), _state_vector(qd, "qd", dof), _state_vector(qdd, "qdd", dof)
    )


def inverse_dynamics_batch(robot, q, qd, qdd, *, parameters=None) -> np.ndarray:
    """Joint torques along a trajectory: ``(N, dof)`` arrays in, ``(N, dof)`` torques out.

    Row ``k`` equals ``inverse_dynamics(robot, q[k], qd[k], qdd[k])``; long trajectories run in
    parallel threads inside Pinocchio. Accepts e.g. ``traj.q, traj.qd, traj.qdd``.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    arrays = [_as_state(value, name, dof) for name, value in (("q", q), ("qd", qd), ("qdd", qdd))]
    for name, array in zip(("q", "qd", "qdd"), arrays):
        if array.ndim != 2 or array.shape != arrays[0].shape:
            raise ValueError(
                f"{name} has shape {array.shape}; q, qd and qdd must be (N, {dof}) arrays of "
                "identical shapes"
            )
    return numeric.rnea(*arrays)


def forward_dynamics(robot, q, qd, tau, *, parameters=None) -> np.ndarray:
    """Joint accelerations ``qdd = M(q)^-1 (tau - C(q, qd) qd - G(q))``, shape ``(dof,)``.

    A singular ``M(q)`` raises ``numpy.linalg.LinAlgError``.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    return _forward(
        numeric,
        _state_vector(q, "q", dof),
        _state_vector(qd, "qd", dof),
        _state_vector(tau, "tau", dof),
    )


def state_derivative(robot, t, state, tau=None, *, parameters=None) -> np.ndarray:
    """``d/dt [q, qd] = [qd, qdd]`` at time ``t`` (s), shape ``(2*dof,)``.

    ``state`` is ``[q, qd]`` of shape ``(2*dof,)``; ``tau`` is ``None`` (zero torque), a
    constant vector or a callable ``tau(t, q, qd)`` returning ``dof`` values.
    """
    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    t = _finite_real(t, "t")
    try:
        shape = None if isinstance(state, str) else np.shape(state)
    except ValueError:  # ragged nesting
        shape = None
    if shape != (2 * dof,):
        raise ValueError(
            f"state must be a 1-D array of shape ({2 * dof},) ordered [q, qd], got {state!r}"
        )
    vector = _as_state(state, "state", 2 * dof)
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

    def __post_init__(self):
        self.t = np.array(self.t, dtype=float)
        if self.t.ndim != 1 or self.t.size < 1:
            raise ValueError(
                f"t must be a 1-D array with at least 1 sample, got shape {self.t.shape}"
            )
        if not (np.isfinite(self.t).all() and (np.diff(self.t) > 0).all()):
            raise ValueError(f"t must be finite and strictly increasing, got {self.t.tolist()}")
        self.q, self.qd, self.qdd = (np.array(x, dtype=float) for x in (self.q, self.qd, self.qdd))
        shapes = {x.shape for x in (self.q, self.qd, self.qdd)}
        if len(shapes) != 1 or self.q.ndim != 2:
            raise ValueError(
                f"q, qd and qdd must be (N, dof) arrays of identical shapes, got "
                f"{self.q.shape}, {self.qd.shape} and {self.qdd.shape}"
            )
        if self.q.shape[0] != self.t.size:
            raise ValueError(
                f"q, qd and qdd must have one row per time sample ({self.t.size}), "
                f"got {self.q.shape[0]}"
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
    try:
        t0, tf = (float(x) for x in t_span)
    except (TypeError, ValueError) as error:
        raise ValueError(f"t_span must be a pair (t0, tf) of numbers, got {t_span!r}") from error
    if not (math.isfinite(t0) and math.isfinite(tf) and tf > t0):
        raise ValueError(f"t_span must be finite with tf > t0, got {t_span!r}")
    return t0, tf


def _sample_times(t_eval, t0: float, tf: float) -> np.ndarray | None:
    if t_eval is None:
        return None
    try:
        times = np.array(t_eval, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"t_eval must be a 1-D array of times, got {t_eval!r}") from error
    if times.ndim != 1 or times.size < 1:
        raise ValueError(f"t_eval must be a non-empty 1-D array, got shape {times.shape}")
    if not (np.diff(times) > 0).all() or not (times[0] >= t0 and times[-1] <= tf):
        raise ValueError(
            f"t_eval must be strictly increasing and inside t_span [{t0}, {tf}], "
            f"got {times.tolist()}"
        )
    return times


def _solver_options(rtol, atol, max_step, dof: int) -> dict:
    """The tolerances that were given, each ``> 0`` (``atol`` may be ``2*dof`` values)."""
    options = {}
    for name, value in (("rtol", rtol), ("atol", atol), ("max_step", max_step)):
        if value is None:
            continue
        try:
            array = np.asarray(value, dtype=float) if not isinstance(value, (bool, str)) else None
        except (TypeError, ValueError):
            array = None
        shapes = ((), (2 * dof,)) if name == "atol" else ((),)
        may_be_infinite = name == "max_step"  # SciPy's own default is max_step=inf
        if (
            array is None
            or array.shape not in shapes
            or not ((array > 0) & (np.isfinite(array) | may_be_infinite)).all()
        ):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
        options[name] = value
    return options


def simulate(
    robot,
    t_span,
    q0,
    qd0=None,
    *,
    tau=None,
    parameters=None,
    t_eval=None,
    method: str = "RK45",
    rtol=None,
    atol=None,
    max_step=None,
) -> DynamicsSolution:
    """Integrate ``M qdd + C qd + G = tau`` from ``(q0, qd0)`` over ``t_span = (t0, tf)`` (s).

    Uses ``scipy.integrate.solve_ivp`` on the state ``[q, qd]`` with ``method``; ``rtol``,
    ``atol`` and ``max_step`` reach it only when given. ``qd0=None`` is rest; ``tau`` is ``None``,
    a constant vector or ``tau(t, q, qd)``. Joint limits are not enforced. ``qdd`` is the model's
    acceleration at every returned sample (a callable ``tau`` is evaluated there again). A failed
    integration returns ``success=False`` with the history up to the failure (the initial state
    when no ``t_eval`` time was reached).
    """
    from scipy.integrate import solve_ivp

    numeric = _dynamics_model(robot, parameters)
    dof = numeric.dof
    q0 = _state_vector(q0, "q0", dof)
    qd0 = np.zeros(dof) if qd0 is None else _state_vector(qd0, "qd0", dof)
    torque = _torque_source(tau, dof)
    t0, tf = _time_span(t_span)
    times = _sample_times(t_eval, t0, tf)
    if not isinstance(method, str) or not method.strip():
        raise ValueError(
            f"method must be the non-empty name of a SciPy solve_ivp method, got {method!r}"
        )
    options = _solver_options(rtol, atol, max_step, dof)
    _forward(
        numeric, q0, qd0, np.zeros(dof)
    )  # unset dynamics or a singular M fail before integrating

    def rhs(t, y):
        q, qd = y[:dof].copy(), y[dof:].copy()
        return np.concatenate((qd, _forward(numeric, q, qd, torque(t, q, qd))))

    result = solve_ivp(
        rhs, (t0, tf), np.concatenate((q0, qd0)), method=method, t_eval=times, **options
    )
    if len(result.t):  # SciPy gives empty lists when no t_eval time was reached
        t, y = np.asarray(result.t, dtype=float), np.asarray(result.y, dtype=float).T
    else:  # failed before the first t_eval time: keep the initial state
        t, y = np.array([t0]), np.concatenate((q0, qd0))[None, :]
    q, qd = y[:, :dof].copy(), y[:, dof:].copy()
    qdd = np.array(
        [
            _forward(numeric, q[k], qd[k], torque(float(t[k]), q[k].copy(), qd[k].copy()))
            for k in range(t.size)
        ]
    )
    return DynamicsSolution(
        t, q, qd, qdd.reshape(t.size, dof), bool(result.success), str(result.message), method
    )
