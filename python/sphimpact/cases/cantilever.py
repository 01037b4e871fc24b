"""The struck cantilever (the Parkes problem), shared by the cases ``parkes`` and ``parkes-steel``.

Set-up (SI units; 2D, the out-of-plane width b multiplies every per-metre quantity):
- a beam of length L and thickness H along +x from the root x = 0 to the tip x = L, y in [-H/2, H/2],
  elastic-perfectly-plastic (J2; optional linear hardening and Cowper-Symonds rate factor);
- clamp: the beam's own particles over a depth of at least the kernel support behind x = 0 are fixed;
- striker, two models (``striker``), both moving in -y at V0 with mass G:
  ``lumped`` (default): G is carried as added mass by the beam particles of the last
  ``striker_length`` (default H/5). It hits and sticks: at t = 0 those particles move together at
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
five stations. The analysis (hinge travel, arrival, arrest, permanent deflection) is in ``analyse``.
"""
from __future__ import annotations

import math
import os

import numpy as np

from .. import diagnostics, lattice, theory
from ..kernels import kernel as _kernel
from ..materials import ElasticMaterial, J2Material
from .base import Case, Parameter, ParameterError, numerical_parameters, require_whole_multiples
from .runner import energy_error, make_simulation, run_case, write_summary


# Artificial stress is off by default here (numerical_parameters(as_epsilon=0) below): measured on
# the default case at H/dx = 10, eps = 0.3
# did work equal to 30 % of the input energy by the end of the run and kept plastic flow going after
# the beam had come to rest (plastic work 1.04 J from a 0.9 J impact; the final tip deflection 12 %
# over theory), while eps = 0 kept the balance physical (plastic work 0.84 J, deflection 2 % over).
# Bending keeps half of every section in tension, where the artificial stress acts all the time.


# Default end time: 1.7 T (the beam has come to rest plastically by 1.2-1.7 T in the runs measured)
# plus 1.25 elastic periods, so the permanent deflection is read over at least one full period of
# the elastic vibration that is left (steel: the period, 25 ms, exceeds T = 16 ms).
REST_FACTOR, ELASTIC_PERIODS = 1.7, 1.25
ROOT_BAND_DEPTHS = 1.0   # default hinge_root_band, in depths H (see analyse)


def parameters(rho, E, nu, sigma0, L, H, b, G, V0, dx, **numerics) -> tuple:
    """The parameter table of a cantilever case with the given defaults (``numerics``: changed
    defaults of the numerical parameters)."""
    pos = dict(low=0.0, low_open=True)
    return (
        Parameter("rho", rho, "kg/m^3", "density", **pos),
        Parameter("E", E, "Pa", "Young's modulus", **pos),
        Parameter("nu", nu, "", "Poisson's ratio", low=-1.0, high=0.5, low_open=True, high_open=True),
        Parameter("sigma0", sigma0, "Pa", "uniaxial yield stress", **pos),
        Parameter("hardening_modulus", 0.0, "Pa", "linear isotropic hardening modulus (0: perfectly plastic)",
                  low=0.0),
        Parameter("cowper_symonds_d", 0.0, "1/s", "Cowper-Symonds D (0: rate independent)", low=0.0),
        Parameter("cowper_symonds_q", 5.0, "", "Cowper-Symonds q", **pos),
        Parameter("L", L, "m", "beam length, root to tip", **pos),
        Parameter("H", H, "m", "beam thickness (in the plane)", **pos),
        Parameter("b", b, "m", "beam width (out of plane)", **pos),
        Parameter("G", G, "kg", "striker (tip) mass", **pos),
        Parameter("V0", V0, "m/s", "striker velocity", **pos),
        Parameter("striker", "lumped", "", "striker model: lumped tip mass or a body in contact",
                  choices=("lumped", "body")),
        Parameter("striker_length", 0.0, "m",
                  "length at the tip the striker covers (0: H/5 lumped, H body)", low=0.0),
        Parameter("striker_height", 0.0, "m", "height of the striker body (0: H/2)", low=0.0),
        Parameter("striker_E", 210e9, "Pa", "Young's modulus of the striker body", low=0.0, low_open=True),
        Parameter("plane", "stress", "", "2D idealisation", choices=("stress", "strain")),
        Parameter("dim", 2, "", "spatial dimension: 2 (plane, see plane) or 3 (the beam as a block)",
                  low=2, high=3),
        Parameter("elastic", False, "", "switch yield off (elastic reference runs)"),
        Parameter("dx", dx, "m", "particle spacing", **pos),
        Parameter("t_end", 0.0, "s", f"end time (0: {REST_FACTOR:g} T + {ELASTIC_PERIODS:g} elastic periods, "
                  "T = G V0 L / M0 Parkes' response time)", low=0.0),
        Parameter("hinge_rate_threshold", 0.0, "1/s",
                  "section-averaged plastic strain rate that marks a hinge (0: 0.01 V0 / H)", low=0.0),
        Parameter("hinge_root_band", 0.0, "m",
                  "the hinge counts as at the root within this distance of it (0: H)", low=0.0),
        Parameter("series", 2000, "", "time-series samples over the run", low=10),
    ) + numerical_parameters(**{"as_epsilon": 0.0, **numerics})


