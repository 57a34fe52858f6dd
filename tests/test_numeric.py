"""The numeric robot against the symbolic model and an independent Newton-Euler reference.

Random robots (hypothesis, derandomized): 1-7 joints, revolute and prismatic, both DH
conventions, joint offsets, base and tool, random inertials. Truth comes from
``tests/_reference_models.py`` (textbook FK and RNEA in NumPy) and from the lambdified SymPy
model; identities (M symmetric positive definite, Mdot - 2C skew, aba(rnea) = a, J equals
finite differences) hold on every generated robot.
"""

from __future__ import annotations

import pickle

import _reference_values as ref
import numpy as np
import pytest
from _reference_models import ReferenceArm
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sympy import Matrix, Symbol, lambdify, pi

from moro import Robot
from moro.errors import InvalidTypeError, InvalidValueError, MissingParameterError
from moro.transformations import dh

SETTINGS = settings(
    max_examples=110, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck)
)
TOL = 1e-9
ALPHAS = [0.0, np.pi / 2, -np.pi / 2, np.pi]


def _rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q @ np.diag(np.sign(np.diag(R)))
    return Q if np.linalg.det(Q) > 0 else -Q


def _transform(rng, right_angles=False) -> np.ndarray:
    """A random rigid transform; with ``right_angles`` its rotation permutes and flips axes."""
    H = np.eye(4)
    if right_angles:
        R = np.eye(3)[rng.permutation(3)] * rng.choice([-1.0, 1.0], 3)
        H[:3, :3] = R if np.linalg.det(R) > 0 else -R
    else:
        H[:3, :3] = _rotation(rng)
    H[:3, 3] = rng.uniform(-0.5, 0.5, 3)
    return H


def _inertia(rng) -> np.ndarray:
    """A physically valid inertia about the CoM: R diag(principal) R^T, triangle inequality."""
    a, b = rng.uniform(0.01, 0.2, 2)
    principal = np.array([a, b, rng.uniform(abs(a - b) + 1e-3, a + b)])
    R = _rotation(rng)
    return R @ np.diag(principal) @ R.T


@st.composite
def random_arms(draw, max_dof=7, dynamics=False, symbolic=False):
    """A (Robot, ReferenceArm) pair describing the same random arm.

    With ``symbolic`` (the arm's SymPy model is compiled), arms of more than three joints use the
    usual twists 0, +-pi/2, pi and right-angle base and tool rotations: a fully random 7R with a
    random base has expanded entries of some 10^5 operations, too slow to compile in a test.
    """
    dof = draw(st.integers(1, max_dof))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    usual_geometry = symbolic and dof > 3
    convention = draw(st.sampled_from(["standard", "modified"]))
    kinds = [draw(st.sampled_from("rrp")) for _ in range(dof)]
    rows, symbolic_rows, variables = [], [], []
    for i, kind in enumerate(kinds):
        a = float(rng.uniform(-0.6, 0.6)) if rng.random() < 0.7 else 0.0
        usual_twist = usual_geometry or rng.random() < 0.6
        alpha = float(rng.choice(ALPHAS)) if usual_twist else float(rng.uniform(-np.pi, np.pi))
        d = float(rng.uniform(-0.4, 0.4)) if rng.random() < 0.6 else 0.0
        theta = float(rng.uniform(-np.pi, np.pi)) if rng.random() < 0.5 else 0.0
        q = Symbol(f"q{i + 1}")
        variables.append(q)
        rows.append((a, alpha, d, theta, kind))
        symbolic_rows.append(
            (a, alpha, d, q + theta, kind) if kind == "r" else (a, alpha, q + d, theta, kind)
        )
    base = _transform(rng, usual_geometry) if draw(st.booleans()) else None
    tool = _transform(rng, usual_geometry) if draw(st.booleans()) else None
    robot = Robot(*symbolic_rows, convention=convention, base=base, tool=tool)
    arm = ReferenceArm(rows, convention, base, tool)
    if dynamics:
        arm.masses = list(rng.uniform(0.2, 3.0, dof))
        arm.coms = [rng.uniform(-0.3, 0.3, 3) for _ in range(dof)]
        arm.inertias = [_inertia(rng) for _ in range(dof)]
        arm.gravity = rng.uniform(-10, 10, 3)
        robot.masses = arm.masses
        robot.cm_positions = arm.coms
        robot.inertia_tensors = [Matrix(I) for I in arm.inertias]
        robot.gravity = arm.gravity
    return robot, arm, rng


