"""Tests of moro._ik.batch (solve_pose_ik_batch) and its batch rotation log.

Independent answers: every solution is checked by forward kinematics through Pinocchio itself
(``pinocchio.forwardKinematics`` and ``pinocchio.log3``, not the NumPy batch kernel the solver
iterates with); the rotation log against ``pinocchio.log3``; the targets are poses of known
configurations, so each is reachable. The closed-form start is checked against the branches of
:func:`moro._ik.analytic.closed_form` and the configurations the targets were made from.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from moro import Robot, robots
from moro._ik import batch, lockstep
from moro._ik.analytic import closed_form
from moro._ik.batch import PoseIKBatchSolution, solve_pose_ik_batch
from moro._numeric.batch_kinematics import batch_kinematics, rotation_log_columns
from moro.abc import l1, l2, q1, q2
from moro.adapters.compiled import compiled_kernels_enabled
from moro.errors import InvalidTypeError, InvalidValueError

TOL = 1e-6
FIELDS = ("q", "converged", "iterations", "position_error", "orientation_error")


def reachable_targets(numeric, count: int, seed: int) -> np.ndarray:
    """Tool poses of ``count`` configurations drawn uniformly in the joint limits."""
    lower, upper = numeric.joint_limits.T
    q = np.random.default_rng(seed).uniform(lower, upper, (count, numeric.dof))
    return numeric.fk(q)


def pinocchio_errors(numeric, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """``(N, 2)`` position (m) and orientation (rad) errors from Pinocchio's own FK."""
    model, data = numeric.model, numeric.model.createData()
    frame = model.getFrameId(numeric.chain.tool_frame)
    errors = []
    for qk, target in zip(q, targets):
        pin.forwardKinematics(model, data, qk)
        pose = pin.updateFramePlacement(model, data, frame)
        errors.append(
            (
                np.linalg.norm(target[:3, 3] - pose.translation),
                np.linalg.norm(pin.log3(target[:3, :3] @ pose.rotation.T)),
            )
        )
    return np.array(errors)


def assert_same(a: PoseIKBatchSolution, b: PoseIKBatchSolution) -> None:
    for name in FIELDS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


@pytest.mark.parametrize("name, least", [("ur5", 300), ("puma560", 300), ("panda", 297)])
def test_solutions_verified_by_pinocchio_forward_kinematics(name, least):
    numeric = getattr(robots, name)().numeric()
    targets = reachable_targets(numeric, 300, seed=7)
    result = solve_pose_ik_batch(numeric, targets, random_state=1)
    assert result.converged.sum() >= least
    errors = pinocchio_errors(numeric, result.q, targets)
    solved = result.converged
    assert (errors[solved] <= TOL + 1e-12).all()
    np.testing.assert_allclose(errors[:, 0], result.position_error, rtol=0, atol=1e-12)
    np.testing.assert_allclose(errors[:, 1], result.orientation_error, rtol=0, atol=1e-12)
    lower, upper = numeric.joint_limits.T
    assert ((result.q >= lower) & (result.q <= upper)).all()
    if name == "panda":  # no closed form: every target iterates (none starts at its solution)
        assert (result.iterations[solved] >= 1).all()
    else:  # closed-form starts, verified without an iteration
        assert (result.iterations == 0).all()


@pytest.mark.parametrize("name", ["ur5", "panda"])  # closed-form starts, lockstep iterations
def test_each_target_is_solved_alike_whatever_the_batch_around_it(monkeypatch, name):
    numeric = getattr(robots, name)().numeric()
    targets = reachable_targets(numeric, 120, seed=3)
    targets[::10, :3, 3] *= 3.0  # some out of reach: the UR5 iterates on those
    whole = solve_pose_ik_batch(numeric, targets, random_state=5)
    parts = [
        solve_pose_ik_batch(numeric, targets[a:b], random_state=5) for a, b in ((0, 37), (37, 120))
    ]
    for name in FIELDS:
        joined = np.concatenate([getattr(part, name) for part in parts])
        assert np.array_equal(joined, getattr(whole, name)), name
    monkeypatch.setattr(batch, "LOCKSTEP_ROWS", 29)  # lockstep blocks of 29 targets
    monkeypatch.setattr(batch, "CHUNK_ROWS", 11)  # kernel chunks of 11 rows within them
    assert_same(solve_pose_ik_batch(numeric, targets, random_state=5), whole)


