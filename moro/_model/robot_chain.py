"""A symbolic ``Robot`` resolved into an engine-neutral :class:`~moro.chain.Chain`.

Geometry (DH rows, base, tool, limits) must resolve to numbers: symbols left without a value
raise :class:`~moro.errors.MissingParameterError` ("no numerical value"). Dynamic parameters
are optional: when some are unset or unresolved, the chain has no inertials (or no gravity) and
the reason is returned, so that kinematics still works and dynamics can raise it later.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from moro._model import checks
from moro._model.dynamic_parameters import JOINT_COEFFICIENTS
from moro._model.parameters import NumericSubstitution
from moro.chain import Chain, Inertial, Mesh, NumericDHRow, dh_chain


def _numeric_rows(robot, substitution: NumericSubstitution) -> list[NumericDHRow]:
    rows = []
    for k, row in enumerate(robot.dh_rows, start=1):
        revolute = row.joint_type == "r"
        theta0 = row.offset if revolute else row.theta
        d0 = row.d if revolute else row.offset
        values = [substitution.number(x, f"row {k}") for x in (row.a, row.alpha, d0, theta0)]
        rows.append(NumericDHRow(*values, row.joint_type))
    return rows


def _inertials(
    robot, substitution: NumericSubstitution
) -> tuple[list[Inertial] | None, str | None]:
    try:
        masses, coms, tensors = robot.masses, robot.cm_positions, robot.inertia_tensors
    except ValueError as error:
        return None, str(error)
    dynamics = NumericSubstitution(substitution.values)
    inertials = [
        Inertial(
            dynamics.number(m, f"mass of link {k}"), dynamics.array(c).ravel(), dynamics.array(I)
        )
        for k, (m, c, I) in enumerate(zip(masses, coms, tensors), start=1)
    ]
    if dynamics.missing:
        return None, str(dynamics.missing_error())
    return inertials, None


def _joint_coefficients(
    robot, substitution: NumericSubstitution
) -> tuple[list[tuple[float, float, float]] | None, str | None]:
    """Per joint ``(armature, viscous friction, Coulomb friction)`` in numbers, or the reason;
    a coefficient that ``parameters`` makes negative is refused (``InvalidValueError``)."""
    dynamics = NumericSubstitution(substitution.values)
    columns = []
    for name, (label, unit, _) in JOINT_COEFFICIENTS.items():
        numbers = []
        for k, value in enumerate(getattr(robot, name), start=1):
            number = dynamics.number(value, f"{label} of joint {k}")
            if not dynamics.missing:
                checks.joint_coefficient(number, f"{label} of joint {k}", unit)
            numbers.append(number)
        columns.append(numbers)
    if dynamics.missing:
        return None, str(dynamics.missing_error())
    return list(zip(*columns)), None


def _gravity(robot, substitution: NumericSubstitution) -> tuple[np.ndarray, str | None]:
    try:
        gravity = robot.gravity
    except ValueError as error:
        return np.zeros(3), str(error)
    dynamics = NumericSubstitution(substitution.values)
    vector = dynamics.array(gravity).ravel()
    if dynamics.missing:
        return np.zeros(3), str(dynamics.missing_error())
    return vector, None


def robot_chain(
    robot: Any, parameters: Mapping | None = None
) -> tuple[Chain, dict[str, str | None]]:
    """The chain of ``robot`` under ``parameters`` and the reasons dynamics are unavailable.

    The second value maps ``"inertials"``, ``"gravity"`` and ``"friction"`` (armature and
    friction coefficients) to an error message or ``None``; unresolved coefficients are zero on
    the chain's joints.
    """
    substitution = NumericSubstitution(parameters)
    rows = _numeric_rows(robot, substitution)
    base = substitution.array(robot.base, "base")
    tool = substitution.array(robot.tool, "tool")
    limits = [
        (
            substitution.number(lo, f"joint {k} lower limit"),
            substitution.number(hi, f"joint {k} upper limit"),
        )
        for k, (lo, hi) in enumerate(robot.joint_limits, start=1)
    ]
    continuous = robot.continuous_joints  # 1-based
    limits = [(-np.inf, np.inf) if k in continuous else pair for k, pair in enumerate(limits, 1)]
    substitution.raise_if_missing()
    inertials, inertials_error = _inertials(robot, substitution)
    gravity, gravity_error = _gravity(robot, substitution)
    coefficients, friction_error = _joint_coefficients(robot, substitution)
    chain = dh_chain(
        rows,
        robot.convention,
        base=base,
        tool=tool,
        names=robot.joint_names,
        limits=limits,
        inertials=inertials,
        gravity=gravity,
        joint_coefficients=coefficients,
        velocity_limits=robot.velocity_limits,
        effort_limits=robot.effort_limits,
        meshes=[Mesh(m.kind, m.filename, m.path, m.link, m.origin, m.scale) for m in robot.meshes],
    )
    errors = {"inertials": inertials_error, "gravity": gravity_error}
    return chain, {**errors, "friction": friction_error}
