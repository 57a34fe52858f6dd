"""Every Pinocchio call of the numeric robot: poses, Jacobians and dynamics of one configuration.

Arguments are float64 arrays already checked by the caller: ``q``, ``qd``, ``qdd``, ``tau`` of
shape ``(dof,)`` (batches ``(N, dof)`` only where a method says so), rad or m. Poses are 4x4 in
the world frame; Jacobians are ``(6, dof)`` with rows ``[vx, vy, vz, wx, wy, wz]`` in world axes
for the origin of the frame (Pinocchio's ``LOCAL_WORLD_ALIGNED``). Results are fresh arrays, never
views of Pinocchio's ``data``. A Pinocchio exception becomes :class:`~moro.errors.EngineError`.
"""

from __future__ import annotations

import functools
import os
import threading

import numpy as np
import pinocchio as pin

from moro.chain import Chain

from .calls import (
    aba_function,
    engine_error,
    jacobian_function,
    pose_function,
    position_function,
    rnea_function,
)
from .model import ENGINE_ERRORS, build_model
from .pose_error import PoseErrorKernel

CHUNK_ROWS = 8192  # rows per rneaInParallel call: a working set independent of the batch


class ThreadCalls:
    """One thread's Pinocchio ``data`` and the hot-call closures over it.

    ``tool_pose``, ``tool_position``, ``tool_jacobian``, ``rnea``, ``aba`` and the per-frame
    ``poses``/``jacobians`` are the functions of :mod:`moro.adapters.pinocchio.calls` bound to
    this ``data``; a :class:`PinocchioEngine` gives every thread its own instance.
    """

    def __init__(self, model: pin.Model, frame_ids: dict[str, int], tool_id: int, dof: int):
        self.data = data = model.createData()
        frames = frame_ids.values()
        self.poses = {frame: pose_function(model, data, frame) for frame in frames}
        self.jacobians = {frame: jacobian_function(model, data, frame, dof) for frame in frames}
        self.tool_pose = self.poses[tool_id]
        self.tool_jacobian = self.jacobians[tool_id]
        self.tool_position = position_function(model, data, tool_id)
        self.rnea = rnea_function(model, data)
        self.aba = aba_function(model, data)
        # C-level partials for the checked single-configuration paths (no Python frame): they
        # return Pinocchio's own data.tau / data.ddq, which the next call overwrites: copy them.
        self.rnea_in_data = functools.partial(pin.rnea, model, data)
        self.aba_in_data = functools.partial(pin.aba, model, data)


