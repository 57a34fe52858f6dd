"""Numerical inverse kinematics of serial robots: position, pose and trajectories.

Targets are in the world frame (frame {0} unless the robot has a base transform) and refer to
the tool (``robot.T``); joint values are in rad (revolute) or m (prismatic). Forward kinematics
and Jacobians come from the numeric robot ``robot.numeric(parameters)``; other robot-like
objects are evaluated from their symbolic ``T``, ``J``, ``z(i)``, ``r_o(i)`` (lambdified once).

Joint limits are ``joint_limits`` or ``robot.joint_limits``: one ``(lower, upper)`` pair per
joint, infinite bounds allowed. A revolute value outside them is wrapped by a multiple of 2 pi
when that lands inside, and clipped otherwise; this applies to ``q0`` and to every trial point.

Restarts (an extension of the contract): one *attempt* is one solve by the contract's rules
(Newton, LM or CCD) from one initial guess. With ``restarts=0`` (the default of position IK)
only the first attempt runs, from ``q0``. With ``restarts=k`` up to ``k`` more follow while none
converged:

- every attempt but the last gives up early, as stagnated, when its best error has not dropped
  by a factor 1.5 within 4 iterations, or after 40 iterations;
- a *polish* restart (LM and Newton): when an attempt ended with an error below 1e-2 (the norm
  of the weighted residual, m and rad) without converging (slow convergence near a singular
  solution or along a joint limit), the next restart runs at most 10 Newton iterations from
  where it ended (at most twice per solve; a polish never follows a polish nor gives up early);
- restart 1 otherwise starts from the best of 5 random guesses (least tool-position error);
- later restarts take the 3 best of 20 random guesses by tool-position error, run 5 iterations
  (*probes*) from each and continue from the probe with the lowest error;
- restart attempts and probes of LM start at ``damping / 10``.

``iterations`` counts the iterations of every attempt, probe and polish; the result is the
converged attempt, else the one with the lowest error, with its message. Random guesses are
uniform within the limits, drawn from ``numpy.random.default_rng(random_state)`` (a passed
``Generator`` is used directly); an unbounded revolute joint is drawn in [-pi, pi].

The default of pose IK, ``restarts=None``, is automatic: on a robot with a closed form
(:func:`ik_family`) the first attempt starts from the solution of :func:`analytic_pose_ik`
within the limits nearest to ``q0`` (the first in branch order when ``q0`` is None) and only
polishes it (it usually converges with 0 iterations); on another robot, or when the closed form
has no solution within the limits, it starts from ``q0`` and up to 50 restarts follow
(``restarts=50``), within ``max_time``. With the robot's own limits (``joint_limits=None``) on a
``moro.Robot``, the first of these restarts start from a *codebook* (:mod:`moro._ik.codebook`:
4096 configurations drawn once per numeric robot from a fixed seed, with their tool poses),
nearest pose to the target first, 8 codebook starts in all; with ``q0=None`` the first attempt
is the first of them instead of a random guess (so a solve that converges within them does not
depend on ``random_state``); codebook attempts start at ``damping / 10``; later restarts follow
the random policy above. LM in this mode leaves the joints at a limit that a step
pushes further out of that step and brings ``lambda`` down to ``0.1 e`` (``e`` the error) at
the start and after each accepted step.

Budgets (an extension of the contract): a solve stops, not converged, with the best attempt so
far and the message ``MSG_TIME_BUDGET`` once ``max_time`` seconds (default 30 s, ``None`` for no
limit; per point for the trajectory solvers) have passed, checked after every iteration and
before every restart. Restarting also stops early on a target that looks out of reach (the
error stalls at the distance to the workspace boundary): when over the last 16 restarts the
lowest error dropped by less than 0.1 % while at least 4 of them ended within 1 % of it, or
when it dropped by less than 0.1 % over the last 64 restarts. One last attempt then runs from
the best ``q`` without giving up, and unless it converges the result has the message
``MSG_UNREACHABLE``. Up to 16 restarts are therefore never cut short by this rule.

Options shared by the solvers (an invalid one raises ``ValueError``, a wrong type included):

- ``method``: ``"lm"`` (Levenberg-Marquardt, the default), ``"newton"`` or ``"ccd"`` (cyclic
  coordinate descent, position only);
- ``max_iter``: iterations per attempt, ``None`` for 100 (500 for CCD);
- ``damping``, ``damping_scale``: the LM damping ``lambda`` of the first step, multiplied by
  ``damping_scale`` (``0 < damping_scale < 1``) after an accepted step, divided after a
  rejected one;
- ``step_tol``, ``error_change_tol``, ``stagnation_iterations``: stop as stagnated when for that
  many iterations in a row the joint update stays ``<= step_tol`` (when ``step_tol > 0``) or the
  error drops by ``<= error_change_tol``;
- ``joint_limits``: see above; ``parameters``: ``{symbol: value}`` for the robot's symbols other
  than the joint variables; ``random_state`` and ``restarts``: see above.
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from moro._ik import solvers
from moro._ik.analytic import closed_form
from moro._ik.batch import PoseIKBatchSolution, solve_pose_ik_batch
from moro._ik.compiled_lm import CompiledPoseLM, compiled_pose_lm
from moro._ik.restarts import Guesses, solve_with_restarts
from moro._ik.results import (  # noqa: F401  (the message constants are public attributes)
    MSG_CONVERGED,
    MSG_MAX_ITER,
    MSG_NUMERICAL_CCD,
    MSG_NUMERICAL_FK,
    MSG_NUMERICAL_JACOBIAN,
    MSG_NUMERICAL_UPDATE,
    MSG_STAGNATED_ERROR,
    MSG_STAGNATED_POSE_ERROR,
    MSG_STAGNATED_STEP,
    MSG_TIME_BUDGET,
    MSG_TRAJECTORY_CONVERGED,
    MSG_TRAJECTORY_FAILED,
    MSG_UNREACHABLE,
    IKSolution,
    IKTrajectorySolution,
    PoseIKSolution,
    PoseIKTrajectorySolution,
)
from moro._ik.settings import DEFAULT_MAX_TIME, IKSettings, pose_settings, position_settings
from moro._ik.solvers import (
    Attempt,
    JointBox,
    Kernel,
    cyclic_coordinate_descent,
    levenberg_marquardt,
    newton,
)
from moro._model import checks
from moro._model.checks import joint_limit_pairs, se3_array, vector
from moro._numeric.resolver import numeric_model, numeric_robot
from moro.errors import InvalidValueError, UnsupportedRobotError

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from numpy.typing import ArrayLike

    from moro.core import Robot

__all__ = [
    "IKSolution",
    "IKTrajectorySolution",
    "PoseIKBatchSolution",
    "PoseIKSolution",
    "PoseIKTrajectorySolution",
    "analytic_pose_ik",
    "ik_family",
    "solve_pose_ik",
    "solve_pose_ik_batch",
    "solve_pose_trajectory",
    "solve_position_ik",
    "solve_position_trajectory",
]


# ---------------------------------------------------------------------- inputs
def _vector(value: Any, name: str, size: int, what: str) -> np.ndarray:
    """``value`` as a float ``(size,)`` array; the message also says ``what`` is expected."""
    try:
        return vector(value, name, size, wrong_type=InvalidValueError)
    except InvalidValueError as error:
        raise InvalidValueError(name, value, what, f"{error}; expected {what}") from None


def _target_position(value: Any, name: str = "target_position") -> np.ndarray:
    return _vector(value, name, 3, "a 3-element vector (x, y, z) in metres")


def _initial_guess(q0: Any, dof: int) -> np.ndarray:
    return _vector(
        q0, "q0", dof, f"{dof} finite joint values, one per joint of this {dof}-joint robot"
    )


def _limit_pair(pair: Any, entry: str) -> tuple[float, float]:
    """One ``(lower, upper)`` pair, ``lower <= upper``; infinite bounds allowed on their side."""
    try:
        ((lower, upper),) = joint_limit_pairs([pair], 1, entry, allow_infinite=True)
    except InvalidValueError as error:  # named "joint 1: ..." by the check: name the entry
        message = f"{entry}: {str(error).partition(': ')[2]}"
        raise InvalidValueError(entry, pair, error.expected, message) from None
    lower, upper = float(lower), float(upper)
    if lower == math.inf or upper == -math.inf:
        expected = "numbers with lower < inf and upper > -inf"
        raise InvalidValueError(entry, pair, expected, f"{entry} must be {expected}, got {pair!r}")
    return lower, upper


def _joint_box(joint_limits: Any, model) -> JointBox:
    """The limits as a :class:`JointBox`; the robot's own limits are checked once per model."""
    if joint_limits is None and model.default_box is not None:
        return model.default_box
    name = "robot.joint_limits" if joint_limits is None else "joint_limits"
    pairs = model.joint_limits if joint_limits is None else joint_limits
    expected = f"one (lower, upper) pair per joint ({model.dof})"
    try:
        pairs = list(pairs)
    except TypeError:
        message = f"{name} must be a sequence of (lower, upper) pairs, got {pairs!r}"
        raise InvalidValueError(name, pairs, expected, message) from None
    if len(pairs) != model.dof:
        message = f"{name} must have {expected}, got {len(pairs)}"
        raise InvalidValueError(name, pairs, expected, message)
    bounds = np.array([_limit_pair(pair, f"{name}[{k}]") for k, pair in enumerate(pairs)])
    box = JointBox(bounds[:, 0].copy(), bounds[:, 1].copy(), model.joint_types)
    if joint_limits is None:
        model.default_box = box
    return box


