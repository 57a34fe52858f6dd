"""The geometry of one DH row, for both conventions, as a sequence of elementary motions.

Standard (classic) DH: ``T_i^{i-1} = Rz(theta) Tz(d) Tx(a) Rx(alpha)``; modified (Craig) DH:
``Rx(alpha) Tx(a) Rz(theta) Tz(d)``, where row i carries the ``a`` and ``alpha`` of the
previous link. The joint moves ``Rz(theta)`` (revolute) or ``Tz(d)`` (prismatic). The values
may be numbers or SymPy expressions: this module only says in which order the four elementary
motions compose, so the symbolic kinematics, the symbolic dynamics and the numeric chain all
read the convention from one place.
"""

from __future__ import annotations

from typing import Any, NamedTuple

STANDARD = "standard"
MODIFIED = "modified"
CONVENTIONS = (STANDARD, MODIFIED)

ROTATION_X, ROTATION_Z, TRANSLATION_X, TRANSLATION_Z = "Rx", "Rz", "Tx", "Tz"


class Motion(NamedTuple):
    """One elementary motion: ``kind`` is ``"Rx"``, ``"Rz"`` (angle, rad), ``"Tx"`` or ``"Tz"``
    (length, m); ``joint`` is True for the motion the joint variable drives."""

    kind: str
    value: Any
    joint: bool = False


def row_motions(
    a: Any, alpha: Any, d: Any, theta: Any, joint_type: str, convention: str
) -> tuple[Motion, Motion, Motion, Motion]:
    """The four motions of a DH row in the order they compose (left to right).

    Parameters
    ----------
    a, alpha, d, theta : number or SymPy expression
        The row's entries (m, rad, m, rad); the joint variable is inside ``theta`` (revolute)
        or ``d`` (prismatic).
    joint_type : str
        ``"r"`` or ``"p"``.
    convention : str
        ``"standard"`` or ``"modified"``.

    Returns
    -------
    tuple of Motion
        ``Rz(theta), Tz(d), Tx(a), Rx(alpha)`` (standard) or ``Rx(alpha), Tx(a), Rz(theta),
        Tz(d)`` (modified), the joint's motion flagged.
    """
    revolute = joint_type == "r"
    rotation_z = Motion(ROTATION_Z, theta, revolute)
    translation_z = Motion(TRANSLATION_Z, d, not revolute)
    if convention == STANDARD:
        return rotation_z, translation_z, Motion(TRANSLATION_X, a), Motion(ROTATION_X, alpha)
    return Motion(ROTATION_X, alpha), Motion(TRANSLATION_X, a), rotation_z, translation_z


def split_at_joint(
    motions: tuple[Motion, ...],
) -> tuple[tuple[Motion, ...], tuple[Motion, ...]]:
    """The motions before the joint's axis frame and from it on.

    In both conventions the joint acts about the z axis of the frame reached by the first
    part; the second part starts with the ``Rz``/``Tz`` pair that holds the joint variable.
    """
    first_z = next(
        k for k, motion in enumerate(motions) if motion.kind in (ROTATION_Z, TRANSLATION_Z)
    )
    return motions[:first_z], motions[first_z:]