def _configurations(robot, rng, count=3) -> np.ndarray:
    return np.array(
        [
            [
                rng.uniform(-np.pi, np.pi) if k == "r" else rng.uniform(-0.5, 0.5)
                for k in robot.joint_types
            ]
            for _ in range(count)
        ]
    )


@settings(max_examples=50, derandomize=True, deadline=None, suppress_health_check=list(HealthCheck))
@given(random_arms(symbolic=True))
def test_frames_and_jacobian_equal_the_symbolic_model_and_the_reference(case):
    robot, arm, rng = case
    numeric = robot.numeric()
    symbolic = lambdify(
        robot.qs, [robot.T_i0(i) for i in range(robot.dof + 1)] + [robot.T, robot.J]
    )
    Q = _configurations(robot, rng)
    for q in Q:
        *frames_sym, T_sym, J_sym = (np.array(x, dtype=float) for x in symbolic(*q))
        reference_frames, _ = arm.kinematics(q)
        frames = numeric.frames(q)
        for i in range(robot.dof + 1):
            np.testing.assert_allclose(frames[i], frames_sym[i], atol=TOL)
            np.testing.assert_allclose(frames[i], reference_frames[i], atol=TOL)
            np.testing.assert_allclose(numeric.fk(q, frame=i), reference_frames[i], atol=TOL)
        np.testing.assert_allclose(numeric.fk(q), T_sym, atol=TOL)
        np.testing.assert_allclose(numeric.fk(q), reference_frames[-1], atol=TOL)
        np.testing.assert_allclose(numeric.jacobian(q), J_sym, atol=TOL)
    # batches equal the single calls
    np.testing.assert_allclose(numeric.fk(Q), [numeric.fk(q) for q in Q], atol=1e-12)
    np.testing.assert_allclose(numeric.jacobian(Q), [numeric.jacobian(q) for q in Q], atol=1e-12)
    np.testing.assert_allclose(numeric.frames(Q), [numeric.frames(q) for q in Q], atol=1e-12)


@SETTINGS
@given(random_arms())
def test_fully_random_arms_equal_the_reference_and_finite_differences(case):
    robot, arm, rng = case
    numeric = robot.numeric()
    q = _configurations(robot, rng, 1)[0]
    reference_frames, _ = arm.kinematics(q)
    np.testing.assert_allclose(numeric.frames(q), reference_frames, atol=TOL)
    h = 1e-6
    T = numeric.fk(q)
    J = numeric.jacobian(q)
    for j in range(robot.dof):
        step = np.zeros(robot.dof)
        step[j] = h
        T_plus, T_minus = numeric.fk(q + step), numeric.fk(q - step)
        np.testing.assert_allclose(J[:3, j], (T_plus[:3, 3] - T_minus[:3, 3]) / (2 * h), atol=1e-7)
        dR = (T_plus[:3, :3] - T_minus[:3, :3]) / (2 * h) @ T[:3, :3].T
        np.testing.assert_allclose(J[3:, j], [dR[2, 1], dR[0, 2], dR[1, 0]], atol=1e-7)


@SETTINGS
@given(random_arms(max_dof=4, dynamics=True))
def test_dynamics_equal_newton_euler_reference(case):
    robot, arm, rng = case
    numeric = robot.numeric()
    n = robot.dof
    for q in _configurations(robot, rng, 2):
        qd, qdd = rng.uniform(-2, 2, (2, n))
        M = numeric.mass_matrix(q)
        np.testing.assert_allclose(M, arm.mass_matrix(q), atol=TOL)
        np.testing.assert_allclose(M, M.T, atol=1e-14)
        assert np.linalg.eigvalsh(M).min() > 0
        np.testing.assert_allclose(
            numeric.gravity(q), arm.rnea(q, np.zeros(n), np.zeros(n)), atol=TOL
        )
        np.testing.assert_allclose(
            numeric.coriolis_matrix(q, qd) @ qd,
            arm.rnea(q, qd, np.zeros(n), gravity=False),
            atol=TOL,
        )
        tau = numeric.rnea(q, qd, qdd)
        np.testing.assert_allclose(tau, arm.rnea(q, qd, qdd), atol=TOL)
        np.testing.assert_allclose(numeric.nle(q, qd), arm.rnea(q, qd, np.zeros(n)), atol=TOL)
        np.testing.assert_allclose(numeric.aba(q, qd, tau), qdd, atol=1e-8)
        np.testing.assert_allclose(
            numeric.rnea(q, np.zeros(n), np.zeros(n)), numeric.gravity(q), atol=1e-12
        )
        # Mdot - 2C is skew-symmetric (Mdot by central differences along qd)
        h = 1e-6
        M_dot = (numeric.mass_matrix(q + h * qd) - numeric.mass_matrix(q - h * qd)) / (2 * h)
        S = M_dot - 2 * numeric.coriolis_matrix(q, qd)
        np.testing.assert_allclose(S, -S.T, atol=1e-6)


