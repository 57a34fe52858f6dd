"""Numeric robot against raw Pinocchio and lambdify, per call and in batches (UR5 and Puma 560).

Run: ``python tests/benchmarks/bench_numeric.py``. Ratios are measured in one process; the raw
calls are written the usual way (model and data built once, ``forwardKinematics`` +
``updateFramePlacements`` + ``data.oMf[id].homogeneous``).
"""

from __future__ import annotations

import os
import platform
import timeit

import numpy as np
import pinocchio as pin
from sympy import lambdify

from moro import robots


def per_call(function, number=20000, repeat=7) -> float:
    """Best time of one call, in microseconds."""
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number * 1e6


def batch_time(function, repeat=7) -> float:
    """Best time of one call, in milliseconds."""
    return min(timeit.repeat(function, number=1, repeat=repeat)) * 1e3


def main() -> None:
    rng = np.random.default_rng(0)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, Pinocchio {pin.__version__}, NumPy {np.__version__}"
    )
    ur5 = robots.ur5()
    puma = robots.puma560()
    n_ur5 = ur5.numeric()
    n_puma = puma.numeric()
    q, qd, qdd = rng.uniform(-1, 1, (3, 6))
    model, data, tool = n_ur5.model, n_ur5.data, n_ur5.model.getFrameId("tool")
    dmodel, ddata = n_puma.model, n_puma.data

    def raw_fk():
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        return data.oMf[tool].homogeneous

    def raw_jacobian():
        return pin.computeFrameJacobian(
            model, data, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )

    rows = [
        ("fk (UR5)", raw_fk, lambda: n_ur5.fk(q)),
        ("jacobian (UR5)", raw_jacobian, lambda: n_ur5.jacobian(q)),
        (
            "rnea (Puma 560)",
            lambda: pin.rnea(dmodel, ddata, q, qd, qdd),
            lambda: n_puma.rnea(q, qd, qdd),
        ),
        (
            "aba (Puma 560)",
            lambda: pin.aba(dmodel, ddata, q, qd, qdd),
            lambda: n_puma.aba(q, qd, qdd),
        ),
    ]
    print("\nper call            raw pinocchio   moro     ratio")
    for name, raw, ours in rows:
        t_raw, t_ours = per_call(raw), per_call(ours)
        print(f"{name:<18} {t_raw:9.3f} us {t_ours:8.3f} us {t_ours / t_raw:6.2f}x")

    T_lambda = lambdify(ur5.qs, ur5.T, cse=True)
    J_lambda = lambdify(ur5.qs, ur5.J, cse=True)
    print("\nagainst sympy.lambdify (UR5)   lambdify   moro    speed-up")
    for name, lam, ours in (
        ("T / fk", lambda: T_lambda(*q), lambda: n_ur5.fk(q)),
        ("J / jacobian", lambda: J_lambda(*q), lambda: n_ur5.jacobian(q)),
    ):
        t_lam, t_ours = per_call(lam, number=5000), per_call(ours)
        print(f"{name:<28} {t_lam:8.2f} us {t_ours:6.2f} us {t_lam / t_ours:7.1f}x")

    N = 10_000
    Q, QD, QDD = (rng.uniform(-np.pi, np.pi, (N, 6)) for _ in range(3))

    def raw_fk_loop():
        out = np.empty((N, 4, 4))
        for k in range(N):
            pin.forwardKinematics(model, data, Q[k])
            pin.updateFramePlacements(model, data)
            out[k] = data.oMf[tool].homogeneous
        return out

    def raw_jacobian_loop():
        return np.array(
            [pin.computeFrameJacobian(model, data, x, tool, pin.LOCAL_WORLD_ALIGNED) for x in Q]
        )

    def raw_rnea_loop():
        return np.array([pin.rnea(dmodel, ddata, a, b, c) for a, b, c in zip(Q, QD, QDD)])

    threads = os.cpu_count() or 1
    pool = pin.ModelPool(dmodel, threads)
    tau = np.empty((6, N), order="F")
    Qf, QDf, QDDf = (np.asfortranarray(x.T) for x in (Q, QD, QDD))

    def raw_rnea_parallel():
        pin.rneaInParallel(threads, pool, Qf, QDf, QDDf, tau)
        return tau

    T_entries = lambdify(ur5.qs, list(ur5.T), cse=True, modules="numpy")

    def lambdify_fk_batch():
        entries = np.broadcast_arrays(*T_entries(*Q.T))
        return np.stack(entries, axis=-1).reshape(N, 4, 4)

    print(f"\nbatch of {N:,}           raw loop    other                 moro")
    t_lam = batch_time(lambdify_fk_batch)
    t_fk_raw, t_fk = batch_time(raw_fk_loop), batch_time(lambda: n_ur5.fk(Q))
    t_jac_raw, t_jacobian = batch_time(raw_jacobian_loop), batch_time(lambda: n_ur5.jacobian(Q))
    t_rnea_raw, t_rnea_parallel = batch_time(raw_rnea_loop), batch_time(raw_rnea_parallel)
    t_rnea = batch_time(lambda: n_puma.rnea(Q, QD, QDD))
    print(f"fk (UR5)            {t_fk_raw:8.2f} ms  lambdify {t_lam:6.2f} ms   {t_fk:6.2f} ms")
    print(f"jacobian (UR5)      {t_jac_raw:8.2f} ms  {'':16}   {t_jacobian:6.2f} ms")
    print(
        f"rnea (Puma 560)     {t_rnea_raw:8.2f} ms  parallel {t_rnea_parallel:6.2f} ms   "
        f"{t_rnea:6.2f} ms"
    )


if __name__ == "__main__":
    main()
