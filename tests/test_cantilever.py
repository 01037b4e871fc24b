"""The struck cantilever cases (parkes, parkes-steel): set-up, short runs, analysis."""
import json
import math

import numpy as np
import pytest

from sphimpact.cases import ParameterError, get_case
from sphimpact.cases.common import cantilever, cantilever_model, cantilever_plots


def resolved(name="parkes", **over):
    return cantilever_model.resolve_defaults(get_case(name).resolve(over))


def test_default_regimes_match_the_issue():
    p = resolved()
    assert cantilever_model.energy_ratio(p) == pytest.approx(41.1, rel=0.01)      # ~40: rigid-plastic regime
    th = cantilever_model.parkes_theory(p)
    assert th.final_tip_deflection / p["L"] == pytest.approx(0.088, rel=0.02)  # W_f / L ~ 0.09
    s = resolved("parkes-steel")
    assert cantilever_model.energy_ratio(s) == pytest.approx(17.0, rel=0.05)      # ~17: elastic-plastic regime
    # Both are total-Lagrangian (the updated-Lagrangian root hinge zig-zags and localises; parkes.py).
    assert (s["formulation"], s["hourglass_alpha"]) == ("total", 0.1)
    assert (p["formulation"], p["hourglass_alpha"]) == ("total", 0.1)
    # Steel's striker about the axis (the beam analyses' point mass); aluminium's over the depth.
    assert (s["striker_spread"], p["striker_spread"]) == ("axis", "section")


def test_plane_strain_uses_the_von_mises_plastic_moment():
    ps, pe = resolved(), resolved(plane="strain")
    assert cantilever_model.plastic_moment(ps) == pytest.approx(35e6 * 0.01 * 0.01 ** 2 / 4)
    assert cantilever_model.plastic_moment(pe) / cantilever_model.plastic_moment(ps) == pytest.approx(2 / math.sqrt(3))


def test_set_up_carries_the_striker_momentum_and_clamps_a_support_depth():
    p = resolved(dx=0.0025)
    sim, info = cantilever.build(p)
    b, G, V0 = p["b"], p["G"], p["V0"]
    # The tip particles carry G (per metre depth G / b) and the impulse is exactly G V0.
    assert sim.get("added_mass").sum() == pytest.approx(G / b, rel=1e-12)
    assert sim.linear_momentum()[1] == pytest.approx(-G * V0 / b, rel=1e-12)
    assert sim.linear_momentum()[0] == 0.0
    fixed = sim.get("reference_position")[sim.get("kind") == 1]
    support = 2.0 * p["h_factor"] * p["dx"]  # cubic spline support radius
    assert fixed[:, 0].max() < 0 and -fixed[:, 0].min() >= support


@pytest.mark.parametrize("spread, rows", [("section", 10), ("axis", 2)])
def test_lumped_striker_spread_and_its_rotary_inertia(spread, rows):
    # striker_spread=axis puts G on the rows within striker_length / 2 (2 dx) of the axis: the same
    # mass and impulse, the rotary inertia of the lattice points that carry it (rows at
    # +-(k + 1/2) dx, columns at +-dx/2 over H/5 = 2 dx).
    p = resolved("parkes-steel", striker_spread=spread)
    sim, info = cantilever.build(p)
    G, b, dx = p["G"], p["b"], p["dx"]
    carriers = sim.get("added_mass") > 0
    assert sim.get("added_mass").sum() == pytest.approx(G / b, rel=1e-12)
    assert sim.linear_momentum()[1] == pytest.approx(-G * p["V0"] / b, rel=1e-12)
    assert carriers.sum() == 2 * rows
    y2 = np.mean(((np.arange(rows) + 0.5 - rows / 2) * dx) ** 2)
    assert info["striker_rotary_inertia"] == pytest.approx(G * (y2 + (dx / 2) ** 2), rel=1e-9)


def test_axis_striker_keeps_a_row_on_an_odd_lattice():
    p = resolved("parkes-steel", dx=0.002)       # H/dx = 5: rows at 0, +-dx, +-2 dx; striker_length dx
    sim, _ = cantilever.build(p)
    carriers = sim.get("reference_position")[sim.get("added_mass") > 0]
    assert len(carriers) == 1 and carriers[0, 1] == pytest.approx(0.0, abs=1e-12)


