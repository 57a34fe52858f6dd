"""The closed-form solvers of the families of :mod:`moro._ik.families`, written once as stages.

Every solver works on the pose ``G = B_0^-1 T B_6^-1`` of joint 6's frame (base and tool
removed) in joint 1's frame before its motion, and yields ``(branch, q)`` for each of its 8
branches that has a real solution (rad, m for a prismatic joint 3). Branch ``b = 4 i + 2 j + k``
takes root ``i`` of the first equation solved, ``j`` of the second and ``k`` of the third
(root 0 is ``atan2(b, a) + acos(...)``, root 1 the minus sign; for a prismatic joint 3 root 0
is the larger length):

- spherical wrist, axes 1 and 2 meeting: ``i`` for joint 3, ``j`` for joint 2, ``k`` for joint
  5 (the wrist flip);
- spherical wrist, axes 2 and 3 parallel: ``i`` for joint 1 (shoulder), ``j`` for joint 3
  (elbow), ``k`` for joint 5 (wrist);
- UR-type: ``i`` for joint 1 (shoulder), ``j`` for joint 5 (wrist), ``k`` for joint 3 (elbow).

Each solver yields its branches in this order.

A free angle at a singular configuration (the wrist centre on axis 1, axes 4 and 6 aligned,
axis 6 parallel to axes 2-4) takes the value of the formula's ``atan2`` of the vanishing
components: any value solves the pose, the other joints follow it.

The arithmetic between the roots, ``atan2``, ``cos`` and ``sin`` of a solver is in *stages*:
functions of plain numbers on tuples (vectors ``(x, y, z)``, matrices as 3 rows) that run on
NumPy arrays (one entry per target) and on SymPy symbols. Each solver's *driver*
(``branches``) chains its stages through the roots, written once: :class:`ArrayOps` runs it on
arrays (many targets), :class:`SourceWriter` runs it on SymPy symbols to write one
straight-line Python function of a single target (:func:`single_target_function`: the 8
branches unrolled, the roots as ``if`` tests, the stages inlined with the exact zeros and ones
of the geometry folded away and their constants as literals), which is what a single target
runs.
"""

from __future__ import annotations

import math
import re
import threading
from collections import Counter
from collections.abc import Callable, Iterator
from functools import partial
from typing import ClassVar

import numpy as np
from sympy import Dummy, Float, Symbol, cse, numbered_symbols, symbols, sympify

from moro._ik.families import SPHERICAL_WRIST, Family, meeting_point, wrist_centre
from moro._ik.source_syntax import PYTHON, CSyntax, PythonSyntax
from moro.adapters.compiled import compiled_kernels_enabled
from moro.adapters.kernel_calls import (
    BatchRowsKernel,
    RowsKernel,
    load_batch_rows_kernel,
    load_rows_kernel,
)

FREE = 1e-12  # a cos x + b sin x = c with |a|, |b|, |c| below this: any x (a free angle)
TRIG_SLACK = 1e-10  # |c| / r up to 1 + this is a double root of a cos x + b sin x = c
SUSPECT = 1e-8  # a root within this of a double root makes a single-target solve verify by FK
SNAP = 1e-14  # geometry constants this close to 0 or +-1 are folded as exact 0 or +-1
LIMIT_SLACK = 1e-12  # rad or m: values this close outside a limit are clipped onto it
PI, TWO_PI = math.pi, 2 * math.pi


# ---------------------------------------------------------------------- tuple algebra
def _mv(M, v):
    """``M v`` (``M`` as 3 rows)."""
    (a, b, c), (d, e, f), (g, h, i) = M
    x, y, z = v
    return (a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z)


def _mtv(M, v):
    """``M^T v``."""
    (a, b, c), (d, e, f), (g, h, i) = M
    x, y, z = v
    return (a * x + d * y + g * z, b * x + e * y + h * z, c * x + f * y + i * z)


def _columns(M):
    return tuple(zip(*M))


def _rows(columns):
    return tuple(zip(*columns))


def _mtm(A, B):
    """``A^T B``."""
    return _rows([_mtv(A, column) for column in _columns(B)])


def _mm(A, B):
    """``A B``."""
    return _rows([_mv(A, column) for column in _columns(B)])


def _rz(c, s, v):
    """``Rz(q) v`` with ``c, s = cos q, sin q``."""
    x, y, z = v
    return (c * x - s * y, s * x + c * y, z)


def _rzt(c, s, v):
    """``Rz(q)^T v``."""
    x, y, z = v
    return (c * x + s * y, c * y - s * x, z)


def _rzt_columns(c, s, M):
    """``Rz(q)^T M``."""
    return _rows([_rzt(c, s, column) for column in _columns(M)])


def _add(u, v):
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


def _sub(u, v):
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _trig(k, v):
    """``(a, b, c0)`` with ``k . Rz(x) v = a cos x + b sin x + c0``."""
    return (k[0] * v[0] + k[1] * v[1], k[1] * v[0] - k[0] * v[1], k[2] * v[2])


def _flange(k, T):
    """``G = B_0^-1 T B_6^-1`` from the 12 entries of ``T`` (rotation rows, then position)."""
    R_T, p_T = (T[0:3], T[3:6], T[6:9]), T[9:12]
    R_G = _mm(_mm(k.R0i, R_T), k.R6i)
    p_G = _add(_mv(k.R0i, _add(_mv(R_T, k.t6i), p_T)), k.t0i)
    return R_G, p_G


def _flat(M):
    return M[0] + M[1] + M[2]


def _matrix(values):
    return (tuple(values[0:3]), tuple(values[3:6]), tuple(values[6:9]))


