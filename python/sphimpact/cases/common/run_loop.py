"""The run loop of an SPH case (``runner.run_case`` makes one): a ``RunLoop`` steps the solver from
output time to output time, and hands each sample to its ``Recorder``, each checkpoint to its
``Checkpointer`` and each question "is the run done?" to its ``StopRule``.

Frames (particle fields) go to results.h5 at ``frames`` evenly spaced times; the time series
(energies and the case's probes) at ``series`` evenly spaced times. Frames are flushed as written;
the series are held in memory and written in blocks with each frame, every ``FLUSH_SECONDS`` of
wall time and at the end (also when the run stops on an exception), and the XDMF rewritten every
``FLUSH_SECONDS`` and at the end, so a run that is killed (on ranks: rank 0, stopped by another
rank's failure) leaves a readable file with every frame and the series up to the last frame; one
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
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ... import checkpoint as _checkpoint
from ... import distributed as _distributed
from ... import solver as _solver
from ..._core import InstabilityError
from ...progress import progress_bar
from ...results import ResultsWriter, read_timeseries

# Longest wall time (s) the recorded time-series rows stay in memory only (see the module docstring).
FLUSH_SECONDS = 10.0
# With checkpoints by wall time, the most steps taken before the clock is looked at again.
CHECKPOINT_CLOCK_STEPS = 1000
# No limit on the steps of one call to the solver.
UNLIMITED = 2**62

FRAME_FIELDS = ("velocity", "density", "pressure", "deviatoric_stress", "internal_energy", "plastic_strain",
                "kind", "body")
# Of a run with a failure criterion: per particle the largest damage of its bonds, its broken bonds,
# whether it failed (no stress, contact only) and the label of its fragment; per frame the table of fragments; in the series the fracture work,
# the broken bonds, the fragments of more than one particle and the debris (single particles).
FRACTURE_FIELDS = ("damage", "broken_bonds", "failed")
FRAGMENT_COLUMNS = ("particles", "mass", "momentum", "centre_of_mass", "kinetic_energy")


class _Stopped(Exception):
    """Raised by RunLoop.sample when the stop rule says the run is done."""


@dataclass
class StopRule:
    """When a stretch of stepping ends short of its output time and when the run ends.

    ``stop``: f(sim) -> bool, asked after every sample (the probes done); True ends the run there,
    its state the last frame (a case whose outcome is decided before t_end). ``max_steps_per_sample``:
    at most that many steps between samples, the sample then taken short of its time (so that
    ``stop`` sees a collapsing time step within a bounded wall time). ``max_steps``: the run ends
    after that many time steps in all, sampled there (a quick look at a set-up); None: no limit."""
    stop: Callable | None = None
    max_steps_per_sample: int | None = None
    max_steps: int | None = None

    def steps_left(self, steps_taken: int) -> int:
        return UNLIMITED if self.max_steps is None else self.max_steps - steps_taken

    def room(self, taken_since_sample: int, steps_taken: int) -> int:
        """Steps the next call to the solver may take."""
        room = self.steps_left(steps_taken)
        if self.max_steps_per_sample is not None:
            room = min(room, self.max_steps_per_sample - taken_since_sample)
        return room

    def sample_now(self, taken_since_sample: int, steps_taken: int) -> bool:
        """A sample is due before its output time: the budget between samples or the run's steps spent."""
        return ((self.max_steps_per_sample is not None and taken_since_sample >= self.max_steps_per_sample)
                or self.steps_left(steps_taken) <= 0)

    def done(self, sim, steps_taken: int) -> bool:
        # The case's rule first and always: it may keep state of its own between samples (a checkpoint
        # carries it), never the solver's.
        decided = self.stop is not None and self.stop(sim)
        return decided or self.steps_left(steps_taken) <= 0


