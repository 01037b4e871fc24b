# %% [markdown]
# # The Parkes cantilever from Python
# An elastic-perfectly-plastic aluminium cantilever struck at its tip by a mass that sticks to it
# (Parkes 1955), set up particle by particle from Python, stepped, and its travelling plastic hinge
# compared with rigid-plastic theory and with the fibre beam model of the same cantilever
# (``sphimpact.beam``: Timoshenko elements, fibre sections). Runs as a script or, through jupytext,
# as a notebook.
# `SPHIMPACT_NOTEBOOK_SHORT=1` makes it short (the test suite sets it). SI units throughout.

# %%
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import sphimpact as si

short = os.environ.get("SPHIMPACT_NOTEBOOK_SHORT") == "1"
rho, E, nu, sigma0 = 2700.0, 70e9, 0.33, 35e6      # annealed aluminium
L, H, b = 0.1, 0.01, 0.01                          # length, thickness, width (m)
G, V0 = 0.05, 6.0                                  # striker mass (kg) and speed (m/s)
dx = 0.0025 if short else 0.001
M0 = sigma0 * b * H**2 / 4                         # plane stress plastic moment
theory = si.theory.ParkesCantilever(L, rho * b * H, M0, G, V0)
T = theory.response_time
t_end = 0.15 * T if short else 1.2 * T
print(f"mass ratio {theory.mass_ratio:.2f}, hinge reaches the root at t1 = {theory.hinge_arrival_time * 1e3:.3f} ms, "
      f"T = {T * 1e3:.3f} ms")

# %% Particles: the beam's own particles behind the root (x < 0) are the clamp; the striker is a
# lumped mass on the last two columns, which start at the common velocity of a plastic impact.
mat = si.J2Material(rho, E, nu, yield_stress=sigma0)
sim = si.Simulation(dim=2, spacing=dx, plane="stress", formulation="total", hourglass_alpha=0.1)
x = si.lattice.rectangle(-4 * dx, L, -H / 2, H / 2, dx)
tip = x[:, 0] > L - 2 * dx
own = rho * dx * dx * tip.sum()                    # kg per metre depth
v = np.zeros_like(x)
v[tip, 1] = -V0 * (G / b) / (G / b + own)
sim.add_body("beam", x, mat, velocities=v, kinds=np.where(x[:, 0] > 0, "free", "fixed"))
added = np.zeros(len(x))
added[tip] = G / b / tip.sum()
sim.set("added_mass", added)

# %% Run, recording the section-averaged plastic strain (its rate peaks at the travelling hinge)
# and the tip deflection.
sections = si.diagnostics.BeamSections(x, dx, 0.0, L)
volume = np.full(len(x), dx * dx)
y_tip0 = x[tip, 1].mean()
t, eps, w_tip = [], [], []


def record(s):
    t.append(s.time)
    eps.append(sections.average(s.get("plastic_strain"), volume))
    w_tip.append(-(s.get("position")[tip, 1].mean() - y_tip0))


sim.run(t_end, every=t_end / 150, callback=record)
t, eps, w_tip = np.array(t), np.array(eps), np.array(w_tip)
rate = np.diff(eps, axis=0) / np.diff(t)[:, None]
t_mid = 0.5 * (t[1:] + t[:-1])
away_from_tip = (L - sections.centres) > H          # leave out the shear zone under the striker
xi = si.diagnostics.hinge_location(sections.centres[away_from_tip], rate[:, away_from_tip], L, 0.01 * V0 / H)
print(f"{sim.n_particles} particles, {sim.step_count} steps; energies {sim.energies()}")
pos = sim.get("position")
free = x[:, 0] > 0
col = np.floor(x[free, 0] / dx).astype(int)          # cell-centred columns
sph_shape = -np.bincount(col, pos[free, 1]) / np.bincount(col)    # centreline deflection per column

# %% The beam model: 100 Timoshenko elements, 20 fibres, the striker a point mass at the tip node
# (starting at the common velocity of the impact with the node's own mass), same material law.
beam = si.beam.Beam(L, b, H, mat, elements=100, fibres=20, plastic_shear=True, tip_mass=G)
vz = np.zeros(beam.n_nodes)
vz[-1] = -V0 * G / (G + 0.5 * rho * b * H * L / 100)
beam.set_velocities(vz=vz)
tb, eps_b, w_b = [], [], []
for k in range(1, 1501):
    beam.advance(k * t_end / 1500)
    tb.append(beam.time)
    eps_b.append(beam.get("section_plastic_strain"))
    w_b.append(-beam.get("z")[-1])
tb, eps_b = np.array(tb), np.array(eps_b)
rate_b = np.diff(eps_b, axis=0) / np.diff(tb)[:, None]
xc = beam.element_centres
xi_b = si.diagnostics.hinge_location(xc[(L - xc) > H], rate_b[:, (L - xc) > H], L, 0.01 * V0 / H)
print(f"beam: {beam.step_count} steps of {beam.stable_dt:.2e} s; energies {beam.energies()}")

# %% Theory, beam model and SPH: hinge travel, tip deflection, shape at the end of the run.
fig, (ax, ax2, ax3) = plt.subplots(1, 3, figsize=(14, 4))
ts = np.linspace(0, theory.hinge_arrival_time, 200)
ax.plot(ts / T, theory.hinge_position(ts) / L, "k-", label="Parkes (rigid-plastic)")
ax.plot(t_mid / T, xi / L, ".", label="SPH")
ax.plot(0.5 * (tb[1:] + tb[:-1]) / T, xi_b / L, "+", ms=4, label="beam model")
ax.set_xlabel("t / T")
ax.set_ylabel("hinge distance from tip / L")
ax.legend()
ax2.plot(t * 1e3, w_tip * 1e3, label="SPH")
ax2.plot(tb * 1e3, np.array(w_b) * 1e3, label="beam model")
ax2.plot(t * 1e3, theory.tip_deflection(t) * 1e3, "k--", label="Parkes")
ax2.set_xlabel("time (ms)")
ax2.set_ylabel("tip deflection (mm)")
ax2.legend()
xs = (np.arange(len(sph_shape)) + 0.5) * dx
ax3.plot(xs * 1e3, sph_shape * 1e3, label="SPH (end of run)")
ax3.plot(beam.get("x") * 1e3, -beam.get("z") * 1e3, label="beam model (end of run)")
ax3.plot(xs * 1e3, theory.final_profile(xs) * 1e3, "k--", label="Parkes final profile")
ax3.set_xlabel("distance from root (mm)")
ax3.set_ylabel("deflection (mm)")
ax3.legend()
fig.tight_layout()
fig.savefig(os.environ.get("SPHIMPACT_NOTEBOOK_OUT", ".") + "/parkes_cantilever_notebook.png")
