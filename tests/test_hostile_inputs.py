"""Hostile inputs (issue "Reliability", item 1): a table of bad calls, each with the
``moro.errors`` class it raises and a fragment of its message that names the argument.

The rows carry the findings of the hostile-input probe (ids ``B1``..``B25``, ``A1`` and the
"poor" items: complex and non-finite entries, unphysical inertias, bad parameter values, bools
and masked arrays as states, overflow reported as such, bad options, URDF and CLI inputs), plus
the neighbours of each: every number that enters is finite and real or refused where it enters.
For every row, ``error.argument`` is a non-empty string. A row that fails because of a module
under repair is marked ``xfail(strict=True)`` naming the file, so it shows when it is fixed.
The robots are tiny and the samples few: the table runs in seconds.
"""

from __future__ import annotations

import functools
import math
import re
import warnings
from collections.abc import Callable

import numpy as np
import pytest
import sympy as sp

from moro import Robot, robots, util, workspace
from moro import differential_kinematics as dk
from moro import dynamics as dyn
from moro import inverse_kinematics as ik
from moro import trajectory as traj
from moro import transformations as tr
from moro import urdf as moro_urdf
from moro import visualization as vis
from moro.abc import l1, q1, q2
from moro.cli import main
from moro.errors import (
    InvalidFileError,
    InvalidIndexError,
    InvalidTypeError,
    InvalidValueError,
    MissingParameterError,
    MoroError,
    UnphysicalInertiaWarning,
    UnsupportedRobotError,
)

NAN = math.nan
INF = math.inf
VALUE = InvalidValueError
TYPE = InvalidTypeError
INDEX = InvalidIndexError
FILE = InvalidFileError


# ---------------------------------------------------------------------- small robots
@functools.cache
def _arm() -> Robot:
    """A planar 2R arm with unit links, unit masses at the link ends and gravity along -y."""
    robot = Robot((1, 0, 0, q1), (1, 0, 0, q2))
    robot.masses = [1, 1]
    robot.cm_positions = [(-0.5, 0, 0), (-0.5, 0, 0)]
    robot.inertia_tensors = [sp.eye(3) / 10, sp.eye(3) / 10]
    robot.gravity = (0, -9.81, 0)
    return robot


def arm() -> Robot:
    return _arm()


@functools.cache
def num():
    return arm().numeric()


@functools.cache
def ur5():
    return robots.ur5()


def one_link() -> Robot:
    return Robot((1, 0, 0, q1))


def symbolic_link() -> Robot:
    return Robot((l1, 0, 0, q1))


def with_t(name: str, value) -> Callable[[], None]:
    """Set attribute ``name`` of a fresh 2-joint robot to ``value``."""

    def call() -> None:
        robot = Robot((1, 0, 0, q1), (1, 0, 0, q2))
        setattr(robot, name, value)

    return call


def tool(entry: tuple[int, int], value) -> np.ndarray:
    """The identity with one entry replaced (a NaN translation, a scale, a complex number)."""
    matrix = np.eye(4, dtype=complex if isinstance(value, complex) else float)
    matrix[entry] = value
    return matrix


def urdf_text(body: str = "", joint: str = "") -> str:
    """A 1-joint URDF document with ``body`` in link ``b`` and ``joint`` inside the joint."""
    joint = joint or ('<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>')
    return (
        '<robot name="r"><link name="a"/>'
        f'<link name="b">{body}</link>'
        f'<joint name="j" type="revolute"><parent link="a"/><child link="b"/>'
        f'<origin xyz="1 0 0"/>{joint}</joint></robot>'
    )


def from_urdf(text, **options):
    return lambda: Robot.from_urdf(text, **options)


def import_urdf(text, **options):
    return lambda: moro_urdf.robot_from_urdf(text, **options)


def sp_tool(entry: tuple[int, int], value) -> sp.Matrix:
    """The SymPy identity with one entry replaced (``sp.nan``, ``sp.oo``)."""
    matrix = sp.eye(4)
    matrix[entry] = value
    return matrix


def inertial(mass="1", ixx="1", iyy="1", izz="1", ixy="0") -> str:
    return (
        f'<inertial><mass value="{mass}"/><origin xyz="0 0 0"/>'
        f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>'
    )


Q = np.zeros(2)
HUGE = np.full(2, 1e200)


def row(label: str, call: Callable, error: type[MoroError], match: str, xfail: str = ""):
    """One table row; ``xfail`` names the file at fault and what is wrong there."""
    marks = [pytest.mark.xfail(strict=True, reason=xfail)] if xfail else []
    return pytest.param(call, error, match, id=label, marks=marks)


