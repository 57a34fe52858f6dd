"""Tests of moro.inverse_kinematics (contract section 8, plus wrap-around, restarts, base and
tool, unbounded joints and pose trajectories).

Independent answers: the closed-form FK and Jacobian of the planar 2R arm, and reference
implementations of the contract's Newton, LM and CCD updates written here in plain NumPy; pose
targets are FK of known joint values (symbolic ``robot.T`` evaluated with SymPy when the numeric
robot is under test); rotation vectors come from SciPy's ``Rotation`` and from
``moro.transformations.rot2rotvec``.
"""

from __future__ import annotations

import dataclasses
import inspect
import math

import numpy as np
import pytest
import sympy
from scipy.spatial.transform import Rotation
from sympy import Matrix, exp, pi, sqrt, symbols

import moro.inverse_kinematics as ik
from moro import Robot, robots
from moro.abc import q1
from moro.errors import InvalidTypeError, InvalidValueError, MoroError
from moro.inverse_kinematics import (
    IKSolution,
    IKTrajectorySolution,
    PoseIKSolution,
    PoseIKTrajectorySolution,
    solve_pose_ik,
    solve_pose_trajectory,
    solve_position_ik,
    solve_position_trajectory,
)
from moro.transformations import htmrot, htmtra, rot2rotvec

MESSAGES = {
    "MSG_CONVERGED": ["Converged"],
    "MSG_MAX_ITER": ["Maximum number of iterations"],
    "MSG_STAGNATED_STEP": ["stagnated", "joint update"],
    "MSG_STAGNATED_ERROR": ["stagnated", "position error"],
    "MSG_STAGNATED_POSE_ERROR": ["stagnated", "pose error"],
    "MSG_NUMERICAL_FK": ["Numerical failure", "forward kinematics"],
    "MSG_NUMERICAL_JACOBIAN": ["Numerical failure", "Jacobian"],
    "MSG_NUMERICAL_UPDATE": ["Numerical failure", "joint update"],
    "MSG_NUMERICAL_CCD": ["Numerical failure", "CCD"],
    "MSG_TIME_BUDGET": ["Time budget", "max_time"],
    "MSG_UNREACHABLE": ["appears unreachable"],
    "MSG_TRAJECTORY_CONVERGED": ["Trajectory solved"],
    "MSG_TRAJECTORY_FAILED": ["failed at target index", "{index}", "{reason}"],
}
SOLVER_MESSAGES = {getattr(ik, name) for name in MESSAGES if not name.startswith("MSG_TRAJECTORY")}
TARGET = [1.5, 0.5, 0.0]
LIMITS_2R = [(-math.pi, math.pi)] * 2
NO_STAGNATION = {"stagnation_iterations": 10_000}


# ---------------------------------------------------------------------- helpers
def fk_2r(q, l1=1.0, l2=1.0) -> np.ndarray:
    return np.array(
        [
            l1 * math.cos(q[0]) + l2 * math.cos(q[0] + q[1]),
            l1 * math.sin(q[0]) + l2 * math.sin(q[0] + q[1]),
            0.0,
        ]
    )


def jv_2r(q, l1=1.0, l2=1.0) -> np.ndarray:
    s1, c1, s12, c12 = math.sin(q[0]), math.cos(q[0]), math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
    return np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12], [0.0, 0.0]])


def project(q, limits, revolute=True) -> np.ndarray:
    """Reference limit rule: a revolute value outside its limits takes the nearest q + 2 pi k
    inside them, if any; everything left outside is clipped."""
    out = []
    for value, (lo, hi) in zip(q, limits):
        if revolute and not lo <= value <= hi:
            inside = [
                value + 2 * math.pi * k
                for k in range(-20, 21)
                if lo <= value + 2 * math.pi * k <= hi
            ]
            if inside:
                out.append(min(inside, key=lambda x: abs(x - value)))
                continue
        out.append(min(max(value, lo), hi))
    return np.array(out)


def reference_lm(q0, target, iterations, limits=LIMITS_2R, lam=1.0, scale=0.5):
    """The contract's LM on the closed-form 2R, ``iterations`` steps; returns (q, rejected)."""
    q = project(np.asarray(q0, float), limits)
    error = np.linalg.norm(target - fk_2r(q))
    rejected = 0
    for _ in range(iterations):
        J = jv_2r(q)
        dq = np.linalg.solve(J.T @ J + lam**2 * np.eye(2), J.T @ (target - fk_2r(q)))
        trial = project(q + dq, limits)
        trial_error = np.linalg.norm(target - fk_2r(trial))
        if trial_error < error:
            q, error, lam = trial, trial_error, lam * scale
        else:
            lam, rejected = lam / scale, rejected + 1
    return q, rejected


def reference_newton(q0, target, iterations, limits=LIMITS_2R):
    q = project(np.asarray(q0, float), limits)
    for _ in range(iterations):
        q = project(q + np.linalg.pinv(jv_2r(q)) @ (target - fk_2r(q)), limits)
    return q


def reference_ccd(q0, target, iterations, limits=LIMITS_2R):
    """Sweeps joints 2, 1 about z through r_o(1) = (cos q1, sin q1, 0) and r_o(0) = 0."""
    q = project(np.asarray(q0, float), limits)
    z = np.array([0.0, 0.0, 1.0])
    for _ in range(iterations):
        for i in (1, 0):
            origin = np.array([math.cos(q[0]), math.sin(q[0]), 0.0]) if i == 1 else np.zeros(3)
            v1, v2 = fk_2r(q) - origin, np.asarray(target) - origin
            angle = math.atan2(np.cross(v1, v2) @ z, v1 @ v2)
            q[i] = project([q[i] + angle], [limits[i]])[0]
    return q


class SymbolicArm:
    """A robot-like object built from explicit symbolic attributes (the IK interface)."""

    def __init__(self, qs, T, J, joint_limits, joint_types, axes=None, origins=None):
        self.qs, self.dof = list(qs), len(qs)
        self.T, self.J, self.joint_limits = Matrix(T), Matrix(J), joint_limits
        self._types = joint_types
        self._axes = axes or [Matrix([0, 0, 1])] * self.dof
        self._origins = origins or [Matrix([0, 0, 0])] * self.dof

    def joint_type(self, i):
        return self._types[i - 1]

    def z(self, i):
        return self._axes[i]

    def r_o(self, i):
        return self._origins[i]


class RobotView:
    """A robot-like view of a moro Robot through its symbolic attributes only."""

    def __init__(self, robot):
        self._robot = robot
        self.dof, self.qs, self.joint_limits = robot.dof, robot.qs, robot.joint_limits
        self.T, self.J = robot.T, robot.J

    def joint_type(self, i):
        return self._robot.joint_type(i)

    def z(self, i):
        return self._robot.z(i)

    def r_o(self, i):
        return self._robot.r_o(i)


def line_arm(x, dx, limits=((-10, 10),)):
    """A one-joint prismatic-like arm with tool x-coordinate ``x(q)`` and Jacobian ``dx``."""
    q = symbols("q", real=True)
    T = sympy.eye(4)
    T[0, 3] = x(q)
    J = Matrix([dx(q), 0, 0, 0, 0, 0])
    return SymbolicArm([q], T, J, list(limits), ["p"], axes=[Matrix([1, 0, 0])])


@pytest.fixture(scope="module")
def arm():
    return robots.planar_2r()


def symbolic_pose(robot, q) -> np.ndarray:
    """``robot.T`` evaluated with SymPy (independent of the numeric robot)."""
    return np.array(robot.T.subs(dict(zip(robot.qs, q))).evalf(), dtype=float)


# ---------------------------------------------------------------------- module surface
def test_all_and_message_constants():
    for name in (
        "solve_position_ik",
        "solve_pose_ik",
        "solve_position_trajectory",
        "IKSolution",
        "PoseIKSolution",
        "IKTrajectorySolution",
    ):
        assert name in ik.__all__
    values = []
    for name, keywords in MESSAGES.items():
        value = getattr(ik, name)
        assert isinstance(value, str) and name not in ik.__all__
        for keyword in keywords:
            assert keyword in value, (name, keyword)
        values.append(value)
    assert len(set(values)) == len(MESSAGES) == 13  # the eleven of the contract, two budgets
    assert "failed at target index 3" in ik.MSG_TRAJECTORY_FAILED.format(index=3, reason="why")


def test_signatures_defaults_and_keyword_only_markers():
    def shape(function):
        return [
            (p.name, p.default, p.kind) for p in inspect.signature(function).parameters.values()
        ]

    P, K = inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY
    empty = inspect.Parameter.empty
    assert shape(solve_position_ik) == [
        ("robot", empty, P), ("target_position", empty, P), ("q0", None, P),
        ("joint_limits", None, P), ("tol", 1e-6, P), ("max_iter", None, P), ("method", "lm", P),
        ("damping", 1.0, P), ("damping_scale", 0.5, P), ("parameters", None, K),
        ("random_state", None, K), ("step_tol", 1e-12, K), ("error_change_tol", 1e-12, K),
        ("stagnation_iterations", 5, K), ("restarts", 0, K), ("max_time", 30.0, K),
    ]  # fmt: skip
    assert shape(solve_pose_ik) == [
        ("robot", empty, P),
        ("target", empty, P),
        ("q0", None, P),
        ("method", "lm", K),
        ("position_weight", 1.0, K),
        ("orientation_weight", 1.0, K),
        ("position_tol", 1e-6, K),
        ("orientation_tol", 1e-6, K),
        ("joint_limits", None, K),
        ("parameters", None, K),
        ("max_iter", None, K),
        ("damping", 1.0, K),
        ("damping_scale", 0.5, K),
        ("random_state", None, K),
        ("step_tol", 1e-12, K),
        ("error_change_tol", 1e-12, K),
        ("stagnation_iterations", 5, K),
        ("restarts", None, K),
        ("max_time", 30.0, K),
    ]  # fmt: skip  (restarts=None: the automatic default of issue 13, was 0)
    assert shape(solve_position_trajectory) == [
        ("robot", empty, P), ("target_positions", empty, P), ("q0", empty, P),
        ("parameters", None, K), ("method", "lm", K), ("joint_limits", None, K), ("tol", 1e-6, K),
        ("max_iter", None, K), ("damping", 1.0, K), ("damping_scale", 0.5, K),
        ("random_state", None, K), ("step_tol", 1e-12, K), ("error_change_tol", 1e-12, K),
        ("stagnation_iterations", 5, K), ("restarts", 0, K), ("max_time", 30.0, K),
        ("progress", False, K),
    ]  # fmt: skip
    assert shape(solve_pose_trajectory)[-3:] == [
        ("restarts", None, K), ("max_time", 30.0, K), ("progress", False, K),
    ]  # fmt: skip
    assert [name for name, _, kind in shape(solve_pose_trajectory) if kind == P] == [
        "robot",
        "target_poses",
        "q0",
    ]


