"""Results of the inverse-kinematics solvers: message constants and validated dataclasses.

Joint values are lists of floats (rad for revolute joints, m for prismatic ones); residuals are
lists of three floats in the world frame (m for positions, a rotation vector in rad for
orientations); poses are 4x4 homogeneous transforms of the tool in the world frame, shown as
SymPy matrices. Every class validates its fields when built and raises
:class:`~moro.errors.InvalidValueError` (a ``ValueError``), or
:class:`~moro.errors.InvalidTypeError` (a ``TypeError``) for a trajectory given something else
than solutions.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from moro._model import checks
from moro._model.checks import flag, integer, is_finite, real_number
from moro.errors import InvalidValueError

MSG_CONVERGED = "Converged: the residual is within tolerance."
MSG_MAX_ITER = "Maximum number of iterations reached without convergence."
MSG_STAGNATED_STEP = "Solver stagnated: the joint update stayed below step_tol."
MSG_STAGNATED_ERROR = (
    "Solver stagnated: the position error stopped decreasing (change below error_change_tol)."
)
MSG_STAGNATED_POSE_ERROR = (
    "Solver stagnated: the pose error stopped decreasing (change below error_change_tol)."
)
MSG_NUMERICAL_FK = "Numerical failure: forward kinematics returned non-finite values."
MSG_NUMERICAL_JACOBIAN = "Numerical failure: the Jacobian has non-finite entries."
MSG_NUMERICAL_UPDATE = "Numerical failure: the joint update (step or damping) is not finite."
MSG_NUMERICAL_CCD = "Numerical failure: a CCD joint update is not finite."
MSG_TIME_BUDGET = "Time budget ran out (max_time) before convergence: the best attempt is returned."
MSG_UNREACHABLE = (
    "Target appears unreachable: restarts stopped lowering the error (it stalls at the "
    "distance to the workspace boundary), so restarting stopped early."
)
MSG_TRAJECTORY_CONVERGED = "Trajectory solved: every target converged."
MSG_TRAJECTORY_FAILED = "Trajectory failed at target index {index}: {reason}"

POSITION_METHODS = ("newton", "lm", "ccd")
POSE_METHODS = ("newton", "lm")


def _residual(value: Any, name: str) -> list[float] | None:
    if value is None:
        return None
    values = (
        value
        if type(value) is list and all(type(x) is float for x in value)
        else checks.float_list(value, name)
    )
    if len(values) != 3 or not is_finite(np.array(values)):
        raise InvalidValueError(name, value, "None or a list of 3 finite floats")
    return values


def _flag(value: Any, name: str) -> bool:
    return flag(value, name, wrong_type=InvalidValueError)


def _count(value: Any, name: str) -> int:
    return integer(value, name, minimum=0, wrong_type=InvalidValueError)


def _error_value(value: Any, name: str) -> float:
    """A norm: a real number ``>= 0``, inf allowed (no residual), NaN refused."""
    number = real_number(value, name, finite=False, wrong_type=InvalidValueError)
    if not number >= 0:
        raise InvalidValueError(name, value, "a real number >= 0 (inf allowed)")
    return number


def _status(converged: bool) -> str:
    return "Converged" if converged else "Did not converge"


def format_numbers(values: Iterable[float] | None) -> str:
    """``[v1, v2, ...]`` with 6 significant digits (``-`` for ``None``): for notebook tables."""
    if values is None:
        return "-"
    return "[" + ", ".join(f"{float(v):.6g}" for v in values) + "]"


def _table(title: str, rows: list[tuple]) -> str:
    from moro._display.html import html_table

    return html_table(title, rows, header=("field", "value"))


_TRAJECTORY_ROWS_SHOWN = 20  # longer trajectories show their first points and a count


class _SolverResult:
    """``from_solver``: build a result from values a solver computed, without re-validating.

    The solvers produce valid fields by construction (``q`` a list of finite floats, errors the
    norms of finite residuals, poses in SE(3)), and checking them again cost more than a short
    solve; results built by users go through the dataclass ``__init__`` and its checks.
    """

    __slots__ = ()

    @classmethod
    def from_solver(cls, **fields: Any) -> Any:
        result = object.__new__(cls)
        result.__dict__.update(fields)
        return result


@dataclass
class IKSolution(_SolverResult):
    """Result of :func:`~moro.inverse_kinematics.solve_position_ik`: joint values (rad or m) and
    the world-frame position residual (m).

    Parameters
    ----------
    q : array_like, shape (dof,)
        Joint values, kept as a list of floats (a scalar becomes ``[x]``).
    converged : bool
        Whether the tolerance was met; then ``q`` and ``error`` are finite.
    iterations : int
        Iterations spent, ``>= 0``.
    error : float
        ``||residual||`` in m, ``inf`` without a residual.
    method : {"lm", "newton", "ccd"}
        The algorithm.
    residual : array_like, shape (3,), optional
        ``target - p(q)`` in the world frame, m, finite.
    message : str
        Why the solver stopped (one of the message constants for a solver's result).

    Raises
    ------
    InvalidValueError
        For a field of the wrong type or out of range, or fields that contradict each other.
    """

    q: list
    converged: bool
    iterations: int
    error: float
    method: str = "lm"
    residual: list | None = None
    message: str = ""

    def __post_init__(self) -> None:
        self.q = checks.float_list(self.q, "q")
        self.converged = _flag(self.converged, "converged")
        self.iterations = _count(self.iterations, "iterations")
        self.error = _error_value(self.error, "error")
        self.method = checks.exact_choice(self.method, "method", POSITION_METHODS)
        self.residual = _residual(self.residual, "residual")
        self.message = checks.string(self.message, "message")
        if self.converged and not (is_finite(np.array(self.q)) and self.error < math.inf):
            message = (
                f"a converged IKSolution needs finite q and error, got q={self.q}, "
                f"error={self.error}"
            )
            raise InvalidValueError("converged", True, "finite q and error", message)

    def __repr__(self) -> str:
        return (
            f"IKSolution(q={self.q}, {_status(self.converged)}, method={self.method}, "
            f"iters={self.iterations}, error={self.error:.2e})"
        )

    def _repr_html_(self) -> str:
        return _table(
            f"IKSolution: {_status(self.converged)}",
            [
                ("q", format_numbers(self.q)),
                ("method", self.method),
                ("iterations", self.iterations),
                ("error (m)", f"{self.error:.2e}"),
                ("residual (m)", format_numbers(self.residual)),
                ("message", self.message),
            ],
        )


class _PoseField:
    """A dataclass field holding a numeric SE(3) pose (or ``None``).

    Validated when assigned; kept as a NumPy array and turned into a SymPy ``Matrix`` of floats
    on first read, because building SymPy floats costs more than a whole IK solve.
    """

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name
        self.slot = "_" + name

    def __get__(self, instance: Any, owner: type | None = None) -> Any:
        if instance is None:
            return None  # the dataclass default
        value = instance.__dict__[self.slot]
        if isinstance(value, np.ndarray):
            from sympy import Matrix

            value = instance.__dict__[self.slot] = Matrix(value.tolist())
        return value

    def __set__(self, instance: Any, value: Any) -> None:
        instance.__dict__[self.slot] = None if value is None else checks.se3_array(value, self.name)


@dataclass
class PoseIKSolution(_SolverResult):
    """Result of :func:`~moro.inverse_kinematics.solve_pose_ik`: joint values (rad or m), the
    world-frame residuals (m, rad) and the tool poses (SymPy 4x4 matrices, world frame).

    Parameters
    ----------
    q : array_like, shape (dof,)
        Joint values, kept as a list of floats.
    converged : bool
        Whether both tolerances were met; then ``q`` is finite and every optional field is set.
    iterations : int
        Iterations spent, ``>= 0``.
    position_error, orientation_error : float
        Norms of the residuals (m, rad), ``>= 0``; equal to them when they are given.
    method : {"lm", "newton"}
        The algorithm.
    position_residual : array_like, shape (3,), optional
        ``p_target - p`` in the world frame, m.
    orientation_residual : array_like, shape (3,), optional
        The rotation vector of ``R_target R^T`` in world axes, rad.
    target_pose, achieved_pose : array_like, shape (4, 4), optional
        Numeric transforms in SE(3), read back as SymPy matrices.
    message : str
        Why the solver stopped (one of the message constants for a solver's result).

    Raises
    ------
    InvalidValueError
        For a field of the wrong type or out of range, or fields that contradict each other.
    """

    q: list
    converged: bool
    iterations: int
    position_error: float
    orientation_error: float
    method: str = "lm"
    position_residual: list | None = None
    orientation_residual: list | None = None
    target_pose: object = _PoseField()
    achieved_pose: object = _PoseField()
    message: str = ""

    def __post_init__(self) -> None:
        self.q = checks.float_list(self.q, "q")
        self.converged = _flag(self.converged, "converged")
        self.iterations = _count(self.iterations, "iterations")
        self.position_error = _error_value(self.position_error, "position_error")
        self.orientation_error = _error_value(self.orientation_error, "orientation_error")
        self.method = checks.exact_choice(self.method, "method", POSE_METHODS)
        self.position_residual = _residual(self.position_residual, "position_residual")
        self.orientation_residual = _residual(self.orientation_residual, "orientation_residual")
        self.message = checks.string(self.message, "message")
        for residual, error, name in (
            (self.position_residual, self.position_error, "position"),
            (self.orientation_residual, self.orientation_error, "orientation"),
        ):
            if residual is not None and not math.isclose(
                error, math.hypot(*residual), rel_tol=1e-10, abs_tol=1e-300
            ):
                message = f"{name}_error {error!r} is not the norm of {name}_residual {residual}"
                raise InvalidValueError(f"{name}_error", error, "the residual's norm", message)
        if self.converged:
            missing = [
                name
                for name, value in (
                    ("position_residual", self.position_residual),
                    ("orientation_residual", self.orientation_residual),
                    ("target_pose", self.__dict__["_target_pose"]),
                    ("achieved_pose", self.__dict__["_achieved_pose"]),
                )
                if value is None
            ]
            if missing or not is_finite(np.array(self.q)):
                needs = ", ".join(missing) or "values"
                message = f"a converged PoseIKSolution needs finite q and {needs}"
                raise InvalidValueError("converged", True, f"finite q and {needs}", message)

    def __repr__(self) -> str:
        return (
            f"PoseIKSolution(q={self.q}, {_status(self.converged)}, method={self.method}, "
            f"iters={self.iterations}, position_error={self.position_error:.2e}, "
            f"orientation_error={self.orientation_error:.2e})"
        )

    def _repr_html_(self) -> str:
        achieved = self.__dict__["_achieved_pose"]  # the array, or the Matrix once read
        return _table(
            f"PoseIKSolution: {_status(self.converged)}",
            [
                ("q", format_numbers(self.q)),
                ("method", self.method),
                ("iterations", self.iterations),
                ("position error (m)", f"{self.position_error:.2e}"),
                ("orientation error (rad)", f"{self.orientation_error:.2e}"),
                ("position residual (m)", format_numbers(self.position_residual)),
                ("orientation residual (rad)", format_numbers(self.orientation_residual)),
                (
                    "achieved position (m)",
                    "-" if achieved is None else format_numbers(np.array(achieved)[:3, 3]),
                ),
                ("message", self.message),
            ],
        )


def _check_trajectory(result: Any, kind: type) -> None:
    result.solutions = checks.solution_list(result.solutions, kind)
    result.converged = _flag(result.converged, "converged")
    if result.failed_index is not None:
        result.failed_index = _count(result.failed_index, "failed_index")
    result.message = checks.string(result.message, "message")
    flags = [s.converged for s in result.solutions]
    if result.converged:
        if result.failed_index is not None or not all(flags):
            expected = "failed_index None and every solution converged"
            message = f"a converged trajectory needs {expected}"
            raise InvalidValueError("converged", True, expected, message)
    elif result.failed_index != len(flags) - 1 or flags[-1] or not all(flags[:-1]):
        message = (
            "a failed trajectory ends at its failed point: failed_index must be the last index "
            f"({len(flags) - 1}), that solution must not have converged and all earlier ones "
            f"must have, got failed_index={result.failed_index}, converged flags {flags}"
        )
        expected = f"the last index ({len(flags) - 1}), the one failed point"
        raise InvalidValueError("failed_index", result.failed_index, expected, message)


class _TrajectoryResult:
    """Shared views of the trajectory results (the subclasses are the dataclasses)."""

    solutions: list
    converged: bool
    failed_index: int | None

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(points={len(self.solutions)}, "
            f"status={_status(self.converged)}, failed_index={self.failed_index})"
        )

    def _repr_html_(self) -> str:
        from moro._display.html import html_table

        header = ("point", "status", "iterations", *self._error_header, "q")
        shown = self.solutions[:_TRAJECTORY_ROWS_SHOWN]
        rows = [
            (k, _status(s.converged), s.iterations, *self._error_cells(s), format_numbers(s.q))
            for k, s in enumerate(shown)
        ]
        hidden = len(self.solutions) - len(shown)
        if hidden:
            rows.append(("...", f"{hidden} more points", *[""] * (len(header) - 2)))
        title = (
            f"{type(self).__name__}: {len(self.solutions)} points, {_status(self.converged)}"
            f" (failed_index={self.failed_index}). {self.message}"
        )
        return html_table(title, rows, header=header)

    @property
    def qs(self) -> list[list[float]]:
        """Joint values of every point (copies)."""
        return [list(s.q) for s in self.solutions]

    @property
    def iterations(self) -> list[int]:
        """Iterations spent on every point."""
        return [s.iterations for s in self.solutions]


@dataclass(repr=False)
class IKTrajectorySolution(_TrajectoryResult):
    """Result of :func:`~moro.inverse_kinematics.solve_position_trajectory`, one entry per point.

    Solving stops at the first point that fails; it is the last entry and ``failed_index``.

    Parameters
    ----------
    solutions : list of IKSolution
        One per solved point, non-empty.
    converged : bool
        Whether every point converged (then ``failed_index`` is ``None``).
    failed_index : int, optional
        Index of the failed point, the last one; all earlier ones converged.
    message : str
        ``MSG_TRAJECTORY_CONVERGED`` or the formatted ``MSG_TRAJECTORY_FAILED``.

    Raises
    ------
    InvalidTypeError
        When ``solutions`` is not a non-empty list of :class:`IKSolution`.
    InvalidValueError
        For a field out of range or fields that contradict each other.
    """

    solutions: list
    converged: bool
    failed_index: int | None = None
    message: str = ""

    _error_header = ("error (m)",)

    def __post_init__(self) -> None:
        _check_trajectory(self, IKSolution)

    @staticmethod
    def _error_cells(solution) -> tuple:
        return (f"{solution.error:.2e}",)

    @property
    def errors(self) -> list[float]:
        """Position error of every point (m)."""
        return [s.error for s in self.solutions]


@dataclass(repr=False)
class PoseIKTrajectorySolution(_TrajectoryResult):
    """Result of :func:`~moro.inverse_kinematics.solve_pose_trajectory`, one entry per pose.

    Same rules as :class:`IKTrajectorySolution`, with :class:`PoseIKSolution` entries.

    Parameters
    ----------
    solutions : list of PoseIKSolution
        One per solved pose, non-empty.
    converged : bool
        Whether every pose converged (then ``failed_index`` is ``None``).
    failed_index : int, optional
        Index of the failed pose, the last one; all earlier ones converged.
    message : str
        ``MSG_TRAJECTORY_CONVERGED`` or the formatted ``MSG_TRAJECTORY_FAILED``.

    Raises
    ------
    InvalidTypeError
        When ``solutions`` is not a non-empty list of :class:`PoseIKSolution`.
    InvalidValueError
        For a field out of range or fields that contradict each other.
    """

    solutions: list
    converged: bool
    failed_index: int | None = None
    message: str = ""

    _error_header = ("position error (m)", "orientation error (rad)")

    def __post_init__(self) -> None:
        _check_trajectory(self, PoseIKSolution)

    @staticmethod
    def _error_cells(solution) -> tuple:
        return (f"{solution.position_error:.2e}", f"{solution.orientation_error:.2e}")

    @property
    def position_errors(self) -> list[float]:
        """Position error of every point (m)."""
        return [s.position_error for s in self.solutions]

    @property
    def orientation_errors(self) -> list[float]:
        """Orientation error of every point (rad)."""
        return [s.orientation_error for s in self.solutions]
