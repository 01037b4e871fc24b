"""The cases' physics at small cost: plate energy balance, elastic bar wave speed, thin-plate theory."""
import math

import numpy as np
import pytest

from sphimpact import theory
from sphimpact.cases import CASES, get_case


def test_thin_plate_period_matches_the_published_value():
    # Gray, Monaghan & Swift's plate: 0.2541 s (peers.md quotes the same figure).
    assert theory.plate_first_mode_period(2e6, 0.3975, 1000.0, 0.2, 0.02) == pytest.approx(0.2541, abs=2e-4)


def test_plate_energy_conserved_over_two_periods(tmp_path):
    T = theory.plate_first_mode_period(2e6, 0.3975, 1000.0, 0.2, 0.02)
    s = get_case("oscillating-plate").run({"dx": 0.004, "t_end": 2 * T, "frames": 2}, str(tmp_path))["results"]
    assert s["energy_error"] < 0.01
    assert math.isfinite(s["period"])  # two periods give crossings to time


def test_elastic_bar_wave_speed_within_2_percent(tmp_path):
    s = get_case("elastic-bar").run({"frames": 2}, str(tmp_path))["results"]
    assert s["wave_speed"] == pytest.approx(s["wave_speed_theory"], rel=0.02)
    assert s["energy_error"] < 0.01  # driven end: external work is accounted


def test_elastic_bar_plane_strain_theory(tmp_path):
    s = get_case("elastic-bar").run({"frames": 2, "plane": "strain"}, str(tmp_path))["results"]
    assert s["wave_speed_theory"] == pytest.approx(theory.plane_stress_wave_speed(70e9, 0.33, 2700.0))
    assert s["wave_speed"] == pytest.approx(s["wave_speed_theory"], rel=0.02)


# Coarse settings for the cases whose default set-up is slow to build (many particles); the rest run
# at their defaults.
COARSE = {
    "oscillating-plate": {"dx": "0.004"},
    "parkes": {"dx": "0.0025", "t_end": "1e-4", "series": "20"},  # t_end: the fibre beam reference run in the post-process
    "parkes-steel": {"dx": "0.0025", "t_end": "1e-4", "series": "20"},
    "parkes-beam": {"elements": "20", "fibres": "6"},
    "parkes-severance": {"dx": "0.002"},
    "plastic-wave": {"dx": "0.001", "L": "0.006", "W": "0.012", "x1": "0.002", "x2": "0.004"},
    "spall": {"dx": "0.0004"},
    "kalthoff-winkler": {"dx": "0.005"},
    "plate-perforation": {"dx": "0.002", "span": "0.04", "plate_thickness": "0.004", "projectile_length": "0.02"},
    "sphere-breathing": {"dx": "0.01"},
    "taylor-bar": {"dx": "0.000635"},
    "borvik-plate": {"dx": "0.002", "span": "0.06"},
    "borvik-oblique": {"dx": "0.002", "span": "0.04"},
}
ENERGIES = ("kinetic_energy", "internal_energy_total", "total_energy")


def _refuse(constant):  # NaN, Infinity, -Infinity: not JSON
    raise ValueError(f"summary.json holds {constant}")


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_case_runs_three_steps_through_its_five_stages(name, tmp_path):
    import json
    import h5py
    case = CASES[name]
    summary = case.run({**COARSE.get(name, {}), "frames": "1"}, str(tmp_path), max_steps=3)
    results = summary["results"]
    assert results["n_steps"] == 3
    with h5py.File(tmp_path / "results.h5") as f:
        series = {k: f["timeseries"][k][()] for k in ENERGIES}
    assert all(np.all(np.isfinite(v)) for v in series.values())
    assert series["kinetic_energy"][0] > 0 and series["kinetic_energy"][-1] > 0  # every case starts in motion
    # The summary: strict JSON, every figure named as the case reports it, its outcomes true/false.
    written = json.loads((tmp_path / "summary.json").read_text(), parse_constant=_refuse)
    assert written["case"] == name and set(written["results"]) == set(results)
    assert {k for k, v in results.items() if isinstance(v, bool)} == set(case.outcomes)


