"""One numeric view of a robot for the numerical solvers, whichever kind of robot is given.

A :class:`moro.Robot` is evaluated through its Pinocchio model ``robot.numeric(parameters)``.
Any other robot-like object (exposing ``J``, ``qs``, ``dof`` and, for inverse kinematics, ``T``,
``joint_limits``, ``joint_type(i)``, ``z(i)``, ``r_o(i)``) is evaluated from its symbolic
attributes, lambdified once per object and cached while the object lives (the attributes are
assumed not to change). Both views give the same numbers: poses of the tool in the world frame
(4x4), Jacobians 6 x dof with rows ``[vx, vy, vz, wx, wy, wz]`` in world axes, q in rad or m.

The solvers use *tasks* made by a model (:mod:`moro._ik.tasks`): ``evaluate(q) -> (residual,
error, converged)`` and ``jacobian()`` (at the last evaluated q, in the same frame and weighting
as the residual).
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from moro._ik.codebook import PoseCodebook, make_codebook
from moro._ik.tasks import PinocchioPoseTask, PoseTask, PositionTask
from moro._model import checks
from moro._model.dh_rows import variable_candidates
from moro._model.parameters import NumericSubstitution
from moro.errors import InvalidTypeError, InvalidValueError

if TYPE_CHECKING:
    from moro._ik.solvers import JointBox
    from moro.numeric import NumericRobot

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


def check_interface(robot: Any, names: tuple[str, ...], interface: str) -> None:
    """``InvalidTypeError`` naming the attributes of ``names`` that ``robot`` lacks."""
    missing = [name for name in names if not hasattr(robot, name)]
    if missing:
        raise InvalidTypeError(
            "robot",
            robot,
            f"an object with {', '.join(names)}",
            f"robot does not provide the {interface} interface ({', '.join(names)}); "
            f"missing: {', '.join(missing)}",
        )


def check_dimensions(robot: Any, with_pose: bool) -> int:
    """The ``dof`` of a robot-like object; ``InvalidValueError`` unless it is a positive int,
    ``len(qs) == dof``, ``J`` is 6 x dof and (``with_pose``) ``T`` is 4x4."""
    dof = checks.integer(robot.dof, "robot.dof", minimum=1, wrong_type=InvalidValueError)
    count = len(list(robot.qs))
    if count != dof:
        raise InvalidValueError(
            "robot.qs",
            count,
            f"{dof} joint variables",
            f"robot.qs has {count} joint variables but robot.dof is {dof}",
        )
    shape = getattr(robot.J, "shape", None)
    if shape != (6, dof):
        raise InvalidValueError(
            "robot.J",
            shape,
            f"shape (6, {dof})",
            f"robot.J must be 6 x dof = (6, {dof}), got shape {shape}",
        )
    if with_pose and getattr(robot.T, "shape", None) != (4, 4):
        shape = getattr(robot.T, "shape", None)
        raise InvalidValueError(
            "robot.T", shape, "shape (4, 4)", f"robot.T must be a 4x4 transform, got shape {shape}"
        )
    return dof


_CLASSES: list = []  # [Robot, NumericRobot], imported on first use (they import this module)


def _classes() -> list:
    """``[Robot, NumericRobot]`` (a function-level import costs microseconds per call)."""
    if not _CLASSES:
        from moro.core import Robot
        from moro.numeric import NumericRobot

        _CLASSES[:] = [Robot, NumericRobot]
    return _CLASSES


def numeric_robot(robot: Any, parameters: Mapping | None = None) -> NumericRobot:
    """The :class:`~moro.numeric.NumericRobot` a numerical function evaluates ``robot`` with.

    A ``moro.Robot`` gives ``robot.numeric(parameters)`` (which raises "no numerical value" for
    unresolved geometry); a ``NumericRobot`` is used as it is and takes no ``parameters``.
    """
    Robot, NumericRobot = _classes()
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
    robot: Any,
    parameters: Mapping | None,
    names: tuple[str, ...] = IK_INTERFACE,
    interface: str = "inverse-kinematics",
) -> PinocchioModel | SymbolicModel:
    """The numeric model of a ``Robot`` or of a robot-like object (checked against ``names``)."""
    if isinstance(robot, _classes()[0]):
        numeric = robot.numeric(parameters)
        # one PinocchioModel per thread (each on its thread's Pinocchio data), kept with numeric
        cache = _cache_of(numeric)
        models = cache.get("models")
        if models is None:
            models = cache.setdefault("models", threading.local())
        model = getattr(models, "model", None)
        if model is None:
            model = models.model = PinocchioModel(numeric, cache)
        return model
    check_interface(robot, names, interface)
    check_dimensions(robot, with_pose="T" in names)
    return SymbolicModel(robot, parameters)


class PinocchioModel:
    """A ``Robot`` through the Pinocchio engine of its :class:`~moro.numeric.NumericRobot`.

    Poses, positions and Jacobians are those of the tool frame in the world frame; they are the
    engine's hot-call closures over the Pinocchio data of the thread that made this model (no
    extra call on the solvers' hot path): a ``PinocchioModel`` belongs to one thread, and
    :func:`numeric_model` gives every thread its own, which keeps its last pose task.
    """

    def __init__(self, numeric: NumericRobot, shared: dict | None = None) -> None:
        """``shared``: a dict kept with ``numeric`` for what every thread's model shares (the
        pose codebook)."""
        from moro.chain import REVOLUTE

        self.dof = numeric.dof  # no strong reference to numeric: it is the key of this cache
        self._numeric = weakref.ref(numeric)
        self.engine = engine = numeric.engine
        calls = engine.calls  # this thread's closures (a threading.local)
        self.pose = calls.tool_pose
        self.position = calls.tool_position
        self.jacobian = calls.tool_jacobian
        self.position_distances = engine.tool_position_distances
        self.joint_axis_and_origin = engine.joint_axis_and_origin
        self.joint_types = [
            "r" if joint.kind == REVOLUTE else "p" for joint in numeric.chain.joints
        ]
        self.joint_limits = numeric.joint_limits.tolist()
        self.default_box = None  # the checked robot.joint_limits, filled by the IK on first use
        self._shared = {} if shared is None else shared
        self._pose_error = None
        self._pose_task: PinocchioPoseTask | None = None

    def pose_error_kernel(self):
        """The engine's pose-error kernel of the tool on this model's thread, made once: one
        solve at a time runs on a thread, and each solve aims it at its target."""
        if self._pose_error is None:
            self._pose_error = self.engine.tool_pose_error()
        return self._pose_error

    def pose_codebook(self, box: JointBox) -> PoseCodebook | None:
        """The tool-pose codebook (:mod:`moro._ik.codebook`) of the robot's own limits, made on
        first use and shared by the threads; ``None`` for other limits than ``default_box``."""
        if box is not self.default_box:
            return None
        codebook = self._shared.get("pose_codebook")
        if codebook is None:  # two threads may both make it: the same numbers either way
            numeric = self._numeric()  # alive: the caller's robot holds it
            codebook = self._shared["pose_codebook"] = make_codebook(box, numeric.fk)
        return codebook

    def position_task(self, target: np.ndarray, tol: float) -> PositionTask:
        """The position task aimed at the world point ``target`` (m)."""
        return PositionTask(self, target, tol)

    def pose_task(self, target: np.ndarray, weights: tuple, tolerances: tuple) -> PinocchioPoseTask:
        """The pose task aimed at ``target``: the previous solve's, when its weights and
        tolerances are these (a solve on this model's thread ends before the next starts, and
        retargeting resets a task's state), else a new one."""
        task, options = self._pose_task, (weights, tolerances)
        if task is None or task.options != options:
            task = self._pose_task = PinocchioPoseTask(self, weights, tolerances)
        return task.retarget(target)


class SymbolicModel:
    """A robot-like object evaluated from its symbolic ``T``, ``J``, ``z(i)``, ``r_o(i)``.

    Each attribute is lambdified once per object over ``(qs, other symbols)``; ``parameters``
    supply the other symbols (``ValueError`` "no numerical value" for any left without one).
    The joint axis and origin of joint ``i`` are ``z(i-1)`` and ``r_o(i-1)`` (standard DH).
    """

    def __init__(self, robot: Any, parameters: Mapping | None) -> None:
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

    def pose(self, q: np.ndarray) -> np.ndarray:
        return self._evaluate("T", self._build_T, q)

    def position(self, q: np.ndarray) -> np.ndarray:
        return self.pose(q)[:3, 3]

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        return self._evaluate("J", self._build_J, q)

    def position_distances(self, qs: np.ndarray, target: np.ndarray) -> np.ndarray:
        """``||target - p(q)||`` of the tool for every row of ``qs`` (NaN where not finite)."""
        positions = np.array([self.position(q) for q in qs]) - target
        return np.sqrt((positions * positions).sum(axis=1))

    def joint_axis_and_origin(self, q: np.ndarray, i: int) -> tuple[np.ndarray, np.ndarray]:
        """``z(i-1)`` and ``r_o(i-1)`` at ``q`` (world frame), joint ``i`` 1-based."""
        frames = self._evaluate("frames", self._build_frames, q)
        return frames[:, i - 1], frames[:, self.dof + i - 1]

    def pose_codebook(self, box: JointBox) -> None:
        """No codebook: its thousands of poses would each be a SymPy evaluation."""
        return None

    def position_task(self, target: np.ndarray, tol: float) -> PositionTask:
        """The position task aimed at the world point ``target`` (m)."""
        return PositionTask(self, target, tol)

    def pose_task(self, target: np.ndarray, weights: tuple, tolerances: tuple) -> PoseTask:
        """The pose task aimed at the 4x4 world pose ``target``."""
        return PoseTask(self, weights, tolerances).retarget(target)
