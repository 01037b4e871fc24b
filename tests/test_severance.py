"""The parkes-severance case: its parameters and set-up, the severance analysis on bonds cut by hand,
and a coarse, short run (keys, types, files). The targets are in tests/test_validation_severance.py."""
import json
import math

import numpy as np
import pytest

from sphimpact.cases import ParameterError, get_case, severance

CASE = get_case("parkes-severance")


def derived(**over):
    return CASE.derive(CASE.resolve(over))


def test_defaults_derive_the_fracture_energy_and_a_steel_striker_body():
    # The 2024-T351 constants themselves: test_cases.PUBLISHED.
    p = derived()
    assert (p["striker"], p["formulation"], p["gradient_order"]) == ("body", "total", 1)
    # G_c from the plane-strain toughness 34.06 MPa sqrt(m): K^2 (1 - nu^2) / E.
    assert p["fracture_energy"] == pytest.approx(34.06e6 ** 2 * (1 - 0.33 ** 2) / 73.1e9, rel=0.01)
    # The striker's density from its mass and size: about steel's.
    assert p["G"] / (p["b"] * p["striker_length"] * p["striker_height"]) == pytest.approx(7812.5)
    assert p["t_end"] == pytest.approx(severance.T_END_TRANSITS * p["L"] / p["V0"])
    assert derived(t_end=1e-4)["t_end"] == 1e-4


def test_parameters_are_checked_with_one_line_messages():
    with pytest.raises(ParameterError, match="striker_height: must be a whole number"):
        derived(dx=0.0025)
    with pytest.raises(ParameterError, match="big_fragment"):
        CASE.resolve({"big_fragment": "0"})
    with pytest.raises(ParameterError, match="unknown parameter"):
        CASE.resolve({"sigma0": "1e8"})


def test_set_up_carries_the_striker_momentum_and_a_fracturing_beam():
    p = derived(dx=0.002)
    setup = severance.particles(p)
    sim = severance.sph_scheme(p, setup)
    assert sim.fracturing
    s = setup.info["striker"]
    m = sim.inertia()[s]
    assert m.sum() == pytest.approx(p["G"] / p["b"], rel=1e-12)          # 2D: per metre of depth
    assert np.allclose(sim.get("velocity")[s, 1], -p["V0"])
    assert not np.any(sim.get("velocity")[setup.info["beam"]])
    assert setup.info["clamp"].sum() == np.count_nonzero(sim.get("kind")[setup.info["beam"]] == 1)


def cut_across(sim, setup, x_cut):
    """Break by hand every bond of the beam that crosses x = x_cut (reference)."""
    b = sim.bonds()
    ids, X = sim.get("id"), sim.get("reference_position")
    row = np.empty(ids.max() + 1, dtype=int)
    row[ids] = np.arange(len(ids))
    xa, xb = X[row[b["id_a"]], 0], X[row[b["id_b"]], 0]
    beam = setup.info["beam"]
    for a, c in zip(b["id_a"][(xa - x_cut) * (xb - x_cut) < 0], b["id_b"][(xa - x_cut) * (xb - x_cut) < 0]):
        if row[a] < beam.stop and row[c] < beam.stop:
            sim.set_pair_factor(a, c, 0.0)


@pytest.mark.parametrize("where,site", [("striker", "striker"), ("root", "root")])
def test_a_cut_by_hand_is_found_with_its_mass_and_site(where, site):
    p = derived(dx=0.002)
    setup = severance.particles(p)
    sim = severance.sph_scheme(p, setup)
    sim.step(1)  # the bonds are set up at the first step
    probes = severance.SeveranceProbes(sim, p, setup.info)
    assert probes.compute()["detached_mass"] == 0.0
    assert math.isnan(severance.crack_position(sim, setup.info["beam"], probes.pieces()))
    x_cut = p["L"] - p["striker_length"] if where == "striker" else 2 * p["dx"]
    cut_across(sim, setup, x_cut)
    probes = severance.SeveranceProbes(sim, p, setup.info)
    v = probes.compute()
    # The piece beyond the cut: rho (L - x_cut) H per metre, times b for the whole beam.
    assert v["detached_mass"] == pytest.approx(p["rho"] * (p["L"] - x_cut) * p["H"] * p["b"], rel=1e-9)
    assert v["big_fragments"] == 2.0
    x = severance.crack_position(sim, setup.info["beam"], probes.pieces())
    assert x == pytest.approx(x_cut)
    assert severance.failure_site(x, p) == site
    assert severance.failure_site(math.nan, p) == "none"


def test_coarse_short_run_writes_the_summary_and_figures(tmp_path):
    s = CASE.run({"dx": 0.002, "t_end": 6e-5, "series": 60, "frames": 3}, str(tmp_path))
    r = s["results"]
    assert isinstance(r["severed"], bool)
    assert r["severance_time"] is None or isinstance(r["severance_time"], float)
    assert r["failure_site"] in ("striker", "root", "none")
    assert r["crack_position"] is None or isinstance(r["crack_position"], float)
    for key in ("severed_mass", "striker_residual_velocity", "energy_error", "fracture_work", "plastic_work",
                "input_energy"):
        assert isinstance(r[key], float) and math.isfinite(r[key]), key
    assert isinstance(r["broken_bond_count"], int)
    assert r["input_energy"] == pytest.approx(0.5 * 0.05 * 300.0 ** 2)
    assert 0.0 < r["striker_residual_velocity"] <= 300.0
    assert r["energy_error"] < 0.01
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["case"] == "parkes-severance" and on_disk["parameters"]["striker"] == "body"
    assert set(on_disk["results"]) == set(r)
    for name in ("damage_map.png", "final_state.png", "results.h5"):
        assert (tmp_path / name).stat().st_size > 0
