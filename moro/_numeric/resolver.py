"""One numeric view of a robot for the numerical solvers, whichever kind of robot is given.

A :class:`moro.Robot` is evaluated through its Pinocchio model ``robot.numeric(parameters)``.
Any other robot-like object (exposing ``J``, ``qs``, ``dof`` and, for inverse kinematics, ``T``,
``joint_limits``, ``joint_type(i)``, ``z(i)``, ``r_o(i)``) is evaluated from its symbolic
attributes, lambdified once per object and cached while the object lives (the attributes are
assumed not to change). Both views give the same numbers: poses of the tool in the world frame
(4x4), Jacobians 6 x dof with rows ``[vx, vy, vz, wx, wy, wz]`` in world axes, q in rad or m.

The solvers use *tasks* made by a model: ``evaluate(q) -> (residual, error, converged)`` and
``jacobian()`` (at the last evaluated q, in the same frame and weighting as the residual).
"""

from __future__ import annotations

import math
import numbers
import weakref

import numpy as np

from moro._model.dh_rows import variable_candidates
from moro._model.parameters import NumericSubstitution

DIFFERENTIAL_INTERFACE = ("J", "qs", "dof")
IK_INTERFACE = ("dof", "qs", "joint_limits", "T", "J", "joint_type", "r_o", "z")

_CACHES: dict[int, tuple[weakref.ref, dict]] = {}


def _forget(key: int) -> None:
    """Drop the cache of a dead object (the weak-reference callback of :func:`_cache_of`).

    At interpreter shutdown the module's globals may already be ``None`` when the last objects
    die, so the callback holds this function itself and checks ``_CACHES`` before using it.
    """
    caches = _CACHES
    if caches is not None:
        caches.pop(key, None)


def _cache_of(obj) -> dict:
    """A dict living as long as ``obj`` (a fresh, uncached one if ``obj`` has no weak references).

    The cache must not refer to ``obj`` itself, or ``obj`` would live as long as the module.
    """
    key = id(obj)
    entry = _CACHES.get(key)
    if entry is not None and entry[0]() is obj:
        return entry[1]
    cache: dict = {}
    try:
        reference = weakref.ref(obj, lambda _, key=key, forget=_forget: forget(key))
    except TypeError:
        return cache
    _CACHES[key] = (reference, cache)
    return cache


def check_interface(robot, names: tuple[str, ...], interface: str) -> None:
    """``TypeError`` naming the attributes of ``names`` that ``robot`` lacks."""
    missing = [name for name in names if not hasattr(robot, name)]
    if missing:
        raise TypeError(
            f"robot does not provide the {interface} interface ({', '.join(names)}); "
            f"missing: {', '.join(missing)}"
        )


def check_dimensions(robot, with_pose: bool) -> int:
    """The ``dof`` of a robot-like object; ``ValueError`` unless it is a positive int,
    ``len(qs) == dof``, ``J`` is 6 x dof and (``with_pose``) ``T`` is 4x4."""
    dof = robot.dof
    if isinstance(dof, bool) or not isinstance(dof, numbers.Integral) or dof < 1:
        raise ValueError(f"robot.dof must be a positive integer, got {dof!r}")
    count = len(list(robot.qs))
    if count != dof:
        raise ValueError(f"robot.qs has {count} joint variables but robot.dof is {dof}")
    shape = getattr(robot.J, "shape", None)
    if shape != (6, dof):
        raise ValueError(f"robot.J must be 6 x dof = (6, {dof}), got shape {shape}")
    if with_pose and getattr(robot.T, "shape", None) != (4, 4):
        raise ValueError(
            f"robot.T must be a 4x4 transform, got shape {getattr(robot.T, 'shape', None)}"
        )
    return int(dof)


def numeric_robot(robot, parameters=None):
    """The :class:`~moro.numeric.NumericRobot` a numerical function evaluates ``robot`` with.

    A ``moro.Robot`` gives ``robot.numeric(parameters)`` (which raises "no numerical value" for
    unresolved geometry); a ``NumericRobot`` is used as it is and takes no ``parameters``.
    """
    from moro.core import Robot
    from moro.errors import InvalidTypeError, InvalidValueError
    from moro.numeric import NumericRobot

    if isinstance(robot, Robot):
        return robot.numeric(parameters)
    if isinstance(robot, NumericRobot):
        if parameters:
            raise InvalidValueError(
                "parameters",
                parameters,
                "None for a NumericRobot",
                "parameters only apply to a symbolic moro.Robot; a NumericRobot already holds "
                f"numbers, got parameters={parameters!r}",
            )
        return robot
    raise InvalidTypeError(
        "robot",
        robot,
        "a moro.Robot or a NumericRobot",
        f"robot must be a moro.Robot or a NumericRobot, got {type(robot).__name__}",
    )


