"""Vectorised forward kinematics and Jacobians of a chain over a batch of configurations.

For batches NumPy beats a Python loop over Pinocchio calls: every joint costs a few array
operations on ``(N, 3)`` and ``(N, 3, 3)`` arrays. Joint axes are first turned into the z-axis
of their joint frame (the constant rotation is folded into the placements), so a revolute
motion only mixes the x and y columns of the orientation.

Poses are in the world frame; the Jacobian has rows ``[v; w]`` in world axes (Pinocchio's
``LOCAL_WORLD_ALIGNED``) for the origin of the chosen frame.
"""

from __future__ import annotations

import itertools
import math
import threading
import weakref
from collections.abc import Sequence

import numpy as np

from moro.chain import REVOLUTE, Chain


def rotation_taking_z_to(axis: np.ndarray) -> np.ndarray:
    """A 3x3 rotation ``A`` with ``A @ e_z = axis`` (``axis`` a unit vector)."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, axis)
    c = float(z @ axis)
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def _cross_into(out: np.ndarray, a: np.ndarray, b: np.ndarray, scratch: np.ndarray) -> np.ndarray:
    """Cross products of two ``(3, N)`` arrays of column vectors, written into ``out``."""
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        np.multiply(a[j], b[k], out=out[i])
        np.multiply(a[k], b[j], out=scratch)
        out[i] -= scratch
    return out


def _cos_sin_into(buffers: _Buffers, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cos and sin of ``angles`` (dof, N) from the half-angle tangent ``t = tan(angle / 2)``.

    ``cos = (1 - t^2) / (1 + t^2)`` and ``sin = 2 t / (1 + t^2)`` are exact identities and cost a
    few ulps; NumPy's float64 ``tan`` is vectorised where ``cos`` and ``sin`` are not (0.25 ms
    against 1.7 ms for 60,000 angles on this project's machine).
    """
    cosines, sines = buffers.cos_sin
    half_tangent, denominator = buffers.half_angles
    np.multiply(angles, 0.5, out=half_tangent)
    np.tan(half_tangent, out=half_tangent)
    np.multiply(half_tangent, half_tangent, out=denominator)
    np.subtract(1.0, denominator, out=cosines)
    denominator += 1.0
    cosines /= denominator
    np.multiply(half_tangent, 2.0, out=sines)
    sines /= denominator
    return cosines, sines


CHUNK_ROWS = 8192  # batches run by chunks of at most this many rows


