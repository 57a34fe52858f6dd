"""Symbolic forward kinematics that comes out simplified without ``sympy.simplify``.

A chain is a sequence of elementary motions: rotations ``Rz``/``Rx``, translations ``Tz``/``Tx``
and general rigid transforms (base, tool). Consecutive rotations about the same axis are merged
before any matrix is multiplied (``Rz(q2) Rz(q3) = Rz(q2 + q3)``), so parallel joint axes give
``cos(q2 + q3)`` directly. A frame's position is the sum, over the translations before it, of
(rotation so far) x (translation), expanded into a sum of products.

Each product is expanded entry by entry, and a term whose float coefficient is below
:data:`~moro._symbolic.trig_polynomial.RELATIVE_TOLERANCE` (1e-14) times the largest numeric
coefficient of its entry is rounding noise and vanishes (exact coefficients always stay).

Conventions: standard DH row ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``; modified (Craig) DH row
``Rx(alpha) Tx(a) Rz(theta) Tz(d)``. Everything is expressed in the frame the chain starts in.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from sympy import Add, Expr, Float, ImmutableMatrix, Matrix, Mul, cos, expand_mul, eye, sin, zeros

from moro._model import dh_geometry
from moro._model.dh_geometry import Motion
from moro._model.dh_rows import DHRow
from moro._symbolic.trig_polynomial import RELATIVE_TOLERANCE

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}
FRAME = None  # marker in a motion sequence: a DH frame is reached here


def elementary_rotation(axis: str, angle: Expr, cos_sin: tuple | None = None) -> Matrix:
    """3x3 active rotation by ``angle`` about the coordinate axis ``"x"`` or ``"z"``.

    ``cos_sin`` replaces ``(cos(angle), sin(angle))`` when given (e.g. by symbols).
    """
    c, s = (cos(angle), sin(angle)) if cos_sin is None else cos_sin
    if axis == "x":
        return Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    return Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def expanded_entry(expression: Expr) -> Expr:
    """``expand_mul(expression)`` without the terms whose float coefficient is below
    RELATIVE_TOLERANCE times the entry's largest numeric coefficient (in absolute value)."""
    expression = expand_mul(expression)
    if not expression.is_Add or not expression.has(Float):
        return expression
    coefficients = [term.as_coeff_Mul()[0] for term in expression.args]
    scale = max(abs(c) for c in coefficients)
    cutoff = RELATIVE_TOLERANCE * scale
    kept = [
        term
        for term, c in zip(expression.args, coefficients)
        if not (c.is_Float and abs(c) < cutoff)
    ]
    return expression if len(kept) == len(coefficients) else Add(*kept)


def _expanded(matrix: Matrix) -> Matrix:
    """Distribute products over sums entrywise (no trigonometric expansion), rounding noise
    dropped (:func:`expanded_entry`)."""
    return matrix.applyfunc(expanded_entry)


def row_motions(row: DHRow, convention: str) -> tuple[Motion, ...]:
    """The four elementary motions of ``row`` in composition order (see ``dh_geometry``)."""
    return dh_geometry.row_motions(row.a, row.alpha, row.d, row.theta, row.joint_type, convention)


def inverse_motions(rows: Sequence[DHRow], convention: str) -> list[Motion]:
    """Motions of the inverse of the rows' product: reversed order, negated values."""
    motions = [m for row in rows for m in row_motions(row, convention)]
    return [Motion(m.kind, -m.value) for m in reversed(motions)]


class _RotationAccumulator:
    """Running product of rotations with same-axis runs merged into one angle."""

    def __init__(self, start: Matrix):
        self._committed = Matrix(start)
        self._axis: str | None = None
        self._angle = 0
        self._current: Matrix | None = self._committed

    def rotate(self, axis: str, angle) -> None:
        if angle.is_zero:
            return
        if axis != self._axis:
            self.commit()
            self._axis = axis
        self._angle = self._angle + angle
        self._current = None

    def apply(self, rotation: Matrix) -> None:
        self.commit()
        self._committed = _expanded(self._committed * rotation)
        self._current = self._committed

    def commit(self) -> None:
        if self._axis is not None:
            self._committed = self.matrix
            self._axis, self._angle = None, 0

    @property
    def matrix(self) -> Matrix:
        """The rotation so far, expanded (cached until the next rotation)."""
        if self._current is None:
            self._current = _expanded(
                self._committed * elementary_rotation(self._axis, self._angle)
            )
        return self._current


@dataclass(frozen=True)
class ChainKinematics:
    """Poses along a chain: frame poses, joint axes and joint-axis points, tool pose.

    ``frames[i]`` is ``(R, p)`` of frame {i} (frame 0 is the start of the chain);
    ``joint_axes[j]``/``joint_points[j]`` give the unit axis of joint j+1 and a point on it.
    """

    frames: tuple[tuple[Matrix, Matrix], ...]
    joint_axes: tuple[Matrix, ...]
    joint_points: tuple[Matrix, ...]
    tool: tuple[Matrix, Matrix]


