"""Straight-line programs of a robot's kinematic and dynamic functions, ready to print as code.

Each requested function (``T``, ``J``, ``M``, ``C``, ``G``, ``rnea``, ``regressor``) becomes a
:class:`Program`: its arguments (``q``, ``qd``, ``qdd``, arrays of the joint values in row
order), a list of temporaries ``x_k = expression`` in evaluation order and the entries of its
result in row-major order. The expressions are the robot's own symbolic ones (``robot.T``,
``robot.J``, ``robot.inertia_matrix()``, ``robot.coriolis_matrix()``, ``robot.gravity_vector()``,
``robot.inverse_dynamics_expression()``, ``robot.dynamic_regressor()``), with the joint variables
``q_i(t)`` and their first and second time derivatives replaced by plain symbols ``q<i>``,
``qd<i>``, ``qdd<i>``, every other symbol replaced by its number from ``parameters`` (numbers are
baked in, as ``robot.numeric(parameters)`` does), common subexpressions shared by
``sympy.cse`` (the RNEA and the regressor already are straight-line programs: their lines are
kept, trivial ones folded in and unused ones dropped) and every number that is not an integer, a
rational or a float (``pi``, ``sqrt(2)``) evaluated to a float.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from sympy import Derivative, Expr, Symbol, cse, numbered_symbols, sympify

from moro._model.dh_rows import variable_candidates
from moro._model.parameters import NumericSubstitution
from moro.abc import t
from moro.errors import InvalidValueError

__all__ = ["FUNCTIONS", "Program", "robot_programs"]

FUNCTIONS = ("T", "J", "M", "C", "G", "rnea", "regressor")
DIGITS = 17  # significant digits of every number in the generated code: a double round-trips

_ARGUMENTS = {
    "T": ("q",),
    "J": ("q",),
    "M": ("q",),
    "C": ("q", "qd"),
    "G": ("q",),
    "rnea": ("q", "qd", "qdd"),
    "regressor": ("q", "qd", "qdd"),
}
_VECTORS = ("G", "rnea")  # results of shape (dof,); the others are matrices
_NEEDS_RATES = ("C", "rnea", "regressor")  # functions of the joint rates: need q_i(t)


@dataclass(frozen=True)
class Program:
    """One generated function: ``name(*arguments)`` computes ``lines`` then ``outputs``.

    ``shape`` is the result's shape for one state (``(4, 4)``, ``(6, dof)``, ``(dof,)``);
    ``outputs`` its entries in row-major order; ``lines`` the ``(symbol, expression)``
    temporaries in evaluation order; ``inputs`` maps each argument name to its symbols (one per
    joint); ``summary`` is one sentence for the generated docstring or comment.
    """

    name: str
    arguments: tuple[str, ...]
    shape: tuple[int, ...]
    lines: tuple[tuple[Symbol, Expr], ...]
    outputs: tuple[Expr, ...]
    inputs: dict
    summary: str


def joint_symbols(dof: int) -> dict[str, list[Symbol]]:
    """The plain real symbols ``q1..qn``, ``qd1..qdn``, ``qdd1..qddn`` of the generated code."""
    return {
        name: [Symbol(f"{name}{i}", real=True) for i in range(1, dof + 1)]
        for name in ("q", "qd", "qdd")
    }


def _summaries(dof: int) -> dict[str, str]:
    return {
        "T": "Pose of the tool frame in the world frame (base and tool included), 4x4.",
        "J": (
            f"Geometric Jacobian of the tool frame origin, 6x{dof}, rows [vx, vy, vz, wx, wy, "
            "wz], world axes."
        ),
        "M": f"Joint-space inertia matrix M(q), {dof}x{dof}, symmetric.",
        "C": f"Coriolis and centrifugal matrix C(q, qd), {dof}x{dof} (Christoffel symbols of M).",
        "G": f"Gravity torques G(q), {dof} entries (N m for revolute, N for prismatic joints).",
        "rnea": (
            f"Inverse dynamics tau = M(q) qdd + C(q, qd) qd + G(q) + Fv qd + Fc sign(qd), {dof} "
            "entries (symbolic recursive Newton-Euler; M with the joints' armature)."
        ),
        "regressor": ("Dynamic regressor Y(q, qd, qdd), tau = Y p (see robot.dynamic_regressor)."),
    }


def robot_programs(robot: Any, names: Sequence[str], parameters: Any) -> list[Program]:
    """The :class:`Program` of each function in ``names`` (checked, distinct) for ``robot``.

    ``parameters`` is the user's mapping (checked here); joint variables among its keys are
    ignored. Raises :class:`~moro.errors.MissingParameterError` naming every symbol left without
    a value, an ``InvalidValueError`` (argument ``functions``) for a rate-dependent function of a
    robot whose joint variables are not functions of ``t``, and the robot's own errors for
    dynamic parameters that are not defined.
    """
    _check_time_dependent(robot, names)
    substitution = NumericSubstitution(parameters)
    joints = set(robot.qs)
    values = {k: v for k, v in substitution.values.items() if k not in joints}
    expressions = [(name, *_expressions(robot, name)) for name in names]
    for _, lines, outputs, _ in expressions:
        substitution.missing |= _unresolved(lines, outputs, values, joints)
    substitution.raise_if_missing()
    symbols = joint_symbols(robot.dof)
    replacements = {**values, **_joint_replacements(robot.qs, symbols)}
    summaries = _summaries(robot.dof)
    return [
        _program(name, lines, outputs, shape, replacements, symbols, summaries[name])
        for name, lines, outputs, shape in expressions
    ]


def _unresolved(lines: list, outputs: list, values: dict, joints: set) -> set:
    """The symbols of ``lines`` and ``outputs`` that one substitution of ``values`` leaves
    without a number (joint variables and the lines' own symbols aside)."""
    temporaries = {symbol for symbol, _ in lines}
    expressions = [*outputs, *(expression for _, expression in lines)]
    candidates = set().union(*(variable_candidates(sympify(e)) for e in expressions))
    candidates -= joints | temporaries
    unresolved = {symbol for symbol in candidates if symbol not in values}
    for symbol in candidates & values.keys():
        unresolved |= variable_candidates(values[symbol]) - joints
    return unresolved


def _program(
    name: str,
    lines: list,
    outputs: list,
    shape: tuple,
    replacements: dict,
    symbols: dict,
    summary: str,
) -> Program:
    """The :class:`Program` of function ``name``: ``replacements`` (the joint symbols and the
    parameters' numbers) substituted, common subexpressions shared (``sympy.cse``, or the robot's
    own straight-line program with its trivial lines folded), numbers evaluated."""
    lines = [(s, e.xreplace(replacements)) for s, e in lines]
    outputs = [sympify(e).xreplace(replacements) for e in outputs]
    if lines:
        lines, outputs = _shared(lines, outputs)
    else:  # cse would look inside the derivatives of q_i(t): it runs on the plain symbols
        lines, outputs = cse(outputs, numbered_symbols("x", real=True), order="none")
    arguments = _ARGUMENTS[name]
    return Program(
        name,
        arguments,
        shape,
        tuple((s, _numbers_evaluated(e)) for s, e in lines),
        tuple(_numbers_evaluated(e) for e in outputs),
        {argument: symbols[argument] for argument in arguments},
        summary,
    )


def _check_time_dependent(robot: Any, names: Sequence[str]) -> None:
    """Refuse ``C``, ``rnea`` and ``regressor`` when a joint variable is not a function of t."""
    static = [str(q) for q in robot.qs if q.diff(t) == 0]
    needs_rates = [name for name in names if name in _NEEDS_RATES]
    if static and needs_rates:
        raise InvalidValueError(
            "functions",
            tuple(names),
            "time-dependent joint variables for " + ", ".join(needs_rates),
            f"functions {', '.join(needs_rates)} depend on the joint rates, but the joint "
            f"variables {', '.join(static)} are not functions of t (their rates would be 0); "
            "build the robot with moro.abc.q1.. or sympy.physics.vector.dynamicsymbols",
        )


def _joint_replacements(qs: Sequence[Expr], symbols: dict) -> dict:
    """``q_i(t)``, ``q̇_i`` and ``q̈_i`` -> ``q<i>``, ``qd<i>``, ``qdd<i>`` (for ``xreplace``,
    which matches a derivative before the function inside it)."""
    mapping: dict = {}
    for q, plain, rate, acceleration in zip(qs, symbols["q"], symbols["qd"], symbols["qdd"]):
        if q.diff(t) != 0:
            mapping[Derivative(q, (t, 2))] = acceleration
            mapping[Derivative(q, t)] = rate
        mapping[q] = plain
    return mapping


def _expressions(robot: Any, name: str) -> tuple[list, list, tuple[int, ...]]:
    """``(lines, row-major outputs, shape)`` of function ``name`` from the robot's symbolic
    model; ``lines`` is empty unless the model is itself a straight-line program (the RNEA, the
    regressor)."""
    if name == "rnea":
        program = robot.inverse_dynamics_expression()
        return list(program.subexpressions), list(program.tau), (robot.dof,)
    if name == "regressor":
        program = robot.dynamic_regressor()
        return list(program.subexpressions), list(program.Y), tuple(program.Y.shape)
    builders: dict[str, Callable] = {
        "T": lambda: robot.T,
        "J": lambda: robot.J,
        "M": lambda: robot.inertia_matrix(),
        "C": lambda: robot.coriolis_matrix(),
        "G": lambda: robot.gravity_vector(),
    }
    matrix = builders[name]()
    shape = (robot.dof,) if name in _VECTORS else tuple(matrix.shape)
    return [], list(matrix), shape


def _shared(lines: list, outputs: list) -> tuple[list, list]:
    """A straight-line program with atoms (and ``number * atom``) folded into their uses, the lines
    no output needs dropped and the others renamed ``x0, x1, ...``."""
    folded: dict = {}
    kept = []
    for symbol, expression in lines:
        expression = expression.xreplace(folded)
        if _is_trivial(expression):
            folded[symbol] = expression
        else:
            kept.append((symbol, expression))
    outputs = [e.xreplace(folded) for e in outputs]
    needed = set().union(*(e.free_symbols for e in outputs))
    used = []
    for symbol, expression in reversed(kept):
        if symbol in needed:
            used.append((symbol, expression))
            needed |= expression.free_symbols
    names = numbered_symbols("x", real=True)
    renaming = {symbol: next(names) for symbol, _ in reversed(used)}
    lines = [(renaming[s], e.xreplace(renaming)) for s, e in reversed(used)]
    return lines, [e.xreplace(renaming) for e in outputs]


def _is_trivial(expression: Expr) -> bool:
    return expression.is_Atom or (
        expression.is_Mul
        and len(expression.args) == 2
        and expression.args[0].is_Number
        and expression.args[1].is_Atom
    )


def _numbers_evaluated(expression: Expr) -> Expr:
    """``expression`` with each number that is not a plain integer, rational or float (``pi``,
    ``sqrt(2)``, ``cos(1)``) evaluated to a float of :data:`DIGITS` digits."""
    if expression.is_Number or not expression.args:
        return expression
    if expression.is_number:
        return expression.evalf(DIGITS)
    arguments = [_numbers_evaluated(argument) for argument in expression.args]
    if all(new is old for new, old in zip(arguments, expression.args)):
        return expression
    return expression.func(*arguments)
