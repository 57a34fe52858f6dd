"""The compiled single-target closed form (C written by moro._ik.source_syntax, compiled by
moro.adapters.compiled) against its Python twin and Pinocchio.

Truth: Pinocchio's forward kinematics (``numeric.fk``) of every solution, and the written Python
function of the same program (``MORO_COMPILE=0``), which the C function must match to 1e-12 in
the same rows; the pose check against ``se3_array``'s verdict and errors. Tests that need a C
compiler skip without one; the Python path is tested everywhere.
"""

from __future__ import annotations

import shutil
import threading

import numpy as np
import pytest
from _closed_form_robots import random_family_rows, random_pose
from sympy import pi

from moro import Robot, robots
from moro._ik import closed_forms
from moro._ik.analytic import ClosedForm
from moro._model.checks import se3_array
from moro.errors import InvalidValueError
from moro.inverse_kinematics import analytic_pose_ik

needs_compiler = pytest.mark.skipif(
    not (shutil.which("cc") or shutil.which("gcc")), reason="no C compiler on this machine"
)
SAME = 1e-12  # rad, m: the C and Python programs agree to rounding (libm's hypot vs CPython's)


def _solvers(numeric, monkeypatch) -> tuple[ClosedForm, ClosedForm]:
    """A solver with the compiled kernel and a fresh one on the Python function."""
    compiled = ClosedForm(numeric)
    compiled.first_one(np.eye(4))  # loads the kernel
    monkeypatch.setenv("MORO_COMPILE", "0")
    python = ClosedForm(numeric)
    python.first_one(np.eye(4))  # finds none
    monkeypatch.delenv("MORO_COMPILE")
    assert compiled._kernels() is not None and python._kernels() is None
    return compiled, python


def _random_robot(rng, variant: str, convention: str, prismatic_3: bool) -> Robot:
    """A random robot of ``variant`` with base, tool and random (some narrow) limits."""
    rows = random_family_rows(rng, variant, convention, prismatic_3)
    robot = Robot(*rows, convention=convention, base=random_pose(rng), tool=random_pose(rng))
    lower = rng.uniform(-4.0, 1.0, 6)
    limits = np.stack([lower, lower + rng.uniform(2.0, 7.0, 6)], axis=1)
    if prismatic_3:
        limits[2] = (-1.0, 1.0)
    robot.joint_limits = limits.tolist()
    return robot


def _compare(compiled: ClosedForm, python: ClosedForm, numeric, targets, limits=None) -> int:
    """Both paths give the same rows (to SAME) reaching each target by Pinocchio's FK, within
    the limits, and the same first solution; returns the number of solutions."""
    low, high = numeric.joint_limits.T if limits is None else limits
    found = 0
    for target in targets:
        c, p = compiled.solve_one(target, limits), python.solve_one(target, limits)
        assert c.shape == p.shape
        np.testing.assert_allclose(c, p, rtol=0, atol=SAME)
        first_c, first_p = compiled.first_one(target, limits), python.first_one(target, limits)
        if len(c):
            assert np.abs(numeric.fk(c) - target).max() <= 1e-9
            assert ((c >= low) & (c <= high)).all()
            np.testing.assert_allclose(first_c, first_p, rtol=0, atol=SAME)
            np.testing.assert_array_equal(first_c, compiled.solve_one(target, limits, False)[0])
        else:
            assert first_c is None and first_p is None
        found += len(c)
    return found


@needs_compiler
@pytest.mark.parametrize("name", ["ur5", "puma560", "stanford"])
def test_catalogue_robots_compiled_equals_python(name, monkeypatch):
    robot = getattr(robots, name)()
    numeric = robot.numeric()
    compiled, python = _solvers(numeric, monkeypatch)
    rng = np.random.default_rng(31)
    lower, upper = numeric.joint_limits.T
    q = rng.uniform(lower, upper, (60, 6))
    singular = q[:5].copy()
    singular[:, 4] = 0.0  # wrist singular: a free angle, the suspect path (verified by FK)
    assert _compare(compiled, python, numeric, numeric.fk(np.vstack([q, singular]))) > 60
    box = (lower + 0.3, upper - 0.3)  # explicit limits, as solve_pose_ik's box
    _compare(compiled, python, numeric, numeric.fk(q[:20]), box)


@needs_compiler
@pytest.mark.parametrize(
    ("variant", "prismatic_3", "convention"),
    [
        ("intersecting_12", False, "standard"),
        ("intersecting_12", True, "modified"),
        ("parallel_23", False, "modified"),
        ("three_parallel", False, "standard"),
    ],
)
def test_random_robots_compiled_equals_python(variant, prismatic_3, convention, monkeypatch):
    rng = np.random.default_rng([len(variant), prismatic_3, len(convention), 5])
    robot = _random_robot(rng, variant, convention, prismatic_3)
    numeric = robot.numeric()
    compiled, python = _solvers(numeric, monkeypatch)
    limits = numeric.joint_limits
    q = rng.uniform(limits[:, 0], limits[:, 1], (15, 6))
    assert _compare(compiled, python, numeric, numeric.fk(q)) >= 15


