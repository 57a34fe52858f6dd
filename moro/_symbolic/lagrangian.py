"""Joint-space inertia and Coriolis matrices of a serial chain, in canonical trigonometric form.

``M`` is built by the composite-rigid-body algorithm (in the link frames, each step a product of
a large polynomial by one row's small rotation or offset); each link's contribution
``M_i = m_i Jvᵀ Jv + Jwᵀ I_i Jw`` (for its kinetic energy) from the CoM Jacobian of link ``i``
expressed in its own frame {i}, where the axis and a point of joint ``k`` depend only on
``q_{k+1} .. q_i``. Every product is reduced at once by :mod:`moro._symbolic.trig_polynomial` (no
``simplify``). ``C`` comes from the Christoffel symbols of ``M``, differentiated term by term.
Joint variables are plain ``Dummy`` symbols here; the caller maps them back to ``q_i(t)`` and
``q̇_i``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

from sympy import Dummy, Expr, Matrix, expand_mul, zeros

from moro._model import dh_geometry
from moro._model.dh_geometry import Motion
from moro._model.dh_rows import DHRow
from moro._symbolic import kinematics
from moro._symbolic.trig_polynomial import HALF, TrigAlgebra, TrigPoly
from moro._symbolic.vector_algebra import add, cross, dot, matrix_vector, transpose_vector


@dataclass(frozen=True)
class LinkGeometry:
    """Row ``i`` of a DH table seen from its own frame {i}.

    ``rotation``/``position``: pose of {i} in {i-1} (3x3, 3x1); ``offset``: ``rotationᵀ·position``,
    the vector from the origin of {i-1} to that of {i} in axes of {i}; ``axis``/``axis_point``: unit
    axis of joint ``i`` and a point on it, in frame {i} (constant for a revolute joint).
    """

    rotation: Matrix
    position: Matrix
    offset: Matrix
    axis: Matrix
    axis_point: Matrix


def link_geometry(
    row: DHRow,
    convention: str,
    variable: Expr,
    cos_theta: Expr | None = None,
    sin_theta: Expr | None = None,
) -> LinkGeometry:
    """:class:`LinkGeometry` of ``row`` (standard or modified DH), ``variable`` its joint variable.

    Built from the row's elementary motions (:func:`moro._model.dh_geometry.row_motions`): the
    joint axis is the z axis of the frame reached before the joint's ``Rz``/``Tz`` pair; its
    point is the origin of {i-1} when no translation comes before the pair (standard DH), else
    the end of the pair, which is still on the axis (the origin of {i} in modified DH).
    ``cos_theta``/``sin_theta`` replace ``cos(theta)``/``sin(theta)`` when given (e.g. by symbols).
    """
    substitution = {row.variable: variable}
    theta, d = row.theta.xreplace(substitution), row.d.xreplace(substitution)
    motions = dh_geometry.row_motions(row.a, row.alpha, d, theta, row.joint_type, convention)
    before, _ = dh_geometry.split_at_joint(motions)
    trig = None if cos_theta is None else (cos_theta, sin_theta)
    rotations = [
        None if m.kind in _TRANSLATION_AXIS else _elementary_rotation(m, trig) for m in motions
    ]
    split = len(before)
    rotation, offsets, axis = _backward_pass(motions, rotations, split)
    moved = any(step is None for step in rotations[:split])
    axis_point = -offsets[split + 2 if moved else split]
    position = _position(motions, rotations)
    return LinkGeometry(
        *(m.applyfunc(expand_mul) for m in (rotation, position, offsets[0], axis, axis_point))
    )


_TRANSLATION_AXIS = {dh_geometry.TRANSLATION_X: 0, dh_geometry.TRANSLATION_Z: 2}
_UNIT = (Matrix([1, 0, 0]), Matrix([0, 1, 0]), Matrix([0, 0, 1]))


def _position(motions: tuple[Motion, ...], rotations: list) -> Matrix:
    """Origin of the row's end frame in its start frame: each translation along the axes of the
    rotations before it (multiplied only when a translation needs them)."""
    prefix, pending, position = None, [], zeros(3, 1)
    for motion, step in zip(motions, rotations):
        if step is not None:
            pending.append(step)
            continue
        for rotation_step in pending:
            prefix = rotation_step if prefix is None else prefix * rotation_step
        pending = []
        column = _TRANSLATION_AXIS[motion.kind]
        direction = _UNIT[column] if prefix is None else prefix[:, column]
        position = position + direction * motion.value
    return position


def _backward_pass(
    motions: tuple[Motion, ...], rotations: list, split: int
) -> tuple[Matrix, list[Matrix], Matrix]:
    """``(R, offsets, axis)``: the row's rotation; ``offsets[k]``, the displacement of
    ``motions[k:]`` in the axes of the frame they end in (``Rᵀ p`` for ``k = 0``, each
    translation rotated back by the rotations after it only, so no ``cos² + sin²`` appears);
    and the z axis of the frame at ``split`` in the end frame's axes."""
    after, offsets, axis = None, [zeros(3, 1)] * (len(motions) + 1), _UNIT[2]
    for k in reversed(range(len(motions))):
        motion, step = motions[k], rotations[k]
        if step is not None:
            after, offsets[k] = (step if after is None else step * after), offsets[k + 1]
        else:
            column = _TRANSLATION_AXIS[motion.kind]
            direction = _UNIT[column] if after is None else after[column, :].T
            offsets[k] = offsets[k + 1] + direction * motion.value
        if k == split and after is not None:
            axis = after[2, :].T
    return after, offsets, axis


