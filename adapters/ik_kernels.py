"""The compiled kernels of inverse kinematics: C99 sources next to this module, compiled into
one library through :mod:`moro.adapters.compiled`.

- ``chain_kinematics.c``: forward kinematics, Jacobian and rotation log of a chain, the
  Cholesky solve and Python's float modulo (shared);
- ``pose_lm.c``: one Levenberg-Marquardt attempt of the single-target pose solve
  (:func:`pose_lm_kernel`);
- ``damped_steps.c``: the trial points (damped steps into the limits) of the lockstep batch
  solve (:func:`batch_trial_points_kernel`);
- ``batch_pose.c``: pose residuals and Jacobians of a batch (:func:`batch_pose_errors_kernel`).

Each function returns ``None`` when no kernel can be had (no compiler, ``MORO_COMPILE=0``,
asked at each call, or a failed build): the caller keeps its Python path. The C files state
their array layouts. Arrays are passed by address (``__array_interface__``, cheaper than
``ndarray.ctypes``): C-contiguous ``float64`` arrays that live until the call returns.
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable
from importlib import resources

import numpy as np

from .compiled import address, load_function

__all__ = [
    "STATUS_NOT_FINITE_START",
    "WORK_OPTIONS",
    "batch_pose_errors_kernel",
    "batch_trial_points_kernel",
    "pose_lm_kernel",
]

SOURCES = ("chain_kinematics.c", "pose_lm.c", "damped_steps.c", "batch_pose.c")  # in this order
STATUS_NOT_FINITE_START = -1  # pose_lm.c's code for a start with non-finite kinematics
WORK_OPTIONS = 16  # the options at the head of pose_lm.c's work array (OPT_*)

_POINTER, _INT = ctypes.c_void_p, ctypes.c_int


def pose_lm_kernel() -> Callable[..., int] | None:
    """``moro_pose_lm(chain, work, dof, parent) -> status`` (arrays by :func:`address`)."""
    return load_function(_source(), "moro_pose_lm", (_POINTER, _POINTER, _INT, _INT))


def batch_trial_points_kernel(limits: np.ndarray, dof: int) -> Callable[..., np.ndarray] | None:
    """``trial_points(J, e, lam, q, pending) -> q_trial`` of ``damped_steps.c`` for the joint
    ``limits`` (``(4 dof,)``: lower, upper, stops, revolute): ``J`` ``(6, dof, m)``, ``e``
    ``(6, m)``, ``lam`` ``(m,)``, ``q`` ``(m, dof)``, ``pending`` ``(m,)`` bools."""
    argtypes = (*(_POINTER,) * 7, _INT, _INT)
    function = load_function(_source(), "moro_batch_trial_points", argtypes, restype=None)
    if function is None:
        return None
    limits = _contiguous(limits)

    def trial_points(J, e, lam, q, pending) -> np.ndarray:
        J, e, lam, q = _contiguous(J), _contiguous(e), _contiguous(lam), _contiguous(q)
        pending = np.ascontiguousarray(pending, dtype=bool)
        m = len(q)
        _check_shapes(
            J.shape == (6, dof, m)
            and e.shape == (6, m)
            and lam.shape == pending.shape == (m,)
            and q.shape == (m, dof)
            and limits.shape == (4 * dof,)
        )
        q_trial = np.empty((m, dof))
        addresses = map(address, (J, e, lam, q, pending, limits, q_trial))
        function(*addresses, dof, m)
        return q_trial

    return trial_points


def batch_pose_errors_kernel(
    chain: np.ndarray, dof: int, parent: int
) -> Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None:
    """``errors(q, target_p, target_columns) -> (e, J)`` of the chain (``chain_kinematics.c``
    layout; ``parent`` the tool frame's joint): for ``q`` ``(m, dof)``, ``target_p`` ``(3, m)``
    and ``target_columns`` ``(3, 3, m)``, the residuals ``e`` ``(6, m)`` ``[p_t - p; log(R_t
    R^T)]`` and Jacobians ``J`` ``(6, dof, m)`` in world axes."""
    argtypes = (_POINTER, _INT, _INT, _POINTER, _POINTER, _POINTER, _POINTER, _POINTER, _INT)
    function = load_function(_source(), "moro_batch_pose_errors", argtypes, restype=None)
    if function is None:
        return None
    chain = _contiguous(chain)

    def errors(q: np.ndarray, target_p: np.ndarray, target_columns: np.ndarray) -> tuple:
        q, target_p, target_columns = (
            _contiguous(q),
            _contiguous(target_p),
            _contiguous(target_columns),
        )
        m = len(q)
        _check_shapes(
            q.shape == (m, dof) and target_p.shape == (3, m) and target_columns.shape == (3, 3, m)
        )
        e, J = np.empty((6, m)), np.empty((6, dof, m))
        function(
            address(chain),
            dof,
            parent,
            address(q),
            address(target_p),
            address(target_columns),
            address(e),
            address(J),
            m,
        )
        return e, J

    return errors


def _contiguous(array: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(array, dtype=float)


def _check_shapes(consistent: bool) -> None:
    if not consistent:  # a programming error of the caller, never a user's input
        raise AssertionError("kernel arrays of inconsistent shapes")


@functools.cache
def _source() -> str:
    files = resources.files(__package__)
    return "\n".join(files.joinpath(name).read_text(encoding="utf-8") for name in SOURCES)
