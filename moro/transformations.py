"""Rotation matrices, homogeneous transformations and rotation parametrisations (SymPy).

Rotations are active and right-handed; angles are in radians unless ``deg=True``, in which case an
input angle is converted exactly as ``theta*pi/180``. Quaternions are scalar-first ``[w, x, y, z]``
4x1 columns with ``w >= 0``; rotation vectors are principal (``angle * axis``, angle in
``[0, pi]``). Every function returns mutable SymPy ``Matrix`` objects and keeps exact input exact;
floats given by the user stay floats.

Vector arguments are 3-vectors (4-vectors for quaternions): a list, a tuple, a ``(n, 1)`` column,
a ``(1, n)`` row or a 1-D NumPy array; they are normalised to columns.
"""

from __future__ import annotations

from typing import Any

from sympy import (
    Expr,
    Float,
    Matrix,
    S,
    SympifyError,
    atan2,
    cos,
    eye,
    pi,
    simplify,
    sin,
    sqrt,
    sympify,
)

from moro._model import checks
from moro._symbolic.zero_test import all_true, zero_state
from moro.errors import InvalidTypeError, InvalidValueError, MoroError

__all__ = [
    "axa2quat", "axa2rot", "dh", "eul2rot", "htm2rot", "htm2tra", "htmrot", "htmtra", "invhtm",
    "is_homogeneous_transform", "is_rotation_matrix", "quat2axa", "quat2rot", "rot", "rot2axa",
    "rot2eul", "rot2htm", "rot2quat", "rot2rotvec", "rotvec2rot", "rotx", "roty", "rotz", "rt2htm",
    "skew", "vex",
]  # fmt: skip

Scalar = Expr | int | float
MatrixLike = Any  # a SymPy Matrix, a nested sequence or a NumPy array

_PROPER_SEQUENCES = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
_TAIT_BRYAN_SEQUENCES = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}
_SMALL_ANGLE = 1e-4  # below this, rotvec2rot uses the Taylor series for float input
_SIMPLIFY_MAX_OPS = 40  # simplify() of larger exact numbers can take seconds: return them as is


# --- input checks (one helper per check, used everywhere) -------------------------------------


def _scalar(value: Any, name: str) -> Expr:
    """``value`` as a finite real scalar expression (:func:`moro._model.checks.real_expression`);
    lists, tuples, matrices and strings are refused with ``TypeError`` naming a scalar."""
    try:
        return checks.real_expression(value, name)
    except InvalidTypeError as error:
        raise InvalidTypeError(
            name,
            value,
            "a scalar",
            f"{name} must be a scalar (number or SymPy expression), got {value!r}",
        ) from error


def _angle(theta, deg: bool, name: str = "theta") -> Expr:
    """``theta`` in radians; from degrees the conversion is exact (evaluated for float input)."""
    theta = _scalar(theta, name)
    if not checks.flag(deg, "deg"):
        return theta
    radians = theta * pi / 180
    return radians.evalf() if theta.has(Float) else radians


def _matrix(value, name: str, expected: str = "convertible to a SymPy Matrix") -> Matrix:
    """``value`` as a fresh SymPy Matrix; ``TypeError`` when it cannot become one,
    ``ValueError`` naming the entry when one is ``nan`` or infinite."""
    try:
        matrix = Matrix(value)
    except (TypeError, ValueError, SympifyError) as error:
        raise InvalidTypeError(
            name, value, expected, f"{name} must be {expected}, got {type(value).__name__}"
        ) from error
    return checks.finite_entries(matrix, name)


def _square(value, n: int, name: str) -> Matrix:
    """``value`` as an ``n x n`` Matrix; ``ValueError`` naming the shape otherwise."""
    M = _matrix(value, name)
    if M.shape != (n, n):
        raise InvalidValueError(
            name,
            M.shape,
            f"a {n}x{n} matrix",
            f"{name} must be a {n}x{n} matrix, got shape {M.shape}",
        )
    return M


def _vector(value, name: str, n: int = 3) -> Matrix:
    """``value`` (list, tuple, column, row or 1-D array of ``n`` entries) as an ``n x 1`` column."""
    kind = f"a {n}D vector (list, tuple, {n}x1 column, 1x{n} row or 1-D array)"
    v = _matrix(value, name, kind)
    if v.shape not in ((n, 1), (1, n)):
        raise InvalidValueError(name, v.shape, kind, f"{name} must be {kind}, got shape {v.shape}")
    return v.reshape(n, 1)


