"""The argument checks of every public entry point: numbers, arrays, states, transforms, limits,
parameter mappings and dynamic parameters.

Each check takes the value and the name of the argument it came in as, returns the value in its
canonical form (a ``float``, an ``int``, a float64 array, an immutable SymPy matrix) and raises a
:mod:`moro.errors` error whose message and attributes name the argument, the value and what was
expected. A wrong kind of object is an :class:`~moro.errors.InvalidTypeError` unless the caller's
contract makes it a ``ValueError`` (``wrong_type=InvalidValueError``). No other module writes its
own ``isinstance``/``isfinite`` argument check: it calls one of these.

Numeric conventions: bools are not numbers (``True`` is refused where a number goes), complex
values and masked arrays are refused, NumPy scalars are accepted, and every number that enters is
finite unless a check says otherwise (joint limits of continuous joints).
"""

from __future__ import annotations

import math
import numbers
import os
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from sympy import Basic, Expr, ImmutableMatrix, Matrix, eye, nan, oo, sympify, zoo
from sympy.core.sympify import SympifyError

from moro.errors import (
    InvalidIndexError,
    InvalidTypeError,
    InvalidValueError,
    MoroError,
    UnphysicalInertiaWarning,
    shown,
)

T = TypeVar("T")
FLOAT64 = np.dtype(np.float64)
_isfinite = math.isfinite  # bound once: the hot paths call it
SE3_TOLERANCE = 1e-9  # orthonormality and last-row tolerance of a numeric pose (se3_array)
_NOT_NUMBERS = (bool, np.bool_, str, bytes)


# ---------------------------------------------------------------------- scalars
def real_number(
    value: Any,
    name: str,
    *,
    finite: bool = True,
    wrong_type: type[MoroError] = InvalidTypeError,
) -> float:
    """``value`` as a float: a real number (NumPy scalars and SymPy numbers too), never a bool.

    Parameters
    ----------
    value : object
        The number to check.
    name : str
        The argument's name, for the error.
    finite : bool
        Refuse NaN and infinities (the default).
    wrong_type : type
        The error for a value that is not a real number at all.

    Returns
    -------
    float

    Raises
    ------
    InvalidTypeError
        (or ``wrong_type``) for a bool, a string, a complex number or another object.
    InvalidValueError
        For NaN or an infinity when ``finite``.
    """
    if type(value) is float:
        number = value
    elif isinstance(value, (*_NOT_NUMBERS, complex, np.complexfloating)):
        raise wrong_type(name, value, "a real number")
    elif isinstance(value, numbers.Real):
        number = float(value)
    elif isinstance(value, Basic) and getattr(value, "is_number", False):
        if value.is_extended_real is False or value.has(nan, zoo):
            raise wrong_type(name, value, "a real number")
        number = float(value)
    else:
        raise wrong_type(name, value, "a real number")
    if finite and not math.isfinite(number):
        raise InvalidValueError(name, value, "a finite real number")
    return number


def positive_number(
    value: Any,
    name: str,
    *,
    allow_zero: bool = False,
    wrong_type: type[MoroError] = InvalidTypeError,
) -> float:
    """``value`` as a finite float ``> 0`` (``>= 0`` with ``allow_zero``).

    Raises
    ------
    InvalidTypeError
        (or ``wrong_type``) when ``value`` is not a real number.
    InvalidValueError
        When it is not finite or not positive.
    """
    number = real_number(value, name, finite=False, wrong_type=wrong_type)
    if not math.isfinite(number) or number < 0 or (number == 0 and not allow_zero):
        raise InvalidValueError(
            name, value, f"a finite real number {'>=' if allow_zero else '>'} 0"
        )
    return number


def integer(
    value: Any,
    name: str,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
    wrong_type: type[MoroError] = InvalidTypeError,
) -> int:
    """``value`` as an int (NumPy integers too, never a bool or an integral float), in range.

    Raises
    ------
    InvalidTypeError
        (or ``wrong_type``) when ``value`` is not an integer.
    InvalidValueError
        When it is below ``minimum`` or above ``maximum``.
    """
    if type(value) is not int and (
        isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral)
    ):
        raise wrong_type(name, value, _integer_range(minimum, maximum))
    number = int(value)
    if (minimum is not None and number < minimum) or (maximum is not None and number > maximum):
        raise InvalidValueError(name, value, _integer_range(minimum, maximum))
    return number


def _integer_range(minimum: int | None, maximum: int | None) -> str:
    if minimum is not None and maximum is not None:
        return f"an integer from {minimum} to {maximum}"
    if minimum is not None:
        return f"an integer >= {minimum}"
    if maximum is not None:
        return f"an integer <= {maximum}"
    return "an integer"