def numeric_model(
    robot, parameters, names: tuple[str, ...] = IK_INTERFACE, interface: str = "inverse-kinematics"
):
    """The numeric model of a ``Robot`` or of a robot-like object (checked against ``names``)."""
    from moro.core import Robot

    if isinstance(robot, Robot):
        numeric = robot.numeric(parameters)
        cache = _cache_of(numeric)
        if "model" not in cache:
            cache["model"] = PinocchioModel(numeric)
        return cache["model"]
    check_interface(robot, names, interface)
    check_dimensions(robot, with_pose="T" in names)
    return SymbolicModel(robot, parameters)


class _PositionTask:
    """Position residual ``e = target - p(q)`` (world), ``error = ||e||``, converged iff ``< tol``."""

    def __init__(self, model, target: np.ndarray, tol: float):
        self.model, self.target, self.tol = model, target, tol

    def evaluate(self, q):
        self.q = q
        r = self.target - self.model.position(q)
        error = math.sqrt(r.dot(r))
        return r, error, error < self.tol

    def jacobian(self):
        return self.model.jacobian(self.q)[:3]

    def position_distances(self, qs: np.ndarray) -> np.ndarray:
        """``||target - p(q)||`` for every row of ``qs`` (m)."""
        return self.model.position_distances(qs, self.target)


class _PoseTask:
    """Weighted pose residual ``[wp e_p; wo e_o]`` in world axes, ``e_o = log(R_t R^T)``.

    Converged iff ``||e_p|| <= position_tol`` and ``||e_o|| <= orientation_tol``; ``error`` is
    the norm of the weighted residual.
    """

    def __init__(self, model, weights, tolerances):
        import pinocchio as pin

        self.model, self.log3 = model, pin.log3
        self.wp, self.wo = weights
        self.weights = (
            None if (self.wp, self.wo) == (1.0, 1.0) else np.repeat([self.wp, self.wo], 3)
        )
        self.position_tol, self.orientation_tol = tolerances
        # the weighted squared norm of a converged residual is at most this (1e-9 of slack)
        self._bound = (
            (self.wp * self.position_tol) ** 2 + (self.wo * self.orientation_tol) ** 2
        ) * (1 + 1e-9)

    def retarget(self, target: np.ndarray):
        """Aim at the 4x4 pose ``target`` (not copied: the caller's own array); returns self."""
        self.p_target, self.R_target = target[:3, 3], target[:3, :3]
        return self

    def _residual_at(self, q) -> np.ndarray:
        """Unweighted residual at ``q``."""
        T = self.model.pose(q)
        r = np.empty(6)
        r[:3] = self.p_target - T[:3, 3]
        r[3:] = self.log3(self.R_target @ T[:3, :3].T)
        return r

    def _jacobian_at_last(self):
        return self.model.jacobian(self.q)

    def position_distances(self, qs: np.ndarray) -> np.ndarray:
        """``||p_target - p(q)||`` for every row of ``qs`` (m)."""
        return self.model.position_distances(qs, self.p_target)

    def evaluate(self, q):
        self.q = q
        r = self._residual_at(q)
        weighted = r if self.weights is None else r * self.weights
        e2 = weighted.dot(weighted)
        if e2 > self._bound:  # then a half is out of tolerance: skip testing them
            return weighted, math.sqrt(e2), False
        ep, eo = r[:3], r[3:]
        converged = (
            math.sqrt(ep.dot(ep)) <= self.position_tol
            and math.sqrt(eo.dot(eo)) <= self.orientation_tol
        )
        return weighted, math.sqrt(e2), converged

    def jacobian(self):
        J = self._jacobian_at_last()
        return J if self.weights is None else J * self.weights[:, None]


