"""URDF -> Robot -> URDF -> Robot for every serial arm of example-robot-data, run by hand.

``python tests/benchmarks/bench_urdf_round_trip.py [tolerance ...]``

Prints one Markdown table per DH-fit tolerance (default: the import's default, 1e-5, and a
tight 1e-10): per arm the largest differences between the first and the re-imported robot at
random states (tool pose, Jacobian, mass matrix, RNEA), whether the position, velocity and
effort limits and the friction came back equal, the meshes before and after (and how many
were found as files), whether they are equal (kind, link, name, file, scale) and the largest
difference of their world poses. No mesh is loaded. See ``tests/_round_trip.py``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/: the shared round trip

from _round_trip import round_trip  # noqa: E402

from moro._io.dh_from_axes import DEFAULT_TOLERANCE  # noqa: E402
from moro._io.example_robot_data import ROBOTS  # noqa: E402

HEADER = (
    "| arm | dof | FK | J | M | RNEA | limits equal | friction equal | meshes (found) "
    "| meshes equal | mesh pose |\n|---|---|---|---|---|---|---|---|---|---|---|"
)


def row(name: str, tolerance: float) -> str:
    """One table row: the round trip of ``name`` with the DH fit's ``tolerance``."""
    r = round_trip(name, samples=20, tolerance=tolerance)
    errors = " | ".join(f"{x:.1e}" for x in (r.fk, r.jacobian, r.mass_matrix, r.rnea))
    meshes = f"{r.meshes[0]} -> {r.meshes[1]} ({r.meshes_found})"
    return (
        f"| {name} | {r.dof} | {errors} | {r.limits_equal} | {r.friction_equal} | {meshes} "
        f"| {r.meshes_equal} | {r.mesh_placement:.1e} |"
    )


def main(tolerances: list[float]) -> None:
    for tolerance in tolerances:
        start = time.perf_counter()
        print(f"\nDH-fit tolerance {tolerance:g}\n\n{HEADER}")
        for name in ROBOTS:
            print(row(name, tolerance))
        print(f"\n{len(ROBOTS)} arms in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main([float(x) for x in sys.argv[1:]] or [DEFAULT_TOLERANCE, 1e-10])
