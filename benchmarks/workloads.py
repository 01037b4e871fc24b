"""The benchmark workloads: functions that build a ready-to-step sphimpact Simulation.

Each returns (sim, note). Set-ups reuse the package's own cases where one exists, so a benchmark
measures exactly what a user runs:
- plate-N (N = 10, 20, 40, 80, 100: 1 040 to 100 400 particles): the oscillating-plate case (Gray, Monaghan & Swift 2001) at H/dx = N, its defaults
  (total-Lagrangian, hourglass 1, cubic spline, h = 1.3 dx, CFL 0.3);
- long-plate-10: plate-10's cross-section 100 x longer (100 040 particles): size without resolution;
- parkes: the default Parkes cantilever (aluminium, H/dx = 10, plane stress, J2, lumped striker);
- block-3d: a free 3D elastic steel block of 46^3 = 97 336 particles in a smooth velocity field;
- pysph-plate-*: PySPH's own oscillating plate (pysph.examples.solid_mech.oscillating_plate):
  the same 1386 plate and 207 wall particles (the wall here: fixed particles of the same body),
  Vf = 0.05, cubic spline, h = 1.3 dx; "ul" with PySPH's scheme and time step (updated-Lagrangian,
  artificial stress 0.3, XSPH 0.5, viscosity 1/1, dt = 1e-5 s fixed), "tl" with sphimpact's own
  defaults on the same particles (total-Lagrangian, automatic dt).
"""
from __future__ import annotations

import math

import numpy as np

import sphimpact as si
from sphimpact.cases import get_case, oscillating_plate

try:
    from sphimpact.cases.common import cantilever
except ImportError:  # a tree before cases/common/ (instructions.py counts older builds on these workloads)
    from sphimpact.cases import cantilever


def defaults(case: str) -> dict:
    return {p.name: p.default for p in get_case(case).parameters}


def plate(n_thick: int, length_factor: float = 1.0):
    """The oscillating-plate case at H/dx = n_thick; length_factor > 1 keeps that cross-section
    (particles through the thickness, neighbours per particle, surface share) and makes the plate
    that many times longer: with plate-N it separates the cost of size alone from that of finer
    resolution, which the plate-N series mixes."""
    p = defaults("oscillating-plate")
    p["dx"] = p["H"] / n_thick
    p["L"] = p["L"] * length_factor
    sim, _ = oscillating_plate.build(p)
    longer = f", {length_factor:g} x longer" if length_factor != 1.0 else ""
    return sim, f"oscillating plate, H/dx = {n_thick}{longer}, {p['formulation']}-Lagrangian"


def parkes():
    p = cantilever.resolve_defaults(defaults("parkes"))
    sim, _ = cantilever.build(p)
    return sim, f"default parkes case (H/dx = {round(p['H'] / p['dx'])}, {p['plane']}, {p['striker']} striker)"


def block_3d(n: int = 46):
    dx = 0.002
    sim = si.Simulation(dim=3, spacing=dx, formulation="total")
    x = si.lattice.box(0, n * dx, 0, n * dx, 0, n * dx, dx)
    steel = si.ElasticMaterial(density=7850.0, youngs_modulus=210e9, poisson_ratio=0.3)
    L = n * dx
    v = np.zeros_like(x)
    v[:, 2] = 5.0 * np.sin(math.pi * x[:, 0] / L)  # a smooth bending-like field, 5 m/s peak
    sim.add_body("block", x, steel, velocities=v)
    return sim, f"3D elastic steel block {n}^3, total-Lagrangian"


def fracture_strip(criterion: str = "principal_stress"):
    """A notched plane-strain steel strip (40 x 10 mm, dx = 0.25 mm) stretched at 50 1/s by its
    grips, advanced to the onset of its crack: the timed steps are those of the crack running
    through the ligament (bonds softening and breaking, forces again, self-contact). With
    criterion "none" the same strip without damage, advanced as far: the pair of workloads gives
    the cost of damage per particle-step."""
    from sphimpact import fracture as fr
    dx, L, H = 0.25e-3, 0.04, 0.01
    kw = {"failure_stress": 4e8, "fracture_energy": 1e3} if criterion == "principal_stress" else {}
    steel = si.ElasticMaterial(density=7850.0, youngs_modulus=200e9, poisson_ratio=0.3,
                               failure=fr.FailureCriterion(criterion, **kw))
    sim = si.Simulation(dim=2, spacing=dx, formulation="total")
    x = si.lattice.rectangle(0, L, 0, H, dx)
    x = x[~((np.abs(x[:, 0] - L / 2) < 1.01 * dx) & ((x[:, 1] < H / 5) | (x[:, 1] > H - H / 5)))]
    v = np.zeros_like(x)
    v[:, 0] = 50.0 * (x[:, 0] - L / 2)
    kinds = np.where((x[:, 0] < 3 * dx) | (x[:, 0] > L - 3 * dx), 2, 0)
    sim.add_body("strip", x, steel, velocities=v, kinds=kinds)
    sim.advance_to(2.0e-5)  # just before the first bond breaks (principal_stress, 4e8 Pa)
    return sim, f"notched steel strip in tension, dx = 0.25 mm, failure criterion {criterion}"


