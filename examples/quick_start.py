# %% [markdown]
# # Quick start: the planar 2R manipulator
#
# The symbolic model (forward kinematics `T`, geometric Jacobian `J`), its values at the seed
# configuration, the same numbers from the Pinocchio-backed numeric robot, and two pictures:
# a Matplotlib PNG and a self-contained three.js page.
#
# Run: `python examples/quick_start.py [--out FOLDER]` (pictures go to a temporary folder by
# default).

# %%
import argparse
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import display
from sympy import pi, pprint

from moro import Robot
from moro.abc import l1, l2, q1, q2
from moro.visualization import RobotVisualizer

# %%
robot = Robot(
    (l1, 0, 0, q1, "r"),
    (l2, 0, 0, q2, "r"),
)
print(robot, "with", robot.dof, "joints:", robot.qs)
display(robot)  # in a notebook: the DH table (HTML and LaTeX)
print("\nForward kinematics T (frame {2} in the base frame):")
pprint(robot.T)
print("\nGeometric Jacobian J (rows vx, vy, vz, wx, wy, wz):")
pprint(robot.J)

# %%
values = {l1: 1.0, l2: 0.8, q1: pi / 4, q2: -pi / 6}
print("\nAt l1 = 1.0, l2 = 0.8, q1 = pi/4, q2 = -pi/6:")
print("T =")
pprint(robot.T.subs(values).evalf(6))
print("J =")
pprint(robot.J.subs(values).evalf(6))

# %%
numeric = robot.numeric({l1: 1.0, l2: 0.8})
display(numeric)
q = np.array([np.pi / 4, -np.pi / 6])
print("\nThe numeric robot (Pinocchio) agrees:")
print("fk(q) position:", numeric.fk(q)[:3, 3].round(6))
print(
    "max |J_numeric - J_symbolic|:",
    np.abs(numeric.jacobian(q) - np.array(robot.J.subs(values), dtype=float)).max(),
)

# %%
fig, ax = RobotVisualizer(robot).plot(values)  # shown inline in a notebook


# %%
def write_pictures(out: Path) -> list[str]:
    """Write the Matplotlib picture and the three.js page of the seed configuration."""
    out.mkdir(parents=True, exist_ok=True)
    viz = RobotVisualizer(robot)
    return [viz.save(out / "planar_2r.png", values), viz.save(out / "planar_2r.html", values)]


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=None, help="folder for the pictures")
    arguments, _ = parser.parse_known_args()  # tolerates Jupyter's own arguments
    folder = arguments.out or Path(tempfile.mkdtemp(prefix="moro-quick-start-"))
    for written in write_pictures(folder):
        print("wrote", written)
