"""The numeric robot: Pinocchio-backed kinematics and dynamics of a chain, in microseconds.

Every method accepts one configuration ``(dof,)`` or a batch ``(N, dof)`` and returns ``(...)``
or ``(N, ...)``. Poses are 4x4 homogeneous matrices in the world frame; Jacobians are 6 x dof
with rows ``[vx, vy, vz, wx, wy, wz]`` in world axes (Pinocchio's ``LOCAL_WORLD_ALIGNED``) for
the origin of the frame; joint positions in rad or m, torques in N m or N. ``model`` and
``data`` are the Pinocchio objects, for going further with Pinocchio itself.
"""

from __future__ import annotations

import math

import numpy as np

from moro._numeric.batch_kinematics import BatchKinematics
from moro.chain import Chain

__all__ = ["NumericRobot"]

_FLOAT64 = np.dtype(np.float64)


def _plain_vectors(shape: tuple, *arrays) -> bool:
    """True when every array is already a float64 ndarray of ``shape`` (the fast path)."""
    for array in arrays:
        if type(array) is not np.ndarray or array.shape != shape or array.dtype is not _FLOAT64:
            return False
    return True


def _finite_vector(array: np.ndarray) -> bool:
    """True when a 1-D float array holds no NaN or inf (a float sum, cheaper than NumPy here).

    A sum that overflows reports False; callers then run the exact check.
    """
    return math.isfinite(sum(array.tolist()))


