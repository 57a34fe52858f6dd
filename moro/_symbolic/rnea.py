"""Symbolic recursive Newton-Euler inverse dynamics as a straight-line program.

``τ(q, q̇, q̈)`` of a serial chain by the classic two-pass recursion in the link frames {i}:
outwards the angular velocity and acceleration of each link, the acceleration of its origin and of
its centre of mass (gravity enters as the acceleration ``-g`` of the base); inwards the force and
moment each link receives from its parent, projected on the joint axis. Every non-trivial
intermediate quantity gets its own symbol, so the program has a bounded number of short lines per
joint (common subexpressions are shared by construction) instead of one expression that grows
exponentially with the number of joints. ``lambdify`` turns it into a NumPy function through its
``cse`` hook.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any, NamedTuple

from sympy import Expr, ImmutableMatrix, Matrix, Symbol, cos, lambdify, sin, sympify

from moro._model import checks
from moro._model.dh_rows import DHRow
from moro._symbolic.lagrangian import LinkGeometry, link_geometry
from moro._symbolic.vector_algebra import (
    add,
    cross,
    dot,
    matrix_vector,
    negated,
    scale,
    transpose_vector,
)
from moro.errors import InvalidValueError


class InverseDynamicsExpression(NamedTuple):
    """``τ = M(q) q̈ + C(q, q̇) q̇ + G(q)`` as a straight-line program (like ``sympy.cse`` output).

    ``subexpressions``: ``(symbol, expression)`` pairs in evaluation order, each using the joint
    variables, rates, accelerations, parameters and earlier symbols; ``tau``: n×1 Immutable column
    in terms of them.
    """

    subexpressions: tuple[tuple[Symbol, Expr], ...]
    tau: ImmutableMatrix

    def substituted(self) -> Matrix:
        """``tau`` with every subexpression substituted back (large for many joints)."""
        values: dict = {}
        for symbol, expression in self.subexpressions:
            values[symbol] = expression.xreplace(values)
        return Matrix(self.tau.xreplace(values))


class StraightLineProgram:
    """Collects ``symbol = expression`` lines; trivial expressions are kept inline.

    With ``shared=True`` an expression met again reuses the symbol of its first line (the
    programs of several Newton-Euler passes over one robot share their ``cos``/``sin`` and
    geometry lines).
    """

    def __init__(self, names, shared: bool = False):
        self._names = names
        self._known: dict | None = {} if shared else None
        self.lines: list[tuple[Symbol, Expr]] = []
        self._geometries: dict = {}

    def assign(self, expression):
        expression = sympify(expression)
        if expression.is_Atom or (
            expression.is_Mul
            and len(expression.args) == 2
            and expression.args[0] == -1
            and expression.args[1].is_Atom
        ):
            return expression
        if self._known is not None and expression in self._known:
            return self._known[expression]
        symbol = next(self._names)
        self.lines.append((symbol, expression))
        if self._known is not None:
            self._known[expression] = symbol
        return symbol

    def vector(self, values) -> list:
        return [self.assign(x) for x in values]

    def geometry(self, row: DHRow, convention: str, q: Expr) -> LinkGeometry:
        """The row's :class:`LinkGeometry` at joint value ``q``, ``cos``/``sin`` of a revolute
        row's ``theta`` as lines; built once per program."""
        key = (row, convention, q)
        if key not in self._geometries:
            trig = (None, None)
            if row.joint_type == "r":
                theta = row.theta.xreplace({row.variable: q})
                trig = (self.assign(cos(theta)), self.assign(sin(theta)))
            self._geometries[key] = link_geometry(row, convention, q, *trig)
        return self._geometries[key]


def _rotate(R: Matrix, v) -> list:
    return matrix_vector(R.tolist(), v)


def _rotate_back(R: Matrix, v) -> list:
    return transpose_vector(R.tolist(), v)


class _LinkState(NamedTuple):
    """What the inward pass needs of link ``i`` (frame {i}): its pose in {i-1}, joint axis and
    point, centre of mass, and the net force and moment (about the CoM) of its motion."""

    rotation: Matrix
    position: Matrix
    axis: list
    axis_point: list
    cm: list
    force: list
    moment: list


def inverse_dynamics_program(
    rows: Sequence[DHRow],
    convention: str,
    q: Sequence[Expr],
    qd: Sequence[Expr],
    qdd: Sequence[Expr],
    masses: Sequence[Expr],
    cm_positions: Sequence[Matrix],
    inertias: Sequence[Matrix],
    gravity: Matrix,
    names: Iterator[Symbol],
) -> InverseDynamicsExpression:
    """Straight-line RNEA for ``rows`` (standard or modified DH); ``q``, ``qd``, ``qdd`` are the
    symbols to use, ``gravity`` the 3x1 acceleration in {0}, ``names`` an iterator of fresh symbols.

    Moments are taken about each link's frame origin; the joint torque is the moment about the
    joint axis (revolute) or the force along it (prismatic).
    """
    program = StraightLineProgram(names)
    tau = newton_euler_torques(
        program, rows, convention, (q, qd, qdd), masses, cm_positions, inertias, gravity
    )
    return InverseDynamicsExpression(tuple(program.lines), ImmutableMatrix(tau))


