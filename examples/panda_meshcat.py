# %% [markdown]
# # The Panda in meshcat
#
# The Franka Emika Panda drawn in meshcat (docs: Examples → Panda in meshcat): the DH model
# against the example-robot-data URDF, offline meshcat pages with primitives and with the URDF
# meshes, and a recorded motion. Open the written `.html` files in a browser.
#
# Run: `python examples/panda_meshcat.py [--out FOLDER] [--live]` (a temporary folder by
# default; `--live` also serves the motion in a live viewer on 127.0.0.1 until you press Enter).

# %%
import argparse
import tempfile
from pathlib import Path

import numpy as np
from IPython.display import display

from moro import robots
from moro.trajectory import joint_trajectory
from moro.visualization import RobotVisualizer

parser = argparse.ArgumentParser(
    description="The Panda in meshcat: static pages and a live viewer."
)
parser.add_argument("--out", type=Path, default=None, help="folder for the pages and pictures")
parser.add_argument("--live", action="store_true", help="also open a live meshcat viewer")
ARGUMENTS = parser.parse_known_args()[0]
OUT = ARGUMENTS.out or Path(tempfile.mkdtemp(prefix="moro-panda-"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Two models of the Panda agree (flange at the ready pose: 0.30689, 0, 0.59028 m)

# %%
panda = robots.panda()
imported = robots.load("panda")
q_ready = np.array([0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4])
flange = panda.numeric().fk(q_ready)
assert np.abs(imported.numeric().fk(q_ready) - flange).max() < 1e-9
assert np.allclose(flange[:3, 3], [0.30689, 0, 0.59028], atol=5e-5)
print(panda, "flange at the ready pose:", flange[:3, 3].round(5))
display(panda)  # in a notebook: the DH table (HTML and LaTeX)
display(imported.numeric())

# %% [markdown]
# ## Static pages: primitives, URDF meshes, a motion

# %%
panda_urdf = robots.urdf_path("panda")  # found through the installed package's metadata

viz = RobotVisualizer(panda)
motion = joint_trajectory(np.zeros(7), q_ready, np.linspace(0, 2, 21))
written = [
    viz.plot(q_ready, backend="meshcat").save(OUT / "panda_primitives.html"),
    viz.plot(q_ready, backend="meshcat", urdf=panda_urdf).save(OUT / "panda_meshes.html"),
    viz.animate(motion, backend="meshcat", urdf=panda_urdf).save(OUT / "panda_motion.html"),
    viz.save(OUT / "panda_ready.png", q_ready, dpi=80),
]
for path in written:
    print("wrote", path)
fig, ax = viz.plot(q_ready)  # shown inline in a notebook

# %% [markdown]
# ## The live viewer (only with --live): a meshcat server on 127.0.0.1

# %%
if ARGUMENTS.live:
    live = viz.animate(motion, backend="meshcat", live=True, urdf=panda_urdf)
    print("open", live.url)
    input("press Enter to stop the viewer ")
    viz.close()