def _elementary_rotation(motion: Motion, trig: tuple | None) -> Matrix:
    """The 3x3 rotation of an ``Rx``/``Rz`` motion; ``trig`` is ``(cos, sin)`` of an ``Rz``."""
    cos_sin = trig if motion.kind == dh_geometry.ROTATION_Z else None
    return kinematics.elementary_rotation(motion.kind[1], motion.value, cos_sin)


class _PolyLink(NamedTuple):
    """One row as polynomials: pose of {i} in {i-1} (``rotation``, ``position``), joint
    ``axis`` and ``axis_point`` in {i}, and the link's mass, centre of mass and inertia about
    it (axes of {i})."""

    rotation: list
    position: list
    axis: list
    axis_point: list
    mass: TrigPoly
    cm: list
    inertia: list


@dataclass(frozen=True)
class JointSymbols:
    """Plain ``Dummy`` stand-ins for ``q_i``, ``q̇_i``, ``q̈_i`` and the algebra over their angles.

    Differentiating with respect to a ``Dummy`` is much faster than with respect to ``q_i(t)``.
    """

    q: tuple
    qd: tuple
    qdd: tuple
    algebra: TrigAlgebra
    to_variables: dict  # dummy -> the robot's joint variable, rate or acceleration


def joint_symbols(
    rows: Sequence[DHRow],
    variables: Sequence[Expr],
    rates: Sequence[Expr],
    accelerations: Sequence[Expr],
) -> JointSymbols:
    """Dummies for a chain whose joint variables, rates and accelerations are the given ones.

    The algebra's angles are the revolute dummies, then the symbols that occur only in the twists
    ``alpha`` (and in ``theta`` of prismatic rows); it writes its results in the given variables.
    """
    n = len(rows)
    q = tuple(Dummy(f"q_{i}") for i in range(1, n + 1))
    qd = tuple(Dummy(f"qd_{i}") for i in range(1, n + 1))
    qdd = tuple(Dummy(f"qdd_{i}") for i in range(1, n + 1))
    trig_symbols, other_symbols = set(), set()
    for row in rows:
        trig_symbols |= row.alpha.free_symbols
        other_symbols |= row.a.free_symbols
        if row.joint_type == "r":
            other_symbols |= row.d.free_symbols
        else:
            trig_symbols |= row.theta.free_symbols
    angles = [v for v, row in zip(q, rows) if row.joint_type == "r"]
    angles += sorted(trig_symbols - other_symbols, key=str)
    output = dict(zip(q + qd + qdd, (*variables, *rates, *accelerations)))
    return JointSymbols(q, qd, qdd, TrigAlgebra(angles, output), output)