def _model(robot, parameters: Any, ccd: bool = False):
    model = numeric_model(robot, parameters)
    names = ("T", "J", "frames") if ccd else ("T", "J")
    if hasattr(model, "resolve"):
        model.resolve(names)
    if ccd:
        for i, kind in enumerate(model.joint_types, start=1):
            if kind not in ("r", "p"):
                message = (
                    f"Unsupported joint type {kind!r} of joint {i}: CCD handles 'r' and 'p' joints"
                )
                raise UnsupportedRobotError(f"joint {i}", kind, "an 'r' or 'p' joint", message)
    return model


def _start(q0: Any, box: JointBox, guesses: Guesses, dof: int) -> np.ndarray:
    return guesses.draw(box) if q0 is None else box.project(_initial_guess(q0, dof))


# ---------------------------------------------------------------------- solvers
def solve_position_ik(
    robot: Robot,
    target_position: ArrayLike,
    q0: ArrayLike | None = None,
    joint_limits: Sequence[tuple[float, float]] | None = None,
    tol: float = 1e-6,
    max_iter: int | None = None,
    method: str = "lm",
    damping: float = 1.0,
    damping_scale: float = 0.5,
    *,
    parameters: Mapping | None = None,
    random_state: int | np.random.Generator | None = None,
    step_tol: float = 1e-12,
    error_change_tol: float = 1e-12,
    stagnation_iterations: int = 5,
    restarts: int = 0,
    max_time: float | None = DEFAULT_MAX_TIME,
) -> IKSolution:
    """Joint values placing the tool origin at ``target_position`` (world frame, m).

    Converged when ``||target - p(q)|| < tol``; never raises for non-convergence.

    Parameters
    ----------
    robot : Robot
        The robot, or a robot-like object with ``T``, ``J``, ``z(i)``, ``r_o(i)``.
    target_position : array_like, shape (3,)
        Target of the tool origin in the world frame, m.
    q0 : array_like, shape (dof,), optional
        Initial guess (rad or m), brought into the limits; ``None`` draws one at random.
    tol : float
        Position tolerance, m.
    method, max_iter, damping, damping_scale, step_tol, error_change_tol, stagnation_iterations
        Algorithm, iteration limit, LM damping and stagnation rules (see the module docstring).
    joint_limits, parameters, random_state, restarts, max_time
        Limits, symbol values, seed of the random guesses, retries and time budget in s
        (module docstring).

    Returns
    -------
    IKSolution

    Raises
    ------
    ValueError
        For an invalid target, guess, limit or option; ``TypeError`` for a wrong ``random_state``.
    """
    loop = (max_iter, damping, damping_scale, step_tol, error_change_tol, stagnation_iterations)
    settings = position_settings(method, tol, loop, restarts, max_time)
    return _solve_position(
        robot, target_position, q0, joint_limits, parameters, random_state, settings
    )