# ---------------------------------------------------------------------- core: rows and transforms
CORE = [
    row("row-complex", lambda: Robot((1 + 2j, 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-sympy-I", lambda: Robot((sp.I, 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-complex-alpha", lambda: Robot((1, 2j, 0, q1)), VALUE, r"row 1: alpha"),
    row("row-nan-d", lambda: Robot((1, 0, NAN, q1)), VALUE, r"row 1: d"),
    row("row-inf-a", lambda: Robot((INF, 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-minus-inf", lambda: Robot((1, -INF, 0, q1)), VALUE, r"row 1: alpha"),
    row("row-sympy-oo", lambda: Robot((sp.oo, 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-sympy-zoo", lambda: Robot((sp.zoo, 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-sympy-nan", lambda: Robot((sp.nan, 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-nan-offset", lambda: Robot((1, 0, 0, q1 + NAN)), VALUE, r"row 1: theta"),
    row("row-string", lambda: Robot(("abc", 0, 0, q1)), TYPE, r"row 1: a"),
    row("row-none", lambda: Robot((None, 0, 0, q1)), TYPE, r"row 1: a"),
    row("row-bool", lambda: Robot((True, 0, 0, q1)), TYPE, r"row 1: a"),
    row("row-short", lambda: Robot((1, 0, 0)), VALUE, r"row 1"),
    row("row-long", lambda: Robot((1, 0, 0, q1, "r", 5)), VALUE, r"row 1"),
    row("row-not-a-sequence", lambda: Robot(5), VALUE, r"row 1"),
    row("row-joint-type", lambda: Robot((1, 0, 0, q1, "x")), VALUE, r"joint type"),
    row("row-joint-type-int", lambda: Robot((1, 0, 0, q1, 5)), VALUE, r"joint type"),
    row("row-second-bad", lambda: Robot((1, 0, 0, q1), (1, 0, NAN, q2)), VALUE, r"row 2: d"),
    row(
        "row-repeated-variable", lambda: Robot((1, 0, 0, q1), (1, 0, 0, q1)), VALUE, r"rows 1 and 2"
    ),
    row("row-array-entry", lambda: Robot((np.array([1, 2]), 0, 0, q1)), TYPE, r"row 1: a"),
    row(
        "convention-unknown", lambda: Robot((1, 0, 0, q1), convention="craig"), VALUE, "convention"
    ),
    row("convention-int", lambda: Robot((1, 0, 0, q1), convention=5), VALUE, "convention"),
    row(
        "B1-tool-nan", lambda: Robot((1, 0, 0, q1), tool=tool((0, 3), NAN)), VALUE, r"tool\[0, 3\]"
    ),
    row(
        "B1-tool-inf", lambda: Robot((1, 0, 0, q1), tool=tool((0, 3), INF)), VALUE, r"tool\[0, 3\]"
    ),
    row(
        "B3-base-nan", lambda: Robot((1, 0, 0, q1), base=tool((0, 3), NAN)), VALUE, r"base\[0, 3\]"
    ),
    row("base-complex", lambda: Robot((1, 0, 0, q1), base=tool((0, 3), 1j)), VALUE, r"base"),
    row("base-scaled", lambda: Robot((1, 0, 0, q1), base=tool((0, 0), 2.0)), VALUE, r"base"),
    row("base-3x3", lambda: Robot((1, 0, 0, q1), base=np.eye(3)), VALUE, r"base"),
    row("base-string", lambda: Robot((1, 0, 0, q1), base="eye"), TYPE, r"base"),
    row("base-bottom-row", lambda: Robot((1, 0, 0, q1), base=tool((3, 0), 1.0)), VALUE, r"base"),
    row("base-joint-variable", lambda: Robot((1, 0, 0, q1), base=tr.htmtra(q1)), VALUE, r"base"),
    row(
        "tool-sympy-nan",
        lambda: Robot((1, 0, 0, q1), tool=sp_tool((1, 3), sp.nan)),
        VALUE,
        r"tool\[1, 3\]",
    ),
    row(
        "tool-sympy-oo",
        lambda: Robot((1, 0, 0, q1), tool=sp_tool((2, 3), -sp.oo)),
        VALUE,
        r"tool\[2, 3\]",
    ),
    row("tool-ragged", lambda: Robot((1, 0, 0, q1), tool=[[1, 0], [0]]), TYPE, r"tool"),
    row(
        "B4-joint-names-string",
        lambda: Robot((1, 0, 0, q1), (1, 0, 0, q2), joint_names="ab"),
        TYPE,
        "joint_names",
    ),
    row(
        "joint-names-count",
        lambda: Robot((1, 0, 0, q1), joint_names=["a", "b"]),
        VALUE,
        "joint_names",
    ),
    row(
        "joint-names-repeated",
        lambda: Robot((1, 0, 0, q1), (1, 0, 0, q2), joint_names=["a", "a"]),
        VALUE,
        "joint_names",
    ),
    row("joint-names-empty", lambda: Robot((1, 0, 0, q1), joint_names=[""]), VALUE, "joint_names"),
    row("joint-names-int", lambda: Robot((1, 0, 0, q1), joint_names=[5]), VALUE, "joint_names"),
    row(
        "joint-names-control",
        lambda: Robot((1, 0, 0, q1), joint_names=["a\x00b"]).to_urdf(),
        VALUE,
        r"joint 1 is named .*U\+0000",
    ),
    row(
        "joint-names-surrogate",
        lambda: Robot((1, 0, 0, q1), joint_names=["a\ud800"]).to_urdf(),
        VALUE,
        r"joint 1 is named .*U\+D800",
    ),
    row(
        "joint-names-newline",
        lambda: Robot((1, 0, 0, q1), (1, 0, 0, q2), joint_names=["a", "b\n"]).to_urdf(),
        VALUE,
        r"joint 2 is named .*U\+000A",
    ),
]

# ---------------------------------------------------------------------- core: setters and methods
SETTERS = [
    row("B5-negative-mass", with_t("masses", [-1.0, 1.0]), VALUE, "mass of link 1"),
    row("mass-nan", with_t("masses", [1.0, NAN]), VALUE, "mass of link 2"),
    row("mass-inf", with_t("masses", [INF, 1.0]), VALUE, "mass of link 1"),
    row("mass-complex", with_t("masses", [1j, 1.0]), VALUE, "mass of link 1"),
    row("mass-sympy-I", with_t("masses", [sp.I, 1.0]), VALUE, "mass of link 1"),
    row("mass-string", with_t("masses", ["abc", 1.0]), TYPE, "mass of link 1"),
    row("mass-bool", with_t("masses", [True, 1.0]), TYPE, "mass of link 1"),
    row("mass-count", with_t("masses", [1.0]), VALUE, "^masses: "),
    row("mass-scalar", with_t("masses", 5), TYPE, "masses"),
    row(
        "B7-com-nan",
        with_t("cm_positions", [(0, 0, NAN), (0, 0, 0)]),
        VALUE,
        r"centre of mass of link 1",
    ),
    row(
        "com-inf",
        with_t("cm_positions", [(0, 0, 0), (INF, 0, 0)]),
        VALUE,
        r"centre of mass of link 2",
    ),
    row(
        "com-complex",
        with_t("cm_positions", [(0, 1j, 0), (0, 0, 0)]),
        VALUE,
        r"centre of mass of link 1",
    ),
    row(
        "com-length",
        with_t("cm_positions", [(0, 0), (0, 0, 0)]),
        VALUE,
        r"centre of mass of link 1",
    ),
    row("com-count", with_t("cm_positions", [(0, 0, 0)]), VALUE, "^cm_positions: "),
    row(
        "com-string", with_t("cm_positions", ["abc", (0, 0, 0)]), VALUE, r"centre of mass of link 1"
    ),
    row(
        "inertia-nan",
        with_t("inertia_tensors", [np.diag([NAN, 1, 1]), np.eye(3)]),
        VALUE,
        "inertia tensor of link 1",
    ),
    row(
        "inertia-negative-definite",
        with_t("inertia_tensors", [-sp.eye(3), sp.eye(3)]),
        VALUE,
        "inertia tensor of link 1",
    ),
    row(
        "inertia-not-symmetric",
        with_t("inertia_tensors", [sp.eye(3), sp.Matrix([[1, 0.5, 0], [0, 1, 0], [0, 0, 1]])]),
        VALUE,
        "inertia tensor of link 2",
    ),
    row(
        "inertia-2x2",
        with_t("inertia_tensors", [sp.eye(2), sp.eye(3)]),
        VALUE,
        "inertia tensor of link 1",
    ),
    row(
        "inertia-complex",
        with_t("inertia_tensors", [sp.eye(3) * sp.I, sp.eye(3)]),
        VALUE,
        "inertia tensor of link 1",
    ),
    row(
        "inertia-string",
        with_t("inertia_tensors", ["abc", sp.eye(3)]),
        VALUE,
        "inertia tensor of link 1",
    ),
    row("inertia-count", with_t("inertia_tensors", [sp.eye(3)]), VALUE, "^inertia_tensors: "),
    row("B6-gravity-inf", with_t("gravity", (0, INF, 0)), VALUE, r"gravity\[1\]"),
    row("gravity-nan", with_t("gravity", (0, 0, NAN)), VALUE, r"gravity\[2\]"),
    row("gravity-complex", with_t("gravity", (0, 0, 9.81j)), VALUE, r"gravity"),
    row("gravity-length", with_t("gravity", (0, -9.81)), VALUE, r"gravity"),
    row("gravity-string", with_t("gravity", "down"), VALUE, r"gravity"),
    row(
        "limits-reversed",
        with_t("joint_limits", [(1, -1), (-1, 1)]),
        VALUE,
        "joint limits, joint 1",
    ),
    row("limits-nan", with_t("joint_limits", [(NAN, 1), (-1, 1)]), VALUE, "joint limits, joint 1"),
    row(
        "limits-complex",
        with_t("joint_limits", [(-1, 1), (-1j, 1)]),
        VALUE,
        "joint limits, joint 2",
    ),
    row("limits-count", with_t("joint_limits", [(-1, 1)]), VALUE, "joint limits"),
    row("limits-not-pairs", with_t("joint_limits", [1, 2]), VALUE, "joint limits, joint 1"),
    row("limits-string", with_t("joint_limits", "wide"), VALUE, "joint limits"),
    row("continuous-int", with_t("continuous_joints", 5), TYPE, "continuous_joints"),
    row("continuous-zero", with_t("continuous_joints", [0]), INDEX, "continuous_joints"),
    row("continuous-out-of-range", with_t("continuous_joints", [3]), INDEX, "continuous_joints"),
    row("continuous-string", with_t("continuous_joints", ["a"]), TYPE, "continuous_joints"),
    row("continuous-float", with_t("continuous_joints", [1.5]), TYPE, "continuous_joints"),
    row("continuous-bool", with_t("continuous_joints", [True]), TYPE, "continuous_joints"),
    row("T_i0-negative", lambda: arm().T_i0(-1), VALUE, "frame index"),
    row("T_i0-too-big", lambda: arm().T_i0(99), VALUE, "frame index"),
    row("T_i0-float", lambda: arm().T_i0(1.5), TYPE, "frame"),
    row("T_i0-string", lambda: arm().T_i0("1"), TYPE, "frame"),
    row("q-zero", lambda: arm().q(0), INDEX, "joint"),
    row("joint_type-too-big", lambda: arm().joint_type(5), INDEX, "joint"),
    row("m-zero", lambda: arm().m(0), INDEX, "link"),
    row("I_cm-bool", lambda: arm().I_cm(True), TYPE, "link"),
    row("J_point-nan", lambda: arm().J_point((NAN, 0, 0), 1), VALUE, "point"),
    row("J_point-length", lambda: arm().J_point((0, 0), 1), VALUE, "point"),
    row("T_ij-bad", lambda: arm().T_ij(0, 7), VALUE, "frame index"),
]

# ---------------------------------------------------------------------- robot.numeric(parameters)
PARAMETERS = [
    row(
        "B8-parameter-nan", lambda: symbolic_link().numeric({l1: NAN}), VALUE, r"parameters\[l_1\]"
    ),
    row(
        "B9-parameter-overflow",
        lambda: symbolic_link().numeric({l1: 1e400}),
        VALUE,
        r"parameters\[l_1\]",
    ),
    row("parameter-inf", lambda: symbolic_link().numeric({l1: -INF}), VALUE, r"parameters\[l_1\]"),
    row(
        "parameter-string", lambda: symbolic_link().numeric({l1: "abc"}), TYPE, r"parameters\[l_1\]"
    ),
    row(
        "parameter-array",
        lambda: symbolic_link().numeric({l1: np.array([1, 2])}),
        TYPE,
        r"parameters\[l_1\]",
    ),
    row(
        "parameter-complex",
        lambda: symbolic_link().numeric({l1: 1 + 1j}),
        VALUE,
        r"parameters\[l_1\]",
    ),
    row(
        "parameter-sympy-I",
        lambda: symbolic_link().numeric({l1: sp.I}),
        VALUE,
        r"parameters\[l_1\]",
    ),
    row("parameter-bool", lambda: symbolic_link().numeric({l1: True}), TYPE, r"parameters\[l_1\]"),
    row("parameter-none", lambda: symbolic_link().numeric({l1: None}), VALUE, r"parameters\[l_1\]"),
    row("parameters-list", lambda: symbolic_link().numeric([1.0]), TYPE, "parameters"),
    row("parameters-missing", lambda: symbolic_link().numeric(), MissingParameterError, "l_1"),
    row(
        "parameters-missing-empty",
        lambda: symbolic_link().numeric({}),
        MissingParameterError,
        "l_1",
    ),
    row(
        "parameter-assumptions",
        lambda: symbolic_link().numeric({sp.Symbol("l_1"): 1.0}),
        VALUE,
        r"parameters.*assumptions",
    ),
    row("parameter-key-number", lambda: symbolic_link().numeric({1: 2.0}), TYPE, "parameters"),
    row(
        "B10-to-urdf-parameter-nan",
        lambda: symbolic_link().to_urdf(parameters={l1: NAN}),
        VALUE,
        r"parameters\[l_1\]",
    ),
]

# ---------------------------------------------------------------------- NumericRobot calls
NUMERIC = [
    row("fk-shape", lambda: num().fk([0.0]), VALUE, r"\bq\b"),
    row("fk-3d", lambda: num().fk(np.zeros((1, 1, 2))), VALUE, r"\bq\b"),
    row("fk-nan", lambda: num().fk([NAN, 0]), VALUE, r"\bq\b"),
    row("fk-inf", lambda: num().fk([0, INF]), VALUE, r"\bq\b"),
    row("fk-batch-nan", lambda: num().fk([[0, 0], [NAN, 0]]), VALUE, r"\bq\b"),
    row("fk-bool", lambda: num().fk(np.array([True, False])), TYPE, r"\bq\b"),
    row("fk-masked", lambda: num().fk(np.ma.masked_array(Q, mask=[1, 0])), TYPE, r"\bq\b"),
    row("fk-complex", lambda: num().fk([1j, 0]), VALUE, r"\bq\b"),
    row("fk-string", lambda: num().fk(["a", "b"]), TYPE, r"\bq\b"),
    row("fk-none", lambda: num().fk(None), TYPE, r"\bq\b"),
    row("fk-ragged", lambda: num().fk([[0, 0], [0]]), TYPE, r"\bq\b"),
    row("fk-frame-too-big", lambda: num().fk(Q, frame=99), VALUE, "frame"),
    row("fk-frame-name", lambda: num().fk(Q, frame="nope"), VALUE, "frame"),
    row("fk-frame-float", lambda: num().fk(Q, frame=1.5), TYPE, "frame"),
    row("frames-nan", lambda: num().frames([NAN, 0]), VALUE, r"\bq\b"),
    row("jacobian-nan", lambda: num().jacobian([NAN, 0]), VALUE, r"\bq\b"),
    row("jacobian-frame", lambda: num().jacobian(Q, frame=-7), VALUE, "frame"),
    row("rnea-qd-shape", lambda: num().rnea(Q, [0.0], Q), VALUE, r"\bqd\b"),
    row("rnea-qdd-nan", lambda: num().rnea(Q, Q, [NAN, 0]), VALUE, r"\bqdd\b"),
    row(
        "rnea-batch-mismatch",
        lambda: num().rnea(np.zeros((3, 2)), np.zeros((2, 2)), Q),
        VALUE,
        r"qd",
    ),
    row("rnea-overflow", lambda: num().rnea(Q, HUGE, Q), VALUE, r"overflow"),
    row("aba-overflow", lambda: num().aba(Q, Q, np.full(2, 1e308)), VALUE, r"overflow"),
    row("aba-tau-nan", lambda: num().aba(Q, Q, [0, NAN]), VALUE, r"\btau\b"),
    row("mass-matrix-inf", lambda: num().mass_matrix([INF, 0]), VALUE, r"\bq\b"),
    row("coriolis-qd-nan", lambda: num().coriolis_matrix(Q, [NAN, 0]), VALUE, r"\bqd\b"),
    row("gravity-shape", lambda: num().gravity([0, 0, 0]), VALUE, r"\bq\b"),
    row("nle-qd-complex", lambda: num().nle(Q, [1j, 0]), VALUE, r"\bqd\b"),
    row(
        "B5-dynamics-without-masses",
        lambda: robots.planar_2r(1, 1).numeric().rnea(Q, Q, Q),
        VALUE,
        r"masses",
    ),
]

# ---------------------------------------------------------------------- transformations and util
TRANSFORMATIONS = [
    row("rotx-string", lambda: tr.rotx("a"), TYPE, "theta"),
    row("rotx-nan", lambda: tr.rotx(NAN), VALUE, "theta"),
    row("roty-complex", lambda: tr.roty(1j), VALUE, "theta"),
    row("rotz-sympy-I", lambda: tr.rotz(sp.I), VALUE, "theta"),
    row("rot-axis", lambda: tr.rot(1, "w"), VALUE, "axis"),
    row("htmrot-axis", lambda: tr.htmrot(1, axis="q"), VALUE, "axis"),
    row("htmrot-inf", lambda: tr.htmrot(INF), VALUE, "theta"),
    row("htmtra-nan", lambda: tr.htmtra(NAN), VALUE, r"\bx\b"),
    row("htmtra-complex", lambda: tr.htmtra(0, 1j), VALUE, r"\by\b"),
    row("dh-nan", lambda: tr.dh(NAN, 0, 0, 0), VALUE, r"\ba\b"),
    row("dh-string", lambda: tr.dh(0, 0, "d", 0), TYPE, r"\bd\b"),
    row("eul2rot-seq", lambda: tr.eul2rot(0, 0, 0, seq="abc"), VALUE, "seq"),
    row("eul2rot-nan", lambda: tr.eul2rot(0, NAN, 0), VALUE, "theta"),
    row("rot2eul-not-rotation", lambda: tr.rot2eul(2 * sp.eye(3)), VALUE, r"\bR\b"),
    row("rot2eul-2x2", lambda: tr.rot2eul(sp.eye(2)), VALUE, r"\bR\b"),
    row("rot2eul-seq", lambda: tr.rot2eul(sp.eye(3), seq="xx"), VALUE, "seq"),
    row("invhtm-not-rigid", lambda: tr.invhtm(2 * sp.eye(4)), VALUE, r"\bT\b"),
    row("invhtm-nan", lambda: tr.invhtm(tool((0, 3), NAN)), VALUE, r"T\[0, 3\]"),
    row("quat2rot-zero", lambda: tr.quat2rot([0, 0, 0, 0]), VALUE, r"\bq\b"),
    row("quat2rot-length", lambda: tr.quat2rot([1, 0, 0]), VALUE, r"\bq\b"),
    row("quat2rot-nan", lambda: tr.quat2rot([NAN, 0, 0, 0]), VALUE, r"q\[0, 0\]"),
    row("quat2axa-tol", lambda: tr.quat2axa([1, 0, 0, 0], tol=-1), VALUE, "tol"),
    row("axa2rot-zero-axis", lambda: tr.axa2rot([0, 0, 0], 1), VALUE, r"\bk\b"),
    row("axa2rot-nan-angle", lambda: tr.axa2rot([0, 0, 1], NAN), VALUE, "theta"),
    row("axa2quat-length", lambda: tr.axa2quat([0, 1], 1), VALUE, r"\bk\b"),
    row("rotvec2rot-length", lambda: tr.rotvec2rot([0, 1]), VALUE, "phi"),
    row("rotvec2rot-inf", lambda: tr.rotvec2rot([0, INF, 0]), VALUE, "phi"),
    row("skew-length", lambda: tr.skew([1, 2]), VALUE, r"\bu\b"),
    row("vex-not-skew", lambda: tr.vex(sp.eye(3)), VALUE, r"\bS\b"),
    row("rt2htm-shape", lambda: tr.rt2htm(sp.eye(3), [0, 0]), VALUE, r"\bp\b"),
    row("rt2htm-R", lambda: tr.rt2htm(sp.eye(3), [NAN, 0, 0]), VALUE, r"p\[0, 0\]"),
    row("htm2rot-3x3", lambda: tr.htm2rot(sp.eye(3)), VALUE, r"\bT\b"),
    row("htm2tra-nan", lambda: tr.htm2tra(tool((1, 3), NAN)), VALUE, r"T\[1, 3\]"),
    row("rot2quat-not-rotation", lambda: tr.rot2quat(sp.zeros(3)), VALUE, r"\bR\b"),
    row("rot2axa-tol-nan", lambda: tr.rot2axa(sp.eye(3), tol=NAN), VALUE, "tol"),
    row("rot2rotvec-string", lambda: tr.rot2rotvec("R"), TYPE, r"\bR\b"),
    row("rot2htm-2x2", lambda: tr.rot2htm(sp.eye(2)), VALUE, r"\bR\b"),
    row("is-rotation-tol", lambda: tr.is_rotation_matrix(sp.eye(3), tol=-1), VALUE, "tol"),
    row("is-htm-tol", lambda: tr.is_homogeneous_transform(sp.eye(4), tol=INF), VALUE, "tol"),
    row("rotx-deg-string", lambda: tr.rotx(1, deg="yes"), TYPE, "deg"),
]

UTIL = [
    row("deg2rad-string", lambda: util.deg2rad("a"), TYPE, "theta"),
    row("rad2deg-complex", lambda: util.rad2deg(1j), VALUE, "theta"),
    row("sympy2float-symbol", lambda: util.sympy2float(sp.Matrix([q1])), VALUE, r"\bH\b"),
    row("vector-in-hcoords-length", lambda: util.vector_in_hcoords([1, 2]), VALUE, r"\bv\b"),
    row(
        "sympy-matrix-to-numpy-symbol",
        lambda: util.sympy_matrix_to_numpy_float(sp.Matrix([q1])),
        VALUE,
        r"\bH\b",
    ),
    row("is-SE3-tol", lambda: util.is_SE3(sp.eye(4), tol=-1), VALUE, "tol"),
    row("is-SO3-tol-nan", lambda: util.is_SO3(sp.eye(3), tol=NAN), VALUE, "tol"),
    row("isrot-tol-string", lambda: util.isrot(sp.eye(3), tol="a"), TYPE, "tol"),
]

# ---------------------------------------------------------------------- inverse kinematics
P = [1.0, 1.0, 0.0]
POSE = np.eye(4)
POSE[:3, 3] = P

IK = [
    row("target-nan", lambda: ik.solve_position_ik(arm(), [NAN, 0, 0]), VALUE, "target_position"),
    row("target-inf", lambda: ik.solve_position_ik(arm(), [INF, 0, 0]), VALUE, "target_position"),
    row("target-length", lambda: ik.solve_position_ik(arm(), [1, 0]), VALUE, "target_position"),
    row(
        "target-complex", lambda: ik.solve_position_ik(arm(), [1j, 0, 0]), VALUE, "target_position"
    ),
    row("target-string", lambda: ik.solve_position_ik(arm(), "here"), VALUE, "target_position"),
    row("q0-length", lambda: ik.solve_position_ik(arm(), P, q0=[0.0]), VALUE, "q0"),
    row("q0-nan", lambda: ik.solve_position_ik(arm(), P, q0=[NAN, 0]), VALUE, "q0"),
    row("method", lambda: ik.solve_position_ik(arm(), P, method="foo"), VALUE, "method"),
    row("method-int", lambda: ik.solve_position_ik(arm(), P, method=1), VALUE, "method"),
    row("tol-zero", lambda: ik.solve_position_ik(arm(), P, tol=0), VALUE, "tol"),
    row("tol-nan", lambda: ik.solve_position_ik(arm(), P, tol=NAN), VALUE, "tol"),
    row("tol-string", lambda: ik.solve_position_ik(arm(), P, tol="1e-6"), VALUE, "tol"),
    row(
        "max-iter-negative", lambda: ik.solve_position_ik(arm(), P, max_iter=-1), VALUE, "max_iter"
    ),
    row("max-iter-float", lambda: ik.solve_position_ik(arm(), P, max_iter=1.5), VALUE, "max_iter"),
    row("damping-negative", lambda: ik.solve_position_ik(arm(), P, damping=-1), VALUE, "damping"),
    row("damping-inf", lambda: ik.solve_position_ik(arm(), P, damping=INF), VALUE, "damping"),
    row(
        "damping-scale",
        lambda: ik.solve_position_ik(arm(), P, damping_scale=2),
        VALUE,
        "damping_scale",
    ),
    row(
        "random-state-negative",
        lambda: ik.solve_position_ik(arm(), P, random_state=-1),
        VALUE,
        "random_state",
    ),
    row(
        "random-state-string",
        lambda: ik.solve_position_ik(arm(), P, random_state="a"),
        TYPE,
        "random_state",
    ),
    row(
        "restarts-negative", lambda: ik.solve_position_ik(arm(), P, restarts=-1), VALUE, "restarts"
    ),
    row("restarts-float", lambda: ik.solve_position_ik(arm(), P, restarts=1.5), VALUE, "restarts"),
    row(
        "stagnation-zero",
        lambda: ik.solve_position_ik(arm(), P, stagnation_iterations=0),
        VALUE,
        "stagnation_iterations",
    ),
    row(
        "step-tol-negative", lambda: ik.solve_position_ik(arm(), P, step_tol=-1), VALUE, "step_tol"
    ),
    row(
        "ik-limits-reversed",
        lambda: ik.solve_position_ik(arm(), P, joint_limits=[(1, 0)] * 2),
        VALUE,
        "joint_limits",
    ),
    row(
        "ik-limits-count",
        lambda: ik.solve_position_ik(arm(), P, joint_limits=[(0, 1)]),
        VALUE,
        "joint.limits",
    ),
    row(
        "ik-parameters-nan",
        lambda: ik.solve_position_ik(symbolic_link(), P, parameters={l1: NAN}),
        VALUE,
        r"parameters\[l_1\]",
    ),
    row("ik-robot-string", lambda: ik.solve_position_ik("ur5", P), TYPE, "robot"),
    row("pose-target-not-rigid", lambda: ik.solve_pose_ik(arm(), 2 * np.eye(4)), VALUE, "target"),
    row("pose-target-nan", lambda: ik.solve_pose_ik(arm(), tool((0, 3), NAN)), VALUE, "target"),
    row("pose-target-3x3", lambda: ik.solve_pose_ik(arm(), np.eye(3)), VALUE, "target"),
    row(
        "pose-position-weight",
        lambda: ik.solve_pose_ik(arm(), POSE, position_weight=-1),
        VALUE,
        "position_weight",
    ),
    row(
        "pose-orientation-tol",
        lambda: ik.solve_pose_ik(arm(), POSE, orientation_tol=NAN),
        VALUE,
        "orientation_tol",
    ),
    row(
        "pose-orientation-weight",
        lambda: ik.solve_pose_ik(arm(), POSE, orientation_weight=INF),
        VALUE,
        "orientation_weight",
    ),
    row(
        "trajectory-targets-shape",
        lambda: ik.solve_position_trajectory(arm(), np.zeros((3, 2)), Q),
        VALUE,
        "target_positions",
    ),
    row(
        "trajectory-targets-nan",
        lambda: ik.solve_position_trajectory(arm(), [[1, 1, 0], [NAN, 0, 0]], Q),
        VALUE,
        "target_positions",
    ),
    row(
        "trajectory-q0-length", lambda: ik.solve_position_trajectory(arm(), [P], [0.0]), VALUE, "q0"
    ),
    row(
        "pose-trajectory-targets",
        lambda: ik.solve_pose_trajectory(arm(), np.zeros((2, 3, 3)), Q),
        VALUE,
        "target_poses",
    ),
]

# ---------------------------------------------------------------------- differential kinematics
DIFFERENTIAL = [
    row("dk-q-length", lambda: dk.task_jacobian(arm(), [0.0]), VALUE, r"\bq\b"),
    row("dk-q-nan", lambda: dk.condition_number(arm(), [NAN, 0]), VALUE, r"\bq\b"),
    row("dk-q-string", lambda: dk.singular_values(arm(), "q"), TYPE, r"\bq\b"),
    row("dk-task", lambda: dk.task_jacobian(arm(), Q, task="foo"), VALUE, "task"),
    row("dk-manipulability-task", lambda: dk.manipulability(arm(), Q, task=5), TYPE, "task"),
    row("dk-velocity-length", lambda: dk.solve_velocity_ik(arm(), Q, [1, 0]), VALUE, "velocity"),
    row(
        "dk-velocity-nan",
        lambda: dk.solve_velocity_ik(arm(), Q, [NAN, 0, 0, 0, 0, 0]),
        VALUE,
        "velocity",
    ),
    row(
        "dk-method",
        lambda: dk.solve_velocity_ik(arm(), Q, np.zeros(6), method="foo"),
        VALUE,
        "method",
    ),
    row(
        "dk-damping",
        lambda: dk.solve_velocity_ik(arm(), Q, np.zeros(6), damping=-1),
        VALUE,
        "damping",
    ),
    row(
        "dk-velocity-limits",
        lambda: dk.solve_velocity_ik(arm(), Q, np.zeros(6), joint_velocity_limits=[-1, 1]),
        VALUE,
        "joint_velocity_limits",
    ),
    row("dk-tol", lambda: dk.jacobian_rank(arm(), Q, tol=-1), VALUE, "tol"),
    row("dk-is-singular-tol", lambda: dk.is_singular(arm(), Q, tol=NAN), VALUE, "tol"),
    row("dk-qd-inf", lambda: dk.cartesian_velocity(arm(), Q, [INF, 0]), VALUE, r"\bqd\b"),
    row(
        "dk-parameters",
        lambda: dk.task_jacobian(symbolic_link(), [0], parameters={l1: INF}),
        VALUE,
        r"parameters\[l_1\]",
    ),
    row("dk-robot", lambda: dk.task_jacobian(5, Q), TYPE, "robot"),
]

# ---------------------------------------------------------------------- trajectories
T3 = [0.0, 0.5, 1.0]
TRAJECTORY = [
    row("traj-mismatch", lambda: traj.joint_trajectory([0, 0], [1], T3), VALUE, r"qf"),
    row("traj-q0-nan", lambda: traj.joint_trajectory([NAN], [1], T3), VALUE, r"q0"),
    row("traj-qf-inf", lambda: traj.joint_trajectory([0], [INF], T3), VALUE, r"qf"),
    row("traj-q0-complex", lambda: traj.joint_trajectory([1j], [1], T3), TYPE, r"q0"),
    row("traj-t-decreasing", lambda: traj.joint_trajectory([0], [1], [1, 0.5, 0]), VALUE, r"\bt\b"),
    row("traj-t-nan", lambda: traj.joint_trajectory([0], [1], [0, NAN, 1]), VALUE, r"\bt\b"),
    row("traj-t-empty", lambda: traj.joint_trajectory([0], [1], []), VALUE, r"\bt\b"),
    row("traj-t-string", lambda: traj.joint_trajectory([0], [1], "t"), TYPE, r"\bt\b"),
    row("traj-method", lambda: traj.joint_trajectory([0], [1], T3, method="foo"), VALUE, "method"),
    row("traj-qd0-length", lambda: traj.joint_trajectory([0], [1], T3, qd0=[0, 0]), VALUE, "qd0"),
    row("traj-qddf-nan", lambda: traj.joint_trajectory([0], [1], T3, qddf=[NAN]), VALUE, "qddf"),
    row("position-p0-length", lambda: traj.position_trajectory([0, 0], [1, 1, 1], T3), VALUE, "p0"),
    row(
        "position-pf-nan", lambda: traj.position_trajectory([0, 0, 0], [1, NAN, 1], T3), VALUE, "pf"
    ),
    row(
        "position-v0",
        lambda: traj.position_trajectory([0] * 3, [1] * 3, T3, v0=[INF, 0, 0]),
        VALUE,
        "v0",
    ),
    row(
        "pose-T0-not-rigid", lambda: traj.pose_trajectory(2 * np.eye(4), np.eye(4), T3), VALUE, "T0"
    ),
    row("pose-Tf-nan", lambda: traj.pose_trajectory(np.eye(4), tool((2, 3), NAN), T3), VALUE, "Tf"),
    row(
        "pose-method",
        lambda: traj.pose_trajectory(np.eye(4), np.eye(4), T3, method=3),
        TYPE,
        "method",
    ),
]

# ---------------------------------------------------------------------- dynamics
DYNAMICS = [
    row(
        "B20-inverse-dynamics-nan",
        lambda: dyn.inverse_dynamics(arm(), [NAN, 0], Q, Q),
        VALUE,
        r"\bq\b",
    ),
    row(
        "inverse-dynamics-length", lambda: dyn.inverse_dynamics(arm(), Q, [0], Q), VALUE, r"\bqd\b"
    ),
    row(
        "inverse-dynamics-overflow",
        lambda: dyn.inverse_dynamics(arm(), Q, HUGE, Q),
        VALUE,
        "overflow",
    ),
    row(
        "B21-forward-dynamics-tau-nan",
        lambda: dyn.forward_dynamics(arm(), Q, Q, [0, NAN]),
        VALUE,
        r"\btau\b",
    ),
    row(
        "forward-dynamics-overflow",
        lambda: dyn.forward_dynamics(arm(), Q, Q, np.full(2, 1e308)),
        VALUE,
        "overflow",
    ),
    row(
        "forward-dynamics-parameters",
        lambda: dyn.forward_dynamics(arm(), Q, Q, Q, parameters={l1: NAN}),
        VALUE,
        "parameters",
    ),
    row("forward-dynamics-robot", lambda: dyn.forward_dynamics("arm", Q, Q, Q), TYPE, "robot"),
    row("simulate-span-reversed", lambda: dyn.simulate(arm(), (1, 0), Q), VALUE, "t_span"),
    row("simulate-span-nan", lambda: dyn.simulate(arm(), (0, NAN), Q), VALUE, "t_span"),
    row("simulate-span-length", lambda: dyn.simulate(arm(), (0, 1, 2), Q), VALUE, "t_span"),
    row("simulate-span-string", lambda: dyn.simulate(arm(), "01", Q), VALUE, "t_span"),
    row("simulate-q0-length", lambda: dyn.simulate(arm(), (0, 1), [0]), VALUE, "q0"),
    row("simulate-qd0-inf", lambda: dyn.simulate(arm(), (0, 1), Q, [INF, 0]), VALUE, "qd0"),
    row(
        "simulate-overflow",
        lambda: dyn.simulate(arm(), (0, 1), [1e200, 0], [1e200, 0]),
        VALUE,
        "overflow",
    ),
    row(
        "simulate-tau-signature",
        lambda: dyn.simulate(arm(), (0, 1), Q, tau=lambda t: 0),
        TYPE,
        r"tau\(t, q, qd\)",
    ),
    row("simulate-tau-length", lambda: dyn.simulate(arm(), (0, 1), Q, tau=[1.0]), VALUE, "tau"),
    row("simulate-tau-nan", lambda: dyn.simulate(arm(), (0, 1), Q, tau=[NAN, 0]), VALUE, "tau"),
    row(
        "simulate-method",
        lambda: dyn.simulate(arm(), (0, 1), Q, method="Euler"),
        VALUE,
        r"method.*RK45",
    ),
    row("simulate-rtol", lambda: dyn.simulate(arm(), (0, 1), Q, rtol=-1), VALUE, "rtol"),
    row("simulate-atol", lambda: dyn.simulate(arm(), (0, 1), Q, atol=NAN), VALUE, "atol"),
    row(
        "simulate-max-step-zero",
        lambda: dyn.simulate(arm(), (0, 1), Q, max_step=0),
        VALUE,
        "max_step",
    ),
    row(
        "simulate-max-step-tiny",
        lambda: dyn.simulate(arm(), (0, 1), Q, max_step=1e-12),
        VALUE,
        "max_step",
    ),
    row(
        "simulate-t-eval-outside",
        lambda: dyn.simulate(arm(), (0, 1), Q, t_eval=[0, 2]),
        VALUE,
        "t_eval",
    ),
    row(
        "simulate-t-eval-nan",
        lambda: dyn.simulate(arm(), (0, 1), Q, t_eval=[0, NAN]),
        VALUE,
        "t_eval",
    ),
    row(
        "state-derivative-length",
        lambda: dyn.state_derivative(arm(), 0.0, [0, 0, 0]),
        VALUE,
        "state",
    ),
    row(
        "state-derivative-t-nan",
        lambda: dyn.state_derivative(arm(), NAN, np.zeros(4)),
        VALUE,
        r"\bt\b",
    ),
]

# ---------------------------------------------------------------------- workspace
WORKSPACE = [
    row("samples-zero", lambda: workspace.sample_workspace(arm(), samples=0), VALUE, "samples"),
    row(
        "samples-negative", lambda: workspace.sample_workspace(arm(), samples=-1), VALUE, "samples"
    ),
    row("samples-float", lambda: workspace.sample_workspace(arm(), samples=1.5), VALUE, "samples"),
    row("samples-bool", lambda: workspace.sample_workspace(arm(), samples=True), VALUE, "samples"),
    row(
        "ws-limits-count",
        lambda: workspace.sample_workspace(arm(), joint_limits=[(0, 1)]),
        VALUE,
        "joint.limits",
    ),
    row(
        "ws-limits-reversed",
        lambda: workspace.sample_workspace(arm(), joint_limits=[(1, 0)] * 2),
        VALUE,
        "joint.limits, joint 1",
    ),
    row(
        "ws-limits-nan",
        lambda: workspace.sample_workspace(arm(), joint_limits=[(NAN, 1)] * 2),
        VALUE,
        "joint.limits, joint 1",
    ),
    row(
        "ws-limits-overflow",
        lambda: workspace.sample_workspace(arm(), samples=4, joint_limits=[(-1e308, 1e308)] * 2),
        VALUE,
        "joint_limits",
    ),
    row("ws-seed", lambda: workspace.sample_workspace(arm(), samples=4, seed=-1), VALUE, "seed"),
    row(
        "ws-executor-string",
        lambda: workspace.sample_workspace(arm(), executor="pool"),
        TYPE,
        "executor",
    ),
    row("ws-robot", lambda: workspace.sample_workspace(None), TYPE, "robot"),
]

# ---------------------------------------------------------------------- URDF
ZERO_AXIS = '<axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>'
REVERSED_LIMIT = '<axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="1" velocity="1"/>'
NAN_LIMIT = '<axis xyz="0 0 1"/><limit lower="nan" upper="1" effort="1" velocity="1"/>'

URDF = [
    row("urdf-empty-robot", from_urdf(b"<robot/>"), VALUE, r"URDF text"),
    row("urdf-not-xml", from_urdf("<robot"), VALUE, r"URDF text"),
    row(
        "urdf-missing-file",
        from_urdf("missing_dir/none.urdf"),
        FILE,
        r"missing_dir/none\.urdf: no such file",
    ),
    row("urdf-int", from_urdf(5), TYPE, r"source"),
    row("urdf-base-link", from_urdf(urdf_text(), base_link="zz"), VALUE, "base_link"),
    row("urdf-tip-link", from_urdf(urdf_text(), tip_link="zz"), VALUE, "tip_link"),
    row("urdf-convention", from_urdf(urdf_text(), convention="x"), VALUE, "convention"),
    row("urdf-tolerance", import_urdf(urdf_text(), tolerance=-1), VALUE, "tolerance"),
    row("urdf-tolerance-nan", import_urdf(urdf_text(), tolerance=NAN), VALUE, "tolerance"),
    row("urdf-max-bytes-zero", from_urdf(urdf_text(), max_bytes=0), VALUE, "max_bytes"),
    row("urdf-max-bytes-small", from_urdf(urdf_text(), max_bytes=10), FILE, "max_bytes"),
    row("urdf-max-elements-small", from_urdf(urdf_text(), max_elements=2), FILE, "max_elements"),
    row("urdf-max-elements-float", from_urdf(urdf_text(), max_elements=1.5), TYPE, "max_elements"),
    row("urdf-negative-ixx", from_urdf(urdf_text(inertial(ixx="-5"))), VALUE, r"inerti"),
    row("urdf-negative-mass", from_urdf(urdf_text(inertial(mass="-1"))), VALUE, r"mass"),
    row("urdf-nan-mass", from_urdf(urdf_text(inertial(mass="nan"))), VALUE, r"mass"),
    row("urdf-zero-axis", from_urdf(urdf_text(joint=ZERO_AXIS)), VALUE, r"axis"),
    row("urdf-nan-limit", from_urdf(urdf_text(joint=NAN_LIMIT)), VALUE, r"limit|lower"),
    row(
        "urdf-xxe",
        from_urdf('<!DOCTYPE r [<!ENTITY e SYSTEM "file:///etc/passwd">]><robot>&e;</robot>'),
        VALUE,
        r"URDF text.*entit",
    ),
    row("to-urdf-name-empty", lambda: one_link().to_urdf(name=""), VALUE, "name"),
    row("to-urdf-name-int", lambda: one_link().to_urdf(name=5), VALUE, "name"),
    row("to-urdf-name-control", lambda: one_link().to_urdf(name="a\x01b"), VALUE, "name"),
    row("to-urdf-path-int", lambda: one_link().to_urdf(5.5), TYPE, "path"),
    row(
        "to-urdf-missing-parameter", lambda: symbolic_link().to_urdf(), MissingParameterError, "l_1"
    ),
    row("robot-to-urdf-robot", lambda: moro_urdf.robot_to_urdf("ur5"), TYPE, "robot"),
    row("to-mjcf-name-empty", lambda: one_link().to_mjcf(name=""), VALUE, "name"),
    row("to-mjcf-name-int", lambda: one_link().to_mjcf(name=5), VALUE, "name"),
    row("to-mjcf-name-control", lambda: one_link().to_mjcf(name="a\x01b"), VALUE, "name"),
    row("to-mjcf-path-int", lambda: one_link().to_mjcf(5.5), TYPE, "path"),
    row(
        "to-mjcf-missing-parameter", lambda: symbolic_link().to_mjcf(), MissingParameterError, "l_1"
    ),
    row(
        "to-mjcf-nan-parameter",
        lambda: symbolic_link().to_mjcf(parameters={l1: NAN}),
        VALUE,
        "parameters",
    ),
    row(
        "to-mjcf-joint-name-control",
        lambda: Robot((1, 0, 0, q1), joint_names=["a\x1bb"]).to_mjcf(),
        VALUE,
        r"joint 1 is named .*U\+001B",
    ),
]

# ---------------------------------------------------------------------- catalogue
ROBOTS = [
    row("load-unknown", lambda: robots.load("nope"), VALUE, "'nope' is not"),
    row("load-int", lambda: robots.load(5), VALUE, "5 is not"),
    row("urdf-path-unknown", lambda: robots.urdf_path("nope"), VALUE, "'nope' is not"),
    row("planar-nan", lambda: robots.planar_2r(NAN, 1), VALUE, "l1"),
    row("planar-string", lambda: robots.planar_2r(1, "a"), TYPE, "l2"),
    row("planar-complex", lambda: robots.planar_2r(1j, 1), VALUE, "l1"),
]


# ---------------------------------------------------------------------- visualization
def visualizer():
    return vis.RobotVisualizer(arm())


def evaluate(values, **options):
    return lambda: vis.evaluate_robot(arm(), values, **options)


def plot_workspace(**options) -> Callable[[], None]:
    """A call of ``plot_workspace`` on 4 samples of the arm with ``options``."""

    def call() -> None:
        vis.plot_workspace(workspace.sample_workspace(arm(), samples=4, seed=1), **options)

    return call


VISUALIZATION = [
    row(
        "visualizer-robot",
        lambda: vis.RobotVisualizer("arm"),
        TYPE,
        "robot",
    ),
    row("evaluate-robot", lambda: vis.evaluate_robot("arm", [0]), TYPE, "argument robot"),
    row("evaluate-length", evaluate([0.1]), VALUE, "num_vals"),
    row("evaluate-nan", evaluate([NAN, 0]), VALUE, "num_vals"),
    row("evaluate-parameters", evaluate([0, 0], parameters={l1: NAN}), VALUE, "parameters"),
    row("plot-backend", lambda: visualizer().plot([0, 0], backend="foo"), VALUE, "backend"),
    row("plot-inf", lambda: visualizer().plot([INF, 0]), VALUE, "num_vals"),
    row("save-backend", lambda: visualizer().save("x.html", [0, 0], backend=3), VALUE, "backend"),
    row("animate-shape", lambda: visualizer().animate([[0, 0], [0]]), VALUE, "num_vals_list"),
    row(
        "plot-workspace-object",
        lambda: vis.plot_workspace("points"),
        TYPE,
        "workspace",
    ),
    row("plot-workspace-projection", plot_workspace(projection="foo"), VALUE, "projection"),
    row("plot-workspace-alpha", plot_workspace(alpha=2), VALUE, "alpha"),
    row("plot-workspace-marker", plot_workspace(marker_size=-1), VALUE, "marker_size"),
]

# ---------------------------------------------------------------------- overflow in a computation
# a finite input whose result is not finite is reported as an overflow, never as "got nan"
MORE_NUMERIC = [
    row(
        "fk-overflow",
        lambda: Robot((1e308, 0, 0, q1), (1e308, 0, 0, q2)).numeric().fk(Q),
        VALUE,
        r"fk overflowed",
    ),
    row(
        "jacobian-overflow",
        lambda: Robot((1e308, 0, 0, q1), (1e308, 0, 0, q2)).numeric().jacobian(Q),
        VALUE,
        r"jacobian overflowed",
    ),
    row(
        "fk-parameter-overflow",
        lambda: Robot((l1, 0, 0, q1), (l1, 0, 0, q2)).numeric({l1: 1e308}).fk(Q),
        VALUE,
        r"fk overflowed",
    ),
]

# ---------------------------------------------------------------------- URDF documents and export
MORE_URDF = [
    row(
        "to-urdf-overflow", lambda: Robot((1.5e308, 0, 1.5e308, q1)).to_urdf(), VALUE, r"overflowed"
    ),
    row("to-urdf-directory", lambda: one_link().to_urdf("."), VALUE, r"path '\.' is a directory"),
    row(
        "to-urdf-missing-directory",
        lambda: one_link().to_urdf("no_dir/x.urdf"),
        VALUE,
        r"path 'no_dir/x\.urdf'",
    ),
    row("to-urdf-name-newline", lambda: one_link().to_urdf(name="a\nb"), VALUE, r"named"),
    row("to-urdf-name-surrogate", lambda: one_link().to_urdf(name="a\ud800"), VALUE, r"named"),
    row(
        "to-urdf-parameters-list",
        lambda: symbolic_link().to_urdf(parameters=[1]),
        TYPE,
        r"parameters",
    ),
    row("urdf-none", from_urdf(None), TYPE, r"source"),
    row("urdf-directory", from_urdf("."), FILE, r"source '\.'"),
    row("urdf-bad-utf8", from_urdf(b"<robot name='\xff'/>"), VALUE, r"URDF text"),
    row("urdf-max-bytes-bool", import_urdf(urdf_text(), max_bytes=True), TYPE, r"max_bytes"),
    row("urdf-base-link-int", from_urdf(urdf_text(), base_link=5), VALUE, r"base_link"),
    row("urdf-tip-link-empty", from_urdf(urdf_text(), tip_link=""), VALUE, r"tip_link"),
    row(
        "urdf-origin-nan",
        from_urdf(urdf_text().replace('xyz="1 0 0"', 'xyz="nan 0 0"')),
        VALUE,
        r"URDF text.*finite",
    ),
    row(
        "urdf-origin-overflow",
        from_urdf(urdf_text().replace('xyz="1 0 0"', 'xyz="1e400 0 0"')),
        VALUE,
        r"URDF text.*finite",
    ),
    row(
        "urdf-origin-text",
        from_urdf(urdf_text().replace('xyz="1 0 0"', 'rpy="a b c"')),
        VALUE,
        r"URDF text.*numbers",
    ),
    row(
        "urdf-floating-joint",
        from_urdf(urdf_text().replace("revolute", "floating")),
        UnsupportedRobotError,
        r"URDF text.*floating",
    ),
    row(
        "urdf-inertia-not-psd",
        from_urdf(urdf_text(inertial(ixy="5"))),
        VALUE,
        r"URDF text.*inertia",
    ),
    row("urdf-mass-text", from_urdf(urdf_text(inertial(mass="heavy"))), VALUE, r"URDF text.*mass"),
    row(
        "urdf-limits-reversed",
        from_urdf(urdf_text(joint=REVERSED_LIMIT)),
        VALUE,
        r"URDF text.*lower <= upper",
    ),
    row(
        "urdf-missing-parent",
        from_urdf(urdf_text().replace('<link name="a"/>', "")),
        VALUE,
        r"URDF text.*parent link 'a'",
    ),
]

# ---------------------------------------------------------------------- Robot methods and entries
MORE_CORE = [
    row("inertia-matrix-progress", lambda: arm().inertia_matrix(progress=5), TYPE, "progress"),
    row("coriolis-progress", lambda: arm().coriolis_matrix(progress="yes"), TYPE, "progress"),
    row("dynamic-model-progress", lambda: arm().dynamic_model(progress=None), TYPE, "progress"),
    row("christoffel-index", lambda: arm().christoffel_symbols(0, 1, 1), INDEX, "joint index"),
    row("christoffel-M-string", lambda: arm().christoffel_symbols(1, 1, 1, M="x"), TYPE, r"\bM\b"),
    row(
        "christoffel-M-shape",
        lambda: arm().christoffel_symbols(1, 1, 1, M=sp.eye(3)),
        VALUE,
        r"M must be a 2x2",
    ),
    row(
        "christoffel-M-nan",
        lambda: arm().christoffel_symbols(1, 1, 1, M=[[1, NAN], [0, 1]]),
        VALUE,
        r"M\[0, 1\]",
    ),
    row("J_point-complex", lambda: arm().J_point((1j, 0, 0), 1), VALUE, r"point\[0\]"),
    row("gravity-bool", with_t("gravity", (True, 0, 0)), TYPE, r"gravity\[0\]"),
    row("com-none", with_t("cm_positions", None), TYPE, "cm_positions"),
    row("row-numpy-nan", lambda: Robot((np.float64("nan"), 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-numpy-complex", lambda: Robot((np.complex128(1), 0, 0, q1)), VALUE, r"row 1: a"),
    row("row-float-overflow", lambda: Robot((1e400, 0, 0, q1)), VALUE, r"row 1: a"),
    row(
        "row-huge-int-overflows-in-fk",
        lambda: Robot((10**400, 0, 0, q1)).numeric().fk([0.0]),
        VALUE,
        r"fk overflowed",
    ),
    row(
        "inverse-dynamics-function-nan",
        lambda: symbolic_link().inverse_dynamics_function({l1: NAN}),
        VALUE,
        r"parameters\[l_1\]",
    ),
]

ROWS = (
    MORE_CORE
    + MORE_URDF
    + MORE_NUMERIC
    + CORE
    + SETTERS
    + PARAMETERS
    + NUMERIC
    + TRANSFORMATIONS
    + UTIL
    + IK
    + DIFFERENTIAL
    + TRAJECTORY
    + DYNAMICS
    + WORKSPACE
    + URDF
    + ROBOTS
    + VISUALIZATION
)


@pytest.mark.parametrize(("call", "error", "match"), ROWS)
def test_a_hostile_input_is_refused_naming_its_argument(call, error, match, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # rows that would write, write there
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnphysicalInertiaWarning)
        warnings.simplefilter("ignore", DeprecationWarning)  # moro.util's old predicates
        with pytest.raises(error, match=match) as info:
            call()
    assert isinstance(info.value, MoroError)
    assert isinstance(info.value.argument, str) and info.value.argument


def test_the_table_covers_every_public_module_with_enough_rows():
    assert len(ROWS) + len(CLI) >= 200


# ---------------------------------------------------------------------- command line
CLI = [
    pytest.param(["info", "nope"], r"nope", id="cli-unknown-robot"),
    pytest.param(["info", "missing.urdf"], r"no such file.*missing\.urdf", id="cli-missing-file"),
    pytest.param(["fk", "planar_2r", "--q", "0"], r"--q", id="cli-q-count"),
    pytest.param(["fk", "planar_2r", "--q", "a", "b"], r"--q", id="cli-q-string"),
    pytest.param(["fk", "planar_2r", "--q", "nan", "0"], r"\bq\b.*finite", id="cli-q-nan"),
    pytest.param(["fk", "planar_2r", "--q", "0", "0", "--frame", "99"], r"frame", id="cli-frame"),
    pytest.param(
        ["fk", "planar_2r", "--q", "0", "0", "--frame", ""], r"--frame", id="cli-frame-empty"
    ),
    pytest.param(["urdf", "planar_2r", "--name", ""], r"--name", id="cli-name-empty"),
    pytest.param(["urdf", "planar_2r", "-o", "/dev/full"], r"/dev/full", id="cli-dev-full"),
    pytest.param(["urdf", "planar_2r", "-o", "no_dir/x.urdf"], r"no_dir", id="cli-missing-dir"),
    pytest.param(["info", "ur5", "--base-link", "zz"], r"--base-link", id="cli-base-link"),
    pytest.param(["info", "ur5", "--tip-link", ""], r"--tip-link", id="cli-tip-link-empty"),
]


@pytest.mark.parametrize(("argv", "match"), CLI)
def test_a_hostile_command_line_fails_in_one_line(argv, match, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status = main(argv)
    out, err = capsys.readouterr()
    assert status == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("moro: error:")
    assert re.search(match, lines[0]), lines[0]


# ---------------------------------------------------------------------- non-error regressions
def test_B11_13_empty_batches_keep_their_shape():
    """B11-13: an empty batch gives an empty batch of the right shape, as ``fk`` does."""
    empty = np.empty((0, 2))
    assert num().fk(empty).shape == (0, 4, 4)
    assert num().rnea(empty, empty, empty).shape == (0, 2)
    assert num().aba(empty, empty, empty).shape == (0, 2)
    assert num().mass_matrix(empty).shape == (0, 2, 2)


def test_an_inertia_that_violates_the_triangle_inequality_warns_where_it_is_set():
    """Poor item: ``diag(1, 1, 5)`` is no rigid body; the setter warns (published tables such as
    the Puma 560's violate it, so it is not refused) and ``checks.inertia_tensor`` refuses it."""
    robot = one_link()
    with pytest.warns(UnphysicalInertiaWarning, match="inertia tensor of link 1"):
        robot.inertia_tensors = [sp.diag(1, 1, 5)]


def test_A1_ik_on_one_joint_robots_solves():
    """A1: a 1-joint robot once failed with ``AttributeError`` / ``IndexError`` in the solvers."""
    solution = ik.solve_pose_ik(Robot((0, 0, q1, 0, "p")), np.eye(4))
    assert np.isfinite(solution.q).all()
    for method in ("lm", "newton"):
        solution = ik.solve_position_ik(one_link(), [0, 1, 0], q0=[0.1], method=method)
        assert solution.converged
        assert solution.q[0] == pytest.approx(math.pi / 2, abs=1e-5)


def test_B25_a_joint_named_like_a_generated_one_keeps_the_urdf_names_distinct():
    """B25: ``joint_names=["tool0_joint", ...]`` once gave two joints ``tool0_joint``."""
    robot = Robot((1.0, 0, 0, q1), (1.0, 0, 0, q2), joint_names=["tool0_joint", "x"])
    names = re.findall(r'<joint name="([^"]+)"', robot.to_urdf())
    assert len(names) == len(set(names)) == 3
    again = Robot.from_urdf(robot.to_urdf())
    assert again.joint_names == ["tool0_joint", "x"]
    np.testing.assert_allclose(again.numeric().fk([0.0, 0.0])[:3, 3], [2.0, 0.0, 0.0])


def test_a_long_finite_link_exports_finite_geometry():
    """A 1e200 m link once gave ``<cylinder length="inf"/>``: the length overflowed in a norm."""
    text = Robot((1e200, 0, 0, q1)).to_urdf()
    assert "inf" not in text and "nan" not in text
    assert 'length="1e+200"' in text


def test_an_existing_urdf_file_named_by_a_string_is_read_as_a_file(tmp_path, monkeypatch):
    """Poor item: an existing ``x.urdf`` passed as a ``str`` was once parsed as XML text."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x.urdf").write_text(robots.planar_2r(1, 1).to_urdf())
    assert Robot.from_urdf("x.urdf").dof == 2


def test_the_membership_predicates_answer_false_for_a_nan_matrix():
    """A predicate answers: a matrix holding NaN is no rotation and no transform (no error)."""
    assert tr.is_rotation_matrix(np.full((3, 3), NAN)) is False
    assert tr.is_homogeneous_transform(tool((0, 3), NAN)) is False