def _tol(tol: Any) -> float:
    """``tol`` as a finite float greater than 0 (:func:`moro._model.checks.positive_number`)."""
    try:
        return checks.positive_number(tol, "tol")
    except InvalidValueError:
        raise InvalidValueError(
            "tol", tol, "greater than 0", f"tol must be greater than 0 (and finite), got {tol!r}"
        ) from None


def _euler_sequence(seq: Any) -> str:
    """``seq`` lower-cased, one of the 12 Euler sequences (:func:`moro._model.checks.choice`)."""
    return checks.choice(seq, "seq", _PROPER_SEQUENCES + _TAIT_BRYAN_SEQUENCES)


def _has_nonreal(M: Matrix) -> bool:
    return any(entry.is_extended_real is False for entry in M)


def _rotation_state(R: Matrix, tol: float) -> bool | None:
    """Tri-state SO(3) membership of a 3x3 Matrix: ``R^T R = I`` and ``det R = 1``."""
    if _has_nonreal(R):
        return False
    if all(e.is_number for e in R):  # the tolerance test needs floats only: evaluate once
        R = R.evalf()
    gram = R.T * R - eye(3)
    upper = (gram[i, j] for i in range(3) for j in range(i, 3))
    determinant = R.det(method="berkowitz") - 1
    return all_true(zero_state(e, tol) for e in (*upper, determinant))


def _rotation(R, tol: float, name: str = "R") -> Matrix:
    """``R`` as a 3x3 Matrix in SO(3); ``ValueError`` if not, or if it cannot be decided."""
    R = _square(R, 3, name)
    state = _rotation_state(R, tol)
    if state is False:
        raise InvalidValueError(
            name,
            R.tolist(),
            "a rotation matrix",
            f"{name} must be a rotation matrix (R^T R = I and det R = 1 within tol={tol}), "
            f"got {R.tolist()}",
        )
    if state is None:
        raise InvalidValueError(
            name,
            R.tolist(),
            "a matrix provably in SO(3)",
            f"{name}: membership in SO(3) is indeterminate for this symbolic matrix "
            f"(R^T R = I and det R = 1 could not be proven), got {R.tolist()}",
        )
    return R


def _negative(x) -> bool:
    """True only when ``x`` is known to be negative."""
    return x.is_negative is True


def _argmax(values) -> int:
    """Index of the largest of numeric ``values`` (the first one on ties)."""
    return max(range(len(values)), key=lambda m: float(values[m]))


def _finish(expr, floating: bool) -> Expr:
    """An output entry: evaluated for float input, simplified if small and exact, else as is."""
    expr = sympify(expr)
    if floating:
        return expr.evalf()
    if not expr.is_number or expr.is_Rational or (expr / pi).is_Rational:  # symbols, 1/2, pi/3
        return expr
    return simplify(expr) if expr.count_ops() <= _SIMPLIFY_MAX_OPS else expr


def _angle_out(angle, deg: bool) -> Expr:
    """An output angle, converted to degrees and evaluated as a float when ``deg``."""
    return (angle * 180 / pi).evalf() if checks.flag(deg, "deg") else angle


# --- elementary rotations and transforms -------------------------------------------------------


def _cos_sin(theta, deg: bool) -> tuple[Expr, Expr]:
    t = _angle(theta, deg)
    return cos(t), sin(t)


def rotx(theta: Scalar, deg: bool = False) -> Matrix:
    """Rotation by ``theta`` about x: rows ``[1,0,0], [0,c,-s], [0,s,c]``.

    Parameters
    ----------
    theta : scalar
        Angle, radians (degrees with ``deg=True``, converted exactly).
    deg : bool
        Take ``theta`` in degrees.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    TypeError
        When an argument is not a scalar.
    """
    c, s = _cos_sin(theta, deg)
    return Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def roty(theta: Scalar, deg: bool = False) -> Matrix:
    """Rotation by ``theta`` about y: rows ``[c,0,s], [0,1,0], [-s,0,c]``.

    Parameters
    ----------
    theta : scalar
        Angle, radians (degrees with ``deg=True``, converted exactly).
    deg : bool
        Take ``theta`` in degrees.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    TypeError
        When an argument is not a scalar.
    """
    c, s = _cos_sin(theta, deg)
    return Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rotz(theta: Scalar, deg: bool = False) -> Matrix:
    """Rotation by ``theta`` about z: rows ``[c,-s,0], [s,c,0], [0,0,1]``.

    Parameters
    ----------
    theta : scalar
        Angle, radians (degrees with ``deg=True``, converted exactly).
    deg : bool
        Take ``theta`` in degrees.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    TypeError
        When an argument is not a scalar.
    """
    c, s = _cos_sin(theta, deg)
    return Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


