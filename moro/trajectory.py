"""Point-to-point trajectories with polynomial time scaling (NumPy only).

Every profile is a polynomial in the normalised time ``s = (t - t[0]) / T`` with
``T = t[-1] - t[0]``: ``"linear"`` (degree 1), ``"cubic"`` (degree 3, end positions and
velocities) or ``"quintic"`` (degree 5, end positions, velocities and accelerations). Times are
seconds; arrays are ``float64`` and time-major: one row per time sample.

``joint_trajectory`` works in joint space ``(N, dof)``, ``position_trajectory`` in Cartesian
space ``(N, 3)``, and ``pose_trajectory`` adds to the position profile a rotation interpolated
by SLERP along the same scalar time scaling.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from moro._display.time_series import TimeSampled
from moro._model import checks
from moro._model.checks import choice, rigid_transform
from moro.errors import InvalidValueError

__all__ = [
    "JointTrajectory",
    "PoseTrajectory",
    "PositionTrajectory",
    "joint_trajectory",
    "pose_trajectory",
    "position_trajectory",
]

_METHODS = ("linear", "cubic", "quintic")
_ROTATION_TOL = 1e-9


# --------------------------------------------------------------------------- validation helpers


def _validate_times(t, name: str = "t") -> np.ndarray:
    """Sample times: 1-D, finite, at least two samples, strictly increasing (seconds)."""
    times = checks.fresh_float_array(t, name)
    if times.ndim != 1 or times.size < 2:
        raise InvalidValueError(
            name,
            times.shape,
            "a 1-D array with at least two samples",
            f"{name} must be a 1-D array with at least two samples, got shape {times.shape}",
        )
    if not np.all(np.diff(times) > 0):
        raise InvalidValueError(
            name,
            times.tolist(),
            "strictly increasing times",
            f"{name} must be strictly increasing, got {times!r}",
        )
    return times


def _normalize_method(method) -> str:
    """``method`` lower-cased and checked against the three supported profiles."""
    try:
        return choice(method, "method", _METHODS)
    except InvalidValueError:
        raise InvalidValueError(
            "method",
            method,
            "'linear', 'cubic', or 'quintic'",
            f"method must be 'linear', 'cubic', or 'quintic', got {method!r}",
        ) from None


def _check_boundary_support(method: str, velocities: dict, accelerations: dict) -> None:
    """Reject boundary derivatives the profile cannot honour (given as anything but None)."""
    given_v = [name for name, value in velocities.items() if value is not None]
    given_a = [name for name, value in accelerations.items() if value is not None]
    if method == "linear" and (given_v or given_a):
        raise InvalidValueError(
            ", ".join(given_v + given_a),
            "given",
            "None for method 'linear'",
            f"method 'linear' takes positions only, got {', '.join(given_v + given_a)}; "
            "use 'cubic' or 'quintic' for boundary derivatives",
        )
    if method == "cubic" and given_a:
        raise InvalidValueError(
            ", ".join(given_a),
            "given",
            "None for method 'cubic'",
            f"method 'cubic' does not support acceleration conditions, got {', '.join(given_a)}; "
            "use 'quintic'",
        )


def _joint_endpoints(q0, qf) -> tuple[np.ndarray, np.ndarray]:
    """Joint endpoints as 1-D arrays of one common length ``dof >= 1``."""
    ends = []
    for name, value in (("q0", q0), ("qf", qf)):
        array = checks.fresh_float_array(value, name)
        expected = "a scalar or a 1-D vector of at least 1 DOF"
        if array.ndim > 1:
            raise InvalidValueError(
                name,
                array.shape,
                expected,
                f"{name} must be a scalar or a 1-D vector, got shape {array.shape}",
            )
        if array.size == 0:
            raise InvalidValueError(
                name, array.shape, expected, f"{name} must have at least 1 DOF, got an empty vector"
            )
        ends.append(array.reshape(-1))
    if ends[0].size != ends[1].size:
        raise InvalidValueError(
            "qf",
            ends[1].size,
            f"{ends[0].size} values like q0",
            f"q0 and qf must have the same number of values, got {ends[0].size} and {ends[1].size}",
        )
    return ends[0], ends[1]


def _joint_condition(value, name: str, dof: int) -> np.ndarray:
    """A joint boundary condition with exactly ``dof`` values (None means zeros)."""
    if value is None:
        return np.zeros(dof)
    array = checks.fresh_float_array(value, name)
    if array.ndim == 0 and dof > 1:
        raise InvalidValueError(
            name,
            float(array),
            f"{dof} values",
            f"{name} is the scalar {float(array)!r} for a {dof}-DOF trajectory; "
            f"broadcasting is not supported, give {dof} values",
        )
    if array.ndim > 1 or array.size != dof:
        raise InvalidValueError(
            name,
            array.shape,
            f"{dof} values",
            f"{name} must have the same number of values as q0 ({dof}), got shape {array.shape}",
        )
    return array.reshape(dof)


def _cartesian_vector(value, name: str, *, default_zero: bool = False) -> np.ndarray:
    """A Cartesian 3-vector: shape (3,), (3, 1) or (1, 3), returned as (3,)."""
    if value is None and default_zero:
        return np.zeros(3)
    array = checks.fresh_float_array(value, name)
    if array.shape not in ((3,), (3, 1), (1, 3)):
        raise InvalidValueError(
            name,
            array.shape,
            "3 values",
            f"{name} must have exactly 3 values, got shape {array.shape}",
        )
    return array.reshape(3)


def _rigid_transform(T, name: str) -> np.ndarray:
    """A 4x4 homogeneous rigid transform (:func:`~moro._model.checks.rigid_transform`)."""
    H = checks.fresh_float_array(T, name)
    try:
        return rigid_transform(H, name, _ROTATION_TOL)
    except InvalidValueError as error:
        raise InvalidValueError(
            name,
            error.value,
            error.expected,
            f"{name} is not a homogeneous rigid transform: {error}",
        ) from error


# --------------------------------------------------------------------------- time scaling


def _polynomial_profile(
    t: np.ndarray,
    method: str,
    x0: np.ndarray,
    xf: np.ndarray,
    v0: np.ndarray,
    vf: np.ndarray,
    a0: np.ndarray,
    af: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position, velocity and acceleration ``(N, k)`` of the polynomial profile ``method``.

    The profile is ``x(s) = sum_j c_j s**j`` with ``s = (t - t[0]) / T``; the boundary values
    are in time units (``v`` per second, ``a`` per second squared), so ``dx/ds = v T`` and
    ``d2x/ds2 = a T**2`` at the ends. Ignored conditions (velocity for linear, acceleration for
    linear and cubic) must be checked by the caller.
    """
    T = t[-1] - t[0]
    s = ((t - t[0]) / T)[:, None]
    delta = xf - x0
    V0, Vf, A0, Af = v0 * T, vf * T, a0 * T**2, af * T**2
    if method == "linear":
        coeffs = [x0, delta]
    elif method == "cubic":
        coeffs = [x0, V0, 3 * delta - 2 * V0 - Vf, -2 * delta + V0 + Vf]
    else:
        coeffs = [
            x0,
            V0,
            A0 / 2,
            10 * delta - 6 * V0 - 4 * Vf - (3 * A0 - Af) / 2,
            -15 * delta + 8 * V0 + 7 * Vf + (3 * A0 - 2 * Af) / 2,
            6 * delta - 3 * V0 - 3 * Vf - (A0 - Af) / 2,
        ]
    C = np.array(coeffs)  # (degree + 1, k)
    first = C[1:] * np.arange(1, len(C))[:, None]
    second = first[1:] * np.arange(1, len(first))[:, None]
    return _horner(C, s), _horner(first, s) / T, _horner(second, s) / T**2


