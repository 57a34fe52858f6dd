"""Starts of pose inverse kinematics from a codebook of precomputed tool poses.

A codebook is :data:`CODEBOOK_SIZE` joint configurations (rad or m) drawn uniformly within the
joint limits from ``numpy.random.default_rng(CODEBOOK_SEED)`` (:meth:`JointBox.sample_many`:
an unbounded revolute joint in [-pi, pi]), with the world poses of the tool at them. A pose is
compared by its *feature* ``[p, s * R.ravel()]`` (12 numbers, m; :func:`pose_features`): ``p``
the position, ``R`` the rotation matrix, ``s`` = :data:`ROTATION_WEIGHT` times the spread of the
codebook's positions (:func:`rotation_scale`), so that position and orientation count alike
(the batch solver's codebooks, :mod:`moro._ik.batch`, use the same two functions).
The codebook configuration whose feature is nearest (Euclidean) to the target's starts a solve;
the next nearest start its first restarts (:data:`CODEBOOK_STARTS` in all). The seed is fixed:
these starts depend on the target alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from moro._ik.solvers import JointBox

CODEBOOK_SIZE = 4096
# A solve takes at most this many codebook starts (its first attempt and restarts); later
# restarts draw random guesses (restarts.py): in many joints (a 30-joint snake near its
# stretched pose) the nearest poses can all lead into the same dead end.
CODEBOOK_STARTS = 8
CODEBOOK_SEED = 2011
ROTATION_WEIGHT = 0.5
SCORE_COLUMNS = 2048  # codebook poses scored per matrix product (a 131 kB float32 block)
# Scores bounded by this cannot overflow float32 (3.4e38) in any order of summation; the
# rotation entries of a pose (checked SE(3)) are at most 1 in size, counted as at most 2.
QUIET_SCORE_BOUND = 1e37
ROTATION_ENTRY_BOUND = 2.0


def rotation_scale(positions: np.ndarray, weight: float) -> float:
    """The scale ``s`` of the rotation in pose features: ``weight`` times the spread of the
    ``(M, 3)`` ``positions`` (the square root of their summed variances, m); 1.0 when the
    spread is zero or not finite (a single pose, or poses that overflow)."""
    with np.errstate(over="ignore", invalid="ignore"):
        spread = math.sqrt(float(positions.var(axis=0).sum()))
    return weight * spread if spread > 0 and math.isfinite(spread) else 1.0


def pose_features(poses: np.ndarray, scale: float) -> np.ndarray:
    """``(n, 12)`` features ``[p, scale * R.ravel()]`` (m) of ``(n, 4, 4)`` poses."""
    return np.concatenate([poses[:, :3, 3], scale * poses[:, :3, :3].reshape(-1, 9)], axis=1)


class PoseCodebook:
    """Configurations ``(M, dof)`` and the features of their tool poses, ranked by target.

    A target's scores are one float32 product of its flattened 4x4 pose (rows ``[R_i, p_i]``)
    with a ``(16, M)`` matrix (by blocks of :data:`SCORE_COLUMNS` columns) whose rows 0-11 are
    the codebook poses' flattened rows weighted by ``w`` (1 for the position, ``s^2`` for the
    rotation entries), rows 12-14 zero and row 15 ``-|f_c|_w^2 / 2``; the score is
    ``(|f_t|_w^2 - |f_t - f_c|_w^2) / 2``, largest for the nearest pose ``c``. Read-only once
    made: threads may share one.
    """

    def __init__(self, configurations: np.ndarray, poses: np.ndarray) -> None:
        """``configurations`` ``(M, dof)`` and the tool poses at them ``(M, 4, 4)``."""
        self.scale = rotation_scale(poses[:, :3, 3], ROTATION_WEIGHT)
        self.configurations = configurations
        flat = poses[:, :3, :].reshape(len(poses), 12)
        weighted = flat * np.tile([self.scale**2] * 3 + [1.0], 3)
        scoring = np.zeros((16, len(poses)), dtype=np.float32)
        scoring[:12] = weighted.T
        scoring[15] = -0.5 * (flat * weighted).sum(axis=1)
        # |score| <= 16 * (largest |scoring| entry) * (largest |query| entry): target entries
        # below QUIET_SCORE_BOUND / _score_factor keep the float32 cast and every sum finite
        self._score_factor = 16.0 * (1.0 + float(np.abs(scoring).max()))  # NaN: never quiet
        self._scoring = [  # (column range, block): one product over all is several times slower
            (
                start,
                start + SCORE_COLUMNS,
                np.ascontiguousarray(scoring[:, start:][:, :SCORE_COLUMNS]),
            )
            for start in range(0, scoring.shape[1], SCORE_COLUMNS)
        ]

    def scores(self, target: np.ndarray) -> np.ndarray:
        """``(|f_t|^2 - |f_c - f_t|^2) / 2`` (weighted) for every codebook pose ``c`` and the 4x4
        world pose ``target``, ``(M,)`` float32: the larger, the nearer."""
        item = target.item
        largest = max(abs(item(3)), abs(item(7)), abs(item(11)), ROTATION_ENTRY_BOUND)
        if largest * self._score_factor < QUIET_SCORE_BOUND:  # no float32 overflow possible
            return self._scores(target)
        with np.errstate(all="ignore"):  # overflows make non-finite scores: the solve reports
            return self._scores(target)

    def _scores(self, target: np.ndarray) -> np.ndarray:
        """:meth:`scores`, with NumPy's floating-point warnings as the caller set them."""
        query = target.astype(np.float32).ravel()
        query[15] = 1.0
        scores = np.empty(len(self.configurations), dtype=np.float32)
        for start, stop, block in self._scoring:
            np.dot(query, block, out=scores[start:stop])
        return scores

    def starts(self, target: np.ndarray, count: int) -> CodebookStarts:
        """The ``count`` configurations nearest to the 4x4 world pose ``target`` (at most
        :data:`CODEBOOK_STARTS`), nearest first (ranked when first asked for)."""
        return CodebookStarts(self, target, min(count, CODEBOOK_STARTS, len(self.configurations)))


