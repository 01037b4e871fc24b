"""Parkes' rigid-plastic cantilever: closed forms against the published table, against direct
numerical integration of the hinge motion, and against energy conservation of the mechanism."""
import numpy as np
import pytest
from scipy import integrate

from sphimpact.theory import ParkesCantilever, parkes_energy_ratio

# shared/reference/parkes-theory.md: gamma -> (W_f M0/(G V0^2 L), t1 M0/(G V0 L), phase-1 fraction)
TABLE = {0.01: (0.0295, 0.327, 0.987), 0.1: (0.147, 0.278, 0.880), 0.5: (0.314, 0.167, 0.583),
         1: (0.381, 0.111, 0.407), 2: (0.431, 0.0667, 0.253), 5: (0.469, 0.0303, 0.118),
         10: (0.484, 0.0159, 0.063), 100: (0.498, 0.00166, 0.007)}


def beam(gamma, L=0.1, m=0.27, M0=8.75, V0=6.0):
    return ParkesCantilever(L, m, M0, gamma * m * L, V0)


@pytest.mark.parametrize("gamma", sorted(TABLE))
def test_against_the_published_table(gamma):
    b = beam(gamma)
    wf, t1, frac = TABLE[gamma]
    scale_w = b.M0 / (b.G * b.V0**2 * b.L)
    assert b.mass_ratio == pytest.approx(gamma)
    assert b.final_tip_deflection * scale_w == pytest.approx(wf, abs=6e-4)
    assert b.hinge_arrival_time * b.M0 / (b.G * b.V0 * b.L) == pytest.approx(t1, rel=3e-3, abs=1e-5)
    assert b.phase1_energy_fraction == pytest.approx(frac, abs=6e-4)


@pytest.mark.parametrize("gamma", [0.05, 0.5, 3.0])
def test_hinge_position_inverts_the_hinge_time(gamma):
    b = beam(gamma)
    xi = np.linspace(1e-4, b.L, 50)
    t = b.m * b.G * b.V0 * xi**2 / (3 * b.M0 * (2 * b.G + b.m * xi))
    np.testing.assert_allclose(b.hinge_position(t), xi, rtol=1e-9)
    assert b.hinge_position(2 * b.response_time) == b.L and b.hinge_position(0.0) == 0.0
    np.testing.assert_allclose(b.hinge_time(xi), t, rtol=1e-14)
    np.testing.assert_allclose(b.hinge_position(b.hinge_time(xi)), xi, rtol=1e-9)
    assert b.hinge_time(b.L) == pytest.approx(b.hinge_arrival_time, rel=1e-13)


@pytest.mark.parametrize("gamma", [0.05, 0.5, 3.0])
def test_deflection_against_direct_integration_of_the_tip_speed(gamma):
    b = beam(gamma)
    speed = lambda t: b.G * b.V0 / (b.G + 0.5 * b.m * b.hinge_position(t))  # phase-1 momentum balance
    W1, _ = integrate.quad(speed, 0.0, b.hinge_arrival_time, limit=200, points=[1e-9 * b.hinge_arrival_time])
    assert b.tip_deflection(b.hinge_arrival_time) == pytest.approx(W1, rel=1e-6)
    # Closed form of the reference for W1 (a different algebraic route).
    g = gamma
    W1_ref = 2 * b.G**2 * b.V0**2 / (3 * b.M0 * b.m) * (np.log(1 + 1 / (2 * g)) - (1 + 4 * g) / (2 * (1 + 2 * g)**2))
    assert W1 == pytest.approx(W1_ref, rel=1e-6)
    assert b.tip_deflection(b.response_time) == pytest.approx(b.final_tip_deflection, rel=1e-12)
    assert b.tip_deflection(3 * b.response_time) == pytest.approx(b.final_tip_deflection, rel=1e-12)
    # Phase 2 decelerates at M0 / J and stops exactly at T.
    eps = 1e-6 * b.response_time
    assert (b.tip_deflection(b.response_time) - b.tip_deflection(b.response_time - eps)) / eps < 1e-3 * b.V0


@pytest.mark.parametrize("gamma", [0.05, 0.5, 3.0])
def test_energy_dissipated_by_the_hinges_equals_the_input(gamma):
    b = beam(gamma)
    travelling, _ = integrate.quad(b.curvature, 0.0, b.L)
    assert b.M0 * travelling == pytest.approx(b.phase1_energy_fraction * b.input_energy, rel=1e-9)
    assert b.M0 * (travelling + b.root_rotation) == pytest.approx(b.input_energy, rel=1e-9)


@pytest.mark.parametrize("gamma", [0.05, 0.5, 3.0])
def test_final_profile_reaches_the_final_tip_deflection(gamma):
    b = beam(gamma)
    assert b.final_profile(b.L) == pytest.approx(b.final_tip_deflection, rel=1e-6)
    assert b.final_profile(0.0) == 0.0
    assert np.all(np.diff(b.final_profile(np.linspace(0, b.L, 20))) > 0)


def test_default_aluminium_case_energy_ratio_about_40():
    # Issue 3 defaults: sigma0 35 MPa, H = b = 10 mm, L = 0.1 m, E = 70 GPa, G = 0.05 kg, V0 = 6 m/s.
    b_, H, s0 = 0.01, 0.01, 35e6
    M0, I = s0 * b_ * H**2 / 4, b_ * H**3 / 12
    b = ParkesCantilever(0.1, 2700 * b_ * H, M0, 0.05, 6.0)
    R = parkes_energy_ratio(b.input_energy, M0, 0.1, 70e9, I)
    assert 35 < R < 50
    assert 0.08 < b.final_tip_deflection / 0.1 < 0.10  # W_f / L ~ 0.09


def test_bad_input():
    with pytest.raises(ValueError, match="tip_mass"):
        ParkesCantilever(0.1, 0.27, 8.75, -1.0, 6.0)


@pytest.mark.parametrize("method", ["hinge_position", "hinge_time", "tip_deflection", "curvature",
                                    "final_profile"])
def test_scalar_in_float_out_array_in_array_out(method):
    b = beam(0.5)
    f = getattr(b, method)
    arg = 0.3 * (b.L if method in ("hinge_time", "curvature", "final_profile") else b.hinge_arrival_time)
    scalar = f(arg)
    assert type(scalar) is float
    for a in (np.float64(arg), np.array(arg)):  # numpy scalars and 0-d arrays count as scalars
        assert type(f(a)) is float and f(a) == scalar
    values = f(np.array([arg, 2 * arg]))
    assert isinstance(values, np.ndarray) and values.shape == (2,) and values[0] == scalar
    assert f(np.array([[arg]])).shape == (1, 1)
    assert f([arg]).shape == (1,)  # a list is an array