def _solve_position(
    robot, target_position, q0, joint_limits, parameters, random_state, settings: IKSettings
) -> IKSolution:
    guesses = Guesses(random_state)
    target = _target_position(target_position)
    model = _model(robot, parameters, ccd=settings.method == "ccd")
    box = _joint_box(joint_limits, model)
    q = _start(q0, box, guesses, model.dof)
    kernel, polish = _position_kernels(model, settings.method)
    task = model.position_task(target, settings.tolerances[0])
    attempt = solve_with_restarts(kernel, polish, task, q, box, settings, guesses)
    return _position_solution(model, target, attempt, settings.method)


def _position_kernels(model, method: str) -> tuple[Kernel, Kernel | None]:
    """The kernel of ``method`` and the one that polishes its restarts (none for CCD)."""
    if method == "ccd":
        return functools.partial(cyclic_coordinate_descent, model), None
    return (levenberg_marquardt if method == "lm" else newton), newton


def _position_solution(model, target: np.ndarray, attempt: Attempt, method: str) -> IKSolution:
    """The result at ``attempt.q``, its residual recomputed there (``None`` if not finite)."""
    residual = (target - model.position(attempt.q)).tolist()
    error = math.hypot(*residual)
    finite = error < math.inf  # False for NaN too
    return IKSolution.from_solver(
        q=attempt.q.tolist(),
        converged=attempt.converged,
        iterations=attempt.iterations,
        error=error if finite else math.inf,
        method=method,
        residual=residual if finite else None,
        message=attempt.message,
    )


