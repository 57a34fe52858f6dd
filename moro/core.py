"""The ``Robot`` facade: a serial manipulator described by Denavit-Hartenberg rows.

``Robot(*rows, convention="standard", base=None, tool=None)`` with rows
``(a, alpha, d, theta[, joint_type])``. Standard DH: ``T_i^{i-1} = Rz(theta) Tz(d) Tx(a)
Rx(alpha)``; modified (Craig) DH: ``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, where row i carries the
``a`` and ``alpha`` of the previous link. ``base`` places frame {0} in the world frame and
``tool`` places the tool frame in {n}; both default to the identity, so the world frame is {0}.
Every pose, axis and Jacobian of the robot is expressed in the world frame.
"""

from __future__ import annotations

from collections import OrderedDict

from sympy import ImmutableMatrix, Matrix, Symbol, eye, pi

from moro._display.robot_display import dh_table_html, dh_table_latex
from moro._model.checks import check_index, homogeneous_transform, joint_limit_pairs, three_vector
from moro._model.dh_rows import DHRow, parse_rows
from moro._model.dynamic_parameters import DynamicParameters
from moro._symbolic import kinematics as kinematics
from moro._symbolic.dynamics import SymbolicDynamics
from moro.abc import t

__all__ = ["Robot"]

NUMERIC_CACHE_SIZE = 32  # numeric models kept per robot, most recently used parameter sets


