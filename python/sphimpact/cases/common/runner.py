"""Shared pieces of the SPH cases: the scheme stage (the solver from the parameters, the bodies in it)
and the run loop (results.h5 + XDMF, timing).

Frames (particle fields) go to results.h5 at ``frames`` evenly spaced times; the time series
(energies and the case's probes) at ``series`` evenly spaced times. Frames are flushed as written;
the series are held in memory and written in blocks, and the XDMF rewritten, every
``FLUSH_SECONDS`` of wall time and at the end (also when the run stops on an exception), so a run
that is killed leaves a readable file with every frame and the series up to the last flush; one
that goes unstable (InstabilityError) also gets its last state as a final frame before the error
is passed on.

Checkpoints (``restart.every``): at that interval of steps or wall time the run flushes results.h5
and writes ``checkpoint.h5`` (``sphimpact.checkpoint``) with the solver's state and the loop's own
(the next output time, the samples, frames and rows written, the case's carried probe state). A
run resumed from it (``restart.resume``) cuts results.h5 back to what the checkpoint had written
and continues on the same output times: its particle fields come out bit for bit as an
uninterrupted run's. The checkpoint is removed when the run completes.
"""
from __future__ import annotations

import math
import os
import time as _time
from typing import Callable

import numpy as np

from ... import checkpoint as _checkpoint
from ... import solver as _solver
from ..._core import InstabilityError
from ...results import ResultsWriter
from .base import SOLVER_OPTION_KEYS, Setup

# Longest wall time (s) the recorded time-series rows stay in memory only (see the module docstring).
FLUSH_SECONDS = 10.0
# With checkpoints by wall time, the most steps taken before the clock is looked at again.
CHECKPOINT_CLOCK_STEPS = 1000

FRAME_FIELDS = ("velocity", "density", "pressure", "deviatoric_stress", "internal_energy", "plastic_strain",
                "kind", "body")
# Of a run with a failure criterion: per particle the largest damage of its bonds, its broken bonds
# and the label of its fragment; per frame the table of fragments; in the series the fracture work,
# the broken bonds, the fragments of more than one particle and the debris (single particles).
FRACTURE_FIELDS = ("damage", "broken_bonds")
FRAGMENT_COLUMNS = ("particles", "mass", "momentum", "centre_of_mass", "kinetic_energy")

UNITS = {"position": "m", "velocity": "m/s", "density": "kg/m^3", "pressure": "Pa",
         "deviatoric_stress": "Pa", "internal_energy": "J/kg", "displacement": "m", "time": "s",
         "kinetic_energy": "J/m", "internal_energy_total": "J/m", "viscous_heat": "J/m",
         "external_work": "J/m", "total_energy": "J/m", "plastic_work": "J/m", "elastic_energy": "J/m",
         "artificial_stress_work": "J/m", "hourglass_work": "J/m", "contact_energy": "J/m",
         "plastic_strain": "", "kind": "", "body": "", "damage": "", "broken_bonds": "", "fragment": "",
         "fracture_work": "J/m", "fragment_count": "", "debris_count": "", "broken_bond_count": "",
         "mass": "kg/m", "momentum": "kg/s", "centre_of_mass": "m", "particles": ""}


def units_of(sim: _solver.Simulation) -> dict:
    """UNITS as they hold for ``sim``: an axisymmetric run's extensive quantities are per radian
    (J/rad, kg/rad) where a planar run's are per metre of depth."""
    if getattr(sim, "geometry", "planar") != "axisymmetric":
        return dict(UNITS)
    units = {k: v.replace("/m", "/rad") if v.endswith("/m") else v for k, v in UNITS.items()}
    return {**units, "momentum": "kg m/(s rad)"}


def make_simulation(params: dict, dim: int, spacing: float, plane: str, geometry: str = "planar") -> _solver.Simulation:
    """A Simulation with the case's numerical options."""
    if params.get("threads", 0):
        _solver.set_num_threads(int(params["threads"]))
    opts = {k: params[k] for k in SOLVER_OPTION_KEYS if k in params}
    started = _time.perf_counter()
    if geometry != "planar":
        opts["geometry"] = geometry
    sim = _solver.Simulation(dim=dim, spacing=spacing, plane=plane, **opts)
    sim._setup_started = started  # run_case's wall_seconds counts from here
    return sim


