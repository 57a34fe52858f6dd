"""Every Pinocchio call of the numeric robot: poses, Jacobians and dynamics of one configuration.

Arguments are float64 arrays already checked by the caller: ``q``, ``qd``, ``qdd``, ``tau`` of
shape ``(dof,)`` (batches ``(N, dof)`` only where a method says so), rad or m. Poses are 4x4 in
the world frame; Jacobians are ``(6, dof)`` with rows ``[vx, vy, vz, wx, wy, wz]`` in world axes
for the origin of the frame (Pinocchio's ``LOCAL_WORLD_ALIGNED``). Results are fresh arrays, never
views of Pinocchio's ``data``. A Pinocchio exception becomes :class:`~moro.errors.EngineError`.
"""

from __future__ import annotations

import os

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


class PinocchioEngine:
    """The Pinocchio ``model``, one ``data`` and the frame ids of a chain, with their calls.

    ``tool_pose(q)``, ``tool_position(q)``, ``tool_jacobian(q)``, ``rnea(q, qd, qdd)`` and
    ``aba(q, qd, tau)`` are functions of :mod:`moro.adapters.pinocchio.calls` bound to this
    engine (the hot paths); the other calls are methods. Single-configuration calls share
    ``data``: one engine serves one thread at a time.
    """

    def __init__(self, chain: Chain) -> None:
        self.model, self.frame_ids = build_model(chain)
        model, data = self.model, self.model.createData()
        self.data = data
        self.dof = chain.dof
        self.tool_id = self.frame_ids[chain.tool_frame]
        self._local_axes = [np.asarray(joint.axis, dtype=float) for joint in chain.joints]
        self._pool = None
        self._forward, self._placement = pin.forwardKinematics, pin.updateFramePlacement
        frames = self.frame_ids.values()
        self._poses = {frame: pose_function(model, data, frame) for frame in frames}
        dof = self.dof
        self._jacobians = {frame: jacobian_function(model, data, frame, dof) for frame in frames}
        self.tool_pose = self._poses[self.tool_id]
        self.tool_jacobian = self._jacobians[self.tool_id]
        self.tool_position = position_function(model, data, self.tool_id)
        self.rnea = rnea_function(model, data)
        self.aba = aba_function(model, data)

    # ------------------------------------------------------------------ kinematics
    def frame_pose(self, q: np.ndarray, frame_id: int) -> np.ndarray:
        """World pose of the frame ``frame_id`` (from :attr:`frame_ids`), ``(4, 4)``."""
        return self._poses[frame_id](q)

    def tool_position_distances(self, qs: np.ndarray, target: np.ndarray) -> np.ndarray:
        """``||target - p(q)||`` of the tool origin for every row of ``qs`` ``(N, dof)``, (m)."""
        model, data, frame = self.model, self.data, self.tool_id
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
            self._forward(self.model, self.data, q)
        except ENGINE_ERRORS as error:
            raise engine_error("forwardKinematics", q, error) from error
        placement = self.data.oMi[i]
        return placement.rotation @ self._local_axes[i - 1], placement.translation

    def tool_pose_error(self) -> PoseErrorKernel:
        """A new pose-error kernel of the tool frame (pose IK), sharing this engine's ``data``."""
        return PoseErrorKernel(self.model, self.data, self.tool_id)

    def jacobian(self, q: np.ndarray, frame_id: int) -> np.ndarray:
        """Geometric Jacobian of the origin of frame ``frame_id``, world axes, ``(6, dof)``."""
        return self._jacobians[frame_id](q)

    # ------------------------------------------------------------------ dynamics
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia matrix ``M(q)`` (CRBA), symmetric, ``(dof, dof)``."""
        try:
            M = pin.crba(self.model, self.data, q).reshape(self.dof, self.dof)
        except ENGINE_ERRORS as error:
            raise engine_error("crba", q, error) from error
        return np.triu(M) + np.triu(M, 1).T

    def coriolis_matrix(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Coriolis matrix ``C(q, qd)`` (``C qd`` the velocity-product torques), ``(dof, dof)``."""
        try:
            C = pin.computeCoriolisMatrix(self.model, self.data, q, qd)
        except ENGINE_ERRORS as error:
            raise engine_error("computeCoriolisMatrix", q, error) from error
        return np.array(C).reshape(self.dof, self.dof)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Generalized gravity torques ``g(q)``, ``(dof,)``."""
        try:
            return np.array(pin.computeGeneralizedGravity(self.model, self.data, q))
        except ENGINE_ERRORS as error:
            raise engine_error("computeGeneralizedGravity", q, error) from error

    def nle(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Nonlinear effects ``C(q, qd) qd + g(q)``, ``(dof,)``."""
        try:
            return np.array(pin.nonLinearEffects(self.model, self.data, q, qd))
        except ENGINE_ERRORS as error:
            raise engine_error("nonLinearEffects", q, error) from error

    def rnea_in_parallel(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """:meth:`rnea` for every row of ``(N, dof)`` states, ``(N, dof)``.

        Pinocchio's ``rneaInParallel`` over a ``ModelPool`` of up to 8 threads (kept for the next
        batch); worth it from some 64 rows on.
        """
        threads = max(1, min(os.cpu_count() or 1, 8))
        try:
            if self._pool is None or self._pool.size() != threads:
                self._pool = pin.ModelPool(self.model, threads)
            tau = np.empty((self.dof, q.shape[0]), order="F")
            pin.rneaInParallel(
                threads,
                self._pool,
                np.asfortranarray(q.T),
                np.asfortranarray(qd.T),
                np.asfortranarray(qdd.T),
                tau,
            )
        except ENGINE_ERRORS as error:
            raise engine_error("rneaInParallel", q, error) from error
        return tau.T.copy()
