"""Speed of moro.dynamics and moro.workspace, run by hand.

``python tests/benchmarks/bench_dynamics_workspace.py``

Prints one table row per measurement: the best of several repeats, the target and whether it
is met. Targets: ``inverse_dynamics`` of a 6R (Puma 560) <= 30 us per call; ``simulate`` of a
3R over 1 s with default tolerances < 0.2 s including building the robot and its numeric model;
``sample_workspace`` of 100,000 UR5 samples < 1 s.
"""

from __future__ import annotations

import subprocess
import sys
import timeit
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from moro import Robot
from moro.abc import q1, q2, q3
from moro.dynamics import (
    forward_dynamics,
    inverse_dynamics,
    inverse_dynamics_batch,
    simulate,
    state_derivative,
)
from moro.robots import puma560, ur5
from moro.workspace import sample_workspace


def per_call(function, number: int, repeat: int = 5) -> float:
    """Best time per call (s) over ``repeat`` runs of ``number`` calls."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def three_link_arm() -> Robot:
    robot = Robot((1.0, 0, 0, q1), (0.8, 0, 0, q2), (0.5, 0, 0, q3))
    robot.masses = [1.0, 0.8, 0.5]
    robot.cm_positions = [(-0.5, 0, 0), (-0.4, 0, 0), (-0.25, 0, 0)]
    robot.inertia_tensors = [np.diag([0, 0, 0.1]).tolist()] * 3
    robot.gravity = (0, -9.81, 0)
    return robot


def simulate_from_scratch() -> None:
    simulate(three_link_arm(), (0.0, 1.0), [0.1, 0.2, 0.3])


COLD_START = """
import time
start = time.perf_counter()
import sys
sys.path.insert(0, {path!r})
from bench_dynamics_workspace import simulate_from_scratch
simulate_from_scratch()
print(time.perf_counter() - start)
"""


def main() -> None:
    rows = []
    puma = puma560()
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, 6) for _ in range(3))
    tau = inverse_dynamics(puma, q, qd, qdd)
    state = np.concatenate((q, qd))
    rows.append(
        (
            "inverse_dynamics, Puma 560, ndarray",
            per_call(lambda: inverse_dynamics(puma, q, qd, qdd), 20000),
            30e-6,
        )
    )
    ql, qdl, qddl = q.tolist(), qd.tolist(), qdd.tolist()
    rows.append(
        (
            "inverse_dynamics, Puma 560, lists",
            per_call(lambda: inverse_dynamics(puma, ql, qdl, qddl), 20000),
            None,
        )
    )
    rows.append(
        (
            "forward_dynamics, Puma 560",
            per_call(lambda: forward_dynamics(puma, q, qd, tau), 20000),
            None,
        )
    )
    rows.append(
        (
            "state_derivative, Puma 560",
            per_call(lambda: state_derivative(puma, 0.0, state, tau), 20000),
            None,
        )
    )
    Q, QD, QDD = (rng.uniform(-1, 1, (1000, 6)) for _ in range(3))
    batch = per_call(lambda: inverse_dynamics_batch(puma, Q, QD, QDD), 20)
    rows.append(("inverse_dynamics_batch, Puma, per sample of 1000", batch / 1000, None))

    simulate_from_scratch()  # modules imported, caches warm
    rows.append(
        ("simulate 3R, 1 s, defaults, incl. robot set-up", per_call(simulate_from_scratch, 5), 0.2)
    )
    script = COLD_START.format(path=str(__import__("pathlib").Path(__file__).parent))
    cold = float(
        subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, check=True
        ).stdout
    )
    rows.append(("  same in a fresh interpreter (imports SciPy, Pinocchio)", cold, None))

    arm = ur5()
    sample_workspace(arm, samples=10, seed=0)
    rows.append(
        (
            "sample_workspace UR5, 100,000 samples",
            per_call(lambda: sample_workspace(arm, samples=100_000, seed=0), 1, 3),
            1.0,
        )
    )
    with ProcessPoolExecutor(max_workers=2) as executor:
        sample_workspace(arm, samples=1000, seed=0, executor=executor)  # start the workers
        spread = per_call(
            lambda: sample_workspace(arm, samples=100_000, seed=0, executor=executor), 1, 3
        )
    rows.append(("  same on a 2-process pool", spread, None))

    print(f"{'measurement':<58} {'time':>12} {'target':>10}  status")
    for name, seconds, target in rows:
        shown = f"{seconds * 1e6:.1f} us" if seconds < 1e-3 else f"{seconds * 1e3:.1f} ms"
        goal = (
            ""
            if target is None
            else (f"{target * 1e6:.0f} us" if target < 1e-3 else f"{target:.1f} s")
        )
        status = "" if target is None else ("ok" if seconds <= target else "SLOW")
        print(f"{name:<58} {shown:>12} {goal:>10}  {status}")


if __name__ == "__main__":
    main()
