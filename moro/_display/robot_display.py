"""Notebook displays of a robot: its DH table as HTML (MathJax cells) or LaTeX."""

from __future__ import annotations

from html import escape
from typing import Any

from sympy import latex

_JOINT_NAMES = {"r": "revolute", "p": "prismatic"}
_HEADER_LATEX = ("i", "a_i", r"\alpha_i", "d_i", r"\theta_i")


def _title(robot: Any) -> str:
    return f"{robot} ({robot.convention} DH, {robot.dof} DOF)"


def dh_table_html(robot: Any) -> str:
    """An HTML table of the DH rows with joint types and the convention in the caption."""
    header = "".join(f"<th>\\({h}\\)</th>" for h in _HEADER_LATEX) + "<th>joint</th>"
    body = []
    for k, row in enumerate(robot.dh_rows, start=1):
        cells = "".join(f"<td>\\({escape(latex(x))}\\)</td>" for x in row.entries)
        body.append(f"<tr><td>{k}</td>{cells}<td>{_JOINT_NAMES[row.joint_type]}</td></tr>")
    return (
        f"<table><caption>{escape(_title(robot))}</caption>"
        f"<thead><tr>{header}</tr></thead><tbody>{''.join(body)}</tbody></table>"
    )


def dh_table_latex(robot: Any) -> str:
    """A LaTeX array of the DH rows, joint types and convention."""
    lines = [" & ".join(_HEADER_LATEX) + r" & \text{joint} \\ \hline"]
    for k, row in enumerate(robot.dh_rows, start=1):
        cells = " & ".join(latex(x) for x in row.entries)
        lines.append(rf"{k} & {cells} & \text{{{_JOINT_NAMES[row.joint_type]}}} \\")
    body = "\n".join(lines)
    return rf"$\text{{{_title(robot)}}}\quad \begin{{array}}{{c|cccc|c}} {body} \end{{array}}$"
