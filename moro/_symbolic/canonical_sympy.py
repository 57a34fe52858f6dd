"""SymPy sums and products assembled directly in canonical form, for large expanded results.

``Add(*terms)`` and ``Mul(*factors)`` flatten, collect and sort their arguments with
``Basic.compare``: for a sum of 10^5 distinct terms whose factors are already canonical, that
work is most of the cost of building it. The helpers here build the same objects (equal, same
argument order, same printing) from arguments the caller guarantees to be canonical and distinct:

- :func:`compare_key` maps an expression to a tuple ordered as ``Basic.compare`` orders
  expressions: ``Basic.compare`` looks at the class (rank in ``ordering_of_classes``, then name),
  the length of the hashable content, then its elements in turn; the key lists the same items
  (class rank, name, length, then the elements, a non-SymPy element as itself). A product's
  factors are nested as their own keys (cheap to build for each of 10^5 terms); the elements of
  any other class are spliced in depth first. Every object of a class is encoded the same way and
  the lengths make the encoding prefix-free, so comparing keys lexicographically is comparing
  expressions, and a sort by key is SymPy's sort with C-level tuple comparisons;
- a *keyed* expression is a ``(key, expression)`` pair; :func:`product`, :func:`keyed_total`
  and :func:`total` combine keyed factors and terms into products and sums.

Building 10^6 objects in a row also triggers Python's cyclic garbage collector over and over on a
heap that only grows; :func:`garbage_collection_paused` suspends it for such a build.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager
from fractions import Fraction
from itertools import chain
from operator import itemgetter
from typing import NamedTuple

from mpmath.libmp import from_float, round_nearest
from sympy import Add, Basic, Expr, FiniteSet, Float, Integer, Mul, Rational
from sympy.core.basic import ordering_of_classes

_CLASS_RANKS: dict[str, int] = {}
for _rank, _name in enumerate(ordering_of_classes):
    _CLASS_RANKS.setdefault(_name, _rank)  # Basic.compare uses the first occurrence
_UNLISTED = len(ordering_of_classes) + 1

_first = itemgetter(0)


@contextmanager
def garbage_collection_paused() -> Iterator[None]:
    """Suspend the cyclic garbage collector (if it runs) inside the block: building a large
    expression creates no garbage cycles, only objects that are kept."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def class_key(cls: type) -> tuple[int, str]:
    """The order of ``Basic.compare`` on classes: listed classes by rank, then by name."""
    name = cls.__name__
    return _CLASS_RANKS.get(name, _UNLISTED), name


_FLOAT_CLASS, _MUL_CLASS, _ADD_CLASS = class_key(Float), class_key(Mul), class_key(Add)


def compare_key(expression: Basic) -> tuple:
    """A sort key with ``key(a) < key(b)`` exactly when ``a.compare(b) < 0``."""
    content = expression._hashable_content()
    key = [*class_key(type(expression)), len(content)]
    nested = expression.is_Mul
    for element in content:
        if isinstance(element, frozenset):  # as Basic.compare does
            element = Basic(*element)
        if not isinstance(element, Basic):
            key.append(element)
        elif nested:
            key.append(compare_key(element))
        else:
            key.extend(compare_key(element))
    return tuple(key)


def keyed(expression: Basic) -> tuple[tuple, Basic]:
    """``(compare_key(expression), expression)``."""
    return compare_key(expression), expression


def keyed_number(value: int | Fraction | float) -> tuple[tuple, Expr]:
    """A Python number as a keyed SymPy number (a ``float`` gives a 53-bit ``Float``, as
    ``Float(value)`` does)."""
    if value.__class__ is float:
        mpf = from_float(value, 53, round_nearest)
        return (*_FLOAT_CLASS, 2, mpf, 53), Float._new(mpf, 53)
    if isinstance(value, Fraction):
        return keyed(Rational(value.numerator, value.denominator))
    return keyed(Integer(value))


class Factors(NamedTuple):
    """Keyed factors in canonical order, as their keys and their expressions."""

    keys: tuple
    expressions: tuple


def sorted_factors(factors: list[tuple]) -> Factors:
    """``factors`` (keyed non-number expressions with distinct bases, none of them a product)
    in the order of a product's arguments."""
    factors = sorted(factors, key=_first)
    return Factors(tuple([key for key, _ in factors]), tuple([x for _, x in factors]))


def product(coefficient: tuple | None, factors: Factors) -> tuple[tuple, Expr]:
    """The keyed canonical product of a keyed number ``coefficient`` (``None`` for 1) and
    ``factors`` (at least one)."""
    keys, expressions = factors
    if coefficient is None:
        if len(keys) == 1:
            return keys[0], expressions[0]
        return (*_MUL_CLASS, len(keys), *keys), Mul._from_args(expressions, True)
    key, number = coefficient
    return (
        (*_MUL_CLASS, len(keys) + 1, key, *keys),
        Mul._from_args((number, *expressions), True),
    )


def _sum_arguments(terms: list[tuple], number: tuple | None) -> list[tuple]:
    terms = sorted(terms, key=_first)
    if number is not None:
        terms.insert(0, number)
    return terms


def total(terms: list[tuple], number: tuple | None = None) -> Expr:
    """The canonical sum of a keyed number ``number`` (``None`` for 0) and ``terms``, distinct
    keyed non-number expressions, none of them a sum."""
    terms = _sum_arguments(terms, number)
    if len(terms) <= 1:
        return terms[0][1] if terms else Integer(0)
    return Add._from_args(tuple([x for _, x in terms]), True)


def keyed_total(terms: list[tuple]) -> tuple[tuple, Expr]:
    """:func:`total` of ``terms`` (at least one) with its key."""
    if len(terms) == 1:
        return terms[0]
    terms = _sum_arguments(terms, None)
    key = (*_ADD_CLASS, len(terms), *chain.from_iterable([key for key, _ in terms]))
    return key, Add._from_args(tuple([x for _, x in terms]), True)


_ONE_ARGUMENT = FiniteSet(1)


def applied(function: type, argument: tuple[tuple, Expr]) -> tuple[tuple, Expr]:
    """The keyed ``function(argument)`` of a one-argument SymPy function (``cos``, ``sin``),
    unevaluated: the caller has already made the rewrites its evaluation would make."""
    expression = Basic.__new__(function, argument[1])
    expression.nargs = _ONE_ARGUMENT  # what Application.__new__ gives every instance
    return (*class_key(function), 1, *argument[0]), expression