class InertiaTerms:
    """``M(q)`` per link and in total, as :class:`TrigPoly` matrices in the dummies of ``symbols``.

    ``inertia`` is built by the composite-rigid-body algorithm (``M_li = S_l · I_c,i S_i``, the
    composite inertias of links ``i..n`` built once from the tip): every step multiplies a large
    polynomial by one row's small rotation or offset, never two large ones, so a 7-joint arm with
    dense inertias takes about a second. ``link_terms[i]`` (the contribution ``m Jvᵀ Jv + Jwᵀ I Jw``
    of link ``i + 1``, for its kinetic energy) is built on first use.
    """

    def __init__(
        self,
        rows: Sequence[DHRow],
        convention: str,
        symbols: JointSymbols,
        masses: Sequence[Expr],
        cm_positions: Sequence[Matrix],
        inertias: Sequence[Matrix],
        on_link: Callable[[], None] | None = None,
    ) -> None:
        self.joint_types = [row.joint_type for row in rows]
        self.q, self.qd = symbols.q, symbols.qd
        self.algebra = symbols.algebra
        to_poly = self.algebra.convert
        self._links = []
        for i, row in enumerate(rows):
            geometry = link_geometry(row, convention, self.q[i])
            self._links.append(
                _PolyLink(
                    [[to_poly(x) for x in geometry.rotation.row(r)] for r in range(3)],
                    [to_poly(x) for x in geometry.position],
                    [to_poly(x) for x in geometry.axis],
                    [to_poly(x) for x in geometry.axis_point],
                    to_poly(masses[i]),
                    [to_poly(x) for x in cm_positions[i]],
                    [[to_poly(x) for x in inertias[i].row(r)] for r in range(3)],
                )
            )
        self.inertia = self._composite_rigid_body_inertia(on_link)

    def _composite_rigid_body_inertia(
        self, on_link: Callable[[], None] | None
    ) -> list[list[TrigPoly]]:
        """``M`` by the composite-rigid-body algorithm, in the link frames.

        From the tip down, the composite of links ``i..n`` (mass, first moment ``m c`` and
        rotational inertia about the origin of {i}, axes of {i}) gains link ``i``; the force
        ``F = I_c S_i`` that a unit rate of joint ``i`` gives it yields ``M_ii = S_i · F``, and
        ``F`` carried down the chain to frame {l} yields ``M_li = S_l · F``; then the composite
        moves to frame {i-1}. Every step multiplies a large polynomial by one row's small rotation
        or offset, never two large ones. ``on_link`` is called after each link.
        """
        links, zero = self._links, self.algebra.constant(0)
        n = len(links)
        M = [[zero] * n for _ in range(n)]
        composite = (zero, [zero] * 3, [[zero] * 3 for _ in range(3)])
        for i in reversed(range(n)):
            composite = _plus(composite, _link_about_origin(links[i]))
            force, moment = self._unit_motion_force(i, composite)
            M[i][i] = self._joint_component(i, force, moment)
            for l in reversed(range(i)):
                child = links[l + 1]
                force = matrix_vector(child.rotation, force)
                moment = add(matrix_vector(child.rotation, moment), cross(child.position, force))
                M[l][i] = M[i][l] = self._joint_component(l, force, moment)
            if i > 0:
                composite = _moved(composite, links[i].rotation, links[i].position)
            if on_link is not None:
                on_link()
        return M

    def _unit_motion_force(self, i: int, composite: tuple) -> tuple[list, list]:
        """Force and moment about the origin of {i} (axes of {i}) of the composite body
        ``(m, h, I)`` moving with a unit rate of joint ``i``: for the spatial velocity
        ``(ω, v)`` of the origin, ``f = m v + ω × h`` and ``n = I ω + h × v``."""
        mass, first_moment, rotational = composite
        link = self._links[i]
        if self.joint_types[i] == "r":
            w, v = link.axis, cross(link.axis_point, link.axis)
            force = add([mass * x for x in v], cross(w, first_moment))
            moment = add(matrix_vector(rotational, w), cross(first_moment, v))
        else:
            force, moment = [mass * x for x in link.axis], cross(first_moment, link.axis)
        return force, moment

    def _joint_component(self, l: int, force: list, moment: list) -> TrigPoly:
        """``S_l · F``: the component along joint ``l`` of a force and a moment about the origin
        of {l} (axes of {l})."""
        link = self._links[l]
        if self.joint_types[l] == "r":
            return dot(link.axis, add(moment, cross(force, link.axis_point)))
        return dot(link.axis, force)

    @cached_property
    def link_terms(self) -> list[list[list[TrigPoly]]]:
        """Per link ``m Jvᵀ Jv + Jwᵀ I Jw`` from its CoM Jacobian in its own frame {i}."""
        n, terms = len(self._links), []
        frame_axes: list[tuple[list, list]] = []  # joint axes and points, in the current link frame
        for link in self._links:
            R, p = link.rotation, link.position
            frame_axes = [
                (transpose_vector(R, u), transpose_vector(R, [s_k - p_k for s_k, p_k in zip(s, p)]))
                for u, s in frame_axes
            ]
            frame_axes.append((link.axis, link.axis_point))
            terms.append(self._link_inertia(frame_axes, link.mass, link.cm, link.inertia, n))
        return terms

    def _link_inertia(self, frame_axes, mass: TrigPoly, cm: list, inertia: list, n: int) -> list:
        """``m Jvᵀ Jv + Jwᵀ I Jw`` for the CoM Jacobian of columns ``frame_axes`` (frame {i})."""
        zero = self.algebra.constant(0)
        linear, angular = [], []
        for (u, s), kind in zip(frame_axes, self.joint_types):
            if kind == "r":
                linear.append(cross(u, [c - x for c, x in zip(cm, s)]))
                angular.append(u)
            else:
                linear.append(u)
                angular.append(None)
        inertia_times = [None if w is None else matrix_vector(inertia, w) for w in angular]
        M = [[zero] * n for _ in range(n)]
        for j in range(len(frame_axes)):
            for k in range(j, len(frame_axes)):
                entry = mass * dot(linear[j], linear[k])
                if angular[j] is not None and angular[k] is not None:
                    entry = entry + dot(angular[j], inertia_times[k])
                M[j][k] = M[k][j] = entry
        return M

    def derivative(self, poly: TrigPoly, k: int) -> TrigPoly:
        """``∂ poly / ∂ q_k`` (0-based ``k``)."""
        if self.joint_types[k] == "r":
            return poly.diff_angle(self.algebra.angles.index(self.q[k]))
        return poly.diff_atom(self.algebra.atom_id(self.q[k]))

    def coriolis(self, on_row: Callable[[], None] | None = None) -> list[list[TrigPoly]]:
        """``C_ij = Σ_k c_ijk q̇_k`` with ``c_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)``.

        ``M`` is symmetric and ``c_ijk = c_ikj`` (bit for bit: the same sums in another order), so
        each derivative and each symbol is built once. The terms of ``c_ijk q̇_k`` for different
        ``k`` are distinct (another rate), so ``C_ij`` is their union. ``on_row``, if given, is
        called after each row (progress reporting).
        """
        n, algebra = len(self.q), self.algebra
        derivatives: dict[tuple[int, int, int], TrigPoly] = {}

        def dM(k: int, i: int, j: int) -> TrigPoly:
            key = (k, min(i, j), max(i, j))
            if key not in derivatives:
                derivatives[key] = self.derivative(self.inertia[i][j], k)
            return derivatives[key]

        christoffel: dict[tuple[int, int, int], TrigPoly] = {}
        rates = [algebra.atom(qd) for qd in self.qd]
        C = []
        for i in range(n):
            row = []
            for j in range(n):
                terms: dict = {}
                for k in range(n):
                    key = (i, min(j, k), max(j, k))
                    if key not in christoffel:
                        christoffel[key] = (dM(k, i, j) + dM(j, i, k) - dM(i, j, k)) * HALF
                    terms.update((christoffel[key] * rates[k]).terms)
                row.append(TrigPoly(algebra, terms))
            C.append(row)
            if on_row is not None:
                on_row()
        return C

    def kinetic_energy(self, M: Sequence[Sequence[TrigPoly]]) -> TrigPoly:
        """``½ q̇ᵀ M q̇`` for a matrix of polynomials ``M``."""
        rates = [self.algebra.atom(qd) for qd in self.qd]
        n = len(rates)
        energy = self.algebra.constant(0)
        for j in range(n):
            energy = energy + M[j][j] * rates[j] * rates[j] * HALF
            for k in range(j + 1, n):
                energy = energy + M[j][k] * rates[j] * rates[k]
        return energy