def solve_pose_ik(
    robot: Robot,
    target: ArrayLike,
    q0: ArrayLike | None = None,
    *,
    method: str = "lm",
    position_weight: float = 1.0,
    orientation_weight: float = 1.0,
    position_tol: float = 1e-6,
    orientation_tol: float = 1e-6,
    joint_limits: Sequence[tuple[float, float]] | None = None,
    parameters: Mapping | None = None,
    max_iter: int | None = None,
    damping: float = 1.0,
    damping_scale: float = 0.5,
    random_state: int | np.random.Generator | None = None,
    step_tol: float = 1e-12,
    error_change_tol: float = 1e-12,
    stagnation_iterations: int = 5,
    restarts: int | None = None,
    max_time: float | None = DEFAULT_MAX_TIME,
) -> PoseIKSolution:
    """Joint values placing the tool frame at the 4x4 pose ``target`` (world frame).

    Newton or LM on ``r = [wp e_p; wo e_o]`` with ``e_p = p_t - p`` and ``e_o`` the rotation
    vector of ``R_t R^T`` (world axes); converged when ``||e_p|| <= position_tol`` and
    ``||e_o|| <= orientation_tol`` (weights change the steps, not this test).

    Parameters
    ----------
    robot : Robot
        The robot, or a robot-like object with ``T`` and ``J``.
    target : array_like, shape (4, 4)
        Target pose of the tool in the world frame, a numeric transform in SE(3) (m).
    q0 : array_like, shape (dof,), optional
        Initial guess (rad or m), brought into the limits; ``None`` draws one at random (with
        ``restarts=None``: the closed form, or the nearest codebook pose; module docstring).
    position_weight, orientation_weight, position_tol, orientation_tol : float
        Weights ``wp``, ``wo`` of the residual rows; tolerances in m and rad.
    method, max_iter, damping, damping_scale, step_tol, error_change_tol, stagnation_iterations
        ``"lm"`` or ``"newton"``, iteration limit, LM damping, stagnation (module docstring).
    joint_limits, parameters, random_state, restarts, max_time
        Limits, symbol values, seed of the random guesses, retries and time budget in s
        (module docstring).

    Returns
    -------
    PoseIKSolution

    Raises
    ------
    ValueError
        For an invalid target, guess, limit or option; ``TypeError`` for a wrong ``random_state``.
    """
    weights, tolerances = (position_weight, orientation_weight), (position_tol, orientation_tol)
    loop = (max_iter, damping, damping_scale, step_tol, error_change_tol, stagnation_iterations)
    settings = pose_settings(method, weights, tolerances, loop, restarts, max_time)
    return _solve_pose(robot, target, q0, joint_limits, parameters, random_state, settings)


