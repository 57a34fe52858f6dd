# %% [markdown]
# # Planar 2R manipulator
#
# The complete kinematic workflow on a two-link planar arm (docs: Examples → Planar 2R):
# DH model, forward kinematics, end-effector position, geometric Jacobian, numerical
# evaluation, and pictures (a Matplotlib PNG, a three.js page and an animated GIF).
#
# Run: `python examples/planar_2r.py [--out FOLDER]` (a temporary folder by default).

# %%
import argparse
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import display
from sympy import pi, pprint

from moro import Robot
from moro.abc import l1, l2, q1, q2
from moro.trajectory import joint_trajectory
from moro.visualization import RobotVisualizer

parser = argparse.ArgumentParser(description="Planar 2R manipulator: kinematics and pictures.")
parser.add_argument("--out", type=Path, default=None, help="folder for the pictures")
OUT = parser.parse_known_args()[0].out or Path(tempfile.mkdtemp(prefix="moro-planar-2r-"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Robot model: one DH row `(a, alpha, d, theta, type)` per joint

# %%
robot = Robot(
    (l1, 0, 0, q1, "r"),
    (l2, 0, 0, q2, "r"),
)
print(robot, "with", robot.dof, "joints:", robot.qs)
pprint(robot.dh_table)
display(robot)  # in a notebook: the DH table (HTML and LaTeX)

# %% [markdown]
# ## Forward kinematics and end-effector position

# %%
T = robot.T
pprint(T)
assert robot.T_i0(2) == robot.T  # frame {2} is the end-effector frame
p = robot.T[:3, 3]

# %% [markdown]
# ## Geometric Jacobian: linear rows `Jv`, angular rows `Jw`

# %%
J = robot.J
pprint(J[:3, :])
pprint(J[3:, :])

# %% [markdown]
# ## Numerical evaluation at l1 = 1.0, l2 = 0.8, q1 = pi/4, q2 = -pi/6

# %%
values = {l1: 1.0, l2: 0.8, q1: pi / 4, q2: -pi / 6}
print("p =", list(p.subs(values).evalf(6)))
pprint(robot.J.subs(values).evalf(6))

# The numeric (Pinocchio) model gives the same numbers.
numeric = robot.numeric({l1: 1.0, l2: 0.8})
display(numeric)
q = np.array([np.pi / 4, -np.pi / 6])
assert np.allclose(numeric.fk(q), np.array(robot.T.subs(values), dtype=float))
assert np.allclose(numeric.jacobian(q), np.array(robot.J.subs(values), dtype=float))

# %% [markdown]
# ## Pictures

# %%
viz = RobotVisualizer(robot)
fig, ax = viz.plot(values)  # shown inline in a notebook
motion = joint_trajectory([0.0, 0.0], [np.pi / 4, -np.pi / 6], np.linspace(0, 1, 16))
written = [
    viz.save(OUT / "planar_2r.png", values, dpi=80),
    viz.save(OUT / "planar_2r.html", values),
    viz.save(OUT / "planar_2r_motion.gif", motion, parameters={l1: 1.0, l2: 0.8}, interval=80),
]
for path in written:
    print("wrote", path)
