"""Rotor inertia and friction against roboticstoolbox-python's stock Puma 560, run by hand.

``python tests/benchmarks/bench_friction_rtb.py`` in a separate venv that has
``roboticstoolbox-python`` and moro (rtb is never a dependency of moro or of its tests).

A moro robot is built from the numbers of ``rtb.models.DH.Puma560()`` (its DH rows with the
0.6718 m pedestal in d1, masses, centres of mass, inertias about them, gravity), with the
link-side rotor inertia ``Jm G^2``, viscous friction ``B G^2`` and Coulomb friction ``|G| Tc``.
rtb's Coulomb friction is asymmetric (``Tc+`` for ``qd > 0``, ``Tc-`` for ``qd < 0``) and moro's
is symmetric, so each sign of the velocities is compared with the moro robot of that sign's
coefficients. Printed: the largest torque differences (N m) over random states, per term
(rigid body, rotor inertia, friction) and in all, with rtb's ``rne`` as the reference (its
dynamics are right for an all-revolute arm; see shared PITFALLS for where they are not).
"""

from __future__ import annotations

import warnings

import numpy as np
import roboticstoolbox as rtb

from moro import Robot
from moro.abc import q1, q2, q3, q4, q5, q6
from moro.errors import UnphysicalInertiaWarning

STATES = 200


def moro_puma(stock, armature=True, viscous=True, coulomb_sign=0) -> Robot:
    """The moro twin of rtb's ``stock`` Puma; ``coulomb_sign`` picks Tc+ (1), Tc- (-1) or none."""
    rows = [
        (link.a, link.alpha, link.d, q + link.offset)
        for link, q in zip(stock.links, (q1, q2, q3, q4, q5, q6))
    ]
    robot = Robot(*rows)
    robot.masses = [float(link.m) for link in stock.links]
    robot.cm_positions = [tuple(np.asarray(link.r, float)) for link in stock.links]
    with warnings.catch_warnings():  # link 3's published tensor breaks the triangle inequality
        warnings.simplefilter("ignore", UnphysicalInertiaWarning)
        robot.inertia_tensors = [np.asarray(link.I, float) for link in stock.links]
    robot.gravity = tuple(np.asarray(stock.gravity, float))
    gears = np.array([abs(float(link.G)) for link in stock.links])
    if armature:
        robot.armature = list(np.array([float(link.Jm) for link in stock.links]) * gears**2)
    if viscous:
        robot.viscous_friction = list(np.array([float(link.B) for link in stock.links]) * gears**2)
    if coulomb_sign:
        column = 0 if coulomb_sign > 0 else 1
        tc = np.array([abs(float(link.Tc[column])) for link in stock.links])
        robot.coulomb_friction = list(tc * gears)
    return robot


def rtb_torques(robot, q, qd, qdd) -> np.ndarray:
    return np.array([robot.rne(*state) for state in zip(q, qd, qdd)])


def main() -> None:
    stock = rtb.models.DH.Puma560()
    rigid_rtb = rtb.models.DH.Puma560()
    for link in rigid_rtb.links:
        link.Jm, link.B, link.Tc = 0.0, 0.0, np.zeros(2)
    rotors_rtb = rtb.models.DH.Puma560()
    for link in rotors_rtb.links:
        link.B, link.Tc = 0.0, np.zeros(2)
    rng = np.random.default_rng(0)
    q, qdd = rng.uniform(-np.pi, np.pi, (STATES, 6)), rng.normal(0, 2, (STATES, 6))
    speed = np.abs(rng.normal(0, 2, (STATES, 6))) + 1e-3
    cases = [
        ("rigid body", rigid_rtb, moro_puma(stock, False, False)),
        ("+ rotor inertia Jm G^2", rotors_rtb, moro_puma(stock, True, False)),
    ]
    print(f"{'terms':<34}{'max |tau_moro - tau_rtb| (N m)':>32}{'max |tau_rtb|':>16}")
    for sign in (1, -1):
        cases.append((f"all, Tc{'+' if sign > 0 else '-'} (qd {'>' if sign > 0 else '<'} 0)",
                      stock, moro_puma(stock, True, True, sign)))  # fmt: skip
    for name, reference, robot in cases:
        qd = -speed if "Tc-" in name else speed
        expected = rtb_torques(reference, q, qd, qdd)
        got = robot.numeric().rnea(q, qd, qdd)
        print(f"{name:<34}{np.abs(got - expected).max():>32.2e}{np.abs(expected).max():>16.1f}")
    friction = rtb_torques(stock, q, speed, qdd) - rtb_torques(rotors_rtb, q, speed, qdd)
    moro_friction = moro_puma(stock, True, True, 1).numeric().friction(speed)
    print(f"{'friction alone, qd > 0':<34}{np.abs(moro_friction - friction).max():>32.2e}"
          f"{np.abs(friction).max():>16.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