# ---------------------------------------------------------------------- validation (8.2)
@pytest.mark.parametrize(
    "options, keywords",
    [
        ({"method": "gauss"}, ["Unknown method", "'newton', 'lm', or 'ccd'"]),
        ({"method": 3}, ["Unknown method"]),
        ({"max_iter": 0}, ["max_iter"]),
        ({"max_iter": 2.0}, ["max_iter"]),
        ({"max_iter": True}, ["max_iter"]),
        ({"tol": 0.0}, ["tol"]),
        ({"tol": -1e-6}, ["tol"]),
        ({"tol": math.inf}, ["tol"]),
        ({"tol": math.nan}, ["tol"]),
        ({"tol": True}, ["tol"]),
        ({"tol": "1e-6"}, ["tol"]),
        ({"damping": 0.0}, ["damping"]),
        ({"damping": False}, ["damping"]),
        ({"damping_scale": 0.0}, ["damping_scale"]),
        ({"damping_scale": 1.0}, ["damping_scale"]),
        ({"step_tol": -1.0}, ["step_tol"]),
        ({"step_tol": math.inf}, ["step_tol"]),
        ({"error_change_tol": -1e-9}, ["error_change_tol"]),
        ({"error_change_tol": True}, ["error_change_tol"]),
        ({"stagnation_iterations": 0}, ["stagnation_iterations"]),
        ({"stagnation_iterations": 2.0}, ["stagnation_iterations"]),
        ({"stagnation_iterations": True}, ["stagnation_iterations"]),
        ({"restarts": -1}, ["restarts"]),
        ({"random_state": True}, ["random_state"]),
        ({"target_position": [1.0, 2.0]}, ["3-element"]),
        ({"target_position": [[1.0, 2.0, 3.0, 4.0]]}, ["3-element"]),
        ({"target_position": [1.0, math.nan, 0.0]}, ["finite"]),
        ({"target_position": ["a", 1, 2]}, ["target_position"]),
        ({"q0": [0.1]}, ["q0", "2"]),
        ({"q0": [0.1, math.inf]}, ["q0", "2"]),
        ({"q0": [[0.1, 0.2], [0.3, 0.4]]}, ["q0", "2"]),
    ],
)
def test_position_validation_value_errors(arm, options, keywords):
    arguments = {"target_position": TARGET, "q0": [0.1, 0.1]} | options
    with pytest.raises(ValueError) as error:
        solve_position_ik(arm, **arguments)
    for keyword in keywords:
        assert keyword in str(error.value)


def test_option_errors_are_moro_errors_naming_the_option(arm):
    for options, argument in (
        ({"tol": 0.0}, "tol"),
        ({"max_iter": True}, "max_iter"),
        ({"method": "gauss"}, "method"),
        ({"damping_scale": 1.0}, "damping_scale"),
        ({"stagnation_iterations": 2.0}, "stagnation_iterations"),
        ({"restarts": -1}, "restarts"),
        ({"q0": [0.1]}, "q0"),
        ({"target_position": [1.0, math.nan, 0.0]}, "target_position"),
        ({"joint_limits": [(0, 1), (2, 1)]}, "joint_limits[1]"),
        ({"random_state": True}, "random_state"),
    ):
        with pytest.raises(InvalidValueError) as error:
            solve_position_ik(arm, **({"target_position": TARGET, "q0": [0.1, 0.1]} | options))
        assert isinstance(error.value, MoroError) and error.value.argument == argument, options
    with pytest.raises(InvalidValueError) as error:
        solve_pose_ik(arm, np.eye(4), orientation_weight=-1.0)
    assert error.value.argument == "orientation_weight"
    with pytest.raises(InvalidTypeError, match="random_state"):
        solve_position_ik(arm, TARGET, random_state="seed")


def test_negative_seed_is_a_moro_error_not_numpys(arm):
    """Regression: ``random_state=-1`` with a random guess raised NumPy's own ValueError."""
    with pytest.raises(InvalidValueError, match="random_state"):
        solve_position_ik(arm, TARGET, random_state=-1)


def test_options_reach_the_kernels_as_one_frozen_settings_object(arm, monkeypatch):
    from moro._ik.settings import IKSettings, position_settings

    seen = []

    def recorder(name):
        kernel = getattr(ik, name)

        def recording(task, q, box, settings, give_up=False):
            seen.append(settings)
            return kernel(task, q, box, settings, give_up)

        return recording

    monkeypatch.setattr(ik, "levenberg_marquardt", recorder("levenberg_marquardt"))
    monkeypatch.setattr(ik, "newton", recorder("newton"))
    solve_position_ik(
        arm, [3.0, 0.5, 0.0], [0.1, 0.2], tol=1e-8, max_iter=7, damping=2, damping_scale=0.25,
        step_tol=0, stagnation_iterations=3,
    )  # fmt: skip
    solve_pose_ik(
        arm, htmtra(x=1.5), [0.1, 0.2], method=" Newton", position_weight=2, restarts=0
    )  # one attempt (the automatic default would restart on this unreachable target)
    position, pose = seen
    assert isinstance(position, IKSettings) and isinstance(pose, IKSettings)
    assert (
        position.method, position.tolerances, position.weights, position.max_iter,
        position.damping, position.damping_scale, position.step_tol, position.error_change_tol,
        position.stagnation_iterations, position.stagnation_message, position.restarts,
    ) == ("lm", (1e-8,), None, 7, 2.0, 0.25, 0.0, 1e-12, 3, ik.MSG_STAGNATED_ERROR, 0)  # fmt: skip
    assert type(position.damping) is float
    assert (pose.method, pose.weights, pose.tolerances, pose.max_iter) == (
        "newton", (2.0, 1.0), (1e-6, 1e-6), 100,
    )  # fmt: skip
    assert pose.stagnation_message == ik.MSG_STAGNATED_POSE_ERROR
    with pytest.raises(dataclasses.FrozenInstanceError):
        position.damping = 1.0
    ccd = position_settings("ccd", 1e-6, (None, 1.0, 0.5, 0.0, 0.0, 5), 2)
    assert (ccd.max_iter, ccd.restarts) == (500, 2)
    adjusted = ccd.adjusted(damping=0.1, max_iter=5)
    assert (adjusted.damping, adjusted.max_iter, ccd.damping, ccd.max_iter) == (0.1, 5, 1.0, 500)
    assert dataclasses.replace(ccd, damping=0.1, max_iter=5) == adjusted


def test_random_state_types(arm):
    for state in ("seed", 1.5, np.random.RandomState(0)):
        with pytest.raises(TypeError, match="random_state"):
            solve_position_ik(arm, TARGET, random_state=state)
    assert solve_position_ik(arm, TARGET, random_state=np.int64(3)).converged


def test_pose_method_validation(arm):
    target = np.eye(4)
    with pytest.raises(ValueError, match="CCD is position-only"):
        solve_pose_ik(arm, target, method="ccd")
    with pytest.raises(ValueError, match="Unknown method"):
        solve_pose_ik(arm, target, method="bfgs")
    for name in ("position_weight", "orientation_weight", "position_tol", "orientation_tol"):
        for value in (0.0, -1.0, math.inf, True):
            with pytest.raises(ValueError, match=name):
                solve_pose_ik(arm, target, **{name: value})


@pytest.mark.parametrize(
    "target, keyword",
    [
        (np.eye(3), "shape"),
        (np.eye(4)[:3], "shape"),
        (np.diag([1.0, 1.0, 2.0, 1.0]), "homogeneous"),
        (np.diag([1.0, -1.0, 1.0, 1.0]), "homogeneous"),  # reflection, det -1
        (np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0.5, 1]]), "homogeneous"),
        (htmtra(x=symbols("x")), "numerical"),
        (np.where(np.eye(4) == 1, 1.0, np.nan), "finite"),
    ],
)
def test_pose_target_validation(arm, target, keyword):
    with pytest.raises(ValueError, match=keyword):
        solve_pose_ik(arm, target)


def test_missing_parameters_are_named_sorted(arm):
    l1, l2 = symbols("l1 l2")
    symbolic = robots.planar_2r(l2, l1)
    with pytest.raises(ValueError, match="no numerical value") as error:
        solve_position_ik(symbolic, TARGET, [0.1, 0.1])
    assert "l1, l2" in str(error.value) and "parameters" in str(error.value)
    with pytest.raises(ValueError, match="no numerical value for l1"):
        solve_pose_ik(RobotView(symbolic), np.eye(4), [0.1, 0.1], parameters={l2: 1})
    solution = solve_position_ik(symbolic, TARGET, [0.1, 0.1], parameters={l1: 1.0, l2: 1.0})
    assert solution.converged


