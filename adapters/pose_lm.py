"""The compiled Levenberg-Marquardt attempt of pose inverse kinematics (``pose_lm.c``).

:func:`pose_lm_kernel` loads the C function ``moro_pose_lm`` of ``pose_lm.c`` (package data
next to this module; its comments state the layout of every array) through
:mod:`moro.adapters.compiled`, or gives ``None`` when no kernel can be had. Arrays are passed by
address (``__array_interface__``), which costs less than ``ndarray.ctypes``: every array must
be C-contiguous ``float64`` and must live until the call returns.
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable
from importlib import resources

from .compiled import load_function

__all__ = ["STATUS_NOT_FINITE_START", "WORK_OPTIONS", "address", "pose_lm_kernel"]

STATUS_NOT_FINITE_START = -1  # the kernel's code for a start with non-finite kinematics

WORK_OPTIONS = 16  # the options at the head of the work array (pose_lm.c OPT_*)

_ARGTYPES = (
    ctypes.c_void_p,  # chain
    ctypes.c_void_p,  # work: options, target, limits, q (in and out), out
    ctypes.c_int,  # dof
    ctypes.c_int,  # parent joint of the tool frame (1-based, 0: the world)
)


def pose_lm_kernel() -> Callable[..., int] | None:
    """``moro_pose_lm(chain, work, dof, parent) -> status`` (arrays by :func:`address`),
    compiled once per process; ``None`` when kernels are off (``MORO_COMPILE=0``, asked at
    each call) or fail."""
    return load_function(_source(), "moro_pose_lm", _ARGTYPES)


@functools.cache
def _source() -> str:
    return resources.files(__package__).joinpath("pose_lm.c").read_text(encoding="utf-8")


def address(array) -> int:
    """The address of a C-contiguous NumPy array's data."""
    return array.__array_interface__["data"][0]
