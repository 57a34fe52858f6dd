"""The options shared by the inverse-kinematics entry points, checked once into IKSettings.

Tolerances are in m (position) and rad (orientation); weights are dimensionless factors of the
residual rows; iteration counts are ints. Every option error is a ``ValueError``
(:class:`~moro.errors.InvalidValueError`), wrong types included, as the IK contract requires.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass
from typing import Any

from moro._ik.results import (
    MSG_STAGNATED_ERROR,
    MSG_STAGNATED_POSE_ERROR,
    POSE_METHODS,
    POSITION_METHODS,
)
from moro._model import checks
from moro._model.checks import choice, integer, positive_number
from moro.errors import InvalidValueError

DEFAULT_MAX_ITER = {"newton": 100, "lm": 100, "ccd": 500}  # max_iter=None
DEFAULT_MAX_TIME = 30.0  # s, the time budget of one solve (restarts included)
AUTO_RESTARTS = 50  # restarts=None on a robot without closed form: at most this many restarts


@dataclass(frozen=True)
class IKSettings:
    """Validated options of one solve: method, iteration limit, damping, stopping rules.

    ``tolerances`` is ``(tol,)`` (m) for a position solve and ``(position_tol,
    orientation_tol)`` (m, rad) for a pose solve; ``weights`` is ``None`` or ``(position_weight,
    orientation_weight)``. ``stagnation_message`` is the message constant of a stalled error.
    ``automatic`` is True for ``restarts=None`` (pose IK: start from the closed form when the
    robot has one, else restart up to ``restarts`` = :data:`AUTO_RESTARTS` times).
    ``max_time`` is the time budget of one solve in s (``None``: no limit); ``deadline`` is the
    ``time.monotonic()`` at which the running solve stops (``None`` until a solve sets it).
    ``adaptive_lm`` (the automatic pose default): LM leaves out of a step the joints at a
    limit that the step pushes further out and caps ``lambda`` by the error (see
    :func:`~moro._ik.solvers.levenberg_marquardt`).
    """

    method: str
    max_iter: int
    damping: float
    damping_scale: float
    step_tol: float
    error_change_tol: float
    stagnation_iterations: int
    tolerances: tuple[float, ...]
    weights: tuple[float, float] | None
    stagnation_message: str
    restarts: int
    max_time: float | None = DEFAULT_MAX_TIME
    deadline: float | None = None
    automatic: bool = False
    adaptive_lm: bool = False

    def adjusted(
        self,
        *,
        damping: float | None = None,
        max_iter: int | None = None,
        deadline: float | None = None,
    ) -> IKSettings:
        """These settings with another first damping, iteration limit or deadline (restart
        attempts, probes and polishes): a copy of the fields with the given ones replaced (the
        frozen ``__init__`` costs several times as much, ``dataclasses.replace`` more)."""
        settings = object.__new__(IKSettings)
        fields = settings.__dict__
        fields.update(self.__dict__)
        if damping is not None:
            fields["damping"] = damping
        if max_iter is not None:
            fields["max_iter"] = max_iter
        if deadline is not None:
            fields["deadline"] = deadline
        return settings


def position_settings(
    method: Any, tol: Any, loop: tuple, restarts: Any, max_time: Any = DEFAULT_MAX_TIME
) -> IKSettings:
    """The options of ``solve_position_ik`` checked into settings.

    ``loop`` is ``(max_iter, damping, damping_scale, step_tol, error_change_tol,
    stagnation_iterations)``, the options of the iteration loop every solve shares;
    ``max_time`` is the time budget in s (``None``: no limit).

    Raises
    ------
    InvalidValueError
        Naming the first option that is of the wrong type or out of range.
    """
    method = _position_method(method)
    return IKSettings(
        method,
        *_loop_options(method, *loop),
        tolerances=(_positive(tol, "tol"),),
        weights=None,
        stagnation_message=MSG_STAGNATED_ERROR,
        restarts=_count(restarts, "restarts", 0),
        max_time=_time_budget(max_time),
    )


_CHECKED_POSE: dict = {}  # typed options -> their settings (frozen, so shared), a bounded cache
CACHED_SETTINGS = 256


def _typed_key(values: tuple) -> tuple | None:
    """``values`` with their types (``1`` and ``True`` differ), or None if unhashable."""
    key = (values, tuple(map(type, values)))
    try:
        hash(key)
    except TypeError:
        return None
    return key


def pose_settings(
    method: Any,
    weights: tuple,
    tolerances: tuple,
    loop: tuple,
    restarts: Any,
    max_time: Any = DEFAULT_MAX_TIME,
) -> IKSettings:
    """The options of ``solve_pose_ik`` checked into settings (options checked before are
    looked up: most calls repeat the defaults).

    ``weights`` is ``(position_weight, orientation_weight)``, ``tolerances`` is
    ``(position_tol, orientation_tol)``, ``loop`` and ``max_time`` as for
    :func:`position_settings`; ``restarts`` is an int ``>= 0`` or ``None`` (automatic).

    Raises
    ------
    InvalidValueError
        Naming the first option that is of the wrong type or out of range.
    """
    global _LAST_POSE
    values = (method, *weights, *tolerances, *loop, restarts, max_time)
    last_values, last_settings = _LAST_POSE
    if len(values) == len(last_values) and all(map(operator.is_, values, last_values)):
        return last_settings  # the very objects of the last call
    key = _typed_key(values)
    settings = None if key is None else _CHECKED_POSE.get(key)
    if settings is None:
        settings = _checked_pose_settings(method, weights, tolerances, loop, restarts, max_time)
        if key is not None and len(_CHECKED_POSE) < CACHED_SETTINGS:
            _CHECKED_POSE[key] = settings
    if all(type(value) in _IMMUTABLE for value in values):  # kept alive: ids are not reused
        _LAST_POSE = (values, settings)  # one assignment: threads read a consistent pair
    return settings


# The options of the last pose_settings call of immutable types and their settings: a call
# with the same objects (the defaults of solve_pose_ik, above all) needs no key.
_IMMUTABLE = frozenset((float, int, bool, str, type(None)))
_LAST_POSE: tuple = ((), None)


def _checked_pose_settings(method, weights, tolerances, loop, restarts, max_time) -> IKSettings:
    method = _pose_method(method)
    (position_weight, orientation_weight), (position_tol, orientation_tol) = weights, tolerances
    return IKSettings(
        method,
        *_loop_options(method, *loop),
        weights=(
            _positive(position_weight, "position_weight"),
            _positive(orientation_weight, "orientation_weight"),
        ),
        tolerances=(
            _positive(position_tol, "position_tol"),
            _positive(orientation_tol, "orientation_tol"),
        ),
        stagnation_message=MSG_STAGNATED_POSE_ERROR,
        restarts=AUTO_RESTARTS if restarts is None else _count(restarts, "restarts", 0),
        max_time=_time_budget(max_time),
        automatic=restarts is None,
        adaptive_lm=restarts is None,
    )


def _loop_options(
    method: str,
    max_iter: Any,
    damping: Any,
    damping_scale: Any,
    step_tol: Any,
    error_change_tol: Any,
    stagnation_iterations: Any,
) -> tuple[int, float, float, float, float, int]:
    """The damping and stopping options shared by position and pose solves, checked, in the
    order of the :class:`IKSettings` fields from ``max_iter`` to ``stagnation_iterations``."""
    scale = checks.fraction(damping_scale, "damping_scale")
    return (
        DEFAULT_MAX_ITER[method] if max_iter is None else _count(max_iter, "max_iter", 1),
        _positive(damping, "damping"),
        scale,
        _positive(step_tol, "step_tol", allow_zero=True),
        _positive(error_change_tol, "error_change_tol", allow_zero=True),
        _count(stagnation_iterations, "stagnation_iterations", 1),
    )


def _positive(value: Any, name: str, allow_zero: bool = False) -> float:
    return positive_number(value, name, allow_zero=allow_zero, wrong_type=InvalidValueError)


def _time_budget(value: Any) -> float | None:
    """``max_time``: ``None`` (no limit) or a finite number of seconds ``> 0``."""
    return None if value is None else _positive(value, "max_time")


def _count(value: Any, name: str, minimum: int) -> int:
    return integer(value, name, minimum=minimum, wrong_type=InvalidValueError)


def _position_method(method: Any) -> str:
    """``"newton"``, ``"lm"`` or ``"ccd"`` (any case, stripped)."""
    try:
        return choice(method, "method", POSITION_METHODS, wrong_type=InvalidValueError)
    except InvalidValueError as error:
        message = f"Unknown method {method!r}: expected 'newton', 'lm', or 'ccd'"
        raise InvalidValueError("method", method, error.expected, message) from None


def _pose_method(method: Any) -> str:
    """``"newton"`` or ``"lm"``; ``"ccd"`` is refused as position-only."""
    try:
        key = choice(method, "method", POSITION_METHODS, wrong_type=InvalidValueError)
    except InvalidValueError:
        key = None
    if key == "ccd":
        message = "CCD is position-only: solve_pose_ik takes method 'lm' or 'newton'"
        raise InvalidValueError("method", method, "'lm' or 'newton'", message)
    if key not in POSE_METHODS:
        message = f"Unknown method {method!r}: solve_pose_ik takes 'lm' or 'newton'"
        raise InvalidValueError("method", method, "'lm' or 'newton'", message)
    return key
