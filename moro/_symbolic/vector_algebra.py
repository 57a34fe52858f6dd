"""Products of 3-vectors and 3x3 matrices given as plain sequences, over any ring.

The entries may be SymPy expressions or :class:`~moro._symbolic.trig_polynomial.TrigPoly`
values: only ``+``, ``-`` and ``*`` are used, so the symbolic dynamics kernels (Lagrangian and
recursive Newton-Euler) share one definition. A matrix is a sequence of three rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sympy import S

_ZEROS, _ONES = (0, S.Zero), (1, S.One)


def times(a: Any, b: Any) -> Any:
    """``a * b``, at once when a factor is an exact 0 or 1 (a Python ``int`` or SymPy's singleton;
    the Newton-Euler passes multiply by many): the value SymPy would give, without its work."""
    for x, y in ((a, b), (b, a)):
        if x.__class__ is int or x is S.Zero or x is S.One:
            if x in _ZEROS:
                return x
            if x in _ONES:
                return y
    return a * b


def dot(a: Sequence, b: Sequence) -> Any:
    """Dot product ``a · b`` of two 3-sequences."""
    return times(a[0], b[0]) + times(a[1], b[1]) + times(a[2], b[2])


def cross(a: Sequence, b: Sequence) -> list:
    """Cross product ``a × b`` of two 3-sequences."""
    return [
        times(a[1], b[2]) - times(a[2], b[1]),
        times(a[2], b[0]) - times(a[0], b[2]),
        times(a[0], b[1]) - times(a[1], b[0]),
    ]


def add(*vectors: Sequence) -> list:
    """Component-wise sum of 3-sequences."""
    return [sum(components) for components in zip(*vectors)]


def scale(factor: Any, vector: Sequence) -> list:
    """``factor * vector``."""
    return [times(factor, x) for x in vector]


def negated(vector: Sequence) -> list:
    """``-vector``."""
    return [-x for x in vector]


def matrix_vector(R: Sequence[Sequence], v: Sequence) -> list:
    """``R v`` for a 3x3 ``R`` given by rows."""
    return [dot(row, v) for row in R]


def transpose_vector(R: Sequence[Sequence], v: Sequence) -> list:
    """``Rᵀ v`` for a 3x3 ``R`` given by rows."""
    return [times(R[0][k], v[0]) + times(R[1][k], v[1]) + times(R[2][k], v[2]) for k in range(3)]