def _solve_pose(
    robot, target, q0, joint_limits, parameters, random_state, settings: IKSettings
) -> PoseIKSolution:
    guesses = Guesses(random_state)
    target = se3_array(target, "target")
    model = _model(robot, parameters)
    box = _joint_box(joint_limits, model)
    q = None if settings.automatic else _start(q0, box, guesses, model.dof)
    starts = None
    if settings.automatic:
        seed = None if q0 is None else box.project(_initial_guess(q0, model.dof))
        q = _closed_form_start(robot, parameters, model, target, box, seed)
        if q is not None:  # the kernel's test at iteration 0, on the residuals of the result
            start = Attempt(q, True, 0, MSG_CONVERGED, 0.0)
            solution = _pose_solution(model, target, start, settings.method)
            position_tol, orientation_tol = settings.tolerances
            if (
                solution.position_error <= position_tol
                and solution.orientation_error <= orientation_tol
            ):
                return solution
        else:
            codebook = model.pose_codebook(box)
            starts = None if codebook is None else codebook.starts(target, settings.restarts + 1)
            q = seed
            if seed is None and starts is None:
                q = _start(q0, box, guesses, model.dof)
    kernel = levenberg_marquardt if settings.method == "lm" else newton
    task = model.pose_task(target, settings.weights, settings.tolerances)
    if kernel is solvers.levenberg_marquardt and CompiledPoseLM.handles(task, settings):
        kernel = compiled_pose_lm(model, robot, parameters) or kernel  # the same LM, in C
    attempt = solve_with_restarts(kernel, newton, task, q, box, settings, guesses, starts)
    return _pose_solution(model, target, attempt, settings.method)


def _closed_form_start(robot, parameters, model, target, box, seed) -> np.ndarray | None:
    """The closed-form solution (within ``box``) nearest to ``seed``, or the first in branch
    order when ``seed`` is None; None for a robot without closed form or without a solution.

    The solver is kept on ``model`` (``False`` for a robot without closed form)."""
    closed = getattr(model, "closed_form", None)
    if closed is None:
        from moro.core import Robot

        numeric = robot.numeric(parameters) if isinstance(robot, Robot) else None
        closed = False if numeric is None else closed_form(numeric)
        model.closed_form = closed = closed if closed and closed.family.name else False
    if closed is False:
        return None
    limits = None if box is model.default_box else (box.lower, box.upper)
    if seed is None:  # the first branch in the limits: the later ones are not solved
        return closed.first_one(target, limits)
    rows = closed.solve_one(target, limits, verify=False)  # the caller checks the one it uses
    if not len(rows):
        return None
    gaps = rows - seed
    return rows[int(np.argmin((gaps * gaps).sum(axis=1)))]


_ROTATION_LOG: list = []  # the adapter's rotation_log, imported on first use (loads Pinocchio)


def _rotation_log():
    if not _ROTATION_LOG:
        from moro.adapters.pinocchio import rotation_log

        _ROTATION_LOG.append(rotation_log)
    return _ROTATION_LOG[0]


