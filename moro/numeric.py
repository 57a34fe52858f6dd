"""The numeric robot: Pinocchio-backed kinematics and dynamics of a chain, in microseconds.

Every method accepts one configuration ``(dof,)`` or a batch ``(N, dof)`` and returns ``(...)``
or ``(N, ...)``. Poses are 4x4 homogeneous matrices in the world frame; Jacobians are 6 x dof
with rows ``[vx, vy, vz, wx, wy, wz]`` in world axes (Pinocchio's ``LOCAL_WORLD_ALIGNED``) for
the origin of the frame; joint positions in rad or m, torques in N m or N. ``model`` and
``data`` are the Pinocchio objects, for going further with Pinocchio itself: ``model`` is shared,
``data`` is the calling thread's own (each thread gets one on its first call).

Threads: a :class:`NumericRobot` may be called from any number of threads at once. Every thread
calls Pinocchio through its own ``data`` and batch kinematics through its own work buffers; the
one shared object, the thread pool of parallel RNEA, is used under a lock. Results are those of
serial calls, bit for bit.

Memory: batches run by chunks of at most :data:`CHUNK_ROWS` rows into the preallocated result,
so a call's working set beyond its result does not grow with N, and nothing batch-sized is kept
once it returns. A result that is not finite for finite arguments (an overflow) raises
:class:`~moro.errors.InvalidValueError`.

This module checks the arguments; every Pinocchio call is made by the engine
``moro.adapters.pinocchio.PinocchioEngine`` (not on the API pages), batch kinematics by
:class:`moro._numeric.batch_kinematics.BatchKinematics` (NumPy).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from threading import get_ident
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from moro._model import checks
from moro._model.checks import (
    chain_frame,
    is_finite_vector,
    is_plain_finite_vector,
    is_plain_state,
)
from moro._numeric.batch_kinematics import CHUNK_ROWS as BATCH_CHUNK_ROWS
from moro._numeric.batch_kinematics import BatchKinematics
from moro.chain import PRISMATIC, Chain
from moro.errors import InvalidValueError

__all__ = ["NumericRobot"]

PARALLEL_RNEA_BATCH = 64  # from this many rows on, rnea runs Pinocchio's parallel pool
CHUNK_ROWS = BATCH_CHUNK_ROWS  # rows of batch kinematics per chunk (see the module docstring)
_STATE_NAMES = {
    "rnea": "q, qd, qdd",
    "aba": "q, qd, tau",
    "mass_matrix": "q",
    "coriolis_matrix": "q, qd",
    "gravity": "q",
    "nle": "q, qd",
    "regressor": "q, qd, qdd",
}
_DYNAMICS_ARGUMENTS = {
    "inertials": "robot.masses, robot.cm_positions, robot.inertia_tensors",
    "gravity": "robot.gravity",
    "friction": "robot.armature, robot.viscous_friction, robot.coulomb_friction",
}


def _bounded_kinematics(chain: Chain) -> bool:
    """True when no pose or Jacobian of ``chain`` can overflow: revolute joints only and
    placements far from the float64 range (then the per-call fast paths skip the check)."""
    if any(joint.kind == PRISMATIC for joint in chain.joints):
        return False
    placements = [joint.placement for joint in chain.joints] + [f.placement for f in chain.frames]
    return bool(sum(np.abs(T[:3, 3]).sum() for T in placements) < 1e150)


def _finite(result: np.ndarray, call: str, names: str) -> np.ndarray:
    """``result``, or ``InvalidValueError`` if it is not finite (the arguments were checked)."""
    if result.size <= 64:  # a float sum (no NumPy call), exact unless it overflows
        if math.isfinite(sum(result.ravel().tolist())) or np.isfinite(result).all():
            return result
    else:
        with np.errstate(over="ignore", invalid="ignore"):  # a batch sum may overflow: no warning
            if checks.is_finite(result):
                return result
    raise InvalidValueError(
        names,
        None,
        "arguments whose result is representable",
        f"{call} overflowed: the result is not finite for finite {names}",
    )


class NumericRobot:
    """Fast numeric model of a serial chain (see the module docstring for conventions).

    Build it with ``robot.numeric(parameters)`` or ``NumericRobot(chain)``. Frames are chosen by
    DH frame index ``0..dof``, by ``"tool"`` (the default) or by the name of a chain frame.
    Safe to call from any number of threads at once: each thread has its own Pinocchio ``data``
    (made on its first call) and batch buffers, and gets the results of serial calls.

    Attributes
    ----------
    chain : Chain
        The engine-neutral chain the robot was built from.
    engine : moro.adapters.pinocchio.PinocchioEngine
        The adapter that makes every Pinocchio call.
    model : pinocchio.Model
        The Pinocchio model, shared by all threads (Pinocchio only reads it).
    data : pinocchio.Data
        The calling thread's Pinocchio data (a property: every thread sees its own).
    dof : int
        Number of joints.
    frame_names : list of str
        The chain's frames: ``frame0``..``frame{dof}``, then the tool.
    joint_limits : numpy.ndarray, shape (dof, 2)
        Lower and upper joint limits (rad or m), read-only.
    """

    def __init__(self, chain: Chain, dynamics_errors: dict | None = None) -> None:
        from moro.adapters.pinocchio import PinocchioEngine

        self.chain = chain
        self._dynamics_errors = dict(dynamics_errors or {})
        self._dynamics_ready = not any(self._dynamics_errors.values())
        self.engine = engine = PinocchioEngine(chain)
        self.model = engine.model
        self._frame_ids = engine.frame_ids
        self._batch = BatchKinematics(chain)
        self.dof = chain.dof
        self.frame_names = [frame.name for frame in chain.frames]
        self.joint_limits = np.array([[joint.lower, joint.upper] for joint in chain.joints])
        self.joint_limits.setflags(write=False)
        self._shape, self._square = (self.dof,), (self.dof, self.dof)
        # the calling thread's hot-call closures (a threading.local), for the per-call fast paths
        self._owner_thread, self._owner_calls = engine.owner_thread, engine.owner_calls
        # revolute joints only: poses and Jacobians are bounded, no overflow check needed
        self._bounded = _bounded_kinematics(chain)
        # per-joint viscous and Coulomb friction coefficients, None when the chain has none
        viscous = np.array([joint.viscous_friction for joint in chain.joints], dtype=float)
        coulomb = np.array([joint.coulomb_friction for joint in chain.joints], dtype=float)
        self._friction = (viscous, coulomb) if viscous.any() or coulomb.any() else None
        self._link_frames: np.ndarray | None = None  # regressor maps, made on first use

    @property
    def data(self) -> Any:
        """The calling thread's Pinocchio ``Data`` (each thread has its own)."""
        return self.engine.data

    def __getstate__(self) -> dict:
        return {"chain": self.chain, "dynamics_errors": self._dynamics_errors}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["chain"], state["dynamics_errors"])

    def __repr__(self) -> str:
        return f"NumericRobot(dof={self.dof}, frames={self.frame_names})"

    def _repr_html_(self) -> str:
        from moro._display.html import html_table

        rows = [
            (
                k,
                joint.name,
                joint.kind,
                f"[{joint.lower:.6g}, {joint.upper:.6g}]",
                "-" if joint.inertial is None else f"{joint.inertial.mass:.6g}",
            )
            for k, joint in enumerate(self.chain.joints, start=1)
        ]
        title = f"NumericRobot: {self.dof} joints (Pinocchio), frames {', '.join(self.frame_names)}"
        return html_table(title, rows, header=("joint", "name", "type", "limits", "mass (kg)"))

    # ------------------------------------------------------------------ kinematics
    def _frame_name(self, frame: Any) -> str:
        return chain_frame(frame, self.dof, self.frame_names, self.chain.tool_frame)

    def fk(self, q: ArrayLike, frame: int | str | None = None) -> np.ndarray:
        """World pose of ``frame`` (default the tool): ``(4, 4)``, or ``(N, 4, 4)`` for a batch.

        Parameters
        ----------
        q : array_like, shape (dof,) or (N, dof)
            Joint positions, rad (revolute) or m (prismatic).
        frame : int, str or None
            DH frame index ``0..dof``, a frame name, or ``None`` for the tool.

        Returns
        -------
        numpy.ndarray, shape (4, 4) or (N, 4, 4)

        Raises
        ------
        InvalidValueError
            For a state of the wrong shape or not finite, or an unknown frame.
        InvalidTypeError
            For a state that is not an array of real numbers, or a frame of the wrong kind.
        """
        if frame is None and is_plain_finite_vector(q, self._shape):
            calls = self._owner_calls if get_ident() == self._owner_thread else self.engine.calls
            T = calls.tool_pose(q)
            if self._bounded:
                return T
            return _finite(T, "fk", "q")
        q = checks.state(q, "q", self.dof)
        name = self._frame_name(frame)
        if q.ndim == 2:
            T = self._batch.poses(q, [name])[:, 0]
        else:
            T = self.engine.frame_pose(q, self._frame_ids[name])
        return T if self._bounded else _finite(T, "fk", "q")

    def frames(self, q: ArrayLike) -> np.ndarray:
        """World poses of every chain frame in ``frame_names`` order ({0}..{n}, then the tool).

        Parameters
        ----------
        q : array_like, shape (dof,) or (N, dof)
            Joint positions, rad or m.

        Returns
        -------
        numpy.ndarray, shape (F, 4, 4) or (N, F, 4, 4)

        Raises
        ------
        InvalidValueError, InvalidTypeError
            For a bad state (see :meth:`fk`).
        """
        q = checks.state(q, "q", self.dof)
        poses = self._batch.poses(np.atleast_2d(q), self.frame_names)
        poses = poses if self._bounded else _finite(poses, "frames", "q")
        return poses if q.ndim == 2 else poses[0]

    def jacobian(self, q: ArrayLike, frame: int | str | None = None) -> np.ndarray:
        """Geometric Jacobian of the origin of ``frame``, world axes: ``(6, dof)`` or
        ``(N, 6, dof)``.

        Rows ``[vx, vy, vz, wx, wy, wz]`` (Pinocchio's ``LOCAL_WORLD_ALIGNED``).

        Parameters
        ----------
        q : array_like, shape (dof,) or (N, dof)
            Joint positions, rad or m.
        frame : int, str or None
            DH frame index ``0..dof``, a frame name, or ``None`` for the tool.

        Returns
        -------
        numpy.ndarray, shape (6, dof) or (N, 6, dof)

        Raises
        ------
        InvalidValueError, InvalidTypeError
            For a bad state or frame (see :meth:`fk`).
        """
        if frame is None and is_plain_finite_vector(q, self._shape):
            calls = self._owner_calls if get_ident() == self._owner_thread else self.engine.calls
            J = calls.tool_jacobian(q)
            if self._bounded:
                return J
            return _finite(J, "jacobian", "q")
        q = checks.state(q, "q", self.dof)
        name = self._frame_name(frame)
        if q.ndim == 2:
            J = self._batch.jacobian(q, name)
        else:
            J = self.engine.jacobian(q, self._frame_ids[name])
        return J if self._bounded else _finite(J, "jacobian", "q")

    # ------------------------------------------------------------------ dynamics
    def _require_dynamics(self, *needs: str) -> None:
        for need in needs:
            reason = self._dynamics_errors.get(need)
            if reason is not None:
                argument = _DYNAMICS_ARGUMENTS.get(need, need)
                raise InvalidValueError(argument, None, "numerical values", reason)

    @staticmethod
    def _per_configuration(
        method: Callable, call: str, row_shape: tuple, *states: np.ndarray
    ) -> np.ndarray:
        """``method`` of the engine on one state, or on each row of a batch into a preallocated
        ``(N, *row_shape)`` array; ``InvalidValueError`` for a result that is not finite."""
        if states[0].ndim == 1:
            result = method(*states)
        else:
            result = np.empty((states[0].shape[0], *row_shape))
            for k, row in enumerate(zip(*states)):
                result[k] = method(*row)
        return _finite(result, call, _STATE_NAMES[call])

    def friction(self, qd: ArrayLike) -> np.ndarray:
        """Joint friction torques ``Fv qd + Fc sign(qd)`` (``sign(0) = 0``): ``(dof,)`` or
        ``(N, dof)``, N m or N.

        Parameters
        ----------
        qd : array_like, shape (dof,) or (N, dof)
            Joint velocities, rad/s or m/s.

        Returns
        -------
        numpy.ndarray, shape (dof,) or (N, dof)
            Zero when the chain has no friction.

        Raises
        ------
        InvalidValueError, InvalidTypeError
            For a bad state (see :meth:`rnea`).
        """
        self._require_dynamics("friction")
        (qd,) = checks.states(self.dof, qd=qd)
        if self._friction is None:
            return np.zeros_like(qd)
        return _finite(self._friction_torque(qd), "friction", "qd")

    def _friction_torque(self, qd: np.ndarray) -> np.ndarray:
        viscous, coulomb = self._friction
        return viscous * qd + coulomb * np.sign(qd)

    def rnea(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray:
        """Inverse dynamics ``tau = M(q) qdd + C(q, qd) qd + g(q) + Fv qd + Fc sign(qd)``:
        ``(dof,)`` or ``(N, dof)``.

        ``M`` includes the joints' armature on its diagonal; the friction terms are those of
        :meth:`friction` (``sign(0) = 0``).

        Parameters
        ----------
        q, qd, qdd : array_like, shape (dof,) or (N, dof), one shape for all
            Joint positions (rad or m), velocities (per s) and accelerations (per s^2).

        Returns
        -------
        numpy.ndarray, shape (dof,) or (N, dof)
            Joint torques (N m) or forces (N).

        Raises
        ------
        InvalidValueError
            For bad or mismatched states, or dynamic parameters without numerical values.
        InvalidTypeError
            For a state that is not an array of real numbers.
        """
        if self._dynamics_ready and is_plain_state(self._shape, q, qd, qdd):
            # A NaN or inf anywhere in the inputs reaches every torque it touches (0 * nan is
            # nan), so a finite result means finite inputs; otherwise the full check reports it.
            calls = self._owner_calls if get_ident() == self._owner_thread else self.engine.calls
            tau = calls.rnea_in_data(q, qd, qdd).copy()
            if self._friction is not None:
                tau += self._friction_torque(qd)
            if is_finite_vector(tau):
                return tau
        self._require_dynamics("inertials", "gravity", "friction")
        q, qd, qdd = checks.states(self.dof, q=q, qd=qd, qdd=qdd)
        if q.ndim == 2 and q.shape[0] >= PARALLEL_RNEA_BATCH:
            tau = _finite(self.engine.rnea_in_parallel(q, qd, qdd), "rnea", "q, qd, qdd")
        else:
            tau = self._per_configuration(self.engine.calls.rnea, "rnea", self._shape, q, qd, qdd)
        if self._friction is None:
            return tau
        return _finite(tau + self._friction_torque(qd), "rnea", "q, qd, qdd")

    def aba(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike) -> np.ndarray:
        """Forward dynamics ``qdd = M(q)^-1 (tau - C qd - g - Fv qd - Fc sign(qd))``: ``(dof,)``
        or ``(N, dof)``.

        ``M`` includes the joints' armature; friction is :meth:`friction` (``sign(0) = 0``: a
        joint at rest feels no Coulomb friction, stiction is not modelled).

        Parameters
        ----------
        q, qd, tau : array_like, shape (dof,) or (N, dof), one shape for all
            Joint positions (rad or m), velocities and torques (N m) or forces (N).

        Returns
        -------
        numpy.ndarray, shape (dof,) or (N, dof)
            Joint accelerations (rad/s^2 or m/s^2).

        Raises
        ------
        InvalidValueError, InvalidTypeError
            As :meth:`rnea`.
        """
        if self._dynamics_ready and is_plain_state(self._shape, q, qd, tau):
            calls = self._owner_calls if get_ident() == self._owner_thread else self.engine.calls
            net = tau if self._friction is None else tau - self._friction_torque(qd)
            qdd = calls.aba_in_data(q, qd, net).copy()
            if is_finite_vector(qdd):
                return qdd
        self._require_dynamics("inertials", "gravity", "friction")
        q, qd, tau = checks.states(self.dof, q=q, qd=qd, tau=tau)
        if self._friction is not None:
            tau = tau - self._friction_torque(qd)
        return self._per_configuration(self.engine.calls.aba, "aba", self._shape, q, qd, tau)

    def mass_matrix(self, q: ArrayLike) -> np.ndarray:
        """Joint-space inertia matrix ``M(q)``, symmetric: ``(dof, dof)`` or ``(N, dof, dof)``.

        It includes each joint's armature on its diagonal (Pinocchio's ``crba``).

        Parameters
        ----------
        q : array_like, shape (dof,) or (N, dof)
            Joint positions, rad or m.

        Returns
        -------
        numpy.ndarray, shape (dof, dof) or (N, dof, dof)
            kg m^2 (revolute), kg (prismatic).

        Raises
        ------
        InvalidValueError, InvalidTypeError
            As :meth:`rnea`.
        """
        self._require_dynamics("inertials", "friction")
        (q,) = checks.states(self.dof, q=q)
        return self._per_configuration(self.engine.mass_matrix, "mass_matrix", self._square, q)

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Coriolis matrix ``C(q, qd)`` with ``C qd`` the velocity-product torques (Pinocchio's):
        ``(dof, dof)`` or ``(N, dof, dof)``.

        Parameters
        ----------
        q, qd : array_like, shape (dof,) or (N, dof), one shape for both
            Joint positions (rad or m) and velocities.

        Returns
        -------
        numpy.ndarray, shape (dof, dof) or (N, dof, dof)

        Raises
        ------
        InvalidValueError, InvalidTypeError
            As :meth:`rnea`.
        """
        self._require_dynamics("inertials")
        q, qd = checks.states(self.dof, q=q, qd=qd)
        return self._per_configuration(
            self.engine.coriolis_matrix, "coriolis_matrix", self._square, q, qd
        )

    def gravity(self, q: ArrayLike) -> np.ndarray:
        """Generalized gravity torques ``g(q)``: ``(dof,)`` or ``(N, dof)`` (N m or N).

        Parameters
        ----------
        q : array_like, shape (dof,) or (N, dof)
            Joint positions, rad or m.

        Returns
        -------
        numpy.ndarray, shape (dof,) or (N, dof)

        Raises
        ------
        InvalidValueError, InvalidTypeError
            As :meth:`rnea`.
        """
        self._require_dynamics("inertials", "gravity")
        (q,) = checks.states(self.dof, q=q)
        return self._per_configuration(self.engine.gravity, "gravity", self._shape, q)

    def nle(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        """Nonlinear effects ``C(q, qd) qd + g(q)``: ``(dof,)`` or ``(N, dof)`` (N m or N).

        Rigid-body terms only, like :meth:`coriolis_matrix` and :meth:`gravity`: the friction
        of :meth:`friction` is not included.

        Parameters
        ----------
        q, qd : array_like, shape (dof,) or (N, dof), one shape for both
            Joint positions (rad or m) and velocities.

        Returns
        -------
        numpy.ndarray, shape (dof,) or (N, dof)

        Raises
        ------
        InvalidValueError, InvalidTypeError
            As :meth:`rnea`.
        """
        self._require_dynamics("inertials", "gravity")
        q, qd = checks.states(self.dof, q=q, qd=qd)
        return self._per_configuration(self.engine.nle, "nle", self._shape, q, qd)

    # ------------------------------------------------------------------ regressor
    def regressor(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> np.ndarray:
        """Dynamic regressor ``Y(q, qd, qdd)`` with ``rnea(q, qd, qdd) = Y @ π``: ``(dof, 13 dof)``
        or ``(N, dof, 13 dof)``.

        ``π`` is ``robot.dynamic_parameters_vector()``: per link ``[m, m cx, m cy, m cz, Ixx,
        Ixy, Iyy, Ixz, Iyz, Izz]`` about the origin of the DH link frame {i} in its axes (frame
        ``frame{i}`` of the chain; the joint frame for a chain without it), then per joint
        ``[Ia, Fv, Fc]`` with columns ``[qdd_j, qd_j, sign(qd_j)]``. The rigid-body columns are
        Pinocchio's ``computeJointTorqueRegressor`` mapped from its joint frames to {i}.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (dof,) or (N, dof), one shape for all
            Joint positions (rad or m), velocities and accelerations.

        Returns
        -------
        numpy.ndarray, shape (dof, 13 dof) or (N, dof, 13 dof)

        Raises
        ------
        InvalidValueError, InvalidTypeError
            For bad states, or a gravity without numerical values.
        """
        self._require_dynamics("gravity")
        q, qd, qdd = checks.states(self.dof, q=q, qd=qd, qdd=qdd)
        if self._link_frames is None:
            self._link_frames = self._frame_change_matrices()
        states = [np.atleast_2d(x) for x in (q, qd, qdd)]
        Y = np.empty((states[0].shape[0], self.dof, 13 * self.dof))
        for start in range(0, Y.shape[0], CHUNK_ROWS):  # a working set independent of N
            rows = slice(start, start + CHUNK_ROWS)
            self._regressor_rows(*(x[rows] for x in states), out=Y[rows])
        Y = _finite(Y, "regressor", _STATE_NAMES["regressor"])
        return Y if q.ndim == 2 else Y[0]

    def _frame_change_matrices(self) -> np.ndarray:
        """The block-diagonal map, a 10 x 10 block per link, from the parameters about the
        frames {i} to the parameters about the joint frames (Pinocchio's bodies)."""
        from moro._numeric.regressor import frame_change_matrix

        names = set(self.frame_names)
        placements = [
            self.chain.frame(f"frame{i}").placement if f"frame{i}" in names else np.eye(4)
            for i in range(1, self.dof + 1)
        ]
        n = self.dof
        block_diagonal = np.zeros((10 * n, 10 * n))
        for i, placement in enumerate(placements):
            block_diagonal[10 * i : 10 * i + 10, 10 * i : 10 * i + 10] = frame_change_matrix(
                placement
            )
        return block_diagonal

    def _regressor_rows(
        self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, out: np.ndarray
    ) -> None:
        """The regressors of the ``(N, dof)`` states into ``out``, ``(N, dof, 13 dof)``."""
        count, n = q.shape
        for k in range(count):
            out[k, :, : 10 * n] = self.engine.torque_regressor(q[k], qd[k], qdd[k])
        out[:, :, : 10 * n] = out[:, :, : 10 * n] @ self._link_frames
        out[:, :, 10 * n :] = 0.0
        flat = out.reshape(count, n * 13 * n)  # a view: out is C-ordered
        first = np.arange(n) * (13 * n) + 10 * n + 3 * np.arange(n)  # joint j's Ia column, row j
        flat[:, first], flat[:, first + 1], flat[:, first + 2] = qdd, qd, np.sign(qd)
