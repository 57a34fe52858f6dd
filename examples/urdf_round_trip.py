# %% [markdown]
# # URDF round trip
#
# A DH robot through URDF and back (docs: Examples → URDF round trip): the Puma 560 with its
# inertials exported, read by Pinocchio and yourdfpy, imported back as DH rows with the same
# kinematics and dynamics; the Panda converted between modified and standard DH through URDF;
# the UR5 of example-robot-data with its limits and meshes.
#
# Run: `python examples/urdf_round_trip.py [--out FOLDER]` (a temporary folder by default).

# %%
import argparse
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pinocchio as pin
import yourdfpy
from IPython.display import display

from moro import Robot, robots
from moro.visualization import RobotVisualizer

parser = argparse.ArgumentParser(description="URDF round trip of the Puma 560 and the Panda.")
parser.add_argument("--out", type=Path, default=None, help="folder for the URDF files and pictures")
OUT = parser.parse_known_args()[0].out or Path(tempfile.mkdtemp(prefix="moro-urdf-"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Export the Puma 560 (kinematics, limits and inertials)

# %%
puma = robots.puma560()
display(puma)  # in a notebook: the DH table (HTML and LaTeX)
puma_file = OUT / "puma560.urdf"
text = puma.to_urdf(puma_file, name="puma560")
print(text.count("<joint "), "joints,", text.count("<inertial>"), "inertials in", puma_file)

# %% [markdown]
# ## Independent readers: Pinocchio and yourdfpy

# %%
model = pin.buildModelFromXML(text)
data = model.createData()
tool = model.getFrameId("tool0")
numeric = puma.numeric()
display(numeric)
rng = np.random.default_rng(3)
q, qd, qdd = rng.uniform(-1, 1, (3, 6))
pin.framesForwardKinematics(model, data, q)
print("FK difference:  ", np.abs(data.oMf[tool].homogeneous - numeric.fk(q)).max())
print(
    "RNEA difference:", np.abs(pin.rnea(model, data, q, qd, qdd) - numeric.rnea(q, qd, qdd)).max()
)
urdf = yourdfpy.URDF.load(str(puma_file))
print("yourdfpy:", urdf.robot.name, len(urdf.actuated_joints), "actuated joints")

# %% [markdown]
# ## Import back: the same DH table, the same dynamics

# %%
back = Robot.from_urdf(puma_file)
print(repr(back.dh_table))
imported = back.numeric()
assert np.abs(imported.fk(q) - numeric.fk(q)).max() < 1e-12
assert np.abs(imported.rnea(q, qd, qdd) - numeric.rnea(q, qd, qdd)).max() < 1e-10

# %% [markdown]
# ## The Panda: modified DH -> URDF -> standard DH (and back to modified)

# %%
panda = robots.panda()
panda_file = OUT / "panda.urdf"
panda.to_urdf(panda_file)
standard = Robot.from_urdf(panda_file)
modified = Robot.from_urdf(panda_file, convention="modified")
print(repr(standard.dh_table))
q7 = rng.uniform(-1, 1, 7)
for other in (standard, modified):
    assert np.abs(other.numeric().fk(q7) - panda.numeric().fk(q7)).max() < 1e-12

# %% [markdown]
# ## An arm of example-robot-data, meshes and all
#
# The UR5 of example-robot-data keeps its velocity and effort limits and its visual and
# collision meshes (``package://`` names) through ``to_urdf`` and back; meshcat draws the
# imported robot with its meshes.

# %%
ur5 = Robot.from_urdf("ur5")
ur5_file = OUT / "ur5_meshes.urdf"
ur5.to_urdf(ur5_file)
ur5_back = Robot.from_urdf(ur5_file, package_dirs=[robots.package_directory()])
print("velocity limits:", ur5_back.velocity_limits)
same = all(m.path == n.path for m, n in zip(ur5.meshes, ur5_back.meshes))
print(len(ur5_back.meshes), "meshes, the same files:", same)
q6 = rng.uniform(-1, 1, 6)
for call in ("fk", "mass_matrix"):
    a, b = (getattr(robot.numeric(), call)(q6) for robot in (ur5, ur5_back))
    print(f"{call} difference:", np.abs(a - b).max())
ur5_page = RobotVisualizer(ur5_back).plot(q6, backend="meshcat")

# %% [markdown]
# ## Pictures: the original and the imported Puma, and the exported file in meshcat

# %%
fig = plt.figure(figsize=(10, 5))
for index, (robot, title) in enumerate(
    [(puma, "DH catalogue"), (back, "imported from URDF")], start=1
):
    ax = fig.add_subplot(1, 2, index, projection="3d")
    RobotVisualizer(robot).plot(q, ax=ax)
    ax.set_title(title)
fig.savefig(OUT / "puma560_round_trip.png", dpi=80)
page = RobotVisualizer(back).plot(q, backend="meshcat", urdf=puma_file)
written = [
    OUT / "puma560_round_trip.png",
    page.save(OUT / "puma560_urdf_meshcat.html"),
    ur5_page.save(OUT / "ur5_meshes_meshcat.html"),
]
for path in written:
    print("wrote", path)
