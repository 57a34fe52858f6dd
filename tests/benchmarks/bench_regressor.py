"""Build and evaluation times of the dynamic regressor and the base parameters, run by hand.

``python tests/benchmarks/bench_regressor.py``

For the Puma 560 (6R) and a 3R arm, each in a fresh robot: the symbolic regressor program
(``robot.dynamic_regressor()``), its NumPy function (``dynamic_regressor_function()``, the
``lambdify``), ``base_parameters()`` (QR of the numeric regressor over random states, with the
symbolic program), and per state the numeric regressor (Pinocchio) against the symbolic
function, for one state and per row of a 1000-row batch.
"""

from __future__ import annotations

import time
import timeit

import numpy as np

from moro import Robot, robots
from moro.abc import q1, q2, q3


def once(function) -> tuple[float, object]:
    start = time.perf_counter()
    value = function()
    return time.perf_counter() - start, value


def per_call(function, number: int) -> float:
    return min(timeit.repeat(function, number=number, repeat=3)) / number


def three_link() -> Robot:
    robot = Robot((0, np.pi / 2, 0.4, q1), (0.5, 0, 0, q2), (0.4, 0, 0, q3))
    robot.gravity = (0, 0, -9.81)
    return robot


def main() -> None:
    print(f"{'robot':<10}{'quantity':<44}{'time':>14}")
    for name, make in (("3R", three_link), ("Puma 560", robots.puma560)):
        robot = make()
        build, program = once(robot.dynamic_regressor)
        lines = len(program.subexpressions)
        compile_time, function = once(robot.dynamic_regressor_function)
        base_time, base = once(make().base_parameters)
        rng = np.random.default_rng(0)
        q, qd, qdd = rng.normal(size=(3, 1000, robot.dof))
        numeric = robot.numeric()
        numeric.regressor(q[0], qd[0], qdd[0])
        rows = [
            (f"symbolic regressor program ({lines} lines)", build),
            ("its NumPy function (lambdify)", compile_time),
            (f"base_parameters() ({len(base.columns)} of {13 * robot.dof})", base_time),
            ("numeric.regressor, one state", per_call(lambda: numeric.regressor(q[0], qd[0], qdd[0]), 200)),
            ("numeric.regressor, per row of 1000", per_call(lambda: numeric.regressor(q, qd, qdd), 3) / 1000),
            ("symbolic function, one state", per_call(lambda: function(q[0], qd[0], qdd[0]), 200)),
            ("symbolic function, per row of 1000", per_call(lambda: function(q, qd, qdd), 3) / 1000),
        ]  # fmt: skip
        for quantity, seconds in rows:
            shown = f"{seconds * 1e6:.1f} us" if seconds < 1e-2 else f"{seconds:.2f} s"
            print(f"{name:<10}{quantity:<44}{shown:>14}")


if __name__ == "__main__":
    main()
