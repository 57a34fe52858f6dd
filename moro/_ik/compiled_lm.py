"""The compiled Levenberg-Marquardt attempt of the default pose solve, with its Python policy.

:class:`CompiledPoseLM` is a kernel of :mod:`moro._ik.solvers` (the :data:`Kernel` signature)
that runs one attempt of :func:`~moro._ik.solvers.levenberg_marquardt` on the pose task with
unit weights in C (``adapters/pose_lm.c``, compiled by :mod:`moro.adapters.compiled` when the
machine has a C compiler): the same steps, stop rules and messages, so the same ``q`` to
rounding. Two differences, both stated in the IK guide: the time budget is checked when the
attempt returns instead of after each iteration (an attempt of at most
:data:`COMPILED_MAX_ITER` iterations takes well under a millisecond), and a start whose
kinematics are not finite is handed to the Python kernel, which reports it.

Everything else (starts, restarts, results) stays in Python. Without a compiler, or with
``MORO_COMPILE=0``, :func:`compiled_pose_lm` gives ``None`` and the solve runs the Python kernel.
"""

from __future__ import annotations

import threading
import time
import weakref

import numpy as np

from moro._ik.results import (
    MSG_CONVERGED,
    MSG_MAX_ITER,
    MSG_NUMERICAL_FK,
    MSG_NUMERICAL_JACOBIAN,
    MSG_NUMERICAL_UPDATE,
    MSG_STAGNATED_STEP,
    MSG_TIME_BUDGET,
)
from moro._ik.settings import IKSettings
from moro._ik.solvers import (
    ERROR_DAMPING,
    GIVE_UP_FACTOR,
    GIVE_UP_ITERATIONS,
    GIVE_UP_WINDOW,
    Attempt,
    JointBox,
    levenberg_marquardt,
)
from moro._ik.tasks import PinocchioPoseTask
from moro._numeric.batch_kinematics import BatchKinematics, batch_kinematics

# Attempts of more iterations run in Python, which checks the time budget after each one.
COMPILED_MAX_ITER = 1000
# Chains of more joints run in Python: the kernel's work arrays live on the C stack
# (about 0.2 MB for 64 joints).
COMPILED_MAX_DOF = 64
PINV_RCOND = 1e-15  # numpy.linalg.pinv's default cut-off, used where Cholesky fails

_MESSAGES = {  # the C kernel's status codes (pose_lm.c STATUS_*); 3 is the stagnation message
    0: MSG_CONVERGED,
    1: MSG_MAX_ITER,
    2: MSG_STAGNATED_STEP,
    4: MSG_NUMERICAL_UPDATE,
    5: MSG_NUMERICAL_FK,
    6: MSG_NUMERICAL_JACOBIAN,
}
_STAGNATED_ERROR = 3


def chain_array(kinematics: BatchKinematics, frame: str) -> tuple[np.ndarray, int]:
    """The chain of ``kinematics`` as ``chain_kinematics.c`` reads it and the parent joint of
    the frame ``frame`` (1-based; 0: the world): per joint its placement ``R`` (9), ``p`` (3)
    with the axis turned into z and 1.0 for revolute, then the frame's ``R``, ``p``."""
    rows = [
        [*placement.R.ravel(), *placement.p, 1.0 if revolute else 0.0]
        for placement, revolute in zip(kinematics.placements, kinematics.revolute)
    ]
    parent, placement = kinematics.frames[frame]
    rows.append([*placement.R.ravel(), *placement.p])
    return np.array([value for row in rows for value in row], dtype=float), parent


# The options of pose_lm.c's work array (OPT_*) by where they come from: 0-7 the attempt's
# settings (written per call), these three the task's, the rest constants.
_TASK_OPTIONS = slice(8, 11)  # OPT_POSITION_TOL, OPT_ORIENTATION_TOL, OPT_BOUND
_CONSTANT_OPTIONS = (ERROR_DAMPING, GIVE_UP_WINDOW, GIVE_UP_FACTOR, GIVE_UP_ITERATIONS, PINV_RCOND)


