"""Trigonometric polynomials kept in canonical product-to-sum form, for exact and fast dynamics.

The dynamics of a serial robot are polynomials in sines and cosines of the joint angles. Expanded
products of such expressions in SymPy keep ``sin(q)**2 + cos(q)**2`` or
``cos(q1)*cos(q1 + q2) + sin(q1)*sin(q1 + q2)`` until a slow ``trigsimp``. Here a polynomial is a
dict ``{(harmonic, monomial): coefficient}``:

- a *harmonic* is ``cos(f·θ)`` or ``sin(f·θ)`` for an integer vector ``f`` over the *angles* ``θ``
  (joint angles, symbolic twist angles), with the first non-zero entry of ``f`` positive;
- a *monomial* is a product of powers of *atoms*: every other factor (lengths, masses, prismatic
  joint variables, joint rates, irrational constants such as ``sqrt(2)``);
- a *coefficient* is an ``int`` or ``Fraction`` (exact input) or an :class:`Inexact` (a value that
  came from a float).

Products are reduced at once (``cos a cos b = (cos(a - b) + cos(a + b))/2`` and its siblings), so
a polynomial has one representation and trigonometric identities cancel by themselves. Arithmetic
is exact even on floats (a float is the binary fraction it stores), so identities cancel to an
exact zero instead of leaving ``1e-19`` residues; a coefficient that any float touched is an
:class:`Inexact` and goes back to SymPy as a ``Float``. Exact input never becomes a float, and no
float comes back as a rational.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction

from sympy import Add, Expr, Float, Integer, Mul, Pow, Rational, cos, sin

HALF = Fraction(1, 2)
COS, SIN = 0, 1


class Inexact(Fraction):
    """The exact value of a float, or of arithmetic involving one; it converts back to a float.

    Any arithmetic with an ``Inexact`` operand gives an ``Inexact`` (its reflected methods win over
    ``int`` and ``Fraction`` ones because it is a subclass).
    """

    __slots__ = ()

    def __add__(a, b):
        return Inexact(Fraction.__add__(a, b))

    def __radd__(a, b):
        return Inexact(Fraction.__radd__(a, b))

    def __sub__(a, b):
        return Inexact(Fraction.__sub__(a, b))

    def __rsub__(a, b):
        return Inexact(Fraction.__rsub__(a, b))

    def __mul__(a, b):
        return Inexact(Fraction.__mul__(a, b))

    def __rmul__(a, b):
        return Inexact(Fraction.__rmul__(a, b))

    def __neg__(a):
        return Inexact(Fraction.__neg__(a))


def python_number(value: Expr) -> int | Fraction | None:
    """A SymPy number as ``int``/``Fraction``/:class:`Inexact`; ``None`` for ``pi``, ``sqrt(2)``..

    Floats of non-default precision are left to SymPy (``None``) so that no digit is lost.
    """
    if value.is_Integer:
        return int(value)
    if value.is_Rational:
        return Fraction(int(value.p), int(value.q))
    if value.is_Float and value._prec == 53:
        return Inexact(float(value))
    return None


def sympy_number(value: int | Fraction) -> Expr:
    """Inverse of :func:`python_number`: ``Inexact`` gives a ``Float`` (correctly rounded)."""
    if isinstance(value, Inexact):
        return Float(float(value))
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
        self._monomial_exprs: dict = {}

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
        key = (h1, h2)
        if key in self._harmonic_products:
            return self._harmonic_products[key]
        if h1 == 0 or h2 == 0:
            result = ((h1 + h2, 1),)
        else:
            (k1, f1), (k2, f2) = self._harmonics[h1], self._harmonics[h2]
            plus = tuple(a + b for a, b in zip(f1, f2))
            minus = tuple(a - b for a, b in zip(f1, f2))
            if k1 == COS and k2 == COS:
                parts = ((COS, minus, HALF), (COS, plus, HALF))
            elif k1 == SIN and k2 == SIN:
                parts = ((COS, minus, HALF), (COS, plus, -HALF))
            elif k1 == SIN:
                parts = ((SIN, plus, HALF), (SIN, minus, HALF))
            else:
                parts = ((SIN, plus, HALF), (SIN, minus, -HALF))
            combined: dict[int, Fraction] = {}
            for kind, freq, factor in parts:
                found = self._harmonic(kind, freq)
                if found is not None:
                    combined[found[0]] = combined.get(found[0], 0) + factor * found[1]
            result = tuple((h, f) for h, f in combined.items() if f)
        self._harmonic_products[key] = result
        return result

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
    def _harmonic_expr(self, h: int) -> Expr:
        if h not in self._harmonic_exprs:
            kind, freq = self._harmonics[h]
            argument = Add(*(f * self._output.get(a, a) for f, a in zip(freq, self.angles)))
            self._harmonic_exprs[h] = (cos if kind == COS else sin)(argument)
        return self._harmonic_exprs[h]

    def _monomial_expr(self, m: int) -> Expr:
        if m not in self._monomial_exprs:
            self._monomial_exprs[m] = Mul(
                *(Pow(self._atoms[a].xreplace(self._output), p) for a, p in self._monomials[m])
            )
        return self._monomial_exprs[m]

    def to_sympy(self, poly: TrigPoly) -> Expr:
        """The polynomial as an SymPy sum (a term per monomial and harmonic), ``output`` used."""
        return Add(
            *(
                Mul(sympy_number(c), self._monomial_expr(m), self._harmonic_expr(h))
                for (h, m), c in poly.terms.items()
            )
        )


class TrigPoly:
    """An element of a :class:`TrigAlgebra`: ``{(harmonic id, monomial id): coefficient}``."""

    __slots__ = ("algebra", "terms")

    def __init__(self, algebra: TrigAlgebra, terms: dict) -> None:
        self.algebra = algebra
        self.terms = terms

    def _lift(self, other) -> TrigPoly:
        return other if isinstance(other, TrigPoly) else self.algebra.constant(other)

    def __add__(self, other) -> TrigPoly:
        other = self._lift(other)
        if not other.terms:
            return self
        terms = dict(self.terms)
        for key, c in other.terms.items():
            value = terms.get(key, 0) + c
            if value:
                terms[key] = value
            else:
                terms.pop(key, None)
        return TrigPoly(self.algebra, terms)

    __radd__ = __add__

    def __neg__(self) -> TrigPoly:
        return TrigPoly(self.algebra, {key: -c for key, c in self.terms.items()})

    def __sub__(self, other) -> TrigPoly:
        return self + (-self._lift(other))

    def __rsub__(self, other) -> TrigPoly:
        return self._lift(other) + (-self)

    def __mul__(self, other) -> TrigPoly:
        if not isinstance(other, TrigPoly):
            return (
                TrigPoly(self.algebra, {k: c * other for k, c in self.terms.items()})
                if other
                else self._lift(0)
            )
        algebra = self.algebra
        harmonic_product, monomial_product = algebra._harmonic_product, algebra._monomial_product
        terms: dict = {}
        for (h1, m1), c1 in self.terms.items():
            for (h2, m2), c2 in other.terms.items():
                m = monomial_product(m1, m2)
                c = c1 * c2
                for h, f in harmonic_product(h1, h2):
                    key = (h, m)
                    terms[key] = terms.get(key, 0) + (c * f if f != 1 else c)
        return TrigPoly(algebra, {k: c for k, c in terms.items() if c})

    __rmul__ = __mul__

    def diff_angle(self, k: int) -> TrigPoly:
        """Partial derivative with respect to angle ``k`` of the algebra."""
        harmonics, harmonic = self.algebra._harmonics, self.algebra._harmonic
        terms: dict = {}
        for (h, m), c in self.terms.items():
            kind, freq = harmonics[h]
            if freq[k]:
                target = harmonic(SIN if kind == COS else COS, freq)[0]
                key = (target, m)
                value = terms.get(key, 0) + (-c * freq[k] if kind == COS else c * freq[k])
                terms[key] = value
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
