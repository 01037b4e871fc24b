"""The elastic-plastic wave in uniaxial strain (case plastic-wave): Hugoniot elastic limit and the
two wave speeds against theory."""
import pytest

from sphimpact.cases import ParameterError, get_case
from sphimpact.cases.plastic_wave import theory


def test_theory_values():
    th = theory({"E": 70e9, "nu": 0.33, "rho": 2700.0, "sigma0": 300e6})
    assert th["hel"] == pytest.approx(0.67 / 0.34 * 300e6)
    assert th["elastic_speed"] > th["plastic_speed"]


def test_coarse_run_has_both_wave_speeds_within_3_percent(tmp_path):
    s = get_case("plastic-wave").run({"dx": 0.0004, "frames": 2}, str(tmp_path))["results"]
    assert s["elastic_speed"] == pytest.approx(s["elastic_speed_theory"], rel=0.03)
    assert s["plastic_speed"] == pytest.approx(s["plastic_speed_theory"], rel=0.03)
    assert s["final_stress"] > 1.5 * s["hel_theory"]  # driven well past the elastic limit
    assert s["energy_error"] < 0.01


def test_too_narrow_slab_is_refused(tmp_path):
    with pytest.raises(ParameterError, match="W"):
        get_case("plastic-wave").run({"W": 0.01}, str(tmp_path))


@pytest.mark.validate
def test_hel_and_wave_speeds_within_3_percent(tmp_path):
    s = get_case("plastic-wave").run({"frames": 2}, str(tmp_path))["results"]
    print({k: s[k] for k in ("hel_ratio", "elastic_speed", "plastic_speed", "precursor_midway")})
    assert s["hel"] == pytest.approx(s["hel_theory"], rel=0.03)
    assert s["elastic_speed"] == pytest.approx(s["elastic_speed_theory"], rel=0.03)
    assert s["plastic_speed"] == pytest.approx(s["plastic_speed_theory"], rel=0.03)
