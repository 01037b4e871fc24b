"""Runs that fail loudly (Simulation.cpp's checks): a non-finite field, a particle at an unphysical
speed, a collapsing time step and a neighbour count running away each stop the run with a diagnosis
naming the quantity, the particle (index, id, body), its position and the time; on the CLI with exit
status 3, the frames and time series written before kept readable in results.h5."""
import re

import numpy as np
import pytest

import sphimpact as si
from sphimpact import solver
from sphimpact.cli import main
from sphimpact.results import read_frames, read_timeseries

WHO = r"particle \d+ \(id (\d+), body '[a-z]+'\) at \([-+0-9.e]+, [-+0-9.e]+\) m"
AT = r"simulation unstable at step \d+, t = [0-9.e+-]+ s"


def rubber():
    return si.ElasticMaterial(density=1000.0, youngs_modulus=2e6, poisson_ratio=0.3975)


def block(formulation="total", **options):
    sim = si.Simulation(dim=2, spacing=0.01, formulation=formulation, **options)
    x = si.lattice.rectangle(0, 0.2, 0, 0.1, 0.01)
    sim.add_body("block", x, rubber(), velocities=0.1 * np.random.default_rng(4).standard_normal(x.shape))
    sim.step(20)
    return sim


def with_row(sim, name, row, value):
    """Particle ``row`` (its id; a slice: those) given ``value`` through a writable view, which takes
    what ``set`` refuses (a NaN)."""
    view = sim.view(name, writable=True)
    ids = sim.storage_ids()
    rows = np.argsort(ids)[row]
    view[rows] = value
    del view


def test_a_non_finite_field_is_named_with_its_particle():
    sim = block()
    with_row(sim, "velocity", 37, [np.nan, 0.0])
    with pytest.raises(si.InstabilityError, match=AT + r" \(time-step estimate\): the velocity of " + WHO
                       + " is not finite") as e:
        sim.step(5)
    assert re.search(WHO, str(e.value)).group(1) == "37"


def test_a_particle_at_an_unphysical_speed_is_named():
    sim = block()
    c = sim.get("sound_speed")[12]
    with_row(sim, "velocity", 12, [0.0, 8.0 * c])
    with pytest.raises(si.InstabilityError, match=AT + ": the speed of " + WHO + r" is [0-9.e+]+ m/s, more than "
                       "speed_limit = 5 times its sound speed") as e:
        sim.step(5)
    assert re.search(WHO, str(e.value)).group(1) == "12"


def test_a_collapsing_time_step_names_the_particle_that_sets_it():
    sim = block(speed_limit=1e30)
    with_row(sim, "velocity", 55, [1e12, 0.0])
    with pytest.raises(si.InstabilityError, match=AT + r": the stable time step [0-9.e+-]+ s collapsed below 1e-6 "
                       r"of the first \([0-9.e+-]+ s\), set by the signal speed [0-9.e+]+ m/s of " + WHO) as e:
        sim.step(5)
    assert re.search(WHO, str(e.value)).group(1) == "55"


def test_a_body_collapsing_onto_itself_stops_on_its_neighbour_count():
    sim = block(formulation="updated")
    x = sim.get("position")
    centre = x.mean(axis=0)
    with_row(sim, "position", slice(None), centre + 0.1 * (x - centre))  # ten times closer: 100 x the density
    with pytest.raises(si.InstabilityError, match=AT + r": the SPH neighbour count of " + WHO
                       + r" is \d+, more than 4 times the \d+ of the undeformed lattice"):
        sim.step(1)


def test_a_dense_but_sound_body_is_not_stopped():
    # Compressed by a third in area: a hard impact's density, well within the count's margin.
    sim = block(formulation="updated")
    x = sim.get("position")
    centre = x.mean(axis=0)
    pairs = sim.pair_count
    with_row(sim, "position", slice(None), centre + 0.8 * (x - centre))
    sim.step(1)
    assert sim.step_count == 21 and sim.rebuild_count >= 2  # the list was built again on the dense body
    # Denser than the lattice, every neighbour count of it within the 4 x margin, the state sound.
    assert 1.3 < sim.pair_count / pairs < 4.0
    assert np.isfinite(sim.get("velocity")).all() and np.isfinite(sim.get("pressure")).all()
    assert np.isfinite(sim.energies()["total"])


# --- the CLI: exit 3, one line, results.h5 readable with what was written before -------------------------

KINDS = {
    "non-finite": (("velocity", 7, [np.nan, 0.0]), [], r"the velocity of " + WHO + " is not finite"),
    "speed": (("velocity", 7, [0.0, 1e5]), [], r"the speed of " + WHO),
    "time step": (("velocity", 7, [1e13, 0.0]), ["speed_limit=1e30"], r"the stable time step .* collapsed .* of " + WHO),
    "neighbours": (("position", "collapse", None), ["formulation=updated", "gradient_order=1"], r"SPH neighbour count of " + WHO),
}


@pytest.mark.parametrize("kind", KINDS)
def test_each_instability_exits_3_and_keeps_results(kind, tmp_path, monkeypatch, capsys):
    (field, row, value), sets, message = KINDS[kind]
    t_end = 0.05
    original = solver.Simulation.advance_to
    done = {"injected": False}

    def advance_to(self, t, max_steps=2**62):  # the state spoilt once, half way through the run
        if not done["injected"] and self.time >= 0.5 * t_end:
            done["injected"] = True
            if row == "collapse":
                x = self.get("position")
                self.set("position", x.mean(axis=0) + 0.1 * (x - x.mean(axis=0)))
            else:
                with_row(self, field, row, value)
        return original(self, t, max_steps)

    monkeypatch.setattr(solver.Simulation, "advance_to", advance_to)
    out = tmp_path / "run"
    args = ["run", "oscillating-plate", "--set", f"t_end={t_end}", "--set", "frames=10", "--out", str(out), "--quiet"]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(AT + ".*" + message, err[0]), err
    frames = read_frames(str(out / "results.h5"))
    series = read_timeseries(str(out / "results.h5"))
    assert len(frames) >= 5 and frames[0][0] == 0.0  # the frames before it, and its last state
    assert 0.45 * t_end <= series["time"][-1] <= 0.55 * t_end and np.isfinite(series["total_energy"]).all()