def test_same_seed_same_result_and_generators_are_accepted():
    numeric = robots.ur5().numeric()
    targets = reachable_targets(numeric, 40, seed=4)
    assert_same(
        solve_pose_ik_batch(numeric, targets, random_state=9),
        solve_pose_ik_batch(numeric, targets, random_state=np.random.default_rng(9)),
    )


def test_a_solution_as_first_guess_converges_without_iterating():
    numeric = robots.ur5().numeric()
    q = np.random.default_rng(2).uniform(-3, 3, (6, 6))
    result = solve_pose_ik_batch(numeric, numeric.fk(q), q0=q)
    assert result.converged.all() and (result.iterations == 0).all()
    assert np.array_equal(result.q, q)
    one = solve_pose_ik_batch(numeric, numeric.fk(q[:1]), q0=q[0])  # a (dof,) guess for all
    assert one.converged[0] and one.iterations[0] == 0


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_closed_form_start_solves_every_reachable_target_without_iterating(name):
    numeric = getattr(robots, name)().numeric()
    targets = reachable_targets(numeric, 500, seed=11)
    result = solve_pose_ik_batch(numeric, targets, random_state=0)
    assert result.converged.all() and (result.iterations == 0).all()
    errors = pinocchio_errors(numeric, result.q, targets)
    assert (errors <= 1e-9).all()  # the closed form's own check, 1e-9 m and rad
    np.testing.assert_allclose(errors[:, 0], result.position_error, rtol=0, atol=1e-12)
    np.testing.assert_allclose(errors[:, 1], result.orientation_error, rtol=0, atol=1e-12)
    branches = closed_form(numeric).solve(targets)  # without q0: the first branch found
    first = np.argmax(~np.isnan(branches[:, :, 0]), axis=1)
    assert np.array_equal(result.q, branches[np.arange(len(targets)), first])


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_closed_form_start_takes_the_branch_nearest_q0(name):
    numeric = getattr(robots, name)().numeric()
    lower, upper = numeric.joint_limits.T
    rng = np.random.default_rng(12)  # inside [-pi, pi), where the closed form puts angles
    q = rng.uniform(np.maximum(lower, -3.0), np.minimum(upper, 3.0), (200, 6))
    targets = numeric.fk(q)
    guesses = q + rng.uniform(-0.02, 0.02, q.shape)  # near the configuration of the target
    result = solve_pose_ik_batch(numeric, targets, q0=guesses, random_state=0)
    assert result.converged.all() and (result.iterations == 0).all()
    np.testing.assert_allclose(result.q, q, atol=1e-7)  # the branch q came from
    far = solve_pose_ik_batch(numeric, targets, random_state=0).q  # first branches
    differs = np.abs(far - q).max(axis=1) > 1e-3
    assert differs.any()  # q0 chose another branch than the first for those


def test_closed_form_robot_target_out_of_reach_iterates_to_a_finite_best_effort():
    numeric = robots.ur5().numeric()
    targets = reachable_targets(numeric, 4, seed=8)
    targets[2, :3, 3] = [5.0, 0.0, 0.0]  # 5 m away: no closed-form branch
    result = solve_pose_ik_batch(numeric, targets, random_state=0, restarts=3)
    assert result.converged.tolist() == [True, True, False, True]
    assert result.iterations[2] >= 1 and (np.delete(result.iterations, 2) == 0).all()
    assert np.isfinite(result.q).all()
    assert np.isfinite(result.position_error).all() and result.position_error[2] > 4.0
    errors = pinocchio_errors(numeric, result.q, targets)
    np.testing.assert_allclose(errors[:, 0], result.position_error, rtol=0, atol=1e-12)


def test_iterations_take_over_where_no_closed_form_branch_is_in_tight_limits():
    robot = robots.ur5()  # limits around a wrist-singular pose (q5 = 0), where the closed form
    robot.joint_limits = [(0.2, 0.4), (-1.2, -0.8), (1.0, 1.4), (0.5, 0.9), (-0.2, 0.2), (0.2, 0.6)]
    numeric = robot.numeric()  # fixes q6 = 1.15 by its choice of q4: outside (0.2, 0.6)
    targets = numeric.fk(np.array([[0.3, -1.0, 1.2, 0.7, 0.0, 0.4]]))
    assert np.isnan(closed_form(numeric).solve(targets)).all()
    result = solve_pose_ik_batch(numeric, targets, random_state=0)
    assert result.converged[0] and result.iterations[0] >= 1
    assert (pinocchio_errors(numeric, result.q, targets) <= TOL + 1e-12).all()
    lower, upper = numeric.joint_limits.T
    assert ((result.q >= lower) & (result.q <= upper)).all()


