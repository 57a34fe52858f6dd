"""Argument checks shared by the symbolic facade: indices, 3-vectors, transforms, limits.

Each check names the argument, what was given and what was expected in its message.
"""

from __future__ import annotations

import math

import numpy as np
from sympy import ImmutableMatrix, Matrix, eye

from moro._dh_rows import variable_candidates


def check_index(i, dof: int, kind: str) -> int:
    """A 1-based ``kind`` (``"link"``/``"joint"``) index in ``1..dof``."""
    if isinstance(i, bool) or not isinstance(i, int):
        raise TypeError(f"{kind} index must be an integer, got {type(i).__name__}")
    if not 1 <= i <= dof:
        raise IndexError(f"{kind} index {i} out of range: expected 1 to {dof}")
    return i


def three_vector(value, what: str) -> Matrix:
    """``value`` (list, tuple, (3,1) or (1,3) Matrix, 1-D array of 3) as a 3x1 column."""
    try:
        vector = Matrix(value)
    except Exception as error:  # SymPy raises several types for unconvertible input
        raise ValueError(f"{what} must have three components, got {value!r}") from error
    if vector.shape not in ((3, 1), (1, 3)):
        raise ValueError(f"{what} must have three components, got shape {vector.shape}")
    return vector.reshape(3, 1)


def homogeneous_transform(value, name: str, joint_variables=()) -> ImmutableMatrix:
    """``value`` as an immutable 4x4 rigid transform; ``None`` gives the identity.

    Numeric rotation blocks must be orthonormal with determinant +1 (to 1e-9); the last row must
    be ``[0, 0, 0, 1]``; the transform must not depend on joint variables.
    """
    if value is None:
        return ImmutableMatrix(eye(4))
    try:
        H = Matrix(value)
    except Exception as error:
        raise TypeError(f"{name} must be a 4x4 homogeneous transform, got {type(value).__name__}") from error
    if H.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 homogeneous transform, got shape {H.shape}")
    if not all((x - target).is_zero for x, target in zip(H[3, :], (0, 0, 0, 1))):
        raise ValueError(f"{name} must have the last row [0, 0, 0, 1], got {list(H[3, :])}")
    H[3, :] = Matrix([[0, 0, 0, 1]])
    if not H[:3, :3].free_symbols:
        R = H[:3, :3].evalf()
        error = max(abs(float(x)) for x in (R.T * R - eye(3)))
        if error > 1e-9 or abs(float(R.det()) - 1) > 1e-9:
            raise ValueError(f"{name} must have a rotation block in SO(3) (orthonormal, det +1), got {H[:3, :3].tolist()}")
    used = set().union(*(variable_candidates(x) for x in H)) & set(joint_variables)
    if used:
        raise ValueError(f"{name} must not depend on joint variables, got {sorted(map(str, used))}")
    return ImmutableMatrix(H)


def joint_limit_pairs(limits, dof: int) -> list[tuple]:
    """Validate ``dof`` pairs ``(lower, upper)``: numeric, finite, ``lower <= upper``.

    The original objects are returned (not converted), as a list of tuples.
    """
    try:
        pairs = list(limits)
    except TypeError as error:
        raise ValueError(f"joint limits must be a sequence of (lower, upper) pairs, got {limits!r}") from error
    if len(pairs) != dof:
        raise ValueError(f"joint limits must have one (lower, upper) pair per joint: DOF is {dof}, got {len(pairs)}")
    checked = []
    for k, pair in enumerate(pairs, start=1):
        if isinstance(pair, np.ndarray):
            pair = tuple(pair.tolist()) if pair.ndim == 1 else pair
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise ValueError(f"joint {k}: limits must be a 2-tuple (lower, upper), got {pair!r}")
        try:
            lower, upper = (float(x) for x in pair)
        except (TypeError, ValueError) as error:
            raise ValueError(f"joint {k}: limits must be numeric, got {pair!r}") from error
        if math.isnan(lower) or math.isnan(upper):
            raise ValueError(f"joint {k}: limits must not be NaN, got {pair!r}")
        if math.isinf(lower) or math.isinf(upper):
            raise ValueError(f"joint {k}: limits must not be infinite, got {pair!r}")
        if lower > upper:
            raise ValueError(f"joint {k}: limits must satisfy lower <= upper, got {pair!r}")
        checked.append(tuple(pair))
    return checked
