"""Nonlocal damage (cpp/sphimpact/fracture/NonlocalAverage.h, NonlocalFailure.h): the averaging
operator against its formula and closed forms, bonds that start failing on the averaged state, the
same bits on 1 and 2 threads while it evolves, and one-line refusals."""
import math
import subprocess
import sys

import numpy as np
import pytest

import sphimpact as si
from sphimpact import fracture as fr
from sphimpact.cases import ParameterError, get_case
from sphimpact.cases.common import base
from strips import RHO, first_break_time, run_without_healing, steel, stretched_strip


def brute_force_average(x, volume, body, radii, z):
    """zbar_i = sum_j V_j a(r_ij) z_j / sum_j V_j a(r_ij) over j of i's body with r_ij < R_b."""
    out = np.array(z, dtype=float)
    for i in range(len(x)):
        R = radii[body[i]]
        if R <= 0:
            continue
        r = np.linalg.norm(x - x[i], axis=1)
        a = np.where((r < R) & (body == body[i]), (1 - (r / R) ** 2) ** 2, 0.0) * volume
        out[i] = a @ z / a.sum()
    return out


@pytest.mark.parametrize("dim", [2, 3])
def test_the_average_is_its_formula_within_each_body(dim):
    rng = np.random.default_rng(4)
    dx = 0.001
    x = (si.lattice.rectangle(0, 0.012, 0, 0.008, dx) if dim == 2 else si.lattice.box(0, 0.006, 0, 0.005, 0, 0.004, dx))
    x = x + rng.uniform(-0.2, 0.2, x.shape) * dx
    body = (x[:, 0] > x[:, 0].mean()).astype(np.int32)  # two bodies side by side: no average across
    volume = rng.uniform(0.8, 1.2, len(x)) * dx ** dim
    z = rng.uniform(0.0, 1.0, len(x))
    radii = [3.1 * dx, 2.2 * dx]
    got = fr.nonlocal_average(x, volume, z, 0.0, bodies=body, radii=radii)
    assert np.allclose(got, brute_force_average(x, volume, body, radii, z), rtol=1e-13, atol=1e-15)
    # A body of radius 0 keeps its own values.
    kept = fr.nonlocal_average(x, volume, z, 0.0, bodies=body, radii=[0.0, 2.2 * dx])
    assert np.array_equal(kept[body == 0], z[body == 0])


def test_a_uniform_field_stays_uniform_and_a_linear_one_inside_the_body():
    dx, R = 0.001, 3.5e-3
    x = si.lattice.rectangle(0, 0.03, 0, 0.02, dx)
    volume = np.full(len(x), dx * dx)
    assert np.allclose(fr.nonlocal_average(x, volume, np.full(len(x), 0.7), R), 0.7, rtol=1e-14)
    z = 2.0 + 30.0 * x[:, 0] - 50.0 * x[:, 1]
    inside = (x[:, 0] > R) & (x[:, 0] < 0.03 - R) & (x[:, 1] > R) & (x[:, 1] < 0.02 - R)
    assert np.allclose(fr.nonlocal_average(x, volume, z, R)[inside], z[inside], rtol=1e-12)


@pytest.mark.parametrize("ratio", [4.0, 6.0])
def test_a_band_one_spacing_wide_is_spread_over_the_radius(ratio):
    # A row of value 1 in a plane of 0: its average is dx times the weight's line integral through
    # the centre over its area integral, (16 R / 15) / (pi R^2 / 3) = 16 dx / (5 pi R). The
    # onset of a band narrower than 2R so needs a strain that grows as R / dx: a cut at a sliding
    # set by R, not by the spacing.
    dx = 0.001
    R = ratio * dx
    x = si.lattice.rectangle(0, 0.04, -0.02, 0.02, dx)
    z = (np.abs(x[:, 1] - 0.5 * dx) < 0.1 * dx).astype(float)
    zbar = fr.nonlocal_average(x, np.full(len(x), dx * dx), z, R)
    centre = (np.abs(x[:, 0] - 0.0205) < 0.1 * dx) & (z == 1.0)
    assert zbar[centre][0] == pytest.approx(16 * dx / (5 * math.pi * R), rel=0.03)


def _plastic_strip(radius, notch=False, strain_rate=500.0):
    mat = si.J2Material(density=2700.0, youngs_modulus=70e9, poisson_ratio=0.33, yield_stress=100e6,
                        failure=fr.FailureCriterion("plastic_strain", failure_strain=0.01, nonlocal_radius=radius))
    return stretched_strip(mat, strain_rate=strain_rate, notch=notch)