def _walk(motions, base: Matrix):
    """Follow ``motions`` from the pose ``base`` and return the poses visited.

    ``motions`` holds :class:`Motion` values and :data:`FRAME` markers; returns (frame poses at
    the markers, joint axes, joint points, the final rotation accumulator and position).
    """
    rotation = _RotationAccumulator(base[:3, :3])
    position = Matrix(base[:3, 3])
    frames, joint_axes, joint_points = [], [], []
    for motion in motions:
        if motion is FRAME:
            frames.append((rotation.matrix, position))
            continue
        if motion.joint:
            joint_axes.append(rotation.matrix[:, 2])
            joint_points.append(position)
        kind, value = motion.kind, motion.value
        if kind[0] == "R":
            rotation.rotate(kind[1], value)
        elif not value.is_zero:
            column = rotation.matrix[:, _AXIS_INDEX[kind[1]]]
            position = (position + column * value).applyfunc(expanded_entry)
    return frames, joint_axes, joint_points, rotation, position


def chain_kinematics(
    rows: Sequence[DHRow],
    convention: str,
    base: Matrix | None = None,
    tool: Matrix | None = None,
) -> ChainKinematics:
    """Forward kinematics of ``rows`` after the 4x4 ``base``, ending with the 4x4 ``tool``."""
    motions: list = [FRAME]
    for row in rows:
        motions += [*row_motions(row, convention), FRAME]
    base = eye(4) if base is None else Matrix(base)
    frames, joint_axes, joint_points, rotation, position = _walk(motions, base)
    if tool is not None:
        tool = Matrix(tool)
        position = (position + rotation.matrix * tool[:3, 3]).applyfunc(expanded_entry)
        rotation.apply(tool[:3, :3])
    return ChainKinematics(
        tuple(frames), tuple(joint_axes), tuple(joint_points), (rotation.matrix, position)
    )


def inverse_chain_pose(rows: Sequence[DHRow], convention: str) -> tuple[Matrix, Matrix]:
    """``(R, p)`` of the inverse of the rows' product, built from the reversed motions."""
    *_, rotation, position = _walk(inverse_motions(rows, convention), eye(4))
    return rotation.matrix, position


def homogeneous(rotation: Matrix, position: Matrix) -> ImmutableMatrix:
    """Immutable 4x4 ``[R p; 0 0 0 1]``."""
    H = eye(4)
    H[:3, :3] = rotation
    H[:3, 3] = position
    return ImmutableMatrix(H)


def _factor_derivative(factor, variable):
    """d factor / d variable, short-cut for ``cos(u)``/``sin(u)`` with du/dvariable = 1."""
    if isinstance(factor, (cos, sin)) and factor.args[0].diff(variable) == 1:
        return -sin(factor.args[0]) if isinstance(factor, cos) else cos(factor.args[0])
    return factor.diff(variable)


def sum_of_products_derivative(expression: Expr, variable: Expr) -> Expr:
    """Derivative of an expanded sum of products, term by term and factor by factor.

    Equal to ``expression.diff(variable)`` but several times faster on the large expanded sums
    of forward kinematics, and it keeps merged angles (``d cos(q1 + q2)/dq1 = -sin(q1 + q2)``).
    """
    derivatives = {}
    terms = []
    for term in Add.make_args(expression):
        factors = Mul.make_args(term)
        for k, factor in enumerate(factors):
            if factor.has(variable):
                if factor not in derivatives:
                    derivatives[factor] = _factor_derivative(factor, variable)
                terms.append(Mul(*factors[:k], derivatives[factor], *factors[k + 1 :]))
    return Add(*terms)


def point_jacobian(
    position: Matrix,
    joint_axes: Sequence[Matrix],
    joint_types: Sequence[str],
    variables: Sequence[Expr],
    columns: int,
) -> Matrix:
    """6xn geometric Jacobian of a point at ``position`` moved by the first ``columns`` joints.

    Rows ``[vx, vy, vz, wx, wy, wz]`` in the chain's base axes. The linear rows are the partial
    derivatives of the (simplified) position, which equal ``z x (p - o)`` for revolute and ``z``
    for prismatic joints but keep merged angles such as ``sin(q1 + q2)``.
    """
    J = zeros(6, len(variables))
    for j in range(columns):
        J[:3, j] = position.applyfunc(lambda x, v=variables[j]: sum_of_products_derivative(x, v))
        if joint_types[j] == "r":
            J[3:, j] = joint_axes[j]
    return J
