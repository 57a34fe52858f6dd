"""Every Python code block of the documentation runs, page by page, and shows what it says.

For each ``.md`` page under ``docs/``, the ```` ```python ```` blocks run in order in one fresh
namespace (like the cells of a notebook), in a temporary working directory, with Matplotlib's
Agg backend. A ```` ```text ```` (or ```` ```xml ````) block right after a code block (prose
between is fine) is that block's output: what the block printed, followed by the value of its
last expression if it has one, as a notebook shows them. The value is compared as
``str``/``repr`` or, for values such as ``[q1, q2]``, by evaluating the text in the page
namespace. Other literal text (diagrams, formats) uses bare ```` ``` ```` fences. A
```` ```bash ```` block made only of ``moro ...`` lines runs through ``moro.cli.main``, and an
output block after it shows what the commands print. A block whose first line is
``# doctest: +SKIP`` is shown but not run; only blocks that cannot run in CI (a live viewer
server) may carry it, and ``SKIPPED_BLOCKS`` counts them.
"""

from __future__ import annotations

import ast
import contextlib
import io
import re
import shlex
import textwrap
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = sorted(p for p in DOCS.rglob("*.md") if "vendor" not in p.relative_to(DOCS).parts)
SKIP_MARKER = "# doctest: +SKIP"
SKIPPED_BLOCKS = 2  # docs/examples/panda-meshcat.md: the live meshcat viewer (a server process)
# docs/user-guide/scaling-out.md: a remote Dask scheduler (tcp://scheduler:8786)
OUTPUT_LANGUAGES = ("text", "xml")  # an output shown right after a code block

# An opening fence (any indent: admonitions, tabs), its info string, the body, the closing fence.
FENCE = re.compile(
    r"^(?P<indent>[ \t]*)```(?P<info>[^\n`]*)\n(?P<body>.*?)^(?P=indent)```[ \t]*$",
    re.MULTILINE | re.DOTALL,
)