def test_bonds_start_failing_on_the_averaged_plastic_strain():
    dx, R, eps_f = 0.001, 0.003, 0.01
    sim = _plastic_strip(R)
    assert first_break_time(sim, 1e-4, 2e-7) is not None
    ids = sim.get("id")
    row = np.empty(ids.max() + 1, dtype=int)
    row[ids] = np.arange(len(ids))
    volume = sim.get("mass") / 2700.0
    zbar = fr.nonlocal_average(sim.get("reference_position"), volume, sim.get("plastic_strain"), R)
    bonds = sim.bonds()
    broken = bonds["damage"] >= 1.0
    onset = 0.5 * (zbar[row[bonds["id_a"][broken]]] + zbar[row[bonds["id_b"][broken]]])
    # Broken within the sample of 2e-7 s in which the ends' averages reached eps_f (+1e-4 in it).
    assert onset.min() >= eps_f and onset.min() < 1.02 * eps_f
    assert dx < R


def test_a_concentration_breaks_later_when_averaged_and_a_uniform_stretch_does_not():
    # At the notch the plastic strain peaks over a few spacings: its average over R is lower, so
    # the first bond breaks later; a homogeneous stretch is its own average (principal_strain
    # through the averaged F, nu = 0 as in test_damage.py): the same onset strain within a sample.
    local = first_break_time(_plastic_strip(0.0, notch=True), 1e-4, 2e-7)
    averaged = first_break_time(_plastic_strip(0.004, notch=True), 1e-4, 2e-7)
    assert local is not None and averaged is not None and averaged > local + 4e-7
    rate, eps_f = 50.0, 0.002
    for radius in (0.0, 0.003):
        sim = stretched_strip(steel("principal_strain", nu=0.0, failure_strain=eps_f, nonlocal_radius=radius),
                              strain_rate=rate)
        t = first_break_time(sim, 2 * eps_f / rate, 2e-8)
        assert t is not None and rate * t == pytest.approx(eps_f, rel=0.02)


def test_nonlocal_fracture_balances_energy_and_is_bit_identical_on_one_and_two_threads():
    def run(threads):
        si.set_num_threads(threads)
        try:
            sim = stretched_strip(steel("principal_stress", failure_stress=4e8, fracture_energy=1e3,
                                        nonlocal_radius=0.003), notch=True)
            errors, work = run_without_healing(sim, 12, 5e-6)
            return sim, errors, work
        finally:
            si.set_num_threads(si.get_max_threads())
    (a, errors, work), (b, _, _) = run(1), run(2)
    assert a.broken_bond_count > 50 and max(errors) < 0.01 * max(work)
    for k in ("position", "velocity", "deviatoric_stress", "damage"):
        assert np.array_equal(a.get(k), b.get(k)), k
    assert np.array_equal(a.bonds()["damage"], b.bonds()["damage"])


@pytest.mark.parametrize("kwargs, options, words", [
    (dict(nonlocal_radius=0.0015), {}, ["nonlocal_radius", "2 dx = 0.002"]),
    (dict(nonlocal_radius=0.003), {"formulation": "updated"}, ["nonlocal_radius", "formulation"])])
def test_a_radius_the_run_cannot_average_over_is_refused_in_one_line(kwargs, options, words):
    sim = si.Simulation(dim=2, spacing=0.001, **options)
    with pytest.raises(ValueError) as e:
        sim.add_body("b", si.lattice.rectangle(0, 0.01, 0, 0.01, 0.001),
                     steel("principal_stress", failure_stress=4e8, **kwargs))
    assert all(w in str(e.value) for w in words) and "\n" not in str(e.value)


@pytest.mark.parametrize("kwargs, words", [
    (dict(criterion="stretch", critical_stretch=0.01, nonlocal_radius=0.003), ["nonlocal_radius", "stretch"]),
    (dict(criterion="principal_stress", failure_stress=4e8, nonlocal_radius=-1.0), ["nonlocal_radius", ">= 0"])])
def test_a_criterion_refuses_a_radius_it_cannot_use(kwargs, words):
    with pytest.raises(ValueError) as e:
        fr.FailureCriterion(kwargs.pop("criterion"), **kwargs)
    assert all(w in str(e.value) for w in words) and "\n" not in str(e.value)


def test_the_cli_refuses_a_radius_below_two_spacings_with_exit_status_2(tmp_path):
    r = subprocess.run([sys.executable, "-m", "sphimpact", "run", "parkes-severance", "--set", "nonlocal_radius=0.0005",
                        "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "nonlocal_radius" in r.stderr and "2 dx" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "summary.json").exists()


def test_a_graded_case_measures_the_radius_against_its_fine_spacing():
    # parkes-severance at dx 1 mm graded to 0.25 mm under the striker: R = 0.5 mm is two fine
    # spacings (accepted), 0.4 mm is not (refused naming the fine spacing).
    case = get_case("parkes-severance")
    base.require_nonlocal_radius(case.resolve({"dx_fine": "0.00025", "nonlocal_radius": "0.0005"}))
    with pytest.raises(ParameterError, match=r"nonlocal_radius: must be 0 \(local\) or at least 2 dx = 0\.0005 m"):
        base.require_nonlocal_radius(case.resolve({"dx_fine": "0.00025", "nonlocal_radius": "0.0004"}))
