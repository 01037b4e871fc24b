"""``parkes-severance``: the struck cantilever of ``parkes`` cut through by its striker.

Set-up (SI units; ``cantilever.py`` builds it, the striker as a body in contact, ``striker=body``):
- the Parkes cantilever's geometry (L = 0.1 m root to tip, H = 0.01 m thick, b = 0.01 m wide, its
  own particles behind the root clamped over a kernel support), 2D plane stress by default; the
  beam is aluminium alloy 2024-T351 with Johnson-Cook strength and Johnson-Cook failure;
- the striker: an elastic block ``striker_length`` x ``striker_height`` (default H x 64 mm, mass
  G = 0.05 kg, so 7810 kg/m^3 and E = 210 GPa: about a steel bar) resting on the top face at the
  tip, moving at V0 in -y, in penalty contact with the beam;
- total-Lagrangian SPH (the scheme for fracture, docs/validation.md#fracture) with hourglass_alpha 0.1 and
  ``hourglass_yield`` as in ``parkes``.
- ``dx_fine`` > 0: a graded beam (lattice.graded, strips growing by 1.25 a strip), ``dx_fine`` from
  ``fine_width`` before the striker's root-side edge to the tip, through the depth, ``dx`` elsewhere
  (the striker keeps ``dx``).

The material, 2024-T351 (a parameter each, defaults below):
- Johnson-Cook strength Y = (A + B eps_p^n)(1 + C ln max(epsdot_p / epsdot_0, 1))(1 - T*^m), with
  A = 265 MPa, B = 426 MPa, n = 0.34, C = 0.015, epsdot_0 = 1 1/s, m = 1, T_melt = 775 K,
  rho = 2770 kg/m^3, c_p = 875 J/(kg K) (Johnson & Cook, Proc. 7th Int. Symp. Ballistics, The
  Hague, 1983, table of constants); adiabatic heating with Taylor-Quinney 0.9;
- Johnson-Cook failure eps_f = (D1 + D2 exp(D3 eta))(1 + D4 ln max(epsdot_p / epsdot_0, 1))
  (1 + D5 T*), D1..D5 = 0.13, 0.13, -1.5, 0.011, 0 (Johnson & Holmquist, Los Alamos report
  LA-11463-MS, 1989, as quoted in the impact literature, e.g. Teng & Wierzbicki, Eng. Fract. Mech.
  73, 2006; not checked against the report here): about 0.21 in uniaxial tension, 0.26 in shear;
- E = 73.1 GPa, nu = 0.33 (typical handbook values for 2024-T351);
- cohesive softening after onset with G_c = K_IC^2 (1 - nu^2) / E = 14.1 kJ/m^2 from the mean
  plane-strain toughness K_IC = 34.06 MPa sqrt(m) of 2024-T351 in MMPDS-14 (as quoted by Iyengar,
  Mardaras & Soe, Procedia Struct. Integrity 68, 2025): bonds opening in tension carry their
  traction down to zero so that the bonds a crack cuts dissipate G_c per unit of its area; bonds
  without tension at onset break at once.

Measured (the case's summary; extensive quantities for the whole beam, 2D values per metre of
depth times b, as ``cantilever_model.depth_scale``):
- ``severed``: a big piece of the beam (at least ``big_fragment`` of the beam's mass) is no longer
  connected through intact bonds to the clamp at the end; ``severance_time``: the first sample at
  which one is (None if never); ``severed_mass``: the mass of those pieces, kg (debris and small
  chips left out);
- ``failure_site``: ``striker`` if the separating crack (the broken bonds out of the severed
  pieces; without severance every broken bond of the beam) lies, by its median reference x, nearer
  the striker's root-side edge x = L - striker_length than the root x = 0, else ``root``; ``none``
  if no bond broke; ``crack_position`` that median x, m from the root (None without a crack);
- ``striker_residual_velocity``: the striker's mean velocity along the impact (-y) at the end, m/s;
- ``energy_error`` (runner.energy_error), ``fracture_work`` (J), plastic work and input energy (J).

Default V0 = 300 m/s cuts the tip off at the striker's edge by transverse shear. The run lasts
``t_end``, by default ``T_END_TRANSITS`` L / V0: by then, in the runs measured, the cut piece has
flown clear, or at a third of V0 the striker has slid off the bent tip and the plastic work has
stopped growing. Measurements: docs/validation.md, section Parkes severance.
"""
from __future__ import annotations

