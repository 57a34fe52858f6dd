"""Benchmark of the symbolic dynamics.

Run by hand: ``python tests/benchmarks/bench_symbolic_dynamics.py``.

Prints one table row per derivation: wall time, the target of issue 5 where there is one, and the
size of the result (number of terms, or of lines for the Newton-Euler program). Pass ``--quick``
to skip the fully symbolic 6R inertia and Coriolis matrices (about 30 s).
"""

from __future__ import annotations

import sys
import time

import numpy as np
from sympy import Add, pi, symbols

from moro import Robot, abc
from moro.robots import puma560

JOINTS = (abc.q1, abc.q2, abc.q3, abc.q4, abc.q5, abc.q6)


def terms(matrix) -> int:
    return sum(len(Add.make_args(x)) for x in matrix)


def fully_symbolic(rows) -> Robot:
    """``rows`` with symbolic masses, CoMs (x_ci, y_ci, z_ci), diagonal inertias, gravity -g z."""
    robot = Robot(*rows)
    robot.masses = None
    robot.inertia_tensors = None
    robot.cm_positions = [
        symbols(f"x_c{i} y_c{i} z_c{i}", real=True) for i in range(1, robot.dof + 1)
    ]
    robot.gravity = (0, 0, -abc.g)
    return robot


def symbolic_6r() -> Robot:
    alphas = (pi / 2, 0, -pi / 2, pi / 2, -pi / 2, 0)
    return fully_symbolic(
        [
            (getattr(abc, f"a{i}"), alpha, getattr(abc, f"d{i}"), q)
            for i, (alpha, q) in enumerate(zip(alphas, JOINTS), 1)
        ]
    )


def timed(function):
    start = time.perf_counter()
    result = function()
    return result, time.perf_counter() - start


def main(quick: bool) -> None:
    rows = []

    def add(case, what, seconds, target, size):
        rows.append((case, what, f"{seconds:8.2f}", target, size))

    puma = puma560()
    M, tM = timed(puma.inertia_matrix)
    C, tC = timed(puma.coriolis_matrix)
    G, tG = timed(puma.gravity_vector)
    add("Puma 560 (numeric)", "inertia_matrix", tM, "", f"{terms(M)} terms")
    add("Puma 560 (numeric)", "coriolis_matrix", tC, "", f"{terms(C)} terms")
    add("Puma 560 (numeric)", "gravity_vector", tG, "", f"{terms(G)} terms")
    add("Puma 560 (numeric)", "M + C + G", tM + tC + tG, "< 60 s", "")
    _, t = timed(puma.dynamic_model)
    add("Puma 560 (numeric)", "dynamic_model (cached M, C, G)", t, "", "")
    equations, t = timed(puma.euler_lagrange_equations)
    add(
        "Puma 560 (numeric)",
        "euler_lagrange_equations",
        t,
        "",
        f"{terms([e.lhs for e in equations])} terms",
    )
    program, t = timed(puma.inverse_dynamics_expression)
    add(
        "Puma 560 (numeric)",
        "inverse_dynamics_expression",
        t,
        "",
        f"{len(program.subexpressions)} lines",
    )
    tau, t = timed(puma.inverse_dynamics_function)
    add("Puma 560 (numeric)", "inverse_dynamics_function", t, "", "")
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-1, 1, (3, 1000, 6))
    _, t = timed(lambda: [tau(q[k], qd[k], qdd[k]) for k in range(1000)])
    add("Puma 560 (numeric)", "tau(q, qd, qdd): 1000 single calls", t, "", f"{t * 1e3:.0f} us/call")
    _, t = timed(lambda: tau(q, qd, qdd))
    add(
        "Puma 560 (numeric)", "tau(q, qd, qdd): one batch of 1000", t, "", f"{t * 1e3:.1f} us/state"
    )

    planar = fully_symbolic([(abc.l1, 0, 0, abc.q1), (abc.l2, 0, 0, abc.q2)])
    _, t = timed(planar.dynamic_model)
    add(
        "planar 2R (symbolic)",
        "dynamic_model",
        t,
        "< 2 s",
        f"{terms(planar.inertia_matrix())} terms in M",
    )
    spatial = fully_symbolic(
        [(0, pi / 2, abc.d1, abc.q1), (abc.a2, 0, 0, abc.q2), (abc.a3, 0, 0, abc.q3)]
    )
    _, t = timed(spatial.dynamic_model)
    add(
        "anthropomorphic 3R (symbolic)",
        "dynamic_model",
        t,
        "< 10 s",
        f"{terms(spatial.inertia_matrix())} terms in M",
    )
    equations, t = timed(spatial.euler_lagrange_equations)
    add(
        "anthropomorphic 3R (symbolic)",
        "euler_lagrange_equations",
        t,
        "",
        f"{terms([e.lhs for e in equations])} terms",
    )

    six = symbolic_6r()
    program, t = timed(six.inverse_dynamics_expression)
    add(
        "6R (symbolic, Puma-like)",
        "inverse_dynamics_expression",
        t,
        "seconds",
        f"{len(program.subexpressions)} lines",
    )
    if not quick:
        M, t = timed(six.inertia_matrix)
        add("6R (symbolic, Puma-like)", "inertia_matrix", t, "", f"{terms(M)} terms")
        G, t = timed(six.gravity_vector)
        add("6R (symbolic, Puma-like)", "gravity_vector", t, "", f"{terms(G)} terms")
        C, t = timed(six.coriolis_matrix)
        add("6R (symbolic, Puma-like)", "coriolis_matrix", t, "", f"{terms(C)} terms")

    header = ("case", "derivation", "seconds", "target", "size")
    widths = [max(len(str(r[k])) for r in [header, *rows]) for k in range(5)]
    line = "  ".join(f"{{:<{w}}}" for w in widths)
    print(line.format(*header))
    print(line.format(*("-" * w for w in widths)))
    for row in rows:
        print(line.format(*row))


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
