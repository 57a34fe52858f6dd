"""Memory of large batch calls: peak RSS against the result's size, and RSS after ``del``.

Run: ``python tests/benchmarks/bench_memory.py`` (each case in a fresh subprocess, so peaks are
independent; ``python tests/benchmarks/bench_memory.py CASE`` runs one). RSS is read from
``/proc/self/status`` (VmRSS now, VmHWM the peak); "before" is taken after building the robot,
the input arrays and a small warm-up call. Targets: peak - before <= 1.3 x result, and after
``del`` within 10% of before.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np

N = 1_000_000
CASES = ("fk", "jacobian", "rnea", "mass_matrix", "planar_2r x32")


def rss_mb() -> tuple[float, float]:
    """(VmRSS, VmHWM) of this process, MB."""
    values = {}
    with open("/proc/self/status") as status:
        for line in status:
            key, _, rest = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                values[key] = int(rest.split()[0]) / 1024
    return values["VmRSS"], values["VmHWM"]


def reset_peak() -> None:
    """Reset VmHWM to the current RSS (Linux: write 5 to /proc/self/clear_refs)."""
    with open("/proc/self/clear_refs", "w") as refs:
        refs.write("5")


def run_case(case: str) -> None:
    """Print ``case result_mb before peak after`` for one case."""
    from moro import robots

    rng = np.random.default_rng(0)
    if case == "planar_2r x32":
        from sympy import symbols

        l1, l2 = symbols("l1 l2")
        robot = robots.planar_2r(l1, l2)  # one robot, 32 cached numeric models
        q = rng.uniform(-3, 3, (300_000, 2))
        robot.numeric({l1: 0.5, l2: 0.5}).fk(q[:10])
        before = rss_mb()[0]
        reset_peak()
        for k in range(32):
            out = robot.numeric({l1: 1.0 + k / 32, l2: 0.5 + k / 64}).fk(q)
            result_mb = out.nbytes / 2**20
            del out
        after, peak = rss_mb()
        print(f"{case} {result_mb:.1f} {before:.1f} {peak:.1f} {after:.1f}")
        return
    numeric = (robots.ur5() if case in ("fk", "jacobian") else robots.puma560()).numeric()
    q = rng.uniform(-3, 3, (N, 6))
    states = (q, q.copy(), q.copy()) if case == "rnea" else (q,)
    getattr(numeric, case)(*(x[:10] for x in states))
    before = rss_mb()[0]
    reset_peak()
    out = getattr(numeric, case)(*states)
    result_mb = out.nbytes / 2**20
    del out
    after, peak = rss_mb()
    print(f"{case} {result_mb:.1f} {before:.1f} {peak:.1f} {after:.1f}")


def main() -> None:
    print(f"{'case':<16} {'result MB':>10} {'before':>8} {'peak':>8} {'after del':>10}  ratio")
    for case in CASES:
        line = subprocess.run(
            [sys.executable, __file__, case], capture_output=True, text=True, check=True
        ).stdout.split()
        result, before, peak, after = map(float, line[-4:])
        ratio = (peak - before) / result
        print(f"{case:<16} {result:10.1f} {before:8.1f} {peak:8.1f} {after:10.1f}  {ratio:.2f}x")


if __name__ == "__main__":
    if len(sys.argv) > 1:
        run_case(" ".join(sys.argv[1:]))
    else:
        main()