def test_robot_like_interface_errors(arm):
    class Incomplete:
        dof, qs = 2, arm.qs

    with pytest.raises(TypeError, match="missing: joint_limits, T, J, joint_type, r_o, z"):
        solve_position_ik(Incomplete(), TARGET)
    short = RobotView(arm)
    short.J = arm.J[:5, :]
    with pytest.raises(ValueError, match="6 x dof"):
        solve_position_ik(short, TARGET)
    flat = RobotView(arm)
    flat.T = arm.T[:3, :]
    with pytest.raises(ValueError, match="4x4"):
        solve_pose_ik(flat, np.eye(4))
    weird = RobotView(arm)
    weird.joint_type = lambda i: "x"
    with pytest.raises(ValueError, match="Unsupported joint type"):
        solve_position_ik(weird, TARGET, [0.1, 0.1], method="ccd")
    assert solve_position_ik(weird, TARGET, [0.1, 0.1]).converged  # LM does not need the types


# ------------------------------------------------------------ limits and initial guess (8.3)
def test_bad_joint_limits_name_the_entry(arm):
    for limits, keyword in (
        ([(0, 1), (2, 1)], "joint_limits[1]"),
        ([(0, 1)], "one (lower, upper) pair per joint"),
        ([(0, 1), (0, math.nan)], "joint_limits[1]"),
        ([(0, 1), (0, 1, 2)], "joint_limits[1]"),
        ([("a", 1), (0, 1)], "joint_limits[0]"),
        ([(math.inf, math.inf), (0, 1)], "joint_limits[0]"),
        (3, "joint_limits"),
    ):
        with pytest.raises(
            ValueError, match=keyword.replace("[", r"\[").replace("(", r"\(").replace(")", r"\)")
        ):
            solve_position_ik(arm, TARGET, [0.1, 0.1], joint_limits=limits)


def test_equal_bounds_fix_a_joint_and_q_stays_within_limits(arm):
    limits = [(-0.5, 0.5), (0.7, 0.7)]
    for method in ("lm", "newton", "ccd"):
        solution = solve_position_ik(
            arm, [1.2, 1.0, 0.0], [2.0, 0.1], joint_limits=limits, method=method, max_iter=50
        )
        q = np.array(solution.q)
        assert q[1] == 0.7 and -0.5 <= q[0] <= 0.5


def test_q0_outside_the_limits_is_clipped_first(arm):
    limits = [(-1.0, 1.0), (-math.pi, math.pi)]  # joint 1 spans less than 2 pi: clipped
    target = fk_2r([1.0, 0.1])
    solution = solve_position_ik(arm, target, [5.0, 0.1], joint_limits=limits)
    assert solution.converged and solution.iterations == 0 and solution.q == [1.0, 0.1]
    for method in ("lm", "newton", "ccd"):
        solution = solve_position_ik(
            arm, [3.0, 0.5, 0.0], [5.0, -9.0], joint_limits=limits, method=method, max_iter=30
        )
        assert all(lo <= x <= hi for x, (lo, hi) in zip(solution.q, limits))


def test_random_initial_guess_is_default_rng_uniform(arm):
    guess = np.random.default_rng(42).uniform([-math.pi] * 2, [math.pi] * 2)
    state = np.random.get_state()
    solution = solve_position_ik(arm, fk_2r(guess), random_state=42)
    assert solution.converged and solution.iterations == 0
    np.testing.assert_array_equal(solution.q, guess)
    assert solve_position_ik(arm, fk_2r(guess), random_state=43).iterations > 0  # another guess
    again = [solve_position_ik(arm, [0.3, 1.2, 0.0], random_state=7, max_iter=3) for _ in range(2)]
    assert again[0] == again[1]
    generator = np.random.default_rng(42)
    assert (
        solve_position_ik(arm, fk_2r(guess), random_state=generator).iterations == 0
    )  # used directly
    assert (
        solve_position_ik(arm, fk_2r(guess), random_state=generator).iterations > 0
    )  # ... and advanced
    np.testing.assert_array_equal(np.random.get_state()[1], state[1])  # global RNG untouched


# ---------------------------------------------------------------------- algorithms (8.4)
@pytest.mark.parametrize("method", ["lm", "newton", "ccd"])
def test_planar_2r_converges(arm, method):
    solution = solve_position_ik(arm, TARGET, [0.1, 0.1], method=method)
    assert solution.converged and solution.error < 1e-6 and solution.method == method
    assert solution.message == ik.MSG_CONVERGED
    np.testing.assert_allclose(fk_2r(solution.q), TARGET, atol=1e-6)
    assert solution.residual == pytest.approx(
        list(np.subtract(TARGET, fk_2r(solution.q))), abs=1e-12
    )
    assert solution.error == pytest.approx(np.linalg.norm(solution.residual), rel=1e-12)


@pytest.mark.parametrize("target", [TARGET, [3.0, 0.5, 0.0]])
def test_lm_follows_the_contract_iteration_by_iteration(arm, target):
    total_rejected = 0
    for k in range(1, 13):
        solution = solve_position_ik(arm, target, [0.1, 0.2], max_iter=k, **NO_STAGNATION)
        expected, rejected = reference_lm([0.1, 0.2], np.array(target), solution.iterations)
        np.testing.assert_allclose(solution.q, expected, atol=1e-12)
        if not solution.converged:
            assert solution.iterations == k and solution.message == ik.MSG_MAX_ITER
            total_rejected = rejected
    if target != TARGET:
        assert total_rejected > 0  # rejected steps happened and were counted as iterations


def test_newton_and_ccd_follow_the_contract(arm):
    for k in (1, 2, 3):
        newton = solve_position_ik(
            arm, TARGET, [0.1, 0.2], method="newton", max_iter=k, **NO_STAGNATION
        )
        np.testing.assert_allclose(
            newton.q, reference_newton([0.1, 0.2], np.array(TARGET), newton.iterations), atol=1e-12
        )
        ccd = solve_position_ik(arm, TARGET, [0.1, 0.2], method="ccd", max_iter=k, **NO_STAGNATION)
        np.testing.assert_allclose(
            ccd.q, reference_ccd([0.1, 0.2], TARGET, ccd.iterations), atol=1e-12
        )
        assert ccd.iterations == k


def test_rejected_lm_step_counts_and_keeps_q():
    # x = exp(q) from q = 0 towards 10: the first LM step (lambda = 1) overshoots to exp(4.5).
    arm = line_arm(exp, exp)
    solution = solve_position_ik(arm, [10.0, 0.0, 0.0], [0.0], max_iter=1)
    assert solution.iterations == 1 and solution.q == [0.0] and solution.message == ik.MSG_MAX_ITER
    assert math.exp(4.5) - 10 > 9  # the trial error exceeds the current one: rejected
    second = solve_position_ik(arm, [10.0, 0.0, 0.0], [0.0], max_iter=2)
    assert second.q == pytest.approx([9 * 1 / (1 + 4)])  # lambda doubled: dq = J e / (J^2 + 4)
    assert solve_position_ik(arm, [10.0, 0.0, 0.0], [0.0]).converged


def test_starting_at_a_solution_takes_no_iteration(arm):
    q = [0.4, 0.9]
    for method in ("lm", "newton", "ccd"):
        solution = solve_position_ik(arm, fk_2r(q), q, method=method)
        assert solution.converged and solution.iterations == 0 and solution.q == q
    pose = solve_pose_ik(arm, symbolic_pose(arm, q), q)
    assert pose.converged and pose.iterations == 0


@pytest.mark.parametrize("method", ["lm", "newton", "ccd"])
def test_max_iter_one_on_an_unreachable_target(arm, method):
    solution = solve_position_ik(arm, [3.0, 0.5, 0.0], [0.1, 0.2], method=method, max_iter=1)
    assert (
        not solution.converged and solution.iterations == 1 and solution.message == ik.MSG_MAX_ITER
    )


def test_default_max_iter(arm):
    far = [3.0, 0.5, 0.0]
    assert (
        solve_position_ik(arm, far, [0.1, 0.2], method="newton", **NO_STAGNATION).iterations == 100
    )
    assert solve_position_ik(arm, far, [0.1, 0.2], method="lm", **NO_STAGNATION).iterations == 100
    assert solve_position_ik(arm, far, [0.1, 0.2], method="ccd", **NO_STAGNATION).iterations == 500


# ---------------------------------------------------------------------- stopping rules (8.5)
@pytest.mark.parametrize("method", ["lm", "ccd"])
def test_out_of_reach_target_stagnates(arm, method):
    solution = solve_position_ik(arm, [3.0, 0.5, 0.0], [0.1, 0.2], method=method)
    limit = 100 if method == "lm" else 500
    assert not solution.converged and solution.iterations < limit
    assert "stagnated" in solution.message
    assert abs(solution.q[1]) < 1e-3  # stretched out towards the target


def test_stagnation_counters(arm):
    far = [3.0, 0.5, 0.0]
    steps = solve_position_ik(arm, far, [0.1, 0.2], step_tol=10.0, stagnation_iterations=3)
    assert steps.message == ik.MSG_STAGNATED_STEP and steps.iterations == 3
    errors = solve_position_ik(
        arm, far, [0.1, 0.2], step_tol=0.0, error_change_tol=10.0, stagnation_iterations=4
    )
    assert errors.message == ik.MSG_STAGNATED_ERROR and errors.iterations == 4
    newton = solve_position_ik(
        arm, far, [0.1, 0.2], method="newton", step_tol=10.0, stagnation_iterations=2
    )
    assert newton.message == ik.MSG_STAGNATED_STEP and newton.iterations == 2
    pose = solve_pose_ik(
        arm, symbolic_pose(arm, [0.3, 0.4]), [1.0, -1.0], step_tol=0.0, error_change_tol=10.0,
        restarts=0,
    )  # fmt: skip
    assert pose.message == ik.MSG_STAGNATED_POSE_ERROR and pose.iterations == 5


def test_lm_step_stagnation_with_one_iteration_needs_an_accepted_step():
    arm = line_arm(exp, exp)
    rejected = solve_position_ik(arm, [10.0, 0, 0], [0.0], step_tol=100.0, stagnation_iterations=1)
    assert rejected.iterations == 1 and rejected.message == ik.MSG_STAGNATED_ERROR
    accepted = solve_position_ik(arm, [1.5, 0, 0], [0.0], step_tol=100.0, stagnation_iterations=1)
    assert (
        accepted.iterations == 1
        and accepted.message == ik.MSG_STAGNATED_STEP
        and accepted.q != [0.0]
    )


