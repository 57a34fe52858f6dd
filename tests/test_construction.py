"""Friendlier construction: ``moro.abc`` to index 9, ``Robot.from_dh`` (named DH columns),
``Robot.with_base`` / ``with_tool`` and the catalogue's ``base=`` / ``tool=``.

Independent answers: the positional form ``Robot(*rows)`` for ``from_dh`` (same ``T``, ``J``,
``dh_table``), products of :func:`moro.transformations.dh` matrices, the pose relation
``T_world = B T_0n E`` and the Jacobian's change of reference point and axes for base and
tool, and the rigid-body fact that joint torques depend only on gravity as seen from frame {0}.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from sympy import Matrix, Symbol, diag, eye, pi, symbols
from sympy.physics.vector import dynamicsymbols

import moro.abc
from moro import Robot, robots
from moro.abc import l1, l2, q1, q2, q3, q7, t
from moro.errors import InvalidTypeError, InvalidValueError
from moro.transformations import dh, htmrot, htmtra

RNG = np.random.default_rng(20261219)


# ---------------------------------------------------------------------------- moro.abc
@pytest.mark.parametrize("i", [7, 8, 9])
def test_abc_joint_symbols_to_nine(i):
    q = getattr(moro.abc, f"q{i}")
    assert q == dynamicsymbols(f"q_{i}") and q.args == (t,)
    assert getattr(moro.abc, f"qd{i}") == q.diff(t)
    assert getattr(moro.abc, f"qdd{i}") == q.diff(t, 2)


def test_joint_variables_need_no_sympy_physics():
    """q_i(t) equal dynamicsymbols' without importing sympy.physics (0.4 s: its unit system)."""
    code = (
        "import sys\n"
        "from moro import robots\n"
        "robot = robots.puma560()\n"
        "loaded = bool(robot.T.free_symbols) and 'sympy.physics' in sys.modules\n"
        "from sympy.physics.vector import dynamicsymbols\n"
        "assert [robot.q(i) for i in (1, 6)] == dynamicsymbols('q_1 q_6')\n"
        "print(loaded)\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "False"


@pytest.mark.parametrize(
    ("python_name", "sympy_name"),
    [("theta", "theta_{}"), ("alpha", "alpha_{}"), ("l", "l_{}"), ("lc", "l_c{}")]
    + [("d", "d_{}"), ("m", "m_{}"), ("a", "a_{}"), ("tau", "tau_{}")],
)
def test_abc_real_families_to_nine(python_name, sympy_name):
    for i in (7, 8, 9):
        assert getattr(moro.abc, f"{python_name}{i}") == Symbol(sympy_name.format(i), real=True)


def test_abc_available_symvars_keeps_the_compatible_84():
    assert len(moro.abc.available_symvars) == 84
    assert not {moro.abc.q7, moro.abc.qd9, moro.abc.l7} & set(moro.abc.available_symvars)


def test_seven_joint_robot_from_abc_alone():
    panda = robots.panda()
    assert panda.qs[6] == q7 and panda.qs == [getattr(moro.abc, f"q{i}") for i in range(1, 8)]


# ---------------------------------------------------------------------------- from_dh
def assert_same_robot(built: Robot, positional: Robot) -> None:
    assert built.qs == positional.qs
    assert built.joint_types == positional.joint_types
    assert built.dh_table == positional.dh_table
    assert built.convention == positional.convention
    assert built.T == positional.T
    assert built.J == positional.J
    assert built.base == positional.base and built.tool == positional.tool


def test_from_dh_offsets_get_the_joint_variables_added():
    robot = Robot.from_dh(a=[l1, l2], alpha=[0, 0], d=[0, 0], theta=[0, 0])
    assert_same_robot(robot, Robot((l1, 0, 0, q1), (l2, 0, 0, q2)))
    assert robot.qs == [q1, q2]


def test_from_dh_stanford_with_prismatic_joint_and_offsets():
    # the Stanford arm's table, keyword form: theta of joint 3 is its constant -pi/2
    robot = Robot.from_dh(
        a=[0, 0, 0.0203, 0, 0, 0],
        alpha=[-pi / 2, pi / 2, 0, -pi / 2, pi / 2, 0],
        d=[0.412, 0.154, 0, 0, 0, 0],
        theta=[0, 0, -pi / 2, 0, 0, 0],
        joint_types="rrprrr",
    )
    stanford = robots.stanford()
    assert_same_robot(robot, stanford.with_base(None))
    assert robot.joint_type(3) == "p" and robot.q(3) == q3


def test_from_dh_explicit_variables_and_offsets_as_in_rows():
    theta_a, d_b = symbols("theta_a d_b", real=True)
    robot = Robot.from_dh(
        a=(1, 0, 0.5),
        alpha=(0, pi / 2, 0),
        d=(0.3, d_b, 0.1),
        theta=[theta_a, pi / 2, q3 + pi / 4],
        joint_types=["R", "p", "r"],
        convention="modified",
    )
    positional = Robot(
        (1, 0, 0.3, theta_a),
        (0, pi / 2, d_b, pi / 2, "p"),
        (0.5, 0, 0.1, q3 + pi / 4),
        convention="modified",
    )
    assert_same_robot(robot, positional)
    assert robot.qs == [theta_a, d_b, q3]


def test_from_dh_numbers_match_products_of_dh_matrices():
    a, alpha, d, theta = (RNG.uniform(-1, 1, 4) for _ in range(4))
    robot = Robot.from_dh(a=a, alpha=alpha, d=d, theta=theta, joint_types="rrpr")
    q = RNG.uniform(-1, 1, 4)
    expected = eye(4)
    for k in range(4):
        revolute = k != 2
        expected = expected * dh(
            a[k], alpha[k], d[k] + (0 if revolute else q[k]), theta[k] + (q[k] if revolute else 0)
        )
    np.testing.assert_allclose(robot.numeric().fk(q), np.array(expected, dtype=float), atol=1e-12)


def test_from_dh_passes_base_tool_and_joint_names_on():
    base, tool = htmtra(z=0.5), htmrot(pi / 2, "x")
    robot = Robot.from_dh(
        a=[1], alpha=[0], d=[0], theta=[0], base=base, tool=tool, joint_names=["shoulder"]
    )
    assert robot.base == base and robot.tool == tool and robot.joint_names == ["shoulder"]
    assert robot.T == base * dh(1, 0, 0, q1) * tool


@pytest.mark.parametrize(
    ("columns", "error", "words"),
    [
        ({"alpha": [0]}, InvalidValueError, ["alpha", "2 entries", "got 1"]),
        ({"theta": [0, 0, 0]}, InvalidValueError, ["theta", "2 entries", "got 3"]),
        ({"a": 1.0}, InvalidTypeError, ["a must be a sequence"]),
        ({"a": [], "alpha": [], "d": [], "theta": []}, InvalidValueError, ["a has no entries"]),
        ({"d": "00"}, InvalidTypeError, ["d must be a sequence"]),
        ({"alpha": [0, "x"]}, InvalidTypeError, ["alpha of joint 2", "str"]),
        ({"d": [0, float("nan")]}, InvalidValueError, ["d of joint 2", "finite"]),
        ({"joint_types": "r"}, InvalidValueError, ["joint_types", "2 entries", "got 1"]),
        ({"joint_types": "rx"}, InvalidValueError, ["joint_types of joint 2", "'x'"]),
        ({"joint_types": 3}, InvalidTypeError, ["joint_types must be a sequence"]),
        ({"theta": [0, q1]}, InvalidValueError, ["theta of joint 1", "q_1(t)", "already uses"]),
        ({"theta": [q2, q2]}, InvalidValueError, ["q_2(t)", "rows 1 and 2"]),
        ({"theta": [0, 2 * q2]}, InvalidValueError, ["row 2", "coefficient 2"]),
        ({"convention": "craig"}, InvalidValueError, ["convention"]),
    ],
)
def test_from_dh_refuses_bad_columns_naming_them(columns, error, words):
    arguments = {"a": [l1, l2], "alpha": [0, 0], "d": [0, 0], "theta": [0, 0], **columns}
    with pytest.raises(error) as caught:
        Robot.from_dh(**arguments)
    for word in words:
        assert word in str(caught.value)


def test_from_dh_columns_are_keyword_only():
    with pytest.raises(TypeError):
        Robot.from_dh([1], [0], [0], [0])


# ---------------------------------------------------------------------------- with_base / tool
def loaded_puma() -> Robot:
    """The Puma 560 with every stored setting away from its default."""
    puma = robots.puma560()
    puma.joint_limits = [(-1, 1), (-2, 2), (-3, 3), (-1, 2), (-2, 1), (-0.5, 0.5)]
    puma.continuous_joints = [4, 6]
    puma.velocity_limits = [2.0, 2.0, 3.0, 4.0, 4.0, 5.0]
    puma.effort_limits = [90, 90, 50, 10, 10, 5]
    puma.armature = [0.2, 0.3, 0.1, 0.01, 0.01, 0.01]
    puma.viscous_friction = [1, 2, 3, 0.1, 0.1, 0.1]
    puma.coulomb_friction = [0.5, 0.5, 0.4, 0.05, 0.05, 0.05]
    puma.qis_range = "kept"
    return puma


STATE_SKIPPED = {"T", "J", "base", "tool"}  # the transforms change; everything else is kept


def stored_state(robot: Robot) -> dict:
    """Every public property of ``robot`` but the transforms, and its model summary."""
    state = {"model_summary": robot.model_summary()}
    for name in dir(Robot):
        if isinstance(getattr(Robot, name), property) and not name.startswith("_"):
            if name not in STATE_SKIPPED:
                try:
                    state[name] = getattr(robot, name)
                except ValueError as error:  # a setting that is not set: the same message
                    state[name] = ("not set", str(error))
    return state


BASE = htmtra(0.3, -0.2, 0.67183) * htmrot(pi / 3, "z") * htmrot(pi / 5, "x")
TOOL = htmtra(0.05, 0, 0.12) * htmrot(-pi / 4, "y")


def test_with_base_and_tool_keep_the_whole_stored_state():
    puma = loaded_puma()
    before = stored_state(puma)
    moved = puma.with_base(BASE).with_tool(TOOL)
    assert moved.base == BASE and moved.tool == TOOL
    assert stored_state(moved) == before
    assert stored_state(puma) == before and puma.base == eye(4) and puma.tool == eye(4)
    assert {"armature", "viscous_friction", "coulomb_friction"} <= before.keys()
    assert {"velocity_limits", "effort_limits", "continuous_joints"} <= before.keys()


def test_with_tool_keeps_unset_parameters_unset():
    robot = robots.planar_2r(l1, l2)
    moved = robot.with_tool(TOOL)
    assert stored_state(moved) == stored_state(robot)
    with pytest.raises(InvalidValueError, match="masses"):
        moved.masses  # noqa: B018


def test_with_base_copy_is_independent():
    puma = loaded_puma()
    moved = puma.with_base(BASE)
    moved.masses = [1, 1, 1, 1, 1, 1]
    moved.joint_limits = [(-0.1, 0.1)] * 6
    assert puma.masses == robots.puma560().masses
    assert puma.joint_limits[0] == (-1, 1)
    puma.gravity = (0, 0, -1)
    assert moved.gravity == Matrix([0, 0, -9.81])


def test_with_tool_on_urdf_import_keeps_its_class_and_names():
    ur5 = robots.ur5()
    moved = ur5.with_tool(TOOL)
    assert type(moved) is Robot and moved.joint_names == ur5.joint_names


def test_with_base_and_tool_poses_and_jacobians():
    puma = loaded_puma()
    moved = puma.with_base(BASE).with_tool(TOOL)
    B, E = (np.array(m, dtype=float) for m in (BASE, TOOL))
    original, numeric = puma.numeric(), moved.numeric()
    for q in RNG.uniform(-0.5, 0.5, (3, 6)):
        np.testing.assert_allclose(numeric.fk(q), B @ original.fk(q) @ E, atol=1e-12)
        # J of the tool point: origin moved by R_0n p_E, then both halves rotated by R_B
        T0n = original.fk(q)
        offset = T0n[:3, :3] @ E[:3, 3]
        J = original.jacobian(q)
        shifted = np.vstack([J[:3] + np.cross(J[3:].T, offset).T, J[3:]])
        rotation = np.kron(np.eye(2), B[:3, :3])
        np.testing.assert_allclose(numeric.jacobian(q), rotation @ shifted, atol=1e-12)
    planar = robots.planar_2r(l1, l2)
    difference = planar.with_base(BASE).with_tool(TOOL).T - BASE * planar.T * TOOL
    values = {l1: 0.7, l2: 0.4, q1: 0.3, q2: -1.1}
    assert np.abs(np.array(difference.subs(values), dtype=float)).max() < 1e-12


def test_with_base_keeps_dynamics_under_gravity_seen_from_frame_zero():
    puma = loaded_puma()
    moved = puma.with_base(BASE)
    # gravity stays the world vector; the arm sees it rotated into frame {0}
    reference = loaded_puma()
    reference.gravity = list(np.array(BASE[:3, :3].T, dtype=float) @ [0, 0, -9.81])
    q, qd, qdd = RNG.uniform(-1, 1, (3, 6))
    moved_numeric, reference_numeric = moved.numeric(), reference.numeric()
    assert np.abs(moved_numeric.gravity(q) - puma.numeric().gravity(q)).max() > 0.1
    for method, arguments in [("gravity", (q,)), ("mass_matrix", (q,)), ("rnea", (q, qd, qdd))]:
        np.testing.assert_allclose(
            getattr(moved_numeric, method)(*arguments),
            getattr(reference_numeric, method)(*arguments),
            atol=1e-9,
        )


def test_with_base_refuses_bad_transforms_naming_them():
    robot = robots.planar_2r()
    with pytest.raises(InvalidValueError, match="base"):
        robot.with_base(diag(2, 1, 1, 1))
    with pytest.raises(InvalidValueError, match="tool"):
        robot.with_tool(htmtra(z=q1))
    with pytest.raises((InvalidTypeError, InvalidValueError), match="base"):
        robot.with_base("up")


# ---------------------------------------------------------------------------- catalogue
def default_and_placed(name: str):
    function = robots.CATALOGUE[name]
    return function(), function(base=BASE, tool=TOOL)


@pytest.mark.parametrize("name", sorted(robots.CATALOGUE))
def test_catalogue_takes_base_and_tool(name):
    default, placed = default_and_placed(name)
    assert placed.base == BASE and placed.tool == TOOL
    assert placed.joint_limits == default.joint_limits
    assert placed.model_summary() == default.model_summary()
    B, E = (np.array(m, dtype=float) for m in (BASE, TOOL))
    default_tool = np.array(default.tool, dtype=float)
    q = RNG.uniform(-0.5, 0.5, default.dof)
    expected = B @ default.numeric().fk(q) @ np.linalg.inv(default_tool) @ E
    np.testing.assert_allclose(placed.numeric().fk(q), expected, atol=1e-12)


def test_catalogue_refuses_a_bad_base():
    with pytest.raises(InvalidValueError, match="base"):
        robots.ur5(base=np.eye(3))


def test_puma_pedestal_as_base():
    # the Puma page: "add the 0.67183 m pedestal as base=htmtra(z=0.67183)"
    puma, raised = robots.puma560(), robots.puma560(base=htmtra(z=0.67183))
    qn = np.array([0, np.pi / 4, np.pi, 0, np.pi / 4, 0])
    shift = np.zeros((4, 4))
    shift[2, 3] = 0.67183
    np.testing.assert_allclose(raised.numeric().fk(qn), puma.numeric().fk(qn) + shift, atol=1e-12)
    np.testing.assert_allclose(
        raised.numeric().gravity(qn), [0, 31.6399, 6.0351, 0, 0.0283, 0], atol=5e-5
    )
