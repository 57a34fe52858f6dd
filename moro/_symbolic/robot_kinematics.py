"""The symbolic kinematics of one robot: frame poses, joint axes and Jacobians, memoised.

Standard DH ``T_i^{i-1} = Rz(theta) Tz(d) Tx(a) Rx(alpha)``, modified (Craig) DH ``Rx(alpha)
Tx(a) Rz(theta) Tz(d)`` (:mod:`moro._model.dh_geometry`). ``base`` places frame {0} in the world
frame and ``tool`` the tool frame in {n}; every pose, axis and Jacobian is in the world frame.
The inputs are immutable, so each result is computed once and kept for the object's life.
Indices are taken as valid (the facade checks them).
"""

from __future__ import annotations

from functools import cached_property

from sympy import ImmutableMatrix, Matrix, eye

from moro._model.dh_rows import DHRow
from moro._symbolic import kinematics


class RobotKinematics:
    """Forward kinematics and geometric Jacobians of DH ``rows`` between ``base`` and ``tool``.

    Parameters
    ----------
    rows : tuple of DHRow
        The parsed rows.
    convention : str
        ``"standard"`` or ``"modified"``.
    base, tool : ImmutableMatrix, shape (4, 4)
        Pose of frame {0} in the world frame and of the tool frame in {n}.
    """

    def __init__(
        self, rows: tuple[DHRow, ...], convention: str, base: ImmutableMatrix, tool: ImmutableMatrix
    ) -> None:
        self.rows = rows
        self.convention = convention
        self.base = base
        self.tool = tool
        self._poses: dict[int, ImmutableMatrix] = {}

    @property
    def joint_types(self) -> list[str]:
        """``"r"``/``"p"`` per row."""
        return [row.joint_type for row in self.rows]

    @property
    def variables(self) -> list:
        """Joint variables in row order."""
        return [row.variable for row in self.rows]

    @cached_property
    def chain(self) -> kinematics.ChainKinematics:
        """Frame poses, joint axes and points, tool pose (world frame)."""
        tool = None if self.tool == eye(4) else self.tool
        return kinematics.chain_kinematics(self.rows, self.convention, self.base, tool)

    @cached_property
    def row_transforms(self) -> tuple[ImmutableMatrix, ...]:
        """Per-row 4x4 ``T_i^{i-1}``."""
        return tuple(
            kinematics.homogeneous(*kinematics.chain_kinematics([row], self.convention).frames[-1])
            for row in self.rows
        )

    def frame_pose(self, i: int) -> ImmutableMatrix:
        """4x4 pose of frame {i} (0..n) in the world frame."""
        if i not in self._poses:
            self._poses[i] = kinematics.homogeneous(*self.chain.frames[i])
        return self._poses[i]

    @cached_property
    def tool_pose(self) -> ImmutableMatrix:
        """4x4 pose of the tool frame in the world frame."""
        return kinematics.homogeneous(*self.chain.tool)

    def relative_pose(self, i: int, j: int) -> Matrix:
        """4x4 pose of frame {i} expressed in frame {j} (no base, no tool)."""
        if i == j:
            return eye(4)
        if i < j:
            pose = kinematics.inverse_chain_pose(self.rows[i:j], self.convention)
        else:
            pose = kinematics.chain_kinematics(self.rows[j:i], self.convention).frames[-1]
        return Matrix(kinematics.homogeneous(*pose))

    def joint_axis(self, j: int) -> Matrix:
        """3x1 unit axis of joint ``j`` (1-based), world frame."""
        return Matrix(self.chain.joint_axes[j - 1])

    def joint_origin(self, j: int) -> Matrix:
        """3x1 point on the axis of joint ``j`` (1-based), world frame."""
        return Matrix(self.chain.joint_points[j - 1])

    @cached_property
    def tool_jacobian(self) -> ImmutableMatrix:
        """6xn geometric Jacobian of the tool point, rows ``[v; w]``, world axes."""
        return ImmutableMatrix(self.point_jacobian(self.chain.tool[1], len(self.rows)))

    def link_point_jacobian(self, point: Matrix, i: int) -> Matrix:
        """6xn Jacobian of ``point`` (3x1 in frame {i}) rigidly attached to link ``i``."""
        rotation, origin = self.chain.frames[i]
        position = (origin + rotation * point).applyfunc(kinematics.expand_mul)
        return self.point_jacobian(position, i)

    def point_jacobian(self, position: Matrix, columns: int) -> Matrix:
        """6xn Jacobian of the point at world ``position`` moved by the first ``columns`` joints."""
        return kinematics.point_jacobian(
            position, self.chain.joint_axes, self.joint_types, self.variables, columns
        )