class Recorder:
    """What the run writes and keeps: at every sample a time-series row (the energies, with a failure
    criterion the fracture counts, the probes), every ``frame_every`` samples and at ``t_end`` a frame
    (FRAME_FIELDS, the displacement; FRACTURE_FIELDS, the fragments)."""

    def __init__(self, sim, writer: ResultsWriter, probes: dict[str, Callable], frame_every: int, t_end: float,
                 samples: int = 0, last_frame_step: int | None = None):
        self.writer, self.probes, self.frame_every, self.t_end = writer, probes, frame_every, t_end
        self.x0 = sim.get("reference_position")
        self.fracturing = sim.fracturing
        options = sim.options
        self.friction = options.contact_friction_static > 0.0
        self.gravity = any(getattr(options, f"gravity_{a}") != 0.0 for a in "xyz")
        self.planes = len(sim.wall_reactions()) > 0
        self.moving_walls = bool(np.any(sim.wall_velocities() != 0.0)) if self.planes else False
        self.rows: list[dict] = []
        self.samples = samples                  # samples taken, earlier segments of a resumed run included
        self.last_frame_step = last_frame_step  # the step count of the last frame written

    def frame(self, sim) -> None:
        pos = sim.get("position")
        fields = {"position": pos, "displacement": pos - self.x0}
        fields.update({f: sim.get(f) for f in FRAME_FIELDS})
        tables = None
        if self.fracturing:
            frag = sim.fragments()  # first: before the first step it sets the bonds up (cut pairs show)
            fields.update({f: sim.get(f) for f in FRACTURE_FIELDS})
            fields["fragment"] = frag["label"]
            tables = {"fragments": {c: frag[c] for c in FRAGMENT_COLUMNS}}
        self.writer.write_frame(sim.time, fields, tables=tables)
        self.writer.write_rows()  # the series up to this frame survive a kill
        self.last_frame_step = sim.step_count

    def frame_if_new(self, sim) -> None:
        """The current state as a frame unless it is the last one written (the end of a run)."""
        if self.last_frame_step != sim.step_count:
            self.frame(sim)

    def sample(self, sim) -> None:
        e = sim.energies()
        row = {"time": sim.time, "kinetic_energy": e["kinetic"], "internal_energy_total": e["internal"],
               "viscous_heat": e["viscous_heat"], "external_work": e["external_work"],
               "plastic_work": e["plastic_work"], "elastic_energy": e["elastic"],
               "artificial_stress_work": e["artificial_stress_work"], "hourglass_work": e["hourglass_work"],
               "contact_energy": e["contact"], "total_energy": e["total"]}
        if self.friction:
            row["friction_work"] = e["friction_work"]
        if self.gravity:
            row["gravity_work"] = e["gravity_work"]
        if self.moving_walls:
            row["wall_work"] = e["wall_work"]
        if self.planes:
            row["wall_reaction"] = np.asarray(sim.wall_reactions(), dtype=float).ravel()  # plane by plane, x y [z]
        if self.fracturing:
            sizes = sim.fragments()["particles"]
            row.update({"fracture_work": e["fracture_work"], "broken_bond_count": float(sim.broken_bond_count),
                        "fragment_count": float(np.count_nonzero(sizes > 1)),
                        "debris_count": float(np.count_nonzero(sizes == 1))})
        for name, f in self.probes.items():
            value = f(sim)
            row[name] = float(value) if np.ndim(value) == 0 else np.asarray(value, dtype=float)
        self.writer.append_timeseries(row)
        self.rows.append(row)
        if self.samples % self.frame_every == 0 or sim.time >= self.t_end:
            self.frame(sim)
        self.samples += 1

    def series(self, prior: dict) -> dict:
        """The recorded series as numpy arrays, after ``prior`` (the rows of earlier segments)."""
        out = {k: np.asarray([r[k] for r in self.rows]) for k in (self.rows[0] if self.rows else {})}
        if prior:
            out = {k: np.concatenate([prior[k], out[k]]) if k in out else prior[k] for k in prior}
        return out


