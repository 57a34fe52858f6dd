"""Tests of ``moro.core.Robot`` kinematics: construction, structure, FK, Jacobians, indices, limits.

Every "Must" of compat-api.md sections 4.1-4.5 (kinematic parts) and 4.8, plus ``moro``,
``moro.version`` (section 2) and ``moro.abc`` (section 3). Independent answers: hand-written
closed forms of the planar 2R, products of ``moro.transformations`` matrices, finite differences
of the forward kinematics, and equivalent robots built another way.
"""

from __future__ import annotations

import functools
import importlib.metadata
import json
import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
import sympy
from sympy import (
    Float,
    ImmutableDenseMatrix,
    Matrix,
    MutableDenseMatrix,
    Rational,
    Symbol,
    cos,
    diag,
    eye,
    lambdify,
    nan,
    oo,
    pi,
    simplify,
    sin,
    symbols,
    zeros,
)
from sympy.physics.vector import dynamicsymbols

import moro
import moro.abc
import moro.core
import moro.version
from moro import Robot
from moro.abc import (
    a1,
    a2,
    alpha1,
    d1,
    d2,
    g,
    l1,
    l2,
    lc1,
    lc2,
    q1,
    q2,
    q3,
    q4,
    q5,
    q6,
    t,
    tau1,
)
from moro.robots import puma560
from moro.transformations import dh, htmrot, htmtra

RNG_SEED = 20240601


def planar_2r() -> Robot:
    """The planar 2R of the contract, with ``moro.abc`` lengths and joints."""
    return Robot((l1, 0, 0, q1, "r"), (l2, 0, 0, q2, "r"))


GENERAL_ROWS = [
    (0.3, pi / 2, 0.2, q1 + 0.1),
    (0.5, 0, 0.15, q2),
    (0.25, 0.4, -0.3, q3 - 0.2),
    (0.1, -pi / 2, 0.35, q4),
    (0, pi / 2, 0.1, q5 + 0.3),
    (0.12, 0, 0.05, q6),
]  # numeric geometry with a generic twist (0.4) and joint offsets


def pose(rotation_axis_angles=(), translation=(0, 0, 0)) -> Matrix:
    """A rigid 4x4 transform: rotations ``(axis, angle)`` in order, then the translation."""
    H = eye(4)
    for axis, angle in rotation_axis_angles:
        H = H * htmrot(angle, axis)
    H[:3, 3] = Matrix(translation)
    return H


BASE = pose((("z", 0.4), ("x", -0.3)), (0.1, -0.2, 0.5))
TOOL = pose((("y", 0.7), ("z", 1.2)), (0.05, 0.02, 0.13))


@functools.cache
def spatial_arm(with_base_and_tool: bool) -> Robot:
    """The first four general rows, optionally with ``BASE`` and ``TOOL`` (shared, read only)."""
    frames = {"base": BASE, "tool": TOOL} if with_base_and_tool else {}
    return Robot(*GENERAL_ROWS[:4], **frames)


@functools.cache
def spatial_arm_functions(with_base_and_tool: bool):
    """``(T(q), J(q))`` of :func:`spatial_arm` as NumPy functions."""
    robot = spatial_arm(with_base_and_tool)
    return numeric_function(robot, robot.T), numeric_function(robot, robot.J)


def finite_difference_jacobian(pose_function, q: np.ndarray) -> np.ndarray:
    """6xn geometric Jacobian of ``pose_function(q)`` (4x4) by fourth-order central differences.

    Linear rows: derivative of the position; angular rows: ``w`` from ``dR/dq_j R^T = [w]x``.
    """
    h = 1e-3
    columns = []
    R = pose_function(q)[:3, :3]
    for j in range(len(q)):
        step = np.zeros(len(q))
        step[j] = h
        H = [pose_function(q + k * step) for k in (-2, -1, 1, 2)]
        dH = (H[0] - 8 * H[1] + 8 * H[2] - H[3]) / (12 * h)
        W = dH[:3, :3] @ R.T
        columns.append(np.concatenate([dH[:3, 3], [W[2, 1], W[0, 2], W[1, 0]]]))
    return np.array(columns).T


def numeric_function(robot: Robot, expression):
    """``q -> float array`` of a symbolic expression in the robot's joint variables."""
    function = lambdify([robot.qs], expression, "numpy", cse=True)
    return lambda q: np.array(function(q), dtype=float)


