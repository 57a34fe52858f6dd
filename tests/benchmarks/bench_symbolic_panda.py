"""Benchmark of the symbolic model of a Franka Panda (issue 14): float angles and dense inertias.

Run by hand: ``python tests/benchmarks/bench_symbolic_panda.py``. Every row runs in a fresh
process (no cache shared between rows); the time (wall clock, and the process's CPU time, less
sensitive to a loaded machine) starts after SymPy is imported and includes importing moro and
building the robot; ``count_ops`` runs after it and is not timed.

- ``T + J``: the manufacturer's modified-DH Panda (``moro.robots.panda``) written with exact
  ``pi/2`` and again with ``np.pi/2`` (floats snapped to ``pi/2`` by the angle rule).
- ``M``, ``C``, ``G``: the Panda from example-robot-data
  (``Robot.from_urdf("panda", tip_link="panda_link8", convention="modified")``, dense inertia
  tensors), in the expanded and the ``form="cse"`` forms; ``count_ops`` of the result (for the CSE
  form, of the replacements and the matrix together, with the number of lines).

Pass ``--quick`` to skip the expanded ``C`` (the largest expression).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

CASES = {
    "T+J exact pi/2": "kinematics:exact",
    "T+J np.pi/2": "kinematics:float",
    "M expanded": "dynamics:inertia_matrix:expanded",
    "C expanded": "dynamics:coriolis_matrix:expanded",
    "G expanded": "dynamics:gravity_vector:expanded",
    "M cse": "dynamics:inertia_matrix:cse",
    "C cse": "dynamics:coriolis_matrix:cse",
    "G cse": "dynamics:gravity_vector:cse",
}


def _float_panda():
    import numpy as np

    from moro import Robot
    from moro.abc import q1, q2, q3, q4, q5, q6, q7
    from moro.transformations import htmtra

    half = np.pi / 2
    return Robot(
        (0, 0, 0.333, q1),
        (0, -half, 0, q2),
        (0, half, 0.316, q3),
        (0.0825, half, 0, q4),
        (-0.0825, -half, 0.384, q5),
        (0, half, 0, q6),
        (0.088, half, 0, q7),
        convention="modified",
        tool=htmtra(z=0.107),
    )


def run_case(case: str) -> dict:
    """Time one case in this process and return its figures."""
    import warnings

    from sympy import count_ops

    warnings.simplefilter("ignore")
    start, cpu_start = time.perf_counter(), time.process_time()
    kind, *rest = case.split(":")
    if kind == "kinematics":
        from moro.robots import panda

        robot = panda() if rest[0] == "exact" else _float_panda()
        T, J = robot.T, robot.J
        seconds, cpu = time.perf_counter() - start, time.process_time() - cpu_start
        return {"seconds": seconds, "cpu": cpu, "ops": f"T {count_ops(T)}, J {count_ops(J)}"}
    from moro import Robot

    method, form = rest
    robot = Robot.from_urdf("panda", tip_link="panda_link8", convention="modified")
    result = getattr(robot, method)(form=form)
    seconds, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    if form == "cse":
        replacements, matrix = result
        ops = sum(count_ops(e) for _, e in replacements) + count_ops(matrix)
        return {"seconds": seconds, "cpu": cpu, "ops": f"{ops} ({len(replacements)} lines)"}
    return {"seconds": seconds, "cpu": cpu, "ops": str(count_ops(result))}


def main(quick: bool) -> None:
    print(f"load average {os.getloadavg()}")
    print(f"{'case':<18} {'seconds':>8} {'cpu s':>7}  count_ops")
    for label, case in CASES.items():
        if quick and label == "C expanded":
            continue
        output = subprocess.run(
            [sys.executable, __file__, "--case", case], capture_output=True, text=True, check=True
        ).stdout
        figures = json.loads(output.strip().splitlines()[-1])
        print(
            f"{label:<18} {figures['seconds']:8.2f} {figures['cpu']:7.2f}  {figures['ops']}",
            flush=True,
        )
    print(f"load average {os.getloadavg()}")


if __name__ == "__main__":
    if "--case" in sys.argv:
        print(json.dumps(run_case(sys.argv[sys.argv.index("--case") + 1])))
    else:
        main("--quick" in sys.argv)
