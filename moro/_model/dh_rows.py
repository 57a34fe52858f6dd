"""Parsing and validation of Denavit-Hartenberg rows.

A row is ``(a, alpha, d, theta)`` or ``(a, alpha, d, theta, joint_type)`` with ``joint_type``
``"r"`` (revolute, variable in ``theta``) or ``"p"`` (prismatic, variable in ``d``). The
joint-variable entry is ``v + c``: a joint variable ``v`` (a ``Symbol`` or an undefined function
of time such as ``q_1(t)``) with coefficient 1, plus a constant offset ``c`` free of symbols.

Float angles (``alpha``, the ``theta`` offset of a revolute row, ``theta`` of a prismatic row)
within 1e-9 rad of a multiple of pi/12 are stored exact (:mod:`moro._model.angles`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sympy import Basic, Expr, Symbol
from sympy.core.function import AppliedUndef

from moro._model import checks
from moro._model.angles import snapped_angle, snapped_offset
from moro.errors import InvalidValueError

JOINT_TYPES = ("r", "p")
DH_ENTRY_NAMES = ("a", "alpha", "d", "theta")


@dataclass(frozen=True)
class DHRow:
    """One parsed DH row: geometry entries, joint type and joint variable."""

    a: Expr
    alpha: Expr
    d: Expr
    theta: Expr
    joint_type: str
    variable: Expr

    @property
    def entries(self) -> tuple[Expr, Expr, Expr, Expr]:
        """``(a, alpha, d, theta)``."""
        return (self.a, self.alpha, self.d, self.theta)

    @property
    def variable_entry_name(self) -> str:
        """``"theta"`` for a revolute row, ``"d"`` for a prismatic one."""
        return "theta" if self.joint_type == "r" else "d"

    @property
    def offset(self) -> Expr:
        """Constant part of the joint-variable entry (``pi/2`` in ``q2 + pi/2``)."""
        return getattr(self, self.variable_entry_name) - self.variable


def normalise_joint_type(value: Any) -> str:
    """``str(value).strip().lower()``, which must be ``"r"`` or ``"p"``."""
    joint_type = str(value).strip().lower()
    if joint_type not in JOINT_TYPES:
        raise InvalidValueError(
            "joint_type",
            value,
            "'r' (revolute) or 'p' (prismatic)",
            f"Invalid joint type {str(value)!r}: expected 'r' (revolute) or 'p' (prismatic)",
        )
    return joint_type


def variable_candidates(expression: Basic) -> set[Expr]:
    """Symbols and undefined functions of time in ``expression`` that could be joint variables.

    The arguments of an undefined function (the ``t`` of ``q_1(t)``) are not candidates.
    """
    functions = {
        f for f in expression.atoms(AppliedUndef) if all(isinstance(a, Symbol) for a in f.args)
    }
    inside_functions = set().union(*(f.free_symbols for f in functions)) if functions else set()
    return functions | (expression.free_symbols - inside_functions)


def _joint_variable(entry: Expr, row_number: int, entry_name: str, joint_type: str) -> Expr:
    """The joint variable ``v`` of ``entry = v + c``; raises ``InvalidValueError`` otherwise."""
    kind = "revolute" if joint_type == "r" else "prismatic"
    where = f"row {row_number}: the {entry_name} entry of a {kind} joint"

    def refused(message: str) -> InvalidValueError:
        expected = "a joint variable plus a constant offset"
        return InvalidValueError(f"row {row_number}: {entry_name}", entry, expected, message)

    candidates = variable_candidates(entry)
    if not candidates:
        raise refused(
            f"{where} must hold a joint variable (a Symbol or a function of t), got {entry}"
        )
    unit = [v for v in candidates if entry.diff(v) == 1]
    if len(unit) != 1:
        if len(candidates) == 1:
            (v,) = candidates
            slope = entry.diff(v)
            if slope.has(v):
                raise refused(
                    f"{where} uses its joint variable {v} non-linearly in {entry}; "
                    f"expected {v} + constant"
                )
            raise refused(
                f"{where} has its joint variable {v} with coefficient {slope}; "
                "expected coefficient 1"
            )
        names = ", ".join(sorted(str(v) for v in candidates))
        raise refused(
            f"{where} is ambiguous: {entry} holds {names}; expected one joint variable plus a "
            "constant offset free of symbols"
        )
    (variable,) = unit
    offset = entry - variable
    if offset.free_symbols or offset.atoms(AppliedUndef):
        raise refused(
            f"{where} has the joint variable {variable} with the offset {offset}; the offset must "
            "be a constant free of symbols (put symbolic geometry in the other entries)"
        )
    return variable


def parse_row(row: Any, row_number: int) -> DHRow:
    """Validate one DH row (``row_number`` is 1-based) and return its :class:`DHRow`."""
    where = f"row {row_number}"
    checks.short_sequence(row, where, (4, 5), "(a, alpha, d, theta[, joint_type])")
    joint_type = normalise_joint_type(row[4]) if len(row) == 5 else "r"
    a, alpha, d, theta = (
        checks.real_expression(value, f"row {row_number}: {name}")
        for value, name in zip(row[:4], DH_ENTRY_NAMES)
    )
    entry_name = "theta" if joint_type == "r" else "d"
    variable = _joint_variable(
        theta if joint_type == "r" else d, row_number, entry_name, joint_type
    )
    alpha = snapped_angle(alpha)
    theta = snapped_offset(theta, variable) if joint_type == "r" else snapped_angle(theta)
    return DHRow(a, alpha, d, theta, joint_type, variable)


def parse_rows(rows: Any) -> list[DHRow]:
    """Validate all rows: each has one joint variable, used nowhere else in the table."""
    if len(rows) == 0:
        raise InvalidValueError(
            "rows",
            rows,
            "at least one row",
            "Robot needs at least one DH parameter row (a, alpha, d, theta[, joint_type])",
        )
    parsed = [parse_row(row, k) for k, row in enumerate(rows, start=1)]
    owner = {}
    for k, row in enumerate(parsed, start=1):
        if row.variable in owner:
            raise InvalidValueError(
                f"row {k}",
                row.variable,
                "a joint variable of its own",
                f"joint variable {row.variable} is used by rows {owner[row.variable]} and {k}",
            )
        owner[row.variable] = k
    for k, row in enumerate(parsed, start=1):
        for name, entry in zip(DH_ENTRY_NAMES, row.entries):
            if name == row.variable_entry_name:
                continue
            for variable in variable_candidates(entry) & owner.keys():
                raise InvalidValueError(
                    f"row {k}: {name}",
                    entry,
                    "no joint variable",
                    f"row {k}: the {name} entry uses {variable}, the joint variable of row "
                    f"{owner[variable]}; geometry entries must not depend on joint variables",
                )
    return parsed
