"""Benchmark of moro's pose IK against roboticstoolbox-python's C++ ``ik_LM``, in one process.

Run by hand (not part of the test suite)::

    python tests/benchmarks/bench_ik_peers.py [N]          # the table, N = 200 targets
    python tests/benchmarks/bench_ik_peers.py --success M  # success of the defaults on M

roboticstoolbox-python is a benchmark-only comparison, never a dependency: install it in a
separate environment with moro (``python3 -m venv /tmp/rtbvenv && /tmp/rtbvenv/bin/pip install
roboticstoolbox-python && /tmp/rtbvenv/bin/pip install -e .``) and run this script with that
Python; without it the rtb column is left out.

For each robot (UR5, Puma 560, Panda, moro's catalogue) the targets are the FK of uniform
random joint values within the limits. The rtb robot is a fresh ``DHRobot`` built from moro's
own DH numbers and tool (so both solve the same robot; PITFALLS: never a ``nofriction()``
copy), and its ``ik_LM`` runs with ``tol=5e-13`` (its tolerance applies to ``0.5 e^T e``) and
its joint limits. Every result of every column is verified by moro's FK: success means within
1e-6 m and 1e-6 rad of the target. Columns: ``closed form`` (``analytic_pose_ik``, one target
per call, success = at least one solution), ``default`` (``solve_pose_ik(robot, T)`` with every
default, a fresh random guess per target), ``batch`` (``solve_pose_ik_batch`` on all targets,
time per target of the fastest of 3 calls after an untimed call on two targets, when moro has
it) and ``rtb ik_LM``. A
time is the median over the targets of the fastest of 3 identical calls (the machine may be
shared: compare columns of one run).
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from moro import robots
from moro.inverse_kinematics import analytic_pose_ik, solve_pose_ik

ROBOTS = {"UR5": robots.ur5, "Puma 560": robots.puma560, "Panda": robots.panda}
TOLERANCE = 1e-6  # m and rad
RTB_TOL = 5e-13  # rtb's tolerance on 0.5 e^T e for 1e-6 m and 1e-6 rad
REPEATS = 3


def reached(numeric, q, target: np.ndarray) -> bool:
    """Whether moro's FK of ``q`` is within TOLERANCE (m, rad) of ``target``."""
    q = np.asarray(q, dtype=float)
    if q.shape != (numeric.dof,) or not np.isfinite(q).all():
        return False
    lower, upper = numeric.joint_limits.T
    if (q < lower - 1e-9).any() or (q > upper + 1e-9).any():
        return False
    T = numeric.fk(q)
    position = np.linalg.norm(T[:3, 3] - target[:3, 3])
    cosine = (np.trace(T[:3, :3].T @ target[:3, :3]) - 1) / 2
    return position <= TOLERANCE and math.acos(min(1.0, max(-1.0, cosine))) <= TOLERANCE


def rtb_robot(robot):
    """A fresh roboticstoolbox ``DHRobot`` with moro's DH numbers, limits and tool."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    numeric = robot.numeric()
    modified = robot.convention == "modified"
    links = []
    for row, (lower, upper) in zip(robot.dh_rows, numeric.joint_limits):
        a, alpha, d = float(row.a), float(row.alpha), float(row.d) if row.joint_type == "r" else 0
        kind = rtb.RevoluteMDH if modified else rtb.RevoluteDH
        links.append(kind(a=a, alpha=alpha, d=d, qlim=[lower, upper]))
    tool = SE3(np.array(robot.tool, dtype=float))
    base = SE3(np.array(robot.base, dtype=float))
    return rtb.DHRobot(links, tool=tool, base=base, name=f"moro {robot}")


def _fastest(call) -> tuple[float, object]:
    best, result = math.inf, None
    for _ in range(REPEATS):
        start = time.perf_counter()
        result = call()
        best = min(best, time.perf_counter() - start)
    return best, result


def _column(name: str, times: list, successes: list) -> dict:
    return {
        "column": name,
        "success": 100.0 * np.mean(successes),
        "median_ms": 1e3 * float(np.median(times)),
    }


def _moro_columns(robot, targets: np.ndarray) -> list[dict]:
    numeric = robot.numeric()
    rows = []
    if robot.ik_family is not None:
        times, ok = [], []
        for target in targets:
            elapsed, solutions = _fastest(lambda: analytic_pose_ik(robot, target))
            times.append(elapsed)
            ok.append(len(solutions) > 0 and all(reached(numeric, q, target) for q in solutions))
        rows.append(_column("moro closed form", times, ok))
    times, ok = [], []
    for k, target in enumerate(targets):
        elapsed, solution = _fastest(lambda: solve_pose_ik(robot, target, random_state=k))
        times.append(elapsed)
        ok.append(solution.converged and reached(numeric, solution.q, target))
    rows.append(_column("moro default solve_pose_ik", times, ok))
    import moro.inverse_kinematics as ik

    if hasattr(ik, "solve_pose_ik_batch"):
        ik.solve_pose_ik_batch(robot, targets[:2], random_state=0)  # per-robot set-up, untimed
        elapsed, result = _fastest(lambda: ik.solve_pose_ik_batch(robot, targets, random_state=0))
        elapsed /= len(targets)
        q = result[0] if isinstance(result, tuple) else result.q
        ok = [reached(numeric, qk, target) for qk, target in zip(q, targets)]
        rows.append(_column("moro batch (per target)", [elapsed], ok))
    return rows


def _rtb_column(robot, targets: np.ndarray) -> dict | None:
    try:
        ets = rtb_robot(robot).ets()
    except ImportError:
        return None
    numeric = robot.numeric()
    times, ok = [], []
    for target in targets:
        elapsed, solution = _fastest(lambda: ets.ik_LM(target, tol=RTB_TOL, joint_limits=True))
        times.append(elapsed)
        ok.append(bool(solution.success) and reached(numeric, solution.q, target))
    return _column("rtb ik_LM (C++)", times, ok)


def targets_of(robot, count: int, seed: int) -> np.ndarray:
    numeric = robot.numeric()
    lower, upper = numeric.joint_limits.T
    q = np.random.default_rng(seed).uniform(lower, upper, (count, numeric.dof))
    return numeric.fk(q)


def table(count: int) -> None:
    print(f"{count} random reachable targets per robot, success within 1e-6 m and 1e-6 rad")
    print("| robot | column | success % | median ms |")
    print("| --- | --- | ---: | ---: |")
    for name, make in ROBOTS.items():
        robot = make()
        targets = targets_of(robot, count, seed=13)
        rows = _moro_columns(robot, targets)
        rtb_row = _rtb_column(robot, targets)
        rows += [] if rtb_row is None else [rtb_row]
        for row in rows:
            print(f"| {name} | {row['column']} | {row['success']:.1f} | {row['median_ms']:.4f} |")
        sys.stdout.flush()


def success(count: int) -> None:
    """Success of ``solve_pose_ik`` with its defaults on ``count`` targets per robot."""
    for name, make in ROBOTS.items():
        robot = make()
        numeric = robot.numeric()
        targets = targets_of(robot, count, seed=2013)
        start = time.perf_counter()
        ok = [
            reached(numeric, solve_pose_ik(robot, target, random_state=k).q, target)
            for k, target in enumerate(targets)
        ]
        elapsed = time.perf_counter() - start
        print(
            f"{name}: {sum(ok)}/{count} = {100.0 * np.mean(ok):.2f} % "
            f"({1e3 * elapsed / count:.3f} ms per solve on average)"
        )
        sys.stdout.flush()


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--success":
        success(int(sys.argv[2]))
    else:
        table(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
