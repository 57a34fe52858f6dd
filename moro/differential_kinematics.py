"""Differential kinematics: task Jacobians, Cartesian velocities, SVD diagnostics, velocity IK.

The task Jacobian is a selection of rows of the geometric Jacobian ``robot.J`` of the tool
origin, rows ``[vx, vy, vz, wx, wy, wz]`` in world axes (m/s and rad/s per joint rate in rad/s
or m/s). ``task`` is ``"twist"`` (all six rows, default), ``"linear"``, ``"angular"`` or an
ordered sequence of row names; the task order is the row order of every result.

``task_jacobian`` and ``cartesian_velocity`` are symbolic (SymPy, exact input stays exact). The
diagnostics (``singular_values``, ``jacobian_rank``, ``condition_number``, ``is_singular``,
``manipulability``) and ``solve_velocity_ik`` are numerical: a ``Robot`` is evaluated through
``robot.numeric(parameters)``, a ``NumericRobot`` as it is (without ``parameters``), any object
with ``J``, ``qs`` and ``dof`` through its symbolic ``J`` (lambdified once per object). The
default rank threshold is ``max(m, n) * eps(float64) * sigma_max``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from sympy import Matrix

from moro._ik.results import format_numbers
from moro._model import checks
from moro._model.checks import choice, is_finite, positive_number, real_number
from moro._model.dh_rows import variable_candidates
from moro._model.parameters import checked_parameters
from moro._numeric.resolver import (
    DIFFERENTIAL_INTERFACE,
    check_dimensions,
    check_interface,
    numeric_model,
    numeric_robot,
)
from moro.core import Robot
from moro.errors import EngineError, InvalidTypeError, InvalidValueError, MoroError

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

RobotLike = Any  # an object with J (6 x dof), qs and dof
JointValues = Sequence | np.ndarray | Matrix
Task = str | Sequence[str]

MESSAGE_ACHIEVED = "Desired velocity achieved within tolerance."
MESSAGE_ACHIEVED_LIMITED = (
    "Desired velocity achieved within tolerance after limiting joint velocities."
)
MESSAGE_NOT_ACHIEVED = "Desired velocity not achieved: the residual exceeds the tolerance."
MESSAGE_NOT_ACHIEVED_LIMITED = (
    "Desired velocity not achieved after limiting joint velocities: the residual exceeds the "
    "tolerance."
)


# ---------------------------------------------------------------------- arguments
def _option(value, name: str, options: Sequence[str], message: str) -> str:
    """:func:`~moro._model.checks.choice` with this module's own message (kept from before)."""
    try:
        return choice(value, name, options)
    except MoroError as error:
        raise type(error)(error.argument, error.value, error.expected, message) from None


def _task_rows(task) -> tuple[int, ...]:
    """Row indices of ``task`` (a preset name or an ordered sequence of component names)."""
    components = ", ".join(_COMPONENTS)
    if isinstance(task, str):
        preset = _option(
            task,
            "task",
            tuple(_PRESETS),
            f"Unknown task preset {task!r}: expected 'linear', 'angular' or 'twist', or a "
            f"sequence of {components}",
        )
        return _PRESETS[preset]
    if not isinstance(task, Sequence):
        raise InvalidTypeError(
            "task",
            task,
            "a preset name or a sequence of component names",
            "task must be a preset name or a sequence of component names, got "
            f"{type(task).__name__}",
        )
    if len(task) == 0:
        raise InvalidValueError(
            "task",
            task,
            "at least one component",
            f"task must name at least one component of {components}, got an empty sequence",
        )
    rows = []
    for component in task:
        key = _option(
            component,
            "task component",
            _COMPONENTS,
            f"Unknown task component {component!r}: task components must be strings, one of "
            f"{components}",
        )
        if _COMPONENTS.index(key) in rows:
            raise InvalidValueError(
                "task",
                task,
                "distinct components",
                f"task has a duplicate component {component!r}; each of {components} may "
                "appear once",
            )
        rows.append(_COMPONENTS.index(key))
    return tuple(rows)


def _checked_robot(robot) -> int:
    """The robot's dof after checking its interface and sizes (a ``Robot`` is consistent, and
    its symbolic ``J`` is not built just for the check)."""
    if isinstance(robot, Robot):
        return robot.dof
    check_interface(robot, DIFFERENTIAL_INTERFACE, _INTERFACE)
    return check_dimensions(robot, with_pose=False)