class PinocchioEngine:
    """The Pinocchio ``model`` and frame ids of a chain, with their calls; safe for threads.

    ``model`` is shared (Pinocchio only reads it); every thread calls through its own ``data``
    (:class:`ThreadCalls` in :attr:`calls`, made on the thread's first call), so any number of
    threads may call one engine at once. :attr:`data` is the calling thread's data.
    ``tool_pose(q)``, ``tool_position(q)``, ``tool_jacobian(q)``, ``rnea(q, qd, qdd)`` and
    ``aba(q, qd, tau)`` go through ``calls`` (hot paths may use ``calls.tool_pose`` directly).
    The ``ModelPool`` of :meth:`rnea_in_parallel` is shared under a lock.
    """

    def __init__(self, chain: Chain) -> None:
        self.model, self.frame_ids = build_model(chain)
        self.dof = chain.dof
        self.tool_id = self.frame_ids[chain.tool_frame]
        self._local_axes = [np.asarray(joint.axis, dtype=float) for joint in chain.joints]
        self._pool = None
        self._pool_lock = threading.Lock()
        self._forward, self._placement = pin.forwardKinematics, pin.updateFramePlacement
        # The thread that builds the engine calls through owner_calls (one integer comparison);
        # every other thread gets its own ThreadCalls on its first call, kept in a thread-local.
        self.owner_thread = threading.get_ident()
        self.owner_calls = self._new_calls()
        self._per_thread = threading.local()

    def _new_calls(self) -> ThreadCalls:
        return ThreadCalls(self.model, self.frame_ids, self.tool_id, self.dof)

    @property
    def calls(self) -> ThreadCalls:
        """The calling thread's :class:`ThreadCalls` (made on the thread's first call)."""
        if threading.get_ident() == self.owner_thread:
            return self.owner_calls
        calls = getattr(self._per_thread, "calls", None)
        if calls is None:
            calls = self._per_thread.calls = self._new_calls()
        return calls

    @property
    def data(self) -> pin.Data:
        """The Pinocchio data of the calling thread (each thread has its own)."""
        return self.calls.data

    def tool_pose(self, q: np.ndarray) -> np.ndarray:
        """World pose of the tool, ``(4, 4)``."""
        return self.calls.tool_pose(q)

    def tool_position(self, q: np.ndarray) -> np.ndarray:
        """World position of the tool origin, ``(3,)`` (m)."""
        return self.calls.tool_position(q)

    def tool_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Geometric Jacobian of the tool origin, world axes, ``(6, dof)``."""
        return self.calls.tool_jacobian(q)

    def rnea(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Inverse dynamics ``tau = M(q) qdd + C(q, qd) qd + g(q)``, ``(dof,)``."""
        return self.calls.rnea(q, qd, qdd)

    def aba(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Forward dynamics ``qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))``, ``(dof,)``."""
        return self.calls.aba(q, qd, tau)

    # ------------------------------------------------------------------ kinematics
    def frame_pose(self, q: np.ndarray, frame_id: int) -> np.ndarray:
        """World pose of the frame ``frame_id`` (from :attr:`frame_ids`), ``(4, 4)``."""
        return self.calls.poses[frame_id](q)

    def tool_position_distances(self, qs: np.ndarray, target: np.ndarray) -> np.ndarray:
        """``||target - p(q)||`` of the tool origin for every row of ``qs`` ``(N, dof)``, (m)."""
        model, data, frame = self.model, self.calls.data, self.tool_id
        forward, placement = self._forward, self._placement
        positions = np.empty((len(qs), 3))
        try:
            for k, q in enumerate(qs):
                forward(model, data, q)
                positions[k] = placement(model, data, frame).translation
        except ENGINE_ERRORS as error:
            raise engine_error("forwardKinematics", qs, error) from error
        positions -= target
        return np.sqrt((positions * positions).sum(axis=1))

    def joint_axis_and_origin(self, q: np.ndarray, i: int) -> tuple[np.ndarray, np.ndarray]:
        """World unit axis and origin of joint ``i`` (1-based) at ``q``."""
        try:
            data = self.calls.data
            self._forward(self.model, data, q)
        except ENGINE_ERRORS as error:
            raise engine_error("forwardKinematics", q, error) from error
        placement = data.oMi[i]
        return placement.rotation @ self._local_axes[i - 1], placement.translation

    def tool_pose_error(self) -> PoseErrorKernel:
        """A new pose-error kernel of the tool frame (pose IK) on the calling thread's ``data``:
        use it in that thread only."""
        return PoseErrorKernel(self.model, self.calls.data, self.tool_id)

    def jacobian(self, q: np.ndarray, frame_id: int) -> np.ndarray:
        """Geometric Jacobian of the origin of frame ``frame_id``, world axes, ``(6, dof)``."""
        return self.calls.jacobians[frame_id](q)

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia matrix ``M(q)`` (CRBA), symmetric, ``(dof, dof)``."""
        try:
            M = pin.crba(self.model, self.calls.data, q).reshape(self.dof, self.dof)
        except ENGINE_ERRORS as error:
            raise engine_error("crba", q, error) from error
        return np.triu(M) + np.triu(M, 1).T

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Coriolis matrix ``C(q, qd)`` (``C qd`` the velocity-product torques), ``(dof, dof)``."""
        try:
            C = pin.computeCoriolisMatrix(self.model, self.calls.data, q, qd)
        except ENGINE_ERRORS as error:
            raise engine_error("computeCoriolisMatrix", q, error) from error
        return np.array(C).reshape(self.dof, self.dof)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Generalized gravity torques ``g(q)``, ``(dof,)``."""
        try:
            return np.array(pin.computeGeneralizedGravity(self.model, self.calls.data, q))
        except ENGINE_ERRORS as error:
            raise engine_error("computeGeneralizedGravity", q, error) from error

    def torque_regressor(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Pinocchio's joint torque regressor ``Y``, ``(dof, 10 dof)``: the rigid-body RNEA is
        ``Y π`` with each body's ``dynamicParameters`` about its joint frame (no armature)."""
        try:
            Y = pin.computeJointTorqueRegressor(self.model, self.calls.data, q, qd, qdd)
        except ENGINE_ERRORS as error:
            raise engine_error("computeJointTorqueRegressor", q, error) from error
        return np.array(Y).reshape(self.dof, 10 * self.dof)

    def nle(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Nonlinear effects ``C(q, qd) qd + g(q)``, ``(dof,)``."""
        try:
            return np.array(pin.nonLinearEffects(self.model, self.calls.data, q, qd))
        except ENGINE_ERRORS as error:
            raise engine_error("nonLinearEffects", q, error) from error

    def rnea_in_parallel(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, out: np.ndarray | None = None
    ) -> np.ndarray:
        """:meth:`rnea` for every row of ``(N, dof)`` states, into ``out`` (``(N, dof)``, C order,
        made when ``None``), which is returned.

        Pinocchio's ``rneaInParallel`` over a ``ModelPool`` of up to 8 threads (kept for the next
        batch, used under a lock); worth it from some 64 rows on. Rows go by chunks of
        :data:`CHUNK_ROWS`: the transposed chunks of C-ordered states and of ``out`` are the
        Fortran-ordered matrices Pinocchio takes, so nothing batch-sized is copied.
        """
        n = q.shape[0]
        out = np.empty((n, self.dof)) if out is None else out
        threads = max(1, min(os.cpu_count() or 1, 8))
        with self._pool_lock:
            try:
                if self._pool is None or self._pool.size() != threads:
                    self._pool = pin.ModelPool(self.model, threads)
                for start in range(0, n, CHUNK_ROWS):
                    rows = slice(start, start + CHUNK_ROWS)
                    tau = out[rows].T
                    pin.rneaInParallel(
                        threads,
                        self._pool,
                        *(np.asfortranarray(x[rows].T) for x in (q, qd, qdd)),
                        tau,
                    )
            except ENGINE_ERRORS as error:
                raise engine_error("rneaInParallel", q, error) from error
        return out
