"""The README's Python example runs as written and shows what its comments say."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from sympy import cos

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_python_blocks_run():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.DOTALL)
    assert blocks, "the README shows a Python example"
    namespace: dict = {}
    for block in blocks:
        exec(compile(block, str(README), "exec"), namespace)
    robot, q1, q2 = namespace["robot"], namespace["q1"], namespace["q2"]
    assert cos(q1 + q2) in robot.T.atoms(cos) and robot.J.shape == (6, 2)
    l1, l2 = namespace["l1"], namespace["l2"]
    pose = robot.numeric({l1: 1.0, l2: 0.8}).fk([0.785, -0.524])
    expected = [np.cos(0.785) + 0.8 * np.cos(0.261), np.sin(0.785) + 0.8 * np.sin(0.261), 0]
    np.testing.assert_allclose(pose[:3, 3], expected, atol=1e-12)