@settings(max_examples=15, derandomize=True, deadline=None)
@given(random_arms(max_dof=4, dynamics=True))
def test_dynamics_batches_equal_single_calls(case):
    robot, _, rng = case
    numeric = robot.numeric()
    N = 70  # above the threshold where rnea switches to Pinocchio's parallel pool
    Q = np.array([_configurations(robot, rng, 1)[0] for _ in range(N)])
    QD, QDD = rng.uniform(-1, 1, (2, N, robot.dof))
    np.testing.assert_allclose(
        numeric.rnea(Q, QD, QDD), [numeric.rnea(*x) for x in zip(Q, QD, QDD)], atol=1e-10
    )
    np.testing.assert_allclose(
        numeric.aba(Q[:5], QD[:5], QDD[:5]),
        [numeric.aba(*x) for x in zip(Q[:5], QD[:5], QDD[:5])],
        atol=1e-10,
    )
    np.testing.assert_allclose(
        numeric.mass_matrix(Q[:5]), [numeric.mass_matrix(x) for x in Q[:5]], atol=1e-12
    )
    np.testing.assert_allclose(
        numeric.gravity(Q[:5]), [numeric.gravity(x) for x in Q[:5]], atol=1e-12
    )


def test_numeric_is_cached_per_parameter_set_and_reset_by_setters():
    l1, l2, q1, q2 = Symbol("l1"), Symbol("l2"), Symbol("q1"), Symbol("q2")
    robot = Robot((l1, 0, 0, q1), (l2, 0, 0, q2))
    first = robot.numeric({l1: 1.0, l2: 0.5})
    assert robot.numeric({l1: 1.0, l2: 0.5}) is first
    other = robot.numeric({l1: 2.0, l2: 0.5})
    assert other is not first
    np.testing.assert_allclose(other.fk([0, 0])[:3, 3], [2.5, 0, 0])
    robot.joint_limits = [(-1, 1), (-2, 2)]
    refreshed = robot.numeric({l1: 1.0, l2: 0.5})
    assert refreshed is not first
    np.testing.assert_allclose(refreshed.joint_limits, [[-1, 1], [-2, 2]])


def test_pickle_round_trip_keeps_results():
    from moro import robots

    numeric = robots.puma560().numeric()
    clone = pickle.loads(pickle.dumps(numeric))
    q, qd, qdd = np.random.default_rng(3).uniform(-1, 1, (3, 6))
    np.testing.assert_allclose(clone.fk(q), numeric.fk(q), atol=0)
    np.testing.assert_allclose(clone.rnea(q, qd, qdd), numeric.rnea(q, qd, qdd), atol=0)


def test_results_are_copies_not_views_of_pinocchio_data():
    from moro import robots

    numeric = robots.puma560().numeric()
    q1, q2 = np.zeros(6), np.full(6, 0.3)
    tau = numeric.rnea(q1, q1, q1)
    kept = tau.copy()
    numeric.rnea(q2, q2, q2)
    np.testing.assert_array_equal(tau, kept)
    M = numeric.mass_matrix(q1)
    M_kept = M.copy()
    numeric.mass_matrix(q2)
    np.testing.assert_array_equal(M, M_kept)


# ----------------------------------------------------------------------------- bad input
def _planar(dynamics=True):
    q1, q2 = Symbol("q1"), Symbol("q2")
    robot = Robot((1, 0, 0, q1), (0.5, 0, 0, q2))
    if dynamics:
        robot.masses = [1, 1]
        robot.cm_positions = [(-0.5, 0, 0), (-0.25, 0, 0)]
        robot.inertia_tensors = [np.eye(3) * 0.01] * 2
        robot.gravity = (0, -9.81, 0)
    return robot