import dataclasses
import math
import os

import numpy as np

from .common import cantilever, fracture_plots, johnson_cook
from .. import lattice
from .common.base import Body, Case, Output, Parameter, ParameterError, Setup, require_whole_multiples
from .common.cantilever_model import depth_scale, parameters as cantilever_parameters, resolve_geometry
from .common.runner import energy_error, run_case, sph_scheme

# --- 1. parameters ----------------------------------------------------------------------------------

# Default end time in striker transits of the beam's length, L / V0 (see the module docstring).
T_END_TRANSITS = 1.5

# The cantilever table's entries this case does not use: its strength is Johnson-Cook's, the
# striker always a body, and the hinge analysis of parkes is not run.
_UNUSED = ("sigma0", "hardening_modulus", "cowper_symonds_d", "cowper_symonds_q", "striker", "striker_spread",
           "elastic", "hinge_rate_threshold", "hinge_root_band")


def _parameters() -> tuple:
    pos = dict(low=0.0, low_open=True)
    base = cantilever_parameters(rho=2770.0, E=73.1e9, nu=0.33, sigma0=265e6, L=0.1, H=0.01, b=0.01, G=0.05,
                                 V0=300.0, dx=0.001, formulation="total", hourglass_alpha=0.1)
    changed = {
        "striker_height": dict(default=0.064, doc="height of the striker body (0: H/2)"),
        "t_end": dict(doc=f"end time (0: {T_END_TRANSITS:g} L / V0)"),
        "series": dict(default=1000),
    }
    table = [dataclasses.replace(q, **changed.get(q.name, {})) for q in base if q.name not in _UNUSED]
    k = [q.name for q in table].index("G")
    material = (
        *johnson_cook.parameters(a=265e6, b=426e6, n=0.34, c=0.015, reference_rate=1.0, m=1.0, melt=775.0,
                                 specific_heat=875.0, d=(0.13, 0.13, -1.5, 0.011, 0.0), fracture_energy=14.1e3),
        Parameter("big_fragment", 0.02, "", "a piece counts as severed from this share of the beam's mass",
                  low=0.0, high=1.0, low_open=True),
        Parameter("dx_fine", 0.0, "m", "graded beam: the spacing under the striker and fine_width towards the root "
                  "of it, through the depth, growing to dx away from it (lattice.graded); 0: uniform dx", low=0.0),
        Parameter("fine_width", 0.005, "m", "graded beam: how far the fine band reaches towards the root from the "
                  "striker's root-side edge x = L - striker_length", low=0.0),
    )
    return tuple(table[:k + 1]) + material + tuple(table[k + 1:])


PARAMETERS = _parameters()


def derive(p: dict) -> dict:
    """The striker is a body; its size and the geometry checked (cantilever_model.resolve_geometry);
    the default end time."""
    p = resolve_geometry({**p, "striker": "body"})
    if p["dx_fine"] > 0.0:
        if p["dx_fine"] > p["dx"]:
            raise ParameterError(f"dx_fine: must be at most dx = {p['dx']:g} m (0: uniform), got {p['dx_fine']:g} m")
        if p["L"] - p["striker_length"] - p["fine_width"] <= 0.0:
            raise ParameterError(f"fine_width: the band must end inside the beam (x > 0), got {p['fine_width']:g} m")
        require_whole_multiples({**p, "band": p["striker_length"] + p["fine_width"]}, ("H", "band"), p["dx_fine"])
    if p["t_end"] == 0.0:
        p["t_end"] = T_END_TRANSITS * p["L"] / p["V0"]
    return p


def beam_material(p: dict):
    """The beam's 2024-T351: Johnson-Cook strength and Johnson-Cook failure with cohesive softening."""
    return johnson_cook.material(p)


# --- 2. particles -----------------------------------------------------------------------------------