_ROTATIONS = {"x": rotx, "y": roty, "z": rotz}


def rot(theta: Scalar, axis: str = "z", deg: bool = False) -> Matrix:
    """Rotation by ``theta`` about ``axis`` (``"x"``, ``"y"`` or ``"z"``, case-insensitive).

    Parameters
    ----------
    theta : scalar
        Angle, radians (degrees with ``deg=True``, converted exactly).
    axis : str
        ``"x"``, ``"y"`` or ``"z"``.
    deg : bool
        Take ``theta`` in degrees.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    ValueError
        For another ``axis``.
    TypeError
        When an argument is not a scalar.
    """
    key = checks.choice(
        axis,
        "axis",
        tuple(_ROTATIONS),
        wrong_type=InvalidValueError,
        message=f"axis must be 'x', 'y' or 'z' (case-insensitive), got {axis!r}",
    )
    return _ROTATIONS[key](theta, deg)


def rot2htm(R: MatrixLike) -> Matrix:
    """4x4 homogeneous transform with rotation block ``R`` (3x3) and zero translation.

    SO(3) membership of ``R`` is not checked.

    Parameters
    ----------
    R : matrix_like, shape (3, 3)

    Returns
    -------
    Matrix, shape (4, 4)

    Raises
    ------
    ValueError
        When ``R`` is not 3x3.
    """
    return rt2htm(R, [0, 0, 0])


def rt2htm(R: MatrixLike, p: MatrixLike) -> Matrix:
    """4x4 homogeneous transform ``[R, p; 0 0 0 1]`` from a 3x3 ``R`` and a 3-vector ``p``.

    Parameters
    ----------
    R : matrix_like, shape (3, 3)
    p : 3-vector (list, tuple, 3x1, 1x3 or 1-D array)

    Returns
    -------
    Matrix, shape (4, 4)

    Raises
    ------
    ValueError
        For a wrong shape.
    TypeError
        When ``p`` cannot become a matrix.
    """
    H = eye(4)
    H[:3, :3] = _square(R, 3, "R")
    H[:3, 3] = _vector(p, "p")
    return H


def htm2rot(T: MatrixLike) -> Matrix:
    """Rotation block (top-left 3x3) of a 4x4 homogeneous transform ``T``.

    Parameters
    ----------
    T : matrix_like, shape (4, 4)

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    ValueError
        When ``T`` is not 4x4.
    """
    return _square(T, 4, "T")[:3, :3]


def htm2tra(T: MatrixLike) -> Matrix:
    """Translation column (3x1) of a 4x4 homogeneous transform ``T``.

    Parameters
    ----------
    T : matrix_like, shape (4, 4)

    Returns
    -------
    Matrix, shape (3, 1)

    Raises
    ------
    ValueError
        When ``T`` is not 4x4.
    """
    return _square(T, 4, "T")[:3, 3]


def htmtra(x: Scalar = 0, y: Scalar = 0, z: Scalar = 0) -> Matrix:
    """Pure translation by ``(x, y, z)``; each argument is a scalar.

    Parameters
    ----------
    x, y, z : scalar
        Translation (m).

    Returns
    -------
    Matrix, shape (4, 4)

    Raises
    ------
    TypeError
        When an argument is not a scalar.
    """
    return rt2htm(eye(3), [_scalar(x, "x"), _scalar(y, "y"), _scalar(z, "z")])


def htmrot(theta: Scalar, axis: str = "z", deg: bool = False) -> Matrix:
    """Pure rotation ``rot2htm(rot(theta, axis, deg))``.

    Parameters
    ----------
    theta : scalar
        Angle, radians (degrees with ``deg=True``, converted exactly).
    axis : str
        ``"x"``, ``"y"`` or ``"z"``.
    deg : bool
        Take ``theta`` in degrees.

    Returns
    -------
    Matrix, shape (4, 4)

    Raises
    ------
    ValueError
        For another ``axis``.
    """
    return rot2htm(rot(theta, axis, deg))


def dh(a: Scalar, alpha: Scalar, d: Scalar, theta: Scalar) -> Matrix:
    """Classic (standard) DH transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` of frame {i} in {i-1}.

    Rows ``[cθ, -sθcα, sθsα, a·cθ]``, ``[sθ, cθcα, -cθsα, a·sθ]``, ``[0, sα, cα, d]``,
    ``[0, 0, 0, 1]``: the closed form of the product of the motions of
    :func:`moro._model.dh_geometry.row_motions` (written out, so a float ``d`` such as ``0.0``
    stays as given).

    Parameters
    ----------
    a, alpha, d, theta : scalar
        Link length (m), twist (rad), offset (m) and joint angle (rad).

    Returns
    -------
    Matrix, shape (4, 4)

    Raises
    ------
    TypeError
        When an argument is not a scalar.
    """
    a, alpha, d = _scalar(a, "a"), _scalar(alpha, "alpha"), _scalar(d, "d")
    theta = _scalar(theta, "theta")
    ct, st = cos(theta), sin(theta)
    ca, sa = cos(alpha), sin(alpha)
    return Matrix(
        [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d],
            [0, 0, 0, 1],
        ]
    )