def test_tolerance_below_the_closed_form_check_iterates_from_the_branch():
    numeric = robots.puma560().numeric()
    targets = reachable_targets(numeric, 50, seed=5)
    result = solve_pose_ik_batch(numeric, targets, tol=1e-13, random_state=0)
    errors = pinocchio_errors(numeric, result.q, targets)
    met = (errors <= 1e-13).all(axis=1)
    assert (result.converged <= met).all()  # no target reported solved that is not
    assert (result.iterations[~met] >= 1).all() or result.converged.all()


def test_codebook_is_cached_per_robot_and_seed_and_results_repeat():
    numeric = robots.panda().numeric()
    targets = reachable_targets(numeric, 30, seed=9)
    first = solve_pose_ik_batch(numeric, targets, random_state=3)
    kept = batch._CODEBOOKS[numeric]
    assert set(kept) == {(3, batch.CODEBOOK_SIZE)}
    assert_same(solve_pose_ik_batch(numeric, targets, random_state=3), first)
    again = robots.panda().numeric()  # a robot of its own: the codebook is drawn again, alike
    assert_same(solve_pose_ik_batch(again, targets, random_state=3), first)
    generator = np.random.default_rng(3)  # a Generator is not cached (its draw advances it)
    assert_same(solve_pose_ik_batch(numeric, targets, random_state=generator), first)
    assert set(batch._CODEBOOKS[numeric]) == {(3, batch.CODEBOOK_SIZE)}


def test_first_starts_come_from_the_middle_of_the_limits_and_restarts_from_all_of_them():
    numeric = robots.panda().numeric()
    starts, codebook, scale = batch._codebooks(numeric, batch.CODEBOOK_SIZE, 4)
    lower, upper = numeric.joint_limits.T
    middle, half = (lower + upper) / 2, (upper - lower) / 2
    assert (np.abs(starts.configurations - middle) <= batch.START_SPAN * half + 1e-12).all()
    assert (np.abs(codebook.configurations - middle) <= half).all()
    assert (np.abs(codebook.configurations - middle) > batch.START_SPAN * half).any()
    for book in (starts, codebook):  # features: the tool poses of the configurations
        poses = numeric.fk(book.configurations)
        np.testing.assert_allclose(book.features[:, :3], poses[:, :3, 3], atol=1e-12)
        np.testing.assert_allclose(book.features[:, 3:] / scale, poses[:, :3, :3].reshape(-1, 9))


def test_fewer_than_six_joints_and_a_prismatic_joint():
    planar = robots.planar_2r().numeric()  # a 2-joint arm: the (J^T J + l^2 I) branch
    targets = reachable_targets(planar, 30, seed=1)
    result = solve_pose_ik_batch(planar, targets, random_state=0)
    assert result.converged.all()
    assert (pinocchio_errors(planar, result.q, targets) <= TOL + 1e-12).all()
    stanford = robots.stanford().numeric()  # joint 3 is prismatic
    targets = reachable_targets(stanford, 40, seed=2)
    result = solve_pose_ik_batch(stanford, targets, random_state=0)
    assert result.converged.sum() >= 39
    assert (pinocchio_errors(stanford, result.q, targets)[result.converged] <= TOL + 1e-12).all()


def test_symbolic_robot_with_parameters():
    robot = Robot((l1, 0, 0, q1), (l2, 0, 0, q2))
    values = {l1: 0.7, l2: 0.4}
    numeric = robot.numeric(values)
    targets = reachable_targets(numeric, 10, seed=6)
    result = solve_pose_ik_batch(robot, targets, parameters=values, random_state=0)
    assert result.converged.all()


def test_unreachable_target_stops_unsolved_within_the_attempt_budget():
    numeric = robots.ur5().numeric()
    targets = reachable_targets(numeric, 3, seed=8)
    targets[1, :3, 3] = [5.0, 0.0, 0.0]  # 5 m away: the UR5 reaches about 0.95 m
    result = solve_pose_ik_batch(numeric, targets, random_state=0, restarts=4, max_iter=20)
    assert result.converged.tolist() == [True, False, True]
    assert result.iterations[1] <= 5 * 20
    assert np.isfinite(result.q).all() and result.position_error[1] > 4.0


