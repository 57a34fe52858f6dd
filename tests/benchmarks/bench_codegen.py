"""Benchmark of code generation (``robot.generate_code``) for the Puma 560.

Run by hand: ``python tests/benchmarks/bench_codegen.py``.

Prints, per function: the generation time (the symbolic derivation, then CSE and printing; the
robot is fresh for each function so derivations are not shared), the size of the generated
NumPy and C code, and the time per call of the generated NumPy function (one state, and a batch
of 10,000 states), of the generated C function called in a loop by a small C driver (one state,
``cc -O2``, no Python in the way) and of the numeric (Pinocchio) model from Python, measured on
this machine in one run. Without a C compiler the C columns are empty.
"""

from __future__ import annotations

import importlib.util
import shutil
import subprocess
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

from moro.robots import puma560

FUNCTIONS = ("T", "J", "G", "M", "C", "rnea")
ARITY = {"T": 1, "J": 1, "M": 1, "C": 2, "G": 1, "rnea": 3}
SHAPES = {"T": (4, 4), "J": (6, 6), "M": (6, 6), "C": (6, 6), "G": (6,), "rnea": (6,)}
BATCH = 10_000


def per_call(function, *arguments, repeat: int = 5) -> float:
    """Best time per call in seconds."""
    timer = timeit.Timer(lambda: function(*arguments))
    number, _ = timer.autorange()
    return min(timer.repeat(repeat, number)) / number


def load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_DRIVER = """#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "{header}"

int main(void)
{{
    double q[6] = {{0.1, -0.4, 0.7, 0.2, -0.3, 0.5}}, qd[6] = {{0.3, 0.1, -0.2, 0.4, 0.5, -0.1}};
    double qdd[6] = {{-0.5, 0.2, 0.1, 0.3, -0.2, 0.4}}, out[36], sink = 0;
    struct timespec start, stop;
    long n = {calls};
    clock_gettime(CLOCK_MONOTONIC, &start);
    for (long i = 0; i < n; i++) {{
        q[i % 6] += 1e-9;
        {call};
        sink += out[0];
    }}
    clock_gettime(CLOCK_MONOTONIC, &stop);
    double ns = (stop.tv_sec - start.tv_sec) * 1e9 + (stop.tv_nsec - start.tv_nsec);
    printf("%.1f %g\\n", ns / n, sink);
    return 0;
}}
"""


def c_nanoseconds(folder: Path, name: str, calls: int = 200_000) -> float | None:
    """Time per call of the generated C function ``name`` in a C loop (``-O2``), or None."""
    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return None
    source, header = puma560().generate_code(folder / f"puma_{name}.c", (name,), "c")
    arguments = ", ".join(("q", "qd", "qdd")[: ARITY[name]])
    driver = folder / f"driver_{name}.c"
    call = f"puma_{name}_{name}({arguments}, out)"
    driver.write_text(_DRIVER.format(header=header.name, calls=calls, call=call))
    program = folder / f"driver_{name}"
    subprocess.run([compiler, "-O2", "-o", program, driver, source, "-lm"], check=True)
    output = subprocess.run([program], check=True, capture_output=True, text=True).stdout
    return float(output.split()[0])


def main() -> None:
    numeric = puma560().numeric()
    reference = {
        "T": numeric.fk,
        "J": numeric.jacobian,
        "M": numeric.mass_matrix,
        "C": numeric.coriolis_matrix,
        "G": numeric.gravity,
        "rnea": numeric.rnea,
    }
    rng = np.random.default_rng(0)
    one = list(rng.uniform(-2, 2, (3, 6)))
    batch = list(rng.uniform(-2, 2, (3, BATCH, 6)))
    header = (
        "function", "generate s", "py bytes", "c bytes", "py 1 us", "C loop 1 us", "numeric 1 us",
        f"py {BATCH} ms", f"numeric {BATCH} ms",
    )  # fmt: skip
    print(" | ".join(header))
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        for name in FUNCTIONS:
            start = time.perf_counter()
            (path,) = puma560().generate_code(folder / f"puma_{name}.py", (name,))
            seconds = time.perf_counter() - start
            generated, arity = getattr(load(path), name), ARITY[name]
            c_ns = c_nanoseconds(folder, name)
            c_path = folder / f"puma_{name}.c"
            cells = [
                name,
                f"{seconds:.2f}",
                str(path.stat().st_size),
                str(c_path.stat().st_size) if c_ns is not None else "",
                f"{per_call(generated, *one[:arity]) * 1e6:.1f}",
                "" if c_ns is None else f"{c_ns / 1e3:.3f}",
                f"{per_call(reference[name], *one[:arity]) * 1e6:.1f}",
                f"{per_call(generated, *batch[:arity], repeat=3) * 1e3:.1f}",
                f"{per_call(reference[name], *batch[:arity], repeat=3) * 1e3:.1f}",
            ]
            print(" | ".join(cells), flush=True)


if __name__ == "__main__":
    main()
