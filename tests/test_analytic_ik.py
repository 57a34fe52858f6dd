"""Tests of the closed-form pose IK (moro.inverse_kinematics.analytic_pose_ik, ik_family).

Independent answers: Pinocchio's forward kinematics of every returned solution (the numeric
robot, not the solver's own check), the joint values the targets were made from (found among
the solutions), and the converged results of the numeric solver from 200 random seeds (the same
set as the closed form's for generic UR5 and Puma 560 targets).
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from _closed_form_robots import random_family_rows, random_pose
from sympy import pi, symbols

from moro import Robot, robots
from moro.abc import q1, q2, q3, q4, q5, q6
from moro.errors import InvalidValueError, MissingParameterError, UnsupportedRobotError
from moro.inverse_kinematics import analytic_pose_ik, ik_family, solve_pose_ik
from moro.transformations import htmtra

CATALOGUE = {
    "puma560": "spherical_wrist",
    "stanford": "spherical_wrist",
    "ur5": "three_parallel",
    "ur5e": "three_parallel",
    "ur10": "three_parallel",
}


def _angle_difference(a: np.ndarray, b: np.ndarray, revolute: np.ndarray) -> np.ndarray:
    """``|a - b|`` per joint, revolute joints modulo 2 pi."""
    difference = np.abs(a - b)
    wrapped = np.abs(np.angle(np.exp(1j * (a - b))))
    return np.where(revolute, wrapped, difference)


def _revolute(robot) -> np.ndarray:
    return np.array([kind == "revolute" for kind in (j.kind for j in robot.numeric().chain.joints)])


def _check_solutions(robot, q_true: np.ndarray, targets: np.ndarray) -> None:
    """Every solution hits its target by Pinocchio's FK to 1e-9, lies within the limits, and
    the joint values a target was made from are among its solutions."""
    numeric = robot.numeric()
    lower, upper = numeric.joint_limits.T
    revolute = _revolute(robot)
    branches = analytic_pose_ik(robot, targets)
    assert branches.shape == (len(targets), 8, 6)
    for q_star, target, rows in zip(q_true, targets, branches):
        solutions = rows[~np.isnan(rows).any(axis=1)]
        assert np.isnan(rows[np.isnan(rows).any(axis=1)]).all()  # whole rows, never entries
        assert len(solutions) >= 1
        reached = numeric.fk(solutions)
        assert np.abs(reached - target).max() <= 1e-9
        assert ((solutions >= lower) & (solutions <= upper)).all()
        gaps = _angle_difference(solutions, q_star, revolute).max(axis=1)
        assert gaps.min() < 1e-7


@pytest.mark.parametrize("name", sorted(CATALOGUE))
def test_catalogue_robots(name):
    robot = getattr(robots, name)()
    assert robot.ik_family == CATALOGUE[name] == ik_family(robot)
    rng = np.random.default_rng(7)
    lower, upper = robot.numeric().joint_limits.T
    q_true = rng.uniform(lower, upper, (40, 6))
    targets = robot.numeric().fk(q_true)
    _check_solutions(robot, q_true, targets)
    for target, rows in zip(targets, analytic_pose_ik(robot, targets)):  # the compiled path
        single = analytic_pose_ik(robot, target)
        np.testing.assert_allclose(single, rows[~np.isnan(rows).any(axis=1)], atol=1e-9)
        assert np.abs(robot.numeric().fk(single) - target).max() <= 1e-9


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize(
    ("family", "variant", "prismatic_3"),
    [
        ("spherical_wrist", "intersecting_12", False),
        ("spherical_wrist", "intersecting_12", True),
        ("spherical_wrist", "parallel_23", False),
        ("three_parallel", "three_parallel", False),
    ],
)
def test_random_robots_of_each_family(family, variant, prismatic_3, convention):
    rng = np.random.default_rng([len(variant), prismatic_3, len(convention)])
    for _ in range(3):
        rows = random_family_rows(rng, variant, convention, prismatic_3)
        robot = Robot(*rows, convention=convention, base=random_pose(rng), tool=random_pose(rng))
        if prismatic_3:
            robot.joint_limits = [(-pi, pi)] * 2 + [(-1, 1)] + [(-pi, pi)] * 3
        assert robot.ik_family == family
        lower, upper = robot.numeric().joint_limits.T
        q_true = rng.uniform(lower, upper, (15, 6))
        _check_solutions(robot, q_true, robot.numeric().fk(q_true))


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize(
    ("variant", "prismatic_3"),
    [("intersecting_12", False), ("intersecting_12", True), ("parallel_23", False),
     ("three_parallel", False)],
)  # fmt: skip
def test_single_target_function_matches_the_batch_path(
    variant, prismatic_3, convention, monkeypatch
):
    """The single-target program (wrap and limits where each joint is made; compiled when a
    compiler is there) gives the NumPy batch path's solutions (limits applied at the end): the
    same rows in the same order, within the limits, reaching the target by Pinocchio's FK."""
    from moro._ik.analytic import ClosedForm, closed_form

    rng = np.random.default_rng([len(variant), prismatic_3, len(convention), 13])
    # one random robot per case (it writes four single-target functions, ~0.5 s each)
    rows = random_family_rows(rng, variant, convention, prismatic_3)
    robot = Robot(*rows, convention=convention, base=random_pose(rng), tool=random_pose(rng))
    lower = rng.uniform(-4.0, 1.0, 6)
    limits = np.stack([lower, lower + rng.uniform(2.0, 7.0, 6)], axis=1)  # some narrow
    if prismatic_3:
        limits[2] = (-1.0, 1.0)
    robot.joint_limits = limits.tolist()
    numeric = robot.numeric()
    q_true = rng.uniform(limits[:, 0], limits[:, 1], (15, 6))
    targets = numeric.fk(q_true)
    box = (limits[:, 0] + 0.3, limits[:, 1] - 0.3)  # explicit limits (solve_pose_ik's box)
    solver = closed_form(numeric)
    monkeypatch.setenv("MORO_COMPILE", "0")
    arrays = ClosedForm(numeric)  # the NumPy batch path: it finds no kernel on its first solve
    arrays.solve(targets[:1])
    monkeypatch.delenv("MORO_COMPILE")
    for bounds in (None, box):
        batch = arrays.solve(targets, bounds)
        for target, branches in zip(targets, batch):
            single = solver.solve_one(target, bounds)
            kept = branches[~np.isnan(branches).any(axis=1)]
            assert single.shape == kept.shape
            # one formula, two evaluation orders: rounding, amplified near double roots
            np.testing.assert_allclose(single, kept, rtol=0, atol=1e-10)
            if len(single):
                assert np.abs(numeric.fk(single) - target).max() <= 1e-9
                low, high = limits.T if bounds is None else bounds
                assert ((single >= low) & (single <= high)).all()
                first = solver.first_one(target, bounds)
                np.testing.assert_array_equal(first, solver.solve_one(target, bounds, False)[0])
            else:
                assert solver.first_one(target, bounds) is None


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("flipped", [(1,), (2,), (1, 2)])
def test_ur_type_robots_with_parallel_axes_turned_over(flipped, convention):
    """Axes 2-3 or 3-4 parallel with opposite directions (alpha = pi): joint 4 from the
    direction in the plane of axes 2-4 with the signs of the turned-over frames."""
    rng = np.random.default_rng([len(flipped), flipped[0], len(convention)])
    link = (lambda k: k) if convention == "standard" else (lambda k: k + 1)
    rows = [list(row) for row in random_family_rows(rng, "three_parallel", convention, False)]
    for k in flipped:
        rows[link(k)][1] = pi
    robot = Robot(*map(tuple, rows), convention=convention, base=random_pose(rng))
    assert robot.ik_family == "three_parallel"
    q_true = rng.uniform(-math.pi, math.pi, (15, 6))
    targets = robot.numeric().fk(q_true)
    _check_solutions(robot, q_true, targets)
    for target in targets:
        single = analytic_pose_ik(robot, target)
        assert np.abs(robot.numeric().fk(single) - target).max() <= 1e-9


