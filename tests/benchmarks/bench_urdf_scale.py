"""URDF import at scale, run by hand.

``python tests/benchmarks/bench_urdf_scale.py``

Prints the time of ``Robot.from_urdf`` on generated chains of 1k, 10k and 30k links (one
revolute joint, the rest fixed; target: 30k in < 2 s, i.e. linear in the number of links), and
the time and peak RSS of refusing a 200 MB document (7.77 M links) over the 50 MB default
limit (target: < 1 s, the file unread), and a 54 MB one (7.77 M ``<link/>``) under a raised
byte limit, refused by the element count; each refusal in a fresh process.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from moro import Robot


def chain(links: int) -> str:
    """A URDF chain of ``links`` + 1 links: one revolute joint, then fixed joints."""
    parts = ['<robot name="long">', *(f'<link name="l{k}"/>' for k in range(links + 1))]
    parts.append(
        '<joint name="j0" type="revolute"><parent link="l0"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )
    parts += [
        f'<joint name="j{k}" type="fixed"><parent link="l{k}"/><child link="l{k + 1}"/>'
        '<origin xyz="0 0 0.0001" rpy="0 0 0"/></joint>'
        for k in range(1, links)
    ]
    return "\n".join([*parts, "</robot>"])


REFUSE = """
import resource, sys, time
from moro.urdf import robot_from_urdf
from moro.errors import InvalidFileError
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
start = time.perf_counter()
try:
    robot_from_urdf(sys.argv[1], max_bytes=int(sys.argv[2]) if len(sys.argv) > 2 else None)
except InvalidFileError as error:
    message = str(error)
elapsed = time.perf_counter() - start
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{elapsed:.3f} {before:.0f} {rss:.0f} {message}")
"""


def bench_chains(folder: Path) -> None:
    for links in (1_000, 10_000, 30_000):
        path = folder / f"chain{links}.urdf"
        path.write_text(chain(links))
        start = time.perf_counter()
        robot = Robot.from_urdf(path, tip_link=f"l{links}")
        elapsed = time.perf_counter() - start
        size = path.stat().st_size / 1e6
        assert robot.dof == 1
        print(f"from_urdf, {links:6d}-link chain ({size:4.1f} MB): {elapsed:6.3f} s")


def _refuse(path: Path, *arguments: str) -> None:
    size = os.stat(path).st_size / 1e6
    result = subprocess.run(
        [sys.executable, "-c", REFUSE, str(path), *arguments],
        capture_output=True,
        text=True,
        check=True,
    )
    elapsed, before, rss, message = result.stdout.split(" ", 3)
    print(
        f"refusing a {size:.0f} MB URDF{' (max_bytes=' + arguments[0] + ')' if arguments else ''}"
        f": {float(elapsed):.3f} s (target < 1 s), peak RSS {rss} MB ({before} MB after import)"
    )
    print(f"  {message.strip()[:150]}")


def bench_refusal(folder: Path) -> None:
    """B23: 7.77 M links named in 200 MB; then 7.77 M bare ``<link/>`` (54 MB) under a raised
    byte limit, refused by the element count."""
    links = 7_770_000
    for name, template, arguments in [
        ("named.urdf", '<link name="link{:08d}"/>\n', ()),
        ("bare.urdf", "<link/>", ("60000000",)),
    ]:
        path = folder / name
        with open(path, "w") as file:
            file.write('<robot name="huge">')
            for start in range(0, links, 100_000):
                file.write("".join(template.format(k) for k in range(start, start + 100_000)))
            file.write('<link name="a"/><link name="b"/></robot>')
        _refuse(path, *arguments)
        path.unlink()


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        bench_chains(Path(folder))
        bench_refusal(Path(folder))


if __name__ == "__main__":
    main()
