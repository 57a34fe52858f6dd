"""The ``Robot`` facade: a serial manipulator described by Denavit-Hartenberg rows.

``Robot(*rows, convention="standard", base=None, tool=None)`` with rows
``(a, alpha, d, theta[, joint_type])``. Standard DH: ``T_i^{i-1} = Rz(theta) Tz(d) Tx(a)
Rx(alpha)``; modified (Craig) DH: ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, where row i carries the
``a`` and ``alpha`` of the previous link. ``base`` places frame {0} in the world frame and
``tool`` places the tool frame in {n}; both default to the identity, so the world frame is {0}.
Every pose, axis and Jacobian of the robot is expressed in the world frame.

The facade checks its arguments and delegates: kinematics to
:class:`~moro._symbolic.robot_kinematics.RobotKinematics` (fixed once the robot is built),
dynamics to :class:`~moro._symbolic.dynamics.SymbolicDynamics` and numbers to the numeric
robot. Derived models (the dynamics and the numeric robots) live in one cache that is dropped
whenever a dynamic parameter, the joint limits or the continuous joints are set.
"""

from __future__ import annotations

import copy
import math
import threading
import warnings
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

from sympy import Eq, Expr, ImmutableMatrix, Matrix, Symbol, pi

from moro._display.robot_display import dh_table_html, dh_table_latex
from moro._model import checks
from moro._model.angles import snapped_transform
from moro._model.dh_columns import rows_from_columns
from moro._model.dh_geometry import CONVENTIONS
from moro._model.dh_rows import DHRow, parse_rows
from moro._model.dynamic_parameters import DynamicParameters
from moro._symbolic.base_parameters import BaseParameters
from moro._symbolic.dynamics import SymbolicDynamics
from moro._symbolic.regressor import DynamicRegressorExpression
from moro._symbolic.rnea import InverseDynamicsExpression
from moro._symbolic.robot_kinematics import RobotKinematics
from moro._symbolic.subexpression_forms import SubexpressionForm
from moro.abc import t
from moro.errors import InvalidValueError

__all__ = ["Robot"]

FORMS = ("expanded", "cse")  # the forms of the symbolic M, C and G


def _form(form: Any) -> str:
    """``form`` checked: ``"expanded"`` or ``"cse"``."""
    return checks.choice(form, "form", FORMS, wrong_type=InvalidValueError)


_NUMERIC_CACHE_LOCK = threading.Lock()
NUMERIC_CACHE_SIZE = 32  # numeric models kept per robot, most recently used parameter sets


