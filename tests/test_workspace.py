"""Tests of moro.workspace (contract section 11, plus the executor extension).

Independent answers: the closed-form position of the planar 2R, the symbolic ``robot.T`` of the
UR5 evaluated with ``sympy.lambdify`` (no Pinocchio, no batch kernel), and the ``default_rng``
expression of the contract written out.
"""

from __future__ import annotations

import concurrent.futures
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest
import sympy

import moro
from moro import workspace
from moro.abc import l1, l2, q1, q2
from moro.robots import planar_2r, ur5
from moro.workspace import Workspace, sample_workspace


def symbolic_positions(robot, configurations, parameters=None):
    """Tool positions from the SymPy model ``robot.T`` (independent of the numeric robot)."""
    position = robot.T[:3, 3].xreplace(parameters or {})
    f = sympy.lambdify(robot.qs, list(position), "numpy")
    columns = [
        np.broadcast_to(np.asarray(c, dtype=float), configurations.shape[:1])
        for c in f(*configurations.T)
    ]
    return np.stack(columns, axis=1)


def prismatic_pair(limits):
    """Two prismatic joints along the same axis (z of {0}): the tool height is q1 + q2."""
    robot = moro.Robot((0, 0, q1, 0, "p"), (0, 0, q2, 0, "p"))
    robot.joint_limits = limits
    return robot


def test_all_exact():
    assert workspace.__all__ == ["Workspace", "sample_workspace"]


def test_configurations_equal_the_default_rng_expression_and_same_seed_repeats():
    robot = ur5()
    ws = sample_workspace(robot, samples=300, seed=7)
    lower = np.array([float(lo) for lo, _ in robot.joint_limits])
    upper = np.array([float(hi) for _, hi in robot.joint_limits])
    expected = np.random.default_rng(7).uniform(lower, upper, (300, 6))
    np.testing.assert_array_equal(ws.configurations, expected)
    again = sample_workspace(robot, samples=300, seed=7)
    np.testing.assert_array_equal(again.points, ws.points)
    np.testing.assert_array_equal(again.configurations, ws.configurations)
    other = sample_workspace(robot, samples=300, seed=8)
    assert not np.array_equal(other.configurations, ws.configurations)
    assert ws.points.dtype == np.float64 and ws.points.shape == (300, 3)
    assert ws.configurations.shape == (300, 6) and ws.samples == 300 and ws.dof == 6


def test_points_equal_the_symbolic_forward_kinematics():
    robot = ur5()
    ws = sample_workspace(robot, samples=500, seed=3)
    np.testing.assert_allclose(
        ws.points, symbolic_positions(robot, ws.configurations), rtol=0, atol=1e-12
    )


def test_planar_2r_points_equal_the_closed_form_and_lie_in_the_annulus():
    ws = sample_workspace(planar_2r(1.0, 0.8), samples=1000, seed=1)
    a, b = ws.configurations.T
    expected = np.stack(
        [np.cos(a) + 0.8 * np.cos(a + b), np.sin(a) + 0.8 * np.sin(a + b), 0 * a], axis=1
    )
    np.testing.assert_allclose(ws.points, expected, rtol=0, atol=1e-12)
    radius = np.hypot(ws.points[:, 0], ws.points[:, 1])
    assert radius.max() <= 1.8 + 1e-12 and radius.min() >= 0.2 - 1e-12


def test_symbolic_geometry_through_parameters():
    robot = planar_2r(l1, l2)
    values = {l1: 1.0, l2: 0.5}
    ws = sample_workspace(robot, samples=200, seed=4, parameters=values)
    assert robot.dh_parameters[0][0] == l1  # parameters never mutate the robot
    np.testing.assert_allclose(
        ws.points, symbolic_positions(robot, ws.configurations, values), atol=1e-12
    )


def test_missing_parameter_raises_before_any_random_number(monkeypatch):
    def no_draws(*args, **kwargs):
        raise AssertionError("a random number was drawn")

    monkeypatch.setattr(np.random, "default_rng", no_draws)
    with pytest.raises(ValueError, match="no numerical value") as error:
        sample_workspace(planar_2r(l1, l2), samples=10, seed=0, parameters={l1: 1.0})
    assert "l_2" in str(error.value) and "l_1" not in str(error.value)
    with pytest.raises(ValueError, match="no numerical value.*l_1"):  # a symbolic limit override
        sample_workspace(planar_2r(), samples=10, joint_limits=[(0, l1), (0, 1)])


