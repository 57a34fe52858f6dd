# %% [markdown]
# # Puma 560 parameter identification
#
# Identify the base parameters of a Puma 560 with rotor inertia and friction (docs: Examples →
# Puma 560 identification): drive it along an exciting trajectory, add noise to the torques,
# solve the least-squares problem of the reduced regressor and predict held-out torques.
#
# Run: `python examples/puma560_identification.py [--out FOLDER]` (a temporary folder by default).

# %%
import argparse
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import display

from moro import robots

parser = argparse.ArgumentParser(description="Puma 560 identification of the base parameters.")
parser.add_argument("--out", type=Path, default=None, help="folder for the pictures")
OUT = parser.parse_known_args()[0].out or Path(tempfile.mkdtemp(prefix="moro-identification-"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## The robot: rigid bodies, rotors and friction
#
# Link-side values from the motor data of Corke's Puma 560 (rotor inertia `Jm G²`, viscous
# friction `B G²`, Coulomb friction `|G| Tc⁺`).

# %%
puma = robots.puma560()
puma.armature = [0.784, 2.325, 0.577, 0.191, 0.171, 0.194]
puma.viscous_friction = [5.80, 9.50, 3.98, 0.412, 0.427, 0.216]
puma.coulomb_friction = [24.7, 13.6, 7.09, 0.852, 0.666, 0.304]
numeric = puma.numeric()
display(puma)  # in a notebook: the DH table (HTML and LaTeX)
display(numeric)
true_parameters = np.array(puma.dynamic_parameters_vector(), dtype=float).ravel()
print("standard parameters:", true_parameters.size)

# %% [markdown]
# ## Base parameters (QR of the regressor over random states)

# %%
start = time.perf_counter()
base = puma.base_parameters()
print(f"{len(base.columns)} base parameters in {time.perf_counter() - start:.1f} s")
for expression in base.expressions[:4]:
    print("  ", expression)
true_base = base.combination @ true_parameters

# %% [markdown]
# ## An exciting trajectory: five harmonics per joint, period 10 s


# %%
def fourier_trajectory(times, seed, harmonics=5, period=10.0):
    """Sum of sines and cosines per joint, with its exact rates and accelerations."""
    rng = np.random.default_rng(seed)
    w = 2 * np.pi / period * np.arange(1, harmonics + 1)
    a, b = rng.normal(0, 0.4, (2, harmonics, 6)) / np.arange(1, harmonics + 1)[:, None]
    phase = np.outer(times, w)
    q = np.sin(phase) @ a + np.cos(phase) @ b
    qd = (np.cos(phase) * w) @ a - (np.sin(phase) * w) @ b
    qdd = -(np.sin(phase) * w**2) @ a - (np.cos(phase) * w**2) @ b
    return q, qd, qdd


times = np.arange(0, 20, 0.02)
training, held_out = fourier_trajectory(times, seed=1), fourier_trajectory(times, seed=2)

# %% [markdown]
# ## Measured torques: the model's, plus 2 % noise per joint

# %%
rng = np.random.default_rng(0)
tau_training, tau_held_out = numeric.rnea(*training), numeric.rnea(*held_out)
sigma = 0.02 * np.sqrt((tau_training**2).mean(axis=0))
measured = tau_training + rng.normal(0, sigma, tau_training.shape)
measured_held_out = tau_held_out + rng.normal(0, sigma, tau_held_out.shape)
print("noise sigma per joint (N m):", sigma.round(3))

# %% [markdown]
# ## Weighted least squares on the reduced regressor

# %%
columns = list(base.columns)
Y = numeric.regressor(*training)[:, :, columns] / sigma[None, :, None]
W, b = Y.reshape(-1, len(columns)), (measured / sigma).ravel()
identified = np.linalg.lstsq(W, b, rcond=None)[0]
print(f"condition number of the weighted regressor: {np.linalg.cond(W):.0f}")

Y_held_out = numeric.regressor(*held_out)[:, :, columns]
predicted = Y_held_out @ identified
rms_measured = np.sqrt(((predicted - measured_held_out) ** 2).mean(axis=0))
rms_true = np.sqrt(((predicted - tau_held_out) ** 2).mean(axis=0))
print("held-out RMS error / sigma, against the measured torques:", (rms_measured / sigma).round(2))
print("held-out RMS error / sigma, against the noise-free torques:", (rms_true / sigma).round(3))
relative = np.abs(identified - true_base) / np.maximum(np.abs(true_base), 1e-3)
print(f"median relative error of the base parameters: {np.median(relative):.1e}")

# %% [markdown]
# ## Picture: held-out torques of joints 2 and 3

# %%
fig, axes = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
for ax, j in zip(axes, (1, 2)):
    ax.plot(times, measured_held_out[:, j], ".", ms=2, color="0.6", label="measured")
    ax.plot(times, predicted[:, j], label="predicted")
    ax.set_ylabel(f"tau {j + 1} (N m)")
axes[0].legend()
axes[-1].set_xlabel("time (s)")
axes[0].set_title("Puma 560: held-out torques predicted by the identified base parameters")
fig.tight_layout()
fig.savefig(OUT / "puma560_identification.png", dpi=80)
for path in sorted(OUT.glob("puma560_identification*")):
    print("wrote", path)