def test_3d_set_up_carries_the_whole_striker_momentum():
    p = resolved(dx=0.0025, dim=3)
    sim, info = cantilever.build(p)
    n_x = info["n_clamp"] + round(p["L"] / p["dx"])
    assert sim.dim == 3 and sim.n_particles == n_x * round(p["H"] / p["dx"]) * round(p["b"] / p["dx"])
    # 3D masses and momenta are the whole beam's: no division by b.
    assert sim.get("added_mass").sum() == pytest.approx(p["G"], rel=1e-12)
    assert sim.linear_momentum()[1] == pytest.approx(-p["G"] * p["V0"], rel=1e-12)
    assert cantilever_model.plastic_moment(p) == pytest.approx(35e6 * 0.01 * 0.01 ** 2 / 4)  # free side faces
    with pytest.raises(ParameterError, match="b: must be a whole number"):
        resolved(dx=0.0025, dim=3, b=0.011)


def test_3d_short_run_follows_theory_early_and_keeps_the_balance(tmp_path):
    p = resolved(dim=3, dx=0.0025)
    T = cantilever_model.parkes_theory(p).response_time
    over = {"dim": 3, "dx": 0.0025, "t_end": 0.25 * T, "frames": 2, "series": 100}
    s = get_case("parkes").run(over, str(tmp_path))["results"]
    from sphimpact import results
    series = results.read_timeseries(tmp_path / "results.h5")
    th = cantilever_model.parkes_theory(p)
    t = series["time"]
    k = np.argmin(np.abs(t - 0.2 * T))
    assert series["tip_deflection"][k] == pytest.approx(float(th.tip_deflection(t[k])), rel=0.2)
    # Section resultants of the 3D block (x-y projection, volumes per metre of b) in the M0 range.
    assert 0.7 * th.M0 < np.abs(series["bending_moment"]).max() < 1.3 * th.M0
    assert s["energy_error"] < 0.02 and 0.0 < s["plastic_work"] < s["input_energy"]
    # Through-thickness profiles hold one value per row of the thickness (the mid-width plane).
    assert series["shear_strain_midspan"].shape[1] == round(p["H"] / p["dx"])


@pytest.mark.parametrize("key,value,needle", [
    ("tip_mass_length", "0.0013", "tip_mass_length"),
    ("striker", "block", "striker"),
    ("sigma0", "-1", "sigma0"),
    ("H", "0.0105", "H"),
    ("hinge_root_band", "0.095", "hinge_root_band"),
    ("striker_spread", "point", "striker_spread"),
])
def test_bad_parameters_name_themselves(key, value, needle, tmp_path):
    with pytest.raises(ParameterError, match=needle):
        get_case("parkes").run({key: value}, str(tmp_path))


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("parkes")
    p = resolved()
    T = cantilever_model.parkes_theory(p).response_time
    summary = get_case("parkes").run({"dx": 0.0025, "t_end": 0.25 * T, "frames": 2}, str(out))
    return out, summary["results"], T


def test_short_run_writes_figures_and_summary_keys(short_run):
    out, s, _ = short_run
    for key in ("mass_ratio", "energy_ratio", "hinge_arrival_time", "hinge_arrival_time_theory",
                "final_tip_deflection", "final_tip_deflection_theory", "max_hinge_travel", "energy_error",
                "wall_seconds", "final_tip_deflection_beam", "hinge_arrival_time_beam", "max_hinge_travel_beam",
                "arrest_position", "arrest_position_beam", "root_hinge_time", "root_hinge_time_beam",
                "root_hinge_time_theory"):
        assert key in s
    for name in cantilever_plots.FIGURES:
        assert (out / name).stat().st_size > 1000
    written = json.loads((out / "summary.json").read_text())
    assert written["case"] == "parkes" and written["results"] == pytest.approx(s, nan_ok=True)
    # every parameter of the run, the derived ones resolved
    assert {q.name for q in get_case("parkes").parameters} == set(written["parameters"])
    assert written["parameters"]["striker_length"] > 0 and written["parameters"]["hinge_root_band"] > 0


