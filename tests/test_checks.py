"""The checks module: what each check accepts, what it refuses and with which error."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from sympy import I, Matrix, Rational, Symbol, eye, nan, oo, pi, sqrt

from moro._model import checks
from moro.errors import (
    InvalidIndexError,
    InvalidTypeError,
    InvalidValueError,
    MoroError,
)

x = Symbol("x", real=True)


# ---------------------------------------------------------------------- scalars
@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (1, 1.0),
        (2.5, 2.5),
        (np.float32(0.5), 0.5),
        (np.int64(3), 3.0),
        (Rational(1, 2), 0.5),
        (pi, math.pi),
        (sqrt(2), math.sqrt(2)),
    ],
)
def test_real_number_accepts_reals(value, expected):
    assert checks.real_number(value, "tol") == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize(
    ("value", "error"),
    [
        (True, InvalidTypeError),
        (np.bool_(False), InvalidTypeError),
        ("1", InvalidTypeError),
        (1j, InvalidTypeError),
        (np.complex128(1), InvalidTypeError),
        (I, InvalidTypeError),
        (None, InvalidTypeError),
        ([1.0], InvalidTypeError),
        (x, InvalidTypeError),
        (math.nan, InvalidValueError),
        (math.inf, InvalidValueError),
        (-oo, InvalidValueError),
        (nan, InvalidTypeError),
    ],
)
def test_real_number_refuses(value, error):
    with pytest.raises(error, match="tol") as info:
        checks.real_number(value, "tol")
    assert info.value.argument == "tol"


def test_wrong_type_can_be_a_value_error():
    with pytest.raises(InvalidValueError, match="damping"):
        checks.real_number("a", "damping", wrong_type=InvalidValueError)


def test_non_finite_allowed_on_request():
    assert checks.real_number(math.inf, "upper", finite=False) == math.inf


@pytest.mark.parametrize(("value", "allow_zero"), [(0.0, False), (-1, True), (math.inf, True)])
def test_positive_number_refuses(value, allow_zero):
    with pytest.raises(InvalidValueError, match="> 0|>= 0"):
        checks.positive_number(value, "tol", allow_zero=allow_zero)


def test_positive_number_accepts():
    assert checks.positive_number(0, "tol", allow_zero=True) == 0.0
    assert checks.positive_number(1e-12, "tol") == 1e-12


@pytest.mark.parametrize(
    ("value", "error"),
    [
        (True, InvalidTypeError),
        (2.0, InvalidTypeError),
        (0, InvalidValueError),
        (11, InvalidValueError),
    ],
)
def test_integer_refuses(value, error):
    with pytest.raises(error, match="samples.*from 1 to 10"):
        checks.integer(value, "samples", minimum=1, maximum=10)


def test_integer_accepts_numpy_integers():
    assert checks.integer(np.int32(4), "samples", minimum=1) == 4


@pytest.mark.parametrize("value", [0, 1, None, "True"])
def test_flag_refuses_non_bools(value):
    with pytest.raises(InvalidTypeError, match="progress.*bool"):
        checks.flag(value, "progress")


def test_flag_and_choice_accept():
    assert checks.flag(np.bool_(True), "progress") is True
    assert checks.choice(" LM ", "method", ("newton", "lm")) == "lm"


def test_choice_refuses():
    with pytest.raises(InvalidValueError, match="method.*'newton', 'lm'"):
        checks.choice("ccd", "method", ("newton", "lm"))
    with pytest.raises(InvalidTypeError, match="method"):
        checks.choice(3, "method", ("newton", "lm"))


def test_random_generator():
    rng = np.random.default_rng(1)
    assert checks.random_generator(rng) is rng
    assert checks.random_generator(7).random() == np.random.default_rng(7).random()
    with pytest.raises(InvalidValueError, match="random_state"):
        checks.random_generator(True)
    with pytest.raises(InvalidValueError, match="random_state.*>= 0"):
        checks.random_generator(-1)
    with pytest.raises(InvalidTypeError, match="random_state"):
        checks.random_generator(1.5)


def test_function():
    assert checks.function(print, "tau", "tau(t, q, qd)") is print
    with pytest.raises(InvalidTypeError, match=r"tau must be a callable tau\(t, q, qd\)"):
        checks.function(3, "tau", "tau(t, q, qd)")


@pytest.mark.parametrize("value", [1, 0.5, x, 2 * x + pi, Rational(1, 3)])
def test_real_expression_accepts(value):
    assert checks.real_expression(value, "a") == value


@pytest.mark.parametrize(
    ("value", "error"),
    [
        ("1", InvalidTypeError),
        (True, InvalidTypeError),
        (1 + 2j, InvalidValueError),
        (I, InvalidValueError),
        (nan, InvalidValueError),
        (oo, InvalidValueError),
        (float("nan"), InvalidValueError),
        (Matrix([1, 2]), InvalidTypeError),
    ],
)
def test_real_expression_refuses(value, error):
    with pytest.raises(error, match="row 1 a"):
        checks.real_expression(value, "row 1 a")


# ---------------------------------------------------------------------- arrays and states
def test_real_array_converts():
    array = checks.real_array([1, 2, 3], "q")
    assert array.dtype == np.float64 and array.tolist() == [1.0, 2.0, 3.0]
    plain = np.zeros(3)
    assert checks.real_array(plain, "q") is plain


@pytest.mark.parametrize(
    ("value", "error"),
    [
        (np.array([True, False]), InvalidTypeError),
        (np.ma.array([1.0, 2.0], mask=[0, 1]), InvalidTypeError),
        ([1, None], InvalidTypeError),
        ("12", InvalidTypeError),
        ([1, "a"], InvalidTypeError),
        ([1j, 0], InvalidValueError),
        ([np.nan, 0], InvalidValueError),
        ([[1, 2], [3]], InvalidTypeError),
        (np.array([1e308, np.inf, 0.0]), InvalidValueError),
    ],
)
def test_real_array_refuses(value, error):
    with pytest.raises(error, match="q"):
        checks.real_array(value, "q")


def test_is_finite_survives_an_overflowing_sum():
    assert checks.is_finite(np.full(4, 1e308))
    assert not checks.is_finite(np.array([1.0, np.inf]))
    assert not checks.is_finite(np.full((100, 3), np.nan))


def test_state_shapes():
    assert checks.state([0, 0], "q", 2).shape == (2,)
    assert checks.state(np.zeros((0, 2)), "q", 2).shape == (0, 2)
    with pytest.raises(InvalidValueError, match=r"q has shape \(3,\), expected \(2,\) or \(N, 2\)"):
        checks.state([0, 0, 0], "q", 2)
    with pytest.raises(InvalidValueError, match=r"expected \(2,\) for"):
        checks.state(np.zeros((3, 2)), "q", 2, batch=False)


def test_states_must_share_a_shape():
    q, qd = checks.states(2, q=[0, 0], qd=[1, 1])
    assert q.shape == qd.shape == (2,)
    with pytest.raises(InvalidValueError, match="q, qd must have the same shape"):
        checks.states(2, q=[0, 0], qd=np.zeros((3, 2)))


def test_is_plain_state():
    assert checks.is_plain_state((3,), np.zeros(3), np.ones(3))
    assert not checks.is_plain_state((3,), np.zeros(3, dtype=np.float32))
    assert not checks.is_plain_state((3,), [0.0, 0.0, 0.0])


def test_vector():
    assert checks.vector([[1], [2], [3]], "target", 3).shape == (3,)
    with pytest.raises(InvalidValueError, match="target must be 3 numbers"):
        checks.vector([1, 2], "target", 3)


def test_rotation_and_transform():
    T = np.eye(4)
    T[:3, 3] = [1, 2, 3]
    assert checks.rigid_transform(T, "base") is not None
    with pytest.raises(InvalidValueError, match="rotation matrix"):
        checks.rotation_matrix(2 * np.eye(3), "R")
    bad = T.copy()
    bad[3, 0] = 1
    with pytest.raises(InvalidValueError, match="last row"):
        checks.rigid_transform(bad, "base")
    bad = T.copy()
    bad[0, 3] = np.nan
    with pytest.raises(InvalidValueError, match="base"):
        checks.rigid_transform(bad, "base")


def test_index():
    assert checks.index(2, 3, "joint") == 2
    with pytest.raises(InvalidIndexError, match="joint index 4 out of range: expected 1 to 3"):
        checks.index(4, 3, "joint")
    with pytest.raises(InvalidTypeError, match="link index must be an integer"):
        checks.index(1.0, 3, "link")


# ---------------------------------------------------------------------- symbolic values
def test_three_vector_and_transforms():
    assert checks.three_vector((1, 2, x), "point").shape == (3, 1)
    with pytest.raises(InvalidValueError, match="three components"):
        checks.three_vector((1, 2), "point")
    with pytest.raises(InvalidValueError, match=r"point\[2\]"):
        checks.three_vector((1, 2, float("nan")), "point")
    assert checks.symbolic_transform(None, "tool") == eye(4)
    bad = Matrix(eye(4))
    bad[0, 3] = oo
    with pytest.raises(InvalidValueError, match="tool"):
        checks.symbolic_transform(bad, "tool")
    q = Symbol("q")
    moving = Matrix(eye(4))
    moving[0, 3] = q
    with pytest.raises(InvalidValueError, match="must not depend on joint variables"):
        checks.symbolic_transform(moving, "base", [q])


def test_joint_limit_pairs():
    assert checks.joint_limit_pairs([(-1, 1), (0, 2)], 2) == [(-1, 1), (0, 2)]
    assert checks.joint_limit_pairs([(-oo, oo)], 1, allow_infinite=True) == [(-oo, oo)]
    for limits, fragment in [
        (5, "sequence of"),
        ([(-1, 1)], "DOF is 2"),
        ([(-1, 1), (2, 1)], "joint 2.*lower <= upper"),
        ([(-1, 1), (0, np.nan)], "joint 2.*NaN"),
        ([(-1, 1), (0, np.inf)], "joint 2.*infinite"),
        ([(-1, 1), ("a", 1)], "joint 2.*numeric"),
    ]:
        with pytest.raises(InvalidValueError, match=fragment):
            checks.joint_limit_pairs(limits, 2)


def test_names():
    assert checks.names(["a", "b"], 2, "joint_names") == ("a", "b")
    with pytest.raises(InvalidTypeError, match="joint_names"):
        checks.names("ab", 2, "joint_names")
    with pytest.raises(InvalidValueError, match="distinct"):
        checks.names(["a", "a"], 2, "joint_names")


def test_parameter_mapping():
    l1 = Symbol("l_1", real=True)
    assert checks.parameter_mapping({l1: 2}, [l1]) == {l1: 2}
    assert checks.parameter_mapping(None) == {}
    with pytest.raises(InvalidValueError, match="other assumptions"):
        checks.parameter_mapping({Symbol("l_1"): 1.0}, [l1])
    with pytest.raises(InvalidTypeError, match="mapping"):
        checks.parameter_mapping([(l1, 1)])
    with pytest.raises(InvalidTypeError, match="keys must be SymPy symbols"):
        checks.parameter_mapping({"l_1": 1.0})
    for value in ("abc", np.array([1, 2]), float("nan"), 1e400, 1j):
        with pytest.raises(MoroError, match=r"parameters\[l_1\]"):
            checks.parameter_mapping({l1: value})


# ---------------------------------------------------------------------- dynamic parameters
def test_dynamic_parameters_accept_physical_and_symbolic_values():
    assert checks.link_mass(2, 1) == 2
    assert checks.link_mass(x, 1) == x
    assert checks.inertia_tensor(np.diag([1, 2, 2.5]), 1).shape == (3, 3)
    assert checks.inertia_tensor(Matrix(3, 3, lambda i, j: x if i == j else 0), 1).shape == (3, 3)
    assert checks.inertia_tensor(np.zeros((3, 3)), 1).is_zero_matrix  # a point mass
    assert checks.centre_of_mass((0, 0, x), 2).shape == (3, 1)
    assert checks.gravity_vector((0, 0, -9.81)).shape == (3, 1)


@pytest.mark.parametrize(
    ("call", "fragment"),
    [
        (lambda: checks.link_mass(-1, 3), "mass of link 3.*>= 0"),
        (lambda: checks.link_mass(float("nan"), 3), "mass of link 3"),
        (
            lambda: checks.inertia_tensor([[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], 2),
            "link 2.*symmetric",
        ),
        (lambda: checks.inertia_tensor(-np.eye(3), 2), "link 2.*positive semi-definite"),
        (lambda: checks.inertia_tensor(np.diag([1, 1, 5]), 2), "link 2.*triangle inequality"),
        (lambda: checks.inertia_tensor(np.eye(2), 2), "link 2.*3x3"),
        (lambda: checks.centre_of_mass((0, 0, np.nan), 1), "centre of mass of link 1"),
        (lambda: checks.gravity_vector((0, np.inf, 0)), "gravity"),
    ],
)
def test_dynamic_parameters_refuse_unphysical_values(call, fragment):
    with pytest.raises(InvalidValueError, match=fragment):
        call()


# ---------------------------------------------------------------------- strings, kinds, files
def test_choice_with_a_message():
    with pytest.raises(InvalidValueError, match="^Unknown method 'x'$"):
        checks.choice("x", "method", ("lm",), message="Unknown method 'x'")
    with pytest.raises(InvalidValueError, match="^Unknown method 3$"):
        checks.choice(
            3, "method", ("lm",), wrong_type=InvalidValueError, message="Unknown method 3"
        )


def test_text_instance_collection():
    assert checks.text("ur5", "name") == "ur5"
    for value, error in (
        ("  ", InvalidValueError),
        (3, InvalidTypeError),
        (None, InvalidTypeError),
    ):
        with pytest.raises(error, match="name must be a non-empty string"):
            checks.text(value, "name")
    assert checks.instance(1.5, "x", float) == 1.5
    with pytest.raises(InvalidTypeError, match="x must be a float, got str"):
        checks.instance("a", "x", float)
    assert checks.collection((1, 2), "qs") == (1, 2)
    for value in ("ab", {"a": 1}, 3, (x for x in ())):
        with pytest.raises(InvalidTypeError, match="qs"):
            checks.collection(value, "qs")


def test_seed_is_kept_as_given():
    assert checks.seed(None) is None and checks.seed(np.int64(3)) == 3
    with pytest.raises(InvalidValueError, match="Boolean"):
        checks.seed(True)
    with pytest.raises(InvalidValueError, match="seed"):
        checks.seed(-1)


def test_output_path(tmp_path):
    assert checks.output_path(tmp_path / "a.urdf") == tmp_path / "a.urdf"
    with pytest.raises(InvalidValueError, match="is a directory"):
        checks.output_path(tmp_path)
    with pytest.raises(InvalidValueError, match="does not exist"):
        checks.output_path(tmp_path / "missing" / "a.urdf")
    with pytest.raises(InvalidTypeError, match="path must be a file path"):
        checks.output_path(3)


def test_huge_python_integers_are_not_finite():
    with pytest.raises(InvalidValueError, match="q must be finite"):
        checks.real_array([10**400, 0], "q")


def test_triangle_inequality_can_warn_or_be_ignored():
    from moro.errors import UnphysicalInertiaWarning

    with pytest.warns(UnphysicalInertiaWarning, match="link 3.*triangle inequality"):
        checks.inertia_tensor(np.diag([0.066, 0.086, 0.0125]), 3, triangle_inequality="warn")
    assert checks.inertia_tensor(np.diag([1, 1, 5]), 1, triangle_inequality="ignore").shape == (
        3,
        3,
    )
    # idealised bodies (a zero principal moment) are never refused for it
    assert checks.inertia_tensor(np.diag([0, 0, 2.0]), 1).shape == (3, 3)


def test_inertia_tensor_round_off_asymmetry_is_accepted_and_kept():
    tensor = np.array([[1.0, 1e-17, 0], [0, 1.0, 0], [0, 0, 1.0]])
    assert checks.inertia_tensor(tensor, 1)[0, 1] == 1e-17


def test_inertia_tensor_of_no_shape():
    with pytest.raises(InvalidValueError, match="link 1 must be a 3x3 matrix, got shape"):
        checks.inertia_tensor("abc", 1)


# ---------------------------------------------------------------------- matrix entries
@pytest.mark.parametrize(
    ("entries", "where"),
    [([1, nan, 0], "v[1, 0]"), ([oo, 0, 0], "v[0, 0]"), ([0, 0, -oo], "v[2, 0]"),
     ([0, math.inf, 0], "v[1, 0]"), ([0, 0, math.nan], "v[2, 0]")],
)  # fmt: skip
def test_finite_entries_names_the_first_entry_that_is_not_finite(entries, where):
    with pytest.raises(
        InvalidValueError, match=re.escape(where) + " must be a finite real"
    ) as info:
        checks.finite_entries(Matrix(entries), "v")
    assert info.value.argument == where


def test_finite_entries_passes_symbols_and_finite_numbers_through():
    matrix = Matrix([[x, 1.5], [pi, -2]])
    assert checks.finite_entries(matrix, "M") is matrix


def test_joint_limit_pairs_name_the_argument_and_the_joint():
    with pytest.raises(
        InvalidValueError, match=r"^joint_limits, joint 2: .*lower <= upper"
    ) as info:
        checks.joint_limit_pairs([(-1, 1), (2, 1)], 2, "joint_limits")
    assert info.value.argument == "joint_limits, joint 2"


def test_symbolic_matrix_checks_kind_shape_and_entries():
    assert checks.symbolic_matrix([[x, 1], [0, 2]], "M", (2, 2)) == Matrix([[x, 1], [0, 2]])
    with pytest.raises(InvalidTypeError, match="M must be a 2x2 matrix") as info:
        checks.symbolic_matrix("x", "M", (2, 2))
    assert info.value.argument == "M"
    with pytest.raises(InvalidValueError, match=r"got shape \(3, 3\)"):
        checks.symbolic_matrix(eye(3), "M", (2, 2))
    with pytest.raises(InvalidValueError, match=r"M\[1, 0\]") as info:
        checks.symbolic_matrix([[1, 0], [I, 1]], "M", (2, 2))
    assert info.value.argument == "M[1, 0]"


def test_random_state_is_checked_without_a_generator():
    assert checks.random_state(None) is None and checks.random_state(3) == 3
    with pytest.raises(InvalidValueError, match="random_state.*>= 0"):
        checks.random_state(-1)
    with pytest.raises(InvalidTypeError, match="random_state"):
        checks.random_state("seed")


def test_a_negative_seed_is_refused_even_when_no_guess_is_drawn():
    from moro import robots
    from moro.inverse_kinematics import solve_position_ik

    with pytest.raises(InvalidValueError, match="random_state"):
        solve_position_ik(robots.planar_2r(1, 1), [1, 1, 0], q0=[0.1, 0.2], random_state=-1)


def test_joint_coefficient_accepts_non_negative_reals_and_symbols_and_refuses_the_rest():
    assert checks.joint_coefficient(0, "armature of joint 1", "kg m^2") == 0
    assert checks.joint_coefficient(x, "armature of joint 1", "kg m^2") == x
    half = Rational(1, 2)
    assert checks.joint_coefficient(half, "armature of joint 1", "kg m^2") == half
    with pytest.raises(InvalidValueError, match=r"armature of joint 2.*>= 0 \(kg m\^2\)") as info:
        checks.joint_coefficient(-0.1, "armature of joint 2", "kg m^2")
    assert info.value.argument == "armature of joint 2" and info.value.value == -0.1
    with pytest.raises(InvalidValueError, match="finite"):
        checks.joint_coefficient(math.inf, "viscous friction of joint 1", "N m s/rad")
    with pytest.raises(InvalidTypeError, match="Coulomb friction of joint 1"):
        checks.joint_coefficient("0.1", "Coulomb friction of joint 1", "N m")
    with pytest.raises(InvalidValueError, match="real"):
        checks.joint_coefficient(1 + 2j, "Coulomb friction of joint 1", "N m")


def test_joint_rate_limits_take_positive_numbers_or_inf_per_joint():
    assert checks.joint_rate_limits([1, np.float32(0.5), math.inf], 3, "v", "rad/s") == (
        1.0,
        0.5,
        math.inf,
    )
    assert checks.joint_rate_limits(np.array([2.0, 3.0]), 2, "v", "rad/s") == (2.0, 3.0)
    assert checks.joint_rate_limits(None, 2, "v", "rad/s") == (math.inf, math.inf)
    for values, error, argument in [
        ([1.0, 0.0], InvalidValueError, "v[1]"),
        ([1.0, -2.0], InvalidValueError, "v[1]"),
        ([math.nan, 1.0], InvalidValueError, "v[0]"),
        ([1.0, True], InvalidTypeError, "v[1]"),
        ([1.0, "2"], InvalidTypeError, "v[1]"),
        ([1.0], InvalidValueError, "v"),
        (5.0, InvalidTypeError, "v"),
        ("12", InvalidTypeError, "v"),
    ]:
        with pytest.raises(error) as info:
            checks.joint_rate_limits(values, 2, "v", "rad/s")
        assert info.value.argument == argument, values
    with pytest.raises(InvalidValueError, match=r"v\[1\] must be a number > 0 \(rad/s\)"):
        checks.joint_rate_limits([1.0, 0.0], 2, "v", "rad/s")


@pytest.mark.parametrize("bad", ["\x00", "\t", "\n", "\x7f", "\ud800", "\uffff"])
def test_xml_name_refuses_control_characters_and_lone_surrogates(bad):
    with pytest.raises(InvalidValueError, match=f"joint 2 is named .*U\\+{ord(bad):04X}"):
        checks.xml_name(f"elbow{bad}", "joint_names", "joint 2")


def test_xml_name_keeps_other_names():
    for name in ["elbow", "Ellbogen gelenk", "肘", "\U0001f916", "a-b.c_d"]:
        assert checks.xml_name(name, "joint_names", "joint 2") is name


# ---------------------------------------------------------------------- se3_stack
def test_se3_stack_accepts_one_pose_or_a_stack():
    pose = np.eye(4)
    pose[:3, 3] = (1.0, 2.0, 3.0)
    single, is_single = checks.se3_stack(pose.tolist(), "target")
    assert is_single and single.shape == (1, 4, 4) and np.array_equal(single[0], pose)
    stack, is_single = checks.se3_stack(np.stack([pose, np.eye(4)]), "target")
    assert not is_single and stack.shape == (2, 4, 4)
    assert checks.se3_stack(Matrix(pose), "target")[1]


@pytest.mark.parametrize(
    ("value", "argument", "words"),
    [
        (np.zeros((2, 3, 3)), "target", "shape (4, 4) or (N, 4, 4)"),
        (np.zeros((0, 4, 4)), "target", "N >= 1"),
        (np.stack([np.eye(4), np.full((4, 4), np.inf)]), "target[1]", "finite"),
        (np.stack([np.eye(4), np.eye(4), 2 * np.eye(4)]), "target[2]", "SE(3)"),
        ([[1, 2], [3]], "target", "stack of them"),
        (eye(4) * x, "target", "free symbols x"),
    ],
)
def test_se3_stack_names_the_bad_pose(value, argument, words):
    with pytest.raises(InvalidValueError) as info:
        checks.se3_stack(value, "target")
    assert info.value.argument == argument and words in str(info.value)
