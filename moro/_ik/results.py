"""Results of the inverse-kinematics solvers: message constants and validated dataclasses.

Joint values are lists of floats (rad for revolute joints, m for prismatic ones); residuals are
lists of three floats in the world frame (m for positions, a rotation vector in rad for
orientations); poses are 4x4 homogeneous transforms of the tool in the world frame, shown as
SymPy matrices. Every class validates its fields when built and raises ``ValueError`` (or
``TypeError`` for a trajectory given something else than solutions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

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
MSG_TRAJECTORY_CONVERGED = "Trajectory solved: every target converged."
MSG_TRAJECTORY_FAILED = "Trajectory failed at target index {index}: {reason}"

POSITION_METHODS = ("newton", "lm", "ccd")
POSE_METHODS = ("newton", "lm")
SE3_TOLERANCE = 1e-9  # orthonormality and last-row tolerance of a numeric pose


def se3_array(value, name: str) -> np.ndarray:
    """``value`` as a new float ``(4, 4)`` rigid transform (``ValueError`` with "shape",
    "numerical", "finite" or "homogeneous")."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        array = value.copy()
    else:
        free_symbols = getattr(value, "free_symbols", None)
        if free_symbols:
            names = ", ".join(sorted(map(str, free_symbols)))
            raise ValueError(f"{name} must be numerical, got free symbols {names}")
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError) as error:
            message = f"{name} must be a numerical 4x4 homogeneous transform, got {value!r}"
            raise ValueError(message) from error
    if array.shape != (4, 4):
        raise ValueError(f"{name} must have shape (4, 4), got shape {array.shape}")
    if not math.isfinite(array.sum()) and not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got {array.tolist()}")
    (a, b, c, _), (d, e, f, _), (g, h, i, _), last = array.tolist()
    determinant = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    deviation = max(
        abs(a * a + d * d + g * g - 1.0),  # columns of R: unit length ...
        abs(b * b + e * e + h * h - 1.0),
        abs(c * c + f * f + i * i - 1.0),
        abs(a * b + d * e + g * h),  # ... and orthogonal
        abs(a * c + d * f + g * i),
        abs(b * c + e * f + h * i),
        abs(determinant - 1.0),
        abs(last[0]),
        abs(last[1]),
        abs(last[2]),
        abs(last[3] - 1.0),
    )
    if not deviation <= SE3_TOLERANCE:
        raise ValueError(
            f"{name} must be a homogeneous transform in SE(3) (orthonormal rotation with det +1, "
            f"last row [0, 0, 0, 1], to {SE3_TOLERANCE:g}), got {array.tolist()}"
        )
    return array


def _float_list(value, name: str) -> list[float]:
    if type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == 1:
        return value.tolist()
    try:
        values = np.atleast_1d(np.array(value, dtype=float))
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a sequence of real numbers, got {value!r}") from error
    if values.ndim != 1:
        raise ValueError(f"{name} must be one-dimensional, got shape {values.shape}")
    return values.tolist()


def _residual(value, name: str) -> list[float] | None:
    if value is None:
        return None
    values = (
        value
        if type(value) is list and all(type(x) is float for x in value)
        else _float_list(value, name)
    )
    if len(values) != 3 or not all(math.isfinite(x) for x in values):
        raise ValueError(f"{name} must be None or a list of 3 finite floats, got {value!r}")
    return values


