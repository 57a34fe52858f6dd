"""Benchmark of executor=: serial against a 2-worker process pool, in one process.

Run by hand: ``python tests/benchmarks/bench_scale_out.py [samples] [targets] [--only
workspace|ik] [--repeats R]`` (defaults 2,000,000 workspace samples of the UR5 and 100,000
batch-IK targets of the UR5 and of the Panda, 3 repeats). Not part of the test suite. The UR5's
batch IK is its closed form (about 50 us a target, no iterations); the Panda's is the iterative
lockstep solve, whose chunks end with their slowest targets.

The pool is made and warmed first (one small call of each function: the workers import moro
and cache the model), as a program that reuses its pool would; the timed calls then send the
model's bytes (a few kB) and the array chunks. Every spread result is checked equal, bit for
bit, to the serial one. Each repeat times the serial call and the pool call back to back (so
both see the same load); the table gives the medians of the repeats, and every repeat is
printed with the load average.

Wall-clock speed-ups need free cores. On a shared machine with the kernel's autogroup
scheduling (``/proc/sys/kernel/sched_autogroup_enabled``), all processes of one session share
one session's CPU share, so a pool cannot get more CPU than the serial run did. The benchmark
therefore also reports CPU seconds: of the serial call (``time.process_time``), and of the pool
call in each worker process (``/proc/<pid>/stat``) and in the caller. ``CPU-bound speed-up`` is
the serial CPU time over the busiest of them: the speed-up with one free core per worker. The
load average is printed before and after.
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from moro import robots
from moro._ik.batch import solve_pose_ik_batch
from moro.workspace import sample_workspace

WORKERS = 2


def process_cpu_seconds(pid: int) -> float:
    """User and system CPU seconds of process ``pid`` so far (Linux ``/proc``)."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rpartition(")")[2].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def timed(function, *args, workers=()):
    """``(wall s, busiest CPU s, caller CPU s, result)`` of one call: the CPU time of this
    process, and the busiest of it and the ``workers`` processes."""
    before = [process_cpu_seconds(pid) for pid in workers]
    cpu, start = time.process_time(), time.perf_counter()
    result = function(*args)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    used = [process_cpu_seconds(pid) - b for pid, b in zip(workers, before)]
    return wall, max([cpu, *used]), cpu, result


def workspace(robot, samples: int, executor):
    return sample_workspace(robot, samples=samples, seed=1, executor=executor).points


def batch_ik(numeric, targets: np.ndarray, executor):
    result = solve_pose_ik_batch(numeric, targets, random_state=1, executor=executor)
    return result.q, result.converged


def row(name: str, serial: tuple, spread: tuple) -> str:
    """A table row of the medians ``serial`` ``(wall, CPU)`` and ``spread`` ``(wall, busiest
    CPU, caller CPU)``."""
    (wall, cpu), (spread_wall, busiest, caller) = serial, spread
    return (
        f"| {name} | {wall:.2f} | {spread_wall:.2f} | {wall / spread_wall:.2f}x | {cpu:.2f} | "
        f"{busiest:.2f} | {caller:.2f} | {cpu / busiest:.2f}x |"
    )


def reachable_targets(numeric, count: int) -> np.ndarray:
    lower, upper = numeric.joint_limits.T
    return numeric.fk(np.random.default_rng(7).uniform(lower, upper, (count, numeric.dof)))


def main(samples: int, targets_count: int, only: str | None, repeats: int) -> None:
    robot = robots.ur5()
    tasks = []
    if only in (None, "workspace"):
        tasks.append((f"sample_workspace, {samples:,} UR5 samples", workspace, robot, samples))
    ik_robots = {"UR5": robot.numeric(), "Panda": robots.panda().numeric()}
    for name, numeric in ik_robots.items() if only in (None, "ik") else ():
        targets = reachable_targets(numeric, targets_count)
        tasks.append(
            (f"solve_pose_ik_batch, {targets_count:,} {name} targets", batch_ik, numeric, targets)
        )
    print(f"load average before: {os.getloadavg()}, {os.cpu_count()} CPUs")
    with open("/proc/sys/kernel/sched_autogroup_enabled") as autogroup:
        print(f"sched_autogroup_enabled: {autogroup.read().strip()}")
    lines = [
        f"| task | serial wall (s) | {WORKERS}-process pool wall (s) | wall speed-up | "
        "serial CPU (s) | busiest pool process CPU (s) | pool caller CPU (s) | "
        "CPU-bound speed-up |",
        "|---|---|---|---|---|---|---|---|",
    ]
    with ProcessPoolExecutor(max_workers=WORKERS) as pool:
        workspace(robot, 1000, pool)  # warm: the workers import moro and cache the models
        for numeric in ik_robots.values():
            batch_ik(numeric, reachable_targets(numeric, 200), pool)
        workers = list(pool._processes)  # the pool's worker process ids
        for name, function, model, argument in tasks:
            serial_runs, spread_runs = [], []
            for _ in range(repeats):
                wall, cpu, _, serial = timed(function, model, argument, None)
                *spread_times, spread = timed(function, model, argument, pool, workers=workers)
                assert all(np.array_equal(a, b) for a, b in zip(serial, spread)), name
                serial_runs.append((wall, cpu))
                spread_runs.append(spread_times)
                print(
                    f"  {name}: serial {wall:.2f} s (CPU {cpu:.2f}), pool {spread_times[0]:.2f} s "
                    f"({wall / spread_times[0]:.2f}x; busiest CPU {spread_times[1]:.2f}, caller "
                    f"CPU {spread_times[2]:.2f}), load {os.getloadavg()[0]:.2f}",
                    flush=True,
                )
            medians = (np.median(serial_runs, axis=0), np.median(spread_runs, axis=0))
            lines.append(row(name, *medians))
    print("\n".join(lines))
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description="executor= against serial, 2-process pool")
    parser.add_argument("samples", nargs="?", type=int, default=2_000_000)
    parser.add_argument("targets", nargs="?", type=int, default=100_000)
    parser.add_argument("--only", choices=("workspace", "ik"), help="run only these rows")
    parser.add_argument("--repeats", type=int, default=3, help="serial and pool runs each")
    arguments = parser.parse_args()
    main(arguments.samples, arguments.targets, arguments.only, arguments.repeats)