def test_empty_batch():
    result = solve_pose_ik_batch(robots.ur5().numeric(), np.zeros((0, 4, 4)))
    assert result.q.shape == (0, 6) and len(result) == 0 and result.success_rate == 1.0
    assert all(getattr(result, name).shape[0] == 0 for name in FIELDS)


def test_invalid_arguments_are_refused_where_they_enter():
    numeric = robots.ur5().numeric()
    targets = reachable_targets(numeric, 3, seed=0)
    with pytest.raises(InvalidValueError, match=r"shape \(N, 4, 4\), got one") as error:
        solve_pose_ik_batch(numeric, targets[0])
    assert error.value.argument == "targets"
    bad = targets.copy()
    bad[2, 0, 3] = np.nan
    with pytest.raises(InvalidValueError, match="finite"):
        solve_pose_ik_batch(numeric, bad)
    bad = targets.copy()
    bad[1, :3, :3] *= 1.01
    with pytest.raises(InvalidValueError, match=r"targets\[1\].*SE\(3\)") as error:
        solve_pose_ik_batch(numeric, bad)
    assert error.value.argument == "targets[1]"
    with pytest.raises(InvalidValueError, match="q0 has 2 rows for 3 targets"):
        solve_pose_ik_batch(numeric, targets, q0=np.zeros((2, 6)))
    with pytest.raises(InvalidValueError, match="q0"):
        solve_pose_ik_batch(numeric, targets, q0=np.zeros(5))
    for name, value in (("tol", 0.0), ("max_iter", 0), ("restarts", -1), ("tol", "1e-6")):
        with pytest.raises(InvalidValueError) as error:
            solve_pose_ik_batch(numeric, targets, **{name: value})
        assert error.value.argument == name
    with pytest.raises(InvalidTypeError):
        solve_pose_ik_batch(numeric, targets, random_state="seed")
    with pytest.raises(InvalidTypeError, match="executor"):
        solve_pose_ik_batch(numeric, targets, executor="pool")
    with pytest.raises(InvalidTypeError):
        solve_pose_ik_batch("ur5", targets)