class Robot:
    """A serial robot manipulator with a symbolic (SymPy) kinematic and dynamic model.

    Parameters
    ----------
    *rows : tuple
        DH rows ``(a, alpha, d, theta)`` or ``(a, alpha, d, theta, joint_type)``, joint type
        ``"r"`` (revolute, variable in ``theta``) or ``"p"`` (prismatic, variable in ``d``);
        entries are finite real numbers or real SymPy expressions.
    convention : str
        ``"standard"`` (classic DH, default) or ``"modified"`` (Craig).
    base, tool : 4x4 matrix, optional
        Homogeneous transforms (SymPy or numeric): frame {0} in the world frame and the tool
        frame in {n}. Identity by default.
    joint_names : sequence of str, optional
        Distinct names of the joints, default ``joint1 .. jointn``.

    Raises
    ------
    InvalidValueError, InvalidTypeError
        For a bad row (naming the row and entry), convention, transform or joint names.
    """

    def __init__(
        self,
        *rows: Any,
        convention: str = "standard",
        base: Any = None,
        tool: Any = None,
        joint_names: Any = None,
    ) -> None:
        self._rows: tuple[DHRow, ...] = tuple(parse_rows(rows))
        self._convention = checks.choice(
            convention, "convention", CONVENTIONS, wrong_type=InvalidValueError
        )
        self._kinematics = self._kinematics_with(base, tool)
        if joint_names is None:
            self._joint_names = tuple(f"joint{i}" for i in range(1, self.dof + 1))
        else:
            self._joint_names = checks.names(joint_names, self.dof, "joint_names")
        self._joint_limits: tuple | None = None
        self._continuous_joints: tuple[int, ...] = ()
        self._velocity_limits = self._effort_limits = (math.inf,) * self.dof
        self._meshes: tuple = ()
        self._qis_range = None
        self._parameters = DynamicParameters(self.dof)
        self._derived: dict = {}  # the dynamics and the numeric models; see _invalidate

    def _kinematics_with(self, base: Any, tool: Any) -> RobotKinematics:
        """The symbolic kinematics of this robot's rows with ``base`` and ``tool`` checked (free
        of joint variables) and their angles snapped (:mod:`moro._model.angles`)."""
        variables = {row.variable for row in self._rows}
        return RobotKinematics(
            self._rows,
            self._convention,
            snapped_transform(checks.symbolic_transform(base, "base", variables)),
            snapped_transform(checks.symbolic_transform(tool, "tool", variables)),
        )

    def _invalidate(self) -> None:
        """Drop the derived models (a dynamic parameter, a limit or continuous joints changed)."""
        self._derived.clear()

    @property
    def _dynamics(self) -> SymbolicDynamics:
        if "dynamics" not in self._derived:
            self._derived["dynamics"] = SymbolicDynamics(
                self._kinematics, self._parameters, str(self)
            )
        return self._derived["dynamics"]

    def _link(self, i: Any) -> int:
        return checks.index(i, self.dof, "link")

    def _joint(self, i: Any) -> int:
        return checks.index(i, self.dof, "joint")

    # ------------------------------------------------------------------ structure
    @property
    def dof(self) -> int:
        """Number of joints (one per DH row)."""
        return len(self._rows)

    @property
    def qs(self) -> list:
        """Joint variables in row order (a new list)."""
        return [row.variable for row in self._rows]

    @property
    def joint_types(self) -> list[str]:
        """Joint types ``"r"``/``"p"`` in row order (a new list)."""
        return [row.joint_type for row in self._rows]

    @property
    def convention(self) -> str:
        """``"standard"`` or ``"modified"`` DH."""
        return self._convention

    @property
    def base(self) -> ImmutableMatrix:
        """4x4 pose of frame {0} in the world frame."""
        return self._kinematics.base

    @property
    def tool(self) -> ImmutableMatrix:
        """4x4 pose of the tool frame in frame {n}."""
        return self._kinematics.tool

    @property
    def joint_names(self) -> list[str]:
        """Joint names in row order (a new list)."""
        return list(self._joint_names)

    @property
    def dh_rows(self) -> tuple[DHRow, ...]:
        """The parsed rows (immutable), with joint type and joint variable."""
        return self._rows

    def joint_type(self, i: int) -> str:
        """Type ``"r"`` or ``"p"`` of joint ``i``.

        Parameters
        ----------
        i : int
            Joint index, 1 to dof.

        Returns
        -------
        str

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        """
        return self._rows[self._joint(i) - 1].joint_type

    def q(self, i: int) -> Expr:
        """Joint variable of joint ``i`` (1 to dof).

        Parameters
        ----------
        i : int
            Joint index, 1 to dof.

        Returns
        -------
        Expr

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        """
        return self._rows[self._joint(i) - 1].variable

    def q_dot(self, i: int) -> Expr:
        """Time derivative ``q(i).diff(t)`` of joint variable ``i``.

        Parameters
        ----------
        i : int
            Joint index, 1 to dof.

        Returns
        -------
        Expr

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        """
        return self.q(i).diff(t)

    @property
    def dh_parameters(self) -> list[tuple]:
        """The rows as 4-tuples ``(a, alpha, d, theta)`` (a new list)."""
        return [row.entries for row in self._rows]

    @property
    def dh_table(self) -> Matrix:
        """``(dof+1) x 5`` Matrix: header ``i, a_i, alpha_i, d_i, theta_i``, a row per joint."""
        header = [Symbol(name) for name in ("i", "a_i", "alpha_i", "d_i", "theta_i")]
        return Matrix([header] + [[k, *row.entries] for k, row in enumerate(self._rows, start=1)])

    @property
    def Ts(self) -> list[Matrix]:
        """Per-row 4x4 transforms ``T_i^{i-1}`` (fresh copies)."""
        return [Matrix(T) for T in self._kinematics.row_transforms]

    # ------------------------------------------------------------------ kinematics
    def T_i0(self, i: int) -> ImmutableMatrix:
        """4x4 pose of frame {i} in the world frame; ``T_i0(0)`` is ``base``.

        Parameters
        ----------
        i : int
            Frame index, 0 to dof.

        Returns
        -------
        ImmutableMatrix, shape (4, 4)

        Raises
        ------
        InvalidTypeError
            When ``i`` is not an integer.
        InvalidValueError
            When ``i`` is outside ``0..dof``.
        """
        return self._kinematics.frame_pose(checks.frame_index(i, self.dof))

    @property
    def T(self) -> ImmutableMatrix:
        """4x4 pose of the tool frame in the world frame (``T_i0(dof)`` without a tool)."""
        return self._kinematics.tool_pose

    def T_ij(self, i: int, j: int) -> Matrix:
        """4x4 pose of frame {i} expressed in frame {j}.

        Parameters
        ----------
        i, j : int
            Frame indices, 0 to dof.

        Returns
        -------
        Matrix, shape (4, 4)

        Raises
        ------
        InvalidTypeError, InvalidValueError
            As :meth:`T_i0`.
        """
        return self._kinematics.relative_pose(
            checks.frame_index(i, self.dof), checks.frame_index(j, self.dof)
        )

    def R_i0(self, i: int) -> Matrix:
        """3x3 orientation of frame {i} (0 to dof) in the world frame.

        Parameters
        ----------
        i : int
            Frame index, 0 to dof.

        Returns
        -------
        Matrix, shape (3, 3)

        Raises
        ------
        InvalidTypeError
            When ``i`` is not an integer.
        InvalidValueError
            When ``i`` is outside ``0..dof``.
        """
        return Matrix(self.T_i0(i)[:3, :3])

    def z(self, i: int) -> Matrix:
        """3x1 z-axis of frame {i} (0 to dof) in the world frame.

        Parameters
        ----------
        i : int
            Frame index, 0 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError
            When ``i`` is not an integer.
        InvalidValueError
            When ``i`` is outside ``0..dof``.
        """
        return Matrix(self.T_i0(i)[:3, 2])

    def r_o(self, i: int) -> Matrix:
        """3x1 origin of frame {i} (0 to dof) in the world frame.

        Parameters
        ----------
        i : int
            Frame index, 0 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError
            When ``i`` is not an integer.
        InvalidValueError
            When ``i`` is outside ``0..dof``.
        """
        return Matrix(self.T_i0(i)[:3, 3])

    def joint_axis(self, j: int) -> Matrix:
        """3x1 unit axis of joint ``j`` (1 to dof) in the world frame (``z(j-1)`` in standard DH).

        Parameters
        ----------
        j : int
            Joint index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``j``.
        """
        return self._kinematics.joint_axis(self._joint(j))

    def joint_origin(self, j: int) -> Matrix:
        """3x1 point on the axis of joint ``j`` (``r_o(j-1)`` in standard DH), world frame.

        Parameters
        ----------
        j : int
            Joint index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``j``.
        """
        return self._kinematics.joint_origin(self._joint(j))

    @property
    def J(self) -> ImmutableMatrix:
        """6xn geometric Jacobian of the tool point, rows ``[vx, vy, vz, wx, wy, wz]``, world."""
        return self._kinematics.tool_jacobian

    def J_point(self, point: Any, i: int) -> Matrix:
        """6xn Jacobian of ``point`` rigidly attached to link ``i``, rows ``[v; w]``, world axes.

        Parameters
        ----------
        point : 3-vector
            The point in frame {i}.
        i : int
            Link index, 1 to dof; columns ``j > i`` are zero.

        Returns
        -------
        Matrix, shape (6, dof)

        Raises
        ------
        InvalidValueError
            When ``point`` does not have three finite real components.
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        """
        i = self._link(i)
        return self._kinematics.link_point_jacobian(checks.three_vector(point, "point"), i)

    # ------------------------------------------------------------------ numeric model
    def numeric(self, parameters: Any = None) -> Any:
        """The Pinocchio-backed :class:`~moro.numeric.NumericRobot` under ``parameters``.

        Parameters
        ----------
        parameters : mapping, optional
            Non-joint symbols (lengths, masses, ``g``) to numbers; joint variables are ignored.

        Returns
        -------
        NumericRobot
            Cached for the last ``NUMERIC_CACHE_SIZE`` parameter sets, until a dynamic
            parameter or a limit is set.

        Raises
        ------
        InvalidTypeError, InvalidValueError
            For a bad ``parameters`` mapping; ``MissingParameterError`` (a ``ValueError``)
            when the geometry keeps a symbol without a value.
        """
        if parameters is None:  # the common call: its model is kept aside, found in one look-up
            model = self._derived.get("numeric_default")
            if model is not None:
                return model
        from moro._model.parameters import checked_parameters

        joint_variables = set(self.qs)
        values = {
            k: v for k, v in checked_parameters(parameters).items() if k not in joint_variables
        }
        key = frozenset(values.items())
        with _NUMERIC_CACHE_LOCK:  # threads share the cache: look up, build and evict as one step
            models = self._derived.setdefault("numeric", OrderedDict())
            model = models.get(key)
            if model is None:
                from moro._model.robot_chain import robot_chain
                from moro.numeric import NumericRobot

                model = models[key] = NumericRobot(*robot_chain(self, values))
                if len(models) > NUMERIC_CACHE_SIZE:
                    models.popitem(last=False)
            else:
                models.move_to_end(key)
            if not values:
                self._derived["numeric_default"] = model
            return model

    @property
    def ik_family(self) -> str | None:
        """The closed-form IK family: ``"spherical_wrist"``, ``"three_parallel"`` or ``None``.

        See :func:`moro.inverse_kinematics.ik_family` (which takes ``parameters`` for symbolic
        geometry; this property uses none).

        Raises
        ------
        MissingParameterError
            When the geometry keeps a symbol without a value.
        """
        from moro.inverse_kinematics import ik_family

        return ik_family(self)

    def to_urdf(self, path: Any = None, *, parameters: Any = None, name: str | None = None) -> str:
        """URDF text of this robot, also written to ``path`` if given (see :mod:`moro.urdf`).

        Parameters
        ----------
        path : str or path-like, optional
            File to write (atomically).
        parameters : mapping, optional
            Values of the non-joint symbols.
        name : str, optional
            The URDF robot name.

        Returns
        -------
        str

        Raises
        ------
        ValueError
            When a symbol is left without a value or an argument is invalid.
        """
        from moro._io.urdf_conversion import robot_to_urdf

        return robot_to_urdf(self, path, parameters=parameters, name=name)

    def interact(self, q0: Any = None, *, parameters: Any = None, **options: Any) -> Any:
        """ipywidgets sliders for the joint values, redrawing a Matplotlib view (a notebook).

        See :func:`moro.visualization.interact.interact`: one slider per joint over its limits
        (rad or m), the picture in world frame, z up, metres.

        Parameters
        ----------
        q0 : array_like, shape (dof,), optional
            Start configuration within the joint limits; zero by default.
        parameters : mapping, optional
            Values of the non-joint symbols (link lengths, ...).
        **options
            ``figsize``, ``view_init``, ``style``, ``continuous_update``.

        Returns
        -------
        JointSliders

        Raises
        ------
        ImportError
            When ipywidgets (the extra ``widgets``) is not installed.
        InvalidTypeError, InvalidValueError
            For a bad ``q0``, ``parameters`` or option.
        """
        from moro.visualization.interact import interact

        return interact(self, q0, parameters=parameters, **options)

    def to_mjcf(self, path: Any = None, *, parameters: Any = None, name: str | None = None) -> str:
        """MJCF (MuJoCo XML) text of this robot, also written to ``path`` if given.

        One body per joint (``link1``..``link{n}``, the base transform in ``link1``'s ``pos``
        and ``quat``), hinge or slide joints with the joint limits as ``range``, ``armature``,
        ``damping`` (viscous friction), ``frictionloss`` (Coulomb friction) and
        ``actuatorfrcrange`` (effort limit) where set, explicit inertials, sites ``frame0``..
        ``frame{n}`` and ``tool``, the robot's gravity; SI units, radians. Massless links get
        a negligible mass (MuJoCo needs one); the MJCF page of the user guide has the details.

        Parameters
        ----------
        path : str or path-like, optional
            File to write (atomically).
        parameters : mapping, optional
            Values of the non-joint symbols.
        name : str, optional
            The model name (default ``"moro_robot"``).

        Returns
        -------
        str

        Raises
        ------
        ValueError
            When a symbol is left without a value (``MissingParameterError``), an argument is
            invalid, a joint is locked (``lower == upper``) or a link's inertia breaks the
            triangle inequality MuJoCo demands.
        """
        from moro._io.mjcf import robot_to_mjcf

        return robot_to_mjcf(self, path, parameters=parameters, name=name)

    def generate_code(
        self,
        path: Any,
        functions: Any = ("T", "J", "M", "C", "G", "rnea", "regressor"),
        language: str = "numpy",
        *,
        parameters: Any = None,
    ) -> tuple:
        """Write ``functions`` as a standalone NumPy module or C file (see :mod:`moro.codegen`).

        Parameters
        ----------
        path : str or path-like
            A ``.py`` module (``"numpy"``) or a ``.c`` file (``"c"``, its ``.h`` beside it).
        functions : sequence of str
            Among ``T``, ``J``, ``M``, ``C``, ``G``, ``rnea``, ``regressor``, each once.
        language : str
            ``"numpy"`` (arrays ``(dof,)`` or ``(N, dof)``) or ``"c"`` (C99, row-major outputs).
        parameters : mapping, optional
            Numbers for every non-joint symbol, baked into the code.

        Returns
        -------
        tuple of pathlib.Path
            The files written.

        Raises
        ------
        InvalidValueError, InvalidTypeError, MissingParameterError
            See :func:`moro.codegen.generate_code`.
        """
        from moro.codegen import generate_code

        return generate_code(self, path, functions, language, parameters=parameters)

    @classmethod
    def from_urdf(
        cls,
        source: Any,
        *,
        base_link: str | None = None,
        tip_link: str | None = None,
        convention: str = "standard",
        max_bytes: int | None = None,
        max_elements: int | None = None,
        package_dirs: Any = None,
    ) -> Robot:
        """The DH robot of a URDF serial chain: path, URDF text or arm name (see :mod:`moro.urdf`).

        Parameters
        ----------
        source : str or path-like
            A URDF file, URDF text or an example-robot-data arm name.
        base_link, tip_link : str, optional
            The ends of the chain (by default the root and the single tip).
        convention : str
            ``"standard"`` or ``"modified"`` DH for the fitted rows.
        max_bytes, max_elements : int, optional
            Limits on the document (defaults in :func:`moro.urdf.robot_from_urdf`: 50 MB and
            100,000 links and joints); a larger one is refused before it is parsed.
        package_dirs : sequence of path, optional
            Folders where ``package://`` meshes are found (see :func:`moro.urdf.robot_from_urdf`).

        Returns
        -------
        Robot

        Raises
        ------
        ValueError
            When the source is not a serial chain that DH rows can describe, or is too large
            (``InvalidFileError``).
        """
        from moro._io.urdf_conversion import robot_from_urdf

        return robot_from_urdf(
            source,
            base_link=base_link,
            tip_link=tip_link,
            convention=convention,
            robot_class=cls,
            max_bytes=max_bytes,
            max_elements=max_elements,
            package_dirs=package_dirs,
        )

    @classmethod
    def from_dh(
        cls,
        *,
        a: Any,
        alpha: Any,
        d: Any,
        theta: Any,
        joint_types: Any = None,
        convention: str = "standard",
        base: Any = None,
        tool: Any = None,
        joint_names: Any = None,
    ) -> Robot:
        """The robot of a DH table given by columns: one sequence per parameter, named.

        ``Robot.from_dh(a=[l1, l2], alpha=[0, 0], d=[0, 0], theta=[0, 0])`` is
        ``Robot((l1, 0, 0, q1), (l2, 0, 0, q2))``: the keywords remove the row-order trap of
        ``(a, alpha, d, theta)``. The joint-variable entry (``theta`` of a revolute joint, ``d``
        of a prismatic one) is the joint offset, to which the joint variable ``q_i(t)``
        (``moro.abc.q<i>``) is added, or an expression holding the joint variable
        (``q2 + pi/2``), read as in a positional row.

        Parameters
        ----------
        a, alpha, d, theta : sequence of number or SymPy expression
            One entry per joint (metres, radians); ``a`` sets the number of joints.
        joint_types : str or sequence of str, optional
            ``"r"`` (revolute) or ``"p"`` (prismatic) per joint, e.g. ``"rrp"``; all revolute
            by default.
        convention, base, tool, joint_names
            As for :class:`Robot`.

        Returns
        -------
        Robot

        Raises
        ------
        InvalidTypeError, InvalidValueError
            Naming the column (``theta``, ``joint_types``, ``d of joint 3``) for a column that is
            not a sequence, a length that differs from that of ``a`` or a bad entry; as
            :class:`Robot` for the rows, convention, transforms and names.
        """
        rows = rows_from_columns(a, alpha, d, theta, joint_types)
        return cls(*rows, convention=convention, base=base, tool=tool, joint_names=joint_names)

    def with_base(self, base: Any) -> Robot:
        """A new robot equal to this one but for its base: frame {0} at ``base`` in the world.

        Everything else is kept: rows, convention, tool, joint names, types and limits,
        continuous joints and every dynamic parameter. Gravity stays the same vector in the
        world frame. This robot is not changed.

        Parameters
        ----------
        base : 4x4 matrix or None
            Homogeneous transform (SymPy or numeric) of frame {0} in the world frame; ``None``
            is the identity.

        Returns
        -------
        Robot

        Raises
        ------
        InvalidTypeError, InvalidValueError
            When ``base`` is not a 4x4 rigid transform free of joint variables.
        """
        return self._with_transforms(base, self.tool)

    def with_tool(self, tool: Any) -> Robot:
        """A new robot equal to this one but for its tool: the tool frame at ``tool`` in {n}.

        Everything else is kept, as by :meth:`with_base`. This robot is not changed.

        Parameters
        ----------
        tool : 4x4 matrix or None
            Homogeneous transform (SymPy or numeric) of the tool frame in frame {n}; ``None``
            is the identity.

        Returns
        -------
        Robot

        Raises
        ------
        InvalidTypeError, InvalidValueError
            When ``tool`` is not a 4x4 rigid transform free of joint variables.
        """
        return self._with_transforms(self.base, tool)

    def _with_transforms(self, base: Any, tool: Any) -> Robot:
        """A copy of this robot's whole stored state with new kinematics and no derived models."""
        kinematics = self._kinematics_with(base, tool)
        state = {k: v for k, v in vars(self).items() if k not in ("_kinematics", "_derived")}
        robot = copy.copy(self)
        vars(robot).update(copy.deepcopy(state))  # parameters and limits: no shared mutables
        robot._kinematics = kinematics
        robot._derived = {}
        return robot

    # ------------------------------------------------------------------ limits
    @property
    def joint_limits(self) -> list[tuple]:
        """``(lower, upper)`` per joint; default ``(-pi, pi)`` revolute, ``(0, 1000)`` prismatic.

        Setting takes ``dof`` pairs of finite real numbers with ``lower <= upper`` (the objects
        are kept as given) and raises ``InvalidValueError`` naming the joint otherwise.
        """
        if self._joint_limits is None:
            return [(-pi, pi) if kind == "r" else (0, 1000) for kind in self.joint_types]
        return list(self._joint_limits)

    @joint_limits.setter
    def joint_limits(self, limits: Any) -> None:
        self._joint_limits = tuple(checks.joint_limit_pairs(limits, self.dof))
        self._invalidate()

    @property
    def continuous_joints(self) -> tuple[int, ...]:
        """1-based indices of unbounded revolute joints (their numeric limits are +-inf).

        Setting takes an iterable of revolute joint indices; anything else raises a moro error
        naming ``continuous_joints`` or the joint.
        """
        return self._continuous_joints

    @continuous_joints.setter
    def continuous_joints(self, joints: Any) -> None:
        joints = checks.joint_index_set(joints, self.dof, "continuous_joints")
        for j in joints:
            if self.joint_type(j) != "r":
                raise InvalidValueError(
                    "continuous_joints",
                    j,
                    "revolute joints",
                    f"continuous_joints: joint {j} is prismatic; only revolute joints can be "
                    "unbounded",
                )
        self._continuous_joints = joints
        self._invalidate()

    @property
    def velocity_limits(self) -> list[float]:
        """Largest joint speed per joint (rad/s revolute, m/s prismatic); ``math.inf``: none.

        Default: all ``math.inf``. Setting takes ``dof`` numbers, each ``> 0`` or ``math.inf``
        (or ``None`` for all ``math.inf``); anything else raises a moro error naming
        ``velocity_limits[k]`` (0-based). ``to_urdf`` writes them as ``<limit velocity>`` and
        ``from_urdf`` reads them back (see :mod:`moro.urdf`).
        """
        return list(self._velocity_limits)

    @velocity_limits.setter
    def velocity_limits(self, limits: Any) -> None:
        self._velocity_limits = checks.joint_rate_limits(
            limits, self.dof, "velocity_limits", "rad/s or m/s"
        )
        self._invalidate()

    @property
    def effort_limits(self) -> list[float]:
        """Largest joint effort per joint (N m revolute, N prismatic); ``math.inf``: none.

        Default: all ``math.inf``. Setting takes ``dof`` numbers, each ``> 0`` or ``math.inf``
        (or ``None`` for all ``math.inf``); anything else raises a moro error naming
        ``effort_limits[k]`` (0-based). ``to_urdf`` writes them as ``<limit effort>`` and
        ``from_urdf`` reads them back (see :mod:`moro.urdf`).
        """
        return list(self._effort_limits)

    @effort_limits.setter
    def effort_limits(self, limits: Any) -> None:
        self._effort_limits = checks.joint_rate_limits(
            limits, self.dof, "effort_limits", "N m or N"
        )
        self._invalidate()

    @property
    def meshes(self) -> list:
        """Mesh files on the links (:class:`moro.urdf.LinkMesh`, origins in the DH frames).

        Empty by default; ``from_urdf`` fills it with the file's ``<visual>`` and
        ``<collision>`` meshes, the meshcat viewer draws the visual ones and ``to_urdf`` writes
        them back. Setting takes a sequence of ``LinkMesh`` on links ``0..dof`` (or ``None``).
        """
        return list(self._meshes)

    @meshes.setter
    def meshes(self, meshes: Any) -> None:
        from moro._model.link_meshes import checked_meshes

        self._meshes = checked_meshes(meshes, self.dof)
        self._invalidate()

    @property
    def has_custom_joint_limits(self) -> bool:
        """True once ``joint_limits`` has been set."""
        return self._joint_limits is not None

    @property
    def qis_range(self) -> Any:
        """A user value stored as is (kept for compatibility); ``ValueError`` until set."""
        if self._qis_range is None:
            raise InvalidValueError("qis_range", None, "a value", "qis_range has not been set")
        return self._qis_range

    @qis_range.setter
    def qis_range(self, value: Any) -> None:
        self._qis_range = value

    # ------------------------------------------------------------------ dynamic parameters
    @property
    def masses(self) -> list:
        """Link masses (kg), a new list; setting ``None`` generates real symbols ``m_1 .. m_n``.

        Setting checks each mass (finite, real, ``>= 0`` when numeric) and the count.
        """
        return self._parameters.masses

    @masses.setter
    def masses(self, masses: Any) -> None:
        self._parameters.set_masses(masses)
        self._invalidate()

    @property
    def cm_positions(self) -> list[Matrix]:
        """Centre of mass of each link, 3x1 in frame {i} (fresh copies)."""
        return self._parameters.cm_positions

    @cm_positions.setter
    def cm_positions(self, positions: Any) -> None:
        self._parameters.set_cm_positions(positions)
        self._invalidate()

    @property
    def inertia_tensors(self) -> list[Matrix]:
        """3x3 inertia of each link about its CoM, axes of {i}; ``None`` generates symbols.

        Setting checks each tensor: 3x3, symmetric, and for numbers positive semi-definite
        with the triangle inequality; errors name the link.
        """
        return self._parameters.inertia_tensors

    @inertia_tensors.setter
    def inertia_tensors(self, tensors: Any) -> None:
        self._parameters.set_inertia_tensors(tensors)
        self._invalidate()

    @property
    def gravity(self) -> Matrix:
        """3x1 gravitational acceleration in the world frame ({0} unless a base is set), m/s^2."""
        return self._parameters.gravity

    @gravity.setter
    def gravity(self, gravity: Any) -> None:
        self._parameters.set_gravity(gravity)
        self._invalidate()

    @property
    def armature(self) -> list:
        """Reflected rotor inertia of each joint (``Ia_i = Jm G^2``, Pinocchio's ``armature``), a
        new list: kg m^2 (revolute) or kg (prismatic), zero by default; it adds to ``M_ii``.

        Setting takes one number (finite, ``>= 0``) or real expression per joint, or ``None``
        for real symbols ``Ia_1 .. Ia_n``; errors name the joint.
        """
        return self._parameters.joint_coefficients("armature")

    @armature.setter
    def armature(self, values: Any) -> None:
        self._parameters.set_joint_coefficients("armature", values)
        self._invalidate()

    @property
    def viscous_friction(self) -> list:
        """Viscous friction coefficient ``Fv_i`` of each joint, a new list: N m s/rad (revolute)
        or N s/m (prismatic), zero by default; joint i's torque gains ``Fv_i qd_i``.

        Setting takes one number (finite, ``>= 0``) or real expression per joint, or ``None``
        for real symbols ``Fv_1 .. Fv_n``; errors name the joint.
        """
        return self._parameters.joint_coefficients("viscous_friction")

    @viscous_friction.setter
    def viscous_friction(self, values: Any) -> None:
        self._parameters.set_joint_coefficients("viscous_friction", values)
        self._invalidate()

    @property
    def coulomb_friction(self) -> list:
        """Coulomb friction ``Fc_i`` of each joint, a new list: N m (revolute) or N (prismatic),
        zero by default; joint i's torque gains ``Fc_i sign(qd_i)``, with ``sign(0) = 0``.

        Setting takes one number (finite, ``>= 0``) or real expression per joint, or ``None``
        for real symbols ``Fc_1 .. Fc_n``; errors name the joint.
        """
        return self._parameters.joint_coefficients("coulomb_friction")

    @coulomb_friction.setter
    def coulomb_friction(self, values: Any) -> None:
        self._parameters.set_joint_coefficients("coulomb_friction", values)
        self._invalidate()

    def model_summary(self) -> str:
        """Six lines: the robot, then whether each dynamic input is set, assumed or default.

        Returns
        -------
        str
        """
        statuses = {"joint_limits": "custom" if self.has_custom_joint_limits else "default"}
        statuses.update(self._parameters.sources)
        order = ("joint_limits", "masses", "inertia_tensors", "cm_positions", "gravity")
        lines = [f"Model summary | {self} | DOF = {self.dof}"]
        lines += [f"  {name:<17}: {statuses[name]}" for name in order]
        return "\n".join(lines)

    # ------------------------------------------------------------------ link dynamics
    def m(self, i: int) -> Expr:
        """Mass of link ``i`` (kg).

        Parameters
        ----------
        i : int
            Link index, 1 to dof (the same for every link method below).

        Returns
        -------
        Expr

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter the result needs is not defined.
        """
        return self.masses[self._link(i) - 1]

    def I_cm(self, i: int) -> Matrix:
        """3x3 inertia of link ``i`` about its CoM, axes of {i} (a copy).

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 3)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self.inertia_tensors[self._link(i) - 1]

    def I_cm0(self, i: int) -> Matrix:
        """3x3 inertia of link ``i`` about its CoM in world axes, ``R I Rᵀ``.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 3)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.I_cm0(self._link(i))

    def r_cm(self, i: int) -> Matrix:
        """3x1 centre of mass of link ``i`` in the world frame.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.r_cm(self._link(i))

    def J_cm_i(self, i: int) -> Matrix:
        """6xn geometric Jacobian of the CoM of link ``i``, rows ``[v; w]``.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (6, dof)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.J_cm_i(self._link(i))

    def Jv_cm_i(self, i: int) -> Matrix:
        """3xn linear-velocity rows of :meth:`J_cm_i`.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, dof)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self.J_cm_i(i)[:3, :]

    def Jw_cm_i(self, i: int) -> Matrix:
        """3xn angular-velocity rows of :meth:`J_cm_i`.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, dof)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self.J_cm_i(i)[3:, :]

    def v_cm(self, i: int) -> Matrix:
        """3x1 velocity ``d r_cm(i)/dt`` of the CoM of link ``i``, world axes.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.v_cm(self._link(i))

    def w(self, i: int) -> Matrix:
        """3x1 angular velocity of link ``i``, world axes: ``Σ q̇_k z_k``, revolute ``k <= i``.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        """
        return self._dynamics.w(self._link(i))

    def w_rel0(self, i: int) -> Matrix:
        """3x1 angular velocity of link ``i`` relative to link ``i-1``, world (0: prismatic).

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (3, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        """
        return self._dynamics.w_rel0(self._link(i))

    def link_kinetic_energy(self, i: int) -> Matrix:
        """1x1 kinetic energy of link ``i``, ``½ m vᵀv + ½ ωᵀ R I Rᵀ ω``.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (1, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.link_kinetic_energy(self._link(i))

    def link_potential_energy(self, i: int) -> Matrix:
        """1x1 potential energy of link ``i``, ``−m_i gᵀ r_cm(i)``.

        Parameters
        ----------
        i : int
            Link index, 1 to dof.

        Returns
        -------
        Matrix, shape (1, 1)

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a non-integer or out-of-range ``i``.
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.link_potential_energy(self._link(i))

    # ------------------------------------------------------------------ robot dynamics
    def kinetic_energy(self) -> Matrix:
        """1x1 kinetic energy ``½ q̇ᵀ M(q) q̇``; ``InvalidValueError`` if a parameter is unset.

        Returns
        -------
        Matrix, shape (1, 1)

        Raises
        ------
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.kinetic_energy()

    def potential_energy(self) -> Matrix:
        """1x1 total potential energy; ``InvalidValueError`` if a parameter is unset.

        Returns
        -------
        Matrix, shape (1, 1)

        Raises
        ------
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.potential_energy()

    def lagrangian(self) -> Expr:
        """Scalar Lagrangian ``L = K − P``; ``InvalidValueError`` if a parameter is unset.

        Returns
        -------
        Expr

        Raises
        ------
        InvalidValueError
            When a dynamic parameter it needs is not defined.
        """
        return self._dynamics.lagrangian()

    def inertia_matrix(
        self, progress: bool = False, form: str = "expanded"
    ) -> ImmutableMatrix | SubexpressionForm:
        """nxn symmetric joint-space inertia ``M(q) = Σ m_i Jv_iᵀ Jv_i + Jw_iᵀ R_i I_i R_iᵀ Jw_i``.

        Parameters
        ----------
        progress : bool
            Show a progress bar (on standard error) while it is derived.
        form : str
            ``"expanded"`` (default): one SymPy expression per entry, in canonical expanded form.
            ``"cse"``: ``(replacements, matrix)`` like ``sympy.cse``, built from Newton-Euler
            passes without expanding anything (short lines; seconds for seven joints).

        Returns
        -------
        ImmutableMatrix, shape (dof, dof), or SubexpressionForm for ``form="cse"``

        Raises
        ------
        InvalidValueError
            When masses, centres of mass or inertia tensors are not defined, or for a bad
            ``form``.
        InvalidTypeError
            For a ``progress`` that is not a bool.
        """
        progress = checks.flag(progress, "progress")
        if _form(form) == "cse":
            return self._dynamics.subexpression_form("M")
        return self._dynamics.inertia_matrix(progress)

    def christoffel_symbols(self, i: int, j: int, k: int, M: Any = None) -> Expr:
        """Christoffel symbol ``c_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)``.

        Parameters
        ----------
        i, j, k : int
            Joint indices, 1 to dof.
        M : matrix, optional
            A dof x dof inertia matrix, by default :meth:`inertia_matrix`.

        Returns
        -------
        Expr

        Raises
        ------
        InvalidTypeError, InvalidIndexError
            For a bad index, or an ``M`` that is not a matrix.
        InvalidValueError
            When ``M`` has the wrong shape or an entry that is not a finite real.
        """
        i, j, k = (self._joint(x) for x in (i, j, k))
        if M is not None:
            M = checks.symbolic_matrix(M, "M", (self.dof, self.dof))
        return self._dynamics.christoffel_symbols(i, j, k, M)

    def coriolis_matrix(
        self, progress: bool = False, form: str = "expanded"
    ) -> Matrix | SubexpressionForm:
        """nxn Coriolis and centrifugal matrix ``C_ij = Σ_k c_ijk q̇_k`` (Christoffel symbols of M).

        ``Ṁ − 2C`` is skew-symmetric. The ``"cse"`` form is the same matrix, computed as
        ``½ ∂/∂q̇`` of the Newton-Euler velocity torques ``Σ_jk c_ijk q̇_j q̇_k``.

        Parameters
        ----------
        progress : bool
            Show a progress bar (on standard error) while it is derived.
        form : str
            ``"expanded"`` (default): one SymPy expression per entry, in canonical expanded form.
            ``"cse"``: ``(replacements, matrix)`` like ``sympy.cse``, built from Newton-Euler
            passes without expanding anything (short lines; seconds for seven joints).

        Returns
        -------
        Matrix, shape (dof, dof), or SubexpressionForm for ``form="cse"``

        Raises
        ------
        InvalidValueError
            When masses, centres of mass or inertia tensors are not defined, or for a bad
            ``form``.
        InvalidTypeError
            For a ``progress`` that is not a bool.
        """
        progress = checks.flag(progress, "progress")
        if _form(form) == "cse":
            return self._dynamics.subexpression_form("C")
        return self._dynamics.coriolis_matrix(progress)

    def gravity_vector(self, form: str = "expanded") -> Matrix | SubexpressionForm:
        """nx1 gravity torques ``G = ∂P/∂q`` (``P`` the potential energy).

        Parameters
        ----------
        form : str
            ``"expanded"`` (default): one SymPy expression per entry, in canonical expanded form.
            ``"cse"``: ``(replacements, matrix)`` like ``sympy.cse``, built from Newton-Euler
            passes without expanding anything (short lines; seconds for seven joints).

        Returns
        -------
        Matrix, shape (dof, 1), or SubexpressionForm for ``form="cse"``

        Raises
        ------
        InvalidValueError
            When masses, centres of mass or gravity are not defined, or for a bad ``form``.
        """
        if _form(form) == "cse":
            return self._dynamics.subexpression_form("G")
        return self._dynamics.gravity_vector()

    def euler_lagrange_equations(self) -> list[Eq]:
        """The n equations ``Eq(d/dt ∂L/∂q̇_i − ∂L/∂q_i, tau_i)``, from :meth:`lagrangian`.

        Returns
        -------
        list of Eq

        Raises
        ------
        InvalidValueError
            When a dynamic parameter is not defined.
        """
        return self._dynamics.euler_lagrange_equations()

    def dynamic_model(self, progress: bool = False) -> Eq:
        """``Eq(M q̈ + C q̇ + G, τ)``: an unevaluated ``MatAdd`` left side, ``[tau_1..tau_n]`` right.

        Parameters
        ----------
        progress : bool
            Show a progress bar (on standard error) while M, C and G are derived.

        Returns
        -------
        Eq

        Raises
        ------
        InvalidValueError
            When a dynamic parameter is not defined.
        InvalidTypeError
            For a ``progress`` that is not a bool.
        """
        return self._dynamics.dynamic_model(checks.flag(progress, "progress"))

    def dynamic_model_matrix_form(self) -> Eq:
        """Deprecated alias of :meth:`dynamic_model` (warns ``DeprecationWarning``).

        Returns
        -------
        Eq

        Raises
        ------
        InvalidValueError
            When a dynamic parameter is not defined.
        """
        warnings.warn(
            "dynamic_model_matrix_form() is deprecated; use dynamic_model()",
            DeprecationWarning,
            stacklevel=2,
        )
        return self._dynamics.dynamic_model()

    def inverse_dynamics_expression(self) -> InverseDynamicsExpression:
        """``τ(q, q̇, q̈)`` by a symbolic recursive Newton-Euler pass, as ``(subexpressions, tau)``.

        Like the output of ``sympy.cse``: ``subexpressions`` are ``(symbol, expression)`` pairs in
        evaluation order and ``tau`` the nx1 column of joint torques (forces for prismatic joints)
        in terms of them; ``.substituted()`` gives the full expressions. Equal to
        ``M q̈ + C q̇ + G``, but it takes seconds, not minutes, for a symbolic 6R.

        Returns
        -------
        InverseDynamicsExpression

        Raises
        ------
        InvalidValueError
            When a dynamic parameter is not defined.
        """
        return self._dynamics.inverse_dynamics_expression()

    def inverse_dynamics_function(self, parameters: Any = None) -> Callable:
        """NumPy ``tau(q, qd, qdd)`` (arrays ``(n,)`` or ``(N, n)``) from the symbolic RNEA.

        Parameters
        ----------
        parameters : mapping, optional
            The remaining symbols (lengths, masses, ``g``, ...) to numbers.

        Returns
        -------
        callable
            Cached per parameter set until a dynamic parameter changes.

        Raises
        ------
        InvalidTypeError, InvalidValueError
            For a bad ``parameters`` mapping or an unset dynamic parameter; symbols left without
            a value raise ``ValueError`` ("no numerical value") naming them.
        """
        from moro._model.parameters import checked_parameters

        return self._dynamics.inverse_dynamics_function(checked_parameters(parameters))

    # ------------------------------------------------------------------ dynamic regressor
    def dynamic_regressor(self) -> DynamicRegressorExpression:
        """Regressor ``Y(q, q̇, q̈)``, ``dof x 13 dof``, with ``τ = Y π`` for the ``π`` of
        :meth:`dynamic_parameters_vector`, as a program ``(subexpressions, Y)``.

        Like :meth:`inverse_dynamics_expression`: ``subexpressions`` are ``(symbol,
        expression)`` pairs in evaluation order, ``Y`` is in terms of them and
        ``.substituted()`` gives the full matrix. Columns ``10 (i-1) .. 10 i - 1`` belong to link
        i (``m, MX, MY, MZ, XX, XY, YY, XZ, YZ, ZZ``: mass, first moment and inertia about the
        origin of frame {i}); columns ``10 dof + 3 (j-1) ..`` to joint j (``Ia, Fv, Fc``:
        ``q̈_j, q̇_j, sign(q̇_j)`` on row j). It needs only the geometry and the gravity.

        Returns
        -------
        DynamicRegressorExpression

        Raises
        ------
        InvalidValueError
            When gravity is not defined.
        """
        return self._dynamics.dynamic_regressor()

    def dynamic_regressor_function(self, parameters: Any = None) -> Callable:
        """NumPy ``Y(q, qd, qdd)`` from :meth:`dynamic_regressor`: arrays ``(dof,)`` give
        ``(dof, 13 dof)``, ``(N, dof)`` give ``(N, dof, 13 dof)``.

        Parameters
        ----------
        parameters : mapping, optional
            The geometry and gravity symbols to numbers.

        Returns
        -------
        callable
            Cached per parameter set until a dynamic parameter changes.

        Raises
        ------
        InvalidTypeError, InvalidValueError
            For a bad ``parameters`` mapping or an unset gravity; symbols left without a value
            raise ``ValueError`` ("no numerical value") naming them.
        """
        from moro._model.parameters import checked_parameters

        return self._dynamics.dynamic_regressor_function(checked_parameters(parameters))

    def dynamic_parameters_vector(self) -> ImmutableMatrix:
        """``13 dof x 1`` standard dynamic parameters ``π`` in the layout of the regressor.

        Per link i: ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]``, with the centre of
        mass ``c`` in frame {i} and the inertia about the origin of {i} in its axes, ``I_c + m
        (cᵀc 1 − c cᵀ)`` (Pinocchio's ``dynamicParameters`` order, ``I_c`` the tensor of
        :attr:`inertia_tensors`); then per joint ``[Ia, Fv, Fc]`` (:attr:`armature`,
        :attr:`viscous_friction`, :attr:`coulomb_friction`).

        Returns
        -------
        ImmutableMatrix, shape (13 dof, 1)

        Raises
        ------
        InvalidValueError
            When masses, centres of mass or inertia tensors are not defined.
        """
        return self._dynamics.dynamic_parameters_vector()

    def base_parameters(self, parameters: Any = None, *, random_state: Any = 0) -> BaseParameters:
        """The base (identifiable) parameters and the reduced regressor, by the QR method.

        The numeric regressor under ``parameters`` is stacked over random states and factored
        by QR with column pivoting (Gautier 1991, see :mod:`moro._symbolic.base_parameters`);
        the result unpacks as ``expressions, regressor``: each base parameter as a combination
        of the standard parameter symbols (``m_1, MX_1, .., ZZ_1, .., Ia_1, Fv_1, Fc_1, ..``)
        and the program of the kept columns of :meth:`dynamic_regressor`, with ``τ = Y_b π_b``.
        It also has ``columns`` (the kept indices of ``π``) and ``combination`` (``π_b =
        combination @ π`` in numbers).

        Parameters
        ----------
        parameters : mapping, optional
            The geometry and gravity symbols to numbers (the combination depends on them).
        random_state : None, int >= 0 or numpy.random.Generator
            The random states' source (default 0: the same answer every call).

        Returns
        -------
        BaseParameters

        Raises
        ------
        InvalidTypeError, InvalidValueError
            For bad ``parameters`` or ``random_state``, or an unset gravity.
        """
        from moro._symbolic.base_parameters import base_parameters, random_states
        from moro._symbolic.regressor import parameter_symbols

        generator = checks.random_generator(random_state)
        stacked = self.numeric(parameters).regressor(*random_states(self.dof, generator))
        return base_parameters(
            stacked.reshape(-1, 13 * self.dof),
            parameter_symbols(self.dof),
            self.dynamic_regressor(),
        )

    # ------------------------------------------------------------------ display
    def __str__(self) -> str:
        return "Robot " + "".join(kind.upper() for kind in self.joint_types)

    __repr__ = __str__

    def _repr_html_(self) -> str:
        return dh_table_html(self)

    def _repr_latex_(self) -> str:
        return dh_table_latex(self)