def particles(p: dict) -> Setup:
    """The cantilever's beam, clamp and striker body (cantilever.particles) in 2024-T351; info adds
    the striker's slice and the beam's clamped particles."""
    setup = cantilever.particles(p, material=beam_material(p))
    if p["dx_fine"] > 0.0:
        _grade_beam(p, setup)
    beam = setup.info["beam"]
    setup.info.update(striker=slice(beam.stop, beam.stop + len(setup.bodies[1].positions)),
                      clamp=np.asarray(setup.bodies[0].kinds) == 1)
    return setup


def _grade_beam(p: dict, setup: Setup) -> None:
    """The beam's body in place of the uniform one: the same extent (clamp included), dx_fine from
    fine_width before the striker's edge to the tip, through the depth (lattice.graded)."""
    L, H, dx = p["L"], p["H"], p["dx"]
    n_clamp = setup.info["n_clamp"]
    band = (L - p["striker_length"] - p["fine_width"], L)
    pos, volumes, spacing = lattice.graded(-n_clamp * dx, L, -H / 2, H / 2, p["dx_fine"], dx, band)
    old = setup.bodies[0]
    setup.bodies[0] = Body(old.name, pos, old.material, kinds=np.where(pos[:, 0] > 0, 0, 1), volumes=volumes,
                           spacing=spacing)
    setup.info.update(tip=np.nonzero(pos[:, 0] > L - p["striker_length"])[0], beam=slice(0, len(pos)))


# --- 3. scheme: runner.sph_scheme; 4. run -----------------------------------------------------------

class SeveranceProbes:
    """The beam's pieces and the striker's velocity of one state, computed once per sample."""

    def __init__(self, sim, p: dict, info: dict):
        self.sim, self.beam, self.striker, self.clamp = sim, info["beam"], info["striker"], info["clamp"]
        self.scale = depth_scale(p)
        beam_mass = sim.get("mass")[self.beam].sum()
        self.big_mass = p["big_fragment"] * beam_mass
        self._key = None
        self._values = {}

    def pieces(self) -> dict:
        """The fragments of the beam: their labels, masses, whether big, whether detached (big and
        holding no clamped particle), from the current bonds."""
        fg = self.sim.fragments()
        labels = fg["label"][self.beam]
        ids = np.unique(labels)
        mass = fg["mass"][ids]
        big = mass >= self.big_mass
        clamped = np.isin(ids, labels[self.clamp])
        return {"label": labels, "ids": ids, "mass": mass, "big": big, "detached": big & ~clamped}

    def compute(self) -> dict:
        sim = self.sim
        key = (sim.step_count, sim.time)
        if key != self._key:
            pc = self.pieces()
            m = sim.inertia()[self.striker]
            v = sim.get("velocity")[self.striker, 1]
            self._values = {"detached_mass": float(pc["mass"][pc["detached"]].sum()) * self.scale,
                            "big_fragments": float(np.count_nonzero(pc["big"])),
                            "striker_velocity": -float((m * v).sum() / m.sum())}
            self._key = key
        return self._values

    def probes(self) -> dict:
        return {name: (lambda s, n=name: self.compute()[n]) for name in ("detached_mass", "big_fragments",
                                                                         "striker_velocity")}


UNITS = {"detached_mass": "kg", "big_fragments": "", "striker_velocity": "m/s"}


def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    """Run to t_end recording the pieces and the striker's velocity."""
    probes = setup.info["probes"] = SeveranceProbes(sim, p, setup.info)
    return run_case(sim, out, p, p["t_end"], probes.probes(), series=p["series"],
                    units=UNITS)


# --- 5. post-process --------------------------------------------------------------------------------

def crack_position(sim, beam: slice, pieces: dict) -> float:
    """Median reference x (m) of the separating crack: the broken bonds with one end in a detached
    piece and the other outside it; without a detached piece, every broken bond of the beam. NaN
    if none broke."""
    bonds = sim.bonds()
    broken = bonds["damage"] >= 1.0
    ids = sim.get("id")
    row_of = np.empty(int(ids.max()) + 1, dtype=np.int64)
    row_of[ids] = np.arange(len(ids))
    a, b = row_of[bonds["id_a"][broken]], row_of[bonds["id_b"][broken]]
    n_beam = beam.stop - beam.start
    in_beam = (a >= beam.start) & (a < beam.stop) & (b >= beam.start) & (b < beam.stop)
    a, b = a[in_beam] - beam.start, b[in_beam] - beam.start
    if pieces["detached"].any():
        cut = np.zeros(n_beam, dtype=bool)
        cut[np.isin(pieces["label"], pieces["ids"][pieces["detached"]])] = True
        across = cut[a] != cut[b]
        a, b = a[across], b[across]
    if len(a) == 0:
        return math.nan
    X = sim.get("reference_position")[beam]
    return float(np.median(0.5 * (X[a, 0] + X[b, 0])))


