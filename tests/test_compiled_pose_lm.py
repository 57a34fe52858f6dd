"""The compiled LM attempt of pose IK (``moro._ik.compiled_lm``, ``adapters/pose_lm.c``) against
the Python kernel it replaces (``levenberg_marquardt``) and Pinocchio's forward kinematics.

Both paths take the same steps: the same iterations and message, q equal to ~1e-10 on
well-conditioned targets (rounding differs: C loops against NumPy and LAPACK). Tests that need
the compiler skip on a machine without one; the Python path is tested with ``MORO_COMPILE=0``.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import moro.inverse_kinematics as ik
from moro import robots
from moro._ik import compiled_lm
from moro._ik.compiled_lm import COMPILED_MAX_ITER, CompiledPoseLM, compiled_pose_lm
from moro._ik.restarts import RESTART_DAMPING
from moro._ik.solvers import JointBox, levenberg_marquardt
from moro._ik.tasks import PinocchioPoseTask
from moro._numeric.resolver import numeric_model
from moro.adapters.compiled import compiled_kernels_enabled

needs_compiler = pytest.mark.skipif(
    not compiled_kernels_enabled(), reason="no C compiler (or MORO_COMPILE=0)"
)
TOLERANCE = 1e-6


def _settings(restarts=None, **loop):
    values = {"max_iter": None, "damping": 1.0, "damping_scale": 0.5, "step_tol": 1e-12}
    values.update(loop)
    loop = (*values.values(), 1e-12, 5)
    return ik.pose_settings("lm", (1.0, 1.0), (TOLERANCE, TOLERANCE), loop, restarts)


def _setup(robot, target, limits=None):
    model = numeric_model(robot, None)
    box = ik._joint_box(limits, model)
    settings = _settings()
    task = model.pose_task(target, settings.weights, settings.tolerances)
    return model, box, settings, task


def _targets(robot, count, seed):
    numeric = robot.numeric()
    lower, upper = numeric.joint_limits.T
    return numeric.fk(np.random.default_rng(seed).uniform(lower, upper, (count, numeric.dof)))


def _pinocchio_errors(robot, q, target) -> tuple[float, float]:
    """Position (m) and orientation (rad) error of ``q`` by Pinocchio's own FK."""
    numeric = robot.numeric()
    model, frame = numeric.engine.model, numeric.engine.tool_id
    data = model.createData()
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    pose = pin.updateFramePlacement(model, data, frame)
    position = np.linalg.norm(target[:3, 3] - pose.translation)
    return position, np.linalg.norm(pin.log3(target[:3, :3] @ pose.rotation.T))


def _both(robot, target, q, settings_of=lambda s: s, give_up=True, limits=None):
    """The compiled and the Python attempt from ``q`` (a fresh task each)."""
    model, box, settings, task = _setup(robot, target, limits)
    settings = settings_of(settings.adjusted(damping=settings.damping * RESTART_DAMPING))
    kernel = compiled_pose_lm(model, robot, None)
    compiled = kernel(task, box.project(q), box, settings, give_up)
    task = model.pose_task(target, settings.weights, settings.tolerances)
    python = levenberg_marquardt(task, box.project(q), box, settings, give_up)
    return compiled, python


def _same_steps(compiled, python, atol):
    assert (compiled.iterations, compiled.message) == (python.iterations, python.message)
    assert compiled.converged == python.converged
    np.testing.assert_allclose(compiled.q, python.q, rtol=0, atol=atol)
    assert compiled.error == pytest.approx(python.error, rel=1e-6, abs=1e-12)


