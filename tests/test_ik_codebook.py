"""Tests of the automatic pose-IK default on a robot without closed form (moro._ik.codebook):
codebook starts, LM with blocked joints, restarts from the next codebook entries, budgets.

Independent answers: Pinocchio's own forward kinematics and frame Jacobian on the numeric
robot's model (not the IK kernels' calls), brute-force nearest-neighbour searches in NumPy, and
a plain NumPy LM step with the blocked joints' Jacobian columns zeroed.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pinocchio as pin
import pytest

import moro.inverse_kinematics as ik
from moro import robots
from moro._ik import codebook as book
from moro._ik.settings import pose_settings
from moro._ik.solvers import ERROR_DAMPING, levenberg_marquardt
from moro._numeric.resolver import numeric_model
from moro.inverse_kinematics import solve_pose_ik
from moro.transformations import htmtra


@pytest.fixture(scope="module")
def panda():
    return robots.panda()


def _pinocchio_pose(numeric, q) -> np.ndarray:
    """The tool pose by Pinocchio's FK on a fresh data of the numeric robot's model."""
    model, frame = numeric.engine.model, numeric.engine.tool_id
    data = model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    return pin.updateFramePlacement(model, data, frame).homogeneous.copy()


def _targets(numeric, count, seed):
    lower, upper = numeric.joint_limits.T
    qs = np.random.default_rng(seed).uniform(lower, upper, (count, numeric.dof))
    return [_pinocchio_pose(numeric, q) for q in qs]


def _brute_force_order(codebook_q, numeric, target):
    """Codebook indices by the feature distance of the module docstring, in float64."""
    poses = np.array([_pinocchio_pose(numeric, q) for q in codebook_q])
    spread = math.sqrt(poses[:, :3, 3].var(axis=0).sum())
    scale = book.ROTATION_WEIGHT * spread

    def feature(T):
        return np.concatenate([T[..., :3, 3], scale * T[..., :3, :3].reshape(*T.shape[:-2], 9)], -1)

    distances = np.linalg.norm(feature(poses) - feature(target), axis=1)
    return np.argsort(distances, kind="stable"), distances


def test_default_solves_200_panda_targets_to_the_tolerances(panda):
    numeric = panda.numeric()
    lower, upper = numeric.joint_limits.T
    for k, target in enumerate(_targets(numeric, 200, seed=7)):
        solution = solve_pose_ik(panda, target)
        assert solution.converged, (k, solution.message)
        q = np.array(solution.q)
        assert np.all((lower <= q) & (q <= upper))
        achieved = _pinocchio_pose(numeric, q)
        assert np.linalg.norm(achieved[:3, 3] - target[:3, 3]) <= 1e-6
        cosine = (np.trace(achieved[:3, :3].T @ target[:3, :3]) - 1) / 2
        assert math.acos(min(1.0, max(-1.0, cosine))) <= 1e-6 + 1e-8


def test_the_codebook_is_reproducible_and_within_the_limits(panda):
    model = numeric_model(panda, None)
    box = ik._joint_box(None, model)

    def poses(qs):  # Pinocchio's FK row by row, not the batch FK the model uses
        return np.array([_pinocchio_pose(panda.numeric(), q) for q in qs])

    first, second = book.make_codebook(box, poses), book.make_codebook(box, poses)
    np.testing.assert_array_equal(first.configurations, second.configurations)
    for (_, _, block), (_, _, again) in zip(first._scoring, second._scoring, strict=True):
        np.testing.assert_array_equal(block, again)
    assert first.configurations.shape == (book.CODEBOOK_SIZE, 7)
    assert np.all((box.lower <= first.configurations) & (first.configurations <= box.upper))
    expected = np.random.default_rng(book.CODEBOOK_SEED).uniform(
        box.lower, box.upper, (book.CODEBOOK_SIZE, 7)
    )
    np.testing.assert_allclose(first.configurations, expected, rtol=0, atol=1e-15)
    assert model.pose_codebook(box) is model.pose_codebook(box)  # made once, kept
    made = model.pose_codebook(box)
    np.testing.assert_array_equal(made.configurations, first.configurations)
    for (_, _, block), (_, _, again) in zip(made._scoring, first._scoring, strict=True):
        np.testing.assert_allclose(block, again, rtol=1e-6, atol=1e-6)  # batch FK, float32
    other = ik._joint_box([(-1.0, 1.0)] * 7, model)
    assert model.pose_codebook(other) is None  # other limits: the random policy


def test_starts_are_the_nearest_codebook_poses_in_order(panda):
    numeric = panda.numeric()
    model = numeric_model(panda, None)
    codebook = model.pose_codebook(ik._joint_box(None, model))
    for target in _targets(numeric, 3, seed=11):
        order, distances = _brute_force_order(codebook.configurations, numeric, target)
        starts = codebook.starts(target, 6)
        picked = [starts.next() for _ in range(6)]
        assert starts.next() is None  # count reached
        for rank, q in enumerate(picked):
            index = int(np.flatnonzero((codebook.configurations == q).all(axis=1))[0])
            # float32 scores: the same entry, or one at the same distance to 1e-5 m
            assert distances[index] == pytest.approx(distances[order[rank]], abs=1e-5)


def test_the_first_attempt_starts_at_the_nearest_codebook_pose(panda, monkeypatch):
    numeric = panda.numeric()
    target = _targets(numeric, 1, seed=3)[0]
    model = numeric_model(panda, None)
    codebook = model.pose_codebook(ik._joint_box(None, model))
    runs = []

    def recording(task, q, box, settings, give_up=False):
        attempt = levenberg_marquardt(task, q, box, settings, give_up)
        runs.append((q.copy(), settings.damping, settings.adaptive_lm, give_up))
        return attempt

    monkeypatch.setattr(ik, "levenberg_marquardt", recording)
    solution = solve_pose_ik(panda, target, random_state=5)
    monkeypatch.undo()
    nearest = codebook.starts(target, 1).next()
    q, damping, block, give_up = runs[0]
    np.testing.assert_array_equal(q, nearest)
    assert damping == pytest.approx(0.1) and block and give_up
    again = solve_pose_ik(panda, target, random_state=5)  # LM compiled, given a C compiler
    assert solve_pose_ik(panda, target, random_state=6) == again  # random_state unused
    assert (again.iterations, again.converged) == (solution.iterations, solution.converged)
    np.testing.assert_allclose(again.q, solution.q, rtol=0, atol=1e-7)  # the same steps
    seeded = solve_pose_ik(panda, target, np.zeros(7) - 0.1)  # a q0 starts the first attempt
    assert seeded.converged


def test_restarts_take_the_next_codebook_starts(panda, monkeypatch):
    numeric = panda.numeric()
    model = numeric_model(panda, None)
    codebook = model.pose_codebook(ik._joint_box(None, model))
    for target in _targets(numeric, 60, seed=21):
        runs = []

        def recording(task, q, box, settings, give_up=False):
            runs.append(q.copy())
            return levenberg_marquardt(task, q, box, settings, give_up)

        monkeypatch.setattr(ik, "levenberg_marquardt", recording)
        solution = solve_pose_ik(panda, target)
        monkeypatch.undo()
        if len(runs) > 1:
            break
    else:
        pytest.fail("no target needed a restart")
    assert solution.converged
    starts = codebook.starts(target, 51)
    expected = [starts.next() for _ in range(book.CODEBOOK_STARTS)]
    for q, start in zip(runs, expected):  # the first CODEBOOK_STARTS runs
        np.testing.assert_array_equal(q, start)
    assert starts.next() is None


def test_restarts_after_the_codebook_starts_draw_random_guesses():
    """Regression: a 30-joint snake near its stretched pose failed with 50 codebook restarts
    (each one gave up in the same dead end); random probes after 8 codebook starts solve it."""
    import sympy

    from moro import Robot

    rows = [
        (0.1, (-1) ** (i + 1) * sympy.pi / 2, 0.05, sympy.Symbol(f"q{i + 1}")) for i in range(30)
    ]
    snake = Robot(*rows)
    numeric = snake.numeric()
    target = _pinocchio_pose(numeric, np.full(30, 0.1))
    solution = solve_pose_ik(snake, target, random_state=0)
    assert solution.converged
    achieved = _pinocchio_pose(numeric, solution.q)
    assert np.linalg.norm(achieved[:3, 3] - target[:3, 3]) <= 1e-6


def test_blocked_joints_are_left_out_of_the_lm_step(panda):
    """One LM step from a q with joint 4 at its upper limit, pushed further out by the step: the
    adaptive LM (the default's) holds the joint and caps lambda^2 by the error, the plain one
    clips the contract's step."""
    numeric = panda.numeric()
    lower, upper = numeric.joint_limits.T
    q = np.array([0.3, -0.5, 0.2, upper[3], 0.4, 1.6, 0.5])
    target = _pinocchio_pose(numeric, q + np.array([0.02, 0.02, 0.0, 0.1, 0.0, 0.02, 0.0]))
    model, frame = numeric.engine.model, numeric.engine.tool_id
    data = model.createData()
    J = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL)
    pin.forwardKinematics(model, data, q)  # computeFrameJacobian leaves oMi as it was
    E = pin.updateFramePlacement(model, data, frame).actInv(pin.SE3(target))
    r = np.concatenate([E.translation, pin.log3(E.rotation)])
    free_step = np.linalg.solve(J.T @ J + 0.1**2 * np.eye(7), J.T @ r)
    assert free_step[3] > 0  # the plain step pushes joint 4 out
    lam2 = min(0.1, ERROR_DAMPING * math.sqrt(r.dot(r))) ** 2  # the adaptive LM's damping
    assert lam2 < 0.1**2
    free_step_adaptive = np.linalg.solve(J.T @ J + lam2 * np.eye(7), J.T @ r)
    assert free_step_adaptive[3] > 0
    Jb = J.copy()
    Jb[:, 3] = 0.0
    expected = q + np.linalg.solve(Jb.T @ Jb + lam2 * np.eye(7), Jb.T @ r)
    loop = (1, 0.1, 0.5, 1e-12, 1e-12, 5)
    model_ = numeric_model(panda, None)
    box = ik._joint_box(None, model_)
    for restarts, blocks in ((None, True), (0, False)):
        settings = pose_settings("lm", (1.0, 1.0), (1e-6, 1e-6), loop, restarts)
        assert settings.adaptive_lm is blocks
        task = model_.pose_task(target, settings.weights, settings.tolerances)
        attempt = levenberg_marquardt(task, q.copy(), box, settings, False)
        assert attempt.iterations == 1
        if blocks:
            np.testing.assert_allclose(attempt.q, expected, atol=1e-9)
            assert attempt.q[3] == upper[3]
        else:
            np.testing.assert_allclose(attempt.q, box.project(q + free_step), atol=1e-9)


