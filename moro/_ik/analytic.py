"""Closed-form pose inverse kinematics of a numeric robot: its family, limits and verification.

:class:`ClosedForm` wraps the solver of :mod:`moro._ik.closed_forms` for one numeric robot:
``solve`` takes ``(N, 4, 4)`` world tool poses and returns ``(N, 8, 6)`` (NumPy over the
targets, branch ``b`` in row ``b``, NaN rows where a branch has no solution); ``solve_one``
takes one pose and returns the solutions in branch order (the compiled C function of
:func:`~moro._ik.closed_forms.single_target_kernel_source` when a C compiler is there, else the
written Python function of floats, :func:`~moro._ik.closed_forms.single_target_function`: the
same program, the same results to rounding).
Every solution is brought into the joint limits: a revolute angle first into ``[-pi, pi)``,
then, if outside its limits, shifted by the multiple of 2 pi that lands it inside (dropped when
none does); it is then checked by forward kinematics (tool pose within :data:`VERIFY_TOL`).
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from moro._ik.closed_forms import LIMIT_SLACK, TWO_PI, ArrayOps, solver
from moro._ik.families import chain_family
from moro._model.checks import FLOAT64, se3_array
from moro._numeric.batch_kinematics import batch_kinematics, chunks
from moro.adapters.kernel_calls import constant_array
from moro.errors import UnsupportedRobotError

VERIFY_TOL = 1e-9  # m and rad: a branch whose FK misses the target by more is dropped


def _first_of_each(q: np.ndarray) -> np.ndarray:
    """Which rows of ``q`` ``(k, 6)`` differ by more than VERIFY_TOL in some joint from every
    row before them, ``(k,)`` bool."""
    same = (np.abs(q[:, None] - q[None]) <= VERIFY_TOL).all(axis=-1)
    return ~np.tril(same, -1).any(axis=1)


def _entries(targets: np.ndarray) -> tuple:
    """The 12 entries of poses ``(N, 4, 4)`` (rotation rows, then position), ``(N,)`` each."""
    return tuple(targets[:, i, j] for i in range(3) for j in range(3)) + tuple(
        targets[:, i, 3] for i in range(3)
    )


def _narrow_joints(lower: list, upper: list, revolute: list) -> tuple[tuple, tuple]:
    """The joints whose limits do not hold every value the solver gives them (a revolute angle
    in ``[-pi, pi)``), as ``narrow`` of
    :func:`~moro._ik.closed_forms.single_target_function`, and their limits, ``bounds``."""
    narrow = tuple(
        not (turns and low <= -math.pi and high >= math.pi)
        for low, high, turns in zip(lower, upper, revolute)
    )
    bounds = tuple(x for j, pair in enumerate(zip(lower, upper)) if narrow[j] for x in pair)
    return narrow, bounds


def _bounds(lower, upper) -> list[float]:
    """``lower, upper`` of every joint, the ``bounds`` of the compiled kernels."""
    return [float(x) for pair in zip(lower, upper) for x in pair]


_NOT_LOADED = object()


class ClosedForm:
    """The closed-form solver of one numeric robot: family, branches, limits and verification.

    ``solve(T)`` takes world poses of the tool ``(N, 4, 4)`` and returns ``(N, 8, 6)``: every
    branch brought into the joint limits (a revolute angle first into ``[-pi, pi)``, then
    shifted by the multiple of 2 pi that lands it in its limits, if any) and checked by forward
    kinematics (tool pose within :data:`VERIFY_TOL` in m and rad); NaN rows elsewhere.
    """

    def __init__(self, numeric) -> None:
        self.dof = numeric.dof
        self.family = family = chain_family(numeric.chain)
        if family.name is None:
            return
        B = family.geometry.B
        self.solver = solver(family, np.linalg.inv(B[0]), np.linalg.inv(B[6]))
        self.kinematics, self.tool = batch_kinematics(numeric), numeric.chain.tool_frame
        self.lower, self.upper = numeric.joint_limits[:, 0], numeric.joint_limits[:, 1]
        self.revolute = ~np.array(family.geometry.prismatic)
        self._narrow = _narrow_joints(
            self.lower.tolist(), self.upper.tolist(), self.revolute.tolist()
        )
        # the constants of solve_many after the bounds: tolerance, placements, joint kinds (the
        # single-target solve reads the bounds at their head)
        self._geometry = [
            VERIFY_TOL,
            *B[:, :3, :].ravel().tolist(),
            *map(float, family.geometry.prismatic),
        ]
        self._batch_constants = constant_array(_bounds(self.lower, self.upper) + self._geometry)
        self._kernels_loaded = _NOT_LOADED  # the compiled kernels, loaded on first use

    def check_supported(self) -> None:
        """:class:`~moro.errors.UnsupportedRobotError` saying why the robot has no closed form."""
        if self.family.name is None:
            message = f"no closed-form inverse kinematics for this robot: {self.family.reason}"
            expected = "a robot of a closed-form family"
            raise UnsupportedRobotError("robot", self.dof, expected, message)

    def solve(self, targets: np.ndarray, limits: tuple | None = None) -> np.ndarray:
        """The ``(N, 8, 6)`` branches for the world tool poses ``targets`` ``(N, 4, 4)``, in the
        robot's joint limits or in ``limits = (lower, upper)`` (arrays, infinite bounds allowed).

        With a compiler, the compiled single-target program solves each pose and checks each
        branch by its own forward kinematics (``solve_many`` of
        :mod:`moro._ik.source_syntax`); else the driver runs on NumPy arrays, verified by the
        batch kinematics: the same rows to rounding."""
        lower, upper = (self.lower, self.upper) if limits is None else limits
        kernels = self._kernels()
        if kernels is not None:  # the single-target program on each pose, verified, in C
            constants = self._batch_constants
            if limits is not None:
                constants = constant_array(_bounds(lower, upper) + self._geometry)
            return kernels[1](targets, constants)
        with np.errstate(all="ignore"):
            q = self._array_branches(targets, lower, upper)
            reached = self._reaches(q, targets)
        q[~reached] = np.nan
        return q

    def _array_branches(self, targets: np.ndarray, lower, upper) -> np.ndarray:
        """The ``(N, 8, 6)`` branches in the limits by the solver's driver on NumPy arrays."""
        q = np.full((len(targets), 8, 6), np.nan)
        branches = self.solver.branches(_entries(targets), ArrayOps, self.solver.array_stages())
        for slot, values in branches:
            q[:, slot] = np.stack(np.broadcast_arrays(*values), axis=-1)
        return self._into_limits(q, lower, upper)

    def solve_one(
        self, target: np.ndarray, limits: tuple | None = None, verify: bool = True
    ) -> np.ndarray:
        """The solutions for one world tool pose ``(4, 4)`` in the robot's limits (or in
        ``limits = (lower, upper)``), ``(k, 6)`` in branch order (each once).

        With ``verify``, a solve in which a root was a near-double one or an angle free (the
        ``suspect`` of :func:`~moro._ik.closed_forms.single_target_function`) checks every
        solution by forward kinematics; elsewhere each step of the closed form is well
        conditioned (the later joints absorb the rounding of the earlier ones) and the
        solutions are exact to about 1e-12 (m, rad), which the tests check by Pinocchio's
        forward kinematics.
        """
        solved = self._compiled_single_target(target, limits, False)
        if solved is None:
            values, suspect = self._single_target(target, limits)
            solved = np.fromiter(values, float, len(values)).reshape(len(values) // 6, 6), suspect
        return self._distinct(*solved, target, verify)

    def solve_target(self, target: np.ndarray, name: str) -> np.ndarray:
        """:meth:`solve_one` of a ``(4, 4)`` array not checked yet: the compiled kernel checks
        a float64 target itself (``se3_array``'s verdict); any other target, or one it refuses,
        goes through :func:`~moro._model.checks.se3_array`, which raises its errors (naming
        the argument ``name``)."""
        solved = self._compiled_single_target(target, None, False)
        if solved is not None:
            return self._distinct(*solved, target, True)
        return self.solve_one(se3_array(target, name))

    def first_one(self, target: np.ndarray, limits: tuple | None = None) -> np.ndarray | None:
        """The first row of :meth:`solve_one` ``(target, limits, verify=False)``, ``(6,)``, or
        None when it has none: the later branches are not solved."""
        solved = self._compiled_single_target(target, limits, True)
        if solved is not None:
            return solved[0][0] if len(solved[0]) else None
        values, _ = self._single_target(target, limits, first=True)
        return np.array(values) if values else None

    def _distinct(self, q: np.ndarray, suspect: bool, target: np.ndarray, verify: bool):
        """The rows of ``q`` ``(k, 6)`` kept by :meth:`solve_one`: all of them, or, after a
        ``suspect`` solve, each once and (with ``verify``) those reaching ``target``."""
        if suspect and len(q):  # only a double root or a free angle repeats a solution
            q = q[_first_of_each(q)]
            if verify:
                q = q[self._reaches(q[None], target[None])[0]]
        return q

    def _compiled_single_target(
        self, target: np.ndarray, limits: tuple | None, first: bool
    ) -> tuple[np.ndarray, bool] | None:
        """The solutions ``(k, 6)`` in the limits and the ``suspect`` flag from the compiled
        kernel for a pose ``(4, 4)``; None without a kernel, for a pose not of (native)
        float64, or when the kernel refuses it (not finite, not in SE(3))."""
        kernels = self._kernels()
        if kernels is None or target.dtype is not FLOAT64:
            return None
        bounds = self._batch_constants if limits is None else constant_array(_bounds(*limits))
        return kernels[0](target, bounds, first)

    def _kernels(self) -> tuple | None:
        """The solver's compiled kernels (:meth:`~moro._ik.closed_forms._Solver.kernels`),
        loaded on first use."""
        kernels = self._kernels_loaded
        if kernels is _NOT_LOADED:
            kernels = self._kernels_loaded = self.solver.kernels()
        return kernels

    def _single_target(
        self, target: np.ndarray, limits: tuple | None, first: bool = False
    ) -> tuple[list, bool]:
        """The solutions in the limits (a flat list, 6 values each) and the ``suspect`` flag of
        :func:`~moro._ik.closed_forms.single_target_function` for one pose ``(4, 4)``."""
        if limits is None:
            narrow, bounds = self._narrow
        else:
            narrow, bounds = _narrow_joints(
                limits[0].tolist(), limits[1].tolist(), self.revolute.tolist()
            )
        return self.solver.single_target(narrow, first)(target.tolist(), bounds)

    def _into_limits(self, q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """``q`` ``(N, 8, 6)`` with revolute angles in ``[-pi, pi)``, then the joints whose
        limits do not hold that range shifted by 2 pi into them and clipped; NaN rows where a
        joint stays outside its limits (by more than LIMIT_SLACK)."""
        revolute = self.revolute
        q[..., revolute] = np.mod(q[..., revolute] + math.pi, TWO_PI) - math.pi
        narrow = np.flatnonzero(
            _narrow_joints(lower.tolist(), upper.tolist(), revolute.tolist())[0]
        )
        if narrow.size == 0:  # every wrapped angle is inside its limits
            return q
        lower, upper, revolute = lower[narrow], upper[narrow], revolute[narrow]
        values = q[..., narrow]
        shifted = np.where(
            np.isfinite(lower),
            lower + np.mod(values - lower, TWO_PI),
            upper - np.mod(upper - values, TWO_PI),
        )
        values = np.where(revolute & ((values < lower) | (values > upper)), shifted, values)
        inside = (values >= lower - LIMIT_SLACK) & (values <= upper + LIMIT_SLACK)
        q[..., narrow] = np.clip(values, lower, upper)
        q[~inside.all(-1)] = np.nan
        return q

    def _reaches(self, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Whether the tool at each row of ``q`` ``(N, 8, 6)`` is within VERIFY_TOL of target
        (forward kinematics by the batch kernel, element by element: a row's verdict never
        depends on the rows around it)."""
        n, k = q.shape[:2]
        rows_q = q.reshape(n * k, 6)
        reached = np.empty(n * k, dtype=bool)
        for rows in chunks(n * k):
            columns, p = self.kinematics.pose(rows_q[rows], self.tool)
            goal = targets[np.arange(rows.start, rows.stop) // k]  # the target of each row
            position = np.sqrt(((p.T - goal[:, :3, 3]) ** 2).sum(axis=1))
            rotation = np.abs(columns.transpose(2, 1, 0) - goal[:, :3, :3]).max(axis=(1, 2))
            reached[rows] = (position <= VERIFY_TOL) & (rotation <= VERIFY_TOL)
        return reached.reshape(n, k)


_SOLVERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def closed_form(numeric) -> ClosedForm:
    """The :class:`ClosedForm` of a numeric robot, made once and kept while the robot lives."""
    solver_ = _SOLVERS.get(numeric)
    if solver_ is None:
        solver_ = _SOLVERS[numeric] = ClosedForm(numeric)
    return solver_