def test_symbolic_limit_override_resolves_through_parameters():
    ws = sample_workspace(
        planar_2r(),
        samples=50,
        seed=2,
        joint_limits=[(0, l1), (-sympy.pi, 0)],
        parameters={l1: 0.5},
    )
    assert ws.joint_limits == ((0.0, 0.5), (-np.pi, 0.0))
    assert (ws.configurations[:, 0] <= 0.5).all() and (ws.configurations[:, 1] <= 0).all()


@pytest.mark.parametrize("samples", [0, -3, 2.5, True, "10", None])
def test_samples_must_be_a_positive_integer(samples):
    with pytest.raises(ValueError, match="samples"):
        sample_workspace(planar_2r(), samples=samples)


def test_samples_accepts_numpy_integers():
    assert sample_workspace(planar_2r(), samples=np.int64(5), seed=0).samples == 5


def test_seed_validation():
    with pytest.raises(ValueError, match="seed") as error:
        sample_workspace(planar_2r(), samples=5, seed=True)
    assert "Boolean" in str(error.value)
    with pytest.raises(TypeError, match="seed"):
        sample_workspace(planar_2r(), samples=5, seed=1.5)
    with pytest.raises(ValueError, match="seed"):
        sample_workspace(planar_2r(), samples=5, seed=-1)
    assert (
        repr(sample_workspace(planar_2r(), samples=5)) == "Workspace(samples=5, dof=2, seed=None)"
    )


def test_joint_limit_override_is_used_and_validated():
    limits = [(0.0, 0.5), (-1.0, -0.5)]
    ws = sample_workspace(planar_2r(), samples=400, seed=5, joint_limits=limits)
    np.testing.assert_array_equal(
        ws.configurations, np.random.default_rng(5).uniform([0.0, -1.0], [0.5, -0.5], (400, 2))
    )
    assert ws.joint_limits == ((0.0, 0.5), (-1.0, -0.5))
    np.testing.assert_array_equal(
        sample_workspace(planar_2r(), samples=400, seed=5, joint_limits=np.array(limits)).points,
        ws.points,
    )
    with pytest.raises(ValueError, match="joint 2.*lower < upper"):
        sample_workspace(planar_2r(), samples=5, joint_limits=[(0, 1), (0.3, 0.3)])
    with pytest.raises(ValueError, match="joint 1"):
        sample_workspace(planar_2r(), samples=5, joint_limits=[(1, 0), (0, 1)])
    for partial in ([(0, 1), None], [(0, 1), (None, 1)]):
        with pytest.raises(ValueError, match="Partial joint-limit overrides"):
            sample_workspace(planar_2r(), samples=5, joint_limits=partial)
    with pytest.raises(ValueError, match="DOF"):
        sample_workspace(planar_2r(), samples=5, joint_limits=[(0, 1)])
    for bad, keyword in (
        ((0, np.inf), "infinite"),
        ((0, np.nan), "NaN"),
        ((0, "a"), "numeric"),
        ((0, 1, 2), "2-tuple"),
    ):
        with pytest.raises(ValueError, match=keyword):
            sample_workspace(planar_2r(), samples=5, joint_limits=[(0, 1), bad])


def test_continuous_joints_are_sampled_over_one_turn():
    """Regression: a robot with a continuous joint (limits +-inf, as URDF continuous joints
    import) could not be sampled at all ("joint 1: limits must not be infinite")."""
    robot = planar_2r()
    robot.continuous_joints = [1]
    ws = sample_workspace(robot, samples=300, seed=2)
    assert ws.joint_limits == ((-np.pi, np.pi), (-np.pi, np.pi))
    np.testing.assert_array_equal(
        ws.configurations,
        np.random.default_rng(2).uniform([-np.pi, -np.pi], [np.pi, np.pi], (300, 2)),
    )
    np.testing.assert_allclose(ws.points, symbolic_positions(robot, ws.configurations), atol=1e-12)
    # an explicit override is taken as given: infinite limits stay refused
    with pytest.raises(ValueError, match="infinite"):
        sample_workspace(robot, samples=5, joint_limits=[(-np.inf, np.inf), (0, 1)])


