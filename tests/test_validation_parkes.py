"""Slow validation of the struck cantilever (``make validate``): the default parkes case against
Parkes' rigid-plastic theory, its convergence (H/dx = 10 and 20), and the energy-ratio sweep."""
import math

import pytest

from sphimpact.cases import get_case

pytestmark = pytest.mark.validate

_runs = {}


def parkes(tmp_path_factory, **over):
    key = tuple(sorted(over.items()))
    if key not in _runs:
        out = tmp_path_factory.mktemp("parkes")
        s = get_case("parkes").run({"frames": 2, **over}, str(out))["results"]
        _runs[key] = s
        print(f"parkes {over}: W_f/theory {s['final_tip_deflection_ratio']:.3f}, t1/theory "
              f"{s['hinge_arrival_time_ratio']:.3f}, max travel {s['max_hinge_travel']:.3f}, "
              f"energy error {s['energy_error']:.2e}, R {s['energy_ratio']:.1f}, {s['wall_seconds']:.0f} s")
    return _runs[key]


def test_default_case_against_parkes_theory(tmp_path_factory):
    s = parkes(tmp_path_factory)
    assert s["energy_error"] < 0.02
    assert s["final_tip_deflection"] == pytest.approx(s["final_tip_deflection_theory"], rel=0.2)


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="SPH's hinge reaches the root early, just outside the 20 % band; "
                          "figures and why: docs/validation.md#hinge-arrival")
def test_default_case_hinge_arrival_within_20_percent_of_parkes(tmp_path_factory):
    s = parkes(tmp_path_factory)
    assert s["hinge_arrival_time"] == pytest.approx(s["hinge_arrival_time_theory"], rel=0.2)


def test_default_case_is_converged_in_tip_deflection(tmp_path_factory):
    w10 = parkes(tmp_path_factory)["final_tip_deflection"]
    w20 = parkes(tmp_path_factory, dx=0.0005)["final_tip_deflection"]
    assert abs(w20 - w10) / w20 < 0.05


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="the deflection error grows again between R = 41 and 165, as the beam "
                          "model's does; figures and why: docs/validation.md#energy-ratio-sweep")
def test_higher_energy_ratio_moves_sph_towards_theory(tmp_path_factory):
    # sigma0 scaled by 4 and 1/4 with V0 by sqrt(sigma0) keeps W_f / L (and the mass ratio): the
    # energy ratio goes ~10, ~40, ~160. Rigid-plastic theory neglects elastic energy, a share of
    # order 1/R, so SPH should approach it as R grows.
    runs = [parkes(tmp_path_factory, sigma0=35e6 * f, V0=6.0 * math.sqrt(f)) if f != 1 else parkes(tmp_path_factory)
            for f in (4.0, 1.0, 0.25)]
    errors = [abs(s["final_tip_deflection_ratio"] - 1.0) for s in runs]
    assert runs[0]["energy_ratio"] < runs[1]["energy_ratio"] < runs[2]["energy_ratio"]
    assert errors[0] > errors[1] > errors[2]


def test_3d_cantilever_against_parkes_theory(tmp_path_factory):
    # The beam as a 3D block (b = H, free side faces) at H/dx = 5, 1350 particles (~3 min on two
    # cores): its permanent deflection against Parkes' theory (the issue's 20 %), the stress state
    # of its section being the material's own answer rather than imposed.
    s3 = parkes(tmp_path_factory, dim=3, dx=0.002)
    s2 = parkes(tmp_path_factory, dx=0.002)
    assert s3["n_particles"] == 5 * s2["n_particles"]
    assert s3["energy_error"] < 0.02
    assert s3["final_tip_deflection"] == pytest.approx(s3["final_tip_deflection_theory"], rel=0.2)
    assert 0.5 * s3["input_energy"] < s3["plastic_work"] < s3["input_energy"]


def test_3d_cantilever_lies_between_plane_stress_and_plane_strain(tmp_path_factory):
    # A block with b = H and free side faces is neither 2D idealisation: where the section is
    # held (the clamp, the localised root hinge) it cannot contract sideways freely, so it is
    # stiffer than plane stress, and it is softer than plane strain (no sideways strain anywhere).
    # Measured figures at H/dx = 5 and 10 (the finer one an hour in 3D, not run here):
    # docs/validation.md#3d-cantilever.
    s3 = parkes(tmp_path_factory, dim=3, dx=0.002)
    stress = parkes(tmp_path_factory, dx=0.002)
    strain = parkes(tmp_path_factory, dx=0.002, plane="strain")
    assert strain["final_tip_deflection"] < s3["final_tip_deflection"] < stress["final_tip_deflection"]