def invhtm(T: MatrixLike, *, tol: float = 1e-9) -> Matrix:
    """Rigid inverse ``[R^T, -R^T p; 0 0 0 1]`` of a transform ``T`` in SE(3).

    Numeric membership is checked within ``tol``; symbolic membership must be provable.

    Parameters
    ----------
    T : matrix_like, shape (4, 4)
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    Matrix, shape (4, 4)

    Raises
    ------
    ValueError
        When ``T`` is not 4x4, not in SE(3), or undecidable (``indeterminate``); or ``tol <= 0``.
    """
    T = _square(T, 4, "T")
    state = is_homogeneous_transform(T, tol=tol)
    if state is False:
        raise InvalidValueError(
            "T",
            T.tolist(),
            "a rigid transform in SE(3)",
            "T must be a rigid transform in SE(3) (rotation block in SO(3), last row "
            f"[0, 0, 0, 1], within tol={tol}), got {T.tolist()}",
        )
    if state is None:
        raise InvalidValueError(
            "T",
            T.tolist(),
            "a matrix provably in SE(3)",
            f"T: membership in SE(3) is indeterminate for this symbolic matrix, got {T.tolist()}",
        )
    Rt = T[:3, :3].T
    return rt2htm(Rt, -Rt * T[:3, 3])


# --- membership predicates ---------------------------------------------------------------------


def is_rotation_matrix(R: MatrixLike, *, tol: float = 1e-9) -> bool | None:
    """Whether ``R`` is in SO(3): True, False, or None when symbolic membership is undecidable.

    Numbers: every entry of ``R^T R - I`` and ``det R - 1`` within ``tol``. Symbols: both proven
    zero gives True, one provably non-zero gives False. Non-matrices and non-3x3 give False.

    Parameters
    ----------
    R : matrix_like
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    bool or None

    Raises
    ------
    TypeError
        When ``tol`` is not a real number.
    ValueError
        When ``tol <= 0``.
    """
    tol = _tol(tol)
    try:
        R = _square(R, 3, "R")
    except (TypeError, ValueError):
        return False
    return _rotation_state(R, tol)


def is_homogeneous_transform(T: MatrixLike, *, tol: float = 1e-9) -> bool | None:
    """Whether ``T`` is in SE(3): True, False, or None when symbolic membership is undecidable.

    The rotation block follows :func:`is_rotation_matrix`; the last row must be ``[0, 0, 0, 1]``
    (within ``tol`` for numbers). Non-4x4, non-real or non-finite numeric input gives False;
    input that cannot become a Matrix raises ``TypeError``.

    Parameters
    ----------
    T : matrix_like
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    bool or None

    Raises
    ------
    TypeError
        When ``T`` cannot become a Matrix or ``tol`` is not a real number.
    """
    tol = _tol(tol)
    try:
        T = _matrix(T, "T")
    except InvalidValueError:  # a nan or infinite entry: not a transform
        return False
    if T.shape != (4, 4) or _has_nonreal(T):
        return False
    last_row = (T[3, 0], T[3, 1], T[3, 2], T[3, 3] - 1)
    row_state = all_true(zero_state(e, tol) for e in last_row)
    if row_state is False:
        return False
    return all_true((row_state, _rotation_state(T[:3, :3], tol)))


# --- Euler angles ------------------------------------------------------------------------------


def eul2rot(
    phi: Scalar,
    theta: Scalar,
    psi: Scalar,
    seq: str = "zxz",
    deg: bool = False,
    intrinsic: bool = True,
) -> Matrix:
    """Rotation from Euler angles about the axes of ``seq`` (any of the 12 sequences).

    Intrinsic (moving axes): ``rot(phi, seq[0]) rot(theta, seq[1]) rot(psi, seq[2])``.
    Extrinsic (fixed axes, in order): ``rot(psi, seq[2]) rot(theta, seq[1]) rot(phi, seq[0])``.

    Parameters
    ----------
    phi, theta, psi : scalar
        The three angles, radians (degrees with ``deg``).
    seq : str
        One of the 12 sequences, case-insensitive.
    deg : bool
        Angles in degrees.
    intrinsic : bool
        Moving (True) or fixed axes.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    TypeError
        For a non-string ``seq`` or a non-bool ``intrinsic``.
    ValueError
        For an unknown ``seq``.
    """
    seq = _euler_sequence(seq)
    intrinsic = checks.flag(intrinsic, "intrinsic")
    angles = zip((phi, theta, psi), ("phi", "theta", "psi"), seq)
    first, middle, last = (rot(_angle(a, deg, name), axis) for a, name, axis in angles)
    return first * middle * last if intrinsic else last * middle * first