def test_numerical_failures_are_reported_not_raised():
    q = symbols("q", real=True)
    root = line_arm(lambda q: sqrt(1 - q), lambda q: -1 / (2 * sqrt(1 - q)))
    newton = solve_position_ik(root, [0.0, 0, 0], [0.0], method="newton")
    assert newton.message == ik.MSG_NUMERICAL_FK and newton.q == [0.0] and newton.iterations == 0
    assert newton.residual == pytest.approx([-1.0, 0, 0]) and not newton.converged
    with pytest.raises(ValueError, match="finite"):
        solve_position_ik(root, [0.0, 0, 0], [2.0])
    bad_slope = sympy.Piecewise((sympy.oo, q > 1.5), (0.5, True))
    jacobian = line_arm(lambda q: q, lambda _: bad_slope, limits=[(-100, 100)])
    for method, iterations in (("newton", 1), ("lm", 1)):
        solution = solve_position_ik(jacobian, [10.0, 0, 0], [0.0], method=method)
        assert solution.message == ik.MSG_NUMERICAL_JACOBIAN and solution.iterations == iterations
    huge = line_arm(lambda q: q, lambda _: sympy.Float(1e200))
    update = solve_position_ik(huge, [10.0, 0, 0], [0.0])
    assert (
        update.message == ik.MSG_NUMERICAL_UPDATE and update.q == [0.0] and update.iterations == 0
    )
    sliding = line_arm(lambda q: q, lambda _: 1)
    sliding._axes = [Matrix([1e308, 0, 0])]
    ccd = solve_position_ik(sliding, [10.0, 0, 0], [0.0], method="ccd")
    assert ccd.message == ik.MSG_NUMERICAL_CCD and ccd.q == [0.0] and ccd.iterations == 0


# ---------------------------------------------------------------------- robot-like objects
@pytest.mark.parametrize("method", ["lm", "newton", "ccd"])
def test_robot_like_object_gives_the_robot_results(arm, method):
    robot_solution = solve_position_ik(arm, [0.2, 1.1, 0.0], [2.5, -0.3], method=method)
    view_solution = solve_position_ik(RobotView(arm), [0.2, 1.1, 0.0], [2.5, -0.3], method=method)
    assert (
        view_solution.iterations == robot_solution.iterations
        and view_solution.message == robot_solution.message
    )
    np.testing.assert_allclose(view_solution.q, robot_solution.q, atol=1e-9)


def test_robot_like_pose_ik_and_modified_dh_ccd():
    panda = robots.panda()
    q_star = np.array([0.3, -0.5, 0.2, -2.0, 0.4, 1.6, 0.5])
    target = symbolic_pose(panda, q_star)
    seed = q_star + 0.05
    robot_solution = solve_pose_ik(panda, target, seed)
    view_solution = solve_pose_ik(RobotView(panda), target, seed)
    assert robot_solution.converged and view_solution.converged
    assert view_solution.iterations == robot_solution.iterations
    np.testing.assert_allclose(view_solution.q, robot_solution.q, atol=1e-8)
    ccd = solve_position_ik(
        panda, target[:3, 3], seed + 0.2, method="ccd"
    )  # joint axes of modified DH
    assert ccd.converged and ccd.error < 1e-6


@pytest.mark.parametrize("make", [robots.puma560, robots.panda], ids=["standard", "modified"])
def test_ccd_joint_axes_are_the_symbolic_ones(make):
    from moro._numeric.resolver import numeric_model

    robot = make()
    q = np.linspace(-0.8, 0.9, robot.dof)
    model = numeric_model(robot, None)
    values = dict(zip(robot.qs, q))
    for j in range(1, robot.dof + 1):
        axis, origin = model.joint_axis_and_origin(q, j)
        expected_axis = np.array(robot.joint_axis(j).subs(values).evalf(), dtype=float).ravel()
        expected_origin = np.array(robot.joint_origin(j).subs(values).evalf(), dtype=float).ravel()
        np.testing.assert_allclose(axis, expected_axis, atol=1e-12)
        np.testing.assert_allclose(
            np.cross(origin - expected_origin, axis), 0, atol=1e-12
        )  # same line


def test_prismatic_ccd_slides_along_the_axis():
    stanford = robots.stanford()
    q_star = [0.3, -0.4, 0.8, 0.1, 0.2, 0.3]
    target = symbolic_pose(stanford, q_star)[:3, 3]
    solution = solve_position_ik(stanford, target, [0.25, -0.35, 0.5, 0.1, 0.2, 0.3], method="ccd")
    assert solution.converged and 0.3048 <= solution.q[2] <= 1.27
    view = solve_position_ik(
        RobotView(stanford), target, [0.25, -0.35, 0.5, 0.1, 0.2, 0.3], method="ccd"
    )
    np.testing.assert_allclose(view.q, solution.q, atol=1e-8)


# ---------------------------------------------------------------------- pose IK
def _check_pose_solution(robot, solution, target):
    assert (
        solution.converged
        and solution.position_error <= 1e-6
        and solution.orientation_error <= 1e-6
    )
    achieved = symbolic_pose(robot, solution.q)
    R_error = target[:3, :3] @ achieved[:3, :3].T
    np.testing.assert_allclose(
        solution.orientation_residual, Rotation.from_matrix(R_error).as_rotvec(), atol=1e-12
    )
    np.testing.assert_allclose(
        solution.orientation_residual,
        np.array(rot2rotvec(Matrix(R_error)), dtype=float).ravel(),
        atol=1e-9,
    )
    np.testing.assert_allclose(
        solution.position_residual, target[:3, 3] - achieved[:3, 3], atol=1e-12
    )
    assert isinstance(solution.target_pose, sympy.MatrixBase) and isinstance(
        solution.achieved_pose, sympy.MatrixBase
    )
    np.testing.assert_allclose(np.array(solution.achieved_pose, dtype=float), achieved, atol=1e-12)
    np.testing.assert_array_equal(np.array(solution.target_pose, dtype=float), target)


@pytest.mark.parametrize(
    "make, q_star",
    [
        (
            lambda: Robot(
                (0, pi / 2, 0.3, symbols("a1")),
                (0.4, 0, 0, symbols("a2")),
                (0.3, 0, 0, symbols("a3")),
            ),
            [0.3, -0.6, 1.1],
        ),
        (robots.puma560, [0.2, 0.5, -0.7, 0.4, 0.9, -0.3]),
        (robots.ur5, [0.2, -1.2, 1.4, -0.6, 1.1, 0.4]),
        (robots.panda, [0.3, -0.5, 0.2, -2.0, 0.4, 1.6, 0.5]),
    ],
    ids=["3R", "puma560", "ur5", "panda"],
)
@pytest.mark.parametrize("method", ["lm", "newton"])
def test_pose_round_trip(make, q_star, method):
    robot = make()
    target = symbolic_pose(robot, q_star)
    seed = np.array(q_star) + np.random.default_rng(0).normal(scale=0.1, size=len(q_star))
    solution = solve_pose_ik(robot, target, seed, method=method)
    _check_pose_solution(robot, solution, target)
    assert solution.method == method and solution.message == ik.MSG_CONVERGED


def test_pose_weights_change_steps_not_the_convergence_test():
    ur5 = robots.ur5()
    q_star = [0.2, -1.2, 1.4, -0.6, 1.1, 0.4]
    target = symbolic_pose(ur5, q_star)
    # restarts=0: the plain iteration (the automatic default starts at the closed form)
    plain = solve_pose_ik(ur5, target, np.add(q_star, 0.2), max_iter=3, restarts=0, **NO_STAGNATION)
    weighted = solve_pose_ik(
        ur5,
        target,
        np.add(q_star, 0.2),
        position_weight=5.0,
        orientation_weight=0.5,
        max_iter=3,
        restarts=0,
        **NO_STAGNATION,
    )
    assert not np.allclose(plain.q, weighted.q)
    full = solve_pose_ik(
        ur5, target, np.add(q_star, 0.2), position_weight=5.0, orientation_weight=0.5
    )
    _check_pose_solution(ur5, full, target)


def test_pose_lm_matches_a_world_frame_reference():
    """The solver's tool-frame residual gives the LM steps of the contract's world-frame one."""
    ur5 = robots.ur5()
    q_star = np.array([0.2, -1.2, 1.4, -0.6, 1.1, 0.4])
    target = symbolic_pose(ur5, q_star)
    jacobian = sympy.lambdify([ur5.qs], ur5.J, "numpy")
    weights = np.array([2.0] * 3 + [0.5] * 3)

    def residual(q):
        T = symbolic_pose(ur5, q)
        e_o = Rotation.from_matrix(target[:3, :3] @ T[:3, :3].T).as_rotvec()
        return weights * np.concatenate([target[:3, 3] - T[:3, 3], e_o])

    q, lam = q_star + 0.3, 1.0
    r = residual(q)
    for k in range(1, 5):
        J = weights[:, None] * np.array(jacobian(q), dtype=float)
        trial = q + np.linalg.solve(J.T @ J + lam**2 * np.eye(6), J.T @ r)
        trial_r = residual(trial)
        if np.linalg.norm(trial_r) < np.linalg.norm(r):
            q, r, lam = trial, trial_r, lam * 0.5
        else:
            lam /= 0.5
        solution = solve_pose_ik(
            ur5,
            target,
            q_star + 0.3,
            restarts=0,
            position_weight=2.0,
            orientation_weight=0.5,
            max_iter=k,
            **NO_STAGNATION,
        )
        np.testing.assert_allclose(solution.q, q, atol=1e-9)