# ---------------------------------------------------------------------------- 4.1 construction
class TestConstruction:
    def test_str_and_repr(self):
        assert str(planar_2r()) == repr(planar_2r()) == "Robot RR"
        robot = Robot((1, 0, 0, q1), (0, 0, q2, 0, "P"))
        assert str(robot) == repr(robot) == "Robot RP"
        stanford_like = Robot(
            (0, -pi / 2, 0.412, q1),
            (0, pi / 2, 0.154, q2),
            (0, 0, q3, 0, "p"),
            (0, -pi / 2, 0, q4),
            (0, pi / 2, 0, q5),
            (0, 0, 0, q6),
        )
        assert str(stanford_like) == repr(stanford_like) == "Robot RRPRRR"

    @pytest.mark.parametrize("kind", ["r", "R", " r ", "p", "P", "\tp\n"])
    def test_joint_type_is_normalised(self, kind):
        if kind.strip().lower() == "r":
            robot = Robot((l1, 0, 0, q1, kind))
        else:
            robot = Robot((l1, 0, q1, 0, kind))
        assert robot.joint_types == [kind.strip().lower()]

    def test_joint_type_defaults_to_revolute(self):
        assert Robot((l1, 0, 0, q1)).joint_types == ["r"]

    def test_offset_keeps_the_variable(self):
        robot = Robot((1, 0, 0, q1 + pi / 2))
        assert robot.qs == [q1]
        assert robot.dh_parameters == [(1, 0, 0, q1 + pi / 2)]
        assert robot.T[0, 0] == cos(q1 + pi / 2)  # offset kept in the kinematics (= -sin q1)

    def test_prismatic_offset_and_plain_symbols(self):
        x = Symbol("x")
        robot = Robot((0, 0, x + Rational(1, 2), 0, "p"))
        assert robot.qs == [x]
        assert robot.T[2, 3] == x + Rational(1, 2)

    def test_dof_equals_number_of_rows(self):
        assert Robot((l1, 0, 0, q1)).dof == 1
        assert puma560().dof == 6

    def test_joint_names(self):
        assert planar_2r().joint_names == ["joint1", "joint2"]
        robot = Robot((l1, 0, 0, q1), (l2, 0, 0, q2), joint_names=("shoulder", "elbow"))
        assert robot.joint_names == ["shoulder", "elbow"]

    @pytest.mark.parametrize("convention", ["standard", "Modified", " MODIFIED "])
    def test_convention_is_normalised(self, convention):
        assert Robot((l1, 0, 0, q1), convention=convention).convention == convention.strip().lower()


x_symbol = Symbol("x")
NOT_A_TRANSFORM = pose(translation=(1, 2, 3))
NOT_A_TRANSFORM[3, 0] = 1

# (case id, rows, keyword arguments, exception type, message fragments)
BAD_INPUTS = [
    ("no rows", (), {}, ValueError, ["at least one DH parameter row"]),
    ("row is a string", ((l1, 0, 0, q1), "abcd"), {}, ValueError, ["row 2", "list or tuple"]),
    ("row is a set", ({l1, 0, q1},), {}, ValueError, ["row 1", "list or tuple"]),
    ("row is a Matrix", (Matrix([l1, 0, 0, q1]),), {}, ValueError, ["row 1", "list or tuple"]),
    ("row of 3", ((l1, 0, 0),), {}, ValueError, ["row 1", "exactly 4 or 5"]),
    ("row of 6", ((l1, 0, 0, q1, "r", 1),), {}, ValueError, ["row 1", "exactly 4 or 5"]),
    (
        "joint type x",
        ((l1, 0, 0, q1, "x"),),
        {},
        ValueError,
        ["Invalid joint type", "'r'", "'p'", "'x'"],
    ),
    (
        "joint type word",
        ((l1, 0, 0, q1, "revolute"),),
        {},
        ValueError,
        ["Invalid joint type", "'revolute'"],
    ),
    ("theta without variable", ((l1, 0, 0, 0),), {}, ValueError, ["row 1", "joint variable"]),
    (
        "prismatic d without variable",
        ((l1, 0, 0, q2, "p"),),
        {},
        ValueError,
        ["row 1", "joint variable"],
    ),
    (
        "second row constant",
        ((l1, 0, 0, q1), (l2, 0, 0, pi / 2)),
        {},
        ValueError,
        ["row 2", "joint variable"],
    ),
    ("2*q1", ((l1, 0, 0, 2 * q1),), {}, ValueError, ["row 1", "coefficient 2"]),
    ("sin(q1)", ((l1, 0, 0, sin(q1)),), {}, ValueError, ["row 1", "non-linearly"]),
    ("q1**2", ((l1, 0, 0, q1**2),), {}, ValueError, ["row 1", "non-linearly"]),
    ("q1 + q2 in one entry", ((l1, 0, 0, q1 + q2),), {}, ValueError, ["row 1", "ambiguous"]),
    (
        "same variable twice",
        ((l1, 0, 0, q1), (l2, 0, 0, q1)),
        {},
        ValueError,
        ["q_1(t)", "rows 1 and 2"],
    ),
    (
        "variable in geometry",
        ((l1, 0, 0, q1), (q1, 0, 0, q2)),
        {},
        ValueError,
        ["row 2", "a entry", "q_1(t)"],
    ),
    ("own variable in alpha", ((l1, q1, 0, q1),), {}, ValueError, ["row 1", "alpha entry"]),
    ("symbolic offset q1 + l1", ((l1, 0, 0, q1 + l1),), {}, ValueError, ["row 1", "l_1"]),
    ("x*q1", ((l1, 0, 0, x_symbol * q1),), {}, ValueError, ["row 1", "q_1(t)"]),
    ("string entry", (("l1", 0, 0, q1),), {}, TypeError, ["row 1", "a", "'l1'"]),
    ("None entry", ((None, 0, 0, q1),), {}, TypeError, ["row 1", "NoneType"]),
    ("list entry", (([1], 0, 0, q1),), {}, TypeError, ["row 1", "list"]),
    ("base 3x3", ((l1, 0, 0, q1),), {"base": eye(3)}, ValueError, ["base", "4x4", "(3, 3)"]),
    (
        "base not rigid",
        ((l1, 0, 0, q1),),
        {"base": diag(2, 1, 1, 1)},
        ValueError,
        ["base", "SO(3)"],
    ),
    (
        "base reflection",
        ((l1, 0, 0, q1),),
        {"base": diag(1, 1, -1, 1)},
        ValueError,
        ["base", "det +1"],
    ),
    (
        "base last row",
        ((l1, 0, 0, q1),),
        {"base": NOT_A_TRANSFORM},
        ValueError,
        ["base", "[0, 0, 0, 1]"],
    ),
    ("base a string", ((l1, 0, 0, q1),), {"base": "I"}, TypeError, ["base", "4x4", "str"]),
    (
        "tool depends on q1",
        ((l1, 0, 0, q1),),
        {"tool": htmtra(x=q1)},
        ValueError,
        ["tool", "joint variables", "q_1(t)"],
    ),
    ("tool 4x3", ((l1, 0, 0, q1),), {"tool": zeros(4, 3)}, ValueError, ["tool", "4x4"]),
    (
        "convention craig",
        ((l1, 0, 0, q1),),
        {"convention": "craig"},
        ValueError,
        ["convention", "'standard'", "'modified'", "'craig'"],
    ),
    (
        "convention not a string",
        ((l1, 0, 0, q1),),
        {"convention": 3},
        ValueError,
        ["convention", "3"],
    ),
    (
        "joint_names too many",
        ((l1, 0, 0, q1),),
        {"joint_names": ["a", "b"]},
        ValueError,
        ["joint_names", "1", "('a', 'b')"],
    ),
    (
        "joint_names duplicate",
        ((l1, 0, 0, q1), (l2, 0, 0, q2)),
        {"joint_names": ["a", "a"]},
        ValueError,
        ["joint_names", "distinct"],
    ),
    (
        "joint_names empty",
        ((l1, 0, 0, q1),),
        {"joint_names": [""]},
        ValueError,
        ["joint_names", "non-empty"],
    ),
    (
        "joint_names not strings",
        ((l1, 0, 0, q1),),
        {"joint_names": [1]},
        ValueError,
        ["joint_names", "strings"],
    ),
]


