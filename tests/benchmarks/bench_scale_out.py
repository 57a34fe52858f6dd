"""Benchmark of executor=: serial against a 2-worker process pool, in one process.

Run by hand: ``python tests/benchmarks/bench_scale_out.py [samples] [targets]`` (defaults
2,000,000 workspace samples of the UR5 and 100,000 batch-IK targets of the UR5 and of the
Panda). Not part of the test suite. The UR5's batch IK is its closed form (about 50 us a target,
no iterations); the Panda's is the iterative lockstep solve, whose chunks end with their
slowest targets.

The pool is made and warmed first (one small call of each function: the workers import moro
and cache the model), as a program that reuses its pool would; the timed calls then send the
model's bytes (a few kB) and the array chunks. Every spread result is checked equal, bit for
bit, to the serial one. Each time is the fastest of ``REPEATS`` runs.

Wall-clock speed-ups need free cores. On a shared machine with the kernel's autogroup
scheduling (``/proc/sys/kernel/sched_autogroup_enabled``), all processes of one session share
one session's CPU share, so a pool cannot get more CPU than the serial run did. The benchmark
therefore also reports CPU seconds: of the serial call (``time.process_time``), and of the pool
call in each worker process (``/proc/<pid>/stat``) and in the caller. ``CPU-bound speed-up`` is
the serial CPU time over the busiest of them: the speed-up with one free core per worker. The
load average is printed before and after.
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


def process_cpu_seconds(pid: int) -> float:
    """User and system CPU seconds of process ``pid`` so far (Linux ``/proc``)."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def fastest(function, *args, workers=()):
    """``(wall s, busiest CPU s, result)`` of the fastest of ``REPEATS`` calls: the CPU time of
    this process, or of the busiest of it and the ``workers`` processes."""
    best, busiest, result = float("inf"), float("inf"), None
    for _ in range(REPEATS):
        before = [process_cpu_seconds(pid) for pid in workers]
        cpu, start = time.process_time(), time.perf_counter()
        result = function(*args)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        used = [process_cpu_seconds(pid) - b for pid, b in zip(workers, before)]
        if wall < best:
            best, busiest = wall, max([cpu, *used])
    return best, busiest, result


def workspace(robot, samples: int, executor):
    return sample_workspace(robot, samples=samples, seed=1, executor=executor).points


def batch_ik(numeric, targets: np.ndarray, executor):
    result = solve_pose_ik_batch(numeric, targets, random_state=1, executor=executor)
    return result.q, result.converged


def row(name: str, serial: tuple, spread: tuple) -> str:
    (wall, cpu), (spread_wall, busiest) = serial, spread
    return (
        f"| {name} | {wall:.2f} | {spread_wall:.2f} | {wall / spread_wall:.2f}x | {cpu:.2f} | "
        f"{busiest:.2f} | {cpu / busiest:.2f}x |"
    )


def reachable_targets(numeric, count: int) -> np.ndarray:
    lower, upper = numeric.joint_limits.T
    return numeric.fk(np.random.default_rng(7).uniform(lower, upper, (count, numeric.dof)))


def main(samples: int, targets_count: int) -> None:
    robot = robots.ur5()
    ik_robots = {"UR5": robot.numeric(), "Panda": robots.panda().numeric()}
    tasks = [(f"sample_workspace, {samples:,} UR5 samples", workspace, robot, samples)]
    for name, numeric in ik_robots.items():
        targets = reachable_targets(numeric, targets_count)
        tasks.append(
            (f"solve_pose_ik_batch, {targets_count:,} {name} targets", batch_ik, numeric, targets)
        )
    print(f"load average before: {os.getloadavg()}, {os.cpu_count()} CPUs")
    with open("/proc/sys/kernel/sched_autogroup_enabled") as autogroup:
        print(f"sched_autogroup_enabled: {autogroup.read().strip()}")
    lines = [
        f"| task | serial wall (s) | {WORKERS}-process pool wall (s) | wall speed-up | "
        "serial CPU (s) | busiest pool process CPU (s) | CPU-bound speed-up |",
        "|---|---|---|---|---|---|---|",
    ]
    with ProcessPoolExecutor(max_workers=WORKERS) as pool:
        workspace(robot, 1000, pool)  # warm: the workers import moro and cache the models
        for numeric in ik_robots.values():
            batch_ik(numeric, reachable_targets(numeric, 200), pool)
        for name, function, model, argument in tasks:
            wall, cpu, serial = fastest(function, model, argument, None)
            workers = list(pool._processes)  # the pool's worker process ids
            spread_wall, busiest, spread = fastest(function, model, argument, pool, workers=workers)
            assert all(np.array_equal(a, b) for a, b in zip(serial, spread)), name
            lines.append(row(name, (wall, cpu), (spread_wall, busiest)))
            print(lines[-1], flush=True)
    print("\n".join(lines))
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main(
        int(sys.argv[1]) if len(sys.argv) > 1 else 2_000_000,
        int(sys.argv[2]) if len(sys.argv) > 2 else 100_000,
    )