def chunks(n: int) -> list[slice]:
    """Row slices of an ``n``-row batch: ``ceil(n / CHUNK_ROWS)`` chunks of near-equal size."""
    count = -(-n // CHUNK_ROWS)
    size = -(-n // count) if count else 0
    return [slice(start, min(start + size, n)) for start in range(0, n, size or 1)]


class _Storage(threading.local):
    """One thread's flat work storage, shared by every :class:`BatchKinematics` of the thread.

    Its size is bounded by :data:`CHUNK_ROWS` rows of the largest chain used (some 7 MB for a
    6-joint chain), whatever the batch size and however many chains: nothing batch-sized stays.
    """

    def __init__(self) -> None:
        self.flat = np.empty(0)
        self.buffers = None


_STORAGE = _Storage()


class _Buffers:
    """Work arrays for a chunk of ``n`` configurations, views of the thread's flat storage.

    Fresh temporaries of this size go through mmap and cost a page fault per 4 KiB on every
    call (about 3,000 faults, 8 ms, for 10,000 UR5 poses); reused storage costs none.
    """

    def __init__(self, n: int, dof: int):
        self.n, self.dof = n, dof
        shapes = [(2, dof, n), (2, dof, n)]
        shapes += [(3, 3, n), (3, n)] * (2 * dof + 1) + [(3, n), (6, dof, n), (n,)]
        counts = [math.prod(shape) for shape in shapes]
        sizes = [-(-count // 8) * 8 for count in counts]  # 64-byte aligned
        if _STORAGE.flat.size < sum(sizes):
            _STORAGE.flat = np.empty(sum(sizes))
        offsets = itertools.accumulate(sizes, initial=0)
        flat = _STORAGE.flat
        views = iter(
            flat[offset : offset + count].reshape(shape)
            for offset, count, shape in zip(offsets, counts, shapes)
        )
        self.cos_sin, self.half_angles = next(views), next(views)
        self.axes = [(next(views), next(views)) for _ in range(dof)]
        self.bodies = [(next(views), next(views)) for _ in range(dof)]
        self.frame = (next(views), next(views))
        self.vector, self.jacobian, self.row = next(views), next(views), next(views)


def _terms(coefficients: np.ndarray) -> tuple[tuple[int, float], ...]:
    """``(j, c_j)`` of the non-zero ``coefficients``: the terms of ``sum_j c_j v_j``."""
    return tuple((j, c) for j, c in enumerate(coefficients.tolist()) if c != 0.0)


class _Placement:
    """A constant placement ``(R, p)`` as the terms of its column sums: column ``k`` of the
    placed rotation is ``sum_j R[j, k] c_j`` of the parent's columns ``c_j``, and the position
    adds ``sum_j p[j] c_j`` (exact zeros of ``R`` and ``p``, common in DH rows, are left out)."""

    def __init__(self, R: np.ndarray, p: np.ndarray):
        self.R, self.p = R, p
        self.column_terms = tuple(_terms(R[:, k]) for k in range(3))
        self.position_terms = _terms(p)


def _combine_into(out: np.ndarray, vectors, terms, scratch: np.ndarray) -> None:
    """``out = sum_j c_j vectors[j]`` over ``terms`` ``(j, c_j)``, in order, element-wise
    (a coefficient 1 or -1 is added or subtracted without a product: the same numbers)."""
    if not terms:
        out.fill(0.0)
        return
    for position, (j, c) in enumerate(terms):
        if position == 0:
            if c == 1.0:
                np.copyto(out, vectors[j])
            else:
                np.multiply(vectors[j], c, out=out)
        elif c == 1.0:
            out += vectors[j]
        elif c == -1.0:
            out -= vectors[j]
        else:
            np.multiply(vectors[j], c, out=scratch)
            out += scratch


class BatchKinematics:
    """Batch FK and Jacobians of ``chain``; configurations are ``(N, dof)`` arrays."""

    def __init__(self, chain: Chain):
        self.revolute = [joint.kind == REVOLUTE for joint in chain.joints]
        self.placements = []  # (R, p) of each joint, axis turned into z
        previous_alignment = np.eye(3)
        alignments = []
        for joint in chain.joints:
            A = rotation_taking_z_to(joint.axis)
            R = previous_alignment.T @ joint.placement[:3, :3] @ A
            p = previous_alignment.T @ joint.placement[:3, 3]
            self.placements.append(_Placement(R, p))
            alignments.append(A)
            previous_alignment = A
        self.frames = {}  # name -> (parent joint, placement in the aligned joint frame)
        for frame in chain.frames:
            A = alignments[frame.parent - 1] if frame.parent > 0 else np.eye(3)
            placement = _Placement(A.T @ frame.placement[:3, :3], A.T @ frame.placement[:3, 3])
            self.frames[frame.name] = (frame.parent, placement)

    def _buffers(self, n: int) -> _Buffers:
        """This thread's work buffers for ``n`` rows (threads never share them)."""
        buffers, dof = _STORAGE.buffers, len(self.placements)
        if buffers is None or buffers.n != n or buffers.dof != dof:
            buffers = _STORAGE.buffers = _Buffers(n, dof)
        return buffers

    @staticmethod
    def _place_into(target, columns, p, placement: _Placement, scratch) -> None:
        """``target`` = the frame placed at ``placement`` in the frame ``(columns, p)``.

        Batches are component-major: ``columns[k, i]`` is the ``(N,)`` array of entry ``(i, k)``
        of the rotations and ``p[i]`` that of the positions, so a placement is four sums of the
        three columns over the whole batch, element by element (a row's numbers never depend on
        the other rows, unlike a BLAS product, whose rounding and threads vary with the size).
        """
        target_columns, target_p = target
        for k, terms in enumerate(placement.column_terms):
            _combine_into(target_columns[k], columns, terms, scratch)
        np.copyto(target_p, p)
        for j, coefficient in placement.position_terms:
            np.multiply(columns[j], coefficient, out=scratch)
            target_p += scratch

    def joint_poses(self, q: np.ndarray) -> tuple[list, list]:
        """World poses of every joint frame before and after its motion, for ``(N, dof)`` q.

        Returns two lists of ``(columns, p)`` pairs, shapes ``(3, 3, N)`` and ``(3, N)``; they
        are work buffers, valid until the next call.
        """
        buffers = self._buffers(q.shape[0])
        cosines, sines = _cos_sin_into(buffers, q.T)
        scratch = buffers.vector
        bodies = []
        for i, placement in enumerate(self.placements):
            columns, p = buffers.axes[i]
            if i == 0:
                columns[...] = placement.R.T[:, :, None]
                p[...] = placement.p[:, None]
            else:
                self._place_into(buffers.axes[i], *bodies[-1], placement, scratch)
            body_columns, body_p = buffers.bodies[i]
            if self.revolute[i]:
                x, y, z = columns
                c, s = cosines[i], sines[i]
                np.multiply(x, c, out=body_columns[0])
                np.multiply(y, s, out=scratch)
                body_columns[0] += scratch
                np.multiply(y, c, out=body_columns[1])
                np.multiply(x, s, out=scratch)
                body_columns[1] -= scratch
                body_columns[2] = z
                bodies.append((body_columns, p))
            else:
                np.multiply(columns[2], q[:, i], out=body_p)
                body_p += p
                bodies.append((columns, body_p))
        return buffers.axes, bodies

    def _frame_pose(self, name: str, bodies, buffers: _Buffers):
        parent, placement = self.frames[name]
        columns, p = buffers.frame
        if parent == 0:
            columns[...] = placement.R.T[:, :, None]
            p[...] = placement.p[:, None]
        else:
            self._place_into(buffers.frame, *bodies[parent - 1], placement, buffers.vector)
        return columns, p

    def poses(self, q: np.ndarray, names: Sequence[str]) -> np.ndarray:
        """``(N, len(names), 4, 4)`` world poses of the named frames (by chunks of rows)."""
        out = np.zeros((q.shape[0], len(names), 4, 4))
        out[:, :, 3, 3] = 1.0
        for rows in chunks(q.shape[0]):
            _, bodies = self.joint_poses(q[rows])
            for k, name in enumerate(names):
                columns, p = self._frame_pose(name, bodies, _STORAGE.buffers)
                out[rows, k, :3, :3] = columns.transpose(2, 1, 0)
                out[rows, k, :3, 3] = p.T
        return out

    def pose(self, q: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose ``(columns, p)`` of frame ``name`` for a chunk of ``n <= CHUNK_ROWS`` rows
        of ``(n, dof)`` q, component-major as :meth:`pose_and_jacobian` gives it (work buffers,
        valid until this thread's next call of a kernel)."""
        _, bodies = self.joint_poses(q)
        return self._frame_pose(name, bodies, _STORAGE.buffers)

    def jacobian(self, q: np.ndarray, name: str) -> np.ndarray:
        """``(N, 6, dof)`` Jacobians of the origin of frame ``name``, rows ``[v; w]``, world axes.

        Component-major work buffers, by chunks of rows; the result is a fresh array.
        """
        out = np.empty((q.shape[0], 6, len(self.placements)))
        for rows in chunks(q.shape[0]):
            out[rows] = self._jacobian_chunk(q[rows], name).transpose(2, 0, 1)
        return out

    def pose_and_jacobian(
        self, q: np.ndarray, name: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World pose and Jacobian of frame ``name`` for a chunk of ``n <= CHUNK_ROWS`` rows of
        ``(n, dof)`` q, in one pass over the joints, component-major.

        Returns ``(columns, p, J)``: ``columns[k, i]`` the ``(n,)`` entries ``(i, k)`` of the
        rotations, ``p`` ``(3, n)`` the positions (m), ``J`` ``(6, dof, n)`` the Jacobians
        (rows ``[v; w]``, world axes). They are this thread's work buffers, valid until its
        next call of a kernel: copy what must outlive it.
        """
        J = self._jacobian_chunk(q, name)
        columns, p = _STORAGE.buffers.frame
        return columns, p, J

    def _jacobian_chunk(self, q: np.ndarray, name: str) -> np.ndarray:
        """Component-major ``(6, dof, n)`` Jacobians of a chunk (a work buffer)."""
        axes, bodies = self.joint_poses(q)
        buffers = _STORAGE.buffers
        _, point = self._frame_pose(name, bodies, buffers)
        J = buffers.jacobian  # component-major (6, dof, N): contiguous rows per entry
        J.fill(0.0)
        lever = buffers.vector
        for i in range(self.frames[name][0]):
            columns, p_joint = axes[i]
            z = columns[2]
            if self.revolute[i]:
                np.subtract(point, p_joint, out=lever)
                _cross_into(J[:3, i], z, lever, buffers.row)
                J[3:, i] = z
            else:
                J[:3, i] = z
        return J


NEAR_PI = 1e-3  # below this 2 sin(theta), log(R) takes its axis from the symmetric part of R


_KERNELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # numeric -> BatchKinematics


def batch_kinematics(numeric) -> BatchKinematics:
    """The :class:`BatchKinematics` of a numeric robot's chain, made once (some 4 ms) and kept
    while the robot lives (it holds the chain, not the robot)."""
    kernel = _KERNELS.get(numeric)
    if kernel is None:
        kernel = _KERNELS[numeric] = BatchKinematics(numeric.chain)
    return kernel


def rotation_log_columns(target_columns: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """Rotation vectors ``log(R_t R^T)`` (world axes, rad) of ``n`` pairs, ``(3, n)``.

    Both arguments are component-major ``(3, 3, n)``: ``columns[k, i]`` is entry ``(i, k)`` of
    ``R`` (as :meth:`BatchKinematics.pose_and_jacobian` gives them). With ``E = R_t R^T``,
    ``v = vee(E - E^T) = 2 sin(theta) a`` and ``theta = atan2(|v|, trace(E) - 1)``; the result is
    ``theta a``, from the symmetric part of ``E`` where ``theta`` is within 5e-4 of pi.
    Every step is element-wise, so a row's result does not depend on the others.
    """
    E = target_columns[0][:, None] * columns[0][None, :]
    E += target_columns[1][:, None] * columns[1][None, :]
    E += target_columns[2][:, None] * columns[2][None, :]  # E[a, b] = (R_t R^T)[a, b]
    v = np.stack([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    norm = np.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    cosine_term = E[0, 0] + E[1, 1] + E[2, 2] - 1.0  # 2 cos(theta)
    theta = np.arctan2(norm, cosine_term)
    small = norm < 1e-8
    factor = np.divide(theta, norm, out=0.5 + theta * theta / 12.0, where=~small)
    log = v * factor
    near_pi = (norm < NEAR_PI) & (cosine_term < 0)
    if near_pi.any():
        log[:, near_pi] = _log_near_pi(E[:, :, near_pi], v[:, near_pi], theta[near_pi])
    return log


def _log_near_pi(E: np.ndarray, v: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``log`` of rotations ``E`` ``(3, 3, m)`` by nearly pi: ``(E + E^T) / 2 = cos(theta) I +
    (1 - cos(theta)) a a^T``; the column of its largest diagonal entry gives ``a``, and ``v``
    (``2 sin(theta) a``) its sign."""
    symmetric = 0.5 * (E + E.transpose(1, 0, 2))
    cosine = np.cos(theta)
    outer = (symmetric - cosine * np.eye(3)[:, :, None]) / (1.0 - cosine)
    pick = np.argmax(np.stack([outer[0, 0], outer[1, 1], outer[2, 2]]), axis=0)
    rows = np.arange(pick.size)
    column = outer[:, pick, rows]  # (3, m): a * a[pick]
    axis = column / np.sqrt(np.maximum(outer[pick, pick, rows], 1e-300))
    sign = np.where((axis * v).sum(axis=0) < 0, -1.0, 1.0)
    return axis * sign * theta
