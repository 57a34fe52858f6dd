"""Benchmark of solve_pose_ik: success rate and time per solve on random reachable targets.

Run by hand: ``python tests/benchmarks/bench_ik.py [N] [robot ...]`` (default N = 1000 targets
per robot, robots UR5, Puma560, Panda).
Targets are the FK of uniform random q within the joint limits; every solve starts from a
random guess (``q0=None``) drawn from one seeded Generator per robot, tolerances 1e-6 m and
1e-6 rad, up to 10 restarts. Prints one table row per robot. Not part of the test suite.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from moro import robots
from moro.inverse_kinematics import solve_pose_ik

ROBOTS = {"UR5": robots.ur5, "Puma560": robots.puma560, "Panda": robots.panda}
RESTARTS = 10


def bench(name: str, make, count: int, seed: int) -> dict:
    robot = make()
    numeric = robot.numeric()
    rng = np.random.default_rng(seed)
    lower, upper = numeric.joint_limits.T
    targets = numeric.fk(rng.uniform(lower, upper, size=(count, robot.dof)))
    guesses = np.random.default_rng(seed + 1)
    solve_pose_ik(
        robot, targets[0], random_state=guesses, restarts=RESTARTS
    )  # warm-up (imports, caches)
    times, iterations, converged, worst = [], [], 0, 0.0
    for target in targets:
        start = time.perf_counter()
        solution = solve_pose_ik(robot, target, random_state=guesses, restarts=RESTARTS)
        times.append(time.perf_counter() - start)
        iterations.append(solution.iterations)
        converged += solution.converged
        if solution.converged:
            worst = max(worst, solution.position_error, solution.orientation_error)
    times = np.array(times) * 1e3
    return {
        "robot": name,
        "dof": robot.dof,
        "success": 100.0 * converged / count,
        "median_ms": float(np.median(times)),
        "p90_ms": float(np.percentile(times, 90)),
        "mean_ms": float(times.mean()),
        "median_iters": float(np.median(iterations)),
        "us_per_iter": 1e3 * float(times.sum()) / max(1, sum(iterations)),
        "worst_error": worst,
    }


def main(count: int = 1000, names=tuple(ROBOTS)) -> None:
    header = (
        f"{'robot':<10}{'dof':>4}{'success %':>11}{'median ms':>11}{'p90 ms':>9}{'mean ms':>9}"
        f"{'med iters':>10}{'us/iter':>9}{'max err':>10}"
    )
    print(
        f"solve_pose_ik, {count} random reachable targets per robot, tol 1e-6 m / 1e-6 rad, restarts <= {RESTARTS}"
    )
    print(header)
    print("-" * len(header))
    for seed, (name, make) in enumerate(ROBOTS.items()):
        if name not in names:
            continue
        row = bench(name, make, count, seed=100 + 10 * seed)
        print(
            f"{row['robot']:<10}{row['dof']:>4}{row['success']:>11.1f}{row['median_ms']:>11.3f}{row['p90_ms']:>9.3f}"
            f"{row['mean_ms']:>9.3f}{row['median_iters']:>10.0f}{row['us_per_iter']:>9.1f}"
            f"{row['worst_error']:>10.1e}"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000, tuple(sys.argv[2:]) or tuple(ROBOTS))