@pytest.mark.parametrize(
    ("rows", "kwargs", "error", "fragments"),
    [case[1:] for case in BAD_INPUTS],
    ids=[case[0] for case in BAD_INPUTS],
)
def test_bad_input_is_rejected(rows, kwargs, error, fragments):
    with pytest.raises(error) as info:
        Robot(*rows, **kwargs)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} missing from {message!r}"


def test_bad_input_table_is_large_and_distinct():
    assert len({case[0] for case in BAD_INPUTS}) == len(BAD_INPUTS) >= 15


def test_matrix_entry_is_rejected():
    with pytest.raises(TypeError, match="row 1"):
        Robot((Matrix([1]), 0, 0, q1))


@pytest.mark.parametrize(
    "value", [nan, oo, float("nan"), float("inf")], ids=["nan", "oo", "float nan", "float inf"]
)
def test_non_finite_entry_is_rejected(value):
    with pytest.raises(ValueError, match="row 1"):
        Robot((value, 0, 0, q1))


def test_base_with_symbolic_translation_and_bad_rotation_is_rejected():
    base = diag(2, 1, 1, 1)
    base[0, 3] = x_symbol
    with pytest.raises(ValueError, match="base"):
        Robot((l1, 0, 0, q1), base=base)


# ---------------------------------------------------------------------------- 4.2 structure
class TestStructure:
    def test_qs_joint_types_and_joint_variables(self):
        robot = Robot((l1, 0, 0, q1), (0, pi / 2, q2, 0, "p"), (0, 0, d1, q3 + 1))
        assert robot.qs == [q1, q2, q3]
        assert robot.joint_types == ["r", "p", "r"]
        assert [robot.joint_type(i) for i in (1, 2, 3)] == ["r", "p", "r"]
        assert [robot.q(i) for i in (1, 2, 3)] == [q1, q2, q3]
        assert robot.q_dot(2) == q2.diff(t) == moro.abc.qd2

    def test_dh_parameters_are_the_rows_as_given(self):
        rows = [(l1, 0, 0, q1 + pi / 2, "r"), (0, -pi / 2, q2, pi / 2, "P")]
        robot = Robot(*rows)
        assert robot.dh_parameters == [row[:4] for row in rows]
        assert all(type(row) is tuple and len(row) == 4 for row in robot.dh_parameters)

    def test_dh_table(self):
        robot = Robot((l1, 0, 0, q1), (0, -pi / 2, q2, pi / 2, "p"))
        table = robot.dh_table
        assert isinstance(table, MutableDenseMatrix)
        assert table.shape == (3, 5)
        assert list(table[0, :]) == [Symbol(s) for s in ("i", "a_i", "alpha_i", "d_i", "theta_i")]
        assert "αᵢ" in sympy.pretty(table[0, :]) and "θᵢ" in sympy.pretty(table[0, :])
        assert list(table[1, :]) == [1, l1, 0, 0, q1]
        assert list(table[2, :]) == [2, 0, -pi / 2, q2, pi / 2]

    def test_Ts_are_dh_matrices(self):
        rows = [
            (a1, alpha1, d1, q1),
            (0.3, -pi / 2, q2, pi / 4, "p"),
            (l2, pi / 3, d2, q3 - pi / 6),
        ]
        robot = Robot(*rows)
        Ts = robot.Ts
        assert len(Ts) == 3
        for T_row, row in zip(Ts, rows):
            assert isinstance(T_row, MutableDenseMatrix)
            assert (T_row - dh(*row[:4])).expand() == zeros(4, 4)

    @pytest.mark.parametrize(
        "name",
        ["Ts", "joint_types", "qs", "dof", "dh_parameters", "dh_table", "T", "J", "joint_names"],
    )
    def test_read_only_properties(self, name):
        robot = planar_2r()
        with pytest.raises(AttributeError):
            setattr(robot, name, getattr(robot, name))

    def test_returned_structures_are_copies(self):
        robot = Robot((l1, 0, 0, q1), (0, 0, q2, 0, "p"))
        robot.qs.append(q3)
        robot.joint_types.append("r")
        robot.dh_parameters.clear()
        robot.joint_names.clear()
        robot.joint_limits.clear()
        robot.Ts[0][0, 3] = 99
        robot.dh_table[1, 1] = 99
        assert robot.qs == [q1, q2]
        assert robot.joint_types == ["r", "p"]
        assert len(robot.dh_parameters) == 2 and len(robot.joint_names) == 2
        assert len(robot.joint_limits) == 2
        assert robot.Ts[0][0, 3] == l1 * cos(q1)
        assert robot.dh_table[1, 1] == l1

    def test_returned_matrices_are_copies(self):
        robot = planar_2r()
        for getter in (
            lambda: robot.R_i0(1),
            lambda: robot.z(1),
            lambda: robot.r_o(2),
            lambda: robot.T_ij(2, 0),
            lambda: robot.T_ij(0, 2),
            lambda: robot.T_ij(1, 1),
            lambda: robot.J_point([0, 0, 0], 2),
        ):
            first = getter()
            assert isinstance(first, MutableDenseMatrix)
            expected = first.copy()
            first[0, 0] = 12345
            assert getter() == expected

    def test_dynamic_parameter_getters_are_copies(self):
        robot = planar_2r()
        robot.masses = [1, 2]
        robot.cm_positions = [(-lc1, 0, 0), (-lc2, 0, 0)]
        robot.gravity = (0, -g, 0)
        robot.masses[0] = 7
        robot.cm_positions[0][0] = 7
        robot.gravity[1] = 7
        assert robot.masses == [1, 2]
        assert robot.cm_positions[0] == Matrix([-lc1, 0, 0])
        assert robot.gravity == Matrix([0, -g, 0])