def test_robot_limits_are_the_default_and_must_be_strict():
    robot = planar_2r()
    robot.joint_limits = [(0, 1), (-2, -1)]
    ws = sample_workspace(robot, samples=100, seed=0)
    assert ws.joint_limits == ((0.0, 1.0), (-2.0, -1.0))
    assert ws.configurations[:, 0].min() >= 0 and ws.configurations[:, 1].max() <= -1
    robot.joint_limits = [(0, 1), (0.5, 0.5)]  # allowed on the robot, not for sampling
    with pytest.raises(ValueError, match="joint 2.*lower < upper"):
        sample_workspace(robot, samples=5)
    default = sample_workspace(moro.Robot((0, 0, q1, 0, "p"), (1, 0, 0, q2)), samples=500, seed=0)
    assert default.joint_limits == ((0.0, 1000.0), (-np.pi, np.pi))


def test_non_finite_position_names_the_first_bad_sample():
    limits = [(0.0, 1.7e308), (0.0, 1.7e308)]
    ws_q = np.random.default_rng(11).uniform([0.0, 0.0], [1.7e308, 1.7e308], (20, 2))
    with np.errstate(over="ignore"):
        first = int(np.argmax(~np.isfinite(ws_q.sum(axis=1))))
    assert 0 < first < 19  # the seed gives finite samples before the first overflow
    with (
        np.errstate(over="ignore"),
        pytest.raises(ValueError, match=f"Workspace sample {first} .*non-finite"),
    ):
        sample_workspace(prismatic_pair(limits), samples=20, seed=11)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # pool threads
