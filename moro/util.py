"""Small helpers: printing, angle units, predicates, conversions from SymPy to NumPy.

The predicates ``ishtm``, ``is_SE3``, ``isrot`` and ``is_SO3`` are deprecated in favour of
``moro.transformations.is_homogeneous_transform`` and ``moro.transformations.is_rotation_matrix``;
they warn and always return a strict ``bool`` (an undecidable symbolic answer becomes False).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import sympy
from sympy import Basic, Matrix, MatrixBase, eye, pi

from moro._model.checks import real_expression, three_vector
from moro._symbolic.zero_test import zero_state
from moro.errors import InvalidValueError
from moro.transformations import is_homogeneous_transform, is_rotation_matrix

__all__ = [
    "deg2rad", "is_SE3", "is_SO3", "is_position_vector", "ishtm", "isorthonormal", "isrot",
    "issympyobject", "pprint", "rad2deg", "sympy2float", "sympy_matrix_to_numpy_float",
    "vector_in_hcoords",
]  # fmt: skip

_ORTHONORMAL_TOL = 1e-9


def pprint(*args: Any, **kwargs: Any) -> None:
    """Pretty-print with ``sympy.pprint`` (same arguments).

    Parameters
    ----------
    *args, **kwargs
        As for ``sympy.pprint``.

    Returns
    -------
    None

    Raises
    ------
    Nothing of its own.
    """
    sympy.pprint(*args, **kwargs)


def deg2rad(theta: Any, evalf: bool = True) -> Any:
    """``theta * pi / 180``: a SymPy ``Float`` when ``evalf`` is true, exact otherwise.

    Parameters
    ----------
    theta : scalar
        Angle in degrees.
    evalf : bool
        Evaluate to a ``Float``.

    Returns
    -------
    Expr

    Raises
    ------
    InvalidTypeError, InvalidValueError
        When ``theta`` is not a finite real scalar (a number or a real SymPy expression).
    """
    radians = real_expression(theta, "theta") * pi / 180
    return radians.evalf() if evalf else radians


def rad2deg(theta: Any, evalf: bool = True) -> Any:
    """``theta * 180 / pi``: a SymPy ``Float`` when ``evalf`` is true, exact otherwise.

    Parameters
    ----------
    theta : scalar
        Angle in radians.
    evalf : bool
        Evaluate to a ``Float``.

    Returns
    -------
    Expr

    Raises
    ------
    InvalidTypeError, InvalidValueError
        When ``theta`` is not a finite real scalar (a number or a real SymPy expression).
    """
    degrees = real_expression(theta, "theta") * 180 / pi
    return degrees.evalf() if evalf else degrees


def issympyobject(obj: Any) -> bool:
    """Whether ``obj`` is a SymPy object (a ``Basic`` expression or a SymPy matrix).

    Parameters
    ----------
    obj : object

    Returns
    -------
    bool

    Raises
    ------
    Nothing.
    """
    return isinstance(obj, (Basic, MatrixBase))


def _deprecated_predicate(old: str, predicate: Callable, M: Any, tol: float) -> bool:
    """Warn that ``old`` is deprecated and return ``predicate(M, tol=tol) is True``."""
    warnings.warn(
        f"moro.util.{old} is deprecated; use moro.transformations.{predicate.__name__} "
        "(it returns True, False or None when symbolic membership cannot be decided)",
        DeprecationWarning,
        stacklevel=3,
    )
    return predicate(M, tol=tol) is True


def ishtm(H: Any, tol: float = 1e-9) -> bool:
    """Deprecated: ``moro.transformations.is_homogeneous_transform(H, tol=tol) is True``.

    Parameters
    ----------
    H : matrix_like
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    bool

    Raises
    ------
    TypeError, ValueError
        For a bad ``tol`` (a ``DeprecationWarning`` is emitted first).
    """
    return _deprecated_predicate("ishtm", is_homogeneous_transform, H, tol)


def is_SE3(H: Any, tol: float = 1e-9) -> bool:
    """Deprecated: ``moro.transformations.is_homogeneous_transform(H, tol=tol) is True``.

    Parameters
    ----------
    H : matrix_like
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    bool

    Raises
    ------
    TypeError, ValueError
        For a bad ``tol`` (a ``DeprecationWarning`` is emitted first).
    """
    return _deprecated_predicate("is_SE3", is_homogeneous_transform, H, tol)


def isrot(R: Any, tol: float = 1e-9) -> bool:
    """Deprecated: ``moro.transformations.is_rotation_matrix(R, tol=tol) is True``.

    Parameters
    ----------
    R : matrix_like
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    bool

    Raises
    ------
    TypeError, ValueError
        For a bad ``tol`` (a ``DeprecationWarning`` is emitted first).
    """
    return _deprecated_predicate("isrot", is_rotation_matrix, R, tol)


def is_SO3(R: Any, tol: float = 1e-9) -> bool:
    """Deprecated: ``moro.transformations.is_rotation_matrix(R, tol=tol) is True``.

    Parameters
    ----------
    R : matrix_like
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    bool

    Raises
    ------
    TypeError, ValueError
        For a bad ``tol`` (a ``DeprecationWarning`` is emitted first).
    """
    return _deprecated_predicate("is_SO3", is_rotation_matrix, R, tol)


def isorthonormal(R: Any) -> bool:
    """Whether the columns of ``R`` are pairwise orthogonal unit vectors (``R^T R = I``).

    Numeric entries are compared within 1e-9; symbolic ones must be provably equal, otherwise
    the answer is False. Prints nothing.

    Parameters
    ----------
    R : matrix_like, shape (m, n)

    Returns
    -------
    bool

    Raises
    ------
    ValueError, TypeError
        When ``R`` cannot become a SymPy Matrix.
    """
    M = Matrix(R)
    gram = M.T * M - eye(M.cols)
    return all(zero_state(e, _ORTHONORMAL_TOL) is True for e in gram)


def vector_in_hcoords(v: Any) -> Matrix:
    """The 3-vector ``v`` in homogeneous coordinates: a 4x1 column ``[v; 1]``.

    Parameters
    ----------
    v : 3-vector (list, tuple, 3x1, 1x3 or 1-D array)

    Returns
    -------
    Matrix, shape (4, 1)

    Raises
    ------
    ValueError
        When ``v`` does not have three finite real components.
    """
    return three_vector(v, "v").col_join(Matrix([1]))


def is_position_vector(v: Any) -> bool:
    """Whether ``v`` has three components (``len(v) == 3``).

    Parameters
    ----------
    v : sized

    Returns
    -------
    bool

    Raises
    ------
    TypeError
        When ``v`` has no length.
    """
    return len(v) == 3


def sympy_matrix_to_numpy_float(H: Any) -> np.ndarray:
    """``H`` (a SymPy matrix of numbers) as a ``float64`` NumPy array of the same shape.

    Parameters
    ----------
    H : matrix_like
        Numbers only.

    Returns
    -------
    numpy.ndarray, float64, the shape of ``H``

    Raises
    ------
    ValueError
        When ``H`` contains free symbols.
    """
    M = Matrix(H)
    if M.free_symbols:
        names = sorted(str(s) for s in M.free_symbols)
        raise InvalidValueError(
            "H", names, "numbers only", f"H must contain numbers only, got free symbols {names}"
        )
    return np.array(M.evalf().tolist(), dtype=np.float64).reshape(M.shape)


def sympy2float(obj: Any) -> Any:
    """A SymPy matrix as a ``float64`` array (:func:`sympy_matrix_to_numpy_float`); else ``obj``.

    Parameters
    ----------
    obj : object

    Returns
    -------
    numpy.ndarray or object

    Raises
    ------
    ValueError
        For a SymPy matrix with free symbols.
    """
    return sympy_matrix_to_numpy_float(obj) if isinstance(obj, MatrixBase) else obj


def enable_vprinting() -> None:
    """Turn on the vector printing of ``sympy.physics.mechanics`` (``init_vprinting``).

    Returns
    -------
    None

    Raises
    ------
    Nothing of its own.
    """
    from sympy.physics.vector import init_vprinting

    init_vprinting()