# ---------------------------------------------------------------------- roots
class ArrayOps:
    """Roots, ``atan2``, ``cos``, ``sin`` on NumPy arrays (one entry per target): both roots of
    every equation, NaN where none is real."""

    cos, sin, atan2 = staticmethod(np.cos), staticmethod(np.sin), staticmethod(np.arctan2)

    @staticmethod
    def roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple:
        r = np.hypot(a, b)
        free = r < FREE
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(free, np.where(np.abs(c) < FREE, 1.0, np.nan), c / r)
        ratio = np.where(np.abs(ratio) <= 1 + TRIG_SLACK, np.clip(ratio, -1.0, 1.0), np.nan)
        phi = np.where(free, 0.0, np.arctan2(b, a))
        delta = np.where(free, 0.0, np.arccos(ratio)) + np.where(np.isnan(ratio), np.nan, 0.0)
        return ((0, phi + delta), (1, phi - delta))

    @staticmethod
    def quadratic(p: np.ndarray, q: np.ndarray) -> tuple:
        discriminant = p * p - q
        discriminant = np.where(discriminant >= -FREE, np.maximum(discriminant, 0.0), np.nan)
        root = np.sqrt(discriminant)
        return ((0, -p + root), (1, -p - root))


# ---------------------------------------------------------------------- constants and stages
def _snapped(value: float):
    """A geometry constant for SymPy: exact 0 or +-1 when within SNAP, else ``None``."""
    from sympy import Integer

    for exact in (0, 1, -1):
        if abs(value - exact) < SNAP:
            return Integer(exact)
    return None


class Constants:
    """Named geometry constants of a solver: floats, vectors (3-tuples), matrices (3 rows)."""

    def __init__(self, **values) -> None:
        for name, value in values.items():
            array = np.asarray(value, dtype=float)
            setattr(self, name, float(array) if array.ndim == 0 else _nested(array.tolist()))

    def symbolic(self) -> tuple[Constants, dict[str, float]]:
        """These constants as SymPy objects (symbols ``k0, k1, ...`` bound to the returned
        values, with the exact zeros and ones folded in)."""
        from sympy import Symbol

        values: dict[str, float] = {}

        def convert(value):
            if isinstance(value, tuple):
                return tuple(convert(x) for x in value)
            exact = _snapped(value)
            if exact is not None:
                return exact
            name = f"k{len(values)}"
            values[name] = value
            return Symbol(name)

        symbolic = Constants.__new__(Constants)
        for name, value in vars(self).items():
            setattr(symbolic, name, convert(value))
        return symbolic, values


def _nested(value):
    return tuple(_nested(x) for x in value) if isinstance(value, list) else value


# ---------------------------------------------------------------------- single-target source
def _stage_template(stage: Callable, constants: Constants, count: int) -> tuple:
    """``stage`` on ``count`` argument symbols with its common subexpressions shared (SymPy
    ``cse``): ``(arguments, replacements, outputs)``; ``constants`` are the SymPy ones of
    :meth:`Constants.symbolic` (exact zeros and ones folded)."""
    arguments = tuple(Dummy() for _ in range(count))
    outputs = stage(constants, arguments)
    replacements, reduced = cse(
        list(outputs), symbols=numbered_symbols(cls=Dummy), optimizations=None
    )
    return arguments, replacements, reduced