def test_base_and_tool_are_honoured():
    a1, a2, a3 = symbols("a1:4")
    base = htmtra(0.5, -0.2, 0.3) * htmrot(pi / 3, "z")
    tool = htmtra(z=0.15) * htmrot(pi / 2, "x")
    robot = Robot((0, pi / 2, 0.3, a1), (0.4, 0, 0, a2), (0.3, 0, 0, a3), base=base, tool=tool)
    q_star = [0.5, -0.3, 0.9]
    target = symbolic_pose(robot, q_star)  # robot.T includes base and tool
    solution = solve_pose_ik(robot, target, [0.4, -0.2, 1.0])
    _check_pose_solution(robot, solution, target)
    position = solve_position_ik(robot, target[:3, 3], [0.4, -0.2, 1.0])
    assert position.converged
    np.testing.assert_allclose(symbolic_pose(robot, position.q)[:3, 3], target[:3, 3], atol=1e-6)
    view = solve_pose_ik(RobotView(robot), target, [0.4, -0.2, 1.0])
    np.testing.assert_allclose(view.q, solution.q, atol=1e-9)


# ---------------------------------------------------------------------- beyond the old contract
def test_wrap_around_reaches_a_target_across_the_seam(arm):
    target = fk_2r([-3.0, 0.4])  # reachable from q1 = 3.0 by turning through +pi
    for method in ("lm", "newton", "ccd"):
        solution = solve_position_ik(arm, target, [3.0, 0.4], method=method)
        assert solution.converged, method
        assert -math.pi <= solution.q[0] <= math.pi and solution.q[0] == pytest.approx(
            -3.0, abs=1e-5
        )
    wrapped = solve_position_ik(arm, fk_2r([0.3, 0.5]), [0.3 + 2 * math.pi, 0.5 - 4 * math.pi])
    assert wrapped.iterations == 0 and wrapped.q == pytest.approx([0.3, 0.5], abs=1e-12)


def test_joint_box_wrap_rule():
    from moro._ik.solvers import JointBox

    box = JointBox(
        np.array([-1.0, -math.pi, 0.0, 0.0]),
        np.array([1.0, math.pi, 10.0, 1.0]),
        ["r", "r", "r", "p"],
    )
    for q in (
        [0.5, 3.5, -0.5, 2.0],
        [1.5, -3.5, 10.5, -1.0],
        [-7.0, 20.0, 30.0, 0.5],
        [6.0, 1.0, -13.0, 1.0],
    ):
        expected = np.concatenate(
            [
                project(q[:3], [(-1, 1), (-math.pi, math.pi), (0, 10)]),
                project(q[3:], [(0, 1)], revolute=False),
            ]
        )
        np.testing.assert_allclose(box.project(np.array(q, dtype=float)), expected, atol=1e-12)
        single = np.array(q, dtype=float)
        for i in range(4):
            box.project_joint(single, i, q[i])
        np.testing.assert_allclose(single, expected, atol=1e-12)


def test_unbounded_joint(arm):
    limits = [(-math.inf, math.inf), (-math.pi, math.pi)]
    solution = solve_position_ik(arm, fk_2r([5.0, 0.7]), [4.8, 0.6], joint_limits=limits)
    assert solution.converged and solution.q[0] == pytest.approx(
        5.0, abs=1e-5
    )  # no wrapping needed
    guess = np.random.default_rng(5).uniform([-math.pi, -math.pi], [math.pi, math.pi])
    drawn = solve_position_ik(arm, fk_2r(guess), joint_limits=limits, random_state=5)
    assert drawn.iterations == 0 and drawn.q == pytest.approx(list(guess), abs=0)
    half = [(0.0, math.inf), (-math.pi, math.inf)]
    guess = np.random.default_rng(6).uniform([0.0, -math.pi], [2 * math.pi, math.pi])
    assert solve_position_ik(
        arm, fk_2r(guess), joint_limits=half, random_state=6
    ).q == pytest.approx(list(guess), abs=0)


def _failing_puma_case():
    """A Puma 560 pose target (FK of random joint values) and a q0 the plain solve fails from."""
    puma = robots.puma560()
    rng = np.random.default_rng(3)
    lower, upper = np.array(puma.numeric().joint_limits).T
    target = symbolic_pose(puma, rng.uniform(lower, upper))
    for _ in range(20):
        q0 = rng.uniform(lower, upper)
        if not solve_pose_ik(puma, target, q0, restarts=0).converged:
            return puma, target, q0, lower, upper
    pytest.fail("no failing start found")


def _recorded_solve(monkeypatch, robot, target, q0, **options):
    """Solve with every kernel run recorded: (kernel name, start q, settings, give_up, attempt)."""
    from moro._ik import solvers as _ik_solvers

    runs = []

    def recorder(name):
        kernel = getattr(_ik_solvers, name)

        def recording(task, q, box, settings, give_up=False):
            attempt = kernel(task, q, box, settings, give_up)
            runs.append((name, q.copy(), settings, give_up, attempt))
            return attempt

        return recording

    monkeypatch.setattr(ik, "levenberg_marquardt", recorder("levenberg_marquardt"))
    monkeypatch.setattr(ik, "newton", recorder("newton"))
    solution = solve_pose_ik(robot, target, q0, **options)
    monkeypatch.undo()
    return solution, runs


def test_restarts_follow_the_documented_policy(monkeypatch):
    from moro._ik import restarts as policy
    from moro._ik import solvers as _ik_solvers

    # a case found by search whose solve runs every branch: restart 1, a polish, probes
    puma = robots.puma560()
    lower, upper = np.array(puma.numeric().joint_limits).T
    q_star = [-2.6993857674648276, -0.9724184821001335, 1.7024095760020659, -3.1226507097231173,
              0.6619077418984045, -2.327027146582834]  # fmt: skip
    q0 = np.array([-2.426242586295748, -1.1807668355975158, 0.8384581384053189,
                   0.015378112529818466, 0.17115062061186315, -0.4348767768867745])  # fmt: skip
    target = puma.numeric().fk(np.array(q_star))
    state = np.random.get_state()
    solution, runs = _recorded_solve(monkeypatch, puma, target, q0, restarts=10, random_state=15)
    _check_pose_solution(puma, solution, target)
    kinds = [(run[0], run[2].max_iter) for run in runs]
    assert ("newton", policy.POLISH_ITERATIONS) in kinds
    assert kinds.count(("levenberg_marquardt", policy.PROBE_ITERATIONS)) >= policy.PROBES
    assert solution.iterations == sum(run[4].iterations for run in runs)  # counts every run
    again = solve_pose_ik(puma, target, q0, restarts=10, random_state=15)
    assert again == solve_pose_ik(puma, target, q0, restarts=10, random_state=15)  # reproducible
    # unrecorded, LM runs compiled (when the machine has a C compiler): the same steps, the
    # same q to rounding
    assert (again.iterations, again.converged) == (solution.iterations, solution.converged)
    np.testing.assert_allclose(again.q, solution.q, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(np.random.get_state()[1], state[1])

    # Replay the policy against the recorded runs, drawing the guesses from the same seed.
    position = sympy.lambdify([puma.qs], puma.T[:3, 3], "numpy")  # independent of Pinocchio

    def nearest(guesses, count):
        distances = [np.linalg.norm(np.ravel(position(g)) - target[:3, 3]) for g in guesses]
        return [guesses[k] for k in np.argsort(distances, kind="stable")[:count]]

    generator = np.random.default_rng(15)

    def draw(count):
        return [generator.uniform(lower, upper) for _ in range(count)]

    name, start, settings, give_up, first = runs[0]
    assert name == "levenberg_marquardt" and settings.damping == 1.0 and give_up
    np.testing.assert_array_equal(start, q0)
    k, restart, last, polishes = 1, 1, first, 0
    while k < len(runs):
        name, start, settings, give_up, attempt = runs[k]
        assert np.all((lower <= start) & (start <= upper))
        if last is not None and last.error < policy.POLISH_BELOW and polishes < 2:
            assert name == "newton" and settings.max_iter == policy.POLISH_ITERATIONS
            assert not give_up
            np.testing.assert_array_equal(start, last.q)  # polishes where the attempt ended
            polishes, last, k = polishes + 1, None, k + 1
        elif restart == 1:
            assert name == "levenberg_marquardt" and settings.damping == pytest.approx(0.1)
            assert give_up == (restart < 10)
            np.testing.assert_array_equal(start, nearest(draw(5), 1)[0])
            last, k = attempt, k + 1
        else:
            seeds = nearest(draw(policy.PROBE_GUESSES), policy.PROBES)
            probes = runs[k : k + policy.PROBES]
            for seed, (name, start, settings, give_up, probe) in zip(seeds, probes):
                assert name == "levenberg_marquardt" and not give_up
                assert settings.max_iter == policy.PROBE_ITERATIONS
                np.testing.assert_array_equal(start, seed)
                if probe.converged:
                    assert k + policy.PROBES - 1 >= len(runs) - 1
            k += len(probes)
            if k < len(runs):
                best_probe = min((run[4] for run in probes), key=lambda a: a.error)
                name, start, settings, give_up, last = runs[k]
                np.testing.assert_array_equal(start, best_probe.q)  # continues the best probe
                assert settings.max_iter == 100 and settings.damping == pytest.approx(0.1)
                assert give_up == (restart < 10)
                k += 1
        restart += 1
    assert restart - 1 <= 10
    assert all(run[4].iterations <= _ik_solvers.GIVE_UP_ITERATIONS for run in runs if run[3])


def test_restarts_help_and_zero_restarts_is_the_plain_solve(monkeypatch):
    puma, target, q0, _, _ = _failing_puma_case()
    plain = solve_pose_ik(puma, target, q0, restarts=0)
    assert not plain.converged and solve_pose_ik(puma, target, q0).converged  # the closed form
    _, runs = _recorded_solve(monkeypatch, puma, target, q0, restarts=0)
    assert [(run[0], run[3]) for run in runs] == [("levenberg_marquardt", False)]
    for method in ("lm", "newton"):
        assert solve_pose_ik(puma, target, q0, method=method, restarts=10, random_state=2).converged
    position = solve_position_ik(
        puma, target[:3, 3], q0, method="ccd", restarts=3, random_state=2, max_iter=50
    )
    assert position.converged and np.all(np.isfinite(position.q))


def test_attempts_before_a_restart_give_up_early():
    from moro._ik.settings import pose_settings
    from moro._ik.solvers import GIVE_UP_FACTOR, GIVE_UP_ITERATIONS, GIVE_UP_WINDOW, _StopRules

    settings = pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), (None, 1.0, 0.5, 0.0, 1e-12, 5), 0)
    assert settings.stagnation_message == ik.MSG_STAGNATED_POSE_ERROR
    assert (GIVE_UP_WINDOW, GIVE_UP_FACTOR, GIVE_UP_ITERATIONS) == (4, 1.5, 40)

    def stops(errors, give_up=True):
        rules, best = _StopRules(settings, True, give_up, errors[0]), errors[0]
        for k, error in enumerate(errors[1:], start=1):
            improvement, best = best - min(best, error), min(best, error)
            stop = rules.check(k, 1.0, improvement, True, best)
            if stop is not None:
                return k, stop
        return None

    halving = [2.0**-k for k in range(60)]
    assert stops(halving[:39]) is None  # fast progress goes on ...
    assert stops(halving) == (40, ik.MSG_STAGNATED_POSE_ERROR)  # ... up to 40 iterations
    slow = [1.0 / 1.1**k for k in range(60)]  # 1.1**4 < 1.5: too slow
    assert stops(slow) == (4, ik.MSG_STAGNATED_POSE_ERROR)
    assert stops(slow, give_up=False) is None  # the plain rules only count stagnation
    window = [1.0, 0.5, 0.4, 0.35, 0.3, 0.25, 0.24, 0.23, 0.22]  # 0.22 * 1.5 > 0.3, 4 back
    assert stops(window) == (8, ik.MSG_STAGNATED_POSE_ERROR)


