"""Benchmark of the default ``solve_pose_ik(robot, T)`` on the Panda (7 joints, no closed form),
with same-process yardsticks for a shared machine.

Run by hand (not part of the test suite)::

    python tests/benchmarks/bench_pose_ik_default.py [N]   # N targets, default 200

Targets are the FK of uniform random q within the limits (seed 13, as ``bench_ik_peers.py``).
Per target, each time is the fastest of :data:`REPEATS` identical calls, measured right after
the fastest of 20 calls of the yardstick: one raw Pinocchio evaluation of the kind an LM
iteration makes (``computeJointJacobians``, ``updateFramePlacement``, ``getFrameJacobian``
LOCAL). Printed: the median time (ms), the median of time / yardstick, the iterations and
attempts (kernel runs) per solve, the success within 1e-6 m and 1e-6 rad checked by Pinocchio
FK, and the same figures for ``restarts=50`` (the random-restart policy, the default before the
codebook), plus the load average. Compare ratios, not times, across runs.

Each figure is given for both paths of the LM attempts: ``compiled`` (the C kernel of
``moro._ik.compiled_lm``, when the machine has a C compiler) and ``python`` (``MORO_COMPILE=0``,
a fresh robot). Iterations and LM runs are counted on an untimed solve through the Python
kernel (the same steps).
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np
import pinocchio as pin

import moro.inverse_kinematics as ik
from moro import robots

REPEATS = 5
TOLERANCE = 1e-6


def _fastest(call, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        best = min(best, time.perf_counter() - start)
    return best


def _reached(model, data, frame, q, target) -> bool:
    pin.forwardKinematics(model, data, np.asarray(q, dtype=float))
    T = pin.updateFramePlacement(model, data, frame).homogeneous
    cosine = (np.trace(T[:3, :3].T @ target[:3, :3]) - 1) / 2
    return (
        np.linalg.norm(T[:3, 3] - target[:3, 3]) <= TOLERANCE
        and math.acos(min(1.0, max(-1.0, cosine))) <= TOLERANCE
    )


def run(count: int) -> None:
    for path in ("compiled", "python"):
        if path == "python":
            os.environ["MORO_COMPILE"] = "0"  # read when a fresh robot's kernel is made
        _run_path(path, robots.panda(), count)


def _run_path(path: str, robot, count: int) -> None:
    numeric = robot.numeric()
    model, frame = numeric.engine.model, numeric.engine.tool_id
    data = model.createData()
    lower, upper = numeric.joint_limits.T
    qs = np.random.default_rng(13).uniform(lower, upper, (count, numeric.dof))
    targets = [numeric.fk(q) for q in qs]
    ik.solve_pose_ik(robot, targets[0])  # the codebook, untimed

    def yardstick(q=qs[0]):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, frame)
        pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL)

    kernel_runs = []
    original = ik.levenberg_marquardt

    def counting(*args):
        kernel_runs[-1] += 1
        return original(*args)

    for label, options in (("default", {}), ("restarts=50", {"restarts": 50})):
        times, ratios, iterations, attempts, ok = [], [], [], [], []
        for k, target in enumerate(targets):
            yard = _fastest(yardstick, 20)
            elapsed = _fastest(
                lambda: ik.solve_pose_ik(robot, target, random_state=k, **options), REPEATS
            )
            kernel_runs.append(0)
            ik.levenberg_marquardt = counting
            try:
                solution = ik.solve_pose_ik(robot, target, random_state=k, **options)
            finally:
                ik.levenberg_marquardt = original
            times.append(elapsed)
            ratios.append(elapsed / yard)
            iterations.append(solution.iterations)
            attempts.append(kernel_runs[-1])
            ok.append(solution.converged and _reached(model, data, frame, solution.q, target))
        print(
            f"Panda {label} ({path}): median {1e3 * np.median(times):.3f} ms = "
            f"{np.median(ratios):.0f} yardsticks; iterations median {np.median(iterations):.0f} "
            f"mean {np.mean(iterations):.2f}; LM runs mean {np.mean(attempts):.2f}; "
            f"success {100 * np.mean(ok):.2f} % of {count}; load {os.getloadavg()[0]:.2f}"
        )
        sys.stdout.flush()


if __name__ == "__main__":
    run(int(sys.argv[1]) if len(sys.argv) > 1 else 200)