def _numeric_solution_set(robot, target, seeds: int) -> list[np.ndarray]:
    """The distinct converged results of the numeric solver from ``seeds`` random guesses."""
    found: list[np.ndarray] = []
    revolute = _revolute(robot)
    for seed in range(seeds):
        solution = solve_pose_ik(robot, target, random_state=seed, restarts=0, max_iter=200)
        if not solution.converged:
            continue
        q = np.array(solution.q)
        if all(_angle_difference(q, other, revolute).max() > 1e-4 for other in found):
            found.append(q)
    return found


@pytest.mark.parametrize(
    ("name", "q_star"),
    [
        ("ur5", [0.4, -1.1, 1.3, -0.7, 1.2, 0.3]),
        ("puma560", [0.3, -0.5, 0.4, 0.7, 0.9, -0.4]),
    ],
)
def test_closed_form_set_equals_the_numeric_solutions_from_200_seeds(name, q_star):
    robot = getattr(robots, name)()
    robot.joint_limits = [(-pi, pi)] * 6  # every branch inside the limits: 8 solutions
    target = robot.numeric().fk(q_star)
    closed = analytic_pose_ik(robot, target)
    numeric = _numeric_solution_set(robot, target, 200)
    revolute = _revolute(robot)
    assert len(closed) == len(numeric) == 8
    for q in numeric:
        assert min(_angle_difference(q, c, revolute).max() for c in closed) < 1e-5