class SourceWriter:
    """The ops of a driver (``cos``, ``sin``, ``atan2``, ``roots``, ``quadratic``) and its
    stages on SymPy symbols: each call writes the Python lines computing it on floats and
    returns the numbers or symbols naming the results.

    A driver's ``branches`` run on a writer unrolls: each loop over roots becomes one ``if``
    (the roots are real) holding the loop body twice (root 0, then root 1; drivers run every
    loop to its end), each stage call the stage's lines on fresh names. A value is computed
    once per block (one of an enclosing block is reused), numbers are folded. The roots follow
    :class:`ArrayOps` and set the function's ``suspect`` when one is a near-double root
    (``|c| / r > 1 - SUSPECT``) or an angle is free, where rounding may cost accuracy.

    The solutions' joint values are known after a first run (``joints``: the name of each
    value, its joints and whether it is that joint's value in every solution written after it
    in its block; :meth:`solution`, :meth:`finish`); a second run given them writes each one, as
    soon as it is computed, into ``[-pi, pi)`` (revolute joints) and into the joint limits
    ``lower<j>, upper<j>`` (joints ``j`` with ``narrow[j]``, :func:`into_limits`), the rest of
    its block skipped when it has none there; a value that is not the joint's value in every
    later solution of its block (a wrist angle shared by one root only) is brought into the
    limits at each solution that takes it instead, skipping that solution alone.
    """

    def __init__(
        self, syntax: PythonSyntax, values: dict, revolute: tuple, narrow: tuple, joints: dict
    ) -> None:
        self.syntax, self.printer = syntax, syntax.printer(values)
        self.revolute, self.narrow, self.joints = revolute, narrow, joints
        self.lines: list[str] = []
        self.depth = 1  # indentation of the next line, in blocks
        self.scopes: list[dict] = [{}]  # per open block: computed value -> its name
        self.guards = [0]  # per open block: the limit tests opened in it
        self.ranges: dict[Symbol, tuple[float, float]] = {}  # bounds of the angles made
        self.limited: dict[tuple, Symbol] = {}  # (value, joint) -> its name in the limits
        self.count = 0
        # first run: solutions so far, per value the count when made, per block its values
        self.learning, self.written = not joints, 0
        self.made_at: dict[Symbol, int] = {}
        self.block_values: list[list[Symbol]] = [[]]
        self.later: dict[Symbol, int] = {}  # value -> solutions written after it in its block
        self.uses: Counter = Counter()  # (value, joint) -> solutions taking it for the joint

    def emit(self, *lines: str) -> None:
        self.lines.extend("    " * self.depth + line for line in lines)

    def open_if(self, condition: str) -> None:
        """Open the block of an ``if``: the next lines run when ``condition`` holds."""
        self.emit(self.syntax.open_if(condition))
        self.depth += 1

    def otherwise(self) -> None:
        """End the block of an ``if`` and open its ``else`` block."""
        self.depth -= 1
        self.emit(self.syntax.otherwise())
        self.depth += 1

    def close(self, count: int = 1) -> None:
        """End the ``count`` innermost blocks."""
        for _ in range(count):
            self.depth -= 1
            end = self.syntax.end()
            if end is not None:
                self.emit(end)

    def code(self, value) -> str:
        return self.printer.doprint(value)

    def fresh(self, prefix: str) -> Symbol:
        self.count += 1
        return Symbol(f"{prefix}{self.count}")

    def bind(self, value, prefix: str = "v"):
        """``value`` as a number, a symbol, or the name of a new variable holding it."""
        value = sympify(value)
        if value.is_Atom:
            return value
        return self._named(value, prefix, lambda: self.code(value), self._range(value))

    def _named(self, key, prefix: str, source: Callable[[], str], bounds=None) -> Symbol:
        for scope in reversed(self.scopes):
            if key in scope:
                return scope[key]
        name = self.scopes[-1][key] = self.fresh(prefix)
        self.emit(self.syntax.assign(name, source()))
        self._made(name, bounds)
        return name

    def _range(self, value) -> tuple[float, float] | None:
        """Bounds of ``value`` (a number, an angle made here, or a sum of them), or None."""
        if value.is_Number:
            return float(value), float(value)
        if value.is_Symbol:
            return self.ranges.get(value)
        if value.is_Add:
            terms = [self._range(term) for term in value.args]
            if None not in terms:
                return sum(low for low, _ in terms), sum(high for _, high in terms)
        if value.is_Mul and len(value.args) == 2 and value.args[0] == -1:
            term = self._range(value.args[1])
            return None if term is None else (-term[1], -term[0])
        return None

    def _made(self, name: Symbol, bounds) -> None:
        """After ``name`` is written: when it is a joint value of the solutions, write it into
        ``[-pi, pi)`` and into the limits, guarding the rest of the block."""
        if bounds is not None:
            self.ranges[name] = bounds
        self.made_at[name] = self.written
        self.block_values[-1].append(name)
        for joint, everywhere in self.joints.get(name, {}).items():
            if self.narrow[joint] and not everywhere:  # into the limits at its solutions
                continue
            source = self._joint_source(name, joint)
            if source == f"{name}" and not self.narrow[joint]:  # already in [-pi, pi)
                self.limited[name, joint] = name
                continue
            value = self.limited[name, joint] = Symbol(f"j{joint}_{name}")
            self.emit(self.syntax.assign(value, source))
            if self.narrow[joint]:
                self._guard_limits(value, joint)

    def _joint_source(self, name: Symbol, joint: int) -> str:
        """Source of the value ``name`` of ``joint``: in ``[-pi, pi)`` for a revolute joint."""
        return self._wrapped(name) if self.revolute[joint] else f"{name}"

    def _guard_limits(self, value: Symbol, joint: int) -> None:
        """Bring ``value`` of a narrow ``joint`` into its limits, guarding the rest of the
        block (the block is left when it stays outside)."""
        limit_step = self.syntax.limit_step
        self.emit(*limit_step(value, f"lower{joint}", f"upper{joint}", self.revolute[joint]))
        self.depth += 1
        self.guards[-1] += 1

    def _wrapped(self, name: Symbol) -> str:
        """Source of angle ``name`` in ``[-pi, pi)``: one shift by 2 pi, exact (Sterbenz),
        where its bounds lie in ``[-3 pi, 3 pi)``, else the batch path's modulo."""
        low, high, syntax = *self.ranges.get(name, (-math.inf, math.inf)), self.syntax
        if not (low >= -3 * PI and high < 3 * PI):
            return f"{syntax.floor_mod(f'({name} + {PI!r})', repr(TWO_PI))} - {PI!r}"
        source = f"{name}"
        if low < -PI:
            source = syntax.conditional(f"{name} < {-PI!r}", f"{name} + {TWO_PI!r}", source)
        if high >= PI:
            source = syntax.conditional(f"{name} >= {PI!r}", f"{name} - {TWO_PI!r}", f"({source})")
        return source

    def solution(self, q: tuple) -> str:
        """The source of the values of one solution ``q`` (a driver's yield)."""
        values = []
        for joint, x in enumerate(q):
            name = self.bind(x)
            if name.is_Number:
                literal = partial(self.code, name)
                name = self._named(("constant", joint), "n", literal, self._range(name))
            self.uses[name, joint] += 1
            value = self.limited.get((name, joint), name)
            if not self.learning and (name, joint) not in self.limited:  # this solution's
                value = Symbol(f"j{joint}_{name}_{self.written}")
                self.emit(self.syntax.assign(value, self._joint_source(name, joint)))
                self._guard_limits(value, joint)
            values.append(self.code(value))
        self.written += 1
        return ", ".join(values)

    def _block_closed(self) -> None:
        """Count the solutions written after each value of the block just closed."""
        for name in self.block_values.pop():
            self.later[name] = self.written - self.made_at[name]

    def finish(self) -> None:
        """After the first run: ``joints`` filled (see the class docstring)."""
        while self.block_values:
            self._block_closed()
        if self.learning:
            for (name, joint), count in self.uses.items():
                self.joints.setdefault(name, {})[joint] = count == self.later.get(name)

    def _function(self, function: str, *arguments):
        arguments = tuple(map(self.bind, arguments))
        if all(x.is_Number for x in arguments):
            return Float(getattr(math, function)(*map(float, arguments)))
        if function == "atan2" and arguments[0].is_zero and arguments[1] in self.ranges:
            low, high = self.ranges[arguments[1]]  # atan2(0, x): 0 for x >= +0, pi for x <= -0
            if math.copysign(1.0, low) > 0 or math.copysign(1.0, high) < 0:
                return Float(math.atan2(0.0, low if math.copysign(1.0, low) > 0 else high))
        listed = ", ".join(map(self.code, arguments))
        bounds = (-PI, PI) if function == "atan2" else None
        return self._named(
            (function, *arguments), function[0], lambda: f"{function}({listed})", bounds
        )

    def cos(self, x):
        return self._function("cos", x)

    def sin(self, x):
        return self._function("sin", x)

    def atan2(self, y, x):
        return self._function("atan2", y, x)

    def roots(self, a, b, c) -> Iterator[tuple[int, Symbol]]:
        """``(0, x+), (1, x-)`` solving ``a cos x + b sin x = c`` (``x+-`` as
        ``atan2(b, a) +- acos(c / r)``, ``r = hypot(a, b)``; 0 for a free angle)."""
        a, b, c = map(self.bind, (a, b, c))
        syntax, ratio, delta = self.syntax, self.fresh("x"), self.fresh("d")
        free = syntax.conditional(f"{syntax.absolute(self.code(c))} < {FREE!r}", "1.0", "2.0")
        if a.is_Number and b.is_Number:  # constants of the geometry: hypot and atan2 folded
            r = math.hypot(float(a), float(b))
            phi = Float(0.0 if r < FREE else math.atan2(float(b), float(a)))
            if r < FREE:
                self.emit(syntax.flag_suspect(), syntax.assign(ratio, free))
            else:
                divided = "" if r == 1.0 else f" / {r!r}"
                self.emit(syntax.assign(ratio, f"{self.code(c)}{divided}"))
        else:
            r, phi = self.fresh("r"), self.fresh("p")
            self.emit(syntax.assign(r, f"hypot({self.code(a)}, {self.code(b)})"))
            self.open_if(f"{r} < {FREE!r}")
            self.emit(syntax.flag_suspect(), syntax.assign(ratio, free))
            self.otherwise()
            self.emit(syntax.assign(ratio, f"{self.code(c)} / {r}"))
            self.close()
        high, low = 1 + TRIG_SLACK, 1 - SUSPECT
        self.open_if(syntax.negation(syntax.between(repr(-low), ratio, repr(low))))
        self.open_if(syntax.between(repr(-high), ratio, repr(high)))  # a near-double root
        clipped = syntax.minimum("1.0", syntax.maximum("-1.0", f"{ratio}"))
        self.emit(syntax.flag_suspect(), syntax.assign(ratio, clipped))
        self.otherwise()  # none
        self.emit(syntax.assign(ratio, "2.0"))
        self.close(2)
        self.open_if(f"{ratio} <= 1.0")
        self.emit(syntax.assign(delta, f"acos({ratio})"))
        self.ranges[delta] = (0.0, PI)
        trig = None
        if phi.is_Symbol:
            atan2 = f"atan2({self.code(b)}, {self.code(a)})"
            self.emit(syntax.assign(phi, syntax.conditional(f"{r} < {FREE!r}", "0.0", atan2)))
            self.ranges[phi] = (-PI, PI)
        elif float(phi) == 0.0:  # roots +-delta: cosine the ratio, sines +-sqrt(1 - ratio^2)
            sine, negative = self.fresh("s"), self.fresh("n")
            self.emit(syntax.assign(sine, f"sqrt((1.0 - {ratio}) * (1.0 + {ratio}))"))
            # +0.0 at a double root, as sin(0.0 - 0.0)
            self.emit(syntax.assign(negative, f"0.0 - {sine}"))
            self.ranges[sine], self.ranges[negative] = (0.0, 1.0), (-1.0, 0.0)
            trig = ((ratio, sine), (ratio, negative))
        yield from self._pair(phi, delta, trig)

    def quadratic(self, p, q) -> Iterator[tuple[int, Symbol]]:
        """``(0, d+), (1, d-)`` solving ``d^2 + 2 p d + q = 0``."""
        p, syntax = self.bind(p), self.syntax
        P, Q = self.code(p), self.code(self.bind(q))
        discriminant, root = self.fresh("x"), self.fresh("d")
        self.emit(syntax.assign(discriminant, f"{P} * {P} - {Q}"))
        self.open_if(f"{discriminant} >= {-FREE!r}")
        condition = f"{discriminant} >= {SUSPECT!r} * ({P} * {P} + {syntax.absolute(Q)})"
        self.open_if(syntax.negation(condition))
        self.emit(syntax.flag_suspect())
        self.emit(syntax.assign(discriminant, syntax.maximum(f"{discriminant}", "0.0")))
        self.close()
        self.emit(syntax.assign(root, f"sqrt({discriminant})"))
        yield from self._pair(-p, root)

    def _pair(self, centre, spread: Symbol, trig=None) -> Iterator[tuple[int, Symbol]]:
        """The roots ``centre + spread`` and ``centre - spread``, each followed by its loop
        body in a new block, and the end of the ``if`` block opened by the caller; ``trig``
        holds the names of their cosines and sines when already written."""
        for index, root in enumerate((centre + spread, centre - spread)):
            self.scopes.append({})
            self.guards.append(0)
            self.block_values.append([])
            name = root if root == spread else self.fresh("q")  # about 0: root 0 is spread
            if name != root:  # about 0, root 1 is 0.0 - spread (+0.0 at a double root)
                about_zero = centre.is_Number and float(centre) == 0.0
                value = f"0.0 - {spread}" if about_zero else self.code(root)
                self.emit(self.syntax.assign(name, value))
            if trig is not None:
                self.scopes[-1][("cos", name)], self.scopes[-1][("sin", name)] = trig[index]
            self._made(name, self._range(root))
            yield index, name
            self.close(self.guards.pop())
            self.scopes.pop()
            self._block_closed()
        self.close()

    def stage(self, template: tuple) -> Callable:
        """The stage of ``template`` (:func:`_stage_template`) as a call writing its lines on
        the given arguments and returning its outputs."""
        arguments, replacements, outputs = template

        def call(*values):
            names = dict(zip(arguments, map(self.bind, values)))
            for temporary, expression in replacements:
                names[temporary] = self.bind(expression.xreplace(names), "t")
            return tuple(self.bind(output.xreplace(names), "t") for output in outputs)

        return call


