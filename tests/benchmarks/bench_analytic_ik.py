"""Benchmark of the closed-form pose IK of one target (``analytic_pose_ik(robot, T)``).

Run by hand: ``python tests/benchmarks/bench_analytic_ik.py [N]`` (N = 200 random reachable
targets per robot: UR5, Puma 560, Stanford). Not part of the test suite.

Targets are the FK of uniform random joint values within the limits. Per target, each call is
timed as the fastest of REPEATS identical calls, interleaved with a yardstick measured in the
same loop: one raw Pinocchio ``forwardKinematics`` of the robot's own model. The machine may be
shared: the medians move with its load (printed), their ratio much less. Two rows per robot: the
compiled kernel (a C compiler found) and the Python function (``MORO_COMPILE=0`` when the
robot's solver loads its kernel). The column "one-pose batch" is ``analytic_pose_ik(robot,
T[None])`` per target, "N-pose batch" the call on all N targets at once (fastest of REPEATS),
per target: the compiled ``solve_many`` kernel (each branch verified by its own FK) or the
NumPy driver verified by the batch kinematics.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import pinocchio as pin

from moro import robots
from moro.adapters.compiled import compiled_kernels_enabled
from moro.inverse_kinematics import analytic_pose_ik

ROBOTS = {"UR5": robots.ur5, "Puma 560": robots.puma560, "Stanford": robots.stanford}
REPEATS = 5


def _fastest(call, argument) -> float:
    best = float("inf")
    for _ in range(REPEATS):
        start = time.perf_counter()
        call(argument)
        best = min(best, time.perf_counter() - start)
    return best


def _robot(make, compiled: bool, target: np.ndarray):
    """A fresh robot whose closed-form solver has loaded its kernel (or, not ``compiled``,
    found none: ``MORO_COMPILE=0`` while it loads) and written its function, untimed."""
    robot = make()
    previous = os.environ.get("MORO_COMPILE")
    os.environ["MORO_COMPILE"] = "1" if compiled else "0"
    try:
        analytic_pose_ik(robot, target)
    finally:
        if previous is None:
            del os.environ["MORO_COMPILE"]
        else:
            os.environ["MORO_COMPILE"] = previous
    return robot


def table(count: int) -> None:
    print(f"{count} random reachable targets per robot, fastest of {REPEATS} calls, medians")
    print(f"compiled kernels available: {compiled_kernels_enabled()}")
    print(
        "| robot | path | single target us | raw pin FK us | ratio | one-pose batch us "
        "| N-pose batch us per target | solutions |"
    )
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, make in ROBOTS.items():
        numeric = make().numeric()
        lower, upper = numeric.joint_limits.T
        q = np.random.default_rng(13).uniform(lower, upper, (count, numeric.dof))
        targets = numeric.fk(q)
        model, data = numeric.model, numeric.data
        for path, compiled in (("compiled", True), ("Python", False)):
            robot = _robot(make, compiled, targets[0])
            single, yardstick, batch, found = [], [], [], []
            for target, q_k in zip(targets, q):
                single.append(_fastest(lambda T: analytic_pose_ik(robot, T), target))
                yardstick.append(_fastest(lambda x: pin.forwardKinematics(model, data, x), q_k))
                batch.append(_fastest(lambda T: analytic_pose_ik(robot, T[None]), target))
                found.append(len(analytic_pose_ik(robot, target)))
            s, y, b = (1e6 * float(np.median(times)) for times in (single, yardstick, batch))
            many = 1e6 * _fastest(lambda T: analytic_pose_ik(robot, T), targets) / count
            print(
                f"| {name} | {path} | {s:.1f} | {y:.2f} | {s / y:.1f} | {b:.1f} | {many:.2f} | "
                f"{np.mean(found):.2f} |"
            )
            sys.stdout.flush()
    print(f"load average {os.getloadavg()}")


if __name__ == "__main__":
    table(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
