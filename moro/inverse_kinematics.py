"""Numerical inverse kinematics of serial robots: position, pose and trajectories.

Targets are in the world frame (frame {0} unless the robot has a base transform) and refer to
the tool (``robot.T``); joint values are in rad (revolute) or m (prismatic). Forward kinematics
and Jacobians come from the numeric robot ``robot.numeric(parameters)``; other robot-like
objects are evaluated from their symbolic ``T``, ``J``, ``z(i)``, ``r_o(i)`` (lambdified once).

Joint limits are ``joint_limits`` or ``robot.joint_limits``: one ``(lower, upper)`` pair per
joint, infinite bounds allowed. A revolute value outside them is wrapped by a multiple of 2 pi
when that lands inside, and clipped otherwise; this applies to ``q0`` and to every trial point.

Restarts (an extension of the contract): one *attempt* is one solve by the contract's rules
(Newton, LM or CCD) from one initial guess. With ``restarts=0`` (the default) only the first
attempt runs, from ``q0``. With ``restarts=k`` up to ``k`` more follow while none converged:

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
"""

from __future__ import annotations

import math
import numbers

import numpy as np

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
    MSG_TRAJECTORY_CONVERGED,
    MSG_TRAJECTORY_FAILED,
    POSE_METHODS,
    POSITION_METHODS,
    IKSolution,
    IKTrajectorySolution,
    PoseIKSolution,
    PoseIKTrajectorySolution,
    se3_array,
)
from moro._ik.solvers import (
    Attempt,
    JointBox,
    Settings,
    cyclic_coordinate_descent,
    levenberg_marquardt,
    newton,
)
from moro._numeric.resolver import numeric_model

__all__ = [
    "IKSolution",
    "IKTrajectorySolution",
    "PoseIKSolution",
    "PoseIKTrajectorySolution",
    "solve_pose_ik",
    "solve_pose_trajectory",
    "solve_position_ik",
    "solve_position_trajectory",
]


# ---------------------------------------------------------------------- option checks
def _real(value, name: str) -> float:
    if type(value) is float:
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        # The contract makes every option error a ValueError, wrong types included.
        raise ValueError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    return float(value)


def _positive(value, name: str) -> float:
    number = _real(value, name)
    if not (math.isfinite(number) and number > 0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return number


def _non_negative(value, name: str) -> float:
    number = _real(value, name)
    if not (math.isfinite(number) and number >= 0):
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return number


def _integer(value, name: str, minimum: int) -> int:
    if type(value) is int and value >= minimum:
        return value
    if (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, numbers.Integral)
        or value < minimum
    ):
        raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")
    return int(value)


def _position_method(method) -> str:
    key = method.strip().lower() if isinstance(method, str) else None
    if key not in POSITION_METHODS:
        raise ValueError(f"Unknown method {method!r}: expected 'newton', 'lm', or 'ccd'")
    return key


def _pose_method(method) -> str:
    key = method.strip().lower() if isinstance(method, str) else None
    if key == "ccd":
        raise ValueError("CCD is position-only: solve_pose_ik takes method 'lm' or 'newton'")
    if key not in POSE_METHODS:
        raise ValueError(f"Unknown method {method!r}: solve_pose_ik takes 'lm' or 'newton'")
    return key


def _settings(
    method,
    max_iter,
    damping,
    damping_scale,
    step_tol,
    error_change_tol,
    stagnation_iterations,
    stagnated,
) -> Settings:
    scale = _real(damping_scale, "damping_scale")
    if not 0 < scale < 1:
        raise ValueError(f"damping_scale must satisfy 0 < damping_scale < 1, got {damping_scale!r}")
    return Settings(
        max_iter=(500 if method == "ccd" else 100)
        if max_iter is None
        else _integer(max_iter, "max_iter", 1),
        damping=_positive(damping, "damping"),
        damping_scale=scale,
        step_tol=_non_negative(step_tol, "step_tol"),
        error_change_tol=_non_negative(error_change_tol, "error_change_tol"),
        stagnation_iterations=_integer(stagnation_iterations, "stagnation_iterations", 1),
        stagnation_message=stagnated,
    )