def uniaxial_fibres(p: dict) -> bool:
    """Whether the beam's fibres are free to contract sideways (plane stress, or 3D with free side
    faces), so bend in uniaxial stress; False in plane strain."""
    return p["plane"] == "stress" or p.get("dim", 2) == 3


def plastic_moment(p: dict) -> float:
    """M0 of the model's stress state: sigma0 b H^2 / 4 with uniaxial fibres (plane stress, 3D); a
    von Mises plane-strain section yields at 2/sqrt(3) sigma0."""
    factor = 1.0 if uniaxial_fibres(p) else 2.0 / math.sqrt(3.0)
    return factor * p["sigma0"] * p["b"] * p["H"] ** 2 / 4.0


def effective_modulus(p: dict) -> float:
    """Bending modulus of the model: E in plane stress and 3D, E / (1 - nu^2) in plane strain."""
    return p["E"] if uniaxial_fibres(p) else p["E"] / (1.0 - p["nu"] ** 2)


def depth_scale(p: dict) -> float:
    """Factor from the simulation's extensive quantities (energies, masses) to the whole beam's:
    b in 2D (they are per metre of depth), 1 in 3D."""
    return p["b"] if p.get("dim", 2) == 2 else 1.0


def parkes_theory(p: dict) -> theory.ParkesCantilever:
    return theory.ParkesCantilever(p["L"], p["rho"] * p["b"] * p["H"], plastic_moment(p), p["G"], p["V0"])


def energy_ratio(p: dict) -> float:
    return theory.parkes_energy_ratio(0.5 * p["G"] * p["V0"] ** 2, plastic_moment(p), p["L"],
                                      effective_modulus(p), p["b"] * p["H"] ** 3 / 12.0)


def elastic_period(p: dict) -> float:
    """First bending period of the cantilever with its tip mass (Rayleigh, 0.24 m L effective), s."""
    EI = effective_modulus(p) * p["b"] * p["H"] ** 3 / 12.0
    k = 3.0 * EI / p["L"] ** 3
    return 2.0 * math.pi * math.sqrt((p["G"] + 0.24 * p["rho"] * p["b"] * p["H"] * p["L"]) / k)


def resolve_defaults(p: dict) -> dict:
    """Fill the parameters whose 0 means 'derived' and check the geometry."""
    p = dict(p)
    dx = p["dx"]
    require_whole_multiples(p, ("L", "H", "b") if p.get("dim", 2) == 3 else ("L", "H"), dx)
    if p["striker_length"] == 0.0:
        p["striker_length"] = max(dx, round((0.2 if p["striker"] == "lumped" else 1.0) * p["H"] / dx) * dx)
    if p["striker_height"] == 0.0:
        p["striker_height"] = max(2 * dx, round(0.5 * p["H"] / dx) * dx)
    n_h = p["striker_height"] / dx
    if abs(n_h - round(n_h)) > 1e-6 * n_h or round(n_h) < 1:
        raise ParameterError(f"striker_height: must be a whole number (>= 1) of dx = {dx:g} m, "
                             f"got {p['striker_height']:g} m")
    n_tip = p["striker_length"] / dx
    if abs(n_tip - round(n_tip)) > 1e-6 * n_tip or round(n_tip) < 1 or p["striker_length"] > 0.5 * p["L"]:
        raise ParameterError(f"striker_length: must be a whole number (>= 1) of dx = {dx:g} m and <= L/2, "
                             f"got {p['striker_length']:g} m")
    T = parkes_theory(p).response_time
    if p["t_end"] == 0.0:
        p["t_end"] = REST_FACTOR * T + ELASTIC_PERIODS * elastic_period(p)
    if p["hinge_rate_threshold"] == 0.0:
        p["hinge_rate_threshold"] = 0.01 * p["V0"] / p["H"]
    if p["hinge_root_band"] == 0.0:
        p["hinge_root_band"] = ROOT_BAND_DEPTHS * p["H"]
    if p["hinge_root_band"] >= p["L"] - p["H"]:
        raise ParameterError(f"hinge_root_band: must be below L - H = {p['L'] - p['H']:g} m "
                             f"(the tip's H is not searched), got {p['hinge_root_band']:g} m")
    return p


