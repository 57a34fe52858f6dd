"""The inverse-kinematics tasks: what a solver drives to zero, its error and its Jacobian.

A task is made by a numeric model (:mod:`moro._numeric.resolver`) and offers
``evaluate(q) -> (residual, error, converged)`` and ``jacobian()`` (at the last evaluated ``q``,
in the same frame and weighting as the residual), ``position_distances(qs)`` (m, for ranking
restart guesses) and, for pose tasks, ``retarget(target)``. Positions are world coordinates in
m, orientations rotation vectors in rad, q in rad or m. A task holds the state of one solve (its
target, its last ``q``, a Pinocchio kernel on the solving thread's data): a solve uses one from
its start to its end, in one thread (a Pinocchio model aims its last pose task at the next
target of its thread with ``retarget``).
"""

from __future__ import annotations

import math

import numpy as np

_ROTATION_LOG: list = []  # the adapter's rotation_log, imported on first use (loads Pinocchio)


def _rotation_log():
    """The adapter's ``rotation_log`` (a function-level import costs microseconds per call)."""
    if not _ROTATION_LOG:
        from moro.adapters.pinocchio import rotation_log

        _ROTATION_LOG.append(rotation_log)
    return _ROTATION_LOG[0]


class PositionTask:
    """Position residual ``e = target - p(q)`` (world, m), ``error = ||e||``, converged iff
    ``error < tol``."""

    def __init__(self, model, target: np.ndarray, tol: float) -> None:
        self.model, self.target, self.tol = model, target, tol

    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, float, bool]:
        """Residual ``(3,)``, its norm (m) and whether it is below ``tol``."""
        self.q = q
        r = self.target - self.model.position(q)
        error = math.sqrt(r.dot(r))
        return r, error, error < self.tol

    def jacobian(self) -> np.ndarray:
        """Position rows of the geometric Jacobian at the last evaluated ``q``, ``(3, dof)``."""
        return self.model.jacobian(self.q)[:3]

    def position_distances(self, qs: np.ndarray) -> np.ndarray:
        """``||target - p(q)||`` for every row of ``qs`` (m)."""
        return self.model.position_distances(qs, self.target)


class PoseTask:
    """Weighted pose residual ``[wp e_p; wo e_o]`` in world axes, ``e_o = log(R_t R^T)``.

    Converged iff ``||e_p|| <= position_tol`` and ``||e_o|| <= orientation_tol``; ``error`` is
    the norm of the weighted residual.
    """

    def __init__(
        self, model, weights: tuple[float, float], tolerances: tuple[float, float]
    ) -> None:
        self.model, self.log3 = model, _rotation_log()
        self.options = (weights, tolerances)
        self.wp, self.wo = weights
        self.weights = (
            None if (self.wp, self.wo) == (1.0, 1.0) else np.repeat([self.wp, self.wo], 3)
        )
        self.position_tol, self.orientation_tol = tolerances
        # the weighted squared norm of a converged residual is at most this (1e-9 of slack)
        self.bound = (
            (self.wp * self.position_tol) ** 2 + (self.wo * self.orientation_tol) ** 2
        ) * (1 + 1e-9)

    def retarget(self, target: np.ndarray) -> PoseTask:
        """Aim at the 4x4 pose ``target`` (not copied: the caller's own array); returns self."""
        self.target_pose = target
        self.p_target, self.R_target = target[:3, 3], target[:3, :3]
        return self

    def _residual_at(self, q: np.ndarray) -> np.ndarray:
        """Unweighted residual at ``q``."""
        T = self.model.pose(q)
        r = np.empty(6)
        r[:3] = self.p_target - T[:3, 3]
        r[3:] = self.log3(self.R_target @ T[:3, :3].T)
        return r

    def _jacobian_at_last(self) -> np.ndarray:
        return self.model.jacobian(self.q)

    def _converged(self, r: np.ndarray) -> bool:
        """Whether both halves of the unweighted residual ``r`` are within tolerance."""
        ep, eo = r[:3], r[3:]
        return (
            math.sqrt(ep.dot(ep)) <= self.position_tol
            and math.sqrt(eo.dot(eo)) <= self.orientation_tol
        )

    def position_distances(self, qs: np.ndarray) -> np.ndarray:
        """``||p_target - p(q)||`` for every row of ``qs`` (m)."""
        return self.model.position_distances(qs, self.target_pose[:3, 3])

    def evaluate(self, q: np.ndarray) -> tuple[np.ndarray, float, bool]:
        """Weighted residual ``(6,)``, its norm and whether both tolerances are met."""
        self.q = q
        r = self._residual_at(q)
        weighted = r if self.weights is None else r * self.weights
        e2 = weighted.dot(weighted)
        # beyond the bound a half is out of tolerance: skip testing them
        return weighted, math.sqrt(e2), e2 <= self.bound and self._converged(r)

    def jacobian(self) -> np.ndarray:
        """Weighted Jacobian of the residual at the last evaluated ``q``, ``(6, dof)``."""
        J = self._jacobian_at_last()
        return J if self.weights is None else J * self.weights[:, None]


class PinocchioPoseTask(PoseTask):
    """:class:`PoseTask` on Pinocchio, with residual and Jacobian in tool-frame axes.

    Rotating residual and Jacobian by the same ``diag(R, R)`` changes neither their norms nor
    the Newton and LM steps, and saves work: with ``E = T^-1 T_t`` the residual is
    ``[E.translation; log(E.rotation)]`` and the Jacobian is Pinocchio's ``LOCAL`` one (the
    kernel :class:`~moro.adapters.pinocchio.PoseErrorKernel` of ``model.engine``, on the calling
    thread's Pinocchio data).
    """

    def __init__(
        self, model, weights: tuple[float, float], tolerances: tuple[float, float]
    ) -> None:
        super().__init__(model, weights, tolerances)
        self._kernel = model.pose_error_kernel()
        self._residual_at = self._kernel.residual
        self._jacobian_at_last = self._kernel.local_jacobian
        if self.weights is None:  # the common case, in one call each (the solvers' hot path)
            self.evaluate = self._evaluate_unweighted
            self.jacobian = self._kernel.local_jacobian

    def _evaluate_unweighted(self, q: np.ndarray) -> tuple[np.ndarray, float, bool]:
        """:meth:`evaluate` with unit weights, inlined."""
        r = self._residual_at(q)
        e2 = r.dot(r)
        return r, math.sqrt(e2), e2 <= self.bound and self._converged(r)

    def retarget(self, target: np.ndarray) -> PinocchioPoseTask:
        """Aim at the 4x4 pose ``target`` (not copied); returns self. The engine kernel is
        aimed at it by the first residual (a solve on the compiled kernel never asks for one);
        the residuals never read ``p_target`` and ``R_target``, so they are not kept."""
        self.target_pose = target
        self._residual_at = self._aimed_residual
        return self

    def _aimed_residual(self, q: np.ndarray) -> np.ndarray:
        """The first residual after :meth:`retarget`: aim the engine kernel, then evaluate."""
        self._kernel.retarget(self.target_pose)
        self._residual_at = self._kernel.residual
        return self._residual_at(q)