# ---------------------------------------------------------------------- inputs
def _vector(value, name: str, size: int, what: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{name} must be {what} of real numbers, got {value!r}") from error
    if array.size != size or array.ndim > 2 or (array.ndim == 2 and 1 not in array.shape):
        raise ValueError(f"{name} must be {what}, got shape {array.shape}")
    array = array.reshape(size)
    if not math.isfinite(array.sum()) and not np.isfinite(array).all():  # the sum may overflow
        raise ValueError(f"{name} must be finite: {what}, got {array.tolist()}")
    return array


def _target_position(value, name: str = "target_position") -> np.ndarray:
    return _vector(value, name, 3, "a 3-element vector (x, y, z) in metres")


def _initial_guess(q0, dof: int) -> np.ndarray:
    return _vector(
        q0, "q0", dof, f"{dof} finite joint values (one per joint of this {dof}-joint robot)"
    )


def _limit_pair(pair, k: int, name: str) -> tuple[float, float]:
    entry = f"{name}[{k}]"
    if not isinstance(pair, (list, tuple, np.ndarray)) or len(pair) != 2:
        raise ValueError(f"{entry} must be a (lower, upper) pair, got {pair!r}")
    try:
        lower, upper = float(pair[0]), float(pair[1])
    except (TypeError, ValueError) as error:
        raise ValueError(f"{entry} must hold two numbers, got {pair!r}") from error
    if math.isnan(lower) or math.isnan(upper) or lower == math.inf or upper == -math.inf:
        raise ValueError(f"{entry} must be numbers with lower < inf and upper > -inf, got {pair!r}")
    if lower > upper:
        raise ValueError(f"{entry} must satisfy lower <= upper, got {pair!r}")
    return lower, upper


def _joint_box(joint_limits, model) -> JointBox:
    """The limits as a :class:`JointBox`; the robot's own limits are checked once per model."""
    if joint_limits is None and model.default_box is not None:
        return model.default_box
    name = "robot.joint_limits" if joint_limits is None else "joint_limits"
    pairs = model.joint_limits if joint_limits is None else joint_limits
    try:
        pairs = list(pairs)
    except TypeError as error:
        raise ValueError(
            f"{name} must be a sequence of (lower, upper) pairs, got {pairs!r}"
        ) from error
    if len(pairs) != model.dof:
        raise ValueError(
            f"{name} must have one (lower, upper) pair per joint ({model.dof}), got {len(pairs)}"
        )
    bounds = np.array([_limit_pair(pair, k, name) for k, pair in enumerate(pairs)], dtype=float)
    box = JointBox(bounds[:, 0].copy(), bounds[:, 1].copy(), model.joint_types)
    if joint_limits is None:
        model.default_box = box
    return box


def _model(robot, parameters, ccd: bool = False):
    model = numeric_model(robot, parameters)
    names = ("T", "J", "frames") if ccd else ("T", "J")
    if hasattr(model, "resolve"):
        model.resolve(names)
    if ccd:
        for i, kind in enumerate(model.joint_types, start=1):
            if kind not in ("r", "p"):
                raise ValueError(
                    f"Unsupported joint type {kind!r} of joint {i}: CCD handles 'r' and 'p' joints"
                )
    return model


def _start(q0, box: JointBox, guesses: Guesses, dof: int) -> np.ndarray:
    return guesses.draw(box) if q0 is None else box.project(_initial_guess(q0, dof))


# ---------------------------------------------------------------------- solvers
def solve_position_ik(
    robot,
    target_position,
    q0=None,
    joint_limits=None,
    tol=1e-6,
    max_iter=None,
    method="lm",
    damping=1.0,
    damping_scale=0.5,
    *,
    parameters=None,
    random_state=None,
    step_tol=1e-12,
    error_change_tol=1e-12,
    stagnation_iterations=5,
    restarts=0,
) -> IKSolution:
    """Joint values placing the tool origin at ``target_position`` (world frame, m).

    ``method`` is ``"lm"`` (Levenberg-Marquardt, default), ``"newton"`` or ``"ccd"`` (cyclic
    coordinate descent); convergence is ``||target - p(q)|| < tol``. ``q0=None`` draws a random
    guess within the limits; ``restarts=k`` retries by the policy of the module docstring.
    Returns an :class:`IKSolution`; it never raises for non-convergence.
    """
    method = _position_method(method)
    settings = _settings(
        method,
        max_iter,
        damping,
        damping_scale,
        step_tol,
        error_change_tol,
        stagnation_iterations,
        MSG_STAGNATED_ERROR,
    )
    tol = _positive(tol, "tol")
    restarts = _integer(restarts, "restarts", 0)
    guesses = Guesses(random_state)
    target = _target_position(target_position)
    model = _model(robot, parameters, ccd=method == "ccd")
    box = _joint_box(joint_limits, model)
    q = _start(q0, box, guesses, model.dof)
    if method == "ccd":

        def kernel(task, q, box, settings, give_up):
            return cyclic_coordinate_descent(model, task, q, box, settings, give_up)

        polish = None
    else:
        kernel, polish = levenberg_marquardt if method == "lm" else newton, newton
    attempt = solve_with_restarts(
        kernel, polish, model.position_task(target, tol), q, box, settings, restarts, guesses
    )
    residual = (target - model.position(attempt.q)).tolist()
    error = math.hypot(*residual)
    finite = math.isfinite(error)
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
    robot,
    target,
    q0=None,
    *,
    method="lm",
    position_weight=1.0,
    orientation_weight=1.0,
    position_tol=1e-6,
    orientation_tol=1e-6,
    joint_limits=None,
    parameters=None,
    max_iter=None,
    damping=1.0,
    damping_scale=0.5,
    random_state=None,
    step_tol=1e-12,
    error_change_tol=1e-12,
    stagnation_iterations=5,
    restarts=0,
) -> PoseIKSolution:
    """Joint values placing the tool frame at the 4x4 pose ``target`` (world frame).

    Newton or LM on ``r = [wp e_p; wo e_o]`` with ``e_p = p_t - p`` and ``e_o`` the rotation
    vector of ``R_t R^T`` (world axes); converged when ``||e_p|| <= position_tol`` and
    ``||e_o|| <= orientation_tol`` (weights change the steps, not this test). ``restarts=k``
    retries by the policy of the module docstring.
    """
    method = _pose_method(method)
    settings = _settings(
        method,
        max_iter,
        damping,
        damping_scale,
        step_tol,
        error_change_tol,
        stagnation_iterations,
        MSG_STAGNATED_POSE_ERROR,
    )
    weights = (
        _positive(position_weight, "position_weight"),
        _positive(orientation_weight, "orientation_weight"),
    )
    tolerances = (
        _positive(position_tol, "position_tol"),
        _positive(orientation_tol, "orientation_tol"),
    )
    restarts = _integer(restarts, "restarts", 0)
    guesses = Guesses(random_state)
    target = se3_array(target, "target")
    model = _model(robot, parameters)
    box = _joint_box(joint_limits, model)
    q = _start(q0, box, guesses, model.dof)
    kernel = levenberg_marquardt if method == "lm" else newton
    task = model.pose_task(target, weights, tolerances)
    attempt = solve_with_restarts(kernel, newton, task, q, box, settings, restarts, guesses)
    return _pose_solution(model, target, attempt, method)


