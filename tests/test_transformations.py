"""Tests of moro.transformations (contract sections 1.2 and 5).

Independent answers: the closed-form rows of the contract, SciPy's ``Rotation`` (quaternions,
rotation vectors, Euler angles, matrices) on seeded random rotations, and reconstruction of the
input (round trips), exact for exact input.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy
from scipy.spatial.transform import Rotation
from sympy import Float, I, Matrix, Rational, Symbol, cos, expand, eye, pi, simplify, sin, sqrt

import moro.transformations as tr
from moro.abc import q1, q2
from moro.transformations import (
    axa2quat,
    axa2rot,
    dh,
    eul2rot,
    htm2rot,
    htm2tra,
    htmrot,
    htmtra,
    invhtm,
    is_homogeneous_transform,
    is_rotation_matrix,
    quat2axa,
    quat2rot,
    rot,
    rot2axa,
    rot2eul,
    rot2htm,
    rot2quat,
    rot2rotvec,
    rotvec2rot,
    rotx,
    roty,
    rotz,
    rt2htm,
    skew,
    vex,
)

PROPER = ("xyx", "xzx", "yxy", "yzy", "zxz", "zyz")
TAIT_BRYAN = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
SEQUENCES = PROPER + TAIT_BRYAN
CONVENTIONS = (True, False)
RNG_SEED = 20250611
NEAR_PI = 3.14159264
NEAR_ZERO = 1e-6


def to_numpy(M) -> np.ndarray:
    return np.array(Matrix(M).evalf(), dtype=float)


def has_float(obj) -> bool:
    items = obj if isinstance(obj, (list, tuple)) else [obj]
    return any(sympy.sympify(x).has(Float) for x in items)


def exactly_equal(A, B) -> bool:
    return all(expand(e) == 0 or simplify(e) == 0 for e in Matrix(A) - Matrix(B))


def scipy_seq(seq: str, intrinsic: bool) -> str:
    return seq.upper() if intrinsic else seq


def angle_difference(a, b) -> float:
    return abs((float(a) - float(b) + math.pi) % (2 * math.pi) - math.pi)


def random_rotations(n: int, seed: int = RNG_SEED) -> np.ndarray:
    return Rotation.random(n, rng=np.random.default_rng(seed)).as_matrix()


# --- module surface -----------------------------------------------------------------------------


def test_all_has_exactly_the_26_contract_names():
    expected = {
        "rotx", "roty", "rotz", "rot", "dh", "htmtra", "htmrot", "rot2htm", "rt2htm", "htm2rot",
        "htm2tra", "invhtm", "is_rotation_matrix", "is_homogeneous_transform", "eul2rot",
        "rot2eul", "rot2axa", "axa2rot", "axa2quat", "quat2axa", "quat2rot", "rot2quat",
        "rotvec2rot", "rot2rotvec", "skew", "vex",
    }  # fmt: skip
    assert len(tr.__all__) == 26
    assert set(tr.__all__) == expected
    assert all(callable(getattr(tr, name)) for name in tr.__all__)


@pytest.mark.parametrize(
    "call",
    [
        lambda: rotx(q1), lambda: rot(q1, "y"), lambda: dh(1, 2, 3, q1), lambda: htmtra(1, 2, 3),
        lambda: htmrot(q1), lambda: rot2htm(eye(3)), lambda: rt2htm(eye(3), [1, 2, 3]),
        lambda: htm2rot(eye(4)), lambda: htm2tra(eye(4)), lambda: invhtm(eye(4)),
        lambda: eul2rot(1, 2, 3), lambda: axa2rot([0, 0, 1], 1), lambda: axa2quat([1, 0, 0], 1),
        lambda: quat2rot([1, 0, 0, 0]), lambda: rot2quat(eye(3)), lambda: rotvec2rot([1, 2, 3]),
        lambda: rot2rotvec(eye(3)), lambda: skew([1, 2, 3]), lambda: vex(skew([1, 2, 3])),
    ],
)  # fmt: skip
def test_matrix_results_are_mutable_sympy_matrices(call):
    result = call()
    assert isinstance(result, sympy.MutableDenseMatrix)


def test_axis_angle_results_are_tuples_of_matrix_and_angle():
    for result in (rot2axa(rotz(1)), quat2axa([1, 0, 0, 1])):
        assert isinstance(result, tuple) and len(result) == 2
        assert isinstance(result[0], sympy.MutableDenseMatrix) and result[0].shape == (3, 1)


# --- elementary rotations and transforms ------------------------------------------------------


def test_rotz_in_degrees_is_exact():
    assert rotz(45, deg=True)[0, 0] == sqrt(2) / 2
    assert rotx(90, deg=True) == Matrix([[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    assert not has_float(list(rotz(30, deg=True)))


def test_float_degrees_are_evaluated():
    assert float(rotz(30.0, deg=True)[0, 0]) == pytest.approx(math.sqrt(3) / 2, abs=1e-15)
    assert rotz(30.0, deg=True)[0, 0].is_Float


def test_numpy_scalars_are_accepted():
    assert rotx(np.float64(0.5)) == rotx(0.5)
    assert rotz(np.int64(90), deg=True) == rotz(pi / 2)
    assert dh(np.int32(1), 0, np.float64(2.0), 0)[:3, 3] == Matrix([1, 0, 2.0])
    assert htmtra(np.float64(1.5))[0, 3] == 1.5
    assert is_rotation_matrix(eye(3), tol=np.float64(1e-6)) is True
    with pytest.raises(TypeError, match="scalar"):
        htmtra(np.array([1, 2, 3]))


def test_elementary_rotations_match_contract_rows():
    c, s = cos(q1), sin(q1)
    assert rotx(q1) == Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    assert roty(q1) == Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    assert rotz(q1) == Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.mark.parametrize("axis, expected", [("x", rotx), ("Y", roty), ("z", rotz)])
def test_rot_dispatches_case_insensitively(axis, expected):
    assert rot(q1, axis) == expected(q1)
    assert rot(30, axis, deg=True) == expected(pi / 6)


def test_rot_against_scipy():
    for axis in "xyz":
        assert np.allclose(to_numpy(rot(0.7, axis)), Rotation.from_euler(axis, 0.7).as_matrix())


def test_dh_equals_product_of_elementary_transforms():
    a, alpha, d, theta = sympy.symbols("a alpha d theta", real=True)
    product = htmrot(theta, "z") * htmtra(z=d) * htmtra(x=a) * htmrot(alpha, "x")
    assert simplify(dh(a, alpha, d, theta) - product) == sympy.zeros(4, 4)


def test_htmtra_translates_and_rejects_non_scalars():
    assert htmtra(1, 2, 3)[:3, 3] == Matrix([1, 2, 3])
    assert htmtra(z=5) == Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 5], [0, 0, 0, 1]])
    with pytest.raises(TypeError):
        htmtra(1, 2, 3, 4)
    with pytest.raises(TypeError):
        htmtra(w=1)


def test_rt2htm_htm2rot_htm2tra_round_trip():
    R, p = rotz(q1), Matrix([1, q2, 3])
    T = rt2htm(R, p)
    assert T[3, :] == Matrix([[0, 0, 0, 1]])
    assert htm2rot(T) == R and htm2tra(T) == p
    assert rot2htm(R) == rt2htm(R, [0, 0, 0])
    assert rot2htm([[2, 0, 0], [0, 1, 0], [0, 0, 1]])[0, 0] == 2  # SO(3) is not checked


@pytest.mark.parametrize(
    "form",
    [[1, 2, 3], (1, 2, 3), Matrix([1, 2, 3]), Matrix([[1, 2, 3]]), np.array([1, 2, 3])],
    ids=["list", "tuple", "column", "row", "numpy"],
)
def test_three_vector_forms_are_accepted(form):
    assert rt2htm(eye(3), form)[:3, 3] == Matrix([1, 2, 3])
    assert skew(form) == Matrix([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    assert axa2rot(form, 0) == eye(3)


def test_invhtm_numeric_and_symbolic():
    T = rt2htm(rotz(pi / 3) * rotx(pi / 4), [1, -2, 3])
    assert exactly_equal(T * invhtm(T), eye(4))
    Tf = T.evalf()
    assert np.allclose(to_numpy(invhtm(Tf)), np.linalg.inv(to_numpy(Tf)), atol=1e-14)
    a, d = sympy.symbols("a d", real=True)
    Ts = dh(a, pi / 2, d, q1)
    assert simplify(Ts * invhtm(Ts) - eye(4)) == sympy.zeros(4, 4)
    assert not has_float(list(invhtm(T)))


# --- membership predicates --------------------------------------------------------------------


def test_is_rotation_matrix_tri_state():
    assert is_rotation_matrix(rotz(q1)) is True
    assert is_rotation_matrix(rotz(q1) * rotx(q2) * roty(q1 + q2)) is True
    assert is_rotation_matrix(Matrix(3, 3, sympy.symbols("r:9"))) is None
    assert is_rotation_matrix([[1, 0], [0, 1]]) is False
    assert is_rotation_matrix("not a matrix") is False
    assert is_rotation_matrix(2 * rotz(q1)) is False  # the (0, 0) entry of R^T R - I is 3
    assert is_rotation_matrix(np.diag([1.0, 1.0, -1.0])) is False  # det -1
    assert (
        is_rotation_matrix(Matrix([[1, 0, 0], [0, cos(I), -sin(I)], [0, sin(I), cos(I)]])) is False
    )


def test_is_rotation_matrix_honours_tol():
    R = to_numpy(rotz(0.3)) + 1e-7
    assert is_rotation_matrix(R) is False
    assert is_rotation_matrix(R, tol=1e-5) is True
    assert is_rotation_matrix(random_rotations(1)[0]) is True


def test_is_homogeneous_transform_tri_state():
    a, d = sympy.symbols("a d", real=True)
    assert is_homogeneous_transform(dh(a, q2, d, q1)) is True
    assert is_homogeneous_transform(rt2htm(Matrix(3, 3, sympy.symbols("r:9")), [1, 2, 3])) is None
    assert is_homogeneous_transform(eye(3)) is False
    T = eye(4)
    T[3, 0] = 1e-7
    assert is_homogeneous_transform(T) is False
    assert is_homogeneous_transform(T, tol=1e-6) is True
    T = eye(4)
    T[0, 3] = I
    assert is_homogeneous_transform(T) is False
    with pytest.raises(TypeError):
        is_homogeneous_transform(object())


# --- Euler angles -----------------------------------------------------------------------------

EXACT_SAMPLES = [(pi / 3, pi / 4, -2 * pi / 3), (-5 * pi / 6, 2 * pi / 3, pi / 6)]


def check_solutions(R, solutions, seq, intrinsic, exact):
    assert isinstance(solutions, list) and all(isinstance(s, tuple) for s in solutions)
    for angles in solutions:
        back = eul2rot(*angles, seq=seq, intrinsic=intrinsic)
        if exact:
            assert not has_float(list(angles))
            assert exactly_equal(back, R)
        else:
            assert np.allclose(to_numpy(back), to_numpy(R), atol=1e-9, rtol=0)


def check_general_pair(solutions, seq):
    assert len(solutions) == 2
    (phi1, th1, psi1), (phi2, th2, psi2) = solutions
    if seq in PROPER:
        assert 0 <= float(th1) <= math.pi
        assert float(th2) == pytest.approx(-float(th1), abs=1e-12)
    else:
        assert -math.pi / 2 <= float(th1) <= math.pi / 2
        mirrored = math.atan2(math.sin(float(th1)), -math.cos(float(th1)))
        assert float(th2) == pytest.approx(mirrored, abs=1e-12)
    for angle in (phi1, th1, psi1, phi2, th2, psi2):
        assert -math.pi - 1e-12 < float(angle) <= math.pi + 1e-12


@pytest.mark.parametrize("intrinsic", CONVENTIONS)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_euler_round_trip_exact(seq, intrinsic):
    for angles in EXACT_SAMPLES:
        R = eul2rot(*angles, seq=seq, intrinsic=intrinsic)
        solutions = rot2eul(R, seq=seq, intrinsic=intrinsic)
        check_general_pair(solutions, seq)
        check_solutions(R, solutions, seq, intrinsic, exact=True)


@pytest.mark.parametrize("intrinsic", CONVENTIONS)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_euler_round_trip_float_and_scipy(seq, intrinsic):
    rng = np.random.default_rng(RNG_SEED)
    middle = (0.2, 2.9) if seq in PROPER else (-1.4, 1.4)
    samples = [(rng.uniform(-3, 3), rng.uniform(*middle), rng.uniform(-3, 3)) for _ in range(3)]
    samples.append((NEAR_PI, 1.0, NEAR_ZERO))
    for angles in samples:
        R = eul2rot(*angles, seq=seq, intrinsic=intrinsic)
        expected = Rotation.from_euler(scipy_seq(seq, intrinsic), angles).as_matrix()
        assert np.allclose(to_numpy(R), expected, atol=1e-14)
        solutions = rot2eul(R, seq=seq, intrinsic=intrinsic)
        check_general_pair(solutions, seq)
        check_solutions(R, solutions, seq, intrinsic, exact=False)
        assert all(angle.is_Float for angle in solutions[0])
        scipy_angles = Rotation.from_matrix(expected).as_euler(scipy_seq(seq, intrinsic))
        for ours, theirs in zip(solutions[0], scipy_angles):
            assert angle_difference(ours, theirs) < 1e-9


def singular_middles(seq):
    return (0, pi) if seq in PROPER else (pi / 2, -pi / 2)


@pytest.mark.parametrize("intrinsic", CONVENTIONS)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_euler_singular_exact(seq, intrinsic):
    for middle in singular_middles(seq):
        R = eul2rot(pi / 3, middle, pi / 6, seq=seq, intrinsic=intrinsic)
        solutions = rot2eul(R, seq=seq, intrinsic=intrinsic)
        assert len(solutions) == 1
        _phi, theta, psi = solutions[0]
        assert theta == middle and psi == 0
        check_solutions(R, solutions, seq, intrinsic, exact=True)


@pytest.mark.parametrize("intrinsic", CONVENTIONS)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_euler_singular_float(seq, intrinsic):
    for middle in singular_middles(seq):
        nearly = float(middle) + (1e-12 if float(middle) <= 0 else -1e-12)
        R = eul2rot(0.4, nearly, -2.5, seq=seq, intrinsic=intrinsic)
        solutions = rot2eul(R, seq=seq, intrinsic=intrinsic)
        assert len(solutions) == 1
        _phi, theta, psi = solutions[0]
        assert float(theta) == float(middle) and psi == 0
        check_solutions(R, solutions, seq, intrinsic, exact=False)


def test_euler_singular_uses_tol_on_the_cosine():
    # cos(1e-6) is within 1e-9 of 1: singular by the contract; a smaller tol sees two solutions.
    R = eul2rot(0.3, 1e-6, 0.5)
    assert len(rot2eul(R)) == 1
    assert len(rot2eul(R, tol=1e-14)) == 2
    check_solutions(R, rot2eul(R, tol=1e-14), "zxz", True, exact=False)


def test_euler_intrinsic_and_extrinsic_definitions():
    a, b, c = sympy.symbols("a b c", real=True)
    assert eul2rot(a, b, c, "zyx") == rotz(a) * roty(b) * rotx(c)
    assert eul2rot(a, b, c, "xyz", intrinsic=False) == rotz(c) * roty(b) * rotx(a)
    assert eul2rot(a, b, c, "ZXZ") == eul2rot(a, b, c, "zxz")
    assert eul2rot(30, 45, 60, "xyz", deg=True) == eul2rot(pi / 6, pi / 4, pi / 3, "xyz")


def test_rot2eul_recovers_rational_angles_exactly():
    # atan2 of the entries is atan(tan(1/7))-like until simplified: the result must be 1/7 itself
    angles = (Rational(1, 7), Rational(2, 5), Rational(-1, 3))
    assert rot2eul(eul2rot(*angles))[0] == angles
    assert rot2eul(eul2rot(*angles, "yxz", intrinsic=False), "yxz", intrinsic=False)[0] == angles


def test_rot2eul_degrees_are_floats():
    solutions = rot2eul(eul2rot(30, 45, 60, deg=True), deg=True)
    assert all(angle.is_Float for angle in solutions[0])
    assert [float(x) for x in solutions[0]] == pytest.approx([30, 45, 60], abs=1e-12)


def test_rot2eul_of_identity_is_exact_zeros():
    assert rot2eul(eye(3)) == [(0, 0, 0)]
    # Tait-Bryan: the identity is not singular (middle angle 0); the mirror is (pi, pi, pi)
    assert rot2eul(eye(3), "xyz", intrinsic=False) == [(0, 0, 0), (pi, pi, pi)]


# --- axis-angle, quaternions, rotation vectors ------------------------------------------------


def test_identity_conventions():
    assert rot2axa(eye(3)) == (Matrix([1, 0, 0]), 0)
    assert quat2axa([1, 0, 0, 0]) == (Matrix([1, 0, 0]), 0)
    assert rot2rotvec(eye(3)) == sympy.zeros(3, 1)
    assert rotvec2rot([0, 0, 0]) == eye(3)
    assert rotvec2rot(np.zeros(3)) == eye(3)
    assert rot2quat(eye(3)) == Matrix([1, 0, 0, 0])


def test_exact_axis_angle_and_quaternion():
    R = axa2rot([1, 1, 1], 2 * pi / 3)
    assert R == Matrix([[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    axis, angle = rot2axa(R)
    assert axis == Matrix([1, 1, 1]) / sqrt(3) and angle == 2 * pi / 3
    q = rot2quat(R)
    assert q == Matrix([Rational(1, 2)] * 4)
    assert quat2rot(q) == R and quat2rot(-q) == R
    assert axa2quat([1, 1, 1], 2 * pi / 3) == q
    assert quat2axa(q) == (axis, angle)
    assert rot2rotvec(R) == 2 * pi / 3 * axis
    assert rotvec2rot(rot2rotvec(rotz(pi / 3))) == rotz(pi / 3)
    assert rot2axa(R, deg=True)[1] == pytest.approx(120)
    for result in (R, q, axis, angle, rot2rotvec(R), rot2quat(rotx(pi / 5) * roty(pi / 7))):
        assert not has_float(result)


def test_rotation_by_pi_exact():
    R = rotx(pi)
    assert rot2axa(R) == (Matrix([1, 0, 0]), pi)
    assert rot2quat(R) == Matrix([0, 1, 0, 0])
    assert rot2rotvec(axa2rot([0, 3, 4], pi)) == pi * Matrix([0, 3, 4]) / 5


def test_axa2quat_is_canonical():
    q = axa2quat([0, 0, 2], 3 * pi / 2)
    assert q[0] >= 0
    assert quat2rot(q) == rotz(3 * pi / 2)


def test_quat2rot_normalises_and_checks():
    assert quat2rot([2, 0, 0, 2]) == rotz(pi / 2)
    w, x, y, z = sympy.symbols("w x y z", real=True)
    R = quat2rot([w, x, y, z])
    assert is_rotation_matrix(R) is True


def test_axa2rot_symbolic_axis_is_accepted():
    kx, ky, kz = sympy.symbols("k_x k_y k_z", real=True)
    R = axa2rot([kx, ky, kz], q1)
    values = {kx: 1, ky: 2, kz: 2, q1: 0.3}
    expected = Rotation.from_rotvec(0.3 * np.array([1, 2, 2]) / 3).as_matrix()
    assert np.allclose(to_numpy(R.subs(values)), expected, atol=1e-14)


def test_symbolic_rotation_to_quaternion():
    q = rot2quat(rotz(q1))
    assert q[1] == 0 and q[2] == 0
    R = quat2rot(q)
    for value in (-2.5, -0.3, 0.7, 3.0):
        expected = Rotation.from_rotvec([0, 0, value])
        assert np.allclose(
            to_numpy(q.subs(q1, value)).ravel(), expected.as_quat(True, scalar_first=True)
        )
        assert np.allclose(to_numpy(R.subs(q1, value)), expected.as_matrix(), atol=1e-14)


def test_random_rotations_against_scipy():
    for R in random_rotations(8):
        rotation = Rotation.from_matrix(R)
        M = Matrix(R)
        q = rot2quat(M)
        assert q.shape == (4, 1) and q[0] >= 0
        assert np.allclose(
            to_numpy(q).ravel(), rotation.as_quat(True, scalar_first=True), atol=1e-12
        )
        assert np.allclose(to_numpy(quat2rot(q)), R, atol=1e-12)
        assert quat2rot(q) == quat2rot(-q)
        rotvec = rotation.as_rotvec()
        assert np.allclose(to_numpy(rot2rotvec(M)).ravel(), rotvec, atol=1e-12)
        assert np.allclose(to_numpy(rotvec2rot(rotvec)), R, atol=1e-12)
        axis, angle = rot2axa(M)
        assert float(angle) == pytest.approx(np.linalg.norm(rotvec), abs=1e-12)
        assert np.allclose(to_numpy(axa2rot(axis, angle)), R, atol=1e-12)
        assert np.allclose(to_numpy(axa2quat(axis, angle)), to_numpy(q), atol=1e-12)
        q_axis, q_angle = quat2axa(-q)
        assert np.allclose(to_numpy(q_axis), to_numpy(axis), atol=1e-12)
        assert float(q_angle) == pytest.approx(float(angle), abs=1e-12)


@pytest.mark.parametrize("angle", [NEAR_PI, math.pi, NEAR_ZERO, 1e-9, 1e-12])
def test_round_trips_near_pi_and_zero(angle):
    rng = np.random.default_rng(RNG_SEED)
    for axis in [*np.eye(3), *(v / np.linalg.norm(v) for v in rng.normal(size=(4, 3)))]:
        rotvec = angle * axis
        R = rotvec2rot(rotvec)
        expected = Rotation.from_rotvec(rotvec).as_matrix()
        assert np.allclose(to_numpy(R), expected, atol=1e-15, rtol=0)
        assert np.allclose(to_numpy(axa2rot(axis, angle)), expected, atol=1e-15, rtol=0)
        got = to_numpy(rot2rotvec(R)).ravel()
        if angle == math.pi:  # both +-pi*axis are principal
            got = got * np.sign(got @ axis)
        assert np.allclose(got, rotvec, atol=1e-9, rtol=0)
        k, theta = rot2axa(R)
        assert float(theta) == pytest.approx(angle, abs=1e-9)
        assert np.allclose(to_numpy(axa2rot(k, theta)), expected, atol=1e-12)
        q = rot2quat(R)
        q_expected = Rotation.from_matrix(expected).as_quat(True, scalar_first=True)
        assert np.allclose(
            to_numpy(q).ravel() * np.sign(to_numpy(q).ravel() @ q_expected), q_expected, atol=1e-9
        )
        assert np.allclose(to_numpy(quat2rot(q)), expected, atol=1e-12)


def test_rotvec2rot_small_angle_keeps_relative_accuracy():
    # The exact rotation by 1e-7 about z has sin(1e-7) off the diagonal and 1 - 5e-15 on it.
    R = rotvec2rot([0, 0, 1e-7])
    assert float(R[1, 0]) == pytest.approx(math.sin(1e-7), rel=1e-15)
    assert 1 - float(R[0, 0]) == pytest.approx(1 - math.cos(1e-7), rel=1e-6)


def test_skew_and_vex():
    u = Matrix([q1, 2, -3])
    S = skew(u)
    assert S == Matrix([[0, 3, 2], [-3, 0, -q1], [-2, q1, 0]])
    assert S.T == -S
    assert vex(S) == u
    assert vex(skew([1.0, 2.0, 3.0]) + 1e-12 * eye(3)) == Matrix([1.0, 2.0, 3.0])
    w = np.array([0.3, -0.2, 0.5])
    v = np.array([1.0, 2.0, -1.0])
    assert np.allclose(to_numpy(skew(w)) @ v, np.cross(w, v))


def test_exact_input_gives_no_float_atoms():
    results = [
        rotz(30, deg=True), dh(1, pi / 2, 0, pi / 3), invhtm(rt2htm(rotx(pi / 4), [1, 2, 3])),
        eul2rot(pi / 3, pi / 5, pi / 7, "xyz"), axa2rot([1, 2, 3], pi / 5), axa2quat([1, 0, 1], 1),
        quat2rot([1, 2, 3, 4]), rot2quat(rotz(pi / 7)), rotvec2rot([Rational(1, 3), 0, 0]),
        rot2rotvec(roty(pi / 9)), *rot2axa(rotz(pi / 9)), *quat2axa([1, 2, 3, 4]),
        *rot2eul(rotz(pi / 3) * rotx(pi / 5)),
    ]  # fmt: skip
    for result in results:
        assert not has_float(list(result) if isinstance(result, (tuple, Matrix)) else result)


# --- errors -------------------------------------------------------------------------------------

q_sym = Symbol("q", real=True)
NOT_ROTATION = [[1, 0, 0], [0, 2, 0], [0, 0, 1]]
SYMBOLIC_3x3 = Matrix(3, 3, sympy.symbols("r:9"))

ERROR_CASES = [
    ("rot axis", lambda: rot(1, "w"), ValueError, ["axis", "'x', 'y' or 'z'"]),
    ("rot axis non-string", lambda: rot(1, 0), ValueError, ["axis", "'x', 'y' or 'z'"]),
    ("htmtra list", lambda: htmtra([1, 2, 3]), TypeError, ["scalar"]),
    ("htmtra tuple", lambda: htmtra(1, (2,)), TypeError, ["scalar"]),
    ("htmtra Matrix", lambda: htmtra(z=Matrix([1])), TypeError, ["scalar"]),
    ("rot2htm shape", lambda: rot2htm(eye(4)), ValueError, ["3x3", "got shape"]),
    ("rt2htm R shape", lambda: rt2htm(eye(2), [1, 2, 3]), ValueError, ["3x3", "got shape"]),
    ("rt2htm p shape", lambda: rt2htm(eye(3), [1, 2]), ValueError, ["3D vector", "got shape"]),
    ("rt2htm p type", lambda: rt2htm(eye(3), 5), TypeError, ["3D vector"]),
    ("htm2rot shape", lambda: htm2rot(eye(3)), ValueError, ["4x4", "got shape"]),
    ("htm2tra shape", lambda: htm2tra(eye(3)), ValueError, ["4x4", "got shape"]),
    ("invhtm non-rigid", lambda: invhtm(2 * eye(4)), ValueError, ["SE(3)"]),
    ("invhtm last row", lambda: invhtm(Matrix(4, 4, lambda i, j: 1 if i == j or i == 3 else 0)),
     ValueError, ["SE(3)"]),
    ("invhtm symbolic", lambda: invhtm(rot2htm(SYMBOLIC_3x3)), ValueError, ["indeterminate"]),
    ("invhtm shape", lambda: invhtm(eye(3)), ValueError, ["4x4", "got shape"]),
    ("tol bool", lambda: is_rotation_matrix(eye(3), tol=True), TypeError, ["tol"]),
    ("tol string", lambda: invhtm(eye(4), tol="1e-9"), TypeError, ["tol"]),
    ("tol zero", lambda: rot2eul(eye(3), tol=0), ValueError, ["tol", "greater than 0"]),
    ("tol negative", lambda: vex(eye(3), tol=-1.0), ValueError, ["tol", "greater than 0"]),
    ("tol of quat2rot", lambda: quat2rot([1, 0, 0, 0], tol=0), ValueError,
     ["tol", "greater than 0"]),
    ("seq type", lambda: eul2rot(1, 2, 3, seq=1), TypeError, ["seq", "string"]),
    ("seq unknown", lambda: rot2eul(eye(3), seq="xxy"), ValueError, ["seq", "one of", "zyx"]),
    ("intrinsic int", lambda: eul2rot(1, 2, 3, intrinsic=1), TypeError, ["intrinsic", "bool"]),
    ("intrinsic 0", lambda: rot2eul(eye(3), intrinsic=0), TypeError, ["intrinsic", "bool"]),
    ("intrinsic None", lambda: eul2rot(1, 2, 3, intrinsic=None), TypeError, ["intrinsic", "bool"]),
    ("rot2eul shape", lambda: rot2eul(eye(4)), ValueError, ["3x3"]),
    ("rot2eul not SO3", lambda: rot2eul(NOT_ROTATION), ValueError, ["rotation matrix"]),
    ("rot2eul symbolic", lambda: rot2eul(SYMBOLIC_3x3), ValueError, ["indeterminate"]),
    ("rot2axa shape", lambda: rot2axa([[1, 0], [0, 1]]), ValueError, ["3x3"]),
    ("rot2axa not SO3", lambda: rot2axa(-eye(3)), ValueError, ["rotation matrix"]),
    ("rot2axa symbolic", lambda: rot2axa(SYMBOLIC_3x3), ValueError, ["indeterminate"]),
    ("rot2quat not SO3", lambda: rot2quat(NOT_ROTATION), ValueError, ["rotation matrix"]),
    ("rot2quat symbolic", lambda: rot2quat(SYMBOLIC_3x3), ValueError, ["indeterminate"]),
    ("rot2rotvec shape", lambda: rot2rotvec(eye(2)), ValueError, ["3x3"]),
    ("rot2rotvec not SO3", lambda: rot2rotvec(2 * eye(3)), ValueError, ["rotation matrix"]),
    ("axa2rot zero", lambda: axa2rot([0, 0, 0], 1), ValueError, ["zero vector"]),
    ("axa2quat zero", lambda: axa2quat([0.0, 0.0, 0.0], 1), ValueError, ["zero vector"]),
    ("axa2rot type", lambda: axa2rot("axis", 1), TypeError, ["3D vector"]),
    ("axa2rot shape", lambda: axa2rot([[1, 0], [0, 1]], 1), ValueError, ["3D vector", "got shape"]),
    ("quat2rot zero", lambda: quat2rot([0, 0, 0, 0]), ValueError, ["quaternion"]),
    ("quat2rot tiny", lambda: quat2rot([1e-12, 0, 0, 0]), ValueError, ["quaternion"]),
    ("quat2rot complex", lambda: quat2rot([1, I, 0, 0]), ValueError, ["real"]),
    ("quat2rot shape", lambda: quat2rot([1, 0, 0]), ValueError, ["4D vector", "got shape"]),
    ("quat2rot type", lambda: quat2rot(None), TypeError, ["4D vector"]),
    ("quat2axa zero", lambda: quat2axa([0, 0, 0, 0]), ValueError, ["quaternion"]),
    ("quat2axa shape", lambda: quat2axa(np.zeros(5)), ValueError, ["4D vector", "got shape"]),
    ("rotvec2rot nan", lambda: rotvec2rot([float("nan"), 0, 0]), ValueError, ["finite real"]),
    ("rotvec2rot inf", lambda: rotvec2rot([0, np.inf, 0]), ValueError, ["finite real"]),
    ("rotvec2rot complex", lambda: rotvec2rot([0, 0, 1 + I]), ValueError, ["finite real"]),
    ("rotvec2rot shape", lambda: rotvec2rot([1, 2, 3, 4]), ValueError, ["3D vector", "got shape"]),
    ("skew type", lambda: skew(object()), TypeError, ["3D vector"]),
    ("skew shape", lambda: skew(np.zeros((3, 3))), ValueError, ["3D vector", "got shape"]),
    ("vex type", lambda: vex(object()), TypeError, []),
    ("vex shape", lambda: vex(eye(4)), ValueError, ["3x3"]),
    ("vex numeric", lambda: vex(eye(3)), ValueError, ["skew-symmetric"]),
    ("vex symbolic", lambda: vex(Matrix([[q_sym, 0, 0], [0, 0, 0], [0, 0, 0]])), ValueError,
     ["could not be established"]),
]  # fmt: skip


@pytest.mark.parametrize(
    "call, error, keywords", [case[1:] for case in ERROR_CASES], ids=[c[0] for c in ERROR_CASES]
)
def test_errors_have_type_and_keywords(call, error, keywords):
    with pytest.raises(error) as info:
        call()
    for keyword in keywords:
        assert keyword in str(info.value)
