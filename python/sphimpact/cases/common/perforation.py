"""A projectile through a clamped plate, shared by ``plate-perforation`` (plane strain) and
``borvik-plate`` (axisymmetric): the run's parameters, the clamp's depth, the probes (the plate's
pieces over its intact bonds, the projectile's motion) and the end-of-run rule (``PerforationProbes``;
plate_perforation.py describes them; they only read the state: runaway plate particles fail inside the
step, by the material's ``erosion_sound_speed_ratio``), the run, the summary's
figures and the final-state figure. Masses and energies of a run are per metre of depth (plane
strain) or per radian (axisymmetric); ``summary`` gives the case's values (``whole``).
"""
from __future__ import annotations

import math
import os

import numpy as np

from ... import fracture as fr
from ...kernels import kernel as _kernel
from . import fracture_plots
from .base import Output, Parameter, Setup
from .runner import energy_error, extensive_unit, run_case

# Default end time in plate thicknesses of travel at the impact velocity (see the module docstring).
T_END_THICKNESSES = 15.0
# Once perforated, the run goes on for this many plate thicknesses of travel at the impact velocity
# (the plug cleared and the residual velocity settled) before it ends.
AFTER_THICKNESSES = 1.0
# A time step below this share of the first ends the run (flagged ``time_step_collapsed``): a
# particle torn loose may keep a frozen, extreme deformation gradient whose sound speed would stall
# the run for no physics (see docs/validation.md, Plate perforation).
DT_COLLAPSE = 0.01
# Steps allowed between two samples, in multiples of their count at the first time step.
STEP_BUDGET = 20.0
_POS = dict(low=0.0, low_open=True)


def run_parameters() -> tuple:
    """The plug's bond-stretch limit, the spacing and the run's length and sampling."""
    return (
        Parameter("stretch_limit", 3.0, "", "for the plug, a bond longer than this times its reference length "
                  "counts as broken", low=1.0, low_open=True),
        Parameter("dx", 0.001, "m", "particle spacing", **_POS),
        Parameter("t_end", 0.0, "s", f"longest end time (0: {T_END_THICKNESSES:g} h / v_impact); the run ends once "
                  "the outcome is decided", low=0.0),
        Parameter("series", 600, "", "time-series samples over the run", low=10),
    )


def clamp_depth(p: dict) -> int:
    """Columns of fixed particles at each end: a kernel support, plus one spacing."""
    support = _kernel(p["kernel"], 2).support * p["h_factor"] * p["dx"]
    return int(math.ceil(support / p["dx"] - 1e-9)) + 1