def test_max_time_bounds_the_default_solve(panda):
    far = htmtra(x=5.0)  # out of reach: every restart runs
    solve_pose_ik(panda, far, restarts=0)  # untimed: the first solve builds (compiles) kernels
    start = time.monotonic()
    unbounded = solve_pose_ik(panda, far, max_time=None)
    full = time.monotonic() - start
    assert not unbounded.converged and unbounded.position_error > 4.0  # the best it found
    budget = full / 20
    start = time.monotonic()
    solution = solve_pose_ik(panda, far, max_time=budget)
    elapsed = time.monotonic() - start
    assert not solution.converged and solution.message == ik.MSG_TIME_BUDGET
    assert elapsed < budget + 0.5 * full
    assert solution.iterations < unbounded.iterations
    tiny = solve_pose_ik(panda, far, max_time=1e-9, max_iter=10**6)
    assert tiny.message == ik.MSG_TIME_BUDGET and tiny.iterations == 1


def test_a_solve_does_not_depend_on_the_solves_before_it(panda):
    """The numeric model keeps its pose task and kernel for the next solve of its thread."""
    numeric = panda.numeric()
    targets = _targets(numeric, 6, seed=31)
    forward = [solve_pose_ik(panda, target) for target in targets]
    weighted = solve_pose_ik(panda, targets[0], position_weight=2.0)  # another task
    backward = [solve_pose_ik(panda, target) for target in reversed(targets)]
    assert forward == backward[::-1]
    assert weighted.converged and weighted != forward[0]