def into_limits(value: float, lower: float, upper: float, revolute: bool) -> float | None:
    """A joint value outside ``[lower, upper]`` brought into them, or None: a revolute angle
    (in ``[-pi, pi)``) shifted by the multiple of 2 pi that lands it above ``lower`` (below
    ``upper`` for an angle above it), then a value within LIMIT_SLACK clipped onto its limit."""
    if revolute:
        if value < lower:
            value = lower + (value - lower) % TWO_PI
        else:
            value = upper - (upper - value) % TWO_PI
    if value < lower:
        return lower if value >= lower - LIMIT_SLACK else None
    if value > upper:
        return upper if value <= upper + LIMIT_SLACK else None
    return value


def _without_unread(lines: list[str]) -> list[str]:
    """``lines`` without the assignments to names no other line reads (a stage's output the
    driver folds away), until none is left."""
    while True:
        words = Counter(re.findall(r"\w+", "\n".join(lines)))
        kept = [
            line
            for line in lines
            if not ((match := _ASSIGNED.match(line)) and words[match.group(1)] == 1)
        ]
        if len(kept) == len(lines):
            return lines
        lines = kept


_ASSIGNED = re.compile(r"\s*(\w+) = ")


def _program(solver: _Solver, narrow: tuple[bool, ...], first: bool, syntax) -> list[str]:
    """The lines of the driver of ``solver`` on one target in ``syntax``: the body of
    :func:`single_target_function` (Python) or of :func:`single_target_kernel_source` (C)."""
    symbolic, values = solver.k.symbolic()
    templates = {
        name: _stage_template(getattr(solver, name), symbolic, count)
        for name, count in solver.STAGES.items()
    }
    joints: dict = {}  # filled by the first run, written where they are made by the second
    for _ in range(2):
        writer = SourceWriter(syntax, values, solver.revolute, narrow, joints)
        stages = {name: writer.stage(template) for name, template in templates.items()}
        for branch, q in solver.branches(symbols("e0:12"), writer, stages):
            writer.emit(*syntax.solution(writer.solution(q), first, branch))
        writer.finish()
    return writer.lines


