"""Trigonometric polynomials kept in canonical product-to-sum form, for exact and fast dynamics.

The dynamics of a serial robot are polynomials in sines and cosines of the joint angles. Expanded
products of such expressions in SymPy keep ``sin(q)**2 + cos(q)**2`` or
``cos(q1)*cos(q1 + q2) + sin(q1)*sin(q1 + q2)`` until a slow ``trigsimp``. Here a polynomial is a
dict ``{(harmonic, monomial): coefficient}``:

- a *harmonic* is ``cos(f·θ)`` or ``sin(f·θ)`` for an integer vector ``f`` over the *angles* ``θ``
  (joint angles, symbolic twist angles), with the first non-zero entry of ``f`` positive;
- a *monomial* is a product of powers of *atoms*: every other factor (lengths, masses, prismatic
  joint variables, joint rates, irrational constants such as ``sqrt(2)``);
- a *coefficient* is an ``int`` or ``Fraction`` (exact input) or a ``float`` (a value that came
  from a float).

Products are reduced at once (``cos a cos b = (cos(a - b) + cos(a + b))/2`` and its siblings), so
a polynomial has one representation and trigonometric identities cancel by themselves. Exact input
is computed exactly and never becomes a float. A coefficient that any float touched is a Python
``float`` (fast arithmetic) and goes back to SymPy as a ``Float``; no float comes back as a
rational. Rounding leaves residues where float terms cancel, so a float coefficient smaller than
:data:`RELATIVE_TOLERANCE` (1e-14) times the scale it came from vanishes: in a sum, the larger of
the two coefficients added; in a product, the product of the two factors' largest coefficients.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from functools import cached_property

from sympy import (
    Add,
    Derivative,
    Expr,
    Float,
    Integer,
    Mul,
    Pow,
    Rational,
    Symbol,
    cos,
    default_sort_key,
    sin,
)
from sympy.core.function import AppliedUndef

from moro._symbolic import canonical_sympy

HALF = Fraction(1, 2)
_HALVES = {-2: -1, -1: -HALF, 1: HALF, 2: 1}  # k halves as an exact number
COS, SIN = 0, 1
RELATIVE_TOLERANCE = 1e-14  # float coefficients below this times their scale are rounding noise


def python_number(value: Expr) -> int | Fraction | float | None:
    """A SymPy number as ``int``/``Fraction``/``float``; ``None`` for ``pi``, ``sqrt(2)``..

    Floats of non-default precision are left to SymPy (``None``) so that no digit is lost.
    """
    if value.is_Integer:
        return int(value)
    if value.is_Rational:
        return Fraction(int(value.p), int(value.q))
    if value.is_Float and value._prec == 53:
        return float(value)
    return None


def sympy_number(value: int | Fraction | float) -> Expr:
    """Inverse of :func:`python_number`: a ``float`` gives a ``Float``."""
    if isinstance(value, float):
        return Float(value)
    if isinstance(value, Fraction):
        return Rational(value.numerator, value.denominator)
    return Integer(value)


class TrigAlgebra:
    """The angles and atoms that polynomials refer to, with product caches.

    ``angles`` are SymPy symbols that only occur inside ``cos``/``sin`` (revolute joint variables,
    symbolic twist angles); any other symbol becomes an atom when first met. ``output`` maps
    symbols to what :meth:`to_sympy` writes in their place (e.g. plain stand-ins back to
    ``q_i(t)``), which is cheaper than an ``xreplace`` of the result.
    """

    def __init__(self, angles: Sequence[Expr], output: dict | None = None) -> None:
        self.angles = tuple(angles)
        self._output = dict(output or {})
        self._zero = (0,) * len(self.angles)
        self._harmonics = [(COS, self._zero)]  # harmonic 0 is the constant 1
        self._harmonic_ids = {(COS, self._zero): 0}
        self._atoms: list[Expr] = []
        self._atom_ids: dict[Expr, int] = {}
        self._monomials = [()]  # monomial 0 is 1; others are sorted ((atom, power), ...)
        self._monomial_ids = {(): 0}
        self._harmonic_products: dict = {}
        self._monomial_products: dict = {}
        self._conversions: dict = {}
        self._harmonic_exprs: dict = {}
        self._harmonic_derivatives: dict = {}
        self._term_factors: dict = {}  # (harmonic, monomial) -> (sign, index in _factor_sets)
        self._factor_sets: list[canonical_sympy.Factors] = []
        self._numbers: list[tuple] = []  # keyed SymPy numbers
        self._float_numbers: dict = {}  # float -> index in _numbers; apart from exact numbers,
        self._exact_numbers: dict = {}  # as 1 == 1.0
        self._monomial_exprs: dict = {}
        self._monomial_factors: dict = {}

    # ----------------------------------------------------------------- interning
    def _harmonic(self, kind: int, freq: tuple):
        """``(id, sign)`` of the canonical form of ``kind(freq·θ)``; ``None`` when it is zero."""
        for f in freq:
            if f:
                sign = 1
                if f < 0:
                    freq = tuple(-x for x in freq)
                    sign = -1 if kind == SIN else 1
                key = (kind, freq)
                if key not in self._harmonic_ids:
                    self._harmonic_ids[key] = len(self._harmonics)
                    self._harmonics.append(key)
                return self._harmonic_ids[key], sign
        return (0, 1) if kind == COS else None

    def _monomial(self, powers: tuple) -> int:
        if powers not in self._monomial_ids:
            self._monomial_ids[powers] = len(self._monomials)
            self._monomials.append(powers)
        return self._monomial_ids[powers]

    def atom_id(self, atom: Expr) -> int:
        """Index of ``atom`` (registered on first use)."""
        if atom not in self._atom_ids:
            self._atom_ids[atom] = len(self._atoms)
            self._atoms.append(atom)
        return self._atom_ids[atom]

    def _harmonic_product(self, h1: int, h2: int) -> tuple:
        """Harmonic ``h1`` times ``h2`` as ``((h, exact factor, float factor), ...)``."""
        key = (h1, h2)
        result = self._harmonic_products.get(key)
        if result is None:
            result = self._harmonic_products[key] = self._new_harmonic_product(h1, h2)
        return result

    def _new_harmonic_product(self, h1: int, h2: int) -> tuple:
        """Product-to-sum of two harmonics, counted in halves: ``cos a cos b = ½ cos(a − b) +
        ½ cos(a + b)``, ``sin a sin b = ½ cos(a − b) − ½ cos(a + b)``, ``sin a cos b =
        ½ sin(a + b) + ½ sin(a − b)``."""
        if h1 == 0 or h2 == 0:
            return ((h1 + h2, 1, 1.0),)
        (k1, f1), (k2, f2) = self._harmonics[h1], self._harmonics[h2]
        plus = tuple([a + b for a, b in zip(f1, f2)])
        minus = tuple([a - b for a, b in zip(f1, f2)])
        if k1 == COS and k2 == COS:
            parts = ((COS, minus, 1), (COS, plus, 1))
        elif k1 == SIN and k2 == SIN:
            parts = ((COS, minus, 1), (COS, plus, -1))
        elif k1 == SIN:
            parts = ((SIN, plus, 1), (SIN, minus, 1))
        else:
            parts = ((SIN, plus, 1), (SIN, minus, -1))
        halves: dict[int, int] = {}
        for kind, freq, factor in parts:
            found = self._harmonic(kind, freq)
            if found is not None:
                halves[found[0]] = halves.get(found[0], 0) + factor * found[1]
        return tuple((h, _HALVES[k], 0.5 * k) for h, k in halves.items() if k)

    def _harmonic_derivative(self, h: int, k: int) -> tuple[int, int] | None:
        """``(h', f)`` with ``∂ harmonic h / ∂ angle k = f · harmonic h'``; ``None`` for 0."""
        key = (h, k)
        if key not in self._harmonic_derivatives:
            kind, freq = self._harmonics[h]
            found = None
            if freq[k]:
                target, sign = self._harmonic(SIN if kind == COS else COS, freq)
                found = (target, (-freq[k] if kind == COS else freq[k]) * sign)
            self._harmonic_derivatives[key] = found
        return self._harmonic_derivatives[key]

    def _monomial_product(self, m1: int, m2: int) -> int:
        key = (m1, m2)
        if key not in self._monomial_products:
            if m1 == 0 or m2 == 0:
                self._monomial_products[key] = m1 + m2
            else:
                powers = dict(self._monomials[m1])
                for atom, power in self._monomials[m2]:
                    powers[atom] = powers.get(atom, 0) + power
                self._monomial_products[key] = self._monomial(tuple(sorted(powers.items())))
        return self._monomial_products[key]

    # ----------------------------------------------------------------- construction
    def constant(self, value: int | Fraction | Expr) -> TrigPoly:
        """The constant polynomial ``value`` (a Python number)."""
        return TrigPoly(self, {(0, 0): value} if value else {})

    def atom(self, atom: Expr) -> TrigPoly:
        """The polynomial made of the single atom ``atom``."""
        return TrigPoly(self, {(0, self._monomial(((self.atom_id(atom), 1),))): 1})

    def convert(self, expression: Expr | int | float) -> TrigPoly:
        """A SymPy expression (polynomial in atoms, cos and sin of linear angle forms) as a poly."""
        if isinstance(expression, (int, float)):
            expression = Integer(expression) if isinstance(expression, int) else Float(expression)
        if expression in self._conversions:
            return self._conversions[expression]
        if expression.is_Number:
            value = python_number(expression)
            result = self.constant(value) if value is not None else self.atom(expression)
        elif expression.is_Add:
            result = self.constant(0)
            for term in expression.args:
                result = result + self.convert(term)
        elif expression.is_Mul:
            result = self.constant(1)
            for factor in expression.args:
                result = result * self.convert(factor)
        elif expression.is_Pow and expression.exp.is_Integer and expression.exp > 0:
            base = self.convert(expression.base)
            result = self.constant(1)
            for _ in range(int(expression.exp)):
                result = result * base
        elif isinstance(expression, (cos, sin)) and expression.args[0].has(*self.angles):
            result = self._trig(expression)
        else:
            if self.angles and expression.has(*self.angles):
                raise ValueError(f"cannot represent {expression} as a trigonometric polynomial")
            result = self.atom(expression)
        self._conversions[expression] = result
        return result

    def _trig(self, expression: Expr) -> TrigPoly:
        """``cos(f·θ + c)``/``sin(f·θ + c)`` expanded in the constant phase ``c``."""
        argument = expression.args[0]
        phase, linear = argument.as_independent(*self.angles, as_Add=True)
        coefficients = linear.as_coefficients_dict()
        index = {a: k for k, a in enumerate(self.angles)}
        if not all(term in index and c.is_Integer for term, c in coefficients.items()):
            raise ValueError(
                f"cannot represent {expression}: its argument is not an integer combination of "
                "angles"
            )
        freq = [0] * len(self.angles)
        for term, c in coefficients.items():
            freq[index[term]] = int(c)
        harmonics = {kind: self._harmonic(kind, tuple(freq)) for kind in (COS, SIN)}
        cos_h, sin_h = (TrigPoly(self, {(h[0], 0): h[1]}) for h in (harmonics[COS], harmonics[SIN]))
        cos_c, sin_c = self.convert(cos(phase)), self.convert(sin(phase))
        if isinstance(expression, cos):
            return cos_c * cos_h - sin_c * sin_h
        return sin_c * cos_h + cos_c * sin_h

    # ----------------------------------------------------------------- back to SymPy
    @cached_property
    def _angle_terms(self) -> list[dict[int, tuple]]:
        """Per angle, the keyed terms ``f·angle`` of linear forms by integer ``f`` (filled on use),
        the angle written as in ``output``."""
        return [{} for _ in self.angles]

    @cached_property
    def _angle_order(self) -> dict[int, int]:
        """Angle index -> rank of the angle (as written) in ``default_sort_key`` order, the order
        in which ``Expr.as_ordered_terms`` lists the terms of a linear form."""
        written = [self._output.get(a, a) for a in self.angles]
        ranked = sorted(range(len(written)), key=lambda k: default_sort_key(written[k]))
        return {k: rank for rank, k in enumerate(ranked)}

    def _angle_term(self, k: int, f: int) -> tuple:
        """Keyed ``f·angle_k`` as SymPy writes it (``Mul(f, angle)``, or the angle for 1)."""
        terms = self._angle_terms[k]
        if f not in terms:
            angle = self._output.get(self.angles[k], self.angles[k])
            terms[f] = (
                canonical_sympy.keyed(angle)
                if f == 1
                else canonical_sympy.product(
                    canonical_sympy.keyed_number(f),
                    canonical_sympy.sorted_factors([self._angle_term(k, 1)]),
                )
            )
        return terms[f]

    def _harmonic_expr(self, h: int) -> tuple[tuple, int]:
        """``(keyed expression, sign)`` with harmonic ``h`` equal to ``sign * expression``.

        Built unevaluated, with the one rewrite SymPy's evaluation makes on an integer combination
        of angles ``a`` (``cos(-a) = cos(a)``, ``sin(-a) = -sin(a)`` when ``a`` could extract a
        minus sign: more negative than positive terms or, on a tie, a negative coefficient on the
        angle first in ``default_sort_key`` order): the result is the same object as the
        evaluated one, without the cost of evaluating it.
        """
        if h not in self._harmonic_exprs:
            kind, freq = self._harmonics[h]
            pairs = [(k, f) for k, f in enumerate(freq) if f]
            negative = sum(f < 0 for _, f in pairs)
            sign = 1
            if len(pairs) > 1 and 2 * negative >= len(pairs):
                order = self._angle_order
                first = min(pairs, key=lambda pair: order[pair[0]])
                if 2 * negative > len(pairs) or first[1] < 0:
                    pairs = [(k, -f) for k, f in pairs]
                    sign = 1 if kind == COS else -1
            argument = canonical_sympy.keyed_total([self._angle_term(k, f) for k, f in pairs])
            function = cos if kind == COS else sin
            self._harmonic_exprs[h] = (canonical_sympy.applied(function, argument), sign)
        return self._harmonic_exprs[h]

    def _monomial_expr(self, m: int) -> Expr:
        if m not in self._monomial_exprs:
            self._monomial_exprs[m] = Mul(
                *(Pow(self._atoms[a].xreplace(self._output), p) for a, p in self._monomials[m])
            )
        return self._monomial_exprs[m]

    def _plain_factors(self, m: int) -> list | None:
        """The keyed factors of monomial ``m`` (``x``, ``x**2``..), or ``None`` when an atom is a
        number (``sqrt(2)``), whose products SymPy would rewrite."""
        if m not in self._monomial_factors:
            atoms = [self._atoms[a].xreplace(self._output) for a, _ in self._monomials[m]]
            plain = all(isinstance(x, (Symbol, AppliedUndef, Derivative)) for x in atoms)
            self._monomial_factors[m] = (
                [
                    canonical_sympy.keyed(x if p == 1 else Pow(x, p))
                    for x, (_, p) in zip(atoms, self._monomials[m])
                ]
                if plain
                else None
            )
        return self._monomial_factors[m]

    def to_sympy(self, poly: TrigPoly) -> Expr:
        """The polynomial as a SymPy sum (a term per monomial and harmonic), ``output`` used."""
        return self.to_sympy_many([poly])[0]

    def to_sympy_many(self, polys: Sequence[TrigPoly]) -> list[Expr]:
        """:meth:`to_sympy` of each polynomial (the entries of a matrix), converted together.

        When the atoms are symbols (not numbers such as ``sqrt(2)``), each term ``c·x·cos(...)``
        and the sum are assembled directly in the canonical form SymPy's constructors would give
        (:func:`canonical_sympy.sums_of_products`; the terms are distinct, so nothing needs
        collecting), the numbers and factor sets ranked once for all the sums: that is what makes
        the 364,000 terms of a 7-joint ``C`` take seconds.
        """
        plain = [all(self._plain_factors(m) is not None for _, m in p.terms) for p in polys]
        with canonical_sympy.garbage_collection_paused():
            sums = [self._canonical_terms(p) for p, ok in zip(polys, plain) if ok]
            converted = iter(
                canonical_sympy.sums_of_products(sums, self._numbers, self._factor_sets)
            )
            return [
                next(converted)
                if ok
                else Add(*(self._term(h, m, c) for (h, m), c in p.terms.items()))
                for p, ok in zip(polys, plain)
            ]

    def _canonical_terms(self, poly: TrigPoly) -> list[tuple[int, int]]:
        """The terms of ``poly`` (plain atoms) as ``(number, factor set)`` indices into
        ``_numbers`` and ``_factor_sets`` (``-1`` for the number 1 times factors)."""
        term_factors, factors_of, number_of = (
            self._term_factors,
            self._factors_of_term,
            self._number,
        )
        floats, exact = self._float_numbers, self._exact_numbers
        terms = []
        for key, c in poly.terms.items():
            found = term_factors.get(key)
            if found is None:
                found = factors_of(key)
            sign, factors = found
            if sign != 1:
                c = -c
            if c.__class__ is float:
                number = floats.get(c)
            elif c == 1 and key != (0, 0):
                number = -1
            else:
                number = exact.get(c)
            terms.append((number_of(c) if number is None else number, factors))
        return terms

    def _factors_of_term(self, key: tuple[int, int]) -> tuple[int, int]:
        """``(sign, factor set)`` of the term ``(harmonic, monomial)``, written as ``sign`` times
        the product of the factors ``_factor_sets[factor set]`` (kept per term)."""
        h, m = key
        factors, sign = list(self._plain_factors(m)), 1
        if h:
            expression, sign = self._harmonic_expr(h)
            factors.append(expression)
        self._factor_sets.append(canonical_sympy.sorted_factors(factors))
        found = self._term_factors[key] = (sign, len(self._factor_sets) - 1)
        return found

    def _number(self, value: int | Fraction | float) -> int:
        """Index in ``_numbers`` of :func:`canonical_sympy.keyed_number` of ``value``, kept per
        value (coefficients repeat: the 364,000 terms of a 7-joint ``C`` have about 7,000
        distinct ones)."""
        indices = self._float_numbers if value.__class__ is float else self._exact_numbers
        found = indices.get(value)
        if found is None:
            self._numbers.append(canonical_sympy.keyed_number(value))
            found = indices[value] = len(self._numbers) - 1
        return found

    def _term(self, h: int, m: int, c: int | Fraction | float) -> Expr:
        """``c · monomial m · harmonic h`` as a SymPy product."""
        if h == 0:
            return Mul(sympy_number(c), self._monomial_expr(m))
        (_, expression), sign = self._harmonic_expr(h)
        return Mul(sympy_number(c * sign), self._monomial_expr(m), expression)


class TrigPoly:
    """An element of a :class:`TrigAlgebra`: ``{(harmonic id, monomial id): coefficient}``."""

    __slots__ = ("algebra", "terms")

    def __init__(self, algebra: TrigAlgebra, terms: dict) -> None:
        self.algebra = algebra
        self.terms = terms

    def _lift(self, other) -> TrigPoly:
        return other if isinstance(other, TrigPoly) else self.algebra.constant(other)

    def __add__(self, other) -> TrigPoly:
        return self._plus(self._lift(other), 1)

    __radd__ = __add__

    def __neg__(self) -> TrigPoly:
        return TrigPoly(self.algebra, {key: -c for key, c in self.terms.items()})

    def __sub__(self, other) -> TrigPoly:
        return self._plus(self._lift(other), -1)

    def _plus(self, other: TrigPoly, sign: int) -> TrigPoly:
        """``self + sign · other`` (``sign`` ±1, so no rounding), float residues below the
        tolerance times the larger of the two coefficients dropped."""
        if not other.terms:
            return self
        terms = dict(self.terms)
        for key, c in other.terms.items():
            if sign < 0:
                c = -c
            old = terms.get(key, 0)
            value = old + c
            if value and (
                value.__class__ is not float
                or abs(value) >= RELATIVE_TOLERANCE * max(abs(old), abs(c))
            ):
                terms[key] = value
            else:
                terms.pop(key, None)
        return TrigPoly(self.algebra, terms)

    def __rsub__(self, other) -> TrigPoly:
        return self._lift(other)._plus(self, -1)

    def __mul__(self, other) -> TrigPoly:
        if not isinstance(other, TrigPoly):  # a Python number
            if not other:
                return self._lift(0)
            # float coefficients times float(other): what ``c * other`` gives, without the slow
            # mixed float-Fraction arithmetic
            as_float = float(other)
            return TrigPoly(
                self.algebra,
                {
                    k: c * as_float if c.__class__ is float else c * other
                    for k, c in self.terms.items()
                },
            )
        if len(other.terms) == 1 and (0, 0) in other.terms:  # a constant: scale
            return self * other.terms[(0, 0)]
        if len(self.terms) == 1 and (0, 0) in self.terms:
            return other * self.terms[(0, 0)]
        if len(other.terms) == 1:
            (((h2, m2), c2),) = other.terms.items()
            if h2 == 0:  # a monomial (a rate q̇_k): a term-by-term product, no collisions
                product = self.algebra._monomial_product
                return TrigPoly(
                    self.algebra, {(h, product(m, m2)): c * c2 for (h, m), c in self.terms.items()}
                )
        algebra = self.algebra
        harmonic_product, monomial_product = algebra._harmonic_product, algebra._monomial_product
        terms: dict = {}
        for (h1, m1), c1 in self.terms.items():
            for (h2, m2), c2 in other.terms.items():
                m = monomial_product(m1, m2)
                c = c1 * c2
                inexact = c.__class__ is float
                for h, f, f_float in harmonic_product(h1, h2):
                    key = (h, m)
                    terms[key] = terms.get(key, 0) + (c * f_float if inexact else c * f)
        if not terms:
            return TrigPoly(algebra, terms)
        cutoff = RELATIVE_TOLERANCE * self._scale() * other._scale()
        return TrigPoly(
            algebra,
            {
                k: c
                for k, c in terms.items()
                if c and (c.__class__ is not float or abs(c) >= cutoff)
            },
        )

    def _scale(self) -> float:
        """The largest absolute coefficient, as a float (0 for the zero polynomial)."""
        return float(max(map(abs, self.terms.values()), default=0))

    __rmul__ = __mul__

    def diff_angle(self, k: int) -> TrigPoly:
        """Partial derivative with respect to angle ``k`` of the algebra."""
        derivative = self.algebra._harmonic_derivative
        terms: dict = {}
        for (h, m), c in self.terms.items():
            found = derivative(h, k)
            if found is not None:
                key = (found[0], m)
                terms[key] = terms.get(key, 0) + c * found[1]
        return TrigPoly(self.algebra, {k: c for k, c in terms.items() if c})

    def diff_atom(self, atom: int) -> TrigPoly:
        """Partial derivative with respect to the atom of index ``atom``."""
        algebra = self.algebra
        terms: dict = {}
        for (h, m), c in self.terms.items():
            powers = dict(algebra._monomials[m])
            power = powers.get(atom, 0)
            if power:
                if power == 1:
                    del powers[atom]
                else:
                    powers[atom] = power - 1
                key = (h, algebra._monomial(tuple(sorted(powers.items()))))
                terms[key] = terms.get(key, 0) + c * power
        return TrigPoly(algebra, {k: c for k, c in terms.items() if c})
