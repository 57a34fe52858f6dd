"""Every public numerical function on random robots of every size and joint mix.

Random robots (hypothesis, derandomized so CI is reproducible): 1 to 8 joints, all revolute,
all prismatic or mixed, standard and modified DH, random twists, offsets, base and tool, custom
or locked joint limits, continuous joints, plain or time-dependent joint symbols, one robot in
five degenerate (all axes on one line), and physical numeric inertials (mass > 0, inertia about
the CoM positive definite with the triangle inequality). Truth comes from identities that hold on any robot: batches equal single calls,
empty batches keep their trailing shape, FK of an IK answer hits the target, ``J qd`` is the
achieved velocity, ``aba(rnea(a)) = a``, trajectories meet their end conditions, a URDF round
trip keeps FK, the drawn scene is the robot's frames.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import math
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sympy import Matrix, Symbol
from sympy.physics.vector import dynamicsymbols

from moro import Robot
from moro.differential_kinematics import (
    cartesian_velocity,
    condition_number,
    is_singular,
    jacobian_rank,
    manipulability,
    singular_values,
    solve_velocity_ik,
    task_jacobian,
)
from moro.dynamics import forward_dynamics, inverse_dynamics, simulate, state_derivative
from moro.errors import InvalidValueError
from moro.inverse_kinematics import (
    solve_pose_ik,
    solve_pose_trajectory,
    solve_position_ik,
    solve_position_trajectory,
)
from moro.trajectory import joint_trajectory, pose_trajectory, position_trajectory
from moro.visualization import (
    MatplotlibBackend,
    RobotVisualizer,
    ThreeJSBackend,
    VisualizationStyle,
    evaluate_robot,
    plot_workspace,
)
from moro.workspace import sample_workspace


def _settings(examples: int):
    return settings(
        max_examples=examples,
        derandomize=True,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )


ALPHAS = [0.0, np.pi / 2, -np.pi / 2, np.pi]
MIXES = {"revolute": "r", "prismatic": "p", "mixed": "rp"}


def _rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q @ np.diag(np.sign(np.diag(R)))
    return Q if np.linalg.det(Q) > 0 else -Q


def _transform(rng) -> np.ndarray:
    H = np.eye(4)
    H[:3, :3] = _rotation(rng)
    H[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    return H


def _inertia(rng) -> np.ndarray:
    """A physical inertia about the CoM: R diag(principal) R^T with the triangle inequality."""
    a, b = rng.uniform(0.01, 0.2, 2)
    principal = np.array([a, b, rng.uniform(abs(a - b) + 1e-3, a + b)])
    R = _rotation(rng)
    return R @ np.diag(principal) @ R.T


def _limit(rng, kind: str) -> tuple[float, float]:
    """Random joint limits (rad or m); one joint in ten is locked (``lower == upper``)."""
    lower = float(rng.uniform(-np.pi, 0.0) if kind == "r" else rng.uniform(-0.5, 0.0))
    if rng.random() < 0.1:
        return lower, lower
    return lower, lower + float(rng.uniform(0.3, 2 * np.pi) if kind == "r" else rng.uniform(0.1, 1))


@st.composite
def robots(draw, min_dof: int = 1, max_dof: int = 8, timed: bool | None = None):
    """``(robot, rng)``: a random DH robot with numeric inertials and a generator for its data.

    The joint mix is drawn first (all revolute, all prismatic, or each joint either), so every
    size meets every mix; base and tool are random rigid transforms or absent. One robot in five
    is degenerate (all joint axes on one line, singular everywhere). Joint variables
    are plain symbols or, with ``timed`` (drawn when None), functions of time ``q_i(t)`` as the
    dynamics needs.
    """
    dof = draw(st.sampled_from(range(min_dof, max_dof + 1)))  # uniform: no bias to 1 joint
    mix = MIXES[draw(st.sampled_from(sorted(MIXES)))]
    kinds = [draw(st.sampled_from(mix)) for _ in range(dof)]
    if mix == "rp" and dof > 1 and len(set(kinds)) == 1:
        kinds[draw(st.integers(0, dof - 1))] = "p" if kinds[0] == "r" else "r"
    convention = draw(st.sampled_from(["standard", "modified"]))
    timed = draw(st.booleans()) if timed is None else timed
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    degenerate = rng.random() < 0.2  # every axis on one line: singular everywhere
    rows = []
    for i, kind in enumerate(kinds):
        q = dynamicsymbols(f"q_{i + 1}") if timed else Symbol(f"q{i + 1}")
        a = float(rng.uniform(-0.6, 0.6)) if rng.random() < 0.7 else 0.0
        alpha = float(rng.choice(ALPHAS)) if rng.random() < 0.6 else float(rng.uniform(-3, 3))
        d = float(rng.uniform(-0.4, 0.4)) if rng.random() < 0.6 else 0.0
        theta = float(rng.uniform(-np.pi, np.pi)) if rng.random() < 0.5 else 0.0
        if degenerate:
            a, alpha, d = 0.0, float(rng.choice([0.0, np.pi])), 0.0
        rows.append(
            (a, alpha, d, q + theta, kind) if kind == "r" else (a, alpha, q + d, theta, kind)
        )
    base = _transform(rng) if draw(st.booleans()) else None
    tool = _transform(rng) if draw(st.booleans()) else None
    robot = Robot(*rows, convention=convention, base=base, tool=tool)
    robot.masses = list(rng.uniform(0.2, 3.0, dof))
    robot.cm_positions = [rng.uniform(-0.3, 0.3, 3) for _ in range(dof)]
    robot.inertia_tensors = [Matrix(_inertia(rng)) for _ in range(dof)]
    robot.gravity = [0.0, 0.0, -9.81] if rng.random() < 0.5 else rng.uniform(-10, 10, 3)
    if draw(st.booleans()):
        robot.joint_limits = [_limit(rng, kind) for kind in kinds]
    if draw(st.booleans()):
        revolute = [i + 1 for i, kind in enumerate(kinds) if kind == "r"]
        robot.continuous_joints = [j for j in revolute if rng.random() < 0.5]
    return robot, rng


def _cut_limits(robot) -> tuple[np.ndarray, np.ndarray]:
    """The robot's joint limits cut to (-pi, pi) rad and (-0.5, 0.5) m (a locked joint kept)."""
    lower, upper = robot.numeric().joint_limits.T
    revolute = np.array([k == "r" for k in robot.joint_types])
    span = np.where(revolute, np.pi, 0.5)
    lower, upper = np.maximum(lower, -span), np.minimum(upper, span)
    return np.minimum(lower, upper), upper  # a range beyond the cut: its end


