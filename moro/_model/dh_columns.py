"""Denavit-Hartenberg rows from per-joint columns named ``a``, ``alpha``, ``d``, ``theta``.

The keyword form of a DH table: one sequence per parameter, one entry per joint, so the
positional row order ``(a, alpha, d, theta)`` cannot be mixed up. The joint-variable entry
(``theta`` of a revolute joint, ``d`` of a prismatic one) is either the joint offset (a
constant: the joint variable ``q_i(t)``, ``moro.abc.q<i>``, is added to it) or an expression
that already holds the joint variable (``q2 + pi/2``), exactly as in a positional row.
"""

from __future__ import annotations

from typing import Any

from sympy import Expr

from moro._model import checks
from moro._model.dh_rows import DH_ENTRY_NAMES, normalise_joint_type, variable_candidates
from moro._model.joint_variables import joint_variable
from moro.errors import InvalidValueError


def _column(values: Any, name: str, dof: int | None) -> list:
    """The entries of the column ``name``: a sequence of ``dof`` entries (any length if None)."""
    message = f"{name} must be a sequence with one entry per joint, got {values!r}"
    entries = list(checks.collection(values, name, message))
    if dof is None and not entries:
        raise InvalidValueError(name, values, "at least one joint", f"{name} has no entries")
    if dof is not None and len(entries) != dof:
        raise InvalidValueError(
            name,
            values,
            f"{dof} entries (one per joint, as in a)",
            f"{name} must have {dof} entries (one per joint, as in a), got {len(entries)}: "
            f"{values!r}",
        )
    return entries


def _joint_types(joint_types: Any, dof: int) -> list[str]:
    """``dof`` joint types from a string such as ``"rrp"`` or a sequence; ``None``: revolute."""
    if joint_types is None:
        return ["r"] * dof
    kinds = list(joint_types) if isinstance(joint_types, str) else joint_types
    normalised = []
    for joint, kind in enumerate(_column(kinds, "joint_types", dof), start=1):
        try:
            normalised.append(normalise_joint_type(kind))
        except InvalidValueError as error:
            name = f"joint_types of joint {joint}"
            raise InvalidValueError(name, kind, error.expected, f"{name}: {error}") from error
    return normalised


def _with_joint_variable(entry: Expr, joint: int, name: str, written: set) -> Expr:
    """``entry`` when it holds a joint-variable candidate, else ``q_<joint>(t) + entry``;
    ``written`` holds the candidates of every entry, so a generated variable never collides."""
    if variable_candidates(entry):
        return entry
    variable = joint_variable(f"q_{joint}")
    if variable in written:
        where = f"{name} of joint {joint}"
        raise InvalidValueError(
            where,
            entry,
            f"the joint variable, as {variable} is taken",
            f"{where} is the offset {entry}, so joint {joint} would get the joint variable "
            f"{variable}, which the table already uses elsewhere; write joint {joint}'s own "
            f"variable (plus the offset) into {name}",
        )
    return variable + entry


def rows_from_columns(
    a: Any, alpha: Any, d: Any, theta: Any, joint_types: Any = None
) -> list[tuple]:
    """Positional rows ``(a, alpha, d, theta, joint_type)`` from per-joint columns.

    Parameters
    ----------
    a, alpha, d, theta : sequence of number or SymPy expression
        One entry per joint, in metres and radians; ``a`` sets the number of joints. The
        joint-variable entry is the offset or holds the joint variable (module docstring).
    joint_types : str or sequence of str, optional
        ``"r"``/``"p"`` per joint (``"rrp"`` or ``["r", "r", "p"]``); all revolute by default.

    Returns
    -------
    list of tuple
        The rows, checked by :class:`~moro.Robot` when it is built from them.

    Raises
    ------
    InvalidTypeError, InvalidValueError
        Naming the column (``theta``, ``joint_types``, ...) when it is not a sequence, has a
        length other than that of ``a`` or holds something other than numbers and expressions.
    """
    dof = len(_column(a, "a", None))
    columns = [
        [
            checks.real_expression(entry, f"{name} of joint {joint}")
            for joint, entry in enumerate(_column(column, name, dof), start=1)
        ]
        for column, name in zip((a, alpha, d, theta), DH_ENTRY_NAMES)
    ]
    kinds = _joint_types(joint_types, dof)
    written = set().union(*(variable_candidates(entry) for column in columns for entry in column))
    rows = []
    for joint, (a_i, alpha_i, d_i, theta_i, kind) in enumerate(zip(*columns, kinds), start=1):
        if kind == "r":
            theta_i = _with_joint_variable(theta_i, joint, "theta", written)
        else:
            d_i = _with_joint_variable(d_i, joint, "d", written)
        rows.append((a_i, alpha_i, d_i, theta_i, kind))
    return rows
