"""``M``, ``C`` and ``G`` as straight-line programs (``form="cse"``) from Newton-Euler passes.

Nothing is expanded: each matrix is a list of ``(symbol, expression)`` replacements in evaluation
order and a matrix in terms of them, like the output of ``sympy.cse``. The passes are those of
:mod:`moro._symbolic.rnea` (link frames {i}, gravity as the acceleration of the base):

- ``M``: column ``j`` is ``τ(q, 0, e_j)`` without gravity (unit acceleration of joint ``j``);
- ``G``: ``τ(q, 0, 0)`` with gravity;
- ``C``: ``C = ½ ∂/∂q̇ [τ(q, q̇, 0) without gravity]``, the derivative taken line by line (forward
  mode). The velocity torques are ``Σ_jk c_ijk q̇_j q̇_k`` with the Christoffel symbols ``c_ijk``
  symmetric in ``j, k``, so this is exactly ``C_ij = Σ_k c_ijk q̇_k``, the matrix of the expanded
  form (``Ṁ − 2C`` skew-symmetric).

Lines that no entry needs are dropped.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import NamedTuple

from sympy import (
    Add,
    Expr,
    ImmutableMatrix,
    Integer,
    Matrix,
    Mul,
    Rational,
    S,
    Symbol,
    sympify,
    zeros,
)

from moro._model.dh_rows import DHRow
from moro._symbolic.canonical_sympy import compare_key
from moro._symbolic.rnea import StraightLineProgram, newton_euler_torques


class SubexpressionForm(NamedTuple):
    """A matrix as a straight-line program, unpacking like ``sympy.cse``'s result.

    ``replacements``: ``(symbol, expression)`` pairs in evaluation order, each in the joint
    variables, rates, parameters and earlier symbols; ``matrix``: the Immutable matrix in terms of
    them.
    """

    replacements: tuple[tuple[Symbol, Expr], ...]
    matrix: ImmutableMatrix

    def substituted(self) -> Matrix:
        """``matrix`` with every replacement substituted back (large for many joints)."""
        values: dict = {}
        for symbol, expression in self.replacements:
            values[symbol] = expression.xreplace(values)
        return Matrix(self.matrix.xreplace(values))


class RigidBodyModel(NamedTuple):
    """What a Newton-Euler pass needs: rows, convention, the joint symbols and the parameters
    (gravity as the 3x1 acceleration in frame {0})."""

    rows: Sequence[DHRow]
    convention: str
    q: Sequence[Expr]
    qd: Sequence[Expr]
    masses: Sequence[Expr]
    cm_positions: Sequence[Matrix]
    inertias: Sequence[Matrix]
    gravity: Matrix


def _torques(program, model: RigidBodyModel, qd, qdd, gravity) -> list:
    return newton_euler_torques(
        program,
        model.rows,
        model.convention,
        (model.q, qd, qdd),
        model.masses,
        model.cm_positions,
        model.inertias,
        gravity,
    )


def _pruned(lines: list, outputs: ImmutableMatrix) -> SubexpressionForm:
    """The lines that ``outputs`` needs, directly or through other lines, in their order."""
    needed = set().union(*(x.free_symbols for x in outputs))
    kept = []
    for symbol, expression in reversed(lines):
        if symbol in needed:
            kept.append((symbol, expression))
            needed |= expression.free_symbols
    return SubexpressionForm(tuple(reversed(kept)), outputs)


def inertia_form(model: RigidBodyModel, names: Iterator[Symbol]) -> SubexpressionForm:
    """``M(q)`` column by column, ``M e_j = τ(q, 0, e_j)`` without gravity (symmetric)."""
    n = len(model.rows)
    program, rest = StraightLineProgram(names, shared=True), [0] * n
    M = zeros(n, n)
    for j in range(n):
        unit = [1 if k == j else 0 for k in range(n)]
        column = _torques(program, model, rest, unit, zeros(3, 1))
        for i in range(j + 1):
            M[i, j] = M[j, i] = column[i]
    return _pruned(program.lines, ImmutableMatrix(M))


def gravity_form(model: RigidBodyModel, names: Iterator[Symbol]) -> SubexpressionForm:
    """``G(q) = τ(q, 0, 0)`` with gravity, an n x 1 matrix."""
    n = len(model.rows)
    program = StraightLineProgram(names, shared=True)
    tau = _torques(program, model, [0] * n, [0] * n, model.gravity)
    return _pruned(program.lines, ImmutableMatrix(tau))


def _dependent(lines: list, variables: Sequence[Symbol]) -> set:
    """``variables`` and the symbols of the lines that depend on them, directly or not."""
    dependent = set(variables)
    for symbol, expression in lines:
        if not dependent.isdisjoint(expression.free_symbols):
            dependent.add(symbol)
    return dependent


def _partials(expressions: list, known: set) -> list[tuple]:
    """Per expression, ``(s, ∂expression/∂s)`` for its symbols in ``known``."""
    return [tuple((s, _partial(e, s)) for s in e.free_symbols & known) for e in expressions]


def _partial(expression: Expr, symbol: Symbol) -> Expr:
    """``∂ expression / ∂ symbol`` for a polynomial in ``symbol`` made of sums, products and
    integer powers (the lines of a Newton-Euler program) by the sum and product rules; a factor
    ``symbol`` is dropped. ``diff`` for anything else."""
    if expression == symbol:
        return Integer(1)
    if expression.is_Add:
        return Add(*(_partial(term, symbol) for term in expression.args if term.has(symbol)))
    if expression.is_Mul:
        factors = list(expression.args)
        uses = [k for k, factor in enumerate(factors) if factor.has(symbol)]
        if len(uses) == 1 and factors[uses[0]] == symbol:
            del factors[uses[0]]
            return factors[0] if len(factors) == 1 else Mul._from_args(factors)
        return Add(
            *(Mul(*factors[:k], _partial(factors[k], symbol), *factors[k + 1 :]) for k in uses)
        )
    if expression.is_Pow and expression.exp.is_Integer and expression.exp > 0:
        base, exponent = expression.args
        return Mul(exponent, base ** (exponent - 1), _partial(base, symbol))
    return expression.diff(symbol)


def _times(factor: Expr, value: Expr) -> Expr:
    """``factor * value`` for a partial derivative ``factor`` and a line derivative ``value`` (a
    symbol, a number or minus a symbol, as :meth:`StraightLineProgram.assign` leaves them): a
    number times a symbol is built directly, the product SymPy's evaluation would give."""
    if value == 1:
        return factor
    if factor.is_Number and factor != 0 and factor != 1:
        if value.is_Symbol:
            return Mul._from_args((factor, value))
        if value.is_Mul and value.args[0] == -1 and value.args[1].is_Symbol:
            coefficient = -factor
            return (
                value.args[1]
                if coefficient is S.One
                else Mul._from_args((coefficient, value.args[1]))
            )
    return factor * value