def single_target_function(
    solver: _Solver, narrow: tuple[bool, ...], first: bool = False
) -> Callable:
    """The driver of ``solver`` on one target as one straight-line Python function (written by
    a :class:`SourceWriter`).

    ``function(rows, bounds)`` takes the 4 rows of a world tool pose (lists of 4 floats) and
    the ``(lower, upper)`` limits of each joint ``j`` with ``narrow[j]`` (a flat tuple, in
    joint order); it returns ``(solutions, suspect)``: the solutions as one flat list, 6 values
    each, in branch order (revolute angles in ``[-pi, pi)``, rad, and then brought into the
    narrow joints, as :func:`into_limits` does; m for a prismatic joint 3) and whether a root
    was a near-double one or an angle free. With ``first``, it returns at the first solution
    (the later branches are not solved).
    """
    limits = [name for j in range(6) if narrow[j] for name in (f"lower{j}", f"upper{j}")]
    lines = PYTHON.function(_program(solver, narrow, first, PYTHON), limits)
    namespace = {name: getattr(math, name) for name in ("acos", "atan2", "cos", "hypot", "sin")}
    namespace.update(sqrt=math.sqrt, into_limits=into_limits)
    exec("\n".join(_without_unread(lines)), namespace)
    return namespace["solve"]


C_SYNTAX = CSyntax(TWO_PI, LIMIT_SLACK)


def single_target_kernel_source(solver: _Solver) -> str:
    """The driver of ``solver`` on one target as the C function ``solve`` of
    :mod:`moro._ik.source_syntax` (its convention is there): the program of
    :func:`single_target_function` with every joint brought into the limits ``bounds`` (a
    joint whose limits hold ``[-pi, pi)`` is left as it is, as there) and ``first`` given at
    run time."""
    body = _without_unread(_program(solver, (True,) * 6, False, C_SYNTAX))
    assigned = dict.fromkeys(m.group(1) for line in body if (m := _ASSIGNED.match(line)))
    return "\n".join(C_SYNTAX.function(body, list(assigned))) + "\n"


# Single-target functions and kernels by solver kind and geometry, shared by robots of one
# geometry (a fresh robots.ur5() writes nothing new); the oldest entry goes beyond
# COMPILED_GEOMETRIES.
_COMPILED: dict = {}
_COMPILED_LOCK = threading.Lock()
COMPILED_GEOMETRIES = 64


def _remember(key: tuple, written) -> None:
    """Keep ``written`` in ``_COMPILED`` (threads may write at once: evict and insert as one
    step)."""
    with _COMPILED_LOCK:
        if len(_COMPILED) >= COMPILED_GEOMETRIES:
            _COMPILED.pop(next(iter(_COMPILED)))
        _COMPILED[key] = written


def _plain(stage: Callable, k: Constants) -> Callable:
    """``stage`` as a function of its numbers (floats or NumPy arrays)."""
    return lambda *x: stage(k, x)