# ---------------------------------------------------------------------------- 4.3 kinematics
C1, S1 = cos(q1), sin(q1)
C12, S12 = cos(q1 + q2), sin(q1 + q2)
T_2R = Matrix(
    [
        [C12, -S12, 0, l1 * C1 + l2 * C12],
        [S12, C12, 0, l1 * S1 + l2 * S12],
        [0, 0, 1, 0],
        [0, 0, 0, 1],
    ]
)
J_2R = Matrix(
    [
        [-l1 * S1 - l2 * S12, -l2 * S12],
        [l1 * C1 + l2 * C12, l2 * C12],
        [0, 0],
        [0, 0],
        [0, 0],
        [1, 1],
    ]
)


class TestPlanar2R:
    def test_T_is_the_closed_form_structurally(self):
        T = planar_2r().T
        assert T.shape == (4, 4)
        for k in range(16):
            assert T[k] == T_2R[k], (k, T[k], T_2R[k])

    def test_J_is_the_closed_form_structurally(self):
        J = planar_2r().J
        assert J.shape == (6, 2)
        for k in range(12):
            assert J[k] == J_2R[k], (k, J[k], J_2R[k])
        assert J[3:, :] == Matrix([[0, 0], [0, 0], [1, 1]])

    def test_results_are_immutable(self):
        robot = planar_2r()
        for matrix in (robot.T, robot.J, robot.T_i0(0), robot.T_i0(1), robot.T_i0(2)):
            assert type(matrix) is ImmutableDenseMatrix
            with pytest.raises(TypeError):
                matrix[0, 0] = 1

    def test_frames(self):
        robot = planar_2r()
        assert robot.T_i0(0) == eye(4)
        assert robot.T_i0(2) == robot.T
        assert robot.T_i0(1) == dh(l1, 0, 0, q1)
        assert robot.R_i0(2) == T_2R[:3, :3]
        assert robot.z(0) == Matrix([0, 0, 1]) == robot.z(2)
        assert robot.r_o(0) == zeros(3, 1)
        assert robot.r_o(1) == Matrix([l1 * C1, l1 * S1, 0])
        assert robot.joint_axis(2) == Matrix([0, 0, 1])
        assert robot.joint_origin(2) == robot.r_o(1)

    def test_T_ij(self):
        robot = planar_2r()
        assert robot.T_ij(1, 1) == eye(4)
        assert robot.T_ij(2, 1) == dh(l2, 0, 0, q2)
        assert robot.T_ij(2, 0) == robot.T
        for i, j in ((0, 2), (1, 2), (0, 1)):
            assert simplify(robot.T_ij(i, j) * robot.T_ij(j, i)) == eye(4)

    @pytest.mark.parametrize(("i", "j"), [(0, 3), (3, 0), (-1, 1), (1, -1)])
    def test_T_ij_out_of_range(self, i, j):
        with pytest.raises(ValueError, match="between 0 and 2"):
            planar_2r().T_ij(i, j)

    @pytest.mark.parametrize("i", [-1, 3])
    def test_T_i0_out_of_range(self, i):
        with pytest.raises(ValueError, match="between 0 and 2"):
            planar_2r().T_i0(i)

    @pytest.mark.parametrize("i", [1.0, "1", None, True])
    def test_frame_index_must_be_an_integer(self, i):
        with pytest.raises(TypeError, match="index must be an integer"):
            planar_2r().T_i0(i)

    def test_J_point_zeroes_later_columns(self):
        robot = planar_2r()
        J1 = robot.J_point([0, 0, 0], 1)
        assert J1.shape == (6, 2)
        assert J1[:, 1] == zeros(6, 1)
        assert J1[:, 0] == Matrix([-l1 * S1, l1 * C1, 0, 0, 0, 1])
        J_tip = robot.J_point((l2, 0, 0), 1)  # the tip seen as a point of link 1 (q2 frozen at 0)
        assert J_tip[:, 1] == zeros(6, 1)
        assert (J_tip[:2, 0] - Matrix([-(l1 + l2) * S1, (l1 + l2) * C1])).expand() == zeros(2, 1)
        assert robot.J_point(Matrix([[0, 0, 0]]), 2) == robot.J

    @pytest.mark.parametrize("point", [[1, 2], "abc", [[1, 2], [3, 4]], Matrix([1, 2, 3, 4])])
    def test_J_point_bad_point(self, point):
        with pytest.raises(ValueError, match="three components"):
            planar_2r().J_point(point, 1)

    def test_exact_input_gives_no_floats_and_floats_stay_floats(self):
        exact = Robot((Rational(1, 2), pi / 2, 0, q1), (l1, -pi / 2, Rational(3, 10), q2))
        assert not exact.T.atoms(Float) and not exact.J.atoms(Float)
        assert puma560().T.atoms(Float)