def failure_site(x_crack: float, p: dict) -> str:
    """``striker`` if the crack is nearer the striker's root-side edge than the root, else ``root``;
    ``none`` without a crack."""
    if not math.isfinite(x_crack):
        return "none"
    return "striker" if abs(x_crack - (p["L"] - p["striker_length"])) < abs(x_crack) else "root"


def post_process(p: dict, sim, setup: Setup, series: dict, out: Output) -> dict:
    """The summary figures (module docstring) and the figures: damage_map.png (the frames nearest
    half, once and twice the severance time and the end; evenly spread without severance),
    final_state.png."""
    probes = setup.info["probes"]
    pieces = probes.pieces()
    scale = depth_scale(p)
    t = series["time"]
    detached = series["detached_mass"] > 0.0
    severed = bool(pieces["detached"].any())
    t_sev = float(t[np.argmax(detached)]) if detached.any() else None
    x_crack = crack_position(sim, setup.info["beam"], pieces)
    results = {
        "severed": severed,
        "severance_time": t_sev,
        "severed_mass": float(pieces["mass"][pieces["detached"]].sum()) * scale,
        "failure_site": failure_site(x_crack, p),
        "crack_position": x_crack if math.isfinite(x_crack) else None,
        "striker_residual_velocity": float(series["striker_velocity"][-1]),
        "energy_error": energy_error(series),
        "fracture_work": float(series["fracture_work"][-1]) * scale,
        "plastic_work": float(series["plastic_work"][-1]) * scale,
        "input_energy": 0.5 * p["G"] * p["V0"] ** 2,
        "broken_bond_count": int(sim.broken_bond_count),
        "t_end": p["t_end"],
    }
    path = os.path.join(out.out_dir, "results.h5")
    times = [f * t_sev for f in (0.5, 1.0, 2.0)] + [p["t_end"]] if t_sev else None
    fracture_plots.damage_map(path, os.path.join(out.out_dir, "damage_map.png"), panels=4, times=times)
    final_state_figure(path, os.path.join(out.out_dir, "final_state.png"), setup, pieces, results, scale)
    return results


def final_state_figure(results_path: str, out_path: str, setup: Setup, pieces: dict, results: dict,
                       scale: float = 1.0) -> str:
    """final_state.png: the last frame, the beam's part held by the clamp grey, each severed piece in
    a colour (its mass: the simulation's times ``scale``), small chips and debris black, the striker
    blue; positions in mm."""
    beam, striker = setup.info["beam"], setup.info["striker"]
    rows = np.arange(beam.start, beam.stop)
    piece = np.searchsorted(pieces["ids"], pieces["label"])
    held = pieces["big"] & ~pieces["detached"]
    groups = [(np.arange(striker.start, striker.stop), "C0", "striker"),
              (rows[held[piece]], "0.6", "held by the clamp")]
    for k, i in enumerate(np.nonzero(pieces["detached"])[0]):
        groups.append((rows[piece == i], f"C{k + 1}",
                       f"severed piece, {pieces['mass'][i] * scale * 1e3:.3g} g" if k < 4 else None))
    groups.append((rows[~pieces["big"][piece]], "k", "chips and debris"))
    state = (f"severed at the {results['failure_site']}, {results['severed_mass'] * 1e3:.3g} g"
             if results["severed"] else "not severed")
    return fracture_plots.final_state_figure(results_path, out_path, groups, title=state)


CASE = Case("parkes-severance",
            "2024-T351 cantilever cut through by a steel striker (Johnson-Cook failure); severance and its site",
            PARAMETERS, derive=derive, particles=particles, scheme=sph_scheme, simulate=simulate,
            post_process=post_process, outcomes=("severed",))
