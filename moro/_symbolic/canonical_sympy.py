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
- a *keyed* expression is a ``(key, expression)`` pair; :func:`product` and :func:`keyed_total`
  combine keyed factors and terms into products and sums; :func:`sums_of_products` builds many
  sums of products at once (the entries of a matrix).

Building 10^6 objects in a row also triggers Python's cyclic garbage collector over and over on a
heap that only grows; :func:`garbage_collection_paused` suspends it for such a build.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator, Sequence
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


def product(coefficient: tuple, factors: Factors) -> tuple[tuple, Expr]:
    """The keyed canonical product of a keyed number ``coefficient`` and ``factors`` (at least
    one)."""
    keys, expressions = factors
    key, number = coefficient
    return (
        (*_MUL_CLASS, len(keys) + 1, key, *keys),
        Mul._from_args((number, *expressions), True),
    )


def sums_of_products(
    sums: list[list[tuple[int, int]]], numbers: Sequence[tuple], factor_sets: Sequence[Factors]
) -> list[Expr]:
    """Canonical sums of products, as ``Add`` of the ``Mul`` of each term would give them.

    Each sum is a list of distinct terms ``(n, f)``: the keyed number ``numbers[n]`` (``n = -1``
    for 1) times the factors ``factor_sets[f]`` (an empty set: the term is the number itself, at
    most one per sum). Sorting ``10^5`` product keys compares long nested tuples; here the numbers
    and the factor sets in use (both repeat across terms) are sorted once by key, over all the
    sums, and each product is sorted by one integer made of their ranks, in the order of its key
    ``(class, length, coefficient, *factors)`` (a number sorts before any factor).
    """
    used_numbers = {n for terms in sums for n, _ in terms if n >= 0}
    used_factors = {f for terms in sums for _, f in terms}
    number_order = sorted(used_numbers, key=lambda n: numbers[n][0])
    factor_order = sorted(used_factors, key=lambda f: factor_sets[f].keys)
    width, height = len(factor_order), len(number_order) or 1
    number_part = {n: rank * width for rank, n in enumerate(number_order)}
    # (2 length + 2) for a product with a coefficient, (2 length + 1) for one without
    with_number, without_number = {}, {}
    for rank, f in enumerate(factor_order):
        length = len(factor_sets[f].keys)
        if length:  # the empty set: a number term
            with_number[f] = (2 * length + 2) * height * width + rank
            without_number[f] = (2 * length + 1) * height * width + rank
    expressions = (
        {n: numbers[n][1] for n in used_numbers},
        {f: factor_sets[f].expressions for f in used_factors},
    )
    parts = (number_part, with_number, without_number)
    return [_sum_of_products(terms, expressions, parts, factor_sets) for terms in sums]


def _sum_of_products(terms, expressions, parts, factor_sets) -> Expr:
    """One sum of :func:`sums_of_products` from the parts of the sort keys."""
    numbers, factors = expressions
    number_part, with_number, without_number = parts
    products, singles, constant = [], [], []
    new = Basic.__new__  # a Mul of canonical arguments, without the checks of Mul._from_args
    for n, f in terms:
        if n >= 0:
            part = with_number.get(f)
            if part is None:  # the number alone
                constant.append(numbers[n])
                continue
            product = new(Mul, numbers[n], *factors[f])
            part += number_part[n]
        elif len(factors[f]) == 1:  # the factor itself, not a product
            singles.append((factor_sets[f].keys[0], factors[f][0]))
            continue
        else:
            product, part = new(Mul, *factors[f]), without_number[f]
        product.is_commutative = True
        products.append((part, product))
    products.sort(key=_first)
    singles.sort(key=_first)
    before = [x for key, x in singles if key[:2] < _MUL_CLASS]
    after = [x for key, x in singles if key[:2] > _MUL_CLASS]
    arguments = (*constant, *before, *(x for _, x in products), *after)
    if len(arguments) <= 1:
        return arguments[0] if arguments else Integer(0)
    return Add._from_args(arguments, True)


def keyed_total(terms: list[tuple]) -> tuple[tuple, Expr]:
    """The keyed canonical sum of ``terms`` (at least one), distinct keyed non-number
    expressions, none of them a sum."""
    if len(terms) == 1:
        return terms[0]
    terms = sorted(terms, key=_first)
    key = (*_ADD_CLASS, len(terms), *chain.from_iterable([key for key, _ in terms]))
    return key, Add._from_args(tuple([x for _, x in terms]), True)


_ONE_ARGUMENT = FiniteSet(1)


def applied(function: type, argument: tuple[tuple, Expr]) -> tuple[tuple, Expr]:
    """The keyed ``function(argument)`` of a one-argument SymPy function (``cos``, ``sin``),
    unevaluated: the caller has already made the rewrites its evaluation would make."""
    expression = Basic.__new__(function, argument[1])
    expression.nargs = _ONE_ARGUMENT  # what Application.__new__ gives every instance
    return (*class_key(function), 1, *argument[0]), expression
