"""Dynamic parameters of a robot's links: masses, centres of mass, inertia tensors, gravity.

Conventions: the centre of mass of link i is given in frame {i}; its inertia tensor is about
the centre of mass with axes parallel to {i}; gravity is the acceleration vector in the world
frame (frame {0} unless the robot has a base).
Generated symbols are ``real=True`` (``m_i`` equals ``moro.abc.m<i>``).
"""

from __future__ import annotations

import numpy as np
from sympy import ImmutableMatrix, Matrix, Symbol, diag

from moro._model.checks import three_vector
from moro._model.dh_rows import to_expression

EXPLICIT = "explicit"
NOT_SET = "NOT SET"


def generated_masses(dof: int) -> list[Symbol]:
    """``m_1 .. m_dof`` (real)."""
    return [Symbol(f"m_{i}", real=True) for i in range(1, dof + 1)]


def generated_inertia(i: int) -> ImmutableMatrix:
    """``diag(I_{x_ix_i}, I_{y_iy_i}, I_{z_iz_i})`` with real symbols."""
    return ImmutableMatrix(diag(*(Symbol(f"I_{{{a}_{i}{a}_{i}}}", real=True) for a in "xyz")))


def _sequence(values, name: str) -> list:
    """``values`` as a list, or a ``TypeError`` naming ``name`` when it is not a sequence."""
    if isinstance(values, str) or not hasattr(values, "__iter__"):
        raise TypeError(f"{name} must be a sequence with one entry per link, got {values!r}")
    return list(values)


def _shape(value) -> str:
    """The NumPy shape of ``value`` for an error message (``"ragged"`` when it has none)."""
    try:
        return str(np.shape(value))
    except ValueError:
        return "ragged"


class DynamicParameters:
    """Validated storage of the dynamic parameters, with where each one came from."""

    def __init__(self, dof: int):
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

    # masses
    @property
    def masses(self) -> list:
        if self._masses is None:
            raise ValueError(
                "masses are not defined: set robot.masses (a sequence of numbers or symbols, or None)"
            )
        return list(self._masses)

    def set_masses(self, masses) -> None:
        if masses is None:
            self._masses, self.sources["masses"] = (
                tuple(generated_masses(self.dof)),
                "assumed (symbolic m_i)",
            )
            return
        values = [
            to_expression(m, f"mass of link {k}")
            for k, m in enumerate(_sequence(masses, "masses"), start=1)
        ]
        if len(values) != self.dof:
            raise ValueError(f"Number of masses must equal the DOF ({self.dof}), got {len(values)}")
        self._masses, self.sources["masses"] = tuple(values), EXPLICIT

    # centres of mass
    @property
    def cm_positions(self) -> list[Matrix]:
        if self._cm_positions is None:
            raise ValueError("Center of mass positions are not defined: set robot.cm_positions")
        return [Matrix(p) for p in self._cm_positions]

    def set_cm_positions(self, positions) -> None:
        positions = _sequence(positions, "cm_positions")
        if len(positions) != self.dof:
            raise ValueError(
                f"Number of center of mass positions must equal the DOF ({self.dof}), got {len(positions)}"
            )
        self._cm_positions = tuple(
            ImmutableMatrix(three_vector(p, f"center of mass of link {k}"))
            for k, p in enumerate(positions, start=1)
        )
        self.sources["cm_positions"] = EXPLICIT

    # inertia tensors
    @property
    def inertia_tensors(self) -> list[Matrix]:
        if self._inertias is None:
            raise ValueError(
                "Inertia tensors are not defined: set robot.inertia_tensors (3x3 matrices, or None)"
            )
        return [Matrix(I) for I in self._inertias]

    def set_inertia_tensors(self, tensors) -> None:
        if tensors is None:
            self._inertias = tuple(generated_inertia(i) for i in range(1, self.dof + 1))
            self.sources["inertia_tensors"] = "assumed (diagonal symbolic)"
            return
        tensors = _sequence(tensors, "inertia_tensors")
        if len(tensors) != self.dof:
            raise ValueError(
                f"Number of inertia tensors must equal the DOF ({self.dof}), got {len(tensors)}"
            )
        checked = []
        for k, tensor in enumerate(tensors, start=1):
            try:
                I = Matrix(tensor)
            except Exception as error:
                raise ValueError(
                    f"inertia tensor of link {k} must be a 3x3 matrix, got shape {_shape(tensor)}: {tensor!r}"
                ) from error
            if I.shape != (3, 3):
                raise ValueError(
                    f"inertia tensor of link {k} must be a 3x3 matrix, got shape {I.shape}"
                )
            checked.append(ImmutableMatrix(I))
        self._inertias, self.sources["inertia_tensors"] = tuple(checked), EXPLICIT

    # gravity
    @property
    def gravity(self) -> Matrix:
        if self._gravity is None:
            raise ValueError(
                "Gravity acceleration is not defined: set robot.gravity, e.g. (0, 0, -9.81)"
            )
        return Matrix(self._gravity)

    def set_gravity(self, gravity) -> None:
        try:
            vector = three_vector(gravity, "Gravity acceleration")
        except ValueError as error:
            raise ValueError(
                f"Gravity acceleration must have three components, got {gravity!r}"
            ) from error
        self._gravity, self.sources["gravity"] = ImmutableMatrix(vector), EXPLICIT