class PerforationProbes:
    """The plate's pieces and the projectile's motion of one state, computed once per sample."""

    def __init__(self, sim, p: dict, info: dict):
        self.sim, self.plate, self.projectile = sim, info["plate"], info["projectile"]
        self.clamp, self.nose = info["clamp"], info["nose"]
        # The line of flight (a unit vector): -y unless the case gives its own (an oblique impact).
        self.direction = info.get("direction")
        self.rear = -p["plate_thickness"]
        # The plate's mass under the projectile's face, in the run's mass unit (per metre of depth or
        # per radian).
        self.plug_threshold = p["plug_fraction"] * info["nominal_plug_mass"]
        self.stretch_limit = p["stretch_limit"]
        self.after = AFTER_THICKNESSES * p["plate_thickness"] / p["v_impact"]
        self.through_since = None
        self.plug_at_through = 0.0  # the plug as it first cleared the rear face (run's mass unit)
        self.first_dt = None
        self.collapsed = False
        self._key = None
        self._values = {}

    def checkpoint_state(self) -> dict:
        """What ``decided`` remembers between samples, for a checkpoint."""
        return {"through_since": self.through_since, "plug_at_through": self.plug_at_through,
                "first_dt": self.first_dt, "collapsed": self.collapsed}

    def restore_state(self, state: dict) -> None:
        self.through_since, self.first_dt = state["through_since"], state["first_dt"]
        self.plug_at_through = state["plug_at_through"]
        self.collapsed = state["collapsed"]
        self._key = None

    def pieces(self) -> dict:
        """The pieces of the plate over its intact bonds, a bond stretched beyond ``stretch_limit``
        times its reference length counted as broken: labels, ids, masses, particle counts, which are
        detached (holding no clamped particle) and which are counted for the plug (detached, more
        than one particle and, together, of at least the plug threshold)."""
        sim = self.sim
        bonds = sim.bonds()
        ids = sim.get("id")
        row_of = np.empty(int(ids.max()) + 1, dtype=np.int64)
        row_of[ids] = np.arange(len(ids))
        a, b = row_of[bonds["id_a"]], row_of[bonds["id_b"]]
        n = self.plate.stop - self.plate.start
        inside = (a >= self.plate.start) & (a < self.plate.stop) & (b >= self.plate.start) & (b < self.plate.stop)
        a, b, damage = a[inside] - self.plate.start, b[inside] - self.plate.start, bonds["damage"][inside].copy()
        x, X = sim.get("position")[self.plate], sim.get("reference_position")[self.plate]
        length = np.linalg.norm(x[a] - x[b], axis=1)
        damage[length > self.stretch_limit * np.linalg.norm(X[a] - X[b], axis=1)] = 1.0
        labels = np.asarray(fr.fragment_labels(n, a, b, damage))
        ids = np.unique(labels)
        piece = np.searchsorted(ids, labels)
        mass = np.bincount(piece, weights=sim.get("mass")[self.plate], minlength=len(ids))
        count = np.bincount(piece, minlength=len(ids))
        detached = ~np.isin(ids, labels[self.clamp])
        plug = detached & (count > 1)
        if mass[plug].sum() < self.plug_threshold:
            plug[:] = False
        return {"label": labels, "ids": ids, "mass": mass, "particles": count, "detached": detached, "plug": plug}

    def compute(self) -> dict:
        sim = self.sim
        key = (sim.step_count, sim.time)
        if key != self._key:
            m = sim.inertia()[self.projectile]
            if self.direction is None:
                velocity = -float((m * sim.get("velocity")[self.projectile, 1]).sum() / m.sum())
            else:
                velocity = float((m * (sim.get("velocity")[self.projectile] @ self.direction)).sum() / m.sum())
            nose = float(sim.get("position")[self.nose, 1].mean())
            # The pieces only once the nose is past the rear face: before, the run is not through.
            plug_mass = 0.0
            if nose < self.rear:
                pc = self.pieces()
                plug_mass = float(pc["mass"][pc["plug"]].sum())
            through = plug_mass > 0.0 and nose < self.rear and velocity > 0.0
            if through and self.through_since is None:
                self.through_since, self.plug_at_through = sim.time, plug_mass
            self._values = {"projectile_velocity": velocity, "nose_position": nose, "plug_mass": plug_mass,
                            "through": float(through)}
            self._key = key
        return self._values

    def probes(self) -> dict:
        return {name: (lambda s, n=name: self.compute()[n]) for name in PROBES}

    def decided(self, sim) -> bool:
        """The run can end: the projectile is stopped (it no longer moves forward and no plug is
        out), or it has been through for ``after``, or the time step has collapsed (DT_COLLAPSE)."""
        v = self.compute()
        if sim.step_count > 0:
            # The stable step, not the last one: that is shortened to land on the sample's time.
            dt = sim.stable_dt()
            self.first_dt = self.first_dt or dt
            if dt < DT_COLLAPSE * self.first_dt:
                self.collapsed = True
                return True
        if v["projectile_velocity"] <= 0.0 and v["plug_mass"] == 0.0:
            return True
        return self.through_since is not None and sim.time >= self.through_since + self.after


# The time series of the probes (units: ``units``).
PROBES = ("projectile_velocity", "nose_position", "plug_mass", "through")


def units(setup: Setup) -> dict:
    """The probes' units (projectile_velocity: the mass-weighted mean along the line of flight, -y
    or the case's ``direction``; nose_position: the nose particles' mean y); plug_mass in the run's mass unit (kg/m or kg/rad). The series' plug_mass is
    0 until the nose has passed the rear face (the pieces are sought from then)."""
    return {"projectile_velocity": "m/s", "nose_position": "m",
            "plug_mass": extensive_unit("kg", setup.dim, setup.geometry), "through": ""}


def simulate(p: dict, sim, setup: Setup, out: Output) -> dict:
    """Run until decided (PerforationProbes.decided) or t_end, recording the projectile's velocity
    and nose, and the plug."""
    probes = setup.info["probes"] = PerforationProbes(sim, p, setup.info)
    # A step budget between samples well above their normal count, so that a collapsing time step
    # reaches ``decided`` within a bounded wall time.
    budget = int(math.ceil(STEP_BUDGET * p["t_end"] / p["series"] / sim.stable_dt())) + 10
    return run_case(sim, out, p, p["t_end"], probes.probes(), series=p["series"],
                    units=units(setup), stop=probes.decided, max_steps_per_sample=budget,
                    carried=probes)