class Checkpointer:
    """checkpoint.h5 at ``every`` (a ``checkpoint.Interval`` of steps or wall time; None: never)."""

    def __init__(self, path: str, every, sim):
        self.path, self.every = path, every
        self.last_step, self.last_wall = sim.step_count, _time.perf_counter()

    def due(self, sim) -> bool:
        if self.every is None:
            return False
        if self.every.steps is not None:
            return sim.step_count - self.last_step >= self.every.steps
        due = _time.perf_counter() - self.last_wall >= self.every.seconds
        comm = _distributed.active()
        return comm.bcast(due, root=0) if comm is not None and sim.distributed else due  # rank 0's clock decides

    def room(self, sim) -> int:
        """Steps before the next checkpoint is due (by wall time: before the clock is read again)."""
        if self.every is None:
            return UNLIMITED
        if self.every.steps is not None:
            return self.every.steps - (sim.step_count - self.last_step)
        return CHECKPOINT_CLOCK_STEPS

    def save(self, sim, run: dict) -> None:
        sim.save_checkpoint(self.path, run)
        self.last_step, self.last_wall = sim.step_count, _time.perf_counter()

    def remove(self) -> None:
        if os.path.isfile(self.path):
            os.remove(self.path)


class RunLoop:
    """One run of ``sim`` to ``t_end`` writing ``out.out_dir``/results.h5 (``runner.run_case``
    documents the arguments). ``run()`` returns the recorded series and the run statistics."""

    def __init__(self, sim, out, params: dict, t_end: float, probes: dict[str, Callable], *, series: int = 1000,
                 units: dict, stop: Callable | None = None, max_steps_per_sample: int | None = None, carried=None):
        self.loop_start = _time.perf_counter()
        self.sim, self.case, self.params, self.t_end, self.n_series = sim, out.case, params, t_end, series
        self.quiet, self.carried = out.quiet, carried
        self.started = out.started if out.started is not None else self.loop_start
        self.rule = StopRule(stop, max_steps_per_sample, out.max_steps)
        self.restart = out.restart or _checkpoint.Restart()
        os.makedirs(out.out_dir, exist_ok=True)
        self.path = os.path.join(out.out_dir, "results.h5")
        resumed = self._resume() if self.restart.resume else None
        self.resumed = resumed is not None
        self.prior = {}
        if resumed is not None and os.path.isfile(self.path):
            self.prior = {k: v[:resumed["rows"]] for k, v in read_timeseries(self.path).items()}
        writer = ResultsWriter(self.path, dim=sim.dim, parameters=params, units=units, case=self.case,
                               buffer_rows=max(1, series + 2), flush_seconds=FLUSH_SECONDS,
                               xdmf_seconds=FLUSH_SECONDS,
                               resume_at=(resumed["frames"], resumed["rows"]) if resumed else None)
        surfaces = {} if resumed else {**getattr(out, "surfaces", {}), **sim.wall_surfaces()}
        for name, (vertices, cells) in surfaces.items():
            writer.add_surface(name, vertices, cells)   # a resumed file has them already
        frame_every = max(1, int(round(series / int(params.get("frames", 40)))))
        self.recorder = Recorder(sim, writer, probes, frame_every, t_end,
                                 samples=resumed["samples"] if resumed else 0,
                                 last_frame_step=resumed["last_frame_step"] if resumed else None)
        self.checkpointer = Checkpointer(os.path.join(out.out_dir, _checkpoint.FILE_NAME), self.restart.every, sim)
        # Seconds of the segments before a restart, added to this one's in the statistics.
        self.before = resumed["seconds"] if resumed else {"stepping": 0.0, "sampling": 0.0, "run_loop": 0.0,
                                                          "wall": 0.0}
        self.stepping = self.sampling = 0.0
        self.origin = resumed["origin"] if resumed else sim.time
        self.steps0 = resumed["steps0"] if resumed else sim.step_count
        self.times = _solver.output_times(self.origin, t_end, t_end / series)
        self.next = resumed["next_output"] if resumed else 0   # the index of the next output time
        self.taken = resumed["taken"] if resumed else 0        # steps since the last sample

    def _resume(self) -> dict:
        """The solver continued from the checkpoint; the run loop's state saved with it."""
        path = self.restart.resume
        run = self.sim.restore_checkpoint(path)
        if run.get("case") != self.case:
            raise ValueError(f"checkpoint: {path} is of a run of case {run.get('case')!r}, not {self.case!r}")
        if self.carried is not None and run.get("carried") is not None:
            self.carried.restore_state(run["carried"])
        return run

    def steps_taken(self) -> int:
        return self.sim.step_count - self.steps0

    def run(self) -> dict:
        sim = self.sim
        bar = None
        if not self.quiet:
            bar = progress_bar(len(self.times), initial=self.next, unit="output", desc=self.case, leave=False)
        try:
            if not self.resumed:
                self.sample()
            while self.next < len(self.times):
                t = self.times[self.next]
                if not _solver.reached(t, sim.time):
                    self.step_to(t)
                    self.sample()
                self.next += 1
                self.taken = 0
                if bar is not None:
                    bar.update(1)
                if self.checkpointer.due(sim) and self.next < len(self.times):
                    self.write_checkpoint()
        except _Stopped:
            pass
        except InstabilityError:
            if not sim.distributed:  # (on ranks the others' particles are not here to write)
                self.recorder.frame_if_new(sim)  # the state the solver stopped at, for the diagnosis
            raise
        finally:
            if bar is not None:
                bar.close()
            self.recorder.writer.close()
            end = _time.perf_counter()
        self.checkpointer.remove()  # the run is done: results.h5 holds it
        return self.result(end)

    def step_to(self, t: float) -> None:
        """Step towards output time t: in calls the checkpoints and the stop rule allow, a
        checkpoint written between them when due; short of t when the stop rule asks for a sample."""
        sim = self.sim
        while True:
            t0 = _time.perf_counter()
            try:
                room = min(self.checkpointer.room(sim), self.rule.room(self.taken, self.steps_taken()))
                self.taken += sim.advance_to(t, max(1, room))
            finally:
                self.stepping += _time.perf_counter() - t0
            if _solver.reached(t, sim.time) or self.rule.sample_now(self.taken, self.steps_taken()):
                break
            if self.checkpointer.due(sim):
                self.write_checkpoint()

    def sample(self) -> None:
        """Record a sample; end the run (_Stopped) if the stop rule says so, its state the last frame."""
        t0 = _time.perf_counter()
        self.sim.gather()  # on ranks: every rank's copy of the state complete (nothing in a serial run)
        self.recorder.sample(self.sim)
        done = self.rule.done(self.sim, self.steps_taken())
        if done:
            self.recorder.frame_if_new(self.sim)
        self.sampling += _time.perf_counter() - t0
        if done:
            raise _Stopped

    def write_checkpoint(self) -> None:
        t0 = _time.perf_counter()
        writer = self.recorder.writer
        writer.flush()  # results.h5 holds everything the checkpoint counts
        now = _time.perf_counter()
        every = self.restart.every
        run = {"case": self.case, "params": self.restart.params or self.params, "origin": self.origin,
               "steps0": self.steps0, "t_end": self.t_end, "series": self.n_series, "next_output": self.next,
               "taken": self.taken, "samples": self.recorder.samples,
               "last_frame_step": self.recorder.last_frame_step, "frames": writer.n_frames,
               "rows": writer.n_timeseries_rows, "every": str(every) if every else None,
               "carried": self.carried.checkpoint_state() if self.carried is not None else None,
               "seconds": {"stepping": self.before["stepping"] + self.stepping,
                           "sampling": self.before["sampling"] + self.sampling,
                           "run_loop": self.before["run_loop"] + now - self.loop_start,
                           "wall": self.before["wall"] + now - self.started}}
        self.checkpointer.save(self.sim, run)
        self.sampling += self.checkpointer.last_wall - t0

    def result(self, end: float) -> dict:
        """The series (earlier segments' first) and ``_stats`` (runner.run_case)."""
        sim = self.sim
        stepping = self.before["stepping"] + self.stepping
        n_steps = self.steps_taken()
        loop = self.before["run_loop"] + end - self.loop_start
        work = sim.n_particles * n_steps
        out = self.recorder.series(self.prior)
        out["_stats"] = {"n_particles": sim.n_particles, "n_steps": n_steps,
                         "wall_seconds": self.before["wall"] + end - self.started,
                         "run_loop_seconds": loop, "stepping_seconds": stepping,
                         "sampling_seconds": self.before["sampling"] + self.sampling,
                         "particle_steps_per_second": work / loop if loop > 0 else math.nan,
                         "stepping_particle_steps_per_second": work / stepping if stepping > 0 else math.nan,
                         "results": self.path}
        return out