@dataclass
class Block:
    language: str
    code: str
    line: int
    after_code: bool  # a block right after a python or bash block


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` in order, dedented, with their 1-based line numbers."""
    text = page.read_text(encoding="utf-8")
    found, previous_language = [], None
    for match in FENCE.finditer(text):
        language = match["info"].strip().split(" ")[0].lower()
        body = textwrap.dedent(match["body"])
        after_code = previous_language in ("python", "bash")
        found.append(Block(language, body, text.count("\n", 0, match.start()) + 1, after_code))
        previous_language = language
    return found


def run_block(code: str, namespace: dict, label: str) -> tuple[str, object]:
    """Execute ``code`` like a notebook cell: ``(printed text, value of a final expression)``."""
    tree = ast.parse(code, filename=label)
    final = None
    if tree.body and isinstance(tree.body[-1], ast.Expr):
        final = ast.Expression(tree.body.pop().value)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(tree, label, "exec"), namespace)  # noqa: S102 (running the docs is the test)
        value = eval(compile(final, label, "eval"), namespace) if final is not None else None
    return printed.getvalue(), value


def moro_commands(code: str) -> list[list[str]] | None:
    """The argument lists of a bash block made only of ``moro ...`` command lines, else None."""
    lines = [
        line.strip()
        for line in code.splitlines()
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines or not all(line.startswith("moro ") for line in lines):
        return None
    return [shlex.split(line)[1:] for line in lines]


def run_commands(commands: list[list[str]], where: str) -> str:
    """Run ``moro`` command lines in this process; their standard output, joined."""
    from moro.cli import main

    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        for arguments in commands:
            assert main(arguments) == 0, f"{where}: moro {shlex.join(arguments)} failed"
    return printed.getvalue()


def _lines(text: str) -> str:
    return "\n".join(line.rstrip() for line in text.strip("\n").splitlines())


def output_matches(expected: str, printed: str, value, namespace: dict) -> bool:
    """True when ``expected`` is what the block printed, then its value (as a notebook shows)."""
    expected = _lines(expected)
    if printed.strip():
        head = _lines(printed)
        if value is None:
            return expected == head
        if not expected.startswith(head + "\n"):
            return False
        expected = expected[len(head) + 1 :]
    if expected in (_lines(str(value)), _lines(repr(value))):
        return True
    try:
        shown = eval(expected, namespace)  # e.g. "[q1, q2]" in the page's namespace
    except (SyntaxError, NameError, TypeError, ValueError, AttributeError):
        return False
    if isinstance(value, np.ndarray) or isinstance(shown, np.ndarray):
        return np.array_equal(np.asarray(shown), np.asarray(value))
    return bool(shown == value)


def run_page(page: Path) -> dict:
    """Run every python block of ``page`` in one namespace; check each shown output."""
    import matplotlib.pyplot as plt

    namespace: dict = {"__name__": f"docs:{page.stem}"}
    last = None  # (printed, value, line) of the last python block
    with contextlib.ExitStack() as cleanup:
        cleanup.callback(plt.close, "all")
        cleanup.enter_context(np.printoptions())  # a page may set print options for itself
        for block in blocks(page):
            where = f"{page.relative_to(DOCS)}:{block.line}"
            if block.language == "python":
                if block.code.lstrip().startswith(SKIP_MARKER):
                    last = None
                    continue
                printed, value = run_block(block.code, namespace, where)
                last = (printed, value, block.line)
            elif block.language == "bash" and moro_commands(block.code) is not None:
                last = (run_commands(moro_commands(block.code), where), None, block.line)
            elif block.language in OUTPUT_LANGUAGES and block.after_code and last is not None:
                printed, value, line = last
                assert output_matches(block.code, printed, value, namespace), (
                    f"{where}: the output shown differs from what the block at line {line} gives:\n"
                    f"shown:\n{block.code}\nprinted:\n{printed}\nvalue:\n{value!r}"
                )
                last = None
            else:
                last = None
    return namespace


def test_pages_exist_and_have_code():
    names = {p.relative_to(DOCS).as_posix() for p in PAGES}
    for required in (
        "getting-started/installation.md",
        "getting-started/quick-start.md",
        "examples/planar-2r.md",
        "theory/dh-conventions.md",
        "api/core.md",
    ):
        assert required in names
    assert sum(b.language == "python" for p in PAGES for b in blocks(p)) > 100


def test_skipped_blocks_are_few():
    skipped = [
        f"{p.relative_to(DOCS)}:{b.line}"
        for p in PAGES
        for b in blocks(p)
        if b.language == "python" and b.code.lstrip().startswith(SKIP_MARKER)
    ]
    assert len(skipped) == SKIPPED_BLOCKS, skipped


def test_every_fence_is_closed_and_named():
    """An unclosed or unknown fence would swallow code that then never runs."""
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        spans = [m.span() for m in FENCE.finditer(text)]
        outside = "".join(
            text[a:b]
            for a, b in zip([0] + [e for _, e in spans], [s for s, _ in spans] + [len(text)])
        )
        assert "```" not in outside, f"{page.relative_to(DOCS)}: a fence is not closed"
        for block in blocks(page):
            where = f"{page.relative_to(DOCS)}:{block.line}"
            assert block.language in ("python", "text", "bash", "", "yaml", "xml"), (
                f"{where}: unexpected fence language {block.language!r}"
            )


def test_output_check_rejects_a_wrong_output():
    namespace: dict = {}
    printed, value = run_block("x = [1, 2]\nlen(x)", namespace, "check")
    assert output_matches("2", printed, value, namespace)
    assert not output_matches("3", printed, value, namespace)
    printed, value = run_block("print('Robot RR')", namespace, "check")
    assert output_matches("Robot RR", printed, value, namespace)
    assert not output_matches("Robot RP", printed, value, namespace)
    printed, value = run_block("print('a')\nx", namespace, "check")
    assert output_matches("a\n[1, 2]", printed, value, namespace)
    assert not output_matches("a", printed, value, namespace)
    assert not output_matches("[1, 2]", printed, value, namespace)


@pytest.mark.parametrize("page", PAGES, ids=[p.relative_to(DOCS).as_posix() for p in PAGES])
def test_page_code_runs(page, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    run_page(page)