def _joint_numbers(value, dof: int, name: str, values: dict, what: str = "joint") -> np.ndarray:
    """``dof`` values as finite floats, ``parameters`` applied to symbolic entries."""
    numbers_out = []
    for k, entry in enumerate(checks.joint_entries(value, dof, name, what)):
        where = f"{name}[{k}]"
        entry = entry.xreplace(values)
        unresolved = ", ".join(sorted(map(str, variable_candidates(entry))))
        if unresolved:
            raise InvalidValueError(
                where, entry, "a number", f"{where} = {entry} has unresolved symbols {unresolved}"
            )
        numbers_out.append(real_number(checks.evaluated_real(entry, where), where))
    return np.array(numbers_out, dtype=float)


# ---------------------------------------------------------------------- symbolic
def task_jacobian(
    robot: Robot | RobotLike,
    q: JointValues | None = None,
    *,
    task: Task = "twist",
    parameters: Mapping | None = None,
) -> Matrix:
    """The ``m x n`` task Jacobian (SymPy): rows of ``robot.J`` in task order.

    With ``q`` the joint values are substituted (exact values stay exact), then ``parameters``;
    symbols may remain.

    Parameters
    ----------
    robot : Robot or robot-like
        A ``Robot`` or an object with ``J``, ``qs`` and ``dof``.
    q : sequence, shape (dof,)
        Joint values (rad or m); numbers or SymPy expressions resolved by ``parameters``.
    task : str or sequence of str
        ``"twist"``, ``"linear"``, ``"angular"`` or component names (``"vx"`` ... ``"wz"``).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.

    Returns
    -------
    Matrix, shape (m, dof)

    Raises
    ------
    ValueError
        For a bad ``task`` or ``q`` (``nan``, ``oo``), unresolved symbols or a non-finite
        Jacobian.
    TypeError
        For arguments of the wrong kind.
    """
    dof = _checked_robot(robot)
    rows = _task_rows(task)
    values = checked_parameters(parameters)
    J = Matrix(robot.J).extract(list(rows), list(range(dof)))
    if q is not None:
        entries = checks.finite_entries(Matrix(checks.joint_entries(q, dof, "q")), "q")
        J = J.xreplace(dict(zip(robot.qs, entries)))
    return J.xreplace(values) if values else J


def cartesian_velocity(
    robot: Robot | RobotLike,
    q: JointValues,
    qd: JointValues,
    *,
    task: Task = "twist",
    parameters: Mapping | None = None,
) -> Matrix:
    """The task velocity ``J_task(q) qd`` as an ``m x 1`` SymPy column (exact arithmetic kept).

    ``ValueError`` ("unresolved symbols") names any symbol still left after substitution.

    Parameters
    ----------
    robot : Robot or robot-like
        A ``Robot`` or an object with ``J``, ``qs`` and ``dof``.
    q : sequence, shape (dof,)
        Joint values (rad or m); numbers or SymPy expressions resolved by ``parameters``.
    task : str or sequence of str
        ``"twist"``, ``"linear"``, ``"angular"`` or component names (``"vx"`` ... ``"wz"``).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.
    qd : sequence, shape (dof,)
        Joint rates (rad/s or m/s).

    Returns
    -------
    Matrix, shape (m, 1)

    Raises
    ------
    ValueError
        For a bad ``task``, ``q`` or ``qd`` (``nan``, ``oo``), unresolved symbols or a
        non-finite Jacobian.
    TypeError
        For arguments of the wrong kind.
    """
    dof = _checked_robot(robot)
    values = checked_parameters(parameters)
    J = task_jacobian(robot, checks.joint_entries(q, dof, "q"), task=task, parameters=parameters)
    rates = checks.finite_entries(Matrix(checks.joint_entries(qd, dof, "qd")), "qd")
    velocity = J * rates.xreplace(values)
    unresolved = set().union(*(variable_candidates(x) for x in velocity))
    if unresolved:
        names = ", ".join(sorted(map(str, unresolved)))
        raise InvalidValueError(
            "parameters",
            names,
            "a value for every symbol",
            f"cartesian_velocity has unresolved symbols {names}: give their values in q, qd or "
            "parameters={symbol: value}",
        )
    return velocity