class _PinocchioPoseTask(_PoseTask):
    """:class:`_PoseTask` on Pinocchio, with residual and Jacobian in tool-frame axes.

    Rotating residual and Jacobian by the same ``diag(R, R)`` changes neither their norms nor
    the Newton and LM steps, and saves work: with ``E = T^-1 T_t`` the residual is
    ``[E.translation; log(E.rotation)]`` and the Jacobian is Pinocchio's ``LOCAL`` one.
    """

    def __init__(self, model, weights, tolerances):
        import functools

        import pinocchio as pin

        super().__init__(model, weights, tolerances)
        self._se3 = pin.SE3
        self._model, self._data, self._frame = model.pin_model, model.pin_data, model.frame_id
        self._joint_jacobians, self._placement = pin.computeJointJacobians, pin.updateFramePlacement
        self._frame_jacobian, self._local = pin.getFrameJacobian, pin.ReferenceFrame.LOCAL
        self._concatenate = np.concatenate
        if self.weights is None:  # the common case, in one call each (the solvers' hot path)
            self.evaluate = self._evaluate_unweighted
            self.jacobian = functools.partial(
                pin.getFrameJacobian, self._model, self._data, self._frame, self._local
            )

    def _evaluate_unweighted(self, q):
        """:meth:`evaluate` with unit weights, inlined."""
        self._joint_jacobians(self._model, self._data, q)
        error_pose = self._placement(self._model, self._data, self._frame).actInv(self.M_target)
        r = self._concatenate((error_pose.translation, self.log3(error_pose.rotation)))
        e2 = r.dot(r)
        if e2 > self._bound:
            return r, math.sqrt(e2), False
        ep, eo = r[:3], r[3:]
        converged = (
            math.sqrt(ep.dot(ep)) <= self.position_tol
            and math.sqrt(eo.dot(eo)) <= self.orientation_tol
        )
        return r, math.sqrt(e2), converged

    def retarget(self, target: np.ndarray):
        super().retarget(target)
        self.M_target = self._se3(target)
        return self

    def _residual_at(self, q) -> np.ndarray:
        self._joint_jacobians(self._model, self._data, q)
        error_pose = self._placement(self._model, self._data, self._frame).actInv(self.M_target)
        return self._concatenate((error_pose.translation, self.log3(error_pose.rotation)))

    def _jacobian_at_last(self):
        return self._frame_jacobian(self._model, self._data, self._frame, self._local)


class PinocchioModel:
    """A ``Robot`` through its :class:`~moro.numeric.NumericRobot` (tool frame, world axes)."""

    def __init__(self, numeric):
        from moro.chain import REVOLUTE

        self.dof = numeric.dof  # no reference to numeric itself: it is the key of this cache
        self.pin_model, self.pin_data = numeric.model, numeric.data
        self.frame_id = numeric.model.getFrameId(numeric.chain.tool_frame)
        self.joint_types = [
            "r" if joint.kind == REVOLUTE else "p" for joint in numeric.chain.joints
        ]
        self.joint_limits = numeric.joint_limits.tolist()
        self._local_axes = [np.asarray(joint.axis, dtype=float) for joint in numeric.chain.joints]
        self.default_box = None  # the checked robot.joint_limits, filled by the IK on first use
        self._pose_tasks: dict = {}

    def position(self, q) -> np.ndarray:
        import pinocchio as pin

        pin.forwardKinematics(self.pin_model, self.pin_data, q)
        return pin.updateFramePlacement(self.pin_model, self.pin_data, self.frame_id).translation

    def pose(self, q) -> np.ndarray:
        import pinocchio as pin

        pin.forwardKinematics(self.pin_model, self.pin_data, q)
        return pin.updateFramePlacement(self.pin_model, self.pin_data, self.frame_id).homogeneous

    def position_distances(self, qs: np.ndarray, target: np.ndarray) -> np.ndarray:
        """``||target - p(q)||`` of the tool for every row of ``qs`` (m)."""
        import pinocchio as pin

        model, data, frame = self.pin_model, self.pin_data, self.frame_id
        forward, placement = pin.forwardKinematics, pin.updateFramePlacement
        positions = np.empty((len(qs), 3))
        for k, q in enumerate(qs):
            forward(model, data, q)
            positions[k] = placement(model, data, frame).translation
        positions -= target
        return np.sqrt((positions * positions).sum(axis=1))

    def jacobian(self, q) -> np.ndarray:
        import pinocchio as pin

        return pin.computeFrameJacobian(
            self.pin_model, self.pin_data, q, self.frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )

    def joint_axis_and_origin(self, q, i: int) -> tuple[np.ndarray, np.ndarray]:
        """World axis (unit) and a point on the axis of joint ``i`` (1-based) at ``q``."""
        import pinocchio as pin

        pin.forwardKinematics(self.pin_model, self.pin_data, q)
        placement = self.pin_data.oMi[i]
        return placement.rotation @ self._local_axes[i - 1], placement.translation

    def position_task(self, target, tol):
        return _PositionTask(self, target, tol)

    def pose_task(self, target, weights, tolerances):
        """The pose task aimed at ``target``; one task object per (weights, tolerances) is
        kept and re-aimed, as the solves of one model run one at a time (they share ``data``)."""
        key = (weights, tolerances)
        task = self._pose_tasks.get(key)
        if task is None:
            if len(self._pose_tasks) >= 8:
                self._pose_tasks.clear()
            task = self._pose_tasks[key] = _PinocchioPoseTask(self, weights, tolerances)
        return task.retarget(target)


