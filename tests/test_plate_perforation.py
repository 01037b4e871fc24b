"""The plate-perforation case: its parameters and set-up, and two coarse runs either side of the
ballistic limit (outcome, residual velocity, plug, energy balance)."""
import json

import h5py

import numpy as np
import pytest

from sphimpact.cases import ParameterError, get_case, plate_perforation as pp
from sphimpact.cases.common import perforation

CASE = get_case("plate-perforation")

# A coarse plate (6 particles through the thickness) over a short span: a few seconds a run.
COARSE = {"dx": "0.002", "span": "0.06"}


def derived(**over):
    return CASE.derive(CASE.resolve(over))


def test_defaults_derive_the_projectile_mass_and_end_time():
    # The constants themselves: test_cases.PUBLISHED.
    p = derived()
    assert (p["formulation"], p["gradient_order"], p["hourglass_alpha"]) == ("total", 1, 0.1)
    assert pp.projectile_mass(p) == pytest.approx(7850 * 0.08 * 0.02)             # kg per metre of depth
    assert p["t_end"] == pytest.approx(perforation.T_END_THICKNESSES * 0.012 / p["v_impact"])
    assert derived(t_end=1e-4)["t_end"] == 1e-4


@pytest.mark.parametrize("over,match", [
    ({"v_impact": "-1"}, "v_impact: must be > 0"),
    ({"jc_d2": "x"}, "jc_d2: expected float"),
    ({"plug_fraction": "0"}, "plug_fraction: must be in"),
    ({"formulation": "updated"}, "formulation: pair damage needs formulation=total"),
    ({"gradient_order": "2"}, "formulation: pair damage needs"),
    ({"plate_thickness": "0.0125"}, "plate_thickness: must be a whole number"),
    ({"projectile_diameter": "0.2"}, "projectile_diameter: must be below span"),
])
def test_bad_input_is_one_line_naming_the_parameter(over, match):
    with pytest.raises(ParameterError, match=match) as err:
        derived(**over)
    assert "\n" not in str(err.value)


def test_set_up_clamps_both_ends_and_the_projectile_touches_the_plate():
    p = derived(**COARSE)
    setup = pp.particles(p)
    sim = pp.sph_scheme(p, setup)
    assert sim.fracturing
    plate, proj = setup.info["plate"], setup.info["projectile"]
    x, kind = sim.get("position"), sim.get("kind")
    fixed = x[plate][kind[plate] == 1, 0]
    n = setup.info["n_clamp"]
    assert np.count_nonzero(fixed < 0) == np.count_nonzero(fixed > 0) == n * round(p["plate_thickness"] / p["dx"])
    assert np.all(np.abs(fixed) > p["span"] / 2)
    # The nose row one contact distance (dx) above the plate's top row.
    gap = x[setup.info["nose"], 1].min() - x[plate, 1].max()
    assert gap == pytest.approx(p["dx"], rel=1e-12)
    assert np.allclose(sim.get("velocity")[proj, 1], -p["v_impact"])
    assert sim.inertia()[proj].sum() == pytest.approx(pp.projectile_mass(p), rel=1e-12)


def run(tmp_path, v):
    summary = CASE.run({**COARSE, "v_impact": str(v)}, str(tmp_path), quiet=True)
    with open(tmp_path / "summary.json") as f:
        assert json.load(f)["results"] == json.loads(json.dumps(summary["results"], default=float))
    return summary["results"]


def test_well_above_the_limit_it_perforates_with_a_plug(tmp_path):
    r = run(tmp_path, 400)
    assert r["perforated"] is True
    assert 0 < r["residual_velocity"] < 400
    assert r["plug_mass"] > 0
    assert r["perforation_time"] is not None and r["nose_position"] < -0.012
    assert r["energy_error"] < 0.01
    assert (tmp_path / "damage_map.png").exists() and (tmp_path / "final_state.png").exists()


def test_well_below_the_limit_it_is_stopped(tmp_path):
    r = run(tmp_path, 100)
    assert r["perforated"] is False
    assert r["plug_mass"] == 0.0 and r["perforation_time"] is None
    assert r["residual_velocity"] <= 0.0          # the run ends once the projectile no longer advances
    assert r["end_time"] < r["t_end"]
    assert r["energy_error"] < 0.01


def test_the_outcome_does_not_depend_on_the_samples(tmp_path):
    # The case only reads the state (runaway particles fail inside the step): at four times the
    # samples the same outcome and plug as it clears the plate, and the projectile's velocity the
    # same along the run. (The run ends at a sample, so what is read at the end comes a little
    # earlier or later: the residual velocity, the particles shed in flight.)
    results, series = [], []
    for n in (100, 400):
        out = tmp_path / str(n)
        results.append(CASE.run({**COARSE, "v_impact": "600", "series": str(n)}, str(out))["results"])
        with h5py.File(out / "results.h5") as f:
            series.append({k: f["timeseries"][k][:] for k in ("time", "projectile_velocity")})
    a, b = results
    assert a["perforated"] is b["perforated"] is True
    assert a["plug_mass"] == b["plug_mass"] > 0.0
    assert a["failed_particles"] > 0 and b["failed_particles"] > 0
    assert b["residual_velocity"] == pytest.approx(a["residual_velocity"], rel=0.01)
    coarse, fine = series
    along = np.interp(coarse["time"], fine["time"], fine["projectile_velocity"])
    assert np.abs(along - coarse["projectile_velocity"]).max() < 0.002 * 600.0