def test_T_ij_of_a_spatial_arm_is_the_relative_pose():
    robot = spatial_arm(False)
    T_31 = numeric_function(robot, robot.T_ij(3, 1))
    T_13 = numeric_function(robot, robot.T_ij(1, 3))
    T_10 = numeric_function(robot, robot.T_i0(1))
    T_30 = numeric_function(robot, robot.T_i0(3))
    for q in np.random.default_rng(RNG_SEED).uniform(-np.pi, np.pi, (3, 4)):
        np.testing.assert_allclose(T_31(q), np.linalg.solve(T_10(q), T_30(q)), atol=1e-12)
        np.testing.assert_allclose(T_13(q) @ T_31(q), np.eye(4), atol=1e-12)


def test_J_point_matches_finite_differences_of_the_point():
    robot = spatial_arm(True)
    point = Matrix([0.1, -0.2, 0.3])
    rng = np.random.default_rng(RNG_SEED)
    for i in (2, 3):
        J = numeric_function(robot, robot.J_point(point, i))
        T_of_q = numeric_function(robot, robot.T_i0(i) * htmtra(*point))
        q = rng.uniform(-np.pi, np.pi, 4)
        np.testing.assert_allclose(J(q), finite_difference_jacobian(T_of_q, q), atol=1e-9)
        assert np.all(J(q)[:, i:] == 0)


def test_prismatic_columns_are_z_and_zero():
    robot = Robot((0, -pi / 2, q1, 0, "p"), (l1, pi / 2, 0, q2), (0, 0, q3, 0, "p"))
    J = robot.J
    for j in (1, 3):
        assert J[:, j - 1] == Matrix.vstack(robot.z(j - 1), zeros(3, 1))
        assert robot.J_point([1, 2, 3], 3)[:, j - 1] == J[:, j - 1]


def test_modified_convention_is_the_craig_product():
    rows = [(0, 0, d1, q1), (a1, -pi / 2, 0, q2), (a2, alpha1, q3, pi / 3, "p")]
    robot = Robot(*rows, convention="modified")
    product = eye(4)
    for k, (a, alpha, d, theta, *_) in enumerate(rows):
        craig = htmrot(alpha, "x") * htmtra(x=a) * htmrot(theta, "z") * htmtra(z=d)
        product = product * craig
        assert (robot.Ts[k] - craig).expand() == zeros(4, 4)
        assert (robot.T_i0(k + 1) - product).expand() == zeros(4, 4)
    assert robot.T == robot.T_i0(3)
    # joint axes: z of the frame after the row's Rx(alpha) Tx(a), i.e. z(i) in modified DH
    assert (Matrix(robot.joint_axis(3)) - robot.z(3)).expand() == zeros(3, 1)
    rng = np.random.default_rng(RNG_SEED)
    q = rng.uniform(-1, 1, 3)
    values = {d1: 0.3, a1: 0.2, a2: -0.4, alpha1: 0.7}
    J = numeric_function(robot, robot.J.subs(values))
    T_of_q = numeric_function(robot, robot.T.subs(values))
    np.testing.assert_allclose(J(q), finite_difference_jacobian(T_of_q, q), atol=1e-9)


