# %% [markdown]
# # UR5 inverse kinematics
#
# Numerical pose IK of the UR5 (docs: Examples → UR5 inverse kinematics): one pose, a
# straight-line Cartesian motion with a rotation solved point by point, the joint rates against
# velocity IK, and the DH model against the manufacturer's URDF.
#
# Run: `python examples/ur5_inverse_kinematics.py [--out FOLDER]` (a temporary folder by default).

# %%
import argparse
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

from moro import robots
from moro.differential_kinematics import manipulability, solve_velocity_ik
from moro.inverse_kinematics import solve_pose_ik, solve_pose_trajectory
from moro.trajectory import pose_trajectory
from moro.transformations import rotx
from moro.visualization import RobotVisualizer

parser = argparse.ArgumentParser(description="UR5 inverse kinematics: a pose and a Cartesian path.")
parser.add_argument("--out", type=Path, default=None, help="folder for the pictures")
OUT = parser.parse_known_args()[0].out or Path(tempfile.mkdtemp(prefix="moro-ur5-ik-"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## One pose: 0.1 m along x, 0.25 m along y, 0.15 m down, turned 0.5 rad about x

# %%
ur5 = robots.ur5()
numeric = ur5.numeric()
display(ur5)  # in a notebook: the DH table (HTML and LaTeX)
display(numeric)
q_home = np.array([0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, -np.pi / 2, 0.0])
T_home = numeric.fk(q_home)
T_goal = T_home.copy()
T_goal[:3, 3] += [0.1, 0.25, -0.15]
T_goal[:3, :3] = np.array(rotx(0.5), dtype=float) @ T_home[:3, :3]

goal = solve_pose_ik(ur5, T_goal, q0=q_home)
display(goal)
assert goal.converged and np.abs(numeric.fk(goal.q) - T_goal).max() < 1e-6

# %% [markdown]
# ## The Cartesian motion, solved pose by pose

# %%
t = np.linspace(0, 2, 41)
path = pose_trajectory(T_home, T_goal, t)
solution = solve_pose_trajectory(ur5, path.poses, q_home)
qs = np.array(solution.qs)
print(path, solution)
display(solution)
assert solution.converged and np.abs(numeric.fk(qs) - path.poses).max() < 1e-6

# %% [markdown]
# ## Joint rates: velocity IK of the path twist against finite differences

# %%
k = 20
twist = np.concatenate([path.v[k], path.omega[k]])
qd = np.array(solve_velocity_ik(ur5, qs[k], twist).qd, dtype=float).ravel()
finite_difference = (qs[k + 1] - qs[k - 1]) / (t[k + 1] - t[k - 1])
print("velocity IK:", qd.round(3), "\nfinite diff:", finite_difference.round(3))
w = [manipulability(ur5, q, task="twist") for q in qs]

# %% [markdown]
# ## The DH model against the example-robot-data URDF

# %%
from_urdf = robots.load("ur5")
print("max pose difference DH vs URDF:", np.abs(from_urdf.numeric().fk(qs) - numeric.fk(qs)).max())

# %% [markdown]
# ## Pictures: joint path, manipulability, final pose and an animation page

# %%
fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
top.plot(t, qs)
top.set_ylabel("joint angle (rad)")
top.set_ylim(-2.8, 3.4)
top.legend([f"q{j}" for j in range(1, 7)], ncol=6, loc="upper center")
bottom.plot(t, w)
bottom.set_xlabel("time (s)")
bottom.set_ylabel("manipulability")
fig.tight_layout()
fig.savefig(OUT / "ur5_joint_path.png", dpi=80)

viz = RobotVisualizer(ur5)
written = [
    viz.save(OUT / "ur5_goal.png", qs[-1], dpi=80),
    viz.save(OUT / "ur5_motion.html", qs[::2]),
]
for path in [OUT / "ur5_joint_path.png", *written]:
    print("wrote", path)
