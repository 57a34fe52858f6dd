"""Expanded symbolic results built without SymPy's evaluation are SymPy's canonical objects.

``moro._symbolic.canonical_sympy`` assembles sums and products from sort keys that must order as
``Basic.compare`` does, and the trigonometric polynomials write ``cos``/``sin`` of linear forms
with the sign rewrite SymPy's evaluation would make. If either were wrong, the results would still
print but compare unequal to the same expression typed by hand. Here every node of the results is
rebuilt with evaluation and must come out identical (argument order included); the expanded ``M``
and ``C`` of the imported Panda are checked against Pinocchio.
"""

from __future__ import annotations

import functools
import math
from fractions import Fraction

import numpy as np
import pytest
from _dense_arms import mixed_arm
from sympy import Add, Basic, Float, Function, Matrix, Mul, Rational, cos, sin, symbols

from moro import Robot
from moro._symbolic import canonical_sympy
from moro._symbolic.trig_polynomial import TrigAlgebra
from moro.abc import g, q1, q2, q3, t


def rebuilt(expression: Basic) -> Basic:
    """``expression`` rebuilt bottom-up by its constructors, with evaluation."""
    if not expression.args:
        return expression
    return expression.func(*(rebuilt(x) for x in expression.args))


def same_tree(a: Basic, b: Basic) -> bool:
    """The same classes and arguments in the same order at every node."""
    if type(a) is not type(b) or len(a.args) != len(b.args):
        return False
    if not a.args:
        return a == b
    return all(same_tree(x, y) for x, y in zip(a.args, b.args))


def assert_canonical(expressions) -> None:
    for expression in expressions:
        assert same_tree(expression, rebuilt(expression)), expression


def symbolic_arm() -> Robot:
    """Three revolute joints, a symbolic twist and symbolic dense inertias."""
    a, b, c = symbols("a b c", positive=True)
    alpha = symbols("alpha", real=True)
    robot = Robot((0, alpha, a, q1), (b, 0, 0, q2), (c, -alpha, 0, q3))
    robot.masses = symbols("m1:4", positive=True)
    robot.cm_positions = [(0, 0, 0), (-b / 2, 0, 0), (-c / 2, 0, 0)]
    robot.inertia_tensors = [
        Matrix(3, 3, lambda r, s, k=k: symbols(f"I{k}_{min(r, s)}{max(r, s)}")) for k in range(1, 4)
    ]
    robot.gravity = (0, 0, -g)
    return robot


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_float_dynamics_are_canonical(convention):
    robot = mixed_arm(convention)
    assert_canonical([*robot.inertia_matrix(), *robot.coriolis_matrix(), *robot.kinetic_energy()])


def test_symbolic_dynamics_are_canonical():
    robot = symbolic_arm()
    assert_canonical([*robot.inertia_matrix(), *robot.coriolis_matrix(), *robot.kinetic_energy()])


def test_harmonics_take_the_sign_sympy_extracts():
    # ties of positive and negative frequencies are decided by the angle first in sort order,
    # which is not the algebra's order here (q_10 sorts before q_2)
    x, y = Function("q_2")(t), Function("q_10")(t)
    alpha = symbols("alpha", real=True)
    angles = [x, y, alpha]
    algebra = TrigAlgebra(angles)
    rng = np.random.default_rng(4)
    for _ in range(60):
        freq = [int(f) for f in rng.integers(-3, 4, 3)]
        argument = sum((f * a for f, a in zip(freq, angles)), Rational(0))
        for function in (cos, sin):
            expected = function(argument)
            result = algebra.to_sympy(algebra.convert(expected))
            assert same_tree(result, expected), (freq, function)


