"""Shared pieces of the SPH cases: the scheme stage (the solver from the parameters, the bodies in it)
and the run loop (results.h5 + XDMF, timing).

Frames (particle fields) go to results.h5 at ``frames`` evenly spaced times; the time series
(energies and the case's probes) at ``series`` evenly spaced times. Each is flushed as written, so a
run that is killed or goes unstable leaves a readable file with everything up to that point.
"""
from __future__ import annotations

import math
import os
import time as _time
from typing import Callable

import numpy as np

from .. import solver as _solver
from ..results import ResultsWriter
from .base import SOLVER_OPTION_KEYS, Setup, write_summary  # noqa: F401 - write_summary: its old home

FRAME_FIELDS = ("velocity", "density", "pressure", "deviatoric_stress", "internal_energy", "plastic_strain",
                "kind", "body")

UNITS = {"position": "m", "velocity": "m/s", "density": "kg/m^3", "pressure": "Pa",
         "deviatoric_stress": "Pa", "internal_energy": "J/kg", "displacement": "m", "time": "s",
         "kinetic_energy": "J/m", "internal_energy_total": "J/m", "viscous_heat": "J/m",
         "external_work": "J/m", "total_energy": "J/m", "plastic_work": "J/m", "elastic_energy": "J/m",
         "artificial_stress_work": "J/m", "hourglass_work": "J/m", "contact_energy": "J/m",
         "plastic_strain": "", "kind": "", "body": ""}


def make_simulation(params: dict, dim: int, spacing: float, plane: str) -> _solver.Simulation:
    """A Simulation with the case's numerical options."""
    if params.get("threads", 0):
        _solver.set_num_threads(int(params["threads"]))
    opts = {k: params[k] for k in SOLVER_OPTION_KEYS if k in params}
    return _solver.Simulation(dim=dim, spacing=spacing, plane=plane, **opts)


def sph_scheme(p: dict, setup: Setup) -> _solver.Simulation:
    """The scheme stage of an SPH case: the Simulation with the case's numerical options, the
    setup's bodies added in order, then its per-particle fields set."""
    sim = make_simulation(p, dim=setup.dim, spacing=setup.spacing, plane=setup.plane)
    for body in setup.bodies:
        sim.add_body(body.name, body.positions, body.material, velocities=body.velocities, kinds=body.kinds)
    for name, values in setup.fields.items():
        sim.set(name, values)
    return sim


def run_case(sim: _solver.Simulation, case: str, params: dict, out_dir: str, t_end: float,
             probes: dict[str, Callable], quiet: bool, series: int = 1000, units: dict | None = None) -> dict:
    """Run ``sim`` to ``t_end`` writing results; returns the recorded series as numpy arrays plus
    run statistics. ``probes`` maps a time-series name to f(sim) -> a float or a fixed-length 1-D
    array (e.g. a value per beam section); ``units`` names the probes' units."""
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "results.h5")
    frames = int(params.get("frames", 40))
    frame_every = max(1, int(round(series / frames)))
    record: dict[str, list] = {}
    writer = ResultsWriter(path, dim=sim.dim, parameters=params, units={**UNITS, **(units or {})}, case=case)
    x0 = sim.get("reference_position")
    count = {"samples": 0}

    def sample(s: _solver.Simulation) -> None:
        e = s.energies()
        row = {"time": s.time, "kinetic_energy": e["kinetic"], "internal_energy_total": e["internal"],
               "viscous_heat": e["viscous_heat"], "external_work": e["external_work"],
               "plastic_work": e["plastic_work"], "elastic_energy": e["elastic"],
               "artificial_stress_work": e["artificial_stress_work"], "hourglass_work": e["hourglass_work"],
               "contact_energy": e["contact"], "total_energy": e["total"]}
        for name, f in probes.items():
            value = f(s)
            row[name] = float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)
        writer.append_timeseries(row)
        for k, v in row.items():
            record.setdefault(k, []).append(v)
        if count["samples"] % frame_every == 0 or s.time >= t_end:
            pos = s.get("position")
            fields = {"position": pos, "displacement": pos - x0}
            fields.update({f: s.get(f) for f in FRAME_FIELDS})
            writer.write_frame(s.time, fields)
        count["samples"] += 1

    start = _time.perf_counter()
    steps0 = sim.step_count
    try:
        sim.run(t_end, every=t_end / series, callback=sample, progress=not quiet)
    finally:
        wall = _time.perf_counter() - start
        writer.close()
    n_steps = sim.step_count - steps0
    out = {k: np.asarray(v) for k, v in record.items()}
    out["_stats"] = {"n_particles": sim.n_particles, "n_steps": n_steps, "wall_seconds": wall,
                     "particle_steps_per_second": sim.n_particles * n_steps / wall if wall > 0 else math.nan,
                     "results": path}
    return out


def energy_error(series: dict) -> float:
    """Largest |E(t) - E(0)| of the conserved total (kinetic + internal - work fed in), relative to
    the largest energy the system held (E(0) for a free vibration; the work fed in when driven)."""
    e = series["total_energy"]
    held = np.max(np.abs(series["kinetic_energy"] + series["internal_energy_total"]))
    scale = max(abs(e[0]), held)
    return float(np.max(np.abs(e - e[0])) / scale) if scale > 0 else math.nan
