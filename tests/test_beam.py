"""The fibre beam from Python (sphimpact.beam) and the parkes-beam case: fast checks."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import sphimpact as si
from sphimpact.beam import Beam
from sphimpact.cases import ParameterError, get_case
from sphimpact.cases.common import beam_plots, fibre_beam


def aluminium(elastic=True):
    if elastic:
        return si.ElasticMaterial(2700.0, 70e9, 0.33)
    return si.J2Material(2700.0, 70e9, 0.33, yield_stress=35e6)


def test_static_tip_load_by_dynamic_relaxation_is_the_timoshenko_deflection():
    # w = P L^3 / (3 E I) + P L / (k G A), through the Python wrapper (20 elements: the one-point
    # element's extra bending flexibility is L^3 / (12 E I n^2) P, 0.06 % here).
    beam = Beam(0.1, 0.01, 0.01, aluminium(), elements=20, fibres=40, damping=1e4)
    beam.set_nodal_load(20, fz=-2.0)
    beam.advance(6e-3)
    E, G, I, A = 70e9, 70e9 / 2.66, 0.01 ** 4 / 12, 1e-4
    w = 2.0 * 0.1 ** 3 / (3 * E * I) + 2.0 * 0.1 / (5 / 6 * G * A)
    assert -beam.get("z")[-1] == pytest.approx(w, rel=5e-3)
    # The fibre stress is linear through the depth at the root: sigma = N / A - M z / I, the root
    # moment -P (L - l0 / 2) at its midpoint.
    N, M = beam.get("axial_force")[0], beam.get("bending_moment")[0]
    z = beam.get("fibre_z")
    assert beam.get("fibre_stress")[0] == pytest.approx(N / A - M * z / beam_second_moment(z), rel=1e-9)
    assert M == pytest.approx(-2.0 * (0.1 - 0.0025), rel=1e-3)


def beam_second_moment(z):
    dz = z[1] - z[0]
    return float(np.sum(z ** 2) * dz * 0.01)


def test_elastic_free_vibration_conserves_energy_and_returns_fields():
    beam = Beam(0.1, 0.01, 0.01, aluminium(), elements=30, fibres=8, tip_mass=0.05)
    s = np.linspace(0.0, 1.0, beam.n_nodes)
    beam.set_velocities(vz=-s ** 2, omega=-2 * s / 0.1)
    e0 = beam.energies()["total"]
    beam.advance(2e-3)
    e = beam.energies()
    assert abs(e["total"] - e0) < 1e-4 * e0
    assert e["plastic_work"] == 0.0 and e["elastic"] > 0.0
    assert beam.get("fibre_stress").shape == (30, 8)
    assert beam.get("bending_moment").shape == (30,)
    assert beam.get("z")[0] == 0.0 and beam.get("theta")[0] == 0.0   # the clamp
    assert abs(beam.time - 2e-3) <= 0.5 * beam.stable_dt


def test_plastic_moment_caps_the_root_moment_of_a_struck_beam():
    beam = Beam(0.1, 0.01, 0.01, aluminium(elastic=False), elements=50, fibres=20, tip_mass=0.05)
    vz = np.zeros(beam.n_nodes)
    vz[-1] = -6.0
    beam.set_velocities(vz=vz)
    M0 = 35e6 * 0.01 * 0.01 ** 2 / 4
    peak = 0.0
    for k in range(1, 41):
        beam.advance(k * 5e-5)
        peak = max(peak, np.abs(beam.get("bending_moment")).max())
    assert M0 * 0.98 < peak <= M0 * (1 + 1e-9)   # reached, never exceeded (perfect plasticity)


@pytest.mark.parametrize("kwargs,needle", [({"elements": 0}, "elements"), ({"fibres": 1}, "fibres"),
                                           ({"kinematics": "big"}, "kinematics"), ({"elements": 2.5}, "elements")])
def test_bad_beam_arguments_name_themselves(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        Beam(0.1, 0.01, 0.01, aluminium(), **{"elements": 10, "fibres": 4, **kwargs})


@pytest.mark.parametrize("key,value,needle", [("elements", "0", "elements: must be >= 1"),
                                              ("fibres", "1", "fibres: must be >= 2"),
                                              ("preset", "copper", "preset: must be one of parkes, parkes-steel"),
                                              ("kinematics", "vonkarman", "kinematics"),
                                              ("sigma0", "-1", "sigma0")])
def test_bad_case_parameters_are_one_line_parameter_errors(key, value, needle, tmp_path):
    with pytest.raises(ParameterError, match=needle):
        get_case("parkes-beam").run({key: value}, str(tmp_path))
    r = subprocess.run([sys.executable, "-m", "sphimpact", "run", "parkes-beam", "--set", f"{key}={value}",
                        "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and key in r.stderr


def test_parameters_are_those_of_the_sph_cases_it_uses_with_presets():
    beam_case, sph = get_case("parkes-beam"), get_case("parkes")
    own = {q.name for q in fibre_beam.BEAM_PARAMETERS}
    names = {q.name for q in beam_case.parameters}
    assert names - own <= {q.name for q in sph.parameters}
    # The SPH-only keys are not parameters of the beam case (it would ignore them).
    for key in ("dx", "kernel", "h_factor", "cfl", "av_alpha", "av_beta", "as_epsilon", "hourglass_alpha",
                "hourglass_yield", "formulation", "threads", "striker", "striker_length", "dim"):
        assert key not in names
    with pytest.raises(ParameterError, match="kernel: unknown parameter"):
        beam_case.resolve({"kernel": "quintic"})
    p = beam_case.resolve()
    assert all(p[q.name] == q.default for q in sph.parameters if q.name in names)
    assert p["elements"] == 100
    s = beam_case.resolve({"preset": "parkes-steel"})
    steel = get_case("parkes-steel")
    assert all(s[q.name] == q.default for q in steel.parameters if q.name in names)
    assert s["elements"] == 200
    assert beam_case.resolve({"preset": "parkes-steel", "G": "2", "elements": "50"})["G"] == 2.0
    assert beam_case.resolve({"preset": "parkes-steel", "elements": "50"})["elements"] == 50


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("parkes-beam")
    over = {"elements": 40, "fibres": 10, "series": 400, "frames": 3}
    return out, get_case("parkes-beam").run(over, str(out))["results"]


def test_short_run_writes_the_sph_summary_keys_results_and_figures(short_run):
    out, s = short_run
    for key in ("mass_ratio", "energy_ratio", "hinge_arrival_time", "hinge_arrival_time_theory",
                "final_tip_deflection", "final_tip_deflection_theory", "max_hinge_travel", "energy_error",
                "final_tip_deflection_ratio", "hinge_detection_time_ratio", "plastic_work", "wall_seconds",
                "arrest_position", "root_hinge_time", "root_hinge_time_theory"):
        assert key in s
    written = json.loads((out / "summary.json").read_text())
    assert written["case"] == "parkes-beam" and written["results"] == pytest.approx(s, nan_ok=True)
    assert set(written["parameters"]) == {q.name for q in get_case("parkes-beam").parameters}
    for name in beam_plots.FIGURES:
        assert (out / name).stat().st_size > 1000
    import h5py
    with h5py.File(out / "results.h5", "r") as f:
        assert f["timeseries/section_plastic_strain"].shape[1] == 40
        assert "hinge_xi" in f["analysis"]


def test_short_run_physics(short_run):
    _, s = short_run
    assert s["energy_error"] < 5e-3
    # The whole run (to t_end) on a coarse mesh: the permanent tip deflection within 10 % of Parkes
    # (energy ratio 41) and nearly all the input energy dissipated.
    assert s["final_tip_deflection"] == pytest.approx(s["final_tip_deflection_theory"], rel=0.1)
    assert 0.9 * s["input_energy"] < s["plastic_work"] < s["input_energy"]
    assert math.isfinite(s["hinge_arrival_time"]) and 0.3 < s["max_hinge_travel"] < 1.0


def test_striker_rotary_inertia_enters_the_tip_node():
    # A tip spun at omega carries 1/2 (J_tip + the node's own) omega^2; a bad value names itself.
    beam = Beam(0.1, 0.01, 0.01, aluminium(), elements=10, fibres=4, tip_mass=0.05)
    spun = Beam(0.1, 0.01, 0.01, aluminium(), elements=10, fibres=4, tip_mass=0.05, tip_rotary_inertia=2e-6)
    omega = np.zeros(11)
    omega[-1] = 3.0
    for b in (beam, spun):
        b.set_velocities(omega=omega)
    assert spun.energies()["kinetic"] - beam.energies()["kinetic"] == pytest.approx(0.5 * 2e-6 * 9.0, rel=1e-12)
    with pytest.raises(ValueError, match="tip_rotary_inertia"):
        Beam(0.1, 0.01, 0.01, aluminium(), elements=10, fibres=4, tip_rotary_inertia=-1.0)


def test_reference_in_background_is_the_reference_and_restores_the_switch_interval():
    # The SPH cases' post-process runs the beam reference on a thread while it plots: the same
    # figures bit for bit as the reference run in the caller's thread, an error in the thread
    # raised to the caller, and the interpreter's switch interval put back either way.
    case = get_case("parkes")
    p = case.derive(case.resolve({"t_end": "0.001", "series": "100"}))
    interval = sys.getswitchinterval()
    direct = fibre_beam.reference(p, striker_rotary_inertia=1e-7)
    with fibre_beam.reference_in_background(p, 1e-7) as result:
        assert sys.getswitchinterval() <= fibre_beam.BACKGROUND_SWITCH_INTERVAL
        background = result()
    assert sys.getswitchinterval() == interval
    assert background["figures"] == direct["figures"]
    assert np.array_equal(background["series"]["tip_deflection"], direct["series"]["tip_deflection"])
    with pytest.raises(ValueError, match="youngs_modulus"):
        with fibre_beam.reference_in_background({**p, "E": -1.0}) as result:
            result()
    assert sys.getswitchinterval() == interval
