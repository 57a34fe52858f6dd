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
floats, on NumPy arrays (one entry per target) and on SymPy symbols. :func:`compiled` turns a
stage into straight-line Python with the exact zeros and ones of the geometry folded away,
which is what a single target runs.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Iterator
from typing import ClassVar

import numpy as np

from moro._ik.families import SPHERICAL_WRIST, Family, meeting_point, wrist_centre

FREE = 1e-12  # a cos x + b sin x = c with |a|, |b|, |c| below this: any x (a free angle)
TRIG_SLACK = 1e-10  # |c| / r up to 1 + this is a double root of a cos x + b sin x = c
SUSPECT = 1e-8  # a root within this of a double root makes a single-target solve verify by FK
SNAP = 1e-14  # geometry constants this close to 0 or +-1 are folded as exact 0 or +-1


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
class ScalarOps:
    """Roots, ``atan2``, ``cos``, ``sin`` of floats: a branch without a real root is skipped.

    One instance serves one solve: ``suspect`` turns True when a root is a near-double one
    (``|c| / r > 1 - SUSPECT``) or an angle is free, where rounding may cost accuracy.
    """

    cos, sin, atan2 = staticmethod(math.cos), staticmethod(math.sin), staticmethod(math.atan2)

    def __init__(self) -> None:
        self.suspect = False

    def roots(self, a: float, b: float, c: float) -> tuple:
        """``((0, x+), (1, x-))`` solving ``a cos x + b sin x = c``, ``()`` without a root."""
        r = math.hypot(a, b)
        if r < FREE:
            self.suspect = True
            return ((0, 0.0), (1, 0.0)) if abs(c) < FREE else ()
        ratio = c / r
        if not abs(ratio) <= 1 - SUSPECT:
            if not abs(ratio) <= 1 + TRIG_SLACK:
                return ()
            self.suspect = True
        phi, delta = math.atan2(b, a), math.acos(min(1.0, max(-1.0, ratio)))
        return ((0, phi + delta), (1, phi - delta))

    def quadratic(self, p: float, q: float) -> tuple:
        """``((0, d+), (1, d-))`` solving ``d^2 + 2 p d + q = 0``, ``()`` without a real root."""
        discriminant = p * p - q
        if not discriminant >= SUSPECT * (p * p + abs(q)):
            if not discriminant >= -FREE:
                return ()
            self.suspect = True
        root = math.sqrt(max(discriminant, 0.0))
        return ((0, -p + root), (1, -p - root))


class ArrayOps:
    """The same on NumPy arrays (one entry per target): both roots, NaN where none is real."""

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


def compiled(stage: Callable, constants: Constants, count: int) -> Callable:
    """``stage`` (``stage(k, x)`` with ``x`` a tuple of ``count`` numbers) as straight-line
    Python of ``count`` float arguments, common subexpressions shared, the exact zeros and
    ones of ``constants`` folded (SymPy ``cse``)."""
    from sympy import cse, numbered_symbols, symbols

    arguments = symbols(f"x0:{count}")
    symbolic, values = constants.symbolic()
    outputs = stage(symbolic, arguments)
    replacements, reduced = cse(list(outputs), symbols=numbered_symbols("t"), optimizations=None)
    lines = [f"def stage({', '.join(map(str, arguments))}):"]
    lines += [f"    {name} = {expression}" for name, expression in replacements]
    lines.append(f"    return ({', '.join(map(str, reduced))},)")
    namespace: dict = dict(values)
    exec("\n".join(lines), namespace)
    return namespace["stage"]


# Compiled stages by solver kind and geometry, shared by robots of one geometry (a fresh
# robots.ur5() compiles nothing new); the oldest entry goes beyond COMPILED_GEOMETRIES.
_COMPILED: dict = {}
_COMPILED_LOCK = threading.Lock()
COMPILED_GEOMETRIES = 64


def _plain(stage: Callable, k: Constants) -> Callable:
    """``stage`` as a function of its numbers (floats or NumPy arrays)."""
    return lambda *x: stage(k, x)


