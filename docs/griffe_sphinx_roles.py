"""A griffe extension for the API pages: Sphinx cross-reference roles in docstrings.

moro's docstrings use roles such as ``:func:`~moro.urdf.robot_from_urdf```, which Markdown does
not know. Each becomes an mkdocstrings cross-reference when it names a public documented object
(a full ``moro.`` path without private parts), and inline code otherwise; ``~`` keeps only the
last component as the text, as in Sphinx. Docstrings are changed in the loaded API data only.
"""

from __future__ import annotations

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|mod|meth|attr|data|obj|exc|const):`(~?)([^`]+)`")


def _replace(match: re.Match) -> str:
    short, target = match.group(1) == "~", match.group(2).strip()
    text = target.rsplit(".", 1)[-1] if short else target
    if target.startswith("moro.") and "._" not in target:
        return f"[`{text}`][{target}]"
    return f"`{text}`"


class SphinxRoles(griffe.Extension):
    """Rewrite Sphinx roles in every docstring (see the module docstring)."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(_replace, obj.docstring.value)
