"""Write ``examples/notebooks/NAME.ipynb`` from each percent script ``examples/NAME.py``.

The scripts are the single source: a line ``# %%`` starts a code cell, ``# %% [markdown]`` a
Markdown cell whose lines lose their leading ``# ``. The notebooks are written without outputs,
with cell ids made from the script name, so that a script converts to the same bytes every time
(``tests/test_notebooks.py`` checks the committed notebooks against the scripts).

Run: ``python examples/notebooks/make_notebooks.py`` (rewrite the notebooks) or
``python examples/notebooks/make_notebooks.py --check`` (exit status 1, naming the notebooks
that are missing, stale or without a script).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

NOTEBOOKS = Path(__file__).resolve().parent
EXAMPLES = NOTEBOOKS.parent
CELL_MARKER = "# %%"
MARKDOWN_MARKER = "# %% [markdown]"
KERNELSPEC = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}


def percent_scripts(folder: Path = EXAMPLES) -> list[Path]:
    """The scripts of ``folder`` with at least one ``# %%`` cell marker, sorted by name."""
    return sorted(
        path
        for path in folder.glob("*.py")
        if any(line.startswith(CELL_MARKER) for line in path.read_text("utf-8").splitlines())
    )


def _markdown_line(line: str) -> str:
    if line.startswith("# "):
        return line[2:]
    if line.rstrip() == "#":
        return ""
    raise ValueError(f"a Markdown cell line must start with '# ' or be '#', got {line!r}")


def _cells(text: str) -> list[tuple[str, list[str]]]:
    """``(kind, lines)`` per cell, kind ``"code"`` or ``"markdown"``, blank edges removed."""
    cells: list[tuple[str, list[str]]] = []
    for line in text.splitlines():
        if line.startswith(MARKDOWN_MARKER):
            cells.append(("markdown", []))
        elif line.startswith(CELL_MARKER):
            cells.append(("code", []))
        elif cells:
            kind, lines = cells[-1]
            lines.append(_markdown_line(line) if kind == "markdown" and line else line)
        elif line.strip():
            raise ValueError(f"text before the first '# %%' marker: {line!r}")
    trimmed = []
    for kind, lines in cells:
        while lines and not lines[-1].strip():
            lines.pop()
        while lines and not lines[0].strip():
            lines.pop(0)
        if lines:
            trimmed.append((kind, lines))
    return trimmed


def notebook_text(script: Path) -> str:
    """The notebook (nbformat 4.5 JSON, no outputs) of the percent script ``script``."""
    cells = []
    for index, (kind, lines) in enumerate(_cells(script.read_text("utf-8")), start=1):
        source = [line + "\n" for line in lines[:-1]] + [lines[-1]]
        cell = {"cell_type": kind, "id": f"{script.stem}-{index}", "metadata": {}}
        if kind == "code":
            cell.update(execution_count=None, outputs=[])
        cell["source"] = source
        cells.append(cell)
    notebook = {
        "cells": cells,
        "metadata": {
            "kernelspec": KERNELSPEC,
            "language_info": {"name": "python"},
            "moro": {"source": f"examples/{script.name}"},
        },
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    return json.dumps(notebook, indent=1, ensure_ascii=False) + "\n"


def notebook_path(script: Path) -> Path:
    """``examples/notebooks/NAME.ipynb`` for ``examples/NAME.py``."""
    return NOTEBOOKS / f"{script.stem}.ipynb"


def stale_notebooks() -> list[str]:
    """Messages for each notebook missing, different from its script's conversion or orphaned."""
    scripts = percent_scripts()
    problems = [
        f"{notebook_path(s).name} is missing or differs from examples/{s.name}"
        for s in scripts
        if not notebook_path(s).is_file() or notebook_path(s).read_text("utf-8") != notebook_text(s)
    ]
    expected = {notebook_path(s).name for s in scripts}
    problems += [
        f"{path.name} has no percent script examples/{path.stem}.py"
        for path in sorted(NOTEBOOKS.glob("*.ipynb"))
        if path.name not in expected
    ]
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Convert the percent scripts to notebooks.")
    parser.add_argument("--check", action="store_true", help="only report stale notebooks")
    arguments = parser.parse_args(argv)
    if arguments.check:
        problems = stale_notebooks()
        for problem in problems:
            print(problem, file=sys.stderr)
        return 1 if problems else 0
    for script in percent_scripts():
        notebook_path(script).write_text(notebook_text(script), "utf-8")
        print("wrote", notebook_path(script).relative_to(EXAMPLES.parent))
    return 0


if __name__ == "__main__":
    sys.exit(main())