def _q(robot, rng, count: int | None = None) -> np.ndarray:
    """Joint values inside :func:`_cut_limits`, one ``(dof,)`` or ``(count, dof)``."""
    shape = (count if count is not None else 1, robot.dof)
    Q = rng.uniform(*_cut_limits(robot), shape)
    return Q if count is not None else Q[0]


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(x, dtype=float))) for x in arrays)


# --------------------------------------------------------------------------- NumericRobot
@_settings(40)
@given(robots())
def test_numeric_robot_single_batch_and_empty_batch(case):
    robot, rng = case
    numeric = robot.numeric()
    n, F = robot.dof, len(numeric.frame_names)
    assert F in (n + 1, n + 2)  # {0}..{n}, then the tool when there is one
    Q, QD, QDD = _q(robot, rng, 3), rng.uniform(-2, 2, (3, n)), rng.uniform(-2, 2, (3, n))
    calls = {
        "fk": (lambda *a: numeric.fk(*a), (Q,), (4, 4)),
        "frames": (lambda *a: numeric.frames(*a), (Q,), (F, 4, 4)),
        "jacobian": (lambda *a: numeric.jacobian(*a), (Q,), (6, n)),
        "rnea": (lambda *a: numeric.rnea(*a), (Q, QD, QDD), (n,)),
        "aba": (lambda *a: numeric.aba(*a), (Q, QD, QDD), (n,)),
        "mass_matrix": (lambda *a: numeric.mass_matrix(*a), (Q,), (n, n)),
        "coriolis_matrix": (lambda *a: numeric.coriolis_matrix(*a), (Q, QD), (n, n)),
        "gravity": (lambda *a: numeric.gravity(*a), (Q,), (n,)),
        "nle": (lambda *a: numeric.nle(*a), (Q, QD), (n,)),
    }
    for name, (call, args, shape) in calls.items():
        batch = call(*args)
        assert batch.shape == (3, *shape), name
        assert _finite(batch), name
        single = np.array([call(*(a[k] for a in args)) for k in range(3)])
        assert single.shape == (3, *shape), name
        np.testing.assert_allclose(batch, single, atol=1e-10, err_msg=name)
        empty = call(*(np.empty((0, n)) for _ in args))
        assert empty.shape == (0, *shape), name
        one_row = call(*(a[:1] for a in args))
        assert one_row.shape == (1, *shape), name
        strided = call(*(np.asfortranarray(np.repeat(a, 2, axis=0))[::2] for a in args))
        np.testing.assert_allclose(strided, batch, atol=1e-12, err_msg=name)
        listed = call(*(a[0].tolist() for a in args))
        np.testing.assert_allclose(listed, batch[0], atol=1e-12, err_msg=name)
    # frame= of fk: every frame, and the tool frame by default
    frames = numeric.frames(Q[0])
    for i, name in enumerate(numeric.frame_names):
        frame = i if i <= n else name  # {0}..{n} by index, the tool by name
        np.testing.assert_allclose(numeric.fk(Q[0], frame=frame), frames[i], atol=1e-12)
        assert numeric.fk(np.empty((0, n)), frame=frame).shape == (0, 4, 4)
        assert numeric.jacobian(np.empty((0, n)), frame=frame).shape == (0, 6, n)
        assert numeric.jacobian(Q, frame=frame).shape == (3, 6, n)
    np.testing.assert_allclose(numeric.fk(Q[0]), frames[-1], atol=1e-12)
    # identities of the dynamics on this robot
    M = numeric.mass_matrix(Q[0])
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.linalg.eigvalsh(M).min() > 0
    tau = numeric.rnea(Q[0], QD[0], QDD[0])
    np.testing.assert_allclose(numeric.aba(Q[0], QD[0], tau), QDD[0], atol=1e-7)
    np.testing.assert_allclose(M @ QDD[0] + numeric.nle(Q[0], QD[0]), tau, atol=1e-8)


