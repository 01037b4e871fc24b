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
        got = _core.elastic_update(mat, dim, "strain", L, dt, S, rho)
        S_ref, rho_ref, p_ref = numpy_hypoelastic(210e9, 0.3, 7850.0, L, dt, S, rho, dim)
        np.testing.assert_allclose(got["deviatoric_stress"], S_ref, rtol=0, atol=1e-9 * 1e8)
        assert got["density"] == pytest.approx(rho_ref, rel=1e-14)
        assert got["pressure"] == pytest.approx(p_ref, rel=1e-9, abs=1e-3)


def test_plane_stress_keeps_sigma_zz_zero_and_gives_E():
    mat = si.ElasticMaterial(2700.0, 70e9, 0.33)
    nu, dt = 0.33, 1e-7
    L = np.zeros((3, 3))
    L[0, 0], L[1, 1] = 1.0, -nu  # uniaxial stress in the plane
    out = _core.elastic_update(mat, 2, "stress", L, dt, np.zeros((3, 3)), 2700.0)
    S, p = out["deviatoric_stress"], out["pressure"]
    assert abs(S[2, 2] - p) < 1e-9 * 70e9 * dt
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