@needs_compiler
@pytest.mark.parametrize(
    # the Panda is redundant: rounding moves q along the null space of J by up to ~1e-9
    ("name", "atol"),
    [("panda", 1e-8), ("stanford", 1e-12), ("puma560", 1e-12)],
)
def test_compiled_attempts_take_the_python_steps(name, atol):
    robot = getattr(robots, name)()
    numeric = robot.numeric()
    lower, upper = numeric.joint_limits.T
    rng = np.random.default_rng(4)
    converged = 0
    for target in _targets(robot, 12, seed=21):
        q = rng.uniform(lower, upper)  # a random start
        compiled, python = _both(robot, target, q)
        if compiled.converged and python.converged:
            converged += 1
            _same_steps(compiled, python, atol)
            position, orientation = _pinocchio_errors(robot, compiled.q, target)
            assert position <= TOLERANCE and orientation <= TOLERANCE
        else:  # an attempt that gives up: the same steps, to the rounding of a longer path
            assert (compiled.iterations, compiled.message) == (python.iterations, python.message)
        assert ((compiled.q >= lower - 1e-12) & (compiled.q <= upper + 1e-12)).all()
    assert converged >= 3


@needs_compiler
def test_compiled_attempt_at_the_joint_limits_holds_the_same_joints():
    """Tight limits: steps push joints onto and against their limits (held, re-solved)."""
    panda = robots.panda()
    numeric = panda.numeric()
    middle = numeric.joint_limits.mean(axis=1)
    limits = [(m - 0.3, m + 0.3) for m in middle]
    q_star = middle + np.array([0.29, -0.25, 0.2, 0.28, -0.29, 0.1, 0.25])
    target = numeric.fk(q_star)
    held = 0
    for start in (middle - 0.3, middle + 0.3, middle):
        compiled, python = _both(panda, target, start, limits=limits, give_up=False)
        _same_steps(compiled, python, atol=1e-9)
        held += int(np.isclose(np.abs(compiled.q - middle), 0.3).any())
        if compiled.converged:
            position, orientation = _pinocchio_errors(panda, compiled.q, target)
            assert position <= TOLERANCE and orientation <= TOLERANCE
    assert held >= 1  # some attempt ended with a joint at a limit


@needs_compiler
@pytest.mark.parametrize("angle", [math.pi - 1e-3, math.pi - 0.02, math.pi])
def test_compiled_residual_near_a_half_turn_is_pinocchio_log3(angle):
    """A start whose orientation error is about pi: the first iterations agree."""
    panda = robots.panda()
    numeric = panda.numeric()
    q = numeric.joint_limits.mean(axis=1)
    target = numeric.fk(q)
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    target[:3, :3] = target[:3, :3] @ pin.exp3(angle * axis)
    for max_iter in (1, 2):
        compiled, python = _both(
            panda, target, q, settings_of=lambda s, m=max_iter: s.adjusted(max_iter=m)
        )
        _same_steps(compiled, python, atol=1e-8)


@needs_compiler
def test_default_solves_use_the_compiled_kernel_and_agree_with_python(monkeypatch):
    panda = robots.panda()
    targets = _targets(panda, 6, seed=8)
    compiled = [ik.solve_pose_ik(panda, target) for target in targets]
    model = numeric_model(panda, None)
    assert isinstance(compiled_pose_lm(model, panda, None), CompiledPoseLM)
    monkeypatch.setenv("MORO_COMPILE", "0")
    fresh = robots.panda()  # a fresh numeric robot: its kernel is looked up anew
    assert compiled_pose_lm(numeric_model(fresh, None), fresh, None) is None
    python = [ik.solve_pose_ik(fresh, target) for target in targets]
    for target, a, b in zip(targets, compiled, python):
        assert a.converged and b.converged
        assert (a.iterations, a.message) == (b.iterations, b.message)
        np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-7)  # redundant: null-space drift
        for solution in (a, b):
            position, orientation = _pinocchio_errors(panda, solution.q, target)
            assert position <= TOLERANCE and orientation <= TOLERANCE


def test_python_path_without_kernels_solves_the_default(monkeypatch):
    """``MORO_COMPILE=0`` (or no compiler): no kernel, the Python LM solves, Pinocchio agrees."""
    monkeypatch.setenv("MORO_COMPILE", "0")
    panda = robots.panda()
    assert compiled_pose_lm(numeric_model(panda, None), panda, None) is None
    for target in _targets(panda, 4, seed=9):
        solution = ik.solve_pose_ik(panda, target)
        position, orientation = _pinocchio_errors(panda, solution.q, target)
        assert solution.converged and position <= TOLERANCE and orientation <= TOLERANCE