def build(p: dict):
    """The simulation and the index arrays of the particles that matter (tip, clamp, free)."""
    dx, L, H, b = p["dx"], p["L"], p["H"], p["b"]
    dim = p.get("dim", 2)
    sim = make_simulation(p, dim=dim, spacing=dx, plane=p["plane"])
    support = _kernel(p["kernel"], dim).support * p["h_factor"] * dx
    n_clamp = int(math.ceil(support / dx)) + 1
    if dim == 2:
        pos = lattice.rectangle(-n_clamp * dx, L, -H / 2, H / 2, dx)
    else:
        pos = lattice.box(-n_clamp * dx, L, -H / 2, H / 2, -b / 2, b / 2, dx)
    cell = dx ** dim                               # particle volume (2D: area per metre depth)
    scale = depth_scale(p)
    if p["elastic"]:
        mat = ElasticMaterial(p["rho"], p["E"], p["nu"])
    else:
        mat = J2Material(p["rho"], p["E"], p["nu"], yield_stress=p["sigma0"],
                         hardening_modulus=p["hardening_modulus"], cowper_symonds_d=p["cowper_symonds_d"],
                         cowper_symonds_q=p["cowper_symonds_q"])
    kinds = np.where(pos[:, 0] > 0, 0, 1)
    tip = np.nonzero(pos[:, 0] > L - p["striker_length"])[0]
    G2d = p["G"] / scale                           # striker mass (2D: per metre of depth)
    vel = np.zeros_like(pos)
    if p["striker"] == "lumped":
        own = p["rho"] * cell * tip.size           # the tip particles' own mass (2D: per metre depth)
        vel[tip, 1] = -p["V0"] * G2d / (G2d + own)  # perfectly plastic impact: momentum G V0 kept
    sim.add_body("beam", pos, mat, velocities=vel, kinds=kinds)
    n_beam = len(pos)
    if p["striker"] == "lumped":
        added = np.zeros(n_beam)
        added[tip] = G2d / tip.size
        sim.set("added_mass", added)
    else:
        # Facing rows one contact distance (dx) apart: touching, with no force yet, at t = 0.
        ls, hs = p["striker_length"], p["striker_height"]
        block = (lattice.rectangle(L - ls, L, H / 2, H / 2 + hs, dx) if dim == 2
                 else lattice.box(L - ls, L, H / 2, H / 2 + hs, -b / 2, b / 2, dx))
        rho_s = p["G"] / (b * ls * hs)
        striker = ElasticMaterial(rho_s, p["striker_E"], 0.3)
        v_s = np.zeros_like(block)
        v_s[:, 1] = -p["V0"]
        sim.add_body("striker", block, striker, velocities=v_s)
    return sim, {"tip": tip, "n_clamp": n_clamp, "beam": slice(0, n_beam)}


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
        X = sim.get("reference_position")[beam]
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
                 "section_plastic_strain", "centroid_deflection", "shear_strain_mid"]
                + [f"shear_strain_{s}" for s in self.station_index])

    def units(self) -> dict:
        u = {"tip_deflection": "m", "root_rotation": "rad", "bending_moment": "N m", "shear_force": "N",
             "axial_force": "N", "section_plastic_strain": "", "centroid_deflection": "m",
             "shear_strain_mid": ""}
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
        }
        profiles = self.plane_sections.profiles(list(self.station_index.values()), x[self.plane, :2],
                                                gamma[self.plane])
        for name, (_, values) in zip(self.station_index, profiles):
            v[f"shear_strain_{name}"] = values
        self._key, self._values = key, v
        return v

    def probes(self) -> dict:
        return {name: (lambda s, n=name: self.compute()[n]) for name in self.names()}


