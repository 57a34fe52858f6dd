"""The layering of DESIGN.md, read from the source with ``ast`` (no module is imported).

- Engines (Pinocchio, coal, meshcat, yourdfpy, lxml, and ``ctypes`` for compiled kernels) are
  imported under ``adapters/`` only.
- ``adapters/`` imports neither SymPy nor the facade (``moro.core`` and the public modules): it
  takes chains and NumPy arrays.
- No module imports a private name (``_name``) from another module.
- ``import moro`` loads no engine (checked in a fresh interpreter).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ENGINES = {"pinocchio", "coal", "hppfcl", "meshcat", "yourdfpy", "lxml"}
# ctypes loads compiled kernels: under adapters/ only, but NumPy imports it with moro
BOUNDARY = ENGINES | {"ctypes"}
FACADE = {
    "moro.core",
    "moro.differential_kinematics",
    "moro.dynamics",
    "moro.inverse_kinematics",
    "moro.numeric",
    "moro.robots",
    "moro.trajectory",
    "moro.urdf",
    "moro.visualization",
    "moro.workspace",
    "moro.cli",
}
SOURCES = sorted((ROOT / "moro").rglob("*.py")) + sorted((ROOT / "adapters").rglob("*.py"))


def _imports(path: Path) -> list[tuple[int, str, list[str]]]:
    """``(line, module, imported names)`` of every import statement in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name, []) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module, [alias.name for alias in node.names]))
    return found


def _is_module(package: str, name: str) -> bool:
    """True when ``from package import name`` imports a module (private modules are fine)."""
    parts = package.split(".")
    folder = ROOT.joinpath("moro", *parts[1:]) if parts[0] == "moro" else ROOT / package
    return (folder / f"{name}.py").exists() or (folder / name / "__init__.py").exists()


def _relative(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def test_sources_found():
    assert len(SOURCES) > 40
    assert any(
        _relative(p) == "adapters/pinocchio.py" or "adapters/pinocchio/" in _relative(p)
        for p in SOURCES
    )


def test_engines_are_imported_in_adapters_only():
    leaks = [
        f"{_relative(path)}:{line} imports {module}"
        for path in SOURCES
        if not _relative(path).startswith("adapters/")
        for line, module, _ in _imports(path)
        if module.split(".")[0] in BOUNDARY
    ]
    assert leaks == []


def test_adapters_import_neither_sympy_nor_the_facade():
    leaks = [
        f"{_relative(path)}:{line} imports {module}"
        for path in SOURCES
        if _relative(path).startswith("adapters/")
        for line, module, _ in _imports(path)
        if module.split(".")[0] == "sympy"
        or any(module == f or module.startswith(f + ".") for f in FACADE)
    ]
    assert leaks == []


def test_no_private_names_imported_across_modules():
    leaks = [
        f"{_relative(path)}:{line} imports {name} from {module}"
        for path in SOURCES
        for line, module, names in _imports(path)
        if module.split(".")[0] == "moro"
        for name in names
        if name.startswith("_") and not name.startswith("__") and not _is_module(module, name)
    ]
    assert leaks == []


def test_the_boundary_test_sees_a_leak(tmp_path):
    """The checks above are not vacuous: they flag a planted engine import and private name."""
    planted = tmp_path / "planted.py"
    planted.write_text("import pinocchio as pin\nfrom moro.numeric import _as_state\n")
    modules = [(module, names) for _, module, names in _imports(planted)]
    assert ("pinocchio", []) in modules and ("moro.numeric", ["_as_state"]) in modules


@pytest.mark.parametrize("module", ["moro", "moro.errors"])
def test_import_loads_no_engine(module):
    code = (
        f"import sys, {module}\n"
        f"loaded = sorted(m for m in {sorted(ENGINES)!r} if m in sys.modules)\n"
        "print(','.join(loaded))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert result.stdout.strip() == ""