def _horner(C: np.ndarray, s: np.ndarray) -> np.ndarray:
    """``sum_j C[j] s**j`` for coefficients ``C`` of shape (m, k) and ``s`` of shape (N, 1)."""
    result = np.zeros((s.shape[0], C.shape[1]))
    for row in C[::-1]:
        result = result * s + row
    return result


# --------------------------------------------------------------------------- result classes


@dataclass(eq=False, repr=False)
class JointTrajectory(TimeSampled):
    """Joint-space samples: ``q``, ``qd``, ``qdd`` of shape ``(N, dof)`` at times ``t`` (N,).

    Units follow the joints (radians or metres), per second and per second squared.
    """

    _display_fields = ("samples", "dof", "duration", "method")

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    method: str

    def __post_init__(self) -> None:
        self.t = _validate_times(self.t)
        self.method = _normalize_method(self.method)
        arrays = {
            name: checks.fresh_float_array(getattr(self, name), name) for name in ("q", "qd", "qdd")
        }
        shapes = {name: array.shape for name, array in arrays.items()}
        if len(set(shapes.values())) != 1:
            raise InvalidValueError(
                "q, qd, qdd",
                shapes,
                "identical shapes",
                f"q, qd and qdd must have identical shapes, got {shapes}",
            )
        shape = shapes["q"]
        expected = f"shape (N, dof) with N = {self.t.size} and dof >= 1"
        if len(shape) != 2:
            raise InvalidValueError(
                "q", shape, expected, f"q must have shape (N, dof), got shape {shape}"
            )
        if shape[0] != self.t.size:
            raise InvalidValueError(
                "q",
                shape,
                expected,
                f"q must have one row per time sample ({self.t.size}), got shape {shape}",
            )
        if shape[1] < 1:
            raise InvalidValueError(
                "q", shape, expected, f"q must have at least 1 DOF, got shape {shape}"
            )
        self.q, self.qd, self.qdd = arrays["q"], arrays["qd"], arrays["qdd"]

    @property
    def dof(self) -> int:
        """Number of joints (columns of ``q``)."""
        return int(self.q.shape[1])

    def __repr__(self) -> str:
        return (
            f"JointTrajectory(samples={self.samples}, dof={self.dof}, "
            f"duration={self.duration!r}, method={self.method!r})"
        )


