"""Dynamic parameters of a robot: link masses, centres of mass, inertia tensors, gravity, and
per joint the armature and the viscous and Coulomb friction coefficients.

Conventions: the centre of mass of link i is given in frame {i}; its inertia tensor is about
the centre of mass with axes parallel to {i}; gravity is the acceleration vector in the world
frame (frame {0} unless the robot has a base). Joint i's armature ``Ia_i`` (reflected rotor
inertia, kg m^2 for a revolute joint, kg for a prismatic one) adds to ``M_ii``; its friction adds
``Fv_i qd_i + Fc_i sign(qd_i)`` to the joint torque (N m s/rad and N m, or N s/m and N). They are
zero until set.
Generated symbols are ``real=True`` (``m_i`` equals ``moro.abc.m<i>``).
"""

from __future__ import annotations

from typing import Any

from sympy import ImmutableMatrix, Matrix, S, Symbol, diag

from moro._model import checks
from moro.errors import InvalidValueError

EXPLICIT = "explicit"
NOT_SET = "NOT SET"
# (row, column) of the inertia entries among a link's 10 dynamic parameters, in their order
# [m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] (Pinocchio's dynamicParameters)
INERTIA_ENTRIES = ((0, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))
# per-joint coefficient: (name in messages, unit, prefix of the generated symbols)
JOINT_COEFFICIENTS = {
    "armature": ("armature", "kg m^2, or kg for a prismatic joint", "Ia"),
    "viscous_friction": ("viscous friction", "N m s/rad, or N s/m for a prismatic joint", "Fv"),
    "coulomb_friction": ("Coulomb friction", "N m, or N for a prismatic joint", "Fc"),
}


def generated_masses(dof: int) -> list[Symbol]:
    """``m_1 .. m_dof`` (real)."""
    return [Symbol(f"m_{i}", real=True) for i in range(1, dof + 1)]


def generated_inertia(i: int) -> ImmutableMatrix:
    """``diag(I_{x_ix_i}, I_{y_iy_i}, I_{z_iz_i})`` with real symbols."""
    return ImmutableMatrix(diag(*(Symbol(f"I_{{{a}_{i}{a}_{i}}}", real=True) for a in "xyz")))


def _per_link(values: Any, name: str, dof: int, count: str, per: str = "link") -> list:
    """``values`` as a list of ``dof`` entries, one per ``per``; ``count`` names them in the
    length error."""
    message = f"{name} must be a sequence with one entry per {per}, got {values!r}"
    values = list(checks.collection(values, name, message))
    if len(values) != dof:
        raise InvalidValueError(
            name,
            len(values),
            f"{dof} entries",
            f"{name}: Number of {count} must equal the DOF ({dof}), got {len(values)}",
        )
    return values