def test_a_robot_whose_poses_overflow_gets_a_moro_error_not_a_numpy_warning():
    """Regression: the float32 codebook scores of 1e200 m links warned "overflow in cast"."""
    import warnings

    import sympy

    from moro import Robot
    from moro.abc import q1, q2, q3
    from moro.errors import InvalidValueError

    robot = Robot((1e200, 0, 0, q1), (1e200, sympy.pi / 2, 0, q2), (1.0, 0, 0, q3))
    target = robot.numeric().fk(np.array([0.1, 0.2, 0.3]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidValueError, match="not finite"):
            solve_pose_ik(robot, target)


def test_rotation_scale_and_features_shared_with_the_batch_codebooks(panda):
    from moro._ik import batch
    from moro._ik.codebook import pose_features, rotation_scale

    positions = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]])  # variances 1, 0, 0
    assert rotation_scale(positions, 0.5) == 0.5
    assert rotation_scale(np.zeros((3, 3)), 0.5) == 1.0  # no spread
    assert rotation_scale(np.array([[1e200, 0, 0], [-1e200, 0, 0]]), 0.5) == 1.0  # overflow
    numeric = panda.numeric()
    starts, codebook, scale = batch._codebooks(numeric, batch.CODEBOOK_SIZE, 4)
    poses = numeric.fk(codebook.configurations)
    assert scale == rotation_scale(poses[:, :3, 3], 1.0)
    np.testing.assert_array_equal(codebook.features, pose_features(poses, scale))
    expected = np.concatenate([poses[0, :3, 3], scale * poses[0, :3, :3].ravel()])
    np.testing.assert_array_equal(pose_features(poses[:1], scale)[0], expected)