BAD_STATES = [
    ([0.0], ValueError, "expected (2,) or (N, 2)"),
    ([0.0, 0.0, 0.0], ValueError, "shape (3,)"),
    (np.zeros((2, 3)), ValueError, "shape (2, 3)"),
    (np.zeros((2, 2, 2)), ValueError, "shape (2, 2, 2)"),
    ([np.nan, 0.0], ValueError, "finite"),
    ([np.inf, 0.0], ValueError, "finite"),
    (np.array([1j, 0]), ValueError, "real"),
    (["a", "b"], TypeError, "real numbers"),
    ("ab", TypeError, "real numbers"),
    (None, TypeError, "real numbers"),
]


@pytest.mark.parametrize(("value", "error", "fragment"), BAD_STATES)
@pytest.mark.parametrize(
    "method",
    ["fk", "jacobian", "frames", "rnea", "aba", "mass_matrix", "gravity", "nle", "coriolis_matrix"],
)
def test_bad_states_raise_before_pinocchio(method, value, error, fragment):
    numeric = _planar().numeric()
    arity = {"rnea": 3, "aba": 3, "nle": 2, "coriolis_matrix": 2}.get(method, 1)
    arguments = [value] + [np.zeros(2)] * (arity - 1)
    with pytest.raises(error, match=None) as info:
        getattr(numeric, method)(*arguments)
    assert fragment in str(info.value)
    assert "q" in str(info.value)


def test_bad_velocity_is_named_and_shapes_must_agree():
    numeric = _planar().numeric()
    with pytest.raises(ValueError, match="qd must be finite"):
        numeric.rnea(np.zeros(2), np.array([np.nan, 0.0]), np.zeros(2))
    with pytest.raises(ValueError, match="same shape"):
        numeric.rnea(np.zeros((3, 2)), np.zeros(2), np.zeros(2))


@pytest.mark.parametrize(
    ("frame", "error", "fragment"),
    [
        (3, ValueError, "frame index 3 out of range: expected 0 to 2"),
        (-1, ValueError, "out of range"),
        ("elbow", ValueError, "'elbow' is not a frame"),
        (1.0, TypeError, "frame must be"),
        (True, TypeError, "frame must be"),
    ],
)
def test_bad_frames(frame, error, fragment):
    numeric = _planar().numeric()
    with pytest.raises(error) as info:
        numeric.fk(np.zeros(2), frame=frame)
    assert fragment in str(info.value)
    with pytest.raises(error):
        numeric.jacobian(np.zeros(2), frame=frame)


def test_bad_input_raises_moro_errors_that_carry_their_facts():
    numeric = _planar().numeric()
    with pytest.raises(InvalidValueError) as info:
        numeric.fk([np.nan, 0.0])
    assert info.value.argument == "q"
    with pytest.raises(InvalidTypeError) as info:
        numeric.rnea(np.zeros(2), None, np.zeros(2))
    assert info.value.argument == "qd"
    with pytest.raises(InvalidValueError) as info:
        numeric.fk(np.zeros(2), frame=3)
    assert (info.value.argument, info.value.value) == ("frame", 3)
    with pytest.raises(InvalidTypeError):
        numeric.jacobian(np.zeros(2), frame=1.0)
    with pytest.raises(InvalidValueError, match="masses are not defined"):
        _planar(dynamics=False).numeric().mass_matrix([0.0, 0.0])


def test_missing_parameters_and_a_symbol_with_other_assumptions():
    l1, q1 = Symbol("l1", real=True), Symbol("q1")
    robot = Robot((l1, 0, 0, q1))
    with pytest.raises(MissingParameterError, match="no numerical value for l1") as info:
        robot.numeric()
    assert info.value.symbols == (l1,)
    with pytest.raises(InvalidValueError, match="other assumptions"):
        robot.numeric({Symbol("l1"): 1.0})  # named like the robot's l1, but not real
    np.testing.assert_allclose(robot.numeric({l1: 2.0}).fk([0.0])[:3, 3], [2.0, 0, 0])


def test_unresolved_symbols_are_listed_sorted():
    l1, l2, q1, q2 = Symbol("l_1"), Symbol("l_2"), Symbol("q1"), Symbol("q2")
    robot = Robot((l2, 0, 0, q1), (l1, 0, 0, q2))
    with pytest.raises(ValueError, match="no numerical value for l_1, l_2"):
        robot.numeric()
    with pytest.raises(ValueError, match="no numerical value for l_1"):
        robot.numeric({l2: 1.0})
    with pytest.raises(TypeError, match="parameters keys must be SymPy symbols"):
        robot.numeric({"l_1": 1.0})
    with pytest.raises(TypeError, match="mapping"):
        robot.numeric([1.0, 2.0])