def _pose_solution(model, target: np.ndarray, attempt: Attempt, method: str) -> PoseIKSolution:
    """The result at ``attempt.q``: residuals and achieved pose recomputed there."""
    rotation_log = _ROTATION_LOG[0] if _ROTATION_LOG else _rotation_log()
    achieved = model.pose(attempt.q)
    item, reached = target.item, achieved.item  # Python floats: cheaper than (3,) arrays
    position_residual = [item(3) - reached(3), item(7) - reached(7), item(11) - reached(11)]
    orientation_residual = rotation_log(target[:3, :3].dot(achieved[:3, :3].T)).tolist()
    position_error = math.hypot(*position_residual)
    orientation_error = math.hypot(*orientation_residual)
    if not position_error + orientation_error < math.inf:  # NaN too: let the checks report it
        return PoseIKSolution(
            attempt.q.tolist(),
            attempt.converged,
            attempt.iterations,
            position_error,
            orientation_error,
            method,
            position_residual,
            orientation_residual,
            target,
            achieved,
            attempt.message,
        )
    return PoseIKSolution.from_solver(
        q=attempt.q.tolist(),
        converged=attempt.converged,
        iterations=attempt.iterations,
        position_error=position_error,
        orientation_error=orientation_error,
        method=method,
        position_residual=position_residual,
        orientation_residual=orientation_residual,
        message=attempt.message,
        _target_pose=target,
        _achieved_pose=achieved,
    )


# ---------------------------------------------------------------------- closed form
def ik_family(robot: Robot, *, parameters: Mapping | None = None) -> str | None:
    """The closed-form family of ``robot``: ``"spherical_wrist"``, ``"three_parallel"`` or None.

    ``"spherical_wrist"`` (Pieper): 6 joints, joints 4-6 revolute with axes meeting in one
    point, and axes 1 and 2 meeting (joint 3 revolute or prismatic) or axes 2 and 3 parallel;
    ``"three_parallel"`` (UR-type): 6 revolute joints, axes 2, 3, 4 parallel, axes 5 and 6
    meeting. Read from the joint axes of the numeric model (base and tool do not matter).

    Parameters
    ----------
    robot : Robot or NumericRobot
        The robot.
    parameters : mapping, optional
        Values of the robot's symbols other than the joint variables.

    Returns
    -------
    str or None
        ``None`` for a robot in neither family (:func:`analytic_pose_ik` says why).

    Raises
    ------
    MissingParameterError
        When the geometry keeps a symbol without a value.
    """
    return closed_form(numeric_robot(robot, parameters)).family.name


def analytic_pose_ik(
    robot: Robot, target: ArrayLike, *, parameters: Mapping | None = None
) -> np.ndarray:
    """Every joint solution placing the tool at ``target``, in closed form (see :func:`ik_family`).

    Each solution lies inside the robot's joint limits (a revolute angle is taken in
    ``[-pi, pi)``, else shifted by the multiple of 2 pi that brings it into its limits) and is
    verified by forward kinematics to 1e-9 (m and rad). Solutions come in the order of the 8
    branches (see :mod:`moro._ik.closed_forms`: shoulder, elbow, wrist root choices), each
    solution once. At a singular pose the free angle takes the formula's value.

    Parameters
    ----------
    robot : Robot or NumericRobot
        A robot of a closed-form family.
    target : array_like, shape (4, 4) or (N, 4, 4)
        World pose(s) of the tool, SE(3), m.
    parameters : mapping, optional
        Values of the robot's symbols other than the joint variables.

    Returns
    -------
    numpy.ndarray
        ``(k, dof)`` for one target (``k <= 8``, ``k = 0`` when none is reachable within the
        limits); ``(N, 8, dof)`` for ``N`` targets, branch ``b`` in row ``b`` and NaN rows
        where that branch has no solution (rad, m for a prismatic joint).

    Raises
    ------
    UnsupportedRobotError
        For a robot in neither family, saying which condition fails.
    InvalidValueError
        For a target that is not a numeric pose (or stack of poses) in SE(3).
    """
    solver = closed_form(numeric_robot(robot, parameters))
    solver.check_supported()
    if type(target) is np.ndarray and target.shape == (4, 4):  # one pose: checked by the solve
        return solver.solve_target(target, "target")
    targets, single = checks.se3_stack(target, "target")
    return solver.solve_one(targets[0]) if single else solver.solve(targets)