def _flag(value, name: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a bool, got {value!r}")
    return bool(value)


def _count(value, name: str) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 0:
        raise ValueError(f"{name} must be an integer >= 0, got {value!r}")
    return int(value)


def _error_value(value, name: str) -> float:
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a real number >= 0, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be a real number >= 0, got {value!r}") from error
    if math.isnan(number) or number < 0:
        raise ValueError(f"{name} must be a real number >= 0 (inf allowed), got {value!r}")
    return number


def _choice(value, name: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}, got {value!r}")
    return value


def _text(value, name: str) -> str:
    if not isinstance(value, str):
        raise ValueError(f"{name} must be a str, got {type(value).__name__}")
    return value


def _status(converged: bool) -> str:
    return "Converged" if converged else "Did not converge"


def format_numbers(values) -> str:
    """``[v1, v2, ...]`` with 6 significant digits (``-`` for ``None``): for notebook tables."""
    if values is None:
        return "-"
    return "[" + ", ".join(f"{float(v):.6g}" for v in values) + "]"


def _table(title: str, rows) -> str:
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
    def from_solver(cls, **fields):
        result = object.__new__(cls)
        result.__dict__.update(fields)
        return result


@dataclass
class IKSolution(_SolverResult):
    """Result of :func:`~moro.inverse_kinematics.solve_position_ik`.

    ``q`` (list of floats), ``error = ||residual||`` (m, ``inf`` without a residual), ``residual``
    the world-frame position error ``target - p(q)``.
    """

    q: list
    converged: bool
    iterations: int
    error: float
    method: str = "lm"
    residual: list | None = None
    message: str = ""

    def __post_init__(self):
        self.q = _float_list(self.q, "q")
        self.converged = _flag(self.converged, "converged")
        self.iterations = _count(self.iterations, "iterations")
        self.error = _error_value(self.error, "error")
        self.method = _choice(self.method, "method", POSITION_METHODS)
        self.residual = _residual(self.residual, "residual")
        self.message = _text(self.message, "message")
        if self.converged and not (
            all(math.isfinite(x) for x in self.q) and math.isfinite(self.error)
        ):
            raise ValueError(
                f"a converged IKSolution needs finite q and error, got q={self.q}, error={self.error}"
            )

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

    def __set_name__(self, owner, name: str):
        self.name = name
        self.slot = "_" + name

    def __get__(self, instance, owner=None):
        if instance is None:
            return None  # the dataclass default
        value = instance.__dict__[self.slot]
        if isinstance(value, np.ndarray):
            from sympy import Matrix

            value = instance.__dict__[self.slot] = Matrix(value.tolist())
        return value

    def __set__(self, instance, value):
        instance.__dict__[self.slot] = None if value is None else se3_array(value, self.name)


@dataclass
class PoseIKSolution(_SolverResult):
    """Result of :func:`~moro.inverse_kinematics.solve_pose_ik`.

    Residuals are world-frame lists of 3 floats: ``p_target - p`` (m) and the rotation vector of
    ``R_target R^T`` (rad); the errors are their norms. Poses are SymPy 4x4 matrices of the tool.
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

    def __post_init__(self):
        self.q = _float_list(self.q, "q")
        self.converged = _flag(self.converged, "converged")
        self.iterations = _count(self.iterations, "iterations")
        self.position_error = _error_value(self.position_error, "position_error")
        self.orientation_error = _error_value(self.orientation_error, "orientation_error")
        self.method = _choice(self.method, "method", POSE_METHODS)
        self.position_residual = _residual(self.position_residual, "position_residual")
        self.orientation_residual = _residual(self.orientation_residual, "orientation_residual")
        self.message = _text(self.message, "message")
        for residual, error, name in (
            (self.position_residual, self.position_error, "position"),
            (self.orientation_residual, self.orientation_error, "orientation"),
        ):
            if residual is not None and not math.isclose(
                error, math.hypot(*residual), rel_tol=1e-10, abs_tol=1e-300
            ):
                raise ValueError(
                    f"{name}_error {error!r} is not the norm of {name}_residual {residual}"
                )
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
            if missing or not all(math.isfinite(x) for x in self.q):
                raise ValueError(
                    f"a converged PoseIKSolution needs finite q and {', '.join(missing) or 'values'}"
                )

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


def _check_trajectory(result, kind: type) -> None:
    solutions = result.solutions
    if (
        not isinstance(solutions, (list, tuple))
        or not solutions
        or not all(isinstance(s, kind) for s in solutions)
    ):
        raise TypeError(f"solutions must be a non-empty list of {kind.__name__}, got {solutions!r}")
    result.solutions = list(solutions)
    result.converged = _flag(result.converged, "converged")
    if result.failed_index is not None:
        result.failed_index = _count(result.failed_index, "failed_index")
    result.message = _text(result.message, "message")
    flags = [s.converged for s in result.solutions]
    if result.converged:
        if result.failed_index is not None or not all(flags):
            raise ValueError(
                "a converged trajectory needs failed_index None and every solution converged"
            )
    elif result.failed_index != len(flags) - 1 or flags[-1] or not all(flags[:-1]):
        raise ValueError(
            "a failed trajectory ends at its failed point: failed_index must be the last index "
            f"({len(flags) - 1}), that solution must not have converged and all earlier ones must have, "
            f"got failed_index={result.failed_index}, converged flags {flags}"
        )


class _TrajectoryResult:
    """Shared views of the trajectory results (the subclasses are the dataclasses)."""

    solutions: list
    converged: bool
    failed_index: int | None

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(points={len(self.solutions)}, status={_status(self.converged)}, "
            f"failed_index={self.failed_index})"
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
    """

    solutions: list
    converged: bool
    failed_index: int | None = None
    message: str = ""

    _error_header = ("error (m)",)

    def __post_init__(self):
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
    """

    solutions: list
    converged: bool
    failed_index: int | None = None
    message: str = ""

    _error_header = ("position error (m)", "orientation error (rad)")

    def __post_init__(self):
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
