# %% [markdown]
# # Tip severance of the struck cantilever from Python
# The founding paper's last part: the Parkes cantilever in aluminium alloy 2024-T351 (Johnson-Cook
# strength and failure, cohesive softening with G_c from K_IC), struck at the tip by a steel block
# in contact, fast enough that the block shears the tip off. Set up with the `parkes-severance`
# case's own stages, then stepped here, following the pieces (fragments over the intact bonds)
# and the damage. Runs as a script or, through jupytext, as a notebook.
# `SPHIMPACT_NOTEBOOK_SHORT=1` makes it short (the test suite sets it). SI units throughout.

# %%
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import sphimpact as si
from sphimpact import fracture as fr
from sphimpact.cases import get_case
from sphimpact.cases.common.runner import sph_scheme

short = os.environ.get("SPHIMPACT_NOTEBOOK_SHORT") == "1"
case = get_case("parkes-severance")
p = case.derive(case.resolve({"dx": 0.002} if short else {}))   # H/dx = 5 when short, 10 by default
t_end = 0.05 * p["t_end"] if short else p["t_end"]
print(f"V0 = {p['V0']} m/s, striker {p['G']} kg, beam L = {p['L']} m, H = {p['H']} m, t_end = {t_end * 1e6:.0f} us")
print(f"failure: {p['jc_d1']} + {p['jc_d2']} exp({p['jc_d3']} eta), G_c = {p['fracture_energy']:.0f} J/m^2")

# %% Particles and the solver: the beam (its own particles behind the root clamped) with its
# failure criterion, and the striker as a second body.
setup = case.particles(p)
sim = sph_scheme(p, setup)
beam, striker = setup.info["beam"], setup.info["striker"]
print(f"{sim.n_particles} particles; failure criterion on the beam: "
      f"{sim.bodies[0].material.failure.criterion}")

# %% Run, recording the broken bonds, the pieces of the beam bigger than one particle, the
# striker's speed and the energy balance.
t, broken, pieces, v_striker, error = [], [], [], [], []
e0 = None


def record(s):
    global e0
    e = s.energies()
    e0 = e["total"] if e0 is None else e0
    f = s.fragments()
    sizes = np.bincount(f["label"][beam])
    t.append(s.time)
    broken.append(s.broken_bond_count)
    pieces.append(int(np.count_nonzero(sizes > 1)))
    v_striker.append(-s.get("velocity")[striker, 1].mean())
    error.append((e["total"] - e0) / max(abs(e["kinetic"] + e["internal"]), 1e-30))


sim.run(t_end, every=t_end / 40, callback=record)
print(f"broken bonds {broken[-1]}, pieces of the beam {pieces[-1]}, striker {v_striker[-1]:.1f} m/s, "
      f"largest energy error {max(map(abs, error)):.2e}")

# %% The damage in the deformed beam at the end, the crack path (broken bonds where the beam
# started) and the history of the cut.
out = os.environ.get("SPHIMPACT_NOTEBOOK_OUT", ".")
x, damage = sim.get("position"), sim.get("damage")
crack = fr.broken_bond_points(sim, "reference")
fig, (ax0, ax1, ax2) = plt.subplots(1, 3, figsize=(15, 4))
sc = ax0.scatter(x[beam, 0] * 1e3, x[beam, 1] * 1e3, c=damage[beam], s=6, cmap="inferno_r", vmin=0, vmax=1)
ax0.scatter(x[striker, 0] * 1e3, x[striker, 1] * 1e3, s=2, c="0.6")
ax0.set(aspect="equal", xlabel="x (mm)", ylabel="y (mm)", title=f"damage at t = {sim.time * 1e6:.0f} us")
fig.colorbar(sc, ax=ax0)
x0 = sim.get("reference_position")
ax1.scatter(x0[beam, 0] * 1e3, x0[beam, 1] * 1e3, s=1, c="0.85")
if len(crack):
    ax1.scatter(crack[:, 0] * 1e3, crack[:, 1] * 1e3, s=4, c="C3")
ax1.set(aspect="equal", xlabel="x (mm)", ylabel="y (mm)", title="broken bonds, reference configuration")
ax2.plot(np.array(t) * 1e6, broken, label="broken bonds")
ax2.set(xlabel="t (us)", ylabel="broken bonds")
ax2b = ax2.twinx()
ax2b.step(np.array(t) * 1e6, pieces, "C1", where="post", label="pieces of the beam")
ax2b.set_ylabel("pieces (more than one particle)")
fig.tight_layout()
fig.savefig(os.path.join(out, "tip_severance_notebook.png"), dpi=100)