class Robot(SymbolicDynamics):
    """A serial robot manipulator with a symbolic (SymPy) kinematic model.

    Parameters
    ----------
    *rows : tuple
        DH rows ``(a, alpha, d, theta)`` or ``(a, alpha, d, theta, joint_type)``, joint type
        ``"r"`` (revolute, variable in ``theta``) or ``"p"`` (prismatic, variable in ``d``).
    convention : str
        ``"standard"`` (classic DH, default) or ``"modified"`` (Craig).
    base, tool : 4x4 matrix, optional
        Homogeneous transforms (SymPy or numeric): frame {0} in the world frame and the tool
        frame in {n}. Identity by default.
    joint_names : list of str, optional
        Names of the joints, default ``joint1 .. jointn``.
    """

    def __init__(self, *rows, convention: str = "standard", base=None, tool=None, joint_names=None):
        self._rows: tuple[DHRow, ...] = tuple(parse_rows(rows))
        if (
            not isinstance(convention, str)
            or convention.strip().lower() not in kinematics.CONVENTIONS
        ):
            raise ValueError(f"convention must be 'standard' or 'modified', got {convention!r}")
        self._convention = convention.strip().lower()
        variables = {row.variable for row in self._rows}
        self._base = homogeneous_transform(base, "base", variables)
        self._tool = homogeneous_transform(tool, "tool", variables)
        self._joint_names = self._checked_joint_names(joint_names)
        self._joint_limits = None
        self._continuous_joints: tuple[int, ...] = ()
        self._qis_range = None
        self._parameters = DynamicParameters(self.dof)
        self._cache: dict = {}  # kinematics: fixed once the robot is built
        self._derived: dict = {}  # dynamics and numeric models: cleared when a parameter is set

    def _checked_joint_names(self, names) -> tuple[str, ...]:
        if names is None:
            return tuple(f"joint{i}" for i in range(1, self.dof + 1))
        names = tuple(names)
        if len(names) != self.dof or not all(isinstance(n, str) and n for n in names):
            raise ValueError(f"joint_names must be {self.dof} non-empty strings, got {names!r}")
        if len(set(names)) != len(names):
            raise ValueError(f"joint_names must be distinct, got {names!r}")
        return names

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
        return self._base

    @property
    def tool(self) -> ImmutableMatrix:
        """4x4 pose of the tool frame in frame {n}."""
        return self._tool

    @property
    def joint_names(self) -> list[str]:
        """Joint names in row order (a new list)."""
        return list(self._joint_names)

    @property
    def dh_rows(self) -> tuple[DHRow, ...]:
        """The parsed rows (immutable), with joint type and joint variable."""
        return self._rows

    def joint_type(self, i: int) -> str:
        """Type ``"r"`` or ``"p"`` of joint ``i`` (1-based)."""
        return self._rows[check_index(i, self.dof, "joint") - 1].joint_type

    def q(self, i: int):
        """Joint variable of joint ``i`` (1-based)."""
        return self._rows[check_index(i, self.dof, "joint") - 1].variable

    def q_dot(self, i: int):
        """Time derivative of joint variable ``i`` (1-based)."""
        return self.q(i).diff(t)

    @property
    def dh_parameters(self) -> list[tuple]:
        """The rows as 4-tuples ``(a, alpha, d, theta)`` (a new list)."""
        return [row.entries for row in self._rows]

    @property
    def dh_table(self) -> Matrix:
        """``(dof+1) x 5`` Matrix: header ``i, a_i, alpha_i, d_i, theta_i``, then one row per joint."""
        header = [Symbol(name) for name in ("i", "a_i", "alpha_i", "d_i", "theta_i")]
        return Matrix([header] + [[k, *row.entries] for k, row in enumerate(self._rows, start=1)])

    @property
    def Ts(self) -> list[Matrix]:
        """Per-row 4x4 transforms ``T_i^{i-1}`` (fresh copies)."""
        if "Ts" not in self._cache:
            self._cache["Ts"] = tuple(
                kinematics.homogeneous(
                    *kinematics.chain_kinematics([row], self._convention).frames[-1]
                )
                for row in self._rows
            )
        return [Matrix(T) for T in self._cache["Ts"]]

    # ------------------------------------------------------------------ kinematics
    @property
    def _chain(self) -> kinematics.ChainKinematics:
        if "chain" not in self._cache:
            tool = None if self._tool == eye(4) else self._tool
            self._cache["chain"] = kinematics.chain_kinematics(
                self._rows, self._convention, self._base, tool
            )
        return self._cache["chain"]

    def _frame_index(self, i: int) -> int:
        if isinstance(i, bool) or not isinstance(i, int):
            raise TypeError(f"frame index must be an integer, got {type(i).__name__}")
        if not 0 <= i <= self.dof:
            raise ValueError(f"frame index {i} must be between 0 and {self.dof}")
        return i

    def T_i0(self, i: int) -> ImmutableMatrix:
        """4x4 pose of frame {i} (0..dof) in the world frame; ``T_i0(0)`` is ``base``."""
        key = ("T_i0", self._frame_index(i))
        if key not in self._cache:
            self._cache[key] = kinematics.homogeneous(*self._chain.frames[i])
        return self._cache[key]

    @property
    def T(self) -> ImmutableMatrix:
        """4x4 pose of the tool frame in the world frame (``T_i0(dof)`` without a tool)."""
        if "T" not in self._cache:
            self._cache["T"] = kinematics.homogeneous(*self._chain.tool)
        return self._cache["T"]

    def T_ij(self, i: int, j: int) -> Matrix:
        """4x4 pose of frame {i} expressed in frame {j} (both 0..dof)."""
        i, j = self._frame_index(i), self._frame_index(j)
        if i == j:
            return eye(4)
        if i < j:
            pose = kinematics.inverse_chain_pose(self._rows[i:j], self._convention)
        else:
            pose = kinematics.chain_kinematics(self._rows[j:i], self._convention).frames[-1]
        return Matrix(kinematics.homogeneous(*pose))

    def R_i0(self, i: int) -> Matrix:
        """3x3 orientation of frame {i} in the world frame."""
        return Matrix(self.T_i0(i)[:3, :3])

    def z(self, i: int) -> Matrix:
        """3x1 z-axis of frame {i} in the world frame."""
        return Matrix(self.T_i0(i)[:3, 2])

    def r_o(self, i: int) -> Matrix:
        """3x1 origin of frame {i} in the world frame."""
        return Matrix(self.T_i0(i)[:3, 3])

    def joint_axis(self, j: int) -> Matrix:
        """3x1 unit axis of joint ``j`` (1-based) in the world frame (``z(j-1)`` in standard DH)."""
        return Matrix(self._chain.joint_axes[check_index(j, self.dof, "joint") - 1])

    def joint_origin(self, j: int) -> Matrix:
        """3x1 point on the axis of joint ``j`` (``r_o(j-1)`` in standard DH), world frame."""
        return Matrix(self._chain.joint_points[check_index(j, self.dof, "joint") - 1])

    @property
    def J(self) -> ImmutableMatrix:
        """6xn geometric Jacobian of the tool point, rows ``[vx, vy, vz, wx, wy, wz]``, world axes."""
        if "J" not in self._cache:
            self._cache["J"] = ImmutableMatrix(self._point_jacobian(self._chain.tool[1], self.dof))
        return self._cache["J"]

    def J_point(self, point, i: int) -> Matrix:
        """6xn Jacobian of ``point`` (a 3-vector in frame {i}) rigidly attached to link ``i``.

        Columns ``j > i`` are zero; rows ``[v; w]`` in world axes.
        """
        i = check_index(i, self.dof, "link")
        point = three_vector(point, "point")
        rotation, origin = self._chain.frames[i]
        return self._point_jacobian((origin + rotation * point).applyfunc(kinematics.expand_mul), i)

    def _point_jacobian(self, position: Matrix, columns: int) -> Matrix:
        return kinematics.point_jacobian(
            position, self._chain.joint_axes, self.joint_types, self.qs, columns
        )

    # ------------------------------------------------------------------ numeric model
    def numeric(self, parameters=None):
        """The Pinocchio-backed :class:`~moro.numeric.NumericRobot` under ``parameters``.

        ``parameters`` maps the non-joint symbols (lengths, masses, ``g``) to numbers; values of
        joint variables in it are ignored. The result is cached for the last
        ``NUMERIC_CACHE_SIZE`` parameter sets, until a dynamic parameter or a limit is set.
        """
        from moro._model.parameters import checked_parameters

        joint_variables = set(self.qs)
        values = {
            k: v for k, v in checked_parameters(parameters).items() if k not in joint_variables
        }
        models = self._derived.setdefault("numeric", OrderedDict())
        key = frozenset(values.items())
        if key in models:
            models.move_to_end(key)
        else:
            from moro._model.robot_chain import robot_chain
            from moro.numeric import NumericRobot

            models[key] = NumericRobot(*robot_chain(self, values))
            if len(models) > NUMERIC_CACHE_SIZE:
                models.popitem(last=False)
        return models[key]

    def to_urdf(self, path=None, *, parameters=None, name=None) -> str:
        """URDF text of this robot, also written to ``path`` if given (see :mod:`moro.urdf`)."""
        from moro.urdf import robot_to_urdf

        return robot_to_urdf(self, path, parameters=parameters, name=name)

    @classmethod
    def from_urdf(cls, source, *, base_link=None, tip_link=None, convention="standard") -> Robot:
        """The DH robot of a URDF serial chain: path, URDF text or arm name (see :mod:`moro.urdf`)."""
        from moro.urdf import robot_from_urdf

        return robot_from_urdf(
            source, base_link=base_link, tip_link=tip_link, convention=convention
        )

    # ------------------------------------------------------------------ limits
    @property
    def joint_limits(self) -> list[tuple]:
        """``(lower, upper)`` per joint; default ``(-pi, pi)`` revolute, ``(0, 1000)`` prismatic."""
        if self._joint_limits is None:
            return [(-pi, pi) if kind == "r" else (0, 1000) for kind in self.joint_types]
        return list(self._joint_limits)

    @joint_limits.setter
    def joint_limits(self, limits) -> None:
        self._joint_limits = tuple(joint_limit_pairs(limits, self.dof))
        self._derived.clear()

    @property
    def continuous_joints(self) -> tuple[int, ...]:
        """1-based indices of unbounded revolute joints (their numeric limits are +-inf)."""
        return self._continuous_joints

    @continuous_joints.setter
    def continuous_joints(self, joints) -> None:
        joints = tuple(sorted(set(joints)))
        for j in joints:
            if self.joint_type(j) != "r":
                raise ValueError(
                    f"continuous_joints: joint {j} is prismatic; only revolute joints can be unbounded"
                )
        self._continuous_joints = joints
        self._derived.clear()

    @property
    def has_custom_joint_limits(self) -> bool:
        """True once ``joint_limits`` has been set."""
        return self._joint_limits is not None

    @property
    def qis_range(self):
        """A user value stored as is (kept for compatibility)."""
        if self._qis_range is None:
            raise ValueError("qis_range has not been set")
        return self._qis_range

    @qis_range.setter
    def qis_range(self, value) -> None:
        self._qis_range = value

    # ------------------------------------------------------------------ dynamic parameters
    @property
    def masses(self) -> list:
        """Link masses (kg); setting ``None`` generates real symbols ``m_1 .. m_n``."""
        return self._parameters.masses

    @masses.setter
    def masses(self, masses) -> None:
        self._parameters.set_masses(masses)
        self._derived.clear()

    @property
    def cm_positions(self) -> list[Matrix]:
        """Centre of mass of each link, 3x1 in frame {i} (fresh copies)."""
        return self._parameters.cm_positions

    @cm_positions.setter
    def cm_positions(self, positions) -> None:
        self._parameters.set_cm_positions(positions)
        self._derived.clear()

    @property
    def inertia_tensors(self) -> list[Matrix]:
        """3x3 inertia of each link about its centre of mass, axes of {i}; ``None`` generates symbols."""
        return self._parameters.inertia_tensors

    @inertia_tensors.setter
    def inertia_tensors(self, tensors) -> None:
        self._parameters.set_inertia_tensors(tensors)
        self._derived.clear()

    @property
    def gravity(self) -> Matrix:
        """3x1 gravitational acceleration in the world frame ({0} unless a base is set), m/s^2."""
        return self._parameters.gravity

    @gravity.setter
    def gravity(self, gravity) -> None:
        self._parameters.set_gravity(gravity)
        self._derived.clear()

    def model_summary(self) -> str:
        """Six lines: the robot, then whether each dynamic input is set, assumed or default."""
        statuses = {"joint_limits": "custom" if self.has_custom_joint_limits else "default"}
        statuses.update(self._parameters.sources)
        order = ("joint_limits", "masses", "inertia_tensors", "cm_positions", "gravity")
        lines = [f"Model summary | {self} | DOF = {self.dof}"]
        lines += [f"  {name:<17}: {statuses[name]}" for name in order]
        return "\n".join(lines)

    # ------------------------------------------------------------------ display
    def __str__(self) -> str:
        return "Robot " + "".join(kind.upper() for kind in self.joint_types)

    __repr__ = __str__

    def _repr_html_(self) -> str:
        return dh_table_html(self)

    def _repr_latex_(self) -> str:
        return dh_table_latex(self)