# ---------------------------------------------------------------------- numerical
def _numeric_task_jacobian(robot, q, task, parameters) -> np.ndarray:
    """The task Jacobian at ``q`` as a finite float ``(m, n)`` array."""
    from moro.numeric import NumericRobot

    if isinstance(robot, NumericRobot):  # numbers already: no parameters, no symbolic J
        rows = _task_rows(task)
        numeric = numeric_robot(robot, parameters)
        q = _joint_numbers(q, numeric.dof, "q", {})
        J = numeric.jacobian(q)[list(rows)]
    else:
        dof = _checked_robot(robot)
        rows = _task_rows(task)
        values = checked_parameters(parameters)
        q = _joint_numbers(q, dof, "q", values)
        model = numeric_model(robot, parameters, DIFFERENTIAL_INTERFACE, _INTERFACE)
        if hasattr(model, "resolve"):
            model.resolve(("J",))
        J = model.jacobian(q)[list(rows)]
    if not is_finite(J):
        raise InvalidValueError(
            "q",
            q.tolist(),
            "a configuration with a finite Jacobian",
            f"the Jacobian at q = {q.tolist()} is not finite: {J.tolist()}",
        )
    return J


def _svd(J: np.ndarray, compute_uv: bool = False):
    """NumPy's reduced SVD of the task Jacobian; a failure is an :class:`EngineError`."""
    try:
        return np.linalg.svd(J, full_matrices=False, compute_uv=compute_uv)
    except np.linalg.LinAlgError as error:
        raise EngineError(
            "J", J.tolist(), "a matrix with an SVD", f"the SVD of the task Jacobian failed: {error}"
        ) from error


def _threshold(sigma: np.ndarray, shape: tuple[int, int], tol) -> float:
    if tol is not None:
        return positive_number(tol, "tol")
    return max(shape) * np.finfo(float).eps * sigma[0] if sigma.size and sigma[0] > 0 else 0.0


def _rank(sigma: np.ndarray, shape, tol=None) -> int:
    return int(np.count_nonzero(sigma > _threshold(sigma, shape, tol)))


def singular_values(
    robot: Robot | RobotLike,
    q: JointValues,
    *,
    task: Task = "twist",
    parameters: Mapping | None = None,
) -> Matrix:
    """Singular values of the task Jacobian at ``q``, descending, as a SymPy column of floats.

    Parameters
    ----------
    robot : Robot, NumericRobot or robot-like
        A ``Robot``, a ``NumericRobot`` (then no ``parameters``) or an object with ``J``, ``qs``
        and ``dof``.
    q : sequence, shape (dof,)
        Joint values (rad or m); numbers or SymPy expressions resolved by ``parameters``.
    task : str or sequence of str
        ``"twist"``, ``"linear"``, ``"angular"`` or component names (``"vx"`` ... ``"wz"``).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.

    Returns
    -------
    Matrix, shape (min(m, n), 1)

    Raises
    ------
    ValueError
        For a bad ``task`` or ``q``, unresolved symbols or a non-finite Jacobian.
    TypeError
        For arguments of the wrong kind.
    """
    sigma = _svd(_numeric_task_jacobian(robot, q, task, parameters))
    return Matrix(sigma.tolist())


def jacobian_rank(
    robot: Robot | RobotLike,
    q: JointValues,
    *,
    task: Task = "twist",
    parameters: Mapping | None = None,
    tol: float | None = None,
) -> int:
    """Number of singular values above ``tol`` (absolute) or the default threshold.

    Parameters
    ----------
    robot : Robot, NumericRobot or robot-like
        A ``Robot``, a ``NumericRobot`` (then no ``parameters``) or an object with ``J``, ``qs``
        and ``dof``.
    q : sequence, shape (dof,)
        Joint values (rad or m); numbers or SymPy expressions resolved by ``parameters``.
    task : str or sequence of str
        ``"twist"``, ``"linear"``, ``"angular"`` or component names (``"vx"`` ... ``"wz"``).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.
    tol : float, optional
        Absolute threshold on the singular values, ``> 0``.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        For a bad ``task`` or ``q``, unresolved symbols or a non-finite Jacobian.
    TypeError
        For arguments of the wrong kind.
    """
    J = _numeric_task_jacobian(robot, q, task, parameters)
    return _rank(_svd(J), J.shape, tol)


def condition_number(
    robot: Robot | RobotLike,
    q: JointValues,
    *,
    task: Task = "twist",
    parameters: Mapping | None = None,
) -> float:
    """``sigma_max / sigma_min``; ``math.inf`` when the rank is below ``min(m, n)``.

    Parameters
    ----------
    robot : Robot, NumericRobot or robot-like
        A ``Robot``, a ``NumericRobot`` (then no ``parameters``) or an object with ``J``, ``qs``
        and ``dof``.
    q : sequence, shape (dof,)
        Joint values (rad or m); numbers or SymPy expressions resolved by ``parameters``.
    task : str or sequence of str
        ``"twist"``, ``"linear"``, ``"angular"`` or component names (``"vx"`` ... ``"wz"``).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For a bad ``task`` or ``q``, unresolved symbols or a non-finite Jacobian.
    TypeError
        For arguments of the wrong kind.
    """
    J = _numeric_task_jacobian(robot, q, task, parameters)
    sigma = _svd(J)
    if _rank(sigma, J.shape) < min(J.shape):
        return math.inf
    return float(sigma[0] / sigma[-1])


