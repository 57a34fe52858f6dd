"""The Pinocchio kernels of pose inverse kinematics: the pose error of a frame and its Jacobian.

With ``E = T(q)^-1 T_target`` (``T`` the world pose of the frame), the residual is
``[E.translation; log3(E.rotation)]`` (m, rad, in the axes of the frame at ``q``) and its
Jacobian is the frame's ``LOCAL`` (body) Jacobian, ``(6, dof)``.
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin

from moro.errors import EngineError

from .model import ENGINE_ERRORS


def rotation_log(rotation: np.ndarray) -> np.ndarray:
    """The rotation vector ``log(R)`` of a 3x3 rotation matrix (axis times angle, rad), ``(3,)``."""
    try:
        return pin.log3(np.asarray(rotation, dtype=float))
    except ENGINE_ERRORS as error:
        raise EngineError(
            "rotation", rotation, "a 3x3 rotation matrix", f"Pinocchio's log3 failed: {error}"
        ) from error


class PoseErrorKernel:
    """The pose error of frame ``frame_id`` of ``model``/``data`` against a target pose.

    ``retarget(T_target)`` aims it at a 4x4 world pose; ``residual(q)`` is the 6-vector above
    (it also computes the joint Jacobians at ``q``); ``local_jacobian()`` is the LOCAL Jacobian
    at the ``q`` of the last ``residual`` (a C-level partial: no Python frame on the hot path).
    A kernel works on the ``data`` it was given (the making thread's): use it in that thread.
    """

    def __init__(self, model: pin.Model, data: pin.Data, frame_id: int) -> None:
        self._model, self._data, self._frame = model, data, frame_id
        self._joint_jacobians, self._placement = pin.computeJointJacobians, pin.updateFramePlacement
        self._se3, self._log3, self._empty = pin.SE3, pin.log3, np.empty
        self._target = pin.SE3.Identity()
        self.local_jacobian = functools.partial(
            pin.getFrameJacobian, model, data, frame_id, pin.ReferenceFrame.LOCAL
        )

    def retarget(self, target: np.ndarray) -> None:
        """Aim at the 4x4 world pose ``target``."""
        try:
            self._target = self._se3(target)
        except ENGINE_ERRORS as error:
            raise EngineError(
                "target", target, "a 4x4 rigid transform", f"Pinocchio refused the target: {error}"
            ) from error

    def residual(self, q: np.ndarray) -> np.ndarray:
        """``[E.translation; log3(E.rotation)]`` with ``E = T(q)^-1 T_target``, ``(6,)``."""
        try:
            self._joint_jacobians(self._model, self._data, q)
            error_pose = self._placement(self._model, self._data, self._frame).actInv(self._target)
            residual = self._empty(6)
            residual[:3] = error_pose.translation
            residual[3:] = self._log3(error_pose.rotation)
            return residual
        except ENGINE_ERRORS as error:
            raise EngineError(
                "q", q, "a configuration Pinocchio accepts", f"Pinocchio's pose error: {error}"
            ) from error
