"""Each script in examples/ runs as ``python examples/NAME.py --out DIR`` and writes pictures."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs_and_writes_pictures(script, tmp_path):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    result = subprocess.run(
        [sys.executable, str(script), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert result.returncode == 0, result.stderr
    written = [p for p in tmp_path.iterdir() if p.stat().st_size > 0]
    assert written, f"{script.name} wrote nothing to --out"


def test_quick_start_prints_the_seed_values(tmp_path):
    script = Path(__file__).resolve().parents[1] / "examples" / "quick_start.py"
    result = subprocess.run(
        [sys.executable, str(script), "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    assert "l₁⋅cos(q₁(t)) + l₂⋅cos(q₁(t) + q₂(t))" in result.stdout
    # p = (cos(pi/4) + 0.8 cos(pi/12), sin(pi/4) + 0.8 sin(pi/12), 0)
    # (shared/spec/reference-robots.md)
    assert "1.47985" in result.stdout and "0.914162" in result.stdout
    assert {p.suffix for p in tmp_path.iterdir()} == {".png", ".html"}