def test_short_run_carries_the_beam_model_of_the_same_cantilever(short_run):
    _, s, _ = short_run
    # The beam reference runs the same t_end (0.25 T here): still moving, so its "permanent"
    # deflection is the mid-value of a rising tip; it must follow the SPH tip closely this early.
    assert s["final_tip_deflection_beam"] == pytest.approx(s["final_tip_deflection"], rel=0.2)
    assert s["energy_error_beam"] < 5e-3


def test_short_run_energy_balance_and_dissipation(short_run):
    _, s, _ = short_run
    assert s["energy_error"] < 0.02
    assert 0.0 < s["plastic_work"] < s["input_energy"]


def test_early_tip_deflection_and_hinge_follow_theory(short_run):
    out, s, T = short_run
    from sphimpact import results
    series = results.read_timeseries(out / "results.h5")
    p = resolved()
    th = cantilever_model.parkes_theory(p)
    t = series["time"]
    k = np.argmin(np.abs(t - 0.2 * T))
    # Phase 1 is momentum-dominated: the tip deflection follows rigid-plastic theory closely early on.
    assert series["tip_deflection"][k] == pytest.approx(float(th.tip_deflection(t[k])), rel=0.2)
    # The section resultants are in the M0 range (|M| does not exceed M0 by much anywhere).
    assert np.abs(series["bending_moment"]).max() < 1.3 * th.M0
    assert np.abs(series["bending_moment"]).max() > 0.7 * th.M0


def test_elastic_shear_stress_across_the_thickness_is_parabolic():
    # Yield off: at mid-span the shear stress across the thickness is beam theory's parabola,
    # tau(eta) = 1.5 Q / (b H) (1 - 4 eta^2 / H^2), with Q the section's own shear force.
    from sphimpact import diagnostics
    p = resolved(elastic=True)
    sim, _ = cantilever.build(p)
    X = sim.get("reference_position")
    sections = diagnostics.BeamSections(X, p["dx"], 0.0, p["L"])
    k = int(np.argmin(np.abs(sections.centres - 0.5 * p["L"])))
    best = None
    for _ in range(12):
        sim.run(sim.time + 5e-5)
        x, sig, lz = sim.get("position"), sim.stress(), sim.get("thickness_ratio")
        vol = sim.get("mass") / sim.get("density")
        r = sections.resultants(x, vol, sig[:, 0, 0] * lz, sig[:, 1, 1] * lz, sig[:, 0, 1] * lz, p["b"])
        Q = r["shear_force"][k]
        if best is None or abs(Q) > abs(best[0]):
            # The shear stress of the section's own frame: the bending stress is ~10x the shear
            # stress, so even a small rotation of the section leaks it into a global sigma_xy.
            t = r["tangent"][k]
            n = np.array([-t[1], t[0]])
            eta, tau = sections.profile(k, x, np.einsum("i,pij,j->p", t, sig[:, :2, :2], n) * lz)
            best = (Q, eta, tau)
    Q, eta, tau = best
    H, b = p["H"], p["b"]
    parabola = 1.5 * Q / (b * H) * (1 - 4 * eta ** 2 / H ** 2)
    centre = np.argsort(np.abs(eta))[:2]
    print("tau / (1.5 Q / bH):", np.round(tau / (1.5 * Q / (b * H)), 3))
    assert tau[centre].mean() == pytest.approx(parabola[centre].mean(), rel=0.10)
    assert np.sqrt(np.mean((tau - parabola) ** 2)) < 0.10 * abs(1.5 * Q / (b * H))


def test_striker_body_in_contact_pushes_the_tip_and_keeps_the_balance(tmp_path):
    p = resolved(striker="body", dx=0.0025)
    sim, info = cantilever.build(p)
    assert [b.name for b in sim.bodies] == ["beam", "striker"]
    striker = sim.body("striker")
    m = sim.get("mass")[striker.begin:striker.end].sum()
    assert m == pytest.approx(p["G"] / p["b"], rel=1e-12)           # the block's mass is G
    assert sim.linear_momentum()[1] == pytest.approx(-p["G"] * p["V0"] / p["b"], rel=1e-12)
    T = cantilever_model.parkes_theory(p).response_time
    over = {"striker": "body", "dx": 0.0025, "t_end": 0.1 * T, "frames": 2}
    s = get_case("parkes").run(over, str(tmp_path))["results"]
    assert s["energy_error"] < 0.02
    assert s["plastic_work"] > 0.05 * s["input_energy"]              # the impact did bend the beam
    from sphimpact import results
    series = results.read_timeseries(tmp_path / "results.h5")
    assert series["tip_deflection"][-1] > 0.5 * p["V0"] * 0.1 * T * 0.5  # the tip moved with the striker