def _cartesian_rows(value, name: str, samples: int) -> np.ndarray:
    """A ``(len(t), 3)`` float64 copy of ``value``."""
    array = checks.fresh_float_array(value, name)
    if array.shape != (samples, 3):
        raise InvalidValueError(
            name,
            array.shape,
            f"shape ({samples}, 3)",
            f"{name} must have shape (len(t), 3) = ({samples}, 3), got {array.shape}",
        )
    return array


@dataclass(eq=False, repr=False)
class PositionTrajectory(TimeSampled):
    """Cartesian point samples: ``p``, ``v``, ``a`` of shape ``(N, 3)`` (m, m/s, m/s²) at ``t``."""

    _display_fields = ("samples", "duration", "method")

    t: np.ndarray
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    method: str

    def __post_init__(self) -> None:
        self.t = _validate_times(self.t)
        self.method = _normalize_method(self.method)
        n = self.t.size
        self.p, self.v, self.a = (
            _cartesian_rows(getattr(self, name), name, n) for name in ("p", "v", "a")
        )

    def __repr__(self) -> str:
        return (
            f"PositionTrajectory(samples={self.samples}, duration={self.duration!r}, "
            f"method={self.method!r})"
        )


@dataclass(eq=False, repr=False)
class PoseTrajectory(TimeSampled):
    """Rigid-body pose samples at times ``t`` (N,), every vector in the base frame.

    ``p``, ``v``, ``a`` (N, 3): origin position, velocity, acceleration; ``R`` (N, 3, 3):
    orientation; ``omega``, ``alpha`` (N, 3): angular velocity and acceleration, defined by
    ``dR/dt = [omega]x R``. ``poses`` gives the (N, 4, 4) homogeneous transforms.
    """

    _display_fields = ("samples", "duration", "method")

    t: np.ndarray
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    R: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    method: str

    def __post_init__(self) -> None:
        self.t = _validate_times(self.t)
        self.method = _normalize_method(self.method)
        n = self.t.size
        self.p, self.v, self.a, self.omega, self.alpha = (
            _cartesian_rows(getattr(self, name), name, n)
            for name in ("p", "v", "a", "omega", "alpha")
        )
        R = checks.fresh_float_array(self.R, "R")
        if R.shape != (n, 3, 3):
            raise InvalidValueError(
                "R",
                R.shape,
                f"shape ({n}, 3, 3)",
                f"R must have shape (len(t), 3, 3) = ({n}, 3, 3), got {R.shape}",
            )
        gram_error = np.abs(np.einsum("nji,njk->nik", R, R) - np.eye(3)).max()
        if gram_error > _ROTATION_TOL or np.any(np.linalg.det(R) < 0):
            raise InvalidValueError(
                "R",
                gram_error,
                "rotation matrices",
                "R must hold rotation matrices (orthonormal, determinant +1), "
                f"got a deviation of {gram_error:.3g} from orthonormality",
            )
        self.R = R

    @property
    def poses(self) -> np.ndarray:
        """Homogeneous transforms of shape (N, 4, 4): ``[[R, p], [0, 0, 0, 1]]``."""
        H = np.zeros((self.samples, 4, 4))
        H[:, :3, :3] = self.R
        H[:, :3, 3] = self.p
        H[:, 3, 3] = 1.0
        return H

    def __repr__(self) -> str:
        return (
            f"PoseTrajectory(samples={self.samples}, duration={self.duration!r}, "
            f"method={self.method!r})"
        )


