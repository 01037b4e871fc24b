"""The hypoelastic law at one material point against a ten-line numpy re-implementation."""
import numpy as np
import pytest

import sphimpact as si
from sphimpact import _core


def numpy_hypoelastic(E, nu, rho0, L, dt, S, rho, dim):
    """Jaumann-rate hypoelasticity with a linear EOS (3D or plane strain)."""
    G, K = E / (2 * (1 + nu)), E / (3 * (1 - 2 * nu))
    D, W = 0.5 * (L + L.T), 0.5 * (L - L.T)
    tr = np.trace(D)
    rho_new = rho * np.exp(-dt * tr)
    S_new = S + dt * (2 * G * (D - tr / 3 * np.eye(3)) + W @ S - S @ W)
    S_new -= np.trace(S_new) / 3 * np.eye(3)
    return S_new, rho_new, K * (rho_new / rho0 - 1)


@pytest.mark.parametrize("dim", [2, 3])
def test_matches_numpy_on_a_grid_of_inputs(dim):
    rng = np.random.default_rng(dim)
    mat = si.ElasticMaterial(7850.0, 210e9, 0.3)
    for _ in range(50):
        L = rng.standard_normal((3, 3)) * 100.0
        if dim == 2:
            L[2, :] = L[:, 2] = 0.0
        S = rng.standard_normal((3, 3)) * 1e8
        S = 0.5 * (S + S.T)
        if dim == 2:
            S[0, 2] = S[2, 0] = S[1, 2] = S[2, 1] = 0.0
        S -= np.trace(S) / 3 * np.eye(3)
        rho = 7850.0 * (1 + 1e-3 * rng.standard_normal())
        dt = 1e-7
        got = _core.material_update(mat, dim, "strain", L, dt, S, rho)
        S_ref, rho_ref, p_ref = numpy_hypoelastic(210e9, 0.3, 7850.0, L, dt, S, rho, dim)
        np.testing.assert_allclose(got["deviatoric_stress"], S_ref, rtol=0, atol=1e-9 * 1e8)
        assert got["density"] == pytest.approx(rho_ref, rel=1e-14)
        assert got["pressure"] == pytest.approx(p_ref, rel=1e-9, abs=1e-3)


def test_plane_stress_keeps_sigma_zz_zero_and_gives_E():
    mat = si.ElasticMaterial(2700.0, 70e9, 0.33)
    nu, dt = 0.33, 1e-7
    L = np.zeros((3, 3))
    L[0, 0], L[1, 1] = 1.0, -nu  # uniaxial stress in the plane
    out = _core.material_update(mat, 2, "stress", L, dt, np.zeros((3, 3)), 2700.0)
    S, p = out["deviatoric_stress"], out["pressure"]
    # sigma_zz vanishes to the resolution of p = K (rho / rho0 - 1) itself: one ulp of rho / rho0
    # moves p by K eps (1.5e-5 Pa here), and the iteration stops within 8 ulps of the moduli.
    K, G = 70e9 / (3 * (1 - 2 * nu)), 70e9 / (2 * (1 + nu))
    assert abs(S[2, 2] - p) <= 8 * np.finfo(float).eps * (K + G)
    assert abs(S[2, 2] - p) < 1e-7 * 70e9 * dt  # and far below the in-plane stress
    assert S[0, 0] - p == pytest.approx(70e9 * dt, rel=1e-5)
    assert abs(S[1, 1] - p) < 1e-5 * 70e9 * dt
    assert out["d_zz"] == pytest.approx(-nu, rel=1e-5)


@pytest.mark.parametrize("kwargs,name", [
    (dict(density=-1.0, youngs_modulus=1e9, poisson_ratio=0.3), "density"),
    (dict(density=1.0, youngs_modulus=0.0, poisson_ratio=0.3), "youngs_modulus"),
    (dict(density=1.0, youngs_modulus=1e9, poisson_ratio=0.5), "poisson_ratio"),
    (dict(density=1.0, youngs_modulus=1e9, poisson_ratio=-1.0), "poisson_ratio"),
    (dict(density=float("nan"), youngs_modulus=1e9, poisson_ratio=0.3), "density"),
])
def test_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        si.ElasticMaterial(**kwargs)