def flag(value: Any, name: str, *, wrong_type: type[MoroError] = InvalidTypeError) -> bool:
    """``value`` as a bool, ``True`` or ``False`` (NumPy bools too); never 0, 1 or ``None``."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise wrong_type(name, value, "a bool (True or False)")


def choice(
    value: Any,
    name: str,
    options: Sequence[str],
    *,
    wrong_type: type[MoroError] = InvalidTypeError,
    message: str | None = None,
) -> str:
    """``value`` as one of ``options``: a string, compared stripped and case-insensitively.

    Parameters
    ----------
    value : object
        The option given.
    name : str
        The argument's name.
    options : sequence of str
        The accepted spellings.
    wrong_type : type
        The error for a value that is not a string.
    message : str, optional
        The message of every refusal, instead of the default one.

    Returns
    -------
    str
        The matching option, as spelled in ``options``.
    """
    if isinstance(value, str):
        key = value.strip().lower()
        for option in options:
            if option.lower() == key:
                return option
    expected = "one of " + ", ".join(repr(option) for option in options)
    if not isinstance(value, str):
        raise wrong_type(name, value, f"a string, {expected}", message)
    raise InvalidValueError(name, value, expected, message)


def text(
    value: Any,
    name: str,
    *,
    wrong_type: type[MoroError] = InvalidTypeError,
    message: str | None = None,
) -> str:
    """``value`` when it is a string with at least one non-blank character."""
    if not isinstance(value, str):
        raise wrong_type(name, value, "a non-empty string", message)
    if not value.strip():
        raise InvalidValueError(name, value, "a non-empty string", message)
    return value


def instance(value: Any, name: str, kind: type[T], message: str | None = None) -> T:
    """``value`` when it is an instance of ``kind``; else :class:`~moro.errors.InvalidTypeError`."""
    if not isinstance(value, kind):
        expected = f"a {kind.__name__}"
        raise InvalidTypeError(
            name,
            value,
            expected,
            message or f"{name} must be {expected}, got {type(value).__name__}",
        )
    return value


def collection(value: Any, name: str, message: str | None = None) -> Any:
    """``value`` when it is a sized collection other than a string or a mapping (a list, a tuple,
    an array); a number, a string, a dict or a generator is refused (``InvalidTypeError``)."""
    if isinstance(value, str | bytes | Mapping) or not hasattr(value, "__len__"):
        raise InvalidTypeError(name, value, "a sequence", message)
    return value


def seed(value: Any, name: str = "seed") -> int | None:
    """``None`` or an integer ``>= 0``, kept as given (a bool is refused, saying so)."""
    if value is None:
        return None
    if isinstance(value, bool | np.bool_):
        raise InvalidValueError(
            name,
            value,
            "None or an integer >= 0",
            f"{name} must be None or an integer, got the Boolean {value!r}",
        )
    return integer(value, name, minimum=0)


def output_path(path: Any, name: str = "path") -> Path:
    """``path`` (str or ``os.PathLike``) as a :class:`~pathlib.Path` to a file, not a folder, in
    a folder that exists."""
    if not isinstance(path, str | os.PathLike):
        raise InvalidTypeError(
            name,
            path,
            "a file path (str or os.PathLike)",
            f"{name} must be a file path (str or os.PathLike), got {type(path).__name__}",
        )
    target = Path(path)
    if target.is_dir():
        raise InvalidValueError(
            name,
            str(path),
            "a file path",
            f"{name} {str(path)!r} is a directory; expected a file path",
        )
    if not target.parent.is_dir():
        raise InvalidValueError(
            name,
            str(path),
            "a file in an existing directory",
            f"{name} {str(path)!r}: the directory {str(target.parent)!r} does not exist",
        )
    return target


def fraction(value: Any, name: str) -> float:
    """``value`` as a float with ``0 < value < 1``."""
    number = real_number(value, name, finite=False, wrong_type=InvalidValueError)
    if not 0 < number < 1:
        message = f"{name} must satisfy 0 < {name} < 1, got {value!r}"
        raise InvalidValueError(name, value, f"a number with 0 < {name} < 1", message)
    return number


def random_state(value: Any, name: str = "random_state") -> Any:
    """``value`` when it is ``None``, an integer ``>= 0`` or a ``numpy.random.Generator``
    (checked without making the generator).

    Raises
    ------
    InvalidValueError
        For a bool or a negative integer.
    InvalidTypeError
        For any other kind of object.
    """
    expected = "None, an int >= 0 or a numpy.random.Generator"
    if value is None or isinstance(value, np.random.Generator):
        return value
    if isinstance(value, bool | np.bool_) or (isinstance(value, numbers.Integral) and value < 0):
        raise InvalidValueError(name, value, expected)
    if not isinstance(value, numbers.Integral):
        raise InvalidTypeError(name, value, expected)
    return value


def random_generator(value: Any, name: str = "random_state") -> np.random.Generator:
    """``None``, a non-negative int or a ``numpy.random.Generator`` (checked by
    :func:`random_state`) as a Generator. The global NumPy generator is never used."""
    value = random_state(value, name)
    return value if isinstance(value, np.random.Generator) else np.random.default_rng(value)


def function(value: Any, name: str, signature: str) -> Callable:
    """``value`` when it is callable; ``signature`` (``"tau(t, q, qd)"``) says what is expected."""
    if not callable(value):
        raise InvalidTypeError(name, value, f"a callable {signature}")
    return value


def real_expression(value: Any, name: str) -> Expr:
    """``value`` as a scalar SymPy expression: a real number or a real symbolic expression.

    Strings, matrices, booleans, complex numbers and non-finite numbers (``nan``, ``oo``) are
    refused; symbols are accepted as they are (their assumptions are the user's). A wrong kind
    of object is named with its type in the message (``NoneType``, ``list``).
    """

    def wrong_kind(expected: str) -> InvalidTypeError:
        message = f"{name} must be {expected}, got {shown(value)} ({type(value).__name__})"
        return InvalidTypeError(name, value, expected, message)

    if isinstance(value, _NOT_NUMBERS):
        raise wrong_kind("a real number or a SymPy expression")
    if isinstance(value, complex | np.complexfloating):
        raise InvalidValueError(name, value, "a real number or a real SymPy expression")
    try:
        expression = sympify(value, strict=True)
    except (SympifyError, TypeError) as error:
        raise wrong_kind("a real number or a SymPy expression") from error
    if not isinstance(expression, Expr) or getattr(expression, "is_Matrix", False):
        raise wrong_kind("a scalar: a real number or a SymPy expression")
    if expression.has(nan, oo, -oo, zoo) or (expression.is_Float and not expression.is_finite):
        raise InvalidValueError(name, value, "finite")
    if expression.is_number and expression.is_real is False:
        raise InvalidValueError(name, value, "a real number or a real SymPy expression")
    return expression


def evaluated_real(expression: Any, name: str) -> float:
    """A numeric SymPy ``expression`` evaluated to a float; an imaginary part above 1e-12 of
    its size (``sqrt(-1)``, not round-off) is an :class:`~moro.errors.InvalidValueError`."""
    number = complex(expression.evalf())
    if abs(number.imag) > 1e-12 * max(1.0, abs(number.real)):
        raise InvalidValueError(
            name,
            number,
            "a real number",
            f"{name} evaluates to the complex number {number}; expected a real number",
        )
    return number.real


# ---------------------------------------------------------------------- arrays
def real_array(
    value: Any, name: str, *, wrong_type: type[MoroError] = InvalidTypeError
) -> np.ndarray:
    """``value`` as a float64 array of finite reals (no bools, complex values or masked arrays).

    Raises
    ------
    InvalidTypeError
        (or ``wrong_type``) for strings, ``None`` entries, bools or other objects.
    InvalidValueError
        For complex, NaN or infinite entries.
    """
    if type(value) is np.ndarray and value.dtype is FLOAT64:
        array = value
    else:
        if value is None or isinstance(value, str | bytes | np.ma.MaskedArray):
            raise wrong_type(name, value, "an array of real numbers")
        try:
            array = np.asarray(value)
        except Exception as error:  # ragged or unconvertible input: NumPy raises several types
            raise wrong_type(name, value, "an array of real numbers") from error
        if array.dtype.kind == "c":
            raise InvalidValueError(name, value, "real numbers (not complex)")
        if array.dtype.kind not in "iuf":
            if array.dtype.kind == "b" or any(
                x is None or isinstance(x, _NOT_NUMBERS) for x in array.flat
            ):
                raise wrong_type(name, value, "an array of real numbers")
            try:
                array = array.astype(float)
            except OverflowError as error:  # a Python int beyond the float range
                raise InvalidValueError(name, value, "finite real numbers") from error
            except (TypeError, ValueError) as error:
                raise wrong_type(name, value, "an array of real numbers") from error
        array = array.astype(float)
    if not is_finite(array):
        raise InvalidValueError(name, array.tolist(), "finite")
    return array


def is_finite(array: np.ndarray) -> bool:
    """True when a float array holds no NaN or inf (a float sum first: cheaper, and exact
    unless it overflows, in which case the element-wise test decides)."""
    if array.ndim == 1 and array.size <= 64:
        if is_finite_vector(array):
            return True
    elif _isfinite(array.sum()):
        return True
    return bool(np.isfinite(array).all())


def is_plain_finite_vector(array: Any, shape: tuple[int]) -> bool:
    """True when ``array`` is a float64 ndarray of ``shape`` holding no NaN or inf: the
    single-configuration hot paths' test, in one call (a float sum; one that overflows reports
    False, and callers then run the exact check, :func:`state`)."""
    return (
        type(array) is np.ndarray
        and array.shape == shape
        and array.dtype is FLOAT64
        and _isfinite(sum(array.tolist()))
    )


def is_plain_state(shape: tuple[int, ...], *arrays: Any) -> bool:
    """True when every array is already a float64 ndarray of ``shape`` (the hot paths' test)."""
    for array in arrays:
        if type(array) is not np.ndarray or array.shape != shape or array.dtype is not FLOAT64:
            return False
    return True


def is_finite_vector(array: np.ndarray) -> bool:
    """True when a 1-D float64 array holds no NaN or inf (a float sum, cheaper than NumPy here).

    The per-call fast paths' test (``is_finite`` without its guards, some 4% of a UR5 fk call);
    a sum that overflows reports False, and callers then run the exact check (:func:`state`).
    """
    return _isfinite(sum(array.tolist()))


def chain_frame(frame: Any, dof: int, names: Sequence[str], default: str) -> str:
    """The chain frame ``frame`` designates: ``None`` (``default``), an index 0..dof or a name.

    Raises
    ------
    InvalidValueError
        For an unknown name or an index out of range.
    InvalidTypeError
        For another kind of object (a bool or a float included).
    """
    if frame is None:
        return default
    if isinstance(frame, str):
        if frame not in names:
            raise InvalidValueError(
                "frame",
                frame,
                f"one of {list(names)}",
                f"frame {frame!r} is not a frame of this robot; expected one of {list(names)}",
            )
        return frame
    if isinstance(frame, int | np.integer) and not isinstance(frame, bool):
        if not 0 <= frame <= dof:
            raise InvalidValueError(
                "frame",
                frame,
                f"0 to {dof}",
                f"frame index {frame} out of range: expected 0 to {dof}, or 'tool'",
            )
        return f"frame{int(frame)}"
    raise InvalidTypeError(
        "frame",
        frame,
        f"an index 0..{dof}, a frame name or None",
        f"frame must be an index 0..{dof}, a frame name or None, got {type(frame).__name__}",
    )


def vector(
    value: Any, name: str, size: int, *, wrong_type: type[MoroError] = InvalidTypeError
) -> np.ndarray:
    """``value`` as a float64 ``(size,)`` array of finite reals (a row or column is flattened)."""
    array = real_array(value, name, wrong_type=wrong_type)
    if array.size != size or array.ndim > 2 or (array.ndim == 2 and 1 not in array.shape):
        raise InvalidValueError(name, value, f"{size} numbers, got shape {array.shape}")
    return array.reshape(size)


def state(value: Any, name: str, dof: int, *, batch: bool = True) -> np.ndarray:
    """A joint-space state: float64 ``(dof,)``, or ``(N, dof)`` when ``batch`` (N may be 0)."""
    array = real_array(value, name)
    if array.shape[-1:] != (dof,) or array.ndim > (2 if batch else 1):
        expected = f"({dof},) or (N, {dof})" if batch else f"({dof},)"
        raise InvalidValueError(
            name,
            value,
            f"shape {expected}",
            f"{name} has shape {array.shape}, expected {expected} for this {dof}-joint robot",
        )
    return array


def joint_vector(value: Any, name: str, dof: int, hint: str = "") -> np.ndarray:
    """``value`` as a float64 ``(dof,)`` array of finite reals (a scalar only when dof == 1).

    A ``(dof, 1)`` column or ``(1, dof)`` row (e.g. a SymPy Matrix of numbers) is flattened;
    ``hint`` ends the message of a wrong shape (where to go for batches).
    """
    if is_plain_state((dof,), value) and is_finite(value):
        return value
    if isinstance(value, str):
        raise InvalidTypeError(
            name,
            value,
            f"{dof} real numbers",
            f"{name} must be {dof} real numbers, got the string {value!r}",
        )
    array = real_array(value, name, wrong_type=InvalidValueError)
    if array.ndim == 0 and dof != 1:
        raise InvalidValueError(
            name,
            value,
            f"{dof} values",
            f"{name} is the scalar {value!r} for a {dof}-joint robot; broadcasting is not "
            f"supported, give exactly {dof} values",
        )
    if array.size == dof and (array.ndim < 2 or (array.ndim == 2 and 1 in array.shape)):
        return array.reshape(dof)
    raise InvalidValueError(
        name,
        array.shape,
        f"shape ({dof},)",
        f"{name} has shape {array.shape}, expected ({dof},) for this {dof}-joint robot{hint}",
    )


def states(dof: int, **named: Any) -> list[np.ndarray]:
    """Several states of one shape (``q``, ``qd``, ``qdd`` of one call), checked in order."""
    arrays = [state(value, name, dof) for name, value in named.items()]
    shapes = [array.shape for array in arrays]
    if len(set(shapes)) > 1:
        names = ", ".join(named)
        raise InvalidValueError(
            names, shapes, "arrays of one shape", f"{names} must have the same shape, got {shapes}"
        )
    return arrays


def rotation_matrix(value: Any, name: str, tol: float = 1e-9) -> np.ndarray:
    """``value`` as a float64 ``(3, 3)`` rotation: orthonormal with determinant +1 to ``tol``."""
    R = real_array(value, name)
    if R.shape != (3, 3):
        raise InvalidValueError(name, value, f"a 3x3 rotation matrix, got shape {R.shape}")
    if np.abs(R.T @ R - np.eye(3)).max() > tol or abs(np.linalg.det(R) - 1) > tol:
        raise InvalidValueError(name, R.tolist(), "a rotation matrix (orthonormal, det +1)")
    return R


def rigid_transform(value: Any, name: str, tol: float = 1e-9) -> np.ndarray:
    """``value`` as a float64 ``(4, 4)`` rigid transform in SE(3): rotation block, last row
    ``[0, 0, 0, 1]``, finite translation."""
    T = real_array(value, name)
    if T.shape != (4, 4):
        raise InvalidValueError(name, value, f"a 4x4 homogeneous transform, got shape {T.shape}")
    if np.abs(T[3] - (0, 0, 0, 1)).max() > tol:
        raise InvalidValueError(name, T.tolist(), "a transform in SE(3) with last row [0, 0, 0, 1]")
    rotation_matrix(T[:3, :3], name, tol)
    return T


def index(i: Any, dof: int, kind: str) -> int:
    """A 1-based ``kind`` (``"link"``/``"joint"``) index in ``1..dof``."""
    if isinstance(i, bool) or not isinstance(i, int):
        raise InvalidTypeError(
            f"{kind} index",
            i,
            "an integer",
            f"{kind} index must be an integer, got {type(i).__name__}",
        )
    if not 1 <= i <= dof:
        raise InvalidIndexError(
            f"{kind} index", i, f"1 to {dof}", f"{kind} index {i} out of range: expected 1 to {dof}"
        )
    return i


def frame_index(i: Any, dof: int) -> int:
    """A frame index in ``0..dof``."""
    i = integer(i, "frame index")
    if not 0 <= i <= dof:
        raise InvalidValueError(
            "frame index", i, f"between 0 and {dof}", f"frame index {i} must be between 0 and {dof}"
        )
    return i


def joint_index_set(values: Any, dof: int, name: str) -> tuple[int, ...]:
    """Sorted distinct 1-based joint indices."""
    message = f"{name} must be a sequence of 1-based joint indices, got {values!r}"
    collection(values, name, message)
    return tuple(sorted({index(j, dof, f"{name}: joint") for j in values}))


def joint_entries(value, dof: int, name: str, what: str = "joint") -> list:
    """``dof`` values, one per ``what`` (list, tuple, column, row, 1-D array), as SymPy objects."""
    expected = f"a sequence of {dof} joint values"
    if (
        value is None
        or isinstance(value, (str, bytes, numbers.Number))
        or (isinstance(value, Basic) and not getattr(value, "is_Matrix", False))
    ):
        raise InvalidTypeError(
            name,
            value,
            expected,
            f"{name} must be {expected}, got {type(value).__name__} {value!r}",
        )
    shape = getattr(value, "shape", None)
    if shape == ():
        raise InvalidTypeError(name, value, expected, f"{name} must be {expected}, got a 0-d array")
    if shape is not None and (len(shape) > 2 or (len(shape) == 2 and 1 not in shape)):
        raise InvalidValueError(
            name,
            shape,
            f"a column or row of {dof} components",
            f"{name} must be a column or row of exactly {dof} components, got shape {shape}",
        )
    try:
        entries = np.ravel(value).tolist() if isinstance(value, np.ndarray) else list(value)
    except TypeError as error:
        raise InvalidTypeError(
            name, value, expected, f"{name} must be {expected}, got {type(value).__name__}"
        ) from error
    if len(entries) != dof:
        raise InvalidValueError(
            name,
            len(entries),
            f"{dof} components",
            f"{name} must have exactly {dof} components (one per {what}), got {len(entries)}",
        )
    for k, entry in enumerate(entries):
        if entry is None:
            raise InvalidValueError(
                f"{name}[{k}]",
                entry,
                "a number or a SymPy expression",
                f"{name}[{k}] is None; expected a number or a SymPy expression",
            )
    try:
        return [sympify(entry) for entry in entries]
    except Exception as error:  # SymPy raises several types for unconvertible input
        raise InvalidValueError(
            name,
            entries,
            "numbers or SymPy expressions",
            f"{name} must hold numbers or SymPy expressions, got {entries!r}",
        ) from error


def entries(value: Any, name: str, expected: str) -> list:
    """The entries of ``value``: the rows of a SymPy matrix (a column's entries one by one)."""
    if isinstance(value, str | bytes) or not hasattr(value, "__len__"):
        raise InvalidValueError(name, value, expected, f"{name} must be {expected}, got {value!r}")
    if getattr(value, "is_Matrix", False) and value.shape[1] != 1:
        return [value.row(k) for k in range(value.shape[0])]
    return list(value)


def fresh_float_array(value, name: str) -> np.ndarray:
    """``value`` as a fresh finite ``float64`` array (:func:`~moro._model.checks.real_array`)."""
    try:
        array = real_array(value, name)
    except InvalidTypeError as error:
        if isinstance(error.__cause__, ValueError):  # NumPy refused a ragged nesting
            raise InvalidValueError(
                name,
                value,
                "a rectangular array of numbers",
                f"{name} must be a rectangular array of numbers, got {value!r}",
            ) from error
        raise
    except InvalidValueError as error:
        if np.iscomplexobj(value):
            raise InvalidTypeError(
                name, value, "real numbers", f"{name} must contain real numbers, got {value!r}"
            ) from error
        raise
    return array.copy() if array is value else array


def float_list(value: Any, name: str) -> list[float]:
    if type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == 1:
        return value.tolist()
    try:
        values = np.atleast_1d(np.array(value, dtype=float))
    except (TypeError, ValueError):
        expected = "a sequence of real numbers"
        raise InvalidValueError(name, value, expected) from None
    if values.ndim != 1:
        message = f"{name} must be one-dimensional, got shape {values.shape}"
        raise InvalidValueError(name, value, "a one-dimensional sequence", message)
    return values.tolist()


def exact_choice(value: Any, name: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise InvalidValueError(name, value, f"one of {', '.join(map(repr, allowed))}")
    return value


def string(value: Any, name: str) -> str:
    if not isinstance(value, str):
        message = f"{name} must be a str, got {type(value).__name__}"
        raise InvalidValueError(name, value, "a str", message)
    return value


def solution_list(solutions: Any, kind: type) -> list:
    if (
        not isinstance(solutions, list | tuple)
        or not solutions
        or not all(isinstance(s, kind) for s in solutions)
    ):
        expected = f"a non-empty list of {kind.__name__}"
        raise InvalidTypeError("solutions", solutions, expected)
    return list(solutions)


def se3_deviations(rows: list) -> tuple:
    """The deviations of the 4 rows (lists) of a transform from SE(3), each 0 for a rigid
    transform: columns of the rotation of unit length and orthogonal, determinant 1, last row
    [0, 0, 0, 1]. The compiled closed-form kernel checks its target on these same sums
    (:mod:`moro._ik.source_syntax` records them as C)."""
    (a, b, c, _), (d, e, f, _), (g, h, i, _), (w, x, y, z) = rows
    determinant = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    return (
        a * a + d * d + g * g - 1.0,  # columns of R: unit length ...
        b * b + e * e + h * h - 1.0,
        c * c + f * f + i * i - 1.0,
        a * b + d * e + g * h,  # ... and orthogonal
        a * c + d * f + g * i,
        b * c + e * f + h * i,
        determinant - 1.0,
        w,
        x,
        y,
        z - 1.0,
    )


def _se3_deviation(rows: list) -> float:
    """The largest ``|deviation|`` of :func:`se3_deviations`. Finite entries give a finite
    value (NaN entries may not give NaN: check finiteness first)."""
    deviations = se3_deviations(rows)
    return max(max(deviations), -min(deviations))


def se3_array(value: Any, name: str) -> np.ndarray:
    """``value`` as a new float ``(4, 4)`` rigid transform in SE(3).

    Raises
    ------
    InvalidValueError
        With "shape", "numerical", "finite" or "homogeneous" in the message.
    """
    if type(value) is np.ndarray and value.dtype is FLOAT64 and value.shape == (4, 4):
        # the per-call fast path: one tolist, a float sum for finiteness (one that overflows
        # goes on to the exact checks below, which also word the errors)
        rows = value.tolist()
        finite = _isfinite(sum(rows[0] + rows[1] + rows[2] + rows[3]))
        if finite and _se3_deviation(rows) <= SE3_TOLERANCE:
            return value.copy()
    expected = "a numerical 4x4 homogeneous transform"
    if type(value) is np.ndarray and value.dtype == np.float64:
        array = value.copy()
    else:
        free_symbols = getattr(value, "free_symbols", None)
        if free_symbols:
            names = ", ".join(sorted(map(str, free_symbols)))
            message = f"{name} must be numerical, got free symbols {names}"
            raise InvalidValueError(name, value, expected, message)
        try:
            array = np.array(value, dtype=float)
        except (TypeError, ValueError):
            message = f"{name} must be {expected}, got {value!r}"
            raise InvalidValueError(name, value, expected, message) from None
    if array.shape != (4, 4):
        message = f"{name} must have shape (4, 4), got shape {array.shape}"
        raise InvalidValueError(name, value, expected, message)
    if not is_finite(array):
        message = f"{name} must be finite, got {array.tolist()}"
        raise InvalidValueError(name, array.tolist(), expected, message)
    if not _se3_deviation(array.tolist()) <= SE3_TOLERANCE:
        message = (
            f"{name} must be a homogeneous transform in SE(3) (orthonormal rotation with det +1, "
            f"last row [0, 0, 0, 1], to {SE3_TOLERANCE:g}), got {array.tolist()}"
        )
        raise InvalidValueError(name, array.tolist(), expected, message)
    return array


def short_sequence(value: Any, name: str, lengths: tuple[int, ...], entries: str) -> Sequence:
    """``value`` when it is a list or tuple of one of ``lengths`` entries (``entries`` says
    which, for the message); anything else is an :class:`~moro.errors.InvalidValueError`."""
    if not isinstance(value, list | tuple):
        raise InvalidValueError(
            name,
            value,
            "a list or tuple",
            f"{name} must be a list or tuple, got {type(value).__name__}",
        )
    if len(value) not in lengths:
        counts = " or ".join(map(str, lengths))
        raise InvalidValueError(
            name,
            value,
            f"exactly {counts} entries",
            f"{name} must have exactly {counts} entries {entries}, got {len(value)}",
        )
    return value


# ---------------------------------------------------------------------- symbolic values
def finite_entries(matrix: Matrix, name: str) -> Matrix:
    """``matrix`` itself when none of its entries is ``nan``, ``oo``, ``-oo`` or ``zoo`` (symbols
    and complex entries pass: their checks are the caller's).

    Parameters
    ----------
    matrix : sympy.Matrix
        The matrix, as it came in.
    name : str
        The argument it came in as.

    Returns
    -------
    sympy.Matrix
        ``matrix`` itself.

    Raises
    ------
    InvalidValueError
        Naming the entry, ``"<name>[i, j]"``, and saying that it must be finite.
    """
    for k, entry in enumerate(matrix):
        if entry.has(nan, oo, -oo, zoo) or (entry.is_Float and not entry.is_finite):
            where = f"{name}[{k // matrix.cols}, {k % matrix.cols}]"
            raise InvalidValueError(where, entry, "a finite real number")
    return matrix


def symbolic_matrix(value: Any, name: str, shape: tuple[int, int]) -> Matrix:
    """``value`` as a SymPy Matrix of ``shape`` whose entries are finite real expressions.

    Parameters
    ----------
    value : matrix_like
        A SymPy matrix, a nested sequence or an array.
    name : str
        The argument it came in as.
    shape : tuple of int
        The expected ``(rows, columns)``.

    Returns
    -------
    sympy.Matrix

    Raises
    ------
    InvalidTypeError
        When ``value`` cannot become a matrix.
    InvalidValueError
        For another shape, or an entry that is complex, ``nan`` or infinite.
    """
    expected = f"a {shape[0]}x{shape[1]} matrix"
    try:
        matrix = Matrix(value)
    except Exception as error:
        message = f"{name} must be {expected}, got {shown(value)} ({type(value).__name__})"
        raise InvalidTypeError(name, value, expected, message) from error
    if matrix.shape != tuple(shape):
        message = f"{name} must be {expected}, got shape {matrix.shape}"
        raise InvalidValueError(name, matrix.shape, expected, message)
    cols = matrix.cols
    entries = [real_expression(x, f"{name}[{k // cols}, {k % cols}]") for k, x in enumerate(matrix)]
    return Matrix(shape[0], cols, entries)


def three_vector(value: Any, name: str) -> Matrix:
    """``value`` (list, tuple, (3,1) or (1,3) Matrix, 1-D array of 3) as a 3x1 column of finite
    real numbers or real expressions."""
    try:
        column = Matrix(value)
    except Exception as error:  # SymPy raises several types for unconvertible input
        raise InvalidValueError(
            name, value, "three components", f"{name} must have three components, got {value!r}"
        ) from error
    if column.shape not in ((3, 1), (1, 3)):
        raise InvalidValueError(
            name,
            value,
            "three components",
            f"{name} must have three components, got shape {column.shape}",
        )
    return Matrix([real_expression(x, f"{name}[{k}]") for k, x in enumerate(column)])


def symbolic_transform(value: Any, name: str, joint_variables: Iterable = ()) -> ImmutableMatrix:
    """``value`` as an immutable 4x4 rigid transform; ``None`` gives the identity.

    Entries are finite real numbers or real expressions; numeric rotation blocks are
    orthonormal with determinant +1 (to 1e-9); the last row is ``[0, 0, 0, 1]``; the transform
    does not depend on ``joint_variables``.
    """
    from moro._model.dh_rows import variable_candidates

    if value is None:
        return ImmutableMatrix(eye(4))
    try:
        H = Matrix(value)
    except Exception as error:
        raise InvalidTypeError(
            name,
            value,
            "a 4x4 homogeneous transform",
            f"{name} must be a 4x4 homogeneous transform, got {type(value).__name__}",
        ) from error
    if H.shape != (4, 4):
        raise InvalidValueError(
            name,
            value,
            "a 4x4 homogeneous transform",
            f"{name} must be a 4x4 homogeneous transform, got shape {H.shape}",
        )
    H = Matrix(4, 4, [real_expression(x, f"{name}[{k // 4}, {k % 4}]") for k, x in enumerate(H)])
    if not all((x - target).is_zero for x, target in zip(H[3, :], (0, 0, 0, 1))):
        raise InvalidValueError(
            name,
            list(H[3, :]),
            "the last row [0, 0, 0, 1]",
            f"{name} must have the last row [0, 0, 0, 1], got {list(H[3, :])}",
        )
    H[3, :] = Matrix([[0, 0, 0, 1]])
    if not H[:3, :3].free_symbols:
        R = H[:3, :3].evalf()
        error = max(abs(float(x)) for x in (R.T * R - eye(3)))
        if error > 1e-9 or abs(float(R.det()) - 1) > 1e-9:
            raise InvalidValueError(
                name,
                H[:3, :3].tolist(),
                "a rotation block in SO(3)",
                f"{name} must have a rotation block in SO(3) (orthonormal, det +1), "
                f"got {H[:3, :3].tolist()}",
            )
    used = set().union(*(variable_candidates(x) for x in H)) & set(joint_variables)
    if used:
        raise InvalidValueError(
            name,
            sorted(map(str, used)),
            "no joint variables",
            f"{name} must not depend on joint variables, got {sorted(map(str, used))}",
        )
    return ImmutableMatrix(H)


def joint_limit_pairs(
    limits: Any, dof: int, name: str = "joint limits", *, allow_infinite: bool = False
) -> list[tuple]:
    """``dof`` pairs ``(lower, upper)`` of real numbers with ``lower <= upper``.

    NaN is always refused; infinite bounds only with ``allow_infinite``. The original objects
    are returned (not converted), as a list of tuples; a bad pair is named ``"<name>, joint k"``.
    """
    if isinstance(limits, str | bytes) or not isinstance(limits, Iterable):
        raise InvalidValueError(
            name,
            limits,
            "a sequence of (lower, upper) pairs",
            f"{name} must be a sequence of (lower, upper) pairs, got {limits!r}",
        )
    pairs = list(limits)
    if len(pairs) != dof:
        raise InvalidValueError(
            name,
            len(pairs),
            f"{dof} pairs",
            f"{name} must have one (lower, upper) pair per joint: DOF is {dof}, got {len(pairs)}",
        )
    checked = []
    for k, pair in enumerate(pairs, start=1):
        where = f"{name}, joint {k}"
        if isinstance(pair, np.ndarray):
            pair = tuple(pair.tolist()) if pair.ndim == 1 else pair
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            raise InvalidValueError(
                where,
                pair,
                "a 2-tuple (lower, upper)",
                f"{where}: limits must be a 2-tuple (lower, upper), got {pair!r}",
            )
        try:
            lower, upper = (
                real_number(x, where, finite=False, wrong_type=InvalidValueError) for x in pair
            )
        except InvalidValueError as error:
            raise InvalidValueError(
                where, pair, "numeric limits", f"{where}: limits must be numeric, got {pair!r}"
            ) from error
        if math.isnan(lower) or math.isnan(upper):
            raise InvalidValueError(
                where, pair, "no NaN", f"{where}: limits must not be NaN, got {pair!r}"
            )
        if not allow_infinite and (math.isinf(lower) or math.isinf(upper)):
            raise InvalidValueError(
                where, pair, "finite limits", f"{where}: limits must not be infinite, got {pair!r}"
            )
        if lower > upper:
            raise InvalidValueError(
                where,
                pair,
                "lower <= upper",
                f"{where}: limits must satisfy lower <= upper, got {pair!r}",
            )
        checked.append(tuple(pair))
    return checked


def names(values: Any, count: int, name: str) -> tuple[str, ...]:
    """``count`` distinct non-empty strings (a lone string is not a sequence of names)."""
    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        raise InvalidTypeError(name, values, f"a sequence of {count} strings")
    values = tuple(values)
    if len(values) != count or not all(isinstance(v, str) and v for v in values):
        raise InvalidValueError(
            name,
            values,
            f"{count} non-empty strings",
            f"{name} must be {count} non-empty strings, got {values!r}",
        )
    if len(set(values)) != len(values):
        raise InvalidValueError(
            name, values, "distinct names", f"{name} must be distinct, got {values!r}"
        )
    return values


# ---------------------------------------------------------------------- parameters
def parameter_mapping(parameters: Any, robot_symbols: Iterable = ()) -> dict:
    """``parameters`` as ``{symbol: SymPy value}``; ``None`` is the empty mapping.

    Keys are SymPy objects; values are finite real numbers or real expressions. A key that
    matches one of ``robot_symbols`` by name but not by assumptions (``Symbol("l1")`` against
    the robot's ``Symbol("l1", real=True)``) is refused with a message saying so.
    """
    if parameters is None:
        return {}
    if not isinstance(parameters, Mapping):
        raise InvalidTypeError(
            "parameters",
            parameters,
            "a mapping from SymPy symbols to numbers",
            "parameters must be a mapping from SymPy symbols to numbers, "
            f"got {type(parameters).__name__}",
        )
    by_name = {str(s): s for s in robot_symbols}
    checked = {}
    for key, value in parameters.items():
        if not isinstance(key, Basic):
            raise InvalidTypeError(
                "parameters",
                key,
                "SymPy symbols as keys",
                f"parameters keys must be SymPy symbols, got {key!r} ({type(key).__name__})",
            )
        twin = by_name.get(str(key))
        if twin is not None and twin != key:
            raise InvalidValueError(
                f"parameters[{key}]",
                key,
                f"the robot's symbol {key} with assumptions {twin.assumptions0}",
                f"parameters key {key} has the name of the robot's symbol {key} but other "
                f"assumptions ({key.assumptions0} against {twin.assumptions0}); use the robot's "
                f"own symbol (e.g. from moro.abc, or Symbol('{key}', real=True))",
            )
        if value is None:
            raise InvalidValueError(
                f"parameters[{key}]",
                value,
                "a real number",
                f"parameters[{key}] is None; expected a real number",
            )
        checked[key] = real_expression(value, f"parameters[{key}]")
    return checked


# ---------------------------------------------------------------------- dynamic parameters
def link_mass(value: Any, link: int) -> Expr:
    """Mass of ``link`` (kg): a real expression; a number must be finite and ``>= 0`` (zero is a
    massless link, as a URDF link without ``<inertial>``)."""
    name = f"mass of link {link}"
    mass = real_expression(value, name)
    if mass.is_number and mass < 0:
        raise InvalidValueError(name, value, "a mass >= 0 (kg)")
    return mass


def inertia_tensor(
    value: Any, link: int, tol: float = 1e-9, *, triangle_inequality: str = "error"
) -> ImmutableMatrix:
    """Inertia of ``link`` about its centre of mass (kg m^2): a symmetric 3x3 of real entries.

    A numeric tensor is symmetric and positive semi-definite to ``tol`` relative to its largest
    entry. Its principal moments should satisfy the triangle inequality ``I1 + I2 >= I3``:
    ``triangle_inequality`` says what a violation does, ``"error"`` (refuse), ``"warn"`` (an
    :class:`~moro.errors.UnphysicalInertiaWarning`) or ``"ignore"``. A tensor with a zero
    principal moment (a slender rod or a planar link, ``diag(0, 0, Izz)``) is an idealisation,
    never refused for it. The entries are returned as given.

    Raises
    ------
    InvalidValueError
        For a value that is not 3x3, not symmetric, not positive semi-definite, or (with
        ``"error"``) a violation of the triangle inequality; entries that are not finite reals.
    """
    name = f"inertia tensor of link {link}"
    try:
        tensor = Matrix(value)
    except Exception as error:
        raise InvalidValueError(
            name, value, "a 3x3 matrix", f"{name} must be a 3x3 matrix, got shape {_shape(value)}"
        ) from error
    if tensor.shape != (3, 3):
        raise InvalidValueError(
            name, value, "a 3x3 matrix", f"{name} must be a 3x3 matrix, got shape {tensor.shape}"
        )
    tensor = Matrix(3, 3, [real_expression(x, name) for x in tensor])
    if tensor.free_symbols:
        if any((tensor[i, j] - tensor[j, i]).is_zero is False for i in range(3) for j in range(i)):
            raise InvalidValueError(name, tensor.tolist(), "a symmetric matrix")
        return ImmutableMatrix(tensor)
    array = np.array(tensor.evalf().tolist(), dtype=float)
    if np.abs(array - array.T).max() > tol * max(1.0, np.abs(array).max()):
        raise InvalidValueError(name, array.tolist(), "a symmetric matrix")
    _check_principal_moments(
        np.linalg.eigvalsh((array + array.T) / 2), name, tol, triangle_inequality
    )
    return ImmutableMatrix(tensor)


def _shape(value: Any) -> str:
    """The NumPy shape of ``value`` for a message (``"ragged"`` when it has none)."""
    try:
        return str(np.shape(value))
    except ValueError:
        return "ragged"


def _check_principal_moments(moments: np.ndarray, name: str, tol: float, triangle: str) -> None:
    """Refuse negative principal moments; a triangle-inequality violation by ``triangle``."""
    slack = tol * max(1.0, abs(moments).max())
    if moments[0] < -slack:
        raise InvalidValueError(
            name, moments.tolist(), "positive semi-definite (principal moments >= 0)"
        )
    idealised = moments[0] <= slack
    if idealised or moments[0] + moments[1] >= moments[2] - slack or triangle == "ignore":
        return
    message = (
        f"{name} has principal moments {moments.tolist()} that violate the triangle inequality "
        "I1 + I2 >= I3: no rigid body has them"
    )
    if triangle == "error":
        raise InvalidValueError(name, moments.tolist(), "I1 + I2 >= I3", message)
    warnings.warn(message, UnphysicalInertiaWarning, stacklevel=4)


def centre_of_mass(value: Any, link: int) -> ImmutableMatrix:
    """Centre of mass of ``link`` in frame {link} (m): a 3x1 of finite real entries."""
    return ImmutableMatrix(three_vector(value, f"centre of mass of link {link}"))


def gravity_vector(value: Any) -> ImmutableMatrix:
    """Gravitational acceleration in the world frame (m/s^2): a 3x1 of finite real entries."""
    return ImmutableMatrix(three_vector(value, "gravity"))


def joint_coefficient(value: Any, name: str, unit: str) -> Expr:
    """A per-joint actuator or friction coefficient ``name`` (in ``unit``): a real expression;
    a number must be finite and ``>= 0`` (armature, viscous or Coulomb friction of a joint)."""
    coefficient = real_expression(value, name)
    if coefficient.is_number and coefficient < 0:
        raise InvalidValueError(name, value, f"a coefficient >= 0 ({unit})")
    return coefficient


def joint_rate_limits(values: Any, dof: int, name: str, unit: str) -> tuple[float, ...]:
    """``dof`` velocity or effort limits (in ``unit``), one per joint, as floats: each a real
    number ``> 0``, or ``math.inf`` for a joint without that limit; ``None`` is all ``inf``.

    Raises
    ------
    InvalidTypeError
        For a value that is not a sequence, or an entry that is not a real number (named
        ``"<name>[k]"``, 0-based).
    InvalidValueError
        For a count other than ``dof``, or an entry that is NaN, zero or negative.
    """
    if values is None:
        return (math.inf,) * dof
    if isinstance(values, np.ndarray):
        values = values.tolist() if values.ndim == 1 else values
    collection(values, name, f"{name} must be a sequence of {dof} numbers, got {shown(values)}")
    if len(values) != dof:
        raise InvalidValueError(
            name,
            len(values),
            f"{dof} entries",
            f"{name} must have exactly {dof} entries (one per joint), got {len(values)}",
        )
    limits = []
    for k, value in enumerate(values):
        number = real_number(value, f"{name}[{k}]", finite=False)
        if not number > 0:  # NaN, zero and negative numbers
            raise InvalidValueError(
                f"{name}[{k}]", value, f"a number > 0 ({unit}) or math.inf (no limit)"
            )
        limits.append(number)
    return tuple(limits)


_NOT_XML_CHARACTER = frozenset(
    [*range(0x00, 0x20), 0x7F, *range(0xD800, 0xE000), 0xFFFE, 0xFFFF]
)  # control characters, lone surrogates and non-characters: no XML attribute holds them


def xml_name(name: str, argument: str, what: str) -> str:
    """``name`` when an XML attribute (a URDF or MJCF name) can hold it.

    Parameters
    ----------
    name : str
        The name to check.
    argument : str
        The argument it came in as (``"joint_names"``).
    what : str
        What it names, for the message (``"joint 2"``).

    Returns
    -------
    str
        ``name``.

    Raises
    ------
    InvalidValueError
        Naming ``what`` and the first control character or lone surrogate.
    """
    bad = next((c for c in name if ord(c) in _NOT_XML_CHARACTER), None)
    if bad is not None:
        raise InvalidValueError(
            argument,
            name,
            "a name without control characters or lone surrogates",
            f"{what} is named {name!r}, which holds the character U+{ord(bad):04X} (a control "
            "character or a lone surrogate); an XML name cannot hold it",
        )
    return name


_DEVIATION_CHUNK = 65_536  # poses a pass: the (11, chunk) temporaries stay in cache


def _stack_se3_deviation(array: np.ndarray) -> np.ndarray:
    """The largest ``|deviation|`` of :func:`se3_deviations` of each finite pose of ``array``
    ``(N, 4, 4)``, ``(N,)``: the sums of the single-pose check, on entry arrays ``(chunk,)``
    (NumPy's batched 3x3 products and determinants cost some 2 us a pose)."""
    deviation = np.empty(len(array))
    for start in range(0, len(array), _DEVIATION_CHUNK):
        part = array[start : start + _DEVIATION_CHUNK]
        entries = np.ascontiguousarray(part.transpose(1, 2, 0))  # (4, 4, chunk)
        stacked = np.abs(np.stack(se3_deviations(entries)))
        deviation[start : start + len(part)] = stacked.max(axis=0)
    return deviation


def se3_stack(value: Any, name: str) -> tuple[np.ndarray, bool]:
    """``value`` as new float ``(N, 4, 4)`` rigid transforms, and whether it was one ``(4, 4)``.

    A single pose is checked by :func:`se3_array`; a stack ``(N, 4, 4)``, ``N >= 1``, is
    checked at once to the same tolerance, the message naming the first bad pose ``name[k]``.

    Raises
    ------
    InvalidValueError
        With "shape", "numerical", "finite" or "homogeneous" in the message.
    """
    expected = "a numerical 4x4 homogeneous transform or an (N, 4, 4) stack of them"
    if getattr(value, "free_symbols", None) or getattr(value, "is_Matrix", False):
        return se3_array(value, name)[None], True
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        message = f"{name} must be {expected}, got {shown(value)}"
        raise InvalidValueError(name, value, expected, message) from None
    if array.ndim == 2:
        return se3_array(array, name)[None], True
    if array.ndim != 3 or array.shape[1:] != (4, 4) or len(array) == 0:
        message = f"{name} must have shape (4, 4) or (N, 4, 4) with N >= 1, got {array.shape}"
        raise InvalidValueError(name, value, expected, message)
    if not is_finite(array):
        k = int(np.flatnonzero(~np.isfinite(array).all(axis=(1, 2)))[0])
        message = f"{name}[{k}] must be finite, got {array[k].tolist()}"
        raise InvalidValueError(f"{name}[{k}]", array[k].tolist(), expected, message)
    bad = np.flatnonzero(~(_stack_se3_deviation(array) <= SE3_TOLERANCE))
    if bad.size:
        k = int(bad[0])
        message = (
            f"{name}[{k}] must be a homogeneous transform in SE(3) (orthonormal rotation with "
            f"det +1, last row [0, 0, 0, 1], to {SE3_TOLERANCE:g}), got {array[k].tolist()}"
        )
        raise InvalidValueError(f"{name}[{k}]", array[k].tolist(), expected, message)
    return array, False
