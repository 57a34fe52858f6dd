"""The compiled damped steps of the lockstep batch IK (``damped_steps.c``).

:func:`damped_steps_kernel` gives ``steps(J, e, damping2) -> step`` over the columns of
component-major arrays (the layout is in ``damped_steps.c``), compiled once through
:mod:`moro.adapters.compiled`, or ``None`` when no kernel can be had (no compiler,
``MORO_COMPILE=0``, a failed build): the caller keeps its NumPy path.
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable
from importlib import resources

import numpy as np

from .compiled import load_function

__all__ = ["damped_steps_kernel"]

_ARGTYPES = (
    ctypes.c_void_p,  # J (6, dof, m)
    ctypes.c_void_p,  # e (6, m)
    ctypes.c_void_p,  # damping2 (m,)
    ctypes.c_void_p,  # step (dof, m), out
    ctypes.c_int,  # dof
    ctypes.c_int,  # m
)


def damped_steps_kernel() -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None:
    """``steps(J, e, damping2)``: the ``(dof, m)`` damped steps of ``J`` ``(6, dof, m)``, ``e``
    ``(6, m)`` and ``damping2`` ``(m,)`` (float64 arrays); ``None`` without a kernel."""
    function = load_function(_source(), "moro_damped_steps", _ARGTYPES, restype=None)
    if function is None:
        return None

    def steps(J: np.ndarray, e: np.ndarray, damping2: np.ndarray) -> np.ndarray:
        J, e = np.ascontiguousarray(J, dtype=float), np.ascontiguousarray(e, dtype=float)
        damping2 = np.ascontiguousarray(damping2, dtype=float)
        rows, dof, m = J.shape
        if rows != 6 or e.shape != (6, m) or damping2.shape != (m,):
            raise ValueError(f"shapes {J.shape}, {e.shape}, {damping2.shape} do not match")
        step = np.empty((dof, m))
        function(_address(J), _address(e), _address(damping2), _address(step), dof, m)
        return step

    return steps


def _address(array: np.ndarray) -> int:
    return array.__array_interface__["data"][0]


@functools.cache
def _source() -> str:
    return resources.files(__package__).joinpath("damped_steps.c").read_text(encoding="utf-8")