def _compare_batches(compiled: ClosedForm, python: ClosedForm, numeric, targets, limits=None):
    """The compiled batch (each pose by the C program, each branch checked by the C forward
    kinematics) against the NumPy one: the same rows (NaN rows too) to rounding, amplified
    near double roots; each row reaching its target by Pinocchio's FK, within the limits; the
    rows of each pose are those of the compiled single-target solve, bit for bit, where it
    verified none by FK (no suspect root)."""
    low, high = numeric.joint_limits.T if limits is None else limits
    c, p = compiled.solve(targets, limits), python.solve(targets, limits)
    assert c.shape == p.shape == (len(targets), 8, 6)
    np.testing.assert_array_equal(np.isnan(c), np.isnan(p))
    np.testing.assert_allclose(c, p, rtol=0, atol=1e-10)
    found = ~np.isnan(c[..., 0])
    reached = numeric.fk(c[found])
    assert np.abs(reached - np.repeat(targets, 8, axis=0)[found.ravel()]).max() <= 1e-9
    assert ((c[found] >= low) & (c[found] <= high)).all()
    for target, rows in zip(targets, c):
        kept, (single, suspect) = (
            rows[~np.isnan(rows[:, 0])],
            compiled._compiled_single_target(target, limits, False),
        )
        if not suspect:
            np.testing.assert_array_equal(kept, single)
    return int(found.sum())


@needs_compiler
@pytest.mark.parametrize("name", ["ur5", "puma560", "stanford"])
def test_catalogue_batches_compiled_equal_numpy(name, monkeypatch):
    numeric = getattr(robots, name)().numeric()
    compiled, python = _solvers(numeric, monkeypatch)
    rng = np.random.default_rng(41)
    lower, upper = numeric.joint_limits.T
    q = rng.uniform(lower, upper, (300, 6))
    assert _compare_batches(compiled, python, numeric, numeric.fk(q)) > 300
    box = (lower + 0.3, upper - 0.3)
    _compare_batches(compiled, python, numeric, numeric.fk(q[:50]), box)


@needs_compiler
def test_random_robot_batch_compiled_equals_numpy(monkeypatch):
    rng = np.random.default_rng(43)
    robot = _random_robot(rng, "intersecting_12", "modified", True)
    numeric = robot.numeric()
    compiled, python = _solvers(numeric, monkeypatch)
    limits = numeric.joint_limits
    q = rng.uniform(limits[:, 0], limits[:, 1], (100, 6))
    assert _compare_batches(compiled, python, numeric, numeric.fk(q)) >= 100


@needs_compiler
def test_singular_batches_are_verified_by_pinocchio(monkeypatch):
    """At a free angle the two paths may take different values of it (each solves the pose):
    every compiled row reaches its target by Pinocchio's FK, and each pose has about as many
    rows as by NumPy."""
    numeric = robots.ur5().numeric()
    compiled, python = _solvers(numeric, monkeypatch)
    q = np.random.default_rng(47).uniform(-3.0, 3.0, (200, 6))
    q[:, 4] = 0.0  # axis 6 parallel to axes 2-4
    targets = numeric.fk(q)
    c, p = compiled.solve(targets), python.solve(targets)
    found = ~np.isnan(c[..., 0])
    reached = numeric.fk(c[found])
    assert np.abs(reached - np.repeat(targets, 8, axis=0)[found.ravel()]).max() <= 1e-9
    assert abs(int(found.sum()) - int((~np.isnan(p[..., 0])).sum())) <= 0.05 * found.sum()


def _near_se3(rng, size: float) -> np.ndarray:
    """A pose whose SE(3) deviation is about ``size`` (rotation, bottom row or both)."""
    T = random_pose(rng)
    T[:3, :3] += rng.normal(0.0, size, (3, 3)) * rng.integers(0, 2)
    T[3] += rng.normal(0.0, size, 4) * rng.integers(0, 2)
    return T


@needs_compiler
def test_the_kernel_refuses_exactly_the_poses_se3_array_refuses():
    """Poses around the tolerance (deviations 1e-10 to 1e-8): the kernel's verdict is
    ``se3_array``'s, on the same sums."""
    solver = ClosedForm(robots.puma560().numeric())
    rng = np.random.default_rng(3)
    verdicts = []
    for size in np.geomspace(1e-10, 1e-8, 400):
        T = _near_se3(rng, size)
        try:
            se3_array(T, "target")
            accepted = True
        except InvalidValueError:
            accepted = False
        assert (solver._compiled_single_target(T, None, False) is not None) == accepted
        verdicts.append(accepted)
    assert 50 < sum(verdicts) < 350  # both verdicts were tested


