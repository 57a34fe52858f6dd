"""Thread safety of the numeric robot and of inverse kinematics (hostile inputs B14-B16, B19).

Truth: the same calls made serially in the main thread beforehand. Threads are switched as
often as the interpreter allows (``sys.setswitchinterval(1e-6)``) and started together at a
barrier; every result must equal the serial one bit for bit (IK: the same ``q`` for the same
target and seed).
"""

from __future__ import annotations

import sys
import threading

import numpy as np
import pytest

from moro import robots
from moro.inverse_kinematics import solve_pose_ik

THREADS = 8
CALLS = 2_000  # fk (tool and frame 3), jacobian, rnea, mass_matrix per thread
IK_CALLS = 2_000  # solve_pose_ik per thread (a solve costs some 100 kinematics calls)
BATCH_CALLS = 20  # batch fk (50 rows) and parallel rnea (80 rows) per thread


@pytest.fixture(scope="module")
def ur5():
    return robots.ur5()


def _run_threads(work) -> list:
    """``work(k)`` in THREADS threads started together, switching every microsecond."""
    results: list = [None] * THREADS
    errors: list = []
    barrier = threading.Barrier(THREADS)

    def run(k: int) -> None:
        try:
            barrier.wait()
            results[k] = work(k)
        except Exception as error:  # reported below
            errors.append(error)

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=run, args=(k,)) for k in range(THREADS)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    finally:
        sys.setswitchinterval(interval)
    assert not errors, errors
    return results


def _differences(results: list, expected: list) -> int:
    return sum(
        not np.array_equal(a, b)
        for got, want in zip(results, expected)
        for a, b in zip(got, want, strict=True)
    )


def test_kinematics_and_dynamics_calls_from_threads_equal_serial_calls():
    numeric = robots.puma560().numeric()  # the UR5 model has no masses
    states = np.random.default_rng(0).uniform(-3, 3, (THREADS, 3, CALLS, 6))

    def work(k: int) -> list:
        out = []
        for q, qd, qdd in zip(*states[k]):
            out += [numeric.fk(q), numeric.fk(q, frame=3), numeric.jacobian(q)]
            out += [numeric.rnea(q, qd, qdd), numeric.mass_matrix(q)]
        for i in range(BATCH_CALLS):
            q, qd, qdd = states[k][:, 100 * i : 100 * i + 80]
            out += [numeric.fk(q[:50]), numeric.rnea(q, qd, qdd)]
        return out

    expected = [work(k) for k in range(THREADS)]
    results = _run_threads(work)
    assert len(results[0]) == 5 * CALLS + 2 * BATCH_CALLS
    assert _differences(results, expected) == 0


def test_pose_ik_from_threads_gives_the_serial_solutions(ur5):
    numeric = ur5.numeric()
    rng = np.random.default_rng(1)
    q_true = rng.uniform(-np.pi, np.pi, (THREADS, IK_CALLS, 6))
    targets = numeric.fk(q_true.reshape(-1, 6)).reshape(THREADS, IK_CALLS, 4, 4)

    def work(k: int) -> list:
        solutions = []
        for i, target in enumerate(targets[k]):
            solution = solve_pose_ik(ur5, target, random_state=k * IK_CALLS + i)
            solutions.append((solution.q, solution.converged))
        return [np.asarray(q) for q, _ in solutions] + [[c for _, c in solutions]]

    expected = [work(k) for k in range(THREADS)]
    assert np.mean(expected[0][-1]) > 0.5  # reachable targets: most solves converge
    results = _run_threads(work)
    assert _differences(results, expected) == 0


def test_every_thread_has_its_own_pinocchio_data(ur5):
    numeric = ur5.numeric()
    seen = []
    thread = threading.Thread(target=lambda: seen.append(numeric.data))
    thread.start()
    thread.join()
    assert seen[0] is not numeric.data
    assert numeric.data is numeric.data  # one per thread, kept
    assert numeric.model is numeric.engine.model


def test_numeric_models_of_one_robot_built_from_threads():
    """Threads asking one Robot for numeric models of more parameter sets than its cache keeps
    get the model of their own parameters every time. (The old unlocked cache could raise a
    KeyError between look-up and eviction; that window is too narrow for this test to hit, so
    it guards the results rather than reproducing the race.)"""
    from moro.abc import l1, l2
    from moro.core import NUMERIC_CACHE_SIZE

    arm = robots.planar_2r(l1, l2)
    lengths = [(1.0 + k / 10, 0.5 + k / 20) for k in range(NUMERIC_CACHE_SIZE + 8)]
    q = np.array([0.3, -0.4])

    def work(k: int) -> list:
        return [
            arm.numeric({l1: a, l2: b}).fk(q)[:2, 3] for a, b in lengths[k::2] + lengths[: k % 5]
        ]

    expected_tip = {
        (a, b): np.array([a * np.cos(0.3) + b * np.cos(-0.1), a * np.sin(0.3) + b * np.sin(-0.1)])
        for a, b in lengths
    }
    results = _run_threads(work)
    for k, got in enumerate(results):
        wanted = [expected_tip[pair] for pair in lengths[k::2] + lengths[: k % 5]]
        assert np.allclose(got, wanted, atol=1e-12)
