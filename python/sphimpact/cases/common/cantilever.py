"""The struck cantilever (the Parkes problem), shared by the cases ``parkes`` and ``parkes-steel``.

Set-up (SI units; 2D, the out-of-plane width b multiplies every per-metre quantity):
- a beam of length L and thickness H along +x from the root x = 0 to the tip x = L, y in [-H/2, H/2],
  elastic-perfectly-plastic (J2; optional linear hardening and Cowper-Symonds rate factor);
- clamp: the beam's own particles over a depth of at least the kernel support behind x = 0 are fixed;
- striker, two models (``striker``), both moving in -y at V0 with mass G:
  ``lumped`` (default): G is carried as added mass by the beam particles of the last
  ``striker_length`` (default H/5), over the whole depth (``striker_spread=section``, the default of
  ``parkes``) or on the rows within striker_length / 2 of the axis (``axis``, of ``parkes-steel``:
  nearly a point mass, whose rotary inertia is small). It hits and sticks: at t = 0 those particles move together at
  the common velocity of a perfectly plastic impact, G V0 / (G + their own mass), so the impulse is
  exactly G V0 as in theory. Default because it is the cleanest comparison with Parkes' theory (a
  point mass stuck to the tip).
  ``body``: a dense elastic block (``striker_length`` x ``striker_height``, default H x H/2, its
  density making its mass G, steel stiffness) resting on the top face at the tip, in penalty contact
  with the beam (PenaltyContact.h). It resolves the local plastic shearing under the striker; it
  stays on the beam while the beam decelerates it, and may separate in the elastic rebound.
- 2D plane stress by default (the stress state of beam theory, M0 = sigma0 b H^2 / 4); plane strain
  as an option, with its von Mises M0 = (2 / sqrt 3) sigma0 b H^2 / 4 used for the theory.
  ``dim=3``: the beam as a 3D block, z in [-b/2, b/2] (b a whole number of dx), free faces at
  +-b/2, so the section's stress state is the material's own answer (uniaxial fibres away from the
  clamp and the striker: M0 = sigma0 b H^2 / 4). Costly: (b/dx) times the particles of 2D and a
  3D pair count; the diagnostics take the x-y projection (sections still the lattice columns), the
  through-thickness profiles the lattice plane nearest mid-width z = 0.

Diagnostics recorded as time series (see ``CantileverProbes``): tip deflection, root rotation (the
slope of the centroid line 2H from the root, where the root hinge has not bent it),
sections' bending moment M, shear force Q, axial force N, section-averaged plastic strain, centroid
deflection, mid-thickness shear strain gamma_xy along the length and through-thickness profiles at
five stations. The model (parameters, plastic moment, theory) and the analysis (hinge travel,
arrival, arrest, permanent deflection) are in ``cantilever_model``, shared with ``parkes-beam``.

The case follows the template (base.py): parameters (``cantilever_model.parameters``, derived
defaults ``resolve_defaults``) -> ``particles`` -> scheme (``runner.sph_scheme``) -> ``simulate``
(the probes below) -> ``post_process`` (analysis, the beam model's reference run, figures).
"""
from __future__ import annotations

import math
import os

import numpy as np

from ... import diagnostics, lattice
from ...kernels import kernel as _kernel
from ...materials import ElasticMaterial, J2Material
from . import fibre_beam
from . import cantilever_plots, hinge_record
from .base import Body, Case, Output, Setup
from .cantilever_model import (analyse, depth_scale, figures, parkes_theory, plastic_shear_zone,
                               resolve_defaults, store_analysis)
from .runner import run_case, sph_scheme

# --- 1. parameters: cantilever_model.parameters (tables in cantilever_model.PRESETS), derived by
# cantilever_model.resolve_defaults --------------------------------------------------------------------


# --- 2. particles -----------------------------------------------------------------------------------