# --------------------------------------------------------------------------- IK
def _check_ik(robot, solution, target_position, tol: float) -> None:
    q = np.asarray(solution.q, dtype=float)
    assert q.shape == (robot.dof,)
    assert _finite(q, solution.error)
    lower, upper = robot.numeric().joint_limits.T  # the robot's limits are honoured
    assert np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12)
    if solution.converged:
        reached = robot.numeric().fk(q)[:3, 3]
        assert np.linalg.norm(reached - target_position) <= tol * (1 + 1e-6)
    else:
        assert isinstance(solution.message, str) and solution.message


@pytest.mark.parametrize("method", ["lm", "newton", "ccd"])
@_settings(20)
@given(case=robots())
def test_position_ik_reaches_fk_targets_or_says_why(method, case):
    robot, rng = case
    q_goal, q0 = _q(robot, rng), _q(robot, rng)
    target = robot.numeric().fk(q_goal)[:3, 3]
    tol = 1e-6
    solution = solve_position_ik(robot, target, q0=q0, method=method, tol=tol, random_state=0)
    _check_ik(robot, solution, target, tol)


@pytest.mark.parametrize("method", ["lm", "newton", "ccd"])
@_settings(10)
@given(case=robots())
def test_position_ik_of_unreachable_targets_says_why(method, case):
    """A target 100 m away, with restarts and joint limits (cut to 0.5 m) as an override: no
    answer, no exception, no NaN, and a message."""
    robot, rng = case
    limits = list(zip(*(x.tolist() for x in _cut_limits(robot))))
    target = rng.normal(size=3)
    target *= 100 / np.linalg.norm(target)
    solution = solve_position_ik(
        robot,
        target,
        q0=_q(robot, rng),
        method=method,
        restarts=2,
        random_state=1,
        joint_limits=limits,
    )
    assert not solution.converged and solution.message
    q = np.asarray(solution.q, dtype=float)
    assert q.shape == (robot.dof,) and _finite(q, solution.error)
    lower, upper = np.array(limits).T
    assert np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12)