def is_singular(
    robot: Robot | RobotLike,
    q: JointValues,
    *,
    task: Task = "twist",
    parameters: Mapping | None = None,
    tol: float | None = None,
) -> bool:
    """``True`` when the rank (threshold as in :func:`jacobian_rank`) is below ``min(m, n)``.

    Parameters
    ----------
    robot : Robot, NumericRobot or robot-like
        A ``Robot``, a ``NumericRobot`` (then no ``parameters``) or an object with ``J``, ``qs``
        and ``dof``.
    q : sequence, shape (dof,)
        Joint values (rad or m); numbers or SymPy expressions resolved by ``parameters``.
    task : str or sequence of str
        ``"twist"``, ``"linear"``, ``"angular"`` or component names (``"vx"`` ... ``"wz"``).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.
    tol : float, optional
        Absolute threshold on the singular values, ``> 0``.

    Returns
    -------
    bool

    Raises
    ------
    ValueError
        For a bad ``task`` or ``q``, unresolved symbols or a non-finite Jacobian.
    TypeError
        For arguments of the wrong kind.
    """
    J = _numeric_task_jacobian(robot, q, task, parameters)
    return _rank(_svd(J), J.shape, tol) < min(J.shape)


def manipulability(
    robot: Robot | RobotLike, q: JointValues, *, task: Task, parameters: Mapping | None = None
) -> float:
    """Yoshikawa manipulability ``sqrt(det(J J^T))``: the product of the singular values.

    Exactly ``0.0`` when the task has more rows than the robot has joints, or is rank-deficient.

    Parameters
    ----------
    robot : Robot, NumericRobot or robot-like
        A ``Robot``, a ``NumericRobot`` (then no ``parameters``) or an object with ``J``, ``qs``
        and ``dof``.
    q : sequence, shape (dof,)
        Joint values (rad or m); numbers or SymPy expressions resolved by ``parameters``.
    task : str or sequence of str
        ``"twist"``, ``"linear"``, ``"angular"`` or component names (``"vx"`` ... ``"wz"``).
    parameters : mapping, optional
        Numbers for the robot's non-joint symbols, ``{symbol: value}``.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For a bad ``task`` or ``q``, unresolved symbols or a non-finite Jacobian.
    TypeError
        For arguments of the wrong kind.
    """
    J = _numeric_task_jacobian(robot, q, task, parameters)
    m, n = J.shape
    sigma = _svd(J)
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
    """``(lower, upper)`` joint rates of ``dof`` entries ``v > 0`` (``[-v, v]``) or ``(lo, hi)``."""
    if limits is None:
        return None
    if isinstance(limits, (str, bytes)) or not isinstance(limits, (Sequence, np.ndarray)):
        raise InvalidTypeError(
            "joint_velocity_limits",
            limits,
            f"None or a sequence of {dof} entries",
            f"joint_velocity_limits must be None or a sequence of {dof} entries, got "
            f"{type(limits).__name__}",
        )
    if len(limits) != dof:
        raise InvalidValueError(
            "joint_velocity_limits",
            len(limits),
            f"{dof} entries",
            f"joint_velocity_limits must have exactly {dof} entries (one per joint), "
            f"got {len(limits)}",
        )
    lower, upper = np.empty(dof), np.empty(dof)
    for k, entry in enumerate(limits):
        lower[k], upper[k] = _velocity_bounds(entry, f"joint_velocity_limits[{k}]")
    return lower, upper


def _velocity_bounds(entry, where: str) -> tuple[float, float]:
    """``(lo, hi)`` of one entry: a number ``v > 0`` or a pair ``lo < hi`` (infinities allowed)."""
    if isinstance(entry, (Sequence, np.ndarray)) and not isinstance(entry, str):
        if len(entry) != 2:
            raise InvalidValueError(
                where,
                entry,
                "a positive number v or a pair (lo, hi)",
                f"{where} must be a positive number v or a pair (lo, hi), got {entry!r}",
            )
        lo, hi = (real_number(x, where, finite=False) for x in entry)
        if not lo < hi:
            raise InvalidValueError(
                where, entry, "lo < hi", f"{where} must satisfy lo < hi, got {entry!r}"
            )
        return lo, hi
    v = real_number(entry, where, finite=False)
    if not v > 0:
        raise InvalidValueError(
            where, entry, "v > 0", f"{where} must be positive (meaning [-v, v]), got {entry!r}"
        )
    return -v, v