def newton_euler_torques(
    program: StraightLineProgram,
    rows: Sequence[DHRow],
    convention: str,
    state: tuple[Sequence, Sequence, Sequence],
    masses: Sequence[Expr],
    cm_positions: Sequence[Matrix],
    inertias: Sequence[Matrix],
    gravity: Matrix,
) -> list:
    """The joint torques of one Newton-Euler pass at ``state = (q, qd, qdd)`` (symbols or
    numbers), its intermediate quantities written as lines of ``program``."""
    q, qd, qdd = state
    motion = ([0, 0, 0], [0, 0, 0], negated(gravity))  # w, dw/dt, origin acceleration in {i}
    links = []
    for i, row in enumerate(rows):
        link, motion = _outward_step(
            program, row, convention, (q[i], qd[i], qdd[i]), motion, masses[i],
            list(cm_positions[i]), inertias[i],
        )  # fmt: skip
        links.append(link)
    return _inward_pass(program, rows, links)


def _outward_step(program, row, convention, joint, parent, mass, cm, inertia):
    """Velocities and accelerations of link ``i`` from those of link ``i-1`` (in {i-1}), and the
    force and moment its motion needs; returns ``(_LinkState, (w, wd, acc))`` in {i}."""
    (q, qd, qdd), (w, wd, acc) = joint, parent
    revolute = row.joint_type == "r"
    geometry = program.geometry(row, convention, q)
    R, u, s = geometry.rotation, list(geometry.axis), list(geometry.axis_point)
    r = program.vector(geometry.offset)
    w_parent = program.vector(_rotate_back(R, w))
    wd_parent = program.vector(_rotate_back(R, wd))
    acc_locked = add(_rotate_back(R, acc), cross(wd_parent, r), cross(w_parent, cross(w_parent, r)))
    if revolute:
        w = program.vector(add(w_parent, scale(qd, u)))
        wd = add(wd_parent, scale(qdd, u), cross(w_parent, scale(qd, u)))
        lever = program.vector(cross(u, negated(s)))
        v_rel = program.vector(scale(qd, lever))
        a_rel = add(scale(qdd, lever), scale(qd, cross(u, v_rel)))
    else:
        w, wd = w_parent, wd_parent
        v_rel, a_rel = scale(qd, u), scale(qdd, u)
    wd = program.vector(wd)
    acc = program.vector(add(acc_locked, scale(2, cross(w_parent, v_rel)), a_rel))
    acc_cm = program.vector(add(acc, cross(wd, cm), cross(w, cross(w, cm))))
    force = program.vector(scale(mass, acc_cm))
    inertia_w = program.vector(_rotate(inertia, w))
    moment = program.vector(add(_rotate(inertia, wd), cross(w, inertia_w)))
    return _LinkState(R, geometry.position, u, s, cm, force, moment), (w, wd, acc)


def _inward_pass(program, rows, links: list[_LinkState]) -> list:
    """Joint torques from the tip inwards: each link passes its force and moment to its parent."""
    tau = [0] * len(rows)
    f_child = n_child = child_position = [0, 0, 0]
    for i in reversed(range(len(rows))):
        link = links[i]
        f = program.vector(add(link.force, f_child))
        n = program.vector(
            add(link.moment, n_child, cross(link.cm, link.force), cross(child_position, f_child))
        )
        if rows[i].joint_type == "r":
            tau[i] = dot(link.axis, add(n, negated(cross(link.axis_point, f))))
        else:
            tau[i] = dot(link.axis, f)
        f_child, n_child = (
            program.vector(_rotate(link.rotation, f)),
            program.vector(_rotate(link.rotation, n)),
        )
        child_position = list(link.position)
    return tau


def numpy_function(
    expression: InverseDynamicsExpression,
    q: Sequence[Expr],
    qd: Sequence[Expr],
    qdd: Sequence[Expr],
) -> Callable:
    """``tau(q, qd, qdd)`` as a NumPy function of three arrays of shape ``(n,)`` or ``(N, n)``.

    ``expression`` must contain no symbol other than ``q``, ``qd``, ``qdd`` and its own lines.
    """
    import numpy as np

    n = len(q)
    lines = list(expression.subexpressions)
    raw = lambdify(
        [list(q), list(qd), list(qdd)],
        list(expression.tau),
        modules="numpy",
        cse=lambda exprs: (lines, exprs),
    )

    def tau(q_values, qd_values, qdd_values):
        arrays = (q_values, qd_values, qdd_values)
        shape = getattr(q_values, "shape", ())
        if shape[-1:] != (n,) or len(shape) > 2 or not checks.is_plain_state(shape, *arrays):
            arrays = _checked_states(n, q_values, qd_values, qdd_values)
            shape = arrays[0].shape
        values = raw(*(a.T for a in arrays))
        columns = [np.broadcast_to(np.asarray(v, dtype=float), shape[:-1]) for v in values]
        return np.stack(columns, axis=-1)

    tau.__doc__ = f"Joint torques tau(q, qd, qdd) of this {n}-joint robot; arrays (n,) or (N, n)."
    return tau


def _checked_states(n: int, q: Any, qd: Any, qdd: Any) -> list:
    """``q``, ``qd``, ``qdd`` as float64 arrays of one shape ``(n,)`` or ``(N, n)``."""
    arrays = [checks.state(value, name, n) for name, value in (("q", q), ("qd", qd), ("qdd", qdd))]
    shapes = [a.shape for a in arrays]
    if len(set(shapes)) != 1:
        raise InvalidValueError(
            "q, qd, qdd",
            shapes,
            "identical shapes",
            f"q, qd and qdd must have identical shapes, got {shapes}",
        )
    return arrays
