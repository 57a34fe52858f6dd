"""Benchmark of the symbolic kinematics: seconds to build ``robot.T`` then ``robot.J``.

Run by hand: ``python tests/benchmarks/bench_symbolic_kinematics.py``. Each robot is measured in
a fresh interpreter (no SymPy cache shared between robots), and the table reports the seconds
for ``robot.T`` (first access, so it includes the forward kinematics), then for ``robot.J``
(after ``T``), and ``sympy.count_ops`` of both matrices as a measure of their size.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

CASES = {
    "Puma 560 (numeric geometry)": "puma560",
    "6R, every a, d, alpha symbolic": "symbolic_6r",
    "Panda (modified DH, flange tool)": "panda",
}


def build(case: str):
    """The robot of ``case`` (symbolic joints ``moro.abc.q1..``)."""
    from moro import Robot, abc
    from moro.robots import panda, puma560

    if case == "puma560":
        return puma560()
    if case == "panda":
        return panda()
    if case == "symbolic_6r":
        rows = [
            (
                getattr(abc, f"a{i}"),
                getattr(abc, f"alpha{i}"),
                getattr(abc, f"d{i}"),
                getattr(abc, f"q{i}"),
            )
            for i in range(1, 7)
        ]
        return Robot(*rows)
    raise ValueError(f"case must be one of {sorted(CASES.values())}, got {case!r}")


def measure(case: str) -> dict:
    """Seconds for ``T`` and ``J`` of a freshly built robot, and their operation counts."""
    from sympy import count_ops

    robot = build(case)
    start = time.perf_counter()
    T = robot.T
    after_T = time.perf_counter()
    J = robot.J
    after_J = time.perf_counter()
    return {
        "T_seconds": after_T - start,
        "J_seconds": after_J - after_T,
        "T_ops": int(count_ops(T)),
        "J_ops": int(count_ops(J)),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", help="measure one case in this process and print JSON")
    args = parser.parse_args()
    if args.case:
        print(json.dumps(measure(args.case)))
        return
    header = f"{'robot':<34} {'T (s)':>8} {'J (s)':>8} {'count_ops(T)':>13} {'count_ops(J)':>13}"
    print(header)
    print("-" * len(header))
    for label, case in CASES.items():
        completed = subprocess.run(
            [sys.executable, __file__, "--case", case], capture_output=True, text=True, check=True
        )
        r = json.loads(completed.stdout)
        print(
            f"{label:<34} {r['T_seconds']:>8.3f} {r['J_seconds']:>8.3f} "
            f"{r['T_ops']:>13} {r['J_ops']:>13}"
        )


if __name__ == "__main__":
    main()
