"""Turning symbolic robot quantities into floats with a ``parameters`` mapping.

``parameters`` is ``None`` or a mapping from SymPy symbols to real numbers (checked by
:func:`moro._model.checks.parameter_mapping`). It fills in symbols other than the joint variables
and never mutates the robot. Missing symbols are collected and reported together, sorted by
name, in one :class:`~moro.errors.MissingParameterError` ("no numerical value"), unless a key of
``parameters`` has the name of a missing symbol but other assumptions: then the error says so.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np
from sympy import Matrix, sympify

from moro._model import checks
from moro._model.checks import parameter_mapping
from moro._model.dh_rows import variable_candidates
from moro.errors import InvalidValueError, MissingParameterError, MoroError


def checked_parameters(parameters: Any, robot_symbols: Iterable = ()) -> dict:
    """``parameters`` as a dict ``{symbol: SymPy value}``; keys must be SymPy objects.

    A key named like one of ``robot_symbols`` but with other assumptions is refused.
    """
    return parameter_mapping(parameters, robot_symbols)


def missing_values_error(symbols: Iterable) -> MissingParameterError:
    """The error for symbols left without a value, listing them sorted by name."""
    return MissingParameterError(symbols)


class NumericSubstitution:
    """Evaluates expressions to floats under ``parameters``, collecting missing symbols."""

    def __init__(self, parameters: Any = None) -> None:
        self._parameters = parameters
        self.values = checked_parameters(parameters)
        self.missing: set = set()

    def number(self, expression: Any, what: str = "value") -> float:
        """``expression`` as a float; unresolved symbols are recorded and give NaN."""
        value = sympify(expression).xreplace(self.values)
        unresolved = variable_candidates(value)
        if unresolved:
            self.missing |= unresolved
            return math.nan
        return checks.evaluated_real(value, what)

    def array(self, matrix: Any, what: str = "value") -> np.ndarray:
        """A SymPy matrix (or nested sequence) as a float64 array of the same shape."""
        matrix = Matrix(matrix)
        values = [self.number(x, what) for x in matrix]
        return np.array(values, dtype=float).reshape(matrix.shape)

    def missing_error(self) -> MoroError | None:
        """The error for the missing symbols, or ``None`` when every symbol has a value.

        A ``parameters`` key with the name of a missing symbol but other assumptions gives the
        :func:`~moro._model.checks.parameter_mapping` error that says so; otherwise a
        :class:`~moro.errors.MissingParameterError`.
        """
        if not self.missing:
            return None
        try:
            checked_parameters(self._parameters, self.missing)
        except InvalidValueError as error:
            return error
        return missing_values_error(self.missing)

    def raise_if_missing(self) -> None:
        """Raise :meth:`missing_error`, if any."""
        error = self.missing_error()
        if error is not None:
            raise error