def _column(values: np.ndarray) -> Matrix:
    return Matrix(np.asarray(values, dtype=float).tolist())


def _method_and_damping(method, damping) -> tuple[str, float]:
    """``("pinv", 0.0)`` or ``("dls", damping)``: the method name and its damping, checked."""
    key = _option(
        method, "method", ("pinv", "dls"), f"Unknown method {method!r}: expected 'pinv' or 'dls'"
    )
    if key == "dls" and damping is None:
        raise InvalidValueError(
            "damping",
            damping,
            "a positive real number for method 'dls'",
            "damping is required for method 'dls' (a positive real number)",
        )
    if key == "pinv" and damping is not None:
        raise InvalidValueError(
            "damping",
            damping,
            "None for method 'pinv'",
            f"damping must be None for method 'pinv' (got {damping!r}); use method='dls' for "
            "damping",
        )
    return key, positive_number(damping, "damping") if key == "dls" else 0.0


def _least_squares_rates(J: np.ndarray, desired: np.ndarray, key: str, lam: float):
    """``(qd, sigma, rank)``: ``qd = V diag(gain) U^T v`` (pseudo-inverse or damped)."""
    U, sigma, Vt = _svd(J, compute_uv=True)
    if key == "pinv":
        threshold = _threshold(sigma, J.shape, None)
        gain = np.divide(1.0, sigma, out=np.zeros_like(sigma), where=sigma > threshold)
    else:
        gain = sigma / (sigma**2 + lam**2)
    return Vt.T @ (gain * (U.T @ desired)), sigma, _rank(sigma, J.shape)


def _velocity_solution(J, desired, qd, unconstrained, sigma, rank: int, key: str, tol: float):
    """The :class:`VelocityIKSolution` of the rates ``qd`` (limited) and ``unconstrained``."""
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
        condition_number=math.inf if rank < min(J.shape) else float(sigma[0] / sigma[-1]),
        method=key,
        success=success,
        limited=limited,
        message=message,
    )


def solve_velocity_ik(
    robot: Robot | RobotLike,
    q: JointValues,
    velocity: JointValues,
    *,
    task: Task = "twist",
    method: str = "pinv",
    damping: float | None = None,
    joint_velocity_limits: Sequence | np.ndarray | None = None,
    parameters: Mapping | None = None,
    tol: float = 1e-9,
) -> VelocityIKSolution:
    """Joint rates ``qd`` producing the task ``velocity`` at ``q``, from one SVD ``J = U S V^T``.

    ``qd = V diag(gain) U^T v`` with ``gain = 1/sigma`` above the default rank threshold
    (``"pinv"``) or ``sigma / (sigma^2 + damping^2)`` (``"dls"``); then clipped to
    ``joint_velocity_limits``. ``success`` iff ``||v - J qd|| <= tol``.

    Parameters
    ----------
    robot, q, task, parameters
        As in :func:`singular_values`.
    velocity : sequence, shape (m,)
        The desired task velocity (m/s, rad/s), in task order.
    method, damping : {"pinv", "dls"}, float or None
        ``damping > 0`` is required by ``"dls"`` and refused by ``"pinv"``.
    joint_velocity_limits : sequence of v or (lo, hi), optional
        Per joint, ``[-v, v]`` or ``[lo, hi]`` (rad/s or m/s).
    tol : float
        Residual norm accepted as success, ``> 0``.

    Returns
    -------
    VelocityIKSolution

    Raises
    ------
    ValueError, TypeError
        For a bad method, damping, velocity, limits, ``tol`` or ``q``.
    """
    key, lam = _method_and_damping(method, damping)
    tol = positive_number(tol, "tol")
    J = _numeric_task_jacobian(robot, q, task, parameters)
    m, n = J.shape
    desired = _joint_numbers(velocity, m, "velocity", checked_parameters(parameters), "task row")
    limits = _velocity_limits(joint_velocity_limits, n)
    unconstrained, sigma, rank = _least_squares_rates(J, desired, key, lam)
    qd = unconstrained if limits is None else np.clip(unconstrained, *limits)
    return _velocity_solution(J, desired, qd, unconstrained, sigma, rank, key, tol)
