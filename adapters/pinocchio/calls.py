"""The per-call Pinocchio functions of the hot paths, as closures over model, data and frame.

Each factory returns a plain function of NumPy arrays whose Pinocchio objects are closure
locals: calling it costs one Python frame and no attribute look-up, which keeps the numeric
robot's single-configuration calls as fast as inline Pinocchio calls. Conventions are those of
:mod:`moro.adapters.pinocchio.engine`; Pinocchio's exceptions become
:class:`~moro.errors.EngineError`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from moro.errors import EngineError

from .model import ENGINE_ERRORS


def engine_error(call: str, value: object, error: Exception) -> EngineError:
    """The :class:`~moro.errors.EngineError` for Pinocchio's ``call`` refusing ``value``."""
    return EngineError(
        "q", value, "a configuration Pinocchio accepts", f"Pinocchio's {call} failed: {error}"
    )


def pose_function(
    model: pin.Model, data: pin.Data, frame_id: int
) -> Callable[[np.ndarray], np.ndarray]:
    """``pose(q)``: world pose of frame ``frame_id``, ``(4, 4)``."""
    forward, placement = pin.forwardKinematics, pin.updateFramePlacement

    def pose(q: np.ndarray) -> np.ndarray:
        try:
            forward(model, data, q)
            return placement(model, data, frame_id).homogeneous
        except ENGINE_ERRORS as error:
            raise engine_error("forwardKinematics", q, error) from error

    return pose


def position_function(
    model: pin.Model, data: pin.Data, frame_id: int
) -> Callable[[np.ndarray], np.ndarray]:
    """``position(q)``: world position of the origin of frame ``frame_id``, ``(3,)`` (m)."""
    forward, placement = pin.forwardKinematics, pin.updateFramePlacement

    def position(q: np.ndarray) -> np.ndarray:
        try:
            forward(model, data, q)
            return placement(model, data, frame_id).translation
        except ENGINE_ERRORS as error:
            raise engine_error("forwardKinematics", q, error) from error

    return position


def jacobian_function(
    model: pin.Model, data: pin.Data, frame_id: int, dof: int
) -> Callable[[np.ndarray], np.ndarray]:
    """``jacobian(q)``: geometric Jacobian of the origin of frame ``frame_id``, world axes
    (``LOCAL_WORLD_ALIGNED``), ``(6, dof)``."""
    frame_jacobian, world_aligned = pin.computeFrameJacobian, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def jacobian(q: np.ndarray) -> np.ndarray:
        try:
            return frame_jacobian(model, data, q, frame_id, world_aligned)
        except ENGINE_ERRORS as error:
            raise engine_error("computeFrameJacobian", q, error) from error

    def column(q: np.ndarray) -> np.ndarray:
        return jacobian(q).reshape(6, 1)  # eigenpy returns (6,) for a single column

    return jacobian if dof > 1 else column


def rnea_function(
    model: pin.Model, data: pin.Data
) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """``rnea(q, qd, qdd)``: ``tau = M(q) qdd + C(q, qd) qd + g(q)``, a fresh ``(dof,)``."""
    rnea_ = pin.rnea

    def rnea(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        try:
            return rnea_(model, data, q, qd, qdd).copy()
        except ENGINE_ERRORS as error:
            raise engine_error("rnea", q, error) from error

    return rnea


def aba_function(
    model: pin.Model, data: pin.Data
) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """``aba(q, qd, tau)``: ``qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))``, a fresh ``(dof,)``."""
    aba_ = pin.aba

    def aba(q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        try:
            return aba_(model, data, q, qd, tau).copy()
        except ENGINE_ERRORS as error:
            raise engine_error("aba", q, error) from error

    return aba