# --------------------------------------------------------------------------- public functions


def joint_trajectory(
    q0: ArrayLike,
    qf: ArrayLike,
    t: ArrayLike,
    *,
    method: str = "quintic",
    qd0: ArrayLike | None = None,
    qdf: ArrayLike | None = None,
    qdd0: ArrayLike | None = None,
    qddf: ArrayLike | None = None,
) -> JointTrajectory:
    """Joint-space trajectory from ``q0`` to ``qf`` sampled at the times ``t``, ``(N, dof)``.

    ``q``, ``qd``, ``qdd`` are the exact derivatives of the polynomial in
    ``s = (t - t[0]) / (t[-1] - t[0])``.

    Parameters
    ----------
    q0, qf : float or array_like, shape (dof,)
        End positions, joint units (rad or m); a scalar is 1 DOF.
    t : array_like, shape (N,)
        Times (s), strictly increasing, N >= 2; any time origin.
    method : {"linear", "cubic", "quintic"}
        Case-insensitive.
    qd0, qdf, qdd0, qddf : array_like, shape (dof,), optional
        Boundary velocities (cubic, quintic) and accelerations (quintic); None means 0.

    Returns
    -------
    JointTrajectory

    Raises
    ------
    ValueError
        For bad times, shapes, non-finite values, an unknown method or unsupported conditions.
    TypeError
        For non-numeric input or a method that is not a string.
    """
    method = _normalize_method(method)
    times = _validate_times(t)
    _check_boundary_support(method, {"qd0": qd0, "qdf": qdf}, {"qdd0": qdd0, "qddf": qddf})
    start, end = _joint_endpoints(q0, qf)
    dof = start.size
    conditions = [
        _joint_condition(value, name, dof)
        for name, value in (("qd0", qd0), ("qdf", qdf), ("qdd0", qdd0), ("qddf", qddf))
    ]
    q, qd, qdd = _polynomial_profile(times, method, start, end, *conditions)
    return JointTrajectory(t=times, q=q, qd=qd, qdd=qdd, method=method)


