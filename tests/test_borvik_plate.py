"""The borvik-plate case: its parameters (Børvik's plate and projectile), refusals, and two coarse
runs either side of its ballistic limit (outcome, residual velocity, plug, energy balance)."""
import math

import h5py
import pytest

from sphimpact.cases import ParameterError, borvik_plate as bp, get_case
from sphimpact.cases.common import borvik, perforation
from sphimpact.cases.common.base import Output

CASE = get_case("borvik-plate")
# 6 particles through the thickness: a few seconds a run.
COARSE = {"dx": "0.002", "frames": "2", "series": "100"}


def derived(**over):
    return CASE.derive(CASE.resolve(over))


def test_defaults_give_borviks_whole_projectile_and_plate():
    # The constants themselves: test_cases.PUBLISHED.
    p = derived()
    assert borvik.projectile_mass(p) == pytest.approx(0.197, rel=0.005)          # Børvik's 197 g, whole body
    assert borvik.nominal_plug_mass(p) == pytest.approx(7850 * 0.012 * math.pi * 0.01**2)
    setup = bp.particles(p)
    assert (p["formulation"], setup.geometry) == ("total", "axisymmetric")
    plate = setup.bodies[0].positions
    assert plate[:, 0].min() == pytest.approx(0.0005) and plate[:, 1].min() == pytest.approx(-0.0115)
    assert setup.info["clamp"].sum() == 12 * bp.clamp_depth(p)


@pytest.mark.parametrize("over,match", [
    ({"dx": "0.0007"}, "plate_thickness: must be a whole number"),
    ({"projectile_diameter": "0.021"}, "projectile_diameter: half of it"),
    ({"projectile_diameter": "0.6", "dx": "0.002"}, "projectile_diameter: must be below span"),
    ({"formulation": "updated"}, "formulation: an axisymmetric case needs formulation=total"),
    ({"bond_ends": "min"}, "bond_ends: must be one of"),
])
def test_bad_values_are_refused_naming_the_parameter(over, match):
    with pytest.raises(ParameterError, match=match):
        derived(**over)


def test_fast_projectile_pushes_a_plug_out_and_slow_one_is_stopped(tmp_path):
    # The fast run stage by stage, to read its pieces after the post-process.
    p = derived(**COARSE, v_impact="600")
    setup = CASE.particles(p)
    sim = CASE.scheme(p, setup)
    out = Output(CASE.name, str(tmp_path / "fast"))
    fast = CASE.post_process(p, sim, setup, CASE.simulate(p, sim, setup, out), out)
    assert fast["perforated"]
    assert 0.0 < fast["residual_velocity"] < 600.0
    # a disc about the projectile's face: the plate's mass under it, within a factor 2
    assert 0.5 * fast["nominal_plug_mass"] < fast["plug_mass"] < 2.0 * fast["nominal_plug_mass"]
    assert fast["energy_error"] < 0.01  # debris rings store no work that no force did
    slow = CASE.run({**COARSE, "v_impact": "100"}, str(tmp_path / "slow"))["results"]
    assert not slow["perforated"] and slow["plug_mass"] == 0.0
    assert slow["residual_velocity"] < 5.0
    assert slow["energy_error"] < 0.01
    assert (tmp_path / "fast" / "damage_map.png").exists() and (tmp_path / "fast" / "final_state.png").exists()
    # The figure's legend gives the plug's whole-body mass in kg, as the summary does (not per radian).
    labels = perforation.plug_labels(setup.info["probes"].pieces(), whole=2 * math.pi, unit="kg")
    assert labels and all(label.endswith(" kg") for label in labels)
    assert sum(float(label.split()[1]) for label in labels) == pytest.approx(fast["final_plug_mass"], rel=0.01)
    assert 0.0 < fast["final_plug_mass"] <= fast["plug_mass"]  # pieces only split
    with h5py.File(tmp_path / "fast" / "results.h5") as f:
        units = dict(f["units"].attrs)
    assert (units["plug_mass"], units["kinetic_energy"], units["mass"]) == ("kg/rad", "J/rad", "kg/rad")