class CodebookStarts:
    """The ``count`` codebook configurations nearest to one target, nearest first (ties by
    index).

    Nothing is computed until :meth:`next` is called; the first is one ``argmax`` of the
    scores, the order of the others is sorted when the second is asked for (most solves
    converge from the first).
    """

    def __init__(self, codebook: PoseCodebook, target: np.ndarray, count: int) -> None:
        self._codebook, self._target, self._count = codebook, target, count
        self._scores: np.ndarray | None = None
        self._order: np.ndarray | None = None
        self._taken = 0

    def next(self) -> np.ndarray | None:
        """The next configuration (a new ``(dof,)`` array), ``None`` once ``count`` were taken."""
        taken = self._taken
        if taken >= self._count:
            return None
        self._taken = taken + 1
        configurations = self._codebook.configurations
        if self._scores is None:
            self._scores = self._codebook.scores(self._target)
        if taken == 0:
            return configurations[int(self._scores.argmax())].copy()
        if self._order is None:
            self._order = _nearest_first(self._scores, self._count)
        return configurations[self._order[taken]].copy()


def _nearest_first(scores: np.ndarray, count: int) -> np.ndarray:
    """Indices of the ``count`` largest ``scores``, largest first, ties by index."""
    if count < len(scores):
        chosen = np.argpartition(-scores, count - 1)[:count]
    else:
        chosen = np.arange(len(scores))
    return chosen[np.lexsort((chosen, -scores[chosen]))]


def make_codebook(box: JointBox, poses: Callable[[np.ndarray], np.ndarray]) -> PoseCodebook:
    """The codebook of the joint limits ``box``, with ``poses(qs)`` the 4x4 world tool poses
    ``(M, 4, 4)`` of configurations ``(M, dof)``.

    A robot whose poses overflow in the scores (links of 1e200 m) gets non-finite scores, and
    its solves start from an arbitrary entry: nothing is reported here, the solve does."""
    configurations = box.sample_many(np.random.default_rng(CODEBOOK_SEED), CODEBOOK_SIZE)
    with np.errstate(all="ignore"):
        return PoseCodebook(configurations, poses(configurations))