class TestBaseAndTool:
    def test_T_is_base_times_chain_times_tool(self):
        plain, robot = spatial_arm(False), spatial_arm(True)
        assert robot.base == BASE and robot.tool == TOOL
        assert robot.T_i0(0) == BASE
        (T, _), (T_chain, _) = spatial_arm_functions(True), spatial_arm_functions(False)
        T_frame2 = numeric_function(robot, robot.T_i0(2))
        T_frame2_plain = numeric_function(plain, plain.T_i0(2))
        B, E = np.array(BASE, dtype=float), np.array(TOOL, dtype=float)
        for q in np.random.default_rng(RNG_SEED).uniform(-np.pi, np.pi, (3, 4)):
            np.testing.assert_allclose(T(q), B @ T_chain(q) @ E, atol=1e-12)
            np.testing.assert_allclose(T_frame2(q), B @ T_frame2_plain(q), atol=1e-12)

    def test_J_is_the_jacobian_of_the_tool_point(self):
        T, J = spatial_arm_functions(True)
        numeric = spatial_arm(True).numeric()
        for q in np.random.default_rng(RNG_SEED).uniform(-np.pi, np.pi, (3, 4)):
            np.testing.assert_allclose(J(q), finite_difference_jacobian(T, q), atol=1e-9)
            np.testing.assert_allclose(numeric.jacobian(q), J(q), atol=1e-9)
            np.testing.assert_allclose(numeric.fk(q), T(q), atol=1e-9)

    def test_tool_equals_an_extra_link_and_base_rotates_the_jacobian(self):
        reference = planar_2r()
        with_tool = Robot((l1, 0, 0, q1), (0, 0, 0, q2), tool=htmtra(x=l2))
        assert (with_tool.T - reference.T).expand() == zeros(4, 4)
        assert (with_tool.J - reference.J).expand() == zeros(6, 2)
        base = htmrot(pi / 2, "x") * htmtra(z=d1)
        rotated = Robot((l1, 0, 0, q1), (l2, 0, 0, q2), base=base)
        R = base[:3, :3]
        assert (rotated.T - base * reference.T).expand() == zeros(4, 4)
        assert (rotated.J - diag(R, R) * reference.J).expand() == zeros(6, 2)
        assert rotated.z(0) == R[:, 2]


# ---------------------------------------------------------------------------- symbolic quality
def _trig_arguments(term) -> set:
    return {f.args[0] for f in sympy.Mul.make_args(term) if isinstance(f, (sin, cos))}


def test_puma_T_has_merged_parallel_axis_angles():
    robot = puma560()
    T = robot.T
    atoms = T.atoms(sin, cos)
    assert sin(q2 + q3) in atoms and cos(q2 + q3) in atoms
    assert not {sin(q3), cos(q3)} & atoms  # q3 appears only merged with q2
    for entry in T:
        for term in sympy.Add.make_args(sympy.expand(entry)):
            arguments = _trig_arguments(term)
            assert not ({q2, q3} <= arguments), f"un-collapsed q2, q3 product {term} in {entry}"
    expected_x = (
        0.4318 * C1 * cos(q2)
        + 0.0203 * C1 * cos(q2 + q3)
        - 0.4318 * C1 * sin(q2 + q3)
        + 0.15005 * sin(q1)
    )
    assert (T[0, 3] - expected_x).expand() == 0
    assert T[0, 3].count_ops() <= expected_x.count_ops()


def test_6r_jacobian_equals_finite_differences():
    robot = Robot(*GENERAL_ROWS)
    J = numeric_function(robot, robot.J)
    T = numeric_function(robot, robot.T)
    for q in np.random.default_rng(RNG_SEED + 1).uniform(-np.pi, np.pi, (5, 6)):
        np.testing.assert_allclose(J(q), finite_difference_jacobian(T, q), rtol=0, atol=1e-9)


def test_static_symbol_joints_give_no_warning():
    x, y = symbols("x y")
    robot = Robot((l1, 0, 0, x), (l2, 0, 0, y))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _ = robot.T, robot.J, robot.J_point([0, 0, 0], 1)


# ---------------------------------------------------------------------------- 4.4 indices
@pytest.mark.parametrize(
    ("call", "fragments"),
    [
        (lambda r: r.joint_type(0), ["joint index 0 out of range", "1 to 2"]),
        (lambda r: r.joint_type(3), ["joint index 3 out of range", "1 to 2"]),
        (lambda r: r.q(3), ["joint index 3 out of range"]),
        (lambda r: r.q_dot(-1), ["joint index -1 out of range"]),
        (lambda r: r.J_point([0, 0, 0], 0), ["link index 0 out of range", "1 to 2"]),
        (lambda r: r.J_point([0, 0, 0], 3), ["link index 3 out of range"]),
        (lambda r: r.joint_axis(3), ["index 3 out of range", "1 to 2"]),
    ],
)
def test_index_out_of_range(call, fragments):
    with pytest.raises(IndexError) as info:
        call(planar_2r())
    for fragment in fragments:
        assert fragment in str(info.value)


@pytest.mark.parametrize("index", [1.0, "1", None, True, np.float64(1.0)])
@pytest.mark.parametrize("method", ["joint_type", "q", "q_dot"])
def test_index_must_be_an_integer(method, index):
    with pytest.raises(TypeError, match="index must be an integer") as info:
        getattr(planar_2r(), method)(index)
    assert type(index).__name__ in str(info.value)


def test_J_point_index_must_be_an_integer():
    with pytest.raises(TypeError, match="index must be an integer"):
        planar_2r().J_point([0, 0, 0], 1.0)


LINK_METHODS = [
    "m",
    "r_cm",
    "J_cm_i",
    "Jv_cm_i",
    "Jw_cm_i",
    "v_cm",
    "w",
    "w_rel0",
    "I_cm",
    "I_cm0",
    "link_kinetic_energy",
    "link_potential_energy",
]