# ---------------------------------------------------------------------- trajectories
def _position_rows(target_positions: Any) -> list[np.ndarray]:
    name = "target_positions"
    expected = "an (m, 3) array or a sequence of 3-element vectors"
    rows = checks.entries(target_positions, name, expected)
    if rows and all(np.ndim(row) == 0 for row in rows):
        message = (
            f"{name} must be a sequence of 3-element targets (an (m, 3) array), not a single "
            f"3-element vector; got {target_positions!r}; for one target use solve_position_ik"
        )
        raise InvalidValueError(name, target_positions, expected, message)
    if not rows:
        message = f"{name} must hold at least one target, got none"
        raise InvalidValueError(name, target_positions, expected, message)
    return [_target_position(row, f"{name}[{k}]") for k, row in enumerate(rows)]


def _pose_rows(target_poses: Any) -> list[np.ndarray]:
    name = "target_poses"
    expected = "a sequence of 4x4 poses (an (m, 4, 4) array)"
    try:
        single = (
            getattr(target_poses, "is_Matrix", False)
            or np.asarray(target_poses, dtype=float).ndim == 2
        )
    except (TypeError, ValueError):  # ragged or symbolic: checked pose by pose below
        single = False
    if single:
        message = f"{name} must be {expected}, not a single 4x4 pose"
        raise InvalidValueError(name, target_poses, expected, message)
    try:
        rows = list(target_poses)
    except TypeError:
        message = f"{name} must be {expected}, got {target_poses!r}"
        raise InvalidValueError(name, target_poses, expected, message) from None
    if not rows:
        message = f"{name} must hold at least one pose, got none"
        raise InvalidValueError(name, target_poses, expected, message)
    return [se3_array(row, f"{name}[{k}]") for k, row in enumerate(rows)]


_NOT_FORWARDED = ("robot", "target_positions", "target_poses", "q0", "progress")


def _point_options(arguments: dict[str, Any], default_restarts: int | None = 0) -> dict[str, Any]:
    """The options of a trajectory call (its ``locals()`` on entry) passed on to each point's
    solve: every option as given, by keyword, ``restarts`` only when not ``default_restarts``
    (the point solver's default) and ``max_time`` only when not the default."""
    options = {name: value for name, value in arguments.items() if name not in _NOT_FORWARDED}
    if options["restarts"] == default_restarts:
        del options["restarts"]
    if options["max_time"] == DEFAULT_MAX_TIME:
        del options["max_time"]
    return options


def _solve_sequence(solve, robot, target_keyword, targets, q0, result_class, options, progress):
    """Solve each target seeded with the previous solution; stop at the first failure.

    ``progress=True`` shows a bar on standard error, one step per target (it completes when
    solving stops, at a failure too).
    """
    from moro._display.progress import ProgressBar

    if q0 is None:
        message = "q0 is required: the initial guess of the first target (one value per joint)"
        raise InvalidValueError("q0", q0, "one value per joint", message)
    solutions, seed = [], q0
    with ProgressBar(len(targets), f"IK over {len(targets)} targets", progress) as bar:
        for k, target in enumerate(targets):
            solution = solve(robot, **{target_keyword: target, "q0": seed}, **options)
            solutions.append(solution)
            bar.update()
            if not solution.converged:
                message = MSG_TRAJECTORY_FAILED.format(index=k, reason=solution.message)
                return result_class(solutions, False, k, message)
            seed = solution.q
    return result_class(solutions, True, None, MSG_TRAJECTORY_CONVERGED)