# ------------------------------------------------------------------------------------ plasticity
def numpy_j2(E, nu, rho0, Y0, H, L, dt, S, rho, ep):
    """Jaumann trial + radial return with linear hardening (3D), the textbook way."""
    G = E / (2 * (1 + nu))
    D, W = 0.5 * (L + L.T), 0.5 * (L - L.T)
    tr = np.trace(D)
    S_tr = S + dt * (2 * G * (D - tr / 3 * np.eye(3)) + W @ S - S @ W)
    S_tr -= np.trace(S_tr) / 3 * np.eye(3)
    q = np.sqrt(1.5 * np.sum(S_tr * S_tr))
    y = Y0 + H * ep
    if q <= y:
        return S_tr, 0.0
    dp = (q - y) / (3 * G + H)
    return S_tr * (y + H * dp) / q, dp


def test_j2_matches_numpy_on_a_grid_of_inputs():
    rng = np.random.default_rng(3)
    E, nu, rho0, Y0, H = 210e9, 0.3, 7850.0, 250e6, 1e9
    mat = si.J2Material(rho0, E, nu, yield_stress=Y0, hardening_modulus=H)
    plastic = 0
    for _ in range(200):
        L = rng.standard_normal((3, 3)) * 2000.0
        S = rng.standard_normal((3, 3)) * 1.5e8
        S = 0.5 * (S + S.T)
        S -= np.trace(S) / 3 * np.eye(3)
        ep = abs(rng.standard_normal()) * 0.05
        dt = 1e-7
        got = _core.material_update(mat, 3, "strain", L, dt, S, rho0, plastic_strain=ep)
        S_ref, dp_ref = numpy_j2(E, nu, rho0, Y0, H, L, dt, S, rho0, ep)
        np.testing.assert_allclose(got["deviatoric_stress"], S_ref, rtol=0, atol=1e-6 * Y0)
        assert got["plastic_strain"] - ep == pytest.approx(dp_ref, rel=1e-8, abs=1e-15)
        q = np.sqrt(1.5 * np.sum(got["deviatoric_stress"] ** 2))
        assert q <= (Y0 + H * got["plastic_strain"]) * (1 + 1e-10)  # never outside the surface
        plastic += dp_ref > 0
    assert 50 < plastic < 190  # the grid exercises both branches


def uniaxial_stress_path(mat, strain_rates, dt):
    """Drive eps_xx at the given rates in 2D plane stress, with D_yy solved each step so that
    sigma_yy = 0 (secant on the pure material update): a uniaxial tension/compression test."""
    S, rho, ep, wp, lz = np.zeros((3, 3)), mat.density, 0.0, 0.0, 1.0
    eps, sxx, eps_p = [0.0], [0.0], [0.0]
    dyy = -mat.poisson_ratio
    for rate in strain_rates:
        def syy(d):
            L = np.diag([rate, d, 0.0])
            o = _core.material_update(mat, 2, "stress", L, dt, S, rho, thickness_ratio=lz,
                                      plastic_strain=ep, plastic_work=wp)
            return o["deviatoric_stress"][1, 1] - o["pressure"], o
        a = dyy * rate  # last step's lateral ratio, and a point near it
        b = a + 1e-3 * abs(rate)
        fa, _ = syy(a)
        fb, o = syy(b)
        for _ in range(40):
            if abs(fb) < 1e-3:  # Pa: round-off level for stresses of order 1e7-1e8 Pa
                break
            a, b, fa = b, b - fb * (b - a) / (fb - fa), fb
            fb, o = syy(b)
        assert abs(fb) < 1e-3, "the uniaxial-stress driver did not converge"
        S, rho, lz = o["deviatoric_stress"], o["density"], o["thickness_ratio"]
        ep, wp = o["plastic_strain"], o["plastic_work"]
        dyy = b / rate
        eps.append(eps[-1] + rate * dt)
        sxx.append(S[0, 0] - o["pressure"])
        eps_p.append(ep)
    return np.array(eps), np.array(sxx), np.array(eps_p)


