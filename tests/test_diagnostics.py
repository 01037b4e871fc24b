"""Beam-section resultants, SPH deformation gradient and event diagnostics against analytic values."""
import numpy as np
import pytest

from sphimpact import diagnostics as dg
from sphimpact import lattice

DX = 0.002          # lattice spacing, m
NX, NY = 40, 10     # columns along the beam, rows through the thickness
L, H = NX * DX, NY * DX
B = 0.03            # out-of-plane width, m
E = 2e6             # Young's modulus, Pa


def beam(y0=0.0):
    """Cell-centred beam [0, L] x [y0, y0 + H]: positions, volumes (dx^2 each)."""
    X = lattice.rectangle(0.0, L, y0, y0 + H, DX)
    return X, np.full(len(X), DX * DX)


def rotation(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def discrete_second_moment():
    """sum over cell-centred rows of eta^2 dx = dx^3 sum_j (j + 1/2 - NY/2)^2 = (NY^3 - NY) dx^3 / 12."""
    eta = (np.arange(NY) + 0.5 - NY / 2) * DX
    return np.sum(eta ** 2) * DX


# ---- sections -----------------------------------------------------------------------------------

def test_sections_are_lattice_columns():
    X, _ = beam()
    s = dg.BeamSections(X, DX, 0.0, L)
    assert s.count == NX
    np.testing.assert_allclose(s.centres, (np.arange(NX) + 0.5) * DX, rtol=0, atol=1e-15)
    assert all(m.size == NY for m in s.members)
    assert np.array_equal(np.sort(np.concatenate(s.members)), np.arange(len(X)))
    for c, m in zip(s.centres, s.members):
        assert np.allclose(X[m, 0], c)


def test_sections_range_selects_columns():
    X, _ = beam()
    # Columns 5..9 have reference x in [0.011, 0.019]; the range endpoints land on lattice x.
    s = dg.BeamSections(X, DX, 5.5 * DX, 9.5 * DX)
    np.testing.assert_allclose(s.centres, (np.arange(5, 10) + 0.5) * DX)
    with pytest.raises(ValueError, match="no particle"):
        dg.BeamSections(X, DX, 2 * L, 3 * L)


def test_pure_bending_moment_is_lattice_EkI():
    X, V = beam(y0=0.0117)          # off-axis beam: the centroid must be found, not assumed
    kappa = 3.0                      # curvature, 1/m
    yc = 0.0117 + H / 2
    sxx = -kappa * E * (X[:, 1] - yc)
    zero = np.zeros(len(X))
    r = dg.BeamSections(X, DX, 0.0, L).resultants(X, V, sxx, zero, zero, B)
    expected = E * kappa * B * discrete_second_moment()
    np.testing.assert_allclose(r["bending_moment"], expected, rtol=1e-12)
    assert np.all(r["bending_moment"] > 0)           # top (+n) in compression: sagging, M > 0
    # The lattice sum is the continuum I = b H^3/12 less the midpoint-rule error H dx^2/12.
    assert np.isclose(expected, E * kappa * B * (H ** 3 - H * DX ** 2) / 12, rtol=1e-12)
    assert abs(expected / (E * kappa * B * H ** 3 / 12) - 1) < 1.1 * (DX / H) ** 2
    scale = E * kappa * H * B * H
    np.testing.assert_allclose(r["axial_force"], 0.0, atol=1e-12 * scale)
    np.testing.assert_allclose(r["shear_force"], 0.0, atol=0)
    np.testing.assert_allclose(r["centroid"][:, 1], yc, rtol=1e-13)
    np.testing.assert_allclose(r["tangent"], [[1.0, 0.0]] * NX, atol=1e-12)


def test_uniform_shear_gives_tau_b_H():
    X, V = beam()
    tau = 1.7e4
    zero = np.zeros(len(X))
    r = dg.BeamSections(X, DX, 0.0, L).resultants(X, V, zero, zero, np.full(len(X), tau), B)
    np.testing.assert_allclose(r["shear_force"], tau * B * H, rtol=1e-12)
    assert np.all(r["axial_force"] == 0) and np.all(r["bending_moment"] == 0)


def test_uniform_axial_stress_gives_sigma_b_H():
    X, V = beam()
    sigma = -4.2e5
    zero = np.zeros(len(X))
    # A uniform sigma_yy must not leak into N (it is the transverse stress).
    r = dg.BeamSections(X, DX, 0.0, L).resultants(X, V, np.full(len(X), sigma),
                                                  np.full(len(X), 9e5), zero, B)
    np.testing.assert_allclose(r["axial_force"], sigma * B * H, rtol=1e-12)
    np.testing.assert_allclose(r["shear_force"], 0.0, atol=1e-12 * abs(sigma) * B * H)
    np.testing.assert_allclose(r["bending_moment"], 0.0, atol=1e-12 * abs(sigma) * B * H * H)


def test_resultants_are_invariant_under_rigid_motion():
    X, V = beam()
    rng = np.random.default_rng(3)
    # A stress state varying along and across the beam (bending + shear + axial + transverse).
    sxx = 1e5 * (1 + X[:, 0] / L) * (X[:, 1] - H / 2) / H + 3e4
    syy = 2e4 * rng.standard_normal(len(X))
    sxy = 5e4 * (1 - ((X[:, 1] - H / 2) / (H / 2)) ** 2)
    sections = dg.BeamSections(X, DX, 0.0, L)
    ref = sections.resultants(X, V, sxx, syy, sxy, B)
    R = rotation(0.7)
    x = X @ R.T + np.array([0.31, -0.12])
    S = np.stack([np.stack([sxx, sxy], -1), np.stack([sxy, syy], -1)], -2)
    Sr = R @ S @ R.T                                   # sigma' = R sigma R^T
    rot = sections.resultants(x, V, Sr[:, 0, 0], Sr[:, 1, 1], Sr[:, 0, 1], B)
    for key in ("axial_force", "shear_force", "bending_moment"):
        np.testing.assert_allclose(rot[key], ref[key], rtol=1e-9, atol=1e-12 * np.abs(ref[key]).max())
    np.testing.assert_allclose(rot["tangent"], [R[:, 0]] * NX, atol=1e-12)
    np.testing.assert_allclose(rot["centroid"], ref["centroid"] @ R.T + [0.31, -0.12], atol=1e-14)
    assert np.abs(ref["bending_moment"]).max() > 0 and np.abs(ref["shear_force"]).min() > 0


def test_particle_order_does_not_matter():
    X, V = beam()
    sxx = -E * (X[:, 1] - H / 2) + X[:, 0] * 1e6
    sxy = X[:, 1] * 1e6
    zero = np.zeros(len(X))
    ref = dg.BeamSections(X, DX, 0.0, L).resultants(X, V, sxx, zero, sxy, B)
    p = np.random.default_rng(0).permutation(len(X))
    got = dg.BeamSections(X[p], DX, 0.0, L).resultants(X[p], V[p], sxx[p], zero, sxy[p], B)
    for key in ("axial_force", "shear_force", "bending_moment"):
        np.testing.assert_allclose(got[key], ref[key], rtol=1e-12, atol=1e-15)


def test_average_is_volume_weighted():
    X, V = beam()
    s = dg.BeamSections(X, DX, 0.0, L)
    np.testing.assert_allclose(s.average(X[:, 0], V), s.centres, rtol=1e-14)
    # Weights 1..NY in a column: the mean of y is sum w y / sum w.
    W = V * (1 + np.round((X[:, 1] - DX / 2) / DX))
    ys = (np.arange(NY) + 0.5) * DX
    w = np.arange(1, NY + 1)
    np.testing.assert_allclose(s.average(X[:, 1], W), np.sum(w * ys) / np.sum(w), rtol=1e-13)
    np.testing.assert_allclose(s.average(X, W)[:, 0], s.centres, rtol=1e-14)   # (n, 2) field


def test_profile_is_sorted_along_normal():
    X, V = beam()
    p = np.random.default_rng(1).permutation(len(X))
    Xp = X[p]
    s = dg.BeamSections(Xp, DX, 0.0, L)
    eta, vals = s.profile(7, Xp, Xp[:, 1] * 10.0, V[p])
    np.testing.assert_allclose(eta, (np.arange(NY) + 0.5 - NY / 2) * DX, atol=1e-15)
    np.testing.assert_allclose(vals, 10.0 * ((np.arange(NY) + 0.5) * DX), rtol=1e-14)
    # Rotated by 90 degrees, the normal (+90 degrees from the axis) points along -x.
    x = Xp @ rotation(np.pi / 2).T
    eta_r, _ = s.profile(7, x, Xp[:, 1], V[p])
    np.testing.assert_allclose(eta_r, eta, atol=1e-15)
    with pytest.raises(IndexError):
        s.profile(NX, Xp, Xp[:, 1])


# ---- deformation gradient -----------------------------------------------------------------------

def block(n=20, h_factor=1.3):
    X = lattice.rectangle(0.0, n * DX, 0.0, n * DX, DX)
    return X, np.full(len(X), DX * DX), h_factor * DX


def interior(X, reach):
    lo, hi = X.min(0), X.max(0)
    return np.all((X - lo >= reach) & (hi - X >= reach), axis=1)


@pytest.mark.parametrize("name,support", [("cubic_spline", 2.0), ("wendland_c2", 2.0), ("quintic", 3.0)])
def test_affine_map_is_recovered(name, support):
    X, V0, h = block()
    A = np.array([[1.1, 0.2], [-0.15, 0.95]])
    x = X @ A.T + np.array([0.4, -0.3])
    F = dg.deformation_gradient(X, x, V0, name, h)
    inner = interior(X, support * h)
    assert inner.sum() > 20
    np.testing.assert_allclose(F[inner], np.broadcast_to(A, (inner.sum(), 2, 2)), rtol=0, atol=1e-10)
    # The correction makes the gradient exact for linear fields at the edges too.
    np.testing.assert_allclose(F, np.broadcast_to(A, F.shape), rtol=0, atol=1e-9)


def test_affine_map_is_recovered_in_3d():
    X = lattice.box(0, 6 * DX, 0, 5 * DX, 0, 4 * DX, DX)
    rng = np.random.default_rng(2)
    X = X + 0.1 * DX * rng.uniform(-1, 1, X.shape)
    A = np.array([[1.05, 0.1, -0.2], [0.0, 0.97, 0.15], [0.3, -0.05, 1.02]])
    F = dg.deformation_gradient(X, X @ A.T + 0.01, np.full(len(X), DX ** 3), "cubic_spline", 1.3 * DX)
    assert F.shape == (len(X), 3, 3)
    np.testing.assert_allclose(F, np.broadcast_to(A, F.shape), rtol=0, atol=1e-9)  # corners included
    shear = X + np.column_stack([0.01 * X[:, 1], np.zeros(len(X)), np.zeros(len(X))])
    gamma = dg.engineering_shear_strain(dg.deformation_gradient(X, shear, np.full(len(X), DX ** 3),
                                                                "cubic_spline", 1.3 * DX))
    np.testing.assert_allclose(gamma, 0.01, rtol=1e-8)


def test_rigid_rotation_has_no_strain():
    X, V0, h = block()
    R = rotation(1.1)
    F = dg.deformation_gradient(X, X @ R.T + 0.05, V0, "cubic_spline", h)
    np.testing.assert_allclose(F, np.broadcast_to(R, F.shape), atol=1e-10)
    np.testing.assert_allclose(dg.green_lagrange_strain(F), 0.0, atol=1e-10)


@pytest.mark.parametrize("g", [1e-3, 0.02])
def test_simple_shear_strain(g):
    X, V0, h = block()
    x = X + np.column_stack([g * X[:, 1], np.zeros(len(X))])
    F = dg.deformation_gradient(X, x, V0, "wendland_c2", h)
    inner = interior(X, 2.0 * h)
    np.testing.assert_allclose(dg.engineering_shear_strain(F)[inner], g, rtol=1e-8)
    E_ = dg.green_lagrange_strain(F)[inner]
    np.testing.assert_allclose(E_[:, 1, 1], g * g / 2, rtol=1e-6, atol=1e-14)   # E_yy = g^2/2
    np.testing.assert_allclose(E_[:, 0, 0], 0.0, atol=1e-10)


def test_green_lagrange_of_stretch():
    e = 0.07
    F = np.array([[[1 + e, 0.0], [0.0, 1.0]]])
    np.testing.assert_allclose(dg.green_lagrange_strain(F)[0], [[e + e * e / 2, 0], [0, 0]], atol=1e-16)
    assert dg.engineering_shear_strain(F)[0] == 0.0


def test_singular_moment_matrix_falls_back_to_plain_gradient():
    from sphimpact import kernel
    # Two particles: the moment matrix has rank 1, so no correction can be formed.
    X = np.array([[0.0, 0.0], [DX, 0.0]])
    x = np.array([[0.0, 0.0], [1.5 * DX, 0.2 * DX]])
    V0 = np.array([DX * DX, 2 * DX * DX])
    h = 1.3 * DX
    F = dg.deformation_gradient(X, x, V0, "cubic_spline", h)
    dW = kernel("cubic_spline", 2).dW(np.array([DX]), h)[0]
    grad0 = dW * np.array([-1.0, 0.0])                # grad_0 W_01 = dW (X_0 - X_1)/r
    expected0 = V0[1] * np.outer(x[1] - x[0], grad0)
    expected1 = V0[0] * np.outer(x[0] - x[1], -grad0)
    np.testing.assert_allclose(F[0], expected0, rtol=1e-13)
    np.testing.assert_allclose(F[1], expected1, rtol=1e-13)
    assert np.all(np.isfinite(F))


# ---- events -------------------------------------------------------------------------------------

def test_hinge_location_picks_the_peak():
    centres = (np.arange(10) + 0.5) * 0.01
    rate = np.array([0.0, 1.0, 2.0, 9.0, 3.0, 1.0, 0.0, 0.0, np.nan, 0.0])
    assert dg.hinge_location(centres, rate, 0.1, 0.5) == pytest.approx(0.1 - 0.035, abs=1e-15)
    assert np.isnan(dg.hinge_location(centres, rate, 0.1, 9.0))        # max <= threshold
    series = np.stack([rate, np.zeros(10), np.roll(rate, 4)])
    got = dg.hinge_location(centres, series, 0.1, 0.5)
    assert got.shape == (3,)
    np.testing.assert_allclose(got, [0.065, np.nan, 0.025], atol=1e-15)


def test_first_crossing_interpolates():
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    v = np.array([0.0, 1.0, 3.0, 1.0, 5.0])
    assert dg.first_crossing(t, v, 2.0) == pytest.approx(1.5, abs=1e-15)
    assert dg.first_crossing(t, v, 1.0) == 1.0                         # exactly on a sample
    assert dg.first_crossing(t, v, 0.0) == 0.0                         # starts on the level
    assert dg.first_crossing(t, v, 4.0) == pytest.approx(3.75, abs=1e-15)
    assert dg.first_crossing(t, -v, -2.0) == pytest.approx(1.5, abs=1e-15)  # from above
    assert np.isnan(dg.first_crossing(t, v, 6.0))
    assert dg.first_crossing(t, [0.0, np.nan, 3.0, 1.0, 5.0], 1.5) == pytest.approx(1.0, abs=1e-15)


def test_bending_curvature_of_fibres_strained_linearly_through_the_depth():
    # Axial fibre strain eps = -kappa (Y - Yc) (sagging kappa > 0), then a rigid rotation: each
    # section's fit returns kappa, and M = E I kappa of the same stress has the sign of kappa.
    X, V0 = beam(y0=0.01)
    kappa, Yc = 0.5, 0.01 + H / 2
    F = np.zeros((len(X), 2, 2))
    F[:, 0, 0] = 1.0 - kappa * (X[:, 1] - Yc)
    F[:, 1, 1] = 1.0
    F = rotation(0.4) @ F
    s = dg.BeamSections(X, DX, 0.0, L)
    np.testing.assert_allclose(s.bending_curvature(X, F, V0), kappa, rtol=1e-12)
    M = s.resultants(X, V0, -E * kappa * (X[:, 1] - Yc), 0 * V0, 0 * V0, B)["bending_moment"]
    assert np.all(M > 0)