def test_result_is_frozen_with_read_only_arrays_and_displays():
    numeric = robots.planar_2r().numeric()
    result = solve_pose_ik_batch(numeric, reachable_targets(numeric, 5, seed=0), random_state=0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.q = None
    with pytest.raises(ValueError, match="read-only"):
        result.q[0, 0] = 1.0
    assert repr(result) == "PoseIKBatchSolution(targets=5, dof=2, converged=5 (100.00 %))"
    html = result._repr_html_()
    assert "<table>" in html and "converged" in html and "5 (100.00 %)" in html
    with pytest.raises(InvalidValueError, match="iterations"):
        PoseIKBatchSolution(np.zeros((2, 2)), [True, True], [1, -1], [0, 0], [0, 0])
    with pytest.raises(InvalidValueError, match="converged"):
        PoseIKBatchSolution(np.zeros((2, 2)), [True], [1, 1], [0, 0], [0, 0])


def test_rotation_log_columns_matches_pinocchio_log3_near_zero_and_pi():
    rng = np.random.default_rng(0)
    R, R_target = [], []
    for k in range(400):
        w = rng.standard_normal(3)
        if k % 4 == 0:  # within 1e-12 .. 1e-2 of pi
            w *= (np.pi - 10 ** rng.uniform(-12, -2)) / np.linalg.norm(w)
        elif k % 4 == 1:  # tiny rotations
            w *= 10 ** rng.uniform(-12, -3)
        elif k % 4 == 2:  # exactly pi (the sign of the axis is free)
            w *= np.pi / np.linalg.norm(w)
        base = pin.exp3(rng.standard_normal(3))
        R.append(base)
        R_target.append(pin.exp3(w) @ base)
    R, R_target = np.array(R), np.array(R_target)
    log = rotation_log_columns(R_target.transpose(2, 1, 0).copy(), R.transpose(2, 1, 0).copy()).T
    for k in range(len(R)):
        error = R_target[k] @ R[k].T
        np.testing.assert_allclose(pin.exp3(log[k]), error, atol=1e-12)
        if k % 4 != 2:
            np.testing.assert_allclose(log[k], pin.log3(error), atol=1e-9)


needs_compiler = pytest.mark.skipif(
    not compiled_kernels_enabled(), reason="no C compiler (or MORO_COMPILE=0)"
)


@needs_compiler
@pytest.mark.parametrize("name", ["panda", "stanford", "planar_2r"])  # 7, 6 and 2 joints
def test_compiled_trial_points_equal_the_numpy_steps(name):
    numeric = getattr(robots, name)().numeric()
    problem = batch._problem(numeric, TOL, 40, 30, 1)
    dof, m = numeric.dof, 300
    rng = np.random.default_rng(dof)
    J, e = rng.normal(size=(6, dof, m)), rng.normal(size=(6, m))
    lam = rng.uniform(1e-3, 1.0, m)
    q = rng.uniform(problem.lower, problem.upper, (m, dof))
    at_limit = rng.random((m, dof)) < 0.2  # joints at a limit: some held, some not
    q[at_limit] = np.where(rng.random((m, dof)) < 0.5, problem.lower, problem.upper)[at_limit]
    pending = rng.random(m) < 0.1
    solver = lockstep.Lockstep(batch_kinematics(numeric), problem, np.tile(np.eye(4), (m, 1, 1)), q)
    compiled = solver.trial_points(J, e, lam, q, pending)
    python = q.copy()
    python[~pending] = solver._stepped(
        q[~pending], J[:, :, ~pending], e[:, ~pending], lam[~pending]
    )
    np.testing.assert_allclose(compiled, python, rtol=0, atol=1e-11)
    assert ((compiled >= problem.lower) & (compiled <= problem.upper)).all()
    # a row by itself gives the numbers it gives within the batch
    alone = solver.trial_points(J[:, :, 7:8], e[:, 7:8], lam[7:8], q[7:8], pending[7:8])
    np.testing.assert_array_equal(alone, compiled[7:8])
    J[:, :, 0], lam[0], pending[0] = 0.0, 0.0, False  # not positive definite: NaN, rejected
    assert np.isnan(solver.trial_points(J, e, lam, q, pending)[0]).all()


@needs_compiler
def test_compiled_batch_pose_errors_equal_the_numpy_kernel():
    numeric = robots.panda().numeric()
    problem = batch._problem(numeric, TOL, 40, 30, 1)
    targets = reachable_targets(numeric, 50, seed=5)
    q = np.random.default_rng(6).uniform(problem.lower, problem.upper, (50, 7))
    q[0] = np.array(numeric.joint_limits).mean(axis=1)  # a target a half turn away
    targets[0, :3, :3] = numeric.fk(q[0])[:3, :3] @ pin.exp3(np.pi * np.array([0.6, 0.0, 0.8]))
    solver = lockstep.Lockstep(batch_kinematics(numeric), problem, targets, q)
    e, J = solver.pose_errors(q, solver.target_p, solver.target_columns)
    columns, p, J_numpy = batch_kinematics(numeric).pose_and_jacobian(q, problem.frame)
    np.testing.assert_allclose(J, J_numpy, rtol=0, atol=1e-12)
    np.testing.assert_allclose(e[:3], solver.target_p - p, rtol=0, atol=1e-12)
    for k in range(50):  # the rotation log against Pinocchio's (at pi: either sign)
        log = pin.log3(targets[k, :3, :3] @ numeric.fk(q[k])[:3, :3].T)
        assert np.allclose(e[3:, k], log, atol=1e-9) or np.allclose(e[3:, k], -log, atol=1e-9)


@needs_compiler
def test_batch_with_compiled_steps_agrees_with_the_numpy_path(monkeypatch):
    numeric = robots.panda().numeric()
    targets = reachable_targets(numeric, 40, seed=31)
    compiled = solve_pose_ik_batch(numeric, targets, random_state=2)
    monkeypatch.setenv("MORO_COMPILE", "0")
    python = solve_pose_ik_batch(numeric, targets, random_state=2)
    assert compiled.converged.all() and python.converged.all()
    np.testing.assert_array_equal(compiled.iterations, python.iterations)  # the same steps
    np.testing.assert_allclose(compiled.q, python.q, rtol=0, atol=1e-7)  # to rounding
    for result in (compiled, python):
        assert (pinocchio_errors(numeric, result.q, targets) <= TOL).all()