class _Solver:
    """A family's stages (``STAGES`` maps their names to argument counts) and its driver,
    ``branches(T, ops, stages)``, which yields ``(branch, q)`` for the 12 entries ``T`` of a
    world tool pose (rotation rows, then position), chaining the stages through the roots of
    ``ops``: :class:`ArrayOps` with :meth:`array_stages`, or a :class:`SourceWriter` (which
    :meth:`single_target` runs)."""

    STAGES: ClassVar[dict[str, int]] = {}
    prismatic = False  # whether joint 3 is prismatic

    def __init__(self, constants: Constants) -> None:
        self.k = constants
        self._single: dict[tuple, Callable] = {}  # by narrow joints and first

    @property
    def revolute(self) -> tuple[bool, ...]:
        """Whether each joint is revolute."""
        return (True, True, not self.prismatic, True, True, True)

    def array_stages(self) -> dict[str, Callable]:
        """The stage functions of NumPy arrays."""
        k = self.k
        return {name: _plain(getattr(self, name), k) for name in self.STAGES}

    def single_target(self, narrow: tuple[bool, ...], first: bool = False) -> Callable:
        """:func:`single_target_function` of this solver for the joints ``narrow`` to bring
        into limits (and ``first``), written on first use and shared by the solvers of one
        geometry."""
        function = self._single.get((narrow, first))
        if function is None:
            key = (type(self).__name__, self.prismatic, narrow, first, *vars(self.k).items())
            function = _COMPILED.get(key)
            if function is None:
                function = single_target_function(self, narrow, first)
                _remember(key, function)
            self._single[narrow, first] = function
        return function

    def kernels(self) -> tuple[RowsKernel, BatchRowsKernel] | None:
        """The compiled :func:`single_target_kernel_source` of this solver: ``solve`` as a
        :class:`~moro.adapters.kernel_calls.RowsKernel` (8 rows of 6) and ``solve_many`` as a
        :class:`~moro.adapters.kernel_calls.BatchRowsKernel`, written and compiled on first use
        and shared by the solvers of one geometry; None when compiled kernels are off or cannot
        be had (the Python function of :meth:`single_target` and the NumPy :class:`ArrayOps`
        are then used)."""
        if not compiled_kernels_enabled():
            return None
        key = ("C", type(self).__name__, self.prismatic, *vars(self.k).items())
        kernels = _COMPILED.get(key, False)  # None: this geometry's kernel failed
        if kernels is False:
            source = single_target_kernel_source(self)
            one = load_rows_kernel(source, "solve", 8, 6)
            many = load_batch_rows_kernel(source, "solve_many", 8, 6)
            kernels = None if one is None or many is None else (one, many)
            _remember(key, kernels)
        return kernels


class ThreeParallelSolver(_Solver):
    """UR-type: joint 1 from the offset of axes 5-6 along axes 2-4, joint 5 from the angle of
    axis 6 to them, joint 6 from that direction in the tool, then joints 2-4 as a planar 3R."""

    STAGES: ClassVar[dict[str, int]] = {"A": 12, "B": 11, "C": 2, "D": 18, "E": 2}

    def __init__(self, family: Family, base_inverse, tool_inverse) -> None:
        g = family.geometry
        R, t = g.B[:, :3, :3], g.B[:, :3, 3]
        centre = meeting_point(g.points[4], g.axes[4], g.points[5], g.axes[5])
        frame6 = _frame(g.B, 6)
        n1 = R[1][:, 2]
        n4 = (R[2] @ R[3]).T @ (0, 0, 1.0)
        kk, m = R[4].T @ n4, R[5] @ (0, 0, 1.0)
        a, b = np.array([t[2][0], t[2][1], 0.0]), np.array([t[3][0], t[3][1], 0.0])
        a3, b3, _ = _trig(R[2].T @ a, b)
        # R2 and R3 turn about the common z of axes 2-4 by beta (sign +1) or turn it over
        # (sign -1): R^T Rz(q)^T maps a direction at angle x in the plane to sign (x - q - beta)
        (sign2, beta2), (sign3, beta3) = (
            (1 if R[j][2, 2] > 0 else -1, math.atan2(R[j][1, 0], R[j][0, 0])) for j in (2, 3)
        )
        self.q4_terms = (sign2, sign3, sign3 * (sign2 * beta2 + beta3))
        super().__init__(
            Constants(
                **_base_tool(base_inverse, tool_inverse),
                w6=frame6[:3, :3].T @ (centre - frame6[:3, 3]),
                n1=n1,
                delta=n1.dot(centre),
                q5=_trig(kk, m),
                kk=kk,
                C5=R[5],
                u4=R[4].T @ t[4],
                u5=R[5].T @ t[5],
                g4=R[4].T @ (1.0, 0, 0),
                R1=R[1],
                t1=t[1],
                R2=R[2],
                R3=R[3],
                a2=a,
                b2=b,
                q3=(a3, b3),
                ab=a.dot(a) + b.dot(b),
            )
        )

    @staticmethod
    def A(k, x):
        R_G, p_G = _flange(k, x)
        a, b, c0 = _trig(_add(_mv(R_G, k.w6), p_G), k.n1)
        return (*_flat(R_G), *p_G, a, b, k.delta - c0)

    @staticmethod
    def B(k, x):
        R_G, (c1, s1) = _matrix(x), x[9:11]
        n_G = _rz(c1, s1, k.n1)
        n6 = _mtv(R_G, n_G)
        return (_dot(n_G, _columns(R_G)[2]) - k.q5[2], n6[0], n6[1])

    @staticmethod
    def C(k, x):
        h = _mtv(k.C5, _rzt(x[0], x[1], k.kk))
        return (h[0], h[1])

    @staticmethod
    def D(k, x):
        R_G, p_G, (c1, s1, c5, s5, c6, s6) = _matrix(x), x[9:12], x[12:18]
        u = _rzt(c6, s6, _add(_mtv(k.C5, _rzt(c5, s5, k.u4)), k.u5))
        g = _rzt(c6, s6, _mtv(k.C5, _rzt(c5, s5, k.g4)))
        t_L = _mtv(k.R1, _sub(_rzt(c1, s1, _sub(p_G, _mv(R_G, u))), k.t1))
        r_L = _mtv(k.R1, _rzt(c1, s1, _mv(R_G, g)))
        return (t_L[0], t_L[1], r_L[0], r_L[1], 0.5 * (t_L[0] * t_L[0] + t_L[1] * t_L[1] - k.ab))

    @staticmethod
    def E(k, x):
        reach = _add(k.a2, _mv(k.R2, _rz(x[0], x[1], k.b2)))
        return (reach[0], reach[1])

    def branches(self, T, ops, stages) -> Iterator[tuple[int, tuple]]:
        cos, sin, atan2, roots, k = ops.cos, ops.sin, ops.atan2, ops.roots, self.k
        A, B, C, D, E = (stages[name] for name in "ABCDE")
        sign2, sign3, offset = self.q4_terms
        *G, a1, b1, rhs1 = A(*T)
        R_G = G[:9]
        for i, q1 in roots(a1, b1, rhs1):
            c1, s1 = cos(q1), sin(q1)
            rhs5, n6x, n6y = B(*R_G, c1, s1)
            azimuth = atan2(n6y, n6x)
            for j, q5 in roots(k.q5[0], k.q5[1], rhs5):
                c5, s5 = cos(q5), sin(q5)
                hx, hy = C(c5, s5)
                q6 = atan2(hy, hx) - azimuth
                tx, ty, r_x, r_y, rhs3 = D(*G, c1, s1, c5, s5, cos(q6), sin(q6))
                heading, direction = atan2(ty, tx), atan2(r_y, r_x)
                for m, q3 in roots(k.q3[0], k.q3[1], rhs3):
                    rx, ry = E(cos(q3), sin(q3))
                    q2 = heading - atan2(ry, rx)
                    q4 = sign3 * (sign2 * (direction - q2) - q3) - offset  # r_L turned to x
                    yield 4 * i + 2 * j + m, (q1, q2, q3, q4, q5, q6)