@pytest.mark.parametrize("method", ["lm", "newton"])
@_settings(20)
@given(case=robots())
def test_pose_ik_reaches_fk_targets_or_says_why(method, case):
    robot, rng = case
    q_goal = _q(robot, rng)
    q0 = q_goal + rng.uniform(-0.3, 0.3, robot.dof)
    numeric = robot.numeric()
    target = numeric.fk(q_goal)
    tol = 1e-6
    solution = solve_pose_ik(
        robot, target, q0=q0, method=method, position_tol=tol, orientation_tol=tol, random_state=0
    )
    q = np.asarray(solution.q, dtype=float)
    assert q.shape == (robot.dof,)
    assert _finite(q, solution.position_error, solution.orientation_error)
    lower, upper = numeric.joint_limits.T
    assert np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12)
    if solution.converged:
        reached = numeric.fk(q)
        assert np.linalg.norm(reached[:3, 3] - target[:3, 3]) <= tol * (1 + 1e-6)
        R_error = reached[:3, :3].T @ target[:3, :3]
        angle = math.acos(np.clip((np.trace(R_error) - 1) / 2, -1, 1))
        assert angle <= 1e-5
    else:
        assert isinstance(solution.message, str) and solution.message


@pytest.mark.parametrize("method", ["lm", "newton"])
@pytest.mark.parametrize("kind", ["r", "p"])
def test_pose_ik_of_one_joint_robots(method, kind):
    """Regression (hostile-inputs A1): pose IK of any 1-joint robot raised instead of solving."""
    q = Symbol("q1")
    robot = Robot((1.0, 0.3, 0.0, q, "r") if kind == "r" else (1.0, 0.3, q, 0.0, "p"))
    target = robot.numeric().fk([0.5])
    solution = solve_pose_ik(robot, target, q0=[0.1], method=method)
    assert solution.converged, solution.message
    np.testing.assert_allclose(robot.numeric().fk(solution.q), target, atol=1e-5)


# --------------------------------------------------------------------------- differential
@_settings(30)
@given(robots())
def test_velocity_ik_and_svd_diagnostics(case):
    robot, rng = case
    q = _q(robot, rng)
    J = robot.numeric().jacobian(q)
    for task, rows in (("twist", slice(0, 6)), ("linear", slice(0, 3)), ("angular", slice(3, 6))):
        J_task = J[rows]
        sigma = np.linalg.svd(J_task, compute_uv=False)
        got = np.array(singular_values(robot, q, task=task), dtype=float).ravel()
        np.testing.assert_allclose(got, sigma, atol=1e-10)
        threshold = max(J_task.shape) * np.finfo(float).eps * sigma[0]
        rank = int(np.count_nonzero(sigma > threshold))
        assert jacobian_rank(robot, q, task=task) == rank
        assert is_singular(robot, q, task=task) == (rank < min(J_task.shape))
        kappa = condition_number(robot, q, task=task)
        assert kappa == math.inf if rank < min(J_task.shape) else kappa >= 1.0
        w = manipulability(robot, q, task=task)
        assert math.isfinite(w) and w >= 0.0
        if J_task.shape[0] > robot.dof:
            assert w == 0.0
        # a velocity the robot can make: J qd of random rates
        desired = J_task @ rng.uniform(-1, 1, robot.dof)
        for method, damping in (("pinv", None), ("dls", 1e-3)):
            solution = solve_velocity_ik(
                robot, q, desired, task=task, method=method, damping=damping, tol=1e-6
            )
            qd = np.array(solution.qd, dtype=float).ravel()
            assert qd.shape == (robot.dof,) and _finite(qd)
            achieved = np.array(solution.achieved_velocity, dtype=float).ravel()
            np.testing.assert_allclose(achieved, J_task @ qd, atol=1e-10)
            assert solution.success or solution.message
            if method == "pinv" and kappa < 1e6:
                assert solution.success, solution.message
    # a task of named rows, in their order, and clipped joint rates, on the numeric robot
    J_task = J[[5, 2]]
    desired = J_task @ rng.uniform(-1, 1, robot.dof)
    limits = [0.2] * robot.dof
    numeric = robot.numeric()
    solution = solve_velocity_ik(
        numeric, q, desired, task=["wz", "vz"], joint_velocity_limits=limits
    )
    sigma = np.linalg.svd(J_task, compute_uv=False)
    np.testing.assert_allclose(
        np.array(singular_values(numeric, q, task=["wz", "vz"]), dtype=float).ravel(),
        sigma,
        atol=1e-10,
    )
    qd = np.array(solution.qd, dtype=float).ravel()
    assert np.all(np.abs(qd) <= 0.2) and _finite(qd)
    np.testing.assert_allclose(
        np.array(solution.achieved_velocity, dtype=float).ravel(), J_task @ qd, atol=1e-10
    )
    assert solution.success or solution.message