def _sum(terms: list) -> Expr:
    """``Add(*terms)``; built directly (sorted as ``Add`` sorts its arguments) when the terms are
    distinct symbols, each alone or times a number, as most line derivatives are."""
    bases = set()
    for term in terms:
        if term.is_Mul and len(term.args) == 2 and term.args[0].is_Number:
            term = term.args[1]
        if not term.is_Symbol or term in bases:
            return Add(*terms)
        bases.add(term)
    if len(terms) <= 1:
        return terms[0] if terms else Integer(0)
    return Add._from_args(tuple(sorted(terms, key=compare_key)), True)


def _derivative(program: StraightLineProgram, lines: list, partials: list, variable: Symbol):
    """``d/d variable`` of ``lines`` then of the outputs whose ``partials`` follow theirs (chain
    rule, forward mode): the outputs' derivatives; the non-zero line derivatives become new lines
    of ``program``."""
    derivatives: dict = {variable: Integer(1)}

    def derivative(pairs: tuple) -> Expr:
        return _sum([_times(d, derivatives[s]) for s, d in pairs if s in derivatives])

    for (symbol, _), pairs in zip(lines, partials):
        value = program.assign(derivative(pairs))
        if value != 0:
            derivatives[symbol] = value
    return [derivative(pairs) for pairs in partials[len(lines) :]]


def coriolis_form(model: RigidBodyModel, names: Iterator[Symbol]) -> SubexpressionForm:
    """``C(q, q̇) = ½ ∂/∂q̇ τ(q, q̇, 0)`` without gravity: the Christoffel-symbol matrix."""
    n = len(model.rows)
    program = StraightLineProgram(names, shared=True)
    tau = _torques(program, model, list(model.qd), [0] * n, zeros(3, 1))
    known = _dependent(program.lines, model.qd)  # the others have no q̇ derivative
    C, lines = zeros(n, n), [line for line in program.lines if line[0] in known]
    partials = _partials([e for _, e in lines] + [sympify(x) for x in tau], known)
    for j, rate in enumerate(model.qd):
        for i, value in enumerate(_derivative(program, lines, partials, rate)):
            C[i, j] = Rational(1, 2) * value
    return _pruned(program.lines, ImmutableMatrix(C))
