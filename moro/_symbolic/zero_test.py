"""Deciding whether a SymPy expression is zero: numbers within a tolerance, symbols by proof.

A trigonometric polynomial is brought to a normal form (``sin(x)**2 -> 1 - cos(x)**2`` on the
numerator) whose zero test is exact; the answers are tri-state: True, False or None (unknown).
"""

from __future__ import annotations

from collections.abc import Iterable

from sympy import Expr, Pow, cos, expand, expand_trig, fraction, sin, sympify, together


def _is_sin_power(expr) -> bool:
    return expr.is_Pow and isinstance(expr.base, sin) and expr.exp.is_Integer and expr.exp >= 2


def _lower_sin_power(expr) -> Expr:
    return (1 - cos(expr.base.args[0]) ** 2) * expr.base ** (expr.exp - 2)


def trig_normal_form(expr: Expr) -> Expr:
    """Numerator of ``expr`` as a polynomial in sines and cosines with no ``sin**2`` left.

    ``sin(x)**2 -> 1 - cos(x)**2`` reduces a trigonometric polynomial to a unique normal form,
    so an identity such as ``cos(q)**2 + sin(q)**2 - 1`` becomes exactly 0 (fast, unlike
    ``simplify`` on large expressions).
    """
    reduced = expand(fraction(together(expand_trig(expr)))[0])
    while any(_is_sin_power(p) for p in reduced.atoms(Pow)):
        reduced = expand(reduced.replace(_is_sin_power, _lower_sin_power))
    return reduced


def zero_state(expr: object, tol: float) -> bool | None:
    """True if ``expr`` is zero (``|expr| <= tol`` for numbers), False if not, None if unknown."""
    expr = sympify(expr)
    if expr.is_number:
        try:
            return abs(complex(expr)) <= tol
        except (TypeError, ValueError):  # zoo and other non-finite values
            return False
    return trig_normal_form(expr).is_zero


def all_true(states: Iterable[bool | None]) -> bool | None:
    """Tri-state AND: False as soon as one is False, else None if one is None, else True."""
    result: bool | None = True
    for state in states:
        if state is False:
            return False
        if state is None:
            result = None
    return result