# ---------------------------------------------------------------------- 1-joint robots
ONE_JOINT_ROBOTS = {
    "revolute": lambda: Robot((1, 0, 0, q1, "r")),
    "prismatic": lambda: Robot((0, sympy.pi / 2, q1, 0.3, "p")),
}


@pytest.mark.parametrize("kind", ONE_JOINT_ROBOTS)
@pytest.mark.parametrize("method", ["lm", "newton", "ccd"])
@pytest.mark.parametrize("restarts", [0, 3])
def test_one_joint_position_ik(kind, method, restarts):
    """Regression (hostile inputs A1): on a 1-joint robot the kernels failed on the single
    Jacobian column (``'numpy.float64' object has no attribute 'dot'``)."""
    robot = ONE_JOINT_ROBOTS[kind]()
    q_star = [0.7]
    target = symbolic_pose(robot, q_star)[:3, 3]
    solution = solve_position_ik(robot, target, [0.1], method=method, restarts=restarts)
    assert solution.converged and solution.error < 1e-6 and len(solution.q) == 1
    np.testing.assert_allclose(symbolic_pose(robot, solution.q)[:3, 3], target, atol=1e-6)
    away = solve_position_ik(robot, [5.0, 5.0, 5.0], [0.1], method=method, restarts=restarts)
    assert not away.converged and away.message in SOLVER_MESSAGES and away.error > 1.0


@pytest.mark.parametrize("kind", ONE_JOINT_ROBOTS)
@pytest.mark.parametrize("method", ["lm", "newton"])
@pytest.mark.parametrize("restarts", [0, 3])
def test_one_joint_pose_ik(kind, method, restarts):
    """Regression (hostile inputs A1): pose IK on a 1-joint robot raised ``IndexError`` (Newton)
    or ``AttributeError`` (LM); an unreachable pose is a non-converged result."""
    robot = ONE_JOINT_ROBOTS[kind]()
    target = symbolic_pose(robot, [0.7])
    solution = solve_pose_ik(robot, target, [0.1], method=method, restarts=restarts)
    _check_pose_solution(robot, solution, target)
    np.testing.assert_allclose(solution.q, [0.7], atol=1e-6)
    unreachable = htmtra(x=3.0, y=3.0, z=3.0)
    away = solve_pose_ik(robot, unreachable, [0.1], method=method, restarts=restarts)
    assert not away.converged and away.message in SOLVER_MESSAGES
    assert away.position_error > 1.0 and len(away.q) == 1


# ---------------------------------------------------------------------- budgets
@pytest.mark.parametrize("value", [0, -1.0, math.inf, math.nan, True, "1"])
def test_max_time_is_checked(arm, value):
    for solve, target in ((solve_position_ik, TARGET), (solve_pose_ik, htmtra(x=1.5))):
        with pytest.raises(InvalidValueError, match="max_time") as error:
            solve(arm, target, [0.1, 0.2], max_time=value)
        assert error.value.argument == "max_time"


def test_max_time_none_is_no_limit_and_the_default_is_in_the_settings(arm, monkeypatch):
    from moro._ik.settings import DEFAULT_MAX_TIME

    seen = []
    kernel = ik.levenberg_marquardt

    def recording(task, q, box, settings, give_up=False):
        seen.append(settings)
        return kernel(task, q, box, settings, give_up)

    monkeypatch.setattr(ik, "levenberg_marquardt", recording)
    assert DEFAULT_MAX_TIME == 30.0
    plain = solve_position_ik(arm, TARGET, [0.1, 0.1])
    assert solve_position_ik(arm, TARGET, [0.1, 0.1], max_time=None) == plain
    solve_pose_ik(arm, htmtra(x=1.5), [0.1, 0.2], max_time=2, restarts=0)
    assert [s.max_time for s in seen] == [30.0, None, 2.0]
    assert seen[1].deadline is None and seen[0].deadline is not None


@pytest.mark.parametrize("method", ["lm", "newton", "ccd"])
def test_an_attempt_stops_when_the_time_budget_runs_out(arm, method):
    """A tiny budget stops after the first iteration, not converged, with the best q so far."""
    options = {"max_iter": 10**6, "stagnation_iterations": 10**6, "method": method}
    solution = solve_position_ik(arm, [3.0, 0.5, 0.0], [0.1, 0.2], max_time=1e-9, **options)
    assert not solution.converged and solution.message == ik.MSG_TIME_BUDGET
    assert solution.iterations == 1
    pose = solve_pose_ik(arm, htmtra(x=3.0), [0.1, 0.2], max_time=1e-9, restarts=5, max_iter=10**6)
    assert not pose.converged and pose.message == ik.MSG_TIME_BUDGET and pose.iterations == 1


def test_restarts_stop_when_the_time_budget_runs_out(monkeypatch):
    """The restart loop checks the budget before each restart and keeps the best attempt."""
    import time

    from moro._ik import restarts as policy

    puma, target, q0, _, _ = _failing_puma_case()
    calls = []

    def clock():  # the real time for the deadline, then far past it
        calls.append(None)
        return time.monotonic() + (0.0 if len(calls) == 1 else 1e3)

    monkeypatch.setattr(policy, "time", type("Clock", (), {"monotonic": staticmethod(clock)}))
    solution, runs = _recorded_solve(monkeypatch, puma, target, q0, restarts=10, max_time=100.0)
    assert not solution.converged and solution.message == ik.MSG_TIME_BUDGET
    ((name, _, settings, give_up, first),) = runs  # the first attempt only: no restart ran
    assert name == "levenberg_marquardt" and give_up and first.message != ik.MSG_TIME_BUDGET
    assert settings.max_time == 100.0 and settings.deadline is not None
    assert solution.q == first.q.tolist() and solution.iterations == first.iterations


def test_unreachable_target_stops_restarting_early(arm, monkeypatch):
    """Hostile inputs: ``restarts=10**6`` on an unreachable target ran for about 30 minutes;
    now the unreachable rule ends it within a few hundred kernel runs (counted, not timed)."""
    runs = []
    for name in ("levenberg_marquardt", "newton", "cyclic_coordinate_descent"):
        kernel = getattr(ik, name)

        def counted(*args, kernel=kernel, **options):
            runs.append(None)
            return kernel(*args, **options)

        monkeypatch.setattr(ik, name, counted)
    most = 2_000  # kernel runs (a restart runs up to 4 with its probes): not 10**6 restarts
    for method in ("lm", "newton", "ccd"):
        runs.clear()
        solution = solve_position_ik(arm, [5, 0, 0], restarts=10**6, method=method)
        assert 1 < len(runs) <= most, (method, len(runs))
        assert not solution.converged and solution.message == ik.MSG_UNREACHABLE
        assert 3.0 <= solution.error < 3.2  # 3 m beyond the reach of the stretched arm
    runs.clear()
    pose = solve_pose_ik(arm, htmtra(x=5.0), restarts=10**6, random_state=1)
    assert 1 < len(runs) <= most, len(runs)
    assert not pose.converged and pose.message == ik.MSG_UNREACHABLE
    assert pose.position_error == pytest.approx(3.0, abs=1e-3)


def test_the_unreachable_rule():
    from moro._ik import restarts as policy
    from moro._ik.settings import position_settings
    from moro._ik.solvers import Attempt

    assert (policy.UNREACHABLE_WINDOW, policy.UNREACHABLE_LONG_WINDOW) == (16, 64)
    assert (policy.UNREACHABLE_RTOL, policy.UNREACHABLE_NEAR, policy.UNREACHABLE_REPEATS) == (
        1e-3, 1e-2, 4,
    )  # fmt: skip
    settings = position_settings("lm", 1e-6, (None, 1.0, 0.5, 0.0, 0.0, 5), 10**6)

    def stops_after(best_errors, endings):
        run = policy._Run(None, None, None, settings)
        for restart, (best, ending) in enumerate(zip(best_errors, endings), start=1):
            run.best, run.latest = Attempt(np.zeros(2), False, 1, "", best), ending
            if run.stalled():
                return restart
        return None

    n = 200
    assert stops_after([3.0] * n, [3.01] * n) == 17  # the same lowest error, found again
    assert stops_after([3.0] * n, [3.01, 9.0, 9.0, 9.0] * 50) == 17  # 4 of 16 near it
    assert stops_after([3.0] * n, ([3.01] + [9.0] * 5) * 40) == 65  # 3 of 16: the long window
    assert stops_after([3.0] * n, [math.inf] * n) == 65
    creeping = [3.0 * (1 - 2e-3) ** k for k in range(n)]  # still improving: keep restarting
    assert stops_after(creeping, creeping) is None
    assert stops_after([0.0] * n, [0.0] * n) is None  # (a zero error has converged)