# --- PySPH's oscillating plate, particle for particle -------------------------------------------
PYSPH = dict(L=0.2, H=0.02, dx=0.002, rho=1000.0, E=2.0e6, nu=0.3975, Vf=0.05, wall_layers=3, dt=1e-5)


def pysph_particles():
    """Plate and wall positions as PySPH's example builds them (numpy mgrid, same ranges)."""
    L, H, dx, layers = PYSPH["L"], PYSPH["H"], PYSPH["dx"], PYSPH["wall_layers"]
    inside = L / 4.0
    xp, yp = np.mgrid[-inside:L + dx / 2.0:dx, -H / 2.0:H / 2.0 + dx / 2.0:dx]
    xp, yp = xp.ravel(), yp.ravel()
    xu, yu = np.mgrid[-inside:dx / 2.0:dx, yp.max() + dx:yp.max() + dx + (layers - 1) * dx + dx / 2.0:dx]
    xl, yl = np.mgrid[-inside:dx / 2.0:dx, yp.min() - dx:yp.min() - dx - (layers - 1) * dx - dx / 2.0:-dx]
    x_left_max = xp.min() - dx
    xw_left, yw_left = np.mgrid[x_left_max:x_left_max - (layers - 1) * dx - dx / 2.0:-dx,
                                yl.min():yu.max() + dx / 2.0:dx]
    plate_xy = np.column_stack([xp, yp])
    wall_xy = np.column_stack([np.concatenate([xl.ravel(), xu.ravel(), xw_left.ravel()]),
                               np.concatenate([yl.ravel(), yu.ravel(), yw_left.ravel()])])
    return plate_xy, wall_xy


def pysph_plate(scheme: str):
    P = PYSPH
    plate_xy, wall_xy = pysph_particles()
    if scheme == "ul":
        sim = si.Simulation(dim=2, spacing=P["dx"], plane="strain", formulation="updated", as_epsilon=0.3,
                            xsph=True, xsph_epsilon=0.5, av_alpha=1.0, av_beta=1.0, fixed_dt=P["dt"])
    else:
        sim = si.Simulation(dim=2, spacing=P["dx"], plane="strain", formulation="total")
    mat = si.ElasticMaterial(density=P["rho"], youngs_modulus=P["E"], poisson_ratio=P["nu"])
    x = np.vstack([plate_xy, wall_xy])
    c = math.sqrt(mat.bulk_modulus / P["rho"])  # PySPH's cs: sqrt(K / rho)
    v = np.zeros_like(x)
    free = x[:, 0] > 0
    v[free, 1] = oscillating_plate.mode_velocity(x[free, 0], P["L"], P["Vf"], c)
    kinds = np.where(np.arange(len(x)) < len(plate_xy), 0, 1)  # the wall is fixed; the plate is free
    sim.add_body("plate", x, mat, velocities=v, kinds=kinds)
    what = ("PySPH's scheme: UL, artificial stress 0.3, XSPH 0.5, dt 1e-5 s" if scheme == "ul"
            else "sphimpact defaults: TL, hourglass 1, CFL 0.3")
    return sim, f"PySPH oscillating plate, {len(plate_xy)} plate + {len(wall_xy)} wall particles; {what}"


def pysph_amplitude_index() -> int:
    """The particle PySPH tracks: the middle one of the tip column."""
    plate_xy, _ = pysph_particles()
    tip = np.nonzero(plate_xy[:, 0] == plate_xy[:, 0].max())[0]
    return int(tip[len(tip) // 2])


WORKLOADS = {
    "plate-10": lambda: plate(10),
    "plate-20": lambda: plate(20),
    "plate-40": lambda: plate(40),
    "plate-80": lambda: plate(80),
    "plate-100": lambda: plate(100),
    "long-plate-10": lambda: plate(10, length_factor=100.0),
    "parkes": parkes,
    "block-3d": block_3d,
    "fracture-strip": fracture_strip,
    "fracture-strip-intact": lambda: fracture_strip("none"),
    "pysph-plate-ul": lambda: pysph_plate("ul"),
    "pysph-plate-tl": lambda: pysph_plate("tl"),
}
