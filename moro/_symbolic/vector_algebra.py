"""Products of 3-vectors and 3x3 matrices given as plain sequences, over any ring.

The entries may be SymPy expressions or :class:`~moro._symbolic.trig_polynomial.TrigPoly`
values: only ``+``, ``-`` and ``*`` are used, so the symbolic dynamics kernels (Lagrangian and
recursive Newton-Euler) share one definition. A matrix is a sequence of three rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any


def dot(a: Sequence, b: Sequence) -> Any:
    """Dot product ``a · b`` of two 3-sequences."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a: Sequence, b: Sequence) -> list:
    """Cross product ``a × b`` of two 3-sequences."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def add(*vectors: Sequence) -> list:
    """Component-wise sum of 3-sequences."""
    return [sum(components) for components in zip(*vectors)]


def scale(factor: Any, vector: Sequence) -> list:
    """``factor * vector``."""
    return [factor * x for x in vector]


def negated(vector: Sequence) -> list:
    """``-vector``."""
    return [-x for x in vector]


def matrix_vector(R: Sequence[Sequence], v: Sequence) -> list:
    """``R v`` for a 3x3 ``R`` given by rows."""
    return [dot(row, v) for row in R]


def transpose_vector(R: Sequence[Sequence], v: Sequence) -> list:
    """``Rᵀ v`` for a 3x3 ``R`` given by rows."""
    return [R[0][k] * v[0] + R[1][k] * v[1] + R[2][k] * v[2] for k in range(3)]