@needs_compiler
def test_only_the_plain_pose_task_runs_compiled(monkeypatch):
    panda = robots.panda()
    target = _targets(panda, 1, seed=2)[0]
    model, box, settings, task = _setup(panda, target)
    assert CompiledPoseLM.handles(task, settings)
    weighted = model.pose_task(target, (2.0, 1.0), settings.tolerances)
    assert not CompiledPoseLM.handles(weighted, settings)
    long = _settings(max_iter=COMPILED_MAX_ITER + 1)
    assert not CompiledPoseLM.handles(task, long)
    newton = ik.pose_settings("newton", (1.0, 1.0), (1e-6, 1e-6), (None, 1, 0.5, 0, 0, 5), 0)
    assert not CompiledPoseLM.handles(task, newton)
    monkeypatch.setattr(compiled_lm, "COMPILED_MAX_DOF", 6)  # longer chains stay in Python
    assert not CompiledPoseLM.handles(task, settings)


@needs_compiler
def test_a_time_budget_spent_during_a_compiled_attempt_is_reported():
    panda = robots.panda()
    target = _targets(panda, 1, seed=3)[0]
    model, box, settings, task = _setup(panda, target)
    kernel = compiled_pose_lm(model, panda, None)
    expired = settings.adjusted(max_iter=2, deadline=0.0)  # time.monotonic() is past 0
    attempt = kernel(task, box.project(np.zeros(7)), box, expired, False)
    assert not attempt.converged and attempt.message == ik.MSG_TIME_BUDGET


@needs_compiler
def test_compiled_solves_on_threads_equal_serial_solves():
    from concurrent.futures import ThreadPoolExecutor

    panda = robots.panda()
    targets = _targets(panda, 16, seed=12)
    serial = [ik.solve_pose_ik(panda, target) for target in targets]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda target: ik.solve_pose_ik(panda, target), targets))
    assert threaded == serial


def test_joint_box_packs_its_limits_for_the_kernels():
    box = JointBox(np.array([-1.0, -4.0, 0.0]), np.array([1.0, 4.0, 0.5]), ["r", "r", "p"])
    expected = [-1, -4, 0, 1, 4, 0.5, 1, 0, 1, 1, 1, 0]  # lower, upper, stops, revolute
    np.testing.assert_array_equal(box.packed_limits, expected)


@needs_compiler
def test_a_thread_work_array_follows_the_task_and_the_limits_of_each_call():
    """The kernel rewrites the task's tolerances and the limits it keeps in a thread's work
    array only for another task or box: attempts that alternate tasks (tolerances) and boxes
    (limits) equal attempts each made on a fresh kernel."""
    robot = robots.panda()
    q_target = np.array([0.3, 0.5, -0.2, -1.5, 0.4, 1.2, 0.3])
    target = robot.numeric().fk(q_target)
    model = numeric_model(robot, None)
    own = ik._joint_box(None, model)
    narrow = ik._joint_box([(lo / 2, hi / 2) for lo, hi in model.joint_limits], model)
    loop = (None, 1.0, 0.5, 1e-12, 1e-12, 5)
    tolerances = [(TOLERANCE, TOLERANCE), (1e-3, 1e-2)]
    settings = [ik.pose_settings("lm", (1.0, 1.0), tol, loop, None) for tol in tolerances]
    q = q_target + 0.1
    shared = compiled_pose_lm(model, robot, None)
    outcomes = set()
    for tol, setting in list(zip(tolerances, settings)) * 2:
        for box in (own, narrow, own):
            task = PinocchioPoseTask(model, (1.0, 1.0), tol).retarget(target)
            fresh = CompiledPoseLM(shared._function, shared._chain, 7, shared._parent)
            expected = fresh(task, box.project(q), box, setting, False)
            got = shared(task, box.project(q), box, setting, False)
            assert (got.iterations, got.message, got.converged) == (
                expected.iterations,
                expected.message,
                expected.converged,
            )
            np.testing.assert_array_equal(got.q, expected.q)
            outcomes.add((got.iterations, got.converged, tuple(got.q.round(6))))
    assert len(outcomes) > 2  # the tolerances and the limits change the attempts