def test_guesses_take_plain_seeds_as_they_are_and_check_the_others():
    """``Guesses`` passes None and ints >= 0 without the generic check: the same numbers as a
    NumPy integer seed; a bool, a negative int or another object is still refused."""
    from moro._ik.restarts import Guesses
    from moro._ik.solvers import JointBox
    from moro.errors import InvalidTypeError, InvalidValueError

    box = JointBox(np.full(3, -1.0), np.full(3, 2.0), ["r", "r", "p"])
    np.testing.assert_array_equal(Guesses(5).draw(box), Guesses(np.int64(5)).draw(box))
    assert np.all((Guesses(None).draw(box) >= -1.0) & (Guesses(None).draw(box) <= 2.0))
    for bad, error in ((True, InvalidValueError), (-1, InvalidValueError), (1.5, InvalidTypeError)):
        with pytest.raises(error, match="random_state"):
            Guesses(bad)


@pytest.mark.parametrize("x", [0.5, 1e20, 1e36, 1e39])
def test_default_solves_of_near_and_overflowing_targets_emit_no_warnings(panda, x):
    """The first attempt of a compiled kernel runs outside NumPy's ``errstate``: the codebook's
    float32 scores silence their own overflow (targets beyond ~1e36 m), so no solve warns."""
    import warnings

    target = htmtra(x=x, z=0.3)
    model = numeric_model(panda, None)
    codebook = model.pose_codebook(ik._joint_box(None, model))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solution = solve_pose_ik(panda, target, max_time=30.0 if x == 0.5 else 0.5)
        scores = codebook.scores(np.asarray(target, dtype=float))
    assert solution.converged == (x == 0.5)
    assert np.isfinite(scores).all() == (x < 1e39)  # 1e39 m overflows float32
