"""The example notebooks: generated from the percent scripts, run in a real Jupyter kernel.

``examples/notebooks/NAME.ipynb`` is the conversion of ``examples/NAME.py`` by
``examples/notebooks/make_notebooks.py`` (the scripts are the single source). Each notebook runs
in its own kernel (ipykernel on this interpreter, ``tests/_kernels.py``) through nbclient, in a temporary
working directory, with Matplotlib's inline backend, as a user runs it. The outputs are what a
user sees: no error; the robot as HTML and LaTeX DH tables with one row per joint; the numeric
robot and the results as HTML tables; the figures as PNG images. The run time of each notebook
is printed and written to ``test-output/notebooks/run-times.txt``.
"""

from __future__ import annotations

import base64
import importlib.util
import json
import os
import re
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from _kernels import notebook_client

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "examples" / "notebooks"
REPORT = ROOT / "test-output" / "notebooks" / "run-times.txt"
CELL_TIMEOUT = 600  # seconds for one cell on a loaded machine; a safety net, not an assertion


def load_converter():
    spec = importlib.util.spec_from_file_location("make_notebooks", NOTEBOOKS / "make_notebooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


converter = load_converter()
NAMES = [script.stem for script in converter.percent_scripts()]
# HTML table captions each notebook shows besides its robot: the numeric robot and the results
# (a notebook not listed must show a numeric robot)
SHOWN_TABLES = {
    "anthropomorphic_rrr": ["NumericRobot:", "IKSolution", "Workspace"],
    "puma560_dynamics": ["NumericRobot:", "JointTrajectory", "DynamicsSolution"],
    "ur5_inverse_kinematics": ["NumericRobot:", "PoseIKSolution", "PoseIKTrajectorySolution"],
}


# ---------------------------------------------------------------------------- conversion
def test_notebooks_are_the_conversions_of_the_scripts():
    assert converter.stale_notebooks() == []
    assert {"quick_start", "planar_2r", "puma560_dynamics"} <= set(NAMES)


def test_converter_cells(tmp_path):
    script = tmp_path / "demo.py"
    script.write_text(
        "# %% [markdown]\n# # Title\n#\n# Some *text*.\n\n# %%\nx = 1\n\n\ny = 2\n\n"
        "# %%\n\n# %%\nprint(x + y)\n",
        encoding="utf-8",
    )
    notebook = json.loads(converter.notebook_text(script))
    cells = [(c["cell_type"], "".join(c["source"])) for c in notebook["cells"]]
    assert cells == [
        ("markdown", "# Title\n\nSome *text*."),
        ("code", "x = 1\n\n\ny = 2"),
        ("code", "print(x + y)"),
    ]
    assert [c["id"] for c in notebook["cells"]] == ["demo-1", "demo-2", "demo-3"]
    assert notebook["cells"][1]["outputs"] == [] and notebook["metadata"]["kernelspec"]["name"]
    assert converter.percent_scripts(tmp_path) == [script]


def test_converter_refuses_text_before_the_first_cell(tmp_path):
    script = tmp_path / "loose.py"
    script.write_text("import os\n# %%\nx = 1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="before the first"):
        converter.notebook_text(script)


# ---------------------------------------------------------------------------- execution
def run_notebook(name: str, folder: Path) -> tuple[object, float, BaseException | None]:
    """Execute one notebook in a fresh kernel; the executed notebook, seconds, the error."""
    import nbformat

    notebook = nbformat.read(NOTEBOOKS / f"{name}.ipynb", as_version=4)
    folder.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}  # the kernel's inline one
    env["TMPDIR"] = str(folder)  # the scripts' default output folders go there too
    client = notebook_client(notebook, folder, CELL_TIMEOUT)
    start = time.perf_counter()
    try:
        client.execute(env=env)
    except Exception as error:  # CellExecutionError, kernel death: reported by the tests
        return notebook, time.perf_counter() - start, error
    return notebook, time.perf_counter() - start, None


@pytest.fixture(scope="module")
def executed(tmp_path_factory) -> dict:
    """Every notebook executed, two kernels at a time, each in its folder ``root / name``."""
    root = tmp_path_factory.mktemp("notebooks")
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {name: pool.submit(run_notebook, name, root / name) for name in NAMES}
        results = {name: future.result() for name, future in futures.items()}
    lines = [f"{name}: {seconds:.1f} s" for name, (_, seconds, _) in results.items()]
    results["folders"] = {name: root / name for name in NAMES}
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    REPORT.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\nnotebook run times (two kernels at a time):\n  " + "\n  ".join(lines))
    return results


def outputs(notebook) -> list:
    return [
        output for cell in notebook.cells if cell.cell_type == "code" for output in cell.outputs
    ]


def rich(notebook, mime: str) -> list[str]:
    """The ``mime`` data of every display and result output."""
    return [o["data"][mime] for o in outputs(notebook) if mime in o.get("data", {})]


@pytest.mark.parametrize("name", NAMES)
def test_notebook_runs_without_error(executed, name):
    notebook, _, error = executed[name]
    assert error is None, f"{name}.ipynb: {error}"
    assert [o for o in outputs(notebook) if o["output_type"] == "error"] == []
    assert all(cell.execution_count for cell in notebook.cells if cell.cell_type == "code")


@pytest.mark.parametrize("name", NAMES)
def test_notebook_shows_the_robot_as_html_and_latex_dh_tables(executed, name):
    notebook = executed[name][0]
    shown = [o["data"] for o in outputs(notebook) if "text/latex" in o.get("data", {})]
    robots = [d for d in shown if "text/html" in d and d["text/html"].startswith("<table>")]
    assert robots, f"{name}.ipynb displays no robot"
    for data in robots:
        html, latex = data["text/html"], data["text/latex"]
        dof = int(re.search(r"\((?:standard|modified) DH, (\d+) DOF\)", html).group(1))
        assert html.count("<tr>") == dof + 1  # the header and one row per joint
        assert "\\(\\alpha_i\\)" in html and "\\(\\theta_i\\)" in html
        assert "\\begin{array}" in latex and latex.count("\\\\") == dof + 1
        assert data["text/plain"].startswith("Robot ") and len(data["text/plain"]) == 6 + dof


@pytest.mark.parametrize("name", NAMES)
def test_notebook_shows_numeric_and_result_tables(executed, name):
    notebook = executed[name][0]
    captions = [
        re.search(r"<caption>(.*?)</caption>", html).group(1)
        for html in rich(notebook, "text/html")
        if html.startswith("<table><caption>")
    ]
    for expected in SHOWN_TABLES.get(name, ["NumericRobot:"]):
        assert any(c == expected or c.startswith(expected) for c in captions), (expected, captions)


@pytest.mark.parametrize("name", NAMES)
def test_notebook_writes_its_pictures(executed, name):
    """What the script writes to ``--out`` (a ``moro-*`` folder under TMPDIR by default)."""
    folders = list(executed["folders"][name].glob("moro-*"))
    written = [path for folder in folders for path in folder.iterdir() if path.stat().st_size > 0]
    assert written, f"{name}.ipynb wrote nothing to its output folder"


@pytest.mark.parametrize("name", NAMES)
def test_notebook_figures_are_png(executed, name):
    images = rich(executed[name][0], "image/png")
    assert images, f"{name}.ipynb shows no figure"
    for image in images:
        assert base64.b64decode(image)[:8] == b"\x89PNG\r\n\x1a\n"