def _pose_solution(model, target: np.ndarray, attempt: Attempt, method: str) -> PoseIKSolution:
    """The result at ``attempt.q``: residuals and achieved pose recomputed there."""
    import pinocchio as pin

    achieved = model.pose(attempt.q)
    position_residual = (target[:3, 3] - achieved[:3, 3]).tolist()
    orientation_residual = pin.log3(target[:3, :3] @ achieved[:3, :3].T).tolist()
    position_error = math.hypot(*position_residual)
    orientation_error = math.hypot(*orientation_residual)
    fields = {
        "q": attempt.q.tolist(),
        "converged": attempt.converged,
        "iterations": attempt.iterations,
        "position_error": position_error,
        "orientation_error": orientation_error,
        "method": method,
        "position_residual": position_residual,
        "orientation_residual": orientation_residual,
        "message": attempt.message,
    }
    if not math.isfinite(position_error + orientation_error):  # let the checks report it
        return PoseIKSolution(**fields, target_pose=target, achieved_pose=achieved)
    return PoseIKSolution.from_solver(**fields, _target_pose=target, _achieved_pose=achieved)


# ---------------------------------------------------------------------- trajectories
def _position_rows(target_positions) -> list[np.ndarray]:
    name = "target_positions"
    if isinstance(target_positions, str) or not hasattr(target_positions, "__len__"):
        raise ValueError(
            f"{name} must be an (m, 3) array or a sequence of 3-element vectors, got {target_positions!r}"
        )
    shape = getattr(target_positions, "shape", None)
    if shape is not None and len(shape) == 2 and getattr(target_positions, "is_Matrix", False):
        if shape[1] == 1:
            rows = list(target_positions)
        else:
            rows = [target_positions.row(k) for k in range(shape[0])]
    else:
        rows = list(target_positions)
    if rows and all(np.ndim(row) == 0 for row in rows):
        raise ValueError(
            f"{name} must be a sequence of 3-element targets (an (m, 3) array), not a single 3-element "
            f"vector; got {target_positions!r}; for one target use solve_position_ik"
        )
    if not rows:
        raise ValueError(f"{name} must hold at least one target, got none")
    return [_target_position(row, f"{name}[{k}]") for k, row in enumerate(rows)]