def particles(p: dict, material=None) -> Setup:
    """The beam with its clamp and the striker (added mass or a body); info: the index arrays of the
    particles that matter (tip, clamp depth, the beam's). ``material``: the beam's, instead of the
    J2 (or elastic) one of the parameters (another case's strength or failure model)."""
    dx, L, H, b = p["dx"], p["L"], p["H"], p["b"]
    dim = p.get("dim", 2)
    support = _kernel(p["kernel"], dim).support * p["h_factor"] * dx
    n_clamp = int(math.ceil(support / dx)) + 1
    if dim == 2:
        pos = lattice.rectangle(-n_clamp * dx, L, -H / 2, H / 2, dx)
    else:
        pos = lattice.box(-n_clamp * dx, L, -H / 2, H / 2, -b / 2, b / 2, dx)
    cell = dx ** dim                               # particle volume (2D: area per metre depth)
    scale = depth_scale(p)
    if material is not None:
        mat = material
    elif p["elastic"]:
        mat = ElasticMaterial(p["rho"], p["E"], p["nu"])
    else:
        mat = J2Material(p["rho"], p["E"], p["nu"], yield_stress=p["sigma0"],
                         hardening_modulus=p["hardening_modulus"], cowper_symonds_d=p["cowper_symonds_d"],
                         cowper_symonds_q=p["cowper_symonds_q"])
    kinds = np.where(pos[:, 0] > 0, 0, 1)
    tip = np.nonzero(pos[:, 0] > L - p["striker_length"])[0]
    if p["striker"] == "lumped" and p.get("striker_spread", "section") == "axis":
        # The rows within striker_length / 2 of the axis (at least the middle one or two).
        tip = tip[np.abs(pos[tip, 1]) < max(0.5 * p["striker_length"], dx)]
    G2d = p["G"] / scale                           # striker mass (2D: per metre of depth)
    vel = np.zeros_like(pos)
    if p["striker"] == "lumped":
        own = p["rho"] * cell * tip.size           # the tip particles' own mass (2D: per metre depth)
        vel[tip, 1] = -p["V0"] * G2d / (G2d + own)  # perfectly plastic impact: momentum G V0 kept
    setup = Setup(dim=dim, spacing=dx, plane=p["plane"], bodies=[Body("beam", pos, mat, vel, kinds)])
    n_beam = len(pos)
    if p["striker"] == "lumped":
        added = np.zeros(n_beam)
        added[tip] = G2d / tip.size
        setup.fields["added_mass"] = added
    else:
        # Facing rows one contact distance (dx) apart: touching, with no force yet, at t = 0.
        ls, hs = p["striker_length"], p["striker_height"]
        block = (lattice.rectangle(L - ls, L, H / 2, H / 2 + hs, dx) if dim == 2
                 else lattice.box(L - ls, L, H / 2, H / 2 + hs, -b / 2, b / 2, dx))
        rho_s = p["G"] / (b * ls * hs)
        striker = ElasticMaterial(rho_s, p["striker_E"], 0.3)
        v_s = np.zeros_like(block)
        v_s[:, 1] = -p["V0"]
        setup.bodies.append(Body("striker", block, striker, v_s))
    setup.info.update(tip=tip, n_clamp=n_clamp, beam=slice(0, n_beam),
                      striker_rotary_inertia=striker_rotary_inertia(setup, p))
    return setup


def striker_rotary_inertia(setup: Setup, p: dict) -> float:
    """The striker's rotary inertia about its centroid in the plane of bending (kg m^2, the whole
    striker's): of the added masses (lumped) or of the body's particles (body). Parkes' point mass
    has none; the beam reference of an SPH run carries this one at its tip node (like for like)."""
    if p["striker"] == "lumped":
        m = setup.fields["added_mass"]
        x = setup.bodies[0].positions
    else:
        x = setup.bodies[1].positions
        m = np.full(len(x), setup.bodies[1].material.density * p["dx"] ** x.shape[1])
    m = m * depth_scale(p)
    c = (m[:, None] * x[:, :2]).sum(0) / m.sum()
    return float(np.sum(m * np.sum((x[:, :2] - c) ** 2, axis=1)))