def analyse(series: dict, p: dict, centres: np.ndarray) -> dict:
    """Hinge travel, arrival and arrest; permanent deflection; from the recorded series.

    Hinge: at each sample, the section with the largest section-averaged plastic strain rate
    (differences of the recorded section-averaged plastic strain), if that rate exceeds
    ``hinge_rate_threshold``; sections within one thickness H of the tip are left out (the plastic
    shear zone under the striker is not the bending hinge). xi = distance from the tip.
    Arrival: the first time from which the hinge stays within ``hinge_root_band`` of the root for
    0.05 T (T = G V0 L / M0; samples without an active hinge do not break the stay), so an early,
    passing yield of the root by the elastic flexural wave is not taken for the hinge. The band
    biases the arrival early by the time Parkes' hinge takes to cross it (``hinge_detection_time``
    is that theory's own time to reach it): a band of H reports 0.83 t1 for the exact rigid-plastic
    motion of the default case, H/2 0.91 t1. The default is H because a narrower band makes the
    arrival depend on the mesh: a passing dip of the peak outside H/2 restarts the stay (the fibre
    beam model of the default case: 0.879 t1 with 100 elements, 0.794 with 200; with H 0.773 both),
    and below about 0.35 H SPH's stationary root hinge, whose peak wanders that far from the clamp,
    is lost at H/dx = 10 and 20. Arrest (max_hinge_travel): the farthest xi / L the hinge reached
    before arrival, root samples excluded. Permanent deflection: the mid-value of the tip
    deflection's oscillation after plastic work has stopped growing (elastic vibration remains).
    """
    t = series["time"]
    L, H = p["L"], p["H"]
    eps = series["section_plastic_strain"]
    rate = np.diff(eps, axis=0) / np.diff(t)[:, None]
    t_mid = 0.5 * (t[1:] + t[:-1])
    xi_c = L - centres
    use = xi_c > H
    xi = np.full(len(t_mid), np.nan)
    r = rate[:, use]
    best = np.argmax(r, axis=1)
    active = r[np.arange(len(best)), best] > p["hinge_rate_threshold"]
    xi[active] = xi_c[use][best[active]]
    # Where |M| reaches M0: the section (away from the tip) of largest |M|, when it is >= 0.9 M0.
    M = np.abs(series["bending_moment"][:, use])
    kM = np.argmax(M, axis=1)
    reached = M[np.arange(len(kM)), kM] >= 0.9 * plastic_moment(p)
    moment_xi = np.where(reached, xi_c[use][kM], np.nan)
    band = p["hinge_root_band"]
    at_root = active & (xi >= L - band)
    away = active & ~at_root
    stay = 0.05 * p["G"] * p["V0"] * L / plastic_moment(p)
    arrival = math.nan
    for k in np.nonzero(at_root)[0]:
        window = (t_mid >= t_mid[k]) & (t_mid <= t_mid[k] + stay)
        if t_mid[k] + stay <= t_mid[-1] and not away[window].any():
            arrival = float(t_mid[k])
            break
    before = active & (t_mid < (arrival if math.isfinite(arrival) else np.inf)) & (xi < L - band)
    max_travel = float(np.nanmax(xi[before]) / L) if before.any() else math.nan
    # Rest: plastic work within 0.5 % of its final value.
    wp = series["plastic_work"]
    rest_idx = int(np.argmax(wp >= 0.995 * wp[-1])) if wp[-1] > 0 else 0
    w_after = series["tip_deflection"][rest_idx:]
    span = t[-1] - t[rest_idx]
    w_final = 0.5 * (w_after.max() + w_after.min())
    centre_after = series["centroid_deflection"][rest_idx:]
    profile = 0.5 * (centre_after.max(axis=0) + centre_after.min(axis=0))
    return {"hinge_time": t_mid, "hinge_xi": xi, "moment_time": t, "moment_xi": moment_xi,
            "hinge_arrival_time": arrival, "max_hinge_travel": max_travel,
            "rest_time": float(t[rest_idx]), "rest_span": float(span), "final_tip_deflection": float(w_final),
            "final_profile": profile}


