"""How the single-target writer of :mod:`moro._ik.closed_forms` spells its program: as Python
(:data:`PYTHON`, a function made by ``exec``) or as C99 (:class:`CSyntax`, as
``closed_forms.C_SYNTAX``, compiled by :mod:`moro.adapters.compiled`).

The writer (``SourceWriter``) decides what is computed and in which order; a syntax only spells
each construct (an assignment, ``if`` blocks, a conditional expression, the limit step of a joint,
a solution row) and prints expressions (a SymPy printer). Both print one expression with the same
operations in the same order (``a + b + c`` is ``(a + b) + c`` in both languages, and ISO C
contracts nothing into FMA), and the C program calls the libm functions ``math`` calls (``acos``,
``atan2``, ``cos``, ``sin``, ``sqrt``; ``math.hypot`` is CPython's own and may differ from libm's
``hypot`` in the last bit), so the two programs give the same floats to rounding.

The C program (:meth:`CSyntax.function`) has two entry points::

    int solve(const double *pose, const double *bounds, int first, double *out, int *suspect)
    int solve_many(const double *poses, const double *constants, long count, double *out)

``pose``: the 16 entries of the world tool pose, row-major (m); ``bounds``: ``lower, upper`` of
each joint in joint order (12 values, rad or m, infinite allowed; more may follow, unread);
``first``: nonzero to return at the first solution; ``out``: room for 8 rows of 6 joint values,
written in branch order; ``*suspect``: set to 1 when a root was a near-double one or an angle
free. It returns the number of rows written, or -1 when ``pose`` is not finite or not in SE(3)
within :data:`~moro._model.checks.SE3_TOLERANCE` (the verdict of ``se3_array``, on the same
sums). ``solve_many`` solves ``count`` poses (``16 count`` entries) into ``out`` ``(count, 8,
6)``: branch ``b`` of pose ``i`` in row ``b`` of block ``i``, NaN rows where a branch has no
solution (all 8 for a pose ``solve`` refuses) or where its forward kinematics misses the pose;
its ``constants`` are 103 doubles: the 12 ``bounds``, the tolerance (m, and on each rotation
entry), the 7 placements ``B_0 .. B_6`` of :mod:`moro._ik.families` (3 rows of 4 each,
row-major: ``T(q) = B_0 Z_1(q_1) B_1 ... Z_6(q_6) B_6``) and 6 flags (1.0: the joint is
prismatic, ``Z = Tz(q)``; 0.0: ``Z = Rz(q)``).
"""

from __future__ import annotations

import re

from sympy.printing.precedence import PRECEDENCE
from sympy.printing.str import StrPrinter

from moro._model.checks import SE3_TOLERANCE, se3_deviations

# The 12 entries a driver reads (rotation rows, then position) in the order of the 16 entries of
# a row-major pose: e0 e1 e2 e9 / e3 e4 e5 e10 / e6 e7 e8 e11 / bottom row (not read).
POSE_ENTRIES = ("e0", "e1", "e2", "e9", "e3", "e4", "e5", "e10", "e6", "e7", "e8", "e11")


def _negative(term) -> bool:
    return term.could_extract_minus_sign()


class PythonPrinter(StrPrinter):
    """Python source of a stage expression: the geometry constants (symbols ``k0, k1, ...``)
    and floats as literals (``repr``: the same double), small powers as products."""

    def __init__(self, values: dict[str, float]) -> None:
        super().__init__()
        self.values = values

    def _print_Symbol(self, expr) -> str:
        value = self.values.get(expr.name)
        return expr.name if value is None else f"({value!r})"

    def _print_Float(self, expr) -> str:
        return f"({float(expr)!r})"

    def _print_Add(self, expr, order=None) -> str:
        terms = sorted(self._as_ordered_terms(expr, order=order), key=_negative)
        text = ""
        for term in terms:
            sign, term = (" - ", -term) if _negative(term) else (" + ", term)
            text += sign + self.parenthesize(term, PRECEDENCE["Add"], strict=False)
        return text[3:] if text.startswith(" + ") else f"-{text[3:]}"

    def _print_Pow(self, expr, rational=False) -> str:
        base, exponent = expr.as_base_exp()
        if exponent.is_Integer and 2 <= exponent <= 4:
            factor = self.parenthesize(base, PRECEDENCE["Mul"], strict=False)
            return f"({'*'.join([factor] * int(exponent))})"
        return super()._print_Pow(expr, rational)