# --- 3. scheme: runner.sph_scheme ------------------------------------------------------------------

def build(p: dict):
    """The simulation (particles + scheme) and the index arrays of the particles that matter."""
    setup = particles(p)
    return sph_scheme(p, setup), setup.info


# Stations of the through-thickness shear-strain profiles: name -> distance from the tip (in H or m).
def stations(p: dict) -> dict:
    L, H = p["L"], p["H"]
    return {"striker": 0.5 * p["striker_length"], "1H": H, "2H": 2 * H, "midspan": 0.5 * L,
            "root": L - 0.5 * p["dx"]}


class CantileverProbes:
    """Every structural quantity of one state, computed once per sample and handed to the runner's
    probes by name (the runner calls one function per key)."""

    def __init__(self, sim, p: dict, tip: np.ndarray, beam: slice):
        self.sim, self.p, self.tip, self.beam = sim, p, tip, beam
        X = self.X = sim.get("reference_position")[beam]
        self.dim = X.shape[1]
        self.V0 = p["dx"] ** self.dim * np.ones(len(X))  # reference volumes (lattice), m^2 (2D) or m^3
        # Bending in the x-y plane: sections of the x-y projection (3D: with volumes per metre of b).
        self.sections = diagnostics.BeamSections(X[:, :2], p["dx"], 0.0, p["L"])
        self.gradient = diagnostics.ReferenceGradient(X, self.V0, p["kernel"], p["h_factor"] * p["dx"])
        self.y_tip0 = X[tip, 1].mean()
        # Mid-thickness particles of each section: the row(s) closest to y = 0.
        ymin = np.abs(X[:, 1]).min()
        self.mid = np.abs(np.abs(X[:, 1]) - ymin) < 1e-6 * p["dx"]
        # Through-thickness profiles: the whole section in 2D, in 3D the one lattice plane nearest
        # z = 0 (mid-width; for an even number of planes one of the two at +-dx/2, alike by
        # symmetry), so a profile has one value per row of the thickness.
        if self.dim == 2:
            self.plane = np.ones(len(X), dtype=bool)
            self.plane_sections = self.sections
        else:
            z_mid = X[np.argmin(np.abs(X[:, 2])), 2]
            self.plane = np.abs(X[:, 2] - z_mid) < 1e-6 * p["dx"]
            self.plane_sections = diagnostics.BeamSections(X[self.plane, :2], p["dx"], 0.0, p["L"])
        xi = p["L"] - self.sections.centres
        self.station_index = {name: int(np.argmin(np.abs(xi - d))) for name, d in stations(p).items()}
        self.root_section = int(np.argmin(np.abs(self.sections.centres - 2 * p["H"])))
        self._key = None
        self._values = {}

    def names(self) -> list[str]:
        return (["tip_deflection", "root_rotation", "bending_moment", "shear_force", "axial_force",
                 "section_plastic_strain", "centroid_deflection", "shear_strain_mid", "bending_curvature",
                 "section_plastic_work"]
                + [f"shear_strain_{s}" for s in self.station_index])

    def units(self) -> dict:
        u = {"tip_deflection": "m", "root_rotation": "rad", "bending_moment": "N m", "shear_force": "N",
             "axial_force": "N", "section_plastic_strain": "", "centroid_deflection": "m",
             "shear_strain_mid": "", "bending_curvature": "1/m", "section_plastic_work": "J/m"}
        u.update({f"shear_strain_{s}": "" for s in self.station_index})
        return u

    def compute(self):
        sim, p = self.sim, self.p
        key = (sim.step_count, sim.time)
        if key == self._key:
            return self._values
        g = lambda name: sim.get(name)[self.beam]  # noqa: E731 - the beam's particles only
        x = g("position")
        vol = g("mass") / g("density")
        if self.dim == 3:
            vol = vol / p["b"]  # area per metre of width: the x-y projection's sums times b
        lz = g("thickness_ratio")  # 1 except in plane stress
        sig = sim.stress()[self.beam]
        # Plane stress: the section's out-of-plane width follows the thickness ratio.
        r = self.sections.resultants(x[:, :2], vol, sig[:, 0, 0] * lz, sig[:, 1, 1] * lz, sig[:, 0, 1] * lz,
                                     p["b"])
        F = self.gradient.deformation_gradient(x)
        gamma = diagnostics.engineering_shear_strain(F)
        v = {
            "tip_deflection": -(x[self.tip, 1].mean() - self.y_tip0),   # positive along the impact
            "root_rotation": -math.atan2(r["tangent"][self.root_section, 1], r["tangent"][self.root_section, 0]),
            "bending_moment": r["bending_moment"], "shear_force": r["shear_force"],
            "axial_force": r["axial_force"],
            "section_plastic_strain": self.sections.average(g("plastic_strain"), self.V0),
            "centroid_deflection": -r["centroid"][:, 1],
            # Mid-thickness rows only: zero weight elsewhere (every section has its mid rows).
            "shear_strain_mid": self.sections.average(gamma, self.mid * self.V0),
            "bending_curvature": self.sections.bending_curvature(self.X, F, self.V0),
            # J per metre of span: the section's mean plastic work (J/kg) times its mass per length.
            "section_plastic_work": p["rho"] * p["b"] * p["H"] * self.sections.average(g("plastic_work"), self.V0),
        }
        profiles = self.plane_sections.profiles(list(self.station_index.values()), x[self.plane, :2],
                                                gamma[self.plane])
        for name, (_, values) in zip(self.station_index, profiles):
            v[f"shear_strain_{name}"] = values
        self._key, self._values = key, v
        return v

    def probes(self) -> dict:
        return {name: (lambda s, n=name: self.compute()[n]) for name in self.names()}


