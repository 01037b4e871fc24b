"""Slow validation of the fibre beam model (``make validate``): the rigid-plastic limit (Parkes),
convergence in elements and fibres, and the steel case (hinge arrest)."""
import pytest

from sphimpact.cases import get_case

pytestmark = pytest.mark.validate

_runs = {}


def beam(tmp_path_factory, **over):
    key = tuple(sorted(over.items()))
    if key not in _runs:
        out = tmp_path_factory.mktemp("parkes-beam")
        s = get_case("parkes-beam").run({"frames": 2, **over}, str(out))["results"]
        _runs[key] = s
        print(f"parkes-beam {over}: W_f/theory {s['final_tip_deflection_ratio']:.4f}, t1/theory "
              f"{s['hinge_arrival_time_ratio']:.4f}, like for like {s['hinge_detection_time_ratio']:.4f}, max travel "
              f"{s['max_hinge_travel']:.3f}, energy error {s['energy_error']:.1e}, R {s['energy_ratio']:.0f}, "
              f"{s['wall_seconds']:.0f} s")
    return _runs[key]


def test_rigid_plastic_limit_is_parkes(tmp_path_factory):
    # E 256 x 70 GPa, everything else the parkes case: energy ratio 10 500. The hinge counts as
    # arrived within hinge_root_band (H) of the root (as for SPH), which Parkes' hinge passes at
    # 0.83 t1: the like-for-like time is hinge_detection_time.
    s = beam(tmp_path_factory, E=256 * 70e9)
    assert s["energy_ratio"] > 1e4
    assert s["final_tip_deflection_ratio"] == pytest.approx(1.0, abs=0.03)
    assert s["hinge_detection_time_ratio"] == pytest.approx(1.0, abs=0.03)
    assert s["energy_error"] < 5e-3


def test_default_case_is_converged_in_elements_and_fibres(tmp_path_factory):
    base = beam(tmp_path_factory)
    for over in ({"elements": 200}, {"fibres": 40}):
        s = beam(tmp_path_factory, **over)
        assert abs(s["final_tip_deflection"] / base["final_tip_deflection"] - 1.0) < 0.01
        assert abs(s["hinge_arrival_time"] / base["hinge_arrival_time"] - 1.0) < 0.02
    assert base["energy_error"] < 5e-3


def test_steel_hinge_is_arrested_near_mid_span(tmp_path_factory):
    # Energy ratio 17: the elastic-plastic regime, where the published beam analyses find the
    # travelling hinge arrested near mid-span before the root hinge forms.
    s = beam(tmp_path_factory, preset="parkes-steel")
    assert 0.3 < s["max_hinge_travel"] < 0.7
    assert s["hinge_arrival_time_ratio"] > 1.0            # the root hinge is late (elastic waves)
    assert s["final_tip_deflection_ratio"] == pytest.approx(1.0, abs=0.1)
    assert s["energy_error"] < 5e-3
