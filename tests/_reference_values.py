"""Published values from ``shared/spec/reference-robots.md``, in one place for every test.

Sources: Puma 560, Corke and Armstrong-Helouvry (standard DH, no pedestal, g = 9.81 along -z);
UR5 (CB3) and Panda, the manufacturers' DH tables. The file rounds to 4-5 decimals: compare
with ``PUBLISHED_TOLERANCE``.
"""

from __future__ import annotations

from sympy import pi

PUBLISHED_TOLERANCE = 5e-5

# Puma 560 named poses (exact, so they can be substituted symbolically too).
PUMA_QZ = (0, 0, 0, 0, 0, 0)
PUMA_QN = (0, pi / 4, pi, 0, pi / 4, 0)
PUMA_FK_QZ_POSITION = (0.4521, -0.15005, 0.4318)  # R = I
PUMA_PEDESTAL = 0.67183  # as a base transform, z at qz becomes 1.10363
PUMA_GRAVITY_QN = (0, 31.6399, 6.0351, 0, 0.0283, 0)  # holding torques, N m
PUMA_GRAVITY_QZ = (0, 37.4837, 0.2489, 0, 0, 0)
PUMA_JACOBIAN_QN = (  # base frame, rows vx vy vz wx wy wz
    (0.15005, 0.01435, 0.31968, 0, 0, 0),
    (0.5963, 0, 0, 0, 0, 0),
    (0, 0.5963, 0.29097, 0, 0, 0),
    (0, 0, 0, 0.70711, 0, 1),
    (0, -1, -1, 0, -1, 0),
    (1, 0, 0, -0.70711, 0, 0),
)
PUMA_MANIPULABILITY_QN = 0.0786  # Yoshikawa

# UR5 flange (tool0) poses: (q, R, p).
UR5_POSES = {
    "zero": (
        (0, 0, 0, 0, 0, 0),
        ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
        (-0.81725, -0.19145, -0.005491),
    ),
    "upright": (
        (0, -pi / 2, 0, -pi / 2, 0, 0),
        ((-1, 0, 0), (0, 0, -1), (0, -1, 0)),
        (0, -0.19145, 1.00106),
    ),
}

# Panda flange (panda_link8) poses: (q, R, p).
_S = 0.7071067811865476
PANDA_POSES = {
    "zero": ((0,) * 7, ((1, 0, 0), (0, -1, 0), (0, 0, -1)), (0.088, 0, 0.926)),
    "ready": (
        (0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4),
        ((_S, -_S, 0), (-_S, -_S, 0), (0, 0, -1)),
        (0.30689, 0, 0.59028),
    ),
}