def test_trajectories_pass_max_time_per_point(arm, monkeypatch):
    calls = []

    def fake(robot, target_position, q0=None, **options):
        calls.append(options)
        return IKSolution(list(q0), True, 1, 0.0, message=ik.MSG_CONVERGED)

    monkeypatch.setattr(ik, "solve_position_ik", fake)
    solve_position_trajectory(arm, [TARGET, TARGET], [0.1, 0.1], max_time=0.5)
    assert [options["max_time"] for options in calls] == [0.5, 0.5]
    solve_position_trajectory(arm, [TARGET], [0.1, 0.1])
    assert "max_time" not in calls[-1]  # the default is not passed on
    monkeypatch.undo()
    poses = [htmtra(x=3.0)] * 2
    failed = solve_pose_trajectory(arm, poses, [0.1, 0.2], max_time=1e-9, max_iter=10**6)
    assert failed.failed_index == 0 and failed.solutions[0].message == ik.MSG_TIME_BUDGET


# ---------------------------------------------------------------------- result classes (8.7)
def test_ik_solution_fields_invariants_and_repr():
    fields = dataclasses.fields(IKSolution)
    assert [f.name for f in fields] == [
        "q",
        "converged",
        "iterations",
        "error",
        "method",
        "residual",
        "message",
    ]
    assert [f.default for f in fields[4:]] == ["lm", None, ""]
    solution = IKSolution(np.array([0.1, 0.2]), True, 7, 1.29e-08)
    assert solution.q == [0.1, 0.2] and isinstance(solution.q, list)
    assert (
        repr(solution) == "IKSolution(q=[0.1, 0.2], Converged, method=lm, iters=7, error=1.29e-08)"
    )
    assert IKSolution(0.5, False, 0, math.inf).q == [0.5]
    failed = IKSolution([1, 2], False, 3, 2.5, method="ccd", residual=(1, 2, 1))
    assert (
        repr(failed)
        == "IKSolution(q=[1.0, 2.0], Did not converge, method=ccd, iters=3, error=2.50e+00)"
    )
    assert failed.residual == [1.0, 2.0, 1.0]
    for arguments in (
        {"q": [0.1], "converged": True, "iterations": 1, "error": math.inf},
        {"q": [math.nan], "converged": True, "iterations": 1, "error": 0.0},
        {"q": [0.1], "converged": False, "iterations": -1, "error": 0.0},
        {"q": [0.1], "converged": False, "iterations": 1.0, "error": 0.0},
        {"q": [0.1], "converged": "yes", "iterations": 1, "error": 0.0},
        {"q": [0.1], "converged": False, "iterations": 1, "error": -1.0},
        {"q": [0.1], "converged": False, "iterations": 1, "error": math.nan},
        {"q": [0.1], "converged": False, "iterations": 1, "error": 0.0, "residual": [1, 2]},
        {
            "q": [0.1],
            "converged": False,
            "iterations": 1,
            "error": 0.0,
            "residual": [1, 2, math.inf],
        },
        {"q": [0.1], "converged": False, "iterations": 1, "error": 0.0, "method": "bfgs"},
        {"q": [0.1], "converged": False, "iterations": 1, "error": 0.0, "message": None},
    ):
        with pytest.raises(ValueError):
            IKSolution(**arguments)


def test_pose_solution_fields_invariants_and_repr():
    names = [f.name for f in dataclasses.fields(PoseIKSolution)]
    assert names == [
        "q", "converged", "iterations", "position_error", "orientation_error", "method",
        "position_residual", "orientation_residual", "target_pose", "achieved_pose", "message",
    ]  # fmt: skip
    bare = PoseIKSolution([0.1], False, 0, 1.0, 2.0)
    assert (
        bare.method,
        bare.position_residual,
        bare.orientation_residual,
        bare.target_pose,
        bare.achieved_pose,
        bare.message,
    ) == ("lm", None, None, None, None, "")
    pose = symbolic_pose(robots.planar_2r(), [0.1, 0.2])
    good = {
        "q": [0.1, 0.2], "converged": True, "iterations": 4, "position_error": 5.0,
        "orientation_error": 0.0, "position_residual": [3, 4, 0], "orientation_residual": [0, 0, 0],
        "target_pose": pose, "achieved_pose": Matrix(pose),
    }  # fmt: skip
    solution = PoseIKSolution(**good)
    assert (
        repr(solution) == "PoseIKSolution(q=[0.1, 0.2], Converged, method=lm, iters=4, "
        "position_error=5.00e+00, orientation_error=0.00e+00)"
    )
    assert isinstance(solution.target_pose, sympy.MatrixBase) and solution.target_pose.shape == (
        4,
        4,
    )
    assert not solution.target_pose.free_symbols
    np.testing.assert_allclose(np.array(solution.achieved_pose, dtype=float), pose)
    for change in (
        {"method": "ccd"},
        {"iterations": -1},
        {"position_error": -1.0, "position_residual": None, "converged": False},
        {"position_error": 4.0},  # not the norm of the residual
        {"orientation_residual": [0, 0]},
        {"target_pose": np.diag([1.0, 1.0, 2.0, 1.0])},
        {"achieved_pose": np.eye(3)},
        {"target_pose": None},
        {"orientation_residual": None, "orientation_error": 0.0},
    ):
        with pytest.raises(ValueError):
            PoseIKSolution(**(good | change))


def test_trajectory_solution_invariants_properties_and_repr():
    ok = IKSolution([0.1, 0.2], True, 3, 1e-9)
    bad = IKSolution([0.3, 0.4], False, 100, 0.5)
    result = IKTrajectorySolution([ok, ok], True)
    assert [f.name for f in dataclasses.fields(IKTrajectorySolution)] == [
        "solutions",
        "converged",
        "failed_index",
        "message",
    ]
    assert repr(result) == "IKTrajectorySolution(points=2, status=Converged, failed_index=None)"
    qs = result.qs
    qs[0][0] = 99.0
    assert (
        result.solutions[0].q == [0.1, 0.2]
        and result.errors == [1e-9, 1e-9]
        and result.iterations == [3, 3]
    )
    failed = IKTrajectorySolution([ok, bad], False, failed_index=1)
    assert repr(failed) == "IKTrajectorySolution(points=2, status=Did not converge, failed_index=1)"
    for solutions in ([], "abc", [ok, "x"], [PoseIKSolution([0.1], False, 0, 1.0, 1.0)]):
        with pytest.raises(TypeError):
            IKTrajectorySolution(solutions, False, 0)
    for arguments in (
        ([ok, bad], True, None),
        ([ok, ok], True, 1),
        ([ok, bad], False, 0),
        ([bad, bad], False, 1),
        ([ok, ok], False, 1),
        ([ok, bad], False, None),
    ):
        with pytest.raises(ValueError):
            IKTrajectorySolution(*arguments)


# ---------------------------------------------------------------------- trajectories (8.8)
def test_position_trajectory_seeds_sequentially(arm):
    targets = [fk_2r([0.1 * k, 0.5 + 0.05 * k]) for k in range(5)]
    result = solve_position_trajectory(arm, np.array(targets), [0.0, 0.5])
    assert (
        isinstance(result, IKTrajectorySolution)
        and result.converged
        and result.failed_index is None
    )
    assert result.message == ik.MSG_TRAJECTORY_CONVERGED and len(result.solutions) == 5
    for q, target in zip(result.qs, targets):
        np.testing.assert_allclose(fk_2r(q), target, atol=1e-6)
    chained = solve_position_ik(arm, targets[1], result.qs[0])
    assert chained.q == result.qs[1]  # point 1 was seeded by point 0's solution


def test_position_trajectory_stops_at_the_first_failure(arm):
    targets = [TARGET, [3.0, 0.0, 0.0], TARGET]
    result = solve_position_trajectory(arm, targets, [0.1, 0.1])
    assert not result.converged and result.failed_index == 1 and len(result.solutions) == 2
    assert result.message == ik.MSG_TRAJECTORY_FAILED.format(
        index=1, reason=result.solutions[1].message
    )