def test_uniaxial_stress_yields_at_sigma0_and_hardens_with_the_tangent_modulus():
    E, nu, Y0, H = 70e9, 0.33, 35e6, 7e9
    mat = si.J2Material(2700.0, E, nu, yield_stress=Y0, hardening_modulus=H)
    dt, rate = 1e-6, 2.0
    eps, s, ep = uniaxial_stress_path(mat, [rate] * 1500, dt)  # up to 0.3 % strain
    elastic = eps < 0.9 * Y0 / E
    np.testing.assert_allclose(s[elastic][1:] / eps[elastic][1:], E, rtol=2e-3)
    yielded = ep > 0
    first = np.argmax(yielded)
    assert s[first] == pytest.approx(Y0, rel=1e-2)  # onset at the uniaxial yield stress
    # Past yield: d sigma / d eps = E H / (E + H) and sigma = Y0 + H eps_p.
    late = eps > 3 * Y0 / E
    slope = np.polyfit(eps[late], s[late], 1)[0]
    assert slope == pytest.approx(E * H / (E + H), rel=1e-2)
    np.testing.assert_allclose(s[late], Y0 + H * ep[late], rtol=1e-6)


def test_elastic_unloading_after_yield():
    E, Y0 = 70e9, 35e6
    mat = si.J2Material(2700.0, E, 0.33, yield_stress=Y0)
    dt, rate = 1e-6, 2.0
    eps, s, ep = uniaxial_stress_path(mat, [rate] * 800 + [-rate] * 200, dt)
    assert ep[800] > 0
    np.testing.assert_allclose(ep[801:], ep[800], rtol=0, atol=1e-15)  # no flow while unloading
    unload_slope = (s[-1] - s[800]) / (eps[-1] - eps[800])
    assert unload_slope == pytest.approx(E, rel=5e-3)
    assert s[800] == pytest.approx(Y0, rel=1e-6)  # perfectly plastic plateau


def test_plane_stress_return_keeps_sigma_zz_zero_under_shear_flow():
    mat = si.J2Material(2700.0, 70e9, 0.33, yield_stress=35e6)
    L = np.zeros((3, 3))
    L[0, 1] = 400.0
    S, rho, lz, ep, wp = np.zeros((3, 3)), 2700.0, 1.0, 0.0, 0.0
    for _ in range(300):
        o = _core.material_update(mat, 2, "stress", L, 1e-7, S, rho, thickness_ratio=lz, plastic_strain=ep,
                                  plastic_work=wp)
        S, rho, lz, ep = o["deviatoric_stress"], o["density"], o["thickness_ratio"], o["plastic_strain"]
        wp = o["plastic_work"]
        assert abs(S[2, 2] - o["pressure"]) < 1e-9 * 35e6
    # Pure shear yields at tau = sigma0 / sqrt(3) (von Mises).
    assert ep > 0
    assert S[0, 1] == pytest.approx(35e6 / np.sqrt(3), rel=1e-3)
    # Perfectly plastic: specific plastic work w_p = sigma0 eps_p / rho (no volume change in shear).
    assert wp == pytest.approx(35e6 * ep / 2700.0, rel=1e-6)


@pytest.mark.parametrize("kwargs,name", [
    (dict(yield_stress=0.0), "yield_stress"),
    (dict(yield_stress=1e6, hardening_modulus=-1.0), "hardening_modulus"),
    (dict(yield_stress=1e6, cowper_symonds_d=40.0), "cowper_symonds_q"),
    (dict(yield_stress=float("inf")), "yield_stress"),
])
def test_j2_bad_parameters_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        si.J2Material(2700.0, 70e9, 0.33, **kwargs)


def test_johnson_cook_flow_stress_and_its_rate_floor():
    mat = si.JohnsonCookMaterial(8960.0, 124e9, 0.34, a=90e6, b=292e6, n=0.31, c=0.025)
    s = mat.strength
    assert s.kind == "johnson_cook"
    assert s.flow_stress(0.1, 1e3) == pytest.approx((90e6 + 292e6 * 0.1 ** 0.31) * (1 + 0.025 * np.log(1e3)))
    assert s.flow_stress(0.1, 1e-3) == pytest.approx(90e6 + 292e6 * 0.1 ** 0.31)
