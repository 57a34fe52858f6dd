"""Small HTML tables for the notebook displays (``_repr_html_``) of moro's objects."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from html import escape


def html_table(title: str, rows: Iterable[Sequence], header: Sequence | None = None) -> str:
    """An HTML table with a caption; ``rows`` are sequences of cells (escaped as text)."""
    head = (
        ""
        if header is None
        else "<thead><tr>" + "".join(f"<th>{escape(str(h))}</th>" for h in header) + "</tr></thead>"
    )
    body = "".join(
        "<tr>" + "".join(f"<td>{escape(str(cell))}</td>" for cell in row) + "</tr>" for row in rows
    )
    return f"<table><caption>{escape(title)}</caption>{head}<tbody>{body}</tbody></table>"


def fields_table(obj: object, names: Iterable[str]) -> str:
    """``html_table`` of ``name: value`` rows of the attributes ``names``, titled by the class."""
    return html_table(
        type(obj).__name__,
        [(name, getattr(obj, name)) for name in names],
        header=("field", "value"),
    )