def test_single_target_gives_the_distinct_branches_in_order():
    robot = robots.ur5()
    target = robot.numeric().fk([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    single = analytic_pose_ik(robot, target)
    branches = analytic_pose_ik(robot, target[None])[0]
    kept = branches[~np.isnan(branches).any(axis=1)]
    np.testing.assert_allclose(single, kept, atol=1e-9)  # compiled floats against NumPy
    assert single.shape == (8, 6)
    np.testing.assert_allclose(single[0], [0.1, 0.2, 0.3, 0.4, 0.5, 0.6], atol=1e-9)


def test_unreachable_and_outside_the_limits():
    robot = robots.ur5()
    assert analytic_pose_ik(robot, htmtra(x=3.0)).shape == (0, 6)
    far = analytic_pose_ik(robot, np.stack([np.asarray(htmtra(x=3.0), dtype=float)] * 2))
    assert far.shape == (2, 8, 6) and np.isnan(far).all()
    q_star = np.array([0.5, -1.0, 1.2, -0.3, 0.8, 0.2])
    target = robot.numeric().fk(q_star)
    robot.joint_limits = [(0.0, 1.0)] + [(-2 * pi, 2 * pi)] * 5  # keeps the shoulder at 0.5
    solutions = analytic_pose_ik(robot, target)
    assert 1 <= len(solutions) < 8 and (solutions[:, 0] >= 0).all()


def test_angles_are_shifted_into_the_limits():
    robot = robots.puma560()
    robot.joint_limits = [(0, 2 * pi)] * 6
    q_star = np.array([0.3, -0.5, 0.4, 0.7, 0.9, -0.4])
    target = robot.numeric().fk(q_star)
    solutions = analytic_pose_ik(robot, target)
    assert len(solutions) and ((solutions >= 0) & (solutions <= 2 * math.pi)).all()
    assert np.abs(solutions - np.mod(q_star, 2 * math.pi)).max(axis=1).min() < 1e-9


@pytest.mark.parametrize("compile_kernels", ["1", "0"])
def test_a_wrist_angle_outside_the_limits_drops_its_own_branch_only(compile_kernels, monkeypatch):
    """Regression: the Stanford arm's joint 4 of wrist root 0 is computed before the wrist
    roots; with it outside narrow limits the single-target program skipped both wrist roots,
    losing the root-1 solution (joint 4 shifted by pi, inside) that the batch path finds."""
    monkeypatch.setenv("MORO_COMPILE", compile_kernels)
    robot = robots.stanford()
    robot.joint_limits = [(-2.8, 2.8)] * 2 + [(0.3048, 1.27)] + [(-2.8, 2.8)] * 3
    q_star = np.array([-2.39223987, -0.64402592, 0.63184442, 0.2289779, -1.81502569, -0.6817261])
    target = robot.numeric().fk(q_star)
    solutions = analytic_pose_ik(robot, target)
    assert np.abs(solutions - q_star).max(axis=1).min() < 1e-7
    branches = analytic_pose_ik(robot, target[None])[0]
    np.testing.assert_allclose(solutions, branches[~np.isnan(branches[:, 0])], atol=1e-10)


@pytest.mark.parametrize(
    ("name", "q_star"),
    [
        ("ur5", [0.4, -1.1, 1.3, -0.7, 0.0, 0.3]),  # wrist singular: axis 6 parallel to axes 2-4
        ("puma560", [0.3, -0.5, 0.4, 0.7, 0.0, -0.4]),  # wrist singular: axes 4 and 6 aligned
        ("stanford", [0.3, -0.5, 0.8, 0.7, 0.0, -0.4]),
    ],
)
def test_singular_poses_still_give_verified_solutions(name, q_star):
    robot = getattr(robots, name)()
    target = robot.numeric().fk(q_star)
    solutions = analytic_pose_ik(robot, target)
    assert len(solutions) >= 1 and not np.isnan(solutions).any()
    assert np.abs(robot.numeric().fk(solutions) - target).max() <= 1e-9


def test_symbolic_geometry_through_parameters():
    d1, a2 = symbols("d1 a2")
    robot = Robot(
        (0, pi / 2, d1, q1),
        (a2, 0, 0, q2),
        (-0.39, 0, 0, q3),
        (0, pi / 2, 0.11, q4),
        (0, -pi / 2, 0.09, q5),
        (0, 0, 0.08, q6),
    )
    values = {d1: 0.089, a2: -0.425}
    assert ik_family(robot, parameters=values) == "three_parallel"
    q_star = np.array([0.2, -0.8, 0.9, 0.1, 0.6, -0.2])
    target = robot.numeric(values).fk(q_star)
    solutions = analytic_pose_ik(robot, target, parameters=values)
    assert np.abs(robot.numeric(values).fk(solutions) - target).max() <= 1e-9
    with pytest.raises(MissingParameterError, match="a2, d1"):
        analytic_pose_ik(robot, target)


def test_a_numeric_robot_is_accepted():
    numeric = robots.puma560().numeric()
    target = numeric.fk([0.3, -0.5, 0.4, 0.7, 0.9, -0.4])
    assert ik_family(numeric) == "spherical_wrist"
    assert len(analytic_pose_ik(numeric, target)) >= 1


@pytest.mark.parametrize(
    ("robot", "words"),
    [
        (robots.panda(), ["7 joints, not 6"]),
        (
            Robot(*[(0.3, 1.0, 0.2, q) for q in (q1, q2, q3, q4, q5, q6)]),
            ["not a spherical wrist", "axes 4 and 5 pass", "not UR-type", "axes 2, 3, 4 are not"],
        ),
        (
            Robot(
                (0, pi / 2, 0.2, q1),
                (0.4, 0, 0, q2),
                (0.3, 0, 0, q3),
                (0.1, pi / 2, 0.1, q4),
                (0.2, -pi / 2, 0.1, q5),
                (0, 0, 0.1, q6),
            ),
            ["axes 5 and 6 do not meet"],
        ),
    ],
)
def test_unsupported_robots_say_which_condition_fails(robot, words):
    assert robot.ik_family is None
    with pytest.raises(UnsupportedRobotError) as caught:
        analytic_pose_ik(robot, np.eye(4))
    for word in words:
        assert word in str(caught.value)
    assert isinstance(caught.value, ValueError)


@pytest.mark.parametrize(
    ("target", "word"),
    [
        (np.eye(3), "shape"),
        (np.full((4, 4), np.nan), "finite"),
        (2 * np.eye(4), "homogeneous"),
        (np.stack([np.eye(4), 2 * np.eye(4)]), "target[1]"),
        (np.zeros((0, 4, 4)), "N >= 1"),
        ("pose", "target"),
    ],
)
def test_bad_targets_are_refused(target, word):
    with pytest.raises(InvalidValueError, match=word.replace("[", r"\[").replace("]", r"\]")):
        analytic_pose_ik(robots.ur5(), target)


def test_robots_of_one_geometry_share_the_single_target_function():
    from moro._ik.analytic import closed_form

    def function(robot):
        return closed_form(robot.numeric()).solver.single_target((False,) * 6)

    assert function(robots.ur5()) is function(robots.ur5())
    assert function(robots.ur10()) is not function(robots.ur5())


@pytest.mark.skipif(
    not (shutil.which("cc") or shutil.which("gcc")), reason="no C compiler on this machine"
)
def test_robots_of_one_geometry_share_the_compiled_kernel():
    from moro._ik.analytic import closed_form

    def kernel(robot):
        return closed_form(robot.numeric()).solver.kernels()

    assert kernel(robots.ur5()) is kernel(robots.ur5()) is not None
    assert kernel(robots.ur10()) is not kernel(robots.ur5())