def summary(p: dict, sim, setup: Setup, series: dict, projectile_mass: float, whole: float = 1.0) -> dict:
    """The summary's figures (plate_perforation.py): masses and energies of the run times ``whole``
    (1, or 2 pi for the whole body of an axisymmetric run); ``projectile_mass`` in the case's unit
    (the shape's volume x density), beside it ``projectile_particle_mass``, its particles' sum. The
    plug is taken as it cleared the rear face, which the run's end time does not move; by the end
    single particles may have come off it as debris (``final_plug_mass``)."""
    probes = setup.info["probes"]
    final = probes.compute()
    pieces = probes.pieces()
    through = series["through"] > 0.0
    e = sim.energies()
    return {
        "perforated": bool(final["through"]),
        "residual_velocity": final["projectile_velocity"],
        "plug_mass": probes.plug_at_through * whole if final["through"] else 0.0,
        "final_plug_mass": float(pieces["mass"][pieces["plug"]].sum()) * whole,
        "perforation_time": float(series["time"][np.argmax(through)]) if through.any() else None,
        "nose_position": final["nose_position"],
        "energy_error": energy_error(series),
        "fracture_work": float(e["fracture_work"]) * whole,
        "plastic_work": float(e["plastic_work"]) * whole,
        "input_energy": 0.5 * projectile_mass * p["v_impact"] ** 2,
        "projectile_mass": projectile_mass,
        "projectile_particle_mass": float(sim.get("mass")[setup.info["projectile"]].sum()) * whole,
        "broken_bond_count": int(sim.broken_bond_count),
        "t_end": p["t_end"],
        "end_time": float(sim.time),
        "time_step_collapsed": probes.collapsed,
        "failed_particles": int(np.count_nonzero(sim.get("failed")[setup.info["plate"]])),
    }


def plug_labels(pieces: dict, whole: float = 1.0, unit: str = "kg/m") -> list[str]:
    """The legend of each plug piece (at most four), its mass times ``whole`` in ``unit``: the summary's
    plug mass and unit (kg/m in plane strain, kg for the whole body of revolution)."""
    return [f"plug, {pieces['mass'][i] * whole:.3g} {unit}" for i in np.nonzero(pieces["plug"])[0][:4]]


def figures(p: dict, out_dir: str, setup: Setup, results: dict, x_range: tuple, whole: float = 1.0,
            mass_unit: str = "kg/m", axes: tuple = ("x", "y"), depth: float | None = None) -> None:
    """The perforation cases' figures in ``out_dir``: damage_map.png (four frames, the particles with x
    in ``x_range`` (m) and y from 2.5 D under the plate to D above it) and final_state.png; ``whole``,
    ``mass_unit``, ``axes`` and ``depth`` as final_state_figure's."""
    path = os.path.join(out_dir, "results.h5")
    h, D = p["plate_thickness"], p["projectile_diameter"]
    window = (x_range, (-h - 2.5 * D, 1.0 * D))
    fracture_plots.damage_map(path, os.path.join(out_dir, "damage_map.png"), panels=4, window=window, axes=axes,
                              depth=depth)
    final_state_figure(path, os.path.join(out_dir, "final_state.png"), setup, setup.info["probes"].pieces(), results,
                       whole=whole, mass_unit=mass_unit, axes=axes, depth=depth)


def final_state_figure(results_path: str, out_path: str, setup: Setup, pieces: dict, results: dict,
                       whole: float = 1.0, mass_unit: str = "kg/m", axes: tuple = ("x", "y"),
                       depth: float | None = None) -> str:
    """final_state.png: the last frame, the plate's part held by the clamps grey, the plug's pieces in
    colours (legend: ``plug_labels``), other detached chips and debris black, the projectile blue;
    positions in mm along ``axes`` (r, z for a body of revolution); ``depth`` (m, 3D): the slice
    |z| <= depth."""
    plate, projectile = setup.info["plate"], setup.info["projectile"]
    piece = np.searchsorted(pieces["ids"], pieces["label"])
    rows = np.arange(plate.start, plate.stop)
    groups = [(np.arange(projectile.start, projectile.stop), "C0", "projectile"),
              (rows[~pieces["detached"][piece]], "0.6", "held by the clamps")]
    labels = plug_labels(pieces, whole, mass_unit)
    for k, i in enumerate(np.nonzero(pieces["plug"])[0]):
        groups.append((rows[piece == i], f"C{k + 1}", labels[k] if k < len(labels) else None))
    loose = pieces["detached"] & ~pieces["plug"]
    groups.append((rows[loose[piece]], "k", "chips and debris"))
    state = (f"perforated, residual velocity {results['residual_velocity']:.0f} m/s" if results["perforated"]
             else f"not perforated, projectile at {results['residual_velocity']:.0f} m/s")
    return fracture_plots.final_state_figure(results_path, out_path, groups, title=state, axes=axes, depth=depth)