def _link_about_origin(link: _PolyLink) -> tuple:
    """``(m, h, I)`` of one link in its frame {i}: mass, first moment ``m c`` and rotational
    inertia about the origin, ``I_c + m (|c|² 1 − c cᵀ)`` (all nine entries of ``I_c`` used)."""
    mass, cm = link.mass, link.cm
    squared = dot(cm, cm)
    shift = [[(squared if r == s else 0) - cm[r] * cm[s] for s in range(3)] for r in range(3)]
    rotational = [[link.inertia[r][s] + mass * shift[r][s] for s in range(3)] for r in range(3)]
    return mass, [mass * x for x in cm], rotational


def _plus(a: tuple, b: tuple) -> tuple:
    """Two bodies ``(m, h, I)`` in the same frame as one."""
    return (
        a[0] + b[0],
        add(a[1], b[1]),
        [add(row_a, row_b) for row_a, row_b in zip(a[2], b[2])],
    )


def _moved(body: tuple, R: list, p: list) -> tuple:
    """A body ``(m, h, I)`` given in frame {i} in frame {i-1}, for the pose ``(R, p)`` of {i}
    in {i-1}: ``h' = R h + m p`` and, with ``h_R = R h``, ``I' = R I Rᵀ + (2 h_R·p + m |p|²) 1 −
    h_R pᵀ − p h_Rᵀ − m p pᵀ`` (the parallel-axis shift by ``p``)."""
    mass, first_moment, rotational = body
    turned = matrix_vector(R, first_moment)
    times_transpose = [[dot(rotational[a], R[s]) for s in range(3)] for a in range(3)]  # I Rᵀ
    moved = [
        [dot(R[r], [times_transpose[a][s] for a in range(3)]) for s in range(3)] for r in range(3)
    ]
    diagonal = dot(turned, p) * 2 + mass * dot(p, p)
    for r in range(3):
        for s in range(r, 3):
            shift = -(turned[r] * p[s]) - p[r] * turned[s] - mass * p[r] * p[s]
            if r == s:
                moved[r][r] = moved[r][r] + diagonal + shift
            else:
                moved[r][s], moved[s][r] = moved[r][s] + shift, moved[s][r] + shift
    return mass, add(turned, [mass * x for x in p]), moved