class DynamicParameters:
    """Checked storage of the dynamic parameters, with where each one came from.

    Parameters
    ----------
    dof : int
        Number of links.
    """

    def __init__(self, dof: int) -> None:
        self.dof = dof
        self._masses: tuple | None = None
        self._cm_positions: tuple | None = None
        self._inertias: tuple | None = None
        self._gravity: ImmutableMatrix | None = None
        self.sources = {
            "masses": NOT_SET,
            "inertia_tensors": NOT_SET,
            "cm_positions": NOT_SET,
            "gravity": NOT_SET,
        }
        self._joint_coefficients = {name: (S.Zero,) * dof for name in JOINT_COEFFICIENTS}
        self.sources.update({name: "default (zero)" for name in JOINT_COEFFICIENTS})

    # masses
    @property
    def masses(self) -> list:
        """Link masses (kg), a new list; ``InvalidValueError`` while not set."""
        if self._masses is None:
            raise InvalidValueError(
                "masses",
                None,
                "set",
                "masses are not defined: set robot.masses (a sequence of numbers or symbols, or "
                "None)",
            )
        return list(self._masses)

    def set_masses(self, masses: Any) -> None:
        """``dof`` masses (finite, real, ``>= 0`` when numeric), or ``None`` for ``m_1 .. m_n``."""
        if masses is None:
            self._masses = tuple(generated_masses(self.dof))
            self.sources["masses"] = "assumed (symbolic m_i)"
            return
        values = _per_link(masses, "masses", self.dof, "masses")
        self._masses = tuple(checks.link_mass(m, k) for k, m in enumerate(values, start=1))
        self.sources["masses"] = EXPLICIT

    # centres of mass
    @property
    def cm_positions(self) -> list[Matrix]:
        """Centre of mass of each link, 3x1 in frame {i} (fresh copies)."""
        if self._cm_positions is None:
            raise InvalidValueError(
                "cm_positions",
                None,
                "set",
                "Center of mass positions are not defined: set robot.cm_positions",
            )
        return [Matrix(p) for p in self._cm_positions]

    def set_cm_positions(self, positions: Any) -> None:
        """``dof`` 3-vectors, the centre of mass of link ``i`` in frame {i}."""
        positions = _per_link(positions, "cm_positions", self.dof, "center of mass positions")
        self._cm_positions = tuple(
            checks.centre_of_mass(p, k) for k, p in enumerate(positions, start=1)
        )
        self.sources["cm_positions"] = EXPLICIT

    # inertia tensors
    @property
    def inertia_tensors(self) -> list[Matrix]:
        """3x3 inertia of each link about its centre of mass, axes of {i} (fresh copies)."""
        if self._inertias is None:
            raise InvalidValueError(
                "inertia_tensors",
                None,
                "set",
                "Inertia tensors are not defined: set robot.inertia_tensors (3x3 matrices, or "
                "None)",
            )
        return [Matrix(I) for I in self._inertias]

    def set_inertia_tensors(self, tensors: Any) -> None:
        """``dof`` symmetric 3x3 tensors (numeric ones PSD, triangle inequality), or ``None``."""
        if tensors is None:
            self._inertias = tuple(generated_inertia(i) for i in range(1, self.dof + 1))
            self.sources["inertia_tensors"] = "assumed (diagonal symbolic)"
            return
        tensors = _per_link(tensors, "inertia_tensors", self.dof, "inertia tensors")
        self._inertias = tuple(
            checks.inertia_tensor(tensor, k, triangle_inequality="warn")
            for k, tensor in enumerate(tensors, start=1)
        )
        self.sources["inertia_tensors"] = EXPLICIT

    # gravity
    @property
    def gravity(self) -> Matrix:
        """3x1 gravitational acceleration in the world frame (a copy)."""
        if self._gravity is None:
            raise InvalidValueError(
                "gravity",
                None,
                "set",
                "Gravity acceleration is not defined: set robot.gravity, e.g. (0, 0, -9.81)",
            )
        return Matrix(self._gravity)

    def set_gravity(self, gravity: Any) -> None:
        """A 3-vector of finite real components (m/s^2)."""
        try:
            vector = checks.gravity_vector(gravity)
        except InvalidValueError as error:
            raise InvalidValueError(
                error.argument, gravity, error.expected, f"Gravity acceleration: {error}"
            ) from error
        self._gravity, self.sources["gravity"] = vector, EXPLICIT

    # per-joint armature and friction
    def joint_coefficients(self, name: str) -> list:
        """The ``dof`` coefficients ``name`` (a key of ``JOINT_COEFFICIENTS``), a new list."""
        return list(self._joint_coefficients[name])

    def set_joint_coefficients(self, name: str, values: Any) -> None:
        """``dof`` coefficients ``name`` (finite, real, ``>= 0`` when numeric), or ``None`` for
        real symbols (``Ia_i``, ``Fv_i``, ``Fc_i``)."""
        label, unit, prefix = JOINT_COEFFICIENTS[name]
        if values is None:
            generated = (Symbol(f"{prefix}_{i}", real=True) for i in range(1, self.dof + 1))
            self._joint_coefficients[name] = tuple(generated)
            self.sources[name] = f"assumed (symbolic {prefix}_i)"
            return
        values = _per_link(values, name, self.dof, f"{label} coefficients", per="joint")
        self._joint_coefficients[name] = tuple(
            checks.joint_coefficient(value, f"{label} of joint {k}", unit)
            for k, value in enumerate(values, start=1)
        )
        self.sources[name] = EXPLICIT