def test_dynamics_without_parameters_raise_the_robot_errors_but_kinematics_work():
    robot = _planar(dynamics=False)
    numeric = robot.numeric()
    np.testing.assert_allclose(numeric.fk([0, 0])[:3, 3], [1.5, 0, 0])
    with pytest.raises(ValueError, match="masses are not defined"):
        numeric.rnea([0, 0], [0, 0], [0, 0])
    robot.masses = [1, 1]
    robot.cm_positions = [(0, 0, 0), (0, 0, 0)]
    robot.inertia_tensors = None  # symbolic: needs parameters
    with pytest.raises(ValueError, match="no numerical value for I_"):
        robot.numeric().mass_matrix([0, 0])
    robot.inertia_tensors = [np.eye(3)] * 2
    np.testing.assert_allclose(robot.numeric().mass_matrix([0, 0])[1, 1], 1.0 + 1.0 * 0.25)
    with pytest.raises(ValueError, match="Gravity acceleration is not defined"):
        robot.numeric().gravity([0, 0])


def test_symbolic_dynamic_parameters_resolve_through_parameters():
    m1, m2, g = Symbol("m1"), Symbol("m2"), Symbol("g")
    robot = _planar()
    robot.masses = [m1, m2]
    robot.gravity = (0, -g, 0)
    numeric = robot.numeric({m1: 1.0, m2: 1.0, g: 9.81})
    np.testing.assert_allclose(
        numeric.gravity([0, 0]), _planar().numeric().gravity([0, 0]), atol=1e-12
    )


# ----------------------------------------------------------------------------- references
def test_puma560_reference_values():
    from moro import robots

    numeric = robots.puma560().numeric()
    qn, qz = (np.array(q, dtype=float) for q in (ref.PUMA_QN, ref.PUMA_QZ))
    np.testing.assert_allclose(
        numeric.gravity(qn), ref.PUMA_GRAVITY_QN, atol=ref.PUBLISHED_TOLERANCE
    )
    np.testing.assert_allclose(
        numeric.gravity(qz), ref.PUMA_GRAVITY_QZ, atol=ref.PUBLISHED_TOLERANCE
    )
    np.testing.assert_allclose(
        numeric.jacobian(qn), ref.PUMA_JACOBIAN_QN, atol=ref.PUBLISHED_TOLERANCE
    )
    np.testing.assert_allclose(
        numeric.fk(qz)[:3, 3], ref.PUMA_FK_QZ_POSITION, atol=ref.PUBLISHED_TOLERANCE
    )


@pytest.mark.parametrize("name", ref.UR5_POSES)
def test_ur5_reference_values(name):
    from moro import robots

    q, R, p = ref.UR5_POSES[name]
    T = robots.ur5().numeric().fk(np.array(q, dtype=float))
    np.testing.assert_allclose(T[:3, :3], R, atol=ref.PUBLISHED_TOLERANCE)
    np.testing.assert_allclose(T[:3, 3], p, atol=ref.PUBLISHED_TOLERANCE)


def _example_robot_data_urdf(relative: str) -> str:
    from importlib.metadata import distribution

    for file in distribution("example-robot-data").files:
        if str(file).endswith(relative):
            return str(file.locate())
    raise FileNotFoundError(relative)


@pytest.mark.parametrize(
    ("factory", "urdf", "base_frame", "tip_frame"),
    [
        ("ur5", "ur_description/urdf/ur5_robot.urdf", "base", "tool0"),
        ("panda", "panda_description/urdf/panda.urdf", "universe", "panda_link8"),
    ],
)
def test_dh_tables_equal_the_example_robot_data_urdfs(factory, urdf, base_frame, tip_frame):
    import pinocchio as pin

    from moro import robots

    robot = getattr(robots, factory)()
    numeric = robot.numeric()
    model = pin.buildModelFromUrdf(_example_robot_data_urdf(urdf))
    data = model.createData()
    base_id, tip_id = model.getFrameId(base_frame), model.getFrameId(tip_frame)
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = rng.uniform(numeric.joint_limits[:, 0], numeric.joint_limits[:, 1])
        q_urdf = np.concatenate([q, np.zeros(model.nq - robot.dof)])
        pin.framesForwardKinematics(model, data, q_urdf)
        expected = data.oMf[base_id].inverse() * data.oMf[tip_id]
        np.testing.assert_allclose(numeric.fk(q), expected.homogeneous, atol=1e-9)