class SymbolicModel:
    """A robot-like object evaluated from its symbolic ``T``, ``J``, ``z(i)``, ``r_o(i)``.

    Each attribute is lambdified once per object over ``(qs, other symbols)``; ``parameters``
    supply the other symbols (``ValueError`` "no numerical value" for any left without one).
    The joint axis and origin of joint ``i`` are ``z(i-1)`` and ``r_o(i-1)`` (standard DH).
    """

    def __init__(self, robot, parameters):
        self.robot = robot
        self.dof = int(robot.dof)
        self._cache = _cache_of(robot)
        self._substitution = NumericSubstitution(parameters)
        self._values: dict[str, tuple] = {}
        self.default_box = None  # the checked robot.joint_limits, filled by the IK on first use

    def _function(self, name: str, build):
        """The lambdified ``name`` and its parameter values (resolved once)."""
        if name not in self._cache:
            from sympy import Matrix, lambdify

            matrix = Matrix(build())
            qs = list(self.robot.qs)
            symbols = sorted(
                set().union(*(variable_candidates(x) for x in matrix)) - set(qs), key=str
            )
            self._cache[name] = (
                lambdify([qs, symbols], matrix.tolist(), modules="numpy"),
                symbols,
                matrix.shape,
            )
        function, symbols, shape = self._cache[name]
        if name not in self._values:
            values = [self._substitution.number(symbol, str(symbol)) for symbol in symbols]
            self._substitution.raise_if_missing()
            self._values[name] = values
        return function, self._values[name], shape

    def _evaluate(self, name: str, build, q) -> np.ndarray:
        function, values, shape = self._function(name, build)
        with np.errstate(all="ignore"):
            result = np.array(function(np.asarray(q, dtype=float).tolist(), values))
        if np.iscomplexobj(result):
            if np.abs(result.imag).max() > 1e-12:
                return np.full(shape, np.nan)
            result = result.real
        return np.broadcast_to(result.astype(float), shape).copy()

    def resolve(self, names: tuple[str, ...]) -> None:
        """Lambdify ``names`` now, so that missing parameters are reported up front."""
        for name in names:
            self._function(name, getattr(self, f"_build_{name}"))

    def _build_T(self):
        return self.robot.T

    def _build_J(self):
        return self.robot.J

    def _build_frames(self):
        from sympy import Matrix

        columns = [self.robot.z(i) for i in range(self.dof)] + [
            self.robot.r_o(i) for i in range(self.dof)
        ]
        return Matrix.hstack(*(Matrix(c).reshape(3, 1) for c in columns))

    @property
    def joint_types(self) -> list[str]:
        return [str(self.robot.joint_type(i)).strip().lower() for i in range(1, self.dof + 1)]

    @property
    def joint_limits(self) -> list:
        """``robot.joint_limits`` with ``parameters`` substituted into symbolic entries."""
        values = self._substitution.values
        return [
            tuple(x.xreplace(values) if hasattr(x, "xreplace") else x for x in pair)
            if isinstance(pair, (list, tuple))
            else pair
            for pair in self.robot.joint_limits
        ]

    def pose(self, q) -> np.ndarray:
        return self._evaluate("T", self._build_T, q)

    def position(self, q) -> np.ndarray:
        return self.pose(q)[:3, 3]

    def jacobian(self, q) -> np.ndarray:
        return self._evaluate("J", self._build_J, q)

    def position_distances(self, qs: np.ndarray, target: np.ndarray) -> np.ndarray:
        """``||target - p(q)||`` of the tool for every row of ``qs`` (NaN where not finite)."""
        positions = np.array([self.position(q) for q in qs]) - target
        return np.sqrt((positions * positions).sum(axis=1))

    def joint_axis_and_origin(self, q, i: int) -> tuple[np.ndarray, np.ndarray]:
        """``z(i-1)`` and ``r_o(i-1)`` at ``q`` (world frame), joint ``i`` 1-based."""
        frames = self._evaluate("frames", self._build_frames, q)
        return frames[:, i - 1], frames[:, self.dof + i - 1]

    def position_task(self, target, tol):
        return _PositionTask(self, target, tol)

    def pose_task(self, target, weights, tolerances):
        return _PoseTask(self, weights, tolerances).retarget(target)