def _frame(B: np.ndarray, joint: int) -> np.ndarray:
    """Joint ``joint``'s frame at ``q = 0`` in joint 1's: ``B_1 ... B_{joint-1}``."""
    frame = np.eye(4)
    for i in range(1, joint):
        frame = frame @ B[i]
    return frame


def _base_tool(base_inverse: np.ndarray, tool_inverse: np.ndarray) -> dict:
    return {
        "R0i": base_inverse[:3, :3],
        "t0i": base_inverse[:3, 3],
        "R6i": tool_inverse[:3, :3],
        "t6i": tool_inverse[:3, 3],
    }


class _SphericalWristSolver(_Solver):
    """Pieper's decoupling: the wrist centre gives joints 1-3, the wrist rotation joints 4-6
    (``R_w = Rz(q4) C4 Rz(q5) C5 Rz(q6)`` with the placements ``C4``, ``C5`` of joints 5, 6)."""

    WRIST_STAGES: ClassVar[dict[str, int]] = {"D": 15, "W4": 2, "W6": 7}

    def __init__(self, family: Family, base_inverse, tool_inverse) -> None:
        g = family.geometry
        R = g.B[:, :3, :3]
        centre = wrist_centre(g)
        frame3, frame6 = _frame(g.B, 3), _frame(g.B, 6)
        kw, mw = R[4].T @ (0, 0, 1.0), R[5] @ (0, 0, 1.0)
        self.prismatic = g.prismatic[2]
        super().__init__(
            Constants(
                **_base_tool(base_inverse, tool_inverse),
                w6=frame6[:3, :3].T @ (centre - frame6[:3, 3]),
                w3=frame3[:3, :3].T @ (centre - frame3[:3, 3]),
                R1=R[1],
                R2=R[2],
                R3=R[3],
                C4=R[4],
                C5=R[5],
                mw=mw,
                q5=_trig(kw, mw),
            )
        )

    @staticmethod
    def D(k, x):
        M = _matrix(x)
        (c1, s1, c2, s2, c3, s3) = x[9:15]
        M = _mtm(k.R1, _rzt_columns(c1, s1, M))
        M = _mtm(k.R3, _rzt_columns(c3, s3, _mtm(k.R2, _rzt_columns(c2, s2, M))))
        return (*_flat(M), M[2][2] - k.q5[2])

    @staticmethod
    def W4(k, x):
        y = _mv(k.C4, _rz(x[0], x[1], k.mw))
        return (y[0], y[1])

    @staticmethod
    def W6(k, x):
        column, (c4, s4, c5, s5) = x[0:3], x[3:7]
        v = _mtv(k.C5, _rzt(c5, s5, _mtv(k.C4, _rzt(c4, s4, column))))
        return (v[0], v[1])

    def _wrist(self, slot, arm, cs, R_G, ops, stages) -> Iterator[tuple[int, tuple]]:
        """The wrist branches below the arm solution ``arm = (q1, q2, q3)``."""
        cos, sin, atan2 = ops.cos, ops.sin, ops.atan2
        *R_w, rhs5 = stages["D"](*R_G, *cs)
        heading = atan2(R_w[5], R_w[2])
        for k, q5 in ops.roots(self.k.q5[0], self.k.q5[1], rhs5):
            c5, s5 = cos(q5), sin(q5)
            yx, yy = stages["W4"](c5, s5)
            q4 = heading - atan2(yy, yx)
            v0, v1 = stages["W6"](R_w[0], R_w[3], R_w[6], cos(q4), sin(q4), c5, s5)
            yield slot + k, (*arm, q4, q5, atan2(v1, v0))