def test_position_trajectory_honours_a_monkeypatched_solver(arm, monkeypatch):
    calls = []

    def fake(robot, target_position, q0=None, **options):
        calls.append((list(target_position), list(q0), options))
        return IKSolution(np.asarray(q0) + 1.0, True, 1, 0.0, message=ik.MSG_CONVERGED)

    monkeypatch.setattr(ik, "solve_position_ik", fake)
    result = solve_position_trajectory(
        arm, [[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0.0, 0.0], tol=1e-4, method="ccd"
    )
    assert [q0 for _, q0, _ in calls] == [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]
    assert result.qs[-1] == [3.0, 3.0]
    assert calls[0][2] == {
        "parameters": None, "method": "ccd", "joint_limits": None, "tol": 1e-4, "max_iter": None,
        "damping": 1.0, "damping_scale": 0.5, "random_state": None, "step_tol": 1e-12,
        "error_change_tol": 1e-12, "stagnation_iterations": 5,
    }  # fmt: skip


def test_position_trajectory_validation(arm):
    with pytest.raises(ValueError, match="not a single 3-element vector"):
        solve_position_trajectory(arm, [1.5, 0.5, 0.0], [0.1, 0.1])
    with pytest.raises(ValueError, match="not a single 3-element vector"):
        solve_position_trajectory(arm, np.array(TARGET), [0.1, 0.1])
    with pytest.raises(ValueError, match=r"target_positions\[1\]"):
        solve_position_trajectory(arm, [TARGET, [1.0, 2.0]], [0.1, 0.1])
    with pytest.raises(ValueError, match=r"target_positions\[0\]"):
        solve_position_trajectory(arm, [[1.0, math.nan, 0.0]], [0.1, 0.1])
    with pytest.raises(ValueError, match="at least one"):
        solve_position_trajectory(arm, [], [0.1, 0.1])
    with pytest.raises(ValueError, match="q0 is required"):
        solve_position_trajectory(arm, [TARGET], None)
    with pytest.raises(TypeError):
        solve_position_trajectory(arm, [TARGET])  # q0 is required


def test_pose_trajectory():
    ur5 = robots.ur5()
    qs = [np.array([0.2, -1.2, 1.4, -0.6, 1.1, 0.4]) + 0.05 * k for k in range(4)]
    targets = [symbolic_pose(ur5, q) for q in qs]
    result = solve_pose_trajectory(ur5, np.array(targets), qs[0] + 0.05)
    assert isinstance(result, PoseIKTrajectorySolution) and result.converged
    assert repr(result) == "PoseIKTrajectorySolution(points=4, status=Converged, failed_index=None)"
    for solution, target in zip(result.solutions, targets):
        _check_pose_solution(ur5, solution, target)
    assert max(result.position_errors) <= 1e-6 and max(result.orientation_errors) <= 1e-6
    unreachable = htmtra(x=5.0)
    failed = solve_pose_trajectory(ur5, [targets[0], unreachable, targets[1]], qs[0])
    assert not failed.converged and failed.failed_index == 1 and len(failed.solutions) == 2
    with pytest.raises(ValueError, match="not a single 4x4 pose"):
        solve_pose_trajectory(ur5, targets[0], qs[0])
    with pytest.raises(ValueError, match=r"target_poses\[1\]"):
        solve_pose_trajectory(ur5, [targets[0], np.eye(3)], qs[0])


def test_every_solver_message_is_a_constant(arm):
    messages = set()
    for method in ("lm", "newton", "ccd"):
        for target in (TARGET, [3.0, 0.5, 0.0]):
            messages.add(solve_position_ik(arm, target, [0.1, 0.2], method=method).message)
    messages.add(solve_pose_ik(arm, htmtra(x=5.0), [0.1, 0.2]).message)
    assert messages <= SOLVER_MESSAGES and len(messages) >= 3


# ---------------------------------------------------------------------- numeric-model cache
def test_model_cache_does_not_keep_the_numeric_robot_alive():
    import gc
    import weakref

    from moro._numeric import resolver as _numeric_model

    robot = robots.planar_2r()
    solve_position_ik(robot, TARGET, [0.1, 0.1])
    numeric = weakref.ref(robot.numeric())
    key = id(numeric())
    assert key in _numeric_model._CACHES
    del robot
    gc.collect()
    assert numeric() is None  # the cached IK model held it before
    assert key not in _numeric_model._CACHES


def test_cache_callback_survives_module_teardown(monkeypatch):
    """Regression: at interpreter shutdown the suite printed "Exception ignored in:
    <function _cache_of.<locals>.<lambda>>: 'NoneType' object has no attribute 'pop'", because
    the weak-reference callback looked ``_CACHES`` up after module teardown had set it to None."""
    import gc
    import sys

    from moro._numeric import resolver as _numeric_model

    class Owner:
        pass

    owner = Owner()
    _numeric_model._cache_of(owner)["x"] = 1
    caught = []
    monkeypatch.setattr(sys, "unraisablehook", caught.append)
    monkeypatch.setattr(_numeric_model, "_CACHES", None)  # what module teardown does
    del owner
    gc.collect()
    assert caught == []


# ---------------------------------------------------------------------- notebook displays
def _cells(html: str) -> list[str]:
    """The text of every <td> of an HTML table (the html module's parser, not regexes)."""
    from html.parser import HTMLParser

    class Cells(HTMLParser):
        def __init__(self):
            super().__init__()
            self.cells, self.inside = [], False

        def handle_starttag(self, tag, attrs):
            if tag == "td":
                self.inside = True
                self.cells.append("")

        def handle_endtag(self, tag):
            self.inside = self.inside and tag != "td"

        def handle_data(self, data):
            if self.inside:
                self.cells[-1] += data

    parser = Cells()
    parser.feed(html)
    return parser.cells


def test_ik_solution_html(arm):
    solution = solve_position_ik(arm, TARGET, [0.1, 0.1])
    html = solution._repr_html_()
    assert html.startswith("<table>") and "IKSolution: Converged" in html
    cells = _cells(html)
    assert cells[cells.index("q") + 1] == "[" + ", ".join(f"{x:.6g}" for x in solution.q) + "]"
    assert cells[cells.index("iterations") + 1] == str(solution.iterations)
    assert cells[cells.index("error (m)") + 1] == f"{solution.error:.2e}"
    assert cells[cells.index("message") + 1] == ik.MSG_CONVERGED
    assert repr(solution).startswith("IKSolution(q=[")  # the text repr is unchanged
    odd = IKSolution([0.5], False, 2, 1.0, message="a <b> & c")
    assert "a &lt;b&gt; &amp; c" in odd._repr_html_() and "Did not converge" in odd._repr_html_()
    assert _cells(odd._repr_html_())[_cells(odd._repr_html_()).index("residual (m)") + 1] == "-"


def test_pose_solution_html():
    robot = robots.puma560()
    q_star = [0.3, -0.5, 0.9, 0.2, 0.4, -0.1]
    target = symbolic_pose(robot, q_star)
    solution = solve_pose_ik(robot, target, [0.35, -0.45, 0.85, 0.25, 0.35, -0.05])
    cells = _cells(solution._repr_html_())
    assert "PoseIKSolution: Converged" in solution._repr_html_()
    assert cells[cells.index("position error (m)") + 1] == f"{solution.position_error:.2e}"
    achieved = cells[cells.index("achieved position (m)") + 1]
    np.testing.assert_allclose(
        [float(x) for x in achieved.strip("[]").split(",")], target[:3, 3], atol=1e-5
    )
    assert solution.achieved_pose.shape == (4, 4)  # read as a Matrix: the display still works
    assert _cells(solution._repr_html_()) == cells


def test_trajectory_html(arm):
    trajectory = solve_position_trajectory(arm, [TARGET, [1.4, 0.6, 0.0]], [0.1, 0.1])
    html = trajectory._repr_html_()
    assert (
        "IKTrajectorySolution: 2 points, Converged" in html and ik.MSG_TRAJECTORY_CONVERGED in html
    )
    cells = _cells(html)
    assert len(cells) == 2 * 5 and cells[0] == "0" and cells[5] == "1"
    assert cells[3] == f"{trajectory.errors[0]:.2e}"
    long = IKTrajectorySolution([trajectory.solutions[0]] * 25, True)
    cells = _cells(long._repr_html_())
    assert len(cells) == 21 * 5 and "5 more points" in cells
    puma = robots.puma560()
    poses = [symbolic_pose(puma, [0.3, -0.5, 0.9, 0.2, 0.4, -0.1])]
    pose_trajectory = solve_pose_trajectory(puma, poses, [0.35, -0.45, 0.85, 0.25, 0.35, -0.05])
    html = pose_trajectory._repr_html_()
    cells = _cells(html)
    assert "PoseIKTrajectorySolution: 1 points, Converged" in html and len(cells) == 6
    assert cells[3] == f"{pose_trajectory.position_errors[0]:.2e}"
    assert cells[4] == f"{pose_trajectory.orientation_errors[0]:.2e}"


def test_trajectory_progress(arm, capsys):
    targets = [TARGET, [1.4, 0.6, 0.0], [1.3, 0.7, 0.0]]
    quiet = solve_position_trajectory(arm, targets, [0.1, 0.1])
    assert capsys.readouterr().err == ""
    shown = solve_position_trajectory(arm, targets, [0.1, 0.1], progress=True)
    err = capsys.readouterr().err
    assert "IK over 3 targets" in err and "3/3" in err and err.endswith("\n")
    assert shown == quiet
    failing = solve_position_trajectory(arm, [TARGET, [3.0, 0.5, 0.0]], [0.1, 0.1], progress=True)
    assert failing.failed_index == 1 and "IK over 2 targets" in capsys.readouterr().err
    pose = symbolic_pose(arm, [0.4, 0.3])
    solve_pose_trajectory(arm, [pose, pose], [0.3, 0.2], progress=True)
    assert "IK over 2 targets" in capsys.readouterr().err
    with pytest.raises(TypeError, match="progress must be True or False"):
        solve_position_trajectory(arm, targets, [0.1, 0.1], progress="yes")


def test_pose_settings_of_the_same_option_objects_are_looked_up_and_others_checked():
    """``pose_settings`` returns the last call's settings for the very same option objects (the
    defaults of ``solve_pose_ik``); other objects are checked, even when equal to them
    (``True`` is refused where ``1`` is taken), and only builtin numbers, strings and None are
    taken on identity."""
    from moro._ik import settings as settings_module
    from moro._ik.settings import pose_settings

    loop = (None, 1.0, 0.5, 1e-12, 1e-12, 5)
    first = pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), loop, None)
    assert pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), loop, None) is first
    one = pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), (*loop[:5], 1), None)
    assert one.stagnation_iterations == 1
    with pytest.raises(InvalidValueError, match="stagnation_iterations"):
        pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), (*loop[:5], True), None)
    damping = np.float64(2.0)  # not a builtin number: checked (looked up by value) each call
    assert pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), (None, damping, *loop[2:]), 0).damping == 2
    assert all(value is not damping for value in settings_module._LAST_POSE[0])
    solution = ik.solve_pose_ik(robots.panda(), htmtra(x=0.4, z=0.5) @ htmrot(pi, "x"))
    assert pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), loop, None) == first
    assert solution.converged