def test_plastic_shear_zone_is_the_run_from_the_tip():
    p = resolved()
    c = (np.arange(100) + 0.5) * p["dx"]
    g = np.zeros(100)
    g[-6:] = -3e-3           # the six sections nearest the tip beyond gamma_y (7.7e-4)
    g[:40:2] = 2e-3          # zig-zag noise near the root does not count
    assert cantilever_model.plastic_shear_zone(g, p, c) == pytest.approx(6 * p["dx"])
    assert cantilever_model.plastic_shear_zone(np.zeros(100), p, c) == 0.0


def parkes_motion_series(p, n_samples=4000):
    # Parkes' exact rigid-plastic motion as the recorded series: the travelling hinge leaves the
    # permanent curvature kappa(xi) behind it as it passes a section (plastic strain ~ kappa H / 4,
    # section-averaged), then the root section rotates until T.
    th = cantilever_model.parkes_theory(p)
    c = (np.arange(100) + 0.5) * p["L"] / 100          # section centres from the root
    t = np.linspace(0.0, 1.2 * th.response_time, n_samples)
    xi = np.minimum(th.hinge_position(t), p["L"])
    eps = np.zeros((len(t), len(c)))
    passed = (p["L"] - c)[None, :] <= xi[:, None]
    kappa = np.array([th.curvature(p["L"] - ci) for ci in c])
    eps += passed * kappa[None, :] * p["H"] / 4
    root_rate = 0.05                                     # any steady rate above the threshold
    eps[:, 0] += root_rate * np.clip(t - th.hinge_arrival_time, 0.0, th.response_time - th.hinge_arrival_time)
    zeros = np.zeros_like(eps)
    series = {"time": t, "section_plastic_strain": eps, "bending_moment": zeros, "plastic_work": t,
              "tip_deflection": th.tip_deflection(t), "centroid_deflection": zeros}
    return series, c, th


@pytest.mark.parametrize("depths", [1.0, 0.5])
def test_hinge_arrival_on_parkes_exact_motion_is_early_by_the_band(depths):
    # The detector reads the arrival when the hinge enters hinge_root_band: on the exact motion
    # that is Parkes' own time to reach L - band (0.83 t1 for a band of H, 0.91 t1 for H/2), which
    # summary.json gives as hinge_detection_time; the travel is read up to the band.
    p = resolved(hinge_rate_threshold=1e-3, hinge_root_band=depths * 0.01)
    series, c, th = parkes_motion_series(p)
    a = cantilever_model.analyse(series, p, c)
    t_band = th.hinge_time(p["L"] - p["hinge_root_band"])
    dt = series["time"][1] - series["time"][0]
    assert a["hinge_arrival_time"] == pytest.approx(t_band, abs=0.02 * th.hinge_arrival_time + dt)
    assert a["hinge_arrival_time"] / th.hinge_arrival_time == pytest.approx({1.0: 0.83, 0.5: 0.91}[depths], abs=0.02)
    assert 1.0 - depths * 0.1 - 0.02 <= a["max_hinge_travel"] < 1.0 - depths * 0.1


def test_hinge_root_band_defaults_to_the_depth():
    assert resolved()["hinge_root_band"] == pytest.approx(0.01)


@pytest.mark.parametrize("striker", ["lumped", "body"])
def test_plastic_run_is_bit_identical_for_one_and_two_threads(striker):
    # The plastic update runs with a dynamic schedule (plastic particles cost more); every particle's
    # update is independent, so the thread count must not change a single bit.
    import sphimpact as si

    def run(threads):
        si.set_num_threads(threads)
        sim, _ = cantilever.build(resolved(dx=0.0025, striker=striker))
        sim.step(300)
        return {f: sim.get(f) for f in ("position", "velocity", "deviatoric_stress", "plastic_strain")}

    try:
        one, two = run(1), run(2)
    finally:
        si.set_num_threads(2)
    assert two["plastic_strain"].max() > 0.0  # the run did yield
    for f in one:
        assert np.array_equal(one[f], two[f]), f