def run(p: dict, out_dir: str, quiet: bool, case_name: str) -> dict:
    p = resolve_defaults(p)
    sim, info = build(p)
    probes = CantileverProbes(sim, p, info["tip"], info["beam"])
    series = run_case(sim, case_name, p, out_dir, p["t_end"], probes.probes(), quiet, series=p["series"],
                      units=probes.units())
    stats = series.pop("_stats")
    th = parkes_theory(p)
    a = analyse(series, p, probes.sections.centres)
    final = {"position": sim.get("position"), "plastic_strain": sim.get("plastic_strain")}
    figures = {
        "mass_ratio": th.mass_ratio, "energy_ratio": energy_ratio(p), "plastic_moment": plastic_moment(p),
        "response_time_theory": th.response_time, "elastic_period": elastic_period(p),
        "hinge_arrival_time": a["hinge_arrival_time"], "hinge_arrival_time_theory": th.hinge_arrival_time,
        "final_tip_deflection": a["final_tip_deflection"], "final_tip_deflection_theory": th.final_tip_deflection,
        "max_hinge_travel": a["max_hinge_travel"],
        "rest_time": a["rest_time"], "rest_span": a["rest_span"],
        "plastic_shear_zone_length": plastic_shear_zone(series["shear_strain_mid"][-1], p, probes.sections.centres),
        "plastic_work": float(series["plastic_work"][-1]) * depth_scale(p),
        "input_energy": th.input_energy,
        "energy_error": energy_error(series),
        **{k: v for k, v in stats.items() if k != "results"},
    }
    figures["final_tip_deflection_ratio"] = figures["final_tip_deflection"] / th.final_tip_deflection
    figures.update(arrival_ratios(figures["hinge_arrival_time"], th, p))
    # The fibre beam model of the same cantilever (parkes_beam; seconds): the third curve of the
    # comparison theory / beam / SPH.
    from . import parkes_beam
    beam = parkes_beam.reference(p)
    for key in ("final_tip_deflection", "hinge_arrival_time", "max_hinge_travel", "energy_error"):
        figures[f"{key}_beam"] = beam["figures"][key]
    summary = write_summary(out_dir, case_name, p, figures)
    store_analysis(os.path.join(out_dir, "results.h5"), a, probes.sections.centres)
    from . import cantilever_plots
    cantilever_plots.plot_all(out_dir, series, a, p, th, probes, final, beam=beam)
    return summary


def arrival_ratios(arrival: float, th, p: dict) -> dict:
    """The measured hinge arrival against Parkes' t1, and like for like: against the time Parkes'
    hinge enters hinge_root_band, where the analysis already counts a hinge as arrived."""
    t_d = float(th.hinge_time(p["L"] - p["hinge_root_band"]))
    return {"hinge_arrival_time_ratio": arrival / th.hinge_arrival_time,
            "hinge_detection_time_theory": t_d, "hinge_detection_time_ratio": arrival / t_d}


def plastic_shear_zone(gamma_mid: np.ndarray, p: dict, centres: np.ndarray) -> float:
    """Extent (m) of plastic shearing under the striker: the run of sections, contiguous from the tip,
    whose mid-thickness (neutral axis: no bending strain) shear strain exceeds the elastic limit
    gamma_y = sigma0 / (sqrt 3 G). Contiguous, because column-to-column noise elsewhere (notably
    in the root hinge) can exceed gamma_y too without being the shear zone."""
    gamma_y = p["sigma0"] / (math.sqrt(3.0) * p["E"] / (2 * (1 + p["nu"])))
    order = np.argsort(p["L"] - centres)            # from the tip towards the root
    beyond = np.abs(gamma_mid[order]) > gamma_y
    skip = int(np.argmax(beyond)) if beyond.any() else len(beyond)
    if skip * p["dx"] > p["H"] or skip == len(beyond):  # must start within H of the tip
        return 0.0
    run = np.argmax(~beyond[skip:]) if (~beyond[skip:]).any() else len(beyond) - skip
    return float((skip + run) * p["dx"])


def store_analysis(path: str, a: dict, centres: np.ndarray) -> None:
    """The derived hinge and permanent-shape series, under /analysis of results.h5 (with units)."""
    import h5py
    with h5py.File(path, "a") as f:
        g = f.require_group("analysis")
        for key, unit, values in (("hinge_time", "s", a["hinge_time"]), ("hinge_xi", "m", a["hinge_xi"]),
                                  ("moment_time", "s", a["moment_time"]), ("moment_xi", "m", a["moment_xi"]),
                                  ("section_x", "m", centres), ("final_profile", "m", a["final_profile"])):
            if key in g:
                del g[key]
            g.create_dataset(key, data=np.asarray(values, dtype=float)).attrs["unit"] = unit
        g.attrs["description"] = ("hinge_xi: distance from the tip of the peak section-averaged plastic strain rate "
                                  "at hinge_time; moment_xi: of the largest |M| >= 0.9 M0 at moment_time; "
                                  "final_profile: permanent centreline deflection at section_x")


def make_case(name: str, description: str, params: tuple) -> Case:
    return Case(name, description, params, lambda p, out, quiet: run(p, out, quiet, name))
