"""Benchmark of the closed-form pose IK of one target (``analytic_pose_ik(robot, T)``).

Run by hand: ``python tests/benchmarks/bench_analytic_ik.py [N]`` (N = 200 random reachable
targets per robot: UR5, Puma 560, Stanford). Not part of the test suite.

Targets are the FK of uniform random joint values within the limits. Per target, each call is
timed as the fastest of REPEATS identical calls, interleaved with a yardstick measured in the
same loop: one raw Pinocchio ``forwardKinematics`` of the robot's own model. The machine may be
shared: the medians move with its load (printed), their ratio much less. The last column is
the batch path, ``analytic_pose_ik(robot, T[None])``, per target.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np
import pinocchio as pin

from moro import robots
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


def table(count: int) -> None:
    print(f"{count} random reachable targets per robot, fastest of {REPEATS} calls, medians")
    print("| robot | single target us | raw pin FK us | ratio | batch path us | solutions |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for name, make in ROBOTS.items():
        robot = make()
        numeric = robot.numeric()
        lower, upper = numeric.joint_limits.T
        q = np.random.default_rng(13).uniform(lower, upper, (count, numeric.dof))
        targets = numeric.fk(q)
        model, data = numeric.model, numeric.data
        analytic_pose_ik(robot, targets[0])  # writes the single-target function, untimed
        single, yardstick, batch, found = [], [], [], []
        for target, q_k in zip(targets, q):
            single.append(_fastest(lambda T: analytic_pose_ik(robot, T), target))
            yardstick.append(_fastest(lambda x: pin.forwardKinematics(model, data, x), q_k))
            batch.append(_fastest(lambda T: analytic_pose_ik(robot, T[None]), target))
            found.append(len(analytic_pose_ik(robot, target)))
        s, y, b = (1e6 * float(np.median(times)) for times in (single, yardstick, batch))
        print(f"| {name} | {s:.1f} | {y:.2f} | {s / y:.1f} | {b:.1f} | {np.mean(found):.2f} |")
        sys.stdout.flush()
    print(f"load average {os.getloadavg()}")


if __name__ == "__main__":
    table(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
