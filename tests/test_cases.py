"""The cases' physics at small cost: plate energy balance, elastic bar wave speed, thin-plate theory."""
import math

import pytest

from sphimpact import theory
from sphimpact.cases import get_case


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