@pytest.mark.slow
@_settings(8)
@given(robots(max_dof=3))
def test_symbolic_task_jacobian_and_cartesian_velocity_equal_the_numeric_robot(case):
    robot, rng = case
    q, qd = _q(robot, rng), rng.uniform(-1, 1, robot.dof)
    J = robot.numeric().jacobian(q)
    for task, rows in (("twist", [0, 1, 2, 3, 4, 5]), (["wy", "vx"], [4, 0])):
        symbolic = np.array(task_jacobian(robot, q, task=task), dtype=float)
        np.testing.assert_allclose(symbolic, J[rows], atol=1e-9)
        velocity = np.array(cartesian_velocity(robot, q, qd, task=task), dtype=float).ravel()
        np.testing.assert_allclose(velocity, J[rows] @ qd, atol=1e-9)


# --------------------------------------------------------------------------- dynamics
@_settings(25)
@given(robots(timed=True))
def test_inverse_forward_dynamics_and_short_simulation(case):
    robot, rng = case
    n = robot.dof
    q, qd, qdd = _q(robot, rng), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    tau = inverse_dynamics(robot, q, qd, qdd)
    assert tau.shape == (n,) and _finite(tau)
    np.testing.assert_allclose(forward_dynamics(robot, q, qd, tau), qdd, atol=1e-7)
    derivative = state_derivative(robot, 0.0, np.concatenate([q, qd]), tau)
    np.testing.assert_allclose(derivative, np.concatenate([qd, qdd]), atol=1e-7)
    result = simulate(robot, (0.0, 0.05), q, qd, t_eval=np.linspace(0, 0.05, 6))
    assert result.success, result.message
    assert result.q.shape == result.qd.shape == result.qdd.shape == (6, n)
    assert _finite(result.q, result.qd, result.qdd)
    np.testing.assert_allclose(result.q[0], q, atol=1e-12)
    # a PD controller about q, on the numeric robot, and a constant torque
    numeric = robot.numeric()
    gains = numeric.mass_matrix(q).diagonal()

    def controller(t, q_now, qd_now):
        return numeric.gravity(q_now) - 20 * gains * (q_now - q) - 5 * gains * qd_now

    for torque in (controller, tau):
        result = simulate(numeric, (0.0, 0.05), q, qd, tau=torque)
        assert result.success, result.message
        assert result.q.shape[1] == n and _finite(result.q, result.qd, result.qdd)
        np.testing.assert_allclose(result.t[[0, -1]], [0.0, 0.05], atol=1e-12)


# --------------------------------------------------------------------------- workspace
@_settings(25)
@given(robots())
def test_workspace_sampling(case):
    robot, _ = case
    lower, upper = robot.numeric().joint_limits.T
    if np.any(lower == upper):  # a locked joint: allowed on the robot, not for sampling
        with pytest.raises(InvalidValueError, match="lower < upper"):
            sample_workspace(robot, samples=16, seed=3)
        return
    workspace = sample_workspace(robot, samples=16, seed=3)
    assert workspace.points.shape == (16, 3)
    assert workspace.configurations.shape == (16, robot.dof)
    assert _finite(workspace.points, workspace.configurations)
    low, high = np.array(workspace.joint_limits).T
    assert np.all(workspace.configurations >= low) and np.all(workspace.configurations <= high)
    expected = robot.numeric().fk(workspace.configurations)[:, :3, 3]
    np.testing.assert_allclose(workspace.points, expected, atol=1e-12)
    fig, _ = plot_workspace(workspace)
    plt.close(fig)