def test_compare_key_orders_as_basic_compare():
    x, y = symbols("x y", real=True)
    q = Function("q_1")(t)
    pool = [
        Float(0.25),
        Float(-0.25),
        Float(3.0),
        Rational(1, 2),
        Rational(-3),
        x,
        y,
        x**2,
        q,
        q.diff(t),
        cos(x + 2 * q),
        sin(x - q),
        cos(2 * y),
        Mul(Float(0.5), x, cos(q)),
        Mul(Float(0.5), y, cos(q)),
        Mul(Float(-0.5), x, sin(q)),
        Mul(Rational(-1), x, y),
        Add(x, Mul(2, q)),
    ]

    def by_compare(a, b):
        return a.compare(b)

    expected = sorted(pool, key=functools.cmp_to_key(by_compare))
    assert sorted(pool, key=canonical_sympy.compare_key) == expected


def test_sums_of_products_equal_evaluated_sums():
    # ranks of numbers and factor sets shared by two sums; a constant, lone factors of classes
    # before and after Mul (Symbol, Pow, cos), products with and without a coefficient, of one
    # length and of two
    x, y = symbols("x y", real=True)
    q = Function("q_1")(t)
    numbers = [canonical_sympy.keyed_number(v) for v in (2.5, -1.0, Fraction(3, 2), 7)]
    lone = [[canonical_sympy.keyed(e)] for e in (x, y**2, cos(q), q.diff(t))]
    pairs = [[canonical_sympy.keyed(a), canonical_sympy.keyed(b)] for a, b in ((x, cos(q)), (y, q))]
    triple = [[canonical_sympy.keyed(e) for e in (x, y, cos(q))]]
    factor_sets = [canonical_sympy.sorted_factors(f) for f in [[], *lone, *pairs, *triple]]
    sums = [
        [(3, 0), (-1, 1), (-1, 2), (-1, 3), (0, 5), (-1, 6), (2, 4)],
        [(1, 5), (0, 1), (2, 6), (-1, 4), (-1, 3), (3, 2), (-1, 7), (1, 0)],
        [],
    ]
    for terms, result in zip(
        sums, canonical_sympy.sums_of_products(sums, numbers, factor_sets), strict=True
    ):
        expected = Add(
            *((numbers[n][1] if n >= 0 else 1) * Mul(*factor_sets[f].expressions) for n, f in terms)
        )
        assert same_tree(result, expected), (result, expected)


def numeric_value(expression: Basic, values: dict, memo: dict) -> float:
    """``expression`` (sums and products of numbers, ``values`` keys and cos/sin) as a float;
    ``memo`` keeps the values of shared subexpressions by identity."""
    found = memo.get(id(expression))
    if found is not None:
        return found[0]
    if expression.is_Number:
        value = float(expression)
    elif expression.is_Add or expression.is_Mul or expression.is_Pow or expression.func in TRIG:
        parts = [numeric_value(x, values, memo) for x in expression.args]
        if expression.is_Add:
            value = math.fsum(parts)
        elif expression.is_Mul:
            value = math.prod(parts)
        elif expression.is_Pow:
            value = parts[0] ** parts[1]
        else:
            value = TRIG[expression.func](parts[0])
    else:
        value = values[expression]
    memo[id(expression)] = (value, expression)
    return value


TRIG = {cos: math.cos, sin: math.sin}


@pytest.mark.slow
def test_imported_panda_expanded_inertia_and_coriolis_match_pinocchio():
    robot = Robot.from_urdf("panda", tip_link="panda_link8", convention="modified")
    numeric = robot.numeric()
    rng = np.random.default_rng(6)
    q, qd = rng.uniform(-1.5, 1.5, (2, 7))
    rates = [variable.diff(t) for variable in robot.qs]
    values = {**dict(zip(robot.qs, q)), **dict(zip(rates, qd))}
    for matrix, expected in (
        (robot.inertia_matrix(), numeric.mass_matrix(q)),
        (robot.coriolis_matrix(), numeric.coriolis_matrix(q, qd)),
    ):
        memo: dict = {}
        value = np.array([numeric_value(x, values, memo) for x in matrix]).reshape(7, 7)
        np.testing.assert_allclose(value, expected, atol=1e-9)