class _Work(threading.local):
    """One thread's work array of the kernel (``pose_lm.c``: options, target, limits, q, out)
    and views of its parts; made for the dof of the first call on the thread, with the
    constant options. ``task`` and ``box`` are the task and joint limits whose numbers the
    array holds (both are read-only once made: written again only for another one)."""

    dof = -1

    def make(self, dof: int, options: int) -> None:
        from moro.adapters.compiled import address

        self.dof, self.array = dof, np.zeros(options + 16 + 5 * dof + 2)
        self.array[_TASK_OPTIONS.stop : options] = _CONSTANT_OPTIONS
        self.address = address(self.array)
        self.target = self.array[options : options + 16].reshape(4, 4)
        self.limits = self.array[options + 16 : options + 16 + 4 * dof]
        self.q = self.array[options + 16 + 4 * dof : options + 16 + 5 * dof]
        self.out = self.array[options + 16 + 5 * dof :]
        self.task = self.box = None


class CompiledPoseLM:
    """One LM attempt in C on the chain of one robot (a kernel: ``(task, q, box, settings,
    give_up) -> Attempt``). Holds no state of a solve (each thread has its work array):
    threads may share one."""

    def __init__(self, function, chain: np.ndarray, dof: int, parent: int) -> None:
        from moro.adapters.compiled import address
        from moro.adapters.ik_kernels import STATUS_NOT_FINITE_START, WORK_OPTIONS

        self._function, self._chain, self._dof, self._parent = function, chain, dof, parent
        self._chain_address = address(chain)
        self._not_finite_start, self._options = STATUS_NOT_FINITE_START, WORK_OPTIONS
        self._work = _Work()

    quiet = True  # computed in C: no NumPy floating-point warnings (restarts.py)

    @staticmethod
    def handles(task, settings: IKSettings) -> bool:
        """Whether the compiled attempt solves this task with these settings: LM on the
        Pinocchio pose task with unit weights, at most :data:`COMPILED_MAX_ITER` iterations and
        :data:`COMPILED_MAX_DOF` joints."""
        return (
            settings.method == "lm"
            and task.model.dof <= COMPILED_MAX_DOF
            and type(task) is PinocchioPoseTask
            and task.weights is None
            and settings.max_iter <= COMPILED_MAX_ITER
        )

    def __call__(
        self,
        task: PinocchioPoseTask,
        q: np.ndarray,
        box: JointBox,
        settings: IKSettings,
        give_up: bool = False,
    ) -> Attempt:
        """The attempt from ``q`` (rad or m, within the limits of ``box``), as
        :func:`~moro._ik.solvers.levenberg_marquardt` runs it."""
        work = self._work
        if work.dof != self._dof:
            work.make(self._dof, self._options)
        array = work.array  # one item at a time: cheaper than converting a sequence
        array[0] = settings.damping
        array[1] = settings.damping_scale
        array[2] = settings.step_tol
        array[3] = settings.error_change_tol
        array[4] = settings.stagnation_iterations
        array[5] = settings.max_iter
        array[6] = 1.0 if give_up else 0.0
        array[7] = 1.0 if settings.adaptive_lm else 0.0
        if work.task is not task:
            array[_TASK_OPTIONS] = (task.position_tol, task.orientation_tol, task.bound)
            work.task = task
        if work.box is not box:
            work.limits[...] = box.packed_limits
            work.box = box
        work.target[...] = task.target_pose
        work.q[...] = q
        status = self._function(self._chain_address, work.address, self._dof, self._parent)
        if status == self._not_finite_start:  # the Python kernel raises the contract's error
            with np.errstate(all="ignore"):
                return levenberg_marquardt(task, q, box, settings, give_up)
        message = settings.stagnation_message if status == _STAGNATED_ERROR else _MESSAGES[status]
        converged = status == 0
        deadline = settings.deadline
        if not converged and deadline is not None and time.monotonic() >= deadline:
            message = MSG_TIME_BUDGET
        iterations, error = work.out.tolist()
        return Attempt(work.q.copy(), converged, int(iterations), message, error)


_KERNELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # model -> kernel or None


def compiled_pose_lm(model, robot, parameters) -> CompiledPoseLM | None:
    """The compiled attempt for the Pinocchio ``model`` of ``robot`` (made once per model),
    ``None`` for another model or when no kernel can be had (no compiler, ``MORO_COMPILE=0``)."""
    if not hasattr(model, "engine"):  # a symbolic model has no chain
        return None
    try:
        return _KERNELS[model]
    except KeyError:
        pass
    from moro.adapters.ik_kernels import pose_lm_kernel

    function = pose_lm_kernel()
    kernel = None
    if function is not None:
        numeric = robot.numeric(parameters)
        chain, parent = chain_array(batch_kinematics(numeric), numeric.chain.tool_frame)
        kernel = CompiledPoseLM(function, chain, numeric.dof, parent)
    _KERNELS[model] = kernel
    return kernel
