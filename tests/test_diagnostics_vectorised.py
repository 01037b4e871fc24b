"""The vectorised per-sample diagnostics (one bincount per state) agree with the plain pair loop
they replace, to round-off."""
import numpy as np
import pytest

from sphimpact import diagnostics, lattice
from sphimpact.kernels import kernel
from sphimpact.neighbours import neighbour_pairs


def reference_F(X, x, V0, h):
    """F_i = [sum_j V0_j (x_j - x_i) (x) grad W] [sum_j V0_j (X_j - X_i) (x) grad W]^-1, pair by pair."""
    n, d = X.shape
    ker = kernel("cubic_spline", d)
    A, K = np.zeros((n, d, d)), np.zeros((n, d, d))
    for i, j in neighbour_pairs(X, ker.support * h):
        D = X[j] - X[i]
        r = np.linalg.norm(D)
        g = -ker.dW(np.array([r]), h)[0] / r * D
        for a, b in ((i, j), (j, i)):
            A[a] += V0[b] * np.outer(x[j] - x[i], g)
            K[a] += V0[b] * np.outer(D, g)
    return A @ np.linalg.inv(K)


@pytest.mark.parametrize("dim", [2, 3])
def test_deformation_gradient_matches_the_pair_loop(dim):
    dx = 0.001
    X = (lattice.rectangle(0, 8 * dx, 0, 4 * dx, dx) if dim == 2 else lattice.box(0, 5 * dx, 0, 4 * dx, 0, 3 * dx, dx))
    V0 = np.full(len(X), dx ** dim)
    rng = np.random.default_rng(1)
    x = X @ (np.eye(dim) + 0.05 * rng.standard_normal((dim, dim))) + 0.02 * dx * rng.standard_normal(X.shape)
    F = diagnostics.ReferenceGradient(X, V0, "cubic_spline", 1.3 * dx).deformation_gradient(x)
    np.testing.assert_allclose(F, reference_F(X, x, V0, 1.3 * dx), rtol=0, atol=1e-12)


def test_section_average_and_profiles_match_one_section_at_a_time():
    dx = 0.001
    X = lattice.rectangle(0, 10 * dx, -2 * dx, 2 * dx, dx)
    s = diagnostics.BeamSections(X, dx, 0.0, 10 * dx)
    rng = np.random.default_rng(2)
    v, V = rng.standard_normal((len(X), 2)), rng.random(len(X))
    x = X + 0.05 * dx * rng.standard_normal(X.shape)
    avg = s.average(v, V)
    for k, m in enumerate(s.members):
        np.testing.assert_allclose(avg[k], (V[m, None] * v[m]).sum(0) / V[m].sum(), rtol=1e-14)
    np.testing.assert_allclose(s.average(v[:, 0], V), avg[:, 0], rtol=1e-14)
    both = s.profiles([0, 7, -1], x, v[:, 1])
    for k, (eta, values) in zip([0, 7, -1], both):
        e1, v1 = s.profile(k, x, v[:, 1])
        np.testing.assert_array_equal(eta, e1)
        np.testing.assert_array_equal(values, v1)
        assert np.all(np.diff(eta) > 0) and len(eta) == 4
    with pytest.raises(IndexError):
        s.profiles([0, 10], x, v[:, 1])
