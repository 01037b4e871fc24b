# %% [markdown]
# # The oscillating plate from Python
# A clamped plate (Gray, Monaghan & Swift 2001) started in its first bending mode, set up and run
# from Python; the tip deflection is compared with thin-plate theory. Runs as a script or, through
# jupytext, as a notebook. `SPHIMPACT_NOTEBOOK_SHORT=1` makes it short (the test suite sets it).

# %%
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import sphimpact as si
from sphimpact.cases.oscillating_plate import crossing_period, mode_velocity

short = os.environ.get("SPHIMPACT_NOTEBOOK_SHORT") == "1"
E, nu, rho, L, H = 2e6, 0.3975, 1000.0, 0.2, 0.02
dx = 0.004 if short else 0.002
T = si.theory.plate_first_mode_period(E, nu, rho, L, H)
t_end = 0.1 * T if short else 1.25 * T

# %% Particles: the plate's own root particles are the clamp.
mat = si.ElasticMaterial(density=rho, youngs_modulus=E, poisson_ratio=nu)
sim = si.Simulation(dim=2, spacing=dx, plane="strain")
x = si.lattice.rectangle(-4 * dx, L, -H / 2, H / 2, dx)
free = x[:, 0] > 0
v = np.zeros_like(x)
v[free, 1] = mode_velocity(x[free, 0], L, 0.01, np.sqrt(mat.bulk_modulus / rho))
sim.add_body("plate", x, mat, velocities=v, kinds=np.where(free, "free", "fixed"))
tip = np.nonzero(x[:, 0] > L - dx)[0]

# %% Run, sampling the tip.
t, w = [], []
sim.run(t_end, every=t_end / 200, callback=lambda s: (t.append(s.time), w.append(s.get("position")[tip, 1].mean())))
t, w = np.array(t), np.array(w)
period, _ = crossing_period(t, w, 0.05 * T)
print(f"{sim.n_particles} particles, {sim.step_count} steps, period {period:.4f} s, theory {T:.4f} s")

# %%
fig, ax = plt.subplots()
ax.plot(t, 1e3 * w)
ax.axvline(T, ls="--", color="k", label="theory period")
ax.set_xlabel("t (s)")
ax.set_ylabel("tip deflection (mm)")
ax.legend()
fig.savefig(os.environ.get("SPHIMPACT_NOTEBOOK_OUT", ".") + "/oscillating_plate_notebook.png")