# --- 4. run ---------------------------------------------------------------------------------------

def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    """Run to t_end recording the probes; they stay in setup.info["probes"] for the post-process."""
    probes = setup.info["probes"] = CantileverProbes(sim, p, setup.info["tip"], setup.info["beam"])
    return run_case(sim, out, p, p["t_end"], probes.probes(), series=p["series"],
                    units=probes.units())


# --- 5. post-process --------------------------------------------------------------------------------

def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    """The analysis against theory and against the fibre beam model of the same cantilever
    (fibre_beam.reference, seconds: the third curve of the comparison, computed on a thread while
    the SPH analysis and its figures are made), /analysis in results.h5, the figures."""
    centres = setup.info["probes"].sections.centres
    th = parkes_theory(p)
    with fibre_beam.reference_in_background(p, setup.info["striker_rotary_inertia"]) as beam_reference:
        a = analyse(series, p, centres)
        final = {"position": sim.get("position"), "plastic_strain": sim.get("plastic_strain")}
        results = figures(p, a, series, scale=depth_scale(p))
        results["plastic_shear_zone_length"] = plastic_shear_zone(series["shear_strain_mid"][-1], p, centres)
        a["record"] = hinge_record.record(series, p, centres)
        results.update(hinge_record.figures(a["record"]))
        store_analysis(os.path.join(out.out_dir, "results.h5"), a, centres)
        hinge_record.store(os.path.join(out.out_dir, "results.h5"), a["record"])
        cantilever_plots.plot_all(out.out_dir, series, a, p, th, setup.info["probes"], final, beam=beam_reference)
        beam = beam_reference()
    for key in ("final_tip_deflection", "hinge_arrival_time", "max_hinge_travel", "energy_error", "arrest_position",
                "root_hinge_time"):
        results[f"{key}_beam"] = beam["figures"][key]
    return results


def make_case(name: str, description: str, params: tuple) -> Case:
    """An SPH cantilever case: the template's stages of this module on the parameter table."""
    return Case(name, description, params, derive=resolve_defaults, particles=particles, scheme=sph_scheme,
                simulate=simulate, post_process=post_process)