@pytest.mark.parametrize("compile_kernels", ["1", "0"])
@pytest.mark.parametrize(
    ("target", "word"),
    [
        (np.full((4, 4), np.nan), "finite"),
        (np.diag([1.0, 1.0, 1.0, np.inf]), "finite"),
        (2 * np.eye(4), "homogeneous"),
        (np.diag([1.0, 1.0, -1.0, 1.0]), "homogeneous"),  # det -1
        (np.eye(4) + np.eye(4, k=-3) * 1e-6, "homogeneous"),  # bottom row
        (np.eye(4, dtype=np.float32) * 2, "homogeneous"),
        (np.eye(4, dtype=int) * 2, "homogeneous"),
    ],
)
def test_bad_targets_raise_the_same_errors_on_both_paths(
    target, word, compile_kernels, monkeypatch
):
    monkeypatch.setenv("MORO_COMPILE", compile_kernels)
    numeric = robots.ur5().numeric()
    with pytest.raises(InvalidValueError, match=word) as caught:
        ClosedForm(numeric).solve_target(target, "target")
    with pytest.raises(InvalidValueError) as expected:
        se3_array(target, "target")
    assert str(caught.value) == str(expected.value)


@pytest.mark.parametrize("compile_kernels", ["1", "0"])
def test_any_float64_layout_gives_the_same_solutions(compile_kernels, monkeypatch):
    """A transposed view, a Fortran-ordered copy and a slice of a bigger array are read by
    their values (the kernel takes the entries in C order)."""
    monkeypatch.setenv("MORO_COMPILE", compile_kernels)
    numeric = robots.ur5().numeric()
    solver = ClosedForm(numeric)
    T = numeric.fk([0.1, -0.8, 0.9, 0.3, 0.6, -0.2])
    expected = solver.solve_target(T, "target")
    assert len(expected) == 8
    bigger = np.zeros((6, 6))
    bigger[1:5, 2:6] = T
    for layout in (np.ascontiguousarray(T.T).T, np.asfortranarray(T), bigger[1:5, 2:6]):
        np.testing.assert_array_equal(solver.solve_target(layout, "target"), expected)


def test_a_kernel_that_cannot_be_had_keeps_the_python_path(monkeypatch):
    """A kernel that fails to load (here solve_many) leaves the Python function and NumPy."""
    numeric = robots.ur10().numeric()
    monkeypatch.setattr(closed_forms, "load_batch_rows_kernel", lambda *args: None)
    monkeypatch.setattr(closed_forms, "_COMPILED", {})
    solver = ClosedForm(numeric)
    target = numeric.fk([0.4, -1.1, 1.3, -0.7, 1.2, 0.3])
    solutions = solver.solve_target(target, "target")
    assert solver._kernels() is None and len(solutions) == 8
    assert np.abs(numeric.fk(solutions) - target).max() <= 1e-9


@needs_compiler
def test_threads_call_one_kernel_at_once():
    """The kernel keeps no state and each thread has its own output buffer: 8 threads solving
    different targets at once get the serial results bit for bit."""
    numeric = robots.puma560().numeric()
    solver = ClosedForm(numeric)
    rng = np.random.default_rng(8)
    lower, upper = numeric.joint_limits.T
    targets = numeric.fk(rng.uniform(lower, upper, (8, 40, 6)).reshape(-1, 6)).reshape(8, 40, 4, 4)
    serial = [[solver.solve_target(T, "target") for T in row] for row in targets]
    results: list = [None] * 8
    barrier = threading.Barrier(8)

    def run(k: int) -> None:
        barrier.wait()
        results[k] = [solver.solve_target(T, "target") for _ in range(5) for T in targets[k]]

    threads = [threading.Thread(target=run, args=(k,)) for k in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for k in range(8):
        for index, q in enumerate(results[k]):
            np.testing.assert_array_equal(q, serial[k][index % 40])


def test_public_call_on_both_paths(monkeypatch):
    """analytic_pose_ik of one target: the same solutions with kernels on and off."""
    robot = robots.puma560()
    robot.joint_limits = [(-pi, pi)] * 6
    target = robot.numeric().fk([0.3, -0.5, 0.4, 0.7, 0.9, -0.4])
    on = analytic_pose_ik(robot, target)
    monkeypatch.setenv("MORO_COMPILE", "0")
    robot = robots.puma560()  # a fresh robot: its solver is made with kernels off
    robot.joint_limits = [(-pi, pi)] * 6
    off = analytic_pose_ik(robot, target)
    assert on.shape == off.shape == (8, 6)
    np.testing.assert_allclose(on, off, rtol=0, atol=SAME)
