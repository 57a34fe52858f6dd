"""Turning symbolic robot quantities into floats with a ``parameters`` mapping.

``parameters`` is ``None`` or a mapping from SymPy symbols to real numbers. It fills in symbols
other than the joint variables and never mutates the robot. Missing symbols are collected and
reported together, sorted by name, in one ``ValueError`` ("no numerical value").
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from sympy import Basic, Matrix, sympify

from moro._model.dh_rows import variable_candidates


def checked_parameters(parameters) -> dict:
    """``parameters`` as a dict ``{symbol: sympified value}``; keys must be SymPy objects."""
    if parameters is None:
        return {}
    if not isinstance(parameters, Mapping):
        raise TypeError(
            f"parameters must be a mapping from SymPy symbols to numbers, got {type(parameters).__name__}"
        )
    checked = {}
    for key, value in parameters.items():
        if not isinstance(key, Basic):
            raise TypeError(
                f"parameters keys must be SymPy symbols, got {key!r} ({type(key).__name__})"
            )
        if value is None:
            raise ValueError(f"parameters[{key}] is None; expected a real number")
        checked[key] = sympify(value)
    return checked


def missing_values_error(symbols) -> ValueError:
    """The error for symbols left without a value, listing them sorted by name."""
    names = ", ".join(sorted({str(s) for s in symbols}))
    return ValueError(f"no numerical value for {names}: pass them in parameters={{symbol: value}}")


class NumericSubstitution:
    """Evaluates expressions to floats under ``parameters``, collecting missing symbols."""

    def __init__(self, parameters=None):
        self.values = checked_parameters(parameters)
        self.missing: set = set()

    def number(self, expression, what: str = "value") -> float:
        """``expression`` as a float; unresolved symbols are recorded and give NaN."""
        value = sympify(expression).xreplace(self.values)
        unresolved = variable_candidates(value)
        if unresolved:
            self.missing |= unresolved
            return math.nan
        number = complex(value.evalf())
        if abs(number.imag) > 1e-12 * max(1.0, abs(number.real)):
            raise ValueError(
                f"{what} evaluates to the complex number {number}; expected a real number"
            )
        return number.real

    def array(self, matrix, what: str = "value") -> np.ndarray:
        """A SymPy matrix (or nested sequence) as a float64 array of the same shape."""
        matrix = Matrix(matrix)
        values = [self.number(x, what) for x in matrix]
        return np.array(values, dtype=float).reshape(matrix.shape)

    def raise_if_missing(self) -> None:
        if self.missing:
            raise missing_values_error(self.missing)