def _cross_index(a: int, b: int) -> tuple[int, int]:
    """``(l, s)`` with ``e_a x e_b = s e_l`` for two different axis indices."""
    return 3 - a - b, (1 if (b - a) % 3 == 1 else -1)


def _singular_sign(value, tol: float) -> int:
    """``+1`` or ``-1`` if ``value`` is (within tol, or provably) ``+-1``, else 0."""
    for sign in (1, -1):
        if zero_state(value - sign, tol) is True:
            return sign
    return 0


def _intrinsic_euler(R: Matrix, seq: str, tol: float, last_carries: bool) -> list[tuple]:
    """Solutions ``(phi, theta, psi)`` of ``R = R_i(phi) R_j(theta) R_m(psi)`` for ``seq = ijm``.

    In the singular case one solution is returned; the outer angle that is not carrying the
    rotation (``psi``, or ``phi`` when ``last_carries``) is exactly 0.
    """
    i, j, m = (_AXIS_INDEX[c] for c in seq)
    other, eps = _cross_index(i, j)
    proper = i == m
    floating = R.has(Float)

    if proper:
        cos_theta, sin_theta = R[i, i], sqrt(R[i, j] ** 2 + R[i, other] ** 2)
        sign = _singular_sign(cos_theta, tol)
        middle = S.Zero if sign == 1 else pi
    else:
        sin_theta, cos_theta = eps * R[i, m], sqrt(R[i, i] ** 2 + R[i, j] ** 2)
        sign = _singular_sign(sin_theta, tol)
        middle = sign * pi / 2
    if sign:
        if last_carries:  # R = R_j(theta) R_m(psi): row j of R is row j of R_m(psi)
            l2, s2 = _cross_index(m, j)
            angles = (S.Zero, middle, atan2(-s2 * R[j, l2], R[j, j]))
        else:  # R = R_i(phi) R_j(theta): column j of R is column j of R_i(phi)
            angles = (atan2(eps * R[other, j], R[j, j]), middle, S.Zero)
        return [tuple(_finish(a, floating) for a in angles)]
    if proper:
        first = atan2(R[j, i], -eps * R[other, i]), atan2(-R[j, i], eps * R[other, i])
        last = atan2(R[i, j], eps * R[i, other]), atan2(-R[i, j], -eps * R[i, other])
        middles = atan2(sin_theta, cos_theta), -atan2(sin_theta, cos_theta)
    else:
        first = atan2(-eps * R[j, m], R[m, m]), atan2(eps * R[j, m], -R[m, m])
        last = atan2(-eps * R[i, j], R[i, i]), atan2(eps * R[i, j], -R[i, i])
        middles = atan2(sin_theta, cos_theta), atan2(sin_theta, -cos_theta)
    return [tuple(_finish(a, floating) for a in angles) for angles in zip(first, middles, last)]


def rot2eul(
    R: MatrixLike,
    seq: str = "zxz",
    deg: bool = False,
    intrinsic: bool = True,
    tol: float = 1e-9,
) -> list[tuple]:
    """Euler angles ``(phi, theta, psi)`` of a rotation, in the convention of :func:`eul2rot`.

    Returns a list: two solutions in general (the first with its middle angle in ``[0, pi]`` for
    proper sequences or ``[-pi/2, pi/2]`` for Tait-Bryan ones, then the mirrored one), one in the
    singular case (third angle exactly 0, the first carrying the rotation). Angles are ``atan2``
    values in ``(-pi, pi]``, in degrees evaluated as floats when ``deg``.

    Parameters
    ----------
    R : matrix_like, shape (3, 3)
        A rotation matrix.
    seq : str
        One of the 12 sequences, case-insensitive.
    deg : bool
        Return degrees (evaluated).
    intrinsic : bool
        Moving (True) or fixed axes.
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    list of tuple
        ``(phi, theta, psi)`` solutions.

    Raises
    ------
    ValueError
        When ``R`` is not 3x3, not in SO(3) within ``tol`` or undecidable (``indeterminate``),
        or when ``tol <= 0``.
    TypeError
        For a bad ``seq``, ``intrinsic`` or ``tol`` type.
    """
    seq = _euler_sequence(seq)
    intrinsic = checks.flag(intrinsic, "intrinsic")
    tol = _tol(tol)
    R = _rotation(R, tol)
    if intrinsic:
        solutions = _intrinsic_euler(R, seq, tol, last_carries=False)
    else:  # extrinsic abc with (phi, theta, psi) is intrinsic cba with (psi, theta, phi)
        solutions = [s[::-1] for s in _intrinsic_euler(R, seq[::-1], tol, last_carries=True)]
    return [tuple(_angle_out(a, deg) for a in s) for s in solutions]


