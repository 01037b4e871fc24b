"""The struck cantilever's model and analysis, shared by the SPH cases (``cantilever.py``:
``parkes``, ``parkes-steel``), the fibre beam model (``fibre_beam.py``, case ``parkes-beam``) and the figures
(``cantilever_plots.py``, ``beam_plots.py``). A leaf module: it imports none of them.

- the parameter table (``parameters``) and the two presets' defaults (``PRESETS``);
- the section's model: plastic moment, bending modulus, elastic period, energy ratio, Parkes' theory;
- the derived defaults (``resolve_defaults`` for SPH, ``analysis_defaults`` for every model);
- the analysis of the recorded series (``analyse``: hinge travel, arrival, arrest, permanent
  deflection) and the figures of a run's summary (``figures``).
"""
from __future__ import annotations

import math

import numpy as np

from ... import theory
from .base import Parameter, ParameterError, numerical_parameters, require_whole_multiples
from .runner import energy_error

# Artificial stress is off by default here (numerical_parameters(as_epsilon=0) below): bending keeps
# half of every section in tension, where the artificial stress acts all the time; it did work worth
# a large share of the impact's energy and kept plastic flow going after the beam had come to rest.
# Measurements: docs/validation.md, section Parkes cantilever.

# Default end time: REST_FACTOR T (by when the beam has come to rest plastically in the runs measured)
# plus ELASTIC_PERIODS elastic periods, so the permanent deflection is read over at least one full
# period of the elastic vibration that is left (in steel that period exceeds T).
REST_FACTOR, ELASTIC_PERIODS = 1.7, 1.25
ROOT_BAND_DEPTHS = 1.0   # default hinge_root_band, in depths H (see analyse)


def parameters(rho, E, nu, sigma0, L, H, b, G, V0, dx, striker_spread="section", **numerics) -> tuple:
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
        Parameter("striker_spread", striker_spread, "", "lumped striker: G on the whole depth H of the tip's "
                  "striker_length (section: rotary inertia about G H^2 / 12) or on a striker_length square about "
                  "the axis (axis: nearly Parkes' point mass)", choices=("section", "axis")),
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


# The defaults of the two SPH cases (parkes.py), which parkes-beam takes as its presets. Both are
# total-Lagrangian with a light hourglass penalty: the updated-Lagrangian root hinge is not converged
# (it collapses into the column next to the clamp); hourglass_alpha 0.1 rather than 1 because the
# penalty scales with E and stiffens plastic flow. Steel's striker sits about the axis, nearly the
# point mass of the beam analyses it is compared with: in that regime where the interior kink forms
# depends on the striker's rotary inertia. Measurements: docs/validation.md, sections Parkes
# cantilever and Elastic-plastic regime.
PRESETS = {
    "parkes": parameters(rho=2700.0, E=70e9, nu=0.33, sigma0=35e6, L=0.1, H=0.01, b=0.01, G=0.05, V0=6.0,
                         dx=0.001, formulation="total", hourglass_alpha=0.1),
    "parkes-steel": parameters(rho=7850.0, E=210e9, nu=0.3, sigma0=250e6, L=0.2, H=0.01, b=0.01, G=1.0, V0=5.0,
                               dx=0.001, striker_spread="axis", formulation="total", hourglass_alpha=0.1),
}


def uniaxial_fibres(p: dict) -> bool:
    """Whether the beam's fibres are free to contract sideways (plane stress, or 3D with free side
    faces), so bend in uniaxial stress; False in plane strain."""
    return p["plane"] == "stress" or p.get("dim", 2) == 3


def plastic_moment(p: dict) -> float:
    """M0 of the model's stress state (theory.rectangular_plastic_moment): uniaxial fibres (plane
    stress, 3D) or a von Mises plane-strain section."""
    return theory.rectangular_plastic_moment(p["sigma0"], p["b"], p["H"], plane_strain=not uniaxial_fibres(p))


