"""The Pinocchio adapter on its own: engine calls, exception translation, pose-error kernels.

Truth: the numeric robot's own world-frame results (checked against the symbolic model and a
Newton-Euler reference in ``test_numeric.py``) and the Lie-group identities
``J_local = diag(R^T, R^T) J_world_aligned`` and ``exp(log(R)) = R``.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from moro import robots
from moro.adapters.pinocchio import PinocchioEngine, build_model, rotation_log
from moro.chain import REVOLUTE, Chain, Frame, Inertial, Joint
from moro.errors import EngineError, InvalidValueError, MoroError


def _one_link_chain(inertia: np.ndarray) -> Chain:
    joint = Joint("j1", REVOLUTE, np.eye(4), inertial=Inertial(1.0, np.zeros(3), inertia))
    return Chain((joint,), (Frame("frame0", 0, np.eye(4)), Frame("tool", 1, np.eye(4))), "tool")


@pytest.fixture(scope="module")
def puma():
    return robots.puma560().numeric()


def test_engine_results_equal_the_numeric_robot(puma):
    engine = PinocchioEngine(puma.chain)
    q, qd, qdd = np.random.default_rng(1).uniform(-1, 1, (3, 6))
    np.testing.assert_allclose(engine.tool_pose(q), puma.fk(q), atol=1e-12)
    np.testing.assert_allclose(engine.tool_position(q), puma.fk(q)[:3, 3], atol=1e-12)
    np.testing.assert_allclose(engine.tool_jacobian(q), puma.jacobian(q), atol=1e-12)
    frame = engine.frame_ids["frame3"]
    np.testing.assert_allclose(engine.frame_pose(q, frame), puma.fk(q, frame=3), atol=1e-12)
    np.testing.assert_allclose(engine.jacobian(q, frame), puma.jacobian(q, frame=3), atol=1e-12)
    np.testing.assert_allclose(engine.rnea(q, qd, qdd), puma.rnea(q, qd, qdd), atol=1e-12)
    batch = np.tile(q, (70, 1))
    np.testing.assert_allclose(
        engine.rnea_in_parallel(batch, batch, batch), np.tile(engine.rnea(q, q, q), (70, 1))
    )


def test_engine_results_are_copies_of_pinocchio_data(puma):
    engine = PinocchioEngine(puma.chain)
    zeros, ones = np.zeros(6), np.ones(6)
    results = [engine.rnea(zeros, zeros, zeros), engine.gravity(zeros), engine.mass_matrix(zeros)]
    kept = [r.copy() for r in results]
    engine.rnea(ones, ones, ones), engine.gravity(ones), engine.mass_matrix(ones)
    for result, copy in zip(results, kept):
        np.testing.assert_array_equal(result, copy)


@pytest.mark.parametrize(
    "call",
    ["tool_pose", "tool_jacobian", "rnea", "aba", "mass_matrix", "gravity", "nle"],
)
def test_pinocchio_exceptions_become_engine_errors(puma, call):
    engine = PinocchioEngine(puma.chain)
    arity = {"rnea": 3, "aba": 3, "nle": 2}.get(call, 1)
    wrong_size = np.zeros(4)
    with pytest.raises(EngineError, match="Pinocchio") as info:
        getattr(engine, call)(*[wrong_size] * arity)
    assert isinstance(info.value, RuntimeError) and isinstance(info.value, MoroError)
    assert isinstance(info.value.__cause__, (RuntimeError, ValueError))
    assert info.value.argument == "q"


def test_an_inertia_pinocchio_refuses_names_the_link():
    lopsided = np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    with pytest.raises(InvalidValueError, match="joint j1") as info:
        build_model(_one_link_chain(lopsided))
    assert isinstance(info.value, ValueError)
    assert info.value.argument == "inertial of joint j1"


def test_pose_error_kernel_residual_and_local_jacobian(puma):
    engine = PinocchioEngine(puma.chain)
    rng = np.random.default_rng(2)
    q = rng.uniform(-1, 1, 6)
    kernel = engine.tool_pose_error()
    kernel.retarget(puma.fk(q))
    np.testing.assert_allclose(kernel.residual(q), np.zeros(6), atol=1e-12)
    R = puma.fk(q)[:3, :3]
    rotate = np.kron(np.eye(2), R.T)
    np.testing.assert_allclose(kernel.local_jacobian(), rotate @ puma.jacobian(q), atol=1e-12)
    # the residual is [translation; log3] of T(q)^-1 T_target
    target = puma.fk(rng.uniform(-1, 1, 6))
    kernel.retarget(target)
    error_pose = np.linalg.inv(puma.fk(q)) @ target
    expected = np.concatenate([error_pose[:3, 3], rotation_log(error_pose[:3, :3])])
    np.testing.assert_allclose(kernel.residual(q), expected, atol=1e-12)


def test_rotation_log_is_the_rotation_vector():
    vector = np.array([0.3, -0.2, 0.9])
    R = Rotation.from_rotvec(vector).as_matrix()
    np.testing.assert_allclose(rotation_log(R), vector, atol=1e-12)


def test_joint_axis_and_origin_are_world_axis_and_origin(puma):
    engine = PinocchioEngine(puma.chain)
    q = np.linspace(-0.5, 0.5, 6)
    for i in range(1, 7):
        axis, origin = engine.joint_axis_and_origin(q, i)
        frame = puma.fk(q, frame=i - 1)  # standard DH: joint i turns about z of frame {i-1}
        np.testing.assert_allclose(axis, frame[:3, 2], atol=1e-12)
        np.testing.assert_allclose(np.cross(origin - frame[:3, 3], axis), 0, atol=1e-12)


def test_every_thread_calls_through_its_own_data(puma):
    import threading

    engine = PinocchioEngine(puma.chain)
    q = np.full(6, 0.3)
    seen = []

    def call() -> None:
        seen.append((engine.data, engine.tool_pose(q), engine.tool_pose_error()._data))

    thread = threading.Thread(target=call)
    thread.start()
    thread.join()
    data, pose, kernel_data = seen[0]
    assert data is not engine.data and kernel_data is data
    assert engine.tool_pose_error()._data is engine.data
    np.testing.assert_array_equal(pose, engine.tool_pose(q))


def test_rnea_in_parallel_by_chunks_into_out_of_any_input_layout(puma):
    from moro.adapters.pinocchio.engine import CHUNK_ROWS

    engine = PinocchioEngine(puma.chain)
    rng = np.random.default_rng(2)
    n = CHUNK_ROWS + 3
    q, qd = rng.uniform(-1, 1, (2, n, 6))
    qdd = np.asfortranarray(rng.uniform(-1, 1, (n, 6)))  # not C-ordered
    out = np.empty((n, 6))
    assert engine.rnea_in_parallel(q, qd, qdd, out) is out
    for k in (0, CHUNK_ROWS - 1, CHUNK_ROWS, n - 1):
        np.testing.assert_allclose(out[k], engine.rnea(q[k], qd[k], qdd[k]), atol=1e-10)
    assert engine.rnea_in_parallel(q[:0], qd[:0], qdd[:0]).shape == (0, 6)
