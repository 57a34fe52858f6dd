"""Tests of moro.trajectory (contract section 9, plus pose_trajectory).

Independent answers: the closed-form quintic ``10s³ − 15s⁴ + 6s⁵``, the boundary-value linear
system solved with ``np.linalg.solve`` (and refitted with ``np.polyfit``), finite differences of
the sampled profiles, and SciPy's ``Rotation`` for rotation angles.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy
from scipy.spatial.transform import Rotation

from moro import trajectory
from moro.trajectory import (
    JointTrajectory,
    PoseTrajectory,
    PositionTrajectory,
    joint_trajectory,
    pose_trajectory,
    position_trajectory,
)

METHODS = ("linear", "cubic", "quintic")
RNG_SEED = 20240917


def boundary_solution(t, x0, xf, v0, vf, a0=None, af=None):
    """Coefficients (highest power first, for np.polyval) of the polynomial in ``tau = t - t[0]``.

    Solves the boundary system directly in time: position and velocity at both ends (cubic),
    plus acceleration at both ends when ``a0``/``af`` are given (quintic).
    """
    T = t[-1] - t[0]
    degree = 3 if a0 is None else 5
    powers = np.arange(degree + 1)

    def row(tau, order):
        coef = np.ones(degree + 1)
        for k in range(order):
            coef = coef * (powers - k)
        exponent = np.clip(powers - order, 0, None)
        return np.where(powers >= order, coef * tau**exponent, 0.0)

    rows = [row(0.0, 0), row(T, 0), row(0.0, 1), row(T, 1)]
    rhs = [x0, xf, v0, vf]
    if degree == 5:
        rows += [row(0.0, 2), row(T, 2)]
        rhs += [a0, af]
    ascending = np.linalg.solve(np.array(rows), np.array(rhs, dtype=float))
    return ascending[::-1]


def central_difference(values, t):
    """Central differences of samples ``values`` (N, ...) on a uniform grid, interior points."""
    h = t[1] - t[0]
    return (values[2:] - values[:-2]) / (2 * h)


def vee(W):
    """Vector of a (..., 3, 3) skew-symmetric matrix (its skew part)."""
    S = 0.5 * (W - np.swapaxes(W, -1, -2))
    return np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], axis=-1)


def random_transform(rng, angle=None):
    """A random rigid transform; with ``angle`` the rotation has exactly that angle."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    theta = rng.uniform(0.1, 3.0) if angle is None else angle
    H = np.eye(4)
    H[:3, :3] = Rotation.from_rotvec(theta * axis).as_matrix()
    H[:3, 3] = rng.uniform(-1.0, 1.0, size=3)
    return H


# --------------------------------------------------------------------------- surface and shapes


def test_all_names():
    assert sorted(trajectory.__all__) == [
        "JointTrajectory",
        "PoseTrajectory",
        "PositionTrajectory",
        "joint_trajectory",
        "pose_trajectory",
        "position_trajectory",
    ]
    assert len(trajectory.__all__) == 6
    for name in trajectory.__all__:
        assert hasattr(trajectory, name)


@pytest.mark.parametrize("method", METHODS)
def test_scalar_endpoints_mean_one_dof(method):
    traj = joint_trajectory(0.5, 2, [0, 1, 2, 3], method=method)
    assert isinstance(traj, JointTrajectory)
    assert traj.dof == 1 and traj.samples == 4
    for array in (traj.q, traj.qd, traj.qdd):
        assert array.shape == (4, 1)
        assert array.dtype == np.float64
    assert traj.t.dtype == np.float64


@pytest.mark.parametrize("method", METHODS)
def test_shapes_are_time_major(method):
    t = np.linspace(0.0, 1.5, 7)
    traj = joint_trajectory([0, 1, 2], [1.0, -1.0, 0.5], t, method=method)
    assert traj.q.shape == traj.qd.shape == traj.qdd.shape == (7, 3)
    cart = position_trajectory([0, 0, 0], [1, 2, 3], t, method=method)
    assert isinstance(cart, PositionTrajectory)
    assert cart.p.shape == cart.v.shape == cart.a.shape == (7, 3)
    assert cart.samples == 7 and cart.duration == 1.5