class CPrinter(PythonPrinter):
    """C source of a stage expression: :class:`PythonPrinter`'s text, the same operations in
    the same order, with the two spellings Python and C do not share: a rational ``p/q`` of
    integers (C's integer division) and a power other than 2-4, -1 and 1/2 (``pow``)."""

    def _print_Rational(self, expr) -> str:
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Pow(self, expr, rational=False) -> str:
        base, exponent = expr.as_base_exp()
        if (exponent.is_Integer and 2 <= exponent <= 4) or exponent in (-1, 0.5):
            return super()._print_Pow(expr, rational)
        return f"pow({self._print(base)}, {self._print(exponent)})"


class PythonSyntax:
    """The constructs of the single-target program in Python: blocks by indentation, the limit
    step by :func:`~moro._ik.closed_forms.into_limits` (None when no value is in the limits)."""

    printer = PythonPrinter

    def assign(self, name, value: str) -> str:
        return f"{name} = {value}"

    def open_if(self, condition: str) -> str:
        return f"if {condition}:"

    def otherwise(self) -> str:
        return "else:"

    def end(self) -> str | None:
        """The line closing a block (none in Python)."""
        return None

    def conditional(self, condition: str, yes: str, no: str) -> str:
        return f"{yes} if {condition} else {no}"

    def between(self, low: str, value: str, high: str) -> str:
        return f"{low} <= {value} <= {high}"

    def negation(self, condition: str) -> str:
        return f"not {condition}"

    def absolute(self, value: str) -> str:
        return f"abs({value})"

    def minimum(self, a: str, b: str) -> str:
        return f"min({a}, {b})"

    def maximum(self, a: str, b: str) -> str:
        return f"max({a}, {b})"

    def floor_mod(self, value: str, modulus: str) -> str:
        return f"{value} % {modulus}"

    def flag_suspect(self) -> str:
        return "suspect = True"

    def limit_step(self, value, lower: str, upper: str, revolute: bool) -> list[str]:
        """Lines bringing joint value ``value`` into ``[lower, upper]``, the last one opening
        the block of the rest of the branch, entered when it lands there."""
        return [
            f"if not {lower} <= {value} <= {upper}:",
            f"    {value} = into_limits({value}, {lower}, {upper}, {revolute})",
            f"if {value} is not None:",
        ]

    def solution(self, row: str, first: bool, branch: int) -> list[str]:
        """Lines adding the solution ``row`` (6 values) of ``branch``, returning at once with
        ``first``."""
        return [f"return [{row}], suspect" if first else f"extend(({row}))"]

    def function(self, body: list[str], limits: list[str]) -> list[str]:
        """The function ``solve(rows, bounds)`` around ``body`` (the limits ``lower<j>,
        upper<j>`` in ``bounds``, in joint order)."""
        rows = [POSE_ENTRIES[4 * i : 4 * i + 4] for i in range(3)]
        unpacked = ", ".join(f"({', '.join(row)})" for row in rows)
        return [
            "def solve(rows, bounds):",
            f"    {unpacked}, _ = rows",
            *([f"    ({''.join(f'{name}, ' for name in limits)}) = bounds"] if limits else []),
            "    suspect = False",
            "    solutions = []",
            "    extend = solutions.extend",
            *body,
            "    return solutions, suspect",
        ]


class _Recorded(str):
    """C source of a Python arithmetic expression, recorded as Python evaluates it: every
    operation parenthesised, so C takes the operands in Python's order."""

    def _apply(self, operator: str, other, reflected: bool = False) -> _Recorded:
        left, right = (other, self) if reflected else (self, other)
        return _Recorded(f"({_c_operand(left)} {operator} {_c_operand(right)})")

    def __add__(self, other):
        return self._apply("+", other)

    def __radd__(self, other):
        return self._apply("+", other, True)

    def __sub__(self, other):
        return self._apply("-", other)

    def __rsub__(self, other):
        return self._apply("-", other, True)

    def __mul__(self, other):
        return self._apply("*", other)

    def __rmul__(self, other):
        return self._apply("*", other, True)

    def __neg__(self):
        return _Recorded(f"(-{self})")


def _c_operand(value) -> str:
    return value if isinstance(value, _Recorded) else repr(float(value))


def _pose_check() -> list[str]:
    """C lines returning -1 unless the 16 entries ``pose`` are finite and every deviation of
    :func:`~moro._model.checks.se3_deviations` (the same operations, in Python's order) is
    within SE3_TOLERANCE: the verdict of ``se3_array``."""
    entries = [[_Recorded(f"pose[{4 * i + j}]") for j in range(4)] for i in range(4)]
    deviations = ",\n        ".join(map(str, se3_deviations(entries)))
    return [
        "    for (int k = 0; k < 16; k++)",
        "        if (!isfinite(pose[k])) return -1;",
        "    const double deviations[] = {",
        f"        {deviations}",
        "    };",
        "    for (int k = 0; k < (int)(sizeof deviations / sizeof deviations[0]); k++)",
        f"        if (!(fabs(deviations[k]) <= {SE3_TOLERANCE!r})) return -1;",
    ]


