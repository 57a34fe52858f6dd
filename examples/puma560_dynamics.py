# %% [markdown]
# # Puma 560 dynamics
#
# The classic dynamics benchmark (docs: Examples → Puma 560 dynamics): published gravity torques
# from the numeric and the symbolic model, the mass matrix, the torques along a quintic joint
# trajectory and a computed-torque controller in simulation.
#
# Run: `python examples/puma560_dynamics.py [--out FOLDER]` (a temporary folder by default).

# %%
import argparse
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display
from sympy import lambdify

from moro import robots
from moro.dynamics import inverse_dynamics_batch, simulate
from moro.trajectory import joint_trajectory

parser = argparse.ArgumentParser(description="Puma 560 dynamics: gravity, mass matrix, control.")
parser.add_argument("--out", type=Path, default=None, help="folder for the pictures")
OUT = parser.parse_known_args()[0].out or Path(tempfile.mkdtemp(prefix="moro-puma560-"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Gravity torques at the nominal pose qn (published: 0, 31.6399, 6.0351, 0, 0.0283, 0 N m)

# %%
puma = robots.puma560()
numeric = puma.numeric()
display(puma)  # in a notebook: the DH table (HTML and LaTeX)
display(numeric)
qn = np.array([0, np.pi / 4, np.pi, 0, np.pi / 4, 0])
published = np.array([0, 31.6399, 6.0351, 0, 0.0283, 0])
print("numeric G(qn): ", numeric.gravity(qn).round(4))
assert np.allclose(numeric.gravity(qn), published, atol=5e-5)

gravity = lambdify(puma.qs, puma.gravity_vector(), "numpy")  # the symbolic G = dP/dq
symbolic_G = np.array(gravity(*qn), dtype=float).ravel()
print("symbolic G(qn):", symbolic_G.round(4))
assert np.allclose(symbolic_G, numeric.gravity(qn))

# %% [markdown]
# ## The mass matrix: symmetric positive definite, columns from RNEA

# %%
M = numeric.mass_matrix(qn)
assert np.allclose(M, M.T) and np.all(np.linalg.eigvalsh(M) > 0)
zero = np.zeros(6)
for j in range(6):
    assert np.allclose(numeric.rnea(qn, zero, np.eye(6)[j]) - numeric.gravity(qn), M[:, j])
print("M(qn)[:3, :3] =\n", M[:3, :3].round(4))

# %% [markdown]
# ## Torques along a quintic trajectory from the zero pose to the ready pose qr

# %%
qr = np.array([0, np.pi / 2, -np.pi / 2, 0, 0, 0])
t = np.linspace(0, 2, 101)
motion = joint_trajectory(np.zeros(6), qr, t)
torques = inverse_dynamics_batch(puma, motion.q, motion.qd, motion.qdd)
print("peak |tau| per joint (N m):", np.abs(torques).max(axis=0).round(2))
display(motion)

# %% [markdown]
# ## Computed-torque control along the same reference

# %%
duration = 2.0


def reference(time):
    """The quintic of joint_trajectory from 0 to qr in `duration` seconds, and its derivatives."""
    s = min(time / duration, 1.0)
    moving = time < duration
    shape = 10 * s**3 - 15 * s**4 + 6 * s**5
    rate = (30 * s**2 - 60 * s**3 + 30 * s**4) / duration if moving else 0.0
    acceleration = (60 * s - 180 * s**2 + 120 * s**3) / duration**2 if moving else 0.0
    return qr * shape, qr * rate, qr * acceleration


kp, kd = 100.0, 20.0


def computed_torque(time, q, qd):
    q_d, qd_d, qdd_d = reference(time)
    command = qdd_d + kp * (q_d - q) + kd * (qd_d - qd)
    return numeric.mass_matrix(q) @ command + numeric.nle(q, qd)


start = np.array([0.05, -0.05, 0.05, 0, 0, 0])
run = simulate(puma, (0, 3), start, tau=computed_torque, t_eval=np.linspace(0, 3, 61))
print(run, "final error:", np.abs(run.q[-1] - qr).max())
display(run)
tracking = np.array([np.abs(q - reference(time)[0]).max() for time, q in zip(run.t, run.q)])

# %% [markdown]
# ## Pictures

# %%
fig, ax = plt.subplots(figsize=(7, 4))
for j in range(3):
    ax.plot(t, torques[:, j], label=f"joint {j + 1}")
ax.set_xlabel("time (s)")
ax.set_ylabel("torque (N m)")
ax.set_title("Puma 560: torques along the quintic from qz to qr")
ax.legend()
fig.tight_layout()
fig.savefig(OUT / "puma560_torques.png", dpi=80)

fig, ax = plt.subplots(figsize=(7, 3.5))
ax.semilogy(run.t, np.maximum(tracking, 1e-12))
ax.set_xlabel("time (s)")
ax.set_ylabel("max |q_d - q| (rad)")
ax.set_title("Computed-torque control: tracking error")
fig.tight_layout()
fig.savefig(OUT / "puma560_tracking.png", dpi=80)
for path in sorted(OUT.glob("puma560_*")):
    print("wrote", path)