def test_method_is_case_insensitive_and_stored_lowercase():
    t = np.linspace(0, 1, 5)
    reference = joint_trajectory(0, 1, t, method="cubic")
    for spelling in ("CUBIC", "Cubic", "cUbIc"):
        traj = joint_trajectory(0, 1, t, method=spelling)
        assert traj.method == "cubic"
        np.testing.assert_array_equal(traj.q, reference.q)
    assert position_trajectory([0, 0, 0], [1, 1, 1], t, method="LINEAR").method == "linear"
    assert joint_trajectory(0, 1, t).method == "quintic"  # the default


def test_cartesian_vectors_accept_columns_and_rows():
    t = np.linspace(0, 1, 4)
    flat = position_trajectory([0, 0, 0], [1, 2, 3], t)
    column = position_trajectory(np.zeros((3, 1)), sympy.Matrix([1, 2, 3]), t)
    row = position_trajectory((0, 0, 0), np.array([[1, 2, 3]]), t)
    np.testing.assert_array_equal(flat.p, column.p)
    np.testing.assert_array_equal(flat.p, row.p)


# --------------------------------------------------------------------------- closed forms


CONDITIONS = {
    "linear": {},
    "cubic": {"qd0": [0.7, -1.2], "qdf": [-0.3, 2.0]},
    "quintic": {"qd0": [0.7, -1.2], "qdf": [-0.3, 2.0], "qdd0": [1.5, 0.0], "qddf": [-4.0, 3.0]},
}