class CSyntax(PythonSyntax):
    """The constructs of the single-target program in C99 (see the module docstring): blocks
    in braces, the limit step by the C ``into_limits`` of the prelude (0 when no value is in
    the limits), ``first`` read at run time."""

    printer = CPrinter

    def __init__(self, two_pi: float, limit_slack: float) -> None:
        self.two_pi, self.limit_slack = two_pi, limit_slack

    def assign(self, name, value: str) -> str:
        return f"{name} = {value};"

    def open_if(self, condition: str) -> str:
        return f"if ({condition}) {{"

    def otherwise(self) -> str:
        return "} else {"

    def end(self) -> str | None:
        return "}"

    def conditional(self, condition: str, yes: str, no: str) -> str:
        return f"(({condition}) ? {yes} : {no})"

    def between(self, low: str, value: str, high: str) -> str:
        return f"({low} <= {value} && {value} <= {high})"

    def negation(self, condition: str) -> str:
        return f"!({condition})"

    def absolute(self, value: str) -> str:
        return f"fabs({value})"

    def minimum(self, a: str, b: str) -> str:  # Python's min: a unless b is smaller
        return f"(({b}) < ({a}) ? ({b}) : ({a}))"

    def maximum(self, a: str, b: str) -> str:  # Python's max: a unless b is larger
        return f"(({b}) > ({a}) ? ({b}) : ({a}))"

    def floor_mod(self, value: str, modulus: str) -> str:
        return f"floor_mod({value}, {modulus})"

    def flag_suspect(self) -> str:
        return "*suspect = 1;"

    def limit_step(self, value, lower: str, upper: str, revolute: bool) -> list[str]:
        inside = self.between(lower, value, upper)
        return [f"if ({inside} || into_limits(&{value}, {lower}, {upper}, {int(revolute)})) {{"]

    def solution(self, row: str, first: bool, branch: int) -> list[str]:
        """Lines writing the solution ``row`` into the next row of ``out`` (into row ``branch``
        with ``slots``), returning at once when ``first`` (read at run time: the argument is for
        the Python syntax)."""
        return [f"put(out + 6 * (slots ? {branch} : count++), {row});", "if (first) return 1;"]

    def function(self, body: list[str], names: list[str]) -> list[str]:
        """The C source of ``solve`` around ``body`` (its local variables ``names``), with the
        prelude: Python's ``%``, ``into_limits`` and the row writer."""
        read = set(re.findall(r"\w+", "\n".join(body)))
        entries = [f"{name} = pose[{k}]" for k, name in enumerate(POSE_ENTRIES) if name in read]
        bounds = [
            f"{name}{j} = bounds[{2 * j + side}]"
            for j in range(6)
            for side, name in enumerate(("lower", "upper"))
            if f"{name}{j}" in read
        ]
        declared = [f"    double {', '.join(names[k : k + 12])};" for k in range(0, len(names), 12)]
        return [
            *self.prelude(),
            "/* The closed form of one pose: pose, 16 entries row-major (m); bounds, lower and",
            "   upper of joints 1-6 (rad, m); out, solutions of 6 joint values (rad, m), in",
            "   branch order, or in row b for branch b with slots; *suspect, 1 after a near-double",
            "   root or a free angle. Returns the rows written, -1 for a pose not in SE(3). */",
            "static int solve_target(const double *pose, const double *bounds, int first,",
            "                        int slots, double *out, int *suspect) {",
            *_pose_check(),
            *[f"    const double {', '.join(names)};" for names in (entries, bounds) if names],
            *declared,
            "    int count = 0;",
            "    *suspect = 0;",
            *body,
            "    return count;",
            "}",
            "",
            "int solve(const double *pose, const double *bounds, int first, double *out,",
            "          int *suspect) {",
            "    return solve_target(pose, bounds, first, 0, out, suspect);",
            "}",
            "",
            "/* count poses (16 entries each) into out, 8 rows of 6 per pose: branch b in row b,",
            "   NaN rows where a branch has no solution or its tool pose misses the target */",
            "int solve_many(const double *poses, const double *constants, long count,",
            "               double *out) {",
            "    int suspect;",
            "    for (long i = 0; i < count; i++) {",
            "        double *rows = out + 48 * i;",
            "        for (int k = 0; k < 48; k++) rows[k] = NAN;",
            "        solve_target(poses + 16 * i, constants, 0, 1, rows, &suspect);",
            "        for (int b = 0; b < 8; b++)",
            "            if (!isnan(rows[6 * b])",
            "                && !reaches(constants, rows + 6 * b, poses + 16 * i))",
            "                for (int k = 0; k < 6; k++) rows[6 * b + k] = NAN;",
            "    }",
            "    return 0;",
            "}",
        ]

    def prelude(self) -> list[str]:
        """The helpers of ``solve``: Python's float ``%`` (CPython's ``float_rem``), the C twin
        of :func:`~moro._ik.closed_forms.into_limits`, and the writer of one row."""
        return [
            "#include <math.h>",
            "",
            "/* x % m of Python floats (m > 0): fmod, then shifted onto the sign of m */",
            "static double floor_mod(double x, double m) {",
            "    double r = fmod(x, m);",
            "    if (r != 0.0) {",
            "        if ((m < 0) != (r < 0)) r += m;",
            "    } else {",
            "        r = copysign(0.0, m);",
            "    }",
            "    return r;",
            "}",
            "",
            "/* closed_forms.into_limits: *value (outside [lower, upper]) shifted by 2 pi",
            "   (revolute) and clipped within the slack; 0 (value untouched) when it does not",
            "   land inside */",
            "static int into_limits(double *value, double lower, double upper, int revolute) {",
            "    double v = *value;",
            "    if (revolute)",
            f"        v = v < lower ? lower + floor_mod(v - lower, {self.two_pi!r})",
            f"                      : upper - floor_mod(upper - v, {self.two_pi!r});",
            "    if (v < lower) {",
            f"        if (!(v >= lower - {self.limit_slack!r})) return 0;",
            "        v = lower;",
            "    } else if (v > upper) {",
            f"        if (!(v <= upper + {self.limit_slack!r})) return 0;",
            "        v = upper;",
            "    }",
            "    *value = v;",
            "    return 1;",
            "}",
            "",
            "/* whether the tool pose T(q) of the placements and joint kinds in constants (see",
            "   solve_many) is within the tolerance of goal (16 entries, row-major): the distance",
            "   of the positions and every difference of rotation entries */",
            "static int reaches(const double *constants, const double *q, const double *goal) {",
            "    const double tolerance = constants[12], *B = constants + 13, *kinds = B + 84;",
            "    double T[12], next[12];",
            "    for (int k = 0; k < 12; k++) T[k] = B[k];",
            "    for (int j = 0; j < 6; j++) {",
            "        if (kinds[j] != 0.0) {  /* T Tz(q): along the third column */",
            "            for (int r = 0; r < 3; r++) T[4 * r + 3] += T[4 * r + 2] * q[j];",
            "        } else {  /* T Rz(q): the first two columns turned */",
            "            const double c = cos(q[j]), s = sin(q[j]);",
            "            for (int r = 0; r < 3; r++) {",
            "                const double x = T[4 * r], y = T[4 * r + 1];",
            "                T[4 * r] = c * x + s * y;",
            "                T[4 * r + 1] = c * y - s * x;",
            "            }",
            "        }",
            "        const double *P = B + 12 * (j + 1);  /* T B_{j+1} */",
            "        for (int r = 0; r < 3; r++)",
            "            for (int k = 0; k < 4; k++)",
            "                next[4 * r + k] = T[4 * r] * P[k] + T[4 * r + 1] * P[4 + k]",
            "                                  + T[4 * r + 2] * P[8 + k]",
            "                                  + (k == 3 ? T[4 * r + 3] : 0.0);",
            "        for (int k = 0; k < 12; k++) T[k] = next[k];",
            "    }",
            "    double distance = 0.0, rotation = 0.0;",
            "    for (int r = 0; r < 3; r++) {",
            "        const double d = T[4 * r + 3] - goal[4 * r + 3];",
            "        distance += d * d;",
            "        for (int k = 0; k < 3; k++) {  /* NaN stays: never within the tolerance */",
            "            const double e = fabs(T[4 * r + k] - goal[4 * r + k]);",
            "            if (!(e <= rotation)) rotation = e;",
            "        }",
            "    }",
            "    return sqrt(distance) <= tolerance && rotation <= tolerance;",
            "}",
            "",
            "/* one solution (joints 1-6, rad or m) into its row of out */",
            "static void put(double *row, double q1, double q2, double q3, double q4, double q5,",
            "                double q6) {",
            "    row[0] = q1; row[1] = q2; row[2] = q3; row[3] = q4; row[4] = q5; row[5] = q6;",
            "}",
            "",
        ]


PYTHON = PythonSyntax()
