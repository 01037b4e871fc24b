"""The fibre beam model of the struck cantilever (``sphimpact.beam``): its parameters (the beam's own and
the keys of the SPH cantilever's table it shares), the set-up (fibre material, mesh, the striker's
momentum on the tip node), the run with its time series and the analysis. The case ``parkes-beam``
runs it; the SPH cantilever cases run it as their reference (``reference``).
"""
from __future__ import annotations

import contextlib
import math
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ...beam import Beam
from ...materials import ElasticMaterial, J2Material
from ...results import ResultsWriter
from . import hinge_record
from .base import Parameter, Setup
from .cantilever_model import PRESETS, analyse, analysis_defaults, effective_modulus, figures as model_figures

ELEMENTS_PER_DEPTH = 10   # default mesh: element length H / 10 (the SPH default's dx)
# The interpreter's thread switch interval (s) while the reference runs on its thread: it returns to
# Python between output times, and the default interval (5 ms) would leave it waiting for the main
# thread's plotting longer than its stepping takes.
BACKGROUND_SWITCH_INTERVAL = 2e-4

# --- 1. parameters ----------------------------------------------------------------------------------

BEAM_PARAMETERS = (
    Parameter("preset", "parkes", "", "defaults of which SPH case", choices=tuple(PRESETS)),
    Parameter("elements", 100, "", "beam elements (default: 10 per depth H)", low=1),
    Parameter("fibres", 20, "", "fibres (layers) through the depth", low=2),
    Parameter("plastic_shear", True, "", "shear stress in the fibres' yield condition (false: elastic shear)"),
    Parameter("kinematics", "corotational", "", "beam kinematics", choices=("corotational", "linear")),
    Parameter("shear_factor", 1.0, "", "multiplies the shear stiffness (large: the Euler-Bernoulli limit)",
              low=0.0, low_open=True),
    Parameter("rotary_inertia_factor", 1.0, "", "multiplies the lumped rotary inertia rho I l0 / 2",
              low=0.0, low_open=True),
    Parameter("striker_rotary_inertia", 0.0, "kg m^2", "the striker's rotary inertia at the tip node (0: a point "
              "mass, as in Parkes' theory)", low=0.0),
)

# The keys of the SPH cantilever's table that the beam model uses (the rest are SPH only).
SHARED_KEYS = ("rho", "E", "nu", "sigma0", "hardening_modulus", "cowper_symonds_d", "cowper_symonds_q", "L", "H",
               "b", "G", "V0", "plane", "elastic", "t_end", "hinge_rate_threshold", "hinge_root_band", "series",
               "frames")

UNITS = {"time": "s", "tip_deflection": "m", "root_rotation": "rad", "bending_moment": "N m", "shear_force": "N",
         "axial_force": "N", "section_plastic_strain": "", "bending_curvature": "1/m", "section_plastic_work": "J/m",
         "centroid_deflection": "m", "kinetic_energy": "J",
         "elastic_energy": "J", "plastic_work": "J", "external_work": "J", "internal_energy_total": "J",
         "total_energy": "J", "position": "m", "velocity": "m/s", "theta": "rad"}


def shared_parameters(preset: str) -> tuple:
    """The preset's parameters that the beam model uses, with the preset's defaults."""
    return tuple(q for q in PRESETS[preset] if q.name in SHARED_KEYS)


def resolve(p: dict) -> dict:
    """The derive stage: the beam's parameters checked (values given directly, not through
    ``PresetCase.resolve``, too), then the cantilever's derived defaults; ParameterError on bad input."""
    for par in BEAM_PARAMETERS:
        par.parse(p[par.name])
    return analysis_defaults(p)


def default_elements(p: dict) -> int:
    return max(1, int(round(ELEMENTS_PER_DEPTH * p["L"] / p["H"])))


# --- 2. particles: the fibre discretisation ----------------------------------------------------------

def particles(p: dict) -> Setup:
    """The fibres' material (plane strain: E / (1 - nu^2), von Mises yield 2 sigma0 / sqrt 3), the
    shear modulus and the tip node's initial velocity: the striker's momentum G V0 shared with the
    node's own mass."""
    plane_strain = p["plane"] == "strain"
    E = effective_modulus(p)
    factor = 2.0 / math.sqrt(3.0) if plane_strain else 1.0
    if p["elastic"]:
        mat = ElasticMaterial(p["rho"], E, p["nu"])
    else:
        mat = J2Material(p["rho"], E, p["nu"], yield_stress=factor * p["sigma0"],
                         hardening_modulus=factor * p["hardening_modulus"], cowper_symonds_d=p["cowper_symonds_d"],
                         cowper_symonds_q=p["cowper_symonds_q"])
    own = 0.5 * p["rho"] * p["b"] * p["H"] * p["L"] / p["elements"]  # the tip node's own mass, kg
    return Setup(dim=1, spacing=p["L"] / p["elements"], plane=p["plane"],
                 info={"material": mat, "shear_modulus": p["E"] / (2.0 * (1.0 + p["nu"])),
                       "tip_velocity": -p["V0"] * p["G"] / (p["G"] + own)})


# --- 3. scheme ----------------------------------------------------------------------------------------

