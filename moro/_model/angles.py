"""Float angles that are multiples of pi/12 up to rounding become exact: the one snapping rule.

A float angle within :data:`ANGLE_TOLERANCE` (1e-9 rad) of ``k·pi/12`` (``k`` an integer) is
replaced by the exact SymPy value ``k·pi/12`` (``pi/2``, ``-pi/4``, ``pi/6``, ...). The rule applies
where angles enter a robot: the twists ``alpha`` of every DH row, the constant ``theta`` offset of
revolute rows and ``theta`` of prismatic rows, the rotation blocks of ``base`` and ``tool`` (by
their roll-pitch-yaw angles) and the angles of an imported URDF. Lengths keep their floats, and
exact input is never touched. The symbolic and the numeric model are built from the snapped values,
so they agree with each other; they differ from the float input by at most the tolerance.

Why: ``cos(np.pi/2)`` is ``6.1e-17``, not 0, so a robot written with ``np.pi/2`` carries products
of such residues through every symbolic product (expressions 16 times larger, terms down to
1e-98), and URDF files print ``1.57079632679`` (4.9e-12 from ``pi/2``).
"""

from __future__ import annotations

import math

import numpy as np
from sympy import Expr, Float, ImmutableMatrix, Integer, Matrix, Rational, cos, expand, pi, sin

ANGLE_TOLERANCE = 1e-9  # rad: a float this close to a multiple of pi/12 is that multiple
GRID_DIVISIONS = 12  # the multiples of pi/12 (15 degrees) are the exact angles snapped to
_STEP = math.pi / GRID_DIVISIONS


def grid_multiple(x: float) -> int | None:
    """``k`` when ``|x - k·pi/12| <= ANGLE_TOLERANCE``, else ``None`` (``x`` in radians)."""
    k = round(x / _STEP)
    return k if abs(x - k * _STEP) <= ANGLE_TOLERANCE else None


def exact_angle(k: int) -> Expr:
    """The exact angle ``k·pi/12`` (``Integer(0)`` for ``k = 0``)."""
    return Rational(k, GRID_DIVISIONS) * pi if k else Integer(0)


def snapped_angle(value: Expr) -> Expr:
    """``value`` (rad), exact when it is a float within the tolerance of a multiple of pi/12.

    Parameters
    ----------
    value : Expr
        A SymPy expression. Only numbers holding a ``Float`` are snapped; exact numbers and
        expressions with symbols are returned as they are.

    Returns
    -------
    Expr
        ``k·pi/12`` exactly, or ``value`` unchanged.
    """
    if not (value.is_number and value.has(Float)):
        return value
    k = grid_multiple(float(value))
    return value if k is None else exact_angle(k)


def snapped_offset(entry: Expr, variable: Expr) -> Expr:
    """``variable + c`` with the constant offset ``c = entry - variable`` snapped (rad)."""
    offset = entry - variable
    snapped = snapped_angle(offset)
    return entry if snapped is offset else variable + snapped


def _roll_pitch_yaw(R: np.ndarray) -> tuple[float, float, float]:
    """``(roll, pitch, yaw)`` with ``R = Rz(yaw) Ry(pitch) Rx(roll)``; yaw 0 at gimbal lock."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if math.hypot(R[0, 0], R[1, 0]) < 1e-6:
        return math.atan2(-R[1, 2], R[1, 1]), pitch, 0.0
    return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])


def _exact_rotation(roll: Expr, pitch: Expr, yaw: Expr) -> Matrix:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` with exact entries (expanded)."""
    cr, sr, cp, sp, cy, sy = cos(roll), sin(roll), cos(pitch), sin(pitch), cos(yaw), sin(yaw)
    Rz = Matrix([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    Ry = Matrix([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rx = Matrix([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return (Rz * Ry * Rx).applyfunc(expand)


def snapped_transform(H: ImmutableMatrix) -> ImmutableMatrix:
    """A 4x4 transform whose float rotation has roll-pitch-yaw angles on the pi/12 grid, exact.

    Parameters
    ----------
    H : ImmutableMatrix, shape (4, 4)
        A checked homogeneous transform (rotation block in SO(3) to 1e-9).

    Returns
    -------
    ImmutableMatrix, shape (4, 4)
        ``H`` with its rotation block replaced by the exact ``Rz(yaw) Ry(pitch) Rx(roll)`` when
        the block is numeric, holds a ``Float``, and each of its angles (rad) is within the
        tolerance of a multiple of pi/12; else ``H``. The translation keeps its floats.
    """
    block = H[:3, :3]
    if block.free_symbols or not any(x.has(Float) for x in block):
        return H
    R = np.array(block.evalf().tolist(), dtype=float)
    multiples = [grid_multiple(angle) for angle in _roll_pitch_yaw(R)]
    if None in multiples:
        return H
    exact = _exact_rotation(*(exact_angle(k) for k in multiples))
    if np.abs(np.array(exact.evalf().tolist(), dtype=float) - R).max() > 4 * ANGLE_TOLERANCE:
        return H
    snapped = Matrix(H)
    snapped[:3, :3] = exact
    return ImmutableMatrix(snapped)
