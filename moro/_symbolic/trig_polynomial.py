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
    sin,
)
from sympy.core.add import _unevaluated_Add  # a sorted Add of distinct terms, not collected
from sympy.core.function import AppliedUndef
from sympy.core.mul import _mulsort  # SymPy's canonical order of a product's factors

HALF = Fraction(1, 2)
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


def _sorted_sum(terms: list[Expr]) -> Expr:
    """``Add(*terms)`` for distinct terms, in SymPy's canonical order without its cost.

    SymPy sorts an Add's terms with ``Basic.compare``; :class:`_Ordered` gives the same order but
    compares two products ``c·...`` with different float coefficients ``c`` by the coefficients'
    stored values directly (what ``compare`` reaches first), which is most comparisons here.
    """
    numbers = [x for x in terms if x.is_Number]
    others = sorted((x for x in terms if not x.is_Number), key=_Ordered)
    if numbers:
        others.insert(0, Add(*numbers))
    return others[0] if len(others) == 1 else Add._from_args(others)


class _Ordered:
    """A term under ``Basic.compare``'s order (a sort key)."""

    __slots__ = ("head", "term")

    def __init__(self, term: Expr) -> None:
        self.term = term
        first = term.args[0] if term.is_Mul else None
        float_first = first is not None and first.is_Float
        self.head = (len(term.args), first._mpf_, first._prec) if float_first else None

    def __lt__(self, other: _Ordered) -> bool:
        if self.head is not None and other.head is not None and self.head != other.head:
            return self.head < other.head
        return self.term.compare(other.term) < 0


def _linear_form(pairs: list[tuple[int, Expr]]) -> Expr:
    """``Σ f·a`` for distinct angles ``a`` and integers ``f``, built as SymPy's constructors would
    (``Add(*(f * a))``) without their cost."""
    terms = [a if f == 1 else Mul._from_args((Integer(f), a)) for f, a in pairs]
    return terms[0] if len(terms) == 1 else _unevaluated_Add(*terms)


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
        key = (h1, h2)
        if key in self._harmonic_products:
            return self._harmonic_products[key]
        if h1 == 0 or h2 == 0:
            result = ((h1 + h2, 1, 1.0),)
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
            result = tuple(
                (h, int(f) if f.denominator == 1 else f, float(f)) for h, f in combined.items() if f
            )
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
    def _harmonic_expr(self, h: int) -> tuple[Expr, int]:
        """``(expression, sign)`` with harmonic ``h`` equal to ``sign * expression``.

        Built unevaluated, with the one rewrite SymPy's evaluation would make on an integer
        combination of angles (``cos(-x) = cos(x)``, ``sin(-x) = -sin(x)``): the result is the
        same object as the evaluated one, without the cost of evaluating it.
        """
        if h not in self._harmonic_exprs:
            kind, freq = self._harmonics[h]
            pairs = [(f, self._output.get(a, a)) for f, a in zip(freq, self.angles) if f]
            argument = _linear_form(pairs)
            negative = sum(f < 0 for f, _ in pairs)
            sign = 1
            if 2 * negative >= len(pairs) and len(pairs) > 1:  # SymPy's could_extract_minus_sign
                negated = _linear_form([(-f, a) for f, a in pairs])
                if 2 * negative > len(pairs) or argument.sort_key() < negated.sort_key():
                    argument, sign = negated, (1 if kind == COS else -1)
            function = cos if kind == COS else sin
            self._harmonic_exprs[h] = (function(argument, evaluate=False), sign)
        return self._harmonic_exprs[h]

    def _monomial_expr(self, m: int) -> Expr:
        if m not in self._monomial_exprs:
            self._monomial_exprs[m] = Mul(
                *(Pow(self._atoms[a].xreplace(self._output), p) for a, p in self._monomials[m])
            )
        return self._monomial_exprs[m]

    def _plain_factors(self, m: int) -> tuple | None:
        """The factors of monomial ``m`` (``x``, ``x**2``..), or ``None`` when an atom is a number
        (``sqrt(2)``), whose products SymPy would rewrite."""
        if m not in self._monomial_factors:
            atoms = [self._atoms[a].xreplace(self._output) for a, _ in self._monomials[m]]
            plain = all(isinstance(x, (Symbol, AppliedUndef, Derivative)) for x in atoms)
            self._monomial_factors[m] = (
                tuple(x if p == 1 else Pow(x, p) for x, (_, p) in zip(atoms, self._monomials[m]))
                if plain
                else None
            )
        return self._monomial_factors[m]

    def to_sympy(self, poly: TrigPoly) -> Expr:
        """The polynomial as an SymPy sum (a term per monomial and harmonic), ``output`` used.

        When the atoms are symbols (not numbers such as ``sqrt(2)``), each term ``c·x·cos(...)``
        is assembled directly in the canonical form SymPy's constructors would give (its factors
        sorted, the coefficient first; the terms are distinct, so nothing needs collecting): that
        is what makes a 30,000-term inertia matrix take seconds.
        """
        if any(self._plain_factors(m) is None for _, m in poly.terms):
            return Add(*(self._term(h, m, c) for (h, m), c in poly.terms.items()))
        terms = []
        for (h, m), c in poly.terms.items():
            factors = list(self._plain_factors(m))
            if h:
                expression, sign = self._harmonic_expr(h)
                factors.append(expression)
                c = c * sign
            if not factors:
                terms.append(sympy_number(c))
                continue
            _mulsort(factors)
            if c != 1 or c.__class__ is float:
                factors.insert(0, sympy_number(c))
            terms.append(Mul._from_args(factors) if len(factors) > 1 else factors[0])
        return _sorted_sum(terms)

    def _term(self, h: int, m: int, c: int | Fraction | float) -> Expr:
        """``c · monomial m · harmonic h`` as a SymPy product."""
        if h == 0:
            return Mul(sympy_number(c), self._monomial_expr(m))
        expression, sign = self._harmonic_expr(h)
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
        other = self._lift(other)
        if not other.terms:
            return self
        terms = dict(self.terms)
        for key, c in other.terms.items():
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
