"""Benchmark of solve_pose_ik_batch: time per target and success on random reachable targets.

Run by hand: ``python tests/benchmarks/bench_batch_ik.py [N]`` (default 10,000 targets per
robot: UR5 and Puma 560, which start from their closed form, and Panda, which iterates, with
the compiled kernels and on the NumPy path). Not part of the test suite.

Targets are the FK of uniform random q within the joint limits (seeded); one call solves all of
them (default options: tolerance 1e-6 m and 1e-6 rad, codebook starts, 30 restarts). Success
is verified target by target with Pinocchio's own forward kinematics (``forwardKinematics``,
``log3``), not the batch kernel the solver iterates with. Each time is the median of
``REPEATS`` calls, wall clock and CPU (``time.process_time``); the machine may be shared, so
the load average is printed too, and a yardstick measured in the same process: the CPU time of
Pinocchio's own FK of 10,000 UR5 configurations, one ``forwardKinematics`` and
``updateFramePlacement`` call each (code this project does not change), with each solve's CPU
time as a multiple of it.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import pinocchio as pin

from moro import robots
from moro._ik.batch import solve_pose_ik_batch

REPEATS = 5
TOLERANCE = 1e-6


def verified(numeric, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Whether each ``q`` puts the tool within tolerance of its target (Pinocchio FK)."""
    model, data = numeric.model, numeric.model.createData()
    frame = model.getFrameId(numeric.chain.tool_frame)
    ok = np.empty(len(q), dtype=bool)
    for k, (qk, target) in enumerate(zip(q, targets)):
        pin.forwardKinematics(model, data, qk)
        pose = pin.updateFramePlacement(model, data, frame)
        position = np.linalg.norm(target[:3, 3] - pose.translation)
        orientation = np.linalg.norm(pin.log3(target[:3, :3] @ pose.rotation.T))
        ok[k] = position <= TOLERANCE and orientation <= TOLERANCE
    return ok


def yardstick() -> float:
    """Median CPU s of Pinocchio's FK of 10,000 UR5 configurations, one call pair each."""
    numeric = robots.ur5().numeric()
    model, data = numeric.model, numeric.model.createData()
    frame = model.getFrameId(numeric.chain.tool_frame)
    q = np.random.default_rng(0).uniform(-3, 3, (10_000, 6))
    times = []
    for _ in range(5):
        start = time.process_time()
        for qk in q:
            pin.forwardKinematics(model, data, qk)
            pin.updateFramePlacement(model, data, frame)
        times.append(time.process_time() - start)
    return float(np.median(times))


def main(count: int) -> None:
    print(f"load average before: {os.getloadavg()}, {os.cpu_count()} CPUs")
    unit = yardstick()
    print(f"yardstick: Pinocchio FK of 10,000 UR5 configurations {unit * 1e3:.1f} ms CPU")
    print(
        "| robot | targets | wall (s) | CPU (s) | CPU / yardstick | CPU per target (us) "
        "| iterations (mean) | success (FK) |"
    )
    print("|---|---|---|---|---|---|---|---|")
    # the Panda iterates: once with the compiled kernels (when the machine has a C compiler),
    # once on the NumPy path (MORO_COMPILE=0, read each time a lockstep looks the kernels up)
    for name, label, compile_kernels in (
        ("ur5", "ur5", "1"),
        ("puma560", "puma560", "1"),
        ("panda", "panda (compiled kernels)", "1"),
        ("panda", "panda (NumPy, MORO_COMPILE=0)", "0"),
    ):
        os.environ["MORO_COMPILE"] = compile_kernels
        numeric = getattr(robots, name)().numeric()
        lower, upper = numeric.joint_limits.T
        q = np.random.default_rng(7).uniform(lower, upper, (count, numeric.dof))
        targets = numeric.fk(q)
        solve_pose_ik_batch(numeric, targets[:10], random_state=1)  # per-robot set-up
        walls, cpus, result = [], [], None
        for _ in range(REPEATS):
            start, start_cpu = time.perf_counter(), time.process_time()
            result = solve_pose_ik_batch(numeric, targets, random_state=1)
            walls.append(time.perf_counter() - start)
            cpus.append(time.process_time() - start_cpu)
        wall, cpu = float(np.median(walls)), float(np.median(cpus))
        success = verified(numeric, result.q, targets) & result.converged
        print(
            f"| {label} | {count:,} | {wall:.3f} | {cpu:.3f} | {cpu / unit:.1f} | "
            f"{cpu / count * 1e6:.1f} | {result.iterations.mean():.1f} | "
            f"{100 * success.mean():.2f} % |",
            flush=True,
        )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000)