@pytest.mark.parametrize("method", LINK_METHODS)
def test_dynamics_link_index_validation(method):
    """Section 4.4 for the link-indexed dynamics methods (they land with the dynamics issue)."""
    robot = planar_2r()
    if not hasattr(robot, method):
        pytest.skip(f"Robot.{method} is part of the symbolic dynamics, not implemented yet")
    robot.masses = None
    robot.inertia_tensors = None
    robot.cm_positions = [(-lc1, 0, 0), (-lc2, 0, 0)]
    robot.gravity = (0, -g, 0)
    with pytest.raises(IndexError, match="link index 0 out of range"):
        getattr(robot, method)(0)
    with pytest.raises(IndexError, match="link index 3 out of range"):
        getattr(robot, method)(3)
    with pytest.raises(TypeError, match="index must be an integer"):
        getattr(robot, method)(1.0)


# ---------------------------------------------------------------------------- 4.5 limits, qis_range
class TestJointLimits:
    def test_defaults(self):
        robot = Robot((l1, 0, 0, q1), (0, 0, q2, 0, "p"))
        assert robot.joint_limits == [(-pi, pi), (0, 1000)]

    def test_original_objects_are_stored(self):
        robot = planar_2r()
        limits = [(-pi / 2, pi / 2), (Rational(-1, 3), 2.5)]
        robot.joint_limits = limits
        assert robot.joint_limits == limits
        assert robot.joint_limits[0][0] is limits[0][0]
        robot.joint_limits = [[-1, 1], (0, 0)]
        assert robot.joint_limits == [(-1, 1), (0, 0)]

    def test_setting_limits_takes_effect_in_the_numeric_robot(self):
        robot = Robot((1, 0, 0, q1), (1, 0, 0, q2))
        np.testing.assert_allclose(robot.numeric().joint_limits, [[-np.pi, np.pi]] * 2)
        robot.joint_limits = [(-1, 1), (-0.5, 2)]
        np.testing.assert_allclose(robot.numeric().joint_limits, [[-1, 1], [-0.5, 2]])

    @pytest.mark.parametrize(
        ("limits", "fragments"),
        [
            ([(-1, 1)], ["joint limits", "DOF"]),
            ([(-1, 1)] * 3, ["joint limits", "DOF"]),
            (5, ["joint limits"]),
            ([(-1, 1), (1, 2, 3)], ["joint 2", "2-tuple"]),
            ([(-1, 1), 1.0], ["joint 2", "2-tuple"]),
            ([(-1, 1), (l1, 1)], ["joint 2", "numeric"]),
            ([(-1, 1), (None, 1)], ["joint 2", "numeric"]),
            ([(-1, 1), ("a", 1)], ["joint 2", "numeric"]),
            ([(-1, 1), (float("nan"), 1)], ["joint 2", "NaN"]),
            ([(-1, 1), (0, float("inf"))], ["joint 2", "infinite"]),
            ([(-1, 1), (-oo, 0)], ["joint 2", "infinite"]),
            ([(-1, 1), (2, 1)], ["joint 2", "lower <= upper"]),
            ([(3, 1), (-1, 1)], ["joint 1", "lower <= upper"]),
        ],
    )
    def test_setter_errors(self, limits, fragments):
        robot = planar_2r()
        with pytest.raises(ValueError) as info:
            robot.joint_limits = limits
        for fragment in fragments:
            assert fragment in str(info.value)
        assert robot.joint_limits == [(-pi, pi), (-pi, pi)]  # unchanged

    def test_nan_in_joint_2_matches_the_contract_pattern(self):
        with pytest.raises(ValueError, match=r"joint 2.*NaN"):
            planar_2r().joint_limits = [(-1, 1), (0, math.nan)]

    def test_numpy_array_of_pairs_is_accepted(self):
        robot = planar_2r()
        robot.joint_limits = np.array([[-1.0, 1.0], [-2.0, 2.0]])
        assert robot.joint_limits == [(-1.0, 1.0), (-2.0, 2.0)]


def test_qis_range():
    robot = planar_2r()
    with pytest.raises(ValueError) as info:
        _ = robot.qis_range
    assert "qis_range" in str(info.value) and "not been set" in str(info.value)
    value = object()
    robot.qis_range = value
    assert robot.qis_range is value


# ---------------------------------------------------------------------------- display
def test_notebook_displays_mention_joint_types_and_convention():
    robot = Robot((l1, 0, 0, q1), (0, -pi / 2, q2, 0, "p"), convention="modified")
    html, latex = robot._repr_html_(), robot._repr_latex_()
    for text in (html, latex):
        assert "revolute" in text and "prismatic" in text and "modified" in text
    assert html.startswith("<table") and latex.startswith("$") and latex.endswith("$")
    assert "standard" in planar_2r()._repr_html_() and "standard" in planar_2r()._repr_latex_()


# ---------------------------------------------------------------------------- moro, moro.version
def test_core_all():
    assert moro.core.__all__ == ["Robot"]
    assert moro.Robot is moro.core.Robot


def test_version():
    assert moro.__version__ == moro.version.__version__ == importlib.metadata.version("moro")


