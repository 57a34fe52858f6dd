"""Differential kinematics: task Jacobians, Cartesian velocities, SVD diagnostics, velocity IK.

The task Jacobian is a selection of rows of the geometric Jacobian ``robot.J`` of the tool
origin, rows ``[vx, vy, vz, wx, wy, wz]`` in world axes (m/s and rad/s per joint rate in rad/s
or m/s). ``task`` is ``"twist"`` (all six rows, default), ``"linear"``, ``"angular"`` or an
ordered sequence of row names; the task order is the row order of every result.

``task_jacobian`` and ``cartesian_velocity`` are symbolic (SymPy, exact input stays exact). The
diagnostics (``singular_values``, ``jacobian_rank``, ``condition_number``, ``is_singular``,
``manipulability``) and ``solve_velocity_ik`` are numerical: a ``Robot`` is evaluated through
``robot.numeric(parameters)``, any object with ``J``, ``qs`` and ``dof`` through its symbolic
``J`` (lambdified once per object). The default rank threshold is
``max(m, n) * eps(float64) * sigma_max``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from sympy import Basic, Matrix, sympify

from moro._ik.results import format_numbers
from moro._model.dh_rows import variable_candidates
from moro._model.parameters import checked_parameters
from moro._numeric.resolver import (
    DIFFERENTIAL_INTERFACE,
    check_dimensions,
    check_interface,
    numeric_model,
)
from moro.core import Robot

__all__ = [
    "VelocityIKSolution",
    "cartesian_velocity",
    "condition_number",
    "is_singular",
    "jacobian_rank",
    "manipulability",
    "singular_values",
    "solve_velocity_ik",
    "task_jacobian",
]

_COMPONENTS = ("vx", "vy", "vz", "wx", "wy", "wz")
_PRESETS = {"linear": (0, 1, 2), "angular": (3, 4, 5), "twist": (0, 1, 2, 3, 4, 5)}
_INTERFACE = "differential-kinematics"

MESSAGE_ACHIEVED = "Desired velocity achieved within tolerance."
MESSAGE_ACHIEVED_LIMITED = (
    "Desired velocity achieved within tolerance after limiting joint velocities."
)
MESSAGE_NOT_ACHIEVED = "Desired velocity not achieved: the residual exceeds the tolerance."
MESSAGE_NOT_ACHIEVED_LIMITED = "Desired velocity not achieved after limiting joint velocities: the residual exceeds the tolerance."


# ---------------------------------------------------------------------- arguments
def _task_rows(task) -> tuple[int, ...]:
    """Row indices of ``task`` (a preset name or an ordered sequence of component names)."""
    if isinstance(task, str):
        key = task.strip().lower()
        if key not in _PRESETS:
            raise ValueError(
                f"Unknown task preset {task!r}: expected 'linear', 'angular' or 'twist', or a sequence of {', '.join(_COMPONENTS)}"
            )
        return _PRESETS[key]
    if not isinstance(task, Sequence):
        raise TypeError(
            f"task must be a preset name or a sequence of component names, got {type(task).__name__}"
        )
    if len(task) == 0:
        raise ValueError(
            f"task must name at least one component of {', '.join(_COMPONENTS)}, got an empty sequence"
        )
    rows = []
    for component in task:
        if not isinstance(component, str):
            raise TypeError(
                f"task components must be strings, got {component!r} ({type(component).__name__})"
            )
        key = component.strip().lower()
        if key not in _COMPONENTS:
            raise ValueError(
                f"Unknown task component {component!r}: expected one of {', '.join(_COMPONENTS)}"
            )
        index = _COMPONENTS.index(key)
        if index in rows:
            raise ValueError(
                f"task has a duplicate component {component!r}; each of {', '.join(_COMPONENTS)} may appear once"
            )
        rows.append(index)
    return tuple(rows)


def _checked_robot(robot) -> int:
    """The robot's dof after checking its interface and sizes (a ``Robot`` is consistent, and
    its symbolic ``J`` is not built just for the check)."""
    if isinstance(robot, Robot):
        return robot.dof
    check_interface(robot, DIFFERENTIAL_INTERFACE, _INTERFACE)
    return check_dimensions(robot, with_pose=False)


def _joint_entries(value, dof: int, name: str, what: str = "joint") -> list:
    """``dof`` values, one per ``what`` (list, tuple, column, row or 1-D array), as SymPy objects."""
    if (
        value is None
        or isinstance(value, (str, bytes, numbers.Number))
        or (isinstance(value, Basic) and not getattr(value, "is_Matrix", False))
    ):
        raise TypeError(
            f"{name} must be a sequence of {dof} joint values, got {type(value).__name__} {value!r}"
        )
    if getattr(value, "is_Matrix", False):
        if 1 not in value.shape:
            raise ValueError(
                f"{name} must be a column or row of exactly {dof} components, got shape {value.shape}"
            )
        entries = list(value)
    elif isinstance(value, np.ndarray):
        if value.ndim == 0:
            raise TypeError(f"{name} must be a sequence of {dof} joint values, got a 0-d array")
        if value.ndim > 2 or (value.ndim == 2 and 1 not in value.shape):
            raise ValueError(
                f"{name} must be one-dimensional with exactly {dof} components, got shape {value.shape}"
            )
        entries = value.ravel().tolist()
    else:
        try:
            entries = list(value)
        except TypeError as error:
            raise TypeError(
                f"{name} must be a sequence of {dof} joint values, got {type(value).__name__}"
            ) from error
    if len(entries) != dof:
        raise ValueError(
            f"{name} must have exactly {dof} components (one per {what}), got {len(entries)}"
        )
    for k, entry in enumerate(entries):
        if entry is None:
            raise ValueError(f"{name}[{k}] is None; expected a number or a SymPy expression")
    try:
        return [sympify(entry) for entry in entries]
    except Exception as error:  # SymPy raises several types for unconvertible input
        raise ValueError(
            f"{name} must hold numbers or SymPy expressions, got {entries!r}"
        ) from error


def _joint_numbers(value, dof: int, name: str, values: dict, what: str = "joint") -> np.ndarray:
    """``dof`` values as finite floats, ``parameters`` applied to symbolic entries."""
    numbers_out = []
    for k, entry in enumerate(_joint_entries(value, dof, name, what)):
        entry = entry.xreplace(values)
        unresolved = variable_candidates(entry)
        if unresolved:
            raise ValueError(
                f"{name}[{k}] = {entry} has unresolved symbols {', '.join(sorted(map(str, unresolved)))}"
            )
        number = complex(entry.evalf())
        if abs(number.imag) > 1e-12 * max(1.0, abs(number.real)):
            raise ValueError(f"{name}[{k}] must be real, got the complex value {number}")
        if not math.isfinite(number.real):
            raise ValueError(f"{name}[{k}] must be finite, got {number.real}")
        numbers_out.append(number.real)
    return np.array(numbers_out, dtype=float)


def _positive_real(value, name: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(
            f"{name} must be a positive real number, got {value!r} ({type(value).__name__})"
        )
    number = float(value)
    if not (math.isfinite(number) and number > 0):
        raise ValueError(f"{name} must be a positive finite real number, got {value!r}")
    return number


# ---------------------------------------------------------------------- symbolic
def task_jacobian(robot, q=None, *, task="twist", parameters=None) -> Matrix:
    """The ``m x n`` task Jacobian (SymPy): rows of ``robot.J`` in task order.

    With ``q`` the joint values are substituted (exact values stay exact), then ``parameters``;
    symbols may remain.
    """
    dof = _checked_robot(robot)
    rows = _task_rows(task)
    values = checked_parameters(parameters)
    J = Matrix(robot.J).extract(list(rows), list(range(dof)))
    if q is not None:
        J = J.xreplace(dict(zip(robot.qs, _joint_entries(q, dof, "q"))))
    return J.xreplace(values) if values else J


def cartesian_velocity(robot, q, qd, *, task="twist", parameters=None) -> Matrix:
    """The task velocity ``J_task(q) qd`` as an ``m x 1`` SymPy column (exact arithmetic kept).

    ``ValueError`` ("unresolved symbols") names any symbol still left after substitution.
    """
    dof = _checked_robot(robot)
    values = checked_parameters(parameters)
    J = task_jacobian(robot, _joint_entries(q, dof, "q"), task=task, parameters=parameters)
    velocity = J * Matrix(_joint_entries(qd, dof, "qd")).xreplace(values)
    unresolved = set().union(*(variable_candidates(x) for x in velocity))
    if unresolved:
        raise ValueError(
            f"cartesian_velocity has unresolved symbols {', '.join(sorted(map(str, unresolved)))}: give their values "
            "in q, qd or parameters={symbol: value}"
        )
    return velocity


# ---------------------------------------------------------------------- numerical
def _numeric_task_jacobian(robot, q, task, parameters) -> np.ndarray:
    """The task Jacobian at ``q`` as a finite float ``(m, n)`` array."""
    dof = _checked_robot(robot)
    rows = _task_rows(task)
    values = checked_parameters(parameters)
    q = _joint_numbers(q, dof, "q", values)
    model = numeric_model(robot, parameters, DIFFERENTIAL_INTERFACE, _INTERFACE)
    if hasattr(model, "resolve"):
        model.resolve(("J",))
    J = model.jacobian(q)[list(rows)]
    if not np.isfinite(J).all():
        raise ValueError(f"the Jacobian at q = {q.tolist()} is not finite: {J.tolist()}")
    return J


def _svd_values(J: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.svd(J, compute_uv=False)
    except np.linalg.LinAlgError as error:
        raise RuntimeError(f"the SVD of the task Jacobian failed: {error}") from error


def _threshold(sigma: np.ndarray, shape: tuple[int, int], tol) -> float:
    if tol is not None:
        return _positive_real(tol, "tol")
    return max(shape) * np.finfo(float).eps * sigma[0] if sigma.size and sigma[0] > 0 else 0.0


def _rank(sigma: np.ndarray, shape, tol=None) -> int:
    return int(np.count_nonzero(sigma > _threshold(sigma, shape, tol)))


def singular_values(robot, q, *, task="twist", parameters=None) -> Matrix:
    """Singular values of the task Jacobian at ``q``, descending, as a SymPy column of floats."""
    sigma = _svd_values(_numeric_task_jacobian(robot, q, task, parameters))
    return Matrix(sigma.tolist())


def jacobian_rank(robot, q, *, task="twist", parameters=None, tol=None) -> int:
    """Number of singular values above ``tol`` (absolute) or the default threshold."""
    J = _numeric_task_jacobian(robot, q, task, parameters)
    return _rank(_svd_values(J), J.shape, tol)


def condition_number(robot, q, *, task="twist", parameters=None) -> float:
    """``sigma_max / sigma_min``; ``math.inf`` when the rank is below ``min(m, n)``."""
    J = _numeric_task_jacobian(robot, q, task, parameters)
    sigma = _svd_values(J)
    if _rank(sigma, J.shape) < min(J.shape):
        return math.inf
    return float(sigma[0] / sigma[-1])


def is_singular(robot, q, *, task="twist", parameters=None, tol=None) -> bool:
    """``True`` when the rank (threshold as in :func:`jacobian_rank`) is below ``min(m, n)``."""
    J = _numeric_task_jacobian(robot, q, task, parameters)
    return _rank(_svd_values(J), J.shape, tol) < min(J.shape)


def manipulability(robot, q, *, task, parameters=None) -> float:
    """Yoshikawa manipulability ``sqrt(det(J J^T))``: the product of the singular values.

    Exactly ``0.0`` when the task has more rows than the robot has joints, or is rank-deficient.
    """
    J = _numeric_task_jacobian(robot, q, task, parameters)
    m, n = J.shape
    sigma = _svd_values(J)
    if m > n or _rank(sigma, J.shape) < m:
        return 0.0
    return float(np.prod(sigma))


@dataclass(frozen=True)
class VelocityIKSolution:
    """Result of :func:`solve_velocity_ik`; vectors are SymPy columns of floats.

    ``qd`` (rad/s or m/s) after limiting, ``unconstrained_qd`` before; ``achieved_velocity =
    J qd`` and ``residual = desired_velocity - achieved_velocity`` in task order.
    """

    qd: Matrix
    unconstrained_qd: Matrix
    desired_velocity: Matrix
    achieved_velocity: Matrix
    residual: Matrix
    residual_norm: float
    rank: int
    condition_number: float
    method: str
    success: bool
    limited: bool
    message: str

    def _repr_html_(self) -> str:
        from moro._display.html import html_table

        status = "success" if self.success else "failed"
        rows = [
            (name.replace("_", " "), format_numbers(getattr(self, name)))
            for name in (
                "qd",
                "unconstrained_qd",
                "desired_velocity",
                "achieved_velocity",
                "residual",
            )
        ]
        rows += [
            ("residual norm", f"{self.residual_norm:.2e}"),
            ("rank", self.rank),
            ("condition number", f"{self.condition_number:.4g}"),
            ("method", self.method),
            ("limited", self.limited),
            ("message", self.message),
        ]
        return html_table(f"VelocityIKSolution: {status}", rows, header=("field", "value"))


def _velocity_limits(limits, dof: int) -> tuple[np.ndarray, np.ndarray] | None:
    if limits is None:
        return None
    if isinstance(limits, (str, bytes)) or not isinstance(limits, (Sequence, np.ndarray)):
        raise TypeError(
            f"joint_velocity_limits must be None or a sequence of {dof} entries, got {type(limits).__name__}"
        )
    if len(limits) != dof:
        raise ValueError(
            f"joint_velocity_limits must have exactly {dof} entries (one per joint), got {len(limits)}"
        )
    lower, upper = np.empty(dof), np.empty(dof)
    for k, entry in enumerate(limits):
        where = f"joint_velocity_limits[{k}]"
        if isinstance(entry, (Sequence, np.ndarray)) and not isinstance(entry, str):
            if len(entry) != 2:
                raise ValueError(
                    f"{where} must be a positive number v or a pair (lo, hi), got {entry!r}"
                )
            lo, hi = (_real_number(x, where) for x in entry)
            if not lo < hi:
                raise ValueError(f"{where} must satisfy lo < hi, got {entry!r}")
        else:
            v = _real_number(entry, where)
            if not v > 0:
                raise ValueError(f"{where} must be positive (meaning [-v, v]), got {entry!r}")
            lo, hi = -v, v
        lower[k], upper[k] = lo, hi
    return lower, upper


def _real_number(value, where: str) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{where} must hold real numbers, got {value!r} ({type(value).__name__})")
    number = float(value)
    if math.isnan(number):
        raise ValueError(f"{where} must not be NaN")
    return number


def _column(values: np.ndarray) -> Matrix:
    return Matrix(np.asarray(values, dtype=float).tolist())


def solve_velocity_ik(
    robot,
    q,
    velocity,
    *,
    task="twist",
    method="pinv",
    damping=None,
    joint_velocity_limits=None,
    parameters=None,
    tol=1e-9,
) -> VelocityIKSolution:
    """Joint rates ``qd`` producing the task ``velocity`` at ``q``, from one SVD ``J = U S V^T``.

    ``qd = V diag(gain) U^T v`` with ``gain = 1/sigma`` above the default rank threshold
    (``"pinv"``) or ``sigma / (sigma^2 + damping^2)`` (``"dls"``); then clipped to
    ``joint_velocity_limits``. ``success`` iff ``||v - J qd|| <= tol``.
    """
    if not isinstance(method, str):
        raise TypeError(f"method must be a string, 'pinv' or 'dls', got {type(method).__name__}")
    key = method.strip().lower()
    if key not in ("pinv", "dls"):
        raise ValueError(f"Unknown method {method!r}: expected 'pinv' or 'dls'")
    if key == "dls" and damping is None:
        raise ValueError("damping is required for method 'dls' (a positive real number)")
    if key == "pinv" and damping is not None:
        raise ValueError(
            f"damping must be None for method 'pinv' (got {damping!r}); use method='dls' for damping"
        )
    lam = _positive_real(damping, "damping") if key == "dls" else 0.0
    tol = _positive_real(tol, "tol")
    J = _numeric_task_jacobian(robot, q, task, parameters)
    m, n = J.shape
    desired = _joint_numbers(velocity, m, "velocity", checked_parameters(parameters), "task row")
    limits = _velocity_limits(joint_velocity_limits, n)
    try:
        U, sigma, Vt = np.linalg.svd(J, full_matrices=False)
    except np.linalg.LinAlgError as error:
        raise RuntimeError(f"the SVD of the task Jacobian failed: {error}") from error
    rank = _rank(sigma, J.shape)
    if key == "pinv":
        threshold = _threshold(sigma, J.shape, None)
        gain = np.divide(1.0, sigma, out=np.zeros_like(sigma), where=sigma > threshold)
    else:
        gain = sigma / (sigma**2 + lam**2)
    unconstrained = Vt.T @ (gain * (U.T @ desired))
    qd = unconstrained if limits is None else np.clip(unconstrained, *limits)
    limited = bool(np.any(qd != unconstrained))
    achieved = J @ qd
    residual = desired - achieved
    norm = float(np.linalg.norm(residual))
    success = norm <= tol
    if success:
        message = MESSAGE_ACHIEVED_LIMITED if limited else MESSAGE_ACHIEVED
    else:
        message = MESSAGE_NOT_ACHIEVED_LIMITED if limited else MESSAGE_NOT_ACHIEVED
    return VelocityIKSolution(
        qd=_column(qd),
        unconstrained_qd=_column(unconstrained),
        desired_velocity=_column(desired),
        achieved_velocity=_column(achieved),
        residual=_column(residual),
        residual_norm=norm,
        rank=rank,
        condition_number=math.inf if rank < min(m, n) else float(sigma[0] / sigma[-1]),
        method=key,
        success=success,
        limited=limited,
        message=message,
    )