# --- axis-angle, quaternions, rotation vectors -------------------------------------------------


def _unit_axis(k) -> Matrix:
    """``k`` normalised; a zero axis is rejected, a symbolic one of undecidable norm accepted."""
    k = _vector(k, "k")
    norm_squared = k.dot(k)
    if norm_squared.is_zero:
        raise InvalidValueError(
            "k",
            list(k),
            "a non-zero vector",
            f"k must be a non-zero vector (rotation axis), got zero vector {list(k)}",
        )
    return k / sqrt(norm_squared)


def _canonical(q: Matrix) -> Matrix:
    """Quaternion with ``w >= 0`` (``-q`` if ``w`` is known to be negative)."""
    return -q if _negative(q[0]) else q


def _quaternion(q, tol: float) -> Matrix:
    """``q`` as a 4x1 real quaternion of norm ``> tol``, canonical (``w >= 0``), not normalised."""
    q = _vector(q, "q", n=4)
    if _has_nonreal(q):
        raise InvalidValueError(
            "q", list(q), "real components", f"q must have real components, got {list(q)}"
        )
    norm = sqrt(q.dot(q))
    if norm.is_zero or (norm.is_number and float(norm) <= tol):
        raise InvalidValueError(
            "q",
            list(q),
            "a non-zero quaternion",
            f"q must be a non-zero quaternion (norm > tol={tol}), got {list(q)}",
        )
    return _canonical(q)


