# %% [markdown]
# # Anthropomorphic RRR arm
#
# The first three joints of an industrial arm (docs: Examples → Anthropomorphic RRR): forward
# kinematics, the Jacobian determinant and its singularities, closed-form against numerical
# inverse kinematics, manipulability and the workspace shell.
#
# Run: `python examples/anthropomorphic_rrr.py [--out FOLDER]` (a temporary folder by default).

# %%
import argparse
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display
from sympy import pi, pprint, simplify

from moro import Robot
from moro.abc import a2, a3, q1, q2, q3
from moro.differential_kinematics import manipulability
from moro.inverse_kinematics import solve_position_ik
from moro.visualization import RobotVisualizer, plot_workspace
from moro.workspace import sample_workspace

parser = argparse.ArgumentParser(description="Anthropomorphic RRR arm: kinematics, IK, workspace.")
parser.add_argument("--out", type=Path, default=None, help="folder for the pictures")
OUT = parser.parse_known_args()[0].out or Path(tempfile.mkdtemp(prefix="moro-rrr-"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Model and wrist position

# %%
arm = Robot(
    (0, pi / 2, 0, q1),
    (a2, 0, 0, q2),
    (a3, 0, 0, q3),
)
display(arm)  # in a notebook: the DH table (HTML and LaTeX)
pprint(arm.T[:3, 3])

# %% [markdown]
# ## Singularities: det(Jv) = -a2 a3 sin(q3) (a2 cos q2 + a3 cos(q2 + q3))

# %%
determinant = simplify(arm.J[:3, :].det())
pprint(determinant)

lengths = {a2: 0.5, a3: 0.4}
numeric = arm.numeric(lengths)
display(numeric)
q3_values = np.linspace(-np.pi, np.pi, 121)
w = [
    manipulability(arm, [0.0, 0.3, angle], task="linear", parameters=lengths) for angle in q3_values
]
# Closed form: |det Jv| = a2 a3 |sin q3 (a2 cos q2 + a3 cos(q2 + q3))|
expected = (
    0.5 * 0.4 * np.abs(np.sin(q3_values) * (0.5 * np.cos(0.3) + 0.4 * np.cos(0.3 + q3_values)))
)
assert np.allclose(w, expected)


# %% [markdown]
# ## Closed-form inverse kinematics (four solutions) against the numerical solver


# %%
def closed_form_ik(p, a2=0.5, a3=0.4):
    """The four joint solutions (q1, q2, q3) placing the wrist point at p."""
    px, py, pz = p
    c3 = (px**2 + py**2 + pz**2 - a2**2 - a3**2) / (2 * a2 * a3)
    solutions = []
    for s3 in (np.sqrt(1 - c3**2), -np.sqrt(1 - c3**2)):
        for facing in (1, -1):
            rho = facing * np.hypot(px, py)
            q1 = np.arctan2(facing * py, facing * px)
            q2 = np.arctan2(
                (a2 + a3 * c3) * pz - a3 * s3 * rho, (a2 + a3 * c3) * rho + a3 * s3 * pz
            )
            solutions.append(np.array([q1, q2, np.arctan2(s3, c3)]))
    return solutions


target = np.array([0.3, 0.4, 0.5])
for q in closed_form_ik(target):
    assert np.allclose(numeric.fk(q)[:3, 3], target)
    print("closed form:", q.round(4))
solution = solve_position_ik(arm, target, q0=[0.9, 0.5, -1.0], parameters=lengths)
print("numerical:  ", np.round(solution.q, 4), solution.converged)
display(solution)

# %% [markdown]
# ## Workspace: a spherical shell between |a2 - a3| and a2 + a3

# %%
workspace = sample_workspace(arm, samples=3000, seed=2, parameters=lengths)
radii = np.linalg.norm(workspace.points, axis=1)
print(workspace, "radii from", radii.min().round(3), "to", radii.max().round(3))
display(workspace)

# %% [markdown]
# ## Pictures

# %%
viz = RobotVisualizer(arm)
fig, ax = viz.plot(solution.q, parameters=lengths)
fig.savefig(OUT / "anthropomorphic_rrr.png", dpi=80)

fig, ax = plot_workspace(workspace, marker_size=2)
fig.savefig(OUT / "anthropomorphic_rrr_workspace.png", dpi=80)

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(q3_values, w)
ax.set_xlabel("q3 (rad), with q1 = 0, q2 = 0.3")
ax.set_ylabel("manipulability (m³)")
fig.tight_layout()
fig.savefig(OUT / "anthropomorphic_rrr_manipulability.png", dpi=80)
for path in sorted(OUT.glob("anthropomorphic_rrr*")):
    print("wrote", path)