# --------------------------------------------------------------------------- trajectories
@_settings(25)
@given(robots())
def test_joint_cartesian_and_pose_trajectories(case):
    robot, rng = case
    numeric = robot.numeric()
    q0, qf = _q(robot, rng), _q(robot, rng)
    t = np.linspace(0.0, 1.5, 7)
    for method in ("linear", "cubic", "quintic"):
        joint = joint_trajectory(q0, qf, t, method=method)
        assert joint.q.shape == joint.qd.shape == joint.qdd.shape == (7, robot.dof)
        np.testing.assert_allclose(joint.q[[0, -1]], [q0, qf], atol=1e-12)
        T0, Tf = numeric.fk(q0), numeric.fk(qf)
        position = position_trajectory(T0[:3, 3], Tf[:3, 3], t, method=method)
        assert position.p.shape == (7, 3)
        np.testing.assert_allclose(position.p[[0, -1]], [T0[:3, 3], Tf[:3, 3]], atol=1e-12)
        pose = pose_trajectory(T0, Tf, t, method=method)
        assert pose.R.shape == (7, 3, 3) and pose.p.shape == (7, 3)
        np.testing.assert_allclose(pose.R[[0, -1]], [T0[:3, :3], Tf[:3, :3]], atol=1e-9)
        np.testing.assert_allclose(pose.p[[0, -1]], [T0[:3, 3], Tf[:3, 3]], atol=1e-12)
        assert _finite(joint.q, joint.qd, joint.qdd, pose.R, pose.omega, pose.alpha)
        # the joint path through FK is a batch of poses of the robot
        assert numeric.fk(joint.q).shape == (7, 4, 4)
    # boundary rates of the cubic and quintic, and qd, qdd the derivatives of q
    qd0, qdf, qdd0, qddf = rng.uniform(-1, 1, (4, robot.dof))
    dense = np.linspace(0.5, 2.5, 401)
    cubic = joint_trajectory(q0, qf, dense, method="cubic", qd0=qd0, qdf=qdf)
    quintic = joint_trajectory(
        q0, qf, dense, method="quintic", qd0=qd0, qdf=qdf, qdd0=qdd0, qddf=qddf
    )
    for joint in (cubic, quintic):
        np.testing.assert_allclose(joint.q[[0, -1]], [q0, qf], atol=1e-12)
        np.testing.assert_allclose(joint.qd[[0, -1]], [qd0, qdf], atol=1e-12)
        np.testing.assert_allclose(
            np.gradient(joint.q, dense, axis=0)[1:-1], joint.qd[1:-1], atol=1e-3
        )
        np.testing.assert_allclose(
            np.gradient(joint.qd, dense, axis=0)[1:-1], joint.qdd[1:-1], atol=1e-3
        )
    np.testing.assert_allclose(quintic.qdd[[0, -1]], [qdd0, qddf], atol=1e-12)
    # the Cartesian quintic between two tool positions, with end velocities and accelerations
    p0, pf = numeric.fk(q0)[:3, 3], numeric.fk(qf)[:3, 3]
    v0, vf, a0, af = rng.uniform(-1, 1, (4, 3))
    path = position_trajectory(p0, pf, dense, v0=v0, vf=vf, a0=a0, af=af)
    np.testing.assert_allclose(path.p[[0, -1]], [p0, pf], atol=1e-12)
    np.testing.assert_allclose(path.v[[0, -1]], [v0, vf], atol=1e-12)
    np.testing.assert_allclose(path.a[[0, -1]], [a0, af], atol=1e-12)
    np.testing.assert_allclose(np.gradient(path.p, dense, axis=0)[1:-1], path.v[1:-1], atol=1e-3)
    # omega of the pose profile is the angular velocity of its R: skew(omega) = Rdot R^T
    pose = pose_trajectory(numeric.fk(q0), numeric.fk(qf), dense)
    W = np.einsum("nij,nkj->nik", np.gradient(pose.R, dense, axis=0), pose.R)[1:-1]
    omega = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
    np.testing.assert_allclose(omega, pose.omega[1:-1], atol=1e-3)
    np.testing.assert_allclose(
        np.gradient(pose.omega, dense, axis=0)[1:-1], pose.alpha[1:-1], atol=1e-2
    )


