"""Benchmark of executor=: serial against a 2-worker process pool, in one process.

Run by hand: ``python tests/benchmarks/bench_scale_out.py [samples] [targets]`` (defaults
2,000,000 workspace samples of the UR5 and 100,000 UR5 batch-IK targets). Not part of the test
suite.

The pool is made and warmed first (one small call of each function: the workers import moro
and cache the model), as a program that reuses its pool would; the timed calls then send the
model's bytes (a few kB) and the array chunks. Every spread result is checked equal, bit for
bit, to the serial one. Each time is the fastest of ``REPEATS`` runs; the machine may be
shared, so the load average is printed before and after (compare the columns of one run).
"""

from __future__ import annotations

import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from moro import robots
from moro._ik.batch import solve_pose_ik_batch
from moro.workspace import sample_workspace

WORKERS = 2
REPEATS = 2


def fastest(function, *args, **kwargs):
    """``(seconds, result)``: the fastest of ``REPEATS`` calls, and the last result."""
    best, result = float("inf"), None
    for _ in range(REPEATS):
        start = time.perf_counter()
        result = function(*args, **kwargs)
        best = min(best, time.perf_counter() - start)
    return best, result


def workspace(robot, samples: int, executor):
    return sample_workspace(robot, samples=samples, seed=1, executor=executor).points


def batch_ik(numeric, targets: np.ndarray, executor):
    result = solve_pose_ik_batch(numeric, targets, random_state=1, executor=executor)
    return result.q, result.converged


def row(name: str, serial: float, spread: float) -> str:
    return f"| {name} | {serial:.2f} | {spread:.2f} | {serial / spread:.2f}x |"


def main(samples: int, targets_count: int) -> None:
    robot = robots.ur5()
    numeric = robot.numeric()
    lower, upper = numeric.joint_limits.T
    q = np.random.default_rng(7).uniform(lower, upper, (targets_count, numeric.dof))
    targets = numeric.fk(q)
    print(f"load average before: {os.getloadavg()}, {os.cpu_count()} CPUs")
    lines = [
        f"| task | serial (s) | {WORKERS}-process pool (s) | speed-up |",
        "|---|---|---|---|",
    ]
    with ProcessPoolExecutor(max_workers=WORKERS) as pool:
        workspace(robot, 1000, pool)  # warm: the workers import moro and cache the model
        batch_ik(numeric, targets[:200], pool)
        for name, function, argument in (
            (f"sample_workspace, {samples:,} UR5 samples", workspace, samples),
            (f"solve_pose_ik_batch, {targets_count:,} UR5 targets", batch_ik, targets),
        ):
            model = robot if function is workspace else numeric
            serial_time, serial = fastest(function, model, argument, None)
            spread_time, spread = fastest(function, model, argument, pool)
            assert all(np.array_equal(a, b) for a, b in zip(serial, spread)), name
            lines.append(row(name, serial_time, spread_time))
            print(lines[-1], flush=True)
    print("\n".join(lines))
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main(
        int(sys.argv[1]) if len(sys.argv) > 1 else 2_000_000,
        int(sys.argv[2]) if len(sys.argv) > 2 else 100_000,
    )