def test_standard_dh_row_placement_matches_dh_matrix():
    q = Symbol("q")
    for row in [(0.3, pi / 3, 0.2, q + 0.4), (0.1, -0.7, 0.5, q)]:
        robot = Robot(row)
        expected = np.array(dh(*row).subs(q, 0.25), dtype=float)
        np.testing.assert_allclose(robot.numeric().fk([0.25], frame=1), expected, atol=1e-12)


def test_numeric_cache_ignores_joint_values_and_keeps_the_last_parameter_sets():
    from moro.core import NUMERIC_CACHE_SIZE

    l1, q1 = Symbol("l1"), Symbol("q1")
    robot = Robot((l1, 0, 0, q1))
    first = robot.numeric({l1: 1.0, q1: 0.3})
    assert robot.numeric({l1: 1.0, q1: 2.0}) is first  # joint values are not parameters
    assert robot.numeric({l1: 1.0}) is first
    for k in range(NUMERIC_CACHE_SIZE):
        robot.numeric({l1: 2.0 + k})
    assert robot.numeric({l1: 1.0}) is not first  # evicted after NUMERIC_CACHE_SIZE newer sets


@pytest.fixture(scope="module")
def puma_numeric():
    from moro import robots

    return robots.puma560().numeric()


@pytest.mark.parametrize(
    ("call", "count", "shape"),
    [
        ("rnea", 3, (0, 6)),
        ("aba", 3, (0, 6)),
        ("mass_matrix", 1, (0, 6, 6)),
        ("coriolis_matrix", 2, (0, 6, 6)),
        ("gravity", 1, (0, 6)),
        ("nle", 2, (0, 6)),
        ("jacobian", 1, (0, 6, 6)),
        ("frames", 1, (0, 8, 4, 4)),
        ("fk", 1, (0, 4, 4)),
    ],
)
def test_empty_batches_give_empty_results_of_the_batch_shape(puma_numeric, call, count, shape):
    empty = np.empty((0, 6))
    assert getattr(puma_numeric, call)(*[empty] * count).shape == shape  # B11-B13


@pytest.mark.parametrize(
    ("call", "states", "names"),
    [
        ("rnea", (0.0, 1e200, 0.0), "q, qd, qdd"),
        ("aba", (0.0, 0.0, 1e308), "q, qd, tau"),
        ("nle", (0.0, 1e200), "q, qd"),
        ("coriolis_matrix", (0.0, 1e308), "q, qd"),
    ],
)
@pytest.mark.parametrize("rows", [None, 3, 100])
def test_overflowing_dynamics_raise_instead_of_returning_nan(
    puma_numeric, call, states, names, rows
):
    arrays = [np.full(6, x) if rows is None else np.full((rows, 6), x) for x in states]
    with pytest.raises(InvalidValueError, match=f"{call} overflowed: .* finite {names}$"):
        getattr(puma_numeric, call)(*arrays)


@pytest.mark.parametrize("call", ["fk", "jacobian", "frames"])
@pytest.mark.parametrize("batch", [False, True])
def test_overflowing_kinematics_raise(call, batch):
    q1, q2, q3 = Symbol("q1"), Symbol("q2"), Symbol("q3")
    # a turn, then two slides along one horizontal axis: a lever of q2 + q3
    numeric = Robot((0, pi / 2, 0, q1, "r"), (0, 0, q2, 0, "p"), (0, 0, q3, 0, "p")).numeric()
    q = np.tile([0.0, 1e308, 1e308], (4, 1) if batch else 1)
    with pytest.raises(InvalidValueError, match=f"{call} overflowed"):
        getattr(numeric, call)(q)
    assert np.isfinite(getattr(numeric, call)(q / 4)).all()


def test_batches_larger_than_a_chunk_equal_row_by_row_calls(puma_numeric):
    from moro.numeric import CHUNK_ROWS

    rng = np.random.default_rng(3)
    q = rng.uniform(-3, 3, (2 * CHUNK_ROWS + 5, 6))
    rows = [0, CHUNK_ROWS - 1, CHUNK_ROWS, CHUNK_ROWS + 7, len(q) - 1]
    poses, jacobians = puma_numeric.fk(q), puma_numeric.jacobian(q, frame=4)
    tau = puma_numeric.rnea(q, q, q)
    for k in rows:
        np.testing.assert_allclose(poses[k], puma_numeric.fk(q[k]), atol=1e-12)
        np.testing.assert_allclose(jacobians[k], puma_numeric.jacobian(q[k], frame=4), atol=1e-12)
        np.testing.assert_allclose(tau[k], puma_numeric.rnea(q[k], q[k], q[k]), atol=1e-9)