def test_import_moro_leaves_heavy_modules_unloaded():
    # What `import moro` loads is the cause of its cost; the time itself is a benchmark's
    # business (bench_memory.py), not a unit test's: it varies tenfold with the machine's load.
    heavy = ["matplotlib.pyplot", "pinocchio", "IPython", "yourdfpy", "meshcat", "mujoco", "dask"]
    code = (
        "import json, sys\n"
        "import moro, moro.core, moro.abc\n"
        f"print(json.dumps([m for m in {heavy!r} if m in sys.modules]))\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert json.loads(result.stdout) == []


# ---------------------------------------------------------------------------- 3. moro.abc
GREEK = [
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "zeta",
    "eta",
    "theta",
    "iota",
    "kappa",
    "mu",
    "nu",
    "xi",
    "omicron",
    "rho",
    "sigma",
    "tau",
    "upsilon",
    "phi",
    "chi",
    "psi",
    "omega",
]
FAMILIES = [
    ("theta", "theta_{}"),
    ("alpha", "alpha_{}"),
    ("l", "l_{}"),
    ("lc", "l_c{}"),
    ("d", "d_{}"),
    ("m", "m_{}"),
    ("a", "a_{}"),
]


class TestAbc:
    def test_time_and_gravity(self):
        assert moro.abc.t == Symbol("t") and moro.abc.t.is_real is None
        assert moro.abc.g == Symbol("g") and moro.abc.g.is_real is None

    @pytest.mark.parametrize("i", range(1, 7))
    def test_joint_symbols(self, i):
        q = getattr(moro.abc, f"q{i}")
        assert q == dynamicsymbols(f"q_{i}")
        assert q.args == (t,)
        assert getattr(moro.abc, f"qd{i}") == q.diff(t)
        assert getattr(moro.abc, f"qdd{i}") == q.diff(t, 2)

    @pytest.mark.parametrize(("python_name", "sympy_name"), FAMILIES + [("tau", "tau_{}")])
    def test_real_families(self, python_name, sympy_name):
        for i in range(1, 7):
            symbol = getattr(moro.abc, f"{python_name}{i}")
            assert type(symbol) is Symbol
            assert symbol.name == sympy_name.format(i)
            assert symbol.is_real is True
            assert symbol == Symbol(sympy_name.format(i), real=True)

    def test_greek_letters(self):
        for name in GREEK:
            symbol = getattr(moro.abc, name)
            assert symbol == Symbol(name, real=True) and symbol.is_real is True

    def test_available_symvars(self):
        abc = moro.abc
        expected = [abc.g, abc.t]
        expected += [
            getattr(abc, f"{prefix}{i}") for prefix in ("q", "qd", "qdd") for i in range(1, 7)
        ]
        expected += [getattr(abc, f"{name}{i}") for name, _ in FAMILIES for i in range(1, 7)]
        expected += [getattr(abc, name) for name in GREEK]
        assert len(abc.available_symvars) == 84
        assert abc.available_symvars == expected
        assert tau1 not in abc.available_symvars


# --- checks at the door (architecture issue): refused inputs raise moro errors naming them -----

REFUSED_AT_CONSTRUCTION = [
    ("complex entry", ((1 + 2j, 0, 0, q1),), {}, ValueError, ["row 1: a", "real"]),
    ("imaginary unit", ((sympy.I, 0, 0, q1),), {}, ValueError, ["row 1: a", "real"]),
    ("NaN entry", ((l1, math.nan, 0, q1),), {}, ValueError, ["row 1: alpha", "finite"]),
    ("infinite entry", ((l1, 0, sympy.oo, q1),), {}, ValueError, ["row 1: d", "finite"]),
    (
        "base with NaN",
        ((l1, 0, 0, q1),),
        {"base": np.array([[1, 0, 0, math.nan], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])},
        ValueError,
        ["base", "finite"],
    ),
    ("joint_names a string", ((l1, 0, 0, q1), (l2, 0, 0, q2)), {"joint_names": "ab"}, TypeError,
     ["joint_names", "'ab'"]),
]  # fmt: skip


@pytest.mark.parametrize(
    ("rows", "kwargs", "error", "fragments"),
    [case[1:] for case in REFUSED_AT_CONSTRUCTION],
    ids=[case[0] for case in REFUSED_AT_CONSTRUCTION],
)
def test_construction_refuses_non_finite_and_complex_input(rows, kwargs, error, fragments):
    from moro.errors import MoroError

    with pytest.raises(error) as info:
        Robot(*rows, **kwargs)
    assert isinstance(info.value, MoroError)
    for fragment in fragments:
        assert fragment in str(info.value)


@pytest.mark.parametrize(
    ("joints", "error"), [(5, TypeError), ([3], IndexError), ([1.0], TypeError)]
)
def test_continuous_joints_errors_name_the_argument(joints, error):
    robot = Robot((l1, 0, 0, q1), (l2, 0, 0, q2))
    with pytest.raises(error, match="continuous_joints"):
        robot.continuous_joints = joints


def test_public_names_of_robot_are_those_of_the_compatible_api():
    public = {name for name in dir(Robot) if not name.startswith("_")}
    assert {"inertia_matrix", "coriolis_matrix", "gravity_vector", "dynamic_model", "m",
            "inverse_dynamics_function", "numeric", "to_urdf", "from_urdf"} <= public  # fmt: skip
    assert not any(name.startswith("_symbol") for name in dir(Robot))  # no mixin internals


def test_setting_limits_or_continuous_joints_drops_the_numeric_model():
    robot = Robot((l1, 0, 0, q1), (l2, 0, 0, q2))
    values = {l1: 1.0, l2: 0.5}
    first = robot.numeric(values)
    assert robot.numeric(values) is first
    robot.joint_limits = [(-1, 1), (-2, 2)]
    second = robot.numeric(values)
    assert second is not first
    robot.continuous_joints = [1]
    assert robot.numeric(values) is not second