def solve_position_trajectory(
    robot: Robot,
    target_positions: ArrayLike,
    q0: ArrayLike,
    *,
    parameters: Mapping | None = None,
    method: str = "lm",
    joint_limits: Sequence[tuple[float, float]] | None = None,
    tol: float = 1e-6,
    max_iter: int | None = None,
    damping: float = 1.0,
    damping_scale: float = 0.5,
    random_state: int | np.random.Generator | None = None,
    step_tol: float = 1e-12,
    error_change_tol: float = 1e-12,
    stagnation_iterations: int = 5,
    restarts: int = 0,
    max_time: float | None = DEFAULT_MAX_TIME,
    progress: bool = False,
) -> IKTrajectorySolution:
    """Solve ``target_positions`` ((m, 3), world frame, m) in order, each seeded by the last.

    Point 0 starts from ``q0``; each point calls this module's ``solve_position_ik`` (looked
    up at call time) with every option by keyword (``restarts`` only when non-zero).

    Parameters
    ----------
    robot : Robot
        The robot, as for :func:`solve_position_ik`.
    target_positions : array_like, shape (m, 3)
        Targets of the tool origin in the world frame, m; ``m >= 1``.
    q0 : array_like, shape (dof,)
        Initial guess of the first target (rad or m).
    progress : bool
        Show a progress bar on standard error, one step per target.
    parameters, method, joint_limits, tol, max_iter, damping, damping_scale, random_state, \
step_tol, error_change_tol, stagnation_iterations, restarts, max_time
        Passed on to :func:`solve_position_ik` (``max_time`` is the budget of each point).

    Returns
    -------
    IKTrajectorySolution
        Solving stops at the first target that does not converge (the last entry).

    Raises
    ------
    ValueError
        For invalid targets, a missing ``q0`` or an option :func:`solve_position_ik` refuses.
    """
    options = _point_options(locals())
    targets = _position_rows(target_positions)
    solve, kind = solve_position_ik, IKTrajectorySolution
    return _solve_sequence(solve, robot, "target_position", targets, q0, kind, options, progress)


def solve_pose_trajectory(
    robot: Robot,
    target_poses: ArrayLike,
    q0: ArrayLike,
    *,
    method: str = "lm",
    position_weight: float = 1.0,
    orientation_weight: float = 1.0,
    position_tol: float = 1e-6,
    orientation_tol: float = 1e-6,
    joint_limits: Sequence[tuple[float, float]] | None = None,
    parameters: Mapping | None = None,
    max_iter: int | None = None,
    damping: float = 1.0,
    damping_scale: float = 0.5,
    random_state: int | np.random.Generator | None = None,
    step_tol: float = 1e-12,
    error_change_tol: float = 1e-12,
    stagnation_iterations: int = 5,
    restarts: int | None = None,
    max_time: float | None = DEFAULT_MAX_TIME,
    progress: bool = False,
) -> PoseIKTrajectorySolution:
    """Solve the 4x4 ``target_poses`` (world frame) in order, each seeded by the last solution.

    Like :func:`solve_position_trajectory`, calling this module's ``solve_pose_ik``.

    Parameters
    ----------
    robot : Robot
        The robot, as for :func:`solve_pose_ik`.
    target_poses : array_like, shape (m, 4, 4)
        Target poses of the tool in the world frame (SE(3), m); ``m >= 1``.
    q0 : array_like, shape (dof,)
        Initial guess of the first pose (rad or m).
    progress : bool
        Show a progress bar on standard error, one step per pose.
    method, position_weight, orientation_weight, position_tol, orientation_tol, joint_limits, \
parameters, max_iter, damping, damping_scale, random_state, step_tol, error_change_tol, \
stagnation_iterations, restarts, max_time
        Passed on to :func:`solve_pose_ik` (``max_time`` is the budget of each pose).

    Returns
    -------
    PoseIKTrajectorySolution
        Solving stops at the first pose that does not converge (the last entry).

    Raises
    ------
    ValueError
        For invalid poses, a missing ``q0`` or an option :func:`solve_pose_ik` refuses.
    """
    options = _point_options(locals(), default_restarts=None)
    targets = _pose_rows(target_poses)
    return _solve_sequence(
        solve_pose_ik, robot, "target", targets, q0, PoseIKTrajectorySolution, options, progress
    )