class _Solver:
    """A family's stages in their compiled (single target) and plain (NumPy arrays) forms;
    ``STAGES`` maps stage names to argument counts. Each family adds its driver,
    ``branches(T, ops, stages)``, which yields ``(branch, q)`` for the 12 entries ``T`` of a
    world tool pose (rotation rows, then position), chaining the stages through the roots, and
    ``scalar_branches(T, ops, stages)``, the same on floats as a list (single targets)."""

    STAGES: ClassVar[dict[str, int]] = {}

    def __init__(self, constants: Constants) -> None:
        self.k = constants
        self._compiled: dict | None = None

    def stages(self, fast: bool) -> dict[str, Callable]:
        """The stage functions of plain numbers: compiled (made on first use) or plain."""
        if not fast:
            k = self.k
            return {name: _plain(getattr(self, name), k) for name in self.STAGES}
        if self._compiled is None:
            key = (type(self).__name__, getattr(self, "prismatic", None), *vars(self.k).items())
            stages = _COMPILED.get(key)
            if stages is None:
                stages = {
                    name: compiled(getattr(self, name), self.k, count)
                    for name, count in self.STAGES.items()
                }
                with _COMPILED_LOCK:  # threads may compile at once: evict and insert as one step
                    if len(_COMPILED) >= COMPILED_GEOMETRIES:
                        _COMPILED.pop(next(iter(_COMPILED)))
                    _COMPILED[key] = stages
            self._compiled = stages
        return self._compiled


