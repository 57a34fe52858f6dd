"""Benchmark of solve_pose_ik: success rate and time per solve on random reachable targets.

Run by hand: ``python tests/benchmarks/bench_ik.py [N] [robot ...]`` (default N = 1000 targets
per robot, robots UR5, Puma560, Panda). Not part of the test suite.

Targets are the FK of uniform random q within the joint limits; every solve starts from a
random guess (``q0=None``) drawn from a Generator seeded per target, tolerances 1e-6 m and
1e-6 rad, up to 10 restarts; each time is the fastest of 3 identical solves. For reference,
a plain Pinocchio damped-least-squares loop (the pattern of Pinocchio's IK example: error
``log6(T^-1 T_target)``, Jacobian ``Jlog6 . J_local``, ``dq = J^T (J J^T + 1e-6 I)^-1 e``,
full step, clipped to the limits, the same convergence test, up to 100 iterations per attempt
and 10 random restarts) solves the first quarter of the targets in the same run, right after
ours. The machine is shared: compare the columns of one run (``DLS it/solve`` is our median
time per solve in DLS iterations), not runs.

A last line times the budgets: ``solve_position_ik`` with ``restarts=10**6`` on an unreachable
target of the planar 2R arm (each method), which stops early as "appears unreachable".
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from moro import robots
from moro.inverse_kinematics import solve_pose_ik, solve_position_ik

ROBOTS = {"UR5": robots.ur5, "Puma560": robots.puma560, "Panda": robots.panda}
RESTARTS = 10
DLS_DAMPING = 1e-6  # lambda^2 of the reference loop
DLS_MAX_ITER = 100
TOLERANCE = 1e-6
REPEATS = 3  # each time is the fastest of this many identical solves


def dls_solve(numeric, target: np.ndarray, rng: np.random.Generator) -> tuple[bool, int]:
    """The reference loop: ``(converged, iterations of all attempts)``."""
    import pinocchio as pin

    model, data = numeric.model, numeric.data
    frame = model.getFrameId(numeric.chain.tool_frame)
    lower, upper = numeric.joint_limits.T
    goal, identity = pin.SE3(target), np.eye(6)
    iterations = 0
    for _ in range(RESTARTS + 1):
        q = rng.uniform(lower, upper)
        for _ in range(DLS_MAX_ITER):
            pin.forwardKinematics(model, data, q)
            error_pose = pin.updateFramePlacement(model, data, frame).actInv(goal)
            position, rotation = error_pose.translation, pin.log3(error_pose.rotation)
            if np.linalg.norm(position) <= TOLERANCE and np.linalg.norm(rotation) <= TOLERANCE:
                return True, iterations
            error = pin.log6(error_pose).vector
            J = pin.Jlog6(error_pose.inverse()) @ pin.computeFrameJacobian(
                model, data, q, frame, pin.LOCAL
            )
            dq = J.T @ np.linalg.solve(J @ J.T + DLS_DAMPING * identity, error)
            q = np.clip(q + dq, lower, upper)
            iterations += 1
    return False, iterations


def _summary(times: list, iterations: list, converged: int) -> dict:
    times = np.array(times) * 1e3
    return {
        "success": 100.0 * converged / len(times),
        "median_ms": float(np.median(times)),
        "p90_ms": float(np.percentile(times, 90)),
        "mean_ms": float(times.mean()),
        "median_iters": float(np.median(iterations)),
        "us_per_iter": 1e3 * float(times.sum()) / max(1, sum(iterations)),
    }


def _timed(solve, targets, seed: int) -> dict:
    """Time ``solve(target, rng)`` on every target: the fastest of REPEATS identical runs (each
    from a fresh ``default_rng([seed, k])``), which filters out the load of the shared machine.
    One solver at a time: interleaving two solvers makes both run on cold CPU caches."""
    times, iterations, converged = [], [], 0
    for k, target in enumerate(targets):
        best = math.inf
        for _ in range(REPEATS):
            rng = np.random.default_rng([seed, k])
            start = time.perf_counter()
            ok, count = solve(target, rng)
            best = min(best, time.perf_counter() - start)
        times.append(best)
        iterations.append(count)
        converged += ok
    return _summary(times, iterations, converged)


def bench(name: str, make, count: int, seed: int) -> dict:
    robot = make()
    numeric = robot.numeric()
    rng = np.random.default_rng(seed)
    lower, upper = numeric.joint_limits.T
    targets = numeric.fk(rng.uniform(lower, upper, size=(count, robot.dof)))
    worst = []

    def moro_solve(target, rng):
        solution = solve_pose_ik(robot, target, random_state=rng, restarts=RESTARTS)
        if solution.converged:
            worst.append(max(solution.position_error, solution.orientation_error))
        return solution.converged, solution.iterations

    moro_solve(targets[0], np.random.default_rng(0))  # warm-up (imports, caches)
    dls_solve(numeric, targets[0], np.random.default_rng(0))
    row = {"robot": name, "dof": robot.dof, "moro": _timed(moro_solve, targets, seed + 1)}
    row["dls"] = _timed(
        lambda target, rng: dls_solve(numeric, target, rng), targets[: max(1, count // 4)], seed + 2
    )
    row["worst_error"] = max(worst, default=0.0)
    return row


def unreachable() -> str:
    """Seconds of ``solve_position_ik(planar_2r(1, 1), [5, 0, 0], restarts=10**6)`` per method."""
    arm = robots.planar_2r(1, 1)
    solve_position_ik(arm, [1.0, 0.5, 0.0])  # warm-up
    cells = []
    for method in ("lm", "newton", "ccd"):
        start = time.perf_counter()
        solution = solve_position_ik(arm, [5, 0, 0], restarts=10**6, method=method, random_state=0)
        seconds = time.perf_counter() - start
        cells.append(f"{method} {seconds:.3f} s ({solution.iterations} it, {solution.error:.4f} m)")
    return "unreachable 2R target, restarts=10**6: " + ", ".join(cells)


def main(count: int = 1000, names=tuple(ROBOTS)) -> None:
    print(
        f"solve_pose_ik, {count} random reachable targets per robot, tol {TOLERANCE:g} m / "
        f"{TOLERANCE:g} rad, restarts <= {RESTARTS}; DLS = the plain Pinocchio loop, same run"
    )
    header = (
        f"{'robot':<9}{'dof':>4}{'success %':>10}{'median ms':>10}{'p90 ms':>8}{'mean ms':>8}"
        f"{'med it':>7}{'us/it':>7}{'max err':>9} |{'DLS %':>7}{'DLS med ms':>11}{'DLS us/it':>10}"
        f"{'DLS it/solve':>13}"
    )
    print(header)
    print("-" * len(header))
    for seed, (name, make) in enumerate(ROBOTS.items()):
        if name not in names:
            continue
        row = bench(name, make, count, seed=100 + 10 * seed)
        ours, dls = row["moro"], row["dls"]
        print(
            f"{row['robot']:<9}{row['dof']:>4}{ours['success']:>10.1f}{ours['median_ms']:>10.3f}"
            f"{ours['p90_ms']:>8.3f}{ours['mean_ms']:>8.3f}{ours['median_iters']:>7.0f}"
            f"{ours['us_per_iter']:>7.1f}{row['worst_error']:>9.1e} |{dls['success']:>7.1f}"
            f"{dls['median_ms']:>11.3f}{dls['us_per_iter']:>10.1f}"
            f"{1e3 * ours['median_ms'] / dls['us_per_iter']:>13.1f}",
            flush=True,
        )
    print(unreachable())


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000, tuple(sys.argv[2:]) or tuple(ROBOTS))
