"""``python examples/quick_start.py --out DIR``, the README's first command, run as a user runs it.

Every script in examples/ (quick_start included) also runs as its notebook, in a Jupyter kernel,
with its outputs and written pictures checked (tests/test_notebooks.py): the notebooks are the
conversions of the scripts, so running each script a second time here would test nothing more.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def test_quick_start_prints_the_seed_values(tmp_path):
    script = Path(__file__).resolve().parents[1] / "examples" / "quick_start.py"
    result = subprocess.run(
        [sys.executable, str(script), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert result.returncode == 0, result.stderr
    assert "l₁⋅cos(q₁(t)) + l₂⋅cos(q₁(t) + q₂(t))" in result.stdout
    # p = (cos(pi/4) + 0.8 cos(pi/12), sin(pi/4) + 0.8 sin(pi/12), 0)
    # (shared/spec/reference-robots.md)
    assert "1.47985" in result.stdout and "0.914162" in result.stdout
    written = {p.suffix for p in tmp_path.iterdir() if p.stat().st_size > 0}
    assert written == {".png", ".html"}
