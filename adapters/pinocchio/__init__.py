"""The Pinocchio adapter: the one place moro builds Pinocchio models and calls Pinocchio.

:func:`build_model` turns a :class:`~moro.chain.Chain` into a ``pinocchio.Model``;
:class:`PinocchioEngine` holds the model and frame ids, a Pinocchio data per calling thread,
and makes the kinematics and dynamics calls of the numeric robot (safe from many threads);
:class:`PoseErrorKernel` and :func:`rotation_log` are the kernels of pose inverse kinematics.
Arrays in, arrays out; Pinocchio's exceptions become moro errors.
"""

from .engine import PinocchioEngine
from .model import build_model
from .pose_error import PoseErrorKernel, rotation_log

__all__ = ["PinocchioEngine", "PoseErrorKernel", "build_model", "rotation_log"]
