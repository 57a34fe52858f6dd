"""Symbolic dynamic regressor ``Y(q, q̇, q̈)`` of a serial chain, with ``τ = Y π``.

``π`` stacks per link ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (Pinocchio's
``dynamicParameters`` order): the mass, the first moment ``m c`` of the centre of mass ``c`` in
frame {i}, and the inertia about the origin of the DH link frame {i} in its axes
(``I_o = I_c + m (cᵀc 1 − c cᵀ)``, ``I_c`` about the centre of mass); then per joint
``[Ia, Fv, Fc]`` (armature, viscous and Coulomb friction): ``10 n + 3 n`` columns in all.

The rigid-body columns come from a Newton-Euler pass that is linear in ``π``: outwards the
angular velocity ``ω``, acceleration ``ω̇`` and origin acceleration ``a`` (gravity as ``−g`` at
the base) of each link in its frame; the wrench about the origin of {i} is
``f = m a + ω̇ × h + ω × (ω × h)``, ``n = I_o ω̇ + ω × (I_o ω) + h × a``, and joint j's torque
from link i >= j is ``u_j · n + (s_j × u_j) · f`` (revolute; ``u_j · f`` prismatic), with joint
j's axis ``u_j`` and a point ``s_j`` on it expressed in {i}. It is built as a straight-line
program, like the symbolic RNEA of :mod:`moro._symbolic.rnea`: every non-trivial intermediate
quantity is a line of its own, so the program stays small where the expanded entries of a 6R
regressor run to megabytes.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import NamedTuple

from sympy import Expr, ImmutableMatrix, Matrix, Symbol, cos, eye, sign, sin

from moro._model.dh_rows import DHRow
from moro._model.dynamic_parameters import INERTIA_ENTRIES
from moro._symbolic.lagrangian import link_geometry
from moro._symbolic.rnea import StraightLineProgram
from moro._symbolic.vector_algebra import add, cross, dot, negated, scale, transpose_vector

LINK_PARAMETER_NAMES = ("m", "MX", "MY", "MZ", "XX", "XY", "YY", "XZ", "YZ", "ZZ")
JOINT_PARAMETER_NAMES = ("Ia", "Fv", "Fc")


def parameter_symbols(dof: int) -> list[Symbol]:
    """Real symbols of the ``13 dof`` standard parameters, in the layout of the regressor.

    Per link ``m_i, MX_i, MY_i, MZ_i, XX_i, XY_i, YY_i, XZ_i, YZ_i, ZZ_i`` (Khalil's names;
    ``m_i`` is the symbol ``robot.masses = None`` generates), then per joint ``Ia_i, Fv_i,
    Fc_i`` (those ``robot.armature = None`` etc. generate).
    """
    indices = range(1, dof + 1)
    links = [Symbol(f"{name}_{i}", real=True) for i in indices for name in LINK_PARAMETER_NAMES]
    joints = [Symbol(f"{name}_{i}", real=True) for i in indices for name in JOINT_PARAMETER_NAMES]
    return links + joints


def link_parameters(mass: Expr, cm: Matrix, inertia_about_cm: Matrix) -> list[Expr]:
    """The 10 parameters of one link about its frame origin, from mass, CoM and ``I_c``.

    Parameters
    ----------
    mass : Expr
        kg.
    cm : Matrix, shape (3, 1)
        Centre of mass in the link frame, m.
    inertia_about_cm : Matrix, shape (3, 3)
        Inertia about the centre of mass, link axes, kg m^2.

    Returns
    -------
    list of Expr
        ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` with ``I`` about the origin.
    """
    c = Matrix(cm)
    about_origin = Matrix(inertia_about_cm) + mass * ((c.T * c)[0] * eye(3) - c * c.T)
    return [mass, *(mass * x for x in c), *(about_origin[r, k] for r, k in INERTIA_ENTRIES)]


def _unit_inertia_times(entry: tuple[int, int], v: Sequence) -> list:
    """``E v`` for the symmetric unit matrix ``E`` of the inertia entry ``(a, b)``."""
    a, b = entry
    result = [0, 0, 0]
    result[a] = v[b]
    if a != b:
        result[b] = v[a]
    return result


class DynamicRegressorExpression(NamedTuple):
    """``Y(q, q̇, q̈)`` as a straight-line program (like ``sympy.cse`` output).

    ``subexpressions``: ``(symbol, expression)`` pairs in evaluation order; ``Y``: the ``n x p``
    regressor in terms of them (``p = 13 n`` for the full regressor, fewer for a reduced one).
    """

    subexpressions: tuple[tuple[Symbol, Expr], ...]
    Y: ImmutableMatrix

    def substituted(self) -> Matrix:
        """``Y`` with every subexpression substituted back (large for many joints)."""
        values: dict = {}
        for symbol, expression in self.subexpressions:
            values[symbol] = expression.xreplace(values)
        return Matrix(self.Y.xreplace(values))

    def columns(self, indices: Sequence[int]) -> DynamicRegressorExpression:
        """The program of the columns ``indices`` of ``Y`` (0-based), same subexpressions."""
        return DynamicRegressorExpression(
            self.subexpressions, ImmutableMatrix(self.Y.extract(list(range(self.Y.rows)), indices))
        )


def rigid_body_regressor(
    rows: Sequence[DHRow],
    convention: str,
    joints: tuple[Sequence[Expr], Sequence[Expr], Sequence[Expr]],
    gravity: Matrix,
    names: Iterator[Symbol],
) -> DynamicRegressorExpression:
    """The ``n x 10 n`` rigid-body regressor as a straight-line program.

    Parameters
    ----------
    rows : sequence of DHRow
        The chain, base first.
    convention : str
        ``"standard"`` or ``"modified"`` DH.
    joints : (q, qd, qdd)
        The symbols of the joint variables, rates and accelerations.
    gravity : Matrix, shape (3, 1)
        Gravitational acceleration in frame {0}, m/s^2.
    names : iterator of Symbol
        Fresh symbols for the program's lines.

    Returns
    -------
    DynamicRegressorExpression
        Row j, column ``10 i + k``: the torque of joint j per unit parameter k of link i.
    """
    program, n = StraightLineProgram(names), len(rows)
    Y = [[0] * (10 * n) for _ in range(n)]
    motion = ([0, 0, 0], [0, 0, 0], negated(gravity))  # w, dw/dt, origin acceleration in {i}
    screws: list[tuple[list, list | None]] = []  # per joint so far: axis u, moment s x u in {i}
    for i, row in enumerate(rows):
        q, qd, qdd = (values[i] for values in joints)
        theta = row.theta.xreplace({row.variable: q})
        revolute = row.joint_type == "r"
        trig = (program.assign(cos(theta)), program.assign(sin(theta))) if revolute else ()
        geometry = link_geometry(row, convention, q, *trig)
        R, p = geometry.rotation.tolist(), list(geometry.position)
        u, s = list(geometry.axis), list(geometry.axis_point)
        motion = _link_motion(program, row.joint_type, geometry, motion, qd, qdd)
        screws = [_screw_in_child(program, R, p, screw) for screw in screws]
        screws.append((u, program.vector(cross(s, u)) if revolute else None))
        for k, (f, moment) in enumerate(_link_wrenches(program, *motion)):
            for j, (axis, axis_moment) in enumerate(screws):
                if axis_moment is None:  # prismatic joint j: the force along its axis
                    Y[j][10 * i + k] = dot(axis, f)
                else:
                    Y[j][10 * i + k] = dot(axis, moment) + dot(axis_moment, f)
    return DynamicRegressorExpression(tuple(program.lines), ImmutableMatrix(Y))


def _link_wrenches(program, w: list, wd: list, acc: list) -> list[tuple[list, list]]:
    """Force and moment about the link frame origin per unit parameter (10 columns)."""
    wrenches = [(acc, [0, 0, 0])]
    for e in ([1, 0, 0], [0, 1, 0], [0, 0, 1]):
        force = program.vector(add(cross(wd, e), cross(w, cross(w, e))))
        wrenches.append((force, cross(e, acc)))
    for entry in INERTIA_ENTRIES:
        moment = add(_unit_inertia_times(entry, wd), cross(w, _unit_inertia_times(entry, w)))
        wrenches.append(([0, 0, 0], program.vector(moment)))
    return wrenches


def _screw_in_child(program, R: list, p: list, screw: tuple[list, list | None]) -> tuple:
    """A joint's axis and moment ``s x u`` moved from frame {i-1} into {i} (pose ``R, p``)."""
    u, moment = screw
    u_child = program.vector(transpose_vector(R, u))
    if moment is None:
        return u_child, None
    # about the new origin: s' x u' = R^T ((s - p) x u) = R^T (s x u - p x u)
    return u_child, program.vector(transpose_vector(R, add(moment, negated(cross(p, u)))))


def _link_motion(program, kind: str, geometry, parent, qd, qdd) -> tuple[list, list, list]:
    """``ω``, ``ω̇`` and the origin acceleration of link i in {i} from those of link i-1."""
    (w, wd, acc), R = parent, geometry.rotation.tolist()
    u, s, r = list(geometry.axis), list(geometry.axis_point), program.vector(geometry.offset)
    w_parent = program.vector(transpose_vector(R, w))
    wd_parent = program.vector(transpose_vector(R, wd))
    acc_locked = add(
        transpose_vector(R, acc), cross(wd_parent, r), cross(w_parent, cross(w_parent, r))
    )
    if kind == "r":
        w = program.vector(add(w_parent, scale(qd, u)))
        wd = add(wd_parent, scale(qdd, u), cross(w_parent, scale(qd, u)))
        lever = program.vector(cross(u, negated(s)))  # origin velocity per unit joint rate
        v_rel = program.vector(scale(qd, lever))
        a_rel = add(scale(qdd, lever), scale(qd, cross(u, v_rel)))
    else:
        w, wd = w_parent, wd_parent
        v_rel, a_rel = scale(qd, u), scale(qdd, u)
    acc = program.vector(add(acc_locked, scale(2, cross(w_parent, v_rel)), a_rel))
    return w, program.vector(wd), acc


def joint_columns(rates: Sequence[Expr], accelerations: Sequence[Expr]) -> Matrix:
    """The ``n x 3 n`` armature and friction columns: joint j's ``[q̈_j, q̇_j, sign(q̇_j)]``."""
    n = len(rates)
    columns = Matrix.zeros(n, 3 * n)
    for j, (rate, acceleration) in enumerate(zip(rates, accelerations)):
        columns[j, 3 * j : 3 * j + 3] = Matrix([[acceleration, rate, sign(rate)]])
    return columns
