"""Base parameters: the identifiable linear combinations of a robot's standard parameters.

The numerical method of Gautier (1991, "Numerical calculation of the base inertial parameters of
robots", J. Robotic Systems 8(4)), after Gautier and Khalil (1990): stack the regressor ``W`` of
``τ = Y π`` over random states, factor ``W P = Q R`` by QR with column pivoting; the rank ``r``
counts the ``|R_kk|`` above ``RANK_TOLERANCE |R_00|``; the first ``r`` pivoted columns ``W1``
are independent, the others are ``W2 = W1 β`` with ``β = R11⁻¹ R12``, so ``τ = W1 (π1 + β π2)``:
the base parameters are ``π_b = π1 + β π2`` and the reduced regressor is ``W1``'s columns of
``Y``. Base parameters are listed in the order of their column in ``π``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from sympy import Add, Float, ImmutableMatrix, Integer, Symbol

from moro._symbolic.regressor import DynamicRegressorExpression

RANK_TOLERANCE = 1e-9  # a pivot below this fraction of the largest one is a dependent column
COEFFICIENT_DIGITS = 12  # significant digits kept in the coefficients of beta
# random states stacked in W: each gives dof rows, so 39 give 3 rows per standard parameter
RANDOM_STATES = 3 * 13


@dataclass(frozen=True)
class BaseParameters:
    """Base parameters ``π_b = combination @ π`` with ``τ = regressor.Y @ π_b``.

    Unpacks as ``expressions, regressor = robot.base_parameters()``.

    Attributes
    ----------
    expressions : ImmutableMatrix, shape (r, 1)
        Each base parameter in the standard parameter symbols (``m_1, MX_1, ..., Fc_n``).
    regressor : DynamicRegressorExpression
        The reduced regressor ``(subexpressions, Y_b)``, ``Y_b`` of shape ``(dof, r)``.
    columns : tuple of int
        The 0-based columns of the full regressor (and entries of ``π``) kept in ``Y_b``.
    combination : numpy.ndarray, shape (r, 13 dof)
        The numbers of ``expressions``: ``π_b = combination @ π``.
    """

    expressions: ImmutableMatrix
    regressor: DynamicRegressorExpression
    columns: tuple[int, ...]
    combination: np.ndarray

    def __iter__(self) -> Iterator:
        return iter((self.expressions, self.regressor))

    def __len__(self) -> int:
        return 2


def independent_columns(W: np.ndarray) -> tuple[list[int], np.ndarray]:
    """Independent columns of ``W`` and the combination giving the base parameters.

    Parameters
    ----------
    W : numpy.ndarray, shape (rows, p)
        A regressor stacked over many states (rows >= p).

    Returns
    -------
    columns : list of int
        The independent columns, ascending.
    combination : numpy.ndarray, shape (r, p)
        ``π_b = combination @ π``: 1 at each kept column, ``β`` on the dependent ones.
    """
    from scipy.linalg import qr, solve_triangular

    _, R, pivots = qr(W, mode="economic", pivoting=True)
    diagonal = np.abs(np.diag(R))
    rank = int(np.count_nonzero(diagonal > RANK_TOLERANCE * diagonal[0])) if diagonal[0] else 0
    beta = solve_triangular(R[:rank, :rank], R[:rank, rank:])
    scale = max(1.0, np.abs(beta).max()) if beta.size else 1.0
    beta[np.abs(beta) < RANK_TOLERANCE * scale] = 0.0
    combination = np.zeros((rank, W.shape[1]))
    combination[np.arange(rank), pivots[:rank]] = 1.0
    rounded = [[float(f"{b:.{COEFFICIENT_DIGITS}g}") for b in row] for row in beta]
    combination[:, pivots[rank:]] = np.array(rounded).reshape(beta.shape)
    order = np.argsort(pivots[:rank])
    return sorted(int(c) for c in pivots[:rank]), combination[order]


def _number(value: float) -> Integer | Float:
    """A coefficient as SymPy writes it best: an integer (``-1``, ``2``) exactly, else a float."""
    return Integer(int(value)) if value.is_integer() else Float(value)


def base_parameters(
    regressor: np.ndarray,
    symbols: Sequence[Symbol],
    expression: DynamicRegressorExpression,
) -> BaseParameters:
    """The base parameters of a stacked numeric ``regressor`` (see :func:`independent_columns`).

    Parameters
    ----------
    regressor : numpy.ndarray, shape (rows, p)
        The regressor stacked over random states.
    symbols : sequence of Symbol
        The ``p`` standard parameter symbols.
    expression : DynamicRegressorExpression
        The full symbolic regressor, whose kept columns make the reduced one.

    Returns
    -------
    BaseParameters
    """
    columns, combination = independent_columns(regressor)
    expressions = ImmutableMatrix(
        [Add(*(_number(c) * s for c, s in zip(row, symbols) if c != 0.0)) for row in combination]
    )
    return BaseParameters(expressions, expression.columns(columns), tuple(columns), combination)


def random_states(dof: int, generator: np.random.Generator) -> tuple[np.ndarray, ...]:
    """``RANDOM_STATES`` states ``(q, qd, qdd)``, each ``(RANDOM_STATES, dof)``: positions
    uniform in ``[-pi, pi)`` (rad or m), velocities and accelerations standard normal."""
    shape = (RANDOM_STATES, dof)
    q = generator.uniform(-np.pi, np.pi, shape)
    return q, generator.standard_normal(shape), generator.standard_normal(shape)
