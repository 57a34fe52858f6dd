"""Small HTML tables for the notebook displays (``_repr_html_``) of moro's objects."""

from __future__ import annotations

from html import escape


def html_table(title: str, rows, header=None) -> str:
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


def fields_table(obj, names) -> str:
    """``html_table`` of ``name: value`` rows for the given attributes, titled by ``repr(obj)``'s class."""
    return html_table(
        type(obj).__name__,
        [(name, getattr(obj, name)) for name in names],
        header=("field", "value"),
    )
