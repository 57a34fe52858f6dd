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

from collections.abc import Callable
from typing import NamedTuple

from sympy import Expr, ImmutableMatrix, Matrix, Symbol, cos, lambdify, sin, sympify

from moro._symbolic.lagrangian import link_geometry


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


class _Program:
    """Collects ``symbol = expression`` lines; trivial expressions are kept inline."""

    def __init__(self, names):
        self._names = names
        self.lines: list[tuple[Symbol, Expr]] = []

    def assign(self, expression):
        expression = sympify(expression)
        if expression.is_Atom or (
            expression.is_Mul
            and len(expression.args) == 2
            and expression.args[0] == -1
            and expression.args[1].is_Atom
        ):
            return expression
        symbol = next(self._names)
        self.lines.append((symbol, expression))
        return symbol

    def vector(self, values) -> list:
        return [self.assign(x) for x in values]


def _cross(a, b) -> list:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _add(*vectors) -> list:
    return [sum(components) for components in zip(*vectors)]


def _scale(factor, vector) -> list:
    return [factor * x for x in vector]


def _rotate(R: Matrix, v) -> list:
    return [_dot(R.row(r), v) for r in range(3)]


def _rotate_back(R: Matrix, v) -> list:
    return [_dot(R.col(c), v) for c in range(3)]


def inverse_dynamics_program(
    rows, convention: str, q, qd, qdd, masses, cm_positions, inertias, gravity, names
) -> InverseDynamicsExpression:
    """Straight-line RNEA for ``rows`` (standard or modified DH); ``q``, ``qd``, ``qdd`` are the
    symbols to use, ``gravity`` the 3x1 acceleration in {0}, ``names`` an iterator of fresh symbols.

    Moments are taken about each link's frame origin; the joint torque is the moment about the
    joint axis (revolute) or the force along it (prismatic).
    """
    program = _Program(names)
    w, wd, acc = [0, 0, 0], [0, 0, 0], [-x for x in gravity]
    links = []
    for i, row in enumerate(rows):
        theta = row.theta.xreplace({row.variable: q[i]})
        trig = (
            (program.assign(cos(theta)), program.assign(sin(theta)))
            if row.joint_type == "r"
            else (None, None)
        )
        geometry = link_geometry(row, convention, q[i], *trig)
        R, u, s = geometry.rotation, list(geometry.axis), list(geometry.axis_point)
        r = program.vector(geometry.offset)
        w_parent = program.vector(_rotate_back(R, w))
        wd_parent = program.vector(_rotate_back(R, wd))
        acc_locked = _add(
            _rotate_back(R, acc), _cross(wd_parent, r), _cross(w_parent, _cross(w_parent, r))
        )
        if row.joint_type == "r":
            w = program.vector(_add(w_parent, _scale(qd[i], u)))
            wd = _add(wd_parent, _scale(qdd[i], u), _cross(w_parent, _scale(qd[i], u)))
            lever = program.vector(_cross(u, [-x for x in s]))
            v_rel = program.vector(_scale(qd[i], lever))
            a_rel = _add(_scale(qdd[i], lever), _scale(qd[i], _cross(u, v_rel)))
        else:
            w, wd = w_parent, wd_parent
            v_rel = _scale(qd[i], u)
            a_rel = _scale(qdd[i], u)
        wd = program.vector(wd)
        acc = program.vector(_add(acc_locked, _scale(2, _cross(w_parent, v_rel)), a_rel))
        cm, inertia = list(cm_positions[i]), inertias[i]
        acc_cm = program.vector(_add(acc, _cross(wd, cm), _cross(w, _cross(w, cm))))
        force = program.vector(_scale(masses[i], acc_cm))
        inertia_w = program.vector(_rotate(inertia, w))
        moment = program.vector(_add(_rotate(inertia, wd), _cross(w, inertia_w)))
        links.append((R, geometry.position, u, s, cm, force, moment))
    tau = [0] * len(rows)
    f_child = n_child = [0, 0, 0]
    child_position = [0, 0, 0]
    for i in reversed(range(len(rows))):
        R, position, u, s, cm, force, moment = links[i]
        f = program.vector(_add(force, f_child))
        n = program.vector(
            _add(moment, n_child, _cross(cm, force), _cross(child_position, f_child))
        )
        tau[i] = (
            _dot(u, _add(n, [-x for x in _cross(s, f)]))
            if rows[i].joint_type == "r"
            else _dot(u, f)
        )
        f_child, n_child = program.vector(_rotate(R, f)), program.vector(_rotate(R, n))
        child_position = list(position)
    return InverseDynamicsExpression(tuple(program.lines), ImmutableMatrix(tau))


def numpy_function(expression: InverseDynamicsExpression, q, qd, qdd) -> Callable:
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
        arrays = []
        for name, value in (("q", q_values), ("qd", qd_values), ("qdd", qdd_values)):
            array = np.asarray(value, dtype=float)
            if array.ndim not in (1, 2) or array.shape[-1] != n:
                raise ValueError(f"{name} has shape {array.shape}, expected ({n},) or (N, {n})")
            arrays.append(array)
        if len({a.shape for a in arrays}) != 1:
            raise ValueError(
                f"q, qd and qdd must have identical shapes, got {[a.shape for a in arrays]}"
            )
        shape = arrays[0].shape
        values = raw(*(a.T for a in arrays))
        columns = [np.broadcast_to(np.asarray(v, dtype=float), shape[:-1]) for v in values]
        return np.stack(columns, axis=-1)

    tau.__doc__ = f"Joint torques tau(q, qd, qdd) of this {n}-joint robot; arrays (n,) or (N, n)."
    return tau