def scheme(p: dict, setup: Setup) -> Beam:
    """The Beam (Timoshenko elements, fibre sections, the striker's mass G on the tip node)."""
    info = setup.info
    beam = Beam(p["L"], p["b"], p["H"], info["material"], elements=p["elements"], fibres=p["fibres"],
                shear_modulus=info["shear_modulus"], plastic_shear=p["plastic_shear"], kinematics=p["kinematics"],
                tip_mass=p["G"], shear_factor=p["shear_factor"], rotary_inertia_factor=p["rotary_inertia_factor"],
                tip_rotary_inertia=p["striker_rotary_inertia"])
    vz = np.zeros(beam.n_nodes)
    vz[-1] = info["tip_velocity"]
    beam.set_velocities(vz=vz)
    return beam


def build(p: dict) -> Beam:
    """The beam of the case (particles + scheme)."""
    return scheme(p, particles(p))


# --- 4. run ------------------------------------------------------------------------------------------

def sample(beam: Beam, p: dict, root_element: int) -> dict:
    """One row of the time series, the same names (and signs) as the SPH case's probes."""
    x, z = beam.get("x"), beam.get("z")
    e = beam.energies()
    k = root_element
    return {
        "time": beam.time,
        "tip_deflection": -z[-1],
        "root_rotation": -math.atan2(z[k + 1] - z[k], x[k + 1] - x[k]),
        "bending_moment": beam.get("bending_moment"), "shear_force": beam.get("shear_force"),
        "axial_force": beam.get("axial_force"), "section_plastic_strain": beam.get("section_plastic_strain"),
        "bending_curvature": beam.get("curvature"), "section_plastic_work": beam.get("section_plastic_work"),
        "centroid_deflection": -0.5 * (z[1:] + z[:-1]),
        "kinetic_energy": e["kinetic"], "elastic_energy": e["elastic"], "plastic_work": e["plastic_work"],
        "external_work": e["external_work"], "internal_energy_total": e["elastic"] + e["plastic_work"],
        "total_energy": e["total"],
    }


def advance(beam: Beam, p: dict, writer: ResultsWriter | None = None, frames: int = 0,
            max_steps: int | None = None) -> dict:
    """Run the beam to t_end, or for ``max_steps`` time steps (then sampled there); the recorded series
    (numpy arrays), written to ``writer`` when given."""
    root_element = int(np.argmin(np.abs(beam.element_centres - 2.0 * p["H"])))
    n = int(p["series"])
    frame_every = max(1, int(round(n / frames))) if frames else 0
    t_stop = None if max_steps is None else max_steps * beam.stable_dt  # on the fixed step
    record: dict[str, list] = {}
    for k in range(n + 1):
        last = k == n
        if k:
            t = k * p["t_end"] / n
            if t_stop is not None and t >= t_stop:
                t, last = t_stop, True
            beam.advance(t)
        row = sample(beam, p, root_element)
        for key, v in row.items():
            record.setdefault(key, []).append(v)
        if writer is not None:
            writer.append_timeseries(row)
            if frame_every and (k % frame_every == 0 or last):
                pos = np.column_stack([beam.get("x"), beam.get("z")])
                writer.write_frame(beam.time, {"position": pos, "velocity": np.column_stack([beam.get("vx"),
                                                                                           beam.get("vz")]),
                                               "theta": beam.get("theta")})
        if last:
            break
    return {key: np.asarray(v) for key, v in record.items()}


# --- 5. post-process ---------------------------------------------------------------------------------

def figures(p: dict, series: dict, beam: Beam) -> tuple[dict, dict]:
    """The analysis (cantilever_model.analyse, with the residual record of hinge_record under
    "record") and the named result figures of a beam run."""
    a = analyse(series, p, beam.element_centres)
    a["record"] = hinge_record.record(series, p, beam.element_centres)
    out = model_figures(p, a, series)
    out.update(hinge_record.figures(a["record"]))
    out.update(n_steps=beam.step_count, time_step=beam.stable_dt)
    return a, out


def reference(p: dict, striker_rotary_inertia: float = 0.0) -> dict:
    """The beam model of an SPH cantilever run (same parameters; the beam's own at their defaults,
    the striker's rotary inertia the SPH striker's, kg m^2): its analysis and figures, for the
    three-way comparison. Cheap (seconds)."""
    q = {par.name: par.default for par in BEAM_PARAMETERS}
    q.update(p)
    q["striker_rotary_inertia"] = striker_rotary_inertia
    q["elements"] = default_elements(q)
    q = resolve(q)
    beam = build(q)
    series = advance(beam, q)
    a, fig = figures(q, series, beam)
    return {"series": series, "analysis": a, "figures": fig, "centres": beam.element_centres, "params": q}


@contextlib.contextmanager
def reference_in_background(p: dict, striker_rotary_inertia: float = 0.0):
    """``reference`` on a thread of its own while the caller goes on: yields a function that waits
    for it and returns it (or raises its error). The beam's stepping releases the interpreter, so
    the reference takes the core that an SPH run's single-threaded post-processing leaves idle;
    the result is the same as ``reference``'s. Leaving the block waits for the thread."""
    previous = sys.getswitchinterval()
    sys.setswitchinterval(min(previous, BACKGROUND_SWITCH_INTERVAL))
    try:
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="fibre-beam") as pool:
            future = pool.submit(reference, p, striker_rotary_inertia)
            yield future.result
    finally:
        sys.setswitchinterval(previous)