def _as_state(value, name: str, dof: int) -> np.ndarray:
    """``value`` as a float64 ``(dof,)`` or ``(N, dof)`` array of finite reals."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        array = value
    else:
        if value is None or isinstance(value, str):
            raise TypeError(f"{name} must be an array of real numbers, got {value!r}")
        try:
            array = np.asarray(value)
        except Exception as error:
            raise TypeError(
                f"{name} must be an array of real numbers, got {type(value).__name__}"
            ) from error
        if np.iscomplexobj(array):
            raise ValueError(f"{name} must be real, got complex values {array.tolist()}")
        if array.dtype.kind not in "biuf":
            if any(x is None or isinstance(x, str) for x in array.flat):
                raise TypeError(f"{name} must be an array of real numbers, got {array.tolist()}")
            try:
                array = array.astype(float)
            except (TypeError, ValueError) as error:
                raise TypeError(
                    f"{name} must be an array of real numbers, got {array.tolist()}"
                ) from error
        array = array.astype(float)
    if array.shape[-1:] != (dof,) or array.ndim > 2:
        raise ValueError(
            f"{name} has shape {array.shape}, expected ({dof},) or (N, {dof}) for this {dof}-joint robot"
        )
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got {array.tolist()}")
    return array


class NumericRobot:
    """Fast numeric model of a serial chain (see the module docstring for conventions).

    Build it with ``robot.numeric(parameters)`` or ``NumericRobot(chain)``. Frames are chosen by
    DH frame index ``0..dof``, by ``"tool"`` (the default) or by the name of a chain frame.
    Single-configuration calls share one Pinocchio ``data``: give each thread its own copy
    (``copy.deepcopy`` or pickling) when calling from several threads; batches are thread-safe.
    """

    def __init__(self, chain: Chain, dynamics_errors: dict | None = None):
        from moro.adapters.pinocchio import build_model

        self.chain = chain
        self._dynamics_errors = dict(dynamics_errors or {})
        self._dynamics_ready = not any(self._dynamics_errors.values())
        self.model, self._frame_ids = build_model(chain)
        self.data = self.model.createData()
        self._tool_id = self._frame_ids[chain.tool_frame]
        self._batch = BatchKinematics(chain)
        self.dof = chain.dof
        self.frame_names = [frame.name for frame in chain.frames]
        self.joint_limits = np.array([[joint.lower, joint.upper] for joint in chain.joints])
        self.joint_limits.setflags(write=False)
        self._pool = None
        self._shape = (self.dof,)
        import pinocchio

        self._pin = pinocchio
        self._world_aligned = pinocchio.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def __getstate__(self):
        return {"chain": self.chain, "dynamics_errors": self._dynamics_errors}

    def __setstate__(self, state):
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

    # ------------------------------------------------------------------ frames
    def _frame_name(self, frame) -> str:
        if frame is None:
            return self.chain.tool_frame
        if isinstance(frame, str):
            if frame not in self._frame_ids:
                raise ValueError(
                    f"frame {frame!r} is not a frame of this robot; expected one of {self.frame_names}"
                )
            return frame
        if isinstance(frame, (int, np.integer)) and not isinstance(frame, bool):
            if not 0 <= frame <= self.dof:
                raise ValueError(
                    f"frame index {frame} out of range: expected 0 to {self.dof}, or 'tool'"
                )
            return f"frame{int(frame)}"
        raise TypeError(
            f"frame must be an index 0..{self.dof}, a frame name or None, got {type(frame).__name__}"
        )

    def fk(self, q, frame=None) -> np.ndarray:
        """Pose of ``frame`` (default the tool): ``(4, 4)``, or ``(N, 4, 4)`` for a batch."""
        if frame is None and _plain_vectors(self._shape, q) and _finite_vector(q):
            self._pin.forwardKinematics(self.model, self.data, q)
            return self._pin.updateFramePlacement(self.model, self.data, self._tool_id).homogeneous
        q = _as_state(q, "q", self.dof)
        name = self._frame_name(frame)
        if q.ndim == 2:
            return self._batch.poses(q, [name])[:, 0]
        self._pin.forwardKinematics(self.model, self.data, q)
        return self._pin.updateFramePlacement(
            self.model, self.data, self._frame_ids[name]
        ).homogeneous

    def frames(self, q) -> np.ndarray:
        """Poses of every chain frame in ``frame_names`` order ({0}..{n}, then the tool).

        Shape ``(F, 4, 4)``, or ``(N, F, 4, 4)`` for a batch.
        """
        q = _as_state(q, "q", self.dof)
        poses = self._batch.poses(np.atleast_2d(q), self.frame_names)
        return poses if q.ndim == 2 else poses[0]

    def jacobian(self, q, frame=None) -> np.ndarray:
        """Geometric Jacobian of the origin of ``frame``: ``(6, dof)`` or ``(N, 6, dof)``."""
        if frame is None and _plain_vectors(self._shape, q) and _finite_vector(q):
            J = self._pin.computeFrameJacobian(
                self.model, self.data, q, self._tool_id, self._world_aligned
            )
            return J if self.dof > 1 else J.reshape(6, 1)  # eigenpy returns (6,) for one column
        q = _as_state(q, "q", self.dof)
        name = self._frame_name(frame)
        if q.ndim == 2:
            return self._batch.jacobian(q, name)
        J = self._pin.computeFrameJacobian(
            self.model, self.data, q, self._frame_ids[name], self._world_aligned
        )
        return J.reshape(6, self.dof)

    # ------------------------------------------------------------------ dynamics
    def _require_dynamics(self, *needs: str) -> None:
        for need in needs:
            reason = self._dynamics_errors.get(need)
            if reason is not None:
                raise ValueError(reason)

    def _states(self, *named) -> list[np.ndarray]:
        states = [_as_state(value, name, self.dof) for name, value in named]
        shapes = {s.shape for s in states}
        if len(shapes) > 1:
            names = ", ".join(name for name, _ in named)
            raise ValueError(f"{names} must have the same shape, got {[s.shape for s in states]}")
        return states

    def _per_configuration(self, function, *states) -> np.ndarray:
        if states[0].ndim == 1:
            return np.array(function(self.model, self.data, *states))
        return np.array([function(self.model, self.data, *row) for row in zip(*states)])

    def rnea(self, q, qd, qdd) -> np.ndarray:
        """Inverse dynamics ``tau = M(q) qdd + C(q, qd) qd + g(q)``: ``(dof,)`` or ``(N, dof)``."""
        if self._dynamics_ready and _plain_vectors(self._shape, q, qd, qdd):
            # A NaN or inf anywhere in the inputs reaches every torque it touches (0 * nan is
            # nan), so a finite result means finite inputs; otherwise the full check reports it.
            tau = self._pin.rnea(self.model, self.data, q, qd, qdd).copy()
            if _finite_vector(tau):
                return tau
        self._require_dynamics("inertials", "gravity")
        q, qd, qdd = self._states(("q", q), ("qd", qd), ("qdd", qdd))
        if q.ndim == 2 and q.shape[0] >= 64:
            return self._rnea_in_parallel(q, qd, qdd)
        return self._per_configuration(self._pin.rnea, q, qd, qdd)

    def _rnea_in_parallel(self, q, qd, qdd) -> np.ndarray:
        import os

        threads = max(1, min(os.cpu_count() or 1, 8))
        if self._pool is None or self._pool.size() != threads:
            self._pool = self._pin.ModelPool(self.model, threads)
        tau = np.empty((self.dof, q.shape[0]), order="F")
        self._pin.rneaInParallel(
            threads,
            self._pool,
            np.asfortranarray(q.T),
            np.asfortranarray(qd.T),
            np.asfortranarray(qdd.T),
            tau,
        )
        return tau.T.copy()

    def aba(self, q, qd, tau) -> np.ndarray:
        """Forward dynamics ``qdd = M(q)^-1 (tau - C qd - g)``: ``(dof,)`` or ``(N, dof)``."""
        if self._dynamics_ready and _plain_vectors(self._shape, q, qd, tau):
            qdd = self._pin.aba(self.model, self.data, q, qd, tau).copy()
            if _finite_vector(qdd):
                return qdd
        self._require_dynamics("inertials", "gravity")
        q, qd, tau = self._states(("q", q), ("qd", qd), ("tau", tau))
        return self._per_configuration(self._pin.aba, q, qd, tau)

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space inertia matrix ``M(q)``, symmetric: ``(dof, dof)`` or ``(N, dof, dof)``."""
        self._require_dynamics("inertials")
        (q,) = self._states(("q", q))

        def crba(model, data, q_row):
            M = self._pin.crba(model, data, q_row).reshape(self.dof, self.dof)
            return np.triu(M) + np.triu(M, 1).T

        return self._per_configuration(crba, q)

    def coriolis_matrix(self, q, qd) -> np.ndarray:
        """Coriolis matrix ``C(q, qd)`` with ``C qd`` the velocity-product torques (Pinocchio's)."""
        self._require_dynamics("inertials")
        q, qd = self._states(("q", q), ("qd", qd))

        def coriolis(model, data, q_row, qd_row):
            return self._pin.computeCoriolisMatrix(model, data, q_row, qd_row).reshape(
                self.dof, self.dof
            )

        return self._per_configuration(coriolis, q, qd)

    def gravity(self, q) -> np.ndarray:
        """Generalized gravity torques ``g(q)``: ``(dof,)`` or ``(N, dof)``."""
        self._require_dynamics("inertials", "gravity")
        (q,) = self._states(("q", q))
        return self._per_configuration(self._pin.computeGeneralizedGravity, q)

    def nle(self, q, qd) -> np.ndarray:
        """Nonlinear effects ``C(q, qd) qd + g(q)``: ``(dof,)`` or ``(N, dof)``."""
        self._require_dynamics("inertials", "gravity")
        q, qd = self._states(("q", q), ("qd", qd))
        return self._per_configuration(self._pin.nonLinearEffects, q, qd)