class ThreeParallelSolver(_Solver):
    """UR-type: joint 1 from the offset of axes 5-6 along axes 2-4, joint 5 from the angle of
    axis 6 to them, joint 6 from that direction in the tool, then joints 2-4 as a planar 3R."""

    STAGES: ClassVar[dict[str, int]] = {"A": 12, "B": 11, "C": 2, "D": 18, "E": 2, "F": 7}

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
        return (t_L[0], t_L[1], *r_L, 0.5 * (t_L[0] * t_L[0] + t_L[1] * t_L[1] - k.ab))

    @staticmethod
    def E(k, x):
        reach = _add(k.a2, _mv(k.R2, _rz(x[0], x[1], k.b2)))
        return (reach[0], reach[1])

    @staticmethod
    def F(k, x):
        r_L, (c2, s2, c3, s3) = x[0:3], x[3:7]
        m = _mtv(k.R3, _rzt(c3, s3, _mtv(k.R2, _rzt(c2, s2, r_L))))
        return (m[0], m[1])

    def branches(self, T, ops, stages) -> Iterator[tuple[int, tuple]]:
        cos, sin, atan2, roots, k = ops.cos, ops.sin, ops.atan2, ops.roots, self.k
        A, B, C, D, E, F = (stages[name] for name in "ABCDEF")
        *G, a1, b1, rhs1 = A(*T)
        R_G = G[:9]
        for i, q1 in roots(a1, b1, rhs1):
            c1, s1 = cos(q1), sin(q1)
            rhs5, n6x, n6y = B(*R_G, c1, s1)
            for j, q5 in roots(k.q5[0], k.q5[1], rhs5):
                c5, s5 = cos(q5), sin(q5)
                hx, hy = C(c5, s5)
                q6 = atan2(hy, hx) - atan2(n6y, n6x)
                tx, ty, *r_L, rhs3 = D(*G, c1, s1, c5, s5, cos(q6), sin(q6))
                heading = atan2(ty, tx)
                for m, q3 in roots(k.q3[0], k.q3[1], rhs3):
                    c3, s3 = cos(q3), sin(q3)
                    rx, ry = E(c3, s3)
                    q2 = heading - atan2(ry, rx)
                    m0, m1 = F(*r_L, cos(q2), sin(q2), c3, s3)
                    yield 4 * i + 2 * j + m, (q1, q2, q3, atan2(m1, m0), q5, q6)

    def scalar_branches(self, T, ops: ScalarOps, stages) -> list[tuple[int, tuple]]:
        """:meth:`branches` on floats (``ops`` a :class:`ScalarOps`) as a list: the same values,
        with the loop-invariant terms hoisted and the stages called on their arguments."""
        cos, sin, atan2, roots, k = math.cos, math.sin, math.atan2, ops.roots, self.k
        A, B, C, D, E, F = (stages[name] for name in "ABCDEF")
        (a5, b5, _), (a3, b3) = k.q5, k.q3
        G = A(*T)
        R_G, G12, out = G[:9], G[:12], []
        for i, q1 in roots(G[12], G[13], G[14]):
            c1, s1 = cos(q1), sin(q1)
            rhs5, n6x, n6y = B(*R_G, c1, s1)
            azimuth = atan2(n6y, n6x)
            for j, q5 in roots(a5, b5, rhs5):
                c5, s5 = cos(q5), sin(q5)
                hx, hy = C(c5, s5)
                q6 = atan2(hy, hx) - azimuth
                tx, ty, r0, r1, r2, rhs3 = D(*G12, c1, s1, c5, s5, cos(q6), sin(q6))
                heading = atan2(ty, tx)
                for m, q3 in roots(a3, b3, rhs3):
                    c3, s3 = cos(q3), sin(q3)
                    rx, ry = E(c3, s3)
                    q2 = heading - atan2(ry, rx)
                    m0, m1 = F(r0, r1, r2, cos(q2), sin(q2), c3, s3)
                    out.append((4 * i + 2 * j + m, (q1, q2, q3, atan2(m1, m0), q5, q6)))
        return out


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

    def _scalar_wrist(self, out: list, slot: int, arm: tuple, cs: tuple, R_G, ops, stages) -> None:
        """:meth:`_wrist` on floats, appending to ``out``."""
        cos, sin, atan2 = math.cos, math.sin, math.atan2
        *R_w, rhs5 = stages["D"](*R_G, *cs)
        heading = atan2(R_w[5], R_w[2])
        W4, W6, (a5, b5, _) = stages["W4"], stages["W6"], self.k.q5
        r0, r3, r6 = R_w[0], R_w[3], R_w[6]
        for k, q5 in ops.roots(a5, b5, rhs5):
            c5, s5 = cos(q5), sin(q5)
            yx, yy = W4(c5, s5)
            q4 = heading - atan2(yy, yx)
            v0, v1 = W6(r0, r3, r6, cos(q4), sin(q4), c5, s5)
            out.append((slot + k, (*arm, q4, q5, atan2(v1, v0))))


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

    def scalar_branches(self, T, ops: ScalarOps, stages) -> list[tuple[int, tuple]]:
        """:meth:`branches` on floats (``ops`` a :class:`ScalarOps`) as a list."""
        cos, sin, atan2, out = math.cos, math.sin, math.atan2, []
        *G, rhs3 = stages["A"](*T)
        R_G, (Wx, Wy, Wz) = G[:9], G[9:12]
        if self.prismatic:
            roots3 = ops.quadratic(self.k.q3[0], rhs3)
        else:
            roots3 = ops.roots(self.k.q3[0], self.k.q3[1], rhs3)
        heading, B, C = atan2(Wy, Wx), stages["B"], stages["C"]
        for i, q3 in roots3:
            c3, s3, d = (1.0, 0.0, q3) if self.prismatic else (cos(q3), sin(q3), 0.0)
            ux, uy, uz, a2, b2, rhs2 = B(c3, s3, d, Wz)
            for j, q2 in ops.roots(a2, b2, rhs2):
                c2, s2 = cos(q2), sin(q2)
                vx, vy = C(ux, uy, uz, c2, s2)
                q1 = heading - atan2(vy, vx)
                cs = (cos(q1), sin(q1), c2, s2, c3, s3)
                self._scalar_wrist(out, 4 * i + 2 * j, (q1, q2, q3), cs, R_G, ops, stages)
        return out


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

    def scalar_branches(self, T, ops: ScalarOps, stages) -> list[tuple[int, tuple]]:
        """:meth:`branches` on floats (``ops`` a :class:`ScalarOps`) as a list."""
        cos, sin, atan2, out = math.cos, math.sin, math.atan2, []
        G = stages["A"](*T)
        R_G, (Wx, Wy, Wz) = G[:9], G[9:12]
        B, E, (a3, b3) = stages["B"], stages["E"], self.k.q3
        for i, q1 in ops.roots(G[12], G[13], G[14]):
            c1, s1 = cos(q1), sin(q1)
            W2x, W2y, rhs3 = B(Wx, Wy, Wz, c1, s1)
            heading = atan2(W2y, W2x)
            for j, q3 in ops.roots(a3, b3, rhs3):
                c3, s3 = cos(q3), sin(q3)
                rx, ry = E(c3, s3)
                q2 = heading - atan2(ry, rx)
                cs = (c1, s1, cos(q2), sin(q2), c3, s3)
                self._scalar_wrist(out, 4 * i + 2 * j, (q1, q2, q3), cs, R_G, ops, stages)
        return out


def solver(family: Family, base_inverse: np.ndarray, tool_inverse: np.ndarray) -> _Solver:
    """The solver of a chain in ``family`` (base and tool given by their inverses)."""
    if family.name != SPHERICAL_WRIST:
        return ThreeParallelSolver(family, base_inverse, tool_inverse)
    if family.variant == "intersecting_12":
        return IntersectingShoulderSolver(family, base_inverse, tool_inverse)
    return ParallelElbowSolver(family, base_inverse, tool_inverse)