class IntersectingShoulderSolver(_SphericalWristSolver):
    """Axes 1 and 2 meeting at ``o``: ``|W - o|`` fixes joint 3, the height of the wrist
    centre ``W`` along axis 1 joint 2, its azimuth joint 1."""

    STAGES: ClassVar[dict[str, int]] = {
        "A": 12, "B": 4, "C": 5, **_SphericalWristSolver.WRIST_STAGES
    }  # fmt: skip

    def __init__(self, family: Family, base_inverse, tool_inverse) -> None:
        g = family.geometry
        R, t = g.B[:, :3, :3], g.B[:, :3, 3]
        h = float(meeting_point(g.points[0], g.axes[0], g.points[1], g.axes[1])[2])
        t1 = t[1] - (0, 0, h)
        shoulder = t[2] + (R[1].T @ t1)[2] * np.array([0, 0, 1.0])  # t2 + lambda ez
        super().__init__(family, base_inverse, tool_inverse)
        w3 = np.array(self.k.w3)
        if self.prismatic:  # |a + d e|^2 = |W|^2, a = shoulder + R2 w3, e = R2 ez
            a, e = shoulder + R[2] @ w3, R[2][:, 2]
            q3, length = (a.dot(e), 0.0, 0.0), a.dot(a)
        else:  # |shoulder + R2 Rz(q3) w3|^2 = |W|^2
            q3, length = _trig(R[2].T @ shoulder, w3), shoulder.dot(shoulder) + w3.dot(w3)
        extra = Constants(h=h, t1=t1, t2=t[2], k1=R[1].T @ (0, 0, 1.0), q3=q3, length=length)
        vars(self.k).update(vars(extra))

    def A(self, k, x):
        R_G, p_G = _flange(k, x)
        W = _sub(_add(_mv(R_G, k.w6), p_G), (0, 0, k.h))
        radius2 = _dot(W, W)
        rhs3 = k.length - radius2 if self.prismatic else 0.5 * (radius2 - k.length) - k.q3[2]
        return (*_flat(R_G), *W, rhs3)

    @staticmethod
    def B(k, x):
        c3, s3, d, Wz = x
        u = _add(k.t2, _mv(k.R2, _add(_rz(c3, s3, k.w3), (0, 0, d))))
        a, b, c0 = _trig(k.k1, u)
        return (*u, a, b, Wz - k.t1[2] - c0)

    @staticmethod
    def C(k, x):
        v = _add(_mv(k.R1, _rz(x[3], x[4], x[0:3])), k.t1)
        return (v[0], v[1])

    def branches(self, T, ops, stages) -> Iterator[tuple[int, tuple]]:
        cos, sin, atan2 = ops.cos, ops.sin, ops.atan2
        *G, rhs3 = stages["A"](*T)
        R_G, (Wx, Wy, Wz) = G[:9], G[9:12]
        if self.prismatic:
            roots3 = ops.quadratic(self.k.q3[0], rhs3)
        else:
            roots3 = ops.roots(self.k.q3[0], self.k.q3[1], rhs3)
        heading = atan2(Wy, Wx)
        for i, q3 in roots3:
            c3, s3, d = (1.0, 0.0, q3) if self.prismatic else (cos(q3), sin(q3), 0.0)
            *u, a2, b2, rhs2 = stages["B"](c3, s3, d, Wz)
            for j, q2 in ops.roots(a2, b2, rhs2):
                c2, s2 = cos(q2), sin(q2)
                vx, vy = stages["C"](*u, c2, s2)
                q1 = heading - atan2(vy, vx)
                cs = (cos(q1), sin(q1), c2, s2, c3, s3)
                yield from self._wrist(4 * i + 2 * j, (q1, q2, q3), cs, R_G, ops, stages)


class ParallelElbowSolver(_SphericalWristSolver):
    """Axes 2 and 3 parallel: joint 1 puts the wrist centre at the arm's offset along axis 2,
    then joints 2 and 3 are a planar pair."""

    STAGES: ClassVar[dict[str, int]] = {
        "A": 12, "B": 5, "E": 2, **_SphericalWristSolver.WRIST_STAGES
    }  # fmt: skip

    def __init__(self, family: Family, base_inverse, tool_inverse) -> None:
        g = family.geometry
        R, t = g.B[:, :3, :3], g.B[:, :3, 3]
        super().__init__(family, base_inverse, tool_inverse)
        w3 = np.array(self.k.w3)
        a, b = np.array([t[2][0], t[2][1], 0.0]), np.array([w3[0], w3[1], 0.0])
        a3, b3, _ = _trig(R[2].T @ a, b)
        n1 = R[1][:, 2]
        extra = Constants(
            n1=n1, delta=n1.dot(wrist_centre(g)), t1=t[1], a2=a, b2=b, q3=(a3, b3),
            ab=a.dot(a) + b.dot(b),
        )  # fmt: skip
        vars(self.k).update(vars(extra))

    @staticmethod
    def A(k, x):
        R_G, p_G = _flange(k, x)
        W = _add(_mv(R_G, k.w6), p_G)
        a, b, c0 = _trig(W, k.n1)
        return (*_flat(R_G), *W, a, b, k.delta - c0)

    @staticmethod
    def B(k, x):
        W, (c1, s1) = x[0:3], x[3:5]
        W2 = _mtv(k.R1, _sub(_rzt(c1, s1, W), k.t1))
        return (W2[0], W2[1], 0.5 * (W2[0] * W2[0] + W2[1] * W2[1] - k.ab))

    @staticmethod
    def E(k, x):
        reach = _add(k.a2, _mv(k.R2, _rz(x[0], x[1], k.b2)))
        return (reach[0], reach[1])

    def branches(self, T, ops, stages) -> Iterator[tuple[int, tuple]]:
        cos, sin, atan2 = ops.cos, ops.sin, ops.atan2
        *G, a1, b1, rhs1 = stages["A"](*T)
        R_G, W = G[:9], G[9:12]
        for i, q1 in ops.roots(a1, b1, rhs1):
            c1, s1 = cos(q1), sin(q1)
            W2x, W2y, rhs3 = stages["B"](*W, c1, s1)
            heading = atan2(W2y, W2x)
            for j, q3 in ops.roots(self.k.q3[0], self.k.q3[1], rhs3):
                c3, s3 = cos(q3), sin(q3)
                rx, ry = stages["E"](c3, s3)
                q2 = heading - atan2(ry, rx)
                cs = (c1, s1, cos(q2), sin(q2), c3, s3)
                yield from self._wrist(4 * i + 2 * j, (q1, q2, q3), cs, R_G, ops, stages)


def solver(family: Family, base_inverse: np.ndarray, tool_inverse: np.ndarray) -> _Solver:
    """The solver of a chain in ``family`` (base and tool given by their inverses)."""
    if family.name != SPHERICAL_WRIST:
        return ThreeParallelSolver(family, base_inverse, tool_inverse)
    if family.variant == "intersecting_12":
        return IntersectingShoulderSolver(family, base_inverse, tool_inverse)
    return ParallelElbowSolver(family, base_inverse, tool_inverse)