def position_trajectory(
    p0: ArrayLike,
    pf: ArrayLike,
    t: ArrayLike,
    *,
    method: str = "quintic",
    v0: ArrayLike | None = None,
    vf: ArrayLike | None = None,
    a0: ArrayLike | None = None,
    af: ArrayLike | None = None,
) -> PositionTrajectory:
    """Straight-line trajectory of a point from ``p0`` to ``pf`` at the times ``t``, ``(N, 3)`` m.

    ``p`` can be given to ``moro.inverse_kinematics.solve_position_trajectory``.

    Parameters
    ----------
    p0, pf : array_like, shape (3,), (3, 1) or (1, 3)
        End points (m), in one frame.
    t : array_like, shape (N,)
        Times (s), strictly increasing, N >= 2; any time origin.
    method : {"linear", "cubic", "quintic"}
        Case-insensitive.
    v0, vf, a0, af : array_like, shape (3,), optional
        Boundary velocities (cubic, quintic) and accelerations (quintic); None means 0.

    Returns
    -------
    PositionTrajectory

    Raises
    ------
    ValueError
        For bad times, shapes, non-finite values, an unknown method or unsupported conditions.
    TypeError
        For non-numeric input or a method that is not a string.
    """
    method = _normalize_method(method)
    times = _validate_times(t)
    _check_boundary_support(method, {"v0": v0, "vf": vf}, {"a0": a0, "af": af})
    start, end = _cartesian_vector(p0, "p0"), _cartesian_vector(pf, "pf")
    conditions = [
        _cartesian_vector(value, name, default_zero=True)
        for name, value in (("v0", v0), ("vf", vf), ("a0", a0), ("af", af))
    ]
    p, v, a = _polynomial_profile(times, method, start, end, *conditions)
    return PositionTrajectory(t=times, p=p, v=v, a=a, method=method)


def pose_trajectory(
    T0: ArrayLike, Tf: ArrayLike, t: ArrayLike, *, method: str = "quintic"
) -> PoseTrajectory:
    """Rigid-body trajectory from pose ``T0`` to ``Tf`` at the times ``t``, at rest at both ends.

    The origin follows ``position_trajectory(p0, pf, t, method=method)``. With the same scalar
    time scaling ``s(t)`` from 0 to 1 and ``w = log(R0^T Rf)`` (the shortest rotation, angle in
    ``[0, pi]``), ``R(t) = R0 exp(s(t) [w]x)``, ``omega = s'(t) R0 w`` and
    ``alpha = s''(t) R0 w``, both in the base frame (constant axis ``R0 w``).

    Parameters
    ----------
    T0, Tf : array_like, shape (4, 4)
        Homogeneous rigid transforms (NumPy array, nested lists or SymPy matrix of numbers):
        poses of a body frame in the base frame, metres.
    t : array_like, shape (N,)
        Times (s), strictly increasing, N >= 2; any time origin.
    method : {"linear", "cubic", "quintic"}
        Case-insensitive.

    Returns
    -------
    PoseTrajectory

    Raises
    ------
    ValueError
        For bad times, a transform outside SE(3) or an unknown method.
    TypeError
        For non-numeric input or a method that is not a string.
    """
    from scipy.spatial.transform import Rotation

    method = _normalize_method(method)
    times = _validate_times(t)
    H0, Hf = _rigid_transform(T0, "T0"), _rigid_transform(Tf, "Tf")
    position = position_trajectory(H0[:3, 3], Hf[:3, 3], times, method=method)
    zero, one = np.zeros(1), np.ones(1)
    s, ds, dds = _polynomial_profile(times, method, zero, one, zero, zero, zero, zero)
    R0 = H0[:3, :3]
    rotvec = Rotation.from_matrix(R0.T @ Hf[:3, :3]).as_rotvec()
    R = R0 @ Rotation.from_rotvec(s * rotvec).as_matrix()
    axis_in_base = R0 @ rotvec
    return PoseTrajectory(
        t=times,
        p=position.p,
        v=position.v,
        a=position.a,
        R=R,
        omega=ds * axis_in_base,
        alpha=dds * axis_in_base,
        method=method,
    )