def _axis_angle(R: Matrix) -> tuple[Matrix, Expr]:
    """Unit axis and principal angle in ``[0, pi]`` of a validated rotation ``R``.

    ``v = vex(R - R^T) = 2 sin(angle) k`` gives the axis unless the angle is past ``pi/2``; there
    the symmetric part ``(R + R^T)/2 - cos(angle) I = (1 - cos(angle)) k k^T`` is used (its
    largest diagonal column), with the sign of ``k`` taken from ``v``.
    """
    v = Matrix([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = (R.trace() - 1) / 2
    s = sqrt(v.dot(v)) / 2
    if all(e.is_zero for e in v) and not _negative(c):
        return Matrix([1, 0, 0]), S.Zero
    if _negative(c):
        B = (R + R.T) / 2 - c * eye(3)
        col = _argmax([B[0, 0], B[1, 1], B[2, 2]])
        k = B[:, col] / sqrt((1 - c) * B[col, col])
        if _negative(k.dot(v)):
            k = -k
    else:
        k = v / (2 * s)
    floating = R.has(Float)
    return k.applyfunc(lambda e: _finish(e, floating)), _finish(atan2(s, c), floating)


def rot2axa(R: MatrixLike, deg: bool = False, tol: float = 1e-9) -> tuple[Matrix, Expr]:
    """``(axis, angle)`` of a rotation: unit axis (3x1) and principal angle in ``[0, pi]``.

    The identity gives axis ``[1, 0, 0]`` and angle 0; ``deg`` returns the angle in degrees
    (evaluated). Angles near ``pi`` use the symmetric part of ``R`` for a stable axis.

    Parameters
    ----------
    R : matrix_like, shape (3, 3)
        A rotation matrix.
    deg : bool
        Return the angle in degrees.
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    tuple
        ``(axis, angle)``: Matrix (3, 1) and scalar.

    Raises
    ------
    ValueError
        When ``R`` is not 3x3, not in SO(3) within ``tol`` or undecidable (``indeterminate``),
        or when ``tol <= 0``.
    """
    axis, angle = _axis_angle(_rotation(R, _tol(tol)))
    return axis, _angle_out(angle, deg)


def axa2rot(k: MatrixLike, theta: Scalar, deg: bool = False) -> Matrix:
    """Rodrigues' formula ``I + sin(theta) K + (1 - cos(theta)) K^2``, ``K = skew(k/|k|)``.

    Parameters
    ----------
    k : 3-vector (list, tuple, 3x1, 1x3 or 1-D array)
        The axis (normalised here).
    theta : scalar
        Angle, radians (degrees with ``deg=True``, converted exactly).
    deg : bool
        Take ``theta`` in degrees.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    ValueError
        For a zero axis or a wrong shape.
    TypeError
        When ``k`` cannot become a matrix.
    """
    K = skew(_unit_axis(k))
    t = _angle(theta, deg)
    return eye(3) + sin(t) * K + (1 - cos(t)) * K * K


def axa2quat(k: MatrixLike, theta: Scalar, deg: bool = False) -> Matrix:
    """Unit quaternion ``[cos(theta/2), k/|k| sin(theta/2)]`` (4x1), made canonical (``w >= 0``).

    Parameters
    ----------
    k : 3-vector (list, tuple, 3x1, 1x3 or 1-D array)
        The axis (normalised here).
    theta : scalar
        Angle, radians (degrees with ``deg=True``, converted exactly).
    deg : bool
        Take ``theta`` in degrees.

    Returns
    -------
    Matrix, shape (4, 1)

    Raises
    ------
    ValueError
        For a zero axis or a wrong shape.
    TypeError
        When ``k`` cannot become a matrix.
    """
    axis = _unit_axis(k)
    t = _angle(theta, deg)
    return _canonical(Matrix([cos(t / 2), *(axis * sin(t / 2))]))


def quat2axa(q: MatrixLike, deg: bool = False, *, tol: float = 1e-9) -> tuple[Matrix, Expr]:
    """``(axis, angle)`` of a quaternion ``[w, x, y, z]``, made canonical (``w >= 0``) first.

    The angle ``2 atan2(|(x, y, z)|, w)`` is in ``[0, pi]``; the identity gives axis ``[1,0,0]``.

    Parameters
    ----------
    q : 4-vector (list, tuple, 4x1, 1x4 or 1-D array)
    deg : bool
        Return the angle in degrees.
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    tuple
        ``(axis, angle)``: Matrix (3, 1) and scalar.

    Raises
    ------
    ValueError
        For a zero, non-real or wrongly shaped quaternion, or ``tol <= 0``.
    TypeError
        When ``q`` cannot become a matrix.
    """
    q = _quaternion(q, _tol(tol))
    v = q[1:, 0]
    if all(e.is_zero for e in v):
        return Matrix([1, 0, 0]), _angle_out(S.Zero, deg)
    norm = sqrt(v.dot(v))
    floating = q.has(Float)
    axis = (v / norm).applyfunc(lambda e: _finish(e, floating))
    return axis, _angle_out(_finish(2 * atan2(norm, q[0]), floating), deg)


def quat2rot(q: MatrixLike, *, tol: float = 1e-9) -> Matrix:
    """Rotation of a quaternion ``[w, x, y, z]``: ``I + 2 (w V + V^2) / |q|^2``, ``V = skew(x..z)``.

    ``q`` is normalised (through ``|q|^2``), so ``q`` and ``-q`` give the same matrix.

    Parameters
    ----------
    q : 4-vector (list, tuple, 4x1, 1x4 or 1-D array)
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    ValueError
        For a norm ``<= tol``, non-real components, a wrong shape or ``tol <= 0``.
    TypeError
        When ``q`` cannot become a matrix.
    """
    q = _quaternion(q, _tol(tol))
    V = skew(q[1:, 0])
    return eye(3) + 2 * (q[0] * V + V * V) / q.dot(q)


def rot2quat(R: MatrixLike, tol: float = 1e-9) -> Matrix:
    """Canonical unit quaternion ``[w, x, y, z]`` (4x1, ``w >= 0``) of a rotation.

    Numeric input takes the largest of ``4w^2 = 1 + tr R``, ``4x^2 = 1 + 2 R_00 - tr R``, ... and
    divides the off-diagonal combinations ``4 q_a q_b`` by it (stable); symbolic input uses ``w``.

    Parameters
    ----------
    R : matrix_like, shape (3, 3)
        A rotation matrix.
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    Matrix, shape (4, 1)

    Raises
    ------
    ValueError
        When ``R`` is not 3x3, not in SO(3) within ``tol`` or undecidable (``indeterminate``),
        or when ``tol <= 0``.
    """
    R = _rotation(R, _tol(tol))
    tr = R.trace()
    squares4 = [1 + tr, 1 + 2 * R[0, 0] - tr, 1 + 2 * R[1, 1] - tr, 1 + 2 * R[2, 2] - tr]
    big = _argmax(squares4) if all(e.is_number for e in squares4) else 0
    antisymmetric = (R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1])

    def four_product(a: int, b: int):  # 4 q_a q_b for a < b
        return antisymmetric[b - 1] if a == 0 else R[a - 1, b - 1] + R[b - 1, a - 1]

    r = sqrt(squares4[big]) / 2
    q = Matrix([r if b == big else four_product(*sorted((big, b))) / (4 * r) for b in range(4)])
    return _canonical(q).applyfunc(lambda e: _finish(e, R.has(Float)))


def rotvec2rot(phi: MatrixLike) -> Matrix:
    """Exponential map ``I + (sin t / t) K + ((1 - cos t) / t^2) K^2``, ``K = skew(phi)``.

    ``t = |phi|``. The zero vector gives exactly ``eye(3)``; float input with ``t < 1e-4`` uses
    the Taylor series of both coefficients (no division by the vanishing angle).

    Parameters
    ----------
    phi : 3-vector (list, tuple, 3x1, 1x3 or 1-D array)
        ``angle * axis``, radians.

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    ValueError
        For non-finite or complex components or a wrong shape.
    TypeError
        When ``phi`` cannot become a matrix.
    """
    v = _vector(phi, "phi")
    try:
        for k, entry in enumerate(v):
            checks.real_expression(entry, f"phi[{k}]")
    except MoroError as error:
        raise InvalidValueError(
            "phi",
            list(v),
            "finite real components",
            f"phi must have finite real components, got {list(v)}",
        ) from error
    if all(e.is_zero for e in v):
        return eye(3)
    K = skew(v)
    t2 = v.dot(v)
    if v.has(Float) and t2.is_number and float(t2) < _SMALL_ANGLE**2:
        a = 1 - t2 / 6 + t2**2 / 120
        b = S.Half - t2 / 24 + t2**2 / 720
    else:
        t = sqrt(t2)
        a, b = sin(t) / t, (1 - cos(t)) / t2
    return eye(3) + a * K + b * K * K


def rot2rotvec(R: MatrixLike, tol: float = 1e-9) -> Matrix:
    """Principal rotation vector ``angle * axis`` (3x1, angle in ``[0, pi]``) of a rotation.

    The identity gives ``zeros(3, 1)``.

    Parameters
    ----------
    R : matrix_like, shape (3, 3)
        A rotation matrix.
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    Matrix, shape (3, 1)

    Raises
    ------
    ValueError
        When ``R`` is not 3x3, not in SO(3) within ``tol`` or undecidable (``indeterminate``),
        or when ``tol <= 0``.
    """
    axis, angle = _axis_angle(_rotation(R, _tol(tol)))
    return axis * angle


def skew(u: MatrixLike) -> Matrix:
    """Skew-symmetric matrix of a 3-vector: ``[[0,-uz,uy],[uz,0,-ux],[-uy,ux,0]]``.

    Parameters
    ----------
    u : 3-vector (list, tuple, 3x1, 1x3 or 1-D array)

    Returns
    -------
    Matrix, shape (3, 3)

    Raises
    ------
    ValueError
        For a wrong shape.
    TypeError
        When ``u`` cannot become a matrix.
    """
    x, y, z = _vector(u, "u")
    return Matrix([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def vex(S: MatrixLike, *, tol: float = 1e-9) -> Matrix:
    """Inverse of :func:`skew`: ``[S_21, S_02, S_10]`` (3x1) of a skew-symmetric 3x3 ``S``.

    Numbers: ``S + S^T`` must vanish within ``tol``; symbols: skew symmetry must be provable.

    Parameters
    ----------
    S : matrix_like, shape (3, 3)
    tol : float
        Numeric tolerance, > 0.

    Returns
    -------
    Matrix, shape (3, 1)

    Raises
    ------
    ValueError
        When ``S`` is not 3x3, not skew-symmetric, or its symmetry cannot be established.
    TypeError
        When ``S`` cannot become a matrix.
    """
    tol = _tol(tol)
    S_ = _square(S, 3, "S")
    state = all_true(zero_state(e, tol) for e in (S_ + S_.T))
    if state is False:
        raise InvalidValueError(
            "S",
            S_.tolist(),
            "skew-symmetric",
            f"S must be skew-symmetric (S + S^T = 0 within tol={tol}), got {S_.tolist()}",
        )
    if state is None:
        raise InvalidValueError(
            "S",
            S_.tolist(),
            "provably skew-symmetric",
            f"S: skew symmetry could not be established, got {S_.tolist()}",
        )
    return Matrix([S_[2, 1], S_[0, 2], S_[1, 0]])