@pytest.mark.parametrize("method", METHODS)
def test_joint_endpoints_and_boundary_derivatives(method):
    q0, qf = np.array([0.2, -1.0]), np.array([1.4, 0.5])
    t = np.linspace(1.0, 3.5, 11)
    conditions = CONDITIONS[method]
    traj = joint_trajectory(q0, qf, t, method=method, **conditions)
    np.testing.assert_allclose(traj.q[0], q0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj.q[-1], qf, rtol=0, atol=1e-12)
    if method == "linear":
        np.testing.assert_allclose(traj.qd, np.tile((qf - q0) / 2.5, (11, 1)), rtol=0, atol=1e-12)
        np.testing.assert_array_equal(traj.qdd, np.zeros((11, 2)))
        s = ((t - t[0]) / 2.5)[:, None]
        np.testing.assert_allclose(traj.q, q0 + (qf - q0) * s, rtol=0, atol=1e-12)
        return
    np.testing.assert_allclose(traj.qd[0], conditions["qd0"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj.qd[-1], conditions["qdf"], rtol=0, atol=1e-12)
    if method == "quintic":
        np.testing.assert_allclose(traj.qdd[0], conditions["qdd0"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(traj.qdd[-1], conditions["qddf"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_missing_conditions_are_zero(method):
    t = np.linspace(0, 2, 9)
    traj = joint_trajectory([0, 1], [2, -1], t, method=method)
    if method != "linear":
        np.testing.assert_allclose(traj.qd[[0, -1]], 0.0, rtol=0, atol=1e-12)
    if method == "quintic":
        np.testing.assert_allclose(traj.qdd[[0, -1]], 0.0, rtol=0, atol=1e-12)
        explicit = joint_trajectory(
            [0, 1], [2, -1], t, qd0=[0, 0], qdf=[0, 0], qdd0=[0, 0], qddf=[0, 0]
        )
        np.testing.assert_allclose(traj.q, explicit.q, rtol=0, atol=1e-15)


def test_quintic_with_zero_conditions_matches_closed_form():
    q0, qf = np.array([0.3, -2.0, 1.0]), np.array([-1.1, 0.5, 1.0])
    t = np.linspace(-0.5, 1.7, 23)
    s = ((t - t[0]) / (t[-1] - t[0]))[:, None]
    expected = q0 + (qf - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)
    traj = joint_trajectory(q0, qf, t, method="quintic")
    np.testing.assert_allclose(traj.q, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_doubling_duration_halves_velocity_and_quarters_acceleration(method):
    t = np.linspace(0.0, 1.0, 13)
    short = joint_trajectory([0.0, 1.0], [2.0, -3.0], t, method=method)
    long = joint_trajectory([0.0, 1.0], [2.0, -3.0], 2 * t, method=method)
    np.testing.assert_allclose(long.q, short.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(long.qd, short.qd / 2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(long.qdd, short.qdd / 4, rtol=0, atol=1e-12)
    assert long.duration == 2 * short.duration


@pytest.mark.parametrize("method", METHODS)
def test_shifting_time_changes_nothing(method):
    t = np.linspace(0.0, 2.0, 9)
    base = joint_trajectory([0.0, 1.0], [2.0, -3.0], t, method=method, **CONDITIONS[method])
    shifted = joint_trajectory(
        [0.0, 1.0], [2.0, -3.0], t + 7.25, method=method, **CONDITIONS[method]
    )
    for name in ("q", "qd", "qdd"):
        np.testing.assert_allclose(getattr(shifted, name), getattr(base, name), rtol=0, atol=1e-12)
    assert shifted.duration == base.duration
    np.testing.assert_array_equal(shifted.t, t + 7.25)
    p_base = position_trajectory([0, 0, 0], [1, -2, 3], t, method=method)
    p_shift = position_trajectory([0, 0, 0], [1, -2, 3], t - 3.0, method=method)
    np.testing.assert_allclose(p_shift.p, p_base.p, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p_shift.v, p_base.v, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p_shift.a, p_base.a, rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", ["cubic", "quintic"])
def test_nonzero_conditions_match_the_boundary_system(method):
    rng = np.random.default_rng(RNG_SEED)
    t = np.sort(rng.uniform(0.5, 3.0, size=17))
    t[0], t[-1] = 0.5, 3.0  # a non-uniform grid with a nonzero origin
    dof = 3
    q0, qf, qd0, qdf, qdd0, qddf = rng.uniform(-2, 2, size=(6, dof))
    if method == "cubic":
        traj = joint_trajectory(q0, qf, t, method="cubic", qd0=qd0, qdf=qdf)
    else:
        traj = joint_trajectory(q0, qf, t, qd0=qd0, qdf=qdf, qdd0=qdd0, qddf=qddf)
    tau = t - t[0]
    for j in range(dof):
        if method == "cubic":
            coeffs = boundary_solution(t, q0[j], qf[j], qd0[j], qdf[j])
        else:
            coeffs = boundary_solution(t, q0[j], qf[j], qd0[j], qdf[j], qdd0[j], qddf[j])
        np.testing.assert_allclose(traj.q[:, j], np.polyval(coeffs, tau), rtol=0, atol=1e-10)
        d1 = np.polyder(coeffs)
        np.testing.assert_allclose(traj.qd[:, j], np.polyval(d1, tau), rtol=0, atol=1e-10)
        np.testing.assert_allclose(
            traj.qdd[:, j], np.polyval(np.polyder(d1), tau), rtol=0, atol=1e-10
        )
        # The samples lie on one polynomial of that degree: a least-squares refit recovers it.
        refit = np.polyfit(tau, traj.q[:, j], deg=len(coeffs) - 1)
        np.testing.assert_allclose(refit, coeffs, rtol=1e-7, atol=1e-7)


def test_position_trajectory_matches_joint_profile_per_axis():
    t = np.linspace(0.0, 1.2, 10)
    p0, pf = np.array([0.1, 0.2, 0.3]), np.array([1.0, -1.0, 0.5])
    v0, vf, a0, af = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]], dtype=float)
    cart = position_trajectory(p0, pf, t, v0=v0, vf=vf, a0=a0, af=af)
    joint = joint_trajectory(p0, pf, t, qd0=v0, qdf=vf, qdd0=a0, qddf=af)
    np.testing.assert_array_equal(cart.p, joint.q)
    np.testing.assert_array_equal(cart.v, joint.qd)
    np.testing.assert_array_equal(cart.a, joint.qdd)
    np.testing.assert_allclose(cart.v[[0, -1]], [v0, vf], rtol=0, atol=1e-12)
    np.testing.assert_allclose(cart.a[[0, -1]], [a0, af], rtol=0, atol=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_derivatives_equal_finite_differences(method):
    t = np.linspace(0.0, 2.0, 2001)
    conditions = CONDITIONS[method]
    traj = joint_trajectory([0.2, -1.0], [1.4, 0.5], t, method=method, **conditions)
    h = t[1] - t[0]
    np.testing.assert_allclose(central_difference(traj.q, t), traj.qd[1:-1], rtol=0, atol=1e-5)
    second = (traj.q[2:] - 2 * traj.q[1:-1] + traj.q[:-2]) / h**2
    np.testing.assert_allclose(second, traj.qdd[1:-1], rtol=0, atol=1e-4)
    cart = position_trajectory([0, 0, 0], [1, -2, 0.5], t, method=method)
    np.testing.assert_allclose(central_difference(cart.p, t), cart.v[1:-1], rtol=0, atol=1e-5)
    np.testing.assert_allclose(central_difference(cart.v, t), cart.a[1:-1], rtol=0, atol=1e-5)


def test_position_samples_feed_solve_position_trajectory():
    ik = pytest.importorskip("moro.inverse_kinematics")
    from moro import Robot
    from moro.abc import l1, l2, q1, q2

    robot = Robot((l1, 0, 0, q1, "r"), (l2, 0, 0, q2, "r"))
    cart = position_trajectory([1.5, 0.5, 0.0], [1.2, 0.9, 0.0], np.linspace(0, 1, 4))
    result = ik.solve_position_trajectory(robot, cart.p, [0.1, 0.1], parameters={l1: 1, l2: 1})
    assert result.converged
    assert len(result.solutions) == 4


# --------------------------------------------------------------------------- validation errors


def test_times_need_two_samples():
    for t in ([0.0], [], 1.0, np.zeros((2, 2))):
        with pytest.raises(ValueError, match="at least two samples"):
            joint_trajectory(0, 1, t)
    with pytest.raises(ValueError, match="at least two samples"):
        position_trajectory([0, 0, 0], [1, 1, 1], [3.0])


def test_times_must_increase_strictly():
    for t in ([0, 1, 1, 2], [0, 2, 1], [1, 0]):
        with pytest.raises(ValueError, match="strictly increasing"):
            joint_trajectory(0, 1, t)
    with pytest.raises(ValueError, match="strictly increasing"):
        pose_trajectory(np.eye(4), np.eye(4), [0, 0])


def test_times_must_be_real_and_finite():
    with pytest.raises(ValueError, match="finite"):
        joint_trajectory(0, 1, [0, np.nan, 2])
    with pytest.raises(TypeError):
        joint_trajectory(0, 1, ["a", "b"])


def test_method_errors():
    t = [0, 1]
    for bad in (None, 3, ["cubic"]):
        with pytest.raises(TypeError, match="method"):
            joint_trajectory(0, 1, t, method=bad)
    with pytest.raises(TypeError):
        position_trajectory([0, 0, 0], [1, 1, 1], t, method=5)
    with pytest.raises(TypeError):
        pose_trajectory(np.eye(4), np.eye(4), t, method=b"cubic")
    for fn, args in (
        (joint_trajectory, (0, 1, t)),
        (position_trajectory, ([0, 0, 0], [1, 1, 1], t)),
        (pose_trajectory, (np.eye(4), np.eye(4), t)),
    ):
        with pytest.raises(ValueError, match="'linear', 'cubic', or 'quintic'"):
            fn(*args, method="trapezoidal")


@pytest.mark.parametrize("name", ["qd0", "qdf", "qdd0", "qddf"])
def test_linear_takes_positions_only(name):
    with pytest.raises(ValueError, match="positions only"):
        joint_trajectory(0, 1, [0, 1], method="linear", **{name: 0.0})


@pytest.mark.parametrize("name", ["v0", "vf", "a0", "af"])
def test_linear_position_takes_positions_only(name):
    with pytest.raises(ValueError, match="positions only"):
        position_trajectory([0, 0, 0], [1, 1, 1], [0, 1], method="linear", **{name: [0, 0, 0]})


def test_cubic_rejects_accelerations():
    for name in ("qdd0", "qddf"):
        with pytest.raises(ValueError, match="does not support acceleration"):
            joint_trajectory(0, 1, [0, 1], method="cubic", **{name: 0.0})
    for name in ("a0", "af"):
        with pytest.raises(ValueError, match="does not support acceleration"):
            position_trajectory([0, 0, 0], [1, 1, 1], [0, 1], method="cubic", **{name: [0, 0, 0]})


def test_joint_endpoints_need_the_same_number_of_values():
    for q0, qf in (([0, 1], [0, 1, 2]), (0.0, [1.0, 2.0]), ([1, 2, 3], 4)):
        with pytest.raises(ValueError, match="same number"):
            joint_trajectory(q0, qf, [0, 1])


def test_joint_endpoint_shape_errors():
    with pytest.raises(ValueError, match="1 DOF"):
        joint_trajectory([], [], [0, 1])
    with pytest.raises(ValueError, match="1-D"):
        joint_trajectory(np.zeros((2, 2)), np.zeros((2, 2)), [0, 1])
    with pytest.raises(ValueError, match="finite"):
        joint_trajectory([0, np.inf], [0, 1], [0, 1])


def test_scalar_condition_for_several_dofs_is_not_broadcast():
    for name in ("qd0", "qdf", "qdd0", "qddf"):
        with pytest.raises(ValueError, match="broadcasting is not supported"):
            joint_trajectory([0, 1], [1, 2], [0, 1], **{name: 0.5})


def test_condition_with_wrong_length():
    with pytest.raises(ValueError, match="same number"):
        joint_trajectory([0, 1], [1, 2], [0, 1], qd0=[1, 2, 3])
    # A scalar for 1 DOF is fine, and so is a length-1 vector.
    a = joint_trajectory(0, 1, [0, 1, 2], method="cubic", qd0=0.5)
    b = joint_trajectory([0], [1], [0, 1, 2], method="cubic", qd0=[0.5])
    np.testing.assert_array_equal(a.q, b.q)


def test_cartesian_vectors_need_exactly_three_values():
    t = [0, 1]
    for p0, pf in (([0, 0], [1, 1, 1]), ([0, 0, 0], [1, 1, 1, 1]), (np.zeros((3, 3)), [1, 1, 1])):
        with pytest.raises(ValueError, match="exactly 3"):
            position_trajectory(p0, pf, t)
    with pytest.raises(ValueError, match="exactly 3"):
        position_trajectory([0, 0, 0], [1, 1, 1], t, v0=[1, 2])
    with pytest.raises(ValueError, match="exactly 3"):
        position_trajectory([0, 0, 0], [1, 1, 1], t, af=0.0)


# --------------------------------------------------------------------------- result classes


def test_joint_trajectory_copies_and_converts():
    t = np.array([0, 1, 2])
    q = np.array([[0], [1], [2]])
    traj = JointTrajectory(t, q, np.zeros((3, 1)), np.zeros((3, 1)), "Linear")
    assert traj.q.dtype == np.float64 and traj.t.dtype == np.float64
    q[0, 0] = 99
    t[0] = -5
    assert traj.q[0, 0] == 0.0 and traj.t[0] == 0.0
    assert traj.method == "linear"
    assert (traj.samples, traj.dof, traj.duration) == (3, 1, 2.0)
    assert isinstance(traj.duration, float)
    traj.method = "cubic"  # mutable dataclass
    assert traj.method == "cubic"


def test_joint_trajectory_validates():
    t = [0.0, 1.0]
    good = np.zeros((2, 2))
    with pytest.raises(ValueError, match="identical shapes"):
        JointTrajectory(t, good, np.zeros((2, 3)), good, "cubic")
    with pytest.raises(ValueError, match="identical shapes"):
        JointTrajectory(t, good, good, np.zeros((2, 1)), "cubic")
    with pytest.raises(ValueError, match="one row per time sample"):
        JointTrajectory(t, np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2)), "cubic")
    with pytest.raises(ValueError, match="1 DOF"):
        JointTrajectory(t, np.zeros((2, 0)), np.zeros((2, 0)), np.zeros((2, 0)), "cubic")
    with pytest.raises(ValueError, match="shape"):
        JointTrajectory(t, np.zeros(2), np.zeros(2), np.zeros(2), "cubic")
    with pytest.raises(ValueError, match="'linear', 'cubic', or 'quintic'"):
        JointTrajectory(t, good, good, good, "spline")
    with pytest.raises(ValueError, match="strictly increasing"):
        JointTrajectory([1.0, 0.0], good, good, good, "cubic")


def test_position_trajectory_validates_and_copies():
    t = [0.0, 0.5, 1.0]
    good = np.zeros((3, 3))
    for bad in (np.zeros((2, 3)), np.zeros((3, 2)), np.zeros(3)):
        with pytest.raises(ValueError, match=r"shape \(len\(t\), 3\)"):
            PositionTrajectory(t, bad, good, good, "quintic")
        with pytest.raises(ValueError, match=r"shape \(len\(t\), 3\)"):
            PositionTrajectory(t, good, good, bad, "quintic")
    p = np.arange(9).reshape(3, 3)
    traj = PositionTrajectory(t, p, good, good, "QUINTIC")
    p[:] = 0
    assert traj.p[2, 2] == 8.0 and traj.p.dtype == np.float64
    assert (traj.samples, traj.duration, traj.method) == (3, 1.0, "quintic")


def test_reprs_are_exact():
    t = np.linspace(0.0, 2.5, 6)
    assert (
        repr(joint_trajectory([0, 0, 0], [1, 1, 1], t, method="Cubic"))
        == "JointTrajectory(samples=6, dof=3, duration=2.5, method='cubic')"
    )
    assert (
        repr(joint_trajectory(0, 1, [1, 3]))
        == "JointTrajectory(samples=2, dof=1, duration=2.0, method='quintic')"
    )
    assert (
        repr(position_trajectory([0, 0, 0], [1, 1, 1], t, method="linear"))
        == "PositionTrajectory(samples=6, duration=2.5, method='linear')"
    )
    assert (
        repr(pose_trajectory(np.eye(4), np.eye(4), t))
        == "PoseTrajectory(samples=6, duration=2.5, method='quintic')"
    )


# --------------------------------------------------------------------------- pose trajectories


def rotation_angles_from_start(traj):
    """Angle of ``R0ᵀ R(t)`` at every sample (SciPy)."""
    relative = np.einsum("ji,njk->nik", traj.R[0], traj.R)
    return np.linalg.norm(Rotation.from_matrix(relative).as_rotvec(), axis=1)


@pytest.mark.parametrize("method", METHODS)
def test_pose_endpoints_orthonormality_and_position(method):
    rng = np.random.default_rng(RNG_SEED)
    T0, Tf = random_transform(rng), random_transform(rng)
    t = np.linspace(0.25, 2.25, 41)
    traj = pose_trajectory(T0, Tf, t, method=method)
    assert isinstance(traj, PoseTrajectory)
    poses = traj.poses
    assert poses.shape == (41, 4, 4)
    np.testing.assert_allclose(poses[0], T0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(poses[-1], Tf, rtol=0, atol=1e-12)
    np.testing.assert_allclose(poses[:, 3], np.tile([0, 0, 0, 1.0], (41, 1)), rtol=0, atol=0)
    gram = np.einsum("nji,njk->nik", traj.R, traj.R)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(3), gram.shape), rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(traj.R), 1.0, rtol=0, atol=1e-12)
    cart = position_trajectory(T0[:3, 3], Tf[:3, 3], t, method=method)
    np.testing.assert_array_equal(traj.p, cart.p)
    np.testing.assert_array_equal(traj.v, cart.v)
    np.testing.assert_array_equal(traj.a, cart.a)
    assert traj.samples == 41 and traj.duration == 2.0 and traj.method == method
    for name in ("p", "v", "a", "omega", "alpha"):
        assert getattr(traj, name).shape == (41, 3)
    assert traj.R.shape == (41, 3, 3)


@pytest.mark.parametrize("method", METHODS)
def test_pose_rotation_angle_follows_time_scaling(method):
    rng = np.random.default_rng(RNG_SEED + 1)
    T0, Tf = random_transform(rng), random_transform(rng, angle=2.4)
    t = np.linspace(0.0, 1.0, 51)
    traj = pose_trajectory(T0, Tf, t, method=method)
    angles = rotation_angles_from_start(traj)
    total = np.linalg.norm(Rotation.from_matrix(T0[:3, :3].T @ Tf[:3, :3]).as_rotvec())
    s = joint_trajectory(0.0, 1.0, t, method=method).q[:, 0]
    np.testing.assert_allclose(angles, s * total, rtol=0, atol=1e-10)
    assert np.all(np.diff(angles) > 0)
    # The axis of R0ᵀ R(t) is fixed: the shortest rotation, no detour.
    axes = Rotation.from_matrix(np.einsum("ji,njk->nik", T0[:3, :3], traj.R[1:])).as_rotvec()
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    np.testing.assert_allclose(axes, np.tile(axes[-1], (50, 1)), rtol=0, atol=1e-10)


@pytest.mark.parametrize("method", METHODS)
def test_pose_angular_velocity_equals_finite_differences(method):
    rng = np.random.default_rng(RNG_SEED + 2)
    T0, Tf = random_transform(rng), random_transform(rng)
    t = np.linspace(0.0, 1.5, 1501)
    traj = pose_trajectory(T0, Tf, t, method=method)
    dR = central_difference(traj.R, t)
    omega_fd = vee(dR @ np.swapaxes(traj.R[1:-1], -1, -2))
    np.testing.assert_allclose(omega_fd, traj.omega[1:-1], rtol=0, atol=1e-5)
    alpha_fd = central_difference(traj.omega, t)
    # O(h²) truncation with the quintic's jerk: about 2e-5 here.
    np.testing.assert_allclose(alpha_fd, traj.alpha[1:-1], rtol=0, atol=1e-4)
    if method != "linear":  # at rest at both ends
        np.testing.assert_allclose(traj.omega[[0, -1]], 0.0, rtol=0, atol=1e-12)
    if method == "quintic":
        np.testing.assert_allclose(traj.alpha[[0, -1]], 0.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("angle", [np.pi, np.pi - 1e-7, np.pi - 1e-3])
def test_pose_half_turn(angle):
    rng = np.random.default_rng(RNG_SEED + 3)
    T0, Tf = random_transform(rng), random_transform(rng)
    Tf[:3, :3] = T0[:3, :3] @ Rotation.from_rotvec(angle * np.array([0.0, 0.6, 0.8])).as_matrix()
    t = np.linspace(0.0, 2.0, 21)
    traj = pose_trajectory(T0, Tf, t)
    np.testing.assert_allclose(traj.poses[0], T0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(traj.poses[-1], Tf, rtol=0, atol=1e-12)
    angles = rotation_angles_from_start(traj)
    s = joint_trajectory(0.0, 1.0, t).q[:, 0]
    np.testing.assert_allclose(angles, s * angle, rtol=0, atol=1e-6)
    assert np.all(np.diff(angles) > 0)
    peak = np.max(np.linalg.norm(traj.omega, axis=1))
    np.testing.assert_allclose(peak, angle * 15 / 8 / 2.0, rtol=1e-12)  # max s' = 15/(8T)


def test_pose_without_rotation_or_translation():
    t = np.linspace(0, 1, 5)
    traj = pose_trajectory(np.eye(4), np.eye(4), t)
    np.testing.assert_array_equal(traj.poses, np.broadcast_to(np.eye(4), (5, 4, 4)))
    np.testing.assert_array_equal(traj.omega, np.zeros((5, 3)))


def test_pose_accepts_lists_and_sympy_matrices():
    rng = np.random.default_rng(RNG_SEED + 4)
    T0, Tf = random_transform(rng), random_transform(rng)
    t = np.linspace(0, 1, 6)
    reference = pose_trajectory(T0, Tf, t)
    from_lists = pose_trajectory(T0.tolist(), Tf.tolist(), list(t))
    from_sympy = pose_trajectory(sympy.Matrix(T0), sympy.Matrix(Tf), t, method="QUINTIC")
    for traj in (from_lists, from_sympy):
        np.testing.assert_array_equal(traj.poses, reference.poses)
    exact = sympy.Matrix(
        [[0, -1, 0, 1], [1, 0, 0, sympy.Rational(1, 2)], [0, 0, 1, 0], [0, 0, 0, 1]]
    )
    traj = pose_trajectory(sympy.eye(4), exact, t)
    np.testing.assert_allclose(traj.poses[-1], np.array(exact, dtype=float), rtol=0, atol=1e-12)


def test_pose_input_validation():
    t = [0.0, 1.0]
    good = np.eye(4)
    with pytest.raises(ValueError, match="shape"):
        pose_trajectory(np.eye(3), good, t)
    with pytest.raises(ValueError, match="shape"):
        pose_trajectory(good, np.eye(4)[:3], t)
    nan = np.eye(4)
    nan[0, 3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        pose_trajectory(good, nan, t)
    reflection = np.diag([1.0, 1.0, -1.0, 1.0])
    scaled = np.diag([2.0, 1.0, 1.0, 1.0])
    sheared = np.eye(4)
    sheared[0, 1] = 0.1
    bottom = np.eye(4)
    bottom[3] = [0.0, 0.0, 1.0, 1.0]
    for name, bad in (("T0", reflection), ("Tf", scaled), ("Tf", sheared), ("T0", bottom)):
        args = (bad, good) if name == "T0" else (good, bad)
        with pytest.raises(ValueError, match="homogeneous") as info:
            pose_trajectory(*args, t)
        assert name in str(info.value)
    with pytest.raises(TypeError, match="T0"):
        pose_trajectory(sympy.eye(4) * sympy.Symbol("x"), good, t)


def test_pose_trajectory_class_validates():
    t = [0.0, 1.0]
    vectors = np.zeros((2, 3))
    rotations = np.broadcast_to(np.eye(3), (2, 3, 3))
    traj = PoseTrajectory(t, vectors, vectors, vectors, rotations, vectors, vectors, "Cubic")
    assert traj.method == "cubic" and traj.R.flags.writeable
    with pytest.raises(ValueError, match=r"shape \(len\(t\), 3, 3\)"):
        PoseTrajectory(t, vectors, vectors, vectors, np.eye(3), vectors, vectors, "cubic")
    with pytest.raises(ValueError, match=r"shape \(len\(t\), 3\)"):
        PoseTrajectory(t, vectors, vectors, vectors, rotations, np.zeros((2, 2)), vectors, "cubic")
    with pytest.raises(ValueError, match="rotation"):
        PoseTrajectory(t, vectors, vectors, vectors, 2 * rotations, vectors, vectors, "cubic")


def test_errors_are_moro_errors_of_the_old_classes():
    from moro.errors import InvalidTypeError, InvalidValueError

    with pytest.raises(InvalidValueError, match="rectangular") as error:  # ragged: a ValueError
        joint_trajectory([[0, 1], [2]], [0, 1], [0, 1])
    assert error.value.argument == "q0"
    with pytest.raises(InvalidTypeError) as error:  # complex values: a TypeError, as before
        joint_trajectory([0, 1j], [0, 1], [0, 1])
    assert error.value.argument == "q0"
    with pytest.raises(InvalidValueError) as error:
        pose_trajectory(np.diag([1.0, 1.0, -1.0, 1.0]), np.eye(4), [0, 1])
    assert error.value.argument == "T0"