def test_execute_runs_the_stages_in_order_and_writes_the_summary(tmp_path):
    import json
    from sphimpact.cases.common.base import Case, Parameter, Setup
    calls = []

    def stage(name, result):
        def f(*args):
            calls.append((name, args))
            return result(*args)
        return f

    case = Case("toy", "a toy", (Parameter("n", 2, "", "a count", low=1),),
                derive=stage("derive", lambda p: {**p, "m": 2 * p["n"]}),
                particles=stage("particles", lambda p: Setup(info={"k": p["m"]})),
                scheme=stage("scheme", lambda p, setup: "solver"),
                simulate=stage("simulate", lambda p, solver, setup, out: {"x": [1.0], "_stats": {"n_steps": 3}}),
                post_process=stage("post_process", lambda p, solver, setup, series, out: {"y": setup.info["k"]}))
    s = case.run({"n": "3"}, str(tmp_path))
    assert [c[0] for c in calls] == ["derive", "particles", "scheme", "simulate", "post_process"]
    assert calls[-1][1][3] == {"x": [1.0]}          # the run statistics are not part of the series
    assert s == {"case": "toy", "parameters": {"n": 3, "m": 6}, "results": {"y": 6, "n_steps": 3}}
    assert json.loads((tmp_path / "summary.json").read_text()) == s


def test_summary_json_is_strict_with_null_for_what_a_run_cannot_measure(tmp_path):
    import json
    # A twentieth of a period: no zero crossing to time, so no period.
    s = get_case("oscillating-plate").run({"dx": "0.004", "t_end": "0.01", "frames": "1"}, str(tmp_path))["results"]
    assert math.isnan(s["period"]) and math.isnan(s["period_ratio"])
    written = json.loads((tmp_path / "summary.json").read_text(), parse_constant=_refuse)["results"]
    assert written["period"] is None and written["period_ratio"] is None
    assert written["period_theory"] == s["period_theory"]


# The published constants the cases' defaults claim (their module docstrings cite them), each written
# once with its source; a case that claims a table is checked against all of it.
WELDOX_460E = {  # Børvik, Hopperstad, Berstad & Langseth, Eur. J. Mech. A/Solids 20, 2001
    "rho": 7850.0, "E": 200e9, "nu": 0.33, "jc_a": 490e6, "jc_b": 807e6, "jc_n": 0.73, "jc_c": 0.0114,
    "jc_reference_rate": 5e-4, "jc_m": 0.94, "melt_temperature": 1800.0, "room_temperature": 293.0,
    "specific_heat": 452.0, "taylor_quinney": 0.9, "jc_d1": 0.0705, "jc_d2": 1.732, "jc_d3": -0.54, "jc_d4": -0.015,
    "jc_d5": 0.0}
BORVIK_PROJECTILE = {"plate_thickness": 0.012, "projectile_diameter": 0.02, "projectile_length": 0.08}  # 2002-2003
OFHC_COPPER = {  # Johnson & Cook 1983, and their Taylor test
    "rho": 8960.0, "E": 124e9, "nu": 0.34, "jc_a": 90e6, "jc_b": 292e6, "jc_n": 0.31, "jc_c": 0.025,
    "jc_reference_rate": 1.0, "jc_m": 1.09, "melt_temperature": 1356.0, "specific_heat": 383.0, "taylor_quinney": 0.9,
    "length": 0.0254, "diameter": 0.00762, "v_impact": 190.0}
AL_2024_T351 = {  # Johnson & Cook 1983 (strength), Johnson & Holmquist 1989 (failure)
    "rho": 2770.0, "jc_a": 265e6, "jc_b": 426e6, "jc_n": 0.34, "jc_c": 0.015, "jc_reference_rate": 1.0, "jc_m": 1.0,
    "melt_temperature": 775.0, "specific_heat": 875.0, "jc_d1": 0.13, "jc_d2": 0.13, "jc_d3": -1.5, "jc_d4": 0.011,
    "jc_d5": 0.0}
PUBLISHED = {"plate-perforation": {**WELDOX_460E, **BORVIK_PROJECTILE},
             "borvik-plate": {**WELDOX_460E, **BORVIK_PROJECTILE, "span": 0.5},
             "borvik-oblique": {**WELDOX_460E, **BORVIK_PROJECTILE},
             "taylor-bar": OFHC_COPPER, "parkes-severance": AL_2024_T351}


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_defaults_are_the_published_constants(name):
    defaults = CASES[name].resolve({})
    assert {k: defaults[k] for k in PUBLISHED[name]} == PUBLISHED[name]


def test_measured_figures_are_the_published_ones():
    from sphimpact.cases import borvik_plate, taylor_bar
    assert (taylor_bar.MEASURED_LENGTH, taylor_bar.MEASURED_FOOT_DIAMETER) == (16.21e-3, 13.56e-3)  # J & C 1983
    assert borvik_plate.MEASURED_BALLISTIC_LIMIT == 184.5  # Børvik et al. 2002