def _pose_rows(target_poses) -> list[np.ndarray]:
    name = "target_poses"
    try:
        single = (
            getattr(target_poses, "is_Matrix", False)
            or np.asarray(target_poses, dtype=float).ndim == 2
        )
    except (TypeError, ValueError):  # ragged or symbolic: checked pose by pose below
        single = False
    if single:
        raise ValueError(
            f"{name} must be a sequence of 4x4 poses (an (m, 4, 4) array), not a single 4x4 pose"
        )
    try:
        rows = list(target_poses)
    except TypeError as error:
        raise ValueError(f"{name} must be a sequence of 4x4 poses, got {target_poses!r}") from error
    if not rows:
        raise ValueError(f"{name} must hold at least one pose, got none")
    return [se3_array(row, f"{name}[{k}]") for k, row in enumerate(rows)]


def _solve_sequence(solve, robot, target_keyword, targets, q0, result_class, options, progress):
    """Solve each target seeded with the previous solution; stop at the first failure.

    ``progress=True`` shows a bar on standard error, one step per target (it completes when
    solving stops, at a failure too).
    """
    from moro._display.progress import ProgressBar

    if q0 is None:
        raise ValueError(
            "q0 is required: the initial guess of the first target (one value per joint)"
        )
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
    robot,
    target_positions,
    q0,
    *,
    parameters=None,
    method="lm",
    joint_limits=None,
    tol=1e-6,
    max_iter=None,
    damping=1.0,
    damping_scale=0.5,
    random_state=None,
    step_tol=1e-12,
    error_change_tol=1e-12,
    stagnation_iterations=5,
    restarts=0,
    progress: bool = False,
) -> IKTrajectorySolution:
    """Solve ``target_positions`` ((m, 3), world frame, m) in order, each seeded by the last.

    Point 0 starts from ``q0``; each point calls this module's ``solve_position_ik`` (looked
    up at call time) with every option by keyword (``restarts`` only when non-zero).
    ``progress=True`` shows a progress bar on standard error, one step per target.
    """
    targets = _position_rows(target_positions)
    options = {
        "parameters": parameters,
        "method": method,
        "joint_limits": joint_limits,
        "tol": tol,
        "max_iter": max_iter,
        "damping": damping,
        "damping_scale": damping_scale,
        "random_state": random_state,
        "step_tol": step_tol,
        "error_change_tol": error_change_tol,
        "stagnation_iterations": stagnation_iterations,
    }
    if restarts != 0:
        options["restarts"] = restarts
    return _solve_sequence(
        solve_position_ik,
        robot,
        "target_position",
        targets,
        q0,
        IKTrajectorySolution,
        options,
        progress,
    )


def solve_pose_trajectory(
    robot,
    target_poses,
    q0,
    *,
    method="lm",
    position_weight=1.0,
    orientation_weight=1.0,
    position_tol=1e-6,
    orientation_tol=1e-6,
    joint_limits=None,
    parameters=None,
    max_iter=None,
    damping=1.0,
    damping_scale=0.5,
    random_state=None,
    step_tol=1e-12,
    error_change_tol=1e-12,
    stagnation_iterations=5,
    restarts=0,
    progress: bool = False,
) -> PoseIKTrajectorySolution:
    """Solve the 4x4 ``target_poses`` (world frame) in order, each seeded by the last solution.

    Like :func:`solve_position_trajectory`, calling this module's ``solve_pose_ik``;
    ``progress=True`` shows a progress bar on standard error, one step per pose.
    """
    targets = _pose_rows(target_poses)
    options = {
        "method": method,
        "position_weight": position_weight,
        "orientation_weight": orientation_weight,
        "position_tol": position_tol,
        "orientation_tol": orientation_tol,
        "joint_limits": joint_limits,
        "parameters": parameters,
        "max_iter": max_iter,
        "damping": damping,
        "damping_scale": damping_scale,
        "random_state": random_state,
        "step_tol": step_tol,
        "error_change_tol": error_change_tol,
        "stagnation_iterations": stagnation_iterations,
    }
    if restarts != 0:
        options["restarts"] = restarts
    return _solve_sequence(
        solve_pose_ik, robot, "target", targets, q0, PoseIKTrajectorySolution, options, progress
    )