@_settings(15)
@given(robots())
def test_ik_along_trajectories_of_the_robot(case):
    """Targets along FK of a joint trajectory: each solved from the previous one, or why not."""
    robot, rng = case
    numeric = robot.numeric()
    joint = joint_trajectory(_q(robot, rng), _q(robot, rng), np.linspace(0, 1, 5))
    poses = numeric.fk(joint.q)
    for solution in (
        solve_position_trajectory(robot, poses[:, :3, 3], joint.q[0]),
        solve_pose_trajectory(robot, poses, joint.q[0]),
    ):
        assert solution.converged or solution.message
        solved = solution.solutions if solution.converged else solution.solutions[:-1]
        for k, step in enumerate(solved):
            q = np.asarray(step.q, dtype=float)
            assert q.shape == (robot.dof,) and _finite(q)
            reached = numeric.fk(q)[:3, 3]
            assert np.linalg.norm(reached - poses[k, :3, 3]) <= 1e-6 * (1 + 1e-6)


# --------------------------------------------------------------------------- URDF
@_settings(20)
@given(robots())
def test_urdf_round_trip_keeps_fk(case):
    robot, rng = case
    text = robot.to_urdf()
    Q = _q(robot, rng, 4)
    for convention in ("standard", "modified"):  # the DH fit of the import, either convention
        again = Robot.from_urdf(text, convention=convention)
        assert again.dof == robot.dof
        assert [k.lower() for k in again.joint_types] == [k.lower() for k in robot.joint_types]
        assert again.continuous_joints == robot.continuous_joints
        np.testing.assert_allclose(
            again.numeric().joint_limits, robot.numeric().joint_limits, atol=1e-12
        )
        np.testing.assert_allclose(again.numeric().fk(Q), robot.numeric().fk(Q), atol=1e-9)
        np.testing.assert_allclose(  # the inertials travel too
            again.numeric().mass_matrix(Q), robot.numeric().mass_matrix(Q), atol=1e-9
        )


# --------------------------------------------------------------------------- visualization
@_settings(10)
@given(robots())
def test_visualization_scene_matplotlib_and_threejs(case):
    robot, rng = case
    q = _q(robot, rng)
    scene = evaluate_robot(robot, q)
    frames = robot.numeric().frames(q)
    count = len(scene.frames)
    assert count in (robot.dof + 1, robot.dof + 2)
    np.testing.assert_allclose(
        [f.T for f in scene.frames[: robot.dof + 1]], frames[: robot.dof + 1], atol=1e-12
    )
    assert len(scene.joints) == count
    assert math.isfinite(scene.dimension) and scene.dimension >= 1.0
    by_symbol = evaluate_robot(robot, dict(zip(robot.qs, q.tolist())))
    np.testing.assert_allclose(
        [f.T for f in by_symbol.frames], [f.T for f in scene.frames], atol=1e-12
    )
    fig, ax = MatplotlibBackend.render(scene)
    assert len(ax.lines) == 1
    plt.close(fig)
    bare = VisualizationStyle(
        show_frames=False, show_links=False, show_joints=False, show_base=False, show_grid=False
    )
    fig, ax = MatplotlibBackend.render(scene, style=bare)
    assert not ax.lines
    plt.close(fig)
    assert "<script" in ThreeJSBackend.render(scene, style=bare).data
    fig, _ = RobotVisualizer(robot).plot(q)
    plt.close(fig)
    page = ThreeJSBackend.render(scene)
    assert "<script" in page.data
    trajectory = joint_trajectory(q, _q(robot, rng), np.linspace(0, 1, 4))
    style = VisualizationStyle(show_trajectory=True)
    for source in (trajectory, list(trajectory.q)):
        animation = RobotVisualizer(robot).animate(source, style=style)
        animation._draw_next_frame(3, blit=False)
        plt.close("all")
    page = RobotVisualizer(robot).animate(trajectory.q, backend="threejs")
    assert "<script" in page.data
    with tempfile.TemporaryDirectory() as folder:
        for name in ("robot.png", "robot.html"):
            path = Path(folder) / name
            RobotVisualizer(robot).save(path, q)
            assert path.stat().st_size > 0
    assert not plt.get_fignums()