def sph_scheme(p: dict, setup: Setup) -> _solver.Simulation:
    """The scheme stage of an SPH case: the Simulation with the case's numerical options, the
    setup's bodies added in order, then its per-particle fields set."""
    sim = make_simulation(p, dim=setup.dim, spacing=setup.spacing, plane=setup.plane, geometry=setup.geometry)
    for body in setup.bodies:
        sim.add_body(body.name, body.positions, body.material, velocities=body.velocities, kinds=body.kinds)
    for name, values in setup.fields.items():
        sim.set(name, values)
    return sim


class _Stopped(Exception):
    """Raised by run_case's sampling when the case's ``stop`` says the run is done."""


def run_case(sim: _solver.Simulation, case: str, params: dict, out_dir: str, t_end: float,
             probes: dict[str, Callable], quiet: bool, series: int = 1000, units: dict | None = None,
             stop: Callable | None = None, max_steps_per_sample: int | None = None,
             restart: _checkpoint.Restart | None = None, carried=None) -> dict:
    """Run ``sim`` to ``t_end`` writing results; returns the recorded series as numpy arrays plus
    run statistics. ``probes`` maps a time-series name to f(sim) -> a float or a fixed-length 1-D
    array (e.g. a value per beam section); ``units`` names the probes' units. ``stop``: f(sim) ->
    bool, asked after every sample (the probes done); True ends the run there, its state the last
    frame (a case whose outcome is decided before t_end); ``max_steps_per_sample``: at most that
    many steps between samples, the sample then taken short of its time (so that ``stop`` sees a
    collapsing time step within a bounded wall time). ``restart``: checkpoints to write and the one
    to resume from (module docstring); ``carried``: an object whose ``checkpoint_state()`` (JSON-able)
    and ``restore_state(data)`` carry the probes' or ``stop``'s own memory across a restart.

    The statistics (``_stats``; wall times in s, measured with time.perf_counter):
    - ``n_particles``, ``n_steps``: particles, and time steps taken by this run;
    - ``stepping_seconds``: wall time inside the solver's time stepping (``advance_to``) only;
    - ``sampling_seconds``: wall time of the in-run diagnostics and output: probes, energies,
      time-series rows, frames and their writes to results.h5;
    - ``run_loop_seconds``: wall time of the whole run loop, from opening results.h5 to closing it
      (stepping + sampling + the rest of the loop);
    - ``wall_seconds``: wall time from the simulation's set-up (``make_simulation``) to the end of
      the run loop; the case's analysis and figures come after it and are not included;
    - ``particle_steps_per_second``: n_particles * n_steps / run_loop_seconds, the rate of the run
      as a user gets it (output included);
    - ``stepping_particle_steps_per_second``: n_particles * n_steps / stepping_seconds, the
      solver's own rate;
    - ``results``: the path of results.h5.
    """
    loop_start = _time.perf_counter()
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "results.h5")
    checkpoint_path = os.path.join(out_dir, _checkpoint.FILE_NAME)
    frames = int(params.get("frames", 40))
    frame_every = max(1, int(round(series / frames)))
    rows: list[dict] = []
    restart = restart or _checkpoint.Restart()
    resumed = _resume(sim, restart.resume, case, carried) if restart.resume else None
    prior = {}
    if resumed is not None:
        from ...results import read_timeseries
        prior = {k: v[:resumed["rows"]] for k, v in read_timeseries(path).items()} if os.path.isfile(path) else {}
    writer = ResultsWriter(path, dim=sim.dim, parameters=params, units={**units_of(sim), **(units or {})}, case=case,
                           buffer_rows=max(1, series + 2), flush_seconds=FLUSH_SECONDS,
                           xdmf_seconds=FLUSH_SECONDS,
                           resume_at=(resumed["frames"], resumed["rows"]) if resumed else None)
    x0 = sim.get("reference_position")
    count = {"samples": resumed["samples"] if resumed else 0}
    last_frame = {"step": resumed["last_frame_step"] if resumed else None}

    fracturing = sim.fracturing

    def frame(s: _solver.Simulation) -> None:
        pos = s.get("position")
        fields = {"position": pos, "displacement": pos - x0}
        fields.update({f: s.get(f) for f in FRAME_FIELDS})
        tables = None
        if fracturing:
            frag = s.fragments()  # first: before the first step it sets the bonds up (cut pairs show)
            fields.update({f: s.get(f) for f in FRACTURE_FIELDS})
            fields["fragment"] = frag["label"]
            tables = {"fragments": {c: frag[c] for c in FRAGMENT_COLUMNS}}
        writer.write_frame(s.time, fields, tables=tables)
        last_frame["step"] = s.step_count

    def sample(s: _solver.Simulation) -> None:
        e = s.energies()
        row = {"time": s.time, "kinetic_energy": e["kinetic"], "internal_energy_total": e["internal"],
               "viscous_heat": e["viscous_heat"], "external_work": e["external_work"],
               "plastic_work": e["plastic_work"], "elastic_energy": e["elastic"],
               "artificial_stress_work": e["artificial_stress_work"], "hourglass_work": e["hourglass_work"],
               "contact_energy": e["contact"], "total_energy": e["total"]}
        if fracturing:
            sizes = s.fragments()["particles"]
            row.update({"fracture_work": e["fracture_work"], "broken_bond_count": float(s.broken_bond_count),
                        "fragment_count": float(np.count_nonzero(sizes > 1)),
                        "debris_count": float(np.count_nonzero(sizes == 1))})
        for name, f in probes.items():
            value = f(s)
            row[name] = float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)
        writer.append_timeseries(row)
        rows.append(row)
        if count["samples"] % frame_every == 0 or s.time >= t_end:
            frame(s)
        count["samples"] += 1

    # Seconds of the segments before a restart, added to this one's in the statistics.
    before = resumed["seconds"] if resumed else {"stepping": 0.0, "sampling": 0.0, "run_loop": 0.0, "wall": 0.0}
    timing = {"stepping": 0.0, "sampling": 0.0}

    def timed_sample(s: _solver.Simulation) -> None:
        t0 = _time.perf_counter()
        sample(s)
        done = stop is not None and stop(s)
        if done and last_frame["step"] != s.step_count:
            frame(s)
        timing["sampling"] += _time.perf_counter() - t0
        if done:
            raise _Stopped

    origin = resumed["origin"] if resumed else sim.time
    steps0 = resumed["steps0"] if resumed else sim.step_count
    times = _solver.output_times(origin, t_end, t_end / series)
    cursor = {"next": resumed["next_output"] if resumed else 0, "taken": resumed["taken"] if resumed else 0}
    every = restart.every
    last = {"step": sim.step_count, "wall": _time.perf_counter()}

    def checkpoint_due() -> bool:
        if every is None:
            return False
        if every.steps is not None:
            return sim.step_count - last["step"] >= every.steps
        return _time.perf_counter() - last["wall"] >= every.seconds

    def steps_allowed() -> int:  # before the next checkpoint is due, and the output-time budget
        room = 2**62
        if every is not None:
            room = every.steps - (sim.step_count - last["step"]) if every.steps is not None else CHECKPOINT_CLOCK_STEPS
        if max_steps_per_sample is not None:
            room = min(room, max_steps_per_sample - cursor["taken"])
        return max(1, room)

    def write_checkpoint() -> None:
        t0 = _time.perf_counter()
        writer.flush()  # results.h5 holds everything the checkpoint counts
        now = _time.perf_counter()
        run = {"case": case, "params": restart.params or params, "origin": origin, "steps0": steps0, "t_end": t_end,
               "series": series, "next_output": cursor["next"], "taken": cursor["taken"],
               "samples": count["samples"], "last_frame_step": last_frame["step"], "frames": writer.n_frames,
               "rows": writer.n_timeseries_rows, "every": str(every) if every else None,
               "carried": carried.checkpoint_state() if carried is not None else None,
               "seconds": {"stepping": before["stepping"] + timing["stepping"],
                           "sampling": before["sampling"] + timing["sampling"],
                           "run_loop": before["run_loop"] + now - loop_start,
                           "wall": before["wall"] + now - getattr(sim, "_setup_started", loop_start)}}
        sim.save_checkpoint(checkpoint_path, run)
        last["step"], last["wall"] = sim.step_count, _time.perf_counter()
        timing["sampling"] += last["wall"] - t0

    bar = None
    if not quiet:
        from tqdm import tqdm
        bar = tqdm(total=len(times), initial=cursor["next"], unit="output", leave=False)
    try:
        if resumed is None:
            timed_sample(sim)
        while cursor["next"] < len(times):
            t = times[cursor["next"]]
            if not _solver.reached(t, sim.time):
                while True:
                    t0 = _time.perf_counter()
                    try:
                        cursor["taken"] += sim.advance_to(t, steps_allowed())
                    finally:
                        timing["stepping"] += _time.perf_counter() - t0
                    if _solver.reached(t, sim.time) or (max_steps_per_sample is not None
                                                        and cursor["taken"] >= max_steps_per_sample):
                        break
                    if checkpoint_due():
                        write_checkpoint()
                timed_sample(sim)
            cursor["next"] += 1
            cursor["taken"] = 0
            if bar is not None:
                bar.update(1)
            if checkpoint_due() and cursor["next"] < len(times):
                write_checkpoint()
        completed = True
    except _Stopped:
        completed = True
    except InstabilityError:
        if last_frame["step"] != sim.step_count:
            frame(sim)  # the state the solver stopped at, for the diagnosis
        raise
    finally:
        if bar is not None:
            bar.close()
        writer.close()
        end = _time.perf_counter()
    if completed and os.path.isfile(checkpoint_path):
        os.remove(checkpoint_path)  # the run is done: results.h5 holds it
    stepping = before["stepping"] + timing["stepping"]
    n_steps = sim.step_count - steps0
    loop = before["run_loop"] + end - loop_start
    work = sim.n_particles * n_steps
    out = {k: np.asarray([r[k] for r in rows]) for k in (rows[0] if rows else {})}
    if prior:
        out = {k: np.concatenate([prior[k], out[k]]) if k in out else prior[k] for k in prior}
    out["_stats"] = {"n_particles": sim.n_particles, "n_steps": n_steps,
                     "wall_seconds": before["wall"] + end - getattr(sim, "_setup_started", loop_start),
                     "run_loop_seconds": loop, "stepping_seconds": stepping,
                     "sampling_seconds": before["sampling"] + timing["sampling"],
                     "particle_steps_per_second": work / loop if loop > 0 else math.nan,
                     "stepping_particle_steps_per_second": work / stepping if stepping > 0 else math.nan,
                     "results": path}
    return out


def _resume(sim: _solver.Simulation, checkpoint_path: str, case: str, carried) -> dict:
    """The solver continued from the checkpoint; the run loop's state saved with it."""
    run = sim.restore_checkpoint(checkpoint_path)
    if run.get("case") != case:
        raise ValueError(f"checkpoint: {checkpoint_path} is of a run of case {run.get('case')!r}, not {case!r}")
    if carried is not None and run.get("carried") is not None:
        carried.restore_state(run["carried"])
    return run


def energy_error(series: dict) -> float:
    """Largest |E(t) - E(0)| of the conserved total (kinetic + internal - work fed in), relative to
    the largest energy the system held (E(0) for a free vibration; the work fed in when driven)."""
    e = series["total_energy"]
    held = np.max(np.abs(series["kinetic_energy"] + series["internal_energy_total"]))
    scale = max(abs(e[0]), held)
    return float(np.max(np.abs(e - e[0])) / scale) if scale > 0 else math.nan