def effective_modulus(p: dict) -> float:
    """Bending modulus of the model: E in plane stress and 3D, E / (1 - nu^2) in plane strain."""
    return p["E"] if uniaxial_fibres(p) else p["E"] / (1.0 - p["nu"] ** 2)


def depth_scale(p: dict) -> float:
    """Factor from the simulation's extensive quantities (energies, masses) to the whole beam's:
    b in 2D (they are per metre of depth), 1 in 3D."""
    return p["b"] if p.get("dim", 2) == 2 else 1.0


def parkes_theory(p: dict) -> theory.ParkesCantilever:
    """Parkes' rigid-plastic solution of the model's cantilever (its plastic moment)."""
    return theory.ParkesCantilever(p["L"], p["rho"] * p["b"] * p["H"], plastic_moment(p), p["G"], p["V0"])


def energy_ratio(p: dict) -> float:
    """Ek / Ue, the input energy over the largest elastic energy of the cantilever."""
    return theory.parkes_energy_ratio(0.5 * p["G"] * p["V0"] ** 2, plastic_moment(p), p["L"],
                                      effective_modulus(p), theory.rectangular_second_moment(p["b"], p["H"]))


def elastic_period(p: dict) -> float:
    """First bending period of the cantilever with its tip mass (Rayleigh, 0.24 m L effective), s."""
    EI = effective_modulus(p) * theory.rectangular_second_moment(p["b"], p["H"])
    k = 3.0 * EI / p["L"] ** 3
    return 2.0 * math.pi * math.sqrt((p["G"] + 0.24 * p["rho"] * p["b"] * p["H"] * p["L"]) / k)


def resolve_defaults(p: dict) -> dict:
    """The derive stage of the SPH cases: fill the parameters whose 0 means 'derived' and check the
    geometry (``resolve_geometry``), then ``analysis_defaults``."""
    return analysis_defaults(resolve_geometry(p))


def resolve_geometry(p: dict) -> dict:
    """The striker's derived size (0: its default) and the geometry's checks: lengths whole
    multiples of dx, the striker's too and at most L/2 long."""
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
    return p


def analysis_defaults(p: dict) -> dict:
    """The derived defaults every cantilever model shares (end time, hinge threshold and root band)."""
    p = dict(p)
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
    is that theory's own time to reach it, the like-for-like reference). The default band is H: a
    narrower one makes the arrival depend on the mesh (a passing dip of the peak outside the band
    restarts the stay), and a much narrower one loses SPH's stationary root hinge, whose peak
    wanders a fraction of H from the clamp. Measurements: docs/validation.md, section Parkes
    cantilever. Arrest (max_hinge_travel): the farthest xi / L the hinge reached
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


def figures(p: dict, a: dict, series: dict, scale: float = 1.0) -> dict:
    """The named result figures every cantilever model reports, from its analysis ``a`` and series;
    ``scale`` turns the series' energies into J (2D SPH: the width b, they being per metre depth)."""
    th = parkes_theory(p)
    out = {
        "mass_ratio": th.mass_ratio, "energy_ratio": energy_ratio(p), "plastic_moment": plastic_moment(p),
        "response_time_theory": th.response_time, "elastic_period": elastic_period(p),
        "hinge_arrival_time": a["hinge_arrival_time"], "hinge_arrival_time_theory": th.hinge_arrival_time,
        "final_tip_deflection": a["final_tip_deflection"], "final_tip_deflection_theory": th.final_tip_deflection,
        "max_hinge_travel": a["max_hinge_travel"], "rest_time": a["rest_time"], "rest_span": a["rest_span"],
        "plastic_work": float(series["plastic_work"][-1]) * scale, "input_energy": th.input_energy,
        "energy_error": energy_error(series),
    }
    out["final_tip_deflection_ratio"] = out["final_tip_deflection"] / th.final_tip_deflection
    out.update(arrival_ratios(out["hinge_arrival_time"], th, p))
    return out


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