@pytest.mark.parametrize("pool", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_non_finite_position_on_an_executor_names_the_first_bad_sample(pool):
    """Seed 92 overflows at samples 7, 10, 11, ... : 7 is the third row of the fourth of the 8
    chunks a 2-worker pool gets, with bad rows in later chunks too."""
    limits = [(0.0, 1.7e308), (0.0, 1.7e308)]
    ws_q = np.random.default_rng(92).uniform([0.0, 0.0], [1.7e308, 1.7e308], (20, 2))
    with np.errstate(over="ignore"):
        bad = np.flatnonzero(~np.isfinite(ws_q.sum(axis=1)))
    assert bad[0] == 7 and len(bad) > 2
    with pool(max_workers=2) as executor:
        for run in (None, executor):
            with (
                np.errstate(over="ignore"),
                pytest.raises(ValueError, match="Workspace sample 7 .*non-finite") as error,
            ):
                sample_workspace(prismatic_pair(limits), samples=20, seed=92, executor=run)
            assert str(ws_q[7].tolist()) in str(error.value)


def test_bounds_and_repr():
    ws = sample_workspace(planar_2r(), samples=200, seed=1)
    assert repr(ws) == "Workspace(samples=200, dof=2, seed=1)"
    assert ws.bounds == tuple(
        (float(ws.points[:, k].min()), float(ws.points[:, k].max())) for k in range(3)
    )
    assert all(type(x) is float for pair in ws.bounds for x in pair)
    assert ws.bounds[2] == (0.0, 0.0)


def test_workspace_dataclass_validation():
    points, q = np.zeros((4, 3)), np.zeros((4, 2))
    ws = Workspace(points, q, [(-1, 1), (np.int64(0), 2)], seed=3)
    assert (
        ws.joint_limits == ((-1.0, 1.0), (0.0, 2.0))
        and repr(ws) == "Workspace(samples=4, dof=2, seed=3)"
    )
    with pytest.raises(ValueError, match="points"):
        Workspace(np.zeros((4, 2)), q, [(-1, 1)] * 2)
    with pytest.raises(ValueError, match="points"):
        Workspace(np.zeros((0, 3)), np.zeros((0, 2)), [(-1, 1)] * 2)
    with pytest.raises(ValueError, match="configurations"):
        Workspace(points, np.zeros((3, 2)), [(-1, 1)] * 2)
    with pytest.raises(ValueError, match="joint_limits"):
        Workspace(points, q, [(-1, 1)])
    with pytest.raises(ValueError, match="outside the joint limits"):
        Workspace(points, np.full((4, 2), 1.5), [(-1, 1)] * 2)


def test_numeric_robot_input_and_robot_type():
    robot = ur5()
    numeric = robot.numeric()
    np.testing.assert_array_equal(
        sample_workspace(numeric, samples=50, seed=9).points,
        sample_workspace(robot, samples=50, seed=9).points,
    )
    with pytest.raises(ValueError, match="parameters"):
        sample_workspace(numeric, samples=5, parameters={l1: 1.0})
    with pytest.raises(TypeError, match="str"):
        sample_workspace("ur5", samples=5)


def test_large_serial_sampling_is_chunked_identically(monkeypatch):
    robot = ur5()
    whole = sample_workspace(robot, samples=2500, seed=12)
    monkeypatch.setattr(workspace, "_CHUNK_SAMPLES", 300)
    np.testing.assert_array_equal(
        sample_workspace(robot, samples=2500, seed=12).points, whole.points
    )


@pytest.mark.parametrize("pool", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_executor_equals_serial(pool):
    robot = ur5()
    serial = sample_workspace(robot, samples=2000, seed=21)
    with pool(max_workers=2) as executor:
        spread = sample_workspace(robot, samples=2000, seed=21, executor=executor)
    np.testing.assert_array_equal(spread.points, serial.points)
    np.testing.assert_array_equal(spread.configurations, serial.configurations)
    assert repr(spread) == repr(serial)


def test_argument_errors_are_moro_errors_naming_the_argument():
    from moro.errors import InvalidTypeError, InvalidValueError

    with pytest.raises(InvalidValueError) as error:
        sample_workspace(planar_2r(), samples=0)
    assert error.value.argument == "samples" and error.value.value == 0
    with pytest.raises(InvalidTypeError) as error:
        sample_workspace(planar_2r(), samples=5, seed=1.5)
    assert error.value.argument == "seed"
    with pytest.raises(InvalidTypeError) as error:
        sample_workspace("robot", samples=5)
    assert error.value.argument == "robot"


def test_limits_too_wide_to_sample_and_executors_of_another_kind_are_refused():
    """Regression (hostile inputs): limits of +-1e308 raised NumPy's raw OverflowError ("Range
    exceeds valid bounds") and ``executor="pool"`` an AttributeError on ``str.map``."""
    with pytest.raises(ValueError, match="joint_limits of joint 1.*too wide") as error:
        sample_workspace(planar_2r(), samples=4, joint_limits=[(-1e308, 1e308)] * 2)
    assert isinstance(error.value, moro.errors.MoroError) and error.value.argument == "joint_limits"
    ws = sample_workspace(planar_2r(), samples=4, seed=0, joint_limits=[(-1e300, 1e300)] * 2)
    assert np.isfinite(ws.configurations).all()  # wide but representable: sampled
    for executor in ("pool", object(), ThreadPoolExecutor):
        with pytest.raises(TypeError, match="executor must be a concurrent.futures.Executor"):
            sample_workspace(planar_2r(), samples=4, executor=executor)


class _SizedOnlyExecutor(concurrent.futures.Executor):
    """An executor that, like Dask's ``client.get_executor()``, calls ``len`` on every iterable
    it maps (``itertools.repeat`` has no length: B29 of the hostile-input findings)."""

    def submit(self, fn, /, *args, **kwargs):
        future = concurrent.futures.Future()
        future.set_result(fn(*args, **kwargs))
        return future

    def map(self, fn, *iterables, timeout=None, chunksize=1):
        sizes = [len(iterable) for iterable in iterables]
        assert len(set(sizes)) == 1
        return map(fn, *iterables)


def test_an_executor_of_sized_iterables_only_equals_serial():
    robot = planar_2r()
    serial = sample_workspace(robot, samples=500, seed=4)
    spread = sample_workspace(robot, samples=500, seed=4, executor=_SizedOnlyExecutor())
    assert np.array_equal(spread.points, serial.points)
